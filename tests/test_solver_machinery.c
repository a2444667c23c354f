/* test_solver_machinery.c — the CVODE machinery of the solver against exact
 * answers, with a test-only relaxation term in place of the collision
 * operator: J = nu (M_theta - phi), M_theta the Gaussian with the mass of phi and
 * <c^2> = d theta/2 and theta = 1 + k (Delta* - D0).  Then zeta = nu (1 - theta)
 * exactly while <c^2> = d/2, so Delta*(s) obeys the logistic law
 *   1/Delta* - 1/D0 = (1/Delta*_0 - 1/D0) exp(-nu k D0 s / 2),
 * (nu = 4, k = 0.5: the cooling drift would leave a power-law tail
 * phi ~ c^-(d + 2 nu/zeta) at the box edge if zeta/nu were not small),
 * with t(s) = int Delta* ds in closed form.  Checks: Delta*(s), t(s) at
 * root-found output times, mass conservation, <c^2> = d/2, the spectral
 * drift div(c phi) of a Gaussian = (d - 2 c^2) phi, both branches
 * (heating Delta*_0 > D0 and cooling Delta*_0 < D0), Adams and BDF. */
#include "kinsolve/ks_solver.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdlib.h>

typedef struct {
  ks_grid g;
  double k, D0, nu;
  double *c2;
} relax;

static int relax_term(void *ctx, const double *phi, double dstar, double *J) {
  relax *R = ctx;
  size_t np = ks_grid_size(&R->g);
  double th = 1.0 + R->k * (dstar - R->D0);
  if (!(th > 0)) return KS_ENUMERIC;
  double sum = 0, mass = 0;
  for (size_t i = 0; i < np; i++) {
    sum += (J[i] = exp(-R->c2[i] / th));
    mass += phi[i];
  }
  double norm = mass / sum; /* same grid mass as phi: conserves mass identically */
  for (size_t i = 0; i < np; i++) J[i] = R->nu * (norm * J[i] - phi[i]);
  return KS_OK;
}

static double exact_u(const relax *R, double D_init, double s) {
  return 1.0 / R->D0 + (1.0 / D_init - 1.0 / R->D0) * exp(-R->nu * R->k * R->D0 * s / 2);
}
static double exact_t(const relax *R, double D_init, double s) {
  double r = R->nu * R->k * R->D0 / 2, B = 1.0 / D_init - 1.0 / R->D0;
  return R->D0 * (s + log((1.0 / R->D0 + B * exp(-r * s)) / (1.0 / R->D0 + B)) / r);
}

static void run(int dim, int n, ks_solver_method meth, double T0, double dtol, double tol) {
  ks_grid g = {dim, n, 6.0};
  ks_model m = ks_model_default();
  m.dim = dim;
  relax R = {g, 0.5, 0.3, 4.0, NULL};
  size_t np = ks_grid_size(&g);
  R.c2 = malloc(np * sizeof(double));
  for (size_t i = 0; i < np; i++) {
    size_t q = i;
    R.c2[i] = 0;
    for (int b = 0; b < dim; b++) {
      double c = ks_grid_coord(&g, (int)(q % (size_t)n));
      q /= (size_t)n;
      R.c2[i] += c * c;
    }
  }
  ks_solver_options o;
  ks_solver_options_default(&g, &o);
  o.method = meth;
  o.rtol = 1e-10;
  o.atol = 1e-14;
  o.steady_tol = 0;
  o.filter_order = 0;
  o.collision_fn = relax_term;
  o.collision_ctx = &R;
  ks_solver *S = NULL;
  KS_CHECK(ks_solver_create(&g, &m, &o, &S) == KS_OK, "create");
  if (!S) return;
  ks_init init = {.kind = KS_INIT_GAUSS};
  KS_CHECK(ks_solver_init(S, &init, T0) == KS_OK, "init: %s", ks_solver_error(S));
  double Di = ks_delta_star_from_T(T0);
  char what[128];
  /* drift of the Gaussian */
  double *D = malloc(np * sizeof(double));
  const double *phi = ks_solver_phi(S);
  double derr = 0, pmax = 0;
  ks_solver_drift(S, phi, D);
  for (size_t i = 0; i < np; i++) {
    derr = fmax(derr, fabs(D[i] - (dim - 2 * R.c2[i]) * phi[i]));
    pmax = fmax(pmax, phi[i]);
  }
  snprintf(what, sizeof what, "d=%d n=%d drift of Gaussian vs (d-2c^2)phi, rel. max", dim, n);
  KS_CHECK_CLOSE(what, derr / pmax, 0.0, dtol);
  free(D);
  /* outputs at physical times (root finding) then at s */
  double tmax = exact_t(&R, Di, 10.0);
  for (int k = 1; k <= 4; k++) {
    ks_solver_stop why;
    double tk = tmax * k / 4;
    int rc = ks_solver_advance_t(S, tk, &why);
    KS_CHECK(rc == KS_OK && why == KS_SOLVER_REACHED, "advance_t: %s", ks_solver_error(S));
    ks_solver_state st;
    ks_solver_get_state(S, &st);
    snprintf(what, sizeof what, "%s T0=%g t=%.4g: t hit exactly", meth ? "BDF" : "Adams", T0, tk);
    KS_CHECK_CLOSE(what, st.t, tk, 1e-12 * tk);
    snprintf(what, sizeof what, "%s T0=%g: t(s) vs closed form (rel)", meth ? "BDF" : "Adams", T0);
    KS_CHECK_CLOSE(what, exact_t(&R, Di, st.s) / st.t - 1, 0.0, tol);
    snprintf(what, sizeof what, "%s T0=%g s=%.4g: Delta* vs logistic (rel)", meth ? "BDF" : "Adams",
             T0, st.s);
    KS_CHECK_CLOSE(what, st.delta_star * exact_u(&R, Di, st.s) - 1, 0.0, tol);
    KS_CHECK_CLOSE("mass error", st.mass_err, 0.0, 1e-13);
    KS_CHECK_CLOSE("<c^2> - d/2", st.m2_err, 0.0, 0.1 * tol);
  }
  ks_solver_stats stt;
  ks_solver_get_stats(S, &stt);
  printf("   stats: steps %ld rhs %ld collision %ld nonlin %ld lin %ld roots %ld\n", stt.steps,
         stt.rhs_evals, stt.collision_evals, stt.nonlin_iters, stt.lin_iters, stt.roots);
  KS_CHECK(stt.roots == 4, "4 roots, got %ld", stt.roots);
  ks_solver_free(&S);
  KS_CHECK(S == NULL, "free sets NULL");
  free(R.c2);
}

int main(void) {
  gsl_set_error_handler_off();
  /* D0 = 0.3 <-> T = 5.56: T0 = 1 heats, T0 = 50 cools */
  /* tolerances: 2D N = 64 resolves the Gaussian to round-off; 3D N = 32
     (h = 0.375) leaves a drift error ~1e-7 */
  run(2, 64, KS_SOLVER_ADAMS, 1.0, 1e-12, 1e-7);
  run(2, 64, KS_SOLVER_ADAMS, 50.0, 1e-12, 1e-7);
  run(2, 64, KS_SOLVER_BDF, 1.0, 1e-12, 1e-7);
  run(3, 32, KS_SOLVER_ADAMS, 50.0, 3e-6, 2e-6);
  KS_TEST_DONE();
}
