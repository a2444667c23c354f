/* cmd_solve.c — placeholder: the 'solve' command is not implemented yet. */
#include "cli.h"

int ks_cmd_solve(int argc, char **argv) {
  (void)argc;
  (void)argv;
  ks_cli_error("the 'solve' command is not implemented yet");
  return KS_EXIT_FAIL;
}
