// Inline scenes shared by the planner tests (and usable by benchmarks): the shipped robot on a
// table with a target, a manipulatable blocker and a fixed wall.
#include "tests/support/mock_world.h"
#include "tests/support/scenes.h"

#ifndef KPMP_SOURCE_DIR
#error "KPMP_SOURCE_DIR must be defined"
#endif

namespace kpmp::test {
namespace {

std::shared_ptr<SceneDescription> baseScene(const std::string& name) {
  auto scene = std::make_shared<SceneDescription>();
  scene->name = name;
  scene->robot.urdfPath = robotUrdfPath();
  scene->robotModel = RobotModel::loadUrdf(scene->robot.urdfPath);
  scene->robot.basePose = Pose(Vec3(0, 0, 0.4), Quat::Identity());
  scene->robot.endEffector = "gripper_tcp";
  scene->robot.initialJoints = {0.0, 0.1, 0.0, 1.9, 0.0, -0.6, 0.0};
  // Wide enough that a 2-sigma target fits: 2 * (0.025 + 2 * 0.01) = 0.09 < 0.10.
  scene->robot.gripperOpening = 0.10;
  scene->table.size = Vec3(1.0, 1.2, 0.04);
  scene->table.pose = Pose(Vec3(0.65, 0.0, 0.38), Quat::Identity());
  scene->uncertainty.positionSigma = 0.01;
  scene->uncertainty.yawSigma = 0.05;
  return scene;
}

ObjectDescription object(const std::string& name, BodyRole role, const Shape& shape,
                         const Vec3& xy, double tableTop, double mass) {
  ObjectDescription o;
  o.name = name;
  o.role = role;
  o.shape = shape;
  o.pose = Pose(Vec3(xy.x(), xy.y(), tableTop + shape.localHalfExtents().z()), Quat::Identity());
  o.mass = mass;
  return o;
}

}  // namespace

std::string robotUrdfPath() { return std::string(KPMP_SOURCE_DIR) + "/configs/robots/kuka_lwr_gripper.urdf"; }

std::shared_ptr<SceneDescription> makeFreeScene() {
  auto scene = baseScene("free");
  const double top = scene->table.topHeight();
  scene->objects.push_back(object("target", BodyRole::Target, Shape::cylinder(0.025, 0.15),
                                  Vec3(0.72, 0.0, 0), top, 0.2));
  return scene;
}

std::shared_ptr<SceneDescription> makeBlockedScene() {
  auto scene = makeFreeScene();
  scene->name = "blocked";
  const double top = scene->table.topHeight();
  scene->objects.push_back(object("blocker", BodyRole::Manipulatable,
                                  Shape::box(Vec3(0.06, 0.12, 0.10)), Vec3(0.57, 0.0, 0), top, 0.3));
  scene->objects.push_back(object("wall", BodyRole::Fixed, Shape::box(Vec3(0.12, 0.04, 0.20)),
                                  Vec3(0.72, 0.11, 0), top, 0.0));
  return scene;
}

std::shared_ptr<SceneDescription> makeEnclosedScene() {
  auto scene = makeFreeScene();
  scene->name = "enclosed";
  const double top = scene->table.topHeight();
  scene->objects.push_back(object("left_wall", BodyRole::Fixed, Shape::box(Vec3(0.30, 0.04, 0.20)),
                                  Vec3(0.72, 0.12, 0), top, 0.0));
  scene->objects.push_back(object("right_wall", BodyRole::Fixed, Shape::box(Vec3(0.30, 0.04, 0.20)),
                                  Vec3(0.72, -0.12, 0), top, 0.0));
  scene->objects.push_back(object("front_box", BodyRole::Manipulatable, Shape::box(Vec3(0.06, 0.16, 0.10)),
                                  Vec3(0.60, 0.0, 0), top, 0.3));
  return scene;
}

RunConfig makeRun(SceneHandle scene) {
  RunConfig run;
  run.scene = std::move(scene);
  run.engine = "mock";
  run.physics.timeStep = 0.01;
  run.planner.maxTime = 30.0;
  run.planner.maxIterations = 200;
  run.planner.threads = 1;
  run.planner.controlDuration = {{5, 20}};
  return run;
}

ManipulationKnowledge makeKnowledge(const SceneDescription& scene, const Vec3& targetRegionSize) {
  ManipulationKnowledge km;
  const auto& target = scene.objects[static_cast<std::size_t>(scene.targetIndex())];
  km.targetRegion.pose = Pose(target.pose.position, Quat::Identity());
  km.targetRegion.halfExtents = 0.5 * targetRegionSize;
  km.targetRegionRule = "test";
  for (const auto& o : scene.objects) {
    ObjectKnowledge ok;
    ok.name = o.name;
    ok.objectClass = toString(o.role);
    if (o.role == BodyRole::Manipulatable) {
      // Side faces of the object, lower 80 % of its height, 2 cm beyond each side.
      const Vec3 h = o.shape.localHalfExtents();
      ManipulationRegion region;
      region.box.pose = Pose(Vec3(0, 0, -0.2 * h.z()), Quat::Identity());
      region.box.halfExtents = Vec3(h.x() + 0.02, h.y() + 0.02, 0.8 * h.z());
      region.rule = "test_sides";
      ok.regions.push_back(region);
    }
    km.objects.push_back(ok);
    if (o.role != BodyRole::Fixed) {
      Box box;
      box.pose = o.pose;
      box.halfExtents = o.shape.localHalfExtents();
      if (km.targetRegion.overlaps(box)) km.objectsInTargetRegion.push_back(o.name);
    }
  }
  return km;
}

}  // namespace kpmp::test
