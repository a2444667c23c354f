/* version.c — library and dependency versions of the core.  json-c is not a
 * dependency of the library (only the CLI uses it), so it reports its own. */
#include "kinsolve/ks_model.h"

#include <fftw3.h>
#include <gsl/gsl_version.h>
#include <stdio.h>
#include <sundials/sundials_config.h>

#ifndef KS_VERSION_STRING
#define KS_VERSION_STRING "unknown"
#endif

const char *ks_version(void) { return KS_VERSION_STRING; }

int ks_version_full(char *buf, size_t len) {
  int n = snprintf(buf, len, "kinsolve %s; SUNDIALS %s; %s; GSL %s", KS_VERSION_STRING,
                   SUNDIALS_VERSION, fftw_version, gsl_version);
  return (n < 0 || (size_t)n >= len) ? KS_EINVAL : KS_OK;
}
