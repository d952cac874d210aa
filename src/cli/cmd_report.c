/* sidewind report: one HTML page comparing candidate designs (library:
 * sidewind/report.h; docs/report.md). */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "sidewind/report.h"

static const char report_usage[] =
    "usage: sidewind report [DESIGN...] [--set KEY=VALUE ...] [--terrain T ...] [--study DIR ...]\n"
    "                       [--parts DIR ...] [-o FILE] [--slopes FROM:TO:STEP] [--rps FROM:TO:STEP]\n"
    "                       [--n-phi N] [--n-psi N] [--tol T] [--jobs N] [--title TEXT]\n"
    "                       [--experiments FILE] [--no-renders] [--no-validation] [--quiet]\n"
    "One self-contained HTML page (inline SVG plots and styles, nothing loaded from\n"
    "elsewhere) comparing candidate designs (default: the embedded huang2023): every\n"
    "design key and derived quantity, the steady state on each terrain (default\n"
    "glass-beads-1mm; the numbers of `sidewind eval --json`), speed vs slope and vs motor\n"
    "speed, cost of transport vs speed, the paper's experiments and findings on the\n"
    "first design and terrain (as sidewind validate), each optimization study's\n"
    "convergence and explored points, exported parts (a parts.json beside the design\n"
    "or in export/<design name>/) with renders, and the settings to reproduce it.\n"
    "  -o FILE               output page (default report.html); written atomically\n"
    "  --set KEY=VALUE       set a design key as a design file would (rod.coils=3) in every\n"
    "                        candidate, after its file; repeatable, the last setting of a key wins\n"
    "  --terrain T           a preset or terrain file; repeat for more terrains\n"
    "  --study DIR|DB        a folder written by sidewind optimize (summary.json, history.csv)\n"
    "                        or a database written by sidewind study\n"
    "  --parts DIR           a folder written by sidewind export, for the design its manifest names\n"
    "  --experiments FILE    measured speeds (CSV or YAML, docs/experiments.md): a table of model vs\n"
    "                        measured on every terrain (residual, chi^2/dof, stuck/moving verdicts),\n"
    "                        and the rows of each candidate's design drawn with +-sd error bars on\n"
    "                        its speed-vs-slope and speed-vs-motor-speed plots\n"
    "  --slopes FROM:TO:STEP slope sweep in deg (default 0:40:0.5)\n"
    "  --rps FROM:TO:STEP    motor-speed sweep in rev/s (default 0.25:3.5:0.05)\n"
    "  --n-phi N, --n-psi N, --tol T   resolution of every solve (defaults 96, 16, 1e-9)\n"
    "  --jobs N              threads for the sweeps (default: all cores)\n"
    "  --title TEXT          the page's title\n"
    "  --no-renders          list exported parts without rendering them\n"
    "  --no-validation       leave out the section \"Against the paper\"\n"
    "  --quiet               print nothing on success\n"
    "Exit 2 for a bad option, a missing or invalid design, terrain, study or experiments file\n"
    "(with its file:line), or an output\n"
    "that cannot be written (nothing is written then); 1 when the page cannot be made.\n";

static int parse_range(const char *s, double out[3])
{
    if (!s) return -1;
    char buf[256];
    snprintf(buf, sizeof buf, "%s", s);
    int colons = 0;
    for (char *p = buf; *p; p++)
        if (*p == ':') *p = ',', colons++;
    return colons == 2 ? cli_parse_vec(buf, out, 3) : -1;
}

