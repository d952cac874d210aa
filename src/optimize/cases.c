/* The case list of a case study as the problem file describes it (issue 6,
 * docs/study.md): sw_study_cases and its generators (grid, Latin
 * hypercube, explicit rows, optimizer runs) and the CSV reader of explicit
 * cases.  Here, with the problem file that holds the `cases:` section
 * (cases_file.c), so that loading a problem checks its cases without the
 * optimizer depending on the case-study runner; src/study/ expands the list
 * into a plan and runs it. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/csv.h"
#include "base/internal.h"
#include "optimize/internal.h"
#include "sidewind/study.h"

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

int sw_study_cases_add_grid(sw_study_cases *c, const sw_problem *s, const int *points)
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

int sw_study_cases_add_rows(sw_study_cases *c, const sw_problem *s, long n_rows, const double *rows)
{
    if (!s || (n_rows > 0 && !rows)) return sw__seterr(SW_ERR_INVALID, "list: NULL argument");
    if (n_rows < 1 || n_rows > SW_STUDY_MAX_CASES)
        return sw__seterr(SW_ERR_RANGE, "list: %ld cases, give 1 to %ld", n_rows, SW_STUDY_MAX_CASES);
    sw_case_generator *g = next_gen(c, SW_GEN_LIST);
    if (!g) return SW_ERR_LIMIT;
    g->rows = sw__malloc((size_t)n_rows * SW_OPT_MAX_VARS * sizeof *g->rows);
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

/* ---- CSV cases (the reader: base/csv.c) ------------------------------------------- */

int sw__cases_read_csv(double **rows, long *n_rows, const sw_problem *s, const char *path)
{
    *rows = NULL;
    *n_rows = 0;
    char *text;
    size_t len;
    int err;
    switch (sw__read_whole(path, SW_MAX_INPUT_BYTES, &text, &len, &err)) {
    case 0: break;
    case SW__READ_LIMIT:
        return sw__seterr(SW_ERR_LIMIT, "%s: the cases file is larger than %zu bytes", path, SW_MAX_INPUT_BYTES);
    case SW__READ_NOMEM: return sw__seterr(SW_ERR_NOMEM, "out of memory reading %s", path);
    default: return sw__seterr(SW_ERR_IO, "%s: cannot read the cases file: %s", path, strerror(err));
    }
    sw__csv csv;
    sw__csv_init(&csv, path, text, len);
    int ncol = -1, col_var[SW_OPT_MAX_VARS], st = SW_OK, k, fcol[SW_OPT_MAX_VARS];
    long n = 0, rcap = 0;
    double *out = NULL;
    char *field[SW_OPT_MAX_VARS];
    while ((st = sw__csv_next(&csv, field, fcol, SW_OPT_MAX_VARS, &k)) == 1) {
        st = SW_OK;
        int lineno = csv.line;
        if (ncol < 0) { /* the header: variable keys */
            ncol = k;
            for (int j = 0; j < k && !st; j++) {
                col_var[j] = -1;
                for (int i = 0; i < s->n_vars; i++)
                    if (!strcmp(field[j], s->vars[i].key)) col_var[j] = i;
                /* the file's text is never shown (a csv: generator may be
                 * pointed at any file): a column is named only when it is a
                 * design key, a public name */
                if (col_var[j] < 0 && sw_design_key_find(field[j]))
                    st = sw__seterr(SW_ERR_PARSE, "%s:%d: column '%s' is not one of the study's variables", path,
                                    lineno, field[j]);
                else if (col_var[j] < 0)
                    st = sw__seterr(SW_ERR_PARSE,
                                    "%s:%d: column %d of the header is not a variable of the study (a header names "
                                    "variables, e.g. %s)",
                                    path, lineno, j + 1, s->vars[0].key);
                for (int i = 0; i < j && !st; i++)
                    if (col_var[i] == col_var[j])
                        st = sw__seterr(SW_ERR_PARSE, "%s:%d: column '%s' is given twice", path, lineno, field[j]);
            }
            if (st) break;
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
            double *p = sw__realloc(out, (size_t)nc * SW_OPT_MAX_VARS * sizeof *p);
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
                st = sw__seterr(SW_ERR_PARSE, "%s:%d: column %d (%s): not a number", path, lineno, j + 1,
                                s->vars[col_var[j]].key);
            row[col_var[j]] = v;
        }
        if (st) break;
        n++;
    }
    if (!st && ncol < 0) st = sw__seterr(SW_ERR_PARSE, "%s: empty (no header of variable keys)", path);
    if (!st && n == 0) st = sw__seterr(SW_ERR_PARSE, "%s: no cases after the header", path);
    sw__csv_free(&csv);
    free(text);
    if (st) {
        free(out);
        return st;
    }
    *rows = out;
    *n_rows = n;
    return SW_OK;
}
