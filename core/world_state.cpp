#include "core/world_state.h"

#include <cmath>
#include <cstdio>
#include <cstring>

namespace kpmp {
namespace {

struct Fnv1a {
  std::uint64_t value = 1469598103934665603ULL;
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      value ^= p[i];
      value *= 1099511628211ULL;
    }
  }
  void number(double x) { bytes(&x, sizeof x); }
  void count(std::size_t n) {
    const std::uint64_t v = n;
    bytes(&v, sizeof v);
  }
  void vector(const std::vector<double>& v) {
    count(v.size());
    for (double x : v) number(x);
  }
  void vec3(const Vec3& v) {
    number(v.x());
    number(v.y());
    number(v.z());
  }
};

bool sameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool sameBits(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!sameBits(a[i], b[i])) return false;
  return true;
}

bool sameBits(const Vec3& a, const Vec3& b) {
  return sameBits(a.x(), b.x()) && sameBits(a.y(), b.y()) && sameBits(a.z(), b.z());
}

bool finite(const Vec3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

}  // namespace

std::uint64_t WorldState::hash() const {
  Fnv1a h;
  h.number(time);
  h.vector(q);
  h.vector(qd);
  h.vector(fingers);
  h.vector(fingersVel);
  h.count(bodies.size());
  for (const auto& b : bodies) {
    h.vec3(b.pose.position);
    h.number(b.pose.orientation.w());
    h.number(b.pose.orientation.x());
    h.number(b.pose.orientation.y());
    h.number(b.pose.orientation.z());
    h.vec3(b.twist.linear);
    h.vec3(b.twist.angular);
  }
  return h.value;
}

bool WorldState::bitwiseEqual(const WorldState& o) const {
  if (!sameBits(time, o.time) || !sameBits(q, o.q) || !sameBits(qd, o.qd) ||
      !sameBits(fingers, o.fingers) || !sameBits(fingersVel, o.fingersVel) ||
      bodies.size() != o.bodies.size())
    return false;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const auto& a = bodies[i];
    const auto& b = o.bodies[i];
    if (!sameBits(a.pose.position, b.pose.position) ||
        !sameBits(a.pose.orientation.coeffs()[0], b.pose.orientation.coeffs()[0]) ||
        !sameBits(a.pose.orientation.coeffs()[1], b.pose.orientation.coeffs()[1]) ||
        !sameBits(a.pose.orientation.coeffs()[2], b.pose.orientation.coeffs()[2]) ||
        !sameBits(a.pose.orientation.coeffs()[3], b.pose.orientation.coeffs()[3]) ||
        !sameBits(a.twist.linear, b.twist.linear) || !sameBits(a.twist.angular, b.twist.angular))
      return false;
  }
  return true;
}

bool WorldState::allFinite() const {
  if (!std::isfinite(time)) return false;
  for (const auto* v : {&q, &qd, &fingers, &fingersVel})
    for (double x : *v)
      if (!std::isfinite(x)) return false;
  for (const auto& b : bodies) {
    if (!finite(b.pose.position) || !finite(b.twist.linear) || !finite(b.twist.angular) ||
        !std::isfinite(b.pose.orientation.w()) || !finite(b.pose.orientation.vec()))
      return false;
  }
  return true;
}

std::string hashToString(std::uint64_t hash) {
  char buffer[17];
  std::snprintf(buffer, sizeof buffer, "%016llx", static_cast<unsigned long long>(hash));
  return buffer;
}

}  // namespace kpmp