/* The command line as a shell would take it back. */
static void command_line(char *out, size_t cap, int argc, char **argv)
{
    size_t l = (size_t)snprintf(out, cap, "sidewind");
    for (int i = 0; i < argc && l + 4 < cap; i++) {
        const char *a = argv[i];
        int plain = *a != '\0';
        for (const char *p = a; *p; p++)
            if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789-_./:=,+@%", *p)) plain = 0;
        l += (size_t)snprintf(out + l, cap - l, " ");
        if (plain) {
            l += (size_t)snprintf(out + l, cap - l, "%s", a);
            continue;
        }
        l += (size_t)snprintf(out + l, cap - l, "'");
        for (const char *p = a; *p && l + 5 < cap; p++)
            l += (size_t)(*p == '\'' ? snprintf(out + l, cap - l, "'\\''") : snprintf(out + l, cap - l, "%c", *p));
        l += (size_t)snprintf(out + l, cap - l, "'");
    }
    if (l >= cap) out[cap - 1] = '\0';
}

/* The line printed on success. */
static void print_done(const sw_report *r, const char *out)
{
    sw_report_stats s;
    sw_report_get_stats(r, &s);
    char studies_txt[32] = "";
    if (s.studies) snprintf(studies_txt, sizeof studies_txt, ", %d stud%s", s.studies, s.studies == 1 ? "y" : "ies");
    char val_txt[96] = "";
    if (s.validation_solves)
        snprintf(val_txt, sizeof val_txt, ", against the paper %ld in %.2f s", s.validation_solves, s.validation_s);
    printf("report: %zu candidate%s on %zu terrain%s%s; %ld steady states in %.2f s (%d thread%s)%s, "
           "%d plots, %d renders; %.2f s in all\nwrote %s\n",
           sw_report_design_count(r), sw_report_design_count(r) == 1 ? "" : "s", sw_report_terrain_count(r),
           sw_report_terrain_count(r) == 1 ? "" : "s", studies_txt, s.solves, s.solve_s, s.threads,
           s.threads == 1 ? "" : "s", val_txt, s.plots,
           s.renders, s.total_s, out);
}

#define MAXLIST 64

