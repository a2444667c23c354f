/* cmd_dsmc.c — `kinsolve dsmc`: homogeneous DSMC ensembles of the Delta
 * model (paper Sec. IV); T(t), a2, a3, collisions and s with standard
 * errors, optional |c| histograms.  The numerics live in ks_dsmc.h. */
#include "cli.h"

#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_par.h"
#include "kinsolve/ks_resources.h"

#include <gsl/gsl_sf_gamma.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static const char help[] =
    "Usage: kinsolve dsmc [OPTIONS]\n\n"
    "Homogeneous direct simulation Monte Carlo of the Delta model (paper Sec. IV):\n"
    "N particles, exact continuous-time collision sampling (no time step), R\n"
    "independent trajectories in parallel, ensemble averages with standard errors.\n"
    "Units: m = Delta = 1, T in m Delta^2, t in l/Delta (l = 1/(n sigma^{d-1})).\n\n"
    "%s"
    "Other options:\n"
    "  --T0 T          initial temperature, 0 < T <= 1e12 (default 200)\n"
    "  --init S        gauss | square | bigauss:TX,TY[,TZ] | sonine:A2 (0 <= A2 <= 4/(d+2)) (default gauss)\n"
    "  --particles N   particles per trajectory, 2 <= N <= 1e7 (default 1000)\n"
    "  --runs R        trajectories, 2 <= R <= 1e9 (default 5000)\n"
    "  --tmax T        end time, 0 < T <= 1e9 (default 4)\n"
    "  --nout K        output intervals (K+1 times k*tmax/K), 1 <= K <= 100000 (default 40)\n"
    "  --seed S        random seed, 0 <= S <= 9223372036854775807 (default 1)\n"
    "  --threads T     OpenMP threads, 0 = OpenMP default, T >= 0 (default 0);\n"
    "                  results are bitwise identical for any T\n"
    "  --delta D       Delta in units of Delta: 1 = the model, 0 = switched off\n"
    "                  (validation), 0 <= D <= 1e6 (default 1)\n"
    "  --switch-t T --switch-alpha A   alpha becomes A at time T (Kovacs protocol)\n"
    "  --rescale       rescale each trajectory so that T(0) = T0 exactly (default:\n"
    "                  <T(0)> = T0 and the initial state keeps its exact shape)\n"
    "  --hist          also write |c| histograms at the output times\n"
    "  --hist-bins B   histogram bins, 1 <= B <= 100000 (default 60)\n"
    "  --hist-cmax C   histogram range 0 <= |c| <= C, 0 < C <= 1000 (default 6)\n"
    "  --out DIR       output folder (default out/dsmc)\n"
    "  --plot          also draw dsmc_T.png, dsmc_a2.png (and dsmc_hist.png) with gnuplot\n"
    "  --json          print a JSON summary on stdout\n"
    "  --quiet         no progress line on stderr\n"
    "  --help          this text\n\n"
    "Files written into DIR:\n"
    "  dsmc.tsv        t, T, T_se, Delta_star, a2, a2_se, a3, a3_se, coll_per_particle,\n"
    "                  coll_se, s, s_se  (a2, a3: pooled ratio estimators, delta-method\n"
    "                  errors; s = int sqrt(2T) dt of (3.19); se = standard errors)\n"
    "  dsmc_hist.tsv   (with --hist) t, c_lo, c_hi, pdf, pdf_se, pdf_gauss: density of\n"
    "                  |c| = |v - V|/sqrt(2 T_r), bin averages; pdf_gauss is the Maxwellian\n"
    "  dsmc_T.png, dsmc_a2.png, dsmc_hist.png   (with --plot) T(t), a2(Delta*), |c| tails\n";

typedef struct {
  ks_dsmc_options o;
  const char *init;
  const char *out;
  int json, quiet, hist, plot;
} dsmc_args;

