/* collision_grid.c — the uniform periodic velocity grid of the spectral
 * method: sizes, coordinates, initial states (unit mass on the grid) and the
 * grid moments used for M2, M4 of n*J_B (eqs. 3.11-3.14). */
#include "kinsolve/ks_collision.h"

#include <math.h>

size_t ks_grid_size(const ks_grid *g) {
  size_t s = 1;
  for (int i = 0; i < g->dim; i++) s *= (size_t)g->n;
  return s;
}

double ks_grid_cell(const ks_grid *g) {
  double h = 2.0 * g->L / g->n;
  return g->dim == 3 ? h * h * h : h * h;
}

int ks_grid_check(const ks_grid *g) {
  if (!g || (g->dim != 2 && g->dim != 3)) return KS_EINVAL;
  if (g->n < 8 || g->n > 1024 || g->n % 2) return KS_EINVAL;
  if (!(g->L > 0.0) || !isfinite(g->L)) return KS_EINVAL;
  return KS_OK;
}

double ks_grid_default_L(int dim, int n) { return (dim == 3 ? 1.28 : 1.15) * sqrt((double)n); }

double ks_grid_coord(const ks_grid *g, int j) { return -g->L + j * (2.0 * g->L / g->n); }

/* Coordinates of grid point idx (row-major, last index fastest); c[2] = 0 in 2D. */
static void point_of(const ks_grid *g, size_t idx, double *c) {
  c[0] = c[1] = c[2] = 0.0;
  for (int i = g->dim - 1; i >= 0; i--) {
    c[i] = ks_grid_coord(g, (int)(idx % (size_t)g->n));
    idx /= (size_t)g->n;
  }
}

int ks_grid_fill_init(const ks_grid *g, const ks_init *init, double *phi) {
  if (ks_grid_check(g) != KS_OK || !init || !phi) return KS_EINVAL;
  if (init->kind == KS_INIT_FILE) return KS_EUNSUPPORTED;
  const int d = g->dim;
  const size_t tot = ks_grid_size(g);
  const double asq = ks_init_square_halfwidth();
  double t[3] = {1, 1, 1};
  if (init->kind == KS_INIT_BIGAUSS)
    for (int i = 0; i < d; i++) {
      t[i] = init->temp[i];
      if (!(t[i] > 0.0)) return KS_EINVAL;
    }
  double sum = 0.0;
  for (size_t idx = 0; idx < tot; idx++) {
    double c[3];
    point_of(g, idx, c);
    double v;
    if (init->kind == KS_INIT_SQUARE) {
      v = 1.0;
      for (int i = 0; i < d; i++)
        if (fabs(c[i]) > asq) v = 0.0;
    } else {
      double e = 0.0;
      for (int i = 0; i < d; i++) e += c[i] * c[i] / t[i];
      v = exp(-e);
      if (init->kind == KS_INIT_SONINE) v *= 1.0 + init->a2 * ks_sonine_poly(d, 2, e);
    }
    phi[idx] = v;
    sum += v;
  }
  sum *= ks_grid_cell(g);
  if (!(sum > 0.0)) return KS_ENUMERIC;
  for (size_t idx = 0; idx < tot; idx++) phi[idx] /= sum;
  return KS_OK;
}

void ks_grid_moments_of(const ks_grid *g, const double *f, ks_grid_moments *out) {
  const size_t tot = ks_grid_size(g);
  double s0 = 0, s1[3] = {0, 0, 0}, s2 = 0, s4 = 0, s6 = 0, sxx = 0;
  for (size_t idx = 0; idx < tot; idx++) {
    double c[3];
    point_of(g, idx, c);
    double v = f[idx], c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    s0 += v;
    for (int i = 0; i < 3; i++) s1[i] += c[i] * v;
    s2 += c2 * v;
    s4 += c2 * c2 * v;
    s6 += c2 * c2 * c2 * v;
    sxx += c[0] * c[0] * v;
  }
  const double w = ks_grid_cell(g);
  out->mass = s0 * w;
  for (int i = 0; i < 3; i++) out->mom[i] = s1[i] * w;
  out->m2 = s2 * w;
  out->m4 = s4 * w;
  out->m6 = s6 * w;
  out->mxx = sxx * w;
}
