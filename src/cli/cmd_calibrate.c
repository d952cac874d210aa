/* sidewind terrain calibrate: fit a terrain's dh_k with the MPM solver
 * (library: sidewind/mpm.h; docs/mpm.md). */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "cli/cli.h"
#include "sidewind/mpm.h"

static const char calibrate_usage[] =
    "usage: sidewind terrain calibrate TERRAIN [--diameter MM] [--depth MM] [--speeds V1,V2,...]\n"
    "                                  [--resolution coarse|default|fine|N] [--distance D]\n"
    "                                  [--youngs-modulus MPA|terrain] [--fit origin|intercept]\n"
    "                                  [--cfl X] [--dt S] [--threads N] [--snapshots DIR]\n"
    "                                  [--snapshot-every S] [--snapshot-format csv|png]\n"
    "                                  [--zeta] [--lambda] [-o OUT.yaml] [--json] [--quiet]\n"
    "Calibrate the terrain correction dh = k v^2/g (SPEC §3) of TERRAIN (a preset name such\n"
    "as glass-beads-1mm, or a terrain file) with a 2D granular MPM: settle a bed of the\n"
    "terrain's material (rho_c_kg_per_m3, friction_angle_deg, poisson_ratio), drag a\n"
    "cylinder through it at each speed, measure the free surface in front of and behind it\n"
    "once steady, fit k by least squares and write the terrain with dh_k and\n"
    "dh_k_residual_mm updated.\n"
    "  --diameter MM        cylinder diameter (default: the paper robot's shell, 40)\n"
    "  --depth MM           depth of the cylinder's axis below the surface (default: the\n"
    "                       radius, the top flush with the surface)\n"
    "  --speeds LIST        drag speeds, mm/s (default 50,100,150,200,260: the shells' wave\n"
    "                       speeds A omega at 0.5..3 rev/s)\n"
    "  --resolution R       cells per diameter: coarse 8, default 16, fine 32, or a number\n"
    "  --distance D         distance dragged, diameters (default 2.5)\n"
    "  --youngs-modulus E   the solver's Young's modulus, MPa (default 1: softened, see\n"
    "                       docs/mpm.md), or 'terrain' for the terrain's own\n"
    "  --fit F              intercept: dh = a + k v^2/g, k the slope (default; a is the\n"
    "                       quasi-static heap, see docs/mpm.md); origin: dh = k v^2/g\n"
    "  --cfl X              fraction of the stable time step (default 0.5, at most 1)\n"
    "  --dt S               time step, s (error if above the stability bound)\n"
    "  --threads N          OpenMP threads (default: all)\n"
    "  --snapshots DIR      write particle snapshots into DIR\n"
    "  --snapshot-every S   simulated seconds between snapshots (default 0.02)\n"
    "  --snapshot-format F  csv (default) or png\n"
    "  --zeta               also fit zeta_N_per_cm3 from a plate pushed down into the bed\n"
    "                       (a terrain given by zeta, not its own coefficients)\n"
    "  --lambda             also write lambda, fitted to the drag force's growth with v^2\n"
    "  -o OUT.yaml          write the calibrated terrain there (atomically); default: stdout\n"
    "  --json               print the measurements as JSON on stdout\n"
    "  --quiet              no progress bar\n"
    "Exit 2 for bad input, 1 when the simulation fails, 130 when interrupted (no partial\n"
    "file is left).\n";

typedef struct progress_state {
    int tty;
    double t0;
    int shown;
} progress_state;

static double wall_now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static void fmt_time(char *buf, size_t cap, double s)
{
    if (!isfinite(s) || s < 0) snprintf(buf, cap, "--:--");
    else if (s < 3600) snprintf(buf, cap, "%02d:%02d", (int)s / 60, (int)s % 60);
    else snprintf(buf, cap, "%dh%02d", (int)s / 3600, ((int)s % 3600) / 60);
}

