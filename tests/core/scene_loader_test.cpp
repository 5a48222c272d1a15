// Scene and run loading: every shipped config loads, every file of the bad corpus is rejected
// with the expected line and key, all errors of a file are reported, and the semantic checks of
// validateScene work on scenes built in memory.
#include <catch2/catch.hpp>

#include "tests/core/bad_corpus.h"

#include <algorithm>
#include <iterator>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include "core/error.h"
#include "core/input_file.h"
#include "core/run_config.h"
#include "core/scene.h"

using namespace kpmp;
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kEngines{"ode", "bullet"};

std::string sourceDir() { return KPMP_SOURCE_DIR; }
std::string urdfPath() { return sourceDir() + "/configs/robots/kuka_lwr_gripper.urdf"; }

using kpmp::test::yamlFiles;
using kpmp::test::Expected;
using kpmp::test::readManifest;

std::vector<Diagnostic> diagnosticsOf(const std::string& path) {
  try {
    if (isRunFile(path))
      loadRun(path, kEngines);
    else
      loadScene(path);
  } catch (const Error& e) {
    return e.diagnostics();
  }
  return {};
}

std::string describe(const std::vector<Diagnostic>& ds) {
  std::string text;
  for (const auto& d : ds) text += d.format() + "\n";
  return text;
}

bool hasDiagnostic(const std::vector<Diagnostic>& ds, const std::string& key,
                   const std::string& messagePart = "") {
  return std::any_of(ds.begin(), ds.end(), [&](const Diagnostic& d) {
    return d.key == key && d.message.find(messagePart) != std::string::npos;
  });
}

// A scratch folder for YAML written by the tests themselves.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("kpmp_loader_test_" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string write(const std::string& name, const std::string& text) const {
    const auto file = path / name;
    std::ofstream(file) << text;
    return file.string();
  }
};

std::string sceneYaml(const std::string& objects) {
  return "name: inline\n"
         "robot:\n"
         "  urdf: " +
         urdfPath() +
         "\n"
         "  base_pose: {xyz: [0, 0, 0.4]}\n"
         "  initial_joints: [0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0]\n"
         "table: {size: [1.0, 1.2, 0.04], pose: {xyz: [0.65, 0, 0.38]}}\n"
         "objects:\n" +
         objects;
}

const char* kTargetLine =
    "  - {name: target, role: target, shape: {type: cylinder, radius: 0.025, length: 0.15},"
    " pose: {xyz: [0.72, 0, 0.475]}, mass: 0.2}\n";

// An inline scene on the shipped robot: table top at 0.40, a target cylinder and a box.
SceneDescription inlineScene() {
  SceneDescription s;
  s.name = "inline";
  s.robotModel = RobotModel::loadUrdf(urdfPath());
  s.robot.urdfPath = urdfPath();
  s.robot.basePose = Pose::fromXyzRpy(Vec3(0, 0, 0.4), Vec3::Zero());
  s.robot.initialJoints = {0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0};
  s.table.size = Vec3(1.0, 1.2, 0.04);
  s.table.pose = Pose::fromXyzRpy(Vec3(0.65, 0, 0.38), Vec3::Zero());
  ObjectDescription target;
  target.name = "target";
  target.role = BodyRole::Target;
  target.shape = Shape::cylinder(0.025, 0.15);
  target.pose = Pose::fromXyzRpy(Vec3(0.72, 0, 0.475), Vec3::Zero());
  target.mass = 0.2;
  ObjectDescription box;
  box.name = "box";
  box.role = BodyRole::Manipulatable;
  box.shape = Shape::box(Vec3(0.06, 0.12, 0.10));
  box.pose = Pose::fromXyzRpy(Vec3(0.57, 0, 0.45), Vec3::Zero());
  box.mass = 0.3;
  s.objects = {target, box};
  return s;
}

}  // namespace

TEST_CASE("loadScene accepts every shipped scene", "[config]") {
  const auto files = yamlFiles(sourceDir() + "/configs/scenes");
  REQUIRE(files.size() >= 4);
  for (const auto& file : files) {
    INFO(file);
    SceneHandle scene;
    try {
      scene = loadScene(file);
    } catch (const Error& e) {
      FAIL(describe(e.diagnostics()));
    }
    REQUIRE(scene);
    CHECK(scene->robotModel);
    CHECK(fs::path(scene->robot.urdfPath).is_absolute());
    CHECK(fs::exists(scene->robot.urdfPath));
    CHECK(scene->objects[static_cast<std::size_t>(scene->targetIndex())].role == BodyRole::Target);
    CHECK(validateScene(*scene).empty());
  }
}

TEST_CASE("loadRun accepts every shipped run file and loads its scene", "[config]") {
  const auto files = yamlFiles(sourceDir() + "/configs/runs");
  REQUIRE(files.size() >= 4);
  for (const auto& file : files) {
    INFO(file);
    CHECK(isRunFile(file));
    RunConfig run;
    try {
      run = loadRun(file, kEngines);
    } catch (const Error& e) {
      FAIL(describe(e.diagnostics()));
    }
    REQUIRE(run.scene);
    CHECK(fs::exists(run.scenePath));
    CHECK(fs::exists(run.knowledge.ontology));
    CHECK(fs::exists(run.knowledge.rules));
    CHECK(validateRunParameters(run).empty());
  }
}

