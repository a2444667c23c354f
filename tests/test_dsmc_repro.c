/* test_dsmc_repro.c — reproducibility: the same seed gives bitwise identical
 * results with 1, 2 and 3 threads (several blocks of trajectories, with
 * histograms), and a different seed gives different results.
 * g_e only sets the time scale: with g_e = 2 and tmax = 0.5 every time and
 * rate is the g_e = 1, tmax = 1 value times an exact power of two, so the
 * same seed must give bitwise the same T, a2, a3 and collision counts, and
 * s (which carries no g_e) exactly half. */
#include "kinsolve/ks_dsmc.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <stdlib.h>
#include <string.h>

#define NARR 12

static int run_ge(int threads, uint64_t seed, int dim, double ge, double tmax, double **out,
                  size_t *n) {
  ks_dsmc_options o = ks_dsmc_options_default();
  o.model.ge = ge;
  o.model.dim = dim;
  o.particles = 100;
  o.runs = 300; /* more than one block of trajectories */
  o.T0 = 10.0;
  o.tmax = tmax;
  o.nout = 5;
  o.seed = seed;
  o.threads = threads;
  o.init.kind = KS_INIT_SQUARE;
  o.hist_bins = 30;
  ks_dsmc *h = NULL;
  char msg[256] = "";
  if (ks_dsmc_create(&o, &h, msg, sizeof msg) != KS_OK) {
    fprintf(stderr, "create: %s\n", msg);
    return 1;
  }
  const ks_dsmc_results *r = NULL;
  int rc = ks_dsmc_run(h, &r, NULL, NULL);
  if (rc) {
    ks_dsmc_free(&h);
    return rc;
  }
  const int nt = r->nt, nb = r->hist_bins;
  *n = (size_t)nt * NARR + 2 * (size_t)nt * nb + 2;
  double *a = malloc(*n * sizeof *a);
  const double *arr[NARR] = {r->t,  r->T,     r->T_se, r->delta_star, r->a2, r->a2_se,
                             r->a3, r->a3_se, r->coll, r->coll_se,    r->s,  r->s_se};
  size_t q = 0;
  for (int j = 0; j < NARR; j++)
    for (int k = 0; k < nt; k++) a[q++] = arr[j][k];
  for (int k = 0; k < nt * nb; k++) a[q++] = r->hist[k];
  for (int k = 0; k < nt * nb; k++) a[q++] = r->hist_se[k];
  a[q++] = r->collisions;
  a[q++] = r->candidates;
  *out = a;
  ks_dsmc_free(&h);
  return 0;
}

static int run(int threads, uint64_t seed, int dim, double **out, size_t *n) {
  return run_ge(threads, seed, dim, 1.0, 1.0, out, n);
}

int main(void) {
  gsl_set_error_handler_off();
  for (int dim = 2; dim <= 3; dim++) {
    double *a1 = NULL, *a2 = NULL, *a3 = NULL, *b = NULL;
    size_t n1 = 0, n2 = 0, n3 = 0, nb = 0;
    KS_CHECK(run(1, 42, dim, &a1, &n1) == 0, "run 1 thread");
    KS_CHECK(run(2, 42, dim, &a2, &n2) == 0, "run 2 threads");
    KS_CHECK(run(3, 42, dim, &a3, &n3) == 0, "run 3 threads");
    KS_CHECK(run(2, 43, dim, &b, &nb) == 0, "run seed 43");
    if (a1 && a2 && a3 && b) {
      KS_CHECK(n1 == n2 && memcmp(a1, a2, n1 * sizeof *a1) == 0,
               "d=%d: 1 and 2 threads differ", dim);
      KS_CHECK(n1 == n3 && memcmp(a1, a3, n1 * sizeof *a1) == 0,
               "d=%d: 1 and 3 threads differ", dim);
      KS_CHECK(memcmp(a1, b, n1 * sizeof *a1) != 0, "d=%d: seeds 42 and 43 agree", dim);
      printf("d=%d: %zu values identical for 1, 2, 3 threads; %.0f collisions\n", dim, n1,
             a1[n1 - 2]);
    }
    free(a1);
    free(a2);
    free(a3);
    free(b);
  }
  for (int dim = 2; dim <= 3; dim++) {
    double *a = NULL, *b = NULL;
    size_t na = 0, nb = 0;
    KS_CHECK(run_ge(2, 7, dim, 1.0, 1.0, &a, &na) == 0, "run ge 1");
    KS_CHECK(run_ge(2, 7, dim, 2.0, 0.5, &b, &nb) == 0, "run ge 2");
    if (a && b && na == nb) {
      const size_t nt = 6;
      int same = 1, shalf = 1;
      for (size_t j = 1; j < 12; j++) /* all arrays but t (halved) and s, s_se */
        for (size_t k = 0; k < nt; k++) {
          const double x = a[j * nt + k], y = b[j * nt + k];
          if (j == 10 || j == 11) shalf &= (y == 0.5 * x);
          else same &= (x == y);
        }
      for (size_t q = 12 * nt; q < na; q++) same &= (a[q] == b[q]); /* histograms, counts */
      KS_CHECK(same, "d=%d: g_e = 2 is not the g_e = 1 run at half the time", dim);
      KS_CHECK(shalf, "d=%d: s with g_e = 2 is not exactly half", dim);
      printf("d=%d: g_e = 2 over tmax/2 reproduces g_e = 1 bitwise (s halved)\n", dim);
    }
    free(a);
    free(b);
  }
  KS_TEST_DONE();
}
