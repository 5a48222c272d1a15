#include "core/types.h"

#include <algorithm>
#include <cmath>

namespace kpmp {
namespace {

constexpr double kPi = 3.14159265358979323846;

}  // namespace

Quat Pose::quatFromRpy(const Vec3& rpy) {
  const Quat q = Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) *
                 Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
                 Eigen::AngleAxisd(rpy.x(), Vec3::UnitX());
  return q.normalized();
}

Pose Pose::fromXyzRpy(const Vec3& xyz, const Vec3& rpy) { return Pose(xyz, quatFromRpy(rpy)); }

Vec3 Pose::rpy() const {
  const Mat3 r = orientation.normalized().toRotationMatrix();
  // R = Rz(yaw) Ry(pitch) Rx(roll): r(2,0) = -sin(pitch).
  const double sp = std::clamp(-r(2, 0), -1.0, 1.0);
  const double pitch = std::asin(sp);
  if (std::abs(sp) > 1.0 - 1e-12) {
    // Gimbal lock: roll and yaw turn about the same axis; put all of it into yaw.
    const double yaw = std::atan2(-r(0, 1), r(1, 1));
    return Vec3(0.0, pitch, yaw);
  }
  return Vec3(std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0)));
}

double Pose::yaw() const { return rpy().z(); }

Pose Pose::operator*(const Pose& other) const {
  return Pose(position + orientation * other.position, orientation * other.orientation);
}

Pose Pose::inverse() const {
  const Quat inv = orientation.conjugate();
  return Pose(-(inv * position), inv);
}

bool Box::contains(const Vec3& point, double margin) const {
  const Vec3 local = pose.orientation.conjugate() * (point - pose.position);
  return (local.array().abs() <= (halfExtents.array() + margin)).all();
}

bool Box::overlaps(const Box& other, double margin) const {
  // Separating-axis test for two oriented boxes (Ericson, Real-Time Collision Detection, 4.4.1),
  // working in this box's frame. An axis separates when the gap between the projections exceeds
  // `margin` (scaled by the axis length, because the cross-product axes are not unit vectors).
  const Mat3 ra = pose.rotation();
  const Mat3 rb = other.pose.rotation();
  const Mat3 r = ra.transpose() * rb;  // other's axes in this box's frame
  // The epsilon keeps near-parallel edge pairs from producing a spurious separating axis.
  const Mat3 absR = r.cwiseAbs().array() + 1e-12;
  const Vec3 t = ra.transpose() * (other.pose.position - pose.position);
  const Vec3& a = halfExtents;
  const Vec3& b = other.halfExtents;

  for (int i = 0; i < 3; ++i) {
    const double rA = a[i];
    const double rB = b.dot(absR.row(i));
    if (std::abs(t[i]) > rA + rB + margin) return false;
  }
  for (int j = 0; j < 3; ++j) {
    const double rA = a.dot(absR.col(j));
    const double rB = b[j];
    if (std::abs(t.dot(r.col(j))) > rA + rB + margin) return false;
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3;
    const int i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3;
      const int j2 = (j + 2) % 3;
      const double rA = a[i1] * absR(i2, j) + a[i2] * absR(i1, j);
      const double rB = b[j1] * absR(i, j2) + b[j2] * absR(i, j1);
      const double dist = std::abs(t[i2] * r(i1, j) - t[i1] * r(i2, j));
      const double axisLength = std::sqrt(std::max(0.0, 1.0 - r(i, j) * r(i, j)));
      if (dist > rA + rB + margin * axisLength) return false;
    }
  }
  return true;
}

Vec3 Box::aabbHalfExtents() const { return pose.rotation().cwiseAbs() * halfExtents; }

const char* toString(ShapeType type) {
  switch (type) {
    case ShapeType::Box:
      return "box";
    case ShapeType::Cylinder:
      return "cylinder";
    case ShapeType::Sphere:
      return "sphere";
    case ShapeType::Capsule:
      return "capsule";
  }
  return "unknown";
}

Shape Shape::box(const Vec3& size) {
  Shape s;
  s.type = ShapeType::Box;
  s.size = size;
  return s;
}

Shape Shape::cylinder(double radius, double length) {
  Shape s;
  s.type = ShapeType::Cylinder;
  s.radius = radius;
  s.length = length;
  return s;
}

Shape Shape::sphere(double radius) {
  Shape s;
  s.type = ShapeType::Sphere;
  s.radius = radius;
  return s;
}

Shape Shape::capsule(double radius, double length) {
  Shape s;
  s.type = ShapeType::Capsule;
  s.radius = radius;
  s.length = length;
  return s;
}

Vec3 Shape::localHalfExtents() const {
  switch (type) {
    case ShapeType::Box:
      return size / 2.0;
    case ShapeType::Cylinder:
      return Vec3(radius, radius, length / 2.0);
    case ShapeType::Sphere:
      return Vec3(radius, radius, radius);
    case ShapeType::Capsule:
      return Vec3(radius, radius, length / 2.0 + radius);
  }
  return Vec3::Zero();
}

double Shape::volume() const {
  const double ball = 4.0 / 3.0 * kPi * radius * radius * radius;
  switch (type) {
    case ShapeType::Box:
      return size.x() * size.y() * size.z();
    case ShapeType::Cylinder:
      return kPi * radius * radius * length;
    case ShapeType::Sphere:
      return ball;
    case ShapeType::Capsule:
      return kPi * radius * radius * length + ball;
  }
  return 0.0;
}

Mat3 Shape::inertia(double mass) const {
  const double r2 = radius * radius;
  const double h = length;
  Vec3 d = Vec3::Zero();
  switch (type) {
    case ShapeType::Box: {
      const Vec3 s2 = size.cwiseProduct(size);
      d = mass / 12.0 * Vec3(s2.y() + s2.z(), s2.x() + s2.z(), s2.x() + s2.y());
      break;
    }
    case ShapeType::Cylinder: {
      const double ixx = mass * (3.0 * r2 + h * h) / 12.0;
      d = Vec3(ixx, ixx, mass * r2 / 2.0);
      break;
    }
    case ShapeType::Sphere:
      d = Vec3::Constant(0.4 * mass * r2);
      break;
    case ShapeType::Capsule: {
      // Mass split by volume between the cylinder and the two hemispheres; each hemisphere's
      // inertia is moved to the capsule centre with the parallel-axis theorem
      // (its centroid sits 3r/8 from its flat face).
      const double vCyl = kPi * r2 * h;
      const double vBall = 4.0 / 3.0 * kPi * r2 * radius;
      const double total = vCyl + vBall;
      const double mCyl = total > 0.0 ? mass * vCyl / total : mass;
      const double mBall = mass - mCyl;
      const double ixx = mCyl * (h * h / 12.0 + r2 / 4.0) +
                         mBall * (0.4 * r2 + h * h / 4.0 + 3.0 * h * radius / 8.0);
      const double izz = mCyl * r2 / 2.0 + mBall * 0.4 * r2;
      d = Vec3(ixx, ixx, izz);
      break;
    }
  }
  return d.asDiagonal();
}

}  // namespace kpmp
