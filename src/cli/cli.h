/* cli.h — internal interface of the kinsolve command-line tool: one entry
 * point per command, plus strict option parsing shared by all commands.
 * Exit statuses: 0 success, 1 run-time failure, 2 bad input. */
#ifndef KS_CLI_H
#define KS_CLI_H

#include "kinsolve/ks_model.h"

#include <json-c/json.h>

#define KS_EXIT_OK 0
#define KS_EXIT_FAIL 1
#define KS_EXIT_USAGE 2

int ks_cmd_solve(int argc, char **argv);
int ks_cmd_sonine(int argc, char **argv);
int ks_cmd_operator(int argc, char **argv);
int ks_cmd_dsmc(int argc, char **argv);
int ks_cmd_steady(int argc, char **argv);
int ks_cmd_scene(int argc, char **argv);
int ks_cmd_figures(int argc, char **argv);
int ks_cmd_compare(int argc, char **argv);
int ks_cmd_table(int argc, char **argv);
int ks_cmd_bench(int argc, char **argv);
int ks_cmd_coldstart(int argc, char **argv);
int ks_cmd_mpemba(int argc, char **argv);
int ks_cmd_kovacs(int argc, char **argv);
int ks_cmd_memory_scene(const char *which, const char *out, int threads, int nsets, const char *const *sets,
                        int json);
int ks_cmd_spectrum(int argc, char **argv);
int ks_cmd_coldstart_scene(const char *out, int threads, int nsets, const char *const *sets,
                           int json);

/* Range flags for ks_cli_double: open ends exclude the bound. */
#define KS_CLI_CLOSED 0
#define KS_CLI_LO_OPEN 1
#define KS_CLI_HI_OPEN 2

