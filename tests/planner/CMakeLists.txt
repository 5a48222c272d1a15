# Planner unit tests against the exact MockWorld (fast), and real-engine planning tests in a
# separate executable (tagged [engine]) so the fast ones can run alone.
kpmp_add_test(planner_tests
  SOURCES
    mock_world_test.cpp
    validity_test.cpp
    uncertainty_test.cpp
    separated_draw_test.cpp
    free_motion_test.cpp
    goal_region_test.cpp
    pose_sampler_test.cpp
    push_sampler_test.cpp
    approach_clearance_test.cpp
    krrt_test.cpp
    plan_io_test.cpp
    execute_test.cpp
    worker_pool_test.cpp
  LIBS kpmp::planner kpmp_test_support)

if(TARGET kpmp::engines AND TARGET kpmp::knowledge)
  kpmp_add_test(planner_engine_tests
    SOURCES engine_planning_test.cpp
    LIBS kpmp::planner kpmp::engines kpmp::knowledge)
endif()

# The CLI's exit codes for bad input (2) and for a run not solved within its budget (3).
if(TARGET kpmp)
  add_test(NAME planner_cli_plan_bad_input
    COMMAND sh -c "$<TARGET_FILE:kpmp> plan ${PROJECT_SOURCE_DIR}/tests/data/does_not_exist.yaml; test $? -eq 2")
  add_test(NAME planner_cli_execute_bad_input
    COMMAND sh -c "$<TARGET_FILE:kpmp> execute ${PROJECT_SOURCE_DIR}/configs/runs/scenario1.yaml; test $? -eq 2")
  if(TARGET kpmp::engines)
    add_test(NAME planner_cli_plan_not_solved
      COMMAND sh -c "$<TARGET_FILE:kpmp> plan ${PROJECT_SOURCE_DIR}/configs/runs/scenario1.yaml --iterations 3 --quiet; test $? -eq 3")
    # Bad flags are bad input (exit 2) before any planning, never a silent fallback to the run file.
    set(_run ${PROJECT_SOURCE_DIR}/configs/runs/scenario1.yaml)
    foreach(_flags "--time -1" "--time nan" "--time 0x1p3" "--time ' 5'" "--seed 0x10" "--threads 0" "--threads 100000" "--seed -1" "--iterations -1"
                   "--engine physx" "--engine ''" "--out /nonexistent_dir/plan.json" "--out /dev/null" "--out ${CMAKE_CURRENT_BINARY_DIR}" "--out ''"
                   "--planner rrt --full-trials" "--planner sst --eager-confidence" "--planner nonsense"
                   "--out /proc/kpmp_plan.json" "--set bias=2" "--set biass=0.1" "--set bias" "--set =1"
                   "--set bias=abc" "--set push_pad_inset=0.5" "--set robustness_threshold=1" "--set steered_controls=10"
                   "--set threads=0" "--set bias=nan" "--planner rrt --set push_pad_inset=1")
      string(MAKE_C_IDENTIFIER "${_flags}" _name)
      add_test(NAME planner_cli_plan_rejects${_name}
        COMMAND sh -c "$<TARGET_FILE:kpmp> plan ${_run} --iterations 50 --quiet ${_flags}; test $? -eq 2")
    endforeach()
    # A bad flag's message names the flag (an unknown planner used to say "<input>").
    add_test(NAME planner_cli_plan_unknown_planner_names_the_flag
      COMMAND sh -c "$<TARGET_FILE:kpmp> plan ${_run} --planner nonsense 2>&1 | grep -q -- '--planner: unknown planner type .nonsense.'")
    # --set NAME=VALUE overrides a run-file parameter into the plan; a bad one names --set.
    add_test(NAME planner_cli_plan_set_overrides_a_run_parameter
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_plan_set.sh $<TARGET_FILE:kpmp> ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/plan_set)
    # --out naming one of the plan's own inputs is refused before planning (script says how).
    add_test(NAME planner_cli_plan_refuses_out_that_is_an_input
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_out_is_input.sh $<TARGET_FILE:kpmp> ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/out_is_input)
    # A plan file with an empty or non-hex scene hash is refused, not replayed unchecked.
    add_test(NAME planner_cli_execute_refuses_plan_without_scene_hash
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_plan_without_scene_hash.sh $<TARGET_FILE:kpmp> ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/plan_without_scene_hash)
    # execute notes a zero uncertainty (every trial one replay) and reports --nominal's trial 0.
    add_test(NAME planner_cli_execute_notes_zero_sigma_and_the_nominal_trial
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_execute_notes.sh $<TARGET_FILE:kpmp> ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/execute_notes)
    # A plan whose recorded run file is gone is refused at its run.path, and replays with --run.
    add_test(NAME planner_cli_execute_refuses_plan_whose_run_file_moved
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_execute_run_moved.sh $<TARGET_FILE:kpmp> ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/execute_run_moved)
    # A plan is not replayed after its rules file changed (execute reasons K_m again).
    add_test(NAME planner_cli_execute_refuses_plan_after_rules_changed
      COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_execute_knowledge_changed.sh $<TARGET_FILE:kpmp> ${PROJECT_SOURCE_DIR}
              ${CMAKE_CURRENT_BINARY_DIR}/knowledge_changed)
    # --engine ode,bullet (or all) replays in each engine, as --engine E alone would.
    if(TARGET kpmp_engine_bullet AND TARGET kpmp_engine_ode)
      add_test(NAME planner_cli_execute_in_every_engine_of_a_list
        COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_execute_every_engine.sh $<TARGET_FILE:kpmp> ${PROJECT_SOURCE_DIR}
                ${CMAKE_CURRENT_BINARY_DIR}/every_engine)
    endif()
    # kpmp check says whether the start leaves room for the hand (scenario2's front box does not).
    add_test(NAME planner_cli_check_says_whether_the_start_needs_a_push
      COMMAND sh -c "$<TARGET_FILE:kpmp> check ${PROJECT_SOURCE_DIR}/configs/runs/scenario1.yaml | grep -q 'start: the hand fits at R_goal' || exit 1; $<TARGET_FILE:kpmp> check ${PROJECT_SOURCE_DIR}/configs/runs/scenario2.yaml | grep -q 'start: the objects stand where the hand must be'")
    # An unsolved run writes its approximate path; execute replays it only when asked to.
    set(_approx ${CMAKE_CURRENT_BINARY_DIR}/approximate_plan.json)
    add_test(NAME planner_cli_execute_approximate_only_when_asked
      COMMAND sh -c "$<TARGET_FILE:kpmp> plan ${PROJECT_SOURCE_DIR}/configs/runs/scenario1.yaml --iterations 20 --threads 1 --quiet --out ${_approx}; test $? -eq 3 || exit 1; $<TARGET_FILE:kpmp> execute ${_approx} --trials 2; test $? -eq 2 || exit 1; $<TARGET_FILE:kpmp> execute ${_approx} --trials 2 --approximate | grep -q 'approximate plan'")
    # --judge picks the headline verdict (task by default, rules on request); another is exit 2.
    set(_judged ${CMAKE_CURRENT_BINARY_DIR}/judged_plan.json)
    add_test(NAME planner_cli_execute_judge_task_or_rules
      COMMAND sh -c "$<TARGET_FILE:kpmp> plan ${PROJECT_SOURCE_DIR}/configs/runs/scenario1.yaml --iterations 20 --threads 1 --quiet --out ${_judged}; test $? -eq 3 || exit 1; $<TARGET_FILE:kpmp> execute ${_judged} --trials 2 --approximate --judge strict; test $? -eq 2 || exit 1; $<TARGET_FILE:kpmp> execute ${_judged} --trials 2 --approximate | grep -q 'judged by the task' || exit 1; $<TARGET_FILE:kpmp> execute ${_judged} --trials 2 --approximate --judge rules | grep -q 'judged by every planning rule'")
  endif()
endif()
