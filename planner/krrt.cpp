#include "planner/krrt.h"

#include <ompl/base/PlannerData.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/PlannerData.h>
#include <ompl/datastructures/NearestNeighborsGNATNoThreadSafety.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace kpmp {
namespace ob = ompl::base;
namespace oc = ompl::control;
using StateType = omplglue::WorldStateSpace::StateType;

namespace {
constexpr std::uint64_t kTagIteration = 0x49544552ULL;
constexpr std::uint64_t kTagCandidate = 0x43414e44ULL;
constexpr std::uint64_t kTagTrial = 0x545249414cULL;
constexpr std::uint64_t kTagValidation = 0x56414c49ULL;
constexpr std::uint64_t kTagParticle = 0x50415254ULL;
// Push samples steer the TCP at this fraction of validity.contact_velocity_threshold.
constexpr double kPushSpeedFraction = 0.7;

bool hasSpread(const UncertaintyRegion& region) {
  for (const auto& g : region.objects)
    if (g.sigma.x() > 0.0 || g.sigma.y() > 0.0 || g.sigma.z() > 0.0) return true;
  return false;
}
}  // namespace

KRRT::KRRT(const oc::SpaceInformationPtr& si, PlanningContext& context, KrrtSettings settings)
    : ob::Planner(si, "KRRT"),
      siC_(si.get()),
      context_(context),
      settings_(settings),
      sampler_(context.scene(), context.knowledge().targetRegion, settings.bias),
      pushSampler_(context.scene(), context.knowledge(), settings.pushPadInset ? context.goal().fingerHalfHeight() : 0.0),
      freeProbe_(context.scene(), context.bodies(), context.uncertainty()),
      clearance_(context.scene(), context.bodies(), context.goal(), context.uncertainty().bodies()) {
  specs_.approximateSolutions = true;
  specs_.directed = true;
  const auto& bodies = context.bodies().all();
  for (std::size_t b = 0; b < bodies.size(); ++b)
    if (bodies[b].role == BodyRole::Manipulatable) arrangementBodies_.push_back(static_cast<BodyId>(b));
}

namespace {
std::shared_ptr<ompl::NearestNeighbors<KRRT::Node*>> makeNodeStructure(double rotationWeight) {
  auto nn = std::make_shared<ompl::NearestNeighborsGNATNoThreadSafety<KRRT::Node*>>();
  nn->setDistanceFunction([rotationWeight](const KRRT::Node* a, const KRRT::Node* b) {
    return poseDistance(a->state->ee, b->state->ee, rotationWeight);
  });
  return nn;
}
}  // namespace

KRRT::~KRRT() { freeMemory(); }

void KRRT::setup() {
  ob::Planner::setup();
  if (!nn_) nn_ = makeNodeStructure(context_.run().planner.rotationWeight);
  if (!openNodes_) openNodes_ = makeNodeStructure(context_.run().planner.rotationWeight);
}

void KRRT::freeMemory() {
  for (Node* n : nodes_) {
    if (n->state) si_->freeState(n->state);
    if (n->control) siC_->freeControl(n->control);
    delete n;
  }
  nodes_.clear();
  arrangements_.clear();
  arrangementIndex_.clear();
  arrangementOpen_.clear();
  arrangementEvaluated_.clear();
  openEvaluated_ = 0;
  if (openNodes_) openNodes_->clear();
  if (query_) {
    si_->freeState(query_);
    query_ = nullptr;
  }
  solution_ = nullptr;
}

void KRRT::clear() {
  ob::Planner::clear();
  freeMemory();
  if (nn_) nn_->clear();
  iterations_ = rejectedByConfidence_ = noValidControl_ = rejectedPlans_ = lazilyRejected_ = settledEdges_ = deadEnds_ =
      coastRejected_ = 0;
}

KRRT::Node* KRRT::addNode(Node* parent, const WorldState& state, std::vector<double> u, int steps,
                          double confidence, UncertaintyRegion region, bool pending) {
  auto* node = new Node();
  node->pending = pending;
  node->state = static_cast<StateType*>(si_->allocState());
  const auto* space = static_cast<const omplglue::WorldStateSpace*>(si_->getStateSpace().get());
  space->setWorld(node->state, state);
  node->parent = parent;
  node->u = std::move(u);
  node->steps = steps;
  node->confidence = confidence;
  node->region = std::move(region);
  if (parent) {
    node->control = siC_->allocControl();
    auto* values = node->control->as<oc::RealVectorControlSpace::ControlType>()->values;
    for (std::size_t i = 0; i < node->u.size(); ++i) values[i] = node->u[i];
  }
  node->goalDistance = goalDistanceOf(*node);
  // A pending node's distance uses its parent's target sigma: it counts once evaluated.
  if (!pending && (nodes_.empty() || node->goalDistance < bestGoalDistance_)) bestGoalDistance_ = node->goalDistance;
  node->order = nodes_.size();
  nodes_.push_back(node);
  nn_->add(node);
  // Judged with the parent's U_E (the root: its own), the one the edge's trials are drawn from:
  // a pending node carries it until evaluated, so lazy and eager evaluation judge alike.
  node->arrangement = arrangementOf(state, parent ? parent->region : node->region);
  if (node->arrangement >= 0) {
    arrangements_[static_cast<std::size_t>(node->arrangement)]->add(node);
    if (arrangementOpen_[static_cast<std::size_t>(node->arrangement)]) openNodes_->add(node);
    if (!pending) countEvaluated(*node, 1);
  }
  return node;
}

std::vector<int> KRRT::arrangementKey(const WorldState& state) const {
  const WorldState& start = context_.startState();
  std::vector<int> key;
  key.reserve(2 * arrangementBodies_.size());
  for (BodyId b : arrangementBodies_) {
    const Vec3 d = state.bodies[static_cast<std::size_t>(b)].pose.position -
                   start.bodies[static_cast<std::size_t>(b)].pose.position;
    key.push_back(static_cast<int>(std::floor(d.x() / KrrtSettings::kArrangementCell + 0.5)));
    key.push_back(static_cast<int>(std::floor(d.y() / KrrtSettings::kArrangementCell + 0.5)));
  }
  return key;
}

