#include <catch2/catch.hpp>

#include "planner/validity.h"
#include "tests/support/mock_world.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using namespace kpmp::test;

namespace {

struct Fixture {
  std::shared_ptr<SceneDescription> scene = makeBlockedScene();
  ManipulationKnowledge km = makeKnowledge(*scene);
  ValidityConfig config;
  ValidityChecker checker{scene, km, config};
  BodyTable bodies{*scene};
  WorldState state = initialState(*scene, bodies);
  Pose targetRef = state.bodies[static_cast<std::size_t>(bodies.target())].pose;

  BodyId id(const std::string& name) const { return bodies.find(name); }
  Contact contact(const std::string& a, const std::string& b, const Vec3& p, double vn = 0.0) const {
    Contact c;
    c.a = id(a);
    c.b = id(b);
    c.position = p;
    c.normalVelocity = vn;
    return c;
  }
  Vec3 objectPoint(const std::string& name, const Vec3& local) const {
    return state.bodies[static_cast<std::size_t>(id(name))].pose * local;
  }
};

}  // namespace

TEST_CASE("the start state of a valid scene is valid", "[validity]") {
  Fixture f;
  CHECK(f.checker.check(f.state, {}, f.targetRef) == Validity::Valid);
}

TEST_CASE("robot contact with fixed objects, the table or the target is invalid", "[validity]") {
  Fixture f;
  CHECK(f.checker.check(f.state, {f.contact("gripper_body", "wall", f.objectPoint("wall", Vec3::Zero()))},
                        f.targetRef) == Validity::RobotHitFixed);
  CHECK(f.checker.check(f.state, {f.contact("table", "lwr_link_5", Vec3(0.5, 0, 0.4))}, f.targetRef) ==
        Validity::RobotHitFixed);
  CHECK(f.checker.check(f.state, {f.contact("gripper_finger_left", "target", f.objectPoint("target", Vec3::Zero()))},
                        f.targetRef) == Validity::RobotHitTarget);
}

TEST_CASE("robot contact with a manipulatable object is valid only in its region and slow", "[validity]") {
  Fixture f;
  // The blocker's side face, low: inside the test region (side faces, lower 80 %).
  const Vec3 side = f.objectPoint("blocker", Vec3(-0.03, 0.0, -0.02));
  CHECK(f.checker.check(f.state, {f.contact("gripper_body", "blocker", side, -0.1)}, f.targetRef) == Validity::Valid);
  // Its top face is outside every region.
  const Vec3 top = f.objectPoint("blocker", Vec3(0.0, 0.0, 0.05));
  CHECK(f.checker.check(f.state, {f.contact("gripper_body", "blocker", top, 0.0)}, f.targetRef) ==
        Validity::OutsideManipulationRegion);
  // Approaching faster than the threshold (0.3 m/s by default).
  CHECK(f.checker.check(f.state, {f.contact("gripper_body", "blocker", side, -0.5)}, f.targetRef) ==
        Validity::ContactTooFast);
  // Separating fast is not an impact.
  CHECK(f.checker.check(f.state, {f.contact("gripper_body", "blocker", side, 0.5)}, f.targetRef) == Validity::Valid);
}

TEST_CASE("a manipulatable object touching the target is invalid", "[validity]") {
  Fixture f;
  CHECK(f.checker.check(f.state, {f.contact("blocker", "target", Vec3(0.65, 0, 0.45))}, f.targetRef) ==
        Validity::ObjectHitTarget);
  CHECK(f.checker.check(f.state, {f.contact("blocker", "table", Vec3(0.57, 0, 0.4))}, f.targetRef) == Validity::Valid);
}

