# Memory-effect protocols (issue 16): kinsolve mpemba and kovacs.
# Quick: input refusals.  Long: solver against the committed DSMC at the
# Kovacs point and at the two Mpemba points (data/memory/).
add_test(NAME memory_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/memory_cli.sh ${KS_CLI})
set_tests_properties(memory_cli PROPERTIES LABELS quick)
set(KS_MEM ${CMAKE_SOURCE_DIR}/data/memory)
add_test(NAME memory_kovacs_vs_dsmc
  COMMAND ${KS_CLI} kovacs --alpha1 0.5 --alpha2 0.8 --T0 200 --tmax 12 --nout 481 --quiet
          --dsmc-data ${KS_MEM}/kovacs/kovacs_dsmc.tsv --out ${CMAKE_CURRENT_BINARY_DIR}/memory_kovacs)
set_tests_properties(memory_kovacs_vs_dsmc PROPERTIES LABELS long TIMEOUT 1200)
foreach(p P1 P2)
  add_test(NAME memory_mpemba_vs_dsmc_${p}
    COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/memory_mpemba.sh ${KS_CLI} ${KS_MEM}/mpemba ${p}
            ${CMAKE_CURRENT_BINARY_DIR}/memory_mpemba_${p})
  set_tests_properties(memory_mpemba_vs_dsmc_${p} PROPERTIES LABELS long TIMEOUT 1200)
endforeach()
