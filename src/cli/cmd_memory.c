/* cmd_memory.c — `kinsolve mpemba` (one pair, or --map over T0_hot/T_st and
 * a2_hot - a2_cold) and `kinsolve kovacs`, and the built-in scenes of the
 * same names (src/app/memory.c). */
#include "cli.h"
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_memory.h"
#include "kinsolve/ks_solver.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static const char *mpemba_help =
    "usage: kinsolve mpemba [options]\n"
    "Two starts T0_hot > T0_cold with initial a2 (sonine:A2 states, 0 <= A2 <= 4/(d+2)) relax at one alpha:\n"
    "do their T(t) cross before T_st (a Mpemba effect), and when?  Solver, Sonine and (--dsmc) DSMC.\n"
    "  --alpha A --dim D --ge G     model (default alpha 0.8, d = 2)\n"
    "  --hot T0,A2 --cold T0,A2     the two starts (default 42.9355,0.5 and 42.5104,0: 2.02 and 2 T_st)\n"
    "  --tmax T --nout N            output times, dense early (default 2, 321)\n"
    "  --grid N --rtol R --threads K   solver numerics (default grid 64 / 48 in 3D, rtol 1e-8)\n"
    "  --dsmc --particles N --runs R --seed S   also DSMC (default 1000 x 2000, seed 1)\n"
    "  --dsmc-tmax T --dsmc-nout N  DSMC output times, uniform on [0, T] (default 0.2, 201)\n"
    "  --dsmc-data FILE             compare with a stored mpemba_dsmc.tsv instead of running DSMC\n"
    "                               (pass: both cross or neither, |t_c(solver) - t_c(DSMC)| <= 3 se; exit 1 if not)\n"
    "  --map --ratios X,... --da2 D,... --cold-ratio C\n"
    "                               crossing map: T0_cold = C T_st (solver), T0_hot = X T_st, a2 difference D\n"
    "                               (D > 0: hot is sonine:D, cold gauss; D < 0: hot gauss, cold sonine:|D|)\n"
    "  --map-figure MAP.tsv          redraw DIR/mpemba_map.png from a stored map\n"
    "  --out DIR --json --quiet\n"
    "Writes DIR/mpemba_{solver,sonine,dsmc}.tsv and mpemba.png (or mpemba_map.tsv and mpemba_map.png).\n";

static const char *kovacs_help =
    "usage: kinsolve kovacs [options]\n"
    "Relax from sonine:A2 at T0 with alpha1 until T = T_st(alpha2), switch to alpha2, follow the hump of T(t).\n"
    "  --alpha1 A --alpha2 B --dim D --ge G   (default 0.5 -> 0.8, d = 2)\n"
    "  --T0 T --a2 A2                          start (default 200, 0 = Gaussian)\n"
    "  --tmax T --nout N --grid N --rtol R --threads K\n"
    "  --dsmc --particles N --runs R --seed S   also DSMC (pilot run for its switch time, then the protocol)\n"
    "  --dsmc-data FILE   compare with a stored kovacs_dsmc.tsv instead of running DSMC\n"
    "  --out DIR --json --quiet\n"
    "Writes DIR/kovacs_{solver,sonine,dsmc}.tsv and kovacs.png.  With DSMC, solver and DSMC are compared\n"
    "after the switch (times aligned at t_w): |dT| <= 3 se + 2 T/N at every row; exit 1 when not.\n";

static void log_line(const char *line, void *user) {
  if (!*(int *)user) fprintf(stderr, "kinsolve: %s\n", line);
}

static int pair_of(const char *opt, const char *v, double *T0, double *a2) {
  double x[2];
  int n = 0;
  if (ks_cli_double_list(opt, v, 0, 1e8, KS_CLI_CLOSED, x, 2, &n)) return KS_EXIT_USAGE;
  if (n != 2) {
    ks_cli_error("option %s: '%s': expected T0,A2", opt, v);
    return KS_EXIT_USAGE;
  }
  *T0 = x[0];
  *a2 = x[1];
  return KS_EXIT_OK;
}

