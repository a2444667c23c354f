/* cmd_coldstart.c — `kinsolve coldstart`: a Gaussian cold start (Delta*_0
 * large) through the DSMC hand-off of ks_coldstart.h, optionally compared
 * with a stored DSMC run of other seeds and drawn (T on a log axis, a2). */
#include "cli.h"

#include "kinsolve/ks_coldstart.h"
#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_io.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char help[] =
    "Usage: kinsolve coldstart [OPTIONS]\n\n"
    "Cold start from a Gaussian at T0 far below T_st.  When Delta*_0 = 1/sqrt(2 T0)\n"
    "exceeds --handoff-dstar, DSMC runs the first collisions and hands its pooled\n"
    "|c| histogram to the spectral solver at the first output time with\n"
    "Delta* <= --handoff-dstar, |a2| <= --handoff-a2 and the never-collided core\n"
    "<= --core-max.  COUPLED: the answer is then not independent of DSMC up to the\n"
    "hand-off time (the TSV header says so; docs/coldstart.md).\n"
    "A solver phase with mass above 1e-8 near the box edge is an error (status 1).\n\n"
    "%s"
    "Other options:\n"
    "  --T0 T             initial temperature, 1e-6 <= T <= 1e4 (default 0.01)\n"
    "  --tmax T           end time, 0 < T <= 1e4 (default 4)\n"
    "  --nout K           output intervals (times k tmax/K), 2 <= K <= 10000 (default 40)\n"
    "  --grid N           solver grid, 16..256, even (default 64; 48 in 3D)\n"
    "  --L L              box half-width, 0 < L <= 100 (default ks_solver_default_L in 2D,\n"
    "                     max(6, N/8) in 3D: a cell of 0.25 for the hand-off kernel)\n"
    "  --rtol R           CVODE rtol, 1e-12..1e-3 (default the solver's)\n"
    "  --handoff-dstar D  hand off once Delta* <= D (or within 15 %% of the pilot's\n"
    "                     Delta*(tmax) if that is larger), 0.05..2 (default 0.3)\n"
    "  --handoff-a2 A     ... and |a2| <= A, 0.01..100 (default 0.5)\n"
    "  --core-max C       ... and the never-collided cold core <= C, 1e-9..1 (default 1e-3)\n"
    "  --particles N      hand-off DSMC particles, 100..1e6 (default 1000)\n"
    "  --runs R           hand-off DSMC trajectories, 10..1e7 (default 8000)\n"
    "  --pilot-runs R     pilot trajectories that find t_h, 10..1e6 (default 200)\n"
    "  --seed S           hand-off seed (pilot: S + 1), 0..2^53 (default 7000001)\n"
    "  --kernel K         smoothing kernel width in grid cells, 0.5..4 (default 2)\n"
    "  --compare FILE     a `kinsolve dsmc` TSV (other seeds, same t grid): max z of T and\n"
    "                     a2 on the solver rows, pass at 3 se + 2|T|/N (T) and 1/N (a2),\n"
    "                     exit 1 on fail; the hand-off DSMC rows are reported apart\n"
    "  --out DIR          output folder (default out/coldstart)\n"
    "  --threads K        threads (default 0 = all)\n"
    "  --plot             draw coldstart.png (T(t) on a log axis, a2(t); with --compare the\n"
    "                     stored DSMC as symbols)\n"
    "  --steady-tol E     after tmax, continue the solver in s until |dlnT/ds| < E, 0..1e-3\n"
    "                     (default 0 = stop at tmax); the steady state goes into the\n"
    "                     TSV header and the JSON (T_st, a2_st, s_st); not reached: status 1\n"
    "  --smax S           ... but never past s = S, 1..1e6 (default 1e5)\n"
    "  --json             summary on stdout\n\n"
    "Files: coldstart.tsv (t s T T_se a2 a2_se a3 Delta_star zeta_star tail_mass mass_err\n"
    "mom_err m2_err source; source 0 = hand-off DSMC, 1 = solver), compare.tsv (with\n"
    "--compare: t T T_dsmc T_se z_T a2 a2_dsmc a2_se z_a2 pass).\n";

