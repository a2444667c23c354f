/* cmd_operator.c — `kinsolve operator`: applies the spectral collision
 * operator n*J_B[phi] (eq. 3.7, ks_collision.h) to an initial state and
 * prints its moments; for the Gaussian also the exact values M2 =
 * -(d/2) zeta*(3.14) and M4 = pref d B0/8 (Appendix A3).  `--bench` runs the
 * run-time/error benchmark and writes a TSV and a PNG. */
#include "cli.h"

#include "kinsolve/ks_collision.h"
#include "kinsolve/ks_sonine.h"
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_par.h"
#ifdef KS_HAVE_MPI
#include "kinsolve/ks_collision_mpi.h"
#endif

#include <fftw3.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static const char help[] =
    "Usage: kinsolve operator [OPTIONS]\n\n"
    "Applies the fast Fourier-spectral collision operator n*J_B[phi] of eq. (3.7)\n"
    "(Delta collision rule, scaled units, unit mass) on an N^d grid on [-L, L)^d and\n"
    "prints M2 = int c^2 J, M4 = int c^4 J, Mxx = int c_x^2 J, mass = int J,\n"
    "momentum = |int c J| and the median time per application.  For --init gauss\n"
    "also the exact values M2 = -(d/2) zeta*(alpha, Delta*, a2=0) of (3.14) and\n"
    "M4 = pref d B0/8 of Appendix (A3), and the errors (relative; absolute where the\n"
    "exact value is 0).\n\n"
    "In an MPI build (-DKS_MPI=ON), --dim 3 uses the distributed operator: FFTW-MPI\n"
    "slab transforms over the ranks of mpirun, one thread per rank; --json adds\n"
    "\"ranks\" and the time in the transforms and transposes (docs/mpi.md).\n"
    "  --mpi-split S     slabs | items: every FFT distributed (FFTW-MPI), or the\n"
    "                    gain items (direction x rank term) split over the ranks with\n"
    "                    local FFTs and one MPI_Allreduce per apply (default slabs)\n\n"
    "%s"
    "Other options:\n"
    "  --grid N          points per axis, even, 8 <= N <= 512 (default 64)\n"
    "  --delta-star D    Delta* = Delta/v0, 0 <= D <= 10 (default 0.15)\n"
    "  --init S          gauss | square | bigauss:TX,TY[,TZ] | sonine:A2 (default gauss)\n"
    "  --L X             box half-width, 0 < X <= 100 (default 1.15 sqrt(N) for d = 2,\n"
    "                    1.28 sqrt(N) for d = 3)\n"
    "  --R X             collision-cylinder radius, 0 < X <= 2L (default 2L/(1+sqrt 2))\n"
    "  --R-perp X        cylinder radius across each direction, 0 < X <= 2L (default R)\n"
    "  --dirs K          directions on the sphere, 4 <= K <= 4096 (default 24 for d = 2,\n"
    "                    72 for d = 3; rounded to the quadrature's sizes)\n"
    "  --rank P          terms of the low-rank r-expansion, 0 <= P <= 200 (0 = from\n"
    "                    --lr-tol; alpha = 1 hard spheres always use 1)\n"
    "  --lr-tol T        singular-value cut of the low-rank expansion, 0 < T < 1\n"
    "                    (default 1e-7 for d = 2, 1e-4 for d = 3)\n"
    "  --lr-weighted     SVD weighted with the pair density and spectrum of a\n"
    "                    unit-temperature state: lower rank (about 2/3), for smooth\n"
    "                    near-Maxwellian phi only (not for --init square)\n"
    "  --kernel K        hard | maxwell (Maxwell: rate theta(g.n)(g.n)/|g|, needs\n"
    "                    alpha = 1; validation only) (default hard)\n"
    "  --symmetry S      auto | none | reflect | full: evaluate one direction per\n"
    "                    orbit of the group and average over it (same result to\n"
    "                    round-off, fewer FFTs).  auto: the group of the state\n"
    "                    (gauss, square: full; bigauss: reflect, or full if all\n"
    "                    temperatures are equal).  A group the state lacks: exit 2\n"
    "                    with its measured asymmetry (default auto)\n"
    "  --dir-set S       product | offset | lebedev: directions 2 pi k/M (d = 2) or\n"
    "                    Gauss-Legendre x azimuth (d = 3); the same shifted by half a\n"
    "                    step (no direction on a mirror line); Lebedev-Laikov rules\n"
    "                    with 6, 14, 26, 38, 50 or 86 points (d = 3) (default product)\n"
    "  --no-correction   skip the mass/momentum least-squares correction\n"
    "  --threads T       OpenMP + FFTW threads, 1 <= T <= 64 (default 1)\n"
    "  --repeat R        timed applications, 1 <= R <= 100000 (default 5)\n"
    "  --estimate        FFTW_ESTIMATE planning instead of FFTW_MEASURE\n"
    "  --patient         FFTW_PATIENT planning (slower planning, ~10%% faster FFTs)\n"
    "  --json            print a JSON summary on stdout\n"
    "  --bench           run the benchmark instead (d = 2: N = 32, 64, 128; d = 3:\n"
    "                    N = 16, 32; several quadrature sizes; one thread unless\n"
    "                    --threads) and write into --out DIR:\n"
    "                      operator_bench.tsv  dim, N, L, alpha, dirs, rank, ms_median,\n"
    "                        cpu_ms_median, fft_bound_ms, ffts, err_moments (max over\n"
    "                        Delta* = 0, 0.15, 0.5 of the Gaussian M2, M4 errors),\n"
    "                        err_pointwise (max|J - J_ref|/max phi at Delta* = 0.5),\n"
    "                        lr_weight (1: --lr-weighted)\n"
    "                      operator_bench.png  error against run time\n"
    "  --bench-quick     with --bench: a reduced set (for tests)\n"
    "  --out DIR         output folder for --bench\n"
    "  --help            this text\n";

