/* sidewind: the command line.  A thin layer: parse, call the library,
 * report. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

static const char usage[] =
    "usage: sidewind <command> [options]\n"
    "\n"
    "Design single-motor sidewinding snake robots for sand.\n"
    "\n"
    "commands:\n"
    "  eval [DESIGN]          steady-state speed of a design on a terrain\n"
    "  sweep [DESIGN] --vary KEY=START:STOP:STEP   table over one or two parameters\n"
    "  force MESH.stl         DRFM force on a rigid body in sand (3D-RFT calculator)\n"
    "  design show [DESIGN]   print the complete resolved design\n"
    "  design keys            every design key: type, range, default, meaning\n"
    "  terrain list           the terrain presets\n"
    "  terrain show NAME|FILE every value of a terrain preset or file\n"
    "  terrain calibrate NAME fit a terrain's dh_k with MPM (the material point method)\n"
    "  terrain fit EXPERIMENTS  fit terrain coefficients to measured speeds\n"
    "  optimize STUDY.yaml    optimize a design (NLopt, Ipopt) over a study file\n"
    "  holes PROBLEM.yaml     the anchor's hole set for several terrains\n"
    "  export [DESIGN]        printable parts (STL, 3MF, OBJ, PLY) and their manifest\n"
    "  report DESIGN... -o F  one HTML page comparing designs (tables, plots, parts)\n"
    "  study STUDY.yaml       a design study into a SQLite database (resumable, parallel, MPI)\n"
    "  study export DB        a study database as CSV\n"
    "  study merge OUT SHARD...  join the shard databases of one study\n"
    "  study info DB          the summary of a study database\n"
    "  validate [DESIGN]      the paper's experiments and findings against the model (SPEC §8)\n"
    "\n"
    "Run 'sidewind COMMAND --help' for a command's options.\n"
    "Without DESIGN the embedded default (the paper's robot, huang2023) is used.\n";

int cmd_holes(int argc, char **argv); /* cmd_holes.c */

int main(int argc, char **argv)
{
    if (argc < 2) {
        fputs(usage, stderr);
        return CLI_INPUT;
    }
    const char *cmd = argv[1];
    if (!strcmp(cmd, "--help") || !strcmp(cmd, "-h") || !strcmp(cmd, "help")) {
        fputs(usage, stdout);
        return cli_stdout_check(CLI_OK);
    }
    if (!strcmp(cmd, "--version") || !strcmp(cmd, "-V")) {
        printf("sidewind %s\n", sw_version());
        return cli_stdout_check(CLI_OK);
    }
    static const struct {
        const char *name;
        int (*run)(int, char **);
    } cmds[] = {{"eval", cmd_eval}, {"sweep", cmd_sweep}, {"force", cmd_force},
                {"design", cmd_design}, {"terrain", cmd_terrain},
                {"optimize", cmd_optimize}, {"holes", cmd_holes}, {"export", cmd_export},
                {"report", cmd_report}, {"study", cmd_study},
                {"validate", cmd_validate}};
    for (size_t i = 0; i < sizeof cmds / sizeof cmds[0]; i++) {
        if (strcmp(cmd, cmds[i].name)) continue;
        /* every command takes "--opt=value" as "--opt value" */
        int n = argc - 1;
        char **args = cli_split_eq(&n, argv + 1);
        if (!args) return cli_fail(CLI_RUNTIME, "out of memory");
        int rc = cmds[i].run(n, args);
        free(args);
        return cli_stdout_check(rc);
    }
    fprintf(stderr, "sidewind: unknown command '%s'\n\n%s", cmd, usage);
    return CLI_INPUT;
}
