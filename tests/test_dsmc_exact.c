/* test_dsmc_exact.c — exactness of the continuous-time scheme.
 * (1) Maxwell kernel (rate theta(g.n) g.n/|g| per pair and direction, times
 *     g_e/(N-1)), Delta = 0: each collision changes the energy by
 *     -(1-alpha^2)/4 |g|^2 (ghat.n)^2, and sum_{i<j} |g_ij|^2 = 2 N E, so
 *     dE/dt = -c E exactly for any N, with
 *     c = g_e (1-alpha^2) I3 N / (2 (N-1)),  I3 = int theta(mu) mu^3 dn
 *       = 4/3 (d = 2), pi/2 (d = 3).
 *     <T(t)> = <T(0)> exp(-c t) must hold within 3.5 standard errors at
 *     every output time (Bonferroni: ~1% false alarms over the 24 checks; a
 *     time-step scheme would be biased at large c dt).
 * (1b) Maxwell kernel, alpha = 1, Delta = 0: the total rate N g_e beta_d / 2
 *     is constant, so the collision count is exactly Poisson: collisions
 *     per particle have mean g_e beta_d t and variance 2 g_e beta_d t / N.
 *     Checked at every output time (mean within 3.5 se; the measured se
 *     against the Poisson one within 4/sqrt(2R)).  Segment ends and the
 *     Beta-distributed restart times (speed records still restart segments)
 *     enter directly here.
 * (2) Thinning: multiplying the majorant G by 2.5 changes only the number of
 *     rejected candidates, not the process.  Hard disks, alpha = 0.8, T0 = 2
 *     (strong heating: G is raised mid-segment often): T(t) and a2(t) of the
 *     two runs (independent seeds) agree within 3.5 combined standard errors. */
#include "kinsolve/ks_dsmc.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <string.h>

static int run(const ks_dsmc_options *o, ks_dsmc **h, const ks_dsmc_results **r) {
  if (ks_dsmc_create(o, h, NULL, 0) != KS_OK) return 1;
  return ks_dsmc_run(*h, r, NULL, NULL);
}

static void maxwell(int d) {
  ks_dsmc_options o = ks_dsmc_options_default();
  o.model.dim = d;
  o.model.alpha = 0.5;
  o.model.ge = 1.3;
  o.model.kernel = KS_KERNEL_MAXWELL;
  o.delta = 0.0;
  o.particles = 50;
  o.runs = 2000;
  o.T0 = 3.0;
  o.tmax = 3.0;
  o.nout = 12;
  o.seed = 99;
  o.rescale_T0 = 1; /* T(0) = T0 exactly: only the dynamics fluctuates */
  o.threads = 2;
  ks_dsmc *h = NULL;
  const ks_dsmc_results *r = NULL;
  if (run(&o, &h, &r)) {
    KS_CHECK(0, "maxwell run failed");
    ks_dsmc_free(&h);
    return;
  }
  const double N = (double)o.particles, I3 = d == 2 ? 4.0 / 3.0 : M_PI / 2;
  const double c = o.model.ge * (1 - o.model.alpha * o.model.alpha) * I3 * N / (2 * (N - 1));
  int bad = 0;
  double zmax = 0;
  for (int k = 0; k < r->nt; k++) {
    const double want = r->T[0] * exp(-c * r->t[k]);
    const double z = fabs(r->T[k] - want) / r->T_se[k];
    if (k > 0) zmax = fmax(zmax, z);
    if (k > 0 && !(z <= 3.5)) bad++;
  }
  printf("maxwell d=%d: T(tmax)/T(0) = %.6f, exact %.6f; max |z| = %.2f\n", d,
         r->T[r->nt - 1] / r->T[0], exp(-c * o.tmax), zmax);
  KS_CHECK(bad == 0, "maxwell d=%d: T(t) off the exact exponential by > 3.5 se at %d times", d, bad);
  ks_dsmc_free(&h);
}

