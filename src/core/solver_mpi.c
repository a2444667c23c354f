/* solver_mpi.c — CVODE on N_Vector_Parallel for the scaled kinetic equation
 * (3.5) in the collision time s of (3.19), d = 3 (ks_solver_mpi.h):
 *   d phi/ds = J[phi; Delta*] - (zeta/2) div_c(c phi) + A[phi],
 *   zeta = -(2/d) int c^2 J,  d(Delta*)/ds = (zeta/2) Delta*,  dt/ds = Delta*,
 * with the right-hand side of solver.c (same formulas: the collision term
 * with the least-squares fix of its mass and momentum (the solver's own, skipped
 * when the operator's correction is on, as in solver.c), the skew-symmetric
 * spectral drift with the exponential filter and the fix of its moments of
 * 1, c, c^2, the moment-corrected edge absorber A), evaluated on the x-slabs
 * of the distributed collision operator (ks_collision_mpi.h, KS_MPI_SLABS):
 * the drift's transforms are FFTW-MPI slab plans (transposed k layout), and
 * every grid sum is a slab sum plus one MPI_Allreduce.  BDF + SPGMR with the
 * diagonal preconditioner 1 + gamma (nu + absorber rate), steps projected
 * onto the invariants as in solver.c (options.project).  Only with
 * KS_HAVE_MPI. */
#ifdef KS_HAVE_MPI
#include "kinsolve/ks_solver_mpi.h"

#include "kinsolve/ks_collision_mpi.h"
#include "solver_internal.h"

#include <complex.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <cvode/cvode_proj.h>
#include <fftw3-mpi.h>
#include <kinsol/kinsol.h>
#include <kinsol/kinsol_ls.h>
#include <gsl/gsl_linalg.h>
#include <math.h>
#include <nvector/nvector_parallel.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_spgmr.h>

struct ks_solver_mpi {
  ks_grid g;
  ks_model m;
  ks_solver_options o;
  MPI_Comm comm;
  int rank, n, nl;
  ptrdiff_t n0, x0, n1, y1, alloc;
  size_t ns, nh;        /* local grid points n0 n^2, local modes n1 n nl */
  double cell, s_cur;
  ks_collision_mpi *op;
  double *c1, *ct, *kd, *sig; /* [n] */
  double *c2, *cax, *cta, *absorb, *nu, *D, *A, *phis; /* [ns] (cax, cta: [3][ns]) */
  double *kax, *kf;     /* [3][nh], [nh] */
  double *fr;           /* padded real slab */
  fftw_complex *fc, *acc;
  fftw_plan fwd, bwd;
  SUNContext ctx;
  N_Vector y;
  double *ydata;
  void *cv;
  SUNLinearSolver ls;
  double gamma, arate, last_zeta, pmax;
  int op_conserves;
  long nrhs, ncoll, roots;
  N_Vector dky;         /* CVodeGetDky work (the steady test) */
  double t_target;      /* root of t(s) - t_target (output at physical times) */
  ks_solver_mpi_timing *tm; /* MPI_Wtime around this file's exchanges (writable through const S) */
  char err[512];
};

/* An exchange of this file, timed into S->tm->reduce_s. */
#define KS_TIMED(S, call)                        \
  do {                                            \
    const double t0_ = MPI_Wtime();               \
    call;                                         \
    (S)->tm->reduce_s += MPI_Wtime() - t0_;       \
    (S)->tm->reduce_n++;                          \
  } while (0)
#define KS_TIMED_FFT(S, call)                    \
  do {                                            \
    const double t0_ = MPI_Wtime();               \
    call;                                         \
    (S)->tm->drift_s += MPI_Wtime() - t0_;        \
    (S)->tm->drift_n++;                           \
  } while (0)

#define KS_NOT_A_TIME 1e300

static void set_err(ks_solver_mpi *S, const char *what) { snprintf(S->err, sizeof S->err, "%s", what); }

const char *ks_solver_mpi_error(const ks_solver_mpi *S) { return S && S->err[0] ? S->err : "no error"; }

void ks_solver_mpi_free(ks_solver_mpi **pp) {
  if (!pp || !*pp) return;
  ks_solver_mpi *S = *pp;
  if (S->cv) CVodeFree(&S->cv);
  if (S->ls) SUNLinSolFree(S->ls);
  if (S->y) N_VDestroy(S->y);
  if (S->dky) N_VDestroy(S->dky);
  if (S->ctx) SUNContext_Free(&S->ctx);
  free(S->ydata);
  if (S->fwd) fftw_destroy_plan(S->fwd);
  if (S->bwd) fftw_destroy_plan(S->bwd);
  fftw_free(S->fr);
  fftw_free(S->fc);
  fftw_free(S->acc);
  double *arr[] = {S->c1, S->ct, S->kd, S->sig, S->c2, S->cax, S->cta, S->absorb, S->nu, S->D, S->A,
                   S->phis, S->kax, S->kf};
  for (size_t i = 0; i < sizeof arr / sizeof arr[0]; i++) free(arr[i]);
  ks_collision_mpi_free(&S->op);
  free(S);
  *pp = NULL;
}

static double sum_all(const ks_solver_mpi *S, double x) {
  double y = 0;
  KS_TIMED(S, MPI_Allreduce(&x, &y, 1, MPI_DOUBLE, MPI_SUM, S->comm));
  return y;
}

/* Slab (ns values) into the padded FFTW-MPI array and back. */
static void pack(const ks_solver_mpi *S, const double *a) {
  const size_t n = (size_t)S->n, rows = S->ns / n;
  for (size_t r = 0; r < rows; r++) memcpy(S->fr + r * 2 * S->nl, a + r * n, n * sizeof(double));
}
static void unpack(const ks_solver_mpi *S, double *a, int add, const double *w) {
  const size_t n = (size_t)S->n, rows = S->ns / n;
  for (size_t r = 0; r < rows; r++) {
    const double *f = S->fr + r * 2 * S->nl;
    for (size_t k = 0; k < n; k++) {
      double v = w ? w[r * n + k] * f[k] : f[k];
      a[r * n + k] = add ? a[r * n + k] + v : v;
    }
  }
}

/* Moment fix of solver.c: D += (b0 + b2 c^2 + b.c) |phi| so that the grid
 * moments of D are (0, -int c phi, -2 int c^2 phi) (exact = 1, the drift) or
 * (0, 0, 0) (the absorber). */
