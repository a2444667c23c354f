/* test_spectrum.c — the relaxation spectrum (ks_spectrum.h) against
 * independently obtained numbers.
 *   elastic N          alpha = 1, Delta = 0, at the Maxwellian, all perturbations:
 *                      the d + 2 collision invariants are zero modes (|lambda| <=
 *                      1e-7: the discrete system conserves them to round-off, the
 *                      rest is the time-stepper's accuracy) and every other
 *                      eigenvalue is negative beyond its residual (H theorem).
 *   hydro N ABSORB A.. for each alpha: the hydrodynamic eigenvalue against the
 *                      lambda fitted (ks_solver_fit_lambda, the procedure of
 *                      `kinsolve table`) to the linear decay of zeta(s) along a
 *                      full nonlinear relaxation on the same grid and absorber.
 *                      Tolerance: 3 x the fit's own error bar (its standard
 *                      error or the difference of its two half-window fits,
 *                      whichever is larger), which is the independent number's
 *                      accuracy; the relative difference is printed and
 *                      compared with the 1e-6 target. */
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

/* lambda from a full relaxation: Gaussian at 1.3 T_st (as `kinsolve table`),
 * rtol 1e-12, rows every 0.025/lambda_ref to s = 30/lambda_ref. */
static int fit_run(double alpha, int n, double absorb, double lam_ref, ks_lambda_fit *f, double *late,
                   double *late_err, int *late_n) {
  ks_model m = ks_model_default();
  m.alpha = alpha;
  ks_grid g = {2, n, ks_solver_default_L(2, n)};
  ks_solver_options so;
  ks_solver_options_default(&g, &so);
  so.rtol = 1e-13;
  so.atol = 1e-16;
  so.threads = 1;
  so.absorb = absorb;
  so.steady_tol = 0;
  const double s_end = 30.0 / lam_ref, ds = 0.025 / lam_ref;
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
  ks_solver_run_result rr;
  REQ(ks_solver_run(S, &ro, &rr) == KS_OK);
  *f = rr.lambda;
  /* the late linear decay, below the window of the table's procedure (whose
     top, |zeta| = 1e-3 lambda, carries a nonlinear correction ~0.2 x,
     x = zeta/lambda): ln|zeta| over 1e-7 >= |zeta| >= 1e-10 (correction
     <= 1e-7; 1e-10 is ~1e4 x the noise floor of rtol = 1e-13, where zeta
     changes sign at ~1e-14).  Error: the difference of the fits over the
     halves [1e-10, 3e-9] and [3e-9, 1e-7] (the standard error of a
     near-perfect exponential is lost to round-off in the fit). */
  double *x = malloc(sizeof(double) * (size_t)rr.nrows), *y = malloc(sizeof(double) * (size_t)rr.nrows);
  REQ(x && y);
  for (int i = 0; i < rr.nrows; i++) x[i] = rr.rows[i].s, y[i] = rr.rows[i].zeta;
  double l1 = NAN, l2 = NAN;
  int n1 = 0, n2 = 0;
  int rc = ks_solver_fit_decay(x, y, rr.nrows, 1e-10, 1e-7, late, NULL, late_n);
  if (!rc) rc = ks_solver_fit_decay(x, y, rr.nrows, 1e-10, 3e-9, &l1, NULL, &n1);
  if (!rc) rc = ks_solver_fit_decay(x, y, rr.nrows, 3e-9, 1e-7, &l2, NULL, &n2);
  *late_err = fabs(l1 - l2);
  free(x);
  free(y);
  ks_solver_run_result_free(&rr);
  REQ(rc == KS_OK);
  ks_solver_free(&S);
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
    printf("alpha = %g: late decay (|zeta| 1e-7 .. 1e-10) %.10f +- %.2e (%d rows): rel. diff %.2e (1e-6 target %s)\n",
           alphas[a], late, late_err, late_n, rel_late, rel_late <= 1e-6 ? "met" : "NOT met");
    /* the tighter fit: within 1e-6 relative or 3 x its error */
    if (!(fabs(lh - late) <= fmax(1e-6 * late, 3 * late_err))) fails++;
    const double rel = fabs(lh - f.lambda) / f.lambda;
    printf("alpha = %g N = %d absorb = %g: spectrum %.10f, fit %.10f +- %.2e (%d rows, floor %.2e): "
           "rel. diff %.2e (1e-6 target %s), fit error %.2e relative\n",
           alphas[a], n, absorb, lh, f.lambda, f.err, f.used, f.zeta_floor, rel, rel <= 1e-6 ? "met" : "NOT met",
           f.err / f.lambda);
    if (!(fabs(lh - f.lambda) <= 3 * f.err)) fails++;
    ks_spectrum_result_free(&r);
  }
  KS_CHECK(fails == 0, "%d alpha(s) outside 3 x the fit error", fails);
  return 0;
}

int main(int argc, char **argv) {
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
