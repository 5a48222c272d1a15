// KRRT, plan replay, execution and the baselines against the real engines on the shipped scenes.
// Budgets are iteration counts (deterministic); each engine's section takes well under a minute.
#include <catch2/catch.hpp>

#include <tuple>

#include "core/run_config.h"
#include "engines/builtin.h"
#include "knowledge/reasoner.h"
#include "planner/context.h"
#include "planner/plan_run.h"
#include "planner/separated_draw.h"

using namespace kpmp;

namespace {

std::string runPath(const std::string& name) { return std::string(KPMP_SOURCE_DIR) + "/configs/runs/" + name; }

struct Shipped {
  RunConfig run;
  ManipulationKnowledge km;
};

Shipped load(const std::string& name) {
  Shipped x;
  x.run = loadRun(runPath(name));
  x.km = reason(x.run);
  return x;
}

const Shipped& scenario1() {
  static const Shipped s = load("scenario1.yaml");
  return s;
}

/// `run` with a seed and an iteration budget (deterministic, unlike a time limit).
RunConfig budgeted(RunConfig run, std::uint64_t seed, std::uint64_t iterations) {
  run.planner.seed = seed;
  run.planner.maxIterations = iterations;
  run.planner.maxTime = 300;
  return run;
}

/// Plans `run` in `engine` (2 threads) and requires a solution whose edges are all above R, whose
/// nominal replay is valid and bit-identical to the plan; returns the report of 20 perturbed
/// executions in the planning engine from `executionSeed` (judged both ways).
ExecutionReport planReplayExecute(const Shipped& s, const RunConfig& run, const std::string& engine, Plan* planned = nullptr,
                      std::uint64_t executionSeed = 1) {
  PlanOptions options;
  options.engines = builtinEngines();
  options.engine = engine;
  options.threads = 2;
  const Plan plan = planRun(run, s.km, options);
  if (planned) *planned = plan;
  INFO(run.sourcePath << " in " << engine << ", seed " << plan.seed << ": iterations " << plan.stats.iterations
                      << " tree " << plan.stats.treeSize << " best goal distance " << plan.stats.bestGoalDistance);
  REQUIRE(plan.stats.solved);
  for (const auto& e : plan.edges) CHECK(e.confidence > run.planner.robustnessThreshold);

  ExecutionOptions exec;
  exec.engines = builtinEngines();
  exec.trials = 1;
  exec.includeNominal = true;
  const ExecutionReport nominal = executePlan(plan, s.run, s.km, exec);
  CHECK(nominal.results[0].outcome == Validity::Valid);
  // Same engine, same start, restore at each control as in planning: bit-identical states.
  CHECK(nominal.results[0].finalStateHash == plan.edges.back().stateHash);

  exec.trials = 20;
  exec.includeNominal = false;
  exec.threads = 2;
  exec.seed = executionSeed;
  const ExecutionReport report = executePlan(plan, s.run, s.km, exec);
  // The task judge fails a subset of the trials every rule fails.
  CHECK(report.task.successes >= report.rules.successes);
  return report;
}

}  // namespace

TEST_CASE("KRRT with the paper's control search (all k candidates) plans scenario1 in ODE, and the plan "
          "replays and executes under uncertainty",
          "[engine][krrt]") {
  if (!builtinEngines().has("ode")) return;
  const Shipped& s = scenario1();
  RunConfig run = s.run;
  run.planner.pathConfidence = 0;
  // Alg. 4 line 7 as the paper states it: all k candidates propagated, the valid one ending
  // nearest p_rand kept. The scene cases below run the default, predicted order.
  run.planner.predictedCandidates = 0;
  // Seed 1 solves it in 1687 iterations (session 26's contacts of the state a step leaves,
  // `kpmp plan --iterations`; seeds 2-6 not within 2500).
  RunConfig budget = budgeted(run, 1, 1860);
  const ExecutionReport r = planReplayExecute(s, budget, "ode");
  INFO("perturbed successes " << r.task.successes << "/20 by the task, " << r.rules.successes << " by every rule");
  // Measured 9/20 by every rule and 11/20 by the task (session 19's plan: 18/20 both ways, with
  // the touches of an edge's last state unseen); far above a non-robust plan's near zero.
  CHECK(r.rules.successes >= 9);
  CHECK(r.task.successes >= 11);
}

