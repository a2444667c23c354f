/* sonine.c — first Sonine approximation of the Delta model (paper Sec. III,
 * Appendix): zeta* (3.14), A0..B1 (A1)-(A4), the a2 equation (3.17), the
 * steady state, the hydrodynamic curve abar2(Delta*), trajectories (Fig. 1),
 * T(t) from (2.11) (Figs. 2-3), gamma and lambda (3.21)-(3.24).
 *
 * (3.17) is integrated in u = ln Delta*, where it reads
 *   da2/du = P a2 + Q,  P = 4 + (4 A1 + B1)/A0,  Q = 4 + B0/A0,
 * stiff near Delta* -> 0 and near the singular point A0 = 0 (Delta*_g, the
 * Gaussian steady state), so a BDF stepper (gsl msbdf) is used. */
#include "kinsolve/ks_sonine.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_odeiv2.h>
#include <gsl/gsl_roots.h>
#include <gsl/gsl_spline.h>
#include <gsl/gsl_sf_gamma.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TABLE_N 1500          /* tabulated points per branch */
#define TABLE_LO_FACTOR 1e-7  /* lower branch starts at this * Delta*_g */
#define UPPER_START 200.0     /* upper branch starts at max(this, 50 Delta*_g) */
#define ODE_EPSABS 1e-13
#define ODE_EPSREL 1e-12

struct ks_sonine {
  ks_model m;
  double pref;   /* prefactor of (3.14) */
  double dg;     /* singular point Delta*_g (0 for alpha = 1) */
  double d_lo;   /* table range in Delta* */
  double d_hi;
  double a2_lo;  /* a2 held below d_lo */
  ks_sonine_steady st;
  gsl_spline *table; /* abar2 versus ln Delta* */
};

/* ---- closed forms (no workspace) --------------------------------------- */

void ks_sonine_coeffs(double alpha, double D, int dim, double *A0, double *A1, double *B0,
                      double *B1) {
  const double a = alpha, d = dim, a2 = a * a, D2 = D * D;
  const double sp = sqrt(0.5 * M_PI);
  if (A0) *A0 = (d + 2.0) * (0.5 * (1.0 - a2) - sp * a * D - D2);
  if (A1) *A1 = (d + 2.0) / 16.0 * (1.5 * (1.0 - a2) + D2);
  if (B0)
    *B0 = sqrt(2.0 * M_PI) * (1.0 + 2.0 * d + 3.0 * a2 + 4.0 * D2) * a * D - 3.0 + 4.0 * D2 * D2 +
          a2 + 2.0 * a2 * a2 - 2.0 * d * (1.0 - a2 - 2.0 * D2) + 2.0 * D2 * (1.0 + 6.0 * a2);
  if (B1)
    *B1 = sp * (2.0 - 2.0 * d * (1.0 - a) + 7.0 * a + 3.0 * a2 * a) * D -
          (85.0 + 4.0 * D2 * D2 - 18.0 * (3.0 + 2.0 * a2) * D2 - (32.0 + 87.0 * a + 30.0 * a2 * a) * a -
           2.0 * d * (6.0 * D2 - (1.0 + a) * (31.0 - 15.0 * a))) /
              16.0;
}

double ks_sonine_A0(double alpha, double delta_star, int dim) {
  double v;
  ks_sonine_coeffs(alpha, delta_star, dim, &v, NULL, NULL, NULL);
  return v;
}
double ks_sonine_A1(double alpha, double delta_star, int dim) {
  double v;
  ks_sonine_coeffs(alpha, delta_star, dim, NULL, &v, NULL, NULL);
  return v;
}
double ks_sonine_B0(double alpha, double delta_star, int dim) {
  double v;
  ks_sonine_coeffs(alpha, delta_star, dim, NULL, NULL, &v, NULL);
  return v;
}
double ks_sonine_B1(double alpha, double delta_star, int dim) {
  double v;
  ks_sonine_coeffs(alpha, delta_star, dim, NULL, NULL, NULL, &v);
  return v;
}

