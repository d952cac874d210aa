/* The hole-set problem (issue 16; docs/holes.md): its defaults and checks,
 * and its file, YAML 1.2 or JSON read
 * with the project's one YAML reader (base/yaml.h) and the readers study
 * files use (optimize/reader.h), every message "file:line:column: message"
 * with a did-you-mean for unknown keys.  The design, `set` and terrains are
 * read as a study file reads them (problem_file.c: a design file relative
 * to this file's folder, numeric design keys or mass_g: auto under `set`,
 * a terrain a preset name or a file); those readers are static there and
 * take an sw_problem, so the few lines are repeated here.  A file of its
 * own: the layout of one kind of input file. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "optimize/reader.h"
#include "sidewind/holes.h"
#include "sidewind/io.h"

/* ---- the problem ------------------------------------------------------------- */

const char *sw_holes_objective_str(sw_holes_objective o) { return o == SW_HOLES_WORST ? "worst" : "mean"; }

int sw_holes_objective_from_str(const char *s, sw_holes_objective *out)
{
    if (s && !strcmp(s, "mean")) *out = SW_HOLES_MEAN;
    else if (s && (!strcmp(s, "worst") || !strcmp(s, "worst_case"))) *out = SW_HOLES_WORST;
    else return sw__seterr(SW_ERR_INVALID, "objective '%s': give mean or worst", s ? s : "");
    return SW_OK;
}

void sw_holes_problem_init(sw_holes_problem *out)
{
    memset(out, 0, sizeof *out);
    snprintf(out->name, sizeof out->name, "holes");
    sw_design_default(&out->base);
    out->n_terrains = 1;
    sw_terrain_preset(&out->terrains[0], "glass-beads-1mm");
    out->weights[0] = 1.0;
    for (int t = 0; t < SW_HOLES_MAX_TERRAINS; t++) out->rps_min[t] = out->rps_max[t] = NAN;
    out->k = 3;
    out->objective = SW_HOLES_MEAN;
    out->step_deg = 0.25;
    out->slope_min_deg = out->slope_max_deg = NAN;
    out->rps_samples = 5;
    out->rps_iterations = 10;
    out->refine = 1;
    out->model = (sw_model_options)SW_MODEL_OPTIONS_INIT;
}

int sw_holes_problem_validate(const sw_holes_problem *p)
{
    if (!p) return sw__seterr(SW_ERR_INVALID, "sw_holes_problem_validate: NULL problem");
    int st = sw_design_validate(&p->base);
    if (st) return st;
    if (p->n_terrains < 1 || p->n_terrains > SW_HOLES_MAX_TERRAINS)
        return sw__seterr(SW_ERR_RANGE, "terrains: give 1 to %d", SW_HOLES_MAX_TERRAINS);
    for (int t = 0; t < p->n_terrains; t++) {
        if (!(p->weights[t] > 0) || !isfinite(p->weights[t]))
            return sw__seterr(SW_ERR_RANGE, "terrain %s: weight %g must be > 0", p->terrains[t].name, p->weights[t]);
        double a = p->rps_min[t], b = p->rps_max[t];
        if (isnan(a) != isnan(b))
            return sw__seterr(SW_ERR_RANGE, "terrain %s: give both ends of the motor range", p->terrains[t].name);
        if (!isnan(a) && !(a > 0 && b >= a && b <= 1000))
            return sw__seterr(SW_ERR_RANGE, "terrain %s: motor range [%g, %g] rev/s: need 0 < min <= max <= 1000",
                              p->terrains[t].name, a, b);
    }
    if (p->k < 1 || p->k > SW_HOLES_MAX_K) return sw__seterr(SW_ERR_RANGE, "k = %d: give 1 to %d", p->k, SW_HOLES_MAX_K);
    if (!(p->step_deg >= 0.01 && p->step_deg <= 30))
        return sw__seterr(SW_ERR_RANGE, "grid step %g deg: give 0.01 to 30", p->step_deg);
    double lo, hi;
    sw_holes_slope_range(&p->base, &lo, &hi);
    double a = isnan(p->slope_min_deg) ? lo : p->slope_min_deg, b = isnan(p->slope_max_deg) ? hi : p->slope_max_deg;
    if (!(a >= 0 && b < 90 && a < b))
        return sw__seterr(SW_ERR_RANGE, "slope range [%g, %g] deg: need 0 <= min < max < 90", a, b);
    if ((b - a) / p->step_deg + 1 > SW_HOLES_MAX_GRID)
        return sw__seterr(SW_ERR_LIMIT, "the slope grid has %.0f points; at most %d (a larger step)",
                          (b - a) / p->step_deg + 1, SW_HOLES_MAX_GRID);
    if (p->rps_samples < 3 || p->rps_samples > 200) return sw__seterr(SW_ERR_RANGE, "motor samples %d: give 3 to 200", p->rps_samples);
    if (p->rps_iterations < 0 || p->rps_iterations > 100)
        return sw__seterr(SW_ERR_RANGE, "motor iterations %d: give 0 to 100", p->rps_iterations);
    if (p->threads < 0 || p->threads > 4096) return sw__seterr(SW_ERR_RANGE, "threads %d: give 0 to 4096", p->threads);
    return sw_model_options_validate(&p->model);
}

