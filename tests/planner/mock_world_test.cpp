#include <catch2/catch.hpp>

#include "tests/support/mock_world.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using namespace kpmp::test;

TEST_CASE("mock world integrates joint velocities exactly", "[mock]") {
  auto scene = makeFreeScene();
  MockWorld world(scene, PhysicsOptions{0.01});
  const WorldState s0 = world.state();
  std::vector<double> u(7, 0.0);
  u[0] = 0.5;
  world.setJointVelocityCommand(u);
  for (int i = 0; i < 10; ++i) REQUIRE(world.step() == StepStatus::Ok);
  const WorldState s1 = world.state();
  CHECK(s1.q[0] == Approx(s0.q[0] + 0.05).margin(1e-12));
  CHECK(s1.q[1] == s0.q[1]);
  CHECK(s1.time == Approx(0.1));
}

TEST_CASE("mock world restores bit-identically and resets the command", "[mock]") {
  auto scene = makeBlockedScene();
  MockWorld world(scene, PhysicsOptions{0.01});
  const WorldState s0 = world.state();
  std::vector<double> u{0.3, -0.2, 0.1, 0.2, 0.0, 0.1, 0.0};
  world.setJointVelocityCommand(u);
  for (int i = 0; i < 5; ++i) world.step();
  const auto h1 = world.state().hash();
  world.setState(s0);
  world.step();  // command reset to zero by setState: nothing moves
  CHECK(world.state().q == s0.q);
  world.setState(s0);
  world.setJointVelocityCommand(u);
  for (int i = 0; i < 5; ++i) world.step();
  CHECK(world.state().hash() == h1);
}

TEST_CASE("mock world pushes an object the gripper overlaps and reports the contact", "[mock]") {
  auto scene = makeFreeScene();
  MockWorld world(scene, PhysicsOptions{0.01});
  WorldState s = world.state();
  const BodyId target = world.bodies().target();
  // Put the target 6 cm behind the TCP, inside the gripper body: the gripper overlaps it.
  s.bodies[static_cast<std::size_t>(target)].pose.position = world.endEffectorPose() * Vec3(0, 0, -0.06);
  world.setState(s);
  std::vector<double> u(7, 0.0);
  u[0] = 0.5;  // turn about the base: the TCP moves sideways
  world.setJointVelocityCommand(u);
  world.step();
  const Vec3 moved = world.state().bodies[static_cast<std::size_t>(target)].pose.position -
                     s.bodies[static_cast<std::size_t>(target)].pose.position;
  CHECK(moved.head<2>().norm() > 1e-4);
  bool robotTarget = false;
  for (const auto& c : world.contacts())
    robotTarget |= (c.a == target || c.b == target) &&
                   (world.bodies()[c.a].role == BodyRole::Robot || world.bodies()[c.b].role == BodyRole::Robot);
  CHECK(robotTarget);
}
