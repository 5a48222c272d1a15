#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <functional>

#include <fstream>

#include <sstream>

#include "bench/results.h"
#include "bench/sweep.h"
#include "tests/bench/bench_test_util.h"

using namespace kpmp;
using namespace kpmp::bench;
using kpmp::bench::test::readText;
using kpmp::bench::test::TempDir;
using kpmp::bench::test::writeText;

namespace {

RunResult sampleResult(std::size_t index, const std::string& id) {
  RunResult r;
  r.id = id;
  r.index = index;
  r.experiment = "bias";
  r.run = "scenario1";
  r.scene = "scenario1";
  r.engine = "ode";
  r.planner = "krrt";
  r.seed = 3 + index;
  r.timeLimit = 60;
  r.parameters = {{"bias", 0.25}, {"robustness_threshold", 0.6}, {"threads", 1}};
  r.status = "exact";
  r.solved = true;
  r.planningTime = 1.5 + static_cast<double>(index);
  r.iterations = 120;
  r.treeSize = 80;
  r.propagations = 1234;
  r.engineSteps = 45678;
  r.validityChecks = 45000;
  r.rejectedByConfidence = 7;
  r.rejectedPlans = 2;
  r.engineStepTime = 1.25;
  r.restoreTime = 0.01;
  r.validityTime = 0.05;
  r.cpuTime = 1.4;
  r.goalDistance = 0.0;
  r.planControls = 9;
  r.planDuration = 2.125;
  r.execution = {{"ode", {20, 17, {{"robot_hit_target", 2}, {"goal_not_reached", 1}}, 18, {{"robot_hit_target", 2}}}},
                 {"bullet", {20, 11, {{"contact_too_fast", 9}}, 20, {}}}};
  r.wallTime = 2.0;
  r.error = "";
  return r;
}

const std::vector<std::string> kEngines = {"bullet", "ode"};

}  // namespace

TEST_CASE("a CSV row reads back to the same result", "[bench][csv]") {
  TempDir dir;
  const auto path = dir.file("results.csv");
  auto r = sampleResult(0, "bias/scenario1/ode/krrt/bias=0.25/seed=3");
  r.error = "needs \"quotes\", commas,\nand a newline";
  {
    CsvAppender csv(path, csvHeader(kEngines));
    csv.append(r);
  }
  const auto back = readResultsCsv({path});
  CHECK_FALSE(back.tornTail);
  REQUIRE(back.rows.size() == 1);
  const auto& b = back.rows[0];
  CHECK(b.id == r.id);
  CHECK(b.seed == r.seed);
  CHECK(b.parameters.at("bias") == 0.25);
  CHECK(b.parameters.count("confidence_samples") == 0);
  CHECK(b.status == "exact");
  CHECK(b.solved);
  CHECK(b.planningTime == r.planningTime);
  CHECK(b.engineSteps == r.engineSteps);
  CHECK(b.rejectedByConfidence == 7);
  CHECK(b.rejectedPlans == 2);
  CHECK(b.planDuration == 2.125);
  CHECK(b.execution.at("ode").successes == 17);
  CHECK(b.execution.at("bullet").trials == 20);
  CHECK(b.execution.at("ode").failures == r.execution.at("ode").failures);
  CHECK(b.execution.at("bullet").failures == r.execution.at("bullet").failures);
  CHECK(b.execution.at("ode").taskSuccesses == 18);
  CHECK(b.execution.at("ode").taskFailures == r.execution.at("ode").taskFailures);
  CHECK(b.execution.at("bullet").taskSuccesses == 20);
  CHECK(b.execution.at("bullet").taskFailures.empty());
  CHECK(b.error == "needs \"quotes\", commas, and a newline");
  // The task's verdicts (18 + 20), not every rule's (17 + 11).
  CHECK(b.executionSuccessRate() == Approx(38.0 / 40.0));
}

