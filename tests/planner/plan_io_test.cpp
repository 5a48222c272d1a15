#include <catch2/catch.hpp>

#include <cstdio>
#include <fstream>
#include <functional>
#include <string>
#include <unistd.h>

#include <sstream>

#include <nlohmann/json.hpp>

#include "planner/plan_run.h"
#include "tests/support/mock_world.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using namespace kpmp::test;

namespace {
/// Per process: CTest runs the test cases of this file in parallel processes.
std::string tempPath(const std::string& name) {
  return std::string(KPMP_BINARY_DIR) + "/planner_test_" + std::to_string(::getpid()) + "_" + name;
}

/// A plan that reaches R_goal in the mock world's free scene. The scene has a (stand-in) file,
/// so the plan records a scene hash as a plan made from a scene file does.
Plan solvedFreePlan(int threads = 1) {
  auto scene = makeFreeScene();
  scene->sourcePath = tempPath("scene.yaml");
  std::ofstream(scene->sourcePath) << "# stands in for the scene file\n";
  RunConfig run = makeRun(scene);
  run.planner.maxIterations = 3000;
  PlanOptions options;
  options.engines = mockRegistry();
  options.threads = threads;
  Plan plan = planRun(run, makeKnowledge(*scene), options);
  std::remove(scene->sourcePath.c_str());  // the plan keeps its hash; the file is not read again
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
  written.config.planner.arrangementBias = 0.75;
  written.config.planner.approachClearance = 0;
  written.config.planner.pushPadInset = 1;
  written.stats.arrangements = 5;
  written.stats.openArrangements = 2;
  written.stats.startArrangementOpen = true;
  written.stats.supersededSteps = 4242;
  written.knowledgeHashes = {{"ontology", "0123456789abcdef"}, {"rules", "fedcba9876543210"}};
  writePlanJson(written, path);
  const Plan back = readPlanJson(path);
  CHECK(back.config.planner.pathConfidence == 1);
  CHECK(back.config.planner.validationTrials == 7);
  CHECK(back.config.planner.pushBias == 0.25);
  CHECK(back.config.planner.arrangementBias == 0.75);
  CHECK(back.config.planner.approachClearance == 0);
  CHECK(back.config.planner.pushPadInset == 1);
  CHECK(back.stats.arrangements == 5);
  CHECK(back.stats.openArrangements == 2);
  CHECK(back.stats.startArrangementOpen);
  CHECK(back.stats.supersededSteps == 4242);
  CHECK(back.knowledgeHashes == written.knowledgeHashes);

  CHECK(back.formatVersion == Plan::kFormatVersion);
  CHECK(back.engine == plan.engine);
  CHECK(back.seed == plan.seed);
  CHECK(back.plannerType == plan.plannerType);
  CHECK(back.sceneHash == plan.sceneHash);
  CHECK(back.config.physics.timeStep == plan.config.physics.timeStep);
  CHECK(back.config.planner.controlDuration == plan.config.planner.controlDuration);
  CHECK(back.config.goal.uncertaintySigmas == plan.config.goal.uncertaintySigmas);
  CHECK(back.stats.treeSize == plan.stats.treeSize);
  CHECK(back.stats.trialSteps == plan.stats.trialSteps);
  CHECK(back.stats.settledEdges == plan.stats.settledEdges);
  CHECK(back.stats.deadEnds == plan.stats.deadEnds);
  CHECK(back.stats.refusedDraws == plan.stats.refusedDraws);
  CHECK(back.stats.drawSeconds == plan.stats.drawSeconds);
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

  // A file from before push sampling and path confidence existed reads them as off (it has no
  // content_hash or robot_hash either: those came later still).
  nlohmann::json j;
  std::ifstream(path) >> j;
  REQUIRE(j["scene"].contains("robot_hash"));
  j.erase("content_hash");
  j["scene"].erase("robot_hash");
  j["config"]["planner"].erase("push_bias");
  j["config"]["planner"].erase("arrangement_bias");
  j["config"]["planner"].erase("approach_clearance");
  j["config"]["planner"].erase("push_pad_inset");
  for (const char* key : {"arrangements", "open_arrangements", "start_arrangement_open"}) j["statistics"].erase(key);
  j["config"]["planner"].erase("path_confidence");
  std::ofstream(path) << j.dump();
  const Plan old = readPlanJson(path);
  CHECK(old.config.planner.pushBias == 0.0);
  CHECK(old.config.planner.arrangementBias == 0.0);
  CHECK(old.config.planner.approachClearance == 0);  // the default is 1: absent means older
  CHECK(PlannerConfig{}.approachClearance == 1);
  CHECK(old.config.planner.pushPadInset == 0);  // before it existed: anywhere in the region
  CHECK(old.stats.arrangements == 0);
  CHECK_FALSE(old.stats.startArrangementOpen);
  CHECK(old.config.planner.pathConfidence == 0);
  CHECK(old.edges.size() == plan.edges.size());
  std::remove(path.c_str());
}

TEST_CASE("every planner's plans, solved or approximate, read back", "[planio]") {
  // The reader's checks (start hash, durations, object lists, poses) hold for what kpmp writes.
  auto scene = makeBlockedScene();
  scene->sourcePath = tempPath("blocked_scene.yaml");  // a scene file, so the plan has a scene hash
  std::ofstream(scene->sourcePath) << "# stands in for the scene file\n";
  for (const char* type : {"krrt", "rrt", "kpiece", "sst", "est", "pdst"}) {
    INFO(type);
    RunConfig run = makeRun(scene);
    run.planner.type = type;
    run.planner.maxIterations = 40;
    PlanOptions options;
    options.engines = mockRegistry();
    const Plan plan = planRun(run, makeKnowledge(*scene), options);
    const std::string path = tempPath(std::string("every_planner_") + type + ".json");
    writePlanJson(plan, path);
    const Plan back = readPlanJson(path);
    CHECK(back.edges.size() == plan.edges.size());
    CHECK(back.start.bitwiseEqual(plan.start));
    std::remove(path.c_str());
  }
  std::remove(scene->sourcePath.c_str());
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
  {
    // nlohmann's lexer ends the input at a NUL byte: what follows it would go unread.
    std::ofstream out(path, std::ios::binary);
    out << "{\"format\": \"kpmp-plan\"}\n" << '\0' << "{\"edges\": 1}";
  }
  try {
    readPlanJson(path);
    FAIL("expected an Error");
  } catch (const Error& e) {
    CHECK(e.diagnostics().at(0).line == 2);
    CHECK_THAT(e.what(), Catch::Contains("NUL byte"));
  }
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
      {"edges[0].control", [](nlohmann::json& j) { j["edges"][0]["control"][0] = "fast"; }},
      {"config.physics.time_step", [](nlohmann::json& j) { j["config"]["physics"]["time_step"] = -0.005; }},
      {"config.validity.contact_velocity_threshold",
       [](nlohmann::json& j) { j["config"]["validity"]["contact_velocity_threshold"] = -1; }},
      {"format_version", [](nlohmann::json& j) { j["format_version"] = "one"; }},
      {"statistics.open_arrangements", [](nlohmann::json& j) {
         j["statistics"]["arrangements"] = 3;
         j["statistics"]["open_arrangements"] = 4;
       }},
      // Keys kpmp does not write are refused where they are (a misspelt key would be ignored).
      {"knowlege_hashes", [](nlohmann::json& j) { j["knowlege_hashes"] = nlohmann::json::object(); }},
      {"edges[0].stepz", [](nlohmann::json& j) { j["edges"][0]["stepz"] = 3; }},
      {"start.extra", [](nlohmann::json& j) { j["start"]["extra"] = 1; }},
      {"start_objects[0].mean", [](nlohmann::json& j) { j["start_objects"][0]["mean"] = 1; }},
      // The start state, its objects and each edge's values are checked, not only read.
      {"start.hash", [](nlohmann::json& j) { j["start"]["q"][0] = j["start"]["q"][0].get<double>() + 0.1; }},
      {"start.hash", [](nlohmann::json& j) { j["start"].erase("hash"); }},
      // An in-range edit of a recorded parameter: the replay would run another physics.
      {"content_hash", [](nlohmann::json& j) { j["config"]["physics"]["solver_iterations"] = 20; }},
      {"content_hash", [](nlohmann::json& j) { j["config"]["goal"]["position_tolerance"] = 0.5; }},
      {"content_hash", [](nlohmann::json& j) { j["content_hash"] = "0123456789abcdef"; }},
      {"content_hash", [](nlohmann::json& j) { j["content_hash"] = "edited"; }},
      // Deleted with the newer keys kept: kpmp never wrote robot_hash without it.
      {"content_hash", [](nlohmann::json& j) { j.erase("content_hash"); }},
      // Edges and start objects that still parse: duplicated edges replayed twice, joint values
      // far beyond the limits, renamed objects, huge sigmas, a negative planning time.
      {"content_hash", [](nlohmann::json& j) { j["edges"].push_back(j["edges"][0]); }},
      {"content_hash", [](nlohmann::json& j) { j["edges"][0]["q"][0] = 100.0; }},
      {"content_hash", [](nlohmann::json& j) { j["edges"][0]["control"][0] = j["edges"][0]["control"][0].get<double>() * 0.5; }},
      {"content_hash", [](nlohmann::json& j) { j["start_objects"][0]["sigma"] = {0.5, 0.5, 0.5}; }},
      {"content_hash", [](nlohmann::json& j) { j["statistics"]["planning_time"] = 1e9; }},
      {"start.qd", [](nlohmann::json& j) { j["start"]["qd"].erase(0); }},
      // q shortened: the pair is reported where the velocities are, and the message names start.q.
      {"start.qd", [](nlohmann::json& j) { j["start"]["q"].erase(0); }},
      {"start.bodies[0].pose.quat", [](nlohmann::json& j) { j["start"]["bodies"][0]["pose"]["quat"] = {1, 1, 0, 0}; }},
      {"start_objects[0].sigma", [](nlohmann::json& j) { j["start_objects"][0]["sigma"] = {0.01, -0.01, 0.05}; }},
      {"start_objects[0].pose.xyz", [](nlohmann::json& j) { j["start_objects"][0]["pose"]["xyz"] = {0, nullptr, 0}; }},
      {"edges[0].duration", [](nlohmann::json& j) { j["edges"][0]["duration"] = 99.0; }},
      {"edges[0].q", [](nlohmann::json& j) { j["edges"][0]["q"].erase(0); }},
      {"edges[0].end_effector.quat", [](nlohmann::json& j) { j["edges"][0]["end_effector"]["quat"] = {0, 0, 0, 0}; }},
      {"edges[0].objects", [](nlohmann::json& j) { j["edges"][0]["objects"][0]["name"] = "someone_else"; }},
      // A value of the wrong type is named at its own key, not at the object holding it.
      {"config.planner.bias", [](nlohmann::json& j) { j["config"]["planner"]["bias"] = "high"; }},
      {"config.planner.goal_bias", [](nlohmann::json& j) { j["config"]["planner"]["goal_bias"] = nullptr; }},
      {"statistics.planning_time", [](nlohmann::json& j) { j["statistics"]["planning_time"] = "slow"; }},
      {"statistics.solved", [](nlohmann::json& j) { j["statistics"]["solved"] = 1; }},
      {"engine", [](nlohmann::json& j) { j["engine"] = 3; }},
      {"edges[0].confidence", [](nlohmann::json& j) { j["edges"][0]["confidence"] = "sure"; }},
      {"edges[0].objects[0].name", [](nlohmann::json& j) { j["edges"][0]["objects"][0]["name"] = 7; }},
      // A missing key is named where it is missing; an object where an array belongs is refused.
      {"config.planner.bias", [](nlohmann::json& j) { j["config"]["planner"].erase("bias"); }},
      {"statistics.solved", [](nlohmann::json& j) { j["statistics"].erase("solved"); }},
      {"edges[0].steps", [](nlohmann::json& j) { j["edges"][0].erase("steps"); }},
      {"edges", [](nlohmann::json& j) { j["edges"] = nlohmann::json{{"0", j["edges"][0]}}; }},
      {"start.bodies[0].twist.spin", [](nlohmann::json& j) { j["start"]["bodies"][0]["twist"]["spin"] = 1; }},
      {"run.extra", [](nlohmann::json& j) { j["run"]["extra"] = 1; }},
      {"config.planner.bais", [](nlohmann::json& j) { j["config"]["planner"]["bais"] = 0.9; }},
      {"config.extra", [](nlohmann::json& j) { j["config"]["extra"] = 1; }},
      {"statistics.iteration", [](nlohmann::json& j) { j["statistics"]["iteration"] = 5; }},
      {"statistics.rejections.bogus_reason", [](nlohmann::json& j) { j["statistics"]["rejections"]["bogus_reason"] = 3; }},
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

TEST_CASE("a file nested thousands of levels deep is refused at once, not parsed", "[planio]") {
  // Parsing it took 45 s and memory quadratic in the depth before the nesting limit.
  const std::string path = tempPath("deep.json");
  std::ofstream(path) << std::string(100000, '[') << std::string(100000, ']');
  try {
    readPlanJson(path);
    FAIL("a 100000-deep array was read as a plan");
  } catch (const Error& e) {
    CHECK_THAT(e.diagnostics().front().message, Catch::Contains("nests deeper than"));
  }
  std::remove(path.c_str());
}

TEST_CASE("Wilson interval matches known values", "[planio]") {
  const auto [lo, hi] = wilsonInterval(18, 20);
  CHECK(lo == Approx(0.6990).margin(5e-4));
  CHECK(hi == Approx(0.9721).margin(5e-4));
  const auto [lo0, hi0] = wilsonInterval(0, 20);
  CHECK(lo0 == 0.0);
  CHECK(hi0 == Approx(0.1611).margin(5e-4));
}

namespace {
/// Writes `plan` with `edit` applied to its JSON and expects readPlanJson to refuse it at `key`
/// with a message containing `text`.
void expectRefused(const Plan& plan, const std::string& key, const std::string& text,
                   const std::function<void(nlohmann::json&)>& edit) {
  const std::string path = tempPath("refused.json");
  writePlanJson(plan, path);
  nlohmann::json j;
  std::ifstream(path) >> j;
  edit(j);
  std::ofstream(path) << j.dump();
  INFO(key << " / " << text);
  try {
    readPlanJson(path);
    FAIL("accepted an edited plan: " << key);
  } catch (const Error& error) {
    REQUIRE_FALSE(error.diagnostics().empty());
    const Diagnostic& d = error.diagnostics().front();
    INFO(d.format());
    CHECK(d.file == path);
    CHECK(d.key == key);
    CHECK(d.message.find(text) != std::string::npos);
  }
  std::remove(path.c_str());
}
}  // namespace

TEST_CASE("a plan file without a valid scene hash is refused at scene.hash", "[planio]") {
  const Plan plan = solvedFreePlan();
  REQUIRE(plan.sceneHash.size() == 16);
  expectRefused(plan, "scene.hash", "16 hex digits", [](nlohmann::json& j) { j["scene"]["hash"] = ""; });
  expectRefused(plan, "scene.hash", "16 hex digits", [](nlohmann::json& j) { j["scene"]["hash"] = "not-a-hash-at-al"; });
  expectRefused(plan, "scene.hash", "16 hex digits", [](nlohmann::json& j) { j["scene"]["hash"] = "abc"; });
  expectRefused(plan, "scene.hash", "", [](nlohmann::json& j) { j["scene"].erase("hash"); });
  expectRefused(plan, "scene.hash", "", [](nlohmann::json& j) { j["scene"]["hash"] = 7; });
  // Upper-case hex is the same hash.
  const std::string path = tempPath("upper_hash.json");
  writePlanJson(plan, path);
  nlohmann::json j;
  std::ifstream(path) >> j;
  std::string upper = j["scene"]["hash"];
  for (char& c : upper) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  j["scene"]["hash"] = upper;
  std::ofstream(path) << j.dump();
  CHECK(readPlanJson(path).sceneHash == plan.sceneHash);
  std::remove(path.c_str());
}

TEST_CASE("a plan file's knowledge hashes are refused at the key unless they are known files' hex hashes",
          "[planio]") {
  Plan plan = solvedFreePlan();
  plan.knowledgeHashes = {{"rules", "0123456789abcdef"}};
  expectRefused(plan, "knowledge_hashes.rules", "16 hex digits",
                [](nlohmann::json& j) { j["knowledge_hashes"]["rules"] = "xyz"; });
  expectRefused(plan, "knowledge_hashes.rules", "16 hex digits",
                [](nlohmann::json& j) { j["knowledge_hashes"]["rules"] = 5; });
  expectRefused(plan, "knowledge_hashes.tbox", "not a knowledge file",
                [](nlohmann::json& j) { j["knowledge_hashes"]["tbox"] = "0123456789abcdef"; });
  expectRefused(plan, "knowledge_hashes", "object", [](nlohmann::json& j) { j["knowledge_hashes"] = "abc"; });
}

TEST_CASE("an edge confidence outside [0, 1] is refused at its key", "[planio]") {
  const Plan plan = solvedFreePlan();
  REQUIRE_FALSE(plan.edges.empty());
  for (double c : {-0.1, 1.5}) {
    INFO(c);
    expectRefused(plan, "edges[0].confidence", "[0, 1]", [c](nlohmann::json& j) { j["edges"][0]["confidence"] = c; });
  }
  expectRefused(plan, "edges[0].confidence", "", [](nlohmann::json& j) { j["edges"][0]["confidence"] = "high"; });
}

TEST_CASE("a key named twice in one object of a plan file is refused at its path, not overridden",
          "[planio]") {
  const Plan plan = solvedFreePlan();
  const std::string path = tempPath("duplicate.json");
  writePlanJson(plan, path);
  std::string text;
  {
    std::ifstream in(path);
    std::stringstream ss;
    ss << in.rdbuf();
    text = ss.str();
  }
  auto refusedAt = [&](const std::string& edited) {
    std::ofstream(path, std::ios::trunc) << edited;
    try {
      readPlanJson(path);
    } catch (const Error& e) {
      CHECK_THAT(e.diagnostics().front().message, Catch::Contains("twice"));
      return e.diagnostics().front().key;
    }
    return std::string("accepted");
  };
  auto insertAfter = [&](const std::string& anchor, const std::string& what) {
    std::string t = text;
    const std::size_t at = t.find(anchor);
    REQUIRE(at != std::string::npos);
    t.insert(at + anchor.size(), what);
    return t;
  };
  CHECK(refusedAt(insertAfter("\"scene\": {", "\"hash\": \"0000000000000000\", ")) == "scene.hash");
  CHECK(refusedAt(insertAfter("\"edges\": [", "], \"edges\": [")) == "edges");
  CHECK(refusedAt(text) == "accepted");  // every edge object names "steps" once: no duplicate
  {
    // The first edge object names "steps" twice.
    std::string t = text;
    const std::size_t at = t.find("\"steps\":", t.find("\"edges\""));
    REQUIRE(at != std::string::npos);
    t.insert(at, "\"steps\": 3, ");
    CHECK(refusedAt(t) == "edges[].steps");
  }
  std::remove(path.c_str());
}

TEST_CASE("integers of a plan file that do not fit are refused with their real value, never wrapped", "[planio]") {
  const Plan plan = solvedFreePlan();
  const long long two32 = 4294967296LL, two40 = 1099511627776LL;
  // 2^32 + 50 used to be read as 50, 2^40 as 0.
  expectRefused(plan, "config.physics.solver_iterations", "got 4294967346",
                [&](nlohmann::json& j) { j["config"]["physics"]["solver_iterations"] = two32 + 50; });
  expectRefused(plan, "config.physics.solver_iterations", "got 1099511627776",
                [&](nlohmann::json& j) { j["config"]["physics"]["solver_iterations"] = two40; });
  expectRefused(plan, "config.planner.control_duration[0]", "got 4294967301", [&](nlohmann::json& j) {
    j["config"]["planner"]["control_duration"] = {two32 + 5, two32 + 40};
  });
  expectRefused(plan, "config.planner.control_duration[1]", "got 4294967336", [&](nlohmann::json& j) {
    j["config"]["planner"]["control_duration"][1] = two32 + 40;
  });
  expectRefused(plan, "config.planner.control_duration", "[min, max]",
                [&](nlohmann::json& j) { j["config"]["planner"]["control_duration"] = {5}; });
  for (const char* key : {"confidence_samples", "control_samples", "threads", "steered_controls",
                          "goal_steered_controls", "validation_trials", "path_confidence", "predicted_candidates"})
    expectRefused(plan, std::string("config.planner.") + key, "got 1099511627776",
                  [&](nlohmann::json& j) { j["config"]["planner"][key] = two40; });
  expectRefused(plan, "config.planner.threads", "got 2.5", [&](nlohmann::json& j) { j["config"]["planner"]["threads"] = 2.5; });
  // 64-bit fields: a negative value would wrap to 2^64 - 1, 2^64 does not fit.
  expectRefused(plan, "config.planner.max_iterations", "got -1",
                [&](nlohmann::json& j) { j["config"]["planner"]["max_iterations"] = -1; });
  expectRefused(plan, "config.planner.seed", "got -1", [&](nlohmann::json& j) { j["config"]["planner"]["seed"] = -1; });
  expectRefused(plan, "seed", "got 1.8446744073709552e+19",
                [&](nlohmann::json& j) { j["seed"] = nlohmann::json::parse("18446744073709551616"); });
  expectRefused(plan, "format_version", "got 4294967297", [&](nlohmann::json& j) { j["format_version"] = two32 + 1; });
  expectRefused(plan, "edges[0].steps", "got 1099511627776", [&](nlohmann::json& j) { j["edges"][0]["steps"] = two40; });
  expectRefused(plan, "edges[0].steps", "got 1.5e+300",
                [&](nlohmann::json& j) { j["edges"][0]["steps"] = nlohmann::json::parse("1.5e300"); });
  for (const char* key : {"iterations", "tree_size", "propagations", "steps", "validity_checks",
                          "rejected_by_confidence", "rejected_plans", "no_valid_control", "dead_ends"})
    expectRefused(plan, std::string("statistics.") + key, "got -3", [&](nlohmann::json& j) { j["statistics"][key] = -3; });
  expectRefused(plan, "statistics.rejections.robot_hit_fixed", "got -1",
                [&](nlohmann::json& j) { j["statistics"]["rejections"]["robot_hit_fixed"] = -1; });
}

TEST_CASE("a plan file whose recorded-twice keys contradict each other is refused at the key", "[planio]") {
  const Plan plan = solvedFreePlan();
  REQUIRE(plan.stats.solved);
  expectRefused(plan, "config.engine", "'bullet'", [](nlohmann::json& j) { j["engine"] = "bullet"; });
  expectRefused(plan, "config.engine", "'ode'", [](nlohmann::json& j) { j["config"]["engine"] = "ode"; });
  expectRefused(plan, "config.planner.type", "'rrt'", [](nlohmann::json& j) { j["planner"] = "rrt"; });
  expectRefused(plan, "config.planner.seed", "but seed is 99", [](nlohmann::json& j) { j["seed"] = 99; });
  expectRefused(plan, "statistics.solved", "but solved is false", [](nlohmann::json& j) { j["solved"] = false; });
  expectRefused(plan, "statistics.solved", "but solved is true",
                [](nlohmann::json& j) { j["statistics"]["solved"] = false; });
  expectRefused(plan, "statistics.approximate", "solved", [](nlohmann::json& j) { j["statistics"]["approximate"] = true; });
  // What planRun writes with the engine and seed overridden (kpmp plan --engine, --seed) agrees.
  auto scene = makeFreeScene();
  scene->sourcePath = tempPath("scene.yaml");
  std::ofstream(scene->sourcePath) << "# stands in for the scene file\n";
  RunConfig run = makeRun(scene);
  run.engine = "not-this-one";
  run.planner.maxIterations = 20;
  PlanOptions options;
  options.engines = mockRegistry();
  options.engine = "mock";
  options.seed = 12345;
  const Plan overridden = planRun(run, makeKnowledge(*scene), options);
  std::remove(scene->sourcePath.c_str());
  const std::string path = tempPath("overridden.json");
  writePlanJson(overridden, path);
  const Plan back = readPlanJson(path);
  CHECK(back.engine == "mock");
  CHECK(back.seed == 12345);
  CHECK(back.sourcePath == path);
  std::remove(path.c_str());
}

TEST_CASE("an unsolved plan whose tree never grew says which rule stopped every propagation", "[planio]") {
  Plan plan;
  plan.stats.treeSize = 1;
  plan.config.physics.timeStep = 0.005;
  plan.stats.rejections["blown_up"] = 340;
  const std::string blownUp = notSolvedDiagnosis(plan);
  CHECK_THAT(blownUp, Catch::Contains("blown_up (340 times)") && Catch::Contains("physics.time_step 0.005"));
  plan.stats.rejections = {{"robot_hit_fixed", 12}};
  CHECK_THAT(notSolvedDiagnosis(plan), Catch::Contains("robot_hit_fixed") && !Catch::Contains("time_step"));
  // Nothing to say when the tree grew, the rejections were mixed, or the plan is solved.
  plan.stats.rejections["joint_limit"] = 3;
  CHECK(notSolvedDiagnosis(plan).empty());
  plan.stats.rejections = {{"blown_up", 5}};
  plan.stats.treeSize = 40;
  CHECK(notSolvedDiagnosis(plan).empty());
  plan.stats.treeSize = 1;
  plan.stats.solved = true;
  CHECK(notSolvedDiagnosis(plan).empty());
}

TEST_CASE("an unsolved plan whose pushes never cleared the hand's way says so", "[planio]") {
  Plan plan;
  plan.stats.arrangements = 78;
  CHECK_THAT(blockedApproachDiagnosis(plan), Catch::Contains("none of the 78 object arrangements"));
  // Nothing to say once an arrangement with room for the hand was reached, with an open start,
  // without arrangements (arrangement_bias 0, a baseline) or when solved.
  plan.stats.openArrangements = 1;
  CHECK(blockedApproachDiagnosis(plan).empty());
  plan.stats.openArrangements = 0;
  plan.stats.startArrangementOpen = true;
  CHECK(blockedApproachDiagnosis(plan).empty());
  plan.stats.startArrangementOpen = false;
  plan.stats.arrangements = 0;
  CHECK(blockedApproachDiagnosis(plan).empty());
  plan.stats.arrangements = 78;
  plan.stats.solved = true;
  CHECK(blockedApproachDiagnosis(plan).empty());
}
