/* Structural properties of the spectral collision operator:
 *  - equilibrium: alpha = 1, Delta* = 0, J[Gaussian] = 0 pointwise;
 *  - mass and momentum conservation for random smooth anisotropic inputs;
 *  - J commutes with 90-degree rotations and reflections of the input
 *    (d = 2: all; d = 3: the symmetries of the product sphere rule: rotations
 *    about z, reflections x, y, z);
 *  - results independent of the thread count up to round-off.
 * Inputs are smooth (widths >= 0.8): under-resolved inputs put ringing on
 * the c = -L plane, where the grid momentum is not reflection-covariant.
 * Args: dim N. */
#include "kinsolve/ks_collision.h"
#include "ks_test.h"

#include <fftw3.h>
#include <gsl/gsl_errno.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static double urand(uint64_t *s) { /* splitmix64 */
  uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return (double)((z ^ (z >> 31)) >> 11) / 9007199254740992.0;
}

/* Sum of three anisotropic, rotated Gaussians with random centres. */
static void random_state(const ks_grid *g, uint64_t seed, double *phi) {
  int d = g->dim, n = g->n;
  double cen[3][3], wid[3][3], amp[3];
  uint64_t s = seed;
  for (int b = 0; b < 3; b++) {
    for (int ax = 0; ax < 3; ax++) {
      cen[b][ax] = 1.0 * (urand(&s) - 0.5);
      wid[b][ax] = 0.8 + 0.8 * urand(&s);
    }
    amp[b] = 0.3 + urand(&s);
  }
  double th = 2 * M_PI * urand(&s), ct = cos(th), st = sin(th), sum = 0;
  size_t tot = ks_grid_size(g);
  for (size_t idx = 0; idx < tot; idx++) {
    size_t r = idx;
    double c[3] = {0, 0, 0};
    for (int ax = d - 1; ax >= 0; ax--) {
      c[ax] = ks_grid_coord(g, (int)(r % (size_t)n));
      r /= (size_t)n;
    }
    double v = 0;
    for (int b = 0; b < 3; b++) {
      double x = c[0] - cen[b][0], y = c[1] - cen[b][1], z = c[2] - cen[b][2];
      double xr = ct * x + st * y, yr = -st * x + ct * y;
      double e = xr * xr / wid[b][0] + yr * yr / wid[b][1] + (d == 3 ? z * z / wid[b][2] : 0);
      v += amp[b] * exp(-e);
    }
    phi[idx] = v;
    sum += v;
  }
  sum *= ks_grid_cell(g);
  for (size_t idx = 0; idx < tot; idx++) phi[idx] /= sum;
}

/* out = in o T^{-1} for the symmetry T: 0 rot90 about z, 1 reflect x,
 * 2 reflect y, 3 reflect z.  Index j <-> coordinate c_j; -c_j <-> (n-j)%n. */
static void transform(const ks_grid *g, int T, const double *in, double *out) {
  int d = g->dim, n = g->n;
  size_t tot = ks_grid_size(g);
  for (size_t idx = 0; idx < tot; idx++) {
    size_t r = idx;
    int j[3] = {0, 0, 0};
    for (int ax = d - 1; ax >= 0; ax--) {
      j[ax] = (int)(r % (size_t)n);
      r /= (size_t)n;
    }
    /* source point s = T^{-1} c */
    int s[3] = {j[0], j[1], j[2]};
    if (T == 0) { s[0] = j[1]; s[1] = (n - j[0]) % n; } /* T: (x,y)->(-y,x) */
    else s[T - 1] = (n - j[T - 1]) % n;
    size_t src = d == 2 ? (size_t)s[0] * n + s[1] : ((size_t)s[0] * n + s[1]) * n + s[2];
    out[idx] = in[src];
  }
}

static double maxabs(const double *a, size_t n) {
  double m = 0;
  for (size_t i = 0; i < n; i++) m = fabs(a[i]) > m ? fabs(a[i]) : m;
  return m;
}

