/* bench.c — `kinsolve bench` library part (ks_bench.h): run time against
 * error of the collision operator, the solver, DSMC and the Sonine theory,
 * scaling with N and threads.  All measurements go through the public
 * module APIs; each timed point is the median of o->repeat runs after one
 * untimed warm-up where that is cheap (operator, FFT), nothing is allocated
 * inside a timed loop, and every file is written through ks_tsv /
 * ks_write_file_atomic (temp file + rename). */
#include "kinsolve/ks_bench.h"

#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_model.h"
#include "kinsolve/ks_resources.h"
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"

#include <fftw3.h>
#include <gsl/gsl_fit.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/utsname.h>
#include <time.h>
#include <unistd.h>

/* ------------------------------------------------------------------ */
/* small helpers                                                       */

static int cmp_dbl(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

typedef struct {
  double med, min, max;
} stat3;

/* Median, min and max of v[0..n-1] (v is sorted in place). */
static stat3 stat_of(double *v, int n) {
  stat3 s = {NAN, NAN, NAN};
  if (n < 1) return s;
  qsort(v, (size_t)n, sizeof(double), cmp_dbl);
  s.min = v[0];
  s.max = v[n - 1];
  s.med = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  return s;
}

typedef struct {
  char *buf;
  size_t len, cap;
  int failed;
} strbuf;

static void sb_printf(strbuf *b, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void sb_printf(strbuf *b, const char *fmt, ...) {
  if (b->failed) return;
  for (;;) {
    va_list ap;
    va_start(ap, fmt);
    size_t room = b->cap - b->len;
    int n = vsnprintf(b->buf ? b->buf + b->len : NULL, b->buf ? room : 0, fmt, ap);
    va_end(ap);
    if (n < 0) {
      b->failed = 1;
      return;
    }
    if (b->buf && (size_t)n < room) {
      b->len += (size_t)n;
      return;
    }
    size_t cap = b->cap ? b->cap : 4096;
    while (cap < b->len + (size_t)n + 1) cap *= 2;
    char *nb = realloc(b->buf, cap);
    if (!nb) {
      b->failed = 1;
      return;
    }
    b->buf = nb;
    b->cap = cap;
  }
}

static void sb_free(strbuf *b) {
  free(b->buf);
  b->buf = NULL;
  b->len = b->cap = 0;
}

typedef struct {
  const ks_bench_options *o;
  ks_bench_summary *sum;
  char machine[2048];
  char *msg;
  size_t msglen;
} bctx;

static void say(const bctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void say(const bctx *c, const char *fmt, ...) {
  if (!c->o->log) return;
  char line[600];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  c->o->log(line, c->o->user);
}

static void set_msg(bctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void set_msg(bctx *c, const char *fmt, ...) {
  if (!c->msg || !c->msglen) return;
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(c->msg, c->msglen, fmt, ap);
  va_end(ap);
}

static void load_avg(double l[3]) {
  l[0] = l[1] = l[2] = -1;
  FILE *f = fopen("/proc/loadavg", "r");
  if (!f) return;
  if (fscanf(f, "%lf %lf %lf", &l[0], &l[1], &l[2]) != 3) l[0] = l[1] = l[2] = -1;
  fclose(f);
}

/* CPU model from /proc/cpuinfo ("model name", else "Hardware"/"Processor"). */
static void cpu_model(char *buf, size_t len) {
  snprintf(buf, len, "unknown");
  FILE *f = fopen("/proc/cpuinfo", "r");
  if (!f) return;
  char line[512];
  while (fgets(line, sizeof line, f)) {
    if (!strncmp(line, "model name", 10) || !strncmp(line, "Hardware", 8) ||
        !strncmp(line, "Processor", 9)) {
      char *p = strchr(line, ':');
      if (!p) continue;
      p++;
      while (*p == ' ' || *p == '\t') p++;
      p[strcspn(p, "\n")] = 0;
      snprintf(buf, len, "%s", p);
      break;
    }
  }
  fclose(f);
}

static void machine_info(bctx *c) {
  struct utsname u;
  char un[600] = "unknown", cpu[256], ver[512], when[64];
  if (uname(&u) == 0) snprintf(un, sizeof un, "%s %s %s %s", u.sysname, u.release, u.version, u.machine);
  cpu_model(cpu, sizeof cpu);
  ks_version_full(ver, sizeof ver);
  time_t now = time(NULL);
  struct tm tmv;
  gmtime_r(&now, &tmv);
  strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tmv);
#if defined(__clang__)
  const char *cc = "clang " __VERSION__;
#elif defined(__GNUC__)
  const char *cc = "gcc " __VERSION__;
#elif defined(__VERSION__)
  const char *cc = __VERSION__;
#else
  const char *cc = "unknown";
#endif
  snprintf(c->machine, sizeof c->machine,
           "kinsolve bench%s: repeats %d (median, min, max of each timed point), started %s\n"
           "uname: %s\ncpu: %s; online cores %ld\ncompiler: %s\nversions: %s",
           c->o->quick ? " --quick" : "", c->o->repeat, when, un, cpu, sysconf(_SC_NPROCESSORS_ONLN), cc,
           ver);
}

/* Opens DIR/name with the machine lines, `extra` and the load average. */
static int open_tsv(bctx *c, const char *name, int ncols, const char *const *cols, const char *extra,
                    ks_tsv **t, char *path, size_t plen) {
  if (ks_path_join(path, plen, c->o->out, name)) {
    set_msg(c, "output path too long for %s", name);
    return KS_EINVAL;
  }
  double l[3];
  load_avg(l);
  char *com = malloc(strlen(c->machine) + (extra ? strlen(extra) : 0) + 200);
  if (!com) return KS_ENOMEM;
  sprintf(com, "%s\nload average at start of this part: %.2f %.2f %.2f%s%s", c->machine, l[0], l[1], l[2],
          extra ? "\n" : "", extra ? extra : "");
  int rc = ks_tsv_open(t, path, ncols, cols, com);
  free(com);
  if (rc) set_msg(c, "cannot write %s", path);
  return rc;
}

/* One row; then the stop path: after an interruption (ks_stop_requested) the
 * part ends here and its file is finished "# INCOMPLETE" (close_tsv). */
static int bench_row(bctx *c, ks_tsv *t, const double *row) {
  int rc = ks_tsv_row(t, row);
  if (!rc && ks_stop_requested()) {
    set_msg(c, "interrupted: the rows above are complete");
    rc = KS_ESTOPPED;
  }
  return rc;
}

static int close_tsv(bctx *c, ks_tsv **t, int rc, const char *path) {
  if (!*t) return rc;
  int frc = ks_tsv_finish(*t, rc ? (c->msg && c->msg[0] ? c->msg : ks_strerror(rc)) : NULL);
  ks_tsv_free(t);
  if (!rc && frc) {
    set_msg(c, "cannot write %s", path);
    rc = frc;
  }
  if (!frc) c->sum->files++;
  return rc;
}

static void plot(bctx *c, const char *name, int w, int h, const char *script, int nfiles,
                 const char *const *files) {
  if (!c->o->plots) return;
  char png[4096];
  if (ks_path_join(png, sizeof png, c->o->out, name)) return;
  int rc = ks_plot_png(png, w, h, script, nfiles, files);
  if (rc == KS_EUNSUPPORTED) say(c, "warning: gnuplot not installed, no %s", name);
  else if (rc) say(c, "warning: gnuplot failed for %s", name);
  else c->sum->files++;
}

static int write_md(bctx *c, const char *name, strbuf *b) {
  char path[4096];
  if (b->failed) return KS_ENOMEM;
  if (ks_path_join(path, sizeof path, c->o->out, name)) return KS_EINVAL;
  int rc = ks_write_file_atomic(path, b->buf ? b->buf : "", b->len);
  if (rc) set_msg(c, "cannot write %s", path);
  else c->sum->files++;
  return rc;
}

/* Least-squares slope of y against x with its standard error. */
static void fit_slope(const double *x, const double *y, int n, double *p, double *se) {
  double c0, c1, cov00, cov01, cov11, sumsq;
  *p = *se = NAN;
  if (n < 2 || gsl_fit_linear(x, 1, y, 1, (size_t)n, &c0, &c1, &cov00, &cov01, &cov11, &sumsq)) return;
  *p = c1;
  *se = n > 2 ? sqrt(cov11 * sumsq / (n - 2)) : 0.0;
}

/* ------------------------------------------------------------------ */
/* collision operator                                                  */

/* Exact Gaussian moments of n*J_B: M2 = -(d/2) zeta* (3.14), M4 = pref d B0/8 (A3). */
static void gauss_moments(int d, double al, double D, double *M2, double *M4) {
  *M2 = -0.5 * d * ks_sonine_zeta(al, D, d, 0.0);
  *M4 = ks_zeta_prefactor(d) * d * ks_sonine_B0(al, D, d) / 8;
}

static double rel_or_abs(double got, double want) {
  return fabs(want) > 1e-12 ? fabs(got - want) / fabs(want) : fabs(got - want);
}

/* The four moments compared against the reference: M2, M4, M6 and the
 * anisotropic part Mxx - M2/d. */
static void ref_moments(const ks_grid *g, const double *J, double m[4]) {
  ks_grid_moments mo;
  ks_grid_moments_of(g, J, &mo);
  m[0] = mo.m2;
  m[1] = mo.m4;
  m[2] = mo.m6;
  m[3] = mo.mxx - mo.m2 / g->dim;
}

#define KS_BENCH_ALPHA 0.8
#define KS_BENCH_DSTAR 0.15    /* Delta* of the timed applies (near the steady state) */
#define KS_BENCH_DSTAR_REF 0.5 /* Delta* of the reference comparison */

typedef struct {
  stat3 wall, cpu;
  int ffts, dirs, rank, order, fund;
  double fft_ms;
} op_timing;

/* The group of the operator timings (Gaussian input: auto = full). */
static int bench_sym(const bctx *c) { return c->o->symmetry == KS_SYM_AUTO ? KS_SYM_FULL : c->o->symmetry; }

/* Times `repeat` applies (after one untimed warm-up). tw, tc: scratch of length repeat. */
static int time_apply(ks_collision *op, const double *phi, double *J, int repeat, double *tw,
                      double *tc, op_timing *r) {
  int rc = ks_collision_apply(op, phi, KS_BENCH_DSTAR, J);
  for (int k = 0; k < repeat && !rc; k++) {
    double w0 = ks_wall_seconds(), c0 = ks_cpu_seconds();
    rc = ks_collision_apply(op, phi, KS_BENCH_DSTAR, J);
    tc[k] = 1e3 * (ks_cpu_seconds() - c0);
    tw[k] = 1e3 * (ks_wall_seconds() - w0);
  }
  if (rc) return rc;
  r->wall = stat_of(tw, repeat);
  r->cpu = stat_of(tc, repeat);
  double sec = 0;
  ks_collision_time_fft(op, 7, &sec);
  ks_collision_fft_stats(op, &r->ffts, NULL);
  r->fft_ms = 1e3 * sec * r->ffts;
  ks_collision_symmetry(op, NULL, &r->order, &r->fund);
  ks_collision_options used;
  ks_collision_get_options(op, &used);
  r->dirs = used.n_dirs;
  r->rank = used.n_rank;
  return KS_OK;
}

/* Creates the operator for (dim, N, dirs, set, symmetry, threads) at alpha = 0.8. */
static int make_op_sym(int dim, int N, int dirs, int set, int sym, int threads, unsigned flags,
                       double lr_tol, ks_grid *g, ks_collision **op) {
  g->dim = dim;
  g->n = N;
  g->L = ks_grid_default_L(dim, N);
  ks_model m = ks_model_default();
  m.dim = dim;
  m.alpha = KS_BENCH_ALPHA;
  ks_collision_options o;
  ks_collision_options_default(g, &o);
  if (dirs > 0) o.n_dirs = dirs;
  o.threads = threads;
  if (flags) o.fftw_flags = flags;
  if (lr_tol > 0) o.lr_tol = lr_tol;
  o.dir_set = set;
  o.symmetry = sym;
  return ks_collision_create(g, &m, &o, op);
}

static int make_op(int dim, int N, int dirs, int threads, unsigned flags, double lr_tol,
                   ks_grid *g, ks_collision **op) {
  return make_op_sym(dim, N, dirs, KS_DIRS_PRODUCT, KS_SYM_NONE, threads, flags, lr_tol, g, op);
}

/* Max over Delta* in {0, 0.15, 0.5} of the relative Gaussian M2, M4 errors. */
static int gauss_error(ks_collision *op, const ks_grid *g, const double *phi, double *J, double *err) {
  static const double Ds[3] = {0.0, 0.15, 0.5};
  double eg = 0;
  for (int k = 0; k < 3; k++) {
    int rc = ks_collision_apply(op, phi, Ds[k], J);
    if (rc) return rc;
    ks_grid_moments mo;
    ks_grid_moments_of(g, J, &mo);
    double M2, M4;
    gauss_moments(g->dim, KS_BENCH_ALPHA, Ds[k], &M2, &M4);
    eg = fmax(eg, fmax(rel_or_abs(mo.m2, M2), rel_or_abs(mo.m4, M4)));
  }
  *err = eg;
  return KS_OK;
}

/* bench_operator_sym.tsv: the full operator and the symmetry-reduced one
 * (same grid and direction set) side by side, timed alternately in one run. */
static int part_operator_sym(bctx *c) {
  const ks_bench_options *o = c->o;
  typedef struct { int d, N, dirs, set; double lr_tol; } cfg; /* lr_tol 0: default */
  static const cfg full[] = {{2, 64, 16, KS_DIRS_PRODUCT, 0}, {2, 64, 16, KS_DIRS_OFFSET, 0},
                             {2, 64, 24, KS_DIRS_PRODUCT, 0}, {2, 128, 32, KS_DIRS_PRODUCT, 0},
                             {3, 32, 72, KS_DIRS_PRODUCT, 0}, {3, 32, 32, KS_DIRS_OFFSET, 0},
                             {3, 32, 32, KS_DIRS_OFFSET, 1e-6},
                             {3, 32, 50, KS_DIRS_LEBEDEV, 0}, {3, 32, 14, KS_DIRS_LEBEDEV, 0},
                             {3, 32, 6, KS_DIRS_LEBEDEV, 0}, {3, 40, 32, KS_DIRS_OFFSET, 1e-6},
                             {3, 48, 72, KS_DIRS_PRODUCT, 1e-6}, {3, 48, 32, KS_DIRS_OFFSET, 1e-6},
                             {3, 48, 14, KS_DIRS_LEBEDEV, 1e-6}};
  static const cfg quick[] = {{2, 64, 16, KS_DIRS_PRODUCT, 0}, {2, 64, 16, KS_DIRS_OFFSET, 0},
                              {3, 16, 32, KS_DIRS_OFFSET, 0}};
  const cfg *cf = o->quick ? quick : full;
  const int ncf = o->quick ? 3 : (int)(sizeof full / sizeof *full);
  const int sym = bench_sym(c) == KS_SYM_NONE ? KS_SYM_FULL : bench_sym(c);
  static const char *const cols[] = {"dim", "N", "dirs", "dir_set", "rank", "group_order", "fund_dirs",
                                     "full_ms_med", "red_ms_med", "full_cpu_ms_med", "red_cpu_ms_med",
                                     "full_ffts", "red_ffts", "fft_ms", "full_fft_bound_ms", "red_fft_bound_ms",
                                     "speedup", "full_err_gauss", "red_err_gauss", "red_vs_full", "lr_tol"};
  char path[4096], extra[1024];
  snprintf(extra, sizeof extra,
           "full (symmetry none) against reduced (symmetry %s; group order in group_order) operator, "
           "alpha = 0.8, one thread, FFTW_MEASURE, L = ks_grid_default_L, R = 2L/(1+sqrt 2), R_perp = R (d = 2) "
           "or %g R (d = 3), Gaussian input, timed at "
           "Delta* = 0.15, the two alternating (repeat x 3 applies each, medians)\n"
           "dir_set: 1 product (2D 2 pi k/M; 3D Gauss-Legendre x azimuth), 2 offset (half-step shift), "
           "3 Lebedev-Laikov\n"
           "fft_ms = measured time of one c2r (ks_collision_time_fft); *_fft_bound_ms = ffts x fft_ms\n"
           "err_gauss: max over Delta* in {0, 0.15, 0.5} of the relative M2, M4 errors against (3.14), "
           "(A3); red_vs_full = max|J_red - J_full|/max|J_full| at Delta* = 0.5",
           ks_symmetry_name(sym), KS_COLLISION_RPERP_3D);
  ks_tsv *t = NULL;
  int rc = open_tsv(c, "bench_operator_sym.tsv", 21, cols, extra, &t, path, sizeof path);
  if (rc) return rc;
  strbuf md = {0};
  sb_printf(&md, "### Collision operator: full against symmetry-reduced (group %s; α = 0.8; one thread)\n\n"
                 "From `bench_operator_sym.tsv`. Both operators on the same grid and direction set, timed "
                 "alternately in one run (medians). FFT bound = FFTs per apply × measured time of one c2r.\n\n"
                 "| d | N | dirs | set | rank | order of H | fund. dirs | full ms | reduced ms | speed-up | "
                 "full FFTs / bound ms | reduced FFTs / bound ms | Gauss error full / reduced | reduced vs full |\n"
                 "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n", ks_symmetry_name(sym));
  const int rep = 3 * o->repeat;
  double *tw = malloc(sizeof(double) * rep), *tc = malloc(sizeof(double) * rep);
  double *tw2 = malloc(sizeof(double) * rep), *tc2 = malloc(sizeof(double) * rep);
  if (!tw || !tc || !tw2 || !tc2) rc = KS_ENOMEM;
  for (int k = 0; k < ncf && !rc; k++) {
    ks_grid g;
    ks_collision *opf = NULL, *opr = NULL;
    rc = make_op_sym(cf[k].d, cf[k].N, cf[k].dirs, cf[k].set, KS_SYM_NONE, 1, 0, cf[k].lr_tol, &g, &opf);
    if (!rc) rc = make_op_sym(cf[k].d, cf[k].N, cf[k].dirs, cf[k].set, sym, 1, 0, cf[k].lr_tol, &g, &opr);
    size_t tot = ks_grid_size(&g);
    double *phi = malloc(sizeof(double) * tot), *J = malloc(sizeof(double) * tot),
           *J2 = malloc(sizeof(double) * tot);
    ks_init gauss = {.kind = KS_INIT_GAUSS};
    if (!rc && (!phi || !J || !J2)) rc = KS_ENOMEM;
    if (!rc) rc = ks_grid_fill_init(&g, &gauss, phi);
    if (!rc) rc = ks_collision_apply(opf, phi, KS_BENCH_DSTAR, J);
    if (!rc) rc = ks_collision_apply(opr, phi, KS_BENCH_DSTAR, J2);
    for (int r = 0; r < rep && !rc; r++) {
      double w0 = ks_wall_seconds(), c0 = ks_cpu_seconds();
      rc = ks_collision_apply(opf, phi, KS_BENCH_DSTAR, J);
      tc[r] = 1e3 * (ks_cpu_seconds() - c0);
      tw[r] = 1e3 * (ks_wall_seconds() - w0);
      w0 = ks_wall_seconds();
      c0 = ks_cpu_seconds();
      if (!rc) rc = ks_collision_apply(opr, phi, KS_BENCH_DSTAR, J2);
      tc2[r] = 1e3 * (ks_cpu_seconds() - c0);
      tw2[r] = 1e3 * (ks_wall_seconds() - w0);
    }
    double ef = 0, er = 0, dv = 0, jm = 0, sec = 0;
    if (!rc) rc = gauss_error(opf, &g, phi, J, &ef);
    if (!rc) rc = gauss_error(opr, &g, phi, J2, &er);
    if (!rc) { /* both hold Delta* = 0.5 */
      for (size_t i = 0; i < tot; i++) {
        jm = fmax(jm, fabs(J[i]));
        dv = fmax(dv, fabs(J[i] - J2[i]));
      }
      rc = ks_collision_time_fft(opf, 15, &sec);
    }
    int ff = 0, fr = 0, order = 1, fund = 0;
    ks_collision_options used;
    if (!rc) {
      ks_collision_fft_stats(opf, &ff, NULL);
      ks_collision_fft_stats(opr, &fr, NULL);
      ks_collision_symmetry(opr, NULL, &order, &fund);
      ks_collision_get_options(opf, &used);
    }
    free(phi);
    free(J);
    free(J2);
    ks_collision_free(&opf);
    ks_collision_free(&opr);
    if (rc) break;
    stat3 wf = stat_of(tw, rep), wr = stat_of(tw2, rep), cfu = stat_of(tc, rep), cr = stat_of(tc2, rep);
    double fms = 1e3 * sec;
    double row[21] = {cf[k].d, cf[k].N, used.n_dirs, cf[k].set, used.n_rank, order, fund, wf.med, wr.med,
                      cfu.med, cr.med, ff, fr, fms, ff * fms, fr * fms, wf.med / wr.med, ef, er, dv / jm,
                      used.lr_tol};
    rc = bench_row(c, t, row);
    say(c, "operator sym: d=%d N=%d dirs=%d (%s) rank=%d |H|=%d fund=%d: full %.3f ms (CPU %.3f), reduced "
           "%.3f ms (CPU %.3f, x%.1f); FFT bounds %.3f / %.3f ms; Gauss err %.2e / %.2e; reduced vs full %.1e",
        cf[k].d, cf[k].N, used.n_dirs, ks_dir_set_name(cf[k].set), used.n_rank, order, fund, wf.med, cfu.med,
        wr.med, cr.med, wf.med / wr.med, ff * fms, fr * fms, ef, er, dv / jm);
    sb_printf(&md, "| %d | %d | %d | %s | %d | %d | %d | %.3g | %.3g | %.1f | %d / %.3g | %d / %.3g | %.1e / %.1e | %.0e |\n",
              cf[k].d, cf[k].N, used.n_dirs, ks_dir_set_name(cf[k].set), used.n_rank, order, fund, wf.med,
              wr.med, wf.med / wr.med, ff, ff * fms, fr, fr * fms, ef, er, dv / jm);
  }
  free(tw);
  free(tc);
  free(tw2);
  free(tc2);
  if (rc && c->msg && !c->msg[0]) set_msg(c, "operator symmetry benchmark: %s", ks_strerror(rc));
  rc = close_tsv(c, &t, rc, path);
  sb_printf(&md, "\n![operator symmetry](bench_operator_sym.png)\n\n");
  if (!rc) rc = write_md(c, "bench_operator_sym.md", &md);
  sb_free(&md);
  if (rc) return rc;
  char script[4096];
  const char *files[] = {path};
  snprintf(script, sizeof script,
           "set title 'collision operator: full against symmetry-reduced (alpha = 0.8, one thread, medians)'\n"
           "set logscale y\nset grid\nset key top left font ',9'\nset ylabel 'wall ms per apply'\n"
           "set style data histogram\nset style histogram cluster gap 1\nset style fill solid 0.6 border -1\n"
           "set boxwidth 0.9\nset xtics rotate by -35 font ',8'\nset xrange [-0.6:*]\nf = file0\n"
           "lab(d,n,m,s,r) = sprintf('d=%%d N=%%d %%d %%s r%%d', d, n, m, s==1?'prod':(s==2?'offs':'leb'), r)\n"
           "plot f u 8:xtic(lab($1,$2,$3,$4,$5)) t 'full', '' u 9 t 'reduced', '' u 16 t 'reduced FFT bound'\n");
  plot(c, "bench_operator_sym.png", 1400, 650, script, 1, files);
  return KS_OK;
}

/* Times the operator (default directions, `threads`) on the Gaussian. */
static int time_gauss_op_sym(int dim, int N, int threads, int sym, int repeat, double *tw, double *tc,
                             ks_grid *g, op_timing *tm) {
  ks_collision *op = NULL;
  int rc = make_op_sym(dim, N, 0, KS_DIRS_PRODUCT, sym, threads, 0, 0, g, &op);
  size_t tot = ks_grid_size(g);
  double *phi = malloc(sizeof(double) * tot), *J = malloc(sizeof(double) * tot);
  ks_init gauss = {.kind = KS_INIT_GAUSS};
  if (!rc && (!phi || !J)) rc = KS_ENOMEM;
  if (!rc) rc = ks_grid_fill_init(g, &gauss, phi);
  if (!rc) rc = time_apply(op, phi, J, repeat, tw, tc, tm);
  free(phi);
  free(J);
  ks_collision_free(&op);
  return rc;
}

static int time_gauss_op(int dim, int N, int threads, int repeat, double *tw, double *tc,
                         ks_grid *g, op_timing *tm) {
  return time_gauss_op_sym(dim, N, threads, KS_SYM_NONE, repeat, tw, tc, g, tm);
}

static int part_operator(bctx *c) {
  const ks_bench_options *o = c->o;
  const int rep = o->repeat;
  static const int N2f[] = {32, 48, 64, 96, 128}, D2f[] = {8, 12, 16, 24, 32};
  static const int N2q[] = {32, 64}, D2q[] = {8, 16, 24};
  static const int N3f[] = {16, 24, 32}, D3f[] = {32, 72, 128};
  static const int N3q[] = {16}, D3q[] = {32, 72};
  const int *N2 = o->quick ? N2q : N2f, *D2 = o->quick ? D2q : D2f;
  const int *N3 = o->quick ? N3q : N3f, *D3 = o->quick ? D3q : D3f;
  const int nN2 = o->quick ? 2 : 5, nD2 = o->quick ? 3 : 5, nN3 = o->quick ? 1 : 3, nD3 = o->quick ? 2 : 3;
  static const char *const cols[] = {"dim", "N", "L", "alpha", "dirs", "rank", "wall_ms_med", "wall_ms_min",
                                     "wall_ms_max", "cpu_ms_med", "ffts", "fft_bound_ms", "wall_over_fft",
                                     "err_gauss", "err_ref", "group_order"};
  char path[4096], extra[1536];
  snprintf(extra, sizeof extra,
           "collision operator, alpha = 0.8, one thread, FFTW_MEASURE, L = ks_grid_default_L; "
           "timed applies at Delta* = 0.15 on the Gaussian; symmetry %s (group_order = |H| of the timed "
           "operator; the bigauss err_ref applies use reflect)\n"
           "fft_bound_ms = FFTs per apply x measured time of one FFT (ks_collision_time_fft)\n"
           "err_gauss: max over Delta* in {0, 0.15, 0.5} of the relative errors of M2 = int c^2 J "
           "and M4 = int c^4 J against (3.14) and (A3), Gaussian input\n"
           "err_ref (d = 2): bigauss:1.5,0.5 input at Delta* = 0.5, max over M2, M4, M6 and "
           "Mxx - M2/2 of |M - M_ref|/|M_ref|, reference N = 128, 64 directions, lr_tol 1e-12; "
           "-1 = not measured (d = 3)",
           ks_symmetry_name(bench_sym(c)));
  ks_tsv *t = NULL;
  int rc = open_tsv(c, "bench_operator.tsv", 16, cols, extra, &t, path, sizeof path);
  if (rc) return rc;
  strbuf md = {0};
  sb_printf(&md, "### Collision operator: run time against error (d = 2, 3; α = 0.8; one thread)\n\n"
                 "From `bench_operator.tsv`. ms per apply: the median of %d applies (wall, CPU), "
                 "at Δ* = 0.15. FFT bound: the number of FFTs per apply × the measured time of one FFT. "
                 "Gauss error: max rel. error of M2, M4 against (3.14)/(A3). Ref. error: the bigauss "
                 "1.5/0.5 moments against N = 128 (d = 2 only).\n\n"
                 "| d | N | dirs | rank | ms wall | ms CPU | FFT bound ms | wall/FFT | Gauss error | ref. error |\n"
                 "|---|---|---|---|---|---|---|---|---|---|\n",
            rep);
  double *tw = malloc(sizeof(double) * rep), *tc = malloc(sizeof(double) * rep);
  double mref[4] = {0, 0, 0, 0};
  /* cheapest d = 2 configuration per accuracy level (max of both errors) */
  static const double lev[3] = {1e-3, 1e-5, 1e-8};
  double bw[3] = {INFINITY, INFINITY, INFINITY};
  int bN[3] = {0, 0, 0}, bD[3] = {0, 0, 0};
  char emsg[256];
  ks_init big;
  if (!tw || !tc) rc = KS_ENOMEM;
  if (!rc) rc = ks_init_parse("bigauss:1.5,0.5", 2, &big, emsg, sizeof emsg);
  /* the d = 2 reference */
  if (!rc) {
    ks_grid g;
    ks_collision *op = NULL;
    say(c, "operator: reference d=2 N=128, 64 directions (bigauss 1.5/0.5)");
    rc = make_op(2, 128, 64, 1, FFTW_ESTIMATE, 1e-12, &g, &op);
    size_t tot = ks_grid_size(&g);
    double *phi = malloc(sizeof(double) * tot), *J = malloc(sizeof(double) * tot);
    if (!rc && (!phi || !J)) rc = KS_ENOMEM;
    if (!rc) rc = ks_grid_fill_init(&g, &big, phi);
    if (!rc) rc = ks_collision_apply(op, phi, KS_BENCH_DSTAR_REF, J);
    if (!rc) ref_moments(&g, J, mref);
    free(phi);
    free(J);
    ks_collision_free(&op);
  }
  for (int d = 2; d <= 3 && !rc; d++) {
    int nN = d == 2 ? nN2 : nN3, nD = d == 2 ? nD2 : nD3;
    for (int iN = 0; iN < nN && !rc; iN++) {
      int N = d == 2 ? N2[iN] : N3[iN];
      for (int iD = 0; iD < nD && !rc; iD++) {
        int dirs = d == 2 ? D2[iD] : D3[iD];
        ks_grid g;
        ks_collision *op = NULL;
        rc = make_op_sym(d, N, dirs, KS_DIRS_PRODUCT, bench_sym(c), 1, 0, 0, &g, &op);
        size_t tot = ks_grid_size(&g);
        double *phi = malloc(sizeof(double) * tot), *pb = malloc(sizeof(double) * tot),
               *J = malloc(sizeof(double) * tot);
        ks_init gauss = {.kind = KS_INIT_GAUSS};
        if (!rc && (!phi || !pb || !J)) rc = KS_ENOMEM;
        if (!rc) rc = ks_grid_fill_init(&g, &gauss, phi);
        if (!rc && d == 2) rc = ks_grid_fill_init(&g, &big, pb);
        op_timing tm;
        if (!rc) rc = time_apply(op, phi, J, rep, tw, tc, &tm);
        double eg = 0, er = -1;
        static const double Ds[3] = {0.0, 0.15, 0.5};
        for (int k = 0; k < 3 && !rc; k++) {
          rc = ks_collision_apply(op, phi, Ds[k], J);
          ks_grid_moments mo;
          ks_grid_moments_of(&g, J, &mo);
          double M2, M4;
          gauss_moments(d, KS_BENCH_ALPHA, Ds[k], &M2, &M4);
          eg = fmax(eg, fmax(rel_or_abs(mo.m2, M2), rel_or_abs(mo.m4, M4)));
        }
        if (!rc && d == 2 && bench_sym(c) == KS_SYM_FULL) { /* bigauss has the reflections only */
          ks_collision_free(&op);
          rc = make_op_sym(d, N, dirs, KS_DIRS_PRODUCT, KS_SYM_REFLECT, 1, 0, 0, &g, &op);
        }
        if (!rc && d == 2) {
          rc = ks_collision_apply(op, pb, KS_BENCH_DSTAR_REF, J);
          double m[4];
          ref_moments(&g, J, m);
          er = 0;
          for (int k = 0; k < 4; k++) er = fmax(er, fabs(m[k] - mref[k]) / fabs(mref[k]));
        }
        free(phi);
        free(pb);
        free(J);
        ks_collision_free(&op);
        if (rc) break;
        double ratio = tm.fft_ms > 0 ? tm.wall.med / tm.fft_ms : 0;
        double row[16] = {d, N, g.L, KS_BENCH_ALPHA, tm.dirs, tm.rank, tm.wall.med, tm.wall.min,
                          tm.wall.max, tm.cpu.med, tm.ffts, tm.fft_ms, ratio, eg, er, tm.order};
        rc = bench_row(c, t, row);
        say(c, "operator: d=%d N=%d dirs=%d rank=%d: %.3f ms (min %.3f, max %.3f; FFT bound %.3f) "
               "err_gauss %.2e err_ref %.2e", d, N, tm.dirs, tm.rank, tm.wall.med, tm.wall.min,
            tm.wall.max, tm.fft_ms, eg, er);
        if (er >= 0)
          sb_printf(&md, "| %d | %d | %d | %d | %.3g | %.3g | %.3g | %.2f | %.1e | %.1e |\n", d, N, tm.dirs,
                    tm.rank, tm.wall.med, tm.cpu.med, tm.fft_ms, ratio, eg, er);
        else
          sb_printf(&md, "| %d | %d | %d | %d | %.3g | %.3g | %.3g | %.2f | %.1e | – |\n", d, N, tm.dirs,
                    tm.rank, tm.wall.med, tm.cpu.med, tm.fft_ms, ratio, eg);
        for (int l = 0; l < 3 && d == 2; l++)
          if (fmax(eg, er) <= lev[l] && tm.wall.med < bw[l]) {
            bw[l] = tm.wall.med;
            bN[l] = N;
            bD[l] = tm.dirs;
          }
        if (d == 2 && N == 64 && tm.dirs == 24) {
          c->sum->op_ms_n64 = tm.wall.med;
          c->sum->op_cpu_ms_n64 = tm.cpu.med;
          c->sum->op_fft_bound_ms_n64 = tm.fft_ms;
          c->sum->op_gauss_err_n64 = eg;
          c->sum->op_ref_err_n64 = er;
        }
      }
    }
  }
  free(tw);
  free(tc);
  if (rc && c->msg && !c->msg[0]) set_msg(c, "operator benchmark: %s", ks_strerror(rc));
  rc = close_tsv(c, &t, rc, path);
  sb_printf(&md, "\nCheapest measured d = 2 configuration for each accuracy level (Gauss and ref. error both ≤ level):\n\n"
                 "| level | N | dirs | ms wall |\n|---|---|---|---|\n");
  for (int l = 0; l < 3; l++) {
    if (isfinite(bw[l])) sb_printf(&md, "| %.0e | %d | %d | %.3g |\n", lev[l], bN[l], bD[l], bw[l]);
    else sb_printf(&md, "| %.0e | none of the measured | | |\n", lev[l]);
  }
  sb_printf(&md, "\n![operator](bench_operator.png)\n\n");
  if (!rc) rc = write_md(c, "bench_operator.md", &md);
  sb_free(&md);
  if (rc) return rc;
  char script[12288];
  const char *files[] = {path};
  snprintf(script, sizeof script,
           "set multiplot layout 1,2 title 'collision operator, alpha = 0.8 (medians, one thread)'\n"
           "set logscale xy\nset grid\nset key bottom left font ',9'\nset format y '1e%%L'\n"
           "set xlabel 'wall ms per apply'\nf = file0\n"
           "set ylabel 'Gaussian moment error (M2, M4)'\n"
           "plot for [n in '32 48 64 96 128'] f u ($1==2&&$2==n+0?$7:1/0):($14>1e-16?$14:1e-16) w lp t 'd=2 N='.n, \\\n"
           "     for [n in '16 24 32'] f u ($1==3&&$2==n+0?$7:1/0):($14>1e-16?$14:1e-16) w lp dt 2 t 'd=3 N='.n\n"
           "set ylabel 'bigauss moments vs N=128 reference'\n"
           "plot for [n in '32 48 64 96 128'] f u ($1==2&&$2==n+0?$7:1/0):($15>1e-16?$15:1e-16) w lp t 'd=2 N='.n\n"
           "unset multiplot\n");
  plot(c, "bench_operator.png", 1400, 600, script, 1, files);
  return part_operator_sym(c);
}

/* ------------------------------------------------------------------ */
/* scaling with N                                                      */

static int part_scaling(bctx *c) {
  const ks_bench_options *o = c->o;
  const int rep = o->repeat;
  static const int N2f[] = {16, 24, 32, 48, 64, 96, 128, 192, 256}, N2q[] = {16, 32, 64, 128};
  static const int N3f[] = {16, 24, 32, 48, 64}, N3q[] = {16, 24, 32};
  static const char *const cols[] = {"dim", "N", "L", "dirs", "rank", "wall_ms_med", "wall_ms_min",
                                     "wall_ms_max", "cpu_ms_med", "ffts", "fft_bound_ms",
                                     "ns_per_NdlogN", "group_order"};
  static const char *const fcols[] = {"dim", "p", "p_se", "p_expected", "N_min", "N_max", "points"};
  char path[4096], fpath[4096], extra[512];
  ks_tsv *t = NULL, *tf = NULL;
  snprintf(extra, sizeof extra,
           "time per apply against N: alpha = 0.8, default directions (24 for d = 2, 72 for "
           "d = 3) and low-rank cut, one thread, Delta* = 0.15, Gaussian input, symmetry %s "
           "(group_order = |H|)\n"
           "ns_per_NdlogN = wall_ms_med * 1e6 / (N^d ln N)", ks_symmetry_name(bench_sym(c)));
  int rc = open_tsv(c, "bench_scaling.tsv", 13, cols, extra, &t, path, sizeof path);
  if (!rc)
    rc = open_tsv(c, "bench_scaling_fit.tsv", 7, fcols,
                  "least-squares fit ln t = c + p ln N over the rows of bench_scaling.tsv; p_se from the "
                  "residuals; p_expected = the same fit applied to N^d ln N on the same N",
                  &tf, fpath, sizeof fpath);
  if (rc) {
    ks_tsv_free(&t);
    return rc;
  }
  strbuf md = {0};
  sb_printf(&md, "### Scaling of the collision operator with N (α = 0.8, default directions, one thread)\n\n"
                 "From `bench_scaling.tsv` and `bench_scaling_fit.tsv`.\n\n"
                 "| d | N | dirs | rank | ms wall (median) | FFT bound ms | ns / (N^d ln N) |\n"
                 "|---|---|---|---|---|---|---|\n");
  strbuf mdf = {0};
  sb_printf(&mdf, "\n| d | fitted p (t ∝ N^p) | p of N^d ln N on the same N | N range |\n|---|---|---|---|\n");
  double *tw = malloc(sizeof(double) * rep), *tc = malloc(sizeof(double) * rep);
  if (!tw || !tc) rc = KS_ENOMEM;
  for (int d = 2; d <= 3 && !rc; d++) {
    const int *Ns = d == 2 ? (o->quick ? N2q : N2f) : (o->quick ? N3q : N3f);
    int nN = d == 2 ? (o->quick ? 4 : 9) : (o->quick ? 3 : 5);
    double lx[9], ly[9], le[9];
    int np = 0;
    for (int iN = 0; iN < nN && !rc; iN++) {
      int N = Ns[iN];
      ks_grid g;
      op_timing tm;
      rc = time_gauss_op_sym(d, N, 1, bench_sym(c), rep, tw, tc, &g, &tm);
      if (rc) break;
      double nd = pow(N, d) * log((double)N);
      double row[13] = {d, N, g.L, tm.dirs, tm.rank, tm.wall.med, tm.wall.min, tm.wall.max,
                        tm.cpu.med, tm.ffts, tm.fft_ms, tm.wall.med * 1e6 / nd, tm.order};
      rc = bench_row(c, t, row);
      lx[np] = log((double)N);
      ly[np] = log(tm.wall.med);
      le[np++] = log(nd);
      say(c, "scaling: d=%d N=%d dirs=%d rank=%d: %.3f ms (%.3g ns per N^d ln N)", d, N, tm.dirs,
          tm.rank, tm.wall.med, tm.wall.med * 1e6 / nd);
      sb_printf(&md, "| %d | %d | %d | %d | %.3g | %.3g | %.3g |\n", d, N, tm.dirs, tm.rank, tm.wall.med,
                tm.fft_ms, tm.wall.med * 1e6 / nd);
    }
    if (rc || np < 2) break;
    double p, pse, pe, pese;
    fit_slope(lx, ly, np, &p, &pse);
    fit_slope(lx, le, np, &pe, &pese);
    double row[7] = {d, p, pse, pe, Ns[0], Ns[nN - 1], np};
    rc = bench_row(c, tf, row);
    say(c, "scaling: d=%d fitted p = %.3f +- %.3f (N^d ln N on the same N: %.3f)", d, p, pse, pe);
    sb_printf(&mdf, "| %d | %.3f ± %.3f | %.3f | %d–%d |\n", d, p, pse, pe, Ns[0], Ns[nN - 1]);
    if (d == 2) {
      c->sum->scale_p2 = p;
      c->sum->scale_p2_se = pse;
      c->sum->scale_p2_expected = pe;
    } else {
      c->sum->scale_p3 = p;
      c->sum->scale_p3_se = pse;
      c->sum->scale_p3_expected = pe;
    }
  }
  free(tw);
  free(tc);
  if (rc && c->msg && !c->msg[0]) set_msg(c, "scaling benchmark: %s", ks_strerror(rc));
  rc = close_tsv(c, &t, rc, path);
  rc = close_tsv(c, &tf, rc, fpath);
  sb_printf(&md, "%s\n![scaling](bench_scaling.png)\n\n", mdf.buf ? mdf.buf : "");
  sb_free(&mdf);
  if (!rc) rc = write_md(c, "bench_scaling.md", &md);
  sb_free(&md);
  if (rc) return rc;
  char script[12288];
  const char *files[] = {path};
  snprintf(script, sizeof script,
           "set multiplot layout 1,2 title 'collision operator: time per apply against N (alpha = 0.8, one thread)'\n"
           "set logscale xy\nset grid\nset key top left font ',9'\nf = file0\n"
           "set xlabel 'N (points per axis)'\nset ylabel 'wall ms per apply (median)'\n"
           "plot f u ($1==2?$2:1/0):6 w lp pt 7 t 'd = 2', f u ($1==2?$2:1/0):11 w lp dt 2 t 'd = 2 FFT bound', \\\n"
           "     f u ($1==3?$2:1/0):6 w lp pt 5 t 'd = 3', f u ($1==3?$2:1/0):11 w lp dt 2 t 'd = 3 FFT bound'\n"
           "set ylabel 'ns per N^d ln N'\nunset logscale y\n"
           "plot f u ($1==2?$2:1/0):12 w lp pt 7 t 'd = 2', f u ($1==3?$2:1/0):12 w lp pt 5 t 'd = 3'\n"
           "unset multiplot\n");
  plot(c, "bench_scaling.png", 1400, 600, script, 1, files);
  return KS_OK;
}

/* ------------------------------------------------------------------ */
/* threads                                                             */

static int time_fft(int dim, int N, int threads, int rep, double *tw, double *tc, stat3 *w, stat3 *cp) {
  int n[3] = {N, N, N};
  size_t tot = 1, half = 1;
  for (int k = 0; k < dim; k++) tot *= (size_t)N;
  half = tot / (size_t)N * (size_t)(N / 2 + 1);
  if (!fftw_init_threads()) return KS_EUNSUPPORTED;
  fftw_plan_with_nthreads(threads);
  double *out = fftw_malloc(sizeof(double) * tot);
  fftw_complex *in = fftw_malloc(sizeof(fftw_complex) * half);
  fftw_plan p = (out && in) ? fftw_plan_dft_c2r(dim, n, in, out, FFTW_MEASURE) : NULL;
  fftw_plan_with_nthreads(1);
  int rc = p ? KS_OK : KS_ENOMEM;
  if (!rc) {
    for (size_t k = 0; k < half; k++) {
      in[k][0] = 1.0 / (1.0 + (double)k);
      in[k][1] = 0.5 / (1.0 + (double)k);
    }
    fftw_execute(p); /* warm-up; c2r overwrites its input, which is fine for timing */
    for (int k = 0; k < rep; k++) {
      double w0 = ks_wall_seconds(), c0 = ks_cpu_seconds();
      fftw_execute(p);
      tc[k] = 1e3 * (ks_cpu_seconds() - c0);
      tw[k] = 1e3 * (ks_wall_seconds() - w0);
    }
    *w = stat_of(tw, rep);
    *cp = stat_of(tc, rep);
  }
  if (p) fftw_destroy_plan(p);
  fftw_free(out);
  fftw_free(in);
  return rc;
}

static int part_threads(bctx *c) {
  const ks_bench_options *o = c->o;
  const int rep = o->repeat, tmax = o->threads > 1 ? o->threads : 2;
  static const char *const cols[] = {"kind", "dim", "N", "threads", "wall_ms_med", "wall_ms_min",
                                     "wall_ms_max", "cpu_ms_med", "speedup"};
  char path[4096];
  ks_tsv *t = NULL;
  int rc = open_tsv(c, "bench_threads.tsv", 9, cols,
                    "thread scaling. kind 0: collision operator apply (alpha = 0.8, default directions, "
                    "option threads = OpenMP over directions + FFTW threads for transforms >= 32768 points); "
                    "kind 1: one plain FFTW c2r transform of N^d points with fftw_plan_with_nthreads\n"
                    "speedup = wall_ms_med(1 thread) / wall_ms_med; the machine may be shared: see the load",
                    &t, path, sizeof path);
  if (rc) return rc;
  strbuf md = {0};
  sb_printf(&md, "### Thread scaling (from `bench_threads.tsv`)\n\n"
                 "| what | d | N | threads | ms wall (median) | speedup |\n|---|---|---|---|---|---|\n");
  double *tw = malloc(sizeof(double) * rep), *tc = malloc(sizeof(double) * rep);
  if (!tw || !tc) rc = KS_ENOMEM;
  struct {
    int kind, dim, N;
  } cases[4] = {{0, 2, o->quick ? 64 : 128}, {0, 3, o->quick ? 24 : 32}, {1, 2, o->quick ? 256 : 512},
                {1, 3, o->quick ? 32 : 64}};
  for (int k = 0; k < 4 && !rc; k++) {
    double t1 = NAN;
    for (int th = 1; th <= tmax && !rc; th++) {
      stat3 w, cp;
      if (cases[k].kind == 0) {
        ks_grid g;
        op_timing tm;
        rc = time_gauss_op(cases[k].dim, cases[k].N, th, rep, tw, tc, &g, &tm);
        if (rc) break;
        w = tm.wall;
        cp = tm.cpu;
      } else {
        rc = time_fft(cases[k].dim, cases[k].N, th, rep, tw, tc, &w, &cp);
        if (rc) break;
      }
      if (th == 1) t1 = w.med;
      double sp = t1 / w.med;
      double row[9] = {cases[k].kind, cases[k].dim, cases[k].N, th, w.med, w.min, w.max, cp.med, sp};
      rc = bench_row(c, t, row);
      const char *what = cases[k].kind ? "FFT c2r" : "operator apply";
      say(c, "threads: %s d=%d N=%d threads=%d: %.3f ms (speedup %.2f)", what, cases[k].dim, cases[k].N,
          th, w.med, sp);
      sb_printf(&md, "| %s | %d | %d | %d | %.3g | %.2f |\n", what, cases[k].dim, cases[k].N, th, w.med, sp);
      if (th == 2) {
        if (k == 0) c->sum->thr_speedup_op2 = sp;
        if (k == 1) c->sum->thr_speedup_op3 = sp;
        if (k == 3) c->sum->thr_speedup_fft = sp;
      }
    }
  }
  free(tw);
  free(tc);
  if (rc && c->msg && !c->msg[0]) set_msg(c, "thread benchmark: %s", ks_strerror(rc));
  rc = close_tsv(c, &t, rc, path);
  sb_printf(&md, "\n");
  if (!rc) rc = write_md(c, "bench_threads.md", &md);
  sb_free(&md);
  return rc;
}

/* ------------------------------------------------------------------ */
/* full solver                                                         */

#define KS_BENCH_NT 40     /* output times t_k = k tmax / NT, k = 1..NT */
#define KS_BENCH_TMAX 10.0
#define KS_BENCH_STEADY_TOL 1e-10
#define KS_BENCH_REF_RTOL 1e-10
#define KS_BENCH_STEADY_DS 150.0

typedef struct {
  double T[KS_BENCH_NT], a2[KS_BENCH_NT], Tst, a2st;
  double setup_s, wall_t, wall_total, cpu_total;
  long rhs;
  int steady_reached;
} solve_out;

static double out_time(int k) { return KS_BENCH_TMAX * (k + 1) / KS_BENCH_NT; }

/* One default-scene solve (alpha = 0.8, d = 2, Gaussian at T0) on N with
 * rtol: T, a2 at the output times (ks_solver_run), then on to the steady
 * state (one more run of a single step of KS_BENCH_STEADY_DS in s). */
static int solve_once(bctx *c, int N, double rtol, double T0, int to_steady, solve_out *r) {
  ks_grid g = {2, N, ks_solver_default_L(2, N)};
  ks_model m = ks_model_default();
  m.alpha = KS_BENCH_ALPHA;
  ks_solver_options so;
  ks_solver_options_default(&g, &so);
  so.rtol = rtol;
  so.threads = 1;
  so.steady_tol = KS_BENCH_STEADY_TOL;
  ks_solver *S = NULL;
  ks_init gauss = {.kind = KS_INIT_GAUSS};
  double times[KS_BENCH_NT];
  for (int k = 0; k < KS_BENCH_NT; k++) times[k] = out_time(k);
  double w0 = ks_wall_seconds(), c0 = ks_cpu_seconds();
  int rc = ks_solver_create(&g, &m, &so, &S);
  double w1 = ks_wall_seconds();
  if (!rc) rc = ks_solver_init(S, &gauss, T0);
  ks_solver_run_options ro;
  ks_solver_run_options_default(&ro);
  ro.times = times;
  ro.ntimes = KS_BENCH_NT;
  ro.tail_warn = 0;
  ks_solver_run_result rr, r2;
  memset(&rr, 0, sizeof rr);
  memset(&r2, 0, sizeof r2);
  if (!rc) rc = ks_solver_run(S, &ro, &rr);
  /* rows 1..: the output times; an early steady stop ends the rows, and the
     state is steady to steady_tol from there on */
  for (int k = 0; !rc && k < KS_BENCH_NT; k++) {
    const ks_solver_state *st = &rr.rows[k + 1 < rr.nrows ? k + 1 : rr.nrows - 1];
    r->T[k] = st->T;
    r->a2[k] = st->a2;
  }
  double w2 = ks_wall_seconds();
  /* on to the steady stop, but at most KS_BENCH_STEADY_DS further in s (lambda ~ 0.25 at alpha = 0.8:
     e^{-37} below any numerical floor of zeta, so a stop that the floor prevents costs a bounded time) */
  ks_solver_stop why = rc ? KS_SOLVER_REACHED : rr.stop;
  ks_solver_state st = rc ? (ks_solver_state){0} : rr.fin;
  if (!rc && to_steady && why == KS_SOLVER_REACHED) {
    ks_solver_run_options_default(&ro);
    ro.ds = KS_BENCH_STEADY_DS;
    ro.s_end = st.s + KS_BENCH_STEADY_DS;
    ro.tail_warn = 0;
    rc = ks_solver_run(S, &ro, &r2);
    if (!rc) {
      why = r2.stop;
      st = r2.fin;
    }
  }
  double w3 = ks_wall_seconds();
  if (rc) {
    set_msg(c, "solver N=%d rtol=%g T0=%g: %s%s%s", N, rtol, T0, ks_strerror(rc), S ? ": " : "",
            S ? ks_solver_error(S) : "");
  } else {
    r->Tst = st.T;
    r->a2st = st.a2;
    r->steady_reached = why == KS_SOLVER_STEADY;
    ks_solver_stats ss;
    ks_solver_get_stats(S, &ss);
    r->rhs = ss.rhs_evals;
    r->setup_s = w1 - w0;
    r->wall_t = w2 - w1;
    r->wall_total = w3 - w0;
    r->cpu_total = ks_cpu_seconds() - c0;
  }
  ks_solver_run_result_free(&rr);
  ks_solver_run_result_free(&r2);
  ks_solver_free(&S);
  return rc;
}

/* Reference: DIR/bench_solver_ref_N<n>.tsv with rows (T0, kind, t, T, a2),
 * kind 0 = output time, 1 = steady state (t = 0).  Returns 1 if the file
 * holds every scene in T0s at the bench's times. */
static int ref_load(bctx *c, int nref, const double *T0s, int ns, solve_out *ref) {
  char name[64], path[4096], emsg[512];
  snprintf(name, sizeof name, "bench_solver_ref_N%d.tsv", nref);
  if (ks_path_join(path, sizeof path, c->o->out, name)) return 0;
  ks_table *tb = NULL;
  if (ks_table_read(path, &tb, emsg, sizeof emsg)) return 0;
  int ok = 1, cT0 = ks_table_col(tb, "T0"), ck = ks_table_col(tb, "kind"), ct = ks_table_col(tb, "t"),
      cT = ks_table_col(tb, "T"), ca = ks_table_col(tb, "a2");
  if (cT0 < 0 || ck < 0 || ct < 0 || cT < 0 || ca < 0 || !strstr(tb->comments, "rtol 1e-10")) ok = 0;
  for (int s = 0; s < ns && ok; s++) {
    int got = 0, steady = 0;
    for (int i = 0; i < tb->nrows; i++) {
      const double *row = tb->data + (size_t)i * tb->ncols;
      if (row[cT0] != T0s[s]) continue;
      if (row[ck] == 1) {
        ref[s].Tst = row[cT];
        ref[s].a2st = row[ca];
        steady = 1;
      } else {
        for (int k = 0; k < KS_BENCH_NT; k++)
          if (fabs(row[ct] - out_time(k)) < 1e-12) {
            ref[s].T[k] = row[cT];
            ref[s].a2[k] = row[ca];
            got++;
          }
      }
    }
    if (got != KS_BENCH_NT || !steady) ok = 0;
  }
  ks_table_free(&tb);
  if (ok) say(c, "solver: reference read from %s", path);
  return ok;
}

static int ref_make(bctx *c, int nref, const double *T0s, int ns, solve_out *ref) {
  char name[64], path[4096], extra[256];
  snprintf(name, sizeof name, "bench_solver_ref_N%d.tsv", nref);
  snprintf(extra, sizeof extra,
           "solver reference: d = 2, alpha = 0.8, Gaussian start, N = %d, L = %.6g (ks_solver_default_L), "
           "rtol 1e-10, steady_tol %g; kind 0: T, a2 at t, kind 1: steady state",
           nref, ks_solver_default_L(2, nref), KS_BENCH_STEADY_TOL);
  static const char *const cols[] = {"T0", "kind", "t", "T", "a2"};
  int rc = KS_OK;
  for (int s = 0; s < ns && !rc; s++) {
    say(c, "solver: computing the reference N=%d rtol=1e-10 T0=%g (cached in the output folder)", nref, T0s[s]);
    rc = solve_once(c, nref, KS_BENCH_REF_RTOL, T0s[s], 1, &ref[s]);
    if (!rc) say(c, "solver: reference T0=%g: T_st %.10g a2_st %.8g (%.1f s)", T0s[s], ref[s].Tst, ref[s].a2st,
                 ref[s].wall_total);
  }
  if (rc) return rc;
  ks_tsv *t = NULL;
  rc = open_tsv(c, name, 5, cols, extra, &t, path, sizeof path);
  for (int s = 0; s < ns && !rc; s++) {
    for (int k = 0; k < KS_BENCH_NT && !rc; k++) {
      double row[5] = {T0s[s], 0, out_time(k), ref[s].T[k], ref[s].a2[k]};
      rc = bench_row(c, t, row);
    }
    double row[5] = {T0s[s], 1, 0, ref[s].Tst, ref[s].a2st};
    if (!rc) rc = bench_row(c, t, row);
  }
  return close_tsv(c, &t, rc, path);
}

static int part_solver(bctx *c) {
  const ks_bench_options *o = c->o;
  const int rep = o->repeat;
  static const int Nf[] = {32, 48, 64}, Nq[] = {24, 32};
  static const double Rf[] = {1e-6, 1e-7, 1e-8, 1e-9}, Rq[] = {1e-6, 1e-8};
  static const double T0s[2] = {200.0, 10.0};
  const int nN = o->quick ? 2 : 3, nR = o->quick ? 2 : 4, ns = o->quick ? 1 : 2;
  const int *Ns = o->quick ? Nq : Nf;
  const double *Rs = o->quick ? Rq : Rf;
  solve_out ref[2];
  int nref = 96;
  int have = o->reuse_reference && ref_load(c, 96, T0s, ns, ref);
  /* without a cached N = 96 reference, --quick computes an N = 48 one afresh
     (about 7 s; it is written out for inspection but never read back, so it
     cannot go stale) */
  if (!have && o->quick) nref = 48;
  int rc = have ? KS_OK : ref_make(c, nref, T0s, ns, ref);
  if (rc) return rc;
  c->sum->sol_ref_n = nref;
  c->sum->sol_ref_rtol = KS_BENCH_REF_RTOL;
  static const char *const cols[] = {"N", "L", "rtol", "T0", "wall_s_med", "wall_s_min", "wall_s_max",
                                     "setup_s_med", "wall_total_s_first", "cpu_total_s_first", "rhs_evals",
                                     "err_T", "err_a2", "err_Tst", "err_a2st", "ref_N"};
  char path[4096], extra[1024];
  snprintf(extra, sizeof extra,
           "full solve of the default scene: d = 2, alpha = 0.8, Gaussian start at T0, one thread, "
           "ks_solver_options_default except rtol and steady_tol = %g, L = ks_solver_default_L\n"
           "wall_s: init + advance_t through %d output times t = %g k/%d, k = 1..%d (median, min, max of "
           "the repeats); setup_s: ks_solver_create (FFTW planning); wall_total_s_first, cpu_total_s_first: "
           "create + times + advance to the steady state (|zeta| < steady_tol, or at most 150 further in s), first run only (the repeats stop after the "
           "times; every run gives the same numbers); rhs_evals: first run\n"
           "err_T = max_t |T - T_ref|/T_ref, err_a2 = max_t |a2 - a2_ref|, err_Tst = |T_st - T_st,ref|/T_st,ref, "
           "err_a2st = |a2_st - a2_st,ref|; reference N = ref_N, rtol 1e-10 (bench_solver_ref_N<ref_N>.tsv)",
           KS_BENCH_STEADY_TOL, KS_BENCH_NT, KS_BENCH_TMAX, KS_BENCH_NT, KS_BENCH_NT);
  ks_tsv *t = NULL;
  rc = open_tsv(c, "bench_solver.tsv", 16, cols, extra, &t, path, sizeof path);
  if (rc) return rc;
  strbuf md = {0};
  sb_printf(&md, "### Full solve: run time against error (default scene α = 0.8, d = 2, one thread)\n\n"
                 "From `bench_solver.tsv`. Wall: median of %d runs, summed over the scenes (T0 = %s); "
                 "errors: the larger over the scenes, against N = %d, rtol = 1e-10. "
                 "T(t), a₂(t) at %d times in (0, %g].\n\n"
                 "| N | rtol | wall s | RHS evals | err T(t) | err a₂(t) | err T_st | err a₂,st |\n"
                 "|---|---|---|---|---|---|---|---|\n",
            rep, ns == 2 ? "200 and 10" : "200", nref, KS_BENCH_NT, KS_BENCH_TMAX);
  double *tw = malloc(sizeof(double) * rep * 4);
  solve_out *r = malloc(sizeof(solve_out));
  if (!tw || !r) rc = KS_ENOMEM;
  double bestw[2] = {INFINITY, INFINITY}, bestr[2] = {NAN, NAN};
  int bestn[2] = {0, 0};
  const double levels[2] = {1e-4, 1e-6};
  for (int iN = 0; iN < nN && !rc; iN++)
    for (int iR = 0; iR < nR && !rc; iR++) {
      double sumw = 0, eT = 0, ea = 0, eTs = 0, eas = 0;
      long rhs = 0;
      for (int s = 0; s < ns && !rc; s++) {
        double *ws = tw, *su = tw + rep;
        /* the first run goes on to the steady state (errors, wall_total); the
           repeats time create + init + outputs only (the results are identical) */
        double Tst = NAN, a2st = NAN, wtot = NAN, ctot = NAN;
        long rhs1 = 0;
        int steady = 0;
        for (int k = 0; k < rep && !rc; k++) {
          rc = solve_once(c, Ns[iN], Rs[iR], T0s[s], k == 0, r);
          ws[k] = r->wall_t;
          su[k] = r->setup_s;
          if (k == 0) {
            Tst = r->Tst;
            a2st = r->a2st;
            wtot = r->wall_total;
            ctot = r->cpu_total;
            rhs1 = r->rhs;
            steady = r->steady_reached;
          }
        }
        if (rc) break;
        r->Tst = Tst;
        r->a2st = a2st;
        r->rhs = rhs1;
        r->steady_reached = steady;
        double e[4] = {0, 0, fabs(r->Tst - ref[s].Tst) / ref[s].Tst, fabs(r->a2st - ref[s].a2st)};
        for (int k = 0; k < KS_BENCH_NT; k++) {
          e[0] = fmax(e[0], fabs(r->T[k] - ref[s].T[k]) / ref[s].T[k]);
          e[1] = fmax(e[1], fabs(r->a2[k] - ref[s].a2[k]));
        }
        stat3 w = stat_of(ws, rep), sw = stat_of(su, rep);
        double row[16] = {Ns[iN], ks_solver_default_L(2, Ns[iN]), Rs[iR], T0s[s], w.med, w.min, w.max, sw.med,
                          wtot, ctot, (double)r->rhs, e[0], e[1], e[2], e[3], nref};
        rc = bench_row(c, t, row);
        say(c, "solver: N=%d rtol=%g T0=%g: %.2f s (min %.2f max %.2f), err T %.2e a2 %.2e T_st %.2e a2_st %.2e%s",
            Ns[iN], Rs[iR], T0s[s], w.med, w.min, w.max, e[0], e[1], e[2], e[3],
            r->steady_reached ? "" : " (steady_tol not reached)");
        sumw += w.med;
        rhs += r->rhs;
        eT = fmax(eT, e[0]);
        ea = fmax(ea, e[1]);
        eTs = fmax(eTs, e[2]);
        eas = fmax(eas, e[3]);
      }
      if (rc) break;
      sb_printf(&md, "| %d | %.0e | %.3g | %ld | %.1e | %.1e | %.1e | %.1e |\n", Ns[iN], Rs[iR], sumw, rhs, eT, ea,
                eTs, eas);
      double emax = fmax(fmax(eT, ea), fmax(eTs, eas));
      for (int l = 0; l < 2; l++)
        if (emax <= levels[l] && sumw < bestw[l]) {
          bestw[l] = sumw;
          bestn[l] = Ns[iN];
          bestr[l] = Rs[iR];
        }
    }
  free(tw);
  free(r);
  rc = close_tsv(c, &t, rc, path);
  sb_printf(&md, "\nCheapest configuration for each accuracy level (every error ≤ level):\n\n"
                 "| level | N | rtol | wall s |\n|---|---|---|---|\n");
  for (int l = 0; l < 2; l++) {
    if (isfinite(bestw[l]))
      sb_printf(&md, "| %.0e | %d | %.0e | %.3g |\n", levels[l], bestn[l], bestr[l], bestw[l]);
    else
      sb_printf(&md, "| %.0e | none of the measured | | |\n", levels[l]);
  }
  c->sum->sol_best_wall_1e4 = isfinite(bestw[0]) ? bestw[0] : NAN;
  c->sum->sol_best_wall_1e6 = isfinite(bestw[1]) ? bestw[1] : NAN;
  c->sum->sol_best_n_1e4 = bestn[0];
  c->sum->sol_best_n_1e6 = bestn[1];
  c->sum->sol_best_rtol_1e4 = bestr[0];
  c->sum->sol_best_rtol_1e6 = bestr[1];
  sb_printf(&md, "\n![solver](bench_solver.png)\n\n");
  if (!rc) rc = write_md(c, "bench_solver.md", &md);
  sb_free(&md);
  if (rc) return rc;
  char script[12288];
  const char *files[] = {path};
  snprintf(script, sizeof script,
           "set multiplot layout 1,2 title 'full solve, alpha = 0.8, d = 2 (points: rtol 1e-6 ... 1e-9)'\n"
           "set logscale xy\nset grid\nset key bottom left font ',9'\nset format y '1e%%L'\nf = file0\n"
           "set xlabel 'wall s (median; init + 40 output times)'\n"
           "set ylabel 'max_t |T - T_ref| / T_ref'\n"
           "plot for [n in '24 32 48 64'] f u ($1==n+0&&$4==200?$5:1/0):($12>1e-16?$12:1e-16) w lp pt 7 t 'N='.n.' T0=200', \\\n"
           "     for [n in '24 32 48 64'] f u ($1==n+0&&$4==10?$5:1/0):($12>1e-16?$12:1e-16) w lp pt 6 dt 2 t 'N='.n.' T0=10'\n"
           "set ylabel '|T_st - T_st,ref| / T_st,ref'\n"
           "plot for [n in '24 32 48 64'] f u ($1==n+0&&$4==200?$5:1/0):($14>1e-16?$14:1e-16) w lp pt 7 t 'N='.n.' T0=200', \\\n"
           "     for [n in '24 32 48 64'] f u ($1==n+0&&$4==10?$5:1/0):($14>1e-16?$14:1e-16) w lp pt 6 dt 2 t 'N='.n.' T0=10'\n"
           "unset multiplot\n");
  plot(c, "bench_solver.png", 1400, 600, script, 1, files);
  return KS_OK;
}

/* ------------------------------------------------------------------ */
/* DSMC                                                                */

static int dsmc_one(bctx *c, long N, long R, uint64_t seed, double T0, double tmax, int nout,
                    const ks_dsmc_results **res, ks_dsmc **h, double *wall, double *cpu) {
  ks_dsmc_options d = ks_dsmc_options_default();
  d.model.alpha = KS_BENCH_ALPHA;
  d.particles = N;
  d.runs = R;
  d.seed = seed;
  d.threads = c->o->threads;
  d.T0 = T0;
  d.tmax = tmax;
  d.nout = nout;
  char emsg[256] = "";
  int rc = ks_dsmc_create(&d, h, emsg, sizeof emsg);
  if (rc) {
    set_msg(c, "DSMC N=%ld R=%ld: %s", N, R, emsg);
    return rc;
  }
  double w0 = ks_wall_seconds(), c0 = ks_cpu_seconds();
  ks_dsmc_set_check(*h, ks_stop_check, NULL);
  rc = ks_dsmc_run(*h, res, NULL, NULL);
  *cpu = ks_cpu_seconds() - c0;
  *wall = ks_wall_seconds() - w0;
  if (rc == KS_ESTOPPED) set_msg(c, "interrupted: the rows above are complete");
  else if (rc) set_msg(c, "DSMC N=%ld R=%ld: %s", N, R, ks_strerror(rc));
  return rc;
}

static int part_dsmc(bctx *c) {
  const ks_bench_options *o = c->o;
  const int rep = o->repeat;
  static const long Nf[] = {250, 1000, 4000}, Rf[] = {100, 400, 1600};
  static const long Nq[] = {250, 1000}, Rq[] = {20, 80};
  const int nN = o->quick ? 2 : 3, nR = o->quick ? 2 : 3;
  const long *Ns = o->quick ? Nq : Nf, *Rs = o->quick ? Rq : Rf;
  static const char *const cols[] = {"particles", "runs", "threads", "wall_s_med", "wall_s_min", "wall_s_max",
                                     "cpu_s_med", "collisions_per_s", "T_end", "T_se_end", "rel_se_T_max",
                                     "a2_se_end", "work_const"};
  char path[4096], bpath[4096], extra[768];
  snprintf(extra, sizeof extra,
           "DSMC default scene: d = 2, alpha = 0.8, Gaussian T0 = 200, t in [0, 4], 40 outputs, threads %d; "
           "each repeat a new seed (1 .. repeats)\n"
           "wall_s: ks_dsmc_run (median, min, max); T_se_end: standard error of T at t = 4 (median over "
           "repeats); rel_se_T_max = max_t T_se/T; work_const = wall_s_med * (T_se_end/T_end)^2 "
           "(constant when the error falls as 1/sqrt(work))",
           o->threads);
  ks_tsv *t = NULL, *tb = NULL;
  int rc = open_tsv(c, "bench_dsmc.tsv", 13, cols, extra, &t, path, sizeof path);
  if (rc) return rc;
  strbuf md = {0};
  sb_printf(&md, "### DSMC: run time against standard error (α = 0.8, T0 = 200, t ≤ 4, %d threads)\n\n"
                 "From `bench_dsmc.tsv`; wall: median of %d runs with different seeds.\n\n"
                 "| particles | runs | wall s | collisions/s | se(T) at t = 4 | max_t se(T)/T | wall × (se/T)² |\n"
                 "|---|---|---|---|---|---|---|\n",
            o->threads, rep);
  double *v = malloc(sizeof(double) * rep * 6);
  double best_wc = INFINITY;
  long best_N = 0, best_R = 0;
  if (!v) rc = KS_ENOMEM;
  for (int iN = 0; iN < nN && !rc; iN++)
    for (int iR = 0; iR < nR && !rc; iR++) {
      double *w = v, *cp = v + rep, *se = v + 2 * rep, *rs = v + 3 * rep, *ase = v + 4 * rep, *cps = v + 5 * rep;
      double Tend = 0;
      int thr = 0;
      for (int k = 0; k < rep && !rc; k++) {
        ks_dsmc *h = NULL;
        const ks_dsmc_results *res = NULL;
        rc = dsmc_one(c, Ns[iN], Rs[iR], (uint64_t)(k + 1), 200.0, 4.0, 40, &res, &h, &w[k], &cp[k]);
        if (!rc) {
          int e = res->nt - 1;
          se[k] = res->T_se[e];
          ase[k] = res->a2_se[e];
          Tend += res->T[e] / rep;
          double m = 0;
          for (int i = 1; i < res->nt; i++) m = fmax(m, res->T_se[i] / res->T[i]);
          rs[k] = m;
          cps[k] = res->collisions / w[k];
          thr = res->threads;
        }
        ks_dsmc_free(&h);
      }
      if (rc) break;
      stat3 sw = stat_of(w, rep), sc = stat_of(cp, rep), sse = stat_of(se, rep), srs = stat_of(rs, rep),
            sa = stat_of(ase, rep), scs = stat_of(cps, rep);
      double wc = sw.med * (sse.med / Tend) * (sse.med / Tend);
      double row[13] = {Ns[iN], Rs[iR], thr, sw.med, sw.min, sw.max, sc.med, scs.med, Tend, sse.med, srs.med,
                        sa.med, wc};
      rc = bench_row(c, t, row);
      say(c, "dsmc: N=%ld R=%ld: %.3f s (min %.3f max %.3f), se(T) at t=4 %.3g, work const %.3g", Ns[iN], Rs[iR],
          sw.med, sw.min, sw.max, sse.med, wc);
      sb_printf(&md, "| %ld | %ld | %.3g | %.3g | %.2g | %.2g | %.2g |\n", Ns[iN], Rs[iR], sw.med, scs.med,
                sse.med, srs.med, wc);
      if (wc < best_wc) {
        best_wc = wc;
        best_N = Ns[iN];
        best_R = Rs[iR];
      }
    }
  if (!rc && isfinite(best_wc))
    sb_printf(&md, "\nSmallest wall × (se/T)² (least statistical error for a given wall time): N = %ld, R = %ld. "
                   "The finite-N bias below adds b/N to the error of a steady T, independent of R.\n",
              best_N, best_R);
  rc = close_tsv(c, &t, rc, path);
  /* finite-N bias of the steady temperature */
  static const long BNf[] = {250, 1000, 4000}, BNq[] = {250, 1000};
  const long *BN = o->quick ? BNq : BNf;
  const int nB = o->quick ? 2 : 3;
  const double NR = o->quick ? 1e5 : 2e6, tmax = o->quick ? 6.0 : 8.0, tburn = 3.0;
  const int nout = o->quick ? 60 : 80;
  double x[3], y[3], wgt[3];
  if (!rc) {
    static const char *const bcols[] = {"particles", "runs", "repeats", "T_st", "T_st_se", "a2_st", "a2_st_se",
                                        "wall_s_med"};
    ks_model m = ks_model_default();
    m.alpha = KS_BENCH_ALPHA;
    ks_sonine *so = NULL;
    ks_sonine_steady sst;
    rc = ks_sonine_create(&m, &so);
    if (!rc) rc = ks_sonine_steady_state(so, &sst);
    ks_sonine_free(&so);
    snprintf(extra, sizeof extra,
             "DSMC steady temperature against N: alpha = 0.8, Gaussian start at the Sonine T_st = %.6g, "
             "t in [0, %g], %d outputs; per repeat (seeds 101 ..) the plateau mean over t >= %g; T_st, a2_st: "
             "mean over the repeats, *_se: their standard error (sd/sqrt(repeats)); particles x runs = %g\n"
             "fit T_st(N) = T_inf - b/N weighted with 1/se^2 (see the last comment lines)",
             sst.T_st, tmax, nout, tburn, NR);
    if (!rc) rc = open_tsv(c, "bench_dsmc_bias.tsv", 8, bcols, extra, &tb, bpath, sizeof bpath);
    for (int iN = 0; iN < nB && !rc; iN++) {
      long R = (long)(NR / BN[iN]);
      double *Tp = v, *ap = v + rep, *w = v + 2 * rep;
      for (int k = 0; k < rep && !rc; k++) {
        ks_dsmc *h = NULL;
        const ks_dsmc_results *res = NULL;
        double cpu;
        rc = dsmc_one(c, BN[iN], R, (uint64_t)(101 + k), sst.T_st, tmax, nout, &res, &h, &w[k], &cpu);
        if (!rc) {
          double sT = 0, sa = 0;
          int n = 0;
          for (int i = 0; i < res->nt; i++)
            if (res->t[i] >= tburn) {
              sT += res->T[i];
              sa += res->a2[i];
              n++;
            }
          Tp[k] = sT / n;
          ap[k] = sa / n;
        }
        ks_dsmc_free(&h);
      }
      if (rc) break;
      double mT = 0, ma = 0, vT = 0, va = 0;
      for (int k = 0; k < rep; k++) {
        mT += Tp[k] / rep;
        ma += ap[k] / rep;
      }
      for (int k = 0; k < rep; k++) {
        vT += (Tp[k] - mT) * (Tp[k] - mT) / (rep - 1);
        va += (ap[k] - ma) * (ap[k] - ma) / (rep - 1);
      }
      double seT = sqrt(vT / rep), sea = sqrt(va / rep);
      stat3 sw = stat_of(w, rep);
      double row[8] = {BN[iN], R, rep, mT, seT, ma, sea, sw.med};
      rc = bench_row(c, tb, row);
      x[iN] = 1.0 / BN[iN];
      y[iN] = mT;
      wgt[iN] = 1.0 / (seT * seT > 0 ? seT * seT : 1e-30);
      say(c, "dsmc bias: N=%ld R=%ld: T_st %.6g +- %.2g, a2_st %.5g +- %.2g", BN[iN], R, mT, seT, ma, sea);
    }
    if (!rc) {
      double c0, c1, cov00, cov01, cov11, chisq;
      if (gsl_fit_wlinear(x, 1, wgt, 1, y, 1, (size_t)nB, &c0, &c1, &cov00, &cov01, &cov11, &chisq) == 0) {
        double red = nB > 2 ? fmax(1.0, chisq / (nB - 2)) : 1.0;
        c->sum->mc_T_inf = c0;
        c->sum->mc_T_inf_se = sqrt(cov00 * red);
        c->sum->mc_b = -c1;
        c->sum->mc_b_se = sqrt(cov11 * red);
        char line[300];
        snprintf(line, sizeof line, "fit: T_inf = %.8g +- %.3g, b = %.5g +- %.3g, chi2 = %.3g with %d dof%s",
                 c0, c->sum->mc_T_inf_se, -c1, c->sum->mc_b_se, chisq, nB - 2,
                 nB > 2 ? " (errors scaled by max(1, chi2/dof))" : " (two points: exact fit)");
        rc = ks_tsv_comment(tb, line);
        say(c, "dsmc bias: %s", line);
      }
    }
    rc = close_tsv(c, &tb, rc, bpath);
  }
  free(v);
  if (!rc) {
    sb_printf(&md, "\nFinite-N bias of the steady temperature (`bench_dsmc_bias.tsv`; N × R = %g, plateau "
                   "t ≥ %g, %d independent repeats): T_st(N) = T_inf − b/N with T_inf = %.5f ± %.5f, b = %.3g ± %.2g.\n\n"
                   "![dsmc](bench_dsmc.png)\n\n",
              NR, tburn, rep, c->sum->mc_T_inf, c->sum->mc_T_inf_se, c->sum->mc_b, c->sum->mc_b_se);
    rc = write_md(c, "bench_dsmc.md", &md);
  }
  sb_free(&md);
  if (rc) return rc;
  char script[12288];
  const char *files[] = {path, bpath};
  snprintf(script, sizeof script,
           "set multiplot layout 1,2 title 'DSMC, alpha = 0.8'\n"
           "set grid\nset key top right font ',9'\nf = file0\ng = file1\n"
           "set logscale xy\nset xlabel 'wall s (median)'\nset ylabel 'standard error of T at t = 4'\n"
           "plot for [n in '250 1000 4000'] f u ($1==n+0?$4:1/0):10 w lp pt 7 t 'N = '.n\n"
           "unset logscale\nset xlabel '1/N'\nset ylabel 'steady T (plateau mean)'\n"
           "Ti = %.17g\nb = %.17g\nset offsets graph 0, graph 0.08, graph 0.08, graph 0.08\nset xrange [0:*]\n"
           "plot g u (1.0/$1):4:5 w yerrorbars pt 7 t 'DSMC', Ti - b*x w l t 'T_inf - b/N'\n"
           "unset multiplot\n",
           c->sum->mc_T_inf, c->sum->mc_b);
  plot(c, "bench_dsmc.png", 1400, 600, script, 2, files);
  return KS_OK;
}

/* ------------------------------------------------------------------ */
/* Sonine theory against the solver                                   */

typedef struct {
  double T, a2, lambda, lambda_se, zeta_floor, wall;
  int fit_points;
} son_solver_row;

/* The solver's steady state and lambda at one alpha: relaxation from a
 * Gaussian at 1.3 T_st(Sonine) with |zeta| < 1e-10 as the stop, zeta(s)
 * sampled every 0.5/lambda0; lambda by the solver's one procedure
 * (ks_solver_fit_lambda, as the table). */
static int son_solver(bctx *c, double alpha, int grid, double T0, double lam0, son_solver_row *r) {
  ks_grid g = {2, grid, ks_solver_default_L(2, grid)};
  ks_model m = ks_model_default();
  m.alpha = alpha;
  ks_solver_options so;
  ks_solver_options_default(&g, &so);
  so.threads = c->o->threads;
  so.steady_tol = 1e-10;
  so.s_max = 30.0 / lam0 + 20.0;
  ks_solver *S = NULL;
  ks_init gauss = {.kind = KS_INIT_GAUSS};
  double w0 = ks_wall_seconds();
  int rc = ks_solver_create(&g, &m, &so, &S);
  if (!rc) rc = ks_solver_init(S, &gauss, T0);
  ks_solver_run_options ro;
  ks_solver_run_options_default(&ro);
  ro.ds = 0.5 / lam0;
  ro.tail_warn = 0;
  ro.lambda_ref = lam0;
  ks_solver_run_result rr;
  memset(&rr, 0, sizeof rr);
  if (!rc) rc = ks_solver_run(S, &ro, &rr);
  if (rc) {
    set_msg(c, "sonine: solver at alpha = %g: %s: %s", alpha, ks_strerror(rc), S ? ks_solver_error(S) : "");
  } else {
    r->T = rr.fin.T;
    r->a2 = rr.fin.a2;
    r->zeta_floor = rr.lambda.zeta_floor;
    r->lambda = rr.lambda.lambda;
    r->lambda_se = rr.lambda.err;
    r->fit_points = rr.lambda.used;
  }
  r->wall = ks_wall_seconds() - w0;
  ks_solver_run_result_free(&rr);
  ks_solver_free(&S);
  return rc;
}

static int part_sonine(bctx *c) {
  const ks_bench_options *o = c->o;
  static const double Af[] = {0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99}, Aq[] = {0.5, 0.8};
  const int nA = o->quick ? 2 : 7;
  const double *As = o->quick ? Aq : Af;
  const int grid = o->quick ? 48 : 64;
  double *us = malloc(sizeof(double) * o->repeat);
  int rc = us ? KS_OK : KS_ENOMEM;
  /* timing of the theory itself: workspace creation + steady state */
  for (int k = 0; k < o->repeat && !rc; k++) {
    ks_model m = ks_model_default();
    ks_sonine *s = NULL;
    ks_sonine_steady st;
    double w0 = ks_wall_seconds();
    rc = ks_sonine_create(&m, &s);
    if (!rc) rc = ks_sonine_steady_state(s, &st);
    us[k] = 1e6 * (ks_wall_seconds() - w0);
    ks_sonine_free(&s);
  }
  stat3 sus = stat_of(us, o->repeat);
  free(us);
  static const char *const cols[] = {"alpha", "T_sonine", "T_solver", "rel_err_T", "a2_sonine", "a2_solver",
                                     "err_a2", "lambda_sonine", "lambda_solver", "lambda_solver_se",
                                     "rel_err_lambda", "zeta_floor", "fit_points", "solver_wall_s",
                                     "sonine_us_med"};
  char path[4096], extra[900];
  snprintf(extra, sizeof extra,
           "Sonine model error against the solver: d = 2; Sonine: ks_sonine_steady_state (T_st, a2_st, lambda "
           "of (3.22)); solver: N = %d, L = ks_solver_default_L, ks_solver_options_default, relaxed from a "
           "Gaussian at 1.3 T_st(Sonine) to |zeta| < 1e-10 (or s = 30/lambda + 20), zeta(s) sampled every "
           "0.5/lambda; lambda_solver, lambda_solver_se, zeta_floor: the solver's one lambda procedure "
           "ks_solver_fit_lambda (ks_solver.h; the table's): window max(300 zeta_floor, 1e-14) <= zeta <= "
           "1e-3 lambda_sonine, zeta_floor = max |zeta| over s >= 20/lambda_sonine, error = max(fit standard "
           "error, difference of the fits over the two halves of the window) (-1: no fit window)\n"
           "rel_err_T = (T_sonine - T_solver)/T_solver, err_a2 = a2_sonine - a2_solver, rel_err_lambda likewise "
           "(-1 without a fit); sonine_us_med: ks_sonine_create + steady state at alpha = 0.8, median of the "
           "repeats, microseconds",
           grid);
  ks_tsv *t = NULL;
  if (!rc) rc = open_tsv(c, "bench_sonine.tsv", 15, cols, extra, &t, path, sizeof path);
  if (rc) {
    return rc;
  }
  strbuf md = {0};
  sb_printf(&md, "### Sonine theory against the solver (d = 2, solver N = %d)\n\n"
                 "From `bench_sonine.tsv`. The theory takes %.3g µs (workspace + steady state, median). "
                 "Errors: Sonine − solver (relative for T_st and λ).\n\n"
                 "| α | T_st Sonine | T_st solver | rel. error | a₂,st Sonine | a₂,st solver | error | λ Sonine | λ solver | rel. error |\n"
                 "|---|---|---|---|---|---|---|---|---|---|\n",
            grid, sus.med);
  double mT = 0, ma = 0, ml = 0;
  int nok = 0;
  for (int k = 0; k < nA && !rc; k++) {
    ks_model m = ks_model_default();
    m.alpha = As[k];
    ks_sonine *so = NULL;
    ks_sonine_steady st;
    rc = ks_sonine_create(&m, &so);
    if (!rc) rc = ks_sonine_steady_state(so, &st);
    ks_sonine_free(&so);
    if (rc) break;
    son_solver_row r;
    int r1 = son_solver(c, As[k], grid, 1.3 * st.T_st, st.lambda, &r);
    if (r1) {
      char line[700];
      snprintf(line, sizeof line, "alpha = %g: no solver result (%s)", As[k], c->msg ? c->msg : "");
      say(c, "%s", line);
      rc = ks_tsv_comment(t, line);
      if (c->msg) c->msg[0] = 0;
      continue;
    }
    nok++;
    double eT = (st.T_st - r.T) / r.T, ea = st.a2_st - r.a2;
    double el = isfinite(r.lambda) ? (st.lambda - r.lambda) / r.lambda : -1;
    double row[15] = {As[k], st.T_st, r.T, eT, st.a2_st, r.a2, ea, st.lambda, isfinite(r.lambda) ? r.lambda : -1,
                      isfinite(r.lambda_se) ? r.lambda_se : -1, el, r.zeta_floor, r.fit_points, r.wall, sus.med};
    rc = bench_row(c, t, row);
    say(c, "sonine: alpha = %g: T_st %.8g (Sonine %.6g, %+.2e), a2_st %.6f (Sonine %.6f), lambda %.6g +- %.2g "
           "(Sonine %.6g; %d points), zeta floor %.1e, %.1f s",
        As[k], r.T, st.T_st, eT, r.a2, st.a2_st, r.lambda, r.lambda_se, st.lambda, r.fit_points,
        r.zeta_floor, r.wall);
    mT = fmax(mT, fabs(eT));
    ma = fmax(ma, fabs(ea));
    if (isfinite(r.lambda)) ml = fmax(ml, fabs(el));
    if (isfinite(r.lambda))
      sb_printf(&md, "| %g | %.6g | %.8g | %+.2e | %.4f | %.4f | %+.4f | %.5f | %.5f ± %.1g | %+.2e |\n", As[k],
                st.T_st, r.T, eT, st.a2_st, r.a2, ea, st.lambda, r.lambda, r.lambda_se, el);
    else
      sb_printf(&md, "| %g | %.6g | %.8g | %+.2e | %.4f | %.4f | %+.4f | %.5f | no fit | – |\n", As[k], st.T_st,
                r.T, eT, st.a2_st, r.a2, ea, st.lambda);
  }
  if (!rc && !nok) {
    set_msg(c, "sonine: the solver failed for every alpha");
    rc = KS_ECONV;
  }
  if (!rc) {
    c->sum->son_max_rel_err_T = mT;
    c->sum->son_max_abs_err_a2 = ma;
    c->sum->son_max_rel_err_lambda = ml;
  }
  rc = close_tsv(c, &t, rc, path);
  sb_printf(&md, "\nλ solver: fit of ζ(s) ∝ e^{−λ s} over the late decay above the numerical floor of ζ; ± the larger of "
                 "the fit error and half the difference between the two halves of the fit window.\n\n"
                 "![sonine](bench_sonine.png)\n\n");
  if (!rc) rc = write_md(c, "bench_sonine.md", &md);
  sb_free(&md);
  if (rc) return rc;
  char script[12288];
  const char *files[] = {path};
  snprintf(script, sizeof script,
           "set title 'first Sonine approximation against the solver (d = 2)'\nset grid\nset logscale y\n"
           "set format y '1e%%L'\nset key top left\nset xlabel 'alpha'\nset ylabel 'model error'\nf = file0\n"
           "plot f u 1:(abs($4)) w lp pt 7 t '|T_st| rel.', f u 1:(abs($7)) w lp pt 5 t '|a2_st| abs.', "
           "f u 1:($11==-1?1/0:abs($11)) w lp pt 9 t '|lambda| rel.'\n");
  plot(c, "bench_sonine.png", 900, 600, script, 1, files);
  return KS_OK;
}

/* ------------------------------------------------------------------ */

void ks_bench_options_default(ks_bench_options *o) {
  memset(o, 0, sizeof *o);
  o->parts = KS_BENCH_ALL;
  o->repeat = KS_BENCH_REPEAT_MIN;
  o->threads = 2;
  o->plots = 1;
  o->reuse_reference = 1;
}

/* bench_tables.md: the part tables present in the folder, in a fixed order. */
static int write_tables(bctx *c) {
  static const char *const parts[] = {"bench_operator.md", "bench_scaling.md", "bench_threads.md",
                                      "bench_solver.md", "bench_dsmc.md", "bench_sonine.md"};
  strbuf b = {0};
  sb_printf(&b, "<!-- generated by kinsolve bench; each section comes from the part's last run -->\n"
                "## Benchmarks (kinsolve bench%s)\n\nMachine of the last run:\n\n```\n%s\n```\n\n",
            c->o->quick ? " --quick" : "", c->machine);
  for (int k = 0; k < 6; k++) {
    char path[4096];
    if (ks_path_join(path, sizeof path, c->o->out, parts[k])) continue;
    FILE *f = fopen(path, "r");
    if (!f) continue;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf - 1, f)) > 0) {
      buf[n] = 0;
      sb_printf(&b, "%s", buf);
    }
    fclose(f);
  }
  int rc = write_md(c, "bench_tables.md", &b);
  sb_free(&b);
  return rc;
}