/* Options common to both commands; returns 1 when consumed. */
static int num_option(int argc, char **argv, int *i, ks_memory_numerics *n, double *tmax, int *nout,
                      const char **out, int *json, int *quiet, int *rc) {
  const char *v;
  int r;
  long lv;
  if ((r = ks_cli_match(argc, argv, i, "--tmax", &v)) != 0)
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--tmax", v, 0, 1e6, KS_CLI_LO_OPEN, tmax);
  else if ((r = ks_cli_match(argc, argv, i, "--nout", &v)) != 0)
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--nout", v, 3, 100000, nout);
  else if ((r = ks_cli_match(argc, argv, i, "--grid", &v)) != 0)
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--grid", v, 0, 100000, &n->grid);
  else if ((r = ks_cli_match(argc, argv, i, "--rtol", &v)) != 0)
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--rtol", v, 0, 1, KS_CLI_LO_OPEN, &n->rtol);
  else if ((r = ks_cli_match(argc, argv, i, "--threads", &v)) != 0)
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--threads", v, 0, 100000, &n->threads);
  else if ((r = ks_cli_match(argc, argv, i, "--particles", &v)) != 0)
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_long("--particles", v, 0, 1L << 40, &n->particles);
  else if ((r = ks_cli_match(argc, argv, i, "--runs", &v)) != 0)
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_long("--runs", v, 0, 1L << 40, &n->runs);
  else if ((r = ks_cli_match(argc, argv, i, "--seed", &v)) != 0) {
    *rc = r < 0 ? KS_EXIT_USAGE : ks_cli_long("--seed", v, 0, 9223372036854775807L, &lv);
    if (!*rc) n->seed = (uint64_t)lv;
  } else if ((r = ks_cli_match(argc, argv, i, "--out", &v)) != 0) {
    if (r < 0 || !*v) {
      if (r >= 0) ks_cli_error("option --out: empty folder name");
      *rc = KS_EXIT_USAGE;
    } else *out = v;
  } else if (ks_cli_flag(argv, *i, "--dsmc")) n->dsmc = 1;
  else if (ks_cli_flag(argv, *i, "--json")) *json = 1;
  else if (ks_cli_flag(argv, *i, "--quiet")) *quiet = 1;
  else return 0;
  return 1;
}

static json_object *num(double x) { return isfinite(x) ? json_object_new_double(x) : json_object_new_null(); }

static json_object *mpemba_json(const ks_mpemba_module *m) {
  json_object *o = json_object_new_object();
  json_object_object_add(o, "crossed", json_object_new_boolean(m->crossed));
  json_object_object_add(o, "t_cross", num(m->t_cross));
  json_object_object_add(o, "t_cross_se", num(m->t_cross_se));
  json_object_object_add(o, "T_cross", num(m->T_cross));
  json_object_object_add(o, "max_gap", num(m->max_gap));
  return o;
}

/* The map's figure from its TSV (also --map-figure, to redraw a stored map). */
static int map_figure(const char *tsv, const char *out) {
  char png[4096];
  if (ks_path_join(png, sizeof png, out, "mpemba_map.png")) return KS_EXIT_USAGE;
  const char *script =
      "set xlabel '(T_0^{hot} - T_0^{cold}) / T_0^{cold}'\nset ylabel 'a_2^{hot}(0) - a_2^{cold}(0)'\n"
      "set cblabel 'crossing time t_c'\n"
      "set title 'Mpemba crossings, solver (filled: T(t) cross, t_c in colour; open: no crossing)'\n"
      "set grid\nset key off\nset logscale x\nset offsets graph 0.05, graph 0.05, graph 0.05, graph 0.05\n"
      "plot file0 u ($3/$5-1):2:($7>0?$8:1/0) w p pt 7 ps 2.5 lc palette, "
      "file0 u ($3/$5-1):2:($7>0?1/0:0) w p pt 6 ps 2.5 lc rgb 'gray'\n";
  const char *fl[1] = {tsv};
  int pr = ks_plot_png(png, 900, 640, script, 1, fl);
  if (pr && pr != KS_EUNSUPPORTED) {
    ks_cli_error("mpemba: the map figure failed (%s)", ks_strerror(pr));
    return KS_EXIT_FAIL;
  }
  return KS_EXIT_OK;
}

