/* dsmc.c — homogeneous DSMC of the Delta model (paper Sec. IV): exact
 * continuous-time majorant (thinning) scheme for the Enskog collision rate,
 * collision rule (2.1)-(2.2) via ks_collide(), energy change (2.3),
 * ensembles of T (2.10), a2 (3.11), a3 and s (3.19).  The method, the units
 * and the estimators are described in ks_dsmc.h. */
#include "kinsolve/ks_dsmc.h"

#include <Random123/philox.h>
#include <gsl/gsl_randist.h>
#include <gsl/gsl_rng.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define RBUF 256        /* uint32 draws buffered per refill (64 Philox calls) */
#define SEG_CAND 4.0    /* mean candidates per particle per segment */
#define NQ 5            /* per-trajectory record: m2, m4, m6, coll/particle, s */
#define STREAM_MAIN 0u
#define STREAM_AUX 1u
#define U32_TO_01 (1.0 / 4294967296.0)

/* ---- random numbers: Philox4x32-10 keyed by the seed, counter (index, trajectory, stream) */

typedef struct {
  philox4x32_key_t key;
  uint32_t traj, stream;
  uint64_t block;
  uint32_t r[4];
  int elem;
} aux_state;

static void aux_set(void *vs, unsigned long s) {
  aux_state *st = vs;
  memset(st, 0, sizeof *st);
  st->key.v[0] = (uint32_t)s;
}

static unsigned long aux_get(void *vs) {
  aux_state *st = vs;
  if (st->elem == 0) {
    philox4x32_ctr_t c = {{(uint32_t)st->block, (uint32_t)(st->block >> 32), st->traj, st->stream}};
    philox4x32_ctr_t o = philox4x32(c, st->key);
    memcpy(st->r, o.v, sizeof st->r);
    st->block++;
    st->elem = 4;
  }
  return st->r[--st->elem];
}

static double aux_get_double(void *vs) { return ((double)aux_get(vs) + 0.5) * U32_TO_01; }

static const gsl_rng_type aux_type = {"ks_philox4x32", 0xffffffffUL, 0, sizeof(aux_state),
                                      aux_set, aux_get, aux_get_double};

typedef struct {
  double *v;         /* N x dim, particle-major (one pair = two short rows) */
  uint32_t buf[RBUF];
  int pos;
  philox4x32_key_t key;
  uint32_t traj;
  uint64_t block;
  gsl_rng *aux;
  uint64_t *hist;    /* nt x bins counts of this thread */
} workspace;

struct ks_dsmc {
  ks_dsmc_options o;
  char err[KS_MSG_MAX];   /* last error of ks_dsmc_run */
  int nt, nthreads, block;
  double *tk;
  workspace *ws;
  double *rec;            /* block x rs: per trajectory nt x NQ, then coll, cand, restarts, bad */
  size_t rs;              /* doubles per trajectory record */
  uint64_t *hcnt;         /* nt x bins histogram counts, all threads (and ranks) */
  ks_dsmc_partition part; /* ranks sharing the ensemble (size 1: alone) */
  ks_dsmc_check_fn check; /* ks_dsmc_set_check: asked after each block */
  void *check_user;
  /* Welford accumulators per output time */
  double *mean;           /* nt x NQ */
  double *com;            /* nt x NQ x NQ */
  /* results */
  double *out;            /* 12 arrays of nt */
  double *hist, *hist_se;
  ks_dsmc_results res;
};

/* Philox over consecutive counters vectorises; AVX2 doubles its speed. */
#if defined(__GNUC__) && defined(__x86_64__) && !defined(__clang__)
__attribute__((target_clones("avx2", "default")))
#endif
static void rng_refill(workspace *w) {
  for (int c = 0; c < RBUF / 4; c++) {
    const uint64_t b = w->block + (uint64_t)c;
    philox4x32_ctr_t ctr = {{(uint32_t)b, (uint32_t)(b >> 32), w->traj, STREAM_MAIN}};
    philox4x32_ctr_t o = philox4x32(ctr, w->key);
    w->buf[4 * c] = o.v[0];
    w->buf[4 * c + 1] = o.v[1];
    w->buf[4 * c + 2] = o.v[2];
    w->buf[4 * c + 3] = o.v[3];
  }
  w->block += RBUF / 4;
  w->pos = 0;
}

static inline uint32_t next32(workspace *w) {
  if (w->pos == RBUF) rng_refill(w);
  return w->buf[w->pos++];
}

static inline double next01(workspace *w) { return ((double)next32(w) + 0.5) * U32_TO_01; }

/* Exact uniform integer in [0, n) (Lemire's multiply-and-reject). */
static inline uint32_t next_below(workspace *w, uint32_t n) {
  uint64_t m = (uint64_t)next32(w) * n;
  uint32_t l = (uint32_t)m;
  if (l < n) {
    const uint32_t thr = (uint32_t)(-n) % n;
    while (l < thr) {
      m = (uint64_t)next32(w) * n;
      l = (uint32_t)m;
    }
  }
  return (uint32_t)(m >> 32);
}

