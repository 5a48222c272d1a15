#include <sqlite3.h>
#include <catch2/catch.hpp>

#include <sstream>

#include "bench/ompl_log.h"
#include "tests/bench/bench_test_util.h"

using namespace kpmp;
using namespace kpmp::bench;
using kpmp::bench::test::readText;
using kpmp::bench::test::TempDir;
using kpmp::bench::test::writeText;

namespace {

RunResult result(const std::string& planner, const std::string& varied, std::uint64_t seed,
                 bool solved, int odeSuccesses) {
  RunResult r;
  r.experiment = "robustness";
  r.run = "scenario1";
  r.scene = "scenario1";
  r.engine = "ode";
  r.planner = planner;
  r.seed = seed;
  r.id = r.experiment + "/" + r.run + "/" + r.engine + "/" + planner + "/" +
         (varied.empty() ? "" : varied + "/") + "seed=" + std::to_string(seed);
  r.timeLimit = 30;
  r.parameters = {{"bias", 0.3},
                  {"robustness_threshold", varied == "robustness_threshold=0.9" ? 0.9 : 0.6}};
  r.status = solved ? "exact" : "timeout";
  r.solved = solved;
  r.planningTime = solved ? 4.0 + seed : 30.0;
  r.treeSize = 100 + seed;
  if (solved) r.execution["ode"] = {10, odeSuccesses, {}, odeSuccesses, {}};
  r.wallTime = r.planningTime + 1;
  return r;
}

// Runs one SQL query and returns the first column of each row as text.
std::vector<std::string> query(const std::string& db, const std::string& sql) {
  sqlite3* h = nullptr;
  REQUIRE(sqlite3_open_v2(db.c_str(), &h, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  INFO(sql);
  REQUIRE(sqlite3_prepare_v2(h, sql.c_str(), -1, &s, nullptr) == SQLITE_OK);
  std::vector<std::string> out;
  while (sqlite3_step(s) == SQLITE_ROW) {
    auto* t = sqlite3_column_text(s, 0);
    out.push_back(t ? reinterpret_cast<const char*>(t) : "NULL");
  }
  sqlite3_finalize(s);
  sqlite3_close(h);
  return out;
}

}  // namespace

TEST_CASE("results group into one OMPL experiment per configuration", "[bench][ompl]") {
  std::vector<RunResult> rs = {result("krrt", "robustness_threshold=0.6", 2, true, 8),
                               result("krrt", "robustness_threshold=0.6", 1, true, 10),
                               result("krrt", "robustness_threshold=0.9", 1, false, 0),
                               result("rrt", "robustness_threshold=0.6", 1, false, 0)};
  const auto exps = buildExperiments("paper", rs, "host1", "cpu\n", "2026-01-01T00:00:00");
  REQUIRE(exps.size() == 2);
  const auto& e = exps[0];
  CHECK(e.name == "paper.robustness.scenario1.ode.robustness_threshold=0.6");
  CHECK(e.parameters.at("robustness_threshold REAL") == "0.6");
  CHECK(e.parameters.at("engine TEXT") == "ode");
  REQUIRE(e.planners.size() == 2);
  CHECK(e.planners[0].name == "control_KRRT");
  REQUIRE(e.planners[0].runs.size() == 2);
  // Sorted by seed whatever order the runs finished in.
  CHECK(e.planners[0].runs[0].at("seed INTEGER") == "1");
  CHECK(e.planners[0].runs[0].at("execution success ode REAL") == "1");
  CHECK(e.planners[0].runs[1].at("execution success REAL") == "0.8");
  // Not executed is empty (NULL), not 0.
  CHECK(e.planners[1].runs[0].at("execution success REAL").empty());
  CHECK(e.runCount == 2);
}

TEST_CASE("the log has OMPL's layout", "[bench][ompl]") {
  const auto exps =
      buildExperiments("paper", {result("krrt", "robustness_threshold=0.6", 1, true, 7)}, "host1",
                       "cpu\n", "2026-01-01T00:00:00");
  const auto text = formatOmplLog(exps.at(0));
  std::istringstream in(text);
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  CHECK(lines[0] == "kpmp version 0.1.0");
  CHECK(lines[1] == "Experiment paper.robustness.scenario1.ode.robustness_threshold=0.6");
  CHECK(lines[2] == "6 experiment properties");
  CHECK(text.find("\nRunning on host1\nStarting at 2026-01-01T00:00:00\n<<<|\n") !=
        std::string::npos);
  CHECK(text.find("\n30 seconds per run\n") != std::string::npos);
  CHECK(text.find("\n1 runs per planner\n") != std::string::npos);
  CHECK(text.find("\n1 enum type\nstatus|Unknown status|Invalid start|") != std::string::npos);
  CHECK(text.find("\n1 planners\ncontrol_KRRT\n2 common properties\nbias = 0.3\n") !=
        std::string::npos);
  // Each run line: every property value followed by "; ".
  const auto runs = text.find("\n1 runs\n");
  REQUIRE(runs != std::string::npos);
  const auto runLine = text.substr(runs + 8, text.find('\n', runs + 8) - runs - 8);
  CHECK(runLine.size() >= 2);
  CHECK(runLine.substr(runLine.size() - 2) == "; ");
  CHECK(lines.back() == ".");
}

TEST_CASE("logs convert into a Planner Arena database", "[bench][ompl][sqlite]") {
  TempDir dir;
  std::vector<RunResult> rs = {result("krrt", "robustness_threshold=0.6", 1, true, 10),
                               result("krrt", "robustness_threshold=0.6", 2, true, 5),
                               result("rrt", "robustness_threshold=0.6", 1, false, 0),
                               result("krrt", "robustness_threshold=0.9", 1, true, 9)};
  std::vector<std::string> logs;
  for (const auto& e :
       buildExperiments("paper", rs, "host1", "cpu model\n", "2026-01-01T00:00:00")) {
    logs.push_back(dir.file(logFileName(e)));
    writeText(logs.back(), formatOmplLog(e));
  }
  REQUIRE(logs.size() == 2);
  const auto db = dir.file("benchmark.db");
  convertLogsToDatabase(logs, db);

  CHECK(query(db, "SELECT count(*) FROM experiments") == std::vector<std::string>{"2"});
  CHECK(query(db, "SELECT count(*) FROM runs") == std::vector<std::string>{"4"});
  CHECK(query(db, "SELECT name FROM plannerConfigs ORDER BY id") ==
        std::vector<std::string>{"control_KRRT", "control_RRT", "control_KRRT"});
  // Sweep values are experiment columns; execution success is a run column (NULL = not executed).
  CHECK(query(db, "SELECT robustness_threshold FROM experiments ORDER BY id") ==
        std::vector<std::string>{"0.6", "0.9"});
  CHECK(query(db, "SELECT version FROM experiments LIMIT 1") ==
        std::vector<std::string>{"kpmp 0.1.0"});
  CHECK(query(db,
              "SELECT execution_success FROM runs JOIN plannerConfigs p ON p.id = runs.plannerid "
              "WHERE p.name = 'control_KRRT' ORDER BY runs.id") ==
        std::vector<std::string>{"1.0", "0.5", "0.9"});
  CHECK(query(db, "SELECT execution_success FROM runs WHERE solved = 0") ==
        std::vector<std::string>{"NULL"});
  CHECK(query(db, "SELECT description FROM enums WHERE name = 'status' AND value = 6") ==
        std::vector<std::string>{"Exact solution"});
  CHECK(query(db, "SELECT status FROM runs WHERE solved = 0") == std::vector<std::string>{"4"});
  CHECK(query(db, "SELECT typeof(time) FROM runs LIMIT 1") == std::vector<std::string>{"real"});
}

TEST_CASE("a malformed log is an error naming its line", "[bench][ompl][sqlite]") {
  TempDir dir;
  const auto exps = buildExperiments("p", {result("krrt", "", 1, true, 3)}, "h", "c\n", "t");
  std::string text = formatOmplLog(exps.at(0));
  // Break the "runs per planner" count line's neighbour: the time limit.
  const auto pos = text.find(" seconds per run");
  text.replace(pos, 16, " secs per run");
  writeText(dir.file("bad.log"), text);
  try {
    convertLogsToDatabase({dir.file("bad.log")}, dir.file("bad.db"));
    FAIL("malformed log accepted");
  } catch (const Error& e) {
    CHECK(e.diagnostics().front().file == dir.file("bad.log"));
    CHECK(e.diagnostics().front().line > 5);
  }
  CHECK_FALSE(std::filesystem::exists(dir.file("bad.db")));
}

TEST_CASE("a database path that is a directory gives a real reason", "[bench][ompl][sqlite]") {
  TempDir dir;
  const auto exps = buildExperiments("p", {result("krrt", "", 1, true, 3)}, "h", "c\n", "t");
  writeText(dir.file("p.log"), formatOmplLog(exps.at(0)));
  std::filesystem::create_directories(dir.file("benchmark.db/inside"));
  try {
    convertLogsToDatabase({dir.file("p.log")}, dir.file("benchmark.db"));
    FAIL("replaced a directory by the database");
  } catch (const Error& e) {
    const Diagnostic& d = e.diagnostics().front();
    CHECK(d.file == dir.file("benchmark.db"));
    CHECK(d.message.find("is a directory") != std::string::npos);
    CHECK(d.message.find("Success") == std::string::npos);
  }
  CHECK(std::filesystem::is_directory(dir.file("benchmark.db/inside")));
}
