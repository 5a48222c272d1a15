# ---- Sweeps: `kpmp bench BENCH.yaml` (owner: bench helper) -------------------------------------
# kpmp::bench_io: sweep files, the results CSV, OMPL benchmark logs and the Planner Arena
# database; needs no engine or planner, so its tests run on any build.
# kpmp::bench: the runner (plan + execute each run, worker processes, reports); needs the planner.
pkg_check_modules(SQLITE3 REQUIRED IMPORTED_TARGET GLOBAL sqlite3)

kpmp_add_library(kpmp_bench_io kpmp::bench_io
  SOURCES
    sweep.cpp
    results.cpp
    ompl_log.cpp
  PUBLIC_LIBS
    kpmp::core
  PRIVATE_LIBS
    yaml-cpp
    PkgConfig::SQLITE3
)

if(TARGET kpmp::planner AND TARGET kpmp::knowledge)
  kpmp_add_library(kpmp_bench kpmp::bench
    SOURCES
      runner.cpp
    PUBLIC_LIBS
      kpmp::bench_io
      kpmp::core
      kpmp::engines
      kpmp::knowledge
      kpmp::planner
  )
  # Debian's matplotlib lives in /usr/bin/python3's path; prefer it over other pythons on PATH.
  find_program(KPMP_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(NOT KPMP_PYTHON3)
    find_program(KPMP_PYTHON3 NAMES python3)
  endif()
  target_compile_definitions(kpmp_bench PRIVATE
    KPMP_BENCH_PYTHON="${KPMP_PYTHON3}"
    KPMP_BENCH_PLOTS="${CMAKE_CURRENT_SOURCE_DIR}/plots.py")

  # Where the planner's time goes: validity check, propagation, nearest neighbour, 1 vs 2 threads.
  if(benchmark_FOUND)
    add_executable(planner_bench planner_bench.cpp)
    target_include_directories(planner_bench PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(planner_bench PRIVATE KPMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    target_link_libraries(planner_bench PRIVATE kpmp::options kpmp::planner kpmp::knowledge kpmp::engines
                                                benchmark::benchmark)
  endif()
endif()
