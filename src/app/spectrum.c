/* spectrum.c — the relaxation spectrum of the steady state of (3.5) with
 * Delta* coupled as in (3.19) (ks_spectrum.h).
 *
 * Operator.  y = (phi, Delta*), F(y) = ks_solver_rhs (the integrator's own
 * right-hand side: collision term with the conservative fix, skew drift,
 * moment-free absorber at its frozen steady rate).  A v = dF/dy v by the
 * centred difference [F(y_st + h v) - F(y_st - h v)] / (2 h), h = eps
 * |y_st|_inf / |v|_inf.  Why a difference and not an analytic Q(phi, v) +
 * Q(v, phi): J is bilinear in phi, so the centred difference is exact for it
 * (polarisation); only the cubic zeta * drift term and the |phi|-weighted
 * conservative fixes leave an O(eps^2) error, and dJ/dDelta* needs a
 * difference anyway.  The error is measured on every run (fd_check: eps
 * against eps/10).
 *
 * Eigen-solver: ARPACK-ng dnaupd/dneupd (implicitly restarted Arnoldi,
 * which = "LM") on the map M = P exp(tau A) P, P the average over the
 * symmetry group of the sector (identity without symmetry).  exp(tau A) v
 * by CVODE BDF + GMRES on dv/ds = A v with the exact Jacobian product A w.
 * Eigenvalues lambda = ln(mu)/tau; the residual ||A v - lambda v||/||v||
 * is computed with a fresh A v.
 *
 * Conserved modes: mass, momentum and <c^2> are conserved exactly by the
 * discrete system, so <psi, v_phi> (psi = 1, c_i, c^2) is an invariant:
 * d/ds <psi, v> = 0 = lambda <psi, v>.  Every eigenvector with lambda != 0
 * is therefore orthogonal to the invariants (to its residual), and a mode is
 * "conserved" when its overlap with them is > 1e-6 and |lambda| is below
 * 1e-6 + its residual.
 *
 * The scan against alpha (ks_spectrum_scan: one steady state and spectrum
 * per alpha, spectrum_alpha.tsv) and its figure (ks_spectrum_alpha_figure,
 * gnuplot through ks_plot_png) serve `kinsolve spectrum --alphas` and
 * `kinsolve figures`. */
#include "kinsolve/ks_spectrum.h"

#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_sonine.h"

#include <arpack/arpack.h>
#include <complex.h>
#include <cvode/cvode.h>
#include <cvode/cvode_ls.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sundials/sundials_config.h>
#include <sunlinsol/sunlinsol_spgmr.h>

#if SUNDIALS_VERSION_MAJOR >= 7
#define SP_SUN_COMM SUN_COMM_NULL
#else
#define SP_SUN_COMM NULL
#endif

const char *ks_mode_kind_name(int kind) {
  switch (kind) {
  case KS_MODE_CONSERVED: return "conserved";
  case KS_MODE_HYDRODYNAMIC: return "hydrodynamic";
  case KS_MODE_KINETIC: return "kinetic";
  default: return "unknown";
  }
}

void ks_spectrum_options_default(ks_spectrum_options *o) {
  memset(o, 0, sizeof *o);
  o->nev = 6;
  o->tau = 2.0;
  o->tol = 1e-12;
  o->maxiter = 300;
  o->rtol = 1e-10;
  o->fd_eps = 1e-5;
  o->symmetry = KS_SYM_NONE;
  o->absorb_rate = -1.0;
}

int ks_spectrum_options_check(const ks_spectrum_options *o, char *msg, size_t msglen) {
#define BAD(...)                                                                                   \
  do {                                                                                             \
    if (msg) snprintf(msg, msglen, __VA_ARGS__);                                                   \
    return KS_EINVAL;                                                                              \
  } while (0)
  if (!o) BAD("spectrum options: NULL");
  if (o->nev < 1 || o->nev > 200) BAD("spectrum.nev = %d: must be 1..200", o->nev);
  if (o->ncv != 0 && (o->ncv < 3 || o->ncv > 1000)) BAD("spectrum.ncv = %d: must be 0 or 3..1000", o->ncv);
  if (!(o->tau >= 0.01 && o->tau <= 100)) BAD("spectrum.tau = %g: must be 0.01..100", o->tau);
  if (!(o->tol >= 0 && o->tol <= 1e-2)) BAD("spectrum.tol = %g: must be 0..1e-2", o->tol);
  if (o->maxiter < 1 || o->maxiter > 100000) BAD("spectrum.maxiter = %d: must be 1..100000", o->maxiter);
  if (!(o->rtol >= 1e-14 && o->rtol <= 1e-4)) BAD("spectrum.rtol = %g: must be 1e-14..1e-4", o->rtol);
  if (!(o->fd_eps >= 1e-9 && o->fd_eps <= 1e-2)) BAD("spectrum.fd_eps = %g: must be 1e-9..1e-2", o->fd_eps);
  if (o->symmetry != KS_SYM_NONE && o->symmetry != KS_SYM_REFLECT && o->symmetry != KS_SYM_FULL)
    BAD("spectrum.symmetry = %d: must be none, reflect or full", o->symmetry);
#undef BAD
  return KS_OK;
}

typedef struct {
  ks_solver *S;
  const ks_grid *g;
  size_t np, nvec;
  int elastic;
  double *yst, *yp, *ym, *Fp, *Fm, *work, *work2;
  double ynorm, rate, eps;
  double atol_rel; /* CVODE atol / max|v| */
  int ne; /* group elements of the sector */
  size_t *map; /* ne x np: index of g_e c */
  long rhs_evals;
  int fail;
  char err[KS_MSG_MAX];
} sp_ctx;

static double max_abs(const double *v, size_t n) {
  double m = 0;
  for (size_t i = 0; i < n; i++) m = fmax(m, fabs(v[i]));
  return m;
}

