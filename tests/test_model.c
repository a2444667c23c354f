/* test_model.c — the shared model definition and I/O: moment formulas a2
 * (3.11) and a3 against numerically integrated Sonine expansions (3.8),
 * the collision rule against (2.3), initial-state parsing, atomic TSVs. */
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_model.h"
#include "ks_test.h"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

typedef struct {
  int d, k;
  double a2, a3;
} mom_par;

static double integrand(double c, void *p) {
  const mom_par *q = p;
  const double x = c * c;
  const double phi0 = pow(M_PI, -0.5 * q->d) * exp(-x);
  const double corr = 1.0 + q->a2 * ks_sonine_poly(q->d, 2, x) + q->a3 * ks_sonine_poly(q->d, 3, x);
  return ks_sphere_area(q->d) * pow(c, q->d - 1 + 2 * q->k) * phi0 * corr;
}

static double moment(int d, int k, double a2, double a3, gsl_integration_workspace *w) {
  mom_par q = {d, k, a2, a3};
  gsl_function F = {integrand, &q};
  double r, err;
  gsl_integration_qagiu(&F, 0.0, 1e-14, 1e-13, 1000, w, &r, &err);
  return r;
}

static int exists(const char *p) {
  struct stat st;
  return stat(p, &st) == 0;
}

