/* solver_run.c — the solver's one run driver (ks_solver_run): output rows
 * at fixed s spacing or at physical times, handed to an observer and kept
 * for the caller; the steady stop; the tail-mass watch; the decay rate
 * lambda of zeta(s) ~ exp(-lambda s) (the hydrodynamic mode, compared with
 * (3.22)/(3.24)) by one procedure (ks_solver_fit_lambda) and error
 * estimates of the steady values from the remaining relaxation,
 * X(inf) - X ~ -X'/lambda.  Writes nothing: files are the observer's.
 * Several runs (one solver each) may proceed in parallel. */
#include "solver_internal.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* --tol tables, cheapest row first; each row is the cheapest measured
 * configuration reaching its error, so the first row with err <= tol is the
 * cheapest that meets tol (test_solver_tol checks this against the TSVs).
 * 2D: data/bench/solver2d_dirset/solver2d_dirset.tsv, offset rows (the
 * default scene against solver_default/run.sh's N = 96 reference; max
 * relative T(t) error).  3D: data/bench/solver3d_conv/solver3d_conv.tsv
 * (the default 3D scene, 40 times in (0, 4], against an N = 64 reference;
 * 32 offset directions, lr_tol 1e-6). */
typedef struct {
  int n, dirs;
  double rtol, err;
} tol_row;

static const tol_row tol_2d[] = {
    {32, 12, 1e-6, 4.61e-4},
    {48, 16, 1e-7, 9.68e-7},
    {64, 16, 1e-8, 8.51e-8},
};

static const tol_row tol_3d[] = {
    {24, 32, 1e-7, 3.43e-3},
    {32, 32, 1e-7, 1.20e-3},
    {40, 32, 1e-6, 1.74e-4},
    {40, 32, 1e-7, 1.71e-4},
    {40, 32, 1e-8, 1.70e-4},
    {48, 32, 1e-7, 2.13e-5},
};

int ks_solver_config_for_tol(int dim, double tol, int *n, int *dirs, double *rtol, double *err) {
  if (!n || !dirs || !rtol || !(tol >= 1e-8 && tol <= 1e-2)) return KS_EINVAL;
  if (dim != 2 && dim != 3) return KS_EUNSUPPORTED;
  const tol_row *t = dim == 2 ? tol_2d : tol_3d;
  const int m = dim == 2 ? (int)(sizeof tol_2d / sizeof tol_2d[0]) : (int)(sizeof tol_3d / sizeof tol_3d[0]);
  for (int k = 0; k < m; k++)
    if (t[k].err <= tol) {
      *n = t[k].n;
      *dirs = t[k].dirs;
      *rtol = t[k].rtol;
      if (err) *err = t[k].err;
      return KS_OK;
    }
  if (dim == 3) return KS_EUNSUPPORTED; /* below the N = 48 row: not calibrated */
  *n = 96; /* the 2D reference configuration itself */
  *dirs = 32;
  *rtol = 1e-10;
  if (err) *err = 0.0;
  return KS_OK;
}

void ks_solver_run_options_default(ks_solver_run_options *o) {
  memset(o, 0, sizeof *o);
  o->ds = 2.0;
  o->tail_warn = KS_SOLVER_TAIL_WARN;
}

