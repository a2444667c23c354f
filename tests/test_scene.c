/* test_scene.c — scene files: built-ins are valid, the canonical form parses
 * back to itself, and every kind of bad line is rejected with FILE:LINE, the
 * key and the valid range. */
#include "kinsolve/ks_scene.h"
#include "ks_test.h"

#include <string.h>

static void expect_error(const char *text, int line, const char *needle) {
  ks_scene sc;
  char msg[512] = "", want[64];
  int rc = ks_scene_parse(text, "bad.scene", &sc, msg, sizeof msg);
  snprintf(want, sizeof want, "bad.scene:%d:", line);
  int ok = rc == KS_EINVAL && strstr(msg, want) && strstr(msg, needle);
  printf("%s rejected at line %d: %s\n", ok ? "ok  " : "FAIL", line, msg);
  if (!ok) ks_test_failures++;
}

int main(void) {
  const char *const *names = ks_scene_builtin_names();
  int n = 0;
  for (; names[n]; n++) {
    ks_scene a, b;
    KS_CHECK(ks_scene_builtin(names[n], &a) == KS_OK, "built-in %s does not parse", names[n]);
    char t1[8192], t2[8192], msg[256];
    ks_scene_format(&a, t1, sizeof t1);
    KS_CHECK(ks_scene_parse(t1, "canonical", &b, msg, sizeof msg) == KS_OK, "%s", msg);
    ks_scene_format(&b, t2, sizeof t2);
    KS_CHECK(strcmp(t1, t2) == 0, "canonical form of %s does not round-trip", names[n]);
    KS_CHECK(a.n_states >= 1 && a.modules != 0, "%s has states and modules", names[n]);
  }
  KS_CHECK(n == 5, "five built-in scenes, got %d", n);
  ks_scene f2;
  ks_scene_builtin("fig2", &f2);
  KS_CHECK(f2.model.alpha == 0.8 && f2.n_states == 2 && f2.states[0].T0 == 200.0 &&
               f2.states[1].T0 == 10.0 && (f2.modules & KS_SCENE_DSMC),
           "fig2 is the paper's Fig. 2 scene");
  KS_CHECK(ks_scene_builtin("fig9", &f2) == KS_EINVAL, "unknown built-in refused");

  /* a valid user scene with comments and blank lines */
  ks_scene u;
  char msg[512];
  const char *good = "# my scene\n\nname = mine\nalpha = 0.7   # restitution\nstate = square 5\n"
                     "state = bigauss:3,1 50\nmodules = dsmc\nobservables = none\n";
  KS_CHECK(ks_scene_parse(good, "good.scene", &u, msg, sizeof msg) == KS_OK, "%s", msg);
  KS_CHECK(u.model.alpha == 0.7 && u.n_states == 2 && u.modules == KS_SCENE_DSMC &&
               u.observables == 0 && u.states[1].init.temp[0] == 1.5,
           "good scene values");

  expect_error("alpha = 0.8\nstate = gauss 10\nbogus = 3\n", 3, "unknown key 'bogus'");
  expect_error("alpha = 1.2\nstate = gauss 10\n", 1, "0 < alpha <= 1");
  expect_error("state = gauss 10\nalpha = nan\n", 2, "alpha");
  expect_error("state = gauss 10\n\n\nsolver.grid = 7\n", 4, "8 <= solver.grid <= 512");
  expect_error("state = gauss 10\nsolver.grid = 64.5\n", 2, "solver.grid");
  expect_error("state = gauss 10\nstate = gauss -1\n", 2, "T0");
  expect_error("state = gaus 10\n", 1, "gauss, square");
  expect_error("state = gauss 10\nmodules = solver, dmsc\n", 2, "unknown word 'dmsc'");
  expect_error("state = gauss 10\nalpha = 0.5\nalpha = 0.6\n", 3, "given twice");
  expect_error("state = gauss 10\njust some words\n", 2, "expected 'key = value'");
  expect_error("state = gauss 10\ndim = 3\n", 2, "before the first 'state'");
  expect_error("state = gauss 10\nfigure.yrange = 3:1\n", 2, "LO:HI");
  expect_error("state = gauss 10\ntmax = 0\n", 2, "0 < tmax");
  expect_error("state = gauss 10\ndsmc.runs = 12.5\n", 2, "dsmc.runs");
  ks_scene e;
  KS_CHECK(ks_scene_parse("alpha = 0.5\n", "nostate", &e, msg, sizeof msg) == KS_EINVAL &&
               strstr(msg, "no 'state'"),
           "scene without state refused: %s", msg);
  KS_CHECK(ks_scene_parse_file("no/such/file.scene", &e, msg, sizeof msg) == KS_EIO, "missing file");
  KS_TEST_DONE();
}
