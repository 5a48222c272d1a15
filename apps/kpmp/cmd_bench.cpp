// kpmp bench BENCH.yaml [--out DIR] [--jobs N] [--resume] [--shard i/N] [--report-only]:
// run a benchmark sweep, appending one CSV row per finished run, then rebuild the OMPL logs, the
// Planner Arena database, the plots and summary.md from the CSV(s) in DIR.
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "apps/kpmp/commands.h"
#include "apps/kpmp/option_checks.h"
#include "bench/runner.h"
#include "bench/sweep.h"
#include "core/error.h"
#include "engines/builtin.h"

#include <sys/prctl.h>
#include <unistd.h>

namespace kpmp::cli {

namespace {

/// The sweep's --out directory, for the message of an interrupted sweep (set before it runs).
std::string& interruptedOut() {
  static std::string out;
  return out;
}

/// SIGINT/SIGTERM during a sweep: say that the finished runs are kept and how to go on, then end
/// as the signal would (only async-signal-safe calls: write, signal, raise).
extern "C" void sayHowToResume(int sig) {
  const char* a = "\nkpmp bench: interrupted; the finished runs are kept in ";
  const char* b = "/results.csv; run the same command with --resume to go on\n";
  (void)!::write(STDERR_FILENO, a, std::strlen(a));
  (void)!::write(STDERR_FILENO, interruptedOut().data(), interruptedOut().size());
  (void)!::write(STDERR_FILENO, b, std::strlen(b));
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

struct BenchArgs {
  std::string sweep;
  std::string out;
  int jobs = 1;
  bool resume = false;
  std::string shard;
  bool reportOnly = false;
  bool noPlots = false;
  std::string only;
  // Hidden: the parent's worker processes run exactly one run each.
  std::string worker;
  std::string workerOut;
};

}  // namespace

CommandRunner addBenchCommand(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  auto* sub = app.add_subcommand(
      "bench",
      "Run a benchmark sweep (configs/bench/*.yaml): CSV, OMPL logs, Planner Arena DB, plots");
  sub->add_option("sweep", a->sweep, "sweep file (BENCH.yaml)")->required();
  sub->add_option("--out", a->out, "output directory (default: bench-<sweep name>)")->check(nonEmptyPath());
  auto* jobs = sub->add_option("-j,--jobs", a->jobs, "runs in parallel, each in its own process")
                   ->check(integerIn(1, kMaxThreads));
  auto* resume = sub->add_flag("--resume", a->resume,
                               "continue an interrupted sweep: skip runs already in the CSV");
  auto* shard = sub->add_option(
      "--shard", a->shard,
      "run only slice i of N (0 <= i < N), e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT");
  auto* only = sub->add_option("--only", a->only, "run just the run with this id (see the CSV's id column)");
  // Options that choose what to run would be ignored by a command that runs nothing.
  sub->add_flag("--report-only", a->reportOnly,
                "run nothing; rebuild logs, database, plots from the CSVs in --out")
      ->excludes(jobs)
      ->excludes(resume)
      ->excludes(shard)
      ->excludes(only);
  sub->add_flag("--no-plots", a->noPlots, "skip plots.py (CSV, logs and database only)");
  sub->add_option("--worker", a->worker)->group("");
  sub->add_option("--worker-out", a->workerOut)->group("");

  return [a]() {
    const auto engines = builtinEngines();
    const auto sweep = bench::loadSweep(a->sweep, engines.names());
    bench::RunContext context(engines);

    if (!a->worker.empty()) {
      if (a->workerOut.empty()) throw Error("--worker needs --worker-out");
      // A worker ends with its sweep: Ctrl-C reaches the whole process group, but a signal to
      // the parent alone left the worker running to write a row nobody would read.
      ::prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() == 1) return kExitFailure;
      context.exitOnReasoningOverrun = true;  // the parent records a dead worker as a crash
      bench::runWorker(sweep, a->worker, a->workerOut, context);
      return kExitOk;
    }

    const std::string out = a->out.empty() ? "bench-" + sweep.name : a->out;
    bench::Shard slice;
    if (!a->shard.empty()) slice = bench::Shard::parse(a->shard);  // before --out is created
    if (a->reportOnly) bench::requireOutputDirectory(out, true, false);
    if (!a->reportOnly) {
      // A bad run file would otherwise be an error row for each of its runs, and exit 0.
      // So would a start the run's planning engine refuses (kpmp plan's start check, per engine).
      if (auto problems = bench::sweepRunProblems(sweep, engines.names(), &engines); !problems.empty())
        throw Error(problems);
      bench::SweepOptions options;
      options.outDir = out;
      options.jobs = a->jobs;
      options.isolate = true;  // one process per run, also at --jobs 1: an abort ends only its run
      options.resume = a->resume;
      options.shard = slice;
      options.log = &std::cout;
      options.workerArgv = {"/proc/self/exe", "bench",
                            std::filesystem::absolute(a->sweep).string()};
      if (!a->only.empty()) options.only = {a->only};
      interruptedOut() = out;
      std::signal(SIGINT, sayHowToResume);
      std::signal(SIGTERM, sayHowToResume);
      const auto result = bench::runSweep(sweep, options, context);
      std::signal(SIGINT, SIG_DFL);
      std::signal(SIGTERM, SIG_DFL);
      std::cout << "sweep '" << sweep.name << "': " << result.ran << " run(s) done";
      if (result.skipped) std::cout << ", " << result.skipped << " already done";
      if (result.failed)
        std::cout << ", " << result.failed << " failed (status error/crash in the CSV)";
      std::cout << "; results in " << result.csvPath << std::endl;
    }

    auto reportOptions = bench::defaultReportOptions();
    reportOptions.log = &std::cout;
    if (a->noPlots) reportOptions.plotsScript.clear();
    const auto report = bench::writeReports(sweep, out, reportOptions);
    std::cout << "reports: " << report.rows << " rows, " << report.logs.size() << " OMPL logs in "
              << out << "/logs, database " << report.database;
    if (report.plotted) std::cout << ", plots and summary.md in " << out;
    std::cout << std::endl;
    return kExitOk;
  };
}

}  // namespace kpmp::cli
