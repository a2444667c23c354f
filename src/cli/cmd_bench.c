/* cmd_bench.c — `kinsolve bench`: run time against error of every module
 * (ks_bench.h).  Parses the options strictly and calls ks_bench_run. */
#include "cli.h"

#include "kinsolve/ks_bench.h"
#include "kinsolve/ks_collision.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char help[] =
    "Usage: kinsolve bench [OPTIONS]\n\n"
    "Benchmarks run time against error and writes TSV files (machine, compiler and\n"
    "library versions in '#' lines), PNG plots and markdown tables (bench_tables.md)\n"
    "into the output folder.  Each timed point is the median of --repeat runs (min and\n"
    "max are reported too).  Parts (--only):\n"
    "  operator  collision operator over N x directions: ms per apply, FFT lower bound,\n"
    "            error against the exact Gaussian moments and an N = 128 bigauss reference\n"
    "  scaling   time per apply against N (d = 2: 16..256, d = 3: 16..64), fitted exponent\n"
    "  threads   1 -> 2 threads: operator apply and plain FFTW transforms\n"
    "  solver    full solve over N x rtol against a converged reference (N = 96,\n"
    "            rtol 1e-10), cached as bench_solver_ref_N96.tsv in the folder\n"
    "  dsmc      particles x runs: wall time against standard error; bias of T_st vs N\n"
    "  sonine    model error of the Sonine theory against the solver across alpha\n\n"
    "Options:\n"
    "  --quick           reduced set, small problems (about 2 minutes on 2 cores); the\n"
    "                    solver part uses a cached N = 96 reference when the folder has\n"
    "                    one, else computes an N = 48 reference\n"
    "  --out DIR         output folder (default data/bench, relative to the current folder)\n"
    "  --repeat K        timed repeats per point, 5 <= K <= 1000 (default 5)\n"
    "  --only LIST       comma-separated parts: operator,scaling,threads,solver,dsmc,sonine\n"
    "                    (default: all)\n"
    "  --threads T       threads for DSMC and the Sonine-table solves, and the top of the\n"
    "                    thread scan, 1 <= T <= 256 (default 2); operator and solver\n"
    "                    timings use one thread\n"
    "  --symmetry S      auto | none | reflect | full: group of the operator and scaling\n"
    "                    timings (Gaussian input, so auto = full); bench_operator_sym.tsv\n"
    "                    always compares none with the group (full for none) (default none)\n"
    "  --no-plot         no PNG files\n"
    "  --fresh-reference recompute the solver reference even if cached (needed after\n"
    "                    any change to the solver or the collision operator)\n"
    "  --quiet           no progress lines on stderr\n"
    "  --json            print a JSON summary of the key numbers on stdout\n"
    "  --help            this text\n"
    "The full run takes about 30-40 minutes on 2 cores; run it on an idle machine.\n";

typedef struct {
  ks_bench_options o;
  int json, quiet;
} bench_args;

static void progress(const char *line, void *user) {
  (void)user;
  fprintf(stderr, "bench: %s\n", line);
  fflush(stderr);
}

static int parse_only(const char *v, unsigned *parts) {
  static const char *const names[] = {"operator", "solver", "dsmc", "sonine", "scaling", "threads"};
  static const unsigned bits[] = {KS_BENCH_OPERATOR, KS_BENCH_SOLVER, KS_BENCH_DSMC,
                                  KS_BENCH_SONINE,   KS_BENCH_SCALING, KS_BENCH_THREADS};
  unsigned p = 0;
  const char *s = v;
  if (!*v) {
    ks_cli_error("option --only: empty list; valid parts: operator,scaling,threads,solver,dsmc,sonine");
    return KS_EXIT_USAGE;
  }
  while (*s) {
    size_t n = strcspn(s, ",");
    int found = -1;
    for (int k = 0; k < 6; k++)
      if (n == strlen(names[k]) && !strncmp(s, names[k], n)) found = k;
    if (found < 0) {
      ks_cli_error("option --only: '%s': unknown part '%.*s'; valid parts: "
                   "operator,scaling,threads,solver,dsmc,sonine", v, (int)n, s);
      return KS_EXIT_USAGE;
    }
    p |= bits[found];
    s += n;
    if (*s == ',') {
      s++;
      if (!*s) {
        ks_cli_error("option --only: '%s': trailing comma", v);
        return KS_EXIT_USAGE;
      }
    }
  }
  *parts = p;
  return KS_EXIT_OK;
}

