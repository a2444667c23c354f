/* cmd_spectrum.c — `kinsolve spectrum`: the leading eigenvalues of the
 * linearisation of (3.5) with Delta* coupled as in (3.19) at the steady
 * state (ks_spectrum.h): ARPACK on the time-tau map of the linearised flow.
 * Prints the eigenvalues sorted by real part with residuals (stderr), writes
 * spectrum.tsv and eigenvector files into --out, --json on stdout.  With
 * --alphas LIST: one spectrum per alpha, spectrum_alpha.tsv and
 * spectrum_alpha.png (the spectrum against alpha). */
#include "cli.h"

#include "kinsolve/ks_io.h"
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"
#include "kinsolve/ks_spectrum.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char help[] =
    "Usage: kinsolve spectrum [OPTIONS]\n\n"
    "Leading eigenvalues of the linearisation at the steady state of the scaled equation (3.5)\n"
    "with Delta* as in (3.19): ARPACK (Arnoldi, 'LM') on the map exp(tau A) of the linearised\n"
    "flow, lambda = ln(mu)/tau (s units; the hydrodynamic eigenvalue is -lambda of (3.22)).\n"
    "alpha = 1: the elastic operator (Delta = 0) at the Maxwellian.\n\n"
    "  --grid N        points per axis, even, 8..512 (default 48 in 2D, 24 in 3D)\n"
    "  --L L           half-width of the box, 2..100 (default as for steady)\n"
    "  --threads K     threads of the collision operator, >= 0 (default 1)\n"
    "  --symmetry S    auto | none | reflect | full (default auto = full for the steady\n"
    "                  state): perturbations invariant under that group; none = all\n"
    "                  (momentum and anisotropic modes; slower)\n"
    "  --absorb K      edge absorber rate, 0..1000 (default 20, not the solver's 1: the\n"
    "                  absorber's own edge modes decay at ~0.18 K, slower than the\n"
    "                  hydrodynamic mode for K = 1; docs/spectrum.md)\n"
    "  --nev K         eigenvalues besides the conserved ones, 1..200 (default 6)\n"
    "  --ncv K         Arnoldi vectors, 0 = auto\n"
    "  --tau T         time of the map exp(tau A), 0.01..100 (default 2)\n"
    "  --tol E         ARPACK tolerance, 0..1e-2 (default 1e-12)\n"
    "  --rtol E        CVODE tolerance of the linearised flow, 1e-14..1e-4 (default 1e-10)\n"
    "  --fd-eps E      relative step of the centred difference A v, 1e-9..1e-2 (default 1e-5)\n"
    "  --steady-tol E  KINSOL residual tolerance, 1e-15..1e-3 (default 1e-11)\n"
    "  --vectors K     eigenvector files for the first K modes, 0..200 (default 4)\n"
    "  --alphas LIST   one spectrum per alpha (comma list in (0, 1)): spectrum_alpha.tsv and\n"
    "                  spectrum_alpha.png in --out (the figure of the spectrum against alpha)\n"
    "  --out DIR       output folder (default out)\n"
    "  --json          summary as JSON on stdout\n"
    "  --quiet         no progress line on stderr\n";

typedef struct {
  ks_progress pg;
  int ncv;
} prog_ctx;

static void progress(void *user, long mv, double el) {
  prog_ctx *p = user;
  char what[64];
  snprintf(what, sizeof what, "%ld applications of exp(tau A)", mv);
  double f = mv / (3.0 * p->ncv);
  ks_progress_update(&p->pg, el, f < 0.99 ? f : 0.99, what);
}

typedef struct {
  ks_model m;
  ks_grid g;
  ks_solver_options so;
  ks_steady_options ko;
  ks_spectrum_options sp;
  int quiet;
} run_cfg;

/* Steady state + spectrum for cfg; *Tst gets T_st (inf when elastic). */
static int run_one(const run_cfg *c, ks_spectrum_result *r, double *Tst, char *msg, size_t len) {
  ks_solver *S = NULL;
  double *phi = NULL, D = 0;
  int rc = ks_spectrum_steady(&c->m, &c->g, &c->so, &c->ko, &S, &phi, &D, msg, len);
  if (rc) return rc;
  ks_spectrum_options sp = c->sp;
  prog_ctx pc;
  pc.ncv = sp.ncv > 0 ? sp.ncv : 2 * (sp.nev + c->m.dim + 2) + 1;
  char label[64];
  snprintf(label, sizeof label, "spectrum alpha = %g", c->m.alpha);
  ks_progress_init(&pc.pg, label, !c->quiet);
  sp.progress = progress;
  sp.user = &pc;
  *Tst = c->m.alpha < 1 ? 1.0 / (2 * D * D) : INFINITY;
  rc = ks_spectrum_compute(S, phi, D, !(c->m.alpha < 1), &sp, r, msg, len);
  ks_progress_done(&pc.pg);
  free(phi);
  ks_solver_free(&S);
  return rc;
}

