/* cmd_solve.c — `kinsolve [solve]`: deterministic spectral solution of the
 * scaled kinetic equation (3.5) (library: ks_solver.h) for one or more
 * initial temperatures; TSVs, snapshots, temperature.png with the Sonine
 * T(t) (ks_sonine_temperature) overlaid, a summary table on stderr and
 * optionally JSON on stdout.  Default scene (paper Fig. 2): d = 2,
 * alpha = 0.8, Gaussian initial states at T0 = 200 and 10, to steady state. */
#include "cli.h"

#include "kinsolve/ks_io.h"
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <fftw3.h>
#include <omp.h>

#define MAX_T0 16
#define KS_COLD_DSTAR_SOLVE 1.0 /* refused above this Delta*_0 (issue 12) */
#define MAX_TIMES 4096

static const char help[] =
    "Usage: kinsolve [solve] [OPTIONS]\n\n"
    "Integrates d phi/ds = J[phi; Delta*] - (zeta/2) div(c phi), d(Delta*)/ds = (zeta/2) Delta*,\n"
    "dt/ds = Delta* (s of (3.19)) with CVODE on an N^d grid in c; T = 1/(2 Delta*^2).\n\n"
    "Scene:\n"
    "  --T0 LIST        initial temperatures, comma-separated, 1e-6..1e8 (default 200,10)\n"
    "  --init SPEC      gauss | square | bigauss:TX,TY[,TZ] | file:PATH (default gauss)\n"
    "  --hcs            no energy injection (Delta = 0): homogeneous cooling state,\n"
    "                   T in units of T(0) (one run, T0 = 1); needs alpha < 1\n"
    "Grid and operator:\n"
    "  --grid N         points per axis, even, 8..512 (default 64 in 2D, 32 in 3D)\n"
    "  --L L            half-width of the box [-L,L)^d, 2..100 (default 2 + 0.7 sqrt(N) in 2D,\n"
    "                   the operator's rule ks_grid_default_L = 1.28 sqrt(N) in 3D)\n"
    "  --threads K      threads, 0..64 (default 0 = all cores): the runs (one per T0)\n"
    "                   go in parallel, spare threads go to each collision operator\n"
    "  --dirs M         directions of the collision quadrature, 4..4096 (default 16 in 2D,\n"
    "                   the operator's 72 in 3D)\n"
    "  --lr-tol E       singular-value cut of the operator's low-rank expansion, 0 < E < 1\n"
    "                   (default 1e-6 in 2D, the operator's 1e-4 in 3D)\n"
    "  --patient        FFTW_PATIENT planning (slower start, faster transforms)\n"
    "Integrator:\n"
    "  --method M       bdf (BDF + GMRES, default) | adams (Adams + fixed point)\n"
    "  --rtol R         relative tolerance, 1e-14..1e-2 (default 1e-8)\n"
    "  --tol E          accuracy-driven: the cheapest grid/directions/rtol whose measured\n"
    "                   T(t) error on the default scene is <= E, 1e-8..1e-2 (2D only)\n"
    "  --atol A         absolute tolerance on phi relative to max phi, 1e-18..1e-2 (default 1e-12)\n"
    "  --filter P       exponential drift filter order (even, 0 = off, default 0)\n"
    "  --absorb K       rate of the moment-free edge absorber, 0..1000 (default 1; 0 = off)\n"
    "  --absorb-r X     the absorber acts beyond |c| = X L, 0.1..1.4 (default 0.7)\n"
    "  --absorb-heat K  extra absorber rate per unit contraction -zeta > 0 (heating),\n"
    "                   0..1e5 (default 400)\n"
    "  --init-filter P  filter order for square/file data (even, 0 = off, default 8)\n"
    "  --fp-accel M     Anderson vectors of the Adams fixed-point solver, 0..20 (default 0)\n"
    "  --max-order Q    maximum method order, 0..12 (default 0 = CVODE's: 5 BDF, 12 Adams)\n"
    "  --max-steps K    CVODE steps per output interval, 1..1e9 (default 2e6)\n"
    "Output times (default: every --ds in s until steady state):\n"
    "  --tmax T         rows at --nout equally spaced physical times up to T (root finding)\n"
    "  --nout K         number of rows with --tmax, 1..4096 (default 200)\n"
    "  --times LIST     rows at these physical times (increasing)\n"
    "  --ds D           row spacing in s without --tmax/--times, 1e-3..100 (default 2)\n"
    "  --smax S         never integrate past s = S, 1e-3..1e6 (default 2000; 40 with --hcs)\n"
    "  --steady-tol E   stop when |dT/ds|/T < E, 0..1 (default 1e-7; 0 = never)\n"
    "  --snapshots LIST full-grid and angular-average snapshots at the first output row\n"
    "                   at or after each of these physical times (a final one is always\n"
    "                   written; the full-grid TSV is a valid --init file:PATH)\n"
    "  --out DIR        output folder (default out)\n"
    "  --no-plot        do not draw temperature.png\n"
    "  --cold-unresolved  run a cold start with Delta*_0 > 1 (T0 < 0.5) anyway; its\n"
    "                   transient is not resolved (use kinsolve coldstart)\n"
    "  --strict         fail (status 1) when the mass near the box edge exceeds 1e-8\n"
    "                   (default: a warning): the box is too small for the tails\n"
    "  --json           summary as JSON on stdout\n"
    "  --verbose        integrator statistics on stderr\n";

