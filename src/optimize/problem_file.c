/* Study files (issue 4): YAML 1.2 or JSON through libfyaml, as design and
 * terrain files are (SPEC §7).  The checks of types, keys and values are
 * ours; every message is "file:line:column: message".  The design and the
 * terrain files a study names load through the public io.h functions,
 * relative to the study file's folder.  docs/optimize.md lists the keys.
 * The "cases:" section of a case study is read by cases_file.c (the
 * readers both use are in optimize/reader.h). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <libfyaml.h>

#include "base/internal.h"
#include "base/yaml.h"
#include "model/files.h"
#include "optimize/internal.h"
#include "optimize/reader.h"
#include "sidewind/io.h"
#include "sidewind/optimize.h"
#include "sidewind/study.h"

/* ---- sections ---------------------------------------------------------------- */

static const char *const top_keys[] = {"name", "design", "set", "terrains", "terrain", "objective", "variables",
                                       "constraints", "algorithm", "local_algorithm", "global_samples", "starts",
                                       "seed", "stop", "max_combinations", "stuck", "constraint_tolerance",
                                       "penalty", "threads", "model", "cases", "objectives", "front",
                                       "sensitivities"};
#define NTOP (sizeof top_keys / sizeof top_keys[0])

static int design_key_at(const ctx *c, struct fy_node *kn, const char *key)
{
    const sw_key_info *k = sw_design_key_find(key);
    if (k && (k->type == SW_KEY_NUMBER || k->type == SW_KEY_INTEGER)) return SW_OK;
    const char *s = sw_design_key_suggest(key);
    if (k) return err_at(c, kn, SW_ERR_PARSE, "'%s' is not a numeric design key", key);
    return err_at(c, kn, SW_ERR_PARSE, "unknown design key '%s'%s%s%s", key, s ? " (did you mean '" : "", s ? s : "",
                  s ? "'?)" : "");
}

static int parse_set(const ctx *c, sw_problem *s, struct fy_node *v, struct fy_node *kn)
{
    return read_design_set(c, &s->base, v, kn);
}

/* An objective's text, parsed against the study's terrains. */
static int parse_objective(const ctx *c, const sw_problem *s, struct fy_node *v, const char *what, sw_objective *o)
{
    char text[SW_OBJ_TEXT_MAX];
    int st = get_string(c, v, what, text, sizeof text);
    if (st) return st;
    const char *tn[SW_OPT_MAX_TERRAINS];
    for (int k = 0; k < s->n_terrains; k++) tn[k] = s->terrains[k].name;
    if ((st = sw_objective_parse(o, text, s->n_terrains, tn))) return prefix_at(c, v, st, NULL);
    return SW_OK;
}

/* objectives: [A, B] or [A, B, C]: a Pareto front (optimize/front.c). */
static int parse_objectives(const ctx *c, sw_problem *s, struct fy_node *v, struct fy_node *kn)
{
    if (!v || fy_node_get_type(v) != FYNT_SEQUENCE)
        return err_at(c, v ? v : kn, SW_ERR_PARSE, "objectives: give a list of two or three objectives");
    int n = fy_node_sequence_item_count(v);
    if (n < 2 || n > SW_OPT_MAX_OBJECTIVES)
        return err_at(c, v, SW_ERR_PARSE, "objectives: %d given; give two or three (one: use objective)", n);
    for (int i = 0; i < n; i++) {
        int st = parse_objective(c, s, fy_node_sequence_get_by_index(v, i), "objectives", &s->objectives[i]);
        if (st) return st;
        for (int j = 0; j < i; j++)
            if (!strcmp(s->objectives[j].text, s->objectives[i].text))
                return err_at(c, fy_node_sequence_get_by_index(v, i), SW_ERR_PARSE, "objectives: '%s' is given twice",
                              s->objectives[i].text);
    }
    s->n_objectives = n;
    s->objective = s->objectives[0];
    return SW_OK;
}

/* front: {points: N} */
static int parse_front(const ctx *c, sw_problem *s, struct fy_node *v, struct fy_node *kn)
{
    static const char *const keys[] = {"points"};
    int st = want_mapping(c, v, kn, "front");
    if (st) return st;
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(v, &it))) {
        char key[32];
        if ((st = get_key(c, fy_node_pair_key(p), key, sizeof key))) return st;
        if (strcmp(key, "points")) return unknown_key(c, fy_node_pair_key(p), key, "front: ", keys, 1);
        long n;
        if ((st = get_int(c, fy_node_pair_value(p), "front: points", 2, 1000, &n))) return st;
        s->front_points = (int)n;
    }
    return SW_OK;
}

