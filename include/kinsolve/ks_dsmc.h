/* ks_dsmc.h — homogeneous direct simulation Monte Carlo (DSMC) of the Delta
 * model (paper Sec. IV): N particles without positions, collision rule
 * (2.1)-(2.2), R independent trajectories, ensemble averages with standard
 * errors of T (2.10), Delta* (2.15), a2 (3.11), a3, the collisions per
 * particle and s (3.19).
 *
 * Collision rate.  The homogeneous Enskog equation in the units of
 * ks_model.h (m = Delta = 1, t in l/Delta, l = 1/(n sigma^{d-1}), so that
 * n sigma^{d-1} = 1) is
 *   df/dt(v1) = g_e sigma^{d-1} int dv2 int dn [gain - theta(g.n)(g.n) f(v1) f(v2)],
 * g = v1 - v2, n the unit vector from 1 to 2 at contact (approaching pairs
 * have g.n > 0).  Writing f = n phi, particle 1 collides at the rate
 *   nu(v1) = g_e n sigma^{d-1} int dv2 phi(v2) int dn theta(g.n) g.n
 *          = g_e beta_d <|v1 - v2|>,   beta_d = int_{g.n>0} ghat.n dn = 2 (d=2), pi (d=3).
 * With N particles this is realised by giving each unordered pair (i,j) and
 * direction n the rate (g_e/(N-1)) theta(g_ij.n) g_ij.n dn: particle i then
 * collides at g_e beta_d times the mean of |g_ij| over the N-1 others, the
 * Boltzmann frequency of the empirical distribution (no (N-1)/N deficit).
 * Total rate: (g_e/(N-1)) beta_d sum_{i<j} |g_ij|.
 *
 * Algorithm (exact continuous time, no time step).  A majorant G >= max_{i<j}
 * |g_ij| (G = v_(1) + v_(2), the two largest speeds, kept as running upper
 * bounds: raised exactly whenever a collision produces a faster particle —
 * the Delta kick can increase |g| — and recomputed exactly at segment ends)
 * gives the candidate rate Lambda = N g_e beta_d G / 2.  Candidates form a
 * Poisson process of rate Lambda; each picks a uniform pair and is accepted
 * with probability |g|/G; an accepted pair takes n from the exact density
 * theta(ghat.n) ghat.n / beta_d (d = 3: n = (ghat + w)/|ghat + w| with w
 * uniform on the sphere; d = 2: sin of the angle to ghat uniform in
 * [-1, 1]).  The number of candidates in a time segment is drawn as a Poisson
 * variable; when G must be raised mid-segment the time of that candidate is
 * its order statistic (Beta distributed) and a new segment starts there.
 * This samples the Markov jump process exactly (thinning), so there is no
 * time-step bias.  Remaining O(1/N) effects: finite-N correlations,
 * momentum conservation (<|g_ij|> is larger by ~ sqrt(N/(N-1))).
 *
 * Random numbers: Random123 Philox4x32-10, key = seed, counter = (draw
 * index, trajectory, stream), so trajectory r is the same whatever the
 * thread count; ensemble sums are merged in trajectory order, so output is
 * bitwise reproducible for any number of threads.
 *
 * Statistics.  Per trajectory r and output time: m_k = (1/N) sum_i |v_i - V|^k
 * (k = 2, 4, 6; V the mean velocity), T_r = m_2/d, collisions per particle
 * 2 C_r / N, s_r = int sqrt(2 T_r) dt (estimated without bias from the
 * candidate counts).  T, collisions and s are ensemble means with the
 * standard error sd/sqrt(R).  a2 and a3 are pooled ratio estimators,
 * a2 = ks_a2_from_raw(<m2>, <m4>) with <.> the ensemble mean: the mean of
 * per-trajectory ratios m4/m2^2 is biased by O(1/N) (from the fluctuations
 * of m2 in the denominator: -2/(N d) for Gaussian samples), the pooled ratio
 * only by O(1/(N R)).  Its standard error is the delta method with the
 * covariance of (m2, m4, m6) across trajectories.
 *
 * Histograms (optional): density of |c| = |v - V| / sqrt(2 T_r), pooled over
 * particles and trajectories, at each output time. */
