#include "planner/goal_region.h"

#include <algorithm>
#include <limits>
#include <cmath>
#include <cstdio>

namespace kpmp {
namespace {
// Fingers within this distance (m) of their held value count as open at the configured opening.
constexpr double kFingerTolerance = 0.005;
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double rotationAngle(const Quat& a, const Quat& b) {
  const double d = std::min(1.0, std::abs(a.normalized().dot(b.normalized())));
  return 2.0 * std::acos(d);
}

double poseDistance(const Pose& a, const Pose& b, double rotationWeight) {
  return (a.position - b.position).norm() + rotationWeight * rotationAngle(a.orientation, b.orientation);
}

namespace {
/// Bounding boxes (TCP frame) of the hand's collision shapes: every link in the subtree below the
/// arm joint nearest the TCP, which moves rigidly with it (the fingers at `finger`, their held
/// value).
std::vector<Box> handBoxesOf(const RobotModel& robot, int tcpLink, double finger) {
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  auto isArm = [](JointType t) { return t == JointType::Revolute || t == JointType::Continuous; };
  int handRoot = -1;
  for (int l = tcpLink; l >= 0 && links[static_cast<std::size_t>(l)].parentJoint >= 0;) {
    const Joint& j = joints[static_cast<std::size_t>(links[static_cast<std::size_t>(l)].parentJoint)];
    if (isArm(j.type)) {
      handRoot = j.childLink;
      break;
    }
    l = j.parentLink;
  }
  std::vector<Box> boxes;
  if (handRoot < 0) return boxes;
  const std::vector<double> q(robot.dof(), 0.0);
  const std::vector<Pose> poses = robot.linkPoses(Pose(), q, finger);
  const Pose tcpInverse = poses[static_cast<std::size_t>(tcpLink)].inverse();
  for (std::size_t l = 0; l < links.size(); ++l) {
    bool inHand = false;
    for (int a = static_cast<int>(l); a >= 0;) {
      if (a == handRoot) {
        inHand = true;
        break;
      }
      const int pj = links[static_cast<std::size_t>(a)].parentJoint;
      if (pj < 0 || isArm(joints[static_cast<std::size_t>(pj)].type)) break;
      a = joints[static_cast<std::size_t>(pj)].parentLink;
    }
    if (!inHand) continue;
    for (const CollisionShape& c : links[l].collisions) {
      Box b;
      b.pose = tcpInverse * poses[l] * c.origin;
      b.halfExtents = c.shape.localHalfExtents();
      boxes.push_back(b);
    }
  }
  return boxes;
}

std::vector<Vec3> cornersOf(const std::vector<Box>& boxes) {
  std::vector<Vec3> corners;
  for (const Box& b : boxes) {
    const Vec3& h = b.halfExtents;
    for (int s = 0; s < 8; ++s)
      corners.push_back(b.pose * Vec3((s & 1 ? 1 : -1) * h.x(), (s & 2 ? 1 : -1) * h.y(), (s & 4 ? 1 : -1) * h.z()));
  }
  return corners;
}
}  // namespace

GoalRegion::GoalRegion(SceneHandle scene, const GoalConfig& config, double rotationWeight)
    : scene_(std::move(scene)), config_(config), rotationWeight_(rotationWeight) {
  const auto& target = scene_->objects[static_cast<std::size_t>(scene_->targetIndex())];
  targetShape_ = target.shape;
  opening_ = scene_->robot.gripperOpening;
  heldFinger_ = scene_->robotModel->fingerPositionForOpening(opening_);
  // Pad geometry from the first finger's collision shape; finger link frames are parallel to the
  // TCP frame (configs/robots/kuka_lwr_gripper.urdf convention).
  const RobotModel& robot = *scene_->robotModel;
  if (!robot.fingerJoints().empty()) {
    const Joint& joint = robot.joints()[static_cast<std::size_t>(robot.fingerJoints().front())];
    const Link& finger = robot.links()[static_cast<std::size_t>(joint.childLink)];
    if (!finger.collisions.empty()) {
      const CollisionShape& c = finger.collisions.front();
      const Vec3 half = c.origin.rotation().cwiseAbs() * c.shape.localHalfExtents();
      fingerLength_ = 2.0 * half.z();
      fingerHalfHeight_ = std::abs(c.origin.position.x()) + half.x();
    }
  }
  const int tcpLink = robot.findLink(scene_->robot.endEffector);
  if (tcpLink >= 0) {
    handBoxes_ = handBoxesOf(robot, tcpLink, heldFinger_);
    const std::vector<Vec3> corners = cornersOf(handBoxes_);
    const Pose& target = scene_->objects[static_cast<std::size_t>(scene_->targetIndex())].pose;
    const double height = target.position.z() - scene_->table.topHeight();
    // A level side grasp has TCP x pointing down (up when the closing axis is flipped): a corner
    // (x, y, z) of the hand lies +-x cos(pitch) + z sin(pitch) below the TCP once the approach
    // is pitched down.
    auto clears = [&](double pitch) {
      for (const Vec3& p : corners)
        if (height - std::abs(p.x()) * std::cos(pitch) - p.z() * std::sin(pitch) < kHandClearance) return false;
      return true;
    };
    const double most = 0.8 * config_.orientationTolerance;
    double pitch = 0.0;
    while (!clears(pitch) && pitch + 0.01 <= most) pitch += 0.01;
    approachPitch_ = clears(pitch) ? pitch : most;
  }
}

Quat GoalRegion::pitchedDown(const Quat& level, double angle) {
  // Rotating about z x down turns the approach axis z towards down.
  const Vec3 z = level.toRotationMatrix().col(2);
  const Vec3 axis = z.cross(Vec3(0, 0, -1));
  if (angle == 0.0 || axis.norm() < 1e-9) return level;
  return (Quat(Eigen::AngleAxisd(angle, axis.normalized())) * level).normalized();
}

bool GoalRegion::graspable(const Pose& tcp, const Pose& target,
                           const std::vector<double>& fingers) const {
  for (double f : fingers)
    if (std::abs(f - heldFinger_) > kFingerTolerance) return false;
  const Mat3 r = tcp.rotation();
  const Vec3 vertical = r.col(0), closing = r.col(1), approach = r.col(2);
  if (std::asin(std::min(1.0, std::abs(closing.z()))) > config_.orientationTolerance ||
      std::asin(std::min(1.0, std::abs(approach.z()))) > config_.orientationTolerance)
    return false;
  const Vec3 d = target.position - tcp.position;
  if (std::abs(d.dot(closing)) + targetHalfWidth(target, closing) > 0.5 * opening_) return false;
  const double along = d.dot(approach);  // < 0: behind the fingertips, between the pads
  if (along > config_.positionTolerance || along < -std::max(fingerLength_, config_.positionTolerance))
    return false;
  const double verticalReach =
      std::max(config_.positionTolerance, targetHalfWidth(target, vertical) - fingerHalfHeight_);
  return std::abs(d.dot(vertical)) <= verticalReach;
}

bool GoalRegion::headingMatters(const Pose& target) const {
  switch (targetShape_.type) {
    case ShapeType::Sphere: return false;
    case ShapeType::Cylinder:
    case ShapeType::Capsule: return std::abs((target.orientation * Vec3::UnitZ()).z()) < std::cos(1e-3);
    case ShapeType::Box: return true;
  }
  return true;
}

double GoalRegion::targetHalfWidth(const Pose& target, const Vec3& axis) const {
  const Vec3 a = target.orientation.conjugate() * axis;  // axis in the target's frame
  switch (targetShape_.type) {
    case ShapeType::Box: {
      const Vec3 h = 0.5 * targetShape_.size;
      return std::abs(a.x()) * h.x() + std::abs(a.y()) * h.y() + std::abs(a.z()) * h.z();
    }
    case ShapeType::Sphere: return targetShape_.radius;
    case ShapeType::Cylinder: {
      const double along = std::abs(a.z());
      const double across = std::sqrt(std::max(0.0, 1.0 - along * along));
      return targetShape_.radius * across + (0.5 * targetShape_.length) * along;
    }
    // A segment swept by a sphere: its support along any unit axis is the segment's plus r.
    case ShapeType::Capsule: return targetShape_.radius + 0.5 * targetShape_.length * std::abs(a.z());
  }
  return targetShape_.localHalfExtents().maxCoeff();
}

double GoalRegion::widestHalfWidth(const Pose& target, const Vec3& axis, double yawSpread) const {
  auto turned = [&](double yaw) {
    Pose p = target;
    p.orientation = Quat(Eigen::AngleAxisd(yaw, Vec3::UnitZ())) * target.orientation;
    return targetHalfWidth(p, axis);
  };
  double widest = turned(0.0);
  if (yawSpread <= 0.0) return widest;
  // A sphere, or a round shape standing upright, is as wide at every yaw. This runs at every
  // candidate step (GoalStop), so that common case costs one width evaluation.
  if (targetShape_.type != ShapeType::Box &&
      (targetShape_.type == ShapeType::Sphere || std::abs((target.orientation * Vec3::UnitZ()).z()) >= 1.0 - 1e-12))
    return widest;
  widest = std::max({widest, turned(-yawSpread), turned(yawSpread)});
  if (targetShape_.type == ShapeType::Box) {
    // In the box frame the axis turned by -yaw is a(yaw) = cos(yaw) U + sin(yaw) V + W, and the
    // half width sum_i h_i |a_i| is, between sign changes, a sinusoid P cos + Q sin + const. Its
    // maximum over the interval is at an end or at the peak of one sign pattern's sinusoid (the
    // kinks of |.| are minima), so those peaks are the only other candidates.
    const Quat inv = target.orientation.conjugate();
    const Vec3 u = inv * Vec3(axis.x(), axis.y(), 0.0);
    const Vec3 v = inv * Vec3(axis.y(), -axis.x(), 0.0);
    const Vec3 h = 0.5 * targetShape_.size;
    for (int signs = 0; signs < 8; ++signs) {
      double p = 0.0, q = 0.0;
      for (int i = 0; i < 3; ++i) {
        const double s = (signs >> i) & 1 ? -1.0 : 1.0;
        p += s * h[i] * u[i];
        q += s * h[i] * v[i];
      }
      const double peak = std::atan2(q, p);
      for (double yaw : {peak - 2.0 * kPi, peak, peak + 2.0 * kPi})
        if (std::abs(yaw) <= yawSpread) widest = std::max(widest, turned(yaw));
    }
    return widest;
  }
  constexpr int kSamples = 64;
  for (int i = 1; i < kSamples; ++i) widest = std::max(widest, turned(-yawSpread + 2.0 * yawSpread * i / kSamples));
  return widest;
}

bool GoalRegion::feasible(const Pose& target, const Vec3& targetSigma) const {
  // Side grasps on the target at a few headings (a box target may fit one way only), the TCP as
  // far past the centre as the depth condition needs (see evaluate()).
  const std::vector<double> fingers(scene_->robotModel->fingerJoints().size(), heldFinger_);
  // 1e-9 m inside the depth bound, so that rounding in evaluate() cannot put it outside.
  const double depth = std::min(
      config_.positionTolerance,
      std::max(0.0, config_.uncertaintySigmas * std::max(targetSigma.x(), targetSigma.y()) -
                        config_.positionTolerance) + 1e-9);
  for (int i = 0; i < 16; ++i) {
    const double heading = i * 3.14159265358979323846 / 16;
    const Vec3 z(std::cos(heading), std::sin(heading), 0.0);
    const Vec3 y(-std::sin(heading), std::cos(heading), 0.0);
    Mat3 r;
    r.col(0) = y.cross(z);
    r.col(1) = y;
    r.col(2) = z;
    if (contains(Pose(target.position + depth * z, Quat(r)), target, targetSigma, fingers)) return true;
  }
  return false;
}

namespace {
/// A point of the arm that no joint moves, and an upper bound of how far the end effector can get
/// from it.
struct Reach {
  Vec3 centre = Vec3::Zero();  ///< world frame
  double radius = 0.0;         ///< m; 0 without a chain to the end effector
};

// Along the root-to-TCP chain (joint frames at q = 0), the deepest joint origin that lies on the
// axis of every moving joint before it stays put (the LWR's shoulder: A1's axis runs through A2);
// the offsets after it add up to the bound, rotations keeping their lengths, plus prismatic travel.
Reach reachBound(const RobotModel& robot, const std::string& endEffector, const Pose& base) {
  std::vector<int> chain;  // joints, root side first
  for (int link = robot.findLink(endEffector); link >= 0;) {
    const int j = robot.links()[static_cast<std::size_t>(link)].parentJoint;
    if (j < 0) break;
    chain.insert(chain.begin(), j);
    link = robot.joints()[static_cast<std::size_t>(j)].parentLink;
  }
  Reach r;
  if (chain.empty()) return r;
  const std::vector<Pose> poses = robot.linkPoses(base, std::vector<double>(robot.dof(), 0.0), 0.0);
  auto frameOf = [&](int j) { return poses[static_cast<std::size_t>(robot.joints()[static_cast<std::size_t>(j)].childLink)]; };
  r.centre = poses[static_cast<std::size_t>(robot.joints()[static_cast<std::size_t>(chain.front())].parentLink)].position;
  std::size_t fixedUpTo = 0;  // joints chain[0, fixedUpTo) lie before the fixed point
  for (std::size_t k = 0; k < chain.size(); ++k) {
    const Vec3 p = frameOf(chain[k]).position;
    bool onEveryAxis = true;
    for (std::size_t i = 0; i < k && onEveryAxis; ++i) {
      const Joint& ji = robot.joints()[static_cast<std::size_t>(chain[i])];
      if (ji.type == JointType::Fixed) continue;
      if (ji.type == JointType::Prismatic) {
        onEveryAxis = false;
        break;
      }
      const Pose fi = frameOf(chain[i]);
      const Vec3 axis = fi.rotation() * ji.axis;
      onEveryAxis = (p - fi.position).cross(axis).norm() < 1e-9;
    }
    if (!onEveryAxis) break;
    r.centre = p;
    fixedUpTo = k + 1;
  }
  for (std::size_t k = fixedUpTo; k < chain.size(); ++k) {
    const Joint& j = robot.joints()[static_cast<std::size_t>(chain[k])];
    r.radius += j.origin.position.norm();
    if (j.type == JointType::Prismatic) r.radius += std::max(std::abs(j.limits.lower), std::abs(j.limits.upper));
  }
  // Every joint on the axes (a chain of fixed joints): the end effector is the fixed point.
  return r;
}
}  // namespace

std::vector<Diagnostic> goalRegionProblems(const RunConfig& run, const GoalRegion& goal, const Pose& target,
                                           const Vec3& targetSigma) {
  const SceneDescription& scene = *run.scene;
  // Far beyond the arm's reach no search can succeed: say so instead of running to T_max.
  const Reach reach = reachBound(*scene.robotModel, scene.robot.endEffector, scene.robot.basePose);
  const double distance = (target.position - reach.centre).norm();
  const double slack = run.goal.positionTolerance + run.goal.uncertaintySigmas * std::max(targetSigma.x(), targetSigma.y());
  if (reach.radius > 0.0 && distance > reach.radius + slack) {
    const int t = scene.targetIndex();
    char buffer[400];
    std::snprintf(buffer, sizeof buffer,
                  "the target is %.3f m from the arm's first point no joint moves (%.3f, %.3f, %.3f), beyond the "
                  "arm's reach (at most %.3f m from there to '%s', the sum of the URDF's joint offsets after it): "
                  "no pre-grasp pose is reachable",
                  distance, reach.centre.x(), reach.centre.y(), reach.centre.z(), reach.radius,
                  scene.robot.endEffector.c_str());
    Diagnostic d;
    d.file = run.scenePath;
    d.line = scene.objects[static_cast<std::size_t>(t)].sourceLine;
    d.key = "objects[" + std::to_string(t) + "].pose";
    d.message = buffer;
    return {d};
  }
  if (goal.feasible(target, targetSigma)) return {};
  const double sigmaXY = std::max(targetSigma.x(), targetSigma.y());
  const double ksigma = run.goal.uncertaintySigmas * sigmaXY;
  const double half = goal.targetHalfWidth(target, Vec3::UnitY());
  char buffer[512];
  Diagnostic d;
  if (!goal.feasible(target, Vec3::Zero())) {
    std::snprintf(buffer, sizeof buffer,
                  "R_goal is empty: the target does not fit between the open pads even without uncertainty "
                  "(the gap is %.4f m; the target is %.4f m wide across the closing axis at best); widen "
                  "robot.gripper_opening",
                  goal.opening(), 2.0 * half);
    d.file = run.scenePath;
    d.key = "robot.gripper_opening";
  } else if (ksigma > 2.0 * run.goal.positionTolerance) {
    std::snprintf(buffer, sizeof buffer,
                  "R_goal is empty: %g sigma (%.4g m) of target uncertainty exceeds twice "
                  "goal.position_tolerance (%.4f m), so no TCP depth keeps a displaced target "
                  "between the pads; raise goal.position_tolerance or lower goal.uncertainty_sigmas",
                  run.goal.uncertaintySigmas, ksigma, run.goal.positionTolerance);
    d.file = run.sourcePath;
    d.key = "goal.uncertainty_sigmas";
  } else {
    const double yawSpread = run.goal.uncertaintySigmas * targetSigma.z();
    const double turned = goal.narrowestTurnedHalfWidth(target, targetSigma);
    std::snprintf(buffer, sizeof buffer,
                  "R_goal is empty: the target's half width across the pads, %.4f m at its narrowest heading "
                  "when turned by up to %g sigma_yaw (%.4g rad), + %g sigma (%.4g m, sigma %.4g m) exceeds half "
                  "the gripper opening (%.4f m); lower goal.uncertainty_sigmas, the scene's "
                  "uncertainty.position_sigma or yaw_sigma, or widen robot.gripper_opening in the scene",
                  turned, run.goal.uncertaintySigmas, yawSpread, run.goal.uncertaintySigmas, ksigma, sigmaXY,
                  0.5 * goal.opening());
    d.file = run.sourcePath;
    d.key = "goal.uncertainty_sigmas";
  }
  d.message = buffer;
  d.line = d.file.empty() ? 0 : yamlKeyLine(d.file, d.key);
  return {d};
}

double GoalRegion::narrowestTurnedHalfWidth(const Pose& target, const Vec3& targetSigma) const {
  // The headings feasible() tries; contains() takes the target turned by up to k sigma_yaw.
  const double yawSpread = config_.uncertaintySigmas * targetSigma.z();
  double turned = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 16; ++i) {
    const double heading = i * 3.14159265358979323846 / 16;
    turned = std::min(turned, widestHalfWidth(target, Vec3(-std::sin(heading), std::cos(heading), 0.0), yawSpread));
  }
  return turned;
}

double GoalRegion::lateralRoom(const Pose& target, const Vec3& targetSigma) const {
  return 0.5 * opening_ - narrowestTurnedHalfWidth(target, targetSigma) -
         config_.uncertaintySigmas * std::max(targetSigma.x(), targetSigma.y());
}

std::string narrowGoalNote(const RunConfig& run) {
  const SceneDescription& scene = *run.scene;
  const GoalRegion goal(run.scene, run.goal, run.planner.rotationWeight);
  const Pose& target = scene.objects[static_cast<std::size_t>(scene.targetIndex())].pose;
  const Vec3 sigma(scene.uncertainty.positionSigma, scene.uncertainty.positionSigma, scene.uncertainty.yawSigma);
  const double room = goal.lateralRoom(target, sigma);
  if (room < 0.0 || room >= GoalRegion::kNarrowRoom) return "";
  char buffer[512];
  std::snprintf(buffer, sizeof buffer,
                "R_goal leaves the TCP %.1f mm of room across the pads (half the %.4f m opening, less the target's "
                "half width %.4f m and %g sigma = %.4f m of its uncertainty): KRRT must place the hand that "
                "precisely and may not within T_max; a lower goal.uncertainty_sigmas or uncertainty.position_sigma, "
                "or a wider robot.gripper_opening, gives it room",
                1000.0 * room, goal.opening(), goal.narrowestTurnedHalfWidth(target, sigma), run.goal.uncertaintySigmas,
                run.goal.uncertaintySigmas * scene.uncertainty.positionSigma);
  return buffer;
}

std::vector<Diagnostic> goalRegionProblems(const RunConfig& run) {
  const SceneDescription& scene = *run.scene;
  const GoalRegion goal(run.scene, run.goal, run.planner.rotationWeight);
  const Pose& target = scene.objects[static_cast<std::size_t>(scene.targetIndex())].pose;
  return goalRegionProblems(run, goal, target,
                            Vec3(scene.uncertainty.positionSigma, scene.uncertainty.positionSigma,
                                 scene.uncertainty.yawSigma));
}

Pose GoalRegion::centre(const Pose& target, const Quat& orientation, const Vec3& targetSigma) const {
  const double k = config_.uncertaintySigmas;
  const double sigmaXY = std::max(targetSigma.x(), targetSigma.y());
  const Vec3 approach = orientation.toRotationMatrix().col(2);
  return Pose(target.position + 0.5 * k * sigmaXY * approach, orientation);
}

GoalRegion::Evaluation GoalRegion::evaluate(const Pose& tcp, const Pose& target, const Vec3& targetSigma,
                                            const std::vector<double>& fingers) const {
  Evaluation e;
  const Mat3 r = tcp.rotation();
  const Vec3 closing = r.col(1);
  const Vec3 approach = r.col(0).cross(closing);  // == r.col(2), kept explicit for clarity
  // Angle of each axis from the horizontal plane.
  const double closingTilt = std::asin(std::min(1.0, std::abs(closing.z())));
  const double approachTilt = std::asin(std::min(1.0, std::abs(approach.z())));
  const double tiltExcess = std::max(0.0, closingTilt - config_.orientationTolerance) +
                            std::max(0.0, approachTilt - config_.orientationTolerance);

  const Vec3 offset = tcp.position - target.position;
  const double posExcess = std::max(0.0, offset.norm() - config_.positionTolerance);
  const double k = config_.uncertaintySigmas;
  const double sigmaXY = std::max(targetSigma.x(), targetSigma.y());
  // Depth: graspable() accepts the target centre up to position_tolerance in front of the
  // fingertips, so a k-sigma target must lie that far behind them: the TCP ends no nearer than
  // k sigma - tolerance in front of the centre (at or past it for k sigma = tolerance).
  const double along = -offset.dot(approach);  // target centre ahead of the TCP (m)
  const double depthExcess = std::max(0.0, along + k * sigmaXY - config_.positionTolerance);

  // Aperture: the k-sigma target along the closing axis between the pads, at its widest within
  // k sigma_yaw (a box is widest across its diagonal, which may lie inside the interval).
  const double halfWidth = widestHalfWidth(target, closing, k * std::max(0.0, targetSigma.z()));
  const double lateral = std::abs(offset.dot(closing));
  const double apertureExcess = std::max(0.0, lateral + halfWidth + k * sigmaXY - 0.5 * opening_);

  double fingerExcess = 0.0;
  for (double f : fingers) fingerExcess = std::max(fingerExcess, std::abs(f - heldFinger_) - kFingerTolerance);
  fingerExcess = std::max(0.0, fingerExcess);

  e.distance = posExcess + depthExcess + apertureExcess + fingerExcess + rotationWeight_ * tiltExcess;
  e.satisfied = tiltExcess == 0.0 && posExcess == 0.0 && depthExcess == 0.0 && apertureExcess == 0.0 &&
                fingerExcess == 0.0;
  return e;
}

}  // namespace kpmp
