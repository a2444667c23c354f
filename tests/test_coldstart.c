/* test_coldstart.c — the DSMC hand-off of cold starts (issue 12), quick.
 *  1. Histogram -> phi: from the binned radial density of a Maxwellian
 *     (exact: |c| has density 2 r e^{-r^2} in 2D, 4/sqrt(pi) r^2 e^{-r^2} in
 *     3D), rings convolved with a Gaussian and rescaled give again the
 *     Maxwellian (Gaussians compose exactly), so phi must equal
 *     pi^{-d/2} e^{-c^2} up to the binning error O(w^2) (w = 0.005: 1e-5 of
 *     max phi); mass 1, momentum 0, <c^2> = d/2 and the imposed a2 hold to
 *     round-off (1e-12).
 *  2. A small hand-off run (T0 = 0.1, 2D, N = 48, small ensembles): the
 *     state's mass, momentum and <c^2> change across the hand-off only by
 *     round-off (1e-13), T(t_h) is the DSMC ensemble's exactly, the solver
 *     rows keep mass and momentum to 1e-12, and T(t) rises monotonically
 *     towards T_st (the heating branch, eq. 3.18 with zeta < 0).
 *  3. Refusal: T0 = 1e-3 with tmax = 0.5 never reaches Delta* <= 0.3, so the
 *     run must stop with KS_EDOMAIN and say why, writing no solver row. */
#include "kinsolve/ks_coldstart.h"
#include "kinsolve/ks_collision.h"

#include <gsl/gsl_sf_gamma.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int fails = 0;
#define CHECK(cond, ...)                 \
  do {                                   \
    if (!(cond)) {                       \
      fprintf(stderr, "FAIL: " __VA_ARGS__); \
      fputc('\n', stderr);               \
      fails++;                           \
    }                                    \
  } while (0)

static void hist_to_phi(int d, int n, double a2_target) {
  ks_grid g = {d, n, ks_solver_default_L(d, n)};
  const int nb = 4000;
  const double cmax = 20.0, w = cmax / nb;
  double *hist = malloc(nb * sizeof *hist);
  for (int k = 0; k < nb; k++) { /* exact bin averages of the Maxwellian |c| density */
    double lo = k * w, hi = lo + w;
    hist[k] = (gsl_sf_gamma_inc_P(0.5 * d, hi * hi) - gsl_sf_gamma_inc_P(0.5 * d, lo * lo)) / w;
  }
  const size_t np = ks_grid_size(&g);
  double *phi = malloc(np * sizeof *phi), dropped = -1;
  const double h = 2 * g.L / n;
  int rc = ks_coldstart_phi_from_hist(&g, hist, nb, cmax, 0.7 * g.L, fmin(2 * h, 0.4), 0.0, a2_target, NAN, phi,
                                      &dropped);
  CHECK(rc == 0, "phi_from_hist d=%d rc=%d", d, rc);
  ks_grid_moments m;
  ks_grid_moments_of(&g, phi, &m);
  double mom = fabs(m.mom[0]) + fabs(m.mom[1]) + fabs(m.mom[2]);
  double a2 = ks_a2_from_raw(d, m.m2 / m.mass, m.m4 / m.mass);
  double err = 0, pmax = 0;
  for (size_t i = 0; i < np; i++) {
    size_t q = i;
    double c2 = 0;
    for (int k = 0; k < d; k++, q /= (size_t)n) {
      double c = ks_grid_coord(&g, (int)(q % (size_t)n));
      c2 += c * c;
    }
    double ex = pow(M_PI, -0.5 * d) * exp(-c2);
    err = fmax(err, fabs(phi[i] - ex));
    pmax = fmax(pmax, ex);
  }
  printf("hist->phi d=%d N=%d: mass-1 %.1e mom %.1e m2-d/2 %.1e a2 %.3e (target %.3e) "
         "max|phi-M|/max %.2e dropped %.1e\n",
         d, n, m.mass - 1, mom, m.m2 - 0.5 * d, a2, a2_target, err / pmax, dropped);
  CHECK(fabs(m.mass - 1) < 1e-12 && mom < 1e-12 && fabs(m.m2 - 0.5 * d) < 1e-12,
        "conservation d=%d", d);
  if (a2_target == 0) CHECK(err / pmax < 1e-5, "Maxwellian not reproduced: %.2e", err / pmax);
  CHECK(fabs(a2 - a2_target) < 1e-12, "a2 %.3e vs %.3e", a2, a2_target);
  CHECK(dropped < 1e-6, "dropped %.2e: more than the Maxwellian mass beyond 0.7 L", dropped);
  free(hist);
  free(phi);
}

int main(void) {
  hist_to_phi(2, 48, 0.0);
  hist_to_phi(2, 48, 0.05);
  hist_to_phi(3, 24, 0.0);

  ks_coldstart_options o;
  ks_coldstart_options_default(&o);
  o.T0 = 0.1;
  o.grid = 48;
  o.kernel_h = 1.5;
  o.particles = 300;
  o.runs = 400;
  o.pilot_runs = 40;
  o.tmax = 2.4;
  o.nout = 24;
  o.threads = 2;
  o.tail_warn = 0; /* small ensembles and N = 48: resolution is the long test's business */
  ks_coldstart_result r;
  int rc = ks_coldstart_run(&o, &r);
  printf("hand-off run: rc %d (%s) t_h %g T_h %g jumps %.1e %.1e %.1e rows %d\n%s\n", rc,
         r.reason, r.t_h, r.T_h, r.jump_mass, r.jump_mom, r.jump_m2, r.nrows, r.log);
  CHECK(rc == 0 && r.handoff && r.nrows == o.nout + 1, "hand-off run failed: %s", r.reason);
  CHECK(r.jump_mass < 1e-13 && r.jump_mom < 1e-13 && r.jump_m2 < 1e-13,
        "conservation across the hand-off");
  int kh = -1;
  for (int k = 0; k < r.nrows; k++)
    if (r.source[k] == 0) kh = k;
  CHECK(kh > 0 && kh < r.nrows - 1 && r.t[kh] == r.t_h, "hand-off row");
  if (kh > 0 && kh + 1 < r.nrows) {
    CHECK(r.T[kh] == r.T_h, "T(t_h) is not the DSMC value");
    for (int k = kh + 1; k < r.nrows; k++) {
      CHECK(fabs(r.mass_err[k]) < 1e-12 && r.mom_err[k] < 1e-12, "solver row %d conservation", k);
      CHECK(r.T[k] > r.T[k - 1] && r.T[k] < 21.3, "solver row %d: T %g not heating to T_st", k,
            r.T[k]);
    }
  }
  ks_coldstart_result_free(&r);

  o.T0 = 1e-3;
  o.tmax = 0.5;
  o.nout = 5;
  rc = ks_coldstart_run(&o, &r);
  printf("refusal: rc %d: %s\n", rc, r.reason);
  CHECK(rc == KS_EDOMAIN && strstr(r.reason, "cannot take over") && r.nrows == 0,
        "unresolvable run not refused");
  ks_coldstart_result_free(&r);
  printf("%s\n", fails ? "FAILED" : "ok");
  return fails ? 1 : 0;
}
