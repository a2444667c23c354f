/* ks_coldstart.h — cold starts (Delta*_0 large) by a DSMC hand-off.
 *
 * A gas started far below T_st is, for its first collisions, a cold core
 * plus a population kicked to ~Delta: a multi-scale shape that no uniform
 * velocity grid sized for <c^2> = d/2 resolves (README, "Known limits").
 * When Delta*_0 > handoff_dstar, DSMC runs the first phase; at the first
 * output time where Delta* <= handoff_dstar, |a2| <= handoff_a2 and the
 * never-collided cold core (estimated) <= core_max (found by a small pilot
 * ensemble), the pooled |c| histogram of a larger hand-off
 * ensemble becomes a smooth isotropic phi on the solver's grid (each bin a
 * ring convolved with a Gaussian of width kernel_h grid cells), with mass 1,
 * momentum 0, <c^2> = d/2 and the ensemble's a2 imposed exactly, and the
 * spectral solver continues from T(t_h).
 *
 * COUPLING: up to t_h the answer IS the hand-off DSMC's and after t_h it
 * starts from that DSMC state, so it is not independent of DSMC; compare it
 * only against DSMC with other seeds.  Runs with Delta*_0 <= handoff_dstar
 * use the solver alone from t = 0.  Isotropic (gauss) starts only.  A solver
 * phase whose edge mass exceeds tail_warn stops with KS_EDOMAIN. */
#ifndef KS_COLDSTART_H
#define KS_COLDSTART_H

#include <stddef.h>
#include <stdint.h>

#include "kinsolve/ks_model.h"
#include "kinsolve/ks_solver.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ks_coldstart_options {
  ks_model model;
  double T0;             /* Gaussian initial temperature */
  double tmax;           /* outputs at t_k = k tmax / nout, k = 0..nout */
  int nout;
  int grid;              /* solver grid N (default 64 in 2D, 48 in 3D) */
  double L;              /* 0: ks_solver_default_L in 2D, max(6, N/8) in 3D */
  double rtol;           /* 0: solver default */
  int threads;           /* 0: all */
  double handoff_dstar;  /* hand off at Delta* <= max(this, 1.15 Delta*_pilot(tmax))
                            (default 0.3) */
  double handoff_a2;     /* ... and |a2| <= this (default 0.5) */
  long particles;        /* hand-off DSMC N (default 1000) */
  long runs;             /* hand-off DSMC R (default 8000) */
  long pilot_runs;       /* pilot R that finds t_h (default 200) */
  uint64_t seed;         /* hand-off seed (pilot: seed + 1); default 7000001 */
  int hist_bins;         /* radial bins on [0, sqrt(d) L] (default 2000) */
  double kernel_h;       /* Gaussian kernel width in grid cells (default 2) */
  double tail_warn;      /* edge-mass limit (default KS_SOLVER_TAIL_WARN) */
  double core_max;       /* ... and the never-collided core (rate of a particle at
                            rest, from the pilot's T(t)) <= this (default 1e-3) */
  int match_a3;          /* 1 (default): impose the ensemble's a3 too */
  int kde_adapt;         /* 1: widen the kernel in the sparse tails (default 0) */
  double drop_max;       /* largest DSMC mass beyond absorb_r L that may be
                            dropped at the hand-off (default 1e-5); else the
                            hand-off waits for the next output time */
  double steady_tol;     /* > 0: after tmax the solver continues in s (rows every
                            2 in s, edge mass checked at each) until
                            |dlnT/ds| < steady_tol; 0 (default): stop at tmax */
  double s_max;          /* ... but never past this s (default 1e5) */
} ks_coldstart_options;
void ks_coldstart_options_default(ks_coldstart_options *o);

typedef struct ks_coldstart_result {
  int nt;
  double *t, *s, *T, *T_se, *a2, *a2_se, *a3, *delta_star, *zeta_star, *tail, *mass_err,
      *mom_err, *m2_err;
  int *source;           /* 0: hand-off DSMC row, 1: solver row */
  int handoff;           /* 1 if the hand-off was used */
  double t_h, T_h, a2_h_dsmc, a2_h_grid, a3_h_dsmc, a3_h_grid, dstar_h, dropped_mass, kernel_sigma, core;
  double jump_mass, jump_mom, jump_m2; /* |change| across the hand-off */
  ks_grid grid;
  double tail_max;
  double wall, wall_dsmc, wall_solver;
  long rhs_evals;
  /* with steady_tol > 0: the state where the continuation stopped */
  int steady;            /* 1: |dlnT/ds| < steady_tol reached; 0: s_max or failure */
  double t_st, s_st, T_st, a2_st, zeta_st, mass_err_st, mom_err_st;
  double mass_err_max;   /* largest |int phi - 1| over every solver row and step */
  int status;            /* KS_OK or failure (rows so far kept) */
  int nrows;             /* rows filled */
  char reason[512];
  char log[512];         /* the hand-off line for the TSV */
} ks_coldstart_result;

/* Runs; r is filled (free with ks_coldstart_result_free) even on failure. */
int ks_coldstart_run(const ks_coldstart_options *o, ks_coldstart_result *r);
void ks_coldstart_result_free(ks_coldstart_result *r);

/* Builds phi on g from a radial density hist[nb] of |c| on [0, cmax]
 * (integrating to <= 1) of `samples` particles: rings at radii lambda r_k
 * convolved with a Gaussian of width sigma, widened in the sparse tails so
 * that each kernel holds ~200 samples (at most 4 sigma; samples = 0: fixed
 * width); lambda makes <c^2> = d/2, then
 * (mu + beta c^2 + gamma c^4 [+ delta c^6]) M0 sets mass 1, <c^2> = d/2,
 * a2 = a2_target (NaN: keep) and a3 = a3_target (NaN: not imposed) on the
 * grid.  Bins beyond rmax are dropped (*dropped gets
 * their mass).  Exposed for the tests. */
int ks_coldstart_phi_from_hist(const ks_grid *g, const double *hist, int nb, double cmax,
                               double rmax, double sigma, double samples, double a2_target,
                               double a3_target, double *phi, double *dropped);

/* Writes coldstart TSV (columns: t s T T_se a2 a2_se a3 Delta_star zeta_star
 * tail_mass mass_err mom_err m2_err source) with the coupling notice and the
 * hand-off line in its header; incomplete runs are marked. */
int ks_coldstart_write_tsv(const ks_coldstart_options *o, const ks_coldstart_result *r,
                           const char *path, const char *extra_comment);

#ifdef __cplusplus
}
#endif
#endif