TEST_CASE("shipped scenes follow the table and reach conventions", "[config]") {
  for (const auto& file : yamlFiles(sourceDir() + "/configs/scenes")) {
    INFO(file);
    const auto scene = loadScene(file);
    CHECK(scene->table.topHeight() == Approx(0.40).margin(1e-12));
    CHECK(scene->uncertainty.positionSigma > 0.0);
    const auto& target = scene->objects[static_cast<std::size_t>(scene->targetIndex())];
    const Vec3 shoulder = scene->robot.basePose * Vec3(0, 0, 0.3105);
    const double reach = (target.pose.position - shoulder).norm();
    CHECK(reach > 0.5);
    CHECK(reach < 0.85);
    for (const auto& o : scene->objects) {
      INFO(o.name);
      CHECK(std::abs(o.pose.position.y()) <= 0.3);
      if (o.role != BodyRole::Fixed) {
        CHECK(o.mass >= 0.1);
        CHECK(o.mass <= 0.5);
        // Widths must fit the gripper's 0.11 m aperture.
        const Vec3 h = o.shape.localHalfExtents();
        CHECK(2 * std::min(h.x(), h.y()) <= 0.11);
      }
      CHECK(o.friction >= 0.3);
      CHECK(o.friction <= 0.8);
    }
    // The start configuration keeps every moving link well above the table top.
    const auto& robot = *scene->robotModel;
    const auto poses = robot.linkPoses(scene->robot.basePose, scene->robot.initialJoints,
                                       robot.fingerPositionForOpening(scene->robot.gripperOpening));
    for (std::size_t l = 1; l < poses.size(); ++l) {
      for (const auto& c : robot.links()[l].collisions) {
        Box b;
        b.pose = poses[l] * c.origin;
        b.halfExtents = c.shape.localHalfExtents();
        INFO(robot.links()[l].name);
        CHECK(b.pose.position.z() - b.aabbHalfExtents().z() >= scene->table.topHeight() + 0.05);
      }
    }
  }
}

TEST_CASE("the bad corpus lists every file and has enough of them", "[config]") {
  const auto manifest = readManifest();
  const auto files = yamlFiles(sourceDir() + "/tests/data/bad");
  CHECK(files.size() >= 24);
  CHECK(manifest.size() == files.size());
  for (const auto& file : files) {
    const std::string name = fs::path(file).filename().string();
    INFO(name);
    CHECK(std::any_of(manifest.begin(), manifest.end(),
                      [&](const Expected& e) { return e.file == name; }));
  }
}

TEST_CASE("every bad file is rejected with the expected line and key", "[config]") {
  for (const auto& expected : readManifest()) {
    const std::string path = sourceDir() + "/tests/data/bad/" + expected.file;
    const auto ds = diagnosticsOf(path);
    INFO(expected.file << " expected line " << expected.line << " key " << expected.key << "\n"
                       << describe(ds));
    REQUIRE_FALSE(ds.empty());
    const bool found = std::any_of(ds.begin(), ds.end(), [&](const Diagnostic& d) {
      const bool keyMatches = d.key.empty() ? d.message.find(expected.key) != std::string::npos
                                            : d.key.find(expected.key) != std::string::npos;
      return d.line == expected.line && keyMatches &&
             d.file.find(expected.file) != std::string::npos;
    });
    CHECK(found);
  }
}

TEST_CASE("a scene file reports every error, not just the first", "[config]") {
  TempDir dir;
  const auto path = dir.write(
      "many.yaml",
      sceneYaml(std::string(kTargetLine) +
                "  - {name: a, role: manipulatable, shape: {type: box, size: [0.05, 0.05, 0.05]},"
                " pose: {xyz: [0.5, 0.2, 0.425]}, mass: -1}\n"
                "  - {name: b, role: manipulatable, shape: {type: box, size: [0.05, 0.05, 0.05]},"
                " pose: {xyz: [0.5, -0.2, 0.425]}, mass: 0.2, frictoin: 0.3}\n"
                "  - {name: c, role: fixed, shape: {type: sphere, radius: 0.03},"
                " pose: {xyz: [0.4, 0.0, 0.6]}}\n"));
  const auto ds = diagnosticsOf(path);
  INFO(describe(ds));
  CHECK(ds.size() == 3);
  CHECK(hasDiagnostic(ds, "objects[1].mass", "must be positive"));
  CHECK(hasDiagnostic(ds, "objects[2].frictoin", "did you mean 'friction'?"));
  CHECK(hasDiagnostic(ds, "objects[3].pose", "floats"));
  for (const auto& d : ds) {
    CHECK(d.file == path);
    CHECK(d.line >= 8);
  }
}

TEST_CASE("a value that fails to parse gives one error, not follow-on errors", "[config]") {
  TempDir dir;
  // The bad z leaves the pose unread; the loader must not also call the object floating or
  // overlapping at its default pose.
  const auto path = dir.write(
      "one.yaml",
      sceneYaml(std::string(kTargetLine) +
                "  - {name: a, role: manipulatable, shape: {type: box, size: [0.05, 0.05, 0.05]},"
                " pose: {xyz: [0.5, 0.2, high]}, mass: 0.2}\n"));
  const auto ds = diagnosticsOf(path);
  INFO(describe(ds));
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "objects[1].pose.xyz[2]");
  CHECK(ds[0].message.find("'high'") != std::string::npos);
}

TEST_CASE("an object entry that is not a mapping gives one error, not one per field left at its default",
          "[config]") {
  TempDir dir;
  for (const std::string entry : {"  - 5\n", "  -\n", "  - [1, 2]\n"}) {
    const auto path = dir.write("entry.yaml", sceneYaml(std::string(kTargetLine) + entry));
    const auto ds = diagnosticsOf(path);
    INFO(entry << describe(ds));
    REQUIRE(ds.size() == 1);
    CHECK(ds[0].key == "objects[1]");
    CHECK(ds[0].message.find("must be a mapping") != std::string::npos);
  }
}

TEST_CASE("loadScene reads every field of the schema", "[config]") {
  const auto scene = loadScene(sourceDir() + "/configs/scenes/scenario3.yaml");
  CHECK(scene->name == "scenario3");
  CHECK(scene->sourcePath == sourceDir() + "/configs/scenes/scenario3.yaml");
  CHECK(scene->robot.endEffector == "gripper_tcp");
  CHECK(scene->robot.initialJoints.size() == 7);
  CHECK(scene->robot.gripperOpening == Approx(0.10));
  CHECK(scene->robot.friction == Approx(0.8));
  CHECK(scene->robot.basePose.position.isApprox(Vec3(0, 0, 0.4)));
  CHECK(scene->table.size.isApprox(Vec3(1.0, 1.2, 0.04)));
  CHECK(scene->table.friction == Approx(0.5));
  const int tall = scene->findObject("tall_cylinder");
  REQUIRE(tall >= 0);
  const auto& o = scene->objects[static_cast<std::size_t>(tall)];
  CHECK(o.role == BodyRole::Manipulatable);
  CHECK(o.objectClass == "TallThinObject");
  CHECK(o.shape.type == ShapeType::Cylinder);
  CHECK(o.shape.radius == Approx(0.02));
  CHECK(o.shape.length == Approx(0.20));
  CHECK(o.mass == Approx(0.15));
  CHECK(o.restitution == 0.0);
  CHECK(o.sourceLine > 0);
  CHECK(scene->findObject("nothing") == -1);
  CHECK(scene->uncertainty.yawSigma == Approx(0.05));
  CHECK(scene->gravity.isApprox(Vec3(0, 0, -9.81)));
}

