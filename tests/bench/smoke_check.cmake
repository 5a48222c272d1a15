# Runs `kpmp bench smoke.yaml` into a fresh directory and checks every output it promises.
# cmake -DKPMP_CLI=... -DSWEEP=... -DOUT=... -P smoke_check.cmake
file(REMOVE_RECURSE ${OUT})
execute_process(COMMAND ${KPMP_CLI} bench ${SWEEP} --out ${OUT} --jobs 2
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "kpmp bench exited with ${rc}")
endif()
file(STRINGS ${OUT}/results.csv lines)
list(LENGTH lines n)
# smoke.yaml: (bias 2 values + robustness 2 values + 1 baseline) x 2 engines x 1 seed, plus one
# execution run = 11 runs.
if(NOT n EQUAL 12)
  message(FATAL_ERROR "results.csv has ${n} lines, expected a header and 11 rows")
endif()
foreach(line ${lines})
  if(line MATCHES ",(error|crash),")
    message(FATAL_ERROR "a smoke run failed: ${line}")
  endif()
  # The execution experiment exists to execute a solved plan in both engines.
  if(line MATCHES "^\"?execution/" AND NOT line MATCHES ",\"?exact\"?,")
    message(FATAL_ERROR "the execution run did not solve, so nothing was executed: ${line}")
  endif()
endforeach()
list(GET lines 0 header)
foreach(col exec_ode_trials exec_ode_successes exec_ode_failures exec_bullet_failures)
  if(NOT header MATCHES "(^|,)\"?${col}\"?(,|$)")
    message(FATAL_ERROR "results.csv has no column ${col}: ${header}")
  endif()
endforeach()
foreach(f benchmark.db summary.md fig6a_planning_success_vs_bias.png fig6b_execution_success_vs_R.png
          engine_comparison.png transfer_matrix.png baselines.png)
  if(NOT EXISTS ${OUT}/${f})
    message(FATAL_ERROR "missing output ${OUT}/${f}")
  endif()
endforeach()
file(GLOB logs ${OUT}/logs/*.log)
list(LENGTH logs nlogs)
# One log per (experiment, engine, varied values): bias 2x2 + robustness 2x2 + baselines 2 +
# execution 1.
if(NOT nlogs EQUAL 11)
  message(FATAL_ERROR "expected 11 OMPL logs, found ${nlogs}")
endif()
# A second invocation with --resume has nothing left to run and leaves the CSV unchanged.
execute_process(COMMAND ${KPMP_CLI} bench ${SWEEP} --out ${OUT} --resume --no-plots
  RESULT_VARIABLE rc OUTPUT_VARIABLE out2)
if(NOT rc EQUAL 0 OR NOT out2 MATCHES "0 run\\(s\\) done, 11 already done")
  message(FATAL_ERROR "resume did not skip the finished runs: ${out2}")
endif()
