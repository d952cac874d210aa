/* Pareto fronts (issue 16): two or three objectives traded against each
 * other by the epsilon-constraint method around sw_optimize.  Each
 * objective is optimized alone first (the anchors, the front's ends);
 * then the first objective is optimized with the others held at levels
 * spaced evenly between their anchors' values (a constraint on the other
 * objective's expression, as a study file writes it); the solutions are
 * filtered to the non-dominated ones.  A file of its own because it is a
 * loop of whole optimizations over the single-objective machinery, with
 * its own outputs (front.csv, front.json, a design file per point) that
 * sw_opt_front_load reads back for the report.  docs/optimize.md, "Pareto
 * fronts", gives the reasons (why epsilon constraints rather than weighted
 * sums: a weighted sum finds only the convex hull of a front). */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libfyaml.h>

#include "base/internal.h"
#include "base/json_read.h"
#include "base/yaml.h"
#include "optimize/internal.h"
#include "sidewind/io.h"
#include "sidewind/text.h"

/* The objective k's expression without its sense, for a constraint:
 * "mean speed_mm_s", "worst speed_mm_s", "cost_of_transport@T + 0.01 mass_g". */
static int expr_text(char *out, size_t cap, const sw_objective *o, const sw_problem *s)
{
    size_t u = 0;
    out[0] = '\0';
    for (int i = 0; i < o->n_terms; i++) {
        const sw_obj_term *t = &o->terms[i];
        int n = snprintf(out + u, cap - u, "%s%.10g %s%s%s%s", i == 0 ? (t->weight < 0 ? "-" : "") : (t->weight < 0 ? " - " : " + "),
                         fabs(t->weight), t->over == SW_OVER_WORST ? "worst " : t->over == SW_OVER_MEAN ? "mean " : "",
                         t->quantity, t->over == SW_OVER_TERRAIN ? "@" : "",
                         t->over == SW_OVER_TERRAIN ? s->terrains[t->terrain].name : "");
        if (n < 0 || (size_t)n >= cap - u)
            return sw__seterr(SW_ERR_LIMIT, "objective '%s': too long to hold as a constraint of a front (%zu "
                                            "characters at most)", o->text, cap - 1);
        u += (size_t)n;
    }
    return SW_OK;
}

/* a dominates b (every objective at least as good, one better) */
static int dominates(const sw_opt_front *f, const double *a, const double *b)
{
    int better = 0;
    for (int j = 0; j < f->n_objectives; j++) {
        double sa = f->maximize[j] ? a[j] : -a[j], sb = f->maximize[j] ? b[j] : -b[j];
        if (sa < sb) return 0;
        if (sa > sb) better = 1;
    }
    return better;
}

/* Every objective of the study at x (each a full evaluation). */
static int objectives_at(double *fv, int *feasible, const sw_problem *s, const double *x)
{
    sw_problem *sj = sw__malloc(sizeof *sj);
    if (!sj) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    *sj = *s;
    sj->n_objectives = 0;
    int st = SW_OK;
    *feasible = 1;
    for (int j = 0; j < s->n_objectives && !st; j++) {
        sj->objective = s->objectives[j];
        sw_opt_record rec;
        st = sw_problem_evaluate(&rec, sj, x);
        fv[j] = rec.objective;
        if (!st && !is_feasible(rec.status)) *feasible = 0;
    }
    free(sj);
    return st;
}

/* One optimization of the front: objective `primary` with the others at
 * eps[] (NaN: free); the solution appended when it is feasible. */
