// One row per finished run, and the CSV that holds them. The CSV is the sweep's source of truth:
// rows are appended (one write + fsync each) as runs finish, so an interrupted sweep loses at most
// the run in flight; --resume reads it back and skips what is done; OMPL logs, the SQLite database,
// plots and summary.md are all regenerated from it. Shards' CSVs merge by concatenation (a
// repeated header line is skipped by the reader).
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "bench/sweep.h"
#include "core/output_file.h"

namespace kpmp::bench {

/// Execution outcome of one plan in one engine.
/// One engine's executions of a run's plan, judged both ways (ExecutionOptions::judge).
struct ExecutionTally {
  int trials = 0;
  /// Judged by every planning rule (the only judge of results recorded before the task judge).
  int successes = 0;
  /// Why the other trials failed: Validity name (goal_not_reached included) -> count.
  std::map<std::string, int> failures;
  /// Judged by the task's failures alone; -1 when not recorded (older results).
  int taskSuccesses = -1;
  std::map<std::string, int> taskFailures;
  /// The task's verdict where recorded, else every rule's (what summaries and plots report).
  int headlineSuccesses() const { return taskSuccesses >= 0 ? taskSuccesses : successes; }
};

/// Outcome of one run, as recorded. Times in seconds. Counters are 0 when the planner did not
/// report them.
struct RunResult {
  std::string id;
  std::size_t index = 0;  ///< expansion index in the sweep that produced it
  std::string experiment;
  std::string run;     ///< run file stem
  std::string scene;   ///< scene name from the scene file (empty if the run never loaded)
  std::string engine;  ///< plan engine
  std::string planner;
  std::uint64_t seed = 0;
  double timeLimit = 0.0;
  /// Effective value of every sweepParameters() entry (after the run file and overrides).
  std::map<std::string, double> parameters;

  /// "exact" | "approximate" | "timeout" | "error" (bad input, exception) | "crash" (the worker
  /// process died).
  std::string status;
  bool solved = false;  ///< exact solution: the goal region was reached
  double planningTime = 0.0;
  std::uint64_t iterations = 0;
  std::uint64_t treeSize = 0;      ///< nodes in the tree
  std::uint64_t propagations = 0;  ///< control propagations (each a run of engine steps)
  std::uint64_t engineSteps = 0;
  std::uint64_t validityChecks = 0;        ///< per-step validity checks
  std::uint64_t rejectedByConfidence = 0;  ///< KRRT: controls with c <= R_threshold
  std::uint64_t rejectedPlans = 0;         ///< KRRT: goal-reaching paths rejected (validation, path confidence)
  double engineStepTime = 0.0;             ///< s inside IPhysicsWorld::step(), summed over threads
  double restoreTime = 0.0;                ///< s inside setState, summed over threads
  double validityTime = 0.0;               ///< s inside the validity checker, summed over threads
  double cpuTime = 0.0;                    ///< s of busy worker time, summed over threads
  double goalDistance = 0.0;               ///< m + w*rad, best tree node to the goal pose
  std::uint64_t planControls = 0;          ///< controls in the plan
  double planDuration = 0.0;               ///< s of simulated motion in the plan
  /// Per execution engine; engines a run did not execute in are absent.
  std::map<std::string, ExecutionTally> execution;
  /// FNV-1a over the run file and every file it reads (scene, URDF, knowledge files), 16 hex
  /// digits; empty when the run did not load, or in rows written before it was recorded.
  /// --resume compares it: an edit a parameter column does not show is still an edit.
  std::string inputsHash;
  double wallTime = 0.0;  ///< s for the whole run, loading and execution included
  std::string error;      ///< one line; empty unless status is error or crash

  /// Fraction of successful executions over every engine (the task's verdict where recorded,
  /// else every rule's), or -1 when nothing was executed.
  double executionSuccessRate() const;
};

/// The CSV column names for a sweep whose runs execute in `executionEngines` (sorted), in order.
/// Per execution engine E: exec_E_trials, exec_E_successes and exec_E_failures (judged by every
/// planning rule), exec_E_task_successes and exec_E_task_failures (by the task's failures); the
/// failure counts as "reason:count" joined by ';' in reason order (empty when every trial
/// succeeded). Files without the task columns (written before them) are still read.
std::vector<std::string> csvHeader(const std::vector<std::string>& executionEngines);

/// One CSV line (no newline) for `result` under `header`. Newlines in text become spaces.
std::string formatCsvRow(const RunResult& result, const std::vector<std::string>& header);

/// Rows of one or more CSV files. A last line without a newline (a row torn by a crash) is ignored;
/// so is a repeated header line, and a header line with or without the task columns switches the
/// columns of the rows after it. Throws Error naming file:line for a complete line that does not
/// parse (wrong field count, bad number) or a header that differs from the first file's in more
/// than the task columns.
struct CsvRowOrigin {
  std::string path;
  int line = 0;      ///< 1-based, the header being line 1
  std::string text;  ///< the line as read (no newline): repeated rows are told apart by it
};
struct CsvContents {
  std::vector<std::string> header;
  std::vector<RunResult> rows;
  std::vector<CsvRowOrigin> origins;  ///< where each of `rows` was read, index for index
  bool tornTail = false;  ///< the (last) file ended in a partial row
};
CsvContents readResultsCsv(const std::vector<std::string>& paths);

/// Rows judged both ways next to rows judged by every rule alone (a sweep resumed across the
/// task columns) cannot share one table: then every row's task verdict is dropped, so reports
/// judge them all by every rule. Returns whether it did.
bool judgeByRulesIfMixed(std::vector<RunResult>& rows);

/// Appends rows to a results CSV, durably. Not thread-safe: one writer (the sweep's parent
/// process) per file.
class CsvAppender {
 public:
  /// Opens `path` for appending; writes the header if the file is new or empty. With an existing
  /// file, its header must equal `header`, or `header` without the task columns (a sweep begun
  /// before them goes on in its own columns); else Error: results of a different sweep. A torn
  /// last line is cut off first so the next row starts on a line of its own.
  CsvAppender(const std::string& path, std::vector<std::string> header);
  ~CsvAppender();
  CsvAppender(const CsvAppender&) = delete;
  CsvAppender& operator=(const CsvAppender&) = delete;

  /// One write() of the whole line, then fsync(), so a row is either absent or complete.
  void append(const RunResult& result);
  const std::string& path() const { return path_; }
  /// The columns rows are written in (the existing file's, on resume).
  const std::vector<std::string>& header() const { return header_; }

 private:
  std::string path_;
  std::vector<std::string> header_;
  int fd_ = -1;
};

/// Ids of rows in `rows`, for --resume.
std::set<std::string> finishedIds(const std::vector<RunResult>& rows);

}  // namespace kpmp::bench