int cmd_report(int argc, char **argv)
{
    const char *designs[MAXLIST], *terrains[MAXLIST], *studies[MAXLIST], *parts[MAXLIST];
    int nd = 0, nt = 0, ns = 0, np = 0, quiet = 0;
    const char *out = "report.html", *experiments = NULL;
    sw_report_options o = SW_REPORT_OPTIONS_INIT;
    cli_sets sets = {.n = 0};
    for (int i = 1; i < argc; i++) {
        char *a = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
#define TAKE()                                                                                   \
    do {                                                                                         \
        if (!val) return cli_missing_value("report", a);                                     \
        i++;                                                                                 \
    } while (0)
#define PUSH(list, n, what)                                                                      \
    do {                                                                                         \
        if (n == MAXLIST) return cli_fail(CLI_INPUT, "report: more than %d %s", MAXLIST, what); \
        list[n++] = val;                                                                         \
    } while (0)
        long v;
        int c;
        double rg[3];
        if (cli_is_help(a)) {
            fputs(report_usage, stdout);
            return CLI_OK;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
            TAKE();
            out = val;
        } else if (!strcmp(a, "--terrain")) {
            TAKE();
            PUSH(terrains, nt, "terrains");
        } else if (!strcmp(a, "--study")) {
            TAKE();
            PUSH(studies, ns, "studies");
        } else if (!strcmp(a, "--parts")) {
            TAKE();
            PUSH(parts, np, "parts folders");
        } else if (!strcmp(a, "--experiments")) {
            TAKE();
            experiments = val;
        } else if (!strcmp(a, "--slopes")) {
            TAKE();
            if (parse_range(val, rg)) return cli_fail(CLI_INPUT, "--slopes needs FROM:TO:STEP in deg, e.g. 0:30:1");
            o.slope_from_deg = rg[0], o.slope_to_deg = rg[1], o.slope_step_deg = rg[2];
        } else if (!strcmp(a, "--rps")) {
            TAKE();
            if (parse_range(val, rg)) return cli_fail(CLI_INPUT, "--rps needs FROM:TO:STEP in rev/s, e.g. 0.5:3:0.1");
            o.rps_from = rg[0], o.rps_to = rg[1], o.rps_step = rg[2];
        } else if (!strcmp(a, "--n-phi") || !strcmp(a, "--n-psi") || !strcmp(a, "--tol")) {
            TAKE();
            if (cli_model_option(&o.model, CLI_MODEL_RES | CLI_MODEL_TOL, a, val)) return CLI_INPUT;
        } else if (!strcmp(a, "--jobs")) {
            TAKE();
            if (cli_opt_jobs(val, &v)) return CLI_INPUT;
            o.threads = (int)v;
        } else if (!strcmp(a, "--title")) {
            TAKE();
            o.title = val;
        } else if (!strcmp(a, "--no-renders")) {
            o.renders = 0;
        } else if (!strcmp(a, "--no-validation")) {
            o.validation = 0;
        } else if (!strcmp(a, "--quiet") || !strcmp(a, "-q")) {
            quiet = 1;
        } else if ((c = cli_opt_set(&sets, argc, argv, &i)) >= 0) {
            if (c) return c;
        } else if (a[0] == '-' && a[1]) {
            return cli_fail(CLI_INPUT, "report: unknown option '%s' (see sidewind report --help)", a);
        } else {
            val = a;
            PUSH(designs, nd, "designs");
        }
#undef TAKE
#undef PUSH
    }
    int st = sw_report_options_validate(&o);
    if (st) return cli_fail_status(st);
    const char *sde = getenv("SOURCE_DATE_EPOCH"); /* reproducible builds' convention */
    if (sde && *sde) {
        char *end;
        long long t = strtoll(sde, &end, 10);
        if (*end || t < 0) return cli_fail(CLI_INPUT, "SOURCE_DATE_EPOCH='%s' is not a number of seconds", sde);
        o.date = t;
    }
    if (cli_parse_only) return CLI_OK;
    sw_report *r;
    if ((st = sw_report_create(&r))) return cli_fail_status(st);
    int rc = CLI_OK;
    for (int i = 0; i < (nd ? nd : 1) && !rc; i++) {
        sw_design d;
        rc = cli_load_design_sets(&d, nd ? designs[i] : NULL, &sets);
        if (!rc && (st = sw_report_add_design(r, &d, nd ? designs[i] : NULL))) rc = cli_fail_status(st);
    }
    for (int k = 0; k < nt && !rc; k++) {
        sw_terrain t;
        rc = cli_load_terrain(&t, terrains[k]);
        if (!rc && (st = sw_report_add_terrain(r, &t))) rc = cli_fail_status(st);
    }
    for (int s = 0; s < ns && !rc; s++)
        if ((st = sw_report_add_study(r, studies[s]))) rc = cli_fail_status(st);
    for (int p = 0; p < np && !rc; p++)
        if ((st = sw_report_add_parts(r, parts[p]))) rc = cli_fail_status(st);
    if (!rc && experiments && (st = sw_report_add_experiments(r, experiments))) rc = cli_fail_status(st);
    if (!rc && (st = sw_report_check_output(out))) rc = cli_fail_status(st); /* a write failure: 1 */
    char cmd[4096];
    command_line(cmd, sizeof cmd, argc, argv);
    o.command = cmd;
    if (!rc) cli_catch_signals(CLI_SIG_RESTART); /* the policy: nothing written, exit 130 */
    if (!rc && (st = sw_report_compute(r, &o))) rc = cli_fail(sw_status_is_input_error(st) && st != SW_ERR_IO ? CLI_INPUT : CLI_RUNTIME, "%s", sw_errmsg());
    if (!rc && cli_interrupted) rc = cli_fail(CLI_INTERRUPTED, "interrupted; nothing written to %s", out);
    if (!rc && (st = sw_report_save(r, out))) rc = cli_fail(CLI_RUNTIME, "%s", sw_errmsg());
    if (!rc && !quiet) print_done(r, out);
    sw_report_free(r);
    return rc;
}
