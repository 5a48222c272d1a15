// MockWorld: an exact, deterministic IPhysicsWorld with toy rules, for unit tests of the planner
// logic (never for results). Rules, applied by step():
//  - arm joints integrate the commanded velocity exactly: q += u * dt, qd = u (no limits, no
//    dynamics: the validity checker must catch limit violations);
//  - every robot link pose comes from RobotModel forward kinematics; fingers sit at the opening;
//  - a dynamic object (manipulatable or target) whose bounding box overlaps one of the gripper's
//    boxes (gripper body and fingers) after the arm moved is translated by the TCP's horizontal
//    displacement of that step (a planar push: it "moves with" the end effector);
//  - contacts are bounding-box overlaps (every body approximated by the oriented bounding box of
//    its collision shape) between any two bodies that are not both static and not both robot;
//    position = centre of the overlap of the two world AABBs, normal from a's centre to b's,
//    depth 0.001 m, normalVelocity = -(robot body speed along the normal) on the first step of a
//    robot-object contact (an impact) and 0 while it lasts (the object moves with the robot);
//  - a command faster than options().maxSpeed or a non-finite joint reports BlownUp.
// Optional hooks let a test inject failure: `setStepHook` runs after each step and may edit the
// state (e.g. move an object depending on its sampled start pose).
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "core/engine_registry.h"
#include "core/run_config.h"
#include "core/physics_world.h"

namespace kpmp::test {

class MockWorld final : public IPhysicsWorld {
 public:
  /// Hook called at the end of every step with the mutable state (bodies, q); it may change
  /// object poses. The world recomputes contacts after it.
  using StepHook = std::function<void(WorldState& state, int stepIndex)>;
  /// Hook called at the start of every detectContacts with the current state; it may throw
  /// (an engine whose collision pass fails, IPhysicsWorld::detectContacts's contract).
  using DetectHook = std::function<void(const WorldState& state)>;

  MockWorld(SceneHandle scene, const PhysicsOptions& options);

  const char* engineName() const override { return "mock"; }
  const SceneDescription& scene() const override { return *scene_; }
  const BodyTable& bodies() const override { return bodies_; }
  const PhysicsOptions& options() const override { return options_; }

  WorldState state() const override { return state_; }
  void setState(const WorldState& state) override;
  void setJointVelocityCommand(const std::vector<double>& qdot) override;
  StepStatus step() override;
  const std::vector<Contact>& contacts() const override { return contacts_; }
  const std::vector<Contact>& detectContacts() override;
  Pose bodyPose(BodyId id) const override;
  Pose endEffectorPose() const override;
  std::unique_ptr<IPhysicsWorld> clone() const override;

  void setStepHook(StepHook hook) { hook_ = std::move(hook); }
  /// The engine's own TCP pose (endEffectorPose) sits this far off forward kinematics of q, as
  /// ODE's link poses sit up to ~1e-4 m off it while the arm pushes.
  void setEndEffectorOffset(const Vec3& offset) { tcpOffset_ = offset; }
  void setDetectHook(DetectHook hook) { detectHook_ = std::move(hook); }
  /// Number of step() calls since construction (for tests of the planner's bookkeeping).
  long stepCount() const { return stepCount_; }

 private:
  struct BodyBoxes {
    std::vector<CollisionShape> shapes;  // in the body frame
  };
  void updateRobotPoses();
  void computeContacts(const std::vector<char>& previouslyTouching);
  Box boundingBox(BodyId id, std::size_t shape) const;

  SceneHandle scene_;
  PhysicsOptions options_;
  BodyTable bodies_;
  std::vector<BodyBoxes> shapes_;
  std::vector<int> gripperBodies_;
  int tcpLink_ = -1;
  WorldState state_;
  std::vector<double> command_;
  std::vector<Contact> contacts_;
  std::vector<char> touching_;  // per body pair index a*n+b: robot-object contact last step
  StepHook hook_;
  DetectHook detectHook_;
  long stepCount_ = 0;
  int stepIndex_ = 0;
  Vec3 tcpOffset_ = Vec3::Zero();
};

/// A registry holding only "mock".
EngineRegistry mockRegistry();
/// The same, its worlds' endEffectorPose() `tcpOffset` off forward kinematics.
EngineRegistry mockRegistry(const Vec3& tcpOffset);

}  // namespace kpmp::test
