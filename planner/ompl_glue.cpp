#include "planner/ompl_glue.h"

#include <cmath>

namespace kpmp::omplglue {
namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kTagStateSampler = 0x5354415445ULL;
constexpr std::uint64_t kTagControlSampler = 0x4354524cULL;
constexpr std::uint64_t kTagGoalSampler = 0x474f414cULL;

const WorldStateSpace::StateType* ws(const ob::State* s) {
  return static_cast<const WorldStateSpace::StateType*>(s);
}
WorldStateSpace::StateType* ws(ob::State* s) { return static_cast<WorldStateSpace::StateType*>(s); }
}  // namespace

// ---- WorldStateSpace -------------------------------------------------------------------------

WorldStateSpace::WorldStateSpace(PlanningContext& context) : context_(context) {
  setName("WorldState" + getName());
}

double WorldStateSpace::getMaximumExtent() const {
  const auto& t = context_.scene().table;
  const Vec3 diag(t.size.x(), t.size.y(), 1.0);
  return diag.norm() + context_.run().planner.rotationWeight * kPi;
}

double WorldStateSpace::getMeasure() const {
  const auto& t = context_.scene().table;
  // Workspace volume times the volume of SO(3) (pi^2), with the rotation weight per axis.
  const double w = context_.run().planner.rotationWeight;
  return t.size.x() * t.size.y() * 0.5 * kPi * kPi * w * w * w;
}

bool WorldStateSpace::satisfiesBounds(const ob::State* state) const {
  return context_.checker().withinJointLimits(ws(state)->world.q);
}

void WorldStateSpace::copyState(ob::State* destination, const ob::State* source) const {
  if (destination == source) return;
  auto* d = ws(destination);
  const auto* s = ws(source);
  d->world = s->world;
  d->ee = s->ee;
  d->validity = s->validity;
  d->stamp = s->stamp;
}

double WorldStateSpace::distance(const ob::State* a, const ob::State* b) const {
  return poseDistance(ws(a)->ee, ws(b)->ee, context_.run().planner.rotationWeight);
}

bool WorldStateSpace::equalStates(const ob::State* a, const ob::State* b) const {
  return ws(a)->world.bitwiseEqual(ws(b)->world);
}

void WorldStateSpace::interpolate(const ob::State* from, const ob::State* to, double t,
                                  ob::State* state) const {
  copyState(state, t < 1.0 ? from : to);
}

ob::StateSamplerPtr WorldStateSpace::allocDefaultStateSampler() const {
  RegionBiasedPoseSampler sampler(context_.scene(), context_.knowledge().targetRegion, 0.0);
  return std::make_shared<PoseStateSampler>(
      this, sampler, streamSeed(context_.run().planner.seed, kTagStateSampler, newStamp()));
}

ob::State* WorldStateSpace::allocState() const {
  auto* s = new StateType();
  s->world = context_.startState();
  s->ee = context_.endEffector(s->world);
  return s;
}

void WorldStateSpace::freeState(ob::State* state) const { delete ws(state); }

void WorldStateSpace::registerProjections() {
  registerDefaultProjection(std::make_shared<TcpProjection>(this));
}

void WorldStateSpace::setWorld(ob::State* state, const WorldState& world) const {
  auto* s = ws(state);
  s->world = world;
  s->ee = context_.endEffector(world);
  s->validity = Validity::Valid;
  s->stamp = 0;
}

// ---- samplers --------------------------------------------------------------------------------

PoseStateSampler::PoseStateSampler(const ob::StateSpace* space, RegionBiasedPoseSampler sampler,
                                   std::uint64_t seed)
    : ob::StateSampler(space), sampler_(std::move(sampler)), rng_(seed) {}

void PoseStateSampler::sampleUniform(ob::State* state) {
  auto* s = ws(state);
  s->ee = sampler_.sample(rng_);
  s->stamp = 0;
}

void PoseStateSampler::sampleUniformNear(ob::State* state, const ob::State* near, double distance) {
  auto* s = ws(state);
  const Pose& c = ws(near)->ee;
  const double dz = rng_.uniform(-1, 1);  // one draw per statement: argument order is unspecified
  const double dy = rng_.uniform(-1, 1);
  const double dx = rng_.uniform(-1, 1);
  const Vec3 d(dx, dy, dz);
  s->ee = Pose(c.position + distance * d, c.orientation);
  s->stamp = 0;
}

