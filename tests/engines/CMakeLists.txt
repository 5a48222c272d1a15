# The engine conformance suite: every test runs for every engine compiled into this build.
kpmp_add_test(engine_tests SOURCES conformance_test.cpp LIBS kpmp::core kpmp::engines Threads::Threads)

# Smoke run of the engine micro-benchmarks with a tiny budget, so they cannot rot.
if(TARGET engine_bench)
  add_test(NAME engine_bench_smoke
    COMMAND engine_bench --benchmark_min_time=0.01
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
