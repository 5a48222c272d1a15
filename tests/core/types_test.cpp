#include <catch2/catch.hpp>

#include <cmath>

#include "core/types.h"

using namespace kpmp;

namespace {

constexpr double kPi = 3.14159265358979323846;

bool near(const Vec3& a, const Vec3& b, double tol = 1e-12) { return (a - b).norm() <= tol; }

Box box(const Vec3& centre, const Vec3& half, const Quat& q = Quat::Identity()) {
  Box b;
  b.pose = Pose(centre, q);
  b.halfExtents = half;
  return b;
}

}  // namespace

TEST_CASE("rpy follows the URDF convention Rz(yaw) Ry(pitch) Rx(roll)", "[types]") {
  const Pose yaw90 = Pose::fromXyzRpy(Vec3(1, 2, 3), Vec3(0, 0, kPi / 2));
  CHECK(near(yaw90 * Vec3(1, 0, 0), Vec3(1, 3, 3)));
  const Pose pitch90 = Pose::fromXyzRpy(Vec3::Zero(), Vec3(0, kPi / 2, 0));
  CHECK(near(pitch90.rotation() * Vec3::UnitZ(), Vec3::UnitX()));
  const Pose roll90 = Pose::fromXyzRpy(Vec3::Zero(), Vec3(kPi / 2, 0, 0));
  CHECK(near(roll90.rotation() * Vec3::UnitY(), Vec3::UnitZ()));

  // Roll is applied first (innermost), yaw last.
  const Vec3 rpy(0.3, -0.4, 1.1);
  const Mat3 expected =
      (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
       Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
          .toRotationMatrix();
  CHECK((Pose::quatFromRpy(rpy).toRotationMatrix() - expected).norm() < 1e-12);
}

TEST_CASE("rpy round-trips away from gimbal lock and stays valid at it", "[types]") {
  for (const Vec3& rpy : {Vec3(0.1, 0.2, 0.3), Vec3(-2.5, 1.2, -3.0), Vec3(3.0, -1.5, 0.0)}) {
    const Pose p = Pose::fromXyzRpy(Vec3::Zero(), rpy);
    CHECK(near(p.rpy(), rpy, 1e-9));
    CHECK(p.yaw() == Approx(rpy.z()).margin(1e-9));
  }
  // At pitch = 90 deg only roll - yaw is defined; the returned angles must rebuild the rotation.
  const Pose locked = Pose::fromXyzRpy(Vec3::Zero(), Vec3(0.4, kPi / 2, 0.1));
  const Quat rebuilt = Pose::quatFromRpy(locked.rpy());
  CHECK((rebuilt.toRotationMatrix() - locked.rotation()).norm() < 1e-7);
}

TEST_CASE("Pose composition and inverse", "[types]") {
  const Pose a = Pose::fromXyzRpy(Vec3(1, 0, 0), Vec3(0, 0, kPi / 2));
  const Pose b = Pose::fromXyzRpy(Vec3(0, 2, 0), Vec3(0, 0, 0));
  // b's origin, seen from a's parent: a's frame is turned 90 deg, so b's +y is the parent's -x.
  CHECK(near((a * b).position, Vec3(-1, 0, 0)));
  const Vec3 p(0.3, -0.2, 0.9);
  CHECK(near((a * b) * p, a * (b * p)));
  const Pose c = Pose::fromXyzRpy(Vec3(0.5, -1, 2), Vec3(0.3, 0.2, -0.7));
  const Pose id = c * c.inverse();
  CHECK(id.position.norm() < 1e-12);
  CHECK(id.orientation.angularDistance(Quat::Identity()) < 1e-12);
  CHECK(near(c.inverse() * (c * p), p));
}

TEST_CASE("Box contains points inside, on the surface and within the margin", "[types]") {
  const Box b =
      box(Vec3(1, 1, 1), Vec3(0.5, 0.2, 0.1), Quat(Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ())));
  // Rotated 90 deg about z: the long side runs along world y.
  CHECK(b.contains(Vec3(1, 1.45, 1)));
  CHECK_FALSE(b.contains(Vec3(1.45, 1, 1)));
  CHECK(b.contains(Vec3(1.15, 1.45, 1.05)));
  // A point exactly on the surface (corner) of an axis-aligned box is inside.
  CHECK(box(Vec3(1, 1, 1), Vec3(0.5, 0.25, 0.125)).contains(Vec3(1.5, 1.25, 1.125)));
  CHECK_FALSE(box(Vec3(1, 1, 1), Vec3(0.5, 0.25, 0.125)).contains(Vec3(1.5, 1.25, 1.126)));
  CHECK_FALSE(b.contains(Vec3(1, 1.55, 1)));
  CHECK(b.contains(Vec3(1, 1.55, 1), 0.06));
}