/* (3.14) with the prefactor given (the workspace caches it). */
static double zeta_pref(double pref, double a, double D, double a2) {
  return pref * (0.5 * (1.0 - a * a) * (1.0 + 3.0 * a2 / 16.0) - a * sqrt(0.5 * M_PI) * D -
                 (1.0 - a2 / 16.0) * D * D);
}

double ks_sonine_zeta(double alpha, double delta_star, int dim, double a2) {
  return zeta_pref(ks_zeta_prefactor(dim), alpha, delta_star, a2);
}

double ks_sonine_da2(double alpha, double D, int dim, double a2) {
  double A0, A1, B0, B1;
  ks_sonine_coeffs(alpha, D, dim, &A0, &A1, &B0, &B1);
  return (4.0 / D + (4.0 * A1 + B1) / (A0 * D)) * a2 + 4.0 / D + B0 / (A0 * D);
}

/* The same through the workspace's model. */
static void coeffs(const ks_sonine *s, double D, double *A0, double *A1, double *B0, double *B1) {
  ks_sonine_coeffs(s->m.alpha, D, s->m.dim, A0, A1, B0, B1);
}
static double zeta_of(const ks_sonine *s, double D, double a2) {
  return zeta_pref(s->pref, s->m.alpha, D, a2);
}

/* Gaussian steady point: zeta*(D, 0) = 0, written without cancellation. */
static double gauss_steady(double alpha) {
  const double b = alpha * sqrt(0.5 * M_PI), c = 0.5 * (1.0 - alpha * alpha);
  return 2.0 * c / (b + sqrt(b * b + 4.0 * c));
}

/* Nullcline of (3.17): P a2 + Q = 0. */
static double nullcline(const ks_sonine *s, double D) {
  double A0, A1, B0, B1;
  coeffs(s, D, &A0, &A1, &B0, &B1);
  return -(4.0 * A0 + B0) / (4.0 * A0 + 4.0 * A1 + B1);
}

/* ---- (3.17) in u = ln Delta* ------------------------------------------ */

static int rhs_u(double u, const double y[], double f[], void *p) {
  const ks_sonine *s = p;
  const double D = exp(u);
  double A0, A1, B0, B1;
  coeffs(s, D, &A0, &A1, &B0, &B1);
  f[0] = (4.0 + (4.0 * A1 + B1) / A0) * y[0] + 4.0 + B0 / A0;
  return isfinite(f[0]) ? GSL_SUCCESS : GSL_EBADFUNC;
}

static int jac_u(double u, const double y[], double *dfdy, double dfdt[], void *p) {
  const ks_sonine *s = p;
  const double D = exp(u), h = 1e-7;
  double A0, A1, B0, B1, fp[1], fm[1];
  coeffs(s, D, &A0, &A1, &B0, &B1);
  dfdy[0] = 4.0 + (4.0 * A1 + B1) / A0;
  rhs_u(u + h, y, fp, p);
  rhs_u(u - h, y, fm, p);
  dfdt[0] = (fp[0] - fm[0]) / (2.0 * h);
  return GSL_SUCCESS;
}

/* Integrates (3.17) from (d0, a0) and records a2 at the n Delta* values
 * dout[] (monotone, in the direction of integration). */
static int integrate_a2(const ks_sonine *s, double d0, double a0, const double *dout, int n,
                        double *aout) {
  gsl_odeiv2_system sys = {rhs_u, jac_u, 1, (void *)s};
  const double u0 = log(d0);
  const double h0 = (n > 0 && log(dout[n - 1]) < u0) ? -1e-6 : 1e-6;
  gsl_odeiv2_driver *drv =
      gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_msbdf, h0, ODE_EPSABS, ODE_EPSREL);
  if (!drv) return KS_ENOMEM;
  gsl_odeiv2_driver_set_nmax(drv, 1000000);
  double u = u0, y[1] = {a0};
  int rc = KS_OK;
  for (int i = 0; i < n; i++) {
    const double ui = log(dout[i]);
    if (ui != u) {
      int g = gsl_odeiv2_driver_apply(drv, &u, ui, y);
      if (g != GSL_SUCCESS || !isfinite(y[0])) {
        rc = KS_ENUMERIC;
        break;
      }
    }
    aout[i] = y[0];
  }
  gsl_odeiv2_driver_free(drv);
  return rc;
}

