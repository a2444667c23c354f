/* resources.c — memory available to the process and needed by a run, the
 * time of a DSMC run by calibration, and the stop flag of interruption
 * (ks_resources.h).  The only file of the app layer that reads /proc. */
#include "kinsolve/ks_resources.h"

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <unistd.h>

/* A "Key:  value kB" line of /proc/meminfo, in bytes (0 if absent). */
static size_t meminfo(const char *key) {
  FILE *fp = fopen("/proc/meminfo", "r");
  if (!fp) return 0;
  char line[256];
  size_t v = 0, k = strlen(key);
  while (fgets(line, sizeof line, fp))
    if (strncmp(line, key, k) == 0 && line[k] == ':') {
      unsigned long long kb = 0;
      if (sscanf(line + k + 1, "%llu", &kb) == 1) v = (size_t)kb * 1024;
      break;
    }
  fclose(fp);
  return v;
}

/* A number from a one-line file ("max" or unreadable: 0). */
static size_t file_number(const char *path) {
  FILE *fp = fopen(path, "r");
  if (!fp) return 0;
  unsigned long long v = 0;
  if (fscanf(fp, "%llu", &v) != 1) v = 0;
  fclose(fp);
  return (size_t)v;
}

int ks_mem_available(size_t *bytes, char *source, size_t srclen) {
  if (!bytes) return KS_EINVAL;
  size_t best = meminfo("MemAvailable");
  const char *src = "MemAvailable in /proc/meminfo";
  if (!best) {
    long pages = sysconf(_SC_AVPHYS_PAGES), psz = sysconf(_SC_PAGESIZE);
    if (pages > 0 && psz > 0) best = (size_t)pages * (size_t)psz;
    src = "sysconf(_SC_AVPHYS_PAGES)";
  }
  struct rlimit rl;
  if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY) {
    size_t used = 0;
    FILE *fp = fopen("/proc/self/statm", "r");
    if (fp) {
      unsigned long long pages = 0;
      if (fscanf(fp, "%llu", &pages) == 1) used = (size_t)pages * (size_t)sysconf(_SC_PAGESIZE);
      fclose(fp);
    }
    size_t room = (size_t)rl.rlim_cur > used ? (size_t)rl.rlim_cur - used : 0;
    if (!best || room < best) {
      best = room;
      src = "the address-space limit (ulimit -v) less the space already mapped";
    }
  }
  size_t cmax = file_number("/sys/fs/cgroup/memory.max");
  if (cmax) {
    size_t cur = file_number("/sys/fs/cgroup/memory.current");
    size_t room = cmax > cur ? cmax - cur : 0;
    if (!best || room < best) {
      best = room;
      src = "the cgroup limit (memory.max less memory.current)";
    }
  }
  if (source && srclen) snprintf(source, srclen, "%s", src);
  *bytes = best;
  return best ? KS_OK : KS_EIO;
}

void ks_mem_format(size_t b, char *buf, size_t len) {
  static const char *const unit[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double x = (double)b;
  int u = 0;
  while (x >= 1024 && u < 6) x /= 1024, u++;
  if (u == 0) snprintf(buf, len, "%zu B", b);
  else snprintf(buf, len, "%.3g %s", x, unit[u]);
}

static int no_collision(void *ctx, const double *phi, double delta_star, double *J) {
  (void)ctx, (void)phi, (void)delta_star, (void)J;
  return KS_EINVAL;
}

int ks_solve_memory_estimate(const ks_solve_config *c, size_t limit, size_t *bytes) {
  if (!bytes || !c || c->nT0 < 1) return KS_EINVAL;
  *bytes = 0;
  const int threads = c->threads > 0 ? c->threads : omp_get_num_procs();
  int outer, inner;
  ks_solver_thread_split(threads, c->nT0, &outer, &inner);
  ks_solver_options so = c->so;
  so.threads = inner;
  size_t one = 0;
  int rc;
  if (limit > 0 && !so.collision_fn) {
    ks_solver_options bare = so;
    bare.collision_fn = no_collision; /* sizes only: never called */
    if ((rc = ks_solver_memory_estimate(&c->grid, &c->model, &bare, &one))) return rc;
    if ((size_t)c->nT0 * one > limit) {
      *bytes = (size_t)c->nT0 * one;
      return KS_OK;
    }
  }
  rc = ks_solver_memory_estimate(&c->grid, &c->model, &so, &one);
  if (rc) return rc;
  *bytes = (size_t)c->nT0 * one;
  return KS_OK;
}

int ks_dsmc_time_estimate(const ks_dsmc_options *o, double *seconds) {
  if (!o || !seconds) return KS_EINVAL;
  *seconds = NAN;
  int rc = ks_dsmc_options_check(o, NULL, 0);
  if (rc) return rc;
  ks_dsmc_options c = *o;
  ks_dsmc *h = NULL;
  const int T = o->threads > 0 ? o->threads : omp_get_max_threads();
  c.particles = o->particles < 200 ? o->particles : 200;
  c.runs = 2L * (T > 0 ? T : 1);
  if (c.runs > o->runs) c.runs = o->runs;
  c.hist_bins = 0;
  /* long runs: calibrate on t <= 40 and scale linearly in t (the collision
     rate is constant once T has relaxed) */
  double tscale = 1.0;
  if (c.tmax > 40.0) {
    tscale = c.tmax / 40.0;
    c.tmax = 40.0;
    c.nout = c.nout < 40 ? c.nout : 40;
  }
  if ((rc = ks_dsmc_create(&c, &h, NULL, 0))) return rc;
  const ks_dsmc_results *r = NULL;
  const double t0 = ks_wall_seconds();
  rc = ks_dsmc_run(h, &r, NULL, NULL);
  const double w = ks_wall_seconds() - t0;
  ks_dsmc_free(&h);
  if (rc) return rc;
  *seconds = w * tscale * ((double)o->particles / (double)c.particles) * ((double)o->runs / (double)c.runs);
  return KS_OK;
}

/* ---- interruption ---- */

static const volatile sig_atomic_t *stop_flag;

void ks_stop_watch(const volatile sig_atomic_t *flag) { stop_flag = flag; }

int ks_stop_requested(void) { return stop_flag && *stop_flag; }

int ks_stop_observe(const ks_solver *s, const ks_solver_sample *smp, void *user) {
  (void)s, (void)smp, (void)user;
  return ks_stop_requested() ? KS_ESTOPPED : KS_OK;
}

int ks_stop_check(long done, long total, void *user) {
  (void)done, (void)total, (void)user;
  return ks_stop_requested() ? KS_ESTOPPED : KS_OK;
}

const char *ks_stop_reason(char *buf, size_t len, const ks_solver_state *last) {
  if (last) snprintf(buf, len, "interrupted at t = %.17g (s = %.17g); the rows above are complete", last->t, last->s);
  else snprintf(buf, len, "interrupted before the first row");
  return buf;
}