int ks_bench_run(const ks_bench_options *o, ks_bench_summary *sum, char *msg, size_t msglen) {
  if (msg && msglen) msg[0] = 0;
  if (!o || !sum || !o->out || !o->out[0]) {
    if (msg) snprintf(msg, msglen, "no output folder");
    return KS_EINVAL;
  }
  if (o->repeat < KS_BENCH_REPEAT_MIN || o->repeat > KS_BENCH_REPEAT_MAX) {
    if (msg) snprintf(msg, msglen, "repeat %d outside [%d, %d]", o->repeat, KS_BENCH_REPEAT_MIN, KS_BENCH_REPEAT_MAX);
    return KS_EINVAL;
  }
  if (o->threads < 1 || o->threads > 256 || !(o->parts & KS_BENCH_ALL) || (o->parts & ~KS_BENCH_ALL)) {
    if (msg) snprintf(msg, msglen, "bad threads or parts");
    return KS_EINVAL;
  }
  memset(sum, 0, sizeof *sum);
  double *nan_fields[] = {&sum->wall_s, &sum->op_ms_n64, &sum->op_cpu_ms_n64, &sum->op_fft_bound_ms_n64,
                          &sum->op_gauss_err_n64, &sum->op_ref_err_n64, &sum->scale_p2, &sum->scale_p2_se,
                          &sum->scale_p2_expected, &sum->scale_p3, &sum->scale_p3_se, &sum->scale_p3_expected,
                          &sum->thr_speedup_op2, &sum->thr_speedup_op3, &sum->thr_speedup_fft, &sum->sol_ref_rtol,
                          &sum->sol_best_wall_1e4, &sum->sol_best_wall_1e6, &sum->sol_best_rtol_1e4,
                          &sum->sol_best_rtol_1e6, &sum->mc_T_inf, &sum->mc_T_inf_se, &sum->mc_b, &sum->mc_b_se,
                          &sum->son_max_rel_err_T, &sum->son_max_abs_err_a2, &sum->son_max_rel_err_lambda};
  for (size_t k = 0; k < sizeof nan_fields / sizeof *nan_fields; k++) *nan_fields[k] = NAN;
  if (ks_mkdir_p(o->out)) {
    if (msg) snprintf(msg, msglen, "cannot create %s", o->out);
    return KS_EIO;
  }
  bctx c = {o, sum, "", msg, msglen};
  machine_info(&c);
  double w0 = ks_wall_seconds();
  int rc = KS_OK;
  static const struct {
    unsigned bit;
    int (*fn)(bctx *);
    const char *name;
  } parts[] = {{KS_BENCH_OPERATOR, part_operator, "operator"}, {KS_BENCH_SCALING, part_scaling, "scaling"},
               {KS_BENCH_THREADS, part_threads, "threads"},    {KS_BENCH_SOLVER, part_solver, "solver"},
               {KS_BENCH_DSMC, part_dsmc, "dsmc"},             {KS_BENCH_SONINE, part_sonine, "sonine"}};
  for (size_t k = 0; k < sizeof parts / sizeof *parts && !rc; k++) {
    if (!(o->parts & parts[k].bit)) continue;
    double p0 = ks_wall_seconds();
    say(&c, "== %s ==", parts[k].name);
    rc = parts[k].fn(&c);
    say(&c, "== %s: %s (%.1f s) ==", parts[k].name, rc ? "FAILED" : "done", ks_wall_seconds() - p0);
  }
  int trc = rc == KS_ESTOPPED ? KS_OK : write_tables(&c); /* no summary of a part run */
  if (!rc) rc = trc;
  sum->wall_s = ks_wall_seconds() - w0;
  return rc;
}
