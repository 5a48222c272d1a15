#include <sqlite3.h>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <sstream>

#include "bench/runner.h"
#include "engines/builtin.h"
#include "tests/bench/bench_test_util.h"

using namespace kpmp;
using namespace kpmp::bench;
using kpmp::bench::test::readText;
using kpmp::bench::test::TempDir;
using kpmp::bench::test::writeText;

namespace {

// A sweep over a run file that does not load: every run ends at once with status "error", which
// exercises the whole sweep machinery (CSV, resume, workers, shards, reports) without planning.
struct BrokenSweep {
  TempDir dir;
  SweepSpec sweep;
  BrokenSweep() {
    writeText(dir.file("runs/broken.yaml"), "scene: missing_scene.yaml\nengine: ode\n");
    writeText(dir.file("sweep.yaml"),
              "name: t\nruns: [runs/broken.yaml]\nengines: [ode]\nplanners: [krrt, rrt]\nseeds: 3\n"
              "execution: {trials: 2}\n");
    sweep = loadSweep(dir.file("sweep.yaml"));
  }
  SweepOptions options(const std::string& out) const {
    SweepOptions o;
    o.outDir = dir.file(out);
    return o;
  }
};

std::set<std::string> ids(const std::vector<RunResult>& rows) { return finishedIds(rows); }

}  // namespace

TEST_CASE("sweep overrides reach the run config", "[bench][runner]") {
  RunConfig run = loadRun(std::string(KPMP_SOURCE_DIR) + "/configs/runs/scenario1.yaml");
  RunSpec spec;
  spec.engine = "bullet";
  spec.planner = "sst";
  spec.seed = 42;
  spec.timeLimit = 7;
  spec.parameters = {
      {"bias", 0.75}, {"robustness_threshold", 0.9}, {"threads", 1}, {"time_step", 0.002}};
  applyRunSpec(spec, run);
  CHECK(run.engine == "bullet");
  CHECK(run.planner.type == "sst");
  CHECK(run.planner.seed == 42);
  CHECK(run.planner.maxTime == 7);
  CHECK(run.planner.bias == 0.75);
  CHECK(run.planner.robustnessThreshold == 0.9);
  CHECK(run.planner.threads == 1);
  CHECK(run.physics.timeStep == 0.002);
  const auto eff = effectiveParameters(run);
  CHECK(eff.size() == sweepParameters().size());
  CHECK(eff.at("bias") == 0.75);
}

TEST_CASE("a failing run is recorded, not thrown, and resume skips finished runs",
          "[bench][runner]") {
  BrokenSweep s;
  RunContext context(builtinEngines());
  auto options = s.options("out");
  const auto first = runSweep(s.sweep, options, context);
  CHECK(first.ran == 6);
  CHECK(first.failed == 6);
  auto rows = readResultsCsv({first.csvPath}).rows;
  REQUIRE(rows.size() == 6);
  for (const auto& r : rows) {
    CHECK(r.status == "error");
    CHECK(r.error.find("missing_scene.yaml") != std::string::npos);
  }

  // Without --resume an existing CSV is refused.
  CHECK_THROWS_AS(runSweep(s.sweep, options, context), Error);

  // Keep the header and two rows, then tear the next one, as a crash would.
  const std::string text = readText(first.csvPath);
  std::size_t cut = 0;
  for (int line = 0; line < 3; ++line) cut = text.find('\n', cut) + 1;
  writeText(first.csvPath, text.substr(0, cut) + text.substr(cut, 25));
  options.resume = true;
  const auto second = runSweep(s.sweep, options, context);
  CHECK(second.skipped == 2);
  CHECK(second.ran == 4);
  rows = readResultsCsv({first.csvPath}).rows;
  CHECK(rows.size() == 6);
  CHECK(ids(rows).size() == 6);
}

