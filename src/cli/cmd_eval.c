/* sidewind eval / sweep: steady states of a design (the sweep itself is
 * the library's, sidewind/sweep.h). */
#define _POSIX_C_SOURCE 200809L /* SIGHUP */
#include <math.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "sidewind/quantities.h"

typedef struct eval_args {
    const char *design, *terrain, *csv;
    int json;
    sw_model_options opt;
    cli_sets sets; /* --set, --slope, --rps in command-line order */
} eval_args;

/* Options shared by eval and sweep; returns -1 if argv[*i] is not one, or
 * an exit code > 0 on a bad value, or 0 when consumed. */
static int common_option(eval_args *a, int argc, char **argv, int *i)
{
    const char *o = argv[*i];
    const char *val = *i + 1 < argc ? argv[*i + 1] : NULL;
    int c;
    if ((c = cli_opt_set(&a->sets, argc, argv, i)) >= 0) return c;
    if (!strcmp(o, "--terrain")) {
        if (!val) return cli_fail(CLI_INPUT, "--terrain needs a preset name or a file");
        a->terrain = val;
    } else if ((c = cli_model_option(&a->opt, CLI_MODEL_RES | CLI_MODEL_TOL, o, val)) >= 0) {
        if (c) return c;
    } else if (!strcmp(o, "--yaw")) {
        if (!val || (strcmp(val, "free") && strcmp(val, "fixed")))
            return cli_fail(CLI_INPUT, "--yaw takes 'free' (a yaw rate balancing the yaw moment) or 'fixed'");
        a->opt.yaw_free = !strcmp(val, "free");
    } else {
        return -1;
    }
    (*i)++;
    return 0;
}

static const char *dh_str(const sw_terrain *t) { return sw_dh_mode_str(t->dh_mode); }

static void json_num(FILE *f, const char *key, double v, int comma)
{
    if (isfinite(v)) fprintf(f, "  \"%s\": %.10g%s\n", key, v, comma ? "," : "");
    else fprintf(f, "  \"%s\": null%s\n", key, comma ? "," : "");
}

/* The columns of eval --json and sweep --csv, in order: rows of the
 * quantities table (model/quantities.h), which computes each value. */
#define RESULT_COL(X, id) X(sw_quantity_name(SW_Q_##id), sw_quantity_value(SW_Q_##id, d, NULL, r))
#define RESULT_COLUMNS(X)                                                                                   \
    RESULT_COL(X, SPEED) RESULT_COL(X, HEADING) RESULT_COL(X, LATERAL_SPEED) RESULT_COL(X, AXIAL_SPEED)    \
    RESULT_COL(X, BODY_LENGTHS_PER_CYCLE) RESULT_COL(X, RIDE_HEIGHT) RESULT_COL(X, SINKAGE)                \
    RESULT_COL(X, FOOT_DEPTH) RESULT_COL(X, WAVE_BOUND) RESULT_COL(X, EXCEEDS_WAVE_BOUND) RESULT_COL(X, POWER) \
    RESULT_COL(X, TORQUE) RESULT_COL(X, COST_OF_TRANSPORT) RESULT_COL(X, TORQUE_MARGIN)                    \
    RESULT_COL(X, ROLL_MOMENT) RESULT_COL(X, ROLL_MOMENT_MGR) RESULT_COL(X, YAW_MOMENT)                    \
    RESULT_COL(X, YAW_MOMENT_MGR) RESULT_COL(X, STUCK) RESULT_COL(X, STICK_MARGIN) RESULT_COL(X, CONVERGED) \
    RESULT_COL(X, ITERATIONS) RESULT_COL(X, EVALUATIONS) RESULT_COL(X, RESIDUAL) RESULT_COL(X, SLOPE)      \
    RESULT_COL(X, MOTOR_RPS) RESULT_COL(X, MASS)

/* true/false rather than a number */
static int is_bool(const char *k)
{
    int q = sw_quantity_find(k);
    return q >= 0 && sw_quantity_row((sw_qid)q)->format == SW_QF_BOOL;
}

