/* ks_collision.h — fast Fourier-spectral collision operator n*J_B[phi] of
 * eq. (3.7) for the Delta collision rule (2.1)-(2.2), d = 2 and 3, on a
 * uniform periodic velocity grid (FFTW).  Also the grid helpers shared by the
 * spectral solver.  Method and truncation rules: see src/collision.c.
 *
 * Grid: n^dim points c_j = -L + j h, h = 2L/n, row-major (last index
 * fastest).  Arrays passed in/out are plain double arrays of ks_grid_size().
 *
 * Domain rule (see src/collision.c): with R = 2S (S = support radius of phi)
 * aliasing needs L >= (1+sqrt 2) S, the default R = 2L/(1+sqrt 2); the
 * post-collision shift Delta* n must also stay inside: L >= S + Delta* + ~S/2,
 * i.e. raise L (and N) for large Delta*.  ks_grid_default_L is tuned for
 * <c^2> = d/2 and moderate Delta* (Gaussian moments at N = 64 stay at
 * 1e-11 up to Delta* = 4). */
#ifndef KS_COLLISION_H
#define KS_COLLISION_H

#include <stddef.h>

#include "kinsolve/ks_model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ks_grid {
  int dim;  /* 2 or 3 */
  int n;    /* points per axis (even, >= 8) */
  double L; /* half-width of the box [-L, L)^dim */
} ks_grid;

/* n^dim. */
size_t ks_grid_size(const ks_grid *g);
/* h^dim, the quadrature weight of one grid cell. */
double ks_grid_cell(const ks_grid *g);
/* Checks dim, n, L; KS_EINVAL if invalid. */
int ks_grid_check(const ks_grid *g);
/* Half-width L that balances truncation and resolution errors for a
 * unit-temperature state (<c^2> = d/2): 1.15 sqrt(n) (d = 2), 1.28 sqrt(n)
 * (d = 3); chosen by the Gaussian benchmark (data/bench/operator_README.md). */
double ks_grid_default_L(int dim, int n);
/* Grid coordinate c_j = -L + j h. */
double ks_grid_coord(const ks_grid *g, int j);
/* Fills phi with the initial state (gauss/square/bigauss), normalised to unit
 * mass on the grid; KS_EUNSUPPORTED for file:, KS_EINVAL on bad input. */
int ks_grid_fill_init(const ks_grid *g, const ks_init *init, double *phi);

/* Grid integrals (h^dim sums) of f times 1, c (vector), c^2, c^4, c^6, c_x^2. */
typedef struct ks_grid_moments {
  double mass, mom[3], m2, m4, m6, mxx;
} ks_grid_moments;
void ks_grid_moments_of(const ks_grid *g, const double *f, ks_grid_moments *out);

/* Options; 0 means "choose automatically" (ks_collision_options_default
 * fills in the benchmark-chosen values). */
typedef struct ks_collision_options {
  int n_dirs;          /* directions n on the full S^{d-1}; 0 = auto (24 for
                          d = 2, 72 for d = 3).  d = 2: rounded up to a
                          multiple of 4; d = 3: nt x nphi Gauss-Legendre x
                          azimuth points, nt even ~ sqrt(n_dirs/2), nphi a
                          multiple of 4 ~ 2 nt (actual count: get_options) */
  int n_rank;          /* terms of the low-rank expansion of the inelastic
                          r-coupling (alpha < 1); 0 = auto */
  double R;            /* truncation radius of g (<= 0: auto, from L) */
  int threads;         /* OpenMP threads over directions (+ FFTW threads for
                          transforms >= 32768 points); 0 = 1 */
  unsigned fftw_flags; /* planner flags; 0 = FFTW_MEASURE */
  int conservative;    /* 1 (default): mass+momentum least-squares correction;
                          -1: off (0 = default) */
  int n_radial;        /* Gauss-Legendre nodes in r (and |g_perp|) behind the
                          low-rank factors; 0 = auto */
  double lr_tol;       /* relative singular-value cut of the low-rank
                          expansion when n_rank = 0; 0 = auto
                          (1e-7 for d = 2, 1e-4 for d = 3) */
  int lr_weight;       /* 1: SVD weighted with the pair density e^{-r^2/4} and
                          spectrum e^{-y^2/4} of a unit-temperature state
                          (lower rank, assumes phi not much narrower than
                          e^{-2c^2}; inaccurate for rough states such as
                          "square"); -1: unweighted (robust); 0 = default (-1) */
} ks_collision_options;

void ks_collision_options_default(const ks_grid *g, ks_collision_options *o);

typedef struct ks_collision ks_collision;

/* Creates plans and work buffers (all allocation happens here).
 * model->kernel selects hard spheres or the Maxwell validation kernel. */
int ks_collision_create(const ks_grid *grid, const ks_model *model,
                        const ks_collision_options *opt, ks_collision **out);
/* J = n* J_B[phi] times model->ge, for Delta* = delta_star >= 0.
 * phi and J may not alias.  No allocation.  Not reentrant: one apply at a
 * time per operator (it owns its work buffers); use one operator per thread
 * for concurrent applies. */
int ks_collision_apply(ks_collision *op, const double *phi, double delta_star,
                       double *J);
/* Number of FFTs one apply executes and the measured time of one (for the
 * FFT lower bound of the benchmark); either pointer may be NULL. */
int ks_collision_fft_stats(const ks_collision *op, int *ffts_per_apply,
                           double *sec_per_fft);
/* The options actually in use (after auto choices). */
void ks_collision_get_options(const ks_collision *op, ks_collision_options *o);
void ks_collision_free(ks_collision **op);

#ifdef __cplusplus
}
#endif
#endif