TEST_CASE("execution failure reasons are one column per engine of reason:count pairs", "[bench][csv]") {
  const auto header = csvHeader(kEngines);
  const auto col = std::find(header.begin(), header.end(), "exec_ode_failures");
  REQUIRE(col != header.end());
  CHECK(*(col - 1) == "exec_ode_successes");
  const auto row = formatCsvRow(sampleResult(0, "x"), header);
  CHECK(row.find("goal_not_reached:1;robot_hit_target:2") != std::string::npos);
  CHECK(row.find("contact_too_fast:9") != std::string::npos);
  // A malformed list is an error naming the line and the column.
  TempDir dir;
  const auto path = dir.file("results.csv");
  {
    CsvAppender csv(path, header);
    csv.append(sampleResult(0, "x"));
  }
  std::string text = readText(path);
  const auto at = text.find("contact_too_fast:9");
  REQUIRE(at != std::string::npos);
  text.replace(at, 18, "contact_too_fast=9");
  writeText(path, text);
  try {
    readResultsCsv({path});
    FAIL("a malformed failure list was accepted");
  } catch (const Error& e) {
    CHECK(e.diagnostics().front().line == 2);
    CHECK(e.diagnostics().front().key == "exec_bullet_failures");
  }
}

namespace {
/// csvHeader(kEngines) without the columns `drop` names: an older kpmp's header.
std::vector<std::string> headerWithout(const std::function<bool(const std::string&)>& drop) {
  std::vector<std::string> out;
  for (const auto& col : csvHeader(kEngines))
    if (!drop(col)) out.push_back(col);
  return out;
}

/// Row "a" written by a kpmp whose header was `old`, row "b" appended by this one resuming.
void resumeAcross(const std::string& path, const std::vector<std::string>& old) {
  {
    CsvAppender csv(path, old);
    csv.append(sampleResult(0, "a"));
  }
  CsvAppender csv(path, csvHeader(kEngines));
  CHECK(csv.header() == old);  // it goes on in the file's own columns
  csv.append(sampleResult(1, "b"));
}
}  // namespace

TEST_CASE("a results CSV written before the task columns reads back and its sweep resumes in its own columns",
          "[bench][csv]") {
  TempDir dir;
  const auto path = dir.file("results.csv");
  const auto old = headerWithout([](const std::string& col) { return col.find("_task_") != std::string::npos; });
  REQUIRE(old.size() + 4 == csvHeader(kEngines).size());
  resumeAcross(path, old);
  const auto back = readResultsCsv({path});
  CHECK(back.header == old);
  REQUIRE(back.rows.size() == 2);
  for (const auto& row : back.rows) {
    CHECK(row.execution.at("ode").successes == 17);
    CHECK(row.execution.at("ode").taskSuccesses == -1);  // not recorded
  }
}

TEST_CASE("a results CSV written before a later parameter's column reads back with the value from before and resumes in its own columns",
          "[bench][csv]") {
  TempDir dir;
  const auto path = dir.file("results.csv");
  const auto old = headerWithout([](const std::string& col) { return col == "approach_clearance"; });
  REQUIRE(old.size() + 1 == csvHeader(kEngines).size());
  resumeAcross(path, old);
  const auto back = readResultsCsv({path});
  CHECK(back.header == old);
  REQUIRE(back.rows.size() == 2);
  const SweepParameter* p = findSweepParameter("approach_clearance");
  REQUIRE(p);
  REQUIRE(p->later());
  for (const auto& row : back.rows) CHECK(row.parameters.at("approach_clearance") == p->before);
  // A column every CSV has may not be missing.
  const auto broken = headerWithout([](const std::string& col) { return col == "bias"; });
  const auto other = dir.file("other.csv");
  { CsvAppender csv(other, broken); }
  CHECK_THROWS_AS(CsvAppender(other, csvHeader(kEngines)), Error);
}

