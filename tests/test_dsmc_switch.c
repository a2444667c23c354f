/* test_dsmc_switch.c — the alpha switch of the DSMC (Kovacs protocol):
 *  - a switch after tmax changes nothing, bit for bit (the break point is
 *    never inside the run);
 *  - a switch at t = 1e-12 to alpha2 is, in law, a run at alpha2 from the
 *    start: T and a2 at t = 1 agree within 4 combined standard errors
 *    (independent seeds; 4 sigma: false alarm 6e-5 per comparison);
 *  - a switch alpha -> alpha at mid-run is, in law, no switch (the same
 *    process, segmented differently): same 4 sigma criterion;
 *  - bad switch values are refused naming the field. */
#include "kinsolve/ks_dsmc.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>
#include <string.h>

static ks_dsmc_options base(void) {
  ks_dsmc_options o = ks_dsmc_options_default();
  o.particles = 500;
  o.runs = 400;
  o.T0 = 50.0;
  o.tmax = 1.0;
  o.nout = 4;
  o.threads = 2;
  return o;
}

static int run(const ks_dsmc_options *o, double *T, double *Tse, double *a2, double *a2se) {
  ks_dsmc *h = NULL;
  const ks_dsmc_results *r = NULL;
  char msg[256];
  int rc = ks_dsmc_create(o, &h, msg, sizeof msg);
  if (!rc) rc = ks_dsmc_run(h, &r, NULL, NULL);
  if (!rc)
    for (int i = 0; i < r->nt; i++) {
      T[i] = r->T[i];
      Tse[i] = r->T_se[i];
      a2[i] = r->a2[i];
      a2se[i] = r->a2_se[i];
    }
  ks_dsmc_free(&h);
  return rc;
}

static void same_law(const char *what, const ks_dsmc_options *a, const ks_dsmc_options *b) {
  double T1[5], s1[5], A1[5], q1[5], T2[5], s2[5], A2[5], q2[5];
  KS_CHECK(run(a, T1, s1, A1, q1) == KS_OK && run(b, T2, s2, A2, q2) == KS_OK, "%s: runs", what);
  char w[160];
  snprintf(w, sizeof w, "%s: T(1)", what);
  KS_CHECK_CLOSE(w, T1[4], T2[4], 4 * hypot(s1[4], s2[4]));
  snprintf(w, sizeof w, "%s: a2(1)", what);
  KS_CHECK_CLOSE(w, A1[4], A2[4], 4 * hypot(q1[4], q2[4]));
}

int main(void) {
  gsl_set_error_handler_off();
  /* after tmax: bitwise */
  ks_dsmc_options a = base(), b = base();
  b.t_switch = 2.0;
  b.alpha_switch = 0.3;
  double T1[5], s1[5], A1[5], q1[5], T2[5], s2[5], A2[5], q2[5];
  KS_CHECK(run(&a, T1, s1, A1, q1) == KS_OK && run(&b, T2, s2, A2, q2) == KS_OK, "runs");
  KS_CHECK(!memcmp(T1, T2, sizeof T1) && !memcmp(A1, A2, sizeof A1), "switch after tmax: not bitwise equal");

  /* at t = 1e-12 to alpha 0.5 == alpha 0.5 throughout */
  a = base();
  a.model.alpha = 0.5;
  a.seed = 11;
  b = base();
  b.t_switch = 1e-12;
  b.alpha_switch = 0.5;
  b.seed = 12;
  same_law("switch at 0 to 0.5", &a, &b);

  /* alpha -> alpha at t = 0.37 == no switch */
  a = base();
  a.seed = 21;
  b = base();
  b.t_switch = 0.37;
  b.alpha_switch = b.model.alpha;
  b.seed = 22;
  same_law("switch 0.8 -> 0.8", &a, &b);

  /* refusals */
  char msg[256];
  b = base();
  b.t_switch = 0.5;
  b.alpha_switch = 0.0;
  KS_CHECK(ks_dsmc_options_check(&b, msg, sizeof msg) == KS_EINVAL && !strncmp(msg, "alpha_switch = 0", 16),
           "alpha_switch 0: '%s'", msg);
  b.t_switch = -1;
  KS_CHECK(ks_dsmc_options_check(&b, msg, sizeof msg) == KS_EINVAL && !strncmp(msg, "t_switch = -1", 13),
           "t_switch -1: '%s'", msg);
  KS_TEST_DONE();
}
