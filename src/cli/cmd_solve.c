/* cmd_solve.c — `kinsolve [solve]`: deterministic spectral solution of the
 * scaled kinetic equation (3.5) for one or more initial temperatures: parses
 * and validates (ks_solve_config_check), calls ks_solve (src/app/solve.c:
 * runs, TSVs, snapshots, Sonine overlay, temperature.png), prints the
 * summary table on stderr and optionally JSON on stdout.  Default scene (paper Fig. 2): d = 2,
 * alpha = 0.8, Gaussian initial states at T0 = 200 and 10, to steady state. */
#include "cli.h"

#include "kinsolve/ks_io.h"
#include "kinsolve/ks_par.h"
#include "kinsolve/ks_resources.h"
#include "kinsolve/ks_scene.h"
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <fftw3.h>

#define MAX_T0 16
#define KS_COLD_DSTAR_SOLVE 1.0 /* refused above this Delta*_0 (issue 12) */
#define MAX_TIMES 4096

static const char help[] =
    "Usage: kinsolve [solve] [OPTIONS]\n\n"
    "Integrates d phi/ds = J[phi; Delta*] - (zeta/2) div(c phi), d(Delta*)/ds = (zeta/2) Delta*,\n"
    "dt/ds = Delta* (s of (3.19)) with CVODE on an N^d grid in c; T = 1/(2 Delta*^2).\n\n"
    "Scene:\n"
    "  --T0 LIST        initial temperatures, comma-separated, 1e-6..1e8 (default 200,10)\n"
    "  --init SPEC      gauss | square | bigauss:TX,TY[,TZ] | sonine:A2 | file:PATH (default gauss)\n"
    "  --hcs            no energy injection (Delta = 0): homogeneous cooling state,\n"
    "                   T in units of T(0) (one run, T0 = 1); needs alpha < 1\n"
    "Grid and operator:\n"
    "  --grid N         points per axis, even, 8..512 (default 64 in 2D, 48 in 3D)\n"
    "  --L L            half-width of the box [-L,L)^d, 2..100 (default 2 + 0.7 sqrt(N) in 2D,\n"
    "                   the operator's rule ks_grid_default_L = 1.28 sqrt(N) in 3D)\n"
    "  --threads K      threads, >= 0 (default 0 = all cores): the runs (one per T0)\n"
    "                   go in parallel, spare threads go to each collision operator\n"
    "  --dirs M         directions of the collision quadrature, 4..4096 (default 16 in 2D,\n"
    "                   32 (offset set) in 3D)\n"
    "  --lr-tol E       singular-value cut of the operator's low-rank expansion, 0 < E < 1\n"
    "                   (default 1e-6 in 2D and 3D)\n"
    "  --symmetry S     auto | none | reflect | full (default auto: the largest group of the\n"
    "                   grid that the initial state has, measured to 1e-12; the collision\n"
    "                   operator then evaluates one direction per orbit); a group the state\n"
    "                   lacks is refused with its measured asymmetry\n"
    "  --dir-set S      product | offset | lebedev (3D) direction set (default: offset in 2D\n"
    "                   and 3D)\n"
    "  --patient        FFTW_PATIENT planning (slower start, faster transforms)\n"
    "Integrator:\n"
    "  --method M       bdf (BDF + GMRES, default) | adams (Adams + fixed point)\n"
    "  --rtol R         relative tolerance, 1e-14..1e-2 (default 1e-8 in 2D, 1e-7 in 3D)\n"
    "  --tol E          accuracy-driven: the cheapest grid/directions/rtol whose measured\n"
    "                   T(t) error on the default scene is <= E, 1e-8..1e-2 (2D and 3D;\n"
    "                   tables in data/bench/solver2d_dirset, data/bench/solver3d_conv)\n"
    "  --atol A         absolute tolerance on phi relative to max phi, 1e-18..1e-2 (default 1e-12 in\n"
    "                   2D, 1e-10 in 3D)\n"
    "  --filter P       exponential drift filter order (even, 0 = off, default 0)\n"
    "  --absorb K       rate of the moment-free edge absorber, 0..1000 (default 1 in 2D,\n"
    "                   20 in 3D; 0 = off)\n"
    "  --absorb-r X     the absorber acts beyond |c| = X L, 0.1..1.4 (default 0.7)\n"
    "  --absorb-heat K  extra absorber rate per unit contraction -zeta > 0 (heating),\n"
    "                   0..1e5 (default 400)\n"
    "  --init-filter P  filter order for square/file data (even, 0 = off, default 8)\n"
    "  --fp-accel M     Anderson vectors of the Adams fixed-point solver, 0..20 (default 0)\n"
    "  --max-order Q    maximum method order, 0..12 (default: 3 in 3D; otherwise 0 = CVODE's:\n"
    "                   5 BDF, 12 Adams)\n"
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
    "  --quiet          no progress line on stderr (shown on a terminal for runs over 2 s)\n"
    "  --verbose        integrator statistics on stderr\n"
