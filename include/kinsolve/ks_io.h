/* ks_io.h — output shared by every module: atomic TSV files (header line of
 * column names, '#' metadata lines), atomic whole-file writes, directory
 * creation and gnuplot PNG rendering.  Every file appears under its final
 * name only when complete (temp file PATH.tmp-PID-XXXXXX + rename; a killed
 * run leaves only such temp files, removed by the next run writing PATH). */
#ifndef KS_IO_H
#define KS_IO_H

#include <stddef.h>

#include "kinsolve/ks_model.h" /* status codes, timings */
#include "kinsolve/ks_solver.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct ks_tsv ks_tsv;

/* Opens a temp file beside `path`; writes the '#'-prefixed lines of
 * `comment` (may be NULL; may hold several '\n'-separated lines) and then
 * the header line of `ncols` column names. */
int ks_tsv_open(ks_tsv **out, const char *path, int ncols,
                const char *const *names, const char *comment);
/* Appends one row of ncols values (%.17g).  A NaN or Inf value writes
 * nothing and returns KS_ENUMERIC. */
int ks_tsv_row(ks_tsv *t, const double *vals);
/* Appends one '#'-prefixed comment line. */
int ks_tsv_comment(ks_tsv *t, const char *line);
/* Publishes the file under its final name.  With incomplete_reason != NULL a
 * last line "# INCOMPLETE: reason" marks the rows written so far. */
int ks_tsv_finish(ks_tsv *t, const char *incomplete_reason);
/* Frees; an unfinished file is discarded (temp removed).  Sets *t = NULL. */
void ks_tsv_free(ks_tsv **t);

/* A TSV read back: '#' comment lines (without "# "), the header line of
 * column names and rows of numbers (row-major in data). */
typedef struct ks_table {
  int ncols, nrows;
  char **names;
  double *data;
  char *comments; /* '\n'-separated */
} ks_table;
/* Reads a TSV as written by ks_tsv; every row must have ncols numbers.
 * On error msg says "PATH:LINE: ..." and *out is NULL. */
int ks_table_read(const char *path, ks_table **out, char *msg, size_t msglen);
/* Index of the named column, or -1. */
int ks_table_col(const ks_table *t, const char *name);
void ks_table_free(ks_table **t);

/* The reason (strerror) of this thread's last failed file write, open or
 * rename in this module, e.g. "No space left on device". */
const char *ks_io_error(void);

/* Writes len bytes atomically to path. */
int ks_write_file_atomic(const char *path, const void *data, size_t len);
/* Whether this process publishes files (default 1).  In an MPI job the
 * ranks other than 0 set 0 (ks_par_init): then ks_tsv_* write to /dev/null,
 * and ks_write_file_atomic, ks_mkdir_p and ks_plot_png do nothing and
 * succeed, so that only rank 0 writes. */
void ks_io_set_writer(int on);
int ks_io_writer(void);
/* Capture (a non-writing rank only): with it on, TSVs and atomic writes are
 * kept in memory instead, for rank 0 to write (ks_par_flush_files);
 * ks_mkdir_p and figures still do nothing.  ks_io_captured lists them in
 * order; ks_io_captured_clear frees them. */
typedef struct ks_io_file {
  char *path;
  char *data;
  size_t len;
} ks_io_file;
void ks_io_set_capture(int on);
size_t ks_io_captured(const ks_io_file **files);
void ks_io_captured_clear(void);
/* mkdir -p. */
int ks_mkdir_p(const char *path);
/* Joins dir and name into buf; KS_EINVAL if it does not fit. */
int ks_path_join(char *buf, size_t len, const char *dir, const char *name);

/* Writes the display text s (a legend or title) as a gnuplot string
 * literal: control characters become spaces and ' becomes U+2019, so the
 * literal holds no quote and gnuplot expands nothing in it.  KS_EINVAL when
 * dst (len bytes) is too small. */
int ks_gp_label(char *dst, size_t len, const char *s);

/* Runs gnuplot (no shell) on `script` to make `png_path` atomically.  The
 * script must not set the terminal or output.  Outside text never enters
 * it: data file i of `files` (nfiles paths, which must exist) is named by
 * the gnuplot string variable file<i> (file0, file1, ...); legends taken
 * from outside text go through ks_gp_label.  Returns KS_EUNSUPPORTED when
 * gnuplot is not installed, KS_EIO when it fails. */
