/* sidewind holes: the head anchor's hole set for several terrains (issue
 * 16).  Thin: load the problem file, apply -k and --jobs, call
 * sw_holes_solve(), write the outputs (sw_holes_write), print a summary
 * like optimize's. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/cli.h"

int cmd_holes(int argc, char **argv);

static const char holes_usage[] =
    "usage: sidewind holes PROBLEM.yaml [-k N] [-o DIR] [--jobs N] [--quiet]\n"
    "\n"
    "Choose the k slope angles of the head anchor's mounting holes so that,\n"
    "with the best hole and motor speed on each terrain, the weighted mean (or\n"
    "the worst case) of the steady speed over the problem's terrains is largest\n"
    "(docs/holes.md).  Writes into DIR (default export/<problem name>/):\n"
    "holes.yaml (the design to print: anchor.slope_holes_deg set, a design file\n"
    "for 'sidewind export'), holes.json (the answer) and grid.csv (each\n"
    "terrain's best speed on the slope grid).\n"
    "\n"
    "options:\n"
    "  -k N                   holes to print (overrides the file's k; 1..6)\n"
    "  -o, --output DIR       output folder (created)\n"
    "  --jobs N               threads (default: all cores)\n"
    "  --quiet                no progress line (it shows only on a terminal)\n"
    "  -h, --help             this help\n"
    "\n"
    "Exit status: 0 done, 1 an output could not be written or the hole set\n"
    "cannot be built, 2 bad problem file or option.\n";

typedef struct progress_state {
    double last;
    int shown, tty; /* tty: print the line (else only watch for a signal) */
} progress_state;

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int show_progress(const sw_holes_progress *p, void *payload)
{
    progress_state *ps = payload;
    double t = mono();
    if (!ps->tty || (ps->shown && t - ps->last < 0.1)) return cli_interrupted ? 1 : 0;
    ps->last = t;
    ps->shown = 1;
    fprintf(stderr, "\rholes: %s %ld/%ld, %ld solves, %.1f s   ", p->stage, p->done, p->total, p->evaluations, p->elapsed);
    fflush(stderr);
    return cli_interrupted ? 1 : 0;
}

static void print_set(const sw_holes_problem *s, const sw_holes_set *h)
{
    printf("  holes          ");
    for (int i = 0; i < h->k; i++) printf("%s%.6g", i ? ", " : "", h->holes_deg[i]);
    printf(" deg\n");
    for (int t = 0; t < s->n_terrains; t++) {
        const sw_holes_pick *p = &h->pick[t];
        printf("    on %-22s hole %.6g deg, motor %.4g rev/s: %s%.4g mm/s (weight %.3g)\n", s->terrains[t].name,
               p->slope_deg, p->motor_rps, p->stuck ? "stuck, " : "", p->speed_mm_s, s->weights[t]);
    }
}

static void report(const sw_holes_problem *s, const sw_holes_result *r, const char *dir)
{
    printf("holes %s: %s speed over", s->name, s->objective == SW_HOLES_WORST ? "worst-case" : "weighted mean");
    for (int t = 0; t < s->n_terrains; t++) printf("%s %s", t ? "," : "", s->terrains[t].name);
    printf(", k = %d\n", s->k);
    print_set(s, &r->best);
    printf("  objective      %.6g mm/s (grid %.6g before refinement)\n", r->best.objective, r->best.objective_grid);
    printf("  hole %d         ", s->k + 1);
    if (r->next.k == 0) {
        printf("does not fit the slope range in the rows of pins the parts allow\n");
    } else {
        for (int i = 0; i < r->next.k; i++) printf("%s%.6g", i ? ", " : "", r->next.holes_deg[i]);
        printf(" deg: %.6g mm/s, %+.4g mm/s\n", r->next.objective, r->gain_mm_s);
    }
    printf("  as printed     %.6g mm/s on the design's own anchor ring%s (%+.3g mm/s); mass %.5g g (grid %.5g g)\n",
           r->objective_built, s->base.mass_auto ? " and mass" : "", r->objective_built - r->best.objective,
           r->mass_built_g, r->mass_grid_g);
    printf("  buildable      %s\n", r->buildable ? "yes (every parts margin holds)" : r->margin_failed);
    printf("  grid           %d slopes %.4g..%.4g deg by %.4g (%d undominated), holes in rows %.3g deg apart (at most %d rows), %ld subsets, "
           "%ld untrusted points\n",
           r->n_grid, r->grid_deg[0], r->grid_deg[r->n_grid - 1], s->step_deg, r->n_candidates, r->gap_deg, r->max_rows, r->subsets,
           r->untrusted);
    printf("  evaluations    %ld steady solves, %.3g s (grid %.3g, enumeration %.3g, refinement %.3g)\n", r->evaluations,
           r->wall_time, r->time_grid, r->time_enumerate, r->time_refine);
    printf("  wrote          %s/{holes.yaml, holes.json, grid.csv}\n", dir);
}