#ifndef KS_DSMC_H
#define KS_DSMC_H

#include <stddef.h>
#include <stdint.h>

#include "kinsolve/ks_model.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ks_dsmc ks_dsmc;

typedef struct ks_dsmc_options {
  ks_model model;   /* dim, alpha, ge; kernel HARD (or MAXWELL for validation) */
  double delta;     /* Delta in velocity units: 1 (the model) or 0 (switched off) */
  long particles;   /* N, KS_DSMC_PARTICLES_MIN .. MAX */
  long runs;        /* R trajectories, KS_DSMC_RUNS_MIN .. MAX */
  uint64_t seed;
  int threads;      /* OpenMP threads, 0 = OpenMP default */
  double tmax;      /* output times t_k = k tmax / nout, k = 0 .. nout */
  int nout;         /* 1 .. 100000 */
  ks_init init;     /* gauss, square or bigauss (not file) */
  double T0;        /* initial temperature (m Delta^2) */
  int rescale_T0;   /* 1: rescale each trajectory so that T(0) = T0 exactly;
                       0 (default): only the factor sqrt(N/(N-1)) after the
                       momentum removal, so that <T(0)> = T0 and a Gaussian
                       stays exactly Gaussian (pooled a2(0) = 0 exactly) */
  int hist_bins;    /* 0 = no histograms; else bins of |c| on [0, hist_cmax] */
  double hist_cmax;
  double t_switch;        /* > 0: alpha becomes alpha_switch at t = t_switch (a
                             protocol of the Kovacs scene); 0 (default): never */
  double alpha_switch;    /* 0 < alpha_switch <= 1 when t_switch > 0 */
  double majorant_factor; /* 1 .. 100 (default 1): G is multiplied by it; any
                             value gives the same process (thinning), only
                             slower — used to test that exactness */
} ks_dsmc_options;

/* Defaults: d = 2, alpha = 0.8, ge = 1, delta = 1, N = 1000, R = 5000,
 * seed 1, tmax 4, nout 40, gauss, T0 = 200, no histograms (cmax 6),
 * majorant_factor 1. */
ks_dsmc_options ks_dsmc_options_default(void);

typedef struct ks_dsmc_results {
  int nt;                 /* nout + 1 output times */
  const double *t;
  const double *T, *T_se;
  const double *delta_star;      /* 1/sqrt(2 T) */
  const double *a2, *a2_se;
  const double *a3, *a3_se;
  const double *coll, *coll_se;  /* collisions per particle since t = 0 */
  const double *s, *s_se;        /* s of (3.19): int sqrt(2T) dt (no g_e) */
  int hist_bins;
  double hist_cmax;
  const double *hist;     /* [nt * hist_bins]: density of |c| (integrates to 1) */
  const double *hist_se;  /* Poisson error of each bin */
  long particles, runs;
  double collisions;      /* accepted collisions, all trajectories */
  double candidates;      /* candidate pairs tested */
  double restarts;        /* segments restarted because G had to be raised */
  double wall_seconds;    /* of ks_dsmc_run */
  int threads;            /* threads used */
} ks_dsmc_results;

/* Called from the calling thread after each block of trajectories. */
typedef void (*ks_dsmc_progress_fn)(long done, long total, void *user);

/* Valid ranges (written only here). */
#define KS_DSMC_PARTICLES_MIN 2
#define KS_DSMC_PARTICLES_MAX 10000000L
#define KS_DSMC_RUNS_MIN 2
#define KS_DSMC_RUNS_MAX 1000000000L
#define KS_DSMC_NOUT_MAX 100000
#define KS_DSMC_HIST_BINS_MAX 100000
/* Checks every field; msg (may be NULL) names the field and the value,
 * e.g. "particles = 1: must be 2 <= particles <= 10000000". */
