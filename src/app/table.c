/* table.c — the steady state and the hydrodynamic decay rate lambda, for a
 * list of alpha, from the three modules side by side: the Sonine theory
 * (steady state of Sec. III, lambda of (3.21)-(3.22)), the spectral solver
 * (relaxation to the steady state, fit of zeta(s) ~ exp(-lambda s) in the
 * linear regime) and DSMC (plateau average; joint fit of
 * T(s) = T_st + A exp(-lambda s) in the linear regime, jackknife errors). */
#include "app_log.h"
#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_par.h"
#include "kinsolve/ks_resources.h"
#include "kinsolve/ks_scene.h"
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"

#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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
  o->T0_factor = 1.3;
  o->window_hi = 0.05;
  o->batches = 10;
  o->fit_order = 1;
  o->curves_dir = NULL;
}


/* ---- fits ---------------------------------------------------------------
 *
 * Why these windows (measured, d = 2; relax_solver_<alpha>.tsv from
 * `kinsolve table --curves` holds the curves): along the solver's relaxation
 * the local decay rate -d ln|T - T_st|/ds approaches lambda as
 * lambda (1 + c x), x = (T - T_st)/T_st, with c ~ 0.2 at alpha = 0.99 (0.6 %
 * high at x = 3 %, 0.15 % at x = 1 %, flat to 1e-4 below x = 1e-3); the
 * decay rate of zeta approaches it from below at a similar rate.  Below that
 * the solver's zeta has a numerical floor (|zeta| ~ 1e-8 at alpha = 0.99,
 * N = 64, from a slow drift of <c^2>), where ln|zeta| stops being linear.
 *
 * Solver: the solver's one lambda procedure, ks_solver_fit_lambda
 * (ks_solver.h): linear fit of ln zeta against s over the contiguous samples
 * with 300 zeta_floor <= zeta <= 1e-3 lambda_Sonine (zeta ~ lambda x:
 * x <= 1e-3); zeta_floor = max |zeta| over s >= 20/lambda_Sonine, where the
 * true zeta is below 1e-9 lambda.  Error: the larger of the fit's standard
 * error and the difference of the fits over the two halves of the window
 * (which bounds what is left of the nonlinear and floor effects).
 *
 * DSMC: T(s) = T_st + A exp(-lambda s), jointly in (T_st, A, lambda), weighted
 * by 1/se^2, over every sample from the first one with |T - T_st|/T_st <=
 * window_hi to the end of the run (plateau included, which pins T_st: no
 * lower noise bound is needed, and no separately estimated T_st enters).
 * For fixed lambda the model is linear in (T_st, A), so chi^2 is minimised
 * over lambda alone (variable projection).  The same fit on the solver's own
 * T(s) (sol_lambda_tfit) measures the bias of the window.  Errors: time
 * samples share trajectories and are correlated, so the chi^2 error (from the
 * curvature of the profile chi^2, inflated by chi^2/dof when > 1) is compared
 * with a jackknife over independent batches of trajectories, and the larger
 * is quoted. */

typedef struct {
  double lambda, se, T_st, A, B, chi2;
  int n;
} expfit;

/* chi^2 of the weighted linear fit y = sum_{k<=K} c_k exp(-k lam (x - x0)),
 * K = 1 or 2 (normal equations, Gaussian elimination with pivoting). */
static double expfit_chi2(const double *x, const double *y, const double *w, int n, int K, double lam,
                          double *coef) {
  const int m = K + 1;
  double M[3][4] = {{0}};
  for (int i = 0; i < n; i++) {
    double e = exp(-lam * (x[i] - x[0])), f[3] = {1.0, e, e * e};
    for (int a = 0; a < m; a++) {
      for (int b = 0; b < m; b++) M[a][b] += w[i] * f[a] * f[b];
      M[a][m] += w[i] * f[a] * y[i];
    }
  }
  for (int c = 0; c < m; c++) {
    int p = c;
    for (int r = c + 1; r < m; r++)
      if (fabs(M[r][c]) > fabs(M[p][c])) p = r;
    if (!(fabs(M[p][c]) > 0)) return INFINITY;
    for (int j = 0; j <= m; j++) {
      double t = M[c][j];
      M[c][j] = M[p][j];
      M[p][j] = t;
    }
    for (int r = 0; r < m; r++) {
      if (r == c) continue;
      double q = M[r][c] / M[c][c];
      for (int j = c; j <= m; j++) M[r][j] -= q * M[c][j];
    }
  }
  double c3[3] = {0, 0, 0};
  for (int a = 0; a < m; a++) c3[a] = M[a][m] / M[a][a];
  double chi2 = 0;
  for (int i = 0; i < n; i++) {
    double e = exp(-lam * (x[i] - x[0]));
    double r = y[i] - c3[0] - c3[1] * e - c3[2] * e * e;
    chi2 += w[i] * r * r;
  }
  if (coef)
    for (int a = 0; a < 3; a++) coef[a] = c3[a];
  return chi2;
}

