/* sidewind optimize: run a study file (issue 4).  Thin: load the study,
 * apply the command-line overrides, call sw_optimize(), write the outputs,
 * report. */
#define _POSIX_C_SOURCE 200809L /* clock_gettime; gcc -fopenmp only happens to imply it */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/cli.h"

static const char optimize_usage[] =
    "usage: sidewind optimize STUDY.yaml [-o DIR] [--algorithm A] [--seed N]\n"
    "                         [--max-evaluations N] [--jobs N] [--no-sensitivities] [--quiet]\n"
    "       sidewind optimize --quantities\n"
    "\n"
    "Optimize a design: the study file names the base design, the terrains,\n"
    "the objective, the variables (design keys with bounds or sets of values),\n"
    "constraints and the algorithm (docs/optimize.md).  Writes into DIR\n"
    "(default export/<study name>/): best.yaml (the best design, a design file\n"
    "for 'sidewind eval'), history.csv (every evaluation) and summary.json.\n"
    "\n"
    "options:\n"
    "  -o, --output DIR       output folder (created)\n"
    "  --algorithm A          override: auto, ipopt or nlopt:NAME (e.g. nlopt:LN_BOBYQA)\n"
    "  --seed N               override the study's seed\n"
    "  --max-evaluations N    override the budget of each discrete combination\n"
    "  --jobs N               threads (default: all cores)\n"
    "  --no-sensitivities     skip the sensitivities at the optimum (as the study key\n"
    "                         sensitivities: false; they cost more evaluations than most searches)\n"
    "  --quiet                no progress line (it shows only on a terminal) and no summary:\n"
    "                         nothing on stdout on success; errors still go to stderr\n"
    "  --quantities           list the quantities constraints can bound\n"
    "  -h, --help             this help\n"
    "\n"
    "Exit status: 0 a feasible design was found, 1 none was (the outputs are\n"
    "still written) or an output could not be written, 2 bad study file or option.\n";

typedef struct progress_state {
    double last;
    int shown;
    const char *unit;
    int tty;  /* show the progress line */
    long evaluations;
} progress_state;

