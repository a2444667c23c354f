/* replay_main.c — runs a libFuzzer harness without libFuzzer: every file
 * given on the command line, and every regular file inside a folder given
 * on the command line, goes once through LLVMFuzzerTestOneInput.  Used by
 * the quick ctest fuzz_replay_* in the normal (gcc) and sanitizer builds.
 * Fails when no input was found (a wrong corpus path must not pass). */
#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static int run_file(const char *path) {
  FILE *fp = fopen(path, "rb");
  if (!fp) {
    fprintf(stderr, "replay: cannot open %s\n", path);
    return -1;
  }
  size_t cap = 4096, len = 0, n;
  uint8_t *buf = malloc(cap);
  while (buf && (n = fread(buf + len, 1, cap - len, fp)) > 0) {
    len += n;
    if (len == cap) {
      uint8_t *b = realloc(buf, 2 * cap);
      if (!b) {
        free(buf);
        buf = NULL;
        break;
      }
      buf = b;
      cap *= 2;
    }
  }
  fclose(fp);
  if (!buf) {
    fprintf(stderr, "replay: out of memory reading %s\n", path);
    return -1;
  }
  LLVMFuzzerTestOneInput(buf, len);
  free(buf);
  return 1;
}

static int cmp(const void *a, const void *b) {
  return strcmp(*(char *const *)a, *(char *const *)b);
}

static int run_path(const char *path) {
  struct stat st;
  if (stat(path, &st) != 0) {
    fprintf(stderr, "replay: %s does not exist\n", path);
    return -1;
  }
  if (!S_ISDIR(st.st_mode)) return run_file(path);
  DIR *d = opendir(path);
  if (!d) return -1;
  char **names = NULL;
  size_t nn = 0, cap = 0;
  struct dirent *e;
  while ((e = readdir(d))) {
    if (e->d_name[0] == '.') continue;
    if (nn == cap) {
      cap = cap ? 2 * cap : 64;
      char **t = realloc(names, cap * sizeof *t);
      if (!t) abort();
      names = t;
    }
    if (!(names[nn++] = strdup(e->d_name))) abort();
  }
  closedir(d);
  qsort(names, nn, sizeof *names, cmp); /* a fixed order: reproducible runs */
  int count = 0;
  for (size_t i = 0; i < nn; i++) {
    size_t len = strlen(path) + strlen(names[i]) + 2;
    char *full = malloc(len);
    if (!full) abort();
    snprintf(full, len, "%s/%s", path, names[i]);
    if (stat(full, &st) == 0 && S_ISREG(st.st_mode)) {
      int r = run_file(full);
      if (r < 0) count = -1000000;
      else count += r;
    }
    free(full);
    free(names[i]);
  }
  free(names);
  return count;
}

int main(int argc, char **argv) {
  long total = 0;
  for (int i = 1; i < argc; i++) {
    int r = run_path(argv[i]);
    if (r < 0) return 1;
    total += r;
  }
  printf("replayed %ld inputs\n", total);
  return total > 0 ? 0 : 1;
}