static void moment_fix(ks_solver_mpi *S, const double *phi, double *D, int exact) {
  double s[15] = {0}, t[15];
  for (size_t i = 0; i < S->ns; i++) {
    const double c2 = S->c2[i], f = fabs(phi[i]);
    s[0] += f;
    s[1] += c2 * f;
    s[2] += c2 * c2 * f;
    s[3] += c2 * phi[i];
    s[4] += D[i];
    s[5] += c2 * D[i];
    for (int b = 0; b < 3; b++) {
      const double c = S->cax[(size_t)b * S->ns + i];
      s[6 + b] += c * phi[i];
      s[9 + b] += c * c * f;
      s[12 + b] += c * D[i];
    }
  }
  KS_TIMED(S, MPI_Allreduce(s, t, 15, MPI_DOUBLE, MPI_SUM, S->comm));
  const double p0 = t[0], p2 = t[1], p4 = t[2];
  const double r0 = -t[4], r2 = (exact ? -2 * t[3] : 0.0) - t[5], det = p0 * p4 - p2 * p2;
  if (!(fabs(det) > 0)) return;
  const double b0 = (r0 * p4 - p2 * r2) / det, b2 = (p0 * r2 - p2 * r0) / det;
  double bm[3] = {0, 0, 0};
  for (int b = 0; b < 3; b++)
    if (t[9 + b] > 0) bm[b] = ((exact ? -t[6 + b] : 0.0) - t[12 + b]) / t[9 + b];
  for (size_t i = 0; i < S->ns; i++) {
    double corr = b0 + b2 * S->c2[i];
    for (int b = 0; b < 3; b++) corr += bm[b] * S->cax[(size_t)b * S->ns + i];
    D[i] += corr * fabs(phi[i]);
  }
}

/* The solver's conservative fix of J: J += (x0 + x.c) |phi| with int J = 0,
 * int c J = 0 on the grid (4 x 4 least squares, its sums over all ranks). */
static void conserve_fix(ks_solver_mpi *S, const double *phi, double *J) {
  double s[20] = {0}, t[20], psi[4];
  for (size_t i = 0; i < S->ns; i++) {
    const double w = fabs(phi[i]);
    psi[0] = 1.0;
    for (int b = 0; b < 3; b++) psi[b + 1] = S->cax[(size_t)b * S->ns + i];
    for (int u = 0; u < 4; u++) {
      s[16 + u] -= psi[u] * J[i];
      for (int v = 0; v < 4; v++) s[4 * u + v] += psi[u] * psi[v] * w;
    }
  }
  KS_TIMED(S, MPI_Allreduce(s, t, 20, MPI_DOUBLE, MPI_SUM, S->comm));
  if (!(t[0] > 0)) return;
  double x[4];
  gsl_matrix_view M = gsl_matrix_view_array(t, 4, 4);
  gsl_vector_view r = gsl_vector_view_array(t + 16, 4), xv = gsl_vector_view_array(x, 4);
  gsl_permutation *p = gsl_permutation_alloc(4);
  int sg = 0;
  if (!p || gsl_linalg_LU_decomp(&M.matrix, p, &sg) || gsl_linalg_LU_solve(&M.matrix, p, &r.vector, &xv.vector)) {
    gsl_permutation_free(p);
    return;
  }
  gsl_permutation_free(p);
  for (size_t i = 0; i < S->ns; i++) {
    double corr = x[0];
    for (int b = 0; b < 3; b++) corr += x[b + 1] * S->cax[(size_t)b * S->ns + i];
    J[i] += corr * fabs(phi[i]);
  }
}

/* div(c phi), skew-symmetric form of solver.c, FFTW-MPI transforms. */
static void drift(ks_solver_mpi *S, const double *phi, double *D) {
  const size_t nh = S->nh;
  double complex *fc = (double complex *)S->fc, *acc = (double complex *)S->acc;
  for (size_t k = 0; k < nh; k++) acc[k] = 0;
  for (int a = 0; a < 3; a++) {
    const double *cta = S->cta + (size_t)a * S->ns, *ka = S->kax + (size_t)a * nh;
    for (size_t i = 0; i < S->ns; i++) S->phis[i] = cta[i] * phi[i];
    pack(S, S->phis);
    KS_TIMED_FFT(S, fftw_mpi_execute_dft_r2c(S->fwd, S->fr, S->fc));
    for (size_t k = 0; k < nh; k++) acc[k] += I * ka[k] * fc[k];
  }
  for (size_t k = 0; k < nh; k++) fc[k] = acc[k] * S->kf[k];
  KS_TIMED_FFT(S, fftw_mpi_execute_dft_c2r(S->bwd, S->fc, S->fr));
  unpack(S, D, 0, NULL);
  pack(S, phi);
  KS_TIMED_FFT(S, fftw_mpi_execute_dft_r2c(S->fwd, S->fr, S->fc));
  memcpy(S->acc, S->fc, nh * sizeof(fftw_complex));
  for (int a = 0; a < 3; a++) {
    const double *ka = S->kax + (size_t)a * nh;
    for (size_t k = 0; k < nh; k++) fc[k] = I * ka[k] * acc[k] * S->kf[k];
    KS_TIMED_FFT(S, fftw_mpi_execute_dft_c2r(S->bwd, S->fc, S->fr));
    unpack(S, D, 1, S->cta + (size_t)a * S->ns);
  }
  for (size_t i = 0; i < S->ns; i++) D[i] = 0.5 * D[i] + 1.5 * phi[i];
  moment_fix(S, phi, D, 1);
}

/* F (slab) = d phi/ds at (phi, w = Delta*); returns zeta; rc as CVODE wants. */
static int rhs_eval(ks_solver_mpi *S, const double *phi, double w, double *F, double *zeta_out) {
  if (!isfinite(w) || w <= 0) return 1;
  S->nrhs++;
  S->ncoll++;
  if (ks_collision_mpi_apply(S->op, phi, w, F) != KS_OK) return -1;
  if (!S->op_conserves) conserve_fix(S, phi, F); /* the operator's own correction does the same */
  double m2 = 0;
  for (size_t i = 0; i < S->ns; i++) m2 += S->c2[i] * F[i];
  const double zeta = -(2.0 / 3) * S->cell * sum_all(S, m2);
  if (!isfinite(zeta)) return 1;
  drift(S, phi, S->D);
  for (size_t i = 0; i < S->ns; i++) F[i] -= 0.5 * zeta * S->D[i];
  const double ar = S->o.absorb + S->o.absorb_heat * fmax(0.0, -zeta);
  if (ar > 0) {
    for (size_t i = 0; i < S->ns; i++) S->A[i] = -ar * S->absorb[i] * phi[i];
    moment_fix(S, phi, S->A, 0);
    for (size_t i = 0; i < S->ns; i++) F[i] += S->A[i];
  }
  S->arate = ar;
  *zeta_out = zeta;
  return 0;
}

/* Delta* and t live on rank 0 behind its slab. */
static double bcast_w(const ks_solver_mpi *S, const double *Y) {
  double w = S->rank == 0 ? Y[S->ns] : 0;
  KS_TIMED(S, MPI_Bcast(&w, 1, MPI_DOUBLE, 0, S->comm));
  return w;
}

static int rhs(sunrealtype s, N_Vector y, N_Vector yd, void *ud) {
  (void)s;
  ks_solver_mpi *S = ud;
  const double *Y = N_VGetArrayPointer(y);
  double *F = N_VGetArrayPointer(yd), zeta = 0;
  const double w = bcast_w(S, Y);
  int rc = rhs_eval(S, Y, w, F, &zeta);
  if (rc) return rc;
  S->last_zeta = zeta;
  if (S->rank == 0) {
    F[S->ns] = 0.5 * zeta * w;
    F[S->ns + 1] = w;
  }
  return 0;
}

int ks_solver_mpi_rhs(ks_solver_mpi *S, const double *phi, double delta_star, double *F, double *dD) {
  if (!S || !F || !(delta_star > 0)) return KS_EINVAL;
  double zeta = 0;
  int rc = rhs_eval(S, phi, delta_star, F, &zeta);
  if (dD) *dD = 0.5 * zeta * delta_star;
  return rc ? KS_ENUMERIC : KS_OK;
}