int ks_plot_png(const char *png_path, int width, int height, const char *script, int nfiles,
                const char *const *files);


/* ---- solver files (src/output/solver_out.c) ---- */

/* Snapshot TSV: '#' lines (grid n, L, s, t, Delta*, then `header`), one
 * header line, then n^d rows "c_x c_y [c_z] phi" in row-major grid order;
 * a valid initial state (init file:PATH) on the same grid. */
int ks_snapshot_write(const char *path, const ks_solver *s, const ks_solver_state *st,
                      const char *header);
/* Reads a snapshot for grid g into phi (n^d); checks the coordinates and
 * requires |mom| <= 1e-6 and |<c^2> - d/2| <= 1e-3 (d/2) after mass
 * normalisation.  msg says what is wrong. */
int ks_snapshot_load(const ks_grid *g, const char *path, double *phi, char *msg, size_t msglen);
/* Radial average (ks_solver_radial, nbins shells) as a TSV (c, phi_avg, npoints). */
int ks_radial_write(const char *path, const ks_solver *s, int nbins, double s_now,
                    const char *header);
/* The same two files from grid values (phi: n^d values on g; the radial
 * average r, f, cnt of nbins shells of width L/nbins), e.g. gathered from the
 * ranks of the distributed solver. */
int ks_snapshot_write_data(const char *path, const ks_grid *g, const double *phi, const ks_solver_state *st,
                           const char *header);
int ks_radial_write_data(const char *path, double L, int nbins, const double *r, const double *f,
                         const long *cnt, double s_now, const char *header);
/* ks_solver_init, reading file:PATH data with ks_snapshot_load first;
 * msg gets the reason on failure. */
int ks_solver_init_from(ks_solver *s, const ks_init *init, double T0, char *msg, size_t msglen);

/* The run TSV DIR/run_<index>.tsv: '#' header lines, then the columns
 * t s T Delta_star a2 a3 zeta_star mass_err min_phi mom_err m2_err neg_mass
 * tail_mass, one row per output row of ks_solver_run (its observer:
 * ks_run_writer_observe); snapshots snapshot_<index>_t<time>.tsv and
 * radial_<index>_t<time>.tsv at flagged rows.  Finish marks a failed run
 * "# INCOMPLETE: reason" (rows so far kept) and writes the final
 * snapshot_<index>_final.tsv / radial_<index>_final.tsv on request. */
#define KS_RUN_NCOLS 13
typedef struct ks_run_writer ks_run_writer;
int ks_run_writer_open(ks_run_writer **w, const char *dir, int index, const char *header);
int ks_run_writer_observe(const ks_solver *s, const ks_solver_sample *smp, void *w);
int ks_run_writer_finish(ks_run_writer *w, const ks_solver *s, const ks_solver_run_result *r,
                         double tail_warn, int final_snapshot);
void ks_run_writer_free(ks_run_writer **w);
const char *ks_run_writer_path(const ks_run_writer *w);
/* Why ks_run_writer_observe stopped the run at a snapshot (NULL if it did not). */
const char *ks_run_writer_failure(const ks_run_writer *w);
/* The 13 run columns of a state. */
void ks_run_row(const ks_solver_state *st, double *row);
/* snapshot_<index>_<tag>.tsv and radial_<index>_<tag>.tsv of the current state. */
int ks_run_snapshot(const ks_solver *s, const ks_solver_state *st, const char *dir, int index,
                    const char *tag, const char *header);

/* Progress line on stderr (only on a terminal, only after KS_PROGRESS_AFTER
 * seconds, at most twice a second): "label: what, ETA x s". */
#define KS_PROGRESS_AFTER 2.0
typedef struct ks_progress {
  char label[64];
  int enabled, shown;
  double last;
} ks_progress;
void ks_progress_init(ks_progress *p, const char *label, int enabled);
void ks_progress_update(ks_progress *p, double elapsed, double fraction, const char *what);
void ks_progress_done(ks_progress *p); /* ends the line if one was shown */
/* Observer printing s, T and the ETA (user = ks_progress). */
int ks_progress_observe(const ks_solver *s, const ks_solver_sample *smp, void *user);

/* Several observers in order (user = ks_observers); the first failure stops. */
typedef struct ks_observers {
  ks_solver_observer fn[4];
  void *user[4];
  int n;
} ks_observers;
int ks_observers_call(const ks_solver *s, const ks_solver_sample *smp, void *user);

#ifdef __cplusplus
}
#endif
#endif
