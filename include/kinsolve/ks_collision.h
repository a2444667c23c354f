/* ks_collision.h — fast Fourier-spectral collision operator n*J_B[phi] of
 * eq. (3.7) for the Delta collision rule (2.1)-(2.2), d = 2 and 3, on a
 * uniform periodic velocity grid (FFTW).  Also the grid helpers shared by the
 * spectral solver.  Method and truncation rules: see src/core/collision.c and
 * docs/operator.md.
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
 * (d = 3); chosen by the Gaussian benchmark (docs/operator.md). */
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

/* Symmetry groups of the grid (signed axis permutations; the periodic index
 * j maps to (n - j) mod n under c_i -> -c_i).  Order: 1, 2^d, 2^d d!. */
typedef enum {
  KS_SYM_AUTO = 0,    /* operator: none; solver/CLI: from the initial state */
  KS_SYM_NONE = 1,
  KS_SYM_REFLECT = 2, /* c_i -> -c_i (order 4 in 2D, 8 in 3D) */
  KS_SYM_FULL = 3     /* reflections and axis permutations (8, 48) */
} ks_symmetry;

/* Direction sets of the n-quadrature. */
typedef enum {
  KS_DIRS_AUTO = 0,    /* = KS_DIRS_PRODUCT */
  KS_DIRS_PRODUCT = 1, /* d = 2: angles 2 pi k/M; d = 3: Gauss-Legendre x azimuth 2 pi j/nphi */
  KS_DIRS_OFFSET = 2,  /* the same shifted by half a step in angle (azimuth): no direction on a
                          mirror line, all D4 orbits of size 8 in 2D */
  KS_DIRS_LEBEDEV = 3  /* d = 3: Lebedev-Laikov rule with >= n_dirs points (6 .. 86) */
} ks_dir_set;

/* "auto" | "none" | "reflect" | "full" (NULL for other values). */
const char *ks_symmetry_name(int sym);
/* Parses the names above; KS_EINVAL otherwise. */
int ks_symmetry_parse(const char *s, int *sym);
/* "product" | "offset" | "lebedev"; parse accepts also "auto". */
const char *ks_dir_set_name(int set);
int ks_dir_set_parse(const char *s, int *set);
/* Elements of a group as signed permutations, (g c)_a = sign[a] c_{perm[a]};
 * returns their number (<= 48). */
int ks_symmetry_elements(int dim, int sym, int perm[48][3], int sign[48][3]);
/* Index of the image of grid point i (row-major) under the element
 * (perm, sign) of ks_symmetry_elements: axis a of the image takes index
 * j[perm[a]], mirrored (n - j) mod n where sign[a] < 0. */
size_t ks_grid_symmetry_image(const ks_grid *g, const int perm[3], const int sign[3], size_t i);
/* max over g in sym of max_c |phi(g c) - phi(c)| / max|phi| on the grid
 * (0 for KS_SYM_NONE/AUTO). */
double ks_grid_asymmetry(const ks_grid *g, const double *phi, int sym);
/* The largest group whose asymmetry is <= tol (tol <= 0: 1e-12);
 * asym_reflect / asym_full (may be NULL) receive the measured values. */
int ks_grid_symmetry_detect(const ks_grid *g, const double *phi, double tol,
                            double *asym_reflect, double *asym_full);
/* Exact group of a built-in initial state (gauss, square: full; bigauss:
 * full if all temperatures are equal, else reflect); KS_SYM_AUTO for file:
 * (measure the data). */
int ks_init_symmetry(const ks_init *init, int dim);
/* Resolves a requested group for the data phi (init may be NULL):
 * KS_SYM_AUTO -> the exact group of a built-in init, else the detected one
 * (tol 1e-12); an explicit group is checked (built-in: exactly, data: to
 * 1e-12).  *group = the group to use; *asym = the measured asymmetry of the
 * requested group (0 when exact).  KS_EINVAL if the data lack it. */
int ks_symmetry_resolve(const ks_grid *g, const ks_init *init, const double *phi, int requested,
                        int *group, double *asym);

/* Lebedev-Laikov rule with npts points (6, 14, 26, 38, 50, 86): unit
 * vectors xyz[3 i ..] and weights w[i] summing to 1.  Returns the exact
 * polynomial degree (3, 5, 7, 9, 11, 15) or a negative error code.  The
 * largest supported rule with at most npts points is used when npts is
 * not one of the sizes; *used = its size. */
int ks_lebedev_rule(int npts, double *xyz, double *w, int *used);
/* The rule size chosen for a request of n points (smallest >= n, or 86). */
int ks_lebedev_size(int n);

