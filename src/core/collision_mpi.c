/* collision_mpi.c — the Fourier-spectral collision term n*J_B[phi] of eq.
 * (3.7) for the Delta rule (2.1)-(2.2), d = 3, with FFTW-MPI slab transforms
 * (ks_collision_mpi.h).  The method is that of collision.c, whose pieces it
 * uses (collision_internal.h): the same directions, low-rank factors, table
 * entries, phase shift, symmetry average and correction.  What differs:
 *  - the r2c/c2r transforms are fftw_mpi plans with FFTW_MPI_TRANSPOSED_OUT
 *    (r2c) and FFTW_MPI_TRANSPOSED_IN (c2r): the modes stay in the
 *    transposed y-slab layout, mode (x, y, z) at ((y - y1) n + x) nl + z, and
 *    each transform contains one global transpose;
 *  - tables and every product are local to the rank's modes;
 *  - the symmetry average works on the whole grid (MPI_Allgatherv of phi and
 *    of J), and the correction's 17 sums are added by MPI_Allreduce;
 *  - without a symmetry group every direction of the half set has its own
 *    table (the serial module shares one between 90-degree rotations, which
 *    would need modes of other ranks).
 * The item split (KS_MPI_ITEMS) instead runs the serial operator's steps
 * (collision.c: prepare, a block of gain items, finish) on every rank, with
 * the gain summed by one MPI_Allreduce.
 * Only the summation order differs from the serial operator.  Compiled only
 * with KS_HAVE_MPI (KS_MPI=ON). */
#ifdef KS_HAVE_MPI
#include "kinsolve/ks_collision_mpi.h"

#include "collision_internal.h"

#include <complex.h>
#include <fftw3-mpi.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct ks_collision_mpi {
  ks_collision *b; /* slabs: directions, reduction, coordinates, no tables; items: the serial operator */
  int items, it0, it1; /* KS_MPI_ITEMS: this rank's gain items [it0, it1) */
  MPI_Comm comm;
  int rank, size, full, ntab, P, ffts;
  ptrdiff_t n0, x0, n1, y1, alloc;
  size_t nh, nslab;      /* local modes n1 n nl; local grid points n0 n^2 */
  int *counts, *displs;  /* slab sizes and offsets of all ranks (gathers) */
  fftw_complex *A, *W;   /* [ntab][P][nh] */
  fftw_complex *lossc;   /* [nh] */
  fftw_complex *F, *S0, *S[4], *G[2];
  double *rin, *lossr, *u[4]; /* padded real slabs n0 n 2nl */
  double *acc;           /* [nslab] */
  double *fa, *fb;       /* [n^3] whole grid, for the symmetry average */
  double complex *ph;    /* [3n] */
  fftw_plan p_r2c, p_c2r;
  double t_fft, t_exch, t_wait;
  long napply;
};

void ks_collision_mpi_free(ks_collision_mpi **pop) {
  if (!pop || !*pop) return;
  ks_collision_mpi *op = *pop;
  if (op->p_r2c) fftw_destroy_plan(op->p_r2c);
  if (op->p_c2r) fftw_destroy_plan(op->p_c2r);
  fftw_free(op->A);
  fftw_free(op->W);
  fftw_free(op->lossc);
  fftw_free(op->F);
  fftw_free(op->S0);
  for (int k = 0; k < 4; k++) {
    fftw_free(op->S[k]);
    fftw_free(op->u[k]);
  }
  fftw_free(op->G[0]);
  fftw_free(op->G[1]);
  fftw_free(op->rin);
  fftw_free(op->lossr);
  fftw_free(op->acc);
  fftw_free(op->fa);
  fftw_free(op->fb);
  fftw_free(op->ph);
  free(op->counts);
  free(op->displs);
  ks_collision_free(&op->b);
  free(op);
  *pop = NULL;
}

/* Direction vector of table i: the half set (full) or the orbit representatives. */
static const double *tab_dir(const ks_collision_mpi *op, int i) { return op->b->dir + 3 * (size_t)i; }