void PoseStateSampler::sampleGaussian(ob::State* state, const ob::State* mean, double stdDev) {
  auto* s = ws(state);
  const Pose& c = ws(mean)->ee;
  const double dz = rng_.gaussian();  // one draw per statement: argument order is unspecified
  const double dy = rng_.gaussian();
  const double dx = rng_.gaussian();
  const Vec3 d(dx, dy, dz);
  s->ee = Pose(c.position + stdDev * d, c.orientation);
  s->stamp = 0;
}

JointVelocityControlSampler::JointVelocityControlSampler(const oc::ControlSpace* space, std::uint64_t seed)
    : oc::ControlSampler(space), rng_(seed) {}

void JointVelocityControlSampler::sample(oc::Control* control) {
  const auto* cs = static_cast<const oc::RealVectorControlSpace*>(space_);
  const auto& b = cs->getBounds();
  auto* values = control->as<oc::RealVectorControlSpace::ControlType>()->values;
  for (std::size_t i = 0; i < b.low.size(); ++i) values[i] = rng_.uniform(b.low[i], b.high[i]);
}

unsigned int JointVelocityControlSampler::sampleStepCount(unsigned int minSteps, unsigned int maxSteps) {
  return static_cast<unsigned int>(rng_.uniformInt(static_cast<int>(minSteps), static_cast<int>(maxSteps)));
}

// ---- propagator, checker ---------------------------------------------------------------------

PhysicsStatePropagator::PhysicsStatePropagator(const oc::SpaceInformationPtr& si, PlanningContext& context)
    : oc::StatePropagator(si),
      context_(context),
      space_(static_cast<const WorldStateSpace*>(si->getStateSpace().get())),
      world_(context.pool().world(0).clone()) {}

void PhysicsStatePropagator::propagate(const ob::State* state, const oc::Control* control,
                                       double duration, ob::State* result) const {
  const auto* in = ws(state);
  auto* out = ws(result);
  ProfileCounters& counters = context_.counters()[0];
  const unsigned int dof = static_cast<unsigned int>(context_.controlLimits().size());
  const auto* values = control->as<oc::RealVectorControlSpace::ControlType>()->values;
  const int steps = static_cast<int>(std::lround(duration / context_.run().physics.timeStep));
  const ValidityChecker& checker = context_.checker();

  bool sameCommand = command_.size() == dof;
  for (unsigned int i = 0; i < dof && sameCommand; ++i) sameCommand = command_[i] == values[i];
  command_.assign(values, values + dof);
  ++counters.propagations;
  // Continue from the world's current state only if it is exactly `state` and the command is
  // unchanged; otherwise restore (which also resets engine caches, as KRRT and replay do at the
  // start of every control).
  if (in->stamp == 0 || in->stamp != worldStamp_ || !sameCommand) {
    const double t0 = nowSeconds();
    try {
      world_->setState(in->world);
      world_->setJointVelocityCommand(command_);
    } catch (const Error&) {
      // An engine refusing its own state: an invalid outcome, counted (see propagateControl).
      ++counters.rejections[static_cast<std::size_t>(Validity::EngineError)];
      out->world = in->world;
      out->ee = in->ee;
      out->validity = Validity::EngineError;
      out->stamp = 0;
      worldStamp_ = 0;
      return;
    }
    counters.restoreSeconds += nowSeconds() - t0;
  }
  Validity verdict = in->validity;
  const Pose& reference = context_.startTargetPose();
  const Interrupt* interrupt = context_.interrupt();
  for (int i = 0; i < steps; ++i) {
    // Asked at the first step too: OMPL's propagateWhileValid propagates one step per call.
    if (interrupt && i % kInterruptSteps == 0 && (*interrupt)()) {
      // T_max passed: the planner stops at its next check; this motion is not valid.
      if (i == 0) out->world = in->world;
      if (verdict == Validity::Valid) verdict = Validity::Interrupted;
      break;
    }
    const double t0 = nowSeconds();
    const StepStatus status = world_->step();
    out->world = world_->state();
    const double t1 = nowSeconds();
    counters.stepSeconds += t1 - t0;
    ++counters.steps;
    ++counters.validityChecks;
    const Validity v = checker.check(out->world, world_->contacts(), reference, status);
    counters.validitySeconds += nowSeconds() - t1;
    if (v != Validity::Valid) ++counters.rejections[static_cast<std::size_t>(v)];
    if (verdict == Validity::Valid) verdict = v;
  }
  if (steps <= 0) out->world = in->world;
  out->ee = context_.endEffector(out->world);
  out->validity = verdict;
  out->stamp = space_->newStamp();
  worldStamp_ = out->stamp;
}

