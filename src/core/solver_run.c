/* solver_run.c — one relaxation run of the solver (ks_solver_run): output
 * rows at fixed s spacing or at physical times, snapshots, the steady stop,
 * the fit of the late-time decay zeta(s) ~ exp(-lambda s) (the hydrodynamic
 * mode, compared with (3.22)/(3.24)) and error estimates of the steady
 * values from the remaining relaxation, X(inf) - X ~ -X'/lambda.
 * The run works on an existing solver, so several runs (one solver each,
 * all created from one thread) may proceed in parallel. */
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_solver.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static const char *const cols[KS_SOLVER_RUN_NCOLS] = {
    "t", "s", "T", "Delta_star", "a2", "a3", "zeta_star", "mass_err",
    "min_phi", "mom_err", "m2_err", "neg_mass", "tail_mass"};

static void row_of(const ks_solver_state *st, double *row) {
  double v[KS_SOLVER_RUN_NCOLS] = {st->t,       st->s,       st->T,         st->delta_star,
                                   st->a2,      st->a3,      st->zeta_star, st->mass_err,
                                   st->min_phi, st->mom_err, st->m2_err,    st->neg_mass,
                                   st->tail_mass};
  memcpy(row, v, sizeof v);
}

/* Measured on the default scene with data/bench/solver_default/run.sh's
 * reference (max relative T(t) error over both runs); each row is also
 * faster than the next (median wall 0.79, 2.36, 4.67 s).  N = 40 with 12
 * directions (6.4e-6) was dropped: it took 4.3 s, more than N = 48. */
static const struct {
  int n, dirs;
  double rtol, err;
} tol_table[] = {
    {32, 12, 1e-6, 2.9e-4},
    {48, 16, 1e-7, 6.8e-7},
    {64, 16, 1e-8, 6.5e-8},
};

int ks_solver_config_for_tol(int dim, double tol, int *n, int *dirs, double *rtol, double *err) {
  if (!n || !dirs || !rtol || !(tol >= 1e-8 && tol <= 1e-2)) return KS_EINVAL;
  if (dim != 2) return KS_EUNSUPPORTED;
  const int m = (int)(sizeof tol_table / sizeof tol_table[0]);
  for (int k = 0; k < m; k++)
    if (tol_table[k].err <= tol) {
      *n = tol_table[k].n;
      *dirs = tol_table[k].dirs;
      *rtol = tol_table[k].rtol;
      if (err) *err = tol_table[k].err;
      return KS_OK;
    }
  *n = 96; /* the reference configuration itself */
  *dirs = 32;
  *rtol = 1e-10;
  if (err) *err = 0.0;
  return KS_OK;
}

void ks_solver_run_options_default(ks_solver_run_options *o) {
  memset(o, 0, sizeof *o);
  o->ds = 2.0;
  o->fit_lo = 1e-8;
  o->fit_hi = 1e-3;
  o->tail_warn = KS_SOLVER_TAIL_WARN;
}

static int snapshot(ks_solver *S, const ks_solver_run_options *o, const char *tag) {
  char name[256], path[1300];
  snprintf(name, sizeof name, "snapshot_%d_%s.tsv", o->index, tag);
  if (ks_path_join(path, sizeof path, o->out_dir, name)) return KS_EINVAL;
  int rc = ks_solver_write_snapshot(S, path);
  if (rc) return rc;
  snprintf(name, sizeof name, "radial_%d_%s.tsv", o->index, tag);
  if (ks_path_join(path, sizeof path, o->out_dir, name)) return KS_EINVAL;
  return ks_solver_write_radial(S, path, ks_solver_grid(S)->n / 2);
}

typedef struct {
  double *s, *z, *a;
  int n, cap;
} history;

static int hist_push(history *h, double s, double z, double a) {
  if (h->n == h->cap) {
    int cap = h->cap ? 2 * h->cap : 1024;
    double *ns = realloc(h->s, cap * sizeof(double));
    if (ns) h->s = ns;
    double *nz = realloc(h->z, cap * sizeof(double));
    if (nz) h->z = nz;
    double *na = realloc(h->a, cap * sizeof(double));
    if (na) h->a = na;
    if (!ns || !nz || !na) return KS_ENOMEM;
    h->cap = cap;
  }
  h->s[h->n] = s;
  h->z[h->n] = z;
  h->a[h->n++] = a;
  return KS_OK;
}