TEST_CASE("resume refuses rows that a different sweep recorded under the same ids", "[bench][runner]") {
  BrokenSweep s;
  RunContext context(builtinEngines());
  auto options = s.options("out");
  runSweep(s.sweep, options, context);
  // The same runs with another time limit and bias: their ids do not change, their results would.
  writeText(s.dir.file("sweep.yaml"),
            "name: t\nruns: [runs/broken.yaml]\nengines: [ode]\nplanners: [krrt, rrt]\nseeds: 3\n"
            "time_limit: 99\nexecution: {trials: 2}\n");
  options.resume = true;
  try {
    runSweep(loadSweep(s.dir.file("sweep.yaml")), options, context);
    FAIL("resumed over rows of another time limit");
  } catch (const Error& e) {
    const Diagnostic& d = e.diagnostics().front();
    CHECK(d.key == "--resume");
    CHECK(d.line == 2);
    CHECK(d.message.find("time_limit") != std::string::npos);
  }
  // The original sweep still resumes (nothing left to run).
  CHECK(runSweep(s.sweep, options, context).skipped == 6);
}

TEST_CASE("resume refuses rows whose experiment run or scene column names another", "[bench][runner]") {
  // The tables, logs and database group rows by these columns: an edited one would file a run
  // under an experiment or run file it was not made in (and add a phantom log and database row).
  TempDir dir;
  const std::string runs = std::string(KPMP_SOURCE_DIR) + "/configs/runs/scenario1.yaml";
  writeText(dir.file("sweep.yaml"), "name: t\nruns: [" + runs +
                                        "]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\ntime_limit: 10\n"
                                        "execution: {trials: 0}\nset: {threads: 1, max_iterations: 3}\n"
                                        "experiments:\n  - name: e1\n    vary: {bias: [0.3]}\n");
  RunContext context(builtinEngines());
  SweepOptions options;
  options.outDir = dir.file("out");
  const SweepSpec sweep = loadSweep(dir.file("sweep.yaml"));
  REQUIRE(runSweep(sweep, options, context).ran == 1);
  const std::string csv = dir.file("out/results.csv");
  const std::string original = readText(csv);
  std::istringstream lines(original);
  std::string header, row;
  std::getline(lines, header);
  std::getline(lines, row);
  auto split = [](const std::string& line) {
    std::vector<std::string> fields;
    std::stringstream in(line);
    for (std::string f; std::getline(in, f, ',');) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.emplace_back();  // getline drops a last empty field
    return fields;
  };
  const std::vector<std::string> names = split(header);
  options.resume = true;
  for (const auto& [column, value] : {std::pair<std::string, std::string>{"experiment", "e2"}, {"run", "other"},
                                      {"scene", "scenario9"}}) {
    INFO(column);
    const auto at = std::find(names.begin(), names.end(), column);
    REQUIRE(at != names.end());
    std::vector<std::string> fields = split(row);
    fields[static_cast<std::size_t>(at - names.begin())] = value;
    std::string edited;
    for (const auto& f : fields) edited += (edited.empty() ? "" : ",") + f;
    writeText(csv, header + "\n" + edited + "\n");
    try {
      runSweep(sweep, options, context);
      FAIL("resumed over an edited " << column << " column");
    } catch (const Error& e) {
      const Diagnostic& d = e.diagnostics().front();
      INFO(d.format());
      CHECK(d.key == "--resume");
      CHECK(d.message.find(column + " " + value) != std::string::npos);
    }
  }
  writeText(csv, original);
  CHECK(runSweep(sweep, options, context).skipped == 1);
}

