/* coldstart.c — cold starts by a DSMC hand-off (ks_coldstart.h); the
 * measurements behind the defaults are in docs/coldstart.md. */
#include "kinsolve/ks_coldstart.h"

#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_io.h"

#include <gsl/gsl_sf_bessel.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void ks_coldstart_options_default(ks_coldstart_options *o) {
  memset(o, 0, sizeof *o);
  o->model = ks_model_default();
  o->T0 = 0.01;
  o->tmax = 4.0;
  o->nout = 40;
  o->handoff_dstar = 0.3;
  o->handoff_a2 = 0.5;
  o->particles = 1000;
  o->runs = 8000;
  o->pilot_runs = 200;
  o->seed = 7000001;
  o->hist_bins = 2000;
  o->kernel_h = 2.0;
  o->tail_warn = KS_SOLVER_TAIL_WARN;
  o->drop_max = 1e-5;
  o->core_max = 1e-3;
  o->match_a3 = 1;
  o->steady_tol = 0;
  o->s_max = 1e5;
}

void ks_coldstart_result_free(ks_coldstart_result *r) {
  if (!r) return;
  double **p[] = {&r->t, &r->s, &r->T, &r->T_se, &r->a2, &r->a2_se, &r->a3, &r->delta_star,
                  &r->zeta_star, &r->tail, &r->mass_err, &r->mom_err, &r->m2_err};
  for (size_t i = 0; i < sizeof p / sizeof *p; i++) {
    free(*p[i]);
    *p[i] = NULL;
  }
  free(r->source);
  r->source = NULL;
}

/* Ring of unit mass at radius r convolved with a Gaussian of width sig,
 * at distance rho from the origin. */
static double ring_kernel(int d, double rho, double r, double sig) {
  const double s2 = sig * sig, x = rho * r / s2, dm = rho - r;
  if (d == 2) return exp(-0.5 * dm * dm / s2) * gsl_sf_bessel_I0_scaled(x) / (2.0 * M_PI * s2);
  const double pre = pow(2.0 * M_PI * s2, -1.5);
  if (x < 1e-8) return pre * exp(-0.5 * (rho * rho + r * r) / s2);
  const double dp = rho + r;
  return pre * (exp(-0.5 * dm * dm / s2) - exp(-0.5 * dp * dp / s2)) / (2.0 * x);
}

/* Gaussian elimination with partial pivoting, n <= 4 (A, b overwritten). */
static int solve_n(int n, double A[4][4], double b[4], double x[4]) {
  for (int c = 0; c < n; c++) {
    int p = c;
    for (int r = c + 1; r < n; r++)
      if (fabs(A[r][c]) > fabs(A[p][c])) p = r;
    if (!(fabs(A[p][c]) > 0)) return KS_ENUMERIC;
    for (int k = 0; k < n; k++) {
      double t = A[c][k];
      A[c][k] = A[p][k];
      A[p][k] = t;
    }
    double t = b[c];
    b[c] = b[p];
    b[p] = t;
    for (int r = c + 1; r < n; r++) {
      double f = A[r][c] / A[c][c];
      for (int k = c; k < n; k++) A[r][k] -= f * A[c][k];
      b[r] -= f * b[c];
    }
  }
  for (int c = n - 1; c >= 0; c--) {
    double s = b[c];
    for (int k = c + 1; k < n; k++) s -= A[c][k] * x[k];
    x[c] = s / A[c][c];
  }
  return KS_OK;
}