#ifdef KS_HAVE_MPI
    "\nMPI build: under mpirun with more than one rank, --dim 3 runs the distributed\n"
    "solver (CVODE on N_Vector_Parallel, FFTW-MPI slabs, one thread per rank; the\n"
    "runs one after the other); rank 0 writes the files and --json adds \"ranks\".\n"
    "Not there: --method adams, --hcs, --fp-accel, --threads > 1\n"
    "(docs/mpi.md).  --dim 2 runs the serial solver on every rank.\n"
    "  --distributed    the distributed solver also on one rank (for scaling studies)\n"
#endif
    ;

#ifdef KS_HAVE_MPI
static int solve_distributed = 0; /* this run is on the distributed solver (ks_par_solve) */
static ks_par_comm solve_comm;
#endif

static void log_line(const char *line, void *user) {
  (void)user;
  fprintf(stderr, "kinsolve: %s\n", line);
}

static const char *stop_name(const ks_solve_run *r) {
  return r->status == KS_ESTOPPED ? "stopped" : r->status ? "failed" : r->rr.stop == KS_SOLVER_STEADY ? "steady"
                             : r->rr.stop == KS_SOLVER_SMAX ? "s_max" : "t_end";
}

static void summary(const ks_solve_config *c, const ks_solve_result *res) {
  fprintf(stderr, "\nkinsolve solve: d=%d alpha=%g ge=%g N=%d L=%g %s rtol=%g%s\n", c->model.dim,
          c->model.alpha, c->model.ge, c->grid.n, c->grid.L,
          c->so.method == KS_SOLVER_BDF ? "bdf" : "adams", c->so.rtol, c->so.hcs ? " (HCS)" : "");
  fprintf(stderr, "%10s %14s %10s %10s %12s %10s %10s %10s %10s %7s %8s %8s\n", "T0",
          c->so.hcs ? "T/T0 (end)" : "T_st", "+-", "Delta*_st", "a2_st", "+-", "a3_st", "lambda_fit",
          "+-", "stop", "rhs", "wall_s");
  for (int i = 0; i < res->n; i++) {
    const ks_solve_run *r = &res->run[i];
    fprintf(stderr, "%10g %14.9g %10.2g %10.7f %12.8f %10.2g %10.6f %10.6f %10.2g %7s %8ld %8.2f\n", r->T0,
            r->rr.fin.T, r->rr.T_err, r->rr.fin.delta_star, r->rr.fin.a2, r->rr.a2_err, r->rr.fin.a3,
            r->rr.lambda.lambda, r->rr.lambda.err, r->status && r->status != KS_ESTOPPED ? "FAILED" : stop_name(r),
            r->rr.stats.rhs_evals, r->rr.wall);
  }
  const ks_sonine_steady *sst = &res->sst;
  if (res->have_sst)
    fprintf(stderr,
            "Sonine: T_st = %.9g (a2 = 0: %.9g), Delta*_st = %.7f, a2_st = %.8f; lambda (3.22) = "
            "%.6f, lambda Gaussian (3.24) = %.6f\n",
            sst->T_st, sst->T_st_gauss, sst->delta_star_st, sst->a2_st, sst->lambda, sst->lambda_gauss);
  if (c->so.hcs && res->have_hcs && res->n > 0)
    fprintf(stderr, "HCS a2: solver %.8f, van Noije-Ernst (Sonine, Delta* -> 0) %.8f\n",
            res->run[0].rr.fin.a2, res->a2_hcs);
#ifdef KS_HAVE_MPI
  if (solve_distributed) {
    fprintf(stderr, "wall %.2f s for %d run(s) on %d MPI rank(s) (distributed solver); outputs in %s/\n",
            res->wall, res->n, ks_par_size(), c->out);
    return;
  }
#endif
  fprintf(stderr, "wall %.2f s for %d run(s) on %d thread(s); outputs in %s/\n", res->wall, res->n,
          res->threads, c->out);
}

