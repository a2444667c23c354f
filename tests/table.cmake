# kinsolve table: solver lambda against (3.22) at alpha = 0.9, 0.99 (grid 48,
# 1 %) and DSMC lambda against the solver within its error bar (alpha = 0.5).
add_test(NAME table_lambda COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/table_lambda.sh ${KS_CLI}
         ${CMAKE_CURRENT_BINARY_DIR} 48 0.01)
set_tests_properties(table_lambda PROPERTIES LABELS long TIMEOUT 900)
# 3D: solver lambda at alpha = 0.8 (grid 48) against the committed DSMC lambda.
add_test(NAME table_lambda_3d COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/table_lambda_3d.sh ${KS_CLI}
         ${CMAKE_CURRENT_BINARY_DIR} 48 ${CMAKE_SOURCE_DIR}/data/dsmc/lambda_3d/lambda_3d.tsv)
set_tests_properties(table_lambda_3d PROPERTIES LABELS long TIMEOUT 2400)
