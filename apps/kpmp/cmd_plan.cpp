// kpmp plan RUN.yaml: plan the grasp approach of a run (KRRT or a baseline), show progress, print
// a summary and optionally write the plan file. Exit 0 solved, 3 not solved in time, 2 bad input.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/kpmp/commands.h"
#include "apps/kpmp/option_checks.h"
#include "core/decimal.h"
#include "core/error.h"
#include "core/output_file.h"
#include "core/run_config.h"
#include "core/run_parameters.h"
#include "engines/builtin.h"
#include "knowledge/reasoner.h"
#include "planner/approach_clearance.h"
#include "planner/goal_region.h"
#include "planner/plan_run.h"

namespace kpmp::cli {

namespace {

struct PlanArgs {
  std::string run;
  std::string engine;
  std::string planner;
  std::string out;
  std::uint64_t seed = 0;
  double time = 0.0;
  std::uint64_t iterations = 0;
  int threads = 0;
  bool profile = false;
  bool quiet = false;
  bool eagerConfidence = false;
  bool fullTrials = false;
  std::vector<std::string> sets;  ///< --set NAME=VALUE, in order
  // 0 is a valid seed and a valid budget (until T_max): "given" is whether the flag was passed.
  const CLI::Option* seedOption = nullptr;
  const CLI::Option* iterationsOption = nullptr;
};

void printProfile(const Plan& plan) {
  const auto& s = plan.stats;
  const double wall = s.planningTime > 0 ? s.planningTime : 1e-9;
  const double busy = s.cpuSeconds > 0 ? s.cpuSeconds : s.engineStepSeconds + s.restoreSeconds + s.validitySeconds;
  auto pct = [&](double x) { return busy > 0 ? 100.0 * x / busy : 0.0; };
  std::printf("profile:\n");
  std::printf("  wall %.3f s, worker busy %.3f s (%.2f workers busy on average)\n", wall, busy, busy / wall);
  std::printf("  engine step  %8.3f s  %5.1f %%\n", s.engineStepSeconds, pct(s.engineStepSeconds));
  std::printf("  restore      %8.3f s  %5.1f %%\n", s.restoreSeconds, pct(s.restoreSeconds));
  std::printf("  validity     %8.3f s  %5.1f %%\n", s.validitySeconds, pct(s.validitySeconds));
  if (s.drawSeconds > 0) std::printf("  start draws  %8.3f s  %5.1f %%\n", s.drawSeconds, pct(s.drawSeconds));
  const double other = busy - s.engineStepSeconds - s.restoreSeconds - s.validitySeconds - s.drawSeconds;
  std::printf("  other        %8.3f s  %5.1f %%\n", other > 0 ? other : 0.0, pct(other > 0 ? other : 0.0));
  const double allSteps = static_cast<double>(s.steps + s.supersededSteps);  // the step time covers both
  std::printf("  %.0f propagations/s, %.0f steps/s, %.2f us per step\n", s.propagations / wall, allSteps / wall,
              allSteps > 0 ? 1e6 * s.engineStepSeconds / allSteps : 0.0);
  if (plan.plannerType == "krrt" && s.steps > 0)
    std::printf("  physics steps: %llu in confidence trials (%.1f %%), %llu in control candidates and plan replays\n",
                static_cast<unsigned long long>(s.trialSteps), 100.0 * static_cast<double>(s.trialSteps) / s.steps,
                static_cast<unsigned long long>(s.steps - s.trialSteps));
  if (s.supersededSteps > 0)
    std::printf("  and %llu steps of candidates and trials a worker ran on while another decided the search\n",
                static_cast<unsigned long long>(s.supersededSteps));
  std::printf("  rejections per step:");
  if (s.rejections.empty()) std::printf(" none");
  for (const auto& [reason, n] : s.rejections) std::printf(" %s=%llu", reason.c_str(), static_cast<unsigned long long>(n));
  std::printf("\n");
}

/// `run` with each --set NAME=VALUE applied in order (a later one of the same name wins), or an
/// Error naming --set: an unknown name (with the known ones), a value that is not a number or
/// outside the parameter's range, a KRRT parameter when `plannerType` is a baseline (which would
/// ignore it), or a combination the run file's checks refuse.
RunConfig withOverrides(RunConfig run, const std::vector<std::string>& sets, const std::string& plannerType) {
  if (sets.empty()) return run;
  for (const std::string& set : sets) {
    const std::size_t eq = set.find('=');
    const std::string name = set.substr(0, eq);
    if (eq == std::string::npos || name.empty())
      throw Error(Diagnostic{"command line", 0, 0, "--set", "expected NAME=VALUE, got '" + set + "'"});
    const RunParameter* p = findRunParameter(name);
    if (!p)
      throw Error(Diagnostic{"command line", 0, 0, "--set " + name,
                             "unknown parameter (known: " + runParameterNames() + ")"});
    if (p->krrtOnly && plannerType != "krrt")
      throw Error(Diagnostic{"command line", 0, 0, "--set " + name,
                             "is read by KRRT only; planner " + plannerType + " ignores it"});
    const std::string text = set.substr(eq + 1);
    const std::optional<double> value = parseDecimal(text);
    if (!value) throw Error(Diagnostic{"command line", 0, 0, "--set " + name, "expected a number, got '" + text + "'"});
    if (const std::string problem = runParameterProblem(*p, *value, text); !problem.empty())
      throw Error(Diagnostic{"command line", 0, 0, "--set " + name, problem});
    setRunParameter(run, *p, *value);
  }
  std::vector<Diagnostic> problems = validateRunParameters(run);
  if (!problems.empty()) {
    for (Diagnostic& d : problems) {
      d.file = "command line";
      d.key = "--set: " + d.key;
    }
    throw Error(std::move(problems));
  }
  return run;
}

int runPlan(const PlanArgs& args) {
  // Before anything slow: a plan that cannot be written, or an engine that is not there, would
  // only show up after the whole planning time.
  if (!args.out.empty()) requireWritableFile(args.out, "--out");
  if (!args.engine.empty()) requireEngine(args.engine);
  const RunConfig run = loadRun(args.run);
  // Before reasoning: a bad --set fails fast.
  RunConfig effective = withOverrides(run, args.sets, args.planner.empty() ? run.planner.type : args.planner);
  if (!args.out.empty())
    requireNotAnInput(args.out, "--out",
                      {{"the run file", run.sourcePath},
                       {"the scene file", run.scene ? run.scene->sourcePath : run.scenePath},
                       {"the robot's URDF", run.scene ? run.scene->robot.urdfPath : ""},
                       {"the ontology file", run.knowledge.ontology},
                       {"the rules file", run.knowledge.rules},
                       {"the individuals file", run.knowledge.individuals}});
  ReasonerOptions reasoning;
  reasoning.exitOnOverrun = true;  // a command never hangs on bad rules
  const ManipulationKnowledge km = reason(run, reasoning);
  PlanOptions options;
  options.engines = builtinEngines();
  if (!args.engine.empty()) options.engine = args.engine;
  if (args.seedOption && args.seedOption->count() > 0) options.seed = args.seed;
  if (args.time > 0) options.maxTime = args.time;
  if (args.threads > 0) options.threads = args.threads;
  options.lazyConfidence = !args.eagerConfidence;
  options.settleFreeTrials = !args.fullTrials;
  if (!args.planner.empty()) effective.planner.type = args.planner;
  if (args.iterationsOption && args.iterationsOption->count() > 0) effective.planner.maxIterations = args.iterations;
  // These change how KRRT evaluates its confidence index; the baselines have none.
  for (const auto& [given, flag] : {std::pair<bool, const char*>{args.eagerConfidence, "--eager-confidence"},
                                    {args.fullTrials, "--full-trials"}})
    if (given && effective.planner.type != "krrt")
      throw Error(Diagnostic{"command line", 0, 0, flag,
                             "applies to KRRT's confidence index; planner " + effective.planner.type + " has none"});
  const std::string engine = options.engine ? *options.engine : run.engine;
  std::printf("planning %s: scene %s, engine %s, planner %s, seed %llu, T_max %.0f s, %d thread(s)\n",
              run.sourcePath.c_str(), run.scene->name.c_str(), engine.c_str(), effective.planner.type.c_str(),
              static_cast<unsigned long long>(options.seed ? *options.seed : effective.planner.seed),
              options.maxTime ? *options.maxTime : effective.planner.maxTime,
              options.threads ? *options.threads : effective.planner.threads);
  for (const std::string& set : args.sets) std::printf("  --set %s\n", set.c_str());
  std::fflush(stdout);
  if (const std::string narrow = narrowGoalNote(effective); !narrow.empty()) std::fprintf(stderr, "note: %s\n", narrow.c_str());
  if (!approachOpenPastFixed(effective))
    std::fprintf(stderr, "note: fixed objects or the table stand where the hand must be at every pre-grasp heading "
                         "(R_goal's centre poses; planner/approach_clearance.h): no push can clear them\n");
  if (!args.quiet) {
    // OMPL's planners show their tree only when they stop: while they run, no size or distance.
    const bool tree = effective.planner.type == "krrt";
    options.progress = [tree](const Progress& p) {
      if (tree)
        std::fprintf(stderr, "  [%6.1f s] iterations %-7llu tree %-6llu propagations %-8llu best goal distance %.3f\n",
                     p.elapsed, static_cast<unsigned long long>(p.iterations),
                     static_cast<unsigned long long>(p.treeSize), static_cast<unsigned long long>(p.propagations),
                     p.bestGoalDistance);
      else
        std::fprintf(stderr, "  [%6.1f s] iterations %-7llu propagations %-8llu\n", p.elapsed,
                     static_cast<unsigned long long>(p.iterations), static_cast<unsigned long long>(p.propagations));
    };
  }
  const Plan plan = planRun(effective, km, options);
  const auto& s = plan.stats;
  std::printf("%s in %.2f s: %llu iterations, tree %llu nodes, %llu propagations, %llu steps",
              s.solved ? "SOLVED" : "NOT SOLVED", s.planningTime, static_cast<unsigned long long>(s.iterations),
              static_cast<unsigned long long>(s.treeSize), static_cast<unsigned long long>(s.propagations),
              static_cast<unsigned long long>(s.steps));
  if (plan.plannerType == "krrt")
    std::printf(", %llu controls below R, %llu iterations without a valid control",
                static_cast<unsigned long long>(s.rejectedByConfidence), static_cast<unsigned long long>(s.noValidControl));
  if (plan.plannerType == "krrt" && s.deadEnds > 0)
    std::printf(" (%llu of them at a dead end, out of selection since)", static_cast<unsigned long long>(s.deadEnds));
  if (plan.plannerType == "krrt" && plan.config.planner.coastHorizon > 0)
    std::printf(", %llu chosen controls refused by coasting their objects", static_cast<unsigned long long>(s.coastRejected));
  if (plan.plannerType == "krrt" && s.settledEdges > 0)
    std::printf(", %llu free motions' trials settled early", static_cast<unsigned long long>(s.settledEdges));
  if (plan.plannerType == "krrt" && s.refusedDraws > 0)
    std::printf(", %llu trial starts drawn again (an object in another body)",
                static_cast<unsigned long long>(s.refusedDraws));
  if (plan.plannerType == "krrt" && plan.config.planner.validationTrials > 0)
    std::printf(", %llu goal-reaching paths rejected (validation: %d replays, >= %.0f %% to pass%s)",
                static_cast<unsigned long long>(s.rejectedPlans), plan.config.planner.validationTrials,
                100.0 * plan.config.planner.validationSuccess,
                plan.config.planner.pathConfidence ? "; or too few trials graspable" : "");
  else if (plan.plannerType == "krrt" && plan.config.planner.pathConfidence)
    std::printf(", %llu goal-reaching paths rejected (no more than R of the trials graspable)",
                static_cast<unsigned long long>(s.rejectedPlans));
  std::printf("\n");
  if (plan.plannerType == "krrt" && s.arrangements > 0)
    std::printf("object arrangements reached: %llu, %llu with room for the hand at R_goal (the start's %s)\n",
                static_cast<unsigned long long>(s.arrangements), static_cast<unsigned long long>(s.openArrangements),
                s.startArrangementOpen ? "has room" : "has none");
  if (!s.solved && s.bestGoalDistance >= 0.0) std::printf("best goal distance reached: %.3f\n", s.bestGoalDistance);
  else if (!s.solved) std::printf("best goal distance reached: none (the planner gave no approximate solution)\n");
  if (const std::string why = notSolvedDiagnosis(plan); !why.empty()) std::fprintf(stderr, "note: %s\n", why.c_str());
  if (const std::string why = blockedApproachDiagnosis(plan); !why.empty()) std::fprintf(stderr, "note: %s\n", why.c_str());
  if (!plan.edges.empty()) {
    const double dt = plan.config.physics.timeStep;
    int steps = 0;
    for (const auto& e : plan.edges) steps += e.steps;
    std::printf("%s: %zu edges, %.2f s of motion\n", s.solved ? "plan" : "approximate plan (to the node nearest R_goal)",
                plan.edges.size(), steps * dt);
    for (std::size_t i = 0; i < plan.edges.size(); ++i) {
      const auto& e = plan.edges[i];
      std::printf("  edge %2zu: %3d steps, confidence %.2f, TCP (%.3f, %.3f, %.3f)\n", i, e.steps, e.confidence,
                  e.endEffector.position.x(), e.endEffector.position.y(), e.endEffector.position.z());
    }
  }
  if (args.profile) printProfile(plan);
  if (!args.out.empty()) {
    writePlanJson(plan, args.out);
    std::printf("plan written to %s\n", args.out.c_str());
  }
  return s.solved ? kExitOk : kExitNotSolved;
}

}  // namespace

CommandRunner addPlanCommand(CLI::App& app) {
  auto args = std::make_shared<PlanArgs>();
  CLI::App* sub = app.add_subcommand("plan", "Plan the grasp approach of a run file (KRRT or a baseline)");
  sub->add_option("run", args->run, "Run file (configs/runs/*.yaml)")->required();
  sub->add_option("--engine", args->engine, "Physics engine (overrides the run file)")
      ->check(nonEmptyEngine());
  args->seedOption =
      sub->add_option("--seed", args->seed, "Random seed (overrides planner.seed)")->check(unsignedInteger());
  sub->add_option("--time", args->time, "Time limit T_max in s (overrides planner.max_time)")
      ->check(positiveFinite(1e7));
  args->iterationsOption =
      sub->add_option("--iterations", args->iterations, "Iteration budget (overrides planner.max_iterations; 0 = until T_max)")
          ->check(unsignedInteger());
  sub->add_option("--planner", args->planner, "krrt | rrt | kpiece | sst | est | pdst (overrides planner.type)")
      ->check(plannerType());
  sub->add_option("--out", args->out, "Write the plan file (JSON) here")
      ->check(nonEmptyPath());
  sub->add_option("--threads", args->threads, "Worker threads (overrides planner.threads)")
      ->check(integerIn(1, kMaxThreads));
  sub->add_option("--set", args->sets,
                  "NAME=VALUE: override a run-file parameter by its key, as a sweep's set: does (e.g. "
                  "robustness_threshold=0.9, push_pad_inset=1; repeatable; the flags above win)")
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);  // one NAME=VALUE per --set, repeatable
  sub->add_flag("--profile", args->profile, "Print where the planning time went");
  sub->add_flag("--quiet", args->quiet, "No progress lines");
  sub->add_flag("--eager-confidence", args->eagerConfidence,
                "KRRT: evaluate each node's confidence index when it is made, not when first expanded "
                "(same plan, more trials; for comparison)");
  sub->add_flag("--full-trials", args->fullTrials,
                "KRRT: simulate every confidence trial to its end, also those of free motions "
                "(about the same plan, more steps; for comparison)");
  return [args] { return runPlan(*args); };
}

}  // namespace kpmp::cli
