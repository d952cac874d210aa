/* sidewind validate: the model against the paper's experiments (SPEC §8,
 * src/validate.c). */
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli/cli.h"
#include "sidewind/experiments.h"

static const char validate_usage[] =
    "usage: sidewind validate [DESIGN] [--set KEY=VALUE]... [--terrain NAME|FILE] [--json|--csv]\n"
    "                         [--sensitivity] [--experiments FILE] [--n-phi N] [--n-psi N]\n"
    "The paper's experiments on a design (default: the embedded huang2023) and terrain\n"
    "(default: glass-beads-1mm): speed against slope (0-30 deg, 1.5 rev/s) and against\n"
    "motor speed (0.5-3 rev/s, 15 deg), and the paper's four findings (SPEC §8) judged on\n"
    "them, at the given resolution and at twice it.  The design's slope and motor speed\n"
    "are replaced point by point.\n"
    "  --set KEY=VALUE  set a design key as a design file would (rod.coils=3), after the file;\n"
    "                   repeatable, the last setting of a key wins (not the experiments' designs)\n"
    "  --json           one JSON object (findings, curves, resolution check)\n"
    "  --csv            the curve points as CSV (with --sensitivity: the sensitivity table)\n"
    "  --sensitivity    also each assumed parameter -20 %% and +20 %%: which findings hold\n"
    "  --experiments FILE  also measured speeds (CSV or YAML, docs/experiments.md): every row\n"
    "                   (its own design, slope, motor speed) on the terrain at the base resolution,\n"
    "                   measured against model, residual (model - measured)/sigma, chi^2/dof and\n"
    "                   how many stuck/moving verdicts agree (in --json: \"experiments\"; not with --csv)\n"
    "  --n-phi N, --n-psi N   base resolution, as for eval (96, 16); checked at twice it\n"
    "Exit 0 when it ran, whatever the verdicts; 1 runtime failure; 2 bad input (a bad\n"
    "experiments file: its file:line:column).\n";

#define MG(d) ((d)->mass * 9.80665)

static double deg(double rad) { return rad * 180.0 / 3.14159265358979323846; }

static const char *verdict(int holds) { return holds ? "holds" : "fails"; }

static const char *state_of(const sw_validate_point *p)
{
    return p->status ? "no steady" : p->r.stuck ? "stuck" : "moving";
}

/* the status column of sweep (ok, stuck, no_steady_state) */
static const char *status_of(const sw_validate_point *p)
{
    return p->status ? "no_steady_state" : p->r.stuck ? "stuck" : "ok";
}

/* ---- progress ------------------------------------------------------------ */

static int on_progress(double f, const char *what, void *payload)
{
    (void)what;
    cli_progress((const char *)payload, (size_t)(f * 1000 + 0.5), 1000);
    return 0;
}

/* ---- text ---------------------------------------------------------------- */

/* v with prec decimals in b[32], or "-" when it does not exist (NaN) */
static const char *fixed(char *b, double v, int prec)
{
    if (isnan(v)) return "-";
    snprintf(b, 32, "%.*f", prec, v);
    return b;
}

static void print_curve(FILE *f, const char *title, const sw_validate_point *b, const sw_validate_point *fi,
                        int n, const sw_validate_result *r, const sw_design *d)
{
    fprintf(f, "%s, at %d x %d", title, r->base.model.n_phi, r->base.model.n_psi);
    if (r->resolution_checked) fprintf(f, " (right of |: at %d x %d)", r->fine.model.n_phi, r->fine.model.n_psi);
    fprintf(f, "\n  slope deg  motor rps  speed mm/s  state      margin m g  bound mm/s");
    if (r->resolution_checked) fputs("  |  speed mm/s  state", f);
    fputc('\n', f);
    char s1[32], s2[32], s3[32];
    for (int i = 0; i < n; i++) {
        const sw_validate_point *p = &b[i];
        fprintf(f, "  %9.1f  %9.2f  %10s  %-9s  %10s  %10.2f", deg(p->slope), p->motor_rps,
                fixed(s1, p->r.speed * 1e3, 3), state_of(p), fixed(s2, p->r.stick_margin / MG(d), 4),
                p->r.wave_bound * 1e3);
        if (r->resolution_checked) fprintf(f, "  |  %10s  %s", fixed(s3, fi[i].r.speed * 1e3, 3), state_of(&fi[i]));
        fputc('\n', f);
    }
}

