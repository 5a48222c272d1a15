#include "bench/results.h"

#include "core/input_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <type_traits>
#include <sstream>

namespace kpmp::bench {

namespace fs = std::filesystem;

double RunResult::executionSuccessRate() const {
  int trials = 0, successes = 0;
  for (const auto& [engine, t] : execution) {
    trials += t.trials;
    successes += t.headlineSuccesses();
  }
  return trials > 0 ? static_cast<double>(successes) / trials : -1.0;
}

namespace {

// Columns before the parameters, the parameters (sweepParameters() order), the measurements,
// then per execution engine two columns, then the trailer.
const std::vector<std::string> kLead = {"id",     "index",   "experiment", "run",       "scene",
                                        "engine", "planner", "seed",       "time_limit"};
const std::vector<std::string> kMeasures = {
    "status",           "solved",          "planning_time",
    "iterations",       "tree_size",       "propagations",
    "engine_steps",     "validity_checks", "rejected_by_confidence",
    "rejected_plans",
    "engine_step_time", "restore_time",    "validity_time",
    "cpu_time",         "goal_distance",   "plan_controls",
    "plan_duration"};
const std::vector<std::string> kTrail = {"inputs_hash", "wall_time", "error"};

std::string oneLine(std::string text) {
  for (auto& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

std::string quote(const std::string& field) {
  if (field.find_first_of(",\"") == std::string::npos) return field;
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

// Splits one CSV record (RFC 4180 quoting, no embedded newlines). False on an unterminated quote.
bool splitCsv(const std::string& line, std::vector<std::string>& fields) {
  fields.clear();
  std::string cur;
  bool inQuotes = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (inQuotes) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          inQuotes = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      inQuotes = true;
    } else if (c == ',') {
      fields.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  fields.push_back(cur);
  return !inQuotes;
}

std::string u64(std::uint64_t v) { return std::to_string(v); }

template <typename T>
bool parseNumber(const std::string& s, T& out) {
  if (s.empty()) return false;
  auto res = std::from_chars(s.data(), s.data() + s.size(), out);
  if (res.ec != std::errc() || res.ptr != s.data() + s.size()) return false;
  // The writer only writes finite values: "nan" or "inf" is a hand edit, and would poison every
  // median and rate built from the column.
  if constexpr (std::is_floating_point_v<T>) return std::isfinite(out);
  return true;
}

constexpr const char* kUtf8Bom = "\xEF\xBB\xBF";

std::string readAll(const std::string& path) {
  // A FIFO would block the read and /dev/zero never ends it.
  if (const std::string problem = inputFileProblem(path); !problem.empty())
    throw Error(Diagnostic{path, 0, 0, "", "results CSV " + problem});
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(Diagnostic{path, 0, 0, "", "cannot open results CSV"});
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// exec_<engine>_trials | _successes | _failures | _task_successes | _task_failures; the suffix
// is matched from the end (the longer task suffixes first), so an engine name may itself
// contain '_'.
struct ExecutionColumn {
  enum Field { Trials, Successes, Failures, TaskSuccesses, TaskFailures } field;
  std::string engine;
};

std::optional<ExecutionColumn> executionColumn(const std::string& col) {
  if (col.rfind("exec_", 0) != 0) return std::nullopt;
  const std::pair<const char*, ExecutionColumn::Field> suffixes[] = {
      {"_task_successes", ExecutionColumn::TaskSuccesses},
      {"_task_failures", ExecutionColumn::TaskFailures},
      {"_trials", ExecutionColumn::Trials},
      {"_successes", ExecutionColumn::Successes},
      {"_failures", ExecutionColumn::Failures}};
  for (const auto& [suffix, field] : suffixes) {
    const std::size_t n = std::strlen(suffix);
    if (col.size() > 5 + n && col.compare(col.size() - n, n, suffix) == 0)
      return ExecutionColumn{field, col.substr(5, col.size() - 5 - n)};
  }
  return std::nullopt;
}

namespace {
/// `header` without the task judge's columns: a sweep begun before them (and resumed after) has
/// files with and without them, and its rows still belong together.
std::vector<std::string> withoutTaskColumns(const std::vector<std::string>& header) {
  std::vector<std::string> out;
  for (const auto& col : header) {
    const auto ec = executionColumn(col);
    if (!ec || (ec->field != ExecutionColumn::TaskSuccesses && ec->field != ExecutionColumn::TaskFailures))
      out.push_back(col);
  }
  return out;
}

/// `header` without inputs_hash (session 14): rows before it and after it belong together.
std::vector<std::string> withoutInputsHash(std::vector<std::string> header) {
  header.erase(std::remove(header.begin(), header.end(), "inputs_hash"), header.end());
  return header;
}

/// `header` without the columns of parameters that came later (SweepParameter::before) and
/// that `existing` lacks: a sweep begun before them goes on in its own columns.
std::vector<std::string> withoutLaterParameters(std::vector<std::string> header,
                                                const std::vector<std::string>& existing) {
  for (const auto& p : sweepParameters())
    if (p.later() && std::find(existing.begin(), existing.end(), p.name) == existing.end())
      header.erase(std::remove(header.begin(), header.end(), p.name), header.end());
  return header;
}

/// The columns every kpmp version since the task columns wrote, for comparing headers.
std::vector<std::string> lasting(const std::vector<std::string>& header) {
  return withoutLaterParameters(withoutInputsHash(withoutTaskColumns(header)), {});
}
}  // namespace

std::string formatFailures(const std::map<std::string, int>& failures) {
  std::string v;
  for (const auto& [reason, count] : failures) {
    if (count <= 0) continue;
    if (!v.empty()) v += ';';
    v += reason + ':' + std::to_string(count);
  }
  return v;
}

bool parseFailures(const std::string& text, std::map<std::string, int>& out) {
  std::size_t begin = 0;
  while (begin <= text.size()) {
    const std::size_t end = std::min(text.find(';', begin), text.size());
    const std::string item = text.substr(begin, end - begin);
    const std::size_t colon = item.rfind(':');
    if (colon == std::string::npos || colon == 0) return false;
    int count = 0;
    if (!parseNumber(item.substr(colon + 1), count) || count < 0) return false;
    // Reasons are validity names (lower case and '_'), each once.
    const std::string reason = item.substr(0, colon);
    if (reason.find_first_not_of("abcdefghijklmnopqrstuvwxyz_") != std::string::npos) return false;
    if (!out.emplace(reason, count).second) return false;
    begin = end + 1;
  }
  return true;
}
}  // namespace

std::vector<std::string> csvHeader(const std::vector<std::string>& executionEngines) {
  std::vector<std::string> h = kLead;
  for (const auto& p : sweepParameters()) h.push_back(p.name);
  h.insert(h.end(), kMeasures.begin(), kMeasures.end());
  for (const auto& e : executionEngines) {
    // exec_<e>_task_successes would read back as engine <e>'s task column and lose a "<e>_task"'s.
    if (e.size() >= 5 && e.compare(e.size() - 5, 5, "_task") == 0)
      throw Error("an execution engine name may not end in '_task' (results CSV columns): " + e);
    h.push_back("exec_" + e + "_trials");
    h.push_back("exec_" + e + "_successes");
    h.push_back("exec_" + e + "_failures");
    h.push_back("exec_" + e + "_task_successes");
    h.push_back("exec_" + e + "_task_failures");
  }
  h.insert(h.end(), kTrail.begin(), kTrail.end());
  return h;
}

std::string formatCsvRow(const RunResult& r, const std::vector<std::string>& header) {
  std::string line;
  bool first = true;
  for (const auto& col : header) {
    std::string v;
    if (col == "id")
      v = r.id;
    else if (col == "index")
      v = u64(r.index);
    else if (col == "experiment")
      v = r.experiment;
    else if (col == "run")
      v = r.run;
    else if (col == "scene")
      v = r.scene;
    else if (col == "engine")
      v = r.engine;
    else if (col == "planner")
      v = r.planner;
    else if (col == "seed")
      v = u64(r.seed);
    else if (col == "time_limit")
      v = formatNumber(r.timeLimit);
    else if (col == "status")
      v = r.status;
    else if (col == "solved")
      v = r.solved ? "1" : "0";
    else if (col == "planning_time")
      v = formatNumber(r.planningTime);
    else if (col == "iterations")
      v = u64(r.iterations);
    else if (col == "tree_size")
      v = u64(r.treeSize);
    else if (col == "propagations")
      v = u64(r.propagations);
    else if (col == "engine_steps")
      v = u64(r.engineSteps);
    else if (col == "engine_step_time")
      v = formatNumber(r.engineStepTime);
    else if (col == "validity_checks")
      v = u64(r.validityChecks);
    else if (col == "rejected_by_confidence")
      v = u64(r.rejectedByConfidence);
    else if (col == "rejected_plans")
      v = u64(r.rejectedPlans);
    else if (col == "restore_time")
      v = formatNumber(r.restoreTime);
    else if (col == "validity_time")
      v = formatNumber(r.validityTime);
    else if (col == "cpu_time")
      v = formatNumber(r.cpuTime);
    else if (col == "goal_distance")
      v = formatNumber(r.goalDistance);
    else if (col == "plan_controls")
      v = u64(r.planControls);
    else if (col == "plan_duration")
      v = formatNumber(r.planDuration);
    else if (col == "inputs_hash")
      v = r.inputsHash;
    else if (col == "wall_time")
      v = formatNumber(r.wallTime);
    else if (col == "error")
      v = oneLine(r.error);
    else if (findSweepParameter(col)) {
      auto it = r.parameters.find(col);
      if (it != r.parameters.end()) v = formatNumber(it->second);
    } else if (const auto ec = executionColumn(col)) {
      auto it = r.execution.find(ec->engine);
      if (it != r.execution.end()) {
        const ExecutionTally& t = it->second;
        switch (ec->field) {
          case ExecutionColumn::Trials: v = std::to_string(t.trials); break;
          case ExecutionColumn::Successes: v = std::to_string(t.successes); break;
          case ExecutionColumn::Failures: v = formatFailures(t.failures); break;
          case ExecutionColumn::TaskSuccesses: v = t.taskSuccesses >= 0 ? std::to_string(t.taskSuccesses) : ""; break;
          case ExecutionColumn::TaskFailures: v = formatFailures(t.taskFailures); break;
        }
      }
    }
    if (!first) line += ',';
    first = false;
    line += quote(oneLine(v));  // a row is one line whatever a text field holds
  }
  return line;
}

CsvContents readResultsCsv(const std::vector<std::string>& paths) {
  CsvContents out;
  for (const auto& path : paths) {
    const std::string text = readAll(path);
    // A spreadsheet that saved the file may have put a UTF-8 byte-order mark before the header.
    std::size_t pos = text.compare(0, 3, kUtf8Bom) == 0 ? 3 : 0;
    int lineNo = 0;
    std::vector<std::string> header;
    out.tornTail = false;
    while (pos < text.size()) {
      const auto nl = text.find('\n', pos);
      if (nl == std::string::npos) {
        // A line without its newline was cut by a crash mid-write: not a finished run.
        out.tornTail = true;
        break;
      }
      std::string line = text.substr(pos, nl - pos);
      pos = nl + 1;
      ++lineNo;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.empty()) continue;
      std::vector<std::string> f;
      if (!splitCsv(line, f))
        throw Error(Diagnostic{path, lineNo, 0, "", "unterminated quoted field"});
      // A header starts each file; files concatenated by hand repeat it, with or without the
      // task columns (shards resumed across the change), and the rows after it follow it.
      if (header.empty() || (f != header && !f.empty() && f.front() == "id")) {
        header = f;
        if (out.header.empty())
          out.header = header;
        else if (lasting(header) != lasting(out.header))
          throw Error(
              Diagnostic{path, lineNo, 0, "",
                         "header differs from " + paths.front() + " (results of another sweep?)"});
        if (header.empty() || header.front() != "id")
          throw Error(Diagnostic{path, lineNo, 0, "",
                                 "not a kpmp results CSV (first column must be 'id')"});
        // Every column must be one kpmp writes, once; the ones every kpmp version has written
        // must be there (a renamed or dropped column would report zeros without a word).
        std::set<std::string> seenColumns;
        for (std::size_t i = 0; i < header.size(); ++i) {
          const std::string& col = header[i];
          const bool known = std::find(kLead.begin(), kLead.end(), col) != kLead.end() ||
                             std::find(kMeasures.begin(), kMeasures.end(), col) != kMeasures.end() ||
                             std::find(kTrail.begin(), kTrail.end(), col) != kTrail.end() ||
                             findSweepParameter(col) || executionColumn(col);
          if (!known)
            throw Error(Diagnostic{path, lineNo, static_cast<int>(i + 1), col, "is not a column kpmp writes"});
          if (!seenColumns.insert(col).second)
            throw Error(Diagnostic{path, lineNo, static_cast<int>(i + 1), col, "appears twice in the header"});
        }
        for (const auto* group : {&kLead, &kMeasures, &kTrail})
          for (const std::string& col : *group)
            if (col != "rejected_plans" && col != "inputs_hash" && !seenColumns.count(col))  // these came later
              throw Error(Diagnostic{path, lineNo, 0, col, "column missing from the header"});
        // Per execution engine: its trials and successes (failures came later), and the task
        // judge's two columns or none of them.
        std::map<std::string, std::set<int>> engineColumns;
        for (const std::string& col : header)
          if (const auto ec = executionColumn(col)) engineColumns[ec->engine].insert(ec->field);
        for (const auto& [engine, fields] : engineColumns) {
          const std::string trials = "exec_" + engine + "_trials";
          if (engine.empty() || (engine.size() >= 5 && engine.compare(engine.size() - 5, 5, "_task") == 0))
            throw Error(Diagnostic{path, lineNo, 0, trials, "names no execution engine kpmp writes"});
          for (const auto& [field, suffix] :
               {std::pair{ExecutionColumn::Trials, "_trials"}, {ExecutionColumn::Successes, "_successes"}})
            if (!fields.count(field))
              throw Error(Diagnostic{path, lineNo, 0, "exec_" + engine + suffix, "column missing from the header"});
          if (fields.count(ExecutionColumn::TaskSuccesses) != fields.count(ExecutionColumn::TaskFailures))
            throw Error(Diagnostic{path, lineNo, 0,
                                   "exec_" + engine +
                                       (fields.count(ExecutionColumn::TaskSuccesses) ? "_task_failures" : "_task_successes"),
                                   "column missing from the header (the task judge's columns come as a pair)"});
        }
        continue;
      }
      if (f == header) continue;  // concatenated shard files repeat the header
      if (f.size() != header.size())
        throw Error(Diagnostic{path, lineNo, 0, "",
                               "expected " + std::to_string(header.size()) + " fields, found " +
                                   std::to_string(f.size())});
      RunResult r;
      std::map<std::string, ExecutionTally> exec;
      for (std::size_t i = 0; i < header.size(); ++i) {
        const auto& col = header[i];
        const auto& v = f[i];
        bool ok = true;
        // Counts are whole numbers and times, distances and limits are never negative.
        const char* expected = "a finite number >= 0 (a whole number for a count)";
        auto bad = [&](const std::string& what) {
          throw Error(Diagnostic{path, lineNo, static_cast<int>(i + 1), col,
                                 "expected " + what + ", got '" + v + "'"});
        };
        if (col == "id")
          r.id = v;
        else if (col == "index")
          ok = parseNumber(v, r.index);
        else if (col == "experiment")
          r.experiment = v;
        else if (col == "run")
          r.run = v;
        else if (col == "scene")
          r.scene = v;
        else if (col == "engine")
          r.engine = v;
        else if (col == "planner")
          r.planner = v;
        else if (col == "seed")
          ok = parseNumber(v, r.seed);
        else if (col == "time_limit")
          ok = parseNumber(v, r.timeLimit) && r.timeLimit >= 0.0;
        else if (col == "status")
          r.status = v;
        else if (col == "solved") {
          if (v != "0" && v != "1") bad("0 or 1");
          r.solved = v == "1";
        } else if (col == "planning_time")
          ok = parseNumber(v, r.planningTime) && r.planningTime >= 0.0;
        else if (col == "iterations")
          ok = parseNumber(v, r.iterations);
        else if (col == "tree_size")
          ok = parseNumber(v, r.treeSize);
        else if (col == "propagations")
          ok = parseNumber(v, r.propagations);
        else if (col == "engine_steps")
          ok = parseNumber(v, r.engineSteps);
        else if (col == "engine_step_time")
          ok = parseNumber(v, r.engineStepTime) && r.engineStepTime >= 0.0;
        else if (col == "validity_checks")
          ok = parseNumber(v, r.validityChecks);
        else if (col == "rejected_by_confidence")
          ok = parseNumber(v, r.rejectedByConfidence);
        else if (col == "rejected_plans")
          ok = parseNumber(v, r.rejectedPlans);
        else if (col == "restore_time")
          ok = parseNumber(v, r.restoreTime) && r.restoreTime >= 0.0;
        else if (col == "validity_time")
          ok = parseNumber(v, r.validityTime) && r.validityTime >= 0.0;
        else if (col == "cpu_time")
          ok = parseNumber(v, r.cpuTime) && r.cpuTime >= 0.0;
        else if (col == "goal_distance")
          ok = parseNumber(v, r.goalDistance) && r.goalDistance >= 0.0;
        else if (col == "plan_controls")
          ok = parseNumber(v, r.planControls);
        else if (col == "plan_duration")
          ok = parseNumber(v, r.planDuration) && r.planDuration >= 0.0;
        else if (col == "inputs_hash") {
          // 16 hex digits as written (FNV-1a), or empty: --resume compares it as text.
          r.inputsHash = v;
          expected = "16 hexadecimal digits or nothing";
          ok = v.empty() || (v.size() == 16 && v.find_first_not_of("0123456789abcdef") == std::string::npos);
        } else if (col == "wall_time")
          ok = parseNumber(v, r.wallTime) && r.wallTime >= 0.0;
        else if (col == "error")
          r.error = v;
        else if (findSweepParameter(col)) {
          expected = "a finite number";
          if (!v.empty()) {
            double x = 0;
            ok = parseNumber(v, x);
            r.parameters[col] = x;
          }
        } else if (const auto ec = executionColumn(col); ec && !v.empty()) {
          ExecutionTally& t = exec[ec->engine];
          switch (ec->field) {
            case ExecutionColumn::Failures:
            case ExecutionColumn::TaskFailures:
              if (!parseFailures(v, ec->field == ExecutionColumn::Failures ? t.failures : t.taskFailures))
                bad("reason:count pairs joined by ';', each reason once");
              break;
            case ExecutionColumn::Trials: ok = parseNumber(v, t.trials); break;
            case ExecutionColumn::Successes: ok = parseNumber(v, t.successes); break;
            case ExecutionColumn::TaskSuccesses:
              // -1 is the reader's "not recorded": the writer writes nothing then.
              ok = parseNumber(v, t.taskSuccesses) && t.taskSuccesses >= 0;
              break;
          }
        }
        if (!ok) bad(expected);
      }
      // Counts the writer could not have written would give rates outside [0, 1].
      for (const auto& [engine, t] : exec) {
        auto check = [&](int successes, const std::map<std::string, int>& failures, const char* judge,
                         const char* column) {
          int failed = 0;
          for (const auto& [reason, n] : failures) failed += n;
          if (t.trials < 0 || successes < 0 || successes > t.trials || failed > t.trials - successes)
            throw Error(Diagnostic{path, lineNo, 0, "exec_" + engine + column,
                                   std::string("execution counts do not add up") + judge + ": " +
                                       std::to_string(successes) + " successes and " + std::to_string(failed) +
                                       " failures of " + std::to_string(t.trials) + " trials"});
        };
        check(t.successes, t.failures, "", "_trials");
        if (t.taskSuccesses >= 0) check(t.taskSuccesses, t.taskFailures, " (task judge)", "_task_successes");
        if (t.taskSuccesses < 0 && !t.taskFailures.empty())
          throw Error(Diagnostic{path, lineNo, 0, "exec_" + engine + "_task_successes",
                                 "is empty but exec_" + engine + "_task_failures lists failures"});
        // Every rule includes the task's: a trial that kept them all did the task.
        if (t.taskSuccesses >= 0 && t.taskSuccesses < t.successes)
          throw Error(Diagnostic{path, lineNo, 0, "exec_" + engine + "_task_successes",
                                 "fewer task successes (" + std::to_string(t.taskSuccesses) +
                                     ") than successes by every rule (" + std::to_string(t.successes) + ")"});
      }
      r.execution = std::move(exec);
      if (r.id.empty()) throw Error(Diagnostic{path, lineNo, 1, "id", "empty run id"});
      // The tables count runs by status, and resume skips every row as done: an unknown status
      // would be a column of its own, and "solved" with another status a run counted twice.
      static const std::set<std::string> kStatuses = {"exact", "approximate", "timeout", "error", "crash"};
      if (!kStatuses.count(r.status))
        throw Error(Diagnostic{path, lineNo, 0, "status",
                               "expected exact, approximate, timeout, error or crash, got '" + r.status + "'"});
      if (r.solved != (r.status == "exact"))
        throw Error(Diagnostic{path, lineNo, 0, "solved",
                               std::string("is ") + (r.solved ? "1" : "0") + " but status is '" + r.status +
                                   "' (solved is 1 exactly when status is exact)"});
      // Written before a parameter existed: the run behaved as its value from before.
      for (const auto& p : sweepParameters())
        if (p.later() && std::find(header.begin(), header.end(), p.name) == header.end())
          r.parameters[p.name] = p.before;
      out.rows.push_back(std::move(r));
      out.origins.push_back(CsvRowOrigin{path, lineNo, line});
    }
    // kpmp writes the header when it creates the file: one without it is not a results CSV.
    if (header.empty() && !out.tornTail)
      throw Error(Diagnostic{path, 0, 0, "", "is empty: not a kpmp results CSV (a sweep writes its header line first)"});
  }
  return out;
}

std::set<std::string> finishedIds(const std::vector<RunResult>& rows) {
  std::set<std::string> ids;
  for (const auto& r : rows) ids.insert(r.id);
  return ids;
}

namespace {
[[noreturn]] void sysError(const std::string& path, const std::string& what) {
  throw Error(Diagnostic{path, 0, 0, "", what + ": " + std::strerror(errno)});
}

void writeAll(int fd, const std::string& data, const std::string& path) {
  std::size_t done = 0;
  while (done < data.size()) {
    const ssize_t n = ::write(fd, data.data() + done, data.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      sysError(path, "write failed");
    }
    done += static_cast<std::size_t>(n);
  }
}

std::string joinHeader(const std::vector<std::string>& header) {
  std::string line;
  for (std::size_t i = 0; i < header.size(); ++i) line += (i ? "," : "") + quote(header[i]);
  return line;
}
}  // namespace

bool judgeByRulesIfMixed(std::vector<RunResult>& rows) {
  bool task = false, rulesOnly = false;
  for (const auto& r : rows)
    for (const auto& [engine, t] : r.execution)
      if (t.trials > 0) (t.taskSuccesses >= 0 ? task : rulesOnly) = true;
  if (!task || !rulesOnly) return false;
  for (auto& r : rows)
    for (auto& [engine, t] : r.execution) {
      t.taskSuccesses = -1;
      t.taskFailures.clear();
    }
  return true;
}

CsvAppender::CsvAppender(const std::string& path, std::vector<std::string> header)
    : path_(path), header_(std::move(header)) {
  std::error_code ec;
  // A FIFO or a device in the results' place is refused, not appended to.
  if (fs::exists(path, ec))
    if (const std::string problem = inputFileProblem(path); !problem.empty())
      throw Error(Diagnostic{path, 0, 0, "", "results CSV " + problem});
  const bool exists = fs::exists(path, ec) && fs::file_size(path, ec) > 0;
  if (exists) {
    const std::string text = readAll(path);
    const auto lastNl = text.rfind('\n');
    // Cut a torn last row so the next append starts on its own line.
    const std::size_t keep = lastNl == std::string::npos ? 0 : lastNl + 1;
    if (keep < text.size()) {
      if (::truncate(path.c_str(), static_cast<off_t>(keep)) != 0)
        sysError(path, "cannot truncate torn row");
    }
    if (keep > 0) {
      std::vector<std::string> first;
      const std::size_t from = text.compare(0, 3, kUtf8Bom) == 0 ? 3 : 0;
      splitCsv(text.substr(from, text.find('\n') - from), first);
      if (!first.empty() && !first.back().empty() && first.back().back() == '\r')
        first.back().pop_back();
      // A sweep begun before the task columns, inputs_hash or a later parameter goes on in its
      // own columns.
      const std::vector<std::string> trimmed = withoutLaterParameters(header_, first);
      for (const auto& older : {trimmed, withoutTaskColumns(trimmed), withoutInputsHash(trimmed),
                                withoutInputsHash(withoutTaskColumns(trimmed))})
        if (first == older) header_ = older;
      if (first != header_)
        throw Error(Diagnostic{path, 1, 0, "",
                               "existing results CSV has a different header (another sweep's "
                               "results?); use another --out directory"});
    }
  }
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd_ < 0) sysError(path, "cannot open for appending");
  if (::lseek(fd_, 0, SEEK_END) == 0) {
    writeAll(fd_, joinHeader(header_) + "\n", path_);
    if (::fsync(fd_) != 0) sysError(path_, "fsync failed");
  }
}

CsvAppender::~CsvAppender() {
  if (fd_ >= 0) ::close(fd_);
}

void CsvAppender::append(const RunResult& result) {
  writeAll(fd_, formatCsvRow(result, header_) + "\n", path_);
  if (::fsync(fd_) != 0) sysError(path_, "fsync failed");
}

}  // namespace kpmp::bench
