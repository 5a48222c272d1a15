// SampleRandomPose(K_m, B) (Alg. 4 line 5): the region-biased end-effector pose sampler.
// With probability B (the bias index) p_rand lies uniformly in the part of the target region box
// (world frame, from K_m) inside the workspace, with a pre-grasp orientation: approach axis (TCP z) horizontal at a heading
// uniform within +-90 deg of the direction from the robot base to the target, closing axis (TCP y)
// horizontal, either of the two finger orders. Otherwise p_rand is uniform in the workspace box
// (the table top footprint, from the top up to `workspaceHeight` above it) with a uniformly
// random orientation. Thread-safe: const; the caller owns the Rng.
#pragma once

#include "core/scene.h"
#include "planner/random.h"

namespace kpmp {

class RegionBiasedPoseSampler {
 public:
  RegionBiasedPoseSampler(const SceneDescription& scene, const Box& targetRegion, double bias,
                          double workspaceHeight = 0.5);

  /// Draws p_rand; `inTargetRegion` (optional) tells which branch was taken.
  Pose sample(Rng& rng, bool* inTargetRegion = nullptr) const;
  /// A pre-grasp orientation (see above) at a heading (rad, about world z); `flip` swaps fingers.
  static Quat preGraspOrientation(double heading, bool flip);
  static Quat uniformOrientation(Rng& rng);

  const Box& targetRegion() const { return region_; }
  const Box& workspace() const { return workspace_; }
  double bias() const { return bias_; }

 private:
  Box region_;
  Box workspace_;
  double bias_;
  double baseHeading_;
};

}  // namespace kpmp
