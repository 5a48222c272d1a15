// The list of bodies every engine builds from a scene, in one order shared by all engines, so a
// BodyId and a WorldState mean the same thing in ODE, Bullet and the mock world.
#pragma once

#include <string>
#include <vector>

#include "core/scene.h"
#include "core/world_state.h"

namespace kpmp {

struct BodyInfo {
  std::string name;      ///< scene object name, "table", or the URDF link name
  BodyRole role = BodyRole::Fixed;
  bool isStatic = false; ///< table, fixed objects and the robot's root link
  int objectIndex = -1;  ///< index into SceneDescription::objects, or -1
  int linkIndex = -1;    ///< index into RobotModel::links(), or -1
};

/// Order: 0 = table; then scene objects in file order; then robot links that are not pure
/// frames, in RobotModel::links() order.
class BodyTable {
 public:
  explicit BodyTable(const SceneDescription& scene);

  std::size_t size() const { return bodies_.size(); }
  const BodyInfo& operator[](BodyId id) const { return bodies_.at(static_cast<std::size_t>(id)); }
  const std::vector<BodyInfo>& all() const { return bodies_; }
  /// BodyId by name, or -1.
  BodyId find(const std::string& name) const;
  BodyId table() const { return 0; }
  BodyId target() const { return target_; }
  /// BodyId of a scene object / robot link, or -1.
  BodyId ofObject(int objectIndex) const;
  BodyId ofLink(int linkIndex) const;

 private:
  std::vector<BodyInfo> bodies_;
  std::vector<BodyId> objectToBody_;
  std::vector<BodyId> linkToBody_;
  BodyId target_ = -1;
};

/// The state a scene describes at rest: robot at its initial joints with the gripper at its
/// opening, every body at its declared pose, all velocities zero, time 0.
WorldState initialState(const SceneDescription& scene, const BodyTable& bodies);

}  // namespace kpmp
