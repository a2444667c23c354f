/* solve.c — `kinsolve solve` as a library call: the spectral solution of
 * the scaled kinetic equation (3.5) from one or more initial temperatures,
 * run side by side (threads split between runs and collision operators),
 * each run's rows written by the run driver's observer (run_<i>.tsv,
 * snapshots), the Sonine T(t) of (2.11)/(3.14) at the same times
 * (sonine_<i>.tsv) and temperature.png.  Rows come back to the caller. */
#include "app_log.h"
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_resources.h"
#include "kinsolve/ks_scene.h"
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"

#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void app_say(ks_scene_log_fn log, void *user, const char *fmt, ...) {
  if (!log) return;
  char line[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  log(line, user);
}

void ks_solve_config_default(ks_solve_config *c) {
  memset(c, 0, sizeof *c);
  c->model = ks_model_default();
  c->grid.dim = 2;
  c->grid.n = 64;
  c->grid.L = ks_solver_default_L(2, 64);
  ks_solver_options_default(&c->grid, &c->so);
  c->init.kind = KS_INIT_GAUSS;
  c->ds = 2.0;
  c->plot = 1;
  c->out = "out";
}

/* The run options of a solve configuration (lambda_ref: the Sonine lambda,
 * 0 = no fit); shared with solve_mpi.c. */
void app_run_options(const ks_solve_config *c, ks_solver_run_options *ro, double lambda_ref) {
  ks_solver_run_options_default(ro);
  ro->times = c->times;
  ro->ntimes = c->ntimes;
  ro->ds = c->ds;
  ro->snaps = c->snaps;
  ro->nsnaps = c->nsnaps;
  ro->strict = c->strict;
  ro->lambda_ref = lambda_ref;
}

int ks_solve_config_check(const ks_solve_config *c, char *msg, size_t msglen) {
  char m[KS_MSG_MAX];
  if (!c) return KS_EINVAL;
  int rc = ks_solver_options_check(&c->grid, &c->model, &c->so, m, sizeof m);
  if (!rc && c->nT0 < 1) snprintf(m, sizeof m, "nT0 = %d: at least one initial temperature", c->nT0), rc = KS_EINVAL;
  for (int i = 0; !rc && i < c->nT0; i++)
    if (!(c->T0[i] >= 1e-6 && c->T0[i] <= 1e8))
      snprintf(m, sizeof m, "T0 = %g: must be 1e-06 <= T0 <= 1e+08", c->T0[i]), rc = KS_EINVAL;
  if (!rc && c->so.hcs && !(c->model.alpha < 1))
    snprintf(m, sizeof m, "hcs = 1 with alpha = %g: the cooling state needs alpha < 1", c->model.alpha), rc = KS_EINVAL;
  if (!rc) {
    ks_solver_run_options ro;
    app_run_options(c, &ro, 0);
    rc = ks_solver_run_options_check(&ro, m, sizeof m);
  }
  if (!rc && c->threads < 0) snprintf(m, sizeof m, "threads = %d: must be >= 0", c->threads), rc = KS_EINVAL;
  if (!rc && !(c->out && c->out[0])) snprintf(m, sizeof m, "out: empty folder name"), rc = KS_EINVAL;
  if (rc && msg && msglen) snprintf(msg, msglen, "%s", m);
  return rc;
}

/* Sonine T(t) at the run's rows into sonine_<i>.tsv. */
/* The header of run_<i>.tsv: everything that decides the run.  ranks > 0:
 * the distributed solver on that many ranks (solve_mpi.c). */
void app_run_header(char *buf, size_t n, const ks_solve_config *c, const ks_solve_run *r,
                    const ks_collision_options *uo, int ranks) {
  char where[160] = "";
  if (ranks > 0)
    snprintf(where, sizeof where, " ranks=%d (distributed solver: CVODE on N_Vector_Parallel, FFTW-MPI slabs);",
             ranks);
  snprintf(buf, n,
           "kinsolve solve: dim=%d alpha=%.17g ge=%.17g grid=%d L=%.17g T0=%.17g hcs=%d "
           "method=%s max_order=%d rtol=%g atol=%g filter=%d absorb=%g absorb_r=%g absorb_heat=%g "
           "dirs=%d dir_set=%s rank=%d lr_tol=%g R=%.6g R_perp=%.6g symmetry=%s (group order %d, "
           "%d directions evaluated);%s seed none (deterministic); kinsolve %s; "
           "command: %s\n"
           "units: m = Delta = 1, t in l/Delta, s of (3.19); zeta_star = -dlnT/ds / g_e; "
           "min_phi = min/max; mass_err = int phi - 1; tail_mass = int |phi| where "
           "max_i |c_i| > %g L",
           c->model.dim, c->model.alpha, c->model.ge, c->grid.n, c->grid.L, r->T0, c->so.hcs,
           c->so.method == KS_SOLVER_BDF ? "bdf" : "adams", c->so.max_order, c->so.rtol, c->so.atol,
           c->so.filter_order, c->so.absorb, c->so.absorb_r, c->so.absorb_heat, uo->n_dirs,
           ks_dir_set_name(uo->dir_set), uo->n_rank, uo->lr_tol, uo->R, uo->R_perp, ks_symmetry_name(r->group),
           r->group_order, r->fund_dirs, where, ks_version(), c->command ? c->command : "(library call)",
           KS_SOLVER_TAIL_LAYER);
}