static void json_out(const ks_solve_config *c, const ks_solve_result *res) {
  json_object *o = json_object_new_object();
  json_object *arr = json_object_new_array();
  for (int i = 0; i < res->n; i++) {
    const ks_solve_run *r = &res->run[i];
    json_object *j = json_object_new_object();
#define JD(k, x) json_object_object_add(j, k, ks_cli_json_num(x))
    JD("T0", r->T0);
    json_object_object_add(j, "symmetry", json_object_new_string(ks_symmetry_name(r->group)));
    json_object_object_add(j, "group_order", json_object_new_int(r->group_order));
    JD("T_st", r->rr.fin.T);
    JD("T_st_err", r->rr.T_err);
    JD("Delta_star_st", r->rr.fin.delta_star);
    JD("a2_st", r->rr.fin.a2);
    JD("a2_st_err", r->rr.a2_err);
    JD("a3_st", r->rr.fin.a3);
    JD("zeta_star_end", r->rr.fin.zeta_star);
    JD("lambda_fit", r->rr.lambda.lambda);
    JD("lambda_fit_err", r->rr.lambda.err);
    JD("s_end", r->rr.fin.s);
    JD("t_end", r->rr.fin.t);
    JD("mass_err", r->rr.fin.mass_err);
    JD("min_phi", r->rr.fin.min_phi);
    JD("wall_s", r->rr.wall);
    JD("tail_mass_max", r->rr.tail_max);
#undef JD
    json_object_object_add(j, "rhs_evals", json_object_new_int64(r->rr.stats.rhs_evals));
    json_object_object_add(j, "steps", json_object_new_int64(r->rr.stats.steps));
    json_object_object_add(j, "stop", json_object_new_string(stop_name(r)));
    if (r->status) json_object_object_add(j, "error", json_object_new_string(r->error));
    json_object_array_add(arr, j);
  }
  json_object_object_add(o, "runs", arr);
  json_object_object_add(o, "dim", json_object_new_int(c->model.dim));
  json_object_object_add(o, "alpha", ks_cli_json_num(c->model.alpha));
  json_object_object_add(o, "grid", json_object_new_int(c->grid.n));
  json_object_object_add(o, "L", ks_cli_json_num(c->grid.L));
  json_object_object_add(o, "threads", json_object_new_int(res->threads));
  json_object_object_add(o, "wall_s", ks_cli_json_num(res->wall));
  if (res->have_sst) {
    json_object_object_add(o, "sonine_T_st", ks_cli_json_num(res->sst.T_st));
    json_object_object_add(o, "sonine_a2_st", ks_cli_json_num(res->sst.a2_st));
    json_object_object_add(o, "lambda_3_22", ks_cli_json_num(res->sst.lambda));
    json_object_object_add(o, "lambda_3_24", ks_cli_json_num(res->sst.lambda_gauss));
  }
  if (c->so.hcs && res->have_hcs) json_object_object_add(o, "a2_hcs_sonine", ks_cli_json_num(res->a2_hcs));
#ifdef KS_HAVE_MPI
  if (solve_distributed) { /* the distributed solver (ks_par_solve); times of rank 0 (ks_par.h) */
    const ks_par_comm *m = &solve_comm;
    json_object_object_add(o, "ranks", json_object_new_int(ks_par_size()));
    json_object_object_add(o, "solver", json_object_new_string("distributed"));
    json_object_object_add(o, "mpi_run_wall_s", ks_cli_json_num(m->wall_s));
    json_object_object_add(o, "mpi_run_cpu_s", ks_cli_json_num(m->cpu_s));
    json_object_object_add(o, "mpi_run_cpu_all_ranks_s", ks_cli_json_num(m->cpu_all_s));
    json_object_object_add(o, "mpi_reduce_s", ks_cli_json_num(m->reduce_s));
    json_object_object_add(o, "mpi_reduce_count", json_object_new_int64(m->reduce_n));
    json_object_object_add(o, "mpi_drift_transform_s", ks_cli_json_num(m->drift_s));
    json_object_object_add(o, "mpi_operator_transform_s", ks_cli_json_num(m->op_transform_s));
    json_object_object_add(o, "mpi_operator_exchange_s", ks_cli_json_num(m->op_exchange_s));
    json_object_object_add(o, "mpi_operator_wait_s", ks_cli_json_num(m->op_wait_s));
    json_object_object_add(o, "mpi_transforms", json_object_new_int64(m->transforms_n));
    json_object_object_add(o, "mpi_transpose_s", ks_cli_json_num(m->transpose_s));
  }
#endif
  ks_cli_print_json(o);
}

