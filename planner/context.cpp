#include "planner/context.h"

#include <algorithm>

namespace kpmp {

void ProfileCounters::add(const ProfileCounters& o) {
  propagations += o.propagations;
  steps += o.steps;
  trialSteps += o.trialSteps;
  validityChecks += o.validityChecks;
  refusedDraws += o.refusedDraws;
  supersededSteps += o.supersededSteps;
  stepSeconds += o.stepSeconds;
  restoreSeconds += o.restoreSeconds;
  drawSeconds += o.drawSeconds;
  validitySeconds += o.validitySeconds;
  busySeconds += o.busySeconds;
  for (std::size_t i = 0; i < rejections.size(); ++i) rejections[i] += o.rejections[i];
}

ControlOutcome propagateControl(IPhysicsWorld& world, const ValidityChecker& checker,
                                const WorldState& from, const std::vector<double>& u, int steps,
                                const Pose& targetReference, const GoalStop* goal, WorldState& out,
                                ProfileCounters& counters, FreeMotionWatch* watch, Rules rules,
                                const Interrupt* interrupt) {
  ControlOutcome outcome;
  ++counters.propagations;
  double t0 = nowSeconds();
  try {
    world.setState(from);
    world.setJointVelocityCommand(u);
  } catch (const Error&) {
    // The engine rejected a state it produced itself (an engine bug, e.g. a consistency check
    // stricter than its own integration). Counted and treated as an invalid outcome so one bad
    // node does not abort a whole planning run; the profile shows the count.
    ++counters.rejections[static_cast<std::size_t>(Validity::EngineError)];
    out = from;
    outcome.validity = Validity::EngineError;
    return outcome;
  }
  double t1 = nowSeconds();
  counters.restoreSeconds += t1 - t0;
  const BodyId target = checker.target();
  for (int i = 0; i < steps; ++i) {
    // At the first step too: the propagations after an interrupted one cost nothing.
    if (interrupt && i % kInterruptSteps == 0 && (*interrupt)()) {
      if (i == 0) out = from;
      outcome.validity = Validity::Interrupted;
      return outcome;
    }
    t0 = nowSeconds();
    const StepStatus status = world.step();
    out = world.state();
    t1 = nowSeconds();
    counters.stepSeconds += t1 - t0;
    ++counters.steps;
    ++counters.validityChecks;
    Validity v = checker.check(out, world.contacts(), targetReference, status);
    // Every rule first: a guard is the only case that needs the task's own verdict as well.
    if (rules == Rules::Task && isPlanningGuard(v)) {
      if (outcome.guard == Validity::Valid) {
        outcome.guard = v;
        outcome.guardStep = i;
      }
      ++counters.validityChecks;  // the task's own check runs as well
      v = checker.check(out, world.contacts(), targetReference, status, Rules::Task);
    }
    outcome.steps = i + 1;
    if (v != Validity::Valid) {
      ++counters.rejections[static_cast<std::size_t>(v)];
      counters.validitySeconds += nowSeconds() - t1;
      outcome.validity = v;
      return outcome;
    }
    if (watch && watch->free && !watch->probe->clear(out, world.contacts(), *watch->region)) watch->free = false;
    if (goal && goal->region &&
        goal->region->contains(goal->context ? goal->context->endEffector(out) : world.endEffectorPose(),
                               out.bodies[static_cast<std::size_t>(target)].pose, goal->targetSigma, out.fingers)) {
      counters.validitySeconds += nowSeconds() - t1;
      outcome.reachedGoal = true;
      return outcome;
    }
    counters.validitySeconds += nowSeconds() - t1;
  }
  if (steps <= 0) out = from;
  return outcome;
}

PlanningContext::PlanningContext(const RunConfig& run, const ManipulationKnowledge& km,
                                 const EngineRegistry& engines, const std::string& engine, int threads)
    : run_(run),
      km_(km),
      engine_(engine),
      checker_(run.scene, km, run.validity),
      goal_(run.scene, run.goal, run.planner.rotationWeight) {
  if (!run_.scene || !run_.scene->robotModel) throw Error("run has no scene or robot model");
  const BodyTable& table = checker_.bodies();
  if (table.target() < 0) throw Error("scene has no target");
  std::vector<BodyId> uncertain;
  for (const auto& name : km_.objectsInTargetRegion) {
    const BodyId id = table.find(name);
    if (id < 0 || table[id].objectIndex < 0)
      throw Error("manipulation knowledge: object in target region '" + name + "' is not a scene object");
    if (table[id].role == BodyRole::Fixed) continue;  // fixed objects do not move: no uncertainty
    if (std::find(uncertain.begin(), uncertain.end(), id) == uncertain.end()) uncertain.push_back(id);
  }
  // Keep BodyTable order so the sampling order does not depend on the rules' output order.
  std::sort(uncertain.begin(), uncertain.end());
  for (std::size_t i = 0; i < uncertain.size(); ++i)
    if (uncertain[i] == table.target()) targetUncertain_ = static_cast<int>(i);
  // Each object's yaw is the heading of a body axis chosen at its start pose (uncertainty.h).
  std::vector<Vec3> headingAxes;
  for (BodyId id : uncertain)
    headingAxes.push_back(headingAxisOf(run_.scene->objects[static_cast<std::size_t>(table[id].objectIndex)].pose));
  uncertainty_ = UncertaintyModel(uncertain, std::move(headingAxes));
  separatedDraw_ = SeparatedDraw(uncertainty_, table);

  const RobotModel& robot = *run_.scene->robotModel;
  tcpLink_ = robot.findLink(run_.scene->robot.endEffector);
  if (tcpLink_ < 0) throw Error("unknown end-effector frame '" + run_.scene->robot.endEffector + "'");
  for (int j : robot.armJoints())
    controlLimits_.push_back(robot.joints()[static_cast<std::size_t>(j)].limits.velocity *
                             run_.planner.velocityScale);

  auto prototype = engines.make(engine_, run_.scene, run_.physics);
  start_ = prototype->state();
  pool_ = std::make_unique<WorkerPool>(std::move(prototype), std::max(1, threads));
  counters_.assign(static_cast<std::size_t>(pool_->size()), ProfileCounters{});
}

const Pose& PlanningContext::startTargetPose() const {
  return start_.bodies[static_cast<std::size_t>(checker_.target())].pose;
}

Vec3 PlanningContext::targetSigma(const UncertaintyRegion& region) const {
  if (targetUncertain_ < 0 || region.objects.empty()) return Vec3::Zero();
  return region.objects[static_cast<std::size_t>(targetUncertain_)].sigma;
}

Pose PlanningContext::endEffector(const WorldState& s) const {
  const double finger = s.fingers.empty() ? 0.0 : s.fingers.front();
  return run_.scene->robotModel->linkPose(tcpLink_, run_.scene->robot.basePose, s.q, finger);
}

std::vector<ObjectPoseEstimate> PlanningContext::estimates(const WorldState& s,
                                                           const UncertaintyRegion& region) const {
  std::vector<ObjectPoseEstimate> out;
  const BodyTable& table = checker_.bodies();
  for (std::size_t i = 0; i < run_.scene->objects.size(); ++i) {
    const BodyId id = table.ofObject(static_cast<int>(i));
    ObjectPoseEstimate e;
    e.name = run_.scene->objects[i].name;
    e.mean = s.bodies[static_cast<std::size_t>(id)].pose;
    const auto& ids = uncertainty_.bodies();
    const auto it = std::find(ids.begin(), ids.end(), id);
    if (it != ids.end() && !region.objects.empty()) {
      const auto k = static_cast<std::size_t>(it - ids.begin());
      const PlanarGaussian& g = region.objects[k];
      setPlanarPose(e.mean, g.mean, uncertainty_.headingAxis(k));
      e.sigmaX = g.sigma.x();
      e.sigmaY = g.sigma.y();
      e.sigmaYaw = g.sigma.z();
    }
    out.push_back(e);
  }
  return out;
}

ProfileCounters PlanningContext::totalCounters() const {
  ProfileCounters total;
  for (const auto& c : counters_) total.add(c);
  return total;
}

}  // namespace kpmp