bool KRRT::opensArrangement(const WorldState& state) const {
  if (settings_.arrangementBias <= 0.0) return false;
  return arrangementIndex_.find(arrangementKey(state)) == arrangementIndex_.end();
}

int KRRT::arrangementOf(const WorldState& state, const UncertaintyRegion& region) {
  if (settings_.arrangementBias <= 0.0) return -1;
  std::vector<int> key = arrangementKey(state);
  const auto found = arrangementIndex_.find(key);
  if (found != arrangementIndex_.end()) return found->second;
  const int index = static_cast<int>(arrangements_.size());
  arrangementIndex_.emplace(std::move(key), index);
  arrangements_.push_back(makeNodeStructure(context_.run().planner.rotationWeight));
  arrangementEvaluated_.push_back(0);
  arrangementOpen_.push_back(settings_.approachClearance && clearance_.open(state, region, context_.targetSigma(region)) ? 1 : 0);
  return index;
}

namespace {
// GNAT finds the element to remove by a nearest query, so a node with the same TCP pose may
// answer instead and remove() fails; the structure is then rebuilt without the node.
void removeExactly(ompl::NearestNeighbors<KRRT::Node*>& nn, KRRT::Node* n) {
  if (nn.remove(n)) return;
  std::vector<KRRT::Node*> all;
  nn.list(all);
  const auto it = std::find(all.begin(), all.end(), n);
  if (it == all.end()) throw Error("KRRT: a node leaving selection was not in the tree's structure");
  all.erase(it);
  nn.clear();
  nn.add(all);
}
}  // namespace

void KRRT::countEvaluated(const Node& n, int delta) {
  if (n.arrangement < 0) return;
  arrangementEvaluated_[static_cast<std::size_t>(n.arrangement)] += delta;
  if (arrangementOpen_[static_cast<std::size_t>(n.arrangement)]) openEvaluated_ += delta;
}

void KRRT::removeFromSelection(Node* n) {
  removeExactly(*nn_, n);
  if (n->arrangement < 0) return;
  if (!n->pending && !n->rejected) countEvaluated(*n, -1);
  removeExactly(*arrangements_[static_cast<std::size_t>(n->arrangement)], n);
  if (arrangementOpen_[static_cast<std::size_t>(n->arrangement)]) removeExactly(*openNodes_, n);
}

bool KRRT::coastsClear(const WorldState& end) {
  // Moving: faster than a resting object's solver jitter by far (a rolling object that stays
  // faster coasts the whole horizon: ODE has no rolling resistance).
  constexpr double kRestSpeed = 0.01;        // m/s
  constexpr double kRestAngularSpeed = 0.1;  // rad/s
  const BodyTable& bodies = context_.bodies();
  auto moving = [&](const WorldState& s) {
    for (std::size_t id = 0; id < s.bodies.size(); ++id) {
      const BodyRole role = bodies[static_cast<BodyId>(id)].role;
      if (role != BodyRole::Manipulatable && role != BodyRole::Target) continue;
      const Twist& t = s.bodies[id].twist;
      if (t.linear.norm() > kRestSpeed || t.angular.norm() > kRestAngularSpeed) return true;
    }
    return false;
  };
  if (!moving(end)) return true;
  // On the search's own thread, between parallel sections: worker 0's world is free.
  IPhysicsWorld& world = context_.pool().world(0);
  ProfileCounters& counters = context_.counters().front();
  const ValidityChecker& checker = context_.checker();
  const Pose reference = context_.startTargetPose();
  double t0 = nowSeconds();
  try {
    world.setState(end);
    world.setJointVelocityCommand(std::vector<double>(end.q.size(), 0.0));
  } catch (const Error&) {
    return false;  // the engine refused its own state: nothing to build on
  }
  counters.restoreSeconds += nowSeconds() - t0;
  ++counters.propagations;
  bool clear = true;
  for (int i = 0; i < settings_.coastSteps && clear; ++i) {
    t0 = nowSeconds();
    const StepStatus status = world.step();
    const WorldState s = world.state();
    const double t1 = nowSeconds();
    counters.stepSeconds += t1 - t0;
    ++counters.steps;
    ++counters.validityChecks;
    const Validity v = checker.checkObjects(s, world.contacts(), reference, status);
    const bool rest = v == Validity::Valid && !moving(s);
    counters.validitySeconds += nowSeconds() - t1;
    if (v != Validity::Valid) {
      ++counters.rejections[static_cast<std::size_t>(v)];
      clear = false;
    }
    if (rest) break;
  }
  return clear;
}

double KRRT::goalDistanceOf(const Node& node) const {
  const auto& w = node.state->world;
  return context_.goal()
      .evaluate(node.state->ee, w.bodies[static_cast<std::size_t>(context_.checker().target())].pose,
                context_.targetSigma(node.region), w.fingers)
      .distance;
}

const std::shared_ptr<ompl::NearestNeighbors<KRRT::Node*>>& KRRT::structureOf(int arrangement) const {
  if (arrangement == kOpenArrangements) return openNodes_;
  if (arrangement >= static_cast<int>(arrangements_.size()) || arrangement < -1)
    throw Error("KRRT: no object arrangement " + std::to_string(arrangement));
  return arrangement >= 0 ? arrangements_[static_cast<std::size_t>(arrangement)] : nn_;
}

