// A run file: which scene, which engine, and how to plan in it (configs/runs/*.yaml).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/physics_world.h"
#include "core/scene.h"

namespace kpmp {

struct KnowledgeConfig {
  std::string ontology;     ///< absolute path of the TBox (OWL, RDF/XML)
  std::string rules;        ///< absolute path of the Prolog rules (Alg. 1 predicates)
  std::string individuals;  ///< optional OWL file with the scene's individuals; empty = from YAML

  /// The three files by name ("ontology", "rules", "individuals"), each path possibly empty.
  std::array<std::pair<const char*, const std::string*>, 3> files() const {
    return {{{"ontology", &ontology}, {"rules", &rules}, {"individuals", &individuals}}};
  }
};

/// Pre-grasp goal region R_goal (paper Alg. 4 line 2).
struct GoalConfig {
  double positionTolerance = 0.02;     ///< m, TCP distance to the target's grasp axis centre
  double orientationTolerance = 0.35;  ///< rad, closing axis away from horizontal / approach
  double uncertaintySigmas = 2.0;      ///< the target's k-sigma region must fit the aperture
};

/// Validity-checker thresholds (paper Sec. 4.2).
struct ValidityConfig {
  double contactVelocityThreshold = 0.3;  ///< m/s, max robot-object approach speed at contact
  double targetMoveTolerance = 0.01;      ///< m, max displacement of the target
  double fallHeight = 0.02;               ///< m, an object this far below the table top fell
  /// rad; > 0: an object tilted this far from its resting orientation toppled (counted as
  /// fallen), e.g. 0.6, past the tipping angle of a can twice as tall as wide (27 deg) and short of
  /// a cube's (45 deg). 0 = off, the paper's validity (an object only falls off the table).
  double tiltLimit = 0.0;
  /// rad (extension; 0 = off, the paper): planning keeps every arm joint this far inside its
  /// URDF limits (a joint that starts closer may not move further out), so an open-loop replay
  /// that drifts from the plan does not run into a limit; e.g. 0.02.
  double jointLimitMargin = 0.0;
  /// m (extension; 0 = off, the paper): planning keeps robot bodies that may collide this far
  /// apart (a pair that starts closer is not checked), for the same reason; e.g. 0.005. Off by
  /// default: on the planner table it cut the replays' self-collisions by three quarters, but
  /// their plans failed as often by other means (planner/README.md, "Why the margins exist").
  double selfClearance = 0.0;
};

/// Upper bound of planner.threads (and of --threads, --jobs): a worker owns a world clone, and
/// far more threads than cores only costs memory and start-up time.
constexpr int kMaxThreads = 256;

/// s of motion one control may last (planner.control_duration's maximum x physics.time_step):
/// longer motions are no longer pushes but whole trajectories, which the tree cannot refine.
constexpr double kMaxControlSeconds = 60.0;
/// Longest control in propagation steps (planner.control_duration's maximum). T_max is also
/// looked at inside a propagation (kInterruptSteps), so this bounds a control's cost, not the
/// time limit's precision.
constexpr int kMaxControlSteps = 10000;
/// Shortest physics.time_step (s): 10 kHz, beyond which no planning budget covers a motion.
constexpr double kMinTimeStep = 1e-4;

/// KRRT and baseline parameters; names in comments are the paper's.
struct PlannerConfig {
  std::string type = "krrt";          ///< krrt | rrt | kpiece | sst | est | pdst
  double maxTime = 60.0;              ///< s, T_max
  std::uint64_t maxIterations = 0;    ///< 0 = unlimited; a budget makes tests deterministic
  double bias = 0.3;                  ///< B, probability of sampling p_rand in the target region
  double robustnessThreshold = 0.6;   ///< R_threshold, in [0, 1]
  int confidenceSamples = 10;         ///< n, trials of the confidence index (Alg. 2)
  int controlSamples = 10;            ///< k, controls tried by direct control sampling
  std::array<int, 2> controlDuration{{5, 40}};  ///< [min, max] propagation steps per control
  double velocityScale = 0.5;         ///< fraction of the URDF velocity limits used by controls
  double rotationWeight = 0.2;        ///< w, m per rad in the end-effector pose distance
  /// Extensions of the paper's Alg. 4 (0 = the paper; see planner/krrt.h KrrtSettings):
  int steeredControls = 1;      ///< of the k controls, this many steered towards p_rand
  int goalSteeredControls = 1;  ///< of the k controls, this many steered towards R_goal
  double goalBias = 0.0;        ///< probability of p_rand = an R_goal centre pose
  double pushBias = 0.4;        ///< probability of p_rand = a push through a manipulation region
  double arrangementBias = 0.6; ///< probability of E_near from one object arrangement's nodes
  int approachClearance = 1;    ///< 1: with a blocked start, that draw among the arrangements leaving room for the hand
  int pushPadInset = 0;         ///< 1: push contact heights drawn the finger pads' half height inside the region
  int validationTrials = 0;     ///< open-loop replays of a goal-reaching path before accepting it
  double validationSuccess = 0.5;  ///< fraction of those replays that must succeed
  int pathConfidence = 0;       ///< 1: the n trials are carried along the path (c = survivors / n)
  int predictedCandidates = 1;  ///< 1: controls propagated in predicted order until one is valid
  double coastHorizon = 0.0;    ///< s: a node's moving objects coasted this long with the arm stopped (0 = off)
  std::uint64_t seed = 1;
  int threads = 2;
};

struct RunConfig {
  std::string sourcePath;  ///< absolute path of the run file
  std::string scenePath;   ///< absolute
  SceneHandle scene;
  std::string engine = "ode";
  PhysicsOptions physics;
  KnowledgeConfig knowledge;
  GoalConfig goal;
  ValidityConfig validity;
  PlannerConfig planner;
};

/// Loads a run file and the scene it names, validating both. Throws Error with every problem.
/// The planner.type values: KRRT and the OMPL baselines.
const std::vector<std::string>& plannerTypes();

RunConfig loadRun(const std::string& path);

/// As loadRun, and also reports an `engine:` that is not one of `availableEngines` (with its
/// line), so a caller that knows the compiled engines gets every problem in one pass. core/
/// itself knows no engine names.
RunConfig loadRun(const std::string& path, const std::vector<std::string>& availableEngines);

/// True when the file is a YAML mapping with a top-level `scene:` key, i.e. a run file rather
/// than a scene file. False for scene files and for files that do not parse (load them to get
/// the errors).
bool isRunFile(const std::string& path);

/// Semantic checks of the planner/physics parameters (ranges), as diagnostics without a line.
std::vector<Diagnostic> validateRunParameters(const RunConfig& run);

/// The 1-based line of a dotted key ("goal.uncertainty_sigmas") in a YAML file, or 0 if the file
/// cannot be read or lacks the key: for problems found after loading (e.g. an empty R_goal).
int yamlKeyLine(const std::string& path, const std::string& dottedKey);

}  // namespace kpmp