/* Minimises chi^2 over lambda in [lam0/1.6, 1.6 lam0] (excludes the lambda/2 alias of the
 * second-order model): a log scan brackets the
 * minimum, golden sections refine it. */
static int expfit_run(const double *x, const double *y, const double *w, int n, int K, double lam0, expfit *f) {
  if (n < 5) return KS_EINVAL;
  const int nscan = 81;
  double best = INFINITY;
  int kb = -1;
  for (int k = 0; k < nscan; k++) {
    double lam = lam0 * pow(2.56, (double)k / (nscan - 1)) / 1.6;
    double c = expfit_chi2(x, y, w, n, K, lam, NULL);
    if (c < best) best = c, kb = k;
  }
  if (kb <= 0 || kb >= nscan - 1) return KS_ECONV; /* minimum at the edge of the range */
  double lo = lam0 * pow(2.56, (kb - 1.0) / (nscan - 1)) / 1.6, hi = lam0 * pow(2.56, (kb + 1.0) / (nscan - 1)) / 1.6;
  const double g = 0.5 * (sqrt(5.0) - 1.0);
  double p = hi - g * (hi - lo), q = lo + g * (hi - lo);
  double cp = expfit_chi2(x, y, w, n, K, p, NULL), cq = expfit_chi2(x, y, w, n, K, q, NULL);
  for (int it = 0; it < 200 && hi - lo > 1e-12 * lam0; it++) {
    if (cp < cq) {
      hi = q, q = p, cq = cp;
      p = hi - g * (hi - lo);
      cp = expfit_chi2(x, y, w, n, K, p, NULL);
    } else {
      lo = p, p = q, cp = cq;
      q = lo + g * (hi - lo);
      cq = expfit_chi2(x, y, w, n, K, q, NULL);
    }
  }
  double lam = 0.5 * (lo + hi), cf[3] = {NAN, NAN, NAN};
  double c = expfit_chi2(x, y, w, n, K, lam, cf);
  double h = 1e-3 * lam;
  double cpp = (expfit_chi2(x, y, w, n, K, lam + h, NULL) - 2.0 * c + expfit_chi2(x, y, w, n, K, lam - h, NULL)) / (h * h);
  f->lambda = lam;
  f->T_st = cf[0];
  f->A = cf[1];
  f->B = cf[2];
  f->chi2 = c;
  f->n = n;
  /* the profile chi^2 rises by 1 at one standard error */
  f->se = cpp > 0 ? sqrt(2.0 / cpp) : NAN;
  return isfinite(c) ? KS_OK : KS_ENUMERIC;
}

/* First sample, from which on the T(s) fit runs: |T - Tst|/Tst <= xhi. */
static int window_start(const double *T, int n, double Tst, double xhi) {
  for (int i = 0; i < n; i++)
    if (fabs(T[i] - Tst) <= xhi * Tst) return i;
  return n;
}

static void curve_path(char *buf, size_t len, const char *dir, const char *what, double alpha) {
  char name[96];
  snprintf(name, sizeof name, "relax_%s_%g.tsv", what, alpha);
  ks_path_join(buf, len, dir, name);
}

static double fin(double v) { return isfinite(v) ? v : -999.0; /* TSV rows must be finite */ }

/* Solver: relax from a Gaussian at T0 to s = 25/lambda_Sonine, sampling
 * (s, T, zeta, a2, a3) every 0.025/lambda_Sonine; lambda by the solver's one
 * procedure (ks_solver_fit_lambda). */
