#include <catch2/catch.hpp>

#include "planner/goal_region.h"
#include "planner/pose_sampler.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using namespace kpmp::test;

namespace {
struct Fixture {
  std::shared_ptr<SceneDescription> scene = makeFreeScene();  // opening 0.10, target r 0.025
  GoalConfig config;                                          // 2 cm, 0.35 rad, 2 sigma
  GoalRegion goal{scene, config, 0.2};
  Pose target = scene->objects[0].pose;
  std::vector<double> open = std::vector<double>(2, scene->robotModel->fingerPositionForOpening(0.10));
  Vec3 sigma = Vec3(0.01, 0.01, 0.05);
  Pose tcp(const Vec3& offset, double heading = 0.0) const {
    return Pose(target.position + offset, RegionBiasedPoseSampler::preGraspOrientation(heading, false));
  }
};
}  // namespace

TEST_CASE("a side pre-grasp centred on the target is in R_goal", "[goal]") {
  Fixture f;
  CHECK(f.goal.contains(f.tcp(Vec3::Zero()), f.target, f.sigma, f.open));
  CHECK(f.goal.contains(f.tcp(Vec3::Zero(), 1.2), f.target, f.sigma, f.open));
  CHECK(f.goal.evaluate(f.tcp(Vec3::Zero()), f.target, f.sigma, f.open).distance == 0.0);
}

TEST_CASE("R_goal: position tolerance along the approach, aperture across it", "[goal]") {
  Fixture f;
  // Approach axis is +x at heading 0: 15 mm along it is within the 2 cm tolerance.
  CHECK(f.goal.contains(f.tcp(Vec3(0.015, 0, 0)), f.target, f.sigma, f.open));
  CHECK_FALSE(f.goal.contains(f.tcp(Vec3(0.025, 0, 0)), f.target, f.sigma, f.open));
  // Across (closing axis y): 0.025 + 2 * 0.01 + |dy| <= 0.05 holds for dy = 4 mm, not 6 mm.
  CHECK(f.goal.contains(f.tcp(Vec3(0, 0.004, 0)), f.target, f.sigma, f.open));
  CHECK_FALSE(f.goal.contains(f.tcp(Vec3(0, 0.006, 0)), f.target, f.sigma, f.open));
  // A larger target uncertainty no longer fits the aperture.
  CHECK_FALSE(f.goal.contains(f.tcp(Vec3::Zero()), f.target, Vec3(0.015, 0.015, 0.05), f.open));
  // With the true pose known (sigma 0) a 2 cm lateral offset still fits.
  CHECK(f.goal.contains(f.tcp(Vec3(0, 0.019, 0)), f.target, Vec3::Zero(), f.open));
}

TEST_CASE("R_goal: closing and approach axes must be horizontal, fingers open", "[goal]") {
  Fixture f;
  Pose tilted = f.tcp(Vec3::Zero());
  tilted.orientation = Quat(Eigen::AngleAxisd(0.5, Vec3::UnitY())) * tilted.orientation;  // approach tilts 0.5 rad
  CHECK_FALSE(f.goal.contains(tilted, f.target, f.sigma, f.open));
  Pose slightly = f.tcp(Vec3::Zero());
  slightly.orientation = Quat(Eigen::AngleAxisd(0.3, Vec3::UnitY())) * slightly.orientation;
  CHECK(f.goal.contains(slightly, f.target, f.sigma, f.open));
  Pose rolled = f.tcp(Vec3::Zero());
  rolled.orientation = rolled.orientation * Quat(Eigen::AngleAxisd(0.6, Vec3::UnitZ()));  // closing axis tilts
  CHECK_FALSE(f.goal.contains(rolled, f.target, f.sigma, f.open));
  // From above (approach pointing down) is not a side grasp.
  Pose above(f.target.position, Quat(Eigen::AngleAxisd(M_PI, Vec3::UnitX())));
  CHECK_FALSE(f.goal.contains(above, f.target, f.sigma, f.open));
  CHECK_FALSE(f.goal.contains(f.tcp(Vec3::Zero()), f.target, f.sigma, {0.0, 0.0}));
}

