/* test_dsmc_scaling.c — the standard errors scale as 1/sqrt(N R).
 * Ensembles A (N = 200, R = 1000), B (N = 800, R = 1000), C (N = 200,
 * R = 4000) at alpha = 0.8, T0 = 200: se_A/se_B and se_A/se_C must be 2.
 * Tolerance: an se estimated from R near-Gaussian per-trajectory values has
 * relative sampling error 1/sqrt(2(R-1)); the ratio of two independent ones
 * sqrt(1/(2 R_1) + 1/(2 R_2)) = 3.2% (A/B) or 2.5% (A/C); we allow 4 sigma,
 * plus 2% for A/B for the O(1/N) corrections to the 1/N variance law (at
 * t = 0 the exact ratio is sqrt(799/199) = 2.0038).
 * Absolute calibration: K = 40 independent ensembles (N = 200, R = 100,
 * different seeds); the scatter of T, a2 and a3 about their mean, in units
 * of each ensemble's own standard error, must give chi^2/(K-1) in
 * [0.45, 1.75] (about the 0.1% and 99.9% points of chi^2_39/39), i.e. the
 * delta-method errors of the pooled a2, a3 are neither too small nor too big. */
#include "kinsolve/ks_dsmc.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <string.h>

#define NT 5

static int run(long N, long R, uint64_t seed, double *Tse, double *a2se) {
  ks_dsmc_options o = ks_dsmc_options_default();
  o.particles = N;
  o.runs = R;
  o.T0 = 200.0;
  o.tmax = 1.0;
  o.nout = NT - 1;
  o.seed = seed;
  o.threads = 2;
  ks_dsmc *h = NULL;
  if (ks_dsmc_create(&o, &h, NULL, 0) != KS_OK) return 1;
  const ks_dsmc_results *r = NULL;
  int rc = ks_dsmc_run(h, &r, NULL, NULL);
  if (!rc) {
    memcpy(Tse, r->T_se, NT * sizeof *Tse);
    memcpy(a2se, r->a2_se, NT * sizeof *a2se);
  }
  ks_dsmc_free(&h);
  return rc;
}

static void calibration(void) {
  enum { K = 40, NTC = 3 };
  double T[K][NTC], Ts[K][NTC], a[K][NTC], as[K][NTC], b[K][NTC], bs[K][NTC];
  for (int e = 0; e < K; e++) {
    ks_dsmc_options o = ks_dsmc_options_default();
    o.particles = 200;
    o.runs = 100;
    o.T0 = 50.0;
    o.tmax = 1.0;
    o.nout = NTC - 1;
    o.seed = 1000 + e;
    o.threads = 2;
    ks_dsmc *h = NULL;
    const ks_dsmc_results *r = NULL;
    if (ks_dsmc_create(&o, &h, NULL, 0) || ks_dsmc_run(h, &r, NULL, NULL)) {
      KS_CHECK(0, "calibration run %d failed", e);
      ks_dsmc_free(&h);
      return;
    }
    for (int k = 0; k < NTC; k++) {
      T[e][k] = r->T[k];
      Ts[e][k] = r->T_se[k];
      a[e][k] = r->a2[k];
      as[e][k] = r->a2_se[k];
      b[e][k] = r->a3[k];
      bs[e][k] = r->a3_se[k];
    }
    ks_dsmc_free(&h);
  }
  const char *names[3] = {"T", "a2", "a3"};
  for (int q = 0; q < 3; q++)
    for (int k = 0; k < NTC; k++) {
      double m = 0, c2 = 0;
      for (int e = 0; e < K; e++) m += (q == 0 ? T : q == 1 ? a : b)[e][k] / K;
      for (int e = 0; e < K; e++) {
        const double x = (q == 0 ? T : q == 1 ? a : b)[e][k] - m;
        const double sg = (q == 0 ? Ts : q == 1 ? as : bs)[e][k];
        c2 += x * x / (sg * sg);
      }
      c2 /= K - 1;
      char what[96];
      snprintf(what, sizeof what, "calibration chi2/(K-1) of %s at output %d", names[q], k);
      KS_CHECK_CLOSE(what, c2, 1.1, 0.65);
    }
}

int main(void) {
  gsl_set_error_handler_off();
  double TA[NT], TB[NT], TC[NT], aA[NT], aB[NT], aC[NT];
  KS_CHECK(run(200, 1000, 7, TA, aA) == 0, "run A");
  KS_CHECK(run(800, 1000, 8, TB, aB) == 0, "run B");
  KS_CHECK(run(200, 4000, 9, TC, aC) == 0, "run C");
  const double tolAB = 2.0 * (4.0 * sqrt(1.0 / 2000 + 1.0 / 2000) + 0.02);
  const double tolAC = 2.0 * 4.0 * sqrt(1.0 / 2000 + 1.0 / 8000);
  char what[128];
  for (int k = 0; k < NT; k += 2) {
    snprintf(what, sizeof what, "T_se ratio N 200/800, output %d", k);
    KS_CHECK_CLOSE(what, TA[k] / TB[k], 2.0, tolAB);
    snprintf(what, sizeof what, "T_se ratio R 1000/4000, output %d", k);
    KS_CHECK_CLOSE(what, TA[k] / TC[k], 2.0, tolAC);
    snprintf(what, sizeof what, "a2_se ratio N 200/800, output %d", k);
    KS_CHECK_CLOSE(what, aA[k] / aB[k], 2.0, tolAB);
    snprintf(what, sizeof what, "a2_se ratio R 1000/4000, output %d", k);
    KS_CHECK_CLOSE(what, aA[k] / aC[k], 2.0, tolAC);
  }
  calibration();
  KS_TEST_DONE();
}