KRRT::Node* KRRT::selectNear(const Pose& p, int arrangement) {
  const auto& structure = structureOf(arrangement);
  for (;;) {
    if (structure->size() == 0) return nullptr;
    Node* n = const_cast<Node*>(nearest(p, arrangement));
    if (!n->pending) return n;
    Evaluation e;
    const bool passed = evaluateEdge(*n->parent, n->u, n->steps, n->iteration, n->freeMotion, e);
    if (interrupted_) return nullptr;  // T_max: the node stays pending, undecided
    if (passed) {
      n->pending = false;
      countEvaluated(*n, 1);
      n->confidence = e.c;
      n->region = std::move(e.region);
      n->particles = std::move(e.particles);
      n->particleTargets = std::move(e.particleTargets);
      n->goalDistance = goalDistanceOf(*n);
      bestGoalDistance_ = std::min(bestGoalDistance_, n->goalDistance);
      return n;
    }
    // The eager order would never have added it: out of the tree, and the next nearest node.
    n->confidence = e.c;
    n->pending = false;
    n->rejected = true;
    ++rejectedByConfidence_;
    ++lazilyRejected_;
    // A node that stayed in the structure would be selected and evaluated again forever.
    removeFromSelection(n);
  }
}

bool KRRT::evaluateEdge(const Node& parent, const std::vector<double>& u, int steps, std::uint64_t iteration,
                        bool freeMotion, Evaluation& out) {
  out.c = 1.0;
  out.region = parent.region;
  if (settings_.useConfidence && (!parent.particles.empty() || hasSpread(parent.region))) {
    // A free motion's trials only differ at their sampled starts: a few steps settle them.
    const bool settle = settings_.settleFreeTrials && freeMotion && parent.particles.empty() &&
                        steps > FreeMotionProbe::kSettleSteps &&
                        freeProbe_.settled(parent.state->world, parent.region);
    if (settle) ++settledEdges_;
    Confidence conf =
        confidenceIndex(parent, u, steps, iteration, settle ? FreeMotionProbe::kSettleSteps : -1, true);
    out.c = conf.c;
    if (out.c > settings_.robustnessThreshold) {
      out.region = context_.uncertainty().update(conf.nearTrials, conf.newTrials, parent.region);
      for (std::size_t i = 0; i < conf.valid.size(); ++i) {
        out.particles.push_back(*conf.newTrials[i]);
        out.particleTargets.push_back(parent.particleTargets[conf.valid[i]]);
      }
    }
  }
  return out.c > settings_.robustnessThreshold || !settings_.useConfidence;
}

void KRRT::checkGoal(Node& node, std::uint64_t iteration) {
  const auto& w = node.state->world;
  if (!context_.goal().contains(node.state->ee, w.bodies[static_cast<std::size_t>(context_.checker().target())].pose,
                                context_.targetSigma(node.region), w.fingers))
    return;
  // Path confidence: the trials must also end graspable (more than R_threshold of n).
  // A rejected node leaves the nearest-neighbour structure: candidates from it start
  // inside R_goal, stop after one step and would be chosen as near-copies of it.
  if (!node.particles.empty() && graspableFraction(node) <= settings_.robustnessThreshold) {
    ++rejectedPlans_;
    node.goalRejected = true;
    removeFromSelection(&node);
  } else if (settings_.validationTrials <= 0 || validatePlan(node, iteration, stop_)) {
    solution_ = &node;
  } else if (interrupted_) {
    // T_max stopped the replays: not a rejected plan; the node stays an approximate path's end.
  } else {
    // Its children would start inside R_goal and fail validation the same way.
    ++rejectedPlans_;
    node.goalRejected = true;
    removeFromSelection(&node);
  }
}

const KRRT::Node* KRRT::nearest(const Pose& p, int arrangement) const {
  if (!query_) query_ = static_cast<StateType*>(si_->allocState());
  query_->ee = p;
  Node q;
  q.state = query_;
  const auto& structure = structureOf(arrangement);
  if (structure->size() == 0) {
    q.state = nullptr;
    return nullptr;
  }
  Node* found = structure->nearest(&q);
  // GNAT picks its pivots with an OMPL RNG seeded per process, so which of several nodes at the
  // same distance it answers changed from run to run (a tree node more or less at 1950
  // iterations): take the nearest of every node within a hair of that distance, the oldest of
  // equals.
  const double w = context_.run().planner.rotationWeight;
  double best = poseDistance(found->state->ee, p, w);
  nearTies_.clear();
  structure->nearestR(&q, best + 1e-9 * (1.0 + best), nearTies_);
  for (Node* n : nearTies_) {
    const double d = poseDistance(n->state->ee, p, w);
    if (d < best || (d == best && n->order < found->order)) {
      best = d;
      found = n;
    }
  }
  q.state = nullptr;
  return found;
}

