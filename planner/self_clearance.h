// Self-clearance: whether two robot bodies that may collide come closer than a margin. Planning
// can keep this margin (validity.self_clearance, off by default) because an open-loop replay
// never follows the plan exactly: pushed objects load the arm a little differently in every
// execution, and the arm ends an edge about 1e-3 rad away from the planned joints (`kpmp execute`
// prints this drift). Tree growth picks, among the k controls, the one ending nearest p_rand, so
// when p_rand lies beyond a self-collision the kept edge is the one that grazed it, and such a
// plan self-collides in most replays. Engine-neutral: computed from the URDF's collision
// primitives at the link poses of a WorldState (libccd's GJK on the shapes grown by the margin).
#pragma once

#include <utility>
#include <vector>

#include "core/body_table.h"
#include "core/robot_model.h"
#include "core/world_state.h"

namespace kpmp {

class SelfClearance {
 public:
  /// `pairs`: the robot body pairs that may collide (each once). A pair already closer than
  /// `margin` in `start` is left out: the margin may not make the start itself invalid.
  SelfClearance(const RobotModel& robot, const BodyTable& bodies, std::vector<std::pair<BodyId, BodyId>> pairs,
                double margin, const WorldState& start);

  /// True when some checked pair is closer than the margin in `state`.
  bool violated(const WorldState& state) const;

 private:
  bool closer(BodyId a, BodyId b, const WorldState& state) const;

  double margin_ = 0.0;
  /// Per body: its collision primitives in the body (link) frame; empty for non-robot bodies.
  std::vector<std::vector<CollisionShape>> shapes_;
  /// The pairs checked: those of the constructor that the start keeps clear.
  std::vector<std::pair<BodyId, BodyId>> pairs_;
};

}  // namespace kpmp
