#include <catch2/catch.hpp>

#include <cmath>

#include "core/body_table.h"
#include "planner/free_motion.h"
#include "planner/random.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using namespace kpmp::test;

namespace {
using Capsule = FreeMotionProbe::Capsule;

Capsule segment(const Vec3& a, const Vec3& b, double radius) { return {0.5 * (a + b), 0.5 * (b - a), radius}; }

/// Points on the surface of a shape at `pose` (corners and rims), for containment checks.
std::vector<Vec3> surfacePoints(const Shape& shape, const Pose& pose, Rng& rng) {
  std::vector<Vec3> local;
  const Vec3 h = shape.localHalfExtents();
  for (int i = 0; i < 200; ++i) {
    if (shape.type == ShapeType::Box) {
      local.emplace_back(rng.uniform01() < 0.5 ? -h.x() : h.x(), rng.uniform01() < 0.5 ? -h.y() : h.y(),
                         rng.uniform(-h.z(), h.z()));
    } else if (shape.type == ShapeType::Sphere) {
      Vec3 d(rng.gaussian(0, 1), rng.gaussian(0, 1), rng.gaussian(0, 1));
      local.push_back(shape.radius * d.normalized());
    } else if (shape.type == ShapeType::Cylinder) {
      const double a = rng.uniform(0, 2 * M_PI);
      local.emplace_back(shape.radius * std::cos(a), shape.radius * std::sin(a), rng.uniform(-h.z(), h.z()));
    } else {  // capsule: a point of either cap's sphere or of the side
      const double end = 0.5 * shape.length * (rng.uniform01() < 0.5 ? -1.0 : 1.0);
      const Vec3 d = Vec3(rng.gaussian(0, 1), rng.gaussian(0, 1), rng.gaussian(0, 1)).normalized();
      local.push_back(Vec3(0, 0, rng.uniform01() < 0.5 ? end : rng.uniform(-end, end)) + shape.radius * d);
    }
  }
  std::vector<Vec3> out;
  for (const Vec3& p : local) out.push_back(pose.position + pose.orientation * p);
  return out;
}

double distanceToCapsule(const Vec3& p, const Capsule& c) {
  const Vec3 a = c.centre - c.halfAxis, d = 2.0 * c.halfAxis;
  const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (p - (a + t * d)).norm() - c.radius;
}

struct ProbeFixture {
  std::shared_ptr<SceneDescription> scene = makeBlockedScene();
  BodyTable bodies{*scene};
  BodyId blocker = bodies.find("blocker");
  BodyId target = bodies.target();
  FreeMotionProbe probe{*scene, bodies, UncertaintyModel({blocker, target})};
  WorldState state = initialState(*scene, bodies);
  UncertaintyRegion region;

  explicit ProbeFixture(double sigma = 0.01) {
    for (BodyId id : {blocker, target})
      region.objects.push_back({planarPose(state.bodies[static_cast<std::size_t>(id)].pose), Vec3(sigma, sigma, 0.05)});
  }
  /// Moves every robot link by `offset` (a rigid shift of the whole arm).
  void shiftRobot(const Vec3& offset) {
    for (std::size_t id = 0; id < bodies.size(); ++id)
      if (bodies[static_cast<BodyId>(id)].role == BodyRole::Robot) state.bodies[id].pose.position += offset;
  }
  BodyId gripperBody() const {
    for (std::size_t id = bodies.size(); id-- > 0;)
      if (bodies[static_cast<BodyId>(id)].role == BodyRole::Robot) return static_cast<BodyId>(id);
    return -1;
  }
};
}  // namespace

TEST_CASE("capsule distance is the gap between segment surfaces", "[free_motion]") {
  // Parallel segments 0.3 apart, radii 0.05 and 0.1.
  CHECK(FreeMotionProbe::distance(segment({0, 0, 0}, {1, 0, 0}, 0.05), segment({0, 0.3, 0}, {1, 0.3, 0}, 0.1)) ==
        Approx(0.15));
  // Crossing segments (one above the other) 0.2 apart.
  CHECK(FreeMotionProbe::distance(segment({-1, 0, 0}, {1, 0, 0}, 0.0), segment({0, -1, 0.2}, {0, 1, 0.2}, 0.0)) ==
        Approx(0.2));
  // End to end along one line, and a point (sphere) beside a segment's end.
  CHECK(FreeMotionProbe::distance(segment({0, 0, 0}, {1, 0, 0}, 0.1), segment({1.5, 0, 0}, {2, 0, 0}, 0.1)) ==
        Approx(0.3));
  CHECK(FreeMotionProbe::distance(segment({0, 0, 0}, {1, 0, 0}, 0.0), segment({1.3, 0.4, 0}, {1.3, 0.4, 0}, 0.0)) ==
        Approx(0.5));
  // Overlap is negative.
  CHECK(FreeMotionProbe::distance(segment({0, 0, 0}, {1, 0, 0}, 0.2), segment({0.5, 0.1, 0}, {0.5, 0.1, 1}, 0.2)) ==
        Approx(-0.3));
}

