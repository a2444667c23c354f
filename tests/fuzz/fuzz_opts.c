/* fuzz_opts.c — libFuzzer harness for the strict option parsers of the
 * command-line tool (src/cli/opts.c, compiled into this harness: they are
 * CLI-internal).  Their error messages go to stderr as in the CLI (run the
 * fuzzer with -close_fd_mask=2 to keep them off the terminal).
 *
 * Input: byte 0 picks the parser, byte 1 the option (the ranges are the
 * ones the commands use), the rest is the value.
 *   mode 0: ks_cli_double      mode 1: ks_cli_long    mode 2: ks_cli_int
 *   mode 3: ks_cli_double_list mode 4: ks_cli_choice
 *   mode 5: the rest split at NUL bytes into argv and walked like a
 *           command does: ks_cli_model_option, ks_cli_out_threads_option,
 *           ks_cli_match + ks_cli_int / ks_cli_double_list, ks_cli_flag
 *   bytes 'S' / 'D': ks_cli_size / ks_cli_duration (--max-memory, --max-time)
 * Checks beyond the sanitizers: an accepted value is finite, inside its
 * range (ends open per flags) and equal to strtod/strtol of the text; the
 * JSON number ks_cli_json_num writes for it reads back to the same double. */
#include "fuzz_util.h"

#include "cli.h"

#include <errno.h>
#include <math.h>

typedef struct {
  const char *opt;
  double lo, hi;
  int flags;
} drange;
/* a sample of the ranges used by the commands (src/cli/cmd_*.c) */
static const drange dr[] = {
    {"--alpha", 0.0, 1.0, KS_CLI_LO_OPEN},   {"--ge", 0.0, 1e6, KS_CLI_LO_OPEN},
    {"--L", 2, 100, KS_CLI_CLOSED},          {"--T0", 1e-3, 1e8, 0},
    {"--tmax", 0, 1e12, KS_CLI_LO_OPEN},     {"--rtol", 1e-14, 1e-2, 0},
    {"--atol", 1e-18, 1e-2, 0},              {"--absorb-r", 0.1, 1.4, KS_CLI_HI_OPEN},
    {"--lr-tol", 0, 1, KS_CLI_HI_OPEN | KS_CLI_LO_OPEN}, {"--steady-tol", 0, 1, 0},
    {"--delta", 0.0, 1e6, KS_CLI_CLOSED},    {"--x", -HUGE_VAL, HUGE_VAL, 0},
};
typedef struct {
  const char *opt;
  long lo, hi;
} lrange;
static const lrange lr[] = {
    {"--dim", 2, 3},          {"--grid", 8, 512},           {"--threads", 0, 256},
    {"--nout", 2, 100000},    {"--particles", 2, 10000000L}, {"--runs", 2, 1000000000L},
    {"--seed", 0, 9223372036854775807L}, {"--max-steps", 1, 1000000000L},
    {"--x", -9223372036854775807L - 1, 9223372036854775807L},
};
#define NDR ((int)(sizeof dr / sizeof dr[0]))
#define NLR ((int)(sizeof lr / sizeof lr[0]))

static int in_range(double v, const drange *r) {
  int lo_ok = (r->flags & KS_CLI_LO_OPEN) ? v > r->lo : v >= r->lo;
  int hi_ok = (r->flags & KS_CLI_HI_OPEN) ? v < r->hi : v <= r->hi;
  return lo_ok && hi_ok;
}

static void check_double(const char *s, double v, const drange *r) {
  FZ_CHECK(isfinite(v) && in_range(v, r));
  if (s) {
    char *end;
    FZ_CHECK(strtod(s, &end) == v && *end == '\0');
  }
  json_object *j = ks_cli_json_num(v);
  FZ_CHECK(j);
  const char *txt = json_object_to_json_string(j);
  FZ_CHECK(txt && strtod(txt, NULL) == v);
  json_object_put(j);
}

static void walk_argv(int argc, char **argv) {
  ks_model m = ks_model_default();
  const char *out = NULL;
  int threads = 0, grid = 0;
  for (int i = 0; i < argc; i++) {
    int rc = KS_EXIT_OK, r;
    const char *v;
    if (ks_cli_model_option(argc, argv, &i, &m, &rc)) {
      if (rc == KS_EXIT_OK) {
        FZ_CHECK(m.dim == 2 || m.dim == 3);
        FZ_CHECK(m.alpha > 0 && m.alpha <= 1 && m.ge > 0 && m.ge <= 1e6);
      }
    } else if (ks_cli_out_threads_option(argc, argv, &i, &out, &threads, &rc)) {
      FZ_CHECK(threads >= 0 && threads <= 256);
      if (rc == KS_EXIT_OK && out) FZ_CHECK(out[0]);
    } else if ((r = ks_cli_match(argc, argv, &i, "--grid", &v)) != 0) {
      if (r > 0 && ks_cli_int("--grid", v, 8, 512, &grid) == KS_EXIT_OK) FZ_CHECK(grid >= 8 && grid <= 512);
    } else if ((r = ks_cli_match(argc, argv, &i, "--times", &v)) != 0) {
      double t[8];
      int n = 0;
      if (r > 0 && ks_cli_double_list("--times", v, 0, 1e12, KS_CLI_LO_OPEN, t, 8, &n) == KS_EXIT_OK)
        FZ_CHECK(n >= 1 && n <= 8);
    } else {
      (void)ks_cli_flag(argv, i, "--json");
    }
    FZ_CHECK(i < argc);
  }
}

