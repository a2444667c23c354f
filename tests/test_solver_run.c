/* test_solver_run.c — the run driver and the layers' contracts (issue 13):
 * the observer sees exactly the rows the run returns and can stop it; the
 * lambda procedure recovers a known decay rate on synthetic rows, on both
 * branches; option checks name the field and value; the Sonine closed
 * forms need no workspace; the T stop (ks_solver_set_stop_T) lands where
 * an independent dense run's T(t) crosses T_stop, on both branches. */
#include "kinsolve/ks_solver.h"
#include "kinsolve/ks_sonine.h"
#include "ks_test.h"

#include <stdlib.h>
#include <string.h>

typedef struct {
  int calls, stop_at;
  double last_s;
} counter;

static int count_rows(const ks_solver *S, const ks_solver_sample *smp, void *user) {
  (void)S;
  counter *c = user;
  c->calls++;
  c->last_s = smp->st->s;
  if (!smp->phi) return KS_EINVAL;
  return c->stop_at > 0 && c->calls >= c->stop_at ? KS_ECONV : KS_OK;
}

int main(void) {
  ks_model m = ks_model_default();
  ks_grid g = {2, 24, ks_solver_default_L(2, 24)};
  ks_solver_options o;
  ks_solver_options_default(&g, &o);
  char msg[KS_MSG_MAX];
  KS_CHECK(ks_solver_options_check(&g, &m, &o, msg, sizeof msg) == KS_OK, "defaults valid: %s", msg);
  ks_grid bad = {2, 7, 5.0};
  KS_CHECK(ks_solver_options_check(&bad, &m, &o, msg, sizeof msg) == KS_EINVAL && !strncmp(msg, "grid.n = 7:", 11),
           "odd grid: '%s'", msg);
  ks_model ma = m;
  ma.alpha = 1.5;
  KS_CHECK(ks_solver_options_check(&g, &ma, &o, msg, sizeof msg) == KS_EINVAL &&
               !strcmp(msg, "alpha = 1.5: must be 0 < alpha <= 1"),
           "alpha: '%s'", msg);
  KS_CHECK(strstr(msg, "--") == NULL, "no CLI flag in '%s'", msg);

  /* observer = returned rows; rows every ds to s_end */
  ks_solver *S = NULL;
  KS_CHECK(ks_solver_create(&g, &m, &o, &S) == KS_OK, "create");
  ks_init gauss = {.kind = KS_INIT_GAUSS};
  KS_CHECK(ks_solver_init(S, &gauss, 10.0) == KS_OK, "init: %s", ks_solver_error(S));
  ks_init file = {.kind = KS_INIT_FILE};
  KS_CHECK(ks_solver_init(S, &file, 10.0) == KS_EINVAL, "file data are the caller's");
  KS_CHECK(ks_solver_init(S, &gauss, 10.0) == KS_OK, "init again");
  counter c = {0, 0, 0};
  ks_solver_run_options ro;
  ks_solver_run_options_default(&ro);
  ro.ds = 0.5;
  ro.s_end = 2.0;
  ro.observer = count_rows;
  ro.user = &c;
  ks_solver_run_result rr;
  KS_CHECK(ks_solver_run(S, &ro, &rr) == KS_OK, "run: %s", ks_solver_error(S));
  KS_CHECK(rr.nrows == 5 && c.calls == rr.nrows, "rows %d, observer calls %d (want 5)", rr.nrows, c.calls);
  KS_CHECK(rr.nrows > 0 && rr.rows[rr.nrows - 1].s == c.last_s && rr.fin.s == c.last_s, "last row s");
  ks_solver_run_result_free(&rr);
  /* the observer stops the run with its status */
  c.calls = 0;
  c.stop_at = 2;
  ro.s_end = 4.0;
  KS_CHECK(ks_solver_run(S, &ro, &rr) == KS_ECONV && rr.nrows == 2, "observer stop: rows %d", rr.nrows);
  ks_solver_run_result_free(&rr);
  ro.ds = -1;
  KS_CHECK(ks_solver_run(S, &ro, &rr) == KS_EINVAL && !strncmp(ks_solver_error(S), "ds = -1", 7),
           "bad run options: '%s'", ks_solver_error(S));
  ks_solver_run_result_free(&rr);
  ks_solver_free(&S);

  /* T stop: a run stopped at T_stop against the crossing of a dense run
   * without the stop (rows every 1e-3 in t, linear interpolation of T: the
   * difference is the interpolation error, ~ dt^2 |T''| / (8 |T'|), 1e-7 in
   * t here, and CVODE's rtol 1e-8); tolerance 1e-6.  Cooling from 40 and
   * heating from 5 towards T_st ~ 21. */
  for (int br = 0; br < 2; br++) {
    const double T0 = br ? 5.0 : 40.0, Tstop = br ? 12.0 : 30.0;
    KS_CHECK(ks_solver_create(&g, &m, &o, &S) == KS_OK, "create");
    KS_CHECK(ks_solver_init(S, &gauss, T0) == KS_OK, "init");
    ks_solver_run_options rs;
    ks_solver_run_options_default(&rs);
    double tt[2000];
    for (int i = 0; i < 2000; i++) tt[i] = 1e-3 * (i + 1);
    rs.times = tt;
    rs.ntimes = 2000;
    KS_CHECK(ks_solver_run(S, &rs, &rr) == KS_OK, "dense run: %s", ks_solver_error(S));
    double tc = NAN;
    for (int i = 1; i < rr.nrows; i++) {
      const double a = rr.rows[i - 1].T - Tstop, b = rr.rows[i].T - Tstop;
      if (a * b <= 0 && a != b) {
        tc = rr.rows[i - 1].t + a / (a - b) * (rr.rows[i].t - rr.rows[i - 1].t);
        break;
      }
    }
    ks_solver_run_result_free(&rr);
    KS_CHECK(ks_solver_init(S, &gauss, T0) == KS_OK, "init");
    KS_CHECK(ks_solver_set_stop_T(S, Tstop) == KS_OK, "set stop");
    KS_CHECK(ks_solver_set_stop_T(S, -1) == KS_EINVAL && strstr(ks_solver_error(S), "T_stop = -1"), "bad T_stop");
    rs.times = tt + 1999;
    rs.ntimes = 1;
    KS_CHECK(ks_solver_run(S, &rs, &rr) == KS_OK && rr.stop == KS_SOLVER_TSTOP, "stop run: %s (stop %d)",
             ks_solver_error(S), (int)rr.stop);
    KS_CHECK_CLOSE(br ? "T stop (heating): T" : "T stop (cooling): T", rr.fin.T, Tstop, 1e-12 * Tstop);
    KS_CHECK_CLOSE(br ? "T stop (heating): t" : "T stop (cooling): t", rr.fin.t, tc, 1e-6);
    ks_solver_run_result_free(&rr);
    ks_solver_free(&S);
  }

  /* lambda procedure on synthetic rows: zeta = +-A e^{-lambda s} above a floor */
  const double lam = 0.3, lam_ref = 0.31;
  const int n = 400;
  ks_solver_state *rows = calloc(n, sizeof *rows);
  for (int sign = -1; sign <= 1; sign += 2) {
    for (int i = 0; i < n; i++) {
      rows[i].s = 0.25 * i;
      double z = 0.5 * exp(-lam * rows[i].s);
      rows[i].zeta = sign * (z > 1e-9 ? z : 1e-9 * (1 + 0.1 * (i % 3)));
    }
    ks_lambda_fit f;
    KS_CHECK(ks_solver_fit_lambda(rows, n, lam_ref, &f) == KS_OK, "fit (sign %d)", sign);
    KS_CHECK_CLOSE(sign > 0 ? "lambda, cooling branch" : "lambda, heating branch", f.lambda, lam, 1e-12);
    KS_CHECK(f.used >= 6 && f.zeta_floor > 0, "window %d rows, floor %g", f.used, f.zeta_floor);
  }
  free(rows);

  /* closed forms without a workspace: B0 of (A3) and (3.14) = pref (A0 + A1 a2)/(d+2) */
  double A0, A1, B0, B1;
  ks_sonine_coeffs(0.8, 0.2, 2, &A0, &A1, &B0, &B1);
  KS_CHECK(B0 == ks_sonine_B0(0.8, 0.2, 2) && A0 == ks_sonine_A0(0.8, 0.2, 2) && A1 == ks_sonine_A1(0.8, 0.2, 2) &&
               B1 == ks_sonine_B1(0.8, 0.2, 2),
           "coefficient functions");
  KS_CHECK_CLOSE("zeta* (3.14) vs (A1)-(A2)", ks_sonine_zeta(0.8, 0.2, 2, 0.03),
                 ks_zeta_prefactor(2) * (A0 + A1 * 0.03) / 4.0, 1e-14);
  KS_TEST_DONE();
}
