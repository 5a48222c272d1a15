// The engines compiled into this build, by name ("ode", "bullet").
#pragma once

#include <memory>
#include <string>

#include "core/engine_registry.h"

namespace kpmp {

/// A registry holding every engine this build was compiled with.
EngineRegistry builtinEngines();

/// builtinEngines().make(name, scene, options): throws Error for an unknown or absent engine.
std::unique_ptr<IPhysicsWorld> makeWorld(const std::string& name, SceneHandle scene,
                                         const PhysicsOptions& options = {});

}  // namespace kpmp