/* out = A v (nvec entries). */
static int apply_A(sp_ctx *C, const double *v, double *out, double eps) {
  const size_t np = C->np, nv = C->nvec;
  double vn = max_abs(v, nv);
  if (!(vn > 0)) {
    memset(out, 0, nv * sizeof(double));
    return 0;
  }
  if (!isfinite(vn)) return 1;
  double h = eps * C->ynorm / vn;
  for (size_t i = 0; i < nv; i++) {
    C->yp[i] = C->yst[i] + h * v[i];
    C->ym[i] = C->yst[i] - h * v[i];
  }
  if (C->elastic) C->yp[np] = C->ym[np] = C->yst[np];
  int rc = ks_solver_rhs(C->S, C->yp, C->yp[np], C->rate, C->yst, C->Fp);
  if (!rc) rc = ks_solver_rhs(C->S, C->ym, C->ym[np], C->rate, C->yst, C->Fm);
  C->rhs_evals += 2;
  if (rc) {
    snprintf(C->err, sizeof C->err, "right-hand side: %s", ks_solver_error(C->S));
    C->fail = 1;
    return -1;
  }
  for (size_t i = 0; i < nv; i++) out[i] = (C->Fp[i] - C->Fm[i]) / (2 * h);
  return 0;
}

/* v <- P v: the average over the sector's group (Delta* is invariant). */
static void project(sp_ctx *C, double *v) {
  if (C->ne <= 1) return;
  for (size_t i = 0; i < C->np; i++) {
    double s = 0;
    for (int e = 0; e < C->ne; e++) s += v[C->map[(size_t)e * C->np + i]];
    C->work[i] = s / C->ne;
  }
  memcpy(v, C->work, C->np * sizeof(double));
}

static int build_map(sp_ctx *C, int sym) {
  int perm[48][3], sign[48][3];
  const int d = C->g->dim;
  C->ne = sym == KS_SYM_NONE ? 1 : ks_symmetry_elements(d, sym, perm, sign);
  if (C->ne <= 1) return KS_OK;
  C->map = malloc(sizeof(size_t) * (size_t)C->ne * C->np);
  if (!C->map) return KS_ENOMEM;
  for (int e = 0; e < C->ne; e++)
    for (size_t i = 0; i < C->np; i++) C->map[(size_t)e * C->np + i] = ks_grid_symmetry_image(C->g, perm[e], sign[e], i);
  return KS_OK;
}

/* ---- CVODE on dv/ds = A v ---- */

/* P A on the sector (P = identity without symmetry): A maps the sector
 * into itself up to a small leak from the Delta* derivative of the operator
 * (measured: ~4e-5 of |A v|, also with the full operator), which P removes. */
static int apply_PA(sp_ctx *C, const double *v, double *out) {
  int rc = apply_A(C, v, out, C->eps);
  if (!rc) project(C, out);
  return rc;
}

static int lin_rhs(sunrealtype s, N_Vector y, N_Vector yd, void *ud) {
  (void)s;
  sp_ctx *C = ud;
  return apply_PA(C, N_VGetArrayPointer(y), N_VGetArrayPointer(yd));
}

static int lin_jtimes(N_Vector v, N_Vector Jv, sunrealtype s, N_Vector y, N_Vector fy, void *ud,
                      N_Vector tmp) {
  (void)s;
  (void)y;
  (void)fy;
  (void)tmp;
  sp_ctx *C = ud;
  return apply_PA(C, N_VGetArrayPointer(v), N_VGetArrayPointer(Jv));
}

typedef struct {
  SUNContext ctx;
  void *cv;
  N_Vector y;
  SUNLinearSolver ls;
} sp_cvode;

static void cv_free(sp_cvode *V) {
  if (V->cv) CVodeFree(&V->cv);
  if (V->ls) SUNLinSolFree(V->ls);
  if (V->y) N_VDestroy(V->y);
  if (V->ctx) SUNContext_Free(&V->ctx);
  memset(V, 0, sizeof *V);
}

static int cv_setup(sp_cvode *V, sp_ctx *C, double rtol) {
  memset(V, 0, sizeof *V);
  if (SUNContext_Create(SP_SUN_COMM, &V->ctx) != 0) return KS_ENOMEM;
  V->y = N_VNew_Serial((sunindextype)C->nvec, V->ctx);
  if (!V->y) return KS_ENOMEM;
  N_VConst(0.0, V->y);
  V->cv = CVodeCreate(CV_BDF, V->ctx);
  if (!V->cv) return KS_ENOMEM;
  int f = CVodeInit(V->cv, lin_rhs, 0.0, V->y);
  if (!f) f = CVodeSetUserData(V->cv, C);
  if (!f) f = CVodeSStolerances(V->cv, rtol, rtol);
  if (!f) f = CVodeSetMaxNumSteps(V->cv, 200000);
  V->ls = SUNLinSol_SPGMR(V->y, SUN_PREC_NONE, 40, V->ctx);
  if (!V->ls) return KS_ENOMEM;
  if (!f) f = CVodeSetLinearSolver(V->cv, V->ls, NULL);
  if (!f) f = CVodeSetJacTimes(V->cv, NULL, lin_jtimes);
  return f ? KS_ECONV : KS_OK;
}

/* out = P exp(tau A) in. */
static int expmap(sp_cvode *V, sp_ctx *C, double tau, double rtol, const double *in, double *out) {
  double *Y = N_VGetArrayPointer(V->y);
  memcpy(Y, in, C->nvec * sizeof(double));
  project(C, Y);
  double vn = max_abs(Y, C->nvec);
  if (!(vn > 0)) {
    memset(out, 0, C->nvec * sizeof(double));
    return KS_OK;
  }
  int f = CVodeReInit(V->cv, 0.0, V->y);
  if (!f) f = CVodeSStolerances(V->cv, rtol, C->atol_rel * vn);
  if (!f) f = CVodeSetStopTime(V->cv, tau);
  sunrealtype t = 0;
  if (!f) f = CVode(V->cv, tau, V->y, &t, CV_NORMAL);
  if (f < 0 || C->fail) {
    if (!C->fail) snprintf(C->err, sizeof C->err, "CVODE on the linearised flow failed (flag %d) at s = %g", f, (double)t);
    return KS_ECONV;
  }
  memcpy(out, Y, C->nvec * sizeof(double));
  project(C, out);
  return KS_OK;
}

