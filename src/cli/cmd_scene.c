/* cmd_scene.c — `kinsolve scene` (also `kinsolve --scene X`), `kinsolve
 * figures` and `kinsolve compare`: scenes, the paper's figures and the
 * solver-against-DSMC comparison.  The work is done by ks_scene_run. */
#include "cli.h"

#include "kinsolve/ks_par.h"

#include "kinsolve/ks_io.h"
#include "kinsolve/ks_scene.h"
#include "kinsolve/ks_spectrum.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char scene_help[] =
    "Usage: kinsolve scene NAME|FILE [--set KEY=VALUE]... [--out DIR] [--threads T] [--json] [--quiet]\n"
    "       kinsolve --scene NAME|FILE [...]\n"
    "       kinsolve scene --keys | --list\n\n"
    "Runs one scene: the chosen initial states through the chosen modules (solver,\n"
    "sonine, dsmc), writing <module>_<state>.tsv, the figure <name>.png, compare.tsv\n"
    "(solver against DSMC, when both run) and scene.txt (the scene as run) into the\n"
    "output folder.  NAME is a built-in scene (default, fig1, fig2, fig3, fig4);\n"
    "anything else is read as a scene file (see --keys).  --set overrides one key\n"
    "(repeatable; the first --set state=... replaces the scene's states).\n"
    "Exit status 1 when a comparison fails (|solver - DSMC| > sigma se + bound).\n";

static void to_stderr(const char *line, void *user) {
  (void)user;
  fprintf(stderr, "%s\n", line);
}

static json_object *result_json(const ks_scene *sc, const ks_scene_result *r) {
  json_object *o = json_object_new_object();
  json_object_object_add(o, "scene", json_object_new_string(sc->name));
  json_object_object_add(o, "out", json_object_new_string(sc->out));
  json_object_object_add(o, "wall_s", ks_cli_json_num(r->wall_total));
  json_object_object_add(o, "ranks", json_object_new_int(ks_par_size()));
  json_object *arr = json_object_new_array();
  for (int k = 0; k < r->n_states; k++) {
    const ks_scene_state_result *s = &r->st[k];
    json_object *j = json_object_new_object();
    json_object_object_add(j, "state", json_object_new_string(s->label));
    json_object_object_add(j, "T0", ks_cli_json_num(sc->states[k].T0));
    json_object_object_add(j, "T_sonine", ks_cli_json_num(s->T_sonine));
    json_object_object_add(j, "T_solver", ks_cli_json_num(s->T_solver));
    json_object_object_add(j, "a2_solver", ks_cli_json_num(s->a2_solver));
    json_object_object_add(j, "T_dsmc", ks_cli_json_num(s->T_dsmc));
    json_object_object_add(j, "T_dsmc_se", ks_cli_json_num(s->T_dsmc_se));
    json_object_object_add(j, "a2_dsmc", ks_cli_json_num(s->a2_dsmc));
    json_object_object_add(j, "a2_dsmc_se", ks_cli_json_num(s->a2_dsmc_se));
    json_object_object_add(j, "solver_bound_T", ks_cli_json_num(s->solver_bound_T));
    json_object_object_add(j, "solver_bound_a2", ks_cli_json_num(s->solver_bound_a2));
    json_object_object_add(j, "max_z_T", ks_cli_json_num(s->max_z_T));
    json_object_object_add(j, "max_z_a2", ks_cli_json_num(s->max_z_a2));
    json_object_object_add(j, "pass", s->pass < 0 ? NULL : json_object_new_boolean(s->pass));
    json_object_object_add(j, "wall_solver_s", ks_cli_json_num(s->wall_solver));
    json_object_object_add(j, "wall_dsmc_s", ks_cli_json_num(s->wall_dsmc));
    json_object_object_add(j, "rhs_evals", json_object_new_int64(s->rhs_evals));
    json_object_array_add(arr, j);
  }
  json_object_object_add(o, "states", arr);
  json_object_object_add(o, "compared", json_object_new_boolean(r->compared));
  json_object_object_add(o, "pass", r->compared ? json_object_new_boolean(r->pass) : NULL);
  json_object_object_add(o, "figure", r->figure[0] ? json_object_new_string(r->figure) : NULL);
  return o;
}

