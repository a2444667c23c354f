/* cmd_steady.c — `kinsolve steady`: the steady state zeta*(alpha, Delta*_st)
 * = 0 (3.15) of the scaled kinetic equation (3.5) solved directly with
 * KINSOL Newton-Krylov (ks_steady_solve), starting from a Gaussian at the
 * Sonine T_st advanced briefly by CVODE.  Optionally checks it against a
 * long-time integration (--check).  Writes steady.tsv (full grid) and
 * steady_radial.tsv and steady_snapshot.tsv (full grid) into --out; summary on stderr, --json on stdout. */
#include "cli.h"

#include "kinsolve/ks_io.h"
#include "kinsolve/ks_par.h"
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

static const char help[] =
    "Usage: kinsolve steady [OPTIONS]\n\n"
    "Solves J[phi; Delta*] = 0 with unit mass, zero momentum and <c^2> = d/2 for (phi, Delta*)\n"
    "by KINSOL Newton-Krylov (GMRES, matrix-free); reports T_st, Delta*_st, a2_st, a3_st.\n\n"
    "  --grid N        points per axis, even, 8..512 (default 64 in 2D, 32 in 3D)\n"
    "  --L L           half-width of the box, 2..100 (default 2 + 0.7 sqrt(N) in 2D,\n"
    "                  ks_grid_default_L(3, N) in 3D)\n"
    "  --threads K     threads of the collision operator, >= 0 (default 1)\n"
    "  --T0 T          temperature of the Gaussian start, 1e-3..1e8 (default: Sonine T_st)\n"
    "  --pre-s S       CVODE integration before Newton, 0..1000 (default 10)\n"
    "  --tol E         KINSOL residual tolerance, 1e-15..1e-3 (default 1e-11)\n"
    "  --absorb K      edge absorber rate beyond |c| = 0.7 L, 0..1000 (default 1 in 2D, 20 in 3D; 0 = off)\n"
    "  --symmetry S    auto | none | reflect | full collision symmetry (default auto)\n"
    "  --check         also integrate to |zeta| < 1e-10 and compare\n"
    "  --out DIR       output folder (default out)\n"
    "  --json          summary as JSON on stdout\n"
    "  --quiet         no progress line for --check on stderr\n"
#ifdef KS_HAVE_MPI
    "\nMPI build: under mpirun with more than one rank, --dim 3 runs the distributed\n"
    "solve (CVODE, then KINSOL on N_Vector_Parallel; FFTW-MPI slabs, one thread per\n"
    "rank); rank 0 writes the files and --json adds \"ranks\".  Not there: --check,\n"
    "--threads > 1 (docs/mpi.md).\n"
#endif
    ;

/* The --json keys both steady paths print. */
static void steady_json(json_object *o, const ks_steady_result *r, double wall, int grid, double L,
                        const ks_sonine_steady *sst) {
  json_object_object_add(o, "T_st", ks_cli_json_num(r->T));
  json_object_object_add(o, "Delta_star_st", ks_cli_json_num(r->delta_star));
  json_object_object_add(o, "a2_st", ks_cli_json_num(r->a2));
  json_object_object_add(o, "a3_st", ks_cli_json_num(r->a3));
  json_object_object_add(o, "residual", ks_cli_json_num(r->res_norm));
  json_object_object_add(o, "zeta_residual", ks_cli_json_num(r->zeta_residual));
  json_object_object_add(o, "newton_iters", json_object_new_int64(r->newton_iters));
  json_object_object_add(o, "gmres_iters", json_object_new_int64(r->lin_iters));
  json_object_object_add(o, "wall_s", ks_cli_json_num(wall));
  json_object_object_add(o, "grid", json_object_new_int(grid));
  json_object_object_add(o, "L", ks_cli_json_num(L));
  if (sst) {
    json_object_object_add(o, "sonine_T_st", ks_cli_json_num(sst->T_st));
    json_object_object_add(o, "sonine_a2_st", ks_cli_json_num(sst->a2_st));
  }
}

#ifdef KS_HAVE_MPI
/* `mpirun -np K kinsolve steady --dim 3` (K > 1): ks_par_steady, rank 0's
 * summary and --json as below (plus "ranks"). */
