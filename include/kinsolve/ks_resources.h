/* ks_resources.h — resources of a run, for the application layer (src/app,
 * src/cli): the memory the machine can give (read from /proc and the
 * process limits, which the core never reads), the memory and time a run
 * would need (from the core's ks_*_memory_estimate and a short DSMC
 * calibration), and the stop path for interruption: a flag that the caller
 * (the CLI's signal handler) sets and that the app's observers turn into
 * KS_ESTOPPED (the documented stop of ks_solver_run's observer and of
 * ks_dsmc_set_check).  Measurements: docs/reliability.md. */
#ifndef KS_RESOURCES_H
#define KS_RESOURCES_H

#include <signal.h>
#include <stddef.h>

#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_scene.h"
#include "kinsolve/ks_solver.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Memory of the process itself (libraries, OpenMP and FFTW state), added to
 * every estimate (peak RSS of a small run: 10 MB, docs/reliability.md). */
#define KS_MEM_BASE ((size_t)16 << 20)

/* The memory this process may still allocate: the smallest of MemAvailable
 * (/proc/meminfo; else sysconf(_SC_AVPHYS_PAGES) pages), the address-space
 * limit (ulimit -v) minus the address space already mapped, and the cgroup
 * limit (memory.max minus memory.current).  `source` (may be NULL) names the
 * one that bounds it.  KS_EIO if none can be read. */
int ks_mem_available(size_t *bytes, char *source, size_t srclen);

/* "1.5 GiB", "512 MiB", "12 KiB", "100 B". */
void ks_mem_format(size_t bytes, char *buf, size_t len);

/* Peak memory of ks_solve (all nT0 solvers exist at once, each with its
 * share of the threads, as ks_solve splits them); KS_MEM_BASE not included.
 * limit > 0: when the part without the collision operator already exceeds
 * it, that lower bound is returned at once (no SVD for the operator's rank). */
int ks_solve_memory_estimate(const ks_solve_config *c, size_t limit, size_t *bytes);

/* Wall time of a DSMC ensemble, by calibration: the same options with
 * N_c = min(N, 200) particles, R_c = 2 x threads runs and t <= 40 are timed
 * (milliseconds to a second), then scaled by (N / N_c)(R / R_c)(tmax / 40
 * if larger); the cost per collision is taken as independent of N (so a
 * lower bound at large N, where the velocities no longer fit in cache). */
int ks_dsmc_time_estimate(const ks_dsmc_options *o, double *seconds);

/* ---- interruption ---- */

/* Registers the caller's flag (NULL: none).  The app only reads it: a
 * non-zero value means "stop at the next output row". */
void ks_stop_watch(const volatile sig_atomic_t *flag);
/* 1 when the registered flag is set. */
int ks_stop_requested(void);
/* Solver observer (ks_solver_observer): KS_ESTOPPED when a stop was
 * requested, else KS_OK.  Put it after the writers in a ks_observers chain,
 * so that the row is written before the run stops. */
int ks_stop_observe(const ks_solver *s, const ks_solver_sample *smp, void *user);
/* DSMC check (ks_dsmc_check_fn) doing the same. */
int ks_stop_check(long done, long total, void *user);
/* "interrupted at t = T (s = S)", the reason of the "# INCOMPLETE:" line. */
const char *ks_stop_reason(char *buf, size_t len, const ks_solver_state *last);

#ifdef __cplusplus
}
#endif
#endif
