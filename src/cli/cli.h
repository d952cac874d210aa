/* sidewind CLI: shared helpers of the subcommands.  Exit codes: 0 ok,
 * 1 runtime failure (no steady state, an output that cannot be written),
 * 2 usage or input error (including an input file that cannot be read),
 * 130 interrupted by SIGINT/SIGTERM/SIGHUP (128 + SIGINT, the shell's
 * convention; nothing partial is left). */
#ifndef SIDEWIND_CLI_H
#define SIDEWIND_CLI_H

#include <signal.h>
#include <stdio.h>
#include "sidewind/sidewind.h"

enum { CLI_OK = 0, CLI_RUNTIME = 1, CLI_INPUT = 2, CLI_INTERRUPTED = 130 };
/* Returned by a command's option parser when it printed the usage: the
 * command then returns CLI_OK. */
enum { CLI_HELP = -1 };

/* "-h" or "--help" */
int cli_is_help(const char *arg);
/* "<opt> needs a value (see sidewind <cmd> --help)"; returns CLI_INPUT. */
int cli_missing_value(const char *cmd, const char *opt);
/* --jobs N (1..4096) into *jobs: 0, or CLI_INPUT after the message. */
int cli_opt_jobs(const char *val, long *jobs);
/* The model options a command takes (which: CLI_MODEL_RES for --n-phi N and
 * --n-psi N, CLI_MODEL_TOL for --tol T) into m: -1 when opt is none of
 * them, 0 when val was taken, else CLI_INPUT after the message. */
enum { CLI_MODEL_RES = 1, CLI_MODEL_TOL = 2 };
int cli_model_option(sw_model_options *m, int which, const char *opt, const char *val);

/* Set to 1 by SIGINT, SIGTERM and SIGHUP once cli_catch_signals() ran
 * (one policy for every command that computes: docs/cli.md, "Exit
 * status"): a long command stops at its next safe point, writes nothing
 * partial, says "interrupted" and exits CLI_INTERRUPTED.  The handler is
 * reset when it runs, so a second signal ends the program at once.
 * CLI_SIG_RESTART restarts interrupted system calls (signal()'s BSD
 * semantics); without it they fail with EINTR. */
extern volatile sig_atomic_t cli_interrupted;
enum { CLI_SIG_RESTART = 2 };
void cli_catch_signals(int flags);

/* "sidewind: <message>" on stderr; returns CLI_INPUT or CLI_RUNTIME by status. */
int cli_fail_status(int status);
/* A load of `path` (a file of kind `want`) failed with status: when it is
 * a parse error and the file is of another kind (sw_file_kind_of), "PATH is
 * a design file, not a study: run `sidewind eval PATH`", else the library's
 * message (cli_fail_status); returns CLI_INPUT or CLI_RUNTIME. */
int cli_fail_file(int status, const char *path, sw_file_kind want);
/* Each sw_design_plausibility message of d as "sidewind: warning: ..." on
 * stderr. */
void cli_warn_plausibility(const sw_design *d);
/* Finish an output opened with sw_atomic_open, whose writer returned st:
 * renamed into place when st is 0 (CLI_OK), else removed; CLI_INTERRUPTED
 * once interrupted; else CLI_RUNTIME after the message (for a write
 * failure the system's reason: "No space left on device"). */
int cli_commit(sw_atomic_file *af, int st);
/* Standard output flushed and checked (main, after every command): rc, or
 * CLI_RUNTIME (unless rc is already a failure) after "sidewind: writing
 * standard output: REASON" when a write to it failed. */