/* Prints "kinsolve: error: ..." to stderr. */
void ks_cli_error(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* If argv[*i] is "--name" or "--name=value", stores the value in *val
 * (consuming the next argument for the first form) and returns 1.  Returns
 * 0 if argv[*i] is another option, -1 (after an error message) if the value
 * is missing. */
int ks_cli_match(int argc, char **argv, int *i, const char *name, const char **val);
/* 1 if argv[i] is exactly the flag "--name". */
int ks_cli_flag(char **argv, int i, const char *name);

/* Strict numeric parsing: the whole string must be a finite number inside
 * [lo, hi] (ends open per flags).  On failure prints a message naming the
 * option, the value and the valid range, and returns KS_EXIT_USAGE. */
int ks_cli_double(const char *opt, const char *s, double lo, double hi, int flags,
                  double *out);
int ks_cli_int(const char *opt, const char *s, long lo, long hi, int *out);
int ks_cli_long(const char *opt, const char *s, long lo, long hi, long *out);
/* Parses a comma-separated list of finite doubles in [lo, hi]. */
int ks_cli_double_list(const char *opt, const char *s, double lo, double hi, int flags,
                       double *out, int maxn, int *n);
/* --symmetry VALUE (auto, none, reflect, full) into *sym (ks_symmetry). */
int ks_cli_symmetry(const char *v, int *sym);
/* Picks s from a NULL-terminated list of choices; index into *out. */
int ks_cli_choice(const char *opt, const char *s, const char *const *choices, int *out);

/* Consumes the model options --alpha, --dim, --ge when argv[*i] is one of
 * them: returns 1 if consumed (status in *rc), 0 otherwise. */
int ks_cli_model_option(int argc, char **argv, int *i, ks_model *m, int *rc);
/* Help text for the model options. */
extern const char ks_cli_model_help[];

/* Consumes --out DIR (non-empty) and --threads T (0..256) when argv[*i] is
 * one of them: returns 1 if consumed (status in *rc), 0 otherwise. */
int ks_cli_out_threads_option(int argc, char **argv, int *i, const char **out, int *threads, int *rc);

/* Parsing only (the library checks the range): a finite number, an integer. */
int ks_cli_num(const char *opt, const char *s, double *out);
int ks_cli_integer(const char *opt, const char *s, long *out);
int ks_cli_int_value(const char *opt, const char *s, int *out);
/* A library check message ("field = value: ...") as "option --flag: ..."
 * (the CLI maps library fields to flags); returns KS_EXIT_USAGE. */
int ks_cli_lib_error(const char *msg);
const char *ks_cli_flag_of(const char *msg);
/* "kinsolve arg1 arg2 ..." on one line, for file headers (argv[0] is the command name). */
void ks_cli_command_line(int argc, char **argv, char *buf, size_t len);

/* Strict sizes and durations (--max-memory, --max-time): digits with an
 * optional fraction and one unit letter, nothing else.  Sizes: bytes or
 * K/M/G/T (powers of 1024), 1M .. 1048576G.  Durations: seconds or s/m/h/d,
 * 1 s .. 37000 d, or "none" (HUGE_VAL).  Message and KS_EXIT_USAGE on
 * failure. */
int ks_cli_size(const char *opt, const char *s, size_t *out);
int ks_cli_duration(const char *opt, const char *s, double *out);

/* ---- src/cli/signals.c: interruption and resource guards ---- */
/* Global options, accepted before or after the command and removed from argv
 * before it is parsed: --max-memory SIZE, --max-time DURATION. */
int ks_cli_global_options(int *argc, char **argv);
extern const char ks_cli_global_help[];
/* SIGINT/SIGTERM handlers that only set a flag (registered with
 * ks_stop_watch): the run stops at its next output row and keeps its rows.
 * A second signal kills at once (default action).  For the commands whose
 * runs check the flag: solve, dsmc, scene, table, bench, figures. */
void ks_cli_signals_install(void);
/* The signal received (0 if none). */
int ks_cli_signal(void);
/* 128 + signal (130 SIGINT, 143 SIGTERM) after an interruption, else status. */
int ks_cli_exit(int status);
/* Refuses (message with estimate and limit, KS_EXIT_USAGE) a run whose
 * estimated peak memory (KS_MEM_BASE added) exceeds --max-memory or, without
 * it, the memory available; `what` describes the run. 0 if it fits. */
int ks_cli_memory_guard(const char *cmd, const char *what, size_t estimate);
/* The limit the guard applies (0 if unknown); src names its origin. */
size_t ks_cli_memory_limit(char *src, size_t len);
/* Prints the estimated time when over 5 minutes ("how": its method) and
 * refuses (KS_EXIT_USAGE) one over --max-time (default 7 days). */
int ks_cli_time_guard(const char *cmd, double seconds, const char *how);

/* Memory (ks_dsmc_memory_estimate) and time (ks_dsmc_time_estimate, for
 * particles x runs >= 1e8) guards of a DSMC ensemble. */
struct ks_dsmc_options;
int ks_cli_dsmc_guard(const char *cmd, const struct ks_dsmc_options *o);
/* Memory guard of a scene (its solver grid, its DSMC ensemble). */
struct ks_scene;
int ks_cli_scene_guard(const struct ks_scene *sc);
/* The same for any run of one solver (grid > 0) and/or one DSMC ensemble
 * (particles > 0) at a time: the larger estimate against the limit. */
/* One solver plus extra_vectors vectors of its state size (KINSOL's GMRES,
 * ARPACK's Arnoldi basis). */
struct ks_grid;
struct ks_solver_options;
int ks_cli_solver_guard(const char *cmd, const struct ks_grid *g, const ks_model *m,
                        const struct ks_solver_options *so, long extra_vectors);
int ks_cli_run_guard(const char *cmd, const char *what, const ks_model *m, int grid, double L, int symmetry,
                     int threads, long particles, double tmax, int nout);
/* The "# INCOMPLETE:" reason after an interruption (NULL before):
 * ks_cli_dsmc_incomplete sets it for an ensemble stopped after `done` of
 * `total` runs and returns KS_OK; ks_cli_set_incomplete for a given text. */
int ks_cli_dsmc_incomplete(long done, long total);
void ks_cli_set_incomplete(const char *reason);
const char *ks_cli_incomplete(void);

/* Unknown option or argument: message and KS_EXIT_USAGE. */
int ks_cli_unknown(const char *cmd, const char *arg);

/* A JSON number with the shortest of %.15g/%.17g that round-trips; null for
 * NaN/Inf. */
json_object *ks_cli_json_num(double x);

/* Prints obj to stdout as pretty JSON and releases it. */
void ks_cli_print_json(json_object *obj);

/* Creates the output folder only once all input has been validated. */
int ks_cli_make_outdir(const char *dir);

#endif