int KRRT::searchControls(const Node& near, const Pose& pRand, std::uint64_t iteration, double maxTcpSpeed) {
  const int k = std::max(1, settings_.controlSamples);
  const auto& limits = context_.controlLimits();
  candidates_.resize(static_cast<std::size_t>(k));
  candidateStates_.resize(static_cast<std::size_t>(k));
  const Vec3 targetSigma = context_.targetSigma(near.region);
  // Draw every candidate's control up front from its own stream: independent of thread count.
  for (int j = 0; j < k; ++j) {
    Rng rng(streamSeed(settings_.seed, iteration, static_cast<std::uint64_t>(j), kTagCandidate));
    Candidate& c = candidates_[static_cast<std::size_t>(j)];
    c.u.resize(limits.size());
    for (std::size_t i = 0; i < limits.size(); ++i) c.u[i] = rng.uniform(-limits[i], limits[i]);
    c.steps = rng.uniformInt(settings_.minSteps, settings_.maxSteps);
    const auto& w = near.state->world;
    const double finger = w.fingers.empty() ? 0.0 : w.fingers.front();
    const double duration = c.steps * context_.run().physics.timeStep;
    if (j < settings_.steeredControls) {
      c.u = steeredControl(w.q, finger, pRand, duration, maxTcpSpeed);
    } else if (j < settings_.steeredControls + settings_.goalSteeredControls) {
      const Pose goal =
          nearestGoalPose(near.state->ee, w.bodies[static_cast<std::size_t>(context_.checker().target())].pose, targetSigma);
      c.u = steeredControl(w.q, finger, goal, duration);
    }
  }
  GoalStop stop{&context_.goal(), targetSigma, &context_};
  const Pose reference = context_.startTargetPose();
  const double w = context_.run().planner.rotationWeight;
  // Only fresh trials from a spread region can be settled (KrrtSettings::settleFreeTrials).
  const bool watchFree = settings_.settleFreeTrials && settings_.useConfidence && near.particles.empty() &&
                         hasSpread(near.region);
  auto propagate = [&](std::size_t j, int worker) {
    const double t0 = nowSeconds();
    Candidate& c = candidates_[j];
    ProfileCounters& counters = itemCounters_[j];
    c.propagated = true;
    FreeMotionWatch watch{&freeProbe_, &near.region, watchFree};
    bool superseded = false;
    const Interrupt interrupt = stopWhenSuperseded(c.rank, superseded);
    c.outcome = propagateControl(context_.pool().world(worker), context_.checker(), near.state->world, c.u,
                                 c.steps, reference, &stop, candidateStates_[j], counters, &watch, Rules::All,
                                 &interrupt);
    if (c.outcome.validity == Validity::Interrupted && !superseded) interrupted_ = true;
    c.free = watch.free;
    c.distance = poseDistance(context_.endEffector(candidateStates_[j]), pRand, w);
    counters.busySeconds += nowSeconds() - t0;
  };
  for (Candidate& c : candidates_) {
    c.propagated = false;
    c.rank = static_cast<std::size_t>(-1);
  }
  itemCounters_.assign(static_cast<std::size_t>(k), ProfileCounters{});
  if (settings_.predictedCandidates) {
    const int chosen = searchInPredictedOrder(near, pRand, stop.targetSigma, propagate);
    const std::size_t last = chosen < 0 ? candidates_.size() : candidates_[static_cast<std::size_t>(chosen)].rank;
    tallyItems([&](std::size_t j) { return candidates_[j].rank <= last; });
    return chosen;
  }
  context_.pool().parallelFor(static_cast<std::size_t>(k), propagate);
  tallyItems([](std::size_t) { return true; });
  int best = -1;
  for (int j = 0; j < k; ++j) {
    const Candidate& c = candidates_[static_cast<std::size_t>(j)];
    if (c.outcome.validity != Validity::Valid) continue;
    if (best < 0) {
      best = j;
      continue;
    }
    const Candidate& b = candidates_[static_cast<std::size_t>(best)];
    if (c.outcome.reachedGoal != b.outcome.reachedGoal) {
      if (c.outcome.reachedGoal) best = j;
    } else if (c.distance < b.distance) {
      best = j;
    }
  }
  return best;
}

int KRRT::searchInPredictedOrder(const Node& near, const Pose& pRand, const Vec3& targetSigma,
                                 const std::function<void(std::size_t, int)>& propagate) {
  const WorldState& from = near.state->world;
  const Pose& target = from.bodies[static_cast<std::size_t>(context_.checker().target())].pose;
  const double dt = context_.run().physics.timeStep;
  const double w = context_.run().planner.rotationWeight;
  const int k = static_cast<int>(candidates_.size());
  const int goalBegin = settings_.steeredControls, goalEnd = goalBegin + settings_.goalSteeredControls;
  // Rank key: (does not pass through R_goal, predicted end distance to p_rand). The prediction is
  // forward kinematics of q + u t: the joint motors track the commanded velocities closely, and
  // contacts that would bend the motion are what the propagation then finds out.
  struct Ranked {
    int missesGoal;
    double distance;
    int index;
  };
  std::vector<Ranked> order;
  order.reserve(static_cast<std::size_t>(k));
  WorldState probe;
  probe.fingers = from.fingers;
  probe.q = from.q;  // sized once; at() overwrites every joint
  for (int j = 0; j < k; ++j) {
    const Candidate& c = candidates_[static_cast<std::size_t>(j)];
    auto at = [&](int step) {
      for (std::size_t i = 0; i < probe.q.size(); ++i) probe.q[i] = from.q[i] + c.u[i] * dt * step;
      return context_.endEffector(probe);
    };
    // Only the R_goal-steered controls are expected to pass through R_goal (the others may
    // still reach it, which the propagation's goal stop records); those are checked per step.
    bool goal = false;
    Pose end = at(c.steps);
    if (j >= goalBegin && j < goalEnd) {
      for (int s = 1; s <= c.steps && !goal; ++s) {
        const Pose p = at(s);
        if (context_.goal().contains(p, target, targetSigma, from.fingers)) {
          goal = true;
          end = p;
        }
      }
    }
    order.push_back({goal ? 0 : 1, poseDistance(end, pRand, w), j});
  }
  std::stable_sort(order.begin(), order.end(), [](const Ranked& a, const Ranked& b) {
    return a.missesGoal != b.missesGoal ? a.missesGoal < b.missesGoal : a.distance < b.distance;
  });
  // The first valid one in rank order wins, so the choice does not depend on the thread count
  // (only how many candidates past it were propagated too).
  for (std::size_t i = 0; i < order.size(); ++i) candidates_[static_cast<std::size_t>(order[i].index)].rank = i;
  auto valid = [&](std::size_t rank) {
    return candidates_[static_cast<std::size_t>(order[rank].index)].outcome.validity == Validity::Valid;
  };
  const std::size_t chosen = context_.pool().parallelPrefix(
      order.size(), [&](std::size_t i, int worker) { propagate(static_cast<std::size_t>(order[i].index), worker); },
      valid);
  return chosen < order.size() ? order[chosen].index : -1;
}

