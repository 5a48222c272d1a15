#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <functional>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "planner/plan_run.h"
#include "tests/support/mock_world.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using namespace kpmp::test;

namespace {
std::string tempPath(const std::string& name) {
  return std::string(KPMP_BINARY_DIR) + "/planner_test_" + name;
}

/// A plan that reaches R_goal in the mock world's free scene.
Plan solvedFreePlan(int threads = 1) {
  auto scene = makeFreeScene();
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 3000;
  PlanOptions options;
  options.engines = mockRegistry();
  options.threads = threads;
  Plan plan = planRun(run, makeKnowledge(*scene), options);
  REQUIRE(plan.stats.solved);
  return plan;
}

bool samePose(const Pose& a, const Pose& b) {
  return a.position == b.position && a.orientation.coeffs() == b.orientation.coeffs();
}
}  // namespace

TEST_CASE("a plan file round-trips bit for bit", "[planio]") {
  const Plan plan = solvedFreePlan(2);
  const std::string path = tempPath("roundtrip.json");
  Plan written = plan;  // non-default extension keys, to see them come back
  written.config.planner.pathConfidence = 1;
  written.config.planner.validationTrials = 7;
  written.config.planner.pushBias = 0.25;
  writePlanJson(written, path);
  const Plan back = readPlanJson(path);
  CHECK(back.config.planner.pathConfidence == 1);
  CHECK(back.config.planner.validationTrials == 7);
  CHECK(back.config.planner.pushBias == 0.25);

  CHECK(back.formatVersion == Plan::kFormatVersion);
  CHECK(back.engine == plan.engine);
  CHECK(back.seed == plan.seed);
  CHECK(back.plannerType == plan.plannerType);
  CHECK(back.sceneHash == plan.sceneHash);
  CHECK(back.config.physics.timeStep == plan.config.physics.timeStep);
  CHECK(back.config.planner.controlDuration == plan.config.planner.controlDuration);
  CHECK(back.config.goal.uncertaintySigmas == plan.config.goal.uncertaintySigmas);
  CHECK(back.stats.treeSize == plan.stats.treeSize);
  CHECK(back.stats.planningTime == plan.stats.planningTime);
  CHECK(back.stats.rejections == plan.stats.rejections);
  CHECK(back.start.bitwiseEqual(plan.start));
  REQUIRE(back.edges.size() == plan.edges.size());
  for (std::size_t i = 0; i < plan.edges.size(); ++i) {
    const auto& a = plan.edges[i];
    const auto& b = back.edges[i];
    CHECK(a.control == b.control);
    CHECK(a.steps == b.steps);
    CHECK(a.confidence == b.confidence);
    CHECK(a.q == b.q);
    CHECK(a.stateHash == b.stateHash);
    CHECK(samePose(a.endEffector, b.endEffector));
    REQUIRE(a.objects.size() == b.objects.size());
    for (std::size_t j = 0; j < a.objects.size(); ++j) {
      CHECK(a.objects[j].name == b.objects[j].name);
      CHECK(samePose(a.objects[j].mean, b.objects[j].mean));
      CHECK(a.objects[j].sigmaX == b.objects[j].sigmaX);
      CHECK(a.objects[j].sigmaYaw == b.objects[j].sigmaYaw);
    }
  }
  // Written atomically: no temporary file is left next to it.
  std::ifstream leftover(path + ".tmp." + std::to_string(::getpid()));
  CHECK_FALSE(leftover.good());

  // A file from before push sampling and path confidence existed reads them as off.
  nlohmann::json j;
  std::ifstream(path) >> j;
  j["config"]["planner"].erase("push_bias");
  j["config"]["planner"].erase("path_confidence");
  std::ofstream(path) << j.dump();
  const Plan old = readPlanJson(path);
  CHECK(old.config.planner.pushBias == 0.0);
  CHECK(old.config.planner.pathConfidence == 0);
  CHECK(old.edges.size() == plan.edges.size());
  std::remove(path.c_str());
}

TEST_CASE("malformed plan files are rejected with the file named", "[planio]") {
  const std::string path = tempPath("bad.json");
  {
    std::ofstream out(path);
    out << "{\"format\": \"kpmp-plan\", \"format_version\": 1, \"run\": 3}";
  }
  try {
    readPlanJson(path);
    FAIL("expected an Error");
  } catch (const Error& e) {
    REQUIRE_FALSE(e.diagnostics().empty());
    CHECK(e.diagnostics()[0].file == path);
  }
  {
    std::ofstream out(path);
    out << "{\"format\": \"kpmp-plan\", \"format_version\": 99}";
  }
  CHECK_THROWS_AS(readPlanJson(path), Error);
  {
    std::ofstream out(path);
    out << "not json";
  }
  CHECK_THROWS_AS(readPlanJson(path), Error);
  CHECK_THROWS_AS(readPlanJson(tempPath("does_not_exist.json")), Error);
  std::remove(path.c_str());
}

TEST_CASE("a plan file with a bad edge or bad recorded parameters is rejected at the key", "[planio]") {
  const Plan plan = solvedFreePlan();
  const std::string good = tempPath("edited_good.json"), bad = tempPath("edited.json");
  writePlanJson(plan, good);
  nlohmann::json original;
  std::ifstream(good) >> original;
  struct Edit {
    const char* key;  ///< the diagnostic's key
    std::function<void(nlohmann::json&)> apply;
  };
  const std::vector<Edit> edits = {
      {"edges[0].steps", [](nlohmann::json& j) { j["edges"][0]["steps"] = 0; }},
      {"edges[0].steps", [](nlohmann::json& j) { j["edges"][0]["steps"] = 3.5; }},
      {"edges[0].steps", [](nlohmann::json& j) { j["edges"][0]["steps"] = 1000000000000LL; }},
      {"edges[0].control", [](nlohmann::json& j) { j["edges"][0]["control"].erase(0); }},
      {"edges[0].state_hash", [](nlohmann::json& j) { j["edges"][0]["state_hash"] = "zz"; }},
      {"edges[0]", [](nlohmann::json& j) { j["edges"][0]["control"][0] = "fast"; }},
      {"config.physics.time_step", [](nlohmann::json& j) { j["config"]["physics"]["time_step"] = -0.005; }},
      {"config.validity.contact_velocity_threshold",
       [](nlohmann::json& j) { j["config"]["validity"]["contact_velocity_threshold"] = -1; }},
      {"format_version", [](nlohmann::json& j) { j["format_version"] = "one"; }},
  };
  for (const Edit& e : edits) {
    nlohmann::json j = original;
    e.apply(j);
    std::ofstream(bad) << j.dump();
    INFO(e.key);
    try {
      readPlanJson(bad);
      FAIL("accepted an edited plan: " << e.key);
    } catch (const Error& error) {
      REQUIRE_FALSE(error.diagnostics().empty());
      const Diagnostic& d = error.diagnostics().front();
      INFO(d.format());
      CHECK(d.file == bad);
      CHECK(d.key == e.key);
    }
  }
  CHECK_NOTHROW(readPlanJson(good));
  std::remove(good.c_str());
  std::remove(bad.c_str());
}

TEST_CASE("Wilson interval matches known values", "[planio]") {
  const auto [lo, hi] = wilsonInterval(18, 20);
  CHECK(lo == Approx(0.6990).margin(5e-4));
  CHECK(hi == Approx(0.9721).margin(5e-4));
  const auto [lo0, hi0] = wilsonInterval(0, 20);
  CHECK(lo0 == 0.0);
  CHECK(hi0 == Approx(0.1611).margin(5e-4));
}