TEST_CASE("resume reads finished ids and survives a torn last line", "[bench][csv]") {
  TempDir dir;
  const auto path = dir.file("results.csv");
  const auto header = csvHeader(kEngines);
  {
    CsvAppender csv(path, header);
    csv.append(sampleResult(0, "a"));
    csv.append(sampleResult(1, "b"));
  }
  // A crash in the middle of writing the third row leaves half a line.
  const std::string torn = formatCsvRow(sampleResult(2, "c"), header);
  {
    std::ofstream out(path, std::ios::app | std::ios::binary);
    out << torn.substr(0, torn.size() / 2);
  }
  auto contents = readResultsCsv({path});
  CHECK(contents.tornTail);
  CHECK(finishedIds(contents.rows) == std::set<std::string>{"a", "b"});

  // Reopening cuts the torn row so the next one starts on its own line.
  {
    CsvAppender csv(path, header);
    csv.append(sampleResult(2, "c"));
  }
  contents = readResultsCsv({path});
  CHECK_FALSE(contents.tornTail);
  REQUIRE(contents.rows.size() == 3);
  CHECK(contents.rows[2].id == "c");
  CHECK(contents.rows[2].planningTime == sampleResult(2, "c").planningTime);
}

TEST_CASE("a results CSV saved with a UTF-8 byte-order mark reads back and resumes", "[bench][csv]") {
  TempDir dir;
  const auto path = dir.file("results.csv");
  const auto header = csvHeader(kEngines);
  {
    CsvAppender csv(path, header);
    csv.append(sampleResult(0, "a"));
  }
  std::stringstream text;
  text << std::ifstream(path, std::ios::binary).rdbuf();
  std::ofstream(path, std::ios::binary | std::ios::trunc) << "\xEF\xBB\xBF" << text.str();
  CHECK(finishedIds(readResultsCsv({path}).rows) == std::set<std::string>{"a"});
  {
    CsvAppender csv(path, header);
    csv.append(sampleResult(1, "b"));
  }
  CHECK(finishedIds(readResultsCsv({path}).rows) == std::set<std::string>{"a", "b"});
}

TEST_CASE("a FIFO or a device in a results CSV's place is refused, not read or appended to", "[bench][csv]") {
  TempDir dir;
  const auto fifo = dir.file("results.csv");
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  // Reading a FIFO blocked; /dev/zero never ended and grew the reader without bound.
  for (const std::string& path : {fifo, std::string("/dev/zero")}) {
    INFO(path);
    try {
      readResultsCsv({path});
      FAIL("read");
    } catch (const Error& e) {
      CHECK_THAT(e.what(), Catch::Contains("not a regular file"));
    }
    CHECK_THROWS_AS(CsvAppender(path, csvHeader(kEngines)), Error);
  }
}

TEST_CASE("shard CSVs merge by concatenation", "[bench][csv]") {
  TempDir dir;
  const auto header = csvHeader(kEngines);
  {
    CsvAppender a(dir.file("a.csv"), header);
    a.append(sampleResult(0, "x"));
    CsvAppender b(dir.file("b.csv"), header);
    b.append(sampleResult(1, "y"));
  }
  writeText(dir.file("merged.csv"), readText(dir.file("a.csv")) + readText(dir.file("b.csv")));
  const auto merged = readResultsCsv({dir.file("merged.csv")});
  REQUIRE(merged.rows.size() == 2);
  CHECK(merged.rows[1].id == "y");
  const auto both = readResultsCsv({dir.file("a.csv"), dir.file("b.csv")});
  CHECK(both.rows.size() == 2);
}