Pose KRRT::nearestGoalPose(const Pose& tcp, const Pose& target, const Vec3& targetSigma) const {
  const Mat3 r = tcp.rotation();
  const Vec3 approach = r.col(2);
  const double heading = std::atan2(approach.y(), approach.x());
  const GoalRegion& goal = context_.goal();
  auto centreAt = [&](double h) {
    const Quat a = RegionBiasedPoseSampler::preGraspOrientation(h, false);
    const Quat b = RegionBiasedPoseSampler::preGraspOrientation(h, true);
    const bool flip = rotationAngle(tcp.orientation, b) < rotationAngle(tcp.orientation, a);
    return goal.centre(target, GoalRegion::pitchedDown(flip ? b : a, goal.approachPitch()), targetSigma);
  };
  // A target that is not round about the vertical (a box, a lying cylinder) fits the opening
  // only from some headings: steer at the nearest of them, not at a centre outside R_goal.
  const Pose here = centreAt(heading);
  if (!goal.headingMatters(target)) return here;
  const std::vector<double> open(context_.scene().robotModel->fingerJoints().size(), goal.heldFingerPosition());
  if (goal.contains(here, target, targetSigma, open)) return here;
  constexpr double kStep = 0.01;  // rad: a square box 5 cm wide fits a 10 cm opening at 2 sigma = 2 cm within +-0.014 rad of its faces
  for (int i = 1; i * kStep <= 3.14159265358979323846; ++i) {
    for (const double h : {heading + i * kStep, heading - i * kStep}) {
      const Pose p = centreAt(h);
      if (goal.contains(p, target, targetSigma, open)) return p;
    }
  }
  return here;
}

std::vector<double> KRRT::steeredControl(const std::vector<double>& q, double finger, const Pose& goal,
                                        double duration, double maxTcpSpeed) const {
  // Per-call error caps keep the linearisation meaningful; the tree takes the rest.
  constexpr double kMaxTranslation = 0.10;  // m
  constexpr double kMaxRotation = 0.6;      // rad
  constexpr double kDamping = 0.05;
  constexpr double kDelta = 1e-6;           // rad, finite-difference step
  const std::size_t n = q.size();
  WorldState probe;
  probe.q = q;
  probe.fingers.assign(1, finger);
  const Pose p0 = context_.endEffector(probe);
  Eigen::Matrix<double, 6, 1> e;
  Vec3 dp = goal.position - p0.position;
  if (dp.norm() > kMaxTranslation) dp *= kMaxTranslation / dp.norm();
  Eigen::AngleAxisd aa(goal.orientation * p0.orientation.conjugate());
  Vec3 dr = aa.angle() * aa.axis();
  if (aa.angle() > 3.14159265358979323846) dr = (aa.angle() - 2 * 3.14159265358979323846) * aa.axis();
  if (dr.norm() > kMaxRotation) dr *= kMaxRotation / dr.norm();
  // A push must reach its object slower than the contact-velocity limit: shorten the whole step.
  // A finger point kLever from the TCP moves |dp| + kLever |dr| at most, so rotation counts too.
  constexpr double kLever = 0.10;  // m, bounds the TCP-to-fingertip/palm distance of a parallel gripper
  const double reach = maxTcpSpeed * duration;
  const double sweep = dp.norm() + kLever * dr.norm();
  if (sweep > reach) {
    const double f = reach / sweep;
    dp *= f;
    dr *= f;
  }
  e << dp, dr;
  Eigen::Matrix<double, 6, Eigen::Dynamic> jac(6, static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    probe.q = q;
    probe.q[i] += kDelta;
    const Pose pi = context_.endEffector(probe);
    const Eigen::AngleAxisd d(pi.orientation * p0.orientation.conjugate());
    jac.block<3, 1>(0, static_cast<Eigen::Index>(i)) = (pi.position - p0.position) / kDelta;
    jac.block<3, 1>(3, static_cast<Eigen::Index>(i)) = d.angle() * d.axis() / kDelta;
  }
  const Eigen::Matrix<double, 6, 6> jjt =
      jac * jac.transpose() + kDamping * kDamping * Eigen::Matrix<double, 6, 6>::Identity();
  const Eigen::VectorXd dq = jac.transpose() * jjt.ldlt().solve(e);
  std::vector<double> u(n);
  const auto& limits = context_.controlLimits();
  double scale = 1.0;
  for (std::size_t i = 0; i < n; ++i) {
    u[i] = dq[static_cast<Eigen::Index>(i)] / std::max(duration, 1e-9);
    if (std::abs(u[i]) > limits[i]) scale = std::min(scale, limits[i] / std::abs(u[i]));
  }
  for (auto& v : u) v *= scale;
  return u;
}

void KRRT::tallyItems(const std::function<bool(std::size_t)>& counted) {
  ProfileCounters& total = context_.counters().front();
  for (std::size_t i = 0; i < itemCounters_.size(); ++i) {
    const ProfileCounters& c = itemCounters_[i];
    if (counted(i)) {
      total.add(c);
      continue;
    }
    // Superseded: only the time it took, and its steps apart.
    ProfileCounters time;
    time.stepSeconds = c.stepSeconds;
    time.restoreSeconds = c.restoreSeconds;
    time.drawSeconds = c.drawSeconds;
    time.validitySeconds = c.validitySeconds;
    time.busySeconds = c.busySeconds;
    time.supersededSteps = c.steps;
    total.add(time);
  }
}

Interrupt KRRT::stopWhenSuperseded(std::size_t item, bool& superseded) const {
  const Interrupt* tMax = context_.interrupt();
  WorkerPool& pool = context_.pool();
  return [tMax, &pool, item, &superseded] {
    if (pool.superseded(item)) return superseded = true;
    return tMax && (*tMax)();
  };
}