static void print_json(FILE *f, const sw_design *d, const sw_terrain *t, const sw_steady_result *r,
                       const sw_derived *dv, int yaw_free)
{
    fprintf(f, "{\n");
#define X(key, val)                                                                    \
    if (is_bool(key)) fprintf(f, "  \"%s\": %s,\n", key, (val) != 0 ? "true" : "false"); \
    else json_num(f, key, val, 1);
    RESULT_COLUMNS(X)
#undef X
    fprintf(f, "  \"slope_in_hole_set\": %s,\n", dv->slope_in_hole_set ? "true" : "false");
    fprintf(f, "  \"terrain\": \"%s\",\n", t->name);
    fprintf(f, "  \"dh_mode\": \"%s\",\n", dh_str(t));
    fprintf(f, "  \"design\": \"%s\",\n", d->name);
    if (yaw_free) {
        json_num(f, "yaw_rate_deg_s", r->yaw_rate * 180.0 / 3.14159265358979323846, 1);
        json_num(f, "turning_radius_mm", r->turning_radius * 1e3, 1);
    }
    fputs("  \"message\": ", f);
    sw_json_string(f, r->message);
    fputs("\n}\n", f);
}

/* "%.4g N m (%.3g m g R)", or "n/a" when the solver gave no moment */
static void moment_text(FILE *f, double m, double mgr)
{
    if (isfinite(m)) fprintf(f, "%.4g N m (%.3g m g R)", m, m / mgr);
    else fputs("n/a", f);
}

static void print_human(FILE *f, const sw_design *d, const sw_terrain *t, const sw_steady_result *r,
                        const sw_derived *dv, int yaw_free)
{
    fprintf(f, "design %s on %s (dh_mode %s): slope %.4g deg%s, motor %.4g rev/s\n", d->name, t->name,
            dh_str(t), d->slope * 180 / 3.14159265358979323846, dv->slope_in_hole_set ? "" : " (not in the hole set)",
            d->motor_rps);
    if (r->stuck) {
        fprintf(f, "  stuck: the robot cannot start (net resisting force %.3g m g in the weakest direction)\n",
                r->stick_margin / (d->mass * 9.80665));
    } else if (!r->converged) {
        fprintf(f, "  no steady state: %s\n", r->message);
        fprintf(f, "  wave bound     %8.3f mm/s\n", r->wave_bound * 1e3);
        fprintf(f, "  solver         %d iterations, %d evaluations", r->iterations, r->evaluations);
        if (isfinite(r->residual)) fprintf(f, ", residual %.2e N", r->residual);
        fputc('\n', f);
        return;
    } else {
        fprintf(f, "  speed          %8.3f mm/s  (%.4f body lengths per cycle)\n", r->speed * 1e3,
                r->body_lengths_per_cycle);
        fprintf(f, "  heading        %8.2f deg   (lateral %.3f mm/s, axial %.3f mm/s)\n",
                r->heading * 180 / 3.14159265358979323846, r->vy * 1e3, r->vx * 1e3);
        fprintf(f, "  wave bound     %8.3f mm/s%s\n", r->wave_bound * 1e3,
                r->exceeds_wave_bound ? "  EXCEEDED" : "");
    }
    fprintf(f, "  ride height    %8.3f mm    sinkage %.3f mm, feet %.3f mm deep\n", r->ride_height * 1e3,
            r->sinkage * 1e3, r->foot_depth * 1e3);
    fprintf(f, "  power          %8.4f W     torque %.4g N m, cost of transport %.4g\n", r->power,
            r->torque, r->cost_of_transport);
    if (isfinite(r->torque_margin)) fprintf(f, "  torque margin  %8.4g N m\n", r->torque_margin);
    /* cycle-averaged moments of the sand about the body's centre, also in
     * units of m g R (R the shell radius): roll turns the wave plane, yaw
     * the heading */
    double mgr = d->mass * 9.80665 * 0.5 * d->shell_diameter;
    fputs("  moments        roll ", f);
    moment_text(f, r->roll_moment, mgr);
    fputs(", yaw ", f);
    moment_text(f, r->yaw_moment, mgr);
    fputc('\n', f);
    if (yaw_free && !r->stuck) {
        if (r->yaw_rate != 0.0)
            fprintf(f, "  turning        radius %.4g m, yaw rate %.4g deg/s (%s seen from above)\n",
                    r->turning_radius, r->yaw_rate * 180 / 3.14159265358979323846,
                    r->yaw_rate > 0 ? "counter-clockwise" : "clockwise");
        else
            fputs("  turning        none (no yaw moment to balance)\n", f);
    }
    fprintf(f, "  solver         %s, %d iterations, %d evaluations, residual %.2e N\n",
            r->converged ? "converged" : "NOT converged", r->iterations, r->evaluations, r->residual);
}

