/* opts.c — strict option parsing shared by all kinsolve commands. */
#include "cli.h"

#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_io.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

const char ks_cli_model_help[] =
    "Model options:\n"
    "  --alpha A     coefficient of normal restitution, 0 < A <= 1 (default 0.8)\n"
    "  --dim D       dimension, 2 (disks) or 3 (spheres) (default 2)\n"
    "  --ge G        Enskog factor g_e multiplying the collision rate, 0 < G <= 1e6 (default 1)\n";

void ks_cli_error(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("kinsolve: error: ", stderr);
  vfprintf(stderr, fmt, ap);
  fputc('\n', stderr);
  va_end(ap);
}

int ks_cli_match(int argc, char **argv, int *i, const char *name, const char **val) {
  const char *a = argv[*i];
  size_t n = strlen(name);
  if (strncmp(a, name, n) != 0) return 0;
  if (a[n] == '=') {
    *val = a + n + 1;
    return 1;
  }
  if (a[n] != '\0') return 0;
  if (*i + 1 >= argc) {
    ks_cli_error("option %s needs a value", name);
    return -1;
  }
  *i += 1;
  *val = argv[*i];
  return 1;
}

int ks_cli_flag(char **argv, int i, const char *name) { return strcmp(argv[i], name) == 0; }

static const char *bare(const char *opt) {
  while (*opt == '-') opt++;
  return opt;
}

static void range_text(char *buf, size_t len, const char *opt, double lo, double hi, int flags) {
  snprintf(buf, len, "%.6g %s %s %s %.6g", lo, (flags & KS_CLI_LO_OPEN) ? "<" : "<=", bare(opt),
           (flags & KS_CLI_HI_OPEN) ? "<" : "<=", hi);
}

int ks_cli_double(const char *opt, const char *s, double lo, double hi, int flags,
                  double *out) {
  char range[128];
  range_text(range, sizeof range, opt, lo, hi, flags);
  if (!s || !*s) {
    ks_cli_error("option %s: empty value; valid range: %s", opt, range);
    return KS_EXIT_USAGE;
  }
  char *end = NULL;
  errno = 0;
  double v = strtod(s, &end);
  if (end == s || *end != '\0') {
    ks_cli_error("option %s: '%s' is not a number; valid range: %s", opt, s, range);
    return KS_EXIT_USAGE;
  }
  if (!isfinite(v) || errno == ERANGE) {
    ks_cli_error("option %s: '%s' is not a finite number; valid range: %s", opt, s, range);
    return KS_EXIT_USAGE;
  }
  int lo_bad = (flags & KS_CLI_LO_OPEN) ? !(v > lo) : !(v >= lo);
  int hi_bad = (flags & KS_CLI_HI_OPEN) ? !(v < hi) : !(v <= hi);
  if (lo_bad || hi_bad) {
    ks_cli_error("option %s: value %s is out of range; valid range: %s", opt, s, range);
    return KS_EXIT_USAGE;
  }
  *out = v;
  return KS_EXIT_OK;
}

int ks_cli_long(const char *opt, const char *s, long lo, long hi, long *out) {
  if (!s || !*s) {
    ks_cli_error("option %s: empty value; valid range: %ld <= %s <= %ld", opt, lo, bare(opt), hi);
    return KS_EXIT_USAGE;
  }
  char *end = NULL;
  errno = 0;
  long v = strtol(s, &end, 10);
  if (end == s || *end != '\0' || errno == ERANGE) {
    ks_cli_error("option %s: '%s' is not an integer; valid range: %ld <= %s <= %ld", opt,
                 s, lo, bare(opt), hi);
    return KS_EXIT_USAGE;
  }
  if (v < lo || v > hi) {
    ks_cli_error("option %s: value %s is out of range; valid range: %ld <= %s <= %ld", opt,
                 s, lo, bare(opt), hi);
    return KS_EXIT_USAGE;
  }
  *out = v;
  return KS_EXIT_OK;
}

int ks_cli_int(const char *opt, const char *s, long lo, long hi, int *out) {
  long v;
  int rc = ks_cli_long(opt, s, lo, hi, &v);
  if (!rc) *out = (int)v;
  return rc;
}

