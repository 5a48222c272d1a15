# Catch2 v2 tests. Each area adds its sources with kpmp_add_test(); one executable per area keeps
# link time low on 2 cores.
find_package(Catch2 REQUIRED)
include(Catch)

add_library(kpmp_catch_main STATIC support/catch_main.cpp)
target_link_libraries(kpmp_catch_main PUBLIC Catch2::Catch2)

# kpmp_add_test(name SOURCES ... LIBS ...): a Catch2 executable registered test-by-test in CTest.
function(kpmp_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE kpmp_catch_main kpmp::options ${ARG_LIBS})
  target_compile_definitions(${name} PRIVATE
    KPMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}" KPMP_BINARY_DIR="${PROJECT_BINARY_DIR}"
    KPMP_CLI_PATH="$<TARGET_FILE:kpmp>")
  catch_discover_tests(${name} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
    PROPERTIES ENVIRONMENT "KPMP_CLI=${PROJECT_BINARY_DIR}/apps/kpmp/kpmp")
endfunction()

foreach(area support core engines knowledge planner bench)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()

# Tests that drive the command line find it through KPMP_CLI; the full build (scripts/build.sh)
# builds it. No add_dependencies on purpose: iterating on one layer's tests must not rebuild every
# subcommand.