TEST_CASE("KRRT with path confidence plans scenario1 in ODE: confidence never rises along the plan, which "
          "executes under uncertainty",
          "[engine][krrt][path]") {
  if (!builtinEngines().has("ode")) return;
  const Shipped& s = scenario1();
  RunConfig run = s.run;
  run.planner.pathConfidence = 1;
  run.planner.predictedCandidates = 0;
  run.planner.robustnessThreshold = 0.6;
  // Seed 2 solves it in 624 iterations (session 26, `kpmp plan --iterations`; seed 1 in 984,
  // seed 3 in 1459, seeds 4-6 not within 2500).
  run = budgeted(run, 2, 690);
  PlanOptions options;
  options.engines = builtinEngines();
  options.engine = "ode";
  options.threads = 2;
  const Plan plan = planRun(run, s.km, options);
  INFO("iterations " << plan.stats.iterations << " tree " << plan.stats.treeSize);
  REQUIRE(plan.stats.solved);
  // Path confidence never rises along the path, and the last edge's is above R.
  for (std::size_t i = 1; i < plan.edges.size(); ++i)
    CHECK(plan.edges[i].confidence <= plan.edges[i - 1].confidence);
  CHECK(plan.edges.back().confidence > run.planner.robustnessThreshold);

  ExecutionOptions exec;
  exec.engines = builtinEngines();
  exec.trials = 20;
  exec.threads = 2;
  const ExecutionReport perturbed = executePlan(plan, s.run, s.km, exec);
  INFO("perturbed successes " << perturbed.task.successes << "/20 by the task, " << perturbed.rules.successes
                               << " by every rule");
  // Measured 13/20 by every rule (session 16's plan of seed 4: 6/20); the planner's own estimate
  // was c > 0.6 of its 10 trials. The bound is about that, far above near zero.
  CHECK(perturbed.rules.successes >= 13);
  // Measured 19/20 by the task: most.
  CHECK(perturbed.task.successes >= 19);
}

namespace {
struct SceneCase {
  const char* run;
  const char* engine;
  double robustnessThreshold;
  std::uint64_t seed;
  std::uint64_t iterations;  ///< the budget: what the seed needs, plus about 10 %
  int minSuccesses;          ///< of 20 perturbed executions in the planning engine, every rule kept
  int minTaskSuccesses;      ///< of the same 20, judged by the task (kpmp execute's default)
};
}  // namespace

