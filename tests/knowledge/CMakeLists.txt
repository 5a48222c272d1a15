# Knowledge: plunit tests of the rules themselves (through swipl) and Catch2 tests of the bridge.
if(NOT TARGET kpmp::knowledge)
  return()
endif()

find_package(nlohmann_json 3 REQUIRED)
kpmp_add_test(knowledge_tests SOURCES knowledge_test.cpp
  LIBS kpmp::core kpmp::knowledge kpmp_test_support nlohmann_json::nlohmann_json)
# The CLI test runs the kpmp binary.
add_dependencies(knowledge_tests kpmp)

find_program(SWIPL_EXECUTABLE swipl REQUIRED)
add_test(NAME knowledge_rules_plunit
  COMMAND ${SWIPL_EXECUTABLE} -q --no-packs -g run_tests -t halt
          ${CMAKE_CURRENT_SOURCE_DIR}/reasoning.plt
  WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
