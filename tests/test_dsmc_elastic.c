/* test_dsmc_elastic.c — elastic check of the DSMC (alpha = 1, Delta = 0)
 * from a Gaussian, d = 2 and 3:
 *  - every trajectory conserves its energy, so the ensemble T(t) equals T(0)
 *    to round-off, and T(0) = T0 within 3 standard errors;
 *  - the Gaussian (momentum removed, rescaled by sqrt(N/(N-1))) is exactly
 *    invariant, so the pooled a2 is 0 within 3 standard errors at every
 *    output time (the criterion; 22 checks, so a false alarm has
 *    probability ~6% for a fresh seed) and a3 within 3.5 (Bonferroni: ~1%
 *    over its 22 checks);
 *  - collision rate and time unit: for this state the velocities are jointly
 *    Gaussian, <|g_12|> = sqrt(N/(N-1)) sqrt(2T) sqrt(2) G((d+1)/2)/G(d/2) and
 *    <sqrt(2 T_r)> = sqrt(2T) sqrt(2/k) G((k+1)/2)/G(k/2), k = (N-1) d, so
 *    coll(t)/s(t) = g_e beta_d <|g_12|>/<sqrt(2 T_r)> exactly (beta_2 = 2,
 *    beta_3 = pi); checked within 3 combined standard errors, with g_e != 1;
 *  - the same with rescale_T0 (every trajectory on the energy sphere, a
 *    state also invariant): |g_12|/sqrt(2) is the norm of a d-dimensional
 *    projection of a uniform point on the sphere of radius sqrt(T0 N d) in
 *    M = (N-1) d dimensions, so exactly
 *    coll/s = g_e beta_d sqrt(N d) G((d+1)/2) G(M/2) / (G(d/2) G((M+1)/2));
 *    here s has no spread, so the tolerance is 3 se of the collision count
 *    alone (about 0.25%: it resolves the (N-1) in the pair rate);
 *  - the |c| histogram at tmax follows the Maxwellian bin probabilities
 *    P(d/2, c_hi^2) - P(d/2, c_lo^2): chi^2 per bin (Poisson variances, bins
 *    with >= 20 expected counts) below 1.9, about the 99.9% point for ~40 bins. */
#include "kinsolve/ks_dsmc.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_sf_gamma.h>
#include <math.h>