static const char eval_usage[] =
    "usage: sidewind eval [DESIGN] [--set KEY=VALUE]... [--terrain NAME|FILE] [--slope DEG] [--rps X]\n"
    "                     [--json] [--n-phi N] [--n-psi N] [--tol T] [--mass auto] [--yaw free|fixed]\n"
    "Steady-state speed of a design (default: the embedded huang2023) on a terrain\n"
    "(default: glass-beads-1mm).  --set KEY=VALUE sets a design key as a design file would\n"
    "(rod.coils=3, mass_g=auto, anchor.slope_holes_deg=[0,15,30]; repeatable).  --slope and\n"
    "--rps are --set anchor.slope_deg=DEG and --set motor.speed_rps=X; all apply after the\n"
    "file, in command-line order (the last setting of a key wins).\n"
    "--mass auto: the mass of the printed parts (sidewind export) plus motor.mass_g, not mass_g.\n"
    "--yaw free: a yaw rate is an unknown too, balancing the yaw moment; reports the turning radius.\n";

int cmd_eval(int argc, char **argv)
{
    eval_args a = {0};
    int mass_auto = 0;
    a.opt = (sw_model_options)SW_MODEL_OPTIONS_INIT;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (cli_is_help(o)) {
            fputs(eval_usage, stdout);
            return CLI_OK;
        }
        int c = common_option(&a, argc, argv, &i);
        if (c > 0) return c;
        if (c == 0) continue;
        if (!strcmp(o, "--json")) {
            a.json = 1;
        } else if (!strcmp(o, "--slope")) {
            double x;
            if (cli_parse_double(val, &x)) return cli_fail(CLI_INPUT, "--slope needs a number (deg)");
            if (cli_sets_number(&a.sets, "--slope", "anchor.slope_deg", x)) return CLI_INPUT;
            i++;
        } else if (!strcmp(o, "--rps")) {
            double x;
            if (cli_parse_double(val, &x)) return cli_fail(CLI_INPUT, "--rps needs a number (rev/s)");
            if (cli_sets_number(&a.sets, "--rps", "motor.speed_rps", x)) return CLI_INPUT;
            i++;
        } else if (!strcmp(o, "--mass")) {
            if (!val || strcmp(val, "auto")) return cli_fail(CLI_INPUT, "--mass takes 'auto' (the printed parts and the motor)");
            mass_auto = 1;
            i++;
        } else if (o[0] == '-' && o[1]) {
            return cli_fail(CLI_INPUT, "eval: unknown option '%s' (see sidewind eval --help)", o);
        } else if (!a.design) {
            a.design = o;
        } else {
            return cli_fail(CLI_INPUT, "eval: more than one design given ('%s')", o);
        }
    }
    if (cli_parse_only) return CLI_OK;
    sw_design d;
    sw_terrain t;
    int rc = cli_load_design_sets(&d, a.design, &a.sets);
    if (rc) return rc;
    rc = cli_load_terrain(&t, a.terrain);
    if (rc) return rc;
    int st;
    if ((st = sw_design_validate(&d))) return cli_fail_status(st);
    if ((st = sw_model_options_validate(&a.opt))) return cli_fail_status(st);
    double kg;
    if (mass_auto && (st = sw_parts_mass(&d, &kg))) return cli_fail_status(st);
    if (mass_auto) d.mass = kg;
    cli_catch_signals(CLI_SIG_RESTART); /* the policy: a signal during the solve, nothing printed, exit 130 */
    sw_steady_result r;
    st = sw_steady_solve(&r, &d, &t, &a.opt);
    if (cli_interrupted) return cli_fail(CLI_INTERRUPTED, "interrupted; nothing printed");
    if (st && st != SW_ERR_NO_STEADY) return cli_fail_status(st);
    sw_derived dv;
    sw_design_derive(&dv, &d);
    if (a.json) print_json(stdout, &d, &t, &r, &dv, a.opt.yaw_free);
    else print_human(stdout, &d, &t, &r, &dv, a.opt.yaw_free);
    if (mass_auto && !a.json) printf("  mass (auto)    %8.1f g     printed parts and motor (sidewind export)\n", d.mass * 1e3);
    if (st == SW_ERR_NO_STEADY) {
        fprintf(stderr, "sidewind: no steady state: %s\n", r.message);
        return CLI_RUNTIME;
    }
    return CLI_OK;
}

