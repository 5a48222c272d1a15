# kpmp::planner: OMPL glue, the knowledge-based validity checker, R_goal, pose uncertainty, the
# confidence index, KRRT, the OMPL baselines, plan files and plan execution. OMPL stays private:
# the public facade (plan_run.h) includes no OMPL header.
find_package(ompl REQUIRED)
# Debian's omplConfig.cmake lists Boost .so dev links that are not installed; libompl itself
# carries its Boost dependencies, so link it alone.
find_library(KPMP_OMPL_LIBRARY NAMES ompl HINTS ${OMPL_LIBRARY_DIRS} REQUIRED)
find_package(nlohmann_json REQUIRED)
# libccd: GJK on the robot's collision primitives for validity.self_clearance (self_clearance.cpp).
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)
kpmp_add_library(kpmp_planner kpmp::planner
  SOURCES
    validity.cpp
    self_clearance.cpp
    uncertainty.cpp
    separated_draw.cpp
    goal_region.cpp
    pose_sampler.cpp
    push_sampler.cpp
    approach_clearance.cpp
    worker_pool.cpp
    context.cpp
    free_motion.cpp
    ompl_glue.cpp
    krrt.cpp
    plan_run.cpp
    plan_io.cpp
    execute.cpp
  PUBLIC_LIBS
    kpmp::core
    Threads::Threads
  PRIVATE_LIBS
    ${KPMP_OMPL_LIBRARY}
    nlohmann_json::nlohmann_json
    PkgConfig::CCD
)
# OMPL's headers are needed by the internal headers (ompl_glue.h, krrt.h) that tests include.
target_include_directories(kpmp_planner SYSTEM PUBLIC ${OMPL_INCLUDE_DIR})