/* ---- result ---- */

void ks_spectrum_result_free(ks_spectrum_result *r) {
  if (!r) return;
  free(r->modes);
  free(r->vre);
  free(r->vim);
  memset(r, 0, sizeof *r);
}

static double norm2(const double *v, size_t n) {
  double s = 0;
  for (size_t i = 0; i < n; i++) s += v[i] * v[i];
  return sqrt(s);
}

/* max over psi in (1, c_i, c^2) of |<psi, v>| / (||psi|| ||v||), phi part. */
static double invariant_overlap(const ks_grid *g, const double *v, size_t np) {
  const int d = g->dim, n = g->n;
  double s[5] = {0}, q[5] = {0}, vv = 0;
  for (size_t i = 0; i < np; i++) {
    double psi[5], c2 = 0;
    size_t r = i;
    psi[0] = 1;
    for (int b = d - 1; b >= 0; b--, r /= (size_t)n) {
      double c = ks_grid_coord(g, (int)(r % (size_t)n));
      psi[1 + b] = c;
      c2 += c * c;
    }
    psi[d + 1] = c2;
    for (int k = 0; k < d + 2; k++) {
      s[k] += psi[k] * v[i];
      q[k] += psi[k] * psi[k];
    }
    vv += v[i] * v[i];
  }
  double best = 0;
  for (int k = 0; k < d + 2; k++)
    if (q[k] > 0 && vv > 0) best = fmax(best, fabs(s[k]) / sqrt(q[k] * vv));
  return best;
}

typedef struct {
  ks_spectrum_mode m;
  int col; /* column of the real part in z; -1 - col: conjugate of col */
} sp_sort;

static int cmp_mode(const void *a, const void *b) {
  const sp_sort *x = a, *y = b;
  if (x->m.re != y->m.re) return x->m.re < y->m.re ? 1 : -1;
  return x->m.im < y->m.im ? 1 : (x->m.im > y->m.im ? -1 : 0);
}

