# DSMC module tests (issue 5).  All "quick": each runs in a few seconds.
ks_add_test(dsmc_collide test_dsmc_collide.c quick)
ks_add_test(dsmc_elastic test_dsmc_elastic.c quick)
ks_add_test(dsmc_repro test_dsmc_repro.c quick)
ks_add_test(dsmc_scaling test_dsmc_scaling.c quick)
ks_add_test(dsmc_sonine test_dsmc_sonine.c quick)
ks_add_test(dsmc_exact test_dsmc_exact.c quick)
ks_add_test(dsmc_init test_dsmc_init.c quick)
ks_add_test(dsmc_switch test_dsmc_switch.c quick)

# CLI: help, strict input (exit 2, nothing created), a small run with --json.
add_test(NAME dsmc_cli_help COMMAND ${KS_CLI} dsmc --help)
set_tests_properties(dsmc_cli_help PROPERTIES LABELS quick
  PASS_REGULAR_EXPRESSION "Usage: kinsolve dsmc")
set(KS_DSMC_TMP ${CMAKE_CURRENT_BINARY_DIR}/dsmc_cli_out)
foreach(bad "--particles;1" "--runs;1" "--alpha;0" "--alpha;1.5" "--T0;-3" "--tmax;abc"
            "--nout;0" "--init;file:x.tsv" "--init;bigauss:1" "--dim;4" "--threads;-1"
            "--seed;-1" "--hist-bins;0" "--bogus")
  string(REPLACE ";" "_" tag "${bad}")
  string(REGEX REPLACE "[^A-Za-z0-9_]" "" tag "${tag}")
  add_test(NAME dsmc_cli_bad${tag}
    COMMAND sh -c "rm -rf \"$1\"; \"$0\" dsmc --out \"$1\" \"$2\" \"$3\"; rc=$?; test $rc -eq 2 && test ! -e \"$1\""
            ${KS_CLI} ${KS_DSMC_TMP}/bad${tag} ${bad})
  set_tests_properties(dsmc_cli_bad${tag} PROPERTIES LABELS quick)
endforeach()
add_test(NAME dsmc_cli_run
  COMMAND sh -c "rm -rf \"$1\"; mkdir -p \"$(dirname \"$1\")\"; \"$0\" dsmc --particles 200 --runs 40 --tmax 1 --nout 4 --seed 3 --hist --hist-bins 20 --out \"$1\" --json > \"$1.json\" && grep -q '\"collisions_per_second\"' \"$1.json\" && head -20 \"$1/dsmc.tsv\" | grep -q '^t\tT\tT_se\tDelta_star\ta2\ta2_se\ta3\ta3_se\tcoll_per_particle' && grep -q '^# seed 3' \"$1/dsmc.tsv\" && test $(grep -vc '^#' \"$1/dsmc.tsv\") -eq 6 && test $(grep -vc '^#' \"$1/dsmc_hist.tsv\") -eq 101"
          ${KS_CLI} ${KS_DSMC_TMP}/run)
set_tests_properties(dsmc_cli_run PROPERTIES LABELS quick)
# The shared bad-input script (common options, help, unknown command).
add_test(NAME cli_bad_input_dsmc COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.sh ${KS_CLI} dsmc)
set_tests_properties(cli_bad_input_dsmc PROPERTIES LABELS quick)
