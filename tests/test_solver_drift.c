/* test_solver_drift.c — growth of the discrete drift operator on the
 * heating branch (zeta = -2 beta < 0: the flow in c contracts).  The drift
 * beta D, D = (1/2)[div(c phi) + c.grad phi] + (d/2) phi, is a skew-symmetric
 * matrix plus (d/2) beta I, so every vector grows in L2 exactly at the rate
 * (d/2) beta, the rate of the continuum solution e^{d beta s} v(c e^{beta s}).
 * Asserted: the dominant growth rate found by power iteration (RK4) is
 * (d/2) beta to 1e-3, while the plain conservative form d_a(ct_a phi) has
 * spurious modes at the periodic seam growing faster than 2 (d/2) beta.
 * The moment fix (drift_fix) is off here: it is a different, non-normal
 * correction.  Args: N beta. */
#include "kinsolve/ks_solver.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static double growth(int n, double beta, int form) {
  ks_model m = ks_model_default();
  ks_grid g = {2, n, ks_solver_default_L(2, n)};
  ks_solver_options o;
  ks_solver_options_default(&g, &o);
  o.drift_form = form;
  o.filter_order = 0;
  o.drift_fix = 0;
  ks_solver *S = NULL;
  if (ks_solver_create(&g, &m, &o, &S) != KS_OK) return NAN;
  size_t np = ks_grid_size(&g);
  double *v = malloc(np * sizeof(double)), *w = malloc(np * sizeof(double));
  double *k[4];
  for (int j = 0; j < 4; j++) k[j] = malloc(np * sizeof(double));
  unsigned long long x = 88172645463325252ULL; /* xorshift start vector */
  for (size_t i = 0; i < np; i++) {
    x ^= x << 13, x ^= x >> 7, x ^= x << 17;
    v[i] = (double)(x >> 11) / 9007199254740992.0 - 0.5;
  }
  const double tau = 0.0025, c[4] = {0.5, 0.5, 1.0, 0.0};
  double lg = 0;
  const int steps = 800, late = 400;
  for (int it = 1; it <= steps; it++) {
    const double *src = v;
    for (int j = 0; j < 4; j++) {
      ks_solver_drift(S, src, k[j]);
      for (size_t i = 0; i < np; i++) k[j][i] *= beta;
      if (j < 3) {
        for (size_t i = 0; i < np; i++) w[i] = v[i] + c[j] * tau * k[j][i];
        src = w;
      }
    }
    double nn = 0;
    for (size_t i = 0; i < np; i++) {
      v[i] += tau / 6 * (k[0][i] + 2 * k[1][i] + 2 * k[2][i] + k[3][i]);
      nn += v[i] * v[i];
    }
    nn = sqrt(nn);
    if (it > steps - late) lg += log(nn);
    for (size_t i = 0; i < np; i++) v[i] /= nn;
  }
  for (int j = 0; j < 4; j++) free(k[j]);
  free(v);
  free(w);
  ks_solver_free(&S);
  return lg / (late * tau);
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int n = argc > 1 ? atoi(argv[1]) : 48;
  double beta = argc > 2 ? atof(argv[2]) : 1.27;
  double gs = growth(n, beta, 1), gc = growth(n, beta, 0), exact = 0.5 * 2 * beta;
  printf("   N=%d beta=%g: growth rate skew %.4f, conservative %.4f, (d/2) beta = %.4f\n", n, beta, gs,
         gc, exact);
  KS_CHECK_CLOSE("skew-symmetric drift: dominant growth rate / ((d/2) beta)", gs / exact, 1.0, 1e-3);
  KS_CHECK(gc > 2 * exact, "conservative form: spurious growth %.3f > 2 (d/2) beta", gc);
  KS_TEST_DONE();
}
