// The world a planning problem is posed in: table, objects with roles, the robot and its start,
// and the initial pose uncertainty. Loaded and validated from YAML (see configs/scenes/), or
// built inline by tests. Immutable once built; engines are constructed from it.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/robot_model.h"
#include "core/types.h"

namespace kpmp {

/// What the planner may do with a body (paper Sec. 3): fixed bodies must never be touched by the
/// robot, manipulatable ones may be pushed inside their manipulation regions, the target must not
/// be disturbed. Robot covers arm links and gripper fingers.
enum class BodyRole { Robot, Table, Fixed, Manipulatable, Target };

const char* toString(BodyRole role);

/// kg, the masses a movable object may have (validate() refuses others).
constexpr double kMinObjectMass = 1e-3;
constexpr double kMaxObjectMass = 1e3;

struct ObjectDescription {
  std::string name;
  BodyRole role = BodyRole::Manipulatable;  ///< Fixed, Manipulatable or Target
  Shape shape;
  Pose pose;               ///< centre of the shape, world frame
  double mass = 0.0;       ///< kg; ignored for Fixed
  double friction = 0.5;   ///< Coulomb coefficient of this body against any other
  double restitution = 0.0;
  std::string objectClass; ///< optional ontology class, e.g. "TallThinObject"; empty = inferred
  int sourceLine = 0;      ///< where it was declared, for diagnostics
};

struct TableDescription {
  Vec3 size = Vec3(1.0, 1.2, 0.04);  ///< m, full extents
  Pose pose;                          ///< centre of the table top slab
  double friction = 0.5;
  double topHeight() const { return pose.position.z() + 0.5 * size.z(); }
};

struct RobotPlacement {
  std::string urdfPath;               ///< absolute, resolved from the scene file
  Pose basePose;
  std::string endEffector = "gripper_tcp";  ///< link (frame) name in the URDF
  std::vector<double> initialJoints;  ///< rad, one per arm joint
  double gripperOpening = 0.08;       ///< m, distance between the fingers
  double friction = 0.8;              ///< Coulomb coefficient of every robot link and finger
};

/// Initial pose uncertainty U_E_init (paper Sec. 3): independent Gaussians on each uncertain
/// object's planar pose (x, y, yaw); objects rest on the table so z, roll, pitch are certain.
struct UncertaintyDescription {
  double positionSigma = 0.0;  ///< m, std. dev. of x and y
  double yawSigma = 0.0;       ///< rad, std. dev. of the rotation about world z
};

struct SceneDescription {
  /// Objects a scene may have: a cluttered table holds tens; thousands made the engines' start
  /// check take a minute and gigabytes before anything was planned.
  static constexpr std::size_t kMaxObjects = 500;
  std::string name;
  std::string sourcePath;  ///< absolute path of the YAML file, empty if built inline
  RobotPlacement robot;
  std::shared_ptr<const RobotModel> robotModel;
  TableDescription table;
  std::vector<ObjectDescription> objects;
  UncertaintyDescription uncertainty;
  Vec3 gravity = Vec3(0, 0, -9.81);  ///< m/s^2

  /// Index into objects of the single target; throws Error if there is none.
  int targetIndex() const;
  /// Index into objects by name, or -1.
  int findObject(const std::string& name) const;
};

using SceneHandle = std::shared_ptr<const SceneDescription>;

/// Loads and fully validates a scene file (including its URDF). Throws Error with every problem
/// found, each naming file, line and key.
SceneHandle loadScene(const std::string& path);

/// Checks a scene built in memory (the same semantic checks loadScene runs after parsing).
/// Returns the problems found; empty means valid.
std::vector<Diagnostic> validateScene(const SceneDescription& scene);

}  // namespace kpmp
