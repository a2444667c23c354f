/* collision.c — fast Fourier-spectral evaluation of the Boltzmann collision
 * term n*J_B[phi] (eq. 3.7) for the Delta collision rule (2.1)-(2.2), hard
 * disks/spheres (and a Maxwell validation kernel), d = 2, 3.
 *
 * Weak form with psi = exp(-i k.c) on the periodic box [-L, L)^d:
 *   J_k = sum_{l+m=k} G(l,m) f_l f_m,
 *   G(l,m) = int dn int_{cyl} dg theta(g.n) B e^{-i m.g} [e^{i (k.n)(a g.n + D)} - 1],
 * a = (1+alpha)/2, b = (1-alpha)/2, D = Delta*.  The g-integral is truncated to
 * a cylinder per direction, g = r n + g_perp, 0 < r <= R, |g_perp| <= R
 * (the same set for gain and loss).  The gain phase is
 *   e^{i D l.n} e^{i D m.n} e^{i r [a l.n - b m.n]},
 * and with a low-rank expansion of the r-coupling (exact rank 1 for alpha = 1,
 * an SVD of e^{-i b r y} on Gauss-Legendre nodes in r otherwise; for the
 * Maxwell kernel an SVD of r/|g| on the (r, |g_perp|) grid) every term is
 * a product A_p(l.n) W_p(m) of one l- and one m-factor.  The gain is then
 *   sum_n w_n sum_p u_np(c) v_np(c),  u_np = IFFT[A_p e^{i D l.n} f_l], v_np likewise,
 * evaluated exactly at the grid points (real c2r transforms); the loss is
 * phi(c) (K * phi)(c) with K_m = sum_n w_n sum_p conj(A_p) W_p, i.e. the gain
 * factors at k = 0, so mass is conserved by construction.  A least-squares
 * correction weighted with |phi| then restores mass and momentum to
 * round-off (it removes the low-rank error in the momentum).  The
 * correction also sets J = 0 on the periodic seam planes c_i = -L (where a
 * valid domain has J ~ 0): there the coordinate c_i = -L is not covariant
 * under reflections, and this keeps J exactly reflection-symmetric.
 *
 * Domain rule (phi supported in |c| <= S): with R = 2S every colliding pair
 * has g inside the cylinder; the cylinders lie in the ball |g| <= sqrt(2) R,
 * so a pair can reach a periodic image only if 2L < sqrt(2) R + 2S, i.e.
 * L >= (1+sqrt 2) S = (1+sqrt 2) R/2 prevents aliasing; the computed gain is
 * then the periodisation of the true truncated gain, whose support
 * (about sqrt(2) S + Delta*) lies inside the box for moderate Delta*.
 * Default R = 2L/(1+sqrt 2).  For a Gaussian all neglected weights are
 * ~ exp(-2 S^2).  The radius across n, R_perp, defaults to R in d = 2 and to
 * KS_COLLISION_RPERP_3D R in d = 3: the rate and the energy change weigh
 * r = g.n, not g_perp, and a narrower cylinder reaches less far into the
 * periodic images (sqrt(R^2 + R_perp^2)); the factor is measured
 * (docs/operator.md).  Directions: d = 2 trapezoidal rule in angle; d = 3
 * Gauss-Legendre in cos(theta) x uniform azimuth (exactly symmetric under
 * reflections x, y, z and 90-degree rotations about z).  Directions come in
 * exact antipodal pairs; the factors for -n are the complex conjugates of
 * those for n, so one pass over the stored tables feeds four c2r transforms.
 * A direction and its exact 90-degree rotations (about z in d = 3) share one
 * table, read through a mode map (d = 2, with conjugate symmetry) or a row
 * map (d = 3), since A_{Rn}(k) = A_n(R^T k).
 * Symmetry (options.symmetry): for phi invariant under a group H of signed
 * axis permutations that also maps the direction set to itself, the
 * direction gn contributes at c what n contributes at g^{-1} c, so one
 * direction per H-orbit (weighted by the orbit) followed by the average over
 * H gives the same J; -n lies in the orbit, so 2 c2r per direction and rank
 * term.  The loss uses the same fundamental directions (docs/operator.md).
 * Optional (lr_weight = 1): the SVD is weighted with e^{-r^2/8} e^{-y^2/8},
 * the square roots of the pair density and spectrum of a unit-temperature
 * state, which lowers the rank by about a third for near-Maxwellian phi. */
#include "collision_internal.h"

#include <complex.h>
#include <fftw3.h>
#include <gsl/gsl_integration.h>
#include <gsl/gsl_linalg.h>
#include <gsl/gsl_sf_bessel.h>
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>


/* Signed wavenumber index of position j on an axis of length n. */
static int kidx(int j, int n) { return j < n / 2 ? j : j - n; }

void ks_collision_options_default(const ks_grid *g, ks_collision_options *o) {
  memset(o, 0, sizeof *o);
  int d = g ? g->dim : 2;
  o->n_dirs = d == 3 ? 72 : 24;
  o->n_rank = 0; /* from the SVD tolerance */
  o->R = 0.0;
  o->threads = 1;
  o->fftw_flags = FFTW_MEASURE;
  o->conservative = 1;
  o->n_radial = 0;
  o->lr_tol = d == 3 ? 1e-4 : 1e-7;
  o->lr_weight = -1;
}

/* int_0^R r e^{i kap r} dr. */
static double complex rint_exp(double kap, double R) {
  double y = kap * R;
  if (fabs(y) < 0.5) {
    double complex s = 0, t = 1; /* t = (i y)^j / j! */
    for (int j = 0; j < 30; j++) {
      s += t / (j + 2);
      t *= I * y / (j + 1);
    }
    return R * R * s;
  }
  double complex e = cexp(I * y);
  return -I * R * e / kap + (e - 1.0) / (kap * kap);
}

/* Fourier transform of the indicator of |g_perp| <= Rp in d-1 dims. */
static double fperp(int d, double q, double Rp) {
  double y = q * Rp;
  if (d == 2) return fabs(y) < 1e-4 ? 2 * Rp * (1 - y * y / 6) : 2 * sin(y) / q;
  return fabs(y) < 1e-4 ? M_PI * Rp * Rp * (1 - y * y / 8)
                        : 2 * M_PI * Rp * gsl_sf_bessel_J1(y) / q;
}

