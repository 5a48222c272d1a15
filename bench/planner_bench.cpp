// Where the planner's time goes (Google Benchmark), per engine on configs/runs/scenario1.yaml:
//
//   E/validity_check        one ValidityChecker::check() of a state with the contacts of its step
//   E/propagate             one propagateControl(): restore + a random 20-step control, every
//                           step checked (counters: steps/s, share of the time inside step())
//   nearest/N               one nearest-neighbour query among N TCP poses: OMPL's GNAT with KRRT's
//                           distance |dp| + w * angle (the structure KRRT uses)
//   E/plan/threads:T        a whole KRRT planRun with a fixed iteration budget on T threads
//                           (counters: propagations/s, engine-step share of worker CPU time, the
//                           plan's hash, so 1- and 2-thread plans can be compared)
//
// Run: build/bench/planner_bench --benchmark_min_time=0.2
// CI runs it once with a tiny budget (--benchmark_min_time=0.01 --iterations-budget 20).
#include <benchmark/benchmark.h>
#include <ompl/datastructures/NearestNeighborsGNAT.h>

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/run_config.h"
#include "engines/builtin.h"
#include "knowledge/reasoner.h"
#include "planner/context.h"
#include "planner/plan_run.h"

namespace {

using namespace kpmp;

std::uint64_t gIterationBudget = 300;  // KRRT iterations per planRun benchmark iteration

struct Setup {
  RunConfig run;
  ManipulationKnowledge km;
};

const Setup& setup() {
  static const Setup s = [] {
    Setup x;
    x.run = loadRun(std::string(KPMP_SOURCE_DIR) + "/configs/runs/scenario1.yaml");
    x.km = reason(x.run);
    return x;
  }();
  return s;
}

// A random control within the context's limits, from a fixed seed.
std::vector<double> randomControl(const PlanningContext& ctx, std::mt19937_64& rng) {
  std::vector<double> u;
  for (double lim : ctx.controlLimits())
    u.push_back(std::uniform_real_distribution<double>(-lim, lim)(rng));
  return u;
}

void validityCheck(benchmark::State& state, const std::string& engine) {
  PlanningContext ctx(setup().run, setup().km, builtinEngines(), engine, 1);
  IPhysicsWorld& world = ctx.pool().world(0);
  world.setState(ctx.startState());
  std::mt19937_64 rng(7);
  world.setJointVelocityCommand(randomControl(ctx, rng));
  for (int i = 0; i < 10; ++i) world.step();
  const WorldState s = world.state();
  const std::vector<Contact> contacts = world.contacts();
  const Pose target = ctx.startTargetPose();
  for (auto _ : state) benchmark::DoNotOptimize(ctx.checker().check(s, contacts, target));
  state.counters["contacts"] = static_cast<double>(contacts.size());
}

void propagate(benchmark::State& state, const std::string& engine) {
  PlanningContext ctx(setup().run, setup().km, builtinEngines(), engine, 1);
  IPhysicsWorld& world = ctx.pool().world(0);
  std::mt19937_64 rng(11);
  std::vector<std::vector<double>> controls;
  for (int i = 0; i < 64; ++i) controls.push_back(randomControl(ctx, rng));
  ProfileCounters counters;
  WorldState out;
  std::size_t k = 0;
  const double start = nowSeconds();
  for (auto _ : state) {
    const auto outcome =
        propagateControl(world, ctx.checker(), ctx.startState(), controls[k++ % controls.size()],
                         20, ctx.startTargetPose(), nullptr, out, counters);
    benchmark::DoNotOptimize(outcome.steps);
  }
  const double elapsed = nowSeconds() - start;
  state.counters["steps/s"] =
      benchmark::Counter(static_cast<double>(counters.steps), benchmark::Counter::kIsRate);
  state.counters["us/step"] =
      counters.steps ? 1e6 * counters.stepSeconds / static_cast<double>(counters.steps) : 0;
  state.counters["us/restore"] =
      counters.propagations
          ? 1e6 * counters.restoreSeconds / static_cast<double>(counters.propagations)
          : 0;
  state.counters["us/check"] =
      counters.validityChecks
          ? 1e6 * counters.validitySeconds / static_cast<double>(counters.validityChecks)
          : 0;
  // Share of the propagation loop's wall time spent inside step(); the rest is restore, the
  // validity checks and our bookkeeping.
  state.counters["step_share"] = elapsed > 0 ? counters.stepSeconds / elapsed : 0;
}

void nearest(benchmark::State& state) {
  const double w = setup().run.planner.rotationWeight;
  ompl::NearestNeighborsGNAT<const Pose*> nn;
  nn.setDistanceFunction([w](const Pose* a, const Pose* b) {
    return (a->position - b->position).norm() + w * a->orientation.angularDistance(b->orientation);
  });
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-0.5, 0.5);
  auto randomPose = [&] {
    Quat q(uni(rng), uni(rng), uni(rng), uni(rng));
    q.normalize();
    return Pose(Vec3(0.6 + uni(rng), uni(rng), 0.6 + 0.5 * uni(rng)), q);
  };
  std::vector<Pose> poses(static_cast<std::size_t>(state.range(0)));
  for (auto& p : poses) {
    p = randomPose();
    nn.add(&p);
  }
  std::vector<Pose> queries(256);
  for (auto& q : queries) q = randomPose();
  std::size_t k = 0;
  for (auto _ : state) {
    const Pose& q = queries[k++ % queries.size()];
    benchmark::DoNotOptimize(nn.nearest(&q));
  }
}

void plan(benchmark::State& state, const std::string& engine, int threads) {
  RunConfig run = setup().run;
  run.engine = engine;
  run.planner.maxIterations = gIterationBudget;
  run.planner.maxTime = 600;
  run.planner.threads = threads;
  run.planner.seed = 1;
  PlanOptions options;
  options.engines = builtinEngines();
  PlanStatistics last;
  std::uint64_t planHash = 0;
  double wall = 0;
  for (auto _ : state) {
    const Plan p = planRun(run, setup().km, options);
    last = p.stats;
    wall += p.stats.planningTime;
    // Identity of the plan: the hashes of its edges' nominal end states and the tree size.
    planHash = 1469598103934665603ull ^ p.stats.treeSize;
    for (const auto& e : p.edges) planHash = (planHash ^ e.stateHash) * 1099511628211ull;
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["propagations/s"] =
      wall > 0 ? static_cast<double>(last.propagations) * n / wall : 0;
  state.counters["engine_share_of_cpu"] =
      last.cpuSeconds > 0 ? last.engineStepSeconds / last.cpuSeconds : 0;
  state.counters["tree"] = static_cast<double>(last.treeSize);
  state.counters["solved"] = last.solved ? 1 : 0;
  state.SetLabel("plan " + hashToString(planHash));
}

}  // namespace

int main(int argc, char** argv) {
  // Our own flag first, the rest to Google Benchmark.
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--iterations-budget") == 0 && i + 1 < argc) {
      gIterationBudget = std::strtoull(argv[++i], nullptr, 10);
      continue;
    }
    rest.push_back(argv[i]);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  for (const auto& engine : builtinEngines().names()) {
    benchmark::RegisterBenchmark((engine + "/validity_check").c_str(), validityCheck, engine);
    benchmark::RegisterBenchmark((engine + "/propagate").c_str(), propagate, engine);
    for (int t : {1, 2})
      benchmark::RegisterBenchmark((engine + "/plan/threads:" + std::to_string(t)).c_str(), plan,
                                   engine, t)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
  }
  benchmark::RegisterBenchmark("nearest", nearest)->Arg(1000)->Arg(10000);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
