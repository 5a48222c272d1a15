// The Bullet 3 backend of IPhysicsWorld (Debian's float64 build, btMultiBodyDynamicsWorld).
// This header deliberately includes no Bullet header: only engines/bullet/*.cpp see Bullet, so
// BT_USE_DOUBLE_PRECISION reaches exactly the translation units that include Bullet.
//
// What the backend builds from a scene (all SI, world frame z up):
//  - the arm as one btMultiBody with a fixed base at the URDF root link; revolute joints driven by
//    velocity motors (btMultiBodyJointMotor, max impulse = URDF effort * time step) plus URDF
//    joint-limit constraints; prismatic finger joints position-held at the scene's opening; one
//    btMultiBodyLinkCollider per link (no compound gripper), no collision between a link and its
//    parent, self-collision between non-adjacent links on;
//  - the table and fixed objects as static btRigidBody, manipulatable objects and the target as
//    dynamic btRigidBody with their mass and the core's shape inertia;
//  - collision margins of 0.1 mm (Bullet's 4 cm default is larger than the objects); per-body
//    friction sqrt(mu) because Bullet multiplies the two coefficients of a pair, so a pair gets
//    the geometric mean the contract asks for (restitution is mapped the same way);
//  - deactivation disabled, m_deterministicOverlappingPairs on, one fixed sub-step per step().
//  - Bullet's multibody Gauss-Seidel solver, with the joint motors solved as one exact block
//    after every sweep (motor_block_solver.h): plain sweeps left the arm lagging each command
//    change by up to 5e-3 rad, where ODE's direct solver does not, and plans made in Bullet
//    missed in ODE by that much.
//
// Determinism after setState: every contact manifold is emptied (points and warm-start impulses),
// so a restored run never sees contacts of whatever ran before; with the deterministic pair and
// manifold ordering this makes every run from a restored state bit-identical. A restored run is
// therefore not bit-identical to an uninterrupted one (Bullet's persistent manifolds are not part
// of the engine-neutral WorldState); see bullet_world.cpp for why this was chosen.
//
// setState(s) restores the arm from s.q, s.qd, s.fingers, s.fingersVel (its link poses and twists
// in s are outputs of forward kinematics and are not read), every object and the table from its
// pose (and, if dynamic, its twist), and zeroes the command. clone() builds a fresh world from the
// scene and restores state() and the current command into it: like any restore it starts with
// empty manifolds, so a clone continues exactly like the original after setState(state()).
//
// Contacts: the points a step was solved with (Bullet finds them at the poses the step starts
// from), evaluated at the new poses and reported when the surfaces meet or overlap, or when the
// solver applied an impulse on the point in the step (Bullet also keeps speculative points up to
// ~1 cm apart; one that holds an approaching body a hair off another is a touch); then a second
// collision pass at the new poses adds the touching points of the pairs the step brought
// together, so a step reports the contacts of the state it leaves. a < b always. normalVelocity
// of a solved point is the approach speed the step resolved: the relative velocity along the
// normal with which the bodies entered the step (after the solve it is ~0 for every contact,
// which would hide impacts from the validity checker); of a point the second pass found, the
// speed with which the bodies leave the step towards it.
//
// Thread-safety: a world is not thread-safe; worlds (and clones) share only the immutable scene
// and may run concurrently on different threads.
#pragma once

#include <memory>

#include "core/physics_world.h"

namespace kpmp {

/// Builds a Bullet world for the scene (which must carry its RobotModel). Throws Error for scenes
/// Bullet cannot represent (e.g. a movable joint whose child link has no mass).
std::unique_ptr<IPhysicsWorld> makeBulletWorld(SceneHandle scene, const PhysicsOptions& options);

}  // namespace kpmp
