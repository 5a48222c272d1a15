#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "planner/push_sampler.h"
#include "tests/support/scenes.h"

using namespace kpmp;
using namespace kpmp::test;

namespace {
// Whether p is a push through face f: stepping back along the face's inward direction by a depth
// in [minDepth, maxDepth] lands inside the face's region.
bool isPushThrough(const PushPoseSampler::Face& f, const Vec3& p, double minDepth, double maxDepth) {
  Vec3 inward = f.objectCentre - f.region.pose.position;
  inward.z() = 0.0;
  inward.normalize();
  for (int i = 0; i <= 200; ++i) {
    const double d = minDepth + (maxDepth - minDepth) * i / 200.0;
    if (f.region.contains(p - d * inward, 1e-3)) return true;
  }
  return false;
}

// The blocked scene's knowledge with the wrapping region replaced by one face on the object's -x
// side (towards the robot), 6 cm high.
ManipulationKnowledge minusXFace(const SceneDescription& scene) {
  ManipulationKnowledge km = makeKnowledge(scene);
  for (auto& o : km.objects) {
    if (o.regions.empty()) continue;
    ManipulationRegion face;
    face.box.pose = Pose(Vec3(-0.04, 0.0, 0.0), Quat::Identity());
    face.box.halfExtents = Vec3(0.005, 0.04, 0.03);
    face.rule = "test_minus_x_face";
    o.regions.assign(1, face);
  }
  return km;
}
}  // namespace

TEST_CASE("push samples lie beyond a manipulation region, pushing into its object", "[sampler]") {
  auto scene = makeBlockedScene();
  const ManipulationKnowledge km = makeKnowledge(*scene);
  const PushPoseSampler sampler(*scene, km, 0.0, 0.02, 0.12);
  REQUIRE_FALSE(sampler.empty());
  // The blocked scene's only movable object, one region wrapping its sides: its centre is offset
  // only in z, so every horizontal direction counts as inward; test the depth along the offset
  // from the object's centre instead.
  REQUIRE(sampler.objects().size() == 1);
  const auto& f = sampler.objects().front().front();
  Rng rng(7);
  for (int i = 0; i < 2000; ++i) {
    const Pose p = sampler.sample(rng);
    const Mat3 r = p.rotation();
    REQUIRE(std::abs(r.col(2).z()) < 1e-9);  // approach axis horizontal
    REQUIRE(std::abs(r.col(1).z()) < 1e-9);  // closing axis horizontal
    // Height: that of a contact point in the region.
    const double z = p.position.z() - f.region.pose.position.z();
    REQUIRE(std::abs(z) <= f.region.halfExtents.z() + 1e-9);
    // Horizontal distance from the region box: at most the push depth plus its diagonal.
    const Vec3 d = p.position - f.region.pose.position;
    REQUIRE(d.head<2>().norm() <= f.region.halfExtents.head<2>().norm() + 0.12 + 1e-9);
  }
}

TEST_CASE("push samples go through the face they were drawn on", "[sampler]") {
  auto scene = makeBlockedScene();
  const ManipulationKnowledge km = minusXFace(*scene);
  const PushPoseSampler sampler(*scene, km, 0.0, 0.02, 0.12);
  REQUIRE(sampler.objects().size() == 1);
  const auto& f = sampler.objects().front().front();
  Rng rng(11);
  int beyondFace = 0;
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const Pose p = sampler.sample(rng);
    REQUIRE(isPushThrough(f, p.position, 0.02, 0.12));
    // The push goes along +x (into the object, away from the robot).
    beyondFace += p.position.x() > f.region.pose.position.x() + 0.015 - 1e-9;
  }
  CHECK(beyondFace == n);
}

TEST_CASE("push contact heights keep the pads above and below the TCP inside the region", "[sampler]") {
  auto scene = makeBlockedScene();
  const ManipulationKnowledge km = minusXFace(*scene);
  const double pad = 0.01;
  const PushPoseSampler sampler(*scene, km, pad, 0.02, 0.12);
  const auto& f = sampler.objects().front().front();
  const double centre = f.region.pose.position.z();
  Rng rng(5);
  double highest = 0.0;
  for (int i = 0; i < 2000; ++i) {
    const double dz = std::abs(sampler.sample(rng).position.z() - centre);
    REQUIRE(dz <= 0.03 - pad + 1e-9);
    highest = std::max(highest, dz);
  }
  CHECK(highest > 0.03 - pad - 0.002);  // the shrunk range is used, not collapsed
  // A region lower than the pads keeps only its mid-height.
  const PushPoseSampler low(*scene, km, 0.05, 0.02, 0.12);
  for (int i = 0; i < 100; ++i) REQUIRE(low.sample(rng).position.z() == Approx(centre).margin(1e-12));
}

TEST_CASE("the push sampler has nothing to push without movable objects in the target region",
          "[sampler]") {
  auto scene = makeBlockedScene();
  ManipulationKnowledge km = makeKnowledge(*scene);
  for (auto& o : km.objects) o.regions.clear();
  CHECK(PushPoseSampler(*scene, km, 0.0).empty());
  km = makeKnowledge(*scene);
  km.objectsInTargetRegion.clear();
  CHECK(PushPoseSampler(*scene, km, 0.0).empty());
}

TEST_CASE("push samples are a pure function of the seed", "[sampler]") {
  auto scene = makeBlockedScene();
  const ManipulationKnowledge km = makeKnowledge(*scene);
  const PushPoseSampler sampler(*scene, km, 0.01);
  Rng a(3), b(3);
  for (int i = 0; i < 100; ++i) {
    const Pose pa = sampler.sample(a), pb = sampler.sample(b);
    REQUIRE(pa.position == pb.position);
    REQUIRE(pa.orientation.coeffs() == pb.orientation.coeffs());
  }
}