/* ---- its file ---------------------------------------------------------------- */

static const char *const top_keys[] = {"name", "design", "set", "terrains", "terrain", "k",
                                       "objective", "grid", "motor", "refine", "threads"};
#define NTOP (sizeof top_keys / sizeof top_keys[0])

static int parse_set(const ctx *c, sw_holes_problem *s, struct fy_node *v, struct fy_node *kn)
{
    return read_design_set(c, &s->base, v, kn);
}

static int parse_motor_range(const ctx *c, sw_holes_problem *s, int t, struct fy_node *v, struct fy_node *kn)
{
    int st = want_mapping(c, v, kn, "motor_rps");
    if (st) return st;
    static const char *const names[] = {"min", "max"};
    double x[2] = {NAN, NAN};
    seen_keys seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(v, &it))) {
        struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
        char key[32];
        if ((st = get_key(c, k, key, sizeof key)) || (st = check_dup(c, &seen, key, k))) return st;
        int i = !strcmp(key, "min") ? 0 : !strcmp(key, "max") ? 1 : -1;
        if (i < 0) return unknown_key(c, k, key, "motor_rps.", names, 2);
        if ((st = get_number(c, val, key, &x[i]))) return st;
        if (!(x[i] > 0 && x[i] <= 1000)) return err_at(c, val, SW_ERR_RANGE, "motor_rps.%s = %g: give (0, 1000]", key, x[i]);
    }
    if (isnan(x[0]) || isnan(x[1])) return err_at(c, v, SW_ERR_PARSE, "motor_rps: give both min and max");
    if (x[1] < x[0]) return err_at(c, v, SW_ERR_RANGE, "motor_rps: min %g is above max %g", x[0], x[1]);
    s->rps_min[t] = x[0];
    s->rps_max[t] = x[1];
    return SW_OK;
}

static int parse_terrain_item(const ctx *c, sw_holes_problem *s, struct fy_node *item)
{
    if (s->n_terrains >= SW_HOLES_MAX_TERRAINS)
        return err_at(c, item, SW_ERR_LIMIT, "terrains: at most %d", SW_HOLES_MAX_TERRAINS);
    int t = s->n_terrains, st;
    char name[1024];
    double weight = 1.0;
    struct fy_node *at = item;
    s->rps_min[t] = s->rps_max[t] = NAN;
    if (item && fy_node_get_type(item) == FYNT_MAPPING) {
        static const char *const names[] = {"terrain", "weight", "motor_rps"};
        struct fy_node *tn = NULL;
        seen_keys seen = {.n = 0};
        void *it = NULL;
        struct fy_node_pair *p;
        while ((p = fy_node_mapping_iterate(item, &it))) {
            struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
            char key[64];
            if ((st = get_key(c, k, key, sizeof key)) || (st = check_dup(c, &seen, key, k))) return st;
            if (!strcmp(key, "terrain")) {
                if ((st = get_string(c, val, "terrain", name, sizeof name))) return st;
                tn = val;
            } else if (!strcmp(key, "weight")) {
                if ((st = get_number(c, val, "weight", &weight))) return st;
                if (!(weight > 0)) return err_at(c, val, SW_ERR_RANGE, "weight = %g: must be > 0", weight);
            } else if (!strcmp(key, "motor_rps")) {
                if ((st = parse_motor_range(c, s, t, val, k))) return st;
            } else {
                return unknown_key(c, k, key, "terrains[].", names, 3);
            }
        }
        if (!tn) return err_at(c, item, SW_ERR_PARSE, "terrains: give 'terrain: NAME|FILE' (and optionally 'weight:', 'motor_rps:')");
        at = tn;
    } else if ((st = get_string(c, item, "terrain", name, sizeof name))) {
        return st;
    }
    if ((st = read_terrain_named(c, &s->terrains[t], name, at, s->terrains, t))) return st;
    s->weights[t] = weight;
    s->n_terrains++;
    return SW_OK;
}

