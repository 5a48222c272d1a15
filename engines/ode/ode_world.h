// The ODE 0.16 (double precision) physics backend, registered as "ode".
//
// What the backend builds (see core/physics_world.h for the contract it satisfies):
//  - table, fixed objects and the robot's root link (plus links fixed to it) as static geoms;
//    manipulatable objects and the target as dynamic bodies at their shape centre;
//  - the arm as rigid bodies connected by hinge joints whose velocity motors (dParamVel, dParamFMax
//    = URDF effort) track setJointVelocityCommand(); links joined by fixed joints (the flange and
//    the gripper body) are merged into one ODE body; the fingers are slider joints held at the
//    scene's opening by a proportional controller on the slider motor (force bound: URDF effort);
//  - ODE bodies sit at the centre of mass with the geoms offset; WorldState reports the link
//    frame, as the contract says.
//  - dWorldStep (the direct "big matrix" solver), never dWorldQuickStep: QuickStep cannot hold the
//    7-link arm against gravity and draws from ODE's process-global random generator.
//  - the table is a box geom (objects fall off its edges); up to 8 contact points per geom pair
//    keep cylinders standing on it from drifting (see "Table contacts" in ode_world.cpp).
//
// PhysicsOptions: timeStep is the dWorldStep step; solverIterations is ignored (direct solver);
// maxSpeed bounds linear (m/s) and angular (rad/s) body speeds before step() reports BlownUp;
// motorGain scales the gain of the finger position controller.
//
// Determinism: setState() writes back the raw quaternion and the rotation matrix ODE derives from
// it, zeroes forces, removes and re-adds every geom in a fixed order (moving a geom reorders the
// collision space), and the world has auto-disable off and its own single-threaded threading
// implementation. The state's body poses are authoritative for the robot; its q and fingers must
// describe the same configuration (forward kinematics within 1e-4 m / 1e-4 rad, else Error). Until
// the next step(), state() returns exactly the state that was set. Restored runs are bit-identical
// to each other; a restored run equals the uninterrupted run only up to rounding of the link-frame
// <-> centre-of-mass conversion (the ODE body origin is the COM, WorldState holds link frames).
//
// Threads: ODE is initialised once per process and per thread on first use; worlds share nothing
// mutable, so different worlds may be stepped on different threads at the same time.
#pragma once

#include <memory>

#include "core/physics_world.h"

namespace kpmp {

/// Builds an ODE world for the scene. Throws Error for a scene ODE cannot simulate (a movable link
/// without mass, a joint without an effort limit) or for invalid options.
std::unique_ptr<IPhysicsWorld> makeOdeWorld(SceneHandle scene, const PhysicsOptions& options);

}  // namespace kpmp
