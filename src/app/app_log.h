/* app_log.h — the applications' one-line log through a ks_scene_log_fn
 * (internal to src/app; defined in solve.c). */
#ifndef KS_APP_LOG_H
#define KS_APP_LOG_H

#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_scene.h"
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"

/* solve.c's Sonine curve (sonine_<irun>.tsv) and temperature.png, shared
 * with the distributed solve (solve_mpi.c). */
int app_sonine_curve(const ks_solve_config *c, int irun, const ks_solve_run *r, const ks_sonine *son);
int app_solve_plot(const ks_solve_config *c, const ks_solve_result *res);
/* run_<i>.tsv's header (solve.c); ranks > 0 for the distributed solver. */
void app_run_header(char *buf, size_t n, const ks_solve_config *c, const ks_solve_run *r,
                    const ks_collision_options *uo, int ranks);
/* A solve configuration's run options (solve.c). */
void app_run_options(const ks_solve_config *c, ks_solver_run_options *ro, double lambda_ref);
void app_say(ks_scene_log_fn log, void *user, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

#endif