/* The projection of solver.c: after each BDF step the state goes back to
 * mass = 1, momentum = 0, <c^2> = 3/2 by corr = |phi| (x0 + x.c + x4 c^2)
 * (least squares, its 5 x 5 sums over all ranks), and the error estimate
 * loses its components along the same constraints. */
static int project(sunrealtype s, N_Vector ycur, N_Vector corr, sunrealtype eps, N_Vector err, void *ud) {
  (void)s;
  (void)eps;
  ks_solver_mpi *S = ud;
  const double *Y = N_VGetArrayPointer(ycur);
  double *C = N_VGetArrayPointer(corr), *E = err ? N_VGetArrayPointer(err) : NULL;
  double sm[35] = {0}, t[35], psi[5]; /* M[5][5], r[5], re[5] */
  for (size_t i = 0; i < S->ns; i++) {
    const double w = fabs(Y[i]);
    psi[0] = 1.0;
    for (int b = 0; b < 3; b++) psi[b + 1] = S->cax[(size_t)b * S->ns + i];
    psi[4] = S->c2[i];
    for (int u = 0; u < 5; u++) {
      sm[25 + u] -= psi[u] * Y[i];
      if (E) sm[30 + u] -= psi[u] * E[i];
      for (int v = 0; v < 5; v++) sm[5 * u + v] += psi[u] * psi[v] * w;
    }
  }
  KS_TIMED(S, MPI_Allreduce(sm, t, 35, MPI_DOUBLE, MPI_SUM, S->comm));
  if (!(t[0] > 0)) return 1;
  t[25] += 1.0 / S->cell;
  t[29] += 1.5 / S->cell;
  double x[5], xe[5] = {0, 0, 0, 0, 0};
  gsl_matrix_view M = gsl_matrix_view_array(t, 5, 5);
  gsl_vector_view r = gsl_vector_view_array(t + 25, 5), re = gsl_vector_view_array(t + 30, 5);
  gsl_vector_view xv = gsl_vector_view_array(x, 5), xev = gsl_vector_view_array(xe, 5);
  gsl_permutation *p = gsl_permutation_alloc(5);
  int sg = 0, bad = !p || gsl_linalg_LU_decomp(&M.matrix, p, &sg) ||
                    gsl_linalg_LU_solve(&M.matrix, p, &r.vector, &xv.vector) ||
                    (E && gsl_linalg_LU_solve(&M.matrix, p, &re.vector, &xev.vector));
  gsl_permutation_free(p);
  for (int u = 0; u < 5 && !bad; u++) bad = !isfinite(x[u]) || !isfinite(xe[u]);
  if (bad) return 1; /* the same sums on every rank: the same answer */
  for (size_t i = 0; i < S->ns; i++) {
    double f = x[0] + x[4] * S->c2[i], fe = xe[0] + xe[4] * S->c2[i];
    for (int b = 0; b < 3; b++) {
      f += x[b + 1] * S->cax[(size_t)b * S->ns + i];
      fe += xe[b + 1] * S->cax[(size_t)b * S->ns + i];
    }
    C[i] = f * fabs(Y[i]);
    if (E) E[i] += fe * fabs(Y[i]);
  }
  if (S->rank == 0) C[S->ns] = C[S->ns + 1] = 0.0;
  return 0;
}

static int psetup(sunrealtype s, N_Vector y, N_Vector fy, sunbooleantype jok, sunbooleantype *jcur,
                  sunrealtype gamma, void *ud) {
  (void)s;
  (void)y;
  (void)fy;
  (void)jok;
  ((ks_solver_mpi *)ud)->gamma = gamma;
  *jcur = SUNTRUE;
  return 0;
}

static int psolve(sunrealtype s, N_Vector y, N_Vector fy, N_Vector r, N_Vector z, sunrealtype gamma,
                  sunrealtype delta, int lr, void *ud) {
  (void)s;
  (void)y;
  (void)fy;
  (void)delta;
  (void)lr;
  ks_solver_mpi *S = ud;
  const double *R = N_VGetArrayPointer(r);
  double *Z = N_VGetArrayPointer(z);
  for (size_t i = 0; i < S->ns; i++) Z[i] = R[i] / (1.0 + gamma * (S->nu[i] + S->arate * S->absorb[i]));
  if (S->rank == 0) {
    Z[S->ns] = R[S->ns];
    Z[S->ns + 1] = R[S->ns + 1];
  }
  return 0;
}

/* Error weights of solver.c: 1/(rtol |y| + atol), Delta* and t weighted
 * sqrt(n^d) dstar_weight more. */
static int ewt_fn(N_Vector y, N_Vector ewt, void *ud) {
  ks_solver_mpi *S = ud;
  const double *Y = N_VGetArrayPointer(y);
  double *W = N_VGetArrayPointer(ewt);
  const size_t nloc = S->ns + (S->rank == 0 ? 2 : 0);
  const double boost = sqrt((double)ks_grid_size(&S->g)) * S->o.dstar_weight;
  const double dstar = S->rank == 0 ? S->ydata[S->ns] : 0;
  for (size_t i = 0; i < nloc; i++) {
    const double a = i < S->ns ? S->o.atol * S->pmax : (i == S->ns ? 1e-14 * dstar : 1e-14);
    const double tol = S->o.rtol * fabs(Y[i]) + a;
    if (!(tol > 0)) return -1;
    W[i] = (i < S->ns ? 1.0 : boost) / tol;
  }
  return 0;
}

static double filter_factor(int j, int n, int order) { /* exp(-36 (k/k_N)^p), as in solver.c */
  const int kk = j <= n / 2 ? j : n - j;
  return order <= 0 ? 1.0 : exp(-36.0 * pow((double)kk / (0.5 * n), order));
}

