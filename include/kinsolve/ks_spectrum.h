/* ks_spectrum.h — the relaxation spectrum of the steady state: the leading
 * eigenvalues of the linearisation, at the steady state (zeta = 0), of the
 * scaled system (3.5) with Delta* coupled as in (3.19) (ks_solver.h):
 *   d phi/ds = J[phi; Delta*] - (zeta/2) div(c phi),  d(Delta*) / ds = (zeta/2) Delta*.
 * Method (src/app/spectrum.c): ARPACK-ng (dnaupd/dneupd, which = "LM") on
 * the time-tau map exp(tau A) of the linearised flow, A = dF/dy at the
 * steady state; an eigenvalue mu of the map gives lambda = ln(mu)/tau.
 * exp(tau A) v: CVODE (BDF, GMRES) on dv/ds = A v; A v: centred difference
 * of the solver's own right-hand side (ks_solver_rhs).  At alpha = 1
 * (elastic, Delta = 0) the linearisation is that of the elastic Boltzmann
 * operator at the Maxwellian, on phi alone.
 * The hydrodynamic eigenvalue is -lambda of (3.22) (in s); the conserved
 * modes (mass, momentum, <c^2>) are the eigenvalues 0 whose eigenvectors
 * overlap the collision invariants 1, c, c^2. */
#ifndef KS_SPECTRUM_H
#define KS_SPECTRUM_H

#include <stddef.h>