int ks_spectrum_compute(ks_solver *S, const double *phi_st, double delta_star_st, int elastic,
                        const ks_spectrum_options *o, ks_spectrum_result *r, char *msg,
                        size_t msglen) {
  if (!S || !phi_st || !o || !r) return KS_EINVAL;
  memset(r, 0, sizeof *r);
  int rc = ks_spectrum_options_check(o, msg, msglen);
  if (rc) return rc;
  double w0 = ks_wall_seconds();
  sp_ctx C;
  memset(&C, 0, sizeof C);
  C.S = S;
  C.g = ks_solver_grid(S);
  C.np = ks_grid_size(C.g);
  C.elastic = elastic;
  C.nvec = C.np + (elastic ? 0 : 1);
  C.eps = o->fd_eps;
  C.atol_rel = o->rtol;
  const size_t np = C.np, nv = C.nvec;
  const int d = C.g->dim;
  double *buf = calloc(7 * (np + 1), sizeof(double));
  if (!buf) return KS_ENOMEM;
  C.yst = buf;
  C.yp = buf + (np + 1);
  C.ym = buf + 2 * (np + 1);
  C.Fp = buf + 3 * (np + 1);
  C.Fm = buf + 4 * (np + 1);
  C.work = buf + 5 * (np + 1);
  C.work2 = buf + 6 * (np + 1);
  memcpy(C.yst, phi_st, np * sizeof(double));
  C.yst[np] = delta_star_st;
  C.ynorm = max_abs(C.yst, np + 1);
  /* the state's own rate: zeta at (phi_st, Delta*_st), 0 at a steady state;
     at alpha = 1 the truncated operator's energy error at the Maxwellian */
  if (ks_solver_rhs(S, C.yst, C.yst[np], o->absorb_rate, C.yst, C.Fp) == KS_OK)
    r->zeta_st = 2 * C.Fp[np] / C.yst[np];
  rc = build_map(&C, o->symmetry);
  if (rc) {
    free(buf);
    return rc;
  }
  C.rate = o->absorb_rate;
  r->nconserved = o->symmetry == KS_SYM_NONE ? d + 2 : 2;
  r->elastic = elastic;
  r->nvec = nv;
  const int k = o->nev + r->nconserved;
  int ncv = o->ncv > 0 ? o->ncv : (2 * k + 1 > k + 16 ? 2 * k + 1 : k + 16);
  if ((size_t)ncv > nv) ncv = (int)nv;
  if (k >= ncv - 1) {
    if (msg) snprintf(msg, msglen, "spectrum.ncv = %d: must exceed nev + conserved + 1 = %d", ncv, k + 1);
    free(C.map);
    free(buf);
    return KS_EINVAL;
  }
  sp_cvode V;
  rc = cv_setup(&V, &C, o->rtol);
  a_int lworkl = 3 * ncv * ncv + 6 * ncv;
  double *resid = malloc(sizeof(double) * nv), *Vb = malloc(sizeof(double) * nv * (size_t)ncv),
         *workd = malloc(sizeof(double) * 3 * nv), *workl = malloc(sizeof(double) * (size_t)lworkl),
         *dr = malloc(sizeof(double) * (size_t)(k + 1)), *di = malloc(sizeof(double) * (size_t)(k + 1)),
         *z = malloc(sizeof(double) * nv * (size_t)(k + 1)), *workev = malloc(sizeof(double) * 3 * (size_t)ncv),
         *Av = malloc(sizeof(double) * nv), *Aw = malloc(sizeof(double) * nv);
  a_int *sel = calloc((size_t)ncv, sizeof(a_int));
  if (!rc && !(resid && Vb && workd && workl && dr && di && z && workev && Av && Aw && sel)) rc = KS_ENOMEM;
  /* deterministic start vector in the sector (xorshift; local state) */
  unsigned long long xs = 0x9E3779B97F4A7C15ull;
  for (size_t i = 0; !rc && i < nv; i++) {
    xs ^= xs << 13;
    xs ^= xs >> 7;
    xs ^= xs << 17;
    resid[i] = (double)(xs >> 11) / 9007199254740992.0 - 0.5;
  }
  if (!rc) project(&C, resid);
  a_int iparam[11] = {0}, ipntr[14] = {0}, ido = 0, info = 1;
  iparam[0] = 1;
  iparam[2] = o->maxiter;
  iparam[6] = 1;
  while (!rc) {
    dnaupd_c(&ido, "I", (a_int)nv, "LM", k, o->tol, resid, ncv, Vb, (a_int)nv, iparam, ipntr,
             workd, workl, lworkl, &info);
    if (ido == 1 || ido == -1) {
      rc = expmap(&V, &C, o->tau, o->rtol, workd + ipntr[0] - 1, workd + ipntr[1] - 1);
      r->matvecs++;
      if (o->progress) o->progress(o->user, r->matvecs, ks_wall_seconds() - w0);
    } else
      break;
  }
  if (!rc && info < 0) {
    if (msg) snprintf(msg, msglen, "ARPACK dnaupd failed (info = %d)", (int)info);
    rc = KS_ECONV;
  } else if (rc && msg)
    snprintf(msg, msglen, "%s", C.err[0] ? C.err : "linearised flow failed");
  r->arpack_info = (int)info;
  r->arpack_restarts = iparam[2];
  r->nconv = iparam[4];
  if (!rc && info == 1 && msg)
    snprintf(msg, msglen, "ARPACK: maximum of %d restarts reached, %d of %d Ritz values converged",
             o->maxiter, (int)iparam[4], (int)k);
  if (!rc) {
    a_int ierr = 0;
    dneupd_c(1, "A", sel, dr, di, z, (a_int)nv, 0.0, 0.0, workev, "I", (a_int)nv, "LM", k, o->tol,
             resid, ncv, Vb, (a_int)nv, iparam, ipntr, workd, workl, lworkl, &ierr);
    if (ierr != 0) {
      if (msg) snprintf(msg, msglen, "ARPACK dneupd failed (info = %d)", (int)ierr);
      rc = KS_ECONV;
    }
  }
  int nconv = !rc ? (int)iparam[4] : 0;
  sp_sort *ms = nconv > 0 ? calloc((size_t)nconv, sizeof(sp_sort)) : NULL;
  if (!rc && nconv > 0 && !ms) rc = KS_ENOMEM;
  if (!rc && nconv == 0) {
    if (msg) snprintf(msg, msglen, "ARPACK: no Ritz value converged (restarts %d)", (int)iparam[2]);
    rc = KS_ECONV;
  }
  /* eigenpairs: z column j real, (j, j+1) = (re, im) of a complex pair */
  for (int j = 0; !rc && j < nconv; j++) {
    sp_sort *s = &ms[j];
    double complex mu = dr[j] + I * di[j];
    double complex lam = clog(mu) / o->tau;
    s->m.mu_re = dr[j];
    s->m.mu_im = di[j];
    s->m.re = creal(lam);
    s->m.im = cimag(lam);
    /* dneupd: a complex pair is (j, j+1) with columns j, j+1 = re, im of
       the vector of eigenvalue j; j+1 is its conjugate */
    if (di[j] != 0 && j > 0 && ms[j - 1].col >= 0 && di[j - 1] != 0 && di[j - 1] == -di[j])
      s->col = -1 - (j - 1);
    else s->col = j;
  }
  r->fd_check = NAN;
  if (!rc) {
    r->modes = calloc((size_t)nconv, sizeof(ks_spectrum_mode));
    r->vre = malloc(sizeof(double) * nv * (size_t)nconv);
    r->vim = calloc(nv * (size_t)nconv, sizeof(double));
    if (!r->modes || !r->vre || !r->vim) rc = KS_ENOMEM;
  }
  /* vectors, residuals, overlaps */
  for (int j = 0; !rc && j < nconv; j++) {
    sp_sort *s = &ms[j];
    int c = s->col >= 0 ? s->col : -1 - s->col;
    double sgn = s->col >= 0 ? 1.0 : -1.0;
    double *x = r->vre + (size_t)j * nv, *y = r->vim + (size_t)j * nv;
    memcpy(x, z + (size_t)c * nv, nv * sizeof(double));
    if (di[j] != 0)
      for (size_t i = 0; i < nv; i++) y[i] = sgn * z[(size_t)(c + 1) * nv + i];
    double nrm = sqrt(pow(norm2(x, nv), 2) + pow(norm2(y, nv), 2));
    if (!(nrm > 0)) nrm = 1;
    for (size_t i = 0; i < nv; i++) x[i] /= nrm, y[i] /= nrm;
    double lr = s->m.re, li = s->m.im, res = 0;
    rc = apply_A(&C, x, Av, C.eps);
    if (!rc && di[j] != 0) rc = apply_A(&C, y, Aw, C.eps);
    double leak = 0, an = 0;
    for (size_t i = 0; !rc && i < nv; i++) C.work2[i] = Av[i], an += Av[i] * Av[i];
    if (!rc) project(&C, C.work2);
    for (size_t i = 0; !rc && i < nv; i++) leak += (C.work2[i] - Av[i]) * (C.work2[i] - Av[i]);
    s->m.leak = an > 0 ? sqrt(leak / an) : 0;
    if (!rc) project(&C, Av);
    if (!rc && di[j] != 0) project(&C, Aw);
    if (!rc && di[j] == 0) memset(Aw, 0, nv * sizeof(double));
    if (rc) {
      if (msg) snprintf(msg, msglen, "%s", C.err);
      rc = KS_ENUMERIC;
      break;
    }
    for (size_t i = 0; i < nv; i++) {
      double er = Av[i] - (lr * x[i] - li * y[i]), ei = Aw[i] - (lr * y[i] + li * x[i]);
      res += er * er + ei * ei;
    }
    s->m.residual = sqrt(res);
    double ov = fmax(invariant_overlap(C.g, x, np), invariant_overlap(C.g, y, np));
    s->m.overlap = ov;
    double vphi = sqrt(pow(norm2(x, np), 2) + pow(norm2(y, np), 2)) / norm2(C.yst, np);
    double vD = elastic ? 0 : hypot(x[np], y[np]) / delta_star_st;
    s->m.temperature_weight = vD + vphi > 0 ? vD / (vD + vphi) : 0;
    /* conserved: overlap with the invariants and lambda = 0 up to the
       residual and the state's own rate zeta_st (the momentum and <c^2>
       modes move to zeta_st/2 and zeta_st when the state is not exactly
       steady) */
    int cons = ov > 1e-6 && hypot(lr, li) < 1e-6 + s->m.residual + fabs(r->zeta_st);
    s->m.kind = cons ? KS_MODE_CONSERVED : KS_MODE_KINETIC;
  }
  /* sort by real part (vectors follow) */
  if (!rc) {
    for (int j = 0; j < nconv; j++) ms[j].col = j;
    qsort(ms, (size_t)nconv, sizeof(sp_sort), cmp_mode);
    double *xr = malloc(sizeof(double) * nv * (size_t)nconv), *xi = malloc(sizeof(double) * nv * (size_t)nconv);
    if (!xr || !xi) rc = KS_ENOMEM;
    for (int j = 0; !rc && j < nconv; j++) {
      memcpy(xr + (size_t)j * nv, r->vre + (size_t)ms[j].col * nv, nv * sizeof(double));
      memcpy(xi + (size_t)j * nv, r->vim + (size_t)ms[j].col * nv, nv * sizeof(double));
      r->modes[j] = ms[j].m;
    }
    if (!rc) {
      free(r->vre);
      free(r->vim);
      r->vre = xr;
      r->vim = xi;
    } else {
      free(xr);
      free(xi);
    }
    r->nmodes = nconv;
  }
  /* the hydrodynamic mode: the real non-conserved mode with the largest
     Delta* content (none when elastic: T is then conserved) */
  r->hydro = r->first_kinetic = -1;
  if (!rc && !elastic) {
    double best = -1;
    for (int j = 0; j < r->nmodes; j++)
      if (r->modes[j].kind != KS_MODE_CONSERVED && r->modes[j].im == 0 &&
          r->modes[j].temperature_weight > best)
        best = r->modes[j].temperature_weight, r->hydro = j;
    if (r->hydro >= 0) r->modes[r->hydro].kind = KS_MODE_HYDRODYNAMIC;
  }
  for (int j = 0; !rc && j < r->nmodes; j++)
    if (r->modes[j].kind == KS_MODE_KINETIC) {
      r->first_kinetic = j;
      break;
    }
  /* error of the centred difference on the slowest non-conserved vector */
  if (!rc) {
    int j = r->hydro >= 0 ? r->hydro : r->first_kinetic;
    if (j >= 0) {
      const double *x = r->vre + (size_t)j * nv;
      if (!apply_A(&C, x, Av, C.eps) && !apply_A(&C, x, Aw, 0.1 * C.eps)) {
        double dn = 0;
        for (size_t i = 0; i < nv; i++) dn += (Av[i] - Aw[i]) * (Av[i] - Aw[i]);
        r->fd_check = sqrt(dn) / norm2(Av, nv);
      }
    }
  }
  r->rhs_evals = C.rhs_evals;
  r->wall = ks_wall_seconds() - w0;
  free(ms);
  free(resid);
  free(Vb);
  free(workd);
  free(workl);
  free(dr);
  free(di);
  free(z);
  free(workev);
  free(Av);
  free(Aw);
  free(sel);
  cv_free(&V);
  free(C.map);
  free(buf);
  if (rc) ks_spectrum_result_free(r);
  return rc;
}

