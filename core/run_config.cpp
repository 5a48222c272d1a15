// loadRun: a run file -> RunConfig (with its scene), every problem with file, line and key.
//
// Schema (R = required; defaults are the member initialisers of run_config.h and
// physics_world.h; paths relative to the run file):
//   scene: R path         engine [ode]
//   physics: {time_step, solver_iterations, max_speed, motor_gain}
//   knowledge: R {ontology: R path, rules: R path, individuals: path}
//   goal: {position_tolerance, orientation_tolerance, uncertainty_sigmas}
//   validity: {contact_velocity_threshold, target_move_tolerance, fall_height,
//              tilt_limit (rad, 0 = off: objects may topple),
//              joint_limit_margin (rad, 0 = off), self_clearance (m, 0 = off)}
//   planner: R {type, max_time, max_iterations, bias, robustness_threshold, confidence_samples,
//               control_samples, control_duration: [min, max] steps, velocity_scale,
//               rotation_weight, steered_controls, goal_steered_controls, goal_bias, push_bias,
//               arrangement_bias, approach_clearance (0 | 1), push_pad_inset (0 | 1), validation_trials,
//               validation_success, path_confidence (0 | 1),
//               predicted_candidates (0 | 1), coast_horizon (s, 0 = off), seed,
//               threads}
#include "core/run_config.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/decimal.h"
#include "core/input_file.h"
#include "core/yaml_util.h"