TEST_CASE("Box overlaps: separated, touching, margin and a rotated case", "[types]") {
  const Box a = box(Vec3::Zero(), Vec3(0.5, 0.5, 0.5));
  CHECK(a.overlaps(box(Vec3(0.9, 0, 0), Vec3(0.5, 0.5, 0.5))));
  CHECK(a.overlaps(box(Vec3(1.0, 0, 0), Vec3(0.5, 0.5, 0.5))));  // touching counts
  CHECK_FALSE(a.overlaps(box(Vec3(1.01, 0, 0), Vec3(0.5, 0.5, 0.5))));
  CHECK(a.overlaps(box(Vec3(1.01, 0, 0), Vec3(0.5, 0.5, 0.5)), 0.02));
  CHECK_FALSE(a.overlaps(box(Vec3(1.01, 0, 0), Vec3(0.5, 0.5, 0.5)), 0.005));

  // A cube turned 45 deg about z has a corner at 0.707 along x: its bounding box reaches the
  // other cube's face but the cube itself does not, edge against edge after a second turn.
  const Quat yaw45(Eigen::AngleAxisd(kPi / 4, Vec3::UnitZ()));
  const Box turned = box(Vec3(1.15, 0, 0), Vec3(0.5, 0.5, 0.5), yaw45);
  CHECK(turned.aabbHalfExtents().x() == Approx(std::sqrt(0.5)));
  CHECK(a.overlaps(turned));  // corner 1.15 - 0.707 = 0.443 < 0.5
  const Box farther = box(Vec3(1.25, 0, 0), Vec3(0.5, 0.5, 0.5), yaw45);
  CHECK_FALSE(a.overlaps(farther));  // 1.25 - 0.707 = 0.543 > 0.5
  CHECK(farther.overlaps(a) == a.overlaps(farther));

  // Edge against edge: e1's vertical edge points at +x (x = 0.707), e2's edge along y points at
  // -x (x = cx - 0.707). Only the cross product of the two edge directions (world x, a face axis
  // of neither box) separates them, so this exercises the nine edge-edge axes.
  const Quat pitch45(Eigen::AngleAxisd(kPi / 4, Vec3::UnitY()));
  const Box e1 = box(Vec3::Zero(), Vec3(0.5, 0.5, 0.5), yaw45);
  const double contact = 2.0 * std::sqrt(0.5);
  CHECK_FALSE(e1.overlaps(box(Vec3(contact + 0.01, 0, 0), Vec3(0.5, 0.5, 0.5), pitch45)));
  CHECK(e1.overlaps(box(Vec3(contact - 0.01, 0, 0), Vec3(0.5, 0.5, 0.5), pitch45)));
  CHECK(e1.overlaps(box(Vec3(contact + 0.01, 0, 0), Vec3(0.5, 0.5, 0.5), pitch45), 0.02));
}

TEST_CASE("Box aabbHalfExtents of a rotated box", "[types]") {
  const Box b =
      box(Vec3(3, 2, 1), Vec3(0.3, 0.1, 0.2), Quat(Eigen::AngleAxisd(kPi / 2, Vec3::UnitX())));
  CHECK(near(b.aabbHalfExtents(), Vec3(0.3, 0.2, 0.1), 1e-12));
}

