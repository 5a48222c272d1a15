#include "planner/pose_sampler.h"

#include <cmath>

namespace kpmp {
namespace {
constexpr double kPi = 3.14159265358979323846;

Vec3 uniformInBox(const Box& box, Rng& rng) {
  // Draws in a fixed order (z, y, x: GCC's order when they were constructor arguments, kept so
  // recorded seeds reproduce); argument evaluation order is unspecified in C++.
  const double uz = rng.uniform(-1, 1);
  const double uy = rng.uniform(-1, 1);
  const double ux = rng.uniform(-1, 1);
  const Vec3 local(ux * box.halfExtents.x(), uy * box.halfExtents.y(), uz * box.halfExtents.z());
  return box.pose * local;
}
}  // namespace

RegionBiasedPoseSampler::RegionBiasedPoseSampler(const SceneDescription& scene, const Box& targetRegion,
                                                 double bias, double workspaceHeight)
    : region_(targetRegion), bias_(bias) {
  const auto& table = scene.table;
  workspace_.pose = Pose(Vec3(table.pose.position.x(), table.pose.position.y(),
                              table.topHeight() + 0.5 * workspaceHeight),
                         table.pose.orientation);
  workspace_.halfExtents = Vec3(0.5 * table.size.x(), 0.5 * table.size.y(), 0.5 * workspaceHeight);
  const Vec3 toTarget = targetRegion.pose.position - scene.robot.basePose.position;
  baseHeading_ = std::atan2(toTarget.y(), toTarget.x());
}

Quat RegionBiasedPoseSampler::preGraspOrientation(double heading, bool flip) {
  // Columns: x = y cross z; y = horizontal closing axis; z = horizontal approach axis.
  const Vec3 z(std::cos(heading), std::sin(heading), 0.0);
  Vec3 y(-std::sin(heading), std::cos(heading), 0.0);
  if (flip) y = -y;
  Mat3 r;
  r.col(0) = y.cross(z);
  r.col(1) = y;
  r.col(2) = z;
  return Quat(r).normalized();
}

Quat RegionBiasedPoseSampler::uniformOrientation(Rng& rng) {
  // Shoemake's method: uniform on SO(3).
  const double u1 = rng.uniform01(), u2 = rng.uniform01(), u3 = rng.uniform01();
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return Quat(a * std::sin(2 * kPi * u2), a * std::cos(2 * kPi * u2), b * std::sin(2 * kPi * u3),
              b * std::cos(2 * kPi * u3))
      .normalized();
}

Pose RegionBiasedPoseSampler::sample(Rng& rng, bool* inTargetRegion) const {
  const bool inRegion = rng.uniform01() < bias_;
  if (inTargetRegion) *inTargetRegion = inRegion;
  if (inRegion) {
    // Uniform over the part of the region inside the workspace (a TCP below the table top is
    // unreachable); rejection keeps it uniform and needs few tries for any sensible region.
    Vec3 p = uniformInBox(region_, rng);
    for (int tries = 0; tries < 64 && !workspace_.contains(p); ++tries) p = uniformInBox(region_, rng);
    const double heading = baseHeading_ + rng.uniform(-0.5 * kPi, 0.5 * kPi);
    const bool flip = rng.uniform01() < 0.5;
    return Pose(p, preGraspOrientation(heading, flip));
  }
  const Vec3 p = uniformInBox(workspace_, rng);
  return Pose(p, uniformOrientation(rng));
}

}  // namespace kpmp