/* ---- steady state ------------------------------------------------------ */

static double steady_residual(double D, void *p) {
  const ks_sonine *s = p;
  double B0, B1;
  coeffs(s, D, NULL, NULL, &B0, &B1);
  return zeta_of(s, D, -B0 / B1);
}

static int solve_steady(ks_sonine *s) {
  ks_sonine_steady *st = &s->st;
  memset(st, 0, sizeof *st);
  const double a = s->m.alpha, ge = s->m.ge, sp = sqrt(0.5 * M_PI);
  double A0, A1, B0, B1;
  coeffs(s, 0.0, &A0, &A1, &B0, &B1);
  st->a2_hcs = -(4.0 * A0 + B0) / (4.0 * A0 + 4.0 * A1 + B1);
  st->delta_star_st_gauss = s->dg;
  st->T_st_gauss = s->dg > 0 ? ks_T_from_delta_star(s->dg) : INFINITY;
  gsl_sf_result gh;
  if (gsl_sf_gamma_e(0.5 * s->m.dim, &gh) != GSL_SUCCESS) return KS_ENUMERIC;
  st->gamma_gauss = 2.0 * pow(M_PI, 0.5 * s->m.dim) * ge / (gh.val * s->m.dim) *
                    sqrt(a * a + 4.0 * (1.0 - a * a) / M_PI);
  st->lambda_gauss = 0.5 * st->gamma_gauss * s->dg;
  if (a == 1.0) { /* no finite steady state: Delta*_st = 0 */
    st->delta_star_st = 0.0;
    st->T_st = INFINITY;
    st->a2_st = 0.0; /* -B0/B1 at Delta* = 0, alpha = 1 */
    st->gamma = ge * s->pref * sp;
    st->lambda = 0.0;
    return KS_OK;
  }
  double lo = 0.0, hi = 2.0 * s->dg;
  int k = 0;
  while (steady_residual(hi, s) > 0.0 && k++ < 60) hi *= 2.0;
  if (!(steady_residual(lo, s) > 0.0) || !(steady_residual(hi, s) < 0.0)) return KS_ECONV;
  gsl_function F = {steady_residual, s};
  gsl_root_fsolver *rs = gsl_root_fsolver_alloc(gsl_root_fsolver_brent);
  if (!rs) return KS_ENOMEM;
  gsl_root_fsolver_set(rs, &F, lo, hi);
  int status = GSL_CONTINUE;
  double D = s->dg;
  for (int it = 0; it < 200 && status == GSL_CONTINUE; it++) {
    gsl_root_fsolver_iterate(rs);
    D = gsl_root_fsolver_root(rs);
    lo = gsl_root_fsolver_x_lower(rs);
    hi = gsl_root_fsolver_x_upper(rs);
    status = gsl_root_test_interval(lo, hi, 0.0, 1e-15);
  }
  gsl_root_fsolver_free(rs);
  if (status != GSL_SUCCESS) return KS_ECONV;
  coeffs(s, D, NULL, NULL, &B0, &B1);
  st->delta_star_st = D;
  st->T_st = ks_T_from_delta_star(D);
  st->a2_st = -B0 / B1;
  st->gamma = ge * s->pref * (sp * a + 2.0 * (1.0 - st->a2_st / 16.0) * D);
  st->lambda = 0.5 * st->gamma * D;
  return KS_OK;
}

