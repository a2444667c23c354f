/* cmd_sonine.c — `kinsolve sonine`: the paper's first Sonine theory for one
 * model: steady state, gamma and lambda, the hydrodynamic curve, Fig. 1
 * trajectories and the T(t) curves of Figs. 2-3. */
#include "cli.h"

#include "kinsolve/ks_io.h"
#include "kinsolve/ks_sonine.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_T0 16
#define CURVE_N 400
#define TRAJ_N 200

static const char help[] =
    "Usage: kinsolve sonine [OPTIONS]\n\n"
    "First Sonine approximation of the paper (Sec. III, Appendix): steady state\n"
    "(zeta* = 0 with B0 + B1 a2 = 0), gamma and lambda (3.21)-(3.24), the\n"
    "hydrodynamic curve abar2(Delta*) of (3.17), trajectories (Fig. 1) and T(t)\n"
    "from (2.11) with abar2, with a2 = 0 and with a2(t) from (3.17) (Figs. 2-3).\n\n"
    "%s"
    "Other options:\n"
    "  --T0 LIST     initial temperatures in m Delta^2, 0 < T0 <= 1e8 (default 200,10)\n"
    "  --tmax T      end time in l/Delta, 0 < T <= 1e6 (default 4)\n"
    "  --nout K      output times for T(t), 2 <= K <= 100000 (default 201)\n"
    "  --out DIR     write TSV files and PNG figures into DIR (default: none)\n"
    "  --json        print a JSON summary on stdout\n"
    "  --help        this text\n\n"
    "Files written with --out:\n"
    "  sonine_curve.tsv         Delta_star, a2bar: the hydrodynamic curve (both branches)\n"
    "  sonine_trajectories.tsv  traj, Delta_star, a2: solutions of (3.17) from several starts\n"
    "  sonine_T_<T0>.tsv        t, s, T_hydro, a2_hydro, T_a2zero, T_kinetic, a2_kinetic\n"
    "  sonine_fig1.png          trajectories converging on abar2 (paper Fig. 1)\n"
    "  sonine_temperature.png   T(t) with abar2 and with a2 = 0 (paper Figs. 2-3)\n";

typedef struct {
  ks_model model;
  double T0[MAX_T0];
  int nT0;
  double tmax;
  int nout;
  const char *out;
  int json;
} sonine_args;

static int parse(int argc, char **argv, sonine_args *a) {
  for (int i = 1; i < argc; i++) {
    const char *v;
    int r, rc = 0;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      printf(help, ks_cli_model_help);
      return -1;
    }
    if (ks_cli_model_option(argc, argv, &i, &a->model, &rc)) {
      if (rc) return rc;
    } else if ((r = ks_cli_match(argc, argv, &i, "--T0", &v)) != 0) {
      if (r < 0) return KS_EXIT_USAGE;
      if ((rc = ks_cli_double_list("--T0", v, 0.0, 1e8, KS_CLI_LO_OPEN, a->T0, MAX_T0, &a->nT0)))
        return rc;
    } else if ((r = ks_cli_match(argc, argv, &i, "--tmax", &v)) != 0) {
      if (r < 0 || (rc = ks_cli_double("--tmax", v, 0.0, 1e6, KS_CLI_LO_OPEN, &a->tmax)))
        return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--nout", &v)) != 0) {
      if (r < 0 || (rc = ks_cli_int("--nout", v, 2, 100000, &a->nout))) return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--out", &v)) != 0) {
      if (r < 0) return KS_EXIT_USAGE;
      if (!*v) {
        ks_cli_error("option --out: empty folder name");
        return KS_EXIT_USAGE;
      }
      a->out = v;
    } else if (ks_cli_flag(argv, i, "--json")) {
      a->json = 1;
    } else {
      return ks_cli_unknown("sonine", argv[i]);
    }
  }
  return KS_EXIT_OK;
}

#define num ks_cli_json_num

