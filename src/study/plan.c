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
#include "study/internal.h"

const char *sw_gen_kind_str(sw_gen_kind k)
{
    switch (k) {
    case SW_GEN_GRID: return "grid";
    case SW_GEN_LHS: return "lhs";
    case SW_GEN_LIST: return "list";
    case SW_GEN_CSV: return "csv";
    case SW_GEN_OPTIMIZE: return "optimize";
    }
    return "unknown";
}

void sw_study_cases_init(sw_study_cases *c)
{
    if (c) memset(c, 0, sizeof *c);
}

void sw_study_cases_clear(sw_study_cases *c)
{
    if (!c) return;
    for (int i = 0; i < c->n && i < SW_STUDY_MAX_GENERATORS; i++) free(c->gen[i].rows);
    memset(c, 0, sizeof *c);
}

static sw_case_generator *next_gen(sw_study_cases *c, sw_gen_kind kind)
{
    if (!c) {
        sw__seterr(SW_ERR_INVALID, "study cases: NULL argument");
        return NULL;
    }
    if (c->n >= SW_STUDY_MAX_GENERATORS) {
        sw__seterr(SW_ERR_LIMIT, "cases: at most %d generators", SW_STUDY_MAX_GENERATORS);
        return NULL;
    }
    sw_case_generator *g = &c->gen[c->n];
    memset(g, 0, sizeof *g);
    g->kind = kind;
    return g;
}

int sw_study_cases_add_grid(sw_study_cases *c, const sw_study *s, const int *points)
{
    if (!s || !points) return sw__seterr(SW_ERR_INVALID, "grid: NULL argument");
    sw_case_generator *g = next_gen(c, SW_GEN_GRID);
    if (!g) return SW_ERR_LIMIT;
    for (int i = 0; i < s->n_vars; i++) {
        if (s->vars[i].discrete) continue;
        if (points[i] < 2 || points[i] > 1000000)
            return sw__seterr(SW_ERR_RANGE, "grid: %s needs 2 to 1000000 points, got %d", s->vars[i].key, points[i]);
        g->points[i] = points[i];
    }
    c->n++;
    return SW_OK;
}

int sw_study_cases_add_lhs(sw_study_cases *c, long n, unsigned long seed)
{
    if (n < 1 || n > SW_STUDY_MAX_CASES)
        return sw__seterr(SW_ERR_RANGE, "lhs: n = %ld must be in [1, %ld]", n, SW_STUDY_MAX_CASES);
    sw_case_generator *g = next_gen(c, SW_GEN_LHS);
    if (!g) return SW_ERR_LIMIT;
    g->n = n;
    g->seed = seed;
    c->n++;
    return SW_OK;
}

int sw_study_cases_add_rows(sw_study_cases *c, const sw_study *s, long n_rows, const double *rows)
{
    if (!s || (n_rows > 0 && !rows)) return sw__seterr(SW_ERR_INVALID, "list: NULL argument");
    if (n_rows < 1 || n_rows > SW_STUDY_MAX_CASES)
        return sw__seterr(SW_ERR_RANGE, "list: %ld cases, give 1 to %ld", n_rows, SW_STUDY_MAX_CASES);
    sw_case_generator *g = next_gen(c, SW_GEN_LIST);
    if (!g) return SW_ERR_LIMIT;
    g->rows = malloc((size_t)n_rows * SW_OPT_MAX_VARS * sizeof *g->rows);
    if (!g->rows) return sw__seterr(SW_ERR_NOMEM, "out of memory for %ld cases", n_rows);
    for (long r = 0; r < n_rows; r++)
        for (int i = 0; i < SW_OPT_MAX_VARS; i++)
            g->rows[r * SW_OPT_MAX_VARS + i] = i < s->n_vars ? rows[r * s->n_vars + i] : NAN;
    g->n_rows = n_rows;
    c->n++;
    return SW_OK;
}

int sw_study_cases_add_optimize(sw_study_cases *c)
{
    sw_case_generator *g = next_gen(c, SW_GEN_OPTIMIZE);
    if (!g) return SW_ERR_LIMIT;
    c->n++;
    return SW_OK;
}

/* ---- expansion ------------------------------------------------------------------ */

typedef struct plan_buf {
    sw_study_case *cases;
    long n, cap;
} plan_buf;

