/* sonine_steady.c — the smallest use of libkinsolve: the steady state of the
 * Delta model in the first Sonine approximation (paper Sec. III), checked
 * against two facts this program computes on its own from the paper:
 *   - with a2 = 0, zeta* of (3.14) is a quadratic in Delta*, so the
 *     Gaussian steady Delta* has a closed form;
 *   - at the library's (Delta*_st, a2_st) the bracket of (3.14) vanishes.
 * Usage: sonine_steady [ALPHA]   (d = 2, g_e = 1; default alpha = 0.8).
 * Exit status 0 when both checks hold. */
#include <kinsolve/ks_model.h>
#include <kinsolve/ks_sonine.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

/* The bracket of (3.14): zeta* / prefactor. */
static double bracket_3_14(double alpha, double ds, double a2) {
  const double pi = 3.14159265358979323846;
  return 0.5 * (1.0 - alpha * alpha) * (1.0 + 3.0 * a2 / 16.0) - alpha * sqrt(pi / 2.0) * ds -
         (1.0 - a2 / 16.0) * ds * ds;
}

int main(int argc, char **argv) {
  ks_model m = ks_model_default();
  if (argc > 1) m.alpha = strtod(argv[1], NULL);
  char msg[256];
  if (ks_model_check(&m, msg, sizeof msg) != KS_OK || m.alpha >= 1.0) {
    fprintf(stderr, "sonine_steady: need 0 < alpha < 1 (%s)\n", msg);
    return 2;
  }

  ks_sonine *s = NULL;
  int rc = ks_sonine_create(&m, &s);
  if (rc != KS_OK) {
    fprintf(stderr, "sonine_steady: ks_sonine_create: %s\n", ks_strerror(rc));
    return 1;
  }
  ks_sonine_steady st;
  rc = ks_sonine_steady_state(s, &st);
  ks_sonine_free(&s);
  if (rc != KS_OK) {
    fprintf(stderr, "sonine_steady: ks_sonine_steady_state: %s\n", ks_strerror(rc));
    return 1;
  }

  /* Gaussian: D^2 + alpha sqrt(pi/2) D - (1 - alpha^2)/2 = 0, positive root. */
  const double pi = 3.14159265358979323846, a = m.alpha;
  double b = a * sqrt(pi / 2.0);
  double dg = 0.5 * (-b + sqrt(b * b + 2.0 * (1.0 - a * a)));
  double err_gauss = fabs(st.delta_star_st_gauss - dg) / dg;
  double resid = bracket_3_14(a, st.delta_star_st, st.a2_st);

  printf("%s\n", ks_version());
  printf("d = %d, alpha = %g, g_e = %g\n", m.dim, m.alpha, m.ge);
  printf("a2 = 0:        Delta*_st = %.9f (closed form %.9f, rel. diff %.1e)\n",
         st.delta_star_st_gauss, dg, err_gauss);
  printf("first Sonine:  Delta*_st = %.9f, a2_st = %.6f, lambda = %.6f\n", st.delta_star_st,
         st.a2_st, st.lambda);
  printf("(3.14) bracket at the steady state: %.1e\n", resid);
  printf("T_st = %.9f\n", st.T_st);

  int ok = err_gauss < 1e-10 && fabs(resid) < 1e-10;
  if (!ok) fprintf(stderr, "sonine_steady: a check against (3.14) failed\n");
  return ok ? 0 : 1;
}
