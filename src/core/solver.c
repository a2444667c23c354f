/* solver.c — CVODE integration of the scaled homogeneous kinetic equation
 * (3.5) of the Delta model, in the collision time s of (3.19):
 *   d phi/ds = J[phi; Delta*] - (zeta/2) div_c(c phi),  zeta = -(2/d) int c^2 J,
 *   d(Delta*)/ds = (zeta/2) Delta*,  dt/ds = Delta*,  T = 1/(2 Delta*^2)
 * (J = g_e n* J_B from ks_collision; zeta = g_e zeta*_B, (3.6), (3.18)).
 * From phi(c) = v0^d f(v0 c)/n and dv0/dt = -(zeta_phys/2) v0.
 *
 * Drift: div(c phi) = sum_i d_i(ct_i phi) by FFT differentiation of the
 * periodic products ct_i phi, ct = c with the edge value c_0 = -L replaced
 * by 0 (so ct is odd on the periodic grid and the edge point carries no
 * flux).  The k = 0 mode of a spectral derivative vanishes, so the drift
 * conserves mass to round-off.  An exponential filter exp(-36 (k/k_N)^p)
 * per axis (Hou-Li, p = 36) damps the aliased top modes; it leaves mass
 * unchanged.  Initial data that are not smooth (square, file) are filtered
 * with order p0 (default 8), then corrected to unit mass, zero momentum and
 * <c^2> = d/2 exactly on the grid with low-order Gaussian terms.
 *
 * Integrator: y = (phi, Delta*, t); Adams + fixed point (default) or BDF +
 * matrix-free GMRES with the diagonal preconditioner 1 + gamma nu(c),
 * nu(c) = g_e kappa_d sqrt(c^2 + <|c|>_0^2) (the loss frequency of hard
 * disks/spheres against a Gaussian).  Output at physical times by CVODE
 * root finding on t(s) - t_out; steady stop when |zeta| < tol (checked on
 * the CVODE interpolant, confirmed by an exact evaluation). */
#include "solver_internal.h"

#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <cvode/cvode_proj.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_spgmr.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#define KS_NOT_A_TIME 1e300

static void set_err(ks_solver *S, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(S->err, sizeof S->err, fmt, ap);
  va_end(ap);
}

#if SUNDIALS_VERSION_MAJOR >= 7
static void err_handler(int line, const char *func, const char *file, const char *msg,
                        SUNErrCode code, void *data, SUNContext ctx) {
  (void)line;
  (void)file;
  (void)code;
  (void)ctx;
  ks_solver *S = data;
  snprintf(S->err, sizeof S->err, "%s: %s", func ? func : "SUNDIALS", msg ? msg : "");
}
#else
static void err_handler(int code, const char *module, const char *func, char *msg,
                        void *data) {
  ks_solver *S = data;
  if (code >= 0) return; /* warnings */
  snprintf(S->err, sizeof S->err, "%s %s: %s", module ? module : "", func ? func : "",
           msg ? msg : "");
}
#endif

void ks_solver_options_default(const ks_grid *g, ks_solver_options *o) {
  memset(o, 0, sizeof *o);
  o->method = KS_SOLVER_BDF; /* measured: Adams + fixed point is stability-limited */
  o->rtol = 1e-8;
  o->atol = 1e-12;
  o->max_steps = 2000000;
  o->fp_accel = 0;
  o->gmres_maxl = 20;
  o->threads = 1;
  o->filter_order = 36;
  o->init_filter_order = 8;
  o->drift_fix = 1;
  o->drift_form = 1;
  o->project = 1;
  o->dstar_weight = 1.0;
  o->absorb = KS_SOLVER_ABSORB;
  o->absorb_r = KS_SOLVER_ABSORB_R;
  o->absorb_heat = KS_SOLVER_ABSORB_HEAT;
  o->hcs = 0;
  o->steady_tol = 1e-7;
  o->s_max = 1e4;
  ks_collision_options_default(g, &o->collision);
  /* 2D: 16 directions and a low-rank cut of 1e-6 (the operator's own
     defaults are 24 and 1e-7): measured on the default scene, T(t) within
     5e-8 of the N = 96, rtol = 1e-10, 32-direction reference at about half
     the cost (README, solver performance) */
  if (g->dim == 2) { /* offset set: 2 orbits of D4 instead of 3, same T(t) error (docs/bench.md) */
    o->collision.n_dirs = KS_SOLVER_DIRS_2D;
    o->collision.dir_set = KS_DIRS_OFFSET;
    o->collision.lr_tol = KS_SOLVER_LR_TOL_2D;
  } else { /* offset set: 2 directions per orbit of the reflection group (docs/solver3d.md) */
    o->collision.n_dirs = KS_SOLVER_DIRS_3D;
    o->collision.dir_set = KS_DIRS_OFFSET;
    o->collision.lr_tol = KS_SOLVER_LR_TOL_3D;
    o->rtol = KS_SOLVER_RTOL_3D;
    o->atol = KS_SOLVER_ATOL_3D;
    o->absorb = KS_SOLVER_ABSORB_3D;
    o->max_order = KS_SOLVER_MAX_ORDER_3D;
  }
  o->collision_fn = NULL;
  o->collision_ctx = NULL;
}

int ks_solver_options_check(const ks_grid *g, const ks_model *m, const ks_solver_options *o,
                            char *msg, size_t msglen) {
  char why[KS_MSG_MAX] = "";
  if (!g || !m || !o) snprintf(why, sizeof why, "grid, model or options: NULL");
  else if (ks_model_check(m, why, sizeof why) != KS_OK) {
  } else if (g->dim != m->dim) snprintf(why, sizeof why, "grid.dim = %d: must equal dim = %d", g->dim, m->dim);
  else if (g->n < KS_SOLVER_GRID_MIN || g->n > KS_SOLVER_GRID_MAX || g->n % 2)
    snprintf(why, sizeof why, "grid.n = %d: must be even, %d <= n <= %d", g->n, KS_SOLVER_GRID_MIN,
             KS_SOLVER_GRID_MAX);
  else if (!(g->L >= KS_SOLVER_L_MIN && g->L <= KS_SOLVER_L_MAX))
    snprintf(why, sizeof why, "grid.L = %g: must be %g <= L <= %g", g->L, KS_SOLVER_L_MIN, KS_SOLVER_L_MAX);
  else if (!(o->rtol >= KS_SOLVER_RTOL_MIN && o->rtol <= KS_SOLVER_RTOL_MAX))
    snprintf(why, sizeof why, "rtol = %g: must be %g <= rtol <= %g", o->rtol, KS_SOLVER_RTOL_MIN,
             KS_SOLVER_RTOL_MAX);
  else if (!(o->atol >= KS_SOLVER_ATOL_MIN && o->atol <= KS_SOLVER_ATOL_MAX))
    snprintf(why, sizeof why, "atol = %g: must be %g <= atol <= %g", o->atol, KS_SOLVER_ATOL_MIN,
             KS_SOLVER_ATOL_MAX);
  else if (o->max_steps < 1) snprintf(why, sizeof why, "max_steps = %ld: must be >= 1", o->max_steps);
  else if (o->filter_order < 0 || o->filter_order > KS_SOLVER_FILTER_MAX || o->filter_order % 2)
    snprintf(why, sizeof why, "filter_order = %d: must be even, 0 <= order <= %d", o->filter_order,
             KS_SOLVER_FILTER_MAX);
  else if (o->init_filter_order < 0 || o->init_filter_order > KS_SOLVER_FILTER_MAX || o->init_filter_order % 2)
    snprintf(why, sizeof why, "init_filter_order = %d: must be even, 0 <= order <= %d",
             o->init_filter_order, KS_SOLVER_FILTER_MAX);
  else if (!(o->s_max > 0)) snprintf(why, sizeof why, "s_max = %g: must be > 0", o->s_max);
  else if (o->max_order < 0 || o->max_order > 12)
    snprintf(why, sizeof why, "max_order = %d: must be 0 <= max_order <= 12", o->max_order);
  else if (!(o->absorb >= 0 && o->absorb <= 1e3))
    snprintf(why, sizeof why, "absorb = %g: must be 0 <= absorb <= 1000", o->absorb);
  else if (!(o->absorb_heat >= 0 && o->absorb_heat <= 1e5))
    snprintf(why, sizeof why, "absorb_heat = %g: must be 0 <= absorb_heat <= 1e5", o->absorb_heat);
  else if (!(o->absorb_r >= 0.1 && o->absorb_r < 1.4))
    snprintf(why, sizeof why, "absorb_r = %g: must be 0.1 <= absorb_r < 1.4", o->absorb_r);
  else if (!(o->dstar_weight > 0)) snprintf(why, sizeof why, "dstar_weight = %g: must be > 0", o->dstar_weight);
  else if (!(o->steady_tol >= 0 && o->steady_tol <= 1))
    snprintf(why, sizeof why, "steady_tol = %g: must be 0 <= steady_tol <= 1", o->steady_tol);
  else if (o->fp_accel < 0 || o->fp_accel > 20)
    snprintf(why, sizeof why, "fp_accel = %d: must be 0 <= fp_accel <= 20", o->fp_accel);
  else if (o->gmres_maxl < 1) snprintf(why, sizeof why, "gmres_maxl = %d: must be >= 1", o->gmres_maxl);
  else if (o->threads < 0) snprintf(why, sizeof why, "threads = %d: must be >= 0", o->threads);
  else if (o->collision.n_dirs != 0 &&
           (o->collision.n_dirs < KS_SOLVER_DIRS_MIN || o->collision.n_dirs > KS_SOLVER_DIRS_MAX))
    snprintf(why, sizeof why, "collision.n_dirs = %d: must be %d <= n_dirs <= %d", o->collision.n_dirs,
             KS_SOLVER_DIRS_MIN, KS_SOLVER_DIRS_MAX);
  else if (!(o->collision.lr_tol >= 0 && o->collision.lr_tol < 1))
    snprintf(why, sizeof why, "collision.lr_tol = %g: must be 0 <= lr_tol < 1", o->collision.lr_tol);
  else {
    char cw[256];
    if (ks_collision_options_check(g, m, &o->collision, cw, sizeof cw) != KS_OK)
      snprintf(why, sizeof why, "collision.%s", cw);
  }
  if (why[0]) {
    if (msg && msglen) snprintf(msg, msglen, "%s", why);
    return KS_EINVAL;
  }
  return KS_OK;
}

