// The IPhysicsWorld contract (core/physics_world.h), checked for every engine compiled into this
// build. Scenes are built inline (test_scenes.h); per-engine tolerances live in tolerances.h.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/body_table.h"
#include "core/physics_world.h"
#include "engines/builtin.h"
#include "tests/engines/test_scenes.h"
#include "tests/engines/tolerances.h"

using namespace kpmp;
using kpmp::test::EngineTolerances;

namespace {

std::vector<std::string> engineNames() {
  auto names = builtinEngines().names();
  if (names.empty()) FAIL("no physics engine compiled into this build");
  return names;
}

int stepsFor(const IPhysicsWorld& world, double seconds) {
  return static_cast<int>(std::lround(seconds / world.options().timeStep));
}

void run(IPhysicsWorld& world, int steps) {
  for (int i = 0; i < steps; ++i) REQUIRE(world.step() == StepStatus::Ok);
}

BodyId idOf(const IPhysicsWorld& world, const std::string& name) {
  const BodyId id = world.bodies().find(name);
  REQUIRE(id >= 0);
  return id;
}

/// Drives the TCP with velocity v (m/s) for `steps` steps, re-planning the joint command from the
/// world's measured joints each step; returns the state hash after every step.
std::vector<std::uint64_t> pushTcp(IPhysicsWorld& world, const Vec3& v, int steps) {
  std::vector<std::uint64_t> hashes;
  const auto& robot = *world.scene().robotModel;
  for (int i = 0; i < steps; ++i) {
    world.setJointVelocityCommand(
        test::tcpVelocityCommand(robot, world.state().q, v, test::gripperDown()));
    REQUIRE(world.step() == StepStatus::Ok);
    hashes.push_back(world.state().hash());
  }
  return hashes;
}

/// A fixed sequence of varying commands (the "propagation" the determinism tests replay).
std::vector<std::uint64_t> propagate(IPhysicsWorld& world, int steps, double phase = 0.0) {
  std::vector<std::uint64_t> hashes;
  const std::size_t dof = world.scene().robotModel->dof();
  for (int i = 0; i < steps; ++i) {
    if (i % 5 == 0) {
      std::vector<double> u(dof);
      for (std::size_t j = 0; j < dof; ++j)
        u[j] = 0.4 * std::sin(phase + 0.7 * static_cast<double>(i + j));
      world.setJointVelocityCommand(u);
    }
    world.step();
    hashes.push_back(world.state().hash());
  }
  return hashes;
}

/// The push scene advanced until the fingers press on the box: a state with robot-object and
/// object-table contacts, the hardest case for determinism.
WorldState pressingState(IPhysicsWorld& world) {
  pushTcp(world, Vec3(0.1, 0, 0), stepsFor(world, 0.4));
  return world.state();
}

}  // namespace

TEST_CASE("a dropped box falls as the analytic parabola until it lands", "[engines][freefall]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  const EngineTolerances tol = test::tolerancesFor(engine);
  auto box = test::boxOnTable("box", BodyRole::Manipulatable, Vec3(0.05, 0.05, 0.05), 0.7, 0.3);
  box.pose.position.z() += 0.3;
  auto world = makeWorld(engine, test::makeTestScene({box}));
  const BodyId id = idOf(*world, "box");
  const double z0 = world->bodyPose(id).position.z();
  const int n = stepsFor(*world, 0.2);
  run(*world, n);
  const double t = n * world->options().timeStep;
  const double g = 9.81;
  const auto s = world->state();
  CHECK(std::abs(s.bodies[id].pose.position.z() - (z0 - 0.5 * g * t * t)) < tol.freeFallPosition);
  CHECK(std::abs(s.bodies[id].twist.linear.z() + g * t) < tol.freeFallVelocity);
  CHECK(std::abs(s.bodies[id].pose.position.x() - 0.7) < 1e-9);
  CHECK(s.time == Approx(t).margin(1e-12));
}

TEST_CASE("objects resting on the table drift less than the tolerance in 2 s", "[engines][rest]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  const EngineTolerances tol = test::tolerancesFor(engine);
  auto world = makeWorld(
      engine,
      test::makeTestScene(
          {test::boxOnTable("box", BodyRole::Manipulatable, Vec3(0.06, 0.12, 0.10), 0.65, 0.3),
           test::cylinderOnTable("tall", BodyRole::Manipulatable, 0.02, 0.16, 0.8, 0.35),
           test::cylinderOnTable("wide", BodyRole::Manipulatable, 0.05, 0.08, 0.6, -0.3)}));
  const auto s0 = world->state();
  run(*world, stepsFor(*world, 2.0));
  const auto s1 = world->state();
  for (const auto& info : world->bodies().all()) {
    if (info.objectIndex < 0) continue;
    const BodyId id = world->bodies().find(info.name);
    INFO("object " << info.name);
    CHECK((s1.bodies[id].pose.position - s0.bodies[id].pose.position).norm() < tol.restingDrift);
  }
}