static int parse_terrains(const ctx *c, sw_holes_problem *s, struct fy_node *v, int single)
{
    s->n_terrains = 0;
    if (single) return parse_terrain_item(c, s, v);
    if (!v || fy_node_get_type(v) != FYNT_SEQUENCE || fy_node_sequence_item_count(v) < 1)
        return err_at(c, v, SW_ERR_PARSE, "terrains: expected a sequence of names or files (or {terrain: X, weight: W, "
                                          "motor_rps: {min: A, max: B}})");
    void *it = NULL;
    struct fy_node *item;
    int st;
    while ((item = fy_node_sequence_iterate(v, &it)))
        if ((st = parse_terrain_item(c, s, item))) return st;
    return SW_OK;
}

/* A mapping of numbers: keys[i] into out[i] (left alone when not given). */
static int parse_numbers(const ctx *c, struct fy_node *v, struct fy_node *kn, const char *what,
                         const char *const *keys, int n, double *out)
{
    int st = want_mapping(c, v, kn, what);
    if (st) return st;
    seen_keys seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(v, &it))) {
        struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
        char key[64], where[80];
        if ((st = get_key(c, k, key, sizeof key)) || (st = check_dup(c, &seen, key, k))) return st;
        int i = 0;
        while (i < n && strcmp(key, keys[i])) i++;
        snprintf(where, sizeof where, "%s.", what);
        if (i == n) return unknown_key(c, k, key, where, keys, (size_t)n);
        if ((st = get_number(c, val, key, &out[i]))) return st;
    }
    return SW_OK;
}

/* One piece: the top-level keys in the order they depend on each other
 * (the design before `set`, both before the terrains), each a few lines. */