/* Direction sets with exact antipodes: dir[i + npair] = -dir[i]. */
static int make_dirs(ks_collision *op, int want) {
  int M, nt = 0, nphi = 0;
  const int set = op->o.dir_set, off = set == KS_DIRS_OFFSET;
  if (op->d == 2) M = ((want < 4 ? 4 : want) + 3) / 4 * 4;
  else if (set == KS_DIRS_LEBEDEV) {
    M = ks_lebedev_size(want);
  } else {
    nt = 2 * (int)lround(sqrt(want / 2.0) / 2); /* even: no equator ring */
    if (nt < 2) nt = 2;
    nphi = (2 * nt + 3) / 4 * 4;
    M = nt * nphi;
  }
  op->ndir = M;
  op->npair = M / 2;
  op->nrot = op->d == 3 ? (set == KS_DIRS_LEBEDEV ? 1 : 4) : 2;
  op->nrep = op->npair / op->nrot;
  op->dir = calloc((size_t)3 * M, sizeof(double));
  op->dw = calloc((size_t)M, sizeof(double));
  if (!op->dir || !op->dw) return KS_ENOMEM;
  int k = 0;
  if (op->d == 2) {
    for (int i = 0; i < M / 4; i++) { /* angle t and its exact 90-degree rotation */
      double t = 2 * M_PI * (i + 0.5 * off) / M;
      double cx = i == 0 && !off ? 1 : cos(t), sy = i == 0 && !off ? 0 : sin(t);
      op->dir[3 * k] = cx;
      op->dir[3 * k + 1] = sy;
      op->dw[k++] = 2 * M_PI / M;
      op->dir[3 * k] = -sy;
      op->dir[3 * k + 1] = cx;
      op->dw[k++] = 2 * M_PI / M;
    }
  } else if (set == KS_DIRS_LEBEDEV) {
    double *xyz = malloc(sizeof(double) * 3 * M), *w = malloc(sizeof(double) * M);
    int used = 0;
    if (!xyz || !w || ks_lebedev_rule(M, xyz, w, &used) < 0 || used != M) {
      free(xyz);
      free(w);
      return KS_ENUMERIC;
    }
    for (int i = 0; i < M; i++) { /* the half with the first nonzero component > 0 */
      const double *v = xyz + 3 * i;
      int ax = v[0] != 0 ? 0 : (v[1] != 0 ? 1 : 2);
      if (v[ax] < 0) continue;
      for (int c = 0; c < 3; c++) op->dir[3 * k + c] = v[c];
      op->dw[k++] = 4 * M_PI * w[i];
    }
    free(xyz);
    free(w);
  } else {
    gsl_integration_glfixed_table *t = gsl_integration_glfixed_table_alloc((size_t)nt);
    if (!t) return KS_ENOMEM;
    for (int i = 0; i < nt; i++) {
      double z, w;
      gsl_integration_glfixed_point(-1, 1, (size_t)i, &z, &w, t);
      if (fabs(z) < 1e-14) z = 0.0;
      double s = sqrt(fmax(0.0, 1 - z * z));
      if (z > 0) continue; /* antipodes below */
      for (int j = 0; j < nphi / 4; j++) {
        double ph = 2 * M_PI * (j + 0.5 * off) / nphi;
        double cx = j == 0 && !off ? 1 : cos(ph), sy = j == 0 && !off ? 0 : sin(ph);
        double v[3] = {s * cx, s * sy, z};
        for (int q = 0; q < 4; q++, k++) { /* exact 90-degree rotations about z */
          op->dir[3 * k] = v[0];
          op->dir[3 * k + 1] = v[1];
          op->dir[3 * k + 2] = v[2];
          op->dw[k] = w * 2 * M_PI / nphi;
          double x = v[0];
          v[0] = -v[1];
          v[1] = x;
        }
      }
    }
    gsl_integration_glfixed_table_free(t);
  }
  if (k != M / 2) return KS_EINVAL;
  for (int i = 0; i < M / 2; i++) {
    for (int ax = 0; ax < 3; ax++) op->dir[3 * (i + M / 2) + ax] = -op->dir[3 * i + ax];
    op->dw[i + M / 2] = op->dw[i];
  }
  return KS_OK;
}

/* Index of the direction equal to v with weight w (tolerance 1e-12), or -1. */
static int dir_find(const ks_collision *op, const double *v, double w) {
  for (int j = 0; j < op->ndir; j++) {
    const double *u = op->dir + 3 * j;
    if (fabs(u[0] - v[0]) < 1e-12 && fabs(u[1] - v[1]) < 1e-12 && fabs(u[2] - v[2]) < 1e-12 &&
        fabs(op->dw[j] - w) <= 1e-12 * w)
      return j;
  }
  return -1;
}

/* Symmetry reduction: H = the elements of the requested group that map the
 * direction set (with weights) to itself; it must contain all reflections
 * (else no reduction).  Replaces dir/dw by one direction per H-orbit with
 * the orbit's total weight (nrot = 1). */
static int reduce_dirs(ks_collision *op, int sym) {
  op->sym = KS_SYM_NONE;
  op->horder = 1;
  op->nperm = 1;
  for (int a = 0; a < 3; a++) op->perm[0][a] = a;
  if (sym <= KS_SYM_NONE || op->ndir > 20000) return KS_OK;
  int perm[48][3], sign[48][3], keep[48];
  const int ne = ks_symmetry_elements(op->d, sym, perm, sign), d = op->d, M = op->ndir;
  int nh = 0, nrefl = 0, np = 0, hp[48][3], hs[48][3];
  for (int e = 0; e < ne; e++) {
    keep[e] = 1;
    for (int i = 0; i < M && keep[e]; i++) {
      double v[3] = {0, 0, 0};
      for (int a = 0; a < d; a++) v[a] = sign[e][a] * op->dir[3 * i + perm[e][a]];
      keep[e] = dir_find(op, v, op->dw[i]) >= 0;
    }
    if (!keep[e]) continue;
    memcpy(hp[nh], perm[e], sizeof hp[0]);
    memcpy(hs[nh], sign[e], sizeof hs[0]);
    nh++;
    int id = 1;
    for (int a = 0; a < d; a++) id &= perm[e][a] == a;
    if (id) nrefl++;
    int seen = 0;
    for (int q = 0; q < np && !seen; q++) seen = !memcmp(op->perm[q], perm[e], sizeof op->perm[0]);
    if (!seen) memcpy(op->perm[np++], perm[e], sizeof op->perm[0]);
  }
  if (nrefl != 1 << d) {
    op->nperm = 1;
    for (int a = 0; a < 3; a++) op->perm[0][a] = a;
    return KS_OK;
  }
  int *rep = malloc(sizeof(int) * M);
  double *nd = calloc((size_t)3 * M, sizeof(double)), *nw = calloc((size_t)M, sizeof(double));
  if (!rep || !nd || !nw) {
    free(rep);
    free(nd);
    free(nw);
    return KS_ENOMEM;
  }
  for (int i = 0; i < M; i++) rep[i] = -1;
  int nf = 0;
  for (int i = 0; i < M; i++) {
    if (rep[i] >= 0) continue;
    double wsum = 0;
    for (int e = 0; e < nh; e++) {
      double v[3] = {0, 0, 0};
      for (int a = 0; a < d; a++) v[a] = hs[e][a] * op->dir[3 * i + hp[e][a]];
      int j = dir_find(op, v, op->dw[i]);
      if (j >= 0 && rep[j] < 0) {
        rep[j] = nf;
        wsum += op->dw[j];
      }
    }
    for (int a = 0; a < 3; a++) nd[3 * nf + a] = op->dir[3 * i + a];
    nw[nf++] = wsum;
  }
  free(rep);
  free(op->dir);
  free(op->dw);
  op->dir = nd;
  op->dw = nw;
  op->nrep = nf;
  op->npair = 0;
  op->nrot = 1;
  op->nperm = np;
  op->horder = nh;
  op->sym = np == (d == 2 ? 2 : 6) ? KS_SYM_FULL : KS_SYM_REFLECT;
  return KS_OK;
}

/* a <- average of a over H (reflections, then the permutations; H is their
 * semidirect product, so this is the average over all of H). */
void ks_collision_sym_average(const ks_collision *op, double *restrict a) {
  const int n = op->n, d = op->d;
  const size_t ntot = op->ntot;
  for (int ax = 0; ax < d; ax++) {
    const size_t st = ax == d - 1 ? 1 : (ax == d - 2 ? (size_t)n : (size_t)n * n);
    const size_t outer = ntot / (st * (size_t)n);
    for (size_t o = 0; o < outer; o++) {
      double *b = a + o * st * (size_t)n;
      for (int j = 1; j < n / 2; j++) {
        double *x = b + (size_t)j * st, *y = b + (size_t)(n - j) * st;
        for (size_t i = 0; i < st; i++) {
          double m = 0.5 * (x[i] + y[i]);
          x[i] = m;
          y[i] = m;
        }
      }
    }
  }
  if (op->nperm <= 1) return;
  if (d == 2) { /* the swap, in place */
    for (int i = 0; i < n; i++)
      for (int j = i + 1; j < n; j++) {
        double m = 0.5 * (a[(size_t)i * n + j] + a[(size_t)j * n + i]);
        a[(size_t)i * n + j] = a[(size_t)j * n + i] = m;
      }
    return;
  }
  double *restrict t = op->symtmp;
  const size_t str[3] = {(size_t)n * n, (size_t)n, 1};
  int has01 = 0;
  for (int q = 0; q < op->nperm; q++) has01 |= op->perm[q][0] == 1 && op->perm[q][1] == 0;
  if (has01 && (op->nperm == 2 || op->nperm == 6)) {
    /* S3 = C3 x {id, (01)} uniquely: average over the swap of axes 0, 1 (whole
       contiguous rows), then over the cyclic shifts */
    for (int i = 0; i < n; i++)
      for (int j = i + 1; j < n; j++) {
        double *x = a + ((size_t)i * n + j) * n, *y = a + ((size_t)j * n + i) * n;
        for (int k = 0; k < n; k++) {
          double m = 0.5 * (x[k] + y[k]);
          x[k] = y[k] = m;
        }
      }
    if (op->nperm == 2) return;
    for (int i0 = 0; i0 < n; i0++)
      for (int i1 = 0; i1 < n; i1++) {
        double *restrict to = t + ((size_t)i0 * n + i1) * n;
        const double *x = a + ((size_t)i0 * n + i1) * n, *y = a + (size_t)i1 * str[0] + i0, /* (i1, i2, i0) */
                     *z = a + (size_t)i0 * str[1] + i1;                                  /* (i2, i0, i1) */
        for (int i2 = 0; i2 < n; i2++) to[i2] = (x[i2] + y[(size_t)i2 * n] + z[(size_t)i2 * str[0]]) * (1.0 / 3);
      }
    memcpy(a, t, sizeof(double) * ntot);
    return;
  }
  memcpy(t, a, sizeof(double) * ntot);
  for (int q = 0; q < op->nperm; q++) {
    const int *p = op->perm[q];
    if (p[0] == 0 && p[1] == 1) continue; /* identity: already in t */
    size_t s0 = str[p[0]], s1 = str[p[1]], s2 = str[p[2]];
    /* the source stride of output axis b is that of axis p^{-1}(b); over a group
       this only relabels its elements */
    for (int i0 = 0; i0 < n; i0++)
      for (int i1 = 0; i1 < n; i1++) {
        double *restrict to = t + ((size_t)i0 * n + i1) * n;
        const double *from = a + i0 * s0 + i1 * s1;
        for (int i2 = 0; i2 < n; i2++) to[i2] += from[i2 * s2];
      }
  }
  const double f = 1.0 / op->nperm;
  for (size_t i = 0; i < ntot; i++) a[i] = f * t[i];
}