TEST_CASE("KRRT plans every shipped scene in both engines, and the plans execute under uncertainty",
          "[engine][krrt][scenes]") {
  // Each case is a seed and an iteration budget (about 10 % above what the seed needs; counts do
  // not depend on the thread count), executed from the bench's execution stream (seed +
  // kBenchExecutionSeedOffset), so each plan's successes are what a planner-table row of that
  // seed records in its own engine. Chosen again in session 26, when judging each step by the
  // contacts of the state it leaves changed every plan, from that session's planner table
  // (bench/results/planner_table_poststep_{ode,bullet}):
  // of the seeds whose plan does the task in most (>= 11) of its 20 executions, the one solved in
  // the fewest iterations, or a close second that keeps more rules (`bench/pin_seeds.py` lists
  // them from a table's CSVs).
  const SceneCase c = GENERATE(values<SceneCase>({
      {"scenario1.yaml", "ode", 0.6, 7, 540, 5, 17},        // 490 iterations, 5/20 (task 17/20)
      {"scenario1.yaml", "bullet", 0.6, 9, 850, 13, 16},    // 772, 13/20 (16/20)
      {"real_robot.yaml", "ode", 0.6, 3, 1240, 12, 18},     // 1127, 12/20 (18/20)
      {"real_robot.yaml", "bullet", 0.6, 10, 820, 16, 17},  // 739, 16/20 (17/20)
      {"scenario3.yaml", "ode", 0.6, 4, 310, 15, 15},       // 281, 15/20 (15/20)
      {"scenario3.yaml", "bullet", 0.6, 3, 300, 10, 15},    // 269, 10/20 (15/20)
      {"scenario3.yaml", "ode", 0.9, 5, 590, 9, 18},        // 536, 9/20 (18/20)
      {"scenario3.yaml", "bullet", 0.9, 6, 620, 10, 17},    // 563, 10/20 (17/20)
      {"scenario2.yaml", "ode", 0.6, 4, 1080, 1, 15},       // 974, 1/20 (15/20)
      {"scenario2.yaml", "ode", 0.9, 8, 3820, 16, 19},      // 3466, 16/20 (19/20)
      {"scenario2.yaml", "bullet", 0.6, 8, 3390, 0, 12},    // 3075, 0/20 (12/20)
  }));
  if (!builtinEngines().has(c.engine)) return;
  const Shipped s = load(c.run);
  RunConfig run = budgeted(s.run, c.seed, c.iterations);
  run.planner.robustnessThreshold = c.robustnessThreshold;
  const ExecutionReport r = planReplayExecute(s, run, c.engine, nullptr, c.seed + kBenchExecutionSeedOffset);
  INFO("perturbed successes " << r.task.successes << "/20 by the task, " << r.rules.successes << " by every rule");
  CHECK(r.rules.successes >= c.minSuccesses);
  // Every case's plan does the task in most (>= 11) of its 20 executions.
  CHECK(r.task.successes >= c.minTaskSuccesses);
  CHECK(r.task.successes >= 11);
}

TEST_CASE("KRRT with the planning margins plans scenario1 in ODE, and its replays keep clear of self-collision",
          "[engine][krrt][margins]") {
  if (!builtinEngines().has("ode")) return;
  const Shipped& s = scenario1();
  RunConfig run = s.run;
  run.validity.jointLimitMargin = 0.02;
  run.validity.selfClearance = 0.005;
  // Seed 9 solves it in 467 iterations with the margins (session 26, `kpmp plan --iterations`
  // over seeds 1-10: 7, 9 and 10 solve within 2000; 17/20 by the task, 13/20 by every rule).
  run = budgeted(run, 9, 520);
  Plan plan;
  const ExecutionReport r = planReplayExecute(s, run, "ode", &plan, 9 + kBenchExecutionSeedOffset);
  INFO("perturbed successes " << r.task.successes << "/20 by the task, " << r.rules.successes << " by every rule");
  CHECK(r.task.successes >= 17);
  CHECK(r.rules.successes >= 13);
  CHECK(r.task.failures.count("self_collision") == 0);
  // The margins were checked: some propagation came too close.
  auto rejected = [&](const char* reason) {
    const auto it = plan.stats.rejections.find(reason);
    return it == plan.stats.rejections.end() ? std::uint64_t{0} : it->second;
  };
  CHECK(rejected("near_self_collision") + rejected("near_joint_limit") > 0);
}

TEST_CASE("settling free motions' trials leaves the real engines' scenario1 plans unchanged",
          "[engine][krrt][free_motion]") {
  // The pinned scenario1 cases above, planned again with every
  // trial simulated to its end: the same tree, so the same plan, from about a third more steps.
  for (const auto& [engine, seed, iterations] : {std::tuple<const char*, int, int>{"ode", 7, 540},
                                                 std::tuple<const char*, int, int>{"bullet", 9, 850}}) {
    if (!builtinEngines().has(engine)) continue;
    INFO("engine " << engine);
    const RunConfig run = budgeted(scenario1().run, seed, iterations);
    auto plan = [&](bool settle) {
      PlanOptions options;
      options.engines = builtinEngines();
      options.engine = engine;
      options.threads = 2;
      options.settleFreeTrials = settle;
      return planRun(run, scenario1().km, options);
    };
    const Plan full = plan(false);
    const Plan settled = plan(true);
    REQUIRE(full.stats.solved);
    REQUIRE(settled.stats.solved);
    CHECK(settled.stats.settledEdges > 0);
    CHECK(settled.stats.steps < full.stats.steps);
    CHECK(settled.stats.iterations == full.stats.iterations);
    REQUIRE(settled.edges.size() == full.edges.size());
    for (std::size_t i = 0; i < full.edges.size(); ++i) {
      CHECK(settled.edges[i].confidence == full.edges[i].confidence);
      CHECK(settled.edges[i].stateHash == full.edges[i].stateHash);
    }
  }
}

