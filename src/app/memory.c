/* memory.c — the Mpemba and Kovacs protocols (issue 16) by the spectral
 * solver (3.5), the first Sonine approximation ((2.11) with (3.14) and
 * the kinetic a2 closure (3.17)) and DSMC (Sec. IV), each on its own
 * numerics; this file only puts their curves side by side.  Crossing
 * times use cubic Hermite interpolation of T_hot - T_cold between output
 * rows, its slopes from centred differences of the rows (all modules). */
#include "kinsolve/ks_memory.h"
#include "app_log.h"
#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RESOLVE_TOL 1e-6 /* crossings must open to |dT|/T_st > this (solver, Sonine) */

static int err(char *msg, size_t len, int rc, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static int err(char *msg, size_t len, int rc, const char *fmt, ...) {
  if (msg && len) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, len, fmt, ap);
    va_end(ap);
  }
  return rc;
}

void ks_memory_curve_free(ks_memory_curve *c) {
  if (!c) return;
  free(c->t);
  memset(c, 0, sizeof *c);
}

static int curve_alloc(ks_memory_curve *c, int n) {
  memset(c, 0, sizeof *c);
  c->t = calloc((size_t)5 * n, sizeof(double));
  if (!c->t) return KS_ENOMEM;
  c->T = c->t + n;
  c->T_se = c->t + 2 * n;
  c->a2 = c->t + 3 * n;
  c->a2_se = c->t + 4 * n;
  c->n = n;
  return KS_OK;
}

static void num_default(ks_memory_numerics *n) {
  memset(n, 0, sizeof *n);
  n->rtol = 1e-8;
  n->particles = 1000;
  n->runs = 2000;
  n->seed = 1;
}

static int num_check(const ks_memory_numerics *n, int dim, char *m, size_t len) {
  if (n->grid != 0 && (n->grid < KS_SOLVER_GRID_MIN || n->grid > KS_SOLVER_GRID_MAX))
    return err(m, len, KS_EINVAL, "grid = %d: must be 0 (default) or %d..%d", n->grid, KS_SOLVER_GRID_MIN,
               KS_SOLVER_GRID_MAX);
  if (!(n->rtol >= KS_SOLVER_RTOL_MIN && n->rtol <= KS_SOLVER_RTOL_MAX))
    return err(m, len, KS_EINVAL, "rtol = %g: must be %g..%g", n->rtol, KS_SOLVER_RTOL_MIN, KS_SOLVER_RTOL_MAX);
  if (n->threads < 0) return err(m, len, KS_EINVAL, "threads = %d: must be >= 0", n->threads);
  if (n->dsmc) {
    ks_dsmc_options d = ks_dsmc_options_default();
    d.model.dim = dim;
    d.particles = n->particles;
    d.runs = n->runs;
    return ks_dsmc_options_check(&d, m, len);
  }
  return KS_OK;
}

static int model_check(int dim, double alpha, double ge, char *m, size_t len) {
  ks_model md = ks_model_default();
  md.dim = dim;
  md.alpha = alpha;
  md.ge = ge;
  if (ks_model_check(&md, m, len) != KS_OK) return KS_EINVAL;
  if (!(alpha < 1.0)) return err(m, len, KS_EINVAL, "alpha = %g: the protocols need alpha < 1 (a finite T_st)", alpha);
  return KS_OK;
}

static int a2_check(const char *name, double a2, int dim, char *m, size_t len) {
  if (!(a2 >= 0.0 && a2 <= ks_init_sonine_a2_max(dim)))
    return err(m, len, KS_EINVAL, "%s = %g: must be 0 <= %s <= 4/(d+2) = %g (sonine:A2 is negative elsewhere)", name,
               a2, name, ks_init_sonine_a2_max(dim));
  return KS_OK;
}

static int times_check(double tmax, int nout, char *m, size_t len) {
  if (!(tmax > 0.0 && tmax <= 1e6)) return err(m, len, KS_EINVAL, "tmax = %g: must be 0 < tmax <= 1e6", tmax);
  if (nout < 3 || nout > 100000) return err(m, len, KS_EINVAL, "nout = %d: must be 3..100000", nout);
  return KS_OK;
}

static double T_range_ok(double T) { return T >= 1e-6 && T <= 1e8; }

/* ---- the solver ---------------------------------------------------------- */

static int make_solver(int dim, double alpha, double ge, const ks_memory_numerics *num, ks_solver **S) {
  ks_model m = ks_model_default();
  m.dim = dim;
  m.alpha = alpha;
  m.ge = ge;
  ks_grid g = {.dim = dim, .n = num->grid ? num->grid : (dim == 3 ? KS_SOLVER_GRID_3D : 64)};
  g.L = ks_solver_default_L(dim, g.n);
  ks_solver_options so;
  ks_solver_options_default(&g, &so);
  so.rtol = num->rtol;
  so.threads = num->threads;
  so.steady_tol = 0; /* the curves run to tmax: no steady stop */
  return ks_solver_create(&g, &m, &so, S);
}

static int solver_T_st(int dim, double alpha, double ge, const ks_memory_numerics *num, double T_guess,
                       double *T_st, char *msg, size_t len) {
  ks_solver *S = NULL;
  ks_init gi = {.kind = KS_INIT_GAUSS};
  int rc = make_solver(dim, alpha, ge, num, &S);
  if (!rc) rc = ks_solver_init(S, &gi, T_guess);
  ks_steady_options ko;
  ks_steady_options_default(&ko);
  ks_steady_result sr;
  if (!rc) rc = ks_steady_solve(S, &ko, &sr);
  if (rc) err(msg, len, rc, "steady state at alpha = %g: %s", alpha, S ? ks_solver_error(S) : ks_strerror(rc));
  else *T_st = sr.T;
  ks_solver_free(&S);
  return rc;
}

/* Rows of a run at the times t[1..n-1] (row 0 is the start), stopped at
 * T = T_stop when T_stop > 0.  Rows are copied into c from index i0. */
static int solver_rows(ks_solver *S, const double *t, int n, double t_off, double T_stop, ks_memory_curve *c,
                       int i0, int *filled, ks_solver_state *fin, char *msg, size_t len) {
  ks_solver_run_options ro;
  ks_solver_run_options_default(&ro);
  double *tt = malloc(sizeof(double) * (n > 0 ? n : 1));
  if (!tt) return KS_ENOMEM;
  int k = 0;
  for (int i = 0; i < n; i++)
    if (t[i] - t_off > 0) tt[k++] = t[i] - t_off;
  ro.times = tt;
  ro.ntimes = k;
  ro.tail_warn = 0;
  int rc = ks_solver_set_stop_T(S, T_stop);
  ks_solver_run_result rr;
  memset(&rr, 0, sizeof rr);
  if (!rc) rc = ks_solver_run(S, &ro, &rr);
  if (rc) err(msg, len, rc, "solver: %s", ks_solver_error(S));
  int m = 0;
  for (int j = 0; !rc && j < rr.nrows; j++) {
    const ks_solver_state *st = &rr.rows[j];
    if (j == 0 && i0 > 0) continue; /* the switch row is already the last of phase 1 */
    if (rr.stop == KS_SOLVER_TSTOP && j == rr.nrows - 1) break; /* the stop row: returned in fin */
    if (i0 + m >= c->n) break;
    c->t[i0 + m] = st->t + t_off;
    c->T[i0 + m] = st->T;
    c->a2[i0 + m] = st->a2;
    m++;
  }
  *filled = m;
  if (!rc && fin) {
    *fin = rr.fin;
    if (T_stop > 0 && rr.stop != KS_SOLVER_TSTOP)
      rc = err(msg, len, KS_EDOMAIN, "solver: T never reached the switch temperature %.10g up to t = %g (T = %.10g)",
               T_stop, rr.fin.t, rr.fin.T);
  }
  ks_solver_run_result_free(&rr);
  free(tt);
  return rc;
}