static void print_findings(FILE *f, const sw_validate_result *r)
{
    const sw_validate_finding *all[SW_VALIDATE_FINDINGS + 1];
    for (int i = 0; i < SW_VALIDATE_FINDINGS; i++) all[i] = &r->findings[i];
    all[SW_VALIDATE_FINDINGS] = &r->wave_bound;
    int wp = (int)strlen("the paper"), wm = (int)strlen("the model");
    for (int i = 0; i <= SW_VALIDATE_FINDINGS; i++) {
        int a = (int)strlen(all[i]->paper), b = (int)strlen(all[i]->numbers);
        if (a > wp) wp = a;
        if (b > wm) wm = b;
    }
    fprintf(f, "finding | %-*s | %-*s | verdict\n", wp, "the paper", wm, "the model");
    for (int i = 0; i <= SW_VALIDATE_FINDINGS; i++) {
        const sw_validate_finding *x = all[i];
        char id[8];
        snprintf(id, sizeof id, "%d", x->id);
        fprintf(f, "%-7s | %-*s | %-*s | %s", x->id ? id : "bound", wp, x->paper, wm, x->numbers, verdict(x->holds));
        if (x->holds_fine >= 0 && x->holds_fine != x->holds_base)
            fprintf(f, " (%s at %d x %d: %s)", verdict(x->holds_fine), r->fine.model.n_phi, r->fine.model.n_psi,
                    x->numbers_fine[0] ? x->numbers_fine : x->numbers);
        fputc('\n', f);
    }
    if (r->resolution_checked)
        fprintf(f, "verdicts checked at twice the resolution (%d x %d against %d x %d, n_phi x n_psi): %s\n",
                r->fine.model.n_phi, r->fine.model.n_psi, r->base.model.n_phi, r->base.model.n_psi,
                r->verdicts_changed ? "some changed (a verdict holds only if it holds at both)" : "none changed");
    int failing = 0;
    for (int i = 0; i <= SW_VALIDATE_FINDINGS; i++) failing |= !all[i]->holds;
    if (failing)
        fputs("why a finding fails: docs/model.md, \"Against the paper\" (the force decomposition and each "
              "candidate mechanism, measured)\n", f);
}

static void print_verdicts(FILE *f, const int *holds)
{
    for (int k = 0; k < SW_VALIDATE_FINDINGS; k++)
        fprintf(f, k < SW_VALIDATE_FINDINGS - 1 ? " %-6s" : " %s", verdict(holds[k]));
}

static void print_sensitivity(FILE *f, const sw_validate_sens_result *s)
{
    fprintf(f, "\nsensitivity: each parameter -20 %% and +20 %%, one at a time, at %d x %d only (no resolution check)\n",
            s->model.n_phi, s->model.n_psi);
    fprintf(f, "  %-26s %6s %12s %12s   1      2      3      4\n", "parameter", "change", "base", "varied");
    fprintf(f, "  %-26s %6s %12s %12s  ", "(unchanged)", "", "", "");
    print_verdicts(f, s->base_holds);
    fputc('\n', f);
    for (int i = 0; i < s->n_rows; i++) {
        const sw_validate_sens_row *w = &s->rows[i];
        fprintf(f, "  %-26s %+5.0f%% %12.6g %12.6g  ", w->parameter, 100 * w->change, w->base, w->varied);
        if (w->status == SW_SENS_OK)
            print_verdicts(f, w->holds);
        else fprintf(f, " %s", w->status == SW_SENS_SKIPPED ? "skipped" : "invalid design");
        if (w->message[0]) fprintf(f, "  (%s)", w->message);
        fputc('\n', f);
    }
}

/* ---- JSON ---------------------------------------------------------------- */

static const char *jbool(int b) { return b ? "true" : "false"; }