static int parse_terrain_item(const ctx *c, sw_problem *s, struct fy_node *item)
{
    if (s->n_terrains >= SW_OPT_MAX_TERRAINS)
        return err_at(c, item, SW_ERR_LIMIT, "terrains: at most %d", SW_OPT_MAX_TERRAINS);
    char name[1024];
    double weight = 1.0;
    struct fy_node *at = item;
    int st;
    if (item && fy_node_get_type(item) == FYNT_MAPPING) {
        struct fy_node *tn = NULL;
        seen_keys seen = {.n = 0};
        void *it = NULL;
        struct fy_node_pair *p;
        static const char *const names[] = {"terrain", "weight"};
        while ((p = fy_node_mapping_iterate(item, &it))) {
            struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
            char key[64];
            if ((st = get_key(c, k, key, sizeof key))) return st;
            if (strcmp(key, "terrain") && strcmp(key, "weight")) return unknown_key(c, k, key, "terrains[].", names, 2);
            if ((st = check_dup(c, &seen, key, k))) return st;
            if (!strcmp(key, "terrain")) {
                if ((st = get_string(c, val, "terrain", name, sizeof name))) return st;
                tn = val;
            } else {
                if ((st = get_number(c, val, "weight", &weight))) return st;
                if (!(weight > 0)) return err_at(c, val, SW_ERR_RANGE, "weight = %g: must be > 0", weight);
            }
        }
        if (!tn) return err_at(c, item, SW_ERR_PARSE, "terrains: give 'terrain: NAME|FILE' (and optionally 'weight:')");
        at = tn;
    } else if ((st = get_string(c, item, "terrain", name, sizeof name))) {
        return st;
    }
    if ((st = read_terrain_named(c, &s->terrains[s->n_terrains], name, at, s->terrains, s->n_terrains))) return st;
    s->weights[s->n_terrains] = weight;
    s->n_terrains++;
    return SW_OK;
}

static int parse_terrains(const ctx *c, sw_problem *s, struct fy_node *v, struct fy_node *kn, int single)
{
    s->n_terrains = 0;
    if (single) return parse_terrain_item(c, s, v);
    if (!v || fy_node_get_type(v) != FYNT_SEQUENCE) {
        char what[96];
        sw__yaml_describe(v, what, sizeof what);
        return err_at(c, v ? v : kn, SW_ERR_PARSE,
                      "terrains: expected a sequence of names or files (or {terrain: X, weight: W}), got %s", what);
    }
    if (fy_node_sequence_item_count(v) < 1) return err_at(c, v, SW_ERR_PARSE, "terrains: give at least one");
    void *it = NULL;
    struct fy_node *item;
    int st;
    while ((item = fy_node_sequence_iterate(v, &it)))
        if ((st = parse_terrain_item(c, s, item))) return st;
    return SW_OK;
}

/* A discrete set from a sequence of numbers. */
static int parse_values(const ctx *c, sw_opt_variable *var, const sw_design *base, struct fy_node *seq)
{
    int n = fy_node_sequence_item_count(seq);
    if (n < 1) return err_at(c, seq, SW_ERR_PARSE, "%s: give at least one value", var->key);
    if (n > SW_OPT_MAX_VALUES) return err_at(c, seq, SW_ERR_LIMIT, "%s: %d values, at most %d", var->key, n, SW_OPT_MAX_VALUES);
    void *it = NULL;
    struct fy_node *item;
    int i = 0, st;
    while ((item = fy_node_sequence_iterate(seq, &it))) {
        char k[SW_OPT_KEY_MAX + 16];
        snprintf(k, sizeof k, "%s[%d]", var->key, i);
        double x;
        if ((st = get_number(c, item, k, &x))) return st;
        sw_design d = *base;
        if ((st = sw_design_set(&d, var->key, x))) return prefix_at(c, item, st, NULL);
        for (int j = 0; j < i; j++)
            if (var->values[j] == x) return err_at(c, item, SW_ERR_PARSE, "%s: the value %g is given twice", var->key, x);
        var->values[i++] = x;
    }
    var->n_values = i;
    var->discrete = 1;
    var->lower = var->upper = var->start = NAN;
    return SW_OK;
}