void ks_collision_lr_free(lr_fac *f) {
  free(f->r);
  free(f->s);
  free(f->ca);
  free(f->cw);
}

static int gl_nodes(int n, double lo, double hi, double *x, double *w) {
  gsl_integration_glfixed_table *t = gsl_integration_glfixed_table_alloc((size_t)n);
  if (!t) return KS_ENOMEM;
  for (int i = 0; i < n; i++) gsl_integration_glfixed_point(lo, hi, (size_t)i, &x[i], &w[i], t);
  gsl_integration_glfixed_table_free(t);
  return KS_OK;
}

static int choose_rank(const gsl_vector *S, int maxr, int want, double tol) {
  int P = 1;
  if (want > 0) P = want;
  else
    while (P < maxr && gsl_vector_get(S, (size_t)P) > tol * gsl_vector_get(S, 0)) P++;
  return P > maxr ? maxr : P;
}

static int lr_build(ks_collision *op, lr_fac *f) {
  memset(f, 0, sizeof *f);
  const double kmax = op->ku * (op->n / 2);
  const double X = sqrt((double)op->d) * kmax;
  if (op->m.kernel == KS_KERNEL_HARD && op->b == 0.0) {
    f->kind = 0;
    f->P = 1;
    return KS_OK;
  }
  int rc = KS_OK;
  gsl_matrix *Am = NULL, *V = NULL;
  gsl_vector *Sv = NULL, *work = NULL;
  double *wq = NULL, *wt = NULL;
  if (op->m.kernel == KS_KERNEL_HARD) {
    f->kind = 1;
    int Q = (int)ceil(0.5 * op->a * op->R * X) + 24;
    if (op->o.n_radial > 0) Q = op->o.n_radial;
    if (Q < 16) Q = 16;
    if (Q > 400) Q = 400;
    /* weighted SVD (lr_weight > 0): rows e^{-r^2/8}, columns e^{-y^2/8}, i.e. the
     * square roots of the pair density and spectrum of a unit-temperature state */
    const int wgt = op->o.lr_weight > 0;
    double Y = wgt ? fmin(X, 16.0) : fmin(X, 12.0);
    int Ny = (int)ceil(4 * op->b * op->R * Y / M_PI) + Q;
    f->Q = Q;
    f->r = malloc(sizeof(double) * Q);
    wq = malloc(sizeof(double) * Q);
    Am = gsl_matrix_alloc((size_t)(2 * Ny), (size_t)Q);
    V = gsl_matrix_alloc((size_t)Q, (size_t)Q);
    Sv = gsl_vector_alloc((size_t)Q);
    if (!f->r || !wq || !Am || !V || !Sv) { rc = KS_ENOMEM; goto out; }
    if ((rc = gl_nodes(Q, 0, op->R, f->r, wq))) goto out;
    for (int s = 0; s < Ny; s++) {
      double y = Y * s / (Ny - 1);
      double cwt = wgt ? exp(-y * y / 8) : 1.0;
      for (int q = 0; q < Q; q++) {
        double D = sqrt(wq[q] * f->r[q]) * (wgt ? exp(-f->r[q] * f->r[q] / 8) : 1.0);
        gsl_matrix_set(Am, (size_t)s, (size_t)q, cwt * D * cos(op->b * f->r[q] * y));
        gsl_matrix_set(Am, (size_t)(Ny + s), (size_t)q, cwt * D * sin(op->b * f->r[q] * y));
      }
    }
    work = gsl_vector_alloc((size_t)Q);
    if (!work || gsl_linalg_SV_decomp(Am, V, Sv, work)) { rc = KS_ENUMERIC; goto out; }
    int P = choose_rank(Sv, Q, op->o.n_rank, op->svd_tol);
    f->P = P;
    f->ca = malloc(sizeof(double) * Q * P);
    f->cw = malloc(sizeof(double) * Q * P);
    if (!f->ca || !f->cw) { rc = KS_ENOMEM; goto out; }
    for (int q = 0; q < Q; q++)
      for (int p = 0; p < P; p++) {
        double D = sqrt(wq[q] * f->r[q]), rho = wgt ? exp(-f->r[q] * f->r[q] / 8) : 1.0;
        double v = gsl_matrix_get(V, (size_t)q, (size_t)p);
        f->ca[q * P + p] = D / rho * v; /* E ~ D^{-1} V V^T D E, D = sqrt(w r) rho */
        f->cw[q * P + p] = D * rho * v;
      }
  } else {
    f->kind = 2;
    int Q = op->o.n_radial > 0 ? op->o.n_radial : (int)ceil(0.5 * op->R * X) + 48;
    if (Q < 16) Q = 16;
    if (Q > 400) Q = 400;
    int T = Q;
    f->Q = Q;
    f->T = T;
    f->r = malloc(sizeof(double) * Q);
    f->s = malloc(sizeof(double) * T);
    wq = malloc(sizeof(double) * Q);
    wt = malloc(sizeof(double) * T);
    Am = gsl_matrix_alloc((size_t)Q, (size_t)T);
    V = gsl_matrix_alloc((size_t)T, (size_t)T);
    Sv = gsl_vector_alloc((size_t)T);
    if (!f->r || !f->s || !wq || !wt || !Am || !V || !Sv) { rc = KS_ENOMEM; goto out; }
    if ((rc = gl_nodes(Q, 0, op->R, f->r, wq)) || (rc = gl_nodes(T, 0, op->Rp, f->s, wt)))
      goto out;
    for (int t = 0; t < T; t++)
      if (op->d == 3) wt[t] *= 2 * M_PI * f->s[t];
    for (int q = 0; q < Q; q++)
      for (int t = 0; t < T; t++) {
        double r = f->r[q], s = f->s[t];
        gsl_matrix_set(Am, (size_t)q, (size_t)t, sqrt(wq[q] * wt[t]) * r / sqrt(r * r + s * s));
      }
    work = gsl_vector_alloc((size_t)T);
    if (!work || gsl_linalg_SV_decomp(Am, V, Sv, work)) { rc = KS_ENUMERIC; goto out; }
    int P = choose_rank(Sv, T, op->o.n_rank, op->svd_tol);
    f->P = P;
    f->ca = malloc(sizeof(double) * Q * P);
    f->cw = malloc(sizeof(double) * T * P);
    if (!f->ca || !f->cw) { rc = KS_ENOMEM; goto out; }
    for (int p = 0; p < P; p++) {
      double sp = sqrt(gsl_vector_get(Sv, (size_t)p));
      for (int q = 0; q < Q; q++) f->ca[q * P + p] = sqrt(wq[q]) * gsl_matrix_get(Am, (size_t)q, (size_t)p) * sp;
      for (int t = 0; t < T; t++) f->cw[t * P + p] = sqrt(wt[t]) * gsl_matrix_get(V, (size_t)t, (size_t)p) * sp;
    }
  }
out:
  free(wq);
  free(wt);
  if (Am) gsl_matrix_free(Am);
  if (V) gsl_matrix_free(V);
  if (Sv) gsl_vector_free(Sv);
  if (work) gsl_vector_free(work);
  return rc;
}

