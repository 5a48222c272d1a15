// planRun: the facade over KRRT and the OMPL baselines.
#include "planner/plan_run.h"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/control/PathControl.h>
#include <ompl/control/SimpleDirectedControlSampler.h>
#include <ompl/control/planners/est/EST.h>
#include <ompl/control/planners/kpiece/KPIECE1.h>
#include <ompl/control/planners/pdst/PDST.h>
#include <ompl/control/planners/rrt/RRT.h>
#include <ompl/control/planners/sst/SST.h>
#include <ompl/util/Console.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include "planner/approach_clearance.h"
#include "planner/context.h"
#include "planner/krrt.h"
#include "planner/ompl_glue.h"

namespace kpmp {
namespace ob = ompl::base;
namespace oc = ompl::control;

namespace {

constexpr std::uint64_t kTagGoal = 0x474f414cULL;

/// A stock OMPL planner whose private random stream is seeded from the run's seed (OMPL's global
/// seed can be set only once per process, which would make a sweep's runs depend on order).
template <class P>
class Seeded : public P {
 public:
  Seeded(const oc::SpaceInformationPtr& si, std::uint64_t seed) : P(si) {
    this->rng_.setLocalSeed(static_cast<std::uint_fast32_t>(mix64(seed) & 0xffffffffu));
  }
};

void fillStats(PlanStatistics& stats, const ProfileCounters& total) {
  stats.propagations = total.propagations;
  stats.steps = total.steps;
  stats.trialSteps = total.trialSteps;
  stats.validityChecks = total.validityChecks;
  stats.refusedDraws = total.refusedDraws;
  stats.supersededSteps = total.supersededSteps;
  stats.engineStepSeconds = total.stepSeconds;
  stats.restoreSeconds = total.restoreSeconds;
  stats.drawSeconds = total.drawSeconds;
  stats.validitySeconds = total.validitySeconds;
  stats.cpuSeconds = total.busySeconds;
  stats.rejections.clear();
  for (std::size_t i = 1; i < total.rejections.size(); ++i)
    if (total.rejections[i]) stats.rejections[toString(static_cast<Validity>(i))] = total.rejections[i];
}

}  // namespace

namespace {
/// s of simulation with the arm held still that a start must stay valid for.
constexpr double kAtRestCheckSeconds = 0.2;

/// What to look at when the engine blows up on a scene: its physics parameters and the masses.
std::string cannotSimulate(const PhysicsOptions& physics) {
  char text[240];
  std::snprintf(text, sizeof text,
                "the engine cannot simulate this scene with physics.time_step %g s, solver_iterations %d and "
                "max_speed %g (look at the masses, sizes and friction of the scene's objects and the URDF too)",
                physics.timeStep, physics.solverIterations, physics.maxSpeed);
  return text;
}

/// Refuses a start the search could never leave: invalid without contacts (joint limits, self
/// collision, objects off the table) or with them (an object on the target, the arm in a fixed
/// body). The scene file is what a user edits to fix a start: name it, and the key at fault.
void requireValidStart(PlanningContext& context, const RunConfig& run) {
  const WorldState& start = context.startState();
  const Validity startVerdict = context.checker().checkWithoutContacts(start, context.startTargetPose());
  const std::string startKey = [&](Validity v) {
    return v == Validity::JointLimit || v == Validity::SelfCollision ? std::string("robot.initial_joints")
                                                                     : std::string("objects");
  }(startVerdict);
  if (startVerdict != Validity::Valid)
    throw Error(Diagnostic{run.scene->sourcePath, 0, 0, startKey,
                           std::string("the start state is invalid: ") + toString(startVerdict)});
  // A start whose contacts are already invalid (an object on the target, the arm in a fixed
  // body) would fail every propagation at its first step, and the search would spin until T_max.
  {
    IPhysicsWorld& world = context.pool().world(0);
    world.setState(start);
    const std::vector<Contact> contacts = world.detectContacts();
    for (const Contact& c : contacts) {
      const Validity v = context.checker().check(start, {c}, context.startTargetPose(), StepStatus::Ok);
      if (v == Validity::Valid) continue;
      const BodyTable& table = context.bodies();
      // Name the scene object of the pair (the non-target one if both are), at its line.
      BodyId named = table[c.a].objectIndex >= 0 ? c.a : c.b;
      if (table[c.a].objectIndex >= 0 && table[c.b].objectIndex >= 0 && table[named].role == BodyRole::Target)
        named = c.b == named ? c.a : c.b;
      const int index = table[named].objectIndex;
      char depth[32];
      std::snprintf(depth, sizeof depth, "%.1f", 1000.0 * c.depth);
      const std::string what = "the start state is invalid: " + std::string(toString(v)) + " (" + table[c.a].name +
                               " and " + table[c.b].name + " touch, " + depth + " mm deep); move them apart";
      if (index >= 0)
        throw Error(Diagnostic{run.scene->sourcePath, run.scene->objects[static_cast<std::size_t>(index)].sourceLine, 0,
                               "objects[" + std::to_string(index) + "].pose", what});
      const bool robotOnly = table[c.a].linkIndex >= 0 && table[c.b].linkIndex >= 0;
      throw Error(Diagnostic{run.scene->sourcePath, 0, 0, robotOnly ? "robot.initial_joints" : "robot", what});
    }
  }
  // A scene that breaks a rule with the arm held still (it blows up, an object slides off or
  // topples, the target drifts) breaks it in every propagation: the search would spin to T_max.
  // Only what no arm motion can avoid: a start at a joint limit may sag past it in an engine
  // with soft limits, and the search moves away from it.
  {
    IPhysicsWorld& world = context.pool().world(0);
    const double dt = run.physics.timeStep;
    const int steps = std::max(1, static_cast<int>(std::ceil(kAtRestCheckSeconds / dt)));
    ProfileCounters counters;
    WorldState end;
    const std::vector<double> still(context.controlLimits().size(), 0.0);
    const ControlOutcome o =
        propagateControl(world, context.checker(), start, still, steps, context.startTargetPose(), nullptr, end, counters);
    const bool unavoidable = o.validity == Validity::BlownUp || o.validity == Validity::ObjectFell ||
                             o.validity == Validity::TargetMoved || o.validity == Validity::ObjectHitTarget;
    if (unavoidable) {
      char when[64];
      std::snprintf(when, sizeof when, "%.3g s", o.steps * dt);
      std::string what = "the start state does not stay valid with the arm held still: " +
                         std::string(toString(o.validity)) + " after " + when + " in " + context.engine();
      const BodyTable& table = context.bodies();
      if (o.validity == Validity::BlownUp) {
        // The fastest object where it blew up (a non-finite one first) is the likely culprit: name
        // it at its line; a blow-up the objects only felt (the arm's) names none.
        int fastest = -1;
        double top = 1.0;  // m/s (+ rad/s): faster than anything resting or pushed
        for (std::size_t i = 0; i < run.scene->objects.size(); ++i) {
          const BodyState& b = end.bodies[static_cast<std::size_t>(table.ofObject(static_cast<int>(i)))];
          double speed = b.twist.linear.norm() + b.twist.angular.norm();
          if (!std::isfinite(speed) || !b.pose.position.allFinite()) speed = std::numeric_limits<double>::infinity();
          if (speed > top) {
            top = speed;
            fastest = static_cast<int>(i);
          }
        }
        if (fastest < 0)
          throw Error(Diagnostic{run.scene->sourcePath, 0, 0, "objects", what + ": " + cannotSimulate(run.physics)});
        const auto& object = run.scene->objects[static_cast<std::size_t>(fastest)];
        throw Error(Diagnostic{run.scene->sourcePath, object.sourceLine, 0, "objects[" + std::to_string(fastest) + "]",
                               what + " (" + object.name + " the fastest body there): " + cannotSimulate(run.physics)});
      }
      // Name the object that moved most, at its line; the target itself when it is what moved
      // (everything slides on a frictionless table under tilted gravity, the target with it).
      int moved = -1;
      double most = -1.0;
      for (std::size_t i = 0; i < run.scene->objects.size(); ++i) {
        const auto id = static_cast<std::size_t>(table.ofObject(static_cast<int>(i)));
        const double d = (end.bodies[id].pose.position - start.bodies[id].pose.position).norm();
        if (o.validity == Validity::TargetMoved ? static_cast<int>(i) == run.scene->targetIndex() : d > most) {
          most = d;
          moved = static_cast<int>(i);
          if (o.validity == Validity::TargetMoved) break;
        }
      }
      if (moved < 0) throw Error(Diagnostic{run.scene->sourcePath, 0, 0, "objects", what});
      char distance[64];
      std::snprintf(distance, sizeof distance, "; %s moved %.1f mm",
                    run.scene->objects[static_cast<std::size_t>(moved)].name.c_str(), 1000.0 * most);
      throw Error(Diagnostic{run.scene->sourcePath, run.scene->objects[static_cast<std::size_t>(moved)].sourceLine, 0,
                             "objects[" + std::to_string(moved) + "].pose", what + distance});
    }
  }
}
}  // namespace

StartReport checkStartState(const RunConfig& run, const ManipulationKnowledge& km, const EngineRegistry& engines) {
  PlanningContext context(run, km, engines, run.engine, 1);
  requireValidStart(context, run);
  const SceneDescription& scene = context.scene();
  const UncertaintyRegion region = context.uncertainty().initialRegion(
      context.startState(), scene.uncertainty.positionSigma, scene.uncertainty.yawSigma);
  const ApproachClearance clearance(scene, context.bodies(), context.goal(), context.uncertainty().bodies());
  StartReport report;
  report.approachOpen = clearance.open(context.startState(), region, context.targetSigma(region));
  report.approachOpenPastFixed = clearance.openPastFixed(context.startState(), context.targetSigma(region));
  return report;
}

Plan planRun(const RunConfig& runIn, const ManipulationKnowledge& km, const PlanOptions& options) {
  if (!runIn.scene || !runIn.scene->robotModel) throw Error("planRun: the run has no loaded scene");
  RunConfig run = runIn;
  if (options.engine) run.engine = *options.engine;
  if (options.seed) run.planner.seed = *options.seed;
  if (options.maxTime) run.planner.maxTime = *options.maxTime;
  if (options.threads) run.planner.threads = *options.threads;
  const std::string type = run.planner.type;
  bool known = false;
  for (const auto& t : plannerTypes()) known = known || t == type;
  if (!known) throw Error("unknown planner type '" + type + "' (krrt, rrt, kpiece, sst, est, pdst)");
  if (run.planner.threads < 1) throw Error("planner.threads must be >= 1");
  if (run.planner.controlDuration[0] < 1 || run.planner.controlDuration[1] < run.planner.controlDuration[0])
    throw Error("planner.control_duration must be 1 <= min <= max");

  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  // The stock planners are single-threaded: one world is enough for them.
  const int threads = type == "krrt" ? run.planner.threads : 1;
  PlanningContext context(run, km, options.engines, run.engine, threads);

  requireValidStart(context, run);

  Plan plan;
  plan.runPath = run.sourcePath;
  plan.runHash = run.sourcePath.empty() ? "" : fileHash(run.sourcePath);
  plan.scenePath = run.scene->sourcePath.empty() ? run.scenePath : run.scene->sourcePath;
  plan.sceneHash = plan.scenePath.empty() ? "" : fileHash(plan.scenePath);
  plan.robotHash = run.scene->robot.urdfPath.empty() ? "" : fileHash(run.scene->robot.urdfPath);
  for (const auto& [key, file] : run.knowledge.files())
    if (!file->empty()) plan.knowledgeHashes[key] = fileHash(*file);
  plan.engine = run.engine;
  plan.seed = run.planner.seed;
  plan.plannerType = type;
  plan.config = run;
  plan.config.scene.reset();
  const WorldState& start = context.startState();
  plan.start = start;
  const UncertaintyRegion initialRegion = context.uncertainty().initialRegion(
      start, run.scene->uncertainty.positionSigma, run.scene->uncertainty.yawSigma);
  plan.startObjects = context.estimates(start, initialRegion);
  const Vec3 sigma0 = context.targetSigma(initialRegion);
  if (auto problems = goalRegionProblems(run, context.goal(), context.startTargetPose(), sigma0); !problems.empty())
    throw Error(std::move(problems));

  auto si = omplglue::makeSpaceInformation(context, run.planner.seed);
  const int k = std::max(1, run.planner.controlSamples);
  si->setDirectedControlSamplerAllocator([k](const oc::SpaceInformation* s) {
    return std::make_shared<oc::SimpleDirectedControlSampler>(s, static_cast<unsigned int>(k));
  });
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  {
    ob::State* s = si->allocState();
    static_cast<const omplglue::WorldStateSpace*>(si->getStateSpace().get())->setWorld(s, start);
    pdef->addStartState(s);
    si->freeState(s);
  }
  auto goal = std::make_shared<omplglue::GraspGoal>(si, context, context.targetSigma(initialRegion),
                                                   streamSeed(run.planner.seed, kTagGoal));
  pdef->setGoal(goal);

  std::shared_ptr<KRRT> krrt;
  ob::PlannerPtr planner;
  if (type == "krrt") {
    KrrtSettings s;
    s.bias = run.planner.bias;
    s.robustnessThreshold = run.planner.robustnessThreshold;
    s.confidenceSamples = run.planner.confidenceSamples;
    s.controlSamples = run.planner.controlSamples;
    s.minSteps = run.planner.controlDuration[0];
    s.maxSteps = run.planner.controlDuration[1];
    s.seed = run.planner.seed;
    s.maxIterations = run.planner.maxIterations;
    s.steeredControls = run.planner.steeredControls;
    s.goalSteeredControls = run.planner.goalSteeredControls;
    s.goalBias = run.planner.goalBias;
    s.pushBias = run.planner.pushBias;
    s.arrangementBias = run.planner.arrangementBias;
    s.approachClearance = run.planner.approachClearance != 0;
    s.pushPadInset = run.planner.pushPadInset != 0;
    s.validationTrials = run.planner.validationTrials;
    s.validationSuccess = run.planner.validationSuccess;
    s.pathConfidence = run.planner.pathConfidence != 0;
    s.predictedCandidates = run.planner.predictedCandidates != 0;
    s.coastSteps = static_cast<int>(std::lround(run.planner.coastHorizon / run.physics.timeStep));
    s.lazyConfidence = options.lazyConfidence;
    s.settleFreeTrials = options.settleFreeTrials;
    krrt = std::make_shared<KRRT>(si, context, s);
    krrt->progress = options.progress;
    krrt->progressInterval = options.progressInterval;
    planner = krrt;
  } else if (type == "rrt") {
    auto p = std::make_shared<Seeded<oc::RRT>>(si, run.planner.seed);
    p->setGoalBias(0.05);
    planner = p;
  } else if (type == "kpiece") {
    planner = std::make_shared<Seeded<oc::KPIECE1>>(si, run.planner.seed);
  } else if (type == "sst") {
    planner = std::make_shared<Seeded<oc::SST>>(si, run.planner.seed);
  } else if (type == "est") {
    planner = std::make_shared<Seeded<oc::EST>>(si, run.planner.seed);
  } else {
    planner = std::make_shared<Seeded<oc::PDST>>(si, run.planner.seed);
  }
  planner->setProblemDefinition(pdef);
  planner->setup();

  // Termination: T_max, and for the stock planners the iteration budget as a count of
  // termination checks (they check once per iteration), so budgets make them deterministic.
  const double t0 = nowSeconds();
  const double maxTime = run.planner.maxTime;
  const std::uint64_t maxIterations = run.planner.maxIterations;
  std::uint64_t checks = 0;
  double lastProgress = t0;
  auto progress = options.progress;
  const double interval = options.progressInterval;
  PlanningContext* ctx = &context;
  ob::PlannerTerminationCondition ptc([&]() {
    const double now = nowSeconds();
    const bool outOfTime = maxTime > 0 && now - t0 >= maxTime;
    if (!krrt) {
      // OMPL's control planners ask once per loop iteration: a "go on" starts one more.
      if (outOfTime || (maxIterations && checks >= maxIterations)) return true;
      ++checks;
      if (progress && now - lastProgress >= interval) {
        lastProgress = now;
        Progress p;
        p.elapsed = now - t0;
        p.iterations = checks;
        p.propagations = ctx->totalCounters().propagations;
        progress(p);
      }
      return false;
    }
    return outOfTime;
  });
  // Inside one propagation only T_max counts (the iteration budget counts loop iterations).
  if (maxTime > 0) context.setInterrupt([t0, maxTime] { return nowSeconds() - t0 >= maxTime; });
  const ob::PlannerStatus status = planner->solve(ptc);
  context.setInterrupt(nullptr);
  plan.stats.planningTime = nowSeconds() - t0;

  fillStats(plan.stats, context.totalCounters());
  const double dt = run.physics.timeStep;
  if (krrt) {
    plan.stats.iterations = krrt->iterations();
    plan.stats.treeSize = krrt->treeSize();
    plan.stats.rejectedByConfidence = krrt->rejectedByConfidence();
    plan.stats.rejectedPlans = krrt->rejectedPlans();
    plan.stats.noValidControl = krrt->noValidControl();
    plan.stats.deadEnds = krrt->deadEnds();
    plan.stats.coastRejected = krrt->coastRejected();
    plan.stats.settledEdges = krrt->settledEdges();
    plan.stats.arrangements = krrt->arrangementCount();
    for (std::size_t a = 0; a < krrt->arrangementCount(); ++a)
      plan.stats.openArrangements += krrt->arrangementOpen(a) ? 1 : 0;
    plan.stats.startArrangementOpen = krrt->arrangementCount() > 0 && krrt->arrangementOpen(0);
    plan.stats.bestGoalDistance = krrt->bestGoalDistance();
    plan.stats.solved = status == ob::PlannerStatus::EXACT_SOLUTION;
    plan.stats.approximate = status == ob::PlannerStatus::APPROXIMATE_SOLUTION;
    if (plan.stats.solved || plan.stats.approximate) {
      const std::vector<const KRRT::Node*> nodes = krrt->approximateNodes();
      // A goal-reaching node that failed validation counted 0 in the search's best distance;
      // an unsolved plan reports where its own path ends instead.
      if (plan.stats.approximate && !nodes.empty()) plan.stats.bestGoalDistance = nodes.back()->goalDistance;
      for (const KRRT::Node* n : nodes) {
        if (!n->parent) continue;
        PlanEdge e;
        e.control = n->u;
        e.steps = n->steps;
        e.confidence = n->confidence;
        e.endEffector = n->state->ee;
        e.q = n->state->world.q;
        e.stateHash = n->state->world.hash();
        e.objects = context.estimates(n->state->world, n->region);
        plan.edges.push_back(std::move(e));
      }
    }
  } else {
    ob::PlannerData data(si);
    planner->getPlannerData(data);
    plan.stats.iterations = checks;
    plan.stats.treeSize = data.numVertices();
    plan.stats.solved = pdef->hasExactSolution();
    plan.stats.approximate = !plan.stats.solved && pdef->hasApproximateSolution();
    plan.stats.bestGoalDistance = pdef->getSolutionDifference();
    if (plan.stats.solved || plan.stats.approximate) {
      auto* path = pdef->getSolutionPath()->as<oc::PathControl>();
      const unsigned dof = static_cast<unsigned>(context.controlLimits().size());
      for (std::size_t i = 0; i < path->getControlCount(); ++i) {
        PlanEdge e;
        const auto* values = path->getControl(i)->as<oc::RealVectorControlSpace::ControlType>()->values;
        e.control.assign(values, values + dof);
        e.steps = static_cast<int>(std::lround(path->getControlDuration(i) / dt));
        e.confidence = 1.0;  // not evaluated by the baselines
        const auto* s = static_cast<const omplglue::WorldStateSpace::StateType*>(path->getState(i + 1));
        e.endEffector = s->ee;
        e.q = s->world.q;
        e.stateHash = s->world.hash();
        e.objects = context.estimates(s->world, initialRegion);
        plan.edges.push_back(std::move(e));
      }
    }
  }
  if (!krrt && options.progress) {
    Progress p;
    p.elapsed = plan.stats.planningTime;
    p.iterations = plan.stats.iterations;
    p.treeSize = plan.stats.treeSize;
    p.propagations = plan.stats.propagations;
    p.bestGoalDistance = plan.stats.bestGoalDistance;
    options.progress(p);
  }
  return plan;
}

std::string fileHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read '" + path + "' to hash it");
  std::uint64_t h = 1469598103934665603ULL;
  char buffer[65536];
  while (in) {
    in.read(buffer, sizeof buffer);
    const std::streamsize n = in.gcount();
    for (std::streamsize i = 0; i < n; ++i) {
      h ^= static_cast<unsigned char>(buffer[i]);
      h *= 1099511628211ULL;
    }
  }
  return hashToString(h);
}

