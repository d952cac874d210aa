/* The "cases:" section of a case-study file (issue 6; docs/study.md): the
 * generators grid, lhs, list, csv and optimize, read into sw_study_cases
 * for sidewind study, and checked (then dropped) by sw_problem_load.  A file
 * of its own because it is the case study's part of the problem file; the
 * readers it shares with problem_file.c are in optimize/reader.h.
 * The case list itself (sw_study_cases_add_*) and the CSV reader are
 * optimize/cases.c: the optimizer never calls up into src/study/. */
#define _XOPEN_SOURCE 700 /* realpath */

#include <math.h>
#include <stdio.h>
#include <limits.h>
#include <stdlib.h>
#include <string.h>

#include <libfyaml.h>

#include "base/internal.h"
#include "base/yaml.h"
#include "optimize/reader.h"
#include "sidewind/optimize.h"
#include "sidewind/study.h"
#include "optimize/internal.h"

/* An algorithm name for `key` ("algorithm", "local_algorithm") into out,
 * checked where it is given (a bad name points at its line).  Here, below
 * problem_file.c, because the problem's own keys and the cases' optimize
 * generator both use it. */
int sw__pf_parse_algorithm(const ctx *c, const sw_problem *s, struct fy_node *v, const char *key, char *out, size_t cap)
{
    char buf[SW_OPT_ALGO_MAX];
    int st = get_string(c, v, key, buf, sizeof buf);
    if (st) return st;
    snprintf(out, cap, "%s", buf);
    /* check it here, so that a bad name points at its line */
    sw_problem t = *s;
    snprintf(t.algorithm, sizeof t.algorithm, "%s", !strcmp(key, "algorithm") ? buf : "auto");
    snprintf(t.local_algorithm, sizeof t.local_algorithm, "%s", !strcmp(key, "algorithm") ? "nlopt:LN_COBYLA" : buf);
    if (!strcmp(key, "local_algorithm") && !strcmp(buf, "ipopt")) return SW_OK;
    if (!strcmp(key, "algorithm") && (!strcmp(buf, "auto") || !strcmp(buf, "ipopt"))) return SW_OK;
    if (strncmp(buf, "nlopt:", 6))
        return err_at(c, v, SW_ERR_PARSE, "%s '%s': give %snlopt:NAME (e.g. nlopt:LN_COBYLA)", key, buf,
                      !strcmp(key, "algorithm") ? "auto, ipopt or " : "ipopt or ");
    /* sw_problem_validate names the NLopt problem; the rest of t is only a carrier */
    t.n_vars = 1;
    memset(&t.vars[0], 0, sizeof t.vars[0]);
    snprintf(t.vars[0].key, sizeof t.vars[0].key, "motor.speed_rps");
    t.vars[0].lower = 1;
    t.vars[0].upper = 2;
    t.vars[0].start = NAN;
    t.n_constraints = 0;
    snprintf(t.name, sizeof t.name, "check");
    if ((st = sw_problem_validate(&t))) return prefix_at(c, v, st, NULL);
    return SW_OK;
}

static int var_index(const sw_problem *s, const char *key)
{
    for (int i = 0; i < s->n_vars; i++)
        if (!strcmp(s->vars[i].key, key)) return i;
    return -1;
}

static int not_a_variable(const ctx *c, const sw_problem *s, struct fy_node *k, const char *where, const char *key)
{
    char list[SW_OPT_MAX_VARS * (SW_OPT_KEY_MAX + 1) + 1];
    size_t u = 0;
    list[0] = '\0';
    for (int i = 0; i < s->n_vars; i++) u += (size_t)snprintf(list + u, sizeof list - u, " %s", s->vars[i].key);
    return err_at(c, k, SW_ERR_PARSE, "%s: '%s' is not one of the study's variables (they are:%s)", where, key, list);
}