TEST_CASE("a missing relative path says how it was resolved", "[config]") {
  TempDir dir;
  const auto path = dir.write("run.yaml",
                              "scene: ../elsewhere/scene.yaml\n"
                              "knowledge: {ontology: a.owl, rules: b.pl}\n"
                              "planner: {type: krrt}\n");
  const auto ds = diagnosticsOf(path);
  INFO(describe(ds));
  const std::string resolved = (dir.path.parent_path() / "elsewhere/scene.yaml").string();
  CHECK(hasDiagnostic(ds, "scene",
                      "'../elsewhere/scene.yaml' resolved to '" + resolved + "' does not exist"));
  CHECK(hasDiagnostic(ds, "knowledge.ontology", "does not exist"));
  CHECK(hasDiagnostic(ds, "knowledge.rules", "does not exist"));
}

TEST_CASE("a run file naming one knowledge file in two roles is refused at the second", "[config]") {
  // Its errors could not say which role they were about (an XML error of the rules file as the
  // ontology was reported under knowledge.rules).
  TempDir dir;
  dir.write("rules.pl", "% rules\n");
  const auto path = dir.write("run.yaml",
                              "scene: " + sourceDir() + "/configs/scenes/scenario1.yaml\n"
                              "knowledge:\n  ontology: rules.pl\n  rules: rules.pl\n"
                              "planner: {type: krrt}\n");
  const auto ds = diagnosticsOf(path);
  INFO(describe(ds));
  REQUIRE(hasDiagnostic(ds, "knowledge.rules", "names the same file as knowledge.ontology"));
  for (const auto& d : ds)
    if (d.key == "knowledge.rules") CHECK(d.line == 4);
}

TEST_CASE("document markers are accepted around the one document but a second document is not", "[config]") {
  TempDir dir;
  std::ifstream in(sourceDir() + "/configs/scenes/scenario1.yaml");
  std::stringstream text;
  text << in.rdbuf();
  const std::string scene = text.str();
  const std::string urdfFixed = [&] {
    std::string s = scene;
    const auto at = s.find("../robots/");
    REQUIRE(at != std::string::npos);
    return s.replace(at, std::string("../robots/").size(), sourceDir() + "/configs/robots/");
  }();
  CHECK(diagnosticsOf(dir.write("framed.yaml", "---\n" + urdfFixed + "...\n")).empty());
  CHECK(diagnosticsOf(dir.write("trailing.yaml", urdfFixed + "---\n# nothing after it\n")).empty());
  CHECK_FALSE(diagnosticsOf(dir.write("two.yaml", urdfFixed + "---\nname: second\n")).empty());
}

TEST_CASE("a control character or invalid UTF-8 in a YAML file is refused at its line and column", "[config]") {
  // yaml-cpp keeps such bytes inside scalars: a NUL would cut an object's name short.
  TempDir dir;
  struct Case {
    std::string bytes;
    std::string message;
  };
  for (const Case& c : {Case{std::string("na\0me", 5), "U+0000"}, Case{"na\x1bme", "U+001B"},
                        Case{"na\x7fme", "U+007F"}, Case{"na\xffme", "0xFF"}, Case{"na\xc3(me", "invalid UTF-8"},
                        Case{"na\xc0\xafme", "invalid UTF-8"}}) {
    INFO(c.message);
    const auto path = dir.write("control.yaml", "# a scene\nname: " + c.bytes + "\n");
    const auto ds = diagnosticsOf(path);
    REQUIRE(ds.size() == 1);
    CHECK(ds.front().file == path);
    CHECK(ds.front().line == 2);
    CHECK(ds.front().column == 9);
    CHECK_THAT(ds.front().message, Catch::Contains(c.message) && Catch::Contains("not allowed"));
  }
  // Tabs, CRLF line ends and non-ASCII text are YAML.
  const auto ds = diagnosticsOf(dir.write("fine.yaml", "# caf\xc3\xa9 \xe2\x80\x94 ok\r\nname:\tscene\r\n"));
  for (const auto& d : ds) CHECK_THAT(d.message, !Catch::Contains("not allowed"));
}

TEST_CASE("a key longer than YAML's 1024 characters is named as the cause of the syntax error", "[config]") {
  // yaml-cpp says "illegal map value" (block) or "end of map flow not found" (flow) at a place
  // that does not show the key.
  TempDir dir;
  const std::string key(1100, 'k');
  for (const std::string& text : {"name: x\n" + key + ": 1\n", "name: x\nobjects:\n  - {" + key + ": 1}\n"}) {
    const auto ds = diagnosticsOf(dir.write("long_key.yaml", text));
    INFO(describe(ds));
    REQUIRE(ds.size() == 1);
    CHECK(ds.front().line >= 2);
    CHECK_THAT(ds.front().message, Catch::Contains("a key of 1100 characters") && Catch::Contains("1024"));
  }
  // 1024 is still a key.
  for (const auto& d : diagnosticsOf(dir.write("key_1024.yaml", "name: x\n" + std::string(1024, 'k') + ": 1\n")))
    CHECK_THAT(d.message, !Catch::Contains("YAML syntax error"));
}

TEST_CASE("a YAML merge key is named as unsupported", "[config]") {
  TempDir dir;
  const auto ds = diagnosticsOf(dir.write("merge.yaml", "base: &b {name: x}\n<<: *b\n"));
  INFO(describe(ds));
  CHECK(std::any_of(ds.begin(), ds.end(), [](const Diagnostic& d) {
    return d.message.find("merge keys are not supported") != std::string::npos && d.line == 2;
  }));
}

