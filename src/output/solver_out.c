/* solver_out.c — files of the spectral solver of (3.5): grid snapshots
 * (also read back as initial data), radial averages, the run TSV written
 * row by row from the run driver's observer, and the progress line.  The
 * solver itself (src/core) writes nothing. */
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_solver.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int ks_snapshot_write(const char *path, const ks_solver *S, const ks_solver_state *st,
                      const char *header) {
  if (!path || !S || !st) return KS_EINVAL;
  return ks_snapshot_write_data(path, ks_solver_grid(S), ks_solver_phi(S), st, header);
}

int ks_snapshot_write_data(const char *path, const ks_grid *g, const double *Y, const ks_solver_state *st,
                           const char *header) {
  if (!path || !g || !Y || !st) return KS_EINVAL;
  const int d = g->dim, n = g->n;
  const char *names3[] = {"c_x", "c_y", "c_z", "phi"};
  const char *names2[] = {"c_x", "c_y", "phi"};
  char comment[2048];
  snprintf(comment, sizeof comment,
           "kinsolve snapshot: dim=%d n=%d L=%.17g s=%.17g t=%.17g Delta_star=%.17g%s%s", d, n,
           g->L, st->s, st->t, st->delta_star, header ? "\n" : "", header ? header : "");
  const size_t np = ks_grid_size(g);
  ks_tsv *t = NULL;
  int rc = ks_tsv_open(&t, path, d + 1, d == 3 ? names3 : names2, comment);
  if (rc) return rc;
  double row[4];
  for (size_t i = 0; i < np && !rc; i++) {
    size_t q = i;
    for (int b = d - 1; b >= 0; b--) {
      row[b] = ks_grid_coord(g, (int)(q % (size_t)n));
      q /= (size_t)n;
    }
    row[d] = Y[i];
    rc = ks_tsv_row(t, row);
  }
  if (!rc) rc = ks_tsv_finish(t, NULL);
  ks_tsv_free(&t);
  return rc;
}

int ks_radial_write(const char *path, const ks_solver *S, int nbins, double s, const char *header) {
  if (!path || !S || nbins < 1) return KS_EINVAL;
  double *r = malloc(sizeof(double) * 2 * (size_t)nbins);
  long *cnt = malloc(sizeof(long) * (size_t)nbins);
  int rc = (r && cnt) ? ks_solver_radial(S, nbins, r, r + nbins, cnt) : KS_ENOMEM;
  if (!rc) rc = ks_radial_write_data(path, ks_solver_grid(S)->L, nbins, r, r + nbins, cnt, s, header);
  free(r);
  free(cnt);
  return rc;
}

int ks_radial_write_data(const char *path, double L, int nbins, const double *r, const double *f,
                         const long *cnt, double s, const char *header) {
  if (!path || nbins < 1 || !r || !f || !cnt) return KS_EINVAL;
  const char *names[] = {"c", "phi_avg", "npoints"};
  ks_tsv *t = NULL;
  char comment[2048];
  snprintf(comment, sizeof comment, "angular average of phi over shells of width %.6g, s=%.17g%s%s",
           L / nbins, s, header ? "\n" : "", header ? header : "");
  int rc = ks_tsv_open(&t, path, 3, names, comment);
  for (int b = 0; b < nbins && !rc; b++) {
    double row[3] = {r[b], f[b], (double)cnt[b]};
    rc = ks_tsv_row(t, row);
  }
  if (!rc) rc = ks_tsv_finish(t, NULL);
  ks_tsv_free(&t);
  return rc;
}

int ks_snapshot_load(const ks_grid *g, const char *path, double *phi, char *msg, size_t msglen) {
  FILE *fp = fopen(path, "r");
  if (!fp) {
    if (msg) snprintf(msg, msglen, "init = file:%s: cannot open", path);
    return KS_EIO;
  }
  const int d = g->dim, n = g->n;
  const size_t np = ks_grid_size(g);
  char line[1024];
  int header = 0;
  size_t k = 0;
  int rc = KS_OK;
  double h = 2 * g->L / n;
  while (fgets(line, sizeof line, fp)) {
    if (line[0] == '#' || line[0] == '\n') continue;
    if (!header) {
      header = 1;
      continue;
    }
    if (k >= np) {
      rc = KS_EINVAL;
      if (msg) snprintf(msg, msglen, "'%s': more than %zu data rows", path, np);
      break;
    }
    double v[4] = {0, 0, 0, 0};
    char *p = line, *end;
    int j;
    for (j = 0; j <= d; j++) {
      v[j] = strtod(p, &end);
      if (end == p) break;
      p = end;
    }
    if (j <= d || !isfinite(v[d])) {
      rc = KS_EINVAL;
      if (msg) snprintf(msg, msglen, "'%s': row %zu: expected %d numbers", path, k + 1, d + 1);
      break;
    }
    size_t q = k;
    for (int b = d - 1; b >= 0; b--) {
      double c = ks_grid_coord(g, (int)(q % (size_t)n));
      q /= (size_t)n;
      if (fabs(v[b] - c) > 1e-6 * h) {
        rc = KS_EINVAL;
        if (msg)
          snprintf(msg, msglen,
                   "'%s': row %zu: coordinate %g does not match the grid (%g); use the same "
                   "grid n and L",
                   path, k + 1, v[b], c);
        break;
      }
    }
    if (rc) break;
    phi[k++] = v[d];
  }
  fclose(fp);
  if (!rc && k != np) {
    rc = KS_EINVAL;
    if (msg) snprintf(msg, msglen, "'%s': %zu data rows, expected %zu", path, k, np);
  }
  if (rc) return rc;
  ks_grid_moments mo;
  ks_grid_moments_of(g, phi, &mo);
  if (!(mo.mass > 0)) {
    if (msg) snprintf(msg, msglen, "'%s': mass %g is not positive", path, mo.mass);
    return KS_EINVAL;
  }
  double m2 = mo.m2 / mo.mass;
  double mom = sqrt(mo.mom[0] * mo.mom[0] + mo.mom[1] * mo.mom[1] + mo.mom[2] * mo.mom[2]) /
               mo.mass;
  if (fabs(m2 - 0.5 * d) > 1e-3 * 0.5 * d || mom > 1e-6) {
    if (msg)
      snprintf(msg, msglen,
               "'%s': <c^2> = %g and |<c>| = %g; scaled data need <c^2> = d/2 (within 0.1%%) "
               "and zero momentum",
               path, m2, mom);
    return KS_EINVAL;
  }
  return KS_OK;
}