static int solver_row(const ks_model *m, const ks_steady_table_options *o, double T0, double lam0,
                      ks_steady_row *r, char *msg, size_t msglen) {
  ks_grid g = {m->dim, o->grid, o->L > 0 ? o->L : ks_solver_default_L(m->dim, o->grid)};
  ks_solver_options so;
  ks_solver_options_default(&g, &so);
  so.threads = o->threads > 0 ? o->threads : omp_get_num_procs();
  so.steady_tol = 0.0;
  const double s_end = 25.0 / lam0, ds = 0.025 / lam0;
  so.s_max = s_end + 2.0 * ds;
  ks_solver *S = NULL;
  int rc = ks_solver_options_check(&g, m, &so, msg, msglen);
  if (!rc) rc = ks_solver_create(&g, m, &so, &S);
  ks_init gauss = {.kind = KS_INIT_GAUSS, .temp = {1, 1, 1}};
  if (!rc) {
    rc = ks_solver_init(S, &gauss, T0);
    if (rc) snprintf(msg, msglen, "solver: %s", ks_solver_error(S));
  }
  ks_solver_run_options ro;
  ks_solver_run_options_default(&ro);
  ro.ds = ds;
  ro.s_end = s_end;
  ro.tail_warn = 0;
  ro.lambda_ref = lam0;
  ks_progress pg;
  char label[64];
  snprintf(label, sizeof label, "  alpha = %g solver", m->alpha);
  ks_progress_init(&pg, label, !o->quiet);
  ks_observers ob = {{ks_progress_observe, ks_stop_observe}, {&pg, NULL}, 2}; /* + the stop path */
  ro.observer = ks_observers_call;
  ro.user = &ob;
  ks_solver_run_result rr;
  memset(&rr, 0, sizeof rr);
  if (!rc) {
    rc = ks_solver_run(S, &ro, &rr);
    if (rc) snprintf(msg, msglen, "solver: %s", ks_solver_error(S));
  }
  ks_progress_done(&pg);
  r->sol_wall = rr.wall;
  const int n = rr.nrows;
  const ks_solver_state *h = rr.rows;
  double *buf = n > 0 ? malloc(sizeof(double) * (size_t)n * 3) : NULL;
  if (!rc && !buf) rc = KS_ENOMEM;
  double *hs = buf, *hT = buf ? buf + n : NULL, *hw = buf ? buf + 2 * n : NULL;
  for (int i = 0; !rc && i < n; i++) {
    hs[i] = h[i].s;
    hT[i] = h[i].T;
    hw[i] = 1.0;
  }
  if (!rc) {
    r->sol_rhs = rr.stats.rhs_evals;
    r->sol_zeta_end = h[n - 1].zeta;
    const ks_lambda_fit *lf = &rr.lambda;
    r->sol_zeta_floor = lf->zeta_floor;
    if (isfinite(lf->lambda)) {
      const int i1 = lf->last;
      const double lam = lf->lambda;
      r->sol_lambda = lam;
      r->sol_lambda_err = lf->err;
      r->sol_fit_points = lf->used;
      /* the steady state: the end of the window plus the remaining linear
       * decay, delta T / T = zeta / lambda */
      r->sol_T = h[i1].T * (1.0 - h[i1].zeta / lam);
      r->sol_T_err = lf->zeta_floor * r->sol_T / lam + fabs(h[i1].zeta / lam) * 1e-3 * r->sol_T;
      r->sol_a2 = h[i1].a2;
      r->sol_a3 = h[i1].a3;
      r->sol_delta_star = ks_delta_star_from_T(r->sol_T);
      /* the DSMC procedure on the solver's own T(s), over the DSMC's range */
      int m2 = 0;
      while (m2 < n && hs[m2] <= 20.0 / lam0 + 0.5 * ds) m2++;
      int j0 = window_start(hT, m2, r->sol_T, o->window_hi);
      expfit f;
      if (m2 - j0 >= 5 && expfit_run(hs + j0, hT + j0, hw + j0, m2 - j0, o->fit_order, lam0, &f) == KS_OK)
        r->sol_lambda_tfit = f.lambda;
    } else {
      snprintf(msg, msglen,
               "alpha = %g: the solver's relaxation has no linear decay window for the lambda fit "
               "(%d rows, zeta floor %.3g)",
               m->alpha, n, lf->zeta_floor);
      rc = KS_ECONV;
    }
  }
  if (!rc && o->curves_dir) {
    char path[4096], meta[2600];
    curve_path(path, sizeof path, o->curves_dir, "solver", m->alpha);
    snprintf(meta, sizeof meta,
             "kinsolve table: solver relaxation, d = %d, alpha = %g, N = %d, L = %g, T0 = %g; "
             "lam_zeta = -dln(zeta)/ds, lam_T = -dln|T - T_st|/ds (centred), x = T/T_st - 1\n"
             "kinsolve %s; seed none (deterministic); command: %s",
             m->dim, m->alpha, g.n, g.L, T0, ks_version(), o->command ? o->command : "(library call)");
    const char *cols[] = {"s", "T", "zeta", "a2", "x", "lam_zeta", "lam_T"};
    ks_tsv *f = NULL;
    int wrc = ks_tsv_open(&f, path, 7, cols, meta);
    for (int i = 0; !wrc && i < n; i++) {
      double lz = NAN, lt = NAN;
      if (i > 0 && i + 1 < n) {
        double h2 = hs[i + 1] - hs[i - 1];
        if (h[i - 1].zeta > 0 && h[i + 1].zeta > 0) lz = -log(h[i + 1].zeta / h[i - 1].zeta) / h2;
        double d0 = hT[i - 1] - r->sol_T, d1 = hT[i + 1] - r->sol_T;
        if (d0 > 0 && d1 > 0) lt = -log(d1 / d0) / h2;
      }
      double row[7] = {hs[i], hT[i], h[i].zeta, h[i].a2, hT[i] / r->sol_T - 1.0, fin(lz), fin(lt)};
      wrc = ks_tsv_row(f, row);
    }
    if (!wrc) wrc = ks_tsv_finish(f, NULL);
    ks_tsv_free(&f);
    if (wrc) {
      snprintf(msg, msglen, "could not write %s", path);
      rc = wrc;
    }
  }
  free(buf);
  ks_solver_run_result_free(&rr);
  ks_solver_free(&S);
  return rc;
}

