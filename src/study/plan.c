/* Study plans (issue 6): the case generators (grid, Latin hypercube,
 * explicit lists and CSV files, optimizer runs) and their expansion into
 * the list of cases.  The plan is a deterministic function of the study:
 * the same study gives the same cases in the same order on every machine
 * and for every number of threads or ranks, which is what lets shards and
 * resumed runs agree on what case 1234 is.  docs/study.md. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "base/rng.h"
#include "sidewind/io.h"
#include "study/db.h"
#include "study/internal.h"

/* ---- expansion ------------------------------------------------------------------ */

typedef struct plan_buf {
    sw_study_case *cases;
    long n, cap;
    int err; /* why plan_push last failed: SW_ERR_LIMIT or SW_ERR_NOMEM */
} plan_buf;

static sw_study_case *plan_push(plan_buf *b, int gen, sw_gen_kind kind, long row)
{
    if (b->n >= SW_STUDY_MAX_CASES) {
        b->err = sw__seterr(SW_ERR_LIMIT, "the plan has more than %ld cases", SW_STUDY_MAX_CASES);
        return NULL;
    }
    if (b->n == b->cap) {
        long nc = b->cap ? 2 * b->cap : 256;
        sw_study_case *p = sw__realloc(b->cases, (size_t)nc * sizeof *p);
        if (!p) {
            b->err = sw__seterr(SW_ERR_NOMEM, "out of memory for a plan of %ld cases", nc);
            return NULL;
        }
        b->cases = p;
        b->cap = nc;
    }
    sw_study_case *c = &b->cases[b->n];
    memset(c, 0, sizeof *c);
    c->id = b->n++;
    c->generator = gen;
    c->kind = kind;
    c->row = row;
    return c;
}

/* Full factorial, the last variable varying fastest (as one reads a table). */
static int expand_grid(plan_buf *b, const sw_problem *s, const sw_case_generator *g, int gi)
{
    int n = s->n_vars, count[SW_OPT_MAX_VARS], idx[SW_OPT_MAX_VARS] = {0};
    double total = 1;
    for (int i = 0; i < n; i++) {
        count[i] = s->vars[i].discrete ? s->vars[i].n_values : g->points[i];
        if (count[i] < 1) return sw__seterr(SW_ERR_INVALID, "grid: no points for %s", s->vars[i].key);
        total *= count[i];
    }
    if (total > (double)SW_STUDY_MAX_CASES)
        return sw__seterr(SW_ERR_LIMIT, "grid: %.0f cases, more than the limit of %ld", total, SW_STUDY_MAX_CASES);
    for (long row = 0; row < (long)total; row++) {
        sw_study_case *c = plan_push(b, gi, SW_GEN_GRID, row);
        if (!c) return b->err;
        for (int i = 0; i < n; i++) {
            const sw_opt_variable *v = &s->vars[i];
            if (v->discrete) c->x[i] = v->values[idx[i]];
            else if (idx[i] == count[i] - 1) c->x[i] = v->upper; /* exactly the bound, not lower + rounding */
            else c->x[i] = v->lower + (v->upper - v->lower) * ((double)idx[i] / (double)(count[i] - 1));
        }
        for (int i = n - 1; i >= 0; i--) {
            if (++idx[i] < count[i]) break;
            idx[i] = 0;
        }
    }
    return SW_OK;
}

/* Latin hypercube: each variable's range cut into n strata, one case per
 * stratum, strata paired by independent shuffles, a uniform point inside
 * each; discrete variables take the value whose share of [0, 1) holds it. */