TEST_CASE("shards begun before the task columns and after read together and report by every rule",
          "[bench][csv]") {
  TempDir dir;
  std::vector<std::string> old;
  for (const auto& col : csvHeader(kEngines))
    if (col.find("_task_") == std::string::npos) old.push_back(col);
  {
    CsvAppender a(dir.file("a.csv"), old);  // a shard resumed across the change keeps its columns
    a.append(sampleResult(0, "x"));
    CsvAppender b(dir.file("b.csv"), csvHeader(kEngines));  // a shard begun after it
    b.append(sampleResult(1, "y"));
  }
  writeText(dir.file("merged.csv"), readText(dir.file("a.csv")) + readText(dir.file("b.csv")));
  for (const auto& paths : {std::vector<std::string>{dir.file("a.csv"), dir.file("b.csv")},
                            std::vector<std::string>{dir.file("merged.csv")}}) {
    auto contents = readResultsCsv(paths);
    REQUIRE(contents.rows.size() == 2);
    CHECK(contents.rows[0].execution.at("ode").taskSuccesses == -1);
    CHECK(contents.rows[1].execution.at("ode").taskSuccesses == 18);
    CHECK(contents.rows[1].execution.at("bullet").successes == 11);
    // One table does not mix judges: every row is then judged by every rule.
    CHECK(judgeByRulesIfMixed(contents.rows));
    for (const auto& row : contents.rows) {
      CHECK(row.execution.at("ode").headlineSuccesses() == 17);
      CHECK(row.execution.at("bullet").headlineSuccesses() == 11);
    }
  }
  auto alike = readResultsCsv({dir.file("b.csv")});
  CHECK_FALSE(judgeByRulesIfMixed(alike.rows));
  CHECK(alike.rows[0].execution.at("bullet").headlineSuccesses() == 20);
}

TEST_CASE("a CSV of another sweep is refused", "[bench][csv]") {
  TempDir dir;
  const auto path = dir.file("results.csv");
  {
    CsvAppender csv(path, csvHeader({"ode"}));
    csv.append(sampleResult(0, "a"));
  }
  CHECK_THROWS_AS(CsvAppender(path, csvHeader({"bullet", "ode"})), Error);
}

TEST_CASE("a corrupt complete row is an error naming the line", "[bench][csv]") {
  TempDir dir;
  const auto path = dir.file("results.csv");
  const auto header = csvHeader(kEngines);
  {
    CsvAppender csv(path, header);
    csv.append(sampleResult(0, "a"));
  }
  {
    std::ofstream out(path, std::ios::app);
    out << "b,1,bias\n";
  }
  try {
    readResultsCsv({path});
    FAIL("corrupt row accepted");
  } catch (const Error& e) {
    CHECK(e.diagnostics().front().line == 3);
  }
}

namespace {
/// The first diagnostic of reading the results CSV at `path`, which must be refused.
Diagnostic refusal(const std::string& path) {
  try {
    readResultsCsv({path});
  } catch (const Error& e) {
    return e.diagnostics().front();
  }
  FAIL("accepted: " << path);
  return {};
}
}  // namespace

TEST_CASE("an empty results CSV or a malformed inputs hash is an error, not zero rows or a hash never matched",
          "[bench][csv]") {
  TempDir dir;
  const auto empty = dir.file("results.csv");
  { std::ofstream out(empty); }
  CHECK_THAT(refusal(empty).message, Catch::Contains("is empty"));
  const auto path = dir.file("hash.csv");
  const auto header = csvHeader(kEngines);
  RunResult r = sampleResult(0, "a");
  r.inputsHash = "zzzz";
  {
    CsvAppender csv(path, header);
    csv.append(r);
  }
  const Diagnostic d = refusal(path);
  CHECK(d.line == 2);
  CHECK(d.key == "inputs_hash");
  r.inputsHash = "0123456789abcdef";
  {
    CsvAppender csv(dir.file("good.csv"), header);
    csv.append(r);
  }
  CHECK(readResultsCsv({dir.file("good.csv")}).rows.front().inputsHash == "0123456789abcdef");
}

TEST_CASE("nan or inf or a negative time or count in a hand-edited results CSV is an error naming line and column",
          "[bench][csv]") {
  for (const auto& [col, bad] : std::vector<std::pair<std::string, std::string>>{
           {"planning_time", "nan"}, {"planning_time", "inf"}, {"planning_time", "-inf"}, {"planning_time", "-5"},
           {"goal_distance", "-1"}, {"iterations", "-3"}}) {
    INFO(col << " = " << bad);
    TempDir dir;
    const auto path = dir.file("results.csv");
    const auto header = csvHeader(kEngines);
    {
      CsvAppender csv(path, header);
      csv.append(sampleResult(0, "a"));
    }
    // Replace the row's planning_time field.
    std::string text;
    {
      std::ifstream in(path);
      std::stringstream ss;
      ss << in.rdbuf();
      text = ss.str();
    }
    const std::size_t rowStart = text.find('\n') + 1;
    std::size_t column = 0;
    while (header[column] != col) ++column;
    std::size_t begin = rowStart;
    for (std::size_t c = 0; c < column; ++c) begin = text.find(',', begin) + 1;
    const std::size_t end = text.find(',', begin);
    text.replace(begin, end - begin, bad);
    {
      std::ofstream out(path, std::ios::trunc);
      out << text;
    }
    const Diagnostic d = refusal(path);
    CHECK(d.line == 2);
    CHECK(d.key == col);
    CHECK_THAT(d.message, Catch::Contains("finite number >= 0"));
  }
}