static int on_progress(const sw_cal_progress *p, void *payload)
{
    progress_state *ps = payload;
    if (ps->tty) {
        double el = wall_now() - ps->t0;
        double eta = p->fraction > 0.01 ? el * (1 - p->fraction) / p->fraction : NAN;
        char e1[16], e2[16];
        fmt_time(e1, sizeof e1, el);
        fmt_time(e2, sizeof e2, eta);
        if (p->speed_index < 0)
            fprintf(stderr, "\rcalibrate: settling the bed   %5.1f %%  elapsed %s  ETA %s   ", 100 * p->fraction, e1, e2);
        else
            fprintf(stderr, "\rcalibrate: drag at %4.0f mm/s  %5.1f %%  elapsed %s  ETA %s  dh %6.2f mm ",
                    p->speed * 1e3, 100 * p->fraction, e1, e2, isfinite(p->dh) ? p->dh * 1e3 : 0.0);
        fflush(stderr);
        ps->shown = 1;
    }
    return cli_interrupted != 0;
}

static int parse_speeds(const char *s, sw_cal_options *o)
{
    char buf[512];
    if (!s || strlen(s) >= sizeof buf) return -1;
    snprintf(buf, sizeof buf, "%s", s);
    int n = 0;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save)) {
        double v;
        if (n >= SW_CAL_MAX_SPEEDS || cli_parse_double(tok, &v) || !(v > 0) || v > 5000) return -1;
        o->speeds[n++] = v * 1e-3;
    }
    if (n < 1) return -1;
    o->n_speeds = n;
    return 0;
}

static int parse_resolution(const char *s, int *out)
{
    long n;
    if (!strcmp(s, "coarse")) *out = 8;
    else if (!strcmp(s, "default")) *out = 16;
    else if (!strcmp(s, "fine")) *out = 32;
    else if (!cli_parse_int(s, 4, 64, &n)) *out = (int)n;
    else return -1;
    return 0;
}

static void print_json(FILE *f, const sw_terrain *t, const sw_calibration *c, const sw_cal_options *o)
{
    fprintf(f, "{\n  \"terrain\": \"%s\",\n  \"diameter_mm\": %.6g,\n  \"fit\": \"%s\",\n", t->name, o->diameter * 1e3,
            o->fit == SW_CAL_FIT_ORIGIN ? "origin" : "intercept");
    fprintf(f, "  \"dh_k\": %.6g,\n  \"dh_k_residual_mm\": %.6g,\n", c->k, c->residual * 1e3);
    fprintf(f, "  \"k_origin\": %.6g,\n  \"residual_origin_mm\": %.6g,\n", c->k_origin, c->residual_origin * 1e3);
    if (isfinite(c->k_slope))
        fprintf(f, "  \"k_slope\": %.6g,\n  \"intercept_mm\": %.6g,\n  \"residual_slope_mm\": %.6g,\n", c->k_slope,
                c->intercept * 1e3, c->residual_slope * 1e3);
    if (isfinite(c->lambda))
        fprintf(f, "  \"lambda\": %.6g,\n  \"drag0_N_per_m\": %.6g,\n  \"lambda_residual_N_per_m\": %.6g,\n", c->lambda,
                c->drag0, c->lambda_residual);
    fprintf(f, "  \"dx_mm\": %.6g,\n  \"dt_s\": %.6g,\n  \"youngs_modulus_MPa\": %.6g,\n  \"particles\": %zu,\n", c->dx * 1e3,
            c->dt, c->youngs_modulus * 1e-6, c->particles);
    fprintf(f, "  \"steps\": %ld,\n  \"wall_time_s\": %.4g,\n  \"runs\": [", c->steps, c->wall_time);
    for (int i = 0; i < c->n; i++)
        fprintf(f,
                "%s\n    {\"speed_mm_s\": %.6g, \"dh_mm\": %.5g, \"dh_sd_mm\": %.4g, \"front_mm\": %.5g, \"back_mm\": %.5g, "
                "\"drag_N_per_m\": %.5g, \"lift_N_per_m\": %.5g}",
                i ? "," : "", c->speed[i] * 1e3, c->dh[i] * 1e3, c->dh_sd[i] * 1e3, c->h_front[i] * 1e3,
                c->h_back[i] * 1e3, c->drag[i], c->lift[i]);
    fputs("\n  ]\n}\n", f);
}

