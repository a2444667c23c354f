/* ks_par.h — the ranks of an MPI job (kinsolve built with -DKS_MPI=ON,
 * docs/mpi.md).  Without MPI every function behaves as for a job of one rank,
 * so callers need no #ifdef.  App layer (src/app/par.c): the core never
 * calls it.
 *
 * Rules the commands follow so that a job never hangs: every rank makes the
 * same sequence of collective calls; a failure that may differ between ranks
 * (a file rank 0 writes, memory) is passed through ks_par_agree before the
 * next collective; ks_par_finish aborts the job (MPI_Abort) for a failure
 * that was not agreed, as the last resort. */
#ifndef KS_PAR_H
#define KS_PAR_H

#include <stddef.h>

#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_scene.h"
#include "kinsolve/ks_solver.h"

#ifdef __cplusplus
extern "C" {
#endif

/* MPI_Init (once, from main).  Ranks other than 0 then publish no file
 * (ks_io_set_writer(0)).  Returns 0 on success. */
int ks_par_init(int *argc, char ***argv);
/* The process's exit status: MPI_Finalize after a success or an agreed
 * failure; MPI_Abort(rc) after a failure the other ranks do not know of. */
int ks_par_finish(int rc);
int ks_par_rank(void);  /* 0 without MPI */
int ks_par_size(void);  /* 1 without MPI */
int ks_par_enabled(void); /* 1 if built with MPI */

/* Collective.  Every rank passes its status rc and message; returns, on
 * every rank, the status of the lowest failing rank (0 if none) and copies
 * that rank's message into msg (msglen bytes).  *who (may be NULL) gets that
 * rank. */
int ks_par_agree(int rc, char *msg, size_t msglen, int *who);
/* The same, choosing among the failing ranks the one with the lowest key
 * (e.g. the index of its first failing task) instead of the lowest rank. */
int ks_par_agree_key(int rc, long key, char *msg, size_t msglen, int *who);

/* Collective: the sum of x over the ranks (for timings, not results). */
double ks_par_sum(double x);

/* Independent tasks 0..n-1 split in contiguous blocks: the owner of task k. */
int ks_par_owner(long k, long n);
/* Collective: items[0..n-1] of `size` bytes each, item k filled by its
 * owner, become complete on every rank. */
int ks_par_allgather_items(void *items, long n, size_t size);
/* Tasks of unequal cost dealt round-robin: the owner of task k is k mod
 * size; the gather that goes with it. */
int ks_par_owner_cyclic(long k);
int ks_par_allgather_cyclic(void *items, long n, size_t size);

/* Collective: the files the other ranks captured (ks_io_set_capture) are
 * sent to rank 0, which writes each atomically, in rank order; the captures
 * are then cleared.  Returns rank 0's write status on rank 0, 0 elsewhere
 * (pass it through ks_par_agree). */
int ks_par_flush_files(void);

/* Shares the ensemble of h between the ranks (ks_dsmc_set_partition with the
 * MPI exchange); a no-op for one rank.  Every rank must then run h. */
int ks_par_dsmc_attach(ks_dsmc *h);

/* Seconds this process spent in the data exchanges (ks_par_allgather_items,
 * the DSMC exchange; MPI_Wtime around them), and waiting at the barrier
 * before each (load imbalance).  ks_par_agree is not counted. */
double ks_par_comm_seconds(void);
double ks_par_wait_seconds(void);

/* ---- the distributed 3D solver (src/app/solve_mpi.c, ks_solver_mpi.h) ---- */

/* Where the distributed runs' time went, summed over the runs: rank 0's
 * wall and CPU seconds of the runs and the CPU of all ranks; rank 0's
 * seconds in the solver's own reductions and the drift's FFTW-MPI
 * transforms (ks_solver_mpi_timing), in the operator's transforms and
 * exchanges; the transforms' count; one bare FFTW-MPI transpose of the grid
 * (median of 7, measured after the runs); the reductions inside CVODE's
 * vector operations are not timed. */
typedef struct ks_par_comm {
  double wall_s, cpu_s, cpu_all_s;
  double reduce_s, drift_s, op_transform_s, op_exchange_s, op_wait_s, transpose_s;
  long reduce_n, transforms_n;
} ks_par_comm;

/* NULL if ks_par_solve can run c, else the option it lacks and why. */
const char *ks_par_solve_unsupported(const ks_solve_config *c);
/* Collective: ks_solve on the distributed solver (d = 3): the runs one
 * after the other, each over all ranks; rank 0 writes run_<i>.tsv (header
 * with ranks=K), the final snapshot and radial files, sonine_<i>.tsv and
 * temperature.png.  The returned status is the same on every rank; comm
 * (may be NULL) gets the timings.
 * KS_EUNSUPPORTED without MPI or for what ks_par_solve_unsupported names. */
int ks_par_solve(const ks_solve_config *c, ks_solve_result *res, ks_scene_log_fn log, void *user, char *msg,
                 size_t msglen, ks_par_comm *comm);
/* Collective: the KINSOL steady state (ks_solver_mpi_steady) from a
 * Gaussian at T0 (symmetry as so->collision.symmetry resolves on it); rank 0
 * writes steady.tsv, steady_radial.tsv and steady_snapshot.tsv into out, as
 * `kinsolve steady` does.  The same status on every rank. */
int ks_par_steady(const ks_grid *g, const ks_model *m, const ks_solver_options *so, double T0,
                  const ks_steady_options *ko, const char *out, const char *header, ks_steady_result *res,
                  char *msg, size_t msglen);

#ifdef __cplusplus
}
#endif
#endif