KRRT::Confidence KRRT::confidenceIndex(const Node& near, const std::vector<double>& u, int steps,
                                       std::uint64_t iteration, int trialSteps, bool stopOnceRejected) {
  Confidence result;
  if (trialSteps < 0 || trialSteps > steps) trialSteps = steps;
  const int n = std::max(1, settings_.confidenceSamples);
  const BodyId target = context_.checker().target();
  const bool carried = !near.particles.empty();
  const std::size_t trials = carried ? near.particles.size() : static_cast<std::size_t>(n);
  if (!carried) trialNear_.resize(std::max(trialNear_.size(), trials));
  trialNew_.resize(std::max(trialNew_.size(), trials));
  trialValid_.assign(trials, 0);
  itemCounters_.assign(trials, ProfileCounters{});
  const SeparatedDraw& draw = context_.separatedDraw();
  // Worker 0 is this thread, idle until parallelFor.
  const Overlaps nearOverlaps =
      carried ? Overlaps{} : draw.centreOverlaps(context_.pool().world(0), near.state->world, near.region);
  auto trial = [&](std::size_t t, int worker) {
    const double t0 = nowSeconds();
    ProfileCounters& counters = itemCounters_[t];
    // Carried trials start from the node's own copies; fresh ones are drawn into trialNear_.
    const WorldState* start = carried ? &near.particles[t] : &trialNear_[t];
    IPhysicsWorld& world = context_.pool().world(worker);
    Pose reference;
    if (carried) {
      reference = near.particleTargets[t];
    } else {
      Rng rng(streamSeed(settings_.seed, iteration, t, kTagTrial));
      counters.refusedDraws +=
          static_cast<std::uint64_t>(draw.sample(world, near.state->world, near.region, nearOverlaps, rng, trialNear_[t]));
      counters.drawSeconds += nowSeconds() - t0;
      // The target may not move away from where this trial placed it.
      reference = trialNear_[t].bodies[static_cast<std::size_t>(target)].pose;
    }
    bool superseded = false;
    const Interrupt interrupt = stopWhenSuperseded(t, superseded);
    ControlOutcome o = propagateControl(world, context_.checker(), *start, u, trialSteps, reference, nullptr,
                                        trialNew_[t], counters, nullptr, Rules::All, &interrupt);
    bool valid = o.validity == Validity::Valid && o.steps == trialSteps;
    // A settled free motion's trial runs on while an object still moves (free_motion.h).
    const double rest = (steps - trialSteps) * context_.run().physics.timeStep;
    if (valid && trialSteps < steps &&
        !freeProbe_.atRest(trialNew_[t], rest)) {
      const WorldState reached = trialNew_[t];
      o = propagateControl(world, context_.checker(), reached, u, steps - trialSteps, reference, nullptr, trialNew_[t],
                           counters, nullptr, Rules::All, &interrupt);
      valid = o.validity == Validity::Valid && o.steps == steps - trialSteps;
    }
    if (o.validity == Validity::Interrupted && !superseded) interrupted_ = true;
    trialValid_[t] = valid ? 1 : 0;
    counters.trialSteps += counters.steps;
    counters.busySeconds += nowSeconds() - t0;
  };
  // The trials that count: all, or with stopOnceRejected those up to the one whose failure put
  // c > R_threshold out of reach (a worker may have run some past it; they are not counted, so c
  // and the counters do not depend on the thread count or on timing).
  std::size_t counted = trials;
  if (!stopOnceRejected) {
    context_.pool().parallelFor(trials, trial);
  } else {
    int passed = 0;
    const std::size_t decided = context_.pool().parallelPrefix(trials, trial, [&](std::size_t t) {
      passed += trialValid_[t];
      return static_cast<double>(passed + static_cast<int>(trials - t - 1)) / n <= settings_.robustnessThreshold;
    });
    if (decided < trials) counted = decided + 1;
  }
  tallyItems([&](std::size_t t) { return t < counted; });
  int valid = 0;
  for (std::size_t t = 0; t < counted; ++t) {
    if (!trialValid_[t]) continue;
    ++valid;
    result.nearTrials.push_back(carried ? &near.particles[t] : &trialNear_[t]);
    result.newTrials.push_back(&trialNew_[t]);
    if (carried) result.valid.push_back(t);
  }
  result.c = static_cast<double>(valid) / static_cast<double>(n);
  return result;
}

double KRRT::graspableFraction(const Node& node) const {
  const BodyId target = context_.checker().target();
  std::size_t ok = 0;
  for (const WorldState& p : node.particles)
    if (context_.goal().graspable(context_.endEffector(p), p.bodies[static_cast<std::size_t>(target)].pose,
                                  p.fingers))
      ++ok;
  return static_cast<double>(ok) / static_cast<double>(std::max(1, settings_.confidenceSamples));
}

bool KRRT::validatePlan(const Node& goal, std::uint64_t iteration, const std::function<bool()>& stop) {
  std::vector<const Node*> path;
  for (const Node* n = &goal; n->parent; n = n->parent) path.insert(path.begin(), n);
  const Node& root = *nodes_.front();
  const BodyId target = context_.checker().target();
  const auto m = static_cast<std::size_t>(settings_.validationTrials);
  validationOk_.assign(m, 0);
  validationStates_.resize(static_cast<std::size_t>(2 * context_.pool().size()));
  const SeparatedDraw& draw = context_.separatedDraw();
  const Overlaps rootOverlaps = draw.centreOverlaps(context_.pool().world(0), root.state->world, root.region);
  auto replay = [&](std::size_t t, int worker) {
    const double t0 = nowSeconds();
    ProfileCounters& counters = context_.counters()[static_cast<std::size_t>(worker)];
    WorldState& a = validationStates_[static_cast<std::size_t>(2 * worker)];
    WorldState& b = validationStates_[static_cast<std::size_t>(2 * worker + 1)];
    Rng rng(streamSeed(settings_.seed, iteration, t, kTagValidation));
    counters.refusedDraws += static_cast<std::uint64_t>(
        draw.sample(context_.pool().world(worker), root.state->world, root.region, rootOverlaps, rng, a));
    counters.drawSeconds += nowSeconds() - t0;
    const Pose reference = a.bodies[static_cast<std::size_t>(target)].pose;
    bool ok = true;
    for (const Node* n : path) {
      const ControlOutcome o = propagateControl(context_.pool().world(worker), context_.checker(), a, n->u,
                                                n->steps, reference, nullptr, b, counters, nullptr, Rules::All,
                                                context_.interrupt());
      std::swap(a, b);
      if (o.validity == Validity::Interrupted) interrupted_ = true;
      if (o.validity != Validity::Valid) {
        ok = false;
        break;
      }
    }
    if (ok)
      ok = context_.goal().graspable(context_.endEffector(a), a.bodies[static_cast<std::size_t>(target)].pose,
                                     a.fingers);
    validationOk_[t] = ok ? 1 : 0;
    counters.busySeconds += nowSeconds() - t0;
  };
  // Chunks of a fixed size, not of the thread count, so where the replays stop does not depend
  // on it; the answer is the one all m replays would give.
  const double need = settings_.validationSuccess;
  std::size_t passed = 0;
  for (std::size_t begin = 0; begin < m; begin += kValidationChunk) {
    if (stop && stop()) {
      interrupted_ = true;
      return false;
    }
    const std::size_t count = std::min(kValidationChunk, m - begin);
    context_.pool().parallelFor(count, [&](std::size_t i, int worker) { replay(begin + i, worker); });
    for (std::size_t t = begin; t < begin + count; ++t) passed += static_cast<std::size_t>(validationOk_[t]);
    const std::size_t left = m - begin - count;
    if (static_cast<double>(passed) / static_cast<double>(m) >= need) return true;
    if (static_cast<double>(passed + left) / static_cast<double>(m) < need) return false;
  }
  return static_cast<double>(passed) / static_cast<double>(m) >= need;
}

