/* ks_solver.h — deterministic solver of the homogeneous kinetic equation of
 * the Delta model in the scaled form of (3.5): with s of (3.19)
 * (ds/dt = 1/Delta*, no g_e) and J = g_e n* J_B[phi; Delta*] (ks_collision),
 *   d phi/ds     = J - (zeta/2) div_c(c phi),
 *   d(Delta*)/ds  = (zeta/2) Delta*,        dt/ds = Delta*,
 *   zeta         = -(2/d) int c^2 J dc     (discrete J; = g_e zeta*_B),
 * so that T = 1/(2 Delta*^2) obeys dT/ds = -zeta T (3.18).  CVODE (Adams +
 * fixed point, or BDF + matrix-free GMRES) on a fixed grid in c; the steady
 * state J[phi; Delta*] = 0 also by KINSOL Newton-Krylov (ks_steady_*).
 * Method notes: src/core/solver.c; the run driver and lambda: src/core/solver_run.c;
 * files of the solver (snapshots, run TSV, progress): ks_io.h (src/output). */
#ifndef KS_SOLVER_H
#define KS_SOLVER_H

#include <stddef.h>

#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
  KS_SOLVER_ADAMS = 0, /* Adams-Moulton + fixed-point iteration (default) */
  KS_SOLVER_BDF = 1    /* BDF + matrix-free GMRES, diagonal preconditioner */
} ks_solver_method;

/* Optional replacement of the collision term (tests of the integrator):
 * J = term[phi] at Delta*, same conventions as ks_collision_apply.  It must
 * conserve mass (and momentum) identically, like the spectral operator. */
typedef int (*ks_solver_collision_fn)(void *ctx, const double *phi, double delta_star,
                                      double *J);

/* Directions of the collision quadrature the solver uses in 2D. */
#define KS_SOLVER_DIRS_2D 16
#define KS_SOLVER_LR_TOL_2D 1e-6
/* ... and in 3D (offset direction set; docs/solver3d.md). */
#define KS_SOLVER_DIRS_3D 32
#define KS_SOLVER_LR_TOL_3D 1e-6
#define KS_SOLVER_GRID_3D 40
/* 3D integrator tolerances: the default 3D scene's T(t), a2(t) errors are
 * set by the grid (N = 40: 2.1e-4 against N = 64 for rtol 1e-6 .. 1e-8,
 * data/bench/solver3d_conv); rtol 1e-7 keeps the late decay of zeta clean
 * for the lambda fit (docs/solver3d.md). */
#define KS_SOLVER_RTOL_3D 1e-7
#define KS_SOLVER_ATOL_3D 1e-10

/* Default edge absorber: rate 1 + 400 max(0, -zeta) beyond |c| = 0.7 L
 * (src/solver.c); in 3D rate 20: the absorber's own decay modes (rate
 * ~0.085 K in 3D, 0.18 K in 2D) then lie above the hydrodynamic one, and N = 40 has the T(t)
 * error that N = 48 had with rate 1 (docs/solver3d.md). */
#define KS_SOLVER_ABSORB 1.0
#define KS_SOLVER_ABSORB_3D 20.0
/* 3D: BDF order at most 3.  At orders 4-5 the steps stall at the stability
 * limit of the drift's near-imaginary modes on the cooling branch
 * (docs/solver3d.md). */
#define KS_SOLVER_MAX_ORDER_3D 3
#define KS_SOLVER_ABSORB_R 0.7
#define KS_SOLVER_ABSORB_HEAT 400.0