static int mpi_alloc(ks_collision_mpi *op) {
  const ks_collision *b = op->b;
  const size_t nh = op->nh ? op->nh : 1, na = (size_t)(op->alloc > 0 ? op->alloc : 1);
  const size_t tsz = (size_t)op->ntab * op->P * nh;
  int bad = 0;
  bad |= !(op->A = fftw_alloc_complex(tsz));
  bad |= !(op->W = fftw_alloc_complex(tsz));
  bad |= !(op->lossc = fftw_alloc_complex(nh));
  bad |= !(op->F = fftw_alloc_complex(na));
  bad |= !(op->S0 = fftw_alloc_complex(na));
  bad |= !(op->rin = fftw_alloc_real(2 * na));
  bad |= !(op->lossr = fftw_alloc_real(2 * na));
  for (int k = 0; k < 4; k++) {
    bad |= !(op->S[k] = fftw_alloc_complex(na));
    bad |= !(op->u[k] = fftw_alloc_real(2 * na));
  }
  bad |= !(op->G[0] = fftw_alloc_complex(na));
  bad |= !(op->G[1] = fftw_alloc_complex(na));
  bad |= !(op->acc = fftw_alloc_real(op->nslab ? op->nslab : 1));
  bad |= !(op->ph = fftw_alloc_complex((size_t)3 * b->n));
  if (!op->full) {
    bad |= !(op->fa = fftw_alloc_real(b->ntot));
    bad |= !(op->fb = fftw_alloc_real(b->ntot));
    bad |= !(op->b->symtmp = fftw_alloc_real(b->ntot)); /* ks_collision_sym_average */
  }
  op->counts = malloc(sizeof(int) * (size_t)op->size);
  op->displs = malloc(sizeof(int) * (size_t)op->size);
  bad |= !op->counts || !op->displs;
  return bad ? KS_ENOMEM : KS_OK;
}

/* Tables of the local modes, and the loss multiplier (gain factors at k = 0). */
static int mpi_tables(ks_collision_mpi *op, const lr_fac *f) {
  const ks_collision *b = op->b;
  const int n = b->n, nl = b->nl, P = op->P;
  const size_t nh = op->nh, esz = f->kind ? (size_t)f->Q * 3 * n : 1;
  double complex *ea = malloc(sizeof(double complex) * esz), *eb = malloc(sizeof(double complex) * esz);
  if (!ea || !eb) {
    free(ea);
    free(eb);
    return KS_ENOMEM;
  }
  double complex *A = (double complex *)op->A, *W = (double complex *)op->W;
  double complex *Lc = (double complex *)op->lossc;
  for (size_t k = 0; k < nh; k++) Lc[k] = 0;
  for (int i = 0; i < op->ntab; i++) {
    const double *nv = tab_dir(op, i);
    double complex *Ai = A + (size_t)i * P * nh, *Wi = W + (size_t)i * P * nh;
    ks_collision_axis_exp(b, f, nv, ea, eb);
    for (size_t idx = 0; idx < nh; idx++) {
      const int z = (int)(idx % (size_t)nl), row = (int)(idx / (size_t)nl);
      const int j[3] = {row % n, (int)op->y1 + row / n, z};
      ks_collision_table_mode(b, f, nv, j, ea, eb, Ai, Wi, nh, idx);
    }
    /* reduced: sum of w conj(A) W over orbit representatives (complex);
       full: n and -n give 2 Re(conj(A) W) */
    for (int p = 0; p < P; p++)
      for (size_t k = 0; k < nh; k++) {
        const double complex t = b->dw[i] * conj(Ai[(size_t)p * nh + k]) * Wi[(size_t)p * nh + k];
        Lc[k] += op->full ? 2 * creal(t) : t;
      }
  }
  free(ea);
  free(eb);
  return KS_OK;
}

