/* io.c — atomic TSV and file output, directories, gnuplot PNGs. */
#include "kinsolve/ks_io.h"
#include "kinsolve/ks_model.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <dirent.h>
#include <unistd.h>

extern char **environ;

struct ks_tsv {
  FILE *fp;
  int ncols;
  int finished;
  char *path;
  char *tmp;
  char *mbuf; /* captured (a non-writing rank with capture on): open_memstream */
  size_t mlen;
  int mem;
};

/* errno of the last failed write, open or rename of this thread (ks_io_error). */
static _Thread_local int io_errno;

const char *ks_io_error(void) { return io_errno ? strerror(io_errno) : "no error"; }

/* Temp files are PATH.tmp-PID-XXXXXX.  A run killed (SIGKILL, power loss)
 * leaves its temp files behind, never a partial file under PATH; the next
 * run that writes PATH removes those of processes that no longer exist. */
static void remove_stale_temps(const char *path) {
  const char *slash = strrchr(path, '/');
  const char *base = slash ? slash + 1 : path;
  char dir[4096];
  if (slash) {
    size_t dl = (size_t)(slash - path);
    if (dl >= sizeof dir) return;
    memcpy(dir, path, dl);
    dir[dl] = '\0';
    if (!dl) strcpy(dir, "/");
  } else {
    strcpy(dir, ".");
  }
  DIR *d = opendir(dir);
  if (!d) return;
  const size_t bl = strlen(base);
  struct dirent *e;
  while ((e = readdir(d)) != NULL) {
    const char *nm = e->d_name;
    if (strncmp(nm, base, bl) != 0 || strncmp(nm + bl, ".tmp-", 5) != 0) continue;
    char *end = NULL;
    long pid = strtol(nm + bl + 5, &end, 10);
    if (pid <= 0 || !end || *end != '-' || strlen(end + 1) != 6) continue;
    if (kill((pid_t)pid, 0) == 0 || errno != ESRCH) continue; /* alive, or not ours to judge */
    char full[4096 + 256];
    if (snprintf(full, sizeof full, "%s/%s", dir, nm) < (int)sizeof full) unlink(full);
  }
  closedir(d);
}

/* 0 in the ranks of an MPI job other than rank 0: they publish no file
 * (ks_io_set_writer). */
static int io_writer = 1;
void ks_io_set_writer(int on) { io_writer = on != 0; }
int ks_io_writer(void) { return io_writer; }

/* Files a non-writing rank would have written, kept for rank 0 (capture on). */
static int io_capture = 0;
static ks_io_file *cap_files = NULL;
static size_t cap_n = 0, cap_max = 0;
void ks_io_set_capture(int on) { io_capture = on != 0; }
size_t ks_io_captured(const ks_io_file **files) {
  if (files) *files = cap_files;
  return cap_n;
}
void ks_io_captured_clear(void) {
  for (size_t i = 0; i < cap_n; i++) {
    free(cap_files[i].path);
    free(cap_files[i].data);
  }
  free(cap_files);
  cap_files = NULL;
  cap_n = cap_max = 0;
}
/* Takes data (malloc'ed, len bytes); copies path. */
static int capture_add(const char *path, char *data, size_t len) {
  if (cap_n == cap_max) {
    size_t m = cap_max ? 2 * cap_max : 16;
    ks_io_file *f = realloc(cap_files, m * sizeof *f);
    if (!f) {
      free(data);
      return KS_ENOMEM;
    }
    cap_files = f;
    cap_max = m;
  }
  char *p = strdup(path);
  if (!p) {
    free(data);
    return KS_ENOMEM;
  }
  cap_files[cap_n].path = p;
  cap_files[cap_n].data = data;
  cap_files[cap_n].len = len;
  cap_n++;
  return KS_OK;
}