static int parse(int argc, char **argv, dsmc_args *a) {
  for (int i = 1; i < argc; i++) {
    const char *v;
    int r, rc = 0;
    long lv;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      printf(help, ks_cli_model_help);
      return -1;
    }
    if (ks_cli_model_option(argc, argv, &i, &a->o.model, &rc)) {
      /* rc checked below */
    } else if ((r = ks_cli_match(argc, argv, &i, "--T0", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_num("--T0", v, &a->o.T0);
    } else if ((r = ks_cli_match(argc, argv, &i, "--init", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else a->init = v;
    } else if ((r = ks_cli_match(argc, argv, &i, "--particles", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_integer("--particles", v, &a->o.particles);
    } else if ((r = ks_cli_match(argc, argv, &i, "--runs", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_integer("--runs", v, &a->o.runs);
    } else if ((r = ks_cli_match(argc, argv, &i, "--tmax", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_num("--tmax", v, &a->o.tmax);
    } else if ((r = ks_cli_match(argc, argv, &i, "--nout", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int_value("--nout", v, &a->o.nout);
    } else if ((r = ks_cli_match(argc, argv, &i, "--seed", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_long("--seed", v, 0, 9223372036854775807L, &lv);
      if (!rc) a->o.seed = (uint64_t)lv;
    } else if ((r = ks_cli_match(argc, argv, &i, "--threads", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int_value("--threads", v, &a->o.threads);
    } else if ((r = ks_cli_match(argc, argv, &i, "--delta", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_num("--delta", v, &a->o.delta);
    } else if ((r = ks_cli_match(argc, argv, &i, "--hist-bins", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--hist-bins", v, 1, 100000, &a->o.hist_bins);
    } else if ((r = ks_cli_match(argc, argv, &i, "--hist-cmax", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE
                 : ks_cli_num("--hist-cmax", v, &a->o.hist_cmax);
    } else if ((r = ks_cli_match(argc, argv, &i, "--out", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else if (!*v) {
        ks_cli_error("option --out: empty folder name");
        rc = KS_EXIT_USAGE;
      } else a->out = v;
    } else if ((r = ks_cli_match(argc, argv, &i, "--switch-t", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_num("--switch-t", v, &a->o.t_switch);
    } else if ((r = ks_cli_match(argc, argv, &i, "--switch-alpha", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_num("--switch-alpha", v, &a->o.alpha_switch);
    } else if (ks_cli_flag(argv, i, "--rescale")) {
      a->o.rescale_T0 = 1;
    } else if (ks_cli_flag(argv, i, "--hist")) {
      a->hist = 1;
    } else if (ks_cli_flag(argv, i, "--json")) {
      a->json = 1;
    } else if (ks_cli_flag(argv, i, "--plot")) {
      a->plot = 1;
    } else if (ks_cli_flag(argv, i, "--quiet")) {
      a->quiet = 1;
    } else {
      return ks_cli_unknown("dsmc", argv[i]);
    }
    if (rc) return rc;
  }
  char msg[KS_MSG_MAX];
  if (ks_init_parse(a->init, a->o.model.dim, &a->o.init, msg, sizeof msg) != KS_OK) {
    ks_cli_error("option --init: '%s': %s", a->init, msg);
    return KS_EXIT_USAGE;
  }
  if (a->o.init.kind == KS_INIT_FILE) {
    ks_cli_error("option --init: '%s': DSMC supports gauss, square, bigauss:TX,TY[,TZ], sonine:A2", a->init);
    return KS_EXIT_USAGE;
  }
  if (!a->hist) a->o.hist_bins = 0;
  if (ks_dsmc_options_check(&a->o, msg, sizeof msg)) return ks_cli_lib_error(msg);
  return KS_EXIT_OK;
}

typedef struct {
  double start;
  ks_progress pg;
} progress_state;

/* The shared progress line (terminal only, after 2 s; --quiet silences it). */
static void progress(long done, long total, void *user) {
  progress_state *p = user;
  char what[96];
  snprintf(what, sizeof what, "%ld/%ld trajectories (%.1f%%)", done, total, 100.0 * done / total);
  ks_progress_update(&p->pg, ks_wall_seconds() - p->start, total > 0 ? (double)done / total : NAN, what);
}

static json_object *num(double x) { return ks_cli_json_num(x); }

static int write_main(const char *path, const char *meta, const ks_dsmc_results *r) {
  static const char *const cols[] = {"t",  "T",  "T_se",  "Delta_star", "a2", "a2_se",
                                     "a3", "a3_se", "coll_per_particle", "coll_se", "s", "s_se"};
  ks_tsv *f = NULL;
  int rc = ks_tsv_open(&f, path, 12, cols, meta);
  for (int k = 0; !rc && k < r->nt; k++) {
    const double row[12] = {r->t[k],  r->T[k],     r->T_se[k],  r->delta_star[k],
                            r->a2[k], r->a2_se[k], r->a3[k],    r->a3_se[k],
                            r->coll[k], r->coll_se[k], r->s[k], r->s_se[k]};
    rc = ks_tsv_row(f, row);
  }
  if (!rc) rc = ks_tsv_finish(f, ks_cli_incomplete()); /* NULL unless interrupted */
  ks_tsv_free(&f);
  return rc;
}

static int write_hist(const char *path, const char *meta, int dim, const ks_dsmc_results *r) {
  static const char *const cols[] = {"t", "c_lo", "c_hi", "pdf", "pdf_se", "pdf_gauss"};
  ks_tsv *f = NULL;
  int rc = ks_tsv_open(&f, path, 6, cols, meta);
  const int nb = r->hist_bins;
  const double w = r->hist_cmax / nb;
  for (int k = 0; !rc && k < r->nt; k++)
    for (int b = 0; !rc && b < nb; b++) {
      const double lo = b * w, hi = (b + 1) * w;
      /* Maxwellian: P(|c| < x) = P(d/2, x^2) (regularised incomplete gamma) */
      const double pg = (gsl_sf_gamma_inc_P(0.5 * dim, hi * hi) -
                         gsl_sf_gamma_inc_P(0.5 * dim, lo * lo)) / w;
      const double row[6] = {r->t[k], lo, hi, r->hist[(size_t)k * nb + b],
                             r->hist_se[(size_t)k * nb + b], pg};
      rc = ks_tsv_row(f, row);
    }
  if (!rc) rc = ks_tsv_finish(f, ks_cli_incomplete()); /* NULL unless interrupted */
  ks_tsv_free(&f);
  return rc;
}

/* Figures (gnuplot): T(t), a2(Delta*) (cf. paper Figs. 2 and 4), |c| tails. */
static int plot_all(const char *dir, const char *tsv, const char *hist_tsv,
                    const ks_dsmc_options *o, const ks_dsmc_results *r) {
  char png[4096], script[8192];
  const char *files[] = {tsv, hist_tsv};
  int rc = ks_path_join(png, sizeof png, dir, "dsmc_T.png");
  if (rc) return rc;
  snprintf(script, sizeof script,
           "set title 'DSMC T(t), d = %d, α = %g, N = %ld, R = %ld'\n"
           "set xlabel 't  [ℓ/Δ]'\nset ylabel 'T / mΔ²'\nset logscale y\nset grid\n"
           "set key top right box opaque\n"
           "plot file0 using 1:2:(3*$3) with yerrorbars pt 7 ps 0.6 lc rgb 'black' "
           "title 'DSMC (bars: 3 se)'\n",
           o->model.dim, o->model.alpha, o->particles, o->runs);
  rc = ks_plot_png(png, 900, 640, script, 1, files);
  if (rc) return rc;
  if ((rc = ks_path_join(png, sizeof png, dir, "dsmc_a2.png"))) return rc;
  snprintf(script, sizeof script,
           "set title 'DSMC a₂ versus Δ*, d = %d, α = %g (cf. paper Fig. 4)'\n"
           "set xlabel 'Δ* = 1/√(2T)'\nset ylabel 'a₂ (pooled)'\nset grid\n"
           "set key bottom left box opaque\n"
           "plot file0 using 4:5:(3*$6) with yerrorbars pt 7 ps 0.6 lc rgb 'blue' "
           "title 'DSMC (bars: 3 se)'\n",
           o->model.dim, o->model.alpha);
  rc = ks_plot_png(png, 900, 640, script, 1, files);
  if (rc || !hist_tsv) return rc;
  if ((rc = ks_path_join(png, sizeof png, dir, "dsmc_hist.png"))) return rc;
  const double t0 = r->t[0], t1 = r->t[r->nt / 2], t2 = r->t[r->nt - 1];
  snprintf(script, sizeof script,
           "set title 'DSMC density of |c|, d = %d, α = %g'\n"
           "set xlabel '|c| = |v - V| / √(2T)'\nset ylabel 'pdf'\nset logscale y\nset grid\n"
           "set key top right box opaque\nset yrange [%g:2]\n"
           "f(t, x) = (abs($1 - t) < 1e-12 && x > 0) ? x : 1/0\n"
           "plot file1 using (($2+$3)/2):(f(%.17g, $4)) with points pt 7 ps 0.6 title 't = %g', \\\n"
           "     '' using (($2+$3)/2):(f(%.17g, $4)) with points pt 5 ps 0.6 title 't = %g', \\\n"
           "     '' using (($2+$3)/2):(f(%.17g, $4)) with points pt 9 ps 0.7 title 't = %g', \\\n"
           "     '' using (($2+$3)/2):(f(%.17g, $6)) with lines lw 2 lc rgb 'black' title 'Maxwellian'\n",
           o->model.dim, o->model.alpha,
           0.3 * r->hist_bins / (r->hist_cmax * (double)r->particles * (double)r->runs),
           t0, t0, t1, t1, t2, t2, t0);
  return ks_plot_png(png, 900, 640, script, 2, files);
}

int ks_cmd_dsmc(int argc, char **argv) {
  dsmc_args a;
  memset(&a, 0, sizeof a);
  a.o = ks_dsmc_options_default();
  a.o.hist_bins = 60;
  a.init = "gauss";
  a.out = "out/dsmc";
  int rc = parse(argc, argv, &a);
  if (rc < 0) return KS_EXIT_OK;
  if (rc) return rc;

  char path_main[4096], path_hist[4096];
  if (ks_path_join(path_main, sizeof path_main, a.out, "dsmc.tsv") != KS_OK ||
      ks_path_join(path_hist, sizeof path_hist, a.out, "dsmc_hist.tsv") != KS_OK) {
    ks_cli_error("option --out: folder name too long");
    return KS_EXIT_USAGE;
  }
  if ((rc = ks_cli_dsmc_guard("dsmc", &a.o))) return rc; /* memory and time, before anything */
  char msg[256];
  ks_dsmc *h = NULL;
  int st = ks_dsmc_create(&a.o, &h, msg, sizeof msg);
  if (!st) st = ks_par_dsmc_attach(h); /* MPI: the ranks share the runs */
  st = ks_par_agree(st, msg, sizeof msg, NULL);
  if (st == KS_EINVAL) {
    ks_cli_error("dsmc: %s", msg);
    return KS_EXIT_USAGE;
  }
  if (st) {
    ks_cli_error("dsmc: %s", ks_strerror(st));
    return KS_EXIT_FAIL;
  }
  /* All input is valid: create the output folder. */
  rc = ks_cli_make_outdir(a.out); /* rank 0 only (ks_io_set_writer) */
  if ((rc = ks_par_agree(rc, NULL, 0, NULL))) {
    ks_dsmc_free(&h);
    return rc;
  }

  progress_state ps;
  ps.start = ks_wall_seconds();
  ks_progress_init(&ps.pg, "dsmc", !a.quiet && ks_par_rank() == 0);
  const ks_dsmc_results *r = NULL;
  const clock_t cpu0 = clock(); /* process CPU time, all threads */
  ks_cli_signals_install();
  ks_dsmc_set_check(h, ks_stop_check, NULL);
  st = ks_dsmc_run(h, &r, progress, &ps);
  ks_progress_done(&ps.pg);
  if (st == KS_ESTOPPED && r) st = ks_cli_dsmc_incomplete(r->runs, a.o.runs); /* keep the runs done */
  double cpu_s = (double)(clock() - cpu0) / CLOCKS_PER_SEC;
  st = ks_par_agree(st, NULL, 0, NULL);
  cpu_s = ks_par_sum(cpu_s); /* all ranks */
  if (st) {
    ks_cli_error("dsmc: run failed: %s", ks_dsmc_error(h));
    ks_dsmc_free(&h);
    return KS_EXIT_FAIL;
  }

  /* metadata: command line, seed, version, options */
  char cmd[2048] = "command: kinsolve";
  for (int i = 0; i < argc; i++) {
    strncat(cmd, " ", sizeof cmd - strlen(cmd) - 1);
    strncat(cmd, argv[i], sizeof cmd - strlen(cmd) - 1);
  }
  char meta[4096];
  snprintf(meta, sizeof meta,
           "%s\n"
           "kinsolve %s; DSMC of the Delta model (paper Sec. IV), exact continuous-time sampling\n"
           "seed %llu; dim %d; alpha %.17g; ge %.17g; delta %.17g; T0 %.17g; init %s; rescale %d\n"
           "alpha switch: t_switch %.17g; alpha_switch %.17g (t_switch 0: none)\n"
           "particles %ld; runs %ld; tmax %.17g; nout %d; threads %d (output independent of threads)\n"
           "units: m = Delta = 1, T in m Delta^2, t in l/Delta; Delta_star = 1/sqrt(2T); s = int sqrt(2T) dt\n"
           "collisions %.0f; candidates %.0f; restarts %.0f; wall %.3f s; MPI ranks %d",
           cmd, ks_version(), (unsigned long long)a.o.seed, a.o.model.dim, a.o.model.alpha,
           a.o.model.ge, a.o.delta, a.o.T0, a.init, a.o.rescale_T0, a.o.t_switch, a.o.alpha_switch,
           a.o.particles, a.o.runs,
           a.o.tmax, a.o.nout, r->threads, r->collisions, r->candidates, r->restarts,
           r->wall_seconds, ks_par_size());
  st = write_main(path_main, meta, r);
  const char *failed = st ? path_main : path_hist;
  if (!st && a.hist) st = write_hist(path_hist, meta, a.o.model.dim, r);
  char werr[4400] = "";
  if (st)
    snprintf(werr, sizeof werr, "dsmc: cannot write %s: %s", failed, st == KS_EIO ? ks_io_error() : ks_strerror(st));
  st = ks_par_agree(st, werr, sizeof werr, NULL); /* rank 0 wrote; every rank gets its message */
  if (st) {
    if (ks_par_rank() == 0) ks_cli_error("%s", werr);
    ks_dsmc_free(&h);
    return KS_EXIT_FAIL;
  }
  if (a.plot && ks_par_rank() == 0) {
    const int p = plot_all(a.out, path_main, a.hist ? path_hist : NULL, &a.o, r);
    if (p == KS_EUNSUPPORTED)
      fprintf(stderr, "kinsolve: warning: gnuplot not installed, figures not drawn\n");
    else if (p)
      fprintf(stderr, "kinsolve: warning: figures not drawn: %s\n", ks_strerror(p));
  }

  if (a.json && ks_par_rank() == 0) {
    json_object *o = json_object_new_object();
    const int e = r->nt - 1;
    json_object_object_add(o, "command", json_object_new_string("dsmc"));
    json_object_object_add(o, "version", json_object_new_string(ks_version()));
    json_object_object_add(o, "seed", json_object_new_int64((int64_t)a.o.seed));
    json_object_object_add(o, "dim", json_object_new_int(a.o.model.dim));
    json_object_object_add(o, "alpha", num(a.o.model.alpha));
    json_object_object_add(o, "ge", num(a.o.model.ge));
    json_object_object_add(o, "delta", num(a.o.delta));
    json_object_object_add(o, "T0", num(a.o.T0));
    if (a.o.t_switch > 0) {
      json_object_object_add(o, "t_switch", num(a.o.t_switch));
      json_object_object_add(o, "alpha_switch", num(a.o.alpha_switch));
    }
    json_object_object_add(o, "init", json_object_new_string(a.init));
    json_object_object_add(o, "particles", json_object_new_int64(a.o.particles));
    json_object_object_add(o, "runs", json_object_new_int64(a.o.runs));
    json_object_object_add(o, "tmax", num(a.o.tmax));
    json_object_object_add(o, "nout", json_object_new_int(a.o.nout));
    json_object_object_add(o, "threads", json_object_new_int(r->threads));
    json_object_object_add(o, "ranks", json_object_new_int(ks_par_size()));
    if (ks_par_enabled()) {
      json_object_object_add(o, "mpi_comm_seconds", num(ks_par_comm_seconds()));
      json_object_object_add(o, "mpi_wait_seconds", num(ks_par_wait_seconds()));
    }
    json_object_object_add(o, "collisions", num(r->collisions));
    json_object_object_add(o, "candidates", num(r->candidates));
    json_object_object_add(o, "restarts", num(r->restarts));
    json_object_object_add(o, "wall_seconds", num(r->wall_seconds));
    json_object_object_add(o, "collisions_per_second",
                           num(r->wall_seconds > 0 ? r->collisions / r->wall_seconds : 0.0));
    json_object_object_add(o, "cpu_seconds", num(cpu_s));
    json_object_object_add(o, "collisions_per_cpu_second",
                           num(cpu_s > 0 ? r->collisions / cpu_s : 0.0));
    json_object *fin = json_object_new_object();
    json_object_object_add(fin, "t", num(r->t[e]));
    json_object_object_add(fin, "T", num(r->T[e]));
    json_object_object_add(fin, "T_se", num(r->T_se[e]));
    json_object_object_add(fin, "Delta_star", num(r->delta_star[e]));
    json_object_object_add(fin, "a2", num(r->a2[e]));
    json_object_object_add(fin, "a2_se", num(r->a2_se[e]));
    json_object_object_add(fin, "a3", num(r->a3[e]));
    json_object_object_add(fin, "a3_se", num(r->a3_se[e]));
    json_object_object_add(fin, "coll_per_particle", num(r->coll[e]));
    json_object_object_add(fin, "s", num(r->s[e]));
    json_object_object_add(o, "final", fin);
    json_object_object_add(o, "tsv", json_object_new_string(path_main));
    if (a.hist) json_object_object_add(o, "hist_tsv", json_object_new_string(path_hist));
    ks_cli_print_json(o);
  }
  ks_dsmc_free(&h);
  return KS_EXIT_OK;
}
