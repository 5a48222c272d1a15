#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "bench/sweep.h"
#include "tests/bench/bench_test_util.h"

using namespace kpmp;
using namespace kpmp::bench;
using kpmp::bench::test::TempDir;
using kpmp::bench::test::writeText;

namespace {

// Two run files the sweep can name (the loader checks they exist; it does not load them).
struct Fixture {
  TempDir dir;
  Fixture() {
    writeText(dir.file("runs/alpha.yaml"), "scene: x\n");
    writeText(dir.file("runs/beta.yaml"), "scene: y\n");
  }
  SweepSpec parse(const std::string& yaml) const {
    return parseSweep(yaml, dir.file("sweep.yaml"));
  }
  // The diagnostics of a sweep that must be rejected.
  std::vector<Diagnostic> errors(const std::string& yaml) const {
    try {
      parse(yaml);
    } catch (const Error& e) {
      return e.diagnostics();
    }
    FAIL("sweep was accepted:\n" << yaml);
    return {};
  }
};

const char* kPaperLike = R"(name: demo
description: a test sweep
runs: [runs/alpha.yaml, runs/beta.yaml]
engines: [ode, bullet]
planners: [krrt]
seeds: 3
time_limit: 5
set: {threads: 1}
execution: {trials: 4, engines: [ode, bullet]}
experiments:
  - name: bias
    vary: {bias: [0, 0.25, 1]}
    execution: {trials: 0}
  - name: robustness
    vary: {robustness_threshold: [0.3, 0.9], bias: [0.3]}
  - name: baselines
    planners: [rrt, sst]
    seeds: [7, 9]
)";

bool hasDiagnostic(const std::vector<Diagnostic>& ds, const std::string& key, int line) {
  return std::any_of(ds.begin(), ds.end(),
                     [&](const Diagnostic& d) { return d.key == key && d.line == line; });
}

}  // namespace

TEST_CASE("sweep expansion is the product of runs, engines, planners, values and seeds",
          "[bench][sweep]") {
  Fixture f;
  const auto sweep = f.parse(kPaperLike);
  REQUIRE(sweep.experiments.size() == 3);
  CHECK(sweep.description == "a test sweep");
  const auto runs = sweep.expand();
  // bias: 2 runs x 2 engines x 1 planner x 3 values x 3 seeds; robustness: 2x2x1x2x3;
  // baselines: 2x2x2x1x2.
  CHECK(runs.size() == 36 + 24 + 16);

  std::set<std::string> ids;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    CHECK(runs[i].index == i);
    ids.insert(runs[i].id);
  }
  CHECK(ids.size() == runs.size());

  const auto& first = runs.front();
  CHECK(first.id == "bias/alpha/ode/krrt/bias=0/seed=1");
  CHECK(first.timeLimit == 5.0);
  CHECK(first.parameter("threads", 0) == 1.0);
  CHECK(first.execution.trials == 0);
  CHECK(first.varied == std::vector<std::string>{"bias"});

  // Both varied parameters appear in the id, in file order, and in the overrides.
  auto rob = std::find_if(runs.begin(), runs.end(),
                          [](const RunSpec& r) { return r.experiment == "robustness"; });
  REQUIRE(rob != runs.end());
  CHECK(rob->id == "robustness/alpha/ode/krrt/robustness_threshold=0.3,bias=0.3/seed=1");
  CHECK(rob->parameter("bias", -1) == 0.3);
  CHECK(rob->execution.trials == 4);
  CHECK(rob->execution.engines == std::vector<std::string>{"ode", "bullet"});

  auto base = std::find_if(runs.begin(), runs.end(),
                           [](const RunSpec& r) { return r.experiment == "baselines"; });
  REQUIRE(base != runs.end());
  CHECK(base->seed == 7);
  CHECK(base->id == "baselines/alpha/ode/rrt/seed=7");

  CHECK(sweep.executionEngines() == std::vector<std::string>{"bullet", "ode"});
}