int ks_solver_run_options_check(const ks_solver_run_options *o, char *msg, size_t msglen) {
  char why[200] = "";
  if (!o) snprintf(why, sizeof why, "run options: NULL");
  else if (o->ntimes < 0) snprintf(why, sizeof why, "ntimes = %d: must be >= 0", o->ntimes);
  else if (o->ntimes > 0 && !o->times) snprintf(why, sizeof why, "times: NULL with ntimes = %d", o->ntimes);
  else if (o->ntimes == 0 && !(o->ds > 0 && isfinite(o->ds)))
    snprintf(why, sizeof why, "ds = %g: must be > 0", o->ds);
  else if (o->nsnaps < 0 || (o->nsnaps > 0 && !o->snaps))
    snprintf(why, sizeof why, "nsnaps = %d: needs snaps", o->nsnaps);
  else if (!(o->s_end >= 0)) snprintf(why, sizeof why, "s_end = %g: must be >= 0", o->s_end);
  else if (!(o->tail_warn >= 0)) snprintf(why, sizeof why, "tail_warn = %g: must be >= 0", o->tail_warn);
  for (int k = 0; !why[0] && o && k < o->ntimes; k++)
    if (!(o->times[k] > (k ? o->times[k - 1] : 0.0)) || !isfinite(o->times[k]))
      snprintf(why, sizeof why, "times[%d] = %g: times must be > 0 and increase", k, o->times[k]);
  for (int k = 1; !why[0] && o && k < o->nsnaps; k++)
    if (!(o->snaps[k] > o->snaps[k - 1]))
      snprintf(why, sizeof why, "snaps[%d] = %g: snapshot times must increase", k, o->snaps[k]);
  if (why[0]) {
    if (msg && msglen) snprintf(msg, msglen, "%s", why);
    return KS_EINVAL;
  }
  return KS_OK;
}

int ks_solver_fit_lambda(const ks_solver_state *rows, int n, double lam0, ks_lambda_fit *f) {
  if (!rows || !f || !(lam0 > 0)) return KS_EINVAL;
  f->lambda = f->err = NAN;
  f->zeta_floor = 0;
  f->first = f->last = -1;
  f->used = 0;
  double floor = 0;
  for (int i = 0; i < n; i++)
    if (rows[i].s >= 20.0 / lam0) floor = fmax(floor, fabs(rows[i].zeta));
  f->zeta_floor = floor;
  const double zhi = 1e-3 * lam0, zlo = fmax(300.0 * floor, 1e-14);
  int i0 = 0;
  /* |zeta|: the same on the cooling (zeta > 0) and the heating (zeta < 0) branch */
  while (i0 < n && !(fabs(rows[i0].zeta) > 0 && fabs(rows[i0].zeta) <= zhi)) i0++;
  int i1 = i0;
  while (i1 + 1 < n && fabs(rows[i1 + 1].zeta) >= zlo && fabs(rows[i1 + 1].zeta) <= zhi &&
         rows[i1 + 1].zeta * rows[i0].zeta > 0)
    i1++;
  const int k = i1 - i0 + 1;
  if (i0 >= n || k < 6) return KS_ECONV;
  double *x = malloc(sizeof(double) * 2 * (size_t)k);
  if (!x) return KS_ENOMEM;
  double *y = x + k;
  for (int i = 0; i < k; i++) {
    x[i] = rows[i0 + i].s;
    y[i] = rows[i0 + i].zeta;
  }
  double lam, se, la, lb, ea, eb;
  int used = 0;
  int rc = ks_solver_fit_decay(x, y, k, zlo, zhi, &lam, &se, &used);
  if (!rc) rc = ks_solver_fit_decay(x, y, k / 2, zlo, zhi, &la, &ea, NULL);
  if (!rc) rc = ks_solver_fit_decay(x + k / 2, y + k / 2, k - k / 2, zlo, zhi, &lb, &eb, NULL);
  free(x);
  if (rc) return KS_ECONV;
  f->lambda = lam;
  f->err = fmax(se, fabs(la - lb));
  f->first = i0;
  f->last = i1;
  f->used = used;
  return KS_OK;
}

int ks_solver_state_finite(const ks_solver_state *st) {
  const double v[] = {st->s, st->t, st->T, st->delta_star, st->zeta, st->zeta_star, st->a2, st->a3,
                      st->mass_err, st->mom_err, st->m2_err, st->min_phi, st->neg_mass, st->tail_mass};
  for (size_t i = 0; i < sizeof v / sizeof v[0]; i++)
    if (!isfinite(v[i])) return 0;
  return 1;
}