int ks_collision_mpi_create(const ks_grid *grid, const ks_model *model, const ks_collision_options *opt,
                            MPI_Comm comm, int split, ks_collision_mpi **out) {
  if (!out) return KS_EINVAL;
  *out = NULL;
  if (!grid || grid->dim != 3) return KS_EUNSUPPORTED;
  ks_collision_mpi *op = calloc(1, sizeof *op);
  int rc = op ? KS_OK : KS_ENOMEM;
  lr_fac f;
  memset(&f, 0, sizeof f);
  if (!rc) {
    op->comm = comm;
    MPI_Comm_rank(comm, &op->rank);
    MPI_Comm_size(comm, &op->size);
    ks_collision_options o;
    ks_collision_options_default(grid, &o);
    if (opt) o = *opt;
    o.threads = 1;
    op->items = split == KS_MPI_ITEMS;
    if (split != KS_MPI_SLABS && split != KS_MPI_ITEMS) rc = KS_EINVAL;
    else if (op->items) rc = ks_collision_create(grid, model, &o, &op->b);
    else rc = ks_collision_setup(grid, model, &o, &op->b, &f);
  }
  if (!rc && op->items) { /* the serial operator on every rank; the caller's slabs as for KS_MPI_SLABS */
    const ptrdiff_t n = op->b->n;
    const int ni = ks_collision_items(op->b);
    op->it0 = (int)((long)ni * op->rank / op->size);
    op->it1 = (int)((long)ni * (op->rank + 1) / op->size);
    op->full = op->b->sym <= KS_SYM_NONE;
    fftw_mpi_local_size_3d_transposed(n, n, n / 2 + 1, comm, &op->n0, &op->x0, &op->n1, &op->y1);
    op->nslab = (size_t)op->n0 * (size_t)(n * n);
    ks_collision_fft_stats(op->b, &op->ffts, NULL);
    op->fa = fftw_alloc_real(op->b->ntot);
    op->fb = fftw_alloc_real(op->b->ntot);
    op->counts = malloc(sizeof(int) * (size_t)op->size);
    op->displs = malloc(sizeof(int) * (size_t)op->size);
    if (!op->fa || !op->fb || !op->counts || !op->displs) rc = KS_ENOMEM;
  } else if (!rc) {
    const ks_collision *b = op->b;
    const ptrdiff_t n = b->n;
    op->full = b->sym <= KS_SYM_NONE;
    op->ntab = op->full ? b->ndir / 2 : b->nrep;
    op->P = b->rank;
    op->alloc = fftw_mpi_local_size_3d_transposed(n, n, n / 2 + 1, comm, &op->n0, &op->x0, &op->n1, &op->y1);
    op->nh = (size_t)op->n1 * (size_t)n * (size_t)b->nl;
    op->nslab = (size_t)op->n0 * (size_t)(n * n);
    op->ffts = op->full ? 2 + 4 * op->ntab * op->P : 2 + 2 * op->ntab * op->P;
    rc = mpi_alloc(op);
  }
  if (!rc && !op->items) rc = mpi_tables(op, &f);
  ks_collision_lr_free(&f);
  /* agree before the collective planning: a rank that failed must not leave the others waiting */
  int worst = rc, any = 0;
  MPI_Allreduce(&worst, &any, 1, MPI_INT, MPI_MAX, comm);
  if (any) {
    ks_collision_mpi_free(&op);
    return rc ? rc : any;
  }
  {
    int c = (int)op->nslab;
    MPI_Allgather(&c, 1, MPI_INT, op->counts, 1, MPI_INT, comm);
    for (int r = 0, s = 0; r < op->size; r++) {
      op->displs[r] = s;
      s += op->counts[r];
    }
  }
  if (!op->items) { /* plans, all from this thread; one FFTW thread (the planner count is global: restored) */
    const ptrdiff_t n = op->b->n;
    const unsigned fl = op->b->o.fftw_flags;
    if (!fftw_init_threads()) rc = KS_EUNSUPPORTED;
    const int saved = fftw_planner_nthreads();
    fftw_plan_with_nthreads(1);
    op->p_r2c = fftw_mpi_plan_dft_r2c_3d(n, n, n, op->rin, op->F, comm, fl | FFTW_MPI_TRANSPOSED_OUT);
    op->p_c2r = fftw_mpi_plan_dft_c2r_3d(n, n, n, op->S0, op->lossr, comm, fl | FFTW_MPI_TRANSPOSED_IN);
    fftw_plan_with_nthreads(saved);
    if (!op->p_r2c || !op->p_c2r) rc = KS_ENUMERIC;
  }
  worst = rc;
  MPI_Allreduce(&worst, &any, 1, MPI_INT, MPI_MAX, comm);
  if (any) {
    ks_collision_mpi_free(&op);
    return rc ? rc : any;
  }
  *out = op;
  return KS_OK;
}

