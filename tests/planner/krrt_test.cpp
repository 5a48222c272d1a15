#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <thread>

#include "planner/approach_clearance.h"
#include "planner/plan_run.h"
#include "tests/planner/harness.h"

using namespace kpmp;
using namespace kpmp::test;

namespace {

/// A mock engine whose step hook shoves the target 5 cm whenever the blocker's y exceeds
/// `threshold`: a control fails exactly for the sampled poses with y_blocker > threshold.
EngineRegistry shovingRegistry(double threshold) {
  EngineRegistry registry;
  registry.add("mock", [threshold](SceneHandle scene, const PhysicsOptions& options) {
    auto world = std::make_unique<MockWorld>(scene, options);
    const BodyTable bodies(*scene);
    const BodyId blocker = bodies.find("blocker"), target = bodies.target();
    world->setStepHook([=](WorldState& s, int) {
      if (s.bodies[static_cast<std::size_t>(blocker)].pose.position.y() > threshold)
        s.bodies[static_cast<std::size_t>(target)].pose.position.x() += 0.05;
    });
    return std::unique_ptr<IPhysicsWorld>(std::move(world));
  });
  return registry;
}

double normalCdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

/// A small search that keeps every edge (R = 0): 4 candidates, 4 trials, `iterations` iterations.
KrrtSettings smallSearch(std::uint64_t iterations) {
  KrrtSettings settings;
  settings.maxIterations = iterations;
  settings.controlSamples = 4;
  settings.confidenceSamples = 4;
  settings.robustnessThreshold = 0.0;
  return settings;
}

/// A search that pushes (push bias 0.6) and always selects by arrangement, evaluated eagerly so
/// that every node's arrangement is final: `iterations` iterations of smallSearch.
std::unique_ptr<KrrtHarness> arrangementSearch(const RunConfig& run, std::uint64_t iterations) {
  KrrtSettings settings = smallSearch(iterations);
  settings.pushBias = 0.6;
  settings.arrangementBias = 1.0;
  settings.lazyConfidence = false;
  auto h = std::make_unique<KrrtHarness>(run, makeKnowledge(*run.scene), mockRegistry(), 1, settings);
  h->krrt->solve(ompl::base::plannerNonTerminatingCondition());
  return h;
}

}  // namespace

TEST_CASE("confidence index equals the fraction of sampled poses for which the control is valid",
          "[krrt][confidence]") {
  auto scene = makeBlockedScene();
  RunConfig run = makeRun(scene);
  const auto km = makeKnowledge(*scene);
  REQUIRE(km.inTargetRegion("blocker"));
  for (double threshold : {0.0, 0.01, -0.01}) {
    KrrtSettings settings;
    settings.confidenceSamples = 2000;
    KrrtHarness h(run, km, shovingRegistry(threshold), 2, settings);
    const auto* root = h.krrt->root();
    REQUIRE(root);
    const std::vector<double> still(7, 0.0);
    const auto conf = h.krrt->confidenceIndex(*root, still, 5, 0);
    // Exact: the valid trials are exactly those that sampled y <= threshold.
    const BodyId blocker = h.context->bodies().find("blocker");
    for (const WorldState* s : conf.nearTrials)
      REQUIRE(s->bodies[static_cast<std::size_t>(blocker)].pose.position.y() <= threshold);
    CHECK(conf.c == Approx(static_cast<double>(conf.nearTrials.size()) / 2000.0));
    // Statistical: y ~ N(0, 0.01), so c ~ Phi(threshold / 0.01) (3-sigma band for n = 2000).
    const double expected = normalCdf(threshold / 0.01);
    INFO("threshold " << threshold);
    CHECK(conf.c == Approx(expected).margin(3 * std::sqrt(expected * (1 - expected) / 2000) + 1e-9));
  }
}

TEST_CASE("trials that stop once the edge is rejected give the same verdict and, when accepted, the same c",
          "[krrt][confidence]") {
  auto scene = makeBlockedScene();
  RunConfig run = makeRun(scene);
  const auto km = makeKnowledge(*scene);
  int rejected = 0, accepted = 0, stoppedEarly = 0;
  for (double threshold : {-0.01, 0.0, 0.005, 0.01, 0.02}) {
    for (double r : {0.3, 0.6, 0.9}) {
      KrrtSettings settings;
      settings.confidenceSamples = 10;
      settings.robustnessThreshold = r;
      KrrtHarness h(run, km, shovingRegistry(threshold), 2, settings);
      const std::vector<double> still(7, 0.0);
      for (std::uint64_t iteration = 0; iteration < 20; ++iteration) {
        INFO("threshold " << threshold << " R " << r << " iteration " << iteration);
        const double all = h.krrt->confidenceIndex(*h.krrt->root(), still, 5, iteration).c;
        const auto before = h.context->totalCounters().propagations;
        const double stopped = h.krrt->confidenceIndex(*h.krrt->root(), still, 5, iteration, -1, true).c;
        const auto propagated = h.context->totalCounters().propagations - before;
        REQUIRE((stopped > r) == (all > r));
        if (all > r) {
          ++accepted;
          CHECK(stopped == all);
          CHECK(propagated == 10);
        } else {
          ++rejected;
          CHECK(stopped <= all);
          if (propagated < 10) ++stoppedEarly;
        }
      }
    }
  }
  CHECK(accepted > 0);
  CHECK(rejected > 0);
  CHECK(stoppedEarly > 0);
}

TEST_CASE("confidence index is 1 for a harmless control and 0 for one that always fails", "[krrt][confidence]") {
  auto scene = makeBlockedScene();
  RunConfig run = makeRun(scene);
  const auto km = makeKnowledge(*scene);
  KrrtSettings settings;
  settings.confidenceSamples = 20;
  {
    KrrtHarness h(run, km, shovingRegistry(1.0), 1, settings);  // never shoves
    CHECK(h.krrt->confidenceIndex(*h.krrt->root(), std::vector<double>(7, 0.0), 5, 0).c == 1.0);
    // Joint 4 (start 1.9 rad, limit 2.094) at 1.1 rad/s for 0.4 s leaves its range in every trial.
    std::vector<double> u(7, 0.0);
    u[3] = 1.1;
    CHECK(h.krrt->confidenceIndex(*h.krrt->root(), u, 40, 0).c == 0.0);
  }
  {
    KrrtHarness h(run, km, shovingRegistry(-1.0), 1, settings);  // always shoves
    CHECK(h.krrt->confidenceIndex(*h.krrt->root(), std::vector<double>(7, 0.0), 5, 0).c == 0.0);
  }
}