static void maxwell_count(int d) {
  ks_dsmc_options o = ks_dsmc_options_default();
  o.model.dim = d;
  o.model.alpha = 1.0;
  o.model.ge = 0.7;
  o.model.kernel = KS_KERNEL_MAXWELL;
  o.delta = 0.0;
  o.particles = 100;
  o.runs = 2000;
  o.T0 = 1.0;
  o.tmax = 2.0;
  o.nout = 8;
  o.seed = 123;
  o.threads = 2;
  ks_dsmc *h = NULL;
  const ks_dsmc_results *r = NULL;
  if (run(&o, &h, &r)) {
    KS_CHECK(0, "maxwell count run failed");
    ks_dsmc_free(&h);
    return;
  }
  const double beta = d == 2 ? 2.0 : M_PI, nu = o.model.ge * beta, N = (double)o.particles;
  int badm = 0, bads = 0;
  double zmax = 0, rmax = 0;
  for (int k = 1; k < r->nt; k++) {
    const double se = sqrt(2 * nu * r->t[k] / N / o.runs);
    const double z = (r->coll[k] - nu * r->t[k]) / r->coll_se[k];
    zmax = fmax(zmax, fabs(z));
    rmax = fmax(rmax, fabs(r->coll_se[k] / se - 1));
    if (!(fabs(z) <= 3.5)) badm++;
    if (!(fabs(r->coll_se[k] / se - 1) <= 4 / sqrt(2.0 * o.runs))) bads++;
  }
  printf("maxwell count d=%d: coll(tmax) %.5f exact %.5f; max |z| %.2f; max |se/se_Poisson - 1| %.3f\n",
         d, r->coll[r->nt - 1], nu * o.tmax, zmax, rmax);
  KS_CHECK(badm == 0, "d=%d: collision counts off g_e beta t at %d times", d, badm);
  KS_CHECK(bads == 0, "d=%d: collision count variance not Poisson at %d times", d, bads);
  ks_dsmc_free(&h);
}

static void thinning(int d) {
  ks_dsmc_options o = ks_dsmc_options_default();
  o.model.dim = d;
  o.particles = 300;
  o.runs = 1500;
  o.T0 = 2.0;
  o.tmax = 2.0;
  o.nout = 8;
  o.threads = 2;
  o.seed = 5;
  ks_dsmc_options o2 = o;
  o2.seed = 6;
  o2.majorant_factor = 2.5;
  ks_dsmc *h1 = NULL, *h2 = NULL;
  const ks_dsmc_results *r1 = NULL, *r2 = NULL;
  if (run(&o, &h1, &r1) || run(&o2, &h2, &r2)) {
    KS_CHECK(0, "thinning runs failed");
  } else {
    int bad = 0;
    double zT = 0, za = 0;
    for (int k = 0; k < r1->nt; k++) {
      const double z1 = fabs(r1->T[k] - r2->T[k]) / hypot(r1->T_se[k], r2->T_se[k]);
      const double z2 = fabs(r1->a2[k] - r2->a2[k]) / hypot(r1->a2_se[k], r2->a2_se[k]);
      zT = fmax(zT, z1);
      za = fmax(za, z2);
      if (!(z1 <= 3.5) || !(z2 <= 3.5)) bad++;
    }
    printf("thinning d=%d: T %g -> %g; acceptance %.3f vs %.3f; max |z| T %.2f a2 %.2f\n", d,
           r1->T[0], r1->T[r1->nt - 1], r1->collisions / r1->candidates,
           r2->collisions / r2->candidates, zT, za);
    KS_CHECK(bad == 0, "thinning d=%d: majorant factor changes the result at %d times", d, bad);
    KS_CHECK(r2->collisions / r2->candidates < 0.5 * r1->collisions / r1->candidates,
             "factor 2.5 should reject more candidates");
  }
  ks_dsmc_free(&h1);
  ks_dsmc_free(&h2);
}

int main(void) {
  gsl_set_error_handler_off();
  for (int d = 2; d <= 3; d++) {
    maxwell(d);
    maxwell_count(d);
    thinning(d);
  }
  KS_TEST_DONE();
}
