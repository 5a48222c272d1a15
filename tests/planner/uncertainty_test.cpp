#include <catch2/catch.hpp>

#include <cmath>

#include "planner/uncertainty.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using namespace kpmp::test;

TEST_CASE("Eqs. 2-3: mean and population deviation of known samples", "[uncertainty]") {
  const std::vector<Vec3> samples{{0.0, 0.0, 0.1}, {2.0, 0.0, -0.1}, {1.0, 3.0, 0.0}};
  const PlanarGaussian g = meanAndDeviation(samples);
  CHECK(g.mean.x() == Approx(1.0));
  CHECK(g.mean.y() == Approx(1.0));
  CHECK(g.mean.z() == Approx(0.0).margin(1e-12));
  CHECK(g.sigma.x() == Approx(std::sqrt(2.0 / 3.0)));
  CHECK(g.sigma.y() == Approx(std::sqrt(2.0)));
  CHECK(g.sigma.z() == Approx(std::sqrt(0.02 / 3.0)));
}

TEST_CASE("yaw statistics are circular across +-pi", "[uncertainty]") {
  const PlanarGaussian g = meanAndDeviation({{0, 0, 3.1}, {0, 0, -3.1}});
  CHECK(std::abs(g.mean.z()) == Approx(M_PI).margin(1e-9));
  const double gap = 2 * M_PI - 6.2;  // the two yaws are this far apart
  CHECK(g.sigma.z() == Approx(gap / 2));
}

TEST_CASE("planar pose set/get keeps z and tilt", "[uncertainty]") {
  Pose p(Vec3(1, 2, 3), Quat(Eigen::AngleAxisd(0.3, Vec3::UnitZ())));
  setPlanarPose(p, Vec3(0.5, -0.5, -1.0));
  const Vec3 xyYaw = planarPose(p);
  CHECK(xyYaw.x() == 0.5);
  CHECK(xyYaw.y() == -0.5);
  CHECK(xyYaw.z() == Approx(-1.0));
  CHECK(p.position.z() == 3);
  CHECK((p.orientation * Vec3::UnitZ() - Vec3::UnitZ()).norm() < 1e-12);
}

TEST_CASE("the yaw of an object lying along its x axis follows its turn about the vertical, not the noise of its pitch",
          "[uncertainty]") {
  // A cylinder on its side (rpy 0, pi/2, 0): body x points straight down, so its heading is noise.
  for (const double pitch : {M_PI / 2, -M_PI / 2, M_PI / 2 - 1e-4}) {
    INFO("pitch " << pitch);
    const Pose lying(Vec3(0.6, 0.0, 0.425), Quat(Eigen::AngleAxisd(pitch, Vec3::UnitY())));
    const Vec3 axis = headingAxisOf(lying);
    CHECK(axis == Vec3::UnitY());
    const double yaw0 = planarPose(lying, axis).z();
    for (const double turn : {0.02, -0.3, 1.0}) {
      const Pose turned(lying.position, Quat(Eigen::AngleAxisd(turn, Vec3::UnitZ())) * lying.orientation);
      CHECK(std::remainder(planarPose(turned, axis).z() - yaw0, 2 * M_PI) == Approx(turn).margin(1e-9));
    }
    // A milliradian wobble about its own axis, as a physics step leaves it, stays a milliradian.
    const Pose wobbled(lying.position, lying.orientation * Quat(Eigen::AngleAxisd(1e-3, Vec3::UnitX())));
    CHECK(std::abs(std::remainder(planarPose(wobbled, axis).z() - yaw0, 2 * M_PI)) < 2e-3);
    // setPlanarPose turns it about the vertical to the yaw asked for, keeping it lying.
    Pose set = lying;
    setPlanarPose(set, Vec3(0.5, 0.1, yaw0 + 0.4), axis);
    CHECK(planarPose(set, axis).z() == Approx(yaw0 + 0.4).margin(1e-9));
    CHECK((set.orientation * Vec3::UnitX()).z() == Approx((lying.orientation * Vec3::UnitX()).z()).margin(1e-12));
  }
  // On its y face the heading is x's; upright, x's too (the yaw every upright scene had).
  CHECK(headingAxisOf(Pose(Vec3::Zero(), Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitX()))))  == Vec3::UnitX());
  const Pose upright(Vec3::Zero(), Quat(Eigen::AngleAxisd(0.7, Vec3::UnitZ())));
  CHECK(headingAxisOf(upright) == Vec3::UnitX());
  CHECK(planarPose(upright).z() == Approx(0.7).margin(1e-12));
}