TEST_CASE("resume refuses rows whose run used a value the sweep no longer sets", "[bench][runner]") {
  // The override dropped from the sweep leaves no trace in the new run specs; the rows' recorded
  // parameters (the run file's included) still show the run would differ.
  TempDir dir;
  const std::string runs = std::string(KPMP_SOURCE_DIR) + "/configs/runs/scenario1.yaml";
  const std::string head = "name: t\nruns: [" + runs + "]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\n"
                           "time_limit: 10\nexecution: {trials: 0}\n";
  writeText(dir.file("sweep.yaml"), head + "set: {threads: 1, max_iterations: 3, robustness_threshold: 0.9}\n");
  RunContext context(builtinEngines());
  SweepOptions options;
  options.outDir = dir.file("out");
  REQUIRE(runSweep(loadSweep(dir.file("sweep.yaml")), options, context).ran == 1);
  writeText(dir.file("sweep.yaml"), head + "set: {threads: 1, max_iterations: 3}\n");
  options.resume = true;
  try {
    runSweep(loadSweep(dir.file("sweep.yaml")), options, context);
    FAIL("resumed over a row planned at another robustness threshold");
  } catch (const Error& e) {
    const Diagnostic& d = e.diagnostics().front();
    CHECK(d.key == "--resume");
    CHECK(d.line == 2);
    CHECK(d.message.find("robustness_threshold") != std::string::npos);
  }
  // Setting it again, the run is the same one and counts as done.
  writeText(dir.file("sweep.yaml"), head + "set: {threads: 1, max_iterations: 3, robustness_threshold: 0.9}\n");
  CHECK(runSweep(loadSweep(dir.file("sweep.yaml")), options, context).skipped == 1);
}

TEST_CASE("resume across a later parameter's column goes on with the planner from before and refuses another",
          "[bench][runner]") {
  TempDir dir;
  const std::string runs = std::string(KPMP_SOURCE_DIR) + "/configs/runs/scenario1.yaml";
  const std::string head = "name: t\nruns: [" + runs + "]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\n"
                           "time_limit: 10\nexecution: {trials: 0}\n";
  writeText(dir.file("sweep.yaml"), head + "set: {threads: 1, max_iterations: 3, approach_clearance: 0}\n");
  RunContext context(builtinEngines());
  SweepOptions options;
  options.outDir = dir.file("out");
  const auto first = runSweep(loadSweep(dir.file("sweep.yaml")), options, context);
  REQUIRE(first.ran == 1);
  // As a kpmp from before approach_clearance would have written it: the column dropped.
  std::istringstream in(readText(first.csvPath));
  std::string line, text;
  std::ptrdiff_t column = -1;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) fields.push_back(f);
    if (!line.empty() && line.back() == ',') fields.push_back("");
    if (column < 0) column = std::find(fields.begin(), fields.end(), "approach_clearance") - fields.begin();
    REQUIRE(static_cast<std::size_t>(column) < fields.size());
    fields.erase(fields.begin() + column);
    for (std::size_t i = 0; i < fields.size(); ++i) text += (i ? "," : "") + fields[i];
    text += "\n";
  }
  writeText(first.csvPath, text);
  options.resume = true;
  // The same planner (its value from before): the run is done.
  CHECK(runSweep(loadSweep(dir.file("sweep.yaml")), options, context).skipped == 1);
  // The run file's approach_clearance 1: those rows are another planner's, and the CSV could not
  // record this one's.
  writeText(dir.file("sweep.yaml"), head + "set: {threads: 1, max_iterations: 3}\n");
  try {
    runSweep(loadSweep(dir.file("sweep.yaml")), options, context);
    FAIL("resumed rows of approach_clearance 0 as runs of approach_clearance 1");
  } catch (const Error& e) {
    const Diagnostic& d = e.diagnostics().front();
    CHECK(d.key == "--resume");
    CHECK(d.message.find("approach_clearance") != std::string::npos);
  }
  // Nor may new runs of it go into that CSV.
  writeText(first.csvPath, text.substr(0, text.find('\n') + 1));
  try {
    runSweep(loadSweep(dir.file("sweep.yaml")), options, context);
    FAIL("appended approach_clearance 1 runs to a CSV without the column");
  } catch (const Error& e) {
    CHECK(e.diagnostics().front().message.find("written before the approach_clearance column") != std::string::npos);
  }
}