/* Uniform ordered pair i != j in [0, n) x [0, n).  For n <= 65535 both come
 * from one 32-bit word: Lemire's method on each 16-bit half, the whole word
 * rejected when either half falls in its (small) rejection zone, which keeps
 * the pair exactly uniform.  thr = 2^16 mod n, thr1 = 2^16 mod (n-1). */
static inline void next_pair(workspace *w, uint32_t n, uint32_t thr, uint32_t thr1,
                             uint32_t *i, uint32_t *j) {
  if (n <= 65535u) {
    for (;;) {
      const uint32_t r = next32(w);
      const uint32_t a = (r >> 16) * n, b = (r & 0xffffu) * (n - 1);
      if ((a & 0xffffu) < thr || (b & 0xffffu) < thr1) continue;
      *i = a >> 16;
      *j = (b >> 16) + ((b >> 16) >= (a >> 16));
      return;
    }
  }
  *i = next_below(w, n);
  const uint32_t q = next_below(w, n - 1);
  *j = q + (q >= *i);
}

static void rng_seed(workspace *w, uint64_t seed, long traj) {
  w->key.v[0] = (uint32_t)seed;
  w->key.v[1] = (uint32_t)(seed >> 32);
  w->traj = (uint32_t)traj;
  w->block = 0;
  w->pos = RBUF;
  aux_state *a = w->aux->state;
  memset(a, 0, sizeof *a);
  a->key = w->key;
  a->traj = (uint32_t)traj;
  a->stream = STREAM_AUX;
}

/* ---- collision building blocks ---------------------------------------- */

void ks_dsmc_collide(int dim, double alpha, double delta, double *v1, double *v2,
                     const double *n) {
  /* ks_collide takes sigma-hat from 2 to 1, i.e. -n. */
  double m[KS_DIM_MAX];
  for (int k = 0; k < dim; k++) m[k] = -n[k];
  ks_collide(dim, alpha, delta, v1, v2, m);
}

static inline int sample_direction(int dim, const double *g, const double *u, double *n) {
  double g2 = 0.0;
  for (int k = 0; k < dim; k++) g2 += g[k] * g[k];
  const double ig = 1.0 / sqrt(g2);
  if (dim == 2) {
    /* angle theta to ghat with density cos(theta)/2: sin(theta) uniform */
    const double sn = 2.0 * u[0] - 1.0, cs = sqrt(fmax(0.0, 1.0 - sn * sn));
    const double hx = g[0] * ig, hy = g[1] * ig;
    n[0] = cs * hx - sn * hy;
    n[1] = cs * hy + sn * hx;
    return 1;
  }
  /* w uniform on S^2 (Marsaglia 1972); ghat + w normalised is cosine-distributed */
  const double x1 = 2.0 * u[0] - 1.0, x2 = 2.0 * u[1] - 1.0, q = x1 * x1 + x2 * x2;
  if (q >= 1.0) return 0;
  const double f = 2.0 * sqrt(1.0 - q);
  const double m0 = g[0] * ig + f * x1, m1 = g[1] * ig + f * x2, m2 = g[2] * ig + 1.0 - 2.0 * q;
  const double mm = m0 * m0 + m1 * m1 + m2 * m2;
  if (!(mm > 1e-300)) return 0;
  const double im = 1.0 / sqrt(mm);
  n[0] = m0 * im;
  n[1] = m1 * im;
  n[2] = m2 * im;
  return 1;
}

int ks_dsmc_sample_direction(int dim, const double *g, const double *u, double *n) {
  return sample_direction(dim, g, u, n);
}

/* ---- options ------------------------------------------------------------ */

ks_dsmc_options ks_dsmc_options_default(void) {
  ks_dsmc_options o;
  memset(&o, 0, sizeof o);
  o.model = ks_model_default();
  o.delta = 1.0;
  o.particles = 1000;
  o.runs = 5000;
  o.seed = 1;
  o.threads = 0;
  o.tmax = 4.0;
  o.nout = 40;
  o.init.kind = KS_INIT_GAUSS;
  o.init.temp[0] = o.init.temp[1] = o.init.temp[2] = 1.0;
  o.T0 = 200.0;
  o.rescale_T0 = 0;
  o.hist_bins = 0;
  o.hist_cmax = 6.0;
  o.majorant_factor = 1.0;
  return o;
}