int ks_coldstart_phi_from_hist(const ks_grid *g, const double *hist, int nb, double cmax,
                               double rmax, double sigma, double samples, double a2_target,
                               double a3_target, double *phi, double *dropped) {
  if (!g || !hist || nb < 1 || !(cmax > 0) || !(sigma > 0) || !phi || ks_grid_check(g))
    return KS_EINVAL;
  const int d = g->dim, n = g->n;
  const size_t np = ks_grid_size(g);
  const double w = cmax / nb;
  double m0 = 0, drop = 0;
  int kmax = 0;
  for (int k = 0; k < nb; k++) {
    const double r = (k + 0.5) * w, m = hist[k] * w;
    if (!(m >= 0) || !isfinite(m)) return KS_EINVAL;
    if (r > rmax) {
      drop += m;
      continue;
    }
    m0 += m;
    if (m > 0) kmax = k + 1;
  }
  if (dropped) *dropped = drop;
  if (!(m0 > 0)) return KS_EINVAL;
  double *sg = malloc((size_t)nb * sizeof *sg), *c2 = malloc(np * sizeof *c2),
         *b = malloc(4 * np * sizeof *b);
  if (!sg || !c2 || !b) {
    free(sg);
    free(c2);
    free(b);
    return KS_ENOMEM;
  }
  /* Kernel widths: sigma in the bulk; where few samples lie within sigma
   * (the tails), wide enough to hold ~200 of them (from a pilot
   * estimate of the density at r_k), at most 4 sigma. */
  const double vd = d == 2 ? M_PI : 4.0 * M_PI / 3.0;
  double m2 = 0, s2 = 0;
  for (int k = 0; k < kmax; k++) {
    const double rk = (k + 0.5) * w, m = hist[k] * w;
    sg[k] = sigma;
    if (samples > 0 && m > 0) {
      double f = 0;
      for (int j = 0; j < kmax; j++) {
        const double rj = (j + 0.5) * w;
        if (fabs(rk - rj) <= 6 * sigma) f += hist[j] * w * ring_kernel(d, rk, rj, sigma);
      }
      const double cnt = samples * f / m0 * vd * pow(sigma, d);
      if (cnt > 0 && cnt < 200.0) sg[k] = sigma * fmin(pow(200.0 / cnt, 1.0 / d), 4.0);
      else if (!(cnt > 0)) sg[k] = 4.0 * sigma;
    }
    m2 += m * rk * rk;
    s2 += m * sg[k] * sg[k];
  }
  m2 /= m0;
  s2 /= m0;
  /* the convolution adds d sigma_k^2 to <c^2>; the bin centres are scaled by lam */
  const double lam2 = (0.5 * d - d * s2) / m2;
  int rc = lam2 > 0 ? KS_OK : KS_EINVAL;
  const double lam = sqrt(fmax(lam2, 0));
  for (size_t i = 0; !rc && i < np; i++) {
    size_t q = i;
    double s = 0;
    for (int k = 0; k < d; k++, q /= (size_t)n) {
      double c = ks_grid_coord(g, (int)(q % (size_t)n));
      s += c * c;
    }
    c2[i] = s;
    const double rho = sqrt(s);
    double f = 0;
    for (int k = 0; k < kmax; k++) {
      const double r = lam * (k + 0.5) * w, m = hist[k] * w;
      if (m == 0 || fabs(rho - r) > 9.0 * sg[k]) continue;
      f += m * ring_kernel(d, rho, r, sg[k]);
    }
    phi[i] = f / m0;
    const double g0 = pow(M_PI, -0.5 * d) * exp(-s);
    b[i] = g0;
    b[np + i] = s * g0;
    b[2 * np + i] = s * s * g0;
    b[3 * np + i] = s * s * s * g0;
  }
  if (!rc) {
    /* (mu + beta c^2 + gamma c^4 [+ delta c^6]) M0: mass 1, <c^2> = d/2,
       a2 (and a3) = target */
    ks_grid_moments mf, mb[4];
    ks_grid_moments_of(g, phi, &mf);
    for (int j = 0; j < 4; j++) ks_grid_moments_of(g, b + j * np, &mb[j]);
    const int nm = isfinite(a3_target) ? 4 : 3;
    const double a2t = isfinite(a2_target) ? a2_target : ks_a2_from_raw(d, mf.m2 / mf.mass, mf.m4 / mf.mass);
    const double m4t = (1.0 + a2t) * d * (d + 2) / 4.0;
    /* <c^6> = d(d+2)(d+4)/8 (1 + 3 a2 - a3) (ks_model.h) */
    const double m6t = d * (d + 2) * (d + 4) / 8.0 * (1.0 + 3.0 * a2t - a3_target);
    double A[4][4], rhs[4] = {1.0 - mf.mass, 0.5 * d - mf.m2, m4t - mf.m4, m6t - mf.m6}, x[4];
    for (int j = 0; j < nm; j++) {
      A[0][j] = mb[j].mass;
      A[1][j] = mb[j].m2;
      A[2][j] = mb[j].m4;
      A[3][j] = mb[j].m6;
    }
    rc = solve_n(nm, A, rhs, x);
    if (!rc)
      for (size_t i = 0; i < np; i++)
        for (int j = 0; j < nm; j++) phi[i] += x[j] * b[j * np + i];
  }
  free(sg);
  free(c2);
  free(b);
  return rc;
}

