/* solver_steady.c — the steady state of (3.5), zeta*(alpha, Delta*_st) = 0
 * (3.15), computed directly: KINSOL Newton-Krylov (GMRES, matrix-free) on
 *   F_phi = J[phi; D] + A[phi] + (mass - 1) M0 + sum_i mom_i M_i,   F_D = <c^2> - d/2,
 * (A = the solver's moment-free edge absorber, as in the time integration),
 * unknowns (phi on the grid, D = Delta*).  J conserves mass and momentum, so
 * its range misses those d+1 directions; M0 = pi^{-d/2} e^{-c^2} and
 * M_i = 2 c_i M0 supply them.  The kernel of dJ/dphi at a steady state
 * (phi itself: J is quadratic; the shifts d_i phi; the scale family
 * l^d phi(l c) with D/l) is removed by the mass, momentum and <c^2>
 * conditions, which makes the square system regular.  At the solution the
 * added terms vanish, so J = 0 and zeta = 0. */
#include "solver_internal.h"

#include <kinsol/kinsol.h>
#include <kinsol/kinsol_ls.h>
#include <math.h>
#include <nvector/nvector_serial.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sunlinsol/sunlinsol_spgmr.h>

void ks_steady_options_default(ks_steady_options *o) {
  o->fnorm_tol = 1e-11;
  o->pre_s = 10.0;
  o->max_iters = 50;
  o->maxl = 60;
  o->print_level = 0;
}

typedef struct {
  ks_solver *S;
  int fail;
} steady_ctx;

static int steady_f(N_Vector u, N_Vector f, void *ud) {
  steady_ctx *C = ud;
  ks_solver *S = C->S;
  const double *U = N_VGetArrayPointer(u);
  double *F = N_VGetArrayPointer(f);
  const size_t np = S->np;
  const int d = S->g.dim, n = S->g.n;
  double D = U[np];
  if (!(D > 0) || !isfinite(D)) return 1;
  if (ks_solver_collision_eval(S, U, D, F) != KS_OK) {
    C->fail = 1;
    return -1;
  }
  if (S->o.absorb > 0) {
    ks_solver_absorber(S, U, S->o.absorb, S->wphi);
    for (size_t i = 0; i < np; i++) F[i] += S->wphi[i];
  }
  ks_grid_moments mo;
  ks_grid_moments_of(&S->g, U, &mo);
  for (size_t i = 0; i < np; i++) {
    size_t q = i;
    double add = mo.mass - 1.0;
    for (int b = d - 1; b >= 0; b--) {
      double c = S->c1[q % (size_t)n];
      q /= (size_t)n;
      add += 2.0 * c * mo.mom[b];
    }
    F[i] += add * S->g0[i];
    if (!isfinite(F[i])) return 1;
  }
  F[np] = mo.m2 - 0.5 * d;
  return 0;
}

/* KINSOL's preconditioner setup: nothing to set up (the preconditioner is fixed). */
int ks_solver_kin_psetup_none(N_Vector u, N_Vector us, N_Vector f, N_Vector fs, void *ud) {
  (void)u;
  (void)us;
  (void)f;
  (void)fs;
  (void)ud;
  return 0;
}

/* P ~ dF/du: -nu(c) on phi (the loss term), 1 on D. */
static int steady_psolve(N_Vector u, N_Vector us, N_Vector f, N_Vector fs, N_Vector v,
                         void *ud) {
  (void)u;
  (void)us;
  (void)f;
  (void)fs;
  steady_ctx *C = ud;
  double *V = N_VGetArrayPointer(v);
  for (size_t i = 0; i < C->S->np; i++) V[i] /= -C->S->nu[i];
  return 0;
}

#if SUNDIALS_VERSION_MAJOR < 7
static void kin_err(int code, const char *module, const char *func, char *msg, void *data) {
  ks_solver *S = data;
  (void)code;
  snprintf(S->err, sizeof S->err, "%s %s: %s", module ? module : "", func ? func : "",
           msg ? msg : "");
}
#endif

