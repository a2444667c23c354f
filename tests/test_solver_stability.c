/* test_solver_stability.c — long runs to s = s_end (default 1000) on both
 * branches: alpha in {0.1, 0.5, 0.9, 0.99, 1} from T0 = 1e4 (cooling) and
 * T0 = T_low (heating), square initial data; asserts no failure, finite
 * state, mass and momentum errors <= 1e-10, and reports the negative values
 * (min phi / max phi and the negative mass), bounded by 1e-3.  A CVODE
 * failure (forced with max_steps = 3) must come back as a clear error.
 * Args: N s_end T_low [alpha ... | square | fail] (default: all). */
#include "kinsolve/ks_solver.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* Final state of one run (for the cross-branch comparison). */
static ks_solver_state one(int n, double send, double alpha, double T0, ks_init_kind kind) {
  ks_model m = ks_model_default();
  m.alpha = alpha;
  ks_grid g = {2, n, ks_solver_default_L(2, n)};
  ks_solver_options o;
  ks_solver_options_default(&g, &o);
  o.steady_tol = 0;
  /* the full operator: these long runs pin its stability; the reduced one
     leaves more mass at the edge on s = 1000 heating runs (docs/solver.md) */
  o.collision.symmetry = KS_SYM_NONE;
  ks_solver *S = NULL;
  ks_solver_state st0, st;
  memset(&st, 0, sizeof st);
  KS_CHECK(ks_solver_create(&g, &m, &o, &S) == KS_OK, "create");
  if (!S) return st;
  ks_init init = {.kind = kind};
  KS_CHECK(ks_solver_init(S, &init, T0) == KS_OK, "init");
  ks_solver_get_state(S, &st0);
  ks_solver_stop why;
  double minphi = 0, negm = 0, tail = 0;
  int rc = 0;
  /* a few stops on the way to watch the negative values */
  for (double s = send / 8; s <= send * (1 + 1e-12) && !rc; s += send / 8) {
    rc = ks_solver_advance_s(S, s, &why);
    if (ks_solver_get_state(S, &st) == KS_OK) {
      minphi = fmin(minphi, st.min_phi);
      negm = fmax(negm, st.neg_mass);
      tail = fmax(tail, st.tail_mass);
    }
  }
  ks_solver_stats ss;
  ks_solver_get_stats(S, &ss);
  printf("   alpha=%-5g T0=%-6g %s: s=%g T=%.6g a2=%.5f a3=%.5f zeta=%.2e mass_err=%.1e "
         "mom=%.1e min_phi=%.2e neg_mass=%.2e tail=%.1e steps=%ld rhs=%ld%s%s\n",
         alpha, T0, kind == KS_INIT_SQUARE ? "square" : "gauss ", st.s, st.T, st.a2, st.a3,
         st.zeta, st.mass_err, st.mom_err, minphi, negm, tail, ss.steps, ss.rhs_evals,
         rc ? " ERROR: " : "", rc ? ks_solver_error(S) : "");
  KS_CHECK(rc == KS_OK, "alpha=%g T0=%g: run failed: %s", alpha, T0, ks_solver_error(S));
  KS_CHECK(isfinite(st.T) && st.T > 0 && fabs(st.s - send) < 1e-9 * send, "reached s_end");
  KS_CHECK(fabs(st.mass_err) <= 1e-10, "alpha=%g T0=%g mass error %.2e", alpha, T0, st.mass_err);
  KS_CHECK(st.mom_err <= 1e-10, "alpha=%g T0=%g momentum %.2e", alpha, T0, st.mom_err);
  KS_CHECK(minphi > -1e-3 && negm < 1e-3, "alpha=%g T0=%g negative values %.2e / %.2e", alpha,
           T0, minphi, negm);
  /* the box must hold the steady tails; at alpha = 0.1 the N = 48 box does
     not (edge mass 1.7e-7, measured), which the solver reports as a warning */
  if (alpha >= 0.5)
    KS_CHECK(st.tail_mass <= KS_SOLVER_TAIL_WARN, "alpha=%g T0=%g edge mass %.2e at the end",
             alpha, T0, st.tail_mass);
  ks_solver_free(&S);
  return st;
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int n = argc > 1 ? atoi(argv[1]) : 48;
  double send = argc > 2 ? atof(argv[2]) : 1000.0, Tlow = argc > 3 ? atof(argv[3]) : 10.0;
  double alphas[8] = {0.1, 0.5, 0.9, 0.99, 1.0};
  int na = 5, do_square = 1, do_fail = 1;
  if (argc > 4) {
    na = do_square = do_fail = 0;
    for (int k = 4; k < argc && na < 8; k++) {
      if (!strcmp(argv[k], "square")) do_square = 1;
      else if (!strcmp(argv[k], "fail")) do_fail = 1;
      else alphas[na++] = atof(argv[k]);
    }
  }
  for (int i = 0; i < na; i++) {
    ks_solver_state c = one(n, send, alphas[i], 1e4, KS_INIT_GAUSS);
    ks_solver_state h = one(n, send, alphas[i], Tlow, KS_INIT_GAUSS);
    if (alphas[i] < 1) {
      /* one attractor: both branches end at the same steady state, up to the
         remaining relaxation (slowest at alpha = 0.99, lambda ~ 0.0125) */
      double tol = alphas[i] < 0.95 ? 1e-6 : 2e-5;
      KS_CHECK(fabs(c.T - h.T) <= tol * c.T && fabs(c.a2 - h.a2) <= tol,
               "alpha=%g: cooling and heating ends differ: T %.9g vs %.9g, a2 %.8f vs %.8f",
               alphas[i], c.T, h.T, c.a2, h.a2);
    } else {
      /* alpha = 1 heats forever; the scaled state tends to the Maxwellian */
      KS_CHECK(fabs(c.a2) < 1e-3 && fabs(h.a2) < 1e-3 && h.T > 1e5,
               "alpha=1: a2 %.2e / %.2e, T %.3g", c.a2, h.a2, h.T);
    }
  }
  if (do_square) {
    /* square start (discontinuous) against the direct KINSOL steady state */
    ks_solver_state sq = one(n, send, 0.8, 20.0, KS_INIT_SQUARE);
    ks_model m = ks_model_default();
    ks_grid g = {2, n, ks_solver_default_L(2, n)};
    ks_solver_options o;
    ks_solver_options_default(&g, &o);
    ks_solver *S = NULL;
    ks_solver_create(&g, &m, &o, &S);
    ks_init init = {.kind = KS_INIT_GAUSS};
    ks_solver_init(S, &init, 20.0);
    ks_steady_options so;
    ks_steady_options_default(&so);
    ks_steady_result sr;
    int rc = ks_steady_solve(S, &so, &sr);
    printf("   KINSOL steady: T=%.9g a2=%.8f (square run: %.9g, %.8f)\n", sr.T, sr.a2, sq.T,
           sq.a2);
    KS_CHECK(rc == KS_OK && fabs(sq.T - sr.T) <= 1e-6 * sr.T && fabs(sq.a2 - sr.a2) <= 1e-6,
             "square start vs KINSOL: T %.9g vs %.9g, a2 %.8f vs %.8f", sq.T, sr.T, sq.a2,
             sr.a2);
    ks_solver_free(&S);
  }
  /* a forced CVODE failure is a clear error, state kept */
  if (do_fail) {
    ks_model m = ks_model_default();
    ks_grid g = {2, n, ks_solver_default_L(2, n)};
    ks_solver_options o;
    ks_solver_options_default(&g, &o);
    o.max_steps = 3;
    ks_solver *S = NULL;
    ks_solver_create(&g, &m, &o, &S);
    ks_init init = {.kind = KS_INIT_GAUSS};
    ks_solver_init(S, &init, 200.0);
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
