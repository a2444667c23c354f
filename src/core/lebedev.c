/* lebedev.c — Lebedev-Laikov quadrature rules on S^2, invariant under the
 * octahedral group with inversion (V. I. Lebedev, D. N. Laikov, Doklady
 * Mathematics 59 (1999) 477; V. I. Lebedev, Zh. Vychisl. Mat. Mat. Fiz. 15
 * (1975) 48).  Orbits: a1 = (1,0,0) (6 points), a2 = (1,1,0)/sqrt 2 (12),
 * a3 = (1,1,1)/sqrt 3 (8), b = (l,l,m) (24), c = (p,q,0) (24).
 * The rules with 6 .. 50 points are in closed form; the 86-point rule
 * (degree 15: a1 + a3 + 2 b + c) is obtained by Gauss-Newton on the moment
 * equations of all even monomials up to degree 14, started from the
 * published values (Lebedev-Laikov, LD0086) rounded to 4 digits. */
#include "kinsolve/ks_collision.h"

#include <gsl/gsl_linalg.h>
#include <gsl/gsl_sf_gamma.h>
#include <math.h>
#include <string.h>

typedef struct {
  int type;  /* 1 a1, 2 a2, 3 a3, 4 b(l), 5 c(p) */
  double x;  /* l or p */
  double w;  /* weight per point (sum of all = 1) */
} leb_orbit;

/* Points of one orbit from its generator (all signed permutations, distinct). */
static int orbit_points(const leb_orbit *o, double *xyz) {
  double v[3];
  switch (o->type) {
  case 1: v[0] = 1, v[1] = 0, v[2] = 0; break;
  case 2: v[0] = v[1] = sqrt(0.5), v[2] = 0; break;
  case 3: v[0] = v[1] = v[2] = sqrt(1.0 / 3.0); break;
  case 4: v[0] = v[1] = o->x, v[2] = sqrt(fmax(0.0, 1 - 2 * o->x * o->x)); break;
  default: v[0] = o->x, v[1] = sqrt(fmax(0.0, 1 - o->x * o->x)), v[2] = 0; break;
  }
  int perm[48][3], sign[48][3];
  int ne = ks_symmetry_elements(3, KS_SYM_FULL, perm, sign), k = 0;
  for (int e = 0; e < ne; e++) {
    double u[3];
    for (int a = 0; a < 3; a++) u[a] = sign[e][a] * v[perm[e][a]];
    int dup = 0;
    for (int j = 0; j < k && !dup; j++)
      dup = u[0] == xyz[3 * j] && u[1] == xyz[3 * j + 1] && u[2] == xyz[3 * j + 2];
    if (dup) continue;
    for (int a = 0; a < 3; a++) xyz[3 * k + a] = u[a];
    k++;
  }
  return k;
}

/* Mean of x^a y^b z^c over S^2 (a, b, c even). */
static double sphere_mean(int a, int b, int c) {
  double la = gsl_sf_lngamma(0.5 * (a + 1)) + gsl_sf_lngamma(0.5 * (b + 1)) +
              gsl_sf_lngamma(0.5 * (c + 1)) - gsl_sf_lngamma(0.5 * (a + b + c + 3));
  return exp(la) / (2 * M_PI);
}

/* Residuals of the even monomials a >= b >= c, a+b+c <= deg-1, for the
 * orbit list; returns their number. */
static int moment_residuals(const leb_orbit *orb, int no, int deg, double *res) {
  int m = 0;
  double xyz[3 * 48];
  for (int s = 0; s < deg; s += 2)
    for (int a = s; a >= 0; a -= 2)
      for (int b = a; b >= 0; b -= 2) {
        int c = s - a - b;
        if (c < 0 || c > b) continue;
        double q = 0;
        for (int i = 0; i < no; i++) {
          int np = orbit_points(&orb[i], xyz);
          for (int j = 0; j < np; j++)
            q += orb[i].w * pow(xyz[3 * j], a) * pow(xyz[3 * j + 1], b) * pow(xyz[3 * j + 2], c);
        }
        res[m++] = q - sphere_mean(a, b, c);
      }
  return m;
}

/* Gauss-Newton on the free weights and parameters; KS_OK if the residual
 * drops below 1e-15. */
