// kpmp check FILE...: validate scene, run and sweep files, report every problem of every file,
// and print a readable summary of each good one.
#include <CLI/CLI.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "apps/kpmp/commands.h"
#include "core/body_table.h"
#include "core/decimal.h"
#include "core/error.h"
#include "core/input_file.h"
#ifdef KPMP_CLI_PLAN
#include "planner/goal_region.h"
#include "planner/plan_run.h"
#endif
#ifdef KPMP_CLI_KNOWLEDGE
#include "knowledge/reasoner.h"
#endif
#include "core/run_config.h"
#include "core/scene.h"
#include "engines/builtin.h"
#ifdef KPMP_CLI_BENCH
#include "bench/runner.h"
#include "bench/sweep.h"
#endif

namespace kpmp::cli {

namespace {

std::string num(double value, int digits = 3) {
  // Print tiny values as 0 rather than "-0.000".
  if (std::abs(value) < 0.5 * std::pow(10.0, -digits)) value = 0.0;
  char buffer[64];
  // A huge value (a 1e300 kg static base) in exponent form, not 300 digits.
  std::snprintf(buffer, sizeof buffer, std::abs(value) < 1e9 ? "%.*f" : "%.*g", digits, value);
  return buffer;
}

std::string deg(double rad, int digits = 1) { return num(rad * 180.0 / M_PI, digits); }

std::string vec(const Vec3& v, int digits = 3) {
  return "(" + num(v.x(), digits) + ", " + num(v.y(), digits) + ", " + num(v.z(), digits) + ")";
}

std::string pose(const Pose& p) {
  const Vec3 rpy = p.rpy();
  return "xyz " + vec(p.position) + " m, rpy " + vec(rpy) + " rad";
}

std::string shape(const Shape& s) {
  switch (s.type) {
    case ShapeType::Box:
      return "box " + num(s.size.x()) + " x " + num(s.size.y()) + " x " + num(s.size.z()) + " m";
    case ShapeType::Cylinder:
      return "cylinder r " + num(s.radius) + " h " + num(s.length) + " m";
    case ShapeType::Capsule:
      return "capsule r " + num(s.radius) + " h " + num(s.length) + " m";
    case ShapeType::Sphere:
      return "sphere r " + num(s.radius) + " m";
  }
  return "?";
}

const char* jointType(JointType t) {
  switch (t) {
    case JointType::Fixed:
      return "fixed";
    case JointType::Revolute:
      return "revolute";
    case JointType::Continuous:
      return "continuous";
    case JointType::Prismatic:
      return "prismatic";
  }
  return "?";
}

std::string pad(std::string text, std::size_t width) {
  if (text.size() < width) text.append(width - text.size(), ' ');
  return text;
}

void printScene(const SceneDescription& scene, std::ostream& out) {
  out << "  scene '" << scene.name << "' (" << scene.sourcePath << ")\n";
  const auto& t = scene.table;
  out << "  table: " << num(t.size.x()) << " x " << num(t.size.y()) << " x " << num(t.size.z())
      << " m at " << vec(t.pose.position) << ", top at z = " << num(t.topHeight())
      << " m, friction " << num(t.friction, 2) << "\n";
  out << "  gravity " << vec(scene.gravity, 2) << " m/s^2; uncertainty: position sigma "
      << num(scene.uncertainty.positionSigma) << " m, yaw sigma " << num(scene.uncertainty.yawSigma)
      << " rad (" << deg(scene.uncertainty.yawSigma) << " deg)\n";

  const BodyTable bodies(scene);
  out << "  bodies (" << bodies.size() << ", engine order):\n";
  out << "    " << pad("id", 4) << pad("name", 22) << pad("role", 15) << pad("shape", 34)
      << pad("mass kg", 9) << pad("mu", 6) << "pose\n";
  const auto state = initialState(scene, bodies);
  for (std::size_t id = 0; id < bodies.size(); ++id) {
    const auto& b = bodies.all()[id];
    std::string shapeText;
    std::string mass = "-";
    std::string friction;
    std::string objectClass;
    if (b.role == BodyRole::Table) {
      shapeText = shape(Shape::box(t.size));
      friction = num(t.friction, 2);
    } else if (b.objectIndex >= 0) {
      const auto& o = scene.objects[static_cast<std::size_t>(b.objectIndex)];
      shapeText = shape(o.shape);
      if (o.role != BodyRole::Fixed) mass = num(o.mass);
      friction = num(o.friction, 2);
      if (!o.objectClass.empty()) objectClass = ", class " + o.objectClass;
    } else if (b.linkIndex >= 0 && scene.robotModel) {
      const auto& link = scene.robotModel->links()[static_cast<std::size_t>(b.linkIndex)];
      shapeText = link.collisions.empty() ? "no collision" : shape(link.collisions.front().shape);
      if (link.collisions.size() > 1)
        shapeText += " +" + std::to_string(link.collisions.size() - 1);
      if (link.inertial) mass = num(link.inertial->mass);
      friction = num(scene.robot.friction, 2);
    }
    out << "    " << pad(std::to_string(id), 4) << pad(b.name, 22) << pad(toString(b.role), 15)
        << pad(shapeText, 34) << pad(mass, 9) << pad(friction, 6) << pose(state.bodies[id].pose)
        << (b.isStatic ? " (static)" : "") << objectClass << "\n";
  }

  if (!scene.robotModel) return;
  const auto& robot = *scene.robotModel;
  out << "  robot '" << robot.name() << "' from " << scene.robot.urdfPath << "\n";
  out << "    base pose " << pose(scene.robot.basePose) << ", link friction "
      << num(scene.robot.friction, 2) << "\n";
  out << "    arm joints (" << robot.dof() << "):\n";
  out << "      " << pad("joint", 18) << pad("type", 11) << pad("axis", 22) << pad("limits rad", 20)
      << pad("limits deg", 18) << pad("vel rad/s (deg/s)", 20) << pad("effort Nm", 11)
      << "initial rad (deg)\n";
  for (std::size_t i = 0; i < robot.dof(); ++i) {
    const auto& j = robot.joints()[static_cast<std::size_t>(robot.armJoints()[i])];
    const double q = i < scene.robot.initialJoints.size() ? scene.robot.initialJoints[i] : 0.0;
    out << "      " << pad(j.name, 18) << pad(jointType(j.type), 11) << pad(vec(j.axis, 2), 22)
        << pad("[" + num(j.limits.lower) + ", " + num(j.limits.upper) + "]", 20)
        << pad("[" + deg(j.limits.lower, 0) + ", " + deg(j.limits.upper, 0) + "]", 18)
        << pad(num(j.limits.velocity) + " (" + deg(j.limits.velocity, 0) + ")", 20)
        << pad(num(j.limits.effort, 1), 11) << num(q) << " (" << deg(q) << ")\n";
  }
  for (int index : robot.fingerJoints()) {
    const auto& j = robot.joints()[static_cast<std::size_t>(index)];
    out << "    finger joint " << j.name << ": [" << num(j.limits.lower) << ", "
        << num(j.limits.upper) << "] m, " << num(j.limits.velocity) << " m/s, "
        << num(j.limits.effort, 1) << " N\n";
  }
  const double finger = robot.fingerPositionForOpening(scene.robot.gripperOpening);
  out << "    gripper opening " << num(scene.robot.gripperOpening) << " m (finger joints at "
      << num(finger, 4) << " m)\n";
  const int ee = robot.findLink(scene.robot.endEffector);
  out << "    end-effector frame '" << scene.robot.endEffector << "'";
  if (ee >= 0 && scene.robot.initialJoints.size() == robot.dof()) {
    const Pose p = robot.linkPose(ee, scene.robot.basePose, scene.robot.initialJoints, finger);
    const Mat3 r = p.rotation();
    out << ", initial pose " << pose(p) << "\n      approach (z) " << vec(r.col(2))
        << ", closing (y) " << vec(r.col(1));
  }
  out << "\n";
}

void printRun(const RunConfig& run, std::ostream& out) {
  out << "  engine " << run.engine << "\n";
  const auto& ph = run.physics;
  out << "  physics: time step " << ph.timeStep << " s, " << ph.solverIterations
      << " solver iterations, max speed " << ph.maxSpeed << ", motor gain " << ph.motorGain << "\n";
  out << "  knowledge: ontology " << run.knowledge.ontology << "\n             rules "
      << run.knowledge.rules << "\n";
  if (!run.knowledge.individuals.empty())
    out << "             individuals " << run.knowledge.individuals << "\n";
  const auto& g = run.goal;
  out << "  goal: position tolerance " << g.positionTolerance << " m, orientation tolerance "
      << g.orientationTolerance << " rad, " << g.uncertaintySigmas << " sigma in the aperture\n";
  const auto& v = run.validity;
  out << "  validity: contact velocity <= " << v.contactVelocityThreshold
      << " m/s, target moves <= " << v.targetMoveTolerance << " m, fall height " << v.fallHeight
      << " m, tilt limit " << v.tiltLimit << " rad, joint limit margin " << v.jointLimitMargin
      << " rad, self-clearance " << v.selfClearance << " m\n";
  const auto& p = run.planner;
  out << "  planner " << p.type << ": max time " << p.maxTime << " s, max iterations "
      << (p.maxIterations == 0 ? std::string("unlimited") : std::to_string(p.maxIterations))
      << ", bias B " << p.bias << ", R_threshold " << p.robustnessThreshold << "\n"
      << "    confidence samples n " << p.confidenceSamples << ", control samples k "
      << p.controlSamples << ", duration [" << p.controlDuration[0] << ", " << p.controlDuration[1]
      << "] steps (" << p.controlDuration[0] * ph.timeStep << "-"
      << p.controlDuration[1] * ph.timeStep << " s)\n"
      << "    velocity scale " << p.velocityScale << ", rotation weight " << p.rotationWeight
      << " m/rad, seed " << p.seed << ", threads " << p.threads << "\n"
      << "    steered controls " << p.steeredControls << " towards p_rand, "
      << p.goalSteeredControls << " towards R_goal, goal bias " << p.goalBias << ", push bias "
      << p.pushBias << (p.pushPadInset ? " (contact heights the pads' half height inside the region)" : "")
      << ", arrangement bias " << p.arrangementBias
      << (p.approachClearance ? " (with approach clearance)" : " (arrangements drawn uniformly)") << "\n"
      << "    plan validation: " << (p.validationTrials > 0 ? std::to_string(p.validationTrials) + " replays, >= " +
                                                           std::to_string(p.validationSuccess) + " to pass"
                                                     : std::string("off")) << "\n"
      << "    confidence trials: "
      << (p.pathConfidence ? "carried along the path (c = survivors / n)" : "drawn per edge from U_E (the paper)")
      << "\n"
      << "    control search: "
      << (p.predictedCandidates ? "in predicted order until one is valid" : "all k propagated (the paper)") << "\n"
      << "    coasting: "
      << (p.coastHorizon > 0 ? "a node's moving objects coasted up to " + formatGeneral(p.coastHorizon) + " s with the arm stopped"
                             : std::string("off (the paper)"))
      << "\n";
}

std::string lowerExtension(const std::string& path) {
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return extension;
}

// The file's first character that is not white space ('\0' if none, or if it cannot be read).
char firstNonSpace(const std::string& path) {
  if (!inputFileProblem(path).empty()) return '\0';
  std::ifstream in(path, std::ios::binary);
  char c = 0;
  while (in.get(c) && std::isspace(static_cast<unsigned char>(c))) {
  }
  return in ? c : '\0';
}

// A URDF by its name or, for a robot description under another name, by its first character:
// YAML cannot begin with '<', so nothing `kpmp check` reads as YAML is taken for one.
bool isUrdfFile(const std::string& path) { return lowerExtension(path) == ".urdf" || firstNonSpace(path) == '<'; }

// Files kpmp reads elsewhere: checked as YAML or URDF, they would fail with errors about keys
// or elements that say nothing of the mix-up. "" for a file `kpmp check` reads.
std::string notCheckedHere(const std::string& path) {
  const std::string extension = lowerExtension(path);
  if (extension == ".owl" || extension == ".rdf")
    return "an ontology (OWL) file: check the run file that names it (kpmp check RUN.yaml, or kpmp knowledge "
           "RUN.yaml to see what the reasoning makes of it)";
  if (extension == ".pl" || extension == ".pro")
    return "a Prolog rules file: check the run file that names it (kpmp check RUN.yaml, or kpmp knowledge RUN.yaml)";
  if (extension == ".json" && firstNonSpace(path) == '{')
    return "a JSON file (a plan written by kpmp plan --out?): kpmp execute reads plans, and checks them as it "
           "loads them; kpmp check reads scene, run, sweep and URDF files";
  return "";
}

void printRobotModel(const RobotModel& robot, std::ostream& out) {
  double mass = 0.0;
  for (const auto& link : robot.links())
    if (link.inertial) mass += link.inertial->mass;
  out << "  robot '" << robot.name() << "': " << robot.links().size() << " links, "
      << robot.joints().size() << " joints, total mass " << num(mass) << " kg\n";
  out << "    arm joints (" << robot.dof() << "):";
  for (int j : robot.armJoints()) out << " " << robot.joints()[static_cast<std::size_t>(j)].name;
  out << "\n    finger joints (" << robot.fingerJoints().size() << "):";
  for (int j : robot.fingerJoints()) out << " " << robot.joints()[static_cast<std::size_t>(j)].name;
  out << "\n";
}

bool isSweepFile(const std::string& path) {
  if (!inputFileProblem(path).empty()) return false;
  try {
    const YAML::Node doc = YAML::LoadFile(path);
    return doc.IsMap() && doc["runs"] && !doc["scene"];
  } catch (const std::exception&) {  // YAML errors, and reading a directory
    return false;
  }
}

#ifdef KPMP_CLI_BENCH
using bench::ExperimentSpec;
using bench::RunSpec;
using bench::SweepSpec;
using bench::loadSweep;

/// Everything `kpmp bench` would reject, found before a long sweep starts: the sweep file, every
/// run file it names, and every run's overrides applied to its run file.
void checkSweep(const std::string& file, const std::vector<std::string>& engines, bool quiet) {
  const SweepSpec sweep = loadSweep(file, engines);
  const EngineRegistry registry = builtinEngines();
  if (auto problems = bench::sweepRunProblems(sweep, engines, &registry); !problems.empty()) throw Error(problems);
  const std::vector<RunSpec> runs = sweep.expand();
  if (quiet) return;
  std::cout << file << ": sweep OK\n  sweep '" << sweep.name << "': " << runs.size() << " runs, "
            << sweep.experiments.size() << " experiment" << (sweep.experiments.size() == 1 ? "" : "s")
            << ", executions in";
  for (const auto& e : sweep.executionEngines()) std::cout << " " << e;
  std::cout << "\n";
  for (const ExperimentSpec& x : sweep.experiments) {
    std::size_t n = 0;
    for (const RunSpec& r : runs) n += r.experiment == x.name ? 1 : 0;
    std::cout << "  experiment " << x.name << ": " << n << " runs (" << x.runFiles.size() << " run files x "
              << x.engines.size() << " engines x " << x.planners.size() << " planners x " << x.seeds.size()
              << " seeds";
    for (const auto& [key, values] : x.vary) std::cout << " x " << values.size() << " " << key;
    std::cout << "), time limit ";
    if (x.timeLimit > 0)
      std::cout << x.timeLimit << " s";
    else
      std::cout << "from the run files";
    std::cout << ", " << x.execution.trials << " executions per plan\n";
  }
}
#endif

}  // namespace

CommandRunner addCheckCommand(CLI::App& app) {
  auto files = std::make_shared<std::vector<std::string>>();
  auto quiet = std::make_shared<bool>(false);
  auto* sub = app.add_subcommand(
      "check", "Validate scene, run, sweep and URDF files; report every error, print a summary of each");
  sub->add_option("files", *files,
                  "scene, run or sweep YAML files (a run file has a 'scene:' key, a sweep file a 'runs:' key), or URDF files")
      ->required();
  sub->add_flag("-q,--quiet", *quiet, "print only errors");
  return [files, quiet]() {
    const auto engines = builtinEngines().names();
    int bad = 0;
    for (const auto& file : *files) {
      try {
        if (const std::string other = notCheckedHere(file); !other.empty()) {
          throw Error(Diagnostic{file, 0, 0, "", other});
        } else if (isSweepFile(file)) {
#ifdef KPMP_CLI_BENCH
          checkSweep(file, engines, *quiet);
#else
          throw Error(file + ": a sweep file, and this kpmp was built without the benchmark runner");
#endif
        } else if (isRunFile(file)) {
          const RunConfig run = loadRun(file, engines);
#ifdef KPMP_CLI_PLAN
          std::optional<StartReport> start;
#endif
#ifdef KPMP_CLI_PLAN
          // What `kpmp plan` would stop on before planning: an R_goal that holds no pose.
          if (auto problems = goalRegionProblems(run); !problems.empty()) throw Error(std::move(problems));
#endif
#ifdef KPMP_CLI_KNOWLEDGE
          // And the reasoning: ontology, individuals and rules errors (`kpmp knowledge` shows K_m).
          ReasonerOptions reasoning;
          reasoning.exitOnOverrun = true;  // a command never hangs on bad rules
          const ManipulationKnowledge km = reason(run, reasoning);
#ifdef KPMP_CLI_PLAN
          // And the start state as `kpmp plan` sees it, in the run's engine.
          start = checkStartState(run, km, builtinEngines());
#endif
#endif
          if (!*quiet) {
            std::cout << file << ": run OK\n";
            printRun(run, std::cout);
            printScene(*run.scene, std::cout);
#ifdef KPMP_CLI_PLAN
            if (start)
              std::cout << "  start: "
                        << (start->approachOpen ? "the hand fits at R_goal with the objects where they are"
                            : start->approachOpenPastFixed
                                ? "the objects stand where the hand must be at every pre-grasp heading: "
                                  "KRRT has to push first"
                                : "fixed objects or the table stand where the hand must be at every pre-grasp "
                                  "heading: no push can clear them, so a plan is unlikely")
                        << " (planner/approach_clearance.h)\n";
#endif
          }
#ifdef KPMP_CLI_PLAN
#ifdef KPMP_CLI_KNOWLEDGE
          if (*quiet && start && !start->approachOpenPastFixed)
            std::cerr << "note: " << file << ": fixed objects or the table stand where the hand must be at every "
                      << "pre-grasp heading (R_goal's centre poses): no push can clear them\n";
#endif
          // Not an error (R_goal holds poses), but a plan is unlikely: say so even with --quiet.
          if (const std::string narrow = narrowGoalNote(run); !narrow.empty())
            std::cerr << "note: " << file << ": " << narrow << "\n";
#endif
        } else if (isUrdfFile(file)) {
          const auto robot = RobotModel::loadUrdf(file);
          if (!*quiet) {
            std::cout << file << ": URDF OK\n";
            printRobotModel(*robot, std::cout);
          }
        } else {
          const SceneHandle scene = loadScene(file);
          if (!*quiet) {
            std::cout << file << ": scene OK\n";
            printScene(*scene, std::cout);
          }
        }
      } catch (const Error& e) {
        ++bad;
        for (const auto& d : e.diagnostics()) std::cerr << d.format() << '\n';
        std::cerr << file << ": " << e.diagnostics().size() << " error"
                  << (e.diagnostics().size() == 1 ? "" : "s") << "\n";
      }
    }
    if (files->size() > 1 || bad > 0)
      std::cout << "checked " << files->size() << " file" << (files->size() == 1 ? "" : "s") << ": "
                << files->size() - static_cast<std::size_t>(bad) << " good, " << bad << " bad\n";
    return bad > 0 ? kExitBadInput : kExitOk;
  };
}

}  // namespace kpmp::cli
