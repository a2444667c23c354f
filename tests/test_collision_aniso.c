/* Anisotropic check (d = 2): for the bi-Gaussian phi ~ exp(-c_x^2/TX - c_y^2/TY)
 * the energy and c_x^2 productions of n*J_B follow from the weak form with
 * c1 = V + g/2 (V, g independent Gaussians, g_i ~ N(0, T_i)):
 *   M2  = <int dn theta(g.n) g.n [(a g.n + D)^2 - (a g.n + D) g.n]>
 *   Mxx = <int dn theta(g.n) g.n [(a g.n + D)^2 n_x^2 - (a g.n + D) n_x g_x]>
 * evaluated here by an independent quadrature: g in polar form (the radial
 * integral exactly, Gaussian moments), Gauss-Legendre in the angle between g
 * and n, trapezoidal rule in the angle of g.  Unlike the Gaussian test this
 * sees the angular quadrature of the operator.  Args: N dirs tol (relative,
 * absolute below 1). */
#include "kinsolve/ks_collision.h"
#include "ks_test.h"

#include <fftw3.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <math.h>
#include <stdlib.h>

/* int_0^inf rho^{k+1} exp(-w rho^2/2) d rho */
static double radial(int k, double w) { return pow(2.0, 0.5 * k) * tgamma(0.5 * k + 1) / pow(w, 0.5 * k + 1); }

static void exact(double TX, double TY, double al, double D, double *M2, double *Mxx) {
  const double a = 0.5 * (1 + al);
  const int nb = 512, np = 40;
  gsl_integration_glfixed_table *t = gsl_integration_glfixed_table_alloc(np);
  double s2 = 0, sx = 0;
  for (int ib = 0; ib < nb; ib++) {
    double be = 2 * M_PI * ib / nb, cb = cos(be), sb = sin(be);
    double w = cb * cb / TX + sb * sb / TY;
    for (int ip = 0; ip < np; ip++) {
      double ps, wp;
      gsl_integration_glfixed_point(-M_PI / 2, M_PI / 2, (size_t)ip, &ps, &wp, t);
      double cp = cos(ps), nx = cos(be + ps);
      /* integrand = c3 rho^3 + c2 rho^2 + c1 rho (g.n = rho cp, g_x = rho cb) */
      double e3 = cp * (a * a * cp * cp - a * cp * cp), e2 = cp * (2 * a * D * cp - D * cp), e1 = cp * D * D;
      double x3 = cp * (a * a * cp * cp * nx * nx - a * cp * nx * cb);
      double x2 = cp * (2 * a * D * cp * nx * nx - D * nx * cb), x1 = cp * D * D * nx * nx;
      s2 += wp * (e3 * radial(3, w) + e2 * radial(2, w) + e1 * radial(1, w));
      sx += wp * (x3 * radial(3, w) + x2 * radial(2, w) + x1 * radial(1, w));
    }
  }
  gsl_integration_glfixed_table_free(t);
  double norm = (2 * M_PI / nb) / (2 * M_PI * sqrt(TX * TY));
  *M2 = s2 * norm;
  *Mxx = sx * norm;
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int N = argc > 1 ? atoi(argv[1]) : 64;
  int dirs = argc > 2 ? atoi(argv[2]) : 0;
  double tol = argc > 3 ? atof(argv[3]) : 1e-6;
  ks_grid g = {2, N, ks_grid_default_L(2, N)};
  ks_init init;
  char msg[128];
  KS_CHECK(ks_init_parse("bigauss:1.3,0.7", 2, &init, msg, sizeof msg) == KS_OK, "init");
  size_t tot = ks_grid_size(&g);
  double *phi = malloc(8 * tot), *J = malloc(8 * tot);
  ks_grid_fill_init(&g, &init, phi);
  /* exact() itself: isotropic limit equals -(d/2) zeta* of (3.14) */
  {
    double M2, Mxx, al = 0.7, D = 0.3, pref = ks_zeta_prefactor(2);
    exact(1.0, 1.0, al, D, &M2, &Mxx);
    double want = -pref * (0.5 * (1 - al * al) - al * sqrt(M_PI / 2) * D - D * D);
    KS_CHECK_CLOSE("reference quadrature, isotropic limit M2", M2, want, 1e-12);
    KS_CHECK_CLOSE("reference quadrature, isotropic limit Mxx", Mxx, want / 2, 1e-12);
  }
  const double als[3] = {1.0, 0.8, 0.5}, Ds[2] = {0.0, 0.5};
  for (int ia = 0; ia < 3; ia++) {
    ks_model m = ks_model_default();
    m.alpha = als[ia];
    ks_collision_options o;
    ks_collision_options_default(&g, &o);
    o.fftw_flags = FFTW_ESTIMATE;
    if (dirs) o.n_dirs = dirs;
    ks_collision *op = NULL;
    KS_CHECK(ks_collision_create(&g, &m, &o, &op) == KS_OK, "create");
    ks_collision_get_options(op, &o);
    for (int id = 0; id < 2; id++) {
      KS_CHECK(ks_collision_apply(op, phi, Ds[id], J) == KS_OK, "apply");
      ks_grid_moments mo;
      ks_grid_moments_of(&g, J, &mo);
      double M2, Mxx;
      exact(init.temp[0], init.temp[1], m.alpha, Ds[id], &M2, &Mxx);
      char what[128];
      snprintf(what, sizeof what, "bigauss 1.3,0.7 dirs=%d alpha=%.1f D*=%.1f Mxx", o.n_dirs,
               m.alpha, Ds[id]);
      KS_CHECK_CLOSE(what, mo.mxx, Mxx, tol * fmax(fabs(Mxx), 1.0));
      snprintf(what, sizeof what, "bigauss 1.3,0.7 dirs=%d alpha=%.1f D*=%.1f M2", o.n_dirs,
               m.alpha, Ds[id]);
      KS_CHECK_CLOSE(what, mo.m2, M2, tol * fmax(fabs(M2), 1.0));
    }
    ks_collision_free(&op);
  }
  free(phi);
  free(J);
  KS_TEST_DONE();
}
