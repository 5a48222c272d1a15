// The robot as kpmp sees it: a kinematic tree read from URDF (through urdfdom), with limits,
// inertials and collision primitives, and forward kinematics. Immutable once loaded; share it.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/types.h"

namespace kpmp {

enum class JointType { Fixed, Revolute, Continuous, Prismatic };

struct JointLimits {
  double lower = 0.0;     ///< rad or m; -infinity for continuous joints
  double upper = 0.0;     ///< rad or m; +infinity for continuous joints
  double velocity = 0.0;  ///< rad/s or m/s
  double effort = 0.0;    ///< N m or N
};

/// The largest URDF <limit velocity> (rad/s or m/s) and <limit effort> (N m or N) of a moving
/// joint kpmp loads: far above any arm's, far below what breaks the engines' solvers.
constexpr double kMaxJointVelocity = 100.0;
constexpr double kMaxJointEffort = 1e5;

struct Inertial {
  double mass = 0.0;   ///< kg
  Pose origin;         ///< centre of mass and inertia frame, in the link frame
  Mat3 inertia = Mat3::Zero();  ///< kg m^2 about the centre of mass, in `origin`'s axes
};

struct CollisionShape {
  Shape shape;
  Pose origin;  ///< in the link frame
};

struct Link {
  std::string name;
  int parentJoint = -1;  ///< index into joints(); -1 for the root
  std::optional<Inertial> inertial;
  std::vector<CollisionShape> collisions;
  /// A link with no mass and no collision is a pure frame (e.g. the TCP).
  bool isFrame() const { return !inertial && collisions.empty(); }
};

struct Joint {
  std::string name;
  JointType type = JointType::Fixed;
  int parentLink = -1;
  int childLink = -1;
  Pose origin;  ///< child joint frame in the parent link frame
  Vec3 axis = Vec3::UnitZ();  ///< unit axis in the joint frame
  JointLimits limits;
};

/// A robot loaded from URDF. Links are stored parents-first (a topological order), so a single
/// forward pass computes every link pose. "Arm joints" are the revolute/continuous joints in that
/// order (the control space); "finger joints" are the prismatic joints (the gripper).
class RobotModel {
 public:
  /// Links a URDF may have (RobotModel::fromUrdfString refuses more).
  static constexpr std::size_t kMaxLinks = 1000;
  /// Parses a URDF file. Throws Error naming the file on a missing or unparsable URDF and on
  /// primitives kpmp cannot simulate (meshes).
  static std::shared_ptr<const RobotModel> loadUrdf(const std::string& path);
  static std::shared_ptr<const RobotModel> fromUrdfString(const std::string& xml,
                                                          const std::string& sourceName);

  const std::string& name() const { return name_; }
  const std::string& sourcePath() const { return sourcePath_; }
  const std::vector<Link>& links() const { return links_; }
  const std::vector<Joint>& joints() const { return joints_; }
  int rootLink() const { return 0; }
  /// Index of a link by name, or -1.
  int findLink(const std::string& name) const;
  int findJoint(const std::string& name) const;

  /// Indices into joints() of the arm joints (control space), in tree order.
  const std::vector<int>& armJoints() const { return armJoints_; }
  /// Indices into joints() of the gripper's prismatic finger joints.
  const std::vector<int>& fingerJoints() const { return fingerJoints_; }
  std::size_t dof() const { return armJoints_.size(); }

  /// Poses of every link in the world frame, for arm joint positions q (size dof()) and a
  /// finger position (m, each finger's joint value; the same for all fingers).
  std::vector<Pose> linkPoses(const Pose& base, const std::vector<double>& q,
                              double fingerPosition = 0.0) const;
  /// World pose of one link (or frame) by index.
  Pose linkPose(int link, const Pose& base, const std::vector<double>& q,
                double fingerPosition = 0.0) const;

  /// Finger joint value that gives a total gripper opening (m) between the fingers, clamped to
  /// the finger joints' limits. Both fingers move symmetrically. Convention (kept by
  /// configs/robots/kuka_lwr_gripper.urdf): finger value 0 = fingers closed, inner faces touching;
  /// value v moves each finger v away from the closing plane, so the opening is 2 v and this
  /// returns clamp(opening / 2, lower, upper). Throws Error when the robot has no finger joints.
  double fingerPositionForOpening(double opening) const;

 private:
  RobotModel() = default;
  std::string name_;
  std::string sourcePath_;
  std::vector<Link> links_;
  std::vector<Joint> joints_;
  std::vector<int> armJoints_;
  std::vector<int> fingerJoints_;
};

}  // namespace kpmp
