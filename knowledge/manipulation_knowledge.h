// K_m, the output of the reasoning process (paper Alg. 1), as plain data the planner consumes.
// Built by knowledge/reasoner.h from the ontology and rules, or by hand in tests.
#pragma once

#include <string>
#include <vector>

#include "core/types.h"

namespace kpmp {

/// Where the gripper may touch one manipulatable object. The box is in the OBJECT's frame
/// (centre pose relative to the object's pose), so it moves with the object when pushed.
struct ManipulationRegion {
  Box box;
  std::string rule;  ///< which rule produced it, e.g. "tall_thin_below_com"
};

struct ObjectKnowledge {
  std::string name;       ///< scene object name
  std::string objectClass;  ///< ontology class it was classified as
  std::vector<ManipulationRegion> regions;  ///< empty for fixed objects (never touch)
};

struct ManipulationKnowledge {
  Box targetRegion;                           ///< world frame (TRgn)
  std::string targetRegionRule;
  std::vector<std::string> objectsInTargetRegion;  ///< carry pose uncertainty; target included
  std::vector<ObjectKnowledge> objects;        ///< one entry per scene object, scene order

  const ObjectKnowledge* find(const std::string& name) const {
    for (const auto& o : objects)
      if (o.name == name) return &o;
    return nullptr;
  }
  bool inTargetRegion(const std::string& name) const {
    for (const auto& n : objectsInTargetRegion)
      if (n == name) return true;
    return false;
  }
};

}  // namespace kpmp
