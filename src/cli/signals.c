/* signals.c — interruption (SIGINT/SIGTERM set a flag; the app's observers
 * stop the run at its next output row, ks_resources.h) and the resource
 * guards of the commands: memory (--max-memory or the memory available)
 * and time (--max-time).  docs/reliability.md. */
#include "cli.h"

#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_resources.h"
#include "kinsolve/ks_scene.h"

#include <omp.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <string.h>

static volatile sig_atomic_t got_signal;
static size_t max_memory;        /* 0: the memory available */
static double max_time = 7 * 86400.0;

const char ks_cli_global_help[] =
    "Global options (any command, before or after it):\n"
    "  --max-memory SIZE  refuse a run whose estimated memory exceeds SIZE (e.g. 512M, 2G;\n"
    "                     default: the memory available, MemAvailable or ulimit -v)\n"
    "  --max-time T       refuse a run whose estimated time exceeds T (e.g. 90m, 12h, 7d,\n"
    "                     none; default 7d); runs over 5 minutes print their estimate\n";

int ks_cli_global_options(int *argc, char **argv) {
  int o = 1;
  for (int i = 1; i < *argc; i++) {
    const char *v = NULL;
    int r;
    if ((r = ks_cli_match(*argc, argv, &i, "--max-memory", &v)) != 0) {
      if (r < 0 || ks_cli_size("--max-memory", v, &max_memory)) return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(*argc, argv, &i, "--max-time", &v)) != 0) {
      if (r < 0 || ks_cli_duration("--max-time", v, &max_time)) return KS_EXIT_USAGE;
    } else {
      argv[o++] = argv[i];
    }
  }
  argv[o] = NULL;
  *argc = o;
  return KS_EXIT_OK;
}

static void on_signal(int sig) {
  if (got_signal) { /* a second signal: the default action, now */
    signal(sig, SIG_DFL);
    raise(sig);
    return;
  }
  got_signal = sig;
}

void ks_cli_signals_install(void) {
  struct sigaction sa;
  memset(&sa, 0, sizeof sa);
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART; /* writes and waits go on; the run checks the flag */
  sigaction(SIGINT, &sa, NULL);
  sigaction(SIGTERM, &sa, NULL);
  ks_stop_watch(&got_signal);
}

int ks_cli_signal(void) { return got_signal; }

int ks_cli_exit(int status) {
  if (got_signal) {
    fprintf(stderr, "kinsolve: interrupted by %s: completed rows kept, each file marked "
                    "'# INCOMPLETE'\n", got_signal == SIGINT ? "SIGINT" : got_signal == SIGTERM ? "SIGTERM" : "a signal");
    return 128 + got_signal;
  }
  return status;
}

size_t ks_cli_memory_limit(char *src, size_t len) {
  size_t limit = max_memory;
  snprintf(src, len, "--max-memory");
  if (!limit && ks_mem_available(&limit, src, len) != KS_OK) limit = 0;
  return limit;
}

int ks_cli_memory_guard(const char *cmd, const char *what, size_t estimate) {
  char src[128];
  const size_t limit = ks_cli_memory_limit(src, sizeof src);
  if (!limit) return KS_EXIT_OK;
  const size_t need = estimate + KS_MEM_BASE;
  if (need <= limit) return KS_EXIT_OK;
  char a[32], b[32];
  ks_mem_format(need, a, sizeof a);
  ks_mem_format(limit, b, sizeof b);
  ks_cli_error("%s: %s needs an estimated %s of memory, more than the limit of %s (%s); nothing "
               "was allocated or written (reduce the size, or raise --max-memory if the "
               "estimate is too cautious)",
               cmd, what, a, b, src);
  return KS_EXIT_USAGE;
}

static void fmt_time(double s, char *buf, size_t len) {
  if (!isfinite(s)) snprintf(buf, len, "unknown");
  else if (s < 120) snprintf(buf, len, "%.0f s", s);
  else if (s < 7200) snprintf(buf, len, "%.1f min", s / 60);
  else if (s < 2 * 86400) snprintf(buf, len, "%.1f h", s / 3600);
  else if (s < 730 * 86400) snprintf(buf, len, "%.1f days", s / 86400);
  else snprintf(buf, len, "%.3g years", s / (365.25 * 86400));
}

