/* ks_model.h — the model definition shared by every kinsolve module:
 * status codes, units, the Delta collision rule (2.1)-(2.2) and its energy
 * change (2.3), and the moment definitions a2 (3.11) and a3.
 *
 * Units (everywhere in kinsolve): m = 1, Delta = 1, so temperatures are in
 * units of m Delta^2 and speeds in units of Delta.  Scaled velocity
 * c = v / v0 with v0 = sqrt(2T/m); Delta* = Delta / v0 = 1/sqrt(2T) (2.15).
 * Time t is in units of l/Delta with l = 1/(n sigma^{d-1}); the collision
 * rate is multiplied by the Enskog factor g_e.  The collision-counting time
 * s of (3.19) obeys ds/dt = v0 / l = 1 / Delta* in these units (no g_e;
 * dT/ds = -g_e zeta* T, eq. 3.18).  */
#ifndef KS_MODEL_H
#define KS_MODEL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Status codes returned by every library function (0 is success). */
enum ks_status {
  KS_OK = 0,
  KS_EINVAL = 1,      /* invalid argument */
  KS_ENOMEM = 2,      /* allocation failed */
  KS_EIO = 3,         /* file or process I/O failed */
  KS_ENUMERIC = 4,    /* NaN/Inf or a numerical failure */
  KS_ECONV = 5,       /* an iteration did not converge */
  KS_EUNSUPPORTED = 6, /* valid request that this build cannot do */
  KS_EDOMAIN = 7,      /* the velocity box is too small for the distribution */
  KS_ESTOPPED = 8      /* stopped on request: an observer or check function asked
                          (e.g. on SIGINT); results so far are kept */
};
const char *ks_strerror(int status);

/* Error model (every module): functions return a status; a function that
 * validates input without a handle (ks_*_check, parsers, loaders) writes
 * into msg (may be NULL) one line naming the field and its value, e.g.
 * "alpha = 1.5: must be 0 < alpha <= 1"; a handle keeps the last such
 * message of its own calls (ks_solver_error, ks_dsmc_error).  Messages
 * name library fields, never command-line flags. */
#define KS_MSG_MAX 512

/* Monotonic wall-clock and process CPU time in seconds (timings). */
double ks_wall_seconds(void);
double ks_cpu_seconds(void);

/* Collision kernel: hard disks/spheres, rate theta(g.n)(g.n) (the paper);
 * or "Maxwell", rate theta(g.n)(g.n)/|g| (validation only). */
typedef enum { KS_KERNEL_HARD = 0, KS_KERNEL_MAXWELL = 1 } ks_kernel;

#define KS_DIM_MIN 2
#define KS_DIM_MAX 3

typedef struct ks_model {
  int dim;          /* d in {2, 3} */
  double alpha;     /* restitution, 0 < alpha <= 1 */
  double ge;        /* Enskog factor g_e > 0 (1 = Boltzmann) */
  ks_kernel kernel; /* KS_KERNEL_HARD unless validating */
} ks_model;

/* Default model: d = 2, alpha = 0.8, g_e = 1, hard disks. */
ks_model ks_model_default(void);
/* Checks ranges (dim 2..3, 0 < alpha <= 1, 0 < ge <= 1e6, kernel); on
 * failure msg names the field and value (may be NULL). */
#define KS_GE_MAX 1e6
int ks_model_check(const ks_model *m, char *msg, size_t msglen);

/* 2^{3/2} pi^{(d-1)/2} / (Gamma(d/2) d), the prefactor of (3.14). */
double ks_zeta_prefactor(int dim);
/* Area of the unit sphere S^{d-1}: 2 pi^{d/2}/Gamma(d/2). */
double ks_sphere_area(int dim);
/* int_{g.n>0} (ghat.n) dn over S^{d-1}: 2 (d=2), pi (d=3). */
double ks_half_sphere_cos_integral(int dim);

/* Delta* <-> T (m = Delta = 1). */
double ks_delta_star_from_T(double T);
double ks_T_from_delta_star(double delta_star);

