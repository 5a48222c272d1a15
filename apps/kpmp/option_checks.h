// Validators for command-line values, so a bad flag is exit 2 with a message naming it instead
// of a silent fallback. CLI11's own PositiveNumber/Range accept inf and nan in places, wrap
// negative numbers into unsigned ones, and print DBL_MAX in their messages.
#pragma once

#include <CLI/CLI.hpp>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <string>

#include "core/decimal.h"
#include "core/error.h"
#include "core/run_config.h"
#include "engines/builtin.h"

namespace kpmp::cli {

/// Throws Error naming `--engine` unless `name` is an engine compiled into this build.
inline void requireEngine(const std::string& name) {
  const EngineRegistry engines = builtinEngines();
  if (engines.has(name)) return;
  std::string known;
  for (const auto& n : engines.names()) known += (known.empty() ? "" : ", ") + n;
  throw Error(Diagnostic{"command line", 0, 0, "--engine",
                         "unknown or not compiled engine '" + name + "' (this build has: " + known + ")"});
}

/// An engine name that is not the empty string (`--engine ''` used to mean the run file's engine).
inline CLI::Validator nonEmptyEngine() {
  return CLI::Validator(
      [](std::string& v) { return v.empty() ? std::string("is empty: name an engine (ode, bullet)") : std::string(); },
      "ENGINE", "non-empty");
}

/// A planner.type value (`--planner`).
inline CLI::Validator plannerType() {
  return CLI::Validator(
      [](std::string& v) {
        for (const auto& t : plannerTypes())
          if (t == v) return std::string();
        std::string known;
        for (const auto& t : plannerTypes()) known += (known.empty() ? "" : ", ") + t;
        return "unknown planner type '" + v + "' (expected " + known + ")";
      },
      "PLANNER", "planner type");
}

/// A path that is not the empty string (`--out ''` would otherwise mean "no file" or a default).
inline CLI::Validator nonEmptyPath() {
  return CLI::Validator([](std::string& v) { return v.empty() ? std::string("is empty: name a path") : std::string(); },
                        "PATH", "non-empty");
}

/// A finite number in [lo, hi], or (lo, hi] when `openBelow`.
inline CLI::Validator finiteIn(double lo, double hi, bool openBelow) {
  const std::string range = (openBelow ? "(" : "[") + CLI::detail::to_string(lo) + ", " + CLI::detail::to_string(hi) + "]";
  return CLI::Validator(
      [=](std::string& s) -> std::string {
        // Decimal notation only (parseDecimal): strtod also reads hex floats ("0x1p3").
        const auto parsed = parseDecimal(s);
        const double v = parsed ? *parsed : 0.0;
        const bool aboveLow = openBelow ? v > lo : v >= lo;
        if (!parsed || !aboveLow || v > hi)
          return "must be a number " + std::string(openBelow ? "> " : ">= ") + CLI::detail::to_string(lo) +
                 " and <= " + CLI::detail::to_string(hi) + ", got '" + s + "'";
        return {};
      },
      range);
}
/// A finite number in (0, max].
inline CLI::Validator positiveFinite(double max) { return finiteIn(0.0, max, true); }
/// A finite number in [0, max].
inline CLI::Validator nonNegativeFinite(double max) { return finiteIn(0.0, max, false); }

/// Decimal digits only, fitting 64 bits (no sign: "-1" would otherwise wrap to 2^64 - 1).
inline CLI::Validator unsignedInteger() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos)
          return "must be a non-negative integer, got '" + s + "'";
        errno = 0;
        (void)std::strtoull(s.c_str(), nullptr, 10);
        if (errno == ERANGE) return "must fit in 64 bits, got '" + s + "'";
        return {};
      },
      "UINT64");
}

/// An integer in [lo, hi].
inline CLI::Validator integerIn(long lo, long hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long v = std::strtol(s.c_str(), &end, 10);
        if (s.empty() || *end != '\0' || errno == ERANGE || v < lo || v > hi)
          return "must be an integer from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got '" + s + "'";
        return {};
      },
      "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

}  // namespace kpmp::cli