static int expand_lhs(plan_buf *b, const sw_problem *s, const sw_case_generator *g, int gi)
{
    long n = g->n;
    double *u = sw__malloc((size_t)n * (size_t)(s->n_vars ? s->n_vars : 1) * sizeof *u);
    /* splitmix64 (base/rng.h), the sequence fixed by the seed on every platform */
    uint64_t state = (uint64_t)g->seed * 0x2545f4914f6cdd1dULL + 0x5357ULL;
    if (!u || sw__latin_hypercube(n, s->n_vars, &state, u)) {
        free(u);
        return sw__seterr(SW_ERR_NOMEM, "out of memory for a Latin hypercube of %ld", n);
    }
    int st = SW_OK;
    for (long k = 0; k < n && !st; k++) {
        sw_study_case *c = plan_push(b, gi, SW_GEN_LHS, k);
        if (!c) {
            st = b->err;
            break;
        }
        for (int i = 0; i < s->n_vars; i++) {
            const sw_opt_variable *v = &s->vars[i];
            double t = u[k * s->n_vars + i];
            if (v->discrete) {
                int j = (int)(t * v->n_values);
                c->x[i] = v->values[j < v->n_values ? j : v->n_values - 1];
            } else {
                c->x[i] = v->lower + (v->upper - v->lower) * t;
            }
        }
    }
    free(u);
    return st;
}

static int expand_rows(plan_buf *b, const sw_problem *s, const sw_case_generator *g, int gi)
{
    for (long r = 0; r < g->n_rows; r++) {
        sw_study_case *c = plan_push(b, gi, g->kind, r);
        if (!c) return b->err;
        for (int i = 0; i < s->n_vars; i++) {
            double x = g->rows[r * SW_OPT_MAX_VARS + i];
            /* a value left out is the base design's, as its file gives it
             * (15, not the 14.999999999999998 of converting radians back) */
            if (isnan(x)) {
                char num[48];
                x = sw_design_format_number(num, sizeof num, &s->base, s->vars[i].key) == SW_OK ? strtod(num, NULL)
                                                                                                : NAN;
            }
            c->x[i] = x;
        }
    }
    return SW_OK;
}

/* The optimizer's every evaluation, in its history's reproducible order. */
static int expand_optimize(plan_buf *b, const sw_problem *s, const sw_case_generator *g, int gi)
{
    if (s->max_time > 0)
        return sw__seterr(SW_ERR_INVALID, "cases: an optimize generator needs a budget that does not depend on "
                                          "time (stop.max_time_s must be 0: the plan must be reproducible)");
    sw_problem *o = sw__malloc(sizeof *o);
    if (!o) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    *o = *s;
    if (g->algorithm[0]) snprintf(o->algorithm, sizeof o->algorithm, "%s", g->algorithm);
    if (g->has_seed) o->seed = g->seed;
    if (g->max_evaluations > 0) o->max_evaluations = g->max_evaluations;
    o->no_sensitivities = 1; /* the plan takes the history only; the sensitivities would cost more than the search */
    sw_opt_result *r = NULL;
    int st = sw_problem_validate(o);
    if (!st) st = sw_optimize(&r, o, NULL, NULL);
    if (!st) {
        for (size_t k = 0; k < r->n_history; k++) {
            sw_study_case *c = plan_push(b, gi, SW_GEN_OPTIMIZE, (long)k);
            if (!c) {
                st = b->err;
                break;
            }
            memcpy(c->x, r->history[k].x, sizeof c->x);
        }
    }
    sw_opt_result_free(r);
    free(o);
    return st;
}

/* The hash covers what the results depend on: the base design, the
 * terrains and weights, the objective, the resolution, the variables and
 * every case's inputs (bits).  Comments, names of the study and the
 * generators' syntax do not matter; a different case does. */
static int yaml_text(char **buf, size_t *len, const sw_design *d, const sw_terrain *t)
{
    FILE *f = sw__open_memstream(buf, len);
    if (!f) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    int st = d ? sw_design_write_yaml(f, d) : sw_terrain_write_yaml(f, t);
    if (fclose(f) != 0 && !st) st = sw__seterr(SW_ERR_NOMEM, "out of memory");
    return st;
}

uint64_t sw__fnv1a(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ULL;
    }
    return h;
}

static uint64_t hash_text(uint64_t h, const char *s) { return sw__fnv1a(h, s, strlen(s) + 1); }

static uint64_t hash_double(uint64_t h, double v)
{
    char b[40];
    snprintf(b, sizeof b, "%a", v); /* the bits, in a byte-order free form */
    return hash_text(h, b);
}