typedef struct {
  ks_model model;
  int grid, threads, repeat, dirs, rank, json, bench, quick, nocorr, estimate, patient, weighted;
  int sym, dirset, split;
  double delta, L, R, Rp, lr_tol;
  const char *init, *out, *kernel;
} op_args;

static int cmp_dbl(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static double median(double *v, int n) {
  qsort(v, (size_t)n, sizeof(double), cmp_dbl);
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* Exact Gaussian moments of n*J_B: (3.14) and (A3). */
static void gauss_exact(int d, double al, double D, double *M2, double *M4) {
  *M2 = -0.5 * d * ks_sonine_zeta(al, D, d, 0.0);
  *M4 = ks_zeta_prefactor(d) * d * ks_sonine_B0(al, D, d) / 8;
}

static double rel_err(double got, double want) {
  return fabs(want) > 1e-12 ? fabs(got - want) / fabs(want) : fabs(got - want);
}

static int parse(int argc, char **argv, op_args *a) {
  for (int i = 1; i < argc; i++) {
    const char *v;
    int r, rc = 0;
    if (ks_cli_flag(argv, i, "--help") || ks_cli_flag(argv, i, "-h")) {
      printf(help, ks_cli_model_help);
      return -1;
    }
    if (ks_cli_model_option(argc, argv, &i, &a->model, &rc)) {
    } else if ((r = ks_cli_match(argc, argv, &i, "--grid", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--grid", v, 8, 512, &a->grid);
      if (!rc && a->grid % 2) {
        ks_cli_error("option --grid: '%s': N must be even, 8 <= N <= 512", v);
        rc = KS_EXIT_USAGE;
      }
    } else if ((r = ks_cli_match(argc, argv, &i, "--delta-star", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--delta-star", v, 0.0, 10.0, KS_CLI_CLOSED, &a->delta);
    } else if ((r = ks_cli_match(argc, argv, &i, "--init", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else a->init = v;
    } else if ((r = ks_cli_match(argc, argv, &i, "--L", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--L", v, 0.0, 100.0, KS_CLI_LO_OPEN, &a->L);
    } else if ((r = ks_cli_match(argc, argv, &i, "--R-perp", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--R-perp", v, 0.0, 200.0, KS_CLI_LO_OPEN, &a->Rp);
    } else if ((r = ks_cli_match(argc, argv, &i, "--R", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_double("--R", v, 0.0, 200.0, KS_CLI_LO_OPEN, &a->R);
    } else if ((r = ks_cli_match(argc, argv, &i, "--dirs", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--dirs", v, 4, 4096, &a->dirs);
    } else if ((r = ks_cli_match(argc, argv, &i, "--rank", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--rank", v, 0, 200, &a->rank);
    } else if ((r = ks_cli_match(argc, argv, &i, "--lr-tol", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE
                 : ks_cli_double("--lr-tol", v, 0.0, 1.0, KS_CLI_LO_OPEN | KS_CLI_HI_OPEN, &a->lr_tol);
    } else if ((r = ks_cli_match(argc, argv, &i, "--kernel", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else {
        static const char *const ch[] = {"hard", "maxwell", NULL};
        int k;
        rc = ks_cli_choice("--kernel", v, ch, &k);
        if (!rc) a->model.kernel = k ? KS_KERNEL_MAXWELL : KS_KERNEL_HARD;
      }
    } else if ((r = ks_cli_match(argc, argv, &i, "--symmetry", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else {
        static const char *const ch[] = {"auto", "none", "reflect", "full", NULL};
        rc = ks_cli_choice("--symmetry", v, ch, &a->sym);
      }
    } else if ((r = ks_cli_match(argc, argv, &i, "--mpi-split", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else {
        static const char *const ch[] = {"slabs", "items", NULL};
        rc = ks_cli_choice("--mpi-split", v, ch, &a->split);
      }
    } else if ((r = ks_cli_match(argc, argv, &i, "--dir-set", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else {
        static const char *const ch[] = {"auto", "product", "offset", "lebedev", NULL};
        rc = ks_cli_choice("--dir-set", v, ch, &a->dirset);
      }
    } else if ((r = ks_cli_match(argc, argv, &i, "--threads", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--threads", v, 1, 64, &a->threads);
    } else if ((r = ks_cli_match(argc, argv, &i, "--repeat", &v)) != 0) {
      rc = r < 0 ? KS_EXIT_USAGE : ks_cli_int("--repeat", v, 1, 100000, &a->repeat);
    } else if ((r = ks_cli_match(argc, argv, &i, "--out", &v)) != 0) {
      if (r < 0) rc = KS_EXIT_USAGE;
      else if (!*v) {
        ks_cli_error("option --out: empty folder name");
        rc = KS_EXIT_USAGE;
      } else a->out = v;
    } else if (ks_cli_flag(argv, i, "--lr-weighted")) {
      a->weighted = 1;
    } else if (ks_cli_flag(argv, i, "--no-correction")) {
      a->nocorr = 1;
    } else if (ks_cli_flag(argv, i, "--estimate")) {
      a->estimate = 1;
    } else if (ks_cli_flag(argv, i, "--patient")) {
      a->patient = 1;
    } else if (ks_cli_flag(argv, i, "--json")) {
      a->json = 1;
    } else if (ks_cli_flag(argv, i, "--bench")) {
      a->bench = 1;
    } else if (ks_cli_flag(argv, i, "--bench-quick")) {
      a->quick = 1;
    } else {
      return ks_cli_unknown("operator", argv[i]);
    }
    if (rc) return rc;
  }
  if (a->model.kernel == KS_KERNEL_MAXWELL && a->model.alpha != 1.0) {
    ks_cli_error("option --kernel maxwell: needs --alpha 1 (got %g)", a->model.alpha);
    return KS_EXIT_USAGE;
  }
  if (a->bench && !a->out) {
    ks_cli_error("option --bench: needs --out DIR");
    return KS_EXIT_USAGE;
  }
  if (a->estimate && a->patient) {
    ks_cli_error("options --estimate and --patient exclude each other");
    return KS_EXIT_USAGE;
  }
  if (a->quick && !a->bench) {
    ks_cli_error("option --bench-quick: only with --bench");
    return KS_EXIT_USAGE;
  }
  if (a->dirset == KS_DIRS_LEBEDEV && a->model.dim != 3) {
    ks_cli_error("option --dir-set lebedev: needs --dim 3");
    return KS_EXIT_USAGE;
  }
  if (a->L <= 0) a->L = ks_grid_default_L(a->model.dim, a->grid);
  if (a->R > 2 * a->L) {
    ks_cli_error("option --R: '%g': 0 < R <= 2L = %g", a->R, 2 * a->L);
    return KS_EXIT_USAGE;
  }
  return KS_EXIT_OK;
}

/* One operator on one state: moments + timing (tr_ms..share: distributed only). */
typedef struct {
  ks_grid_moments mo;
  double ms, cpu_ms, fft_ms;
  int ffts, order, fund;
  ks_collision_options used;
  double tr_ms, ex_ms, wait_ms, transpose_ms, share;
} op_result;

static int run_one(const ks_grid *g, const ks_model *m, const ks_collision_options *o,
                   const double *phi, double D, int repeat, double *J, op_result *res,
                   ks_collision **keep) {
  ks_collision *op = NULL;
  int rc = ks_collision_create(g, m, o, &op);
  if (rc) return rc;
  double *tw = malloc(sizeof(double) * (size_t)repeat), *tc = malloc(sizeof(double) * (size_t)repeat);
  if (!tw || !tc) {
    free(tw);
    free(tc);
    ks_collision_free(&op);
    return KS_ENOMEM;
  }
  for (int r = 0; r < repeat && !rc; r++) {
    double t0 = ks_wall_seconds(), c0 = ks_cpu_seconds();
    rc = ks_collision_apply(op, phi, D, J);
    tw[r] = 1e3 * (ks_wall_seconds() - t0);
    tc[r] = 1e3 * (ks_cpu_seconds() - c0);
  }
  if (!rc) {
    res->ms = median(tw, repeat);
    res->cpu_ms = median(tc, repeat);
    ks_grid_moments_of(g, J, &res->mo);
    double sf = 0;
    ks_collision_time_fft(op, 7, &sf);
    ks_collision_fft_stats(op, &res->ffts, NULL);
    ks_collision_symmetry(op, NULL, &res->order, &res->fund);
    res->fft_ms = 1e3 * sf * res->ffts;
    ks_collision_get_options(op, &res->used);
  }
  free(tw);
  free(tc);
  if (keep && !rc) *keep = op;
  else ks_collision_free(&op);
  return rc;
}

#ifdef KS_HAVE_MPI
/* The distributed operator (d = 3 in an MPI build, any number of ranks): each
 * rank applies on its x-slab; the time of an apply is the slowest rank's
 * (barrier before each), rank 0's times inside the transforms and exchanges
 * are medians over the applies as well; J is gathered for the moments.
 * Communication share: slabs, FFTs per apply x the median time of one bare
 * transpose, over the apply; items, the exchanges over the apply. */
static int run_one_mpi(const ks_grid *g, const ks_model *m, const ks_collision_options *o, int split,
                       const double *phi, double D, int repeat, double *J, op_result *res) {
  ks_collision_mpi *op = NULL;
  int rc = ks_collision_mpi_create(g, m, o, MPI_COMM_WORLD, split, &op);
  if (rc) return rc;
  const int P = ks_par_size();
  ptrdiff_t n0 = 0, x0 = 0;
  ks_collision_mpi_slab(op, &n0, &x0);
  const size_t plane = (size_t)g->n * (size_t)g->n;
  double *Jl = malloc(sizeof(double) * (n0 ? (size_t)n0 * plane : 1));
  double *tw = malloc(sizeof(double) * (size_t)repeat), *tc = malloc(sizeof(double) * (size_t)repeat);
  double *ttr = malloc(sizeof(double) * (size_t)repeat), *tex = malloc(sizeof(double) * (size_t)repeat);
  double *twt = malloc(sizeof(double) * (size_t)repeat);
  int *cnt = malloc(sizeof(int) * (size_t)P), *dsp = malloc(sizeof(int) * (size_t)P);
  int ok = Jl && tw && tc && ttr && tex && twt && cnt && dsp, all = 0;
  MPI_Allreduce(&ok, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  rc = all ? KS_OK : KS_ENOMEM;
  for (int r = 0; r < repeat && !rc; r++) {
    MPI_Barrier(MPI_COMM_WORLD);
    double tr0 = 0, ex0 = 0, wt0 = 0, tr1 = 0, ex1 = 0, wt1 = 0;
    ks_collision_mpi_stats(op, NULL, NULL, &tr0, &ex0, &wt0);
    double t0 = MPI_Wtime(), c0 = ks_cpu_seconds();
    rc = ks_collision_mpi_apply(op, phi + (size_t)x0 * plane, D, Jl);
    double t = 1e3 * (MPI_Wtime() - t0), c = 1e3 * (ks_cpu_seconds() - c0);
    ks_collision_mpi_stats(op, NULL, NULL, &tr1, &ex1, &wt1);
    ttr[r] = 1e3 * (tr1 - tr0); /* rank 0's */
    tex[r] = 1e3 * (ex1 - ex0);
    twt[r] = 1e3 * (wt1 - wt0);
    MPI_Allreduce(&t, &tw[r], 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
    MPI_Allreduce(&c, &tc[r], 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  }
  if (!rc) {
    int c = (int)((size_t)n0 * plane);
    MPI_Allgather(&c, 1, MPI_INT, cnt, 1, MPI_INT, MPI_COMM_WORLD);
    for (int r = 0, s = 0; r < P; r++) {
      dsp[r] = s;
      s += cnt[r];
    }
    MPI_Allgatherv(Jl, c, MPI_DOUBLE, J, cnt, dsp, MPI_DOUBLE, MPI_COMM_WORLD);
    res->ms = median(tw, repeat);
    res->cpu_ms = median(tc, repeat);
    ks_grid_moments_of(g, J, &res->mo);
    double stp = 0;
    ks_collision_mpi_stats(op, &res->ffts, NULL, NULL, NULL, NULL);
    rc = ks_collision_mpi_time_transpose(op, 7, &stp);
    res->tr_ms = median(ttr, repeat);
    res->ex_ms = median(tex, repeat);
    res->wait_ms = median(twt, repeat);
    res->transpose_ms = 1e3 * stp;
    /* slabs: FFTs x one bare transpose; items: the two exchanges */
    res->share = P == 1 || res->ms <= 0 ? 0.0
                 : split == KS_MPI_ITEMS ? res->ex_ms / res->ms : res->ffts * res->transpose_ms / res->ms;
    res->fft_ms = 0; /* no serial FFT bound for the distributed transforms */
    ks_collision_mpi_symmetry(op, NULL, &res->order, &res->fund);
    ks_collision_mpi_get_options(op, &res->used);
  }
  free(Jl);
  free(tw);
  free(tc);
  free(ttr);
  free(tex);
  free(twt);
  free(cnt);
  free(dsp);
  ks_collision_mpi_free(&op);
  return rc;
}
#endif

static int bench(const op_args *a) {
  char path[4096], png[4096], comment[512];
  if (ks_cli_make_outdir(a->out)) return KS_EXIT_FAIL;
  if (ks_path_join(path, sizeof path, a->out, "operator_bench.tsv") ||
      ks_path_join(png, sizeof png, a->out, "operator_bench.png")) {
    ks_cli_error("option --out: path too long");
    return KS_EXIT_USAGE;
  }
  static const char *const cols[] = {"dim", "N", "L", "alpha", "dirs", "rank", "lr_tol",
                                     "ms_median", "cpu_ms_median", "fft_bound_ms", "ffts",
                                     "err_moments", "err_pointwise", "lr_weight"};
  double load[3] = {0, 0, 0};
  FILE *lf = fopen("/proc/loadavg", "r");
  if (lf) {
    if (fscanf(lf, "%lf %lf %lf", &load[0], &load[1], &load[2]) != 3) load[0] = -1;
    fclose(lf);
  }
  snprintf(comment, sizeof comment,
           "kinsolve operator --bench: threads %d, repeats %d (medians), FFTW_MEASURE, "
           "symmetry %s (Gaussian input), direction set %s, "
           "load average at start %.2f %.2f %.2f\n"
           "err_moments: max over Delta* in {0,0.15,0.5} of rel. errors of M2, M4 (3.14, A3); "
           "err_pointwise: max|J-J_ref|/max phi at Delta*=0.5, J_ref = same grid, dense quadrature",
           a->threads, a->repeat, ks_symmetry_name(a->sym == KS_SYM_AUTO ? KS_SYM_FULL : a->sym),
           ks_dir_set_name(a->dirset ? a->dirset : KS_DIRS_PRODUCT), load[0], load[1], load[2]);
  ks_tsv *t = NULL;
  if (ks_tsv_open(&t, path, 14, cols, comment)) {
    ks_cli_error("cannot write %s", path);
    return KS_EXIT_FAIL;
  }
  const double Ds[3] = {0.0, 0.15, 0.5};
  const double als[3] = {1.0, 0.8, 0.5};
  const int d2N[3] = {32, 64, 128}, d3N[2] = {16, 32};
  const int d2dirs[4] = {8, 16, 24, 32}, d3dirs[3] = {32, 72, 128};
  /* last entry: weighted SVD (lr_weight = 1) */
  const double tols2[4] = {1e-5, 1e-7, 1e-9, 1e-8}, tols3[3] = {1e-4, 1e-6, 1e-5};
  int rc = 0;
  for (int d = 2; d <= 3 && !rc; d++) {
    int nN = d == 2 ? (a->quick ? 1 : 3) : (a->quick ? 1 : 2);
    for (int iN = 0; iN < nN && !rc; iN++) {
      int N = d == 2 ? d2N[a->quick ? 0 : iN] : d3N[a->quick ? 0 : iN];
      ks_grid g = {d, N, ks_grid_default_L(d, N)};
      size_t tot = ks_grid_size(&g);
      double *phi = malloc(8 * tot), *J = malloc(8 * tot), *Jr = malloc(8 * tot);
      ks_init init = {.kind = KS_INIT_GAUSS};
      if (!phi || !J || !Jr || ks_grid_fill_init(&g, &init, phi)) rc = KS_ENOMEM;
      double pmax = 0;
      for (size_t k = 0; k < tot && !rc; k++) pmax = fmax(pmax, phi[k]);
      for (int ia = 0; ia < 3 && !rc; ia++) {
        if (d == 3 && ia == 1) continue;
        ks_model m = ks_model_default();
        m.dim = d;
        m.alpha = als[ia];
        /* reference: dense directions, tight low-rank cut */
        ks_collision_options o;
        ks_collision_options_default(&g, &o);
        o.fftw_flags = FFTW_ESTIMATE;
        o.threads = a->threads;
        o.n_dirs = d == 2 ? 64 : 200;
        o.lr_tol = d == 2 ? 1e-12 : 1e-9;
        op_result res;
        if (a->quick) o.n_dirs = d == 2 ? 32 : 72;
        rc = run_one(&g, &m, &o, phi, 0.5, 1, Jr, &res, NULL);
        int nd = d == 2 ? 4 : 3, nt = m.alpha < 1 ? (d == 2 ? 4 : 3) : 1;
        if (a->quick) nd = 2, nt = 1;
        for (int id = 0; id < nd && !rc; id++)
          for (int it = 0; it < nt && !rc; it++) {
            ks_collision_options_default(&g, &o);
            o.threads = a->threads;
            o.symmetry = a->sym == KS_SYM_AUTO ? KS_SYM_FULL : a->sym; /* Gaussian input */
            o.dir_set = a->dirset;
            o.n_dirs = d == 2 ? d2dirs[id] : d3dirs[id];
            if (m.alpha < 1) o.lr_tol = d == 2 ? tols2[it] : tols3[it];
            if (m.alpha < 1 && it == nt - 1 && !a->quick) o.lr_weight = 1;
            ks_collision *op = NULL;
            rc = run_one(&g, &m, &o, phi, 0.5, a->repeat, J, &res, &op);
            if (rc) break;
            double ep = 0;
            for (size_t k = 0; k < tot; k++) ep = fmax(ep, fabs(J[k] - Jr[k]));
            ep /= pmax;
            double em = 0;
            for (int iD = 0; iD < 3 && !rc; iD++) {
              rc = ks_collision_apply(op, phi, Ds[iD], J);
              ks_grid_moments mo;
              ks_grid_moments_of(&g, J, &mo);
              double M2, M4;
              gauss_exact(d, m.alpha, Ds[iD], &M2, &M4);
              em = fmax(em, fmax(rel_err(mo.m2, M2), rel_err(mo.m4, M4)));
            }
            ks_collision_free(&op);
            double row[14] = {d, N, g.L, m.alpha, res.used.n_dirs, res.used.n_rank,
                              m.alpha < 1 ? o.lr_tol : 0, res.ms, res.cpu_ms, res.fft_ms,
                              res.ffts, em, ep, o.lr_weight > 0};
            fprintf(stderr, "bench: d=%d N=%d alpha=%.1f dirs=%d rank=%d%s: %.3f ms (FFT bound %.3f) "
                    "err_mom %.2e err_pt %.2e\n", d, N, m.alpha, res.used.n_dirs,
                    res.used.n_rank, o.lr_weight > 0 ? " (weighted)" : "", res.ms, res.fft_ms, em, ep);
            if (!rc) rc = ks_tsv_row(t, row);
          }
      }
      free(phi);
      free(J);
      free(Jr);
    }
  }
  if (rc) {
    ks_cli_error("benchmark failed: %s", ks_strerror(rc));
    ks_tsv_finish(t, ks_strerror(rc));
    ks_tsv_free(&t);
    return KS_EXIT_FAIL;
  }
  if (ks_tsv_finish(t, NULL)) {
    ks_tsv_free(&t);
    ks_cli_error("cannot write %s", path);
    return KS_EXIT_FAIL;
  }
  ks_tsv_free(&t);
  char script[12288];
  snprintf(script, sizeof script,
           "set multiplot layout 1,2 title 'kinsolve spectral collision operator (medians; machine shared by other jobs)'\n"
           "set logscale xy\nset grid\nset key bottom left font ',9'\n"
           "set xlabel 'CPU ms per apply (one thread; wall time in the TSV)'\nset format y '1e%%L'\n"
           "f = file0\n"
           "do for [col in '12 13'] {\n"
           "  c = int(col)\n"
           "  set ylabel (c == 12 ? 'Gaussian moment error (M2, M4)' : 'pointwise error / max phi')\n"
           "  plot f u ($1==2&&$2==32?$9:1/0):(column(c)>1e-16?column(c):1e-16) w p pt 6 t 'd=2 N=32', \\\n"
           "       f u ($1==2&&$2==64?$9:1/0):(column(c)>1e-16?column(c):1e-16) w p pt 7 t 'd=2 N=64', \\\n"
           "       f u ($1==2&&$2==128?$9:1/0):(column(c)>1e-16?column(c):1e-16) w p pt 5 t 'd=2 N=128', \\\n"
           "       f u ($1==3&&$2==16?$9:1/0):(column(c)>1e-16?column(c):1e-16) w p pt 8 t 'd=3 N=16', \\\n"
           "       f u ($1==3&&$2==32?$9:1/0):(column(c)>1e-16?column(c):1e-16) w p pt 9 t 'd=3 N=32'\n"
           "}\nunset multiplot\n");
  const char *files[] = {path};
  int prc = ks_plot_png(png, 1400, 600, script, 1, files);
  if (prc == KS_EUNSUPPORTED) fprintf(stderr, "kinsolve: warning: gnuplot not installed, no PNG\n");
  else if (prc) {
    ks_cli_error("gnuplot failed for %s", png);
    return KS_EXIT_FAIL;
  }
  if (a->json) {
    json_object *j = json_object_new_object();
    json_object_object_add(j, "tsv", json_object_new_string(path));
    json_object_object_add(j, "png", json_object_new_string(png));
    ks_cli_print_json(j);
  }
  return KS_EXIT_OK;
}

int ks_cmd_operator(int argc, char **argv) {
  op_args a;
  memset(&a, 0, sizeof a);
  a.model = ks_model_default();
  a.grid = 64;
  a.threads = 1;
  a.repeat = 5;
  a.delta = 0.15;
  a.init = "gauss";
  int rc = parse(argc, argv, &a);
  if (rc < 0) return KS_EXIT_OK;
  if (rc) return rc;
  char msg[256];
  ks_init init;
  if (ks_init_parse(a.init, a.model.dim, &init, msg, sizeof msg) != KS_OK) {
    ks_cli_error("option --init: '%s': %s", a.init, msg);
    return KS_EXIT_USAGE;
  }
  if (init.kind == KS_INIT_FILE) {
    ks_cli_error("option --init: '%s': the operator command supports gauss, square, "
                 "bigauss:TX,TY[,TZ]", a.init);
    return KS_EXIT_USAGE;
  }
  if (a.bench) {
    if (a.repeat < 5) a.repeat = 7;
    return bench(&a);
  }
  ks_grid g = {a.model.dim, a.grid, a.L};
  {
    double R = a.R > 0 ? a.R : 2 * a.L / (1 + M_SQRT2);
    if (a.delta + 0.5 * R > a.L) /* post-collision shift beyond the box: see ks_collision.h */
      fprintf(stderr, "kinsolve: warning: Delta* = %g needs L >= Delta* + R/2 = %g "
              "(got L = %g): the gain wraps around the periodic box\n", a.delta,
              a.delta + 0.5 * R, a.L);
  }
  ks_collision_options o;
  ks_collision_options_default(&g, &o);
  o.dir_set = a.dirset;
  if (a.dirs) o.n_dirs = a.dirs;
  o.n_rank = a.rank;
  if (a.lr_tol > 0) o.lr_tol = a.lr_tol;
  if (a.weighted) o.lr_weight = 1;
  o.R = a.R;
  o.R_perp = a.Rp;
  o.threads = a.threads;
  o.conservative = a.nocorr ? -1 : 1;
  o.fftw_flags = a.estimate ? FFTW_ESTIMATE : a.patient ? FFTW_PATIENT : FFTW_MEASURE;
  {
    char why[256];
    if (ks_collision_options_check(&g, &a.model, &o, why, sizeof why) != KS_OK) {
      ks_cli_error("collision operator: %s", why);
      return KS_EXIT_USAGE;
    }
  }
  size_t tot = ks_grid_size(&g);
  { /* the operator (twice with --compare-full) and 4 grid arrays */
    size_t mem = 0;
    if (ks_collision_memory_estimate(&g, &a.model, &o, &mem) == KS_OK) {
      char what[128];
      snprintf(what, sizeof what, "operator (grid %d^%d)", g.n, g.dim);
      if (ks_cli_memory_guard("operator", what, 2 * mem + 4 * tot * sizeof(double))) return KS_EXIT_USAGE;
    }
  }
  double *phi = malloc(sizeof(double) * tot), *J = malloc(sizeof(double) * tot);
  if (!phi || !J || ks_grid_fill_init(&g, &init, phi)) {
    free(phi);
    free(J);
    ks_cli_error("cannot set up the initial state");
    return KS_EXIT_FAIL;
  }
  {
    int grp;
    double asym = 0;
    if (ks_symmetry_resolve(&g, &init, phi, a.sym, &grp, &asym) != KS_OK) {
      ks_cli_error("option --symmetry %s: the state '%s' does not have this group (measured "
                   "asymmetry max|phi(gc) - phi(c)|/max phi = %.3g; its group: %s)",
                   ks_symmetry_name(a.sym), a.init, asym, ks_symmetry_name(grp));
      free(phi);
      free(J);
      return KS_EXIT_USAGE;
    }
    o.symmetry = grp;
  }
  op_result res;
  memset(&res, 0, sizeof res);
  const int distributed = ks_par_enabled() && a.model.dim == 3;
#ifdef KS_HAVE_MPI
  if (distributed) rc = run_one_mpi(&g, &a.model, &o, a.split, phi, a.delta, a.repeat, J, &res);
  else
#endif
    rc = run_one(&g, &a.model, &o, phi, a.delta, a.repeat, J, &res, NULL);
  free(phi);
  free(J);
  if (rc) {
    ks_cli_error("collision operator failed: %s", ks_strerror(rc));
    return KS_EXIT_FAIL;
  }
  const double *p = res.mo.mom;
  double mom = sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
  int exact = init.kind == KS_INIT_GAUSS && a.model.kernel == KS_KERNEL_HARD;
  double M2 = 0, M4 = 0;
  if (exact) {
    gauss_exact(a.model.dim, a.model.alpha, a.delta, &M2, &M4);
    M2 *= a.model.ge;
    M4 *= a.model.ge;
  }
  if (a.json) {
    json_object *j = json_object_new_object();
    json_object_object_add(j, "dim", json_object_new_int(a.model.dim));
    json_object_object_add(j, "grid", json_object_new_int(a.grid));
    json_object_object_add(j, "L", ks_cli_json_num(a.L));
    json_object_object_add(j, "R", ks_cli_json_num(res.used.R));
    json_object_object_add(j, "R_perp", ks_cli_json_num(res.used.R_perp));
    json_object_object_add(j, "alpha", ks_cli_json_num(a.model.alpha));
    json_object_object_add(j, "delta_star", ks_cli_json_num(a.delta));
    json_object_object_add(j, "kernel", json_object_new_string(
                                            a.model.kernel == KS_KERNEL_HARD ? "hard" : "maxwell"));
    json_object_object_add(j, "init", json_object_new_string(a.init));
    json_object_object_add(j, "dirs", json_object_new_int(res.used.n_dirs));
    json_object_object_add(j, "rank", json_object_new_int(res.used.n_rank));
    json_object_object_add(j, "threads", json_object_new_int(distributed ? 1 : a.threads)); /* one per rank */
    json_object_object_add(j, "symmetry", json_object_new_string(ks_symmetry_name(res.used.symmetry)));
    json_object_object_add(j, "group_order", json_object_new_int(res.order));
    json_object_object_add(j, "fund_dirs", json_object_new_int(res.fund));
    json_object_object_add(j, "dir_set", json_object_new_string(ks_dir_set_name(res.used.dir_set)));
    json_object_object_add(j, "M2", ks_cli_json_num(res.mo.m2));
    json_object_object_add(j, "M4", ks_cli_json_num(res.mo.m4));
    json_object_object_add(j, "Mxx", ks_cli_json_num(res.mo.mxx));
    json_object_object_add(j, "mass", ks_cli_json_num(res.mo.mass));
    json_object_object_add(j, "momentum", ks_cli_json_num(mom));
    json_object_object_add(j, "ms_per_apply", ks_cli_json_num(res.ms));
    json_object_object_add(j, "cpu_ms_per_apply", ks_cli_json_num(res.cpu_ms));
    json_object_object_add(j, "repeat", json_object_new_int(a.repeat));
    json_object_object_add(j, "ffts_per_apply", json_object_new_int(res.ffts));
    json_object_object_add(j, "fft_bound_ms", ks_cli_json_num(res.fft_ms));
    json_object_object_add(j, "ranks", json_object_new_int(ks_par_size()));
    if (distributed) { /* FFTW-MPI slabs (ks_collision_mpi.h); times per apply, rank 0 */
      json_object_object_add(j, "operator", json_object_new_string("distributed"));
      json_object_object_add(j, "mpi_split", json_object_new_string(a.split ? "items" : "slabs"));
      json_object_object_add(j, "mpi_transform_ms_per_apply", ks_cli_json_num(res.tr_ms));
      json_object_object_add(j, "mpi_exchange_ms_per_apply", ks_cli_json_num(res.ex_ms));
      json_object_object_add(j, "mpi_wait_ms_per_apply", ks_cli_json_num(res.wait_ms));
      json_object_object_add(j, "mpi_transpose_ms", ks_cli_json_num(res.transpose_ms));
      json_object_object_add(j, "mpi_comm_share", ks_cli_json_num(res.share));
    }
    if (exact) {
      json_object_object_add(j, "M2_exact", ks_cli_json_num(M2));
      json_object_object_add(j, "M4_exact", ks_cli_json_num(M4));
      json_object_object_add(j, "Mxx_exact", ks_cli_json_num(M2 / a.model.dim));
      json_object_object_add(j, "M2_error", ks_cli_json_num(rel_err(res.mo.m2, M2)));
      json_object_object_add(j, "M4_error", ks_cli_json_num(rel_err(res.mo.m4, M4)));
      json_object_object_add(j, "Mxx_error",
                             ks_cli_json_num(rel_err(res.mo.mxx, M2 / a.model.dim)));
    }
    ks_cli_print_json(j);
  } else if (ks_par_rank() == 0) {
    printf("operator: d=%d N=%d L=%g R=%g alpha=%g Delta*=%g dirs=%d (%s) rank=%d symmetry=%s "
           "(order %d, %d fundamental directions)\n", a.model.dim, a.grid, a.L, res.used.R,
           a.model.alpha, a.delta, res.used.n_dirs, ks_dir_set_name(res.used.dir_set), res.used.n_rank,
           ks_symmetry_name(res.used.symmetry), res.order, res.fund);
    printf("M2 %.15g\nM4 %.15g\nMxx %.15g\nmass %.3g\nmomentum %.3g\n", res.mo.m2, res.mo.m4,
           res.mo.mxx, res.mo.mass, mom);
    if (exact)
      printf("M2_exact %.15g (error %.3g)\nM4_exact %.15g (error %.3g)\n", M2,
             rel_err(res.mo.m2, M2), M4, rel_err(res.mo.m4, M4));
    printf("ms_per_apply %.4g (median of %d; FFT bound %.4g ms, %d FFTs)\n", res.ms, a.repeat,
           res.fft_ms, res.ffts);
    if (distributed)
      printf("distributed over %d ranks: transforms %.4g ms, other exchanges %.4g ms (and %.4g ms waiting) "
             "per apply; one transpose %.4g ms; communication share %.3g\n", ks_par_size(), res.tr_ms,
             res.ex_ms, res.wait_ms, res.transpose_ms, res.share);
  }
  return KS_EXIT_OK;
}