TEST_CASE("whole files are replaced atomically", "[bench][csv]") {
  TempDir dir;
  const auto path = dir.file("summary.md");
  writeFileAtomically(path, "first");
  writeFileAtomically(path, "second");
  CHECK(readText(path) == "second");
  // No temporary file is left behind.
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path())) {
    (void)e;
    ++files;
  }
  CHECK(files == 1);
}

TEST_CASE("every recorded results CSV in bench/results reads back", "[bench][csv]") {
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(std::string(KPMP_SOURCE_DIR) + "/bench/results")) {
    if (entry.path().filename() != "results.csv") continue;
    INFO(entry.path().string());
    CHECK_NOTHROW(readResultsCsv({entry.path().string()}));
    ++files;
  }
  CHECK(files >= 10);
}

TEST_CASE("a results CSV header with a column kpmp does not write, twice, or without one is refused",
          "[bench][csv]") {
  const auto header = csvHeader(kEngines);
  auto refusedKey = [&](const std::vector<std::string>& columns) {
    TempDir dir;
    const auto path = dir.file("results.csv");
    {
      std::ofstream out(path);
      for (std::size_t i = 0; i < columns.size(); ++i) out << (i ? "," : "") << columns[i];
      out << "\n";
    }
    try {
      readResultsCsv({path});
    } catch (const Error& e) {
      CHECK(e.diagnostics().front().line == 1);
      return e.diagnostics().front().key;
    }
    return std::string("accepted");
  };
  CHECK(refusedKey(header) == "accepted");
  auto renamed = header;
  std::replace(renamed.begin(), renamed.end(), std::string("iterations"), std::string("ITERATIONS"));
  CHECK(refusedKey(renamed) == "ITERATIONS");
  auto twice = header;
  twice.push_back("status");
  CHECK(refusedKey(twice) == "status");
  auto dropped = header;
  dropped.erase(std::find(dropped.begin(), dropped.end(), std::string("status")));
  CHECK(refusedKey(dropped) == "status");
  // Per execution engine: trials and successes, the task pair or neither, a real engine name.
  auto with = [&](const std::string& col) {
    auto h = header;
    h.push_back(col);
    return h;
  };
  auto without = [&](const std::string& col) {
    auto h = header;
    h.erase(std::find(h.begin(), h.end(), col));
    return h;
  };
  CHECK(refusedKey(with("exec_ode_task_trials")) == "exec_ode_task_trials");  // an engine "ode_task"
  CHECK(refusedKey(with("exec__task_successes")) == "exec__task_trials");     // an engine "_task"
  CHECK(refusedKey(without("exec_ode_task_failures")) == "exec_ode_task_failures");
  CHECK(refusedKey(without("exec_ode_successes")) == "exec_ode_successes");
  CHECK(refusedKey(without("exec_ode_failures")) == "accepted");  // sweeps before the failures column
  CHECK_THROWS_AS(csvHeader({"ode_task"}), Error);

}