TEST_CASE("resume refuses solved rows executed with another trial count", "[bench][runner]") {
  TempDir dir;
  const std::string runs = std::string(KPMP_SOURCE_DIR) + "/configs/runs/scenario1.yaml";
  // Seed 9 solves scenario1 in ODE in 871 iterations (session 19's planner table), so it is executed.
  auto sweepText = [&](int trials) {
    return "name: t\nruns: [" + runs + "]\nengines: [ode]\nplanners: [krrt]\nseeds: [9]\ntime_limit: 60\n"
           "set: {threads: 2, max_iterations: 960}\nexecution: {trials: " + std::to_string(trials) + "}\n";
  };
  writeText(dir.file("sweep.yaml"), sweepText(2));
  RunContext context(builtinEngines());
  SweepOptions options;
  options.outDir = dir.file("out");
  REQUIRE(runSweep(loadSweep(dir.file("sweep.yaml")), options, context).ran == 1);
  REQUIRE(readResultsCsv({csvPathFor(options.outDir, Shard{})}).rows.front().status == "exact");
  writeText(dir.file("sweep.yaml"), sweepText(5));
  options.resume = true;
  try {
    runSweep(loadSweep(dir.file("sweep.yaml")), options, context);
    FAIL("resumed over a row executed 2 times where the sweep now asks for 5");
  } catch (const Error& e) {
    CHECK(e.diagnostics().front().message.find("execution.trials 2") != std::string::npos);
  }
  // Nor one executed in fewer engines than the sweep now executes in.
  std::string twoEngines = sweepText(2);
  twoEngines.replace(twoEngines.find("execution: {trials: 2}"), std::string("execution: {trials: 2}").size(),
                     "execution: {trials: 2, engines: [ode, bullet]}");
  writeText(dir.file("sweep.yaml"), twoEngines);
  if (builtinEngines().has("bullet")) {
    try {
      runSweep(loadSweep(dir.file("sweep.yaml")), options, context);
      FAIL("resumed over a row never executed in bullet where the sweep now executes in it");
    } catch (const Error& e) {
      CHECK(e.diagnostics().front().message.find("no execution in bullet") != std::string::npos);
    }
  }
}

TEST_CASE("only with a shard that does not hold the run is an error", "[bench][runner]") {
  BrokenSweep s;
  RunContext context(builtinEngines());
  auto options = s.options("out");
  const auto runs = s.sweep.expand();
  options.only = {runs[1].id};  // index 1: shard 1/2
  options.shard = Shard{0, 2};
  CHECK_THROWS_AS(runSweep(s.sweep, options, context), Error);
  options.shard = Shard{1, 2};
  CHECK(runSweep(s.sweep, options, context).ran == 1);
}

TEST_CASE("a run given to only that the sweep lacks leaves no output behind", "[bench][runner]") {
  BrokenSweep s;
  RunContext context(builtinEngines());
  auto options = s.options("out");
  options.only = {"no/such/run"};
  CHECK_THROWS_AS(runSweep(s.sweep, options, context), Error);
  CHECK_FALSE(std::filesystem::exists(s.dir.file("out")));
}