static int parse_variable(const ctx *c, sw_problem *s, struct fy_node *kn, const char *key, struct fy_node *v)
{
    if (s->n_vars >= SW_OPT_MAX_VARS) return err_at(c, kn, SW_ERR_LIMIT, "at most %d variables", SW_OPT_MAX_VARS);
    int st = design_key_at(c, kn, key);
    if (st) return st;
    sw_opt_variable *var = &s->vars[s->n_vars];
    memset(var, 0, sizeof *var);
    snprintf(var->key, sizeof var->key, "%s", key);
    if (v && fy_node_get_type(v) == FYNT_SEQUENCE) {
        if ((st = parse_values(c, var, &s->base, v))) return st;
    } else if (is_scalar(v) && fy_node_get_style(v) == FYNS_PLAIN) {
        size_t len = 0;
        const char *t = fy_node_get_scalar(v, &len);
        if (!sw__text_is(t, len, "holes"))
            return err_at(c, v, SW_ERR_PARSE, "variable %s: give {min: A, max: B} for a range, a list [a, b, ...] for "
                                              "a set, or 'holes' (anchor.slope_deg)", key);
        if (strcmp(key, "anchor.slope_deg"))
            return err_at(c, v, SW_ERR_PARSE, "variable %s: 'holes' is only for anchor.slope_deg", key);
        var->discrete = 1;
        var->n_values = s->base.n_slope_holes;
        for (int i = 0; i < var->n_values; i++) var->values[i] = s->base.slope_holes[i] / SW_DEG;
        var->lower = var->upper = var->start = NAN;
    } else if (v && fy_node_get_type(v) == FYNT_MAPPING) {
        static const char *const names[] = {"min", "max", "start", "values"};
        struct fy_node *nmin = NULL, *nmax = NULL, *nval = NULL;
        seen_keys seen = {.n = 0};
        void *it = NULL;
        struct fy_node_pair *p;
        var->start = NAN;
        while ((p = fy_node_mapping_iterate(v, &it))) {
            struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
            char sub[64], full[SW_OPT_KEY_MAX + 80];
            if ((st = get_key(c, k, sub, sizeof sub))) return st;
            snprintf(full, sizeof full, "%s.", key);
            int known = 0;
            for (int i = 0; i < 4; i++) known |= !strcmp(sub, names[i]);
            if (!known) return unknown_key(c, k, sub, full, names, 4);
            if ((st = check_dup(c, &seen, sub, k))) return st;
            snprintf(full, sizeof full, "%s.%s", key, sub);
            if (!strcmp(sub, "values")) {
                if (!val || fy_node_get_type(val) != FYNT_SEQUENCE)
                    return err_at(c, val ? val : k, SW_ERR_PARSE, "%s: expected a list of values", full);
                nval = val;
                if ((st = parse_values(c, var, &s->base, val))) return st;
                continue;
            }
            double x;
            if ((st = get_number(c, val, full, &x))) return st;
            sw_design d = s->base;
            if ((st = sw_design_set(&d, key, x))) return prefix_at(c, val, st, full);
            if (!strcmp(sub, "min")) var->lower = x, nmin = val;
            else if (!strcmp(sub, "max")) var->upper = x, nmax = val;
            else var->start = x;
        }
        if (nval) {
            if (nmin || nmax || !isnan(var->start))
                return err_at(c, nval, SW_ERR_PARSE, "variable %s: give either values or min/max, not both", key);
        } else {
            if (!nmin || !nmax) return err_at(c, v, SW_ERR_PARSE, "variable %s: give both min and max", key);
            if (!(var->lower < var->upper))
                return err_at(c, nmax, SW_ERR_RANGE, "variable %s: max %g must be above min %g", key, var->upper, var->lower);
            if (!isnan(var->start) && !(var->start >= var->lower && var->start <= var->upper))
                return err_at(c, v, SW_ERR_RANGE, "variable %s: start %g is outside [%g, %g]", key, var->start,
                              var->lower, var->upper);
        }
    } else {
        char what[96];
        sw__yaml_describe(v, what, sizeof what);
        return err_at(c, v ? v : kn, SW_ERR_PARSE,
                      "variable %s: expected {min: A, max: B}, a list of values or 'holes', got %s", key, what);
    }
    s->n_vars++;
    return SW_OK;
}

