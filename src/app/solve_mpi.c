/* solve_mpi.c — `kinsolve solve` and `kinsolve steady` in 3D across the
 * ranks of an MPI job (ks_par.h, docs/mpi.md): the scaled kinetic equation
 * (3.5) in s of (3.19) on the distributed solver (ks_solver_mpi.h: CVODE and
 * KINSOL on N_Vector_Parallel, FFTW-MPI slabs).  Rank 0 builds the initial
 * state exactly as the serial path (ks_solver_init_from, the symmetry
 * resolved as ks_solver_init does) and scatters the x-slabs (MPI_Scatterv);
 * the rows go through the serial run writer, which publishes only on rank 0;
 * phi at the --snapshots rows and at the end is gathered to rank 0
 * (MPI_Gatherv) for the snapshot files.
 * Every status that may differ between ranks is agreed (ks_par_agree) before
 * the next collective.  Without KS_HAVE_MPI both calls return KS_EUNSUPPORTED. */
#include "app_log.h"
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_par.h"
#include "kinsolve/ks_resources.h"
#include "kinsolve/ks_solver.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifdef KS_HAVE_MPI
#include "kinsolve/ks_solver_mpi.h"

#include <mpi.h>

/* What the distributed solver cannot do: NULL if c can run on it, else the
 * option and why. */
const char *ks_par_solve_unsupported(const ks_solve_config *c) {
  if (c->grid.dim != 3) return "--dim 2: the distributed solver is 3D only";
  if (c->so.method != KS_SOLVER_BDF) return "--method adams: the distributed solver has BDF only";
  if (c->so.hcs) return "--hcs: the distributed solver has no homogeneous cooling mode";
  if (c->so.fp_accel) return "--fp-accel: Adams only; the distributed solver has BDF only";
  if (!c->so.drift_fix || !c->so.drift_form || c->so.collision_fn)
    return "drift_fix = 0, drift_form = 0 or a replaced collision term: not in the distributed solver";
  return NULL;
}

static int no_collision(void *ctx, const double *phi, double d, double *J) {
  (void)ctx, (void)phi, (void)d, (void)J;
  return KS_EUNSUPPORTED; /* never called: the serial solver here only builds the initial state */
}

/* Rank 0: the serial initial state and its symmetry group; then the
 * distributed solver with that group, its slab scattered from rank 0.
 * Agreed: the same status on every rank, rank 0's message in msg. */
