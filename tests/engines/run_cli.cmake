# Runs one kpmp command line and checks its exit code and, optionally, its output.
#   cmake -DCLI=<kpmp> -DARGS="a;b;c" -DEXPECT_EXIT=<n> [-DEXPECT_OUTPUT=<regex>] -P run_cli.cmake
execute_process(COMMAND ${CLI} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL EXPECT_EXIT)
  message(FATAL_ERROR "kpmp ${ARGS}: exit code ${rc}, expected ${EXPECT_EXIT}")
endif()
if(DEFINED EXPECT_OUTPUT AND NOT out MATCHES "${EXPECT_OUTPUT}")
  message(FATAL_ERROR "kpmp ${ARGS}: output does not match '${EXPECT_OUTPUT}'")
endif()