typedef struct {
  double T0;
  ks_solver_run_result rr;
} run_result;

typedef struct {
  ks_model m;
  ks_grid g;
  ks_solver_options so;
  ks_init init;
  double T0[MAX_T0];
  int nT0;
  double times[MAX_TIMES];
  int ntimes;
  double snaps[64];
  int nsnaps;
  double ds;
  const char *out;
  int json, verbose, plot, strict;
} solve_cfg;

/* Solver of run i, created and initialised from this (one) thread, as FFTW
 * plans must be. */
static int make_run(const solve_cfg *c, int threads, run_result *r, ks_solver **out) {
  char msg[512] = "";
  ks_solver_options so = c->so;
  so.threads = threads;
  int rc = ks_solver_create(&c->g, &c->m, &so, out);
  if (rc) {
    snprintf(r->rr.reason, sizeof r->rr.reason, "solver set-up failed (%s)", ks_strerror(rc));
    return rc;
  }
  rc = ks_solver_init(*out, &c->init, r->T0, msg, sizeof msg);
  if (rc) {
    snprintf(r->rr.reason, sizeof r->rr.reason, "initial state: %s", msg);
    ks_solver_free(out);
  }
  return rc;
}

static int one_run(const solve_cfg *c, int irun, ks_solver *S, run_result *r) {
  char comment[600];
  snprintf(comment, sizeof comment,
           "kinsolve solve: dim=%d alpha=%.17g ge=%.17g grid=%d L=%.17g T0=%.17g hcs=%d "
           "method=%s rtol=%g atol=%g filter=%d dirs=%d\n"
           "units: m = Delta = 1, t in l/Delta, s of (3.19); zeta_star = -dlnT/ds / g_e; "
           "min_phi = min/max; mass_err = int phi - 1; tail_mass = int |phi| where "
           "max_i |c_i| > %g L",
           c->m.dim, c->m.alpha, c->m.ge, c->g.n, c->g.L, r->T0, c->so.hcs,
           c->so.method == KS_SOLVER_BDF ? "bdf" : "adams", c->so.rtol, c->so.atol,
           c->so.filter_order, c->so.collision.n_dirs, KS_SOLVER_TAIL_LAYER);
  ks_solver_run_options ro;
  ks_solver_run_options_default(&ro);
  ro.times = c->times;
  ro.ntimes = c->ntimes;
  ro.ds = c->ds;
  ro.snaps = c->snaps;
  ro.nsnaps = c->nsnaps;
  ro.out_dir = c->out;
  ro.index = irun;
  ro.comment = comment;
  ro.fit_lo = fmax(1e-8, 30 * c->so.steady_tol);
  ro.fit_hi = c->so.hcs ? 0.0 : 1e-3;
  ro.strict = c->strict;
  return ks_solver_run(S, &ro, &r->rr);
}

/* Sonine T(t) at the run's rows; writes sonine_<i>.tsv.  Returns KS_OK or a
 * status (the overlay is then omitted). */