TEST_CASE("the expanded node is the one with the nearest end-effector pose", "[krrt]") {
  auto scene = makeFreeScene();
  RunConfig run = makeRun(scene);
  KrrtHarness h(run, makeKnowledge(*scene), mockRegistry(), 1, smallSearch(40));
  h.krrt->solve(ompl::base::plannerNonTerminatingCondition());
  const auto& nodes = h.krrt->nodes();
  REQUIRE(nodes.size() > 5);
  RegionBiasedPoseSampler sampler(*scene, h.km.targetRegion, 0.5);
  Rng rng(3);
  for (int i = 0; i < 200; ++i) {
    const Pose p = sampler.sample(rng);
    const KRRT::Node* best = nullptr;
    double bestD = 1e300;
    for (const auto* n : nodes) {
      const double d = poseDistance(n->state->ee, p, run.planner.rotationWeight);
      if (d < bestD) {
        bestD = d;
        best = n;
      }
    }
    REQUIRE(poseDistance(h.krrt->nearest(p)->state->ee, p, run.planner.rotationWeight) == Approx(bestD));
    CHECK(h.krrt->nearest(p) == best);  // nodes() is in creation order: the oldest of equals
  }
  // At a node's own pose, nodes with that same pose tie: the oldest of them answers, whatever
  // the structure's pivots (OMPL seeds them per process).
  std::size_t tied = 0;
  for (const auto* n : nodes) {
    const KRRT::Node* oldest = nullptr;
    double bestD = 1e300;
    for (const auto* m : nodes) {
      const double d = poseDistance(m->state->ee, n->state->ee, run.planner.rotationWeight);
      if (d < bestD) {
        bestD = d;
        oldest = m;
      }
    }
    if (oldest != n) ++tied;
    CHECK(h.krrt->nearest(n->state->ee) == oldest);
  }
  INFO(tied << " nodes share their pose with an older one");
}

TEST_CASE("arrangement bias: nodes are grouped by where the movable objects are and E_near is the nearest of one group",
          "[krrt]") {
  auto scene = makeBlockedScene();
  const RunConfig run = makeRun(scene);
  const auto searched = arrangementSearch(run, 300);
  const KrrtHarness& h = *searched;
  const auto& nodes = h.krrt->nodes();
  const BodyId blocker = h.context->bodies().find("blocker");
  const Vec3 start = h.context->startState().bodies[static_cast<std::size_t>(blocker)].pose.position;
  // One arrangement per 2 cm cell of the blocker's displacement (the only movable object).
  std::map<std::pair<int, int>, int> cellOf;
  for (const auto* n : nodes) {
    const Vec3 d = n->state->world.bodies[static_cast<std::size_t>(blocker)].pose.position - start;
    const std::pair<int, int> cell{static_cast<int>(std::floor(d.x() / KrrtSettings::kArrangementCell + 0.5)),
                                   static_cast<int>(std::floor(d.y() / KrrtSettings::kArrangementCell + 0.5))};
    REQUIRE(n->arrangement >= 0);
    const auto [it, fresh] = cellOf.emplace(cell, n->arrangement);
    CHECK(it->second == n->arrangement);  // one index per cell
    (void)fresh;
  }
  CHECK(h.krrt->arrangementCount() == cellOf.size());
  REQUIRE(cellOf.size() > 1);  // the pushes moved the blocker out of its first cell
  CHECK(nodes.front()->arrangement == 0);
  RegionBiasedPoseSampler sampler(*scene, h.km.targetRegion, 0.5);
  Rng rng(3);
  for (int i = 0; i < 100; ++i) {
    const Pose p = sampler.sample(rng);
    const int a = static_cast<int>(static_cast<std::size_t>(i) % h.krrt->arrangementCount());
    double bestD = 1e300;
    for (const auto* n : nodes)
      if (n->arrangement == a && !n->deadEnd && !n->goalRejected)  // those left selection
        bestD = std::min(bestD, poseDistance(n->state->ee, p, run.planner.rotationWeight));
    if (bestD == 1e300) continue;  // every node of this arrangement left selection
    const KRRT::Node* got = h.krrt->nearest(p, a);
    REQUIRE(got);
    CHECK(got->arrangement == a);
    CHECK(poseDistance(got->state->ee, p, run.planner.rotationWeight) == Approx(bestD));
  }
}

TEST_CASE("arrangement bias with a blocked start: each arrangement's openness is the hand's clearance and the open ones share one structure",
          "[krrt]") {
  auto scene = makeEnclosedScene();
  const RunConfig run = makeRun(scene);
  const auto searched = arrangementSearch(run, 2000);
  const KrrtHarness& h = *searched;
  const auto& nodes = h.krrt->nodes();
  const ApproachClearance clearance(*scene, h.context->bodies(), h.context->goal(), h.context->uncertainty().bodies());
  // The first node of each arrangement decided its openness.
  std::map<int, const KRRT::Node*> first;
  for (const auto* n : nodes) first.emplace(n->arrangement, n);
  REQUIRE(first.size() == h.krrt->arrangementCount());
  std::size_t open = 0;
  for (const auto& [a, n] : first) {
    const bool expected = clearance.open(n->state->world, n->region, h.context->targetSigma(n->region));
    CHECK(h.krrt->arrangementOpen(static_cast<std::size_t>(a)) == expected);
    open += expected ? 1 : 0;
  }
  CHECK_FALSE(h.krrt->arrangementOpen(0));  // the front box is in the way at the start
  // The pushes carried the front box (it moves with the gripper in the mock) out of the way.
  REQUIRE(open > 0);
  REQUIRE(open < first.size());
  RegionBiasedPoseSampler sampler(*scene, h.km.targetRegion, 0.5);
  Rng rng(5);
  for (int i = 0; i < 100; ++i) {
    const Pose p = sampler.sample(rng);
    double bestD = 1e300;
    for (const auto* n : nodes)
      if (h.krrt->arrangementOpen(static_cast<std::size_t>(n->arrangement)))
        bestD = std::min(bestD, poseDistance(n->state->ee, p, run.planner.rotationWeight));
    const KRRT::Node* got = h.krrt->nearest(p, KRRT::kOpenArrangements);
    REQUIRE(got);
    CHECK(h.krrt->arrangementOpen(static_cast<std::size_t>(got->arrangement)));
    CHECK(poseDistance(got->state->ee, p, run.planner.rotationWeight) == Approx(bestD));
  }
  CHECK_THROWS_AS(h.krrt->nearest(Pose(), -3), Error);
}

