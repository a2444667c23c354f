/* fuzz_util.h — helpers shared by the libFuzzer harnesses in tests/fuzz:
 * a NUL-terminated copy of the input and a per-process temp file holding
 * the input for readers that take a path.  Header-only (static functions),
 * so every harness is one translation unit plus the library. */
#ifndef KS_FUZZ_UTIL_H
#define KS_FUZZ_UTIL_H

#include <fcntl.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Aborts with a message: libFuzzer records the input as a crash. */
#define FZ_CHECK(cond)                                                             \
  do {                                                                             \
    if (!(cond)) {                                                                 \
      fprintf(stderr, "fuzz check failed: %s (%s:%d)\n", #cond, __FILE__, __LINE__); \
      abort();                                                                     \
    }                                                                              \
  } while (0)

/* The bytes as a C string (an embedded NUL ends it, as it would in argv or
 * in a C API).  Caller frees. */
static inline char *fz_cstr(const uint8_t *data, size_t size) {
  char *s = malloc(size + 1);
  if (!s) abort();
  if (size) memcpy(s, data, size);
  s[size] = '\0';
  return s;
}

static char fz_tmp_path[4096];

static void fz_tmp_cleanup(void) {
  if (fz_tmp_path[0]) unlink(fz_tmp_path);
}

/* Writes the bytes to this process's temp file (created on first use in
 * $TMPDIR or /tmp, removed at exit) and returns its path. */
static inline const char *fz_tmpfile(const uint8_t *data, size_t size) {
  if (!fz_tmp_path[0]) {
    const char *dir = getenv("TMPDIR");
    if (!dir || !*dir) dir = "/tmp";
    snprintf(fz_tmp_path, sizeof fz_tmp_path, "%s/ks_fuzz.XXXXXX", dir);
    int fd = mkstemp(fz_tmp_path);
    if (fd < 0) {
      perror("ks fuzz: mkstemp");
      abort();
    }
    close(fd);
    atexit(fz_tmp_cleanup);
  }
  int fd = open(fz_tmp_path, O_WRONLY | O_TRUNC);
  if (fd < 0) {
    perror("ks fuzz: open");
    abort();
  }
  size_t off = 0;
  while (off < size) {
    ssize_t w = write(fd, data + off, size - off);
    if (w <= 0) {
      perror("ks fuzz: write");
      abort();
    }
    off += (size_t)w;
  }
  close(fd);
  return fz_tmp_path;
}

/* msg buffers filled by the library must stay NUL-terminated. */
#define FZ_MSG_OK(msg) FZ_CHECK(memchr((msg), '\0', sizeof(msg)) != NULL)

#endif
