/* test_solver_steady.c — steady state of (3.5): KINSOL Newton-Krylov
 * (ks_steady_solve) against long-time CVODE integration, grid convergence
 * of T_st and a2_st (N = 32, 48, 64; issue: N = 48 vs 64 to 1e-6 relative
 * in T_st and 1e-6 absolute in a2_st), and the Sonine steady state (3.15)
 * within 1% (alpha = 0.8, d = 2).  Args: list of N (default 32 48 64). */
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

static int steady_at(int n, double L, const ks_model *m, double T0, ks_steady_result *res,
                     ks_solver_state *integ) {
  ks_grid g = {m->dim, n, L};
  ks_solver_options o;
  ks_solver_options_default(&g, &o);
  o.method = KS_SOLVER_BDF;
  o.rtol = 1e-10;
  o.atol = 1e-13;
  o.steady_tol = 1e-10;
  ks_solver *S = NULL;
  if (ks_solver_create(&g, m, &o, &S)) return 1;
  ks_init init = {.kind = KS_INIT_GAUSS};
  int rc = ks_solver_init(S, &init, T0);
  if (!rc && integ) {
    /* long-time integration to |zeta| < 1e-10 */
    ks_solver_stop why = KS_SOLVER_REACHED;
    rc = ks_solver_advance_s(S, 400.0, &why);
    if (!rc) rc = ks_solver_get_state(S, integ);
    printf("   N=%d integration: stop %d at s=%.1f T=%.12g a2=%.10f zeta=%.2e\n", n, why,
           integ->s, integ->T, integ->a2, integ->zeta);
    KS_CHECK(why == KS_SOLVER_STEADY, "N=%d: integration reached steady state", n);
    rc |= ks_solver_init(S, &init, T0);
  }
  ks_steady_options so;
  ks_steady_options_default(&so);
  so.fnorm_tol = 1e-13;
  if (!rc) rc = ks_steady_solve(S, &so, res);
  if (rc) printf("   N=%d: %s\n", n, ks_solver_error(S));
  else
    printf("   N=%d KINSOL: T_st=%.12g Delta*_st=%.12f a2_st=%.10f a3_st=%.10f |F|=%.2e "
           "zeta=%.2e Newton %ld, GMRES %ld, F evals %ld\n",
           n, res->T, res->delta_star, res->a2, res->a3, res->res_norm, res->zeta_residual,
           res->newton_iters, res->lin_iters, res->func_evals);
  ks_solver_free(&S);
  return rc;
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int ns[8] = {32, 48, 64}, nn = 3;
  if (argc > 1) {
    nn = 0;
    for (int i = 1; i < argc && nn < 8; i++) ns[nn++] = atoi(argv[i]);
  }
  ks_model m = ks_model_default(); /* d = 2, alpha = 0.8 */
  ks_sonine *son = NULL;
  ks_sonine_steady sst;
  KS_CHECK(ks_sonine_create(&m, &son) == KS_OK && ks_sonine_steady_state(son, &sst) == KS_OK,
           "sonine");
  const double L = 0; /* 2 + 0.7 sqrt(N), the solver default in 2D */
  ks_steady_result r[8];
  for (int i = 0; i < nn; i++) {
    ks_solver_state integ;
    int rc = steady_at(ns[i], L > 0 ? L : (2.0 + 0.7 * sqrt((double)ns[i])), &m, sst.T_st, &r[i], i == nn - 1 ? &integ : NULL);
    KS_CHECK(rc == 0, "steady solve N=%d", ns[i]);
    if (rc) KS_TEST_DONE();
    char what[160];
    snprintf(what, sizeof what, "N=%d: zeta at the KINSOL solution", ns[i]);
    KS_CHECK_CLOSE(what, r[i].zeta_residual, 0.0, 1e-9);
    KS_CHECK_CLOSE("mass error", r[i].mass_err, 0.0, 1e-12);
    KS_CHECK_CLOSE("<c^2> - d/2", r[i].m2_err, 0.0, 1e-10);
    if (i == nn - 1) {
      /* on the finest grid; the integration's remaining relaxation: |zeta| T / lambda, lambda ~ 0.25 */
      double tol = 1e-6 + fabs(integ.zeta) * integ.T / 0.2;
      snprintf(what, sizeof what, "N=%d: KINSOL T_st vs long-time integration (rel)", ns[i]);
      KS_CHECK_CLOSE(what, r[i].T / integ.T - 1, 0.0, tol);
      snprintf(what, sizeof what, "N=%d: KINSOL a2_st vs long-time integration", ns[i]);
      KS_CHECK_CLOSE(what, r[i].a2, integ.a2, 1e-6);
    }
    snprintf(what, sizeof what, "N=%d: T_st vs Sonine T_st=%.6g (rel, issue: < 1%%)", ns[i],
             sst.T_st);
    KS_CHECK_CLOSE(what, r[i].T / sst.T_st - 1, 0.0, 0.01);
    printf("   N=%d: a2_st %.6f vs Sonine %.6f; Delta*_st %.7f vs Sonine %.7f (Gaussian %.7f)\n",
           ns[i], r[i].a2, sst.a2_st, r[i].delta_star, sst.delta_star_st,
           sst.delta_star_st_gauss);
  }
  /* grid convergence against the finest grid */
  int f = nn - 1;
  for (int i = 0; i < f; i++)
    printf("   |T_st(N=%d) - T_st(N=%d)|/T = %.3e, |a2_st diff| = %.3e\n", ns[i], ns[f],
           fabs(r[i].T / r[f].T - 1), fabs(r[i].a2 - r[f].a2));
  if (nn >= 3) {
    double e0 = fabs(r[0].T / r[f].T - 1), e1 = fabs(r[f - 1].T / r[f].T - 1);
    printf("   observed geometric rate of T_st: %.3g per point (N %d -> %d)\n",
           log(e0 / fmax(e1, 1e-16)) / (ns[f - 1] - ns[0]), ns[0], ns[f - 1]);
    char what[160];
    snprintf(what, sizeof what, "T_st N=%d vs N=%d (rel)", ns[f - 1], ns[f]);
    KS_CHECK_CLOSE(what, r[f - 1].T / r[f].T - 1, 0.0, 1e-6);
    snprintf(what, sizeof what, "a2_st N=%d vs N=%d", ns[f - 1], ns[f]);
    KS_CHECK_CLOSE(what, r[f - 1].a2, r[f].a2, 1e-6);
  }
  ks_sonine_free(&son);
  KS_TEST_DONE();
}
