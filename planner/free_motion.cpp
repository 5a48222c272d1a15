#include "planner/free_motion.h"

#include <algorithm>
#include <cmath>

#include "core/robot_model.h"

namespace kpmp {
namespace {
/// Closest points of segments p0 + s d0 and p1 + t d1, s, t in [0, 1] (Ericson, Real-Time
/// Collision Detection, 5.1.9): the squared distance.
double segmentDistanceSquared(const Vec3& p0, const Vec3& d0, const Vec3& p1, const Vec3& d1) {
  constexpr double kEps = 1e-12;
  const Vec3 r = p0 - p1;
  const double a = d0.squaredNorm(), e = d1.squaredNorm(), f = d1.dot(r);
  double s = 0.0, t = 0.0;
  if (a <= kEps && e <= kEps) return r.squaredNorm();
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d0.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d0.dot(d1);
      const double denom = a * e - b * b;
      s = denom > kEps ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + s * d0 - (p1 + t * d1)).squaredNorm();
}
}  // namespace

FreeMotionProbe::Capsule FreeMotionProbe::bound(const Shape& shape, const Pose& pose) {
  Capsule c;
  c.centre = pose.position;
  Vec3 axis = Vec3::Zero();
  switch (shape.type) {
    case ShapeType::Sphere:
      c.radius = shape.radius;
      break;
    case ShapeType::Cylinder:
    case ShapeType::Capsule:
      axis = Vec3(0, 0, 0.5 * shape.length);
      c.radius = shape.radius;
      break;
    default: {  // box: along its longest edge, radius the half diagonal of the other two
      const Vec3 h = 0.5 * shape.size;
      Eigen::Index longest = 0;
      h.maxCoeff(&longest);
      axis[longest] = h[longest];
      Vec3 rest = h;
      rest[longest] = 0.0;
      c.radius = rest.norm();
    }
  }
  c.halfAxis = pose.orientation * axis;
  return c;
}

double FreeMotionProbe::distance(const Capsule& a, const Capsule& b) {
  const double d2 = segmentDistanceSquared(a.centre - a.halfAxis, 2.0 * a.halfAxis, b.centre - b.halfAxis,
                                           2.0 * b.halfAxis);
  return std::sqrt(d2) - a.radius - b.radius;
}

FreeMotionProbe::FreeMotionProbe(const SceneDescription& scene, const BodyTable& bodies,
                                 const UncertaintyModel& uncertainty)
    : uncertain_(uncertainty.bodies()), table_(scene.table.pose), tableHalf_(0.5 * scene.table.size) {
  isMovable_.assign(bodies.size(), 0);
  isRobot_.assign(bodies.size(), 0);
  const auto& links = scene.robotModel->links();
  for (std::size_t id = 0; id < bodies.size(); ++id) {
    const BodyInfo& b = bodies[static_cast<BodyId>(id)];
    if (b.role == BodyRole::Manipulatable || b.role == BodyRole::Target) {
      isMovable_[id] = 1;
      movable_.push_back(static_cast<BodyId>(id));
    }
    if (b.role != BodyRole::Robot || b.linkIndex < 0) continue;
    isRobot_[id] = 1;
    for (const CollisionShape& c : links[static_cast<std::size_t>(b.linkIndex)].collisions)
      robot_.push_back({static_cast<BodyId>(id), c.shape, c.origin});
  }
  for (std::size_t i = 0; i < uncertain_.size(); ++i) {
    objectShape_.push_back(scene.objects[static_cast<std::size_t>(bodies[uncertain_[i]].objectIndex)].shape);
    headingAxes_.push_back(uncertainty.headingAxis(i));
  }
}

FreeMotionProbe::Capsule FreeMotionProbe::grownObject(std::size_t i, const WorldState& state,
                                                      const UncertaintyRegion& region) const {
  // Trials draw x, y, yaw around U_E's mean and keep the state's height and tilt (sampleState).
  const PlanarGaussian& g = region.objects[i];
  Pose mean = state.bodies[static_cast<std::size_t>(uncertain_[i])].pose;
  setPlanarPose(mean, g.mean, headingAxes_[i]);
  Capsule c = bound(objectShape_[i], mean);
  // A yaw draw swings the capsule's ends about the vertical through its centre.
  const double swing = Vec3(c.halfAxis.x(), c.halfAxis.y(), 0.0).norm() *
                       std::min(kClearanceSigmas * g.sigma.z(), 3.14159265358979323846);
  c.radius += kClearanceSigmas * std::max(g.sigma.x(), g.sigma.y()) + swing + kClearanceMargin;
  return c;
}

bool FreeMotionProbe::settled(const WorldState& state, const UncertaintyRegion& region) const {
  for (BodyId id : movable_) {
    const Twist& t = state.bodies[static_cast<std::size_t>(id)].twist;
    if (!(t.linear.norm() < kRestSpeed) || !(t.angular.norm() < kRestAngularSpeed)) return false;
  }
  // A draw past the table's edge falls over many steps, which the settling steps would miss.
  const Mat3 toTable = table_.rotation().transpose();
  for (std::size_t i = 0; i < uncertain_.size(); ++i) {
    const Capsule c = grownObject(i, state, region);
    for (const Vec3& end : {Vec3(c.centre - c.halfAxis), Vec3(c.centre + c.halfAxis)}) {
      const Vec3 p = toTable * (end - table_.position);
      if (std::abs(p.x()) + c.radius > tableHalf_.x() || std::abs(p.y()) + c.radius > tableHalf_.y()) return false;
    }
  }
  return true;
}

bool FreeMotionProbe::atRest(const WorldState& state, double seconds) const {
  for (BodyId id : movable_) {
    const Twist& t = state.bodies[static_cast<std::size_t>(id)].twist;
    if (!(t.linear.norm() * seconds <= kDrift) || !(t.angular.norm() * seconds <= kYawDrift)) return false;
  }
  return true;
}

bool FreeMotionProbe::clear(const WorldState& state, const std::vector<Contact>& contacts,
                            const UncertaintyRegion& region) const {
  for (const Contact& c : contacts) {
    const auto a = static_cast<std::size_t>(c.a), b = static_cast<std::size_t>(c.b);
    if ((isRobot_[a] && isMovable_[b]) || (isRobot_[b] && isMovable_[a])) return false;
  }
  for (std::size_t i = 0; i < uncertain_.size(); ++i) {
    const Capsule object = grownObject(i, state, region);
    for (const RobotShape& r : robot_) {
      const Pose& link = state.bodies[static_cast<std::size_t>(r.body)].pose;
      const Pose placed(link.position + link.orientation * r.origin.position, link.orientation * r.origin.orientation);
      if (distance(bound(r.shape, placed), object) < 0.0) return false;
    }
  }
  return true;
}

}  // namespace kpmp
