/* model.c — shared model definition: units, the Delta collision rule
 * (2.1)-(2.2), its energy change (2.3), moments (3.10)-(3.11). */
#include "kinsolve/ks_model.h"

#include <gsl/gsl_sf_gamma.h>
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

const char *ks_strerror(int status) {
  switch (status) {
  case KS_OK: return "success";
  case KS_EINVAL: return "invalid argument";
  case KS_ENOMEM: return "out of memory";
  case KS_EIO: return "input/output error";
  case KS_ENUMERIC: return "numerical failure (NaN/Inf or breakdown)";
  case KS_ECONV: return "no convergence";
  case KS_EUNSUPPORTED: return "not supported by this build";
  case KS_EDOMAIN: return "velocity box too small for the tails";
  case KS_ESTOPPED: return "stopped on request";
  default: return "unknown error";
  }
}

ks_model ks_model_default(void) {
  ks_model m = {2, 0.8, 1.0, KS_KERNEL_HARD};
  return m;
}

int ks_model_check(const ks_model *m, char *msg, size_t msglen) {
  char why[160] = "";
  if (!m) snprintf(why, sizeof why, "model: is NULL");
  else if (m->dim < KS_DIM_MIN || m->dim > KS_DIM_MAX)
    snprintf(why, sizeof why, "dim = %d: must be 2 or 3", m->dim);
  else if (!(m->alpha > 0.0 && m->alpha <= 1.0))
    snprintf(why, sizeof why, "alpha = %g: must be 0 < alpha <= 1", m->alpha);
  else if (!(m->ge > 0.0 && m->ge <= KS_GE_MAX))
    snprintf(why, sizeof why, "ge = %g: must be 0 < ge <= %g", m->ge, KS_GE_MAX);
  else if (m->kernel != KS_KERNEL_HARD && m->kernel != KS_KERNEL_MAXWELL)
    snprintf(why, sizeof why, "kernel = %d: must be hard (0) or Maxwell (1)", (int)m->kernel);
  if (why[0]) {
    if (msg && msglen) snprintf(msg, msglen, "%s", why);
    return KS_EINVAL;
  }
  return KS_OK;
}

double ks_wall_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double ks_cpu_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double ks_zeta_prefactor(int dim) {
  return pow(2.0, 1.5) * pow(M_PI, 0.5 * (dim - 1)) / (gsl_sf_gamma(0.5 * dim) * dim);
}

double ks_sphere_area(int dim) { return 2.0 * pow(M_PI, 0.5 * dim) / gsl_sf_gamma(0.5 * dim); }

double ks_half_sphere_cos_integral(int dim) {
  /* int_{x.n>0} x.n dn = |S^{d-2}| / (d-1) */
  return ks_sphere_area(dim - 1) / (dim - 1);
}

double ks_delta_star_from_T(double T) { return 1.0 / sqrt(2.0 * T); }
double ks_T_from_delta_star(double ds) { return 0.5 / (ds * ds); }

void ks_collide(int dim, double alpha, double delta, double *v1, double *v2,
                const double *n) {
  double gn = 0.0;
  for (int i = 0; i < dim; i++) gn += (v1[i] - v2[i]) * n[i];
  const double dv = 0.5 * (1.0 + alpha) * gn - delta;
  for (int i = 0; i < dim; i++) {
    v1[i] -= dv * n[i];
    v2[i] += dv * n[i];
  }
}

double ks_collision_energy_change(double alpha, double delta, double g_n) {
  return delta * delta - alpha * delta * g_n - 0.25 * (1.0 - alpha * alpha) * g_n * g_n;
}

double ks_a2_from_raw(int dim, double m2, double m4) {
  return dim * m4 / ((dim + 2.0) * m2 * m2) - 1.0;
}

double ks_a3_from_raw(int dim, double m2, double m4, double m6) {
  const double a2 = ks_a2_from_raw(dim, m2, m4);
  return 1.0 + 3.0 * a2 - (double)dim * dim * m6 / ((dim + 2.0) * (dim + 4.0) * m2 * m2 * m2);
}

double ks_sonine_poly(int dim, int j, double x) {
  const double h = 0.5 * dim;
  double s = 0.0, fact_r = 1.0;
  for (int r = 0; r <= j; r++) {
    if (r > 0) fact_r *= r;
    double fact_jr = 1.0;
    for (int q = 2; q <= j - r; q++) fact_jr *= q;
    s += gsl_sf_gamma(j + h) / (fact_jr * fact_r * gsl_sf_gamma(r + h)) * pow(-x, r);
  }
  return s;
}