void ks_collision_axis_exp(const ks_collision *op, const lr_fac *f, const double *nv,
                           double complex *ea, double complex *eb) {
  const int d = op->d, n = op->n;
  /* per-axis exponentials: ea[(q*d+ax)*n + j] = e^{i sa r_q k_j n_ax} */
  if (f->kind != 0)
    for (int q = 0; q < f->Q; q++)
      for (int ax = 0; ax < d; ax++)
        for (int j = 0; j < n; j++) {
          double kx = op->ku * kidx(j, n) * nv[ax];
          double sa = f->kind == 1 ? op->a : 1.0;
          ea[((size_t)q * d + ax) * n + j] = cexp(I * sa * f->r[q] * kx);
          eb[((size_t)q * d + ax) * n + j] = cexp(-I * op->b * f->r[q] * kx);
        }
}

void ks_collision_table_mode(const ks_collision *op, const lr_fac *f, const double *nv, const int j[3],
                             const double complex *ea, const double complex *eb,
                             double complex *A, double complex *W, size_t nh, size_t idx) {
  const int d = op->d, n = op->n, P = f->P, Q = f->Q;
  int nyq = 0;
  double k[3] = {0, 0, 0};
  for (int ax = 0; ax < d; ax++) {
    if (j[ax] == n / 2) nyq = 1;
    k[ax] = op->ku * kidx(j[ax], n);
  }
  if (nyq) {
    for (int p = 0; p < P; p++) A[(size_t)p * nh + idx] = W[(size_t)p * nh + idx] = 0;
    return;
  }
  double x = k[0] * nv[0] + k[1] * nv[1] + k[2] * nv[2];
  double qp;
  if (d == 2) qp = -k[0] * nv[1] + k[1] * nv[0];
  else {
    double e0 = k[0] - x * nv[0], e1 = k[1] - x * nv[1], e2 = k[2] - x * nv[2];
    qp = sqrt(e0 * e0 + e1 * e1 + e2 * e2);
  }
  if (f->kind == 0) {
    A[idx] = rint_exp(x, op->R);
    W[idx] = fperp(d, qp, op->Rp);
    return;
  }
  double complex sa[512], sw[512];
  for (int p = 0; p < P; p++) sa[p] = sw[p] = 0;
  for (int q = 0; q < Q; q++) {
    double complex e = 1, e2 = 1;
    for (int ax = 0; ax < d; ax++) {
      e *= ea[((size_t)q * d + ax) * n + j[ax]];
      if (f->kind == 1) e2 *= eb[((size_t)q * d + ax) * n + j[ax]];
    }
    const double *c = f->ca + (size_t)q * P;
    for (int p = 0; p < P; p++) sa[p] += c[p] * e;
    if (f->kind == 1) {
      const double *cw = f->cw + (size_t)q * P;
      for (int p = 0; p < P; p++) sw[p] += cw[p] * e2;
    }
  }
  if (f->kind == 1) {
    double fp = fperp(d, qp, op->Rp);
    for (int p = 0; p < P; p++) sw[p] *= fp;
  } else {
    for (int t = 0; t < f->T; t++) {
      double h = d == 2 ? 2 * cos(qp * f->s[t]) : gsl_sf_bessel_J0(qp * f->s[t]);
      const double *cw = f->cw + (size_t)t * P;
      for (int p = 0; p < P; p++) sw[p] += cw[p] * h;
    }
  }
  for (int p = 0; p < P; p++) {
    A[(size_t)p * nh + idx] = sa[p];
    W[(size_t)p * nh + idx] = sw[p];
  }
}

/* Fills the tables A, W for direction i (thread-safe; scratch from the caller). */
static void fill_tables(ks_collision *op, const lr_fac *f, int i, double complex *ea,
                        double complex *eb) {
  const int d = op->d, n = op->n, nl = op->nl;
  const double *nv = op->dir + 3 * (size_t)i * op->nrot;
  const size_t nh = op->nh;
  double complex *A = (double complex *)op->A + (size_t)i * f->P * nh;
  double complex *W = (double complex *)op->W + (size_t)i * f->P * nh;
  ks_collision_axis_exp(op, f, nv, ea, eb);
  for (size_t idx = 0; idx < nh; idx++) {
    int jl = (int)(idx % (size_t)nl), rest = (int)(idx / (size_t)nl);
    int j[3] = {0, 0, 0};
    if (d == 2) { j[0] = rest; j[1] = jl; }
    else { j[0] = rest / n; j[1] = rest % n; j[2] = jl; }
    ks_collision_table_mode(op, f, nv, j, ea, eb, A, W, nh, idx);
  }
}

void ks_collision_free(ks_collision **pop) {
  if (!pop || !*pop) return;
  ks_collision *op = *pop;
  if (op->p_r2c) fftw_destroy_plan(op->p_r2c);
  if (op->p_c2r) fftw_destroy_plan(op->p_c2r);
  if (op->p_c2r1) fftw_destroy_plan(op->p_c2r1);
  fftw_free(op->A);
  fftw_free(op->W);
  fftw_free(op->lossk);
  fftw_free(op->rin);
  fftw_free(op->lossr);
  fftw_free(op->F);
  fftw_free(op->S0);
  for (int t = 0; t < op->nthr; t++) {
    for (int k = 0; k < 4; k++) {
      if (k < 2 && op->G) fftw_free(op->G[2 * t + k]);
      if (op->S) fftw_free(op->S[4 * t + k]);
      if (op->u) fftw_free(op->u[4 * t + k]);
    }
    if (op->ph) fftw_free(op->ph[t]);
    if (op->acc) fftw_free(op->acc[t]);
  }
  free(op->G);
  free(op->S);
  free(op->u);
  free(op->ph);
  free(op->acc);
  fftw_free(op->lossc);
  fftw_free(op->symtmp);
  free(op->dir);
  free(op->dw);
  free(op->cax);
  free(op->rowmap);
  free(op->modemap);
  free(op);
  *pop = NULL;
}

void ks_collision_get_options(const ks_collision *op, ks_collision_options *o) {
  *o = op->o;
  o->n_dirs = op->ndir;
  o->n_rank = op->rank;
  o->R = op->R;
  o->R_perp = op->Rp;
  o->threads = op->nthr;
  o->symmetry = op->sym;
}

int ks_collision_symmetry(const ks_collision *op, int *group, int *order, int *fund) {
  if (!op) return KS_EINVAL;
  if (group) *group = op->sym;
  if (order) *order = op->horder;
  if (fund) *fund = op->sym > KS_SYM_NONE ? op->nrep : op->ndir;
  return KS_OK;
}

int ks_collision_time_fft(ks_collision *op, int repeat, double *sec) {
  if (!op || repeat < 0) return KS_EINVAL;
  if (repeat == 0) repeat = 7;
  double *tm = malloc(sizeof(double) * (size_t)repeat);
  if (!tm) return KS_ENOMEM;
  for (int r = 0; r < repeat; r++) {
    memset(op->S[0], 0, sizeof(fftw_complex) * op->nh);
    double t0 = ks_wall_seconds();
    fftw_execute_dft_c2r(op->p_c2r1, op->S[0], op->u[0]);
    tm[r] = ks_wall_seconds() - t0;
  }
  for (int i = 0; i < repeat; i++)
    for (int j = i + 1; j < repeat; j++)
      if (tm[j] < tm[i]) { double x = tm[i]; tm[i] = tm[j]; tm[j] = x; }
  op->t_fft = repeat % 2 ? tm[repeat / 2] : 0.5 * (tm[repeat / 2 - 1] + tm[repeat / 2]);
  free(tm);
  if (sec) *sec = op->t_fft;
  return KS_OK;
}

int ks_collision_fft_stats(const ks_collision *op, int *ffts, double *sec) {
  if (!op) return KS_EINVAL;
  if (ffts) *ffts = op->ffts;
  if (sec) *sec = op->t_fft;
  return KS_OK;
}