static int front_solve(sw_opt_front *f, const sw_problem *s, int primary, const double *eps, const double *start,
                       int source, sw_opt_progress_fn progress, void *payload)
{
    sw_problem *sk = sw__malloc(sizeof *sk);
    if (!sk) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    *sk = *s;
    sk->n_objectives = 0;
    sk->no_sensitivities = 1; /* a point of the front, not an optimum to explain */
    sk->objective = s->objectives[primary];
    int st = SW_OK;
    for (int j = 0; j < s->n_objectives && !st; j++) {
        if (j == primary || isnan(eps[j])) continue;
        char ex[SW_OPT_KEY_MAX];
        if ((st = expr_text(ex, sizeof ex, &s->objectives[j], s))) break;
        int maxi = s->objectives[j].maximize;
        st = sw_problem_add_constraint(sk, ex, maxi ? eps[j] : -INFINITY, maxi ? INFINITY : eps[j]);
    }
    if (!st && start)
        for (int i = 0; i < sk->n_vars; i++)
            if (!sk->vars[i].discrete) sk->vars[i].start = start[i];
    sw_opt_result *r = NULL;
    if (!st) st = sw_optimize(&r, sk, progress, payload);
    if (!st) {
        f->runs++;
        f->evaluations += r->evaluations;
        if (!r->found || !r->feasible) {
            f->infeasible_runs++;
        } else if (f->n_points < f->cap) {
            sw_opt_front_point *p = &f->points[f->n_points];
            memset(p, 0, sizeof *p);
            for (int i = 0; i < s->n_vars; i++) p->x[i] = r->best.x[i];
            p->design = r->best_design;
            p->source = source;
            for (int j = 0; j < s->n_objectives; j++) p->eps[j] = eps[j];
            int feas;
            st = objectives_at(p->f, &feas, s, p->x);
            if (!st && feas) f->n_points++;
        }
        if (!strncmp(r->stop_reason, "stopped by the caller", 21)) f->stopped = 1;
    }
    sw_opt_result_free(r);
    free(sk);
    return st;
}

/* Keep the non-dominated points (the first of equal ones), sorted by the
 * first objective, better first. */
static void front_filter(sw_opt_front *f)
{
    int n = 0;
    for (int a = 0; a < f->n_points; a++) {
        int keep = 1;
        for (int b = 0; b < f->n_points && keep; b++) {
            if (b == a) continue;
            if (dominates(f, f->points[b].f, f->points[a].f)) keep = 0;
            int same = 1;
            for (int j = 0; j < f->n_objectives; j++) same &= f->points[b].f[j] == f->points[a].f[j];
            if (same && b < a) keep = 0;
        }
        if (keep) f->points[n++] = f->points[a];
        else f->dominated++;
    }
    f->n_points = n;
    for (int a = 1; a < n; a++) { /* insertion sort: n is small */
        sw_opt_front_point t = f->points[a];
        int b = a - 1;
        while (b >= 0 && (f->maximize[0] ? f->points[b].f[0] < t.f[0] : f->points[b].f[0] > t.f[0])) {
            f->points[b + 1] = f->points[b];
            b--;
        }
        f->points[b + 1] = t;
    }
}