TEST_CASE("sweep expansion is seed-major and stable", "[bench][sweep]") {
  Fixture f;
  const auto a = f.parse(kPaperLike).expand();
  const auto b = f.parse(kPaperLike).expand();
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) CHECK(a[i].id == b[i].id);
  // Every configuration's first seed comes before any configuration's second seed, so a sweep cut
  // short still covers every configuration.
  std::size_t lastFirstSeed = 0, firstLaterSeed = a.size();
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool isFirst = a[i].seed == 1 || a[i].seed == 7;
    if (isFirst)
      lastFirstSeed = i;
    else
      firstLaterSeed = std::min(firstLaterSeed, i);
  }
  CHECK(lastFirstSeed < firstLaterSeed);
}

TEST_CASE("shards partition the runs: each run in exactly one shard", "[bench][sweep]") {
  Fixture f;
  const auto runs = f.parse(kPaperLike).expand();
  for (std::size_t n : {1u, 2u, 3u, 7u, 100u}) {
    std::map<std::string, int> seen;
    std::size_t total = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto part = Shard{i, n}.select(runs);
      total += part.size();
      for (const auto& r : part) ++seen[r.id];
      // Round-robin keeps shards within one run of each other.
      CHECK(part.size() >= runs.size() / n);
      CHECK(part.size() <= runs.size() / n + 1);
    }
    CHECK(total == runs.size());
    CHECK(seen.size() == runs.size());
    for (const auto& [id, count] : seen) CHECK(count == 1);
  }
}

TEST_CASE("shard option parses i/N and rejects everything else", "[bench][sweep]") {
  const auto s = Shard::parse("2/5");
  CHECK(s.index == 2);
  CHECK(s.count == 5);
  CHECK(Shard::parse("0/1").isWhole());
  for (const char* bad : {"5/5", "1/0", "x/2", "1/", "/2", "1-2", "", "-1/3", "1/2/3"})
    CHECK_THROWS_AS(Shard::parse(bad), Error);
}

TEST_CASE("bad sweep files are rejected with line and key", "[bench][sweep]") {
  Fixture f;
  SECTION("unknown top-level key") {
    const auto ds = f.errors(
        "name: x\nruns: [runs/alpha.yaml]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\nbogus: 3\n");
    CHECK(hasDiagnostic(ds, "bogus", 6));
  }
  SECTION("out-of-range varied value") {
    const auto ds = f.errors(
        "name: x\nruns: [runs/alpha.yaml]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\n"
        "experiments:\n  - name: b\n    vary: {bias: [0.5, 1.5]}\n");
    CHECK(hasDiagnostic(ds, "experiments[0].vary.bias[1]", 8));
  }
  SECTION("a quoted number is a string, as in scene and run files") {
    const auto ds = f.errors(
        "name: x\nruns: [runs/alpha.yaml]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\n"
        "experiments:\n  - name: b\n    vary: {bias: [\"0.3\"]}\n    set: {threads: '1'}\n");
    CHECK(hasDiagnostic(ds, "experiments[0].vary.bias[0]", 8));
    CHECK(hasDiagnostic(ds, "experiments[0].set.threads", 9));
  }
  SECTION("unknown parameter") {
    const auto ds = f.errors(
        "name: x\nruns: [runs/alpha.yaml]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\nset:\n  "
        "biass: 0.2\n");
    CHECK(hasDiagnostic(ds, "set.biass", 7));
  }
  SECTION("missing run file") {
    const auto ds = f.errors(
        "name: x\nruns:\n  - runs/nope.yaml\nengines: [ode]\nplanners: [krrt]\nseeds: 1\n");
    CHECK(hasDiagnostic(ds, "runs[0]", 3));
  }
  SECTION("a run file that is a FIFO is said to be one, not missing") {
    REQUIRE(::mkfifo(f.dir.file("runs/pipe.yaml").c_str(), 0644) == 0);
    const auto ds = f.errors(
        "name: x\nruns:\n  - runs/pipe.yaml\nengines: [ode]\nplanners: [krrt]\nseeds: 1\n");
    REQUIRE(hasDiagnostic(ds, "runs[0]", 3));
    CHECK_THAT(ds[0].message, Catch::Contains("not a regular file"));
  }
  SECTION("unknown planner, wrong types, missing keys, all reported at once") {
    const auto ds = f.errors(
        "name: x\nruns: [runs/alpha.yaml]\nengines: [ode]\nplanners: [krrt, astar]\nseeds: many\n"
        "time_limit: -1\nexperiments:\n  - vary: {threads: [1.5]}\n");
    CHECK(hasDiagnostic(ds, "planners[1]", 4));
    CHECK(hasDiagnostic(ds, "seeds", 5));
    CHECK(hasDiagnostic(ds, "time_limit", 6));
    CHECK(hasDiagnostic(ds, "experiments[0].name", 8));
    CHECK(hasDiagnostic(ds, "experiments[0].vary.threads[0]", 8));
  }
  SECTION("a name OMPL's log reader would cut") {
    const auto ds = f.errors(
        "name: my sweep\nruns: [runs/alpha.yaml]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\n");
    CHECK(hasDiagnostic(ds, "name", 1));
  }
  SECTION("duplicate experiment names") {
    const auto ds = f.errors(
        "name: x\nruns: [runs/alpha.yaml]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\n"
        "experiments:\n  - name: a\n  - name: a\n");
    CHECK(hasDiagnostic(ds, "experiments[1].name", 8));
  }
  SECTION("unknown engine when the build's engines are given") {
    try {
      parseSweep(
          "name: x\nruns: [runs/alpha.yaml]\nengines: [ode, mujoco]\nplanners: [krrt]\nseeds: 1\n",
          f.dir.file("sweep.yaml"), {"ode", "bullet"});
      FAIL("accepted an unknown engine");
    } catch (const Error& e) {
      CHECK(hasDiagnostic(e.diagnostics(), "engines[1]", 3));
      CHECK(e.diagnostics().front().file == f.dir.file("sweep.yaml"));
    }
  }
  SECTION("YAML syntax error has a line") {
    const auto ds = f.errors("name: x\nruns: [runs/alpha.yaml\n");
    REQUIRE(!ds.empty());
    CHECK(ds.front().line > 0);
  }
}

