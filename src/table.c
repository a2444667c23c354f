/* table.c — the steady state and the hydrodynamic decay rate lambda, for a
 * list of alpha, from the three modules side by side: the Sonine theory
 * (steady state of Sec. III, lambda of (3.21)-(3.22)), the spectral solver
 * (relaxation to the steady state, fit of zeta(s) ~ exp(-lambda s)) and
 * DSMC (plateau average; weighted fit of ln|T - T_st| against s). */
#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_scene.h"
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"

#include <gsl/gsl_fit.h>
#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double wall(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

void ks_steady_table_options_default(ks_steady_table_options *o) {
  memset(o, 0, sizeof *o);
  o->dim = 2;
  o->grid = 64;
  o->L = 0.0;
  o->particles = 4000;
  o->runs = 250;
  o->seed = 11;
  o->threads = 0;
  o->modules = KS_SCENE_SOLVER | KS_SCENE_SONINE | KS_SCENE_DSMC;
}

static void say(ks_scene_log_fn log, void *user, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static void say(ks_scene_log_fn log, void *user, const char *fmt, ...) {
  if (!log) return;
  char line[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  log(line, user);
}

/* Solver: relax from a Gaussian at T0 to |zeta| < 1e-10, sampling zeta(s). */
static int solver_row(const ks_model *m, const ks_steady_table_options *o, double T0, double lam0,
                      ks_steady_row *r, char *msg, size_t msglen) {
  ks_grid g = {m->dim, o->grid, o->L > 0 ? o->L : ks_solver_default_L(m->dim, o->grid)};
  ks_solver_options so;
  ks_solver_options_default(&g, &so);
  so.threads = o->threads > 0 ? o->threads : omp_get_num_procs();
  so.steady_tol = 1e-10;
  so.s_max = 60.0 / lam0 + 100.0;
  ks_solver *S = NULL;
  int rc = ks_solver_create(&g, m, &so, &S);
  ks_init gauss = {KS_INIT_GAUSS, {1, 1, 1}, ""};
  if (!rc) rc = ks_solver_init(S, &gauss, T0, msg, msglen);
  const int cap = 4000;
  double *hs = malloc(sizeof(double) * cap), *hz = malloc(sizeof(double) * cap);
  if (!hs || !hz) rc = KS_ENOMEM;
  const double ds = 0.05 / lam0;
  int n = 0;
  ks_solver_state st;
  const double t0 = wall();
  while (!rc && n < cap) {
    rc = ks_solver_get_state(S, &st);
    if (rc) break;
    hs[n] = st.s;
    hz[n++] = st.zeta;
    ks_solver_stop why;
    rc = ks_solver_advance_s(S, st.s + ds, &why);
    if (rc) snprintf(msg, msglen, "solver: %s", ks_solver_error(S));
    if (why != KS_SOLVER_REACHED) {
      if (!rc) rc = ks_solver_get_state(S, &st);
      break;
    }
  }
  if (!rc) {
    r->sol_T = st.T;
    r->sol_delta_star = st.delta_star;
    r->sol_a2 = st.a2;
    r->sol_a3 = st.a3;
    r->sol_zeta_end = st.zeta;
    int used = 0;
    if (ks_solver_fit_decay(hs, hz, n, 1e-9, 1e-3, &r->sol_lambda, &r->sol_lambda_err, &used) != KS_OK)
      r->sol_lambda = r->sol_lambda_err = NAN;
    /* remaining relaxation of T: |dT/ds| / lambda = |zeta| T / lambda */
    r->sol_T_err = fabs(st.zeta) * st.T / (r->sol_lambda > 0 ? r->sol_lambda : lam0);
    ks_solver_stats stats;
    ks_solver_get_stats(S, &stats);
    r->sol_rhs = stats.rhs_evals;
  }
  r->sol_wall = wall() - t0;
  free(hs);
  free(hz);
  ks_solver_free(&S);
  return rc;
}

/* DSMC: Gaussian start at T0, run to s ~ 30/lambda.  Steady values: mean
 * of the outputs with s > 20/lambda; as those are correlated in time, the
 * mean per-time standard error is quoted (an upper bound for the error of
 * the mean).  lambda: weighted fit of ln|T - T_st| against s over
 * 0.5% < |T/T_st - 1| < 30%, errors inflated by the reduced chi^2. */
static int dsmc_row(const ks_model *m, const ks_steady_table_options *o, double T0, double Tst0,
                    double lam0, ks_steady_row *r, char *msg, size_t msglen) {
  ks_dsmc_options d = ks_dsmc_options_default();
  d.model = *m;
  d.particles = o->particles;
  d.runs = o->runs;
  d.seed = o->seed;
  d.threads = o->threads > 0 ? o->threads : omp_get_num_procs();
  d.init.kind = KS_INIT_GAUSS;
  d.init.temp[0] = d.init.temp[1] = d.init.temp[2] = 1.0;
  d.T0 = T0;
  /* t from s: ds/dt = sqrt(2T) ~ sqrt(2 T_st) */
  d.tmax = 30.0 / lam0 / sqrt(2.0 * Tst0);
  d.nout = 120;
  ks_dsmc *h = NULL;
  int rc = ks_dsmc_create(&d, &h, msg, msglen);
  const ks_dsmc_results *res = NULL;
  if (!rc) rc = ks_dsmc_run(h, &res, NULL, NULL);
  if (rc) {
    ks_dsmc_free(&h);
    return rc;
  }
  double sT = 0, sa = 0, seT = 0, sea = 0;
  int np = 0;
  for (int i = 0; i < res->nt; i++)
    if (res->s[i] > 20.0 / lam0) {
      sT += res->T[i];
      sa += res->a2[i];
      seT += res->T_se[i];
      sea += res->a2_se[i];
      np++;
    }
  if (np < 3) {
    ks_dsmc_free(&h);
    snprintf(msg, msglen, "DSMC: plateau too short");
    return KS_ECONV;
  }
  r->mc_T = sT / np;
  r->mc_T_se = seT / np;
  r->mc_a2 = sa / np;
  r->mc_a2_se = sea / np;
  r->mc_delta_star = ks_delta_star_from_T(r->mc_T);
  double *x = malloc(sizeof(double) * res->nt * 3), *y = x ? x + res->nt : NULL, *w = x ? x + 2 * res->nt : NULL;
  int k = 0;
  for (int i = 0; x && i < res->nt; i++) {
    double dev = res->T[i] - r->mc_T, rel = fabs(dev) / r->mc_T;
    if (rel > 0.005 && rel < 0.3 && fabs(dev) > 5.0 * res->T_se[i]) {
      x[k] = res->s[i];
      y[k] = log(fabs(dev));
      double sig = hypot(res->T_se[i], r->mc_T_se) / fabs(dev);
      w[k++] = 1.0 / (sig * sig);
    }
  }
  r->mc_lambda = r->mc_lambda_se = NAN;
  if (k >= 3) {
    double c0, c1, cov00, cov01, cov11, chisq;
    if (gsl_fit_wlinear(x, 1, w, 1, y, 1, k, &c0, &c1, &cov00, &cov01, &cov11, &chisq) == 0) {
      r->mc_lambda = -c1;
      /* inflate by the reduced chi^2 when the points scatter more than their errors */
      double red = k > 2 ? chisq / (k - 2) : 1.0;
      r->mc_lambda_se = sqrt(cov11 * fmax(1.0, red));
    }
  }
  free(x);
  r->mc_wall = res->wall_seconds;
  r->mc_collisions = res->collisions;
  ks_dsmc_free(&h);
  return KS_OK;
}

int ks_steady_table(const double *alphas, int n, const ks_steady_table_options *o, ks_steady_row *rows,
                    ks_scene_log_fn log, void *user, char *msg, size_t msglen) {
  if (!alphas || n < 1 || !o || !rows) return KS_EINVAL;
  for (int k = 0; k < n; k++) {
    ks_steady_row *r = &rows[k];
    memset(r, 0, sizeof *r);
    r->alpha = alphas[k];
    ks_model m = {o->dim, alphas[k], 1.0, KS_KERNEL_HARD};
    ks_sonine *so = NULL;
    int rc = ks_sonine_create(&m, &so);
    if (rc) {
      snprintf(msg, msglen, "alpha = %g: the Sonine theory could not be set up", alphas[k]);
      return rc;
    }
    ks_sonine_steady st;
    ks_sonine_steady_state(so, &st);
    ks_sonine_free(&so);
    r->son_delta_star = st.delta_star_st;
    r->son_T = st.T_st;
    r->son_a2 = st.a2_st;
    r->son_lambda = st.lambda;
    r->son_lambda_gauss = st.lambda_gauss;
    if (!(st.lambda > 0)) {
      snprintf(msg, msglen, "alpha = %g has no finite steady state", alphas[k]);
      return KS_EINVAL;
    }
    /* both branches would do; start above T_st (the cooling branch) */
    const double T0 = 1.5 * st.T_st;
    r->sol_T = r->sol_a2 = r->sol_lambda = r->mc_T = r->mc_a2 = r->mc_lambda = NAN;
    r->sol_delta_star = r->mc_delta_star = r->sol_a3 = r->sol_T_err = r->sol_lambda_err = NAN;
    r->mc_T_se = r->mc_a2_se = r->mc_lambda_se = NAN;
    if (o->modules & KS_SCENE_SOLVER) {
      rc = solver_row(&m, o, T0, st.lambda, r, msg, msglen);
      if (rc) return rc;
      say(log, user, "alpha = %g solver: T_st = %.8g, a2_st = %.6g, lambda = %.6g (%.1f s)", alphas[k],
          r->sol_T, r->sol_a2, r->sol_lambda, r->sol_wall);
    }
    if (o->modules & KS_SCENE_DSMC) {
      rc = dsmc_row(&m, o, T0, st.T_st, st.lambda, r, msg, msglen);
      if (rc) return rc;
      say(log, user, "alpha = %g DSMC: T_st = %.6g +- %.2g, a2_st = %.5g +- %.2g, lambda = %.4g +- %.2g (%.1f s)",
          alphas[k], r->mc_T, r->mc_T_se, r->mc_a2, r->mc_a2_se, r->mc_lambda, r->mc_lambda_se, r->mc_wall);
    }
  }
  return KS_OK;
}
