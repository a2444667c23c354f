/* main.c — kinsolve command dispatch.  The CLI only parses options and
 * calls the library; it alone chooses exit statuses. */
#include "cli.h"

#include "kinsolve/ks_par.h"

#include <gsl/gsl_errno.h>
#include <json-c/json_c_version.h>
#include <errno.h>
#include <stdio.h>
#include <string.h>

typedef struct {
  const char *name;
  int (*run)(int, char **);
  const char *what;
} ks_command;

static const ks_command commands[] = {
    {"solve", ks_cmd_solve, "deterministic spectral solution of (3.5) (default command)"},
    {"sonine", ks_cmd_sonine, "the paper's first Sonine approximation (Sec. III, Appendix)"},
    {"operator", ks_cmd_operator, "apply the spectral collision operator once, print moments"},
    {"steady", ks_cmd_steady, "direct steady-state solve (KINSOL)"},
    {"dsmc", ks_cmd_dsmc, "homogeneous DSMC ensembles (Sec. IV)"},
    {"scene", ks_cmd_scene, "run a scene: built-in paper figure or a scene file (also --scene X)"},
    {"figures", ks_cmd_figures, "regenerate the paper's Figs. 1-4 and the spectrum against alpha (PNG + TSV)"},
    {"compare", ks_cmd_compare, "solver against a DSMC file, pass/fail at 3 sigma"},
    {"table", ks_cmd_table, "steady states and lambda across alpha: Sonine, solver, DSMC"},
    {"bench", ks_cmd_bench, "run time against error of every module (TSV, PNG, tables)"},
    {"spectrum", ks_cmd_spectrum, "relaxation spectrum of the steady state (ARPACK, linearised flow)"},
    {"coldstart", ks_cmd_coldstart, "cold start (large Delta*_0) by a DSMC hand-off: COUPLED to DSMC"},
    {"mpemba", ks_cmd_mpemba, "Mpemba pairs: do two starts' T(t) cross? (solver, Sonine, DSMC)"},
    {"kovacs", ks_cmd_kovacs, "Kovacs protocol: alpha switch at T = T_st(alpha2), the hump of T(t)"},
    {NULL, NULL, NULL}};

static void usage(FILE *fp) {
  fputs("Usage: kinsolve [COMMAND] [OPTIONS]\n"
        "       kinsolve --version | --help\n\n"
        "Solver for the homogeneous kinetic equation of the Delta model of confined\n"
        "granular gases (Brey, Maynar, Garcia de Soria, Buzon).\n"
        "Units: m = Delta = 1; T in m Delta^2; t in l/Delta, l = 1/(n sigma^{d-1}).\n\n"
        "Commands:\n",
        fp);
  for (const ks_command *c = commands; c->name; c++) fprintf(fp, "  %-9s %s\n", c->name, c->what);
  fputs("\nWithout a command, kinsolve runs 'solve' (e.g. 'kinsolve --grid 64').\n"
        "'kinsolve COMMAND --help' lists the options of a command.\n\n",
        fp);
  fputs(ks_cli_global_help, fp);
}

static int dispatch(int argc, char **argv);

static int run(int argc, char **argv) {
  gsl_set_error_handler_off();
  if (ks_cli_global_options(&argc, argv)) return KS_EXIT_USAGE;
  int rc = dispatch(argc, argv);
  if (fflush(stdout) != 0 || ferror(stdout)) { /* e.g. --json > /dev/full */
    ks_cli_error("cannot write the standard output: %s", strerror(errno));
    if (rc == KS_EXIT_OK) rc = KS_EXIT_FAIL;
  }
  return ks_cli_exit(rc); /* 130/143 after SIGINT/SIGTERM */
}

static int dispatch(int argc, char **argv) {
  if (argc >= 2 && strcmp(argv[1], "--version") == 0) {
    char buf[512];
    ks_version_full(buf, sizeof buf);
    printf("%s; json-c %s\n", buf, json_c_version());
    return KS_EXIT_OK;
  }
  if (argc >= 2 && (strcmp(argv[1], "--help") == 0 || strcmp(argv[1], "-h") == 0)) {
    usage(stdout);
    return KS_EXIT_OK;
  }
  if (argc >= 2 && argv[1][0] != '-') {
    for (const ks_command *c = commands; c->name; c++)
      if (strcmp(argv[1], c->name) == 0) return c->run(argc - 1, argv + 1);
    ks_cli_error("unknown command '%s'", argv[1]);
    usage(stderr);
    return KS_EXIT_USAGE;
  }
  for (int i = 1; i < argc; i++) /* kinsolve [solve] --scene X ... */
    if (strcmp(argv[i], "--scene") == 0 || strncmp(argv[i], "--scene=", 8) == 0)
      return ks_cmd_scene(argc, argv);
  return ks_cmd_solve(argc, argv);
}

/* In an MPI build every rank runs the command (ks_par.h); one rank otherwise. */
int main(int argc, char **argv) {
  if (ks_par_init(&argc, &argv) != 0) {
    ks_cli_error("MPI could not be initialised");
    return KS_EXIT_FAIL;
  }
  return ks_par_finish(run(argc, argv));
}
