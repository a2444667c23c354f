/* test_solver_elastic.c — exactness check: with alpha = 1 and Delta = 0
 * (--hcs) the Gaussian pi^{-d/2} e^{-c^2} is an equilibrium of (3.5), so
 * T stays constant (issue: to 1e-10) and phi stays put; mass and momentum
 * are conserved.  Args: dim N L s_end. */
#include "kinsolve/ks_solver.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int dim = argc > 1 ? atoi(argv[1]) : 2, n = argc > 2 ? atoi(argv[2]) : 64;
  double L = argc > 3 ? atof(argv[3]) : 9.0, send = argc > 4 ? atof(argv[4]) : 20.0;
  ks_grid g = {dim, n, L};
  ks_model m = ks_model_default();
  m.dim = dim;
  m.alpha = 1.0;
  ks_solver_options o;
  ks_solver_options_default(&g, &o);
  o.method = KS_SOLVER_BDF;
  o.hcs = 1;
  o.steady_tol = 0;
  /* an exactness check: run at a tolerance whose integration error is below
     the 1e-10 target (measured at the default rtol = 1e-8: 1.6e-10, the
     accumulated error of Delta*; at 1e-10: 1.4e-11) */
  o.rtol = 1e-10;
  ks_solver *S = NULL;
  KS_CHECK(ks_solver_create(&g, &m, &o, &S) == KS_OK, "create");
  if (!S) KS_TEST_DONE();
  ks_init init = {.kind = KS_INIT_GAUSS};
  KS_CHECK(ks_solver_init(S, &init, 1.0) == KS_OK, "init");
  size_t np = ks_grid_size(&g);
  double *phi0 = malloc(np * sizeof(double)), pmax = 0;
  for (size_t i = 0; i < np; i++) pmax = fmax(pmax, phi0[i] = ks_solver_phi(S)[i]);
  ks_solver_stop why;
  int rc = ks_solver_advance_s(S, send, &why);
  KS_CHECK(rc == KS_OK, "advance: %s", ks_solver_error(S));
  ks_solver_state st;
  ks_solver_get_state(S, &st);
  double dev = 0;
  for (size_t i = 0; i < np; i++) dev = fmax(dev, fabs(ks_solver_phi(S)[i] - phi0[i]));
  printf("   d=%d N=%d L=%g s=%g: T/T0 - 1 = %.3e, zeta = %.3e, max|phi-phi0|/max phi = %.3e\n",
         dim, n, L, st.s, st.T - 1, st.zeta, dev / pmax);
  KS_CHECK_CLOSE("T(s_end)/T(0) - 1", st.T - 1.0, 0.0, 1e-10);
  KS_CHECK_CLOSE("a2 of the equilibrium", st.a2, 0.0, 1e-8);
  KS_CHECK_CLOSE("phi stays put (rel. max)", dev / pmax, 0.0, 1e-8);
  KS_CHECK_CLOSE("mass error", st.mass_err, 0.0, 1e-13);
  KS_CHECK_CLOSE("momentum", st.mom_err, 0.0, 1e-12);
  ks_solver_stats ss;
  ks_solver_get_stats(S, &ss);
  printf("   steps %ld, rhs evals %ld\n", ss.steps, ss.rhs_evals);
  free(phi0);
  ks_solver_free(&S);
  KS_TEST_DONE();
}
