// Pose uncertainty regions U_E (paper Sec. 4.2): independent Gaussians on the planar pose
// (x, y, yaw) of each uncertain object, i.e. of each object K_m places in the target region.
// Objects rest on the table, so z, roll and pitch are treated as certain and never sampled.
// SampleState, displacedObjects and Eqs. 2-3 (mean and deviation of the valid trial outcomes) are
// here as pure functions over WorldStates.
#pragma once

#include <vector>

#include "core/body_table.h"
#include "core/types.h"
#include "core/world_state.h"
#include "planner/random.h"

namespace kpmp {

/// Mean and standard deviation of one object's planar pose: x, y (m), yaw (rad, world z).
struct PlanarGaussian {
  Vec3 mean = Vec3::Zero();   ///< (x, y, yaw)
  Vec3 sigma = Vec3::Zero();  ///< (sigma_x, sigma_y, sigma_yaw)
};

/// U_E: one PlanarGaussian per uncertain object, aligned with UncertaintyModel::bodies().
struct UncertaintyRegion {
  std::vector<PlanarGaussian> objects;
};

/// (x, y, yaw) of a pose. Yaw is the heading about world z of the body axis `headingAxis` (body
/// frame, unit), projected on the plane: well defined while that axis lies well away from the
/// vertical (see headingAxisOf).
Vec3 planarPose(const Pose& pose, const Vec3& headingAxis = Vec3::UnitX());

/// Sets a pose's x, y and yaw (of `headingAxis`), keeping z and its tilt: the orientation is
/// rotated about world z by the yaw difference.
void setPlanarPose(Pose& pose, const Vec3& xyYaw, const Vec3& headingAxis = Vec3::UnitX());

/// The body axis whose heading is an object's yaw, chosen at its resting pose: x, unless x points
/// within 45 deg of the vertical (a cylinder lying along x, a box on its x face), then y or z,
/// whichever lies flatter. Chosen once per object, so a toppling object's yaw keeps its meaning.
Vec3 headingAxisOf(const Pose& resting);

/// Wraps an angle to (-pi, pi].
double wrapAngle(double a);

/// Eq. 2 and Eq. 3 over samples (x, y, yaw): the mean (yaw: circular mean, atan2 of the mean
/// sine and cosine) and the population standard deviation (1/N, as in Eq. 3; yaw deviations are
/// wrapped around the mean). Empty input gives zeros.
PlanarGaussian meanAndDeviation(const std::vector<Vec3>& samples);

class UncertaintyModel {
 public:
  UncertaintyModel() = default;
  /// `uncertain` are the BodyIds of the uncertain objects (K_m's objects in the target region).
  /// `headingAxes[i]` is object i's headingAxisOf its resting pose; empty: x for every object.
  explicit UncertaintyModel(std::vector<BodyId> uncertain, std::vector<Vec3> headingAxes = {},
                            double displacementTolerance = 1e-4, double yawDisplacementTolerance = 1e-3);

  const std::vector<BodyId>& bodies() const { return bodies_; }
  /// Object i's heading axis (body frame): its yaw is that axis's heading.
  const Vec3& headingAxis(std::size_t i) const { return headingAxes_[i]; }
  /// Object i's (x, y, yaw) in `state`.
  Vec3 planarPoseOf(const WorldState& state, std::size_t i) const;

  /// U_E_init: each uncertain object's pose in `state` as mean, with the given sigmas.
  UncertaintyRegion initialRegion(const WorldState& state, double positionSigma,
                                  double yawSigma) const;

  /// SampleState (Alg. 2 line 3): `out` = `nominal` with each uncertain object's x, y, yaw drawn
  /// from the region (twists and every other body unchanged). `out` may not alias `nominal`.
  void sampleState(const WorldState& nominal, const UncertaintyRegion& region, Rng& rng,
                   WorldState& out) const;

  /// displacedObjects (Alg. 3 line 1), per object: whether object i moved (beyond the
  /// tolerances) between nearTrials[j] and newTrials[j] for any j.
  std::vector<bool> displaced(const std::vector<const WorldState*>& nearTrials,
                              const std::vector<const WorldState*>& newTrials) const;

  /// UpdateUncertaintyRegion (Alg. 3): for each uncertain object displaced in some valid trial,
  /// the mean and deviation (Eqs. 2-3) of its pose over the valid outcomes `newTrials`; objects
  /// that were not displaced keep their region from `prior` (they were not interacted with, and
  /// re-estimating them from n samples would only add noise). With fewer than 2 valid outcomes
  /// the prior is kept (a deviation from one sample would be 0). The deviation never drops below
  /// the prior's, component by component (a departure from Eq. 3, see uncertainty.cpp):
  /// displacement enlarges U (the paper's Fig. 2c), and the spread of the trials that survived
  /// underestimates the spread execution meets.
  UncertaintyRegion update(const std::vector<const WorldState*>& nearTrials,
                           const std::vector<const WorldState*>& newTrials,
                           const UncertaintyRegion& prior) const;

 private:
  std::vector<BodyId> bodies_;
  std::vector<Vec3> headingAxes_;  ///< per uncertain object, body frame
  double positionTol_ = 1e-4;
  double yawTol_ = 1e-3;
};

}  // namespace kpmp