TEST_CASE("pose distance is translation plus weighted rotation angle", "[goal]") {
  const Pose a(Vec3(0, 0, 0), Quat::Identity());
  const Pose b(Vec3(0.3, 0.4, 0), Quat(Eigen::AngleAxisd(0.5, Vec3::UnitZ())));
  CHECK(poseDistance(a, b, 0.2) == Approx(0.5 + 0.2 * 0.5));
  CHECK(poseDistance(a, b, 0.2) == Approx(poseDistance(b, a, 0.2)));
  // q and -q are the same rotation.
  const Pose c(Vec3::Zero(), Quat(-1, 0, 0, 0));
  CHECK(poseDistance(a, c, 1.0) == Approx(0.0).margin(1e-7));
}

TEST_CASE("execution success: the true target between the pads is graspable, beside them is not",
          "[goal]") {
  Fixture f;
  // Approach axis +x: a TCP 4 cm past the target centre has it between the 7.5 cm pads: outside
  // R_goal's 2 cm tolerance but graspable.
  CHECK_FALSE(f.goal.contains(f.tcp(Vec3(0.04, 0, 0)), f.target, Vec3::Zero(), f.open));
  CHECK(f.goal.graspable(f.tcp(Vec3(0.04, 0, 0)), f.target, f.open));
  // Beyond the pads' palm end, or short of the fingertips by more than the tolerance: not.
  CHECK_FALSE(f.goal.graspable(f.tcp(Vec3(0.09, 0, 0)), f.target, f.open));
  CHECK_FALSE(f.goal.graspable(f.tcp(Vec3(-0.03, 0, 0)), f.target, f.open));
  // Across the closing axis the target must fit the opening: 0.025 + |dy| <= 0.05.
  CHECK(f.goal.graspable(f.tcp(Vec3(0, 0.02, 0)), f.target, f.open));
  CHECK_FALSE(f.goal.graspable(f.tcp(Vec3(0, 0.03, 0)), f.target, f.open));
  // Closed fingers or a tilted gripper cannot grasp.
  CHECK_FALSE(f.goal.graspable(f.tcp(Vec3::Zero()), f.target, std::vector<double>(2, 0.0)));
}

TEST_CASE("R_goal keeps a k-sigma displaced target between the pads along the approach", "[goal]") {
  Fixture f;
  // graspable() takes the target centre up to 2 cm ahead of the fingertips; with 2 sigma = 2 cm
  // the TCP must end at or past the centre. Approach axis is +x at heading 0.
  CHECK(f.goal.contains(f.tcp(Vec3(0.0, 0, 0)), f.target, f.sigma, f.open));
  CHECK_FALSE(f.goal.contains(f.tcp(Vec3(-0.005, 0, 0)), f.target, f.sigma, f.open));
  // A target displaced 2 sigma away from every TCP in R_goal along the approach is graspable.
  for (double along : {0.0, 0.01, 0.019}) {
    const Pose tcp = f.tcp(Vec3(along, 0, 0));
    REQUIRE(f.goal.contains(tcp, f.target, f.sigma, f.open));
    for (double shift : {-0.019, 0.019}) {
      Pose moved = f.target;
      moved.position.x() += shift;
      CHECK(f.goal.graspable(tcp, moved, f.open));
    }
  }
  // Known pose (sigma 0): the 2 cm tolerance applies on both sides again.
  CHECK(f.goal.contains(f.tcp(Vec3(-0.015, 0, 0)), f.target, Vec3::Zero(), f.open));
  // 1.2 cm sigma (real_robot): R_goal is not empty, it starts 4 mm past the centre.
  const Vec3 wide(0.012, 0.012, 0.05);
  CHECK(f.goal.feasible(f.target, wide));
  CHECK_FALSE(f.goal.contains(f.tcp(Vec3(0.0, 0, 0)), f.target, wide, f.open));
  CHECK(f.goal.contains(f.tcp(Vec3(0.005, 0, 0)), f.target, wide, f.open));
}