namespace kpmp {

namespace {

using detail::MapReader;
using detail::Need;
using detail::Reader;

constexpr double kMaxMotorGain = 1000.0;
constexpr double kMaxRotationWeight = 1000.0;


// Reads an integer key into an int, reporting values that do not fit.
void readInt(MapReader& map, const std::string& key, int& out) {
  long long value = 0;
  if (!map.integer(key, value, Need::Optional)) return;
  if (value < INT_MIN || value > INT_MAX) {
    map.reader().error(map.keyLocation(key), map.keyPath(key),
                       "value " + std::to_string(value) + " is out of range");
    return;
  }
  out = static_cast<int>(value);
}

void parsePhysics(MapReader& top, PhysicsOptions& physics) {
  const YAML::Node* node = top.get("physics", Need::Optional);
  if (!node) return;
  MapReader map(top.reader(), *node, "physics",
                {"time_step", "solver_iterations", "max_speed", "motor_gain"});
  if (!map.ok()) return;
  map.number("time_step", physics.timeStep, Need::Optional);
  readInt(map, "solver_iterations", physics.solverIterations);
  map.number("max_speed", physics.maxSpeed, Need::Optional);
  map.number("motor_gain", physics.motorGain, Need::Optional);
}

void parseKnowledge(MapReader& top, KnowledgeConfig& knowledge) {
  const YAML::Node* node = top.get("knowledge", Need::Required);
  if (!node) return;
  MapReader map(top.reader(), *node, "knowledge", {"ontology", "rules", "individuals"});
  if (!map.ok()) return;
  map.existingFile("ontology", knowledge.ontology, Need::Required);
  map.existingFile("rules", knowledge.rules, Need::Required);
  map.existingFile("individuals", knowledge.individuals, Need::Optional);
  // One file in two roles is a slip, and its errors could not say which role they are about.
  const std::pair<const char*, const std::string*> files[] = {
      {"ontology", &knowledge.ontology}, {"rules", &knowledge.rules}, {"individuals", &knowledge.individuals}};
  for (std::size_t i = 1; i < 3; ++i)
    for (std::size_t j = 0; j < i; ++j) {
      std::error_code ec;
      if (files[i].second->empty() || files[j].second->empty() ||
          !std::filesystem::equivalent(*files[i].second, *files[j].second, ec))
        continue;
      const YAML::Node* at = map.get(files[i].first, Need::Optional);
      if (at)
        map.reader().error(*at, map.keyPath(files[i].first),
                           std::string("names the same file as knowledge.") + files[j].first + " (" + *files[j].second +
                               "); the ontology, rules and individuals are three files");
      break;
    }
}

void parseGoal(MapReader& top, GoalConfig& goal) {
  const YAML::Node* node = top.get("goal", Need::Optional);
  if (!node) return;
  MapReader map(top.reader(), *node, "goal",
                {"position_tolerance", "orientation_tolerance", "uncertainty_sigmas"});
  if (!map.ok()) return;
  map.number("position_tolerance", goal.positionTolerance, Need::Optional);
  map.number("orientation_tolerance", goal.orientationTolerance, Need::Optional);
  map.number("uncertainty_sigmas", goal.uncertaintySigmas, Need::Optional);
}

void parseValidity(MapReader& top, ValidityConfig& validity) {
  const YAML::Node* node = top.get("validity", Need::Optional);
  if (!node) return;
  MapReader map(top.reader(), *node, "validity",
                {"contact_velocity_threshold", "target_move_tolerance", "fall_height", "tilt_limit",
                 "joint_limit_margin", "self_clearance"});
  if (!map.ok()) return;
  map.number("contact_velocity_threshold", validity.contactVelocityThreshold, Need::Optional);
  map.number("target_move_tolerance", validity.targetMoveTolerance, Need::Optional);
  map.number("fall_height", validity.fallHeight, Need::Optional);
  map.number("tilt_limit", validity.tiltLimit, Need::Optional);
  map.number("joint_limit_margin", validity.jointLimitMargin, Need::Optional);
  map.number("self_clearance", validity.selfClearance, Need::Optional);
}

void parsePlanner(MapReader& top, PlannerConfig& planner) {
  const YAML::Node* node = top.get("planner", Need::Required);
  if (!node) return;
  MapReader map(top.reader(), *node, "planner",
                {"type", "max_time", "max_iterations", "bias", "robustness_threshold",
                 "confidence_samples", "control_samples", "control_duration", "velocity_scale",
                 "rotation_weight", "steered_controls", "goal_steered_controls", "goal_bias",
                 "push_bias", "arrangement_bias", "approach_clearance", "push_pad_inset", "validation_trials",
                 "validation_success",
                 "path_confidence",
                 "predicted_candidates", "coast_horizon", "seed", "threads"});
  if (!map.ok()) return;
  map.string("type", planner.type, Need::Optional);
  map.number("max_time", planner.maxTime, Need::Optional);
  map.unsignedInteger("max_iterations", planner.maxIterations, Need::Optional);
  map.number("bias", planner.bias, Need::Optional);
  map.number("robustness_threshold", planner.robustnessThreshold, Need::Optional);
  readInt(map, "confidence_samples", planner.confidenceSamples);
  readInt(map, "control_samples", planner.controlSamples);
  std::vector<long long> duration;
  if (map.integers("control_duration", duration, Need::Optional)) {
    if (duration.size() != 2) {
      map.reader().error(map.keyLocation("control_duration"), "planner.control_duration",
                         duration.empty()
                             ? "empty duration range; expected [min, max] propagation steps"
                             : "expected [min, max] propagation steps, got " +
                                   std::to_string(duration.size()) + " numbers");
    } else if (duration[0] < INT_MIN || duration[0] > INT_MAX || duration[1] < INT_MIN ||
               duration[1] > INT_MAX) {
      map.reader().error(map.keyLocation("control_duration"), "planner.control_duration",
                         "duration out of range");
    } else {
      planner.controlDuration = {{static_cast<int>(duration[0]), static_cast<int>(duration[1])}};
    }
  }
  map.number("velocity_scale", planner.velocityScale, Need::Optional);
  map.number("rotation_weight", planner.rotationWeight, Need::Optional);
  readInt(map, "steered_controls", planner.steeredControls);
  readInt(map, "goal_steered_controls", planner.goalSteeredControls);
  map.number("goal_bias", planner.goalBias, Need::Optional);
  map.number("push_bias", planner.pushBias, Need::Optional);
  map.number("arrangement_bias", planner.arrangementBias, Need::Optional);
  readInt(map, "approach_clearance", planner.approachClearance);
  readInt(map, "push_pad_inset", planner.pushPadInset);
  readInt(map, "validation_trials", planner.validationTrials);
  map.number("validation_success", planner.validationSuccess, Need::Optional);
  readInt(map, "path_confidence", planner.pathConfidence);
  readInt(map, "predicted_candidates", planner.predictedCandidates);
  map.number("coast_horizon", planner.coastHorizon, Need::Optional);
  map.unsignedInteger("seed", planner.seed, Need::Optional);
  readInt(map, "threads", planner.threads);
}

RunConfig loadRunImpl(const std::string& path, const std::vector<std::string>* engines) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec).lexically_normal();
  Reader reader(path, absolute.parent_path().string());
  const YAML::Node doc = detail::loadDocument(reader, path);
  if (reader.hasErrors()) throw Error(reader.takeDiagnostics());