TEST_CASE("Shape bounding boxes and volumes", "[types]") {
  CHECK(near(Shape::box(Vec3(1, 2, 3)).localHalfExtents(), Vec3(0.5, 1, 1.5)));
  CHECK(near(Shape::cylinder(0.1, 0.4).localHalfExtents(), Vec3(0.1, 0.1, 0.2)));
  CHECK(near(Shape::sphere(0.3).localHalfExtents(), Vec3(0.3, 0.3, 0.3)));
  CHECK(near(Shape::capsule(0.1, 0.4).localHalfExtents(), Vec3(0.1, 0.1, 0.3)));

  CHECK(Shape::box(Vec3(1, 2, 3)).volume() == Approx(6.0));
  CHECK(Shape::cylinder(0.1, 0.4).volume() == Approx(kPi * 0.01 * 0.4));
  CHECK(Shape::sphere(0.3).volume() == Approx(4.0 / 3.0 * kPi * 0.027));
  CHECK(Shape::capsule(0.1, 0.4).volume() == Approx(kPi * 0.01 * 0.4 + 4.0 / 3.0 * kPi * 0.001));
  CHECK(std::string(toString(ShapeType::Box)) == "box");
  CHECK(std::string(toString(ShapeType::Cylinder)) == "cylinder");
  CHECK(std::string(toString(ShapeType::Sphere)) == "sphere");
  CHECK(std::string(toString(ShapeType::Capsule)) == "capsule");
}

TEST_CASE("Shape inertia of uniform solids matches the textbook formulas", "[types]") {
  const Mat3 box = Shape::box(Vec3(0.1, 0.2, 0.3)).inertia(2.0);
  CHECK(box(0, 0) == Approx(2.0 / 12.0 * (0.04 + 0.09)));
  CHECK(box(1, 1) == Approx(2.0 / 12.0 * (0.01 + 0.09)));
  CHECK(box(2, 2) == Approx(2.0 / 12.0 * (0.01 + 0.04)));
  CHECK(box(0, 1) == 0.0);

  const Mat3 cyl = Shape::cylinder(0.1, 0.4).inertia(3.0);
  CHECK(cyl(0, 0) == Approx(3.0 * (3 * 0.01 + 0.16) / 12.0));
  CHECK(cyl(1, 1) == Approx(cyl(0, 0)));
  CHECK(cyl(2, 2) == Approx(3.0 * 0.01 / 2.0));

  const Mat3 sph = Shape::sphere(0.2).inertia(5.0);
  CHECK(sph(0, 0) == Approx(0.4 * 5.0 * 0.04));
  CHECK(sph(2, 2) == Approx(sph(0, 0)));

  // A capsule with no cylinder part is a sphere.
  const Mat3 ball = Shape::capsule(0.2, 0.0).inertia(5.0);
  CHECK((ball - sph).norm() < 1e-15);
}

TEST_CASE("Capsule inertia agrees with numerical integration", "[types]") {
  const double r = 0.05;
  const double h = 0.2;
  const double mass = 1.5;
  const Shape capsule = Shape::capsule(r, h);
  // Midpoint rule on a grid over the bounding box; a point is inside when its distance to the
  // axis segment is at most r.
  const int n = 80;
  const Vec3 half = capsule.localHalfExtents();
  double count = 0.0;
  double ixx = 0.0;
  double izz = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 p(-half.x() + (i + 0.5) * 2 * half.x() / n,
                     -half.y() + (j + 0.5) * 2 * half.y() / n,
                     -half.z() + (k + 0.5) * 2 * half.z() / n);
        const double zc = std::clamp(p.z(), -h / 2, h / 2);
        if ((p - Vec3(0, 0, zc)).norm() > r) continue;
        count += 1.0;
        ixx += p.y() * p.y() + p.z() * p.z();
        izz += p.x() * p.x() + p.y() * p.y();
      }
  const double cell = 8 * half.x() * half.y() * half.z() / (double(n) * n * n);
  CHECK(count * cell == Approx(capsule.volume()).epsilon(0.01));
  const Mat3 I = capsule.inertia(mass);
  CHECK(I(0, 0) == Approx(mass * ixx / count).epsilon(0.01));
  CHECK(I(1, 1) == Approx(I(0, 0)));
  CHECK(I(2, 2) == Approx(mass * izz / count).epsilon(0.01));
}
