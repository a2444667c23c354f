/* Symmetry-reduced collision operator against the full one.
 *  - For inputs with the group (full: a hyperoctahedral non-Gaussian state;
 *    reflect: an anisotropic one), the reduced and the full operator (same
 *    direction set, symmetry none) agree to <= 1e-12 of max|J|: the two
 *    evaluate the same sums in a different order, so only round-off
 *    (~1e-15 per term, a few hundred terms) separates them.
 *  - The reduced FFT count is 2 + 2 (fundamental directions) x rank.
 *  - Detection: exact groups of the built-in states, measured asymmetry of
 *    perturbed data, refusal of a group the data lack.
 *  - Lebedev rules integrate every monomial of degree <= their degree to
 *    1e-14 (exact sphere means), and fail at degree + 1 or + 2.
 * Args: dim N. */
#include "kinsolve/ks_collision.h"
#include "ks_test.h"

#include <fftw3.h>
#include <gsl/gsl_sf_gamma.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* full: e^{-c^2/t} (1 + k sum c_i^4) (hyperoctahedral, not isotropic);
 * reflect: e^{-sum c_i^2/t_i} (1 + k c_0^2 c_1^4). */
static void state(const ks_grid *g, int sym, double *phi) {
  const int d = g->dim, n = g->n;
  const double t[3] = {1.3, 0.7, 1.0};
  const size_t tot = ks_grid_size(g);
  double sum = 0;
  for (size_t idx = 0; idx < tot; idx++) {
    size_t r = idx;
    double c[3] = {0, 0, 0};
    for (int ax = d - 1; ax >= 0; ax--, r /= (size_t)n) c[ax] = ks_grid_coord(g, (int)(r % (size_t)n));
    double v;
    if (sym == KS_SYM_FULL) {
      double c2 = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
      double q = c[0] * c[0] * c[0] * c[0] + c[1] * c[1] * c[1] * c[1] + c[2] * c[2] * c[2] * c[2];
      v = exp(-c2 / 1.1) * (1 + 0.15 * q);
    } else {
      double e = 0;
      for (int ax = 0; ax < d; ax++) e += c[ax] * c[ax] / t[ax];
      v = exp(-e) * (1 + 0.2 * c[0] * c[0] * c[1] * c[1] * c[1] * c[1]);
    }
    phi[idx] = v;
    sum += v;
  }
  sum *= ks_grid_cell(g);
  for (size_t idx = 0; idx < tot; idx++) phi[idx] /= sum;
}

static int compare(const ks_grid *g, double alpha, int set, int dirs, int sym, const double *phi,
                   double *J0, double *J1) {
  ks_model m = ks_model_default();
  m.dim = g->dim;
  m.alpha = alpha;
  ks_collision_options o;
  ks_collision_options_default(g, &o);
  o.fftw_flags = FFTW_ESTIMATE;
  o.n_dirs = dirs;
  o.dir_set = set;
  ks_collision *full = NULL, *red = NULL;
  int rc = ks_collision_create(g, &m, &o, &full);
  o.symmetry = sym;
  if (!rc) rc = ks_collision_create(g, &m, &o, &red);
  if (rc) {
    KS_CHECK(0, "create: %s", ks_strerror(rc));
    ks_collision_free(&full);
    ks_collision_free(&red);
    return rc;
  }
  int grp, order, nf, ffts, rank;
  ks_collision_symmetry(red, &grp, &order, &nf);
  ks_collision_options used;
  ks_collision_get_options(red, &used);
  rank = used.n_rank;
  ks_collision_fft_stats(red, &ffts, NULL);
  KS_CHECK(ffts == 2 + 2 * nf * rank, "ffts %d != 2 + 2 %d %d", ffts, nf, rank);
  KS_CHECK(grp > KS_SYM_NONE, "no reduction for %s", ks_dir_set_name(set));
  const size_t tot = ks_grid_size(g);
  const double Ds[2] = {0.0, 0.4};
  for (int k = 0; k < 2; k++) {
    rc = ks_collision_apply(full, phi, Ds[k], J0);
    if (!rc) rc = ks_collision_apply(red, phi, Ds[k], J1);
    if (rc) break;
    double jm = 0, e = 0;
    for (size_t i = 0; i < tot; i++) {
      jm = fmax(jm, fabs(J0[i]));
      e = fmax(e, fabs(J0[i] - J1[i]));
    }
    char what[200];
    snprintf(what, sizeof what,
             "d=%d N=%d %s alpha=%.2f D*=%.1f set=%s dirs=%d group=%s |H|=%d fund=%d rank=%d "
             "max|J_red-J|/max|J|",
             g->dim, g->n, ks_symmetry_name(sym), alpha, Ds[k], ks_dir_set_name(set), used.n_dirs,
             ks_symmetry_name(grp), order, nf, rank);
    KS_CHECK_CLOSE(what, e / jm, 0.0, 1e-12);
  }
  ks_collision_free(&full);
  ks_collision_free(&red);
  return rc;
}

