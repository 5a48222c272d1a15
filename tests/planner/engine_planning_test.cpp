// KRRT, plan replay, execution and the baselines against the real engines on the shipped scenes.
// Budgets are iteration counts (deterministic); each engine's section takes well under a minute.
#include <catch2/catch.hpp>

#include <tuple>

#include "core/run_config.h"
#include "engines/builtin.h"
#include "knowledge/reasoner.h"
#include "planner/plan_run.h"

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
  // Seed 1 solves it in 426 iterations (commit 0384114, `kpmp plan --iterations`).
  RunConfig budget = budgeted(run, 1, 470);
  const ExecutionReport r = planReplayExecute(s, budget, "ode");
  INFO("perturbed successes " << r.task.successes << "/20 by the task, " << r.rules.successes << " by every rule");
  // Measured 9/20 both ways: at R = 0.6 per-edge confidences of 0.7-0.9 near the objects
  // compound along the plan. The bound is below that and far above a non-robust plan's near zero.
  CHECK(r.rules.successes >= 7);
  CHECK(r.task.successes >= 7);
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
  // Seed 4 solves it in 578 iterations (commit 0384114, `kpmp plan --iterations`; seeds 2 and 3
  // need more than 3000, seed 1 3276).
  run = budgeted(run, 4, 640);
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
  // Measured 8/20 by every rule (10/20 for seed 1's plan); the planner's own estimate was c > 0.6
  // of its 10 trials, so fresh draws find it optimistic. The bound is below that, far above near zero.
  CHECK(perturbed.rules.successes >= 6);
  // Measured 12/20 by the task: most.
  CHECK(perturbed.task.successes >= 11);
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
  // Rows of bench/results/planner_table_centre (commit 0384114; 2 planner threads; iteration
  // counts do not depend on the thread count), replayed exactly: the same seed, budget about
  // 10 % above the row's iterations, and the bench's execution stream (seed +
  // kBenchExecutionSeedOffset), so each plan's successes are the row's own-engine count.
  // At the default R = 0.6 each case is, among seeds 1-4, the fastest solved seed whose plan
  // succeeds in most (>= 11) of the 20 executions where there is one; the table's aggregate is
  // lower (its summary in bench/README.md). scenario3 has none at R = 0.6 (at most 6/20) and is
  // covered twice: its fastest seed at R = 0.6, and at R = 0.9, where its plans succeed in most.
  // scenario2 is covered by its fastest seed in ODE at R = 0.6, at R = 0.9 by its faster solved
  // seed of two in ODE, whose plan succeeds in most, and in Bullet at R = 0.6 by seed 5 (4768
  // iterations; seeds 1, 2 and 6 unsolved at 8000; seeds 3 and 4 are slower). Every Bullet row
  // was re-measured in session 15 with `kpmp plan --iterations`, after Bullet's motor rows left
  // its Gauss-Seidel sweeps for the block solve alone (engines/bullet/motor_block_solver.h),
  // which changed its plans: among seeds 1-6 the fastest solved seed whose plan does the task in
  // most of its executions (scenario1: seeds 2-5 unsolved at 3000 iterations; real_robot: seed 3;
  // scenario3 at R = 0.6: seed 4, at R = 0.9: seed 4, the fastest of three).
  const SceneCase c = GENERATE(values<SceneCase>({
      {"scenario1.yaml", "ode", 0.6, 1, 1000, 15, 15},      // 904 iterations, 15/20 (task 15/20)
      {"scenario1.yaml", "bullet", 0.6, 1, 880, 16, 17},    // 803, 16/20 (17/20; session 15's Bullet)
      {"real_robot.yaml", "ode", 0.6, 3, 2300, 11, 12},     // 2096, 11/20 (12/20)
      {"real_robot.yaml", "bullet", 0.6, 3, 730, 7, 16},    // 665, 7/20 (16/20; session 15's Bullet)
      {"scenario3.yaml", "ode", 0.6, 3, 600, 5, 12},        // 541, 5/20 (12/20)
      {"scenario3.yaml", "bullet", 0.6, 4, 190, 12, 17},    // 173, 12/20 (17/20; session 15's Bullet)
      {"scenario3.yaml", "ode", 0.9, 1, 7570, 14, 15},      // 6878, 14/20 (15/20)
      {"scenario3.yaml", "bullet", 0.9, 4, 480, 18, 20},    // 436, 18/20 (20/20; session 15's Bullet)
      {"scenario2.yaml", "ode", 0.6, 2, 3340, 7, 16},       // 3036, 7/20 (16/20)
      {"scenario2.yaml", "ode", 0.9, 8, 5200, 19, 20},      // 4732, 19/20 (20/20)
      {"scenario2.yaml", "bullet", 0.6, 5, 5250, 7, 15},    // 4768, 7/20 (15/20; session 15's Bullet)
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

TEST_CASE("settling free motions' trials leaves the real engines' scenario1 plans unchanged",
          "[engine][krrt][free_motion]") {
  // The pinned scenario1 cases above (seed 1 in both engines), planned again with every
  // trial simulated to its end: the same tree, so the same plan, from about a third more steps.
  for (const auto& [engine, seed, iterations] : {std::tuple<const char*, int, int>{"ode", 1, 1000},
                                                 std::tuple<const char*, int, int>{"bullet", 1, 1390}}) {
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

TEST_CASE("KRRT with plan validation rejects weak goal paths and keeps one that passes its replays",
          "[engine][krrt][validation]") {
  // The defaults with validation_trials 20, validation_success 0.6, scenario3 (measured with
  // `kpmp plan --iterations`): in ODE, seed 4 (commit 0384114), 4 goal-reaching paths fail
  // validation before one passes (844 iterations; each rejected goal node leaves selection); in
  // Bullet, seed 10 (session 15's Bullet: of seeds 1-14, those solved within 2000 iterations
  // pass their first goal path, the others have rejected some by then), 20 fail first (3790
  // iterations). The executions draw their own initial states (execution seed 1), not the
  // validation's replays: these plans succeed in 9 (ODE) and 8 (Bullet) of these 20 by every rule. A plan that passes 12 of 20 replays after others failed is partly
  // chosen by the replays' luck (bench/results/planner_table_validated: 58-66 % of executions
  // succeed in the planning engine on scenario1 and scenario3).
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
      {"scenario3.yaml", "ode", 4, 930, true, 7, 15},      // 844 iterations; 9/20 (task 15/20)
      {"scenario3.yaml", "bullet", 10, 4170, true, 8, 17},  // 3790, 20 paths rejected; 8/20 (17/20; session 15's Bullet)
  }));
  if (!builtinEngines().has(c.engine)) return;
  const Shipped s = load(c.run);
  RunConfig run = budgeted(s.run, c.seed, c.iterations);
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

TEST_CASE("an internal error of ODE's LCP solver is a blown-up step and the planner goes on", "[engine][ode]") {
  // Seven 10 g, 2 cm boxes resting on the table behind the target: in the confidence trials of
  // the first iterations ODE's Dantzig solver meets a zero pivot ("d[i] != 0" in dxLDLTRemove)
  // and its default handler aborted the process (exit 134).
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
  PlanOptions options;
  options.engines = builtinEngines();
  options.engine = "ode";
  options.threads = 1;
  const Plan plan = planRun(budgeted(s.run, 1, 20), s.km, options);
  CHECK(plan.stats.iterations == 20);
  // The failed step was counted as a blow-up: this scene does reach the fault.
  REQUIRE(plan.stats.rejections.count("blown_up"));
  CHECK(plan.stats.rejections.at("blown_up") >= 1);
  // The world that faulted was rebuilt: the same budget plans the same tree again.
  const Plan again = planRun(budgeted(s.run, 1, 20), s.km, options);
  CHECK(again.stats.treeSize == plan.stats.treeSize);
  CHECK(again.stats.propagations == plan.stats.propagations);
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