/* ---- sweep ------------------------------------------------------------- */

/* --vary KEY=START:STOP:STEP into an axis of the sweep (sidewind/sweep.h). */
static int parse_vary(const char *s, sw_sweep_axis *v)
{
    const char *eq = strchr(s, '=');
    if (!eq) return cli_fail(CLI_INPUT, "--vary needs KEY=START:STOP:STEP, got '%s'", s);
    static char keys[2][128];
    static int which = 0;
    size_t kl = (size_t)(eq - s);
    if (kl == 0 || kl >= sizeof keys[0]) return cli_fail(CLI_INPUT, "--vary: bad key in '%s'", s);
    char *k = keys[which++ & 1];
    memcpy(k, s, kl);
    k[kl] = '\0';
    const sw_key_info *ki = sw_design_key_find(k);
    if (ki && ki->type != SW_KEY_NUMBER && ki->type != SW_KEY_INTEGER)
        return cli_fail(CLI_INPUT, "--vary: '%s' is a design key of %s, not a number: a sweep varies one number "
                                   "(a list or text takes --set)", k, ki->type == SW_KEY_LIST ? "a list" : "text");
    if (!ki) {
        const char *sug = sw_design_key_suggest(k);
        return cli_fail(CLI_INPUT, "--vary: '%s' is not a numeric design key%s%s%s", k,
                        sug ? " (did you mean '" : "", sug ? sug : "", sug ? "'?)" : "");
    }
    double x[3];
    char buf[256];
    snprintf(buf, sizeof buf, "%s", eq + 1);
    for (char *p = buf; *p; p++)
        if (*p == ':') *p = ',';
    if (cli_parse_vec(buf, x, 3)) return cli_fail(CLI_INPUT, "--vary %s: need START:STOP:STEP numbers", k);
    if (!(x[2] > 0) || x[1] < x[0])
        return cli_fail(CLI_INPUT, "--vary %s: need STOP >= START and STEP > 0", k);
    double cnt = floor((x[1] - x[0]) / x[2] + 1e-9) + 1;
    if (cnt > 1e6) return cli_fail(CLI_INPUT, "--vary %s: %.0f values is more than 1000000", k, cnt);
    v->key = k;
    v->start = x[0];
    v->step = x[2];
    v->n = (size_t)cnt;
    return 0;
}

/* SIGINT, SIGTERM, SIGHUP during a sweep: the cases not started are
 * skipped, nothing is written (a table with holes would look complete),
 * exit 130.  A second signal ends the program at once. */
static int sweep_stop(void *payload) { return (void)payload, cli_interrupted != 0; }