int ks_solver_mpi_create(const ks_grid *g, const ks_model *m, const ks_solver_options *o, MPI_Comm comm,
                         ks_solver_mpi **out) {
  if (!g || !m || !o || !out) return KS_EINVAL;
  *out = NULL;
  if (g->dim != 3 || o->method != KS_SOLVER_BDF || o->hcs || !o->drift_fix || !o->drift_form || o->collision_fn)
    return KS_EUNSUPPORTED;
  if (ks_solver_options_check(g, m, o, NULL, 0) != KS_OK) return KS_EINVAL;
  ks_solver_mpi *S = calloc(1, sizeof *S);
  if (!S) return KS_ENOMEM;

  S->g = *g;
  S->m = *m;
  S->o = *o;
  S->comm = comm;
  MPI_Comm_rank(comm, &S->rank);
  const int n = g->n;
  S->n = n;
  S->nl = n / 2 + 1;
  S->cell = ks_grid_cell(g);
  ks_collision_options co = o->collision;
  int rc = ks_collision_mpi_create(g, m, &co, comm, KS_MPI_SLABS, &S->op); /* collective, agreed */
  if (rc) {
    ks_solver_mpi_free(&S);
    return rc;
  }
  ks_collision_mpi_get_options(S->op, &co);
  S->op_conserves = co.conservative > 0;
  S->alloc = fftw_mpi_local_size_3d_transposed(n, n, S->nl, comm, &S->n0, &S->x0, &S->n1, &S->y1);
  S->ns = (size_t)S->n0 * (size_t)n * (size_t)n;
  S->nh = (size_t)S->n1 * (size_t)n * (size_t)S->nl;
  const size_t ns = S->ns ? S->ns : 1, nh = S->nh ? S->nh : 1, na = (size_t)(S->alloc > 0 ? S->alloc : 1);
  S->c1 = malloc(sizeof(double) * n);
  S->ct = malloc(sizeof(double) * n);
  S->kd = malloc(sizeof(double) * n);
  S->sig = malloc(sizeof(double) * n);
  S->c2 = malloc(sizeof(double) * ns);
  S->cax = malloc(sizeof(double) * 3 * ns);
  S->cta = malloc(sizeof(double) * 3 * ns);
  S->absorb = malloc(sizeof(double) * ns);
  S->nu = malloc(sizeof(double) * ns);
  S->D = malloc(sizeof(double) * ns);
  S->A = malloc(sizeof(double) * ns);
  S->phis = malloc(sizeof(double) * ns);
  S->kax = malloc(sizeof(double) * 3 * nh);
  S->kf = malloc(sizeof(double) * nh);
  S->fr = fftw_alloc_real(2 * na);
  S->fc = fftw_alloc_complex(na);
  S->acc = fftw_alloc_complex(na);
  const size_t nloc = S->ns + (S->rank == 0 ? 2 : 0);
  S->ydata = malloc(sizeof(double) * (nloc ? nloc : 1)); /* CVODE data: malloc, not fftw_malloc */
  S->tm = calloc(1, sizeof *S->tm);
  int bad = !S->c1 || !S->ct || !S->kd || !S->sig || !S->c2 || !S->cax || !S->cta || !S->absorb || !S->nu ||
            !S->D || !S->A || !S->phis || !S->kax || !S->kf || !S->fr || !S->fc || !S->acc || !S->ydata || !S->tm;
  if (!bad) {
    for (int j = 0; j < n; j++) {
      S->c1[j] = ks_grid_coord(g, j);
      S->ct[j] = j == 0 ? 0.0 : S->c1[j];
      const int kk = j < n / 2 ? j : (j == n / 2 ? 0 : j - n);
      S->kd[j] = M_PI / g->L * kk;
      S->sig[j] = filter_factor(j, n, o->filter_order);
    }
    const double mean_abs = tgamma(2.0) / tgamma(1.5), kappa = ks_half_sphere_cos_integral(3) * m->ge;
    for (size_t i = 0; i < S->ns; i++) {
      const int j[3] = {(int)S->x0 + (int)(i / ((size_t)n * n)), (int)(i / (size_t)n % (size_t)n), (int)(i % (size_t)n)};
      double c2 = 0;
      for (int b = 0; b < 3; b++) {
        S->cax[(size_t)b * S->ns + i] = S->c1[j[b]];
        S->cta[(size_t)b * S->ns + i] = S->ct[j[b]];
        c2 += S->c1[j[b]] * S->c1[j[b]];
      }
      S->c2[i] = c2;
      S->nu[i] = m->kernel == KS_KERNEL_MAXWELL ? kappa : kappa * sqrt(c2 + mean_abs * mean_abs);
      const double r1 = o->absorb_r * g->L, x = (sqrt(c2) - r1) / (sqrt(3.0) * g->L - r1);
      S->absorb[i] = x > 0 ? x * x : 0.0;
    }
    for (size_t k = 0; k < S->nh; k++) { /* transposed modes: ((y - y1) n + x) nl + z */
      const int z = (int)(k % (size_t)S->nl), row = (int)(k / (size_t)S->nl);
      const int j[3] = {row % n, (int)S->y1 + row / n, z};
      for (int b = 0; b < 3; b++) S->kax[(size_t)b * S->nh + k] = S->kd[j[b]];
      S->kf[k] = S->sig[j[0]] * S->sig[j[1]] * S->sig[j[2]] / (double)ks_grid_size(g);
    }
  }
  int all = 0;
  MPI_Allreduce(&bad, &all, 1, MPI_INT, MPI_MAX, comm);
  if (all) {
    ks_solver_mpi_free(&S);
    return KS_ENOMEM;
  }
  const int saved = fftw_planner_nthreads();
  fftw_plan_with_nthreads(1);
  S->fwd = fftw_mpi_plan_dft_r2c_3d(n, n, n, S->fr, S->fc, comm, FFTW_MEASURE | FFTW_MPI_TRANSPOSED_OUT);
  S->bwd = fftw_mpi_plan_dft_c2r_3d(n, n, n, S->fc, S->fr, comm, FFTW_MEASURE | FFTW_MPI_TRANSPOSED_IN);
  fftw_plan_with_nthreads(saved);
#if SUNDIALS_VERSION_MAJOR >= 7
  bad = SUNContext_Create(S->comm, &S->ctx) != 0;
#else
  bad = SUNContext_Create(&S->comm, &S->ctx) != 0;
#endif
  if (!bad)
    S->y = N_VMake_Parallel(comm, (sunindextype)nloc, (sunindextype)(ks_grid_size(g) + 2), S->ydata, S->ctx);
  bad |= !S->fwd || !S->bwd || !S->y;
  MPI_Allreduce(&bad, &all, 1, MPI_INT, MPI_MAX, comm);
  if (all) {
    ks_solver_mpi_free(&S);
    return KS_ENOMEM;
  }
  *out = S;
  return KS_OK;
}

int ks_solver_mpi_slab(const ks_solver_mpi *S, ptrdiff_t *n0, ptrdiff_t *x0) {
  if (!S) return KS_EINVAL;
  if (n0) *n0 = S->n0;
  if (x0) *x0 = S->x0;
  return KS_OK;
}

/* g = t - t_target; t lives on rank 0 and is broadcast, so every rank sees
 * the same g and CVODE's root search takes the same course everywhere. */
static int rootfn(sunrealtype s, N_Vector y, sunrealtype *gout, void *ud) {
  (void)s;
  ks_solver_mpi *S = ud;
  const double *Y = N_VGetArrayPointer(y);
  double t = S->rank == 0 ? Y[S->ns + 1] : 0.0;
  KS_TIMED(S, MPI_Bcast(&t, 1, MPI_DOUBLE, 0, S->comm));
  gout[0] = t - S->t_target;
  return 0;
}

