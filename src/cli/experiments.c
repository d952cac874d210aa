/* The CLI's view of experiments files (sidewind/experiments.h), shared by
 * `validate --experiments` and `terrain fit`: loading with each row's
 * mass_g: auto resolved, and the rows against the model as a text table
 * and as JSON objects (one writer, so that both commands print the same
 * columns and keys). */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"

static double deg(double rad) { return rad / SW_Q_DEG; }
static const char *jbool(int b) { return b ? "true" : "false"; }

/* v with prec decimals, or "-" for NaN */
static const char *fixed(char *b, double v, int prec)
{
    if (isnan(v)) return "-";
    snprintf(b, 32, "%.*f", prec, v);
    return b;
}

int cli_load_experiments(sw_experiments *e, const char *path)
{
    int st = sw_experiments_load(e, path);
    for (size_t i = 0; !st && i < e->n; i++) { /* mass_g: auto, of each row's design with its overrides */
        sw_experiment *x = &e->row[i];
        if (!x->design.mass_auto) continue;
        char where[2200];
        snprintf(where, sizeof where, "%s:%d: design %s", e->path, x->line, x->design_path[0] ? x->design_path : "default");
        st = sw_parts_resolve_mass(&x->design, where);
    }
    if (st) {
        sw_experiments_free(e);
        return cli_fail_file(st, path, SW_FILE_EXPERIMENTS);
    }
    return CLI_OK;
}

/* "name" or "name [key=value, ...]" of a row's design */
static void row_design(char *out, size_t cap, const sw_experiment *w)
{
    size_t l = (size_t)snprintf(out, cap, "%s", w->design.name[0] ? w->design.name : "design");
    for (int o = 0; o < w->n_overrides && l < cap; o++) {
        double v = NAN;
        sw_design_get(&w->design, w->override_key[o], &v);
        l += (size_t)snprintf(out + l, cap - l, "%s%s=%g", o ? ", " : " [", w->override_key[o], v);
    }
    if (w->n_overrides && l + 1 < cap) snprintf(out + l, cap - l, "]");
}

static const char *row_state(const sw_experiment_eval *v)
{
    return v->stick_slip ? "stick-slip" : v->status ? "none" : v->model.stuck ? "stuck" : "moving";
}

static const char *row_verdict(const sw_experiment *w, const sw_experiment_eval *v)
{
    return v->verdict_ok ? "agree" : v->stick_slip ? "disagree: model starts (stick-slip)" : v->status ? "no model state" : w->stuck ? "disagree: model moves"
                                                                              : "disagree: model stuck";
}

void cli_experiments_text(FILE *f, const sw_experiments *e, const sw_experiment_eval *ev)
{
    int wd = (int)strlen("design");
    char d[256];
    for (size_t j = 0; j < e->n; j++) {
        row_design(d, sizeof d, &e->row[j]);
        if ((int)strlen(d) > wd) wd = (int)strlen(d);
    }
    int headings = 0; /* the heading columns only when a row has a measured heading */
    for (size_t j = 0; j < e->n; j++) headings |= isfinite(e->row[j].heading);
    fprintf(f, "  %5s  %-*s  %9s  %9s  %11s  %9s  %4s  %11s  %-6s  %9s  ", "line", wd, "design", "slope deg",
            "motor rps", "meas. mm/s", "sd mm/s", "n", "model mm/s", "state", "residual");
    if (headings) fprintf(f, "%12s  %12s  %9s  ", "meas. hd deg", "model hd deg", "hd resid.");
    fputs("stuck/moving\n", f);
    for (size_t j = 0; j < e->n; j++) {
        const sw_experiment *w = &e->row[j];
        const sw_experiment_eval *v = &ev[j];
        char s1[32], s2[32];
        row_design(d, sizeof d, w);
        fprintf(f, "  %5d  %-*s  %9.4g  %9.4g  %11.4f  %9.4f  %4d  %11s  %-6s  %9s  ", w->line, wd, d,
                deg(w->design.slope), w->design.motor_rps, w->speed * 1e3, w->speed_sd * 1e3, w->trials,
                fixed(s1, v->status ? NAN : v->model.speed * 1e3, 4), row_state(v), fixed(s2, v->residual, 3));
        if (headings) {
            char h1[32], h2[32], h3[32];
            fprintf(f, "%12s  %12s  %9s  ", fixed(h1, deg(w->heading), 2),
                    fixed(h2, v->status || v->model.stuck ? NAN : deg(v->model.heading), 2),
                    fixed(h3, v->heading_residual, 3));
        }
        fprintf(f, "%s\n", row_verdict(w, v));
    }
}

void cli_experiments_json_rows(FILE *f, const sw_experiments *e, const sw_experiment_eval *ev, const char *indent)
{
    for (size_t j = 0; j < e->n; j++) {
        const sw_experiment *w = &e->row[j];
        const sw_experiment_eval *v = &ev[j];
        fprintf(f, "%s\n%s{\"line\": %d, \"design\": ", j ? "," : "", indent, w->line);
        sw_json_string(f, w->design_path);
        fputs(", \"design_name\": ", f);
        sw_json_string(f, w->design.name);
        fputs(", \"slope_deg\": ", f);
        sw_json_number(f, deg(w->design.slope));
        fputs(", \"motor_rps\": ", f);
        sw_json_number(f, w->design.motor_rps);
        fputs(", \"measured_speed_mm_s\": ", f);
        sw_json_number(f, w->speed * 1e3);
        fputs(", \"sd_mm_s\": ", f);
        sw_json_number(f, w->speed_sd * 1e3);
        fprintf(f, ", \"trials\": %d, \"measured_stuck\": %s, \"speed_mm_s\": ", w->trials, jbool(w->stuck));
        sw_json_number(f, v->status ? NAN : v->model.speed * 1e3);
        fputs(", \"stuck\": ", f);
        fputs(v->status ? "null" : jbool(v->model.stuck), f);
        fprintf(f, ", \"stick_slip\": %s, \"status\": \"%s\", \"sigma_mm_s\": ", jbool(v->stick_slip),
                v->status ? sw_status_str(v->status) : "ok");
        sw_json_number(f, v->sigma * 1e3);
        fputs(", \"residual\": ", f);
        sw_json_number(f, v->residual);
        fputs(", \"heading_residual\": ", f);
        sw_json_number(f, v->heading_residual);
        fprintf(f, ", \"verdict_ok\": %s}", jbool(v->verdict_ok));
    }
}