static int load_scene(const char *what, ks_scene *sc) {
  char msg[1024];
  if (ks_scene_builtin(what, sc) == KS_OK) return KS_EXIT_OK;
  int rc = ks_scene_parse_file(what, sc, msg, sizeof msg);
  if (rc == KS_EIO) {
    ks_cli_error("scene '%s' is neither a built-in scene (default, fig1, fig2, fig3, fig4) nor a readable file", what);
    return KS_EXIT_USAGE;
  }
  if (rc) {
    ks_cli_error("%s", msg);
    return KS_EXIT_USAGE;
  }
  return KS_EXIT_OK;
}

int ks_cmd_scene(int argc, char **argv) {
  ks_scene sc;
  const char *which = NULL, *out = NULL;
  const char *sets[64];
  int nsets = 0, json = 0, threads = -1, rc, orc = 0, quiet = 0;
  for (int i = 1; i < argc; i++) {
    const char *v;
    int r;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      fputs(scene_help, stdout);
      return KS_EXIT_OK;
    } else if (ks_cli_flag(argv, i, "--keys")) {
      fputs(ks_scene_keys_help(), stdout);
      return KS_EXIT_OK;
    } else if (ks_cli_flag(argv, i, "--list")) {
      for (const char *const *n = ks_scene_builtin_names(); *n; n++) printf("%s\n", *n);
      printf("coldstart\nmpemba\nkovacs\n");
      return KS_EXIT_OK;
    } else if ((r = ks_cli_match(argc, argv, &i, "--set", &v)) != 0) {
      if (r < 0) return KS_EXIT_USAGE;
      if (nsets == 64) {
        ks_cli_error("option --set: at most 64 overrides");
        return KS_EXIT_USAGE;
      }
      sets[nsets++] = v;
    } else if (ks_cli_out_threads_option(argc, argv, &i, &out, &threads, &orc)) {
      if (orc) return orc;
    } else if ((r = ks_cli_match(argc, argv, &i, "--scene", &v)) != 0) {
      if (r < 0) return KS_EXIT_USAGE;
      which = v;
    } else if (ks_cli_flag(argv, i, "--json")) {
      json = 1;
    } else if (ks_cli_flag(argv, i, "--quiet")) {
      quiet = 1;
    } else if (argv[i][0] != '-' && !which) {
      which = argv[i];
    } else {
      return ks_cli_unknown("scene", argv[i]);
    }
  }
  if (!which) {
    ks_cli_error("scene: name a built-in scene or a scene file (kinsolve scene --help)");
    return KS_EXIT_USAGE;
  }
  if (!strcmp(which, "coldstart")) /* issue 12: the hand-off scene (cmd_coldstart.c) */
    return ks_cmd_coldstart_scene(out, threads, nsets, sets, json);
  if (!strcmp(which, "mpemba") || !strcmp(which, "kovacs")) /* issue 16 (cmd_memory.c) */
    return ks_cmd_memory_scene(which, out, threads > 0 ? threads : 0, nsets, sets, json);
  if ((rc = load_scene(which, &sc))) return rc;
  int reset = 0;
  char msg[1024];
  for (int k = 0; k < nsets; k++)
    if (ks_scene_set(&sc, sets[k], &reset, msg, sizeof msg)) {
      ks_cli_error("option --set: %s%s", msg,
                   strstr(msg, "unknown key") ? " ('kinsolve scene --keys' lists them)" : "");
      return KS_EXIT_USAGE;
    }
  if (nsets && ks_scene_check(&sc, msg, sizeof msg)) {
    ks_cli_error("option --set: %s", msg);
    return KS_EXIT_USAGE;
  }
  if (out) snprintf(sc.out, sizeof sc.out, "%s", out);
  if (threads >= 0) sc.threads = threads;
  sc.quiet = quiet || ks_par_rank() != 0;
  int off = snprintf(sc.command, sizeof sc.command, "kinsolve scene");
  for (int i = 1; i < argc && off < (int)sizeof sc.command; i++)
    off += snprintf(sc.command + off, sizeof sc.command - off, " %s", argv[i]);
  ks_scene_result res;
  if (ks_par_rank() == 0) fprintf(stderr, "kinsolve: scene %s -> %s\n", sc.name, sc.out);
  /* MPI: the states, or each DSMC ensemble, are split over the ranks; rank 0
   * writes (ks_scene_run).  A failure that ks_scene_run did not agree on
   * (with shared ensembles) makes ks_par_finish abort the job, as the other
   * ranks may wait in an exchange. */
  if ((rc = ks_cli_scene_guard(&sc))) return rc;
  ks_cli_signals_install();
  rc = ks_scene_run(&sc, &res, to_stderr, NULL, msg, sizeof msg);
  if (rc) {
    ks_cli_error("scene %s: %s", sc.name, msg);
    return KS_EXIT_FAIL;
  }
  const int ex = (res.compared && !res.pass) ? KS_EXIT_FAIL : KS_EXIT_OK;
  ks_par_agree(ex, NULL, 0, NULL); /* the same on every rank */
  if (ks_par_rank() != 0) return ex;
  fprintf(stderr, "scene %s done in %.1f s%s\n", sc.name, res.wall_total,
          res.compared ? (res.pass ? "; solver and DSMC agree" : "; solver and DSMC DISAGREE") : "");
  if (json) ks_cli_print_json(result_json(&sc, &res));
  return (res.compared && !res.pass) ? KS_EXIT_FAIL : KS_EXIT_OK;
}

