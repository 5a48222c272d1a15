// Internal: the OMPL control-layer setup over IPhysicsWorld (includes OMPL; keep it out of public
// headers). One OMPL state carries a complete WorldState plus its cached TCP pose and the
// validity verdict the propagator computed from that step's contacts (contacts exist only while
// stepping, so the verdict travels with the state; the StateValidityChecker reads it).
#pragma once

#include <ompl/base/ProjectionEvaluator.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateSpace.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/goals/GoalSampleableRegion.h>
#include <ompl/control/ControlSampler.h>
#include <ompl/control/SpaceInformation.h>
#include <ompl/control/StatePropagator.h>
#include <ompl/control/spaces/RealVectorControlSpace.h>

#include <atomic>

#include "planner/context.h"

namespace kpmp::omplglue {

namespace ob = ompl::base;
namespace oc = ompl::control;

/// A state space whose states are complete world states. Distance = the paper's weighted TCP
/// pose distance; bounds = the arm joint limits (satisfiesBounds), which OMPL's control EST needs.
class WorldStateSpace : public ob::StateSpace {
 public:
  class StateType : public ob::State {
   public:
    WorldState world;
    Pose ee;                               ///< TCP pose of `world`
    Validity validity = Validity::Valid;   ///< verdict of the step that produced it
    /// Identity of the content: equal non-zero stamps mean equal worlds (copyState copies it),
    /// so the propagator can skip a restore when its world already holds this state.
    std::uint64_t stamp = 0;
  };

  WorldStateSpace(PlanningContext& context);

  unsigned int getDimension() const override { return 6; }
  double getMaximumExtent() const override;
  double getMeasure() const override;
  void enforceBounds(ob::State*) const override {}
  bool satisfiesBounds(const ob::State* state) const override;
  void copyState(ob::State* destination, const ob::State* source) const override;
  double distance(const ob::State* a, const ob::State* b) const override;
  bool equalStates(const ob::State* a, const ob::State* b) const override;
  /// Physics states cannot be interpolated; returns `from` for t < 1 and `to` at t = 1.
  void interpolate(const ob::State* from, const ob::State* to, double t, ob::State* state) const override;
  ob::StateSamplerPtr allocDefaultStateSampler() const override;
  ob::State* allocState() const override;
  void freeState(ob::State* state) const override;
  void registerProjections() override;

  PlanningContext& context() const { return context_; }
  std::uint64_t newStamp() const { return ++stamps_; }
  /// Fills a state from a world state (TCP by forward kinematics, verdict Valid, fresh stamp 0).
  void setWorld(ob::State* state, const WorldState& world) const;

 private:
  PlanningContext& context_;
  mutable std::atomic<std::uint64_t> stamps_{0};
};

/// Samples TCP poses (uniform in the workspace, or region-biased with bias B); the state's world
/// is the start state, and only its TCP pose is meaningful — planners use sampled states only as
/// steering targets for the distance. Seeded from the planner seed.
class PoseStateSampler : public ob::StateSampler {
 public:
  PoseStateSampler(const ob::StateSpace* space, RegionBiasedPoseSampler sampler, std::uint64_t seed);
  void sampleUniform(ob::State* state) override;
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override;
  void sampleGaussian(ob::State* state, const ob::State* mean, double stdDev) override;

 private:
  RegionBiasedPoseSampler sampler_;
  Rng rng_;
};

/// Uniform joint-velocity controls within +-limit * velocity_scale, from our seeded stream.
class JointVelocityControlSampler : public oc::ControlSampler {
 public:
  JointVelocityControlSampler(const oc::ControlSpace* space, std::uint64_t seed);
  void sample(oc::Control* control) override;
  unsigned int sampleStepCount(unsigned int minSteps, unsigned int maxSteps) override;

 private:
  Rng rng_;
};

/// Steps worker 0's world (OMPL's stock planners are single-threaded). Restores from the input
/// state unless the world already holds it (same stamp), then applies the control for
/// round(duration / dt) steps and records the first invalid verdict in the result.
class PhysicsStatePropagator : public oc::StatePropagator {
 public:
  PhysicsStatePropagator(const oc::SpaceInformationPtr& si, PlanningContext& context);
  void propagate(const ob::State* state, const oc::Control* control, double duration,
                 ob::State* result) const override;
  bool canPropagateBackward() const override { return false; }

 private:
  PlanningContext& context_;
  const WorldStateSpace* space_;
  std::unique_ptr<IPhysicsWorld> world_;  // its own clone: KRRT never shares it
  mutable std::uint64_t worldStamp_ = 0;
  mutable std::vector<double> command_;
};

/// Valid iff the verdict carried by the state is Valid and the joints are within bounds.
class KnowledgeValidityChecker : public ob::StateValidityChecker {
 public:
  KnowledgeValidityChecker(const ob::SpaceInformationPtr& si) : ob::StateValidityChecker(si) {}
  bool isValid(const ob::State* state) const override;
};

/// R_goal for OMPL, with the target's initial uncertainty (the stock planners do not propagate
/// it). Sampleable: goal samples carry a pre-grasp TCP pose at the target, for goal biasing.
class GraspGoal : public ob::GoalSampleableRegion {
 public:
  GraspGoal(const ob::SpaceInformationPtr& si, PlanningContext& context, Vec3 targetSigma,
            std::uint64_t seed);
  bool isSatisfied(const ob::State* st, double* distance) const override;
  bool isSatisfied(const ob::State* st) const override { return isSatisfied(st, nullptr); }
  double distanceGoal(const ob::State* st) const override;
  void sampleGoal(ob::State* st) const override;
  unsigned int maxSampleCount() const override { return 1000000; }

 private:
  PlanningContext& context_;
  Vec3 targetSigma_;
  mutable Rng rng_;
};

/// KPIECE1/EST/PDST projection: the TCP position (m), cells of 5 cm. Registered as the default,
/// because OMPL 1.5.2's identity projection crashes control KPIECE1.
class TcpProjection : public ob::ProjectionEvaluator {
 public:
  explicit TcpProjection(const ob::StateSpace* space);
  unsigned int getDimension() const override { return 3; }
  void defaultCellSizes() override;
  void project(const ob::State* state, Eigen::Ref<Eigen::VectorXd> projection) const override;
};

/// The control-layer SpaceInformation over a context: state space, joint-velocity control space,
/// propagator, checker, step size = physics time step, durations [min, max] steps.
oc::SpaceInformationPtr makeSpaceInformation(PlanningContext& context, std::uint64_t seed);

}  // namespace kpmp::omplglue
