/* ks_collision_mpi.h — the collision operator n*J_B[phi] of eq. (3.7)
 * (ks_collision.h, same method and options) distributed over the ranks of an
 * MPI communicator with FFTW-MPI slab transforms, d = 3.  Only in builds
 * with -DKS_MPI=ON (KS_HAVE_MPI); docs/mpi.md.
 *
 * Each rank holds the x-slab [x0, x0 + n0) of the grid: n0 n^2 doubles,
 * row-major like the serial arrays (rank r's slab is the part of the serial
 * array from x0 n^2 on).  The half-complex modes are the y-slab of the
 * transposed layout (FFTW_MPI_TRANSPOSED_OUT/IN); the direction tables are
 * stored only for them.  The caller has called MPI_Init and
 * fftw_mpi_init (app layer).  Every function marked collective must be
 * called by every rank of the communicator in the same order.
 *
 * Symmetry (options.symmetry, as in ks_collision.h): with a group, one
 * direction per orbit is evaluated; the average over the group maps slabs to
 * each other, so it is done on the whole grid after an MPI_Allgatherv of phi
 * and of J (2 n^3 doubles received per rank and apply).  Without a group
 * (KS_SYM_NONE) every direction has its own table (no rotation sharing: the
 * 90-degree rotations mix the y-slabs).  One thread per rank
 * (options.threads is ignored).
 *
 * Two ways to split the work (ks_mpi_split):
 *  - KS_MPI_SLABS: the above; every FFT is distributed (one global transpose
 *    each, 2 + 2 P n_f or 2 + 4 P n_pair per apply), tables / ranks;
 *  - KS_MPI_ITEMS: the gain items (fundamental direction x rank term, or
 *    direction pair) are split in contiguous blocks over the ranks; every
 *    rank runs local serial FFTs on the whole grid and holds all tables (the
 *    serial operator's memory on every rank); per apply one MPI_Allgatherv of
 *    phi and one MPI_Allreduce of n^3 doubles.  At most as many busy ranks
 *    as items.
 * Both give the serial J up to round-off, on the same slabs. */
#ifndef KS_COLLISION_MPI_H
#define KS_COLLISION_MPI_H

#include <mpi.h>
#include <stddef.h>

#include "kinsolve/ks_collision.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ks_collision_mpi ks_collision_mpi;

typedef enum { KS_MPI_SLABS = 0, KS_MPI_ITEMS = 1 } ks_mpi_split;

/* Collective.  Same arguments and checks as ks_collision_create, d = 3 only
 * (KS_EUNSUPPORTED otherwise); every rank passes the same values.  A
 * failure on any rank is returned on every rank. */
int ks_collision_mpi_create(const ks_grid *grid, const ks_model *model,
                            const ks_collision_options *opt, MPI_Comm comm, int split,
                            ks_collision_mpi **out);
/* The rank's x-slab: n0 planes from x0 (n0 may be 0). */
int ks_collision_mpi_slab(const ks_collision_mpi *op, ptrdiff_t *n0, ptrdiff_t *x0);
/* Collective.  J = n* J_B[phi] times model->ge on the rank's slab (phi, J:
 * n0 n^2 doubles each, not aliased), with the mass/momentum correction
 * summed over all ranks (MPI_Allreduce of 17 numbers). */
int ks_collision_mpi_apply(ks_collision_mpi *op, const double *phi, double delta_star, double *J);
/* As ks_collision_symmetry and ks_collision_get_options. */
int ks_collision_mpi_symmetry(const ks_collision_mpi *op, int *group, int *order, int *fund_dirs);
void ks_collision_mpi_get_options(const ks_collision_mpi *op, ks_collision_options *o);
/* Counts and times of this rank since create (pointers may be NULL): FFTs
 * per apply, applies, seconds inside the distributed transforms (the
 * fftw_execute calls of the MPI plans: local FFTs and the transposes; 0 for
 * KS_MPI_ITEMS), and seconds in the other exchanges (the gathers for the
 * symmetry average, the correction's MPI_Allreduce; KS_MPI_ITEMS: the gather
 * of phi and the MPI_Allreduce of the gain), and seconds at the barrier
 * before each of those exchanges (waiting for slower ranks). */
int ks_collision_mpi_stats(const ks_collision_mpi *op, int *ffts_per_apply, long *applies,
                           double *sec_transforms, double *sec_exchange, double *sec_wait);
/* Collective.  Median over `repeat` (>= 1) runs of the global transpose
 * that one distributed transform contains (an FFTW-MPI transpose plan of the
 * same n x n x (n/2+1) complex array): the communication part of one FFT
 * (KS_MPI_SLABS; 0 for KS_MPI_ITEMS). */
int ks_collision_mpi_time_transpose(ks_collision_mpi *op, int repeat, double *sec);
void ks_collision_mpi_free(ks_collision_mpi **op);

#ifdef __cplusplus
}
#endif
#endif