int ks_cmd_solve(int argc, char **argv) {
  static double T0[MAX_T0] = {200.0, 10.0}, times[MAX_TIMES], snaps[64];
  int nT0 = 2, ntimes = 0, nsnaps = 0;
  ks_model m = ks_model_default();
  int json = 0, verbose = 0, plot = 1, strict = 0, quiet = 0;
  int grid = 0, have_T0 = 0, hcs = 0, method = 1, nout = 200, have_smax = 0, have_nout = 0;
  int filter = 0, init_filter = 8, threads = 0, have_tmax = 0;
  long max_steps = 2000000;
  int have_atol = 0;
  int max_order = 0, have_max_order = 0, have_absorb = 0, fp_accel = 0, dirs = 0, patient = 0,
      have_rtol = 0, sym = KS_SYM_AUTO,
      dir_set = KS_DIRS_AUTO;
  double lr_tol = 0, tol = 0, ds = 2.0;
  double absorb = 0, absorb_r = KS_SOLVER_ABSORB_R, absorb_heat = KS_SOLVER_ABSORB_HEAT;
  double L = 0, rtol = 1e-8, atol = 1e-12, tmax = 0, smax = 2000, steady_tol = 1e-7;
  const char *init = "gauss", *out = "out";
  int rc = 0, cold_ok = 0;
  for (int i = 1; i < argc; i++) {
    const char *v;
    int r;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      printf("%s\n%s", help, ks_cli_model_help);
      return KS_EXIT_OK;
    }
    if (ks_cli_model_option(argc, argv, &i, &m, &rc)) {
      if (rc) return KS_EXIT_USAGE;
      continue;
    }
#define OPT(name) ((r = ks_cli_match(argc, argv, &i, name, &v)) != 0 && (r > 0 || (rc = 2)))
    if (ks_cli_flag(argv, i, "--json")) json = 1;
    else if (ks_cli_flag(argv, i, "--verbose")) verbose = 1;
    else if (ks_cli_flag(argv, i, "--quiet")) quiet = 1;
    else if (ks_cli_flag(argv, i, "--hcs")) hcs = 1;
    else if (ks_cli_flag(argv, i, "--no-plot")) plot = 0;
    else if (ks_cli_flag(argv, i, "--strict")) strict = 1;
    else if (ks_cli_flag(argv, i, "--patient")) patient = 1;
    else if (ks_cli_flag(argv, i, "--cold-unresolved")) cold_ok = 1;
#ifdef KS_HAVE_MPI
    else if (ks_cli_flag(argv, i, "--distributed")) solve_distributed = 1;
#endif
    else if (OPT("--grid")) rc = rc ? rc : ks_cli_int_value("--grid", v, &grid);
    else if (OPT("--L")) rc = rc ? rc : ks_cli_num("--L", v, &L);
    else if (OPT("--threads")) rc = rc ? rc : ks_cli_int_value("--threads", v, &threads);
    else if (OPT("--T0")) {
      rc = rc ? rc : ks_cli_double_list("--T0", v, -HUGE_VAL, HUGE_VAL, KS_CLI_CLOSED, T0, MAX_T0, &nT0);
      have_T0 = 1;
    } else if (OPT("--init")) init = v;
    else if (OPT("--method")) {
      static const char *const ms[] = {"adams", "bdf", NULL}; /* index = method */
      rc = rc ? rc : ks_cli_choice("--method", v, ms, &method);
    } else if (OPT("--rtol")) {
      rc = rc ? rc : ks_cli_num("--rtol", v, &rtol);
      have_rtol = 1;
    } else if (OPT("--tol")) rc = rc ? rc : ks_cli_num("--tol", v, &tol);
    else if (OPT("--atol")) {
      rc = rc ? rc : ks_cli_num("--atol", v, &atol);
      have_atol = 1;
    }
    else if (OPT("--filter")) rc = rc ? rc : ks_cli_int_value("--filter", v, &filter);
    else if (OPT("--absorb")) {
      rc = rc ? rc : ks_cli_num("--absorb", v, &absorb);
      have_absorb = 1;
    }
    else if (OPT("--absorb-heat")) rc = rc ? rc : ks_cli_num("--absorb-heat", v, &absorb_heat);
    else if (OPT("--absorb-r")) rc = rc ? rc : ks_cli_num("--absorb-r", v, &absorb_r);
    else if (OPT("--init-filter")) rc = rc ? rc : ks_cli_int_value("--init-filter", v, &init_filter);
    else if (OPT("--max-order")) {
      rc = rc ? rc : ks_cli_int_value("--max-order", v, &max_order);
      have_max_order = 1;
    }
    else if (OPT("--fp-accel")) rc = rc ? rc : ks_cli_int_value("--fp-accel", v, &fp_accel);
    else if (OPT("--dirs")) rc = rc ? rc : ks_cli_int_value("--dirs", v, &dirs);
    else if (OPT("--symmetry")) rc = rc ? rc : ks_cli_symmetry(v, &sym);
    else if (OPT("--dir-set")) {
      if (!rc && (ks_dir_set_parse(v, &dir_set) != KS_OK || dir_set == KS_DIRS_AUTO)) {
        ks_cli_error("option --dir-set: '%s' is not valid; valid values: product, offset, lebedev", v);
        rc = KS_EXIT_USAGE;
      }
    }
    else if (OPT("--lr-tol")) rc = rc ? rc : ks_cli_double("--lr-tol", v, 0, 1, KS_CLI_HI_OPEN | KS_CLI_LO_OPEN, &lr_tol);
    else if (OPT("--max-steps")) rc = rc ? rc : ks_cli_integer("--max-steps", v, &max_steps);
    else if (OPT("--tmax")) {
      rc = rc ? rc : ks_cli_double("--tmax", v, 0, 1e12, KS_CLI_LO_OPEN, &tmax);
      have_tmax = 1;
    } else if (OPT("--nout")) {
      rc = rc ? rc : ks_cli_int("--nout", v, 1, MAX_TIMES, &nout);
      have_nout = 1;
    } else if (OPT("--times")) rc = rc ? rc : ks_cli_double_list("--times", v, -HUGE_VAL, HUGE_VAL, KS_CLI_CLOSED, times, MAX_TIMES, &ntimes);
    else if (OPT("--snapshots")) rc = rc ? rc : ks_cli_double_list("--snapshots", v, 0, 1e12, KS_CLI_LO_OPEN, snaps, 64, &nsnaps);
    else if (OPT("--ds")) rc = rc ? rc : ks_cli_double("--ds", v, 1e-3, 100, 0, &ds);
    else if (OPT("--smax")) {
      rc = rc ? rc : ks_cli_num("--smax", v, &smax);
      have_smax = 1;
    } else if (OPT("--steady-tol")) rc = rc ? rc : ks_cli_num("--steady-tol", v, &steady_tol);
    else if (OPT("--out")) out = v;
    else return ks_cli_unknown("solve", argv[i]);
#undef OPT
    if (rc) return KS_EXIT_USAGE;
  }
  (void)have_nout;
  /* cross-checks of the CLI's own options, all before anything is created */
  if (m.dim == 3 && !have_rtol) rtol = KS_SOLVER_RTOL_3D; /* --tol may still pick its own */
  if (m.dim == 3 && !have_atol) atol = KS_SOLVER_ATOL_3D;
  if (tol > 0 || tol < 0) {
    if (grid || dirs || have_rtol) {
      ks_cli_error("option --tol picks --grid, --dirs and --rtol; do not give them too");
      return KS_EXIT_USAGE;
    }
    double terr = 0;
    int trc = ks_solver_config_for_tol(m.dim, tol, &grid, &dirs, &rtol, &terr);
    if (trc == KS_EUNSUPPORTED && m.dim == 3) {
      ks_cli_error("option --tol: tol = %g is below the error of every calibrated 3D configuration "
                   "(the most accurate, N = 48, has 2.7e-5; data/bench/solver3d_conv)", tol);
      return KS_EXIT_USAGE;
    }
    if (trc) {
      ks_cli_error("option --tol: tol = %g: %s (1e-8 <= tol <= 1e-2)", tol, ks_strerror(trc));
      return KS_EXIT_USAGE;
    }
    fprintf(stderr,
            "kinsolve: --tol %g: grid %d, %d directions, rtol %g (measured T(t) error %.1e on "
            "the default scene)\n",
            tol, grid, dirs, rtol, terr);
  }
  if (have_tmax && ntimes) {
    ks_cli_error("options --tmax and --times exclude each other");
    return KS_EXIT_USAGE;
  }
  if (hcs) {
    if (have_T0) {
      ks_cli_error("option --hcs: temperatures are in units of T(0); do not give --T0");
      return KS_EXIT_USAGE;
    }
    T0[0] = 1.0;
    nT0 = 1;
    if (!have_smax) smax = 40;
  }
  for (int i = 0; !hcs && !cold_ok && i < nT0; i++) /* issue 12 */
    if (ks_delta_star_from_T(T0[i]) > KS_COLD_DSTAR_SOLVE) {
      ks_cli_error("--T0 %g: a cold start (Delta*_0 = %.3g > %g) that the fixed velocity box "
                   "cannot resolve; use 'kinsolve coldstart --T0 %g' (DSMC hand-off), or "
                   "--cold-unresolved to run it anyway",
                   T0[i], ks_delta_star_from_T(T0[i]), KS_COLD_DSTAR_SOLVE, T0[i]);
      return KS_EXIT_USAGE;
    }
  if (have_tmax) {
    ntimes = nout;
    for (int k = 0; k < nout; k++) times[k] = tmax * (k + 1) / nout;
  }
  char cmdline[2048], msg[KS_MSG_MAX];
  ks_cli_command_line(argc, argv, cmdline, sizeof cmdline);
  ks_solve_config c;
  ks_solve_config_default(&c);
  c.model = m;
  if (grid == 0) grid = m.dim == 3 ? KS_SOLVER_GRID_3D : 64;
  c.grid.dim = m.dim;
  c.grid.n = grid;
  c.grid.L = L == 0 && grid >= 2 ? ks_solver_default_L(m.dim, grid) : L;
  if (ks_init_parse(init, m.dim, &c.init, msg, sizeof msg) != KS_OK) {
    ks_cli_error("option --init: %s", msg);
    return KS_EXIT_USAGE;
  }
  ks_solver_options_default(&c.grid, &c.so);
  c.so.method = method ? KS_SOLVER_BDF : KS_SOLVER_ADAMS;
  c.so.rtol = rtol;
  c.so.atol = atol;
  c.so.max_steps = max_steps;
  if (have_max_order) c.so.max_order = max_order; /* else the library's default */
  c.so.fp_accel = fp_accel;
  c.so.collision.symmetry = sym;
  if (dir_set != KS_DIRS_AUTO) c.so.collision.dir_set = dir_set;
  if (dirs) c.so.collision.n_dirs = dirs;
  if (lr_tol > 0) c.so.collision.lr_tol = lr_tol;
  if (patient) c.so.collision.fftw_flags = FFTW_PATIENT;
  c.so.filter_order = filter;
  c.so.init_filter_order = init_filter;
  if (have_absorb) c.so.absorb = absorb;
  c.so.absorb_r = absorb_r;
  c.so.absorb_heat = absorb_heat;
  c.so.hcs = hcs;
  c.so.steady_tol = (ntimes || hcs) ? 0.0 : steady_tol;
  c.so.s_max = smax;
  c.T0 = T0;
  c.nT0 = nT0;
  c.times = times;
  c.ntimes = ntimes;
  c.ds = ds;
  c.snaps = snaps;
  c.nsnaps = nsnaps;
  c.strict = strict;
  c.plot = plot;
  c.quiet = quiet;
  c.verbose = verbose;
  c.threads = threads;
  c.out = out;
  c.command = cmdline;
  /* the steady tolerance is checked as given, also where the run ignores it */
  ks_solver_options chk = c.so;
  chk.steady_tol = steady_tol;
  if (ks_solver_options_check(&c.grid, &c.model, &chk, msg, sizeof msg) ||
      ks_solve_config_check(&c, msg, sizeof msg))
    return ks_cli_lib_error(msg);
  int distributed = 0;
