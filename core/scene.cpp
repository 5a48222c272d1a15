#include "core/scene.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <tuple>
#include <map>
#include <optional>

#include "core/decimal.h"
#include "core/input_file.h"
#include "core/scene_validation.h"
#include "core/yaml_util.h"

namespace kpmp {

const char* toString(BodyRole role) {
  switch (role) {
    case BodyRole::Robot:
      return "robot";
    case BodyRole::Table:
      return "table";
    case BodyRole::Fixed:
      return "fixed";
    case BodyRole::Manipulatable:
      return "manipulatable";
    case BodyRole::Target:
      return "target";
  }
  return "unknown";
}

int SceneDescription::targetIndex() const {
  int found = -1;
  for (std::size_t i = 0; i < objects.size(); ++i) {
    if (objects[i].role != BodyRole::Target) continue;
    if (found >= 0)
      throw Error("scene '" + name + "' has several targets ('" + objects[found].name + "', '" +
                  objects[i].name + "')");
    found = static_cast<int>(i);
  }
  if (found < 0) throw Error("scene '" + name + "' has no object with role target");
  return found;
}

int SceneDescription::findObject(const std::string& objectName) const {
  for (std::size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == objectName) return static_cast<int>(i);
  return -1;
}

namespace {

using detail::kOverlapTolerance;
using detail::kRestTolerance;
using Vec2 = Eigen::Vector2d;

std::string fmt(double value, int digits = 4) {
  // 1e300 in fixed notation is 301 digits of noise.
  if (!std::isfinite(value) || std::abs(value) >= 1e9) return formatGeneral(value);
  if (std::abs(value) < 0.5 * std::pow(10.0, -digits)) value = 0.0;  // no "-0.0000"
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, value);
  return buffer;
}

std::string deg(double rad) { return fmt(rad * 180.0 / M_PI, 1); }


bool finite(const Vec3& v) { return v.allFinite(); }
bool finite(const Pose& p) { return p.position.allFinite() && p.orientation.coeffs().allFinite(); }

// |cos| of the angle between a unit vector and world z, above which it counts as vertical
// (about 1.4 mrad).
constexpr double kVerticalCos = 1.0 - 1e-6;
constexpr double kHorizontalCos = 1.4e-3;
// Gravity: at least this much (m/s^2; the Moon has 1.6), tilted from -z by at most atan of this
// (5 deg).
constexpr double kMinGravity = 0.5;
constexpr double kGravityTilt = 0.0875;
// m: a pose estimate's standard deviation beyond the size of any table.
constexpr double kMaxPositionSigma = 1.0;
// m: the lengths kpmp simulates. Below a millimetre ODE's box collider fails on a slab (a
// 1e-20 m table aborted the process), and beyond 100 m no arm reaches across it; the rules'
// regions are bounded by 1000 m (knowledge/bridge.pl), so are scene coordinates.
constexpr double kMinLength = 0.001;
constexpr double kMaxLength = 100.0;
constexpr double kMaxCoordinate = 1000.0;
// m: how far inside the table's edge an object's centre must be.
constexpr double kEdgeMargin = 0.005;
constexpr double kPi = 3.14159265358979323846;

class Checker {
 public:
  Checker(const SceneDescription& scene, const detail::ValidationContext& context)
      : scene_(scene), ctx_(context) {}

  std::vector<Diagnostic> run() {
    // One error, not one per object of every check below (and their pairwise overlap tests).
    if (scene_.objects.size() > SceneDescription::kMaxObjects) {
      add("objects", "the scene has " + std::to_string(scene_.objects.size()) + " objects; kpmp plans among at most " +
                         std::to_string(SceneDescription::kMaxObjects));
      return std::move(out_);
    }
    checkName();
    checkTable();
    checkObjects();
    checkRoles();
    checkNames();
    checkUncertainty();
    checkRobot();
    checkResting();
    checkOverlaps();
    checkRobotClearance();
    return std::move(out_);
  }

 private:
  bool broken(const std::string& key) const { return ctx_.broken && ctx_.broken(key); }

  void add(const std::string& key, const std::string& message) {
    Diagnostic d;
    d.file = ctx_.file;
    if (ctx_.locate) std::tie(d.line, d.column) = ctx_.locate(key);
    d.key = key;
    d.message = message;
    out_.push_back(std::move(d));
  }

  // Coulomb coefficients of real surfaces stay below about 2 (rubber on rubber); beyond 10 a
  // value is a typo, and 1e300 squared in the engines' friction cones overflows.
  static constexpr double kMaxFriction = 10.0;
  static bool frictionOk(double mu) { return std::isfinite(mu) && mu >= 0.0 && mu <= kMaxFriction; }

  static std::string objectKey(std::size_t i) { return "objects[" + std::to_string(i) + "]"; }


  void checkName() {
    if (scene_.name.empty() && !broken("name")) add("name", "the scene needs a non-empty name");
    if (const std::string bad = controlCharacterProblem(scene_.name); !bad.empty() && !broken("name"))
      add("name", "the scene's name " + bad);
  }