static int solver_curve(int dim, double alpha, double ge, const ks_memory_numerics *num, double a2_0, double T0,
                        const double *t, int n, ks_memory_curve *c, char *msg, size_t len) {
  ks_solver *S = NULL;
  ks_init in = {.kind = a2_0 > 0 ? KS_INIT_SONINE : KS_INIT_GAUSS, .a2 = a2_0};
  int rc = curve_alloc(c, n);
  if (!rc) rc = make_solver(dim, alpha, ge, num, &S);
  if (!rc) rc = ks_solver_init(S, &in, T0);
  if (rc && S) err(msg, len, rc, "solver: %s", ks_solver_error(S));
  int filled = 0;
  if (!rc) rc = solver_rows(S, t, n, 0.0, 0.0, c, 0, &filled, NULL, msg, len);
  if (!rc && filled != n) rc = err(msg, len, KS_ECONV, "solver: %d of %d rows (stopped early)", filled, n);
  ks_solver_free(&S);
  return rc;
}

/* ---- Sonine and DSMC curves ------------------------------------------------ */

static int sonine_curve(const ks_sonine *so, double a2_0, double T0, const double *t, int n, ks_memory_curve *c) {
  int rc = curve_alloc(c, n);
  if (!rc) rc = ks_sonine_temperature(so, T0, KS_SONINE_A2_KINETIC, a2_0, t, n, c->T, NULL, c->a2);
  if (!rc) memcpy(c->t, t, sizeof(double) * n);
  return rc;
}

static int dsmc_curve(int dim, double alpha, double ge, const ks_memory_numerics *num, double a2_0, double T0,
                      double tmax, int nout, double t_switch, double alpha_switch, ks_memory_curve *c, char *msg,
                      size_t len) {
  ks_dsmc_options d = ks_dsmc_options_default();
  d.model.dim = dim;
  d.model.alpha = alpha;
  d.model.ge = ge;
  d.particles = num->particles;
  d.runs = num->runs;
  d.seed = num->seed;
  d.threads = num->threads;
  d.tmax = tmax;
  d.nout = nout - 1;
  d.T0 = T0;
  d.init.kind = a2_0 > 0 ? KS_INIT_SONINE : KS_INIT_GAUSS;
  d.init.a2 = a2_0;
  d.t_switch = t_switch;
  d.alpha_switch = alpha_switch;
  ks_dsmc *h = NULL;
  const ks_dsmc_results *r = NULL;
  int rc = ks_dsmc_create(&d, &h, msg, len);
  if (!rc) {
    rc = ks_dsmc_run(h, &r, NULL, NULL);
    if (rc) err(msg, len, rc, "dsmc: %s", ks_dsmc_error(h));
  }
  if (!rc) rc = curve_alloc(c, r->nt);
  for (int i = 0; !rc && i < r->nt; i++) {
    c->t[i] = r->t[i];
    c->T[i] = r->T[i];
    c->T_se[i] = r->T_se[i];
    c->a2[i] = r->a2[i];
    c->a2_se[i] = r->a2_se[i];
  }
  ks_dsmc_free(&h);
  return rc;
}

/* ---- crossings --------------------------------------------------------------- */

static double slope(const ks_memory_curve *c, const double *y, int i) {
  const int n = c->n;
  if (i == 0) return (y[1] - y[0]) / (c->t[1] - c->t[0]);
  if (i == n - 1) return (y[n - 1] - y[n - 2]) / (c->t[n - 1] - c->t[n - 2]);
  return (y[i + 1] - y[i - 1]) / (c->t[i + 1] - c->t[i - 1]);
}

/* First resolved sign change of y = T_hot - T_cold (same times in both
 * curves); tol: |y| that must be exceeded after it (absolute). */
static void find_crossing(const ks_memory_curve *h, const ks_memory_curve *c, double tol_abs, double T_st,
                          ks_mpemba_module *m) {
  const int n = h->n;
  m->crossed = 0;
  m->t_cross = m->t_cross_se = m->T_cross = NAN;
  m->max_gap = 0.0;
  double *y = malloc(sizeof(double) * n), *se = malloc(sizeof(double) * n);
  if (!y || !se) {
    free(y);
    free(se);
    return;
  }
  for (int i = 0; i < n; i++) {
    y[i] = h->T[i] - c->T[i];
    se[i] = sqrt(h->T_se[i] * h->T_se[i] + c->T_se[i] * c->T_se[i]);
  }
  for (int i = 1; i < n && !m->crossed; i++) {
    if (!(y[i - 1] > 0 && y[i] <= 0)) continue;
    /* resolved: later |y| exceeds the tolerance (plus 3 se for DSMC) */
    int ok = 0;
    double gap = 0;
    for (int j = i; j < n; j++) {
      if (-y[j] > tol_abs + 3 * se[j]) ok = 1;
      gap = fmax(gap, -y[j]);
    }
    if (!ok) continue;
    /* cubic Hermite on [t_{i-1}, t_i], bisection for its root */
    const double t0 = h->t[i - 1], t1 = h->t[i], dt = t1 - t0;
    const double y0 = y[i - 1], y1 = y[i];
    const double d0 = slope(h, h->T, i - 1) - slope(c, c->T, i - 1), d1 = slope(h, h->T, i) - slope(c, c->T, i);
    double lo = 0, hi = 1;
    for (int it = 0; it < 60; it++) {
      const double u = 0.5 * (lo + hi), u2 = u * u, u3 = u2 * u;
      const double v = (2 * u3 - 3 * u2 + 1) * y0 + (u3 - 2 * u2 + u) * dt * d0 + (-2 * u3 + 3 * u2) * y1 +
                       (u3 - u2) * dt * d1;
      if (v > 0) lo = u;
      else hi = u;
    }
    const double u = 0.5 * (lo + hi);
    m->crossed = 1;
    m->t_cross = t0 + u * dt;
    m->T_cross = (1 - u) * h->T[i - 1] + u * h->T[i];
    const double dy = (y1 - y0) / dt;
    const double s = (1 - u) * se[i - 1] + u * se[i];
    m->t_cross_se = dy != 0 ? fabs(s / dy) : NAN;
    m->max_gap = gap / T_st;
  }
  free(y);
  free(se);
}

/* ---- Mpemba -------------------------------------------------------------------- */

void ks_mpemba_options_default(ks_mpemba_options *o) {
  memset(o, 0, sizeof *o);
  o->dim = 2;
  o->alpha = 0.8;
  o->ge = 1.0;
  /* point P1 of docs/memory.md: 2.02 and 2 times T_st(0.8) = 21.2552 */
  o->T0_hot = 42.9355;
  o->a2_hot = 0.5;
  o->T0_cold = 42.5104;
  o->a2_cold = 0.0;
  o->tmax = 2.0;
  o->nout = 321;
  o->dsmc_tmax = 0.2;
  o->dsmc_nout = 201;
  num_default(&o->num);
}