int ks_solver_run(ks_solver *S, const ks_solver_run_options *o, ks_solver_run_result *r) {
  if (!S || !o || !r || !o->out_dir || (o->ntimes > 0 && !o->times) ||
      (o->ntimes <= 0 && !(o->ds > 0)))
    return KS_EINVAL;
  double t0 = ks_wall_seconds();
  memset(r, 0, sizeof *r);
  r->lambda = r->lambda_err = r->T_err = r->a2_err = NAN;
  char name[64];
  snprintf(name, sizeof name, "run_%d.tsv", o->index);
  if (ks_path_join(r->tsv, sizeof r->tsv, o->out_dir, name)) return KS_EINVAL;
  ks_tsv *tsv = NULL;
  int rc = ks_tsv_open(&tsv, r->tsv, KS_SOLVER_RUN_NCOLS, cols, o->comment);
  if (rc) {
    snprintf(r->reason, sizeof r->reason, "cannot write %s", r->tsv);
    return r->status = rc;
  }
  history h = {0};
  ks_solver_state st;
  double row[KS_SOLVER_RUN_NCOLS];
  int isnap = 0, k = 0;
  const char *fail = NULL;
  r->stop = KS_SOLVER_REACHED;
  for (;;) {
    rc = ks_solver_get_state(S, &st);
    if (rc) {
      fail = "state evaluation failed";
      break;
    }
    if (h.n > 0 && st.s == h.s[h.n - 1]) break; /* nothing advanced (s_max) */
    row_of(&st, row);
    if ((rc = ks_tsv_row(tsv, row)) != KS_OK) {
      fail = "non-finite values in the state";
      break;
    }
    if ((rc = hist_push(&h, st.s, st.zeta, st.a2)) != KS_OK) {
      fail = "out of memory";
      break;
    }
    r->tail_max = fmax(r->tail_max, st.tail_mass);
    if (o->tail_warn > 0 && st.tail_mass > o->tail_warn && !r->tail_flag) {
      r->tail_flag = 1;
      if (o->strict) {
        snprintf(r->reason, sizeof r->reason,
                 "mass %.2e near the box edge exceeds %.1e at s = %.4g: the box is too small "
                 "for the tails (raise --L or --grid)",
                 st.tail_mass, o->tail_warn, st.s);
        fail = r->reason;
        rc = KS_EDOMAIN;
        break;
      }
    }
    while (isnap < o->nsnaps && o->snaps[isnap] <= st.t * (1 + 1e-12)) {
      char tag[32];
      snprintf(tag, sizeof tag, "t%g", o->snaps[isnap]);
      snapshot(S, o, tag);
      isnap++;
    }
    if (r->stop != KS_SOLVER_REACHED) break;
    if (o->ntimes > 0 && k >= o->ntimes) break;
    ks_solver_stop why;
    int by_t = o->ntimes > 0;
    double target = by_t ? o->times[k++] : st.s + o->ds;
    rc = by_t ? ks_solver_advance_t(S, target, &why) : ks_solver_advance_s(S, target, &why);
    if (rc) {
      fail = ks_solver_error(S);
      /* keep the state at the last successful step */
      if (ks_solver_get_state(S, &st) == KS_OK && st.s > h.s[h.n - 1]) {
        row_of(&st, row);
        ks_tsv_row(tsv, row);
      }
      break;
    }
    r->stop = why;
  }
  r->fin = st;
  ks_solver_get_stats(S, &r->stats);
  if (fail) {
    if (fail != r->reason) snprintf(r->reason, sizeof r->reason, "%s", fail);
    r->status = rc ? rc : KS_ENUMERIC;
    ks_tsv_finish(tsv, r->reason);
  } else {
    const char *why = r->stop == KS_SOLVER_STEADY ? "stopped: steady state (|zeta| < tol)"
                      : r->stop == KS_SOLVER_SMAX ? "stopped: s_max"
                                                  : "stopped: last output time";
    ks_tsv_comment(tsv, why);
    if (r->tail_flag) {
      char w[160];
      snprintf(w, sizeof w, "warning: mass near the box edge reached %.2e (threshold %.1e)",
               r->tail_max, o->tail_warn);
      ks_tsv_comment(tsv, w);
    }
    rc = ks_tsv_finish(tsv, NULL);
    if (rc) snprintf(r->reason, sizeof r->reason, "cannot publish %s", r->tsv);
    r->status = rc;
  }
  ks_tsv_free(&tsv);
  if (!o->no_final_snapshot) snapshot(S, o, "final");
  if (o->fit_hi > o->fit_lo && h.n >= 3 &&
      ks_solver_fit_decay(h.s, h.z, h.n, o->fit_lo, o->fit_hi, &r->lambda, &r->lambda_err,
                          &r->lambda_used) != KS_OK)
    r->lambda = r->lambda_err = NAN;
  if (h.n >= 2 && isfinite(r->lambda) && r->lambda > 0) {
    r->T_err = fabs(st.zeta) * st.T / r->lambda;
    double da2 = (h.a[h.n - 1] - h.a[h.n - 2]) / (h.s[h.n - 1] - h.s[h.n - 2]);
    if (isfinite(da2)) r->a2_err = fabs(da2) / r->lambda;
  }
  free(h.s);
  free(h.z);
  free(h.a);
  r->wall = ks_wall_seconds() - t0;
  return r->status;
}