static int open_temp(const char *path, char **tmp_out, FILE **fp_out) {
  if (!io_writer) { /* a non-writing rank: the rows go nowhere */
    FILE *fp = fopen("/dev/null", "w");
    if (!fp) return KS_EIO;
    *tmp_out = NULL;
    *fp_out = fp;
    return KS_OK;
  }
  size_t n = strlen(path) + 40;
  char *tmp = malloc(n);
  if (!tmp) return KS_ENOMEM;
  io_errno = 0;
  remove_stale_temps(path);
  snprintf(tmp, n, "%s.tmp-%ld-XXXXXX", path, (long)getpid());
  int fd = mkstemp(tmp);
  if (fd < 0) {
    io_errno = errno;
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
  if (!tmp) return fclose(fp) != 0 ? KS_EIO : KS_OK; /* non-writing rank */
  int bad = ferror(fp) != 0; /* an earlier buffered write failed (ENOSPC, EIO) */
  if (bad && !io_errno) io_errno = EIO;
  if (!bad && (bad = fflush(fp) != 0)) io_errno = errno;
  if (!bad && (bad = fsync(fileno(fp)) != 0)) io_errno = errno;
  if (fclose(fp) != 0 && !bad) bad = 1, io_errno = errno;
  if (!bad) {
    chmod(tmp, 0644);
    if ((bad = rename(tmp, path) != 0)) io_errno = errno;
  }
  if (bad) unlink(tmp);
  return bad ? KS_EIO : KS_OK;
}

static int write_comment_lines(FILE *fp, const char *comment) {
  const char *p = comment;
  while (p && *p) {
    const char *e = strchr(p, '\n');
    size_t n = e ? (size_t)(e - p) : strlen(p);
    if (fprintf(fp, "# %.*s\n", (int)n, p) < 0) return io_errno = errno, KS_EIO;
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
  int rc = KS_OK;
  if (!io_writer && io_capture) {
    t->mem = 1;
    t->fp = open_memstream(&t->mbuf, &t->mlen);
    if (!t->fp) rc = KS_ENOMEM;
  } else {
    rc = open_temp(path, &t->tmp, &t->fp);
  }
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
    if (fprintf(t->fp, "%s%.17g", i ? "\t" : "", vals[i]) < 0) return io_errno = errno, KS_EIO;
  return fputc('\n', t->fp) == EOF ? (io_errno = errno, KS_EIO) : KS_OK;
}

int ks_tsv_comment(ks_tsv *t, const char *line) {
  if (!t || !line || t->finished) return KS_EINVAL;
  return write_comment_lines(t->fp, line);
}

int ks_tsv_finish(ks_tsv *t, const char *incomplete_reason) {
  if (!t || t->finished) return KS_EINVAL;
  if (incomplete_reason) fprintf(t->fp, "# INCOMPLETE: %s\n", incomplete_reason);
  t->finished = 1;
  if (t->mem) { /* captured for rank 0 */
    int bad = fclose(t->fp) != 0;
    t->fp = NULL;
    char *d = t->mbuf;
    t->mbuf = NULL;
    if (bad) {
      free(d);
      return KS_EIO;
    }
    return capture_add(t->path, d, t->mlen);
  }
  int rc = publish(t->fp, t->tmp, t->path);
  t->fp = NULL;
  return rc;
}

void ks_tsv_free(ks_tsv **tp) {
  if (!tp || !*tp) return;
  ks_tsv *t = *tp;
  if (t->fp) {
    fclose(t->fp);
    if (t->tmp) unlink(t->tmp);
  }
  free(t->mbuf);
  free(t->tmp);
  free(t->path);
  free(t);
  *tp = NULL;
}

int ks_write_file_atomic(const char *path, const void *data, size_t len) {
  if (!path || (!data && len)) return KS_EINVAL;
  if (!io_writer && io_capture) {
    char *d = malloc(len ? len : 1);
    if (!d) return KS_ENOMEM;
    if (len) memcpy(d, data, len);
    return capture_add(path, d, len);
  }
  if (!io_writer) return KS_OK;
  char *tmp;
  FILE *fp;
  int rc = open_temp(path, &tmp, &fp);
  if (rc) return rc;
  if (len && fwrite(data, 1, len, fp) != len) {
    io_errno = errno;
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
  if (!io_writer) return KS_OK;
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

int ks_gp_label(char *dst, size_t len, const char *s) {
  if (!dst || !s || len < 3) return KS_EINVAL;
  size_t o = 0;
  dst[o++] = '\'';
  for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
    const char *rep = NULL;
    char one[2] = {(char)*p, 0};
    if (*p < 0x20 || *p == 0x7f) rep = " ";
    else if (*p == '\'') rep = "\xe2\x80\x99"; /* U+2019: no quote ever reaches the literal */
    else rep = one;
    size_t k = strlen(rep);
    if (o + k + 2 > len) return KS_EINVAL;
    memcpy(dst + o, rep, k);
    o += k;
  }
  dst[o++] = '\'';
  dst[o] = '\0';
  return KS_OK;
}

/* gnuplot runs without a shell (posix_spawnp) as "gnuplot -c /dev/stdin DIR":
 * the script arrives on its stdin, and the only outside text it sees, the
 * private folder DIR, arrives as the string ARG1, which gnuplot never parses.
 * DIR holds the output (out.png) and one symbolic link per data file, named
 * 0, 1, ...; the preamble sets file0, file1, ... to those names. */
static int plot_links(const char *dir, int nfiles, const char *const *files) {
  size_t dl = strlen(dir);
  char *lk = malloc(dl + 32);
  if (!lk) return KS_ENOMEM;
  int rc = KS_OK;
  for (int i = 0; i < nfiles && !rc; i++) {
    char *target = files[i] ? realpath(files[i], NULL) : NULL;
    if (!target) {
      rc = KS_EIO;
      break;
    }
    snprintf(lk, dl + 32, "%s/%d", dir, i);
    if (symlink(target, lk) != 0) rc = KS_EIO;
    free(target);
  }
  free(lk);
  return rc;
}

static void plot_cleanup(const char *dir, int nfiles) {
  size_t dl = strlen(dir);
  char *p = malloc(dl + 32);
  if (p) {
    for (int i = 0; i < nfiles; i++) {
      snprintf(p, dl + 32, "%s/%d", dir, i);
      unlink(p);
    }
    snprintf(p, dl + 32, "%s/out.png", dir);
    unlink(p);
    free(p);
  }
  rmdir(dir);
}

int ks_plot_png(const char *png_path, int width, int height, const char *script, int nfiles,
                const char *const *files) {
  if (!png_path || !script || width <= 0 || height <= 0 || nfiles < 0 || (nfiles && !files))
    return KS_EINVAL;
  if (!io_writer) return KS_OK;
  size_t n = strlen(png_path) + 32;
  char *dir = malloc(n), *out = malloc(n);
  if (!dir || !out) {
    free(dir);
    free(out);
    return KS_ENOMEM;
  }
  snprintf(dir, n, "%s.tmpXXXXXX", png_path);
  if (!mkdtemp(dir)) {
    free(dir);
    free(out);
    return KS_EIO;
  }
  snprintf(out, n, "%s/out.png", dir);
  int rc = plot_links(dir, nfiles, files);
  int pfd[2] = {-1, -1};
  pid_t pid = -1;
  if (!rc && pipe(pfd) != 0) rc = KS_EIO;
  if (!rc) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, pfd[0], STDIN_FILENO);
    posix_spawn_file_actions_addclose(&fa, pfd[1]);
    posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    char *argv[] = {"gnuplot", "-c", "/dev/stdin", dir, NULL};
    int e = posix_spawnp(&pid, "gnuplot", &fa, NULL, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    close(pfd[0]);
    if (e != 0) {
      close(pfd[1]);
      rc = e == ENOENT ? KS_EUNSUPPORTED : KS_EIO;
    }
  }
  if (!rc) {
    void (*old)(int) = signal(SIGPIPE, SIG_IGN);
    FILE *gp = fdopen(pfd[1], "w");
    if (!gp) {
      close(pfd[1]);
      rc = KS_EIO;
    } else {
      fprintf(gp, "set terminal pngcairo noenhanced size %d,%d font 'Sans,11'\n", width, height);
      fputs("set encoding utf8\nset output ARG1.'/out.png'\n", gp);
      for (int i = 0; i < nfiles; i++) fprintf(gp, "file%d = ARG1.'/%d'\n", i, i);
      fputs(script, gp);
      fputs("\nunset output\n", gp);
      if (fclose(gp) != 0) rc = KS_EIO;
    }
    signal(SIGPIPE, old);
    int status = 0;
    while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (!rc && (!WIFEXITED(status) || WEXITSTATUS(status) != 0)) rc = KS_EIO;
  }
  struct stat st;
  if (!rc && (stat(out, &st) != 0 || st.st_size == 0)) rc = KS_EIO;
  if (!rc) {
    chmod(out, 0644);
    if (rename(out, png_path) != 0) rc = KS_EIO;
  }
  plot_cleanup(dir, nfiles);
  free(dir);
  free(out);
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
    if (memchr(line, '\0', (size_t)n)) { /* would silently cut the line short */
      if (msg) snprintf(msg, msglen, "%s:%d: NUL byte: not a text file", path, lineno);
      rc = KS_EINVAL;
      break;
    }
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
      if (!rc && t->ncols == 0) { /* only tabs */
        if (msg) snprintf(msg, msglen, "%s:%d: header line without column names", path, lineno);
        rc = KS_EINVAL;
      }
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
