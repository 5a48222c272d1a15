#include "engines/builtin.h"

#if KPMP_HAVE_ODE
#include "engines/ode/ode_world.h"
#endif
#if KPMP_HAVE_BULLET
#include "engines/bullet/bullet_world.h"
#endif

namespace kpmp {

EngineRegistry builtinEngines() {
  EngineRegistry registry;
#if KPMP_HAVE_ODE
  registry.add("ode", &makeOdeWorld);
#endif
#if KPMP_HAVE_BULLET
  registry.add("bullet", &makeBulletWorld);
#endif
  return registry;
}

std::unique_ptr<IPhysicsWorld> makeWorld(const std::string& name, SceneHandle scene,
                                         const PhysicsOptions& options) {
  return builtinEngines().make(name, std::move(scene), options);
}

}  // namespace kpmp