  void checkTable() {
    const auto& t = scene_.table;
    if (!broken("table.size")) {
      if (!finite(t.size) || (t.size.array() <= 0.0).any())
        add("table.size", "table size must be three positive lengths (m), got [" + fmt(t.size.x()) +
                              ", " + fmt(t.size.y()) + ", " + fmt(t.size.z()) + "]");
      else if (!lengthInRange(t.size))
        add("table.size", "table size [" + formatGeneral(t.size.x()) + ", " + formatGeneral(t.size.y()) + ", " +
                              formatGeneral(t.size.z()) + "] m: each length must lie in " + lengthRange());
    }
    if (!broken("table.pose")) {
      if (!finite(t.pose))
        add("table.pose", "table pose must be finite");
      else if (!coordinateInRange(t.pose))
        add("table.pose", "table position beyond " + formatGeneral(kMaxCoordinate) + " m from the origin");
      else if (std::abs(t.pose.rotation()(2, 2)) < kVerticalCos)
        add("table.pose", "the table must be level (only a yaw rotation is allowed), got rpy [" +
                              fmt(t.pose.rpy().x()) + ", " + fmt(t.pose.rpy().y()) + ", " +
                              fmt(t.pose.rpy().z()) + "]");
    }
    if (!broken("table.friction") && !frictionOk(t.friction))
      add("table.friction", "friction must be a number in [0, " + formatGeneral(kMaxFriction) + "], got " + fmt(t.friction));
  }

  bool tableUsable() const {
    const auto& t = scene_.table;
    return !broken("table") && finite(t.size) && lengthInRange(t.size) && finite(t.pose) &&
           coordinateInRange(t.pose) && std::abs(t.pose.rotation()(2, 2)) >= kVerticalCos;
  }

  static bool lengthInRange(double v) { return v >= kMinLength && v <= kMaxLength; }
  static bool lengthInRange(const Vec3& v) {
    return lengthInRange(v.x()) && lengthInRange(v.y()) && lengthInRange(v.z());
  }
  static std::string lengthRange() { return "[" + formatGeneral(kMinLength) + ", " + formatGeneral(kMaxLength) + "] m"; }
  static bool coordinateInRange(const Pose& p) { return p.position.cwiseAbs().maxCoeff() <= kMaxCoordinate; }

  static bool shapeValid(const Shape& s) {
    switch (s.type) {
      case ShapeType::Box:
        return finite(s.size) && lengthInRange(s.size);
      case ShapeType::Cylinder:
      case ShapeType::Capsule:
        return lengthInRange(s.radius) && lengthInRange(s.length);
      case ShapeType::Sphere:
        return lengthInRange(s.radius);
    }
    return false;
  }

  void checkShape(const std::string& key, const Shape& s) {
    switch (s.type) {
      case ShapeType::Box:
        for (int a = 0; a < 3; ++a)
          if (!(std::isfinite(s.size[a]) && s.size[a] > 0.0)) {
            add(key + ".size[" + std::to_string(a) + "]",
                "box sizes must be positive lengths (m), got " + fmt(s.size[a]));
          } else if (!lengthInRange(s.size[a])) {
            add(key + ".size[" + std::to_string(a) + "]",
                "box size " + formatGeneral(s.size[a]) + " m: it must lie in " + lengthRange());
          }
        break;
      case ShapeType::Cylinder:
      case ShapeType::Capsule:
        if (!(std::isfinite(s.length) && s.length > 0.0))
          add(key + ".length", "length must be positive (m), got " + fmt(s.length));
        else if (!lengthInRange(s.length))
          add(key + ".length", "length " + formatGeneral(s.length) + " m: it must lie in " + lengthRange());
        [[fallthrough]];
      case ShapeType::Sphere:
        if (!(std::isfinite(s.radius) && s.radius > 0.0))
          add(key + ".radius", "radius must be positive (m), got " + fmt(s.radius));
        else if (!lengthInRange(s.radius))
          add(key + ".radius", "radius " + formatGeneral(s.radius) + " m: it must lie in " + lengthRange());
        break;
    }
  }

  void checkObjects() {
    if (scene_.objects.empty() && !broken("objects"))
      add("objects", "the scene has no objects; it needs at least the target");
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      const auto& o = scene_.objects[i];
      const std::string key = objectKey(i);
      if (o.role != BodyRole::Fixed && o.role != BodyRole::Manipulatable &&
          o.role != BodyRole::Target && !broken(key + ".role"))
        add(key + ".role", std::string("an object's role must be target, manipulatable or fixed, "
                                       "got ") +
                               toString(o.role));
      if (!broken(key + ".shape")) checkShape(key + ".shape", o.shape);
      if (!broken(key + ".pose") && !finite(o.pose)) add(key + ".pose", "pose must be finite");
      else if (!broken(key + ".pose") && !coordinateInRange(o.pose))
        add(key + ".pose", "position of '" + o.name + "' beyond " + formatGeneral(kMaxCoordinate) + " m from the origin");
      if (o.role != BodyRole::Fixed && !broken(key + ".mass") &&
          !(std::isfinite(o.mass) && o.mass > 0.0))
        add(key + ".mass", "mass of '" + o.name + "' must be positive (kg), got " + fmt(o.mass));
      // Far outside what an arm pushes on a table the engines' solvers break down (ODE aborts on
      // 1e-9 kg or 1e300 kg against the arm's links), so such a value is refused as a unit slip.
      else if (o.role != BodyRole::Fixed && !broken(key + ".mass") && (o.mass < kMinObjectMass || o.mass > kMaxObjectMass))
        add(key + ".mass", "mass of '" + o.name + "' is " + fmt(o.mass) + " kg; kpmp simulates objects of " +
                               fmt(kMinObjectMass) + " to " + fmt(kMaxObjectMass) + " kg");
      // A fixed object's mass is not used (it never moves); a negative one is a slip all the same.
      if (o.role == BodyRole::Fixed && !broken(key + ".mass") && !(std::isfinite(o.mass) && o.mass >= 0.0))
        add(key + ".mass", "mass of fixed object '" + o.name + "' must be >= 0 (kg; it is not used: fixed objects do not move), got " + fmt(o.mass));
      if (!broken(key + ".friction") && !frictionOk(o.friction))
        add(key + ".friction",
            "friction of '" + o.name + "' must be a number in [0, " + formatGeneral(kMaxFriction) + "], got " + fmt(o.friction));
      if (!broken(key + ".restitution") &&
          !(std::isfinite(o.restitution) && o.restitution >= 0.0 && o.restitution <= 1.0))
        add(key + ".restitution",
            "restitution of '" + o.name + "' must lie in [0, 1], got " + fmt(o.restitution));
    }
  }