static int parse_variables(const ctx *c, sw_problem *s, struct fy_node *v, struct fy_node *kn)
{
    int st = want_mapping(c, v, kn, "variables");
    if (st) return st;
    seen_keys seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    s->n_vars = 0;
    while ((p = fy_node_mapping_iterate(v, &it))) {
        struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
        char key[SW_OPT_KEY_MAX];
        if ((st = get_key(c, k, key, sizeof key)) || (st = check_dup(c, &seen, key, k))) return st;
        if ((st = parse_variable(c, s, k, key, val))) return st;
    }
    if (s->n_vars == 0) return err_at(c, v, SW_ERR_PARSE, "variables: give at least one");
    return SW_OK;
}

static int parse_constraints(const ctx *c, sw_problem *s, struct fy_node *v, struct fy_node *kn)
{
    int st = want_mapping(c, v, kn, "constraints");
    if (st) return st;
    seen_keys seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    s->n_constraints = 0;
    while ((p = fy_node_mapping_iterate(v, &it))) {
        struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
        char q[SW_OPT_KEY_MAX];
        if ((st = get_key(c, k, q, sizeof q)) || (st = check_dup(c, &seen, q, k))) return st;
        if (!sw_opt_quantity_find(q) && !strpbrk(q, " +-@")) {
            const char *sug = sw_opt_quantity_suggest(q);
            return err_at(c, k, SW_ERR_PARSE, "unknown quantity '%s'%s%s%s (the quantities are those "
                                              "of include/sidewind/quantities.h)", q, sug ? " (did you mean '" : "",
                          sug ? sug : "", sug ? "'?)" : "");
        }
        if (!sw_opt_quantity_find(q)) { /* an expression: "mean cost_of_transport", "speed_mm_s@T", sums */
            sw_objective ex;
            const char *tn[SW_OPT_MAX_TERRAINS];
            for (int kk = 0; kk < s->n_terrains; kk++) tn[kk] = s->terrains[kk].name;
            if (sw__opt_constraint_expr(&ex, q, 1, s->n_terrains, tn) < 0) return prefix_at(c, k, SW_ERR_PARSE, "constraints");
        }
        if (s->n_constraints >= SW_OPT_MAX_CONSTRAINTS - 4)
            return err_at(c, k, SW_ERR_LIMIT, "at most %d constraints", SW_OPT_MAX_CONSTRAINTS - 4);
        if ((st = want_mapping(c, val, k, q))) return st;
        sw_opt_constraint *con = &s->constraints[s->n_constraints];
        memset(con, 0, sizeof *con);
        snprintf(con->quantity, sizeof con->quantity, "%s", q);
        con->lower = -INFINITY;
        con->upper = INFINITY;
        static const char *const names[] = {"min", "max", "scale"};
        seen_keys s2 = {.n = 0};
        void *it2 = NULL;
        struct fy_node_pair *p2;
        int bounds = 0;
        while ((p2 = fy_node_mapping_iterate(val, &it2))) {
            struct fy_node *k2 = fy_node_pair_key(p2), *v2 = fy_node_pair_value(p2);
            char sub[64], full[SW_OPT_KEY_MAX + 80];
            if ((st = get_key(c, k2, sub, sizeof sub))) return st;
            snprintf(full, sizeof full, "%s.", q);
            if (strcmp(sub, "min") && strcmp(sub, "max") && strcmp(sub, "scale")) return unknown_key(c, k2, sub, full, names, 3);
            if ((st = check_dup(c, &s2, sub, k2))) return st;
            snprintf(full, sizeof full, "%s.%s", q, sub);
            double x;
            if ((st = get_number(c, v2, full, &x))) return st;
            if (!strcmp(sub, "min")) con->lower = x, bounds++;
            else if (!strcmp(sub, "max")) con->upper = x, bounds++;
            else if (!(x > 0)) return err_at(c, v2, SW_ERR_RANGE, "%s = %g: must be > 0", full, x);
            else con->scale = x;
        }
        if (!bounds) return err_at(c, val, SW_ERR_PARSE, "constraint %s: give min, max or both", q);
        if (con->lower > con->upper)
            return err_at(c, val, SW_ERR_RANGE, "constraint %s: min %g is above max %g", q, con->lower, con->upper);
        s->n_constraints++;
    }
    return SW_OK;
}

