/* par.c — the ranks of an MPI job (ks_par.h, docs/mpi.md): start and end,
 * agreement on a status, independent tasks split in blocks, and the exchange
 * that lets the ranks share one DSMC ensemble (ks_dsmc_set_partition).  Only
 * MPI collectives of MPI_COMM_WORLD; no message layer of our own.  Built
 * without KS_HAVE_MPI it is the one-rank stub. */
#include "kinsolve/ks_par.h"

#include "kinsolve/ks_io.h"

#include <limits.h>
#include <stdint.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

#ifdef KS_HAVE_MPI
#include <fftw3-mpi.h>
#include <mpi.h>

static int par_rank = 0, par_size = 1, par_on = 0;
static int par_agreed = 0; /* the last failure went through ks_par_agree */
static double par_comm = 0.0, par_wait = 0.0;
static long par_ncoll = 0; /* collective calls made by this process */
static double par_t0 = 0.0; /* MPI_Wtime at ks_par_init */

int ks_par_enabled(void) { return 1; }

int ks_par_init(int *argc, char ***argv) {
  int inited = 0;
  MPI_Initialized(&inited);
  if (!inited && MPI_Init(argc, argv) != MPI_SUCCESS) return KS_EIO;
  /* errors of MPI calls abort the job (MPI's default): never a hang */
  MPI_Comm_rank(MPI_COMM_WORLD, &par_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &par_size);
  par_on = 1;
  /* FFTW's MPI layer, for the distributed 3D operator (ks_collision_mpi.h): after
     its thread layer, once per process */
  if (!fftw_init_threads()) return KS_EUNSUPPORTED;
  fftw_mpi_init();
  par_t0 = MPI_Wtime();
  if (par_rank != 0) ks_io_set_writer(0);
  return KS_OK;
}

int ks_par_finish(int rc) {
  if (!par_on) return rc;
  /* Bad input (status 2) before any collective comes from parsing the same
   * command line on every rank: each rank ends by itself.  (Under mpirun a
   * rank that did not fail would be stopped by the non-zero exit anyway.) */
  const int usage_before_any = rc == 2 && par_ncoll == 0;
  if (rc != 0 && !par_agreed && par_size > 1 && !usage_before_any) {
    /* a failure the others may not know of: they may wait in a collective */
    fflush(stdout);
    fflush(stderr);
    MPI_Abort(MPI_COMM_WORLD, rc);
  }
  if (par_size > 1) { /* where rank 0's time went, for strong-scaling studies (docs/mpi.md) */
    const double wall = MPI_Wtime() - par_t0;
    if (par_rank == 0)
      fprintf(stderr, "kinsolve: MPI %d ranks: rank 0 wall %.3f s, exchanges %.4f s, waiting for other ranks %.3f s\n",
              par_size, wall, par_comm, par_wait);
  }
  fftw_mpi_cleanup(); /* every plan is destroyed by now */
  MPI_Finalize();
  par_on = 0;
  return rc;
}

int ks_par_rank(void) { return par_rank; }
int ks_par_size(void) { return par_size; }

int ks_par_agree(int rc, char *msg, size_t msglen, int *who) {
  return ks_par_agree_key(rc, par_rank, msg, msglen, who);
}

int ks_par_agree_key(int rc, long key, char *msg, size_t msglen, int *who) {
  if (who) *who = 0;
  if (!par_on || par_size == 1) {
    par_agreed = rc != 0;
    return rc;
  }
  par_ncoll++;
  /* the lowest (key, rank) among the failing ranks */
  struct {
    long key;
    int rank;
  } mine = {rc ? key : LONG_MAX, rc ? par_rank : par_size}, best;
  MPI_Allreduce(&mine, &best, 1, MPI_LONG_INT, MPI_MINLOC, MPI_COMM_WORLD);
  const int first = best.rank;
  if (best.key == LONG_MAX && first >= par_size) {
    par_agreed = 0;
    return 0;
  }
  int st = rc;
  MPI_Bcast(&st, 1, MPI_INT, first, MPI_COMM_WORLD);
  char buf[1024] = "";
  if (par_rank == first && msg) snprintf(buf, sizeof buf, "%s", msg);
  MPI_Bcast(buf, (int)sizeof buf, MPI_CHAR, first, MPI_COMM_WORLD);
  if (msg && msglen) snprintf(msg, msglen, "%s", buf);
  if (who) *who = first;
  par_agreed = 1;
  return st ? st : KS_EIO;
}