TEST_CASE("round objects lying on their curved side stay put on a level table", "[engines][rest]") {
  // Bullet rolled a lying cylinder away by itself (0.1 m in 5 s, speeding up) before round
  // shapes got rolling resistance; ODE never did.
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  const EngineTolerances tol = test::tolerancesFor(engine);
  auto lying = [](const std::string& name, const Quat& q, double y) {
    ObjectDescription o = test::cylinderOnTable(name, BodyRole::Manipulatable, 0.03, 0.12, 0.7, y);
    o.pose = Pose(Vec3(0.7, y, test::kTableTop + 0.03), q);
    return o;
  };
  ObjectDescription ball = test::cylinderOnTable("ball", BodyRole::Manipulatable, 0.03, 0.12, 0.55, 0.3);
  ball.shape = Shape::sphere(0.03);
  ball.pose.position.z() = test::kTableTop + 0.03;
  auto world = makeWorld(engine, test::makeTestScene({lying("along_y", Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX())), 0.2),
                                                      lying("along_x", Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY())), -0.2),
                                                      ball}));
  const auto s0 = world->state();
  run(*world, stepsFor(*world, 5.0));
  const auto s1 = world->state();
  for (const char* name : {"along_y", "along_x", "ball"}) {
    const BodyId id = idOf(*world, name);
    INFO("object " << name);
    CHECK((s1.bodies[id].pose.position - s0.bodies[id].pose.position).norm() < tol.restingDrift);
  }
}

TEST_CASE("an object pushed over the table's edge falls off it", "[engines][rest]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  // Table x range [0.15, 1.15]; the box starts 5 cm from the far edge and would slide
  // v^2 / (2 mu g) = 16 cm on an endless table.
  auto world = makeWorld(
      engine, test::makeTestScene({test::boxOnTable("box", BodyRole::Manipulatable,
                                                    Vec3(0.06, 0.06, 0.06), 1.10, 0.3, 0.3, 0.2)}));
  const BodyId id = idOf(*world, "box");
  auto s = world->state();
  s.bodies[id].twist.linear = Vec3(1.0, 0, 0);
  world->setState(s);
  run(*world, stepsFor(*world, 0.6));
  const Pose p = world->bodyPose(id);
  CHECK(p.position.x() > 1.15);
  CHECK(p.position.z() < test::kTableTop - 0.3);
}

TEST_CASE("static bodies never move, even when hit", "[engines][fixed]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto wall = test::boxOnTable("wall", BodyRole::Fixed, Vec3(0.05, 0.30, 0.20), 0.75, 0.3);
  auto falling =
      test::boxOnTable("falling", BodyRole::Manipulatable, Vec3(0.05, 0.05, 0.05), 0.75, 0.3, 2.0);
  falling.pose.position.z() += 0.3;
  auto world = makeWorld(engine, test::makeTestScene({wall, falling}));
  const auto s0 = world->state();
  run(*world, stepsFor(*world, 0.5));
  const auto s1 = world->state();
  const BodyId fallingId = idOf(*world, "falling");
  CHECK(s1.bodies[fallingId].pose.position.z() < s0.bodies[fallingId].pose.position.z() - 0.05);
  for (const auto& info : world->bodies().all()) {
    if (!info.isStatic) continue;
    const BodyId id = world->bodies().find(info.name);
    INFO("static body " << info.name);
    CHECK(s1.bodies[id].pose.position == s0.bodies[id].pose.position);
    CHECK(s1.bodies[id].pose.orientation.coeffs() == s0.bodies[id].pose.orientation.coeffs());
    CHECK(s1.bodies[id].twist.linear.norm() == 0.0);
    CHECK(s1.bodies[id].twist.angular.norm() == 0.0);
  }
}

TEST_CASE("joint velocities track the command within 2% after 0.1 s in free space",
          "[engines][control]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  const EngineTolerances tol = test::tolerancesFor(engine);
  auto world = makeWorld(engine, test::makeTestScene({}));
  const std::vector<double> u = {0.2, -0.25, 0.3, 0.2, -0.3, 0.25, 0.4};
  world->setJointVelocityCommand(u);
  run(*world, stepsFor(*world, 0.1));
  const auto s = world->state();
  for (std::size_t j = 0; j < u.size(); ++j) {
    INFO("joint " << j << " qd " << s.qd[j] << " command " << u[j]);
    CHECK(std::abs(s.qd[j] - u[j]) <= tol.trackingRelative * std::abs(u[j]));
  }
  for (const Contact& c : world->contacts()) {
    INFO("contact " << world->bodies()[c.a].name << " - " << world->bodies()[c.b].name);
    CHECK(world->bodies()[c.a].role != BodyRole::Robot);
    CHECK(world->bodies()[c.b].role != BodyRole::Robot);
  }
}

