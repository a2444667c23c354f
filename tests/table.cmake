# kinsolve table: solver lambda against (3.22) at alpha = 0.9, 0.99 (grid 48,
# 1 %) and DSMC lambda against the solver within its error bar (alpha = 0.5).
add_test(NAME table_lambda COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/table_lambda.sh ${KS_CLI}
         ${CMAKE_CURRENT_BINARY_DIR} 48 0.01)
set_tests_properties(table_lambda PROPERTIES LABELS long TIMEOUT 900)
