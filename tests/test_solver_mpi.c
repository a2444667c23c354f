/* test_solver_mpi.c — run under mpirun -np 2 (tests/mpi.cmake): the
 * distributed 3D solver (ks_solver_mpi.h: CVODE on N_Vector_Parallel,
 * FFTW-MPI drift, moments by MPI_Allreduce) against the serial solver
 * (ks_solver.h) at N = 24, alpha = 0.8, from an anisotropic Gaussian at
 * T0 = 3 (cooling; its reflection group), default 3D options.
 *  1. One right-hand side at the initial state, against ks_solver_rhs:
 *     max|F_mpi - F_ser| / max|F_ser| <= 1e-10 and d(Delta*)/ds to 1e-10
 *     relative.  Reason: the same formulas; only the summation order (FFTs,
 *     rank sums) and the 4x4 solve (LU against elimination) differ, and the
 *     moment fixes subtract sums of O(1) terms: round-off times ~1e3.
 *  2. A whole run to s = 3 (T falls by about 2x): T and a2 at s = 1, 2, 3
 *     agree within 10 rtol (rtol = 1e-7 the 3D default), relative in T and
 *     absolute in a2.  Reason: both integrate the same ODE to the CVODE
 *     tolerance; they take different steps (a simpler preconditioner here),
 *     so each is within ~rtol of the exact solution in its error norm, and
 *     the difference is bounded by a few rtol.  (Measured at s = 1: 1.5e-7
 *     in T at rtol 1e-7, 4.3e-9 at rtol 1e-9: integration error.)
 * Optional arguments: rtol, the number of output points and the grid N
 * (mpi_solver_np2_n32 runs N = 32 to s = 1). */
#include "kinsolve/ks_par.h"
#include "kinsolve/ks_solver_mpi.h"

#include "ks_test.h"

#include <stdlib.h>
#include <string.h>

int main(int argc, char **argv) {
  if (ks_par_init(&argc, &argv) != 0) return 3;
  const int me = ks_par_rank();
  const int n = argc > 3 ? atoi(argv[3]) : 24;
  ks_grid g = {3, n, ks_solver_default_L(3, n)};
  ks_model m = ks_model_default();
  m.dim = 3;
  m.alpha = 0.8;
  ks_solver_options o;
  ks_solver_options_default(&g, &o);
  if (argc > 1) o.rtol = atof(argv[1]); /* optional: a tighter tolerance, to see the difference shrink */
  ks_init init;
  char msg[128];
  ks_solver *S = NULL;
  if (ks_init_parse("bigauss:1.4,1.0,0.6", 3, &init, msg, sizeof msg) || ks_solver_create(&g, &m, &o, &S) ||
      ks_solver_init(S, &init, 3.0))
    return ks_par_finish(3);
  int grp = 0;
  ks_collision_symmetry(ks_solver_collision(S), &grp, NULL, NULL);
  o.collision.symmetry = grp;
  ks_solver_mpi *P = NULL;
  KS_CHECK(ks_solver_mpi_create(&g, &m, &o, MPI_COMM_WORLD, &P) == KS_OK, "mpi create");
  if (!P) return ks_par_finish(1);
  ptrdiff_t n0 = 0, x0 = 0;
  ks_solver_mpi_slab(P, &n0, &x0);
  const size_t tot = ks_grid_size(&g), plane = (size_t)g.n * g.n, off = (size_t)x0 * plane, ns = (size_t)n0 * plane;
  ks_solver_state st;
  ks_solver_get_state(S, &st);
  const double *phi = ks_solver_phi(S);
  double *Fs = malloc(sizeof(double) * (tot + 1)), *Fm = malloc(sizeof(double) * (ns ? ns : 1));
  double *phi0 = malloc(sizeof(double) * tot);
  if (!Fs || !Fm || !phi0) return ks_par_finish(3);
  memcpy(phi0, phi, sizeof(double) * tot);
  /* 1. one right-hand side */
  double dD = 0;
  KS_CHECK(ks_solver_rhs(S, phi0, st.delta_star, -1.0, NULL, Fs) == KS_OK, "serial rhs");
  KS_CHECK(ks_solver_mpi_rhs(P, phi0 + off, st.delta_star, Fm, &dD) == KS_OK, "mpi rhs");
  double dl = 0, fl = 0, dmax = 0, fmx = 0;
  for (size_t i = 0; i < ns; i++) dl = fmax(dl, fabs(Fm[i] - Fs[off + i]));
  for (size_t i = 0; i < tot; i++) fl = fmax(fl, fabs(Fs[i]));
  MPI_Allreduce(&dl, &dmax, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  fmx = fl;
  if (me == 0) {
    KS_CHECK_CLOSE("rhs max|F_mpi - F_ser| / max|F_ser|", dmax / fmx, 0.0, 1e-10);
    KS_CHECK_CLOSE("rhs dDelta*/ds (relative)", dD / Fs[tot], 1.0, 1e-10);
  }
  /* 2. a whole run */
  KS_CHECK(ks_solver_mpi_set_state(P, phi0 + off, st.delta_star) == KS_OK, "mpi set state");
  const double tol = 10 * o.rtol;
  const int kmax = argc > 2 ? atoi(argv[2]) : 3; /* optional: fewer output points */
  for (int k = 1; k <= kmax; k++) {
    ks_solver_stop why;
    ks_solver_state a, b;
    KS_CHECK(ks_solver_advance_s(S, k, &why) == KS_OK, "serial advance to s = %d", k);
    KS_CHECK(ks_solver_mpi_advance_s(P, k) == KS_OK, "mpi advance to s = %d: %s", k, ks_solver_mpi_error(P));
    ks_solver_get_state(S, &a);
    ks_solver_mpi_get_state(P, &b);
    if (me == 0) {
      char what[96];
      printf("s = %d: T serial %.12g mpi %.12g, a2 serial %.10g mpi %.10g, mass - 1 serial %.3g mpi %.3g\n", k,
             a.T, b.T, a.a2, b.a2, a.mass_err, b.mass_err);
      snprintf(what, sizeof what, "T(s = %d) relative", k);
      KS_CHECK_CLOSE(what, b.T / a.T, 1.0, tol);
      snprintf(what, sizeof what, "a2(s = %d)", k);
      KS_CHECK_CLOSE(what, b.a2, a.a2, tol);
    }
  }
  long steps = 0, nrhs = 0;
  ks_solver_mpi_counts(P, &steps, &nrhs);
  ks_solver_stats ss;
  ks_solver_get_stats(S, &ss);
  if (me == 0)
    printf("serial: %ld steps, %ld rhs; distributed (%d ranks): %ld steps, %ld rhs\n", ss.steps, ss.rhs_evals,
           ks_par_size(), steps, nrhs);
  ks_solver_mpi_free(&P);
  ks_solver_free(&S);
  free(Fs);
  free(Fm);
  free(phi0);
  int fails = ks_test_failures, all = 0;
  MPI_Allreduce(&fails, &all, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  if (me == 0) printf("%s\n", all ? "FAILED" : "PASSED");
  snprintf(msg, sizeof msg, "%d failed checks", all);
  return ks_par_finish(ks_par_agree(all ? 1 : 0, msg, sizeof msg, NULL));
}
