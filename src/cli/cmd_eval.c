/* sidewind eval / sweep: steady states of a design. */
#define _POSIX_C_SOURCE 200809L /* SIGHUP */
#include <math.h>
#include <omp.h>
#include <signal.h>
#include <unistd.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"

typedef struct eval_args {
    const char *design, *terrain, *csv;
    int has_slope, has_rps, json;
    double slope, rps;
    sw_model_options opt;
} eval_args;

/* Options shared by eval and sweep; returns -1 if argv[*i] is not one, or
 * an exit code > 0 on a bad value, or 0 when consumed. */
static int common_option(eval_args *a, int argc, char **argv, int *i)
{
    const char *o = argv[*i];
    const char *val = *i + 1 < argc ? argv[*i + 1] : NULL;
    long n;
    if (!strcmp(o, "--terrain")) {
        if (!val) return cli_fail(CLI_INPUT, "--terrain needs a preset name or a file");
        a->terrain = val;
    } else if (!strcmp(o, "--n-phi") || !strcmp(o, "--n-psi")) {
        if (cli_parse_int(val, 1, 100000000, &n)) return cli_fail(CLI_INPUT, "%s needs a positive integer", o);
        if (o[5] == 'h') a->opt.n_phi = (int)n;
        else a->opt.n_psi = (int)n;
    } else if (!strcmp(o, "--tol")) {
        if (cli_parse_double(val, &a->opt.tol) || !(a->opt.tol > 0)) return cli_fail(CLI_INPUT, "--tol needs a positive number");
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

/* The columns of eval --json and sweep --csv, in order. */
#define RESULT_COLUMNS(X)                                                              \
    X("speed_mm_s", r->speed * 1e3)                                                    \
    X("heading_deg", r->heading * 180.0 / 3.14159265358979323846)                                        \
    X("lateral_speed_mm_s", r->vy * 1e3)                                               \
    X("axial_speed_mm_s", r->vx * 1e3)                                                 \
    X("body_lengths_per_cycle", r->body_lengths_per_cycle)                             \
    X("ride_height_mm", r->ride_height * 1e3)                                          \
    X("sinkage_mm", r->sinkage * 1e3)                                                  \
    X("foot_depth_mm", r->foot_depth * 1e3)                                            \
    X("wave_bound_mm_s", r->wave_bound * 1e3)                                          \
    X("exceeds_wave_bound", (double)r->exceeds_wave_bound)                             \
    X("power_W", r->power)                                                             \
    X("torque_Nm", r->torque)                                                          \
    X("cost_of_transport", r->cost_of_transport)                                       \
    X("torque_margin_Nm", r->torque_margin)                                            \
    X("roll_moment_Nm", r->roll_moment)                                                \
    X("roll_moment_mgR", r->roll_moment / (d->mass * 9.80665 * 0.5 * d->shell_diameter)) \
    X("yaw_moment_Nm", r->yaw_moment)                                                  \
    X("yaw_moment_mgR", r->yaw_moment / (d->mass * 9.80665 * 0.5 * d->shell_diameter))   \
    X("stuck", (double)r->stuck)                                                       \
    X("stick_margin_mg", r->stick_margin / (d->mass * 9.80665))                        \
    X("converged", (double)r->converged)                                               \
    X("iterations", (double)r->iterations)                                             \
    X("evaluations", (double)r->evaluations)                                           \
    X("residual_N", r->residual)                                                       \
    X("slope_deg", d->slope * 180.0 / 3.14159265358979323846)                                            \
    X("motor_rps", d->motor_rps)                                                       \
    X("mass_g", d->mass * 1e3)

static const char *bool_keys[] = {"exceeds_wave_bound", "stuck", "converged"};

static int is_bool(const char *k)
{
    for (size_t i = 0; i < sizeof bool_keys / sizeof bool_keys[0]; i++)
        if (!strcmp(k, bool_keys[i])) return 1;
    return 0;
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
    fputs("  \"message\": \"", f);
    for (const unsigned char *p = (const unsigned char *)r->message; *p; p++) {
        if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
        else if (*p < 0x20) fprintf(f, "\\u%04x", *p);
        else fputc(*p, f);
    }
    fputs("\"\n}\n", f);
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
    "usage: sidewind eval [DESIGN] [--terrain NAME|FILE] [--slope DEG] [--rps X] [--json]\n"
    "                     [--n-phi N] [--n-psi N] [--tol T] [--mass auto] [--yaw free|fixed]\n"
    "Steady-state speed of a design (default: the embedded huang2023) on a terrain\n"
    "(default: glass-beads-1mm).  --slope and --rps override the design's hole and speed.\n"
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
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            fputs(eval_usage, stdout);
            return CLI_OK;
        }
        int c = common_option(&a, argc, argv, &i);
        if (c > 0) return c;
        if (c == 0) continue;
        if (!strcmp(o, "--json")) {
            a.json = 1;
        } else if (!strcmp(o, "--slope")) {
            if (cli_parse_double(val, &a.slope)) return cli_fail(CLI_INPUT, "--slope needs a number (deg)");
            a.has_slope = 1;
            i++;
        } else if (!strcmp(o, "--rps")) {
            if (cli_parse_double(val, &a.rps)) return cli_fail(CLI_INPUT, "--rps needs a number (rev/s)");
            a.has_rps = 1;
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
    int rc = cli_load_design(&d, a.design);
    if (rc) return rc;
    rc = cli_load_terrain(&t, a.terrain);
    if (rc) return rc;
    int st;
    if (a.has_slope && (st = sw_design_set(&d, "anchor.slope_deg", a.slope))) return cli_fail_status(st);
    if (a.has_rps && (st = sw_design_set(&d, "motor.speed_rps", a.rps))) return cli_fail_status(st);
    if ((st = sw_design_validate(&d))) return cli_fail_status(st);
    if ((st = sw_model_options_validate(&a.opt))) return cli_fail_status(st);
    double kg;
    if (mass_auto && (st = sw_parts_mass(&d, &kg))) return cli_fail_status(st);
    if (mass_auto) d.mass = kg;
    sw_steady_result r;
    st = sw_steady_solve(&r, &d, &t, &a.opt);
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

typedef struct vary {
    const char *key;
    double start, stop, step;
    size_t n;
} vary;

static int parse_vary(const char *s, vary *v)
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
    if (!ki || (ki->type != SW_KEY_NUMBER && ki->type != SW_KEY_INTEGER)) {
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
    v->stop = x[1];
    v->step = x[2];
    v->n = (size_t)cnt;
    return 0;
}

/* SIGINT, SIGTERM, SIGHUP during a sweep: the cases not started are
 * skipped, nothing is written (a table with holes would look complete),
 * exit 130.  A second signal ends the program at once. */
static volatile sig_atomic_t sweep_stop;
enum { SWEEP_INTERRUPTED = 130 }; /* cli.h: 128 + SIGINT */

static void sweep_on_signal(int sig)
{
    sweep_stop = 1;
    signal(sig, SIG_DFL);
}

static const char sweep_usage[] =
    "usage: sidewind sweep [DESIGN] --vary KEY=START:STOP:STEP [--vary ...] [--terrain T]\n"
    "                      [--csv FILE] [--jobs N] [--n-phi N] [--n-psi N] [--tol T] [--yaw free|fixed]\n"
    "A table of steady states over one or two design keys (e.g. anchor.slope_deg=0:30:2.5,\n"
    "motor.speed_rps=0.5:3:0.25), computed in parallel.  Without --csv the table goes to stdout.\n";

int cmd_sweep(int argc, char **argv)
{
    eval_args a = {0};
    a.opt = (sw_model_options)SW_MODEL_OPTIONS_INIT;
    vary v[2];
    int nv = 0;
    long jobs = 0;
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(o, "--help") || !strcmp(o, "-h")) {
            fputs(sweep_usage, stdout);
            return CLI_OK;
        }
        int c = common_option(&a, argc, argv, &i);
        if (c > 0) return c;
        if (c == 0) continue;
        if (!strcmp(o, "--vary")) {
            if (!val) return cli_fail(CLI_INPUT, "--vary needs KEY=START:STOP:STEP");
            if (nv == 2) return cli_fail(CLI_INPUT, "sweep: at most two --vary");
            if (parse_vary(val, &v[nv])) return CLI_INPUT;
            nv++;
            i++;
        } else if (!strcmp(o, "--csv")) {
            if (!val) return cli_fail(CLI_INPUT, "--csv needs a file name");
            a.csv = val;
            i++;
        } else if (!strcmp(o, "--jobs")) {
            if (cli_parse_int(val, 1, 4096, &jobs)) return cli_fail(CLI_INPUT, "--jobs needs a number 1..4096");
            i++;
        } else if (o[0] == '-' && o[1]) {
            return cli_fail(CLI_INPUT, "sweep: unknown option '%s' (see sidewind sweep --help)", o);
        } else if (!a.design) {
            a.design = o;
        } else {
            return cli_fail(CLI_INPUT, "sweep: more than one design given ('%s')", o);
        }
    }
    if (nv == 0) return cli_fail(CLI_INPUT, "sweep: give at least one --vary KEY=START:STOP:STEP");
    int vst = sw_model_options_validate(&a.opt);
    if (vst) return cli_fail_status(vst);
    if (nv == 2 && !strcmp(v[0].key, v[1].key)) return cli_fail(CLI_INPUT, "sweep: the same key twice");
    if (cli_parse_only) return CLI_OK;
    sw_design base;
    sw_terrain t;
    int rc = cli_load_design(&base, a.design);
    if (rc) return rc;
    rc = cli_load_terrain(&t, a.terrain);
    if (rc) return rc;
    size_t n1 = v[0].n, n2 = nv == 2 ? v[1].n : 1, total = n1 * n2;
    if (total > 1000000) return cli_fail(CLI_INPUT, "sweep: %zu cases is more than 1000000", total);
    /* check every case's design before spending time */
    sw_design *ds = malloc(total * sizeof *ds);
    sw_steady_result *rs = calloc(total, sizeof *rs);
    int *sts = calloc(total, sizeof *sts);
    char (*msgs)[200] = calloc(total, sizeof *msgs);
    if (!ds || !rs || !sts || !msgs) {
        free(ds); free(rs); free(sts); free(msgs);
        return cli_fail(CLI_RUNTIME, "sweep: out of memory");
    }
    for (size_t c = 0; c < total; c++) {
        ds[c] = base;
        size_t i1 = c / n2, i2 = c % n2;
        int st = sw_design_set(&ds[c], v[0].key, v[0].start + (double)i1 * v[0].step);
        if (!st && nv == 2) st = sw_design_set(&ds[c], v[1].key, v[1].start + (double)i2 * v[1].step);
        if (st) {
            rc = cli_fail_status(st);
            free(ds); free(rs); free(sts); free(msgs);
            return rc;
        }
    }
    FILE *out = stdout;
    char tmp[4096] = "";
    if (a.csv) {
        /* fail before the computing if the table cannot be written; the
         * temporary file itself is created only once the table is complete,
         * so that even SIGKILL leaves nothing behind */
        snprintf(tmp, sizeof tmp, "%s.tmp.%ld", a.csv, (long)getpid());
        out = fopen(tmp, "w");
        if (!out) {
            free(ds); free(rs); free(sts); free(msgs);
            return cli_fail(CLI_RUNTIME, "cannot write '%s'", a.csv);
        }
        fclose(out);
        remove(tmp);
    }
    if (jobs > 0) omp_set_num_threads((int)jobs);
    sweep_stop = 0;
    signal(SIGINT, sweep_on_signal);
    signal(SIGTERM, sweep_on_signal);
    signal(SIGHUP, sweep_on_signal);
    size_t done = 0;
#pragma omp parallel for schedule(dynamic, 1)
    for (size_t c = 0; c < total; c++) {
        if (sweep_stop) continue;
        sts[c] = sw_design_validate(&ds[c]);
        if (!sts[c]) sts[c] = sw_steady_solve(&rs[c], &ds[c], &t, &a.opt);
        if (sts[c]) snprintf(msgs[c], sizeof msgs[c], "%s", sw_errmsg());
#pragma omp atomic
        done++;
        if (omp_get_thread_num() == 0) cli_progress("sweep", done, total);
    }
    if (sweep_stop) {
        if (isatty(2)) fputc('\n', stderr); /* end the progress bar's line */
        fprintf(stderr, "sidewind: interrupted after %zu of %zu cases; nothing written%s%s\n", done, total,
                a.csv ? " to " : "", a.csv ? a.csv : "");
        free(ds); free(rs); free(sts); free(msgs);
        return SWEEP_INTERRUPTED;
    }
    cli_progress("sweep", total, total);
    if (a.csv && !(out = fopen(tmp, "w"))) {
        free(ds); free(rs); free(sts); free(msgs);
        return cli_fail(CLI_RUNTIME, "cannot write '%s'", a.csv);
    }
    /* header: varied keys, then the eval --json names */
    fprintf(out, "%s", v[0].key);
    if (nv == 2) fprintf(out, ",%s", v[1].key);
#define X(key, val) fprintf(out, ",%s", key);
    RESULT_COLUMNS(X)
#undef X
    fprintf(out, ",slope_in_hole_set,terrain,dh_mode,status,message\n");
    int failures = 0;
    for (size_t c = 0; c < total; c++) {
        const sw_steady_result *r = &rs[c];
        const sw_design *d = &ds[c];
        double x;
        sw_design_get(d, v[0].key, &x);
        fprintf(out, "%.10g", x);
        if (nv == 2) {
            sw_design_get(d, v[1].key, &x);
            fprintf(out, ",%.10g", x);
        }
#define X(key, val)                                                     \
    {                                                                   \
        double y_ = sts[c] && sts[c] != SW_ERR_NO_STEADY ? NAN : (val); \
        if (isnan(y_)) fprintf(out, ",");                               \
        else if (is_bool(key)) fprintf(out, ",%s", y_ != 0 ? "true" : "false"); \
        else if (isfinite(y_)) fprintf(out, ",%.10g", y_);              \
        else fprintf(out, ",%s", y_ > 0 ? "inf" : "-inf");              \
    }
        RESULT_COLUMNS(X)
#undef X
        sw_derived dvc;
        sw_design_derive(&dvc, d);
        fprintf(out, ",%s,%s,%s", dvc.slope_in_hole_set ? "true" : "false", t.name, sw_dh_mode_str(t.dh_mode));
        const char *status = sts[c] == 0 ? (r->stuck ? "stuck" : "ok") : sts[c] == SW_ERR_NO_STEADY ? "no_steady_state" : "invalid";
        failures += sts[c] != 0;
        fprintf(out, ",%s,\"", status);
        for (const char *p = msgs[c]; *p; p++) fputc(*p == '"' ? '\'' : *p, out);
        fprintf(out, "\"\n");
    }
    rc = CLI_OK;
    if (a.csv) {
        if (fclose(out) != 0 || rename(tmp, a.csv) != 0) {
            remove(tmp);
            rc = cli_fail(CLI_RUNTIME, "cannot write '%s'", a.csv);
        } else {
            fprintf(stderr, "sidewind: wrote %zu cases to %s (%d without a steady state)\n", total, a.csv, failures);
        }
    }
    free(ds); free(rs); free(sts); free(msgs);
    return rc;
}