typedef struct {
  double t0;
  ks_progress p;
} dsmc_progress;

static void dsmc_progress_fn(long done, long total, void *user) {
  dsmc_progress *d = user;
  char what[64];
  snprintf(what, sizeof what, "%ld/%ld trajectories", done, total);
  ks_progress_update(&d->p, ks_wall_seconds() - d->t0, total > 0 ? (double)done / total : NAN, what);
}

/* DSMC: Gaussian start at T0, run to s ~ 20/lambda_Sonine in independent
 * batches (seeds seed + b).  Steady values: mean of the outputs with
 * s > 10/lambda (|T/T_st - 1| < 1e-5 there); as those are correlated in
 * time, the mean per-time standard error is quoted (an upper bound for the
 * error of the mean).  lambda: the joint fit described above. */
static int dsmc_row(const ks_model *m, const ks_steady_table_options *o, double T0, double Tst0,
                    double lam0, ks_steady_row *r, char *msg, size_t msglen) {
  ks_dsmc_options d = ks_dsmc_options_default();
  d.model = *m;
  d.particles = o->particles;
  d.threads = o->threads > 0 ? o->threads : omp_get_num_procs();
  d.init.kind = KS_INIT_GAUSS;
  d.init.temp[0] = d.init.temp[1] = d.init.temp[2] = 1.0;
  d.T0 = T0;
  /* t from s: ds/dt = sqrt(2T) ~ sqrt(2 T_st) (a little above, as T > T_st) */
  const double s_end = 20.0 / lam0;
  d.tmax = s_end / sqrt(2.0 * Tst0);
  d.nout = 200;
  const int nt = d.nout + 1;
  int B = o->batches > 0 ? o->batches : 1;
  if (B > o->runs / 2) B = (int)(o->runs / 2);
  if (B < 1) B = 1;
  /* per batch b: T, se, a2, a2 se, s; then the pooled (all) and leave-one-out (lo) curves */
  double *mem = malloc(sizeof(double) * ((size_t)B * 5 * nt + 8 * (size_t)nt + B));
  if (!mem) return KS_ENOMEM;
  double *bT = mem, *bTse = bT + (size_t)B * nt, *ba2 = bTse + (size_t)B * nt, *ba2se = ba2 + (size_t)B * nt,
         *bs = ba2se + (size_t)B * nt;
  double *T = bs + (size_t)B * nt, *Tse = T + nt, *a2 = Tse + nt, *a2se = a2 + nt, *s = a2se + nt, *w = s + nt,
         *loT = w + nt, *low = loT + nt, *Rb = low + nt;
  int rc = KS_OK;
  r->mc_wall = 0;
  r->mc_collisions = 0;
  for (int b = 0; b < B && !rc; b++) {
    d.runs = o->runs / B + (b < o->runs % B ? 1 : 0);
    d.seed = o->seed + (uint64_t)b;
    Rb[b] = (double)d.runs;
    ks_dsmc *h = NULL;
    rc = ks_dsmc_create(&d, &h, msg, msglen);
    const ks_dsmc_results *res = NULL;
    char label[64];
    snprintf(label, sizeof label, "  alpha = %g DSMC batch %d/%d", m->alpha, b + 1, B);
    dsmc_progress pg = {ks_wall_seconds(), {{0}, 0, 0, 0}};
    ks_progress_init(&pg.p, label, !o->quiet);
    if (!rc) ks_dsmc_set_check(h, ks_stop_check, NULL);
    if (!rc) rc = ks_dsmc_run(h, &res, dsmc_progress_fn, &pg);
    ks_progress_done(&pg.p);
    if (!rc && res->nt != nt) rc = KS_EINVAL;
    for (int i = 0; !rc && i < nt; i++) {
      bT[(size_t)b * nt + i] = res->T[i];
      bTse[(size_t)b * nt + i] = res->T_se[i];
      ba2[(size_t)b * nt + i] = res->a2[i];
      ba2se[(size_t)b * nt + i] = res->a2_se[i];
      bs[(size_t)b * nt + i] = res->s[i];
    }
    if (!rc) {
      r->mc_wall += res->wall_seconds;
      r->mc_collisions += res->collisions;
    }
    ks_dsmc_free(&h);
  }
  if (rc) {
    free(mem);
    return rc;
  }
  const double R = (double)o->runs;
  for (int i = 0; i < nt; i++) {
    double t = 0, v = 0, u = 0, q = 0, ss = 0;
    for (int b = 0; b < B; b++) {
      size_t j = (size_t)b * nt + i;
      t += Rb[b] * bT[j];
      v += Rb[b] * Rb[b] * bTse[j] * bTse[j];
      u += Rb[b] * ba2[j];
      q += Rb[b] * Rb[b] * ba2se[j] * ba2se[j];
      ss += Rb[b] * bs[j];
    }
    T[i] = t / R;
    Tse[i] = sqrt(v) / R;
    a2[i] = u / R;
    a2se[i] = sqrt(q) / R;
    s[i] = ss / R;
    w[i] = Tse[i] > 0 ? 1.0 / (Tse[i] * Tse[i]) : 0.0;
  }
  double sT = 0, sa = 0, seT = 0, sea = 0;
  int np = 0;
  for (int i = 0; i < nt; i++)
    if (s[i] > 0.5 * s_end) {
      sT += T[i];
      sa += a2[i];
      seT += Tse[i];
      sea += a2se[i];
      np++;
    }
  if (np < 3) {
    free(mem);
    snprintf(msg, msglen, "DSMC: plateau too short");
    return KS_ECONV;
  }
  r->mc_T = sT / np;
  r->mc_T_se = seT / np;
  r->mc_a2 = sa / np;
  r->mc_a2_se = sea / np;
  r->mc_delta_star = ks_delta_star_from_T(r->mc_T);
  int i0 = window_start(T, nt, r->mc_T, o->window_hi);
  expfit f = {0};
  r->mc_lambda = r->mc_lambda_se = r->mc_lambda_jk_se = r->mc_lambda_fit_se = r->mc_chi2_dof = r->mc_T_fit = NAN;
  if (nt - i0 - np >= 5 && expfit_run(s + i0, T + i0, w + i0, nt - i0, o->fit_order, lam0, &f) == KS_OK) {
    r->mc_lambda = f.lambda;
    r->mc_T_fit = f.T_st;
    r->mc_fit_points = f.n;
    r->mc_chi2_dof = f.chi2 / (f.n - 2 - o->fit_order);
    r->mc_lambda_fit_se = f.se * sqrt(fmax(1.0, r->mc_chi2_dof));
    if (B >= 3) {
      /* jackknife: the same fit (same window) on the ensemble without batch b */
      double sum = 0, sum2 = 0;
      int ok = 1;
      for (int b = 0; b < B && ok; b++) {
        for (int i = 0; i < nt; i++) {
          double t = 0, v = 0;
          for (int c = 0; c < B; c++) {
            if (c == b) continue;
            size_t j = (size_t)c * nt + i;
            t += Rb[c] * bT[j];
            v += Rb[c] * Rb[c] * bTse[j] * bTse[j];
          }
          loT[i] = t / (R - Rb[b]);
          low[i] = v > 0 ? (R - Rb[b]) * (R - Rb[b]) / v : 0.0;
        }
        expfit g;
        ok = expfit_run(s + i0, loT + i0, low + i0, nt - i0, o->fit_order, lam0, &g) == KS_OK;
        sum += g.lambda;
        sum2 += g.lambda * g.lambda;
      }
      if (ok) {
        double mean = sum / B;
        r->mc_lambda_jk_se = sqrt(fmax(0.0, (B - 1.0) / B * (sum2 - B * mean * mean)));
      }
    }
    r->mc_lambda_se = isfinite(r->mc_lambda_jk_se) ? fmax(r->mc_lambda_jk_se, r->mc_lambda_fit_se) : r->mc_lambda_fit_se;
  }
  if (o->curves_dir) {
    char path[4096], meta[2600];
    curve_path(path, sizeof path, o->curves_dir, "dsmc", m->alpha);
    snprintf(meta, sizeof meta,
             "kinsolve table: DSMC relaxation, d = %d, alpha = %g, N = %ld x R = %ld in %d batches, seed %llu, "
             "T0 = %g; x = T/T_st - 1 (plateau T_st); fit = T_st + A exp(-lambda s) (-999 outside the window)\n"
             "kinsolve %s; grid: none (particles); command: %s",
             m->dim, m->alpha, o->particles, o->runs, B, (unsigned long long)o->seed, T0, ks_version(),
             o->command ? o->command : "(library call)");
    const char *cols[] = {"s", "T", "T_se", "a2", "a2_se", "x", "fit"};
    ks_tsv *tf = NULL;
    int wrc = ks_tsv_open(&tf, path, 7, cols, meta);
    for (int i = 0; !wrc && i < nt; i++) {
      double fit = isfinite(r->mc_lambda) && i >= i0 ? f.T_st + f.A * exp(-f.lambda * (s[i] - s[i0])) + f.B * exp(-2.0 * f.lambda * (s[i] - s[i0])) : NAN;
      double row[7] = {s[i], T[i], Tse[i], a2[i], a2se[i], T[i] / r->mc_T - 1.0, fin(fit)};
      wrc = ks_tsv_row(tf, row);
    }
    if (!wrc) wrc = ks_tsv_finish(tf, NULL);
    ks_tsv_free(&tf);
    if (wrc) {
      free(mem);
      snprintf(msg, msglen, "could not write %s", path);
      return wrc;
    }
  }
  free(mem);
  return KS_OK;
}

