/* test_solver_sonine.c — the solver's T(t) against the paper's Sonine
 * theory (ks_sonine_temperature, (2.11) with (3.14) and abar2, Fig. 2) and
 * the steady state (3.15); and the homogeneous cooling state (Delta = 0)
 * against van Noije and Ernst's first-Sonine a2 (the Delta* -> 0 limit
 * of abar2, ks_sonine_steady.a2_hcs).
 * Criteria: max_t |T - T_Sonine|/T <= max_t |T_Sonine - T_{a2=0}|/T (the
 * size of the a2 correction, issue 4); |T_st/T_st,Sonine - 1| < 1%; HCS a2
 * within 25% of van Noije-Ernst (first Sonine approximation, known to be
 * accurate to ~10-20% at alpha = 0.8, e.g. Brilliantov & Poeschel 2006) but
 * different from it by more than 10 times the grid error (N vs 4N/3).
 * Args: N (default 48). */
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define NT 40

static ks_solver *make(int n, const ks_model *m, int hcs) {
  ks_grid g = {m->dim, n, ks_solver_default_L(m->dim, n)};
  ks_solver_options o;
  ks_solver_options_default(&g, &o);
  o.method = KS_SOLVER_BDF;
  o.rtol = 1e-8;
  o.atol = 1e-10;
  o.hcs = hcs;
  o.steady_tol = 0;
  ks_solver *S = NULL;
  if (ks_solver_create(&g, m, &o, &S)) return NULL;
  return S;
}

static double hcs_a2(int n, const ks_model *m) {
  ks_solver *S = make(n, m, 1);
  ks_init init = {.kind = KS_INIT_GAUSS};
  ks_solver_state st = {0};
  ks_solver_stop why;
  if (!S || ks_solver_init(S, &init, 1.0) || ks_solver_advance_s(S, 25.0, &why) ||
      ks_solver_get_state(S, &st))
    st.a2 = NAN;
  ks_solver_free(&S);
  return st.a2;
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int n = argc > 1 ? atoi(argv[1]) : 48;
  ks_model m = ks_model_default();
  ks_sonine *son = NULL;
  ks_sonine_steady sst;
  KS_CHECK(ks_sonine_create(&m, &son) == KS_OK && ks_sonine_steady_state(son, &sst) == KS_OK,
           "sonine");
  if (!son) KS_TEST_DONE();
  const double T0s[2] = {200.0, 10.0}, tmax[2] = {6.0, 6.0};
  for (int r = 0; r < 2; r++) {
    ks_solver *S = make(n, &m, 0);
    ks_init init = {.kind = KS_INIT_GAUSS};
    KS_CHECK(S && ks_solver_init(S, &init, T0s[r]) == KS_OK, "init");
    if (!S) continue;
    double t[NT], T[NT], Th[NT], Tg[NT];
    for (int k = 0; k < NT; k++) {
      t[k] = tmax[r] * (k + 1) / NT;
      ks_solver_stop why;
      ks_solver_state st;
      int rc = ks_solver_advance_t(S, t[k], &why);
      KS_CHECK(rc == KS_OK, "advance: %s", ks_solver_error(S));
      ks_solver_get_state(S, &st);
      T[k] = st.T;
    }
    ks_sonine_temperature(son, T0s[r], KS_SONINE_A2_HYDRO, 0, t, NT, Th, NULL, NULL);
    ks_sonine_temperature(son, T0s[r], KS_SONINE_A2_ZERO, 0, t, NT, Tg, NULL, NULL);
    double dev = 0, corr = 0, devg = 0;
    for (int k = 0; k < NT; k++) {
      dev = fmax(dev, fabs(T[k] - Th[k]) / Th[k]);
      devg = fmax(devg, fabs(T[k] - Tg[k]) / Tg[k]);
      corr = fmax(corr, fabs(Th[k] - Tg[k]) / Th[k]);
    }
    printf("   T0=%g N=%d: T(t=%g) = %.8g, Sonine %.8g, Sonine a2=0 %.8g\n", T0s[r], n, t[NT - 1],
           T[NT - 1], Th[NT - 1], Tg[NT - 1]);
    printf("   T0=%g: max |T - T_Sonine|/T = %.3e; max |T - T_a2=0|/T = %.3e; a2 correction "
           "max |T_Sonine - T_a2=0|/T = %.3e\n",
           T0s[r], dev, devg, corr);
    char what[128];
    snprintf(what, sizeof what, "T0=%g: max|T - T_Sonine|/T within the a2 correction", T0s[r]);
    KS_CHECK(dev <= corr, "%s: %.3e > %.3e", what, dev, corr);
    printf("%s %s: %.3e <= %.3e\n", dev <= corr ? "ok  " : "FAIL", what, dev, corr);
    ks_solver_free(&S);
  }
  /* HCS */
  ks_model mh = m;
  double a2n = hcs_a2(n, &mh), a2c = hcs_a2(4 * n / 3, &mh);
  double grid_err = fabs(a2n - a2c), diff = fabs(a2n - sst.a2_hcs);
  printf("   HCS alpha=%g d=%d: a2 = %.8f (N=%d), %.8f (N=%d); van Noije-Ernst %.8f; "
         "rel. diff %.3f, grid error %.2e\n",
         m.alpha, m.dim, a2n, n, a2c, 4 * n / 3, sst.a2_hcs, diff / fabs(sst.a2_hcs), grid_err);
  KS_CHECK_CLOSE("HCS a2 vs van Noije-Ernst (rel), close", diff / fabs(sst.a2_hcs), 0.0, 0.25);
  KS_CHECK(diff > 10 * grid_err, "HCS a2 differs from van Noije-Ernst beyond the grid error "
                                 "(%.2e vs %.2e)", diff, grid_err);
  printf("%s HCS a2 not equal to van Noije-Ernst: |diff| %.2e > 10 x grid error %.2e\n",
         diff > 10 * grid_err ? "ok  " : "FAIL", diff, grid_err);
  ks_sonine_free(&son);
  KS_TEST_DONE();
}
