// `kpmp check` end to end: runs the real binary (KPMP_CLI, set by kpmp_add_test) on the shipped
// configs and on every file of the bad corpus, and checks exit codes and what is printed.
#include <catch2/catch.hpp>

#include "tests/core/bad_corpus.h"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <initializer_list>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string sourceDir() { return KPMP_SOURCE_DIR; }

std::string cliPath() {
  if (const char* env = std::getenv("KPMP_CLI")) return env;
  return std::string(KPMP_BINARY_DIR) + "/apps/kpmp/kpmp";
}

struct Result {
  int exitCode = -1;
  std::string output;  // stdout and stderr together
};

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

Result runCommand(const std::string& arguments);

Result runCheck(const std::vector<std::string>& files) {
  std::string arguments = "check";
  for (const auto& f : files) arguments += " " + quote(f);
  return runCommand(arguments);
}

Result runCommand(const std::string& arguments) {
  const std::string command = quote(cliPath()) + " " + arguments + " 2>&1";
  Result r;
  FILE* pipe = ::popen(command.c_str(), "r");
  REQUIRE(pipe);
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0)
    r.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string readText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

/// `kpmp check` on `text` written to a file `name` in a fresh temporary directory.
Result checkText(const std::string& name, const std::string& text) {
  const auto dir = fs::temp_directory_path() / ("kpmp_check_text_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream((dir / name).string()) << text;
  Result r = runCheck({(dir / name).string()});
  fs::remove_all(dir);
  return r;
}

/// A run file at `runPath` for `scenePath` in ODE with the shipped knowledge and the defaults.
void writeMinimalRun(const std::string& runPath, const std::string& scenePath) {
  const std::string configs = sourceDir() + "/configs";
  std::ofstream(runPath) << "scene: " << scenePath << "\nengine: ode\nknowledge: {ontology: " << configs
                         << "/knowledge/kpmp.owl, rules: " << configs << "/knowledge/reasoning.pl}\n"
                         << "planner: {type: krrt, max_time: 60}\n";
}

/// configs/scenes/scenario1.yaml with `from` replaced by `to` and the URDF path made absolute,
/// so that the edited copy can live anywhere.
std::string editedScenario1(const std::string& from, const std::string& to) {
  const std::string configs = sourceDir() + "/configs";
  std::string scene = readText(configs + "/scenes/scenario1.yaml");
  const std::size_t at = scene.find(from);
  REQUIRE(at != std::string::npos);
  scene.replace(at, from.size(), to);
  const std::size_t urdf = scene.find("../robots/");
  REQUIRE(urdf != std::string::npos);
  scene.replace(urdf, std::string("../robots/").size(), configs + "/robots/");
  return scene;
}

/// 1-based line of the first `needle` in `text`.
int lineOf(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

using kpmp::test::yamlFiles;
using kpmp::test::Expected;
using kpmp::test::readManifest;

}  // namespace

TEST_CASE("kpmp check exits 2 on every bad file and names file, line and key", "[cli]") {
  REQUIRE(fs::exists(cliPath()));
  for (const auto& e : readManifest()) {
    const std::string path = sourceDir() + "/tests/data/bad/" + e.file;
    const Result r = runCheck({path});
    INFO(e.file << "\n" << r.output);
    CHECK(r.exitCode == 2);
    // "file:line:column: key: message", one diagnostic per line.
    bool found = false;
    std::istringstream lines(r.output);
    std::string line;
    const std::string prefix = path + ":" + std::to_string(e.line) + ":";
    while (std::getline(lines, line))
      if (line.rfind(prefix, 0) == 0 && line.find(e.key) != std::string::npos) found = true;
    CHECK(found);
  }
}

TEST_CASE("kpmp check reports every bad file in one run, not just the first", "[cli]") {
  const auto manifest = readManifest();
  std::vector<std::string> files;
  for (const auto& e : manifest) files.push_back(sourceDir() + "/tests/data/bad/" + e.file);
  files.push_back(sourceDir() + "/configs/scenes/scenario1.yaml");
  const Result r = runCheck(files);
  INFO(r.output);
  CHECK(r.exitCode == 2);
  for (const auto& e : manifest) {
    INFO(e.file);
    CHECK(r.output.find(e.file + ":" + std::to_string(e.line) + ":") != std::string::npos);
  }
  CHECK(r.output.find("scenario1.yaml: scene OK") != std::string::npos);
  CHECK(r.output.find(std::to_string(manifest.size()) + " bad") != std::string::npos);
}

namespace {
/// `kpmp check` on every YAML file of a shipped folder: exit 0 and each of `parts` in the output.
void checkShipped(const std::string& folder, std::initializer_list<const char*> parts) {
  const auto files = yamlFiles(sourceDir() + "/" + folder);
  REQUIRE_FALSE(files.empty());
  const Result r = runCheck(files);
  INFO(r.output);
  CHECK(r.exitCode == 0);
  for (const char* part : parts) CHECK(r.output.find(part) != std::string::npos);
}
}  // namespace

TEST_CASE("kpmp check exits 0 on the shipped scenes and prints their summary", "[cli]") {
  checkShipped("configs/scenes",
               {"scene 'scenario1'", "scene 'scenario2'", "scene 'scenario3'", "scene 'real_robot'",
                "target", "manipulatable", "fixed", "lwr_joint_7", "[-170, 170]", "[-120, 120]",
                "gripper_tcp", "end-effector frame 'gripper_tcp', initial pose xyz",
                "class TallThinObject", "cylinder r 0.025 h 0.150 m"});
}

TEST_CASE("kpmp check exits 0 on the shipped run files and prints the run parameters", "[cli]") {
  checkShipped("configs/runs",
               {"run OK", "engine ode", "planner krrt", "bias B 0.3", "R_threshold 0.6",
                "duration [5, 40] steps", "time step 0.005 s"});
}

TEST_CASE("kpmp check reads a URDF as a robot and names the line of a bad link", "[cli]") {
  const std::string shipped = sourceDir() + "/configs/robots/kuka_lwr_gripper.urdf";
  const Result good = runCheck({shipped});
  INFO(good.output);
  CHECK(good.exitCode == 0);
  CHECK(good.output.find("URDF OK") != std::string::npos);
  CHECK(good.output.find("arm joints (7)") != std::string::npos);
  // An <inertial> without <mass>, in a file not named .urdf: urdfdom's error, at the link.
  std::string urdf = readText(shipped);
  const auto at = urdf.find("<mass ");
  REQUIRE(at != std::string::npos);
  urdf.erase(at, urdf.find("/>", at) + 2 - at);
  const auto linkLine = 1 + std::count(urdf.begin(), urdf.begin() + static_cast<std::ptrdiff_t>(urdf.rfind("<link ", at)), '\n');
  const Result r = checkText("robot.xml", urdf);
  INFO(r.output);
  CHECK(r.exitCode == 2);
  CHECK(r.output.find("robot.xml:" + std::to_string(linkLine) +
                      ": urdf: not a valid URDF: Inertial element must have a mass element") != std::string::npos);
  CHECK(r.output.find("link.cpp") == std::string::npos);
  CHECK(r.output.find("YAML") == std::string::npos);
}

TEST_CASE("kpmp check prints a huge static base mass in exponent form", "[cli]") {
  // The base is fixed to the world, so any mass is accepted; printed with %f it took 300 digits.
  std::string urdf = readText(sourceDir() + "/configs/robots/kuka_lwr_gripper.urdf");
  const std::string baseMass = "<mass value=\"1.2\"/>";
  const auto at = urdf.find(baseMass);
  REQUIRE(at != std::string::npos);
  REQUIRE(urdf.rfind("<link ", at) == urdf.find("<link name=\"lwr_base_link\""));
  urdf.replace(at, baseMass.size(), "<mass value=\"1e300\"/>");
  const Result r = checkText("heavy.urdf", urdf);
  INFO(r.output);
  CHECK(r.exitCode == 0);
  CHECK(r.output.find("total mass 1e+300 kg") != std::string::npos);
  CHECK(r.output.size() < 1000);
}

TEST_CASE("an unknown command is bad input that names it and the commands there are", "[cli]") {
  const Result r = runCommand("frobnicate x.yaml");
  INFO(r.output);
  CHECK(r.exitCode == 2);
  CHECK_THAT(r.output, Catch::Contains("unknown command 'frobnicate'") && Catch::Contains("check"));
}

TEST_CASE("kpmp check on a missing file is bad input", "[cli]") {
  const Result r = runCheck({sourceDir() + "/no/such/scene.yaml"});
  INFO(r.output);
  CHECK(r.exitCode == 2);
  CHECK(r.output.find("does not exist") != std::string::npos);
}

TEST_CASE("kpmp check names an ontology, a rules file or a plan for what it is and where it is read", "[cli]") {
  const std::string plan = std::string(KPMP_BINARY_DIR) + "/cli_check_plan.json";
  std::ofstream(plan) << "{\"format\": \"kpmp-plan\", \"format_version\": 1}\n";
  const Result r = runCheck({sourceDir() + "/configs/knowledge/kpmp.owl", sourceDir() + "/configs/knowledge/reasoning.pl", plan});
  INFO(r.output);
  CHECK(r.exitCode == 2);
  CHECK(r.output.find("kpmp.owl: an ontology (OWL) file: check the run file that names it") != std::string::npos);
  CHECK(r.output.find("reasoning.pl: a Prolog rules file") != std::string::npos);
  CHECK(r.output.find("cli_check_plan.json: a JSON file (a plan written by kpmp plan --out?): kpmp execute reads plans") !=
        std::string::npos);
  CHECK(r.output.find("unknown key") == std::string::npos);
  CHECK(r.output.find("not a valid URDF") == std::string::npos);
  std::remove(plan.c_str());
}

TEST_CASE("kpmp check refuses a sweep whose start state one of its planning engines cannot simulate", "[cli][sweep]") {
  // The run file alone is checked in its own engine (ODE), where the needle rests.
  const std::string data = sourceDir() + "/tests/data/needle";
  const Result run = runCheck({data + "/run.yaml"});
  INFO(run.output);
  CHECK(run.exitCode == 0);
  const Result sweep = runCheck({data + "/sweep.yaml"});
  INFO(sweep.output);
  CHECK(sweep.exitCode == 2);
  // At the line of the body that blew up.
  CHECK(sweep.output.find("scene.yaml:16: objects[1]: in bullet (run both/run/bullet/") != std::string::npos);
  CHECK(sweep.output.find("blown_up after") != std::string::npos);
  CHECK(sweep.output.find("(needle the fastest body there)") != std::string::npos);
}

TEST_CASE("kpmp check exits 0 on the shipped sweep files and prints their size", "[cli][sweep]") {
  checkShipped("configs/bench",
               {"paper.yaml: sweep OK", "sweep 'paper': 1560 runs",
                "3 run files x 2 engines x 1 planners x 20 seeds x 7 bias", "time limit 400 s",
                "20 executions per plan"});
}

TEST_CASE("kpmp check on a sweep finds what kpmp bench would reject in the middle of it", "[cli][sweep]") {
  const fs::path dir = fs::temp_directory_path() / ("kpmp_check_sweep_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& runFile, const std::string& extra) {
    std::ofstream(dir / name) << "name: x\nruns: [" << runFile
                              << "]\nengines: [ode]\nplanners: [krrt]\nseeds: 2\n" << extra
                              << "experiments:\n  - name: a\n";
    return (dir / name).string();
  };
  const std::string scenario1 = sourceDir() + "/configs/runs/scenario1.yaml";
  // Valid alone, invalid with the run file's steered candidates (1 + 1 of k = 1): every run fails.
  const std::string overrides = write("overrides.yaml", scenario1, "set: {control_samples: 1}\n");
  Result r = runCheck({overrides});
  INFO(r.output);
  CHECK(r.exitCode == 2);
  CHECK(r.output.find(overrides + ":8: planner.goal_steered_controls: run a/scenario1/ode/krrt/seed=1") !=
        std::string::npos);
  // An override the run's other keys make invalid is reported at the set (or vary) key giving it.
  const std::string steered = write("steered.yaml", scenario1, "set: {goal_steered_controls: 20}\n");
  r = runCheck({steered});
  INFO(r.output);
  CHECK(r.exitCode == 2);
  CHECK(r.output.find(steered + ":6: planner.goal_steered_controls: run a/scenario1/ode/krrt/seed=1") != std::string::npos);
  // A bad run file is reported at its own line, once.
  const std::string badRun = sourceDir() + "/tests/data/bad/bias_out_of_range.yaml";
  const std::string named = write("bad_run.yaml", badRun, "");
  r = runCheck({named});
  INFO(r.output);
  CHECK(r.exitCode == 2);
  CHECK(r.output.find(badRun + ":10:") != std::string::npos);
  CHECK(r.output.find("planner.bias") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("kpmp check reports an empty R_goal at the key to change, as kpmp plan would", "[cli]") {
  const fs::path dir = fs::temp_directory_path() / ("kpmp_check_goal_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string configs = sourceDir() + "/configs";
  auto writeFile = [&](const std::string& name, const std::string& text) {
    const std::string path = (dir / name).string();
    std::ofstream(path) << text;
    return path;
  };
  auto runFile = [&](const std::string& name, const std::string& scene, const std::string& goal) {
    return writeFile(name, "scene: " + scene + "\nengine: ode\nknowledge: {ontology: " + configs +
                               "/knowledge/kpmp.owl, rules: " + configs + "/knowledge/reasoning.pl}\n" + goal +
                               "planner: {type: krrt, max_time: 60, bias: 0.3, robustness_threshold: 0.6,\n"
                               "          confidence_samples: 10, control_samples: 10, control_duration: [5, 40],\n"
                               "          seed: 1, threads: 2}\n");
  };
  // 3 sigma of 1 cm beside a 2.5 cm radius is more than half the 10 cm opening: the run's sigmas.
  const std::string wide = runFile("sigmas.yaml", configs + "/scenes/scenario1.yaml",
                                   "goal: {position_tolerance: 0.02,\n       uncertainty_sigmas: 3}\n");
  Result r = runCheck({wide});
  INFO(r.output);
  CHECK(r.exitCode == 2);
  CHECK(r.output.find(wide + ":5:") != std::string::npos);
  CHECK(r.output.find("goal.uncertainty_sigmas: R_goal is empty") != std::string::npos);
  // A 4 cm opening for a 5 cm target: no sigma helps, the scene's opening is to blame.
  const std::string scene = editedScenario1("gripper_opening: 0.10", "gripper_opening: 0.04");
  const std::string narrowScene = writeFile("narrow.yaml", scene);
  const int line = lineOf(scene, "gripper_opening: 0.04");
  const std::string narrow = runFile("narrow_run.yaml", narrowScene, "");
  r = runCheck({narrow});
  INFO(r.output);
  CHECK(r.exitCode == 2);
  CHECK(r.output.find(narrowScene + ":" + std::to_string(line) + ":") != std::string::npos);
  CHECK(r.output.find("robot.gripper_opening: R_goal is empty") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("kpmp check refuses a run whose start state kpmp plan would refuse", "[cli]") {
  // A blocker 0.5 mm into the target passes the scene's 1 mm overlap tolerance, but every motion
  // from it has an object on the target: `kpmp plan` stops on it, and so must `kpmp check`.
  const fs::path dir = fs::temp_directory_path() / ("kpmp_check_start_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  // The blocker's front face 0.5 mm past the target's back.
  const std::string scene = editedScenario1("xyz: [0.57, 0.0, 0.45]", "xyz: [0.6655, 0.0, 0.45]");
  const std::string scenePath = (dir / "touching.yaml").string();
  std::ofstream(scenePath) << scene;
  const int line = lineOf(scene, "name: blocker");  // the object's line
  const std::string runPath = (dir / "touching_run.yaml").string();
  writeMinimalRun(runPath, scenePath);
  Result r = runCheck({scenePath});
  CHECK(r.exitCode == 0);  // the scene alone: within the overlap tolerance
  r = runCheck({runPath});
  INFO(r.output);
  CHECK(r.exitCode == 2);
  CHECK(r.output.find(scenePath + ":" + std::to_string(line) + ": objects[1].pose") != std::string::npos);
  CHECK(r.output.find("the start state is invalid: object_hit_target") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("a start whose target slides away with the arm still is refused at the target's line", "[cli]") {
  // A frictionless table under gravity tilted by 5 deg: every object slides, the target with it.
  const fs::path dir = fs::temp_directory_path() / ("kpmp_check_sliding_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string scene = editedScenario1("pose: {xyz: [0.65, 0, 0.38]}, friction: 0.5}", "pose: {xyz: [0.65, 0, 0.38]}, friction: 0}");
  scene += "gravity: [0.85, 0, -9.81]\n";
  const std::string scenePath = (dir / "sliding.yaml").string();
  std::ofstream(scenePath) << scene;
  const int line = lineOf(scene, "name: target");
  const std::string runPath = (dir / "sliding_run.yaml").string();
  writeMinimalRun(runPath, scenePath);
  const Result r = runCheck({runPath});
  INFO(r.output);
  CHECK(r.exitCode == 2);
  CHECK(r.output.find("target_moved") != std::string::npos);
  CHECK(r.output.find(scenePath + ":" + std::to_string(line) + ": objects[0].pose") != std::string::npos);
  CHECK(r.output.find("; target moved") != std::string::npos);
  fs::remove_all(dir);
}