TEST_CASE("every engine follows the same changing commands along the same joint path in free space",
          "[engines][control][cross-engine]") {
  // A plan made in one engine is replayed in another: the arm must end where it did. Each command
  // change asks for an acceleration the motors reach in one step (or saturate their effort) in an
  // exact solve; an engine whose motors lag behind that drifts from the others by the lag.
  const auto names = engineNames();
  if (names.size() < 2) SUCCEED("one engine in this build: nothing to compare");
  std::vector<std::vector<WorldState>> paths;
  for (const std::string& engine : names) {
    auto world = makeWorld(engine, test::makeTestScene({}));
    std::vector<WorldState> path;
    const std::size_t dof = world->scene().robotModel->dof();
    for (int i = 0; i < 200; ++i) {
      if (i % 20 == 0) {
        std::vector<double> u(dof);
        for (std::size_t j = 0; j < dof; ++j) u[j] = 0.6 * std::sin(1.3 * static_cast<double>(i / 20 + 3 * j));
        world->setJointVelocityCommand(u);
      }
      REQUIRE(world->step() == StepStatus::Ok);
      for (const Contact& c : world->contacts()) {
        INFO(engine << " contact " << world->bodies()[c.a].name << " - " << world->bodies()[c.b].name);
        REQUIRE(world->bodies()[c.a].role != BodyRole::Robot);
        REQUIRE(world->bodies()[c.b].role != BodyRole::Robot);
      }
      path.push_back(world->state());
    }
    paths.push_back(std::move(path));
  }
  for (std::size_t e = 1; e < names.size(); ++e) {
    double worst = 0.0;
    for (std::size_t i = 0; i < paths[0].size(); ++i)
      for (std::size_t j = 0; j < paths[0][i].q.size(); ++j)
        worst = std::max(worst, std::abs(paths[e][i].q[j] - paths[0][i].q[j]));
    INFO(names[e] << " against " << names[0] << ": largest joint difference " << worst << " rad");
    // 1e-4 rad is 0.1 mm at the TCP of a 1 m arm.
    CHECK(worst < 1e-4);
  }
}

TEST_CASE("setState resets the joint-velocity command to zero", "[engines][control]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto world = makeWorld(engine, test::makeTestScene({}));
  const WorldState s0 = world->state();
  world->setJointVelocityCommand(std::vector<double>(s0.q.size(), 0.3));
  run(*world, 5);
  world->setState(s0);
  run(*world, stepsFor(*world, 0.1));
  const WorldState s1 = world->state();
  for (std::size_t j = 0; j < s0.q.size(); ++j) {
    INFO("joint " << j);
    CHECK(std::abs(s1.q[j] - s0.q[j]) < 1e-3);
    CHECK(std::abs(s1.qd[j]) < 1e-2);
  }
}

TEST_CASE("a state with one finger pushed back against its motor restores in every engine", "[engines][control]") {
  // An object can press one finger in (a plan executed in the other engine, a gripper opened to
  // its limit): ODE refused such states, its consistency check assumed symmetric fingers.
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto world = makeWorld(engine, test::makeTestScene({}));
  WorldState s = world->state();
  const auto& robot = *world->scene().robotModel;
  REQUIRE(robot.fingerJoints().size() == 2);
  REQUIRE(s.fingers.size() == 2);
  const double pushed = s.fingers[1] - 0.03;
  REQUIRE(pushed >= 0.0);
  const int link = robot.joints()[static_cast<std::size_t>(robot.fingerJoints()[1])].childLink;
  const BodyId finger = world->bodies().ofLink(link);
  REQUIRE(finger >= 0);
  s.fingers[1] = pushed;
  s.bodies[static_cast<std::size_t>(finger)].pose = robot.linkPose(link, world->scene().robot.basePose, s.q, pushed);
  REQUIRE_NOTHROW(world->setState(s));
  CHECK(world->state().fingers[1] == Approx(pushed).margin(1e-6));
  CHECK(world->state().fingers[0] == Approx(s.fingers[0]).margin(1e-6));
  REQUIRE(world->step() == StepStatus::Ok);
}

