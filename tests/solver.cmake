# Deterministic solver (issue 4).  Quick: machinery (exact logistic law with a
# test-only relaxation term), elastic invariance, CLI.  Long: steady state
# (KINSOL vs integration, N convergence, Sonine), convergence, HCS, Sonine
# T(t), stability.
ks_add_test(test_solver_machinery test_solver_machinery.c quick)
ks_add_test(test_solver_steady test_solver_steady.c long 32 48 64)
ks_add_test(test_solver_elastic test_solver_elastic.c quick 2 64 9.2 10)
ks_add_test(test_solver_sonine test_solver_sonine.c long 48)
ks_add_test(test_solver_convergence test_solver_convergence.c long)
ks_add_test(test_solver_stability test_solver_stability.c long 48 1000 10 0.1 0.5)
add_test(NAME test_solver_stability_b COMMAND test_solver_stability 48 1000 10 0.9 0.99)
add_test(NAME test_solver_stability_c COMMAND test_solver_stability 48 1000 10 1 square fail)
# Stability: alpha in {0.1,0.5,0.9,0.99,1} from T0 = 1e4 and 10, square start,
# s = 1000 each (~6 min on one idle core); also labelled stress.
set_tests_properties(test_solver_stability test_solver_stability_b test_solver_stability_c
                     PROPERTIES LABELS "long;stress" TIMEOUT 3600)
add_test(NAME solver_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/solver_cli.sh ${KS_CLI} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(solver_cli PROPERTIES LABELS quick)
# Stress suite (issue 7): extreme Delta*, alpha, rough starts, small box,
# long steady run, finiteness of outputs.  Through the CLI, a few minutes.
add_test(NAME solver_stress COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/stress.sh ${KS_CLI} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(solver_stress PROPERTIES LABELS "stress;long" TIMEOUT 3600)
# The skew-symmetric drift has no spurious growth on the heating branch.
ks_add_test(test_solver_drift test_solver_drift.c quick 48 1.27)
# The run driver, the lambda procedure, option checks, closed forms (issue 13).
ks_add_test(test_solver_run test_solver_run.c quick)
# --tol picks the cheapest measured configuration that meets the tolerance
# (issue 11 item 4): the library's tables against the benchmark TSVs.
ks_add_test(test_solver_tol test_solver_tol.c quick
            ${PROJECT_SOURCE_DIR}/data/bench/solver3d_conv/solver3d_conv.tsv
            ${PROJECT_SOURCE_DIR}/data/bench/solver2d_dirset/solver2d_dirset.tsv)