int ks_solver_init_from(ks_solver *S, const ks_init *init, double T0, char *msg, size_t msglen) {
  if (!S || !init) return KS_EINVAL;
  if (msg && msglen) msg[0] = 0;
  int rc;
  if (init->kind == KS_INIT_FILE) {
    const ks_grid *g = ks_solver_grid(S);
    double *phi = malloc(ks_grid_size(g) * sizeof(double));
    rc = phi ? ks_snapshot_load(g, init->path, phi, msg, msglen) : KS_ENOMEM;
    if (!rc) rc = ks_solver_init_data(S, phi, T0);
    free(phi);
    if (rc && msg && !msg[0]) snprintf(msg, msglen, "%s", ks_solver_error(S));
  } else {
    rc = ks_solver_init(S, init, T0);
    if (rc && msg) snprintf(msg, msglen, "%s", ks_solver_error(S));
  }
  return rc;
}

/* ---- the run TSV ---------------------------------------------------------- */

static const char *const run_cols[KS_RUN_NCOLS] = {
    "t", "s", "T", "Delta_star", "a2", "a3", "zeta_star", "mass_err",
    "min_phi", "mom_err", "m2_err", "neg_mass", "tail_mass"};

struct ks_run_writer {
  ks_tsv *tsv;
  char dir[1100];
  char path[1200];
  char *header;
  int index;
  int nwritten;  /* rows written */
  int last_index; /* index of the last row written */
  double last_s;
  char failure[1500]; /* the snapshot that could not be written, and why */
};

int ks_run_writer_open(ks_run_writer **out, const char *dir, int index, const char *header) {
  if (!out || !dir) return KS_EINVAL;
  *out = NULL;
  ks_run_writer *w = calloc(1, sizeof *w);
  if (!w) return KS_ENOMEM;
  char name[64];
  snprintf(name, sizeof name, "run_%d.tsv", index);
  snprintf(w->dir, sizeof w->dir, "%s", dir);
  w->index = index;
  w->header = strdup(header ? header : "");
  int rc = w->header ? ks_path_join(w->path, sizeof w->path, dir, name) : KS_ENOMEM;
  if (!rc) rc = ks_tsv_open(&w->tsv, w->path, KS_RUN_NCOLS, run_cols, w->header);
  if (rc) {
    ks_run_writer_free(&w);
    return rc;
  }
  *out = w;
  return KS_OK;
}

const char *ks_run_writer_failure(const ks_run_writer *w) { return w && w->failure[0] ? w->failure : NULL; }

const char *ks_run_writer_path(const ks_run_writer *w) { return w ? w->path : ""; }

void ks_run_row(const ks_solver_state *st, double *row) {
  double v[KS_RUN_NCOLS] = {st->t,       st->s,       st->T,         st->delta_star,
                            st->a2,      st->a3,      st->zeta_star, st->mass_err,
                            st->min_phi, st->mom_err, st->m2_err,    st->neg_mass,
                            st->tail_mass};
  memcpy(row, v, sizeof v);
}

int ks_run_snapshot(const ks_solver *S, const ks_solver_state *st, const char *dir, int index,
                    const char *tag, const char *header) {
  char name[256], path[1300];
  snprintf(name, sizeof name, "snapshot_%d_%s.tsv", index, tag);
  if (ks_path_join(path, sizeof path, dir, name)) return KS_EINVAL;
  int rc = ks_snapshot_write(path, S, st, header);
  if (rc) return rc;
  snprintf(name, sizeof name, "radial_%d_%s.tsv", index, tag);
  if (ks_path_join(path, sizeof path, dir, name)) return KS_EINVAL;
  return ks_radial_write(path, S, ks_solver_grid(S)->n / 2, st->s, header);
}

