// The run-file parameters that may be overridden by name after a run file is loaded: a sweep's
// `set:` and `vary:` (bench/sweep.h) and `kpmp plan --set NAME=VALUE`. One table holds each
// one's key (as in the run file), legal range, meaning and field, so the sweep's CSV columns, the
// command line and the run file agree on every name.
#pragma once

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/run_config.h"

namespace kpmp {

/// One overridable parameter, with its legal range (inclusive).
struct RunParameter {
  const char* name;  ///< YAML key, as in the run file (e.g. "robustness_threshold")
  bool integer;      ///< values must be whole numbers
  double min;
  double max;
  const char* meaning;  ///< one line for error messages and docs
  bool maxExcluded = false;  ///< values must stay below max (robustness_threshold: c > R keeps an edge)
  /// A parameter that came after results CSVs were first written: a CSV without its column was
  /// written by a kpmp that behaved as this value (arrangement_bias 0, approach_clearance 0), and
  /// its rows read back with it, so a sweep resumes across the change and a resume that would
  /// mix the two planners is refused. NaN: every CSV has the column.
  double before = std::numeric_limits<double>::quiet_NaN();
  bool krrtOnly = false;  ///< read by KRRT alone: the OMPL baselines ignore it
  bool later() const { return !std::isnan(before); }
};

/// Every overridable parameter, in the fixed order a sweep's CSV lists them.
const std::vector<RunParameter>& runParameters();
/// nullptr for an unknown name.
const RunParameter* findRunParameter(const std::string& name);
/// Every name, comma-separated, for "unknown parameter" messages.
std::string runParameterNames();

/// Why `value` (written as `text`) is not a legal value of `p` ("<meaning>: expected a whole
/// number, got 0.5", "<meaning>: 2 is outside [0, 1]"); empty when it is.
std::string runParameterProblem(const RunParameter& p, double value, const std::string& text);

/// The effective value of `p` in `run`.
double runParameterValue(const RunConfig& run, const RunParameter& p);
/// Writes `value` into `run`'s field for `p` (the caller checked runParameterProblem).
void setRunParameter(RunConfig& run, const RunParameter& p, double value);

}  // namespace kpmp