/* ---- the steady state to linearise about ---- */

int ks_spectrum_steady(const ks_model *m, const ks_grid *g, const ks_solver_options *so,
                       const ks_steady_options *ko, ks_solver **out, double **phi,
                       double *delta_star, char *msg, size_t msglen) {
  if (!m || !g || !so || !out || !phi || !delta_star) return KS_EINVAL;
  *out = NULL;
  *phi = NULL;
  const int elastic = !(m->alpha < 1);
  ks_solver_options o = *so;
  if (elastic) o.hcs = 1;
  int rc = ks_solver_options_check(g, m, &o, msg, msglen);
  if (rc) return rc;
  double T0 = 1.0;
  if (!elastic) {
    ks_sonine *son = NULL;
    ks_sonine_steady sst;
    rc = ks_sonine_create(m, &son);
    if (!rc) rc = ks_sonine_steady_state(son, &sst);
    ks_sonine_free(&son);
    if (rc) {
      if (msg) snprintf(msg, msglen, "spectrum: no Sonine steady state to start from (alpha = %g)", m->alpha);
      return rc;
    }
    T0 = sst.T_st;
  }
  ks_solver *S = NULL;
  ks_init gauss = {.kind = KS_INIT_GAUSS, .temp = {1, 1, 1}};
  rc = ks_solver_create(g, m, &o, &S);
  if (!rc) {
    rc = ks_solver_init(S, &gauss, T0);
    if (rc && msg) snprintf(msg, msglen, "spectrum: %s", ks_solver_error(S));
  } else if (msg)
    snprintf(msg, msglen, "spectrum: solver set-up failed (%s)", ks_strerror(rc));
  if (!rc && !elastic) {
    ks_steady_options kd;
    ks_steady_options_default(&kd);
    ks_steady_result res;
    rc = ks_steady_solve(S, ko ? ko : &kd, &res);
    if (rc && msg) snprintf(msg, msglen, "spectrum: steady state: %s", ks_solver_error(S));
  }
  ks_solver_state st;
  if (!rc) rc = ks_solver_get_state(S, &st);
  const size_t np = ks_grid_size(g);
  double *p = rc ? NULL : malloc(np * sizeof(double));
  if (!rc && !p) rc = KS_ENOMEM;
  if (rc) {
    ks_solver_free(&S);
    return rc;
  }
  memcpy(p, ks_solver_phi(S), np * sizeof(double));
  *phi = p;
  *delta_star = st.delta_star;
  *out = S;
  return KS_OK;
}