static int steady_mpi(int argc, char **argv, const ks_model *m, const ks_grid *g, const ks_solver_options *so,
                      double T0, double pre_s, double tol, const char *out, int json) {
  ks_sonine *son = NULL;
  ks_sonine_steady sst;
  int have_sst = ks_sonine_create(m, &son) == KS_OK && ks_sonine_steady_state(son, &sst) == KS_OK;
  ks_sonine_free(&son);
  if (T0 == 0) T0 = have_sst ? sst.T_st : 20.0;
  char cmdline[2048], header[2400], msg[KS_MSG_MAX] = "";

  ks_cli_command_line(argc, argv, cmdline, sizeof cmdline);
  snprintf(header, sizeof header,
           "kinsolve %s; steady state (KINSOL), grid %d^%d, L = %.17g; ranks=%d (distributed: KINSOL on "
           "N_Vector_Parallel); command: %s",
           ks_version(), g->n, m->dim, g->L, ks_par_size(), cmdline);
  ks_steady_options ko;
  ks_steady_options_default(&ko);
  ko.fnorm_tol = tol;
  ko.pre_s = pre_s;
  ks_steady_result res;
  const double w0 = ks_wall_seconds();
  int rc = ks_par_steady(g, m, so, T0, &ko, out, header, &res, msg, sizeof msg);
  const double wall = ks_wall_seconds() - w0;
  rc = ks_par_agree(rc, msg, sizeof msg, NULL); /* already the same on every rank: an agreed end */
  if (ks_par_rank() != 0) return rc ? KS_EXIT_FAIL : KS_EXIT_OK;
  if (rc) {
    ks_cli_error("steady: %s", msg);
    return KS_EXIT_FAIL;
  }
  fprintf(stderr,
          "kinsolve steady: d=%d alpha=%g ge=%g N=%d L=%g, %d MPI ranks (distributed)\n"
          "  T_st = %.12g  Delta*_st = %.12g  a2_st = %.10f  a3_st = %.10f\n"
          "  residual |F| = %.2e, zeta at solution = %.2e, mass err %.1e, <c^2>-d/2 %.1e\n"
          "  KINSOL: %ld Newton iterations, %ld GMRES iterations, %ld F evaluations; wall "
          "%.2f s\n",
          m->dim, m->alpha, m->ge, g->n, g->L, ks_par_size(), res.T, res.delta_star, res.a2, res.a3, res.res_norm,
          res.zeta_residual, res.mass_err, res.m2_err, res.newton_iters, res.lin_iters, res.func_evals, wall);
  if (have_sst)
    fprintf(stderr, "  Sonine: T_st = %.9g, Delta*_st = %.9f, a2_st = %.8f (rel. T diff %.2e)\n", sst.T_st,
            sst.delta_star_st, sst.a2_st, res.T / sst.T_st - 1);
  if (json) {
    json_object *o = json_object_new_object();
    steady_json(o, &res, wall, g->n, g->L, have_sst ? &sst : NULL);
    json_object_object_add(o, "ranks", json_object_new_int(ks_par_size()));
    json_object_object_add(o, "solver", json_object_new_string("distributed"));
    ks_cli_print_json(o);
  }
  return KS_EXIT_OK;
}
#endif

