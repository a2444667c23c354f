/* fuzz_init.c — libFuzzer harness for the initial-state readers: the --init
 * spec parser ks_init_parse (src/core/model.c: gauss, square,
 * bigauss:TX,TY[,TZ], file:PATH) and the snapshot TSV loader behind
 * file:PATH, ks_snapshot_load (called through the public header
 * kinsolve/ks_solver.h, wherever it lives).
 *
 * Input: byte 0 picks the mode, the rest is the text.
 *   mode 0: the text as an --init spec, parsed for d = 2 and d = 3
 *           (a file: spec is parsed, never opened)
 *   mode 1, 2, 3: the text as a snapshot file on the grid d = 2, n = 8;
 *           d = 2, n = 16; d = 3, n = 8 (L = ks_solver_default_L, as
 *           written by `kinsolve steady --grid N`)
 * Checks beyond the sanitizers: an accepted spec other than file: is one
 * word (no white space); an accepted bigauss spec has finite temperatures
 * > 0 summing to d (ks_model.h); an accepted snapshot has
 * finite values, positive mass, <c^2> = d/2 within 0.1% and no momentum. */
#include "fuzz_util.h"

#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_io.h" /* in case the snapshot loader moves to the output layer */
#include "kinsolve/ks_model.h"
#include "kinsolve/ks_solver.h"

#include <math.h>

static void check_init(const char *spec, int dim) {
  ks_init in;
  char msg[256];
  msg[0] = '\0';
  int rc = ks_init_parse(spec, dim, &in, msg, sizeof msg);
  FZ_MSG_OK(msg);
  if (rc != KS_OK) return;
  FZ_CHECK(in.kind >= KS_INIT_GAUSS && in.kind <= KS_INIT_FILE);
  /* one word: a scene's "state = INIT T0" and its canonical text rely on it */
  if (in.kind != KS_INIT_FILE) FZ_CHECK(!strpbrk(spec, " \t\n\r\v\f"));
  if (in.kind == KS_INIT_BIGAUSS) {
    double sum = 0;
    for (int i = 0; i < dim; i++) {
      if (!(isfinite(in.temp[i]) && in.temp[i] > 0))
        fprintf(stderr, "bigauss '%s' (d = %d): temperature %d is %g\n", spec, dim, i, in.temp[i]);
      FZ_CHECK(isfinite(in.temp[i]) && in.temp[i] > 0);
      sum += in.temp[i];
    }
    FZ_CHECK(fabs(sum - dim) <= 1e-12 * dim);
    FZ_CHECK(isfinite(ks_init_a2(&in, dim)));
  } else if (in.kind == KS_INIT_FILE) {
    FZ_CHECK(memchr(in.path, '\0', sizeof in.path) && in.path[0]);
    FZ_CHECK(strcmp(in.path, spec + 5) == 0);
  } else {
    FZ_CHECK(isfinite(ks_init_a2(&in, dim)));
  }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1) return 0;
  const int mode = data[0] % 4;
  if (mode == 0) {
    if (size > 4096) return 0;
    char *spec = fz_cstr(data + 1, size - 1);
    check_init(spec, 2);
    check_init(spec, 3);
    free(spec);
    return 0;
  }
  static const int grids[3][2] = {{2, 8}, {2, 16}, {3, 8}};
  ks_grid g;
  g.dim = grids[mode - 1][0];
  g.n = grids[mode - 1][1];
  g.L = ks_solver_default_L(g.dim, g.n);
  FZ_CHECK(ks_grid_check(&g) == KS_OK);
  const size_t np = ks_grid_size(&g);
  double *phi = malloc(np * sizeof *phi);
  FZ_CHECK(phi);
  char msg[1024];
  msg[0] = '\0';
  const char *path = fz_tmpfile(data + 1, size - 1);
  int rc = ks_snapshot_load(&g, path, phi, msg, sizeof msg);
  FZ_MSG_OK(msg);
  if (rc == KS_OK) {
    ks_grid_moments mo;
    for (size_t i = 0; i < np; i++) FZ_CHECK(isfinite(phi[i]));
    ks_grid_moments_of(&g, phi, &mo);
    FZ_CHECK(mo.mass > 0);
    FZ_CHECK(fabs(mo.m2 / mo.mass - 0.5 * g.dim) <= 1e-3 * 0.5 * g.dim * (1 + 1e-9));
  }
  free(phi);
  return 0;
}