typedef struct {
  double max_z_T, max_z_a2;         /* solver rows: the verdict */
  double max_z_T_dsmc, max_z_a2_dsmc; /* hand-off DSMC rows (DSMC against DSMC) */
  int pass, pass_dsmc;
} cmp_out;

/* "key V" inside the '#' comments (e.g. "seed 1;", "particles 1000;"). */
static int comment_value(const char *c, const char *key, double *v) {
  const char *p = c;
  size_t kl = strlen(key);
  while ((p = strstr(p, key)) != NULL) {
    if ((p == c || p[-1] == ' ' || p[-1] == '\n' || p[-1] == ';') && p[kl] == ' ') {
      char *e;
      double x = strtod(p + kl + 1, &e);
      if (e != p + kl + 1) {
        *v = x;
        return 1;
      }
    }
    p += kl;
  }
  return 0;
}

typedef struct {
  ks_table *tab;
  int it, iT, iTs, ia, ias;
  double seed, N;
} cmp_file;

/* Reads and validates the comparison file before anything runs. */
static int compare_load(const ks_coldstart_options *o, const char *file, cmp_file *cf) {
  char msg[512];
  memset(cf, 0, sizeof *cf);
  if (ks_table_read(file, &cf->tab, msg, sizeof msg)) {
    ks_cli_error("--compare: %s", msg);
    return KS_EXIT_USAGE;
  }
  ks_table *tab = cf->tab;
  cf->it = ks_table_col(tab, "t");
  cf->iT = ks_table_col(tab, "T");
  cf->iTs = ks_table_col(tab, "T_se");
  cf->ia = ks_table_col(tab, "a2");
  cf->ias = ks_table_col(tab, "a2_se");
  int rc = KS_EXIT_OK;
  if (cf->it < 0 || cf->iT < 0 || cf->iTs < 0 || cf->ia < 0 || cf->ias < 0) {
    ks_cli_error("--compare %s: needs columns t T T_se a2 a2_se (a kinsolve dsmc file)", file);
    rc = KS_EXIT_USAGE;
  } else if (!comment_value(tab->comments, "seed", &cf->seed) ||
             !comment_value(tab->comments, "particles", &cf->N) || !(cf->N >= 2)) {
    ks_cli_error("--compare %s: no 'seed' and 'particles' in its header", file);
    rc = KS_EXIT_USAGE;
  } else if (cf->seed == (double)o->seed || cf->seed == (double)(o->seed + 1)) {
    ks_cli_error("--compare %s: its seed %.0f is the hand-off's (--seed %llu, pilot +1): the "
                 "comparison would not be independent; use other seeds",
                 file, cf->seed, (unsigned long long)o->seed);
    rc = KS_EXIT_USAGE;
  } else if (tab->nrows != o->nout + 1) {
    ks_cli_error("--compare %s: %d rows against %d output times (--tmax/--nout)", file,
                 tab->nrows, o->nout + 1);
    rc = KS_EXIT_USAGE;
  } else {
    for (int k = 0; k <= o->nout; k++) {
      double tk = o->tmax * k / o->nout, tf = tab->data[(size_t)k * tab->ncols + cf->it];
      if (fabs(tf - tk) > 1e-9 * (1 + tk)) {
        ks_cli_error("--compare %s: time %g against %g (--tmax/--nout)", file, tf, tk);
        rc = KS_EXIT_USAGE;
        break;
      }
    }
  }
  if (rc) ks_table_free(&cf->tab);
  return rc;
}

