/* test_solver_stability.c — long runs to s = s_end (default 1000) on both
 * branches: alpha in {0.1, 0.5, 0.9, 0.99, 1} from T0 = 1e4 (cooling) and
 * T0 = T_low (heating), square initial data; asserts no failure, finite
 * state, mass and momentum errors <= 1e-10, and reports the negative values
 * (min phi / max phi and the negative mass), bounded by 1e-3.  A CVODE
 * failure (forced with max_steps = 3) must come back as a clear error.
 * Args: N s_end T_low. */
#include "kinsolve/ks_solver.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void one(int n, double send, double alpha, double T0, ks_init_kind kind) {
  ks_model m = ks_model_default();
  m.alpha = alpha;
  ks_grid g = {2, n, ks_solver_default_L(2, n)};
  ks_solver_options o;
  ks_solver_options_default(&g, &o);
  o.steady_tol = 0;
  ks_solver *S = NULL;
  KS_CHECK(ks_solver_create(&g, &m, &o, &S) == KS_OK, "create");
  if (!S) return;
  ks_init init = {.kind = kind};
  KS_CHECK(ks_solver_init(S, &init, T0, NULL, 0) == KS_OK, "init");
  ks_solver_state st0, st;
  ks_solver_get_state(S, &st0);
  ks_solver_stop why;
  double minphi = 0, negm = 0;
  int rc = 0;
  /* a few stops on the way to watch the negative values */
  for (double s = send / 8; s <= send * (1 + 1e-12) && !rc; s += send / 8) {
    rc = ks_solver_advance_s(S, s, &why);
    if (ks_solver_get_state(S, &st) == KS_OK) {
      minphi = fmin(minphi, st.min_phi);
      negm = fmax(negm, st.neg_mass);
    }
  }
  ks_solver_stats ss;
  ks_solver_get_stats(S, &ss);
  printf("   alpha=%-5g T0=%-6g %s: s=%g T=%.6g a2=%.5f a3=%.5f zeta=%.2e mass_err=%.1e "
         "mom=%.1e min_phi=%.2e neg_mass=%.2e steps=%ld rhs=%ld%s%s\n",
         alpha, T0, kind == KS_INIT_SQUARE ? "square" : "gauss ", st.s, st.T, st.a2, st.a3,
         st.zeta, st.mass_err, st.mom_err, minphi, negm, ss.steps, ss.rhs_evals,
         rc ? " ERROR: " : "", rc ? ks_solver_error(S) : "");
  KS_CHECK(rc == KS_OK, "alpha=%g T0=%g: run failed: %s", alpha, T0, ks_solver_error(S));
  KS_CHECK(isfinite(st.T) && st.T > 0 && fabs(st.s - send) < 1e-9 * send, "reached s_end");
  KS_CHECK(fabs(st.mass_err) <= 1e-10, "alpha=%g T0=%g mass error %.2e", alpha, T0, st.mass_err);
  KS_CHECK(st.mom_err <= 1e-10, "alpha=%g T0=%g momentum %.2e", alpha, T0, st.mom_err);
  KS_CHECK(minphi > -1e-3 && negm < 1e-3, "alpha=%g T0=%g negative values %.2e / %.2e", alpha,
           T0, minphi, negm);
  ks_solver_free(&S);
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int n = argc > 1 ? atoi(argv[1]) : 48;
  double send = argc > 2 ? atof(argv[2]) : 1000.0, Tlow = argc > 3 ? atof(argv[3]) : 10.0;
  const double alphas[] = {0.1, 0.5, 0.9, 0.99, 1.0};
  for (int i = 0; i < 5; i++) {
    one(n, send, alphas[i], 1e4, KS_INIT_GAUSS);
    one(n, send, alphas[i], Tlow, KS_INIT_GAUSS);
  }
  one(n, send, 0.8, 20.0, KS_INIT_SQUARE);
  /* a forced CVODE failure is a clear error, state kept */
  {
    ks_model m = ks_model_default();
    ks_grid g = {2, n, ks_solver_default_L(2, n)};
    ks_solver_options o;
    ks_solver_options_default(&g, &o);
    o.max_steps = 3;
    ks_solver *S = NULL;
    ks_solver_create(&g, &m, &o, &S);
    ks_init init = {.kind = KS_INIT_GAUSS};
    ks_solver_init(S, &init, 200.0, NULL, 0);
    ks_solver_stop why;
    int rc = ks_solver_advance_s(S, 50.0, &why);
    ks_solver_state st;
    ks_solver_get_state(S, &st);
    printf("   forced failure: rc=%d (%s) at s=%.3g: %s\n", rc, ks_strerror(rc), st.s,
           ks_solver_error(S));
    KS_CHECK(rc == KS_ECONV && strstr(ks_solver_error(S), "steps") && st.s > 0 && st.s < 50,
             "forced failure reported");
    ks_solver_free(&S);
  }
  KS_TEST_DONE();
}