static void json_points(FILE *f, const sw_validate_point *p, int n, const sw_design *d)
{
    fputc('[', f);
    for (int i = 0; i < n; i++) {
        const sw_steady_result *r = &p[i].r;
        fprintf(f, "%s\n      {\"slope_deg\": ", i ? "," : "");
        sw_json_number(f, deg(p[i].slope));
        fprintf(f, ", \"motor_rps\": ");
        sw_json_number(f, p[i].motor_rps);
        fprintf(f, ", \"speed_mm_s\": ");
        sw_json_number(f, r->speed * 1e3);
        fprintf(f, ", \"stuck\": %s, \"converged\": %s, \"stick_margin_mg\": ", jbool(r->stuck), jbool(r->converged));
        sw_json_number(f, r->stick_margin / MG(d));
        fprintf(f, ", \"wave_bound_mm_s\": ");
        sw_json_number(f, r->wave_bound * 1e3);
        fprintf(f, ", \"exceeds_wave_bound\": %s, \"status\": \"%s\", \"message\": ", jbool(r->exceeds_wave_bound),
                status_of(&p[i]));
        sw_json_string(f, r->message);
        fputc('}', f);
    }
    fputs("\n    ]", f);
}

static void json_curves(FILE *f, const sw_validate_curves *c, const sw_design *d)
{
    fprintf(f, "{\n    \"n_phi\": %d, \"n_psi\": %d,\n    \"slope\": ", c->model.n_phi, c->model.n_psi);
    json_points(f, c->slope, SW_VALIDATE_SLOPE_POINTS, d);
    fputs(",\n    \"motor\": ", f);
    json_points(f, c->motor, SW_VALIDATE_MOTOR_POINTS, d);
    fputs("\n  }", f);
}

static void json_finding(FILE *f, const sw_validate_finding *x)
{
    fprintf(f, "{\"id\": %d, \"paper\": ", x->id);
    sw_json_string(f, x->paper);
    fputs(", \"rule\": ", f);
    sw_json_string(f, x->rule);
    fprintf(f, ", \"holds\": %s, \"holds_base\": %s, \"holds_twice_resolution\": ", jbool(x->holds),
            jbool(x->holds_base));
    if (x->holds_fine < 0) fputs("null", f);
    else fputs(jbool(x->holds_fine), f);
    fputs(", \"numbers\": ", f);
    sw_json_string(f, x->numbers);
    fputs(", \"numbers_twice_resolution\": ", f);
    sw_json_string(f, x->holds_fine < 0 ? "" : x->numbers_fine[0] ? x->numbers_fine : x->numbers);
    fputc('}', f);
}

static void json_sensitivity(FILE *f, const sw_validate_sens_result *s)
{
    fprintf(f, "{\n    \"n_phi\": %d, \"n_psi\": %d, \"resolution_check\": false,\n    \"base\": [", s->model.n_phi,
            s->model.n_psi);
    for (int k = 0; k < SW_VALIDATE_FINDINGS; k++) fprintf(f, "%s%s", k ? ", " : "", jbool(s->base_holds[k]));
    fputs("],\n    \"rows\": [", f);
    static const char *const st[] = {"ok", "skipped", "invalid"};
    for (int i = 0; i < s->n_rows; i++) {
        const sw_validate_sens_row *w = &s->rows[i];
        fprintf(f, "%s\n      {\"parameter\": ", i ? "," : "");
        sw_json_string(f, w->parameter);
        fprintf(f, ", \"change\": %g, \"base\": ", w->change);
        sw_json_number(f, w->base);
        fputs(", \"varied\": ", f);
        sw_json_number(f, w->varied);
        fprintf(f, ", \"status\": \"%s\", \"holds\": ", st[w->status]);
        if (w->status != SW_SENS_OK) {
            fputs("null", f);
        } else {
            fputc('[', f);
            for (int k = 0; k < SW_VALIDATE_FINDINGS; k++) fprintf(f, "%s%s", k ? ", " : "", jbool(w->holds[k]));
            fputc(']', f);
        }
        fputs(", \"message\": ", f);
        sw_json_string(f, w->message);
        fputc('}', f);
    }
    fputs("\n    ]\n  }", f);
}

/* ---- measurements (--experiments) ----------------------------------------- */

typedef struct meas {
    sw_experiments e;
    sw_experiment_eval *ev;
    int st;               /* sw_experiments_evaluate's status (a row without a steady state: not fatal) */
    char msg[600];
    double chi2;
    size_t n_res;
    int ok, stuck_ok, stuck_total;
} meas;