static json_object *modes_json(const ks_spectrum_result *r) {
  json_object *a = json_object_new_array();
  for (int j = 0; j < r->nmodes; j++) {
    const ks_spectrum_mode *m = &r->modes[j];
    json_object *e = json_object_new_object();
    json_object_object_add(e, "re", ks_cli_json_num(m->re));
    json_object_object_add(e, "im", ks_cli_json_num(m->im));
    json_object_object_add(e, "residual", ks_cli_json_num(m->residual));
    json_object_object_add(e, "kind", json_object_new_string(ks_mode_kind_name(m->kind)));
    json_object_object_add(e, "overlap", ks_cli_json_num(m->overlap));
    json_object_object_add(e, "temperature_weight", ks_cli_json_num(m->temperature_weight));
    json_object_array_add(a, e);
  }
  return a;
}

typedef struct {
  json_object *ja;
} scan_ctx;

static void scan_each(void *user, const ks_spectrum_alpha_row *w, const ks_spectrum_result *r) {
  scan_ctx *x = user;
  fprintf(stderr, "  alpha = %-5g hydrodynamic rate %.10g  (3.22) %.8g  (3.24) %.8g  first kinetic %.8g\n",
          w->alpha, w->hydro_rate, w->lambda_3_22, w->lambda_3_24, w->kinetic1_rate);
  if (!x->ja) return;
  json_object *e = json_object_new_object();
  json_object_object_add(e, "alpha", ks_cli_json_num(w->alpha));
  json_object_object_add(e, "hydrodynamic_eigenvalue", ks_cli_json_num(r->hydro >= 0 ? r->modes[r->hydro].re : NAN));
  json_object_object_add(e, "lambda_3_22", ks_cli_json_num(w->lambda_3_22));
  json_object_object_add(e, "lambda_3_24", ks_cli_json_num(w->lambda_3_24));
  json_object_object_add(e, "eigenvalues", modes_json(r));
  json_object_array_add(x->ja, e);
}

/* --alphas: the scan and its figure (ks_spectrum_scan, src/app/spectrum.c) */
static int scan(const run_cfg *base, const double *alphas, int na, const char *out, int json,
                const char *header) {
  char msg[KS_MSG_MAX] = "", png[1200];
  scan_ctx x = {json ? json_object_new_array() : NULL};
  ks_spectrum_scan_options sc = {alphas, na, header, !base->quiet, scan_each, &x};
  int rc = ks_spectrum_scan(&base->m, &base->g, &base->so, &base->ko, &base->sp, &sc, out, png, sizeof png, msg,
                            sizeof msg);
  if (!rc && !png[0]) fprintf(stderr, "kinsolve spectrum: gnuplot not installed; no figure\n");
  if (x.ja) {
    if (!rc) {
      json_object *o = json_object_new_object();
      json_object_object_add(o, "spectra", x.ja);
      ks_cli_print_json(o);
    } else
      json_object_put(x.ja);
  }
  if (rc) ks_cli_error("spectrum: %s", msg[0] ? msg : ks_strerror(rc));
  return rc ? KS_EXIT_FAIL : KS_EXIT_OK;
}