static int write_curve(const char *dir, const ks_sonine *s, const ks_sonine_steady *st,
                       double dmax) {
  char path[4096];
  double *D = malloc(sizeof(double) * 2 * CURVE_N), *A = malloc(sizeof(double) * 2 * CURVE_N);
  int n = 0, rc = (D && A) ? KS_OK : KS_ENOMEM;
  if (!rc) rc = ks_sonine_a2bar_curve(s, 1e-3 * dmax, dmax, CURVE_N, D, A, &n);
  ks_tsv *t = NULL;
  const char *cols[] = {"Delta_star", "a2bar"};
  char meta[256];
  snprintf(meta, sizeof meta,
           "hydrodynamic curve abar2(Delta*) of (3.17); singular point Delta*_g = %.12g\n"
           "kinsolve %s",
           st->delta_star_st_gauss, ks_version());
  if (!rc) rc = ks_path_join(path, sizeof path, dir, "sonine_curve.tsv");
  if (!rc) rc = ks_tsv_open(&t, path, 2, cols, meta);
  for (int i = 0; !rc && i < n; i++) {
    double row[2] = {D[i], A[i]};
    rc = ks_tsv_row(t, row);
  }
  if (!rc) rc = ks_tsv_finish(t, NULL);
  ks_tsv_free(&t);
  free(D);
  free(A);
  return rc;
}

/* Starting points for Fig. 1: both sides of the steady state, a2 spread. */
static int write_trajectories(const char *dir, const ks_sonine *s, const ks_sonine_steady *st,
                              double dmax) {
  const double dg = st->delta_star_st_gauss;
  double starts[][2] = {{0.15, -0.15}, {0.15, -0.05}, {0.15, 0.05}, {0.15, 0.15},
                        {0.5, 0.1},    {0.5, -0.1},   {1.0, -0.15}, {1.0, 0.0},
                        {1.0, 0.15},   {0.8, 0.2},    {0.8, -0.2}};
  const int ns = (int)(sizeof starts / sizeof starts[0]);
  char path[4096];
  const char *cols[] = {"traj", "Delta_star", "a2"};
  ks_tsv *t = NULL;
  int rc = ks_path_join(path, sizeof path, dir, "sonine_trajectories.tsv");
  if (!rc) rc = ks_tsv_open(&t, path, 3, cols, "solutions of (3.17), integrated in the direction of physical time");
  double D[TRAJ_N], A[TRAJ_N];
  for (int k = 0; !rc && k < ns; k++) {
    /* lower starts at a fraction of Delta*_g, upper ones between Delta*_g and dmax */
    double d0 = starts[k][0] < 0.6 ? starts[k][0] * dg : dg + (dmax - dg) * starts[k][0];
    int n = 0;
    if (d0 <= 0.0) continue;
    rc = ks_sonine_trajectory(s, d0, starts[k][1], TRAJ_N, D, A, &n);
    for (int i = 0; !rc && i < n; i++) {
      double row[3] = {k, D[i], A[i]};
      rc = ks_tsv_row(t, row);
    }
  }
  if (!rc) rc = ks_tsv_finish(t, NULL);
  ks_tsv_free(&t);
  return rc;
}

static int write_temperature(const char *dir, const ks_sonine *s, const sonine_args *a,
                             double T0, char *name, size_t namelen) {
  const int n = a->nout;
  double *buf = malloc(sizeof(double) * n * 8);
  if (!buf) return KS_ENOMEM;
  double *t = buf, *sh = buf + n, *Th = buf + 2 * n, *ah = buf + 3 * n, *Tz = buf + 4 * n,
         *Tk = buf + 5 * n, *ak = buf + 6 * n;
  for (int i = 0; i < n; i++) t[i] = a->tmax * i / (n - 1);
  int rc = ks_sonine_temperature(s, T0, KS_SONINE_A2_HYDRO, 0.0, t, n, Th, sh, ah);
  if (!rc) rc = ks_sonine_temperature(s, T0, KS_SONINE_A2_ZERO, 0.0, t, n, Tz, NULL, NULL);
  if (!rc) rc = ks_sonine_temperature(s, T0, KS_SONINE_A2_KINETIC, 0.0, t, n, Tk, NULL, ak);
  char path[4096];
  snprintf(name, namelen, "sonine_T_%g.tsv", T0);
  const char *cols[] = {"t", "s", "T_hydro", "a2_hydro", "T_a2zero", "T_kinetic", "a2_kinetic"};
  char meta[256];
  snprintf(meta, sizeof meta,
           "T(t) from (2.11) with (3.14); T0 = %.10g; hydro: a2 = abar2(Delta*); a2zero: a2 = 0;\n"
           "kinetic: a2(t) from (3.17) with a2(0) = 0 (Gaussian start)",
           T0);
  ks_tsv *f = NULL;
  if (!rc) rc = ks_path_join(path, sizeof path, dir, name);
  if (!rc) rc = ks_tsv_open(&f, path, 7, cols, meta);
  for (int i = 0; !rc && i < n; i++) {
    double row[7] = {t[i], sh[i], Th[i], ah[i], Tz[i], Tk[i], ak[i]};
    rc = ks_tsv_row(f, row);
  }
  if (!rc) rc = ks_tsv_finish(f, NULL);
  ks_tsv_free(&f);
  free(buf);
  return rc;
}