/* The map (ks_mpemba_map) into DIR/mpemba_map.tsv and mpemba_map.png. */
static int mpemba_map(const ks_mpemba_options *o, const double *xs, int nx, const double *das, int nd,
                      double cold_ratio, const char *out, const char *cmd, int json, int quiet) {
  char msg[512];
  if (ks_mpemba_map_check(o, xs, nx, das, nd, cold_ratio, msg, sizeof msg)) return ks_cli_lib_error(msg);
  if (ks_cli_make_outdir(out)) return KS_EXIT_FAIL;
  ks_mpemba_map_row *rows = calloc((size_t)nx * nd, sizeof *rows);
  if (!rows) return KS_EXIT_FAIL;
  double Tst = 0;
  int rc = ks_mpemba_map(o, xs, nx, das, nd, cold_ratio, rows, &Tst, log_line, &quiet, msg, sizeof msg);
  if (rc) {
    ks_cli_error("mpemba --map: %s", msg);
    free(rows);
    return rc == KS_EINVAL ? KS_EXIT_USAGE : KS_EXIT_FAIL;
  }
  char path[4096];
  if (ks_path_join(path, sizeof path, out, "mpemba_map.tsv")) {
    free(rows);
    return KS_EXIT_USAGE;
  }
  const char *cols[] = {"T0_hot_over_Tst", "da2", "T0_hot", "a2_hot", "T0_cold", "a2_cold", "solver_crossed",
                        "solver_t_cross", "solver_max_gap", "sonine_crossed", "sonine_t_cross", "sonine_max_gap"};
  char meta[4096];
  snprintf(meta, sizeof meta,
           "%s\nkinsolve %s; Mpemba crossing map, d %d, alpha %.17g; T_st (solver, KINSOL) %.17g; T0_cold = %.17g T_st\n"
           "grid %d (0: default); rtol %g; tmax %g; nout %d\n"
           "crossed: 1 if T_hot - T_cold changes sign and then exceeds 1e-6 T_st; t_cross -1: no crossing\n"
           "max_gap: largest (T_cold - T_hot)/T_st after the crossing",
           cmd, ks_version(), o->dim, o->alpha, Tst, cold_ratio, o->num.grid, o->num.rtol, o->tmax, o->nout);
  ks_tsv *f = NULL;
  rc = ks_tsv_open(&f, path, 12, cols, meta);
  for (int k = 0; !rc && k < nx * nd; k++) {
    const ks_mpemba_map_row *w = &rows[k];
    double row[12] = {w->x, w->da2, w->T0_hot, w->a2_hot, w->T0_cold, w->a2_cold, w->solver_crossed,
                      w->solver_crossed ? w->solver_t_cross : -1, w->solver_max_gap, w->sonine_crossed,
                      w->sonine_crossed ? w->sonine_t_cross : -1, w->sonine_max_gap};
    rc = ks_tsv_row(f, row);
  }
  if (!rc) rc = ks_tsv_finish(f, NULL);
  ks_tsv_free(&f);
  if (rc) {
    ks_cli_error("mpemba --map: cannot write %s (%s)", path, ks_strerror(rc));
    free(rows);
    return KS_EXIT_FAIL;
  }
  map_figure(path, out);
  if (json) {
    json_object *j = json_object_new_object(), *arr = json_object_new_array();
    json_object_object_add(j, "command", json_object_new_string("mpemba"));
    json_object_object_add(j, "version", json_object_new_string(ks_version()));
    json_object_object_add(j, "T_st", num(Tst));
    json_object_object_add(j, "cold_ratio", num(cold_ratio));
    for (int k = 0; k < nx * nd; k++) {
      json_object *e = json_object_new_object();
      json_object_object_add(e, "T0_hot_over_Tst", num(rows[k].x));
      json_object_object_add(e, "da2", num(rows[k].da2));
      json_object_object_add(e, "solver_crossed", json_object_new_boolean(rows[k].solver_crossed));
      json_object_object_add(e, "solver_t_cross", num(rows[k].solver_t_cross));
      json_object_object_add(e, "sonine_crossed", json_object_new_boolean(rows[k].sonine_crossed));
      json_object_object_add(e, "sonine_t_cross", num(rows[k].sonine_t_cross));
      json_object_array_add(arr, e);
    }
    json_object_object_add(j, "map", arr);
    printf("%s\n", json_object_to_json_string_ext(j, JSON_C_TO_STRING_PRETTY));
    json_object_put(j);
  }
  free(rows);
  return KS_EXIT_OK;
}