int ks_mpemba_options_check(const ks_mpemba_options *o, char *m, size_t len) {
  if (!o) return KS_EINVAL;
  if (model_check(o->dim, o->alpha, o->ge, m, len)) return KS_EINVAL;
  if (!T_range_ok(o->T0_hot)) return err(m, len, KS_EINVAL, "T0_hot = %g: must be 1e-06 <= T0 <= 1e+08", o->T0_hot);
  if (!T_range_ok(o->T0_cold))
    return err(m, len, KS_EINVAL, "T0_cold = %g: must be 1e-06 <= T0 <= 1e+08", o->T0_cold);
  if (!(o->T0_hot > o->T0_cold))
    return err(m, len, KS_EINVAL, "T0_hot = %g: must exceed T0_cold = %g", o->T0_hot, o->T0_cold);
  if (a2_check("a2_hot", o->a2_hot, o->dim, m, len) || a2_check("a2_cold", o->a2_cold, o->dim, m, len))
    return KS_EINVAL;
  if (times_check(o->tmax, o->nout, m, len)) return KS_EINVAL;
  if (o->dsmc_tmax != 0 || o->dsmc_nout != 0) {
    if (times_check(o->dsmc_tmax, o->dsmc_nout, m, len)) {
      char tmp[256];
      snprintf(tmp, sizeof tmp, "dsmc_%s", m);
      return err(m, len, KS_EINVAL, "%s", tmp);
    }
  }
  return num_check(&o->num, o->dim, m, len);
}

void ks_mpemba_result_free(ks_mpemba_result *r) {
  if (!r) return;
  ks_mpemba_module *ms[3] = {&r->solver, &r->sonine, &r->dsmc};
  for (int k = 0; k < 3; k++) {
    ks_memory_curve_free(&ms[k]->hot);
    ks_memory_curve_free(&ms[k]->cold);
  }
}

/* Mpemba rows: dense at early times, where the crossings fall:
 * t_i = tmax (e^{6 u} - 1)/(e^6 - 1), u = i/(n-1) (at n = 321 the first
 * step is 4.7e-5 tmax, the last 1.9e-2 tmax). */
static double *mpemba_times(double tmax, int n) {
  double *t = malloc(sizeof(double) * n);
  if (t)
    for (int i = 0; i < n; i++) t[i] = tmax * expm1(6.0 * i / (n - 1)) / expm1(6.0);
  return t;
}

static double *uniform_times(double tmax, int n) {
  double *t = malloc(sizeof(double) * n);
  if (t)
    for (int i = 0; i < n; i++) t[i] = tmax * i / (n - 1);
  return t;
}

int ks_mpemba_pair(const ks_mpemba_options *o, ks_mpemba_result *r, ks_scene_log_fn log, void *user, char *msg,
                   size_t len) {
  memset(r, 0, sizeof *r);
  int rc = ks_mpemba_options_check(o, msg, len);
  if (rc) return rc;
  const double w0 = ks_wall_seconds();
  double *t = mpemba_times(o->tmax, o->nout);
  if (!t) return KS_ENOMEM;
  rc = solver_T_st(o->dim, o->alpha, o->ge, &o->num, o->T0_cold, &r->T_st, msg, len);
  if (!rc) rc = solver_curve(o->dim, o->alpha, o->ge, &o->num, o->a2_hot, o->T0_hot, t, o->nout, &r->solver.hot, msg, len);
  if (!rc)
    rc = solver_curve(o->dim, o->alpha, o->ge, &o->num, o->a2_cold, o->T0_cold, t, o->nout, &r->solver.cold, msg, len);
  if (!rc) find_crossing(&r->solver.hot, &r->solver.cold, RESOLVE_TOL * r->T_st, r->T_st, &r->solver);
  if (!rc) {
    ks_model m = ks_model_default();
    m.dim = o->dim;
    m.alpha = o->alpha;
    m.ge = o->ge;
    ks_sonine *so = NULL;
    ks_sonine_steady sst;
    rc = ks_sonine_create(&m, &so);
    if (!rc) rc = ks_sonine_steady_state(so, &sst);
    if (!rc) r->T_st_sonine = sst.T_st;
    if (!rc) rc = sonine_curve(so, o->a2_hot, o->T0_hot, t, o->nout, &r->sonine.hot);
    if (!rc) rc = sonine_curve(so, o->a2_cold, o->T0_cold, t, o->nout, &r->sonine.cold);
    if (rc) err(msg, len, rc, "sonine: %s", ks_strerror(rc));
    else find_crossing(&r->sonine.hot, &r->sonine.cold, RESOLVE_TOL * r->T_st_sonine, r->T_st_sonine, &r->sonine);
    ks_sonine_free(&so);
  }
  if (!rc && o->dsmc_file) {
    ks_table *tb = NULL;
    rc = ks_table_read(o->dsmc_file, &tb, msg, len);
    int c[9];
    const char *names[9] = {"t", "T_hot", "T_hot_se", "a2_hot", "a2_hot_se", "T_cold", "T_cold_se", "a2_cold", "a2_cold_se"};
    for (int k = 0; !rc && k < 9; k++)
      if ((c[k] = ks_table_col(tb, names[k])) < 0)
        rc = err(msg, len, KS_EINVAL, "dsmc_file = %s: no column %s (not a mpemba_dsmc.tsv)", o->dsmc_file, names[k]);
    if (!rc) rc = curve_alloc(&r->dsmc.hot, tb->nrows);
    if (!rc) rc = curve_alloc(&r->dsmc.cold, tb->nrows);
    for (int i = 0; !rc && i < tb->nrows; i++) {
      const double *row = tb->data + (size_t)i * tb->ncols;
      ks_memory_curve *h = &r->dsmc.hot, *cc = &r->dsmc.cold;
      h->t[i] = cc->t[i] = row[c[0]];
      h->T[i] = row[c[1]];
      h->T_se[i] = row[c[2]];
      h->a2[i] = row[c[3]];
      h->a2_se[i] = row[c[4]];
      cc->T[i] = row[c[5]];
      cc->T_se[i] = row[c[6]];
      cc->a2[i] = row[c[7]];
      cc->a2_se[i] = row[c[8]];
    }
    ks_table_free(&tb);
    if (!rc) find_crossing(&r->dsmc.hot, &r->dsmc.cold, 0.0, r->T_st, &r->dsmc);
  } else if (!rc && o->num.dsmc) {
    app_say(log, user, "mpemba: DSMC %ld x %ld, two starts", o->num.particles, o->num.runs);
    const double dt = o->dsmc_tmax > 0 ? o->dsmc_tmax : o->tmax;
    const int dn = o->dsmc_nout > 0 ? o->dsmc_nout : o->nout;
    rc = dsmc_curve(o->dim, o->alpha, o->ge, &o->num, o->a2_hot, o->T0_hot, dt, dn, 0, 0, &r->dsmc.hot, msg, len);
    if (!rc)
      rc = dsmc_curve(o->dim, o->alpha, o->ge, &o->num, o->a2_cold, o->T0_cold, dt, dn, 0, 0, &r->dsmc.cold, msg, len);
    if (!rc) find_crossing(&r->dsmc.hot, &r->dsmc.cold, 0.0, r->T_st, &r->dsmc);
  }
  if (!rc && r->dsmc.hot.n) {
    r->compared = 1;
    r->pass = r->solver.crossed == r->dsmc.crossed &&
              (!r->solver.crossed || fabs(r->solver.t_cross - r->dsmc.t_cross) <= 3 * r->dsmc.t_cross_se);
  }
  free(t);
  r->wall = ks_wall_seconds() - w0;
  return rc;
}