const char *ks_solver_error(const ks_solver *S) { return S->err[0] ? S->err : "no error"; }
const double *ks_solver_phi(const ks_solver *S) { return N_VGetArrayPointer(S->y); }
const ks_grid *ks_solver_grid(const ks_solver *S) { return &S->g; }
const ks_collision *ks_solver_collision(const ks_solver *S) { return S->op; }

/* Solves the k x k system sum_v M[u][v] x[v] = r[u] (SPD Gram matrix, k <= 5). */
static void solve_small(int k, double M[5][5], double *r, double *x) {
  for (int u = 0; u < k; u++)
    for (int v = u + 1; v < k; v++) {
      double f = M[v][u] / M[u][u];
      for (int w = u; w < k; w++) M[v][w] -= f * M[u][w];
      r[v] -= f * r[u];
    }
  for (int u = k - 1; u >= 0; u--) {
    double acc = r[u];
    for (int w = u + 1; w < k; w++) acc -= M[u][w] * x[w];
    x[u] = acc / M[u][u];
  }
}

/* The moment basis psi = (1, c_1, ..., c_d, c^2) at grid point i and
 * the combination sum_u x_u psi_u (k = d + 1 leaves out c^2). */
static inline void basis_at(const ks_solver *S, size_t i, double *psi) {
  const int d = S->g.dim;
  psi[0] = 1.0;
  psi[d + 1] = S->c2[i];
  for (int b = 0; b < d; b++) psi[b + 1] = S->cax[(size_t)b * S->np + i];
}

/* M += w psi psi^T on the upper triangle (gram_finish mirrors it): the same
 * products as the full k x k loop, in the same order, so the same bits. */
static inline void gram_add(int k, double M[5][5], const double *psi, double w) {
  for (int u = 0; u < k; u++)
    for (int v = u; v < k; v++) M[u][v] += psi[u] * psi[v] * w;
}

static void gram_finish(int k, double M[5][5]) {
  for (int u = 0; u < k; u++)
    for (int v = 0; v < u; v++) M[u][v] = M[v][u];
}

static inline double combo_at(const ks_solver *S, size_t i, int k, const double *x) {
  double psi[5], f = 0;
  basis_at(S, i, psi);
  for (int u = 0; u < k; u++) f += x[u] * psi[u];
  return f;
}

/* J += (b0 + b.c) |phi| with (b0, b) such that int J = 0 and int c J = 0
 * exactly on the grid: the solver's own conservative fix, on top of the
 * operator's, so that round-off and truncation leaks cannot accumulate (the
 * scaled momentum grows like sqrt(T0/T) on the cooling branch). */
static void conserve_fix(ks_solver *S, const double *phi, double *J) {
  const int d = S->g.dim, k = d + 1;
  double M[5][5] = {{0}}, r[5] = {0}, x[5] = {0}, psi[5];
  const double *W = S->wref ? S->wref : phi; /* frozen weights (ks_solver_rhs) */
  for (size_t i = 0; i < S->np; i++) {
    double w = fabs(W[i]);
    basis_at(S, i, psi);
    for (int u = 0; u < k; u++) r[u] -= psi[u] * J[i];
    gram_add(k, M, psi, w);
  }
  gram_finish(k, M);
  if (!(M[0][0] > 0)) return;
  solve_small(k, M, r, x);
  for (size_t i = 0; i < S->np; i++) {
    double corr = combo_at(S, i, k, x);
    J[i] += corr * fabs(W[i]);
  }
}

/* CVODE projection (BDF): after each step the state is put back on the
 * manifold mass = 1, momentum = 0, <c^2> = d/2 (the invariants of (3.5) in
 * the scaled variables) by corr = |phi| (x0 + x.c + x2 c^2), and the
 * error estimate loses its components along the same constraints.  Without
 * it, the inexact Newton-Krylov solves leak ~rtol of mass and momentum per
 * step, which accumulates over long runs. */
static int project(sunrealtype s, N_Vector ycur, N_Vector corr, sunrealtype eps, N_Vector err,
                   void *ud) {
  (void)s;
  (void)eps;
  ks_solver *S = ud;
  const int d = S->g.dim, k = d + 2;
  const double *Y = N_VGetArrayPointer(ycur);
  double *C = N_VGetArrayPointer(corr), *E = err ? N_VGetArrayPointer(err) : NULL;
  double M[5][5] = {{0}}, r[5] = {0}, re[5] = {0}, x[5] = {0}, psi[5];
  for (size_t i = 0; i < S->np; i++) {
    double w = fabs(Y[i]);
    basis_at(S, i, psi);
    for (int u = 0; u < k; u++) {
      r[u] -= psi[u] * Y[i];
      if (E) re[u] -= psi[u] * E[i];
    }
    gram_add(k, M, psi, w);
  }
  gram_finish(k, M);
  if (!(M[0][0] > 0)) return 1;
  r[0] += 1.0 / S->cell;
  r[d + 1] += 0.5 * d / S->cell;
  double Mc[5][5];
  memcpy(Mc, M, sizeof M);
  solve_small(k, Mc, r, x);
  for (int u = 0; u < k; u++)
    if (!isfinite(x[u])) return 1;
  for (size_t i = 0; i < S->np; i++) {
    double f = combo_at(S, i, d + 2, x);
    C[i] = f * fabs(Y[i]);
  }
  C[S->np] = C[S->np + 1] = 0.0;
  if (E) {
    solve_small(k, M, re, x);
    for (size_t i = 0; i < S->np; i++) {
      E[i] += combo_at(S, i, k, x) * fabs(Y[i]);
    }
  }
  return 0;
}

int ks_solver_collision_eval(ks_solver *S, const double *phi, double delta_star, double *out) {
  S->ncoll++;
  int rc = S->o.collision_fn ? S->o.collision_fn(S->o.collision_ctx, phi, delta_star, out)
                             : ks_collision_apply(S->op, phi, delta_star, out);
  if (rc == KS_OK && S->o.drift_fix) conserve_fix(S, phi, out);
  return rc;
}

void ks_solver_moments(const ks_solver *S, const double *phi, ks_grid_moments *mo) {
  ks_grid_moments_of(&S->g, phi, mo);
}

/* ---- spectral drift ---- */

/* Conservative fix: D += (b0 + b2 c^2 + sum_i b_i c_i) |phi| so that the
 * grid moments of D are exactly those of div(c phi) on the continuum:
 * int D = 0, int c_i D = -int c_i phi, int c^2 D = -2 int c^2 phi.  Then
 * mass, momentum and <c^2> = d/2 are conserved by the discrete system to
 * round-off (the spectral D meets them only to truncation accuracy when phi
 * is not negligible at the box edge). */