TEST_CASE("direct control sampling keeps the valid candidate ending nearest p_rand", "[krrt]") {
  auto scene = makeBlockedScene();
  RunConfig run = makeRun(scene);
  KrrtSettings settings;
  settings.controlSamples = 12;
  settings.predictedCandidates = false;  // the paper's rule: all k propagated
  KrrtHarness h(run, makeKnowledge(*scene), mockRegistry(), 2, settings);
  const Pose pRand(Vec3(0.6, -0.2, 0.7), Quat::Identity());
  for (std::uint64_t it = 0; it < 5; ++it) {
    const int chosen = h.krrt->searchControls(*h.krrt->root(), pRand, it);
    const auto& c = h.krrt->candidates();
    REQUIRE(c.size() == 12);
    if (chosen < 0) {
      for (const auto& x : c) CHECK(x.outcome.validity != Validity::Valid);
      continue;
    }
    for (const auto& x : c)
      if (x.outcome.validity == Validity::Valid && !x.outcome.reachedGoal)
        CHECK(c[static_cast<std::size_t>(chosen)].distance <= x.distance);
  }
}

TEST_CASE("predicted candidates: the first valid control in predicted order is chosen, on one thread later ones never run",
          "[krrt]") {
  auto scene = makeBlockedScene();
  RunConfig run = makeRun(scene);
  KrrtSettings settings;
  settings.controlSamples = 12;
  settings.goalSteeredControls = 0;  // no R_goal ranking: the order is the predicted distance alone
  for (int threads : {1, 3}) {
    KrrtHarness h(run, makeKnowledge(*scene), mockRegistry(), threads, settings);
    const WorldState& start = h.krrt->root()->state->world;
    int skippedInvalid = 0, unpropagated = 0;
    for (std::uint64_t it = 0; it < 40; ++it) {
      // p_rand around and through the blocker, so that the nearest predicted ends collide.
      const Pose pRand(Vec3(0.45 + 0.01 * static_cast<double>(it % 8), -0.1 + 0.05 * static_cast<double>(it % 5), 0.45),
                       Quat::Identity());
      const int chosen = h.krrt->searchControls(*h.krrt->root(), pRand, it);
      const auto& c = h.krrt->candidates();
      // The test's own prediction: forward kinematics of q + u t at the control's last step.
      std::vector<std::pair<double, int>> order;
      for (int j = 0; j < 12; ++j) {
        WorldState probe = start;
        for (std::size_t i = 0; i < probe.q.size(); ++i)
          probe.q[i] += c[static_cast<std::size_t>(j)].u[i] * run.physics.timeStep * c[static_cast<std::size_t>(j)].steps;
        order.push_back({poseDistance(h.context->endEffector(probe), pRand, run.planner.rotationWeight), j});
      }
      std::stable_sort(order.begin(), order.end(),
                       [](const auto& a, const auto& b) { return a.first < b.first; });
      std::size_t rank = 0;
      while (rank < order.size() && order[rank].second != chosen) {
        const auto& x = c[static_cast<std::size_t>(order[rank].second)];
        REQUIRE(x.propagated);
        CHECK(x.outcome.validity != Validity::Valid);
        ++skippedInvalid;
        ++rank;
      }
      if (chosen < 0) continue;
      REQUIRE(rank < order.size());
      CHECK(c[static_cast<std::size_t>(chosen)].outcome.validity == Validity::Valid);
      // On one thread nothing past the chosen one was propagated; on more, a worker may have
      // started later ones while an earlier one ran (they do not change the choice).
      if (threads == 1)
        for (std::size_t r = rank + 1; r < order.size(); ++r) {
          CHECK_FALSE(c[static_cast<std::size_t>(order[r].second)].propagated);
          ++unpropagated;
        }
    }
    // The scene exercised both paths: collisions ranked first, and work saved.
    CHECK(skippedInvalid > 0);
    if (threads == 1) CHECK(unpropagated > 0);
  }
}

namespace {
Plan planMock(RunConfig run, int threads, std::uint64_t seed) {
  PlanOptions options;
  options.engines = mockRegistry();
  options.threads = threads;
  options.seed = seed;
  return planRun(run, makeKnowledge(*run.scene), options);
}

/// Same search and plan, and the same work: the counters (propagations, steps, trial steps,
/// validity checks, refused draws, per-step rejections) leave out what workers ran past the item
/// that decided a search (superseded_steps), so they do not depend on the thread count either.
void requireSamePlan(const Plan& a, const Plan& b) {
  REQUIRE(a.stats.solved == b.stats.solved);
  REQUIRE(a.stats.iterations == b.stats.iterations);
  REQUIRE(a.stats.treeSize == b.stats.treeSize);
  REQUIRE(a.stats.propagations == b.stats.propagations);
  REQUIRE(a.stats.steps == b.stats.steps);
  REQUIRE(a.stats.trialSteps == b.stats.trialSteps);
  REQUIRE(a.stats.validityChecks == b.stats.validityChecks);
  REQUIRE(a.stats.refusedDraws == b.stats.refusedDraws);
  REQUIRE(a.stats.rejections == b.stats.rejections);
  REQUIRE(a.stats.rejectedByConfidence == b.stats.rejectedByConfidence);
  REQUIRE(a.stats.bestGoalDistance == b.stats.bestGoalDistance);
  REQUIRE(a.edges.size() == b.edges.size());
  for (std::size_t i = 0; i < a.edges.size(); ++i) {
    REQUIRE(a.edges[i].control == b.edges[i].control);
    REQUIRE(a.edges[i].steps == b.edges[i].steps);
    REQUIRE(a.edges[i].confidence == b.edges[i].confidence);
    REQUIRE(a.edges[i].stateHash == b.edges[i].stateHash);
  }
}
}  // namespace

TEST_CASE("the engine's own TCP pose does not steer KRRT: the same plan with it a metre off forward kinematics",
          "[krrt][goal]") {
  // Every R_goal decision takes the TCP by forward kinematics of q, the candidates' goal stop
  // included (it took the engine's pose before session 25: a candidate could stop "in R_goal"
  // and not be a goal node).
  RunConfig run = makeRun(makeFreeScene());
  run.planner.maxIterations = 400;
  // Long fixed durations: a candidate steered at R_goal's centre enters R_goal well before its
  // end, so the stop decides where the goal edge ends.
  run.planner.controlDuration = {{40, 40}};
  const Plan fk = planMock(run, 1, 11);
  REQUIRE(fk.stats.solved);
  REQUIRE(!fk.edges.empty());
  CHECK(fk.edges.back().steps < 40);
  PlanOptions options;
  options.engines = mockRegistry(Vec3(1.0, 0.0, 0.0));
  options.threads = 1;
  options.seed = 11;
  requireSamePlan(fk, planRun(run, makeKnowledge(*run.scene), options));
}