TEST_CASE("falls, target displacement, joint limits and blow-ups are invalid", "[validity]") {
  Fixture f;
  WorldState s = f.state;
  s.bodies[static_cast<std::size_t>(f.id("blocker"))].pose.position.x() = 1.3;  // beyond the table edge
  CHECK(f.checker.check(s, {}, f.targetRef) == Validity::ObjectFell);
  s = f.state;
  s.bodies[static_cast<std::size_t>(f.id("blocker"))].pose.position.z() = 0.3;  // below the top
  CHECK(f.checker.check(s, {}, f.targetRef) == Validity::ObjectFell);
  s = f.state;
  s.bodies[static_cast<std::size_t>(f.id("target"))].pose.position.x() += 0.011;
  CHECK(f.checker.check(s, {}, f.targetRef) == Validity::TargetMoved);
  s.bodies[static_cast<std::size_t>(f.id("target"))].pose.position.x() -= 0.002;  // 9 mm: tolerated
  CHECK(f.checker.check(s, {}, f.targetRef) == Validity::Valid);
  s = f.state;
  s.q[1] = 2.2;  // A2 limit is 2.094 rad
  CHECK(f.checker.check(s, {}, f.targetRef) == Validity::JointLimit);
  s = f.state;
  s.bodies[3].twist.linear.x() = std::nan("");
  CHECK(f.checker.check(s, {}, f.targetRef) == Validity::BlownUp);
  CHECK(f.checker.check(f.state, {}, f.targetRef, StepStatus::BlownUp) == Validity::BlownUp);
}

TEST_CASE("self-collision counts only between non-adjacent links", "[validity]") {
  Fixture f;
  CHECK(f.checker.check(f.state, {f.contact("lwr_link_1", "lwr_link_2", Vec3(0, 0, 0.7))}, f.targetRef) ==
        Validity::Valid);
  CHECK(f.checker.check(f.state, {f.contact("gripper_finger_left", "gripper_finger_right", Vec3(0, 0, 0.7))},
                        f.targetRef) == Validity::Valid);
  CHECK(f.checker.check(f.state, {f.contact("lwr_link_1", "lwr_link_5", Vec3(0, 0, 0.7))}, f.targetRef) ==
        Validity::SelfCollision);
  // The gripper body is fixed to link 7: it and link 6 are adjacent through joint 7.
  CHECK(f.checker.check(f.state, {f.contact("gripper_body", "lwr_link_6", Vec3(0, 0, 0.7))}, f.targetRef) ==
        Validity::Valid);
  CHECK(f.checker.check(f.state, {f.contact("gripper_body", "lwr_link_4", Vec3(0, 0, 0.7))}, f.targetRef) ==
        Validity::SelfCollision);
}

TEST_CASE("the first reason in enum order is reported whatever the contact order", "[validity]") {
  Fixture f;
  const Contact fixed = f.contact("gripper_body", "wall", Vec3(0.72, 0.11, 0.5));
  const Contact hit = f.contact("blocker", "target", Vec3(0.65, 0, 0.45));
  CHECK(f.checker.check(f.state, {fixed, hit}, f.targetRef) == Validity::RobotHitFixed);
  CHECK(f.checker.check(f.state, {hit, fixed}, f.targetRef) == Validity::RobotHitFixed);
}

TEST_CASE("knowledge naming an unknown object is rejected", "[validity]") {
  Fixture f;
  ManipulationKnowledge km = f.km;
  km.objects.push_back(ObjectKnowledge{"ghost", "Box", {}});
  CHECK_THROWS_AS(ValidityChecker(f.scene, km, f.config), Error);
}

TEST_CASE("validity names round-trip", "[validity]") {
  for (int i = 0; i < static_cast<int>(Validity::Count); ++i)
    CHECK(validityFromString(toString(static_cast<Validity>(i))) == static_cast<Validity>(i));
  CHECK_THROWS_AS(validityFromString("nonsense"), Error);
}