int ks_dsmc_options_check(const ks_dsmc_options *o, char *msg, size_t len) {
  char w[KS_MSG_MAX] = "";
  if (!o) snprintf(w, sizeof w, "options: NULL");
  else if (ks_model_check(&o->model, w, sizeof w) != KS_OK) {
  } else if (!(o->delta >= 0.0 && o->delta <= 1e6))
    snprintf(w, sizeof w, "delta = %g: must be 0 <= delta <= 1e6", o->delta);
  else if (o->particles < KS_DSMC_PARTICLES_MIN || o->particles > KS_DSMC_PARTICLES_MAX)
    snprintf(w, sizeof w, "particles = %ld: must be %d <= particles <= %ld", o->particles,
             KS_DSMC_PARTICLES_MIN, (long)KS_DSMC_PARTICLES_MAX);
  else if (o->runs < KS_DSMC_RUNS_MIN || o->runs > KS_DSMC_RUNS_MAX)
    snprintf(w, sizeof w, "runs = %ld: must be %d <= runs <= %ld", o->runs, KS_DSMC_RUNS_MIN,
             (long)KS_DSMC_RUNS_MAX);
  else if (o->threads < 0) snprintf(w, sizeof w, "threads = %d: must be >= 0", o->threads);
  else if (!(o->tmax > 0.0 && o->tmax <= 1e9)) snprintf(w, sizeof w, "tmax = %g: must be 0 < tmax <= 1e9", o->tmax);
  else if (o->nout < 1 || o->nout > KS_DSMC_NOUT_MAX)
    snprintf(w, sizeof w, "nout = %d: must be 1 <= nout <= %d", o->nout, KS_DSMC_NOUT_MAX);
  else if (o->init.kind == KS_INIT_FILE)
    snprintf(w, sizeof w, "init = file:%.400s: DSMC initial states are gauss, square, bigauss", o->init.path);
  else if (o->init.kind != KS_INIT_GAUSS && o->init.kind != KS_INIT_SQUARE && o->init.kind != KS_INIT_BIGAUSS &&
           o->init.kind != KS_INIT_SONINE)
    snprintf(w, sizeof w, "init = %d: unknown initial state", (int)o->init.kind);
  else if (o->init.kind == KS_INIT_BIGAUSS &&
           !(o->init.temp[0] > 0 && o->init.temp[1] > 0 && (o->model.dim == 2 || o->init.temp[2] > 0)))
    snprintf(w, sizeof w, "init = bigauss:%g,%g,%g: temperatures must be > 0", o->init.temp[0],
             o->init.temp[1], o->init.temp[2]);
  else if (!(o->t_switch >= 0.0 && o->t_switch <= 1e9))
    snprintf(w, sizeof w, "t_switch = %g: must be 0 (none) or 0 < t_switch <= 1e9", o->t_switch);
  else if (o->t_switch > 0 && !(o->alpha_switch > 0.0 && o->alpha_switch <= 1.0))
    snprintf(w, sizeof w, "alpha_switch = %g: must be 0 < alpha_switch <= 1", o->alpha_switch);
  else if (o->init.kind == KS_INIT_SONINE &&
           !(o->init.a2 >= 0.0 && o->init.a2 <= ks_init_sonine_a2_max(o->model.dim)))
    snprintf(w, sizeof w, "init = sonine:%g: A2 must be 0 <= A2 <= %g (the distribution is negative elsewhere)",
             o->init.a2, ks_init_sonine_a2_max(o->model.dim));
  else if (!(o->T0 > 0.0 && o->T0 <= 1e12)) snprintf(w, sizeof w, "T0 = %g: must be 0 < T0 <= 1e12", o->T0);
  else if (o->hist_bins < 0 || o->hist_bins > KS_DSMC_HIST_BINS_MAX)
    snprintf(w, sizeof w, "hist_bins = %d: must be 0 <= hist_bins <= %d", o->hist_bins, KS_DSMC_HIST_BINS_MAX);
  else if (o->hist_bins > 0 && !(o->hist_cmax > 0.0 && o->hist_cmax <= 1e3))
    snprintf(w, sizeof w, "hist_cmax = %g: must be 0 < hist_cmax <= 1000", o->hist_cmax);
  else if (!(o->majorant_factor >= 1.0 && o->majorant_factor <= 100.0))
    snprintf(w, sizeof w, "majorant_factor = %g: must be 1 <= majorant_factor <= 100", o->majorant_factor);
  if (w[0]) {
    if (msg && len) snprintf(msg, len, "%s", w);
    return KS_EINVAL;
  }
  return KS_OK;
}

const char *ks_dsmc_error(const ks_dsmc *h) { return h && h->err[0] ? h->err : "no error"; }

void ks_dsmc_free(ks_dsmc **hp) {
  if (!hp || !*hp) return;
  ks_dsmc *h = *hp;
  if (h->ws) {
    for (int i = 0; i < h->nthreads; i++) {
      free(h->ws[i].v);
      free(h->ws[i].hist);
      if (h->ws[i].aux) gsl_rng_free(h->ws[i].aux);
    }
    free(h->ws);
  }
  free(h->tk);
  free(h->rec);
  free(h->hcnt);
  free(h->mean);
  free(h->com);
  free(h->out);
  free(h->hist);
  free(h->hist_se);
  free(h);
  *hp = NULL;
}

/* Trajectories per block (all ranks together): bounded record memory,
 * progress reported about every 4e5 particle-trajectories per rank, at least
 * 8 per thread (load balance).  The block size changes no result: the
 * ensemble sums run over the trajectories in order whatever it is. */
