// Engine micro-benchmarks: for every built-in engine on configs/scenes/scenario1.yaml,
//   step_rest   one step() with nothing moving but the arm holding its pose,
//   step_push   one step() while the gripper presses the blocker (robot-object contacts),
//   setState    one restore of the pushing state (what the planner does per propagation),
//   state       one snapshot,
//   clone       one clone() (a new world with the same scene and state).
// Before the benchmarks run, each engine's state hash after a fixed propagation is printed (and
// added to the benchmark context), so a determinism regression is visible next to the timings.
// Usage and recorded figures: bench/README.md.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "core/scene.h"
#include "engines/builtin.h"
#include "tests/engines/test_scenes.h"

namespace {

using namespace kpmp;

/// The scenario with the arm lowered behind the blocker (TCP 4.5 cm above the table, 3 cm from the
/// blocker's near face), so a +x TCP velocity pushes the blocker.
SceneHandle pushScene() {
  SceneHandle file = loadScene(test::sourcePath("configs/scenes/scenario1.yaml"));
  auto scene = std::make_shared<SceneDescription>(*file);
  const int blocker = scene->findObject("blocker");
  if (blocker < 0) throw Error("scenario1 has no object named 'blocker'");
  const auto& b = scene->objects[static_cast<std::size_t>(blocker)];
  const double nearFace = b.pose.position.x() - b.shape.localHalfExtents().x();
  scene->robot.initialJoints = test::tcpInverseKinematics(
      Vec3(nearFace - 0.04, b.pose.position.y(), scene->table.topHeight() + 0.045));
  return scene;
}

struct Fixture {
  SceneHandle scene;
  std::unique_ptr<IPhysicsWorld> world;
  WorldState rest;
  WorldState pushing;
  std::vector<double> pushCommand;
};

/// Pushing state: drive the TCP at 0.1 m/s in +x until the robot has touched the blocker for
/// 0.05 s; the joint command at that moment is the constant command used while benchmarking.
Fixture makeFixture(const std::string& engine) {
  Fixture f;
  f.scene = pushScene();
  f.world = makeWorld(engine, f.scene);
  f.rest = f.world->state();
  const auto& robot = *f.scene->robotModel;
  int touching = 0;
  for (int i = 0; i < 400 && touching < 10; ++i) {
    f.pushCommand =
        test::tcpVelocityCommand(robot, f.world->state().q, Vec3(0.1, 0, 0), test::gripperDown());
    f.world->setJointVelocityCommand(f.pushCommand);
    f.world->step();
    bool robotOnObject = false;
    for (const auto& c : f.world->contacts()) {
      const auto ra = f.world->bodies()[c.a].role, rb = f.world->bodies()[c.b].role;
      robotOnObject = robotOnObject || ((ra == BodyRole::Robot) != (rb == BodyRole::Robot) &&
                                        ra != BodyRole::Table && rb != BodyRole::Table);
    }
    if (robotOnObject) ++touching;
  }
  if (touching < 10) throw Error(engine + ": the benchmark push never reached the blocker");
  f.pushing = f.world->state();
  return f;
}

void stepRest(benchmark::State& st, const std::string& engine) {
  Fixture f = makeFixture(engine);
  f.world->setState(f.rest);
  for (auto _ : st) benchmark::DoNotOptimize(f.world->step());
}

void stepPush(benchmark::State& st, const std::string& engine) {
  Fixture f = makeFixture(engine);
  int n = 0;
  for (auto _ : st) {
    if (n++ % 20 == 0) {  // stay in contact: restart the 0.1 s push every 20 steps
      st.PauseTiming();
      f.world->setState(f.pushing);
      f.world->setJointVelocityCommand(f.pushCommand);
      st.ResumeTiming();
    }
    benchmark::DoNotOptimize(f.world->step());
  }
}

void setState(benchmark::State& st, const std::string& engine) {
  Fixture f = makeFixture(engine);
  for (auto _ : st) f.world->setState(f.pushing);
}

void state(benchmark::State& st, const std::string& engine) {
  Fixture f = makeFixture(engine);
  for (auto _ : st) benchmark::DoNotOptimize(f.world->state());
}

void cloneWorld(benchmark::State& st, const std::string& engine) {
  Fixture f = makeFixture(engine);
  for (auto _ : st) benchmark::DoNotOptimize(f.world->clone());
}

/// The canonical propagation whose hash is printed: from the pushing state, 100 steps of the
/// push command.
std::string referenceHash(const std::string& engine) {
  Fixture f = makeFixture(engine);
  f.world->setState(f.pushing);
  f.world->setJointVelocityCommand(f.pushCommand);
  for (int i = 0; i < 100; ++i) f.world->step();
  return hashToString(f.world->state().hash());
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  try {
    for (const std::string& engine : builtinEngines().names()) {
      const std::string hash = referenceHash(engine);
      std::printf("%s state hash after push + 100 steps: %s\n", engine.c_str(), hash.c_str());
      benchmark::AddCustomContext(engine + ".hash", hash);
      benchmark::RegisterBenchmark((engine + "/step_rest").c_str(), stepRest, engine);
      benchmark::RegisterBenchmark((engine + "/step_push").c_str(), stepPush, engine);
      benchmark::RegisterBenchmark((engine + "/setState").c_str(), setState, engine);
      benchmark::RegisterBenchmark((engine + "/state").c_str(), state, engine);
      benchmark::RegisterBenchmark((engine + "/clone").c_str(), cloneWorld, engine);
    }
  } catch (const Error& e) {
    for (const auto& d : e.diagnostics()) std::fprintf(stderr, "error: %s\n", d.format().c_str());
    return 2;
  }
  std::fflush(stdout);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
