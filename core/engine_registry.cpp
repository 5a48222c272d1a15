#include "core/engine_registry.h"

namespace kpmp {

void EngineRegistry::add(const std::string& name, WorldFactory factory) {
  if (!factory) throw Error("engine '" + name + "': empty factory");
  if (!factories_.emplace(name, std::move(factory)).second)
    throw Error("engine '" + name + "' is registered twice");
}

bool EngineRegistry::has(const std::string& name) const { return factories_.count(name) != 0; }

std::vector<std::string> EngineRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& entry : factories_) out.push_back(entry.first);
  return out;
}

std::unique_ptr<IPhysicsWorld> EngineRegistry::make(const std::string& name, SceneHandle scene,
                                                    const PhysicsOptions& options) const {
  auto it = factories_.find(name);
  if (it == factories_.end()) {
    std::string list;
    for (const auto& entry : factories_) list += (list.empty() ? "" : ", ") + entry.first;
    throw Error("unknown or not compiled engine '" + name + "'; available: " +
                (list.empty() ? "none" : list));
  }
  if (!scene) throw Error("engine '" + name + "': no scene");
  return it->second(std::move(scene), options);
}

}  // namespace kpmp