TEST_CASE("an object tilted past the tilt limit from its resting orientation toppled", "[validity]") {
  Fixture f;
  WorldState s = f.state;
  // Off by default (the paper's validity): a toppled object is valid.
  s.bodies[static_cast<std::size_t>(f.id("blocker"))].pose.orientation =
      Quat(Eigen::AngleAxisd(1.5, Vec3::UnitX())) * s.bodies[static_cast<std::size_t>(f.id("blocker"))].pose.orientation;
  CHECK(f.checker.check(s, {}, f.targetRef) == Validity::Valid);
  f.config.tiltLimit = 0.6;
  const ValidityChecker strict(f.scene, f.km, f.config);
  CHECK(strict.check(s, {}, f.targetRef) == Validity::ObjectFell);
  s = f.state;
  Pose& blocker = s.bodies[static_cast<std::size_t>(f.id("blocker"))].pose;
  const Quat rest = blocker.orientation;
  blocker.orientation = Quat(Eigen::AngleAxisd(0.5, Vec3::UnitX())) * rest;  // pushed, rocking
  CHECK(strict.check(s, {}, f.targetRef) == Validity::Valid);
  blocker.orientation = Quat(Eigen::AngleAxisd(0.7, Vec3::UnitY())) * rest;  // beyond 0.6 rad
  CHECK(strict.check(s, {}, f.targetRef) == Validity::ObjectFell);
  blocker.orientation = Quat(Eigen::AngleAxisd(2.0, Vec3::UnitZ())) * rest;  // turned flat: fine
  CHECK(strict.check(s, {}, f.targetRef) == Validity::Valid);

  // An object that rests lying on its side is measured from that pose, not from upright.
  auto lying = makeBlockedScene();
  auto& blockerDesc = lying->objects[static_cast<std::size_t>(lying->findObject("blocker"))];
  blockerDesc.pose.orientation = Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()));
  const ValidityChecker checker(lying, makeKnowledge(*lying), f.config);
  BodyTable bodies(*lying);
  WorldState start = initialState(*lying, bodies);
  CHECK(checker.check(start, {}, f.targetRef) == Validity::Valid);
  start.bodies[static_cast<std::size_t>(bodies.find("blocker"))].pose.orientation = Quat::Identity();
  CHECK(checker.check(start, {}, f.targetRef) == Validity::ObjectFell);
}

namespace {

/// The fixture's state with arm joints q: every link body moved to its forward-kinematics pose.
WorldState withJoints(const Fixture& f, std::vector<double> q) {
  WorldState s = f.state;
  const RobotModel& robot = *f.scene->robotModel;
  const auto poses = robot.linkPoses(f.scene->robot.basePose, q, s.fingers.empty() ? 0.0 : s.fingers.front());
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const BodyId id = f.bodies.ofLink(static_cast<int>(l));
    if (id >= 0) s.bodies[static_cast<std::size_t>(id)].pose = poses[l];
  }
  s.q = std::move(q);
  return s;
}

/// The smallest wrist bend (joint 6, 0.002 rad steps from the start's) at which `checker` rejects
/// the state, or -1.
double firstRejectedBend(const Fixture& f, const ValidityChecker& checker) {
  for (double bend = f.state.q[5]; bend < 2.0; bend += 0.002) {
    std::vector<double> q = f.state.q;
    q[5] = bend;
    if (checker.check(withJoints(f, q), {}, f.targetRef) != Validity::Valid) return bend;
  }
  return -1.0;
}

}  // namespace

namespace {
/// The fixture's config with the margins a user would set (both are off by default).
ValidityConfig withMargins(const Fixture& f) {
  ValidityConfig c = f.config;
  c.jointLimitMargin = 0.02;
  c.selfClearance = 0.005;
  return c;
}
}  // namespace

TEST_CASE("the margins are off by default: the paper's validity", "[validity]") {
  const ValidityConfig defaults;
  CHECK(defaults.jointLimitMargin == 0.0);
  CHECK(defaults.selfClearance == 0.0);
  // At the limit itself (within the motors' 1e-6 rad of settling) a joint is valid.
  Fixture f;
  std::vector<double> q = f.state.q;
  q[5] = f.checker.jointUpper()[5];
  CHECK(f.checker.check(withJoints(f, q), {}, f.targetRef) == Validity::Valid);
}