int sw_opt_front_run(sw_opt_front **out, const sw_problem *s, sw_opt_progress_fn progress, void *payload)
{
    if (!out || !s) return sw__seterr(SW_ERR_INVALID, "sw_opt_front_run: NULL argument");
    *out = NULL;
    int st = sw_problem_validate(s);
    if (st) return st;
    int m = s->n_objectives;
    if (m < 2) return sw__seterr(SW_ERR_INVALID, "a Pareto front needs two or three objectives (objectives:)");
    sw_opt_front *f = sw__calloc(1, sizeof *f);
    if (!f) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    f->n_objectives = m;
    for (int j = 0; j < m; j++) {
        f->maximize[j] = s->objectives[j].maximize;
        snprintf(f->objective[j], sizeof f->objective[j], "%s", s->objectives[j].text);
        snprintf(f->quantity[j], sizeof f->quantity[j], "%s", s->objectives[j].quantity);
    }
    snprintf(f->name, sizeof f->name, "%s", s->name);
    f->n_vars = s->n_vars;
    for (int i = 0; i < s->n_vars; i++) snprintf(f->var[i], sizeof f->var[i], "%s", s->vars[i].key);
    /* levels per free objective: N - 2 between the anchors for two
     * objectives, a square grid of about N for three */
    int levels = m == 2 ? s->front_points : (int)ceil(sqrt((double)s->front_points));
    if (levels < 2) levels = 2;
    f->cap = m + (m == 2 ? levels : levels * levels) + 1;
    f->points = sw__calloc((size_t)f->cap, sizeof *f->points);
    if (!f->points) {
        free(f);
        return sw__seterr(SW_ERR_NOMEM, "out of memory");
    }
    double t0 = sw__opt_now(), eps[SW_OPT_MAX_OBJECTIVES];
    /* the anchors: each objective alone */
    double lo[SW_OPT_MAX_OBJECTIVES], hi[SW_OPT_MAX_OBJECTIVES];
    for (int j = 0; j < m; j++) lo[j] = INFINITY, hi[j] = -INFINITY;
    for (int a = 0; a < m && !st && !f->stopped; a++) {
        for (int j = 0; j < m; j++) eps[j] = NAN;
        int before = f->n_points;
        st = front_solve(f, s, a, eps, NULL, -1 - a, progress, payload);
        if (!st && f->n_points == before) {
            st = sw__seterr(SW_ERR_NO_STEADY, "objective '%s' alone has no feasible design: the front has no end there",
                            s->objectives[a].text);
            break;
        }
        if (st) break;
        for (int j = 0; j < m; j++) {
            double v = f->points[before].f[j];
            f->payoff[a][j] = v;
            if (!isfinite(v)) continue; /* a stuck end's cost of transport: no level to hold */
            if (v < lo[j]) lo[j] = v;
            if (v > hi[j]) hi[j] = v;
        }
    }
    /* the epsilon-constraint runs: objective 1 with the others held at
     * levels strictly between their anchors' values */
    int n1 = m == 2 ? levels - 2 : levels, n2 = m == 3 ? levels : 1;
    for (int a = 0; a < n1 && !st && !f->stopped; a++)
        for (int b = 0; b < n2 && !st && !f->stopped; b++) {
            eps[0] = NAN;
            if (m == 2) { /* from the first objective's own optimum towards the other's, ends left out */
                double from = f->payoff[0][1], to = f->payoff[1][1];
                eps[1] = from + (to - from) * (a + 1) / (levels - 1);
            } else { /* a grid over the range of the ends' values, ends included */
                eps[1] = lo[1] + (hi[1] - lo[1]) * a / (levels - 1);
                eps[2] = lo[2] + (hi[2] - lo[2]) * b / (levels - 1);
            }
            for (int j = 1; j < m; j++)
                if (!isfinite(eps[j])) eps[j] = NAN; /* no finite level (a stuck end): that objective free */
            const double *start = f->n_points ? f->points[f->n_points - 1].x : NULL;
            st = front_solve(f, s, 0, eps, start, a * n2 + b, progress, payload);
        }
    f->wall_time = sw__opt_now() - t0;
    if (st) {
        sw_opt_front_free(f);
        return st;
    }
    f->solutions = f->n_points;
    front_filter(f);
    *out = f;
    return SW_OK;
}

void sw_opt_front_free(sw_opt_front *f)
{
    if (!f) return;
    free(f->points);
    free(f);
}

/* ---- outputs ------------------------------------------------------------------ */

