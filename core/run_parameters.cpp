#include "core/run_parameters.h"

#include <cstring>

#include "core/decimal.h"
#include "core/error.h"

namespace kpmp {
namespace {

struct Field {
  double (*get)(const RunConfig&);
  void (*set)(RunConfig&, double);
};

#define KPMP_FIELD(path) \
  Field { \
    [](const RunConfig& r) { return static_cast<double>(r.path); }, \
        [](RunConfig& r, double v) { r.path = static_cast<decltype(r.path)>(v); } \
  }

struct Entry {
  RunParameter parameter;
  Field field;
  bool krrtOnly = false;
};

const std::vector<Entry>& entries() {
  static const std::vector<Entry> table = {
      {{"bias", false, 0.0, 1.0, "B, probability of sampling in the target region"}, KPMP_FIELD(planner.bias), true},
      {{"robustness_threshold", false, 0.0, 1.0, "R_threshold, minimum confidence index", true},
       KPMP_FIELD(planner.robustnessThreshold), true},
      {{"confidence_samples", true, 1, 1000, "n, trials of the confidence index"}, KPMP_FIELD(planner.confidenceSamples), true},
      {{"control_samples", true, 1, 1000, "k, controls tried per expansion"}, KPMP_FIELD(planner.controlSamples)},
      {{"velocity_scale", false, 1e-6, 1.0, "fraction of the URDF joint velocity limits"},
       KPMP_FIELD(planner.velocityScale)},
      {{"rotation_weight", false, 0.0, 100.0, "w, m per rad in the end-effector distance"},
       KPMP_FIELD(planner.rotationWeight)},
      {{"max_iterations", true, 0, 1e12, "iteration budget, 0 = unlimited"}, KPMP_FIELD(planner.maxIterations)},
      {{"threads", true, 1, 256, "planner worker threads"}, KPMP_FIELD(planner.threads)},
      {{"time_step", false, kMinTimeStep, 0.1, "s, physics step"}, KPMP_FIELD(physics.timeStep)},  // the run file's bounds
      {{"solver_iterations", true, 1, 10000, "iterative solver iterations"}, KPMP_FIELD(physics.solverIterations)},
      {{"steered_controls", true, 0, 1000, "KRRT controls steered towards p_rand"}, KPMP_FIELD(planner.steeredControls), true},
      {{"goal_steered_controls", true, 0, 1000, "KRRT controls steered towards R_goal"},
       KPMP_FIELD(planner.goalSteeredControls), true},
      {{"goal_bias", false, 0.0, 1.0, "KRRT probability of p_rand in R_goal"}, KPMP_FIELD(planner.goalBias), true},
      {{"push_bias", false, 0.0, 1.0, "KRRT probability of p_rand = a push pose"}, KPMP_FIELD(planner.pushBias), true},
      {{"arrangement_bias", false, 0.0, 1.0, "KRRT probability of E_near from one object arrangement", false, 0.0},
       KPMP_FIELD(planner.arrangementBias), true},
      {{"approach_clearance", true, 0, 1, "KRRT 1 = arrangements drawn among those leaving room for the hand", false,
        0.0},
       KPMP_FIELD(planner.approachClearance), true},
      {{"push_pad_inset", true, 0, 1, "KRRT 1 = push contact heights the pads' half height inside the region", false,
        0.0},
       KPMP_FIELD(planner.pushPadInset), true},
      {{"validation_trials", true, 0, 10000, "KRRT open-loop replays validating a plan"},
       KPMP_FIELD(planner.validationTrials), true},
      {{"validation_success", false, 0.0, 1.0, "KRRT success fraction a plan must reach"},
       KPMP_FIELD(planner.validationSuccess), true},
      {{"path_confidence", true, 0, 1, "KRRT 1 = confidence trials carried along the path"},
       KPMP_FIELD(planner.pathConfidence), true},
      {{"predicted_candidates", true, 0, 1, "KRRT 1 = controls propagated in predicted order"},
       KPMP_FIELD(planner.predictedCandidates), true},
      {{"coast_horizon", false, 0.0, 10.0, "KRRT s a node's moving objects are coasted with the arm stopped", false, 0.0},
       KPMP_FIELD(planner.coastHorizon), true},
      {{"joint_limit_margin", false, 0.0, 0.5, "rad planning keeps the arm joints inside their limits", false, 0.0},
       KPMP_FIELD(validity.jointLimitMargin)},
      {{"self_clearance", false, 0.0, 0.1, "m planning keeps between robot links that may collide", false, 0.0},
       KPMP_FIELD(validity.selfClearance)},
  };
  return table;
}

#undef KPMP_FIELD

const Entry& entryOf(const RunParameter& p) {
  for (const Entry& e : entries())
    if (std::strcmp(e.parameter.name, p.name) == 0) return e;
  throw Error(std::string("run parameter '") + p.name + "' has no run-file field");
}

}  // namespace

const std::vector<RunParameter>& runParameters() {
  static const std::vector<RunParameter> params = [] {
    std::vector<RunParameter> out;
    for (const Entry& e : entries()) {
      out.push_back(e.parameter);
      out.back().krrtOnly = e.krrtOnly;
    }
    return out;
  }();
  return params;
}

const RunParameter* findRunParameter(const std::string& name) {
  for (const auto& p : runParameters())
    if (name == p.name) return &p;
  return nullptr;
}

std::string runParameterNames() {
  std::string list;
  for (const auto& p : runParameters()) list += (list.empty() ? "" : ", ") + std::string(p.name);
  return list;
}

std::string runParameterProblem(const RunParameter& p, double value, const std::string& text) {
  if (!std::isfinite(value)) return std::string(p.meaning) + ": expected a finite number, got " + text;
  if (p.integer && value != std::floor(value))
    return std::string(p.meaning) + ": expected a whole number, got " + text;
  if (value < p.min || value > p.max || (p.maxExcluded && value == p.max))
    return std::string(p.meaning) + ": " + text + " is outside [" + formatGeneral(p.min) + ", " + formatGeneral(p.max) +
           (p.maxExcluded ? ")" : "]");
  return {};
}

double runParameterValue(const RunConfig& run, const RunParameter& p) { return entryOf(p).field.get(run); }

void setRunParameter(RunConfig& run, const RunParameter& p, double value) { entryOf(p).field.set(run, value); }

}  // namespace kpmp