TEST_CASE("the arm holds its pose against gravity with zero command", "[engines][control]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  const EngineTolerances tol = test::tolerancesFor(engine);
  auto world = makeWorld(engine, test::makeTestScene({}));
  const auto s0 = world->state();
  const Pose tcp0 = world->endEffectorPose();
  run(*world, stepsFor(*world, 1.0));
  const auto s1 = world->state();
  double worst = 0.0;
  for (std::size_t j = 0; j < s0.q.size(); ++j)
    worst = std::max(worst, std::abs(s1.q[j] - s0.q[j]));
  INFO("largest joint deviation " << worst << " rad");
  CHECK(worst < tol.sag);
  for (std::size_t f = 0; f < s0.fingers.size(); ++f)
    CHECK(std::abs(s1.fingers[f] - s0.fingers[f]) < 1e-3);
  // The end effector reported by the world agrees with forward kinematics of its own joints.
  const Pose fk = test::tcpPose(*world->scene().robotModel, s1.q);
  CHECK((world->endEffectorPose().position - fk.position).norm() < 1e-3);
  // A sag of tol.sag rad moves the TCP by at most reach * tol.sag (reach < 1.5 m).
  CHECK((tcp0.position - world->endEffectorPose().position).norm() < 1.5 * tol.sag);
}

TEST_CASE("the gripper pushes a box in the push direction and leaves the target behind it alone",
          "[engines][push]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  const EngineTolerances tol = test::tolerancesFor(engine);
  auto world = makeWorld(engine, test::PushScene::make());
  const BodyId box = idOf(*world, "box"), target = idOf(*world, "target");
  const auto s0 = world->state();
  pushTcp(*world, Vec3(0.1, 0, 0), stepsFor(*world, 0.6));
  world->setJointVelocityCommand(std::vector<double>(7, 0.0));
  run(*world, stepsFor(*world, 0.3));
  const auto s1 = world->state();
  const Vec3 d = s1.bodies[box].pose.position - s0.bodies[box].pose.position;
  INFO("box moved " << d.transpose());
  CHECK(d.x() > tol.pushMinAdvance);
  CHECK(std::abs(d.y()) < tol.pushMaxLateral);
  CHECK(std::abs(d.z()) < 0.002);
  CHECK((s1.bodies[target].pose.position - s0.bodies[target].pose.position).norm() <
        tol.targetDisturbance);
}

TEST_CASE("a box with higher friction slides less after the same push", "[engines][friction]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto slide = [&](double friction) {
    auto world = makeWorld(
        engine,
        test::makeTestScene({test::boxOnTable("box", BodyRole::Manipulatable,
                                              Vec3(0.06, 0.06, 0.06), 0.6, 0.3, 0.3, friction)}));
    const BodyId id = idOf(*world, "box");
    auto s = world->state();
    s.bodies[id].twist.linear = Vec3(0.5, 0, 0);  // the push: 0.5 m/s along +x
    world->setState(s);
    run(*world, stepsFor(*world, 0.5));
    const auto s1 = world->state();
    CHECK(s1.bodies[id].twist.linear.norm() < 1e-3);  // it has come to rest
    return s1.bodies[id].pose.position.x() - s.bodies[id].pose.position.x();
  };
  const double tableFriction = 0.5;
  const double low = slide(0.2), high = slide(0.8);
  INFO("slide with friction 0.2: " << low << " m, with 0.8: " << high << " m");
  CHECK(high < low);
  // Coulomb sliding with the pair's coefficient mu = sqrt(mu_box * mu_table): d = v^2 / (2 mu g).
  auto analytic = [&](double mu) { return 0.25 / (2 * std::sqrt(mu * tableFriction) * 9.81); };
  CHECK(low == Approx(analytic(0.2)).epsilon(0.25));
  CHECK(high == Approx(analytic(0.8)).epsilon(0.25));
}

