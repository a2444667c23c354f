# Bad input: status 2, message naming the option, nothing written.
add_test(NAME cli_bad_input_sonine COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.sh ${KS_CLI} sonine)
set_tests_properties(cli_bad_input_sonine PROPERTIES LABELS quick)
# The Sonine CLI writes its files and a parseable JSON summary.
add_test(NAME cli_sonine_outputs COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_sonine_outputs.sh ${KS_CLI})
set_tests_properties(cli_sonine_outputs PROPERTIES LABELS quick)
# Install tree + pkg-config (not under sanitizers: the example is built plainly).
if(NOT KS_SANITIZE)
  add_test(NAME install_pkgconfig COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh
           ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR} ${KS_CLI})
  set_tests_properties(install_pkgconfig PROPERTIES LABELS quick)
endif()
# Scenes: bad files rejected with FILE:LINE; a reduced solver-vs-DSMC
# comparison that passes, and one that must fail.
add_test(NAME cli_scene COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_scene.sh ${KS_CLI} 48 400)
set_tests_properties(cli_scene PROPERTIES LABELS long TIMEOUT 900)
add_test(NAME cli_bad_input_solve COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input.sh ${KS_CLI} default solve)
set_tests_properties(cli_bad_input_solve PROPERTIES LABELS quick)
add_test(NAME cli_bad_input_scene COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_bad_input_scene.sh ${KS_CLI})
set_tests_properties(cli_bad_input_scene PROPERTIES LABELS quick)
# Outside text is data: hostile folder names and scene values never run (issue 15.4).
add_test(NAME cli_hostile COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_hostile.sh ${KS_CLI})
set_tests_properties(cli_hostile PROPERTIES LABELS quick)

# Issue 15: memory guards (refusals, strict --max-memory/--max-time; the
# ulimit -v sweep is long), interruption (SIGKILL/SIGINT/SIGTERM at random
# moments: 3 per command long, 20 stress) and a full disk (small tmpfs).
add_test(NAME cli_memory COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_memory.sh ${KS_CLI})
set_tests_properties(cli_memory PROPERTIES LABELS quick)
add_test(NAME cli_memory_sweep COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_memory.sh ${KS_CLI} --sweep)
set_tests_properties(cli_memory_sweep PROPERTIES LABELS long)
add_test(NAME cli_kill_quick COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_kill.sh ${KS_CLI} 3)
set_tests_properties(cli_kill_quick PROPERTIES LABELS long)
add_test(NAME cli_kill COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_kill.sh ${KS_CLI} 20)
set_tests_properties(cli_kill PROPERTIES LABELS stress)
add_test(NAME cli_full_disk COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cli_full_disk.sh ${KS_CLI})
set_tests_properties(cli_full_disk PROPERTIES LABELS quick SKIP_RETURN_CODE 77)
# A requested snapshot that cannot be written (its name is taken by a folder)
# stops the run: exit 1 and a message naming the snapshot, not a silent gap.
add_test(NAME cli_snapshot_unwritable COMMAND sh -c "d=$1/snap_unwritable; rm -rf \"$d\"; mkdir -p \"$d/snapshot_0_t0.05.tsv\"; \"$0\" solve --grid 32 --T0 10 --tmax 0.2 --nout 4 --snapshots 0.05 --out \"$d\" --no-plot --quiet 2> \"$d.err\"; rc=$?; grep -q 'cannot write the snapshot at t0.05' \"$d.err\" && test $rc -eq 1"
         ${KS_CLI} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(cli_snapshot_unwritable PROPERTIES LABELS quick)
