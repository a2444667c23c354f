# kinsolve bench (issue 7): a reduced run of the operator and scaling parts
# with assertions on independently known numbers, and the bad-option checks.
add_test(NAME bench_quick COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/bench_quick.sh ${KS_CLI})
set_tests_properties(bench_quick PROPERTIES LABELS quick TIMEOUT 600)
add_test(NAME cli_bad_input_bench COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input_bench.sh ${KS_CLI})
set_tests_properties(cli_bad_input_bench PROPERTIES LABELS quick)