int cli_stdout_check(int rc);
/* "sidewind: <formatted>" on stderr; returns `code`. */
int cli_fail(int code, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* Parse a finite double / a comma list of n finite doubles / an integer in
 * [lo, hi]: 0 on success, -1 not a number, else why the number was
 * refused (CLI_NUM_*: past the range of doubles or of long, or outside
 * [lo, hi]), for cli_number_problem()'s words. */
enum { CLI_NUM_TOO_LARGE = -2, CLI_NUM_TOO_SMALL = -3, CLI_NUM_BELOW = -4 };
int cli_parse_double(const char *s, double *out);
int cli_parse_vec(const char *s, double *out, int n);
int cli_parse_int(const char *s, long lo, long hi, long *out);
/* "is too large", "is too small" or "is not a number" for a parser's code. */
const char *cli_number_problem(int rc);

/* Set by the argument-parser fuzz harness (tests/fuzz/fuzz_cli.c): each
 * command returns CLI_OK right after its options are parsed and checked,
 * before it reads a file or computes anything.  0 in the tool. */
extern int cli_parse_only;

/* Load a design (NULL = embedded default) and a terrain (NULL = default);
 * return a CLI exit code and report errors. */
int cli_load_design(sw_design *d, const char *path);

/* The design keys a command line sets, in its order: --set KEY=VALUE
 * (repeatable; VALUE as in a design file, sw_design_set_text) and the
 * options that set one key (eval's --slope and --rps).  Applied to every
 * design the command loads, after its file, in command-line order (a later
 * setting of a key wins); then the design is validated and its mass_g: auto
 * weighed, so both see the keys as set. */
#define CLI_MAX_SETS 64
typedef struct cli_set {
    char key[128];
    const char *text; /* VALUE of --set, or NULL: `value` (file units) */
    double value;
    const char *opt;  /* the option, for messages: "--set", "--slope" */
} cli_set;
typedef struct cli_sets {
    cli_set s[CLI_MAX_SETS];
    int n;
} cli_sets;
/* "--set" and its value at argv[*i] into s: -1 when argv[*i] is not --set,
 * 0 when taken (*i advanced), else CLI_INPUT after the message.  The key
 * and value are checked at once (on the default design), so a typo fails
 * before anything is read or computed. */
int cli_opt_set(cli_sets *s, int argc, char **argv, int *i);
/* A numeric setting of key (file units) by option opt; 0 or CLI_INPUT. */
int cli_sets_number(cli_sets *s, const char *opt, const char *key, double value);
/* cli_load_design, then the settings of s (NULL: none) applied. */
int cli_load_design_sets(sw_design *d, const char *path, const cli_sets *s);
/* The settings of s applied to d (a CLI exit code, errors reported with
 * "--set KEY=VALUE: "); d is not validated. */
int cli_apply_sets(sw_design *d, const cli_sets *s);
int cli_load_terrain(sw_terrain *t, const char *name_or_path);
/* Load an experiments file and resolve each row's mass_g: auto (the mass of
 * its design with the row's overrides); a CLI exit code, errors reported. */
int cli_load_experiments(sw_experiments *e, const char *path);
/* The rows of e against the model ev (src/cli/experiments.c): a text table
 * (line, design, slope, motor speed, measured, sd, trials, model, state,
 * residual, headings when measured, verdict), and JSON objects, one per
 * row, each line starting with `indent` (validate --experiments and
 * terrain fit print the same). */
void cli_experiments_text(FILE *f, const sw_experiments *e, const sw_experiment_eval *ev);
void cli_experiments_json_rows(FILE *f, const sw_experiments *e, const sw_experiment_eval *ev, const char *indent);

/* A copy of argv (the caller frees the array) with each "--opt=value"
 * split into "--opt" "value" (at the first '='); NULL when out of memory. */
char **cli_split_eq(int *argc, char **argv);

/* Progress bar on stderr when it is a terminal (no-op otherwise). */
void cli_progress(const char *what, size_t done, size_t total);

/* CSV text fields: sw_csv_text (sidewind/text.h). */

/* Subcommands: argc/argv start at the subcommand's name. */
int cmd_eval(int argc, char **argv);
int cmd_sweep(int argc, char **argv);
int cmd_force(int argc, char **argv);
int cmd_design(int argc, char **argv);
int cmd_terrain(int argc, char **argv);
/* terrain calibrate (src/cli/cmd_calibrate.c); argv starts at "calibrate" */
int cmd_terrain_calibrate(int argc, char **argv);
/* terrain fit (src/cli/cmd_fit.c); argv starts at "fit" */
int cmd_terrain_fit(int argc, char **argv);
int cmd_optimize(int argc, char **argv);
int cmd_export(int argc, char **argv);
int cmd_report(int argc, char **argv);
int cmd_study(int argc, char **argv);
int cmd_validate(int argc, char **argv);

#endif