TEST_CASE("R_goal's centre lies midway between its depth limits, in R_goal when the target centre is not",
          "[goal]") {
  Fixture f;
  const Quat side = RegionBiasedPoseSampler::preGraspOrientation(0.0, false);  // approach +x
  // 1.2 cm sigma: R_goal spans 4 mm to 2 cm past the target centre; its centre is 1.2 cm past.
  const Vec3 wide(0.012, 0.012, 0.05);
  const Pose c = f.goal.centre(f.target, side, wide);
  CHECK(c.position.x() - f.target.position.x() == Approx(0.012));
  CHECK(c.position.y() == Approx(f.target.position.y()));
  CHECK(c.position.z() == Approx(f.target.position.z()));
  CHECK(c.orientation.isApprox(side));
  CHECK(f.goal.contains(c, f.target, wide, f.open));
  CHECK_FALSE(f.goal.contains(f.tcp(Vec3::Zero()), f.target, wide, f.open));
  // Equal margins: 7.9 mm either way along the approach stays inside, 8.1 mm does not.
  for (double d : {-0.0079, 0.0079}) CHECK(f.goal.contains(f.tcp(Vec3(0.012 + d, 0, 0)), f.target, wide, f.open));
  for (double d : {-0.0081, 0.0081})
    CHECK_FALSE(f.goal.contains(f.tcp(Vec3(0.012 + d, 0, 0)), f.target, wide, f.open));
  // Known pose (sigma 0): the centre is the target centre; a turned grasp shifts along its own axis.
  CHECK(f.goal.centre(f.target, side, Vec3::Zero()).position.isApprox(f.target.position));
  const Quat turned = RegionBiasedPoseSampler::preGraspOrientation(0.5 * M_PI, true);  // approach +y
  const Pose t = f.goal.centre(f.target, turned, f.sigma);
  CHECK(t.position.y() - f.target.position.y() == Approx(0.01));
  CHECK(t.position.x() == Approx(f.target.position.x()));
  CHECK(f.goal.contains(t, f.target, f.sigma, f.open));
}

TEST_CASE("R_goal's aperture takes a box target at its widest within k sigma_yaw", "[goal]") {
  auto scene = makeFreeScene();
  scene->objects[0].shape = Shape::box(Vec3(0.04, 0.03, 0.10));
  const GoalRegion goal(scene, GoalConfig{}, 0.2);
  const Vec3 across = Vec3::UnitY();
  Pose target = scene->objects[0].pose;
  // Brute force over the interval against the exact candidates, for several poses and spreads.
  for (double yaw0 : {0.0, 0.4, -1.1, 2.5}) {
    target.orientation = Quat(Eigen::AngleAxisd(yaw0, Vec3::UnitZ()));
    for (double spread : {0.0, 0.1, 0.5, 0.9, 1.6, 3.1}) {
      double brute = 0.0;
      for (int i = 0; i <= 20000; ++i) {
        Pose p = target;
        const double yaw = -spread + 2.0 * spread * i / 20000.0;
        p.orientation = Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())) * target.orientation;
        brute = std::max(brute, goal.targetHalfWidth(p, across));
      }
      INFO("yaw " << yaw0 << " spread " << spread);
      const double widest = goal.widestHalfWidth(target, across, spread);
      CHECK(widest >= brute - 1e-12);
      CHECK(widest <= brute + 1e-6);  // the grid's resolution
    }
  }
  // Unturned, the box shows its 1.5 cm half side across the closing axis; within +-1.4 rad it
  // reaches its half diagonal (2.5 cm, at 0.93 rad), which neither end of the interval shows.
  target.orientation = Quat::Identity();
  CHECK(goal.widestHalfWidth(target, across, 0.0) == Approx(0.015));
  CHECK(goal.widestHalfWidth(target, across, 1.4) == Approx(0.025));
  for (double yaw : {-1.4, 1.4}) {
    Pose end = target;
    end.orientation = Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ()));
    CHECK(goal.targetHalfWidth(end, across) < 0.023);
  }
}

TEST_CASE("an empty R_goal is reported at the key to change: reach, opening or sigmas", "[goal]") {
  auto scene = makeFreeScene();
  CHECK(goalRegionProblems(makeRun(scene)).empty());
  const int t = scene->targetIndex();
  auto edited = [&](auto change) {
    auto s = std::make_shared<SceneDescription>(*scene);
    change(*s);
    const auto problems = goalRegionProblems(makeRun(s));
    return problems.empty() ? std::string("(none)") : problems.front().key;
  };
  // Far beyond the sum of the arm's joint offsets from its base.
  CHECK(edited([&](SceneDescription& s) { s.objects[static_cast<std::size_t>(t)].pose.position.x() += 3.0; }) ==
        "objects[" + std::to_string(t) + "].pose");
  // 1.19 m from the base, 1.21 m from the shoulder (A1's axis runs through A2, so no joint moves
  // it), which the 1.02 m from there to the TCP cannot span: the root's 1.23 m sum could.
  CHECK(edited([&](SceneDescription& s) {
          auto& p = s.objects[static_cast<std::size_t>(t)].pose.position;
          p.x() = s.robot.basePose.position.x() + 1.10;
          p.y() = s.robot.basePose.position.y() + 0.45;
        }) == "objects[" + std::to_string(t) + "].pose");
  // An opening narrower than the target itself.
  CHECK(edited([](SceneDescription& s) { s.robot.gripperOpening = 0.03; }) == "robot.gripper_opening");
  // 2 sigma of 2 cm beside the 2.5 cm radius: more than half the opening.
  CHECK(edited([](SceneDescription& s) { s.uncertainty.positionSigma = 0.02; }) == "goal.uncertainty_sigmas");
}