static void write_front_json(const sw_opt_front *f, FILE *o)
{
    fputs("{\n  \"study\": ", o);
    sw_json_string(o, f->name);
    fputs(",\n  \"objectives\": [", o);
    for (int j = 0; j < f->n_objectives; j++) {
        fputs(j ? ", {\"objective\": " : "{\"objective\": ", o);
        sw_json_string(o, f->objective[j]);
        fputs(", \"quantity\": ", o);
        sw_json_string(o, f->quantity[j]);
        fprintf(o, ", \"maximize\": %s}", f->maximize[j] ? "true" : "false");
    }
    fputs("],\n  \"variables\": [", o);
    for (int i = 0; i < f->n_vars; i++) {
        if (i) fputs(", ", o);
        sw_json_string(o, f->var[i]);
    }
    fputs("],\n  \"method\": \"epsilon-constraint\",\n  \"payoff\": [", o);
    for (int a = 0; a < f->n_objectives; a++) {
        fputs(a ? ", [" : "[", o);
        for (int j = 0; j < f->n_objectives; j++) {
            if (j) fputs(", ", o);
            sw_json_number(o, f->payoff[a][j]);
        }
        fputs("]", o);
    }
    fprintf(o, "],\n  \"runs\": %d,\n  \"infeasible_runs\": %d,\n  \"solutions\": %d,\n  \"dominated\": %d,\n"
               "  \"evaluations\": %ld,\n  \"wall_time_s\": ",
            f->runs, f->infeasible_runs, f->solutions, f->dominated, f->evaluations);
    sw_json_number(o, f->wall_time);
    fprintf(o, ",\n  \"stopped\": %s,\n  \"points\": [", f->stopped ? "true" : "false");
    for (int p = 0; p < f->n_points; p++) {
        const sw_opt_front_point *q = &f->points[p];
        fprintf(o, "%s{\"point\": %d, \"design\": \"points/point-%02d.yaml\", \"source\": ", p ? ",\n    " : "\n    ",
                p + 1, p + 1);
        if (q->source < 0) fprintf(o, "\"optimum of objective %d\"", -q->source);
        else fprintf(o, "\"epsilon run %d\"", q->source + 1);
        fputs(", \"objectives\": [", o);
        for (int j = 0; j < f->n_objectives; j++) {
            if (j) fputs(", ", o);
            sw_json_number(o, q->f[j]);
        }
        fputs("], \"x\": [", o);
        for (int i = 0; i < f->n_vars; i++) {
            if (i) fputs(", ", o);
            sw_json_number(o, q->x[i]);
        }
        fputs("]}", o);
    }
    fputs("]\n}\n", o);
}

int sw_opt_front_write(const sw_opt_front *f, const sw_problem *s, const char *dir)
{
    if (!f || !s || !dir) return sw__seterr(SW_ERR_INVALID, "sw_opt_front_write: NULL argument");
    char pdir[4096];
    snprintf(pdir, sizeof pdir, "%s/points", dir);
    int st = sw__mkdir_p(pdir);
    if (st) return st;
    sw_atomic_file a;
    for (int p = 0; p < f->n_points; p++) {
        char name[64];
        snprintf(name, sizeof name, "points/point-%02d.yaml", p + 1);
        if ((st = sw_atomic_open_in(&a, dir, name))) return st;
        sw_design d = f->points[p].design;
        char tag[24];
        snprintf(tag, sizeof tag, "-front-%02d", p + 1);
        snprintf(d.name, sizeof d.name, "%.*s%s", (int)(sizeof d.name - 1 - strlen(tag)), s->name, tag);
        fprintf(a.f, "# point %d of the Pareto front of study %s:", p + 1, s->name);
        for (int j = 0; j < f->n_objectives; j++)
            fprintf(a.f, "%s %s = %.10g", j ? "," : "", f->quantity[j], f->points[p].f[j]);
        fputc('\n', a.f);
        if (d.mass_auto) fprintf(a.f, "# mass_g: auto weighed %.6g g for this design's parts and motor\n", d.mass * 1e3);
        int ok = sw_design_write_yaml(a.f, &d) == SW_OK;
        if ((st = sw_atomic_commit(&a, ok))) return st; /* the reason: the commit's, or the writer's */
    }
    if ((st = sw_atomic_open_in(&a, dir, "front.csv"))) return st;
    fputs("point", a.f);
    for (int j = 0; j < f->n_objectives; j++) fprintf(a.f, ",%s", f->quantity[j]);
    for (int i = 0; i < f->n_vars; i++) fprintf(a.f, ",%s", f->var[i]);
    fputs(",design\n", a.f);
    for (int p = 0; p < f->n_points; p++) {
        fprintf(a.f, "%d", p + 1);
        for (int j = 0; j < f->n_objectives; j++) fprintf(a.f, ",%.10g", f->points[p].f[j]);
        for (int i = 0; i < f->n_vars; i++) fprintf(a.f, ",%.10g", f->points[p].x[i]);
        fprintf(a.f, ",points/point-%02d.yaml\n", p + 1);
    }
    if ((st = sw_atomic_commit(&a, 1))) return st;
    if ((st = sw_atomic_open_in(&a, dir, "front.json"))) return st;
    write_front_json(f, a.f);
    return sw_atomic_commit(&a, 1);
}

