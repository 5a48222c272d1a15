#include "planner/validity.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/robot_collision.h"

namespace kpmp {
namespace {

// A robot contact inside a manipulation region is accepted with this slack (m): contact points
// lie on the object's surface, which the region boxes (in K_m) bound exactly at their faces.
constexpr double kRegionMargin = 0.005;
// Joint values may overshoot a limit by this much (rad) before it counts: motors settle.
constexpr double kJointLimitSlack = 1e-6;

}  // namespace

const char* toString(Validity v) {
  switch (v) {
    case Validity::Valid: return "valid";
    case Validity::RobotHitFixed: return "robot_hit_fixed";
    case Validity::RobotHitTarget: return "robot_hit_target";
    case Validity::OutsideManipulationRegion: return "outside_manipulation_region";
    case Validity::ContactTooFast: return "contact_too_fast";
    case Validity::ObjectHitTarget: return "object_hit_target";
    case Validity::ObjectFell: return "object_fell";
    case Validity::TargetMoved: return "target_moved";
    case Validity::JointLimit: return "joint_limit";
    case Validity::SelfCollision: return "self_collision";
    case Validity::NearJointLimit: return "near_joint_limit";
    case Validity::NearSelfCollision: return "near_self_collision";
    case Validity::BlownUp: return "blown_up";
    case Validity::EngineError: return "engine_error";
    case Validity::GoalNotReached: return "goal_not_reached";
    case Validity::Interrupted: return "interrupted";
    case Validity::Count: break;
  }
  return "unknown";
}

bool isPlanningGuard(Validity v) {
  return v == Validity::OutsideManipulationRegion || v == Validity::ContactTooFast ||
         v == Validity::NearJointLimit || v == Validity::NearSelfCollision;
}

bool isObjectRule(Validity v) {
  return v == Validity::ObjectFell || v == Validity::ObjectHitTarget || v == Validity::TargetMoved ||
         v == Validity::BlownUp || v == Validity::EngineError;
}

const char* toString(Rules r) { return r == Rules::All ? "rules" : "task"; }

Rules rulesFromString(const std::string& name) {
  if (name == "rules") return Rules::All;
  if (name == "task") return Rules::Task;
  throw Error("unknown judge '" + name + "' (expected task or rules)");
}

Validity validityFromString(const std::string& name) {
  for (int i = 0; i < static_cast<int>(Validity::Count); ++i)
    if (name == toString(static_cast<Validity>(i))) return static_cast<Validity>(i);
  throw Error("unknown validity code '" + name + "'");
}

ValidityChecker::ValidityChecker(SceneHandle scene, const ManipulationKnowledge& km,
                                 const ValidityConfig& config)
    : scene_(std::move(scene)), bodies_(*scene_), config_(config) {
  const RobotModel& robot = *scene_->robotModel;
  for (int j : robot.armJoints()) {
    const Joint& joint = robot.joints()[static_cast<std::size_t>(j)];
    if (joint.type == JointType::Continuous) {
      lower_.push_back(-INFINITY);
      upper_.push_back(INFINITY);
    } else {
      lower_.push_back(joint.limits.lower);
      upper_.push_back(joint.limits.upper);
    }
  }

  regions_.resize(bodies_.size());
  for (const auto& object : km.objects) {
    const BodyId id = bodies_.find(object.name);
    if (id < 0 || bodies_[id].objectIndex < 0)
      throw Error("manipulation knowledge names object '" + object.name +
                  "' which the scene does not have");
    for (const auto& region : object.regions) regions_[static_cast<std::size_t>(id)].push_back(region.box);
  }
  for (const auto& name : km.objectsInTargetRegion)
    if (bodies_.find(name) < 0)
      throw Error("manipulation knowledge: object in target region '" + name +
                  "' is not in the scene");

  minUp_ = std::cos(config_.tiltLimit);
  for (std::size_t id = 0; id < bodies_.size(); ++id) {
    const BodyRole role = bodies_[static_cast<BodyId>(id)].role;
    if (role == BodyRole::Manipulatable || role == BodyRole::Target) {
      dynamicObjects_.push_back(static_cast<BodyId>(id));
      const int index = bodies_[static_cast<BodyId>(id)].objectIndex;
      const Quat& q = scene_->objects[static_cast<std::size_t>(index)].pose.orientation;
      restingUp_.push_back(q.conjugate() * Vec3::UnitZ());
    }
  }

  // Rigid groups: links joined by fixed joints move as one; contacts inside a group or between
  // groups joined by one movable joint (or hanging from one parent group) are joint overlaps.
  const auto& links = robot.links();
  const auto& joints = robot.joints();
  std::vector<int> linkGroup(links.size(), -1);
  std::function<int(int)> groupOf = [&](int link) -> int {
    if (linkGroup[static_cast<std::size_t>(link)] >= 0) return linkGroup[static_cast<std::size_t>(link)];
    const int pj = links[static_cast<std::size_t>(link)].parentJoint;
    int g;
    if (pj >= 0 && joints[static_cast<std::size_t>(pj)].type == JointType::Fixed)
      g = groupOf(joints[static_cast<std::size_t>(pj)].parentLink);
    else
      g = groups_++;
    linkGroup[static_cast<std::size_t>(link)] = g;
    return g;
  };
  for (std::size_t l = 0; l < links.size(); ++l) groupOf(static_cast<int>(l));
  std::vector<int> parentGroup(static_cast<std::size_t>(groups_), -1);
  for (const auto& joint : joints) {
    if (joint.type == JointType::Fixed) continue;
    parentGroup[static_cast<std::size_t>(linkGroup[static_cast<std::size_t>(joint.childLink)])] =
        linkGroup[static_cast<std::size_t>(joint.parentLink)];
  }
  allowedSelfContact_.assign(static_cast<std::size_t>(groups_ * groups_), 0);
  for (int a = 0; a < groups_; ++a) {
    for (int b = 0; b < groups_; ++b) {
      const int pa = parentGroup[static_cast<std::size_t>(a)];
      const int pb = parentGroup[static_cast<std::size_t>(b)];
      const bool adjacent = a == b || pa == b || pb == a || (pa >= 0 && pa == pb);
      allowedSelfContact_[static_cast<std::size_t>(a * groups_ + b)] = adjacent ? 1 : 0;
    }
  }
  robotGroup_.assign(bodies_.size(), -1);
  for (std::size_t id = 0; id < bodies_.size(); ++id) {
    const int link = bodies_[static_cast<BodyId>(id)].linkIndex;
    if (link >= 0) robotGroup_[id] = linkGroup[static_cast<std::size_t>(link)];
  }

  // The margins may not make the start invalid: a joint that starts inside one keeps its start
  // value as its bound, a pair that starts too close is not checked.
  const WorldState start = initialState(*scene_, bodies_);
  for (std::size_t i = 0; i < lower_.size() && config_.jointLimitMargin > 0.0; ++i) {
    const double q0 = i < start.q.size() ? start.q[i] : 0.0;
    marginLower_.push_back(std::min(lower_[i] + config_.jointLimitMargin, q0));
    marginUpper_.push_back(std::max(upper_[i] - config_.jointLimitMargin, q0));
  }
  if (config_.selfClearance > 0.0) {
    // The pairs the engines collide (core/robot_collision.h) that are self-collisions here.
    const std::vector<char> never = robotSelfCollisionExclusions(*scene_, bodies_);
    std::vector<std::pair<BodyId, BodyId>> pairs;
    const std::size_t n = bodies_.size();
    for (std::size_t a = 0; a < n; ++a)
      for (std::size_t b = a + 1; b < n; ++b) {
        const auto ia = static_cast<BodyId>(a), ib = static_cast<BodyId>(b);
        if (bodies_[ia].role != BodyRole::Robot || bodies_[ib].role != BodyRole::Robot) continue;
        if (never[a * n + b] || selfCollisionAllowed(ia, ib)) continue;
        pairs.emplace_back(ia, ib);
      }
    clearance_ = std::make_shared<const SelfClearance>(robot, bodies_, std::move(pairs), config_.selfClearance, start);
  }
}

Validity ValidityChecker::checkMargins(const WorldState& state) const {
  for (std::size_t i = 0; i < state.q.size() && i < marginLower_.size(); ++i)
    if (state.q[i] < marginLower_[i] || state.q[i] > marginUpper_[i]) return Validity::NearJointLimit;
  if (clearance_ && clearance_->violated(state)) return Validity::NearSelfCollision;
  return Validity::Valid;
}

bool ValidityChecker::withinJointLimits(const std::vector<double>& q) const {
  if (q.size() != lower_.size()) return false;
  for (std::size_t i = 0; i < q.size(); ++i)
    if (!(q[i] >= lower_[i] - kJointLimitSlack && q[i] <= upper_[i] + kJointLimitSlack)) return false;
  return true;
}

bool ValidityChecker::selfCollisionAllowed(BodyId a, BodyId b) const {
  const int ga = robotGroup_[static_cast<std::size_t>(a)];
  const int gb = robotGroup_[static_cast<std::size_t>(b)];
  if (ga < 0 || gb < 0) return true;
  return allowedSelfContact_[static_cast<std::size_t>(ga * groups_ + gb)] != 0;
}

Validity ValidityChecker::checkContact(const WorldState& state, const Contact& c, Rules rules) const {
  const BodyInfo& ia = bodies_[c.a];
  const BodyInfo& ib = bodies_[c.b];
  const bool ra = ia.role == BodyRole::Robot;
  const bool rb = ib.role == BodyRole::Robot;
  if (ra && rb) return selfCollisionAllowed(c.a, c.b) ? Validity::Valid : Validity::SelfCollision;
  if (ra || rb) {
    const BodyId other = ra ? c.b : c.a;
    const BodyInfo& io = bodies_[other];
    // The static root link is mounted on (or next to) the table: those contacts are the mount.
    if (bodies_[ra ? c.a : c.b].isStatic && io.isStatic) return Validity::Valid;
    switch (io.role) {
      case BodyRole::Table:
      case BodyRole::Fixed: return Validity::RobotHitFixed;
      case BodyRole::Target: return Validity::RobotHitTarget;
      case BodyRole::Manipulatable: {
        if (rules == Rules::Task) return Validity::Valid;
        const auto& regions = regions_[static_cast<std::size_t>(other)];
        const Pose& objectPose = state.bodies[static_cast<std::size_t>(other)].pose;
        const Vec3 local = objectPose.inverse() * c.position;
        bool inside = false;
        for (const Box& region : regions) inside = inside || region.contains(local, kRegionMargin);
        if (!inside) return Validity::OutsideManipulationRegion;
        // (v_b - v_a) . n < 0 approaches; its magnitude is the impact speed.
        if (-c.normalVelocity > config_.contactVelocityThreshold) return Validity::ContactTooFast;
        return Validity::Valid;
      }
      case BodyRole::Robot: return Validity::Valid;
    }
  }
  // Object-object: any manipulatable object touching the target. A fixed object or the table
  // touching the target means the target moved (caught by TargetMoved) or rests there.
  const bool ta = ia.role == BodyRole::Target, tb = ib.role == BodyRole::Target;
  if ((ta && ib.role == BodyRole::Manipulatable) || (tb && ia.role == BodyRole::Manipulatable))
    return Validity::ObjectHitTarget;
  return Validity::Valid;
}

Validity ValidityChecker::checkWithoutContacts(const WorldState& state, const Pose& targetReference) const {
  if (!state.allFinite()) return Validity::BlownUp;
  if (!withinJointLimits(state.q)) return Validity::JointLimit;
  const TableDescription& table = scene_->table;
  const Pose tableInv = table.pose.inverse();
  const double top = table.topHeight();
  for (std::size_t i = 0; i < dynamicObjects_.size(); ++i) {
    const Pose& pose = state.bodies[static_cast<std::size_t>(dynamicObjects_[i])].pose;
    const Vec3& p = pose.position;
    const Vec3 local = tableInv * p;
    const bool offTop = std::abs(local.x()) > 0.5 * table.size.x() || std::abs(local.y()) > 0.5 * table.size.y();
    if (offTop || p.z() < top - config_.fallHeight) return Validity::ObjectFell;
    // Toppled: the axis that was vertical at rest now tilted beyond the limit.
    if (config_.tiltLimit > 0.0 && (pose.orientation * restingUp_[i]).z() < minUp_) return Validity::ObjectFell;
  }
  const BodyId t = bodies_.target();
  if (t >= 0) {
    const Vec3& p = state.bodies[static_cast<std::size_t>(t)].pose.position;
    if ((p - targetReference.position).norm() > config_.targetMoveTolerance) return Validity::TargetMoved;
  }
  return Validity::Valid;
}

Validity ValidityChecker::checkObjects(const WorldState& state, const std::vector<Contact>& contacts,
                                       const Pose& targetReference, StepStatus status) const {
  if (status == StepStatus::BlownUp) return Validity::BlownUp;
  for (const Contact& c : contacts)
    if (checkContact(state, c, Rules::Task) == Validity::ObjectHitTarget) return Validity::ObjectHitTarget;
  const Validity v = checkWithoutContacts(state, targetReference);
  return isObjectRule(v) ? v : Validity::Valid;
}

Validity ValidityChecker::check(const WorldState& state, const std::vector<Contact>& contacts,
                                const Pose& targetReference, StepStatus status, Rules rules) const {
  if (status == StepStatus::BlownUp) return Validity::BlownUp;
  if (!state.allFinite()) return Validity::BlownUp;
  if (!withinJointLimits(state.q)) return Validity::JointLimit;
  Validity worst = Validity::Valid;
  for (const Contact& c : contacts) {
    const Validity v = checkContact(state, c, rules);
    // Report the first problem in enum order so counts are stable whatever the contact order.
    if (v != Validity::Valid && (worst == Validity::Valid || v < worst)) worst = v;
  }
  if (worst != Validity::Valid) return worst;
  const Validity v = checkWithoutContacts(state, targetReference);
  if (v != Validity::Valid || rules == Rules::Task) return v;
  return checkMargins(state);
}

}  // namespace kpmp
