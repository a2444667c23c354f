/* cmd_table.c — `kinsolve table`: steady states and the hydrodynamic decay
 * rate lambda across alpha from the Sonine theory, the spectral solver and
 * DSMC (the README table).  The work is done by ks_steady_table. */
#include "cli.h"

#include "kinsolve/ks_solver.h"

#include "kinsolve/ks_io.h"
#include "kinsolve/ks_par.h"
#include "kinsolve/ks_scene.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void to_stderr(const char *line, void *user) {
  (void)user;
  fprintf(stderr, "%s\n", line);
}

static const char table_help[] =
    "Usage: kinsolve table [--alphas LIST] [--dim D] [--grid N] [--particles N] [--runs R]\n"
    "                      [--batches B] [--seed S] [--t0-factor F] [--window X] [--curves]\n"
    "                      [--no-dsmc] [--no-solver] [--threads T] [--out DIR] [--json] [--quiet]\n\n"
    "Steady state (Delta*_st, T_st, a2_st) and the hydrodynamic decay rate lambda\n"
    "for each alpha from the Sonine theory (Sec. III, (3.21)-(3.22)), the spectral\n"
    "solver and DSMC, both started from a Gaussian at F T_st (default F = 1.3).\n"
    "Solver: relaxation to s = 25/lambda; lambda from the linear-regime decay of\n"
    "zeta(s) (300 zeta_floor < zeta < 1e-3 lambda), error = max(fit error, half-window\n"
    "difference).  DSMC: B independent batches (default 10) run to s = 20/lambda;\n"
    "plateau averages; joint fit T(s) = T_st + A exp(-lambda s) from |T/T_st - 1| <= X\n"
    "on (default X = 0.05), error = max(jackknife over batches, chi^2 error).  The same\n"
    "T(s) fit on the solver's curve (sol_lambda_tfit) measures the bias of that window.\n"
    "Defaults: alphas 0.3,0.5,0.7,0.8,0.9,0.95,0.99, grid 64, DSMC N = 4000 particles x\n"
    "R = 250 runs (N = 4000 keeps the O(1/N) bias of DSMC below its error bar).  Writes\n"
    "DIR/steady_table.tsv and DIR/steady_table.md (default DIR = out/table); --curves\n"
    "also writes the relaxation curves DIR/relax_{solver,dsmc}_<alpha>.tsv.\n";