TEST_CASE("R_goal-steered approaches pitch down only when a level hand would meet the table",
          "[goal]") {
  Fixture standing;
  // The standing target's centre is 7.5 cm above the table: the flange (radius 4.5 cm) clears it.
  CHECK(standing.goal.approachPitch() == 0.0);

  // A cylinder lying on its side, its centre 3 cm above the table: level, the flange would reach
  // 1.5 cm into the table; pitched down, what lies behind the fingertips rises.
  auto lying = makeFreeScene();
  auto& t = lying->objects[0];
  t.shape = Shape::cylinder(0.03, 0.12);
  t.pose = Pose(Vec3(0.68, 0.0, lying->table.topHeight() + 0.03),
                Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitZ())) * Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX())));
  GoalConfig config;
  const GoalRegion goal(lying, config, 0.2);
  const double pitch = goal.approachPitch();
  CHECK(pitch > 0.1);
  CHECK(pitch <= 0.8 * config.orientationTolerance);
  // The flange disc (4.5 cm radius, its far face ~15 cm behind the TCP) then clears the table.
  CHECK(0.03 + 0.149 * std::sin(pitch) - 0.045 * std::cos(pitch) >= GoalRegion::kHandClearance - 1e-3);
  // The pitched pose steered at is still in R_goal, for either closing direction.
  const std::vector<double> open(2, lying->robotModel->fingerPositionForOpening(0.10));
  const Vec3 sigma(0.005, 0.005, 0.05);
  for (const bool flip : {false, true}) {
    const Quat q = GoalRegion::pitchedDown(RegionBiasedPoseSampler::preGraspOrientation(0.0, flip), pitch);
    CHECK(q.toRotationMatrix().col(2).z() < -0.09);  // the approach points down
    CHECK(goal.contains(goal.centre(t.pose, q, sigma), t.pose, sigma, open));
  }

  // Lower than any pitch within the tolerance can fix: the largest allowed.
  t.pose.position.z() = lying->table.topHeight() + 0.005;
  t.shape = Shape::cylinder(0.005, 0.12);
  CHECK(GoalRegion(lying, config, 0.2).approachPitch() == Approx(0.8 * config.orientationTolerance));
}

TEST_CASE("only targets that are not round about the vertical make the grasp heading matter", "[goal]") {
  Fixture f;
  CHECK_FALSE(f.goal.headingMatters(f.target));  // an upright cylinder
  Pose lying = f.target;
  lying.orientation = Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()));
  CHECK(f.goal.headingMatters(lying));
  auto box = makeFreeScene();
  box->objects[0].shape = Shape::box(Vec3(0.05, 0.05, 0.14));
  CHECK(GoalRegion(box, f.config, 0.2).headingMatters(box->objects[0].pose));
}

TEST_CASE("an R_goal emptied by the yaw spread of a lying target says so with the width it judged", "[goal]") {
  // A cylinder lying along the approach: turned by 2 sigma_yaw = 0.1 rad its 14 cm length
  // reaches 3.2 cm across the pads, and 3.2 + 2 cm of 2 sigma exceeds the 5 cm half opening;
  // its 2.5 cm radius alone would fit.
  auto scene = makeFreeScene();
  auto& t = scene->objects[static_cast<std::size_t>(scene->targetIndex())];
  t.shape = Shape::cylinder(0.025, 0.14);
  t.pose = Pose(Vec3(0.68, 0.0, scene->table.topHeight() + 0.025), Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY())));
  scene->uncertainty.positionSigma = 0.01;
  scene->uncertainty.yawSigma = 0.05;
  const auto problems = goalRegionProblems(makeRun(scene));
  REQUIRE(problems.size() == 1);
  CHECK(problems.front().key == "goal.uncertainty_sigmas");
  CHECK_THAT(problems.front().message, Catch::Contains("0.0319 m at its narrowest heading") &&
                                           Catch::Contains("yaw_sigma") && Catch::Contains("(0.1 rad)"));
  // At a third of that yaw sigma it fits.
  scene->uncertainty.yawSigma = 0.015;
  CHECK(goalRegionProblems(makeRun(scene)).empty());
}