static void moment_fix(ks_solver *S, const double *phi, double *D, int exact_drift) {
  const size_t np = S->np;
  const int d = S->g.dim;
  double p0 = 0, p2 = 0, p4 = 0, m2 = 0, d0 = 0, d2 = 0, pm[3] = {0, 0, 0},
         pmm[3] = {0, 0, 0}, dm[3] = {0, 0, 0};
  const double *W = S->wref ? S->wref : phi; /* frozen weights (ks_solver_rhs) */
  for (size_t i = 0; i < np; i++) {
    double c2 = S->c2[i], f = fabs(W[i]);
    p0 += f;
    p2 += c2 * f;
    p4 += c2 * c2 * f;
    m2 += c2 * phi[i];
    d0 += D[i];
    d2 += c2 * D[i];
    for (int b = d - 1; b >= 0; b--) {
      double c = S->cax[(size_t)b * np + i];
      pm[b] += c * phi[i];
      pmm[b] += c * c * f;
      dm[b] += c * D[i];
    }
  }
  /* targets: div(c phi) has moments (0, -int c phi, -2 int c^2 phi); the
     absorber has (0, 0, 0) */
  double r0 = -d0, r2 = (exact_drift ? -2 * m2 : 0.0) - d2, det = p0 * p4 - p2 * p2;
  if (!(fabs(det) > 0)) return;
  double b0 = (r0 * p4 - p2 * r2) / det, b2 = (p0 * r2 - p2 * r0) / det, bm[3] = {0, 0, 0};
  for (int b = 0; b < d; b++)
    if (pmm[b] > 0) bm[b] = ((exact_drift ? -pm[b] : 0.0) - dm[b]) / pmm[b];
  for (size_t i = 0; i < np; i++) {
    double corr = b0 + b2 * S->c2[i];
    for (int b = d - 1; b >= 0; b--) corr += bm[b] * S->cax[(size_t)b * np + i];
    D[i] += corr * fabs(W[i]);
  }
}

/* Edge absorber A = -kappa w(c) phi, w = ((|c| - r L)/(sqrt(d) L - r L))^2
 * beyond |c| = r L (default r = 0.7; kappa below), with its grid moments of
 * 1, c, c^2 removed as above (so it conserves mass, momentum and <c^2>).
 * Beyond |c| ~ R + S the truncated operator has neither loss nor gain, so
 * without it values there are neutral: a continuum of near-steady states
 * differing in the corners.  Measured (N = 48, s = 1000): the Gibbs ringing
 * of the filtered square start left 5e-7 of mass in the edge layer and a
 * spurious T = 21.2651 at alpha = 0.8 (true 21.2552); heating from T0 = 10 at
 * alpha = 0.99 grew edge mass 1.4e-4 and reached T = 8813 (true 7891).  With
 * the absorber: 21.25521 and 7891.35, edge mass 2e-10 and 3e-9.
 * On the heating branch (zeta < 0) the drift contracts the distribution:
 * the flow enters the box through its edge, and whatever the periodic
 * edge holds is carried inward and amplified.  The rate therefore grows
 * with the contraction, kappa = absorb + absorb_heat max(0, -zeta).
 * Measured (alpha = 0.8, T0 = 1, N = 64) against DSMC N = 1000 x 200 at
 * t = 1.2: T 11.228 +- 0.016, a2 -0.0694 +- 0.0017; kappa = 1: a2 = +0.028,
 * a3 = -1.49 (edge mass 1e-4 carried in); kappa = 1000 (r = 0.6): T 11.235,
 * a2 -0.0699. */
void ks_solver_absorber(ks_solver *S, const double *phi, double rate, double *A) {
  for (size_t i = 0; i < S->np; i++) A[i] = -rate * S->absorb[i] * phi[i];
  moment_fix(S, phi, A, 0);
}

/* Index along axis a of the complex coefficient k (r2c layout n x ... x (n/2+1)). */
static int kindex(const ks_solver *S, size_t k, int a) {
  const int n = S->g.n, d = S->g.dim, nh = n / 2 + 1;
  if (a == d - 1) return (int)(k % (size_t)nh);
  size_t q = k / (size_t)nh;
  for (int b = d - 2; b > a; b--) q /= (size_t)n;
  return (int)(q % (size_t)n);
}

/* Drift filter factor times 1/n^d at coefficient k. */
static double kfilter(const ks_solver *S, size_t k) {
  const int n = S->g.n, d = S->g.dim, nh = n / 2 + 1;
  size_t q = k;
  double f = S->sig[q % (size_t)nh];
  q /= (size_t)nh;
  for (int b = d - 2; b >= 0; b--) {
    f *= S->sig[q % (size_t)n];
    q /= (size_t)n;
  }
  return f / (double)S->np;
}

/* Coordinate ct along axis a at grid point i (row-major). */
static double ct_at(const ks_solver *S, size_t i, int a) {
  const int n = S->g.n, d = S->g.dim;
  for (int b = d - 1; b > a; b--) i /= (size_t)n;
  return S->ct[i % (size_t)n];
}

/* div(c phi) in the skew-symmetric form
 *   D = (1/2) [sum_a d_a(ct_a phi) + sum_a ct_a d_a phi] + (d/2) phi,
 * equal to div(c phi) on the continuum.  With the spectral derivative
 * (skew-symmetric, Nyquist mode zeroed) and ct a diagonal factor, the
 * bracket is a skew-symmetric matrix, so the discrete drift has no
 * spurious growing modes: the plain conservative form d_a(ct_a phi) has
 * modes at the periodic seam that grow at a rate ~ |zeta| k_N L on the
 * heating branch (measured: a2 -> -1 within s = 2 from T0 = 1, alpha = 0.8,
 * where DSMC gives -0.05).  The moment fix below then makes the moments of
 * 1, c, c^2 exact. */
static void drift(ks_solver *S, const double *phi, double *D) {
  const int d = S->g.dim;
  const size_t np = S->np, nc = S->nc;
  for (size_t k = 0; k < nc; k++) S->acc[k] = 0;
  for (int a = 0; a < d; a++) {
    const double *cta = S->cta + (size_t)a * np, *ka = S->kax + (size_t)a * nc;
    for (size_t i = 0; i < np; i++) S->fr[i] = cta[i] * phi[i];
    fftw_execute(S->fwd);
    for (size_t k = 0; k < nc; k++) S->acc[k] += I * ka[k] * S->fc[k];
  }
  for (size_t k = 0; k < nc; k++) S->fc[k] = S->acc[k] * S->kf[k];
  fftw_execute(S->bwd);
  memcpy(D, S->fr, np * sizeof(double));
  if (S->o.drift_form == 0) {
    if (S->o.drift_fix) moment_fix(S, phi, D, 1);
    return;
  }
  memcpy(S->fr, phi, np * sizeof(double));
  fftw_execute(S->fwd);
  memcpy(S->acc, S->fc, nc * sizeof(fftw_complex));
  for (int a = 0; a < d; a++) {
    const double *cta = S->cta + (size_t)a * np, *ka = S->kax + (size_t)a * nc;
    for (size_t k = 0; k < nc; k++) S->fc[k] = I * ka[k] * S->acc[k] * S->kf[k];
    fftw_execute(S->bwd);
    for (size_t i = 0; i < np; i++) D[i] += cta[i] * S->fr[i];
  }
  for (size_t i = 0; i < np; i++) D[i] = 0.5 * D[i] + 0.5 * d * phi[i];
  if (S->o.drift_fix) moment_fix(S, phi, D, 1);
}

int ks_solver_drift(ks_solver *S, const double *phi, double *D) {
  if (!S || !phi || !D) return KS_EINVAL;
  drift(S, phi, D);
  return KS_OK;
}

/* phi <- filtered phi (per-axis exponential filter sig0). */
static void filter_data(ks_solver *S, double *phi) {
  const int n = S->g.n, d = S->g.dim, nh = n / 2 + 1;
  memcpy(S->fr, phi, S->np * sizeof(double));
  fftw_execute(S->fwd);
  for (size_t k = 0; k < S->nc; k++) {
    size_t q = k;
    double f = S->sig0[q % (size_t)nh];
    q /= (size_t)nh;
    for (int b = d - 2; b >= 0; b--) {
      f *= S->sig0[q % (size_t)n];
      q /= (size_t)n;
    }
    S->fc[k] *= f / (double)S->np;
  }
  fftw_execute(S->bwd);
  memcpy(phi, S->fr, S->np * sizeof(double));
}

