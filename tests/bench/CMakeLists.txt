# Benchmark tests: sweep files, shards, the results CSV (resume, torn rows), OMPL logs and the
# Planner Arena database; with the planner, the runner and an end-to-end run of smoke.yaml.
set(_bench_test_sources sweep_test.cpp results_test.cpp ompl_log_test.cpp)
set(_bench_test_libs kpmp::bench_io PkgConfig::SQLITE3)
if(TARGET kpmp::bench)
  list(APPEND _bench_test_sources runner_test.cpp)
  list(APPEND _bench_test_libs kpmp::bench)
endif()
kpmp_add_test(bench_tests SOURCES ${_bench_test_sources} LIBS ${_bench_test_libs})

if(TARGET kpmp::bench)
  # The CI benchmark path: the whole smoke sweep through the CLI, outputs checked by a script.
  add_test(NAME bench_smoke_sweep
    COMMAND ${CMAKE_COMMAND}
      -DKPMP_CLI=$<TARGET_FILE:kpmp>
      -DSWEEP=${PROJECT_SOURCE_DIR}/configs/bench/smoke.yaml
      -DOUT=${CMAKE_CURRENT_BINARY_DIR}/smoke_out
      -P ${CMAKE_CURRENT_SOURCE_DIR}/smoke_check.cmake)
  set_tests_properties(bench_smoke_sweep PROPERTIES TIMEOUT 600 LABELS "bench;slow")
  # --out that is a file, missing for --report-only, or empty: exit 2 before any run.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/out_is_a_file "")
  add_test(NAME bench_cli_out_must_be_a_directory
    COMMAND sh -c "$<TARGET_FILE:kpmp> bench ${PROJECT_SOURCE_DIR}/configs/bench/smoke.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/out_is_a_file; test $? -eq 2 || exit 1; $<TARGET_FILE:kpmp> bench ${PROJECT_SOURCE_DIR}/configs/bench/smoke.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/no_such_results --report-only; test $? -eq 2 || exit 1; cd ${CMAKE_CURRENT_BINARY_DIR} && $<TARGET_FILE:kpmp> bench ${PROJECT_SOURCE_DIR}/configs/bench/smoke.yaml --out '' --jobs 1; test $? -eq 2 && test ! -e bench-smoke")
  # --out whose logs/ (or, with --jobs 2, work/) is a file, or whose benchmark.db is a
  # directory: exit 2 naming it, before any run (no results.csv is written).
  set(_bad_out ${CMAKE_CURRENT_BINARY_DIR}/out_entries_in_the_way)
  file(REMOVE_RECURSE ${_bad_out})
  file(WRITE ${_bad_out}/logs_file/logs "")
  file(WRITE ${_bad_out}/work_file/work "")
  file(MAKE_DIRECTORY ${_bad_out}/db_dir/benchmark.db)
  add_test(NAME bench_cli_out_entries_in_the_way
    COMMAND sh -c "for d in logs_file work_file db_dir; do $<TARGET_FILE:kpmp> bench ${PROJECT_SOURCE_DIR}/configs/bench/smoke.yaml --jobs 2 --out ${_bad_out}/$d 2>${_bad_out}/$d.err; test $? -eq 2 || exit 1; grep -q \"${_bad_out}/$d/\" ${_bad_out}/$d.err || exit 1; test ! -e ${_bad_out}/$d/results.csv || exit 1; done")
  # A scene file named as a run: exit 2 naming it before any run, not an error row and exit 0.
  set(_scene_as_run ${CMAKE_CURRENT_BINARY_DIR}/scene_as_run)
  file(REMOVE_RECURSE ${_scene_as_run})
  file(WRITE ${_scene_as_run}/sweep.yaml
    "name: scene_as_run\nruns: [${PROJECT_SOURCE_DIR}/configs/scenes/scenario1.yaml]\nengines: [ode]\nplanners: [krrt]\nseeds: 1\ntime_limit: 1\nexperiments:\n  - name: one\n")
  add_test(NAME bench_cli_a_run_file_that_does_not_load_stops_the_sweep_before_its_first_run
    COMMAND sh -c "$<TARGET_FILE:kpmp> bench ${_scene_as_run}/sweep.yaml --out ${_scene_as_run}/out 2>${_scene_as_run}/err; test $? -eq 2 || exit 1; grep -q configs/scenes/scenario1.yaml ${_scene_as_run}/err || exit 1; test ! -e ${_scene_as_run}/out/results.csv")
endif()

if(TARGET kpmp::bench)
  # kill -INT of the bench process alone: its worker ends too, the message says how to resume,
  # and --resume finishes the sweep.
  add_test(NAME bench_cli_interrupted_sweep_ends_its_worker_and_resumes
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_interrupted_sweep.sh $<TARGET_FILE:kpmp> ${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_BINARY_DIR}/interrupted_sweep)
  set_tests_properties(bench_cli_interrupted_sweep_ends_its_worker_and_resumes PROPERTIES TIMEOUT 600 LABELS "bench")
endif()

if(TARGET planner_bench)
  # Every benchmark runs once in CI with a tiny budget so it cannot rot (timings are not checked).
  add_test(NAME planner_bench_once
    COMMAND planner_bench --benchmark_min_time=0.01 --iterations-budget 20)
  set_tests_properties(planner_bench_once PROPERTIES TIMEOUT 300 LABELS "bench")
endif()

# The report scripts' CSV reading (shards with and without the task judge's columns); standard
# library only, so it runs wherever python3 does.
find_program(KPMP_TEST_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(KPMP_TEST_PYTHON3)
  add_test(NAME report_scripts_read_shards_of_both_judges
    COMMAND ${KPMP_TEST_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/report_scripts_test.py ${PROJECT_SOURCE_DIR})
endif()