typedef struct ks_solver_options {
  ks_solver_method method;
  double rtol, atol;   /* CVODE tolerances (atol on phi, scaled to max phi0) */
  long max_steps;      /* CVodeSetMaxNumSteps (per advance call) */
  int max_order;       /* CVodeSetMaxOrd; 0 = CVODE's default (5 BDF, 12 Adams) */
  int fp_accel;        /* Anderson vectors of the fixed-point solver (0 = none) */
  int gmres_maxl;      /* Krylov dimension for BDF */
  int threads;         /* threads of the collision operator (0 = 1) */
  int filter_order;    /* exponential filter exp(-36 (k/k_N)^p) on the drift
                          term, per axis; 0 = off (default 36) */
  int init_filter_order; /* filter applied to square/file initial data;
                          0 = none (default 8) */
  int drift_fix;       /* 1 (default): conservative fixes: the drift's grid
                          moments of 1, c, c^2 set to their exact values and
                          J's moments of 1, c to 0 (src/solver.c); 0 = off */
  int drift_form;      /* 1 (default): skew-symmetric drift (stable on the
                          heating branch); 0: conservative d_a(c_a phi) */
  double dstar_weight; /* extra weight of Delta* and t in CVODE's error norm,
                          on top of sqrt(n^d) (default 1) */
  int project;         /* 1 (default): BDF steps are projected onto mass = 1,
                          momentum = 0, <c^2> = d/2 (CVodeSetProjFn) */
  double absorb;       /* rate of the edge absorber (default 0 = off),
                          moment-corrected (src/solver.c) */
  double absorb_r;     /* it acts beyond |c| = absorb_r L (default 0.7) */
  double absorb_heat;  /* extra rate per unit contraction: the rate is
                          absorb + absorb_heat max(0, -zeta) (default 400) */
  int hcs;             /* 1: no energy injection (Delta = 0): homogeneous
                          cooling; T in units of T(0), t in l/sqrt(T(0)/m) */
  double steady_tol;   /* stop when |dT/ds|/T = |zeta| < steady_tol (0 = off) */
  double s_max;        /* never integrate past this s */
  ks_collision_options collision; /* .symmetry: auto (0) = the group of the initial
                                    state, resolved in ks_solver_init */
  ks_solver_collision_fn collision_fn; /* NULL: the spectral operator */
  void *collision_ctx;
} ks_solver_options;

void ks_solver_options_default(const ks_grid *g, ks_solver_options *o);

/* Valid ranges of the solver (written only here; the CLI and the scene
 * parser check through ks_solver_options_check). */
#define KS_SOLVER_GRID_MIN 8
#define KS_SOLVER_GRID_MAX 512
#define KS_SOLVER_L_MIN 2.0
#define KS_SOLVER_L_MAX 100.0
#define KS_SOLVER_RTOL_MIN 1e-14
#define KS_SOLVER_RTOL_MAX 1e-2
#define KS_SOLVER_ATOL_MIN 1e-18
#define KS_SOLVER_ATOL_MAX 1e-2
#define KS_SOLVER_DIRS_MIN 4
#define KS_SOLVER_DIRS_MAX 4096
#define KS_SOLVER_FILTER_MAX 256

/* Checks grid (even n in [GRID_MIN, GRID_MAX], L in [L_MIN, L_MAX]), model
 * (ks_model_check; dim = grid dim) and options; msg (may be NULL) names the
 * field and the value, e.g. "grid.n = 7: must be even, 8 <= n <= 512".
 * ks_solver_create refuses what this refuses. */
int ks_solver_options_check(const ks_grid *g, const ks_model *m, const ks_solver_options *o,
                            char *msg, size_t msglen);

/* The solver's box rule: L = 2 + 0.7 sqrt(N) in 2D (a finer spacing than the
 * operator's ks_grid_default_L, which leaves the discrete steady state nearly
 * non-unique at N <= 64), ks_grid_default_L in 3D. */
double ks_solver_default_L(int dim, int n);

/* Accuracy-driven configuration (`kinsolve --tol`): the cheapest measured
 * (grid, directions, rtol) whose max relative T(t) error on the default
 * scene (alpha = 0.8, T0 = 200 and 10) is <= tol.  d = 2: 40 times in
 * (0, 10] against N = 96, rtol = 1e-10, 32 directions (below the best row:
 * that reference itself, *err = 0).  d = 3: 40 times in (0, 4] against
 * N = 64, rtol = 1e-9, lr_tol 1e-7 (data/bench/solver3d_conv; below the
 * best row: KS_EUNSUPPORTED).  *err gets the measured error.  KS_EINVAL for
 * tol outside [1e-8, 1e-2].  The calibration is for one scene: a heating or
 * strongly inelastic scene may need a larger box (the tail-mass check tells). */
int ks_solver_config_for_tol(int dim, double tol, int *n, int *dirs, double *rtol, double *err);

typedef struct ks_solver ks_solver;