int ks_dsmc_options_check(const ks_dsmc_options *opt, char *msg, size_t msglen);

/* Bytes ks_dsmc_create would allocate (the particles in flight: threads x
 * N x d velocities; block records; sums; histograms), without allocating.
 * threads = 0: OpenMP's default count.  Checks the options like create. */
int ks_dsmc_memory_estimate(const ks_dsmc_options *opt, size_t *bytes, char *msg, size_t msglen);
/* Validates the options (ks_dsmc_options_check, message in msg) and
 * allocates every workspace. */
int ks_dsmc_create(const ks_dsmc_options *opt, ks_dsmc **out, char *msg, size_t msglen);
/* Runs the ensemble; *res points into the handle (valid until the next run
 * or free).  progress may be NULL. */
int ks_dsmc_run(ks_dsmc *h, const ks_dsmc_results **res, ks_dsmc_progress_fn progress,
                void *user);
/* The stop path: fn (NULL = none) is called from the calling thread after
 * each block of trajectories (the progress granularity, about 4e5
 * particle-trajectories) with the runs done so far; any status but KS_OK
 * stops the ensemble there.  ks_dsmc_run then returns that status with *res
 * holding the statistics of the completed runs (res->runs of them; every
 * output time present), or *res untouched if fewer than 2 runs completed. */
typedef int (*ks_dsmc_check_fn)(long done, long total, void *user);
int ks_dsmc_set_check(ks_dsmc *h, ks_dsmc_check_fn fn, void *user);
void ks_dsmc_free(ks_dsmc **h);
/* The handle's last error (one line), "no error" if none. */
const char *ks_dsmc_error(const ks_dsmc *h);

/* Sharing one ensemble between processes (ranks 0..size-1 of an MPI job;
 * the message layer is the caller's: src/app/par.c).  Each rank creates the
 * same handle (same options), sets the partition and calls ks_dsmc_run; in
 * each block of n trajectories rank p runs those of
 * ks_dsmc_partition_range(n, p, size), then allgather(buf, n, len, user)
 * must leave on every rank the whole buf (n records of len doubles, record i
 * filled by the rank owning i); allsum(v, n, user) sums n counts over the
 * ranks in place.  Every rank then accumulates all records in trajectory
 * order, so the results are bitwise those of one process, on every rank.
 * Both functions return 0 on success.  size 1 (the default): alone. */
typedef struct ks_dsmc_partition {
  int rank, size;
  int (*allgather)(double *buf, long n, size_t len, void *user);
  int (*allsum)(uint64_t *v, size_t n, void *user);
  void *user;
} ks_dsmc_partition;
/* The items [*lo, *hi) of n that rank `rank` of `size` owns (contiguous,
 * sizes differ by at most one). */
void ks_dsmc_partition_range(long n, int rank, int size, long *lo, long *hi);
int ks_dsmc_set_partition(ks_dsmc *h, const ks_dsmc_partition *p);

/* Building blocks, exposed for the unit tests. */
/* One collision of the pair (v1, v2) with unit n from 1 to 2 and g.n > 0
 * (the paper's sigma-hat is -n): v1' = v1 - ((1+alpha)/2 (g.n) + delta) n,
 * v2' = v2 + (...) n, through ks_collide().  Afterwards g'.n = -alpha g.n - 2 delta. */
void ks_dsmc_collide(int dim, double alpha, double delta, double *v1, double *v2,
                     const double *n);
/* Direction n with density theta(ghat.n) ghat.n / beta_d given g (|g| > 0)
 * and uniforms u[0..1] in (0,1) (d = 2 uses u[0]; d = 3 draws w from
 * u[0], u[1] and returns 0 when (u0, u1) must be rejected, else 1). */
int ks_dsmc_sample_direction(int dim, const double *g, const double *u, double *n);

#ifdef __cplusplus
}
#endif
#endif
