/* test_dsmc_init.c — initial states of the DSMC (shared ks_init spec):
 * gauss, square, bigauss and sonine:A2 in d = 2, 3 (sonine: also a3(0) = 0,
 * exact for phi_M (1 + A2 S2), with the same tolerance as a2).  At t = 0 the pooled a2 must equal
 * the exact ks_init_a2 (0, -6/(5(d+2)), (2 sum T_i^2 + d^2)/(d(d+2)) - 1)
 * within 3 standard errors plus 2/N (momentum removal shifts <|v-V|^4> at
 * O(1/N)); <T(0)> = T0 within 3 standard errors; with rescale_T0 every
 * trajectory starts at T0 exactly (round-off). */
#include "kinsolve/ks_dsmc.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <math.h>

static void one(int d, const char *spec, int rescale) {
  ks_dsmc_options o = ks_dsmc_options_default();
  o.model.dim = d;
  o.particles = 4000;
  o.runs = 100;
  o.T0 = 7.0;
  o.tmax = 1e-9;
  o.nout = 1;
  o.seed = 31;
  o.threads = 2;
  o.rescale_T0 = rescale;
  char msg[256] = "";
  KS_CHECK(ks_init_parse(spec, d, &o.init, msg, sizeof msg) == KS_OK, "parse %s: %s", spec, msg);
  ks_dsmc *h = NULL;
  const ks_dsmc_results *r = NULL;
  if (ks_dsmc_create(&o, &h, msg, sizeof msg) || ks_dsmc_run(h, &r, NULL, NULL)) {
    KS_CHECK(0, "run %s failed: %s", spec, msg);
    ks_dsmc_free(&h);
    return;
  }
  char what[128];
  const double a2x = ks_init_a2(&o.init, d);
  snprintf(what, sizeof what, "d=%d %s%s: a2(0) vs exact", d, spec, rescale ? " (rescaled)" : "");
  KS_CHECK_CLOSE(what, r->a2[0], a2x, 3 * r->a2_se[0] + 2.0 / o.particles);
  if (o.init.kind == KS_INIT_SONINE) {
    snprintf(what, sizeof what, "d=%d %s: a3(0) vs 0", d, spec);
    KS_CHECK_CLOSE(what, r->a3[0], 0.0, 3 * r->a3_se[0] + 2.0 / o.particles);
  }
  snprintf(what, sizeof what, "d=%d %s%s: T(0) vs T0", d, spec, rescale ? " (rescaled)" : "");
  KS_CHECK_CLOSE(what, r->T[0], o.T0, rescale ? 1e-12 * o.T0 : 3 * r->T_se[0]);
  if (rescale) KS_CHECK(r->T_se[0] < 1e-12 * o.T0, "rescaled T_se(0) = %g", r->T_se[0]);
  ks_dsmc_free(&h);
}

int main(void) {
  gsl_set_error_handler_off();
  for (int d = 2; d <= 3; d++) {
    one(d, "gauss", 0);
    one(d, "square", 0);
    one(d, d == 2 ? "bigauss:1.5,0.5" : "bigauss:2,0.5,0.5", 0);
    one(d, "square", 1);
    one(d, "sonine:0.4", 0);
    one(d, d == 2 ? "sonine:1" : "sonine:0.8", 0); /* the largest A2: phi vanishes on a shell */
  }
  KS_TEST_DONE();
}
