#include <catch2/catch.hpp>

#include "planner/approach_clearance.h"
#include "planner/goal_region.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using namespace kpmp::test;

namespace {

/// makeEnclosedScene: the front box stands where the gripper body must be at every heading the
/// walls leave.
struct Enclosure {
  std::shared_ptr<SceneDescription> scene = makeEnclosedScene();
  std::unique_ptr<BodyTable> bodies;
  std::unique_ptr<GoalRegion> goal;
  std::unique_ptr<ApproachClearance> clearance;
  BodyId front = -1;
  WorldState state;
  UncertaintyRegion region;  ///< the front box's, sigma 0 unless a test sets it

  Enclosure() {
    bodies = std::make_unique<BodyTable>(*scene);
    front = bodies->find("front_box");
    goal = std::make_unique<GoalRegion>(scene, GoalConfig{}, 0.2);
    clearance = std::make_unique<ApproachClearance>(*scene, *bodies, *goal, std::vector<BodyId>{front});
    state = initialState(*scene, *bodies);
    region.objects.resize(1);
  }
  Vec3& frontPosition() { return state.bodies[static_cast<std::size_t>(front)].pose.position; }
  bool open() const { return clearance->open(state, region, Vec3(0.01, 0.01, 0.05)); }
};

}  // namespace

TEST_CASE("approach clearance: the hand fits at R_goal around a lone target", "[clearance]") {
  auto scene = makeFreeScene();
  const BodyTable bodies(*scene);
  const GoalRegion goal(scene, GoalConfig{}, 0.2);
  const ApproachClearance clearance(*scene, bodies, goal, {});
  CHECK(clearance.open(initialState(*scene, bodies), UncertaintyRegion{}, Vec3(0.01, 0.01, 0.05)));
}

TEST_CASE("approach clearance: a box where the gripper body must be closes the approach until it is pushed away",
          "[clearance]") {
  Enclosure e;
  REQUIRE_FALSE(e.goal->handBoxes().empty());
  CHECK_FALSE(e.open());
  // A nudge of a centimetre leaves it in the way.
  e.frontPosition().y() += 0.01;
  CHECK_FALSE(e.open());
  // Pushed well clear of the enclosure (off to the robot's left, nowhere near the walls).
  e.frontPosition() = Vec3(0.40, 0.35, e.frontPosition().z());
  CHECK(e.open());
}

TEST_CASE("approach clearance: an uncertain object closes a gap its sigma could fill", "[clearance]") {
  Enclosure e;
  // Back the box away from the target along -x until the hand just fits in front of it.
  const double z = e.frontPosition().z();
  double x = 0.60;
  while (!e.open() && x > 0.30) {
    x -= 0.002;
    e.frontPosition() = Vec3(x, 0.0, z);
  }
  REQUIRE(e.open());
  REQUIRE(x < 0.60);
  // Its mean pose leaves a gap of at most 2 mm: one sigma of 1 cm fills it.
  e.region.objects[0].sigma = Vec3(0.01, 0.01, 0.05);
  CHECK_FALSE(e.open());
  // A certain object is taken at its pose.
  e.region.objects[0].sigma = Vec3::Zero();
  CHECK(e.open());
}

TEST_CASE("approach clearance: the target itself is never an obstacle, a fixed object is", "[clearance]") {
  Enclosure e;
  e.frontPosition() = Vec3(0.40, 0.35, e.frontPosition().z());
  REQUIRE(e.open());
  // A fixed block right where the fingers close: nothing fits.
  ObjectDescription block;
  block.name = "block";
  block.role = BodyRole::Fixed;
  block.shape = Shape::box(Vec3(0.04, 0.30, 0.20));
  block.pose = Pose(Vec3(0.66, 0.0, e.scene->table.topHeight() + 0.10), Quat::Identity());
  auto scene = std::make_shared<SceneDescription>(*e.scene);
  scene->objects.push_back(block);
  const BodyTable bodies(*scene);
  const GoalRegion goal(scene, GoalConfig{}, 0.2);
  const ApproachClearance clearance(*scene, bodies, goal, {bodies.find("front_box")});
  WorldState state = initialState(*scene, bodies);
  state.bodies[static_cast<std::size_t>(bodies.find("front_box"))].pose.position = e.frontPosition();
  CHECK_FALSE(clearance.open(state, e.region, Vec3(0.01, 0.01, 0.05)));
}

TEST_CASE("approach clearance past the fixed objects: a movable box in the way leaves it open and a fixed one closes it",
          "[clearance]") {
  Enclosure e;
  REQUIRE_FALSE(e.open());
  // The walls leave headings open: only the pushable front box is in the way.
  CHECK(e.clearance->openPastFixed(e.state, Vec3(0.01, 0.01, 0.05)));
  // The same box fixed: no push can clear it.
  auto scene = makeEnclosedScene();
  scene->objects[static_cast<std::size_t>(scene->findObject("front_box"))].role = BodyRole::Fixed;
  const BodyTable bodies(*scene);
  const GoalRegion goal(scene, GoalConfig{}, 0.2);
  const ApproachClearance clearance(*scene, bodies, goal, {});
  CHECK_FALSE(clearance.openPastFixed(initialState(*scene, bodies), Vec3(0.01, 0.01, 0.05)));
}
