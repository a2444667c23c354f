/* Gaussian moment test of the spectral collision operator: for
 * phi0 = pi^{-d/2} exp(-c^2),
 *   M2 = int c^2 n*J = -(d/2) zeta*(alpha, Delta*, a2 = 0)        (3.14)
 *   M4 = int c^4 n*J = pref d B0 / 8,  B0 of (A3)
 * (the a2-independent term of the a2 equation is the Gaussian's fourth
 * moment production; checked symbolically while writing this test).
 * Args: dim N tol [L dirs weighted set lr_tol] — relative tolerance
 * (absolute where exact = 0); weighted = 1 selects the weighted low-rank SVD
 * (lr_weight); set "offset" the offset direction set; L, dirs, lr_tol <= 0:
 * the operator's defaults. */
#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_sonine.h"
#include "ks_test.h"

#include <fftw3.h>
#include <string.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdlib.h>

static double pref_of(int d) { /* 2^{3/2} pi^{(d-1)/2} / (Gamma(d/2) d) */
  return pow(2, 1.5) * pow(M_PI, 0.5 * (d - 1)) / (tgamma(0.5 * d) * d);
}

static double B0_of(int d, double al, double D) { /* paper eq. (A3), the Sonine module's closed form */
  return ks_sonine_B0(al, D, d);
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int d = argc > 1 ? atoi(argv[1]) : 2;
  int N = argc > 2 ? atoi(argv[2]) : 64;
  double tol = argc > 3 ? atof(argv[3]) : 1e-7;
  double L = argc > 4 ? atof(argv[4]) : 0;
  int dirs = argc > 5 ? atoi(argv[5]) : 0;
  int weighted = argc > 6 ? atoi(argv[6]) : 0;
  const char *set = argc > 7 ? argv[7] : "";
  double lrtol = argc > 8 ? atof(argv[8]) : 0;
  ks_grid g = {d, N, L > 0 ? L : ks_grid_default_L(d, N)};
  ks_init init = {.kind = KS_INIT_GAUSS};
  size_t tot = ks_grid_size(&g);
  double *phi = malloc(sizeof(double) * tot), *J = malloc(sizeof(double) * tot);
  KS_CHECK(ks_grid_fill_init(&g, &init, phi) == KS_OK, "fill");
  const double als[3] = {0.5, 0.8, 1.0}, Ds[3] = {0.0, 0.15, 0.5};
  double pref = pref_of(d);
  KS_CHECK_CLOSE("ks_zeta_prefactor", ks_zeta_prefactor(d), pref, 1e-14);
  for (int ia = 0; ia < 3; ia++) {
    ks_model m = ks_model_default();
    m.dim = d;
    m.alpha = als[ia];
    ks_collision_options o;
    ks_collision_options_default(&g, &o);
    o.fftw_flags = FFTW_ESTIMATE;
    if (dirs > 0) o.n_dirs = dirs;
    if (strcmp(set, "offset") == 0) o.dir_set = KS_DIRS_OFFSET;
    if (lrtol > 0) o.lr_tol = lrtol;
    if (weighted > 0) {
      o.lr_weight = 1;
      o.lr_tol = d == 2 ? 1e-8 : 1e-5;
    }
    ks_collision *op = NULL;
    int rc = ks_collision_create(&g, &m, &o, &op);
    KS_CHECK(rc == KS_OK, "create rc %d", rc);
    if (rc) continue;
    ks_collision_get_options(op, &o);
    printf("alpha %.2f: dirs %d rank %d R %.3f R_perp %.3f\n", m.alpha, o.n_dirs, o.n_rank, o.R, o.R_perp);
    for (int id = 0; id < 3; id++) {
      double D = Ds[id], al = m.alpha;
      KS_CHECK(ks_collision_apply(op, phi, D, J) == KS_OK, "apply");
      ks_grid_moments mo;
      ks_grid_moments_of(&g, J, &mo);
      double zeta = pref * (0.5 * (1 - al * al) - al * sqrt(M_PI / 2) * D - D * D);
      double M2 = -0.5 * d * zeta, M4 = pref * d * B0_of(d, al, D) / 8;
      char what[96];
      snprintf(what, sizeof what, "d=%d N=%d alpha=%.2f D*=%.2f M2", d, N, al, D);
      KS_CHECK_CLOSE(what, mo.m2, M2, tol * (fabs(M2) > 1e-12 ? fabs(M2) : 1));
      snprintf(what, sizeof what, "d=%d N=%d alpha=%.2f D*=%.2f M4", d, N, al, D);
      KS_CHECK_CLOSE(what, mo.m4, M4, tol * (fabs(M4) > 1e-12 ? fabs(M4) : 1));
      snprintf(what, sizeof what, "d=%d N=%d alpha=%.2f D*=%.2f Mxx", d, N, al, D);
      KS_CHECK_CLOSE(what, mo.mxx, M2 / d, tol * (fabs(M2) > 1e-12 ? fabs(M2) : 1));
      KS_CHECK_CLOSE("mass", mo.mass, 0.0, 1e-13);
    }
    ks_collision_free(&op);
    KS_CHECK(op == NULL, "free sets NULL");
  }
  free(phi);
  free(J);
  KS_TEST_DONE();
}