static int meas_run(meas *m, const sw_terrain *t, const sw_model_options *o)
{
    m->ev = calloc(m->e.n ? m->e.n : 1, sizeof *m->ev);
    if (!m->ev) return cli_fail(CLI_RUNTIME, "validate: out of memory");
    m->st = sw_experiments_evaluate(&m->e, t, o, 0, m->ev);
    if (m->st == SW_ERR_NOMEM) return cli_fail_status(m->st);
    snprintf(m->msg, sizeof m->msg, "%s", m->st ? sw_errmsg() : "");
    m->chi2 = sw_experiments_chi2(&m->e, m->ev);
    m->n_res = sw_experiments_residual_count(&m->e);
    for (size_t j = 0; j < m->e.n; j++) {
        m->ok += m->ev[j].verdict_ok != 0;
        if (m->e.row[j].stuck) m->stuck_total++, m->stuck_ok += m->ev[j].verdict_ok != 0;
    }
    return CLI_OK;
}

static void print_meas(FILE *f, const meas *m, const sw_terrain *t, const sw_model_options *o)
{
    fprintf(f, "\nagainst measurements: %s (%zu rows, sha256 %.16s...) on %s at n_phi x n_psi = %d x %d\n",
            m->e.path, m->e.n, m->e.sha256, t->name, o->n_phi, o->n_psi);
    cli_experiments_text(f, &m->e, m->ev);
    fprintf(f, "chi^2/dof = %.4g (chi^2 = %.6g over %zu residuals; nothing fitted); %d of %zu rows agree on stuck or "
               "moving (%d of %d measured stuck)\n",
            m->n_res ? m->chi2 / (double)m->n_res : NAN, m->chi2, m->n_res, m->ok, m->e.n, m->stuck_ok, m->stuck_total);
    if (m->st) fprintf(f, "not every row solved: %s\n", m->msg);
}

static void json_meas(FILE *f, const meas *m)
{
    fputs(",\n  \"experiments\": {\n    \"file\": ", f);
    sw_json_string(f, m->e.path);
    fprintf(f, ", \"sha256\": \"%s\", \"rows\": %zu, \"residuals\": %zu, \"chi2\": ", m->e.sha256, m->e.n, m->n_res);
    sw_json_number(f, m->chi2);
    fputs(", \"chi2_per_dof\": ", f);
    sw_json_number(f, m->n_res ? m->chi2 / (double)m->n_res : NAN);
    fprintf(f, ",\n    \"verdicts_ok\": %d, \"verdicts_total\": %zu, \"stuck_ok\": %d, \"stuck_total\": %d, \"message\": ",
            m->ok, m->e.n, m->stuck_ok, m->stuck_total);
    sw_json_string(f, m->msg);
    fputs(",\n    \"row\": [", f);
    cli_experiments_json_rows(f, &m->e, m->ev, "      ");
    fputs("\n    ]\n  }", f);
}

static void print_json(FILE *f, const sw_validate_result *r, const sw_validate_sens_result *s, const sw_design *d,
                       const sw_terrain *t, const meas *m)
{
    fputs("{\n  \"design\": ", f);
    sw_json_string(f, d->name);
    fputs(",\n  \"terrain\": ", f);
    sw_json_string(f, t->name);
    fprintf(f, ",\n  \"dh_mode\": \"%s\",\n  \"findings\": [", sw_dh_mode_str(t->dh_mode));
    for (int i = 0; i < SW_VALIDATE_FINDINGS; i++) {
        fputs(i ? ",\n    " : "\n    ", f);
        json_finding(f, &r->findings[i]);
    }
    fputs("\n  ],\n  \"wave_bound\": ", f);
    json_finding(f, &r->wave_bound);
    fprintf(f, ",\n  \"resolution_check\": {\"checked\": %s, \"n_phi\": %d, \"n_psi\": %d, \"verdicts_changed\": %d},\n",
            jbool(r->resolution_checked), r->fine.model.n_phi, r->fine.model.n_psi, r->verdicts_changed);
    fputs("  \"curves\": ", f);
    json_curves(f, &r->base, d);
    fputs(",\n  \"curves_twice_resolution\": ", f);
    if (r->resolution_checked) json_curves(f, &r->fine, d);
    else fputs("null", f);
    if (s) {
        fputs(",\n  \"sensitivity\": ", f);
        json_sensitivity(f, s);
    }
    if (m) json_meas(f, m);
    fputs("\n}\n", f);
}