/* grid: N (points of every continuous variable) or {key: N, ...}. */
static int parse_grid(const ctx *c, const sw_problem *s, sw_study_cases *out, struct fy_node *v)
{
    int points[SW_OPT_MAX_VARS] = {0}, st;
    long n;
    if (is_scalar(v)) {
        if ((st = get_int(c, v, "grid", 2, 1000000, &n))) return st;
        for (int i = 0; i < s->n_vars; i++) points[i] = (int)n;
    } else if (v && fy_node_get_type(v) == FYNT_MAPPING) {
        seen_keys seen = {.n = 0};
        void *it = NULL;
        struct fy_node_pair *p;
        while ((p = fy_node_mapping_iterate(v, &it))) {
            struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
            char key[SW_OPT_KEY_MAX], full[SW_OPT_KEY_MAX + 8];
            if ((st = get_key(c, k, key, sizeof key)) || (st = check_dup(c, &seen, key, k))) return st;
            int i = var_index(s, key);
            if (i < 0) return not_a_variable(c, s, k, "grid", key);
            if (s->vars[i].discrete)
                return err_at(c, k, SW_ERR_PARSE, "grid: %s is a set of values: the grid takes all of them", key);
            snprintf(full, sizeof full, "grid.%s", key);
            if ((st = get_int(c, val, full, 2, 1000000, &n))) return st;
            points[i] = (int)n;
        }
        for (int i = 0; i < s->n_vars; i++)
            if (!s->vars[i].discrete && !points[i])
                return err_at(c, v, SW_ERR_PARSE, "grid: give the number of points of %s", s->vars[i].key);
    } else {
        char what[96];
        sw__yaml_describe(v, what, sizeof what);
        return err_at(c, v, SW_ERR_PARSE, "grid: expected a number of points or {variable: points, ...}, got %s", what);
    }
    if ((st = sw_study_cases_add_grid(out, s, points))) return prefix_at(c, v, st, NULL);
    return SW_OK;
}

/* lhs: {n: N, seed: S} (seed: the study's when left out). */
static int parse_lhs(const ctx *c, const sw_problem *s, sw_study_cases *out, struct fy_node *v, struct fy_node *kn)
{
    if (v && fy_node_get_type(v) == FYNT_SCALAR) /* lhs: 10 */
        return err_at(c, v, SW_ERR_PARSE, "lhs must be a mapping with the number of cases n (and a seed), e.g. "
                                          "'- lhs: {n: %s, seed: 1}'", fy_node_get_scalar0(v) ? fy_node_get_scalar0(v) : "200");
    int st = want_mapping(c, v, kn, "lhs");
    if (st) return st;
    static const char *const names[] = {"n", "seed"};
    long n = 0, seed = (long)s->seed;
    seen_keys seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(v, &it))) {
        struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
        char key[64];
        if ((st = get_key(c, k, key, sizeof key))) return st;
        if (strcmp(key, "n") && strcmp(key, "seed")) return unknown_key(c, k, key, "lhs.", names, 2);
        if ((st = check_dup(c, &seen, key, k))) return st;
        if (!strcmp(key, "n")) st = get_int(c, val, "lhs.n", 1, (double)SW_STUDY_MAX_CASES, &n);
        else st = get_int(c, val, "lhs.seed", 0, 4294967295.0, &seed);
        if (st) return st;
    }
    if (!n) return err_at(c, v, SW_ERR_PARSE, "lhs: give the number of cases, n");
    if ((st = sw_study_cases_add_lhs(out, n, (unsigned long)seed))) return prefix_at(c, v, st, NULL);
    return SW_OK;
}

/* list: [{key: value, ...}, ...]; a variable left out takes the base
 * design's value.  Values are not range-checked here: a case that cannot
 * be built is a failed case, recorded as data. */