int app_sonine_curve(const ks_solve_config *c, int irun, const ks_solve_run *r, const ks_sonine *son) {
  const int n = r->rr.nrows;
  if (n < 2) return KS_EINVAL;
  double *buf = malloc(sizeof(double) * 4 * (size_t)n);
  if (!buf) return KS_ENOMEM;
  double *t = buf, *Th = buf + n, *Tz = buf + 2 * n, *ah = buf + 3 * n;
  for (int i = 0; i < n; i++) t[i] = r->rr.rows[i].t;
  int rc = ks_sonine_temperature(son, r->T0, KS_SONINE_A2_HYDRO, 0.0, t, n, Th, NULL, ah);
  if (!rc) rc = ks_sonine_temperature(son, r->T0, KS_SONINE_A2_ZERO, 0.0, t, n, Tz, NULL, NULL);
  if (!rc) {
    char name[64], path[1300], meta[2048];
    snprintf(name, sizeof name, "sonine_%d.tsv", irun);
    rc = ks_path_join(path, sizeof path, c->out, name);
    snprintf(meta, sizeof meta,
             "Sonine theory (ks_sonine_temperature): T(t) with abar2(Delta*) (Fig. 2) and with a2 = 0 "
             "(Fig. 3)\nkinsolve %s; dim=%d alpha=%.17g ge=%.17g T0=%.17g%s%s",
             ks_version(), c->model.dim, c->model.alpha, c->model.ge, r->T0, c->command ? "\ncommand: " : "",
             c->command ? c->command : "");
    const char *names[] = {"t", "T_sonine", "T_gauss", "a2bar_sonine"};
    ks_tsv *ts = NULL;
    if (!rc) rc = ks_tsv_open(&ts, path, 4, names, meta);
    for (int i = 0; i < n && !rc; i++) {
      double v[4] = {t[i], Th[i], Tz[i], isfinite(ah[i]) ? ah[i] : 0.0};
      rc = ks_tsv_row(ts, v);
    }
    if (!rc) rc = ks_tsv_finish(ts, NULL);
    ks_tsv_free(&ts);
  }
  free(buf);
  return rc;
}

int app_solve_plot(const ks_solve_config *c, const ks_solve_result *res) {
  char script[16384], png[1300];
  int len = 0;
  len += snprintf(script + len, sizeof script - len,
                  "set multiplot layout 2,1\nset grid\nset key outside right\n"
                  "set xlabel 't  [l/Delta]'\nset ylabel 'T  [m Delta^2]'\nset logscale y\n"
                  "set title 'kinsolve: d=%d, alpha=%g, N=%d (points: spectral solver, "
                  "lines: Sonine)'\nplot ",
                  c->model.dim, c->model.alpha, c->grid.n);
  /* file(2i) = run_i.tsv, file(2i+1) = sonine_i.tsv */
  char(*paths)[1300] = calloc((size_t)2 * c->nT0, sizeof *paths);
  const char **files = calloc((size_t)2 * c->nT0, sizeof *files);
  if (!paths || !files) {
    free(paths);
    free(files);
    return KS_ENOMEM;
  }
  int nf = 0;
  for (int i = 0; i < c->nT0; i++) {
    snprintf(paths[2 * i], sizeof paths[0], "%s/run_%d.tsv", c->out, i);
    snprintf(paths[2 * i + 1], sizeof paths[0], "%s/sonine_%d.tsv", c->out, i);
    files[2 * i] = paths[2 * i];
    files[2 * i + 1] = res->run[i].have_sonine ? paths[2 * i + 1] : paths[2 * i];
    nf += 2;
  }
  for (int pass = 0; pass < 2; pass++) {
    if (pass)
      len += snprintf(script + len, sizeof script - len,
                      "\nunset logscale y\nset ylabel 'a_2'\nset title ''\nplot ");
    for (int i = 0; i < c->nT0; i++) {
      len += snprintf(script + len, sizeof script - len, "%sfile%d u 1:%d w lp pt 7 ps 0.4 lc %d t 'T0=%g'",
                      i ? ", " : "", 2 * i, pass ? 5 : 3, i + 1, res->run[i].T0);
      if (res->run[i].have_sonine)
        len += snprintf(script + len, sizeof script - len, ", file%d u 1:%d w l lw 2 dt 2 lc %d t '%s'",
                        2 * i + 1, pass ? 4 : 2, i + 1, pass ? "abar2 Sonine" : "Sonine");
    }
  }
  snprintf(script + len, sizeof script - len, "\nunset multiplot\n");
  ks_path_join(png, sizeof png, c->out, "temperature.png");
  int rc = len < (int)sizeof script ? ks_plot_png(png, 1000, 900, script, nf, files) : KS_EINVAL;
  free(paths);
  free(files);
  return rc;
}