TEST_CASE("KRRT plans do not depend on the thread count", "[krrt][determinism]") {
  auto scene = makeBlockedScene();
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 60;
  const Plan one = planMock(run, 1, 11);
  const Plan two = planMock(run, 2, 11);
  const Plan three = planMock(run, 3, 11);
  requireSamePlan(one, two);
  requireSamePlan(one, three);
  CHECK(one.stats.treeSize > 1);
  // Selection within object arrangements draws from the iteration's stream, as the rest.
  run.planner.arrangementBias = 0.5;
  requireSamePlan(planMock(run, 1, 11), planMock(run, 3, 11));
  {
    // And so does the draw among open arrangements (a start with no room for the hand): the
    // search differs from the uniform draw's, and not with the thread count.
    RunConfig enclosed = makeRun(makeEnclosedScene());
    enclosed.planner.maxIterations = 2000;
    enclosed.planner.robustnessThreshold = 0.0;  // as arrangementSearch: the pushes carry the box away
    enclosed.planner.confidenceSamples = 4;
    enclosed.planner.controlSamples = 4;
    enclosed.planner.controlDuration = {{5, 40}};
    enclosed.planner.arrangementBias = 1.0;
    enclosed.planner.pushBias = 0.6;
    const Plan open = planMock(enclosed, 1, 11);
    requireSamePlan(open, planMock(enclosed, 3, 11));
    enclosed.planner.approachClearance = 0;
    const Plan uniform = planMock(enclosed, 1, 11);
    INFO("open: solved " << open.stats.solved << " it " << open.stats.iterations << " tree " << open.stats.treeSize << " uniform: " << uniform.stats.solved << " it " << uniform.stats.iterations << " tree " << uniform.stats.treeSize);
    CHECK(std::make_pair(open.stats.treeSize, open.stats.bestGoalDistance) !=
          std::make_pair(uniform.stats.treeSize, uniform.stats.bestGoalDistance));
    // Push contacts the pads' half height inside the regions: another search, as independent of
    // the thread count.
    enclosed.planner.approachClearance = 1;
    enclosed.planner.pushPadInset = 1;
    const Plan inset = planMock(enclosed, 1, 11);
    requireSamePlan(inset, planMock(enclosed, 3, 11));
    CHECK(std::make_pair(open.stats.treeSize, open.stats.bestGoalDistance) !=
          std::make_pair(inset.stats.treeSize, inset.stats.bestGoalDistance));
  }
  run.planner.arrangementBias = 0.0;
  // The paper's search (all k candidates propagated) is as independent of it.
  run.planner.predictedCandidates = 0;
  const Plan allOne = planMock(run, 1, 11);
  const Plan allThree = planMock(run, 3, 11);
  requireSamePlan(allOne, allThree);
  CHECK(allOne.stats.propagations > one.stats.propagations);
  run.planner.predictedCandidates = 1;
  // Path confidence: the carried trials are propagated on the pool too.
  run.planner.pathConfidence = 1;
  const Plan pathOne = planMock(run, 1, 11);
  const Plan pathTwo = planMock(run, 2, 11);
  requireSamePlan(pathOne, pathTwo);
  CHECK(pathOne.stats.treeSize > 1);
  CHECK(pathOne.stats.rejectedPlans == pathTwo.stats.rejectedPlans);
  // It is on: path confidences are survivor counts over n and never rise along the plan.
  const double n = run.planner.confidenceSamples;
  for (std::size_t i = 0; i < pathOne.edges.size(); ++i) {
    const double c = pathOne.edges[i].confidence;
    CHECK(std::abs(c * n - std::round(c * n)) < 1e-9);
    if (i > 0) CHECK(c <= pathOne.edges[i - 1].confidence);
  }
}

TEST_CASE("same seed gives the same plan, another seed another tree", "[krrt][determinism]") {
  auto scene = makeBlockedScene();
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 60;
  const Plan a = planMock(run, 2, 5);
  const Plan b = planMock(run, 2, 5);
  requireSamePlan(a, b);
  const Plan c = planMock(run, 2, 6);
  CHECK((c.stats.bestGoalDistance != a.stats.bestGoalDistance || c.stats.treeSize != a.stats.treeSize));
}

TEST_CASE("KRRT reaches R_goal in the mock world on the free scene", "[krrt]") {
  auto scene = makeFreeScene();
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 3000;
  const Plan plan = planMock(run, 2, 1);
  INFO("tree " << plan.stats.treeSize << " best distance " << plan.stats.bestGoalDistance);
  REQUIRE(plan.stats.solved);
  REQUIRE_FALSE(plan.edges.empty());
  for (const auto& e : plan.edges) {
    CHECK(e.confidence > run.planner.robustnessThreshold);
    CHECK(e.steps >= 1);
    CHECK(e.steps <= run.planner.controlDuration[1]);
  }
}

TEST_CASE("an unsolved KRRT run returns the path to the node nearest R_goal as an approximate plan", "[krrt]") {
  auto scene = makeBlockedScene();
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 60;
  const Plan plan = planMock(run, 2, 5);
  REQUIRE_FALSE(plan.stats.solved);
  CHECK(plan.stats.approximate);
  REQUIRE_FALSE(plan.edges.empty());
  CHECK(plan.stats.bestGoalDistance > 0.0);
  for (const auto& e : plan.edges) CHECK(e.confidence > run.planner.robustnessThreshold);
  // Its nominal replay is valid at every state and ends where the planner's node is, short of R_goal.
  ExecutionOptions exec;
  exec.engines = mockRegistry();
  exec.trials = 1;
  exec.includeNominal = true;
  const ExecutionReport nominal = executePlan(plan, run, makeKnowledge(*scene), exec);
  CHECK(nominal.results[0].outcome == Validity::GoalNotReached);
  CHECK(nominal.results[0].finalStateHash == plan.edges.back().stateHash);
  // And it does not depend on the thread count either.
  requireSamePlan(plan, planMock(run, 1, 5));
}