int ks_steady_solve(ks_solver *S, const ks_steady_options *o, ks_steady_result *res) {
  if (!S || !o || !res) return KS_EINVAL;
  memset(res, 0, sizeof *res);
  if (S->o.hcs || !(S->m.alpha < 1)) {
    snprintf(S->err, sizeof S->err,
             "alpha = %g, hcs = %d: no finite steady state without energy loss and injection "
             "(needs alpha < 1, hcs = 0)", S->m.alpha, S->o.hcs);
    return KS_EINVAL;
  }
  char why[200] = "";
  if (!(o->fnorm_tol > 0)) snprintf(why, sizeof why, "fnorm_tol = %g: must be > 0", o->fnorm_tol);
  else if (!(o->pre_s >= 0)) snprintf(why, sizeof why, "pre_s = %g: must be >= 0", o->pre_s);
  else if (o->max_iters < 1) snprintf(why, sizeof why, "max_iters = %d: must be >= 1", o->max_iters);
  else if (o->maxl < 1) snprintf(why, sizeof why, "maxl = %d: must be >= 1", o->maxl);
  else if (o->print_level < 0 || o->print_level > 3)
    snprintf(why, sizeof why, "print_level = %d: must be 0..3", o->print_level);
  if (why[0]) {
    snprintf(S->err, sizeof S->err, "%s", why);
    return KS_EINVAL;
  }
  int rc = KS_OK;
  if (o->pre_s > 0) {
    ks_solver_stop why;
    rc = ks_solver_advance_s(S, S->s_cur + o->pre_s, &why);
    if (rc) return rc;
  }
  const size_t np = S->np;
  steady_ctx C = {S, 0};
  N_Vector u = N_VNew_Serial((sunindextype)(np + 1), S->ctx);
  N_Vector sc = N_VNew_Serial((sunindextype)(np + 1), S->ctx);
  N_Vector fs = N_VNew_Serial((sunindextype)(np + 1), S->ctx);
  SUNLinearSolver ls = NULL;
  void *kin = NULL;
  if (!u || !sc || !fs) {
    rc = KS_ENOMEM;
    goto done;
  }
  double *U = N_VGetArrayPointer(u);
  const double *Y = N_VGetArrayPointer(S->y);
  memcpy(U, Y, (np + 1) * sizeof(double));
  N_VConst(1.0, sc);
  N_VConst(1.0, fs);
  kin = KINCreate(S->ctx);
  if (!kin) {
    rc = KS_ENOMEM;
    goto done;
  }
#if SUNDIALS_VERSION_MAJOR < 7
  KINSetErrHandlerFn(kin, kin_err, S);
#endif
  int flag = KINInit(kin, steady_f, u);
  if (flag == KIN_SUCCESS) flag = ks_solver_kin_setup(kin, u, S->ctx, o, &C, steady_psolve, &ls);
  if (flag == KIN_MEM_FAIL && !ls) {
    rc = KS_ENOMEM;
    goto done;
  }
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
  /* the steady state becomes the solver's state (s and t unchanged) */
  rc = ks_solver_restart(S, U, U[np], Y[np + 1]);
  if (rc) goto done;
  ks_solver_state st;
  rc = ks_solver_get_state(S, &st);
  if (rc) goto done;
  ks_solver_steady_fill(res, &st);
done:
  if (kin) KINFree(&kin);
  if (ls) SUNLinSolFree(ls);
  if (u) N_VDestroy(u);
  if (sc) N_VDestroy(sc);
  if (fs) N_VDestroy(fs);
  return rc;
}

void ks_solver_steady_fill(ks_steady_result *res, const ks_solver_state *st) {
  res->delta_star = st->delta_star;
  res->T = st->T;
  res->a2 = st->a2;
  res->a3 = st->a3;
  res->zeta_residual = st->zeta;
  res->mass_err = st->mass_err;
  res->mom_err = st->mom_err;
  res->m2_err = st->m2_err;
}

int ks_solver_kin_setup(void *kin, N_Vector u, SUNContext ctx, const ks_steady_options *o, void *user,
                        KINLsPrecSolveFn psolve, SUNLinearSolver *ls) {
  int flag = KINSetUserData(kin, user);
  if (flag == KIN_SUCCESS) flag = KINSetFuncNormTol(kin, o->fnorm_tol);
  if (flag == KIN_SUCCESS) flag = KINSetScaledStepTol(kin, 1e-15);
  if (flag == KIN_SUCCESS) flag = KINSetNumMaxIters(kin, o->max_iters);
  if (flag == KIN_SUCCESS && o->print_level > 0) flag = KINSetPrintLevel(kin, o->print_level);
  if (flag == KIN_SUCCESS) {
    *ls = SUNLinSol_SPGMR(u, SUN_PREC_RIGHT, o->maxl, ctx);
    flag = *ls ? KINSetLinearSolver(kin, *ls, NULL) : KIN_MEM_FAIL;
  }
  if (flag == KIN_SUCCESS) flag = KINSetPreconditioner(kin, ks_solver_kin_psetup_none, psolve);
  return flag;
}

int ks_solver_kin_result(void *kin, int flag, ks_steady_result *res, char *err, size_t errlen) {
  long nni = 0, nli = 0, nfe = 0;
  sunrealtype fnorm = 0;
  KINGetNumNonlinSolvIters(kin, &nni);
  KINGetNumLinIters(kin, &nli);
  KINGetNumFuncEvals(kin, &nfe);
  KINGetFuncNorm(kin, &fnorm);
  res->newton_iters = nni;
  res->lin_iters = nli;
  res->func_evals = nfe;
  res->res_norm = fnorm;
  if (flag >= 0) return 0;
  char buf[512];
#if SUNDIALS_VERSION_MAJOR >= 7
  const char *nm = KINGetReturnFlagName(flag);
#else
  char *nm = KINGetReturnFlagName(flag); /* malloc'd in SUNDIALS 6 */
#endif
  snprintf(buf, sizeof buf, "KINSOL failed (flag %d, %s) after %ld Newton iterations%s%.300s", flag,
           nm ? nm : "?", nni, err[0] ? ": " : "", err);
#if SUNDIALS_VERSION_MAJOR < 7
  free(nm);
#endif
  snprintf(err, errlen, "%s", buf);
  return 1;
}