int ks_cli_double_list(const char *opt, const char *s, double lo, double hi, int flags,
                       double *out, int maxn, int *n) {
  char buf[4096];
  if (!s || strlen(s) >= sizeof buf) {
    ks_cli_error("option %s: list too long or empty", opt);
    return KS_EXIT_USAGE;
  }
  strcpy(buf, s);
  int k = 0;
  char *save = NULL;
  for (char *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
    if (k >= maxn) {
      ks_cli_error("option %s: more than %d values", opt, maxn);
      return KS_EXIT_USAGE;
    }
    int rc = ks_cli_double(opt, tok, lo, hi, flags, &out[k]);
    if (rc) return rc;
    k++;
  }
  if (k == 0) {
    ks_cli_error("option %s: empty list", opt);
    return KS_EXIT_USAGE;
  }
  *n = k;
  return KS_EXIT_OK;
}

int ks_cli_choice(const char *opt, const char *s, const char *const *choices, int *out) {
  for (int k = 0; choices[k]; k++)
    if (strcmp(s, choices[k]) == 0) {
      *out = k;
      return KS_EXIT_OK;
    }
  char list[512] = "";
  for (int k = 0; choices[k]; k++) {
    strncat(list, k ? ", " : "", sizeof list - strlen(list) - 1);
    strncat(list, choices[k], sizeof list - strlen(list) - 1);
  }
  ks_cli_error("option %s: '%s' is not valid; valid values: %s", opt, s, list);
  return KS_EXIT_USAGE;
}

int ks_cli_model_option(int argc, char **argv, int *i, ks_model *m, int *rc) {
  const char *v;
  int r;
  ks_model t = *m;
  if ((r = ks_cli_match(argc, argv, i, "--alpha", &v)) != 0)
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_num("--alpha", v, &t.alpha);
  else if ((r = ks_cli_match(argc, argv, i, "--dim", &v)) != 0)
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int_value("--dim", v, &t.dim);
  else if ((r = ks_cli_match(argc, argv, i, "--ge", &v)) != 0)
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_num("--ge", v, &t.ge);
  else
    return 0;
  if (!*rc) { /* the ranges are the library's (ks_model_check) */
    char msg[KS_MSG_MAX];
    if (ks_model_check(&t, msg, sizeof msg)) *rc = ks_cli_lib_error(msg);
    else *m = t;
  }
  return 1;
}

int ks_cli_out_threads_option(int argc, char **argv, int *i, const char **out, int *threads, int *rc) {
  const char *v;
  int r;
  if (out && (r = ks_cli_match(argc, argv, i, "--out", &v)) != 0) {
    *rc = r < 0 ? KS_EXIT_USAGE : KS_EXIT_OK;
    if (r > 0 && !*v) {
      ks_cli_error("option --out: empty folder name");
      *rc = KS_EXIT_USAGE;
    }
    if (!*rc) *out = v;
    return 1;
  }
  if (threads && (r = ks_cli_match(argc, argv, i, "--threads", &v)) != 0) {
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--threads", v, 0, 256, threads);
    return 1;
  }
  return 0;
}

int ks_cli_unknown(const char *cmd, const char *arg) {
  ks_cli_error("%s: unknown option or argument '%s' (see 'kinsolve %s --help')", cmd, arg, cmd);
  return KS_EXIT_USAGE;
}

json_object *ks_cli_json_num(double x) {
  if (!isfinite(x)) return NULL;
  char buf[40];
  snprintf(buf, sizeof buf, "%.15g", x);
  if (strtod(buf, NULL) != x) snprintf(buf, sizeof buf, "%.17g", x);
  return json_object_new_double_s(x, buf);
}

void ks_cli_print_json(json_object *obj) {
  if (!ks_io_writer()) { /* MPI: only rank 0 prints the summary (ks_par.h) */
    json_object_put(obj);
    return;
  }
  fputs(json_object_to_json_string_ext(obj, JSON_C_TO_STRING_PRETTY | JSON_C_TO_STRING_NOSLASHESCAPE),
        stdout);
  fputc('\n', stdout);
  fflush(stdout);
  json_object_put(obj);
}

int ks_cli_make_outdir(const char *dir) {
  if (ks_mkdir_p(dir) != KS_OK) {
    ks_cli_error("cannot create output folder '%s'", dir);
    return KS_EXIT_FAIL;
  }
  return KS_EXIT_OK;
}

int ks_cli_num(const char *opt, const char *s, double *out) {
  char *end = NULL;
  errno = 0;
  double v = s && *s ? strtod(s, &end) : 0;
  if (!s || !*s || end == s || *end != '\0' || !isfinite(v) || errno == ERANGE) {
    ks_cli_error("option %s: '%s' is not a finite number", opt, s ? s : "");
    return KS_EXIT_USAGE;
  }
  *out = v;
  return KS_EXIT_OK;
}

