/* test_dsmc_collide.c — DSMC collision building blocks: the Delta rule
 * (2.1)-(2.2) conserves momentum to round-off, changes the energy by (2.3),
 * and leaves the pair separating: with n from 1 to 2 (g.n > 0 before; the
 * paper's sigma-hat is -n) the rule gives g' = g - 2[(1+alpha)/2 g.n + Delta] n,
 * so g'.n = -alpha g.n - 2 Delta < 0, i.e. v12'.sigma-hat = alpha |v12.sigma-hat|
 * + 2 Delta > 0, and the tangential part of g is unchanged.
 * The direction sampler must have the density theta(ghat.n) ghat.n / beta_d:
 * <ghat.n> = pi/4, <(ghat.n)^2> = 2/3 (d = 2); 2/3 and 1/2 (d = 3); the
 * tangential components average to zero. */
#include "kinsolve/ks_dsmc.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_rng.h>
#include <math.h>

static void unit_rule(gsl_rng *r, int d) {
  double worst_p = 0, worst_e = 0, worst_sep = 0, worst_t = 0, max_after = -1e300;
  for (int it = 0; it < 100000; it++) {
    double v1[3], v2[3], n[3], g[3], u[2];
    for (int k = 0; k < d; k++) {
      v1[k] = 20.0 * (gsl_rng_uniform(r) - 0.5);
      v2[k] = 20.0 * (gsl_rng_uniform(r) - 0.5);
      g[k] = v1[k] - v2[k];
    }
    do {
      u[0] = gsl_rng_uniform_pos(r);
      u[1] = gsl_rng_uniform_pos(r);
    } while (!ks_dsmc_sample_direction(d, g, u, n));
    const double alpha = 0.05 + 0.95 * gsl_rng_uniform(r);
    const double delta = (it % 3 == 0) ? 0.0 : 3.0 * gsl_rng_uniform(r);
    double gn = 0, e0 = 0, p0[3], w1[3], w2[3];
    for (int k = 0; k < d; k++) {
      gn += g[k] * n[k];
      e0 += 0.5 * (v1[k] * v1[k] + v2[k] * v2[k]);
      p0[k] = v1[k] + v2[k];
      w1[k] = v1[k];
      w2[k] = v2[k];
    }
    ks_dsmc_collide(d, alpha, delta, w1, w2, n);
    double e1 = 0, gn1 = 0, scale = 0;
    for (int k = 0; k < d; k++) {
      e1 += 0.5 * (w1[k] * w1[k] + w2[k] * w2[k]);
      gn1 += (w1[k] - w2[k]) * n[k];
      scale += fabs(v1[k]) + fabs(v2[k]) + fabs(w1[k]) + fabs(w2[k]);
      worst_p = fmax(worst_p, fabs(w1[k] + w2[k] - p0[k]) / scale);
    }
    /* (2.3) written independently, in the sigma-hat = -n convention */
    const double de = delta * delta + alpha * delta * gn - 0.25 * (1 - alpha * alpha) * gn * gn;
    worst_e = fmax(worst_e, fabs((e1 - e0) - de) / (e0 + e1));
    worst_sep = fmax(worst_sep, fabs(gn1 - (-alpha * gn - 2.0 * delta)) / scale);
    max_after = fmax(max_after, gn1);
    for (int k = 0; k < d; k++) { /* tangential part of g unchanged */
      const double t0 = g[k] - gn * n[k], t1 = (w1[k] - w2[k]) - gn1 * n[k];
      worst_t = fmax(worst_t, fabs(t1 - t0) / scale);
    }
    if (gn <= 0) KS_CHECK(0, "sampled n with g.n = %g <= 0", gn);
  }
  printf("d=%d\n", d);
  KS_CHECK_CLOSE("momentum change / |v|", worst_p, 0.0, 4e-16);
  KS_CHECK_CLOSE("energy change - (2.3), relative", worst_e, 0.0, 1e-14);
  KS_CHECK_CLOSE("g'.n - (-alpha g.n - 2 Delta), relative", worst_sep, 0.0, 1e-15);
  KS_CHECK_CLOSE("tangential g change, relative", worst_t, 0.0, 1e-15);
  KS_CHECK(max_after < 0.0, "pair not separating: max g'.n = %g", max_after);
}

static void sampler(gsl_rng *r, int d) {
  const long M = 2000000;
  double g[3] = {0.3, -1.7, 0.9};
  double gabs = 0;
  for (int k = 0; k < d; k++) gabs += g[k] * g[k];
  gabs = sqrt(gabs);
  double s1 = 0, s2 = 0, sn = 0, st = 0, acc = 0;
  for (long it = 0; it < M; it++) {
    double n[3], u[2];
    do {
      u[0] = gsl_rng_uniform_pos(r);
      u[1] = gsl_rng_uniform_pos(r);
      acc++;
    } while (!ks_dsmc_sample_direction(d, g, u, n));
    double mu = 0, nn = 0;
    for (int k = 0; k < d; k++) {
      mu += g[k] * n[k] / gabs;
      nn += n[k] * n[k];
    }
    sn = fmax(sn, fabs(nn - 1.0));
    s1 += mu;
    s2 += mu * mu;
    /* a fixed tangential direction: e = (g x z) normalised in 3D, perp in 2D */
    double e0 = d == 2 ? -g[1] : g[1], e1 = d == 2 ? g[0] : -g[0];
    st += (e0 * n[0] + e1 * n[1]) / sqrt(e0 * e0 + e1 * e1);
  }
  s1 /= M;
  s2 /= M;
  st /= M;
  const double m1 = d == 2 ? M_PI / 4 : 2.0 / 3, m2 = d == 2 ? 2.0 / 3 : 0.5;
  const double sd1 = sqrt((m2 - m1 * m1) / M);
  printf("d=%d sampler (5 sigma tolerances, M = %ld)\n", d, M);
  KS_CHECK_CLOSE("|n| - 1", sn, 0.0, 1e-15);
  KS_CHECK_CLOSE("<ghat.n>", s1, m1, 5 * sd1);
  KS_CHECK_CLOSE("<(ghat.n)^2>", s2, m2, 5 * sqrt(0.1 / M));
  KS_CHECK_CLOSE("<e.n> tangential", st, 0.0, 5 * sqrt(1.0 / M));
}

int main(void) {
  gsl_set_error_handler_off();
  gsl_rng *r = gsl_rng_alloc(gsl_rng_mt19937);
  for (int d = 2; d <= 3; d++) {
    unit_rule(r, d);
    sampler(r, d);
  }
  gsl_rng_free(r);
  KS_TEST_DONE();
}
