/* fuzz_table.c — libFuzzer harness for the TSV reader behind `kinsolve
 * compare` and the scene key dsmc.data (--dsmc-data): ks_table_read
 * (src/output/io.c) and, through ks_scene_compare_file, the "# scene:"
 * header parsing and column checks of a stored DSMC file.
 *
 * Input: the whole file.  ks_scene_compare_file gets the output folder ""
 * (which ks_mkdir_p refuses), so everything up to the solver run is
 * exercised and the solver never runs: its result must then be an error.
 * Checks beyond the sanitizers: an accepted table has >= 1 named column,
 * finite values and consistent sizes, and came from text without NUL
 * bytes; ks_table_col finds every name. */
#include "fuzz_util.h"

#include "kinsolve/ks_io.h"
#include "kinsolve/ks_scene.h"

#include <math.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size > (1u << 20)) return 0;
  const char *path = fz_tmpfile(data, size);
  ks_table *t = NULL;
  char msg[2048];
  msg[0] = '\0';
  int rc = ks_table_read(path, &t, msg, sizeof msg);
  FZ_MSG_OK(msg);
  if (rc != KS_OK) {
    FZ_CHECK(t == NULL);
  } else {
    FZ_CHECK(t && t->ncols >= 1 && t->names && t->nrows >= 0);
    FZ_CHECK(!memchr(data, '\0', size)); /* a text file: no line read cut short */
    for (int j = 0; j < t->ncols; j++) {
      FZ_CHECK(t->names[j] && t->names[j][0]);
      int k = ks_table_col(t, t->names[j]);
      FZ_CHECK(k >= 0 && k <= j && !strcmp(t->names[k], t->names[j]));
    }
    for (size_t i = 0; i < (size_t)t->nrows * t->ncols; i++) FZ_CHECK(isfinite(t->data[i]));
    FZ_CHECK(ks_table_col(t, "") == -1);
    ks_table_free(&t);
    FZ_CHECK(t == NULL);
  }
  static ks_scene_result res;
  msg[0] = '\0';
  rc = ks_scene_compare_file(path, "", 1, &res, NULL, NULL, msg, sizeof msg);
  FZ_MSG_OK(msg);
  FZ_CHECK(rc != KS_OK);
  return 0;
}