static double mono(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The progress line: evaluations, best so far, elapsed; at most ten a second. */
static int show_progress(const sw_opt_progress *p, void *payload)
{
    progress_state *ps = payload;
    ps->evaluations = p->evaluations;
    if (cli_interrupted) return 1; /* SIGINT/TERM/HUP: the run stops at its next evaluation */
    if (!ps->tty) return 0;
    double t = mono();
    if (ps->shown && t - ps->last < 0.1) return 0;
    ps->last = t;
    ps->shown = 1;
    char best[64];
    if (isnan(p->best_objective)) snprintf(best, sizeof best, "none feasible yet");
    else snprintf(best, sizeof best, "%.6g %s", p->best_objective, ps->unit);
    fprintf(stderr, "\roptimize: %ld evaluations, best %s, %d/%d combinations done, %.1f s   ", p->evaluations, best,
            p->combinations_done, p->combinations_total, p->elapsed);
    fflush(stderr);
    return 0;
}

static int list_quantities(void)
{
    static const char *const kind[] = {"design", "derived", "result"};
    printf("# quantities a study's constraints can bound (results: on every terrain)\n");
    for (size_t i = 0; i < sw_opt_quantity_count(); i++) {
        const sw_opt_quantity_info *q = sw_opt_quantity_at(i);
        printf("%-26s %-8s %s\n", q->name, kind[q->kind], q->help);
    }
    for (size_t i = 0; i < sw_design_key_count(); i++) {
        const sw_key_info *k = sw_design_key(i);
        if (k->type == SW_KEY_NUMBER || k->type == SW_KEY_INTEGER) printf("%-26s %-8s %s\n", k->key, "design", k->help);
    }
    return CLI_OK;
}

/* The unit of an objective, from its quantity's name ("" for sums and
 * quantities without one). */
static const char *unit_of(const sw_objective *o)
{
    static const struct { const char *suffix, *unit; } units[] = {
        {"_mm_s", "mm/s"}, {"_Nm", "N m"}, {"_W", "W"}, {"_mm", "mm"}, {"_deg", "deg"}, {"_g", "g"},
        {"_rps", "rev/s"}, {"_mgR", "m g R"}, {"_mg", "m g"}, {"_per_m", "1/m"}};
    if (o->n_terms != 1) return "";
    const char *q = o->terms[0].quantity;
    if (!strcmp(q, "body_lengths_per_cycle")) return "body lengths per cycle";
    size_t n = strlen(q);
    for (size_t i = 0; i < sizeof units / sizeof units[0]; i++) {
        size_t m = strlen(units[i].suffix);
        if (n > m && !strcmp(q + n - m, units[i].suffix)) return units[i].unit;
    }
    return "";
}

/* The active bounds and constraints with their slopes, and the five
 * largest elasticities as sentences (sw_opt_sensitivities; the full table
 * is summary.json's "sensitivities"). */
static void report_sensitivity(const sw_problem *s, const sw_opt_result *r, const char *dir)
{
    const sw_opt_sensitivity *t = r->sensitivity;
    const char *q = sw_objective_quantity(&s->objective);
    if (!t) {
        if (s->no_sensitivities) printf("  sensitivity    not computed (sensitivities: false, or --no-sensitivities)\n");
        return;
    }
    if (!t->ok) {
        printf("  sensitivity    %s\n", t->message);
        return;
    }
    for (int a = 0; a < t->n_active; a++) {
        const sw_opt_active *ac = &t->active[a];
        printf("  %-14s %s\n", a ? "" : "active", ac->advice);
        if (isfinite(ac->multiplier))
            printf("  %-14s   slope %.4g %s per unit of %s\n", "", ac->multiplier, q, ac->name);
    }
    if (!t->n_active) printf("  active         none: no bound or constraint holds the optimum\n");
    int *idx = malloc((size_t)t->n_params * sizeof *idx);
    if (!idx) return;
    sw_opt_sensitivity_order(t, idx);
    int shown = 0;
    for (int k = 0; k < t->n_params && shown < 5; k++) {
        const sw_opt_sens_param *p = &t->params[idx[k]];
        if (p->kind == 2 || !isfinite(p->elasticity)) continue; /* the variables: the active lines above */
        printf("  %-14s 10 %% more %s changes %s by %+.3g %% (elasticity %.4g)%s%s\n", shown ? "" : "sensitivity",
               p->name, q, 10 * p->elasticity, p->elasticity, p->note[0] ? "; " : "", p->note);
        shown++;
    }
    free(idx);
    printf("  %-14s all %d parameters in %s/summary.json (\"sensitivities\"; %ld evaluations, %.2g s)\n", "",
           t->n_params, dir, t->evaluations, t->wall_time);
}

static void report(const sw_problem *s, const sw_opt_result *r, const char *dir)
{
    printf("study %s: %s on", s->name, sw_objective_str(&s->objective));
    for (int k = 0; k < s->n_terrains; k++) printf("%s %s", k ? "," : "", s->terrains[k].name);
    printf("\n  algorithm      %s; constraints %s\n", r->algorithm, r->constraint_handling);
    if (strcmp(r->discrete, "none")) printf("  discrete       %s\n", r->discrete);
    if (!r->found) {
        printf("  no valid design was evaluated\n");
    } else {
        const char *unit = unit_of(&s->objective);
        printf("  best           %s = %.6g%s%s%s\n", sw_objective_quantity(&s->objective), r->best.objective,
               unit[0] ? " " : "", unit, r->feasible ? "" : "  (NOT feasible)");
        for (int i = 0; i < s->n_vars; i++) {
            int b = sw_opt_variable_at_bound(&s->vars[i], r->best.x[i]);
            printf("    %-24s %.10g%s%s%s\n", s->vars[i].key, r->best.x[i], s->vars[i].discrete ? "  (set)" : "",
                   b ? "  on the " : "",
                   !b ? "" : s->vars[i].discrete ? (b < 0 ? "smallest of its set" : "largest of its set")
                                                 : (b < 0 ? "lower bound of its range" : "upper bound of its range"));
        }
        if (r->best.message[0]) printf("    note: %s\n", r->best.message);
        if (s->base.mass_auto)
            printf("    mass_g: auto %.5g g (this design's printed parts and motor; each candidate weighed its own)\n",
                   r->best_design.mass * 1e3);
        for (int k = 0; k < s->n_terrains && r->best.status != SW_EVAL_NO_STEADY; k++) {
            const sw_steady_result *b = &r->best_steady[k];
            if (b->stuck)
                printf("    on %-22s stuck (margin %.3g m g)\n", s->terrains[k].name,
                       b->stick_margin / (r->best_design.mass * 9.80665));
            else
                printf("    on %-22s %.4g mm/s, heading %.1f deg, %.4g body lengths per cycle, cost of transport %.4g\n",
                       s->terrains[k].name, b->speed * 1e3, b->heading * 57.29577951308232, b->body_lengths_per_cycle,
                       b->cost_of_transport);
        }
        int held = 0, n = 0;
        for (int j = 0; j < r->n_constraints; j++) {
            const sw_opt_constraint *c = &r->constraints[j];
            double v = r->best.constraint[j];
            if (isnan(v)) continue;
            n++;
            int ok = (!isfinite(c->lower) || v >= c->lower) && (!isfinite(c->upper) || v <= c->upper);
            held += ok;
            if (!ok || !c->implicit)
                printf("    %-24s %.6g  [%s%.6g, %s%.6g]%s\n", c->quantity, v, "", c->lower, "", c->upper,
                       ok ? "" : "  VIOLATED");
        }
        printf("  constraints    %d of %d hold (implicit ones included)\n", held, n);
        report_sensitivity(s, r, dir);
    }
    printf("  evaluations    %ld (%ld failed, %ld infeasible, %ld stuck), %d of %d combinations, %.3g s\n",
           r->evaluations, r->failed, r->infeasible, r->stuck, r->combinations_run, r->combinations_total,
           r->wall_time);
    printf("  stop           %s\n", r->stop_reason);
    printf("  wrote          %s/{%shistory.csv, summary.json}\n", dir, r->found ? "best.yaml, " : "");
}

/* A Pareto front (objectives: with two or three entries): the table of
 * its points. */
static void report_front(const sw_problem *s, const sw_opt_front *f, const char *dir)
{
    printf("study %s: Pareto front of", s->name);
    for (int j = 0; j < f->n_objectives; j++) printf("%s %s", j ? "," : "", f->objective[j]);
    printf(" on");
    for (int k = 0; k < s->n_terrains; k++) printf("%s %s", k ? "," : "", s->terrains[k].name);
    printf("\n  method         epsilon-constraint: each objective alone, then %s with the other%s held at levels "
           "between the ends (%s)\n", f->objective[0], f->n_objectives > 2 ? "s" : "", s->algorithm);
    printf("  points         %d non-dominated of %d feasible solutions (%d runs, %d without a feasible design)\n",
           f->n_points, f->solutions, f->runs, f->infeasible_runs);
    printf("    %5s", "point");
    for (int j = 0; j < f->n_objectives; j++) printf(" %22s", f->quantity[j]);
    for (int i = 0; i < f->n_vars && i < 4; i++) printf(" %22s", f->var[i]);
    printf("\n");
    for (int p = 0; p < f->n_points; p++) {
        printf("    %5d", p + 1);
        for (int j = 0; j < f->n_objectives; j++) printf(" %22.6g", f->points[p].f[j]);
        for (int i = 0; i < f->n_vars && i < 4; i++) printf(" %22.6g", f->points[p].x[i]);
        printf("%s\n", f->points[p].source < 0 ? "  (an end: that objective alone)" : "");
    }
    printf("  evaluations    %ld, %.3g s%s\n", f->evaluations, f->wall_time, f->stopped ? " (stopped)" : "");
    printf("  wrote          %s/{front.csv, front.json, points/point-NN.yaml}\n", dir);
}

/* The one policy for a signal (cli.h): nothing written, exit 130. */
static int interrupted(const progress_state *ps, const char *dir)
{
    fprintf(stderr, "sidewind: interrupted after %ld evaluations; nothing written to %s\n", ps->evaluations, dir);
    return CLI_INTERRUPTED;
}

static int run_front(const sw_problem *s, const char *dir, int tty, int quiet, progress_state *ps)
{
    sw_opt_front *f = NULL;
    int st = sw_opt_front_run(&f, s, show_progress, ps);
    if (tty && ps->shown) fputc('\n', stderr);
    if (cli_interrupted) {
        sw_opt_front_free(f);
        return interrupted(ps, dir);
    }
    if (st) return cli_fail_status(st);
    int rc = CLI_OK;
    if ((st = sw_opt_front_write(f, s, dir))) {
        cli_fail_status(st);
        rc = CLI_RUNTIME;
    } else if (!quiet) report_front(s, f, dir);
    if (!rc && f->n_points < 2) rc = cli_fail(CLI_RUNTIME, "the front has %d point(s): see %s/front.json", f->n_points, dir);
    sw_opt_front_free(f);
    return rc;
}

int cmd_optimize(int argc, char **argv)
{
    const char *study = NULL, *dir = NULL, *alg = NULL;
    long seed = -1, maxev = 0, jobs = 0;
    int quiet = 0, no_sens = 0;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i], *val = NULL;
        int takes = !strcmp(o, "-o") || !strcmp(o, "--output") || !strcmp(o, "--algorithm") || !strcmp(o, "--seed") ||
                    !strcmp(o, "--max-evaluations") || !strcmp(o, "--jobs");
        if (takes) {
            if (i + 1 >= argc) return cli_missing_value("optimize", o);
            val = argv[++i];
        }
        if (cli_is_help(o)) {
            fputs(optimize_usage, stdout);
            return CLI_OK;
        } else if (!strcmp(o, "--quantities")) {
            return list_quantities();
        } else if (!strcmp(o, "-o") || !strcmp(o, "--output")) {
            if (!*val) return cli_fail(CLI_INPUT, "%s needs a folder", o);
            dir = val;
        } else if (!strcmp(o, "--algorithm")) {
            alg = val;
        } else if (!strcmp(o, "--seed")) {
            if (cli_parse_int(val, 0, 4294967295L, &seed)) return cli_fail(CLI_INPUT, "--seed needs an integer >= 0");
        } else if (!strcmp(o, "--max-evaluations")) {
            if (cli_parse_int(val, 1, 100000000L, &maxev)) return cli_fail(CLI_INPUT, "--max-evaluations needs 1..1e8");
        } else if (!strcmp(o, "--jobs")) {
            if (cli_opt_jobs(val, &jobs)) return CLI_INPUT;
        } else if (!strcmp(o, "--quiet")) {
            quiet = 1;
        } else if (!strcmp(o, "--no-sensitivities")) {
            no_sens = 1;
        } else if (o[0] == '-' && o[1]) {
            return cli_fail(CLI_INPUT, "optimize: unknown option '%s' (see sidewind optimize --help)", o);
        } else if (!study) {
            study = o;
        } else {
            return cli_fail(CLI_INPUT, "optimize: one study file expected, got '%s' and '%s'", study, o);
        }
    }
    if (!study) return cli_fail(CLI_INPUT, "optimize: give a study file (see sidewind optimize --help)");
    if (cli_parse_only) return CLI_OK;
    sw_problem *s = malloc(sizeof *s);
    if (!s) return cli_fail(CLI_RUNTIME, "out of memory");
    int st = sw_problem_load(s, study);
    if (!st) st = sw_parts_resolve_mass(&s->base, study); /* the base design's mass_g: auto */
    if (st) {
        free(s);
        int rc = cli_fail_file(st, study, SW_FILE_STUDY);
        if (strstr(sw_errmsg(), "unknown quantity")) fputs("sidewind: 'sidewind optimize --quantities' lists them\n", stderr);
        return rc;
    }
    if (alg) {
        if (strlen(alg) >= sizeof s->algorithm) {
            free(s);
            return cli_fail(CLI_INPUT, "--algorithm '%s' is too long", alg);
        }
        snprintf(s->algorithm, sizeof s->algorithm, "%s", alg);
    }
    if (seed >= 0) s->seed = (unsigned long)seed;
    if (maxev > 0) s->max_evaluations = maxev;
    if (jobs > 0) s->threads = (int)jobs;
    if (no_sens) s->no_sensitivities = 1;
    cli_warn_plausibility(&s->base);
    if ((st = sw_problem_validate(s))) {
        free(s);
        return cli_fail_status(st);
    }
    char defdir[4096];
    if (!dir) {
        snprintf(defdir, sizeof defdir, "export/%s", s->name);
        dir = defdir;
    }
    int tty = !quiet && isatty(2);
    progress_state ps = {0, 0, unit_of(&s->objective), tty, 0};
    cli_catch_signals(CLI_SIG_RESTART);
    if (s->n_objectives >= 2) {
        int frc = run_front(s, dir, tty, quiet, &ps);
        free(s);
        return frc;
    }
    sw_opt_result *r = NULL;
    st = sw_optimize(&r, s, show_progress, &ps);
    if (tty && ps.shown) fputc('\n', stderr);
    if (cli_interrupted) {
        sw_opt_result_free(r);
        free(s);
        return interrupted(&ps, dir);
    }
    if (st) {
        free(s);
        return cli_fail_status(st);
    }
    int rc = CLI_OK;
    if ((st = sw_opt_write(r, s, dir))) {
        rc = cli_fail_status(st);
        rc = CLI_RUNTIME;
    } else {
        if (!quiet) report(s, r, dir);
        if (!r->feasible)
            rc = cli_fail(CLI_RUNTIME, "no feasible design found (%s); see %s/history.csv",
                          r->found ? r->best.message : "no valid design", dir);
    }
    sw_opt_result_free(r);
    free(s);
    return rc;
}