TEST_CASE("a joint within joint_limit_margin of its limit is a planning guard only", "[validity]") {
  Fixture f;
  const ValidityConfig margins = withMargins(f);
  const ValidityChecker checker(f.scene, f.km, margins);
  const double upper = checker.jointUpper()[5];
  std::vector<double> q = f.state.q;
  q[5] = upper - 0.5 * margins.jointLimitMargin;
  const WorldState near = withJoints(f, q);
  CHECK(checker.check(near, {}, f.targetRef) == Validity::NearJointLimit);
  CHECK(checker.check(near, {}, f.targetRef, StepStatus::Ok, Rules::Task) == Validity::Valid);
  CHECK(isPlanningGuard(Validity::NearJointLimit));
  CHECK(f.checker.check(near, {}, f.targetRef) == Validity::Valid);
}

TEST_CASE("a joint that starts inside the margin may stay there but not move further out", "[validity]") {
  Fixture f;
  const double lower = f.checker.jointLower()[0];
  f.scene->robot.initialJoints[0] = lower + 0.005;
  const ValidityChecker checker(f.scene, f.km, withMargins(f));
  std::vector<double> q = f.state.q;
  q[0] = lower + 0.005;
  CHECK(checker.check(withJoints(f, q), {}, f.targetRef) == Validity::Valid);
  q[0] = lower + 0.001;
  CHECK(checker.check(withJoints(f, q), {}, f.targetRef) == Validity::NearJointLimit);
}

TEST_CASE("robot bodies closer than self_clearance are rejected before they touch", "[validity]") {
  Fixture f;
  ValidityConfig touching = withMargins(f);
  touching.jointLimitMargin = 0.0;
  touching.selfClearance = 1e-6;
  ValidityConfig clear = touching;
  clear.selfClearance = 0.01;
  // Bending the wrist far enough brings the gripper's flange into link 5.
  ValidityConfig half = touching;
  half.selfClearance = 0.005;
  const double touch = firstRejectedBend(f, ValidityChecker(f.scene, f.km, touching));
  const double between = firstRejectedBend(f, ValidityChecker(f.scene, f.km, half));
  const double margin = firstRejectedBend(f, ValidityChecker(f.scene, f.km, clear));
  REQUIRE(touch > 0.0);
  REQUIRE(margin > 0.0);
  CHECK(touch < f.checker.jointUpper()[5]);
  // The flange and the gripper body close on link 5 at a slant: each mm of clearance costs
  // some hundredths of a radian of the wrist's bend.
  CHECK(margin < between);
  CHECK(between < touch);
  CHECK(touch - margin > 0.05);
  std::vector<double> q = f.state.q;
  q[5] = margin;
  const WorldState s = withJoints(f, q);
  const ValidityChecker checker(f.scene, f.km, clear);
  CHECK(checker.check(s, {}, f.targetRef) == Validity::NearSelfCollision);
  CHECK(checker.check(s, {}, f.targetRef, StepStatus::Ok, Rules::Task) == Validity::Valid);
}

TEST_CASE("a robot pair already within self_clearance at the start is not checked", "[validity]") {
  Fixture f;
  ValidityConfig clear = f.config;
  clear.jointLimitMargin = 0.0;
  clear.selfClearance = 0.01;
  const double margin = firstRejectedBend(f, ValidityChecker(f.scene, f.km, clear));
  REQUIRE(margin > 0.0);
  f.scene->robot.initialJoints[5] = margin + 0.01;
  const ValidityChecker checker(f.scene, f.km, clear);
  std::vector<double> q = f.state.q;
  q[5] = margin + 0.01;
  CHECK(checker.check(withJoints(f, q), {}, f.targetRef) == Validity::Valid);
}