/* One solver and one DSMC ensemble at a time. */
static int memory_guard(const char *cmd, int dim, double alpha, const ks_memory_numerics *n) {
  ks_model m = ks_model_default();
  m.dim = dim;
  m.alpha = alpha;
  const int grid = n->grid ? n->grid : (dim == 3 ? KS_SOLVER_GRID_3D : 64);
  char what[160];
  snprintf(what, sizeof what, "%s (solver grid %d^%d%s)", cmd, grid, dim, n->dsmc ? ", DSMC" : "");
  return ks_cli_run_guard(cmd, what, &m, grid, 0, 0, n->threads, n->dsmc ? n->particles : 0, 1.0, 1);
}

static int run_mpemba(ks_mpemba_options *o, const char *out, const char *cmd, int json, int quiet) {
  char msg[512];
  if (ks_mpemba_options_check(o, msg, sizeof msg)) return ks_cli_lib_error(msg);
  if (memory_guard("mpemba", o->dim, o->alpha, &o->num)) return KS_EXIT_USAGE;
  if (ks_cli_make_outdir(out)) return KS_EXIT_FAIL;
  ks_mpemba_result r;
  int rc = ks_mpemba_pair(o, &r, log_line, &quiet, msg, sizeof msg);
  if (!rc) rc = ks_mpemba_write(out, o, &r, cmd, msg, sizeof msg);
  if (rc) {
    ks_cli_error("mpemba: %s", msg);
    ks_mpemba_result_free(&r);
    return KS_EXIT_FAIL;
  }
  const ks_mpemba_module *ms[3] = {&r.solver, &r.sonine, &r.dsmc};
  const char *names[3] = {"solver", "sonine", "dsmc"};
  if (!quiet)
    for (int k = 0; k < 3; k++)
      if (ms[k]->hot.n)
        fprintf(stderr, "kinsolve: mpemba %s: %s t_cross = %.6g +- %.2g (max gap %.3g T_st)\n", names[k],
                ms[k]->crossed ? "crossed," : "no crossing;", ms[k]->t_cross, ms[k]->t_cross_se, ms[k]->max_gap);
  if (json) {
    json_object *j = json_object_new_object();
    json_object_object_add(j, "command", json_object_new_string("mpemba"));
    json_object_object_add(j, "version", json_object_new_string(ks_version()));
    json_object_object_add(j, "dim", json_object_new_int(o->dim));
    json_object_object_add(j, "alpha", num(o->alpha));
    json_object_object_add(j, "T0_hot", num(o->T0_hot));
    json_object_object_add(j, "a2_hot", num(o->a2_hot));
    json_object_object_add(j, "T0_cold", num(o->T0_cold));
    json_object_object_add(j, "a2_cold", num(o->a2_cold));
    json_object_object_add(j, "T_st", num(r.T_st));
    json_object_object_add(j, "T_st_sonine", num(r.T_st_sonine));
    for (int k = 0; k < 3; k++)
      if (ms[k]->hot.n) json_object_object_add(j, names[k], mpemba_json(ms[k]));
    if (r.compared) json_object_object_add(j, "pass", json_object_new_boolean(r.pass));
    json_object_object_add(j, "wall_s", num(r.wall));
    printf("%s\n", json_object_to_json_string_ext(j, JSON_C_TO_STRING_PRETTY));
    json_object_put(j);
  }
  if (r.compared)
    fprintf(stderr, "kinsolve: mpemba: solver vs DSMC crossing: %s\n", r.pass ? "PASS" : "FAIL");
  const int fail = r.compared && !r.pass;
  ks_mpemba_result_free(&r);
  return fail ? KS_EXIT_FAIL : KS_EXIT_OK;
}