static int solve_rule(leb_orbit *orb, int no, int deg) {
  double res[64], r2[64];
  int nu = 0, idx[16];
  for (int i = 0; i < no; i++) {
    idx[nu++] = 2 * i; /* weight */
    if (orb[i].type >= 4) idx[nu++] = 2 * i + 1;
  }
  const int m = moment_residuals(orb, no, deg, res);
  gsl_matrix *Jm = gsl_matrix_alloc((size_t)m, (size_t)nu), *V = gsl_matrix_alloc((size_t)nu, (size_t)nu);
  gsl_vector *S = gsl_vector_alloc((size_t)nu), *work = gsl_vector_alloc((size_t)nu);
  gsl_vector *b = gsl_vector_alloc((size_t)m), *dx = gsl_vector_alloc((size_t)nu);
  int rc = KS_ENUMERIC;
  if (!Jm || !V || !S || !work || !b || !dx) { rc = KS_ENOMEM; goto out; }
  for (int it = 0; it < 40; it++) {
    moment_residuals(orb, no, deg, res);
    double rn = 0;
    for (int k = 0; k < m; k++) rn = fmax(rn, fabs(res[k]));
    if (rn < 1e-15) { rc = KS_OK; break; }
    for (int u = 0; u < nu; u++) {
      double *p = idx[u] % 2 ? &orb[idx[u] / 2].x : &orb[idx[u] / 2].w, save = *p, hstep = 1e-7;
      *p = save + hstep;
      moment_residuals(orb, no, deg, r2);
      *p = save;
      for (int k = 0; k < m; k++) gsl_matrix_set(Jm, (size_t)k, (size_t)u, (r2[k] - res[k]) / hstep);
    }
    for (int k = 0; k < m; k++) gsl_vector_set(b, (size_t)k, -res[k]);
    if (gsl_linalg_SV_decomp(Jm, V, S, work)) break;
    for (int u = 0; u < nu; u++) /* truncated pseudo-inverse */
      if (gsl_vector_get(S, (size_t)u) < 1e-10 * gsl_vector_get(S, 0)) gsl_vector_set(S, (size_t)u, 0.0);
    if (gsl_linalg_SV_solve(Jm, V, S, b, dx)) break;
    for (int u = 0; u < nu; u++) {
      double *p = idx[u] % 2 ? &orb[idx[u] / 2].x : &orb[idx[u] / 2].w;
      *p += gsl_vector_get(dx, (size_t)u);
    }
  }
out:
  if (Jm) gsl_matrix_free(Jm);
  if (V) gsl_matrix_free(V);
  if (S) gsl_vector_free(S);
  if (work) gsl_vector_free(work);
  if (b) gsl_vector_free(b);
  if (dx) gsl_vector_free(dx);
  return rc;
}

static const int leb_sizes[6] = {6, 14, 26, 38, 50, 86};

int ks_lebedev_size(int n) {
  for (int i = 0; i < 6; i++)
    if (leb_sizes[i] >= n) return leb_sizes[i];
  return 86;
}

int ks_lebedev_rule(int npts, double *xyz, double *w, int *used) {
  int want = 6;
  for (int i = 0; i < 6; i++)
    if (leb_sizes[i] <= npts) want = leb_sizes[i];
  leb_orbit orb[6];
  int no = 0, deg;
  switch (want) {
  case 6:
    orb[no++] = (leb_orbit){1, 0, 1.0 / 6};
    deg = 3;
    break;
  case 14:
    orb[no++] = (leb_orbit){1, 0, 1.0 / 15};
    orb[no++] = (leb_orbit){3, 0, 3.0 / 40};
    deg = 5;
    break;
  case 26:
    orb[no++] = (leb_orbit){1, 0, 1.0 / 21};
    orb[no++] = (leb_orbit){2, 0, 4.0 / 105};
    orb[no++] = (leb_orbit){3, 0, 9.0 / 280};
    deg = 7;
    break;
  case 38:
    orb[no++] = (leb_orbit){1, 0, 1.0 / 105};
    orb[no++] = (leb_orbit){3, 0, 9.0 / 280};
    orb[no++] = (leb_orbit){5, sqrt(0.5 * (1 - 1 / sqrt(3.0))), 1.0 / 35};
    deg = 9;
    break;
  case 50:
    orb[no++] = (leb_orbit){1, 0, 4.0 / 315};
    orb[no++] = (leb_orbit){2, 0, 64.0 / 2835};
    orb[no++] = (leb_orbit){3, 0, 27.0 / 1280};
    orb[no++] = (leb_orbit){4, 1 / sqrt(11.0), 14641.0 / 725760};
    deg = 11;
    break;
  default:
    orb[no++] = (leb_orbit){1, 0, 0.01154};
    orb[no++] = (leb_orbit){3, 0, 0.01194};
    orb[no++] = (leb_orbit){4, 0.3696, 0.01111};
    orb[no++] = (leb_orbit){4, 0.6944, 0.01188};
    orb[no++] = (leb_orbit){5, 0.3742, 0.01181};
    deg = 15;
    if (solve_rule(orb, no, deg) != KS_OK) return KS_ENUMERIC;
    break;
  }
  double px[3 * 86], pw[86];
  int k = 0;
  for (int i = 0; i < no; i++) {
    int np = orbit_points(&orb[i], px + 3 * k);
    for (int j = 0; j < np; j++) pw[k + j] = orb[i].w;
    k += np;
  }
  if (k != want) return KS_ENUMERIC;
  if (xyz) memcpy(xyz, px, sizeof(double) * 3 * k);
  if (w) memcpy(w, pw, sizeof(double) * k);
  if (used) *used = k;
  return deg;
}
