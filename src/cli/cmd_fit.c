/* sidewind terrain fit: fit terrain keys to measured speeds (library:
 * sidewind/experiments.h; docs/experiments.md).  Parses the options,
 * reports progress and the fit, writes the fitted terrain atomically. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/cli.h"

static const char fit_usage[] =
    "usage: sidewind terrain fit EXPERIMENTS --fit KEY[=LO:HI][,KEY...] [--terrain T] [-o FITTED.yaml]\n"
    "                            [--name NAME] [--method lm|bobyqa] [--global] [--global-evals N]\n"
    "                            [--max-iter N] [--threads N] [--n-phi N] [--n-psi N] [--tol T]\n"
    "                            [--json] [--quiet]\n"
    "Fit terrain keys to measured speeds by weighted least squares: each row of EXPERIMENTS\n"
    "(CSV or YAML, docs/experiments.md) is solved on the terrain, and its residual is\n"
    "(model - measured) / (sd / sqrt(trials)); a measured stuck row is satisfied where the\n"
    "model is stuck and costs its speed otherwise, a measured motion where the model is stuck\n"
    "costs the stick margin.  Prints the fitted values with standard errors, their\n"
    "correlations, the residual of every row, chi^2/dof and the stuck/moving verdicts\n"
    "reproduced; names keys the data cannot separate.\n"
    "  --fit KEYS        comma list of terrain keys, each optionally with bounds KEY=LO:HI\n"
    "                    (file units): zeta_N_per_cm3 (or coefficients, a factor on a terrain's\n"
    "                    own set), C, gamma0_deg, lambda, rho_c_kg_per_m3, dh_k,\n"
    "                    friction_angle_deg, wall_friction_deg, K0.  Default bounds: the start\n"
    "                    value / 10 to x 10; angles over their physical range\n"
    "  --terrain T       start terrain, preset or file (default glass-beads-1mm); the keys not\n"
    "                    fitted keep its values\n"
    "  -o FITTED.yaml    write the fitted terrain there (atomically), with its provenance\n"
    "  --name NAME       the fitted terrain's name (default: the stem of -o, else START-fit)\n"
    "  --method M        lm: Levenberg-Marquardt (default); bobyqa: NLopt's BOBYQA on chi^2\n"
    "  --global          a global search first (NLopt DIRECT-L over the bounds)\n"
    "  --global-evals N  its budget of chi^2 evaluations (default 40 per key)\n"
    "  --max-iter N      local iterations (default 100)\n"
    "  --threads N       OpenMP threads for the rows (default: all)\n"
    "  --n-phi N, --n-psi N, --tol T   model resolution and solver tolerance (as eval)\n"
    "  --json            the fit as JSON on stdout\n"
    "  --quiet           no progress line\n"
    "Exit 2 for bad input (with file:line for a bad row), 1 when a row has no steady state\n"
    "at the start terrain, 130 when interrupted (nothing written).\n";

typedef struct fit_args {
    const char *exp, *terrain, *out, *name, *keys;
    int json, quiet;
    sw_fit_options o;
} fit_args;

static int parse_keys(const char *s, sw_fit_key_spec *ks, int *n)
{
    char buf[1024];
    if (strlen(s) >= sizeof buf) return cli_fail(CLI_INPUT, "--fit: the list is too long");
    snprintf(buf, sizeof buf, "%s", s);
    *n = 0;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        if (*n >= SW_FIT_MAX_KEYS) return cli_fail(CLI_INPUT, "--fit: at most %d keys", SW_FIT_MAX_KEYS);
        sw_fit_key_spec *k = &ks[(*n)++];
        k->lo = k->hi = NAN;
        char *eq = strchr(tok, '=');
        if (eq) {
            *eq = '\0';
            char *colon = strchr(eq + 1, ':');
            if (!colon) return cli_fail(CLI_INPUT, "--fit %s=%s: bounds are LO:HI", tok, eq + 1);
            *colon = '\0';
            if (cli_parse_double(eq + 1, &k->lo) || cli_parse_double(colon + 1, &k->hi) || !(k->lo < k->hi))
                return cli_fail(CLI_INPUT, "--fit %s: bounds '%s:%s' are not two numbers LO < HI", tok, eq + 1,
                                colon + 1);
        }
        if (!*tok || strlen(tok) >= sizeof k->key) return cli_fail(CLI_INPUT, "--fit: empty or overlong key '%s'", tok);
        snprintf(k->key, sizeof k->key, "%s", tok);
    }
    if (*n == 0) return cli_fail(CLI_INPUT, "--fit needs at least one terrain key");
    return CLI_OK;
}

static int parse_args(fit_args *a, int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
        long n;
        if (cli_is_help(o)) {
            fputs(fit_usage, stdout);
            return CLI_HELP;
        } else if (!strcmp(o, "--json")) {
            a->json = 1;
        } else if (!strcmp(o, "--quiet")) {
            a->quiet = 1;
        } else if (!strcmp(o, "--global")) {
            a->o.global = 1;
        } else if (!strcmp(o, "--fit") || !strcmp(o, "--terrain") || !strcmp(o, "-o") || !strcmp(o, "--name") ||
                   !strcmp(o, "--method") || !strcmp(o, "--global-evals") || !strcmp(o, "--max-iter") ||
                   !strcmp(o, "--threads") || !strcmp(o, "--n-phi") || !strcmp(o, "--n-psi") || !strcmp(o, "--tol")) {
            if (!v) return cli_missing_value("terrain fit", o);
            i++;
            int rc = cli_model_option(&a->o.model, CLI_MODEL_RES | CLI_MODEL_TOL, o, v);
            if (rc > 0) return rc;
            if (rc == 0) continue;
            if (!strcmp(o, "--fit")) a->keys = v;
            else if (!strcmp(o, "--terrain")) a->terrain = v;
            else if (!strcmp(o, "-o")) a->out = v;
            else if (!strcmp(o, "--name")) a->name = v;
            else if (!strcmp(o, "--method")) {
                if (!strcmp(v, "lm")) a->o.method = SW_FIT_LM;
                else if (!strcmp(v, "bobyqa")) a->o.method = SW_FIT_BOBYQA;
                else return cli_fail(CLI_INPUT, "--method must be lm or bobyqa, not '%s'", v);
            } else if (!strcmp(o, "--global-evals")) {
                if (cli_parse_int(v, 1, 1000000, &n)) return cli_fail(CLI_INPUT, "--global-evals needs 1 to 1000000");
                a->o.global_evals = (int)n;
                a->o.global = 1;
            } else if (!strcmp(o, "--max-iter")) {
                if (cli_parse_int(v, 1, 100000, &n)) return cli_fail(CLI_INPUT, "--max-iter needs 1 to 100000");
                a->o.max_iter = (int)n;
            } else if (!strcmp(o, "--threads")) {
                if (cli_opt_jobs(v, &n)) return CLI_INPUT;
                a->o.threads = (int)n;
            }
        } else if (o[0] == '-' && o[1]) {
            return cli_fail(CLI_INPUT, "unknown option '%s' (see sidewind terrain fit --help)", o);
        } else if (a->exp) {
            return cli_fail(CLI_INPUT, "one experiments file expected, got '%s' and '%s'", a->exp, o);
        } else {
            a->exp = o;
        }
    }
    if (!a->exp) return cli_fail(CLI_INPUT, "give an experiments file (see sidewind terrain fit --help)");
    if (!a->keys) return cli_fail(CLI_INPUT, "give the terrain keys to fit with --fit KEY[,KEY...]");
    return CLI_OK;
}

typedef struct progress {
    int tty, shown;
} progress;

static int on_progress(void *ctx, int evals, double chi2)
{
    progress *p = ctx;
    if (p->tty) {
        fprintf(stderr, "\rfit: %d evaluations, chi2 %-12.6g", evals, chi2);
        fflush(stderr);
        p->shown = 1;
    }
    return cli_interrupted != 0;
}

static void print_text(FILE *f, const fit_args *a, const sw_experiments *e, const sw_terrain *start,
                       const sw_fit_result *r, double secs)
{
    fprintf(f, "terrain fit: %zu rows of %s on %s (dh_mode %s)\n", e->n, e->path, start->name,
            sw_dh_mode_str(start->dh_mode));
    fprintf(f, "  %s%s, %d iterations, %d evaluations of every row, %.2f s%s\n",
            a->o.method == SW_FIT_LM ? "Levenberg-Marquardt" : "NLopt BOBYQA", a->o.global ? " after DIRECT-L" : "",
            r->iterations, r->evaluations, secs, r->converged ? "" : " (NOT converged: raise --max-iter)");
    fprintf(f, "  %-20s %12s %14s %11s  %s\n", "key", "start", "fitted", "se", "bounds");
    for (int j = 0; j < r->n_keys; j++)
        fprintf(f, "  %-20s %12.6g %14.8g %11.3g  [%g, %g]%s\n", r->key[j].key, r->start[j], r->value[j], r->se[j],
                r->key[j].lo, r->key[j].hi, r->at_bound[j] ? (r->at_bound[j] < 0 ? " at lower bound" : " at upper bound") : "");
    if (r->n_keys > 1) {
        fprintf(f, "  correlation\n  %-20s", "");
        for (int b = 0; b < r->n_keys; b++) fprintf(f, " %14.14s", r->key[b].key);
        fputc('\n', f);
        for (int a2 = 0; a2 < r->n_keys; a2++) {
            fprintf(f, "  %-20s", r->key[a2].key);
            for (int b = 0; b < r->n_keys; b++) fprintf(f, " %14.3f", r->corr[a2][b]);
            fputc('\n', f);
        }
    }
    double red = r->dof > 0 ? r->chi2 / (double)r->dof : NAN;
    fprintf(f, "  chi2 %.6g for %ld degrees of freedom: chi2/dof %.4g (start: chi2 %.6g)\n", r->chi2, r->dof, red,
            r->chi2_start);
    if (red > 2)
        fprintf(f, "  chi2/dof > 2: the model misses the data by more than their scatter; the standard errors\n"
                   "  scaled by sqrt(chi2/dof) are the more honest ones\n");
    fprintf(f, "  verdicts: %d of %d rows reproduced (measured stuck: %d of %d)\n", r->verdicts_ok, r->verdicts_total,
            r->stuck_ok, r->stuck_total);
    if (r->note[0]) fprintf(f, "  note: %s\n", r->note);
    fputs("  rows (residual = (model - measured) / (sd / sqrt(trials)))\n", f);
    cli_experiments_text(f, e, r->eval);
}

static void print_json(FILE *f, const fit_args *a, const sw_experiments *e, const sw_terrain *start,
                       const sw_fit_result *r, double secs)
{
    fputs("{\n  \"experiments\": ", f);
    sw_json_string(f, e->path);
    fprintf(f, ",\n  \"sha256\": \"%s\",\n  \"start_terrain\": ", e->sha256);
    sw_json_string(f, start->name);
    fprintf(f, ",\n  \"method\": \"%s\",\n  \"global\": %s,\n  \"keys\": [", a->o.method == SW_FIT_LM ? "lm" : "bobyqa",
            a->o.global ? "true" : "false");
    for (int j = 0; j < r->n_keys; j++) {
        fprintf(f, "%s\n    {\"key\": \"%s\", \"start\": ", j ? "," : "", r->key[j].key);
        sw_json_number(f, r->start[j]);
        fputs(", \"value\": ", f);
        sw_json_number(f, r->value[j]);
        fputs(", \"se\": ", f);
        sw_json_number(f, r->se[j]);
        fputs(", \"lo\": ", f);
        sw_json_number(f, r->key[j].lo);
        fputs(", \"hi\": ", f);
        sw_json_number(f, r->key[j].hi);
        fprintf(f, ", \"at_bound\": %d}", r->at_bound[j]);
    }
    fputs("\n  ],\n  \"correlation\": [", f);
    for (int i = 0; i < r->n_keys; i++) {
        fputs(i ? ", [" : "[", f);
        for (int j = 0; j < r->n_keys; j++) {
            if (j) fputs(", ", f);
            sw_json_number(f, r->corr[i][j]);
        }
        fputc(']', f);
    }
    fputs("],\n  \"chi2\": ", f);
    sw_json_number(f, r->chi2);
    fprintf(f, ",\n  \"dof\": %ld,\n  \"chi2_per_dof\": ", r->dof);
    sw_json_number(f, r->dof > 0 ? r->chi2 / (double)r->dof : NAN);
    fputs(",\n  \"chi2_start\": ", f);
    sw_json_number(f, r->chi2_start);
    fprintf(f, ",\n  \"verdicts_ok\": %d,\n  \"verdicts_total\": %d,\n  \"stuck_ok\": %d,\n  \"stuck_total\": %d,\n",
            r->verdicts_ok, r->verdicts_total, r->stuck_ok, r->stuck_total);
    fprintf(f, "  \"iterations\": %d,\n  \"evaluations\": %d,\n  \"converged\": %s,\n  \"seconds\": %.3f,\n  \"note\": ",
            r->iterations, r->evaluations, r->converged ? "true" : "false", secs);
    sw_json_string(f, r->note);
    fputs(",\n  \"output\": ", f);
    if (a->out) sw_json_string(f, a->out);
    else fputs("null", f);
    fputs(",\n  \"rows\": [", f);
    cli_experiments_json_rows(f, e, r->eval, "    ");
    fputs("\n  ]\n}\n", f);
}

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The fitted terrain's name: --name, else the stem of -o, else START-fit. */
static int set_name(sw_terrain *t, const fit_args *a, const char *start_name)
{
    char name[SW_NAME_MAX] = "";
    if (a->name) {
        if (strlen(a->name) >= sizeof t->name) return cli_fail(CLI_INPUT, "--name: longer than %zu bytes", sizeof t->name - 1);
        snprintf(name, sizeof name, "%s", a->name);
    } else if (a->out) {
        const char *b = strrchr(a->out, '/');
        b = b ? b + 1 : a->out;
        const char *dot = strrchr(b, '.');
        size_t n = dot && dot != b ? (size_t)(dot - b) : strlen(b);
        if (n > 0 && n < sizeof name) snprintf(name, sizeof name, "%.*s", (int)n, b);
    }
    if (!*name) snprintf(name, sizeof name, "%.*s-fit", (int)(sizeof name - 5), start_name);
    snprintf(t->name, sizeof t->name, "%s", name);
    return CLI_OK;
}