int ks_cmd_mpemba(int argc, char **argv) {
  ks_mpemba_options o;
  ks_mpemba_options_default(&o);
  ks_model m = ks_model_default();
  const char *out = "out/mpemba", *v;
  int json = 0, quiet = 0, map = 0, nx = 0, nd = 0, r;
  const char *map_tsv = NULL;
  double xs[64], das[64], cold_ratio = 2.0;
  char cmd[2048];
  ks_cli_command_line(argc, argv, cmd, sizeof cmd);
  for (int i = 1; i < argc; i++) {
    int rc = 0;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      fputs(mpemba_help, stdout);
      return KS_EXIT_OK;
    }
    if (ks_cli_model_option(argc, argv, &i, &m, &rc)) {
    } else if (num_option(argc, argv, &i, &o.num, &o.tmax, &o.nout, &out, &json, &quiet, &rc)) {
    } else if ((r = ks_cli_match(argc, argv, &i, "--hot", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : pair_of("--hot", v, &o.T0_hot, &o.a2_hot);
    } else if ((r = ks_cli_match(argc, argv, &i, "--cold", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : pair_of("--cold", v, &o.T0_cold, &o.a2_cold);
    } else if ((r = ks_cli_match(argc, argv, &i, "--dsmc-data", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else o.dsmc_file = v;
    } else if ((r = ks_cli_match(argc, argv, &i, "--dsmc-tmax", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--dsmc-tmax", v, 0, 1e6, KS_CLI_LO_OPEN, &o.dsmc_tmax);
    } else if ((r = ks_cli_match(argc, argv, &i, "--dsmc-nout", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--dsmc-nout", v, 3, 100000, &o.dsmc_nout);
    } else if ((r = ks_cli_match(argc, argv, &i, "--ratios", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double_list("--ratios", v, 0, 1e6, KS_CLI_LO_OPEN, xs, 64, &nx);
    } else if ((r = ks_cli_match(argc, argv, &i, "--da2", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double_list("--da2", v, -1, 1, KS_CLI_CLOSED, das, 64, &nd);
    } else if ((r = ks_cli_match(argc, argv, &i, "--cold-ratio", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--cold-ratio", v, 0, 1e6, KS_CLI_LO_OPEN, &cold_ratio);
    } else if ((r = ks_cli_match(argc, argv, &i, "--map-figure", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else map_tsv = v;
    } else if (ks_cli_flag(argv, i, "--map")) {
      map = 1;
    } else {
      ks_cli_error("mpemba: unknown option '%s' (see kinsolve mpemba --help)", argv[i]);
      return KS_EXIT_USAGE;
    }
    if (rc) return KS_EXIT_USAGE;
  }
  o.dim = m.dim;
  o.alpha = m.alpha;
  o.ge = m.ge;
  if (map_tsv) {
    FILE *fp = fopen(map_tsv, "r");
    if (!fp) {
      ks_cli_error("option --map-figure: cannot read '%s'", map_tsv);
      return KS_EXIT_USAGE;
    }
    fclose(fp);
    if (ks_cli_make_outdir(out)) return KS_EXIT_FAIL;
    return map_figure(map_tsv, out);
  }
  if (map) {
    if (!nx || !nd) {
      ks_cli_error("mpemba --map: needs --ratios X,... and --da2 D,...");
      return KS_EXIT_USAGE;
    }
    if (memory_guard("mpemba", o.dim, o.alpha, &o.num)) return KS_EXIT_USAGE;
    return mpemba_map(&o, xs, nx, das, nd, cold_ratio, out, cmd, json, quiet);
  }
  return run_mpemba(&o, out, cmd, json, quiet);
}

static int run_kovacs(const ks_kovacs_options *o, const char *out, const char *cmd, int json, int quiet) {
  char msg[512];
  if (ks_kovacs_options_check(o, msg, sizeof msg)) return ks_cli_lib_error(msg);
  if (memory_guard("kovacs", o->dim, o->alpha2, &o->num)) return KS_EXIT_USAGE;
  struct stat sb;
  const int existed = stat(out, &sb) == 0;
  if (ks_cli_make_outdir(out)) return KS_EXIT_FAIL;
  ks_kovacs_result r;
  int rc = ks_kovacs_run(o, &r, log_line, &quiet, msg, sizeof msg);
  if (rc == KS_EINVAL) { /* found only once T_st is known: nothing written, the new folder goes */
    if (!existed) rmdir(out);
    ks_kovacs_result_free(&r);
    return ks_cli_lib_error(msg);
  }
  if (!rc) rc = ks_kovacs_write(out, o, &r, cmd, msg, sizeof msg);
  if (rc) {
    ks_cli_error("kovacs: %s", msg);
    ks_kovacs_result_free(&r);
    return KS_EXIT_FAIL;
  }
  const ks_kovacs_module *ms[3] = {&r.solver, &r.sonine, &r.dsmc};
  const char *names[3] = {"solver", "sonine", "dsmc"};
  if (!quiet)
    for (int k = 0; k < 3; k++)
      if (ms[k]->c.n)
        fprintf(stderr, "kinsolve: kovacs %s: T_sw %.8g at t_w %.6g (a2 %.5f); hump %.4e +- %.1e at t %.4g\n", names[k],
                ms[k]->T_sw, ms[k]->t_w, ms[k]->a2_w, ms[k]->hump, ms[k]->hump_se, ms[k]->t_hump);
  if (json) {
    json_object *j = json_object_new_object();
    json_object_object_add(j, "command", json_object_new_string("kovacs"));
    json_object_object_add(j, "version", json_object_new_string(ks_version()));
    json_object_object_add(j, "dim", json_object_new_int(o->dim));
    json_object_object_add(j, "alpha1", num(o->alpha1));
    json_object_object_add(j, "alpha2", num(o->alpha2));
    json_object_object_add(j, "T0", num(o->T0));
    json_object_object_add(j, "a2_0", num(o->a2_0));
    for (int k = 0; k < 3; k++) {
      if (!ms[k]->c.n) continue;
      json_object *e = json_object_new_object();
      json_object_object_add(e, "T_sw", num(ms[k]->T_sw));
      json_object_object_add(e, "t_w", num(ms[k]->t_w));
      json_object_object_add(e, "t_w_se", num(ms[k]->t_w_se));
      json_object_object_add(e, "a2_w", num(ms[k]->a2_w));
      json_object_object_add(e, "hump", num(ms[k]->hump));
      json_object_object_add(e, "hump_se", num(ms[k]->hump_se));
      json_object_object_add(e, "t_hump", num(ms[k]->t_hump));
      json_object_object_add(j, names[k], e);
    }
    if (r.compared) {
      json_object_object_add(j, "compared_with_dsmc", json_object_new_boolean(1));
      json_object_object_add(j, "pass", json_object_new_boolean(r.pass));
      json_object_object_add(j, "max_excess", num(r.max_excess));
    }
    json_object_object_add(j, "wall_s", num(r.wall));
    printf("%s\n", json_object_to_json_string_ext(j, JSON_C_TO_STRING_PRETTY));
    json_object_put(j);
  }
  if (r.compared)
    fprintf(stderr, "kinsolve: kovacs: solver vs DSMC after the switch: %s (max |dT|/(3 se + 2T/N) = %.3g)\n",
            r.pass ? "PASS" : "FAIL", r.max_excess);
  const int fail = r.compared && !r.pass;
  ks_kovacs_result_free(&r);
  return fail ? KS_EXIT_FAIL : KS_EXIT_OK;
}

int ks_cmd_kovacs(int argc, char **argv) {
  ks_kovacs_options o;
  ks_kovacs_options_default(&o);
  const char *out = "out/kovacs", *v;
  int json = 0, quiet = 0, r;
  long dim = 2;
  char cmd[2048];
  ks_cli_command_line(argc, argv, cmd, sizeof cmd);
  for (int i = 1; i < argc; i++) {
    int rc = 0;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      fputs(kovacs_help, stdout);
      return KS_EXIT_OK;
    }
    if (num_option(argc, argv, &i, &o.num, &o.tmax, &o.nout, &out, &json, &quiet, &rc)) {
    } else if ((r = ks_cli_match(argc, argv, &i, "--alpha1", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--alpha1", v, 0, 1, KS_CLI_LO_OPEN | KS_CLI_HI_OPEN, &o.alpha1);
    } else if ((r = ks_cli_match(argc, argv, &i, "--alpha2", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--alpha2", v, 0, 1, KS_CLI_LO_OPEN | KS_CLI_HI_OPEN, &o.alpha2);
    } else if ((r = ks_cli_match(argc, argv, &i, "--ge", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--ge", v, 0, 1e6, KS_CLI_LO_OPEN, &o.ge);
    } else if ((r = ks_cli_match(argc, argv, &i, "--dim", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_long("--dim", v, 2, 3, &dim);
    } else if ((r = ks_cli_match(argc, argv, &i, "--T0", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--T0", v, 1e-6, 1e8, KS_CLI_CLOSED, &o.T0);
    } else if ((r = ks_cli_match(argc, argv, &i, "--dsmc-data", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else o.dsmc_file = v;
    } else if ((r = ks_cli_match(argc, argv, &i, "--a2", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--a2", v, 0, 1, KS_CLI_CLOSED, &o.a2_0);
    } else {
      ks_cli_error("kovacs: unknown option '%s' (see kinsolve kovacs --help)", argv[i]);
      return KS_EXIT_USAGE;
    }
    if (rc) return KS_EXIT_USAGE;
  }
  o.dim = (int)dim;
  return run_kovacs(&o, out, cmd, json, quiet);
}

/* Built-in scenes: the default pair / protocol, with DSMC unless dsmc=0. */
int ks_cmd_memory_scene(const char *which, const char *out, int threads, int nsets, const char *const *sets,
                        int json) {
  int dsmc = 1;
  long runs = 2000;
  for (int k = 0; k < nsets; k++) {
    if (!strcmp(sets[k], "dsmc=0")) dsmc = 0;
    else if (!strncmp(sets[k], "dsmc.runs=", 10)) {
      if (ks_cli_long("dsmc.runs", sets[k] + 10, 2, 1000000000L, &runs)) return KS_EXIT_USAGE;
    } else {
      ks_cli_error("scene %s: --set '%s': valid keys are dsmc=0 and dsmc.runs=R", which, sets[k]);
      return KS_EXIT_USAGE;
    }
  }
  char cmd[256];
  snprintf(cmd, sizeof cmd, "kinsolve scene %s", which);
  if (!strcmp(which, "mpemba")) {
    ks_mpemba_options o;
    ks_mpemba_options_default(&o);
    o.num.dsmc = dsmc;
    o.num.runs = runs;
    o.num.threads = threads;
    return run_mpemba(&o, out ? out : "out/mpemba", cmd, json, 0);
  }
  ks_kovacs_options o;
  ks_kovacs_options_default(&o);
  o.num.dsmc = dsmc;
  o.num.runs = runs;
  o.num.threads = threads;
  return run_kovacs(&o, out ? out : "out/kovacs", cmd, json, 0);
}