TEST_CASE("execution counts that do not add up in a results CSV are refused at their row", "[bench][csv]") {
  struct Case {
    int trials, successes;
    bool task;  ///< the counts are the task judge's (exec_E_task_successes), else every rule's
  };
  for (const Case& c : {Case{-1, 0, false}, Case{3, 5, false}, Case{3, -1, false}, Case{3, 5, true}, Case{0, 1, true}}) {
    INFO(c.trials << " trials, " << c.successes << (c.task ? " task" : "") << " successes");
    TempDir dir;
    const auto path = dir.file("results.csv");
    RunResult r = sampleResult(0, "a");
    ExecutionTally t;
    t.trials = c.trials;
    (c.task ? t.taskSuccesses : t.successes) = c.successes;
    r.execution[kEngines.front()] = t;
    {
      CsvAppender csv(path, csvHeader(kEngines));
      csv.append(r);
    }
    const Diagnostic d = refusal(path);
    CHECK(d.line == 2);
    CHECK_THAT(d.message, Catch::Contains(c.task ? "do not add up (task judge)" : "do not add up"));
  }
}

TEST_CASE("fewer task successes than successes by every rule is refused at its row", "[bench][csv]") {
  TempDir dir;
  const auto path = dir.file("results.csv");
  RunResult r = sampleResult(0, "a");
  r.execution.at("ode").taskSuccesses = 16;  // 17 trials kept every rule, so did the task
  r.execution.at("ode").taskFailures = {{"robot_hit_target", 4}};
  {
    CsvAppender csv(path, csvHeader(kEngines));
    csv.append(r);
  }
  const Diagnostic d = refusal(path);
  CHECK(d.line == 2);
  CHECK(d.key == "exec_ode_task_successes");
}

TEST_CASE("a results CSV row with a repeated or malformed failure reason or a bad task count is refused at its field",
          "[bench][csv]") {
  const auto header = csvHeader(kEngines);
  // Row values: a repeated reason, a reason that is not a name, a negative task count, task
  // failures without task successes.
  for (const auto& [column, value] : std::vector<std::pair<std::string, std::string>>{
           {"exec_ode_task_failures", "robot_hit_target:1;robot_hit_target:1"},
           {"exec_ode_failures", "robot_hit_target:2,self_collision:1"},
           {"exec_ode_task_successes", "-1"},
           {"exec_ode_task_successes", ""}}) {
    INFO(column << " = '" << value << "'");
    TempDir dir;
    const auto path = dir.file("results.csv");
    {
      CsvAppender csv(path, header);
      csv.append(sampleResult(0, "a"));
    }
    std::string text = readText(path);
    // Replace the field in the data row by position.
    const auto nl = text.find('\n');
    std::vector<std::string> rowFields;
    std::string row = text.substr(nl + 1);
    row.pop_back();
    std::size_t start = 0;
    while (true) {
      const auto comma = row.find(',', start);
      rowFields.push_back(row.substr(start, comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    const auto at = std::find(header.begin(), header.end(), column) - header.begin();
    REQUIRE(static_cast<std::size_t>(at) < rowFields.size());
    rowFields[static_cast<std::size_t>(at)] = value.find(',') != std::string::npos ? '"' + value + '"' : value;
    std::string edited = text.substr(0, nl + 1);
    for (std::size_t i = 0; i < rowFields.size(); ++i) edited += (i ? "," : "") + rowFields[i];
    writeText(path, edited + "\n");
    const Diagnostic d = refusal(path);
    CHECK(d.line == 2);
    CHECK(d.key == column);
  }
}

TEST_CASE("a results CSV row with an unknown status or one that contradicts solved is refused at its row",
          "[bench][csv]") {
  struct Case {
    const char* status;
    bool solved;
    const char* key;
  };
  for (const Case& c : {Case{"bogus", false, "status"}, Case{"", false, "status"}, Case{"approximate", true, "solved"},
                        Case{"exact", false, "solved"}}) {
    INFO("status '" << c.status << "', solved " << c.solved);
    TempDir dir;
    const auto path = dir.file("results.csv");
    {
      CsvAppender csv(path, csvHeader(kEngines));
      csv.append(sampleResult(0, "a"));
      RunResult r = sampleResult(1, "b");
      r.status = c.status;
      r.solved = c.solved;
      csv.append(r);
    }
    const Diagnostic d = refusal(path);
    CHECK(d.line == 3);
    CHECK(d.key == c.key);
  }
}
