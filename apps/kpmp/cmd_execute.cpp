// kpmp execute plan.json: replay a plan open-loop from perturbed initial states, in the planning
// engine or another one, and report the execution success rate with a 95% Wilson interval.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "apps/kpmp/commands.h"
#include "apps/kpmp/option_checks.h"
#include "core/error.h"
#include "core/run_config.h"
#include "engines/builtin.h"
#include "knowledge/reasoner.h"
#include "planner/plan_run.h"

namespace kpmp::cli {

namespace {

struct ExecuteArgs {
  std::string plan;
  std::string run;
  std::string engine;
  int trials = 20;
  double sigma = -1.0;
  std::uint64_t seed = 1;
  int threads = 2;
  bool nominal = false;
  bool approximate = false;
  std::string judge = "task";
};

/// --engine: one engine, a comma-separated list, or "all" (every engine of this build); empty =
/// the planning engine.
std::vector<std::string> executionEngines(const std::string& option) {
  std::vector<std::string> engines;
  if (option == "all") return builtinEngines().names();
  std::size_t begin = 0;
  while (begin <= option.size() && !option.empty()) {
    const std::size_t end = std::min(option.find(',', begin), option.size());
    const std::string name = option.substr(begin, end - begin);
    if (name.empty())
      throw Error(Diagnostic{"command line", 0, 0, "--engine",
                             "'" + option + "' has an empty engine name (a list is comma-separated: ode,bullet)"});
    requireEngine(name);
    if (std::find(engines.begin(), engines.end(), name) != engines.end())
      throw Error(Diagnostic{"command line", 0, 0, "--engine", "'" + option + "' names " + name + " twice"});
    engines.push_back(name);
    begin = end + 1;
  }
  return engines;
}

void printReport(const Plan& plan, const ExecuteArgs& args, const ExecutionOptions& options, const ExecutionReport& r);

int runExecute(const ExecuteArgs& args) {
  const std::vector<std::string> engines = executionEngines(args.engine);
  const Plan plan = readPlanJson(args.plan);
  if (engines.empty() && !builtinEngines().has(plan.engine))
    throw Error(Diagnostic{args.plan, 0, 0, "engine",
                           "the planning engine '" + plan.engine + "' is not compiled into this build; pass --engine"});
  if (plan.edges.empty())
    throw Error(Diagnostic{args.plan, 0, 0, "edges", "the plan file holds no solution to execute"});
  if (!plan.stats.solved && !args.approximate)
    throw Error(Diagnostic{args.plan, 0, 0, "solved",
                           "the plan is approximate (not solved: it ends short of R_goal); pass --approximate to "
                           "replay it anyway"});
  const std::string runPath = args.run.empty() ? plan.runPath : args.run;
  if (runPath.empty()) throw Error(Diagnostic{args.plan, 0, 0, "run.path", "no run file recorded; pass --run"});
  // A plan moved to another machine or checkout records a path that is gone: say whose it is.
  std::error_code ec;
  if (args.run.empty() && !std::filesystem::exists(runPath, ec))
    throw Error(Diagnostic{args.plan, 0, 0, "run.path",
                           "the run file the plan was made with, " + runPath +
                               ", does not exist (moved?); pass --run with it"});
  const RunConfig run = loadRun(runPath);
  // The replay uses the plan's recorded parameters: another run file's physics, goal and
  // validity keys would be ignored without a word.
  if (!args.run.empty() && !plan.runHash.empty() && fileHash(runPath) != plan.runHash)
    std::fprintf(stderr,
                 "note: %s is not the run file the plan was made with (%s); the plan's recorded physics, goal, "
                 "validity and planner settings are used, the run file gives the scene and knowledge files\n",
                 runPath.c_str(), plan.runPath.c_str());
  ReasonerOptions reasoning;
  reasoning.exitOnOverrun = true;  // a command never hangs on bad rules
  const ManipulationKnowledge km = reason(run, reasoning);
  ExecutionOptions options;
  options.engines = builtinEngines();
  options.trials = args.trials;
  if (args.sigma >= 0) options.sigma = args.sigma;
  options.seed = args.seed;
  options.threads = args.threads;
  options.includeNominal = args.nominal;
  options.judge = rulesFromString(args.judge);
  if (engines.size() <= 1) {
    if (!engines.empty()) options.engine = engines.front();
    printReport(plan, args, options, executePlan(plan, run, km, options));
    return kExitOk;
  }
  // Every engine draws the start states from the same seed, so the rates differ by the physics
  // (a draw that overlaps another body in an engine's own collision check is drawn again there,
  // so those few starts may differ).
  std::vector<ExecutionReport> reports;
  for (std::size_t i = 0; i < engines.size(); ++i) {
    if (i > 0) std::printf("\n");
    options.engine = engines[i];
    reports.push_back(executePlan(plan, run, km, options));
    printReport(plan, args, options, reports.back());
  }
  std::printf("\nsummary (planned in %s, %d trials each, judged by %s):\n", plan.engine.c_str(), args.trials,
              options.judge == Rules::Task ? "the task's failures" : "every planning rule");
  for (const ExecutionReport& r : reports)
    std::printf("  %-8s %4d/%-4d = %5.1f %% (95%% CI %.1f %% - %.1f %%)%s\n", r.engine.c_str(), r.successes, r.trials,
                100.0 * r.successRate, 100.0 * r.ciLow, 100.0 * r.ciHigh,
                r.engine == plan.engine ? "  (the planning engine)" : "");
  return kExitOk;
}

void printReport(const Plan& plan, const ExecuteArgs& args, const ExecutionOptions& options, const ExecutionReport& r) {
  std::printf("%splan %s (planned in %s, %zu edges) executed %d times in %s", plan.stats.solved ? "" : "approximate ",
              args.plan.c_str(), plan.engine.c_str(), plan.edges.size(), r.trials, r.engine.c_str());
  if (options.sigma) std::printf(" with sigma %.4g", *options.sigma);
  else std::printf(" with the scene's uncertainty");
  std::printf("\n");
  // Without spread every trial is one and the same replay: its "interval" would read as a
  // measurement of robustness.
  bool spread = options.sigma ? *options.sigma > 0.0 : false;
  if (!options.sigma)
    for (const ObjectPoseEstimate& o : plan.startObjects)
      spread = spread || o.sigmaX > 0.0 || o.sigmaY > 0.0 || o.sigmaYaw > 0.0;
  if (!spread)
    std::printf("note: the uncertainty is 0, so every trial replays the same start: the rate and its interval "
                "say nothing about robustness (pass --sigma to perturb the start)\n");
  if (options.includeNominal && !r.results.empty()) {
    const TrialResult& t = r.results.front();
    if (t.outcome == Validity::Valid)
      std::printf("trial 0 (the nominal start, unperturbed): success\n");
    else
      std::printf("trial 0 (the nominal start, unperturbed): %s%s\n", toString(t.outcome),
                  t.failedEdge >= 0 ? (" at edge " + std::to_string(t.failedEdge)).c_str() : "");
  }
  std::printf("success (judged by %s): %d/%d = %.1f %% (95%% CI %.1f %% - %.1f %%)\n",
              r.judge == Rules::Task ? "the task's failures" : "every planning rule", r.successes, r.trials,
              100.0 * r.successRate, 100.0 * r.ciLow, 100.0 * r.ciHigh);
  if (r.judge == Rules::Task) {
    // The guards are planning's caution: how often a replay still broke one tells how far the
    // executions strayed from what the plan was checked for.
    std::string guards;
    for (const auto& [reason, n] : r.rules.failures)
      if (isPlanningGuard(validityFromString(reason))) guards += (guards.empty() ? "" : ", ") + reason + " " + std::to_string(n);
    std::printf("every planning rule kept: %d/%d%s\n", r.rules.successes, r.trials,
                guards.empty() ? "" : (" (first broken: " + guards + ")").c_str());
  } else {
    std::printf("the task's failures alone: %d/%d succeed\n", r.task.successes, r.trials);
  }
  {
    // Tells a failure of drift (the arm leaves the planned path: a pushed object loaded it
    // otherwise) from a failure of the pushes themselves.
    std::vector<double> drift;
    for (const TrialResult& t : r.results) drift.push_back(t.jointDrift);
    std::sort(drift.begin(), drift.end());
    if (!drift.empty())
      std::printf("arm drift from the plan (largest joint error at an edge's end): median %.2g rad, max %.2g rad\n",
                  drift[drift.size() / 2], drift.back());
  }
  {
    // An object already off the table in the first step was drawn there: a sigma that large
    // measures the draws, not the plan.
    int drawnOff = 0;
    for (const TrialResult& t : r.results)
      if (t.outcome == Validity::ObjectFell && t.failedEdge == 0 && t.failedStep <= 1) ++drawnOff;
    if (drawnOff > 0)
      std::printf("note: %d of %d trials had an object fall at their first step: their start draws put it off the "
                  "table top%s\n",
                  drawnOff, r.trials, options.sigma ? " (is --sigma too large for the table?)" : "");
  }
  if (r.redrawnTrials > 0)
    std::printf("start poses: %d of %d trials drew again because an uncertain object penetrated another body%s\n",
                r.redrawnTrials, r.trials,
                r.overlappingStarts > 0
                    ? (" (" + std::to_string(r.overlappingStarts) + " still did after " +
                       std::to_string(ExecutionReport::kMaxStartDraws) + " draws)").c_str()
                    : "");
  if (!r.failures.empty()) {
    std::printf("failures:\n");
    for (const auto& [reason, n] : r.failures) {
      // Which edges fail tells a fragile push from a fragile final approach.
      // And which bodies touched tells a grazing wrist from a pushed object.
      std::map<int, int> edges;
      std::map<std::string, int> pairs;
      for (const auto& t : r.results) {
        if (t.outcome == Validity::Valid || reason != toString(t.outcome)) continue;
        ++edges[t.failedEdge];
        if (t.outcome == t.task && !t.taskContact.empty()) ++pairs[t.taskContact];
      }
      auto item = [](const std::string& text, const std::string& key, int count) {
        return text + (text.empty() ? "" : ", ") + key + (count > 1 ? " x" + std::to_string(count) : "");
      };
      std::string where, bodies;
      for (const auto& [edge, count] : edges)
        if (edge >= 0) where = item(where, std::to_string(edge), count);
      for (const auto& [pair, count] : pairs) bodies = item(bodies, pair, count);
      std::string detail = where.empty() ? "" : "at edge " + where;
      if (!bodies.empty()) detail += (detail.empty() ? "" : "; ") + bodies;
      std::printf("  %-28s %d%s\n", reason.c_str(), n, detail.empty() ? "" : ("  (" + detail + ")").c_str());
    }
  }
}

}  // namespace

CommandRunner addExecuteCommand(CLI::App& app) {
  auto args = std::make_shared<ExecuteArgs>();
  CLI::App* sub = app.add_subcommand("execute", "Replay a plan open-loop under pose uncertainty");
  sub->add_option("plan", args->plan, "Plan file written by kpmp plan --out")->required();
  sub->add_option("--run", args->run, "Run file (default: the one recorded in the plan)");
  sub->add_option("--engine", args->engine,
                  "Engine to execute in, a comma-separated list of engines, or all (default: the planning engine)")
      ->check(nonEmptyEngine());
  sub->add_option("--trials", args->trials, "Number of perturbed executions")->check(integerIn(1, 1000000));
  sub->add_option("--sigma", args->sigma, "Std. dev. of x, y (m) and yaw (rad) instead of the scene's (<= 1)")
      ->check(nonNegativeFinite(1.0));
  sub->add_option("--seed", args->seed, "Seed of the perturbations")->check(unsignedInteger());
  sub->add_option("--threads", args->threads, "Worker threads")->check(integerIn(1, kMaxThreads));
  sub->add_flag("--nominal", args->nominal, "Make trial 0 the unperturbed start");
  sub->add_option("--judge", args->judge,
                  "What fails a trial: task (a hit fixed object or target, a fall, an object on the target, the "
                  "target moved, the grasp missed, the robot's limits, an engine error) or rules (every planning rule, the "
                  "manipulation regions and the contact-velocity threshold too)")
      ->check(CLI::IsMember({"task", "rules"}));
  sub->add_flag("--approximate", args->approximate,
                "Replay an approximate (unsolved) plan too: shows where and why its path fails");
  return [args] { return runExecute(*args); };
}

}  // namespace kpmp::cli
