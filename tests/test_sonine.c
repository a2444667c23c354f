/* test_sonine.c — checks of the Sonine module against independent numbers:
 * van Noije-Ernst's HCS a2, the steady equations, identities between (3.14)
 * and (A1)-(A2) and between (3.21) and (3.24), the elastic limit, T(t) and
 * the attraction of trajectories onto abar2. */
#include "kinsolve/ks_sonine.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <stdlib.h>

static double vne_a2(int d, double a) {
  return 16.0 * (1.0 - a) * (1.0 - 2.0 * a * a) /
         (9.0 + 24.0 * d - a * (41.0 - 8.0 * d) + 30.0 * a * a * (1.0 - a));
}

/* zeta*(D, abar2(D)): its zero is the fixed point of the hydrodynamic T
 * equation (3.18); found here by bisection, independently of the module's
 * own root finder. */
static double hydro_fixed_point(const ks_sonine *s, double s_alpha, int s_dim, double lo, double hi) {
  for (int it = 0; it < 200; it++) {
    double mid = 0.5 * (lo + hi), a2;
    ks_sonine_a2bar(s, mid, &a2);
    if (ks_sonine_zeta(s_alpha, mid, s_dim, a2) > 0.0) lo = mid;
    else hi = mid;
  }
  return 0.5 * (lo + hi);
}