/* ---- CVODE callbacks ---- */

/* The right-hand side for the state (Y = phi, w = Delta*): F[0..np) =
 * d phi/ds, F[np] = d(Delta*) / ds.  rate < 0: the absorber rate of the rule
 * absorb + absorb_heat max(0, -zeta), else that rate.  Uses S->D as work;
 * returns the CVODE convention (0, 1 recoverable, -1 fatal). */
static int rhs_eval(ks_solver *S, const double *Y, double w, double rate, double *F,
                    double *zeta_out, double *rate_out) {
  const size_t np = S->np;
  if (!isfinite(w) || w <= 0) return 1;
  double dstar = S->o.hcs ? 0.0 : w;
  if (ks_solver_collision_eval(S, Y, dstar, F) != KS_OK) return -1;
  double m2 = 0;
  for (size_t i = 0; i < np; i++) m2 += S->c2[i] * F[i];
  double zeta = -(2.0 / S->g.dim) * S->cell * m2;
  if (!isfinite(zeta)) return 1;
  drift(S, Y, S->D);
  for (size_t i = 0; i < np; i++) F[i] -= 0.5 * zeta * S->D[i];
  double ar = rate >= 0 ? rate : S->o.absorb + S->o.absorb_heat * fmax(0.0, -zeta);
  if (ar > 0) {
    ks_solver_absorber(S, Y, ar, S->D);
    for (size_t i = 0; i < np; i++) F[i] += S->D[i];
  }
  F[np] = 0.5 * zeta * w;
  *zeta_out = zeta;
  *rate_out = ar;
  return 0;
}

static int rhs(sunrealtype s, N_Vector y, N_Vector yd, void *ud) {
  (void)s;
  ks_solver *S = ud;
  const double *Y = N_VGetArrayPointer(y);
  double *F = N_VGetArrayPointer(yd);
  double zeta = 0, ar = 0;
  int rc = rhs_eval(S, Y, Y[S->np], -1.0, F, &zeta, &ar);
  if (rc) return rc;
  S->arate = ar;
  F[S->np + 1] = Y[S->np];
  S->last_zeta = zeta;
  return 0;
}

int ks_solver_rhs(ks_solver *S, const double *phi, double delta_star, double absorb_rate,
                  const double *wref, double *F) {
  if (!S || !phi || !F) return KS_EINVAL;
  if (!(delta_star > 0) || !isfinite(delta_star)) {
    set_err(S, "rhs: Delta* = %g must be positive and finite", delta_star);
    return KS_EINVAL;
  }
  double zeta = 0, ar = 0;
  S->wref = wref;
  if (S->op) ks_collision_set_weights(S->op, wref);
  int rc = rhs_eval(S, phi, delta_star, absorb_rate, F, &zeta, &ar);
  S->wref = NULL;
  if (S->op) ks_collision_set_weights(S->op, NULL);
  if (rc) {
    set_err(S, "rhs: %s", rc < 0 ? "collision operator failed" : "non-finite zeta");
    return KS_ENUMERIC;
  }
  return KS_OK;
}

static int rootfn(sunrealtype s, N_Vector y, sunrealtype *g, void *ud) {
  (void)s;
  ks_solver *S = ud;
  const double *Y = N_VGetArrayPointer(y);
  g[0] = Y[S->np + 1] - S->t_target;
  g[1] = S->dstar_stop > 0 ? Y[S->np] - S->dstar_stop : 1.0;
  return 0;
}

static int psetup(sunrealtype s, N_Vector y, N_Vector fy, sunbooleantype jok,
                  sunbooleantype *jcur, sunrealtype gamma, void *ud) {
  (void)s;
  (void)y;
  (void)fy;
  (void)jok;
  ks_solver *S = ud;
  S->gamma = gamma;
  *jcur = SUNTRUE;
  return 0;
}

static int psolve(sunrealtype s, N_Vector y, N_Vector fy, N_Vector r, N_Vector z,
                  sunrealtype gamma, sunrealtype delta, int lr, void *ud) {
  (void)s;
  (void)y;
  (void)fy;
  (void)delta;
  (void)lr;
  ks_solver *S = ud;
  const double *R = N_VGetArrayPointer(r);
  double *Z = N_VGetArrayPointer(z);
  /* diagonal solve, then restore the mass and momentum of r (the Newton
     matrix conserves both, so must its approximate inverse, or the GMRES
     corrections leak them; momentum then grows with the scaling as
     sqrt(T0/T) on the cooling branch) */
  /* ... and <c^2>: the scaled system conserves it up to the factor
     1 - gamma zeta of the linearised drift */
  const int d = S->g.dim, k = d + 2;
  double M[5][5] = {{0}}, rhs[5] = {0}, psi[5], beta[5] = {0};
  for (size_t i = 0; i < S->np; i++) {
    double w = 1.0 / (1.0 + gamma * (S->nu[i] + S->arate * S->absorb[i]));
    Z[i] = R[i] * w;
    basis_at(S, i, psi);
    for (int u = 0; u < k; u++)
      rhs[u] += psi[u] * ((u == d + 1 ? R[i] / (1.0 - gamma * S->last_zeta) : R[i]) - Z[i]);
    gram_add(k, M, psi, w);
  }
  gram_finish(k, M);
  solve_small(k, M, rhs, beta);
  for (size_t i = 0; i < S->np; i++) {
    double corr = combo_at(S, i, d + 2, beta);
    Z[i] += corr / (1.0 + gamma * (S->nu[i] + S->arate * S->absorb[i]));
  }
  Z[S->np] = R[S->np];
  Z[S->np + 1] = R[S->np + 1];
  return 0;
}

/* ---- create / free ---- */

void ks_solver_free(ks_solver **pp) {
  if (!pp || !*pp) return;
  ks_solver *S = *pp;
  if (S->cv) CVodeFree(&S->cv);
  if (S->nls) SUNNonlinSolFree(S->nls);
  if (S->ls) SUNLinSolFree(S->ls);
  if (S->y) N_VDestroy(S->y);
  if (S->dky) N_VDestroy(S->dky);
  if (S->atol) N_VDestroy(S->atol);
  if (S->fwd) fftw_destroy_plan(S->fwd);
  if (S->bwd) fftw_destroy_plan(S->bwd);
  fftw_free(S->fr);
  fftw_free(S->fc);
  fftw_free(S->acc);
  free(S->cta);
  free(S->cax);
  free(S->kax);
  free(S->kf);
  free(S->c1);
  free(S->ct);
  free(S->c2);
  free(S->g0);
  free(S->nu);
  free(S->absorb);
  free(S->D);
  free(S->wphi);
  free(S->kd);
  free(S->sig);
  free(S->sig0);
  ks_collision_free(&S->op);
  if (S->ctx) SUNContext_Free(&S->ctx);
  free(S);
  *pp = NULL;
}

static double filter_factor(int j, int n, int order) {
  if (order <= 0) return 1.0;
  int kk = j <= n / 2 ? j : n - j;
  double x = (double)kk / (0.5 * n);
  return exp(-36.0 * pow(x, order));
}