static int block_size(const ks_dsmc *h, int ranks) {
  const ks_dsmc_options *opt = &h->o;
  long b = 400000L / opt->particles;
  if (b > 256) b = 256;
  if (b < 8L * h->nthreads) b = 8L * h->nthreads;
  b *= ranks;
  const long bmem = 4000000L / (long)h->rs;
  if (b > bmem) b = bmem;
  if (b < (long)h->nthreads * ranks) b = (long)h->nthreads * ranks;
  if (b > opt->runs) b = opt->runs;
  return (int)b;
}

int ks_dsmc_memory_estimate(const ks_dsmc_options *opt, size_t *bytes, char *msg, size_t msglen) {
  if (!opt || !bytes) return KS_EINVAL;
  *bytes = 0;
  int rc = ks_dsmc_options_check(opt, msg, msglen);
  if (rc) return rc;
  int T = opt->threads > 0 ? opt->threads : omp_get_max_threads();
  if (T < 1) T = 1;
  const size_t nt = (size_t)opt->nout + 1, nb = (size_t)opt->hist_bins, r8 = sizeof(double);
  const size_t rs = nt * NQ + 4; /* one trajectory record, as ks_dsmc_create sets it */
  long blk = 400000L / opt->particles; /* block_size with one rank */
  if (blk > 256) blk = 256;
  if (blk < 8L * T) blk = 8L * T;
  if (blk > 4000000L / (long)rs) blk = 4000000L / (long)rs;
  if (blk < T) blk = T;
  if (blk > opt->runs) blk = opt->runs;
  /* per thread: the particles in flight (N d velocities), a histogram, a generator */
  size_t b = (size_t)T * ((size_t)opt->particles * (size_t)opt->model.dim * r8 + nt * nb * 8 + 4096);
  b += (size_t)blk * rs * r8;                                 /* block records */
  b += nt * (1 + NQ + NQ * NQ + 12) * r8 + 3 * nt * nb * r8;  /* times, sums, results, counts */
  *bytes = b;
  return KS_OK;
}

void ks_dsmc_partition_range(long n, int rank, int size, long *lo, long *hi) {
  if (size < 1) size = 1;
  *lo = (long)((long long)n * rank / size);
  *hi = (long)((long long)n * (rank + 1) / size);
}

int ks_dsmc_set_partition(ks_dsmc *h, const ks_dsmc_partition *p) {
  if (!h || !p || p->size < 1 || p->rank < 0 || p->rank >= p->size ||
      (p->size > 1 && (!p->allgather || !p->allsum))) {
    if (h) snprintf(h->err, sizeof h->err, "partition: rank %d of %d or missing exchange functions",
                    p ? p->rank : -1, p ? p->size : 0);
    return KS_EINVAL;
  }
  const int b = block_size(h, p->size);
  if (b != h->block) {
    double *r = realloc(h->rec, (size_t)b * h->rs * sizeof *r);
    if (!r) {
      snprintf(h->err, sizeof h->err, "partition: out of memory for %d trajectory records", b);
      return KS_ENOMEM;
    }
    h->rec = r;
    h->block = b;
  }
  h->part = *p;
  return KS_OK;
}

int ks_dsmc_create(const ks_dsmc_options *opt, ks_dsmc **out, char *msg, size_t msglen) {
  if (!opt || !out) return KS_EINVAL;
  *out = NULL;
  int rc = ks_dsmc_options_check(opt, msg, msglen);
  if (rc) return rc;
  ks_dsmc *h = calloc(1, sizeof *h);
  if (!h) return KS_ENOMEM;
  h->o = *opt;
  h->nt = opt->nout + 1;
  h->nthreads = opt->threads > 0 ? opt->threads : omp_get_max_threads();
  if (h->nthreads < 1) h->nthreads = 1;
  h->part.rank = 0;
  h->part.size = 1;
  h->rs = (size_t)h->nt * NQ + 4;
  h->block = block_size(h, 1);
  const size_t nt = (size_t)h->nt, nb = (size_t)opt->hist_bins;
  const size_t nv = (size_t)opt->particles * (size_t)opt->model.dim;
  h->tk = malloc(nt * sizeof *h->tk);
  h->ws = calloc((size_t)h->nthreads, sizeof *h->ws);
  h->rec = malloc((size_t)h->block * h->rs * sizeof *h->rec);
  h->mean = malloc(nt * NQ * sizeof *h->mean);
  h->com = malloc(nt * NQ * NQ * sizeof *h->com);
  h->out = malloc(12 * nt * sizeof *h->out);
  if (nb) {
    h->hist = malloc(nt * nb * sizeof *h->hist);
    h->hist_se = malloc(nt * nb * sizeof *h->hist_se);
    h->hcnt = malloc(nt * nb * sizeof *h->hcnt);
  }
  int bad = !h->tk || !h->ws || !h->rec || !h->mean ||
            !h->com || !h->out || (nb && (!h->hist || !h->hist_se || !h->hcnt));
  for (int i = 0; !bad && i < h->nthreads; i++) {
    h->ws[i].v = malloc(nv * sizeof(double));
    h->ws[i].aux = gsl_rng_alloc(&aux_type);
    if (nb) h->ws[i].hist = calloc(nt * nb, sizeof(uint64_t));
    bad = !h->ws[i].v || !h->ws[i].aux || (nb && !h->ws[i].hist);
  }
  if (bad) {
    ks_dsmc_free(&h);
    if (msg && msglen) snprintf(msg, msglen, "out of memory");
    return KS_ENOMEM;
  }
  for (int k = 0; k < h->nt; k++) h->tk[k] = opt->tmax * k / opt->nout;
  h->tk[h->nt - 1] = opt->tmax;
  *out = h;
  return KS_OK;
}

