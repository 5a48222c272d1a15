// IPhysicsWorld: the only door between the planner and a physics engine.
//
// Contract, as a checklist for backend authors (tests/engines/ checks every item for every
// registered engine):
//  [ ] Units SI (m, kg, s, rad), right-handed world frame, z up, gravity from the scene.
//  [ ] Build from SceneDescription + RobotModel: table and fixed objects static; manipulatable
//      objects and the target dynamic with their mass, shape inertia and friction; the arm an
//      articulated robot from the URDF; bodies ordered exactly as BodyTable says.
//  [ ] Friction: the scene gives one coefficient per body (robot links: robot.friction); the
//      coefficient of a touching pair is the geometric mean sqrt(mu_a * mu_b) in every engine
//      (an engine that multiplies the two gets sqrt(mu) per body).
//  [ ] setJointVelocityCommand(u): velocity motors on the arm joints with the URDF effort limits;
//      the fingers are position-held at the scene's gripper opening. Non-finite u or a wrong size
//      throws Error. The command persists until changed.
//  [ ] step(): advance exactly options().timeStep; returns StepStatus::BlownUp (never throws, never
//      hides it) when any value becomes non-finite or a speed exceeds options().maxSpeed.
//  [ ] state()/setState(): complete, engine-neutral (WorldState). Determinism: after setState(s)
//      the same commands and steps give a bit-identical state(), every time, in any clone, on any
//      thread, whatever ran before. Clear or rebuild every hidden cache (contacts, warm start,
//      island and pair order). setState rejects a wrong-shaped or non-finite state with Error.
//      setState also resets the joint-velocity command to zero.
//  [ ] contacts(): the contacts of the state the last step() left, so a touch a step makes is
//      reported by that step (after setState: none until the next step), each with both bodies,
//      point, normal (from a to b), depth and normal velocity.
//  [ ] clone(): an independent world, same scene and current state. Worlds share only the
//      immutable scene; no global locks, no shared mutable state. A world itself is not
//      thread-safe: one world per thread.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/body_table.h"
#include "core/error.h"
#include "core/scene.h"
#include "core/types.h"
#include "core/world_state.h"

namespace kpmp {

/// Engine-independent simulation settings (the run file's `physics:` block).
struct PhysicsOptions {
  double timeStep = 0.005;       ///< s per step()
  int solverIterations = 50;     ///< for iterative solvers; direct solvers may ignore it
  double maxSpeed = 50.0;        ///< m/s or rad/s; beyond it a step reports BlownUp
  double motorGain = 1.0;        ///< backend-specific scaling of joint-motor stiffness; 1 = default
};

struct Contact {
  BodyId a = -1;
  BodyId b = -1;
  Vec3 position = Vec3::Zero();  ///< world frame, m
  Vec3 normal = Vec3::UnitZ();   ///< unit, pointing from a towards b
  double depth = 0.0;            ///< penetration, m, >= 0
  double normalVelocity = 0.0;   ///< m/s, (v_b - v_a) . normal at the point; < 0 approaching
};

enum class StepStatus { Ok, BlownUp };

class IPhysicsWorld {
 public:
  virtual ~IPhysicsWorld() = default;

  virtual const char* engineName() const = 0;
  virtual const SceneDescription& scene() const = 0;
  virtual const BodyTable& bodies() const = 0;
  virtual const PhysicsOptions& options() const = 0;

  virtual WorldState state() const = 0;
  virtual void setState(const WorldState& state) = 0;

  /// Joint velocities (rad/s) for the arm joints, size RobotModel::dof().
  virtual void setJointVelocityCommand(const std::vector<double>& qdot) = 0;
  virtual StepStatus step() = 0;

  virtual const std::vector<Contact>& contacts() const = 0;
  /// The contacts of the current state by collision detection alone: nothing moves, no time
  /// passes, and the next step() is the one it would have been (engine caches as after
  /// setState). contacts() then returns them too. For checking a state (e.g. a drawn start for
  /// interpenetration) without feeding a deep overlap to the solver. Throws Error when the
  /// engine's collision pass fails (the state cannot be checked).
  virtual const std::vector<Contact>& detectContacts() = 0;
  virtual Pose bodyPose(BodyId id) const = 0;
  /// World pose of the scene's end-effector frame (robot.end_effector).
  virtual Pose endEffectorPose() const = 0;

  virtual std::unique_ptr<IPhysicsWorld> clone() const = 0;
};

}  // namespace kpmp