int ks_solver_rows_push(ks_solver_run_result *r, int *cap, const ks_solver_state *st) {
  if (r->nrows == *cap) {
    int nc = *cap ? 2 * *cap : 256;
    ks_solver_state *nr = realloc(r->rows, (size_t)nc * sizeof *nr);
    if (!nr) return KS_ENOMEM;
    r->rows = nr;
    *cap = nc;
  }
  r->rows[r->nrows++] = *st;
  return KS_OK;
}

void ks_solver_run_result_free(ks_solver_run_result *r) {
  if (!r) return;
  free(r->rows);
  r->rows = NULL;
  r->nrows = 0;
}

/* Fraction of the run done at a row. */
double ks_solver_run_progress(const ks_solver_run_options *o, double s_max, double steady_tol, double z0,
                              const ks_solver_state *st) {
  if (o->ntimes > 0) return fmin(1.0, st->t / o->times[o->ntimes - 1]);
  double end = o->s_end > 0 ? fmin(o->s_end, s_max) : s_max;
  double p = st->s / end;
  /* steady stop: ln|zeta| falls from its first value towards ln(steady_tol) */
  if (steady_tol > 0 && st->s > 0 && fabs(st->zeta) > 0 && z0 > 0) {
    double q = log(z0 / fabs(st->zeta)) / log(z0 / steady_tol);
    if (isfinite(q)) p = fmax(p, q);
  }
  return fmin(1.0, fmax(0.0, p));
}

int ks_solver_run_tail(ks_solver_run_result *r, const ks_solver_run_options *o, const ks_solver_state *st,
                       char *err, size_t errlen) {
  r->tail_max = fmax(r->tail_max, st->tail_mass);
  if (o->tail_warn > 0 && st->tail_mass > o->tail_warn && !r->tail_flag) {
    r->tail_flag = 1;
    if (o->strict) {
      snprintf(err, errlen,
               "tail_mass = %.2e at s = %.4g: exceeds tail_warn = %.1e; the box is too small "
               "for the tails (raise L or n)",
               st->tail_mass, st->s, o->tail_warn);
      return KS_EDOMAIN;
    }
  }
  return KS_OK;
}

int ks_solver_run_next(const ks_solver_run_result *r, const ks_solver_run_options *o, const ks_solver_state *st,
                       int *k, int *by_t, double *target) {
  if (r->stop != KS_SOLVER_REACHED) return 0;
  if (o->ntimes > 0 && *k >= o->ntimes) return 0;
  if (o->ntimes <= 0 && o->s_end > 0 && st->s >= o->s_end) return 0;
  *by_t = o->ntimes > 0;
  *target = *by_t ? o->times[(*k)++] : st->s + o->ds;
  return 1;
}

int ks_solver_run_snap(const ks_solver_run_options *o, const ks_solver_state *st, int *isnap, double *snap_time) {
  if (*isnap >= o->nsnaps || !(o->snaps[*isnap] <= st->t * (1 + 1e-12))) return 0;
  *snap_time = o->snaps[(*isnap)++];
  return 1;
}

void ks_solver_run_finish(ks_solver_run_result *r, const ks_solver_run_options *o, int rc,
                          const ks_solver_state *st) {
  r->fin = r->nrows ? (rc && st->s > r->rows[r->nrows - 1].s ? *st : r->rows[r->nrows - 1]) : *st;
  r->status = rc;
  if (o->lambda_ref > 0 && r->nrows >= 3) ks_solver_fit_lambda(r->rows, r->nrows, o->lambda_ref, &r->lambda);
  const double lam = r->lambda.lambda;
  if (r->nrows >= 2 && isfinite(lam) && lam > 0) {
    const ks_solver_state *a = &r->rows[r->nrows - 2], *b = &r->rows[r->nrows - 1];
    r->T_err = fabs(b->zeta) * b->T / lam;
    double da2 = (b->a2 - a->a2) / (b->s - a->s);
    if (isfinite(da2)) r->a2_err = fabs(da2) / lam;
  }
}