TEST_CASE("numbers in ids use the shortest round-trip form", "[bench][sweep]") {
  CHECK(formatNumber(0.25) == "0.25");
  CHECK(formatNumber(1.0) == "1");
  CHECK(formatNumber(0.1) == "0.1");
  CHECK(formatNumber(1e-5) == "1e-05");
}

TEST_CASE("shipped sweep files load", "[bench][sweep]") {
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(std::string(KPMP_SOURCE_DIR) + "/configs/bench")) {
    if (entry.path().extension() != ".yaml") continue;
    INFO(entry.path().string());
    const auto sweep = loadSweep(entry.path().string());
    CHECK_FALSE(sweep.expand().empty());
    ++files;
  }
  CHECK(files >= 9);
  // The 2-core speed table: 4 scenes x 2 engines x 10 seeds of the defaults.
  CHECK(loadSweep(std::string(KPMP_SOURCE_DIR) + "/configs/bench/planner_table_2threads.yaml").expand().size() ==
        4 * 2 * 10);
  // The paper's protocol: 3 scenes x 2 engines x 20 seeds x (7 biases + 3 thresholds + 3 baselines).
  const auto paper = loadSweep(std::string(KPMP_SOURCE_DIR) + "/configs/bench/paper.yaml");
  CHECK(paper.expand().size() == 3 * 2 * 20 * (7 + 3 + 3));
  CHECK(paper.executionEngines() == std::vector<std::string>{"bullet", "ode"});
}

namespace {
// Five lines every sweep below starts with.
const std::string kMinimal =
    "name: x\nruns: [runs/alpha.yaml]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\n";

const Diagnostic* findDiagnostic(const std::vector<Diagnostic>& ds, const std::string& key,
                                 int line) {
  for (const auto& d : ds)
    if (d.key == key && d.line == line) return &d;
  return nullptr;
}

/// The message of the diagnostic at (key, line), or a text saying there is none.
std::string messageAt(const std::vector<Diagnostic>& ds, const std::string& key, int line) {
  const Diagnostic* d = findDiagnostic(ds, key, line);
  return d ? d->message : "(no diagnostic for '" + key + "' at line " + std::to_string(line) + ")";
}
}  // namespace