static int parse_list(const ctx *c, const sw_problem *s, sw_study_cases *out, struct fy_node *v)
{
    if (!v || fy_node_get_type(v) != FYNT_SEQUENCE || fy_node_sequence_item_count(v) < 1) {
        char what[96];
        sw__yaml_describe(v, what, sizeof what);
        return err_at(c, v, SW_ERR_PARSE, "list: expected a sequence of cases ({variable: value, ...}), got %s", what);
    }
    long n = fy_node_sequence_item_count(v);
    double *rows = sw__malloc((size_t)n * (size_t)s->n_vars * sizeof *rows);
    if (!rows) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    int st = SW_OK;
    long r = 0;
    void *it = NULL;
    struct fy_node *item;
    while (!st && (item = fy_node_sequence_iterate(v, &it))) {
        for (int i = 0; i < s->n_vars; i++) rows[r * s->n_vars + i] = NAN;
        if ((st = want_mapping(c, item, item, "list[]"))) break;
        seen_keys seen = {.n = 0};
        void *it2 = NULL;
        struct fy_node_pair *p;
        while (!st && (p = fy_node_mapping_iterate(item, &it2))) {
            struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
            char key[SW_OPT_KEY_MAX];
            if ((st = get_key(c, k, key, sizeof key)) || (st = check_dup(c, &seen, key, k))) break;
            int i = var_index(s, key);
            if (i < 0) {
                st = not_a_variable(c, s, k, "list", key);
                break;
            }
            st = get_number(c, val, key, &rows[r * s->n_vars + i]);
        }
        r++;
    }
    if (!st && (st = sw_study_cases_add_rows(out, s, n, rows))) st = prefix_at(c, v, st, NULL);
    free(rows);
    return st;
}

/* Whether the file at path (relative name rel) stays in the study file's
 * folder: a relative name that leaves it ("../../etc/shadow", or a link
 * inside it pointing out) is refused; an absolute name is the user's own
 * choice.  A file that does not exist stays (the reader says so). */
static int inside_folder(const ctx *c, const char *rel, const char *path)
{
    if (rel[0] == '/') return 1;
    char dir[PATH_MAX], file[PATH_MAX];
    if (!realpath(c->base_dir && c->base_dir[0] ? c->base_dir : ".", dir)) return 0;
    if (!realpath(path, file)) return 1;
    size_t n = strlen(dir);
    if (n == 1) return 1; /* the folder is / */
    return strncmp(file, dir, n) == 0 && file[n] == '/';
}

/* csv: FILE (relative to the study file, and inside its folder unless
 * absolute): a header of variable keys. */
static int parse_csv(const ctx *c, const sw_problem *s, sw_study_cases *out, struct fy_node *v)
{
    char rel[1024], path[2048];
    int st = get_string(c, v, "csv", rel, sizeof rel);
    if (st) return st;
    resolve_path(c, rel, path, sizeof path);
    if (!inside_folder(c, rel, path))
        return err_at(c, v, SW_ERR_INVALID,
                      "csv: '%s' is outside the study file's folder; give an absolute path to read a file elsewhere",
                      rel);
    if (out->n >= SW_STUDY_MAX_GENERATORS)
        return err_at(c, v, SW_ERR_LIMIT, "cases: at most %d generators", SW_STUDY_MAX_GENERATORS);
    double *rows;
    long n;
    if ((st = sw__cases_read_csv(&rows, &n, s, path))) return prefix_at(c, v, st, "csv");
    sw_case_generator *g = &out->gen[out->n++];
    memset(g, 0, sizeof *g);
    g->kind = SW_GEN_CSV;
    g->rows = rows;
    g->n_rows = n;
    snprintf(g->source, sizeof g->source, "%.*s", (int)sizeof g->source - 1, path);
    return SW_OK;
}

/* optimize: {} or {algorithm: A, seed: S, max_evaluations: N}: the
 * study's optimization, each of its evaluations a case. */