// A ball rolling off the table makes every node after the push a dead end once the fall is a
// step away: the arm cannot stop it, yet nearest-node selection would pick those nodes again
// and again. Here the target is shoved on the first step of any propagation that starts with
// joint 1 past 0.05 rad, whatever the control.
TEST_CASE("a node every control leaves invalid on its first step by the objects' own motion is expanded once, then leaves selection",
          "[krrt]") {
  // The free scene: nothing else there can break an object's rule by itself.
  auto scene = makeFreeScene();
  RunConfig run = makeRun(scene);
  constexpr double kThreshold = 0.05;
  // Expansions started from each node past the threshold (by its joint values, to 1e-9 rad).
  auto started = std::make_shared<std::map<std::vector<long long>, int>>();
  EngineRegistry registry;
  registry.add("mock", [started](SceneHandle s, const PhysicsOptions& options) {
    auto world = std::make_unique<MockWorld>(s, options);
    const BodyId target = BodyTable(*s).target();
    const double dt = options.timeStep;
    world->setStepHook([=](WorldState& st, int stepIndex) {
      if (stepIndex != 0) return;
      // The mock integrates q += u dt exactly and reports qd = u: the start's joints.
      std::vector<long long> from;
      for (std::size_t i = 0; i < st.q.size(); ++i) from.push_back(std::llround((st.q[i] - st.qd[i] * dt) * 1e9));
      if (from[0] <= std::llround(kThreshold * 1e9)) return;
      ++(*started)[from];
      st.bodies[static_cast<std::size_t>(target)].pose.position.x() += 0.05;
    });
    return std::unique_ptr<IPhysicsWorld>(std::move(world));
  });
  const KrrtSettings settings = smallSearch(300);
  KrrtHarness h(run, makeKnowledge(*scene), registry, 1, settings);
  h.krrt->solve(ompl::base::plannerNonTerminatingCondition());
  INFO("tree " << h.krrt->treeSize() << ", iterations without a valid control " << h.krrt->noValidControl());
  REQUIRE(h.krrt->deadEnds() > 0);
  CHECK(started->size() == h.krrt->deadEnds());
  for (const auto& [from, candidates] : *started) CHECK(candidates == settings.controlSamples);
}

// A ball a push sets rolling passes every check until it falls off the table. Here the blocker
// starts rolling in +y at 0.5 m/s on any step that leaves joint 1 past 0.05 rad, and rolls on
// (the mock's twist is its last step's displacement) until it leaves the table a second later.
TEST_CASE("coasting refuses a control that leaves an object rolling towards a fall the arm cannot stop", "[krrt]") {
  auto scene = makeBlockedScene();
  RunConfig run = makeRun(scene);
  EngineRegistry registry;
  registry.add("mock", [](SceneHandle s, const PhysicsOptions& options) {
    auto world = std::make_unique<MockWorld>(s, options);
    const BodyId blocker = BodyTable(*s).find("blocker");
    const double dt = options.timeStep;
    world->setStepHook([=](WorldState& st, int) {
      BodyState& b = st.bodies[static_cast<std::size_t>(blocker)];
      if (b.twist.linear.y() > 0.4 || st.q[0] > 0.05) b.pose.position.y() += 0.5 * dt;
    });
    return std::unique_ptr<IPhysicsWorld>(std::move(world));
  });
  const BodyId blocker = BodyTable(*scene).find("blocker");
  auto rolling = [&](const KrrtHarness& h) {
    std::size_t n = 0;
    for (const auto* node : h.krrt->nodes())
      n += node->state->world.bodies[static_cast<std::size_t>(blocker)].twist.linear.y() > 0.4 ? 1 : 0;
    return n;
  };
  KrrtSettings settings = smallSearch(300);
  KrrtHarness without(run, makeKnowledge(*scene), registry, 1, settings);
  without.krrt->solve(ompl::base::plannerNonTerminatingCondition());
  REQUIRE(rolling(without) > 0);  // the premise: without coasting the tree grows past the push
  CHECK(without.krrt->coastRejected() == 0);
  settings.coastSteps = 200;  // 2 s: the roll reaches the table's edge in about 1 s
  KrrtHarness with(run, makeKnowledge(*scene), registry, 1, settings);
  with.krrt->solve(ompl::base::plannerNonTerminatingCondition());
  CHECK(with.krrt->coastRejected() > 0);
  CHECK(rolling(with) == 0);
  CHECK(with.krrt->treeSize() > 100);  // the rest of the search goes on
}

TEST_CASE("planRun rejects bad input", "[krrt]") {
  auto scene = makeFreeScene();
  RunConfig run = makeRun(scene);
  PlanOptions options;
  options.engines = mockRegistry();
  run.planner.type = "bogus";
  CHECK_THROWS_AS(planRun(run, makeKnowledge(*scene), options), Error);
  run.planner.type = "krrt";
  options.engine = "nonexistent";
  CHECK_THROWS_AS(planRun(run, makeKnowledge(*scene), options), Error);
  options.engine.reset();
  // An empty R_goal: r 0.025 + 2 * 0.01 does not fit half of a 0.08 m opening.
  auto narrow = std::make_shared<SceneDescription>(*scene);
  narrow->robot.gripperOpening = 0.08;
  RunConfig narrowRun = makeRun(narrow);
  CHECK_THROWS_AS(planRun(narrowRun, makeKnowledge(*narrow), options), Error);
  narrowRun.goal.uncertaintySigmas = 1.0;  // 0.025 + 0.01 <= 0.04: feasible again
  narrowRun.planner.maxIterations = 1;
  CHECK_NOTHROW(planRun(narrowRun, makeKnowledge(*narrow), options));
}

TEST_CASE("OMPL baselines run on the same propagator", "[baselines]") {
  auto scene = makeBlockedScene();
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 50;
  for (const char* type : {"rrt", "kpiece", "sst", "est", "pdst"}) {
    run.planner.type = type;
    INFO(type);
    const Plan plan = planMock(run, 1, 3);
    CHECK(plan.stats.propagations > 0);
    CHECK(plan.plannerType == type);
    const Plan again = planMock(run, 1, 3);
    CHECK(again.stats.propagations == plan.stats.propagations);
    // An unsolved run stopped by its budget ran exactly the budget's loop iterations.
    if (!plan.stats.solved) CHECK(plan.stats.iterations == run.planner.maxIterations);
    CHECK(plan.stats.iterations <= run.planner.maxIterations);
  }
}

