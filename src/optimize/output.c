/* The optimizer's outputs, sw_opt_write: best.yaml (the best design as a
 * design file), history.csv (every evaluation) and summary.json (what ran,
 * the best design and its steady states, the constraints, the runs), each
 * written to a temporary name and renamed.  A file of its own: it is the
 * layout of the output folder, which optimize/read.c reads back.  The best
 * design's results are the quantities table's (model/quantities.h). */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/internal.h"
#include "sidewind/quantities.h"
#include "optimize/internal.h"
#include "sidewind/text.h"
#include "sidewind/io.h"

static void csv_num(FILE *f, double v)
{
    if (isnan(v)) return;
    if (isinf(v)) fputs(v > 0 ? "inf" : "-inf", f);
    else fprintf(f, "%.10g", v);
}

static void csv_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (const char *q = s; *q; q++) fputc(*q == '"' ? '\'' : *q == '\n' ? ' ' : *q, f);
    fputc('"', f);
}

static int write_history(const sw_opt_result *r, const sw_problem *s, FILE *f)
{
    const char *oq = sw_objective_quantity(&s->objective);
    fputs("index,combination,stage", f);
    for (int i = 0; i < s->n_vars; i++) fprintf(f, ",%s", s->vars[i].key);
    fprintf(f, ",%s,merit,violation", oq);
    for (int j = 0; j < r->n_constraints; j++) {
        /* a column name of its own when the quantity is also the objective or a variable */
        const char *q = r->constraints[j].quantity;
        int clash = !strcmp(q, oq);
        for (int i = 0; i < s->n_vars; i++) clash |= !strcmp(q, s->vars[i].key);
        fprintf(f, ",%s%s", q, clash ? "_constraint" : "");
    }
    for (int k = 0; k < s->n_terrains; k++)
        fprintf(f, ",%s@%s,%s@%s", sw_quantity_name(SW_Q_SPEED), s->terrains[k].name, sw_quantity_name(SW_Q_STICK_MARGIN),
                s->terrains[k].name);
    fputs(",feasible,status,message\n", f);
    for (size_t n = 0; n < r->n_history; n++) {
        const sw_opt_record *h = &r->history[n];
        fprintf(f, "%ld,%d,%s", h->index, h->combination, sw_opt_stage_str(h->stage));
        for (int i = 0; i < s->n_vars; i++) {
            fputc(',', f);
            csv_num(f, h->x[i]);
        }
        fputc(',', f);
        csv_num(f, h->objective);
        fputc(',', f);
        csv_num(f, h->merit);
        fputc(',', f);
        csv_num(f, h->violation);
        for (int j = 0; j < r->n_constraints; j++) {
            fputc(',', f);
            csv_num(f, h->constraint[j]);
        }
        for (int k = 0; k < s->n_terrains; k++) {
            fputc(',', f);
            csv_num(f, h->speed[k]);
            fputc(',', f);
            csv_num(f, h->stick_margin[k]);
        }
        fprintf(f, ",%s,%s,", is_feasible(h->status) ? "true" : "false", sw_eval_status_str(h->status));
        csv_str(f, h->message);
        fputc('\n', f);
    }
    return SW_OK;
}

/* The best design's steady state on terrain k, as one JSON object. */
static void write_best_result(const sw_opt_result *r, const sw_problem *s, int k, FILE *f)
{
    static const sw_qid cols[] = {SW_Q_SPEED,       SW_Q_HEADING,       SW_Q_BODY_LENGTHS_PER_CYCLE,
                                  SW_Q_SINKAGE,     SW_Q_POWER,         SW_Q_COST_OF_TRANSPORT,
                                  SW_Q_TORQUE_MARGIN, SW_Q_ROLL_MOMENT, SW_Q_ROLL_MOMENT_MGR,
                                  SW_Q_YAW_MOMENT,  SW_Q_YAW_MOMENT_MGR, SW_Q_WAVE_BOUND,
                                  SW_Q_STUCK,       SW_Q_STICK_MARGIN};
    const sw_steady_result *b = &r->best_steady[k];
    fputs(k ? ",\n    {\"terrain\": " : "\n    {\"terrain\": ", f);
    sw_json_string(f, s->terrains[k].name);
    for (size_t i = 0; i < sizeof cols / sizeof cols[0]; i++) {
        const sw_quantity *q = sw_quantity_row(cols[i]);
        double v = sw_quantity_value(cols[i], &r->best_design, NULL, b);
        if (q->format == SW_QF_BOOL) {
            fprintf(f, ", \"%s\": %s", q->name, v != 0 ? "true" : "false");
        } else {
            fprintf(f, ", \"%s\": ", q->name);
            sw_json_number(f, v);
        }
    }
    fputs("}", f);
}