int ks_run_writer_observe(const ks_solver *S, const ks_solver_sample *smp, void *user) {
  ks_run_writer *w = user;
  if (!w->nwritten || smp->index != w->last_index) { /* once per row, also with several snapshots */
    double row[KS_RUN_NCOLS];
    ks_run_row(smp->st, row);
    int rc = ks_tsv_row(w->tsv, row);
    if (rc) return rc;
    w->nwritten++;
    w->last_index = smp->index;
    w->last_s = smp->st->s;
  }
  if (smp->flags & KS_SAMPLE_SNAPSHOT) {
    char tag[32];
    snprintf(tag, sizeof tag, "t%g", smp->snap_time);
    int rc = ks_run_snapshot(S, smp->st, w->dir, w->index, tag, w->header);
    if (rc) { /* a requested file that cannot be written stops the run */
      snprintf(w->failure, sizeof w->failure, "cannot write the snapshot at %s in %.1200s: %s", tag, w->dir,
               rc == KS_ENOMEM ? "out of memory" : ks_io_error());
      return rc == KS_ENOMEM ? rc : KS_EIO;
    }
  }
  return KS_OK;
}

int ks_run_writer_finish(ks_run_writer *w, const ks_solver *S, const ks_solver_run_result *r,
                         double tail_warn, int final_snapshot) {
  if (!w || !w->tsv || !r) return KS_EINVAL;
  int rc;
  if (r->status) {
    if (!w->nwritten || r->fin.s > w->last_s) { /* the last successful step */
      double row[KS_RUN_NCOLS];
      ks_run_row(&r->fin, row);
      ks_tsv_row(w->tsv, row);
    }
    char why[160];
    if (r->status == KS_ESTOPPED) /* the stop path (e.g. SIGINT): the rows above are complete */
      snprintf(why, sizeof why, "interrupted at t = %.17g (s = %.17g)", r->fin.t, r->fin.s);
    rc = ks_tsv_finish(w->tsv, r->status == KS_ESTOPPED ? why
                               : S                      ? ks_solver_error(S)
                                                        : ks_strerror(r->status));
  } else {
    ks_tsv_comment(w->tsv, r->stop == KS_SOLVER_STEADY ? "stopped: steady state (|zeta| < tol)"
                           : r->stop == KS_SOLVER_SMAX ? "stopped: s_max"
                                                       : "stopped: last output time");
    if (r->tail_flag) {
      char line[160];
      snprintf(line, sizeof line, "warning: mass near the box edge reached %.2e (threshold %.1e)",
               r->tail_max, tail_warn);
      ks_tsv_comment(w->tsv, line);
    }
    rc = ks_tsv_finish(w->tsv, NULL);
  }
  ks_tsv_free(&w->tsv);
  if (final_snapshot && S) {
    int src = ks_run_snapshot(S, &r->fin, w->dir, w->index, "final", w->header);
    if (!rc) rc = src;
  }
  return rc;
}

void ks_run_writer_free(ks_run_writer **w) {
  if (!w || !*w) return;
  ks_tsv_free(&(*w)->tsv);
  free((*w)->header);
  free(*w);
  *w = NULL;
}

/* ---- progress line ---------------------------------------------------------- */

void ks_progress_init(ks_progress *p, const char *label, int enabled) {
  memset(p, 0, sizeof *p);
  snprintf(p->label, sizeof p->label, "%s", label ? label : "");
  p->enabled = enabled && isatty(2);
  p->last = -1e30;
}

void ks_progress_update(ks_progress *p, double elapsed, double fraction, const char *what) {
  if (!p->enabled || elapsed < KS_PROGRESS_AFTER || elapsed - p->last < 0.5) return;
  p->last = elapsed;
  char eta[32] = "?";
  if (fraction > 1e-3 && fraction <= 1) snprintf(eta, sizeof eta, "%.0f s", elapsed * (1 - fraction) / fraction);
#ifdef _OPENMP
#pragma omp critical(ks_progress)
#endif
  {
    fprintf(stderr, "\r%s%s%s, ETA %s      ", p->label, p->label[0] ? ": " : "", what, eta);
    fflush(stderr);
  }
  p->shown = 1;
}

void ks_progress_done(ks_progress *p) {
  if (p->shown) {
#ifdef _OPENMP
#pragma omp critical(ks_progress)
#endif
    fputs("\n", stderr);
  }
  p->shown = 0;
}

int ks_progress_observe(const ks_solver *S, const ks_solver_sample *smp, void *user) {
  (void)S;
  char what[96];
  snprintf(what, sizeof what, "s = %.4g, T = %.6g", smp->st->s, smp->st->T);
  ks_progress_update(user, smp->elapsed, smp->progress, what);
  return KS_OK;
}

int ks_observers_call(const ks_solver *S, const ks_solver_sample *smp, void *user) {
  const ks_observers *o = user;
  for (int i = 0; i < o->n; i++) {
    int rc = o->fn[i](S, smp, o->user[i]);
    if (rc) return rc;
  }
  return KS_OK;
}
