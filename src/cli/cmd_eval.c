/* STUB */
#include "cli.h"
int cmd_eval(int argc, char **argv) { (void)argc; (void)argv; return cli_fail(CLI_INPUT, "eval: not implemented yet"); }
int cmd_sweep(int argc, char **argv) { (void)argc; (void)argv; return cli_fail(CLI_INPUT, "sweep: not implemented yet"); }