/* ---- files ---- */

int ks_spectrum_radial(const ks_grid *g, const double *v, int nbins, double *r, double *f,
                       long *count) {
  if (!g || !v || nbins < 1 || !r || !f) return KS_EINVAL;
  const int d = g->dim, n = g->n;
  const size_t np = ks_grid_size(g);
  const double w = g->L / nbins;
  long *cnt = calloc((size_t)nbins, sizeof(long));
  if (!cnt) return KS_ENOMEM;
  for (int b = 0; b < nbins; b++) r[b] = (b + 0.5) * w, f[b] = 0;
  for (size_t i = 0; i < np; i++) {
    double c2 = 0;
    size_t q = i;
    for (int a = d - 1; a >= 0; a--, q /= (size_t)n) {
      double c = ks_grid_coord(g, (int)(q % (size_t)n));
      c2 += c * c;
    }
    int b = (int)(sqrt(c2) / w);
    if (b < nbins) f[b] += v[i], cnt[b]++;
  }
  for (int b = 0; b < nbins; b++) {
    if (cnt[b] > 0) f[b] /= (double)cnt[b];
    if (count) count[b] = cnt[b];
  }
  free(cnt);
  return KS_OK;
}

int ks_spectrum_write(const char *dir, const ks_grid *g, const ks_spectrum_result *r,
                      int nvec_files, const char *header) {
  if (!dir || !g || !r) return KS_EINVAL;
  char path[1200], comment[4096];
  const int d = g->dim, n = g->n;
  const size_t np = ks_grid_size(g);
  snprintf(comment, sizeof comment,
           "eigenvalues lambda = ln(mu)/tau of the linearisation at the steady state (s units); "
           "kind: 0 conserved, 1 hydrodynamic, 2 kinetic; residual = ||A v - lambda v||/||v||; "
           "overlap = largest cosine of v with 1, c_i, c^2; temperature_weight = Delta* content\n"
           "grid %d^%d, L = %.17g%s%s",
           n, d, g->L, header ? "\n" : "", header ? header : "");
  const char *names[] = {"rank", "re", "im", "mu_re", "mu_im", "residual", "overlap", "temperature_weight", "kind"};
  ks_tsv *t = NULL;
  int rc = ks_path_join(path, sizeof path, dir, "spectrum.tsv");
  if (!rc) rc = ks_tsv_open(&t, path, 9, names, comment);
  for (int j = 0; !rc && j < r->nmodes; j++) {
    const ks_spectrum_mode *m = &r->modes[j];
    double row[9] = {j, m->re, m->im, m->mu_re, m->mu_im, m->residual, m->overlap, m->temperature_weight, m->kind};
    rc = ks_tsv_row(t, row);
  }
  if (!rc) rc = ks_tsv_finish(t, NULL);
  ks_tsv_free(&t);
  const int nb = n / 2;
  double *rb = malloc(sizeof(double) * 4 * (size_t)nb);
  long *cnt = malloc(sizeof(long) * (size_t)nb);
  if (!rc && (!rb || !cnt)) rc = KS_ENOMEM;
  for (int j = 0; !rc && j < r->nmodes && j < nvec_files; j++) {
    const ks_spectrum_mode *m = &r->modes[j];
    const double *x = r->vre + (size_t)j * r->nvec, *y = r->vim + (size_t)j * r->nvec;
    char name[64], c2[4600];
    snprintf(c2, sizeof c2, "mode %d: lambda = %.17g %+.17g i, kind %s, residual %.3g; Delta* component re %.17g im %.17g\n%s",
             j, m->re, m->im, ks_mode_kind_name(m->kind), m->residual,
             r->elastic ? 0.0 : x[np], r->elastic ? 0.0 : y[np], comment);
    const char *g3[] = {"c_x", "c_y", "c_z", "re", "im"}, *g2[] = {"c_x", "c_y", "re", "im"};
    snprintf(name, sizeof name, "mode_%d_grid.tsv", j);
    rc = ks_path_join(path, sizeof path, dir, name);
    if (!rc) rc = ks_tsv_open(&t, path, d + 2, d == 3 ? g3 : g2, c2);
    double row[5];
    for (size_t i = 0; !rc && i < np; i++) {
      size_t q = i;
      for (int a = d - 1; a >= 0; a--, q /= (size_t)n) row[a] = ks_grid_coord(g, (int)(q % (size_t)n));
      row[d] = x[i];
      row[d + 1] = y[i];
      rc = ks_tsv_row(t, row);
    }
    if (!rc) rc = ks_tsv_finish(t, NULL);
    ks_tsv_free(&t);
    if (!rc) rc = ks_spectrum_radial(g, x, nb, rb, rb + nb, cnt);
    if (!rc) rc = ks_spectrum_radial(g, y, nb, rb + 2 * nb, rb + 3 * nb, NULL);
    const char *rn[] = {"c", "re_avg", "im_avg", "npoints"};
    snprintf(name, sizeof name, "mode_%d_radial.tsv", j);
    if (!rc) rc = ks_path_join(path, sizeof path, dir, name);
    if (!rc) rc = ks_tsv_open(&t, path, 4, rn, c2);
    for (int b = 0; !rc && b < nb; b++) {
      double rr[4] = {rb[b], rb[nb + b], rb[3 * nb + b], (double)cnt[b]};
      rc = ks_tsv_row(t, rr);
    }
    if (!rc) rc = ks_tsv_finish(t, NULL);
    ks_tsv_free(&t);
  }
  free(rb);
  free(cnt);
  return rc;
}