static void print_summary(FILE *f, const sw_calibration *c, const sw_cal_options *o)
{
    fprintf(f, "# MPM calibration: cylinder %.4g mm, dx %.3g mm, dt %.3g s, E %.3g MPa, %zu particles, %ld steps, %.1f s\n",
            o->diameter * 1e3, c->dx * 1e3, c->dt, c->youngs_modulus * 1e-6, c->particles, c->steps, c->wall_time);
    fprintf(f, "# speed_mm_s  dh_mm  sd_mm  front_mm  back_mm  drag_N_per_m  v2/g_mm\n");
    for (int i = 0; i < c->n; i++)
        fprintf(f, "# %8.1f %7.3f %6.3f %8.3f %8.3f %10.4g %8.3f\n", c->speed[i] * 1e3, c->dh[i] * 1e3, c->dh_sd[i] * 1e3,
                c->h_front[i] * 1e3, c->h_back[i] * 1e3, c->drag[i], c->speed[i] * c->speed[i] / 9.80665 * 1e3);
    fprintf(f, "# fit dh = k v^2/g: k = %.4g, RMS residual %.3g mm\n", c->k_origin, c->residual_origin * 1e3);
    if (isfinite(c->k_slope))
        fprintf(f, "# fit dh = a + k v^2/g: k = %.4g, a = %.3g mm, RMS residual %.3g mm\n", c->k_slope, c->intercept * 1e3,
                c->residual_slope * 1e3);
    if (isfinite(c->lambda))
        fprintf(f, "# fit drag = F0 + lambda rho_c A v^2: lambda = %.3g, F0 = %.4g N/m, RMS residual %.3g N/m\n", c->lambda,
                c->drag0, c->lambda_residual);
}

static int write_terrain(const sw_terrain *t, const char *path)
{
    if (!path) {
        int st = sw_terrain_write_yaml(stdout, t);
        if (st) return cli_fail_status(st);
        return cli_stdout_check(CLI_OK);
    }
    /* temp file in the target's folder, then rename: no partial file */
    sw_atomic_file af;
    if (sw_atomic_open(&af, path, "w")) return cli_fail(CLI_RUNTIME, "%s", sw_errmsg());
    return cli_commit(&af, sw_terrain_write_yaml(af.f, t));
}

typedef struct cal_args {
    const char *terrain, *out, *snaps;
    int json, quiet, zeta, lam;
    sw_cal_options o;
} cal_args;

/* An option with a value (val: the next argument, NULL at the end): -1 if a
 * is not one of them, 0 when val was taken, else the exit code after the
 * message. */