int main(void) {
  gsl_set_error_handler_off();
  gsl_integration_workspace *w = gsl_integration_workspace_alloc(1000);
  char what[128];
  /* a2 and a3 recovered from raw moments of phi0 (1 + a2 S2 + a3 S3). */
  for (int d = 2; d <= 3; d++) {
    const double a2 = 0.083, a3 = -0.021;
    double m0 = moment(d, 0, a2, a3, w), m2 = moment(d, 1, a2, a3, w);
    double m4 = moment(d, 2, a2, a3, w), m6 = moment(d, 3, a2, a3, w);
    snprintf(what, sizeof what, "d=%d mass of Sonine expansion", d);
    KS_CHECK_CLOSE(what, m0, 1.0, 1e-12);
    snprintf(what, sizeof what, "d=%d <c^2> = d/2", d);
    KS_CHECK_CLOSE(what, m2, 0.5 * d, 1e-12);
    snprintf(what, sizeof what, "d=%d a2 from raw moments (3.11)", d);
    KS_CHECK_CLOSE(what, ks_a2_from_raw(d, m2, m4), a2, 1e-12);
    snprintf(what, sizeof what, "d=%d a3 from raw moments", d);
    KS_CHECK_CLOSE(what, ks_a3_from_raw(d, m2, m4, m6), a3, 1e-12);
    /* invariance under velocity rescaling (raw moments in any units) */
    const double v0 = 7.3;
    snprintf(what, sizeof what, "d=%d a3 scale invariance", d);
    KS_CHECK_CLOSE(what, ks_a3_from_raw(d, m2 * v0 * v0, m4 * pow(v0, 4), m6 * pow(v0, 6)), a3,
                   1e-12);
  }
  gsl_integration_workspace_free(w);

  /* Hemisphere integral of cos: 2 (disks), pi (spheres). */
  KS_CHECK_CLOSE("half-sphere cos integral d=2", ks_half_sphere_cos_integral(2), 2.0, 1e-15);
  KS_CHECK_CLOSE("half-sphere cos integral d=3", ks_half_sphere_cos_integral(3), M_PI, 1e-15);
  /* prefactor of (3.14): sqrt(2 pi) for d = 2, 4 sqrt(2 pi)/3 for d = 3 */
  KS_CHECK_CLOSE("zeta prefactor d=2", ks_zeta_prefactor(2), sqrt(2.0 * M_PI), 4e-15);
  KS_CHECK_CLOSE("zeta prefactor d=3", ks_zeta_prefactor(3), 4.0 * sqrt(2.0 * M_PI) / 3.0, 8e-15);

  /* Collision rule: momentum, energy change (2.3), post-collisional separation. */
  for (int d = 2; d <= 3; d++) {
    double v1[3] = {-0.7, 1.1, 0.4}, v2[3] = {0.3, -0.5, -0.9}, n[3] = {0.6, -0.8, 0.0};
    if (d == 3) {
      n[0] = 0.48; n[1] = -0.64; n[2] = 0.6;
    }
    const double alpha = 0.73, delta = 0.41;
    double p0[3], e0 = 0, gn = 0;
    for (int i = 0; i < d; i++) {
      p0[i] = v1[i] + v2[i];
      e0 += 0.5 * (v1[i] * v1[i] + v2[i] * v2[i]);
      gn += (v1[i] - v2[i]) * n[i];
    }
    ks_collide(d, alpha, delta, v1, v2, n);
    double e1 = 0, gn1 = 0, dp = 0;
    for (int i = 0; i < d; i++) {
      dp = fmax(dp, fabs(v1[i] + v2[i] - p0[i]));
      e1 += 0.5 * (v1[i] * v1[i] + v2[i] * v2[i]);
      gn1 += (v1[i] - v2[i]) * n[i];
    }
    snprintf(what, sizeof what, "d=%d momentum change", d);
    KS_CHECK_CLOSE(what, dp, 0.0, 1e-15);
    snprintf(what, sizeof what, "d=%d energy change vs (2.3)", d);
    KS_CHECK_CLOSE(what, e1 - e0, ks_collision_energy_change(alpha, delta, gn), 1e-14);
    /* approaching before (g.n < 0), separating after: g'.n = -alpha g.n + 2 Delta > 0 */
    KS_CHECK(gn < 0.0 && gn1 > 0.0, "d=%d pair must approach before and separate after", d);
    snprintf(what, sizeof what, "d=%d post-collision normal velocity -alpha g.n + 2 Delta", d);
    KS_CHECK_CLOSE(what, gn1, -alpha * gn + 2.0 * delta, 1e-14);
  }

  /* Initial-state parsing. */
  ks_init in;
  char msg[128];
  KS_CHECK(ks_init_parse("gauss", 2, &in, msg, sizeof msg) == KS_OK && in.kind == KS_INIT_GAUSS, "gauss");
  KS_CHECK(ks_init_parse("bigauss:3,1", 2, &in, msg, sizeof msg) == KS_OK, "bigauss");
  KS_CHECK_CLOSE("bigauss TX rescaled to sum d", in.temp[0], 1.5, 1e-15);
  KS_CHECK_CLOSE("bigauss TY rescaled to sum d", in.temp[1], 0.5, 1e-15);
  KS_CHECK(ks_init_parse("bigauss:1,1", 3, &in, msg, sizeof msg) == KS_OK && in.temp[2] == 1.0, "bigauss 3D");
  const char *bad[] = {"bigauss:", "bigauss:1", "bigauss:1,-1", "bigauss:1,x", "bigauss:nan,1",
                       "bigauss:1,2,3", "squares", "", "file:"};
  for (size_t k = 0; k < sizeof bad / sizeof bad[0]; k++)
    KS_CHECK(ks_init_parse(bad[k], 2, &in, msg, sizeof msg) == KS_EINVAL, "'%s' must be refused", bad[k]);

  /* Exact a2 of the initial states against 1D quadrature of their moments. */
  for (int d = 2; d <= 3; d++) {
    ks_init sq = {.kind = KS_INIT_SQUARE, .temp = {1, 1, 1}};
    /* uniform on [-a, a]: <x^2> = a^2/3, <x^4> = a^4/5, a^2 = 3/2 */
    const double a = ks_init_square_halfwidth(), x2 = a * a / 3, x4 = pow(a, 4) / 5;
    const double c4 = d * x4 + d * (d - 1) * x2 * x2;
    snprintf(what, sizeof what, "d=%d square <c^2> = d/2", d);
    KS_CHECK_CLOSE(what, d * x2, 0.5 * d, 1e-15);
    snprintf(what, sizeof what, "d=%d a2 of square", d);
    KS_CHECK_CLOSE(what, ks_init_a2(&sq, d), ks_a2_from_raw(d, d * x2, c4), 1e-15);
    ks_init bg;
    ks_init_parse("bigauss:3,1", d, &bg, what, sizeof what);
    double m2 = 0, m4 = 0;
    for (int i = 0; i < d; i++) {
      m2 += bg.temp[i] / 2;
      m4 += 3 * bg.temp[i] * bg.temp[i] / 4;
      for (int j = 0; j < d; j++)
        if (j != i) m4 += bg.temp[i] * bg.temp[j] / 4;
    }
    snprintf(what, sizeof what, "d=%d a2 of bigauss:3,1", d);
    KS_CHECK_CLOSE(what, ks_init_a2(&bg, d), ks_a2_from_raw(d, m2, m4), 1e-15);
  }

  /* sonine:A2: a2 = A2 (quadrature of (3.8) with a3 = 0), the range
   * 0 <= A2 <= 4/(d+2) is where 1 + A2 S2(x) >= 0 for all x >= 0 (scanned),
   * and values outside it are refused. */
  {
    gsl_integration_workspace *wq = gsl_integration_workspace_alloc(1000);
    for (int d = 2; d <= 3; d++) {
      ks_init so;
      KS_CHECK(ks_init_parse("sonine:0.3", d, &so, msg, sizeof msg) == KS_OK && so.kind == KS_INIT_SONINE,
               "sonine:0.3 d=%d: %s", d, msg);
      const double m2 = moment(d, 1, 0.3, 0.0, wq), m4 = moment(d, 2, 0.3, 0.0, wq);
      snprintf(what, sizeof what, "d=%d a2 of sonine:0.3", d);
      /* quadrature at 1e-13 relative */
      KS_CHECK_CLOSE(what, ks_init_a2(&so, d), ks_a2_from_raw(d, m2, m4), 1e-11);
      const double amax = ks_init_sonine_a2_max(d);
      double mn = 1e300;
      for (int i = 0; i <= 200000; i++) {
        const double x = 20.0 * i / 200000.0;
        mn = fmin(mn, 1.0 + amax * ks_sonine_poly(d, 2, x));
      }
      /* the minimum at x = (d+2)/2 is on the scan grid for d = 2, 3 */
      KS_CHECK(fabs(mn) < 1e-12, "d=%d: min of 1 + A2max S2 = %g, expected 0", d, mn);
      char spec[64];
      snprintf(spec, sizeof spec, "sonine:%.17g", amax);
      KS_CHECK(ks_init_parse(spec, d, &so, msg, sizeof msg) == KS_OK, "%s accepted", spec);
      snprintf(spec, sizeof spec, "sonine:%.17g", amax * (1 + 1e-12));
      KS_CHECK(ks_init_parse(spec, d, &so, msg, sizeof msg) == KS_EINVAL && strstr(msg, "negative"),
               "%s refused with a reason (%s)", spec, msg);
      const char *bads[] = {"sonine:", "sonine:-0.01", "sonine:0.1x", "sonine: 0.1", "sonine:nan", "sonine:inf"};
      for (size_t k = 0; k < sizeof bads / sizeof bads[0]; k++)
        KS_CHECK(ks_init_parse(bads[k], d, &so, msg, sizeof msg) == KS_EINVAL, "'%s' must be refused", bads[k]);
    }
    gsl_integration_workspace_free(wq);
  }

  /* Atomic TSV: invisible until finished, NaN refused, discard on free. */
  char dir[] = "ks_test_io_XXXXXX";
  KS_CHECK(mkdtemp(dir) != NULL, "mkdtemp");
  char path[256];
  snprintf(path, sizeof path, "%s/a.tsv", dir);
  const char *cols[] = {"x", "y"};
  ks_tsv *t = NULL;
  KS_CHECK(ks_tsv_open(&t, path, 2, cols, "meta line 1\nmeta line 2") == KS_OK, "open");
  double row[2] = {1.0, 2.5};
  KS_CHECK(ks_tsv_row(t, row) == KS_OK, "row");
  KS_CHECK(!exists(path), "file visible before finish");
  row[1] = NAN;
  KS_CHECK(ks_tsv_row(t, row) == KS_ENUMERIC, "NaN accepted");
  KS_CHECK(ks_tsv_finish(t, "test stop") == KS_OK, "finish");
  ks_tsv_free(&t);
  KS_CHECK(t == NULL && exists(path), "published");
  FILE *fp = fopen(path, "r");
  char buf[512] = "";
  size_t nr = fp ? fread(buf, 1, sizeof buf - 1, fp) : 0;
  buf[nr] = '\0';
  if (fp) fclose(fp);
  KS_CHECK(strcmp(buf, "# meta line 1\n# meta line 2\nx\ty\n1\t2.5\n# INCOMPLETE: test stop\n") == 0,
           "content: [%s]", buf);
  snprintf(path, sizeof path, "%s/b.tsv", dir);
  KS_CHECK(ks_tsv_open(&t, path, 2, cols, NULL) == KS_OK, "open b");
  ks_tsv_free(&t);
  KS_CHECK(!exists(path), "unfinished file left behind");
  snprintf(path, sizeof path, "%s/a.tsv", dir);
  unlink(path);
  KS_CHECK(rmdir(dir) == 0, "temp folder not empty (temp files left behind)");
  KS_TEST_DONE();
}