int ks_solver_mpi_set_state(ks_solver_mpi *S, const double *phi, double delta_star) {
  if (!S || (!phi && S->ns) || !(delta_star > 0) || !isfinite(delta_star)) return KS_EINVAL;
  memcpy(S->ydata, phi, S->ns * sizeof(double));
  if (S->rank == 0) {
    S->ydata[S->ns] = delta_star;
    S->ydata[S->ns + 1] = 0.0;
  }
  double pm = 0;
  for (size_t i = 0; i < S->ns; i++) pm = fmax(pm, fabs(phi[i]));
  KS_TIMED(S, MPI_Allreduce(&pm, &S->pmax, 1, MPI_DOUBLE, MPI_MAX, S->comm));
  S->s_cur = 0;
  S->t_target = KS_NOT_A_TIME;
  S->roots = 0;
  S->err[0] = 0;
  int flag;
  if (!S->cv) {
    S->cv = CVodeCreate(CV_BDF, S->ctx);
    if (!S->cv) return KS_ENOMEM;
    flag = CVodeInit(S->cv, rhs, 0.0, S->y);
    if (flag == CV_SUCCESS) flag = CVodeSetUserData(S->cv, S);
    if (flag == CV_SUCCESS) flag = CVodeWFtolerances(S->cv, ewt_fn);
    if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(S->cv, S->o.max_steps);
    if (flag == CV_SUCCESS && S->o.max_order > 0) flag = CVodeSetMaxOrd(S->cv, S->o.max_order);
    if (flag == CV_SUCCESS) flag = CVodeSetStabLimDet(S->cv, SUNTRUE);
    if (flag == CV_SUCCESS) {
      S->ls = SUNLinSol_SPGMR(S->y, SUN_PREC_LEFT, S->o.gmres_maxl, S->ctx);
      flag = S->ls ? CVodeSetLinearSolver(S->cv, S->ls, NULL) : CV_MEM_FAIL;
    }
    if (flag == CV_SUCCESS) flag = CVodeSetPreconditioner(S->cv, psetup, psolve);
    if (flag == CV_SUCCESS && S->o.project) flag = CVodeSetProjFn(S->cv, project);
    if (flag == CV_SUCCESS) flag = CVodeRootInit(S->cv, 1, rootfn); /* output at physical times */
    if (flag == CV_SUCCESS) {
      int dir[1] = {1};
      flag = CVodeSetRootDirection(S->cv, dir);
    }
    if (flag == CV_SUCCESS) flag = CVodeSetNoInactiveRootWarn(S->cv);
    if (flag == CV_SUCCESS) flag = CVodeSetMaxHnilWarns(S->cv, -1);
    if (flag == CV_SUCCESS && !S->dky) {
      S->dky = N_VClone(S->y);
      if (!S->dky) flag = CV_MEM_FAIL;
    }
  } else
    flag = CVodeReInit(S->cv, 0.0, S->y);
  if (flag != CV_SUCCESS) {
    set_err(S, "CVODE setup failed");
    return KS_EINVAL;
  }
  return KS_OK;
}

int ks_solver_mpi_advance_s(ks_solver_mpi *S, double s_out) {
  if (!S || !S->cv || !(s_out > S->s_cur)) return KS_EINVAL;
  sunrealtype s = S->s_cur;
  const int flag = CVode(S->cv, s_out, S->y, &s, CV_NORMAL);
  S->s_cur = s;
  if (flag < 0) { /* the same on every rank: CVODE's decisions use global norms */
    snprintf(S->err, sizeof S->err, "CVode failed (flag %d) at s = %g", flag, (double)s);
    return KS_ENUMERIC;
  }
  return KS_OK;
}

/* Delta* and t (rank 0's) on every rank. */
static void ext_get(const ks_solver_mpi *S, double *w, double *t) {
  double e[2] = {0, 0};
  if (S->rank == 0) {
    e[0] = S->ydata[S->ns];
    e[1] = S->ydata[S->ns + 1];
  }
  KS_TIMED(S, MPI_Bcast(e, 2, MPI_DOUBLE, 0, S->comm));
  *w = e[0];
  *t = e[1];
}

/* Exact zeta = -(2/3) int c^2 J at (phi, w): the collision term with the fix
 * the right-hand side applies, as ks_solver_get_state evaluates it. */
static int zeta_exact(ks_solver_mpi *S, const double *phi, double w, double *z) {
  S->ncoll++;
  if (ks_collision_mpi_apply(S->op, phi, w, S->A) != KS_OK) return KS_ENUMERIC;
  if (!S->op_conserves) conserve_fix(S, phi, S->A);
  double m2 = 0;
  for (size_t i = 0; i < S->ns; i++) m2 += S->c2[i] * S->A[i];
  *z = -(2.0 / 3) * S->cell * sum_all(S, m2);
  return isfinite(*z) ? KS_OK : KS_ENUMERIC;
}

int ks_solver_mpi_get_state(ks_solver_mpi *S, ks_solver_state *st) {
  if (!S || !st) return KS_EINVAL;
  memset(st, 0, sizeof *st);
  /* the fields of ks_solver_get_state, as slab sums over all ranks */
  double loc[10] = {0}, tot[10], mm[2] = {-HUGE_VAL, -HUGE_VAL}, gm[2];
  const double edge = KS_SOLVER_TAIL_LAYER * S->g.L;
  const double *Y = S->ydata;
  for (size_t i = 0; i < S->ns; i++) {
    const double v = Y[i], c2 = S->c2[i];
    loc[0] += v;
    loc[1] += c2 * v;
    loc[2] += c2 * c2 * v;
    loc[3] += c2 * c2 * c2 * v;
    double cm = 0;
    for (int b = 0; b < 3; b++) {
      const double c = S->cax[(size_t)b * S->ns + i];
      loc[4 + b] += c * v;
      cm = fmax(cm, fabs(c));
    }
    if (v < 0) loc[7] -= v;
    if (cm > edge) loc[8] += fabs(v);
    mm[0] = fmax(mm[0], -v);
    mm[1] = fmax(mm[1], v);
  }
  KS_TIMED(S, MPI_Allreduce(loc, tot, 10, MPI_DOUBLE, MPI_SUM, S->comm));
  KS_TIMED(S, MPI_Allreduce(mm, gm, 2, MPI_DOUBLE, MPI_MAX, S->comm));
  double w, t;
  ext_get(S, &w, &t);
  const double cell = S->cell, mass = tot[0] * cell, pmin = -gm[0], pmax = gm[1];
  st->s = S->s_cur;
  st->delta_star = w;
  st->t = t;
  st->T = ks_T_from_delta_star(w);
  st->a2 = ks_a2_from_raw(3, tot[1] / tot[0], tot[2] / tot[0]);
  st->a3 = ks_a3_from_raw(3, tot[1] / tot[0], tot[2] / tot[0], tot[3] / tot[0]);
  st->mass_err = mass - 1.0;
  st->mom_err = cell * sqrt(tot[4] * tot[4] + tot[5] * tot[5] + tot[6] * tot[6]);
  st->m2_err = tot[1] * cell - 1.5;
  st->tail_mass = tot[8] * cell;
  st->min_phi = pmax > 0 ? pmin / pmax : pmin;
  st->neg_mass = tot[7] * cell;
  double z = 0;
  int rc = zeta_exact(S, Y, w, &z);
  st->zeta = z;
  st->zeta_star = z / S->m.ge;
  return rc;
}

void ks_solver_mpi_counts(const ks_solver_mpi *S, long *steps, long *nrhs) {
  long ns = 0;
  if (S && S->cv) CVodeGetNumSteps(S->cv, &ns);
  if (steps) *steps = ns;
  if (nrhs) *nrhs = S ? S->nrhs : 0;
}

const ks_collision_mpi *ks_solver_mpi_collision(const ks_solver_mpi *S) { return S ? S->op : NULL; }

