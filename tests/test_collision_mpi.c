/* test_collision_mpi.c — run under mpirun -np 2 and -np 3 (tests/mpi.cmake):
 * one apply of the distributed 3D collision operator (ks_collision_mpi.h,
 * FFTW-MPI slabs) at N = 32 against the serial operator (ks_collision.h) on
 * the same grid, options and state: alpha = 0.8 (low-rank SVD terms),
 * Delta* = 0.3 (phase shifts), a non-Gaussian state (half a Sonine state
 * with a2 = 0.1, half an anisotropic Gaussian), evaluated
 *   - with its reflection group (one direction per orbit; the average over the
 *     group across slabs), and
 *   - tilted by 1 + 0.3 tanh(0.7 c_x - 0.4 c_y + 0.2 c_z), which has no
 *     symmetry, with the full operator (every direction),
 * each with both splits (KS_MPI_SLABS: FFTW-MPI transforms; KS_MPI_ITEMS:
 * the gain items over the ranks).
 * Asserted: max |J_mpi - J_serial| / max |J_serial| <= 1e-12 and the same
 * moments of J (mass, momentum, M2, M4).  Tolerance: the two compute the
 * same sums with the same tables; only the summation order differs (the
 * distributed FFTs' algorithms, the ranks' partial sums of the correction),
 * so the difference is round-off, ~1e-15 relative; 1e-12 leaves a margin of
 * the number of terms.  With 3 ranks the 32 planes split unevenly (checked). */
#include "kinsolve/ks_collision_mpi.h"
#include "kinsolve/ks_par.h"

#include "ks_test.h"

#include <fftw3.h>
#include <stdlib.h>
#include <string.h>

static int run_case(const ks_grid *g, const ks_model *m, const double *phi, int sym, int split,
                    const char *name) {
  const size_t tot = ks_grid_size(g), plane = (size_t)g->n * g->n;
  int P = ks_par_size(), me = ks_par_rank();
  ks_collision_options o;
  ks_collision_options_default(g, &o);
  o.n_dirs = 32;
  o.symmetry = sym;
  o.fftw_flags = FFTW_ESTIMATE;
  ks_collision *ser = NULL;
  ks_collision_mpi *dis = NULL;
  double *Js = malloc(sizeof(double) * tot), *Jg = malloc(sizeof(double) * tot);
  int *cnt = malloc(sizeof(int) * P), *dsp = malloc(sizeof(int) * P);
  if (!Js || !Jg || !cnt || !dsp) return 1;
  KS_CHECK(ks_collision_create(g, m, &o, &ser) == KS_OK, "%s: serial create", name);
  KS_CHECK(ks_collision_mpi_create(g, m, &o, MPI_COMM_WORLD, split, &dis) == KS_OK, "%s: mpi create", name);
  if (!ser || !dis) return 1;
  KS_CHECK(ks_collision_apply(ser, phi, 0.3, Js) == KS_OK, "%s: serial apply", name);
  ptrdiff_t n0 = 0, x0 = 0;
  ks_collision_mpi_slab(dis, &n0, &x0);
  double *Jl = malloc(sizeof(double) * (n0 ? (size_t)n0 * plane : 1));
  KS_CHECK(ks_collision_mpi_apply(dis, phi + (size_t)x0 * plane, 0.3, Jl) == KS_OK, "%s: mpi apply", name);
  int c = (int)(n0 * (ptrdiff_t)plane);
  MPI_Allgather(&c, 1, MPI_INT, cnt, 1, MPI_INT, MPI_COMM_WORLD);
  int nmin = cnt[0], nmax = cnt[0];
  for (int r = 0, s = 0; r < P; r++) {
    dsp[r] = s;
    s += cnt[r];
    nmin = cnt[r] < nmin ? cnt[r] : nmin;
    nmax = cnt[r] > nmax ? cnt[r] : nmax;
  }
  MPI_Allgatherv(Jl, c, MPI_DOUBLE, Jg, cnt, dsp, MPI_DOUBLE, MPI_COMM_WORLD);
  double dmax = 0, jmax = 0;
  for (size_t k = 0; k < tot; k++) {
    dmax = fmax(dmax, fabs(Jg[k] - Js[k]));
    jmax = fmax(jmax, fabs(Js[k]));
  }
  int grp = 0, fund = 0;
  ks_collision_mpi_symmetry(dis, &grp, NULL, &fund);
  ks_grid_moments ms, mg;
  ks_grid_moments_of(g, Js, &ms);
  ks_grid_moments_of(g, Jg, &mg);
  if (me == 0) {
    printf("%s: %d ranks, slabs of %d to %d planes, symmetry %s, %d directions evaluated\n", name, P,
           nmin / (int)plane, nmax / (int)plane, ks_symmetry_name(grp), fund);
    char what[128];
    snprintf(what, sizeof what, "%s max|J_mpi - J_ser| / max|J_ser|", name);
    KS_CHECK_CLOSE(what, dmax / jmax, 0.0, 1e-12);
    snprintf(what, sizeof what, "%s M2 (relative)", name);
    KS_CHECK_CLOSE(what, mg.m2 / ms.m2, 1.0, 1e-12);
    snprintf(what, sizeof what, "%s M4 (relative)", name);
    KS_CHECK_CLOSE(what, mg.m4 / ms.m4, 1.0, 1e-12);
    /* mass and momentum are round-off after the correction in both: compare to 1e-12 of |M2| */
    snprintf(what, sizeof what, "%s mass", name);
    KS_CHECK_CLOSE(what, mg.mass, ms.mass, 1e-12 * fabs(ms.m2));
    for (int a = 0; a < 3; a++) {
      snprintf(what, sizeof what, "%s momentum %c", name, "xyz"[a]);
      KS_CHECK_CLOSE(what, mg.mom[a], ms.mom[a], 1e-12 * fabs(ms.m2));
    }
    KS_CHECK(grp == sym, "%s: group in use %d, asked %d", name, grp, sym);
    if (P == 3) KS_CHECK(nmin != nmax, "%s: 3 ranks should give uneven slabs (%d, %d)", name, nmin, nmax);
  }
  ks_collision_free(&ser);
  ks_collision_mpi_free(&dis);
  free(Js);
  free(Jg);
  free(Jl);
  free(cnt);
  free(dsp);
  return 0;
}