static int compare(const ks_coldstart_result *r, const char *file, cmp_file *cf,
                   const char *outdir, cmp_out *co) {
  const ks_table *tab = cf->tab;
  const int it = cf->it, iT = cf->iT, iTs = cf->iTs, ia = cf->ia, ias = cf->ias;
  const double seed = cf->seed, N = cf->N;
  (void)it;
  int rc = KS_EXIT_OK;
  ks_tsv *t = NULL;
  char path[4096];
  static const char *const names[] = {"t",    "T",  "T_dsmc", "T_se", "z_T",
                                      "a2",   "a2_dsmc", "a2_se", "z_a2", "pass"};
  {
    char head[1200];
    snprintf(head, sizeof head,
             "coldstart against %s (seed %.0f, N = %.0f): se = sqrt(se_dsmc^2 + se_handoff^2), "
             "se_handoff on solver rows = the hand-off's error at t_h (relative for T); "
             "pass: |diff| <= 3 se + 2|T|/N (T), 3 se + 1/N (a2)",
             file, seed, N);
    if (ks_path_join(path, sizeof path, outdir, "compare.tsv") ||
        ks_tsv_open(&t, path, 10, names, head))
      rc = KS_EXIT_FAIL;
  }
  co->max_z_T = co->max_z_a2 = co->max_z_T_dsmc = co->max_z_a2_dsmc = 0;
  co->pass = co->pass_dsmc = 1;
  /* solver rows inherit the hand-off ensemble's error at t_h (relative in T,
     absolute in a2; not decayed, an upper bound) */
  int kh = -1;
  for (int k = 0; k < r->nrows; k++)
    if (r->source[k] == 0) kh = k;
  const double relT_h = kh >= 0 ? r->T_se[kh] / r->T[kh] : 0, a2se_h = kh >= 0 ? r->a2_se[kh] : 0;
  for (int k = 0; !rc && k < r->nrows; k++) {
    const double *row = tab->data + (size_t)k * tab->ncols;
    const double hT = r->source[k] ? relT_h * r->T[k] : r->T_se[k],
                 hA = r->source[k] ? a2se_h : r->a2_se[k];
    double seT = hypot(row[iTs], hT), seA = hypot(row[ias], hA);
    double dT = fabs(r->T[k] - row[iT]), dA = fabs(r->a2[k] - row[ia]);
    double zT = seT > 0 ? dT / seT : 0, zA = seA > 0 ? dA / seA : 0;
    int ok = dT <= 3 * seT + 2 * fabs(row[iT]) / N && dA <= 3 * seA + 1.0 / N;
    if (r->source[k]) {
      co->max_z_T = fmax(co->max_z_T, zT);
      co->max_z_a2 = fmax(co->max_z_a2, zA);
      if (!ok) co->pass = 0;
    } else {
      co->max_z_T_dsmc = fmax(co->max_z_T_dsmc, zT);
      co->max_z_a2_dsmc = fmax(co->max_z_a2_dsmc, zA);
      if (!ok) co->pass_dsmc = 0;
    }
    double v[10] = {r->t[k], r->T[k], row[iT], seT, zT, r->a2[k], row[ia], seA, zA, ok};
    if (ks_tsv_row(t, v)) rc = KS_EXIT_FAIL;
  }
  if (t && !rc) rc = ks_tsv_finish(t, r->nrows < r->nt ? "run incomplete" : NULL) ? KS_EXIT_FAIL : 0;
  ks_tsv_free(&t);
  return rc;
}