/* Bytes the operator allocates at its peak (inside create: the tables, the
 * per-thread buffers, the low-rank factors and the table scratch), from the
 * sizes fixed before the tables are allocated. */
static size_t collision_bytes(const ks_collision *op, const lr_fac *f) {
  const size_t nh = op->nh, ntot = op->ntot, T = (size_t)op->nthr, P = (size_t)f->P;
  const size_t cz = sizeof(fftw_complex), r8 = sizeof(double);
  const size_t nbuf = op->sym > KS_SYM_NONE ? 2 : 4;
  size_t b = 2 * (size_t)op->nrep * P * nh * cz;             /* A, W */
  b += nh * r8 + 2 * ntot * r8 + 2 * nh * cz;                 /* lossk, rin, lossr, F, S0 */
  b += T * (2 * nh * cz + nbuf * (nh * cz + ntot * r8) + 3 * (size_t)op->n * cz + ntot * r8);
  if (op->sym > KS_SYM_NONE) b += nh * cz + ntot * r8;        /* lossc, symtmp */
  b += (size_t)op->n * (size_t)op->nl * sizeof(int);          /* modemap (2D) */
  b += (size_t)op->nrot * (size_t)op->n * (size_t)op->n * sizeof(int); /* rowmap (3D) */
  b += (size_t)op->ndir * 4 * r8;                             /* dir, dw */
  b += 2 * (size_t)f->Q * P * r8;                             /* ca, cw */
  b += T * 2 * (size_t)f->Q * (size_t)op->d * (size_t)op->n * cz; /* ea, eb scratch */
  return b;
}

static int collision_build(const ks_grid *grid, const ks_model *model,
                           const ks_collision_options *opt, ks_collision **out, size_t *estimate);

int ks_collision_create(const ks_grid *grid, const ks_model *model,
                        const ks_collision_options *opt, ks_collision **out) {
  return collision_build(grid, model, opt, out, NULL);
}

int ks_collision_memory_estimate(const ks_grid *grid, const ks_model *model,
                                 const ks_collision_options *opt, size_t *bytes) {
  if (!bytes) return KS_EINVAL;
  *bytes = 0;
  ks_collision *op = NULL;
  return collision_build(grid, model, opt, &op, bytes);
}

int ks_collision_options_check(const ks_grid *grid, const ks_model *model, const ks_collision_options *o,
                               char *msg, size_t msglen) {
  char why[256] = "";
  int rc = KS_EINVAL;
  if (!grid || ks_grid_check(grid) != KS_OK) snprintf(why, sizeof why, "grid: invalid (dim, n or L)");
  else if (!model || ks_model_check(model, why, sizeof why) != KS_OK) {
    if (!why[0]) snprintf(why, sizeof why, "model: invalid");
  } else if (model->dim != grid->dim)
    snprintf(why, sizeof why, "model.dim = %d differs from grid.dim = %d", model->dim, grid->dim);
  else if (model->kernel == KS_KERNEL_MAXWELL && model->alpha != 1.0) {
    snprintf(why, sizeof why, "kernel maxwell needs alpha = 1 (got %g)", model->alpha);
    rc = KS_EUNSUPPORTED;
  } else if (o) {
    const double L2 = 2 * grid->L;
    if (o->threads > 4096) snprintf(why, sizeof why, "threads = %d: must be <= 4096", o->threads);
    else if (o->symmetry < KS_SYM_AUTO || o->symmetry > KS_SYM_FULL)
      snprintf(why, sizeof why, "symmetry = %d: not a group", o->symmetry);
    else if (o->dir_set < KS_DIRS_AUTO || o->dir_set > KS_DIRS_LEBEDEV)
      snprintf(why, sizeof why, "dir_set = %d: not a direction set", o->dir_set);
    else if (o->dir_set == KS_DIRS_LEBEDEV && grid->dim != 3)
      snprintf(why, sizeof why, "dir_set lebedev: needs d = 3 (got %d)", grid->dim);
    else if (o->n_rank < 0 || o->n_rank > 500) snprintf(why, sizeof why, "n_rank = %d: must be 0..500", o->n_rank);
    else if (o->n_dirs > 100000) snprintf(why, sizeof why, "n_dirs = %d: must be <= 100000", o->n_dirs);
    else if (o->n_radial < 0) snprintf(why, sizeof why, "n_radial = %d: must be >= 0", o->n_radial);
    else if (!isfinite(o->R) || o->R > L2)
      snprintf(why, sizeof why, "R = %g: must be <= 2L = %g (0: from L)", o->R, L2);
    else if (!isfinite(o->R_perp) || o->R_perp > L2)
      snprintf(why, sizeof why, "R_perp = %g: must be <= 2L = %g (0: the default)", o->R_perp, L2);
  }
  if (!why[0]) return KS_OK;
  if (msg && msglen) snprintf(msg, msglen, "%s", why);
  return rc;
}

int ks_collision_setup(const ks_grid *grid, const ks_model *model, const ks_collision_options *opt,
                       ks_collision **out, lr_fac *fo) {
  if (!out || !fo) return KS_EINVAL;
  *out = NULL;
  memset(fo, 0, sizeof *fo);
  int crc = ks_collision_options_check(grid, model, opt, NULL, 0);
  if (crc) return crc;
  ks_collision_options def;
  ks_collision_options_default(grid, &def);
  ks_collision_options o = opt ? *opt : def;
  if (o.n_dirs <= 0) o.n_dirs = def.n_dirs;
  if (o.threads <= 0) o.threads = 1;
  if (o.dir_set == KS_DIRS_AUTO) o.dir_set = KS_DIRS_PRODUCT;
  if (o.fftw_flags == 0) o.fftw_flags = FFTW_MEASURE;
  if (o.conservative == 0) o.conservative = 1;
  if (o.lr_weight == 0) o.lr_weight = def.lr_weight;

  ks_collision *op = calloc(1, sizeof *op);
  if (!op) return KS_ENOMEM;
  op->g = *grid;
  op->m = *model;
  op->o = o;
  op->d = grid->dim;
  op->n = grid->n;
  op->nl = grid->n / 2 + 1;
  op->nthr = o.threads;
  op->ntot = ks_grid_size(grid);
  op->nh = op->ntot / (size_t)op->n * (size_t)op->nl;
  op->ku = M_PI / grid->L;
  op->R = o.R > 0 ? o.R : 2 * grid->L / (1 + M_SQRT2);
  op->Rp = o.R_perp > 0 ? o.R_perp : grid->dim == 3 ? KS_COLLISION_RPERP_3D * op->R : op->R;
  op->a = 0.5 * (1 + model->alpha);
  op->b = 0.5 * (1 - model->alpha);
  op->svd_tol = o.lr_tol > 0 ? o.lr_tol : def.lr_tol;
  int rc = make_dirs(op, o.n_dirs);
  if (rc) goto fail;
  if ((rc = reduce_dirs(op, o.symmetry))) goto fail;
  op->o.symmetry = op->sym;
  if (op->d == 2) { /* A_{Rn}(k0, k1) = A_n(k1, -k0), conjugate symmetry for -k0 < 0 */
    const int n = op->n, nl = n / 2 + 1;
    op->modemap = malloc(sizeof(int) * (size_t)n * nl);
    if (!op->modemap) { rc = KS_ENOMEM; goto fail; }
    for (int j0 = 0; j0 < n; j0++)
      for (int j1 = 0; j1 < nl; j1++) {
        int u = j1, v = -kidx(j0, n), m;
        if (j0 == n / 2) v = n / 2; /* Nyquist: zero in every table */
        if (v >= 0) m = ((u + n) % n) * nl + v;
        else m = -1 - (((-u + n) % n) * nl + (-v));
        op->modemap[j0 * nl + j1] = m;
      }
  }
  if (op->d == 3) { /* A_{R^q n}(k) = A_n((R^T)^q k), R^T (k0, k1) = (k1, -k0) */
    const int n = op->n;
    op->rowmap = malloc(sizeof(int) * (size_t)op->nrot * n * n);
    if (!op->rowmap) { rc = KS_ENOMEM; goto fail; }
    for (int q = 0; q < op->nrot; q++)
      for (int j0 = 0; j0 < n; j0++)
        for (int j1 = 0; j1 < n; j1++) {
          int u = kidx(j0, n), v = kidx(j1, n);
          for (int t = 0; t < q; t++) {
            int x = u;
            u = v;
            v = -x;
          }
          op->rowmap[((size_t)q * n + j0) * n + j1] = ((u + n) % n) * n + (v + n) % n;
        }
  }
  op->cax = malloc(sizeof(double) * op->n);
  if (!op->cax) { rc = KS_ENOMEM; goto fail; }
  for (int j = 0; j < op->n; j++) op->cax[j] = ks_grid_coord(grid, j);

  lr_fac f;
  if ((rc = lr_build(op, &f))) { ks_collision_lr_free(&f); goto fail; }
  if (f.P > 512) { ks_collision_lr_free(&f); rc = KS_EINVAL; goto fail; }
  op->rank = f.P;
  *fo = f;
  *out = op;
  return KS_OK;
fail:
  ks_collision_free(&op);
  return rc;
}