static void sweep_progress(size_t done, size_t total, void *payload)
{
    (void)payload;
    cli_progress("sweep", done, total);
}

/* The table: varied keys, then the eval --json names, one row per case;
 * returns the number of cases without a steady state. */
static int print_sweep_csv(FILE *out, const sw_sweep *sw)
{
    const int nv = sw_sweep_axes(sw);
    const sw_terrain *t = sw_sweep_terrain(sw);
    fprintf(out, "%s", sw_sweep_key(sw, 0));
    if (nv == 2) fprintf(out, ",%s", sw_sweep_key(sw, 1));
#define X(key, val) fprintf(out, ",%s", key);
    RESULT_COLUMNS(X)
#undef X
    fprintf(out, ",slope_in_hole_set,terrain,dh_mode,status,message\n");
    int failures = 0;
    for (size_t c = 0; c < sw_sweep_count(sw); c++) {
        const sw_sweep_case *k = sw_sweep_case_at(sw, c);
        const sw_steady_result *r = &k->result;
        const sw_design *d = &k->design;
        double x;
        sw_design_get(d, sw_sweep_key(sw, 0), &x);
        fprintf(out, "%.10g", x);
        if (nv == 2) {
            sw_design_get(d, sw_sweep_key(sw, 1), &x);
            fprintf(out, ",%.10g", x);
        }
#define X(key, val)                                                     \
    {                                                                   \
        double y_ = k->status && k->status != SW_ERR_NO_STEADY ? NAN : (val); \
        if (isnan(y_)) fprintf(out, ",");                               \
        else if (is_bool(key)) fprintf(out, ",%s", y_ != 0 ? "true" : "false"); \
        else if (isfinite(y_)) fprintf(out, ",%.10g", y_);              \
        else fprintf(out, ",%s", y_ > 0 ? "inf" : "-inf");              \
    }
        RESULT_COLUMNS(X)
#undef X
        sw_derived dvc;
        sw_design_derive(&dvc, d);
        fprintf(out, ",%s,%s,%s", dvc.slope_in_hole_set ? "true" : "false", t->name, sw_dh_mode_str(t->dh_mode));
        const char *status = k->status == 0 ? (r->stuck ? "stuck" : "ok")
                             : k->status == SW_ERR_NO_STEADY ? "no_steady_state" : "invalid";
        failures += k->status != 0;
        fprintf(out, ",%s,\"", status);
        for (const char *p = k->message; *p; p++) fputc(*p == '"' ? '\'' : *p, out);
        fprintf(out, "\"\n");
    }
    return failures;
}

static const char sweep_usage[] =
    "usage: sidewind sweep [DESIGN] --vary KEY=START:STOP:STEP [--vary ...] [--set KEY=VALUE]...\n"
    "                      [--terrain T] [--csv FILE] [--jobs N] [--n-phi N] [--n-psi N] [--tol T]\n"
    "                      [--yaw free|fixed]\n"
    "A table of steady states over one or two design keys (e.g. anchor.slope_deg=0:30:2.5,\n"
    "motor.speed_rps=0.5:3:0.25), computed in parallel.  Without --csv the table goes to stdout.\n"
    "--set KEY=VALUE (repeatable) sets a key of the base design as a design file would, after\n"
    "the file; a key also varied takes the --vary values.\n";

/* Options of sweep into a, v[*nv], *jobs: CLI_OK, CLI_HELP after the usage,
 * or an exit code after the message. */
