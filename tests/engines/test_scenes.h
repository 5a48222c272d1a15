// Scenes built inline for the engine conformance suite and the engine micro-benchmarks, so they
// depend on no scene file: the shipped KUKA LWR + gripper URDF, the DESIGN.md table, and objects
// placed on the table top. Also a small resolved-rate controller (damped least squares on a
// finite-difference Jacobian of RobotModel's forward kinematics) that turns a desired TCP velocity
// into the arm joint-velocity command every engine understands. Header-only.
#pragma once

#include <Eigen/Dense>

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/robot_model.h"
#include "core/scene.h"
#include "core/types.h"

#ifndef KPMP_SOURCE_DIR
#error "KPMP_SOURCE_DIR must name the source tree (tests/CMakeLists.txt defines it)"
#endif

namespace kpmp::test {

inline std::string sourcePath(const std::string& relative) {
  return std::string(KPMP_SOURCE_DIR) + "/" + relative;
}

/// The shipped robot, loaded once per process (RobotModel is immutable and shareable).
inline std::shared_ptr<const RobotModel> testRobot() {
  static const std::shared_ptr<const RobotModel> robot =
      RobotModel::loadUrdf(sourcePath("configs/robots/kuka_lwr_gripper.urdf"));
  return robot;
}

constexpr double kTableTop = 0.40;  ///< m, top face of the test table
inline const Pose kRobotBase = Pose(Vec3(0, 0, 0.4), Quat::Identity());

/// TCP orientation used by the test configurations: approach axis (TCP z) pointing straight
/// down, closing axis (TCP y) along world y, so the two fingers are vertical plates side by side.
inline Quat gripperDown() { return Quat(Eigen::AngleAxisd(M_PI, Vec3::UnitY())); }

inline int tcpLink(const RobotModel& robot) { return robot.findLink("gripper_tcp"); }

inline Pose tcpPose(const RobotModel& robot, const std::vector<double>& q) {
  return robot.linkPose(tcpLink(robot), kRobotBase, q, 0.0);
}

/// 6 x dof Jacobian of the TCP (linear; angular) by central differences, world frame.
inline Eigen::MatrixXd tcpJacobian(const RobotModel& robot, const std::vector<double>& q) {
  const double h = 1e-6;
  Eigen::MatrixXd J(6, static_cast<Eigen::Index>(q.size()));
  for (std::size_t i = 0; i < q.size(); ++i) {
    auto qp = q, qm = q;
    qp[i] += h;
    qm[i] -= h;
    const Pose a = tcpPose(robot, qp), b = tcpPose(robot, qm);
    J.block<3, 1>(0, static_cast<Eigen::Index>(i)) = (a.position - b.position) / (2 * h);
    const Eigen::AngleAxisd d(a.orientation * b.orientation.inverse());
    J.block<3, 1>(3, static_cast<Eigen::Index>(i)) = d.axis() * d.angle() / (2 * h);
  }
  return J;
}

/// Joint velocities that move the TCP with linear velocity v (m/s, world) while turning it
/// towards `orientation` (proportional gain 2 1/s). Damped least squares, damping 0.05.
inline std::vector<double> tcpVelocityCommand(const RobotModel& robot, const std::vector<double>& q,
                                              const Vec3& v, const Quat& orientation) {
  const Eigen::MatrixXd J = tcpJacobian(robot, q);
  const Eigen::AngleAxisd err(orientation * tcpPose(robot, q).orientation.inverse());
  Eigen::Matrix<double, 6, 1> twist;
  twist << v, 2.0 * err.angle() * err.axis();
  const Eigen::MatrixXd JJt = J * J.transpose() + 0.05 * 0.05 * Eigen::MatrixXd::Identity(6, 6);
  const Eigen::VectorXd qd = J.transpose() * JJt.ldlt().solve(twist);
  return std::vector<double>(qd.data(), qd.data() + qd.size());
}

/// Joint positions that put the TCP at `position` with orientation gripperDown(), by iterating
/// the resolved-rate step from a forward-leaning seed. Deterministic; throws if it does not
/// converge.
inline std::vector<double> tcpInverseKinematics(const Vec3& position) {
  const auto& robot = *testRobot();
  std::vector<double> q = {0.0, -0.6, 0.0, 1.4, 0.0, -0.9, 0.0};
  for (int it = 0; it < 500; ++it) {
    const Pose p = tcpPose(robot, q);
    const Vec3 dp = position - p.position;
    const Eigen::AngleAxisd dr(gripperDown() * p.orientation.inverse());
    if (dp.norm() < 1e-9 && std::abs(dr.angle()) < 1e-9) return q;
    const Eigen::MatrixXd J = tcpJacobian(robot, q);
    Eigen::Matrix<double, 6, 1> e;
    e << dp, dr.angle() * dr.axis();
    const Eigen::MatrixXd JJt = J * J.transpose() + 1e-4 * Eigen::MatrixXd::Identity(6, 6);
    const Eigen::VectorXd dq = J.transpose() * JJt.ldlt().solve(e);
    for (std::size_t i = 0; i < q.size(); ++i) q[i] += dq[static_cast<Eigen::Index>(i)];
  }
  throw Error("test IK did not converge");
}

/// Where the arm waits in the tests: TCP 25 cm above the table's near half, gripper down.
inline std::vector<double> waitingJoints() {
  static const std::vector<double> q = tcpInverseKinematics(Vec3(0.45, 0.0, kTableTop + 0.25));
  return q;
}

inline ObjectDescription boxOnTable(const std::string& name, BodyRole role, const Vec3& size,
                                    double x, double y, double mass = 0.3, double friction = 0.5) {
  ObjectDescription o;
  o.name = name;
  o.role = role;
  o.shape = Shape::box(size);
  o.pose = Pose(Vec3(x, y, kTableTop + 0.5 * size.z()), Quat::Identity());
  o.mass = role == BodyRole::Fixed ? 0.0 : mass;
  o.friction = friction;
  return o;
}

inline ObjectDescription cylinderOnTable(const std::string& name, BodyRole role, double radius,
                                         double length, double x, double y, double mass = 0.2,
                                         double friction = 0.6) {
  ObjectDescription o;
  o.name = name;
  o.role = role;
  o.shape = Shape::cylinder(radius, length);
  o.pose = Pose(Vec3(x, y, kTableTop + 0.5 * length), Quat::Identity());
  o.mass = mass;
  o.friction = friction;
  return o;
}

/// The DESIGN.md table (1.0 x 1.2 x 0.04 m, top at 0.40 m, friction 0.5) with the robot at its
/// base and the given objects. Every scene needs exactly one target; when `objects` has none a
/// small target cylinder is added far from everything (y = -0.45).
inline SceneHandle makeTestScene(std::vector<ObjectDescription> objects,
                                 std::vector<double> initialJoints = waitingJoints(),
                                 const std::string& name = "engine_test") {
  auto scene = std::make_shared<SceneDescription>();
  scene->name = name;
  scene->robotModel = testRobot();
  scene->robot.urdfPath = testRobot()->sourcePath();
  scene->robot.basePose = kRobotBase;
  scene->robot.endEffector = "gripper_tcp";
  scene->robot.initialJoints = std::move(initialJoints);
  scene->robot.gripperOpening = 0.08;
  scene->robot.friction = 0.8;
  scene->table.size = Vec3(1.0, 1.2, 0.04);
  scene->table.pose = Pose(Vec3(0.65, 0.0, kTableTop - 0.02), Quat::Identity());
  scene->table.friction = 0.5;
  bool hasTarget = false;
  for (const auto& o : objects) hasTarget = hasTarget || o.role == BodyRole::Target;
  if (!hasTarget)
    objects.push_back(cylinderOnTable("target", BodyRole::Target, 0.025, 0.15, 0.80, -0.45));
  scene->objects = std::move(objects);
  return scene;
}

/// The push scene: a box 3 cm in front of the fingers (in +x), the target 15 cm behind the box,
/// the TCP 4.5 cm above the table (fingertips 7.5 mm above it), gripper down. The box (6 cm tall)
/// stays below the gripper body (8.35 cm above the table, and 1.5 cm wider in x than the fingers),
/// so only the fingers push it, low enough not to tip it (push height < w / (2 mu) = 6 cm).
struct PushScene {
  static constexpr double kBoxX = 0.60;
  static constexpr double kTargetX = 0.80;
  static constexpr double kStartTcpX = kBoxX - 0.03 - 0.03 - 0.01;  // box face - gap - finger half
  static SceneHandle make(double boxFriction = 0.5) {
    std::vector<ObjectDescription> objects;
    objects.push_back(boxOnTable("box", BodyRole::Manipulatable, Vec3(0.06, 0.12, 0.06), kBoxX, 0.0,
                                 0.3, boxFriction));
    objects.push_back(cylinderOnTable("target", BodyRole::Target, 0.025, 0.15, kTargetX, 0.0));
    return makeTestScene(std::move(objects),
                         tcpInverseKinematics(Vec3(kStartTcpX, 0.0, kTableTop + 0.045)), "push");
  }
};

}  // namespace kpmp::test
