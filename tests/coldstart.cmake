# Cold starts by the DSMC hand-off (issue 12).  Quick: histogram -> phi
# (exact Maxwellian, conservation), a small hand-off run, refusal.  Long: the
# four 2D cold starts against data/dsmc/coldstart (tests/coldstart.sh).
ks_add_test(test_coldstart test_coldstart.c quick)
target_link_libraries(test_coldstart PRIVATE GSL::gsl)
add_test(NAME coldstart_cli_refusals
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/coldstart.sh ${KS_CLI} ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_SOURCE_DIR}/data/dsmc/coldstart quick)
set_tests_properties(coldstart_cli_refusals PROPERTIES LABELS quick)
add_test(NAME coldstart_vs_dsmc
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/coldstart.sh ${KS_CLI} ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_SOURCE_DIR}/data/dsmc/coldstart long)
set_tests_properties(coldstart_vs_dsmc PROPERTIES LABELS long TIMEOUT 1200)
add_test(NAME cli_bad_input_coldstart COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.sh ${KS_CLI} coldstart)
set_tests_properties(cli_bad_input_coldstart PROPERTIES LABELS quick)
# The 3D cold start (T0 = 0.1) against data/dsmc/coldstart_3d (tests/coldstart_3d.sh).
add_test(NAME coldstart_3d_vs_dsmc
  COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/coldstart_3d.sh ${KS_CLI} ${CMAKE_CURRENT_BINARY_DIR} ${CMAKE_SOURCE_DIR}/data/dsmc/coldstart_3d)
set_tests_properties(coldstart_3d_vs_dsmc PROPERTIES LABELS long TIMEOUT 3600)