namespace {
/// A mock engine whose step hook shoves the target 5 cm along x whenever `fails(target position,
/// state)` holds: the trial (or replay) fails with "target moved".
template <class Fails>
EngineRegistry targetShovingRegistry(Fails fails) {
  EngineRegistry registry;
  registry.add("mock", [fails](SceneHandle scene, const PhysicsOptions& options) {
    auto world = std::make_unique<MockWorld>(scene, options);
    const BodyId target = BodyTable(*scene).target();
    world->setStepHook([=](WorldState& s, int) {
      auto& p = s.bodies[static_cast<std::size_t>(target)].pose.position;
      if (fails(p, s)) p.x() += 0.05;
    });
    return std::unique_ptr<IPhysicsWorld>(std::move(world));
  });
  return registry;
}

/// Shoves the target whenever it starts at y > 0: an open-loop replay fails for about half of the
/// sampled initial states, the nominal one is fine.
EngineRegistry halfFailingRegistry() {
  return targetShovingRegistry([](const Vec3& p, const WorldState&) { return p.y() > 1e-9; });
}

Plan planValidated(double validationSuccess) {
  auto scene = makeFreeScene();
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 3000;
  run.planner.robustnessThreshold = 0.0;  // edges with c ~ 0.5 enter the tree
  run.planner.validationTrials = 20;
  run.planner.validationSuccess = validationSuccess;
  PlanOptions options;
  options.engines = halfFailingRegistry();
  options.threads = 2;
  options.seed = 3;
  return planRun(run, makeKnowledge(*run.scene), options);
}
}  // namespace

namespace {
/// Trials fail when the target sits at y above a threshold in [0, 6 mm] that varies with the
/// arm's first joint, so c depends on the control, its duration and the start state, not only
/// on the trial's stream (the nominal state, at y = 0, never fails).
EngineRegistry trajectoryFailingRegistry() {
  return targetShovingRegistry(
      [](const Vec3& p, const WorldState& s) { return p.y() > 0.003 * (1.0 + std::sin(40.0 * s.q[0])); });
}

Plan planTrajectoryFailing(RunConfig run, bool lazy, std::uint64_t seed) {
  PlanOptions options;
  options.engines = trajectoryFailingRegistry();
  options.threads = 2;
  options.seed = seed;
  options.lazyConfidence = lazy;
  return planRun(run, makeKnowledge(*run.scene), options);
}
}  // namespace

TEST_CASE("lazy confidence grows the eager tree: the same plan from fewer trials", "[krrt][confidence]") {
  auto scene = makeFreeScene();
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 3000;
  run.planner.robustnessThreshold = 0.4;
  for (int path : {0, 1}) {
    run.planner.pathConfidence = path;
    INFO("path confidence " << path);
    const std::uint64_t seed = 4;
    const Plan eager = planTrajectoryFailing(run, false, seed);
    const Plan lazy = planTrajectoryFailing(run, true, seed);
    REQUIRE(eager.stats.solved);
    // Edges fall below R in both orders, and the lazy order evaluates (and drops) no more of
    // them (it never evaluates the edges of nodes no iteration selects; whether one of those
    // would have failed depends on the seed).
    REQUIRE(eager.stats.rejectedByConfidence > 0);
    CHECK(lazy.stats.rejectedByConfidence > 0);
    CHECK(lazy.stats.rejectedByConfidence <= eager.stats.rejectedByConfidence);
    REQUIRE(lazy.stats.solved);
    REQUIRE(lazy.stats.iterations == eager.stats.iterations);
    REQUIRE(lazy.edges.size() == eager.edges.size());
    for (std::size_t i = 0; i < eager.edges.size(); ++i) {
      CHECK(lazy.edges[i].control == eager.edges[i].control);
      CHECK(lazy.edges[i].steps == eager.edges[i].steps);
      CHECK(lazy.edges[i].confidence == eager.edges[i].confidence);
      CHECK(lazy.edges[i].stateHash == eager.edges[i].stateHash);
      REQUIRE(lazy.edges[i].objects.size() == eager.edges[i].objects.size());
      for (std::size_t o = 0; o < eager.edges[i].objects.size(); ++o) {
        const auto& a = lazy.edges[i].objects[o];
        const auto& b = eager.edges[i].objects[o];
        CHECK(a.mean.position == b.mean.position);
        CHECK(a.sigmaX == b.sigmaX);
        CHECK(a.sigmaY == b.sigmaY);
        CHECK(a.sigmaYaw == b.sigmaYaw);
      }
    }
    // Never-expanded nodes cost no trials.
    CHECK(lazy.stats.propagations < eager.stats.propagations);
  }
}

TEST_CASE("lazy confidence grows the eager tree with a blocked start too: arrangements are judged open alike",
          "[krrt][confidence]") {
  RunConfig run = makeRun(makeEnclosedScene());
  run.planner.maxIterations = 2000;
  run.planner.robustnessThreshold = 0.0;
  run.planner.confidenceSamples = 4;
  run.planner.controlSamples = 4;
  run.planner.controlDuration = {{5, 40}};
  run.planner.arrangementBias = 1.0;
  run.planner.pushBias = 0.6;
  auto plan = [&](bool lazy) {
    PlanOptions options;
    options.engines = mockRegistry();
    options.threads = 1;
    options.seed = 11;
    options.lazyConfidence = lazy;
    return planRun(run, makeKnowledge(*run.scene), options);
  };
  const Plan eager = plan(false), lazy = plan(true);
  REQUIRE(eager.stats.openArrangements > 0);  // the pushes cleared the way at least once
  CHECK(lazy.stats.arrangements == eager.stats.arrangements);
  CHECK(lazy.stats.openArrangements == eager.stats.openArrangements);
  CHECK_FALSE(eager.stats.startArrangementOpen);
  // The same search (tree sizes and rejection counts differ by the nodes lazy never evaluated).
  REQUIRE(lazy.stats.solved == eager.stats.solved);
  REQUIRE(lazy.stats.iterations == eager.stats.iterations);
  CHECK(lazy.stats.bestGoalDistance == eager.stats.bestGoalDistance);
  REQUIRE(lazy.edges.size() == eager.edges.size());
  for (std::size_t i = 0; i < eager.edges.size(); ++i) {
    CHECK(lazy.edges[i].control == eager.edges[i].control);
    CHECK(lazy.edges[i].stateHash == eager.edges[i].stateHash);
  }
}