  RunConfig run;
  run.sourcePath = absolute.string();
  // A scene file given where a run file belongs: one error that says so, not one per scene key.
  if (doc.IsMap() && !doc["scene"] && doc["robot"] && doc["objects"]) {
    reader.error(doc, "scene",
                 "this is a scene file; give a run file (configs/runs/*.yaml) whose scene: key names it");
    throw Error(reader.takeDiagnostics());
  }
  MapReader top(reader, doc, "",
                {"scene", "engine", "physics", "knowledge", "goal", "validity", "planner"});
  if (!top.ok()) throw Error(reader.takeDiagnostics());

  // The scene's own diagnostics name the scene file, so they are passed on unchanged.
  if (top.existingFile("scene", run.scenePath, Need::Required)) {
    try {
      run.scene = loadScene(run.scenePath);
    } catch (const Error& e) {
      for (const auto& d : e.diagnostics()) reader.add(d);
    }
  }
  if (top.string("engine", run.engine, Need::Optional) && engines &&
      std::find(engines->begin(), engines->end(), run.engine) == engines->end()) {
    std::string list;
    for (const auto& e : *engines) list += (list.empty() ? "" : ", ") + e;
    std::string message = "unknown or not compiled engine '" + run.engine +
                          "'; available: " + (list.empty() ? "none" : list);
    const std::string best = detail::closestMatch(run.engine, *engines);
    if (!best.empty()) message += "; did you mean '" + best + "'?";
    reader.error(top.keyLocation("engine"), "engine", message);
  }
  parsePhysics(top, run.physics);
  parseKnowledge(top, run.knowledge);
  parseGoal(top, run.goal);
  parseValidity(top, run.validity);
  parsePlanner(top, run.planner);

  for (auto d : validateRunParameters(run)) {
    if (reader.broken(d.key)) continue;  // already reported as unparsable
    const auto at = reader.locate(d.key);
    d.file = reader.file();
    d.line = at.line;
    d.column = at.column;
    reader.add(std::move(d));
  }
  if (reader.hasErrors()) throw Error(reader.takeDiagnostics());
  return run;
}

}  // namespace

const std::vector<std::string>& plannerTypes() {
  static const std::vector<std::string> types{"krrt", "rrt", "kpiece", "sst", "est", "pdst"};
  return types;
}

RunConfig loadRun(const std::string& path) { return loadRunImpl(path, nullptr); }

RunConfig loadRun(const std::string& path, const std::vector<std::string>& availableEngines) {
  return loadRunImpl(path, &availableEngines);
}

int yamlKeyLine(const std::string& path, const std::string& dottedKey) {
  if (!inputFileProblem(path).empty()) return 0;
  try {
    YAML::Node node = YAML::LoadFile(path);
    std::size_t start = 0;
    int line = 0;
    while (start <= dottedKey.size()) {
      const std::size_t dot = std::min(dottedKey.find('.', start), dottedKey.size());
      const std::string part = dottedKey.substr(start, dot - start);
      if (!node.IsMap()) return 0;
      YAML::Node next;
      for (auto it = node.begin(); it != node.end(); ++it) {
        if (it->first.IsScalar() && it->first.Scalar() == part) {
          line = it->first.Mark().line + 1;
          next = it->second;
          break;
        }
      }
      if (!next) return 0;
      node = next;
      start = dot + 1;
    }
    return line;
  } catch (const std::exception&) {
    return 0;
  }
}

bool isRunFile(const std::string& path) {
  if (!inputFileProblem(path).empty()) return false;
  try {
    const YAML::Node doc = YAML::LoadFile(path);
    return doc.IsMap() && doc["scene"];
  } catch (const std::exception&) {  // YAML errors, and reading a directory
    return false;
  }
}