static sw_study_case *plan_push(plan_buf *b, int gen, sw_gen_kind kind, long row)
{
    if (b->n >= SW_STUDY_MAX_CASES) {
        sw__seterr(SW_ERR_LIMIT, "the plan has more than %ld cases", SW_STUDY_MAX_CASES);
        return NULL;
    }
    if (b->n == b->cap) {
        long nc = b->cap ? 2 * b->cap : 256;
        sw_study_case *p = realloc(b->cases, (size_t)nc * sizeof *p);
        if (!p) {
            sw__seterr(SW_ERR_NOMEM, "out of memory for a plan of %ld cases", nc);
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
static int expand_grid(plan_buf *b, const sw_study *s, const sw_case_generator *g, int gi)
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
        if (!c) return SW_ERR_LIMIT;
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
static int expand_lhs(plan_buf *b, const sw_study *s, const sw_case_generator *g, int gi)
{
    long n = g->n;
    double *u = malloc((size_t)n * (size_t)(s->n_vars ? s->n_vars : 1) * sizeof *u);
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
            st = SW_ERR_LIMIT;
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

static int expand_rows(plan_buf *b, const sw_study *s, const sw_case_generator *g, int gi)
{
    for (long r = 0; r < g->n_rows; r++) {
        sw_study_case *c = plan_push(b, gi, g->kind, r);
        if (!c) return SW_ERR_LIMIT;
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
static int expand_optimize(plan_buf *b, const sw_study *s, const sw_case_generator *g, int gi)
{
    if (s->max_time > 0)
        return sw__seterr(SW_ERR_INVALID, "cases: an optimize generator needs a budget that does not depend on "
                                          "time (stop.max_time_s must be 0: the plan must be reproducible)");
    sw_study *o = malloc(sizeof *o);
    if (!o) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    *o = *s;
    if (g->algorithm[0]) snprintf(o->algorithm, sizeof o->algorithm, "%s", g->algorithm);
    if (g->has_seed) o->seed = g->seed;
    if (g->max_evaluations > 0) o->max_evaluations = g->max_evaluations;
    sw_opt_result *r = NULL;
    int st = sw_study_validate(o);
    if (!st) st = sw_optimize(&r, o, NULL, NULL);
    if (!st) {
        for (size_t k = 0; k < r->n_history; k++) {
            sw_study_case *c = plan_push(b, gi, SW_GEN_OPTIMIZE, (long)k);
            if (!c) {
                st = SW_ERR_LIMIT;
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
    FILE *f = open_memstream(buf, len);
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

static int plan_hash(uint64_t *out, const sw_study *s, const plan_buf *b)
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
    h = hash_text(h, sw_objective_str(s->objective));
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

int sw_study_plan_make(sw_study_plan **out, const sw_study *s, const sw_study_cases *c)
{
    if (!out || !s || !c) return sw__seterr(SW_ERR_INVALID, "sw_study_plan_make: NULL argument");
    *out = NULL;
    if (c->n < 1)
        return sw__seterr(SW_ERR_INVALID, "the study has no cases: give a 'cases:' section (grid, lhs, list, csv "
                                          "or optimize; docs/study.md)");
    if (s->n_vars < 1) return sw__seterr(SW_ERR_INVALID, "the study has no variables");
    plan_buf b = {NULL, 0, 0};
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
    if (!st && !(p = calloc(1, sizeof *p))) st = sw__seterr(SW_ERR_NOMEM, "out of memory");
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

/* ---- CSV cases --------------------------------------------------------------------- */

static char *trim(char *t)
{
    while (*t == ' ' || *t == '\t') t++;
    size_t n = strlen(t);
    while (n && (t[n - 1] == ' ' || t[n - 1] == '\t' || t[n - 1] == '\r')) t[--n] = '\0';
    return t;
}

/* Split a line at commas in place (no quoting: the fields are numbers and
 * plain key names). */
static int split(char *line, char **f, int maxf)
{
    int n = 0;
    for (char *p = line;;) {
        if (n == maxf) return -1;
        f[n++] = p;
        char *comma = strchr(p, ',');
        if (!comma) break;
        *comma = '\0';
        p = comma + 1;
    }
    for (int i = 0; i < n; i++) f[i] = trim(f[i]);
    return n;
}

int sw__study_read_csv(double **rows, long *n_rows, const sw_study *s, const char *path)
{
    *rows = NULL;
    *n_rows = 0;
    FILE *f = fopen(path, "r");
    if (!f) return sw__seterr(SW_ERR_IO, "%s: cannot read the cases file: %s", path, strerror(errno));
    char *line = NULL;
    size_t cap = 0;
    ssize_t got;
    int lineno = 0, ncol = -1, col_var[SW_OPT_MAX_VARS], st = SW_OK;
    long n = 0, rcap = 0;
    double *out = NULL;
    char *field[SW_OPT_MAX_VARS + 1];
    while ((got = getline(&line, &cap, f)) >= 0) {
        lineno++;
        if (got > 65536) {
            st = sw__seterr(SW_ERR_LIMIT, "%s:%d: line longer than 65536 bytes", path, lineno);
            break;
        }
        if (strlen(line) != (size_t)got) {
            st = sw__seterr(SW_ERR_PARSE, "%s:%d: the line holds a NUL byte", path, lineno);
            break;
        }
        if (got && line[got - 1] == '\n') line[got - 1] = '\0';
        char *t = trim(line);
        if (!*t || *t == '#') continue;
        int k = split(t, field, SW_OPT_MAX_VARS + 1);
        if (k < 0) {
            st = sw__seterr(SW_ERR_PARSE, "%s:%d: more than %d columns", path, lineno, SW_OPT_MAX_VARS);
            break;
        }
        if (ncol < 0) { /* the header: variable keys */
            ncol = k;
            for (int j = 0; j < k && !st; j++) {
                col_var[j] = -1;
                for (int i = 0; i < s->n_vars; i++)
                    if (!strcmp(field[j], s->vars[i].key)) col_var[j] = i;
                if (col_var[j] < 0)
                    st = sw__seterr(SW_ERR_PARSE, "%s:%d: column '%s' is not one of the study's variables", path,
                                    lineno, field[j]);
                for (int i = 0; i < j && !st; i++)
                    if (col_var[i] == col_var[j])
                        st = sw__seterr(SW_ERR_PARSE, "%s:%d: column '%s' is given twice", path, lineno, field[j]);
            }
            continue;
        }
        if (k != ncol) {
            st = sw__seterr(SW_ERR_PARSE, "%s:%d: %d fields, the header has %d", path, lineno, k, ncol);
            break;
        }
        if (n >= SW_STUDY_MAX_CASES) {
            st = sw__seterr(SW_ERR_LIMIT, "%s:%d: more than %ld cases", path, lineno, SW_STUDY_MAX_CASES);
            break;
        }
        if (n == rcap) {
            long nc = rcap ? 2 * rcap : 64;
            double *p = realloc(out, (size_t)nc * SW_OPT_MAX_VARS * sizeof *p);
            if (!p) {
                st = sw__seterr(SW_ERR_NOMEM, "out of memory reading %s", path);
                break;
            }
            out = p;
            rcap = nc;
        }
        double *row = out + n * SW_OPT_MAX_VARS;
        for (int i = 0; i < SW_OPT_MAX_VARS; i++) row[i] = NAN;
        for (int j = 0; j < k && !st; j++) {
            if (!*field[j]) continue; /* left out: the base design's value */
            char *end;
            errno = 0;
            double v = strtod(field[j], &end);
            if (*end || errno == ERANGE || !isfinite(v))
                st = sw__seterr(SW_ERR_PARSE, "%s:%d: %s: expected a number, got '%s'", path, lineno,
                                s->vars[col_var[j]].key, field[j]);
            row[col_var[j]] = v;
        }
        if (st) break;
        n++;
    }
    if (!st && ferror(f)) st = sw__seterr(SW_ERR_IO, "%s: read error", path);
    if (!st && ncol < 0) st = sw__seterr(SW_ERR_PARSE, "%s: empty (no header of variable keys)", path);
    if (!st && n == 0) st = sw__seterr(SW_ERR_PARSE, "%s: no cases after the header", path);
    free(line);
    fclose(f);
    if (st) {
        free(out);
        return st;
    }
    *rows = out;
    *n_rows = n;
    return SW_OK;
}
