// Private to the ODE backend: everything about a world that depends only on the scene, computed
// once and shared (immutable) by a world and all its clones.
#pragma once

#include <memory>
#include <vector>

#include "core/body_table.h"
#include "core/physics_world.h"
#include "core/scene.h"

namespace kpmp::ode_detail {

/// One ODE body: a dynamic object, or a set of robot links joined by fixed joints (merged so the
/// flange and gripper body are one rigid body rather than a soft fixed joint). Static groups (the
/// root link and links fixed to it) get no ODE body.
struct GroupSpec {
  bool isStatic = false;
  BodyId primary = -1;          ///< body whose frame gives the ODE body's axes
  double mass = 0.0;            ///< kg
  Mat3 inertia = Mat3::Zero();  ///< kg m^2 about the COM, in the ODE body axes
  Pose bodyPoseAtZero;          ///< ODE body (COM) pose in the world at q = 0, fingers closed
};

/// Where a kpmp body lives in ODE.
struct BodyMap {
  int group = -1;  ///< index into groups; -1 for static scene bodies (table, fixed objects)
  Pose offset;     ///< the body frame in the ODE body frame (identity rotation for primaries)
  bool primary = false;
};

struct GeomSpec {
  BodyId owner = -1;
  Shape shape;
  Pose local;  ///< geom frame in the owner's body (link/shape) frame
  double friction = 0.5;
  double restitution = 0.0;
};

struct JointSpec {
  int modelJoint = -1;  ///< index into RobotModel::joints()
  int parentGroup = -1;
  int childGroup = -1;
  Vec3 anchor = Vec3::Zero();  ///< world, at q = 0
  Vec3 axis = Vec3::UnitZ();   ///< world, unit, at q = 0
  bool limited = false;
  double lower = 0.0, upper = 0.0;  ///< rad or m
  double velocity = 0.0;            ///< rad/s or m/s
  double effort = 0.0;              ///< N m or N
};

struct Plan {
  SceneHandle scene;
  BodyTable bodies;
  PhysicsOptions options;
  std::vector<GroupSpec> groups;
  std::vector<BodyMap> bodyMap;    ///< indexed by BodyId
  std::vector<GeomSpec> geoms;     ///< in the fixed order they are added to the space
  std::vector<char> noCollide;     ///< bodies.size()^2, symmetric
  std::vector<JointSpec> arm;      ///< RobotModel::armJoints() order
  std::vector<JointSpec> fingers;  ///< RobotModel::fingerJoints() order
  double fingerTarget = 0.0;       ///< m, finger joint value for the scene's opening
  BodyId eeOwner = -1;             ///< body the end-effector frame is rigidly attached to
  Pose eeLocal;                    ///< end-effector frame in eeOwner's frame
  WorldState initial;

  explicit Plan(const SceneDescription& scene) : bodies(scene) {}
  bool collides(BodyId a, BodyId b) const {
    return !noCollide[static_cast<std::size_t>(a) * bodies.size() + static_cast<std::size_t>(b)];
  }
};

/// Throws Error for scenes this backend cannot build (no robot, a movable massless link, a joint
/// without effort limit) and for invalid options.
std::shared_ptr<const Plan> makePlan(SceneHandle scene, const PhysicsOptions& options);

}  // namespace kpmp::ode_detail
