// Engines by name. A registry is a plain value: the built-in one comes from engines/builtin.h,
// tests make their own (e.g. with the mock world). No global state.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/physics_world.h"

namespace kpmp {

using WorldFactory =
    std::function<std::unique_ptr<IPhysicsWorld>(SceneHandle scene, const PhysicsOptions&)>;

class EngineRegistry {
 public:
  /// Throws Error if the name is taken.
  void add(const std::string& name, WorldFactory factory);
  bool has(const std::string& name) const;
  std::vector<std::string> names() const;
  /// Throws Error naming the available engines for an unknown name.
  std::unique_ptr<IPhysicsWorld> make(const std::string& name, SceneHandle scene,
                                      const PhysicsOptions& options = {}) const;

 private:
  std::map<std::string, WorldFactory> factories_;
};

}  // namespace kpmp