TEST_CASE("a shape's bounding capsule holds every point of its surface", "[free_motion]") {
  Rng rng(7);
  const Pose pose(Vec3(0.3, -0.2, 0.5), Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())));
  for (const Shape& shape : {Shape::box(Vec3(0.06, 0.12, 0.10)), Shape::box(Vec3(0.3, 0.02, 0.05)),
                             Shape::cylinder(0.025, 0.15), Shape::capsule(0.04, 0.2), Shape::sphere(0.05)}) {
    INFO("shape " << toString(shape.type) << " " << shape.size.transpose() << " r " << shape.radius);
    const Capsule c = FreeMotionProbe::bound(shape, pose);
    for (const Vec3& p : surfacePoints(shape, pose, rng)) REQUIRE(distanceToCapsule(p, c) <= 1e-9);
    // Not grossly larger than the shape: it reaches no farther from the centre than the sum of
    // the shape's half extents.
    CHECK((c.halfAxis.norm() + c.radius) <= shape.localHalfExtents().sum() + 1e-9);
  }
}

TEST_CASE("a robot far from the uncertain objects moves freely and one beside them does not", "[free_motion]") {
  ProbeFixture f;
  // The test scene's arm starts raised above the table, far from both objects.
  CHECK(f.probe.clear(f.state, {}, f.region));
  // Lower the hand onto the blocker: the gripper then overlaps its grown bound.
  const BodyId gripper = f.gripperBody();
  const Vec3 blocker = f.state.bodies[static_cast<std::size_t>(f.blocker)].pose.position;
  f.shiftRobot(blocker - f.state.bodies[static_cast<std::size_t>(gripper)].pose.position + Vec3(0, 0, 0.12));
  CHECK_FALSE(f.probe.clear(f.state, {}, f.region));
}

TEST_CASE("the clearance grows with the uncertain objects' sigma and is taken at U_E's mean", "[free_motion]") {
  ProbeFixture tight(0.001);
  const BodyId gripper = tight.gripperBody();
  const Vec3 blocker = tight.state.bodies[static_cast<std::size_t>(tight.blocker)].pose.position;
  const Vec3 toBlocker = blocker - tight.state.bodies[static_cast<std::size_t>(gripper)].pose.position;
  // The gripper 35 cm above the blocker's centre: clear of a well-known blocker, not of one
  // known to 5 cm (4 sigma = 20 cm beyond its bound).
  tight.shiftRobot(toBlocker + Vec3(0, 0, 0.35));
  CHECK(tight.probe.clear(tight.state, {}, tight.region));
  ProbeFixture wide(0.05);
  wide.shiftRobot(toBlocker + Vec3(0, 0, 0.35));
  CHECK_FALSE(wide.probe.clear(wide.state, {}, wide.region));
  // The gripper just above the blocker, whose U_E mean is 0.3 m to the side: the trials draw
  // it there, so the motion is free although the nominal blocker is under the hand.
  ProbeFixture moved(0.001);
  moved.shiftRobot(toBlocker + Vec3(0, 0, 0.12));
  REQUIRE_FALSE(moved.probe.clear(moved.state, {}, moved.region));
  moved.region.objects[0].mean.y() += 0.3;
  CHECK(moved.probe.clear(moved.state, {}, moved.region));
}

TEST_CASE("a robot touching any movable object is not a free motion", "[free_motion]") {
  ProbeFixture f;
  REQUIRE(f.probe.clear(f.state, {}, f.region));
  Contact c;
  c.a = f.gripperBody();
  c.b = f.blocker;
  CHECK_FALSE(f.probe.clear(f.state, {c}, f.region));
  std::swap(c.a, c.b);
  CHECK_FALSE(f.probe.clear(f.state, {c}, f.region));
  // Robot on the table or objects on each other do not count: the checker judges those.
  c.a = f.blocker;
  c.b = f.bodies.table();
  CHECK(f.probe.clear(f.state, {c}, f.region));
}

TEST_CASE("trials settle only from states at rest with no draw over the table's edge", "[free_motion]") {
  ProbeFixture f;
  CHECK(f.probe.settled(f.state, f.region));
  SECTION("a sliding object") {
    f.state.bodies[static_cast<std::size_t>(f.blocker)].twist.linear = Vec3(0.05, 0, 0);
    CHECK_FALSE(f.probe.settled(f.state, f.region));
  }
  SECTION("a spinning object") {
    f.state.bodies[static_cast<std::size_t>(f.target)].twist.angular = Vec3(0, 0, 0.5);
    CHECK_FALSE(f.probe.settled(f.state, f.region));
  }
  SECTION("an object whose draws reach the table's edge") {
    // The table spans x in [-0.5, 0.5] about its centre; put the target's mean 3 cm inside the far edge.
    const double edge = f.scene->table.pose.position.x() + 0.5 * f.scene->table.size.x();
    f.region.objects[1].mean.x() = edge - 0.03;
    CHECK_FALSE(f.probe.settled(f.state, f.region));
  }
}

TEST_CASE("a settled trial runs on while an object could still move a millimetre", "[free_motion]") {
  ProbeFixture f;
  CHECK(f.probe.atRest(f.state, 0.2));
  auto& blocker = f.state.bodies[static_cast<std::size_t>(f.blocker)].twist;
  blocker.linear = Vec3(0.02, 0, 0);  // pushed clear of a neighbour it was drawn into
  CHECK_FALSE(f.probe.atRest(f.state, 0.2));
  CHECK(f.probe.atRest(f.state, 0.01));  // 0.2 mm before the control ends
  blocker.linear = Vec3(0.001, 0, 0);    // resting jitter
  CHECK(f.probe.atRest(f.state, 0.2));
  blocker.angular = Vec3(0, 0, 0.2);     // turning 4 deg in the rest of the control
  CHECK_FALSE(f.probe.atRest(f.state, 0.2));
}
