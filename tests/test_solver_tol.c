/* test_solver_tol.c — `--tol` (ks_solver_config_for_tol) picks, for every
 * tolerance, the cheapest measured configuration that meets it: the row of
 * the benchmark TSV (argv[1]: 3D data/bench/solver3d_conv/solver3d_conv.tsv,
 * argv[2]: 2D data/bench/solver2d_dirset/solver2d_dirset.tsv, offset rows)
 * with the least CPU time among those whose max relative T(t) error is
 * <= tol.  The TSVs are the measurements; the library's table must agree. */
#include "kinsolve/ks_solver.h"
#include "ks_test.h"

#include <stdlib.h>
#include <string.h>

typedef struct {
  int n, dirs;
  double rtol, cost, err;
} row;

static int col_of(char *hdr, const char *name) {
  int k = 0;
  for (char *t = strtok(hdr, "\t\n"); t; t = strtok(NULL, "\t\n"), k++)
    if (!strcmp(t, name)) return k;
  return -1;
}

/* Rows of a bench TSV; only those whose dir_set column (if any) is want_set. */
static int read_rows(const char *path, const char *want_set, row *r, int max) {
  FILE *f = fopen(path, "r");
  if (!f) {
    fprintf(stderr, "cannot open %s\n", path);
    return -1;
  }
  char line[2048], h[2048];
  int cn = -1, cd = -1, cr = -1, cc = -1, ce = -1, cs = -1, m = 0;
  while (fgets(line, sizeof line, f)) {
    if (line[0] == '#') continue;
    if (cn < 0) {
      const char *names[6] = {"N", "dirs", "rtol", "cpu_median_s", "max_rel_err_T", "dir_set"};
      int *cols[6] = {&cn, &cd, &cr, &cc, &ce, &cs};
      for (int k = 0; k < 6; k++) {
        strcpy(h, line);
        *cols[k] = col_of(h, names[k]);
      }
      if (cn < 0 || cd < 0 || cr < 0 || cc < 0 || ce < 0) break;
      continue;
    }
    char *f_[32];
    int nf = 0;
    for (char *t = strtok(line, "\t\n"); t && nf < 32; t = strtok(NULL, "\t\n")) f_[nf++] = t;
    if (nf <= ce || nf <= cc || (cs >= 0 && nf <= cs)) continue;
    if (cs >= 0 && want_set && strcmp(f_[cs], want_set)) continue;
    if (m == max) break;
    r[m].n = atoi(f_[cn]);
    r[m].dirs = atoi(f_[cd]);
    r[m].rtol = atof(f_[cr]);
    r[m].cost = atof(f_[cc]);
    r[m].err = atof(f_[ce]);
    m++;
  }
  fclose(f);
  return cn < 0 ? -1 : m;
}

static void check_dim(int dim, const row *r, int m) {
  KS_CHECK(m >= 3, "d = %d: %d table rows (want >= 3)", dim, m);
  double tols[64];
  int nt = 0;
  for (int e = 0; e <= 24; e++) tols[nt++] = 1e-2 * pow(10.0, -0.25 * e); /* 1e-2 .. 1e-8 */
  for (int k = 0; k < m && nt < 64; k++)
    if (r[k].err >= 1e-8 && r[k].err <= 1e-2) tols[nt++] = r[k].err; /* each row at its boundary */
  for (int t = 0; t < nt; t++) {
    int best = -1;
    for (int k = 0; k < m; k++)
      if (r[k].err <= tols[t] && (best < 0 || r[k].cost < r[best].cost)) best = k;
    int n = 0, dirs = 0;
    double rtol = 0, err = -1;
    int rc = ks_solver_config_for_tol(dim, tols[t], &n, &dirs, &rtol, &err);
    if (best < 0) {
      /* none measured meets tol: 3D refuses, 2D gives its N = 96 reference */
      if (dim == 3) KS_CHECK(rc == KS_EUNSUPPORTED, "d = 3, tol %g: rc %d, want KS_EUNSUPPORTED", tols[t], rc);
      else KS_CHECK(rc == KS_OK && n == 96 && err == 0.0, "d = 2, tol %g: rc %d N %d err %g, want the N = 96 reference", tols[t], rc, n, err);
      continue;
    }
    printf("d = %d tol %.3g: cheapest row N = %d dirs %d rtol %g (CPU %g s, err %g); library N = %d dirs %d rtol %g err %g\n",
           dim, tols[t], r[best].n, r[best].dirs, r[best].rtol, r[best].cost, r[best].err, n, dirs, rtol, err);
    KS_CHECK(rc == KS_OK && n == r[best].n && dirs == r[best].dirs && fabs(rtol / r[best].rtol - 1) < 1e-12,
             "d = %d tol %g: library N %d dirs %d rtol %g, table N %d dirs %d rtol %g", dim, tols[t], n, dirs,
             rtol, r[best].n, r[best].dirs, r[best].rtol);
    /* the TSV prints 3 significant digits, the library copies them */
    KS_CHECK(rc == KS_OK && fabs(err / r[best].err - 1) < 5e-3, "d = %d tol %g: library err %g, table %g", dim,
             tols[t], err, r[best].err);
  }
}

int main(int argc, char **argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: test_solver_tol SOLVER3D_CONV.tsv SOLVER2D_DIRSET.tsv\n");
    return 2;
  }
  row r[64];
  int m3 = read_rows(argv[1], NULL, r, 64);
  KS_CHECK(m3 > 0, "%s: no rows", argv[1]);
  if (m3 > 0) check_dim(3, r, m3);
  int m2 = read_rows(argv[2], "offset", r, 64);
  KS_CHECK(m2 > 0, "%s: no offset rows", argv[2]);
  if (m2 > 0) check_dim(2, r, m2);
  int n, dirs;
  double rtol, err;
  KS_CHECK(ks_solver_config_for_tol(3, 1e-1, &n, &dirs, &rtol, &err) == KS_EINVAL, "tol 0.1 accepted");
  KS_CHECK(ks_solver_config_for_tol(1, 1e-3, &n, &dirs, &rtol, &err) == KS_EUNSUPPORTED, "dim 1 accepted");
  KS_TEST_DONE();
}