int ks_solver_create(const ks_grid *g, const ks_model *m, const ks_solver_options *o,
                     ks_solver **out) {
  if (!g || !m || !o || !out) return KS_EINVAL;
  *out = NULL;
  if (ks_solver_options_check(g, m, o, NULL, 0) != KS_OK) return KS_EINVAL;
  ks_solver *S = calloc(1, sizeof *S);
  if (!S) return KS_ENOMEM;
  S->g = *g;
  S->m = *m;
  S->o = *o;
  const int n = g->n, d = g->dim;
  S->np = ks_grid_size(g);
  S->cell = ks_grid_cell(g);
  S->nc = S->np / (size_t)n * (size_t)(n / 2 + 1);
  const size_t np = S->np;
  S->c1 = malloc((size_t)n * sizeof(double));
  S->ct = malloc((size_t)n * sizeof(double));
  S->kd = malloc((size_t)n * sizeof(double));
  S->sig = malloc((size_t)n * sizeof(double));
  S->sig0 = malloc((size_t)n * sizeof(double));
  S->c2 = malloc(np * sizeof(double));
  S->g0 = malloc(np * sizeof(double));
  S->nu = malloc(np * sizeof(double));
  S->absorb = malloc(np * sizeof(double));
  S->D = malloc(np * sizeof(double));
  S->wphi = malloc(np * sizeof(double));
  S->fr = fftw_malloc(np * sizeof(double));
  S->fc = fftw_malloc(S->nc * sizeof(fftw_complex));
  S->acc = fftw_malloc(S->nc * sizeof(fftw_complex));
  S->cta = malloc((size_t)d * np * sizeof(double));
  S->cax = malloc((size_t)d * np * sizeof(double));
  S->kax = malloc((size_t)d * S->nc * sizeof(double));
  S->kf = malloc(S->nc * sizeof(double));
  if (!S->c1 || !S->ct || !S->kd || !S->sig || !S->sig0 || !S->c2 || !S->g0 || !S->nu || !S->absorb ||
      !S->D || !S->wphi || !S->fr || !S->fc || !S->acc || !S->cta || !S->cax || !S->kax || !S->kf) {
    ks_solver_free(&S);
    return KS_ENOMEM;
  }
  for (int j = 0; j < n; j++) {
    S->c1[j] = ks_grid_coord(g, j);
    S->ct[j] = j == 0 ? 0.0 : S->c1[j];
    int kk = j < n / 2 ? j : (j == n / 2 ? 0 : j - n);
    S->kd[j] = M_PI / g->L * kk;
    S->sig[j] = filter_factor(j, n, o->filter_order);
    S->sig0[j] = filter_factor(j, n, o->init_filter_order);
  }
  /* drift tables: ct per axis and point, wave number per axis and
     coefficient, filter / n^d per coefficient */
  for (int a = 0; a < d; a++) {
    for (size_t i = 0; i < np; i++) S->cta[(size_t)a * np + i] = ct_at(S, i, a);
    size_t stride = 1; /* axis a varies with stride n^(d-1-a) (row-major) */
    for (int b = d - 1; b > a; b--) stride *= (size_t)n;
    for (size_t i = 0; i < np; i++) S->cax[(size_t)a * np + i] = S->c1[(i / stride) % (size_t)n];
    for (size_t k = 0; k < S->nc; k++) S->kax[(size_t)a * S->nc + k] = S->kd[kindex(S, k, a)];
  }
  for (size_t k = 0; k < S->nc; k++) S->kf[k] = kfilter(S, k);
  double mean_abs = tgamma(0.5 * (d + 1)) / tgamma(0.5 * d); /* <|c|> of pi^{-d/2}e^{-c^2} */
  double kappa = ks_half_sphere_cos_integral(d) * m->ge;
  for (size_t i = 0; i < np; i++) {
    size_t q = i;
    double c2 = 0;
    for (int b = 0; b < d; b++) {
      double c = S->c1[q % (size_t)n];
      q /= (size_t)n;
      c2 += c * c;
    }
    S->c2[i] = c2;
    S->g0[i] = pow(M_PI, -0.5 * d) * exp(-c2);
    S->nu[i] = m->kernel == KS_KERNEL_MAXWELL ? kappa : kappa * sqrt(c2 + mean_abs * mean_abs);
    double r1 = o->absorb_r * g->L;
    double x = (sqrt(c2) - r1) / (sqrt((double)d) * g->L - r1);
    S->absorb[i] = x > 0 ? x * x : 0.0;
  }
  int dims[3] = {n, n, n};
  S->fwd = fftw_plan_dft_r2c(d, dims, S->fr, S->fc, FFTW_MEASURE);
  S->bwd = fftw_plan_dft_c2r(d, dims, S->fc, S->fr, FFTW_MEASURE);
  if (!S->fwd || !S->bwd) {
    ks_solver_free(&S);
    return KS_ENOMEM;
  }
  if (!o->collision_fn) {
    ks_collision_options co = o->collision;
    if (o->threads > 0) co.threads = o->threads;
    int rc = ks_collision_create(g, m, &co, &S->op);
    if (rc != KS_OK) {
      ks_solver_free(&S);
      return rc;
    }
  }
  if (SUNContext_Create(KS_SUN_COMM, &S->ctx) != 0) {
    ks_solver_free(&S);
    return KS_ENOMEM;
  }
#if SUNDIALS_VERSION_MAJOR >= 7
  SUNContext_ClearErrHandlers(S->ctx);
  SUNContext_PushErrHandler(S->ctx, err_handler, S);
#endif
  S->y = N_VNew_Serial((sunindextype)(np + 2), S->ctx);
  S->dky = N_VNew_Serial((sunindextype)(np + 2), S->ctx);
  S->atol = N_VNew_Serial((sunindextype)(np + 2), S->ctx);
  if (!S->y || !S->dky || !S->atol) {
    ks_solver_free(&S);
    return KS_ENOMEM;
  }
  N_VConst(0.0, S->y);
  S->t_target = KS_NOT_A_TIME;
  *out = S;
  return KS_OK;
}

/* ---- initial state ---- */

/* Unit mass, zero momentum, <c^2> = d/2 exactly on the grid: phi + a g0 +
 * b c^2 g0 + sum_i e_i c_i g0 with a, b from a 2x2 solve. */
static int correct_moments(ks_solver *S, double *phi) {
  const size_t np = S->np;
  const int d = S->g.dim;
  ks_grid_moments mp, m0, m1;
  ks_grid_moments_of(&S->g, phi, &mp);
  ks_grid_moments_of(&S->g, S->g0, &m0);
  for (size_t i = 0; i < np; i++) S->wphi[i] = S->c2[i] * S->g0[i];
  ks_grid_moments_of(&S->g, S->wphi, &m1);
  if (!(mp.mass > 0) || !isfinite(mp.m2)) return KS_EINVAL;
  for (size_t i = 0; i < np; i++) phi[i] /= mp.mass;
  ks_grid_moments_of(&S->g, phi, &mp);
  /* [m0.mass m1.mass; m0.m2 m1.m2] (a, b) = (1 - mass, d/2 - m2) */
  double A = m0.mass, B = m1.mass, C = m0.m2, Dd = m1.m2;
  double det = A * Dd - B * C;
  double r1 = 1.0 - mp.mass, r2 = 0.5 * d - mp.m2;
  double a = (r1 * Dd - B * r2) / det, b = (A * r2 - C * r1) / det;
  for (size_t i = 0; i < np; i++) phi[i] += (a + b * S->c2[i]) * S->g0[i];
  /* momentum: the c_i g0 terms (int c_i^2 g0 = m0.mxx) */
  ks_grid_moments_of(&S->g, phi, &mp);
  const int n = S->g.n;
  for (size_t i = 0; i < np; i++) {
    size_t q = i;
    double corr = 0;
    for (int k = d - 1; k >= 0; k--) {
      double c = S->c1[q % (size_t)n];
      q /= (size_t)n;
      corr += -mp.mom[k] / m0.mxx * c;
    }
    phi[i] += corr * S->g0[i];
  }
  return KS_OK;
}

/* N_Vectors CVODE allocates: the Nordsieck array (qmax + 1) and 7 work
 * vectors; the nonlinear solver (Newton: 1, replaced for Adams by the fixed
 * point: 4 + 4 m); BDF: GMRES (maxl + 1 Krylov vectors, 2 of its own, 2 of
 * CVLS) and the projection (3). */
static size_t cvode_vectors(const ks_solver_options *o) {
  const int bdf = o->method == KS_SOLVER_BDF;
  const int qmax = o->max_order > 0 ? o->max_order : (bdf ? 5 : 12);
  size_t nvec = (size_t)qmax + 1 + 7 + 1;
  if (bdf) nvec += (size_t)o->gmres_maxl + 1 + 2 + 2 + (o->project ? 3 : 0);
  else nvec += 4 + 4 * (size_t)o->fp_accel;
  return nvec;
}

/* Error weights 1/(rtol |y_i| + atol_i), with Delta* and t weighted
 * sqrt(n^d) x KS_SOLVER_DSTAR_WEIGHT more: in the WRMS norm a single
 * component may otherwise carry sqrt(n^d) times the tolerance, and the
 * error of Delta* is the error of T, which accumulates over long runs. */
static int ewt_fn(N_Vector y, N_Vector ewt, void *ud) {
  ks_solver *S = ud;
  const double *Y = N_VGetArrayPointer(y), *A = N_VGetArrayPointer(S->atol);
  double *W = N_VGetArrayPointer(ewt);
  const double boost = sqrt((double)S->np) * S->o.dstar_weight;
  for (size_t i = 0; i < S->np + 2; i++) {
    double tol = S->o.rtol * fabs(Y[i]) + A[i];
    if (!(tol > 0)) return -1;
    W[i] = (i < S->np ? 1.0 : boost) / tol;
  }
  return 0;
}