int ks_solver_create(const ks_grid *g, const ks_model *m, const ks_solver_options *o,
                     ks_solver **out);
/* Bytes one solver needs at its peak (create + init: grid arrays, CVODE and
 * its nonlinear/linear solver vectors (BDF: gmres_maxl + 1 Krylov vectors),
 * the collision operator by ks_collision_memory_estimate, the initial data),
 * without allocating any of it.  Threads: o->threads operator threads.  Runs
 * side by side need this each.  Measured against peak RSS: docs/reliability.md. */
int ks_solver_memory_estimate(const ks_grid *g, const ks_model *m, const ks_solver_options *o,
                              size_t *bytes);
void ks_solver_free(ks_solver **s);

/* Initial state at s = t = 0 with temperature T0 (T0 = 1 in HCS mode).
 * gauss/square/bigauss from ks_grid_fill_init (square: filtered).  The data
 * are normalised to unit mass and corrected to <c^2> = d/2 exactly on the
 * grid by adding beta (d/2 - c^2) pi^{-d/2} e^{-c^2}.  file:PATH is read by
 * the caller (ks_snapshot_load, ks_io.h) and passed to ks_solver_init_data;
 * here it is refused.  On failure ks_solver_error() says why. */
int ks_solver_init(ks_solver *s, const ks_init *init, double T0);
/* Initial state from file data (n^d grid values): filtered like square
 * data (init_filter_order), then as ks_solver_set_state. */
int ks_solver_init_data(ks_solver *s, const double *phi, double T0);
/* Same from explicit grid values (copied, normalised and corrected); with
 * symmetry auto the operator is reduced to the data's group, as by init. */
int ks_solver_set_state(ks_solver *s, const double *phi, double T0);

/* Angular average of the current phi on nbins shells of width L/nbins:
 * r[i] (shell centre), f[i] (mean of phi over the grid points of shell i;
 * 0 if empty) and count[i] (points; may be NULL).  Written to files by
 * ks_radial_write (ks_io.h). */
int ks_solver_radial(const ks_solver *s, int nbins, double *r, double *f, long *count);

/* The edge layer of the box whose mass measures truncation of the tails,
 * and the default threshold above which a run warns (or fails, strict). */
#define KS_SOLVER_TAIL_LAYER 0.85
#define KS_SOLVER_TAIL_WARN 1e-8

typedef struct ks_solver_state {
  double s, t, T, delta_star;
  double zeta;      /* = -dlnT/ds = g_e zeta*_B (discrete) */
  double zeta_star; /* zeta / g_e: Boltzmann zeta*_B(alpha, Delta*) */
  double a2, a3;
  double mass_err;  /* int phi - 1 */
  double mom_err;   /* |int c phi| */
  double m2_err;    /* <c^2> - d/2 */
  double min_phi;   /* min phi / max phi */
  double neg_mass;  /* int max(-phi, 0) */
  double tail_mass; /* int |phi| over the edge layer max_i |c_i| > KS_SOLVER_TAIL_LAYER L */
} ks_solver_state;
int ks_solver_get_state(ks_solver *s, ks_solver_state *st);
/* Current phi (n^d values). */
const double *ks_solver_phi(const ks_solver *s);
const ks_grid *ks_solver_grid(const ks_solver *s);
/* The collision operator in use (NULL with collision_fn), e.g. for
 * ks_collision_symmetry after ks_solver_init. */
const ks_collision *ks_solver_collision(const ks_solver *s);
/* The drift term div_c(c phi) exactly as the integrator uses it (filtered). */
int ks_solver_drift(ks_solver *s, const double *phi, double *D);

/* The right-hand side of the scaled system exactly as the integrator uses
 * it (collision term with the conservative fixes, drift, absorber):
 * F[0..n^d) = d phi/ds and F[n^d] = d(Delta*) / ds at the state (phi,
 * Delta* > 0).  absorb_rate < 0: the absorber rate of the run's rule
 * (absorb + absorb_heat max(0, -zeta)); >= 0: that rate (e.g. frozen at a
 * steady state, where the rule has a kink at zeta = 0).  wref: NULL, or
 * n^d values whose |.| replace |phi| as the weights of the conservative
 * fixes (operator, solver, drift, absorber): with wref = phi_st the
 * right-hand side is smooth in phi, and its centred difference about phi_st
 * is linear in the direction (ks_spectrum.h).  The solver's state is not
 * changed. */