/* ---- one trajectory ------------------------------------------------------ */

/* Moments of v - V and, optionally, the |c| histogram; writes m2, m4, m6. */
static void record_moments(const ks_dsmc *h, const double *v, double *rec, uint64_t *hist) {
  const int d = h->o.model.dim;
  const long N = h->o.particles;
  double V[KS_DIM_MAX] = {0.0, 0.0, 0.0};
  for (long i = 0; i < N; i++)
    for (int k = 0; k < d; k++) V[k] += v[i * d + k];
  for (int k = 0; k < d; k++) V[k] /= (double)N;
  double m2 = 0.0, m4 = 0.0, m6 = 0.0;
  for (long i = 0; i < N; i++) {
    double c2 = 0.0;
    for (int k = 0; k < d; k++) {
      const double x = v[i * d + k] - V[k];
      c2 += x * x;
    }
    m2 += c2;
    m4 += c2 * c2;
    m6 += c2 * c2 * c2;
  }
  m2 /= (double)N;
  m4 /= (double)N;
  m6 /= (double)N;
  rec[0] = m2;
  rec[1] = m4;
  rec[2] = m6;
  if (hist && m2 > 0.0) {
    const int nb = h->o.hist_bins;
    const double scale = nb / (h->o.hist_cmax * sqrt(2.0 * m2 / d));
    for (long i = 0; i < N; i++) {
      double c2 = 0.0;
      for (int k = 0; k < d; k++) {
        const double x = v[i * d + k] - V[k];
        c2 += x * x;
      }
      const double b = sqrt(c2) * scale;
      if (b < nb) hist[(int)b]++;
    }
  }
}

static double sample_component(const ks_dsmc *h, gsl_rng *r, int k) {
  switch (h->o.init.kind) {
  case KS_INIT_SQUARE: {
    const double a = ks_init_square_halfwidth();
    return a * (2.0 * gsl_rng_uniform(r) - 1.0);
  }
  case KS_INIT_BIGAUSS: return gsl_ran_gaussian_ziggurat(r, sqrt(0.5 * h->o.init.temp[k]));
  default: return gsl_ran_gaussian_ziggurat(r, sqrt(0.5));
  }
}

/* sonine:A2 in scaled units: x = c^2 has density ~ x^{h-1} e^{-x} (b0 - b1 x + b2 x^2),
 * h = d/2, the Gamma(h) density times 1 + A2 S^(2)(x).  Exact rejection from
 * the mixture of Gamma(h) and Gamma(h+2) with weights b0 Gamma(h) : b2 Gamma(h+2),
 * accepted with probability (b0 - b1 x + b2 x^2)/(b0 + b2 x^2) (in [0, 1] for
 * 0 <= A2 <= 4/(d+2)); the direction is uniform.  Writes d components. */
static void sample_sonine(const ks_dsmc *h, gsl_rng *r, double *c) {
  const int d = h->o.model.dim;
  const double hh = 0.5 * d, a = h->o.init.a2;
  const double b0 = 1.0 + a * hh * (hh + 1.0) / 2.0, b1 = a * (hh + 1.0), b2 = 0.5 * a;
  const double p2 = b2 * hh * (hh + 1.0) / (b0 + b2 * hh * (hh + 1.0)); /* Gamma(h+2)/Gamma(h) = h(h+1) */
  double x;
  for (;;) {
    x = gsl_ran_gamma(r, gsl_rng_uniform(r) < p2 ? hh + 2.0 : hh, 1.0);
    if (gsl_rng_uniform(r) * (b0 + b2 * x * x) <= b0 - b1 * x + b2 * x * x) break;
  }
  double n2 = 0.0;
  do {
    n2 = 0.0;
    for (int k = 0; k < d; k++) {
      c[k] = gsl_ran_gaussian_ziggurat(r, 1.0);
      n2 += c[k] * c[k];
    }
  } while (!(n2 > 0.0));
  const double f = sqrt(x / n2);
  for (int k = 0; k < d; k++) c[k] *= f;
}

/* Top-two speed bounds: s1 >= s2 are speeds (not squared). */
static void top_two_exact(const double *v, long N, int d, double *s1, double *s2) {
  double a = 0.0, b = 0.0;
  for (long i = 0; i < N; i++) {
    double q = 0.0;
    for (int k = 0; k < d; k++) q += v[i * d + k] * v[i * d + k];
    if (q > b) {
      if (q > a) {
        b = a;
        a = q;
      } else {
        b = q;
      }
    }
  }
  *s1 = sqrt(a);
  *s2 = sqrt(b);
}

