# Core unit tests. The config helper's tests (scene loader, CLI check, body table) are listed in
# config_tests.cmake, which sets KPMP_CORE_CONFIG_TESTS.
include(${CMAKE_CURRENT_SOURCE_DIR}/config_tests.cmake OPTIONAL)

kpmp_add_test(core_tests
  SOURCES
    robot_model_test.cpp
    types_test.cpp
    decimal_test.cpp
    world_state_test.cpp
    robot_collision_test.cpp
    output_file_test.cpp
    run_parameters_test.cpp
    ${KPMP_CORE_CONFIG_TESTS}
  LIBS
    kpmp::core
)