static int plot_fig1(const char *dir, const ks_model *m, const ks_sonine_steady *st,
                     double dmax) {
  char png[4096], curve[4096], traj[4096], script[16384];
  int rc = ks_path_join(png, sizeof png, dir, "sonine_fig1.png");
  if (!rc) rc = ks_path_join(curve, sizeof curve, dir, "sonine_curve.tsv");
  if (!rc) rc = ks_path_join(traj, sizeof traj, dir, "sonine_trajectories.tsv");
  if (rc) return rc;
  const char *files[] = {traj, curve};
  snprintf(script, sizeof script,
           "set title 'First Sonine approximation, d = %d, α = %g (cf. paper Fig. 1)'\n"
           "set xlabel 'Δ*'\nset ylabel 'a₂'\nset key bottom left box opaque\nset grid\n"
           "set xrange [0:%g]\n"
           "set arrow from %.12g, graph 0 to %.12g, graph 1 nohead dt 2 lc rgb 'gray40'\n"
           "set label 'Δ*_st' at %.12g, graph 0.95 offset 0.5,0\n"
           "plot file0 using 2:3 with points pt 7 ps 0.35 lc rgb 'red' title 'solutions of (3.17) from several starts', \\\n"
           "     file1 using 1:2 with lines lw 2.5 lc rgb 'black' title 'hydrodynamic curve ā₂(Δ*)', \\\n"
           "     '-' using 1:2 with points pt 6 ps 2.5 lw 2 lc rgb 'blue' title "
           "sprintf('steady state: Δ*_st = %%.4f, a₂,st = %%.4f', %.12g, %.12g)\n"
           "%.12g %.12g\ne\n",
           m->dim, m->alpha, dmax, st->delta_star_st, st->delta_star_st, st->delta_star_st, st->delta_star_st, st->a2_st, st->delta_star_st, st->a2_st);
  return ks_plot_png(png, 900, 640, script, 2, files);
}

static int plot_temperature(const char *dir, const sonine_args *a, char names[][64],
                            const ks_sonine_steady *st) {
  char png[4096], script[16384], fpath[MAX_T0][4096];
  const char *files[MAX_T0];
  int rc = ks_path_join(png, sizeof png, dir, "sonine_temperature.png");
  if (rc) return rc;
  int off = snprintf(script, sizeof script,
                     "set title 'Sonine theory T(t), d = %d, α = %g (cf. paper Figs. 2-3)'\n"
                     "set xlabel 't  [ℓ/Δ]'\nset ylabel 'T / mΔ²'\nset key top right box opaque\n"
                     "set grid\nset logscale y\n"
                     "plot %.12g with lines dt 3 lc rgb 'gray50' title 'T_st (Sonine)', ",
                     a->model.dim, a->model.alpha, st->T_st);
  for (int k = 0; k < a->nT0 && off < (int)sizeof script; k++) {
    if ((rc = ks_path_join(fpath[k], sizeof fpath[k], dir, names[k]))) return rc;
    files[k] = fpath[k];
    off += snprintf(script + off, sizeof script - off,
                    "%sfile%d using 1:3 with lines lw 2 lc rgb 'red' title %s, "
                    "file%d using 1:5 with lines lw 1.5 dt 2 lc rgb 'blue' title %s",
                    k ? ", " : "", k, k ? "''" : "'(2.11) with (3.14), a₂ = ā₂(Δ*)'", k,
                    k ? "''" : "'(2.11) with (3.14), a₂ = 0'");
  }
  if (off >= (int)sizeof script) return KS_EINVAL;
  return ks_plot_png(png, 900, 640, script, a->nT0, files);
}