/* The Delta collision rule (2.1)-(2.2), applied in place to v1, v2 (length
 * dim):  v1' = v1 - (1+alpha)/2 (v12.n) n + delta n,  v2' = v2 + ... - delta n,
 * with n = sigma-hat of (2.1): the unit vector FROM the centre of particle 2
 * TO particle 1.  SIGN CONVENTION: a pair collides only when approaching,
 * v12.n < 0; afterwards v12'.n = -alpha v12.n + 2 delta > 0 (separating) and
 * the energy change is (2.3) with g_n = v12.n < 0.  Equivalently, in the
 * kinetic-equation convention of (3.6)-(3.7) with sigma = -n and
 * g.sigma > 0: c1' = c1 - [(1+alpha)/2 (g.sigma) + delta] sigma.
 * `delta` is Delta in the velocity units used (1 physical, Delta* scaled). */
void ks_collide(int dim, double alpha, double delta, double *v1, double *v2,
                const double *n);
/* Energy change e'_12 - e_12 of (2.3) with m = 1, given g_n = v12.n (< 0 for
 * a colliding pair in the convention of ks_collide). */
double ks_collision_energy_change(double alpha, double delta, double g_n);

/* Moments.  With raw moments m2 = <v^2>, m4 = <v^4>, m6 = <v^6> of a
 * distribution with zero mean velocity (any velocity units):
 *   a2 = d m4 / ((d+2) m2^2) - 1                                  (3.11)
 *   a3 = 1 + 3 a2 - d^2 m6 / ((d+2)(d+4) m2^3)
 * the latter from <c^6> = d(d+2)(d+4)/8 (1 + 3 a2 - a3) with the Sonine
 * polynomials (3.10).  In scaled units <c^2> = d/2. */
double ks_a2_from_raw(int dim, double m2, double m4);
double ks_a3_from_raw(int dim, double m2, double m4, double m6);
/* Sonine polynomial S^(j)(x), x = c^2, of (3.10). */
double ks_sonine_poly(int dim, int j, double x);

/* Initial velocity distributions, shared by the spectral solver and DSMC,
 * in scaled velocity c (unit mass, <c^2> = d/2):
 *   gauss            phi = pi^{-d/2} exp(-c^2)
 *   square           uniform in [-a, a]^d with a = sqrt(3/2)
 *   bigauss:TX,TY[,TZ]  phi ~ exp(-c_x^2/TX - c_y^2/TY [- c_z^2/TZ]), with
 *                    TZ = TY in 3D when omitted; rescaled so TX+TY(+TZ) = d
 *   sonine:A2        phi = pi^{-d/2} exp(-c^2) [1 + A2 S^(2)(c^2)] (S^(2) of
 *                    (3.10)): a2 = A2 exactly; 0 <= A2 <= 4/(d+2), the range
 *                    where phi >= 0 (min S^(2) = -(d+2)/4; for A2 < 0 phi is
 *                    negative at large c)
 *   file:PATH        (solver only) a TSV of grid values, see the solver. */
typedef enum {
  KS_INIT_GAUSS = 0,
  KS_INIT_SQUARE = 1,
  KS_INIT_BIGAUSS = 2,
  KS_INIT_FILE = 3,
  KS_INIT_SONINE = 4
} ks_init_kind;

#define KS_INIT_PATH_MAX 1024
typedef struct ks_init {
  ks_init_kind kind;
  double temp[3];              /* bigauss axis temperatures (after rescaling) */
  char path[KS_INIT_PATH_MAX]; /* file: */
  double a2;                   /* sonine: the coefficient A2 (= a2 of the state) */
} ks_init;
/* Largest A2 of sonine:A2 for which phi >= 0: 4/(d+2). */
double ks_init_sonine_a2_max(int dim);

/* Parses "gauss", "square", "bigauss:TX,TY[,TZ]", "sonine:A2" or "file:PATH" for
 * dimension dim; rescales bigauss temperatures to sum to dim. */
int ks_init_parse(const char *spec, int dim, ks_init *out, char *msg, size_t msglen);
/* Exact a2 (3.11) of an initial state: 0 (gauss), -6/(5(d+2)) (square),
 * (2 sum T_i^2 + d^2)/(d(d+2)) - 1 (bigauss), A2 (sonine); NaN for file:. */
double ks_init_a2(const ks_init *init, int dim);
/* Half-width of the square state: sqrt(3/2). */
double ks_init_square_halfwidth(void);

/* Library and dependency versions, e.g. for --version and file headers. */
const char *ks_version(void);
/* Writes "kinsolve X; SUNDIALS a; FFTW b; GSL c" into buf. */
int ks_version_full(char *buf, size_t len);

#ifdef __cplusplus
}
#endif
#endif