TEST_CASE("free motions' trials settled in a few steps give the plan of trials simulated to their end",
          "[krrt][confidence][free_motion]") {
  // Trials fail exactly when the target is drawn at y > 1.2 cm (about 12 % of draws): a
  // failure decided by the sampled start, as in a real engine when the robot moves freely.
  auto scene = makeFreeScene();
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 3000;
  auto plan = [&](bool settle) {
    PlanOptions options;
    options.engines = targetShovingRegistry([](const Vec3& p, const WorldState&) { return p.y() > 0.012; });
    options.threads = 2;
    options.seed = 3;
    options.settleFreeTrials = settle;
    return planRun(run, makeKnowledge(*run.scene), options);
  };
  const Plan full = plan(false);
  const Plan settled = plan(true);
  REQUIRE(full.stats.solved);
  CHECK(full.stats.settledEdges == 0);
  CHECK(settled.stats.settledEdges > 0);
  CHECK(settled.stats.steps < full.stats.steps);
  // Only trial steps were saved: the candidates' steps (the same tree) are the same.
  CHECK(settled.stats.trialSteps < full.stats.trialSteps);
  CHECK(full.stats.trialSteps < full.stats.steps);
  CHECK(settled.stats.steps - settled.stats.trialSteps == full.stats.steps - full.stats.trialSteps);
  REQUIRE(settled.stats.solved);
  CHECK(settled.stats.iterations == full.stats.iterations);
  CHECK(settled.stats.rejectedByConfidence == full.stats.rejectedByConfidence);
  REQUIRE(settled.edges.size() == full.edges.size());
  bool someTrialFailed = false;
  for (std::size_t i = 0; i < full.edges.size(); ++i) {
    CHECK(settled.edges[i].control == full.edges[i].control);
    CHECK(settled.edges[i].confidence == full.edges[i].confidence);
    CHECK(settled.edges[i].stateHash == full.edges[i].stateHash);
    someTrialFailed = someTrialFailed || full.edges[i].confidence < 1.0;
  }
  // The settled trials count their failed draws too, not only the simulated-to-the-end ones.
  CHECK(someTrialFailed);
}

TEST_CASE("plan validation rejects goal-reaching paths whose replays fail too often", "[krrt][validation]") {
  // About half of the replays fail, so 18 of 20 are (almost) never reached: no plan passes.
  const Plan strict = planValidated(0.9);
  CHECK_FALSE(strict.stats.solved);
  CHECK(strict.stats.rejectedPlans > 0);
  // 4 of 20 are: a goal-reaching path soon passes. (Not always the first: 5 paths were rejected,
  // presumably final approaches that graze the target's box in some replays; not checked.)
  const Plan lenient = planValidated(0.2);
  CHECK(lenient.stats.solved);
  CHECK(lenient.stats.rejectedPlans < strict.stats.rejectedPlans / 2);  // measured 5 against 26
}

TEST_CASE("plan validation stops at the time limit and once its answer is certain", "[krrt][validation]") {
  // 200000 replays of a goal path: they used to run to the end whatever T_max said (10000 took
  // 110 s past a 5 s limit). About half of them fail here.
  auto scene = makeFreeScene();
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 0;
  run.planner.maxTime = 1.0;
  run.planner.robustnessThreshold = 0.0;
  run.planner.validationTrials = 200000;
  run.planner.validationSuccess = 0.5;
  PlanOptions options;
  options.engines = halfFailingRegistry();
  options.threads = 2;
  options.seed = 3;
  const Plan timed = planRun(run, makeKnowledge(*run.scene), options);
  CHECK(timed.stats.planningTime < 20.0);  // a hang guard, not a speed figure: T_max is 1 s
  // A goal path was being validated when T_max passed: undecided, so neither solved nor a
  // rejected plan, and the approximate plan ends in R_goal.
  CHECK_FALSE(timed.stats.solved);
  CHECK(timed.stats.rejectedPlans == 0);
  CHECK(timed.stats.bestGoalDistance == 0.0);
  CHECK_FALSE(timed.edges.empty());
  // With every replay required to pass, the first failing chunk decides: the tree goes on past
  // many rejected goal paths within the same second.
  run.planner.validationSuccess = 1.0;
  run.planner.maxTime = 300;
  run.planner.maxIterations = 3000;
  const Plan strict = planRun(run, makeKnowledge(*run.scene), options);
  CHECK_FALSE(strict.stats.solved);
  CHECK(strict.stats.rejectedPlans > 0);
  CHECK(strict.stats.planningTime < 60.0);
}

TEST_CASE("path confidence carries the root's trials: c counts the trials that survived the whole path",
          "[krrt][confidence][path]") {
  auto scene = makeBlockedScene();
  RunConfig run = makeRun(scene);
  const auto km = makeKnowledge(*scene);
  KrrtSettings settings;
  settings.confidenceSamples = 40;
  settings.pathConfidence = true;
  settings.maxIterations = 40;
  // Shoves the target whenever the blocker's y > 0.01: a trial survives an edge iff its blocker
  // sits at y <= 0.01, so the survivors of the first edge survive every later one.
  KrrtHarness h(run, km, shovingRegistry(0.01), 2, settings);
  const auto* root = h.krrt->root();
  REQUIRE(root->particles.size() == 40);
  REQUIRE(root->particleTargets.size() == 40);
  const BodyId blocker = h.context->bodies().find("blocker");
  std::size_t safe = 0;
  for (const WorldState& p : root->particles)
    if (p.bodies[static_cast<std::size_t>(blocker)].pose.position.y() <= 0.01) ++safe;
  REQUIRE(safe > 24);  // Phi(1) = 0.84 of 40: above R_threshold = 0.6, so the tree can grow
  const std::vector<double> still(7, 0.0);
  const auto conf = h.krrt->confidenceIndex(*root, still, 5, 0);
  CHECK(conf.c == Approx(static_cast<double>(safe) / 40.0));
  CHECK(conf.valid.size() == safe);
  // The trials are the particles, not fresh draws: another iteration's stream changes nothing.
  CHECK(h.krrt->confidenceIndex(*root, still, 5, 7).c == conf.c);

  h.krrt->solve(ompl::base::timedPlannerTerminationCondition(60.0));
  REQUIRE(h.krrt->nodes().size() > 1);
  const BodyId target = h.context->bodies().target();
  std::size_t particles = 0, unmoved = 0;
  for (const auto* node : h.krrt->nodes()) {
    if (!node->parent || node->pending || node->rejected) continue;  // lazy: not evaluated / failed
    INFO("node confidence " << node->confidence);
    REQUIRE(node->particles.size() == node->particleTargets.size());
    // A surviving trial's target stayed within the tolerance of its own reference pose (another
    // trial's reference is ~1.4 cm away on average), and mostly never moved at all: the
    // references follow their trials. (The mock moves an object the gripper overlaps by the TCP's
    // translation, which can carry it clear of the overlap: a few mm without a contact.)
    for (std::size_t i = 0; i < node->particles.size(); ++i) {
      const double moved = (node->particles[i].bodies[static_cast<std::size_t>(target)].pose.position -
                            node->particleTargets[i].position)
                               .norm();
      CHECK(moved <= run.validity.targetMoveTolerance);
      ++particles;
      if (moved < 1e-9) ++unmoved;
    }
    CHECK(node->confidence == Approx(static_cast<double>(node->particles.size()) / 40.0));
    CHECK(node->confidence <= node->parent->confidence + 1e-12);
    CHECK(node->confidence > settings.robustnessThreshold);
  }
  CHECK(unmoved >= 0.9 * static_cast<double>(particles));
}