int ks_cmd_spectrum(int argc, char **argv) {
  run_cfg c;
  memset(&c, 0, sizeof c);
  c.m = ks_model_default();
  int grid = 0, threads = 1, json = 0, rc = 0, sym = KS_SYM_AUTO, nvf = 4, na = 0;
  double absorb = KS_SPECTRUM_ABSORB, L = 0, stol = 1e-11, alphas[64];
  const char *out = "out";
  ks_spectrum_options_default(&c.sp);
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
    if (ks_cli_flag(argv, i, "--json")) json = 1;
    else if (ks_cli_flag(argv, i, "--quiet")) c.quiet = 1;
    else if (OPT("--grid")) rc = rc ? rc : ks_cli_int_value("--grid", v, &grid);
    else if (OPT("--symmetry")) rc = rc ? rc : ks_cli_symmetry(v, &sym);
    else if (OPT("--L")) rc = rc ? rc : ks_cli_num("--L", v, &L);
    else if (OPT("--threads")) rc = rc ? rc : ks_cli_int_value("--threads", v, &threads);
    else if (OPT("--absorb")) rc = rc ? rc : ks_cli_num("--absorb", v, &absorb);
    else if (OPT("--nev")) rc = rc ? rc : ks_cli_int("--nev", v, 1, 200, &c.sp.nev);
    else if (OPT("--ncv")) rc = rc ? rc : ks_cli_int("--ncv", v, 0, 1000, &c.sp.ncv);
    else if (OPT("--tau")) rc = rc ? rc : ks_cli_double("--tau", v, 0.01, 100, 0, &c.sp.tau);
    else if (OPT("--tol")) rc = rc ? rc : ks_cli_double("--tol", v, 0, 1e-2, 0, &c.sp.tol);
    else if (OPT("--rtol")) rc = rc ? rc : ks_cli_double("--rtol", v, 1e-14, 1e-4, 0, &c.sp.rtol);
    else if (OPT("--fd-eps")) rc = rc ? rc : ks_cli_double("--fd-eps", v, 1e-9, 1e-2, 0, &c.sp.fd_eps);
    else if (OPT("--steady-tol")) rc = rc ? rc : ks_cli_double("--steady-tol", v, 1e-15, 1e-3, 0, &stol);
    else if (OPT("--vectors")) rc = rc ? rc : ks_cli_int("--vectors", v, 0, 200, &nvf);
    else if (OPT("--alphas"))
      rc = rc ? rc : ks_cli_double_list("--alphas", v, 0, 1, KS_CLI_LO_OPEN | KS_CLI_HI_OPEN, alphas, 64, &na);
    else if (OPT("--out")) out = v;
    else return ks_cli_unknown("spectrum", argv[i]);
#undef OPT
    if (rc) return KS_EXIT_USAGE;
  }
  if (!*out) {
    ks_cli_error("option --out: empty folder name");
    return KS_EXIT_USAGE;
  }
  if (grid == 0) grid = c.m.dim == 3 ? 24 : 48;
  if (L == 0) L = ks_solver_default_L(c.m.dim, grid);
  c.g = (ks_grid){c.m.dim, grid, L};
  ks_spectrum_solver_defaults(&c.g, &c.so);
  c.so.threads = threads;
  c.so.absorb = absorb;
  c.so.collision.symmetry = sym;
  if (!(c.m.alpha < 1)) c.so.hcs = 1;
  char msg[KS_MSG_MAX], cmdline[2048], header[2600];
  if (ks_solver_options_check(&c.g, &c.m, &c.so, msg, sizeof msg)) return ks_cli_lib_error(msg);
  /* the sector: a reduced operator sees P v only, so auto means the group of
     the (isotropic) steady state */
  c.sp.symmetry = sym == KS_SYM_AUTO ? KS_SYM_FULL : sym;
  c.sp.absorb_rate = absorb; /* the rule's rate at zeta = 0 */
  if (ks_spectrum_options_check(&c.sp, msg, sizeof msg)) {
    ks_cli_error("%s", msg);
    return KS_EXIT_USAGE;
  }
  ks_steady_options_default(&c.ko);
  c.ko.fnorm_tol = stol;
  { /* KINSOL (70 vectors), ARPACK's basis and work (ncv + 3), the linearised CVODE (~20) */
    const long k = c.sp.nev + 4, ncv = c.sp.ncv > 0 ? c.sp.ncv : (2 * k + 1 > k + 16 ? 2 * k + 1 : k + 16);
    if (ks_cli_solver_guard("spectrum", &c.g, &c.m, &c.so, 70 + ncv + 3 + 20)) return KS_EXIT_USAGE;
  }
  ks_cli_command_line(argc, argv, cmdline, sizeof cmdline);
  if (ks_cli_make_outdir(out)) return KS_EXIT_FAIL;
  snprintf(header, sizeof header, "kinsolve %s; spectrum, d = %d, grid %d^%d, L = %.17g, symmetry %s, tau = %g; command: %s",
           ks_version(), c.m.dim, grid, c.m.dim, L, ks_symmetry_name(c.sp.symmetry), c.sp.tau, cmdline);
  if (na > 0) return scan(&c, alphas, na, out, json, header);

  ks_spectrum_result r;
  double Tst = 0;
  rc = run_one(&c, &r, &Tst, msg, sizeof msg);
  if (rc) {
    ks_cli_error("spectrum: %s", msg);
    return KS_EXIT_FAIL;
  }
  if (r.nconv < c.sp.nev + r.nconserved)
    fprintf(stderr, "kinsolve spectrum: warning: %d of %d Ritz values converged\n", r.nconv, c.sp.nev + r.nconserved);
  int wr = ks_spectrum_write(out, &c.g, &r, nvf, header);
  if (wr) ks_cli_error("spectrum: cannot write the outputs in %s (%s)", out, ks_strerror(wr));
  ks_sonine *son = NULL;
  ks_sonine_steady sst;
  int have = c.m.alpha < 1 && ks_sonine_create(&c.m, &son) == KS_OK && ks_sonine_steady_state(son, &sst) == KS_OK;
  ks_sonine_free(&son);
  fprintf(stderr, "kinsolve spectrum: d=%d alpha=%g N=%d L=%g symmetry=%s tau=%g%s\n", c.m.dim, c.m.alpha, grid, L,
          ks_symmetry_name(c.sp.symmetry), c.sp.tau, c.m.alpha < 1 ? "" : " (elastic, Delta = 0)");
  if (c.m.alpha < 1) fprintf(stderr, "  steady state: T_st = %.12g\n", Tst);
  fprintf(stderr, "  %-4s %-22s %-12s %-10s %-9s %s\n", "rank", "lambda", "residual", "overlap", "T-weight", "kind");
  for (int j = 0; j < r.nmodes; j++) {
    const ks_spectrum_mode *m = &r.modes[j];
    fprintf(stderr, "  %-4d %+.12f%+.2ei %-12.2e %-10.2e %-9.3f %s\n", j, m->re, m->im, m->residual, m->overlap,
            m->temperature_weight, ks_mode_kind_name(m->kind));
  }
  if (have)
    fprintf(stderr, "  Sonine: lambda (3.22) = %.10g, (3.24) = %.10g; hydrodynamic rate here %.12g\n", sst.lambda,
            sst.lambda_gauss, r.hydro >= 0 ? -r.modes[r.hydro].re : NAN);
  fprintf(stderr, "  %ld applications of exp(tau A), %ld right-hand sides, centred-difference check %.2e, %.1f s\n",
          r.matvecs, r.rhs_evals, r.fd_check, r.wall);
  if (json) {
    json_object *o = json_object_new_object();
    json_object_object_add(o, "alpha", ks_cli_json_num(c.m.alpha));
    json_object_object_add(o, "dim", json_object_new_int(c.m.dim));
    json_object_object_add(o, "grid", json_object_new_int(grid));
    json_object_object_add(o, "L", ks_cli_json_num(L));
    json_object_object_add(o, "symmetry", json_object_new_string(ks_symmetry_name(c.sp.symmetry)));
    json_object_object_add(o, "tau", ks_cli_json_num(c.sp.tau));
    json_object_object_add(o, "T_st", ks_cli_json_num(Tst));
    json_object_object_add(o, "hydrodynamic_eigenvalue",
                           ks_cli_json_num(r.hydro >= 0 ? r.modes[r.hydro].re : NAN));
    json_object_object_add(o, "hydrodynamic_rate",
                           ks_cli_json_num(r.hydro >= 0 ? -r.modes[r.hydro].re : NAN));
    json_object_object_add(o, "first_kinetic_eigenvalue",
                           ks_cli_json_num(r.first_kinetic >= 0 ? r.modes[r.first_kinetic].re : NAN));
    if (have) {
      json_object_object_add(o, "lambda_3_22", ks_cli_json_num(sst.lambda));
      json_object_object_add(o, "lambda_3_24", ks_cli_json_num(sst.lambda_gauss));
    }
    json_object_object_add(o, "conserved_expected", json_object_new_int(r.nconserved));
    json_object_object_add(o, "zeta_st", ks_cli_json_num(r.zeta_st));
    json_object_object_add(o, "eigenvalues", modes_json(&r));
    json_object_object_add(o, "matvecs", json_object_new_int64(r.matvecs));
    json_object_object_add(o, "rhs_evals", json_object_new_int64(r.rhs_evals));
    json_object_object_add(o, "fd_check", ks_cli_json_num(r.fd_check));
    json_object_object_add(o, "wall_s", ks_cli_json_num(r.wall));
    ks_cli_print_json(o);
  }
  ks_spectrum_result_free(&r);
  return wr ? KS_EXIT_FAIL : KS_EXIT_OK;
}
