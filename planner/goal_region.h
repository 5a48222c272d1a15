// R_goal (paper Alg. 4 line 2): pre-grasp TCP poses around the target. A TCP pose is in R_goal
// when (all tolerances from the run file's goal block):
//  - the gripper is open: the fingers are held at the scene's gripper_opening (within 5 mm);
//  - the closing axis (TCP y) is horizontal and the approach axis (TCP z) is horizontal, i.e. a
//    side grasp, each within orientation_tolerance (rad) of the horizontal plane;
//  - the TCP is within position_tolerance (m) of the target's grasp centre (its pose origin,
//    the centre of the shape, which for an upright cylinder lies on its axis at mid height);
//  - the target's k-sigma uncertainty (k = uncertainty_sigmas) fits the aperture: along the
//    closing axis, |offset| + half width of the target + k * sigma_xy (+ the half-width change
//    of a non-round target over +-k * sigma_yaw) <= opening / 2, where the opening is the gap
//    between the finger pads (the URDF's convention: gripper_opening = 2 * finger joint value);
//  - the k-sigma target is deep enough between the pads: along the approach axis the target
//    centre lies at most position_tolerance - k * sigma_xy ahead of the TCP (the fingertips), so
//    a target displaced by k sigma away from the palm is still graspable() (towards the palm it
//    is as long as the pads are longer than position_tolerance + k sigma, as the shipped ones are).
// Thread-safe: const after construction.
#pragma once

#include "core/error.h"
#include "core/run_config.h"
#include "core/scene.h"
#include "core/world_state.h"
#include "planner/uncertainty.h"

namespace kpmp {

/// The paper's weighted end-effector pose distance: |p_a - p_b| + w * angle(q_a, q_b), a metric
/// on SE(3) (m + w * rad).
double poseDistance(const Pose& a, const Pose& b, double rotationWeight);
/// Rotation angle (rad, [0, pi]) between two orientations.
double rotationAngle(const Quat& a, const Quat& b);

class GoalRegion {
 public:
  GoalRegion(SceneHandle scene, const GoalConfig& config, double rotationWeight);

  struct Evaluation {
    bool satisfied = false;
    double distance = 0.0;  ///< m + w * rad of violation: 0 inside the region
  };

  /// `tcp`: TCP pose; `target`: the target pose; `targetSigma`: the target's (sigma_xy, sigma_yaw)
  /// (the larger of sigma_x and sigma_y is used); `fingers`: finger joint values of the state.
  Evaluation evaluate(const Pose& tcp, const Pose& target, const Vec3& targetSigma,
                      const std::vector<double>& fingers) const;
  bool contains(const Pose& tcp, const Pose& target, const Vec3& targetSigma,
                const std::vector<double>& fingers) const {
    return evaluate(tcp, target, targetSigma, fingers).satisfied;
  }

  /// Execution's success test, for the TRUE target pose after an open-loop replay: could the
  /// gripper close on the target from this TCP pose? Fingers open, axes horizontal as in R_goal,
  /// the target fits between the pads along the closing axis, its centre lies between the
  /// fingertips' plane (+ position_tolerance) and the palm end of the pads (finger length) along
  /// the approach axis, and the pads lie within its height (the TCP at most its half height less
  /// the pads' half height from its centre, or position_tolerance for a target lower than the
  /// pads), not merely overlapping it: a grasp on an edge slips. R_goal itself is stricter (centred
  /// within position_tolerance, k-sigma margin) because the planner cannot see the true pose.
  bool graspable(const Pose& tcp, const Pose& target, const std::vector<double>& fingers) const;

  /// The TCP pose R_goal holds with the most margin for a side grasp of orientation
  /// `orientation`: on the approach axis through the target centre, midway between the depth
  /// limits (k sigma - position_tolerance past the centre, and position_tolerance), i.e.
  /// k sigma_xy / 2 past the centre. Steering at the centre itself would aim at the depth limit
  /// once k sigma reaches the tolerance, and a k sigma above it puts the centre outside R_goal.
  Pose centre(const Pose& target, const Quat& orientation, const Vec3& targetSigma) const;

  /// Downward pitch (rad) of the approach axis that R_goal-steered controls aim at, 0 for most
  /// targets. A level side grasp puts the TCP at the target's centre height, and the hand (the
  /// links rigidly behind the TCP: flange, gripper body, pads) reaches below it by its own
  /// half height: for a target whose centre is low above the table (a cylinder lying on its
  /// side) the level pose has the flange in the table, so steering at it can never succeed.
  /// Pitching the approach down lifts what lies behind the fingertips; this is the smallest
  /// pitch (0.01 rad steps, at most 0.8 x orientation_tolerance, so the pose stays in R_goal)
  /// that keeps the hand kHandClearance above the table top at the target's initial pose.
  double approachPitch() const { return approachPitch_; }
  /// `level` (a side-grasp orientation: approach and closing axes horizontal) with its approach
  /// axis pitched down by `angle` about the closing axis.
  static Quat pitchedDown(const Quat& level, double angle);
  /// m, clearance between the hand and the table top approachPitch() keeps.
  static constexpr double kHandClearance = 0.01;