int ks_solver_rhs(ks_solver *s, const double *phi, double delta_star, double absorb_rate,
                  const double *wref, double *F);

/* Why an advance returned. */
typedef enum {
  KS_SOLVER_REACHED = 0, /* the requested s or t */
  KS_SOLVER_STEADY = 1,  /* |zeta| < steady_tol */
  KS_SOLVER_SMAX = 2,    /* s_max */
  KS_SOLVER_TSTOP = 3    /* T reached the value set by ks_solver_set_stop_T */
} ks_solver_stop;

/* T_stop > 0: every later advance (and ks_solver_run) stops where T crosses
 * T_stop, from either side (CVODE root finding on Delta*), with
 * why = KS_SOLVER_TSTOP and the state there; 0 switches it off.  Used to
 * switch a protocol parameter at a given temperature (the Kovacs scene). */
int ks_solver_set_stop_T(ks_solver *s, double T_stop);

/* Advance to s = s_out, or to physical time t = t_out (root finding on t),
 * stopping early at steady state or s_max.  On a CVODE failure returns
 * KS_ENUMERIC/KS_ECONV and ks_solver_error() says why; the state stays at
 * the last successful step. */
int ks_solver_advance_s(ks_solver *s, double s_out, ks_solver_stop *why);
int ks_solver_advance_t(ks_solver *s, double t_out, ks_solver_stop *why);
/* The handle's last error: one line naming what failed (and the value). */
const char *ks_solver_error(const ks_solver *s);

typedef struct ks_solver_stats {
  long steps, rhs_evals, collision_evals, nonlin_iters, nonlin_fails, err_fails,
      lin_iters, prec_solves, roots;
  double last_step;
  int last_order;
} ks_solver_stats;
void ks_solver_get_stats(const ks_solver *s, ks_solver_stats *st);

/* Least-squares fit of ln|y| = c - lambda x over the samples whose |y| lies
 * in [ylo, yhi] (a late-time exponential decay, e.g. y = zeta(s)); *err is
 * the standard error of lambda.  KS_EINVAL with fewer than 3 samples. */
int ks_solver_fit_decay(const double *x, const double *y, int n, double ylo, double yhi,
                        double *lambda, double *err, int *used);

/* ---- the hydrodynamic decay rate lambda (src/solver_run.c) ----
 *
 * The one procedure for the solver's lambda (solve, table, bench): along a
 * relaxation sampled at rows (s, zeta), with lambda_ref the Sonine value
 * (3.22):
 *   zeta_floor = max |zeta| over the rows with s >= 20/lambda_ref (0 if the
 *                run stopped before: its stop is then above the floor);
 *   window     = the contiguous rows from the first with 0 < |zeta| <=
 *                1e-3 lambda_ref while max(300 zeta_floor, 1e-14) <= |zeta|
 *                <= 1e-3 lambda_ref and zeta keeps its sign (the linear
 *                regime above the floor; zeta < 0 on the heating branch);
 *   lambda     = least squares of ln|zeta| = c - lambda s over the window
 *                (at least 6 rows), err = max(standard error, |difference
 *                of the fits over the two halves of the window|). */
typedef struct ks_lambda_fit {
  double lambda, err;
  double zeta_floor;
  int first, last; /* window rows; used = last - first + 1 */
  int used;
} ks_lambda_fit;
int ks_solver_fit_lambda(const ks_solver_state *rows, int n, double lambda_ref, ks_lambda_fit *f);

/* ---- the run driver (src/solver_run.c): the one advance/sample loop ---- */

/* A sample handed to the observer at every output row. */
#define KS_SAMPLE_SNAPSHOT 1u /* the row is the first at or after snap_time */
typedef struct ks_solver_sample {
  const ks_solver_state *st;
  int index;         /* row number; 0 = the starting state */
  unsigned flags;    /* KS_SAMPLE_* */
  double snap_time;  /* with KS_SAMPLE_SNAPSHOT: the requested time */
  const double *phi; /* grid values (n^d) at the row */
  double progress;   /* fraction of the run done, 0..1 (by s or t; an estimate
                        when the run ends at the steady stop) */
  double elapsed;    /* wall seconds since the run started */
} ks_solver_sample;
/* Returns KS_OK to go on, any other status to stop the run with it. */
typedef int (*ks_solver_observer)(const ks_solver *s, const ks_solver_sample *smp, void *user);