/* With estimate != NULL: sizes only (the directions and the low-rank
 * factors are computed, no table is allocated); *out stays NULL. */
static int collision_build(const ks_grid *grid, const ks_model *model,
                           const ks_collision_options *opt, ks_collision **out, size_t *estimate) {
  if (!out) return KS_EINVAL;
  *out = NULL;
  lr_fac f;
  ks_collision *op = NULL;
  int rc = ks_collision_setup(grid, model, opt, &op, &f);
  if (rc) return rc;
  const ks_collision_options o = op->o;
  if (estimate) {
    *estimate = collision_bytes(op, &f);
    ks_collision_lr_free(&f);
    ks_collision_free(&op);
    return KS_OK;
  }
  const size_t nh = op->nh, ntot = op->ntot;
  const size_t tsz = (size_t)op->nrep * f.P * nh;
  op->A = fftw_alloc_complex(tsz);
  op->W = fftw_alloc_complex(tsz);
  op->lossk = fftw_alloc_real(nh);
  op->rin = fftw_alloc_real(ntot);
  op->lossr = fftw_alloc_real(ntot);
  op->F = fftw_alloc_complex(nh);
  op->S0 = fftw_alloc_complex(nh);
  if (!op->A || !op->W || !op->lossk || !op->rin || !op->lossr || !op->F || !op->S0) {
    ks_collision_lr_free(&f);
    rc = KS_ENOMEM;
    goto fail;
  }
  const size_t T = (size_t)op->nthr;
  op->G = calloc(2 * T, sizeof *op->G);
  op->S = calloc(4 * T, sizeof *op->S);
  op->u = calloc(4 * T, sizeof *op->u);
  op->ph = calloc(T, sizeof *op->ph);
  op->acc = calloc(T, sizeof *op->acc);
  if (!op->G || !op->S || !op->u || !op->ph || !op->acc) {
    ks_collision_lr_free(&f);
    rc = KS_ENOMEM;
    goto fail;
  }
  if (op->sym > KS_SYM_NONE) {
    op->lossc = fftw_alloc_complex(nh);
    op->symtmp = fftw_alloc_real(ntot);
    if (!op->lossc || !op->symtmp) {
      ks_collision_lr_free(&f);
      rc = KS_ENOMEM;
      goto fail;
    }
  }
  const int nbuf = op->sym > KS_SYM_NONE ? 2 : 4; /* reduced: S, u for n only */
  for (int t = 0; t < op->nthr; t++) {
    int bad = 0;
    for (int k = 0; k < nbuf; k++) {
      if (k < 2) bad |= !(op->G[2 * t + k] = fftw_alloc_complex(nh));
      bad |= !(op->S[4 * t + k] = fftw_alloc_complex(nh));
      bad |= !(op->u[4 * t + k] = fftw_alloc_real(ntot));
    }
    bad |= !(op->ph[t] = fftw_alloc_complex((size_t)3 * op->n));
    bad |= !(op->acc[t] = fftw_alloc_real(ntot));
    if (bad) {
      ks_collision_lr_free(&f);
      rc = KS_ENOMEM;
      goto fail;
    }
  }
  /* tables, in parallel over directions */
  {
    int err = 0;
    size_t esz = f.kind ? (size_t)f.Q * op->d * op->n : 1;
#pragma omp parallel num_threads(op->nthr)
    {
      double complex *ea = malloc(sizeof(double complex) * esz);
      double complex *eb = malloc(sizeof(double complex) * esz);
      /* every thread meets the worksharing loop (its barrier), also one
         whose scratch allocation failed: skipping it would deadlock */
#pragma omp for schedule(dynamic)
      for (int i = 0; i < op->nrep; i++) {
        if (ea && eb) fill_tables(op, &f, i, ea, eb);
        else {
#pragma omp atomic write
          err = 1;
        }
      }
      free(ea);
      free(eb);
    }
    ks_collision_lr_free(&f);
    if (err) { rc = KS_ENOMEM; goto fail; }
  }
  /* loss multiplier = gain factors at k = 0 */
  {
    const double complex *A = (const double complex *)op->A, *W = (const double complex *)op->W;
    const size_t rows = nh / (size_t)op->nl;
    memset(op->lossk, 0, sizeof(double) * nh);
    if (op->lossc) { /* reduced: one direction per orbit, complex (Hermitian) multiplier */
      double complex *Lc = (double complex *)op->lossc;
      memset(Lc, 0, sizeof(fftw_complex) * nh);
      for (int i = 0; i < op->nrep; i++)
        for (int p = 0; p < op->rank; p++) {
          const double complex *Ap = A + ((size_t)i * op->rank + p) * nh;
          const double complex *Wp = W + ((size_t)i * op->rank + p) * nh;
          for (size_t k = 0; k < nh; k++) Lc[k] += op->dw[i] * conj(Ap[k]) * Wp[k];
        }
    }
    for (int i = 0; i < op->npair; i++) /* n and -n give the same real part */
      for (int p = 0; p < op->rank; p++) {
        const int r = i / op->nrot, q = i % op->nrot;
        const double complex *Ap = A + ((size_t)r * op->rank + p) * nh;
        const double complex *Wp = W + ((size_t)r * op->rank + p) * nh;
        const int *rm = op->rowmap ? op->rowmap + (size_t)q * rows : NULL;
        if (op->modemap && q == 1) { /* conj on both factors leaves Re(conj(A) W) */
          for (size_t k = 0; k < nh; k++) {
            int mm = op->modemap[k], ks = mm >= 0 ? mm : -1 - mm;
            op->lossk[k] += 2 * op->dw[i] * creal(conj(Ap[ks]) * Wp[ks]);
          }
          continue;
        }
        for (size_t row = 0; row < rows; row++) {
          size_t kd = row * op->nl, ks = (rm ? (size_t)rm[row] : row) * op->nl;
          for (int jl = 0; jl < op->nl; jl++)
            op->lossk[kd + jl] += 2 * op->dw[i] * creal(conj(Ap[ks + jl]) * Wp[ks + jl]);
        }
      }
  }
  /* FFTW plans, all from this thread */
  {
    int dims[3] = {op->n, op->n, op->n};
    unsigned fl = o.fftw_flags;
    /* idempotent; the planner thread count is global, so it is restored below */
    if (!fftw_init_threads()) { rc = KS_EUNSUPPORTED; goto fail; }
    fftw_make_planner_thread_safe();
    const int saved = fftw_planner_nthreads();
    /* FFTW threads only pay for large transforms (and spin badly on a busy machine) */
    fftw_plan_with_nthreads(op->ntot >= 32768 ? op->nthr : 1);
    op->p_r2c = fftw_plan_dft_r2c(op->d, dims, op->rin, op->F, fl);
    op->p_c2r = fftw_plan_dft_c2r(op->d, dims, op->S0, op->lossr, fl);
    fftw_plan_with_nthreads(1); /* per-direction transforms run inside OpenMP */
    op->p_c2r1 = fftw_plan_dft_c2r(op->d, dims, op->S[0], op->u[0], fl);
    fftw_plan_with_nthreads(saved);
    if (!op->p_r2c || !op->p_c2r || !op->p_c2r1) { rc = KS_ENUMERIC; goto fail; }
  }
  op->ffts = op->sym > KS_SYM_NONE ? 2 + 2 * op->nrep * op->rank : 2 + 4 * op->npair * op->rank;
  op->t_fft = 0;
  *out = op;
  return KS_OK;
fail:
  ks_collision_free(&op);
  return rc;
}