/* ---- CSV ----------------------------------------------------------------- */

static void csv_num(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, ",%.10g", v);
    else fputc(',', f);
}

static void print_csv_points(FILE *f, const sw_validate_result *r, const sw_design *d)
{
    fputs("experiment,slope_deg,motor_rps,speed_mm_s,stuck,converged,stick_margin_mg,wave_bound_mm_s,"
          "exceeds_wave_bound,status,n_phi,n_psi,speed_2x_mm_s,stuck_2x,converged_2x,status_2x,n_phi_2x,n_psi_2x,"
          "message\n",
          f);
    for (int i = 0; i < SW_VALIDATE_SLOPE_POINTS + SW_VALIDATE_MOTOR_POINTS; i++) {
        int m = i >= SW_VALIDATE_SLOPE_POINTS, j = m ? i - SW_VALIDATE_SLOPE_POINTS : i;
        const sw_validate_point *p = m ? &r->base.motor[j] : &r->base.slope[j];
        const sw_validate_point *q = m ? &r->fine.motor[j] : &r->fine.slope[j];
        fputs(m ? "motor" : "slope", f);
        csv_num(f, deg(p->slope));
        csv_num(f, p->motor_rps);
        csv_num(f, p->r.speed * 1e3);
        fprintf(f, ",%s,%s", jbool(p->r.stuck), jbool(p->r.converged));
        csv_num(f, p->r.stick_margin / MG(d));
        csv_num(f, p->r.wave_bound * 1e3);
        fprintf(f, ",%s,%s,%d,%d", jbool(p->r.exceeds_wave_bound), status_of(p), r->base.model.n_phi,
                r->base.model.n_psi);
        if (r->resolution_checked) {
            csv_num(f, q->r.speed * 1e3);
            fprintf(f, ",%s,%s,%s,%d,%d", jbool(q->r.stuck), jbool(q->r.converged), status_of(q),
                    r->fine.model.n_phi, r->fine.model.n_psi);
        } else {
            fputs(",,,,,,", f);
        }
        fputc(',', f);
        sw_csv_text(f, p->r.message);
        fputc('\n', f);
    }
}

static void print_csv_sensitivity(FILE *f, const sw_validate_sens_result *s)
{
    fputs("parameter,change_percent,base,varied,status,finding1,finding2,finding3,finding4,n_phi,n_psi,message\n", f);
    static const char *const st[] = {"ok", "skipped", "invalid"};
    fprintf(f, "(unchanged),0,,,ok");
    for (int k = 0; k < SW_VALIDATE_FINDINGS; k++) fprintf(f, ",%s", verdict(s->base_holds[k]));
    fprintf(f, ",%d,%d,\"\"\n", s->model.n_phi, s->model.n_psi);
    for (int i = 0; i < s->n_rows; i++) {
        const sw_validate_sens_row *w = &s->rows[i];
        fprintf(f, "%s,%g", w->parameter, 100 * w->change);
        csv_num(f, w->base);
        csv_num(f, w->varied);
        fprintf(f, ",%s", st[w->status]);
        for (int k = 0; k < SW_VALIDATE_FINDINGS; k++)
            fprintf(f, ",%s", w->status == SW_SENS_OK ? verdict(w->holds[k]) : "");
        fprintf(f, ",%d,%d,", s->model.n_phi, s->model.n_psi);
        sw_csv_text(f, w->message);
        fputc('\n', f);
    }
}

/* ---- the command --------------------------------------------------------- */

/* A sensitivity row's design weighed again when it says mass_g: auto: the
 * feet and the shell it varies are printed parts. */
static int weigh(sw_design *d, void *payload)
{
    (void)payload;
    return sw_parts_resolve_mass(d, NULL);
}

