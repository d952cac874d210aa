/* What the two halves of the optimization-problem file loader share (not
 * installed): problem_file.c reads the problem (sw_problem_load) and
 * cases_file.c the case-study generators of its "cases:" section
 * (sw_study_load_cases).  The position context and the small readers over
 * base/yaml.h, as static functions (both halves use every one), so each
 * keeps them private; every message is "file:line:column: message". */
#ifndef SIDEWIND_OPTIMIZE_READER_H
#define SIDEWIND_OPTIMIZE_READER_H

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

#include <libfyaml.h>

#include "base/internal.h"
#include "base/yaml.h"
#include "model/files.h"
#include "sidewind/io.h"
#include "sidewind/optimize.h"
#include "sidewind/study.h"

/* ---- positions and messages ------------------------------------------------- */

typedef struct ctx {
    const char *file;
    const char *base_dir;
    struct fy_node *at; /* the node of the last error, for the caller */
} ctx;

static int SW_PRINTF(4, 5) err_at(const ctx *c, struct fy_node *n, int status, const char *fmt, ...)
{
    char msg[900];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return sw__yaml_err(c->file, n, status, "%s", msg);
}

/* The current library message, placed at node n, with its status (a
 * design that cannot be read is an input error already; running out of
 * memory stays what it is). */
static int prefix_at(const ctx *c, struct fy_node *n, int status, const char *what)
{
    char msg[1000];
    snprintf(msg, sizeof msg, "%s", sw_errmsg());
    return err_at(c, n, status, "%s%s%s", what ? what : "", what ? ": " : "", msg);
}

/* ---- scalars ------------------------------------------------------------------ */


static int is_scalar(struct fy_node *n) { return n && fy_node_get_type(n) == FYNT_SCALAR && !fy_node_is_alias(n); }

/* Numbers and strings as in every input file (base/yaml.h). */
static int get_number(const ctx *c, struct fy_node *n, const char *key, double *out)
{
    return sw__yaml_number(c->file, n, key, out);
}

static int get_int(const ctx *c, struct fy_node *n, const char *key, double lo, double hi, long *out)
{
    double v;
    int st = get_number(c, n, key, &v);
    if (st) return st;
    if (v != floor(v)) return err_at(c, n, SW_ERR_RANGE, "%s = %g: must be a whole number", key, v);
    if (v < lo || v > hi) return err_at(c, n, SW_ERR_RANGE, "%s = %g is out of range [%g, %g]", key, v, lo, hi);
    *out = (long)v;
    return SW_OK;
}

static int get_string(const ctx *c, struct fy_node *n, const char *key, char *out, size_t cap)
{
    return sw__yaml_string(c->file, n, key, out, cap);
}

static int get_key(const ctx *c, struct fy_node *k, char *buf, size_t cap)
{
    if (!is_scalar(k)) return err_at(c, k, SW_ERR_PARSE, "keys must be plain names");
    size_t len = 0;
    const char *t = fy_node_get_scalar(k, &len);
    if (!t) t = "";
    if (len >= cap) return err_at(c, k, SW_ERR_PARSE, "key of %zu characters is too long", len);
    memcpy(buf, t, len);
    buf[len] = '\0';
    if (strlen(buf) != len) return err_at(c, k, SW_ERR_PARSE, "key holds a NUL character");
    return SW_OK;
}

static int want_mapping(const ctx *c, struct fy_node *v, struct fy_node *kn, const char *key)
{
    if (v && fy_node_get_type(v) == FYNT_MAPPING) return SW_OK;
    char what[96];
    sw__yaml_describe(v, what, sizeof what);
    return err_at(c, v ? v : kn, SW_ERR_PARSE, "%s must be a mapping, got %s", key, what);
}

/* Keys of one mapping seen so far, to report duplicates with both places. */
typedef sw__yaml_seen seen_keys;

static int check_dup(const ctx *c, seen_keys *s, const char *key, struct fy_node *k)
{
    return sw__yaml_check_dup(c->file, s, key, k);
}

/* A path relative to the study file's folder (absolute paths stay). */
static void resolve_path(const ctx *c, const char *p, char *out, size_t cap)
{
    if (p[0] == '/' || !c->base_dir || !c->base_dir[0]) snprintf(out, cap, "%s", p);
    else snprintf(out, cap, "%s/%s", c->base_dir, p);
}


static int unknown_key(const ctx *c, struct fy_node *kn, const char *key, const char *where, const char *const *names,
                       size_t n)
{
    const char *s = sw__suggest_among(key, names, n);
    if (s) return err_at(c, kn, SW_ERR_PARSE, "unknown key '%s%s' (did you mean '%s'?)", where, key, s);
    char list[600];
    size_t u = 0;
    list[0] = '\0';
    for (size_t i = 0; i < n && u < sizeof list; i++) u += (size_t)snprintf(list + u, sizeof list - u, " %s", names[i]);
    return err_at(c, kn, SW_ERR_PARSE, "unknown key '%s%s' (known keys:%s)", where, key, list);
}

/* algorithm / local_algorithm: the name checked here, so that a bad one
 * points at its line (problem_file.c). */
