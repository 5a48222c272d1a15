#include "planner/self_clearance.h"

#include <ccd/ccd.h>

#include <cmath>

namespace kpmp {
namespace {

/// One primitive placed in the world, grown by `grow` in every direction (its Minkowski sum with
/// a ball), as libccd's support-function object.
struct Placed {
  const Shape* shape;
  Vec3 centre;
  Mat3 rotation;
  double grow;
};

double sign(double v) { return v < 0.0 ? -1.0 : 1.0; }

Vec3 localSupport(const Shape& s, const Vec3& d) {
  switch (s.type) {
    case ShapeType::Box:
      return {sign(d.x()) * 0.5 * s.size.x(), sign(d.y()) * 0.5 * s.size.y(), sign(d.z()) * 0.5 * s.size.z()};
    case ShapeType::Cylinder: {
      const double r = std::hypot(d.x(), d.y());
      const Vec3 rim = r > 1e-12 ? Vec3(s.radius * d.x() / r, s.radius * d.y() / r, 0.0) : Vec3::Zero();
      return rim + Vec3(0.0, 0.0, sign(d.z()) * 0.5 * s.length);
    }
    case ShapeType::Sphere: return s.radius * d.normalized();
    case ShapeType::Capsule: return s.radius * d.normalized() + Vec3(0.0, 0.0, sign(d.z()) * 0.5 * s.length);
  }
  return Vec3::Zero();
}

void support(const void* object, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const Placed& p = *static_cast<const Placed*>(object);
  Vec3 d(dir->v[0], dir->v[1], dir->v[2]);
  const double n = d.norm();
  if (n > 0.0) d /= n;
  const Vec3 v = p.centre + p.rotation * localSupport(*p.shape, p.rotation.transpose() * d) + p.grow * d;
  ccdVec3Set(out, v.x(), v.y(), v.z());
}

void centre(const void* object, ccd_vec3_t* out) {
  const Placed& p = *static_cast<const Placed*>(object);
  ccdVec3Set(out, p.centre.x(), p.centre.y(), p.centre.z());
}

Placed place(const CollisionShape& c, const Pose& body, double grow) {
  const Pose world = body * c.origin;
  return {&c.shape, world.position, world.orientation.toRotationMatrix(), grow};
}

}  // namespace

SelfClearance::SelfClearance(const RobotModel& robot, const BodyTable& bodies,
                             std::vector<std::pair<BodyId, BodyId>> pairs, double margin, const WorldState& start)
    : margin_(margin), shapes_(bodies.size()) {
  for (std::size_t id = 0; id < bodies.size(); ++id) {
    const int link = bodies[static_cast<BodyId>(id)].linkIndex;
    if (link >= 0) shapes_[id] = robot.links()[static_cast<std::size_t>(link)].collisions;
  }
  for (const auto& [a, b] : pairs)
    if (!shapes_[static_cast<std::size_t>(a)].empty() && !shapes_[static_cast<std::size_t>(b)].empty() &&
        !closer(a, b, start))
      pairs_.emplace_back(a, b);
}

bool SelfClearance::violated(const WorldState& state) const {
  for (const auto& [a, b] : pairs_)
    if (closer(a, b, state)) return true;
  return false;
}

bool SelfClearance::closer(BodyId a, BodyId b, const WorldState& state) const {
  const Pose& pa = state.bodies[static_cast<std::size_t>(a)].pose;
  const Pose& pb = state.bodies[static_cast<std::size_t>(b)].pose;
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = support;
  ccd.support2 = support;
  ccd.center1 = centre;
  ccd.center2 = centre;
  ccd.max_iterations = 100;
  for (const CollisionShape& ca : shapes_[static_cast<std::size_t>(a)]) {
    const Vec3 centreA = pa * ca.origin.position;
    const double reachA = ca.shape.localHalfExtents().norm() + margin_;
    for (const CollisionShape& cb : shapes_[static_cast<std::size_t>(b)]) {
      // Most pairs are far apart, which their bounding spheres tell without GJK.
      const double reach = reachA + cb.shape.localHalfExtents().norm();
      if ((centreA - pb * cb.origin.position).squaredNorm() > reach * reach) continue;
      // The margin is shared by both shapes.
      const Placed sa = place(ca, pa, 0.5 * margin_);
      const Placed sb = place(cb, pb, 0.5 * margin_);
      if (ccdGJKIntersect(&sa, &sb, &ccd)) return true;
    }
  }
  return false;
}

}  // namespace kpmp