int ks_cmd_sonine(int argc, char **argv) {
  sonine_args a = {ks_model_default(), {200.0, 10.0}, 2, 4.0, 201, NULL, 0};
  int rc = parse(argc, argv, &a);
  if (rc) return rc < 0 ? KS_EXIT_OK : rc;
  ks_sonine *s = NULL;
  if (ks_sonine_create(&a.model, &s) != KS_OK) {
    ks_cli_error("sonine: the theory could not be set up for alpha = %g, d = %d", a.model.alpha,
                 a.model.dim);
    return KS_EXIT_FAIL;
  }
  ks_sonine_steady st;
  ks_sonine_steady_state(s, &st);
  fprintf(stderr,
          "Sonine theory, d = %d, alpha = %g, g_e = %g\n"
          "  Delta*_st = %.10g   T_st = %.10g   a2_st = %.10g\n"
          "  Gaussian:   Delta*_st = %.10g   T_st = %.10g\n"
          "  gamma = %.10g (Gaussian %.10g)   lambda = %.10g (Gaussian %.10g)\n"
          "  a2 (HCS limit Delta* -> 0) = %.10g\n",
          a.model.dim, a.model.alpha, a.model.ge, st.delta_star_st, st.T_st, st.a2_st,
          st.delta_star_st_gauss, st.T_st_gauss, st.gamma, st.gamma_gauss, st.lambda,
          st.lambda_gauss, st.a2_hcs);
  int fail = 0;
  char names[MAX_T0][64];
  if (a.out) {
    if ((rc = ks_cli_make_outdir(a.out))) {
      ks_sonine_free(&s);
      return rc;
    }
    const double dg = st.delta_star_st_gauss > 0 ? st.delta_star_st_gauss : 0.05;
    const double dmax = 2.5 * dg;
    fail = write_curve(a.out, s, &st, dmax) || write_trajectories(a.out, s, &st, dmax);
    for (int k = 0; !fail && k < a.nT0; k++)
      fail = write_temperature(a.out, s, &a, a.T0[k], names[k], sizeof names[k]);
    if (!fail) {
      int p1 = plot_fig1(a.out, &a.model, &st, dmax), p2 = plot_temperature(a.out, &a, names, &st);
      if (p1 == KS_EUNSUPPORTED || p2 == KS_EUNSUPPORTED)
        fprintf(stderr, "kinsolve: warning: gnuplot not found, figures skipped\n");
      else if (p1 || p2) fail = 1;
    }
    if (fail) ks_cli_error("sonine: writing outputs into '%s' failed", a.out);
    else fprintf(stderr, "  wrote %s/sonine_*.tsv and PNG figures\n", a.out);
  }
  if (a.json) {
    json_object *o = json_object_new_object();
    json_object_object_add(o, "dim", json_object_new_int(a.model.dim));
    json_object_object_add(o, "alpha", num(a.model.alpha));
    json_object_object_add(o, "ge", num(a.model.ge));
    json_object_object_add(o, "Delta_star_st", num(st.delta_star_st));
    json_object_object_add(o, "T_st", num(st.T_st));
    json_object_object_add(o, "a2_st", num(st.a2_st));
    json_object_object_add(o, "Delta_star_st_gauss", num(st.delta_star_st_gauss));
    json_object_object_add(o, "T_st_gauss", num(st.T_st_gauss));
    json_object_object_add(o, "gamma", num(st.gamma));
    json_object_object_add(o, "gamma_gauss", num(st.gamma_gauss));
    json_object_object_add(o, "lambda", num(st.lambda));
    json_object_object_add(o, "lambda_gauss", num(st.lambda_gauss));
    json_object_object_add(o, "a2_hcs", num(st.a2_hcs));
    ks_cli_print_json(o);
  }
  ks_sonine_free(&s);
  return fail ? KS_EXIT_FAIL : KS_EXIT_OK;
}
