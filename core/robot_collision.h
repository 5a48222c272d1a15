// Which robot link pairs never collide, one rule for every engine, so a plan made in one engine
// meets the same self-contacts when executed in another.
#pragma once

#include <vector>

#include "core/body_table.h"
#include "core/scene.h"

namespace kpmp {

/// An n x n matrix over BodyTable ids (n = bodies.size(), row-major; 1 = the pair never
/// collides). Links welded by fixed joints form one rigid group; a group never collides with
/// itself or with a group it is joined to by a joint; the gripper (the group of the last arm
/// joint's child and every group below it) never collides with itself. Pairs that are not both
/// robot bodies are 0.
std::vector<char> robotSelfCollisionExclusions(const SceneDescription& scene,
                                               const BodyTable& bodies);

}  // namespace kpmp