int ks_cmd_table(int argc, char **argv) {
  ks_steady_table_options o;
  ks_steady_table_options_default(&o);
  double alphas[32] = {0.3, 0.5, 0.7, 0.8, 0.9, 0.95, 0.99};
  int na = 7, json = 0, orc = 0, threads = 0, curves = 0;
  const char *out = "out/table";
  for (int i = 1; i < argc; i++) {
    const char *v;
    int r;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      fputs(table_help, stdout);
      return KS_EXIT_OK;
    } else if (ks_cli_out_threads_option(argc, argv, &i, &out, &threads, &orc)) {
      if (orc) return orc;
    } else if ((r = ks_cli_match(argc, argv, &i, "--alphas", &v)) != 0) {
      if (r < 0 || ks_cli_double_list("--alphas", v, 0.0, 1.0, KS_CLI_LO_OPEN | KS_CLI_HI_OPEN, alphas, 32, &na))
        return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--dim", &v)) != 0) {
      if (r < 0 || ks_cli_int("--dim", v, 2, 3, &o.dim)) return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--grid", &v)) != 0) {
      if (r < 0 || ks_cli_int_value("--grid", v, &o.grid)) return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--particles", &v)) != 0) {
      if (r < 0 || ks_cli_long("--particles", v, 2, 10000000, &o.particles)) return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--runs", &v)) != 0) {
      if (r < 0 || ks_cli_long("--runs", v, 2, 1000000000, &o.runs)) return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--seed", &v)) != 0) {
      long seed;
      if (r < 0 || ks_cli_long("--seed", v, 0, 2147483647, &seed)) return KS_EXIT_USAGE;
      o.seed = (uint64_t)seed;
    } else if ((r = ks_cli_match(argc, argv, &i, "--batches", &v)) != 0) {
      if (r < 0 || ks_cli_int("--batches", v, 1, 1000, &o.batches)) return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--t0-factor", &v)) != 0) {
      if (r < 0 || ks_cli_double("--t0-factor", v, 1.0, 100.0, KS_CLI_LO_OPEN, &o.T0_factor)) return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--window", &v)) != 0) {
      if (r < 0 || ks_cli_double("--window", v, 0.0, 1.0, KS_CLI_LO_OPEN, &o.window_hi)) return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--fit-order", &v)) != 0) {
      if (r < 0 || ks_cli_int("--fit-order", v, 1, 2, &o.fit_order)) return KS_EXIT_USAGE;
    } else if (ks_cli_flag(argv, i, "--curves")) {
      curves = 1;
    } else if (ks_cli_flag(argv, i, "--no-dsmc")) {
      o.modules &= ~KS_SCENE_DSMC;
    } else if (ks_cli_flag(argv, i, "--no-solver")) {
      o.modules &= ~KS_SCENE_SOLVER;
    } else if (ks_cli_flag(argv, i, "--json")) {
      json = 1;
    } else if (ks_cli_flag(argv, i, "--quiet")) {
      o.quiet = 1;
    } else {
      return ks_cli_unknown("table", argv[i]);
    }
  }
  o.threads = threads;
  char cmdline[2048];
  ks_cli_command_line(argc, argv, cmdline, sizeof cmdline);
  o.command = cmdline;
  { /* the solver's ranges, checked by the library */
    char m[KS_MSG_MAX];
    ks_model mo = ks_model_default();
    mo.dim = o.dim;
    ks_grid g = {o.dim, o.grid, o.L > 0 ? o.L : ks_solver_default_L(o.dim, o.grid)};
    ks_solver_options so;
    ks_solver_options_default(&g, &so);
    if (ks_solver_options_check(&g, &mo, &so, m, sizeof m)) return ks_cli_lib_error(m);
    char what[160];
    snprintf(what, sizeof what, "table (solver grid %d^%d, DSMC N = %ld)", o.grid, o.dim, o.particles);
    if (ks_cli_run_guard("table", what, &mo, (o.modules & KS_SCENE_SOLVER) ? o.grid : 0, o.L, 0, o.threads,
                         (o.modules & KS_SCENE_DSMC) ? o.particles : 0, 1.0, 1))
      return KS_EXIT_USAGE;
  }
  if (ks_par_agree(ks_cli_make_outdir(out), NULL, 0, NULL)) return KS_EXIT_FAIL; /* rank 0 creates it */
  if (curves) o.curves_dir = out;
  ks_steady_row rows[32];
  char msg[1024];
  ks_cli_signals_install();
  int trc = ks_steady_table(alphas, na, &o, rows, to_stderr, NULL, msg, sizeof msg);
  if (trc == KS_ESTOPPED) { /* keep the completed rows (alpha NaN: not done) */
    ks_cli_set_incomplete(msg);
    while (na > 0 && isnan(rows[na - 1].alpha)) na--;
  } else if (trc) {
    ks_cli_error("table: %s", msg);
    return KS_EXIT_FAIL;
  }
  const char *cols[] = {"alpha", "son_Delta_star", "son_T", "son_a2", "son_lambda", "son_lambda_gauss",
                        "sol_Delta_star", "sol_T", "sol_T_err", "sol_a2", "sol_a3", "sol_lambda",
                        "sol_lambda_err", "mc_Delta_star", "mc_T", "mc_T_se", "mc_a2", "mc_a2_se",
                        "mc_lambda", "mc_lambda_se", "sol_lambda_tfit", "sol_zeta_floor", "mc_lambda_jk_se",
                        "mc_lambda_fit_se", "mc_chi2_dof", "mc_T_fit"};
  enum { NC = 26 };
  char path[4096], meta[3000];
  snprintf(meta, sizeof meta,
           "kinsolve table: d = %d, solver grid %d, DSMC N = %ld x R = %ld in %d batches, seed %llu, "
           "T0 = %g T_st, DSMC window %g; kinsolve %s\n"
           "son = Sonine theory, sol = spectral solver, mc = DSMC; -999 = not run\ncommand: %s\nMPI ranks %d",
           o.dim, o.grid, o.particles, o.runs, o.batches, (unsigned long long)o.seed, o.T0_factor, o.window_hi,
           ks_version(), cmdline, ks_par_size());
  ks_path_join(path, sizeof path, out, "steady_table.tsv");
  ks_tsv *f = NULL;
  int rc = ks_tsv_open(&f, path, NC, cols, meta);
  char *md = malloc(65536);
  int off = md ? snprintf(md, 65536,
                          "| α | Δ*_st Sonine | Δ*_st solver | Δ*_st DSMC | T_st Sonine | T_st solver | T_st DSMC | "
                          "a₂,st Sonine | a₂,st solver | a₂,st DSMC | λ Sonine (3.22) | λ solver | λ DSMC |\n"
                          "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n")
               : 0;
  if (!md) rc = KS_ENOMEM;
  for (int k = 0; !rc && k < na; k++) {
    const ks_steady_row *r = &rows[k];
    double row[NC] = {r->alpha, r->son_delta_star, r->son_T, r->son_a2, r->son_lambda, r->son_lambda_gauss,
                      r->sol_delta_star, r->sol_T, r->sol_T_err, r->sol_a2, r->sol_a3, r->sol_lambda,
                      r->sol_lambda_err, r->mc_delta_star, r->mc_T, r->mc_T_se, r->mc_a2, r->mc_a2_se,
                      r->mc_lambda, r->mc_lambda_se, r->sol_lambda_tfit, r->sol_zeta_floor, r->mc_lambda_jk_se,
                      r->mc_lambda_fit_se, r->mc_chi2_dof, r->mc_T_fit};
    for (int j = 0; j < NC; j++)
      if (!isfinite(row[j])) row[j] = -999; /* TSV rows must be finite: -999 marks "not run" */
    rc = ks_tsv_row(f, row);
    off += snprintf(md + off, 65536 - off,
                    "| %g | %.5f | %.5f | %.5f ± %.5f | %.4f | %.4f | %.3f ± %.3f | %.4f | %.4f | %.4f ± %.4f | %.5f | "
                    "%.5f ± %.5f | %.5f ± %.5f |\n",
                    r->alpha, r->son_delta_star, r->sol_delta_star, r->mc_delta_star,
                    r->mc_delta_star * 0.5 * r->mc_T_se / r->mc_T, r->son_T, r->sol_T, r->mc_T, r->mc_T_se,
                    r->son_a2, r->sol_a2, r->mc_a2, r->mc_a2_se, r->son_lambda, r->sol_lambda, r->sol_lambda_err,
                    r->mc_lambda, r->mc_lambda_se);
  }
  if (!rc) rc = ks_tsv_finish(f, ks_cli_incomplete()); /* NULL unless interrupted */
  if (md && ks_cli_incomplete()) off += snprintf(md + off, 65536 - off, "\nINCOMPLETE: %s\n", ks_cli_incomplete());
  ks_tsv_free(&f);
  if (!rc) {
    ks_path_join(path, sizeof path, out, "steady_table.md");
    rc = ks_write_file_atomic(path, md, (size_t)off);
  }
  if (md && ks_par_rank() == 0) fputs(md, stderr);
  free(md);
  rc = ks_par_agree(rc, NULL, 0, NULL); /* rank 0 wrote */
  if (rc) {
    ks_cli_error("table: writing into %s failed", out);
    return KS_EXIT_FAIL;
  }
  if (json && ks_par_rank() == 0) {
    json_object *a = json_object_new_array();
    for (int k = 0; k < na; k++) {
      const ks_steady_row *r = &rows[k];
      json_object *j = json_object_new_object();
      json_object_object_add(j, "alpha", ks_cli_json_num(r->alpha));
      json_object_object_add(j, "sonine_T_st", ks_cli_json_num(r->son_T));
      json_object_object_add(j, "solver_T_st", ks_cli_json_num(r->sol_T));
      json_object_object_add(j, "dsmc_T_st", ks_cli_json_num(r->mc_T));
      json_object_object_add(j, "sonine_a2_st", ks_cli_json_num(r->son_a2));
      json_object_object_add(j, "solver_a2_st", ks_cli_json_num(r->sol_a2));
      json_object_object_add(j, "dsmc_a2_st", ks_cli_json_num(r->mc_a2));
      json_object_object_add(j, "sonine_lambda", ks_cli_json_num(r->son_lambda));
      json_object_object_add(j, "solver_lambda", ks_cli_json_num(r->sol_lambda));
      json_object_object_add(j, "solver_lambda_err", ks_cli_json_num(r->sol_lambda_err));
      json_object_object_add(j, "solver_lambda_tfit", ks_cli_json_num(r->sol_lambda_tfit));
      json_object_object_add(j, "dsmc_lambda", ks_cli_json_num(r->mc_lambda));
      json_object_object_add(j, "dsmc_lambda_se", ks_cli_json_num(r->mc_lambda_se));
      json_object_object_add(j, "dsmc_lambda_jk_se", ks_cli_json_num(r->mc_lambda_jk_se));
      json_object_object_add(j, "ranks", json_object_new_int(ks_par_size()));
      json_object_array_add(a, j);
    }
    ks_cli_print_json(a);
  }
  return KS_EXIT_OK;
}