static int alloc_result(ks_coldstart_result *r, int nt) {
  memset(r, 0, sizeof *r);
  r->nt = nt;
  double **p[] = {&r->t, &r->s, &r->T, &r->T_se, &r->a2, &r->a2_se, &r->a3, &r->delta_star,
                  &r->zeta_star, &r->tail, &r->mass_err, &r->mom_err, &r->m2_err};
  int bad = 0;
  for (size_t i = 0; i < sizeof p / sizeof *p; i++) bad |= !(*p[i] = calloc((size_t)nt, sizeof(double)));
  bad |= !(r->source = calloc((size_t)nt, sizeof(int)));
  if (bad) {
    ks_coldstart_result_free(r);
    return KS_ENOMEM;
  }
  return KS_OK;
}

static void solver_row(ks_coldstart_result *r, int k, const ks_solver_state *st, double t_off,
                       double s_off) {
  r->t[k] = st->t + t_off;
  r->s[k] = st->s + s_off;
  r->T[k] = st->T;
  r->a2[k] = st->a2;
  r->a3[k] = st->a3;
  r->delta_star[k] = st->delta_star;
  r->zeta_star[k] = st->zeta_star;
  r->tail[k] = st->tail_mass;
  r->mass_err[k] = st->mass_err;
  r->mom_err[k] = st->mom_err;
  r->m2_err[k] = st->m2_err;
  r->source[k] = 1;
  r->tail_max = fmax(r->tail_max, st->tail_mass);
  r->mass_err_max = fmax(r->mass_err_max, fabs(st->mass_err));
}

/* DSMC ensemble to t_k = k tmax/nout for k <= kh (histograms at every time). */
static int run_dsmc(const ks_coldstart_options *o, long runs, uint64_t seed, int kh, double cmax,
                    ks_dsmc **h, const ks_dsmc_results **res, char *msg, size_t len) {
  ks_dsmc_options d = ks_dsmc_options_default();
  d.model = o->model;
  d.particles = o->particles;
  d.runs = runs;
  d.seed = seed;
  d.threads = o->threads;
  d.tmax = o->tmax * kh / o->nout;
  d.nout = kh;
  d.T0 = o->T0;
  d.hist_bins = o->hist_bins;
  d.hist_cmax = cmax;
  int rc = ks_dsmc_create(&d, h, msg, len);
  if (!rc) rc = ks_dsmc_run(*h, res, NULL, NULL);
  return rc;
}

/* mass of the histogram beyond r0 */
static double hist_beyond(const double *hist, int nb, double cmax, double r0) {
  double w = cmax / nb, m = 0;
  for (int k = 0; k < nb; k++)
    if ((k + 0.5) * w > r0) m += hist[k] * w;
  return m;
}