double ks_init_square_halfwidth(void) { return sqrt(1.5); }

double ks_init_sonine_a2_max(int dim) { return 4.0 / (dim + 2.0); }

int ks_init_parse(const char *spec, int dim, ks_init *out, char *msg, size_t msglen) {
  if (!spec || !out || dim < KS_DIM_MIN || dim > KS_DIM_MAX) return KS_EINVAL;
  ks_init r = {KS_INIT_GAUSS, {1.0, 1.0, 1.0}, "", 0.0};
  const char *bad = NULL;
  char why[200];
  if (strcmp(spec, "gauss") == 0) {
    r.kind = KS_INIT_GAUSS;
  } else if (strcmp(spec, "square") == 0) {
    r.kind = KS_INIT_SQUARE;
  } else if (strncmp(spec, "bigauss:", 8) == 0) {
    r.kind = KS_INIT_BIGAUSS;
    const char *p = spec + 8;
    int k = 0;
    while (*p && k < 3) {
      char *end;
      double v = strtod(p, &end); /* no leading white space (strtod skips even line breaks) */
      if (end == p || isspace((unsigned char)*p) || !isfinite(v) || !(v > 0.0)) {
        bad = "bigauss temperatures must be finite numbers > 0";
        break;
      }
      r.temp[k++] = v;
      if (*end == ',') p = end + 1;
      else if (*end == '\0') p = end;
      else {
        bad = "bigauss expects comma-separated numbers, e.g. bigauss:1.5,0.5";
        break;
      }
    }
    if (!bad && (*p || k < 2 || k > dim)) bad = "bigauss needs 2 temperatures (3 allowed in 3D)";
    if (!bad) {
      if (dim == 3 && k == 2) r.temp[2] = r.temp[1];
      if (dim == 2) r.temp[2] = 0.0;
      double sum = 0.0;
      for (int i = 0; i < dim; i++) sum += r.temp[i];
      for (int i = 0; i < dim; i++) r.temp[i] *= dim / sum;
      for (int i = 0; i < dim && !bad; i++) /* the sum overflowed or a ratio underflowed */
        if (!(r.temp[i] > 0.0 && isfinite(r.temp[i]))) bad = "bigauss temperatures out of range (ratio or sum)";
    }
  } else if (strncmp(spec, "sonine:", 7) == 0) {
    r.kind = KS_INIT_SONINE;
    const char *p = spec + 7;
    char *end;
    double v = strtod(p, &end);
    if (end == p || isspace((unsigned char)*p) || *end || !isfinite(v))
      bad = "sonine expects one number A2, e.g. sonine:0.2";
    else if (!(v >= 0.0 && v <= ks_init_sonine_a2_max(dim))) {
      snprintf(why, sizeof why,
               "sonine:%.6g: A2 must be 0 <= A2 <= 4/(d+2) = %.6g; outside it the distribution is "
               "negative somewhere (for A2 < 0 at large c)",
               v, ks_init_sonine_a2_max(dim));
      bad = why;
    } else
      r.a2 = v;
  } else if (strncmp(spec, "file:", 5) == 0) {
    r.kind = KS_INIT_FILE;
    if (!spec[5] || strlen(spec + 5) >= sizeof r.path) bad = "file: needs a path (shorter than 1024)";
    else strcpy(r.path, spec + 5);
  } else {
    bad = "valid values: gauss, square, bigauss:TX,TY[,TZ], sonine:A2, file:PATH";
  }
  if (bad) {
    if (msg && msglen) snprintf(msg, msglen, "%s", bad);
    return KS_EINVAL;
  }
  *out = r;
  return KS_OK;
}

double ks_init_a2(const ks_init *in, int dim) {
  switch (in->kind) {
  case KS_INIT_GAUSS: return 0.0;
  case KS_INIT_SONINE: return in->a2;
  case KS_INIT_SQUARE: return -6.0 / (5.0 * (dim + 2.0));
  case KS_INIT_BIGAUSS: {
    double q = 0.0;
    for (int i = 0; i < dim; i++) q += in->temp[i] * in->temp[i];
    return (2.0 * q + dim * dim) / (dim * (dim + 2.0)) - 1.0;
  }
  default: return NAN;
  }
}
