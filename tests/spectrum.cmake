# Relaxation spectrum (issue 16): ARPACK on the linearised flow at the steady
# state.  Quick: the elastic operator's zero modes and negativity (N = 16);
# the hydrodynamic eigenvalue against the fitted lambda of a full run at one
# alpha (N = 24).  Long: all alpha of the issue at N = 32.
ks_add_test(test_spectrum_elastic test_spectrum.c quick elastic 16)
add_test(NAME test_spectrum_hydro COMMAND test_spectrum_elastic hydro 24 20 0.8)
set_tests_properties(test_spectrum_hydro PROPERTIES LABELS quick)
add_test(NAME test_spectrum_hydro_all COMMAND test_spectrum_elastic hydro 32 20 0.3 0.5 0.7 0.8 0.9 0.99)
set_tests_properties(test_spectrum_hydro_all PROPERTIES LABELS long TIMEOUT 3600)
add_test(NAME spectrum_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/spectrum_cli.sh ${KS_CLI} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(spectrum_cli PROPERTIES LABELS quick)