/* Solves the (d+1) x (d+1) system M x = y in place (partial pivoting). */
static int small_solve(int m, double M[4][4], double *y) {
  for (int c = 0; c < m; c++) {
    int p = c;
    for (int r = c + 1; r < m; r++)
      if (fabs(M[r][c]) > fabs(M[p][c])) p = r;
    if (!(fabs(M[p][c]) > 0)) return KS_ENUMERIC;
    if (p != c) {
      for (int k = 0; k < m; k++) { double t = M[c][k]; M[c][k] = M[p][k]; M[p][k] = t; }
      double t = y[c]; y[c] = y[p]; y[p] = t;
    }
    for (int r = c + 1; r < m; r++) {
      double fct = M[r][c] / M[c][c];
      for (int k = c; k < m; k++) M[r][k] -= fct * M[c][k];
      y[r] -= fct * y[c];
    }
  }
  for (int c = m - 1; c >= 0; c--) {
    for (int k = c + 1; k < m; k++) y[c] -= M[c][k] * y[k];
    y[c] /= M[c][c];
  }
  return KS_OK;
}

/* Mass + momentum correction J += |phi| (l0 + l.c), least squares
 * (|wref| instead of |phi| when frozen weights are set).  The sums: s[0] =
 * sum w, s[1 + a] = sum w c_a, s[4 + 3a + b] = sum w c_a c_b, s[13] = sum J,
 * s[14 + a] = sum J c_a, with w = |phi|. */
void ks_collision_conserve_sums(const ks_collision *op, const double *phi, double *J, size_t row0,
                                size_t row1, double s[KS_CONSERVE_NSUM]) {
  const int n = op->n, d = op->d;
  double *sw = s, *swc = s + 1, *sj = s + 13, *sjc = s + 14;
  double (*swcc)[3] = (double (*)[3])(s + 4);
  for (size_t row = row0; row < row1; row++) {
    const int j0 = d == 2 ? (int)row : (int)(row / (size_t)n), j1 = (int)(row % (size_t)n);
    double *Jr = J + (row - row0) * (size_t)n;
    const double *pr = phi + (row - row0) * (size_t)n;
    if (j0 == 0 || (d == 3 && j1 == 0)) { /* periodic seam c = -L: see header comment */
      memset(Jr, 0, sizeof(double) * (size_t)n);
      continue;
    }
    Jr[0] = 0.0;
    const double c0 = op->cax[j0], c1 = op->cax[j1];
    double rw = 0, rwc = 0, rwcc = 0, rj = 0, rjc = 0;
    for (int k = 1; k < n; k++) {
      const double w = fabs(pr[k]), c = op->cax[k];
      rw += w;
      rwc += w * c;
      rwcc += w * c * c;
      rj += Jr[k];
      rjc += Jr[k] * c;
    }
    /* accumulate sums of w e_a e_b and J e_a with e = (1, c) */
    const int last = d - 1; /* the fast axis */
    const double cr[3] = {c0, d == 3 ? c1 : 0, 0};
    *sw += rw;
    *sj += rj;
    for (int a = 0; a < last; a++) {
      swc[a] += rw * cr[a];
      sjc[a] += rj * cr[a];
      for (int b = 0; b < last; b++) swcc[a][b] += rw * cr[a] * cr[b];
      swcc[a][last] += rwc * cr[a];
      swcc[last][a] += rwc * cr[a];
    }
    swc[last] += rwc;
    sjc[last] += rjc;
    swcc[last][last] += rwcc;
  }
}

int ks_collision_conserve_solve(const ks_collision *op, const double s[KS_CONSERVE_NSUM], double y[4]) {
  const int d = op->d;
  double M[4][4] = {{0}};
  M[0][0] = s[0];
  y[0] = -s[13];
  for (int a = 0; a < d; a++) {
    M[0][a + 1] = M[a + 1][0] = s[1 + a];
    y[a + 1] = -s[14 + a];
    for (int b = 0; b < d; b++) M[a + 1][b + 1] = s[4 + 3 * a + b];
  }
  return small_solve(d + 1, M, y);
}

void ks_collision_conserve_add(const ks_collision *op, const double y[4], const double *phi, double *J,
                               size_t row0, size_t row1) {
  const int n = op->n, d = op->d;
  for (size_t row = row0; row < row1; row++) {
    const int j0 = d == 2 ? (int)row : (int)(row / (size_t)n), j1 = (int)(row % (size_t)n);
    if (j0 == 0 || (d == 3 && j1 == 0)) continue;
    double base = y[0] + y[1] * op->cax[j0] + (d == 3 ? y[2] * op->cax[j1] : 0.0);
    const double yl = y[d];
    double *Jr = J + (row - row0) * (size_t)n;
    const double *pr = phi + (row - row0) * (size_t)n;
    for (int k = 1; k < n; k++) Jr[k] += fabs(pr[k]) * (base + yl * op->cax[k]);
  }
}

static int conserve(const ks_collision *op, const double *phi, double *J) {
  if (op->wref) phi = op->wref;
  const size_t rows = op->ntot / (size_t)op->n;
  double s[KS_CONSERVE_NSUM] = {0}, y[4] = {0};
  ks_collision_conserve_sums(op, phi, J, 0, rows, s);
  int rc = ks_collision_conserve_solve(op, s, y);
  if (rc) return rc;
  ks_collision_conserve_add(op, y, phi, J, 0, rows);
  return KS_OK;
}

/* e^{i D l.n} f_l into g and, when gb is given, the conjugate phase into gb
 * (complex as 2 doubles); ph: 3n scratch. */
void ks_collision_phase_shift(const ks_collision *op, const double *nv, double D, const double *restrict f2,
                              double complex *ph, double *restrict g, double *restrict gb, int rows,
                              int ytr) {
  const int d = op->d, n = op->n, nl = op->nl;
  for (int ax = 0; ax < d; ax++)
    for (int j = 0; j < n; j++) ph[ax * n + j] = cexp(I * D * op->ku * kidx(j, n) * nv[ax]);
  const double *pl = (const double *)ph + 2 * (size_t)(d - 1) * n;
  for (int row = 0; row < rows; row++) {
    int j0 = d == 2 ? row : row / n, j1 = row % n;
    if (ytr >= 0) { /* transposed slab: row = (y - ytr) n + x */
      j0 = row % n;
      j1 = ytr + row / n;
    }
    double complex pr = ph[j0];
    if (d == 3) pr *= ph[n + j1];
    const double prr = creal(pr), pri = cimag(pr);
    const size_t k0 = 2 * (size_t)row * nl;
    for (int jl = 0; jl < nl; jl++) {
      double tr = prr * pl[2 * jl] - pri * pl[2 * jl + 1];
      double ti = prr * pl[2 * jl + 1] + pri * pl[2 * jl];
      double fr = f2[k0 + 2 * jl], fi = f2[k0 + 2 * jl + 1];
      g[k0 + 2 * jl] = fr * tr - fi * ti;
      g[k0 + 2 * jl + 1] = fr * ti + fi * tr;
      if (gb) { /* the conjugate phase, for -n */
        gb[k0 + 2 * jl] = fr * tr + fi * ti;
        gb[k0 + 2 * jl + 1] = fi * tr - fr * ti;
      }
    }
  }
}

/* s1 = a g, s2 = w g (complex as 2 doubles); AVX2 clone chosen at load time. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define KS_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define KS_CLONES
#endif
KS_CLONES void ks_collision_mul2(const double *restrict a2, const double *restrict w2, const double *restrict gp,
                           double *restrict s1, double *restrict s2, size_t nh) {
  for (size_t k = 0; k < 2 * nh; k += 2) {
    const double pr = gp[k], pi = gp[k + 1];
    s1[k] = a2[k] * pr - a2[k + 1] * pi;
    s1[k + 1] = a2[k] * pi + a2[k + 1] * pr;
    s2[k] = w2[k] * pr - w2[k + 1] * pi;
    s2[k + 1] = w2[k] * pi + w2[k + 1] * pr;
  }
}

KS_CLONES static void acc_uv(double *restrict acc, double w, const double *restrict u, const double *restrict v,
                             size_t n) {
  for (size_t k = 0; k < n; k++) acc[k] += w * u[k] * v[k];
}

/* An apply in three steps (also the item split of collision_mpi.c):
 * prepare: F = scaled r2c of phi (reduced: of P phi, the average over H)
 * and the loss factor lossr; items: the gain items, (fundamental direction,
 * rank term) when reduced (2 c2r each), antipodal direction pairs otherwise
 * (4 P c2r each), accumulated per thread; finish: J from the accumulators. */