int ks_collision_mpi_slab(const ks_collision_mpi *op, ptrdiff_t *n0, ptrdiff_t *x0) {
  if (!op) return KS_EINVAL;
  if (n0) *n0 = op->n0;
  if (x0) *x0 = op->x0;
  return KS_OK;
}

/* A barrier before each exchange other than the transforms, timed apart: the
 * exchange times then hold the transfers, the barrier the load imbalance. */
static void wait_others(ks_collision_mpi *op) {
  const double t0 = MPI_Wtime();
  MPI_Barrier(op->comm);
  op->t_wait += MPI_Wtime() - t0;
}

/* One distributed c2r (timed): in is overwritten. */
static void c2r(ks_collision_mpi *op, fftw_complex *in, double *outr) {
  const double t0 = MPI_Wtime();
  fftw_mpi_execute_dft_c2r(op->p_c2r, in, outr);
  op->t_fft += MPI_Wtime() - t0;
}

/* acc += w u v over the slab (u, v padded rows of 2 nl). */
static void acc_uv_slab(const ks_collision_mpi *op, double w, const double *u, const double *v) {
  const size_t n = (size_t)op->b->n, pad = 2 * (size_t)op->b->nl, rows = op->nslab / n;
  for (size_t r = 0; r < rows; r++) {
    double *restrict a = op->acc + r * n;
    const double *restrict x = u + r * pad, *restrict y = v + r * pad;
    for (size_t k = 0; k < n; k++) a[k] += w * x[k] * y[k];
  }
}

/* The slab's part of the symmetry average of a (slab, nslab doubles) into a. */
static void slab_average(ks_collision_mpi *op, const double *a, double *whole, double *res) {
  wait_others(op);
  const double t0 = MPI_Wtime();
  MPI_Allgatherv(a, (int)op->nslab, MPI_DOUBLE, whole, op->counts, op->displs, MPI_DOUBLE, op->comm);
  op->t_exch += MPI_Wtime() - t0;
  ks_collision_sym_average(op->b, whole);
  if (res) memcpy(res, whole + op->displs[op->rank], sizeof(double) * op->nslab);
}

/* Item split: the whole phi on every rank, this rank's gain items, the gain
 * summed over the ranks, then J on the whole grid (the same on every rank). */
static int apply_items(ks_collision_mpi *op, const double *phi, double D, double *J) {
  ks_collision *s = op->b;
  wait_others(op);
  double t0 = MPI_Wtime();
  MPI_Allgatherv(phi, (int)op->nslab, MPI_DOUBLE, op->fa, op->counts, op->displs, MPI_DOUBLE, op->comm);
  op->t_exch += MPI_Wtime() - t0;
  const double *phis = ks_collision_prepare(s, op->fa);
  memset(s->acc[0], 0, sizeof(double) * s->ntot);
  for (int it = op->it0, last = -1; it < op->it1; it++) ks_collision_gain_item(s, 0, it, D, &last);
  wait_others(op);
  t0 = MPI_Wtime();
  MPI_Allreduce(MPI_IN_PLACE, s->acc[0], (int)s->ntot, MPI_DOUBLE, MPI_SUM, op->comm);
  op->t_exch += MPI_Wtime() - t0;
  int rc = ks_collision_finish(s, phis, op->fb); /* the same sums on every rank: the same status */
  memcpy(J, op->fb + op->displs[op->rank], sizeof(double) * op->nslab);
  op->napply++;
  return rc;
}