int main(void) {
  gsl_set_error_handler_off();
  const double alphas[] = {0.1, 0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99};
  char what[128];
  for (int d = 2; d <= 3; d++) {
    for (size_t k = 0; k < sizeof alphas / sizeof alphas[0]; k++) {
      const double a = alphas[k];
      ks_model m = {d, a, 1.0, KS_KERNEL_HARD};
      ks_sonine *s = NULL;
      KS_CHECK(ks_sonine_create(&m, &s) == KS_OK, "create d=%d alpha=%g", d, a);
      if (!s) continue;
      ks_sonine_steady st;
      ks_sonine_steady_state(s, &st);

      /* HCS limit against van Noije & Ernst (independent of (A1)-(A4)). */
      snprintf(what, sizeof what, "d=%d alpha=%.2f a2_hcs vs van Noije-Ernst", d, a);
      KS_CHECK_CLOSE(what, st.a2_hcs, vne_a2(d, a), 1e-10);
      /* The integrated hydrodynamic curve is finite at Delta* -> 0 and tends to it. */
      double a2small;
      ks_sonine_a2bar(s, 3e-6 * st.delta_star_st_gauss, &a2small);
      snprintf(what, sizeof what, "d=%d alpha=%.2f abar2(3e-6 Delta*_g) -> a2_hcs", d, a);
      KS_CHECK_CLOSE(what, a2small, st.a2_hcs, 3e-6);

      /* Steady state: both equations. */
      double A0, A1, B0, B1;
      ks_sonine_coeffs(a, st.delta_star_st, d, &A0, &A1, &B0, &B1);
      snprintf(what, sizeof what, "d=%d alpha=%.2f zeta*(steady)", d, a);
      KS_CHECK_CLOSE(what, ks_sonine_zeta(a, st.delta_star_st, d, st.a2_st), 0.0, 1e-12);
      snprintf(what, sizeof what, "d=%d alpha=%.2f B0+B1 a2 (steady)", d, a);
      KS_CHECK_CLOSE(what, B0 + B1 * st.a2_st, 0.0, 1e-12);

      /* Identity: zeta* = pref (A0 + A1 a2)/(d+2), tying (3.14) to (A1)-(A2). */
      const double D = 0.37, a2 = 0.05;
      ks_sonine_coeffs(a, D, d, &A0, &A1, NULL, NULL);
      snprintf(what, sizeof what, "d=%d alpha=%.2f (3.14) = pref(A0+A1 a2)/(d+2)", d, a);
      KS_CHECK_CLOSE(what, ks_sonine_zeta(a, D, d, a2),
                     ks_zeta_prefactor(d) * (A0 + A1 * a2) / (d + 2.0), 1e-14);
      /* A0 vanishes at the Gaussian steady point (the singularity of (3.17)). */
      ks_sonine_coeffs(a, st.delta_star_st_gauss, d, &A0, NULL, NULL, NULL);
      snprintf(what, sizeof what, "d=%d alpha=%.2f A0(Delta*_st,gauss)", d, a);
      KS_CHECK_CLOSE(what, A0, 0.0, 1e-14);
      /* (3.24) is (3.21) with a2 = 0 at the Gaussian steady point. */
      const double g21 = ks_zeta_prefactor(d) * (sqrt(M_PI / 2) * a + 2.0 * st.delta_star_st_gauss);
      snprintf(what, sizeof what, "d=%d alpha=%.2f gamma_gauss (3.24) vs (3.21) a2=0", d, a);
      KS_CHECK_CLOSE(what, st.gamma_gauss, g21, 1e-12);
      snprintf(what, sizeof what, "d=%d alpha=%.2f lambda = gamma Delta*_st/2", d, a);
      KS_CHECK_CLOSE(what, st.lambda, 0.5 * st.gamma * st.delta_star_st, 1e-15);

      /* T(t) from above and below T_st: monotone, and it converges on the
       * fixed point of (3.18) found by bisection; that point differs from
       * the joint steady state only at O(a2^2). */
      const double Dfix = hydro_fixed_point(s, a, d, 0.5 * st.delta_star_st, 1.5 * st.delta_star_st);
      const double Tfix = ks_T_from_delta_star(Dfix);
      snprintf(what, sizeof what, "d=%d alpha=%.2f hydro fixed point vs T_st (rel)", d, a);
      KS_CHECK_CLOSE(what, Tfix / st.T_st - 1.0, 0.0, 4.0 * st.a2_st * st.a2_st + 1e-6);
      const double T0s[2] = {10.0 * st.T_st, 0.1 * st.T_st};
      const int nt = 400;
      /* many relaxation times: rate in t is lambda * v0 */
      const double tend = 40.0 / (st.lambda * sqrt(2.0 * st.T_st));
      double t[400], T[400];
      for (int i = 0; i < nt; i++) t[i] = tend * i / (nt - 1);
      for (int j = 0; j < 2; j++) {
        int rc = ks_sonine_temperature(s, T0s[j], KS_SONINE_A2_HYDRO, 0.0, t, nt, T, NULL, NULL);
        KS_CHECK(rc == KS_OK, "temperature rc=%d", rc);
        int mono = 1;
        for (int i = 1; i < nt; i++)
          if ((j == 0 && T[i] > T[i - 1]) || (j == 1 && T[i] < T[i - 1])) mono = 0;
        KS_CHECK(mono, "d=%d alpha=%g T0=%g: T(t) is not monotone", d, a, T0s[j]);
        snprintf(what, sizeof what, "d=%d alpha=%.2f T0=%.3g: T(end)/T_fix - 1", d, a, T0s[j]);
        KS_CHECK_CLOSE(what, T[nt - 1] / Tfix - 1.0, 0.0, 1e-9);
      }

      /* Trajectories with different a2(0) converge onto abar2. */
      const double dg = st.delta_star_st_gauss;
      double Dt[300], At[300];
      int n;
      for (int j = 0; j < 2; j++) {
        ks_sonine_trajectory(s, 0.15 * dg, j ? 0.15 : -0.15, 300, Dt, At, &n);
        double ab, ab0;
        ks_sonine_a2bar(s, Dt[0], &ab0);
        ks_sonine_a2bar(s, Dt[n - 1], &ab);
        snprintf(what, sizeof what, "d=%d alpha=%.2f lower traj a2(0)=%+.2f onto abar2", d, a,
                 j ? 0.15 : -0.15);
        KS_CHECK_CLOSE(what, At[n - 1], ab, 1e-6);
        KS_CHECK(fabs(At[n - 1] - ab) < 1e-4 * fabs(At[0] - ab0), "lower traj did not converge");
        ks_sonine_trajectory(s, 3.0 * dg, j ? 0.15 : -0.15, 300, Dt, At, &n);
        ks_sonine_a2bar(s, Dt[n - 1], &ab);
        snprintf(what, sizeof what, "d=%d alpha=%.2f upper traj a2(0)=%+.2f onto abar2", d, a,
                 j ? 0.15 : -0.15);
        KS_CHECK_CLOSE(what, At[n - 1], ab, 1e-6);
      }
      ks_sonine_free(&s);
      KS_CHECK(s == NULL, "free sets NULL");
    }
    /* Elastic limit: Delta*_st -> 0 like (1-alpha^2)/(alpha sqrt(2 pi)), lambda -> 0. */
    double prev = 1.0;
    const double al[] = {0.99, 0.999, 0.9999, 0.99999};
    for (int k = 0; k < 4; k++) {
      ks_model m = {d, al[k], 1.0, KS_KERNEL_HARD};
      ks_sonine *s = NULL;
      ks_sonine_create(&m, &s);
      ks_sonine_steady st;
      ks_sonine_steady_state(s, &st);
      const double lead = (1.0 - al[k] * al[k]) / (al[k] * sqrt(2.0 * M_PI));
      snprintf(what, sizeof what, "d=%d alpha=%g Delta*_st / leading order", d, al[k]);
      KS_CHECK_CLOSE(what, st.delta_star_st / lead, 1.0, 2.0 * (1.0 - al[k]));
      KS_CHECK(st.lambda < prev && st.lambda > 0.0, "lambda not decreasing to 0 at alpha=%g", al[k]);
      prev = st.lambda;
      ks_sonine_free(&s);
    }
    snprintf(what, sizeof what, "d=%d lambda(alpha=0.99999)", d);
    KS_CHECK_CLOSE(what, prev, 0.0, 1e-4);
    ks_model m1 = {d, 1.0, 1.0, KS_KERNEL_HARD};
    ks_sonine *s1 = NULL;
    KS_CHECK(ks_sonine_create(&m1, &s1) == KS_OK, "create alpha=1");
    ks_sonine_steady st1;
    ks_sonine_steady_state(s1, &st1);
    KS_CHECK(st1.delta_star_st == 0.0 && st1.lambda == 0.0 && isinf(st1.T_st),
             "alpha=1: Delta*_st=0, lambda=0, T_st=inf");
    ks_sonine_free(&s1);
  }
  /* Bad input is refused with a code. */
  ks_model bad = {2, 1.5, 1.0, KS_KERNEL_HARD};
  ks_sonine *sb = NULL;
  KS_CHECK(ks_sonine_create(&bad, &sb) == KS_EINVAL && sb == NULL, "alpha=1.5 refused");
  KS_TEST_DONE();
}