int ks_solver_mpi_time_transpose(ks_solver_mpi *S, int repeat, double *sec) {
  return S ? ks_collision_mpi_time_transpose(S->op, repeat, sec) : KS_EINVAL;
}

void ks_solver_mpi_timing_get(const ks_solver_mpi *S, ks_solver_mpi_timing *t) {
  memset(t, 0, sizeof *t);
  if (!S) return;
  *t = *S->tm;
  ks_collision_mpi_stats(S->op, &t->op_ffts, &t->op_applies, &t->op_transform_s, &t->op_exchange_s, &t->op_wait_s);
}

void ks_solver_mpi_get_stats(const ks_solver_mpi *S, ks_solver_stats *st) {
  memset(st, 0, sizeof *st);
  if (!S) return;
  st->collision_evals = S->ncoll;
  st->roots = S->roots;
  if (!S->cv) return;
  sunrealtype h = 0;
  long nfl = 0;
  CVodeGetNumSteps(S->cv, &st->steps);
  CVodeGetNumRhsEvals(S->cv, &st->rhs_evals);
  CVodeGetNumNonlinSolvIters(S->cv, &st->nonlin_iters);
  CVodeGetNumNonlinSolvConvFails(S->cv, &st->nonlin_fails);
  CVodeGetNumErrTestFails(S->cv, &st->err_fails);
  CVodeGetLastStep(S->cv, &h);
  CVodeGetLastOrder(S->cv, &st->last_order);
  st->last_step = h;
  CVodeGetNumLinIters(S->cv, &st->lin_iters);
  CVodeGetNumPrecSolves(S->cv, &st->prec_solves);
  CVodeGetNumLinRhsEvals(S->cv, &nfl);
  st->rhs_evals += nfl;
}

/* ---- advancing with the serial solver's stops (solver.c: advance) ---- */

static int cv_fail(ks_solver_mpi *S, int flag, double s) {
#if SUNDIALS_VERSION_MAJOR >= 7
  const char *nm = CVodeGetReturnFlagName(flag);
#else
  char *nm = CVodeGetReturnFlagName(flag); /* malloc'd in SUNDIALS 6 */
#endif
  snprintf(S->err, sizeof S->err, "CVODE failed at s = %.6g (flag %d, %s)", s, flag, nm ? nm : "?");
#if SUNDIALS_VERSION_MAJOR < 7
  free(nm);
#endif
  return (flag == CV_CONV_FAILURE || flag == CV_ERR_FAILURE || flag == CV_TOO_MUCH_WORK) ? KS_ECONV
                                                                                         : KS_ENUMERIC;
}

/* |zeta| < steady_tol at the current state: the interpolant's d(ln Delta*) by ds
 * first (rank 0's, broadcast), then the exact zeta, as in solver.c. */
static int steady_now(ks_solver_mpi *S) {
  if (!(S->o.steady_tol > 0)) return 0;
  if (CVodeGetDky(S->cv, S->s_cur, 1, S->dky) != CV_SUCCESS) return 0;
  double z = S->rank == 0 ? 2.0 * N_VGetArrayPointer(S->dky)[S->ns] / S->ydata[S->ns] : 0.0;
  KS_TIMED(S, MPI_Bcast(&z, 1, MPI_DOUBLE, 0, S->comm));
  if (!(fabs(z) < 10 * S->o.steady_tol)) return 0;
  double w, t;
  ext_get(S, &w, &t);
  if (zeta_exact(S, S->ydata, w, &z) != KS_OK) return 0;
  return fabs(z) < S->o.steady_tol;
}

static int all_finite(const ks_solver_mpi *S) {
  const size_t nloc = S->ns + (S->rank == 0 ? 2 : 0);
  int bad = 0, any = 0;
  for (size_t i = 0; i < nloc && !bad; i++) bad = !isfinite(S->ydata[i]);
  KS_TIMED(S, MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, S->comm));
  return !any;
}

/* Every decision below depends on CVODE's flags and global norms, or on
 * values broadcast from rank 0, so all ranks take the same branches. */
int ks_solver_mpi_advance(ks_solver_mpi *S, int by_t, double target, ks_solver_stop *why) {
  if (!S || !why) return KS_EINVAL;
  *why = KS_SOLVER_REACHED;
  if (!S->cv) {
    set_err(S, "no initial state");
    return KS_EINVAL;
  }
  double w, tnow;
  ext_get(S, &w, &tnow);
  const double cur = by_t ? tnow : S->s_cur;
  if (!(target >= cur)) {
    snprintf(S->err, sizeof S->err, "requested %s = %g is in the past", by_t ? "t" : "s", target);
    return KS_EINVAL;
  }
  if (target == cur) return KS_OK;
  if (S->s_cur >= S->o.s_max) {
    *why = KS_SOLVER_SMAX;
    return KS_OK;
  }
  const double stop = S->o.s_max;
  const int interp = !by_t && target < S->o.s_max;
  S->t_target = by_t ? target : KS_NOT_A_TIME;
  CVodeSetStopTime(S->cv, stop);
  sunrealtype tn = S->s_cur;
  if (interp && CVodeGetCurrentTime(S->cv, &tn) == CV_SUCCESS && tn >= target) {
    if (CVodeGetDky(S->cv, target, 0, S->y) != CV_SUCCESS) {
      snprintf(S->err, sizeof S->err, "interpolation to s = %.6g failed", target);
      return KS_ENUMERIC;
    }
    S->s_cur = target;
    S->t_target = KS_NOT_A_TIME;
    if (steady_now(S)) *why = KS_SOLVER_STEADY;
    return KS_OK;
  }
  long nstep = 0;
  for (;;) {
    sunrealtype sr = S->s_cur;
    int flag = CVode(S->cv, stop, S->y, &sr, CV_ONE_STEP);
    if (flag < 0) {
      CVodeGetCurrentTime(S->cv, &sr);
      CVodeGetDky(S->cv, sr, 0, S->y);
      S->s_cur = sr;
      S->t_target = KS_NOT_A_TIME;
      return cv_fail(S, flag, sr);
    }
    S->s_cur = sr;
    if (interp && sr >= target) {
      if (CVodeGetDky(S->cv, target, 0, S->y) != CV_SUCCESS) {
        snprintf(S->err, sizeof S->err, "interpolation to s = %.6g failed", target);
        return KS_ENUMERIC;
      }
      S->s_cur = target;
      if (steady_now(S)) *why = KS_SOLVER_STEADY;
      break;
    }
    if (flag == CV_ROOT_RETURN) {
      S->roots++;
      if (S->rank == 0) S->ydata[S->ns + 1] = target; /* exact output time */
      break;
    }
    if (flag == CV_TSTOP_RETURN) {
      *why = (by_t || target > S->o.s_max) ? KS_SOLVER_SMAX : KS_SOLVER_REACHED;
      break;
    }
    if (steady_now(S)) {
      *why = KS_SOLVER_STEADY;
      break;
    }
    if (++nstep > S->o.max_steps) {
      snprintf(S->err, sizeof S->err, "more than %ld steps in one output interval (at s = %.6g)",
               S->o.max_steps, (double)sr);
      S->t_target = KS_NOT_A_TIME;
      return KS_ECONV;
    }
  }
  S->t_target = KS_NOT_A_TIME;
  if (!all_finite(S)) {
    snprintf(S->err, sizeof S->err, "non-finite state at s = %.6g", S->s_cur);
    return KS_ENUMERIC;
  }
  return KS_OK;
}