TEST_CASE("a lying object's yaw spread stays its sigma when nothing touches it", "[uncertainty]") {
  // An uncertain cylinder lying along x: draws, then an update over draws that did not move.
  WorldState s0;
  s0.bodies.resize(1);
  s0.bodies[0].pose = Pose(Vec3(0.6, 0.0, 0.425), Quat(Eigen::AngleAxisd(M_PI / 2, Vec3::UnitY())));
  const UncertaintyModel model({0}, {headingAxisOf(s0.bodies[0].pose)});
  const UncertaintyRegion region = model.initialRegion(s0, 0.01, 0.02);
  Rng rng(3);
  std::vector<WorldState> draws(400);
  std::vector<Vec3> samples;
  for (auto& d : draws) {
    model.sampleState(s0, region, rng, d);
    samples.push_back(model.planarPoseOf(d, 0));
    // Still lying: its axis stays horizontal, only its heading was drawn.
    REQUIRE(std::abs((d.bodies[0].pose.orientation * Vec3::UnitX()).z()) == Approx(1.0).margin(1e-9));
  }
  const PlanarGaussian g = meanAndDeviation(samples);
  CHECK(g.sigma.z() == Approx(0.02).epsilon(0.1));
}

TEST_CASE("SampleState draws uncertain objects from their Gaussians and nothing else", "[uncertainty]") {
  auto scene = makeBlockedScene();
  BodyTable bodies(*scene);
  const WorldState s0 = initialState(*scene, bodies);
  const BodyId blocker = bodies.find("blocker"), wall = bodies.find("wall");
  UncertaintyModel model({blocker});
  const UncertaintyRegion region = model.initialRegion(s0, 0.01, 0.05);
  Rng rng(7);
  std::vector<Vec3> samples;
  WorldState out;
  for (int i = 0; i < 4000; ++i) {
    model.sampleState(s0, region, rng, out);
    samples.push_back(planarPose(out.bodies[static_cast<std::size_t>(blocker)].pose));
    REQUIRE(out.bodies[static_cast<std::size_t>(wall)].pose.position == s0.bodies[static_cast<std::size_t>(wall)].pose.position);
    REQUIRE(out.bodies[static_cast<std::size_t>(blocker)].pose.position.z() ==
            s0.bodies[static_cast<std::size_t>(blocker)].pose.position.z());
  }
  const PlanarGaussian g = meanAndDeviation(samples);
  CHECK(g.mean.x() == Approx(0.57).margin(0.001));
  CHECK(g.mean.y() == Approx(0.0).margin(0.001));
  CHECK(g.sigma.x() == Approx(0.01).epsilon(0.05));
  CHECK(g.sigma.y() == Approx(0.01).epsilon(0.05));
  CHECK(g.sigma.z() == Approx(0.05).epsilon(0.05));
}

TEST_CASE("Alg. 3 updates only displaced objects, from the valid outcomes, never below the prior spread", "[uncertainty]") {
  auto scene = makeBlockedScene();
  BodyTable bodies(*scene);
  const WorldState s0 = initialState(*scene, bodies);
  const BodyId blocker = bodies.find("blocker"), target = bodies.target();
  UncertaintyModel model({target, blocker});
  const UncertaintyRegion prior = model.initialRegion(s0, 0.01, 0.05);

  // Three trials: the blocker is pushed to y = -0.05, -0.07, -0.09; the target stays.
  std::vector<WorldState> nears(3, s0), news(3, s0);
  const double ys[3] = {-0.05, -0.07, -0.09};
  for (int j = 0; j < 3; ++j) news[j].bodies[static_cast<std::size_t>(blocker)].pose.position.y() = ys[j];
  std::vector<const WorldState*> np, wp;
  for (int j = 0; j < 3; ++j) {
    np.push_back(&nears[j]);
    wp.push_back(&news[j]);
  }
  const auto moved = model.displaced(np, wp);
  CHECK_FALSE(moved[0]);
  CHECK(moved[1]);
  const UncertaintyRegion next = model.update(np, wp, prior);
  CHECK(next.objects[0].mean == prior.objects[0].mean);
  CHECK(next.objects[0].sigma == prior.objects[0].sigma);
  CHECK(next.objects[1].mean.y() == Approx(-0.07));
  CHECK(next.objects[1].sigma.y() == Approx(std::sqrt((0.0004 + 0.0 + 0.0004) / 3)));
  // Eq. 3 gives 0 along x (all outcomes share x); a push never makes a pose better known.
  CHECK(next.objects[1].sigma.x() == Approx(prior.objects[1].sigma.x()));
  CHECK(next.objects[1].sigma.z() == Approx(prior.objects[1].sigma.z()));

  // One valid outcome is not enough for a deviation: the prior is kept.
  const UncertaintyRegion one = model.update({np[0]}, {wp[0]}, prior);
  CHECK(one.objects[1].sigma == prior.objects[1].sigma);
}
