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
  // Seed 2 solves scenario1 in Bullet in 527 iterations (~9-30 s) and in ODE in 1855 (~10 s).
  run.planner.seed = 2;
  run.planner.maxIterations = 2000;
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
  // At R = 0.6 a 21-edge plan compounds edge confidences of 0.7-0.9 near the objects: measured
  // 8-9/20 in Bullet. The bound is well below that and far above a non-robust plan's near zero.
  CHECK(perturbed.successes >= 5);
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
