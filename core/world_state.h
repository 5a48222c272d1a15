// The engine-neutral, complete state of a world. A value: copy it, compare it, hash it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/types.h"

namespace kpmp {

/// Identifies a body of a world: an index into the world's BodyTable (see body_table.h).
using BodyId = int;

struct BodyState {
  Pose pose;    ///< world frame; the body frame is the shape/link frame, not the centre of mass
  Twist twist;  ///< world frame, of the body frame origin
};

/// Everything needed to continue a simulation: sim time, arm joint positions and velocities, the
/// gripper's finger positions and velocities, and the pose and twist of every body in BodyTable
/// order (static bodies included, so a state is self-describing).
struct WorldState {
  double time = 0.0;                 ///< s
  std::vector<double> q;             ///< rad, arm joints in RobotModel::armJoints() order
  std::vector<double> qd;            ///< rad/s
  std::vector<double> fingers;       ///< m, finger joints in RobotModel::fingerJoints() order
  std::vector<double> fingersVel;    ///< m/s
  std::vector<BodyState> bodies;     ///< indexed by BodyId

  /// FNV-1a over the bit patterns of every field in a fixed order. Equal hashes across runs mean
  /// bit-identical states; -0.0 and 0.0 hash differently on purpose (they are different bits).
  std::uint64_t hash() const;
  /// Bitwise equality of every field (NaN == NaN if the bits match).
  bool bitwiseEqual(const WorldState& other) const;
  /// True when every number is finite.
  bool allFinite() const;
};

/// 16 hex digits, the form printed by the CLI and benchmarks.
std::string hashToString(std::uint64_t hash);

}  // namespace kpmp
