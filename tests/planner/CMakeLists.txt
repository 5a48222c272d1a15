# Planner unit tests against the exact MockWorld (fast), and real-engine planning tests in a
# separate executable (tagged [engine]) so the fast ones can run alone.
kpmp_add_test(planner_tests
  SOURCES
    mock_world_test.cpp
    validity_test.cpp
    uncertainty_test.cpp
    goal_region_test.cpp
    pose_sampler_test.cpp
    krrt_test.cpp
    plan_io_test.cpp
    execute_test.cpp
  LIBS kpmp::planner kpmp_test_support)

if(TARGET kpmp::engines AND TARGET kpmp::knowledge)
  kpmp_add_test(planner_engine_tests
    SOURCES engine_planning_test.cpp
    LIBS kpmp::planner kpmp::engines kpmp::knowledge)
endif()
