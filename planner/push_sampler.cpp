#include "planner/push_sampler.h"

#include <algorithm>
#include <cmath>

#include "planner/pose_sampler.h"

namespace kpmp {
namespace {
constexpr double kPi = 3.14159265358979323846;
// Below this horizontal offset (m) from the object's centre a region has no push direction of its
// own (e.g. one region wrapping a whole can): any horizontal direction is a push.
constexpr double kCentredRegion = 1e-3;
}  // namespace

PushPoseSampler::PushPoseSampler(const SceneDescription& scene, const ManipulationKnowledge& km,
                                 double padHalfHeight, double minDepth, double maxDepth)
    : minDepth_(minDepth), maxDepth_(maxDepth) {
  for (const auto& object : scene.objects) {
    if (object.role != BodyRole::Manipulatable || !km.inTargetRegion(object.name)) continue;
    const ObjectKnowledge* k = km.find(object.name);
    if (!k || k->regions.empty()) continue;
    std::vector<Face> faces;
    for (const auto& r : k->regions) {
      Face f;
      f.region.pose = object.pose * r.box.pose;
      f.region.halfExtents = r.box.halfExtents;
      // Regions are boxes in the object's frame, so "height" is the box axis nearest the vertical
      // at the object's initial pose (a lying can's region turns with it).
      const Mat3 axes = f.region.pose.rotation();
      int up = 0;
      for (int a = 1; a < 3; ++a)
        if (std::abs(axes(2, a)) > std::abs(axes(2, up))) up = a;
      f.region.halfExtents[up] = std::max(0.0, f.region.halfExtents[up] - padHalfHeight);
      f.objectCentre = object.pose.position;
      faces.push_back(f);
    }
    objects_.push_back(std::move(faces));
  }
  const Vec3 toTarget = km.targetRegion.pose.position - scene.robot.basePose.position;
  baseHeading_ = std::atan2(toTarget.y(), toTarget.x());
}

Pose PushPoseSampler::sample(Rng& rng) const {
  const auto& faces = objects_[static_cast<std::size_t>(rng.uniformInt(0, static_cast<int>(objects_.size()) - 1))];
  const Face& f = faces[static_cast<std::size_t>(rng.uniformInt(0, static_cast<int>(faces.size()) - 1))];
  // Draws in a fixed order (z, y, x: GCC's order when they were constructor arguments, kept so
  // recorded seeds reproduce); argument evaluation order is unspecified in C++.
  const double uz = rng.uniform(-1, 1);
  const double uy = rng.uniform(-1, 1);
  const double ux = rng.uniform(-1, 1);
  const Vec3 local(ux * f.region.halfExtents.x(), uy * f.region.halfExtents.y(), uz * f.region.halfExtents.z());
  const Vec3 contact = f.region.pose * local;
  Vec3 inward = f.objectCentre - f.region.pose.position;
  inward.z() = 0.0;
  if (inward.norm() < kCentredRegion) {
    const double a = rng.uniform(-kPi, kPi);
    inward = Vec3(std::cos(a), std::sin(a), 0.0);
  }
  const Vec3 p = contact + rng.uniform(minDepth_, maxDepth_) * inward.normalized();
  const double heading = baseHeading_ + rng.uniform(-0.5 * kPi, 0.5 * kPi);
  return Pose(p, RegionBiasedPoseSampler::preGraspOrientation(heading, rng.uniform01() < 0.5));
}

}  // namespace kpmp