int ks_sonine_steady_state(const ks_sonine *s, ks_sonine_steady *st) {
  if (!s || !st) return KS_EINVAL;
  *st = s->st;
  return KS_OK;
}

/* ---- hydrodynamic curve ------------------------------------------------ */

/* Lower branch: the finite solution at Delta* -> 0 starts on a2_hcs, where
 * the perturbations decay like (Delta*)^P(0) with P(0) < 0. */
static int lower_branch(const ks_sonine *s, const double *dout, int n, double *aout) {
  const double d0 = TABLE_LO_FACTOR * s->dg;
  return integrate_a2(s, d0, s->st.a2_hcs, dout, n, aout);
}

/* Upper branch: started on the nullcline at large Delta*, where it is
 * strongly attracting in the direction of decreasing Delta*. */
static double upper_start(const ks_sonine *s) {
  return fmax(UPPER_START, 50.0 * s->dg);
}
static int upper_branch(const ks_sonine *s, const double *dout, int n, double *aout) {
  const double d0 = upper_start(s);
  return integrate_a2(s, d0, nullcline(s, d0), dout, n, aout);
}

static int build_table(ks_sonine *s) {
  const int has_lower = s->dg > 0.0;
  const int nl = has_lower ? TABLE_N : 0, nu = TABLE_N;
  const int ntot = nl + (has_lower ? 1 : 0) + nu;
  double *u = malloc(sizeof(double) * ntot), *a = malloc(sizeof(double) * ntot);
  double *dd = calloc(TABLE_N, sizeof(double)), *aa = calloc(TABLE_N, sizeof(double));
  int rc = (u && a && dd && aa) ? KS_OK : KS_ENOMEM;
  const double gap = KS_SONINE_GAP;
  int k = 0;
  if (!rc && has_lower) {
    s->d_lo = 10.0 * TABLE_LO_FACTOR * s->dg;
    const double u0 = log(s->d_lo), u1 = log(s->dg * (1.0 - gap));
    for (int i = 0; i < nl; i++) dd[i] = exp(u0 + (u1 - u0) * i / (nl - 1));
    rc = lower_branch(s, dd, nl, aa);
    for (int i = 0; !rc && i < nl; i++, k++) {
      u[k] = log(dd[i]);
      a[k] = aa[i];
    }
    if (!rc) { /* the singular point, on the nullcline */
      double A1, B0, B1;
      coeffs(s, s->dg, NULL, &A1, &B0, &B1);
      u[k] = log(s->dg);
      a[k++] = -B0 / (4.0 * A1 + B1);
    }
    s->a2_lo = s->st.a2_hcs;
  }
  if (!rc) {
    const double dstart = has_lower ? s->dg * (1.0 + gap) : 1e-6;
    s->d_hi = upper_start(s) / 2.0;
    const double u0 = log(s->d_hi), u1 = log(dstart);
    for (int i = 0; i < nu; i++) dd[i] = exp(u0 + (u1 - u0) * i / (nu - 1)); /* decreasing */
    rc = upper_branch(s, dd, nu, aa);
    for (int i = nu - 1; !rc && i >= 0; i--, k++) {
      u[k] = log(dd[i]);
      a[k] = aa[i];
    }
    if (!has_lower) {
      s->d_lo = dstart;
      s->a2_lo = aa[nu - 1];
    }
  }
  if (!rc) {
    s->table = gsl_spline_alloc(gsl_interp_cspline, k);
    if (!s->table || gsl_spline_init(s->table, u, a, k) != GSL_SUCCESS) rc = KS_ENUMERIC;
  }
  free(u);
  free(a);
  free(dd);
  free(aa);
  return rc;
}

int ks_sonine_a2bar(const ks_sonine *s, double D, double *a2) {
  if (!s || !a2 || !(D > 0.0) || !isfinite(D)) return KS_EINVAL;
  if (D <= s->d_lo) *a2 = s->a2_lo;
  else if (D >= s->d_hi) *a2 = nullcline(s, D);
  else if (gsl_spline_eval_e(s->table, log(D), NULL, a2) != GSL_SUCCESS) return KS_ENUMERIC;
  return KS_OK;
}

