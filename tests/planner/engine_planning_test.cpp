// KRRT, plan replay, execution and the baselines against the real engines on a shipped scene.
// Budgets are iteration counts (deterministic); each engine's section takes well under a minute.
#include <catch2/catch.hpp>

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

const Shipped& scenario1() {
  static const Shipped s = [] {
    Shipped x;
    x.run = loadRun(runPath("scenario1.yaml"));
    x.km = reason(x.run);
    return x;
  }();
  return s;
}

}  // namespace

TEST_CASE("KRRT plans scenario1 in every engine, and the plan replays and executes under uncertainty",
          "[engine][krrt]") {
  const auto engine = GENERATE(from_range(builtinEngines().names()));
  const Shipped& s = scenario1();
  RunConfig run = s.run;
  run.planner.pathConfidence = 0;  // the paper's per-edge trials (path confidence: below)
  // Seed 1 solves scenario1 in Bullet in 224 iterations and in ODE in 695 (~5 s each at 1 thread).
  run.planner.seed = 1;
  run.planner.maxIterations = 1500;
  run.planner.maxTime = 300;
  PlanOptions options;
  options.engines = builtinEngines();
  options.engine = engine;
  options.threads = 2;
  const Plan plan = planRun(run, s.km, options);
  INFO("engine " << engine << " seed " << plan.seed << " iterations " << plan.stats.iterations << " tree "
                 << plan.stats.treeSize << " best goal distance " << plan.stats.bestGoalDistance);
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
  const ExecutionReport perturbed = executePlan(plan, s.run, s.km, exec);
  INFO("perturbed successes " << perturbed.successes << "/20");
  // At R = 0.6 per-edge confidences of 0.7-0.9 near the objects compound along the plan; these
  // plans executed 17/20 (ODE) and 14/20 (Bullet) with the bench's execution seed, and the
  // planner table's median is about half. The bound is well below that and far above a
  // non-robust plan's near zero.
  CHECK(perturbed.successes >= 8);
}

TEST_CASE("KRRT with path confidence plans scenario1 in ODE, and the plan succeeds in most executions",
          "[engine][krrt][path]") {
  if (!builtinEngines().has("ode")) return;
  const Shipped& s = scenario1();
  RunConfig run = s.run;
  run.planner.pathConfidence = 1;
  run.planner.robustnessThreshold = 0.6;
  // Seed 1 solves it in 1134 iterations (bench/results/planner_table_path: 9.7 s at 1 thread).
  run.planner.seed = 1;
  run.planner.maxIterations = 1500;
  run.planner.maxTime = 300;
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
  INFO("perturbed successes " << perturbed.successes << "/20");
  // The planner's own estimate is c > 0.6 of its 10 trials; 20 fresh draws must agree.
  CHECK(perturbed.successes >= 11);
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