/* 'S': ks_cli_size, 'D': ks_cli_duration.  Accepted text is digits,
 * optionally '.' digits, and at most one unit letter; the value is in range
 * and equals the number times the unit. */
static void check_size_duration(int size_mode, const char *s) {
  if (size_mode) {
    size_t b = 0;
    if (ks_cli_size("--max-memory", s, &b) != KS_EXIT_OK) return;
    FZ_CHECK(b >= 1048576 && b <= (size_t)1125899906842624ULL);
  } else {
    double t = 0;
    if (ks_cli_duration("--max-time", s, &t) != KS_EXIT_OK) return;
    if (!strcmp(s, "none")) {
      FZ_CHECK(t == HUGE_VAL);
      return;
    }
    FZ_CHECK(t >= 1 && t <= 3.2e9);
  }
  const char *p = s;
  while (*p >= '0' && *p <= '9') p++;
  FZ_CHECK(p > s);
  if (*p == '.') {
    const char *q = ++p;
    while (*p >= '0' && *p <= '9') p++;
    FZ_CHECK(p > q);
  }
  FZ_CHECK(strlen(p) <= 1);
  FZ_CHECK(*p == '\0' || strchr(size_mode ? "KkMmGgTt" : "smhd", *p));
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 2 || size > 8192) return 0;
  const int mode = data[0] % 6, which = data[1];
  char *s = fz_cstr(data + 2, size - 2);
  if (data[0] == 'S' || data[0] == 'D') { /* --max-memory / --max-time (signals.c) */
    check_size_duration(data[0] == 'S', s);
    free(s);
    return 0;
  }
  switch (mode) {
  case 0: {
    const drange *r = &dr[which % NDR];
    double v = NAN;
    if (ks_cli_double(r->opt, s, r->lo, r->hi, r->flags, &v) == KS_EXIT_OK) check_double(s, v, r);
    else FZ_CHECK(isnan(v)); /* untouched on error */
    break;
  }
  case 1:
  case 2: {
    /* ks_cli_int is only ever given int ranges: the first 4 */
    const lrange *r = mode == 1 ? &lr[which % NLR] : &lr[which % 4];
    long v = -12345;
    int iv = -12345;
    int rc = mode == 1 ? ks_cli_long(r->opt, s, r->lo, r->hi, &v) : ks_cli_int(r->opt, s, r->lo, r->hi, &iv);
    if (rc == KS_EXIT_OK) {
      char *end;
      errno = 0;
      long want = strtol(s, &end, 10);
      FZ_CHECK(*end == '\0' && errno == 0);
      if (mode == 1) FZ_CHECK(v == want && v >= r->lo && v <= r->hi);
      else FZ_CHECK((long)iv == want && iv >= r->lo && iv <= r->hi); /* int ranges fit in int */
    }
    break;
  }
  case 3: {
    const drange *r = &dr[which % NDR];
    const int maxn = 1 + which % 64;
    double vals[64];
    int n = -1;
    if (ks_cli_double_list(r->opt, s, r->lo, r->hi, r->flags, vals, maxn, &n) == KS_EXIT_OK) {
      FZ_CHECK(n >= 1 && n <= maxn);
      for (int k = 0; k < n; k++) check_double(NULL, vals[k], r);
    } else {
      FZ_CHECK(n == -1);
    }
    break;
  }
  case 4: {
    static const char *const kernels[] = {"hard", "maxwell", NULL};
    static const char *const methods[] = {"adams", "bdf", "rk4", "", NULL};
    const char *const *ch = (which & 1) ? methods : kernels;
    int k = -1, nch = 0;
    while (ch[nch]) nch++;
    if (ks_cli_choice("--choice", s, ch, &k) == KS_EXIT_OK) FZ_CHECK(k >= 0 && k < nch && !strcmp(ch[k], s));
    else FZ_CHECK(k == -1);
    break;
  }
  default: {
    /* argv: NUL-separated pieces of the value bytes, at most 32 */
    char *argv[33];
    int argc = 0;
    size_t len = size - 2, i = 0;
    char *buf = malloc(len + 1);
    FZ_CHECK(buf);
    memcpy(buf, data + 2, len);
    buf[len] = '\0';
    while (i < len && argc < 32) {
      argv[argc++] = buf + i;
      i += strlen(buf + i) + 1;
    }
    argv[argc] = NULL;
    walk_argv(argc, argv);
    free(buf);
    break;
  }
  }
  free(s);
  return 0;
}
