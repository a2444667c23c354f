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

#include <complex.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <cvode/cvode_proj.h>
#include <fftw3-mpi.h>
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
  long nrhs;
  char err[256];
};

static void set_err(ks_solver_mpi *S, const char *what) { snprintf(S->err, sizeof S->err, "%s", what); }

const char *ks_solver_mpi_error(const ks_solver_mpi *S) { return S && S->err[0] ? S->err : "no error"; }

void ks_solver_mpi_free(ks_solver_mpi **pp) {
  if (!pp || !*pp) return;
  ks_solver_mpi *S = *pp;
  if (S->cv) CVodeFree(&S->cv);
  if (S->ls) SUNLinSolFree(S->ls);
  if (S->y) N_VDestroy(S->y);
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
  MPI_Allreduce(&x, &y, 1, MPI_DOUBLE, MPI_SUM, S->comm);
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
  MPI_Allreduce(s, t, 15, MPI_DOUBLE, MPI_SUM, S->comm);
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
  MPI_Allreduce(s, t, 20, MPI_DOUBLE, MPI_SUM, S->comm);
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
    fftw_mpi_execute_dft_r2c(S->fwd, S->fr, S->fc);
    for (size_t k = 0; k < nh; k++) acc[k] += I * ka[k] * fc[k];
  }
  for (size_t k = 0; k < nh; k++) fc[k] = acc[k] * S->kf[k];
  fftw_mpi_execute_dft_c2r(S->bwd, S->fc, S->fr);
  unpack(S, D, 0, NULL);
  pack(S, phi);
  fftw_mpi_execute_dft_r2c(S->fwd, S->fr, S->fc);
  memcpy(S->acc, S->fc, nh * sizeof(fftw_complex));
  for (int a = 0; a < 3; a++) {
    const double *ka = S->kax + (size_t)a * nh;
    for (size_t k = 0; k < nh; k++) fc[k] = I * ka[k] * acc[k] * S->kf[k];
    fftw_mpi_execute_dft_c2r(S->bwd, S->fc, S->fr);
    unpack(S, D, 1, S->cta + (size_t)a * S->ns);
  }
  for (size_t i = 0; i < S->ns; i++) D[i] = 0.5 * D[i] + 1.5 * phi[i];
  moment_fix(S, phi, D, 1);
}

/* F (slab) = d phi/ds at (phi, w = Delta*); returns zeta; rc as CVODE wants. */
static int rhs_eval(ks_solver_mpi *S, const double *phi, double w, double *F, double *zeta_out) {
  if (!isfinite(w) || w <= 0) return 1;
  S->nrhs++;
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
  MPI_Bcast(&w, 1, MPI_DOUBLE, 0, S->comm);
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
  MPI_Allreduce(sm, t, 35, MPI_DOUBLE, MPI_SUM, S->comm);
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
  int bad = !S->c1 || !S->ct || !S->kd || !S->sig || !S->c2 || !S->cax || !S->cta || !S->absorb || !S->nu ||
            !S->D || !S->A || !S->phis || !S->kax || !S->kf || !S->fr || !S->fc || !S->acc || !S->ydata;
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

int ks_solver_mpi_set_state(ks_solver_mpi *S, const double *phi, double delta_star) {
  if (!S || (!phi && S->ns) || !(delta_star > 0) || !isfinite(delta_star)) return KS_EINVAL;
  memcpy(S->ydata, phi, S->ns * sizeof(double));
  if (S->rank == 0) {
    S->ydata[S->ns] = delta_star;
    S->ydata[S->ns + 1] = 0.0;
  }
  double pm = 0;
  for (size_t i = 0; i < S->ns; i++) pm = fmax(pm, fabs(phi[i]));
  MPI_Allreduce(&pm, &S->pmax, 1, MPI_DOUBLE, MPI_MAX, S->comm);
  S->s_cur = 0;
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

int ks_solver_mpi_get_state(ks_solver_mpi *S, ks_solver_state *st) {
  if (!S || !st) return KS_EINVAL;
  memset(st, 0, sizeof *st);
  double loc[3] = {0, 0, 0}, tot[3];
  for (size_t i = 0; i < S->ns; i++) {
    loc[0] += S->ydata[i];
    loc[1] += S->c2[i] * S->ydata[i];
    loc[2] += S->c2[i] * S->c2[i] * S->ydata[i];
  }
  MPI_Allreduce(loc, tot, 3, MPI_DOUBLE, MPI_SUM, S->comm);
  double ext[2] = {0, 0};
  if (S->rank == 0) {
    ext[0] = S->ydata[S->ns];
    ext[1] = S->ydata[S->ns + 1];
  }
  MPI_Bcast(ext, 2, MPI_DOUBLE, 0, S->comm);
  st->s = S->s_cur;
  st->delta_star = ext[0];
  st->t = ext[1];
  st->T = ks_T_from_delta_star(ext[0]);
  st->zeta = S->last_zeta;
  st->zeta_star = S->last_zeta / S->m.ge;
  st->a2 = ks_a2_from_raw(3, tot[1] / tot[0], tot[2] / tot[0]);
  st->mass_err = tot[0] * S->cell - 1.0;
  return KS_OK;
}

void ks_solver_mpi_counts(const ks_solver_mpi *S, long *steps, long *nrhs) {
  long ns = 0;
  if (S && S->cv) CVodeGetNumSteps(S->cv, &ns);
  if (steps) *steps = ns;
  if (nrhs) *nrhs = S ? S->nrhs : 0;
}
#else
typedef int ks_solver_mpi_unused;
#endif