static int parse_sweep(eval_args *a, sw_sweep_axis v[2], int *nv, long *jobs, int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (cli_is_help(o)) return fputs(sweep_usage, stdout), CLI_HELP;
        int c = common_option(a, argc, argv, &i);
        if (c > 0) return c;
        if (c == 0) continue;
        if (!strcmp(o, "--vary")) {
            if (!val) return cli_fail(CLI_INPUT, "--vary needs KEY=START:STOP:STEP");
            if (*nv == 2) return cli_fail(CLI_INPUT, "sweep: at most two --vary");
            if (parse_vary(val, &v[*nv])) return CLI_INPUT;
            (*nv)++;
            i++;
        } else if (!strcmp(o, "--csv")) {
            if (!val) return cli_fail(CLI_INPUT, "--csv needs a file name");
            a->csv = val;
            i++;
        } else if (!strcmp(o, "--jobs")) {
            if (cli_opt_jobs(val, jobs)) return CLI_INPUT;
            i++;
        } else if (o[0] == '-' && o[1]) {
            return cli_fail(CLI_INPUT, "sweep: unknown option '%s' (see sidewind sweep --help)", o);
        } else if (!a->design) {
            a->design = o;
        } else {
            return cli_fail(CLI_INPUT, "sweep: more than one design given ('%s')", o);
        }
    }
    if (*nv == 0) return cli_fail(CLI_INPUT, "sweep: give at least one --vary KEY=START:STOP:STEP");
    int vst = sw_model_options_validate(&a->opt);
    if (vst) return cli_fail_status(vst);
    if (*nv == 2 && !strcmp(v[0].key, v[1].key)) return cli_fail(CLI_INPUT, "sweep: the same key twice");
    return CLI_OK;
}

int cmd_sweep(int argc, char **argv)
{
    eval_args a = {0};
    a.opt = (sw_model_options)SW_MODEL_OPTIONS_INIT;
    sw_sweep_axis v[2];
    int nv = 0;
    long jobs = 0;
    int rc = parse_sweep(&a, v, &nv, &jobs, argc, argv);
    if (rc || cli_parse_only) return rc == CLI_HELP ? CLI_OK : rc;
    sw_design base;
    sw_terrain t;
    if ((rc = cli_load_design_sets(&base, a.design, &a.sets)) || (rc = cli_load_terrain(&t, a.terrain))) return rc;
    sw_sweep *sw = NULL;
    int st = sw_sweep_create(&sw, &base, &t, &a.opt, v, nv);
    if (st) return cli_fail_status(st);
    FILE *out = stdout;
    sw_atomic_file af;
    if (a.csv) {
        /* fail before the computing if the table cannot be written; the
         * temporary file itself is created only once the table is complete,
         * so that even SIGKILL leaves nothing behind */
        if (sw_atomic_check(a.csv)) {
            sw_sweep_free(sw);
            return cli_fail(CLI_RUNTIME, "%s", sw_errmsg());
        }
    }
    cli_catch_signals(CLI_SIG_RESTART);
    sw_sweep_options so = SW_SWEEP_OPTIONS_INIT;
    so.jobs = (int)jobs;
    so.progress = sweep_progress;
    so.stop = sweep_stop;
    sw_sweep_run(sw, &so);
    size_t total = sw_sweep_count(sw);
    if (cli_interrupted) {
        if (isatty(2)) fputc('\n', stderr); /* end the progress bar's line */
        fprintf(stderr, "sidewind: interrupted after %zu of %zu cases; nothing written%s%s\n", sw_sweep_done(sw), total,
                a.csv ? " to " : "", a.csv ? a.csv : "");
        sw_sweep_free(sw);
        return CLI_INTERRUPTED;
    }
    if (a.csv) {
        if (sw_atomic_open(&af, a.csv, "w")) {
            sw_sweep_free(sw);
            return cli_fail(CLI_RUNTIME, "%s", sw_errmsg());
        }
        out = af.f;
    }
    int failures = print_sweep_csv(out, sw);
    rc = CLI_OK;
    if (a.csv) {
        if (sw_atomic_commit(&af, 1)) { /* the table is complete: written even if a signal came now */
            rc = cli_fail(CLI_RUNTIME, "%s", sw_errmsg());
        } else {
            fprintf(stderr, "sidewind: wrote %zu cases to %s (%d without a steady state)\n", total, a.csv, failures);
        }
    }
    sw_sweep_free(sw);
    return rc;
}
