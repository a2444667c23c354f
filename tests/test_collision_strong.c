/* Pointwise check of the spectral operator against the paper's strong form
 * (3.7) with the inverse collision (2.7)-(2.8), evaluated by direct
 * quadrature at a few grid points (d = 2, bi-Gaussian input, alpha < 1,
 * Delta* > 0):
 *   J(c1) = int d^2g int dsigma [theta(g.s - 2D)(g.s - 2D) alpha^{-2}
 *            phi(c1^pre) phi(c2^pre) - theta(g.s) g.s phi(c1) phi(c2)],
 *   c2 = c1 - g, c1^pre = c1 - (1+alpha)/(2 alpha) (g.s) s + D s / alpha,
 *   c2^pre = c2 + (1+alpha)/(2 alpha) (g.s) s - D s / alpha.
 * g in polar form (Gauss-Legendre in |g|, with |g| = 2D + t^2 for the gain,
 * trapezoidal in its angle), sigma by Gauss-Legendre on the exact arc
 * g.s > 2D.  Independent of the weak-form derivation and of the Fourier
 * machinery.  Args: N dirs tol (relative to max |J|). */
#include "kinsolve/ks_collision.h"
#include "ks_test.h"

#include <fftw3.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <math.h>
#include <stdlib.h>

typedef struct {
  double tx, ty, norm;
} bigauss;

static double phi_of(const bigauss *b, double x, double y) {
  return b->norm * exp(-x * x / b->tx - y * y / b->ty);
}

static double strong_J(const bigauss *b, double al, double D, double x1, double y1) {
  const int nr = 96, nb = 128, ns = 48;
  const double rmax = 12.0, k = (1 + al) / (2 * al);
  gsl_integration_glfixed_table *tr = gsl_integration_glfixed_table_alloc(nr);
  gsl_integration_glfixed_table *ts = gsl_integration_glfixed_table_alloc(ns);
  double gain = 0, loss = 0;
  const double tmax = sqrt(rmax - 2 * D);
  for (int ib = 0; ib < nb; ib++) {
    double be = 2 * M_PI * ib / nb, eb[2] = {cos(be), sin(be)};
    for (int ir = 0; ir < nr; ir++) {
      double t, wt, r, wr;
      /* loss: int dsigma theta(g.s) g.s = 2 |g| */
      gsl_integration_glfixed_point(0, rmax, (size_t)ir, &r, &wr, tr);
      loss += wr * r * 2 * r * phi_of(b, x1 - r * eb[0], y1 - r * eb[1]);
      /* gain: |g| = 2D + t^2 */
      gsl_integration_glfixed_point(0, tmax, (size_t)ir, &t, &wt, tr);
      double rho = 2 * D + t * t, jac = 2 * t * rho;
      double psi0 = acos(fmin(1.0, 2 * D / rho)), sg = 0;
      double gx = rho * eb[0], gy = rho * eb[1], x2 = x1 - gx, y2 = y1 - gy;
      for (int is = 0; is < ns; is++) {
        double ps, wp;
        gsl_integration_glfixed_point(-psi0, psi0, (size_t)is, &ps, &wp, ts);
        double sx = cos(be + ps), sy = sin(be + ps), gs = rho * cos(ps);
        double c = k * gs - D / al;
        sg += wp * (gs - 2 * D) * phi_of(b, x1 - c * sx, y1 - c * sy) *
              phi_of(b, x2 + c * sx, y2 + c * sy);
      }
      gain += wt * jac * sg / (al * al);
    }
  }
  gsl_integration_glfixed_table_free(tr);
  gsl_integration_glfixed_table_free(ts);
  double dbe = 2 * M_PI / nb;
  return dbe * gain - dbe * loss * phi_of(b, x1, y1);
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int N = argc > 1 ? atoi(argv[1]) : 64;
  int dirs = argc > 2 ? atoi(argv[2]) : 0;
  double tol = argc > 3 ? atof(argv[3]) : 1e-6;
  ks_grid g = {2, N, ks_grid_default_L(2, N)};
  bigauss b = {1.3, 0.7, 1.0 / (M_PI * sqrt(1.3 * 0.7))};
  size_t tot = ks_grid_size(&g);
  double *phi = malloc(8 * tot), *J = malloc(8 * tot);
  for (int i = 0; i < N; i++)
    for (int j = 0; j < N; j++)
      phi[(size_t)i * N + j] = phi_of(&b, ks_grid_coord(&g, i), ks_grid_coord(&g, j));
  const int pts[5][2] = {{0, 0}, {3, -2}, {7, 2}, {-5, 6}, {12, -9}}; /* offsets from the centre */
  const double als[2] = {0.7, 1.0}, Ds[2] = {0.4, 0.0};
  for (int ic = 0; ic < 2; ic++) {
    ks_model m = ks_model_default();
    m.alpha = als[ic];
    ks_collision_options o;
    ks_collision_options_default(&g, &o);
    o.fftw_flags = FFTW_ESTIMATE;
    if (dirs) o.n_dirs = dirs;
    ks_collision *op = NULL;
    KS_CHECK(ks_collision_create(&g, &m, &o, &op) == KS_OK, "create");
    ks_collision_get_options(op, &o);
    KS_CHECK(ks_collision_apply(op, phi, Ds[ic], J) == KS_OK, "apply");
    double jmax = 0;
    for (size_t k = 0; k < tot; k++) jmax = fmax(jmax, fabs(J[k]));
    for (int p = 0; p < 5; p++) {
      int i = N / 2 + pts[p][0] * N / 64, j = N / 2 + pts[p][1] * N / 64;
      double x = ks_grid_coord(&g, i), y = ks_grid_coord(&g, j);
      double want = strong_J(&b, m.alpha, Ds[ic], x, y);
      char what[128];
      snprintf(what, sizeof what, "alpha=%.1f D*=%.1f dirs=%d J(%.3f,%.3f) vs (3.7) [/max|J|]",
               m.alpha, Ds[ic], o.n_dirs, x, y);
      KS_CHECK_CLOSE(what, J[(size_t)i * N + j] / jmax, want / jmax, tol);
    }
    ks_collision_free(&op);
  }
  free(phi);
  free(J);
  KS_TEST_DONE();
}