static void run(int d, double ge) {
  ks_dsmc_options o = ks_dsmc_options_default();
  o.model.dim = d;
  o.model.alpha = 1.0;
  o.model.ge = ge;
  o.delta = 0.0;
  o.particles = 200;
  o.runs = 1000;
  o.T0 = 5.0;
  o.tmax = 2.0;
  o.nout = 10;
  o.seed = 20260;
  o.threads = 2;
  o.hist_bins = 50;
  o.hist_cmax = 4.0;
  ks_dsmc *h = NULL;
  char msg[256] = "";
  int rc = ks_dsmc_create(&o, &h, msg, sizeof msg);
  KS_CHECK(rc == KS_OK, "create: %s", msg);
  if (rc) return;
  const ks_dsmc_results *r = NULL;
  rc = ks_dsmc_run(h, &r, NULL, NULL);
  KS_CHECK(rc == KS_OK, "run failed: %d", rc);
  if (rc) {
    ks_dsmc_free(&h);
    return;
  }
  printf("d=%d ge=%g: %.0f collisions\n", d, ge, r->collisions);
  KS_CHECK_CLOSE("T(0) - T0 (3 se)", r->T[0], o.T0, 3 * r->T_se[0]);
  double worst_T = 0.0;
  int bad_a2 = 0, bad_a3 = 0;
  for (int k = 0; k < r->nt; k++) {
    worst_T = fmax(worst_T, fabs(r->T[k] - r->T[0]) / r->T[0]);
    if (!(fabs(r->a2[k]) <= 3 * r->a2_se[k]) || !(r->a2_se[k] > 0)) bad_a2++;
    if (!(fabs(r->a3[k]) <= 3.5 * r->a3_se[k]) || !(r->a3_se[k] > 0)) bad_a3++;
    printf("  t=%.2f T=%.10f a2=% .5f +- %.5f a3=% .5f +- %.5f\n", r->t[k], r->T[k], r->a2[k],
           r->a2_se[k], r->a3[k], r->a3_se[k]);
  }
  KS_CHECK_CLOSE("max |T(t)/T(0) - 1| (energy conservation)", worst_T, 0.0, 1e-12);
  KS_CHECK(bad_a2 == 0, "a2 outside 3 se at %d output times", bad_a2);
  KS_CHECK(bad_a3 == 0, "a3 outside 3.5 se at %d output times", bad_a3);
  const double N = (double)o.particles, kk = (N - 1) * d;
  const double beta = d == 2 ? 2.0 : M_PI;
  const double g_mean = sqrt(N / (N - 1)) * sqrt(2.0) * exp(lgamma(0.5 * (d + 1)) - lgamma(0.5 * d));
  const double v_mean = sqrt(2.0 / kk) * exp(lgamma(0.5 * (kk + 1)) - lgamma(0.5 * kk));
  const double K = ge * beta * g_mean / v_mean;
  const int e = r->nt - 1;
  KS_CHECK_CLOSE("coll/s at tmax vs g_e beta <|g|>/<v0> (3 se)", r->coll[e] / r->s[e], K,
                 3 * (r->coll_se[e] + K * r->s_se[e]) / r->s[e]);
  const double w = o.hist_cmax / o.hist_bins, norm = N * o.runs * w;
  double chi2 = 0;
  int nbin = 0;
  for (int b = 0; b < o.hist_bins; b++) {
    const double lo = b * w, hi = lo + w;
    const double pe = gsl_sf_gamma_inc_P(0.5 * d, hi * hi) - gsl_sf_gamma_inc_P(0.5 * d, lo * lo);
    const double expect = pe * N * o.runs, got = r->hist[(size_t)e * o.hist_bins + b] * norm;
    if (expect < 20) continue;
    chi2 += (got - expect) * (got - expect) / expect;
    nbin++;
  }
  printf("  histogram at tmax: chi2/bins = %.3f over %d bins\n", chi2 / nbin, nbin);
  KS_CHECK(nbin >= 30 && chi2 / nbin < 1.9, "histogram vs Maxwellian: chi2/bins = %g (%d bins)",
           chi2 / nbin, nbin);
  ks_dsmc_free(&h);
  KS_CHECK(h == NULL, "free must reset the handle");
}

static void rate_sphere(int d, double ge) {
  ks_dsmc_options o = ks_dsmc_options_default();
  o.model.dim = d;
  o.model.alpha = 1.0;
  o.model.ge = ge;
  o.delta = 0.0;
  o.particles = 200;
  o.runs = 1000;
  o.T0 = 5.0;
  o.tmax = 2.0;
  o.nout = 2;
  o.seed = 4242;
  o.threads = 2;
  o.rescale_T0 = 1;
  ks_dsmc *h = NULL;
  const ks_dsmc_results *r = NULL;
  if (ks_dsmc_create(&o, &h, NULL, 0) || ks_dsmc_run(h, &r, NULL, NULL)) {
    KS_CHECK(0, "rescaled run failed");
    ks_dsmc_free(&h);
    return;
  }
  const double N = (double)o.particles, M = (N - 1) * d, beta = d == 2 ? 2.0 : M_PI;
  const double K = ge * beta * sqrt(N * d) *
                   exp(lgamma(0.5 * (d + 1)) + lgamma(0.5 * M) - lgamma(0.5 * d) - lgamma(0.5 * (M + 1)));
  const int e = r->nt - 1;
  char what[96];
  snprintf(what, sizeof what, "d=%d ge=%g sphere: coll/s vs exact (3 se)", d, ge);
  KS_CHECK_CLOSE(what, r->coll[e] / r->s[e], K, 3 * r->coll_se[e] / r->s[e]);
  KS_CHECK(r->s_se[e] < 1e-9 * r->s[e], "s should have no spread, s_se = %g", r->s_se[e]);
  printf("  (with pair rate g_e/N instead of g_e/(N-1) it would be %.6f)\n", K * (N - 1) / N);
  ks_dsmc_free(&h);
}

int main(void) {
  gsl_set_error_handler_off();
  run(2, 1.0);
  run(3, 1.7);
  rate_sphere(2, 1.0);
  rate_sphere(3, 0.6);
  KS_TEST_DONE();
}