typedef struct ks_solver_run_options {
  const double *times; /* rows at these physical times (ntimes > 0), else */
  int ntimes;
  double ds;           /* rows every ds in s until the solver stops (default 2) */
  double s_end;        /* without times: stop at the first row with s >= s_end (0 = none) */
  const double *snaps; /* rows flagged KS_SAMPLE_SNAPSHOT: the first with t >= snaps[k] */
  int nsnaps;
  double lambda_ref;   /* > 0: fit lambda (ks_solver_fit_lambda) with this reference */
  double tail_warn;    /* tail-mass threshold (default KS_SOLVER_TAIL_WARN; 0 = off) */
  int strict;          /* 1: exceeding it stops the run with KS_EDOMAIN */
  ks_solver_observer observer; /* may be NULL */
  void *user;
} ks_solver_run_options;
void ks_solver_run_options_default(ks_solver_run_options *o);
/* Checks the run options; msg names the field and value. */
int ks_solver_run_options_check(const ks_solver_run_options *o, char *msg, size_t msglen);

typedef struct ks_solver_run_result {
  ks_solver_state *rows; /* every output row (owned; ks_solver_run_result_free) */
  int nrows;
  ks_solver_state fin;   /* the last state (the last row, or the state after a failure) */
  ks_solver_stop stop;
  int status;            /* KS_OK or the failure (ks_solver_error says why) */
  ks_lambda_fit lambda;  /* lambda.lambda NaN without a fit */
  double T_err, a2_err;  /* remaining relaxation |X'|/lambda at the end */
  double tail_max;       /* largest tail_mass seen */
  int tail_flag;         /* tail_max exceeded tail_warn */
  double wall;
  ks_solver_stats stats;
} ks_solver_run_result;
/* Runs the solver from its current state: a row at the start, then at
 * each of the ntimes physical times, or every ds in s until steady, s_max
 * or s_end.  Each row is stored in r->rows and passed to the observer.
 * Returns the status (also in r->status). */
int ks_solver_run(ks_solver *s, const ks_solver_run_options *o, ks_solver_run_result *r);
void ks_solver_run_result_free(ks_solver_run_result *r);

/* Split of `threads` between n independent runs: outer runs at once,
 * inner threads inside each collision operator. */
void ks_solver_thread_split(int threads, int n, int *outer, int *inner);

/* ---- direct steady state (KINSOL) ---- */
typedef struct ks_steady_options {
  double fnorm_tol;   /* KINSOL scaled residual tolerance (default 1e-11) */
  double pre_s;       /* integrate this far in s (Adams) before Newton (default 10) */
  int max_iters;      /* Newton iterations (default 50) */
  int maxl;           /* GMRES dimension (default 60) */
  int print_level;    /* KINSetPrintLevel (0 = silent, default; 1 = per iteration on stdout) */
} ks_steady_options;
void ks_steady_options_default(ks_steady_options *o);

typedef struct ks_steady_result {
  double delta_star, T, a2, a3, zeta_residual, res_norm, mass_err, mom_err, m2_err;
  long newton_iters, lin_iters, func_evals;
} ks_steady_result;

/* Solves  J[phi; D] + (M - 1) M0 + sum_i P_i M_i = 0  and  <c^2> - d/2 = 0
 * for (phi, D) on the solver's grid, M = mass, P = momentum,
 * M0 = pi^{-d/2} e^{-c^2}, M_i = 2 c_i M0 (fixing the mass and momentum
 * directions J cannot change); the last equation removes the scale freedom
 * (phi_l(c) = l^d phi(l c), D/l).  Starts from the solver's current state
 * advanced by pre_s.  On success the solver's state is the steady state. */
int ks_steady_solve(ks_solver *s, const ks_steady_options *o, ks_steady_result *res);

#ifdef __cplusplus
}
#endif
#endif
