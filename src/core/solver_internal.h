/* solver_internal.h — private state shared by solver.c and solver_steady.c,
 * and the few helpers the distributed solver (solver_mpi.c) shares. */
#ifndef KS_SOLVER_INTERNAL_H
#define KS_SOLVER_INTERNAL_H

#include "kinsolve/ks_solver.h"

#include <complex.h>
#include <stddef.h>
#include <fftw3.h>
#include <sundials/sundials_config.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sundials/sundials_nvector.h>
#include <kinsol/kinsol_ls.h>

#if SUNDIALS_VERSION_MAJOR >= 7
#define KS_SUN_COMM SUN_COMM_NULL
#else
#define KS_SUN_COMM NULL
#endif

struct ks_solver {
  ks_grid g;
  ks_model m;
  ks_solver_options o;
  size_t np;          /* n^d */
  double cell;        /* h^d */
  double *c1;         /* 1D coordinates c_j */
  double *ct;         /* c_j with the periodic edge point c_0 = -L set to 0 */
  double *c2;         /* c^2 per grid point */
  double *g0;         /* pi^{-d/2} exp(-c^2) per grid point */
  double *nu;         /* approximate loss frequency (preconditioner) */
  double *absorb;     /* edge absorber rate per grid point */
  double *D;          /* drift term div(c phi) */
  double *wphi;       /* work: n^d */
  /* spectral drift */
  size_t nc;          /* complex coefficients n^{d-1}(n/2+1) */
  double *fr;
  fftw_complex *fc, *acc;
  fftw_plan fwd, bwd;
  double *kd;         /* derivative wave numbers per index (Nyquist -> 0) */
  double *sig;        /* drift filter per index */
  double *sig0;       /* initial-data filter per index */
  double *cta;        /* [d][n^d] ct along each axis at each point */
  double *cax;        /* [d][n^d] c along each axis at each point (no index arithmetic in the moment loops) */
  double *kax;        /* [d][nc] derivative wave number along each axis */
  double *kf;         /* [nc] drift filter / n^d */
  ks_collision *op;
  /* SUNDIALS */
  SUNContext ctx;
  void *cv;
  N_Vector y, dky, atol;
  SUNNonlinearSolver nls;
  SUNLinearSolver ls;
  int cv_ready;
  double s_cur;
  double t_target;
  double dstar_stop;  /* > 0: advances stop where Delta* reaches it (T = T_stop) */
  double gamma;       /* BDF preconditioner gamma */
  double last_zeta;
  double arate;       /* current absorber rate (absorb + absorb_heat max(0,-zeta)) */
  long ncoll;
  long roots;
  double z0;          /* |zeta| at the start of a run (progress estimate) */
  const double *wref; /* frozen weights of the conservative fixes (ks_solver_rhs), else NULL */
  char err[KS_MSG_MAX];
};

/* J into out (spectral operator or the test hook); counts evaluations. */
int ks_solver_collision_eval(ks_solver *S, const double *phi, double delta_star, double *out);
/* Reinitialises CVODE at the current s from phi and Delta*. */
int ks_solver_restart(ks_solver *S, const double *phi, double delta_star, double t);
/* Grid moments helpers. */
/* Edge absorber term (moment-corrected) into A. */
void ks_solver_absorber(ks_solver *S, const double *phi, double rate, double *A);
void ks_solver_moments(const ks_solver *S, const double *phi, ks_grid_moments *mo);

/* Shared with the distributed solver (solver_mpi.c): every field of a state
 * row finite (solver_run.c); append a row, growing r->rows (solver_run.c);
 * a steady result's moments from the state (solver_steady.c). */
int ks_solver_state_finite(const ks_solver_state *st);
int ks_solver_rows_push(ks_solver_run_result *r, int *cap, const ks_solver_state *st);
void ks_solver_steady_fill(ks_steady_result *res, const ks_solver_state *st);
/* KINSOL's preconditioner setup that does nothing (solver_steady.c). */
int ks_solver_kin_psetup_none(N_Vector u, N_Vector us, N_Vector f, N_Vector fs, void *ud);
/* KINSOL's options, SPGMR and the preconditioner for the steady solve
 * (solver_steady.c, also solver_mpi.c): KIN_SUCCESS or the failing flag
 * (KIN_MEM_FAIL with *ls NULL: no memory).  After KINSol: the counts into
 * res; for flag < 0 returns 1 with the failure in err (its old text kept
 * as the cause). */
int ks_solver_kin_setup(void *kin, N_Vector u, SUNContext ctx, const ks_steady_options *o, void *user,
                        KINLsPrecSolveFn psolve, SUNLinearSolver *ls);
int ks_solver_kin_result(void *kin, int flag, ks_steady_result *res, char *err, size_t errlen);
/* The run driver's pieces (solver_run.c), shared by ks_solver_run and
 * ks_solver_mpi_run: fraction done; tail-mass bookkeeping (KS_EDOMAIN with
 * o->strict); the next output target (0: the run is over); the final row,
 * status, lambda fit and the error estimates. */
double ks_solver_run_progress(const ks_solver_run_options *o, double s_max, double steady_tol, double z0,
                              const ks_solver_state *st);
int ks_solver_run_tail(ks_solver_run_result *r, const ks_solver_run_options *o, const ks_solver_state *st,
                       char *err, size_t errlen);
int ks_solver_run_next(const ks_solver_run_result *r, const ks_solver_run_options *o, const ks_solver_state *st,
                       int *k, int *by_t, double *target);
void ks_solver_run_finish(ks_solver_run_result *r, const ks_solver_run_options *o, int rc,
                          const ks_solver_state *st);
/* The snapshots due at a row: the first row with t >= snaps[k] (relative
 * 1e-12) takes snaps[k]; 1 with *snap_time = the next one due (advancing
 * *isnap), 0 when none is left for this row.  Call until 0. */
int ks_solver_run_snap(const ks_solver_run_options *o, const ks_solver_state *st, int *isnap, double *snap_time);

#endif