int ks_mpemba_map_check(const ks_mpemba_options *base, const double *xs, int nx, const double *das, int nd,
                        double cold_ratio, char *msg, size_t len) {
  ks_mpemba_options o = *base;
  o.T0_hot = 2;
  o.T0_cold = 1;
  o.a2_hot = o.a2_cold = 0;
  int rc = ks_mpemba_options_check(&o, msg, len);
  if (rc) return rc;
  if (nx < 1 || nd < 1 || !xs || !das) return err(msg, len, KS_EINVAL, "x: the map needs at least one x and one da2");
  if (!(cold_ratio > 0 && cold_ratio <= 1e6))
    return err(msg, len, KS_EINVAL, "cold_ratio = %g: must be 0 < cold_ratio <= 1e6", cold_ratio);
  for (int i = 0; i < nx; i++)
    if (!(xs[i] > cold_ratio && xs[i] <= 1e6))
      return err(msg, len, KS_EINVAL, "x = %g: T0_hot/T_st must exceed cold_ratio %g", xs[i], cold_ratio);
  for (int j = 0; j < nd; j++)
    if (a2_check("|da2|", fabs(das[j]), o.dim, msg, len)) return KS_EINVAL;
  return KS_OK;
}

int ks_mpemba_map(const ks_mpemba_options *base, const double *xs, int nx, const double *das, int nd,
                  double cold_ratio, ks_mpemba_map_row *rows, double *T_st, ks_scene_log_fn log, void *user,
                  char *msg, size_t len) {
  ks_mpemba_options o = *base;
  int rc = ks_mpemba_map_check(base, xs, nx, das, nd, cold_ratio, msg, len);
  if (rc) return rc;
  double *t = mpemba_times(o.tmax, o.nout);
  if (!t) return KS_ENOMEM;
  ks_model m = ks_model_default();
  m.dim = o.dim;
  m.alpha = o.alpha;
  m.ge = o.ge;
  ks_sonine *so = NULL;
  ks_sonine_steady sst;
  double Ts = 0;
  rc = solver_T_st(o.dim, o.alpha, o.ge, &o.num, 20.0, &Ts, msg, len);
  if (!rc && (rc = ks_sonine_create(&m, &so)) == KS_OK) rc = ks_sonine_steady_state(so, &sst);
  if (T_st) *T_st = Ts;
  /* the cold curves, once per cold state: a Gaussian, or sonine:|da2| */
  ks_memory_curve *cold = calloc((size_t)nd + 1, sizeof *cold), *cold_so = calloc((size_t)nd + 1, sizeof *cold_so);
  if (!cold || !cold_so) rc = KS_ENOMEM;
  for (int j = 0; !rc && j <= nd; j++) {
    const double a = j == nd ? 0.0 : (das[j] < 0 ? -das[j] : -1);
    if (a < 0) continue;
    app_say(log, user, "mpemba map: cold start sonine:%g at %g T_st", a, cold_ratio);
    rc = solver_curve(o.dim, o.alpha, o.ge, &o.num, a, cold_ratio * Ts, t, o.nout, &cold[j], msg, len);
    if (!rc) rc = sonine_curve(so, a, cold_ratio * Ts, t, o.nout, &cold_so[j]); /* the same absolute starts */
  }
  int done = 0;
  for (int i = 0; !rc && i < nx; i++)
    for (int j = 0; !rc && j < nd; j++) {
      ks_mpemba_map_row *row = &rows[i * nd + j];
      memset(row, 0, sizeof *row);
      row->x = xs[i];
      row->da2 = das[j];
      row->a2_hot = das[j] > 0 ? das[j] : 0;
      row->a2_cold = das[j] < 0 ? -das[j] : 0;
      row->T0_hot = xs[i] * Ts;
      row->T0_cold = cold_ratio * Ts;
      const int jc = das[j] < 0 ? j : nd;
      ks_mpemba_module ms, mo;
      memset(&ms, 0, sizeof ms);
      memset(&mo, 0, sizeof mo);
      rc = solver_curve(o.dim, o.alpha, o.ge, &o.num, row->a2_hot, row->T0_hot, t, o.nout, &ms.hot, msg, len);
      if (!rc) rc = sonine_curve(so, row->a2_hot, row->T0_hot, t, o.nout, &mo.hot);
      if (!rc) {
        find_crossing(&ms.hot, &cold[jc], RESOLVE_TOL * Ts, Ts, &ms);
        find_crossing(&mo.hot, &cold_so[jc], RESOLVE_TOL * sst.T_st, sst.T_st, &mo);
        row->solver_crossed = ms.crossed;
        row->solver_t_cross = ms.t_cross;
        row->solver_max_gap = ms.max_gap;
        row->sonine_crossed = mo.crossed;
        row->sonine_t_cross = mo.t_cross;
        row->sonine_max_gap = mo.max_gap;
      }
      ks_memory_curve_free(&ms.hot);
      ks_memory_curve_free(&mo.hot);
      app_say(log, user, "mpemba map: %d/%d (x %g, da2 %g): solver %s %.4g, Sonine %s %.4g", ++done, nx * nd, xs[i],
          das[j], ms.crossed ? "crossed at" : "no crossing", ms.t_cross, mo.crossed ? "crossed at" : "no crossing",
          mo.t_cross);
    }
  for (int j = 0; cold && j <= nd; j++) ks_memory_curve_free(&cold[j]);
  for (int j = 0; cold_so && j <= nd; j++) ks_memory_curve_free(&cold_so[j]);
  free(cold);
  free(cold_so);
  ks_sonine_free(&so);
  free(t);
  return rc;
}

/* ---- Kovacs -------------------------------------------------------------------- */

void ks_kovacs_options_default(ks_kovacs_options *o) {
  memset(o, 0, sizeof *o);
  o->dim = 2;
  o->alpha1 = 0.5;
  o->alpha2 = 0.8;
  o->ge = 1.0;
  o->T0 = 200.0;
  o->a2_0 = 0.0;
  o->tmax = 12.0;
  o->nout = 481;
  num_default(&o->num);
}