static const char figures_help[] =
    "Usage: kinsolve figures [--out DIR] [--dim 2|3] [--quick] [--dsmc-data DIR] [--threads T]\n"
    "                        [--no-spectrum | --spectrum-only] [--quiet]\n\n"
    "Regenerates the paper's Figs. 1-4 from the built-in scenes fig1..fig4 into\n"
    "DIR/figN/ (default DIR = out/figures): PNG figures with the TSV data behind them.\n"
    "In 2D it then draws the relaxation spectrum against alpha (kinsolve spectrum at\n"
    "alpha = 0.05 .. 0.99, N = 48, absorber 20: the hydrodynamic rate, (3.22), (3.24)\n"
    "and the kinetic eigenvalues) into DIR/spectrum/spectrum_alpha.{tsv,png}\n"
    "(about 3 min CPU; docs/spectrum.md).\n"
    "--dsmc-data DIR  use the stored DSMC results DIR/fig2 (Figs. 2, 3) and DIR/fig4\n"
    "                 (e.g. data/dsmc) instead of running DSMC at the paper's sizes\n"
    "--dim 3          hard spheres: Fig. 2 only, as DIR/fig2_3d (solver N = 40, the 3D default; stored DSMC\n"
    "                 in DIR/fig2_3d with --dsmc-data); no spectrum\n"
    "--quick          small DSMC ensembles (R = 200) and a 32-point grid: a fast look\n"
    "                 only, the 32-point solver is not converged (nor is the first kinetic\n"
    "                 eigenvalue at N = 32: 10 % off at alpha = 0.8)\n"
    "--no-spectrum    skip the spectrum figure; --spectrum-only: draw only it\n"
    "--quiet          no progress line on stderr (shown on a terminal for runs over 2 s)\n";

/* The spectrum against alpha for `kinsolve figures` (d = 2): N = 48, where
 * the hydrodynamic rate is within 5e-7 and the first kinetic rate within
 * 7e-4 of N = 64 (docs/spectrum.md, convergence table); N = 32 with --quick. */
static int figures_spectrum(const char *out, int quick, int threads, int quiet, const char *cmdline) {
  static const double alphas[] = {0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.99};
  ks_model m = ks_model_default();
  ks_grid g = {2, quick ? 32 : 48, 0};
  g.L = ks_solver_default_L(2, g.n);
  ks_solver_options so;
  ks_spectrum_solver_defaults(&g, &so);
  if (threads > 0) so.threads = threads;
  ks_steady_options ko;
  ks_steady_options_default(&ko);
  ko.fnorm_tol = 1e-11;
  ks_spectrum_options o;
  ks_spectrum_options_default(&o);
  o.nev = 8;
  o.symmetry = KS_SYM_FULL; /* the sector of the reduced (auto) operator */
  o.absorb_rate = so.absorb;
  char dir[1100], png[1200], msg[KS_MSG_MAX] = "", header[2600];
  snprintf(dir, sizeof dir, "%s/spectrum", out);
  fprintf(stderr, "kinsolve figures: spectrum against alpha -> %s\n", dir);
  if (ks_cli_solver_guard("figures", &g, &m, &so, 70 + 2 * (o.nev + 2) + 1 + 23)) return KS_EXIT_USAGE;
  if (ks_cli_make_outdir(dir)) return KS_EXIT_FAIL;
  snprintf(header, sizeof header,
           "kinsolve %s; figures: spectrum, d = 2, grid %d^2, symmetry full, tau = %g, nev %d%s; command: %s",
           ks_version(), g.n, o.tau, o.nev, quick ? " (--quick: not converged in N)" : "", cmdline);
  ks_spectrum_scan_options sc = {alphas, (int)(sizeof alphas / sizeof alphas[0]), header, !quiet, NULL, NULL};
  double w0 = ks_wall_seconds();
  if (ks_spectrum_scan(&m, &g, &so, &ko, &o, &sc, dir, png, sizeof png, msg, sizeof msg)) {
    ks_cli_error("figure spectrum: %s", msg);
    return KS_EXIT_FAIL;
  }
  fprintf(stderr, "  %s (%.1f s)\n", png[0] ? png : "no figure (gnuplot missing)", ks_wall_seconds() - w0);
  return KS_EXIT_OK;
}