const double *ks_collision_prepare(ks_collision *op, const double *phi) {
  const size_t nh = op->nh, ntot = op->ntot;
  const double scale = 1.0 / (double)ntot;
  const int reduced = op->sym > KS_SYM_NONE;
  memcpy(op->rin, phi, sizeof(double) * ntot);
  if (reduced) ks_collision_sym_average(op, op->rin);
  fftw_execute_dft_r2c(op->p_r2c, op->rin, op->F); /* preserves rin (out of place r2c) */
  double complex *F = (double complex *)op->F;
  for (size_t i = 0; i < nh; i++) F[i] *= scale;
  double complex *S0 = (double complex *)op->S0;
  if (reduced) {
    const double complex *Lc = (const double complex *)op->lossc;
    for (size_t i = 0; i < nh; i++) S0[i] = Lc[i] * F[i];
  } else
    for (size_t i = 0; i < nh; i++) S0[i] = op->lossk[i] * F[i];
  fftw_execute_dft_c2r(op->p_c2r, op->S0, op->lossr);
  return reduced ? op->rin : phi;
}

int ks_collision_items(const ks_collision *op) {
  return op->sym > KS_SYM_NONE ? op->nrep * op->rank : op->npair;
}

/* Reduced item it = (i, p): one direction per H-orbit; *last caches the
 * phase-shifted F of direction i in G[2t]. */
static void gain_reduced(ks_collision *op, int t, int it, double D, int *last) {
  const size_t nh = op->nh, ntot = op->ntot;
  const int P = op->rank, i = it / P, p = it % P;
  const double complex *A = (const double complex *)op->A, *W = (const double complex *)op->W;
  double *restrict u1 = op->u[4 * t], *restrict v1 = op->u[4 * t + 1];
  double *restrict s1 = (double *)op->S[4 * t], *restrict s2 = (double *)op->S[4 * t + 1];
  double *restrict ga = (double *)op->G[2 * t];
  const double *gp = D != 0.0 ? ga : (const double *)op->F;
  if (i != *last && D != 0.0)
    ks_collision_phase_shift(op, op->dir + 3 * i, D, (const double *)op->F, (double complex *)op->ph[t], ga, NULL,
                             (int)(nh / (size_t)op->nl), -1);
  *last = i;
  const double *restrict a2 = (const double *)(A + ((size_t)i * P + p) * nh);
  const double *restrict w2 = (const double *)(W + ((size_t)i * P + p) * nh);
  ks_collision_mul2(a2, w2, gp, s1, s2, nh);
  fftw_execute_dft_c2r(op->p_c2r1, (fftw_complex *)s1, u1);
  fftw_execute_dft_c2r(op->p_c2r1, (fftw_complex *)s2, v1);
  acc_uv(op->acc[t], op->dw[i], u1, v1, ntot);
}

/* Full item i: the direction pair n, -n with all rank terms. */
static void gain_pair(ks_collision *op, int t, int i, double D) {
  const size_t nh = op->nh, ntot = op->ntot;
  const int nl = op->nl, P = op->rank;
  const double complex *A = (const double complex *)op->A, *W = (const double complex *)op->W;
  double complex *ph = (double complex *)op->ph[t];
  double *restrict acc = op->acc[t];
  double *restrict u1 = op->u[4 * t], *restrict v1 = op->u[4 * t + 1];
  double *restrict u2 = op->u[4 * t + 2], *restrict v2 = op->u[4 * t + 3];
  double *restrict s1 = (double *)op->S[4 * t], *restrict s2 = (double *)op->S[4 * t + 1];
  double *restrict s3 = (double *)op->S[4 * t + 2], *restrict s4 = (double *)op->S[4 * t + 3];
  /* G+ = e^{i D l.n} f_l for n, G- = conj phase for -n */
  const double *nv = op->dir + 3 * i;
  const double *gp = (const double *)op->F, *gm = (const double *)op->F;
  if (D != 0.0) {
    double *restrict ga = (double *)op->G[2 * t], *restrict gb = (double *)op->G[2 * t + 1];
    ks_collision_phase_shift(op, nv, D, (const double *)op->F, ph, ga, gb, (int)(nh / (size_t)nl), -1);
    gp = ga;
    gm = gb;
  }
  const double w = op->dw[i];
  const int r = i / op->nrot, q = i % op->nrot;
  const int *rm = op->rowmap ? op->rowmap + (size_t)q * (nh / (size_t)nl) : NULL;
  const int rows = (int)(nh / (size_t)nl);
  for (int p = 0; p < P; p++) {
    const double *restrict a2 = (const double *)(A + ((size_t)r * P + p) * nh);
    const double *restrict w2 = (const double *)(W + ((size_t)r * P + p) * nh);
    if (op->modemap && q == 1) {
      const int *mmap = op->modemap;
      for (size_t k2 = 0; k2 < nh; k2++) {
        const int mm = mmap[k2];
        const size_t kk = 2 * (size_t)(mm >= 0 ? mm : -1 - mm), k = 2 * k2;
        const double sg = mm >= 0 ? 1.0 : -1.0;
        ks_collision_factor_products(a2[kk], sg * a2[kk + 1], w2[kk], sg * w2[kk + 1], gp + k, gm + k,
                                     s1 + k, s2 + k, s3 + k, s4 + k);
      }
    } else {
      for (int row = 0; row < rows; row++) {
        const size_t kd = 2 * (size_t)row * nl, ks = 2 * (size_t)(rm ? rm[row] : row) * nl;
        for (int jl = 0; jl < 2 * nl; jl += 2)
          ks_collision_factor_products(a2[ks + jl], a2[ks + jl + 1], w2[ks + jl], w2[ks + jl + 1],
                                       gp + kd + jl, gm + kd + jl, s1 + kd + jl, s2 + kd + jl,
                                       s3 + kd + jl, s4 + kd + jl);
      }
    }
    fftw_execute_dft_c2r(op->p_c2r1, (fftw_complex *)s1, u1);
    fftw_execute_dft_c2r(op->p_c2r1, (fftw_complex *)s2, v1);
    fftw_execute_dft_c2r(op->p_c2r1, (fftw_complex *)s3, u2);
    fftw_execute_dft_c2r(op->p_c2r1, (fftw_complex *)s4, v2);
    for (size_t k = 0; k < ntot; k++) acc[k] += w * (u1[k] * v1[k] + u2[k] * v2[k]);
  }
}

void ks_collision_gain_item(ks_collision *op, int t, int it, double D, int *last) {
  if (op->sym > KS_SYM_NONE) gain_reduced(op, t, it, D, last);
  else gain_pair(op, t, it, D);
}

int ks_collision_finish(ks_collision *op, const double *phis, double *J) {
  const size_t ntot = op->ntot;
  const int T = op->nthr;
  const double ge = op->m.ge;
  for (size_t k = 0; k < ntot; k++) {
    double s = 0;
    for (int t = 0; t < T; t++) s += op->acc[t][k];
    J[k] = ge * (s - phis[k] * op->lossr[k]);
  }
  if (op->sym > KS_SYM_NONE) ks_collision_sym_average(op, J);
  if (op->o.conservative > 0) return conserve(op, phis, J);
  return KS_OK;
}

int ks_collision_set_weights(ks_collision *op, const double *w) {
  if (!op) return KS_EINVAL;
  op->wref = w;
  return KS_OK;
}

int ks_collision_apply(ks_collision *op, const double *phi, double D, double *J) {
  if (!op || !phi || !J || !(D >= 0.0) || !isfinite(D)) return KS_EINVAL;
  const double *phis = ks_collision_prepare(op, phi);
  const int nitem = ks_collision_items(op);
#pragma omp parallel num_threads(op->nthr)
  {
    int t = omp_get_thread_num(), last = -1;
    memset(op->acc[t], 0, sizeof(double) * op->ntot);
#pragma omp for schedule(static)
    for (int it = 0; it < nitem; it++) ks_collision_gain_item(op, t, it, D, &last);
  }
  return ks_collision_finish(op, phis, J);
}