int ks_solver_restart(ks_solver *S, const double *phi, double delta_star, double t) {
  double *Y = N_VGetArrayPointer(S->y);
  if (phi != Y) memcpy(Y, phi, S->np * sizeof(double));
  Y[S->np] = delta_star;
  Y[S->np + 1] = t;
  /* atol: phi components relative to max phi; Delta*, t tiny */
  double pmax = 0;
  for (size_t i = 0; i < S->np; i++) pmax = fmax(pmax, fabs(Y[i]));
  double *A = N_VGetArrayPointer(S->atol);
  for (size_t i = 0; i < S->np; i++) A[i] = S->o.atol * pmax;
  A[S->np] = 1e-14 * delta_star;
  A[S->np + 1] = 1e-14;
  int flag;
  if (!S->cv_ready) {
    /* SUNDIALS 6.4 does not check every N_VClone inside CVodeInit and the
       linear/nonlinear solver constructors (a failed clone is dereferenced:
       SIGSEGV).  Probe that their vectors fit before creating them, so that
       exhausted memory is KS_ENOMEM here (docs/reliability.md). */
    void *probe = malloc(cvode_vectors(&S->o) * (S->np + 2) * sizeof(double));
    if (!probe) {
      set_err(S, "out of memory for CVODE's %zu vectors of %zu values", cvode_vectors(&S->o), S->np + 2);
      return KS_ENOMEM;
    }
    free(probe);
    S->cv = CVodeCreate(S->o.method == KS_SOLVER_BDF ? CV_BDF : CV_ADAMS, S->ctx);
    if (!S->cv) return KS_ENOMEM;
#if SUNDIALS_VERSION_MAJOR < 7
    CVodeSetErrHandlerFn(S->cv, err_handler, S);
#endif
    flag = CVodeInit(S->cv, rhs, S->s_cur, S->y);
    if (flag == CV_SUCCESS) flag = CVodeSetUserData(S->cv, S);
    if (flag == CV_SUCCESS) flag = CVodeWFtolerances(S->cv, ewt_fn);
    if (flag == CV_SUCCESS) flag = CVodeSetMaxNumSteps(S->cv, S->o.max_steps);
    if (flag == CV_SUCCESS && S->o.max_order > 0) flag = CVodeSetMaxOrd(S->cv, S->o.max_order);
    if (flag == CV_SUCCESS && S->o.method == KS_SOLVER_BDF) flag = CVodeSetStabLimDet(S->cv, SUNTRUE);
    if (flag == CV_SUCCESS) flag = CVodeRootInit(S->cv, 2, rootfn);
    if (flag == CV_SUCCESS) {
      int dir[2] = {1, 0};
      flag = CVodeSetRootDirection(S->cv, dir);
    }
    if (flag == CV_SUCCESS) flag = CVodeSetNoInactiveRootWarn(S->cv);
    if (flag == CV_SUCCESS) flag = CVodeSetMaxHnilWarns(S->cv, -1);
    if (flag == CV_SUCCESS) {
      if (S->o.method == KS_SOLVER_BDF) {
        S->ls = SUNLinSol_SPGMR(S->y, SUN_PREC_LEFT, S->o.gmres_maxl, S->ctx);
        if (!S->ls) return KS_ENOMEM;
        flag = CVodeSetLinearSolver(S->cv, S->ls, NULL);
        if (flag == CV_SUCCESS) flag = CVodeSetPreconditioner(S->cv, psetup, psolve);
        if (flag == CV_SUCCESS && S->o.project) flag = CVodeSetProjFn(S->cv, project);
      } else {
        S->nls = SUNNonlinSol_FixedPoint(S->y, S->o.fp_accel, S->ctx);
        if (!S->nls) return KS_ENOMEM;
        flag = CVodeSetNonlinearSolver(S->cv, S->nls);
      }
    }
    if (flag != CV_SUCCESS) {
      set_err(S, "CVODE setup failed (flag %d): %s", flag, S->err);
      return KS_EINVAL;
    }
    S->cv_ready = 1;
  } else {
    flag = CVodeReInit(S->cv, S->s_cur, S->y);
    if (flag == CV_SUCCESS) flag = CVodeWFtolerances(S->cv, ewt_fn);
    if (flag != CV_SUCCESS) {
      set_err(S, "CVodeReInit failed (flag %d)", flag);
      return KS_EINVAL;
    }
  }
  return KS_OK;
}

static int sym_setup(ks_solver *S, const double *phi);

static int state_set(ks_solver *S, const double *phi, double T0) {
  if (!S || !phi || !(T0 > 0) || !isfinite(T0)) return KS_EINVAL;
  double *Y = N_VGetArrayPointer(S->y);
  memcpy(Y, phi, S->np * sizeof(double));
  for (size_t i = 0; i < S->np; i++)
    if (!isfinite(Y[i])) return KS_EINVAL;
  int rc = correct_moments(S, Y);
  if (rc) return rc;
  S->s_cur = 0;
  S->ncoll = 0;
  S->roots = 0;
  S->err[0] = 0;
  return ks_solver_restart(S, Y, ks_delta_star_from_T(T0), 0.0);
}

int ks_solver_set_state(ks_solver *S, const double *phi, double T0) {
  int rc = state_set(S, phi, T0);
  if (!rc && S->op) rc = sym_setup(S, ks_solver_phi(S));
  return rc;
}

/* The filtered square keeps a grid a2 far from its exact value (-0.363 against
 * -0.3 at N = 64).  Add mu M0 + beta c^2 M0 + gamma c^4 M0 (M0 = pi^{-d/2}
 * e^{-c^2}) so that mass, <c^2> = d/2 and a2 = ks_init_a2 hold exactly on the
 * grid; the change is smooth and of the size of the filter's error. */
static int fix_moments(const ks_solver *S, double *phi, double a2) {
  const ks_grid *g = &S->g;
  const int d = g->dim, n = g->n;
  const size_t np = S->np;
  double *b = malloc(3 * np * sizeof(double));
  if (!b) return KS_ENOMEM;
  for (size_t i = 0; i < np; i++) {
    size_t r = i;
    double c2 = 0;
    for (int k = 0; k < d; k++) {
      double c = ks_grid_coord(g, (int)(r % n));
      c2 += c * c;
      r /= n;
    }
    double m0 = pow(M_PI, -0.5 * d) * exp(-c2);
    b[i] = m0;
    b[np + i] = c2 * m0;
    b[2 * np + i] = c2 * c2 * m0;
  }
  ks_grid_moments mf, mb[3];
  ks_grid_moments_of(g, phi, &mf);
  for (int j = 0; j < 3; j++) ks_grid_moments_of(g, b + j * np, &mb[j]);
  /* rows: mass, m2, m4; unknowns: coefficients of the three basis functions */
  double A[3][3], rhs[3] = {1.0 - mf.mass, 0.5 * d - mf.m2, 0.25 * d * (d + 2) * (1.0 + a2) - mf.m4};
  for (int j = 0; j < 3; j++) {
    A[0][j] = mb[j].mass;
    A[1][j] = mb[j].m2;
    A[2][j] = mb[j].m4;
  }
  double det = A[0][0] * (A[1][1] * A[2][2] - A[1][2] * A[2][1]) - A[0][1] * (A[1][0] * A[2][2] - A[1][2] * A[2][0]) +
               A[0][2] * (A[1][0] * A[2][1] - A[1][1] * A[2][0]);
  int rc = fabs(det) > 0 ? KS_OK : KS_ENUMERIC;
  for (int j = 0; !rc && j < 3; j++) {
    double M[3][3];
    memcpy(M, A, sizeof M);
    for (int r = 0; r < 3; r++) M[r][j] = rhs[r];
    double x = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) - M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) / det;
    for (size_t i = 0; i < np; i++) phi[i] += x * b[j * np + i];
  }
  free(b);
  return rc;
}

/* Collision symmetry from the corrected initial state, measured to 1e-12
 * (ks_symmetry_resolve): auto -> its group (operator rebuilt reduced); a
 * requested group it lacks is refused with the measured asymmetry. */