int main(int argc, char **argv) {
  if (ks_par_init(&argc, &argv) != 0) return 3;
  ks_grid g = {3, 32, ks_grid_default_L(3, 32)};
  ks_model m = ks_model_default();
  m.dim = 3;
  m.alpha = 0.8;
  const size_t tot = ks_grid_size(&g);
  double *phi = malloc(sizeof(double) * tot), *p2 = malloc(sizeof(double) * tot);
  ks_init a, b;
  char msg[128];
  if (!phi || !p2 || ks_init_parse("sonine:0.1", 3, &a, msg, sizeof msg) ||
      ks_init_parse("bigauss:1.4,1.0,0.6", 3, &b, msg, sizeof msg) || ks_grid_fill_init(&g, &a, phi) ||
      ks_grid_fill_init(&g, &b, p2))
    return ks_par_finish(3);
  for (size_t k = 0; k < tot; k++) phi[k] = 0.5 * (phi[k] + p2[k]);
  int rc = run_case(&g, &m, phi, KS_SYM_REFLECT, KS_MPI_SLABS, "slabs reflect");
  if (!rc) rc = run_case(&g, &m, phi, KS_SYM_REFLECT, KS_MPI_ITEMS, "items reflect");
  const int n = g.n;
  for (int i = 0; i < n; i++)
    for (int j = 0; j < n; j++)
      for (int k = 0; k < n; k++) {
        double cx = ks_grid_coord(&g, i), cy = ks_grid_coord(&g, j), cz = ks_grid_coord(&g, k);
        phi[((size_t)i * n + j) * n + k] *= 1.0 + 0.3 * tanh(0.7 * cx - 0.4 * cy + 0.2 * cz);
      }
  if (!rc) rc = run_case(&g, &m, phi, KS_SYM_NONE, KS_MPI_SLABS, "slabs none");
  if (!rc) rc = run_case(&g, &m, phi, KS_SYM_NONE, KS_MPI_ITEMS, "items none");
  free(phi);
  free(p2);
  if (rc) ks_test_failures++;
  int fails = ks_test_failures, all = 0;
  MPI_Allreduce(&fails, &all, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  ks_test_failures = all;
  if (ks_par_rank() == 0) printf("%s\n", all ? "FAILED" : "PASSED");
  snprintf(msg, sizeof msg, "%d failed checks", all);
  return ks_par_finish(ks_par_agree(all ? 1 : 0, msg, sizeof msg, NULL));
}
