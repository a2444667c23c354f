# Spectral collision operator (issue 3).
ks_add_test(test_collision_gauss2 test_collision_gauss.c quick 2 64 1e-7)
ks_add_test(test_collision_bkw2 test_collision_bkw.c quick 2 64 1e-6)
ks_add_test(test_collision_props2 test_collision_props.c quick 2 64)
ks_add_test(test_collision_props3 test_collision_props.c quick 3 32)
ks_add_test(test_collision_gauss3 test_collision_gauss.c quick 3 32 1e-4)
# Issue 11 item 2: d = 3, N = 32 with the solver's 3D operator (32 offset directions,
# lr_tol 1e-6, R_perp = 0.94 R): the Gaussian moments to 1e-5, the issue's target
# (measured max 3.8e-6 at alpha = 0.8, docs/operator.md; 2.2e-5 with R_perp = R).
ks_add_test(test_collision_gauss3_solver test_collision_gauss.c quick 3 32 1e-5 0 32 0 offset 1e-6)
ks_add_test(test_collision_conv2 test_collision_conv.c quick 2 0.3)
# CLI: strict input checking and the exact Gaussian comparison (error <= 1e-8).
add_test(NAME cli_operator_bad_grid COMMAND ${KS_CLI} operator --grid 7)
set_tests_properties(cli_operator_bad_grid PROPERTIES LABELS quick WILL_FAIL TRUE)
add_test(NAME cli_operator_bad_delta COMMAND ${KS_CLI} operator --delta-star 10.5)
set_tests_properties(cli_operator_bad_delta PROPERTIES LABELS quick WILL_FAIL TRUE)
# --R-perp beyond 2L: exit 2 with the bound (not a failed operator, exit 1).
add_test(NAME cli_operator_bad_rperp COMMAND sh -c "\"$0\" operator --dim 3 --grid 16 --R-perp 50 --repeat 1 2>&1 | grep -q '2L = '; \"$0\" operator --dim 3 --grid 16 --R-perp 50 --repeat 1; test $? -eq 2" ${KS_CLI})
set_tests_properties(cli_operator_bad_rperp PROPERTIES LABELS quick)
add_test(NAME cli_operator_gauss COMMAND ${KS_CLI} operator --grid 64 --alpha 0.5
         --delta-star 0.5 --estimate --repeat 1 --json)
set_tests_properties(cli_operator_gauss PROPERTIES LABELS quick
  PASS_REGULAR_EXPRESSION "\"M4_error\":[0-9.]+e-(0[89]|1[0-9])")
add_test(NAME cli_operator_bench_quick COMMAND ${KS_CLI} operator --bench --bench-quick
         --out ${CMAKE_CURRENT_BINARY_DIR}/operator_bench_quick)
set_tests_properties(cli_operator_bench_quick PROPERTIES LABELS long)
# Slower variants: d = 3 BKW (Maxwell kernel) and d = 3 convergence.
ks_add_test(test_collision_bkw3 test_collision_bkw.c long 3 32 1e-3 7.25)
ks_add_test(test_collision_conv3 test_collision_conv.c long 3 0.2)
ks_add_test(test_collision_aniso2 test_collision_aniso.c quick 64 16 1e-6)
ks_add_test(test_collision_aniso2_24 test_collision_aniso.c quick 64 24 1e-8)
ks_add_test(test_collision_gauss2_w test_collision_gauss.c quick 2 64 1e-7 0 0 1)
ks_add_test(test_collision_gauss3_w test_collision_gauss.c quick 3 32 1e-4 0 0 1)
ks_add_test(test_collision_strong2 test_collision_strong.c quick 64 0 1e-5)
ks_add_test(test_collision_strong2_32 test_collision_strong.c quick 64 32 1e-7)
# Symmetry reduction (issue 11): reduced = full operator to 1e-12, detection, Lebedev rules.
ks_add_test(test_collision_sym2 test_collision_sym.c quick 2 32)
ks_add_test(test_collision_sym3 test_collision_sym.c quick 3 16)
ks_add_test(test_solver_sym2 test_solver_sym.c quick 2 48 4)
# CLI --symmetry: a group the state lacks exits 2 with the measured asymmetry; auto
# resolves the Gaussian to full and records it in the JSON.
add_test(NAME cli_operator_sym_refuse COMMAND sh -c
         "\"$0\" operator --grid 32 --init bigauss:1.3,0.7 --symmetry full --estimate 2>&1 | grep -q 'asymmetry'; \"$0\" operator --grid 32 --init bigauss:1.3,0.7 --symmetry full --estimate; test $? -eq 2"
         ${KS_CLI})
set_tests_properties(cli_operator_sym_refuse PROPERTIES LABELS quick)
add_test(NAME cli_operator_sym_json COMMAND ${KS_CLI} operator --grid 32 --dirs 16 --dir-set offset
         --estimate --repeat 1 --json)
set_tests_properties(cli_operator_sym_json PROPERTIES LABELS quick
  PASS_REGULAR_EXPRESSION "\"symmetry\":\"full\".*\"group_order\":8.*\"fund_dirs\":2.*\"dir_set\":\"offset\"")
ks_add_test(test_solver_sym3 test_solver_sym.c long 3 20 2)