/* ---- the spectrum against alpha ---- */

void ks_spectrum_solver_defaults(const ks_grid *g, ks_solver_options *so) {
  ks_solver_options_default(g, so);
  so->method = KS_SOLVER_BDF;
  so->rtol = 1e-10;
  so->atol = 1e-13;
  so->threads = 1;
  so->absorb = KS_SPECTRUM_ABSORB;
  so->collision.symmetry = KS_SYM_AUTO;
}

int ks_spectrum_alpha_figure(const char *tsv, const char *png, int dim, int n, int nrates) {
  if (!tsv || !png || nrates < 0) return KS_EINVAL;
  const int nf = 8; /* fixed columns before rate_1 */
  char script[8192];
  /* left: the rates (log scale); right: (3.22)/rate - 1, (3.24)/rate - 1 in %
     and the ratio first kinetic / hydrodynamic (right axis) */
  int off = snprintf(script, sizeof script,
                     "set multiplot layout 1,2 title 'Relaxation spectrum of the steady state, d = %d, N = %d'\n"
                     "set xlabel 'α'\nset ylabel 'decay rate −Re λ  [per unit s]'\n"
                     "set key bottom left box opaque\nset grid\nset logscale y\nset xrange [0:1]\n"
                     "plot ",
                     dim, n);
  for (int k = 0; k < nrates && off < (int)sizeof script; k++)
    off += snprintf(script + off, sizeof script - off,
                    "file0 using 1:($%d > 0 ? $%d : 1/0) with points pt 7 ps 1.0 lc rgb 'gray50' title %s, ",
                    nf + k + 1, nf + k + 1, k ? "''" : "'non-conserved eigenvalues'");
  if (off < (int)sizeof script)
    off += snprintf(script + off, sizeof script - off,
                    "file0 using 1:($5 > 0 ? $5 : 1/0) with linespoints pt 6 ps 1.8 lw 2 lc rgb 'red' title 'hydrodynamic mode', "
                    "file0 using 1:($7 > 0 ? $7 : 1/0) with linespoints pt 4 ps 1.8 lw 1.5 lc rgb 'blue' title 'first kinetic mode', "
                    "file0 using 1:3 with lines dt 2 lw 2 lc rgb 'black' title 'λ (3.22)', "
                    "file0 using 1:4 with lines dt 3 lw 2 lc rgb 'dark-green' title 'λ (3.24) Gaussian'\n"
                    "unset logscale y\nset ylabel 'Sonine λ / hydrodynamic rate − 1  [%%]'\n"
                    "set y2label 'first kinetic / hydrodynamic rate'\nset y2tics\nset logscale y2\nset ytics nomirror\n"
                    "set key top left box opaque\nset autoscale y\nset offsets 0, 0, graph 0.35, graph 0.04\nset title 'Sonine rates against the spectrum; separation of rates'\n"
                    "plot file0 using 1:($5 > 0 ? 100*($3/$5 - 1) : 1/0) with linespoints pt 7 lw 2 lc rgb 'black' title '(3.22)', "
                    "file0 using 1:($5 > 0 ? 100*($4/$5 - 1) : 1/0) with linespoints pt 5 lw 2 lc rgb 'dark-green' title '(3.24)', "
                    "0 with lines lw 1 lc rgb 'gray30' notitle, "
                    "file0 using 1:($5 > 0 && $7 > 0 ? $7/$5 : 1/0) axes x1y2 with linespoints pt 4 lw 1.5 lc rgb 'blue' "
                    "title 'first kinetic / hydrodynamic (right axis)'\n"
                    "unset multiplot\n");
  if (off >= (int)sizeof script) return KS_EINVAL;
  const char *files[1] = {tsv};
  return ks_plot_png(png, 1500, 650, script, 1, files);
}

typedef struct {
  ks_progress pg;
  int ncv;
} scan_prog;

static void scan_progress(void *user, long mv, double el) {
  scan_prog *p = user;
  char what[64];
  snprintf(what, sizeof what, "%ld applications of exp(tau A)", mv);
  double f = mv / (3.0 * p->ncv);
  ks_progress_update(&p->pg, el, f < 0.99 ? f : 0.99, what);
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return x < y ? -1 : x > y;
}

