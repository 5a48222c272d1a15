// Internal (no OMPL): everything one planning or execution run shares — the scene, K_m, the
// validity checker, R_goal, the uncertainty model, the worker pool with its worlds — and the
// per-control propagation loop every planner and the executor use. Not part of the public API
// (see plan_run.h); tests use it directly.
#pragma once

#include <array>
#include <chrono>
#include <functional>
#include <memory>
#include <vector>

#include "core/run_config.h"
#include "planner/free_motion.h"
#include "planner/goal_region.h"
#include "planner/plan_run.h"
#include "planner/pose_sampler.h"
#include "planner/separated_draw.h"
#include "planner/uncertainty.h"
#include "planner/validity.h"
#include "planner/worker_pool.h"

namespace kpmp {

/// Counters of one worker (summed into PlanStatistics). Plain data: each worker owns one.
struct ProfileCounters {
  std::uint64_t propagations = 0;
  std::uint64_t steps = 0;
  std::uint64_t trialSteps = 0;  ///< of `steps`, those of KRRT's confidence trials
  std::uint64_t validityChecks = 0;
  std::uint64_t refusedDraws = 0;  ///< trial starts drawn again (SeparatedDraw::sample)
  /// Steps of propagations an ordered search ran past the item that decided it (a worker that
  /// went on instead of waiting; WorkerPool::parallelPrefix). Not in the counts above, which are
  /// those of the search's deciding items and so do not depend on timing; their time is in the
  /// seconds below.
  std::uint64_t supersededSteps = 0;
  double stepSeconds = 0.0;
  double restoreSeconds = 0.0;
  double drawSeconds = 0.0;  ///< in SeparatedDraw::sample (a restore and a collision pass per draw)
  double validitySeconds = 0.0;
  double busySeconds = 0.0;
  std::array<std::uint64_t, static_cast<std::size_t>(Validity::Count)> rejections{};

  void add(const ProfileCounters& o);
};

class PlanningContext;

/// Stop a propagation early when the TCP enters R_goal (for the given target uncertainty).
struct GoalStop {
  const GoalRegion* region = nullptr;
  Vec3 targetSigma = Vec3::Zero();  ///< (sigma_x, sigma_y, sigma_yaw) of the target
  /// Whose forward kinematics gives the TCP (PlanningContext::endEffector), as every other R_goal
  /// decision takes it: an engine's own link poses sit up to ~1e-4 m off it (ODE while pushing),
  /// and a stop by those could end a candidate "in R_goal" that its node is not. Null: the
  /// engine's endEffectorPose().
  const PlanningContext* context = nullptr;
};

/// Asked from every worker thread while a propagation runs: true once planning must stop.
using Interrupt = std::function<bool()>;
/// Steps between two questions to an Interrupt (one step costs tens of microseconds).
constexpr int kInterruptSteps = 4;

struct ControlOutcome {
  Validity validity = Validity::Valid;  ///< of the first invalid step, or Valid
  int steps = 0;                        ///< steps taken (the last one is the invalid one)
  bool reachedGoal = false;             ///< stopped early in R_goal
  /// With Rules::Task: the first planning guard (isPlanningGuard) a step broke, and that step's
  /// index (0-based), or Valid / -1. A guard does not end the propagation then.
  Validity guard = Validity::Valid;
  int guardStep = -1;
};

/// Propagate (Alg. 2 line 4 / direct control sampling): restores `from` (a full setState, which
/// also resets the engine's caches), holds `u` for up to `steps` physics steps and checks every
/// resulting state; stops at the first invalid state or, with `goal`, at the first state in
/// R_goal. `out` receives the last state reached. `targetReference` is the pose the target must
/// not move away from. A setState that throws Error (an engine refusing its own state) gives
/// Validity::EngineError instead of an exception. With `watch`, every valid step is also checked
/// for a free motion (free_motion.h): watch->free ends false if one step is not. With
/// Rules::Task (execution's task judge) only the task's failures end it; the first guard broken
/// is recorded in ControlOutcome::guard. With `interrupt`, it is asked every kInterruptSteps
/// steps; once it says stop, the outcome is Validity::Interrupted (not counted as a rejection):
/// one long propagation cannot run on past T_max.
ControlOutcome propagateControl(IPhysicsWorld& world, const ValidityChecker& checker,
                                const WorldState& from, const std::vector<double>& u, int steps,
                                const Pose& targetReference, const GoalStop* goal, WorldState& out,
                                ProfileCounters& counters, FreeMotionWatch* watch = nullptr,
                                Rules rules = Rules::All, const Interrupt* interrupt = nullptr);

class PlanningContext {
 public:
  /// Builds worlds from the registry (run.engine unless `engine` is given), the checker and
  /// R_goal. Throws Error for bad input.
  PlanningContext(const RunConfig& run, const ManipulationKnowledge& km,
                  const EngineRegistry& engines, const std::string& engine, int threads);
  // separatedDraw_ points into uncertainty_ and checker_.
  PlanningContext(const PlanningContext&) = delete;
  PlanningContext& operator=(const PlanningContext&) = delete;

