/* ks_io.h — output shared by every module: atomic TSV files (header line of
 * column names, '#' metadata lines), atomic whole-file writes, directory
 * creation and gnuplot PNG rendering.  Every file appears under its final
 * name only when complete (temp file + rename). */
#ifndef KS_IO_H
#define KS_IO_H

#include <stddef.h>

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

/* Writes len bytes atomically to path. */
int ks_write_file_atomic(const char *path, const void *data, size_t len);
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

/* Monotonic wall-clock and process CPU time in seconds (timings). */
double ks_wall_seconds(void);
double ks_cpu_seconds(void);

#ifdef __cplusplus
}
#endif
#endif