static int from_root(const ctx *c, sw_holes_problem *s, struct fy_node *root, int *name_given)
{
    struct fy_node *nodes[NTOP] = {0}, *keys[NTOP] = {0};
    seen_keys seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    int st;
    if ((st = want_mapping(c, root, root, "a hole-set problem"))) return st;
    while ((p = fy_node_mapping_iterate(root, &it))) {
        struct fy_node *k = fy_node_pair_key(p);
        char key[64];
        if ((st = get_key(c, k, key, sizeof key))) return st;
        int idx = -1;
        for (size_t i = 0; i < NTOP; i++)
            if (!strcmp(key, top_keys[i])) idx = (int)i;
        if (idx < 0) {
            if (sw_design_key_find(key) || strchr(key, '.'))
                return err_at(c, k, SW_ERR_PARSE, "unknown key '%s' (design values go under 'set:' or into the design file)", key);
            return unknown_key(c, k, key, "", top_keys, NTOP);
        }
        if ((st = check_dup(c, &seen, key, k))) return st;
        nodes[idx] = fy_node_pair_value(p);
        keys[idx] = k;
    }
    enum { I_NAME, I_DESIGN, I_SET, I_TERRAINS, I_TERRAIN, I_K, I_OBJ, I_GRID, I_MOTOR, I_REFINE, I_THREADS };
    if (keys[I_NAME]) {
        if ((st = get_string(c, nodes[I_NAME], "name", s->name, sizeof s->name))) return st;
        if (!s->name[0] || strpbrk(s->name, "/\\:*?\"<>|") || !strcmp(s->name, ".") || !strcmp(s->name, ".."))
            return err_at(c, nodes[I_NAME], SW_ERR_PARSE, "name '%s' is not usable as a folder name", s->name);
        *name_given = 1;
    }
    if (keys[I_DESIGN]) {
        char rel[1024], path[2048];
        if ((st = get_string(c, nodes[I_DESIGN], "design", rel, sizeof rel))) return st;
        resolve_path(c, rel, path, sizeof path);
        if ((st = sw_design_load(&s->base, path))) return prefix_at(c, nodes[I_DESIGN], st, "design");
    }
    if (keys[I_SET] && (st = parse_set(c, s, nodes[I_SET], keys[I_SET]))) return st;
    if (keys[I_TERRAINS] && keys[I_TERRAIN])
        return err_at(c, keys[I_TERRAIN], SW_ERR_PARSE, "give either terrain or terrains, not both");
    if (keys[I_TERRAINS] && (st = parse_terrains(c, s, nodes[I_TERRAINS], 0))) return st;
    if (keys[I_TERRAIN] && (st = parse_terrains(c, s, nodes[I_TERRAIN], 1))) return st;
    long n;
    if (keys[I_K]) {
        if ((st = get_int(c, nodes[I_K], "k", 1, SW_HOLES_MAX_K, &n))) return st;
        s->k = (int)n;
    }
    if (keys[I_OBJ]) {
        char o[32];
        if ((st = get_string(c, nodes[I_OBJ], "objective", o, sizeof o))) return st;
        if ((st = sw_holes_objective_from_str(o, &s->objective))) return prefix_at(c, nodes[I_OBJ], st, NULL);
    }
    if (keys[I_GRID]) {
        static const char *const gk[] = {"step_deg", "slope_min_deg", "slope_max_deg"};
        double g[3] = {s->step_deg, s->slope_min_deg, s->slope_max_deg};
        if ((st = parse_numbers(c, nodes[I_GRID], keys[I_GRID], "grid", gk, 3, g))) return st;
        s->step_deg = g[0], s->slope_min_deg = g[1], s->slope_max_deg = g[2];
    }
    if (keys[I_MOTOR]) {
        static const char *const mk[] = {"samples", "iterations"};
        double m[2] = {s->rps_samples, s->rps_iterations};
        if ((st = parse_numbers(c, nodes[I_MOTOR], keys[I_MOTOR], "motor", mk, 2, m))) return st;
        if (m[0] != floor(m[0]) || m[1] != floor(m[1]))
            return err_at(c, nodes[I_MOTOR], SW_ERR_RANGE, "motor: samples and iterations are whole numbers");
        s->rps_samples = (int)m[0], s->rps_iterations = (int)m[1];
    }
    if (keys[I_REFINE]) {
        char b[16];
        if ((st = get_string(c, nodes[I_REFINE], "refine", b, sizeof b))) return st;
        if (!strcmp(b, "true")) s->refine = 1;
        else if (!strcmp(b, "false")) s->refine = 0;
        else return err_at(c, nodes[I_REFINE], SW_ERR_PARSE, "refine: '%s' is not true or false", b);
    }
    if (keys[I_THREADS]) {
        if ((st = get_int(c, nodes[I_THREADS], "threads", 0, 4096, &n))) return st;
        s->threads = (int)n;
    }
    return SW_OK;
}

int sw_holes_problem_load_string(sw_holes_problem *out, const char *text, size_t len, const char *name,
                                 const char *base_dir)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_holes_problem_load_string: out is NULL");
    ctx c = {name ? name : "<string>", base_dir, NULL};
    int st = check_text(c.file, text, len, "problem file");
    if (st) return st;
    sw_holes_problem *s = sw__malloc(sizeof *s);
    if (!s) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    sw_holes_problem_init(s);
    sw__yaml_doc y;
    struct fy_node *root;
    st = sw__yaml_open(&y, text, len, c.file, "hole-set problem", &root);
    if (st) goto cleanup;
    int name_given = 0;
    if ((st = from_root(&c, s, root, &name_given))) goto cleanup;
    if (!name_given) name_from_path(s->name, sizeof s->name, name);
    if ((st = sw_holes_problem_validate(s))) {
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

int sw_holes_problem_load(sw_holes_problem *out, const char *path)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_holes_problem_load: out is NULL");
    if (!path || !*path) return sw__seterr(SW_ERR_INVALID, "no problem file given");
    char *buf;
    size_t n;
    int st = sw__read_text_file(path, "hole-set problem", &buf, &n);
    if (st) return st;
    char dir[2048];
    folder_of(dir, sizeof dir, path);
    st = sw_holes_problem_load_string(out, buf, n, path, dir[0] ? dir : NULL);
    free(buf);
    return st;
}
