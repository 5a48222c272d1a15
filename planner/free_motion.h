// Free motions: edges whose confidence trials can only differ from the nominal propagation in
// the uncertain objects' start poses (Alg. 2 with the robot far from every uncertain object).
//
// A confidence trial re-propagates the nominal control from a state in which only the uncertain
// objects' planar poses are redrawn. If, in the nominal propagation, the robot never touches a
// movable object and stays clear of every uncertain object by more than kClearanceSigmas of its
// sigma (plus a margin), and the movable objects are at rest, then in every trial the robot moves
// exactly as in the nominal propagation and touches nothing that differs: a trial can only fail
// because of its sampled start (an object drawn onto the target, or onto the table's edge), which
// shows within its first few steps. KRRT then simulates only those steps of each trial (the same
// streams, so the same c and U_E_new) instead of the whole control, and runs a trial on to the
// end when an object is still moving after them (a draw overlapping a neighbour is pushed clear
// over many steps, and may be displaced or hit the target doing so).
// Most edges of a tree are such motions (the arm moving above or beside the clutter), and their
// trials were most of a planning run's physics steps.
#pragma once

#include <vector>

#include "core/body_table.h"
#include "core/physics_world.h"
#include "core/scene.h"
#include "core/world_state.h"
#include "planner/uncertainty.h"

namespace kpmp {

class FreeMotionProbe {
 public:
  /// Trial steps that settle whether a sampled start is valid when the robot moves freely.
  static constexpr int kSettleSteps = 5;
  /// Uncertain objects are bounded by a capsule around their U_E mean grown by this many sigma
  /// (a 2-D Gaussian draw lies beyond 4 sigma with probability exp(-8) = 3e-4).
  static constexpr double kClearanceSigmas = 4.0;
  static constexpr double kClearanceMargin = 0.01;  ///< m, beyond the sigmas (contact margins)
  /// Objects slower than these are at rest (m/s, rad/s): settling jitter, not motion.
  static constexpr double kRestSpeed = 0.005;
  static constexpr double kRestAngularSpeed = 0.05;

  FreeMotionProbe() = default;
  /// The uncertain objects are `uncertainty`'s, their yaw that of its heading axes.
  FreeMotionProbe(const SceneDescription& scene, const BodyTable& bodies, const UncertaintyModel& uncertainty);

  /// Whether trials from `state` (with uncertainty `region`) may be settled in kSettleSteps:
  /// every movable object at rest, and no uncertain object's grown bound over the table's edge.
  bool settled(const WorldState& state, const UncertaintyRegion& region) const;
  /// A trial may stop after the settling steps unless an object could still move this far (m,
  /// rad) in the rest of the control: a draw overlapping a neighbour is pushed clear over many
  /// steps (cm/s). Slower drift is the engine's resting jitter; it is what the trials simulated
  /// to the end could differ in (Alg. 3's displacement tolerance is 0.1 mm), not c.
  static constexpr double kDrift = 0.001;
  static constexpr double kYawDrift = 0.01;
  /// Whether a trial that reached `state` may stop there although its control would run
  /// `seconds` longer: no movable object moves kDrift (kYawDrift) in that time at its speed.
  bool atRest(const WorldState& state, double seconds) const;
  /// Whether, in `state` with its `contacts`, the robot touches no movable object and every
  /// robot collision shape is clear of every uncertain object's grown bound (at its U_E mean).
  bool clear(const WorldState& state, const std::vector<Contact>& contacts, const UncertaintyRegion& region) const;

  /// A capsule (the points within `radius` of the segment centre +- halfAxis) holding a shape.
  struct Capsule {
    Vec3 centre = Vec3::Zero();
    Vec3 halfAxis = Vec3::Zero();
    double radius = 0.0;
  };
  /// The capsule holding `shape` placed at `pose` (cylinders and capsules along their axis,
  /// boxes along their longest edge).
  static Capsule bound(const Shape& shape, const Pose& pose);
  /// Distance between two capsules' surfaces (negative when they overlap).
  static double distance(const Capsule& a, const Capsule& b);

 private:
  struct RobotShape {
    BodyId body = -1;
    Shape shape;
    Pose origin;  ///< in the link frame
  };
  std::vector<RobotShape> robot_;      ///< one per robot collision shape
  std::vector<BodyId> uncertain_;      ///< UncertaintyModel::bodies() order
  std::vector<Vec3> headingAxes_;      ///< UncertaintyModel::headingAxis() of each
  std::vector<Shape> objectShape_;     ///< of each uncertain object
  std::vector<BodyId> movable_;        ///< Manipulatable and Target bodies
  std::vector<char> isMovable_;        ///< by BodyId
  std::vector<char> isRobot_;          ///< by BodyId
  Pose table_;
  Vec3 tableHalf_ = Vec3::Zero();

  /// Uncertain object i's capsule at its U_E mean, grown by its sigmas and the margin.
  Capsule grownObject(std::size_t i, const WorldState& state, const UncertaintyRegion& region) const;
};

/// propagateControl's per-step watch: `free` stays true while every step is FreeMotionProbe::clear.
struct FreeMotionWatch {
  const FreeMotionProbe* probe = nullptr;
  const UncertaintyRegion* region = nullptr;
  bool free = true;
};

}  // namespace kpmp