static int sonine_curve(const solve_cfg *c, int irun, const run_result *r, ks_sonine *son,
                        double *tend) {
  FILE *fp = fopen(r->rr.tsv, "r");
  if (!fp) return KS_EIO;
  int cap = 1024, n = 0;
  double *t = malloc(cap * sizeof(double));
  char line[4096];
  int header = 0;
  while (fgets(line, sizeof line, fp)) {
    if (line[0] == '#') continue;
    if (!header) {
      header = 1;
      continue;
    }
    if (n == cap) t = realloc(t, (cap *= 2) * sizeof(double));
    t[n++] = strtod(line, NULL);
  }
  fclose(fp);
  if (n < 2) {
    free(t);
    return KS_EINVAL;
  }
  *tend = t[n - 1];
  double *Th = malloc(n * sizeof(double)), *Tz = malloc(n * sizeof(double));
  double *ah = malloc(n * sizeof(double));
  int rc = ks_sonine_temperature(son, r->T0, KS_SONINE_A2_HYDRO, 0.0, t, n, Th, NULL, ah);
  if (!rc) rc = ks_sonine_temperature(son, r->T0, KS_SONINE_A2_ZERO, 0.0, t, n, Tz, NULL, NULL);
  if (!rc) {
    char name[64], path[1300];
    snprintf(name, sizeof name, "sonine_%d.tsv", irun);
    ks_path_join(path, sizeof path, c->out, name);
    const char *names[] = {"t", "T_sonine", "T_gauss", "a2bar_sonine"};
    ks_tsv *ts = NULL;
    rc = ks_tsv_open(&ts, path, 4, names, "Sonine theory (ks_sonine_temperature): T(t) with "
                                           "abar2(Delta*) (Fig. 2) and with a2 = 0 (Fig. 3)");
    for (int i = 0; i < n && !rc; i++) {
      double v[4] = {t[i], Th[i], Tz[i], isfinite(ah[i]) ? ah[i] : 0.0};
      rc = ks_tsv_row(ts, v);
    }
    if (!rc) rc = ks_tsv_finish(ts, NULL);
    ks_tsv_free(&ts);
  }
  free(t);
  free(Th);
  free(Tz);
  free(ah);
  return rc;
}

static void plot(const solve_cfg *c, const run_result *res, const int *have_son) {
  char script[16384], png[1300];
  int len = 0;
  len += snprintf(script + len, sizeof script - len,
                  "set multiplot layout 2,1\nset grid\nset key outside right\n"
                  "set xlabel 't  [l/Delta]'\nset ylabel 'T  [m Delta^2]'\nset logscale y\n"
                  "set title 'kinsolve: d=%d, alpha=%g, N=%d (points: spectral solver, "
                  "lines: Sonine)'\nplot ",
                  c->m.dim, c->m.alpha, c->g.n);
  /* file(2i) = run_i.tsv, file(2i+1) = sonine_i.tsv */
  char(*paths)[1300] = calloc((size_t)2 * c->nT0, sizeof *paths);
  const char **files = calloc((size_t)2 * c->nT0, sizeof *files);
  if (!paths || !files) {
    free(paths);
    free(files);
    return;
  }
  int nf = 0;
  for (int i = 0; i < c->nT0; i++) {
    snprintf(paths[2 * i], sizeof paths[0], "%s/run_%d.tsv", c->out, i);
    snprintf(paths[2 * i + 1], sizeof paths[0], "%s/sonine_%d.tsv", c->out, i);
    files[2 * i] = paths[2 * i];
    files[2 * i + 1] = have_son[i] ? paths[2 * i + 1] : paths[2 * i];
    nf += 2;
  }
  for (int i = 0; i < c->nT0; i++) {
    len += snprintf(script + len, sizeof script - len,
                    "%sfile%d u 1:3 w lp pt 7 ps 0.4 lc %d t 'T0=%g'", i ? ", " : "", 2 * i, i + 1,
                    res[i].T0);
    if (have_son[i])
      len += snprintf(script + len, sizeof script - len,
                      ", file%d u 1:2 w l lw 2 dt 2 lc %d t 'Sonine'", 2 * i + 1, i + 1);
  }
  len += snprintf(script + len, sizeof script - len,
                  "\nunset logscale y\nset ylabel 'a_2'\nset title ''\nplot ");
  for (int i = 0; i < c->nT0; i++) {
    len += snprintf(script + len, sizeof script - len,
                    "%sfile%d u 1:5 w lp pt 7 ps 0.4 lc %d t 'T0=%g'", i ? ", " : "", 2 * i, i + 1,
                    res[i].T0);
    if (have_son[i])
      len += snprintf(script + len, sizeof script - len,
                      ", file%d u 1:4 w l lw 2 dt 2 lc %d t 'abar2 Sonine'", 2 * i + 1, i + 1);
  }
  snprintf(script + len, sizeof script - len, "\nunset multiplot\n");
  ks_path_join(png, sizeof png, c->out, "temperature.png");
  int rc = len < (int)sizeof script ? ks_plot_png(png, 1000, 900, script, nf, files) : KS_EINVAL;
  free(paths);
  free(files);
  if (rc) fprintf(stderr, "kinsolve: warning: temperature.png not drawn (%s)\n", ks_strerror(rc));
}