int ks_spectrum_scan(const ks_model *m, const ks_grid *g, const ks_solver_options *so,
                     const ks_steady_options *ko, const ks_spectrum_options *o,
                     const ks_spectrum_scan_options *sc, const char *dir, char *png, size_t pnglen,
                     char *msg, size_t msglen) {
  if (!m || !g || !so || !o || !sc || !dir || !sc->alphas || sc->nalphas < 1) return KS_EINVAL;
  if (png && pnglen) png[0] = 0;
  for (int a = 0; a < sc->nalphas; a++)
    if (!(sc->alphas[a] > 0 && sc->alphas[a] < 1)) {
      if (msg) snprintf(msg, msglen, "spectrum scan: alpha = %g: must lie in (0, 1)", sc->alphas[a]);
      return KS_EINVAL;
    }
  /* rows in increasing alpha, so that the figure's lines join neighbours */
  double *al = malloc(sizeof(double) * (size_t)sc->nalphas);
  if (!al) return KS_ENOMEM;
  memcpy(al, sc->alphas, sizeof(double) * (size_t)sc->nalphas);
  qsort(al, (size_t)sc->nalphas, sizeof(double), cmp_double);
  const int K = o->nev, nf = 8, nc = nf + K;
  const char *fixed[] = {"alpha", "T_st", "lambda_3_22", "lambda_3_24", "hydro_rate", "hydro_residual", "kinetic1_rate", "gap"};
  const char **names = calloc((size_t)nc, sizeof(char *));
  char(*kn)[32] = calloc((size_t)K, sizeof *kn);
  double *row = malloc(sizeof(double) * (size_t)nc);
  char path[1200], comment[4096];
  int rc = (names && kn && row) ? KS_OK : KS_ENOMEM;
  for (int i = 0; !rc && i < nf; i++) names[i] = fixed[i];
  for (int k = 0; !rc && k < K; k++) snprintf(kn[k], sizeof kn[k], "rate_%d", k + 1), names[nf + k] = kn[k];
  snprintf(comment, sizeof comment,
           "decay rates -Re(lambda) of the non-conserved modes (s units), sorted slowest first; "
           "hydro = the temperature mode; kinetic1 = the slowest other mode; gap = kinetic1 - hydro; "
           "-999 = absent\ngrid %d^%d, L = %.17g, absorber %g%s%s",
           g->n, g->dim, g->L, so->absorb, sc->header ? "\n" : "", sc->header ? sc->header : "");
  ks_tsv *t = NULL;
  if (!rc) rc = ks_path_join(path, sizeof path, dir, "spectrum_alpha.tsv");
  if (!rc) rc = ks_tsv_open(&t, path, nc, names, comment);
  for (int a = 0; !rc && a < sc->nalphas; a++) {
    ks_model ma = *m;
    ma.alpha = al[a];
    ks_solver *S = NULL;
    double *phi = NULL, D = 0;
    char em[KS_MSG_MAX] = "";
    rc = ks_spectrum_steady(&ma, g, so, ko, &S, &phi, &D, em, sizeof em);
    ks_spectrum_options oa = *o;
    scan_prog pg;
    pg.ncv = o->ncv > 0 ? o->ncv : 2 * (o->nev + 2) + 1;
    char label[64];
    snprintf(label, sizeof label, "spectrum alpha = %g", al[a]);
    ks_progress_init(&pg.pg, label, sc->progress);
    if (!oa.progress) oa.progress = scan_progress, oa.user = &pg;
    ks_spectrum_result r;
    memset(&r, 0, sizeof r);
    if (!rc) rc = ks_spectrum_compute(S, phi, D, 0, &oa, &r, em, sizeof em);
    ks_progress_done(&pg.pg);
    free(phi);
    ks_solver_free(&S);
    if (rc) {
      if (msg) snprintf(msg, msglen, "alpha = %g: %s", al[a], em[0] ? em : ks_strerror(rc));
      break;
    }
    ks_sonine *son = NULL;
    ks_sonine_steady sst;
    memset(&sst, 0, sizeof sst);
    sst.lambda = sst.lambda_gauss = NAN;
    if (ks_sonine_create(&ma, &son) == KS_OK) ks_sonine_steady_state(son, &sst);
    ks_sonine_free(&son);
    ks_spectrum_alpha_row ar;
    ar.alpha = al[a];
    ar.T_st = 1.0 / (2 * D * D);
    ar.lambda_3_22 = sst.lambda;
    ar.lambda_3_24 = sst.lambda_gauss;
    ar.hydro_rate = r.hydro >= 0 ? -r.modes[r.hydro].re : -999;
    ar.hydro_residual = r.hydro >= 0 ? r.modes[r.hydro].residual : -999;
    ar.kinetic1_rate = r.first_kinetic >= 0 ? -r.modes[r.first_kinetic].re : -999;
    ar.gap = (r.hydro >= 0 && r.first_kinetic >= 0) ? ar.kinetic1_rate - ar.hydro_rate : -999;
    double vals[8] = {ar.alpha, ar.T_st, ar.lambda_3_22, ar.lambda_3_24, ar.hydro_rate, ar.hydro_residual, ar.kinetic1_rate, ar.gap};
    memcpy(row, vals, sizeof vals);
    int k = 0;
    for (int j = 0; j < r.nmodes && k < K; j++)
      if (r.modes[j].kind != KS_MODE_CONSERVED) row[nf + k++] = -r.modes[j].re;
    for (; k < K; k++) row[nf + k] = -999;
    for (int i = 0; i < nc; i++)
      if (!isfinite(row[i])) row[i] = -999;
    rc = ks_tsv_row(t, row);
    if (sc->each) sc->each(sc->user, &ar, &r);
    ks_spectrum_result_free(&r);
    if (rc && msg) snprintf(msg, msglen, "spectrum scan: cannot write %s (%s)", path, ks_strerror(rc));
  }
  if (!rc) {
    rc = ks_tsv_finish(t, NULL);
    if (rc && msg) snprintf(msg, msglen, "spectrum scan: cannot write %s (%s)", path, ks_strerror(rc));
  }
  ks_tsv_free(&t);
  free(names);
  free(kn);
  free(row);
  free(al);
  if (!rc) {
    char pp[1200];
    rc = ks_path_join(pp, sizeof pp, dir, "spectrum_alpha.png");
    int pr = rc ? rc : ks_spectrum_alpha_figure(path, pp, g->dim, g->n, K);
    if (pr == KS_OK && png) snprintf(png, pnglen, "%s", pp);
    else if (pr != KS_EUNSUPPORTED) {
      rc = pr;
      if (msg) snprintf(msg, msglen, "spectrum scan: the figure %s failed (%s)", pp, ks_strerror(pr));
    }
  }
  return rc;
}
