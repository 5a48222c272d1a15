// Small geometric value types used everywhere in kpmp. SI units, right-handed frames, z up.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace kpmp {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;
using Mat3 = Eigen::Matrix3d;

/// A rigid transform: position (m) and unit quaternion. Composes like a frame: a * b maps b's frame
/// into a's parent frame.
struct Pose {
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();

  Pose() = default;
  Pose(const Vec3& p, const Quat& q) : position(p), orientation(q) {}

  /// Roll-pitch-yaw (rad) as in URDF: R = Rz(yaw) * Ry(pitch) * Rx(roll).
  static Pose fromXyzRpy(const Vec3& xyz, const Vec3& rpy);
  static Quat quatFromRpy(const Vec3& rpy);
  /// Roll, pitch, yaw (rad) of the orientation, URDF convention.
  Vec3 rpy() const;
  double yaw() const;

  Pose operator*(const Pose& other) const;
  Vec3 operator*(const Vec3& point) const { return position + orientation * point; }
  Pose inverse() const;
  Mat3 rotation() const { return orientation.toRotationMatrix(); }
};

/// Linear (m/s) and angular (rad/s) velocity, both in the world frame.
struct Twist {
  Vec3 linear = Vec3::Zero();
  Vec3 angular = Vec3::Zero();
};

/// An oriented box: centre pose and half extents (m) along the box's own axes.
/// An axis-aligned box is one whose pose has identity orientation.
struct Box {
  Pose pose;
  Vec3 halfExtents = Vec3::Zero();

  bool contains(const Vec3& point, double margin = 0.0) const;
  /// Separating-axis test between two oriented boxes; touching counts as overlap.
  bool overlaps(const Box& other, double margin = 0.0) const;
  /// Half extents of the world-axis-aligned box that bounds this one.
  Vec3 aabbHalfExtents() const;
};

enum class ShapeType { Box, Cylinder, Sphere, Capsule };

const char* toString(ShapeType type);

/// A collision primitive, centred on its frame. Cylinders and capsules lie along their local z.
struct Shape {
  ShapeType type = ShapeType::Box;
  Vec3 size = Vec3::Zero();  ///< full box size (m); only for Box
  double radius = 0.0;       ///< m; Cylinder, Sphere, Capsule
  double length = 0.0;       ///< m; Cylinder and Capsule (capsule: cylinder part only)

  static Shape box(const Vec3& size);
  static Shape cylinder(double radius, double length);
  static Shape sphere(double radius);
  static Shape capsule(double radius, double length);

  /// Half extents of the shape's bounding box in its own frame.
  Vec3 localHalfExtents() const;
  double volume() const;
  /// Inertia tensor (kg m^2) about the centre of mass, in the shape's frame, for a uniform solid.
  Mat3 inertia(double mass) const;
};

}  // namespace kpmp