/* ---- reading it back (the report) ---------------------------------------------- */

int sw_opt_front_load(sw_opt_front **out, const char *dir)
{
    if (!out || !dir) return sw__seterr(SW_ERR_INVALID, "sw_opt_front_load: NULL argument");
    *out = NULL;
    char path[4096];
    snprintf(path, sizeof path, "%s/front.json", dir);
    char *text;
    size_t len;
    int st = sw__read_text_file(path, "front", &text, &len);
    if (st) return st;
    sw__json j;
    if ((st = sw__json_open(&j, path, text, len))) return st;
    sw_opt_front *f = sw__calloc(1, sizeof *f);
    if (!f) {
        sw__json_close(&j);
        return sw__seterr(SW_ERR_NOMEM, "out of memory");
    }
    struct fy_node *r = j.root, *objs = sw__json_get(r, "objectives"), *pts = sw__json_get(r, "points");
    sw__json_str(r, "study", f->name, sizeof f->name);
    int no = objs ? fy_node_sequence_item_count(objs) : 0, np = pts ? fy_node_sequence_item_count(pts) : 0;
    if (no < 2 || no > SW_OPT_MAX_OBJECTIVES || np < 0) {
        sw__json_close(&j);
        free(f);
        return sw__seterr(SW_ERR_PARSE, "%s: not a sidewind Pareto front (objectives)", path);
    }
    f->n_objectives = no;
    for (int k = 0; k < no; k++) {
        struct fy_node *o = fy_node_sequence_get_by_index(objs, k);
        sw__json_str(o, "objective", f->objective[k], sizeof f->objective[k]);
        sw__json_str(o, "quantity", f->quantity[k], sizeof f->quantity[k]);
        f->maximize[k] = sw__json_bool(o, "maximize") == 1;
    }
    struct fy_node *vars = sw__json_get(r, "variables");
    f->n_vars = vars ? fy_node_sequence_item_count(vars) : 0;
    if (f->n_vars > SW_OPT_MAX_VARS) f->n_vars = SW_OPT_MAX_VARS;
    for (int i = 0; i < f->n_vars; i++) sw__json_scalar(fy_node_sequence_get_by_index(vars, i), f->var[i], sizeof f->var[i]);
    f->points = sw__calloc((size_t)(np ? np : 1), sizeof *f->points);
    if (!f->points) {
        sw__json_close(&j);
        free(f);
        return sw__seterr(SW_ERR_NOMEM, "out of memory");
    }
    f->cap = np;
    for (int p = 0; p < np; p++) {
        struct fy_node *q = fy_node_sequence_get_by_index(pts, p), *fv = sw__json_get(q, "objectives"),
                       *xv = sw__json_get(q, "x");
        sw_opt_front_point *pt = &f->points[f->n_points];
        for (int k = 0; k < no; k++) pt->f[k] = fv ? sw__json_num_node(fy_node_sequence_get_by_index(fv, k)) : NAN;
        for (int i = 0; i < f->n_vars; i++) pt->x[i] = xv ? sw__json_num_node(fy_node_sequence_get_by_index(xv, i)) : NAN;
        f->n_points++;
    }
    f->runs = (int)sw__json_long(r, "runs", -1);
    f->evaluations = sw__json_long(r, "evaluations", -1);
    f->wall_time = sw__json_num(r, "wall_time_s");
    sw__json_close(&j);
    *out = f;
    return SW_OK;
}