static int parse_stop(const ctx *c, sw_problem *s, struct fy_node *v, struct fy_node *kn)
{
    int st = want_mapping(c, v, kn, "stop");
    if (st) return st;
    static const char *const names[] = {"max_evaluations", "max_time_s", "xtol", "ftol_rel"};
    seen_keys seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(v, &it))) {
        struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
        char key[64], full[80];
        if ((st = get_key(c, k, key, sizeof key))) return st;
        int known = 0;
        for (int i = 0; i < 4; i++) known |= !strcmp(key, names[i]);
        if (!known) return unknown_key(c, k, key, "stop.", names, 4);
        if ((st = check_dup(c, &seen, key, k))) return st;
        snprintf(full, sizeof full, "stop.%s", key);
        if (!strcmp(key, "max_evaluations")) {
            if ((st = get_int(c, val, full, 1, 1e8, &s->max_evaluations))) return st;
            continue;
        }
        double x;
        if ((st = get_number(c, val, full, &x))) return st;
        if (!strcmp(key, "max_time_s")) {
            if (!(x >= 0)) return err_at(c, val, SW_ERR_RANGE, "%s = %g: must be >= 0 (0: no limit)", full, x);
            s->max_time = x;
        } else {
            if (!(x >= 0 && x < 1)) return err_at(c, val, SW_ERR_RANGE, "%s = %g: give 0 <= %s < 1", full, x, key);
            if (!strcmp(key, "xtol")) s->xtol = x;
            else s->ftol_rel = x;
        }
    }
    return SW_OK;
}

static int parse_model(const ctx *c, sw_problem *s, struct fy_node *v, struct fy_node *kn)
{
    int st = want_mapping(c, v, kn, "model");
    if (st) return st;
    static const char *const names[] = {"n_phi", "n_psi", "tol"};
    seen_keys seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(v, &it))) {
        struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
        char key[64], full[80];
        if ((st = get_key(c, k, key, sizeof key))) return st;
        if (strcmp(key, "n_phi") && strcmp(key, "n_psi") && strcmp(key, "tol")) return unknown_key(c, k, key, "model.", names, 3);
        if ((st = check_dup(c, &seen, key, k))) return st;
        snprintf(full, sizeof full, "model.%s", key);
        long n;
        if (!strcmp(key, "tol")) {
            double x;
            if ((st = get_number(c, val, full, &x))) return st;
            s->model.tol = x;
        } else {
            if ((st = get_int(c, val, full, 1, 1e8, &n))) return st;
            if (!strcmp(key, "n_phi")) s->model.n_phi = (int)n;
            else s->model.n_psi = (int)n;
        }
        if ((st = sw_model_options_validate(&s->model))) return prefix_at(c, val, st, NULL);
    }
    return SW_OK;
}