static int mpi_initial(const ks_grid *g, const ks_model *m, const ks_solver_options *so, const ks_init *init,
                       double T0, ks_solver_mpi **P, int *grp_out, char *msg, size_t msglen) {
  *P = NULL;
  const int me = ks_par_rank(), K = ks_par_size();
  const size_t tot = ks_grid_size(g), plane = (size_t)g->n * (size_t)g->n;
  double *phi = NULL;
  ks_solver *sv = NULL;
  int rc = KS_OK, grp = KS_SYM_NONE;
  char m0[KS_MSG_MAX] = "";
  if (me == 0) {
    ks_solver_options o0 = *so;
    o0.collision_fn = no_collision; /* no operator: its tables are not needed for the state */
    rc = ks_solver_create(g, m, &o0, &sv);
    if (rc) snprintf(m0, sizeof m0, "solver set-up failed (%s)", ks_strerror(rc));
    if (!rc) {
      char e[KS_MSG_MAX];
      rc = ks_solver_init_from(sv, init, T0, e, sizeof e);
      if (rc) snprintf(m0, sizeof m0, "initial state: %.480s", e);
    }
    if (!rc) { /* as ks_solver_init's sym_setup */
      double asym = 0;
      const int want = so->collision.symmetry;
      if (ks_symmetry_resolve(g, NULL, ks_solver_phi(sv), want, &grp, &asym) != KS_OK) {
        snprintf(m0, sizeof m0,
                 "initial state: symmetry = %s: the initial state lacks it (asymmetry %.3g; its group: %s)",
                 ks_symmetry_name(want), asym, ks_symmetry_name(grp));
        rc = KS_EINVAL;
      } else if (want != KS_SYM_AUTO)
        grp = want;
    }
    if (!rc && !(phi = malloc(sizeof(double) * tot))) {
      rc = KS_ENOMEM;
      snprintf(m0, sizeof m0, "out of memory for the initial state");
    }
    if (!rc) memcpy(phi, ks_solver_phi(sv), sizeof(double) * tot);
    ks_solver_free(&sv);
  }
  rc = ks_par_agree(rc, m0, sizeof m0, NULL);
  if (rc) {
    free(phi);
    snprintf(msg, msglen, "%s", m0);
    return rc;
  }
  MPI_Bcast(&grp, 1, MPI_INT, 0, MPI_COMM_WORLD);
  ks_solver_options o = *so;
  o.collision.symmetry = grp;
  rc = ks_solver_mpi_create(g, m, &o, MPI_COMM_WORLD, P); /* collective; agreed inside */
  if (rc) {
    free(phi);
    snprintf(msg, msglen, "distributed solver set-up failed (%s)", ks_strerror(rc));
    return rc;
  }
  ptrdiff_t n0 = 0, x0 = 0;
  ks_solver_mpi_slab(*P, &n0, &x0);
  int c = (int)((size_t)n0 * plane);
  int *cnt = malloc(sizeof(int) * 2 * (size_t)K);
  double *slab = malloc(sizeof(double) * (c ? (size_t)c : 1));
  rc = ks_par_agree(cnt && slab ? KS_OK : KS_ENOMEM, m0, sizeof m0, NULL);
  if (!rc) {
    int *dsp = cnt + K;
    MPI_Allgather(&c, 1, MPI_INT, cnt, 1, MPI_INT, MPI_COMM_WORLD);
    for (int r = 0, off = 0; r < K; r++) {
      dsp[r] = off;
      off += cnt[r];
    }
    MPI_Scatterv(phi, cnt, dsp, MPI_DOUBLE, slab, c, MPI_DOUBLE, 0, MPI_COMM_WORLD);
    rc = ks_solver_mpi_set_state(*P, slab, ks_delta_star_from_T(T0));
    snprintf(m0, sizeof m0, "distributed solver: %s", ks_solver_mpi_error(*P));
    rc = ks_par_agree(rc, m0, sizeof m0, NULL);
    if (rc) snprintf(msg, msglen, "%s", m0);
  } else
    snprintf(msg, msglen, "out of memory for the slabs");
  free(cnt);
  free(slab);
  free(phi);
  if (rc) ks_solver_mpi_free(P);
  if (grp_out) *grp_out = grp;
  return rc;
}

/* The snapshot and radial files of the serial run writer (rank 0 writes;
 * collective: phi gathered to rank 0, the radial average on every rank). */
static int write_final(const ks_solver_mpi *P, const ks_grid *g, const ks_solver_state *st, const char *dir,
                       const char *snap_name, const char *radial_name, const char *snap2, const char *header) {
  const int me = ks_par_rank(), nb = g->n / 2;
  double *phi = me == 0 ? malloc(sizeof(double) * ks_grid_size(g)) : NULL;
  double *r = malloc(sizeof(double) * 2 * (size_t)nb);
  long *cnt = malloc(sizeof(long) * (size_t)nb);
  char m0[KS_MSG_MAX] = "out of memory for the final snapshot";
  int rc = ks_par_agree((me == 0 && !phi) || !r || !cnt ? KS_ENOMEM : KS_OK, m0, sizeof m0, NULL);
  if (!rc) rc = ks_solver_mpi_gather(P, 0, phi);
  if (!rc) rc = ks_solver_mpi_radial(P, nb, r, r + nb, cnt);
  if (!rc && me == 0) {
    char path[1300];
    rc = ks_path_join(path, sizeof path, dir, snap_name);
    if (!rc) rc = ks_snapshot_write_data(path, g, phi, st, header);
    if (!rc) rc = ks_path_join(path, sizeof path, dir, radial_name);
    if (!rc) rc = ks_radial_write_data(path, g->L, nb, r, r + nb, cnt, st->s, header);
    if (!rc && snap2) rc = ks_path_join(path, sizeof path, dir, snap2);
    if (!rc && snap2) rc = ks_snapshot_write_data(path, g, phi, st, header);
  }
  free(phi);
  free(r);
  free(cnt);
  return rc; /* rank 0's write status: the caller agrees it */
}

