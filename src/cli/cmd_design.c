/* STUB: sidewind design show / terrain list|show -- to be written (io helper). */
#include "cli.h"
int cmd_design(int argc, char **argv) { (void)argc; (void)argv; return cli_fail(CLI_INPUT, "design: not implemented yet"); }
int cmd_terrain(int argc, char **argv) { (void)argc; (void)argv; return cli_fail(CLI_INPUT, "terrain: not implemented yet"); }