namespace {
template <typename NodeT>
std::vector<const NodeT*> rootPath(const NodeT* end) {
  std::vector<const NodeT*> path;
  for (const NodeT* n = end; n; n = n->parent) path.push_back(n);
  std::reverse(path.begin(), path.end());
  return path;
}
}  // namespace

std::vector<const KRRT::Node*> KRRT::solutionNodes() const { return rootPath(solution_); }

std::vector<const KRRT::Node*> KRRT::approximateNodes() const {
  if (solution_) return solutionNodes();
  // Pending nodes have not passed their confidence index; the others below are out of the tree.
  const Node* best = nullptr;
  for (const Node* n : nodes_)
    if (!n->pending && !n->rejected && !n->goalRejected && (!best || n->goalDistance < best->goalDistance)) best = n;
  if (!best || !best->parent) return {};
  return rootPath(best);
}

ob::PlannerStatus KRRT::solve(const ob::PlannerTerminationCondition& ptc) {
  checkValidity();
  // Plan validation (checkGoal) looks at the time limit between its replays.
  stop_ = [&ptc] { return ptc(); };
  interrupted_ = false;
  struct ResetStop {
    std::function<bool()>& stop;
    ~ResetStop() { stop = nullptr; }
  } resetStop{stop_};
  if (nodes_.empty()) {
    const ob::State* start = pis_.nextStart();
    if (!start) return ob::PlannerStatus::INVALID_START;
    const auto* s = static_cast<const StateType*>(start);
    const SceneDescription& scene = context_.scene();
    UncertaintyRegion region = context_.uncertainty().initialRegion(
        s->world, scene.uncertainty.positionSigma, scene.uncertainty.yawSigma);
    const bool spread = hasSpread(region);
    Node* root = addNode(nullptr, s->world, {}, 0, 1.0, std::move(region));
    if (settings_.pathConfidence && settings_.useConfidence && spread) {
      const int n = std::max(1, settings_.confidenceSamples);
      const BodyId target = context_.checker().target();
      root->particles.resize(static_cast<std::size_t>(n));
      const SeparatedDraw& draw = context_.separatedDraw();
      IPhysicsWorld& world = context_.pool().world(0);
      const double t0 = nowSeconds();
      const Overlaps rootOverlaps = draw.centreOverlaps(world, root->state->world, root->region);
      for (int t = 0; t < n; ++t) {
        Rng rng(streamSeed(settings_.seed, 0, static_cast<std::uint64_t>(t), kTagParticle));
        WorldState& p = root->particles[static_cast<std::size_t>(t)];
        context_.counters().front().refusedDraws +=
            static_cast<std::uint64_t>(draw.sample(world, root->state->world, root->region, rootOverlaps, rng, p));
        root->particleTargets.push_back(p.bodies[static_cast<std::size_t>(target)].pose);
      }
      // Busy time too, so the profile's shares add up (the trials' draws are inside theirs).
      const double drawn = nowSeconds() - t0;
      context_.counters().front().drawSeconds += drawn;
      context_.counters().front().busySeconds += drawn;
    }
  }
  const double startTime = nowSeconds();
  double lastProgress = startTime;
  auto report = [&] {
    if (!progress) return;
    Progress p;
    p.elapsed = nowSeconds() - startTime;
    p.iterations = iterations_;
    p.treeSize = treeSize();
    p.propagations = context_.totalCounters().propagations;
    p.bestGoalDistance = bestGoalDistance_;
    progress(p);
  };

  // A start already in R_goal is solved by the empty plan.
  {
    Node* r = nodes_.front();
    const BodyId target = context_.checker().target();
    if (context_.goal().contains(r->state->ee, r->state->world.bodies[static_cast<std::size_t>(target)].pose,
                                 context_.targetSigma(r->region), r->state->world.fingers))
      solution_ = r;
  }

  const BodyId target = context_.checker().target();
  while (!solution_ && !ptc()) {
    if (settings_.maxIterations && iterations_ >= settings_.maxIterations) break;
    const std::uint64_t it = iterations_++;
    Rng rng(streamSeed(settings_.seed, it, 0, kTagIteration));
    Pose pRand;
    double maxTcpSpeed = std::numeric_limits<double>::infinity();
    if (settings_.goalBias > 0.0 && rng.uniform01() < settings_.goalBias) {
      const Pose& t = context_.startTargetPose();
      const Vec3 toTarget = t.position - context_.scene().robot.basePose.position;
      const double heading = std::atan2(toTarget.y(), toTarget.x()) + rng.uniform(-0.5, 0.5) * 3.14159265358979323846;
      const Quat level = RegionBiasedPoseSampler::preGraspOrientation(heading, rng.uniform01() < 0.5);
      pRand = context_.goal().centre(t, GoalRegion::pitchedDown(level, context_.goal().approachPitch()),
                                     context_.targetSigma(nodes_.front()->region));
    } else if (settings_.pushBias > 0.0 && !pushSampler_.empty() && rng.uniform01() < settings_.pushBias) {
      pRand = pushSampler_.sample(rng);
      // Below the contact-velocity limit (validity), with a margin for the arm's tracking lag.
      maxTcpSpeed = kPushSpeedFraction * context_.run().validity.contactVelocityThreshold;
    } else {
      pRand = sampler_.sample(rng);
    }
    // The draw comes last so that arrangement_bias 0 leaves every other draw of the stream as it was.
    int arrangement = -1;
    if (settings_.arrangementBias > 0.0 && arrangements_.size() > 1 && rng.uniform01() < settings_.arrangementBias) {
      if (settings_.approachClearance && !arrangementOpen_.front() && openEvaluated_ > 0) {
        arrangement = kOpenArrangements;
      } else {
        arrangement = rng.uniformInt(0, static_cast<int>(arrangements_.size()) - 1);
        if (arrangementEvaluated_[static_cast<std::size_t>(arrangement)] == 0) arrangement = -1;
      }
    }
    Node* near = settings_.lazyConfidence ? selectNear(pRand, arrangement)
                                          : const_cast<Node*>(nearest(pRand, arrangement));
    if (!near && arrangement != -1 && !interrupted_) near = selectNear(pRand);  // every node of it failed
    if (!near) break;  // T_max stopped a node's evaluation (the root is evaluated and never removed)
    const int chosen = searchControls(*near, pRand, it, maxTcpSpeed);
    if (interrupted_) break;  // T_max inside a candidate: nothing to count
    if (chosen < 0) {
      ++noValidControl_;
      // A dead end: no control lasted past the shortest duration (so none could have made a
      // child), and the objects broke a rule by their own motion in at least one (a ball rolling
      // off, a can tipping onto the target), which no other control would have stopped. When none
      // was valid, every candidate ran (none was superseded).
      const auto within = [&](const Candidate& c) { return c.propagated && c.outcome.steps <= settings_.minSteps; };
      const bool dead = std::all_of(candidates_.begin(), candidates_.end(), within) &&
                        std::any_of(candidates_.begin(), candidates_.end(),
                                    [](const Candidate& c) { return isObjectRule(c.outcome.validity); });
      if (dead && near->parent) {
        near->deadEnd = true;
        ++deadEnds_;
        removeFromSelection(near);
      }
    } else if (settings_.coastSteps > 0 && !coastsClear(candidateStates_[static_cast<std::size_t>(chosen)])) {
      ++coastRejected_;
    } else {
      const Candidate& cand = candidates_[static_cast<std::size_t>(chosen)];
      const WorldState& end = candidateStates_[static_cast<std::size_t>(chosen)];
      const bool trials = settings_.useConfidence && (!near->particles.empty() || hasSpread(near->region));
      // Alg. 3 never lowers the target's sigma_xy and R_goal shrinks as sigma_xy grows; sigma_yaw
      // only widens the target (R_goal takes its widest pose within k sigma_yaw, the unturned one
      // included), so R_goal for (the parent's sigma_xy, sigma_yaw = 0) holds every R_goal the
      // node can get from Alg. 3. A node outside it cannot be a goal node: it may wait.
      const auto& tw = end.bodies[static_cast<std::size_t>(target)].pose;
      Vec3 loosest = context_.targetSigma(near->region);
      loosest.z() = 0.0;
      const bool mayBeGoal = context_.goal().contains(context_.endEffector(end), tw, loosest, end.fingers);
      // A node opening an arrangement is evaluated at once too: the eager order has that cell
      // (drawn among by arrangement_bias, judged open or not) only if the node passes.
      if (trials && settings_.lazyConfidence && !mayBeGoal && !opensArrangement(end)) {
        Node* node = addNode(near, end, cand.u, cand.outcome.steps, 1.0, near->region, /*pending=*/true);
        node->iteration = it;
        node->freeMotion = cand.free;
      } else {
        Evaluation e;
        const bool passed = evaluateEdge(*near, cand.u, cand.outcome.steps, it, cand.free, e);
        if (interrupted_) break;  // T_max inside a trial: the edge is undecided
        if (passed) {
          Node* node = addNode(near, end, cand.u, cand.outcome.steps, e.c, std::move(e.region));
          node->iteration = it;
          node->freeMotion = cand.free;
          node->particles = std::move(e.particles);
          node->particleTargets = std::move(e.particleTargets);
          checkGoal(*node, it);
        } else {
          ++rejectedByConfidence_;
        }
      }
    }
    if (progress && nowSeconds() - lastProgress >= progressInterval) {
      lastProgress = nowSeconds();
      report();
    }
  }
  report();

  // Without a solution, the path to the node nearest R_goal is OMPL's approximate solution.
  const std::vector<const Node*> nodes = approximateNodes();
  if (nodes.empty()) return ob::PlannerStatus::TIMEOUT;
  auto path = std::make_shared<oc::PathControl>(si_);
  for (const Node* n : nodes) {
    if (n->parent) path->append(n->state, n->control, n->steps * siC_->getPropagationStepSize());
    else path->append(n->state);
  }
  const bool exact = solution_ != nullptr;
  pdef_->addSolutionPath(path, !exact, exact ? 0.0 : nodes.back()->goalDistance, getName());
  return exact ? ob::PlannerStatus::EXACT_SOLUTION : ob::PlannerStatus::APPROXIMATE_SOLUTION;
}

void KRRT::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  const double dt = siC_->getPropagationStepSize();
  for (const Node* n : nodes_) {
    if (n->rejected) continue;
    if (n->parent)
      data.addEdge(ob::PlannerDataVertex(n->parent->state), ob::PlannerDataVertex(n->state),
                   oc::PlannerDataEdgeControl(n->control, n->steps * dt));
    else
      data.addStartVertex(ob::PlannerDataVertex(n->state));
  }
  if (solution_) data.addGoalVertex(ob::PlannerDataVertex(solution_->state));
}

}  // namespace kpmp