/* ---- the run driver (solver_run.c: ks_solver_run, mirrored) ---- */

/* The status of the lowest failing rank, on every rank (0 if none). */
static int agree(const ks_solver_mpi *S, int rc) {
  int size = 1, mine, low;
  MPI_Comm_size(S->comm, &size);
  mine = rc ? S->rank : size;
  KS_TIMED(S, MPI_Allreduce(&mine, &low, 1, MPI_INT, MPI_MIN, S->comm));
  if (low == size) return KS_OK;
  KS_TIMED(S, MPI_Bcast(&rc, 1, MPI_INT, low, S->comm));
  return rc;
}

int ks_solver_mpi_run(ks_solver_mpi *S, const ks_solver_run_options *o, ks_solver_mpi_observer obs, void *user,
                      ks_solver_run_result *r) {
  if (!r) return KS_EINVAL;
  memset(r, 0, sizeof *r);
  r->lambda.lambda = r->lambda.err = NAN;
  r->T_err = r->a2_err = NAN;
  if (!S) return r->status = KS_EINVAL;
  char m[200];
  if (ks_solver_run_options_check(o, m, sizeof m)) {
    set_err(S, m);
    return r->status = KS_EINVAL;
  }
  const double t0 = MPI_Wtime();
  ks_solver_state st;
  memset(&st, 0, sizeof st);
  int isnap = 0, k = 0, cap = 0, rc = KS_OK;
  double z0 = 0;
  r->stop = KS_SOLVER_REACHED;
  S->err[0] = 0;
  for (;;) {
    rc = ks_solver_mpi_get_state(S, &st);
    if (rc) {
      snprintf(S->err, sizeof S->err, "state evaluation failed at s = %.6g", S->s_cur);
      break;
    }
    if (r->nrows > 0 && st.s == r->rows[r->nrows - 1].s) break; /* nothing advanced (s_max) */
    if (r->nrows == 0) z0 = fabs(st.zeta);
    if (!ks_solver_state_finite(&st)) {
      snprintf(S->err, sizeof S->err, "non-finite values in the state at s = %.6g", st.s);
      rc = KS_ENUMERIC;
      break;
    }
    rc = agree(S, ks_solver_rows_push(r, &cap, &st));
    if (rc) {
      set_err(S, "out of memory for the output rows");
      break;
    }
    if (obs) {
      ks_solver_sample smp = {&st, r->nrows - 1, 0, NAN, S->ydata,
                              ks_solver_run_progress(o, S->o.s_max, S->o.steady_tol, z0, &st), MPI_Wtime() - t0};
      /* as ks_solver_run: the row once, or once per snapshot due (st.t is rank 0's on every
         rank, so every rank flags the same rows and the observer may gather) */
      int any = 0;
      while (!rc && ks_solver_run_snap(o, &st, &isnap, &smp.snap_time)) {
        smp.flags = KS_SAMPLE_SNAPSHOT;
        any = 1;
        rc = agree(S, obs(S, &smp, user));
      }
      if (!any) rc = agree(S, obs(S, &smp, user)); /* e.g. rank 0 cannot write its row: every rank stops */
      if (rc) {
        if (!S->err[0]) snprintf(S->err, sizeof S->err, "the observer stopped the run (%s)", ks_strerror(rc));
        break;
      }
    }
    if ((rc = ks_solver_run_tail(r, o, &st, S->err, sizeof S->err)) != KS_OK) break;
    int by_t = 0;
    double target = 0;
    if (!ks_solver_run_next(r, o, &st, &k, &by_t, &target)) break;
    ks_solver_stop why;
    rc = ks_solver_mpi_advance(S, by_t, target, &why);
    if (rc) {
      char keep[sizeof S->err];
      memcpy(keep, S->err, sizeof keep);
      if (ks_solver_mpi_get_state(S, &st) != KS_OK) st = r->rows[r->nrows - 1];
      memcpy(S->err, keep, sizeof keep);
      break;
    }
    r->stop = why;
  }
  ks_solver_run_finish(r, o, rc, &st);
  ks_solver_mpi_get_stats(S, &r->stats);
  r->wall = MPI_Wtime() - t0;
  return r->status;
}

/* ---- the whole grid and its radial average ---- */

int ks_solver_mpi_gather(const ks_solver_mpi *S, int root, double *phi) {
  if (!S) return KS_EINVAL;
  int size = 1;
  MPI_Comm_size(S->comm, &size);
  int *cnt = malloc(sizeof(int) * 2 * (size_t)size), c = (int)S->ns, bad = !cnt, any = 0;
  KS_TIMED(S, MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, S->comm));
  if (any) {
    free(cnt);
    return KS_ENOMEM;
  }
  int *dsp = cnt + size;
  MPI_Allgather(&c, 1, MPI_INT, cnt, 1, MPI_INT, S->comm);
  for (int r = 0, off = 0; r < size; r++) {
    dsp[r] = off;
    off += cnt[r];
  }
  MPI_Gatherv(S->ydata, c, MPI_DOUBLE, phi, cnt, dsp, MPI_DOUBLE, root, S->comm);
  free(cnt);
  return KS_OK;
}

int ks_solver_mpi_radial(const ks_solver_mpi *S, int nbins, double *r, double *f, long *count) {
  if (!S || nbins < 1 || !r || !f) return KS_EINVAL;
  double *sum = calloc(2 * (size_t)nbins, sizeof(double)), *tot = calloc(2 * (size_t)nbins, sizeof(double));
  int bad = !sum || !tot, any = 0;
  KS_TIMED(S, MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, S->comm));
  if (any) {
    free(sum);
    free(tot);
    return KS_ENOMEM;
  }
  const double dr = S->g.L / nbins;
  for (size_t i = 0; i < S->ns; i++) { /* as ks_solver_radial: shells of width L/nbins */
    int b = (int)(sqrt(S->c2[i]) / dr);
    if (b < nbins) {
      sum[b] += S->ydata[i];
      sum[nbins + b] += 1.0;
    }
  }
  KS_TIMED(S, MPI_Allreduce(sum, tot, 2 * nbins, MPI_DOUBLE, MPI_SUM, S->comm));
  for (int b = 0; b < nbins; b++) {
    const long cb = (long)tot[nbins + b];
    r[b] = (b + 0.5) * dr;
    f[b] = cb ? tot[b] / (double)cb : 0.0;
    if (count) count[b] = cb;
  }
  free(sum);
  free(tot);
  return KS_OK;
}

/* ---- the steady state by KINSOL on N_Vector_Parallel (solver_steady.c, mirrored) ----
 * F_phi = J[phi; D] + A[phi] + (mass - 1) M0 + sum_i mom_i 2 c_i M0,
 * F_D = <c^2> - 3/2 (on rank 0, behind its slab), A the moment-free absorber
 * at the fixed rate options.absorb, M0 = pi^{-3/2} e^{-c^2}; preconditioner
 * -nu(c) on phi, 1 on D; KINSOL line search; every sum a slab sum plus one
 * MPI_Allreduce, so KINSOL's norms and decisions are the same on every rank. */