  void checkRoles() {
    std::vector<std::size_t> targets;
    bool rolesBroken = false;
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      if (broken(objectKey(i) + ".role")) rolesBroken = true;
      if (scene_.objects[i].role == BodyRole::Target) targets.push_back(i);
    }
    if (targets.empty()) {
      if (!rolesBroken && !broken("objects") && !scene_.objects.empty())
        add("objects", "no object has role target; exactly one must");
    } else if (targets.size() > 1) {
      std::string names;
      for (std::size_t i : targets)
        names += (names.empty() ? "'" : ", '") + scene_.objects[i].name + "'";
      for (std::size_t k = 1; k < targets.size(); ++k)
        add(objectKey(targets[k]) + ".role",
            "several objects have role target (" + names + "); exactly one must");
    }
  }

  void checkNames() {
    std::map<std::string, std::size_t> first;
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      const auto& name = scene_.objects[i].name;
      const std::string key = objectKey(i) + ".name";
      if (broken(key)) continue;
      if (name.empty()) {
        add(key, "an object needs a non-empty name");
        continue;
      }
      if (name == "table") {
        add(key, "'table' is reserved for the table body");
        continue;
      }
      if (const std::string bad = controlCharacterProblem(name); !bad.empty()) {
        add(key, "the name " + bad);
        continue;
      }
      // "target " beside "target" reads as one name in every list kpmp prints.
      if (std::isspace(static_cast<unsigned char>(name.front())) || std::isspace(static_cast<unsigned char>(name.back()))) {
        add(key, "the name '" + name + "' begins or ends with white space");
        continue;
      }
      if (const std::string bad = controlCharacterProblem(scene_.objects[i].objectClass); !bad.empty())
        add(objectKey(i) + ".class", "the class " + bad);
      if (scene_.robotModel && scene_.robotModel->findLink(name) >= 0) {
        add(key, "'" + name + "' is also the name of a robot link; body names must be unique");
        continue;
      }
      auto [it, fresh] = first.emplace(name, i);
      if (!fresh) {
        const auto [line, column] =
            ctx_.locate ? ctx_.locate(objectKey(it->second)) : std::pair<int, int>{0, 0};
        (void)column;
        add(key, "duplicate object name '" + name + "' (first used by " + objectKey(it->second) +
                     (line > 0 ? " at line " + std::to_string(line) : std::string()) + ")");
      }
    }
  }

  void checkUncertainty() {
    const auto& u = scene_.uncertainty;
    if (!broken("uncertainty.position_sigma") &&
        !(std::isfinite(u.positionSigma) && u.positionSigma >= 0.0))
      add("uncertainty.position_sigma",
          "must be a finite standard deviation >= 0 (m), got " + fmt(u.positionSigma));
    if (!broken("uncertainty.yaw_sigma") && !(std::isfinite(u.yawSigma) && u.yawSigma >= 0.0))
      add("uncertainty.yaw_sigma",
          "must be a finite standard deviation >= 0 (rad), got " + fmt(u.yawSigma));
    // A sensor that misplaces an object by more than the table is not a pose estimate; a yaw
    // spread beyond pi is a uniform heading already (it was printed as 6e+301 deg).
    else if (!broken("uncertainty.yaw_sigma") && u.yawSigma > kPi)
      add("uncertainty.yaw_sigma", "at most pi rad (beyond it every heading is as likely), got " + formatGeneral(u.yawSigma));
    if (!broken("uncertainty.position_sigma") && std::isfinite(u.positionSigma) &&
        u.positionSigma > kMaxPositionSigma)
      add("uncertainty.position_sigma", "at most " + formatGeneral(kMaxPositionSigma) + " m, got " + formatGeneral(u.positionSigma));
    if (!broken("gravity") && !finite(scene_.gravity)) add("gravity", "gravity must be finite");
    // Beyond 10 g no push stays slow enough to check: every step of a planning run blew up.
    else if (!broken("gravity") && scene_.gravity.norm() > 100.0)
      add("gravity", "gravity of " + std::to_string(scene_.gravity.norm()) + " m/s^2 is beyond 10 g (at most 100 m/s^2)");
    // The table is level and the objects rest on it: a fall, a topple and "on the table" are
    // measured along z. Upward gravity let objects fly 5 m while "on table" still said yes.
    else if (!broken("gravity") &&
             !(scene_.gravity.z() <= -kMinGravity &&
               scene_.gravity.head<2>().norm() <= kGravityTilt * -scene_.gravity.z()))
      add("gravity", "gravity must point down (-z, within 5 deg) with at least " + fmt(kMinGravity, 1) +
                         " m/s^2: the table is level and the objects rest on it; got [" + fmt(scene_.gravity.x()) +
                         ", " + fmt(scene_.gravity.y()) + ", " + fmt(scene_.gravity.z()) + "]");
  }

  bool jointsUsable() const {
    const auto* model = scene_.robotModel.get();
    if (!model || broken("robot.initial_joints")) return false;
    if (scene_.robot.initialJoints.size() != model->dof()) return false;
    for (std::size_t i = 0; i < model->dof(); ++i) {
      const auto& j = model->joints()[static_cast<std::size_t>(model->armJoints()[i])];
      const double q = scene_.robot.initialJoints[i];
      if (!std::isfinite(q)) return false;
      if (j.type != JointType::Continuous && (q < j.limits.lower || q > j.limits.upper))
        return false;
    }
    return true;
  }

  void checkRobot() {
    const auto& r = scene_.robot;
    if (!broken("robot.base_pose") && !finite(r.basePose))
      add("robot.base_pose", "base pose must be finite");
    else if (!broken("robot.base_pose") && !coordinateInRange(r.basePose))
      add("robot.base_pose", "base position beyond " + formatGeneral(kMaxCoordinate) + " m from the origin");
    if (!broken("robot.friction") && !frictionOk(r.friction))
      add("robot.friction", "friction must be a number in [0, " + formatGeneral(kMaxFriction) + "], got " + fmt(r.friction));
    if (!broken("robot.gripper_opening") &&
        !(std::isfinite(r.gripperOpening) && r.gripperOpening >= 0.0))
      add("robot.gripper_opening",
          "gripper opening must be a finite distance >= 0 (m), got " + fmt(r.gripperOpening));

    const auto* model = scene_.robotModel.get();
    if (!model) {
      if (!ctx_.robotAlreadyReported && !broken("robot.urdf"))
        add("robot.urdf", "the scene has no robot model");
      return;
    }

    // The control space is the arm's joint velocities: without a joint there is nothing to plan.
    if (!broken("robot.urdf") && model->armJoints().empty())
      add("robot.urdf", "robot '" + model->name() + "' (" + model->sourcePath() +
                            ") has no arm joint: kpmp moves the arm by its revolute or continuous joints, and every "
                            "one of this URDF's joints is fixed or prismatic");

    if (!broken("robot.end_effector") && model->findLink(r.endEffector) < 0) {
      std::vector<std::string> names;
      for (const auto& l : model->links()) names.push_back(l.name);
      const std::string best = detail::closestMatch(r.endEffector, names);
      std::string message =
          "end-effector frame '" + r.endEffector + "' is not a link of " + model->sourcePath();
      if (!best.empty())
        message += "; did you mean '" + best + "'?";
      else if (!names.empty())
        message += "; its last frame is '" + names.back() + "'";
      add("robot.end_effector", message);
    } else if (!broken("robot.end_effector") && !model->armJoints().empty()) {
      // The goal is a pose of the gripper: its frame must move with the last arm joint.
      const bool belowLast = movesWith(*model, model->findLink(r.endEffector), model->armJoints().back());
      if (!belowLast)
        add("robot.end_effector", "end-effector frame '" + r.endEffector + "' does not move with the last arm joint '" +
                                      model->joints()[static_cast<std::size_t>(model->armJoints().back())].name +
                                      "'; name the gripper's frame (e.g. its TCP link)");
      // R_goal holds the target between the fingers along the frame's y axis (goal_region.h):
      // fingers that slide along another axis would close beside it, and plans would look fine.
      const std::vector<double> zero(model->dof(), 0.0);
      const Pose tcp = model->linkPose(model->findLink(r.endEffector), Pose(), zero);
      const Vec3 closing = tcp.rotation().col(1);
      for (const int f : model->fingerJoints()) {
        if (!belowLast) break;
        const Joint& j = model->joints()[static_cast<std::size_t>(f)];
        const Vec3 axis = model->linkPose(j.childLink, Pose(), zero).rotation() * j.axis;
        if (std::abs(axis.dot(closing)) < std::cos(5.0 * kPi / 180.0)) {
          const Vec3 local = tcp.rotation().transpose() * axis;
          add("robot.end_effector", "finger joint '" + j.name + "' slides along (" + fmt(local.x(), 3) + ", " +
                                        fmt(local.y(), 3) + ", " + fmt(local.z(), 3) + ") in the end-effector frame '" +
                                        r.endEffector +
                                        "'; kpmp's grasp closes the fingers along that frame's y axis: name a frame "
                                        "whose y axis the fingers slide along");
          break;
        }
      }
    }

    if (!broken("robot.initial_joints")) {
      const auto& q = r.initialJoints;
      if (q.size() != model->dof()) {
        add("robot.initial_joints", "expected " + std::to_string(model->dof()) +
                                        " joint positions (one per arm joint of " + model->name() +
                                        "), got " + std::to_string(q.size()));
      } else {
        for (std::size_t i = 0; i < q.size(); ++i) {
          const auto& j = model->joints()[static_cast<std::size_t>(model->armJoints()[i])];
          const std::string key = "robot.initial_joints[" + std::to_string(i) + "]";
          if (!std::isfinite(q[i])) {
            add(key, "joint position must be finite");
          } else if (j.type != JointType::Continuous &&
                     (q[i] < j.limits.lower || q[i] > j.limits.upper)) {
            // Digits enough to show the overshoot: 2.96706 past a limit of 2.96706 read
            // "2.9671 is outside [-2.9671, 2.9671]".
            int digits = 4;
            while (digits < 12 && (fmt(q[i], digits) == fmt(j.limits.lower, digits) ||
                                   fmt(q[i], digits) == fmt(j.limits.upper, digits)))
              ++digits;
            add(key, fmt(q[i], digits) + " rad (" + deg(q[i]) + " deg) is outside the limits of joint '" +
                         j.name + "': [" + fmt(j.limits.lower, digits) + ", " + fmt(j.limits.upper, digits) +
                         "] rad ([" + deg(j.limits.lower) + ", " + deg(j.limits.upper) + "] deg)");
          }
        }
      }
    }

    // Every pre-grasp, push and grasp check reads the fingers: their prismatic joints and the
    // collision boxes of their pads (GoalRegion, the knowledge's gripper geometry).
    if (!broken("robot.urdf")) {
      if (model->fingerJoints().empty()) {
        add("robot.urdf", "robot '" + model->name() + "' (" + model->sourcePath() +
                              ") has no prismatic finger joints: kpmp plans for a parallel gripper, two prismatic "
                              "finger joints below the last arm joint");
      } else if (model->fingerJoints().size() != 2) {
        add("robot.urdf", "robot '" + model->name() + "' (" + model->sourcePath() + ") has " +
                              std::to_string(model->fingerJoints().size()) +
                              (model->fingerJoints().size() == 1 ? " prismatic finger joint" : " prismatic finger joints") +
                              ": kpmp plans for a parallel gripper, two prismatic finger "
                              "joints below the last arm joint, each opened by gripper_opening / 2");
      } else {
        fingerPairChecks(*model);
        for (int j : model->fingerJoints()) {
          const Joint& joint = model->joints()[static_cast<std::size_t>(j)];
          const Link& finger = model->links()[static_cast<std::size_t>(joint.childLink)];
          if (finger.collisions.empty())
            add("robot.urdf", "finger link '" + finger.name + "' (joint '" + joint.name + "' of " +
                                  model->sourcePath() +
                                  ") has no <collision>: its pad's box is the finger's length, width and thickness");
        }
      }
    }

    checkTargetFitsGripper(*model);

    if (!broken("robot.gripper_opening") && !model->fingerJoints().empty() &&
        std::isfinite(r.gripperOpening) && r.gripperOpening >= 0.0) {
      const double maxOpening = maxGripperOpening(*model);
      if (r.gripperOpening > maxOpening + 1e-9)
        add("robot.gripper_opening", "gripper opening " + fmt(r.gripperOpening) +
                                         " m is beyond the gripper's maximum of " +
                                         fmt(maxOpening) + " m");
    }
  }

  // GoalRegion and the pads' geometry take the two fingers as a parallel gripper: both move with
  // the hand (below the last arm joint) and open away from each other along the closing axis.
  // A finger on the elbow, or two fingers sliding the same way (a flipped <axis>), pass every
  // other check and leave a gripper that can never hold the target.
  void fingerPairChecks(const RobotModel& model) {
    if (model.armJoints().empty()) return;
    const int last = model.armJoints().back();
    const std::vector<double> zero(model.dof(), 0.0);
    std::vector<Vec3> opens;
    for (const int f : model.fingerJoints()) {
      const Joint& j = model.joints()[static_cast<std::size_t>(f)];
      if (!movesWith(model, j.childLink, last)) {
        add("robot.urdf", "finger joint '" + j.name + "' of " + model.sourcePath() +
                              " does not move with the last arm joint '" +
                              model.joints()[static_cast<std::size_t>(last)].name +
                              "': both fingers must be on the gripper, below the arm");
        return;
      }
      opens.push_back(model.linkPose(j.childLink, Pose(), zero).rotation() * j.axis);
    }
    if (opens[0].normalized().dot(opens[1].normalized()) > -std::cos(5.0 * kPi / 180.0)) {
      const Joint& a = model.joints()[static_cast<std::size_t>(model.fingerJoints()[0])];
      const Joint& b = model.joints()[static_cast<std::size_t>(model.fingerJoints()[1])];
      add("robot.urdf", "finger joints '" + a.name + "' and '" + b.name + "' of " + model.sourcePath() +
                            " do not open in opposite directions (their <axis> as mounted are " +
                            fmt(std::acos(std::clamp(opens[0].normalized().dot(opens[1].normalized()), -1.0, 1.0)) *
                                    180.0 / kPi,
                                1) +
                            " deg apart, not 180): each finger moves by gripper_opening / 2 away from the other");
    }
  }

  // The target must fit between the open fingers along at least one of its axes, otherwise
  // no pre-grasp pose exists whatever the planner does.
  void checkTargetFitsGripper(const RobotModel& model) {
    if (model.fingerJoints().empty()) return;
    const double maxOpening = maxGripperOpening(model);
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      const auto& o = scene_.objects[i];
      if (o.role != BodyRole::Target || broken(objectKey(i) + ".shape") || !shapeValid(o.shape))
        continue;
      const double width =
          o.shape.type == ShapeType::Box ? o.shape.size.minCoeff() : 2.0 * o.shape.radius;
      if (width >= maxOpening)
        add(objectKey(i) + ".shape", "target '" + o.name + "' is " + fmt(width) +
                                         " m across at its narrowest; the gripper opens at most " +
                                         fmt(maxOpening) + " m");
    }
  }

  // The largest opening the finger limits allow: fingerPositionForOpening clamps, so the
  // smallest opening that reaches the clamped maximum finger position.
  static double maxGripperOpening(const RobotModel& model) {
    const double huge = 10.0;
    const double top = model.fingerPositionForOpening(huge);
    double lo = 0.0;
    double hi = huge;
    for (int k = 0; k < 80; ++k) {
      const double mid = 0.5 * (lo + hi);
      if (model.fingerPositionForOpening(mid) < top)
        lo = mid;
      else
        hi = mid;
    }
    return hi;
  }

  // --- geometry of the start state ---------------------------------------------------------

  bool objectUsable(std::size_t i) const {
    const auto& o = scene_.objects[i];
    return !broken(objectKey(i) + ".shape") && !broken(objectKey(i) + ".pose") &&
           shapeValid(o.shape) && finite(o.pose);
  }

  static double worldHalfHeight(const ObjectDescription& o) {
    const Mat3 r = o.pose.rotation();
    const Vec3 h = o.shape.localHalfExtents();
    switch (o.shape.type) {
      case ShapeType::Sphere:
        return o.shape.radius;
      case ShapeType::Cylinder:
      case ShapeType::Capsule: {
        // Exact vertical extent of a (capped) cylinder whatever its tilt.
        const double c = std::abs(r(2, 2));
        const double s = std::sqrt(std::max(0.0, 1.0 - c * c));
        const double half = 0.5 * o.shape.length;
        return c * half +
               (o.shape.type == ShapeType::Capsule ? o.shape.radius : s * o.shape.radius);
      }
      case ShapeType::Box:
        break;
    }
    return std::abs(r(2, 0)) * h.x() + std::abs(r(2, 1)) * h.y() + std::abs(r(2, 2)) * h.z();
  }

  // Objects must stand on a face (or a cylinder on its side): a tilted one balanced on an edge
  // would topple in the first steps and the "initial state" would not be a state at rest.
  static bool restsOnAFace(const ObjectDescription& o) {
    const Mat3 r = o.pose.rotation();
    switch (o.shape.type) {
      case ShapeType::Sphere:
        return true;
      case ShapeType::Cylinder:
      case ShapeType::Capsule:
        return std::abs(r(2, 2)) >= kVerticalCos || std::abs(r(2, 2)) <= kHorizontalCos;
      case ShapeType::Box:
        for (int a = 0; a < 3; ++a)
          if (std::abs(r(2, a)) >= kVerticalCos) return true;
        return false;
    }
    return false;
  }

  void checkResting() {
    if (!tableUsable()) return;
    const auto& t = scene_.table;
    const double top = t.topHeight();
    const Vec3 tableHalf = 0.5 * t.size;
    for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
      if (!objectUsable(i)) continue;
      const auto& o = scene_.objects[i];
      const std::string key = objectKey(i) + ".pose";
      if (!restsOnAFace(o)) {
        const Vec3 rpy = o.pose.rpy();
        add(key, "'" + o.name + "' is tilted (rpy [" + fmt(rpy.x()) + ", " + fmt(rpy.y()) + ", " +
                     fmt(rpy.z()) + "]); objects must rest on a face, only yaw is free" +
                     (o.shape.type == ShapeType::Box ? std::string()
                                                     : " (a cylinder may also lie on its side)"));
        continue;
      }
      const Vec3 local = t.pose.inverse() * o.pose.position;
      if (std::abs(local.x()) > tableHalf.x() || std::abs(local.y()) > tableHalf.y()) {
        add(key, "'" + o.name + "' at (" + fmt(o.pose.position.x(), 3) + ", " +
                     fmt(o.pose.position.y(), 3) + ") is not above the table top (table spans " +
                     fmt(tableHalf.x() * 2, 3) + " x " + fmt(tableHalf.y() * 2, 3) + " m around (" +
                     fmt(t.pose.position.x(), 3) + ", " + fmt(t.pose.position.y(), 3) + "))");
        continue;
      }
      // Its centre of mass just inside the edge, an object half over it tips off at the first
      // step (ODE moved one 42 m that kpmp check had passed).
      if (tableHalf.x() - std::abs(local.x()) < kEdgeMargin || tableHalf.y() - std::abs(local.y()) < kEdgeMargin) {
        add(key, "'" + o.name + "' at (" + fmt(o.pose.position.x(), 3) + ", " + fmt(o.pose.position.y(), 3) +
                     ") has its centre within " + fmt(kEdgeMargin * 1000, 0) +
                     " mm of the table's edge: it would tip off; move it onto the table");
        continue;
      }
      const double halfHeight = worldHalfHeight(o);
      const double bottom = o.pose.position.z() - halfHeight;
      const double gap = bottom - top;
      const std::string fix =
          "; to rest on the table its centre must be at z = " + fmt(top + halfHeight) +
          " (table top " + fmt(top, 3) + " + half height " + fmt(halfHeight) + ")";
      if (gap > kRestTolerance) {
        // Standing on another object reads as floating above the table: say which.
        std::string on;
        for (std::size_t k = 0; k < scene_.objects.size() && on.empty(); ++k) {
          const auto& b = scene_.objects[k];
          if (k == i || !objectUsable(k) || !restsOnAFace(b)) continue;
          const Vec3 d = o.pose.position - b.pose.position;
          const double reach = o.shape.localHalfExtents().head<2>().norm() + b.shape.localHalfExtents().head<2>().norm();
          if (std::abs(b.pose.position.z() + worldHalfHeight(b) - bottom) <= kRestTolerance && d.head<2>().norm() < reach)
            on = b.name;
        }
        if (!on.empty())
          add(key, "'" + o.name + "' stands on '" + on + "', " + fmt(gap) +
                       " m above the table: objects must rest on the table (stacking is not supported)" + fix);
        else
          add(key, "'" + o.name + "' floats " + fmt(gap) + " m above the table" + fix);
      }
      else if (gap < -kRestTolerance)
        add(key, "'" + o.name + "' is sunk " + fmt(-gap) +
                     " m into the table (interpenetrates it)" + fix);
    }
  }

  // A vertical prism: an upright box, cylinder or (conservatively) sphere, described by its
  // footprint in the xy plane and its z interval. Exact for the shapes that pass checkResting.
  struct Prism {
    bool circle = false;
    Vec2 centre = Vec2::Zero();
    double radius = 0.0;
    Vec2 axis[2] = {Vec2::UnitX(), Vec2::UnitY()};
    double half[2] = {0.0, 0.0};
    double zMin = 0.0;
    double zMax = 0.0;
  };

  static std::optional<Prism> prismOf(const ObjectDescription& o) {
    const Mat3 r = o.pose.rotation();
    Prism p;
    p.centre = o.pose.position.head<2>();
    double halfHeight = 0.0;
    switch (o.shape.type) {
      case ShapeType::Sphere:
        p.circle = true;
        p.radius = o.shape.radius;
        halfHeight = o.shape.radius;
        break;
      case ShapeType::Cylinder:
      case ShapeType::Capsule:
        if (std::abs(r(2, 2)) < kVerticalCos) return std::nullopt;
        p.circle = true;
        p.radius = o.shape.radius;
        halfHeight =
            0.5 * o.shape.length + (o.shape.type == ShapeType::Capsule ? o.shape.radius : 0.0);
        break;
      case ShapeType::Box: {
        int up = -1;
        for (int a = 0; a < 3; ++a)
          if (std::abs(r(2, a)) >= kVerticalCos) up = a;
        if (up < 0) return std::nullopt;
        const Vec3 h = 0.5 * o.shape.size;
        int k = 0;
        for (int a = 0; a < 3; ++a) {
          if (a == up) continue;
          p.axis[k] = r.col(a).head<2>().normalized();
          p.half[k] = h[a];
          ++k;
        }
        halfHeight = h[up];
        break;
      }
    }
    p.zMin = o.pose.position.z() - halfHeight;
    p.zMax = o.pose.position.z() + halfHeight;
    return p;
  }

  // Penetration-style overlap: true when the footprints overlap by more than `tol`.
  static bool footprintsOverlap(const Prism& a, const Prism& b, double tol) {
    if (a.circle && b.circle) return (a.centre - b.centre).norm() < a.radius + b.radius - tol;
    if (a.circle != b.circle) {
      const Prism& c = a.circle ? a : b;
      const Prism& r = a.circle ? b : a;
      const Vec2 d = c.centre - r.centre;
      Vec2 closest = r.centre;
      bool inside = true;
      for (int k = 0; k < 2; ++k) {
        const double along = d.dot(r.axis[k]);
        if (std::abs(along) > r.half[k]) inside = false;
        closest += std::clamp(along, -r.half[k], r.half[k]) * r.axis[k];
      }
      return inside || (c.centre - closest).norm() < c.radius - tol;
    }
    // Two rectangles: separating axis test on their four edge normals.
    const Vec2 d = b.centre - a.centre;
    for (const Prism* p : {&a, &b}) {
      for (int k = 0; k < 2; ++k) {
        const Vec2& n = p->axis[k];
        const double ra =
            a.half[0] * std::abs(a.axis[0].dot(n)) + a.half[1] * std::abs(a.axis[1].dot(n));
        const double rb =
            b.half[0] * std::abs(b.axis[0].dot(n)) + b.half[1] * std::abs(b.axis[1].dot(n));
        if (std::abs(d.dot(n)) > ra + rb - tol) return false;
      }
    }
    return true;
  }

  static Box shrunkBox(const Pose& pose, const Shape& shape, double by) {
    Box b;
    b.pose = pose;
    b.halfExtents = (shape.localHalfExtents().array() - by).max(1e-6).matrix();
    return b;
  }

  static bool objectsOverlap(const ObjectDescription& a, const ObjectDescription& b) {
    if (a.shape.type == ShapeType::Sphere && b.shape.type == ShapeType::Sphere)
      return (a.pose.position - b.pose.position).norm() <
             a.shape.radius + b.shape.radius - kOverlapTolerance;
    const auto pa = prismOf(a);
    const auto pb = prismOf(b);
    if (pa && pb) {
      const double zOverlap = std::min(pa->zMax, pb->zMax) - std::max(pa->zMin, pb->zMin);
      return zOverlap > kOverlapTolerance && footprintsOverlap(*pa, *pb, kOverlapTolerance);
    }
    // Lying cylinders: their bounding boxes (tight for a cylinder on its side) are good enough.
    return shrunkBox(a.pose, a.shape, 0.5 * kOverlapTolerance)
        .overlaps(shrunkBox(b.pose, b.shape, 0.5 * kOverlapTolerance));
  }

  // One diagnostic per object, at the first earlier object it overlaps: 3000 copies of one
  // object gave 4.5 million lines, one per pair.
  void checkOverlaps() {
    for (std::size_t j = 1; j < scene_.objects.size(); ++j) {
      if (!objectUsable(j)) continue;
      for (std::size_t i = 0; i < j; ++i) {
        if (!objectUsable(i)) continue;
        const auto& a = scene_.objects[i];
        const auto& b = scene_.objects[j];
        if (!objectsOverlap(a, b)) continue;
        add(objectKey(j) + ".pose", "'" + b.name + "' interpenetrates '" + a.name + "' (" + objectKey(i) +
                                        ") at the start; objects may touch but not overlap by more than " +
                                        fmt(kOverlapTolerance * 1000, 0) + " mm");
        break;
      }
    }
  }

  // The robot at its initial joints must not start inside an object or the table. Link
  // primitives are tested through their oriented bounding boxes, which is conservative for
  // capsules and cylinders by at most (1 - pi/4) of their cross-section.
  void checkRobotClearance() {
    if (!jointsUsable() || broken("robot.base_pose") || !finite(scene_.robot.basePose)) return;
    const auto& model = *scene_.robotModel;
    if (model.fingerJoints().empty()) return;  // refused at robot.urdf
    const double finger = model.fingerPositionForOpening(scene_.robot.gripperOpening);
    const auto poses = model.linkPoses(scene_.robot.basePose, scene_.robot.initialJoints, finger);
    const bool table = tableUsable();
    Box tableBox;
    tableBox.pose = scene_.table.pose;
    tableBox.halfExtents = 0.5 * scene_.table.size;
    tableBox.halfExtents.array() -= 0.5 * kOverlapTolerance;

    for (std::size_t l = 0; l < model.links().size(); ++l) {
      const auto& link = model.links()[l];
      const bool mounted = isMountedOnBase(model, static_cast<int>(l));
      for (const auto& c : link.collisions) {
        const Box box = shrunkBox(poses[l] * c.origin, c.shape, 0.5 * kOverlapTolerance);
        // The base and links rigidly attached to it stand on the mounting plane by design.
        if (table && !mounted && box.overlaps(tableBox)) {
          add("robot.initial_joints",
              "robot link '" + link.name + "' intersects the table at the initial joints");
          return;
        }
        for (std::size_t i = 0; i < scene_.objects.size(); ++i) {
          if (!objectUsable(i)) continue;
          const auto& o = scene_.objects[i];
          if (box.overlaps(shrunkBox(o.pose, o.shape, 0.5 * kOverlapTolerance))) {
            add("robot.initial_joints", "robot link '" + link.name + "' intersects '" + o.name +
                                            "' (" + objectKey(i) + ") at the initial joints");
            return;
          }
        }
      }
    }
  }

  // Whether `link` is below `joint` in the kinematic tree (moves when the joint does).
  static bool movesWith(const RobotModel& model, int link, int joint) {
    while (link >= 0) {
      const int parent = model.links()[static_cast<std::size_t>(link)].parentJoint;
      if (parent < 0) return false;
      if (parent == joint) return true;
      link = model.joints()[static_cast<std::size_t>(parent)].parentLink;
    }
    return false;
  }

  static bool isMountedOnBase(const RobotModel& model, int link) {
    while (link != model.rootLink() && link >= 0) {
      const int joint = model.links()[static_cast<std::size_t>(link)].parentJoint;
      if (joint < 0) break;
      const auto& j = model.joints()[static_cast<std::size_t>(joint)];
      if (j.type != JointType::Fixed) return false;
      link = j.parentLink;
    }
    return true;
  }

  const SceneDescription& scene_;
  const detail::ValidationContext& ctx_;
  std::vector<Diagnostic> out_;
};

}  // namespace

namespace detail {

std::vector<Diagnostic> validateScene(const SceneDescription& scene,
                                      const ValidationContext& context) {
  return Checker(scene, context).run();
}

}  // namespace detail

std::vector<Diagnostic> validateScene(const SceneDescription& scene) {
  detail::ValidationContext context;
  context.file = scene.sourcePath;
  // Scenes built in memory only know where each object was declared.
  context.locate = [&scene](const std::string& key) -> std::pair<int, int> {
    if (key.rfind("objects[", 0) != 0) return {0, 0};
    const std::size_t index = std::strtoul(key.c_str() + 8, nullptr, 10);
    if (index < scene.objects.size()) return {scene.objects[index].sourceLine, 0};
    return {0, 0};
  };
  return detail::validateScene(scene, context);
}

}  // namespace kpmp