static int parse_optimize(const ctx *c, const sw_problem *s, sw_study_cases *out, struct fy_node *v,
                          struct fy_node *kn)
{
    int st;
    if ((st = sw_study_cases_add_optimize(out))) return prefix_at(c, kn, st, NULL);
    sw_case_generator *g = &out->gen[out->n - 1];
    size_t len = 0;
    const char *t = is_scalar(v) ? fy_node_get_scalar(v, &len) : NULL;
    if (t && fy_node_get_style(v) == FYNS_PLAIN && (len == 0 || sw__text_is(t, len, "null") || sw__text_is(t, len, "~")))
        return SW_OK; /* "optimize:" alone: the study's settings */
    if ((st = want_mapping(c, v, kn, "optimize"))) return st;
    static const char *const names[] = {"algorithm", "seed", "max_evaluations"};
    seen_keys seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(v, &it))) {
        struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
        char key[64];
        long n;
        if ((st = get_key(c, k, key, sizeof key))) return st;
        if (strcmp(key, "algorithm") && strcmp(key, "seed") && strcmp(key, "max_evaluations"))
            return unknown_key(c, k, key, "optimize.", names, 3);
        if ((st = check_dup(c, &seen, key, k))) return st;
        if (!strcmp(key, "algorithm")) {
            if ((st = sw__pf_parse_algorithm(c, s, val, "algorithm", g->algorithm, sizeof g->algorithm))) return st;
        } else if (!strcmp(key, "seed")) {
            if ((st = get_int(c, val, "optimize.seed", 0, 4294967295.0, &n))) return st;
            g->seed = (unsigned long)n;
            g->has_seed = 1;
        } else {
            if ((st = get_int(c, val, "optimize.max_evaluations", 1, 1e8, &n))) return st;
            g->max_evaluations = n;
        }
    }
    return SW_OK;
}

int sw__pf_parse_cases(const ctx *c, const sw_problem *s, sw_study_cases *out, struct fy_node *v, struct fy_node *kn)
{
    if (v && fy_node_get_type(v) == FYNT_SEQUENCE && fy_node_sequence_item_count(v) < 1)
        return err_at(c, v, SW_ERR_PARSE, "cases: give at least one generator (grid, lhs, list, csv, optimize)");
    if (!v || fy_node_get_type(v) != FYNT_SEQUENCE) {
        char what[96];
        sw__yaml_describe(v, what, sizeof what);
        return err_at(c, v ? v : kn, SW_ERR_PARSE,
                      "cases: expected a sequence of generators (- grid: ..., - lhs: ..., - list: ..., - csv: ..., "
                      "- optimize: ...), got %s", what);
    }
    static const char *const names[] = {"grid", "lhs", "list", "csv", "optimize"};
    void *it = NULL;
    struct fy_node *item;
    int st;
    while ((item = fy_node_sequence_iterate(v, &it))) {
        if (!item || fy_node_get_type(item) != FYNT_MAPPING || fy_node_mapping_item_count(item) != 1)
            return err_at(c, item, SW_ERR_PARSE, "cases: each generator is one of grid, lhs, list, csv, optimize "
                                                 "with its settings (e.g. '- lhs: {n: 200, seed: 1}')");
        void *it2 = NULL;
        struct fy_node_pair *p = fy_node_mapping_iterate(item, &it2);
        struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
        char key[64];
        if ((st = get_key(c, k, key, sizeof key))) return st;
        if (!strcmp(key, "grid")) st = parse_grid(c, s, out, val);
        else if (!strcmp(key, "lhs")) st = parse_lhs(c, s, out, val, k);
        else if (!strcmp(key, "list")) st = parse_list(c, s, out, val);
        else if (!strcmp(key, "csv")) st = parse_csv(c, s, out, val);
        else if (!strcmp(key, "optimize")) st = parse_optimize(c, s, out, val, k);
        else st = unknown_key(c, k, key, "cases[].", names, 5);
        if (st) return st;
    }
    return SW_OK;
}