int cmd_validate(int argc, char **argv)
{
    const char *design = NULL, *terrain = NULL, *experiments = NULL;
    int json = 0, csv = 0, sens = 0;
    cli_sets sets = {.n = 0};
    sw_validate_options o = SW_VALIDATE_OPTIONS_INIT;
    o.prepare = weigh;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        int c;
        if (cli_is_help(a)) {
            fputs(validate_usage, stdout);
            return CLI_OK;
        } else if (!strcmp(a, "--json")) {
            json = 1;
        } else if (!strcmp(a, "--csv")) {
            csv = 1;
        } else if (!strcmp(a, "--sensitivity")) {
            sens = 1;
        } else if (!strcmp(a, "--terrain")) {
            if (!val) return cli_fail(CLI_INPUT, "--terrain needs a preset name or a file");
            terrain = val;
            i++;
        } else if (!strcmp(a, "--experiments")) {
            if (!val) return cli_fail(CLI_INPUT, "--experiments needs a file");
            experiments = val;
            i++;
        } else if ((c = cli_model_option(&o.model, CLI_MODEL_RES, a, val)) >= 0) {
            if (c) return c;
            i++;
        } else if ((c = cli_opt_set(&sets, argc, argv, &i)) >= 0) {
            if (c) return c;
        } else if (a[0] == '-' && a[1]) {
            return cli_fail(CLI_INPUT, "validate: unknown option '%s' (see sidewind validate --help)", a);
        } else if (!design) {
            design = a;
        } else {
            return cli_fail(CLI_INPUT, "validate: more than one design given ('%s')", a);
        }
    }
    if (json && csv) return cli_fail(CLI_INPUT, "validate: --json and --csv exclude each other");
    if (csv && experiments) return cli_fail(CLI_INPUT, "validate: --csv and --experiments exclude each other (use --json)");
    int st = sw_model_options_validate(&o.model);
    if (st) return cli_fail_status(st);
    if (cli_parse_only) return CLI_OK;
    sw_design d;
    sw_terrain t;
    int rc = cli_load_design_sets(&d, design, &sets);
    if (rc) return rc;
    if ((rc = cli_load_terrain(&t, terrain))) return rc;
    if ((st = sw_design_validate(&d))) return cli_fail_status(st);
    meas *m = experiments ? calloc(1, sizeof *m) : NULL;
    if (experiments && !m) return cli_fail(CLI_RUNTIME, "validate: out of memory");
    if (m && (st = sw_experiments_load(&m->e, experiments))) { /* before the long run: file:line:column */
        free(m);
        return cli_fail_file(st, experiments, SW_FILE_EXPERIMENTS);
    }
    sw_validate_result *r = malloc(sizeof *r);
    sw_validate_sens_result *s = sens ? malloc(sizeof *s) : NULL;
    if (!r || (sens && !s)) {
        free(r);
        free(s);
        if (m) sw_experiments_free(&m->e);
        free(m);
        return cli_fail(CLI_RUNTIME, "validate: out of memory");
    }
    o.progress = on_progress;
    o.payload = (void *)"validate";
    st = sw_validate(r, &d, &t, &o);
    if (!st && sens) {
        o.payload = (void *)"sensitivity";
        st = sw_validate_sensitivity(s, &d, &t, &o);
    }
    if (!st && m) rc = meas_run(m, &t, &o.model);
    if (rc) {
        /* meas_run said why */
    } else if (st) {
        if (isatty(2)) fputc('\n', stderr); /* end the progress bar's line */
        rc = cli_fail_status(st);
    } else if (json) {
        print_json(stdout, r, s, &d, &t, m);
    } else if (csv && sens) {
        print_csv_sensitivity(stdout, s);
    } else if (csv) {
        print_csv_points(stdout, r, &d);
    } else {
        printf("design %s on %s (dh_mode %s): the paper's experiments (SPEC §8) at n_phi x n_psi = %d x %d\n\n",
               d.name, t.name, sw_dh_mode_str(t.dh_mode), o.model.n_phi, o.model.n_psi);
        print_curve(stdout, "speed against slope at 1.5 rev/s (findings 1-3)", r->base.slope, r->fine.slope,
                    SW_VALIDATE_SLOPE_POINTS, r, &d);
        putchar('\n');
        print_curve(stdout, "speed against motor speed at 15 deg (finding 4)", r->base.motor, r->fine.motor,
                    SW_VALIDATE_MOTOR_POINTS, r, &d);
        putchar('\n');
        print_findings(stdout, r);
        if (sens) print_sensitivity(stdout, s);
        if (m) print_meas(stdout, m, &t, &o.model);
    }
    if (m) {
        free(m->ev);
        sw_experiments_free(&m->e);
        free(m);
    }
    free(r);
    free(s);
    return rc;
}