int sw__pf_parse_algorithm(const ctx *c, const sw_problem *s, struct fy_node *v, const char *key, char *out, size_t cap);
/* The "cases:" section into out (cases_file.c). */
int sw__pf_parse_cases(const ctx *c, const sw_problem *s, sw_study_cases *out, struct fy_node *v, struct fy_node *kn);


/* ---- what every problem file's loader does (problem_file.c, holes_file.c) ---- */

/* The checks before YAML reads a file's text: its size, not empty, no NUL
 * byte, UTF-8 (libfyaml can hang on invalid UTF-8).  what: "study file". */
static inline int check_text(const char *file, const char *text, size_t len, const char *what)
{
    if (!text && len) return sw__seterr(SW_ERR_INVALID, "%s: no text given", file);
    if (len > SW_MAX_INPUT_BYTES)
        return sw__seterr(SW_ERR_IO, "%s: %s is larger than the limit of %zu bytes", file, what, SW_MAX_INPUT_BYTES);
    if (len == 0 || sw__yaml_blank(text, len)) return sw__seterr(SW_ERR_PARSE, "%s: the %s is empty", file, what);
    if (memchr(text, '\0', len)) return sw__seterr(SW_ERR_PARSE, "%s: the file holds a NUL byte (not text)", file);
    return sw__check_utf8(file, text, len);
}

/* The name of a problem that gives none: its file's name without folder
 * and extension, when that is usable as a folder name (else out stays). */
static inline void name_from_path(char *out, size_t cap, const char *path)
{
    if (!path) return;
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    const char *dot = strrchr(b, '.');
    size_t n = dot && dot != b ? (size_t)(dot - b) : strlen(b);
    if (n > 0 && n < cap && !strpbrk(b, "\\:*?\"<>|")) {
        memcpy(out, b, n);
        out[n] = '\0';
    }
}

/* path's folder into dir ("" for none, "/" for the root). */
static inline void folder_of(char *dir, size_t cap, const char *path)
{
    const char *slash = strrchr(path, '/');
    if (slash == path) snprintf(dir, cap, "/");
    else if (slash) snprintf(dir, cap, "%.*s", (int)(slash - path), path);
    else dir[0] = '\0';
}

/* set: {KEY: VALUE, ...} onto design d: numeric design keys (did-you-mean
 * for others), mass_g: auto (each evaluated design weighed). */
static inline int read_design_set(const ctx *c, sw_design *d, struct fy_node *v, struct fy_node *kn)
{
    int st = want_mapping(c, v, kn, "set");
    if (st) return st;
    seen_keys seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(v, &it))) {
        struct fy_node *k = fy_node_pair_key(p), *val = fy_node_pair_value(p);
        char key[SW_OPT_KEY_MAX];
        if ((st = get_key(c, k, key, sizeof key)) || (st = check_dup(c, &seen, key, k))) return st;
        const sw_key_info *ki = sw_design_key_find(key);
        if (!ki || !(ki->type == SW_KEY_NUMBER || ki->type == SW_KEY_INTEGER)) {
            const char *sg = sw_design_key_suggest(key);
            if (ki) return err_at(c, k, SW_ERR_PARSE, "'%s' is not a numeric design key", key);
            return err_at(c, k, SW_ERR_PARSE, "unknown design key '%s'%s%s%s", key, sg ? " (did you mean '" : "",
                          sg ? sg : "", sg ? "'?)" : "");
        }
        size_t len = 0;
        const char *txt = is_scalar(val) ? fy_node_get_scalar(val, &len) : NULL;
        if (!strcmp(key, "mass_g") && txt && len == 4 && !memcmp(txt, "auto", 4)) {
            d->mass_auto = 1; /* each evaluated design weighed (sw_problem_design) */
            continue;
        }
        double x;
        if ((st = get_number(c, val, key, &x))) return st;
        if ((st = sw_design_set(d, key, x))) return prefix_at(c, val, st, "set");
    }
    return SW_OK;
}

/* Terrain `name` (a preset, else a file relative to the problem file) into
 * *t, at node `at` for messages; not one of the n terrains before it. */
static inline int read_terrain_named(const ctx *c, sw_terrain *t, const char *name, struct fy_node *at,
                                     const sw_terrain *before, int n)
{
    int st;
    if (sw_terrain_preset(t, name) != SW_OK) {
        char path[2048];
        resolve_path(c, name, path, sizeof path);
        struct stat sb;
        if (stat(path, &sb) != 0) { /* a typo of a preset gets a did-you-mean */
            const char *s = sw__terrain_preset_suggest(name);
            return err_at(c, at, SW_ERR_INVALID, "terrain '%s' is neither a preset (glass-beads-1mm, poppy-seeds-lp, "
                                                 "poppy-seeds-cp) nor a file (%s)%s%s%s", name, path,
                          s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
        }
        if ((st = sw_terrain_load(t, path))) return prefix_at(c, at, st, "terrain");
    }
    for (int i = 0; i < n; i++)
        if (!strcmp(before[i].name, t->name)) return err_at(c, at, SW_ERR_INVALID, "terrain '%s' is given twice", t->name);
    return SW_OK;
}

#endif