int cmd_holes(int argc, char **argv)
{
    const char *file = NULL, *dir = NULL;
    long k = 0, jobs = 0;
    int quiet = 0;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i], *val = NULL;
        int takes = !strcmp(o, "-k") || !strcmp(o, "-o") || !strcmp(o, "--output") || !strcmp(o, "--jobs");
        if (takes) {
            if (i + 1 >= argc) return cli_missing_value("holes", o);
            val = argv[++i];
        }
        if (cli_is_help(o)) {
            fputs(holes_usage, stdout);
            return CLI_OK;
        } else if (!strcmp(o, "-k")) {
            if (cli_parse_int(val, 1, SW_HOLES_MAX_K, &k)) return cli_fail(CLI_INPUT, "-k needs 1..%d", SW_HOLES_MAX_K);
        } else if (!strcmp(o, "-o") || !strcmp(o, "--output")) {
            if (!*val) return cli_fail(CLI_INPUT, "%s needs a folder", o);
            dir = val;
        } else if (!strcmp(o, "--jobs")) {
            if (cli_opt_jobs(val, &jobs)) return CLI_INPUT;
        } else if (!strcmp(o, "--quiet")) {
            quiet = 1;
        } else if (o[0] == '-' && o[1]) {
            return cli_fail(CLI_INPUT, "holes: unknown option '%s' (see sidewind holes --help)", o);
        } else if (!file) {
            file = o;
        } else {
            return cli_fail(CLI_INPUT, "holes: one problem file expected, got '%s' and '%s'", file, o);
        }
    }
    if (!file) return cli_fail(CLI_INPUT, "holes: give a problem file (see sidewind holes --help)");
    if (cli_parse_only) return CLI_OK;
    sw_holes_problem *s = malloc(sizeof *s);
    if (!s) return cli_fail(CLI_RUNTIME, "out of memory");
    int st = sw_holes_problem_load(s, file);
    if (!st && k > 0) s->k = (int)k;
    if (!st && jobs > 0) s->threads = (int)jobs;
    if (!st) st = sw_holes_problem_validate(s);
    if (st) {
        free(s);
        return cli_fail_file(st, file, SW_FILE_HOLES);
    }
    cli_warn_plausibility(&s->base);
    char defdir[4096];
    if (!dir) {
        snprintf(defdir, sizeof defdir, "export/%s", s->name);
        dir = defdir;
    }
    int tty = !quiet && isatty(2);
    progress_state ps = {0, 0, tty};
    cli_catch_signals(0); /* SIGINT/SIGTERM stop the run at its next progress report: nothing written */
    sw_holes_result *r = NULL;
    st = sw_holes_solve(&r, s, show_progress, &ps);
    if (tty && ps.shown) fputc('\n', stderr);
    if (st) {
        free(s);
        if (cli_interrupted) return cli_fail(CLI_INTERRUPTED, "interrupted; nothing written to %s", dir);
        return cli_fail_status(st);
    }
    int rc = CLI_OK;
    if ((st = sw_holes_write(r, s, dir))) {
        cli_fail_status(st);
        rc = CLI_RUNTIME;
    } else {
        report(s, r, dir);
        if (!r->buildable) rc = cli_fail(CLI_RUNTIME, "the chosen hole set cannot be built (%s)", r->margin_failed);
    }
    sw_holes_result_free(r);
    free(s);
    return rc;
}