namespace {
/// The diagnostic planRun must throw for `scene`'s invalid start (in the mock world, or `engines`).
Diagnostic startError(const std::shared_ptr<SceneDescription>& scene, EngineRegistry engines = mockRegistry()) {
  RunConfig run = makeRun(scene);
  PlanOptions options;
  options.engines = std::move(engines);
  try {
    planRun(run, makeKnowledge(*scene), options);
  } catch (const Error& e) {
    return e.diagnostics().front();
  }
  FAIL("planned from an invalid start");
  return {};
}
}  // namespace

TEST_CASE("a start whose contacts are invalid is bad input naming the object, not a search until T_max",
          "[krrt][start]") {
  auto scene = makeBlockedScene();
  const int blocker = scene->findObject("blocker");
  const auto& target = scene->objects[static_cast<std::size_t>(scene->targetIndex())];
  auto& b = scene->objects[static_cast<std::size_t>(blocker)];
  b.sourceLine = 17;
  scene->sourcePath = "blocked.yaml";
  // The blocker's face 5 mm inside the target's bounding box.
  b.pose.position.x() = target.pose.position.x() - target.shape.radius - 0.5 * b.shape.size.x() + 0.005;
  const Diagnostic d = startError(scene);
  CHECK(d.file == "blocked.yaml");
  CHECK(d.line == 17);
  CHECK(d.key == "objects[" + std::to_string(blocker) + "].pose");
  CHECK_THAT(d.message, Catch::Contains("object_hit_target"));
}

TEST_CASE("a start outside the joint limits is bad input naming the scene file and robot.initial_joints",
          "[krrt][start]") {
  auto scene = makeBlockedScene();
  scene->sourcePath = "blocked.yaml";
  // Past the joint's upper limit (a scene file's joints are checked when it is loaded; an edited
  // scene in memory is not).
  const auto& joint = scene->robotModel->joints()[static_cast<std::size_t>(scene->robotModel->armJoints()[0])];
  scene->robot.initialJoints[0] = joint.limits.upper + 0.5;
  const Diagnostic d = startError(scene);
  CHECK(d.file == "blocked.yaml");
  CHECK(d.key == "robot.initial_joints");
  CHECK_THAT(d.message, Catch::Contains("joint_limit"));
}

TEST_CASE("one long propagation stops at the time limit in KRRT and in the OMPL baselines",
          "[krrt][baselines][time]") {
  // Every control lasts 10000 steps of 0.2 ms each (2 s): T_max was looked at only between
  // propagations, so one control of 10000 steps with slow physics ran minutes past T_max.
  auto scene = makeFreeScene();
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 0;
  run.planner.maxTime = 0.3;
  run.planner.controlDuration = {10000, 10000};
  run.planner.velocityScale = 1e-3;  // every motion stays valid to its end
  EngineRegistry slow;
  slow.add("mock", [](SceneHandle s, const PhysicsOptions& options) {
    auto world = std::make_unique<MockWorld>(s, options);
    world->setStepHook([](WorldState&, int) { std::this_thread::sleep_for(std::chrono::microseconds(200)); });
    return std::unique_ptr<IPhysicsWorld>(std::move(world));
  });
  for (const std::string type : {"krrt", "rrt"}) {
    INFO(type);
    run.planner.type = type;
    PlanOptions options;
    options.engines = slow;
    options.threads = 2;
    const Plan plan = planRun(run, makeKnowledge(*run.scene), options);
    CHECK_FALSE(plan.stats.solved);
    CHECK(plan.stats.planningTime < 1.5);  // a hang guard, not a speed figure: one control is 2 s
    CHECK(plan.stats.rejections.count("interrupted") == 0);  // not a rejection
    // Every motion here is valid: an interrupted candidate or trial decides nothing.
    CHECK(plan.stats.rejectedByConfidence == 0);
    CHECK(plan.stats.noValidControl == 0);
  }
}

TEST_CASE("a start that breaks a rule with the arm held still is bad input naming the object that moved",
          "[krrt][start]") {
  // An object that slides away (or a scene that blows up) at rest breaks the rule in every
  // propagation: the search spun to T_max and reported "not solved".
  auto scene = makeBlockedScene();
  scene->sourcePath = "blocked.yaml";
  const int target = scene->targetIndex();
  scene->objects[static_cast<std::size_t>(target)].sourceLine = 12;
  // A mock world whose every step runs `hook` on the state, given the target's body id.
  auto stepping = [](std::function<void(WorldState&, BodyId)> hook) {
    EngineRegistry registry;
    registry.add("mock", [hook](SceneHandle s, const PhysicsOptions& o) {
      auto world = std::make_unique<MockWorld>(s, o);
      const BodyId target = BodyTable(*s).target();
      world->setStepHook([hook, target](WorldState& st, int) { hook(st, target); });
      return std::unique_ptr<IPhysicsWorld>(std::move(world));
    });
    return registry;
  };
  // The target creeps 1 mm along x per step: past target_move_tolerance after some steps.
  Diagnostic d = startError(
      scene, stepping([](WorldState& st, BodyId id) { st.bodies[static_cast<std::size_t>(id)].pose.position.x() += 0.001; }));
  CHECK(d.file == "blocked.yaml");
  CHECK(d.line == 12);
  CHECK(d.key == "objects[" + std::to_string(target) + "].pose");
  CHECK_THAT(d.message, Catch::Contains("with the arm held still: target_moved") && Catch::Contains("mock"));
  // Blown up at rest: the physics parameters are named.
  d = startError(scene, stepping([](WorldState& st, BodyId) { st.q[0] = std::numeric_limits<double>::quiet_NaN(); }));
  CHECK(d.file == "blocked.yaml");
  CHECK_THAT(d.message, Catch::Contains("blown_up") && Catch::Contains("physics.time_step"));
}
