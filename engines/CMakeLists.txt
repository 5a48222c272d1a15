# Physics backends. Each subfolder is one engine target exposing a single factory function;
# kpmp::engines collects the ones that were found into the built-in registry.
set(KPMP_ENGINES "")
set(_engine_defs "")
set(_engine_libs "")

if(KPMP_WITH_ODE)
  pkg_check_modules(ODE IMPORTED_TARGET ode)
  if(ODE_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ode/CMakeLists.txt)
    add_subdirectory(ode)
    list(APPEND KPMP_ENGINES ode)
    list(APPEND _engine_defs KPMP_HAVE_ODE=1)
    list(APPEND _engine_libs kpmp::engine_ode)
  endif()
endif()

if(KPMP_WITH_BULLET)
  # Debian's installed CMake config for Bullet is broken; its float64 pkg-config file works.
  pkg_check_modules(BULLET64 IMPORTED_TARGET bullet-float64)
  if(BULLET64_FOUND AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bullet/CMakeLists.txt)
    add_subdirectory(bullet)
    list(APPEND KPMP_ENGINES bullet)
    list(APPEND _engine_defs KPMP_HAVE_BULLET=1)
    list(APPEND _engine_libs kpmp::engine_bullet)
  endif()
endif()

kpmp_add_library(kpmp_engines kpmp::engines
  SOURCES builtin.cpp
  PUBLIC_LIBS kpmp::core
  PRIVATE_LIBS ${_engine_libs})
target_compile_definitions(kpmp_engines PRIVATE ${_engine_defs})
set(KPMP_ENGINES "${KPMP_ENGINES}" PARENT_SCOPE)