void ks_solve_result_free(ks_solve_result *r) {
  if (!r) return;
  for (int i = 0; i < r->n && r->run; i++) ks_solver_run_result_free(&r->run[i].rr);
  free(r->run);
  r->run = NULL;
  r->n = 0;
}

int ks_solve(const ks_solve_config *c, ks_solve_result *res, ks_scene_log_fn log, void *user, char *msg,
             size_t msglen) {
  if (!c || !res) return KS_EINVAL;
  memset(res, 0, sizeof *res);
  int rc = ks_solve_config_check(c, msg, msglen);
  if (rc) return rc;
  rc = ks_mkdir_p(c->out);
  if (rc) {
    if (msg) snprintf(msg, msglen, "out = %s: cannot create the folder", c->out);
    return rc;
  }
  const int n = c->nT0;
  const int threads = c->threads > 0 ? c->threads : omp_get_num_procs();
  int outer, inner;
  ks_solver_thread_split(threads, n, &outer, &inner);
  res->threads = threads;
  res->n = n;
  res->run = calloc((size_t)n, sizeof *res->run);
  ks_solver **sv = calloc((size_t)n, sizeof *sv);
  ks_solver_run_options *ro = calloc((size_t)n, sizeof *ro);
  ks_run_writer **wr = calloc((size_t)n, sizeof *wr);
  ks_progress *pg = calloc((size_t)n, sizeof *pg);
  ks_observers *ob = calloc((size_t)n, sizeof *ob);
  if (!res->run || !sv || !ro || !wr || !pg || !ob) {
    free(sv), free(ro), free(wr), free(pg), free(ob);
    ks_solve_result_free(res);
    return KS_ENOMEM;
  }
  ks_sonine *son = NULL;
  if (!c->so.hcs && c->model.kernel == KS_KERNEL_HARD && ks_sonine_create(&c->model, &son) == KS_OK &&
      ks_sonine_steady_state(son, &res->sst) == KS_OK)
    res->have_sst = 1;
  if (c->so.hcs && c->model.kernel == KS_KERNEL_HARD && ks_sonine_create(&c->model, &son) == KS_OK) {
    ks_sonine_steady hs;
    if (ks_sonine_steady_state(son, &hs) == KS_OK) {
      res->a2_hcs = hs.a2_hcs;
      res->have_hcs = 1;
    }
  }
  /* solvers created and initialised from this (one) thread, as FFTW plans must be */
  for (int i = 0; i < n; i++) {
    ks_solve_run *r = &res->run[i];
    r->T0 = c->T0[i];
    ks_solver_options so = c->so;
    so.threads = inner;
    r->status = ks_solver_create(&c->grid, &c->model, &so, &sv[i]);
    if (r->status) {
      snprintf(r->error, sizeof r->error, "solver set-up failed (%s)", ks_strerror(r->status));
      continue;
    }
    char m[KS_MSG_MAX];
    r->status = ks_solver_init_from(sv[i], &c->init, r->T0, m, sizeof m);
    if (r->status) {
      snprintf(r->error, sizeof r->error, "initial state: %.480s", m);
      ks_solver_free(&sv[i]);
      continue;
    }
    r->group = KS_SYM_NONE;
    r->group_order = 1;
    const ks_collision *op = ks_solver_collision(sv[i]);
    ks_collision_options uo;
    memset(&uo, 0, sizeof uo);
    if (op) {
      ks_collision_symmetry(op, &r->group, &r->group_order, &r->fund_dirs);
      ks_collision_get_options(op, &uo);
    }
    char header[2048];
    app_run_header(header, sizeof header, c, r, &uo, 0);
    r->status = ks_run_writer_open(&wr[i], c->out, i, header);
    if (r->status) {
      snprintf(r->error, sizeof r->error, "out = %s: cannot write run_%d.tsv", c->out, i);
      ks_solver_free(&sv[i]);
      continue;
    }
    snprintf(r->tsv, sizeof r->tsv, "%s", ks_run_writer_path(wr[i]));
    char label[64];
    snprintf(label, sizeof label, "run %d (T0 = %g)", i, r->T0);
    ks_progress_init(&pg[i], label, !c->quiet);
    ob[i].fn[0] = ks_run_writer_observe;
    ob[i].user[0] = wr[i];
    ob[i].fn[1] = ks_progress_observe;
    ob[i].user[1] = &pg[i];
    ob[i].fn[2] = ks_stop_observe; /* after the writer: the row is kept, then the run stops */
    ob[i].user[2] = NULL;
    ob[i].n = 3;
    app_run_options(c, &ro[i], res->have_sst ? res->sst.lambda : 0.0);
    ro[i].observer = ks_observers_call;
    ro[i].user = &ob[i];
    if (c->verbose)
      app_say(log, user, "run %d: T0 = %g on %d^%d, L = %g ...", i, r->T0, c->grid.n, c->grid.dim, c->grid.L);
  }
  /* rough time estimate before the runs: FFTs per collision evaluation x a
     timed FFT x ~1200 evaluations per run (the default scene's count to the
     steady state, measured at N = 32 and 64) / the operator's threads */
  for (int i = 0; i < n; i++) {
    const ks_collision *op0 = sv[i] ? ks_solver_collision(sv[i]) : NULL;
    if (!op0) continue;
    int ffts = 0;
    double sec = 0;
    if (ks_collision_time_fft((ks_collision *)op0, 3, &sec) == KS_OK &&
        ks_collision_fft_stats(op0, &ffts, NULL) == KS_OK) {
      const double est = ffts * sec * 1200.0 / inner * ((n + outer - 1) / outer);
      if (est > 300)
        app_say(log, user, "estimated run time %.3g %s (%d FFTs per collision evaluation x %.3g s per FFT, "
                "timed, x ~1200 evaluations per run, the default scene's count; a rough guide)",
                est < 7200 ? est / 60 : est / 3600, est < 7200 ? "min" : "h", ffts, sec);
    }
    break;
  }
  const double wall0 = ks_wall_seconds();
#pragma omp parallel for schedule(dynamic, 1) num_threads(outer)
  for (int i = 0; i < n; i++) {
    ks_solve_run *r = &res->run[i];
    if (!sv[i]) continue;
    r->status = ks_solver_run(sv[i], &ro[i], &r->rr);
    int frc = ks_run_writer_finish(wr[i], sv[i], &r->rr, ro[i].tail_warn, 1);
    if (r->status == KS_ESTOPPED) ks_stop_reason(r->error, sizeof r->error, &r->rr.fin);
    else if (r->status == KS_EIO && ks_run_writer_failure(wr[i])) /* a requested snapshot */
      snprintf(r->error, sizeof r->error, "%s", ks_run_writer_failure(wr[i]));
    else if (r->status == KS_EIO) /* a row could not be written (e.g. disk full) */
      snprintf(r->error, sizeof r->error, "cannot write %.400s: %s", r->tsv, ks_io_error());
    else if (r->status) snprintf(r->error, sizeof r->error, "%s", ks_solver_error(sv[i]));
    else if (frc) {
      r->status = frc;
      snprintf(r->error, sizeof r->error, "out: cannot publish %.400s (or its final snapshot): %s", r->tsv,
               ks_io_error());
    }
    ks_progress_done(&pg[i]);
    ks_solver_free(&sv[i]);
  }
  res->wall = ks_wall_seconds() - wall0;
  for (int i = 0; i < n; i++) {
    ks_run_writer_free(&wr[i]);
    ks_solve_run *r = &res->run[i];
    if (son && !c->so.hcs && !r->status) {
      int src = app_sonine_curve(c, i, r, son);
      r->have_sonine = src == KS_OK;
      if (src == KS_EIO) { /* a file that cannot be written is an error, not a gap */
        r->status = src;
        snprintf(r->error, sizeof r->error, "cannot write %.400s/sonine_%d.tsv: %s", c->out, i, ks_io_error());
      }
    }
  }
  if (c->plot) {
    int prc = app_solve_plot(c, res);
    if (prc) app_say(log, user, "warning: temperature.png not drawn (%s)", ks_strerror(prc));
  }
  ks_sonine_free(&son);
  free(sv), free(ro), free(wr), free(pg), free(ob);
  for (int i = 0; i < n; i++)
    if (res->run[i].status) return res->run[i].status;
  return KS_OK;
}