int ks_cmd_steady(int argc, char **argv) {
  ks_model m = ks_model_default();
  int grid = 0, threads = 1, json = 0, check = 0, quiet = 0, rc = 0, sym = KS_SYM_AUTO;
  char cmdline[2048], msg[KS_MSG_MAX];
  int have_absorb = 0;
  double absorb = 0, L = 0, T0 = 0, pre_s = 10, tol = 1e-11;
  const char *out = "out";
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
    else if (ks_cli_flag(argv, i, "--check")) check = 1;
    else if (ks_cli_flag(argv, i, "--quiet")) quiet = 1;
    else if (OPT("--grid")) rc = rc ? rc : ks_cli_int_value("--grid", v, &grid);
    else if (OPT("--symmetry")) rc = rc ? rc : ks_cli_symmetry(v, &sym);
    else if (OPT("--L")) rc = rc ? rc : ks_cli_num("--L", v, &L);
    else if (OPT("--threads")) rc = rc ? rc : ks_cli_int_value("--threads", v, &threads);
    else if (OPT("--T0")) rc = rc ? rc : ks_cli_double("--T0", v, 1e-3, 1e8, 0, &T0);
    else if (OPT("--pre-s")) rc = rc ? rc : ks_cli_double("--pre-s", v, 0, 1000, 0, &pre_s);
    else if (OPT("--tol")) rc = rc ? rc : ks_cli_double("--tol", v, 1e-15, 1e-3, 0, &tol);
    else if (OPT("--absorb")) {
      rc = rc ? rc : ks_cli_num("--absorb", v, &absorb);
      have_absorb = 1;
    }
    else if (OPT("--out")) out = v;
    else return ks_cli_unknown("steady", argv[i]);
#undef OPT
    if (rc) return KS_EXIT_USAGE;
  }
  if (!(m.alpha < 1)) {
    ks_cli_error("option --alpha: the steady state needs alpha < 1 (got %g; T_st = inf)",
                 m.alpha);
    return KS_EXIT_USAGE;
  }
  if (grid == 0) grid = m.dim == 3 ? 32 : 64;
  if (L == 0) L = ks_solver_default_L(m.dim, grid);
  ks_grid g = {m.dim, grid, L};
  ks_solver_options so;
  ks_solver_options_default(&g, &so);
  so.method = KS_SOLVER_BDF;
  so.rtol = 1e-10;
  so.atol = 1e-13;
  so.threads = threads;
  so.steady_tol = 1e-10;
  if (have_absorb) so.absorb = absorb;
  so.collision.symmetry = sym;
  if (ks_solver_options_check(&g, &m, &so, msg, sizeof msg)) return ks_cli_lib_error(msg);
  if (ks_cli_solver_guard("steady", &g, &m, &so, 70)) return KS_EXIT_USAGE; /* KINSOL: GMRES maxl 60 + work */
#ifdef KS_HAVE_MPI
  if (ks_par_size() > 1 && m.dim == 3) { /* the distributed solve, or a clear refusal */
    const char *why = check ? "--check: the distributed steady solve has no long-time comparison"
                      : threads > 1 ? "--threads > 1: the distributed solver runs one thread per rank"
                                    : NULL;
    if (why) {
      if (ks_par_rank() == 0)
        ks_cli_error("the distributed steady solve (%d ranks, --dim 3): %s (docs/mpi.md); run it without mpirun for the serial solve",
                     ks_par_size(), why);
      return KS_EXIT_USAGE;
    }
    return steady_mpi(argc, argv, &m, &g, &so, T0, pre_s, tol, out, json);
  }
