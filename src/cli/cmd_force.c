/* STUB: sidewind force -- to be written (mesh helper). */
#include "cli.h"
int cmd_force(int argc, char **argv) { (void)argc; (void)argv; return cli_fail(CLI_INPUT, "force: not implemented yet"); }