bool KnowledgeValidityChecker::isValid(const ob::State* state) const {
  return ws(state)->validity == Validity::Valid && si_->satisfiesBounds(state);
}

// ---- goal ------------------------------------------------------------------------------------

GraspGoal::GraspGoal(const ob::SpaceInformationPtr& si, PlanningContext& context, Vec3 targetSigma,
                     std::uint64_t seed)
    : ob::GoalSampleableRegion(si), context_(context), targetSigma_(targetSigma), rng_(seed) {
  setThreshold(0.0);
}

bool GraspGoal::isSatisfied(const ob::State* st, double* distance) const {
  const auto* s = ws(st);
  const BodyId target = context_.checker().target();
  const auto e = context_.goal().evaluate(s->ee, s->world.bodies[static_cast<std::size_t>(target)].pose,
                                          targetSigma_, s->world.fingers);
  if (distance) *distance = e.distance;
  return e.satisfied;
}

double GraspGoal::distanceGoal(const ob::State* st) const {
  double d = 0.0;
  isSatisfied(st, &d);
  return d;
}

void GraspGoal::sampleGoal(ob::State* st) const {
  auto* s = ws(st);
  const Pose& target = context_.startTargetPose();
  const Vec3 toTarget = target.position - context_.scene().robot.basePose.position;
  const double heading = std::atan2(toTarget.y(), toTarget.x()) + rng_.uniform(-0.5 * kPi, 0.5 * kPi);
  s->ee = context_.goal().centre(
      target, RegionBiasedPoseSampler::preGraspOrientation(heading, rng_.uniform01() < 0.5), targetSigma_);
  s->stamp = 0;
}

// ---- projection ------------------------------------------------------------------------------

TcpProjection::TcpProjection(const ob::StateSpace* space) : ob::ProjectionEvaluator(space) {}

void TcpProjection::defaultCellSizes() { cellSizes_ = {0.05, 0.05, 0.05}; }

void TcpProjection::project(const ob::State* state, Eigen::Ref<Eigen::VectorXd> projection) const {
  const Vec3& p = ws(state)->ee.position;
  projection[0] = p.x();
  projection[1] = p.y();
  projection[2] = p.z();
}

// ---- setup -----------------------------------------------------------------------------------

oc::SpaceInformationPtr makeSpaceInformation(PlanningContext& context, std::uint64_t seed) {
  auto space = std::make_shared<WorldStateSpace>(context);
  const auto& limits = context.controlLimits();
  auto controls = std::make_shared<oc::RealVectorControlSpace>(space, static_cast<unsigned int>(limits.size()));
  ob::RealVectorBounds bounds(static_cast<unsigned int>(limits.size()));
  for (std::size_t i = 0; i < limits.size(); ++i) {
    bounds.setLow(static_cast<unsigned int>(i), -limits[i]);
    bounds.setHigh(static_cast<unsigned int>(i), limits[i]);
  }
  controls->setBounds(bounds);
  auto counter = std::make_shared<std::uint64_t>(0);
  controls->setControlSamplerAllocator([seed, counter](const oc::ControlSpace* cs) {
    return std::make_shared<JointVelocityControlSampler>(cs, streamSeed(seed, kTagControlSampler, (*counter)++));
  });
  auto si = std::make_shared<oc::SpaceInformation>(space, controls);
  si->setStatePropagator(std::make_shared<PhysicsStatePropagator>(si, context));
  si->setStateValidityChecker(std::make_shared<KnowledgeValidityChecker>(si));
  si->setPropagationStepSize(context.run().physics.timeStep);
  si->setMinMaxControlDuration(static_cast<unsigned int>(context.run().planner.controlDuration[0]),
                               static_cast<unsigned int>(context.run().planner.controlDuration[1]));
  si->setup();
  (void)kTagGoalSampler;
  return si;
}

}  // namespace kpmp::omplglue
