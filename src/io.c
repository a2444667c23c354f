/* io.c — atomic TSV and file output, directories, gnuplot PNGs. */
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_model.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <sys/stat.h>
#include <unistd.h>

struct ks_tsv {
  FILE *fp;
  int ncols;
  int finished;
  char *path;
  char *tmp;
};

static int open_temp(const char *path, char **tmp_out, FILE **fp_out) {
  size_t n = strlen(path) + 16;
  char *tmp = malloc(n);
  if (!tmp) return KS_ENOMEM;
  snprintf(tmp, n, "%s.tmpXXXXXX", path);
  int fd = mkstemp(tmp);
  if (fd < 0) {
    free(tmp);
    return KS_EIO;
  }
  FILE *fp = fdopen(fd, "w");
  if (!fp) {
    close(fd);
    unlink(tmp);
    free(tmp);
    return KS_EIO;
  }
  *tmp_out = tmp;
  *fp_out = fp;
  return KS_OK;
}

/* Flushes, syncs and renames the temp file into place; closes fp. */
static int publish(FILE *fp, const char *tmp, const char *path) {
  int bad = fflush(fp) != 0;
  if (!bad) bad = fsync(fileno(fp)) != 0;
  bad |= fclose(fp) != 0;
  if (!bad) {
    chmod(tmp, 0644);
    bad = rename(tmp, path) != 0;
  }
  if (bad) unlink(tmp);
  return bad ? KS_EIO : KS_OK;
}

static int write_comment_lines(FILE *fp, const char *comment) {
  const char *p = comment;
  while (p && *p) {
    const char *e = strchr(p, '\n');
    size_t n = e ? (size_t)(e - p) : strlen(p);
    if (fprintf(fp, "# %.*s\n", (int)n, p) < 0) return KS_EIO;
    p = e ? e + 1 : NULL;
  }
  return KS_OK;
}

int ks_tsv_open(ks_tsv **out, const char *path, int ncols,
                const char *const *names, const char *comment) {
  if (!out || !path || ncols <= 0 || !names) return KS_EINVAL;
  *out = NULL;
  ks_tsv *t = calloc(1, sizeof *t);
  if (!t) return KS_ENOMEM;
  t->ncols = ncols;
  t->path = strdup(path);
  if (!t->path) {
    free(t);
    return KS_ENOMEM;
  }
  int rc = open_temp(path, &t->tmp, &t->fp);
  if (rc) {
    free(t->path);
    free(t);
    return rc;
  }
  rc = write_comment_lines(t->fp, comment);
  for (int i = 0; i < ncols && !rc; i++)
    if (fprintf(t->fp, "%s%s", i ? "\t" : "", names[i]) < 0) rc = KS_EIO;
  if (!rc && fputc('\n', t->fp) == EOF) rc = KS_EIO;
  if (rc) {
    ks_tsv_free(&t);
    return rc;
  }
  *out = t;
  return KS_OK;
}

int ks_tsv_row(ks_tsv *t, const double *vals) {
  if (!t || !vals || t->finished) return KS_EINVAL;
  for (int i = 0; i < t->ncols; i++)
    if (!isfinite(vals[i])) return KS_ENUMERIC;
  for (int i = 0; i < t->ncols; i++)
    if (fprintf(t->fp, "%s%.17g", i ? "\t" : "", vals[i]) < 0) return KS_EIO;
  return fputc('\n', t->fp) == EOF ? KS_EIO : KS_OK;
}

int ks_tsv_comment(ks_tsv *t, const char *line) {
  if (!t || !line || t->finished) return KS_EINVAL;
  return write_comment_lines(t->fp, line);
}

int ks_tsv_finish(ks_tsv *t, const char *incomplete_reason) {
  if (!t || t->finished) return KS_EINVAL;
  if (incomplete_reason) fprintf(t->fp, "# INCOMPLETE: %s\n", incomplete_reason);
  t->finished = 1;
  int rc = publish(t->fp, t->tmp, t->path);
  t->fp = NULL;
  return rc;
}

void ks_tsv_free(ks_tsv **tp) {
  if (!tp || !*tp) return;
  ks_tsv *t = *tp;
  if (t->fp) {
    fclose(t->fp);
    unlink(t->tmp);
  }
  free(t->tmp);
  free(t->path);
  free(t);
  *tp = NULL;
}

int ks_write_file_atomic(const char *path, const void *data, size_t len) {
  if (!path || (!data && len)) return KS_EINVAL;
  char *tmp;
  FILE *fp;
  int rc = open_temp(path, &tmp, &fp);
  if (rc) return rc;
  if (len && fwrite(data, 1, len, fp) != len) {
    fclose(fp);
    unlink(tmp);
    free(tmp);
    return KS_EIO;
  }
  rc = publish(fp, tmp, path);
  free(tmp);
  return rc;
}

int ks_mkdir_p(const char *path) {
  if (!path || !*path) return KS_EINVAL;
  char buf[4096];
  if (strlen(path) >= sizeof buf) return KS_EINVAL;
  strcpy(buf, path);
  for (char *p = buf + 1; *p; p++) {
    if (*p != '/') continue;
    *p = '\0';
    if (mkdir(buf, 0755) != 0 && errno != EEXIST) return KS_EIO;
    *p = '/';
  }
  if (mkdir(buf, 0755) != 0 && errno != EEXIST) return KS_EIO;
  struct stat st;
  return (stat(buf, &st) == 0 && S_ISDIR(st.st_mode)) ? KS_OK : KS_EIO;
}