int ks_sonine_a2bar_curve(const ks_sonine *s, double dmin, double dmax, int n,
                          double *delta_star, double *a2, int *count) {
  if (!s || n < 2 || !(dmin > 0.0) || !(dmax > dmin) || !delta_star || !a2 || !count)
    return KS_EINVAL;
  const double gap = KS_SONINE_GAP, dg = s->dg;
  int k = 0, rc = KS_OK;
  if (dg > 0.0 && dmin < dg * (1.0 - gap)) {
    const double hi = fmin(dmax, dg * (1.0 - gap));
    for (int i = 0; i < n; i++) delta_star[k + i] = dmin + (hi - dmin) * i / (n - 1);
    rc = lower_branch(s, delta_star + k, n, a2 + k);
    k += n;
  }
  if (!rc && dmax > dg * (1.0 + gap) && dmax < upper_start(s)) {
    const double lo = fmax(dmin, dg > 0.0 ? dg * (1.0 + gap) : dmin);
    double *dd = delta_star + k, *aa = a2 + k;
    for (int i = 0; i < n; i++) dd[i] = dmax - (dmax - lo) * i / (n - 1);
    rc = upper_branch(s, dd, n, aa);
    for (int i = 0; i < n / 2; i++) { /* reverse into increasing order */
      double t = dd[i];
      dd[i] = dd[n - 1 - i];
      dd[n - 1 - i] = t;
      t = aa[i];
      aa[i] = aa[n - 1 - i];
      aa[n - 1 - i] = t;
    }
    k += n;
  }
  *count = rc ? 0 : k;
  return rc;
}

int ks_sonine_trajectory(const ks_sonine *s, double d0, double a0, int maxn, double *delta_star,
                         double *a2, int *count) {
  if (!s || !(d0 > 0.0) || !isfinite(a0) || maxn < 2 || !delta_star || !a2 || !count)
    return KS_EINVAL;
  const double gap = KS_SONINE_GAP, dg = s->dg;
  double end;
  if (d0 < dg * (1.0 - gap)) end = dg * (1.0 - gap);
  else if (d0 > dg * (1.0 + gap)) end = dg > 0.0 ? dg * (1.0 + gap) : d0 * 1e-3;
  else return KS_EINVAL; /* starts on the singular point */
  for (int i = 0; i < maxn; i++) delta_star[i] = d0 + (end - d0) * i / (maxn - 1);
  int rc = integrate_a2(s, d0, a0, delta_star, maxn, a2);
  *count = rc ? 0 : maxn;
  return rc;
}

/* ---- T(t) -------------------------------------------------------------- */

typedef struct {
  const ks_sonine *s;
  ks_sonine_closure closure;
} temp_ctx;

/* State y = (ln T, s, a2): dlnT/dt = -g_e zeta* sqrt(2T) (2.11), ds/dt =
 * sqrt(2T) (3.19); for the kinetic closure a2 follows (3.17) with d(Delta*)/dt
 * = g_e zeta*(a2=0)/2, which removes the singular factor 1/A0. */
static int rhs_temp(double t, const double y[], double f[], void *p) {
  (void)t;
  const temp_ctx *c = p;
  const ks_sonine *s = c->s;
  const double T = exp(y[0]), v0 = sqrt(2.0 * T), D = 1.0 / v0, ge = s->m.ge;
  double a2 = 0.0;
  if (c->closure == KS_SONINE_A2_HYDRO) ks_sonine_a2bar(s, D, &a2);
  else if (c->closure == KS_SONINE_A2_KINETIC) a2 = y[2];
  f[0] = -ge * zeta_of(s, D, a2) * v0;
  f[1] = v0;
  if (c->closure == KS_SONINE_A2_KINETIC) {
    double A0, A1, B0, B1;
    coeffs(s, D, &A0, &A1, &B0, &B1);
    f[2] = ge * s->pref / (2.0 * (s->m.dim + 2.0) * D) *
           ((4.0 * A0 + 4.0 * A1 + B1) * y[2] + 4.0 * A0 + B0);
  } else {
    f[2] = 0.0;
  }
  return (isfinite(f[0]) && isfinite(f[2])) ? GSL_SUCCESS : GSL_EBADFUNC;
}

