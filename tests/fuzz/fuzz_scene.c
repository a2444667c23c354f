/* fuzz_scene.c — libFuzzer harness for the scene readers (src/app/scene.c):
 * scene text (--scene FILE and the built-in scenes), the scene file loader
 * and --set KEY=VALUE assignments.
 *
 * Input: byte 0 picks the mode, the rest is the text.
 *   mode 0: ks_scene_parse(text)
 *   mode 1: the text as a file through ks_scene_parse_file
 *   mode 2: a built-in scene (byte 0 / 3 picks it), then each NUL-separated
 *           piece of the text (as argv would hold it) through ks_scene_set
 * Checks beyond the sanitizers: every accepted scene satisfies the key
 * ranges, and its canonical text (ks_scene_format, what scene.txt and the
 * "# scene:" headers of DSMC files hold) parses back to the same scene. */
#include "fuzz_util.h"

#include "kinsolve/ks_scene.h"

#include <math.h>

static void check_scene(const ks_scene *sc) {
  FZ_CHECK(sc->n_states >= 1 && sc->n_states <= KS_SCENE_MAX_STATES);
  FZ_CHECK(sc->model.dim == 2 || sc->model.dim == 3);
  FZ_CHECK(sc->model.alpha > 0 && sc->model.alpha <= 1);
  FZ_CHECK(sc->nout >= 2 && sc->grid >= 8 && sc->grid <= 512);
  FZ_CHECK(sc->figure >= KS_FIG_NONE && sc->figure <= KS_FIG_A2_DELTA);
  FZ_CHECK(memchr(sc->name, '\0', sizeof sc->name) && memchr(sc->out, '\0', sizeof sc->out));
  FZ_CHECK(memchr(sc->dsmc_data, '\0', sizeof sc->dsmc_data));
  for (int i = 0; i < sc->n_states; i++) {
    const ks_scene_state *st = &sc->states[i];
    FZ_CHECK(memchr(st->init_spec, '\0', sizeof st->init_spec));
    FZ_CHECK(st->T0 > 0 && st->T0 <= 1e8);
    FZ_CHECK(st->init.kind != KS_INIT_FILE);
  }
}

/* format -> parse -> format gives the same text. */
static void check_roundtrip(const ks_scene *sc) {
  int n = ks_scene_format(sc, NULL, 0);
  FZ_CHECK(n > 0);
  char *a = malloc((size_t)n + 1), *b = malloc((size_t)n + 1);
  FZ_CHECK(a && b);
  FZ_CHECK(ks_scene_format(sc, a, (size_t)n + 1) == n);
  ks_scene back;
  char msg[2048];
  msg[0] = '\0';
  int rc = ks_scene_parse(a, "roundtrip", &back, msg, sizeof msg);
  if (rc != KS_OK) fprintf(stderr, "canonical text does not parse back: %s\n", msg);
  FZ_CHECK(rc == KS_OK);
  FZ_CHECK(ks_scene_format(&back, b, (size_t)n + 1) == n);
  if (strcmp(a, b)) fprintf(stderr, "canonical text changed:\n%s---\n%s", a, b);
  FZ_CHECK(strcmp(a, b) == 0);
  free(a);
  free(b);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  if (size < 1 || size > (1u << 20)) return 0;
  const int mode = data[0] % 3;
  ks_scene sc;
  char msg[2048];
  int rc;
  msg[0] = '\0';
  if (mode == 0) {
    char *text = fz_cstr(data + 1, size - 1);
    rc = ks_scene_parse(text, "fuzz", &sc, msg, sizeof msg);
    free(text);
    FZ_MSG_OK(msg);
    if (rc == KS_OK) {
      check_scene(&sc);
      check_roundtrip(&sc);
    }
  } else if (mode == 1) {
    const char *path = fz_tmpfile(data + 1, size - 1);
    rc = ks_scene_parse_file(path, &sc, msg, sizeof msg);
    FZ_MSG_OK(msg);
    if (rc == KS_OK) {
      check_scene(&sc);
      check_roundtrip(&sc);
    }
  } else {
    const char *const *names = ks_scene_builtin_names();
    int nb = 0;
    while (names[nb]) nb++;
    FZ_CHECK(ks_scene_builtin(names[(data[0] / 3) % nb], &sc) == KS_OK);
    int reset = 0;
    size_t i = 1;
    for (int k = 0; k < 64 && i < size; k++) {
      const uint8_t *z = memchr(data + i, '\0', size - i);
      size_t n = z ? (size_t)(z - (data + i)) : size - i;
      char *arg = fz_cstr(data + i, n);
      i += n + 1;
      ks_scene before = sc;
      rc = ks_scene_set(&sc, arg, &reset, msg, sizeof msg);
      free(arg);
      FZ_MSG_OK(msg);
      if (rc != KS_OK) FZ_CHECK(memcmp(&before, &sc, sizeof sc) == 0); /* unchanged on error */
    }
    check_scene(&sc);
    check_roundtrip(&sc);
  }
  return 0;
}
