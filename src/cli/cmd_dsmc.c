/* cmd_dsmc.c — placeholder: the 'dsmc' command is not implemented yet. */
#include "cli.h"

int ks_cmd_dsmc(int argc, char **argv) {
  (void)argc;
  (void)argv;
  ks_cli_error("the 'dsmc' command is not implemented yet");
  return KS_EXIT_FAIL;
}
