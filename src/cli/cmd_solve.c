/* cmd_solve.c — `kinsolve [solve]`: until the deterministic solver lands, it
 * says so plainly and shows the Sonine predictions for the requested scene. */
#include "cli.h"

#include "kinsolve/ks_sonine.h"

#include <stdio.h>

int ks_cmd_solve(int argc, char **argv) {
  ks_model m = ks_model_default();
  int grid = 64, rc = 0;
  double T0[8] = {200.0, 10.0};
  int nT0 = 2;
  for (int i = 1; i < argc; i++) {
    const char *v;
    int r;
    if (ks_cli_flag(argv, i, "--help")) {
      printf("Usage: kinsolve [solve] [--grid N] [--T0 LIST] [model options]\n\n%s",
             ks_cli_model_help);
      return KS_EXIT_OK;
    }
    if (ks_cli_model_option(argc, argv, &i, &m, &rc)) {
      if (rc) return rc;
    } else if ((r = ks_cli_match(argc, argv, &i, "--grid", &v)) != 0) {
      if (r < 0 || (rc = ks_cli_int("--grid", v, 8, 512, &grid))) return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--T0", &v)) != 0) {
      if (r < 0 || (rc = ks_cli_double_list("--T0", v, 0.0, 1e8, KS_CLI_LO_OPEN, T0, 8, &nT0)))
        return KS_EXIT_USAGE;
    } else if ((r = ks_cli_match(argc, argv, &i, "--out", &v)) != 0) {
      if (r < 0) return KS_EXIT_USAGE;
    } else {
      return ks_cli_unknown("solve", argv[i]);
    }
  }
  fprintf(stderr, "kinsolve: the deterministic spectral solver does not exist yet; nothing was "
                  "solved on a %d^%d grid.\nSonine predictions (paper Sec. III) for this scene:\n",
          grid, m.dim);
  ks_sonine *s = NULL;
  if (ks_sonine_create(&m, &s)) return KS_EXIT_FAIL;
  ks_sonine_steady st;
  ks_sonine_steady_state(s, &st);
  fprintf(stderr, "  d = %d, alpha = %g: T_st = %.8g, Delta*_st = %.8g, a2_st = %.6g, lambda = %.6g\n",
          m.dim, m.alpha, st.T_st, st.delta_star_st, st.a2_st, st.lambda);
  const double t[5] = {0.0, 0.5, 1.0, 2.0, 4.0};
  for (int k = 0; k < nT0; k++) {
    double T[5];
    ks_sonine_temperature(s, T0[k], KS_SONINE_A2_HYDRO, 0.0, t, 5, T, NULL, NULL);
    fprintf(stderr, "  T0 = %g: T(t = 0, 0.5, 1, 2, 4) = %.6g %.6g %.6g %.6g %.6g\n", T0[k], T[0],
            T[1], T[2], T[3], T[4]);
  }
  ks_sonine_free(&s);
  return KS_EXIT_FAIL;
}
