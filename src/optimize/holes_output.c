/* The hole-set outputs (sw_holes_write, issue 16): holes.yaml (the design
 * to print, a design file written by the library's design writer so that
 * it loads back and exports), holes.json (the answer: each terrain's hole,
 * motor speed and speed, the objective, what a (k+1)-th hole adds, the
 * check on the design as printed) and grid.csv (the V_t table), each
 * written atomically.  A file of its own: the layout of the output folder. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "base/internal.h"
#include "sidewind/file.h"
#include "sidewind/holes.h"
#include "sidewind/io.h"
#include "sidewind/text.h"

static void write_set(FILE *f, const sw_holes_set *s, const sw_holes_problem *p, const char *indent)
{
    fprintf(f, "{\n%s  \"k\": %d,\n%s  \"holes_deg\": [", indent, s->k, indent);
    for (int i = 0; i < s->k; i++) {
        fputs(i ? ", " : "", f);
        sw_json_number(f, s->holes_deg[i]);
    }
    fprintf(f, "],\n%s  \"objective_mm_s\": ", indent);
    sw_json_number(f, s->objective);
    fprintf(f, ",\n%s  \"objective_grid_mm_s\": ", indent);
    sw_json_number(f, s->objective_grid);
    fprintf(f, ",\n%s  \"terrains\": [", indent);
    for (int t = 0; t < p->n_terrains; t++) {
        const sw_holes_pick *k = &s->pick[t];
        fprintf(f, "%s\n%s    {\"terrain\": ", t ? "," : "", indent);
        sw_json_string(f, p->terrains[t].name);
        fprintf(f, ", \"hole\": %d, \"slope_deg\": ", k->hole);
        sw_json_number(f, k->slope_deg);
        fputs(", \"motor_rps\": ", f);
        sw_json_number(f, k->motor_rps);
        fputs(", \"speed_mm_s\": ", f);
        sw_json_number(f, k->speed_mm_s);
        fprintf(f, ", \"stuck\": %s}", k->stuck ? "true" : "false");
    }
    fprintf(f, "\n%s  ]\n%s}", indent, indent);
}

static int write_json(FILE *f, const sw_holes_result *r, const sw_holes_problem *p)
{
    fputs("{\n  \"problem\": {\"name\": ", f);
    sw_json_string(f, p->name);
    fprintf(f, ", \"k\": %d, \"objective\": \"%s\", \"step_deg\": ", p->k, sw_holes_objective_str(p->objective));
    sw_json_number(f, p->step_deg);
    fputs(", \"slope_range_deg\": [", f);
    sw_json_number(f, r->grid_deg[0]);
    fputs(", ", f);
    sw_json_number(f, r->grid_deg[r->n_grid - 1]);
    fputs("], \"terrains\": [", f);
    for (int t = 0; t < p->n_terrains; t++) {
        fputs(t ? ", " : "", f);
        fputs("{\"terrain\": ", f);
        sw_json_string(f, p->terrains[t].name);
        fputs(", \"weight\": ", f);
        sw_json_number(f, p->weights[t]);
        fputs(", \"motor_rps\": ", f);
        if (isnan(p->rps_min[t])) {
            sw_json_number(f, p->base.motor_rps);
        } else {
            fputs("{\"min\": ", f);
            sw_json_number(f, p->rps_min[t]);
            fputs(", \"max\": ", f);
            sw_json_number(f, p->rps_max[t]);
            fputs("}", f);
        }
        fputs("}", f);
    }
    fputs("]},\n  \"best\": ", f);
    write_set(f, &r->best, p, "  ");
    fputs(",\n  \"next\": ", f);
    write_set(f, &r->next, p, "  ");
    fputs(",\n  \"gain_mm_s\": ", f);
    sw_json_number(f, r->gain_mm_s);
    fputs(",\n  \"built\": {\"objective_mm_s\": ", f);
    sw_json_number(f, r->objective_built);
    fputs(", \"speed_mm_s\": [", f);
    for (int t = 0; t < p->n_terrains; t++) {
        fputs(t ? ", " : "", f);
        sw_json_number(f, r->speed_built_mm_s[t]);
    }
    fputs("], \"mass_grid_g\": ", f);
    sw_json_number(f, r->mass_grid_g);
    fputs(", \"mass_built_g\": ", f);
    sw_json_number(f, r->mass_built_g);
    fprintf(f, ", \"mass_auto\": %s, \"buildable\": %s, \"margin_failed\": ", p->base.mass_auto ? "true" : "false",
            r->buildable ? "true" : "false");
    sw_json_string(f, r->margin_failed);
    fprintf(f, ", \"design\": \"holes.yaml\"},\n  \"grid\": {\"points\": %d, \"undominated\": %d, \"gap_deg\": %.10g, "
               "\"max_rows\": %d, \"file\": \"grid.csv\"},\n",
            r->n_grid, r->n_candidates, r->gap_deg, r->max_rows);
    fprintf(f, "  \"subsets\": %ld,\n  \"sets_skipped\": %ld,\n  \"evaluations\": %ld,\n  \"untrusted\": %ld,\n", r->subsets,
            r->sets_skipped, r->evaluations, r->untrusted);
    fputs("  \"time_s\": {\"grid\": ", f);
    sw_json_number(f, r->time_grid);
    fputs(", \"enumerate\": ", f);
    sw_json_number(f, r->time_enumerate);
    fputs(", \"refine\": ", f);
    sw_json_number(f, r->time_refine);
    fputs(", \"wall\": ", f);
    sw_json_number(f, r->wall_time);
    fputs("}\n}\n", f);
    return SW_OK;
}

static void write_grid(FILE *f, const sw_holes_result *r, const sw_holes_problem *p)
{
    fputs("slope_deg", f);
    for (int t = 0; t < p->n_terrains; t++) fprintf(f, ",speed_mm_s:%s,motor_rps:%s", p->terrains[t].name, p->terrains[t].name);
    fputc('\n', f);
    for (int i = 0; i < r->n_grid; i++) {
        fprintf(f, "%.10g", r->grid_deg[i]);
        for (int t = 0; t < p->n_terrains; t++)
            fprintf(f, ",%.10g,%.10g", r->V[t * r->n_grid + i], r->V_rps[t * r->n_grid + i]);
        fputc('\n', f);
    }
}

int sw_holes_write(const sw_holes_result *r, const sw_holes_problem *p, const char *dir)
{
    if (!r || !p || !dir) return sw__seterr(SW_ERR_INVALID, "sw_holes_write: NULL argument");
    int st = sw__mkdir_p(dir);
    if (st) return st;
    sw_atomic_file a;
    if ((st = sw_atomic_open_in(&a, dir, "holes.yaml"))) return st;
    sw_design d = r->design;
    snprintf(d.name, sizeof d.name, "%s", p->name);
    st = sw_design_write_yaml(a.f, &d);
    if ((st = sw_atomic_commit(&a, st == SW_OK)) != SW_OK) return st ? st : sw__seterr(SW_ERR_WRITE, "%s: not written", a.path);
    if ((st = sw_atomic_open_in(&a, dir, "holes.json"))) return st;
    write_json(a.f, r, p);
    if ((st = sw_atomic_commit(&a, 1))) return st;
    if ((st = sw_atomic_open_in(&a, dir, "grid.csv"))) return st;
    write_grid(a.f, r, p);
    return sw_atomic_commit(&a, 1);
}