TEST_CASE("a sweep key that is a list or a mapping is an error at its line, not an internal error",
          "[bench][sweep]") {
  Fixture f;
  SECTION("at the top level") {
    const auto ds = f.errors(kMinimal + "? [a, b]\n: 1\n");
    const Diagnostic* d = findDiagnostic(ds, "", 6);
    REQUIRE(d);
    CHECK_THAT(d->message, Catch::Contains("keys must be plain names"));
    CHECK(d->file == f.dir.file("sweep.yaml"));
  }
  SECTION("inside vary") {
    const auto ds = f.errors(kMinimal +
                             "experiments:\n  - name: a\n"
                             "    vary: {? [bias] : [0.1]}\n");
    CHECK_THAT(messageAt(ds, "experiments[0].vary", 8), Catch::Contains("keys must be plain names, got a list"));
  }
  SECTION("inside set") {
    const auto ds = f.errors(kMinimal + "experiments:\n  - name: a\n    set: {? {x: 1} : 1}\n");
    CHECK_THAT(messageAt(ds, "experiments[0].set", 8), Catch::Contains("got a mapping"));
  }
  SECTION("inside execution and an experiment") {
    const auto ds = f.errors(kMinimal +
                             "execution: {? [trials] : 1}\nexperiments:\n  - name: a\n"
                             "    ? [b]\n    : 2\n");
    CHECK(findDiagnostic(ds, "execution", 6));
    CHECK(findDiagnostic(ds, "experiments[0]", 9));
  }
}

TEST_CASE("duplicate keys in a sweep file are errors naming both lines", "[bench][sweep]") {
  Fixture f;
  SECTION("a top-level key") {
    const auto ds = f.errors(kMinimal + "time_limit: 2\nset: {threads: 1}\ntime_limit: 5\n");
    const Diagnostic* d = findDiagnostic(ds, "time_limit", 8);
    REQUIRE(d);
    CHECK(d->message == "duplicate key 'time_limit' (first given at line 6)");
  }
  SECTION("a parameter set twice in one map") {
    const auto ds = f.errors(kMinimal +
                             "experiments:\n  - name: a\n"
                             "    set: {bias: 0.3, bias: 0.9}\n");
    CHECK_THAT(messageAt(ds, "experiments[0].set.bias", 8), Catch::Contains("duplicate key 'bias'"));
  }
  SECTION("a varied parameter, an execution key and an experiment key") {
    const auto ds = f.errors(kMinimal +
                             "execution: {trials: 1, trials: 2}\n"
                             "experiments:\n  - name: a\n    vary: {bias: [0.1], bias: [0.2]}\n"
                             "    name: b\n");
    CHECK(findDiagnostic(ds, "execution.trials", 6));
    CHECK(findDiagnostic(ds, "experiments[0].vary.bias", 9));
    CHECK(findDiagnostic(ds, "experiments[0].name", 10));
  }
  SECTION("the same key in two different maps is fine") {
    CHECK_NOTHROW(f.parse(kMinimal + "set: {bias: 0.3}\nexperiments:\n  - name: a\n"
                                     "    set: {bias: 0.9}\n"));
  }
}

TEST_CASE("a sweep expanding to more runs than kpmp bench takes is refused before it is built", "[bench][sweep]") {
  // Six varied parameters of ten values: 10^6 runs took 29 s and 4.5 GB to build, eight 10.8 GB.
  Fixture f;
  std::string vary = "    vary:\n";
  for (const char* key : {"bias", "goal_bias", "push_bias", "rotation_weight", "velocity_scale", "validation_success"})
    vary += std::string("      ") + key + ": [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95]\n";
  const auto ds = f.errors(kMinimal + "experiments:\n  - name: grid\n" + vary);
  REQUIRE(ds.size() == 1);
  CHECK(ds.front().key == "experiments");
  CHECK(ds.front().line == 7);
  CHECK_THAT(ds.front().message, Catch::Contains("1e+06 runs") && Catch::Contains("'grid'") && Catch::Contains("100000"));
  // Four of them (10^4 runs) are a sweep kpmp bench runs.
  const std::string four = vary.substr(0, vary.find("      velocity_scale"));
  CHECK(f.parse(kMinimal + "experiments:\n  - name: grid\n" + four).runCount() == 10000);
}