int ks_sonine_temperature(const ks_sonine *s, double T0, ks_sonine_closure closure, double a2_0,
                          const double *t, int nt, double *T, double *s_out, double *a2_out) {
  if (!s || !(T0 > 0.0) || !isfinite(T0) || !t || nt < 1 || !(t[0] >= 0.0) || !isfinite(a2_0))
    return KS_EINVAL;
  if (closure != KS_SONINE_A2_HYDRO && closure != KS_SONINE_A2_ZERO &&
      closure != KS_SONINE_A2_KINETIC)
    return KS_EINVAL;
  for (int i = 1; i < nt; i++)
    if (!(t[i] >= t[i - 1])) return KS_EINVAL;
  temp_ctx c = {s, closure};
  gsl_odeiv2_system sys = {rhs_temp, NULL, 3, &c};
  gsl_odeiv2_driver *drv =
      gsl_odeiv2_driver_alloc_y_new(&sys, gsl_odeiv2_step_rk8pd, 1e-6, 1e-14, 1e-12);
  if (!drv) return KS_ENOMEM;
  gsl_odeiv2_driver_set_nmax(drv, 10000000);
  double tt = 0.0, y[3] = {log(T0), 0.0, closure == KS_SONINE_A2_KINETIC ? a2_0 : 0.0};
  int rc = KS_OK;
  for (int i = 0; i < nt; i++) {
    if (t[i] > tt && gsl_odeiv2_driver_apply(drv, &tt, t[i], y) != GSL_SUCCESS) {
      rc = KS_ENUMERIC;
      break;
    }
    const double Ti = exp(y[0]);
    if (T) T[i] = Ti;
    if (s_out) s_out[i] = y[1];
    if (a2_out) {
      if (closure == KS_SONINE_A2_HYDRO) ks_sonine_a2bar(s, ks_delta_star_from_T(Ti), &a2_out[i]);
      else a2_out[i] = y[2];
    }
  }
  gsl_odeiv2_driver_free(drv);
  return rc;
}

/* ---- lifetime ---------------------------------------------------------- */

int ks_sonine_model_check(const ks_model *m, char *msg, size_t msglen) {
  if (ks_model_check(m, msg, msglen) != KS_OK) return KS_EINVAL;
  if (m->kernel != KS_KERNEL_HARD) {
    if (msg && msglen) snprintf(msg, msglen, "kernel = %d: the Sonine theory is for hard disks/spheres (0)", (int)m->kernel);
    return KS_EINVAL;
  }
  return KS_OK;
}

int ks_sonine_create(const ks_model *m, ks_sonine **out) {
  if (!out) return KS_EINVAL;
  *out = NULL;
  if (ks_sonine_model_check(m, NULL, 0) != KS_OK) return KS_EINVAL;
  ks_sonine *s = calloc(1, sizeof *s);
  if (!s) return KS_ENOMEM;
  s->m = *m;
  s->pref = ks_zeta_prefactor(m->dim);
  s->dg = gauss_steady(m->alpha);
  int rc = solve_steady(s);
  if (!rc) rc = build_table(s);
  if (rc) {
    ks_sonine_free(&s);
    return rc;
  }
  *out = s;
  return KS_OK;
}

void ks_sonine_free(ks_sonine **sp) {
  if (!sp || !*sp) return;
  gsl_spline_free((*sp)->table);
  free(*sp);
  *sp = NULL;
}