int ks_cli_time_guard(const char *cmd, double seconds, const char *how) {
  if (!isfinite(seconds)) return KS_EXIT_OK;
  char a[48], b[48];
  fmt_time(seconds, a, sizeof a);
  if (seconds > max_time) {
    fmt_time(max_time, b, sizeof b);
    ks_cli_error("%s: the run would take an estimated %s (%s), more than --max-time %s; "
                 "nothing was written (reduce it, or raise --max-time)",
                 cmd, a, how, b);
    return KS_EXIT_USAGE;
  }
  if (seconds > 300) fprintf(stderr, "kinsolve: %s: estimated run time %s (%s)\n", cmd, a, how);
  return KS_EXIT_OK;
}

int ks_cli_dsmc_guard(const char *cmd, const ks_dsmc_options *o) {
  char msg[256], what[160];
  size_t mem = 0;
  if (ks_dsmc_memory_estimate(o, &mem, msg, sizeof msg) != KS_OK) return KS_EXIT_OK; /* create says why */
  snprintf(what, sizeof what, "DSMC with %ld particles per run in flight", o->particles);
  int rc = ks_cli_memory_guard(cmd, what, mem);
  if (rc || (double)o->particles * (double)o->runs < 1e8) return rc;
  double sec = NAN;
  if (ks_dsmc_time_estimate(o, &sec) != KS_OK) return KS_EXIT_OK;
  return ks_cli_time_guard(cmd, sec, "calibrated on 200 particles, scaled by N and R");
}

static char incomplete[256];

void ks_cli_set_incomplete(const char *reason) { snprintf(incomplete, sizeof incomplete, "%s", reason); }

const char *ks_cli_incomplete(void) { return incomplete[0] ? incomplete : NULL; }

int ks_cli_dsmc_incomplete(long done, long total) {
  snprintf(incomplete, sizeof incomplete,
           "interrupted after %ld of %ld runs: every row (t = 0 .. tmax) averages the %ld "
           "completed runs",
           done, total, done);
  return KS_OK;
}

int ks_cli_run_guard(const char *cmd, const char *what, const ks_model *m, int grid, double L, int symmetry,
                     int threads, long particles, double tmax, int nout) {
  if (threads <= 0) threads = omp_get_num_procs();
  size_t need = 0, part = 0;
  if (grid > 0) { /* one solver at a time */
    ks_grid g = {m->dim, grid, L > 0 ? L : ks_solver_default_L(m->dim, grid)};
    ks_solver_options o;
    ks_solver_options_default(&g, &o);
    o.collision.symmetry = symmetry;
    o.threads = threads;
    if (ks_solver_memory_estimate(&g, m, &o, &part) == KS_OK) need = part;
  }
  if (particles > 0) {
    ks_dsmc_options d = ks_dsmc_options_default();
    d.model = *m;
    d.particles = particles;
    d.threads = threads;
    d.tmax = tmax;
    d.nout = nout;
    if (ks_dsmc_memory_estimate(&d, &part, NULL, 0) == KS_OK && part > need) need = part;
  }
  return ks_cli_memory_guard(cmd, what, need);
}

int ks_cli_solver_guard(const char *cmd, const ks_grid *g, const ks_model *m, const ks_solver_options *so,
                        long extra_vectors) {
  size_t need = 0;
  if (ks_solver_memory_estimate(g, m, so, &need) != KS_OK) return KS_EXIT_OK; /* create says why */
  need += (size_t)extra_vectors * (ks_grid_size(g) + 2) * sizeof(double);
  char what[160];
  snprintf(what, sizeof what, "%s (grid %d^%d, %ld extra vectors)", cmd, g->n, g->dim, extra_vectors);
  return ks_cli_memory_guard(cmd, what, need);
}

int ks_cli_scene_guard(const ks_scene *sc) {
  char what[200];
  snprintf(what, sizeof what, "scene %s (solver grid %d^%d, DSMC N = %ld)", sc->name, sc->grid, sc->model.dim,
           sc->particles);
  const int dsmc = (sc->modules & KS_SCENE_DSMC) && !sc->dsmc_data[0];
  return ks_cli_run_guard("scene", what, &sc->model, (sc->modules & KS_SCENE_SOLVER) ? sc->grid : 0, sc->L,
                          sc->symmetry, sc->threads, dsmc ? sc->particles : 0, sc->tmax, sc->nout - 1);
}
