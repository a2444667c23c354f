/* ks_sonine.h — the paper's closed-form theory in the first Sonine
 * approximation (Sec. III and Appendix):
 *   zeta*(alpha, Delta*, a2)            (3.14)
 *   A0, A1, B0, B1                      (A1)-(A4)
 *   d a2 / d Delta*                     (3.17)
 *   steady state: zeta* = 0 with B0 + B1 a2 = 0; Gaussian-only Delta*_st
 *   hydrodynamic curve abar2(Delta*) on both branches
 *   trajectories a2(Delta*) from any (Delta*_0, a2_0)            (Fig. 1)
 *   T(t) from (2.11) with (3.14), with abar2 or with a2 = 0  (Figs. 2, 3)
 *   gamma, lambda (3.21)-(3.22) and the Gaussian gamma (3.24).
 * Units as in ks_model.h; s is the time of (3.19), ds/dt = v0/l = 1/Delta*
 * (no g_e), so that dT/ds = -g_e zeta* T (3.18).  zeta* here is the
 * Boltzmann value of (3.14); the Enskog factor enters the time scales. */
#ifndef KS_SONINE_H
#define KS_SONINE_H

#include "kinsolve/ks_model.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- closed forms: plain functions of (alpha, Delta*, d), no workspace ---- */

/* zeta*(alpha, Delta*, a2) of (3.14), linear in a2 (Boltzmann value, no g_e). */
double ks_sonine_zeta(double alpha, double delta_star, int dim, double a2);
/* A0, A1, B0, B1 of (A1)-(A4); any output may be NULL. */
void ks_sonine_coeffs(double alpha, double delta_star, int dim, double *A0, double *A1,
                      double *B0, double *B1);
double ks_sonine_A0(double alpha, double delta_star, int dim); /* (A1) */
double ks_sonine_A1(double alpha, double delta_star, int dim); /* (A2) */
double ks_sonine_B0(double alpha, double delta_star, int dim); /* (A3) */
double ks_sonine_B1(double alpha, double delta_star, int dim); /* (A4) */
/* Right-hand side d a2 / d Delta* of (3.17). */
double ks_sonine_da2(double alpha, double delta_star, int dim, double a2);

/* ---- workspace: steady state, tabulated curve, integrations ---- */

typedef struct ks_sonine ks_sonine;

/* ks_model_check plus kernel = HARD; msg names the field and value. */
int ks_sonine_model_check(const ks_model *m, char *msg, size_t msglen);
/* Creates a Sonine workspace for the model (refused as by
 * ks_sonine_model_check, which gives the message). */
int ks_sonine_create(const ks_model *m, ks_sonine **out);
void ks_sonine_free(ks_sonine **s);

typedef struct ks_sonine_steady {
  double delta_star_st;       /* zeta*(D, a2) = 0 with B0(D) + B1(D) a2 = 0 */
  double T_st;                /* 1 / (2 Delta*_st^2) */
  double a2_st;
  double delta_star_st_gauss; /* zeta*(D, 0) = 0: the singular point of (3.17) */
  double T_st_gauss;
  double gamma;               /* (3.21), g_e included */
  double gamma_gauss;         /* (3.24): a2_st = 0 and Gaussian Delta*_st */
  double lambda;              /* (3.22), gamma Delta*_st / 2 */
  double lambda_gauss;
  double a2_hcs;              /* Delta* -> 0 limit of abar2 */
} ks_sonine_steady;

/* For alpha = 1 the steady state is Delta*_st = 0 (T_st = +inf). */
int ks_sonine_steady_state(const ks_sonine *s, ks_sonine_steady *st);

/* Hydrodynamic curve abar2(Delta*): the solution of (3.17) finite at
 * Delta* -> 0 (lower branch, Delta* < Delta*_g) and the attractor of the
 * solutions started at large Delta* (upper branch).  Both branches end on
 * the nullcline at the singular point Delta*_g, where the curve takes the
 * value -B0/(4 A1 + B1); the workspace tabulates the branches at creation
 * (integrated with a stiff GSL stepper) and interpolates in ln Delta*, so
 * this is cheap and defined for every Delta* > 0 (constant a2_hcs below
 * the table, the large-Delta* nullcline above it). */
int ks_sonine_a2bar(const ks_sonine *s, double delta_star, double *a2);

/* Sampled hydrodynamic curve, directly from the ODE (no interpolation):
 * n points per branch, uniform in Delta* on (dmin, Delta*_g) and
 * (Delta*_g, dmax), each branch stopped KS_SONINE_GAP (relative) short of
 * the singular point Delta*_g.  Arrays of length 2n; *count receives the
 * number written, ordered by Delta*. */
#define KS_SONINE_GAP 1e-3
int ks_sonine_a2bar_curve(const ks_sonine *s, double dmin, double dmax, int n, double *delta_star,
                          double *a2, int *count);

/* Trajectory of (3.17) from (d0, a0) in the direction physical time runs
 * (increasing Delta* below the steady state, decreasing above), stopped
 * before the singular point.  Writes up to maxn points (Delta*, a2);
 * *count gets the number written. */
int ks_sonine_trajectory(const ks_sonine *s, double d0, double a0, int maxn,
                         double *delta_star, double *a2, int *count);

/* a2 closure used in T(t). */
typedef enum {
  KS_SONINE_A2_HYDRO = 0, /* abar2(Delta*): the paper's theory, Fig. 2 */
  KS_SONINE_A2_ZERO = 1,  /* a2 = 0: Fig. 3 */
  KS_SONINE_A2_KINETIC = 2 /* a2(t) from (3.17) in time, from a2(0) = a2_0 */
} ks_sonine_closure;

/* T(t_i) and s(t_i) for increasing times t[0..nt-1] (t[0] >= 0) from
 * T(0) = T0; also a2 along the way (any output array may be NULL). */
int ks_sonine_temperature(const ks_sonine *s, double T0, ks_sonine_closure closure,
                          double a2_0, const double *t, int nt, double *T, double *s_out,
                          double *a2_out);

#ifdef __cplusplus
}
#endif
#endif