static int run_trajectory(const ks_dsmc *h, workspace *w, long traj, double *rec,
                          uint64_t *ncoll, uint64_t *ncand, uint64_t *nrest) {
  const ks_dsmc_options *o = &h->o;
  const int d = o->model.dim, nb = o->hist_bins;
  const long N = o->particles;
  double alpha = o->model.alpha;
  const double delta = o->delta, ge = o->model.ge;
  int switched = !(o->t_switch > 0);
  const int hard = o->model.kernel == KS_KERNEL_HARD;
  const double mfac = o->majorant_factor;
  double *v = w->v;
  rng_seed(w, o->seed, traj);

  /* initial state: scaled c with <c^2> = d/2, times v0; momentum removed */
  const double v0 = sqrt(2.0 * o->T0);
  double V[KS_DIM_MAX] = {0.0, 0.0, 0.0};
  for (long i = 0; i < N; i++) {
    double cs[KS_DIM_MAX];
    if (o->init.kind == KS_INIT_SONINE) sample_sonine(h, w->aux, cs);
    for (int k = 0; k < d; k++) {
      const double x = v0 * (o->init.kind == KS_INIT_SONINE ? cs[k] : sample_component(h, w->aux, k));
      v[i * d + k] = x;
      V[k] += x;
    }
  }
  for (int k = 0; k < d; k++) V[k] /= (double)N;
  double E = 0.0;
  for (long i = 0; i < N; i++)
    for (int k = 0; k < d; k++) {
      v[i * d + k] -= V[k];
      E += v[i * d + k] * v[i * d + k];
    }
  const double fac = o->rescale_T0 ? sqrt(o->T0 * d * (double)N / E) : sqrt((double)N / (N - 1.0));
  E = 0.0;
  for (long i = 0; i < N * d; i++) {
    v[i] *= fac;
    E += v[i] * v[i];
  }
  E *= 0.5;

  record_moments(h, v, rec, nb ? w->hist : NULL);
  rec[3] = rec[4] = 0.0;

  const double beta = ks_half_sphere_cos_integral(d);
  const double rate_per_G = 0.5 * N * ge * beta; /* Lambda = rate_per_G * G */
  const double e2T = 4.0 / ((double)N * d);     /* 2T = e2T * E (V = 0) */
  const uint32_t uN = (uint32_t)N;
  const uint32_t thrN = N <= 65535 ? 65536u % uN : 0, thrN1 = N <= 65535 ? 65536u % (uN - 1) : 0;
  double s1, s2;
  top_two_exact(v, N, d, &s1, &s2);
  double t = 0.0, s = 0.0;
  uint64_t C = 0, cand = 0, rest = 0;
  int bad = 0;

  for (int ko = 1; ko < h->nt; ko++) {
    const double t_out = h->tk[ko];
   segment: ;
    /* the alpha switch is a break point like an output time */
    const double t_end = !switched && o->t_switch < t_out ? o->t_switch : t_out;
    while (t < t_end) {
      const double G = hard ? mfac * (s1 + s2) : 1.0;
      const double G2 = G * G, lam = rate_per_G * G;
      if (!(lam > 0.0)) {
        s += (t_end - t) * sqrt(fmax(0.0, e2T * E));
        t = t_end;
        break;
      }
      double seg_end = t + SEG_CAND * (double)N / lam;
      if (!(seg_end < t_end)) seg_end = t_end;
      const unsigned int K = gsl_ran_poisson(w->aux, lam * (seg_end - t));
      double w_cur = sqrt(fmax(0.0, e2T * E)), sum_w = 0.0;
      unsigned int last = 0, stop = 0;
      double s2sq = s2 * s2;
      for (unsigned int kk = 1; kk <= K; kk++) {
        uint32_t i, j;
        next_pair(w, uN, thrN, thrN1, &i, &j);
        double *vi = v + (size_t)i * d, *vj = v + (size_t)j * d;
        double g[KS_DIM_MAX], g2 = 0.0;
        for (int k = 0; k < d; k++) {
          g[k] = vi[k] - vj[k];
          g2 += g[k] * g[k];
        }
        const double u = next01(w);
        if (hard ? u * u * G2 >= g2 : g2 == 0.0) continue;
        double n[KS_DIM_MAX], uu[2] = {0.5, 0.5};
        do {
          uu[0] = next01(w);
          if (d == 3) uu[1] = next01(w);
        } while (!sample_direction(d, g, uu, n));
        double gn = 0.0;
        for (int k = 0; k < d; k++) {
          gn += g[k] * n[k];
          n[k] = -n[k]; /* ks_collide takes sigma-hat = -n */
        }
        ks_collide(d, alpha, delta, vi, vj, n);
        /* sigma-hat = -n, so v12.sigma-hat = -gn in (2.3) */
        sum_w += w_cur * (double)(kk - last);
        last = kk;
        E += ks_collision_energy_change(alpha, delta, -gn);
        C++;
        w_cur = sqrt(fmax(0.0, e2T * E));
        double q1 = 0.0, q2 = 0.0;
        for (int k = 0; k < d; k++) {
          q1 += vi[k] * vi[k];
          q2 += vj[k] * vj[k];
        }
        if (q1 > s2sq || q2 > s2sq) {
          /* raise the top-two bounds with the new speeds: G grows, restart */
          const double a = sqrt(q1), b = sqrt(q2);
          const double hi = a > b ? a : b, lo = a > b ? b : a;
          if (hi > s1) {
            s2 = lo > s1 ? lo : s1;
            s1 = hi;
          } else {
            s2 = hi;
          }
          s2sq = s2 * s2;
          stop = kk;
          break;
        }
      }
      if (stop) {
        const double tau = t + (seg_end - t) * gsl_ran_beta(w->aux, stop, K - stop + 1.0);
        s += (tau - t) / stop * sum_w;
        cand += stop;
        rest++;
        t = tau;
      } else {
        sum_w += w_cur * (double)(K + 1 - last);
        s += (seg_end - t) / (K + 1.0) * sum_w;
        cand += K;
        t = seg_end;
        if (hard) top_two_exact(v, N, d, &s1, &s2);
      }
    }
    if (t_end < t_out) {
      switched = 1;
      alpha = o->alpha_switch;
      goto segment;
    }
    double *r = rec + (size_t)ko * NQ;
    record_moments(h, v, r, nb ? w->hist + (size_t)ko * nb : NULL);
    r[3] = 2.0 * (double)C / (double)N;
    r[4] = s;
    E = 0.5 * r[0] * N; /* resynchronise (V = 0 up to round-off) */
    if (!isfinite(r[0]) || !isfinite(r[1]) || !isfinite(r[2]) || !isfinite(s)) bad = 1;
  }
  *ncoll = C;
  *ncand = cand;
  *nrest = rest;
  return bad;
}

