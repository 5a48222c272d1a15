// The knowledge-based state-validity checker (paper Sec. 4.2). Pure: it judges one world state
// from the state itself, the contacts of the step that produced it and the reference pose of the
// target (where the target was when the trajectory started), so the same checker serves planning
// (OMPL's StateValidityChecker wraps it) and execution. Thread-safe: const after construction.
#pragma once

#include <memory>
#include <vector>

#include "core/physics_world.h"
#include "core/run_config.h"
#include "knowledge/manipulation_knowledge.h"
#include "planner/plan_run.h"
#include "planner/self_clearance.h"

namespace kpmp {

class ValidityChecker {
 public:
  /// Throws Error when K_m names an object the scene does not have.
  ValidityChecker(SceneHandle scene, const ManipulationKnowledge& km, const ValidityConfig& config);

  /// The first reason (in the order of the Validity enum's checks, blow-up first) that makes
  /// `state` invalid, or Validity::Valid. `contacts` are the contacts of the step that produced
  /// the state (empty for a state that was only restored). `targetReference` is the target pose
  /// the displacement tolerance is measured from. With Rules::Task the planning guards
  /// (isPlanningGuard) are not checked. The margins (NearJointLimit, NearSelfCollision) are
  /// checked last, on a state every other rule accepts.
  Validity check(const WorldState& state, const std::vector<Contact>& contacts,
                 const Pose& targetReference, StepStatus status = StepStatus::Ok,
                 Rules rules = Rules::All) const;

  /// Only the objects' rules (isObjectRule), the robot's contacts and limits left out: the first
  /// of a blow-up, a manipulatable object touching the target, a fall or the target moved (the
  /// last two as checkWithoutContacts finds them), or Valid.
  Validity checkObjects(const WorldState& state, const std::vector<Contact>& contacts,
                        const Pose& targetReference, StepStatus status = StepStatus::Ok) const;

  /// Only the checks that need no contacts: finiteness, joint limits, falls, target moved.
  Validity checkWithoutContacts(const WorldState& state, const Pose& targetReference) const;

  /// One contact on its own (Valid when this contact is allowed).
  Validity checkContact(const WorldState& state, const Contact& contact, Rules rules = Rules::All) const;

  bool withinJointLimits(const std::vector<double>& q) const;
  const std::vector<double>& jointLower() const { return lower_; }
  const std::vector<double>& jointUpper() const { return upper_; }
  const BodyTable& bodies() const { return bodies_; }
  BodyId target() const { return bodies_.target(); }

 private:
  bool selfCollisionAllowed(BodyId a, BodyId b) const;
  /// NearJointLimit, NearSelfCollision or Valid.
  Validity checkMargins(const WorldState& state) const;

  SceneHandle scene_;
  BodyTable bodies_;
  ValidityConfig config_;
  std::vector<double> lower_, upper_;
  /// validity.joint_limit_margin inside lower_/upper_, widened to the start's joints.
  std::vector<double> marginLower_, marginUpper_;
  /// validity.self_clearance; null when 0. Shared: the checker is copied, the check is const.
  std::shared_ptr<const SelfClearance> clearance_;
  /// Per body: manipulation regions (object frame); empty = the robot may not touch it.
  std::vector<std::vector<Box>> regions_;
  /// Per body: rigid group of robot links (links joined by fixed joints share a group), or -1.
  std::vector<int> robotGroup_;
  /// allowedSelfContact_[ga * groups + gb]: adjacent groups (a movable joint between them, or
  /// siblings under one parent, such as two fingers) whose contacts are not self-collisions.
  std::vector<char> allowedSelfContact_;
  int groups_ = 0;
  std::vector<BodyId> dynamicObjects_;
  /// Per dynamic object (same order): the world's up axis in its frame at the scene's pose.
  std::vector<Vec3> restingUp_;
  double minUp_ = -1.0;  ///< cos(tilt_limit): the least z of a resting up axis that has not toppled
};

}  // namespace kpmp