int ks_coldstart_run(const ks_coldstart_options *o, ks_coldstart_result *r) {
  const double w0 = ks_wall_seconds();
  int rc = alloc_result(r, o->nout + 1);
  if (rc) return rc;
  const int d = o->model.dim;
  r->grid.dim = d;
  r->grid.n = o->grid > 0 ? o->grid : (d == 2 ? 64 : 48);
  /* 3D: the operator's box (1.28 sqrt(N)) is too coarse for the 2-cell
     hand-off kernel (sigma <= 0.5); the isotropic hand-off state fits in
     L = 6 (cell 0.25 at N = 48; docs/coldstart.md, 3D) */
  r->grid.L = o->L > 0 ? o->L
                       : (d == 2 ? ks_solver_default_L(d, r->grid.n) : fmax(6.0, r->grid.n / 8.0));
  r->status = KS_OK;
  ks_solver_options so;
  ks_solver_options_default(&r->grid, &so);
  so.method = KS_SOLVER_BDF;
  so.threads = o->threads;
  if (o->rtol > 0) so.rtol = o->rtol;
  /* the rows are at fixed times: the solver must not stop early at its own
     steady test; the continuation below tests |zeta| itself */
  so.steady_tol = 0;
  so.s_max = o->s_max > 0 ? o->s_max : 1e5;
  const double dstar0 = ks_delta_star_from_T(o->T0);
  const double rmax = so.absorb_r * r->grid.L, cmax = sqrt((double)d) * r->grid.L;
  ks_solver *sv = NULL;
  ks_dsmc *h = NULL;
  const ks_dsmc_results *res = NULL;
  double t_off = 0, s_off = 0;
  int k0 = 0;
  char msg[256] = "";
  rc = ks_solver_create(&r->grid, &o->model, &so, &sv);
  if (rc) {
    snprintf(r->reason, sizeof r->reason, "solver creation failed (%s)", ks_strerror(rc));
    goto done;
  }
  if (dstar0 <= o->handoff_dstar) { /* resolved from t = 0: the solver alone */
    ks_init gi = {.kind = KS_INIT_GAUSS};
    rc = ks_solver_init(sv, &gi, o->T0);
    if (rc) {
      snprintf(r->reason, sizeof r->reason, "initial state: %s", ks_solver_error(sv));
      goto done;
    }
    snprintf(r->log, sizeof r->log,
             "no hand-off: Delta*_0 = %.6g <= %.6g, the solver alone from t = 0 on grid L = %.6g, N = %d",
             dstar0, o->handoff_dstar, r->grid.L, r->grid.n);
  } else {
    /* pilot: the first output time where the state is resolvable */
    double w1 = ks_wall_seconds();
    rc = run_dsmc(o, o->pilot_runs, o->seed + 1, o->nout, cmax, &h, &res, msg, sizeof msg);
    if (rc) {
      snprintf(r->reason, sizeof r->reason, "pilot DSMC failed: %s (%s)", msg, ks_strerror(rc));
      goto done;
    }
    /* never-collided core: a particle at rest collides at beta_d g_e <|v|>,
       <|v|> = sqrt(2T) Gamma((d+1)/2)/Gamma(d/2) (Maxwellian estimate) */
    const double vm = d == 2 ? 0.5 * sqrt(M_PI) : 2.0 / sqrt(M_PI);
    const double bd = ks_half_sphere_cos_integral(d) * o->model.ge, dt = o->tmax / o->nout;
    double I = 0, core = 1;
    /* strongly inelastic gases stop above handoff_dstar (alpha = 0.5:
       Delta*_st = 0.37): then hand off within 15 % of where the pilot ends */
    const double dh = fmax(o->handoff_dstar, 1.15 * res->delta_star[o->nout]);
    r->dstar_h = dh;
    int kh = -1;
    for (int k = 1; k <= o->nout && kh < 0; k++) {
      I += 0.5 * dt * bd * vm * (sqrt(2 * res->T[k - 1]) + sqrt(2 * res->T[k]));
      core = exp(-I);
      if (res->delta_star[k] <= dh && fabs(res->a2[k]) <= o->handoff_a2 &&
          core <= o->core_max &&
          hist_beyond(res->hist + (size_t)k * res->hist_bins, res->hist_bins, cmax, rmax) <=
              o->drop_max)
        kh = k;
    }
    r->core = core;
    ks_dsmc_free(&h);
    if (kh < 0 || kh >= o->nout) {
      rc = KS_EDOMAIN;
      snprintf(r->reason, sizeof r->reason,
               "cold start T0 = %g: the DSMC state does not reach Delta* <= %g, |a2| <= %g, core "
               "<= %g before t = %g, so the grid solver (L = %g, N = %d) cannot take over; use "
               "kinsolve dsmc",
               o->T0, dh, o->handoff_a2, o->core_max, o->tmax, r->grid.L, r->grid.n);
      goto done;
    }
    /* the hand-off ensemble (other seed) to t_h */
    rc = run_dsmc(o, o->runs, o->seed, kh, cmax, &h, &res, msg, sizeof msg);
    if (rc) {
      snprintf(r->reason, sizeof r->reason, "hand-off DSMC failed: %s (%s)", msg, ks_strerror(rc));
      goto done;
    }
    r->wall_dsmc = ks_wall_seconds() - w1;
    for (int k = 0; k <= kh; k++) {
      r->t[k] = o->tmax * k / o->nout;
      r->s[k] = res->s[k];
      r->T[k] = res->T[k];
      r->T_se[k] = res->T_se[k];
      r->a2[k] = res->a2[k];
      r->a2_se[k] = res->a2_se[k];
      r->a3[k] = res->a3[k];
      r->delta_star[k] = res->delta_star[k];
      r->source[k] = 0;
    }
    r->nrows = kh + 1;
    const double *hk = res->hist + (size_t)kh * res->hist_bins;
    const size_t np = ks_grid_size(&r->grid);
    double *phi = malloc(np * sizeof *phi);
    if (!phi) {
      rc = KS_ENOMEM;
      goto done;
    }
    r->kernel_sigma = o->kernel_h * 2.0 * r->grid.L / r->grid.n;
    if (r->kernel_sigma > 0.5) { /* it would blur more than a third of <c^2> */
      free(phi);
      rc = KS_EINVAL;
      snprintf(r->reason, sizeof r->reason,
               "grid too coarse for the hand-off: kernel width %g cells = %.3g > 0.5 thermal "
               "units (L = %g, N = %d); use a finer grid or a narrower kernel",
               o->kernel_h, r->kernel_sigma, r->grid.L, r->grid.n);
      goto done;
    }
    rc = ks_coldstart_phi_from_hist(&r->grid, hk, res->hist_bins, cmax, rmax, r->kernel_sigma,
                                    o->kde_adapt ? (double)o->particles * (double)o->runs : 0.0, res->a2[kh],
                                    o->match_a3 ? res->a3[kh] : NAN, phi, &r->dropped_mass);
    if (!rc && r->dropped_mass > o->drop_max) rc = KS_EDOMAIN;
    if (!rc) rc = ks_solver_set_state(sv, phi, res->T[kh]);
    free(phi);
    if (rc) {
      snprintf(r->reason, sizeof r->reason,
               "hand-off at t = %g failed (%s; DSMC mass beyond %.3g L: %.3g)", r->t[kh],
               ks_strerror(rc), so.absorb_r, r->dropped_mass);
      goto done;
    }
    ks_solver_state st;
    ks_solver_get_state(sv, &st);
    r->handoff = 1;
    r->t_h = r->t[kh];
    r->T_h = res->T[kh];
    r->a2_h_dsmc = res->a2[kh];
    r->a2_h_grid = st.a2;
    r->a3_h_dsmc = res->a3[kh];
    r->a3_h_grid = st.a3;
    r->jump_mass = fabs(st.mass_err);
    r->jump_mom = st.mom_err;
    r->jump_m2 = fabs(st.m2_err);
    t_off = r->t_h;
    s_off = res->s[kh];
    k0 = kh + 1;
    snprintf(r->log, sizeof r->log,
             "handoff t=%.17g old=dsmc(N=%ld,R=%ld,seed=%llu) new=grid(L=%.17g,N=%d) T=%.17g dstar_h=%.4g "
             "a2_dsmc=%.6g a2_grid=%.6g a3_dsmc=%.6g a3_grid=%.6g core=%.2g kernel_sigma=%.4g dropped_mass=%.3g dmass=%.2g "
             "dmom=%.2g dm2=%.2g",
             r->t_h, o->particles, o->runs, (unsigned long long)o->seed, r->grid.L, r->grid.n,
             r->T_h, r->dstar_h, r->a2_h_dsmc, r->a2_h_grid, r->a3_h_dsmc, r->a3_h_grid, r->core, r->kernel_sigma, r->dropped_mass, r->jump_mass,
             r->jump_mom, r->jump_m2);
    ks_dsmc_free(&h);
  }
  {
    const double w2 = ks_wall_seconds();
    for (int k = k0; k <= o->nout; k++) {
      ks_solver_state st;
      ks_solver_stop why;
      if (k > 0) {
        rc = ks_solver_advance_t(sv, o->tmax * k / o->nout - t_off, &why);
        if (rc) {
          snprintf(r->reason, sizeof r->reason, "solver failed before t = %g: %s",
                   o->tmax * k / o->nout, ks_solver_error(sv));
          break;
        }
      }
      ks_solver_get_state(sv, &st);
      solver_row(r, k, &st, t_off, s_off);
      r->nrows = k + 1;
      if (o->tail_warn > 0 && st.tail_mass > o->tail_warn) {
        rc = KS_EDOMAIN;
        snprintf(r->reason, sizeof r->reason,
                 "not resolved: mass %.2e near the box edge at t = %g (limit %.1e; grid L = %g, "
                 "N = %d): the box is too small for this state; a larger --grid (L grows with N) may resolve it",
                 st.tail_mass, r->t[k], o->tail_warn, r->grid.L, r->grid.n);
        break;
      }
    }
    /* continuation to the steady state: rows every 2 in s, not stored
       (the result keeps the last one), the edge mass checked at each */
    for (double sv_s = 0; !rc && r->nrows == r->nt && o->steady_tol > 0;) {
      ks_solver_state st;
      ks_solver_get_state(sv, &st);
      r->t_st = st.t + t_off;
      r->s_st = st.s + s_off;
      r->T_st = st.T;
      r->a2_st = st.a2;
      r->zeta_st = st.zeta;
      r->mass_err_st = st.mass_err;
      r->mom_err_st = st.mom_err;
      r->mass_err_max = fmax(r->mass_err_max, fabs(st.mass_err));
      r->tail_max = fmax(r->tail_max, st.tail_mass);
      if (o->tail_warn > 0 && st.tail_mass > o->tail_warn) {
        rc = KS_EDOMAIN;
        snprintf(r->reason, sizeof r->reason,
                 "not resolved: mass %.2e near the box edge at s = %g on the way to the steady "
                 "state (limit %.1e; grid L = %g, N = %d)",
                 st.tail_mass, r->s_st, o->tail_warn, r->grid.L, r->grid.n);
        break;
      }
      if (!(st.T > 0) || !isfinite(st.T)) {
        rc = KS_ENUMERIC;
        snprintf(r->reason, sizeof r->reason, "non-finite state at s = %g", r->s_st);
        break;
      }
      if (fabs(st.zeta) < o->steady_tol) {
        r->steady = 1;
        break;
      }
      sv_s = st.s;
      if (sv_s >= so.s_max) {
        rc = KS_ECONV;
        snprintf(r->reason, sizeof r->reason,
                 "steady state not reached by s = %g (|dlnT/ds| = %.3g > %.3g)", r->s_st,
                 fabs(st.zeta), o->steady_tol);
        break;
      }
      ks_solver_stop why;
      rc = ks_solver_advance_s(sv, fmin(sv_s + 2.0, so.s_max), &why);
      if (rc)
        snprintf(r->reason, sizeof r->reason, "solver failed after s = %g: %s", r->s_st,
                 ks_solver_error(sv));
    }
    r->wall_solver = ks_wall_seconds() - w2;
    ks_solver_stats ss;
    ks_solver_get_stats(sv, &ss);
    r->rhs_evals = ss.rhs_evals;
  }
done:
  ks_dsmc_free(&h);
  ks_solver_free(&sv);
  r->status = rc;
  r->wall = ks_wall_seconds() - w0;
  return rc;
}