static int study_from_root(const ctx *c, sw_problem *s, struct fy_node *root, int *name_given, sw_study_cases *cases)
{
    /* the design first: variables and their ranges are checked against it */
    struct fy_node *nodes[NTOP] = {0}, *keys[NTOP] = {0};
    seen_keys seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    int st;
    while ((p = fy_node_mapping_iterate(root, &it))) {
        struct fy_node *k = fy_node_pair_key(p);
        char key[64];
        if ((st = get_key(c, k, key, sizeof key))) return st;
        int idx = -1;
        for (size_t i = 0; i < NTOP; i++)
            if (!strcmp(key, top_keys[i])) idx = (int)i;
        if (idx < 0) {
            if (sw_design_key_find(key) || strchr(key, '.'))
                return err_at(c, k, SW_ERR_PARSE, "unknown key '%s' (design values go under 'set:' or into the design "
                                                  "file; variables under 'variables:')", key);
            return unknown_key(c, k, key, "", top_keys, NTOP);
        }
        if ((st = check_dup(c, &seen, key, k))) return st;
        nodes[idx] = fy_node_pair_value(p);
        keys[idx] = k;
    }
    /* indices by name */
    int i_name = 0, i_design = 1, i_set = 2, i_terrains = 3, i_terrain = 4, i_obj = 5, i_vars = 6, i_cons = 7,
        i_alg = 8, i_local = 9, i_samples = 10, i_starts = 11, i_seed = 12, i_stop = 13, i_maxc = 14, i_stuck = 15,
        i_ctol = 16, i_pen = 17, i_thr = 18, i_model = 19, i_cases = 20, i_objs = 21, i_front = 22,
        i_sens = 23;
    if (keys[i_name]) {
        if ((st = get_string(c, nodes[i_name], "name", s->name, sizeof s->name))) return st;
        const char *bad = sw__file_name_problem(s->name);
        if (bad) {
            char shown[1100];
            sw__file_name_shown(s->name, shown, sizeof shown);
            return err_at(c, nodes[i_name], SW_ERR_PARSE, "name '%s' %s (names are used for output folders)", shown, bad);
        }
        *name_given = 1;
    }
    if (keys[i_design]) {
        char rel[1024], path[2048];
        if ((st = get_string(c, nodes[i_design], "design", rel, sizeof rel))) return st;
        resolve_path(c, rel, path, sizeof path);
        if ((st = sw_design_load(&s->base, path))) return prefix_at(c, nodes[i_design], st, "design");
    }
    if (keys[i_set] && (st = parse_set(c, s, nodes[i_set], keys[i_set]))) return st;
    if (keys[i_terrains] && keys[i_terrain])
        return err_at(c, keys[i_terrain], SW_ERR_PARSE, "give either terrain or terrains, not both");
    if (keys[i_terrains] && (st = parse_terrains(c, s, nodes[i_terrains], keys[i_terrains], 0))) return st;
    if (keys[i_terrain] && (st = parse_terrains(c, s, nodes[i_terrain], keys[i_terrain], 1))) return st;
    if (!keys[i_obj] && !keys[i_objs])
        return err_at(c, root, SW_ERR_PARSE, "no objective: give e.g. 'objective: maximize speed'");
    if (keys[i_obj] && keys[i_objs])
        return err_at(c, keys[i_objs], SW_ERR_PARSE, "give either objective or objectives (a Pareto front), not both");
    if (keys[i_obj] && (st = parse_objective(c, s, nodes[i_obj], "objective", &s->objective))) return st;
    if (keys[i_objs] && (st = parse_objectives(c, s, nodes[i_objs], keys[i_objs]))) return st;
    if (keys[i_front] && !keys[i_objs])
        return err_at(c, keys[i_front], SW_ERR_PARSE, "front: only with objectives (two or three of them)");
    if (keys[i_front] && (st = parse_front(c, s, nodes[i_front], keys[i_front]))) return st;
    if (!keys[i_vars]) return err_at(c, root, SW_ERR_PARSE, "no variables: give 'variables:' with at least one design key");
    if ((st = parse_variables(c, s, nodes[i_vars], keys[i_vars]))) return st;
    if (keys[i_cons] && (st = parse_constraints(c, s, nodes[i_cons], keys[i_cons]))) return st;
    if (keys[i_alg] && (st = sw__pf_parse_algorithm(c, s, nodes[i_alg], "algorithm", s->algorithm, sizeof s->algorithm))) return st;
    if (keys[i_local] &&
        (st = sw__pf_parse_algorithm(c, s, nodes[i_local], "local_algorithm", s->local_algorithm, sizeof s->local_algorithm)))
        return st;
    long n;
    if (keys[i_samples]) {
        if ((st = get_int(c, nodes[i_samples], "global_samples", 0, 100000, &n))) return st;
        s->global_samples = (int)n;
    }
    if (keys[i_starts]) {
        if ((st = get_int(c, nodes[i_starts], "starts", 1, 1000, &n))) return st;
        s->starts = (int)n;
    }
    if (keys[i_seed]) {
        if ((st = get_int(c, nodes[i_seed], "seed", 0, 4294967295.0, &n))) return st;
        s->seed = (unsigned long)n;
    }
    if (keys[i_stop] && (st = parse_stop(c, s, nodes[i_stop], keys[i_stop]))) return st;
    if (keys[i_maxc]) {
        if ((st = get_int(c, nodes[i_maxc], "max_combinations", 1, 1000000, &n))) return st;
        s->max_combinations = (int)n;
    }
    if (keys[i_stuck]) {
        char w[32];
        if ((st = get_string(c, nodes[i_stuck], "stuck", w, sizeof w))) return st;
        if (!strcmp(w, "guide")) s->stuck_guidance = 1;
        else if (!strcmp(w, "flat")) s->stuck_guidance = 0;
        else return err_at(c, nodes[i_stuck], SW_ERR_PARSE, "stuck: '%s' is not guide or flat", w);
    }
    if (keys[i_ctol]) {
        double x;
        if ((st = get_number(c, nodes[i_ctol], "constraint_tolerance", &x))) return st;
        if (!(x >= 0)) return err_at(c, nodes[i_ctol], SW_ERR_RANGE, "constraint_tolerance = %g: must be >= 0", x);
        s->constraint_tol = x;
    }
    if (keys[i_pen]) {
        double x;
        if ((st = get_number(c, nodes[i_pen], "penalty", &x))) return st;
        if (!(x > 0)) return err_at(c, nodes[i_pen], SW_ERR_RANGE, "penalty = %g: must be > 0", x);
        s->penalty = x;
    }
    if (keys[i_thr]) {
        if ((st = get_int(c, nodes[i_thr], "threads", 0, 4096, &n))) return st;
        s->threads = (int)n;
    }
    if (keys[i_model] && (st = parse_model(c, s, nodes[i_model], keys[i_model]))) return st;
    if (keys[i_sens]) { /* sensitivities and active bounds at the optimum (optimize/sensitivity.c) */
        const char *w;
        size_t wn;
        int tagged;
        if ((st = sw__yaml_scalar_text(c->file, nodes[i_sens], "sensitivities", "true or false",
                                       "tag:yaml.org,2002:bool", NULL, &w, &wn, &tagged)))
            return st;
        if (!sw__yaml_is_bool_text(w, wn))
            return err_at(c, nodes[i_sens], SW_ERR_PARSE, "sensitivities: '%.*s' is not true or false", (int)wn, w);
        s->no_sensitivities = w[0] == 'f' || w[0] == 'F';
    }
    /* the case generators of a study run (issue 6) come last: they use the
     * variables and the seed; sw_problem_load() checks and drops them */
    if (keys[i_cases]) {
        sw_study_cases tmp;
        sw_study_cases_init(&tmp);
        st = sw__pf_parse_cases(c, s, cases ? cases : &tmp, nodes[i_cases], keys[i_cases]);
        sw_study_cases_clear(&tmp);
        if (st) return st;
    }
    return SW_OK;
}

