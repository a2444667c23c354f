/* collision_internal.h — private state and pieces of the collision operator
 * shared by collision.c (serial) and collision_mpi.c (FFTW-MPI slabs, only
 * with KS_HAVE_MPI): the direction set, its symmetry reduction, the low-rank
 * factors, the per-mode table entries, the phase shift, the symmetry average
 * and the mass/momentum correction. */
#ifndef KS_COLLISION_INTERNAL_H
#define KS_COLLISION_INTERNAL_H

#include "kinsolve/ks_collision.h"

#include <complex.h>
#include <stddef.h>
#include <fftw3.h>

struct ks_collision {
  ks_grid g;
  ks_model m;
  ks_collision_options o;
  const double *wref; /* NULL, or the frozen weights of conserve (ks_collision_set_weights) */
  int d, n, nl, nthr, ndir, npair, nrot, nrep, rank;
  int *rowmap; /* d = 3: [nrot][n*n] source row of the table for rotation q */
  int *modemap; /* d = 2: [nh] source mode for the 90-degree rotation, <0: -1-idx, conjugate */
  size_t ntot, nh;
  double ku, R, Rp, a, b, svd_tol;
  double *dir, *dw, *cax;
  fftw_complex *A, *W;   /* [nrep][rank][nh]; direction i + npair = -(direction i),
                            direction r*nrot + q = (rot90 about z)^q (direction r*nrot);
                            reduced: one table per fundamental direction */
  double *lossk;         /* [nh] */
  double *rin, *lossr;   /* [ntot] */
  fftw_complex *F, *S0;  /* [nh] */
  /* per thread t: G[2t..], S[4t..], u[4t..], ph[t], acc[t] */
  fftw_complex **G, **S, **ph;
  double **u, **acc;
  fftw_plan p_r2c, p_c2r, p_c2r1;
  int ffts;
  double t_fft;
  /* symmetry reduction (sym > KS_SYM_NONE): group H = reflections x perms */
  int sym, horder, nperm, perm[6][3];
  fftw_complex *lossc;   /* [nh] sum over fundamental directions of w conj(A) W */
  double *symtmp;        /* [ntot] */
};

/* Low-rank factors: A_p(x) = sum_q ca[q][p] e^{i sa r_q x} (l-side) and
 * W_p = F_perp * sum_q cw[q][p] e^{-i b r_q x} (hard) or sum_t cw[t][p] h_t(q)
 * (Maxwell).  Computed once at create. */
typedef struct lr_fac {
  int kind; /* 0 = hard alpha=1 analytic, 1 = hard SVD, 2 = Maxwell SVD */
  int Q, T, P;
  double *r, *s, *ca, *cw; /* ca[q*P+p], cw[q*P+p] */
} lr_fac;

/* Checks the arguments and computes everything the tables need: direction
 * set (with its symmetry reduction), rotation maps, coordinates and the
 * low-rank factors *f (op->rank = f->P).  No table or FFTW buffer is
 * allocated.  On failure *out is NULL and f needs no freeing. */
int ks_collision_setup(const ks_grid *grid, const ks_model *model, const ks_collision_options *opt,
                       ks_collision **out, lr_fac *f);
void ks_collision_lr_free(lr_fac *f);
/* Per-axis exponentials of direction nv for ks_collision_table_mode
 * (ea, eb: Q d n each). */
void ks_collision_axis_exp(const ks_collision *op, const lr_fac *f, const double *nv,
                           double complex *ea, double complex *eb);
/* The table entries A_p, W_p (p < P, stride nh) at position idx for the mode
 * of index triple j (j[2] unused in 2D). */
void ks_collision_table_mode(const ks_collision *op, const lr_fac *f, const double *nv, const int j[3],
                             const double complex *ea, const double complex *eb,
                             double complex *A, double complex *W, size_t nh, size_t idx);
/* e^{i D l.n} f_l into g (and the conjugate phase into gb if not NULL) over
 * `rows` rows of nl modes.  ytr < 0: the serial layout; ytr >= 0 (d = 3): the
 * transposed slab of FFTW-MPI, row = (y - ytr) n + x. */
void ks_collision_phase_shift(const ks_collision *op, const double *nv, double D, const double *f2,
                              double complex *ph, double *g, double *gb, int rows, int ytr);
/* a <- average of a over the group H in use (full grid array). */
void ks_collision_sym_average(const ks_collision *op, double *a);
/* Mass/momentum correction in three steps: sums over rows [row0, row1) of
 * the grid (phi, J point at row0), then the solve, then the update. */
#define KS_CONSERVE_NSUM 17
void ks_collision_conserve_sums(const ks_collision *op, const double *phi, double *J, size_t row0,
                                size_t row1, double s[KS_CONSERVE_NSUM]);
int ks_collision_conserve_solve(const ks_collision *op, const double s[KS_CONSERVE_NSUM], double y[4]);
void ks_collision_conserve_add(const ks_collision *op, const double y[4], const double *phi, double *J,
                               size_t row0, size_t row1);
/* An apply in steps (ks_collision_apply = prepare, every item, finish):
 * prepare computes F and the loss and returns the phi the gain and the
 * correction use (P phi when reduced); gain_item adds item it (0 <= it <
 * ks_collision_items) into op->acc[t] (zeroed by the caller), *last = -1
 * before the first item of a thread; finish forms J from acc[0..nthr-1]. */
const double *ks_collision_prepare(ks_collision *op, const double *phi);
int ks_collision_items(const ks_collision *op);
void ks_collision_gain_item(ks_collision *op, int t, int it, double D, int *last);
int ks_collision_finish(ks_collision *op, const double *phis, double *J);
/* s1 = a g, s2 = w g (complex as 2 doubles) over nh modes. */
void ks_collision_mul2(const double *a2, const double *w2, const double *gp, double *s1, double *s2,
                       size_t nh);
/* A G+, W G+, conj(A) G-, conj(W) G- for one mode. */
static inline void ks_collision_factor_products(double ar, double ai, double wr, double wi,
                                                const double *restrict gp, const double *restrict gm,
                                                double *restrict s1, double *restrict s2,
                                                double *restrict s3, double *restrict s4) {
  const double pr = gp[0], pi = gp[1], mr = gm[0], mi = gm[1];
  s1[0] = ar * pr - ai * pi;
  s1[1] = ar * pi + ai * pr;
  s2[0] = wr * pr - wi * pi;
  s2[1] = wr * pi + wi * pr;
  s3[0] = ar * mr + ai * mi;
  s3[1] = ar * mi - ai * mr;
  s4[0] = wr * mr + wi * mi;
  s4[1] = wr * mi - wi * mr;
}

#endif