/* summary.json's "active" and "sensitivities" members (sensitivity.c) */
void sw__opt_sens_json(FILE *f, const sw_opt_result *r, const sw_problem *s);

static void write_summary(const sw_opt_result *r, const sw_problem *s, FILE *f, int wrote_design)
{
    fputs("{\n  \"study\": ", f);
    sw_json_string(f, s->name);
    fputs(",\n  \"objective\": ", f);
    sw_json_string(f, sw_objective_str(&s->objective));
    fputs(",\n  \"objective_quantity\": ", f);
    sw_json_string(f, sw_objective_quantity(&s->objective));
    fputs(",\n  \"algorithm\": ", f);
    sw_json_string(f, r->algorithm);
    fputs(",\n  \"constraint_handling\": ", f);
    sw_json_string(f, r->constraint_handling);
    fputs(",\n  \"discrete\": ", f);
    sw_json_string(f, r->discrete);
    fputs(",\n  \"terrains\": [", f);
    double wn[SW_OPT_MAX_TERRAINS];
    sw__normalize_weights(s->weights, s->n_terrains, wn);
    for (int k = 0; k < s->n_terrains; k++) {
        fputs(k ? ", {\"name\": " : "{\"name\": ", f);
        sw_json_string(f, s->terrains[k].name);
        fputs(", \"dh_mode\": ", f);
        sw_json_string(f, sw_dh_mode_str(s->terrains[k].dh_mode));
        fputs(", \"weight\": ", f);
        sw_json_number(f, wn[k]);
        fputs("}", f);
    }
    fprintf(f, "],\n  \"found\": %s,\n  \"feasible\": %s,\n  \"best_objective\": ", r->found ? "true" : "false",
            r->feasible ? "true" : "false");
    sw_json_number(f, r->found ? r->best.objective : NAN);
    fputs(",\n  \"best\": {", f);
    for (int i = 0; i < s->n_vars && r->found; i++) {
        fputs(i ? ", " : "", f);
        sw_json_string(f, s->vars[i].key);
        fputs(": ", f);
        sw_json_number(f, r->best.x[i]);
    }
    fputs("},\n  \"best_at_bound\": {", f);
    for (int i = 0; i < s->n_vars && r->found; i++) {
        fputs(i ? ", " : "", f);
        sw_json_string(f, s->vars[i].key);
        fputs(": ", f);
        sw_json_string(f, sw_opt_bound_str(sw_opt_variable_at_bound(&s->vars[i], r->best.x[i])));
    }
    fputs("},\n  \"best_status\": ", f);
    sw_json_string(f, r->found ? sw_eval_status_str(r->best.status) : "none");
    fputs(",\n  \"best_message\": ", f);
    sw_json_string(f, r->found ? r->best.message : "");
    fprintf(f, ",\n  \"best_evaluation\": %ld,\n  \"best_design\": ", r->found ? r->best.index : -1L);
    if (wrote_design) sw_json_string(f, "best.yaml");
    else fputs("null", f);
    /* which mass the evaluations used: the design's, or (mass_g: auto) each
     * candidate's own parts weighed (sw_problem_design) */
    fputs(",\n  \"mass\": {\"source\": ", f);
    sw_json_string(f, s->base.mass_auto ? "auto: the printed parts of each evaluated design, plus the motor"
                                        : "the design's mass_g");
    fputs(", \"best_mass_g\": ", f);
    sw_json_number(f, r->found ? r->best_design.mass * 1e3 : NAN);
    fputs("}", f);
    sw__opt_sens_json(f, r, s); /* "active" and "sensitivities" (sensitivity.c) */
    fputs(",\n  \"best_results\": [", f);
    for (int k = 0; k < s->n_terrains && r->found && r->best.status != SW_EVAL_NO_STEADY; k++)
        write_best_result(r, s, k, f);
    fputs("],\n  \"constraints\": [", f);
    for (int j = 0; j < r->n_constraints; j++) {
        const sw_opt_constraint *c = &r->constraints[j];
        double v = r->found ? r->best.constraint[j] : NAN;
        int applies = !isnan(v);
        int holds = !applies || ((!isfinite(c->lower) || v >= c->lower) && (!isfinite(c->upper) || v <= c->upper));
        fputs(j ? ",\n    {\"quantity\": " : "\n    {\"quantity\": ", f);
        sw_json_string(f, c->quantity);
        fputs(", \"min\": ", f);
        sw_json_number(f, c->lower);
        fputs(", \"max\": ", f);
        sw_json_number(f, c->upper);
        fputs(", \"value\": ", f);
        sw_json_number(f, v);
        fprintf(f, ", \"applies\": %s, \"holds\": %s, \"implicit\": %s}", applies ? "true" : "false",
                r->found && holds ? "true" : "false", c->implicit ? "true" : "false");
    }
    fprintf(f, "],\n  \"evaluations\": %ld,\n  \"failed\": %ld,\n  \"infeasible\": %ld,\n  \"stuck\": %ld,\n",
            r->evaluations, r->failed, r->infeasible, r->stuck);
    fprintf(f, "  \"combinations\": {\"total\": %d, \"run\": %d},\n  \"runs\": [", r->combinations_total,
            r->combinations_run);
    for (int k = 0; k < r->n_runs; k++) {
        const sw_opt_run *ru = &r->runs[k];
        fprintf(f, "%s{\"combination\": %d, \"start\": %d, \"evaluations\": %ld, \"best_objective\": ",
                k ? ",\n    " : "\n    ", ru->combination, ru->start, ru->evaluations);
        sw_json_number(f, ru->best_objective);
        fputs(", \"stop_reason\": ", f);
        sw_json_string(f, ru->stop_reason);
        fputs("}", f);
    }
    fputs("],\n  \"wall_time_s\": ", f);
    sw_json_number(f, r->wall_time);
    fputs(",\n  \"stop_reason\": ", f);
    sw_json_string(f, r->stop_reason);
    fprintf(f, ",\n  \"seed\": %lu,\n  \"max_evaluations\": %ld,\n  \"stuck_guidance\": %s,\n", s->seed,
            s->max_evaluations, s->stuck_guidance ? "true" : "false");
    fprintf(f, "  \"model\": {\"n_phi\": %d, \"n_psi\": %d, \"tol\": ", s->model.n_phi, s->model.n_psi);
    sw_json_number(f, s->model.tol);
    fputs("},\n  \"files\": {\"history\": \"history.csv\", \"summary\": \"summary.json\"}\n}\n", f);
}