int ks_path_join(char *buf, size_t len, const char *dir, const char *name) {
  int n = (dir && *dir) ? snprintf(buf, len, "%s/%s", dir, name)
                        : snprintf(buf, len, "%s", name);
  return (n < 0 || (size_t)n >= len) ? KS_EINVAL : KS_OK;
}

int ks_plot_png(const char *png_path, int width, int height, const char *script) {
  if (!png_path || !script || width <= 0 || height <= 0) return KS_EINVAL;
  if (system("command -v gnuplot >/dev/null 2>&1") != 0) return KS_EUNSUPPORTED;
  size_t n = strlen(png_path) + 16;
  char *tmp = malloc(n);
  if (!tmp) return KS_ENOMEM;
  snprintf(tmp, n, "%s.tmpXXXXXX", png_path);
  int fd = mkstemp(tmp);
  if (fd < 0) {
    free(tmp);
    return KS_EIO;
  }
  close(fd);
  FILE *gp = popen("gnuplot 2>&1 >/dev/null | sed 's/^/gnuplot: /' >&2", "w");
  int rc = KS_OK;
  if (!gp) rc = KS_EIO;
  else {
    fprintf(gp, "set terminal pngcairo noenhanced size %d,%d font 'Sans,11'\n", width, height);
    fprintf(gp, "set encoding utf8\nset output '%s'\n", tmp);
    fputs(script, gp);
    fputs("\nunset output\n", gp);
    if (pclose(gp) != 0) rc = KS_EIO;
  }
  struct stat st;
  if (!rc && (stat(tmp, &st) != 0 || st.st_size == 0)) rc = KS_EIO;
  if (!rc) {
    chmod(tmp, 0644);
    if (rename(tmp, png_path) != 0) rc = KS_EIO;
  }
  if (rc) unlink(tmp);
  free(tmp);
  return rc;
}

/* ---- reading TSVs back ---------------------------------------------------- */

static int table_add_comment(ks_table *t, size_t *clen, const char *line) {
  size_t n = strlen(line);
  char *c = realloc(t->comments, *clen + n + 2);
  if (!c) return KS_ENOMEM;
  t->comments = c;
  memcpy(c + *clen, line, n);
  *clen += n;
  c[(*clen)++] = '\n';
  c[*clen] = '\0';
  return KS_OK;
}

int ks_table_read(const char *path, ks_table **out, char *msg, size_t msglen) {
  if (!out || !path) return KS_EINVAL;
  *out = NULL;
  FILE *fp = fopen(path, "r");
  if (!fp) {
    if (msg) snprintf(msg, msglen, "%s: cannot open", path);
    return KS_EIO;
  }
  ks_table *t = calloc(1, sizeof *t);
  char *line = NULL;
  size_t cap = 0, clen = 0, rows_cap = 0;
  ssize_t n;
  int rc = t ? KS_OK : KS_ENOMEM, lineno = 0;
  while (!rc && (n = getline(&line, &cap, fp)) >= 0) {
    lineno++;
    while (n > 0 && (line[n - 1] == '\n' || line[n - 1] == '\r')) line[--n] = '\0';
    if (line[0] == '#') {
      const char *c = line + 1;
      if (*c == ' ') c++;
      rc = table_add_comment(t, &clen, c);
      continue;
    }
    if (n == 0) continue;
    if (!t->names) { /* header */
      int nc = 1;
      for (char *p = line; *p; p++) nc += *p == '\t';
      t->names = calloc(nc, sizeof *t->names);
      if (!t->names) {
        rc = KS_ENOMEM;
        break;
      }
      char *save = NULL;
      for (char *tok = strtok_r(line, "\t", &save); tok && t->ncols < nc; tok = strtok_r(NULL, "\t", &save))
        if (!(t->names[t->ncols++] = strdup(tok))) rc = KS_ENOMEM;
      continue;
    }
    if ((size_t)(t->nrows + 1) * t->ncols > rows_cap) {
      rows_cap = 2 * (rows_cap + t->ncols);
      double *d = realloc(t->data, rows_cap * sizeof *d);
      if (!d) {
        rc = KS_ENOMEM;
        break;
      }
      t->data = d;
    }
    char *p = line, *end;
    for (int j = 0; j < t->ncols; j++) {
      double v = strtod(p, &end);
      if (end == p || (*end != '\t' && *end != '\0') || (j < t->ncols - 1 && *end != '\t') ||
          !isfinite(v)) {
        if (msg) snprintf(msg, msglen, "%s:%d: expected %d numbers", path, lineno, t->ncols);
        rc = KS_EINVAL;
        break;
      }
      t->data[(size_t)t->nrows * t->ncols + j] = v;
      p = end + (*end == '\t');
    }
    if (!rc && *p) {
      if (msg) snprintf(msg, msglen, "%s:%d: more than %d columns", path, lineno, t->ncols);
      rc = KS_EINVAL;
    }
    if (!rc) t->nrows++;
  }
  free(line);
  fclose(fp);
  if (!rc && !t->names) {
    if (msg) snprintf(msg, msglen, "%s: no header line", path);
    rc = KS_EINVAL;
  }
  if (rc) {
    ks_table_free(&t);
    return rc;
  }
  *out = t;
  return KS_OK;
}

int ks_table_col(const ks_table *t, const char *name) {
  for (int j = 0; t && j < t->ncols; j++)
    if (!strcmp(t->names[j], name)) return j;
  return -1;
}

void ks_table_free(ks_table **tp) {
  if (!tp || !*tp) return;
  ks_table *t = *tp;
  for (int j = 0; t->names && j < t->ncols; j++) free(t->names[j]);
  free(t->names);
  free(t->data);
  free(t->comments);
  free(t);
  *tp = NULL;
}

double ks_wall_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double ks_cpu_seconds(void) {
  struct timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}
