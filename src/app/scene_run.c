/* scene_run.c — carries out a scene: the Sonine theory (Sec. III), the
 * spectral solver of (3.5) and DSMC (Sec. IV) on the same initial states,
 * each through its own module, then the side-by-side comparison, the figure
 * (paper Figs. 1-4) and the canonical scene file.  This is the only place
 * where the three answers meet. */
#include "kinsolve/ks_dsmc.h"
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_par.h"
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
#include <time.h>

#define TRAJ_POINTS 200
#define CURVE_POINTS 300

typedef struct {
  const ks_scene *sc;
  ks_scene_log_fn log;
  void *user;
  char *msg;
  size_t msglen;
  int nt;
  double *t; /* output times */
  int share_dsmc; /* MPI: every rank runs every state, the ranks share each DSMC ensemble */
  int quiet_log;  /* MPI: another rank logs */
} run_ctx;

static void logf_(run_ctx *c, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
static void logf_(run_ctx *c, const char *fmt, ...) {
  if (!c->log || c->quiet_log) return;
  char line[512];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(line, sizeof line, fmt, ap);
  va_end(ap);
  c->log(line, c->user);
}

static int fail(run_ctx *c, int rc, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
static int fail(run_ctx *c, int rc, const char *fmt, ...) {
  if (c->msg && c->msglen) {
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(c->msg, c->msglen, fmt, ap);
    va_end(ap);
  }
  return rc;
}

static int threads_of(const ks_scene *sc) { return sc->threads > 0 ? sc->threads : omp_get_num_procs(); }

static void make_label(const ks_scene_state *st, char *buf, size_t len) {
  snprintf(buf, len, "%s_T%g", st->init_spec, st->T0);
  for (char *p = buf; *p; p++)
    if (*p == ':' || *p == ',') *p = '-';
}

static int path_of(const ks_scene *sc, char *buf, size_t len, const char *module,
                   const char *label) {
  char name[256];
  if (label) snprintf(name, sizeof name, "%s_%s.tsv", module, label);
  else snprintf(name, sizeof name, "%s", module);
  return ks_path_join(buf, len, sc->out, name);
}

static void meta_text(const ks_scene *sc, const char *module, const ks_scene_state *st, char *buf,
                      size_t len) {
  snprintf(buf, len,
           "scene %s, module %s: d = %d, alpha = %.10g, g_e = %.10g, init %s, T0 = %.10g\n"
           "kinsolve %s; units m = Delta = 1, t in l/Delta%s%s",
           sc->name, module, sc->model.dim, sc->model.alpha, sc->model.ge, st->init_spec, st->T0,
           ks_version(), sc->command[0] ? "\ncommand: " : "", sc->command);
}

/* ---- Sonine ------------------------------------------------------------ */

static int run_sonine(run_ctx *c, const ks_sonine *so, const ks_scene_state *st, const char *label,
                      ks_scene_state_result *r) {
  const ks_scene *sc = c->sc;
  const int nt = c->nt;
  const int want_a2 = (sc->observables & KS_OBS_A2) != 0;
  double *buf = malloc(sizeof(double) * nt * 6);
  if (!buf) return KS_ENOMEM;
  double *Th = buf, *ah = buf + nt, *Tz = buf + 2 * nt, *Tk = buf + 3 * nt, *ak = buf + 4 * nt,
         *sh = buf + 5 * nt;
  const char *cols[10];
  int nc = 0, rc = KS_OK;
  const double t0 = ks_wall_seconds();
  cols[nc++] = "t";
  cols[nc++] = "s";
  if (sc->closures & KS_SONINE_HYDRO_BIT) {
    rc = ks_sonine_temperature(so, st->T0, KS_SONINE_A2_HYDRO, 0.0, c->t, nt, Th, sh, ah);
    cols[nc++] = "T_hydro";
    if (want_a2) cols[nc++] = "a2_hydro";
  }
  if (!rc && (sc->closures & KS_SONINE_A2ZERO_BIT)) {
    rc = ks_sonine_temperature(so, st->T0, KS_SONINE_A2_ZERO, 0.0, c->t, nt, Tz,
                               (sc->closures & KS_SONINE_HYDRO_BIT) ? NULL : sh, NULL);
    cols[nc++] = "T_a2zero";
  }
  if (!rc && (sc->closures & KS_SONINE_KINETIC_BIT)) {
    rc = ks_sonine_temperature(so, st->T0, KS_SONINE_A2_KINETIC, r->a2_0, c->t, nt, Tk,
                               (sc->closures & (KS_SONINE_HYDRO_BIT | KS_SONINE_A2ZERO_BIT)) ? NULL : sh,
                               ak);
    cols[nc++] = "T_kinetic";
    if (want_a2) cols[nc++] = "a2_kinetic";
  }
  if (rc) {
    free(buf);
    return fail(c, rc, "Sonine T(t) failed for state %s", label);
  }
  char path[KS_SCENE_PATH_MAX + 256], meta[2048];
  meta_text(sc, "sonine", st, meta, sizeof meta);
  ks_tsv *f = NULL;
  rc = path_of(sc, path, sizeof path, "sonine", label);
  if (!rc) rc = ks_tsv_open(&f, path, nc, cols, meta);
  for (int i = 0; !rc && i < nt; i++) {
    double row[10];
    int k = 0;
    row[k++] = c->t[i];
    row[k++] = sh[i];
    if (sc->closures & KS_SONINE_HYDRO_BIT) {
      row[k++] = Th[i];
      if (want_a2) row[k++] = ah[i];
    }
    if (sc->closures & KS_SONINE_A2ZERO_BIT) row[k++] = Tz[i];
    if (sc->closures & KS_SONINE_KINETIC_BIT) {
      row[k++] = Tk[i];
      if (want_a2) row[k++] = ak[i];
    }
    rc = ks_tsv_row(f, row);
  }
  if (!rc) rc = ks_tsv_finish(f, NULL);
  ks_tsv_free(&f);
  r->T_sonine = (sc->closures & KS_SONINE_HYDRO_BIT) ? Th[nt - 1]
                : (sc->closures & KS_SONINE_A2ZERO_BIT) ? Tz[nt - 1]
                                                        : Tk[nt - 1];
  /* the (Delta*, a2) trajectory of (3.17) from this state, for Fig. 1 */
  if (!rc && sc->figure == KS_FIG_A2_DELTA) {
    double D[TRAJ_POINTS], A[TRAJ_POINTS];
    int n = 0;
    if (ks_sonine_trajectory(so, r->delta_star0, r->a2_0, TRAJ_POINTS, D, A, &n) == KS_OK) {
      const char *tc[] = {"Delta_star", "a2"};
      rc = path_of(sc, path, sizeof path, "sonine_traj", label);
      if (!rc) rc = ks_tsv_open(&f, path, 2, tc, "solution of (3.17) from the state's (Delta*_0, a2_0)");
      for (int i = 0; !rc && i < n; i++) {
        double row[2] = {D[i], A[i]};
        rc = ks_tsv_row(f, row);
      }
      if (!rc) rc = ks_tsv_finish(f, NULL);
      ks_tsv_free(&f);
    }
  }
  r->wall_sonine = ks_wall_seconds() - t0;
  free(buf);
  return rc ? fail(c, rc, "writing Sonine output for %s failed", label) : KS_OK;
}

/* ---- spectral solver --------------------------------------------------- */

/* Scene solver TSV: the columns the scene's observables ask for. */
typedef struct {
  ks_tsv *f;
  int want_a2, want_a3;
  ks_progress pg;
} solver_tsv;

static int solver_row_out(const ks_solver *S, const ks_solver_sample *smp, void *user) {
  (void)S;
  solver_tsv *w = user;
  const ks_solver_state *s = smp->st;
  char what[96];
  snprintf(what, sizeof what, "s = %.4g, T = %.6g", s->s, s->T);
  ks_progress_update(&w->pg, smp->elapsed, smp->progress, what);
  if (!w->f) return ks_stop_observe(S, smp, NULL);
  double row[12];
  int k = 0;
  row[k++] = s->t;
  row[k++] = s->s;
  row[k++] = s->T;
  row[k++] = s->delta_star;
  if (w->want_a2) row[k++] = s->a2;
  if (w->want_a3) row[k++] = s->a3;
  row[k++] = s->zeta_star;
  row[k++] = s->mass_err;
  row[k++] = s->min_phi;
  int rc = ks_tsv_row(w->f, row);
  return rc ? rc : ks_stop_observe(S, smp, NULL); /* interruption: this row is kept */
}

/* Runs the solver on an n-point grid; T[], a2[] at the output times
 * (t[0] = 0: the starting state).  With a path, writes the solver TSV
 * (columns per the scene's observables). */
static int run_solver(run_ctx *c, const ks_scene_state *st, int n, const char *path,
                      double *T, double *a2, ks_scene_state_result *r) {
  const ks_scene *sc = c->sc;
  ks_grid g = {sc->model.dim, n, sc->L > 0 ? sc->L : ks_solver_default_L(sc->model.dim, n)};
  ks_solver_options o;
  ks_solver_options_default(&g, &o);
  o.rtol = sc->rtol;
  o.atol = sc->atol;
  o.collision.symmetry = sc->symmetry;
  o.threads = threads_of(sc);
  o.steady_tol = 0.0; /* every output time is wanted, also after steady state */
  o.s_max = 1e12;
  ks_solver *S = NULL;
  char m[KS_MSG_MAX];
  int rc = ks_solver_options_check(&g, &sc->model, &o, m, sizeof m);
  if (rc) return fail(c, rc, "solver on grid %d: %s", n, m);
  rc = ks_solver_create(&g, &sc->model, &o, &S);
  if (rc) return fail(c, rc, "solver set-up failed (grid %d, L = %g): %s", n, g.L, ks_strerror(rc));
  rc = ks_solver_init_from(S, &st->init, st->T0, m, sizeof m);
  if (rc) {
    ks_solver_free(&S);
    return fail(c, rc, "solver initial state %s: %s", st->init_spec, m);
  }
  solver_tsv w;
  memset(&w, 0, sizeof w);
  w.want_a2 = (sc->observables & KS_OBS_A2) != 0;
  w.want_a3 = (sc->observables & KS_OBS_A3) != 0;
  ks_progress_init(&w.pg, path ? "  solver" : "  solver (error-bound grid)", !sc->quiet);
  const char *cols[12];
  int nc = 0;
  cols[nc++] = "t";
  cols[nc++] = "s";
  cols[nc++] = "T";
  cols[nc++] = "Delta_star";
  if (w.want_a2) cols[nc++] = "a2";
  if (w.want_a3) cols[nc++] = "a3";
  cols[nc++] = "zeta_star";
  cols[nc++] = "mass_err";
  cols[nc++] = "min_phi";
  if (path) {
    char meta[2048];
    meta_text(sc, "solver", st, meta, sizeof meta);
    char extra[256];
    snprintf(extra, sizeof extra,
             "\ngrid %d^%d on [-%.6g, %.6g)^%d, rtol %.3g, atol %.3g, BDF max order %d (0: 5), "
             "edge absorber %g (+ %g max(0, -zeta)) beyond %g L",
             n, g.dim, g.L, g.L, g.dim, o.rtol, o.atol, o.max_order, o.absorb, o.absorb_heat, o.absorb_r);
    strncat(meta, extra, sizeof meta - strlen(meta) - 1);
    rc = ks_tsv_open(&w.f, path, nc, cols, meta);
  }
  /* output times after the start (the scene's t[0] = 0 is the starting row) */
  const int skip = c->nt > 0 && c->t[0] == 0.0 ? 1 : 0;
  ks_solver_run_options ro;
  ks_solver_run_options_default(&ro);
  ro.times = c->t + skip;
  ro.ntimes = c->nt - skip;
  ro.tail_warn = 0;
  ro.observer = solver_row_out;
  ro.user = &w;
  ks_solver_run_result rr;
  const double t0 = ks_wall_seconds();
  const char *why = NULL;
  char stopbuf[200];
  if (!rc) {
    rc = ks_solver_run(S, &ro, &rr);
    if (rc) why = rc == KS_ESTOPPED ? ks_stop_reason(stopbuf, sizeof stopbuf, &rr.fin) : ks_solver_error(S);
    /* the starting row is sample 0; without t[0] = 0 it is not an output */
    for (int i = 0; !rc && i < c->nt; i++) {
      T[i] = rr.rows[i + 1 - skip].T;
      a2[i] = rr.rows[i + 1 - skip].a2;
    }
  } else {
    memset(&rr, 0, sizeof rr);
  }
  ks_progress_done(&w.pg);
  if (w.f) {
    int frc = ks_tsv_finish(w.f, rc ? (why ? why : ks_strerror(rc)) : NULL);
    if (!rc) rc = frc;
    ks_tsv_free(&w.f);
  }
  if (r && path && !rc) {
    r->rhs_evals = rr.stats.rhs_evals;
    r->wall_solver = ks_wall_seconds() - t0;
    r->T_solver = T[c->nt - 1];
    r->a2_solver = a2[c->nt - 1];
  }
  ks_solver_run_result_free(&rr);
  char whybuf[KS_MSG_MAX];
  snprintf(whybuf, sizeof whybuf, "%s", why ? why : ks_strerror(rc));
  ks_solver_free(&S);
  if (rc) return fail(c, rc, "solver failed for %s on grid %d: %s", st->init_spec, n, whybuf);
  return KS_OK;
}

/* ---- DSMC ------------------------------------------------------------- */

typedef struct {
  run_ctx *c;
  const char *label;
  double t0, last;
} dsmc_progress;

static void on_progress(long done, long total, void *user) {
  dsmc_progress *p = user;
  double now = ks_wall_seconds();
  if (now - p->last < 2.0 && done < total) return;
  p->last = now;
  logf_(p->c, "  dsmc %s: %ld/%ld trajectories, %.1f s", p->label, done, total, now - p->t0);
}

/* The scene recorded in a DSMC file's "# scene: " header lines. */
static int scene_from_table(const ks_table *tab, const char *origin, ks_scene *sc, char *msg,
                            size_t msglen) {
  size_t cap = strlen(tab->comments ? tab->comments : "") + 1;
  char *text = calloc(cap, 1);
  if (!text) return KS_ENOMEM;
  for (const char *p = tab->comments; p && *p;) {
    const char *e = strchr(p, '\n');
    size_t n = e ? (size_t)(e - p) : strlen(p);
    if (n > 7 && !strncmp(p, "scene: ", 7)) {
      strncat(text, p + 7, n - 7);
      strcat(text, "\n");
    }
    p = e ? e + 1 : p + n;
  }
  int rc = KS_EINVAL;
  if (!text[0])
    snprintf(msg, msglen, "%s: not a kinsolve DSMC file (no '# scene:' header lines)", origin);
  else
    rc = ks_scene_parse(text, origin, sc, msg, msglen);
  free(text);
  return rc;
}

/* Stored DSMC results: the file's own scene must have this model, state,
 * output times and sizes. */
static int load_dsmc(run_ctx *c, const ks_scene_state *st, const char *label, double *T, double *Tse,
                     double *a2, double *a2se, ks_scene_state_result *r) {
  const ks_scene *sc = c->sc;
  char path[2 * KS_SCENE_PATH_MAX], name[160], m[3 * KS_SCENE_PATH_MAX];
  snprintf(name, sizeof name, "dsmc_%s.tsv", label);
  ks_path_join(path, sizeof path, sc->dsmc_data, name);
  ks_table *tab = NULL;
  int rc = ks_table_read(path, &tab, m, sizeof m);
  if (rc) return fail(c, rc, "stored DSMC data: %s", m);
  ks_scene f;
  rc = scene_from_table(tab, path, &f, m, sizeof m);
  const int it = ks_table_col(tab, "t"), iT = ks_table_col(tab, "T"), iTs = ks_table_col(tab, "T_se"),
            ia = ks_table_col(tab, "a2"), ias = ks_table_col(tab, "a2_se");
  if (!rc && (f.model.dim != sc->model.dim || f.model.alpha != sc->model.alpha ||
              f.model.ge != sc->model.ge || f.n_states != 1 || f.states[0].T0 != st->T0 ||
              strcmp(f.states[0].init_spec, st->init_spec) || tab->nrows != c->nt || it < 0 ||
              iT < 0 || iTs < 0 || ((sc->observables & KS_OBS_A2) && (ia < 0 || ias < 0)))) {
    snprintf(m, sizeof m, "%s does not match the scene (model, state, output times or columns)", path);
    rc = KS_EINVAL;
  }
  for (int i = 0; !rc && i < c->nt; i++) {
    const double *row = tab->data + (size_t)i * tab->ncols;
    if (fabs(row[it] - c->t[i]) > 1e-9 * (1.0 + c->t[i])) {
      snprintf(m, sizeof m, "%s: output time %d is %g, the scene wants %g", path, i, row[it], c->t[i]);
      rc = KS_EINVAL;
      break;
    }
    T[i] = row[iT];
    Tse[i] = row[iTs];
    a2[i] = ia >= 0 ? row[ia] : NAN;
    a2se[i] = ias >= 0 ? row[ias] : NAN;
  }
  ks_table_free(&tab);
  if (rc) return fail(c, rc, "stored DSMC data: %s", m);
  /* keep a copy beside the other outputs */
  FILE *fp = fopen(path, "rb");
  char *buf = NULL;
  long len = -1;
  if (fp && fseek(fp, 0, SEEK_END) == 0 && (len = ftell(fp)) >= 0 && fseek(fp, 0, SEEK_SET) == 0 &&
      (buf = malloc((size_t)len + 1)) && fread(buf, 1, (size_t)len, fp) == (size_t)len) {
    char dst[2 * KS_SCENE_PATH_MAX];
    path_of(sc, dst, sizeof dst, "dsmc", label);
    if (strcmp(dst, path)) rc = ks_write_file_atomic(dst, buf, (size_t)len);
  } else {
    rc = KS_EIO;
  }
  if (fp) fclose(fp);
  free(buf);
  r->T_dsmc = T[c->nt - 1];
  r->T_dsmc_se = Tse[c->nt - 1];
  r->a2_dsmc = a2[c->nt - 1];
  r->a2_dsmc_se = a2se[c->nt - 1];
  r->particles = f.particles;
  r->runs = f.runs;
  logf_(c, "  dsmc %s: stored results from %s (N = %ld, R = %ld)", label, path, f.particles, f.runs);
  return rc ? fail(c, rc, "copying %s failed", path) : KS_OK;
}

static int run_dsmc(run_ctx *c, const ks_scene_state *st, int k, const char *label, double *T,
                    double *Tse, double *a2, double *a2se, ks_scene_state_result *r) {
  const ks_scene *sc = c->sc;
  if (sc->dsmc_data[0]) return load_dsmc(c, st, label, T, Tse, a2, a2se, r);
  ks_dsmc_options o = ks_dsmc_options_default();
  o.model = sc->model;
  o.particles = sc->particles;
  o.runs = sc->runs;
  o.seed = sc->seed + 1000003ull * (uint64_t)k; /* independent streams per state */
  o.threads = threads_of(sc);
  o.tmax = sc->tmax;
  o.nout = sc->nout - 1;
  o.init = st->init;
  o.T0 = st->T0;
  o.hist_bins = (sc->observables & KS_OBS_HIST) ? sc->hist_bins : 0;
  ks_dsmc *h = NULL;
  char m[256];
  int rc = ks_dsmc_create(&o, &h, m, sizeof m);
  if (!rc && c->share_dsmc && (rc = ks_par_dsmc_attach(h))) snprintf(m, sizeof m, "%s", ks_dsmc_error(h)); /* MPI: ranks share the runs */
  if (rc) {
    ks_dsmc_free(&h);
    return fail(c, rc, "DSMC set-up for %s: %s", label, m);
  }
  const ks_dsmc_results *res = NULL;
  dsmc_progress pr = {c, label, ks_wall_seconds(), ks_wall_seconds()};
  ks_dsmc_set_check(h, ks_stop_check, NULL);
  rc = ks_dsmc_run(h, &res, on_progress, &pr);
  char stopped[200] = ""; /* interrupted: the completed runs are written, marked */
  if (rc == KS_ESTOPPED && res) {
    snprintf(stopped, sizeof stopped, "interrupted after %ld of %ld runs: every row averages the %ld completed runs",
             res->runs, o.runs, res->runs);
    rc = KS_OK;
  }
  if (rc) {
    int r2 = fail(c, rc, "DSMC run for %s failed: %s", label, ks_dsmc_error(h));
    ks_dsmc_free(&h);
    return r2;
  }
  const int want_a2 = (sc->observables & KS_OBS_A2) != 0, want_a3 = (sc->observables & KS_OBS_A3) != 0;
  const char *cols[12];
  int nc = 0;
  cols[nc++] = "t";
  cols[nc++] = "T";
  cols[nc++] = "T_se";
  cols[nc++] = "Delta_star";
  if (want_a2) {
    cols[nc++] = "a2";
    cols[nc++] = "a2_se";
  }
  if (want_a3) {
    cols[nc++] = "a3";
    cols[nc++] = "a3_se";
  }
  cols[nc++] = "coll_per_particle";
  cols[nc++] = "s";
  char path[KS_SCENE_PATH_MAX + 256], meta[2048], extra[256];
  meta_text(sc, "dsmc", st, meta, sizeof meta);
  snprintf(extra, sizeof extra, "\nN = %ld particles, R = %ld trajectories, seed %llu", o.particles,
           o.runs, (unsigned long long)o.seed);
  strncat(meta, extra, sizeof meta - strlen(meta) - 1);
  /* the scene of this one state, so that `kinsolve compare` can rerun it */
  ks_scene one = *sc;
  one.n_states = 1;
  one.states[0] = *st;
  one.seed = o.seed;
  char sctext[8192], full[16384];
  ks_scene_format(&one, sctext, sizeof sctext);
  int fo = snprintf(full, sizeof full, "%s", meta);
  for (char *line = strtok(sctext, "\n"); line && fo < (int)sizeof full; line = strtok(NULL, "\n"))
    fo += snprintf(full + fo, sizeof full - fo, "\nscene: %s", line);
  ks_tsv *f = NULL;
  rc = path_of(sc, path, sizeof path, "dsmc", label);
  if (!rc) rc = ks_tsv_open(&f, path, nc, cols, full);
  for (int i = 0; !rc && i < res->nt; i++) {
    double row[12];
    int q = 0;
    row[q++] = res->t[i];
    row[q++] = res->T[i];
    row[q++] = res->T_se[i];
    row[q++] = res->delta_star[i];
    if (want_a2) {
      row[q++] = res->a2[i];
      row[q++] = res->a2_se[i];
    }
    if (want_a3) {
      row[q++] = res->a3[i];
      row[q++] = res->a3_se[i];
    }
    row[q++] = res->coll[i];
    row[q++] = res->s[i];
    rc = ks_tsv_row(f, row);
    T[i] = res->T[i];
    Tse[i] = res->T_se[i];
    a2[i] = res->a2[i];
    a2se[i] = res->a2_se[i];
  }
  if (!rc) rc = ks_tsv_finish(f, stopped[0] ? stopped : NULL);
  ks_tsv_free(&f);
  r->T_dsmc = res->T[res->nt - 1];
  r->T_dsmc_se = res->T_se[res->nt - 1];
  r->a2_dsmc = res->a2[res->nt - 1];
  r->a2_dsmc_se = res->a2_se[res->nt - 1];
  r->wall_dsmc = res->wall_seconds;
  r->particles = o.particles;
  r->runs = o.runs;
  logf_(c, "  dsmc %s: %.3g collisions in %.2f s (%.3g per second)", label, res->collisions,
        res->wall_seconds, res->collisions / res->wall_seconds);
  ks_dsmc_free(&h);
  if (!rc && stopped[0]) return fail(c, KS_ESTOPPED, "DSMC for %s %s", label, stopped);
  return rc ? fail(c, rc, "writing DSMC output for %s failed", label) : KS_OK;
}

/* ---- figures ------------------------------------------------------------ */

static int append(char *buf, size_t len, int *off, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
static int append(char *buf, size_t len, int *off, const char *fmt, ...) {
  if (*off >= (int)len) return KS_EINVAL;
  va_list ap;
  va_start(ap, fmt);
  int n = vsnprintf(buf + *off, len - *off, fmt, ap);
  va_end(ap);
  *off += n;
  return *off < (int)len ? KS_OK : KS_EINVAL;
}

/* The data files of one figure: gnuplot sees them only as file0, file1, ...
 * (ks_plot_png); outside text never enters the script. */
typedef struct gp_files {
  char **path;
  int n, cap;
} gp_files;

static void gpf_free(gp_files *f) {
  for (int i = 0; i < f->n; i++) free(f->path[i]);
  free(f->path);
  memset(f, 0, sizeof *f);
}

/* Registers path; writes its gnuplot name into name[16]; sets *bad on failure. */
static const char *gpf(gp_files *f, const char *path, char *name, int *bad) {
  if (f->n == f->cap) {
    int cap = f->cap ? 2 * f->cap : 16;
    char **np = realloc(f->path, sizeof *np * (size_t)cap);
    if (!np) {
      *bad = 1;
      return "''";
    }
    f->path = np;
    f->cap = cap;
  }
  if (!(f->path[f->n] = strdup(path))) {
    *bad = 1;
    return "''";
  }
  snprintf(name, 16, "file%d", f->n++);
  return name;
}

/* The legend prefix + arg (outside text) as a gnuplot literal (ks_gp_label). */
static const char *gpq_title(char *buf, size_t n, const char *prefix, const char *arg, int *bad) {
  char t[1024];
  snprintf(t, sizeof t, "%s%s", prefix, arg);
  if (ks_gp_label(buf, n, t) == KS_OK) return buf;
  *bad = 1;
  return "''";
}

static void ranges(const ks_scene *sc, char *buf, size_t len, int *off) {
  if (sc->xrange[0] < sc->xrange[1]) append(buf, len, off, "set xrange [%.10g:%.10g]\n", sc->xrange[0], sc->xrange[1]);
  if (sc->yrange[0] < sc->yrange[1]) append(buf, len, off, "set yrange [%.10g:%.10g]\n", sc->yrange[0], sc->yrange[1]);
}

static const char *const state_colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b",
                                           "#e377c2", "#17becf"};

static int figure_temperature(run_ctx *c, const ks_scene_result *res, const char *png) {
  const ks_scene *sc = c->sc;
  size_t len = 65536;
  char *s = malloc(len);
  if (!s) return KS_ENOMEM;
  int off = 0, bad = 0;
  char qb[16];
  gp_files gf = {0};
  append(s, len, &off,
         "set title 'Temperature, d = %d, α = %g   (lines: Sonine theory, spectral solver N = %d; "
         "symbols: DSMC N = %ld particles, R = %ld runs)' font ',10'\n"
         "set xlabel 't  [ℓ/Δ]'\nset ylabel 'T / mΔ²'\nset grid\nset key top right box opaque font ',9'\n",
         sc->model.dim, sc->model.alpha, sc->grid, res->st[0].particles ? res->st[0].particles : sc->particles,
         res->st[0].runs ? res->st[0].runs : sc->runs);
  if (sc->logy) append(s, len, &off, "set logscale y\n");
  ranges(sc, s, len, &off);
  append(s, len, &off, "plot ");
  int first = 1;
  /* legend grouped as in the paper: DSMC symbols (black, error bars of one
   * standard error) for every T(0) first, then the lines */
  for (int k = 0; (sc->modules & KS_SCENE_DSMC) && k < sc->n_states; k++) {
    char p[KS_SCENE_PATH_MAX + 256];
    path_of(sc, p, sizeof p, "dsmc", res->st[k].label);
    append(s, len, &off, "%s%s using 1:2:3 with yerrorbars pt %d ps 1.0 lc rgb 'black' title 'DSMC, T(0) = %g mΔ² (±1 s.e.)'",
           first ? "" : ", ", gpf(&gf, p, qb, &bad), 6 + 2 * (k % 4), sc->states[k].T0);
    first = 0;
  }
  for (int k = 0; k < sc->n_states; k++) {
    const char *lab = res->st[k].label;
    char p[KS_SCENE_PATH_MAX + 256];
    if (sc->modules & KS_SCENE_SONINE) {
      path_of(sc, p, sizeof p, "sonine", lab);
      if (sc->closures & KS_SONINE_HYDRO_BIT) {
        append(s, len, &off, "%s%s using 1:'T_hydro' with lines lw 2 lc rgb 'red' title %s", first ? "" : ", ",
               gpf(&gf, p, qb, &bad),
               k ? "''" : "'Sonine (2.11) with (3.14), a₂ = ā₂(Δ*)'");
        first = 0;
      }
      if (sc->closures & KS_SONINE_A2ZERO_BIT) {
        append(s, len, &off, "%s%s using 1:'T_a2zero' with lines lw 2 dt 2 lc rgb 'blue' title %s",
               first ? "" : ", ", gpf(&gf, p, qb, &bad), k ? "''" : "'Sonine with a₂ = 0'");
        first = 0;
      }
      if (sc->closures & KS_SONINE_KINETIC_BIT) {
        append(s, len, &off, "%s%s using 1:'T_kinetic' with lines lw 1.5 dt 3 lc rgb 'dark-green' title %s",
               first ? "" : ", ", gpf(&gf, p, qb, &bad), k ? "''" : "'Sonine, a₂(t) from (3.17)'");
        first = 0;
      }
    }
    if (sc->modules & KS_SCENE_SOLVER) {
      path_of(sc, p, sizeof p, "solver", lab);
      append(s, len, &off, "%s%s using 1:'T' with lines lw 1.5 dt 4 lc rgb 'black' title %s", first ? "" : ", ",
             gpf(&gf, p, qb, &bad), k ? "''" : "'spectral solver of (3.5)'");
      first = 0;
    }
  }
  int rc = append(s, len, &off, "\n");
  if (!rc && bad) rc = KS_EINVAL;
  if (!rc) rc = ks_plot_png(png, 1000, 700, s, gf.n, (const char *const *)gf.path);
  gpf_free(&gf);
  free(s);
  return rc;
}

static int figure_a2_delta(run_ctx *c, const ks_scene_result *res, const ks_sonine_steady *st,
                           const char *png) {
  const ks_scene *sc = c->sc;
  size_t len = 65536;
  char *s = malloc(len);
  if (!s) return KS_ENOMEM;
  int off = 0, bad = 0;
  char curve[KS_SCENE_PATH_MAX + 256], p[KS_SCENE_PATH_MAX + 256], qb[16], qc[16], qt[3200];
  gp_files gf = {0};
  path_of(sc, curve, sizeof curve, "sonine_curve.tsv", NULL);
  gpf(&gf, curve, qc, &bad);
  const int son = (sc->modules & KS_SCENE_SONINE) != 0, sol = (sc->modules & KS_SCENE_SOLVER) != 0,
            mc = (sc->modules & KS_SCENE_DSMC) != 0;
  const int two = son && sol && !mc; /* Fig. 1: theory and solver side by side */
  append(s, len, &off, "set xlabel 'Δ*'\nset ylabel 'a₂'\nset grid\nset key bottom right box opaque font ',9'\n");
  ranges(sc, s, len, &off);
  if (two) append(s, len, &off, "set multiplot layout 1,2\n");
  /* Steady point: the DSMC average of the last outputs, else the solver's. */
  double dsim = 0, asim = 0;
  int nsim = 0;
  for (int k = 0; k < res->n_states; k++) {
    double T = mc ? res->st[k].T_dsmc : res->st[k].T_solver, a = mc ? res->st[k].a2_dsmc : res->st[k].a2_solver;
    if (isfinite(T) && isfinite(a)) {
      dsim += ks_delta_star_from_T(T);
      asim += a;
      nsim++;
    }
  }
  if (nsim) {
    dsim /= nsim;
    asim /= nsim;
  }
  if (son) {
    if (two || !(mc || sol))
      append(s, len, &off, "set title 'Sonine theory (3.17), d = %d, α = %g' font ',10'\n", sc->model.dim,
             sc->model.alpha);
    else
      append(s, len, &off,
             "set title 'a₂ against Δ*, d = %d, α = %g: DSMC (symbols), Sonine ā₂ (dashed), translated ā₂ "
             "(red), spectral solver (dash-dot)' font ',10'\n",
             sc->model.dim, sc->model.alpha);
    append(s, len, &off, "set arrow 1 from %.12g, graph 0 to %.12g, graph 1 nohead dt 3 lc rgb 'gray40'\n",
           st->delta_star_st, st->delta_star_st);
    append(s, len, &off, "set label 1 'Δ*_st' at %.12g, graph 0.96 offset 0.5, 0 font ',9'\n", st->delta_star_st);
    append(s, len, &off, "plot %s using 1:2 with lines lw 2.5 dt %d lc rgb 'black' title 'ā₂(Δ*)'", qc,
           mc ? 2 : 1);
    if (mc && sc->translate_sonine && nsim)
      append(s, len, &off, ", %s using ($1 + %.12g):($2 + %.12g) with lines lw 2 lc rgb 'red' title "
             "'ā₂ translated onto the simulated steady point'",
             qc, dsim - st->delta_star_st, asim - st->a2_st);
    append(s, len, &off, ", '-' with points pt 6 ps 2.5 lw 2 lc rgb 'blue' title 'Sonine steady state: Δ*_st = %.4f, a₂,st = %.4f'",
           st->delta_star_st, st->a2_st);
    if (mc && sc->translate_sonine && nsim)
      append(s, len, &off, ", '+' using (%.12g):(%.12g) every ::0::0 with points pt 2 ps 2.5 lw 2 lc rgb 'red' "
             "title 'DSMC steady point: Δ* = %.4f, a₂ = %.4f'",
             dsim, asim, dsim, asim);
    if (two || !sol)
      for (int k = 0; k < res->n_states; k++) {
        path_of(sc, p, sizeof p, "sonine_traj", res->st[k].label);
        append(s, len, &off, ", %s using 1:2 with lines lw 1.2 lc rgb '%s' title %s", gpf(&gf, p, qb, &bad),
               state_colors[k % 8], gpq_title(qt, sizeof qt, "(3.17) from ", res->st[k].label, &bad));
      }
    if (!two) {
      for (int k = 0; mc && k < res->n_states; k++) {
        path_of(sc, p, sizeof p, "dsmc", res->st[k].label);
        append(s, len, &off, ", %s using 'Delta_star':'a2':'a2_se' with yerrorbars pt %d ps 0.8 lc rgb '%s' title %s",
               gpf(&gf, p, qb, &bad), sc->states[k].init.kind == KS_INIT_SQUARE ? 5 : 4, state_colors[k % 8],
               gpq_title(qt, sizeof qt, "DSMC ", res->st[k].label, &bad));
      }
      for (int k = 0; sol && k < res->n_states; k++) {
        path_of(sc, p, sizeof p, "solver", res->st[k].label);
        append(s, len, &off, ", %s using 'Delta_star':'a2' with lines lw 1.5 lc rgb '%s' title %s",
               gpf(&gf, p, qb, &bad), state_colors[k % 8],
               gpq_title(qt, sizeof qt, "solver ", res->st[k].label, &bad));
      }
    }
    append(s, len, &off, "\n%.12g %.12g\ne\n", st->delta_star_st, st->a2_st);
  }
  if (two) {
    append(s, len, &off, "set title 'Spectral solver of (3.5), grid %d^%d: exact kinetic curve' font ',10'\n",
           sc->grid, sc->model.dim);
    append(s, len, &off, "plot %s using 1:2 with lines lw 1 dt 2 lc rgb 'black' title 'Sonine ā₂ (reference)'", qc);
    for (int k = 0; k < res->n_states; k++) {
      path_of(sc, p, sizeof p, "solver", res->st[k].label);
      append(s, len, &off, ", %s using 'Delta_star':'a2' with linespoints pt 7 ps 0.4 lw 1.2 lc rgb '%s' title %s",
             gpf(&gf, p, qb, &bad), state_colors[k % 8], gpq_title(qt, sizeof qt, "", res->st[k].label, &bad));
    }
    append(s, len, &off, "\nunset multiplot\n");
  }
  int rc = append(s, len, &off, "%s", "");
  if (!rc && bad) rc = KS_EINVAL;
  if (!rc) rc = ks_plot_png(png, two ? 1500 : 1000, 700, s, gf.n, (const char *const *)gf.path);
  gpf_free(&gf);
  free(s);
  return rc;
}

static int write_curve(run_ctx *c, const ks_sonine *so, double dmin, double dmax) {
  double D[2 * CURVE_POINTS], A[2 * CURVE_POINTS];
  int n = 0;
  int rc = ks_sonine_a2bar_curve(so, dmin, dmax, CURVE_POINTS, D, A, &n);
  char path[KS_SCENE_PATH_MAX + 256];
  const char *cols[] = {"Delta_star", "a2bar"};
  ks_tsv *f = NULL;
  if (!rc) rc = path_of(c->sc, path, sizeof path, "sonine_curve.tsv", NULL);
  if (!rc) rc = ks_tsv_open(&f, path, 2, cols, "hydrodynamic curve abar2(Delta*) of (3.17)");
  for (int i = 0; !rc && i < n; i++) {
    double row[2] = {D[i], A[i]};
    rc = ks_tsv_row(f, row);
  }
  if (!rc) rc = ks_tsv_finish(f, NULL);
  ks_tsv_free(&f);
  return rc;
}

/* ---- comparison ---------------------------------------------------------- */

/* max over t of |x - y| / se and whether |x - y| <= sigma se + bound +
 * allow, with allow = (rel |x| + abs) / N the finite-N allowance. */
static void zscore(const double *x, const double *y, const double *se, const double *bound, int n,
                   double sigma, double rel, double abs_, long N, double *zmax, int *pass) {
  *zmax = 0.0;
  *pass = 1;
  for (int i = 0; i < n; i++) {
    double d = fabs(x[i] - y[i]), allow = (rel * fabs(x[i]) + abs_) / (double)N;
    if (se[i] > 0) *zmax = fmax(*zmax, d / se[i]);
    if (!(d <= sigma * se[i] + bound[i] + allow)) *pass = 0;
  }
}

/* Two-grid error bound of the solver (fine Ts/As against coarse Tc/Ac, into
 * bT/bA and the result's maxima) and the per-state verdict against DSMC.
 * The bound at t_i is the largest |fine - coarse| at t_{i-1}, t_i, t_{i+1}:
 * where the two curves cross, the difference at t_i alone vanishes while the
 * error of either does not (a2 at t = 1.4 from T0 = 200, d = 3, N = 24). */
static int judge(const ks_scene *sc, const double *Ts, const double *As, const double *Tc, const double *Ac,
                 const double *Td, const double *Tdse, const double *Ad, const double *Adse, int nt,
                 int with_a2, long N, double *bT, double *bA, ks_scene_state_result *r) {
  r->solver_bound_T = r->solver_bound_a2 = 0.0;
  for (int i = 0; i < nt; i++) {
    bT[i] = bA[i] = 0.0;
    for (int j = i > 0 ? i - 1 : 0; j <= i + 1 && j < nt; j++) {
      bT[i] = fmax(bT[i], fabs(Ts[j] - Tc[j]));
      bA[i] = fmax(bA[i], fabs(As[j] - Ac[j]));
    }
    r->solver_bound_T = fmax(r->solver_bound_T, bT[i]);
    r->solver_bound_a2 = fmax(r->solver_bound_a2, bA[i]);
  }
  int pT, pA = 1;
  zscore(Ts, Td, Tdse, bT, nt, sc->sigma, sc->finite_n_T, 0.0, N, &r->max_z_T, &pT);
  r->max_z_a2 = NAN;
  if (with_a2) zscore(As, Ad, Adse, bA, nt, sc->sigma, 0.0, sc->finite_n_a2, N, &r->max_z_a2, &pA);
  r->pass = pT && pA;
  return r->pass;
}

int ks_scene_run(const ks_scene *sc, ks_scene_result *res, ks_scene_log_fn log, void *user,
                 char *msg, size_t msglen) {
  if (!sc || !res || sc->n_states < 1) return KS_EINVAL;
  memset(res, 0, sizeof *res);
  run_ctx c = {sc, log, user, msg, msglen, sc->nout, NULL, 0, 0};
  const double t_start = ks_wall_seconds();
  int rc = ks_mkdir_p(sc->out);
  if (rc) return fail(&c, rc, "cannot create the output folder '%s'", sc->out);
  const int nt = sc->nout;
  /* arrays: t, and per module T/a2 (+ se for DSMC), bounds */
  double *mem = calloc((size_t)nt * 11, sizeof(double));
  if (!mem) return KS_ENOMEM;
  c.t = mem;
  double *Ts = mem + nt, *As = mem + 2 * nt, *Tc = mem + 3 * nt, *Ac = mem + 4 * nt,
         *Td = mem + 5 * nt, *Tdse = mem + 6 * nt, *Ad = mem + 7 * nt, *Adse = mem + 8 * nt,
         *bT = mem + 9 * nt, *bA = mem + 10 * nt;
  for (int i = 0; i < nt; i++) c.t[i] = sc->tmax * i / (nt - 1);
  ks_sonine *so = NULL;
  ks_sonine_steady sst;
  memset(&sst, 0, sizeof sst);
  if (sc->modules & KS_SCENE_SONINE) {
    rc = ks_sonine_create(&sc->model, &so);
    if (rc) {
      free(mem);
      return fail(&c, rc, "the Sonine theory could not be set up for this model");
    }
    ks_sonine_steady_state(so, &sst);
  }
  const int compare = (sc->modules & KS_SCENE_SOLVER) && (sc->modules & KS_SCENE_DSMC);
  /* MPI (ks_par.h): with at least as many states as ranks the states are
   * dealt round-robin, and the files of the other ranks are written by rank 0
   * after the loop; with fewer states every rank runs every state and the
   * ranks share each DSMC ensemble (rank 0 writes and logs). */
  const int P = ks_par_size(), me = ks_par_rank(), split = P > 1 && sc->n_states >= P;
  c.share_dsmc = P > 1 && !split;
  c.quiet_log = c.share_dsmc && me != 0;
  if (split) ks_io_set_capture(1);
  int at = 0;
  res->n_states = sc->n_states;
  res->pass = 1;
  double dmin = INFINITY, dmax = 0.0;
  for (int k = 0; !rc && k < sc->n_states; k++) {
    const ks_scene_state *st = &sc->states[k];
    ks_scene_state_result *r = &res->st[k];
    make_label(st, r->label, sizeof r->label);
    r->delta_star0 = ks_delta_star_from_T(st->T0);
    r->a2_0 = ks_init_a2(&st->init, sc->model.dim);
    r->T_sonine = r->T_solver = r->a2_solver = r->T_dsmc = r->T_dsmc_se = NAN;
    r->a2_dsmc = r->a2_dsmc_se = r->solver_bound_T = r->solver_bound_a2 = NAN;
    r->max_z_T = r->max_z_a2 = NAN;
    r->pass = -1;
    dmin = fmin(dmin, r->delta_star0);
    dmax = fmax(dmax, r->delta_star0);
    if (split && k % P != me) continue; /* another rank's state */
    at = k;
    logf_(&c, "state %d/%d: %s (Delta*_0 = %.4g, a2_0 = %.4g)", k + 1, sc->n_states, r->label,
          r->delta_star0, r->a2_0);
    if (so) {
      rc = run_sonine(&c, so, st, r->label, r);
      if (!rc) logf_(&c, "  sonine: T(tmax) = %.8g (%.3f s)", r->T_sonine, r->wall_sonine);
    }
    if (!rc && (sc->modules & KS_SCENE_SOLVER)) {
      char path[KS_SCENE_PATH_MAX + 256];
      path_of(sc, path, sizeof path, "solver", r->label);
      rc = run_solver(&c, st, sc->grid, path, Ts, As, r);
      if (!rc) logf_(&c, "  solver: T(tmax) = %.10g, a2 = %.6g (%.2f s, %ld RHS)", r->T_solver, r->a2_solver,
                     r->wall_solver, r->rhs_evals);
      if (!rc && compare) {
        /* error bound of the solver: the difference to a 3/4-size grid */
        const int n2 = 2 * ((3 * sc->grid / 4 + 1) / 2);
        rc = run_solver(&c, st, n2, NULL, Tc, Ac, NULL);
      }
    }
    if (!rc && (sc->modules & KS_SCENE_DSMC)) rc = run_dsmc(&c, st, k, r->label, Td, Tdse, Ad, Adse, r);
    if (!rc && compare) {
      judge(sc, Ts, As, Tc, Ac, Td, Tdse, Ad, Adse, nt, (sc->observables & KS_OBS_A2) != 0, r->particles, bT,
            bA, r);
      res->compared = 1;
      if (!r->pass) res->pass = 0;
      logf_(&c, "  compare: max |solver - DSMC|/se: T %.2f, a2 %.2f -> %s", r->max_z_T, r->max_z_a2,
            r->pass ? "pass" : "FAIL");
    }
  }
  if (split) { /* every rank: all state results; rank 0: all files */
    rc = ks_par_agree_key(rc, at, msg, msglen, NULL);
    if (!rc) rc = ks_par_allgather_cyclic(res->st, sc->n_states, sizeof res->st[0]);
    if (!rc && (rc = ks_par_flush_files())) fail(&c, rc, "writing the files of the other ranks into '%s' failed", sc->out);
    ks_io_set_capture(0);
    ks_io_captured_clear();
    rc = ks_par_agree(rc, msg, msglen, NULL);
    res->pass = 1;
    for (int k = 0; !rc && compare && k < sc->n_states; k++) {
      res->compared = 1;
      if (res->st[k].pass == 0) res->pass = 0;
    }
  }
  if (!rc && compare) {
    char path[KS_SCENE_PATH_MAX + 256];
    const char *cols[] = {"state", "T0", "max_z_T", "max_z_a2", "bound_T", "bound_a2", "sigma", "pass"};
    ks_tsv *f = NULL;
    rc = path_of(sc, path, sizeof path, "compare.tsv", NULL);
    if (!rc) rc = ks_tsv_open(&f, path, 8, cols,
                              "solver vs DSMC per state: max over t of |solver - DSMC|/se; pass if\n"
                              "|solver - DSMC| <= sigma se + bound + allowance at every t (bound: two-grid\n"
                              "solver error; allowance: finite-N bias of DSMC, c_T |T|/N and c_a2/N)");
    for (int k = 0; !rc && k < sc->n_states; k++) {
      const ks_scene_state_result *r = &res->st[k];
      double row[8] = {k, sc->states[k].T0, r->max_z_T,
                       (sc->observables & KS_OBS_A2) ? r->max_z_a2 : -1.0, r->solver_bound_T,
                       r->solver_bound_a2, sc->sigma, r->pass};
      rc = ks_tsv_row(f, row);
    }
    if (!rc) rc = ks_tsv_finish(f, NULL);
    ks_tsv_free(&f);
  }
  if (!rc && sc->figure != KS_FIG_NONE && ks_io_writer()) { /* MPI: rank 0 draws */
    char png[KS_SCENE_PATH_MAX + 256];
    char name[96];
    snprintf(name, sizeof name, "%s.png", sc->name);
    ks_path_join(png, sizeof png, sc->out, name);
    if (sc->figure == KS_FIG_A2_DELTA && so) {
      const double lo = fmin(dmin, sst.delta_star_st) * 0.5, hi = fmax(dmax, sst.delta_star_st) * 1.1;
      rc = write_curve(&c, so, lo, hi);
    }
    if (!rc) {
      int prc = sc->figure == KS_FIG_TEMPERATURE ? figure_temperature(&c, res, png)
                                                 : figure_a2_delta(&c, res, &sst, png);
      if (prc == KS_EUNSUPPORTED) logf_(&c, "gnuplot not found: figure skipped");
      else if (prc) rc = fail(&c, prc, "gnuplot failed to draw %s", png);
      else snprintf(res->figure, sizeof res->figure, "%s", png);
    }
  }
  if (!rc) {
    char text[8192], path[KS_SCENE_PATH_MAX + 256];
    int n = ks_scene_format(sc, text, sizeof text);
    rc = path_of(sc, path, sizeof path, "scene.txt", NULL);
    if (!rc) rc = ks_write_file_atomic(path, text, (size_t)n);
  }
  ks_sonine_free(&so);
  free(mem);
  res->wall_total = ks_wall_seconds() - t_start;
  return rc;
}

/* ---- kinsolve compare DSMC.tsv --------------------------------------------- */

int ks_scene_compare_file(const char *dsmc_path, const char *out, int threads, ks_scene_result *res,
                          ks_scene_log_fn log, void *user, char *msg, size_t msglen) {
  if (!dsmc_path || !out || !res) return KS_EINVAL;
  memset(res, 0, sizeof *res);
  ks_table *tab = NULL;
  int rc = ks_table_read(dsmc_path, &tab, msg, msglen);
  if (rc) return rc;
  ks_scene sc;
  rc = scene_from_table(tab, dsmc_path, &sc, msg, msglen);
  const int it = ks_table_col(tab, "t"), iT = ks_table_col(tab, "T"), iTs = ks_table_col(tab, "T_se"),
            ia = ks_table_col(tab, "a2"), ias = ks_table_col(tab, "a2_se");
  if (!rc && (sc.n_states != 1 || it < 0 || iT < 0 || iTs < 0 || tab->nrows < 2)) {
    snprintf(msg, msglen, "%s: not a kinsolve DSMC file (needs a 'scene:' header with one state and columns t, T, T_se)",
             dsmc_path);
    rc = KS_EINVAL;
  }
  if (rc) {
    ks_table_free(&tab);
    return rc;
  }
  snprintf(sc.out, sizeof sc.out, "%s", out);
  if (threads > 0) sc.threads = threads;
  const int nt = tab->nrows, has_a2 = ia >= 0 && ias >= 0;
  run_ctx c = {&sc, log, user, msg, msglen, nt, NULL, 0, 0};
  double *mem = calloc((size_t)nt * 9, sizeof(double));
  if (!mem) {
    ks_table_free(&tab);
    return KS_ENOMEM;
  }
  c.t = mem;
  double *Ts = mem + nt, *As = mem + 2 * nt, *Tc = mem + 3 * nt, *Ac = mem + 4 * nt, *bT = mem + 5 * nt,
         *bA = mem + 6 * nt, *Td = mem + 7 * nt, *Tdse = mem + 8 * nt;
  double *Ad = malloc(sizeof(double) * nt * 2), *Adse = Ad ? Ad + nt : NULL;
  for (int i = 0; i < nt && Ad; i++) {
    const double *row = tab->data + (size_t)i * tab->ncols;
    c.t[i] = row[it];
    Td[i] = row[iT];
    Tdse[i] = row[iTs];
    Ad[i] = has_a2 ? row[ia] : 0.0;
    Adse[i] = has_a2 ? row[ias] : 0.0;
  }
  ks_table_free(&tab);
  const double t_start = ks_wall_seconds();
  ks_scene_state_result *r = &res->st[0];
  res->n_states = 1;
  make_label(&sc.states[0], r->label, sizeof r->label);
  rc = Ad ? ks_mkdir_p(out) : KS_ENOMEM;
  char path[KS_SCENE_PATH_MAX + 256];
  if (!rc) rc = path_of(&sc, path, sizeof path, "solver", r->label);
  if (!rc) rc = run_solver(&c, &sc.states[0], sc.grid, path, Ts, As, r);
  const int n2 = 2 * ((3 * sc.grid / 4 + 1) / 2);
  if (!rc) rc = run_solver(&c, &sc.states[0], n2, NULL, Tc, Ac, NULL);
  if (!rc) {
    judge(&sc, Ts, As, Tc, Ac, Td, Tdse, Ad, Adse, nt, has_a2, sc.particles, bT, bA, r);
    res->compared = 1;
    res->pass = r->pass;
    r->T_dsmc = Td[nt - 1];
    r->T_dsmc_se = Tdse[nt - 1];
    r->a2_dsmc = has_a2 ? Ad[nt - 1] : NAN;
    r->a2_dsmc_se = has_a2 ? Adse[nt - 1] : NAN;
    const char *cols[] = {"t", "T_solver", "T_dsmc", "T_se", "z_T", "bound_T",
                          "a2_solver", "a2_dsmc", "a2_se", "z_a2", "bound_a2"};
    ks_tsv *f = NULL;
    char meta[KS_SCENE_PATH_MAX + 128];
    snprintf(meta, sizeof meta,
             "kinsolve compare %s: z = |solver - DSMC|/se; sigma = %g; finite-N allowance %g |T|/N, %g/N "
             "(N = %ld)",
             dsmc_path, sc.sigma, sc.finite_n_T, sc.finite_n_a2, sc.particles);
    rc = path_of(&sc, path, sizeof path, "compare", r->label);
    if (!rc) rc = ks_tsv_open(&f, path, has_a2 ? 11 : 6, cols, meta);
    for (int i = 0; !rc && i < nt; i++) {
      double row[11] = {c.t[i], Ts[i], Td[i], Tdse[i], Tdse[i] > 0 ? fabs(Ts[i] - Td[i]) / Tdse[i] : 0, bT[i],
                        As[i], Ad[i], Adse[i], Adse[i] > 0 ? fabs(As[i] - Ad[i]) / Adse[i] : 0, bA[i]};
      rc = ks_tsv_row(f, row);
    }
    if (!rc) rc = ks_tsv_finish(f, NULL);
    ks_tsv_free(&f);
  }
  free(Ad);
  free(mem);
  res->wall_total = ks_wall_seconds() - t_start;
  return rc;
}
