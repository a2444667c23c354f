/* symmetry.c — the hyperoctahedral symmetry groups of the periodic velocity
 * grid (signed axis permutations), their detection on grid functions and on
 * the built-in initial states, and names for the CLI. */
#include "kinsolve/ks_collision.h"

#include <math.h>
#include <string.h>

static const char *const sym_names[] = {"auto", "none", "reflect", "full"};
static const char *const set_names[] = {"auto", "product", "offset", "lebedev"};

const char *ks_symmetry_name(int sym) { return sym >= 0 && sym <= 3 ? sym_names[sym] : NULL; }

int ks_symmetry_parse(const char *s, int *sym) {
  if (!s || !sym) return KS_EINVAL;
  for (int i = 0; i <= 3; i++)
    if (!strcmp(s, sym_names[i])) {
      *sym = i;
      return KS_OK;
    }
  return KS_EINVAL;
}

const char *ks_dir_set_name(int set) { return set >= 0 && set <= 3 ? set_names[set] : NULL; }

int ks_dir_set_parse(const char *s, int *set) {
  if (!s || !set) return KS_EINVAL;
  for (int i = 0; i <= 3; i++)
    if (!strcmp(s, set_names[i])) {
      *set = i;
      return KS_OK;
    }
  return KS_EINVAL;
}

int ks_symmetry_elements(int dim, int sym, int perm[48][3], int sign[48][3]) {
  static const int p2[2][3] = {{0, 1, 2}, {1, 0, 2}};
  static const int p3[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  if (dim != 2 && dim != 3) return 0;
  int np = sym == KS_SYM_FULL ? (dim == 2 ? 2 : 6) : 1;
  int ns = sym == KS_SYM_FULL || sym == KS_SYM_REFLECT ? 1 << dim : 1;
  int k = 0;
  for (int a = 0; a < np; a++)
    for (int b = 0; b < ns; b++, k++)
      for (int ax = 0; ax < 3; ax++) {
        perm[k][ax] = dim == 2 ? p2[a][ax] : p3[a][ax];
        sign[k][ax] = ax < dim && (b >> ax & 1) ? -1 : 1;
      }
  return k;
}

size_t ks_grid_symmetry_image(const ks_grid *g, const int perm[3], const int sign[3], size_t i) {
  const int d = g->dim, n = g->n;
  int j[3] = {0, 0, 0}, jm[3] = {0, 0, 0};
  size_t r = i;
  for (int ax = d - 1; ax >= 0; ax--, r /= (size_t)n) j[ax] = (int)(r % (size_t)n);
  for (int ax = 0; ax < d; ax++) {
    const int s = j[perm[ax]];
    jm[ax] = sign[ax] > 0 ? s : (n - s) % n;
  }
  size_t m = 0;
  for (int ax = 0; ax < d; ax++) m = m * (size_t)n + (size_t)jm[ax];
  return m;
}

double ks_grid_asymmetry(const ks_grid *g, const double *phi, int sym) {
  if (ks_grid_check(g) != KS_OK || !phi || sym <= KS_SYM_NONE) return 0.0;
  int perm[48][3], sign[48][3];
  const int ne = ks_symmetry_elements(g->dim, sym, perm, sign);
  const size_t tot = ks_grid_size(g);
  double pmax = 0;
  for (size_t i = 0; i < tot; i++) pmax = fmax(pmax, fabs(phi[i]));
  if (!(pmax > 0)) return 0.0;
  double worst = 0;
  for (int e = 1; e < ne; e++)
    for (size_t i = 0; i < tot; i++) {
      const size_t m = ks_grid_symmetry_image(g, perm[e], sign[e], i);
      double dv = fabs(phi[m] - phi[i]);
      if (!(dv <= worst)) worst = dv; /* NaN propagates */
    }
  return worst / pmax;
}

int ks_grid_symmetry_detect(const ks_grid *g, const double *phi, double tol,
                            double *asym_reflect, double *asym_full) {
  if (!(tol > 0)) tol = 1e-12;
  double ar = ks_grid_asymmetry(g, phi, KS_SYM_REFLECT);
  double af = ks_grid_asymmetry(g, phi, KS_SYM_FULL);
  if (asym_reflect) *asym_reflect = ar;
  if (asym_full) *asym_full = af;
  if (af <= tol) return KS_SYM_FULL;
  if (ar <= tol) return KS_SYM_REFLECT;
  return KS_SYM_NONE;
}

int ks_init_symmetry(const ks_init *init, int dim) {
  if (!init) return KS_SYM_AUTO;
  switch (init->kind) {
  case KS_INIT_GAUSS:
  case KS_INIT_SONINE:
  case KS_INIT_SQUARE: return KS_SYM_FULL;
  case KS_INIT_BIGAUSS:
    for (int i = 1; i < dim; i++)
      if (init->temp[i] != init->temp[0]) return KS_SYM_REFLECT;
    return KS_SYM_FULL;
  default: return KS_SYM_AUTO;
  }
}

int ks_symmetry_resolve(const ks_grid *g, const ks_init *init, const double *phi, int requested,
                        int *group, double *asym) {
  if (!group) return KS_EINVAL;
  if (asym) *asym = 0.0;
  if (requested == KS_SYM_NONE) {
    *group = KS_SYM_NONE;
    return KS_OK;
  }
  if (requested < KS_SYM_AUTO || requested > KS_SYM_FULL) return KS_EINVAL;
  int exact = init ? ks_init_symmetry(init, g->dim) : KS_SYM_AUTO;
  if (exact != KS_SYM_AUTO) {
    if (requested == KS_SYM_AUTO) {
      *group = exact;
      return KS_OK;
    }
    if (requested <= exact) {
      *group = requested;
      return KS_OK;
    }
    if (asym && phi) *asym = ks_grid_asymmetry(g, phi, requested);
    *group = exact;
    return KS_EINVAL;
  }
  if (!phi) return KS_EINVAL;
  if (requested == KS_SYM_AUTO) {
    *group = ks_grid_symmetry_detect(g, phi, 1e-12, NULL, NULL);
    if (asym) *asym = ks_grid_asymmetry(g, phi, *group);
    return KS_OK;
  }
  double a = ks_grid_asymmetry(g, phi, requested);
  if (asym) *asym = a;
  if (a <= 1e-12) {
    *group = requested;
    return KS_OK;
  }
  *group = ks_grid_symmetry_detect(g, phi, 1e-12, NULL, NULL);
  return KS_EINVAL;
}