int ks_kovacs_options_check(const ks_kovacs_options *o, char *m, size_t len) {
  if (!o) return KS_EINVAL;
  if (!(o->alpha1 > 0 && o->alpha1 < 1)) return err(m, len, KS_EINVAL, "alpha1 = %g: must be 0 < alpha1 < 1", o->alpha1);
  if (!(o->alpha2 > 0 && o->alpha2 < 1)) return err(m, len, KS_EINVAL, "alpha2 = %g: must be 0 < alpha2 < 1", o->alpha2);
  if (model_check(o->dim, o->alpha1, o->ge, m, len)) return KS_EINVAL;
  if (o->alpha1 == o->alpha2) return err(m, len, KS_EINVAL, "alpha2 = %g: must differ from alpha1", o->alpha2);
  if (!T_range_ok(o->T0)) return err(m, len, KS_EINVAL, "T0 = %g: must be 1e-06 <= T0 <= 1e+08", o->T0);
  if (a2_check("a2_0", o->a2_0, o->dim, m, len)) return KS_EINVAL;
  if (times_check(o->tmax, o->nout, m, len)) return KS_EINVAL;
  return num_check(&o->num, o->dim, m, len);
}

void ks_kovacs_result_free(ks_kovacs_result *r) {
  if (!r) return;
  ks_memory_curve_free(&r->solver.c);
  ks_memory_curve_free(&r->sonine.c);
  ks_memory_curve_free(&r->dsmc.c);
}

/* Signed extremum of (T - T_sw)/T_sw after the switch. */
static void hump_of(const ks_memory_curve *c, double t_w, double T_sw, ks_kovacs_module *k) {
  k->hump = 0;
  k->hump_se = 0;
  k->t_hump = NAN;
  for (int i = 0; i < c->n; i++) {
    if (!(c->t[i] > t_w)) continue;
    const double h = (c->T[i] - T_sw) / T_sw;
    if (fabs(h) > fabs(k->hump)) {
      k->hump = h;
      k->hump_se = c->T_se[i] / T_sw;
      k->t_hump = c->t[i];
    }
  }
}

static int kovacs_solver(const ks_kovacs_options *o, const double *t, ks_kovacs_result *r, char *msg, size_t len) {
  ks_kovacs_module *k = &r->solver;
  int rc = solver_T_st(o->dim, o->alpha2, o->ge, &o->num, o->T0, &k->T_sw, msg, len);
  if (!rc) rc = solver_T_st(o->dim, o->alpha1, o->ge, &o->num, o->T0, &r->T_st1, msg, len);
  if (rc) return rc;
  if (!((o->T0 - k->T_sw) * (r->T_st1 - k->T_sw) < 0))
    return err(msg, len, KS_EINVAL,
               "T0 = %g: the relaxation at alpha1 = %g (T_st %.6g) never passes T_st(alpha2) = %.6g; choose T0 "
               "on the other side of T_st(alpha2)",
               o->T0, o->alpha1, r->T_st1, k->T_sw);
  ks_solver *S = NULL;
  ks_init in = {.kind = o->a2_0 > 0 ? KS_INIT_SONINE : KS_INIT_GAUSS, .a2 = o->a2_0};
  rc = curve_alloc(&k->c, o->nout + 1);
  if (!rc) rc = make_solver(o->dim, o->alpha1, o->ge, &o->num, &S);
  if (!rc) rc = ks_solver_init(S, &in, o->T0);
  ks_solver_state fin;
  int n1 = 0, n2 = 0;
  if (!rc) rc = solver_rows(S, t, o->nout, 0.0, k->T_sw, &k->c, 0, &n1, &fin, msg, len);
  if (rc) {
    ks_solver_free(&S);
    return rc;
  }
  k->t_w = fin.t;
  k->a2_w = fin.a2;
  /* the switch row, then alpha2 from the same phi */
  k->c.t[n1] = fin.t;
  k->c.T[n1] = fin.T;
  k->c.a2[n1] = fin.a2;
  const ks_grid *g = ks_solver_grid(S);
  const size_t np = ks_grid_size(g);
  double *phi = malloc(sizeof(double) * np);
  if (!phi) rc = KS_ENOMEM;
  else memcpy(phi, ks_solver_phi(S), sizeof(double) * np);
  ks_solver_free(&S);
  if (!rc) rc = make_solver(o->dim, o->alpha2, o->ge, &o->num, &S);
  if (!rc) rc = ks_solver_init_data(S, phi, fin.T);
  if (rc && S) err(msg, len, rc, "solver (alpha2): %s", ks_solver_error(S));
  if (!rc) rc = solver_rows(S, t, o->nout, k->t_w, 0.0, &k->c, n1 + 1, &n2, NULL, msg, len);
  k->c.n = n1 + 1 + n2;
  free(phi);
  ks_solver_free(&S);
  if (!rc) hump_of(&k->c, k->t_w, k->T_sw, k);
  return rc;
}

/* Sonine: phase 1 at alpha1 (kinetic closure) to T = T_sw by bisection in t,
 * phase 2 at alpha2 from (T_sw, a2_w). */
static int kovacs_sonine(const ks_kovacs_options *o, const double *t, ks_kovacs_result *r, char *msg, size_t len) {
  ks_kovacs_module *k = &r->sonine;
  ks_model m1 = ks_model_default(), m2;
  m1.dim = o->dim;
  m1.ge = o->ge;
  m1.alpha = o->alpha1;
  m2 = m1;
  m2.alpha = o->alpha2;
  ks_sonine *s1 = NULL, *s2 = NULL;
  ks_sonine_steady st1, st2;
  int rc = ks_sonine_create(&m1, &s1);
  if (!rc) rc = ks_sonine_create(&m2, &s2);
  if (!rc) rc = ks_sonine_steady_state(s1, &st1);
  if (!rc) rc = ks_sonine_steady_state(s2, &st2);
  if (!rc) rc = curve_alloc(&k->c, o->nout + 1);
  if (rc) goto done;
  k->T_sw = st2.T_st;
  if (!((o->T0 - k->T_sw) * (st1.T_st - k->T_sw) < 0)) {
    rc = err(msg, len, KS_EINVAL, "sonine: the relaxation at alpha1 never passes T_st(alpha2) = %.6g", k->T_sw);
    goto done;
  }
  {
    const double sgn = o->T0 > k->T_sw ? 1 : -1;
    double lo = 0, hi = o->tmax, T1, a1;
    double tt = hi;
    rc = ks_sonine_temperature(s1, o->T0, KS_SONINE_A2_KINETIC, o->a2_0, &tt, 1, &T1, NULL, &a1);
    if (!rc && sgn * (T1 - k->T_sw) > 0) {
      rc = err(msg, len, KS_EDOMAIN, "sonine: T does not reach T_st(alpha2) by tmax = %g", o->tmax);
      goto done;
    }
    for (int it = 0; !rc && it < 80; it++) {
      tt = 0.5 * (lo + hi);
      rc = ks_sonine_temperature(s1, o->T0, KS_SONINE_A2_KINETIC, o->a2_0, &tt, 1, &T1, NULL, &a1);
      if (sgn * (T1 - k->T_sw) > 0) lo = tt;
      else hi = tt;
    }
    k->t_w = 0.5 * (lo + hi);
    tt = k->t_w;
    if (!rc) rc = ks_sonine_temperature(s1, o->T0, KS_SONINE_A2_KINETIC, o->a2_0, &tt, 1, &T1, NULL, &k->a2_w);
    int n1 = 0;
    while (n1 < o->nout && t[n1] < k->t_w) n1++;
    if (!rc && n1 > 0) rc = ks_sonine_temperature(s1, o->T0, KS_SONINE_A2_KINETIC, o->a2_0, t, n1, k->c.T, NULL, k->c.a2);
    for (int i = 0; i < n1; i++) k->c.t[i] = t[i];
    k->c.t[n1] = k->t_w;
    k->c.T[n1] = k->T_sw;
    k->c.a2[n1] = k->a2_w;
    const int n2 = o->nout - n1;
    double *t2 = malloc(sizeof(double) * (n2 + 1));
    if (!t2) rc = KS_ENOMEM;
    if (!rc && n2 > 0) {
      for (int i = 0; i < n2; i++) t2[i] = t[n1 + i] - k->t_w;
      rc = ks_sonine_temperature(s2, k->T_sw, KS_SONINE_A2_KINETIC, k->a2_w, t2, n2, k->c.T + n1 + 1, NULL,
                                 k->c.a2 + n1 + 1);
      for (int i = 0; i < n2; i++) k->c.t[n1 + 1 + i] = t[n1 + i];
    }
    free(t2);
    k->c.n = n1 + 1 + (n2 > 0 ? n2 : 0);
    if (rc) err(msg, len, rc, "sonine: %s", ks_strerror(rc));
    else hump_of(&k->c, k->t_w, k->T_sw, k);
  }
done:
  ks_sonine_free(&s1);
  ks_sonine_free(&s2);
  return rc;
}

