ks_add_test(test_scene test_scene.c quick)
# The 3D Fig. 2 (figures --dim 3 --quick) against the committed DSMC ensemble.
add_test(NAME figures_3d COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/figures_3d.sh ${KS_CLI} ${CMAKE_SOURCE_DIR})
set_tests_properties(figures_3d PROPERTIES LABELS long TIMEOUT 600)
# The default 3D scene: monotone T(t) from both starts, steady state against 3D DSMC.
add_test(NAME solver3d_default COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/solver3d_default.sh ${KS_CLI} ${CMAKE_SOURCE_DIR})
set_tests_properties(solver3d_default PROPERTIES LABELS long TIMEOUT 1200)
