#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "core/run_parameters.h"

using namespace kpmp;

TEST_CASE("every run parameter writes and reads back its own run-file field", "[run_parameters]") {
  std::set<std::string> names;
  for (const RunParameter& p : runParameters()) {
    INFO(p.name);
    CHECK(names.insert(p.name).second);
    CHECK(findRunParameter(p.name) == &p);
    // A legal value unlike the default, written and read back; no other parameter moves.
    const RunConfig defaults;
    const double value = p.integer ? (runParameterValue(defaults, p) == p.max ? p.min : p.max)
                                   : p.min + 0.37 * (p.max - p.min);
    REQUIRE(runParameterProblem(p, value, "v").empty());
    RunConfig run;
    setRunParameter(run, p, value);
    CHECK(runParameterValue(run, p) == Approx(value));
    for (const RunParameter& other : runParameters())
      if (&other != &p) CHECK(runParameterValue(run, other) == runParameterValue(defaults, other));
  }
  CHECK(findRunParameter("nonsense") == nullptr);
  // What the OMPL baselines never read.
  CHECK(findRunParameter("robustness_threshold")->krrtOnly);
  CHECK(findRunParameter("push_pad_inset")->krrtOnly);
  CHECK_FALSE(findRunParameter("control_samples")->krrtOnly);  // k: every planner's control sampler
  CHECK_FALSE(findRunParameter("time_step")->krrtOnly);
  CHECK(runParameterNames().rfind("bias, robustness_threshold", 0) == 0);
}

TEST_CASE("a run parameter's value must be finite, whole where it counts, and within its range", "[run_parameters]") {
  const RunParameter& inset = *findRunParameter("push_pad_inset");
  CHECK(runParameterProblem(inset, 1, "1").empty());
  CHECK(runParameterProblem(inset, 0.5, "0.5").find("expected a whole number, got 0.5") != std::string::npos);
  CHECK(runParameterProblem(inset, 2, "2").find("2 is outside [0, 1]") != std::string::npos);
  const RunParameter& r = *findRunParameter("robustness_threshold");
  CHECK(runParameterProblem(r, 0.99, "0.99").empty());
  CHECK(runParameterProblem(r, 1.0, "1").find("is outside [0, 1)") != std::string::npos);  // c > R keeps an edge
  CHECK_FALSE(runParameterProblem(*findRunParameter("bias"), std::nan(""), "nan").empty());
}