TEST_CASE("the reports leave out rows of other runs and name repeats with other results",
          "[bench][runner]") {
  BrokenSweep s;
  RunContext context(builtinEngines());
  const auto first = runSweep(s.sweep, s.options("out"), context);
  REQUIRE(first.ran == 6);
  const std::string csv = readText(first.csvPath);
  std::vector<std::string> lines;
  std::istringstream in(csv);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  REQUIRE(lines.size() == 7);
  // A row of a run the sweep does not have, one whose seed is not its id's, a repeat as it was
  // and a repeat with another wall time.
  const CsvContents back = readResultsCsv({first.csvPath});
  RunResult gone = back.rows[0];
  gone.id = "gone/run/s1";
  RunResult reseeded = back.rows[1];
  reseeded.seed += 7;
  RunResult slower = back.rows[3];
  slower.wallTime += 1.5;
  writeText(first.csvPath, csv + formatCsvRow(gone, back.header) + "\n" + formatCsvRow(reseeded, back.header) +
                               "\n" + lines[3] + "\n" + formatCsvRow(slower, back.header) + "\n");

  std::ostringstream log;
  ReportOptions report;
  report.log = &log;
  const auto r = writeReports(s.sweep, s.dir.file("out"), report);
  CHECK(r.rows == 6);
  const std::string said = log.str();
  CHECK(said.find("1 row(s) of runs sweep 't' does not have are not reported") != std::string::npos);
  CHECK(said.find("(gone/run/s1)") != std::string::npos);
  CHECK(said.find("recorded otherwise") != std::string::npos);
  CHECK(said.find("1 of 2 repeated row(s) differ") != std::string::npos);
  CHECK(said.find(first.csvPath + ":11 repeats run " + slower.id + " of " + first.csvPath + ":5 with other results") !=
        std::string::npos);
}

TEST_CASE("worker processes give the same rows as in-process runs", "[bench][runner]") {
  const char* cli = std::getenv("KPMP_CLI");
  if (!cli) {
    WARN("KPMP_CLI not set (run through ctest); skipping the worker-process check");
    return;
  }
  BrokenSweep s;
  RunContext context(builtinEngines());
  const auto serial = runSweep(s.sweep, s.options("serial"), context);
  auto options = s.options("parallel");
  options.jobs = 2;
  options.workerArgv = {cli, "bench", s.dir.file("sweep.yaml")};
  const auto parallel = runSweep(s.sweep, options, context);
  CHECK(parallel.ran == 6);
  // kpmp bench's --jobs 1: one worker at a time.
  auto isolated = s.options("isolated");
  isolated.isolate = true;
  isolated.workerArgv = options.workerArgv;
  CHECK(runSweep(s.sweep, isolated, context).ran == 6);
  auto a = readResultsCsv({serial.csvPath}).rows;
  auto byIndex = [](const RunResult& x, const RunResult& y) { return x.index < y.index; };
  std::sort(a.begin(), a.end(), byIndex);
  for (const std::string& out : {std::string("parallel"), std::string("isolated")}) {
    auto b = readResultsCsv({csvPathFor(s.dir.file(out), Shard{})}).rows;
    REQUIRE(a.size() == b.size());
    std::sort(b.begin(), b.end(), byIndex);
    for (std::size_t i = 0; i < a.size(); ++i) {
      CHECK(a[i].id == b[i].id);
      CHECK(a[i].status == b[i].status);
      CHECK(a[i].error == b[i].error);
    }
  }
}

TEST_CASE("a worker that aborts is recorded as a crash and the sweep goes on even at one job",
          "[bench][runner]") {
  // What an engine's internal assertion does to its process; in-process it would end the sweep.
  BrokenSweep s;
  RunContext context(builtinEngines());
  auto options = s.options("out");
  options.isolate = true;
  options.workerArgv = {"/bin/sh", "-c", "kill -ABRT $$", "worker"};
  const auto outcome = runSweep(s.sweep, options, context);
  CHECK(outcome.ran == 6);
  CHECK(outcome.failed == 6);
  for (const auto& r : readResultsCsv({outcome.csvPath}).rows) CHECK(r.status == "crash");
}