int ks_cmd_figures(int argc, char **argv) {
  const char *out = "out/figures", *data = NULL;
  int quick = 0, threads = -1, orc = 0, quiet = 0, dim = 2, spectrum = 1;
  for (int i = 1; i < argc; i++) {
    const char *v;
    int r;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      fputs(figures_help, stdout);
      return KS_EXIT_OK;
    } else if (ks_cli_out_threads_option(argc, argv, &i, &out, &threads, &orc)) {
      if (orc) return orc;
    } else if ((r = ks_cli_match(argc, argv, &i, "--dsmc-data", &v)) != 0) {
      if (r < 0) return KS_EXIT_USAGE;
      data = v;
    } else if ((r = ks_cli_match(argc, argv, &i, "--dim", &v)) != 0) {
      if (r < 0) return KS_EXIT_USAGE;
      if (strcmp(v, "2") && strcmp(v, "3")) {
        ks_cli_error("option --dim: '%s' is not valid; valid values: 2, 3", v);
        return KS_EXIT_USAGE;
      }
      dim = v[0] - '0';
    } else if (ks_cli_flag(argv, i, "--quick")) {
      quick = 1;
    } else if (ks_cli_flag(argv, i, "--quiet")) {
      quiet = 1;
    } else if (ks_cli_flag(argv, i, "--no-spectrum")) {
      spectrum = spectrum == 2 ? -1 : 0;
    } else if (ks_cli_flag(argv, i, "--spectrum-only")) {
      spectrum = spectrum == 0 ? -1 : 2;
    } else {
      return ks_cli_unknown("figures", argv[i]);
    }
  }
  if (spectrum < 0) {
    ks_cli_error("options --no-spectrum and --spectrum-only exclude each other");
    return KS_EXIT_USAGE;
  }
  if (spectrum == 2 && dim == 3) {
    ks_cli_error("option --spectrum-only: the spectrum figure is 2D only (drop --dim 3)");
    return KS_EXIT_USAGE;
  }
  /* d = 3: Fig. 2 only, as fig2_3d (solver grid KS_SOLVER_GRID_3D; docs/solver3d.md) */
  const char *figs[] = {"fig1", "fig2", "fig3", "fig4"};
  const int k0 = dim == 3 ? 1 : 0, k1 = spectrum == 2 ? k0 : dim == 3 ? 2 : 4;
  int worst = KS_EXIT_OK;
  for (int k = k0; k < k1; k++) {
    ks_scene sc;
    ks_scene_builtin(figs[k], &sc);
    char name[16];
    snprintf(name, sizeof name, "%s%s", figs[k], dim == 3 ? "_3d" : "");
    if (dim == 3) {
      sc.model.dim = 3;
      sc.grid = KS_SOLVER_GRID_3D;
      sc.rtol = KS_SOLVER_RTOL_3D; /* and the solver's other 3D defaults (ks_solver_options_default) */
      sc.atol = KS_SOLVER_ATOL_3D;
      snprintf(sc.name, sizeof sc.name, "%s", name);
    }
    snprintf(sc.out, sizeof sc.out, "%s/%s", out, name);
    if (threads >= 0) sc.threads = threads;
    sc.quiet = quiet;
    if (quick) {
      sc.runs = 200;
      sc.grid = dim == 3 ? 24 : 32;
    }
    if (data && (sc.modules & KS_SCENE_DSMC))
      snprintf(sc.dsmc_data, sizeof sc.dsmc_data, "%s/%s", data, k == 3 ? "fig4" : name);
    char msg[1024];
    ks_scene_result res;
    fprintf(stderr, "kinsolve figures: %s -> %s\n", figs[k], sc.out);
    if (ks_cli_scene_guard(&sc)) return KS_EXIT_USAGE;
    ks_cli_signals_install();
    if (ks_scene_run(&sc, &res, to_stderr, NULL, msg, sizeof msg)) {
      ks_cli_error("figure %s: %s", figs[k], msg);
      return KS_EXIT_FAIL;
    }
    fprintf(stderr, "  %s (%.1f s)\n", res.figure[0] ? res.figure : "no figure (gnuplot missing)",
            res.wall_total);
    if (res.compared && !res.pass) worst = KS_EXIT_FAIL;
  }
  if (dim == 2 && spectrum && ks_par_rank() == 0) {
    char cmdline[2048];
    ks_cli_command_line(argc, argv, cmdline, sizeof cmdline);
    int sr = figures_spectrum(out, quick, threads, quiet, cmdline);
    if (sr != KS_EXIT_OK) return sr;
  }
  return worst;
}