int ks_cli_integer(const char *opt, const char *s, long *out) {
  char *end = NULL;
  errno = 0;
  long v = s && *s ? strtol(s, &end, 10) : 0;
  if (!s || !*s || end == s || *end != '\0' || errno == ERANGE) {
    ks_cli_error("option %s: '%s' is not an integer", opt, s ? s : "");
    return KS_EXIT_USAGE;
  }
  *out = v;
  return KS_EXIT_OK;
}

int ks_cli_int_value(const char *opt, const char *s, int *out) {
  long v;
  if (ks_cli_integer(opt, s, &v)) return KS_EXIT_USAGE;
  if (v < -2147483647L || v > 2147483647L) {
    ks_cli_error("option %s: '%s' is too large", opt, s);
    return KS_EXIT_USAGE;
  }
  *out = (int)v;
  return KS_EXIT_OK;
}

/* Library field names (as in the messages of ks_*_check) and their flags. */
static const struct {
  const char *field, *flag;
} field_flags[] = {
    {"alpha", "--alpha"}, {"dim", "--dim"}, {"ge", "--ge"}, {"grid.n", "--grid"}, {"grid.L", "--L"},
    {"grid.dim", "--dim"}, {"rtol", "--rtol"}, {"atol", "--atol"}, {"max_steps", "--max-steps"},
    {"filter_order", "--filter"}, {"init_filter_order", "--init-filter"}, {"s_max", "--smax"},
    {"max_order", "--max-order"}, {"absorb", "--absorb"}, {"absorb_heat", "--absorb-heat"},
    {"absorb_r", "--absorb-r"}, {"steady_tol", "--steady-tol"}, {"fp_accel", "--fp-accel"},
    {"threads", "--threads"}, {"collision.n_dirs", "--dirs"}, {"collision.lr_tol", "--lr-tol"},
    {"T0", "--T0"}, {"nT0", "--T0"}, {"times", "--times"}, {"ntimes", "--times"}, {"ds", "--ds"},
    {"snaps", "--snapshots"}, {"nsnaps", "--snapshots"}, {"hcs", "--hcs"}, {"out", "--out"},
    {"init", "--init"}, {"particles", "--particles"}, {"runs", "--runs"}, {"tmax", "--tmax"},
    {"nout", "--nout"}, {"seed", "--seed"}, {"hist_bins", "--hist-bins"}, {"T0_factor", "--t0-factor"},
    {"window_hi", "--window"}, {"batches", "--batches"}, {"fnorm_tol", "--tol"}, {"pre_s", "--pre-s"},
    {"t_switch", "--switch-t"}, {"alpha_switch", "--switch-alpha"}, {"T0_hot", "--hot"}, {"a2_hot", "--hot"},
    {"T0_cold", "--cold"}, {"a2_cold", "--cold"}, {"a2_0", "--a2"}, {"alpha1", "--alpha1"}, {"alpha2", "--alpha2"},
    {"dsmc_tmax", "--dsmc-tmax"}, {"dsmc_nout", "--dsmc-nout"}, {"dsmc_file", "--dsmc-data"}, {"x", "--ratios"},
    {"|da2|", "--da2"}, {"cold_ratio", "--cold-ratio"}, {"grid", "--grid"},
    {NULL, NULL}};

int ks_cli_symmetry(const char *v, int *sym) {
  if (ks_symmetry_parse(v, sym) == KS_OK) return KS_EXIT_OK;
  ks_cli_error("option --symmetry: '%s' is not valid; valid values: auto, none, reflect, full", v);
  return KS_EXIT_USAGE;
}

const char *ks_cli_flag_of(const char *msg) {
  if (!msg) return NULL;
  size_t n = strcspn(msg, " =:[");
  for (int k = 0; field_flags[k].field; k++)
    if (strlen(field_flags[k].field) == n && !strncmp(msg, field_flags[k].field, n)) return field_flags[k].flag;
  return NULL;
}

int ks_cli_lib_error(const char *msg) {
  const char *flag = ks_cli_flag_of(msg);
  if (flag) ks_cli_error("option %s: %s", flag, msg);
  else ks_cli_error("%s", msg);
  return KS_EXIT_USAGE;
}