int ks_solver_run(ks_solver *S, const ks_solver_run_options *o, ks_solver_run_result *r) {
  if (!r) return KS_EINVAL;
  memset(r, 0, sizeof *r);
  r->lambda.lambda = r->lambda.err = NAN;
  r->T_err = r->a2_err = NAN;
  if (!S) return r->status = KS_EINVAL;
  char m[200];
  if (ks_solver_run_options_check(o, m, sizeof m)) {
    snprintf(S->err, sizeof S->err, "%s", m);
    return r->status = KS_EINVAL;
  }
  const double t0 = ks_wall_seconds();
  ks_solver_state st;
  memset(&st, 0, sizeof st);
  int isnap = 0, k = 0, cap = 0, rc = KS_OK;
  r->stop = KS_SOLVER_REACHED;
  S->z0 = 0;
  S->err[0] = 0;
  for (;;) {
    rc = ks_solver_get_state(S, &st);
    if (rc) {
      snprintf(S->err, sizeof S->err, "state evaluation failed at s = %.6g", S->s_cur);
      break;
    }
    if (r->nrows > 0 && st.s == r->rows[r->nrows - 1].s) break; /* nothing advanced (s_max) */
    if (r->nrows == 0) S->z0 = fabs(st.zeta);
    if (!ks_solver_state_finite(&st)) {
      snprintf(S->err, sizeof S->err, "non-finite values in the state at s = %.6g", st.s);
      rc = KS_ENUMERIC;
      break;
    }
    if ((rc = ks_solver_rows_push(r, &cap, &st)) != KS_OK) {
      snprintf(S->err, sizeof S->err, "out of memory for the output rows");
      break;
    }
    if (o->observer) {
      ks_solver_sample smp = {&st, r->nrows - 1, 0, NAN, N_VGetArrayPointer(S->y),
                              ks_solver_run_progress(o, S->o.s_max, S->o.steady_tol, S->z0, &st), ks_wall_seconds() - t0};
      int orc = KS_OK;
      int any = 0;
      while (ks_solver_run_snap(o, &st, &isnap, &smp.snap_time)) {
        smp.flags = KS_SAMPLE_SNAPSHOT;
        any = 1;
        if ((orc = o->observer(S, &smp, o->user)) != KS_OK) break;
      }
      if (!any && orc == KS_OK) orc = o->observer(S, &smp, o->user);
      if (orc != KS_OK) {
        rc = orc;
        if (!S->err[0]) snprintf(S->err, sizeof S->err, "the observer stopped the run (%s)", ks_strerror(rc));
        break;
      }
    }
    if ((rc = ks_solver_run_tail(r, o, &st, S->err, sizeof S->err)) != KS_OK) break;
    int by_t = 0;
    double target = 0;
    if (!ks_solver_run_next(r, o, &st, &k, &by_t, &target)) break;
    ks_solver_stop why;
    rc = by_t ? ks_solver_advance_t(S, target, &why) : ks_solver_advance_s(S, target, &why);
    if (rc) {
      /* the state stays at the last successful step: kept as the final state */
      char keep[sizeof S->err];
      memcpy(keep, S->err, sizeof keep);
      if (ks_solver_get_state(S, &st) != KS_OK) st = r->rows[r->nrows - 1];
      memcpy(S->err, keep, sizeof keep);
      break;
    }
    r->stop = why;
  }
  ks_solver_run_finish(r, o, rc, &st);
  ks_solver_get_stats(S, &r->stats);
  r->wall = ks_wall_seconds() - t0;
  return r->status;
}

void ks_solver_thread_split(int threads, int n, int *outer, int *inner) {
  if (threads < 1) threads = 1;
  if (n < 1) n = 1;
  *outer = n < threads ? n : threads;
  *inner = threads / *outer;
}