TEST_CASE("an initial joint just past its limit is printed with the digits that show it", "[config]") {
  auto scene = inlineScene();
  const auto& joint = scene.robotModel->joints()[static_cast<std::size_t>(scene.robotModel->armJoints()[0])];
  scene.robot.initialJoints[0] = joint.limits.upper + 2e-6;
  const auto ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "robot.initial_joints[0]");
  // "2.967062 rad ... [-2.967060, 2.967060]", not "2.9671 ... [-2.9671, 2.9671]".
  const std::string& m = ds[0].message;
  const std::string value = m.substr(0, m.find(' '));
  const std::string upper = m.substr(m.find(", ") + 2, m.find("] rad") - m.find(", ") - 2);
  CHECK(value != upper);
}

TEST_CASE("run files are told apart from scene files by their scene key", "[config]") {
  CHECK(isRunFile(sourceDir() + "/configs/runs/scenario1.yaml"));
  CHECK_FALSE(isRunFile(sourceDir() + "/configs/scenes/scenario1.yaml"));
  CHECK_FALSE(isRunFile(sourceDir() + "/tests/data/bad/syntax_error.yaml"));
  CHECK_FALSE(isRunFile(sourceDir() + "/no/such/file.yaml"));
}

TEST_CASE("loadRun reads the planner, physics, goal and validity blocks", "[config]") {
  TempDir dir;
  const auto path = dir.write(
      "run.yaml",
      "scene: " + sourceDir() +
          "/configs/scenes/scenario1.yaml\n"
          "engine: bullet\n"
          "physics: {time_step: 0.002, solver_iterations: 20, max_speed: 10, motor_gain: 2}\n"
          "knowledge: {ontology: " +
          sourceDir() + "/configs/knowledge/kpmp.owl, rules: " + sourceDir() +
          "/configs/knowledge/reasoning.pl}\n"
          "goal: {position_tolerance: 0.03, orientation_tolerance: 0.2, uncertainty_sigmas: 3}\n"
          "validity: {contact_velocity_threshold: 0.2, target_move_tolerance: 0.005, fall_height: "
          "0.05}\n"
          "planner: {type: sst, max_time: 5, max_iterations: 300, bias: 0.4, robustness_threshold: "
          "0.9,"
          " confidence_samples: 4, control_samples: 6, control_duration: [2, 9], velocity_scale: "
          "0.25,"
          " rotation_weight: 0.1, seed: 18446744073709551615, threads: 3}\n");
  const RunConfig run = loadRun(path, kEngines);
  CHECK(run.engine == "bullet");
  CHECK(run.physics.timeStep == Approx(0.002));
  CHECK(run.physics.solverIterations == 20);
  CHECK(run.physics.maxSpeed == Approx(10));
  CHECK(run.physics.motorGain == Approx(2));
  CHECK(run.goal.positionTolerance == Approx(0.03));
  CHECK(run.goal.orientationTolerance == Approx(0.2));
  CHECK(run.goal.uncertaintySigmas == Approx(3));
  CHECK(run.validity.contactVelocityThreshold == Approx(0.2));
  CHECK(run.validity.targetMoveTolerance == Approx(0.005));
  CHECK(run.validity.fallHeight == Approx(0.05));
  CHECK(run.planner.type == "sst");
  CHECK(run.planner.maxTime == Approx(5));
  CHECK(run.planner.maxIterations == 300);
  CHECK(run.planner.bias == Approx(0.4));
  CHECK(run.planner.robustnessThreshold == Approx(0.9));
  CHECK(run.planner.confidenceSamples == 4);
  CHECK(run.planner.controlSamples == 6);
  CHECK(run.planner.controlDuration[0] == 2);
  CHECK(run.planner.controlDuration[1] == 9);
  CHECK(run.planner.velocityScale == Approx(0.25));
  CHECK(run.planner.rotationWeight == Approx(0.1));
  CHECK(run.planner.seed == 18446744073709551615ull);
  CHECK(run.planner.threads == 3);
  // Without an engine list the loader cannot judge the engine name; the CLI passes one.
  CHECK_NOTHROW(loadRun(path));
}

TEST_CASE("validateRunParameters checks every range", "[config]") {
  RunConfig run;
  run.knowledge.ontology = "k.owl";
  run.knowledge.rules = "k.pl";
  CHECK(validateRunParameters(run).empty());

  auto keysOf = [](const std::vector<Diagnostic>& ds) {
    std::vector<std::string> keys;
    for (const auto& d : ds) keys.push_back(d.key);
    return keys;
  };
  RunConfig bad = run;
  bad.planner.bias = -0.1;
  bad.planner.robustnessThreshold = 1.01;
  bad.planner.confidenceSamples = 0;
  bad.planner.controlSamples = -3;
  bad.planner.controlDuration = {{0, 10}};
  bad.planner.threads = 0;
  bad.planner.maxTime = 0;
  bad.planner.type = "prm";
  bad.physics.timeStep = -0.01;
  bad.physics.solverIterations = 0;
  bad.goal.uncertaintySigmas = std::nan("");
  bad.validity.fallHeight = 0;
  const auto keys = keysOf(validateRunParameters(bad));
  for (const char* key :
       {"planner.bias", "planner.robustness_threshold", "planner.confidence_samples",
        "planner.control_samples", "planner.control_duration", "planner.threads",
        "planner.max_time", "planner.type", "physics.time_step", "physics.solver_iterations",
        "goal.uncertainty_sigmas", "validity.fall_height"}) {
    INFO(key);
    CHECK(std::count(keys.begin(), keys.end(), key) == 1);
  }
  CHECK(keys.size() == 12);

  RunConfig reversed = run;
  reversed.planner.controlDuration = {{9, 3}};
  const auto ds = validateRunParameters(reversed);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].message.find("reversed") != std::string::npos);

  // Values that pass a plain range check but cannot make a plan, or overrun every time limit.
  auto only = [&](RunConfig r, const char* key) {
    const auto found = validateRunParameters(r);
    INFO(key << ": " << (found.empty() ? std::string("accepted") : found[0].message));
    REQUIRE(found.size() == 1);
    CHECK(found[0].key == key);
  };
  RunConfig all = run;
  all.planner.robustnessThreshold = 1.0;  // c > R keeps an edge: none would be kept
  only(all, "planner.robustness_threshold");
  all = run;
  all.physics.timeStep = 1e-6;  // a second of motion would be a million steps
  only(all, "physics.time_step");
  all = run;
  all.planner.controlDuration = {{5, kMaxControlSteps + 1}};
  only(all, "planner.control_duration");
  all = run;
  all.physics.maxSpeed = 1e-9;  // every step of every motion would count as a blow-up
  only(all, "physics.max_speed");
  all = run;
  all.physics.motorGain = 1e308;  // times a zero finger error: NaN, reported as the objects blowing up
  only(all, "physics.motor_gain");
  all = run;
  all.planner.rotationWeight = 1e308;  // pose distances overflowed to inf
  only(all, "planner.rotation_weight");
  all = run;
  all.planner.robustnessThreshold = 0.99;
  all.physics.motorGain = 1000;
  all.planner.rotationWeight = 1000;
  all.physics.timeStep = kMinTimeStep;
  all.planner.controlDuration = {{5, kMaxControlSteps}};
  CHECK(validateRunParameters(all).empty());
}

