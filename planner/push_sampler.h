// Push-biased end-effector pose sampling: an extension of the paper's SampleRandomPose (Alg. 4
// line 5) that turns K_m's manipulation regions into pushes.
//
// Why: in clutter the TCP-pose metric lets the tree reach *over* a blocker long before it pushes
// the blocker away; in-region samples near the target then keep selecting those nodes, whose
// extensions cannot descend. A sample placed beyond a manipulation region of a movable object in
// the target region, along the direction into the object, makes the nearest node's steered
// control drive the gripper through that region, i.e. push the object where K_m allows it.
//
// A draw: an object of the target region with manipulation regions (uniformly), one of its
// regions (uniformly), a contact point uniform in that region box (object frame, mapped with the
// object's initial pose; its most vertical axis shrunk by the pads' half height, so the pads
// above and below the TCP stay within the region: pose uncertainty moves an object in x, y and
// yaw, never in height), a push direction from the region's centre towards the object's centre
// projected on the horizontal plane (uniform horizontal if the region is centred on the object;
// one direction per region, so a face pushes along its normal), and a push
// depth uniform in [minDepth, maxDepth] along it. The orientation is the pre-grasp one of
// RegionBiasedPoseSampler (approach and closing axes horizontal) at a heading within +-90 deg of
// the base-to-target direction, so the gripper pushes with its fingers or its side.
// Thread-safe: const; the caller owns the Rng.
#pragma once

#include <vector>

#include "core/scene.h"
#include "knowledge/manipulation_knowledge.h"
#include "planner/random.h"

namespace kpmp {

class PushPoseSampler {
 public:
  /// `padHalfHeight` (m, GoalRegion::fingerHalfHeight()): how far the finger pads reach above and
  /// below the TCP in a side grasp. Contact heights are drawn that far inside each region, so the
  /// pads, not just the TCP, touch the object where K_m allows it (a region lower than the pads
  /// keeps only its mid-height).
  PushPoseSampler(const SceneDescription& scene, const ManipulationKnowledge& km, double padHalfHeight,
                  double minDepth = 0.02, double maxDepth = 0.12);

  /// Whether any movable object of the target region has a manipulation region to push at.
  bool empty() const { return objects_.empty(); }
  /// Requires !empty().
  Pose sample(Rng& rng) const;

  struct Face {
    Box region;  ///< world frame (the object's initial pose applied)
    Vec3 objectCentre = Vec3::Zero();
  };
  /// One entry per pushable object, each with its regions.
  const std::vector<std::vector<Face>>& objects() const { return objects_; }

 private:
  std::vector<std::vector<Face>> objects_;
  double minDepth_, maxDepth_;
  double baseHeading_;
};

}  // namespace kpmp