static int plot(const char *dir, const char *tsv, const char *cmp_file, const ks_coldstart_options *o,
                const ks_coldstart_result *r) {
  char png[4096], script[8000];
  const char *files[2] = {tsv, cmp_file};
  if (ks_path_join(png, sizeof png, dir, "coldstart.png")) return KS_EINVAL;
  const char *sym = cmp_file ? ", file1 u 1:2:(3*$3) w yerrorbars pt 6 ps 0.7 lc rgb 'black' "
                               "t 'DSMC (other seeds; bars 3 se)'"
                             : "";
  const char *syma = cmp_file ? ", file1 u 1:5:(3*$6) w yerrorbars pt 6 ps 0.7 lc rgb 'black' "
                                "t 'DSMC (other seeds)'"
                              : "";
  char hand[200] = "";
  if (r->handoff) snprintf(hand, sizeof hand, "set arrow from %.17g, graph 0 to %.17g, graph 1 nohead dt 2 lc rgb 'gray'\n", r->t_h, r->t_h);
  const double th = r->handoff ? r->t_h : -1.0, z0 = r->handoff ? fmax(0.0, r->t_h - 0.3) : 0.0;
  double ylo = INFINITY, yhi = -INFINITY;
  for (int k = 0; k < r->nrows; k++)
    if (r->t[k] >= z0 - 1e-12) {
      ylo = fmin(ylo, r->a2[k] - 3 * r->a2_se[k]);
      yhi = fmax(yhi, r->a2[k] + 3 * r->a2_se[k]);
    }
  if (!(yhi > ylo)) ylo = -1, yhi = 1;
  const double pad = 0.15 * (yhi - ylo) + 1e-3;
  ylo -= pad;
  yhi += pad;
  snprintf(script, sizeof script,
           "set multiplot layout 1,3 title 'Cold start, d = %d, α = %g, T_0 = %g%s'\n"
           "th = %.17g\nsol(y) = ($14 == 1 || abs($1 - th) < 1e-9) ? y : 1/0\n"
           "dsm(y) = $14 == 0 ? y : 1/0\n"
           "%s"
           "set xlabel 't  [ℓ/Δ]'\nset ylabel 'T / mΔ²'\nset logscale y\nset grid\n"
           "set key bottom right box opaque\n"
           "plot file0 u 1:(dsm($3)) w l lw 3 lc rgb 'orange' t 'hand-off DSMC (t ≤ t_h)', "
           "file0 u 1:(sol($3)) w l lw 2 lc rgb 'blue' t 'spectral solver'%s\n"
           "unset logscale y\nset ylabel 'a_2'\nset key top right box opaque\n"
           "plot file0 u 1:(dsm($5)) w l lw 3 lc rgb 'orange' t 'hand-off DSMC', "
           "file0 u 1:(sol($5)) w l lw 2 lc rgb 'blue' t 'spectral solver'%s\n"
           "set title 'a_2, zoom on t ≥ %.3g'\nset xrange [%.17g:*]\nset yrange [%.17g:%.17g]\n"
           "set key top right box opaque\n"
           "plot file0 u 1:(dsm($5)) w l lw 3 lc rgb 'orange' t 'hand-off DSMC', "
           "file0 u 1:(sol($5)) w l lw 2 lc rgb 'blue' t 'spectral solver'%s\n"
           "unset multiplot\n",
           o->model.dim, o->model.alpha, o->T0,
           r->handoff ? " (dashed: hand-off time; coupled to DSMC up to it)" : "", th, hand, sym,
           syma, z0, z0, ylo, yhi, syma);
  return ks_plot_png(png, 1800, 560, script, cmp_file ? 2 : 1, files);
}