/* ---- entry points ------------------------------------------------------------- */

static int load_text(sw_problem *out, sw_study_cases *cases, const char *text, size_t len, const char *name,
                     const char *base_dir)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_problem_load_string: out is NULL");
    ctx c = {name ? name : "<string>", base_dir, NULL};
    int u8 = check_text(c.file, text, len, "study file");
    if (u8) return u8;
    sw_problem *s = sw__malloc(sizeof *s);
    if (!s) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    sw_problem_init(s);
    sw__yaml_doc y;
    struct fy_node *root;
    int st = sw__yaml_open(&y, text, len, c.file, "study", &root);
    if (st) goto cleanup;
    int name_given = 0;
    st = study_from_root(&c, s, root, &name_given, cases);
    if (st) goto cleanup;
    if (!name_given) name_from_path(s->name, sizeof s->name, name);
    if ((st = sw_problem_validate(s))) {
        char msg[1000];
        snprintf(msg, sizeof msg, "%s", sw_errmsg());
        st = sw__seterr(st, "%s: %s", c.file, msg);
        goto cleanup;
    }
    *out = *s;
cleanup:
    sw__yaml_close(&y);
    free(s);
    return st;
}

int sw_problem_load_string(sw_problem *out, const char *text, size_t len, const char *name, const char *base_dir)
{
    return load_text(out, NULL, text, len, name, base_dir);
}

static int load_file(sw_problem *out, sw_study_cases *cases, const char *path)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_problem_load: out is NULL");
    if (!path || !*path) return sw__seterr(SW_ERR_INVALID, "no study file given");
    char *buf;
    size_t n;
    int st = sw__read_text_file(path, "study", &buf, &n);
    if (st) return st;
    char dir[2048];
    folder_of(dir, sizeof dir, path);
    st = load_text(out, cases, buf, n, path, dir[0] ? dir : NULL);
    free(buf);
    return st;
}

int sw_problem_load(sw_problem *out, const char *path) { return load_file(out, NULL, path); }

int sw_study_load_cases(sw_problem *out, sw_study_cases *cases, const char *path)
{
    if (!cases) return sw__seterr(SW_ERR_INVALID, "sw_study_load_cases: cases is NULL");
    sw_study_cases_init(cases);
    int st = load_file(out, cases, path);
    if (st) sw_study_cases_clear(cases);
    return st;
}