int ks_collision_mpi_apply(ks_collision_mpi *op, const double *phi, double D, double *J) {
  if (!op || (!phi && op->nslab) || (!J && op->nslab) || !(D >= 0.0) || !isfinite(D)) return KS_EINVAL;
  if (op->items) return apply_items(op, phi, D, J);
  const ks_collision *b = op->b;
  const size_t n = (size_t)b->n, nl = (size_t)b->nl, pad = 2 * nl, nh = op->nh, rows = op->nslab / n;
  const int P = op->P, nrow = (int)(op->n1 * b->n);
  const double scale = 1.0 / (double)b->ntot;
  const double *phis = phi;
  if (!op->full) { /* P phi: the average over the group, on the whole grid */
    slab_average(op, phi, op->fa, NULL);
    phis = op->fa + op->displs[op->rank];
  }
  for (size_t r = 0; r < rows; r++) memcpy(op->rin + r * pad, phis + r * n, sizeof(double) * n);
  {
    const double t0 = MPI_Wtime();
    fftw_mpi_execute_dft_r2c(op->p_r2c, op->rin, op->F);
    op->t_fft += MPI_Wtime() - t0;
  }
  double complex *F = (double complex *)op->F;
  for (size_t k = 0; k < nh; k++) F[k] *= scale;
  {
    double complex *S0 = (double complex *)op->S0;
    const double complex *Lc = (const double complex *)op->lossc;
    for (size_t k = 0; k < nh; k++) S0[k] = Lc[k] * F[k];
    c2r(op, op->S0, op->lossr);
  }
  memset(op->acc, 0, sizeof(double) * (op->nslab ? op->nslab : 1));
  const double complex *A = (const double complex *)op->A, *W = (const double complex *)op->W;
  double *s1 = (double *)op->S[0], *s2 = (double *)op->S[1], *s3 = (double *)op->S[2], *s4 = (double *)op->S[3];
  for (int i = 0; i < op->ntab; i++) {
    const double *nv = tab_dir(op, i), *gp = (const double *)F, *gm = (const double *)F;
    if (D != 0.0) {
      ks_collision_phase_shift(b, nv, D, (const double *)F, op->ph, (double *)op->G[0],
                               op->full ? (double *)op->G[1] : NULL, nrow, (int)op->y1);
      gp = (const double *)op->G[0];
      gm = (const double *)op->G[1];
    }
    const double w = b->dw[i];
    for (int p = 0; p < P; p++) {
      const double *a2 = (const double *)(A + ((size_t)i * P + p) * nh);
      const double *w2 = (const double *)(W + ((size_t)i * P + p) * nh);
      if (op->full) { /* n and -n: 4 c2r */
        for (size_t k = 0; k < 2 * nh; k += 2)
          ks_collision_factor_products(a2[k], a2[k + 1], w2[k], w2[k + 1], gp + k, gm + k, s1 + k, s2 + k,
                                       s3 + k, s4 + k);
        for (int q = 0; q < 4; q++) c2r(op, op->S[q], op->u[q]);
        acc_uv_slab(op, w, op->u[0], op->u[1]);
        acc_uv_slab(op, w, op->u[2], op->u[3]);
      } else { /* one direction per orbit: 2 c2r */
        ks_collision_mul2(a2, w2, gp, s1, s2, nh);
        c2r(op, op->S[0], op->u[0]);
        c2r(op, op->S[1], op->u[1]);
        acc_uv_slab(op, w, op->u[0], op->u[1]);
      }
    }
  }
  const double ge = b->m.ge;
  for (size_t r = 0; r < rows; r++)
    for (size_t k = 0; k < n; k++)
      J[r * n + k] = ge * (op->acc[r * n + k] - phis[r * n + k] * op->lossr[r * pad + k]);
  if (!op->full) slab_average(op, J, op->fb, J);
  op->napply++;
  if (b->o.conservative <= 0) return KS_OK;
  const size_t row0 = (size_t)op->x0 * n, row1 = row0 + rows;
  double s[KS_CONSERVE_NSUM] = {0}, st[KS_CONSERVE_NSUM], y[4] = {0};
  ks_collision_conserve_sums(b, phis, J, row0, row1, s);
  wait_others(op);
  const double t0 = MPI_Wtime();
  MPI_Allreduce(s, st, KS_CONSERVE_NSUM, MPI_DOUBLE, MPI_SUM, op->comm);
  op->t_exch += MPI_Wtime() - t0;
  int rc = ks_collision_conserve_solve(b, st, y);
  if (rc) return rc; /* the same sums on every rank: the same status */
  ks_collision_conserve_add(b, y, phis, J, row0, row1);
  return KS_OK;
}