double ks_par_sum(double x) {
  double y = x;
  if (par_on && par_size > 1) {
    par_ncoll++;
    MPI_Allreduce(&x, &y, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
  }
  return y;
}

int ks_par_owner(long k, long n) {
  /* the inverse of ks_dsmc_partition_range: the p with lo_p <= k < hi_p */
  for (int p = 0; p < par_size; p++) {
    long lo, hi;
    ks_dsmc_partition_range(n, p, par_size, &lo, &hi);
    if (k >= lo && k < hi) return p;
  }
  return 0;
}

/* Allgatherv of the blocks [lo_p, hi_p) of n items of `size` bytes. */
static int allgather_bytes(void *items, long n, size_t size) {
  if (par_size == 1) return 0;
  int counts[par_size], displs[par_size];
  for (int p = 0; p < par_size; p++) {
    long lo, hi;
    ks_dsmc_partition_range(n, p, par_size, &lo, &hi);
    const size_t c = (size_t)(hi - lo) * size, d = (size_t)lo * size;
    if (c > INT32_MAX || d > INT32_MAX) return KS_EINVAL;
    counts[p] = (int)c;
    displs[p] = (int)d;
  }
  par_ncoll++;
  const double t0 = MPI_Wtime();
  /* the barrier separates waiting for the slowest rank from the transfer */
  MPI_Barrier(MPI_COMM_WORLD);
  const double t1 = MPI_Wtime();
  const int e = MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, items, counts, displs, MPI_BYTE,
                               MPI_COMM_WORLD);
  const double t2 = MPI_Wtime();
  par_wait += t1 - t0;
  par_comm += t2 - t1;
  return e == MPI_SUCCESS ? 0 : KS_EIO;
}

int ks_par_allgather_items(void *items, long n, size_t size) {
  return allgather_bytes(items, n, size);
}

int ks_par_owner_cyclic(long k) { return (int)(k % par_size); }

int ks_par_allgather_cyclic(void *items, long n, size_t size) {
  if (par_size == 1 || n < 1) return 0;
  /* rank p's items p, p + P, ... are packed into its contiguous block of a
   * buffer ordered by rank: block p holds the count(p) items of rank p */
  char *buf = malloc((size_t)n * size), *it = items;
  int counts[par_size], displs[par_size];
  if (!buf) return KS_ENOMEM;
  long off = 0;
  for (int p = 0; p < par_size; p++) {
    const long c = p < n ? (n - 1 - p) / par_size + 1 : 0;
    if ((size_t)c * size > INT32_MAX || (size_t)off * size > INT32_MAX) {
      free(buf);
      return KS_EINVAL;
    }
    counts[p] = (int)((size_t)c * size);
    displs[p] = (int)((size_t)off * size);
    for (long j = 0; p == par_rank && j < c; j++)
      memcpy(buf + (size_t)(off + j) * size, it + (size_t)(p + j * par_size) * size, size);
    off += c;
  }
  par_ncoll++;
  const double t0 = MPI_Wtime();
  MPI_Barrier(MPI_COMM_WORLD);
  const double t1 = MPI_Wtime();
  const int e = MPI_Allgatherv(MPI_IN_PLACE, 0, MPI_DATATYPE_NULL, buf, counts, displs, MPI_BYTE,
                               MPI_COMM_WORLD);
  par_wait += t1 - t0;
  par_comm += MPI_Wtime() - t1;
  for (int p = 0; e == MPI_SUCCESS && p < par_size; p++)
    for (long j = 0; j < counts[p] / (long)size; j++)
      memcpy(it + (size_t)(p + j * par_size) * size, buf + (size_t)displs[p] + (size_t)j * size, size);
  free(buf);
  return e == MPI_SUCCESS ? 0 : KS_EIO;
}

static int dsmc_allgather(double *buf, long n, size_t len, void *user) {
  (void)user;
  return allgather_bytes(buf, n, len * sizeof(double));
}

static int dsmc_allsum(uint64_t *v, size_t n, void *user) {
  (void)user;
  if (n > INT32_MAX) return KS_EINVAL;
  par_ncoll++;
  const double t0 = MPI_Wtime();
  const int e = MPI_Allreduce(MPI_IN_PLACE, v, (int)n, MPI_UINT64_T, MPI_SUM, MPI_COMM_WORLD);
  par_comm += MPI_Wtime() - t0;
  return e == MPI_SUCCESS ? 0 : KS_EIO;
}