int main(int argc, char **argv) {
  gsl_set_error_handler_off();
  int d = argc > 1 ? atoi(argv[1]) : 2;
  int N = argc > 2 ? atoi(argv[2]) : 64;
  ks_grid g = {d, N, d == 2 ? 9.0 : 7.0};
  size_t tot = ks_grid_size(&g);
  double *phi = malloc(8 * tot), *J = malloc(8 * tot), *J2 = malloc(8 * tot);
  double *phT = malloc(8 * tot), *JT = malloc(8 * tot), *TJ = malloc(8 * tot);
  ks_collision_options o;
  ks_collision_options_default(&g, &o);
  o.fftw_flags = FFTW_ESTIMATE;
  o.n_dirs = d == 2 ? 24 : 32;
  ks_model m = ks_model_default();
  m.dim = d;
  ks_collision *op = NULL;

  /* option check: each bad field is refused, by create too, and the message
   * names the field (the CLI prints it) */
  {
    char why[256];
    KS_CHECK(ks_collision_options_check(&g, &m, &o, why, sizeof why) == KS_OK, "defaults accepted");
    ks_collision_options b = o;
    b.R_perp = 2 * g.L + 1;
    KS_CHECK(ks_collision_options_check(&g, &m, &b, why, sizeof why) == KS_EINVAL && strstr(why, "R_perp"),
             "R_perp > 2L refused: '%s'", why);
    KS_CHECK(ks_collision_create(&g, &m, &b, &op) == KS_EINVAL && !op, "create refuses R_perp > 2L");
    b = o;
    b.R = 2 * g.L + 1;
    KS_CHECK(ks_collision_options_check(&g, &m, &b, why, sizeof why) == KS_EINVAL && strstr(why, "R ="),
             "R > 2L refused: '%s'", why);
    b = o;
    b.n_rank = 501;
    KS_CHECK(ks_collision_options_check(&g, &m, &b, why, sizeof why) == KS_EINVAL && strstr(why, "n_rank"),
             "n_rank refused: '%s'", why);
    ks_model mx = m;
    mx.kernel = KS_KERNEL_MAXWELL;
    mx.alpha = 0.8;
    KS_CHECK(ks_collision_options_check(&g, &mx, &o, why, sizeof why) == KS_EUNSUPPORTED && strstr(why, "maxwell"),
             "Maxwell with alpha < 1 unsupported: '%s'", why);
  }

  /* equilibrium */
  m.alpha = 1.0;
  KS_CHECK(ks_collision_create(&g, &m, &o, &op) == KS_OK, "create");
  ks_init init = {.kind = KS_INIT_GAUSS};
  ks_grid_fill_init(&g, &init, phi);
  ks_collision_apply(op, phi, 0.0, J);
  KS_CHECK_CLOSE("equilibrium max|J|/max phi", maxabs(J, tot) / maxabs(phi, tot), 0.0,
                 d == 2 ? 1e-9 : 1e-4);
  ks_collision_apply(op, phi, 0.3, J);
  KS_CHECK(maxabs(J, tot) > 1e-2, "Delta* = 0.3 heats: max|J| = %g", maxabs(J, tot));
  ks_collision_free(&op);

  const double als[2] = {1.0, 0.7};
  for (int ia = 0; ia < 2; ia++) {
    m.alpha = als[ia];
    for (int cons = 1; cons >= -1; cons -= 2) {
      o.conservative = cons;
      o.threads = 1;
      KS_CHECK(ks_collision_create(&g, &m, &o, &op) == KS_OK, "create");
      for (int trial = 0; trial < 3; trial++) {
        random_state(&g, 1234 + 17 * trial, phi);
        double D = 0.3 * trial;
        KS_CHECK(ks_collision_apply(op, phi, D, J) == KS_OK, "apply");
        ks_grid_moments mo;
        ks_grid_moments_of(&g, J, &mo);
        double p = sqrt(mo.mom[0] * mo.mom[0] + mo.mom[1] * mo.mom[1] + mo.mom[2] * mo.mom[2]);
        char what[96];
        snprintf(what, sizeof what, "alpha=%.1f D*=%.1f corr=%d mass", m.alpha, D, cons);
        KS_CHECK_CLOSE(what, mo.mass, 0.0, 1e-13);
        snprintf(what, sizeof what, "alpha=%.1f D*=%.1f corr=%d |momentum|", m.alpha, D, cons);
        if (cons > 0) KS_CHECK_CLOSE(what, p, 0.0, 1e-13);
        else printf("     uncorrected %s = %.3g (low-rank / quadrature error)\n", what, p);
        if (m.alpha < 1 || D > 0) KS_CHECK(fabs(mo.m2) > 1e-3, "anisotropic input has energy production %g", mo.m2);
      }
      /* symmetries */
      random_state(&g, 99, phi);
      double D = 0.4;
      ks_collision_apply(op, phi, D, J);
      double sc = maxabs(J, tot);
      int nT = 4;
      for (int T = 0; T < nT; T++) {
        if (d == 2 && T == 3) continue;
        transform(&g, T, phi, phT);
        ks_collision_apply(op, phT, D, JT);
        transform(&g, T, J, TJ);
        double e = 0;
        for (size_t i = 0; i < tot; i++) e = fmax(e, fabs(JT[i] - TJ[i]));
        const char *nm[4] = {"rot90(z)", "reflect x", "reflect y", "reflect z"};
        char what[96];
        snprintf(what, sizeof what, "alpha=%.1f corr=%d J[T phi] = T J[phi], %s (rel.)", m.alpha, cons,
                 nm[T]);
        KS_CHECK_CLOSE(what, e / sc, 0.0, 1e-13);
      }
      ks_collision_free(&op);
      /* thread independence */
      o.threads = 2;
      KS_CHECK(ks_collision_create(&g, &m, &o, &op) == KS_OK, "create 2 threads");
      ks_collision_apply(op, phi, D, J2);
      double e = 0;
      for (size_t i = 0; i < tot; i++) e = fmax(e, fabs(J2[i] - J[i]));
      KS_CHECK_CLOSE("threads 2 vs 1 (rel.)", e / sc, 0.0, 1e-13);
      ks_collision_free(&op);
      o.threads = 1;
    }
  }
  o.conservative = 0;
  free(phi); free(J); free(J2); free(phT); free(JT); free(TJ);
  KS_TEST_DONE();
}