std::vector<Diagnostic> validateRunParameters(const RunConfig& run) {
  std::vector<Diagnostic> out;
  auto add = [&](const std::string& key, const std::string& message) {
    Diagnostic d;
    d.file = run.sourcePath;
    d.key = key;
    d.message = message;
    out.push_back(std::move(d));
  };
  auto positive = [&](const std::string& key, double value, const char* unit) {
    if (!(std::isfinite(value) && value > 0.0))
      add(key, std::string("must be a positive number (") + unit + "), got " + formatGeneral(value));
  };
  auto unitInterval = [&](const std::string& key, double value) {
    if (!(value >= 0.0 && value <= 1.0)) add(key, "must lie in [0, 1], got " + formatGeneral(value));
  };

  if (run.engine.empty()) add("engine", "the engine name is empty");

  const auto& ph = run.physics;
  positive("physics.time_step", ph.timeStep, "s");
  // Beyond 0.1 s a rigid-body step cannot resolve a push at all; it is surely a unit mistake.
  if (std::isfinite(ph.timeStep) && ph.timeStep > 0.1)
    add("physics.time_step", "time step " + formatGeneral(ph.timeStep) + " s is too large (at most 0.1 s)");
  else if (std::isfinite(ph.timeStep) && ph.timeStep > 0.0 && ph.timeStep < kMinTimeStep)
    add("physics.time_step", "time step " + formatGeneral(ph.timeStep) + " s is too small (at least " + formatGeneral(kMinTimeStep) +
                                 " s: every planned second would take more than 10000 steps)");
  if (ph.solverIterations < 1)
    add("physics.solver_iterations",
        "must be at least 1, got " + std::to_string(ph.solverIterations));
  else if (ph.solverIterations > 10000)
    add("physics.solver_iterations", "at most 10000, got " + std::to_string(ph.solverIterations));
  positive("physics.max_speed", ph.maxSpeed, "m/s");
  // The speed beyond which a body counts as blown up: below the arm's own speeds every step of
  // every motion would be a blow-up.
  if (std::isfinite(ph.maxSpeed) && ph.maxSpeed > 0.0 && ph.maxSpeed < 1.0)
    add("physics.max_speed", "a blow-up speed of " + formatGeneral(ph.maxSpeed) +
                                 " m/s is below the arm's own speeds (at least 1 m/s; the default is 50)");
  positive("physics.motor_gain", ph.motorGain, "dimensionless");
  // A scale of the engines' own motor gains: far beyond them a gain times a zero position error
  // overflowed to NaN, and the scene's objects were reported blown up.
  if (std::isfinite(ph.motorGain) && ph.motorGain > kMaxMotorGain)
    add("physics.motor_gain", "a scale of the engine's motor gains; at most " + formatGeneral(kMaxMotorGain) + ", got " +
                                  formatGeneral(ph.motorGain));

  if (run.knowledge.ontology.empty()) add("knowledge.ontology", "no ontology file given");
  if (run.knowledge.rules.empty()) add("knowledge.rules", "no rules file given");

  const auto& g = run.goal;
  positive("goal.position_tolerance", g.positionTolerance, "m");
  // R_goal puts the TCP within this of the target's centre: a metre is no longer at the target.
  if (std::isfinite(g.positionTolerance) && g.positionTolerance > 1.0)
    add("goal.position_tolerance", "must be at most 1 m (the TCP's distance from the target's centre), got " +
                                       formatGeneral(g.positionTolerance));
  positive("goal.orientation_tolerance", g.orientationTolerance, "rad");
  if (std::isfinite(g.orientationTolerance) && g.orientationTolerance > M_PI)
    add("goal.orientation_tolerance", "must be at most pi rad, got " + formatGeneral(g.orientationTolerance));
  positive("goal.uncertainty_sigmas", g.uncertaintySigmas, "standard deviations");

  const auto& v = run.validity;
  positive("validity.contact_velocity_threshold", v.contactVelocityThreshold, "m/s");
  positive("validity.target_move_tolerance", v.targetMoveTolerance, "m");
  positive("validity.fall_height", v.fallHeight, "m");
  // Beyond a metre below the top an object is on the floor: the rule could never fire.
  if (std::isfinite(v.fallHeight) && v.fallHeight > 1.0)
    add("validity.fall_height", "must be at most 1 m (below the table top), got " + formatGeneral(v.fallHeight));
  if (std::isfinite(v.targetMoveTolerance) && v.targetMoveTolerance > 1.0)
    add("validity.target_move_tolerance", "must be at most 1 m, got " + formatGeneral(v.targetMoveTolerance));
  if (!(std::isfinite(v.tiltLimit) && v.tiltLimit >= 0.0))
    add("validity.tilt_limit", "must be a finite number >= 0 (rad; 0 = off), got " + formatGeneral(v.tiltLimit));
  else if (v.tiltLimit > M_PI)
    add("validity.tilt_limit", "must be at most pi rad, got " + formatGeneral(v.tiltLimit));
  // Larger margins leave the arm no room: 0.5 rad of every joint's range, 0.1 m around every link.
  if (!(std::isfinite(v.jointLimitMargin) && v.jointLimitMargin >= 0.0 && v.jointLimitMargin <= 0.5))
    add("validity.joint_limit_margin", "must be a number in [0, 0.5] (rad; 0 = off), got " + formatGeneral(v.jointLimitMargin));
  if (!(std::isfinite(v.selfClearance) && v.selfClearance >= 0.0 && v.selfClearance <= 0.1))
    add("validity.self_clearance", "must be a number in [0, 0.1] (m; 0 = off), got " + formatGeneral(v.selfClearance));

  const auto& p = run.planner;
  if (std::find(plannerTypes().begin(), plannerTypes().end(), p.type) == plannerTypes().end()) {
    std::string message = "unknown planner type '" + p.type + "'";
    const std::string best = detail::closestMatch(p.type, plannerTypes());
    message += best.empty() ? "; expected krrt, rrt, kpiece, sst, est or pdst"
                            : "; did you mean '" + best + "'?";
    add("planner.type", message);
  }
  positive("planner.max_time", p.maxTime, "s");
  // The bound of `kpmp plan --time` and a sweep's time_limit (115 days).
  if (std::isfinite(p.maxTime) && p.maxTime > 1e7)
    add("planner.max_time", "must be at most 1e7 s, got " + formatGeneral(p.maxTime));
  unitInterval("planner.bias", p.bias);
  // An edge is kept when its confidence c > R_threshold (Alg. 4), so R = 1 would keep none.
  if (!(p.robustnessThreshold >= 0.0 && p.robustnessThreshold < 1.0))
    add("planner.robustness_threshold",
        "must lie in [0, 1) (an edge is kept when its confidence exceeds it), got " + formatGeneral(p.robustnessThreshold));
  // Upper bounds as for a sweep's set/vary and kpmp plan --set (core/run_parameters.cpp): beyond them a run cannot finish
  // (each confidence sample and control is a simulation) or its buffers cannot be allocated.
  if (p.confidenceSamples < 1)
    add("planner.confidence_samples",
        "the confidence index needs at least 1 sample, got " + std::to_string(p.confidenceSamples));
  else if (p.confidenceSamples > 1000)
    add("planner.confidence_samples", "at most 1000 samples, got " + std::to_string(p.confidenceSamples));
  if (p.controlSamples < 1)
    add("planner.control_samples", "direct control sampling needs at least 1 control, got " +
                                       std::to_string(p.controlSamples));
  else if (p.controlSamples > 1000)
    add("planner.control_samples", "at most 1000 controls, got " + std::to_string(p.controlSamples));
  const auto [dmin, dmax] = p.controlDuration;
  if (dmin < 1)
    add("planner.control_duration",
        "a control lasts at least 1 propagation step, got minimum " + std::to_string(dmin));
  else if (dmin > dmax)
    add("planner.control_duration", "reversed duration range [" + std::to_string(dmin) + ", " +
                                        std::to_string(dmax) + "]; expected [min, max]");
  else if (dmax > kMaxControlSteps)
    add("planner.control_duration", "a control of " + std::to_string(dmax) + " steps is too long (at most " +
                                        std::to_string(kMaxControlSteps) + " propagation steps)");
  else if (std::isfinite(ph.timeStep) && ph.timeStep > 0.0 && dmax * ph.timeStep > kMaxControlSeconds)
    add("planner.control_duration", "a control of " + std::to_string(dmax) + " steps lasts " +
                                        formatGeneral(dmax * ph.timeStep) + " s; at most " + formatGeneral(kMaxControlSeconds) +
                                        " s (" + std::to_string(static_cast<long long>(kMaxControlSeconds / ph.timeStep)) +
                                        " steps of physics.time_step)");
  if (!(std::isfinite(p.velocityScale) && p.velocityScale > 0.0 && p.velocityScale <= 1.0))
    add("planner.velocity_scale", "must lie in (0, 1], got " + formatGeneral(p.velocityScale));
  if (!(std::isfinite(p.rotationWeight) && p.rotationWeight >= 0.0))
    add("planner.rotation_weight",
        "must be a finite number >= 0 (m/rad), got " + formatGeneral(p.rotationWeight));
  // A metre per 1e-3 rad already ranks poses by orientation alone; far beyond, distances
  // overflowed to inf and nearest-node selection broke down.
  else if (p.rotationWeight > kMaxRotationWeight)
    add("planner.rotation_weight", "at most " + formatGeneral(kMaxRotationWeight) + " m/rad, got " + formatGeneral(p.rotationWeight));
  if (p.steeredControls < 0)
    add("planner.steered_controls", "must be >= 0, got " + std::to_string(p.steeredControls));
  if (p.goalSteeredControls < 0)
    add("planner.goal_steered_controls",
        "must be >= 0, got " + std::to_string(p.goalSteeredControls));
  if (p.steeredControls >= 0 && p.goalSteeredControls >= 0 && p.controlSamples >= 1 &&
      p.steeredControls + p.goalSteeredControls > p.controlSamples)
    add(p.goalSteeredControls > 0 ? "planner.goal_steered_controls" : "planner.steered_controls",
        "steered_controls + goal_steered_controls = " +
            std::to_string(p.steeredControls + p.goalSteeredControls) +
            " exceeds control_samples = " + std::to_string(p.controlSamples));
  unitInterval("planner.goal_bias", p.goalBias);
  unitInterval("planner.push_bias", p.pushBias);
  unitInterval("planner.arrangement_bias", p.arrangementBias);
  if (p.approachClearance != 0 && p.approachClearance != 1)
    add("planner.approach_clearance",
        "must be 0 (arrangements drawn uniformly) or 1 (among those leaving room for the hand when the start does not), got " +
            std::to_string(p.approachClearance));
  if (p.pushPadInset != 0 && p.pushPadInset != 1)
    add("planner.push_pad_inset",
        "must be 0 (push contacts anywhere in a manipulation region) or 1 (the finger pads' half height inside it), got " +
            std::to_string(p.pushPadInset));
  if (p.validationTrials < 0)
    add("planner.validation_trials", "must be >= 0 (0 = no plan validation), got " +
                                         std::to_string(p.validationTrials));
  else if (p.validationTrials > 10000)
    add("planner.validation_trials", "at most 10000 replays, got " + std::to_string(p.validationTrials));
  unitInterval("planner.validation_success", p.validationSuccess);
  if (p.pathConfidence != 0 && p.pathConfidence != 1)
    add("planner.path_confidence",
        "must be 0 (per-edge trials, the paper) or 1 (trials carried along the path), got " +
            std::to_string(p.pathConfidence));
  if (p.predictedCandidates != 0 && p.predictedCandidates != 1)
    add("planner.predicted_candidates",
        "must be 0 (propagate all k controls, the paper) or 1 (in predicted order until one is valid), got " +
            std::to_string(p.predictedCandidates));
  if (!(p.coastHorizon >= 0.0 && p.coastHorizon <= 10.0))
    add("planner.coast_horizon",
        "must be from 0 (off) to 10 s of coasting a node's moving objects with the arm stopped, got " +
            formatGeneral(p.coastHorizon));
  if (p.threads < 1 || p.threads > kMaxThreads)
    add("planner.threads", "must be from 1 to " + std::to_string(kMaxThreads) + ", got " + std::to_string(p.threads));
  return out;
}

}  // namespace kpmp
