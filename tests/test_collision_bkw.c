/* BKW test of the spectral operator with the Maxwell kernel
 * theta(g.n)(g.n)/|g| (alpha = 1, Delta = 0).  For this kernel the isotropic
 * fourth moment relaxes as dm4/dt = -2(b3 - b5)[m4 - (d+2)/d m2^2] with
 * b_p = int_{n.e>0} (n.e)^p dn (derived in the test header of the module's
 * README), so the BKW family with <c^2> = d/2,
 *   f_K = (pi K)^{-d/2} e^{-x} [A + B x],  x = c^2/K,
 *   A = ((d+2)K - d)/(2K),  B = (1-K)/K,  dK/dt = mu (1-K),  mu = b3 - b5,
 * solves df/dt = J[f] exactly.  Checked pointwise: J[f_K] = (df/dK) dK/dt,
 * and its moments: M4 = -2 mu [m4 - (d+2)/d m2^2] (independent check of mu).
 * Args: dim N tol. */
#include "kinsolve/ks_collision.h"
#include "ks_test.h"

#include <fftw3.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdlib.h>

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int d = argc > 1 ? atoi(argv[1]) : 2;
  int N = argc > 2 ? atoi(argv[2]) : 64;
  double tol = argc > 3 ? atof(argv[3]) : 1e-6;
  double L = argc > 4 ? atof(argv[4]) : 9.0;
  ks_grid g = {d, N, L};
  ks_model m = ks_model_default();
  m.dim = d;
  m.alpha = 1.0;
  m.kernel = KS_KERNEL_MAXWELL;
  ks_collision_options o;
  ks_collision_options_default(&g, &o);
  o.fftw_flags = FFTW_ESTIMATE;
  o.n_dirs = d == 2 ? 32 : 128;
  o.lr_tol = 1e-9;
  if (argc > 5) o.n_dirs = atoi(argv[5]);
  ks_collision *op = NULL;
  int rc = ks_collision_create(&g, &m, &o, &op);
  KS_CHECK(rc == KS_OK, "create rc %d", rc);
  if (rc) KS_TEST_DONE();
  ks_collision_get_options(op, &o);
  printf("dirs %d rank %d R %.3f\n", o.n_dirs, o.n_rank, o.R);
  /* b_p over the half sphere */
  double b3 = d == 2 ? 4.0 / 3 : M_PI / 2, b5 = d == 2 ? 16.0 / 15 : M_PI / 3;
  double mu = b3 - b5;
  size_t tot = ks_grid_size(&g);
  double *f = malloc(sizeof(double) * tot), *J = malloc(sizeof(double) * tot);
  double *dfdt = malloc(sizeof(double) * tot);
  const double Ks[2] = {0.7, 0.9};
  for (int ik = 0; ik < 2; ik++) {
    double K = Ks[ik], A = ((d + 2) * K - d) / (2 * K), B = (1 - K) / K;
    double Kdot = mu * (1 - K), fmax = 0;
    for (size_t idx = 0; idx < tot; idx++) {
      size_t r = idx;
      double c2 = 0;
      for (int ax = 0; ax < d; ax++) {
        double c = ks_grid_coord(&g, (int)(r % (size_t)N));
        r /= (size_t)N;
        c2 += c * c;
      }
      double x = c2 / K, pre = pow(M_PI * K, -0.5 * d) * exp(-x);
      f[idx] = pre * (A + B * x);
      double dfdK = pre * (-0.5 * d / K * (A + B * x) + x / K * (A + B * x) +
                           0.5 * d / (K * K) - x / (K * K) - B * x / K);
      dfdt[idx] = dfdK * Kdot;
      if (f[idx] > fmax) fmax = f[idx];
    }
    KS_CHECK(ks_collision_apply(op, f, 0.0, J) == KS_OK, "apply");
    double err = 0, jmax = 0;
    for (size_t idx = 0; idx < tot; idx++) {
      err = fmax > 0 && fabs(J[idx] - dfdt[idx]) > err ? fabs(J[idx] - dfdt[idx]) : err;
      jmax = fabs(dfdt[idx]) > jmax ? fabs(dfdt[idx]) : jmax;
    }
    char what[80];
    snprintf(what, sizeof what, "BKW d=%d N=%d K=%.2f max|J-df/dt|/max f", d, N, K);
    KS_CHECK_CLOSE(what, err / fmax, 0.0, tol);
    printf("     (max|df/dt|/max f = %.3g)\n", jmax / fmax);
    ks_grid_moments mf, mj;
    ks_grid_moments_of(&g, f, &mf);
    ks_grid_moments_of(&g, J, &mj);
    double want = -2 * mu * (mf.m4 - (d + 2.0) / d * mf.m2 * mf.m2);
    KS_CHECK_CLOSE("M4 = -2 mu (m4 - (d+2)/d m2^2)", mj.m4, want, tol * fabs(want) * 10);
    KS_CHECK_CLOSE("M2 (energy conserved)", mj.m2, 0.0, tol);
  }
  /* Delta* > 0 with the Maxwell kernel, Gaussian input: energy production
   * M2 = b1 D^2 + b2 <|g|> D, b1 = int (n.e) dn, b2 = int (n.e)^2 dn, <|g|> =
   * sqrt(2) Gamma((d+1)/2)/Gamma(d/2) for the pair Gaussian. */
  {
    ks_init init = {.kind = KS_INIT_GAUSS};
    ks_grid_fill_init(&g, &init, f);
    double D = 0.5, b1 = d == 2 ? 2.0 : M_PI, b2 = d == 2 ? M_PI / 2 : 2 * M_PI / 3;
    double gm = sqrt(2.0) * tgamma(0.5 * (d + 1)) / tgamma(0.5 * d);
    KS_CHECK(ks_collision_apply(op, f, D, J) == KS_OK, "apply");
    ks_grid_moments mj;
    ks_grid_moments_of(&g, J, &mj);
    double want = b1 * D * D + b2 * gm * D;
    KS_CHECK_CLOSE("Maxwell kernel, Gaussian, Delta*=0.5: M2", mj.m2, want, tol * want);
  }
  ks_collision_free(&op);
  free(f);
  free(J);
  free(dfdt);
  KS_TEST_DONE();
}