TEST_CASE("an R_goal that leaves the TCP no room across the pads gets a note and one with room does not", "[goal]") {
  auto scene = makeFreeScene();  // a 2.5 cm cylinder, 10 cm opening, 2 sigma of 1 cm: 5 mm of room
  CHECK(narrowGoalNote(makeRun(scene)).empty());
  const GoalRegion roomy(scene, GoalConfig{}, 0.2);
  const Pose& pose = scene->objects[static_cast<std::size_t>(scene->targetIndex())].pose;
  CHECK(roomy.lateralRoom(pose, Vec3(0.01, 0.01, 0.05)) == Approx(0.005).margin(1e-9));
  // A 3 cm sphere: 3 + 2 cm is the whole half opening.
  auto& t = scene->objects[static_cast<std::size_t>(scene->targetIndex())];
  t.shape = Shape::sphere(0.03);
  t.pose.position.z() = scene->table.topHeight() + 0.03;
  scene->uncertainty.positionSigma = 0.01;
  CHECK(goalRegionProblems(makeRun(scene)).empty());  // R_goal is not empty, only a plane
  CHECK_THAT(narrowGoalNote(makeRun(scene)), Catch::Contains("0.0 mm of room"));
}

TEST_CASE("the pads' half height is how far the finger box reaches from the TCP along its x axis", "[goal]") {
  Fixture f;
  // configs/robots/kuka_lwr_gripper.urdf: finger boxes 0.02 (x) x 0.016 x 0.075, centred on TCP x.
  CHECK(f.goal.fingerHalfHeight() == Approx(0.01));
  CHECK(f.goal.fingerLength() == Approx(0.075));
}

TEST_CASE("a target's half width across the pads is its support: a capsule is its segment's plus the radius",
          "[goal]") {
  // Brute force over surface points: the largest projection on the closing axis.
  auto widest = [](const Shape& shape, const Vec3& axis) {
    double best = 0.0;
    const int n = 180;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j < n; ++j) {
        const double th = M_PI * i / n, ph = 2 * M_PI * j / n;
        const Vec3 dir(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
        Vec3 p;
        if (shape.type == ShapeType::Capsule) {
          p = shape.radius * dir + Vec3(0, 0, (dir.z() >= 0 ? 0.5 : -0.5) * shape.length);
        } else {  // cylinder: rim points at either end
          p = Vec3(shape.radius * std::cos(ph), shape.radius * std::sin(ph), (i < n / 2 ? 0.5 : -0.5) * shape.length);
        }
        best = std::max(best, p.dot(axis));
      }
    return best;
  };
  for (const Shape& shape : {Shape::capsule(0.02, 0.06), Shape::cylinder(0.02, 0.06)}) {
    auto scene = makeFreeScene();
    auto& t = scene->objects[static_cast<std::size_t>(scene->targetIndex())];
    t.shape = shape;
    const GoalRegion goal(scene, GoalConfig{}, 0.2);
    for (double tilt : {0.0, M_PI / 6, M_PI / 4, M_PI / 3, M_PI / 2}) {
      const Vec3 axis(std::sin(tilt), 0.0, std::cos(tilt));  // in the target's frame (identity pose)
      CHECK(goal.targetHalfWidth(Pose(), axis) == Approx(widest(shape, axis)).margin(2e-4));
    }
  }
  // The case that was too wide: a capsule at 45 deg, 0.0412 m (0.0495 before).
  auto scene = makeFreeScene();
  scene->objects[static_cast<std::size_t>(scene->targetIndex())].shape = Shape::capsule(0.02, 0.06);
  const GoalRegion goal(scene, GoalConfig{}, 0.2);
  CHECK(goal.targetHalfWidth(Pose(), Vec3(M_SQRT1_2, 0.0, M_SQRT1_2)) == Approx(0.02 + 0.03 * M_SQRT1_2));
}