TEST_CASE("execution draws start poses again where an uncertain object penetrates another body",
          "[engine][execute]") {
  // scenario1 with the blocker moved to 1.5 cm in front of the target: with 1 cm sigma on both,
  // a good share of draws puts one into the other, which no real table holds.
  RunConfig run = scenario1().run;
  auto scene = std::make_shared<SceneDescription>(*run.scene);
  scene->sourcePath.clear();  // an edited copy: no file hash to check
  const int blocker = scene->findObject("blocker"), target = scene->targetIndex();
  REQUIRE(blocker >= 0);
  auto& b = scene->objects[static_cast<std::size_t>(blocker)];
  const auto& t = scene->objects[static_cast<std::size_t>(target)];
  b.pose.position.x() = t.pose.position.x() - t.shape.radius - 0.015 - 0.5 * b.shape.size.x();
  run.scene = scene;
  Plan plan;  // hold the start for 5 steps
  plan.config = run;
  plan.engine = "ode";
  plan.knowledgeHashes = {{"ontology", fileHash(run.knowledge.ontology)}, {"rules", fileHash(run.knowledge.rules)}};
  plan.robotHash = fileHash(scene->robot.urdfPath);
  PlanEdge hold;
  hold.control.assign(7, 0.0);
  hold.steps = 5;
  plan.edges.push_back(hold);
  ExecutionOptions exec;
  exec.engines = builtinEngines();
  exec.trials = 100;
  exec.threads = 2;
  exec.seed = 3;
  for (const char* engine : {"ode", "bullet"}) {
    if (!builtinEngines().has(engine)) continue;
    INFO("engine " << engine);
    exec.engine = engine;
    const ExecutionReport report = executePlan(plan, run, scenario1().km, exec);
    CHECK(report.redrawnTrials >= 5);
    CHECK(report.overlappingStarts == 0);
    // No trial starts with the blocker in or on the target.
    for (const auto& r : report.results) CHECK(r.outcome != Validity::ObjectHitTarget);
    // The same report from one thread.
    exec.threads = 1;
    const ExecutionReport again = executePlan(plan, run, scenario1().km, exec);
    exec.threads = 2;
    CHECK(again.redrawnTrials == report.redrawnTrials);
    CHECK(again.failures == report.failures);
  }
}

TEST_CASE("a draw may deepen an overlap its centre has by the slack only", "[engine][separated_draw]") {
  // scenario1's blocker placed 2 mm into the target: the pair overlaps at the centre, and a draw
  // that pushes the blocker deeper in than 2 mm + kDepthSlack is refused, in both engines.
  const RunConfig& run = scenario1().run;
  const SceneDescription& scene = *run.scene;
  const BodyTable bodies(scene);
  const BodyId blocker = bodies.find("blocker"), target = bodies.target();
  REQUIRE(blocker >= 0);
  const auto& b = scene.objects[static_cast<std::size_t>(bodies[blocker].objectIndex)];
  const auto& t = scene.objects[static_cast<std::size_t>(bodies[target].objectIndex)];
  const UncertaintyModel model({std::min(blocker, target), std::max(blocker, target)});
  const SeparatedDraw draw(model, bodies);
  for (const std::string& engine : builtinEngines().names()) {
    INFO("engine " << engine);
    auto world = builtinEngines().make(engine, run.scene, run.physics);
    WorldState centre = world->state();
    // Along x, the blocker's face 2 mm past the target's.
    centre.bodies[static_cast<std::size_t>(blocker)].pose.position.x() =
        t.pose.position.x() - t.shape.radius - 0.5 * b.shape.size.x() + 0.002;
    centre.bodies[static_cast<std::size_t>(blocker)].pose.position.y() = t.pose.position.y();
    const UncertaintyRegion region = model.initialRegion(centre, 0.01, 0.0);
    const Overlaps allowed = draw.centreOverlaps(*world, centre, region);
    REQUIRE(allowed.size() == 1);
    const double depth = allowed[0].depth;
    CHECK(depth == Approx(0.002).margin(0.001));
    Rng rng(9);
    WorldState out;
    int refused = 0;
    for (int i = 0; i < 200; ++i) {
      if (draw.sample(*world, centre, region, allowed, rng, out) > 0) ++refused;
      for (const Overlap& o : draw.overlaps(*world, out)) REQUIRE(o.depth <= depth + SeparatedDraw::kDepthSlack);
    }
    // Blocker and target each drawn with sigma 1 cm: about half of the draws bring them closer.
    CHECK(refused > 40);
  }
}

