/* cmd_sonine.c — placeholder: the 'sonine' command is not implemented yet. */
#include "cli.h"

int ks_cmd_sonine(int argc, char **argv) {
  (void)argc;
  (void)argv;
  ks_cli_error("the 'sonine' command is not implemented yet");
  return KS_EXIT_FAIL;
}