static int sym_setup(ks_solver *S, const double *phi) {
  const int want = S->o.collision.symmetry;
  int grp;
  double asym = 0;
  if (ks_symmetry_resolve(&S->g, NULL, phi, want, &grp, &asym) != KS_OK) {
    set_err(S, "symmetry = %s: the initial state lacks it (asymmetry %.3g; its group: %s)",
            ks_symmetry_name(want), asym, ks_symmetry_name(grp));
    return KS_EINVAL;
  }
  if (want != KS_SYM_AUTO || grp == KS_SYM_NONE) return KS_OK;
  ks_collision_options co = S->o.collision;
  if (S->o.threads > 0) co.threads = S->o.threads;
  co.symmetry = grp;
  /* the full operator goes first, so that the two never coexist (peak memory:
     ks_solver_memory_estimate) */
  ks_collision_free(&S->op);
  int rc = ks_collision_create(&S->g, &S->m, &co, &S->op);
  if (rc) set_err(S, "symmetry = auto: the reduced operator could not be created (%s)", ks_strerror(rc));
  return rc;
}

int ks_solver_init(ks_solver *S, const ks_init *init, double T0) {
  if (!S || !init) return KS_EINVAL;
  if (init->kind == KS_INIT_FILE) {
    set_err(S, "init = file: the data are read by the caller and passed to ks_solver_init_data");
    return KS_EINVAL;
  }
  double *phi = malloc(S->np * sizeof(double));
  if (!phi) return KS_ENOMEM;
  int rc = ks_grid_fill_init(&S->g, init, phi);
  if (rc) set_err(S, "init: cannot fill the initial state (%s)", ks_strerror(rc));
  if (!rc && init->kind == KS_INIT_SQUARE && S->o.init_filter_order > 0) filter_data(S, phi);
  if (!rc && (init->kind == KS_INIT_SQUARE || init->kind == KS_INIT_SONINE))
    rc = fix_moments(S, phi, ks_init_a2(init, S->g.dim));
  if (!rc) {
    rc = state_set(S, phi, T0);
    if (rc) set_err(S, "init: invalid initial state (%s)", ks_strerror(rc));
  }
  if (!rc && S->op) rc = sym_setup(S, ks_solver_phi(S));
  free(phi);
  return rc;
}

int ks_solver_init_data(ks_solver *S, const double *data, double T0) {
  if (!S || !data) return KS_EINVAL;
  double *phi = malloc(S->np * sizeof(double));
  if (!phi) return KS_ENOMEM;
  memcpy(phi, data, S->np * sizeof(double));
  if (S->o.init_filter_order > 0) filter_data(S, phi);
  int rc = state_set(S, phi, T0);
  if (rc) set_err(S, "init: invalid initial state (%s)", ks_strerror(rc));
  if (!rc && S->op) rc = sym_setup(S, ks_solver_phi(S));
  free(phi);
  return rc;
}

/* ---- diagnostics ---- */

int ks_solver_get_state(ks_solver *S, ks_solver_state *st) {
  const double *Y = N_VGetArrayPointer(S->y);
  const size_t np = S->np;
  const int d = S->g.dim;
  ks_grid_moments mo;
  ks_grid_moments_of(&S->g, Y, &mo);
  memset(st, 0, sizeof *st);
  st->s = S->s_cur;
  st->delta_star = Y[np];
  st->t = Y[np + 1];
  st->T = ks_T_from_delta_star(Y[np]);
  double m2 = mo.m2 / mo.mass, m4 = mo.m4 / mo.mass, m6 = mo.m6 / mo.mass;
  st->a2 = ks_a2_from_raw(d, m2, m4);
  st->a3 = ks_a3_from_raw(d, m2, m4, m6);
  st->mass_err = mo.mass - 1.0;
  st->mom_err = sqrt(mo.mom[0] * mo.mom[0] + mo.mom[1] * mo.mom[1] + mo.mom[2] * mo.mom[2]);
  st->m2_err = mo.m2 - 0.5 * d;
  double pmin = Y[0], pmax = Y[0], neg = 0, tail = 0;
  const double edge = KS_SOLVER_TAIL_LAYER * S->g.L;
  const int n = S->g.n;
  for (size_t i = 0; i < np; i++) {
    pmin = fmin(pmin, Y[i]);
    pmax = fmax(pmax, Y[i]);
    if (Y[i] < 0) neg -= Y[i];
    size_t q = i;
    double cm = 0;
    for (int b = 0; b < d; b++, q /= (size_t)n) cm = fmax(cm, fabs(S->c1[q % (size_t)n]));
    if (cm > edge) tail += fabs(Y[i]);
  }
  st->tail_mass = tail * S->cell;
  st->min_phi = pmax > 0 ? pmin / pmax : pmin;
  st->neg_mass = neg * S->cell;
  /* exact zeta at the current state */
  double dstar = S->o.hcs ? 0.0 : Y[np];
  if (ks_solver_collision_eval(S, Y, dstar, S->D) != KS_OK) return KS_ENUMERIC;
  double z = 0;
  for (size_t i = 0; i < np; i++) z += S->c2[i] * S->D[i];
  st->zeta = -(2.0 / d) * S->cell * z;
  st->zeta_star = st->zeta / S->m.ge;
  return KS_OK;
}

void ks_solver_get_stats(const ks_solver *S, ks_solver_stats *st) {
  memset(st, 0, sizeof *st);
  st->collision_evals = S->ncoll;
  st->roots = S->roots;
  if (!S->cv_ready) return;
  sunrealtype h = 0;
  CVodeGetNumSteps(S->cv, &st->steps);
  CVodeGetNumRhsEvals(S->cv, &st->rhs_evals);
  CVodeGetNumNonlinSolvIters(S->cv, &st->nonlin_iters);
  CVodeGetNumNonlinSolvConvFails(S->cv, &st->nonlin_fails);
  CVodeGetNumErrTestFails(S->cv, &st->err_fails);
  CVodeGetLastStep(S->cv, &h);
  CVodeGetLastOrder(S->cv, &st->last_order);
  st->last_step = h;
  if (S->o.method == KS_SOLVER_BDF) {
    long nfl = 0;
    CVodeGetNumLinIters(S->cv, &st->lin_iters);
    CVodeGetNumPrecSolves(S->cv, &st->prec_solves);
    CVodeGetNumLinRhsEvals(S->cv, &nfl);
    st->rhs_evals += nfl;
  }
}

/* ---- advancing ---- */

static int cv_fail(ks_solver *S, int flag, double s) {
  char buf[512];
#if SUNDIALS_VERSION_MAJOR >= 7
  const char *nm = CVodeGetReturnFlagName(flag);
#else
  char *nm = CVodeGetReturnFlagName(flag); /* malloc'd in SUNDIALS 6 */
#endif
  snprintf(buf, sizeof buf, "CVODE failed at s = %.6g (flag %d, %s)%s%.300s", s, flag,
           nm ? nm : "?", S->err[0] ? ": " : "", S->err);
#if SUNDIALS_VERSION_MAJOR < 7
  free(nm);
#endif
  memcpy(S->err, buf, sizeof S->err);
  S->err[sizeof S->err - 1] = 0;
  return (flag == CV_CONV_FAILURE || flag == CV_ERR_FAILURE || flag == CV_TOO_MUCH_WORK)
             ? KS_ECONV
             : KS_ENUMERIC;
}

/* Exact |zeta| at the current state is below tol? */
static int steady_now(ks_solver *S) {
  if (!(S->o.steady_tol > 0)) return 0;
  double *Y = N_VGetArrayPointer(S->y);
  if (CVodeGetDky(S->cv, S->s_cur, 1, S->dky) != CV_SUCCESS) return 0;
  double z = 2.0 * N_VGetArrayPointer(S->dky)[S->np] / Y[S->np];
  if (!(fabs(z) < 10 * S->o.steady_tol)) return 0;
  double dstar = S->o.hcs ? 0.0 : Y[S->np];
  if (ks_solver_collision_eval(S, Y, dstar, S->D) != KS_OK) return 0;
  double m2 = 0;
  for (size_t i = 0; i < S->np; i++) m2 += S->c2[i] * S->D[i];
  double zeta = -(2.0 / S->g.dim) * S->cell * m2;
  return fabs(zeta) < S->o.steady_tol;
}