  /// Whether R_goal can contain any pose for this target pose and uncertainty: a side grasp
  /// centred on the target satisfies it. False means the k-sigma target cannot fit the opening.
  bool feasible(const Pose& target, const Vec3& targetSigma) const;

  /// Whether the target at `target` looks different from different headings: false for a sphere
  /// and for a cylinder or capsule standing upright (axis within 1 mrad of vertical), whose
  /// R_goal membership does not depend on the approach heading.
  bool headingMatters(const Pose& target) const;
  /// Half width (m) of the target along a world direction `axis` (unit) at the target's pose.
  double targetHalfWidth(const Pose& target, const Vec3& axis) const;
  /// The largest half width along `axis` over the target turned about the vertical by any angle
  /// in [-yawSpread, yawSpread] (exact for boxes; 64 angles for the round shapes, whose width
  /// does not change with yaw when they stand upright).
  double widestHalfWidth(const Pose& target, const Vec3& axis, double yawSpread) const;
  /// The smallest, over the headings feasible() tries, of widestHalfWidth across the pads with the
  /// target turned by up to k sigma_yaw: the half width R_goal's aperture condition judges.
  double narrowestTurnedHalfWidth(const Pose& target, const Vec3& targetSigma) const;
  /// m: how far the TCP may stray across the pads and keep a k-sigma displaced target between
  /// them (half the opening, less narrowestTurnedHalfWidth and k sigma); negative: R_goal empty.
  double lateralRoom(const Pose& target, const Vec3& targetSigma) const;
  /// Below this lateralRoom (m) `kpmp check` and `kpmp plan` say R_goal is hard to hit (the
  /// shipped real_robot scene plans in its 1 mm; a sphere in none came within 0.2 mm in 60 s).
  static constexpr double kNarrowRoom = 0.0005;
  /// Bounding boxes (TCP frame) of the hand's collision shapes: every link in the subtree below
  /// the arm joint nearest the TCP, which moves rigidly with it (the fingers at the held opening).
  const std::vector<Box>& handBoxes() const { return handBoxes_; }
  /// m, the finger pads' extent along the approach axis (TCP z).
  double fingerLength() const { return fingerLength_; }
  /// m, how far the finger pads reach from the TCP along its x axis, which a side grasp holds
  /// vertical: the pads' half height above and below the TCP.
  double fingerHalfHeight() const { return fingerHalfHeight_; }
  double opening() const { return opening_; }
  double heldFingerPosition() const { return heldFinger_; }
  const GoalConfig& config() const { return config_; }

 private:
  SceneHandle scene_;
  GoalConfig config_;
  double rotationWeight_;
  Shape targetShape_;
  double opening_ = 0.0;
  double heldFinger_ = 0.0;
  double fingerLength_ = 0.0;      ///< m, pad extent along the approach axis (TCP z)
  double fingerHalfHeight_ = 0.0;  ///< m, see fingerHalfHeight()
  double approachPitch_ = 0.0;     ///< rad, see approachPitch()
  std::vector<Box> handBoxes_;
};

/// Why R_goal is empty for `target` at its pose with uncertainty `targetSigma` under `run`'s goal
/// block and scene, each problem naming the key to change (the scene's robot.gripper_opening when
/// the bare target does not fit the opening, else the run's goal.uncertainty_sigmas) with its
/// file and line; empty when R_goal holds a pose. `kpmp plan` stops on these, `kpmp check`
/// reports them first.
std::vector<Diagnostic> goalRegionProblems(const RunConfig& run, const GoalRegion& goal, const Pose& target,
                                           const Vec3& targetSigma);
/// The same at the scene's initial target pose and the scene's pose uncertainty (the target lies
/// in its own target region, so K_m gives it that uncertainty).
std::vector<Diagnostic> goalRegionProblems(const RunConfig& run);

/// A note when R_goal, at the scene's initial target pose and uncertainty, leaves the TCP less
/// than GoalRegion::kNarrowRoom across the pads (a 3 cm sphere with 2 sigma of 1 cm in a 10 cm
/// opening leaves none: the tree came within 0.2 mm and never in); empty otherwise.
std::string narrowGoalNote(const RunConfig& run);

}  // namespace kpmp
