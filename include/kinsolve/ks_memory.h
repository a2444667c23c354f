/* ks_memory.h — memory-effect protocols of the homogeneous Delta model
 * (issue 16), each computed by the three modules independently:
 *   Mpemba: two starts (T0, a2) with T0_hot > T0_cold relax at one alpha;
 *           do their T(t) cross on the way to T_st, and when?
 *   Kovacs: relax at alpha1 until T equals T_st(alpha2), switch alpha to
 *           alpha2, and follow the hump of T(t) around T_st(alpha2).
 * Initial states are sonine:A2 (ks_model.h).  The switch temperature of
 * each module is that module's own T_st(alpha2) (solver: KINSOL; Sonine:
 * (3.14) with B0 + B1 a2 = 0), except DSMC, which switches where its own
 * ensemble mean T crosses the solver's T_st(alpha2) (a protocol parameter
 * handed from the solver; DSMC's t_w comes from its own pilot run). */
#ifndef KS_MEMORY_H
#define KS_MEMORY_H

#include <stdint.h>

#include "kinsolve/ks_scene.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ks_memory_numerics {
  int grid;          /* solver N (0: the default of the dimension) */
  double rtol;       /* CVODE relative tolerance */
  int threads;       /* 0: all cores */
  long particles, runs; /* DSMC */
  uint64_t seed;
  int dsmc;          /* 1: also run DSMC */
} ks_memory_numerics;

/* One curve of a protocol: T(t), a2(t) at the output times (se = 0 except DSMC). */
typedef struct ks_memory_curve {
  int n;
  double *t, *T, *T_se, *a2, *a2_se;
} ks_memory_curve;
void ks_memory_curve_free(ks_memory_curve *c);

/* ---- Mpemba ---- */
typedef struct ks_mpemba_options {
  int dim;
  double alpha, ge;
  double T0_hot, a2_hot, T0_cold, a2_cold; /* a2: the A2 of sonine:A2 (>= 0) */
  double tmax;
  int nout;
  ks_memory_numerics num;
  const char *dsmc_file; /* non-NULL: the DSMC pair is read from this
                            mpemba_dsmc.tsv instead of run */
  double dsmc_tmax;      /* DSMC output times: uniform on [0, dsmc_tmax], */
  int dsmc_nout;         /* dsmc_nout of them (0: tmax, nout); the solver's
                            rows are dense early (see memory.c) */
} ks_mpemba_options;
void ks_mpemba_options_default(ks_mpemba_options *o);
int ks_mpemba_options_check(const ks_mpemba_options *o, char *msg, size_t msglen);

/* Crossing of T_hot - T_cold: the first sign change after t = 0 that is
 * resolved, i.e. followed by |T_hot - T_cold| > resolve_tol T_st (solver and
 * Sonine: 1e-6, 100 times the solver's T(t) error bound; DSMC: 3 se). */
typedef struct ks_mpemba_module {
  ks_memory_curve hot, cold;
  int crossed;      /* 1: crossed; 0: no resolved crossing up to tmax */
  double t_cross, t_cross_se, T_cross;
  double max_gap;   /* largest (T_cold - T_hot)/T_st after the crossing (the overtaking) */
} ks_mpemba_module;
typedef struct ks_mpemba_result {
  double T_st;      /* solver's (KINSOL) */
  double T_st_sonine;
  ks_mpemba_module solver, sonine, dsmc; /* dsmc.hot.n = 0 when not run */
  /* solver against DSMC: both cross or neither does, and
     |t_cross(solver) - t_cross(DSMC)| <= 3 t_cross_se(DSMC) */
  int compared, pass;
  double wall;
} ks_mpemba_result;
int ks_mpemba_pair(const ks_mpemba_options *o, ks_mpemba_result *r, ks_scene_log_fn log, void *user,
                   char *msg, size_t msglen);
void ks_mpemba_result_free(ks_mpemba_result *r);

/* The crossing map over x = T0_hot/T_st and da2 = a2_hot - a2_cold, with
 * T0_cold = cold_ratio T_st (T_st: the solver's): da2 > 0 puts sonine:da2 on
 * the hot start and a Gaussian on the cold one, da2 < 0 the reverse.
 * Solver and Sonine from the same absolute starts; o's T0/a2 fields are ignored.
 * rows[nx * nd], x-major. */
typedef struct ks_mpemba_map_row {
  double x, da2, T0_hot, a2_hot, T0_cold, a2_cold;
  int solver_crossed, sonine_crossed;
  double solver_t_cross, solver_max_gap, sonine_t_cross, sonine_max_gap;
} ks_mpemba_map_row;
/* Checks the map's inputs (ks_mpemba_options_check plus the grid); msg
 * names the field and value. */
int ks_mpemba_map_check(const ks_mpemba_options *o, const double *xs, int nx, const double *das, int nd,
                        double cold_ratio, char *msg, size_t msglen);
int ks_mpemba_map(const ks_mpemba_options *o, const double *xs, int nx, const double *das, int nd,
                  double cold_ratio, ks_mpemba_map_row *rows, double *T_st, ks_scene_log_fn log, void *user,
                  char *msg, size_t msglen);

/* ---- Kovacs ---- */
typedef struct ks_kovacs_options {
  int dim;
  double alpha1, alpha2, ge;
  double T0, a2_0;   /* start sonine:a2_0 at T0 */
  double tmax;       /* output times uniform on [0, tmax] */
  int nout;
  ks_memory_numerics num;
  const char *dsmc_file; /* non-NULL: the DSMC curve is read from this
                            kovacs_dsmc.tsv (as written by ks_kovacs_write)
                            instead of run; its particle count comes from the
                            header */
} ks_kovacs_options;
void ks_kovacs_options_default(ks_kovacs_options *o);
int ks_kovacs_options_check(const ks_kovacs_options *o, char *msg, size_t msglen);

typedef struct ks_kovacs_module {
  ks_memory_curve c;
  double T_sw;       /* switch temperature used */
  double t_w, t_w_se, a2_w; /* switch time and a2 there */
  double hump, hump_se, t_hump; /* max_t>t_w (T - T_sw)/T_sw (signed extremum) and its time */
} ks_kovacs_module;
typedef struct ks_kovacs_result {
  ks_kovacs_module solver, sonine, dsmc;
  double T_st1;      /* solver T_st(alpha1) */
  long dsmc_particles;
  /* solver against DSMC after the switch, times aligned at t_w:
     |T_dsmc - T_solver| <= 3 se + c_T T / N (c_T = 2, the allowance of
     kinsolve compare for DSMC's O(1/N) bias) at every DSMC row */
  int compared, pass;
  double max_excess; /* max of |dT| / (3 se + c_T T/N); pass when <= 1 */
  double wall;
} ks_kovacs_result;
int ks_kovacs_run(const ks_kovacs_options *o, ks_kovacs_result *r, ks_scene_log_fn log, void *user,
                  char *msg, size_t msglen);
void ks_kovacs_result_free(ks_kovacs_result *r);

/* Files of a result in dir (atomic TSVs with `command` in the headers, and
 * a PNG figure): mpemba_{solver,sonine,dsmc}.tsv + mpemba.png;
 * kovacs_{solver,sonine,dsmc}.tsv + kovacs.png. */
int ks_mpemba_write(const char *dir, const ks_mpemba_options *o, const ks_mpemba_result *r,
                    const char *command, char *msg, size_t msglen);
int ks_kovacs_write(const char *dir, const ks_kovacs_options *o, const ks_kovacs_result *r,
                    const char *command, char *msg, size_t msglen);

#ifdef __cplusplus
}
#endif
#endif