static int write_fitted(sw_fit_result *r, const sw_experiments *e, const fit_args *a, const char *start_name)
{
    long long date = (long long)time(NULL);
    const char *sde = getenv("SOURCE_DATE_EPOCH"); /* reproducible outputs */
    if (sde && *sde) date = atoll(sde);
    sw_atomic_file af;
    if (sw_atomic_open(&af, a->out, "w")) return cli_fail(CLI_RUNTIME, "%s", sw_errmsg());
    int rc = cli_commit(&af, sw_fit_write_terrain(af.f, r, e, start_name, date));
    if (rc || !af.tmp[0]) return rc; /* a device written in place (/dev/null) cannot be read back */
    /* what was written must load as a terrain (and be the fitted one) */
    sw_terrain back;
    int st = sw_terrain_load(&back, a->out);
    return st ? cli_fail_status(st) : CLI_OK;
}

int cmd_terrain_fit(int argc, char **argv)
{
    fit_args a = {.o = SW_FIT_OPTIONS_INIT};
    int rc = parse_args(&a, argc, argv);
    if (rc || cli_parse_only) return rc == CLI_HELP ? CLI_OK : rc;
    sw_fit_key_spec ks[SW_FIT_MAX_KEYS];
    int nk = 0;
    if ((rc = parse_keys(a.keys, ks, &nk))) return rc;
    if (a.out && sw_report_check_output(a.out)) /* an output that cannot be written: a runtime failure */
        return cli_fail(CLI_RUNTIME, "%s", sw_errmsg());
    sw_terrain start;
    if ((rc = cli_load_terrain(&start, a.terrain)) != CLI_OK) return rc;
    sw_experiments e;
    if ((rc = cli_load_experiments(&e, a.exp)) != CLI_OK) return rc;
    progress p = {!a.quiet && isatty(2), 0};
    a.o.progress = on_progress;
    a.o.progress_ctx = &p;
    cli_catch_signals(CLI_SIG_RESTART);
    sw_fit_result r;
    double t0 = now_s();
    int st = sw_terrain_fit(&r, &e, &start, ks, nk, &a.o);
    double secs = now_s() - t0;
    if (p.shown) fputc('\n', stderr);
    if (cli_interrupted) {
        sw_experiments_free(&e);
        fprintf(stderr, "sidewind: interrupted; nothing written\n");
        return CLI_INTERRUPTED;
    }
    if (st) {
        sw_experiments_free(&e);
        return cli_fail_status(st);
    }
    rc = set_name(&r.terrain, &a, start.name);
    if (!rc && a.out) rc = write_fitted(&r, &e, &a, start.name);
    if (!rc) {
        if (a.json) print_json(stdout, &a, &e, &start, &r, secs);
        else {
            print_text(stdout, &a, &e, &start, &r, secs);
            if (a.out) printf("  wrote %s (terrain '%s')\n", a.out, r.terrain.name);
        }
        rc = cli_stdout_check(rc);
    }
    sw_fit_result_free(&r);
    sw_experiments_free(&e);
    return rc;
}