static double sphere_mean(int a, int b, int c) {
  if (a % 2 || b % 2 || c % 2) return 0.0;
  return exp(gsl_sf_lngamma(0.5 * (a + 1)) + gsl_sf_lngamma(0.5 * (b + 1)) +
             gsl_sf_lngamma(0.5 * (c + 1)) - gsl_sf_lngamma(0.5 * (a + b + c + 3))) /
         (2 * M_PI);
}

/* max over monomials of total degree deg of |rule - exact|. */
static double leb_err(const double *x, const double *w, int np, int deg) {
  double worst = 0;
  for (int a = 0; a <= deg; a++)
    for (int b = 0; a + b <= deg; b++) {
      int c = deg - a - b;
      double q = 0;
      for (int i = 0; i < np; i++)
        q += w[i] * pow(x[3 * i], a) * pow(x[3 * i + 1], b) * pow(x[3 * i + 2], c);
      worst = fmax(worst, fabs(q - sphere_mean(a, b, c)));
    }
  return worst;
}

int main(int argc, char **argv) {
  const int d = argc > 1 ? atoi(argv[1]) : 2, N = argc > 2 ? atoi(argv[2]) : 32;
  ks_grid g = {d, N, ks_grid_default_L(d, N)};
  const size_t tot = ks_grid_size(&g);
  double *phi = malloc(sizeof(double) * tot), *J0 = malloc(sizeof(double) * tot),
         *J1 = malloc(sizeof(double) * tot);
  if (!phi || !J0 || !J1) return 2;
  /* operator agreement */
  const int sets2[2] = {KS_DIRS_PRODUCT, KS_DIRS_OFFSET}, dirs2[2] = {16, 16};
  const int sets3[3] = {KS_DIRS_PRODUCT, KS_DIRS_OFFSET, KS_DIRS_LEBEDEV}, dirs3[3] = {32, 32, 50};
  for (int sym = KS_SYM_REFLECT; sym <= KS_SYM_FULL; sym++) {
    state(&g, sym, phi);
    double af = ks_grid_asymmetry(&g, phi, KS_SYM_FULL), ar = ks_grid_asymmetry(&g, phi, KS_SYM_REFLECT);
    printf("state %s: asymmetry reflect %.2e full %.2e\n", ks_symmetry_name(sym), ar, af);
    KS_CHECK(ar <= 1e-14, "reflect asymmetry %g", ar);
    if (sym == KS_SYM_REFLECT) KS_CHECK(af > 1e-3, "reflect state looks fully symmetric (%g)", af);
    KS_CHECK(ks_grid_symmetry_detect(&g, phi, 0, NULL, NULL) == sym, "detect");
    const double als[2] = {1.0, 0.7};
    for (int ia = 0; ia < 2; ia++)
      for (int s = 0; s < (d == 2 ? 2 : 3); s++)
        compare(&g, als[ia], d == 2 ? sets2[s] : sets3[s], d == 2 ? dirs2[s] : dirs3[s], sym, phi, J0, J1);
  }
  /* detection and refusal */
  {
    ks_init gi = {.kind = KS_INIT_GAUSS}, bi;
    char msg[128];
    KS_CHECK(ks_init_parse(d == 2 ? "bigauss:1.3,0.7" : "bigauss:1.3,0.7,1", d, &bi, msg, sizeof msg) == KS_OK,
             "parse");
    KS_CHECK(ks_init_symmetry(&gi, d) == KS_SYM_FULL, "gauss: full");
    KS_CHECK(ks_init_symmetry(&bi, d) == KS_SYM_REFLECT, "bigauss: reflect");
    ks_grid_fill_init(&g, &bi, phi);
    int grp;
    double asym;
    KS_CHECK(ks_symmetry_resolve(&g, &bi, phi, KS_SYM_FULL, &grp, &asym) == KS_EINVAL,
             "bigauss refuses full");
    printf("bigauss asked for full: asymmetry %.3e\n", asym);
    KS_CHECK(asym > 1e-3, "asymmetry of bigauss under full %g", asym);
    KS_CHECK(ks_symmetry_resolve(&g, &bi, phi, KS_SYM_AUTO, &grp, &asym) == KS_OK && grp == KS_SYM_REFLECT,
             "bigauss auto -> reflect");
    /* data: a perturbation of 1e-9 at one point breaks every group; 1e-14 does not */
    ks_grid_fill_init(&g, &gi, phi);
    double pm = 0;
    for (size_t i = 0; i < tot; i++) pm = fmax(pm, phi[i]);
    size_t at = tot / 2 + 3;
    phi[at] += 1e-14 * pm;
    KS_CHECK(ks_symmetry_resolve(&g, NULL, phi, KS_SYM_AUTO, &grp, &asym) == KS_OK && grp == KS_SYM_FULL,
             "1e-14 perturbation: full (got %s, %g)", ks_symmetry_name(grp), asym);
    phi[at] += 1e-9 * pm;
    KS_CHECK(ks_symmetry_resolve(&g, NULL, phi, KS_SYM_REFLECT, &grp, &asym) == KS_EINVAL,
             "1e-9 perturbation refused");
    KS_CHECK_CLOSE("measured asymmetry of a 1e-9 point perturbation / 1e-9", asym / 1e-9, 1.0, 1e-3);
    KS_CHECK(grp == KS_SYM_NONE, "detected none");
  }
  /* operator level: auto asserts nothing (full operator); issue 13: no FFT timing
     in create, the planner thread count restored, more than 64 threads */
  {
    ks_model m = ks_model_default();
    m.dim = d;
    m.alpha = 0.8;
    ks_collision_options o;
    ks_collision_options_default(&g, &o);
    o.fftw_flags = FFTW_ESTIMATE;
    o.n_dirs = d == 2 ? 8 : 14;
    o.symmetry = KS_SYM_AUTO;
    fftw_init_threads();
    fftw_plan_with_nthreads(3);
    ks_collision *a = NULL, *b = NULL;
    KS_CHECK(ks_collision_create(&g, &m, &o, &a) == KS_OK, "create auto");
    KS_CHECK(fftw_planner_nthreads() == 3, "planner threads %d after create (set 3)", fftw_planner_nthreads());
    fftw_plan_with_nthreads(1);
    int grp = -1;
    double sec = -1;
    ks_collision_symmetry(a, &grp, NULL, NULL);
    KS_CHECK(grp == KS_SYM_NONE, "auto at the operator level = none (got %d)", grp);
    ks_collision_fft_stats(a, NULL, &sec);
    KS_CHECK(sec == 0.0, "create timed FFTs (%g)", sec);
    ks_collision_time_fft(a, 5, &sec);
    KS_CHECK(sec > 0.0, "ks_collision_time_fft: %g", sec);
    o.threads = 70;
    KS_CHECK(ks_collision_create(&g, &m, &o, &b) == KS_OK, "create with 70 threads");
    state(&g, KS_SYM_REFLECT, phi);
    if (a && b && !ks_collision_apply(a, phi, 0.3, J0) && !ks_collision_apply(b, phi, 0.3, J1)) {
      double jm = 0, e = 0;
      for (size_t i = 0; i < tot; i++) {
        jm = fmax(jm, fabs(J0[i]));
        e = fmax(e, fabs(J0[i] - J1[i]));
      }
      /* the same sums, split over threads: round-off only */
      KS_CHECK_CLOSE("70 threads vs 1 (rel. max)", e / jm, 0.0, 1e-13);
    } else KS_CHECK(0, "apply");
    ks_collision_free(&a);
    ks_collision_free(&b);
  }
  /* Lebedev rules */
  if (d == 3) {
    const int sizes[6] = {6, 14, 26, 38, 50, 86}, degs[6] = {3, 5, 7, 9, 11, 15};
    double x[3 * 86], w[86];
    for (int r = 0; r < 6; r++) {
      int used = 0, deg = ks_lebedev_rule(sizes[r], x, w, &used);
      KS_CHECK(deg == degs[r] && used == sizes[r], "rule %d: degree %d size %d", sizes[r], deg, used);
      double e = 0;
      for (int k = 0; k <= deg; k++) e = fmax(e, leb_err(x, w, used, k));
      char what[96];
      snprintf(what, sizeof what, "Lebedev %d: max monomial error up to degree %d", used, deg);
      KS_CHECK_CLOSE(what, e, 0.0, 1e-14);
      double e2 = fmax(leb_err(x, w, used, deg + 1), leb_err(x, w, used, deg + 3));
      printf("Lebedev %d: error at degree %d/%d = %.2e (must not vanish)\n", used, deg + 1, deg + 3, e2);
      KS_CHECK(e2 > 1e-6, "rule %d exact beyond its degree", used);
      for (int i = 0; i < used; i++)
        KS_CHECK(fabs(x[3 * i] * x[3 * i] + x[3 * i + 1] * x[3 * i + 1] + x[3 * i + 2] * x[3 * i + 2] - 1) < 1e-15,
                 "unit vectors");
    }
  }
  free(phi);
  free(J0);
  free(J1);
  KS_TEST_DONE();
}