TEST_CASE("a target just in front of a fixed wall is planned in both engines: draws into the wall are drawn again",
          "[engine][krrt][separated_draw]") {
  // Before separated draws U_E drifted away from the wall over free motions that never touched
  // the target, and 3 of 4 ODE runs and 3 of 3 Bullet runs were unsolved in 60 s. Seed 2 solves
  // it in 121 iterations in both engines (a free motion: the same plan in each).
  Shipped s;
  s.run = loadRun(std::string(KPMP_SOURCE_DIR) + "/tests/data/wall/run.yaml");
  s.km = reason(s.run);
  for (const std::string& engine : builtinEngines().names()) {
    INFO("engine " << engine);
    Plan plan;
    const ExecutionReport r = planReplayExecute(s, budgeted(s.run, 2, 140), engine, &plan);
    CHECK(plan.stats.refusedDraws > 0);
    INFO("perturbed successes " << r.task.successes << "/20 by the task");
    CHECK(r.task.successes >= 15);  // measured 17/20
  }
}

TEST_CASE("KRRT with plan validation rejects weak goal paths and keeps one that passes its replays",
          "[engine][krrt][validation]") {
  // The defaults with validation_trials 20, validation_success 0.6, scenario3, chosen again in
  // session 26 (contacts of the state a step leaves) with `kpmp plan --iterations` among seeds
  // 1-6: in ODE, seed 4 rejects 1 goal-reaching path before one passes its replays (281
  // iterations; a rejected goal node leaves selection; seed 3 rejects 36 in 2639, seeds 1, 2, 5, 6
  // not within 3000); in Bullet, seed 4 passes its first goal path (341 iterations; seed 3
  // rejects 7 before one passes, in 980, seeds 1 and 2 not within 2500). The executions draw their
  // own initial states (execution seed 1), not the validation's replays. A plan that passes 12 of
  // 20 replays after others failed is partly chosen by the replays' luck
  // (bench/results/planner_table_validated: 58-66 % of executions succeed in the planning engine
  // on scenario1 and scenario3).
  struct ValidatedCase {
    const char* run;
    const char* engine;
    std::uint64_t seed;
    std::uint64_t iterations;
    bool rejects;  ///< whether some goal-reaching path failed validation first
    int minSuccesses;  ///< of 20 perturbed executions in the planning engine, every rule kept
    int minTaskSuccesses;  ///< of the same 20, judged by the task
  };
  const ValidatedCase c = GENERATE(values<ValidatedCase>({
      {"scenario3.yaml", "ode", 4, 310, true, 10, 14},      // 281 iterations, 1 path rejected; 10/20 (task 14/20)
      {"scenario3.yaml", "bullet", 4, 380, false, 10, 15},  // 341, none rejected; 10/20 (15/20)
  }));
  if (!builtinEngines().has(c.engine)) return;
  const Shipped s = load(c.run);
  RunConfig run = budgeted(s.run, c.seed, c.iterations);
  // Session 16's planner (arrangements drawn uniformly): session 17's approach clearance left no
  // ODE seed of 1-6 that rejects a path before one passes within 3000 iterations.
  run.planner.approachClearance = 0;
  run.planner.validationTrials = 20;
  run.planner.validationSuccess = 0.6;
  Plan plan;
  const ExecutionReport r = planReplayExecute(s, run, c.engine, &plan);
  INFO("perturbed successes " << r.task.successes << "/20 by the task, " << r.rules.successes
                              << " by every rule, rejected plans " << plan.stats.rejectedPlans);
  CHECK((plan.stats.rejectedPlans > 0) == c.rejects);
  CHECK(r.rules.successes >= c.minSuccesses);
  CHECK(r.task.successes >= c.minTaskSuccesses);
}

