#include <catch2/catch.hpp>

#include "planner/pose_sampler.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using namespace kpmp::test;

TEST_CASE("the region-biased sampler puts a fraction B of poses in the target region", "[sampler]") {
  auto scene = makeBlockedScene();
  const ManipulationKnowledge km = makeKnowledge(*scene);
  for (double bias : {0.0, 0.3, 0.75, 1.0}) {
    RegionBiasedPoseSampler sampler(*scene, km.targetRegion, bias);
    Rng rng(42);
    const int n = 20000;
    int branch = 0, inside = 0;
    for (int i = 0; i < n; ++i) {
      bool inRegion = false;
      const Pose p = sampler.sample(rng, &inRegion);
      branch += inRegion;
      inside += km.targetRegion.contains(p.position);
      REQUIRE(sampler.workspace().contains(p.position, 1e-9));  // never below the table top
      if (inRegion) {
        REQUIRE(km.targetRegion.contains(p.position, 1e-9));
        // Pre-grasp orientation: approach and closing axes horizontal.
        const Mat3 r = p.rotation();
        REQUIRE(std::abs(r.col(2).z()) < 1e-9);
        REQUIRE(std::abs(r.col(1).z()) < 1e-9);
      }
    }
    INFO("bias " << bias);
    CHECK(static_cast<double>(branch) / n == Approx(bias).margin(0.015));
    // Uniform workspace samples also land in the region, in proportion to its volume.
    // The region (0.36 x 0.36 x 0.3 around the target centre at z 0.475) reaches 0.225 m above
    // the table top (z 0.40); the workspace is 1.0 x 1.2 x 0.5.
    const double regionFraction = 0.36 * 0.36 * 0.225 / (1.0 * 1.2 * 0.5);
    CHECK(static_cast<double>(inside) / n == Approx(bias + (1 - bias) * regionFraction).margin(0.015));
  }
}

TEST_CASE("the sampler is a pure function of its seed", "[sampler]") {
  auto scene = makeBlockedScene();
  const ManipulationKnowledge km = makeKnowledge(*scene);
  RegionBiasedPoseSampler sampler(*scene, km.targetRegion, 0.3);
  Rng a(5), b(5);
  for (int i = 0; i < 100; ++i) {
    const Pose pa = sampler.sample(a), pb = sampler.sample(b);
    REQUIRE(pa.position == pb.position);
    REQUIRE(pa.orientation.coeffs() == pb.orientation.coeffs());
  }
}