typedef struct {
  ks_solver_mpi *S;
  double *g0;
  int fail;
} steady_ctx;

static int steady_f(N_Vector u, N_Vector f, void *ud) {
  steady_ctx *C = ud;
  ks_solver_mpi *S = C->S;
  const double *U = N_VGetArrayPointer(u);
  double *F = N_VGetArrayPointer(f);
  double D = S->rank == 0 ? U[S->ns] : 0.0;
  KS_TIMED(S, MPI_Bcast(&D, 1, MPI_DOUBLE, 0, S->comm));
  if (!(D > 0) || !isfinite(D)) return 1;
  S->ncoll++;
  if (ks_collision_mpi_apply(S->op, U, D, F) != KS_OK) {
    C->fail = 1;
    return -1;
  }
  if (!S->op_conserves) conserve_fix(S, U, F);
  if (S->o.absorb > 0) {
    for (size_t i = 0; i < S->ns; i++) S->A[i] = -S->o.absorb * S->absorb[i] * U[i];
    moment_fix(S, U, S->A, 0);
    for (size_t i = 0; i < S->ns; i++) F[i] += S->A[i];
  }
  double loc[5] = {0}, tot[5];
  for (size_t i = 0; i < S->ns; i++) {
    loc[0] += U[i];
    loc[1] += S->c2[i] * U[i];
    for (int b = 0; b < 3; b++) loc[2 + b] += S->cax[(size_t)b * S->ns + i] * U[i];
  }
  KS_TIMED(S, MPI_Allreduce(loc, tot, 5, MPI_DOUBLE, MPI_SUM, S->comm));
  for (int k = 0; k < 5; k++) tot[k] *= S->cell;
  int bad = 0;
  for (size_t i = 0; i < S->ns; i++) {
    double add = tot[0] - 1.0;
    for (int b = 0; b < 3; b++) add += 2.0 * S->cax[(size_t)b * S->ns + i] * tot[2 + b];
    F[i] += add * C->g0[i];
    bad |= !isfinite(F[i]);
  }
  int any = 0;
  KS_TIMED(S, MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, S->comm));
  if (any) return 1;
  if (S->rank == 0) F[S->ns] = tot[1] - 1.5;
  return 0;
}

static int steady_psolve(N_Vector u, N_Vector us, N_Vector f, N_Vector fs, N_Vector v, void *ud) {
  (void)u;
  (void)us;
  (void)f;
  (void)fs;
  ks_solver_mpi *S = ((steady_ctx *)ud)->S;
  double *V = N_VGetArrayPointer(v);
  for (size_t i = 0; i < S->ns; i++) V[i] /= -S->nu[i];
  return 0;
}

int ks_solver_mpi_steady(ks_solver_mpi *S, const ks_steady_options *o, ks_steady_result *res) {
  if (!S || !o || !res) return KS_EINVAL;
  memset(res, 0, sizeof *res);
  if (!S->cv) {
    set_err(S, "no initial state");
    return KS_EINVAL;
  }
  if (!(S->m.alpha < 1)) {
    snprintf(S->err, sizeof S->err,
             "alpha = %g: no finite steady state without energy loss (needs alpha < 1)", S->m.alpha);
    return KS_EINVAL;
  }
  char why[200] = "";
  if (!(o->fnorm_tol > 0)) snprintf(why, sizeof why, "fnorm_tol = %g: must be > 0", o->fnorm_tol);
  else if (!(o->pre_s >= 0)) snprintf(why, sizeof why, "pre_s = %g: must be >= 0", o->pre_s);
  else if (o->max_iters < 1) snprintf(why, sizeof why, "max_iters = %d: must be >= 1", o->max_iters);
  else if (o->maxl < 1) snprintf(why, sizeof why, "maxl = %d: must be >= 1", o->maxl);
  if (why[0]) {
    set_err(S, why);
    return KS_EINVAL;
  }
  int rc = KS_OK;
  if (o->pre_s > 0) {
    ks_solver_stop stp;
    rc = ks_solver_mpi_advance(S, 0, S->s_cur + o->pre_s, &stp);
    if (rc) return rc;
  }
  const size_t nloc = S->ns + (S->rank == 0 ? 1 : 0);
  const sunindextype nglob = (sunindextype)ks_grid_size(&S->g) + 1;
  steady_ctx C = {S, malloc(sizeof(double) * (S->ns ? S->ns : 1)), 0};
  N_Vector u = N_VNew_Parallel(S->comm, (sunindextype)nloc, nglob, S->ctx);
  N_Vector sc = u ? N_VClone(u) : NULL, fs = u ? N_VClone(u) : NULL;
  SUNLinearSolver ls = NULL;
  void *kin = NULL;
  int bad = !C.g0 || !u || !sc || !fs, any = 0;
  KS_TIMED(S, MPI_Allreduce(&bad, &any, 1, MPI_INT, MPI_MAX, S->comm));
  if (any) {
    rc = KS_ENOMEM;
    goto done;
  }
  for (size_t i = 0; i < S->ns; i++) C.g0[i] = pow(M_PI, -1.5) * exp(-S->c2[i]);
  double *U = N_VGetArrayPointer(u);
  memcpy(U, S->ydata, nloc * sizeof(double));
  N_VConst(1.0, sc);
  N_VConst(1.0, fs);
  kin = KINCreate(S->ctx);
  int flag = kin ? KINInit(kin, steady_f, u) : KIN_MEM_NULL;
  if (flag == KIN_SUCCESS) flag = ks_solver_kin_setup(kin, u, S->ctx, o, &C, steady_psolve, &ls);
  if (flag != KIN_SUCCESS) {
    snprintf(S->err, sizeof S->err, "KINSOL setup failed (flag %d)", flag);
    rc = KS_EINVAL;
    goto done;
  }
  S->err[0] = 0;
  flag = KINSol(kin, u, KIN_LINESEARCH, sc, fs);
  if (ks_solver_kin_result(kin, flag, res, S->err, sizeof S->err)) {
    rc = C.fail ? KS_ENUMERIC : KS_ECONV;
    goto done;
  }
  /* the steady state becomes the state (s and t unchanged) */
  memcpy(S->ydata, U, nloc * sizeof(double));
  double pm = 0;
  for (size_t i = 0; i < S->ns; i++) pm = fmax(pm, fabs(U[i]));
  KS_TIMED(S, MPI_Allreduce(&pm, &S->pmax, 1, MPI_DOUBLE, MPI_MAX, S->comm));
  if (CVodeReInit(S->cv, S->s_cur, S->y) != CV_SUCCESS) {
    set_err(S, "CVodeReInit failed after the steady solve");
    rc = KS_EINVAL;
    goto done;
  }
  ks_solver_state st;
  rc = ks_solver_mpi_get_state(S, &st);
  if (rc) goto done;
  ks_solver_steady_fill(res, &st);
done:
  if (kin) KINFree(&kin);
  if (ls) SUNLinSolFree(ls);
  if (u) N_VDestroy(u);
  if (sc) N_VDestroy(sc);
  if (fs) N_VDestroy(fs);
  free(C.g0);
  return rc;
}
#else
typedef int ks_solver_mpi_unused;
#endif
