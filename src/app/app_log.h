/* app_log.h — the applications' one-line log through a ks_scene_log_fn
 * (internal to src/app; defined in solve.c). */
#ifndef KS_APP_LOG_H
#define KS_APP_LOG_H

#include "kinsolve/ks_scene.h"

void app_say(ks_scene_log_fn log, void *user, const char *fmt, ...) __attribute__((format(printf, 3, 4)));

#endif
