/* cmd_operator.c — placeholder: the 'operator' command is not implemented yet. */
#include "cli.h"

int ks_cmd_operator(int argc, char **argv) {
  (void)argc;
  (void)argv;
  ks_cli_error("the 'operator' command is not implemented yet");
  return KS_EXIT_FAIL;
}