int sw_opt_write(const sw_opt_result *r, const sw_problem *s, const char *dir)
{
    if (!r || !s || !dir) return sw__seterr(SW_ERR_INVALID, "sw_opt_write: NULL argument");
    int st = sw__mkdir_p(dir);
    if (st) return st;
    /* the three files are replaced together or not at all (a full disk
     * left a new best.yaml beside another run's history.csv and
     * summary.json): one set of outputs, summary.json handed in last */
    sw__out_set *set;
    if ((st = sw__out_set_new(&set))) return st;
    sw_atomic_file a;
    int wrote_design = 0;
    if (r->found && !(st = sw_atomic_open_in(&a, dir, "best.yaml"))) {
        FILE *f = a.f;
        fprintf(f, "# best design of study %s: %s, %s = %.10g (%s)\n", s->name, sw_objective_str(&s->objective),
                sw_objective_quantity(&s->objective), r->best.objective, sw_eval_status_str(r->best.status));
        fprintf(f, "# re-evaluate: sidewind eval best.yaml --terrain %s --json\n", s->terrains[0].name);
        if (r->best_design.mass_auto)
            fprintf(f, "# mass_g: auto weighed %.6g g for this design's parts and motor\n", r->best_design.mass * 1e3);
        int ok = sw_design_write_yaml(f, &r->best_design) == SW_OK;
        st = sw__out_set_finish(set, &a, ok); /* the reason: the writer's, or the stream's */
        wrote_design = !st;
    }
    if (!st && !(st = sw_atomic_open_in(&a, dir, "history.csv"))) {
        write_history(r, s, a.f);
        st = sw__out_set_finish(set, &a, 1);
    }
    if (!st && !(st = sw_atomic_open_in(&a, dir, "summary.json"))) {
        write_summary(r, s, a.f, wrote_design);
        st = sw__out_set_finish(set, &a, 1);
    }
    if (!st) st = sw__out_set_publish(set);
    sw__out_set_free(set); /* on a failure: the temporary files removed, the folder as it was */
    if (!st && !wrote_design) {
        /* no best design this time: another run's best.yaml would pass for
         * this one's */
        char old[4200];
        struct stat sb;
        snprintf(old, sizeof old, "%s/best.yaml", dir);
        if (lstat(old, &sb) == 0 && S_ISREG(sb.st_mode)) unlink(old); /* a link or a device the user made stays */
    }
    return st;
}
