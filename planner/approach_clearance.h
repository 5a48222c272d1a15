// Approach clearance: whether an object arrangement leaves room for the hand at a pre-grasp pose.
//
// KRRT groups its nodes by object arrangement (KrrtSettings::arrangementBias). When the objects'
// start poses leave no room for the hand in R_goal (scenario2: a box stands where the gripper
// body must be), the tree has to push first, and only the arrangements after a push that cleared
// the way can lead to a solution; among hundreds of arrangements, most are a box nudged by a
// centimetre or two. This test tells the two apart from geometry alone: the hand (the links
// rigidly behind the TCP, GoalRegion::handBoxes) is placed at R_goal's centre pose for each
// heading of a side grasp within +-90 deg of the base-to-target direction, and at poses drawn
// back from it along the approach axis by up to the fingers' length (the fingers slide in over
// the target, so the hand must fit there too), and the arrangement is open if at one heading none of these overlaps an object
// other than the target (each uncertain object grown by kSigmas of its U_E position sigma), a
// fixed object or the table. The arm behind the hand is not checked: this is a heuristic that
// says where to search, never whether a state is valid.
// Thread-safe: const after construction.
#pragma once

#include <vector>

#include "core/run_config.h"
#include "core/scene.h"
#include "core/world_state.h"
#include "planner/goal_region.h"
#include "planner/uncertainty.h"

namespace kpmp {

class ApproachClearance {
 public:
  /// Uncertain objects are grown by this many sigma of position: an arrangement counts as open
  /// when the hand fits past the objects' typical error. At R_goal's k sigma (2) a push that
  /// widened an object's sigma to 2-3 cm closes every gap the scenes have.
  static constexpr double kSigmas = 1.0;
  static constexpr double kHeadingStep = 5.0 * 3.14159265358979323846 / 180.0;  ///< rad
  /// Poses checked along the approach: R_goal's centre and this many more, evenly spaced back
  /// from it over the fingers' length.
  static constexpr int kRetreatPoses = 2;

  /// `bodies`: the BodyTable of the worlds; `uncertain`: UncertaintyModel::bodies() (the order of
  /// a region's objects).
  ApproachClearance(const SceneDescription& scene, const BodyTable& bodies, const GoalRegion& goal,
                    std::vector<BodyId> uncertain);

  /// Whether the hand fits at some pre-grasp heading with the objects as in `state`, each
  /// uncertain one grown by kSigmas of its sigma in `region`, for R_goal at the target's pose
  /// in `state` with the target's uncertainty `targetSigma`.
  bool open(const WorldState& state, const UncertaintyRegion& region, const Vec3& targetSigma) const;
  /// The same with the fixed objects and the table alone: false means no push can ever make room
  /// (at R_goal's centre poses; a pose off the centre may still fit, so this is a warning).
  bool openPastFixed(const WorldState& state, const Vec3& targetSigma) const;

 private:
  const SceneDescription* scene_;
  const GoalRegion* goal_;
  std::vector<BodyId> objectBodies_;  ///< per scene object
  BodyId target_ = -1;
  std::vector<BodyId> uncertain_;

  bool fits(const WorldState& state, const UncertaintyRegion* region, const Vec3& targetSigma) const;
};

/// ApproachClearance::openPastFixed at `run`'s scene start, with the scene's target uncertainty:
/// false when fixed objects or the table fill every pre-grasp pose (`kpmp plan` notes it).
bool approachOpenPastFixed(const RunConfig& run);

}  // namespace kpmp