TEST_CASE("a second YAML document in a sweep file is refused as in scene files", "[bench][sweep]") {
  Fixture f;
  const auto ds = f.errors(kMinimal + "---\nname: other\n");
  REQUIRE(ds.size() == 1);
  CHECK(ds.front().line == 7);
  CHECK(ds.front().message.find("2 YAML documents") != std::string::npos);
  // A trailing `---`, alone or followed by comments, opens no second document.
  CHECK_NOTHROW(f.parse(kMinimal + "---\n"));
  CHECK_NOTHROW(f.parse(kMinimal + "---\n# nothing more\n"));
  // An empty file names its problem.
  const auto empty = f.errors("");
  REQUIRE(empty.size() == 1);
  CHECK(empty.front().message.find("empty") != std::string::npos);
}

TEST_CASE("sweep and experiment names with control characters are refused", "[bench][sweep]") {
  Fixture f;
  const std::string rest = "runs: [runs/alpha.yaml]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\n";
  SECTION("a newline in an experiment name would split its results.csv row") {
    const auto ds = f.errors(kMinimal + "experiments:\n  - name: \"a\\nb\"\n");
    CHECK_THAT(messageAt(ds, "experiments[0].name", 7), Catch::Contains("control characters") && Catch::Contains("newline"));
  }
  SECTION("in the sweep name: newline, carriage return, escape, delete") {
    for (const std::string c : {"\\n", "\\r", "\\e", "\\x7f", "\\0"}) {
      INFO(c);
      const auto ds = f.errors("name: \"t" + c + "x\"\n" + rest);
      CHECK(findDiagnostic(ds, "name", 1));
    }
  }
  SECTION("a name starting with a dot would hide its OMPL log files") {
    CHECK(findDiagnostic(f.errors("name: ..\n" + rest), "name", 1));
    const auto ds = f.errors(kMinimal + "experiments:\n  - name: .\n");
    CHECK_THAT(messageAt(ds, "experiments[0].name", 7), Catch::Contains("must not start with '.'"));
  }
  SECTION("CSV metacharacters are quoted, not refused") {
    CHECK_NOTHROW(f.parse(kMinimal + "experiments:\n  - name: \"a,b\\\"c\"\n"));
  }
}

TEST_CASE("experiment names that would share one OMPL log file are refused", "[bench][sweep]") {
  Fixture f;
  // logFileName() turns ',' into '_': both experiments would write x.a_b.alpha.ode.log.
  const auto ds = f.errors(kMinimal + "experiments:\n  - name: a_b\n  - name: \"a,b\"\n");
  REQUIRE(ds.size() == 1);
  CHECK(ds.front().line == 8);
  CHECK(ds.front().message.find("x.a_b.alpha.ode.log") != std::string::npos);
  // Two planners of one configuration share their log by design.
  CHECK_NOTHROW(
      f.parse("name: x\nruns: [runs/alpha.yaml]\nengines: [ode]\nplanners: [krrt, rrt]\n"
              "seeds: 2\nexperiments:\n  - name: a_b\n    vary: {bias: [0.1, 0.2]}\n"));
}

TEST_CASE("execution trials and time_limit are range-checked, not wrapped or unbounded",
          "[bench][sweep]") {
  Fixture f;
  SECTION("trials beyond an int") {
    for (const std::string n : {"100000000000", "4294967297", "100001"}) {
      INFO(n);
      const auto ds = f.errors(kMinimal + "execution: {trials: " + n + "}\n");
      const Diagnostic* d = findDiagnostic(ds, "execution.trials", 6);
      REQUIRE(d);
      CHECK(d->message.find(n) != std::string::npos);
      CHECK(d->message.find("100000") != std::string::npos);
    }
  }
  SECTION("the largest trials count is accepted") {
    const auto sweep = f.parse(kMinimal + "execution: {trials: 100000}\n");
    CHECK(sweep.experiments.at(0).execution.trials == 100000);
  }
  SECTION("time_limit is capped as kpmp plan --time is") {
    const auto ds = f.errors(kMinimal + "time_limit: 1e308\n");
    CHECK_THAT(messageAt(ds, "time_limit", 6), Catch::Contains("1e308") && Catch::Contains("10000000"));
    CHECK(f.parse(kMinimal + "time_limit: 1e7\n").experiments.at(0).timeLimit == 1e7);
    CHECK(findDiagnostic(f.errors(kMinimal + "experiments:\n  - name: a\n    time_limit: 2e7\n"),
                         "experiments[0].time_limit", 8));
  }
}