typedef struct {
  ks_run_writer *wr;
  ks_progress *pg;
  const ks_grid *g;
  const char *dir, *header;
  int index;
  char failure[1500]; /* rank 0: the snapshot that could not be written, and why */
} mpi_obs;

/* On every rank at every row.  A row flagged KS_SAMPLE_SNAPSHOT (the same
 * rows on every rank) writes snapshot_<i>_t<time>.tsv and radial_<i>_t<time>.tsv
 * as ks_run_writer_observe does in the serial run; as there, a snapshot
 * that cannot be written stops the run (KS_EIO, agreed by the caller). */
static int observe(const ks_solver_mpi *S, const ks_solver_sample *smp, void *user) {
  mpi_obs *o = user;
  ks_solver_sample row = *smp;
  row.flags = 0; /* the serial writer's snapshot needs a serial solver: written here instead */
  int rc = ks_run_writer_observe(NULL, &row, o->wr);
  if (!rc) rc = ks_progress_observe(NULL, smp, o->pg);
  if (!rc) rc = ks_stop_observe(NULL, smp, NULL);
  if (smp->flags & KS_SAMPLE_SNAPSHOT) { /* collective: every rank, whatever rc (agreed by the caller) */
    char sn[64], rn[64];
    snprintf(sn, sizeof sn, "snapshot_%d_t%g.tsv", o->index, smp->snap_time);
    snprintf(rn, sizeof rn, "radial_%d_t%g.tsv", o->index, smp->snap_time);
    int wrc = write_final(S, o->g, smp->st, o->dir, sn, rn, NULL, o->header);
    if (wrc && ks_par_rank() == 0)
      snprintf(o->failure, sizeof o->failure, "cannot write the snapshot at t%g in %.1200s: %s", smp->snap_time,
               o->dir, wrc == KS_ENOMEM ? "out of memory" : ks_io_error());
    if (wrc && !rc) rc = wrc == KS_ENOMEM ? wrc : KS_EIO;
  }
  return rc;
}

