/* Spectral convergence of the collision operator: relative errors of the
 * Gaussian moments M2 = -(d/2) zeta*(3.14) and M4 = pref d B0/8 (A3) over
 * N = 16, 24, 32, 48, 64 with L = ks_grid_default_L(d, N) must fall
 * geometrically: least-squares fit ln err = c - rate N, rate asserted.
 * Args: dim min_rate. */
#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_sonine.h"
#include "ks_test.h"

#include <fftw3.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdlib.h>

static double B0_of(int d, double al, double D) { /* paper eq. (A3), the Sonine module's closed form */
  return ks_sonine_B0(al, D, d);
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int d = argc > 1 ? atoi(argv[1]) : 2;
  double min_rate = argc > 2 ? atof(argv[2]) : 0.3;
  const int Ns[5] = {16, 24, 32, 48, 64};
  const int nN = d == 2 ? 5 : 3;
  const double al = 0.8, D = 0.15;
  const double pref = pow(2, 1.5) * pow(M_PI, 0.5 * (d - 1)) / (tgamma(0.5 * d) * d);
  const double M2 = -0.5 * d * pref * (0.5 * (1 - al * al) - al * sqrt(M_PI / 2) * D - D * D);
  const double M4 = pref * d * B0_of(d, al, D) / 8;
  double err[5], sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int i = 0; i < nN; i++) {
    ks_grid g = {d, Ns[i], ks_grid_default_L(d, Ns[i])};
    ks_model m = ks_model_default();
    m.dim = d;
    m.alpha = al;
    ks_collision_options o;
    ks_collision_options_default(&g, &o);
    o.fftw_flags = FFTW_ESTIMATE;
    o.lr_tol = 1e-10;
    ks_collision *op = NULL;
    KS_CHECK(ks_collision_create(&g, &m, &o, &op) == KS_OK, "create");
    size_t tot = ks_grid_size(&g);
    double *phi = malloc(8 * tot), *J = malloc(8 * tot);
    ks_init init = {.kind = KS_INIT_GAUSS};
    ks_grid_fill_init(&g, &init, phi);
    ks_collision_apply(op, phi, D, J);
    ks_grid_moments mo;
    ks_grid_moments_of(&g, J, &mo);
    err[i] = fmax(fabs(mo.m2 - M2) / fabs(M2), fabs(mo.m4 - M4) / fabs(M4));
    printf("N = %3d L = %.3f  rel. error %.3e\n", Ns[i], g.L, err[i]);
    if (i > 0) KS_CHECK(err[i] < err[i - 1], "error decreases from N=%d to N=%d", Ns[i - 1], Ns[i]);
    double x = Ns[i], y = log(err[i]);
    sx += x; sy += y; sxx += x * x; sxy += x * y;
    ks_collision_free(&op);
    free(phi);
    free(J);
  }
  double rate = -(nN * sxy - sx * sy) / (nN * sxx - sx * sx);
  double c = (sy + rate * sx) / nN, maxdev = 0;
  for (int i = 0; i < nN; i++) maxdev = fmax(maxdev, fabs(log(err[i]) - (c - rate * Ns[i])));
  printf("fit: error ~ exp(%.3f - %.4f N), max |ln deviation| %.2f\n", c, rate, maxdev);
  KS_CHECK(rate >= min_rate, "geometric rate %.4f >= %.4f", rate, min_rate);
  KS_CHECK(maxdev < 1.5, "errors follow the geometric fit (max ln deviation %.2f)", maxdev);
  KS_TEST_DONE();
}