TEST_CASE("restoring a snapshot replays bit-identically, whatever ran in between",
          "[engines][determinism]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto world = makeWorld(engine, test::PushScene::make());
  const WorldState s0 = pressingState(*world);
  REQUIRE_FALSE(world->contacts().empty());

  world->setState(s0);
  CHECK(world->contacts().empty());
  CHECK(world->state().bitwiseEqual(world->state()));
  const auto first = propagate(*world, 40);
  const WorldState end = world->state();

  // Different propagations in between.
  world->setState(s0);
  propagate(*world, 25, 1.3);
  pushTcp(*world, Vec3(0, 0.1, 0), 10);
  world->setState(s0);
  CHECK(propagate(*world, 40) == first);
  CHECK(world->state().bitwiseEqual(end));

  // A restored state reads back as what was set (up to the rounding of an engine's internal
  // representation, e.g. centre-of-mass vs link frame), and restoring what was read back is exact.
  world->setState(s0);
  const WorldState back = world->state();
  REQUIRE(back.bodies.size() == s0.bodies.size());
  for (std::size_t i = 0; i < s0.bodies.size(); ++i) {
    INFO("body " << world->bodies()[static_cast<BodyId>(i)].name);
    CHECK((back.bodies[i].pose.position - s0.bodies[i].pose.position).norm() < 1e-9);
    CHECK(back.bodies[i].pose.orientation.angularDistance(s0.bodies[i].pose.orientation) < 1e-9);
    CHECK((back.bodies[i].twist.linear - s0.bodies[i].twist.linear).norm() < 1e-9);
    CHECK((back.bodies[i].twist.angular - s0.bodies[i].twist.angular).norm() < 1e-9);
  }
  for (std::size_t j = 0; j < s0.q.size(); ++j) CHECK(std::abs(back.q[j] - s0.q[j]) < 1e-9);
  CHECK(back.time == s0.time);
  world->setState(back);
  const auto fromBack = propagate(*world, 20);
  world->setState(back);
  CHECK(propagate(*world, 20) == fromBack);

  // In clones, made after other propagations.
  propagate(*world, 17, 2.1);
  auto copy = world->clone();
  auto copy2 = world->clone();
  CHECK(copy->state().bitwiseEqual(world->state()));
  CHECK(propagate(*copy, 20, 0.5) == propagate(*copy2, 20, 0.5));
  copy->setState(s0);
  CHECK(propagate(*copy, 40) == first);
  // Stepping a clone leaves the original untouched.
  const WorldState before = world->state();
  propagate(*copy, 10, 0.9);
  CHECK(world->state().bitwiseEqual(before));
}

TEST_CASE("the same propagation on two threads in two clones gives the one-thread bits",
          "[engines][determinism][threads]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto world = makeWorld(engine, test::PushScene::make());
  const WorldState s0 = pressingState(*world);
  world->setState(s0);
  const auto reference = propagate(*world, 60);

  auto a = world->clone();
  auto b = world->clone();
  std::vector<std::uint64_t> ha, hb;
  std::thread ta([&] {
    for (int k = 0; k < 3; ++k) {
      a->setState(s0);
      ha = propagate(*a, 60);
    }
  });
  std::thread tb([&] {
    b->setState(s0);
    hb = propagate(*b, 60);
  });
  ta.join();
  tb.join();
  CHECK(ha == reference);
  CHECK(hb == reference);
  // A world created on another thread works here too.
  std::unique_ptr<IPhysicsWorld> made;
  std::thread tc([&] { made = makeWorld(engine, test::PushScene::make()); });
  tc.join();
  made->setState(s0);
  CHECK(propagate(*made, 60) == reference);
}

TEST_CASE("contacts name the touching bodies with the normal from a to b", "[engines][contacts]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto world = makeWorld(engine, test::PushScene::make());
  const BodyId box = idOf(*world, "box"), target = idOf(*world, "target"),
               table = world->bodies().table();

  SECTION("resting objects touch the table, pushing up on them") {
    run(*world, 5);
    bool boxOnTable = false, targetOnTable = false;
    for (const Contact& c : world->contacts()) {
      REQUIRE(c.a >= 0);
      REQUIRE(c.b >= 0);
      REQUIRE(c.a != c.b);
      REQUIRE(static_cast<std::size_t>(std::max(c.a, c.b)) < world->bodies().size());
      CHECK(c.depth >= 0.0);
      CHECK(c.normal.norm() == Approx(1.0).margin(1e-6));
      if (c.a != table && c.b != table) continue;
      const BodyId other = c.a == table ? c.b : c.a;
      const double up = c.a == table ? c.normal.z() : -c.normal.z();
      CHECK(up > 0.99);
      CHECK(std::abs(c.position.z() - test::kTableTop) < 0.005);
      CHECK(std::abs(c.normalVelocity) < 0.05);
      boxOnTable = boxOnTable || other == box;
      targetOnTable = targetOnTable || other == target;
      CHECK(world->bodies()[other].role != BodyRole::Robot);
    }
    CHECK(boxOnTable);
    CHECK(targetOnTable);
  }

  SECTION("the pushing gripper touches the box and approaches it") {
    pushTcp(*world, Vec3(0.1, 0, 0), stepsFor(*world, 0.25));
    bool robotOnBox = false;
    for (int i = 0; i < stepsFor(*world, 0.2) && !robotOnBox; ++i) {
      pushTcp(*world, Vec3(0.1, 0, 0), 1);
      for (const Contact& c : world->contacts()) {
        const BodyId other = c.a == box ? c.b : (c.b == box ? c.a : -1);
        if (other < 0 || world->bodies()[other].role != BodyRole::Robot) continue;
        robotOnBox = true;
        // The gripper moves in +x into the box: the normal from robot to box points along +x.
        const Vec3 robotToBox = c.a == other ? c.normal : Vec3(-c.normal);
        CHECK(robotToBox.x() > 0.7);
        CHECK(c.normalVelocity <= 0.01);
      }
    }
    CHECK(robotOnBox);
    for (const Contact& c : world->contacts())
      if (c.a == target || c.b == target) CHECK((c.a == table || c.b == table));
  }

  // The normal velocity is the approach speed when the step found the contact, before the solver
  // resolved it: the validity checker compares it with its contact-velocity threshold, so a value
  // read after the solver (always about 0) would hide every impact.
  SECTION("a falling box reports a negative normal velocity when it hits") {
    auto drop =
        test::boxOnTable("drop", BodyRole::Manipulatable, Vec3(0.05, 0.05, 0.05), 0.7, 0.35);
    drop.pose.position.z() += 0.05;
    auto w2 = makeWorld(engine, test::makeTestScene({drop}));
    const BodyId id = idOf(*w2, "drop");
    double slowest = 0.0;
    for (int i = 0; i < stepsFor(*w2, 0.2); ++i) {
      w2->step();
      for (const Contact& c : w2->contacts())
        if (c.a == id || c.b == id) slowest = std::min(slowest, c.normalVelocity);
    }
    CHECK(slowest < -0.5);  // lands at about sqrt(2 g 0.05) = 0.99 m/s
  }
}