TEST_CASE("an internal error of ODE's LCP solver is a blown-up step and the world goes on", "[engine][ode]") {
  // Seven 10 g, 2 cm boxes resting on the table behind the target, the rows 1 cm apart: states
  // drawn with 1 cm sigma push boxes into each other, and there ODE's Dantzig solver meets a zero
  // pivot ("d[i] != 0" in dxLDLTRemove), whose default handler aborted the process (exit 134).
  // Planning now draws such starts again (separated_draw.h), so the raw draws are propagated here.
  Shipped s = scenario1();
  auto scene = std::make_shared<SceneDescription>(*s.run.scene);
  const ObjectDescription target = scene->objects[static_cast<std::size_t>(scene->targetIndex())];
  scene->objects = {target};
  const double boxes[7][2] = {{0.85, -0.05}, {0.85, 0.0}, {0.85, 0.15}, {0.88, -0.2},
                              {0.88, -0.15}, {0.88, -0.1}, {0.88, -0.05}};
  for (const auto& xy : boxes) {
    ObjectDescription box;
    box.name = "box" + std::to_string(scene->objects.size());
    box.shape = Shape::box(Vec3(0.02, 0.02, 0.02));
    box.pose = Pose(Vec3(xy[0], xy[1], 0.41), Quat::Identity());
    box.mass = 0.01;
    scene->objects.push_back(box);
  }
  s.run.scene = scene;
  s.run.knowledge.individuals.clear();
  s.km = reason(s.run);
  PlanningContext context(s.run, s.km, builtinEngines(), "ode", 1);
  const UncertaintyRegion region = context.uncertainty().initialRegion(context.startState(), 0.01, 0.05);
  IPhysicsWorld& world = context.pool().world(0);
  const std::vector<double> still(7, 0.0);
  ProfileCounters counters;
  WorldState drawn, out;
  int blownUp = 0;
  for (std::uint64_t t = 0; t < 200 && blownUp == 0; ++t) {
    Rng rng(t + 1);
    context.uncertainty().sampleState(context.startState(), region, rng, drawn);
    const ControlOutcome o = propagateControl(world, context.checker(), drawn, still, 20, context.startTargetPose(),
                                              nullptr, out, counters);
    if (o.validity == Validity::BlownUp) ++blownUp;
  }
  REQUIRE(blownUp > 0);  // this scene does reach the fault
  // The world that faulted is rebuilt at its next restore and steps as before.
  const ControlOutcome calm = propagateControl(world, context.checker(), context.startState(), still, 20,
                                               context.startTargetPose(), nullptr, out, counters);
  CHECK(calm.validity == Validity::Valid);
  // And the planner on this scene runs its budget (its separated draws may meet the fault too).
  PlanOptions options;
  options.engines = builtinEngines();
  options.engine = "ode";
  options.threads = 1;
  const Plan plan = planRun(budgeted(s.run, 1, 20), s.km, options);
  CHECK(plan.stats.iterations == 20);
}

TEST_CASE("OMPL baselines run on the real engines without crashing", "[engine][baselines]") {
  const auto engine = GENERATE(from_range(builtinEngines().names()));
  const Shipped& s = scenario1();
  for (const char* type : {"rrt", "kpiece", "sst", "est", "pdst"}) {
    RunConfig run = s.run;
    run.planner.type = type;
    run.planner.maxIterations = 40;
    PlanOptions options;
    options.engines = builtinEngines();
    options.engine = engine;
    INFO(engine << " " << type);
    const Plan plan = planRun(run, s.km, options);
    CHECK(plan.stats.propagations > 0);
  }
}