int ks_cmd_solve(int argc, char **argv) {
  solve_cfg c;
  memset(&c, 0, sizeof c);
  c.m = ks_model_default();
  c.T0[0] = 200.0;
  c.T0[1] = 10.0;
  c.nT0 = 2;
  c.ds = 2.0;
  c.out = "out";
  c.plot = 1;
  int grid = 0, have_T0 = 0, hcs = 0, method = 1, nout = 200, have_smax = 0;
  int filter = 0, init_filter = 8, threads = 0, have_tmax = 0;
  long max_steps = 2000000;
  int max_order = 0, fp_accel = 0, dirs = 0, patient = 0, have_rtol = 0;
  double lr_tol = 0, tol = 0;
  double absorb = KS_SOLVER_ABSORB, absorb_r = KS_SOLVER_ABSORB_R, absorb_heat = KS_SOLVER_ABSORB_HEAT, L = 0, rtol = 1e-8, atol = 1e-12, tmax = 0, smax = 2000, steady_tol = 1e-7;
  const char *init = "gauss";
  int rc = 0, cold_ok = 0;
  for (int i = 1; i < argc; i++) {
    const char *v;
    int r;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      printf("%s\n%s", help, ks_cli_model_help);
      return KS_EXIT_OK;
    }
    if (ks_cli_model_option(argc, argv, &i, &c.m, &rc)) {
      if (rc) return KS_EXIT_USAGE;
      continue;
    }
#define OPT(name) ((r = ks_cli_match(argc, argv, &i, name, &v)) != 0 && (r > 0 || (rc = 2)))
    if (ks_cli_flag(argv, i, "--json")) c.json = 1;
    else if (ks_cli_flag(argv, i, "--verbose")) c.verbose = 1;
    else if (ks_cli_flag(argv, i, "--hcs")) hcs = 1;
    else if (ks_cli_flag(argv, i, "--no-plot")) c.plot = 0;
    else if (ks_cli_flag(argv, i, "--strict")) c.strict = 1;
    else if (ks_cli_flag(argv, i, "--cold-unresolved")) cold_ok = 1;
    else if (OPT("--grid")) rc = rc ? rc : ks_cli_int("--grid", v, 8, 512, &grid);
    else if (OPT("--L")) rc = rc ? rc : ks_cli_double("--L", v, 2, 100, KS_CLI_CLOSED, &L);
    else if (OPT("--threads")) rc = rc ? rc : ks_cli_int("--threads", v, 0, 64, &threads);
    else if (OPT("--T0")) {
      rc = rc ? rc : ks_cli_double_list("--T0", v, 1e-6, 1e8, KS_CLI_CLOSED, c.T0, MAX_T0, &c.nT0);
      have_T0 = 1;
    } else if (OPT("--init")) init = v;
    else if (OPT("--method")) {
      static const char *const ms[] = {"adams", "bdf", NULL}; /* index = method */
      rc = rc ? rc : ks_cli_choice("--method", v, ms, &method);
    } else if (OPT("--rtol")) {
      rc = rc ? rc : ks_cli_double("--rtol", v, 1e-14, 1e-2, 0, &rtol);
      have_rtol = 1;
    } else if (OPT("--tol")) rc = rc ? rc : ks_cli_double("--tol", v, 1e-8, 1e-2, 0, &tol);
    else if (OPT("--atol")) rc = rc ? rc : ks_cli_double("--atol", v, 1e-18, 1e-2, 0, &atol);
    else if (OPT("--filter")) rc = rc ? rc : ks_cli_int("--filter", v, 0, 256, &filter);
    else if (OPT("--absorb")) rc = rc ? rc : ks_cli_double("--absorb", v, 0, 1e3, 0, &absorb);
    else if (OPT("--absorb-heat")) rc = rc ? rc : ks_cli_double("--absorb-heat", v, 0, 1e5, 0, &absorb_heat);
    else if (OPT("--absorb-r")) rc = rc ? rc : ks_cli_double("--absorb-r", v, 0.1, 1.4, KS_CLI_HI_OPEN, &absorb_r);
    else if (OPT("--init-filter")) rc = rc ? rc : ks_cli_int("--init-filter", v, 0, 256, &init_filter);
    else if (OPT("--max-order")) rc = rc ? rc : ks_cli_int("--max-order", v, 0, 12, &max_order);
    else if (OPT("--fp-accel")) rc = rc ? rc : ks_cli_int("--fp-accel", v, 0, 20, &fp_accel);
    else if (OPT("--dirs")) rc = rc ? rc : ks_cli_int("--dirs", v, 4, 4096, &dirs);
    else if (OPT("--lr-tol")) rc = rc ? rc : ks_cli_double("--lr-tol", v, 0, 1, KS_CLI_HI_OPEN | KS_CLI_LO_OPEN, &lr_tol);
    else if (ks_cli_flag(argv, i, "--patient")) patient = 1;
    else if (OPT("--max-steps")) rc = rc ? rc : ks_cli_long("--max-steps", v, 1, 1000000000L, &max_steps);
    else if (OPT("--tmax")) {
      rc = rc ? rc : ks_cli_double("--tmax", v, 0, 1e12, KS_CLI_LO_OPEN, &tmax);
      have_tmax = 1;
    } else if (OPT("--nout")) rc = rc ? rc : ks_cli_int("--nout", v, 1, MAX_TIMES, &nout);
    else if (OPT("--times")) rc = rc ? rc : ks_cli_double_list("--times", v, 0, 1e12, KS_CLI_LO_OPEN, c.times, MAX_TIMES, &c.ntimes);
    else if (OPT("--snapshots")) rc = rc ? rc : ks_cli_double_list("--snapshots", v, 0, 1e12, KS_CLI_LO_OPEN, c.snaps, 64, &c.nsnaps);
    else if (OPT("--ds")) rc = rc ? rc : ks_cli_double("--ds", v, 1e-3, 100, 0, &c.ds);
    else if (OPT("--smax")) {
      rc = rc ? rc : ks_cli_double("--smax", v, 1e-3, 1e6, 0, &smax);
      have_smax = 1;
    } else if (OPT("--steady-tol")) rc = rc ? rc : ks_cli_double("--steady-tol", v, 0, 1, 0, &steady_tol);
    else if (OPT("--out")) c.out = v;
    else return ks_cli_unknown("solve", argv[i]);
#undef OPT
    if (rc) return KS_EXIT_USAGE;
  }
  /* cross-checks, all before anything is created */
  if ((filter % 2) || (init_filter % 2)) {
    ks_cli_error("options --filter/--init-filter: orders must be even (got %d, %d)", filter,
                 init_filter);
    return KS_EXIT_USAGE;
  }
  if (tol > 0) {
    if (grid || dirs || have_rtol) {
      ks_cli_error("option --tol picks --grid, --dirs and --rtol; do not give them too");
      return KS_EXIT_USAGE;
    }
    double terr = 0;
    int trc = ks_solver_config_for_tol(c.m.dim, tol, &grid, &dirs, &rtol, &terr);
    if (trc) {
      ks_cli_error("option --tol: %s (calibrated for --dim 2 only)", ks_strerror(trc));
      return KS_EXIT_USAGE;
    }
    fprintf(stderr,
            "kinsolve: --tol %g: grid %d, %d directions, rtol %g (measured T(t) error %.1e on "
            "the default scene)\n",
            tol, grid, dirs, rtol, terr);
  }
  if (grid == 0) grid = c.m.dim == 3 ? 32 : 64;
  if (threads == 0) threads = omp_get_num_procs();
  if (L == 0) L = ks_solver_default_L(c.m.dim, grid);
  if (grid % 2) {
    ks_cli_error("option --grid: value %d must be even; valid range: 8 <= value <= 512", grid);
    return KS_EXIT_USAGE;
  }
  if (have_tmax && c.ntimes) {
    ks_cli_error("options --tmax and --times exclude each other");
    return KS_EXIT_USAGE;
  }
  for (int k = 1; k < c.ntimes; k++)
    if (!(c.times[k] > c.times[k - 1])) {
      ks_cli_error("option --times: values must increase (%g after %g)", c.times[k],
                   c.times[k - 1]);
      return KS_EXIT_USAGE;
    }
  for (int k = 1; k < c.nsnaps; k++)
    if (!(c.snaps[k] > c.snaps[k - 1])) {
      ks_cli_error("option --snapshots: values must increase");
      return KS_EXIT_USAGE;
    }
  if (hcs) {
    if (!(c.m.alpha < 1)) {
      ks_cli_error("option --hcs needs --alpha < 1 (got %g)", c.m.alpha);
      return KS_EXIT_USAGE;
    }
    if (have_T0) {
      ks_cli_error("option --hcs: temperatures are in units of T(0); do not give --T0");
      return KS_EXIT_USAGE;
    }
    c.T0[0] = 1.0;
    c.nT0 = 1;
    if (!have_smax) smax = 40;
  }
  for (int i = 0; !hcs && !cold_ok && i < c.nT0; i++) /* issue 12 */
    if (ks_delta_star_from_T(c.T0[i]) > KS_COLD_DSTAR_SOLVE) {
      ks_cli_error("--T0 %g: a cold start (Delta*_0 = %.3g > %g) that the fixed velocity box "
                   "cannot resolve; use 'kinsolve coldstart --T0 %g' (DSMC hand-off), or "
                   "--cold-unresolved to run it anyway",
                   c.T0[i], ks_delta_star_from_T(c.T0[i]), KS_COLD_DSTAR_SOLVE, c.T0[i]);
      return KS_EXIT_USAGE;
    }
  if (have_tmax) {
    c.ntimes = nout;
    for (int k = 0; k < nout; k++) c.times[k] = tmax * (k + 1) / nout;
  }
  char msg[512];
  if (ks_init_parse(init, c.m.dim, &c.init, msg, sizeof msg) != KS_OK) {
    ks_cli_error("option --init: %s", msg);
    return KS_EXIT_USAGE;
  }
  if (c.init.kind == KS_INIT_FILE) {
    FILE *fp = fopen(c.init.path, "r");
    if (!fp) {
      ks_cli_error("option --init: cannot read '%s'", c.init.path);
      return KS_EXIT_USAGE;
    }
    fclose(fp);
  }
  c.g.dim = c.m.dim;
  c.g.n = grid;
  c.g.L = L;
  if (ks_grid_check(&c.g) != KS_OK) {
    ks_cli_error("options --grid/--L: invalid grid N=%d L=%g", grid, L);
    return KS_EXIT_USAGE;
  }
  ks_solver_options_default(&c.g, &c.so);
  c.so.method = method ? KS_SOLVER_BDF : KS_SOLVER_ADAMS;
  c.so.rtol = rtol;
  c.so.atol = atol;
  c.so.max_steps = max_steps;
  c.so.max_order = max_order;
  c.so.fp_accel = fp_accel;
  if (dirs) c.so.collision.n_dirs = dirs;
  if (lr_tol > 0) c.so.collision.lr_tol = lr_tol;
  if (patient) c.so.collision.fftw_flags = FFTW_PATIENT;
  c.so.threads = threads;
  c.so.filter_order = filter;
  c.so.init_filter_order = init_filter;
  c.so.absorb = absorb;
  c.so.absorb_r = absorb_r;
  c.so.absorb_heat = absorb_heat;
  c.so.hcs = hcs;
  c.so.steady_tol = (c.ntimes || hcs) ? 0.0 : steady_tol;
  c.so.s_max = smax;
  if (c.init.kind == KS_INIT_FILE) {
    /* validate the file on the grid before creating anything */
    double *phi = malloc(ks_grid_size(&c.g) * sizeof(double));
    int lr = phi ? ks_solver_load_tsv(&c.g, c.init.path, phi, msg, sizeof msg) : KS_ENOMEM;
    free(phi);
    if (lr) {
      ks_cli_error("option --init: %s", msg);
      return KS_EXIT_USAGE;
    }
  }
  if (ks_cli_make_outdir(c.out)) return KS_EXIT_FAIL;

  ks_sonine *son = NULL;
  ks_sonine_steady sst;
  int have_sst = 0;
  if (!hcs && c.m.kernel == KS_KERNEL_HARD && ks_sonine_create(&c.m, &son) == KS_OK &&
      ks_sonine_steady_state(son, &sst) == KS_OK)
    have_sst = 1;
  run_result res[MAX_T0];
  int have_son[MAX_T0] = {0};
  int failed = 0;
  memset(res, 0, sizeof res);
  /* the runs are independent: up to `threads` of them at once, the rest of
     the threads inside each collision operator */
  int outer = c.nT0 < threads ? c.nT0 : threads, inner = threads / outer;
  ks_solver *sv[MAX_T0] = {NULL};
  int rcs[MAX_T0] = {0};
  for (int i = 0; i < c.nT0; i++) {
    res[i].T0 = c.T0[i];
    rcs[i] = make_run(&c, inner, &res[i], &sv[i]);
  }
  double wall0 = ks_wall_seconds();