// The validity checker judges each step by the contacts it reports: a contact the step made must be
// among them, or a propagation could end in a touch nobody checked.
TEST_CASE("a step reports the contacts of the state it leaves, so a landing is seen on the step that lands",
          "[engines][contacts]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto drop = test::boxOnTable("drop", BodyRole::Manipulatable, Vec3(0.05, 0.05, 0.05), 0.7, 0.35);
  drop.pose.position.z() += 0.05;
  const auto scene = test::makeTestScene({drop});
  auto world = makeWorld(engine, scene);
  auto probe = makeWorld(engine, scene);
  const BodyId id = idOf(*world, "drop");
  const BodyId table = world->bodies().table();
  auto touchesTable = [&](const std::vector<Contact>& contacts, double minDepth) {
    for (const Contact& c : contacts)
      if (((c.a == id && c.b == table) || (c.a == table && c.b == id)) && c.depth >= minDepth) return true;
    return false;
  };
  int landed = 0;
  for (int i = 0; i < stepsFor(*world, 0.2); ++i) {
    REQUIRE(world->step() == StepStatus::Ok);
    probe->setState(world->state());
    // 0.5 mm: deeper than any engine's margin, so the probe's touch is a real one.
    if (!touchesTable(probe->detectContacts(), 5e-4)) continue;
    INFO("step " << i);
    CHECK(touchesTable(world->contacts(), 0.0));
    ++landed;
  }
  CHECK(landed > 0);
}

// ODE collides a restored state on its first step (no earlier step left joints for it) and
// reports those contacts too for a pair the step separates: a drawn start that touches is judged
// even when one step parts the two. (Bullet reports the points its solver pushed on, which a
// separating pair does not get; the contract asks only for the state a step leaves.)
TEST_CASE("ode: the first step after setState also reports the start's contact of a pair it separates",
          "[engines][contacts]") {
  if (!builtinEngines().has("ode")) return;
  auto box = test::boxOnTable("box", BodyRole::Manipulatable, Vec3(0.05, 0.05, 0.05), 0.7, 0.35);
  const auto scene = test::makeTestScene({box});
  auto world = makeWorld("ode", scene);
  auto probe = makeWorld("ode", scene);
  const BodyId id = idOf(*world, "box");
  const BodyId table = world->bodies().table();
  auto touchesTable = [&](const std::vector<Contact>& contacts) {
    for (const Contact& c : contacts)
      if ((c.a == id && c.b == table) || (c.a == table && c.b == id)) return true;
    return false;
  };
  // 1 mm into the table, leaving it at 2 m/s: 1 cm clear after one 5 ms step.
  WorldState s = world->state();
  s.bodies[static_cast<std::size_t>(id)].pose.position.z() -= 0.001;
  s.bodies[static_cast<std::size_t>(id)].twist.linear = Vec3(0, 0, 2.0);
  world->setState(s);
  probe->setState(s);
  REQUIRE(touchesTable(probe->detectContacts()));
  REQUIRE(world->step() == StepStatus::Ok);
  probe->setState(world->state());
  REQUIRE_FALSE(touchesTable(probe->detectContacts()));  // the step left them apart
  CHECK(touchesTable(world->contacts()));
  // A second step reports the state it leaves only.
  REQUIRE(world->step() == StepStatus::Ok);
  CHECK_FALSE(touchesTable(world->contacts()));
}

