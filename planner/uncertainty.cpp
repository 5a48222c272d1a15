#include "planner/uncertainty.h"

#include "core/error.h"

#include <cmath>

namespace kpmp {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

Vec3 planarPose(const Pose& pose, const Vec3& headingAxis) {
  const Vec3 a = pose.orientation * headingAxis;
  return Vec3(pose.position.x(), pose.position.y(), std::atan2(a.y(), a.x()));
}

void setPlanarPose(Pose& pose, const Vec3& xyYaw, const Vec3& headingAxis) {
  const double current = planarPose(pose, headingAxis).z();
  pose.position.x() = xyYaw.x();
  pose.position.y() = xyYaw.y();
  const Quat dz(Eigen::AngleAxisd(wrapAngle(xyYaw.z() - current), Vec3::UnitZ()));
  pose.orientation = (dz * pose.orientation).normalized();
}

Vec3 headingAxisOf(const Pose& resting) {
  // The heading of a near-vertical axis is noise: a lying cylinder's x axis points down, and its
  // yaw spread came out near pi after a motion that never touched it.
  constexpr double kMinFlat = 0.70710678118654752;  // horizontal length of a unit axis 45 deg from vertical
  auto flat = [&](const Vec3& axis) { return (resting.orientation * axis).head<2>().norm(); };
  if (flat(Vec3::UnitX()) >= kMinFlat) return Vec3::UnitX();
  return flat(Vec3::UnitY()) >= flat(Vec3::UnitZ()) ? Vec3::UnitY() : Vec3::UnitZ();
}

UncertaintyModel::UncertaintyModel(std::vector<BodyId> uncertain, std::vector<Vec3> headingAxes,
                                   double displacementTolerance, double yawDisplacementTolerance)
    : bodies_(std::move(uncertain)),
      headingAxes_(std::move(headingAxes)),
      positionTol_(displacementTolerance),
      yawTol_(yawDisplacementTolerance) {
  if (headingAxes_.empty()) headingAxes_.assign(bodies_.size(), Vec3::UnitX());
  if (headingAxes_.size() != bodies_.size())
    throw Error("UncertaintyModel: " + std::to_string(headingAxes_.size()) + " heading axes for " +
                std::to_string(bodies_.size()) + " uncertain objects");
}

Vec3 UncertaintyModel::planarPoseOf(const WorldState& state, std::size_t i) const {
  return planarPose(state.bodies[static_cast<std::size_t>(bodies_[i])].pose, headingAxes_[i]);
}

PlanarGaussian meanAndDeviation(const std::vector<Vec3>& samples) {
  PlanarGaussian g;
  if (samples.empty()) return g;
  const double n = static_cast<double>(samples.size());
  double sx = 0, sy = 0, ss = 0, sc = 0;
  for (const Vec3& s : samples) {
    sx += s.x();
    sy += s.y();
    ss += std::sin(s.z());
    sc += std::cos(s.z());
  }
  g.mean = Vec3(sx / n, sy / n, std::atan2(ss / n, sc / n));
  double vx = 0, vy = 0, vz = 0;
  for (const Vec3& s : samples) {
    vx += (s.x() - g.mean.x()) * (s.x() - g.mean.x());
    vy += (s.y() - g.mean.y()) * (s.y() - g.mean.y());
    const double dz = wrapAngle(s.z() - g.mean.z());
    vz += dz * dz;
  }
  g.sigma = Vec3(std::sqrt(vx / n), std::sqrt(vy / n), std::sqrt(vz / n));
  return g;
}

UncertaintyRegion UncertaintyModel::initialRegion(const WorldState& state, double positionSigma,
                                                  double yawSigma) const {
  UncertaintyRegion region;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    PlanarGaussian g;
    g.mean = planarPoseOf(state, i);
    g.sigma = Vec3(positionSigma, positionSigma, yawSigma);
    region.objects.push_back(g);
  }
  return region;
}

void UncertaintyModel::sampleState(const WorldState& nominal, const UncertaintyRegion& region,
                                   Rng& rng, WorldState& out) const {
  out = nominal;
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    const PlanarGaussian& g = region.objects[i];
    // Fixed draw order (yaw, y, x: GCC's order when these were constructor arguments, kept so
    // recorded seeds reproduce); argument evaluation order is unspecified in C++.
    const double yaw = rng.gaussian(g.mean.z(), g.sigma.z());
    const double y = rng.gaussian(g.mean.y(), g.sigma.y());
    const double x = rng.gaussian(g.mean.x(), g.sigma.x());
    const Vec3 sample(x, y, yaw);
    setPlanarPose(out.bodies[static_cast<std::size_t>(bodies_[i])].pose, sample, headingAxes_[i]);
  }
}

std::vector<bool> UncertaintyModel::displaced(const std::vector<const WorldState*>& nearTrials,
                                              const std::vector<const WorldState*>& newTrials) const {
  std::vector<bool> moved(bodies_.size(), false);
  for (std::size_t j = 0; j < nearTrials.size() && j < newTrials.size(); ++j) {
    for (std::size_t i = 0; i < bodies_.size(); ++i) {
      const Vec3 a = planarPoseOf(*nearTrials[j], i);
      const Vec3 b = planarPoseOf(*newTrials[j], i);
      if ((a.head<2>() - b.head<2>()).norm() > positionTol_ ||
          std::abs(wrapAngle(a.z() - b.z())) > yawTol_)
        moved[i] = true;
    }
  }
  return moved;
}

UncertaintyRegion UncertaintyModel::update(const std::vector<const WorldState*>& nearTrials,
                                           const std::vector<const WorldState*>& newTrials,
                                           const UncertaintyRegion& prior) const {
  UncertaintyRegion next = prior;
  if (newTrials.size() < 2) return next;
  const std::vector<bool> moved = displaced(nearTrials, newTrials);
  std::vector<Vec3> samples(newTrials.size());
  for (std::size_t i = 0; i < bodies_.size(); ++i) {
    if (!moved[i]) continue;
    for (std::size_t j = 0; j < newTrials.size(); ++j) samples[j] = planarPoseOf(*newTrials[j], i);
    next.objects[i] = meanAndDeviation(samples);
    // A push does not make an object's pose better known: the spread of the surviving trials is
    // conditioned on survival and estimated from at most n samples, so on its own it shrinks
    // (overconfident regions, then plans that fail in execution). Displacement only enlarges
    // U (the paper's Fig. 2c).
    next.objects[i].sigma = next.objects[i].sigma.cwiseMax(prior.objects[i].sigma);
  }
  return next;
}

}  // namespace kpmp