TEST_CASE("validateScene accepts a clean inline scene", "[config]") {
  const auto scene = inlineScene();
  const auto ds = validateScene(scene);
  INFO(describe(ds));
  CHECK(ds.empty());
}

TEST_CASE("validateScene refuses an end effector that the last arm joint does not move", "[config]") {
  auto scene = inlineScene();
  scene.robot.endEffector = scene.robotModel->links().front().name;  // the base link
  const auto ds = validateScene(scene);
  INFO(describe(ds));
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "robot.end_effector");
  CHECK(ds[0].message.find("does not move with the last arm joint") != std::string::npos);
}

TEST_CASE("a scene whose fingers do not slide along the end effector's y axis is refused at robot.end_effector",
          "[config]") {
  // R_goal closes the fingers along the TCP's y axis: fingers sliding along x passed kpmp check,
  // and every grasp would have closed beside the target.
  TempDir dir;
  std::string urdf;
  {
    std::ifstream in(urdfPath());
    urdf.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  // The fingers are the last two joints of the file.
  for (const char* axis : {"<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 -1 0\"/>"}) {
    const auto at = urdf.rfind(axis);
    REQUIRE(at != std::string::npos);
    urdf.replace(at, std::string(axis).size(), "<axis xyz=\"1 0 0\"/>");
  }
  const std::string turned = dir.write("turned.urdf", urdf);
  std::string yaml = sceneYaml(kTargetLine);
  yaml.replace(yaml.find(urdfPath()), urdfPath().size(), turned);
  const auto ds = diagnosticsOf(dir.write("turned.yaml", yaml));
  INFO(describe(ds));
  CHECK(hasDiagnostic(ds, "robot.end_effector", "slides along (1.000, 0.000, 0.000)"));
  // The shipped gripper passes.
  CHECK(diagnosticsOf(dir.write("shipped.yaml", sceneYaml(kTargetLine))).empty());
}

TEST_CASE("validateScene refuses gravity beyond 10 g", "[config]") {
  auto scene = inlineScene();
  scene.gravity = Vec3(0, 0, -1e12);
  const auto ds = validateScene(scene);
  INFO(describe(ds));
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "gravity");
  scene.gravity = Vec3(0, 0, -9.81);
  CHECK(validateScene(scene).empty());
}

TEST_CASE("validateScene refuses gravity that does not point down", "[config]") {
  // Objects rest on a level table and falls are measured along z: upward gravity let objects
  // fly 5 m while "on table" said yes.
  auto scene = inlineScene();
  for (const Vec3& g : {Vec3(0, 0, 9.81), Vec3(9.81, 0, 0), Vec3(0, 0, 0), Vec3(1.5, 0, -9.81), Vec3(0, 0, -0.1)}) {
    INFO(g.transpose());
    scene.gravity = g;
    const auto ds = validateScene(scene);
    REQUIRE(ds.size() == 1);
    CHECK(ds[0].key == "gravity");
    CHECK_THAT(ds[0].message, Catch::Contains("must point down"));
  }
  for (const Vec3& g : {Vec3(0, 0, -1.62), Vec3(0.5, 0, -9.81), Vec3(0, 0, -9.81)}) {
    scene.gravity = g;
    CHECK(validateScene(scene).empty());
  }
}

TEST_CASE("validateScene refuses control characters in names", "[config]") {
  // YAML escapes put them past the file's own check: "blo\0cker", "blo\ncker", "\e[31m".
  auto scene = inlineScene();
  for (const std::string& bad : {std::string("blo\0cker", 8), std::string("blo\ncker"), std::string("\x1b[31mred"),
                                std::string("c1\xc2\x85")}) {
    scene.objects[1].name = bad;
    const auto ds = validateScene(scene);
    REQUIRE(ds.size() == 1);
    CHECK(ds[0].key == "objects[1].name");
    CHECK_THAT(ds[0].message, Catch::Contains("control character"));
  }
  scene.objects[1].name = "bl\xc3\xb6" "cker";  // non-ASCII text is fine (split: \xb6c would be one escape)
  CHECK(validateScene(scene).empty());
}

TEST_CASE("validateScene catches interpenetrating objects built inline", "[config]") {
  auto scene = inlineScene();
  scene.objects[1].pose.position.x() = 0.69;  // box x in [0.66, 0.72] cuts into the target
  const auto ds = validateScene(scene);
  INFO(describe(ds));
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "objects[1].pose");
  CHECK(ds[0].message.find("interpenetrates 'target'") != std::string::npos);

  // Touching (within the 1 mm tolerance) is allowed: the box face at the cylinder's side.
  scene.objects[1].pose.position.x() = 0.72 - 0.025 - 0.03 - 0.0005;
  CHECK(validateScene(scene).empty());
}

