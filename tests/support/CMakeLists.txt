# Test support: the exact mock world and inline scenes shared by planner tests and benchmarks.
add_library(kpmp_test_support STATIC mock_world.cpp scenes.cpp)
target_include_directories(kpmp_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(kpmp_test_support PUBLIC kpmp::core kpmp::options)
target_compile_definitions(kpmp_test_support PRIVATE KPMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
