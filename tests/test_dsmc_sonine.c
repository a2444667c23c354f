/* test_dsmc_sonine.c — DSMC T(t) versus the paper's first Sonine theory
 * (ks_sonine_temperature: (2.11) with zeta* of (3.14) and a2(t) from (3.17)
 * started at a2(0) = 0, the Gaussian initial state), alpha = 0.8, d = 2,
 * T0 = 200 and T0 = 10, t in [0, 4] (paper Figs. 2-3).
 *
 * Tolerance: |T_dsmc - T_sonine| <= 3 T_se + eps T_sonine at every output
 * time, eps = 0.5% the model-error allowance of the first Sonine theory.
 * Measured with the paper's ensemble (N = 1000, R = 5000, seeds 1 and 2):
 * max |T_dsmc/T_sonine - 1| = 0.41% for both T0, reached in the steady state
 * (DSMC T_st 21.25 vs Sonine 21.16); the DSMC standard error there is 0.014%
 * of T; runs with N = 250 and N = 4000 give 0.27% and 0.43%, an O(1/N)
 * finite-N shift, so the N -> infinity model error is about 0.44%.  The
 * same for s(t) (which depends on sqrt(T), so its deviation is smaller).
 * Discrimination: the Fig. 3 comparison with a2 = 0 in (3.14) must fail:
 * at t >= 2 the DSMC lies more than 1.5% (measured: 2.5-2.7%) above it. */
#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_sonine.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>

#define EPS_MODEL 0.005

static void run(double T0, uint64_t seed) {
  ks_dsmc_options o = ks_dsmc_options_default();
  o.model.alpha = 0.8;
  o.T0 = T0;
  o.particles = 1000;
  o.runs = 400;
  o.tmax = 4.0;
  o.nout = 20;
  o.seed = seed;
  o.threads = 2;
  ks_dsmc *h = NULL;
  ks_sonine *so = NULL;
  KS_CHECK(ks_dsmc_create(&o, &h, NULL, 0) == KS_OK, "dsmc create");
  KS_CHECK(ks_sonine_create(&o.model, &so) == KS_OK, "sonine create");
  const ks_dsmc_results *r = NULL;
  if (!h || !so || ks_dsmc_run(h, &r, NULL, NULL) != KS_OK) {
    KS_CHECK(0, "run failed");
    ks_dsmc_free(&h);
    ks_sonine_free(&so);
    return;
  }
  double Tk[64], sk[64], Tz[64];
  KS_CHECK(ks_sonine_temperature(so, T0, KS_SONINE_A2_KINETIC, 0.0, r->t, r->nt, Tk, sk, NULL) ==
               KS_OK, "sonine T(t)");
  KS_CHECK(ks_sonine_temperature(so, T0, KS_SONINE_A2_ZERO, 0.0, r->t, r->nt, Tz, NULL, NULL) ==
               KS_OK, "sonine T(t), a2 = 0");
  int badT = 0, bads = 0, badz = 0;
  double worst = 0.0, zmin = 1.0;
  for (int k = 0; k < r->nt; k++) {
    const double dT = fabs(r->T[k] - Tk[k]), tolT = 3 * r->T_se[k] + EPS_MODEL * Tk[k];
    const double ds = fabs(r->s[k] - sk[k]), tols = 3 * r->s_se[k] + EPS_MODEL * sk[k];
    worst = fmax(worst, dT / Tk[k]);
    if (!(dT <= tolT)) badT++;
    if (!(ds <= tols)) bads++;
    if (r->t[k] >= 2.0) {
      const double z = r->T[k] / Tz[k] - 1.0;
      zmin = fmin(zmin, z);
      if (!(z - 3 * r->T_se[k] / Tz[k] > 0.015)) badz++;
    }
    printf("  t=%.2f T=%10.5f +- %.5f sonine %10.5f (rel %+.5f)  a2=0: %10.5f  s=%.4f sonine %.4f\n",
           r->t[k], r->T[k], r->T_se[k], Tk[k], r->T[k] / Tk[k] - 1, Tz[k], r->s[k], sk[k]);
  }
  printf("T0=%g: max |T/T_sonine - 1| = %.5f (allowance %.3f + 3 se); min T/T_a2=0 - 1 (t>=2) = %.5f\n",
         T0, worst, EPS_MODEL, zmin);
  KS_CHECK(badT == 0, "T0=%g: T outside 3 se + %.1f%% at %d times", T0, 100 * EPS_MODEL, badT);
  KS_CHECK(bads == 0, "T0=%g: s outside 3 se + %.1f%% at %d times", T0, 100 * EPS_MODEL, bads);
  KS_CHECK(badz == 0, "T0=%g: DSMC not distinguishable from the a2 = 0 theory at %d times", T0, badz);
  ks_dsmc_free(&h);
  ks_sonine_free(&so);
}

int main(void) {
  gsl_set_error_handler_off();
  run(200.0, 11);
  run(10.0, 12);
  KS_TEST_DONE();
}
