#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <limits>
#include <vector>

#include "core/world_state.h"

using namespace kpmp;

namespace {

WorldState sample() {
  WorldState s;
  s.time = 1.25;
  s.q = {0.1, -0.2, 0.3, -0.4, 0.5, -0.6, 0.7};
  s.qd = {0.01, 0.02, 0.03, 0.04, 0.05, 0.06, 0.07};
  s.fingers = {0.04, 0.04};
  s.fingersVel = {0.0, -0.001};
  for (int i = 0; i < 3; ++i) {
    BodyState b;
    b.pose = Pose(Vec3(0.1 * i, 0.2, 0.75 + i), Quat(Eigen::AngleAxisd(0.3 * i, Vec3(0, 0, 1))));
    b.twist.linear = Vec3(0.01 * i, -0.02, 0.003);
    b.twist.angular = Vec3(0.0, 0.1 * i, -0.05);
    s.bodies.push_back(b);
  }
  return s;
}

double flipLowBit(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  bits ^= 1u;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

// Every double of a state, addressed so that tests can perturb each one in turn.
std::vector<std::function<double&(WorldState&)>> allFields(const WorldState& shape) {
  std::vector<std::function<double&(WorldState&)>> f;
  f.push_back([](WorldState& s) -> double& { return s.time; });
  for (std::size_t i = 0; i < shape.q.size(); ++i)
    f.push_back([i](WorldState& s) -> double& { return s.q[i]; });
  for (std::size_t i = 0; i < shape.qd.size(); ++i)
    f.push_back([i](WorldState& s) -> double& { return s.qd[i]; });
  for (std::size_t i = 0; i < shape.fingers.size(); ++i)
    f.push_back([i](WorldState& s) -> double& { return s.fingers[i]; });
  for (std::size_t i = 0; i < shape.fingersVel.size(); ++i)
    f.push_back([i](WorldState& s) -> double& { return s.fingersVel[i]; });
  for (std::size_t b = 0; b < shape.bodies.size(); ++b)
    for (int k = 0; k < 3; ++k) {
      f.push_back([b, k](WorldState& s) -> double& { return s.bodies[b].pose.position[k]; });
      f.push_back([b, k](WorldState& s) -> double& { return s.bodies[b].twist.linear[k]; });
      f.push_back([b, k](WorldState& s) -> double& { return s.bodies[b].twist.angular[k]; });
    }
  for (std::size_t b = 0; b < shape.bodies.size(); ++b)
    for (int k = 0; k < 4; ++k)
      f.push_back(
          [b, k](WorldState& s) -> double& { return s.bodies[b].pose.orientation.coeffs()[k]; });
  return f;
}

}  // namespace

TEST_CASE("WorldState hash is stable across copies and calls", "[world_state]") {
  const WorldState a = sample();
  const WorldState b = sample();
  CHECK(a.hash() == a.hash());
  CHECK(a.hash() == b.hash());
  CHECK(a.bitwiseEqual(b));
  WorldState c = a;
  CHECK(c.hash() == a.hash());
  CHECK(hashToString(a.hash()).size() == 16);
}

TEST_CASE("WorldState hash matches an independent FNV-1a of the documented field order",
          "[world_state]") {
  // Golden values from a separate Python implementation: FNV-1a 64 over little-endian doubles,
  // each vector prefixed by its length as uint64, bodies as position, w x y z, linear, angular.
  // A change here means every golden hash in the project changes too.
  CHECK(hashToString(WorldState{}.hash()) == "902dca9c47fa0dc3");
  WorldState s;
  s.time = 1.5;
  s.q = {0.5, -2.0};
  s.fingers = {0.04};
  BodyState b;
  b.pose.position = Vec3(1, 2, 3);
  b.twist.linear = Vec3(0.25, 0, 0);
  b.twist.angular = Vec3(0, 0, -1);
  s.bodies.push_back(b);
  CHECK(hashToString(s.hash()) == "ca452190861215ff");
}

TEST_CASE("WorldState hash and bitwiseEqual see a one-bit flip in every field", "[world_state]") {
  const WorldState base = sample();
  const auto fields = allFields(base);
  CHECK(fields.size() == 1 + 7 + 7 + 2 + 2 + 3 * (9 + 4));
  for (std::size_t i = 0; i < fields.size(); ++i) {
    INFO("field " << i);
    WorldState s = base;
    double& x = fields[i](s);
    x = flipLowBit(x);
    CHECK(s.hash() != base.hash());
    CHECK_FALSE(s.bitwiseEqual(base));
    CHECK_FALSE(base.bitwiseEqual(s));
  }
}

TEST_CASE("WorldState hash separates layouts with the same numbers", "[world_state]") {
  WorldState a;
  a.q = {1.0, 2.0};
  a.qd = {3.0};
  WorldState b;
  b.q = {1.0};
  b.qd = {2.0, 3.0};
  CHECK(a.hash() != b.hash());
  CHECK_FALSE(a.bitwiseEqual(b));

  WorldState c = sample();
  WorldState d = c;
  d.bodies.pop_back();
  CHECK(c.hash() != d.hash());
  CHECK_FALSE(c.bitwiseEqual(d));
}

TEST_CASE("WorldState compares bits: -0.0 differs from 0.0, NaN equals itself", "[world_state]") {
  WorldState a;
  a.time = 0.0;
  WorldState b;
  b.time = -0.0;
  CHECK(a.hash() != b.hash());
  CHECK_FALSE(a.bitwiseEqual(b));

  WorldState n = sample();
  n.q[3] = std::numeric_limits<double>::quiet_NaN();
  const WorldState m = n;
  CHECK(n.bitwiseEqual(m));
  CHECK(n.hash() == m.hash());
  CHECK_FALSE(n.allFinite());
}

TEST_CASE("WorldState allFinite checks every field", "[world_state]") {
  const WorldState base = sample();
  CHECK(base.allFinite());
  const auto fields = allFields(base);
  for (std::size_t i = 0; i < fields.size(); ++i) {
    INFO("field " << i);
    WorldState s = base;
    fields[i](s) = std::numeric_limits<double>::infinity();
    CHECK_FALSE(s.allFinite());
  }
}

TEST_CASE("hashToString prints 16 lowercase hex digits", "[world_state]") {
  CHECK(hashToString(0) == "0000000000000000");
  CHECK(hashToString(0xDEADBEEF12345678ULL) == "deadbeef12345678");
}
