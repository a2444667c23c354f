/* ks_solver_mpi.h — the scaled kinetic equation (3.5) in the collision time
 * s of (3.19), d = 3, integrated by CVODE on N_Vector_Parallel over the
 * ranks of an MPI communicator: the same right-hand side as ks_solver.h
 * (collision term with its conservative fix, skew-symmetric filtered
 * drift with its moment fix, edge absorber) on the x-slabs of
 * ks_collision_mpi.h, with FFTW-MPI slab transforms for the drift and every
 * moment as a slab sum plus MPI_Allreduce.  Only with -DKS_MPI=ON
 * (KS_HAVE_MPI); docs/mpi.md.
 *
 * It has: output at physical times (CVODE root finding on t, broadcast
 * from rank 0), the steady stop and s_max (ks_solver_mpi_advance), the run
 * driver of ks_solver_run (ks_solver_mpi_run) and the KINSOL steady state of
 * ks_steady_solve (ks_solver_mpi_steady).  What it does not have (use
 * ks_solver.h for these): initial states (the caller passes phi, e.g. from
 * ks_solver_init), the T stop, Adams, HCS; the
 * preconditioner is the diagonal one without ks_solver's moment restoration
 * (BDF steps are projected onto mass, momentum and <c^2> as in ks_solver
 * when options.project).  The
 * vector holds the rank's slab (n0 n^2 values; rank 0 also Delta* and t at
 * the end), allocated with malloc. */
#ifndef KS_SOLVER_MPI_H
#define KS_SOLVER_MPI_H

#include <mpi.h>
#include <stddef.h>

#include "kinsolve/ks_collision_mpi.h"
#include "kinsolve/ks_solver.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ks_solver_mpi ks_solver_mpi;

/* Collective.  grid.dim = 3; from o are used: rtol, atol, max_steps,
 * max_order, gmres_maxl, filter_order, absorb, absorb_r, absorb_heat,
 * dstar_weight, project, collision (its symmetry: the group of phi, as
 * ks_collision_symmetry reports for the serial solver); KS_EUNSUPPORTED for
 * method Adams, hcs, drift_fix = 0, drift_form = 0 or collision_fn. */
int ks_solver_mpi_create(const ks_grid *g, const ks_model *m, const ks_solver_options *o, MPI_Comm comm,
                         ks_solver_mpi **out);
int ks_solver_mpi_slab(const ks_solver_mpi *S, ptrdiff_t *n0, ptrdiff_t *x0);
/* Collective: the state (the rank's slab of phi, Delta* > 0) at s = 0, t = 0. */
int ks_solver_mpi_set_state(ks_solver_mpi *S, const double *phi, double delta_star);
/* Collective: integrates to s_out > current s. */
int ks_solver_mpi_advance_s(ks_solver_mpi *S, double s_out);
/* Collective: every field of ks_solver_get_state for the current state
 * (zeta exact: one collision evaluation). */
int ks_solver_mpi_get_state(ks_solver_mpi *S, ks_solver_state *st);
/* Collective: F = the right-hand side at (phi slab, Delta*), the rank's
 * slab of d phi/ds, and *dD = d(Delta*)/ds (for tests against ks_solver_rhs). */
int ks_solver_mpi_rhs(ks_solver_mpi *S, const double *phi, double delta_star, double *F, double *dD);
/* Collective: advance to s = target (by_t = 0) or to the physical time
 * t = target (by_t = 1, root finding), stopping early at the steady state
 * (|zeta| < options.steady_tol) or s_max, as ks_solver_advance_s/_t. */
int ks_solver_mpi_advance(ks_solver_mpi *S, int by_t, double target, ks_solver_stop *why);
/* Observer of ks_solver_mpi_run, called on every rank at every row
 * (smp->phi = the rank's slab); a status that differs between ranks is
 * agreed (the lowest failing rank's) before the run goes on or stops. */
typedef int (*ks_solver_mpi_observer)(const ks_solver_mpi *S, const ks_solver_sample *smp, void *user);
/* Collective: ks_solver_run for the distributed solver (rows, stops, tail
 * watch, lambda fit, error estimates, rows flagged KS_SAMPLE_SNAPSHOT as
 * ks_solver_run flags them, the same flags on every rank, so that the
 * observer may gather phi there); o->observer is ignored (obs is used). */
int ks_solver_mpi_run(ks_solver_mpi *S, const ks_solver_run_options *o, ks_solver_mpi_observer obs, void *user,
                      ks_solver_run_result *r);
/* Collective: the KINSOL steady state of ks_steady_solve (same equations,
 * preconditioner and options), on N_Vector_Parallel; on success the state is
 * the steady state. */
int ks_solver_mpi_steady(ks_solver_mpi *S, const ks_steady_options *o, ks_steady_result *res);
/* Collective: the whole phi (n^3 values, row-major) on rank root. */
int ks_solver_mpi_gather(const ks_solver_mpi *S, int root, double *phi);
/* Collective: ks_solver_radial of the current phi, on every rank. */
int ks_solver_mpi_radial(const ks_solver_mpi *S, int nbins, double *r, double *f, long *count);
/* The distributed collision operator in use (its symmetry and options). */
const ks_collision_mpi *ks_solver_mpi_collision(const ks_solver_mpi *S);
/* Where this rank's time went (MPI_Wtime, seconds since create):
 * reduce_s/_n: the solver's own MPI_Allreduce/MPI_Bcast (moments, fixes,
 * projection, state, root function, KINSOL residual), each including the
 * wait for the other ranks; drift_s/_n: the drift's FFTW-MPI transforms
 * (local FFTs, transposes and waiting); op_*: ks_collision_mpi_stats.  Not
 * counted: the reductions inside CVODE/KINSOL's vector operations (norms
 * and dot products of N_Vector_Parallel). */
typedef struct ks_solver_mpi_timing {
  double reduce_s, drift_s;
  long reduce_n, drift_n;
  double op_transform_s, op_exchange_s, op_wait_s;
  long op_applies;
  int op_ffts;
} ks_solver_mpi_timing;
void ks_solver_mpi_timing_get(const ks_solver_mpi *S, ks_solver_mpi_timing *t);
/* Collective: ks_collision_mpi_time_transpose of the solver's operator
 * (one bare transpose of the grid's modes, the communication of one FFT). */
int ks_solver_mpi_time_transpose(ks_solver_mpi *S, int repeat, double *sec);
/* CVODE statistics as ks_solver_get_stats. */
void ks_solver_mpi_get_stats(const ks_solver_mpi *S, ks_solver_stats *st);
/* CVODE steps and right-hand sides so far. */
void ks_solver_mpi_counts(const ks_solver_mpi *S, long *steps, long *rhs);
const char *ks_solver_mpi_error(const ks_solver_mpi *S);
void ks_solver_mpi_free(ks_solver_mpi **S);

#ifdef __cplusplus
}
#endif
#endif