TEST_CASE("detectContacts finds a penetration by collision detection alone and changes no later step",
          "[engines][contacts]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto world = makeWorld(engine, test::PushScene::make());
  const BodyId box = idOf(*world, "box"), target = idOf(*world, "target");
  run(*world, 20);
  WorldState s = world->state();
  // Move the box into the target: 1 cm of overlap along x.
  const Vec3 toTarget = s.bodies[static_cast<std::size_t>(target)].pose.position - s.bodies[static_cast<std::size_t>(box)].pose.position;
  const double gap = std::abs(toTarget.x());
  const double boxHalf = 0.5 * world->scene().objects[static_cast<std::size_t>(world->bodies()[box].objectIndex)].shape.size.x();
  const double targetRadius = world->scene().objects[static_cast<std::size_t>(world->bodies()[target].objectIndex)].shape.radius;
  s.bodies[static_cast<std::size_t>(box)].pose.position.x() += (toTarget.x() > 0 ? 1 : -1) * (gap - boxHalf - targetRadius + 0.01);
  world->setState(s);
  const WorldState before = world->state();
  bool boxInTarget = false;
  for (const Contact& c : world->detectContacts())
    if ((c.a == box && c.b == target) || (c.a == target && c.b == box)) boxInTarget = boxInTarget || c.depth > 0.005;
  CHECK(boxInTarget);
  CHECK(world->state().bitwiseEqual(before));  // nothing moved, no time passed
  CHECK(world->contacts().size() == world->detectContacts().size());
  // The step after it is the step after setState alone.
  world->step();
  const std::uint64_t withDetection = world->state().hash();
  world->setState(s);
  world->step();
  CHECK(world->state().hash() == withDetection);
}

TEST_CASE("bad commands and states are rejected with an Error", "[engines][errors]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto world = makeWorld(engine, test::makeTestScene({}));
  const std::size_t dof = world->scene().robotModel->dof();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(dof, 0.1);
  u[2] = nan;
  CHECK_THROWS_AS(world->setJointVelocityCommand(u), Error);
  u[2] = inf;
  CHECK_THROWS_AS(world->setJointVelocityCommand(u), Error);
  CHECK_THROWS_AS(world->setJointVelocityCommand(std::vector<double>(dof + 1, 0.0)), Error);
  CHECK_THROWS_AS(world->setJointVelocityCommand({}), Error);

  const WorldState good = world->state();
  auto bad = good;
  bad.bodies.pop_back();
  CHECK_THROWS_AS(world->setState(bad), Error);
  bad = good;
  bad.q.push_back(0.0);
  CHECK_THROWS_AS(world->setState(bad), Error);
  bad = good;
  bad.qd.clear();
  CHECK_THROWS_AS(world->setState(bad), Error);
  bad = good;
  bad.fingers.clear();
  CHECK_THROWS_AS(world->setState(bad), Error);
  bad = good;
  bad.bodies[1].pose.position.x() = nan;
  CHECK_THROWS_AS(world->setState(bad), Error);
  bad = good;
  bad.bodies.back().twist.angular.z() = inf;
  CHECK_THROWS_AS(world->setState(bad), Error);
  bad = good;
  bad.time = nan;
  CHECK_THROWS_AS(world->setState(bad), Error);

  CHECK_THROWS_AS(world->bodyPose(-1), Error);
  CHECK_THROWS_AS(world->bodyPose(static_cast<BodyId>(world->bodies().size())), Error);
  // A rejected input leaves the world usable and unchanged.
  CHECK(world->state().bitwiseEqual(good));
  CHECK(world->step() == StepStatus::Ok);
}