/* ---- ensemble ------------------------------------------------------------ */

static void welford_add(double *mean, double *com, double n, const double *x) {
  double dx[NQ];
  for (int a = 0; a < NQ; a++) {
    dx[a] = x[a] - mean[a];
    mean[a] += dx[a] / n;
  }
  for (int a = 0; a < NQ; a++)
    for (int b = 0; b < NQ; b++) com[a * NQ + b] += dx[a] * (x[b] - mean[b]);
}

/* g^T Cov g / R for the first three components (m2, m4, m6). */
static double delta_var(const double *com, double R, const double *g) {
  double s = 0.0;
  for (int a = 0; a < 3; a++)
    for (int b = 0; b < 3; b++) s += g[a] * g[b] * com[a * NQ + b];
  return s / ((R - 1.0) * R);
}

int ks_dsmc_run(ks_dsmc *h, const ks_dsmc_results **res, ks_dsmc_progress_fn progress,
                void *user) {
  if (!h || !res) return KS_EINVAL;
  const ks_dsmc_options *o = &h->o;
  const int nt = h->nt, nb = o->hist_bins, d = o->model.dim;
  const long R = o->runs;
  const double t_start = omp_get_wtime();
  memset(h->mean, 0, (size_t)nt * NQ * sizeof *h->mean);
  memset(h->com, 0, (size_t)nt * NQ * NQ * sizeof *h->com);
  for (int i = 0; i < h->nthreads; i++)
    if (nb) memset(h->ws[i].hist, 0, (size_t)nt * nb * sizeof(uint64_t));
  double ncoll = 0.0, ncand = 0.0, nrest = 0.0;
  int failed = 0, stop = KS_OK;
  long done = 0;

  const size_t rs = h->rs, nq = (size_t)nt * NQ;
  const ks_dsmc_partition *P = &h->part;
  for (long b0 = 0; b0 < R && !failed && !stop; b0 += h->block) {
    const long nblk = (R - b0 < h->block) ? R - b0 : h->block;
    long lo, hi; /* this rank's share of the block */
    ks_dsmc_partition_range(nblk, P->rank, P->size, &lo, &hi);
#pragma omp parallel for schedule(dynamic, 1) num_threads(h->nthreads)
    for (long r = lo; r < hi; r++) {
      workspace *w = &h->ws[omp_get_thread_num()];
      double *rec = h->rec + (size_t)r * rs;
      uint64_t c = 0, ca = 0, re = 0;
      const int bad = run_trajectory(h, w, b0 + r, rec, &c, &ca, &re);
      rec[nq] = (double)c;
      rec[nq + 1] = (double)ca;
      rec[nq + 2] = (double)re;
      rec[nq + 3] = bad;
    }
    /* every rank gets the whole block, then sums it in trajectory order */
    if (P->size > 1 && P->allgather(h->rec, nblk, rs, P->user)) {
      snprintf(h->err, sizeof h->err, "partition: exchange of trajectories %ld..%ld failed", b0,
               b0 + nblk - 1);
      return KS_EIO;
    }
    for (long r = 0; r < nblk; r++) {
      const double *rec = h->rec + (size_t)r * rs;
      if (rec[nq + 3] != 0.0) failed = 1;
      const double n = (double)(b0 + r + 1);
      for (int k = 0; k < nt; k++)
        welford_add(h->mean + k * NQ, h->com + (size_t)k * NQ * NQ, n, rec + (size_t)k * NQ);
      ncoll += rec[nq];
      ncand += rec[nq + 1];
      nrest += rec[nq + 2];
    }
    done = b0 + nblk;
    if (progress) progress(done, R, user);
    if (h->check && done < R) stop = h->check(done, R, h->check_user);
  }
  if (failed) {
    snprintf(h->err, sizeof h->err, "trajectory: non-finite velocities (runs %ld..%ld); no results", 0L, R - 1);
    return KS_ENUMERIC;
  }
  if (stop) {
    snprintf(h->err, sizeof h->err, "stopped on request after %ld of %ld runs%s", done, R,
             done < 2 ? "; no results (fewer than 2 runs)" : "");
    if (done < 2) return stop;
  }

  double *A = h->out;
  double *t = A, *T = A + nt, *Tse = A + 2 * nt, *ds = A + 3 * nt, *a2 = A + 4 * nt,
         *a2se = A + 5 * nt, *a3 = A + 6 * nt, *a3se = A + 7 * nt, *cl = A + 8 * nt,
         *clse = A + 9 * nt, *s = A + 10 * nt, *sse = A + 11 * nt;
  const double Rd = (double)done, k6 = (double)d * d / ((d + 2.0) * (d + 4.0));
  for (int k = 0; k < nt; k++) {
    const double *m = h->mean + k * NQ, *c = h->com + (size_t)k * NQ * NQ;
    const double M2 = m[0], M4 = m[1], M6 = m[2];
    t[k] = h->tk[k];
    T[k] = M2 / d;
    Tse[k] = sqrt(fmax(0.0, c[0]) / ((Rd - 1.0) * Rd)) / d;
    ds[k] = ks_delta_star_from_T(T[k]);
    a2[k] = ks_a2_from_raw(d, M2, M4);
    a3[k] = ks_a3_from_raw(d, M2, M4, M6);
    const double g2a[3] = {-2.0 * d * M4 / ((d + 2.0) * M2 * M2 * M2), d / ((d + 2.0) * M2 * M2),
                           0.0};
    const double g3a[3] = {3.0 * g2a[0] + 3.0 * k6 * M6 / (M2 * M2 * M2 * M2), 3.0 * g2a[1],
                           -k6 / (M2 * M2 * M2)};
    a2se[k] = sqrt(fmax(0.0, delta_var(c, Rd, g2a)));
    a3se[k] = sqrt(fmax(0.0, delta_var(c, Rd, g3a)));
    cl[k] = m[3];
    clse[k] = sqrt(fmax(0.0, c[3 * NQ + 3]) / ((Rd - 1.0) * Rd));
    s[k] = m[4];
    sse[k] = sqrt(fmax(0.0, c[4 * NQ + 4]) / ((Rd - 1.0) * Rd));
    if (!isfinite(T[k]) || !isfinite(a2[k]) || !isfinite(a3[k])) return KS_ENUMERIC;
  }
  if (nb) {
    const double width = o->hist_cmax / nb, norm = 1.0 / ((double)o->particles * Rd * width);
    const size_t nh = (size_t)nt * nb;
    for (size_t q = 0; q < nh; q++) {
      uint64_t cnt = 0;
      for (int i = 0; i < h->nthreads; i++) cnt += h->ws[i].hist[q];
      h->hcnt[q] = cnt;
    }
    /* integer counts: the sum over ranks is exact in any order */
    if (P->size > 1 && P->allsum(h->hcnt, nh, P->user)) {
      snprintf(h->err, sizeof h->err, "partition: exchange of the histogram counts failed");
      return KS_EIO;
    }
    for (size_t q = 0; q < nh; q++) {
      h->hist[q] = (double)h->hcnt[q] * norm;
      h->hist_se[q] = sqrt((double)h->hcnt[q]) * norm;
    }
  }
  ks_dsmc_results *o_res = &h->res;
  o_res->nt = nt;
  o_res->t = t;
  o_res->T = T;
  o_res->T_se = Tse;
  o_res->delta_star = ds;
  o_res->a2 = a2;
  o_res->a2_se = a2se;
  o_res->a3 = a3;
  o_res->a3_se = a3se;
  o_res->coll = cl;
  o_res->coll_se = clse;
  o_res->s = s;
  o_res->s_se = sse;
  o_res->hist_bins = nb;
  o_res->hist_cmax = o->hist_cmax;
  o_res->hist = nb ? h->hist : NULL;
  o_res->hist_se = nb ? h->hist_se : NULL;
  o_res->particles = o->particles;
  o_res->runs = done; /* < o->runs when stopped */
  o_res->collisions = ncoll;
  o_res->candidates = ncand;
  o_res->restarts = nrest;
  o_res->wall_seconds = omp_get_wtime() - t_start;
  o_res->threads = h->nthreads;
  *res = o_res;
  return stop;
}

int ks_dsmc_set_check(ks_dsmc *h, ks_dsmc_check_fn fn, void *user) {
  if (!h) return KS_EINVAL;
  h->check = fn;
  h->check_user = user;
  return KS_OK;
}