int ks_par_solve(const ks_solve_config *c, ks_solve_result *res, ks_scene_log_fn log, void *user, char *msg,
                 size_t msglen, ks_par_comm *comm) {
  if (!c || !res) return KS_EINVAL;
  memset(res, 0, sizeof *res);
  ks_par_comm cm;
  memset(&cm, 0, sizeof cm);
  char m0[KS_MSG_MAX] = "";
  int rc = ks_solve_config_check(c, m0, sizeof m0);
  const char *why = rc ? NULL : ks_par_solve_unsupported(c);
  if (why) {
    snprintf(m0, sizeof m0, "%s", why);
    rc = KS_EUNSUPPORTED;
  }
  if (rc) { /* the same configuration on every rank: no agreement needed */
    if (msg) snprintf(msg, msglen, "%s", m0);
    return rc;
  }
  rc = ks_mkdir_p(c->out); /* rank 0 only (the others do not write) */
  snprintf(m0, sizeof m0, "out = %s: cannot create the folder", c->out);
  rc = ks_par_agree(rc, m0, sizeof m0, NULL);
  if (rc) {
    if (msg) snprintf(msg, msglen, "%s", m0);
    return rc;
  }
  const int n = c->nT0, K = ks_par_size(), me = ks_par_rank();
  res->threads = 1; /* per rank (ks_collision_mpi: one FFTW thread) */
  res->n = n;
  res->run = calloc((size_t)n, sizeof *res->run);
  rc = ks_par_agree(res->run ? KS_OK : KS_ENOMEM, m0, sizeof m0, NULL);
  if (rc) {
    ks_solve_result_free(res);
    return KS_ENOMEM;
  }
  ks_sonine *son = NULL;
  if (c->model.kernel == KS_KERNEL_HARD && ks_sonine_create(&c->model, &son) == KS_OK &&
      ks_sonine_steady_state(son, &res->sst) == KS_OK)
    res->have_sst = 1;
  const double wall0 = MPI_Wtime();
  for (int i = 0; i < n; i++) { /* the runs one after the other, each on all ranks */
    ks_solve_run *r = &res->run[i];
    r->T0 = c->T0[i];
    ks_solver_mpi *P = NULL;
    int grp = KS_SYM_NONE;
    r->status = mpi_initial(&c->grid, &c->model, &c->so, &c->init, r->T0, &P, &grp, r->error, sizeof r->error);
    if (r->status) continue;
    ks_collision_options uo;
    memset(&uo, 0, sizeof uo);
    ks_collision_mpi_symmetry(ks_solver_mpi_collision(P), &r->group, &r->group_order, &r->fund_dirs);
    ks_collision_mpi_get_options(ks_solver_mpi_collision(P), &uo);
    char header[2048];
    app_run_header(header, sizeof header, c, r, &uo, K);
    ks_run_writer *wr = NULL;
    int wrc = ks_run_writer_open(&wr, c->out, i, header);
    snprintf(m0, sizeof m0, "out = %s: cannot write run_%d.tsv", c->out, i);
    r->status = ks_par_agree(wrc, m0, sizeof m0, NULL);
    if (r->status) {
      snprintf(r->error, sizeof r->error, "%s", m0);
      ks_run_writer_free(&wr);
      ks_solver_mpi_free(&P);
      continue;
    }
    snprintf(r->tsv, sizeof r->tsv, "%s", ks_run_writer_path(wr));
    char label[64];
    snprintf(label, sizeof label, "run %d (T0 = %g)", i, r->T0);
    ks_progress pg;
    ks_progress_init(&pg, label, !c->quiet && me == 0);
    mpi_obs ob = {wr, &pg, &c->grid, c->out, header, i, ""};
    ks_solver_run_options ro;
    app_run_options(c, &ro, res->have_sst ? res->sst.lambda : 0.0);
    if (c->verbose)
      app_say(log, user, "run %d: T0 = %g on %d^3, L = %g, %d ranks ...", i, r->T0, c->grid.n, c->grid.L, K);
    MPI_Barrier(MPI_COMM_WORLD); /* the runs' times start together */
    const double w0 = MPI_Wtime(), c0 = ks_cpu_seconds();
    r->status = ks_solver_mpi_run(P, &ro, observe, &ob, &r->rr);
    const double dc = ks_cpu_seconds() - c0;
    cm.wall_s += MPI_Wtime() - w0;
    cm.cpu_s += dc;
    cm.cpu_all_s += ks_par_sum(dc);
    ks_solver_mpi_timing tm;
    ks_solver_mpi_timing_get(P, &tm);
    cm.reduce_s += tm.reduce_s;
    cm.reduce_n += tm.reduce_n;
    cm.drift_s += tm.drift_s;
    cm.op_transform_s += tm.op_transform_s;
    cm.op_exchange_s += tm.op_exchange_s;
    cm.op_wait_s += tm.op_wait_s;
    cm.transforms_n += tm.drift_n + (long)tm.op_ffts * tm.op_applies;
    double tr = 0;
    if (ks_solver_mpi_time_transpose(P, 7, &tr) == KS_OK)
      cm.transpose_s = tr;
    ks_progress_done(&pg);
    if (r->status == KS_ESTOPPED) ks_stop_reason(r->error, sizeof r->error, &r->rr.fin);
    else if (r->status == KS_EIO && ob.failure[0]) snprintf(r->error, sizeof r->error, "%.500s", ob.failure);
    else if (r->status == KS_EIO)
      snprintf(r->error, sizeof r->error, "cannot write %.400s: %s", r->tsv, ks_io_error());
    else if (r->status) snprintf(r->error, sizeof r->error, "%s", ks_solver_mpi_error(P));
    int frc = ks_run_writer_finish(wr, NULL, &r->rr, ro.tail_warn, 0);
    ks_run_writer_free(&wr);
    char sn[64], rn[64];
    snprintf(sn, sizeof sn, "snapshot_%d_final.tsv", i);
    snprintf(rn, sizeof rn, "radial_%d_final.tsv", i);
    int src = write_final(P, &c->grid, &r->rr.fin, c->out, sn, rn, NULL, header);
    if (!frc) frc = src;
    ks_solver_mpi_free(&P);
    snprintf(m0, sizeof m0, "out: cannot publish %.400s (or its final snapshot): %s", r->tsv, ks_io_error());
    frc = ks_par_agree(frc, m0, sizeof m0, NULL);
    if (!r->status && frc) {
      r->status = frc;
      snprintf(r->error, sizeof r->error, "%s", m0);
    }
  }
  res->wall = MPI_Wtime() - wall0;
  for (int i = 0; i < n; i++) {
    ks_solve_run *r = &res->run[i];
    if (son && !r->status) {
      int src = app_sonine_curve(c, i, r, son);
      r->have_sonine = src == KS_OK;
      snprintf(m0, sizeof m0, "cannot write %.400s/sonine_%d.tsv: %s", c->out, i, ks_io_error());
      if (ks_par_agree(src == KS_EIO ? src : KS_OK, m0, sizeof m0, NULL)) {
        r->status = KS_EIO;
        snprintf(r->error, sizeof r->error, "%s", m0);
      }
    }
  }
  if (c->plot && me == 0) {
    int prc = app_solve_plot(c, res);
    if (prc) app_say(log, user, "warning: temperature.png not drawn (%s)", ks_strerror(prc));
  }
  ks_sonine_free(&son);
  if (comm) *comm = cm;
  for (int i = 0; i < n; i++)
    if (res->run[i].status) return res->run[i].status;
  return KS_OK;
}