void ks_cli_command_line(int argc, char **argv, char *buf, size_t len) {
  size_t off = 0;
  buf[0] = 0;
  for (int i = 0; i < argc && off + 1 < len; i++) {
    const char *a = argv[i];
    if (i == 0) { /* the command name, or the program itself for the default command */
      const char *b = strrchr(a, '/');
      b = b ? b + 1 : a;
      a = strcmp(b, "kinsolve") ? b : "";
    }
    int w = snprintf(buf + off, len - off, "%s%s", i ? " " : (a[0] ? "kinsolve " : "kinsolve"), a);
    if (w < 0) break;
    off += (size_t)w;
  }
  if (off >= len) buf[len - 1] = 0;
  for (char *p = buf; *p; p++) /* one header line */
    if (*p == '\n' || *p == '\r') *p = ' ';
}

/* Strict "digits[.digits][unit]": no sign, exponent, space or trailing text.
 * Returns the number and sets *unit to the rest (0 or 1 character). */
static int unit_number(const char *s, double *v, const char **unit) {
  const char *p = s;
  int digits = 0, frac = 1;
  while (*p >= '0' && *p <= '9') p++, digits++;
  if (*p == '.') { /* digits on both sides */
    p++;
    frac = 0;
    while (*p >= '0' && *p <= '9') p++, frac++;
  }
  if (!digits || !frac || (p[0] && p[1])) return -1;
  char num[64];
  size_t n = (size_t)(p - s);
  if (n >= sizeof num) return -1;
  memcpy(num, s, n);
  num[n] = '\0';
  errno = 0;
  *v = strtod(num, NULL);
  if (errno == ERANGE || !isfinite(*v)) return -1;
  *unit = p;
  return 0;
}

int ks_cli_size(const char *opt, const char *s, size_t *out) {
  double v = 0;
  const char *u = NULL;
  if (!s || unit_number(s, &v, &u) != 0) {
    ks_cli_error("option %s: '%s' is not a size; give bytes or a number with K, M, G or T "
                 "(powers of 1024), e.g. 512M, 2G, 1.5G",
                 opt, s ? s : "");
    return KS_EXIT_USAGE;
  }
  double mult = 1;
  switch (*u) {
  case '\0': break;
  case 'K': case 'k': mult = 1024.0; break;
  case 'M': case 'm': mult = 1024.0 * 1024; break;
  case 'G': case 'g': mult = 1024.0 * 1024 * 1024; break;
  case 'T': case 't': mult = 1024.0 * 1024 * 1024 * 1024; break;
  default:
    ks_cli_error("option %s: '%s': unknown unit '%c'; valid units: K, M, G, T", opt, s, *u);
    return KS_EXIT_USAGE;
  }
  const double b = floor(v * mult);
  if (!(b >= 1048576.0 && b <= 1125899906842624.0)) { /* 1 MiB .. 1 PiB */
    ks_cli_error("option %s: value %s is out of range; valid range: 1M <= size <= 1048576G", opt, s);
    return KS_EXIT_USAGE;
  }
  *out = (size_t)b;
  return KS_EXIT_OK;
}

int ks_cli_duration(const char *opt, const char *s, double *out) {
  if (s && strcmp(s, "none") == 0) {
    *out = HUGE_VAL;
    return KS_EXIT_OK;
  }
  double v = 0;
  const char *u = NULL;
  if (!s || unit_number(s, &v, &u) != 0) {
    ks_cli_error("option %s: '%s' is not a duration; give seconds or a number with s, m, h or d, "
                 "e.g. 90m, 12h, 7d, or 'none'",
                 opt, s ? s : "");
    return KS_EXIT_USAGE;
  }
  double mult = 1;
  switch (*u) {
  case '\0': case 's': break;
  case 'm': mult = 60; break;
  case 'h': mult = 3600; break;
  case 'd': mult = 86400; break;
  default:
    ks_cli_error("option %s: '%s': unknown unit '%c'; valid units: s, m, h, d", opt, s, *u);
    return KS_EXIT_USAGE;
  }
  const double t = v * mult;
  if (!(t >= 1 && t <= 3.2e9)) { /* 1 s .. ~100 years */
    ks_cli_error("option %s: value %s is out of range; valid range: 1s <= time <= 37000d, or none", opt, s);
    return KS_EXIT_USAGE;
  }
  *out = t;
  return KS_EXIT_OK;
}
