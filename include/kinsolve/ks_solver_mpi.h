/* ks_solver_mpi.h — the scaled kinetic equation (3.5) in the collision time
 * s of (3.19), d = 3, integrated by CVODE on N_Vector_Parallel over the
 * ranks of an MPI communicator: the same right-hand side as ks_solver.h
 * (collision term with its conservative fix, skew-symmetric filtered
 * drift with its moment fix, edge absorber) on the x-slabs of
 * ks_collision_mpi.h, with FFTW-MPI slab transforms for the drift and every
 * moment as a slab sum plus MPI_Allreduce.  Only with -DKS_MPI=ON
 * (KS_HAVE_MPI); docs/mpi.md.
 *
 * What it does not have (use ks_solver.h for these): initial states (the
 * caller passes phi, e.g. from ks_solver_init), output times by root
 * finding, steady stop, KINSOL, Adams; the preconditioner is the diagonal
 * one without ks_solver's moment restoration (BDF steps are projected onto
 * mass, momentum and <c^2> as in ks_solver when options.project).  The
 * vector holds the rank's slab (n0 n^2 values; rank 0 also Delta* and t at
 * the end), allocated with malloc. */
#ifndef KS_SOLVER_MPI_H
#define KS_SOLVER_MPI_H

#include <mpi.h>
#include <stddef.h>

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
/* Collective: s, t, T, Delta*, zeta (last right-hand side), a2 and the mass
 * of the current state (st->mass_err = mass - 1; other fields 0). */
int ks_solver_mpi_get_state(ks_solver_mpi *S, ks_solver_state *st);
/* Collective: F = the right-hand side at (phi slab, Delta*), the rank's
 * slab of d phi/ds, and *dD = d(Delta*)/ds (for tests against ks_solver_rhs). */
int ks_solver_mpi_rhs(ks_solver_mpi *S, const double *phi, double delta_star, double *F, double *dD);
/* CVODE steps and right-hand sides so far. */
void ks_solver_mpi_counts(const ks_solver_mpi *S, long *steps, long *rhs);
const char *ks_solver_mpi_error(const ks_solver_mpi *S);
void ks_solver_mpi_free(ks_solver_mpi **S);

#ifdef __cplusplus
}
#endif
#endif