static int value_option(cal_args *c, const char *a, const char *val)
{
    sw_cal_options *o = &c->o;
    double x;
    long n;
#define NEED()                                                   \
    do {                                                         \
        if (!val) return cli_missing_value("terrain calibrate", a); \
    } while (0)
    if (!strcmp(a, "--diameter")) {
        NEED();
        if (cli_parse_double(val, &x) || !(x >= 5 && x <= 500))
            return cli_fail(CLI_INPUT, "--diameter '%s' is not a number in [5, 500] mm", val);
        o->diameter = x * 1e-3;
    } else if (!strcmp(a, "--depth")) {
        NEED();
        if (cli_parse_double(val, &x) || !(x >= 0 && x <= 1000))
            return cli_fail(CLI_INPUT, "--depth '%s' is not a number in [0, 1000] mm", val);
        o->depth = x * 1e-3;
    } else if (!strcmp(a, "--speeds")) {
        NEED();
        if (parse_speeds(val, o))
            return cli_fail(CLI_INPUT, "--speeds '%s' is not a comma list of 1 to %d speeds in (0, 5000] mm/s", val,
                            SW_CAL_MAX_SPEEDS);
    } else if (!strcmp(a, "--resolution")) {
        NEED();
        if (parse_resolution(val, &o->cells_per_diameter))
            return cli_fail(CLI_INPUT, "--resolution '%s' is not coarse, default, fine or 4..64 cells per diameter", val);
    } else if (!strcmp(a, "--distance")) {
        NEED();
        if (cli_parse_double(val, &x) || !(x >= 0.5 && x <= 20))
            return cli_fail(CLI_INPUT, "--distance '%s' is not a number in [0.5, 20] diameters", val);
        o->drag_diameters = x;
    } else if (!strcmp(a, "--youngs-modulus")) {
        NEED();
        if (!strcmp(val, "terrain")) o->youngs_modulus = 0;
        else if (cli_parse_double(val, &x) || !(x > 0 && x <= 1e6))
            return cli_fail(CLI_INPUT, "--youngs-modulus '%s' is not 'terrain' or a number in (0, 1e6] MPa", val);
        else o->youngs_modulus = x * 1e6;
    } else if (!strcmp(a, "--fit")) {
        NEED();
        if (!strcmp(val, "origin")) o->fit = SW_CAL_FIT_ORIGIN;
        else if (!strcmp(val, "intercept")) o->fit = SW_CAL_FIT_INTERCEPT;
        else return cli_fail(CLI_INPUT, "--fit '%s' is not origin or intercept", val);
    } else if (!strcmp(a, "--cfl")) {
        NEED();
        if (cli_parse_double(val, &x) || !(x > 0 && x <= 1))
            return cli_fail(CLI_INPUT, "--cfl '%s' is not in (0, 1]: above 1 the explicit step is unstable", val);
        o->mpm.cfl = x;
    } else if (!strcmp(a, "--dt")) {
        NEED();
        if (cli_parse_double(val, &x) || !(x > 0)) return cli_fail(CLI_INPUT, "--dt '%s' is not a time step > 0 s", val);
        o->mpm.dt = x;
    } else if (!strcmp(a, "--threads")) {
        NEED();
        if (cli_parse_int(val, 1, 1024, &n)) return cli_fail(CLI_INPUT, "--threads '%s' is not in 1..1024", val);
        o->mpm.threads = (int)n;
    } else if (!strcmp(a, "--snapshots")) {
        NEED();
        c->snaps = val;
    } else if (!strcmp(a, "--snapshot-every")) {
        NEED();
        if (cli_parse_double(val, &x) || !(x > 0 && x <= 100))
            return cli_fail(CLI_INPUT, "--snapshot-every '%s' is not in (0, 100] s", val);
        o->snapshot_every = x;
    } else if (!strcmp(a, "--snapshot-format")) {
        NEED();
        if (!strcmp(val, "png")) o->snapshot_png = 1;
        else if (!strcmp(val, "csv")) o->snapshot_png = 0;
        else return cli_fail(CLI_INPUT, "--snapshot-format '%s' is not csv or png", val);
    } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
        NEED();
        c->out = val;
    } else {
        return -1;
    }
#undef NEED
    return 0;
}

/* The options into c: CLI_OK, CLI_HELP after the usage, or an exit code
 * after the message. */
static int parse_args(cal_args *c, int argc, char **argv)
{
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (cli_is_help(a)) return fputs(calibrate_usage, stdout), CLI_HELP;
        else if (!strcmp(a, "--json")) c->json = 1;
        else if (!strcmp(a, "--quiet")) c->quiet = 1;
        else if (!strcmp(a, "--zeta")) c->zeta = 1;
        else if (!strcmp(a, "--lambda")) c->lam = 1;
        else {
            int rc = value_option(c, a, val);
            if (rc == 0) i++;
            else if (rc > 0) return rc;
            else if (a[0] == '-' && a[1])
                return cli_fail(CLI_INPUT, "unknown option '%s' (see sidewind terrain calibrate --help)", a);
            else if (c->terrain) return cli_fail(CLI_INPUT, "one terrain expected, got '%s' and '%s'", c->terrain, a);
            else c->terrain = a;
        }
    }
    const sw_cal_options *o = &c->o;
    if (!c->terrain) return cli_fail(CLI_INPUT, "give a terrain preset name or file (see sidewind terrain calibrate --help)");
    if (o->fit == SW_CAL_FIT_INTERCEPT && o->n_speeds < 2) return cli_fail(CLI_INPUT, "--fit intercept needs 2 speeds or more");
    if (c->lam && o->n_speeds < 2) return cli_fail(CLI_INPUT, "--lambda needs 2 speeds or more");
    if (o->depth > 2 * o->diameter)
        return cli_fail(CLI_INPUT, "--depth %g mm is deeper than 2 diameters (%g mm)", o->depth * 1e3, 2 * o->diameter * 1e3);
    return CLI_OK;
}