static const char compare_help[] =
    "Usage: kinsolve compare DSMC.tsv [--out DIR] [--threads T] [--json]\n\n"
    "Reruns the solver scene that matches a DSMC file written by a scene (its\n"
    "'# scene:' header lines) at the file's output times and prints, for T and\n"
    "a2, max |solver - DSMC|/se and pass or fail at compare.sigma standard errors\n"
    "plus the solver's two-grid error bound.  Exit status 1 on failure.\n"
    "Writes solver_<state>.tsv and compare_<state>.tsv into DIR (default out/compare).\n";

int ks_cmd_compare(int argc, char **argv) {
  const char *file = NULL, *out = "out/compare";
  int json = 0, threads = 0, orc = 0;
  for (int i = 1; i < argc; i++) {
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      fputs(compare_help, stdout);
      return KS_EXIT_OK;
    } else if (ks_cli_out_threads_option(argc, argv, &i, &out, &threads, &orc)) {
      if (orc) return orc;
    } else if (ks_cli_flag(argv, i, "--json")) {
      json = 1;
    } else if (argv[i][0] != '-' && !file) {
      file = argv[i];
    } else {
      return ks_cli_unknown("compare", argv[i]);
    }
  }
  if (!file) {
    ks_cli_error("compare: name a DSMC TSV file (kinsolve compare --help)");
    return KS_EXIT_USAGE;
  }
  ks_scene_result res;
  char msg[1024];
  int rc = ks_scene_compare_file(file, out, threads, &res, to_stderr, NULL, msg, sizeof msg);
  if (rc == KS_EINVAL || rc == KS_EIO) {
    ks_cli_error("compare: %s", msg);
    return KS_EXIT_USAGE;
  }
  if (rc) {
    ks_cli_error("compare: %s", msg);
    return KS_EXIT_FAIL;
  }
  const ks_scene_state_result *s = &res.st[0];
  fprintf(stderr,
          "compare %s (%s)\n"
          "  observable  max|solver-DSMC|/se  solver bound   result\n"
          "  T           %10.3f          %10.3g     %s\n",
          file, s->label, s->max_z_T, s->solver_bound_T, s->pass ? "pass" : "see below");
  if (isfinite(s->max_z_a2))
    fprintf(stderr, "  a2          %10.3f          %10.3g\n", s->max_z_a2, s->solver_bound_a2);
  fprintf(stderr, "  criterion: |solver - DSMC| <= sigma se + solver bound + finite-N allowance, at every t\n");
  fprintf(stderr, "  overall: %s\n", res.pass ? "PASS" : "FAIL");
  if (json) {
    json_object *o = json_object_new_object();
    json_object_object_add(o, "file", json_object_new_string(file));
    json_object_object_add(o, "state", json_object_new_string(s->label));
    json_object_object_add(o, "max_z_T", ks_cli_json_num(s->max_z_T));
    json_object_object_add(o, "max_z_a2", ks_cli_json_num(s->max_z_a2));
    json_object_object_add(o, "bound_T", ks_cli_json_num(s->solver_bound_T));
    json_object_object_add(o, "bound_a2", ks_cli_json_num(s->solver_bound_a2));
    json_object_object_add(o, "pass", json_object_new_boolean(res.pass));
    json_object_object_add(o, "wall_s", ks_cli_json_num(res.wall_total));
    ks_cli_print_json(o);
  }
  return res.pass ? KS_EXIT_OK : KS_EXIT_FAIL;
}