int ks_coldstart_write_tsv(const ks_coldstart_options *o, const ks_coldstart_result *r,
                           const char *path, const char *extra_comment) {
  static const char *const names[] = {"t", "s", "T", "T_se", "a2", "a2_se", "a3", "Delta_star",
                                      "zeta_star", "tail_mass", "mass_err", "mom_err", "m2_err",
                                      "source"};
  char head[3000];
  int len = snprintf(
      head, sizeof head,
      "kinsolve coldstart: dim=%d alpha=%.17g ge=%.17g init=gauss T0=%.17g tmax=%.17g nout=%d "
      "grid=%d L=%.17g handoff_dstar=%.6g handoff_a2=%.6g\n"
      "%s\n"
      "%s"
      "source: 0 = the hand-off DSMC's ensemble value, 1 = the spectral solver; T_se, a2_se are "
      "DSMC standard errors (0 on solver rows)%s%s",
      o->model.dim, o->model.alpha, o->model.ge, o->T0, o->tmax, o->nout, r->grid.n, r->grid.L,
      o->handoff_dstar, o->handoff_a2, r->log,
      r->handoff ? "COUPLED TO DSMC: rows up to the hand-off time are DSMC, and the solver starts "
                   "from that DSMC state, so this answer is not independent of DSMC up to the "
                   "hand-off time; compare it only with DSMC of other seeds\n"
                 : "",
      extra_comment ? "\n" : "", extra_comment ? extra_comment : "");
  if (len < 0 || (size_t)len >= sizeof head) return KS_EINVAL;
  if (o->steady_tol > 0 && r->steady) {
    int l2 = snprintf(head + len, sizeof head - (size_t)len,
                      "\nsteady (|dlnT/ds| < %.3g): t=%.17g s=%.17g T_st=%.17g a2_st=%.17g "
                      "zeta=%.3g mass_err=%.3g mom_err=%.3g max|mass_err|=%.3g",
                      o->steady_tol, r->t_st, r->s_st, r->T_st, r->a2_st, r->zeta_st,
                      r->mass_err_st, r->mom_err_st, r->mass_err_max);
    if (l2 < 0 || (size_t)l2 >= sizeof head - (size_t)len) return KS_EINVAL;
  }
  ks_tsv *t = NULL;
  int rc = ks_tsv_open(&t, path, 14, names, head);
  for (int k = 0; !rc && k < r->nrows; k++) {
    double v[14] = {r->t[k],          r->s[k],        r->T[k],         r->T_se[k],
                    r->a2[k],         r->a2_se[k],    r->a3[k],        r->delta_star[k],
                    r->zeta_star[k],  r->tail[k],     r->mass_err[k],  r->mom_err[k],
                    r->m2_err[k],     r->source[k]};
    rc = ks_tsv_row(t, v);
  }
  if (!rc) rc = ks_tsv_finish(t, r->status ? r->reason : NULL);
  ks_tsv_free(&t);
  return rc;
}