std::string notSolvedDiagnosis(const Plan& plan) {
  const PlanStatistics& s = plan.stats;
  if (s.solved || s.treeSize > 1 || s.rejections.size() != 1) return {};
  const auto& [reason, count] = *s.rejections.begin();
  std::string text = "every propagation from the start state was rejected as " + reason + " (" +
                     std::to_string(count) + " times), so the tree never grew";
  if (reason == toString(Validity::BlownUp)) {
    text += ": " + cannotSimulate(plan.config.physics);
  } else {
    text += ": the start state breaks that rule at every motion (is the robot or an object placed against it?)";
  }
  return text;
}

std::string blockedApproachDiagnosis(const Plan& plan) {
  const PlanStatistics& s = plan.stats;
  if (s.solved || s.arrangements == 0 || s.startArrangementOpen || s.openArrangements > 0 ||
      plan.config.planner.approachClearance == 0)
    return {};
  return "the objects start where the hand must be at R_goal, and none of the " + std::to_string(s.arrangements) +
         " object arrangements the pushes reached leaves room for it (planner/approach_clearance.h): more time, "
         "a lower robustness_threshold, or a higher push_bias gives the pushes more chances";
}

std::pair<double, double> wilsonInterval(int successes, int trials) {
  if (trials <= 0) return {0.0, 1.0};
  const double z = 1.959963984540054;
  const double n = trials;
  const double p = successes / n;
  const double denom = 1.0 + z * z / n;
  const double centre = (p + z * z / (2 * n)) / denom;
  const double half = z * std::sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

}  // namespace kpmp
