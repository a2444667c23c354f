/* test_par_fail.c — run under mpirun -np 2 (tests/mpi.cmake): a failure on
 * rank 1 only must end the whole job non-zero, with rank 1's message, and
 * never hang.
 *   agreed:   rank 1 fails, every rank passes its status through
 *             ks_par_agree; every rank must then hold rank 1's status and
 *             message (checked here), and rank 0 prints it.
 *   unagreed: rank 1 returns at once while rank 0 waits in a collective;
 *             ks_par_finish must abort the job (the CTest TIMEOUT catches a
 *             hang).
 * The injected failure lives only in this test program. */
#include "kinsolve/ks_par.h"

#include <stdio.h>
#include <string.h>

int main(int argc, char **argv) {
  if (ks_par_init(&argc, &argv) != 0) return 3;
  const int unagreed = argc > 1 && strcmp(argv[1], "unagreed") == 0;
  const int me = ks_par_rank();
  if (ks_par_size() != 2) {
    fprintf(stderr, "test_par_fail: needs 2 ranks, has %d\n", ks_par_size());
    return ks_par_finish(3);
  }
  char msg[256] = "";
  int rc = 0;
  if (me == 1) {
    rc = 1; /* KS_EIO-like run-time failure of rank 1 alone */
    snprintf(msg, sizeof msg, "rank 1: injected failure");
    fprintf(stderr, "test_par_fail: %s\n", msg);
  }
  if (unagreed) {
    if (me == 1) return ks_par_finish(rc); /* must abort the job */
    double x[2] = {0, 0};
    ks_par_allgather_items(x, 2, sizeof x[0]); /* rank 1 never comes */
    fprintf(stderr, "test_par_fail: rank 0 passed a collective rank 1 never entered\n");
    return ks_par_finish(0);
  }
  int who = -1;
  rc = ks_par_agree(rc, msg, sizeof msg, &who);
  if (rc != 1 || who != 1 || strcmp(msg, "rank 1: injected failure") != 0) {
    fprintf(stderr, "test_par_fail: rank %d: agreed status %d from rank %d, message '%s'\n", me, rc, who, msg);
    return ks_par_finish(4);
  }
  if (me == 0) fprintf(stderr, "kinsolve: error: %s (reported by rank 0)\n", msg);
  return ks_par_finish(rc);
}
