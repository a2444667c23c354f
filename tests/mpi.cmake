# MPI tests (only with -DKS_MPI=ON; docs/mpi.md), label "mpi" plus quick/long.
# Run as root here, hence --allow-run-as-root; --oversubscribe: 3 ranks on 2 cores.
if(NOT KS_MPI)
  return()
endif()
set(KS_MPIRUN ${MPIEXEC_EXECUTABLE})
# dsmc across 1, 2, 3 ranks: byte-identical files and --json; rank-0 failures.
add_test(NAME mpi_dsmc COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_dsmc.sh ${KS_MPIRUN} ${KS_CLI}
         ${CMAKE_CURRENT_BINARY_DIR}/mpi_dsmc_out)
set_tests_properties(mpi_dsmc PROPERTIES LABELS "quick;mpi" TIMEOUT 120)
# A failure on rank 1 alone: agreed (its message reaches rank 0) and not
# agreed (the job is aborted); TIMEOUT catches a hang.
add_executable(test_par_fail test_par_fail.c)
ks_target_flags(test_par_fail)
target_link_libraries(test_par_fail PRIVATE kinsolve)
foreach(mode agreed unagreed)
  add_test(NAME mpi_fail_${mode}
    COMMAND sh -c "out=$(\"$0\" --allow-run-as-root --oversubscribe -np 2 \"$1\" $2 2>&1); rc=$?; echo \"$out\"; test $rc -ne 0 || exit 1; test $2 = unagreed || echo \"$out\" | grep -q 'error: rank 1: injected failure (reported by rank 0)'"
            ${KS_MPIRUN} $<TARGET_FILE:test_par_fail> ${mode})
  set_tests_properties(mpi_fail_${mode} PROPERTIES LABELS "quick;mpi" TIMEOUT 60)
endforeach()
# kinsolve table: alpha rows split over 2 and 3 ranks, byte-identical files
# (the table and the --curves files of every row).
add_test(NAME mpi_table COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_table.sh ${KS_MPIRUN} ${KS_CLI}
         ${CMAKE_CURRENT_BINARY_DIR}/mpi_table_out)
set_tests_properties(mpi_table PROPERTIES LABELS "quick;mpi" TIMEOUT 120)
# kinsolve scene: 2 states dealt to 2 ranks, or shared DSMC ensembles on 3
# ranks; byte-identical files.  Long: it runs the solver (about 10 s idle).
add_test(NAME mpi_scene COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_scene.sh ${KS_MPIRUN} ${KS_CLI}
         ${CMAKE_CURRENT_BINARY_DIR}/mpi_scene_out)
set_tests_properties(mpi_scene PROPERTIES LABELS "long;mpi" TIMEOUT 300)
# The distributed 3D collision operator (FFTW-MPI slabs) against the serial
# one: N = 32, one apply, 2 ranks and 3 (uneven slabs), with and without the
# symmetry reduction; <= 1e-12 relative (test_collision_mpi.c).
add_executable(test_collision_mpi test_collision_mpi.c)
ks_target_flags(test_collision_mpi)
target_link_libraries(test_collision_mpi PRIVATE kinsolve MPI::MPI_C m)
target_compile_definitions(test_collision_mpi PRIVATE KS_HAVE_MPI=1)
foreach(np 2 3)
  add_test(NAME mpi_collision_np${np}
    COMMAND ${KS_MPIRUN} --allow-run-as-root --oversubscribe -np ${np} $<TARGET_FILE:test_collision_mpi>)
  set_tests_properties(mpi_collision_np${np} PROPERTIES LABELS "quick;mpi" TIMEOUT 120)
endforeach()
# kinsolve operator --dim 3 on the distributed operator: 2 ranks (both
# splits) record "ranks" and agree with one rank (mpi_operator.sh).
add_test(NAME mpi_operator COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_operator.sh ${KS_MPIRUN} ${KS_CLI}
         ${CMAKE_CURRENT_BINARY_DIR}/mpi_operator_out)
set_tests_properties(mpi_operator PROPERTIES LABELS "quick;mpi" TIMEOUT 120)
# The distributed 3D solver (CVODE on N_Vector_Parallel) against the serial
# solver at N = 24: one right-hand side and a whole run (test_solver_mpi.c).
add_executable(test_solver_mpi test_solver_mpi.c)
ks_target_flags(test_solver_mpi)
target_link_libraries(test_solver_mpi PRIVATE kinsolve MPI::MPI_C m)
target_compile_definitions(test_solver_mpi PRIVATE KS_HAVE_MPI=1)
add_test(NAME mpi_solver_np2
  COMMAND ${KS_MPIRUN} --allow-run-as-root --oversubscribe -np 2 $<TARGET_FILE:test_solver_mpi>)
set_tests_properties(mpi_solver_np2 PROPERTIES LABELS "long;mpi" TIMEOUT 1200)
# The same at N = 32 (issue 14 item 3), one output point (s = 1).
add_test(NAME mpi_solver_np2_n32
  COMMAND ${KS_MPIRUN} --allow-run-as-root --oversubscribe -np 2 $<TARGET_FILE:test_solver_mpi> 1e-7 1 32)
set_tests_properties(mpi_solver_np2_n32 PROPERTIES LABELS "long;mpi" TIMEOUT 1200)
# kinsolve solve --dim 3 under mpirun -np 2 on the distributed solver (ks_par_solve)
# against the serial CLI run at N = 32: physical output times (root finding),
# rows in s, the final snapshot, refused options (exit 2, no hang), a failing
# rank 0 (mpi_solve.sh).
add_test(NAME mpi_solve COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_solve.sh ${KS_MPIRUN} ${KS_CLI}
         ${CMAKE_CURRENT_BINARY_DIR}/mpi_solve_out 32)
set_tests_properties(mpi_solve PROPERTIES LABELS "long;mpi" TIMEOUT 900)
# kinsolve steady --dim 3 under mpirun -np 2 (KINSOL on N_Vector_Parallel)
# against the serial steady solve at N = 16 (mpi_steady.sh).
add_test(NAME mpi_steady COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_steady.sh ${KS_MPIRUN} ${KS_CLI}
         ${CMAKE_CURRENT_BINARY_DIR}/mpi_steady_out 16)
set_tests_properties(mpi_steady PROPERTIES LABELS "long;mpi" TIMEOUT 900)
# kinsolve solve --dim 3 --snapshots under mpirun -np 2 against the serial
# run at N = 24: the same snapshot/radial file names, columns and rows
# (the first row at or after each time), phi within 1e-6 max phi
# (mpi_snapshots.sh; 22-35 s on the shared machine).
add_test(NAME mpi_snapshots COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_snapshots.sh ${KS_MPIRUN} ${KS_CLI}
         ${CMAKE_CURRENT_BINARY_DIR}/mpi_snapshots_out 24)
set_tests_properties(mpi_snapshots PROPERTIES LABELS "long;mpi" TIMEOUT 300)