/* Options; 0 means "choose automatically" (ks_collision_options_default
 * fills in the benchmark-chosen values). */
/* Default R_perp / R in d = 3 (the middle of the 0.93-0.95 optimum of the
 * Gaussian moment errors at N = 32..48, docs/operator.md). */
#define KS_COLLISION_RPERP_3D 0.94

typedef struct ks_collision_options {
  int n_dirs;          /* directions n on the full S^{d-1}; 0 = auto (24 for
                          d = 2, 72 for d = 3).  d = 2: rounded up to a
                          multiple of 4; d = 3: nt x nphi Gauss-Legendre x
                          azimuth points, nt even ~ sqrt(n_dirs/2), nphi a
                          multiple of 4 ~ 2 nt; see dir_set (actual count:
                          get_options) */
  int n_rank;          /* terms of the low-rank expansion of the inelastic
                          r-coupling (alpha < 1); 0 = auto */
  double R;            /* truncation radius of g (<= 0: auto, from L) */
  double R_perp;       /* radius of the cylinder across n, |g_perp| <= R_perp
                          (<= 0: R for d = 2, KS_COLLISION_RPERP_3D R for
                          d = 3) */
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
  int symmetry;        /* ks_symmetry the caller asserts phi has (AUTO = none
                          here).  The operator then evaluates one direction per
                          orbit of the largest subgroup H of it that maps the
                          direction set to itself and averages over H; it
                          computes J[P phi] with P the average over H, which
                          equals J[phi] for H-invariant phi */
  int dir_set;         /* ks_dir_set */
} ks_collision_options;

void ks_collision_options_default(const ks_grid *g, ks_collision_options *o);

typedef struct ks_collision ks_collision;

/* KS_OK if ks_collision_create accepts (grid, model, o) as far as their values
 * go (o = NULL: the defaults); else KS_EINVAL (KS_EUNSUPPORTED for a kernel
 * the model cannot have) with the field and its value in msg. */
int ks_collision_options_check(const ks_grid *grid, const ks_model *model, const ks_collision_options *o,
                               char *msg, size_t msglen);

/* Creates plans and work buffers (all allocation happens here).
 * model->kernel selects hard spheres or the Maxwell validation kernel. */
int ks_collision_create(const ks_grid *grid, const ks_model *model,
                        const ks_collision_options *opt, ks_collision **out);
/* Bytes ks_collision_create would allocate at its peak (tables, work
 * buffers per thread, low-rank factors), without allocating them: it
 * computes the direction set, the symmetry reduction and the rank (an SVD
 * with at most ~10 MB of scratch), so it takes milliseconds to a second.  Same
 * argument checks as create. */
int ks_collision_memory_estimate(const ks_grid *grid, const ks_model *model,
                                 const ks_collision_options *opt, size_t *bytes);
/* J = n* J_B[phi] times model->ge, for Delta* = delta_star >= 0.
 * phi and J may not alias.  No allocation.  Not reentrant: one apply at a
 * time per operator (it owns its work buffers); use one operator per thread
 * for concurrent applies. */
int ks_collision_apply(ks_collision *op, const double *phi, double delta_star,
                       double *J);
/* Frozen weights of the conservative correction: with w != NULL (n^d
 * values, kept by the caller while set) the correction J += |w| (l0 + l.c)
 * uses |w| instead of |phi|, which makes J exactly bilinear in phi (for
 * linearisations about w; ks_solver_rhs).  NULL restores |phi|. */
int ks_collision_set_weights(ks_collision *op, const double *w);
/* Number of FFTs one apply executes and the time of one c2r transform as
 * last measured by ks_collision_time_fft (0 before); either pointer may be
 * NULL. */
int ks_collision_fft_stats(const ks_collision *op, int *ffts_per_apply,
                           double *sec_per_fft);
/* Times `repeat` (>= 1; 0 = 7) c2r transforms of the size used in apply
 * and stores their median (for the FFT lower bound of the benchmark).
 * Overwrites work buffers only; not concurrently with apply. */
int ks_collision_time_fft(ks_collision *op, int repeat, double *sec_per_fft);
/* The group in use (ks_symmetry; KS_SYM_REFLECT also when H lies strictly
 * between reflections and full), its order |H| and the number of
 * fundamental directions evaluated (= all directions for KS_SYM_NONE);
 * pointers may be NULL. */
int ks_collision_symmetry(const ks_collision *op, int *group, int *order, int *fund_dirs);
/* The options actually in use (after auto choices). */
void ks_collision_get_options(const ks_collision *op, ks_collision_options *o);
void ks_collision_free(ks_collision **op);

#ifdef __cplusplus
}
#endif
#endif