static int plan_hash(uint64_t *out, const sw_problem *s, const plan_buf *b)
{
    uint64_t h = hash_text(SW_FNV_OFFSET, "sidewind study plan 1");
    char *text = NULL;
    size_t len = 0;
    int st = yaml_text(&text, &len, &s->base, NULL);
    if (st) {
        free(text);
        return st;
    }
    h = sw__fnv1a(h, text, len);
    free(text);
    for (int k = 0; k < s->n_terrains; k++) {
        text = NULL;
        if ((st = yaml_text(&text, &len, NULL, &s->terrains[k]))) {
            free(text);
            return st;
        }
        h = sw__fnv1a(h, text, len);
        free(text);
        h = hash_double(h, s->weights[k]);
    }
    h = hash_text(h, sw_objective_str(&s->objective));
    char m[128];
    snprintf(m, sizeof m, "%d %d %d %d %a", s->model.n_phi, s->model.n_psi, s->model.n_dir, s->model.max_iter,
             s->model.tol);
    h = hash_text(h, m);
    for (int i = 0; i < s->n_vars; i++) h = hash_text(h, s->vars[i].key);
    for (long c = 0; c < b->n; c++) {
        const sw_study_case *k = &b->cases[c];
        snprintf(m, sizeof m, "%d %s %ld", k->generator, sw_gen_kind_str(k->kind), k->row);
        h = hash_text(h, m);
        for (int i = 0; i < s->n_vars; i++) h = hash_double(h, k->x[i]);
    }
    *out = h;
    return SW_OK;
}

int sw_study_plan_make(sw_study_plan **out, const sw_problem *s, const sw_study_cases *c)
{
    if (!out || !s || !c) return sw__seterr(SW_ERR_INVALID, "sw_study_plan_make: NULL argument");
    *out = NULL;
    if (c->n < 1)
        return sw__seterr(SW_ERR_INVALID, "the study has no cases: give a 'cases:' section (grid, lhs, list, csv "
                                          "or optimize; docs/study.md)");
    if (s->n_vars < 1) return sw__seterr(SW_ERR_INVALID, "the study has no variables");
    /* the best case is ranked from the stored columns (db_read.c) */
    for (int i = 0; i < s->objective.n_terms; i++)
        if (sw__study_column_index(s->objective.terms[i].quantity) < 0)
            return sw__seterr(SW_ERR_INVALID, "objective '%s': a case study stores no column %s (it stores the "
                                              "quantities of its results table, docs/study.md)",
                              sw_objective_str(&s->objective), s->objective.terms[i].quantity);
    if (s->n_objectives > 0)
        return sw__seterr(SW_ERR_INVALID, "objectives: a case study ranks its cases by one objective (a Pareto "
                                          "front is an optimization's, docs/optimize.md)");
    plan_buf b = {NULL, 0, 0, 0};
    int st = SW_OK;
    for (int i = 0; i < c->n && !st; i++) {
        const sw_case_generator *g = &c->gen[i];
        switch (g->kind) {
        case SW_GEN_GRID: st = expand_grid(&b, s, g, i); break;
        case SW_GEN_LHS: st = expand_lhs(&b, s, g, i); break;
        case SW_GEN_LIST:
        case SW_GEN_CSV: st = expand_rows(&b, s, g, i); break;
        case SW_GEN_OPTIMIZE: st = expand_optimize(&b, s, g, i); break;
        default: st = sw__seterr(SW_ERR_INVALID, "cases: unknown generator %d", (int)g->kind);
        }
    }
    sw_study_plan *p = NULL;
    if (!st && !(p = sw__calloc(1, sizeof *p))) st = sw__seterr(SW_ERR_NOMEM, "out of memory");
    if (!st) st = plan_hash(&p->hash, s, &b);
    if (st) {
        free(b.cases);
        free(p);
        return st;
    }
    p->n_vars = s->n_vars;
    p->n_cases = b.n;
    p->cases = b.cases;
    *out = p;
    return SW_OK;
}

void sw_study_plan_free(sw_study_plan *p)
{
    if (!p) return;
    free(p->cases);
    free(p);
}
