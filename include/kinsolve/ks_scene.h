/* ks_scene.h — scenes: one run configuration (model, initial states, which
 * modules run, what they output, figures, tolerances), from a key = value
 * file or a built-in paper figure, and the runner that carries it out with
 * the three independent modules side by side.
 *
 * File format: one "key = value" per line; '#' starts a comment; blank
 * lines are ignored; unknown keys, repeated single-valued keys and bad
 * values are errors reported as "FILE:LINE: key 'k': ...valid range...".
 * ks_scene_keys_help() lists every key with its range and default. */
#ifndef KS_SCENE_H
#define KS_SCENE_H

#include <stddef.h>
#include <stdint.h>

#include "kinsolve/ks_model.h"
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"

#ifdef __cplusplus
extern "C" {
#endif

#define KS_SCENE_MAX_STATES 16
#define KS_SCENE_PATH_MAX 1024

/* modules */
#define KS_SCENE_SOLVER 1u
#define KS_SCENE_SONINE 2u
#define KS_SCENE_DSMC 4u
/* observables beyond T(t) (always computed) */
#define KS_OBS_A2 1u
#define KS_OBS_A3 2u
#define KS_OBS_SNAPSHOTS 4u
#define KS_OBS_HIST 8u
/* Sonine closures */
#define KS_SONINE_HYDRO_BIT 1u
#define KS_SONINE_A2ZERO_BIT 2u
#define KS_SONINE_KINETIC_BIT 4u

typedef enum {
  KS_FIG_NONE = 0,
  KS_FIG_TEMPERATURE = 1, /* T(t): Figs. 2 and 3 */
  KS_FIG_A2_DELTA = 2     /* a2 against Delta*: Figs. 1 and 4 */
} ks_scene_figure;

typedef struct ks_scene_state {
  ks_init init;
  char init_spec[64]; /* as written, e.g. "bigauss:1.5,0.5" */
  double T0;
} ks_scene_state;

typedef struct ks_scene {
  char name[64];
  ks_model model;
  int n_states;
  ks_scene_state states[KS_SCENE_MAX_STATES];
  double tmax;         /* output times t_k = k tmax/(nout-1), k < nout */
  int nout;
  unsigned modules;    /* KS_SCENE_* bits */
  unsigned observables;
  unsigned closures;   /* KS_SONINE_*_BIT */
  /* solver */
  int grid;
  double L;            /* half-width of the velocity box; 0: ks_solver_default_L */
  double rtol, atol;
  int threads;         /* 0: all cores */
  /* DSMC */
  long particles, runs;
  uint64_t seed;
  int hist_bins;
  char dsmc_data[KS_SCENE_PATH_MAX]; /* "": run DSMC; else read DIR/dsmc_<label>.tsv */
  /* figure */
  ks_scene_figure figure;
  int symmetry;            /* solver.symmetry: ks_symmetry (KS_SYM_AUTO = 0) */
  int logy;
  double xrange[2], yrange[2]; /* lo == hi: automatic */
  int translate_sonine;        /* Fig. 4: Sonine curve shifted onto the DSMC steady point */
  /* comparison */
  double sigma;        /* pass if |solver - DSMC| <= sigma se + solver bound + finite-N allowance */
  double finite_n_T;   /* allowance c_T |T| / N for DSMC's O(1/N) bias of T (measured, see README) */
  double finite_n_a2;  /* allowance c_a2 / N for the bias of a2 */
  char out[KS_SCENE_PATH_MAX];
  char command[KS_SCENE_PATH_MAX]; /* the command that ran it (recorded in file headers; not a key) */
  int quiet;           /* no progress line on stderr (not a key) */
} ks_scene;

/* Defaults of every key (ks_scene_keys_help shows them). */
void ks_scene_defaults(ks_scene *sc);
/* Built-in scenes: "default", "fig1", "fig2", "fig3", "fig4". */
int ks_scene_builtin(const char *name, ks_scene *sc);
/* Names of the built-in scenes, NULL-terminated. */
const char *const *ks_scene_builtin_names(void);
/* Parses text (origin names it in messages).  On error msg holds
 * "ORIGIN:LINE: ..." and KS_EINVAL is returned. */
int ks_scene_parse(const char *text, const char *origin, ks_scene *sc, char *msg, size_t msglen);
int ks_scene_parse_file(const char *path, ks_scene *sc, char *msg, size_t msglen);
/* Checks the composed scene through the modules' own checks
 * (ks_solver_options_check, ks_dsmc_options_check); ks_scene_parse calls
 * it, and so should a caller after ks_scene_set overrides. */
int ks_scene_check(const ks_scene *sc, char *msg, size_t msglen);
/* Applies one "KEY=VALUE" override.  The first "state=..." replaces the
 * scene's states (tracked through *states_reset, start it at 0); later
 * ones append.  "dim=..." keeps the states and re-reads them. */
int ks_scene_set(ks_scene *sc, const char *assignment, int *states_reset, char *msg, size_t msglen);
/* Canonical key = value text of a scene (parses back to the same scene).
 * Returns the length that was needed (like snprintf). */
int ks_scene_format(const ks_scene *sc, char *buf, size_t len);
/* One line per key: name, range, default, meaning. */
const char *ks_scene_keys_help(void);

/* ---- running a scene ------------------------------------------------- */

typedef struct ks_scene_state_result {
  char label[96];        /* e.g. "gauss_T200": the stem of the state's files */
  double delta_star0, a2_0;
  /* values at the last output time (NaN where the module did not run) */
  double T_sonine, T_solver, a2_solver, T_dsmc, T_dsmc_se, a2_dsmc, a2_dsmc_se;
  double solver_bound_T;   /* two-grid error estimate of the solver's T (max over t) */
  double solver_bound_a2;
  double max_z_T, max_z_a2; /* max over t of |solver - DSMC| / se */
  int pass;                 /* -1: not compared */
  double wall_sonine, wall_solver, wall_dsmc;
  long rhs_evals;
  long particles, runs;    /* DSMC sizes used (run or stored) */
} ks_scene_state_result;

typedef struct ks_scene_result {
  int n_states;
  ks_scene_state_result st[KS_SCENE_MAX_STATES];
  int compared, pass;    /* any state compared; all compared states pass */
  double wall_total;
  char figure[KS_SCENE_PATH_MAX + 256]; /* PNG written ("" if none) */
} ks_scene_result;

/* Progress and summary lines (stderr in the CLI); may be NULL. */
typedef void (*ks_scene_log_fn)(const char *line, void *user);

/* Runs the scene: for every state, the requested modules, each writing
 * <module>_<label>.tsv into sc->out (created), then the figure, the
 * comparison (compare.tsv, when both solver and DSMC run) and scene.txt
 * (the canonical scene).  Modules run independently; only this runner puts
 * their numbers side by side. */
int ks_scene_run(const ks_scene *sc, ks_scene_result *res, ks_scene_log_fn log, void *user,
                 char *msg, size_t msglen);

/* Reruns the solver for a DSMC file written by a scene (its "# scene: "
 * header lines give the scene) at the file's output times, with a two-grid
 * error bound; writes solver_<label>.tsv and compare_<label>.tsv (per time:
 * values, standard errors and z = |solver - DSMC|/se) into out.  res->pass
 * says whether |solver - DSMC| <= sigma se + bound held for T and a2 at
 * every time.  threads > 0 overrides the scene's thread count. */
int ks_scene_compare_file(const char *dsmc_path, const char *out, int threads, ks_scene_result *res,
                          ks_scene_log_fn log, void *user, char *msg, size_t msglen);

/* ---- steady states and lambda across alpha (README table) ------------ */

typedef struct ks_steady_table_options {
  int dim, grid;
  double L;             /* 0: ks_solver_default_L */
  long particles, runs; /* DSMC sizes (default 4000 x 250: small finite-N bias) */
  uint64_t seed;
  int threads;          /* 0: all cores */
  unsigned modules;     /* KS_SCENE_* bits */
  double T0_factor;     /* both solver and DSMC start from a Gaussian at
                           T0_factor * T_st(Sonine) (default 1.3) */
  double window_hi;     /* DSMC lambda fit: samples with |T - T_st|/T_st
                           <= window_hi onwards (default 0.05, measured on the
                           solver's own curve, see src/table.c) */
  int fit_order;        /* 1: T_st + A e^{-lambda s}; 2: + B e^{-2 lambda s}, the
                           leading nonlinear term (default 1) */
  int batches;          /* DSMC ensemble split into this many independent
                           batches for the jackknife error (default 10) */
  const char *curves_dir; /* non-NULL: write relax_{solver,dsmc}_<alpha>.tsv there */
  int quiet;            /* no progress line on stderr */
  const char *command;  /* command line for the curve files' headers (may be NULL) */
} ks_steady_table_options;
void ks_steady_table_options_default(ks_steady_table_options *o);

typedef struct ks_steady_row {
  double alpha;
  double son_delta_star, son_T, son_a2, son_lambda, son_lambda_gauss;
  double sol_delta_star, sol_T, sol_T_err, sol_a2, sol_a3, sol_lambda, sol_lambda_err, sol_zeta_end,
      sol_wall;
  double sol_lambda_tfit; /* the DSMC fit procedure applied to the solver's T(s):
                             its difference to sol_lambda is that window's bias */
  double sol_zeta_floor;  /* |zeta| the solver settles at (numerical floor) */
  int sol_fit_points;
  long sol_rhs;
  double mc_delta_star, mc_T, mc_T_se, mc_a2, mc_a2_se, mc_lambda, mc_lambda_se, mc_wall,
      mc_collisions;
  double mc_lambda_jk_se;  /* jackknife over the independent batches */
  double mc_lambda_fit_se; /* from the chi^2 curvature, inflated by chi^2/dof when > 1 */
  double mc_chi2_dof, mc_T_fit; /* fit quality; T_st from the joint fit */
  int mc_fit_points;
} ks_steady_row;

/* For each alpha: the Sonine steady state and lambda (3.22); the solver
 * relaxed from a Gaussian at T0_factor T_st (Sonine) to s = 25/lambda, lambda
 * from the linear-regime decay of zeta(s) (window 300 zeta_floor < |zeta| <
 * 1e-3 lambda); DSMC from the same start in independent batches, plateau
 * averages, and a joint weighted fit T(s) = T_st + A exp(-lambda s) over the
 * samples from |T - T_st|/T_st <= window_hi on, with the larger of the
 * jackknife and the chi^2 error.  Details in src/table.c. */
int ks_steady_table(const double *alphas, int n, const ks_steady_table_options *o, ks_steady_row *rows,
                    ks_scene_log_fn log, void *user, char *msg, size_t msglen);


/* ---- kinsolve solve: relaxation runs from several T0 (src/app/solve.c) ---- */

typedef struct ks_solve_config {
  ks_model model;
  ks_grid grid;
  ks_solver_options so; /* threads: ignored (split from `threads`) */
  ks_init init;
  const double *T0;     /* nT0 initial temperatures, 1e-6..1e8 */
  int nT0;
  const double *times;  /* rows at these physical times (ntimes > 0), else every ds in s */
  int ntimes;
  double ds;
  const double *snaps;  /* snapshot times */
  int nsnaps;
  int strict;           /* tail mass above KS_SOLVER_TAIL_WARN fails the run */
  int plot;             /* temperature.png */
  int quiet;            /* no progress line */
  int verbose;          /* a log line per run */
  int threads;          /* 0: all cores; runs in parallel, the rest inside each operator */
  const char *out;      /* output folder */
  const char *command;  /* command line for the file headers (may be NULL) */
} ks_solve_config;
void ks_solve_config_default(ks_solve_config *c);
/* Checks every field (ks_solver_options_check, run options, T0 range). */
int ks_solve_config_check(const ks_solve_config *c, char *msg, size_t msglen);

typedef struct ks_solve_run {
  double T0;
  ks_solver_run_result rr; /* rows, final state, lambda, stats */
  int status;
  int have_sonine;         /* sonine_<i>.tsv written */
  int group, group_order;  /* collision symmetry in use (ks_symmetry) and its order */
  int fund_dirs;           /* directions the operator evaluates */
  char error[KS_MSG_MAX];
  char tsv[1200];
} ks_solve_run;

typedef struct ks_solve_result {
  int n;
  ks_solve_run *run;
  ks_sonine_steady sst; /* Sonine steady state (hard kernel, not HCS) */
  int have_sst;
  double a2_hcs;        /* HCS: Sonine a2 (van Noije-Ernst) */
  int have_hcs;
  double wall;
  int threads;
} ks_solve_result;

/* Runs the relaxations into c->out (run_<i>.tsv, snapshot/radial files,
 * sonine_<i>.tsv, temperature.png).  Returns the first failing run's
 * status (every run's in res->run[i]).  Free with ks_solve_result_free. */
int ks_solve(const ks_solve_config *c, ks_solve_result *res, ks_scene_log_fn log, void *user,
             char *msg, size_t msglen);
void ks_solve_result_free(ks_solve_result *res);

#ifdef __cplusplus
}
#endif
#endif