TEST_CASE("validateScene reports an object overlapping many others once", "[config]") {
  // 300 copies of one box: one diagnostic per copy (at the first object it cuts into), not one
  // per pair (44850).
  auto scene = inlineScene();
  const ObjectDescription box = scene.objects[1];
  for (int i = 0; i < 300; ++i) {
    ObjectDescription copy = box;
    copy.name = "copy" + std::to_string(i);
    scene.objects.push_back(copy);
  }
  const auto ds = validateScene(scene);
  REQUIRE(ds.size() == 300);
  CHECK(ds.back().key == "objects[" + std::to_string(scene.objects.size() - 1) + "].pose");
  CHECK_THAT(ds.back().message, Catch::Contains("interpenetrates '" + box.name + "'"));
}

TEST_CASE("validateScene tests cylinders against boxes exactly, not by bounding box", "[config]") {
  auto scene = inlineScene();
  // The box's corner lies inside the cylinder's bounding square but outside the cylinder.
  const double offset = 0.025 / std::sqrt(2.0) + 0.003;
  scene.objects[1].pose.position = Vec3(0.72 - 0.03 - offset, -0.06 - offset, 0.45);
  CHECK(validateScene(scene).empty());
  // Pushed 6 mm further diagonally, the corner is inside the cylinder.
  scene.objects[1].pose.position += Vec3(0.006, 0.006, 0.0);
  const auto ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].message.find("interpenetrates") != std::string::npos);
}

TEST_CASE("validateScene catches floating, sunk, tilted and off-table objects", "[config]") {
  auto scene = inlineScene();
  scene.objects[1].pose.position.z() = 0.46;
  auto ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "objects[1].pose");
  CHECK(ds[0].message.find("floats 0.0100 m") != std::string::npos);
  CHECK(ds[0].message.find("z = 0.4500") != std::string::npos);
  // Its centre a micrometre inside the table's side edge: half of it overhangs, and it tips off.
  scene = inlineScene();
  scene.objects[1].pose.position.y() = 0.599999;
  ds = validateScene(scene);
  INFO(describe(ds));
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "objects[1].pose");
  CHECK(ds[0].message.find("would tip off") != std::string::npos);
  // A name that prints like another.
  scene = inlineScene();
  scene.objects[1].name = "target ";
  ds = validateScene(scene);
  CHECK(hasDiagnostic(ds, "objects[1].name", "white space"));
  // Uncertainty beyond any pose estimate, printed readably.
  scene = inlineScene();
  scene.uncertainty.positionSigma = 1e308;
  scene.uncertainty.yawSigma = 1e300;
  ds = validateScene(scene);
  INFO(describe(ds));
  CHECK(hasDiagnostic(ds, "uncertainty.position_sigma", "got 1e+308"));
  CHECK(hasDiagnostic(ds, "uncertainty.yaw_sigma", "at most pi"));
  // A second box standing on the first is not floating: it is stacked, which kpmp does not model.
  scene = inlineScene();
  ObjectDescription top = scene.objects[1];
  top.name = "top_box";
  top.shape = Shape::box(Vec3(0.04, 0.04, 0.04));
  top.pose.position.z() = 0.50 + 0.02;
  scene.objects.push_back(top);
  ds = validateScene(scene);
  INFO(describe(ds));
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "objects[2].pose");
  CHECK(ds[0].message.find("'top_box' stands on 'box'") != std::string::npos);
  CHECK(ds[0].message.find("stacking is not supported") != std::string::npos);
  scene = inlineScene();

  scene.objects[1].pose.position.z() = 0.44;
  ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].message.find("sunk 0.0100 m") != std::string::npos);

  // Within the 2 mm rest tolerance.
  scene.objects[1].pose.position.z() = 0.4515;
  CHECK(validateScene(scene).empty());

  scene.objects[1].pose = Pose::fromXyzRpy(Vec3(0.57, 0, 0.45), Vec3(0.2, 0, 0));
  ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].message.find("tilted") != std::string::npos);

  // A box turned onto another face and a cylinder lying on its side both rest.
  scene.objects[1].pose = Pose::fromXyzRpy(Vec3(0.57, 0, 0.40 + 0.06), Vec3(M_PI / 2, 0, 0.4));
  CHECK(validateScene(scene).empty());
  scene.objects[0].pose = Pose::fromXyzRpy(Vec3(0.72, 0.1, 0.425), Vec3(M_PI / 2, 0, 0));
  CHECK(validateScene(scene).empty());

  scene = inlineScene();
  scene.objects[1].pose.position.y() = 0.7;
  ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].message.find("not above the table") != std::string::npos);
}

TEST_CASE("validateScene checks roles, names and physical values inline", "[config]") {
  auto scene = inlineScene();
  scene.objects[1].role = BodyRole::Target;
  auto ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "objects[1].role");

  scene = inlineScene();
  scene.objects[0].role = BodyRole::Manipulatable;
  ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "objects");
  CHECK_THROWS_AS(scene.targetIndex(), Error);

  scene = inlineScene();
  scene.objects[1].name = "target";
  scene.objects[1].sourceLine = 12;
  ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "objects[1].name");
  CHECK(ds[0].line == 12);

  scene = inlineScene();
  scene.objects[1].mass = 0.0;
  scene.objects[1].friction = -0.1;
  scene.objects[1].restitution = 1.5;
  scene.objects[1].shape.size.y() = std::nan("");
  scene.table.friction = -1;
  scene.uncertainty.yawSigma = -0.01;
  ds = validateScene(scene);
  INFO(describe(ds));
  for (const char* key : {"objects[1].mass", "objects[1].friction", "objects[1].restitution",
                          "objects[1].shape.size[1]", "table.friction", "uncertainty.yaw_sigma"})
    CHECK(hasDiagnostic(ds, key));
  CHECK(ds.size() == 6);
}

