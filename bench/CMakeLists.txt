# bench/: engine-comparison sweeps and micro-benchmarks. Each helper keeps its targets in its own
# clearly marked block below.

# ---- Engine micro-benchmarks (engine_bench; see bench/README.md) -------------------------------
# Google Benchmark over every built-in engine on configs/scenes/scenario1.yaml: us per step at rest
# and while pushing, per setState(), state() and clone(); prints each engine's state hash.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(engine_bench engine_bench.cpp)
  target_include_directories(engine_bench PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(engine_bench PRIVATE KPMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(engine_bench PRIVATE kpmp::options kpmp::core kpmp::engines benchmark::benchmark)
endif()
# ---- end of engine micro-benchmarks ------------------------------------------------------------

# ---- Sweeps: kpmp bench BENCH.yaml (kpmp::bench_io, kpmp::bench; see bench/README.md) ----------
include(${CMAKE_CURRENT_SOURCE_DIR}/sweeps.cmake)
# ---- end of sweeps -----------------------------------------------------------------------------