static int parse(int argc, char **argv, bench_args *a) {
  for (int i = 1; i < argc; i++) {
    const char *v;
    int r, rc = 0;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      fputs(help, stdout);
      return -1;
    }
    if ((r = ks_cli_match(argc, argv, &i, "--out", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else if (!*v) {
        ks_cli_error("option --out: empty folder name");
        rc = KS_EXIT_USAGE;
      } else a->o.out = v;
    } else if ((r = ks_cli_match(argc, argv, &i, "--repeat", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE
                 : ks_cli_int("--repeat", v, KS_BENCH_REPEAT_MIN, KS_BENCH_REPEAT_MAX, &a->o.repeat);
    } else if ((r = ks_cli_match(argc, argv, &i, "--threads", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--threads", v, 1, 256, &a->o.threads);
    } else if ((r = ks_cli_match(argc, argv, &i, "--only", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : parse_only(v, &a->o.parts);
    } else if ((r = ks_cli_match(argc, argv, &i, "--symmetry", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else {
        static const char *const ch[] = {"auto", "none", "reflect", "full", NULL};
        rc = ks_cli_choice("--symmetry", v, ch, &a->o.symmetry);
      }
    } else if (ks_cli_flag(argv, i, "--quick")) {
      a->o.quick = 1;
    } else if (ks_cli_flag(argv, i, "--no-plot")) {
      a->o.plots = 0;
    } else if (ks_cli_flag(argv, i, "--fresh-reference")) {
      a->o.reuse_reference = 0;
    } else if (ks_cli_flag(argv, i, "--quiet")) {
      a->quiet = 1;
    } else if (ks_cli_flag(argv, i, "--json")) {
      a->json = 1;
    } else {
      return ks_cli_unknown("bench", argv[i]);
    }
    if (rc) return rc;
  }
  return KS_EXIT_OK;
}

static void add_num(json_object *j, const char *k, double x) { json_object_object_add(j, k, ks_cli_json_num(x)); }

int ks_cmd_bench(int argc, char **argv) {
  bench_args a;
  memset(&a, 0, sizeof a);
  ks_bench_options_default(&a.o);
  a.o.out = "data/bench";
  a.o.symmetry = KS_SYM_NONE; /* the operator/scaling rows time the full operator unless asked */
  int rc = parse(argc, argv, &a);
  if (rc < 0) return KS_EXIT_OK;
  if (rc) return rc;
  if (!a.quiet) a.o.log = progress;
  { /* its largest problem: the 3D N = 64 scaling row, else the 2D N = 128/96 references */
    ks_model m = ks_model_default();
    m.dim = (a.o.parts & KS_BENCH_SCALING) ? 3 : 2;
    if (ks_cli_run_guard("bench", "bench (its largest grid)", &m, m.dim == 3 ? 64 : 128, 0, 0, 1, 0, 1.0, 1))
      return KS_EXIT_USAGE;
  }
  if (ks_cli_make_outdir(a.o.out)) return KS_EXIT_FAIL;
  ks_cli_signals_install(); /* SIGINT/SIGTERM: the part running ends after its current row */
  ks_bench_summary s;
  char msg[512];
  rc = ks_bench_run(&a.o, &s, msg, sizeof msg);
  if (rc) {
    ks_cli_error("bench failed: %s%s%s (the files written so far are kept; a failing part's TSV ends "
                 "with '# INCOMPLETE')", ks_strerror(rc), msg[0] ? ": " : "", msg);
  }
  if (a.json) {
    json_object *j = json_object_new_object();
    json_object_object_add(j, "out", json_object_new_string(a.o.out));
    json_object_object_add(j, "status", json_object_new_string(rc ? "failed" : "ok"));
    json_object_object_add(j, "quick", json_object_new_boolean(a.o.quick));
    json_object_object_add(j, "repeat", json_object_new_int(a.o.repeat));
    json_object_object_add(j, "symmetry", json_object_new_string(ks_symmetry_name(a.o.symmetry)));
    json_object_object_add(j, "files", json_object_new_int(s.files));
    add_num(j, "wall_s", s.wall_s);
    json_object *op = json_object_new_object();
    add_num(op, "ms_per_apply_d2_N64_dirs24", s.op_ms_n64);
    add_num(op, "cpu_ms_per_apply_d2_N64_dirs24", s.op_cpu_ms_n64);
    add_num(op, "fft_bound_ms_d2_N64_dirs24", s.op_fft_bound_ms_n64);
    add_num(op, "gauss_err_d2_N64_dirs24", s.op_gauss_err_n64);
    add_num(op, "ref_err_d2_N64_dirs24", s.op_ref_err_n64);
    json_object_object_add(j, "operator", op);
    json_object *sc = json_object_new_object();
    add_num(sc, "p_d2", s.scale_p2);
    add_num(sc, "p_d2_se", s.scale_p2_se);
    add_num(sc, "p_d2_NdlogN", s.scale_p2_expected);
    add_num(sc, "p_d3", s.scale_p3);
    add_num(sc, "p_d3_se", s.scale_p3_se);
    add_num(sc, "p_d3_NdlogN", s.scale_p3_expected);
    json_object_object_add(j, "scaling", sc);
    json_object *th = json_object_new_object();
    add_num(th, "speedup_operator_d2", s.thr_speedup_op2);
    add_num(th, "speedup_operator_d3", s.thr_speedup_op3);
    add_num(th, "speedup_fft_d3", s.thr_speedup_fft);
    json_object_object_add(j, "threads", th);
    json_object *so = json_object_new_object();
    json_object_object_add(so, "ref_N", s.sol_ref_n ? json_object_new_int(s.sol_ref_n) : NULL);
    add_num(so, "ref_rtol", s.sol_ref_rtol);
    add_num(so, "best_wall_s_err_1e-4", s.sol_best_wall_1e4);
    json_object_object_add(so, "best_N_err_1e-4",
                           isfinite(s.sol_best_wall_1e4) ? json_object_new_int(s.sol_best_n_1e4) : NULL);
    add_num(so, "best_rtol_err_1e-4", s.sol_best_rtol_1e4);
    add_num(so, "best_wall_s_err_1e-6", s.sol_best_wall_1e6);
    json_object_object_add(so, "best_N_err_1e-6",
                           isfinite(s.sol_best_wall_1e6) ? json_object_new_int(s.sol_best_n_1e6) : NULL);
    add_num(so, "best_rtol_err_1e-6", s.sol_best_rtol_1e6);
    json_object_object_add(j, "solver", so);
    json_object *mc = json_object_new_object();
    add_num(mc, "T_inf", s.mc_T_inf);
    add_num(mc, "T_inf_se", s.mc_T_inf_se);
    add_num(mc, "b", s.mc_b);
    add_num(mc, "b_se", s.mc_b_se);
    json_object_object_add(j, "dsmc", mc);
    json_object *sn = json_object_new_object();
    add_num(sn, "max_rel_err_T_st", s.son_max_rel_err_T);
    add_num(sn, "max_abs_err_a2_st", s.son_max_abs_err_a2);
    add_num(sn, "max_rel_err_lambda", s.son_max_rel_err_lambda);
    json_object_object_add(j, "sonine", sn);
    ks_cli_print_json(j);
  }
  return rc ? KS_EXIT_FAIL : KS_EXIT_OK;
}