TEST_CASE("validateScene checks the robot: joints, limits, end effector, clearance", "[config]") {
  auto scene = inlineScene();
  scene.robot.initialJoints.pop_back();
  auto ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "robot.initial_joints");

  scene = inlineScene();
  scene.robot.initialJoints[1] = -2.2;  // A2 is limited to +-120 deg
  ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "robot.initial_joints[1]");
  CHECK(ds[0].message.find("-126.1 deg") != std::string::npos);

  scene = inlineScene();
  scene.robot.endEffector = "tcp";
  ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "robot.end_effector");

  // Arm stretched forward and down: the forearm goes through the objects.
  scene = inlineScene();
  scene.robot.initialJoints = {0.0, -1.5, 0.0, 0.8, 0.0, 0.0, 0.0};
  ds = validateScene(scene);
  INFO(describe(ds));
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "robot.initial_joints");
  CHECK(ds[0].message.find("intersects 'target'") != std::string::npos);
  // With the objects out of the way it still reaches below the table top.
  scene.objects.resize(1);
  scene.objects[0].pose.position.y() = 0.45;
  ds = validateScene(scene);
  INFO(describe(ds));
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].message.find("intersects the table") != std::string::npos);

  scene = inlineScene();
  scene.robotModel = nullptr;
  ds = validateScene(scene);
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "robot.urdf");
}

TEST_CASE("in every shipped scene the direct pre-grasp pose is blocked by a manipulatable object",
          "[config]") {
  for (const auto& file : yamlFiles(sourceDir() + "/configs/scenes")) {
    INFO(file);
    const auto scene = loadScene(file);
    const auto& robot = *scene->robotModel;
    const auto& target = scene->objects[static_cast<std::size_t>(scene->targetIndex())];
    // The gripper's collision boxes relative to the TCP, from FK at the start configuration.
    const double finger = robot.fingerPositionForOpening(scene->robot.gripperOpening);
    const auto poses = robot.linkPoses(scene->robot.basePose, scene->robot.initialJoints, finger);
    const int tcp = robot.findLink(scene->robot.endEffector);
    REQUIRE(tcp >= 0);
    const Pose tcpInverse = poses[static_cast<std::size_t>(tcp)].inverse();

    // Horizontal approach from the robot base towards the target, fingers closing sideways,
    // TCP at the target's centre: the pose a straight reach would end in.
    Vec3 approach = target.pose.position - scene->robot.basePose.position;
    approach.z() = 0.0;
    approach.normalize();
    const Vec3 closing = Vec3::UnitZ().cross(approach);
    Mat3 r;
    r.col(0) = closing.cross(approach);
    r.col(1) = closing;
    r.col(2) = approach;
    const Pose preGrasp(target.pose.position, Quat(r));

    bool blockedByManipulatable = false;
    bool hitsFixed = false;
    for (const char* linkName : {"gripper_body", "gripper_finger_left", "gripper_finger_right"}) {
      const int link = robot.findLink(linkName);
      REQUIRE(link >= 0);
      for (const auto& c : robot.links()[static_cast<std::size_t>(link)].collisions) {
        Box g;
        g.pose = preGrasp * (tcpInverse * poses[static_cast<std::size_t>(link)]) * c.origin;
        g.halfExtents = c.shape.localHalfExtents();
        for (const auto& o : scene->objects) {
          if (o.role == BodyRole::Target) continue;
          Box b;
          b.pose = o.pose;
          b.halfExtents = o.shape.localHalfExtents();
          if (!g.overlaps(b)) continue;
          if (o.role == BodyRole::Manipulatable) blockedByManipulatable = true;
          if (o.role == BodyRole::Fixed) hitsFixed = true;
        }
      }
    }
    CHECK(blockedByManipulatable);
    // Pushing the blockers away must be enough: the pre-grasp pose itself is clear of fixed
    // obstacles.
    CHECK_FALSE(hitsFixed);
  }
}

TEST_CASE("a pipe or a device given as an input file is refused, not read", "[config]") {
  // Reading a FIFO blocks until a writer comes, /dev/zero never ends: both must fail at once.
  TempDir dir;
  const std::string fifo = (dir.path / "scene.fifo").string();
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK(inputFileProblem(fifo).find("not a regular file") != std::string::npos);
  CHECK(inputFileProblem("/dev/zero").find("not a regular file") != std::string::npos);
  CHECK(inputFileProblem((dir.path / "missing.yaml").string()) == "does not exist");
  CHECK(inputFileProblem(dir.path.string()).find("directory") != std::string::npos);
  CHECK(inputFileProblem(dir.write("ok.yaml", "a: 1\n")).empty());
  // A symbolic link loop, or a link to nothing, is named as such, not as a missing file.
  const std::string loop = (dir.path / "loop.yaml").string();
  REQUIRE(::symlink(loop.c_str(), loop.c_str()) == 0);
  CHECK(inputFileProblem(loop) == "is a loop of symbolic links");
  const std::string dangling = (dir.path / "dangling.yaml").string();
  REQUIRE(::symlink((dir.path / "nowhere.yaml").c_str(), dangling.c_str()) == 0);
  CHECK(inputFileProblem(dangling) == "is a symbolic link to a file that does not exist");

  for (const std::string& path : {fifo, std::string("/dev/zero")}) {
    const auto ds = diagnosticsOf(path);
    INFO(describe(ds));
    REQUIRE(ds.size() == 1);
    CHECK(ds.front().message.find("not a regular file") != std::string::npos);
  }
  // Named by a run file's scene key: reported there, with the key's line.
  const std::string run = dir.write(
      "run.yaml", "scene: scene.fifo\nengine: ode\nknowledge: {ontology: " + std::string(KPMP_SOURCE_DIR) +
                      "/configs/knowledge/kpmp.owl, rules: " + std::string(KPMP_SOURCE_DIR) +
                      "/configs/knowledge/reasoning.pl}\n");
  const auto ds = diagnosticsOf(run);
  INFO(describe(ds));
  CHECK(hasDiagnostic(ds, "scene", "not a regular file"));
}

TEST_CASE("numbers tagged !!float or !!int load, numbers tagged as strings do not", "[config]") {
  TempDir dir;
  const std::string good = dir.write(
      "good.yaml", sceneYaml("  - {name: target, role: target, shape: {type: cylinder, radius: 0.025, length: 0.15},"
                             " pose: {xyz: [0.72, 0, 0.475]}, mass: !!float 0.2}\n"));
  CHECK(diagnosticsOf(good).empty());
  const std::string bad = dir.write(
      "bad.yaml", sceneYaml("  - {name: target, role: target, shape: {type: cylinder, radius: 0.025, length: 0.15},"
                            " pose: {xyz: [0.72, 0, 0.475]}, mass: !custom 0.2}\n"));
  const auto ds = diagnosticsOf(bad);
  INFO(describe(ds));
  CHECK(hasDiagnostic(ds, "objects[0].mass", "tagged !custom"));
}

