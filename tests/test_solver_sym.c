/* test_solver_sym.c — a solver run with the symmetry-reduced collision
 * operator (options.collision.symmetry = auto, resolved from the initial
 * state) against the same run with the full operator (none): T(s) and
 * a2(s) must agree to the integrator tolerance.  The two right-hand sides
 * differ only by round-off (test_collision_sym: <= 1e-14 of max|J|), so the
 * difference is what CVODE's error control lets through: tolerance
 * 20 rtol relative on T and 20 rtol absolute on a2 (|a2| < 0.1), with
 * rtol = 1e-8.  Also: the group resolved for each state, and the refusal
 * of an explicit group the state lacks.  Args: dim N s_end. */
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_solver.h"
#include "ks_test.h"

#include <fftw3.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define NS 8
static double rtol = 1e-8;

static int run(const ks_grid *g, const ks_model *m, const ks_init *init, double T0, int sym, double send,
               double *T, double *a2, int *group, int *order, double *sec) {
  ks_solver_options o;
  ks_solver_options_default(g, &o);
  o.rtol = rtol;
  o.steady_tol = 0;
  o.collision.symmetry = sym;
  o.collision.fftw_flags = FFTW_ESTIMATE;
  ks_solver *S = NULL;
  int rc = ks_solver_create(g, m, &o, &S);
  if (!rc) rc = ks_solver_init(S, init, T0);
  if (rc) {
    KS_CHECK(0, "create/init: %s %s", ks_strerror(rc), S ? ks_solver_error(S) : "");
    ks_solver_free(&S);
    return rc;
  }
  ks_collision_symmetry(ks_solver_collision(S), group, order, NULL);
  if (sym == KS_SYM_AUTO) { /* the group must be the one measured on the corrected state */
    int det = ks_grid_symmetry_detect(g, ks_solver_phi(S), 1e-12, NULL, NULL);
    double af = ks_grid_asymmetry(g, ks_solver_phi(S), KS_SYM_FULL);
    printf("  initial state: detected %s (full-group asymmetry %.2e)\n", ks_symmetry_name(det), af);
    /* the operator's group is the detected one within the symmetry of the direction set
       (3D product set: reflections and x<->y, order 16, labelled reflect) */
    int eo = det == KS_SYM_NONE ? 1 : det == KS_SYM_REFLECT ? 1 << g->dim : (g->dim == 2 ? 8 : 16);
    KS_CHECK(*order == eo, "group order %d != %d expected for detected %s", *order, eo, ks_symmetry_name(det));
  }
  double t0 = ks_wall_seconds();
  for (int k = 0; k < NS && !rc; k++) {
    ks_solver_stop why;
    rc = ks_solver_advance_s(S, send * (k + 1) / NS, &why);
    ks_solver_state st;
    ks_solver_get_state(S, &st);
    T[k] = st.T;
    a2[k] = st.a2;
  }
  *sec = ks_wall_seconds() - t0;
  KS_CHECK(rc == KS_OK, "advance: %s", ks_solver_error(S));
  ks_solver_free(&S);
  return rc;
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  const int d = argc > 1 ? atoi(argv[1]) : 2, N = argc > 2 ? atoi(argv[2]) : 32;
  const double send = argc > 3 ? atof(argv[3]) : 4.0;
  if (argc > 4) rtol = atof(argv[4]);
  ks_grid g = {d, N, ks_solver_default_L(d, N)};
  ks_model m = ks_model_default();
  m.dim = d;
  m.alpha = 0.8;
  /* d = 2 at N = 48 (asserted); other grids report what they resolve.
     square: the solver's filtered start has ringing on the seam plane c = -L,
     whose momentum correction (c_i g0 terms) breaks the reflections at ~1e-3:
     measured, so the full operator is kept */
  const char *specs[3] = {"gauss", "square", d == 2 ? "bigauss:1.5,0.5" : "bigauss:1.5,0.5,1"};
  const int want[3] = {KS_SYM_FULL, KS_SYM_NONE, KS_SYM_REFLECT};
  for (int i = 0; i < 3; i++) {
    ks_init init;
    char msg[128];
    KS_CHECK(ks_init_parse(specs[i], d, &init, msg, sizeof msg) == KS_OK, "parse %s", specs[i]);
    double T0[NS], a0[NS], T1[NS], a1[NS], t0, t1;
    int g0, g1, o0, o1;
    /* the reduced run first; when it resolves to none both runs would be the same */
    if (run(&g, &m, &init, 5.0, KS_SYM_AUTO, send, T1, a1, &g1, &o1, &t1)) continue;
    if (d == 2) KS_CHECK(g1 == want[i], "%s: group %s", specs[i], ks_symmetry_name(g1));
    if (g1 == KS_SYM_NONE) continue;
    if (run(&g, &m, &init, 5.0, KS_SYM_NONE, send, T0, a0, &g0, &o0, &t0)) continue;
    printf("%s: full operator (group %s) %.2f s, reduced (group %s, order %d) %.2f s\n", specs[i],
           ks_symmetry_name(g0), t0, ks_symmetry_name(g1), o1, t1);
    KS_CHECK(g0 == KS_SYM_NONE, "%s: group of the full run %s", specs[i], ks_symmetry_name(g0));
    double eT = 0, ea = 0;
    for (int k = 0; k < NS; k++) {
      eT = fmax(eT, fabs(T1[k] - T0[k]) / T0[k]);
      ea = fmax(ea, fabs(a1[k] - a0[k]));
    }
    printf("%s: T(s_end) %.12g, a2(s_end) %.8g\n", specs[i], T0[NS - 1], a0[NS - 1]);
    char what[128];
    snprintf(what, sizeof what, "%s: max_s |T_red - T|/T", specs[i]);
    KS_CHECK_CLOSE(what, eT, 0.0, 20e-8);
    snprintf(what, sizeof what, "%s: max_s |a2_red - a2|", specs[i]);
    KS_CHECK_CLOSE(what, ea, 0.0, 20e-8);
  }
  /* an explicit group the state lacks is refused, with the measured asymmetry */
  {
    ks_init init;
    char msg[256] = "";
    ks_init_parse(specs[2], d, &init, msg, sizeof msg);
    ks_solver_options o;
    ks_solver_options_default(&g, &o);
    o.collision.symmetry = KS_SYM_FULL;
    o.collision.fftw_flags = FFTW_ESTIMATE;
    ks_solver *S = NULL;
    int rc = ks_solver_create(&g, &m, &o, &S);
    if (!rc) rc = ks_solver_init(S, &init, 5.0);
    if (S) snprintf(msg, sizeof msg, "%s", ks_solver_error(S));
    printf("bigauss with symmetry full: %s (%s)\n", ks_strerror(rc), msg);
    KS_CHECK(rc == KS_EINVAL && strstr(msg, "asymmetry"), "refusal");
    ks_solver_free(&S);
  }
  KS_TEST_DONE();
}