/* Interrupted in row k: rows k.. get alpha = NaN (not done), msg the reason. */
static int table_stopped(ks_steady_row *rows, int k, int n, char *msg, size_t msglen) {
  snprintf(msg, msglen, "interrupted at alpha = %g; the %d row(s) above are complete", rows[k].alpha, k);
  for (int j = k; j < n; j++) rows[j].alpha = NAN;
  return KS_ESTOPPED;
}

/* This process's rows (all of them with one rank). */
static int steady_table_local(const double *alphas, int n, const ks_steady_table_options *o,
                              ks_steady_row *rows, ks_scene_log_fn log, void *user, char *msg,
                              size_t msglen, int *at) {
  if (!alphas || n < 1 || !o || !rows) return KS_EINVAL;
  for (int k = 0; k < n; k++) {
    ks_steady_row *r = &rows[k];
    *at = k; /* the row that fails, if one does */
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
    /* both branches would do; start above T_st (the cooling branch, where
     * the solver is robust), close to it so that the linear regime is long */
    const double T0 = o->T0_factor * st.T_st;
    r->sol_T = r->sol_a2 = r->sol_lambda = r->mc_T = r->mc_a2 = r->mc_lambda = NAN;
    r->sol_delta_star = r->mc_delta_star = r->sol_a3 = r->sol_T_err = r->sol_lambda_err = NAN;
    r->mc_T_se = r->mc_a2_se = r->mc_lambda_se = NAN;
    r->sol_lambda_tfit = r->sol_zeta_floor = r->mc_lambda_jk_se = r->mc_lambda_fit_se = NAN;
    r->mc_chi2_dof = r->mc_T_fit = NAN;
    if (ks_par_owner_cyclic(k) != ks_par_rank()) continue; /* MPI: another rank's row */
    if (o->modules & KS_SCENE_SOLVER) {
      rc = solver_row(&m, o, T0, st.lambda, r, msg, msglen);
      if (rc == KS_ESTOPPED) return table_stopped(rows, k, n, msg, msglen);
      if (rc) return rc;
      app_say(log, user,
          "alpha = %g solver: T_st = %.8g, a2_st = %.6g, lambda = %.6g +- %.2g (%d points, zeta floor %.2g; "
          "T-window fit %.6g; (3.22) %.6g) (%.1f s)",
          alphas[k], r->sol_T, r->sol_a2, r->sol_lambda, r->sol_lambda_err, r->sol_fit_points, r->sol_zeta_floor,
          r->sol_lambda_tfit, r->son_lambda, r->sol_wall);
    }
    if (o->modules & KS_SCENE_DSMC) {
      rc = dsmc_row(&m, o, T0, st.T_st, st.lambda, r, msg, msglen);
      if (rc == KS_ESTOPPED) return table_stopped(rows, k, n, msg, msglen);
      if (rc) return rc;
      app_say(log, user,
          "alpha = %g DSMC: T_st = %.6g +- %.2g (fit %.6g), a2_st = %.5g +- %.2g, lambda = %.5g +- %.2g "
          "(jackknife %.2g, chi2 %.2g, chi2/dof %.2f, %d points) (%.1f s)",
          alphas[k], r->mc_T, r->mc_T_se, r->mc_T_fit, r->mc_a2, r->mc_a2_se, r->mc_lambda, r->mc_lambda_se,
          r->mc_lambda_jk_se, r->mc_lambda_fit_se, r->mc_chi2_dof, r->mc_fit_points, r->mc_wall);
    }
  }
  return KS_OK;
}

/* MPI (ks_par.h): the alpha rows are dealt round-robin to the ranks (their
 * costs grow with alpha); the message of the first failing row reaches every
 * rank, as in a serial run; then every rank gets every row, and rank 0
 * writes the curve files (--curves) of the other ranks. */
int ks_steady_table(const double *alphas, int n, const ks_steady_table_options *o, ks_steady_row *rows,
                    ks_scene_log_fn log, void *user, char *msg, size_t msglen) {
  int at = 0;
  const int par = ks_par_size() > 1;
  if (par) ks_io_set_capture(1);
  int rc = steady_table_local(alphas, n, o, rows, log, user, msg, msglen, &at);
  if (rc == KS_EINVAL && (!alphas || n < 1 || !o || !rows)) return rc; /* same on every rank */
  rc = ks_par_agree_key(rc, at, msg, msglen, NULL);
  if (!rc) rc = ks_par_allgather_cyclic(rows, n, sizeof *rows);
  if (!rc && par && (rc = ks_par_flush_files())) snprintf(msg, msglen, "writing the curves of the other ranks failed");
  if (par) {
    ks_io_set_capture(0);
    ks_io_captured_clear();
    rc = ks_par_agree(rc, msg, msglen, NULL);
  }
  return rc;
}