#ifdef KS_HAVE_MPI
  if (solve_distributed && c.model.dim != 3) {
    if (ks_par_rank() == 0) ks_cli_error("option --distributed: the distributed solver is 3D only (--dim 3)");
    return KS_EXIT_USAGE;
  }
  if ((ks_par_size() > 1 || solve_distributed) && c.model.dim == 3) { /* the distributed solver, or a clear refusal */
    const char *why = ks_par_solve_unsupported(&c);
    if (!why && threads > 1) why = "--threads > 1: the distributed solver runs one thread per rank";
    if (why) {
      if (ks_par_rank() == 0)
        ks_cli_error("the distributed solver (%d rank(s), --dim 3): %s (docs/mpi.md); run it without mpirun for the serial solver",
                     ks_par_size(), why);
      return KS_EXIT_USAGE; /* the same command line on every rank: each exits 2 by itself */
    }
    distributed = solve_distributed = 1;
  }
#endif
  size_t mem = 0;
  char src[128];
  if (!distributed && ks_solve_memory_estimate(&c, ks_cli_memory_limit(src, sizeof src), &mem) == KS_OK) {
    char what[160];
    snprintf(what, sizeof what, "%d run(s) on a %d^%d grid", c.nT0, c.grid.n, c.grid.dim);
    if ((rc = ks_cli_memory_guard("solve", what, mem))) return rc;
    if (verbose)
      fprintf(stderr, "kinsolve: memory estimate %.1f MiB + %.0f MiB process base (limit: %s)\n",
              mem / 1048576.0, KS_MEM_BASE / 1048576.0, src);
  }
  ks_cli_signals_install();
  if (c.init.kind == KS_INIT_FILE) {
    /* validate the file on the grid before creating anything */
    double *phi = malloc(ks_grid_size(&c.grid) * sizeof(double));
    int lr = phi ? ks_snapshot_load(&c.grid, c.init.path, phi, msg, sizeof msg) : KS_ENOMEM;
    free(phi);
    if (lr) {
      ks_cli_error("option --init: %s", msg);
      return KS_EXIT_USAGE;
    }
  }
  if (!distributed && ks_cli_make_outdir(c.out)) return KS_EXIT_FAIL; /* distributed: agreed in ks_par_solve */
  ks_solve_result res;
