// A benchmark sweep (configs/bench/*.yaml): run files x plan engines x planners x parameter values
// x seeds, each planned under a time limit and optionally executed in several engines. Loading and
// expansion only; nothing here plans or simulates, so it is testable without any engine.
//
// File format (every key is checked; unknown keys, wrong types and meaningless values are errors
// naming file, line and key). As in scene and run files (core/yaml_document.h), the file holds one
// YAML document (a trailing `---` is fine, a second document is an error), every key is a plain
// name (not a list or mapping) and no key appears twice in one mapping.
//
//   name: paper                      # experiment family; prefixes every OMPL log. Sweep and
//                                    # experiment names: no '/', blanks or control characters
//                                    # (a CSV row is one line), and no two configurations whose
//                                    # log file names (unsafe characters -> '_') coincide
//   description: ...                 # optional; shown in summary.md (say how a sweep was cut)
//   runs: [../runs/scenario1.yaml]   # run files, relative to this file; each names its scene
//   engines: [ode, bullet]           # engines to PLAN in
//   planners: [krrt]                 # krrt | rrt | kpiece | sst | est | pdst
//   seeds: 20                        # seeds 1..20, or an explicit list [3, 7, 11]
//   time_limit: 400                  # s per planning run (overrides planner.max_time), <= 1e7
//   set: {threads: 1}                # parameter values for every run
//   execution: {trials: 20, engines: [ode, bullet]}   # optional sigma: 0.02 (m and rad);
//                                    # trials 0..100000 per engine
//   experiments:                     # each inherits the keys above and may override them
//     - name: bias
//       vary: {bias: [0, 0.25, 0.5]} # cartesian product over every varied parameter
//       set: {robustness_threshold: 0.6}
//       execution: {trials: 0}       # plan only
//
// Parameters that `set`/`vary` accept: runParameters() (core/run_parameters.h), the names
// `kpmp plan --set NAME=VALUE` takes too.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/run_parameters.h"

namespace kpmp::bench {

/// Largest time_limit (s), as `kpmp plan --time`.
constexpr double kMaxTimeLimit = 1e7;
/// Largest execution.trials (replays per engine and plan).
constexpr long long kMaxExecutionTrials = 100000;
/// Most runs one sweep may expand to (each takes a few kB before it runs, and seconds to
/// minutes when it does): a Cartesian product of many `vary` lists is refused before it is built.
constexpr double kMaxSweepRuns = 100000;

/// One parameter a sweep may set or vary: a run parameter (core/run_parameters.h).
using SweepParameter = RunParameter;
/// Every parameter set/vary accepts, in the fixed order the CSV lists them.
inline const std::vector<SweepParameter>& sweepParameters() { return runParameters(); }
/// nullptr for an unknown name.
inline const SweepParameter* findSweepParameter(const std::string& name) { return findRunParameter(name); }

/// Planner names the sweep accepts (the run file's planner.type values).
const std::vector<std::string>& knownPlanners();

/// How each plan is replayed to measure execution success (paper Fig. 6b, transfer matrix).
struct ExecutionSpec {
  int trials = 0;                    ///< replays per engine; 0 = do not execute
  std::vector<std::string> engines;  ///< empty = the engine the plan was made in
  /// Perturbation std. dev. of x, y (m) and yaw (rad) of every uncertain object; < 0 = the
  /// scene's position_sigma / yaw_sigma (what the planner assumed).
  double sigma = -1.0;
};

/// One planning run of a sweep, fully determined: what the runner needs and the CSV records.
struct RunSpec {
  std::size_t index = 0;   ///< position in expansion order (stable for an unchanged file)
  std::string id;          ///< stable identity, e.g. "bias/scenario1/ode/krrt/bias=0.25/seed=3"
  std::string experiment;  ///< experiment name
  std::string runFile;     ///< absolute path of the run file
  std::string runName;     ///< run file stem, e.g. "scenario1"
  std::string engine;      ///< plan engine
  std::string planner;
  std::uint64_t seed = 1;
  double timeLimit = 0.0;  ///< s; 0 = the run file's planner.max_time
  /// Parameter overrides (set, then vary), in sweepParameters() order, each at most once.
  std::vector<std::pair<std::string, double>> parameters;
  /// Names of the parameters this run's experiment varies (a subset of `parameters`).
  std::vector<std::string> varied;
  ExecutionSpec execution;

  /// Value of an override, or `fallback` when the run does not override it.
  double parameter(const std::string& name, double fallback) const;
};

struct ExperimentSpec {
  std::string name;
  int line = 0;
  std::vector<std::string> runFiles;  ///< absolute
  std::vector<std::string> engines;
  std::vector<std::string> planners;
  std::vector<std::uint64_t> seeds;
  double timeLimit = 0.0;
  std::vector<std::pair<std::string, double>> set;
  std::vector<std::pair<std::string, std::vector<double>>> vary;  ///< file order
  /// Line of the `set` or `vary` key that gives each parameter its value here (0 if none).
  std::map<std::string, int> parameterLines;
  ExecutionSpec execution;
};

struct SweepSpec {
  std::string name;
  std::string description;  ///< optional; printed under the title of summary.md
  std::string sourcePath;   ///< absolute path of the sweep file; empty if built inline
  std::vector<ExperimentSpec> experiments;

  /// All runs, seed-major: every experiment's first seed, then every second seed, ... so a sweep
  /// cut short (or a --shard of it) still covers every configuration with fewer seeds.
  /// Throws Error if two runs get the same id.
  std::vector<RunSpec> expand() const;
  /// How many runs expand() gives (a double: a product of vary lists may exceed any integer).
  double runCount() const;
  /// Every engine any run executes in (plan engines when execution.engines is empty), sorted.
  std::vector<std::string> executionEngines() const;
};

/// Loads and validates a sweep file. Run files are checked to exist, not loaded. Engine names
/// (plan and execution) are checked against `knownEngines` unless it is empty.
/// Throws Error with every problem found.
SweepSpec loadSweep(const std::string& path, const std::vector<std::string>& knownEngines = {});
/// The same from YAML text; `sourceName` is used in diagnostics and to resolve relative paths
/// (its directory; the current directory when it has none).
SweepSpec parseSweep(const std::string& yaml, const std::string& sourceName,
                     const std::vector<std::string>& knownEngines = {});

/// `--shard i/N`: which slice of the runs this process does (0 <= index < count).
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
  /// Parses "i/N"; throws Error for anything else (N = 0, i >= N, garbage).
  static Shard parse(const std::string& text);
  /// Runs whose expansion index is congruent to `index` modulo `count` (round-robin, so every
  /// shard gets a mix of parameter values and seeds). The shards of one sweep partition it.
  std::vector<RunSpec> select(const std::vector<RunSpec>& runs) const;
  bool isWhole() const { return count == 1; }
};

/// Shortest text that reads back to the same double ("0.25", "1", "1e-05"): used in ids and CSVs.
std::string formatNumber(double value);

}  // namespace kpmp::bench