#endif
  ks_sonine *son = NULL;
  ks_sonine_steady sst;
  int have_sst = ks_sonine_create(&m, &son) == KS_OK && ks_sonine_steady_state(son, &sst) == KS_OK;
  if (T0 == 0) T0 = have_sst ? sst.T_st : 20.0;
  if (ks_cli_make_outdir(out)) {
    ks_sonine_free(&son);
    return KS_EXIT_FAIL;
  }
  double w0 = ks_wall_seconds();
  ks_solver *S = NULL;
  ks_init init = {.kind = KS_INIT_GAUSS};
  int lr = ks_solver_create(&g, &m, &so, &S);
  if (!lr) lr = ks_solver_init(S, &init, T0);
  if (lr) {
    ks_cli_error("steady: solver set-up failed (%s)", ks_strerror(lr));
    ks_solver_free(&S);
    ks_sonine_free(&son);
    return KS_EXIT_FAIL;
  }
  ks_solver_state integ;
  memset(&integ, 0, sizeof integ);
  int have_integ = 0;
  if (check) {
    /* rows every 10 in s up to s = 2000, the progress line through the observer */
    ks_solver_run_options ro;
    ks_solver_run_options_default(&ro);
    ro.ds = 10.0;
    ro.s_end = 2000.0;
    ro.tail_warn = 0;
    ks_progress pg;
    ks_progress_init(&pg, "steady --check", !quiet);
    ro.observer = ks_progress_observe;
    ro.user = &pg;
    ks_solver_run_result rr;
    lr = ks_solver_run(S, &ro, &rr);
    ks_progress_done(&pg);
    ks_solver_stop why = rr.stop;
    integ = rr.fin;
    ks_solver_run_result_free(&rr);
    if (!lr && why == KS_SOLVER_STEADY) have_integ = 1;
    else ks_cli_error("steady --check: integration did not reach |zeta| < 1e-10: %s",
                      lr ? ks_solver_error(S) : "s = 2000 reached");
    ks_solver_init(S, &init, T0);
  }
  ks_steady_options ko;
  ks_steady_options_default(&ko);
  ko.fnorm_tol = tol;
  ko.pre_s = pre_s;
  ks_steady_result res;
  lr = ks_steady_solve(S, &ko, &res);
  double wall = ks_wall_seconds() - w0;
  if (lr) {
    ks_cli_error("steady: %s", ks_solver_error(S));
    ks_solver_free(&S);
    ks_sonine_free(&son);
    return KS_EXIT_FAIL;
  }
  char path[1200], header[2300];
  ks_cli_command_line(argc, argv, cmdline, sizeof cmdline);
  snprintf(header, sizeof header, "kinsolve %s; steady state (KINSOL), grid %d^%d, L = %.17g; command: %s",
           ks_version(), grid, m.dim, L, cmdline);
  ks_solver_state fs;
  int wr = ks_solver_get_state(S, &fs);
  if (!wr) wr = ks_path_join(path, sizeof path, out, "steady.tsv");
  if (!wr) wr = ks_snapshot_write(path, S, &fs, header);
  if (!wr) wr = ks_path_join(path, sizeof path, out, "steady_radial.tsv");
  if (!wr) wr = ks_radial_write(path, S, grid / 2, fs.s, header);
  /* the full grid, a valid `kinsolve --init file:PATH` with --T0 T_st */
  if (!wr) wr = ks_path_join(path, sizeof path, out, "steady_snapshot.tsv");
  if (!wr) wr = ks_snapshot_write(path, S, &fs, header);
  if (wr) ks_cli_error("steady: cannot write the outputs in %s", out);
  /* error estimate: half the change from the N/2-resolution-free quantities
     is not available here; report the residual-based estimate |zeta| T/gamma */
  fprintf(stderr,
          "kinsolve steady: d=%d alpha=%g ge=%g N=%d L=%g\n"
          "  T_st = %.12g  Delta*_st = %.12g  a2_st = %.10f  a3_st = %.10f\n"
          "  residual |F| = %.2e, zeta at solution = %.2e, mass err %.1e, <c^2>-d/2 %.1e\n"
          "  KINSOL: %ld Newton iterations, %ld GMRES iterations, %ld F evaluations; wall "
          "%.2f s\n",
          m.dim, m.alpha, m.ge, grid, L, res.T, res.delta_star, res.a2, res.a3, res.res_norm,
          res.zeta_residual, res.mass_err, res.m2_err, res.newton_iters, res.lin_iters,
          res.func_evals, wall);
  if (have_sst)
    fprintf(stderr, "  Sonine: T_st = %.9g, Delta*_st = %.9f, a2_st = %.8f (rel. T diff %.2e)\n",
            sst.T_st, sst.delta_star_st, sst.a2_st, res.T / sst.T_st - 1);
  if (have_integ)
    fprintf(stderr,
            "  long-time integration: T = %.12g (rel. diff %.2e), a2 = %.10f (diff %.2e) at s = "
            "%.1f\n",
            integ.T, res.T / integ.T - 1, integ.a2, res.a2 - integ.a2, integ.s);
  if (json) {
    json_object *o = json_object_new_object();
    steady_json(o, &res, wall, grid, L, have_sst ? &sst : NULL);
    if (have_integ) {
      json_object_object_add(o, "integration_T", ks_cli_json_num(integ.T));
      json_object_object_add(o, "integration_a2", ks_cli_json_num(integ.a2));
    }
    ks_cli_print_json(o);
  }
  ks_solver_free(&S);
  ks_sonine_free(&son);
  return wr ? KS_EXIT_FAIL : KS_EXIT_OK;
}
