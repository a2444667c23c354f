/* test_dsmc_scaling.c — the standard errors scale as 1/sqrt(N R).
 * Ensembles A (N = 100, R = 1000), B (N = 400, R = 1000), C (N = 100,
 * R = 4000) at alpha = 0.8, T0 = 200: se_A/se_B and se_A/se_C must be 2.
 * Tolerance: an se estimated from R near-Gaussian per-trajectory values has
 * relative sampling error 1/sqrt(2(R-1)); the ratio of two independent ones
 * sqrt(1/(2 R_1) + 1/(2 R_2)) = 3.2% (A/B) or 2.5% (A/C); we allow 4 sigma,
 * plus 2% for A/B for the O(1/N) corrections to the 1/N variance law (at
 * t = 0 the exact ratio is sqrt(399/99) = 2.0075). */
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

int main(void) {
  gsl_set_error_handler_off();
  double TA[NT], TB[NT], TC[NT], aA[NT], aB[NT], aC[NT];
  KS_CHECK(run(100, 1000, 7, TA, aA) == 0, "run A");
  KS_CHECK(run(400, 1000, 8, TB, aB) == 0, "run B");
  KS_CHECK(run(100, 4000, 9, TC, aC) == 0, "run C");
  const double tolAB = 2.0 * (4.0 * sqrt(1.0 / 2000 + 1.0 / 2000) + 0.02);
  const double tolAC = 2.0 * 4.0 * sqrt(1.0 / 2000 + 1.0 / 8000);
  char what[128];
  for (int k = 0; k < NT; k += 2) {
    snprintf(what, sizeof what, "T_se ratio N 100/400, output %d", k);
    KS_CHECK_CLOSE(what, TA[k] / TB[k], 2.0, tolAB);
    snprintf(what, sizeof what, "T_se ratio R 1000/4000, output %d", k);
    KS_CHECK_CLOSE(what, TA[k] / TC[k], 2.0, tolAC);
    snprintf(what, sizeof what, "a2_se ratio N 100/400, output %d", k);
    KS_CHECK_CLOSE(what, aA[k] / aB[k], 2.0, tolAB);
    snprintf(what, sizeof what, "a2_se ratio R 1000/4000, output %d", k);
    KS_CHECK_CLOSE(what, aA[k] / aC[k], 2.0, tolAC);
  }
  KS_TEST_DONE();
}