  const RunConfig& run() const { return run_; }
  const SceneDescription& scene() const { return *run_.scene; }
  SceneHandle sceneHandle() const { return run_.scene; }
  const ManipulationKnowledge& knowledge() const { return km_; }
  const BodyTable& bodies() const { return checker_.bodies(); }
  const ValidityChecker& checker() const { return checker_; }
  const GoalRegion& goal() const { return goal_; }
  const UncertaintyModel& uncertainty() const { return uncertainty_; }
  /// Draws of U_E without new interpenetration, for every trial's start (separated_draw.h).
  const SeparatedDraw& separatedDraw() const { return separatedDraw_; }
  WorkerPool& pool() { return *pool_; }
  const std::string& engine() const { return engine_; }
  /// E_init: the world's state after construction (the scene at rest).
  const WorldState& startState() const { return start_; }
  const Pose& startTargetPose() const;
  /// Index into uncertainty().bodies() of the target, or -1 if the target is not uncertain.
  int targetUncertainIndex() const { return targetUncertain_; }
  /// Target (sigma_x, sigma_y, sigma_yaw) in a region.
  Vec3 targetSigma(const UncertaintyRegion& region) const;
  /// Max |u_i| (rad/s): URDF velocity limit * planner.velocity_scale.
  const std::vector<double>& controlLimits() const { return controlLimits_; }
  /// TCP pose of a state (forward kinematics, no world needed).
  Pose endEffector(const WorldState& s) const;
  /// Estimates of every scene object for the plan file (sigma 0 for certain objects).
  std::vector<ObjectPoseEstimate> estimates(const WorldState& s, const UncertaintyRegion& region) const;

  /// What every propagation asks whether planning must stop (T_max), or none. Set by the
  /// planning run around solve(); it is called from every worker thread.
  void setInterrupt(Interrupt interrupt) { interrupt_ = std::move(interrupt); }
  const Interrupt* interrupt() const { return interrupt_ ? &interrupt_ : nullptr; }

  std::vector<ProfileCounters>& counters() { return counters_; }
  ProfileCounters totalCounters() const;

 private:
  RunConfig run_;
  ManipulationKnowledge km_;
  std::string engine_;
  ValidityChecker checker_;
  GoalRegion goal_;
  UncertaintyModel uncertainty_;
  SeparatedDraw separatedDraw_;
  std::unique_ptr<WorkerPool> pool_;
  WorldState start_;
  int targetUncertain_ = -1;
  int tcpLink_ = -1;
  std::vector<double> controlLimits_;
  std::vector<ProfileCounters> counters_;
  Interrupt interrupt_;
};

/// Monotonic seconds, for the profile.
inline double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace kpmp