int ks_par_flush_files(void) {
  if (par_size == 1) return 0;
  /* each rank packs its files: [path length, data length] as two uint64, path, data */
  const ks_io_file *f = NULL;
  const size_t nf = par_rank ? ks_io_captured(&f) : 0;
  size_t bytes = 0;
  for (size_t i = 0; i < nf; i++) bytes += 16 + strlen(f[i].path) + f[i].len;
  char *pack = malloc(bytes ? bytes : 1);
  int bad = !pack || bytes > INT32_MAX;
  size_t off = 0;
  for (size_t i = 0; !bad && i < nf; i++) {
    const uint64_t lp = strlen(f[i].path), ld = f[i].len;
    memcpy(pack + off, &lp, 8);
    memcpy(pack + off + 8, &ld, 8);
    memcpy(pack + off + 16, f[i].path, lp);
    memcpy(pack + off + 16 + lp, f[i].data, ld);
    off += 16 + lp + ld;
  }
  int mine = bad ? -1 : (int)bytes, sizes[par_size], displs[par_size];
  par_ncoll++;
  const double t0 = MPI_Wtime();
  MPI_Gather(&mine, 1, MPI_INT, sizes, 1, MPI_INT, 0, MPI_COMM_WORLD);
  long total = 0;
  int rc = 0;
  if (par_rank == 0)
    for (int p = 0; p < par_size; p++) {
      if (sizes[p] < 0) rc = KS_ENOMEM; /* that rank could not pack: its bytes count 0 */
      displs[p] = (int)total;
      total += sizes[p] > 0 ? sizes[p] : 0;
      if (sizes[p] < 0) sizes[p] = 0;
    }
  if (total > INT32_MAX) rc = KS_EINVAL;
  char *all = par_rank == 0 ? malloc(total > 0 && !rc ? (size_t)total : 1) : NULL;
  if (par_rank == 0 && !all) rc = KS_ENOMEM;
  if (par_rank == 0 && rc) /* receive nothing, but take part in the gather */
    for (int p = 0; p < par_size; p++) sizes[p] = displs[p] = 0;
  MPI_Gatherv(pack, bad ? 0 : (int)bytes, MPI_BYTE, all, sizes, displs, MPI_BYTE, 0, MPI_COMM_WORLD);
  par_comm += MPI_Wtime() - t0;
  free(pack);
  ks_io_captured_clear();
  if (par_rank != 0) return 0;
  for (long q = 0; !rc && q < total;) {
    uint64_t lp, ld;
    memcpy(&lp, all + q, 8);
    memcpy(&ld, all + q + 8, 8);
    char path[4096];
    if (lp >= sizeof path) {
      rc = KS_EINVAL;
      break;
    }
    memcpy(path, all + q + 16, lp);
    path[lp] = '\0';
    rc = ks_write_file_atomic(path, all + q + 16 + lp, ld);
    q += 16 + (long)lp + (long)ld;
  }
  free(all);
  return rc;
}

int ks_par_dsmc_attach(ks_dsmc *h) {
  if (!h || par_size == 1) return KS_OK;
  ks_dsmc_partition p = {par_rank, par_size, dsmc_allgather, dsmc_allsum, NULL};
  return ks_dsmc_set_partition(h, &p);
}

double ks_par_comm_seconds(void) { return par_comm; }
double ks_par_wait_seconds(void) { return par_wait; }

#else /* one rank */

int ks_par_enabled(void) { return 0; }
int ks_par_init(int *argc, char ***argv) {
  (void)argc;
  (void)argv;
  return KS_OK;
}
int ks_par_finish(int rc) { return rc; }
int ks_par_rank(void) { return 0; }
int ks_par_size(void) { return 1; }
int ks_par_agree(int rc, char *msg, size_t msglen, int *who) {
  (void)msg;
  (void)msglen;
  if (who) *who = 0;
  return rc;
}
int ks_par_agree_key(int rc, long key, char *msg, size_t msglen, int *who) {
  (void)key;
  return ks_par_agree(rc, msg, msglen, who);
}
int ks_par_owner_cyclic(long k) {
  (void)k;
  return 0;
}
int ks_par_allgather_cyclic(void *items, long n, size_t size) {
  (void)items;
  (void)n;
  (void)size;
  return 0;
}
double ks_par_sum(double x) { return x; }
int ks_par_owner(long k, long n) {
  (void)k;
  (void)n;
  return 0;
}
int ks_par_allgather_items(void *items, long n, size_t size) {
  (void)items;
  (void)n;
  (void)size;
  return 0;
}
int ks_par_dsmc_attach(ks_dsmc *h) {
  (void)h;
  return KS_OK;
}
int ks_par_flush_files(void) { return 0; }
double ks_par_comm_seconds(void) { return 0.0; }
double ks_par_wait_seconds(void) { return 0.0; }

#endif