int ks_par_steady(const ks_grid *g, const ks_model *m, const ks_solver_options *so, double T0,
                  const ks_steady_options *ko, const char *out, const char *header, ks_steady_result *res,
                  char *msg, size_t msglen) {
  if (!g || !m || !so || !ko || !out || !res) return KS_EINVAL;
  memset(res, 0, sizeof *res);
  if (g->dim != 3) {
    if (msg) snprintf(msg, msglen, "--dim 2: the distributed steady solve is 3D only");
    return KS_EUNSUPPORTED;
  }
  ks_init init = {.kind = KS_INIT_GAUSS};
  ks_solver_mpi *P = NULL;
  char m0[KS_MSG_MAX];
  snprintf(m0, sizeof m0, "cannot create output folder '%s'", out);
  int rc = ks_par_agree(ks_mkdir_p(out), m0, sizeof m0, NULL); /* rank 0 only creates it */
  if (!rc) rc = mpi_initial(g, m, so, &init, T0, &P, NULL, m0, sizeof m0);
  if (!rc) {
    rc = ks_solver_mpi_steady(P, ko, res); /* collective: the same status on every rank */
    if (rc) snprintf(m0, sizeof m0, "%s", ks_solver_mpi_error(P));
  }
  if (!rc) {
    ks_solver_state fs;
    rc = ks_solver_mpi_get_state(P, &fs);
    /* steady.tsv and steady_snapshot.tsv (the same full grid) and steady_radial.tsv, as cmd_steady */
    int wr = rc ? rc : write_final(P, g, &fs, out, "steady.tsv", "steady_radial.tsv", "steady_snapshot.tsv", header);
    snprintf(m0, sizeof m0, "steady: cannot write the outputs in %s", out);
    rc = ks_par_agree(wr, m0, sizeof m0, NULL);
  }
  ks_solver_mpi_free(&P);
  if (rc && msg) snprintf(msg, msglen, "%s", m0);
  return rc;
}
#else
const char *ks_par_solve_unsupported(const ks_solve_config *c) {
  (void)c;
  return "this kinsolve is built without MPI (-DKS_MPI=ON)";
}
int ks_par_solve(const ks_solve_config *c, ks_solve_result *res, ks_scene_log_fn log, void *user, char *msg,
                 size_t msglen, ks_par_comm *comm) {
  (void)c, (void)log, (void)user;
  if (comm) memset(comm, 0, sizeof *comm);
  if (res) memset(res, 0, sizeof *res);
  if (msg && msglen) snprintf(msg, msglen, "built without MPI");
  return KS_EUNSUPPORTED;
}
int ks_par_steady(const ks_grid *g, const ks_model *m, const ks_solver_options *so, double T0,
                  const ks_steady_options *ko, const char *out, const char *header, ks_steady_result *res,
                  char *msg, size_t msglen) {
  (void)g, (void)m, (void)so, (void)T0, (void)ko, (void)out, (void)header;
  if (res) memset(res, 0, sizeof *res);
  if (msg && msglen) snprintf(msg, msglen, "built without MPI");
  return KS_EUNSUPPORTED;
}
#endif