int ks_collision_mpi_symmetry(const ks_collision_mpi *op, int *group, int *order, int *fund) {
  if (!op) return KS_EINVAL;
  return ks_collision_symmetry(op->b, group, order, fund);
}

void ks_collision_mpi_get_options(const ks_collision_mpi *op, ks_collision_options *o) {
  ks_collision_get_options(op->b, o);
}

int ks_collision_mpi_stats(const ks_collision_mpi *op, int *ffts, long *applies, double *sec_tr,
                           double *sec_ex, double *sec_wait) {
  if (!op) return KS_EINVAL;
  if (ffts) *ffts = op->ffts;
  if (applies) *applies = op->napply;
  if (sec_tr) *sec_tr = op->t_fft;
  if (sec_ex) *sec_ex = op->t_exch;
  if (sec_wait) *sec_wait = op->t_wait;
  return KS_OK;
}

static int cmp_dbl(const void *x, const void *y) {
  const double a = *(const double *)x, c = *(const double *)y;
  return (a > c) - (a < c);
}

int ks_collision_mpi_time_transpose(ks_collision_mpi *op, int repeat, double *sec) {
  if (!op || repeat < 1 || !sec) return KS_EINVAL;
  *sec = 0;
  if (op->items) return KS_OK;
  const ptrdiff_t n = op->b->n, nl = op->b->nl;
  double *tm = malloc(sizeof(double) * (size_t)repeat);
  /* the r2c's transpose: n x n planes of nl complex (2 nl doubles), default blocks; the
     work buffers of apply serve as its arrays */
  fftw_plan p = fftw_mpi_plan_many_transpose(n, n, 2 * nl, FFTW_MPI_DEFAULT_BLOCK, FFTW_MPI_DEFAULT_BLOCK,
                                             op->u[0], op->u[1], op->comm, FFTW_ESTIMATE);
  int ok = tm && p, all = 0;
  MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_MIN, op->comm);
  if (!all) {
    if (p) fftw_destroy_plan(p);
    free(tm);
    return KS_ENOMEM;
  }
  memset(op->u[0], 0, sizeof(double) * 2 * (size_t)(op->alloc > 0 ? op->alloc : 1));
  for (int r = 0; r < repeat; r++) {
    MPI_Barrier(op->comm);
    const double t0 = MPI_Wtime();
    fftw_execute(p);
    tm[r] = MPI_Wtime() - t0;
  }
  fftw_destroy_plan(p);
  qsort(tm, (size_t)repeat, sizeof(double), cmp_dbl);
  *sec = repeat % 2 ? tm[repeat / 2] : 0.5 * (tm[repeat / 2 - 1] + tm[repeat / 2]);
  free(tm);
  return KS_OK;
}
#else
/* Without MPI this file is empty (ISO C wants a declaration). */
typedef int ks_collision_mpi_unused;
#endif