TEST_CASE("a robot that is not an arm with a parallel two-finger gripper is refused at robot.urdf",
          "[scene][errors]") {
  std::ifstream in(urdfPath());
  const std::string stock((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  SceneDescription scene = inlineScene();
  // The scene's problems with the stock URDF edited: every `from` replaced by `to`.
  auto validateEdited = [&](const std::string& from, const std::string& to) {
    std::string xml = stock;
    REQUIRE(xml.find(from) != std::string::npos);
    for (std::size_t at = xml.find(from); at != std::string::npos; at = xml.find(from, at + to.size()))
      xml.replace(at, from.size(), to);
    scene.robotModel = RobotModel::fromUrdfString(xml, scene.robot.urdfPath);
    return validateScene(scene);
  };
  SECTION("finger joints fixed") {
    const auto ds = validateEdited("type=\"prismatic\"", "type=\"fixed\"");
    INFO(describe(ds));
    REQUIRE(ds.size() == 1);
    CHECK(ds[0].key == "robot.urdf");
    CHECK(ds[0].message.find("no prismatic finger joints") != std::string::npos);
  }
  SECTION("one finger joint fixed: not a parallel gripper") {
    const auto ds = validateEdited("<joint name=\"gripper_finger_left_joint\" type=\"prismatic\">",
                                   "<joint name=\"gripper_finger_left_joint\" type=\"fixed\">");
    INFO(describe(ds));
    REQUIRE(ds.size() == 1);
    CHECK(ds[0].key == "robot.urdf");
    CHECK(ds[0].message.find("has 1 prismatic finger joint:") != std::string::npos);
  }
  SECTION("both fingers opening the same way (a flipped axis)") {
    const auto ds = validateEdited("<axis xyz=\"0 -1 0\"/>", "<axis xyz=\"0 1 0\"/>");
    INFO(describe(ds));
    REQUIRE(ds.size() == 1);
    CHECK(ds[0].key == "robot.urdf");
    CHECK(ds[0].message.find("do not open in opposite directions") != std::string::npos);
  }
  SECTION("a finger mounted on the elbow, not on the hand") {
    const std::string joint = "<joint name=\"gripper_finger_left_joint\" type=\"prismatic\">\n    <parent link=";
    const auto ds = validateEdited(joint + "\"gripper_body\"/>", joint + "\"lwr_link_3\"/>");
    INFO(describe(ds));
    REQUIRE_FALSE(ds.empty());
    CHECK(ds[0].key == "robot.urdf");
    CHECK(ds[0].message.find("does not move with the last arm joint") != std::string::npos);
  }
  SECTION("every arm joint fixed: nothing to plan") {
    scene.robot.initialJoints.clear();
    const auto ds = validateEdited("type=\"revolute\"", "type=\"fixed\"");
    INFO(describe(ds));
    REQUIRE_FALSE(ds.empty());
    CHECK(ds[0].key == "robot.urdf");
    CHECK(ds[0].message.find("has no arm joint") != std::string::npos);
  }
  SECTION("the fingers' collision boxes removed") {
    const auto ds = validateEdited(
        "<collision>\n      <origin xyz=\"0 0.008 0.0375\" rpy=\"0 0 0\"/>\n      <geometry><box size=\"0.02 0.016 "
        "0.075\"/></geometry>\n    </collision>",
        "");
    INFO(describe(ds));
    REQUIRE(ds.size() == 1);
    CHECK(ds[0].key == "robot.urdf");
    CHECK(ds[0].message.find("finger link 'gripper_finger_left'") != std::string::npos);
  }
}

TEST_CASE("a scene with more objects than kpmp plans among is one error at objects", "[scene][errors]") {
  SceneDescription scene = inlineScene();
  const ObjectDescription pebble = scene.objects.back();
  while (scene.objects.size() <= SceneDescription::kMaxObjects) scene.objects.push_back(pebble);
  const auto ds = validateScene(scene);
  INFO(describe(ds));
  REQUIRE(ds.size() == 1);
  CHECK(ds[0].key == "objects");
  CHECK(ds[0].message.find("kpmp plans among at most 500") != std::string::npos);
}

TEST_CASE("a URDF with more links than a robot has is refused before its checks walk the chain", "[robot][errors]") {
  // A generated chain of fixed links between the base and the first joint: the per-joint checks
  // walk the chain above each joint, so 100000 links kept kpmp check busy for minutes.
  std::string xml = "<robot name=\"chain\">\n  <link name=\"l0\"/>\n";
  for (std::size_t i = 1; i <= RobotModel::kMaxLinks; ++i)
    xml += "  <link name=\"l" + std::to_string(i) + "\"/>\n  <joint name=\"j" + std::to_string(i) +
           "\" type=\"fixed\"><parent link=\"l" + std::to_string(i - 1) + "\"/><child link=\"l" +
           std::to_string(i) + "\"/></joint>\n";
  xml += "</robot>\n";
  try {
    RobotModel::fromUrdfString(xml, "chain.urdf");
    FAIL("a URDF of 1001 links loaded");
  } catch (const Error& e) {
    CHECK(e.diagnostics().front().file == "chain.urdf");
    CHECK(e.diagnostics().front().message.find("has 1001 links; kpmp loads robots of at most 1000") != std::string::npos);
  }
}

TEST_CASE("a scene file given as a run file is one error that says so", "[config][errors]") {
  try {
    loadRun(sourceDir() + "/configs/scenes/scenario1.yaml");
    FAIL("a scene file loaded as a run");
  } catch (const Error& e) {
    REQUIRE(e.diagnostics().size() == 1);
    CHECK(e.diagnostics().front().key == "scene");
    CHECK(e.diagnostics().front().message.find("this is a scene file") != std::string::npos);
  }
}