/* DSMC: a pilot ensemble at alpha1 gives the time t_w where the mean T
 * crosses the solver's T_st(alpha2) (linear interpolation, error from
 * se/|dT/dt|); the same seeds then run with the switch at t_w. */
static int kovacs_dsmc(const ks_kovacs_options *o, ks_kovacs_result *r, ks_scene_log_fn log, void *user, char *msg,
                       size_t len) {
  ks_kovacs_module *k = &r->dsmc;
  k->T_sw = r->solver.T_sw;
  ks_memory_curve pilot;
  const double tp = fmin(o->tmax, 1.5 * r->solver.t_w);
  const int np = o->nout;
  app_say(log, user, "kovacs: DSMC pilot at alpha1 to t = %g", tp);
  int rc = dsmc_curve(o->dim, o->alpha1, o->ge, &o->num, o->a2_0, o->T0, tp, np, 0, 0, &pilot, msg, len);
  if (rc) return rc;
  const double sgn = o->T0 > k->T_sw ? 1 : -1;
  int i = 1;
  while (i < pilot.n && sgn * (pilot.T[i] - k->T_sw) > 0) i++;
  if (i >= pilot.n) {
    ks_memory_curve_free(&pilot);
    return err(msg, len, KS_EDOMAIN, "dsmc: the pilot's T does not reach %.6g by t = %g", k->T_sw, tp);
  }
  const double u = (pilot.T[i - 1] - k->T_sw) / (pilot.T[i - 1] - pilot.T[i]);
  k->t_w = pilot.t[i - 1] + u * (pilot.t[i] - pilot.t[i - 1]);
  const double dTdt = (pilot.T[i] - pilot.T[i - 1]) / (pilot.t[i] - pilot.t[i - 1]);
  k->t_w_se = fabs(((1 - u) * pilot.T_se[i - 1] + u * pilot.T_se[i]) / dTdt);
  k->a2_w = (1 - u) * pilot.a2[i - 1] + u * pilot.a2[i];
  ks_memory_curve_free(&pilot);
  app_say(log, user, "kovacs: DSMC switch at t_w = %.6g +- %.2g; full run", k->t_w, k->t_w_se);
  rc = dsmc_curve(o->dim, o->alpha1, o->ge, &o->num, o->a2_0, o->T0, o->tmax, o->nout, k->t_w, o->alpha2, &k->c, msg,
                  len);
  if (!rc) hump_of(&k->c, k->t_w, k->T_sw, k);
  return rc;
}

static int kovacs_load(const ks_kovacs_options *o, ks_kovacs_result *r, char *msg, size_t len) {
  ks_table *tb = NULL;
  int rc = ks_table_read(o->dsmc_file, &tb, msg, len);
  if (rc) return rc;
  const int ct = ks_table_col(tb, "t"), cT = ks_table_col(tb, "T"), cs = ks_table_col(tb, "T_se"),
            ca = ks_table_col(tb, "a2"), cq = ks_table_col(tb, "a2_se");
  long N = 0;
  const char *p = tb->comments ? strstr(tb->comments, "DSMC particles ") : NULL;
  if (p) N = strtol(p + 15, NULL, 10);
  /* the switch time the run used (its pilot's), from the header */
  double tw_file = NAN, tw_se_file = NAN;
  p = tb->comments ? strstr(tb->comments, "; t_w ") : NULL;
  if (p) {
    char *e;
    tw_file = strtod(p + 6, &e);
    if (e != p + 6 && !strncmp(e, " +- ", 4)) tw_se_file = strtod(e + 4, NULL);
  }
  if (ct < 0 || cT < 0 || cs < 0 || ca < 0 || cq < 0 || tb->nrows < 3 || N < 2) {
    ks_table_free(&tb);
    return err(msg, len, KS_EINVAL,
               "dsmc_file = %s: not a kovacs_dsmc.tsv (needs columns t, T, T_se, a2, a2_se and a 'DSMC particles N' header)",
               o->dsmc_file);
  }
  ks_kovacs_module *k = &r->dsmc;
  rc = curve_alloc(&k->c, tb->nrows);
  for (int i = 0; !rc && i < tb->nrows; i++) {
    const double *row = tb->data + (size_t)i * tb->ncols;
    k->c.t[i] = row[ct];
    k->c.T[i] = row[cT];
    k->c.T_se[i] = row[cs];
    k->c.a2[i] = row[ca];
    k->c.a2_se[i] = row[cq];
  }
  ks_table_free(&tb);
  if (rc) return rc;
  r->dsmc_particles = N;
  /* its switch: where the mean T first crosses the solver's T_sw */
  k->T_sw = r->solver.T_sw;
  const double sgn = o->T0 > k->T_sw ? 1 : -1;
  int i = 1;
  while (i < k->c.n && sgn * (k->c.T[i] - k->T_sw) > 0) i++;
  if (i >= k->c.n) return err(msg, len, KS_EINVAL, "dsmc_file = %s: T never crosses T_sw = %.8g", o->dsmc_file, k->T_sw);
  double u = (k->c.T[i - 1] - k->T_sw) / (k->c.T[i - 1] - k->c.T[i]);
  k->t_w = k->c.t[i - 1] + u * (k->c.t[i] - k->c.t[i - 1]);
  k->t_w_se = fabs(((1 - u) * k->c.T_se[i - 1] + u * k->c.T_se[i]) /
                   ((k->c.T[i] - k->c.T[i - 1]) / (k->c.t[i] - k->c.t[i - 1])));
  if (isfinite(tw_file) && tw_file > k->c.t[i - 1] && tw_file <= k->c.t[i]) { /* the header's, exact */
    k->t_w = tw_file;
    k->t_w_se = tw_se_file;
    u = (tw_file - k->c.t[i - 1]) / (k->c.t[i] - k->c.t[i - 1]);
  }
  k->a2_w = (1 - u) * k->c.a2[i - 1] + u * k->c.a2[i];
  hump_of(&k->c, k->t_w, k->T_sw, k);
  return KS_OK;
}

/* Solver at DSMC's rows after the switch, aligned at the switch times
 * (linear interpolation in the solver's rows). */