/* The calibrated terrain's name (a preset gets "-mpm": it must not come back
 * under the preset's own name) and source: the calibration first, then as
 * much of the old source as fits. */
static void mark_calibrated(sw_terrain *t, const cal_args *a, const sw_calibration *c)
{
    sw_terrain pre;
    if (sw_terrain_preset(&pre, a->terrain) == SW_OK && strlen(t->name) + 4 < sizeof t->name) strcat(t->name, "-mpm");
    char src[2 * sizeof t->source];
    snprintf(src, sizeof src, "dh_k%s%s: sidewind MPM calibration (%s fit, %d speeds, D %.4g mm); %s",
             a->zeta ? ", zeta" : "", a->lam ? ", lambda" : "", a->o.fit == SW_CAL_FIT_ORIGIN ? "origin" : "intercept",
             c->n, a->o.diameter * 1e3, t->source);
    size_t len = strlen(src);
    if (len >= sizeof t->source) len = sizeof t->source - 1;
    memcpy(t->source, src, len);
    t->source[len] = '\0';
}

static int interrupted(void)
{
    fprintf(stderr, "sidewind: interrupted; nothing written\n");
    return CLI_INTERRUPTED;
}

int cmd_terrain_calibrate(int argc, char **argv)
{
    cal_args a = {.o = SW_CAL_OPTIONS_INIT};
    sw_design d;
    sw_design_default(&d);
    a.o.diameter = d.shell_diameter;
    int rc = parse_args(&a, argc, argv);
    if (rc || cli_parse_only) return rc == CLI_HELP ? CLI_OK : rc;
    sw_cal_options *o = &a.o;
    sw_terrain t;
    if ((rc = cli_load_terrain(&t, a.terrain)) != CLI_OK) return rc;
    if (a.zeta && t.has_coefficients)
        return cli_fail(CLI_INPUT, "--zeta: terrain '%s' has its own coefficient set, not a zeta scale", t.name);
    o->snapshot_dir = a.snaps;
    progress_state ps = {!a.quiet && isatty(2), wall_now(), 0};
    o->progress = on_progress;
    o->payload = &ps;
    cli_catch_signals(CLI_SIG_RESTART); /* a second one ends it at once */
    sw_calibration c;
    int st = sw_terrain_calibrate(&c, &t, o);
    if (ps.shown) fputc('\n', stderr);
    if (cli_interrupted) return interrupted();
    if (st) return cli_fail_status(st);
    sw_zeta_calibration z = {0};
    if (a.zeta) {
        st = sw_terrain_calibrate_zeta(&z, &t, o);
        if (ps.shown) fputc('\n', stderr);
        if (cli_interrupted) return interrupted();
        if (st) return cli_fail_status(st);
        if (!(z.zeta > 0)) return cli_fail(CLI_RUNTIME, "--zeta: the fit gave zeta = %.3g N/cm^3, not positive", z.zeta * 1e-6);
    }
    if (!(c.k >= 0))
        return cli_fail(CLI_RUNTIME,
                        "the fit gave k = %.3g < 0 (the surface behind the cylinder stands higher than in front); "
                        "see --json for the measurements", c.k);
    t.dh_k = c.k;
    t.dh_residual = c.residual;
    if (a.lam) {
        if (!(c.lambda >= 0 && c.lambda <= 100))
            return cli_fail(CLI_RUNTIME, "--lambda: the fit gave lambda = %.3g, outside [0, 100]", c.lambda);
        t.lambda = c.lambda;
    }
    mark_calibrated(&t, &a, &c);
    FILE *info = a.out ? stdout : stderr;
    if (a.zeta) {
        fprintf(a.json ? stderr : info, "# zeta from a %.4g mm plate pushed to %.4g mm: %.4g N/cm^3 (was %.4g), RMS residual %.3g Pa, %.1f s\n",
                o->diameter * 1e3, z.depth_max * 1e3, z.zeta * 1e-6, t.zeta * 1e-6, z.residual, z.wall_time);
        sw_terrain_set_zeta(&t, z.zeta);
    }
    if (a.json) print_json(stdout, &t, &c, o);
    else print_summary(info, &c, o);
    if (a.json && !a.out) return CLI_OK;
    return write_terrain(&t, a.out);
}
