/* test_spectrum.c — the relaxation spectrum (ks_spectrum.h) against
 * independently obtained numbers.
 *   elastic N          alpha = 1, Delta = 0, at the Maxwellian, all perturbations:
 *                      the d + 2 collision invariants are zero modes (|lambda| <=
 *                      1e-7: the discrete system conserves them to round-off, the
 *                      rest is the time-stepper's accuracy) and every other
 *                      eigenvalue is negative beyond its residual (H theorem).
 *   hydro N ABSORB A.. for each alpha: the hydrodynamic eigenvalue against the
 *                      lambda fitted to the linear decay of zeta(s) along a full
 *                      nonlinear relaxation on the same grid and absorber (fit_run:
 *                      the late fit with the nonlinear term, and the procedure of
 *                      `kinsolve table`).  Tolerance: the 1e-6 relative
 *                      against the late fit, whose own error must be <= 1e-6/3
 *                      (so that the comparison resolves 1e-6); the table's fit
 *                      within 3 x its stated error. */
#include "ks_test.h"

#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"
#include "kinsolve/ks_spectrum.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* a check whose failure makes the rest meaningless */
#define REQ(cond)                                                                                  \
  do {                                                                                             \
    if (!(cond)) {                                                                                 \
      KS_CHECK(0, "required: %s", #cond);                                                          \
      return 1;                                                                                    \
    }                                                                                              \
  } while (0)

static int spectrum_at(double alpha, int n, double absorb, int sym, int nev, ks_spectrum_result *r) {
  ks_model m = ks_model_default();
  m.alpha = alpha;
  ks_grid g = {2, n, ks_solver_default_L(2, n)};
  ks_solver_options so;
  ks_solver_options_default(&g, &so);
  so.method = KS_SOLVER_BDF;
  so.rtol = 1e-10;
  so.atol = 1e-13;
  so.threads = 1;
  so.absorb = absorb;
  so.collision.symmetry = sym;
  ks_solver *S = NULL;
  double *phi = NULL, D = 0;
  char msg[KS_MSG_MAX];
  int rc = ks_spectrum_steady(&m, &g, &so, NULL, &S, &phi, &D, msg, sizeof msg);
  if (rc) {
    fprintf(stderr, "steady: %s\n", msg);
    return rc;
  }
  ks_spectrum_options o;
  ks_spectrum_options_default(&o);
  o.nev = nev;
  o.symmetry = sym == KS_SYM_AUTO ? KS_SYM_FULL : sym;
  o.absorb_rate = absorb;
  rc = ks_spectrum_compute(S, phi, D, !(alpha < 1), &o, r, msg, sizeof msg);
  if (rc) fprintf(stderr, "spectrum: %s\n", msg);
  free(phi);
  ks_solver_free(&S);
  return rc;
}

static void print(const ks_spectrum_result *r) {
  for (int j = 0; j < r->nmodes; j++)
    printf("  %2d %+.12f %+.2ei res %.2e overlap %.2e Tw %.3f %s\n", j, r->modes[j].re, r->modes[j].im,
           r->modes[j].residual, r->modes[j].overlap, r->modes[j].temperature_weight,
           ks_mode_kind_name(r->modes[j].kind));
}

static int test_elastic(int n) {
  ks_spectrum_result r;
  REQ(spectrum_at(1.0, n, KS_SPECTRUM_ABSORB, KS_SYM_NONE, 4, &r) == KS_OK);
  print(&r);
  printf("zeta at the Maxwellian (energy error of the truncated operator): %.3g\n", r.zeta_st);
  int nzero = 0;
  for (int j = 0; j < r.nmodes; j++) {
    const ks_spectrum_mode *m = &r.modes[j];
    /* residual of an eigenpair of the time-stepper: CVODE rtol 1e-10 */
    KS_CHECK(m->residual < 1e-6, "mode %d residual %.3g", j, m->residual);
    if (m->kind == KS_MODE_CONSERVED) {
      nzero++;
      /* 0 up to the truncated operator's energy error zeta_st at the
         Maxwellian, measured independently from the right-hand side (the
         momentum modes move to zeta_st/2, the energy mode to zeta_st) */
      KS_CHECK(hypot(m->re, m->im) <= fabs(r.zeta_st) + 1e-8, "zero mode %d: |lambda| = %.3g, zeta_st %.3g", j,
               hypot(m->re, m->im), r.zeta_st);
    } else
      KS_CHECK(m->re + m->residual < 0, "mode %d: re %.3g + residual %.3g >= 0", j, m->re, m->residual); /* strictly negative beyond its error */
  }
  KS_CHECK(nzero == 4, "zero modes: %d, want 4", nzero); /* mass, two momenta, energy */
  KS_CHECK(r.hydro == -1, "elastic: no hydrodynamic mode expected (got %d)", r.hydro);
  ks_spectrum_result_free(&r);
  return 0;
}

/* Least squares of ln|zeta| = c0 - lambda s + sum_{k=1..order} b_k zeta^k
 * over the rows with zlo <= |zeta| <= zhi (the sign of the branch): the
 * linear decay rate with the nonlinear corrections of the slow manifold
 * removed (near the fixed point zeta = A x (1 + beta x + ...), x = e^{-lambda
 * s}, so ln|zeta| - ln A + lambda s is a power series in zeta).  Columns
 * centred and scaled; normal equations (at most 4 x 4).  *se: standard error
 * of lambda from the residuals. */
static int fit_nl(const ks_solver_state *rows, int n, double zlo, double zhi, int order, double *lam,
                  double *se, int *used) {
  const int k = 2 + order;
  double sgn = 0, s0 = 0, s1 = 0;
  int m = 0;
  for (int i = 0; i < n; i++)
    if (fabs(rows[i].zeta) >= zlo && fabs(rows[i].zeta) <= zhi) {
      if (!sgn) sgn = rows[i].zeta > 0 ? 1 : -1;
      if (rows[i].zeta * sgn <= 0) continue;
      if (!m) s0 = rows[i].s;
      s1 = rows[i].s;
      m++;
    }
  *used = m;
  if (m < 3 * k) return 1;
  const double sc = 0.5 * (s0 + s1), sw = 0.5 * (s1 - s0) + 1e-300;
  double A[4][5] = {{0}};
  for (int i = 0; i < n; i++) {
    const double z = rows[i].zeta;
    if (!(fabs(z) >= zlo && fabs(z) <= zhi && z * sgn > 0)) continue;
    double x[4] = {1, (rows[i].s - sc) / sw, 0, 0}, y = log(fabs(z));
    for (int p = 1; p <= order; p++) x[1 + p] = pow(z / zhi, p);
    for (int a = 0; a < k; a++) {
      for (int b = 0; b < k; b++) A[a][b] += x[a] * x[b];
      A[a][k] += x[a] * y;
    }
  }
  double M[4][5];
  memcpy(M, A, sizeof M);
  for (int c = 0; c < k; c++) { /* Gauss-Jordan, partial pivoting */
    int p = c;
    for (int q = c + 1; q < k; q++)
      if (fabs(M[q][c]) > fabs(M[p][c])) p = q;
    for (int j = 0; j <= k; j++) {
      double t = M[c][j];
      M[c][j] = M[p][j];
      M[p][j] = t;
    }
    if (!(fabs(M[c][c]) > 0)) return 1;
    for (int q = 0; q < k; q++)
      if (q != c) {
        double f = M[q][c] / M[c][c];
        for (int j = c; j <= k; j++) M[q][j] -= f * M[c][j];
      }
  }
  double b[4];
  for (int a = 0; a < k; a++) b[a] = M[a][k] / M[a][a];
  /* residual variance and the (1,1) element of the inverse normal matrix */
  double rss = 0;
  for (int i = 0; i < n; i++) {
    const double z = rows[i].zeta;
    if (!(fabs(z) >= zlo && fabs(z) <= zhi && z * sgn > 0)) continue;
    double x[4] = {1, (rows[i].s - sc) / sw, 0, 0}, r = log(fabs(z));
    for (int p = 1; p <= order; p++) x[1 + p] = pow(z / zhi, p);
    for (int a = 0; a < k; a++) r -= b[a] * x[a];
    rss += r * r;
  }
  double e[4][5] = {{0}}; /* solve A u = e_1 for the variance of the slope */
  memcpy(e, A, sizeof e);
  for (int a = 0; a < k; a++) e[a][k] = a == 1;
  for (int c = 0; c < k; c++) {
    int p = c;
    for (int q = c + 1; q < k; q++)
      if (fabs(e[q][c]) > fabs(e[p][c])) p = q;
    for (int j = 0; j <= k; j++) {
      double t = e[c][j];
      e[c][j] = e[p][j];
      e[p][j] = t;
    }
    for (int q = 0; q < k; q++)
      if (q != c) {
        double f = e[q][c] / e[c][c];
        for (int j = c; j <= k; j++) e[q][j] -= f * e[c][j];
      }
  }
  *lam = -b[1] / sw;
  *se = sqrt(rss / (m - k) * (e[1][k] / e[1][1])) / sw;
  return 0;
}

/* The relaxation behind the fits: Gaussian at 1.3 T_st, rows every
 * 0.01/lambda_ref to s = 30/lambda_ref, CVODE rtol (atol 1e-3 rtol). */
static int relax(double alpha, int n, double absorb, double lam_ref, double rtol, ks_solver_run_result *rr) {
  ks_model m = ks_model_default();
  m.alpha = alpha;
  ks_grid g = {2, n, ks_solver_default_L(2, n)};
  ks_solver_options so;
  ks_solver_options_default(&g, &so);
  so.rtol = rtol;
  so.atol = 1e-3 * rtol;
  so.threads = 1;
  so.absorb = absorb;
  so.steady_tol = 0;
  const double s_end = 30.0 / lam_ref, ds = 0.01 / lam_ref;
  so.s_max = s_end + 2 * ds;
  ks_sonine *son = NULL;
  ks_sonine_steady sst;
  REQ(ks_sonine_create(&m, &son) == KS_OK && ks_sonine_steady_state(son, &sst) == KS_OK);
  ks_sonine_free(&son);
  ks_solver *S = NULL;
  ks_init gauss = {.kind = KS_INIT_GAUSS, .temp = {1, 1, 1}};
  REQ(ks_solver_create(&g, &m, &so, &S) == KS_OK);
  REQ(ks_solver_init(S, &gauss, 1.3 * sst.T_st) == KS_OK);
  ks_solver_run_options ro;
  ks_solver_run_options_default(&ro);
  ro.ds = ds;
  ro.s_end = s_end;
  ro.tail_warn = 0;
  ro.lambda_ref = lam_ref;
  int rc = ks_solver_run(S, &ro, rr);
  ks_solver_free(&S);
  REQ(rc == KS_OK);
  return 0;
}

/* lambda from a full relaxation: Gaussian at 1.3 T_st (as `kinsolve table`),
 * rows every 0.01/lambda_ref to s = 30/lambda_ref, CVODE rtol 1e-14 (the
 * tightest the solver takes).  Two fits of the same rows:
 *   f    ks_solver_fit_lambda, the procedure of `kinsolve table`;
 *   late ln|zeta| = c - lambda s + b zeta over 1e-7 <= |zeta| <= 1e-5 (fit_nl).
 * Why that window (measured, docs/spectrum.md, `decades` below): above 1e-5
 * the zeta^2 term and the next kinetic mode grow; below 1e-8 the slope
 * scatters by up to 1e-6 per decade (the integrator's error is relative to
 * |y|, not to the small deviation, and zeta has a round-off floor of ~2e-14
 * absolute).  rtol 1e-14 is margin: the window gives the same lambda to
 * 4e-9 at rtol 1e-12.  The b zeta term
 * removes the nonlinear correction (relative slope shift ~1.45e2 zeta at
 * alpha = 0.99, 1.5e-3 at the top).  late_err = max(standard error, |late -
 * same window with b2 zeta^2|, |late - window 3e-7 .. 3e-5|): noise, model
 * and the top of the window. */
static int fit_run(double alpha, int n, double absorb, double lam_ref, ks_lambda_fit *f, double *late,
                   double *late_err, int *late_n) {
  ks_solver_run_result rr;
  REQ(relax(alpha, n, absorb, lam_ref, 1e-14, &rr) == 0);
  *f = rr.lambda;
  double l2 = NAN, l3 = NAN, se = NAN, e2, e3;
  int n2, n3;
  int bad = fit_nl(rr.rows, rr.nrows, 1e-7, 1e-5, 1, late, &se, late_n);
  bad = bad || fit_nl(rr.rows, rr.nrows, 1e-7, 1e-5, 2, &l2, &e2, &n2);
  bad = bad || fit_nl(rr.rows, rr.nrows, 3e-7, 3e-5, 1, &l3, &e3, &n3);
  *late_err = fmax(se, fmax(fabs(*late - l2), fabs(*late - l3)));
  printf("  late fit: window 1e-7..1e-5 %.12f (se %.1e), with zeta^2 %.12f, window 3e-7..3e-5 %.12f\n", *late, se,
         l2, l3);
  ks_solver_run_result_free(&rr);
  REQ(!bad);
  return isfinite(f->lambda) ? 0 : 1;
}

static int test_hydro(int n, double absorb, int na, const double *alphas) {
  int fails = 0;
  for (int a = 0; a < na; a++) {
    ks_model m = ks_model_default();
    m.alpha = alphas[a];
    ks_sonine *son = NULL;
    ks_sonine_steady sst;
    REQ(ks_sonine_create(&m, &son) == KS_OK && ks_sonine_steady_state(son, &sst) == KS_OK);
    ks_sonine_free(&son);
    ks_spectrum_result r;
    REQ(spectrum_at(alphas[a], n, absorb, KS_SYM_AUTO, 6, &r) == KS_OK);
    print(&r);
    REQ(r.hydro >= 0);
    const double lh = -r.modes[r.hydro].re;
    ks_lambda_fit f;
    double late = NAN, late_err = NAN;
    int late_n = 0;
    REQ(fit_run(alphas[a], n, absorb, sst.lambda, &f, &late, &late_err, &late_n) == 0);
    const double rel_late = fabs(lh - late) / late;
    printf("alpha = %g N = %d absorb = %g: spectrum %.10f, late decay %.10f +- %.2e (%d rows): rel. diff %.2e, "
           "fit error %.2e relative\n",
           alphas[a], n, absorb, lh, late, late_err, late_n, rel_late, late_err / late);
    /* the target, 1e-6 relative; it is meaningful only if the fit
       resolves it, so its own error must be below a third of it */
    KS_CHECK(rel_late <= 1e-6, "alpha = %g: spectrum %.10f against the late decay %.10f: rel. diff %.2e > 1e-6",
             alphas[a], lh, late, rel_late);
    KS_CHECK(late_err <= 1e-6 * late / 3, "alpha = %g: the late fit's error %.2e relative does not resolve 1e-6",
             alphas[a], late_err / late);
    const double rel = fabs(lh - f.lambda) / f.lambda;
    printf("alpha = %g: table fit %.10f +- %.2e (%d rows, floor %.2e): rel. diff %.2e, fit error %.2e relative\n",
           alphas[a], f.lambda, f.err, f.used, f.zeta_floor, rel, f.err / f.lambda);
    /* the table's procedure (window top 1e-3 lambda, no nonlinear term) is
       coarser: within 3 x its own stated error */
    if (!(fabs(lh - f.lambda) <= 3 * f.err)) fails++;
    ks_spectrum_result_free(&r);
  }
  KS_CHECK(fails == 0, "%d alpha(s) outside 3 x the table fit's error", fails);
  return 0;
}

/* Diagnostic (docs/spectrum.md, not a registered test): the slope of
 * ln|zeta| decade by decade along one relaxation at CVODE rtol, plain and
 * with the nonlinear term, against the hydrodynamic eigenvalue. */
static int decades(int n, double absorb, double alpha, double rtol) {
  ks_model m = ks_model_default();
  m.alpha = alpha;
  ks_sonine *son = NULL;
  ks_sonine_steady sst;
  REQ(ks_sonine_create(&m, &son) == KS_OK && ks_sonine_steady_state(son, &sst) == KS_OK);
  ks_sonine_free(&son);
  ks_spectrum_result r;
  REQ(spectrum_at(alpha, n, absorb, KS_SYM_AUTO, 2, &r) == KS_OK && r.hydro >= 0);
  const double lh = -r.modes[r.hydro].re;
  ks_spectrum_result_free(&r);
  ks_solver_run_result rr;
  REQ(relax(alpha, n, absorb, sst.lambda, rtol, &rr) == 0);
  printf("alpha = %g N = %d absorb = %g rtol = %g: spectrum %.12f\n", alpha, n, absorb, rtol, lh);
  printf("  |zeta| window        rows  plain fit / spectrum - 1   with b zeta / spectrum - 1\n");
  for (double top = 1e-3; top > 1e-12; top /= 10) {
    double l0 = NAN, l1 = NAN, e;
    int k0 = 0, k1 = 0;
    if (fit_nl(rr.rows, rr.nrows, top / 10, top, 0, &l0, &e, &k0) ||
        fit_nl(rr.rows, rr.nrows, top / 10, top, 1, &l1, &e, &k1))
      continue;
    printf("  %.0e .. %.0e  %5d  %+.2e                 %+.2e\n", top / 10, top, k0, l0 / lh - 1, l1 / lh - 1);
  }
  double lw = NAN, ew = NAN;
  int kw = 0;
  if (!fit_nl(rr.rows, rr.nrows, 1e-7, 1e-5, 1, &lw, &ew, &kw))
    printf("  1e-07 .. 1e-05 (the test's window)  %5d  with b zeta: %+.2e\n", kw, lw / lh - 1);
  ks_solver_run_result_free(&rr);
  return 0;
}

int main(int argc, char **argv) {
  if (argc >= 6 && !strcmp(argv[1], "decades")) return decades(atoi(argv[2]), atof(argv[3]), atof(argv[4]), atof(argv[5]));
  if (argc >= 3 && !strcmp(argv[1], "elastic")) {
    test_elastic(atoi(argv[2]));
    KS_TEST_DONE();
  }
  if (argc >= 5 && !strcmp(argv[1], "hydro")) {
    double al[16];
    int na = 0;
    for (int i = 4; i < argc && na < 16; i++) al[na++] = atof(argv[i]);
    test_hydro(atoi(argv[2]), atof(argv[3]), na, al);
    KS_TEST_DONE();
  }
  fprintf(stderr, "usage: test_spectrum elastic N | hydro N ABSORB ALPHA...\n");
  return 2;
}