int ks_cmd_coldstart(int argc, char **argv) {
  ks_coldstart_options o;
  ks_coldstart_options_default(&o);
  const char *out = "out/coldstart", *cmp = NULL;
  int json = 0, do_plot = 0;
  for (int i = 1; i < argc; i++) {
    const char *v;
    int r, rc = 0;
    long lv;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      printf(help, ks_cli_model_help);
      return KS_EXIT_OK;
    }
    if (ks_cli_model_option(argc, argv, &i, &o.model, &rc)) {
    } else if (ks_cli_out_threads_option(argc, argv, &i, &out, &o.threads, &rc)) {
    } else if ((r = ks_cli_match(argc, argv, &i, "--T0", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--T0", v, 1e-6, 1e4, KS_CLI_CLOSED, &o.T0);
    } else if ((r = ks_cli_match(argc, argv, &i, "--tmax", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--tmax", v, 0, 1e4, KS_CLI_LO_OPEN, &o.tmax);
    } else if ((r = ks_cli_match(argc, argv, &i, "--nout", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--nout", v, 2, 10000, &o.nout);
    } else if ((r = ks_cli_match(argc, argv, &i, "--grid", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--grid", v, 16, 256, &o.grid);
      if (!rc && o.grid % 2) {
        ks_cli_error("option --grid: value %d is not valid; valid: an even integer 16..256", o.grid);
        rc = KS_EXIT_USAGE;
      }
    } else if ((r = ks_cli_match(argc, argv, &i, "--L", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--L", v, 0, 100, KS_CLI_LO_OPEN, &o.L);
    } else if ((r = ks_cli_match(argc, argv, &i, "--rtol", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--rtol", v, 1e-12, 1e-3, KS_CLI_CLOSED, &o.rtol);
    } else if ((r = ks_cli_match(argc, argv, &i, "--handoff-dstar", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--handoff-dstar", v, 0.05, 2, KS_CLI_CLOSED, &o.handoff_dstar);
    } else if ((r = ks_cli_match(argc, argv, &i, "--handoff-a2", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--handoff-a2", v, 0.01, 100, KS_CLI_CLOSED, &o.handoff_a2);
    } else if ((r = ks_cli_match(argc, argv, &i, "--core-max", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--core-max", v, 1e-9, 1, KS_CLI_CLOSED, &o.core_max);
    } else if ((r = ks_cli_match(argc, argv, &i, "--particles", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_long("--particles", v, 100, 1000000L, &o.particles);
    } else if ((r = ks_cli_match(argc, argv, &i, "--runs", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_long("--runs", v, 10, 10000000L, &o.runs);
    } else if ((r = ks_cli_match(argc, argv, &i, "--pilot-runs", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_long("--pilot-runs", v, 10, 1000000L, &o.pilot_runs);
    } else if ((r = ks_cli_match(argc, argv, &i, "--seed", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_long("--seed", v, 0, 9007199254740992L, &lv);
      if (!rc) o.seed = (uint64_t)lv;
    } else if ((r = ks_cli_match(argc, argv, &i, "--steady-tol", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--steady-tol", v, 0, 1e-3, KS_CLI_CLOSED, &o.steady_tol);
    } else if ((r = ks_cli_match(argc, argv, &i, "--smax", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--smax", v, 1, 1e6, KS_CLI_CLOSED, &o.s_max);
    } else if ((r = ks_cli_match(argc, argv, &i, "--kernel", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--kernel", v, 0.5, 4, KS_CLI_CLOSED, &o.kernel_h);
    } else if ((r = ks_cli_match(argc, argv, &i, "--compare", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else cmp = v;
    } else if (ks_cli_flag(argv, i, "--plot")) {
      do_plot = 1;
    } else if (ks_cli_flag(argv, i, "--json")) {
      json = 1;
    } else {
      return ks_cli_unknown("coldstart", argv[i]);
    }
    if (rc) return rc;
  }
  {
    char what[160];
    snprintf(what, sizeof what, "coldstart (solver grid %d^%d, DSMC N = %ld)", o.grid, o.model.dim, o.particles);
    if (ks_cli_run_guard("coldstart", what, &o.model, o.grid, o.L, 0, o.threads, o.particles, 1.0, 1))
      return KS_EXIT_USAGE;
  }
  cmp_file cf = {0};
  if (cmp) {
    int lrc = compare_load(&o, cmp, &cf);
    if (lrc) return lrc;
  }
  if (ks_cli_make_outdir(out)) {
    ks_table_free(&cf.tab);
    return KS_EXIT_FAIL;
  }
  ks_coldstart_result r;
  int st = ks_coldstart_run(&o, &r);
  char tsv[4096];
  int rc = KS_EXIT_OK;
  if (ks_path_join(tsv, sizeof tsv, out, "coldstart.tsv") ||
      ks_coldstart_write_tsv(&o, &r, tsv, NULL)) {
    ks_cli_error("cannot write %s", tsv);
    rc = KS_EXIT_FAIL;
  }
  if (st) {
    ks_cli_error("coldstart T0 = %g: %s (rows so far kept in %s)", o.T0, r.reason, tsv);
    rc = KS_EXIT_FAIL;
  }
  if (r.log[0]) fprintf(stderr, "coldstart T0 = %g: %s\n", o.T0, r.log);
  fprintf(stderr, "wall %.2f s (DSMC %.2f s, solver %.2f s, %ld rhs); max edge mass %.2e\n",
          r.wall, r.wall_dsmc, r.wall_solver, r.rhs_evals, r.tail_max);
  if (o.steady_tol > 0 && r.steady)
    fprintf(stderr, "steady state at t = %.6g, s = %.6g: T_st = %.12g, a2_st = %.8g (|dlnT/ds| = %.2e); max |mass error| %.2e\n",
            r.t_st, r.s_st, r.T_st, r.a2_st, fabs(r.zeta_st), r.mass_err_max);
  cmp_out co = {0};
  int crc = 0;
  if (cmp && r.nrows > 0) {
    crc = compare(&r, cmp, &cf, out, &co);
    if (st) co.pass = 0; /* an incomplete run does not pass */
    if (!crc)
      fprintf(stderr,
              "compare %s: solver rows: max z T = %.2f, a2 = %.2f: %s; hand-off DSMC rows "
              "(DSMC against DSMC, not a test of the solver): max z T = %.2f, a2 = %.2f%s\n",
              cmp, co.max_z_T, co.max_z_a2, co.pass ? "pass" : "FAIL", co.max_z_T_dsmc,
              co.max_z_a2_dsmc, co.pass_dsmc ? "" : " (outside 3 se + allowance)");
    if (crc) rc = rc ? rc : crc;
    else if (!co.pass && !rc) rc = KS_EXIT_FAIL;
  }
  if (do_plot && r.nrows > 0) {
    int prc = plot(out, tsv, crc ? NULL : cmp, &o, &r);
    if (prc) fprintf(stderr, "kinsolve: warning: coldstart.png not drawn (%s)\n", ks_strerror(prc));
  }
  if (json) {
    json_object *j = json_object_new_object();
    json_object_object_add(j, "T0", ks_cli_json_num(o.T0));
    json_object_object_add(j, "status", json_object_new_string(ks_strerror(st)));
    json_object_object_add(j, "handoff", json_object_new_boolean(r.handoff));
    json_object_object_add(j, "t_handoff", ks_cli_json_num(r.handoff ? r.t_h : NAN));
    json_object_object_add(j, "T_handoff", ks_cli_json_num(r.handoff ? r.T_h : NAN));
    json_object_object_add(j, "a2_handoff_dsmc", ks_cli_json_num(r.handoff ? r.a2_h_dsmc : NAN));
    json_object_object_add(j, "a2_handoff_grid", ks_cli_json_num(r.handoff ? r.a2_h_grid : NAN));
    json_object_object_add(j, "handoff_jump_mass", ks_cli_json_num(r.jump_mass));
    json_object_object_add(j, "handoff_jump_mom", ks_cli_json_num(r.jump_mom));
    json_object_object_add(j, "handoff_jump_m2", ks_cli_json_num(r.jump_m2));
    json_object_object_add(j, "dropped_mass", ks_cli_json_num(r.dropped_mass));
    json_object_object_add(j, "grid", json_object_new_int(r.grid.n));
    json_object_object_add(j, "L", ks_cli_json_num(r.grid.L));
    json_object_object_add(j, "tail_max", ks_cli_json_num(r.tail_max));
    json_object_object_add(j, "T_end", ks_cli_json_num(r.nrows ? r.T[r.nrows - 1] : NAN));
    json_object_object_add(j, "a2_end", ks_cli_json_num(r.nrows ? r.a2[r.nrows - 1] : NAN));
    json_object_object_add(j, "mass_err_max", ks_cli_json_num(r.mass_err_max));
    if (o.steady_tol > 0) {
      json_object_object_add(j, "steady", json_object_new_boolean(r.steady));
      json_object_object_add(j, "T_st", ks_cli_json_num(r.steady ? r.T_st : NAN));
      json_object_object_add(j, "a2_st", ks_cli_json_num(r.steady ? r.a2_st : NAN));
      json_object_object_add(j, "s_st", ks_cli_json_num(r.s_st));
      json_object_object_add(j, "t_st", ks_cli_json_num(r.t_st));
      json_object_object_add(j, "zeta_st", ks_cli_json_num(r.zeta_st));
      json_object_object_add(j, "mass_err_st", ks_cli_json_num(r.mass_err_st));
    }
    json_object_object_add(j, "wall_s", ks_cli_json_num(r.wall));
    json_object_object_add(j, "wall_dsmc_s", ks_cli_json_num(r.wall_dsmc));
    json_object_object_add(j, "wall_solver_s", ks_cli_json_num(r.wall_solver));
    json_object_object_add(j, "rhs_evals", json_object_new_int64(r.rhs_evals));
    if (cmp && !crc) {
      json_object_object_add(j, "max_z_T", ks_cli_json_num(co.max_z_T));
      json_object_object_add(j, "max_z_a2", ks_cli_json_num(co.max_z_a2));
      json_object_object_add(j, "pass", json_object_new_boolean(co.pass));
      json_object_object_add(j, "max_z_T_dsmc_rows", ks_cli_json_num(co.max_z_T_dsmc));
      json_object_object_add(j, "max_z_a2_dsmc_rows", ks_cli_json_num(co.max_z_a2_dsmc));
      json_object_object_add(j, "pass_dsmc_rows", json_object_new_boolean(co.pass_dsmc));
    }
    ks_cli_print_json(j);
  }
  ks_coldstart_result_free(&r);
  ks_table_free(&cf.tab);
  return rc;
}

/* The built-in scene `coldstart` (kinsolve scene coldstart): T0 = 0.01,
 * hand-off + solver against a comparison DSMC (N = 1000, R = 2000, seed 1,
 * run here unless --set dsmc.data=DIR holds dsmc_gauss_T0.01.tsv), the
 * figure coldstart.png: T(t) on a log axis and a2(t), DSMC as symbols. */
int ks_cmd_coldstart_scene(const char *out, int threads, int nsets, const char *const *sets,
                           int json) {
  const char *data = NULL;
  long runs = 2000;
  for (int k = 0; k < nsets; k++) {
    if (!strncmp(sets[k], "dsmc.data=", 10) && sets[k][10]) data = sets[k] + 10;
    else if (!strncmp(sets[k], "dsmc.runs=", 10)) {
      if (ks_cli_long("dsmc.runs", sets[k] + 10, 2000, 1000000L, &runs)) return KS_EXIT_USAGE;
    } else {
      ks_cli_error("scene coldstart: --set '%s': valid keys are dsmc.data=DIR and "
                   "dsmc.runs=R (R >= 2000)",
                   sets[k]);
      return KS_EXIT_USAGE;
    }
  }
  if (!out) out = "out/coldstart";
  char path[4096], thr[32];
  if (data) {
    if (ks_path_join(path, sizeof path, data, "dsmc_gauss_T0.01.tsv")) return KS_EXIT_USAGE;
  } else {
    if (ks_cli_make_outdir(out) || ks_path_join(path, sizeof path, out, "dsmc_gauss_T0.01.tsv"))
      return KS_EXIT_FAIL;
    ks_dsmc_options d = ks_dsmc_options_default();
    d.T0 = 0.01;
    d.particles = 1000;
    d.runs = runs;
    d.seed = 1;
    d.tmax = 4;
    d.nout = 40;
    d.threads = threads > 0 ? threads : 0;
    ks_dsmc *h = NULL;
    const ks_dsmc_results *res = NULL;
    char msg[256];
    fprintf(stderr, "kinsolve: scene coldstart: comparison DSMC (N = 1000, R = %ld, seed 1)\n", runs);
    if (ks_dsmc_create(&d, &h, msg, sizeof msg) || ks_dsmc_run(h, &res, NULL, NULL)) {
      ks_cli_error("scene coldstart: DSMC failed: %s", msg);
      ks_dsmc_free(&h);
      return KS_EXIT_FAIL;
    }
    static const char *const cols[] = {"t", "T", "T_se", "Delta_star", "a2", "a2_se", "s"};
    char head[400];
    snprintf(head, sizeof head,
             "scene coldstart: comparison DSMC, independent of the hand-off\n"
             "seed 1; dim 2; alpha 0.8; T0 0.01; init gauss\n"
             "particles 1000; runs %ld; tmax 4; nout 40",
             runs);
    ks_tsv *t = NULL;
    int rc = ks_tsv_open(&t, path, 7, cols, head);
    for (int k = 0; !rc && k < res->nt; k++) {
      double v[7] = {res->t[k], res->T[k], res->T_se[k], res->delta_star[k],
                     res->a2[k], res->a2_se[k], res->s[k]};
      rc = ks_tsv_row(t, v);
    }
    if (!rc) rc = ks_tsv_finish(t, NULL);
    ks_tsv_free(&t);
    ks_dsmc_free(&h);
    if (rc) {
      ks_cli_error("scene coldstart: cannot write %s", path);
      return KS_EXIT_FAIL;
    }
  }
  snprintf(thr, sizeof thr, "%d", threads > 0 ? threads : 0);
  char *argv[] = {"coldstart", "--T0", "0.01", "--compare", path, "--plot",
                  "--out", (char *)out, "--threads", thr, json ? "--json" : NULL, NULL};
  return ks_cmd_coldstart(json ? 11 : 10, argv);
}