static int advance(ks_solver *S, int by_t, double target, ks_solver_stop *why) {
  double *Y = N_VGetArrayPointer(S->y);
  *why = KS_SOLVER_REACHED;
  if (!S->cv_ready) {
    set_err(S, "no initial state");
    return KS_EINVAL;
  }
  if (by_t ? !(target >= Y[S->np + 1]) : !(target >= S->s_cur)) {
    set_err(S, "requested %s = %g is in the past", by_t ? "t" : "s", target);
    return KS_EINVAL;
  }
  if (by_t ? target == Y[S->np + 1] : target == S->s_cur) return KS_OK;
  if (S->s_cur >= S->o.s_max) {
    *why = KS_SOLVER_SMAX;
    return KS_OK;
  }
  /* CVODE stops only at s_max; an output s inside a step is interpolated
     (CVodeGetDky), so output rows do not shorten the steps */
  double stop = S->o.s_max;
  int interp = !by_t && target < S->o.s_max;
  if (interp && S->dstar_stop > 0) { /* a T stop may lie past target inside a step: step to target */
    interp = 0;
    stop = target;
  }
  S->t_target = by_t ? target : KS_NOT_A_TIME;
  CVodeSetStopTime(S->cv, stop);
  long nstep = 0;
  sunrealtype tn = S->s_cur;
  if (interp && CVodeGetCurrentTime(S->cv, &tn) == CV_SUCCESS && tn >= target) {
    /* the last step already covers the target */
    if (CVodeGetDky(S->cv, target, 0, S->y) != CV_SUCCESS) {
      set_err(S, "interpolation to s = %.6g failed", target);
      return KS_ENUMERIC;
    }
    S->s_cur = target;
    S->t_target = KS_NOT_A_TIME;
    /* steps longer than the row spacing (alpha = 0.99 at the steady state)
       must still see the steady test */
    if (steady_now(S)) *why = KS_SOLVER_STEADY;
    return KS_OK;
  }
  for (;;) {
    sunrealtype sr = S->s_cur;
    S->err[0] = 0;
    int flag = CVode(S->cv, stop, S->y, &sr, CV_ONE_STEP);
    if (flag < 0) {
      /* keep the last successful state */
      CVodeGetCurrentTime(S->cv, &sr);
      CVodeGetDky(S->cv, sr, 0, S->y);
      S->s_cur = sr;
      S->t_target = KS_NOT_A_TIME;
      return cv_fail(S, flag, sr);
    }
    S->s_cur = sr;
    if (interp && sr >= target) {
      if (CVodeGetDky(S->cv, target, 0, S->y) != CV_SUCCESS) {
        set_err(S, "interpolation to s = %.6g failed", target);
        return KS_ENUMERIC;
      }
      S->s_cur = target;
      if (steady_now(S)) *why = KS_SOLVER_STEADY;
      break;
    }
    if (flag == CV_ROOT_RETURN) {
      int info[2] = {0, 0};
      CVodeGetRootInfo(S->cv, info);
      S->roots++;
      if (info[1]) { /* T reached T_stop */
        Y[S->np] = S->dstar_stop;
        *why = KS_SOLVER_TSTOP;
        break;
      }
      if (!info[0]) continue;
      Y[S->np + 1] = target; /* exact output time */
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
      set_err(S, "more than %ld steps in one output interval (at s = %.6g)", S->o.max_steps,
              sr);
      S->t_target = KS_NOT_A_TIME;
      return KS_ECONV;
    }
  }
  S->t_target = KS_NOT_A_TIME;
  for (size_t i = 0; i < S->np + 2; i++)
    if (!isfinite(Y[i])) {
      set_err(S, "non-finite state at s = %.6g", S->s_cur);
      return KS_ENUMERIC;
    }
  return KS_OK;
}

int ks_solver_set_stop_T(ks_solver *S, double T_stop) {
  if (!S) return KS_EINVAL;
  if (!(T_stop >= 0.0) || !isfinite(T_stop)) {
    set_err(S, "T_stop = %g: must be 0 (off) or a finite T > 0", T_stop);
    return KS_EINVAL;
  }
  S->dstar_stop = T_stop > 0 ? ks_delta_star_from_T(T_stop) : 0.0;
  return KS_OK;
}

int ks_solver_advance_s(ks_solver *S, double s_out, ks_solver_stop *why) {
  return advance(S, 0, s_out, why);
}
int ks_solver_advance_t(ks_solver *S, double t_out, ks_solver_stop *why) {
  return advance(S, 1, t_out, why);
}

/* ---- fits and files ---- */

int ks_solver_fit_decay(const double *x, const double *y, int n, double ylo, double yhi,
                        double *lambda, double *err, int *used) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  int k = 0;
  for (int i = 0; i < n; i++) {
    double a = fabs(y[i]);
    if (!(a >= ylo && a <= yhi) || !isfinite(x[i])) continue;
    double ly = log(a);
    sx += x[i];
    sy += ly;
    sxx += x[i] * x[i];
    sxy += x[i] * ly;
    syy += ly * ly;
    k++;
  }
  if (used) *used = k;
  if (k < 3) return KS_EINVAL;
  double mx = sx / k, my = sy / k;
  double vxx = sxx / k - mx * mx, vxy = sxy / k - mx * my, vyy = syy / k - my * my;
  if (!(vxx > 0)) return KS_EINVAL;
  double slope = vxy / vxx;
  double res = fmax(vyy - slope * vxy, 0.0) * k / (k - 2);
  *lambda = -slope;
  if (err) *err = sqrt(res / (vxx * k));
  return KS_OK;
}

int ks_solver_radial(const ks_solver *S, int nbins, double *r, double *f, long *count) {
  if (!S || nbins < 1 || !r || !f) return KS_EINVAL;
  double *sum = calloc((size_t)nbins, sizeof(double));
  long *cnt = calloc((size_t)nbins, sizeof(long));
  if (!sum || !cnt) {
    free(sum);
    free(cnt);
    return KS_ENOMEM;
  }
  const double *Y = N_VGetArrayPointer(S->y);
  double rmax = S->g.L, dr = rmax / nbins;
  for (size_t i = 0; i < S->np; i++) {
    double rr = sqrt(S->c2[i]);
    int b = (int)(rr / dr);
    if (b < nbins) {
      sum[b] += Y[i];
      cnt[b]++;
    }
  }
  for (int b = 0; b < nbins; b++) {
    r[b] = (b + 0.5) * dr;
    f[b] = cnt[b] ? sum[b] / cnt[b] : 0.0;
    if (count) count[b] = cnt[b];
  }
  free(sum);
  free(cnt);
  return KS_OK;
}

double ks_solver_default_L(int dim, int n) {
  return dim == 2 ? 2.0 + 0.7 * sqrt((double)n) : ks_grid_default_L(dim, n);
}

/* ---- memory estimate ---- */

int ks_solver_memory_estimate(const ks_grid *g, const ks_model *m, const ks_solver_options *o,
                              size_t *bytes) {
  if (!bytes) return KS_EINVAL;
  *bytes = 0;
  if (!g || !m || !o || ks_solver_options_check(g, m, o, NULL, 0) != KS_OK) return KS_EINVAL;
  const int n = g->n, d = g->dim;
  const size_t np = ks_grid_size(g), nc = np / (size_t)n * (size_t)(n / 2 + 1);
  const size_t r8 = sizeof(double), cz = 2 * sizeof(double);
  /* the handle's grid arrays (ks_solver_create) */
  size_t b = (7 + (size_t)d) * np * r8 + 2 * nc * cz + ((size_t)d + 1) * nc * r8 + 5 * (size_t)n * r8;
  /* N_Vectors of np + 2: y, dky, atol and CVODE's (cvode_vectors) */
  b += (3 + cvode_vectors(o)) * (np + 2) * r8;
  /* ks_solver_init: the initial data (np) and the square's moment basis (3 np) */
  b += 4 * np * r8;
  /* FFTW plan buffers (allowance, 2 transforms of nc complex values) */
  b += 2 * nc * cz;
  if (!o->collision_fn) {
    /* auto symmetry: the full operator is replaced by the reduced one (never
       both at once, sym_setup), so the peak is the larger of the two */
    ks_collision_options co = o->collision;
    if (o->threads > 0) co.threads = o->threads;
    const int want = co.symmetry;
    const int cand[3] = {want, KS_SYM_REFLECT, KS_SYM_FULL};
    size_t top = 0;
    for (int k = 0; k < (want == KS_SYM_AUTO ? 3 : 1); k++) {
      size_t ob = 0;
      co.symmetry = cand[k];
      int rc = ks_collision_memory_estimate(g, m, &co, &ob);
      if (rc) return rc;
      if (ob > top) top = ob;
    }
    b += top;
  }
  *bytes = b;
  return KS_OK;
}
