// Running a sweep: one run = load the run file, apply the sweep's overrides, reason (K_m), plan,
// execute the plan in each execution engine; a sweep = every run not yet in the CSV, in-process or
// in parallel worker processes, each row appended as it finishes. Then the reports (OMPL logs, the
// Planner Arena database, plots and summary.md) are rebuilt from the CSV.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <ostream>
#include <set>
#include <string>
#include <vector>

#include "bench/results.h"
#include "bench/sweep.h"
#include "core/engine_registry.h"
#include "core/run_config.h"
#include "knowledge/manipulation_knowledge.h"

namespace kpmp::bench {

/// Applies a run's overrides (engine, planner, seed, time limit, set/varied parameters) to a
/// loaded run file. Throws Error for an unknown parameter name.
void applyRunSpec(const RunSpec& spec, RunConfig& run);
/// Everything about `sweep`'s runs that `kpmp bench` would record as an error row: run files that
/// do not load (a scene or sweep file given as a run, a bad key), and overrides that make a run's
/// parameters invalid (the first 3 such runs, each problem at the experiment's line). Engine
/// names are checked against `engines` unless it is empty. `kpmp check` and `kpmp bench` refuse
/// a sweep with any, before its first run.
/// With `startEngines`, also the start check `kpmp plan` makes (checkStartState) of each run file
/// in each engine the sweep plans it in, with the first such run's parameters: a start that
/// stays valid in one engine may blow up or slide in another.
std::vector<Diagnostic> sweepRunProblems(const SweepSpec& sweep, const std::vector<std::string>& engines,
                                         const EngineRegistry* startEngines = nullptr);
/// The effective value of every sweepParameters() entry in `run`.
std::map<std::string, double> effectiveParameters(const RunConfig& run);

/// Runs single sweep runs in this process. Caches each run file and its K_m, so a sweep reasons
/// once per run file. Not thread-safe: one per process (the reasoner is process-global anyway).
class RunContext {
 public:
  explicit RunContext(EngineRegistry engines);
  /// A run's own failure (bad run file, reasoner error, planner exception) is recorded as
  /// status "error" with the message, not thrown: one bad configuration must not stop a sweep.
  RunResult run(const RunSpec& spec);

  /// Worker processes (`kpmp bench --worker`) set this: a reasoning that outlives its budget
  /// then ends the worker (ReasonerOptions::exitOnOverrun), which the parent records as a
  /// "crash" row, instead of hanging the sweep. In the sweep's own process it stays off, so a
  /// sweep run with --jobs 1 keeps the per-rule time limit only.
  bool exitOnReasoningOverrun = false;

 private:
  struct Loaded {
    RunConfig config;
    ManipulationKnowledge km;
    std::string inputsHash;  ///< RunResult::inputsHash
    std::string error;  ///< non-empty when loading or reasoning failed
  };
  const Loaded& load(const std::string& runFile);

  EngineRegistry engines_;
  std::map<std::string, std::unique_ptr<Loaded>> cache_;
};

struct SweepOptions {
  std::string outDir;
  int jobs = 1;         ///< > 1: runs in that many worker processes at once
  /// Worker processes even for jobs = 1 (kpmp bench sets it): an engine that aborts the process
  /// (ODE's internal assertions) or rules the reasoning watchdog must stop end one run, recorded
  /// as status crash, not the sweep. Off: jobs = 1 runs in this process (tests, library callers).
  bool isolate = false;
  bool resume = false;  ///< skip runs already in the CSV; without it an existing CSV is an error
  Shard shard;
  /// Non-empty: run only these ids (each must be a run of the sweep, else Error).
  std::set<std::string> only;
  /// argv of a worker running one run (the kpmp binary and its arguments up to and including the
  /// sweep file); the runner appends "--worker <id> --worker-out <file>". Required for jobs > 1
  /// and for isolate.
  std::vector<std::string> workerArgv;
  std::ostream* log = nullptr;  ///< progress lines; may be null
};

struct SweepOutcome {
  std::size_t selected = 0;  ///< runs in this shard
  std::size_t skipped = 0;   ///< already in the CSV (--resume)
  std::size_t ran = 0;
  std::size_t failed = 0;  ///< status error or crash
  std::string csvPath;
};

/// Checked before any run, so a sweep does not die after its runs on an output it cannot write:
/// `outDir` must be a writable directory (created when missing, unless `mustExist`: --report-only
/// reads it), and what the sweep writes inside it must not be in the way: logs/ and, when
/// `usesWorkers`, work/ must be directories if they exist, benchmark.db must not be a directory.
/// Throws Error naming the offending path (key "--out").
void requireOutputDirectory(const std::string& outDir, bool mustExist, bool usesWorkers);

/// The CSV a shard appends to: <out>/results.csv, or <out>/results.shard-<i>-of-<N>.csv.
std::string csvPathFor(const std::string& outDir, const Shard& shard);

/// Runs the shard's unfinished runs, appending one CSV row per finished run (in completion order;
/// reports sort by run index). Throws Error for an existing CSV without `resume`, or one of
/// another sweep.
SweepOutcome runSweep(const SweepSpec& sweep, const SweepOptions& options, RunContext& context);

/// Worker side of runSweep: runs the run with this id and writes a one-row CSV to `outFile`
/// atomically. Throws Error for an id the sweep does not have.
void runWorker(const SweepSpec& sweep, const std::string& id, const std::string& outFile,
               RunContext& context);

struct ReportOptions {
  std::string python = "python3";  ///< interpreter with matplotlib (Debian: /usr/bin/python3)
  std::string plotsScript;         ///< bench/plots.py; empty = no plots and no summary.md
  std::ostream* log = nullptr;
};

/// The interpreter and plots.py this build found (KPMP_PYTHON and KPMP_PLOTS_SCRIPT in the
/// environment override them).
ReportOptions defaultReportOptions();

struct ReportOutcome {
  std::size_t rows = 0;
  std::vector<std::string> logs;
  std::string database;
  bool plotted = false;  ///< plots.py ran and succeeded
};

/// Rebuilds <out>/logs/*.log, <out>/benchmark.db and (via plots.py) <out>/*.png and
/// <out>/summary.md from every results*.csv in <out> (shards merged, duplicates by id dropped).
ReportOutcome writeReports(const SweepSpec& sweep, const std::string& outDir,
                           const ReportOptions& options);

}  // namespace kpmp::bench