static void kovacs_compare(ks_kovacs_result *r) {
  const ks_memory_curve *s = &r->solver.c, *d = &r->dsmc.c;
  if (!s->n || !d->n || r->dsmc_particles < 2) return;
  r->compared = 1;
  r->max_excess = 0;
  for (int i = 0; i < d->n; i++) {
    if (!(d->t[i] > r->dsmc.t_w)) continue;
    const double ts = d->t[i] - r->dsmc.t_w + r->solver.t_w;
    int j = 1;
    while (j < s->n - 1 && s->t[j] < ts) j++;
    if (ts > s->t[s->n - 1] || ts < s->t[0]) continue;
    const double u = (ts - s->t[j - 1]) / (s->t[j] - s->t[j - 1]);
    const double Ts = (1 - u) * s->T[j - 1] + u * s->T[j];
    const double allow = 3 * d->T_se[i] + 2.0 * Ts / (double)r->dsmc_particles;
    r->max_excess = fmax(r->max_excess, fabs(d->T[i] - Ts) / allow);
  }
  r->pass = r->max_excess <= 1.0;
}

int ks_kovacs_run(const ks_kovacs_options *o, ks_kovacs_result *r, ks_scene_log_fn log, void *user, char *msg,
                  size_t len) {
  memset(r, 0, sizeof *r);
  int rc = ks_kovacs_options_check(o, msg, len);
  if (rc) return rc;
  const double w0 = ks_wall_seconds();
  double *t = uniform_times(o->tmax, o->nout);
  if (!t) return KS_ENOMEM;
  app_say(log, user, "kovacs: solver, alpha %g -> %g", o->alpha1, o->alpha2);
  rc = kovacs_solver(o, t, r, msg, len);
  if (!rc) rc = kovacs_sonine(o, t, r, msg, len);
  if (!rc && o->dsmc_file) rc = kovacs_load(o, r, msg, len);
  else if (!rc && o->num.dsmc) {
    rc = kovacs_dsmc(o, r, log, user, msg, len);
    r->dsmc_particles = o->num.particles;
  }
  if (!rc) kovacs_compare(r);
  free(t);
  r->wall = ks_wall_seconds() - w0;
  return rc;
}

/* ---- files ------------------------------------------------------------------------ */

static int write_curves(const char *path, const char *meta, const ks_memory_curve *a, const ks_memory_curve *b) {
  const char *names2[] = {"t", "T_hot", "T_hot_se", "a2_hot", "a2_hot_se", "T_cold", "T_cold_se", "a2_cold", "a2_cold_se"};
  const char *names1[] = {"t", "T", "T_se", "a2", "a2_se"};
  const int nc = b ? 9 : 5;
  ks_tsv *f = NULL;
  int rc = ks_tsv_open(&f, path, nc, b ? names2 : names1, meta);
  for (int i = 0; !rc && i < a->n; i++) {
    double row[9] = {a->t[i], a->T[i], a->T_se[i], a->a2[i], a->a2_se[i], 0, 0, 0, 0};
    if (b) {
      row[5] = b->T[i];
      row[6] = b->T_se[i];
      row[7] = b->a2[i];
      row[8] = b->a2_se[i];
    }
    rc = ks_tsv_row(f, row);
  }
  if (!rc) rc = ks_tsv_finish(f, NULL);
  ks_tsv_free(&f);
  return rc;
}

int ks_mpemba_write(const char *dir, const ks_mpemba_options *o, const ks_mpemba_result *r, const char *command,
                    char *msg, size_t len) {
  int rc = ks_mkdir_p(dir);
  if (rc) return err(msg, len, rc, "out = %s: cannot create the folder", dir);
  const char *mods[3] = {"solver", "sonine", "dsmc"};
  const ks_mpemba_module *ms[3] = {&r->solver, &r->sonine, &r->dsmc};
  char files[3][1200];
  int nf = 0;
  for (int k = 0; k < 3; k++) {
    if (!ms[k]->hot.n) continue;
    char meta[2048], name[64];
    snprintf(meta, sizeof meta,
             "%s\nkinsolve %s; Mpemba pair (%s), d %d, alpha %.17g, ge %.17g\n"
             "hot: sonine:%.17g at T0 %.17g; cold: sonine:%.17g at T0 %.17g; T_st (solver, KINSOL) %.17g\n"
             "grid %d; rtol %g; DSMC particles %ld runs %ld seed %llu\n"
             "crossed %d; t_cross %.10g +- %.3g; T_cross %.10g; max_gap (T_cold - T_hot)/T_st %.3g",
             command ? command : "", ks_version(), mods[k], o->dim, o->alpha, o->ge, o->a2_hot, o->T0_hot,
             o->a2_cold, o->T0_cold, r->T_st, o->num.grid ? o->num.grid : (o->dim == 3 ? KS_SOLVER_GRID_3D : 64),
             o->num.rtol, o->num.particles, o->num.runs, (unsigned long long)o->num.seed, ms[k]->crossed,
             ms[k]->t_cross, ms[k]->t_cross_se, ms[k]->T_cross, ms[k]->max_gap);
    snprintf(name, sizeof name, "mpemba_%s.tsv", mods[k]);
    if (k == 2 && o->dsmc_file) { /* stored DSMC: plotted from where it is */
      if (snprintf(files[nf], sizeof files[nf], "%s", o->dsmc_file) >= (int)sizeof files[nf])
        return err(msg, len, KS_EINVAL, "dsmc_file: too long");
    } else {
      if (ks_path_join(files[nf], sizeof files[nf], dir, name)) return err(msg, len, KS_EINVAL, "out = %s: too long", dir);
      rc = write_curves(files[nf], meta, &ms[k]->hot, &ms[k]->cold);
      if (rc) return err(msg, len, rc, "%s: cannot write (%s)", files[nf], ks_strerror(rc));
    }
    nf++;
  }
  char png[1200];
  if (ks_path_join(png, sizeof png, dir, "mpemba.png")) return err(msg, len, KS_EINVAL, "out = %s: too long", dir);
  char script[4096];
  int off = snprintf(script, sizeof script,
                     "set multiplot layout 1,2\n"
                     "set xlabel 't'\nset ylabel 'T(t) / T_{st}'\nset key top right\nset grid\n"
                     "Tst = %.17g\n",
                     r->T_st);
  const char *style[3] = {"lines lw 2", "lines dt 2 lw 1.5", "yerrorbars pt 7 ps 0.4"};
  const char *tag[3] = {"solver", "Sonine", "DSMC"};
  off += snprintf(script + off, sizeof script - off, "plot ");
  for (int k = 0, j = 0; k < 3; k++) {
    if (!ms[k]->hot.n) continue;
    const char *every = k == 2 ? " every 8" : "";
    if (k == 2)
      off += snprintf(script + off, sizeof script - off,
                      "%sfile%d%s u 1:($2/Tst):($3/Tst) w %s lc rgb '#d62728' t 'hot, %s', "
                      "file%d%s u 1:($6/Tst):($7/Tst) w %s lc rgb '#1f77b4' t 'cold, %s'",
                      j ? ", " : "", j, every, style[k], tag[k], j, every, style[k], tag[k]);
    else
      off += snprintf(script + off, sizeof script - off,
                      "%sfile%d u 1:($2/Tst) w %s lc rgb '#d62728' t 'hot, %s', "
                      "file%d u 1:($6/Tst) w %s lc rgb '#1f77b4' t 'cold, %s'",
                      j ? ", " : "", j, style[k], tag[k], j, style[k], tag[k]);
    j++;
  }
  off += snprintf(script + off, sizeof script - off,
                  "\nset ylabel '(T_{hot} - T_{cold}) / T_{st}'\nset key top right\n"
                  "plot 0 w l lc rgb 'gray' notitle");
  for (int k = 0, j = 0; k < 3; k++) {
    if (!ms[k]->hot.n) continue;
    if (k == 2)
      off += snprintf(script + off, sizeof script - off,
                      ", file%d every 8 u 1:(($2-$6)/Tst):(sqrt($3**2+$7**2)/Tst) w yerrorbars pt 7 ps 0.4 lc rgb "
                      "'black' t '%s'",
                      j, tag[k]);
    else
      off += snprintf(script + off, sizeof script - off, ", file%d u 1:(($2-$6)/Tst) w %s lc rgb '%s' t '%s'", j,
                      style[k], k ? "#2ca02c" : "black", tag[k]);
    j++;
  }
  snprintf(script + off, sizeof script - off, "\nunset multiplot\n");
  const char *fl[3] = {files[0], files[1], files[2]};
  rc = ks_plot_png(png, 1200, 480, script, nf, fl);
  if (rc && rc != KS_EUNSUPPORTED) return err(msg, len, rc, "%s: gnuplot failed", png);
  return KS_OK;
}

