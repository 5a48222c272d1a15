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

# A rules file that escapes the per-call time limit (a blocking directive) still cannot hang a
# command: the reasoning's overall budget ends it with exit code 2.
if(TARGET kpmp)
  add_test(NAME knowledge_cli_rules_escaping_the_time_limit_end_with_exit_2
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_knowledge_fails.sh $<TARGET_FILE:kpmp> ${PROJECT_SOURCE_DIR}/tests/data/rules/sleeping_directive.yaml
            "did not finish within" --rule-time-limit 0.5)
  set_tests_properties(knowledge_cli_rules_escaping_the_time_limit_end_with_exit_2 PROPERTIES TIMEOUT 90)
endif()

# A rules file that prints a 300000-deep term overflows the C stack in SWI-Prolog's writer: kpmp
# reports Prolog's C-stack error at the directive's line with exit code 2 instead of crashing
# (a CLI test: Catch2's own SIGSEGV handler would replace the one Prolog catches it with).
if(TARGET kpmp)
  add_test(NAME knowledge_cli_deep_term_printed_by_the_rules_ends_with_exit_2
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_knowledge_fails.sh $<TARGET_FILE:kpmp> ${PROJECT_SOURCE_DIR}/tests/data/rules/deep_term_printed.yaml
            "deep_term_printed.pl:3: knowledge.rules: print/1: C-stack limit")
  set_tests_properties(knowledge_cli_deep_term_printed_by_the_rules_ends_with_exit_2 PROPERTIES TIMEOUT 60)
endif()

# A rules file that asserts without end is stopped at the reasoning's memory limit (here 64 MB;
# 512 MB by default) with exit code 2, long before the rule time limit or the machine's memory.
if(TARGET kpmp)
  add_test(NAME knowledge_cli_rules_growing_without_end_stop_at_the_memory_limit_with_exit_2
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_knowledge_fails.sh $<TARGET_FILE:kpmp> ${PROJECT_SOURCE_DIR}/tests/data/rules/growing_facts.yaml
            "growing_facts.pl: knowledge.rules: the reasoning grew kpmp by more than 64 MB"
            --rule-memory-limit 64 --rule-time-limit 60)
  set_tests_properties(knowledge_cli_rules_growing_without_end_stop_at_the_memory_limit_with_exit_2 PROPERTIES TIMEOUT 60)
endif()

# A child process a rule starts (shell/1 blocks past the rule time limit) ends with the command
# the overall budget stops; it used to run on under init.
if(TARGET kpmp)
  add_test(NAME knowledge_cli_a_child_the_rules_start_ends_with_the_command
    COMMAND sh -c "out=`$<TARGET_FILE:kpmp> knowledge ${PROJECT_SOURCE_DIR}/tests/data/rules/shell_child.yaml --rule-time-limit 0.5 2>&1`; rc=$?; echo \"$out\"; sleep 1; if pgrep -f 'sleep 471[1]' >/dev/null; then pkill -f 'sleep 471[1]'; echo 'the child outlived kpmp'; exit 1; fi; test $rc -eq 2 && echo \"$out\" | grep -q 'did not finish within'")
  set_tests_properties(knowledge_cli_a_child_the_rules_start_ends_with_the_command PROPERTIES TIMEOUT 90)
endif()
