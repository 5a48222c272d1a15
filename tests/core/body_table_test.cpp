// BodyTable order (the one every engine shares) and initialState() on a loaded scene.
#include <catch2/catch.hpp>

#include <string>

#include "core/body_table.h"
#include "core/scene.h"

using namespace kpmp;

namespace {

SceneHandle scenario2() {
  static const SceneHandle scene =
      loadScene(std::string(KPMP_SOURCE_DIR) + "/configs/scenes/scenario2.yaml");
  return scene;
}

}  // namespace

TEST_CASE("BodyTable lists the table, then objects in file order, then robot links", "[body]") {
  const auto scene = scenario2();
  const BodyTable bodies(*scene);
  const auto& robot = *scene->robotModel;

  std::size_t frames = 0;
  for (const auto& l : robot.links()) frames += l.isFrame() ? 1 : 0;
  REQUIRE(bodies.size() == 1 + scene->objects.size() + robot.links().size() - frames);

  CHECK(bodies.table() == 0);
  CHECK(bodies[0].name == "table");
  CHECK(bodies[0].role == BodyRole::Table);
  CHECK(bodies[0].isStatic);

  for (std::size_t i = 0; i < scene->objects.size(); ++i) {
    const BodyId id = bodies.ofObject(static_cast<int>(i));
    INFO(scene->objects[i].name);
    CHECK(id == static_cast<BodyId>(1 + i));
    CHECK(bodies[id].name == scene->objects[i].name);
    CHECK(bodies[id].role == scene->objects[i].role);
    CHECK(bodies[id].objectIndex == static_cast<int>(i));
    CHECK(bodies[id].isStatic == (scene->objects[i].role == BodyRole::Fixed));
    CHECK(bodies.find(scene->objects[i].name) == id);
  }
  CHECK(bodies.target() == bodies.ofObject(scene->targetIndex()));
  CHECK(bodies[bodies.find("block")].isStatic);
  CHECK_FALSE(bodies[bodies.find("can")].isStatic);

  BodyId previous = static_cast<BodyId>(scene->objects.size());
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const BodyId id = bodies.ofLink(static_cast<int>(l));
    INFO(robot.links()[l].name);
    if (robot.links()[l].isFrame()) {
      CHECK(id == -1);
      continue;
    }
    CHECK(id == previous + 1);
    previous = id;
    CHECK(bodies[id].role == BodyRole::Robot);
    CHECK(bodies[id].linkIndex == static_cast<int>(l));
    CHECK(bodies[id].isStatic == (static_cast<int>(l) == robot.rootLink()));
  }
  CHECK(bodies.find("gripper_tcp") == -1);  // a pure frame is not a body
  CHECK(bodies.find("gripper_finger_left") >= 0);
  CHECK(bodies.find("no_such_body") == -1);
  CHECK(bodies.ofObject(-1) == -1);
  CHECK(bodies.ofObject(static_cast<int>(scene->objects.size())) == -1);
}

TEST_CASE("initialState places every body where the scene says, at rest", "[body]") {
  const auto scene = scenario2();
  const BodyTable bodies(*scene);
  const WorldState s = initialState(*scene, bodies);
  const auto& robot = *scene->robotModel;

  CHECK(s.time == 0.0);
  CHECK(s.q == scene->robot.initialJoints);
  CHECK(s.qd == std::vector<double>(robot.dof(), 0.0));
  const double finger = robot.fingerPositionForOpening(scene->robot.gripperOpening);
  CHECK(finger == Approx(scene->robot.gripperOpening / 2));
  CHECK(s.fingers == std::vector<double>(robot.fingerJoints().size(), finger));
  REQUIRE(s.bodies.size() == bodies.size());
  CHECK(s.allFinite());

  CHECK(s.bodies[0].pose.position.isApprox(scene->table.pose.position));
  for (std::size_t i = 0; i < scene->objects.size(); ++i) {
    const auto& b = s.bodies[static_cast<std::size_t>(bodies.ofObject(static_cast<int>(i)))];
    CHECK(b.pose.position == scene->objects[i].pose.position);
    CHECK(b.pose.orientation.coeffs() == scene->objects[i].pose.orientation.coeffs());
  }
  const auto poses = robot.linkPoses(scene->robot.basePose, scene->robot.initialJoints, finger);
  for (std::size_t l = 0; l < poses.size(); ++l) {
    const BodyId id = bodies.ofLink(static_cast<int>(l));
    if (id < 0) continue;
    CHECK(s.bodies[static_cast<std::size_t>(id)].pose.position.isApprox(poses[l].position));
  }
  for (const auto& b : s.bodies) {
    CHECK(b.twist.linear.isZero());
    CHECK(b.twist.angular.isZero());
  }
  // The same scene gives the same state, bit for bit.
  CHECK(initialState(*scene, bodies).hash() == s.hash());
}

TEST_CASE("BodyTable of a scene without a robot model has only table and objects", "[body]") {
  SceneDescription scene = *scenario2();
  scene.robotModel = nullptr;
  const BodyTable bodies(scene);
  CHECK(bodies.size() == 1 + scene.objects.size());
  CHECK(bodies.ofLink(0) == -1);
  const WorldState s = initialState(scene, bodies);
  CHECK(s.q.empty());
  CHECK(s.bodies.size() == bodies.size());
}