int ks_kovacs_write(const char *dir, const ks_kovacs_options *o, const ks_kovacs_result *r, const char *command,
                    char *msg, size_t len) {
  int rc = ks_mkdir_p(dir);
  if (rc) return err(msg, len, rc, "out = %s: cannot create the folder", dir);
  const char *mods[3] = {"solver", "sonine", "dsmc"};
  const ks_kovacs_module *ms[3] = {&r->solver, &r->sonine, &r->dsmc};
  char files[3][1200];
  double Tsw[3] = {0, 0, 0}, tw[3] = {0, 0, 0};
  int nf = 0, which[3];
  for (int k = 0; k < 3; k++) {
    if (!ms[k]->c.n) continue;
    char meta[2048], name[64];
    snprintf(meta, sizeof meta,
             "%s\nkinsolve %s; Kovacs protocol (%s), d %d, ge %.17g: sonine:%.17g at T0 %.17g, alpha1 %.17g until "
             "T = T_sw, then alpha2 %.17g\n"
             "T_sw %.17g (%s); t_w %.12g +- %.3g; a2(t_w) %.8g\n"
             "hump (T - T_sw)/T_sw %.6g +- %.2g at t %.6g\n"
             "grid %d; rtol %g; DSMC particles %ld runs %ld seed %llu",
             command ? command : "", ks_version(), mods[k], o->dim, o->ge, o->a2_0, o->T0, o->alpha1, o->alpha2,
             ms[k]->T_sw,
             k == 1 ? "Sonine T_st(alpha2)" : "solver T_st(alpha2), KINSOL", ms[k]->t_w, ms[k]->t_w_se, ms[k]->a2_w,
             ms[k]->hump, ms[k]->hump_se, ms[k]->t_hump, o->num.grid ? o->num.grid : (o->dim == 3 ? KS_SOLVER_GRID_3D : 64),
             o->num.rtol, o->num.particles, o->num.runs, (unsigned long long)o->num.seed);
    snprintf(name, sizeof name, "kovacs_%s.tsv", mods[k]);
    if (k == 2 && o->dsmc_file) { /* stored DSMC: plotted from where it is */
      if (snprintf(files[nf], sizeof files[nf], "%s", o->dsmc_file) >= (int)sizeof files[nf])
        return err(msg, len, KS_EINVAL, "dsmc_file: too long");
    } else {
      if (ks_path_join(files[nf], sizeof files[nf], dir, name)) return err(msg, len, KS_EINVAL, "out = %s: too long", dir);
      rc = write_curves(files[nf], meta, &ms[k]->c, NULL);
      if (rc) return err(msg, len, rc, "%s: cannot write (%s)", files[nf], ks_strerror(rc));
    }
    Tsw[nf] = ms[k]->T_sw;
    tw[nf] = ms[k]->t_w;
    which[nf] = k;
    nf++;
  }
  char png[1200];
  if (ks_path_join(png, sizeof png, dir, "kovacs.png")) return err(msg, len, KS_EINVAL, "out = %s: too long", dir);
  char script[4096];
  const double hmax = fmax(fabs(r->solver.hump), fabs(r->dsmc.hump)) + 3 * r->dsmc.hump_se;
  const double ylo = r->solver.hump < 0 ? -1.6 * hmax : -0.6 * hmax, yhi = r->solver.hump < 0 ? 0.6 * hmax : 1.6 * hmax;
  int off = snprintf(script, sizeof script,
                     "set multiplot layout 1,2 title 'Kovacs protocol: alpha %.3g until T = T_st(alpha2), then alpha2 = %.3g'\n"
                     "set grid\nset xlabel 't - t_w'\n"
                     "set ylabel '(T - T_sw) / T_sw,  T_sw = T_st(alpha2)'\nset key bottom right\n"
                     "set xrange [-0.05:4]\nset yrange [%.6g:%.6g]\nplot 0 w l lc rgb 'gray' notitle",
                     o->alpha1, o->alpha2, ylo, yhi);
  const char *style[3] = {"lines lw 2 lc rgb 'black'", "lines dt 2 lw 1.5 lc rgb '#2ca02c'",
                          "yerrorbars pt 7 ps 0.4 lc rgb '#d62728'"};
  const char *tag[3] = {"solver", "Sonine", "DSMC"};
  for (int j = 0; j < nf; j++) {
    char err_col[64] = "";
    if (which[j] == 2) snprintf(err_col, sizeof err_col, ":($3/%.17g)", Tsw[j]);
    off += snprintf(script + off, sizeof script - off, ", file%d%s u ($1-%.17g):(($2-%.17g)/%.17g)%s w %s t '%s'", j,
                    which[j] == 2 ? " every 4" : "", tw[j], Tsw[j], Tsw[j], err_col, style[which[j]], tag[which[j]]);
  }
  off += snprintf(script + off, sizeof script - off,
                  "\nset ylabel 'a_2(t)'\nset xlabel 't'\nset xrange [0:4]\nset yrange [*:*]\nset key top right\nplot ");
  for (int j = 0; j < nf; j++)
    off += snprintf(script + off, sizeof script - off, "%sfile%d%s u 1:4%s w %s t '%s'", j ? ", " : "", j,
                    which[j] == 2 ? " every 4" : "", which[j] == 2 ? ":5" : "", style[which[j]], tag[which[j]]);
  snprintf(script + off, sizeof script - off, "\nunset multiplot\n");
  const char *fl[3] = {files[0], files[1], files[2]};
  rc = ks_plot_png(png, 1200, 480, script, nf, fl);
  if (rc && rc != KS_EUNSUPPORTED) return err(msg, len, rc, "%s: gnuplot failed", png);
  return KS_OK;
}
