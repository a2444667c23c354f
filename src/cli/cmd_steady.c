/* cmd_steady.c — placeholder: the 'steady' command is not implemented yet. */
#include "cli.h"

int ks_cmd_steady(int argc, char **argv) {
  (void)argc;
  (void)argv;
  ks_cli_error("the 'steady' command is not implemented yet");
  return KS_EXIT_FAIL;
}