#ifdef KS_HAVE_MPI
  rc = distributed ? ks_par_solve(&c, &res, ks_par_rank() == 0 ? log_line : NULL, NULL, msg, sizeof msg, &solve_comm)
                   : ks_solve(&c, &res, log_line, NULL, msg, sizeof msg);
#else
  rc = ks_solve(&c, &res, log_line, NULL, msg, sizeof msg);
#endif
  int failed = rc != KS_OK;
  const int speak = !distributed || ks_par_rank() == 0;
  if (res.n == 0 && rc && speak) ks_cli_error("%s", msg);
  for (int i = 0; i < res.n && speak; i++) {
    const ks_solve_run *r = &res.run[i];
    if (r->status)
      ks_cli_error("run T0 = %g: %s (rows written so far kept in %s)", r->T0, r->error,
                   r->tsv[0] ? r->tsv : "no file");
    else if (r->rr.tail_flag)
      fprintf(stderr,
              "kinsolve: warning: run T0 = %g: mass %.2e near the box edge (threshold %.1e): "
              "the box may be too small for the tails; raise --L/--grid (--strict makes "
              "this an error)\n",
              r->T0, r->rr.tail_max, KS_SOLVER_TAIL_WARN);
    if (verbose) {
      const ks_solver_stats *s = &r->rr.stats;
      fprintf(stderr,
              "  run %d CVODE: steps %ld, rhs evals %ld, collision evals %ld, nonlinear iters %ld "
              "(conv. fails %ld), error-test fails %ld, linear iters %ld, prec. solves %ld, "
              "roots %ld, last step %.3g, last order %d; wall %.3f s\n",
              i, s->steps, s->rhs_evals, s->collision_evals, s->nonlin_iters, s->nonlin_fails,
              s->err_fails, s->lin_iters, s->prec_solves, s->roots, s->last_step, s->last_order,
              r->rr.wall);
    }
  }
  if (speak) summary(&c, &res);
  if (json) json_out(&c, &res);
  ks_solve_result_free(&res);
  if (distributed) /* the same status on every rank (agreed or collective): an agreed end, no abort */
    failed = ks_par_agree(failed ? KS_EIO : KS_OK, msg, sizeof msg, NULL) != KS_OK;
  return failed ? KS_EXIT_FAIL : KS_EXIT_OK;
}