#include "kinsolve/ks_model.h"
#include "kinsolve/ks_solver.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Edge absorber rate for spectra (ks_solver_options.absorb): the absorber
 * has modes of its own, localised by the edge layer, that decay at ~0.176 K
 * (measured, alpha = 0.8, N = 32-48): K = 1 (the solver's default) puts
 * them below the hydrodynamic rate; K = 20 moves them to ~3.5. */
#define KS_SPECTRUM_ABSORB 20.0

typedef enum {
  KS_MODE_CONSERVED = 0,    /* eigenvalue 0, eigenvector overlaps 1, c or c^2 */
  KS_MODE_HYDRODYNAMIC = 1, /* the temperature mode: largest Delta* content */
  KS_MODE_KINETIC = 2
} ks_mode_kind;
const char *ks_mode_kind_name(int kind);

typedef struct ks_spectrum_options {
  int nev;          /* eigenvalues wanted besides the conserved ones (default 6) */
  int ncv;          /* Arnoldi vectors (0 = auto: max(2 k + 1, k + 16), k = nev + conserved) */
  double tau;       /* time of the map exp(tau A), in s (default 2) */
  double tol;       /* ARPACK tolerance on the Ritz values of the map (default 1e-12) */
  int maxiter;      /* ARPACK restarts (default 300) */
  double rtol;      /* CVODE relative tolerance of the linearised flow (default 1e-10) */
  double fd_eps;    /* relative step of the centred difference (default 1e-5) */
  int symmetry;     /* sector: KS_SYM_NONE = all perturbations; KS_SYM_REFLECT /
                       KS_SYM_FULL = perturbations invariant under that group (needed
                       with a symmetry-reduced operator, which sees only P v) */
  double absorb_rate; /* absorber rate frozen at its steady value (the run's
                       absorb at zeta = 0); < 0: the run's rule (default -1) */
  void (*progress)(void *user, long matvecs, double elapsed); /* may be NULL */
  void *user;
} ks_spectrum_options;
void ks_spectrum_options_default(ks_spectrum_options *o);
int ks_spectrum_options_check(const ks_spectrum_options *o, char *msg, size_t msglen);

typedef struct ks_spectrum_mode {
  double re, im;            /* lambda = ln(mu)/tau */
  double mu_re, mu_im;      /* eigenvalue of exp(tau A) */
  double residual;          /* ||P A v - lambda v|| / ||v|| (A v computed afresh; P the
                               sector's projection, identity without symmetry) */
  double leak;              /* ||(1 - P) A v|| / ||A v||: how far A leaves the sector */
  double overlap;           /* max_k |<psi_k, v_phi>| / (||psi_k|| ||v_phi||), psi = 1, c_i, c^2 */
  double temperature_weight; /* |dD|/D_st / (|dD|/D_st + ||v_phi||/||phi_st||) */
  int kind;                 /* ks_mode_kind */
} ks_spectrum_mode;

typedef struct ks_spectrum_result {
  int nmodes;
  ks_spectrum_mode *modes; /* sorted by re, largest (slowest) first */
  double *vre, *vim;       /* eigenvectors: nmodes x nvec, unit 2-norm */
  size_t nvec;             /* n^d + 1 (phi, Delta*); n^d when elastic */
  int elastic;
  int hydro;               /* index of the hydrodynamic mode, -1 if none */
  int first_kinetic;       /* index of the slowest kinetic mode, -1 if none */
  int nconserved;          /* expected: 2 + d (no symmetry) or 2 (reflect/full) */
  long matvecs, rhs_evals;
  int arpack_restarts, nconv, arpack_info;
  double zeta_st;           /* zeta of the state linearised about (0 if steady; at alpha = 1
                              the truncated operator's energy error at the Maxwellian) */
  double fd_check;         /* |A v (eps) - A v (eps/10)| / |A v| on the slowest non-conserved vector */
  double wall;
} ks_spectrum_result;

/* Spectrum of the linearisation at the state (phi_st, delta_star_st) on the
 * solver's grid (S configured as for the run: options, absorber, symmetry).
 * The state must be steady (ks_steady_solve), or, with elastic = 1 (alpha =
 * 1, hcs), the Maxwellian.  The absorber rate is frozen at its steady value
 * (the rule's kink at zeta = 0).  msg names what failed. */
int ks_spectrum_compute(ks_solver *S, const double *phi_st, double delta_star_st, int elastic,
                        const ks_spectrum_options *o, ks_spectrum_result *r, char *msg,
                        size_t msglen);
void ks_spectrum_result_free(ks_spectrum_result *r);

/* The state to linearise about: a solver for (m, g, so) started from a
 * Gaussian at the Sonine T_st and solved by KINSOL (ko; NULL = defaults);
 * alpha = 1: the Maxwellian of the elastic gas (hcs forced on, no solve).
 * *out (the solver, at that state), *phi (n^d values, malloc'ed) and
 * *delta_star on success; msg says what failed. */
int ks_spectrum_steady(const ks_model *m, const ks_grid *g, const ks_solver_options *so,
                       const ks_steady_options *ko, ks_solver **out, double **phi,
                       double *delta_star, char *msg, size_t msglen);

/* Radial (angular) average of a grid function v (n^d) over nbins shells of
 * width L/nbins: r[i], f[i], count[i] (may be NULL). */
int ks_spectrum_radial(const ks_grid *g, const double *v, int nbins, double *r, double *f,
                       long *count);

/* Files of one spectrum in dir: spectrum.tsv (rank re im mu_re mu_im residual
 * overlap temperature_weight kind) and, for the first nvec_files modes,
 * mode_K_grid.tsv (c_x c_y [c_z] re im) and mode_K_radial.tsv (c re im
 * npoints), K = rank.  Each file atomic, header lines from `header`. */
int ks_spectrum_write(const char *dir, const ks_grid *g, const ks_spectrum_result *r,
                      int nvec_files, const char *header);

/* The solver options a spectrum uses on grid g (kinsolve spectrum and
 * kinsolve figures): BDF, rtol 1e-10, atol 1e-13 for the steady solve,
 * absorber KS_SPECTRUM_ABSORB, symmetry auto, one thread. */
void ks_spectrum_solver_defaults(const ks_grid *g, ks_solver_options *so);

/* ---- the spectrum against alpha (kinsolve spectrum --alphas, kinsolve figures) ---- */
/* One row of the scan: decay rates -Re lambda (s units); -999 = absent. */
typedef struct ks_spectrum_alpha_row {
  double alpha, T_st, lambda_3_22, lambda_3_24; /* T_st: KINSOL on the grid; (3.22), (3.24) */
  double hydro_rate, hydro_residual, kinetic1_rate, gap; /* gap = kinetic1 - hydro */
} ks_spectrum_alpha_row;
typedef struct ks_spectrum_scan_options {
  const double *alphas; /* nalphas values in (0, 1) */
  int nalphas;
  const char *header;   /* header lines of the TSV (command line, version); may be NULL */
  int progress;         /* 1: a progress line per alpha on stderr */
  /* called after each alpha with its row and spectrum (may be NULL) */
  void (*each)(void *user, const ks_spectrum_alpha_row *row, const ks_spectrum_result *r);
  void *user;
} ks_spectrum_scan_options;
/* For each alpha: the steady state (ks_spectrum_steady with m, g, so, ko at
 * that alpha) and its spectrum (o), one row of dir/spectrum_alpha.tsv
 * (alpha T_st lambda_3_22 lambda_3_24 hydro_rate hydro_residual
 * kinetic1_rate gap rate_1..rate_nev: the non-conserved rates, slowest
 * first) and then the figure dir/spectrum_alpha.png
 * (ks_spectrum_alpha_figure).  png gets the figure's path, or "" when
 * gnuplot is missing.  msg names the alpha and what failed. */
int ks_spectrum_scan(const ks_model *m, const ks_grid *g, const ks_solver_options *so,
                     const ks_steady_options *ko, const ks_spectrum_options *o,
                     const ks_spectrum_scan_options *sc, const char *dir, char *png, size_t pnglen,
                     char *msg, size_t msglen);
/* The figure of a spectrum_alpha.tsv with nrates rate columns: every
 * non-conserved rate (grey), the hydrodynamic rate, the first kinetic rate,
 * (3.22) and (3.24) against alpha, log scale.  KS_EUNSUPPORTED without
 * gnuplot (ks_plot_png). */
int ks_spectrum_alpha_figure(const char *tsv, const char *png, int dim, int n, int nrates);
#ifdef __cplusplus
}
#endif
#endif