TEST_CASE("an arm joint whose URDF range reaches past pi reports a continuous angle across pi",
          "[engines][state]") {
  // Joint 1 of the shipped arm with its range widened to +-3.6 rad (a Panda's joint 6 reaches
  // 3.75): turned from 3.0 rad at 1 rad/s for 0.5 s it must read about 3.5, not 3.5 - 2 pi.
  std::ifstream in(test::sourcePath("configs/robots/kuka_lwr_gripper.urdf"));
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  const std::string limit = "lower=\"-2.96705972839\" upper=\"2.96705972839\"";
  const auto at = xml.find(limit);
  REQUIRE(at != std::string::npos);
  xml.replace(at, limit.size(), "lower=\"-3.6\" upper=\"3.6\"");
  auto robot = RobotModel::fromUrdfString(xml, "wide_joint1.urdf");
  REQUIRE(robot->joints()[static_cast<std::size_t>(robot->armJoints().front())].limits.upper == Approx(3.6));
  std::vector<double> q = test::waitingJoints();
  q[0] = 3.0;
  auto scene = std::make_shared<SceneDescription>(*test::makeTestScene({}, q));
  scene->robotModel = robot;
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto world = makeWorld(engine, scene);
  std::vector<double> u(q.size(), 0.0);
  u[0] = 1.0;
  world->setJointVelocityCommand(u);
  double last = world->state().q[0];
  const int steps = stepsFor(*world, 0.5);
  for (int i = 0; i < steps; ++i) {
    REQUIRE(world->step() == StepStatus::Ok);
    const double now = world->state().q[0];
    REQUIRE(std::abs(now - last) < 0.05);  // no jump of 2 pi
    last = now;
  }
  CHECK(last == Approx(3.5).margin(0.02));
  // A clone, and a restore of that state, read the same continuous angle.
  CHECK(world->clone()->state().q[0] == Approx(last).margin(1e-9));
  auto copy = world->clone();
  copy->setJointVelocityCommand(u);
  REQUIRE(copy->step() == StepStatus::Ok);
  CHECK(copy->state().q[0] == Approx(last + 0.005).margin(0.002));
}

TEST_CASE("a runaway simulation is reported as BlownUp and a restore recovers",
          "[engines][errors]") {
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto box = test::boxOnTable("box", BodyRole::Manipulatable, Vec3(0.05, 0.05, 0.05), 0.7, 0.3);
  auto world = makeWorld(engine, test::makeTestScene({box}));
  const WorldState good = world->state();
  auto wild = good;
  wild.bodies[static_cast<std::size_t>(idOf(*world, "box"))].twist.linear =
      Vec3(0, 0, 10.0 * world->options().maxSpeed);
  world->setState(wild);
  CHECK(world->step() == StepStatus::BlownUp);
  CHECK(world->step() == StepStatus::BlownUp);
  // A clone of the blown-up world is blown up too, with the same state, until it is restored.
  auto copy = world->clone();
  CHECK(copy->step() == StepStatus::BlownUp);
  CHECK(copy->state().bodies[static_cast<std::size_t>(idOf(*world, "box"))].pose.position ==
        world->state().bodies[static_cast<std::size_t>(idOf(*world, "box"))].pose.position);
  copy->setState(good);
  CHECK(copy->step() == StepStatus::Ok);
  world->setState(good);
  CHECK(world->step() == StepStatus::Ok);
}

TEST_CASE("an engine's internal error in collision detection is a blown-up step, and the world recovers and is destroyed",
          "[engines][errors]") {
  // A table 1e-20 m thick (scene validation refuses it; the engine may still meet such a slab):
  // ODE's box collider fails an internal check in dSpaceCollide, and the jump out of it left the
  // space locked, so destroying the world aborted the process ("locked space in ~dxSpace").
  const std::string engine = GENERATE(from_range(engineNames()));
  INFO("engine " << engine);
  auto scene = std::make_shared<SceneDescription>(*test::makeTestScene({}));
  scene->table.size.z() = 1e-20;
  scene->table.pose.position.z() = test::kTableTop;
  int blownUp = 0;
  {
    auto world = makeWorld(engine, scene);
    const WorldState start = world->state();
    for (int i = 0; i < 20; ++i) blownUp += world->step() == StepStatus::BlownUp;
    world->setState(start);  // after a fault: rebuilt from the scene
    for (int i = 0; i < 3; ++i) world->step();
    auto clone = world->clone();
    clone->step();
  }  // destroyed here: the test is that the process is still alive
  if (engine == "ode") CHECK(blownUp > 0);
}

TEST_CASE("every shipped scene rests: objects move less than the tolerance in 2 s",
          "[engines][rest][scenes]") {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(test::sourcePath("configs/scenes")))
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().string());
  std::sort(files.begin(), files.end());
  REQUIRE_FALSE(files.empty());
  const std::string engine = GENERATE(from_range(engineNames()));
  const EngineTolerances tol = test::tolerancesFor(engine);
  for (const auto& file : files) {
    INFO("engine " << engine << ", scene " << file);
    SceneHandle scene = loadScene(file);
    auto world = makeWorld(engine, scene);
    const auto s0 = world->state();
    run(*world, stepsFor(*world, 2.0));
    const auto s1 = world->state();
    for (std::size_t i = 0; i < scene->objects.size(); ++i) {
      const BodyId id = world->bodies().ofObject(static_cast<int>(i));
      INFO("object " << scene->objects[i].name);
      CHECK((s1.bodies[id].pose.position - s0.bodies[id].pose.position).norm() < tol.restingDrift);
    }
  }
}