TEST_CASE("a worker that ends itself with an error line has that line in its row", "[bench][runner]") {
  // A reasoning overrun ends the worker with exit 2 after printing why; the row said only
  // "worker exited with status 2".
  BrokenSweep s;
  RunContext context(builtinEngines());
  auto options = s.options("out");
  options.isolate = true;
  options.workerArgv = {"/bin/sh", "-c",
                        "echo 'planning...'; echo 'error: rules.pl: knowledge.rules: the reasoning grew, without end'; "
                        "echo 'a last word'; exit 2",
                        "worker"};
  const auto outcome = runSweep(s.sweep, options, context);
  CHECK(outcome.failed == 6);
  for (const auto& r : readResultsCsv({outcome.csvPath}).rows) {
    CHECK(r.status == "crash");
    CHECK_THAT(r.error, Catch::StartsWith("worker exited with status 2 (error: rules.pl: knowledge.rules: "
                                          "the reasoning grew, without end); its output is in "));
  }
}

TEST_CASE("shards write separate CSVs that the reports merge", "[bench][runner]") {
  BrokenSweep s;
  RunContext context(builtinEngines());
  std::size_t total = 0;
  for (std::size_t i = 0; i < 2; ++i) {
    auto options = s.options("sharded");
    options.shard = Shard{i, 2};
    const auto out = runSweep(s.sweep, options, context);
    CHECK(out.csvPath == csvPathFor(s.dir.file("sharded"), options.shard));
    total += out.ran;
  }
  CHECK(total == 6);
  ReportOptions report;  // no plots script: logs and database only
  const auto r = writeReports(s.sweep, s.dir.file("sharded"), report);
  CHECK(r.rows == 6);
  // One experiment (no varied values) per plan engine: one log holding both planners.
  REQUIRE(r.logs.size() == 1);
  const auto log = readText(r.logs[0]);
  CHECK(log.find("\n2 planners\n") != std::string::npos);
  CHECK(log.find("\ncontrol_KRRT\n") != std::string::npos);
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open_v2(r.database.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  REQUIRE(sqlite3_prepare_v2(db, "SELECT count(*) FROM runs WHERE status = 8", -1, &st, nullptr) ==
          SQLITE_OK);
  REQUIRE(sqlite3_step(st) == SQLITE_ROW);
  CHECK(sqlite3_column_int(st, 0) == 6);  // every run aborted with an error: OMPL's "Abort"
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST_CASE("an output directory whose logs or work entry is a file is refused before any run",
          "[bench][runner]") {
  BrokenSweep s;
  RunContext context(builtinEngines());
  auto options = s.options("out");
  SECTION("logs is a file") {
    writeText(s.dir.file("out/logs"), "");
    try {
      runSweep(s.sweep, options, context);
      FAIL("ran with out/logs a file");
    } catch (const Error& e) {
      const Diagnostic& d = e.diagnostics().front();
      CHECK(d.file == s.dir.file("out/logs"));
      CHECK(d.key == "--out");
      CHECK(d.message.find("not a directory") != std::string::npos);
    }
    CHECK_FALSE(std::filesystem::exists(s.dir.file("out/results.csv")));
    CHECK_THROWS_AS(writeReports(s.sweep, s.dir.file("out"), ReportOptions{}), Error);
  }
  SECTION("work is a file and workers would need it") {
    writeText(s.dir.file("out/work"), "");
    options.jobs = 2;
    options.workerArgv = {"/bin/false"};
    try {
      runSweep(s.sweep, options, context);
      FAIL("ran with out/work a file");
    } catch (const Error& e) {
      CHECK(e.diagnostics().front().file == s.dir.file("out/work"));
      CHECK(e.diagnostics().front().key == "--out");
    }
    CHECK_FALSE(std::filesystem::exists(s.dir.file("out/results.csv")));
    // In-process runs and --report-only do not use work/.
    CHECK_NOTHROW(requireOutputDirectory(s.dir.file("out"), false, false));
    CHECK_NOTHROW(requireOutputDirectory(s.dir.file("out"), true, true));
  }
  SECTION("a missing directory is created, an existing empty one accepted") {
    CHECK_NOTHROW(requireOutputDirectory(s.dir.file("new/deeper"), false, true));
    CHECK(std::filesystem::is_directory(s.dir.file("new/deeper")));
    CHECK_THROWS_AS(requireOutputDirectory(s.dir.file("absent"), true, false), Error);
  }
}

TEST_CASE("a directory named like a results CSV is refused by the reports, not passed over", "[bench][runner]") {
  BrokenSweep s;
  std::filesystem::create_directories(s.dir.file("out/results.csv"));
  try {
    writeReports(s.sweep, s.dir.file("out"), ReportOptions{});
    FAIL("a results.csv directory was passed over");
  } catch (const Error& e) {
    CHECK_THAT(e.diagnostics().front().message, Catch::Contains("is a directory"));
  }
}

TEST_CASE("a benchmark.db that is a directory is refused before any run", "[bench][runner]") {
  BrokenSweep s;
  RunContext context(builtinEngines());
  std::filesystem::create_directories(s.dir.file("out/benchmark.db"));
  try {
    runSweep(s.sweep, s.options("out"), context);
    FAIL("ran with out/benchmark.db a directory");
  } catch (const Error& e) {
    const Diagnostic& d = e.diagnostics().front();
    CHECK(d.file == s.dir.file("out/benchmark.db"));
    CHECK(d.message.find("is a directory") != std::string::npos);
  }
  CHECK_FALSE(std::filesystem::exists(s.dir.file("out/results.csv")));
}

TEST_CASE("resume refuses rows whose run file or scene file was edited where no column shows it",
          "[bench][runner]") {
  // validity.* has no CSV column, nor has anything of the scene: only the inputs' hash sees them.
  TempDir dir;
  const std::string configs = std::string(KPMP_SOURCE_DIR) + "/configs";
  auto absolute = [&](std::string text) {
    for (std::size_t at; (at = text.find("../")) != std::string::npos;) text.replace(at, 3, configs + "/");
    return text;
  };
  const std::string scene = absolute(readText(configs + "/scenes/scenario1.yaml"));
  std::string run = absolute(readText(configs + "/runs/scenario1.yaml"));
  const std::string scenePath = dir.file("scene.yaml");
  writeText(scenePath, scene);
  const std::size_t sceneKey = run.find("scene: ");
  REQUIRE(sceneKey != std::string::npos);
  run.replace(sceneKey, run.find('\n', sceneKey) - sceneKey, "scene: " + scenePath);
  writeText(dir.file("run.yaml"), run);
  writeText(dir.file("sweep.yaml"), "name: t\nruns: [" + dir.file("run.yaml") +
                                        "]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\ntime_limit: 10\n"
                                        "execution: {trials: 0}\nset: {threads: 1, max_iterations: 3}\n");
  SweepOptions options;
  options.outDir = dir.file("out");
  {
    RunContext context(builtinEngines());
    REQUIRE(runSweep(loadSweep(dir.file("sweep.yaml")), options, context).ran == 1);
  }
  options.resume = true;
  auto refused = [&](const std::string& what) {
    RunContext context(builtinEngines());
    try {
      runSweep(loadSweep(dir.file("sweep.yaml")), options, context);
      FAIL("resumed over a row of other inputs: " << what);
    } catch (const Error& e) {
      const Diagnostic& d = e.diagnostics().front();
      CHECK(d.key == "--resume");
      CHECK_THAT(d.message, Catch::Contains("other input files"));
    }
  };
  const std::string threshold = "contact_velocity_threshold: 0.3";
  REQUIRE(run.find(threshold) != std::string::npos);
  std::string edited = run;
  edited.replace(edited.find(threshold), threshold.size(), "contact_velocity_threshold: 0.9");
  writeText(dir.file("run.yaml"), edited);
  refused("validity.contact_velocity_threshold");
  writeText(dir.file("run.yaml"), run);
  writeText(scenePath, scene + "# edited\n");
  refused("the scene file");
  writeText(scenePath, scene);
  RunContext context(builtinEngines());
  CHECK(runSweep(loadSweep(dir.file("sweep.yaml")), options, context).skipped == 1);
}
