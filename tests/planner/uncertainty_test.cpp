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
