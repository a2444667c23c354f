/* ks_bench.h — run-time against error benchmarks of every module (issue 7):
 * the spectral collision operator (grid x directions, against exact Gaussian
 * moments and an N = 128 reference for a bigauss input, with the FFT lower
 * bound), its scaling with N and with threads, the full solver (grid x rtol
 * against a converged, cached reference), DSMC (particles x runs: wall time
 * against standard error; finite-N bias of the steady temperature) and the
 * model error of the Sonine theory against the solver across alpha.
 *
 * Each part writes TSV files (header line of column names, '#' comment
 * lines with the machine, compiler, library versions and load) and a PNG
 * (gnuplot, if installed) into the output folder, and appends markdown
 * tables to bench_tables.md.  Every timed point is the median of `repeat`
 * runs (minimum and maximum reported as well); nothing is allocated inside a
 * timed loop.  File list and columns: docs/bench.md. */
#ifndef KS_BENCH_H
#define KS_BENCH_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Parts (bit mask). */
#define KS_BENCH_OPERATOR 1u /* collision operator: N x directions, error, FFT bound */
#define KS_BENCH_SOLVER 2u   /* full solve: N x rtol against a reference */
#define KS_BENCH_DSMC 4u     /* DSMC: particles x runs; steady-T bias against N */
#define KS_BENCH_SONINE 8u   /* Sonine model error against the solver across alpha */
#define KS_BENCH_SCALING 16u /* time per apply against N, fitted exponent */
#define KS_BENCH_THREADS 32u /* 1 -> 2 threads: operator and plain FFTW transforms */
#define KS_BENCH_ALL 63u

#define KS_BENCH_REPEAT_MIN 5
#define KS_BENCH_REPEAT_MAX 1000

/* Progress lines (no trailing newline); called from the calling thread. */
typedef void (*ks_bench_log_fn)(const char *line, void *user);

typedef struct ks_bench_options {
  const char *out;   /* output folder (created if missing); required */
  unsigned parts;    /* KS_BENCH_* bits (default KS_BENCH_ALL) */
  int quick;         /* 1: the reduced set (small problems, ~2 min) */
  int repeat;        /* timed repeats per point, KS_BENCH_REPEAT_MIN.. (default 5) */
  int threads;       /* threads of DSMC / Sonine-table solves and the top of the
                        thread scan (default 2); timings of the operator and the
                        solver use one thread */
  int plots;         /* 1 (default): PNG files through gnuplot */
  int reuse_reference; /* 1 (default): read the cached solver reference */
  int symmetry;      /* ks_symmetry of the operator/scaling timings (Gaussian input;
                        auto = full); 0 = auto */
  ks_bench_log_fn log; /* may be NULL */
  void *user;
} ks_bench_options;

void ks_bench_options_default(ks_bench_options *o);

/* Key numbers of a run; NaN where a part was not run or a value could not be
 * measured. */
typedef struct ks_bench_summary {
  double wall_s;            /* whole run */
  /* operator, d = 2, alpha = 0.8, N = 64, 24 directions */
  double op_ms_n64;         /* wall ms per apply (median) */
  double op_cpu_ms_n64;
  double op_fft_bound_ms_n64;
  double op_gauss_err_n64;  /* max rel. error of Gaussian M2, M4 */
  double op_ref_err_n64;    /* bigauss moments against the N = 128 reference */
  /* scaling: t = c N^p */
  double scale_p2, scale_p2_se, scale_p2_expected; /* d = 2 (expected: fit of N^2 ln N) */
  double scale_p3, scale_p3_se, scale_p3_expected;
  /* threads: t(1)/t(2) */
  double thr_speedup_op2, thr_speedup_op3, thr_speedup_fft;
  /* solver */
  int sol_ref_n;
  double sol_ref_rtol;
  double sol_best_wall_1e4, sol_best_wall_1e6; /* cheapest config with every
                                                  error <= level (NaN: none) */
  int sol_best_n_1e4, sol_best_n_1e6;
  double sol_best_rtol_1e4, sol_best_rtol_1e6;
  /* DSMC: T_st(N) = T_inf - b/N */
  double mc_T_inf, mc_T_inf_se, mc_b, mc_b_se;
  /* Sonine against solver (max over alpha) */
  double son_max_rel_err_T, son_max_abs_err_a2, son_max_rel_err_lambda;
  int files;                /* files written */
} ks_bench_summary;

/* Runs the selected parts.  KS_EINVAL for bad options (message in msg),
 * KS_EIO when a file cannot be written, other codes from the modules; the
 * files of a failing part end with "# INCOMPLETE: reason" and the parts
 * already done stay written. */
int ks_bench_run(const ks_bench_options *o, ks_bench_summary *sum, char *msg, size_t msglen);

#ifdef __cplusplus
}
#endif
#endif
