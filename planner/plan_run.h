// The planner's public facade: plan a run, write/read the plan file, execute a plan under
// perturbed initial poses. No OMPL or Boost header leaks from here (the OMPL glue lives in
// planner/*.cpp and planner/detail/), so the CLI and bench/ compile against plain C++ data.
//
// Thread-safety: every function here is re-entrant; planRun/executePlan create their own worlds
// (from the registry in the options) and their own worker threads, and touch no global state.
// Determinism: for the same RunConfig, ManipulationKnowledge, engine and seed, planRun returns
// the same Plan (bit-identical controls, confidences and state hashes) whatever `threads` is, and
// executePlan returns the same report whatever `threads` is.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/engine_registry.h"
#include "core/run_config.h"
#include "core/types.h"
#include "core/world_state.h"
#include "knowledge/manipulation_knowledge.h"

namespace kpmp {

/// Why a state was rejected by the knowledge-based validity checker (paper Sec. 4.2), or why an
/// execution trial failed. Stable names (toString) are used in plan files, statistics and the CLI.
enum class Validity : int {
  Valid = 0,
  RobotHitFixed,              ///< robot touched a fixed object or the table
  RobotHitTarget,             ///< robot touched the target
  OutsideManipulationRegion,  ///< robot touched a manipulatable object outside its regions
  ContactTooFast,             ///< robot approached a manipulatable object above the threshold
  ObjectHitTarget,            ///< a manipulatable object touched the target
  ObjectFell,                 ///< an object left the table top (xy outside it or below it), or toppled (validity.tilt_limit)
  TargetMoved,                ///< the target moved beyond validity.target_move_tolerance
  JointLimit,                 ///< an arm joint outside its URDF limits
  SelfCollision,              ///< two non-adjacent robot bodies touched
  NearJointLimit,             ///< planning guard: an arm joint within validity.joint_limit_margin of a limit
  NearSelfCollision,          ///< planning guard: two robot bodies closer than validity.self_clearance
  BlownUp,                    ///< the engine reported a blow-up or a non-finite state
  EngineError,                ///< the engine refused to restore a state it produced (setState threw)
  GoalNotReached,             ///< execution only: every state valid but the end pose missed R_goal
  Interrupted,                ///< planning only: T_max passed during the propagation (not a rejection)
  Count
};

const char* toString(Validity v);
/// True for the rules that only guard planning (Sec. 4.2: states that *may* lead to a failed
/// execution): a contact outside the object's manipulation regions, a contact above the velocity
/// threshold, and (extensions) the margins to the joint limits and to self-collision that absorb
/// an open-loop replay's drift. Their consequences (a fall, a hit target, a moved target, a
/// self-collision) are failures of their own, which the physics shows; execution's task judge
/// does not end a trial on a guard.
bool isPlanningGuard(Validity v);

/// True for the rules an object breaks by its own motion, whatever the arm does next: it fell,
/// it touched the target, the target moved; and a blow-up or an engine error, after which nothing
/// goes on (KRRT's dead ends and coasting).
bool isObjectRule(Validity v);

/// Which rules end a trajectory: every rule (planning, and `kpmp execute --judge rules`), or the
/// task's failures alone (every rule but the planning guards; `kpmp execute`'s default).
enum class Rules { All, Task };
const char* toString(Rules r);
/// Inverse of toString ("rules" / "task"); throws Error for another name.
Rules rulesFromString(const std::string& name);

/// Inverse of toString; throws Error for an unknown name.
Validity validityFromString(const std::string& name);

/// An object's pose estimate at a node: the mean pose and the standard deviations of the pose
/// components that carry uncertainty (x, y in m and yaw in rad, world frame; objects rest on the
/// table so z, roll and pitch are taken as certain). sigma = 0 for objects outside the target
/// region (their poses are known exactly).
struct ObjectPoseEstimate {
  std::string name;
  Pose mean;           ///< world frame
  double sigmaX = 0.0;    ///< m
  double sigmaY = 0.0;    ///< m
  double sigmaYaw = 0.0;  ///< rad
};

/// One edge of the plan: a constant arm joint-velocity command held for `steps` physics steps,
/// and what the planner expects afterwards.
struct PlanEdge {
  std::vector<double> control;  ///< rad/s, one per arm joint
  int steps = 0;                ///< physics steps (duration = steps * physics.time_step)
  double confidence = 1.0;      ///< c of Alg. 2 in [0, 1]; 1 for baselines (not evaluated)
  Pose endEffector;             ///< nominal TCP pose at the end of the edge, world frame
  std::vector<double> q;        ///< rad, nominal arm joints at the end of the edge
  std::uint64_t stateHash = 0;  ///< WorldState::hash() of the nominal end state
  std::vector<ObjectPoseEstimate> objects;  ///< every scene object, scene order
};

struct PlanStatistics {
  bool solved = false;
  /// Not solved, and `edges` hold the path to the tree node nearest R_goal (OMPL's approximate
  /// solution; bestGoalDistance is how far it ends from R_goal for KRRT).
  bool approximate = false;
  double planningTime = 0.0;         ///< s, wall clock of the solve
  std::uint64_t iterations = 0;      ///< KRRT: Alg. 4 loop iterations; baselines: loop iterations (termination checks that let the planner go on)
  /// Vertices (KRRT: including nodes whose confidence index was never evaluated, see
  /// KrrtSettings::lazyConfidence) or OMPL planner-data vertices.
  std::uint64_t treeSize = 0;
  std::uint64_t propagations = 0;    ///< controls propagated (candidates + confidence trials)
  std::uint64_t steps = 0;           ///< physics steps taken
  std::uint64_t trialSteps = 0;      ///< KRRT: of `steps`, those of confidence trials (Alg. 2)
  std::uint64_t validityChecks = 0;  ///< per-step validity checks
  /// KRRT: evaluated edges with c <= R_threshold (lazy confidence evaluates an edge when its node
  /// is first expanded, so edges never expanded are not counted).
  std::uint64_t rejectedByConfidence = 0;
  std::uint64_t rejectedPlans = 0;  ///< KRRT: goal-reaching paths rejected by plan validation or path confidence's graspable check
  std::uint64_t noValidControl = 0;        ///< KRRT: iterations where all k controls failed
  /// KRRT: nodes out of selection because an expansion found them a dead end (KRRT::deadEnds).
  std::uint64_t deadEnds = 0;
  /// KRRT: chosen controls refused because their end state's objects, coasted with the arm
  /// stopped (planner.coast_horizon), broke a rule (KRRT::coastRejected).
  std::uint64_t coastRejected = 0;
  /// KRRT: evaluated edges whose trials were settled as free motions (KrrtSettings::settleFreeTrials).
  std::uint64_t settledEdges = 0;
  /// KRRT: draws of trial starts (confidence trials, particles, validation replays) drawn again
  /// because an uncertain object penetrated another body anew (planner/separated_draw.h).
  std::uint64_t refusedDraws = 0;
  /// KRRT: physics steps of candidates and trials run past the one that decided their search,
  /// while a worker would otherwise have waited (not in `steps`; their time is in the seconds).
  std::uint64_t supersededSteps = 0;
  /// KRRT with arrangement_bias: object arrangements the tree reached (the start's included), and
  /// how many of them leave room for the hand at R_goal (approach_clearance 1; 0 when it is off).
  /// 0 / 0 otherwise.
  std::uint64_t arrangements = 0;
  std::uint64_t openArrangements = 0;
  bool startArrangementOpen = false;  ///< whether the start's arrangement is one of the open ones
  double engineStepSeconds = 0.0;    ///< s, summed over threads, spent inside IPhysicsWorld::step
  double restoreSeconds = 0.0;       ///< s, summed over threads, spent in setState
  /// s, summed over threads, spent drawing trial starts (SeparatedDraw: a restore and a collision
  /// pass per draw, the refused ones included); not part of restoreSeconds.
  double drawSeconds = 0.0;
  double validitySeconds = 0.0;      ///< s, summed over threads, in the validity checker
  double cpuSeconds = 0.0;           ///< s, summed busy time of all workers (for the profile)
  /// m + w*rad: the best (evaluated) tree node's distance to R_goal; for an approximate KRRT plan,
  /// that of the node its path ends at.
  double bestGoalDistance = 0.0;
  std::map<std::string, std::uint64_t> rejections;  ///< Validity name -> per-step rejections
};

/// A plan, as written to and read from the plan JSON file (format in the README).
struct Plan {
  static constexpr int kFormatVersion = 1;
  int formatVersion = kFormatVersion;
  /// The file readPlanJson read it from ("" for a plan made in memory); not written. Names the
  /// plan file in the errors executePlan reports about the plan's content.
  std::string sourcePath;
  std::string runPath;      ///< absolute
  std::string runHash;      ///< FNV-1a of the run file bytes, 16 hex digits ("" if none)
  std::string scenePath;    ///< absolute
  std::string sceneHash;    ///< FNV-1a of the scene file bytes, 16 hex digits
  /// FNV-1a of the URDF file the scene names ("" for a scene made in memory, or a plan that
  /// predates it): the scene file's hash does not change when the robot's file does.
  std::string robotHash;
  /// FNV-1a of each knowledge file K_m was reasoned from: "ontology", "rules" and, when the run
  /// has one, "individuals" (empty for a plan made in memory, or read from a file that predates
  /// them). Execution reasons K_m again from the run's files; these say whether they changed.
  std::map<std::string, std::string> knowledgeHashes;
  std::string engine;
  std::uint64_t seed = 0;
  std::string plannerType;  ///< krrt | rrt | kpiece | sst | est | pdst
  RunConfig config;         ///< the resolved config the plan was made with (scene not included)
  PlanStatistics stats;
  WorldState start;         ///< nominal initial state
  std::vector<ObjectPoseEstimate> startObjects;  ///< initial estimates (scene sigma)
  /// start -> goal when solved; start -> the node nearest R_goal when approximate; else empty.
  std::vector<PlanEdge> edges;
};

/// Periodic progress while planning (roughly every `progressInterval` seconds, from the
/// planning thread).
struct Progress {
  double elapsed = 0.0;            ///< s
  std::uint64_t iterations = 0;
  std::uint64_t treeSize = 0;
  std::uint64_t propagations = 0;
  double bestGoalDistance = 0.0;   ///< m + w*rad, nearest tree node's TCP pose to the goal pose
};

struct PlanOptions {
  /// Engines to build worlds from; run.engine (or `engine` below) must be in it.
  EngineRegistry engines;
  std::optional<std::string> engine;      ///< overrides run.engine
  std::optional<std::uint64_t> seed;      ///< overrides run.planner.seed
  std::optional<double> maxTime;          ///< s, overrides run.planner.max_time
  std::optional<int> threads;             ///< overrides run.planner.threads
  std::function<void(const Progress&)> progress;  ///< may be empty
  double progressInterval = 1.0;          ///< s
  /// KRRT evaluates a node's confidence index when it is first expanded (KrrtSettings::
  /// lazyConfidence): the same plan, fewer trials. false = when the node is made (for comparison).
  bool lazyConfidence = true;
  /// KRRT settles the confidence trials of free motions in a few steps (KrrtSettings::
  /// settleFreeTrials). false = every trial simulated to its end (for comparison).
  bool settleFreeTrials = true;
};

/// Plans the run's grasp approach with run.planner.type. Throws Error for bad input (unknown
/// engine or planner type, K_m naming objects the scene lacks, invalid start state). A plan that
/// is not found in time is returned with stats.solved == false, not thrown: with the approximate
/// path as its edges (stats.approximate), or no edges when the search never left the start.
Plan planRun(const RunConfig& run, const ManipulationKnowledge& km, const PlanOptions& options);

/// What `kpmp check` says of a valid start state.
struct StartReport {
  /// Whether the hand fits at R_goal with the objects where they start (each uncertain one grown
  /// by one sigma; planner/approach_clearance.h): false means KRRT must push something first.
  bool approachOpen = true;
  /// Whether the fixed objects and the table alone leave the hand room there: false means no
  /// push can make any (ApproachClearance::openPastFixed).
  bool approachOpenPastFixed = true;
};
/// What planRun refuses before it plans, in run.engine: a start state that is invalid (joint
/// limits, self-collision, an object off the table or touching the target, the arm in a fixed
/// body). Throws Error naming the scene file and the key at fault; `kpmp check` calls it.
StartReport checkStartState(const RunConfig& run, const ManipulationKnowledge& km, const EngineRegistry& engines);

/// `kpmp bench` executes a plan made with seed s from execution seed s + this: a stream of its
/// own, the same for every execution engine, so the transfer matrix compares engines on identical
/// perturbed starts (and a test can replay a recorded row's executions).
inline constexpr std::uint64_t kBenchExecutionSeedOffset = 1000003;

struct ExecutionOptions {
  EngineRegistry engines;
  std::optional<std::string> engine;  ///< default: the plan's engine
  int trials = 20;
  /// Overrides the scene's uncertainty: the std. dev. used for x, y (m) and yaw (rad) of every
  /// uncertain object. Empty = the scene's position_sigma / yaw_sigma.
  std::optional<double> sigma;
  std::uint64_t seed = 1;
  int threads = 2;
  /// Trial 0 is the nominal start (no perturbation) when true; the others are sampled.
  bool includeNominal = false;
  /// What a trial fails on (ExecutionReport::successes). Task: the task's failures (a hit fixed
  /// object or target, a fall, an object on the target, a moved target, a missed grasp, the
  /// robot's own limits). Rules: also the planning guards (isPlanningGuard). Both verdicts are
  /// always reported (ExecutionReport::task, ::rules); this picks the headline one.
  Rules judge = Rules::Task;
};

struct TrialResult {
  Validity outcome = Validity::Valid;  ///< by the report's judge; Valid = success
  int failedEdge = -1;                 ///< edge index of `outcome`'s invalid state, or -1
  int failedStep = -1;                 ///< step within that edge
  Validity task = Validity::Valid;     ///< the task judge's verdict
  /// For a task failure made by a contact (a hit fixed object or target, an object on the
  /// target, a self-collision): the two bodies, "a / b"; empty otherwise.
  std::string taskContact;
  /// Every rule's verdict: the first rule broken, a guard included (the replay goes on past a
  /// guard, so `task` is known too), or GoalNotReached.
  Validity rules = Validity::Valid;
  /// Where the replay ended: at the task's failure or the plan's end (a replay goes on past a
  /// guard, so with Rules::All too; not where every rule's verdict was reached).
  Pose finalEndEffector;
  std::uint64_t finalStateHash = 0;
  /// Start draws refused because bodies overlapped in them (ExecutionReport::kMaxStartDraws).
  int redraws = 0;
  /// How far the open-loop replay's arm strayed from the plan: the largest |q_j - q_j(plan)|
  /// (rad) over the arm joints at the end of every edge the replay completed. Pushes that load
  /// the arm differently from planning's nominal push make it; a plan that skirts a joint limit
  /// or a self-collision fails once it exceeds that margin.
  double jointDrift = 0.0;
};

/// Successes and failures of a set of trials under one judge.
struct ExecutionVerdicts {
  int successes = 0;
  std::map<std::string, int> failures;  ///< Validity name -> count (GoalNotReached included)
};

struct ExecutionReport {
  std::string engine;
  Rules judge = Rules::Task;
  int trials = 0;
  /// By `judge` (the same as task or rules below).
  int successes = 0;
  std::map<std::string, int> failures;  ///< Validity name -> count (GoalNotReached included)
  ExecutionVerdicts task;   ///< the trials judged by the task's failures
  ExecutionVerdicts rules;  ///< the same trials judged by every planning rule as well
  double successRate = 0.0;
  double ciLow = 0.0;   ///< Wilson 95% interval of the success rate
  double ciHigh = 0.0;
  std::vector<TrialResult> results;  ///< one per trial, in trial order
  /// A drawn start in which an uncertain object penetrates another object or the robot anew
  /// cannot be the true world: it is drawn again from the trial's stream, up to kMaxStartDraws
  /// draws in all (the last draw is then kept). Planning's confidence trials, root particles and
  /// plan validation draw the same way (planner/separated_draw.h).
  static constexpr int kMaxStartDraws = 100;
  int redrawnTrials = 0;     ///< trials whose first draw overlapped
  int overlappingStarts = 0; ///< trials still overlapping after kMaxStartDraws draws
};

/// Replays the plan open-loop `trials` times from initial states whose uncertain objects (K_m's
/// objects in the target region) have x, y, yaw sampled around the scene poses. Success = every
/// state along the replay valid and the final TCP pose in the goal region for the true target
/// pose (with options.judge == Rules::All, every planning rule too). Throws Error when the run's scene file no longer matches the plan's hash (or the run has
/// a scene file and the plan no hash to check it against), when the plan's controls do not fit
/// the robot, or for an unknown engine.
ExecutionReport executePlan(const Plan& plan, const RunConfig& run,
                            const ManipulationKnowledge& km, const ExecutionOptions& options);

/// Wilson score interval (95%, z = 1.96) for k successes in n trials; {0, 1} when n == 0.
std::pair<double, double> wilsonInterval(int successes, int trials);

/// Why an unsolved plan's tree never grew, when its statistics tell: every propagation from the
/// start state was rejected for one reason (a blow-up names the physics parameters to look at).
/// Empty when the tree grew, or the plan is solved, or the rejections were mixed.
std::string notSolvedDiagnosis(const Plan& plan);
/// For an unsolved KRRT plan whose start leaves no room for the hand: that the pushes never
/// reached an object arrangement that does (what to try), or "" (solved, no arrangements, an open
/// start, or some open arrangement reached).
std::string blockedApproachDiagnosis(const Plan& plan);

/// Writes the plan as JSON atomically (a temporary file in the same directory, then rename).
/// Throws Error when the file cannot be written.
void writePlanJson(const Plan& plan, const std::string& path);
/// Reads a plan file; throws Error naming the file and key for unreadable or malformed content,
/// an unsupported format version, a missing or non-hex scene hash, integers out of range (never
/// wrapped), and keys that contradict each other (engine, planner, seed, solved are recorded
/// twice). Plan::config.scene is not loaded (paths only); Plan::sourcePath is `path`.
Plan readPlanJson(const std::string& path);

/// FNV-1a over a file's bytes, as 16 hex digits; throws Error if the file cannot be read.
std::string fileHash(const std::string& path);

}  // namespace kpmp
