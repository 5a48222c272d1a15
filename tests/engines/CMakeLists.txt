# The engine conformance suite: every test runs for every engine compiled into this build.
kpmp_add_test(engine_tests SOURCES conformance_test.cpp LIBS kpmp::core kpmp::engines Threads::Threads)

# Smoke run of the engine micro-benchmarks with a tiny budget, so they cannot rot.
if(TARGET engine_bench)
  add_test(NAME engine_bench_smoke
    COMMAND engine_bench --benchmark_min_time=0.01
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

# `kpmp simulate`: every shipped run file (the variety suite's too) with every engine reports
# every object still on the table and a state hash; a malformed --control is bad input (exit 2).
if(TARGET kpmp)
  file(GLOB _run_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/configs/runs/*.yaml
    ${PROJECT_SOURCE_DIR}/configs/runs/variety/*.yaml)
  foreach(_engine IN LISTS KPMP_ENGINES)
    foreach(_run IN LISTS _run_files)
      get_filename_component(_name ${_run} NAME_WE)
      get_filename_component(_dir ${_run} DIRECTORY)
      if(_dir MATCHES "/variety$")
        set(_name variety_${_name})
      endif()
      add_test(NAME simulate_${_engine}_${_name}_rests
        COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:kpmp>
          "-DARGS=simulate;${_run};--engine;${_engine};--seconds;1"
          -DEXPECT_EXIT=0 "-DEXPECT_OUTPUT=final state hash: [0-9a-f]+"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake
        WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
      set_tests_properties(simulate_${_engine}_${_name}_rests PROPERTIES FAIL_REGULAR_EXPRESSION " NO\n")
    endforeach()
  endforeach()
  foreach(_bad "j1=abc" "j9=0.1" "j1=0.1,j1=0.2" "j1" "lwr_joint_2=nan" "j2=0x1" "j2=inf" "j01=0.1" "j0=0.1")
    string(MAKE_C_IDENTIFIER "${_bad}" _id)
    add_test(NAME simulate_bad_control_${_id}
      COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:kpmp>
        "-DARGS=simulate;configs/runs/scenario1.yaml;--control;${_bad}" -DEXPECT_EXIT=2
        -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  endforeach()
  # Spaces around items, names and values, as people type a list.
  add_test(NAME simulate_control_with_spaces
    COMMAND ${CMAKE_COMMAND} -DCLI=$<TARGET_FILE:kpmp>
      "-DARGS=simulate;configs/runs/scenario1.yaml;--seconds;0.1;--control;j1=0.1 , j2 = -0.2"
      -DEXPECT_EXIT=0 "-DEXPECT_OUTPUT=final state hash: [0-9a-f]+"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/run_cli.cmake
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