#pragma omp parallel for schedule(dynamic, 1) num_threads(outer)
  for (int i = 0; i < c.nT0; i++) {
    if (c.verbose)
      fprintf(stderr, "kinsolve: run %d: T0 = %g on %d^%d, L = %g ...\n", i, c.T0[i], grid,
              c.m.dim, L);
    if (!rcs[i]) rcs[i] = one_run(&c, i, sv[i], &res[i]);
    ks_solver_free(&sv[i]);
  }
  double wall_all = ks_wall_seconds() - wall0;
  for (int i = 0; i < c.nT0; i++) {
    const ks_solver_run_result *rr = &res[i].rr;
    if (rcs[i]) {
      failed = 1;
      ks_cli_error("run T0 = %g: %s (rows written so far kept in %s)", c.T0[i], rr->reason,
                   rr->tsv[0] ? rr->tsv : "no file");
    }
    if (rr->tail_flag && !rcs[i])
      fprintf(stderr,
              "kinsolve: warning: run T0 = %g: mass %.2e near the box edge (threshold %.1e): "
              "the box may be too small for the tails; raise --L/--grid (--strict makes "
              "this an error)\n",
              c.T0[i], rr->tail_max, KS_SOLVER_TAIL_WARN);
    if (son && !hcs && !rcs[i]) {
      double tend;
      have_son[i] = sonine_curve(&c, i, &res[i], son, &tend) == KS_OK;
    }
    if (c.verbose) {
      const ks_solver_stats *s = &rr->stats;
      fprintf(stderr,
              "  run %d CVODE: steps %ld, rhs evals %ld, collision evals %ld, nonlinear iters %ld "
              "(conv. fails %ld), error-test fails %ld, linear iters %ld, prec. solves %ld, "
              "roots %ld, last step %.3g, last order %d; wall %.3f s\n",
              i, s->steps, s->rhs_evals, s->collision_evals, s->nonlin_iters, s->nonlin_fails,
              s->err_fails, s->lin_iters, s->prec_solves, s->roots, s->last_step, s->last_order,
              rr->wall);
    }
  }
  if (c.plot) plot(&c, res, have_son);

  /* summary */
  fprintf(stderr, "\nkinsolve solve: d=%d alpha=%g ge=%g N=%d L=%g %s rtol=%g%s\n", c.m.dim,
          c.m.alpha, c.m.ge, grid, L, method ? "bdf" : "adams", rtol, hcs ? " (HCS)" : "");
  fprintf(stderr, "%10s %14s %10s %10s %12s %10s %10s %10s %10s %7s %8s %8s\n", "T0",
          hcs ? "T/T0 (end)" : "T_st", "+-", "Delta*_st", "a2_st", "+-", "a3_st", "lambda_fit",
          "+-", "stop", "rhs", "wall_s");
  for (int i = 0; i < c.nT0; i++) {
    const run_result *r = &res[i];
    fprintf(stderr, "%10g %14.9g %10.2g %10.7f %12.8f %10.2g %10.6f %10.6f %10.2g %7s %8ld %8.2f\n",
            r->T0, r->rr.fin.T, r->rr.T_err, r->rr.fin.delta_star, r->rr.fin.a2, r->rr.a2_err, r->rr.fin.a3,
            r->rr.lambda, r->rr.lambda_err,
            r->rr.status ? "FAILED" : r->rr.stop == KS_SOLVER_STEADY ? "steady"
                                   : r->rr.stop == KS_SOLVER_SMAX ? "s_max" : "t_end",
            r->rr.stats.rhs_evals, r->rr.wall);
  }
  if (have_sst)
    fprintf(stderr,
            "Sonine: T_st = %.9g (a2 = 0: %.9g), Delta*_st = %.7f, a2_st = %.8f; lambda (3.22) = "
            "%.6f, lambda Gaussian (3.24) = %.6f\n",
            sst.T_st, sst.T_st_gauss, sst.delta_star_st, sst.a2_st, sst.lambda, sst.lambda_gauss);
  if (hcs && son) {
    ks_sonine_steady hs;
    if (ks_sonine_steady_state(son, &hs) == KS_OK)
      fprintf(stderr, "HCS a2: solver %.8f, van Noije-Ernst (Sonine, Delta* -> 0) %.8f\n",
              res[0].rr.fin.a2, hs.a2_hcs);
  }
  fprintf(stderr, "wall %.2f s for %d run(s) on %d thread(s); outputs in %s/\n", wall_all, c.nT0,
          threads, c.out);
  if (c.json) {
    json_object *o = json_object_new_object();
    json_object *arr = json_object_new_array();
    for (int i = 0; i < c.nT0; i++) {
      const run_result *r = &res[i];
      json_object *j = json_object_new_object();
#define JD(k, x) json_object_object_add(j, k, ks_cli_json_num(x))
      JD("T0", r->T0);
      JD("T_st", r->rr.fin.T);
      JD("T_st_err", r->rr.T_err);
      JD("Delta_star_st", r->rr.fin.delta_star);
      JD("a2_st", r->rr.fin.a2);
      JD("a2_st_err", r->rr.a2_err);
      JD("a3_st", r->rr.fin.a3);
      JD("zeta_star_end", r->rr.fin.zeta_star);
      JD("lambda_fit", r->rr.lambda);
      JD("lambda_fit_err", r->rr.lambda_err);
      JD("s_end", r->rr.fin.s);
      JD("t_end", r->rr.fin.t);
      JD("mass_err", r->rr.fin.mass_err);
      JD("min_phi", r->rr.fin.min_phi);
      JD("wall_s", r->rr.wall);
      JD("tail_mass_max", r->rr.tail_max);
#undef JD
      json_object_object_add(j, "rhs_evals", json_object_new_int64(r->rr.stats.rhs_evals));
      json_object_object_add(j, "steps", json_object_new_int64(r->rr.stats.steps));
      json_object_object_add(j, "stop", json_object_new_string(
          r->rr.status ? "failed" : r->rr.stop == KS_SOLVER_STEADY ? "steady"
                                 : r->rr.stop == KS_SOLVER_SMAX ? "s_max" : "t_end"));
      if (r->rr.status) json_object_object_add(j, "error", json_object_new_string(r->rr.reason));
      json_object_array_add(arr, j);
    }
    json_object_object_add(o, "runs", arr);
    json_object_object_add(o, "dim", json_object_new_int(c.m.dim));
    json_object_object_add(o, "alpha", ks_cli_json_num(c.m.alpha));
    json_object_object_add(o, "grid", json_object_new_int(grid));
    json_object_object_add(o, "L", ks_cli_json_num(L));
    json_object_object_add(o, "threads", json_object_new_int(threads));
    json_object_object_add(o, "wall_s", ks_cli_json_num(wall_all));
    if (have_sst) {
      json_object_object_add(o, "sonine_T_st", ks_cli_json_num(sst.T_st));
      json_object_object_add(o, "sonine_a2_st", ks_cli_json_num(sst.a2_st));
      json_object_object_add(o, "lambda_3_22", ks_cli_json_num(sst.lambda));
      json_object_object_add(o, "lambda_3_24", ks_cli_json_num(sst.lambda_gauss));
    }
    if (hcs && son) {
      ks_sonine_steady hs;
      if (ks_sonine_steady_state(son, &hs) == KS_OK)
        json_object_object_add(o, "a2_hcs_sonine", ks_cli_json_num(hs.a2_hcs));
    }
    ks_cli_print_json(o);
  }
  ks_sonine_free(&son);
  return failed ? KS_EXIT_FAIL : KS_EXIT_OK;
}
