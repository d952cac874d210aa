/* Design and terrain files: YAML 1.2 (JSON accepted) through libfyaml
 * (SPEC §7).
 *
 * libfyaml gives the syntax (its diagnostics are collected, never printed);
 * the checks of types, keys and values are ours: numbers must be plain
 * decimal scalars (no quotes, booleans, null, .nan/.inf or trailing junk),
 * every key must be known (with a "did you mean"), no key may be repeated.
 * Messages are "file:line:column: message" with the full dotted key. */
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
#include "sidewind/io.h"

#define NCM3 1e6 /* N/cm^3 -> N/m^3 */
#define MAX_SECTIONS 16

/* Names become output folder names: no path separators, nothing a file
 * system refuses, not "." or "..", no surrounding blanks. */
static const char *name_problem(const char *s)
{
    size_t n = strlen(s);
    if (n == 0) return "is empty";
    if (!strcmp(s, ".") || !strcmp(s, "..")) return "may not be '.' or '..'";
    if (s[0] == ' ' || s[n - 1] == ' ') return "may not start or end with a blank";
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c < 0x20 || c == 0x7F || strchr("/\\:*?\"<>|", c))
            return "may not hold control characters or any of / \\ : * ? \" < > |";
    }
    return NULL;
}

static int get_name(const char *file, struct fy_node *n, const char *key, char *out, size_t cap)
{
    char buf[256];
    int st = sw__yaml_string(file, n, key, buf, cap < sizeof buf ? cap : sizeof buf);
    if (st) return st;
    const char *p = name_problem(buf);
    if (p) return sw__yaml_err(file, n, SW_ERR_PARSE, "%s '%s' %s (names are used for output folders)", key, buf, p);
    memcpy(out, buf, strlen(buf) + 1); /* sw__yaml_string kept it below cap */
    return SW_OK;
}

/* The file name without folder and extension into out, if it makes a valid
 * name that fits (else out is left alone). */
static void stem_name(const char *path, char *out, size_t cap)
{
    if (!path) return;
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    size_t n = strlen(b);
    const char *dot = strrchr(b, '.');
    if (dot && dot != b) n = (size_t)(dot - b);
    if (n == 0 || n >= cap) return;
    char tmp[256];
    if (n >= sizeof tmp) return;
    memcpy(tmp, b, n);
    tmp[n] = '\0';
    if (name_problem(tmp)) return;
    memcpy(out, tmp, n + 1);
}

/* A known key that is `key` with its unit left out ("zeta" ->
 * "zeta_N_per_cm3", "rod.length" -> "rod.length_mm"), else the closest by
 * edit distance. */
static const char *suggest_key(const char *key, const char *const *names, size_t n)
{
    size_t kl = strlen(key);
    for (size_t i = 0; i < n; i++)
        if (kl > 0 && !strncmp(names[i], key, kl) && names[i][kl] == '_') return names[i];
    const char *s = sw__suggest_among(key, names, n);
    /* a far shorter name is no suggestion ("rod" -> "C") */
    if (s && 2 * strlen(s) < kl) s = NULL;
    return s;
}

/* Keys of the other kind of file, to say "is this a terrain file?". */
static int is_terrain_word(const char *k)
{
    return !strcmp(k, "zeta_N_per_cm3") || !strcmp(k, "coefficients") || !strcmp(k, "source") || !strcmp(k, "dh_mode") ||
           !strcmp(k, "dh_k") || !strcmp(k, "rho_c_kg_per_m3") || !strcmp(k, "gamma0_deg");
}

static int is_design_word(const char *k)
{
    if (sw_design_key_find(k)) return strcmp(k, "name") != 0;
    size_t kl = strlen(k);
    for (size_t i = 0; i < sw_design_key_count(); i++) {
        const char *d = sw_design_key(i)->key;
        if (!strncmp(d, k, kl) && d[kl] == '.') return 1;
    }
    return 0;
}

/* A number (sw__yaml_number) within its range, in file units; the message as in
 * design.c. */
static int get_number_in(const char *file, struct fy_node *n, const char *key, double lo, double hi, int lo_open,
                         int hi_open, const char *help, double *out)
{
    double v;
    int st = sw__yaml_number(file, n, key, &v);
    if (st) return st;
    int lo_bad = lo_open ? !(v > lo) : !(v >= lo);
    int hi_bad = hi_open ? !(v < hi) : !(v <= hi);
    if (lo_bad || hi_bad)
        return sw__yaml_err(file, n, SW_ERR_RANGE, "%s = %g is out of range %c%g, %g%c (%s)", key, v,
                        lo_open ? '(' : '[', lo, hi, hi_open ? ')' : ']', help);
    *out = v;
    return SW_OK;
}

/* ---- designs ------------------------------------------------------------- */

typedef struct {
    const char *name[MAX_SECTIONS];
    size_t len[MAX_SECTIONS];
    int n;
} section_list;

int sw_design_key_starts_section(size_t i, size_t *section_len)
{
    const sw_key_info *k = sw_design_key(i);
    const char *dot = k ? strchr(k->key, '.') : NULL;
    size_t sl = dot ? (size_t)(dot - k->key) : 0;
    if (section_len) *section_len = sl;
    if (!sl) return 0;
    for (size_t j = 0; j < i; j++) {
        const char *kj = sw_design_key(j)->key;
        if (!strncmp(kj, k->key, sl) && kj[sl] == '.') return 0;
    }
    return 1;
}

static void design_sections(section_list *s)
{
    s->n = 0;
    for (size_t i = 0; i < sw_design_key_count() && s->n < MAX_SECTIONS; i++) {
        size_t l;
        if (!sw_design_key_starts_section(i, &l)) continue;
        s->name[s->n] = sw_design_key(i)->key;
        s->len[s->n] = l;
        s->n++;
    }
}

static int design_slopes(const char *file, sw_design *d, const sw_key_info *k, struct fy_node *v)
{
    if (!v || fy_node_get_type(v) != FYNT_SEQUENCE)
        return sw__yaml_expected(file, v, k->key, "a sequence of angles such as [0, 7.5, 15]", "");
    int count = fy_node_sequence_item_count(v);
    if (count < 1)
        return sw__yaml_err(file, v, SW_ERR_RANGE, "%s: no holes given; give 1 to %d angles", k->key,
                        SW_MAX_SLOPE_HOLES);
    if (count > SW_MAX_SLOPE_HOLES)
        return sw__yaml_err(file, v, SW_ERR_LIMIT, "%s: %d holes, at most %d", k->key, count, SW_MAX_SLOPE_HOLES);
    double vals[SW_MAX_SLOPE_HOLES];
    void *it = NULL;
    struct fy_node *item;
    int i = 0;
    while ((item = fy_node_sequence_iterate(v, &it)) && i < SW_MAX_SLOPE_HOLES) {
        char ik[128];
        snprintf(ik, sizeof ik, "%s[%d]", k->key, i);
        double x = 0;
        int st = get_number_in(file, item, ik, k->min, k->max, k->min_open, k->max_open, k->help, &x);
        if (st) return st;
        if (i > 0 && !(x > vals[i - 1]))
            return sw__yaml_err(file, item, SW_ERR_RANGE, "%s must be strictly ascending: %g after %g", k->key, x,
                            vals[i - 1]);
        vals[i++] = x;
    }
    d->n_slope_holes = i;
    for (int j = 0; j < SW_MAX_SLOPE_HOLES; j++) d->slope_holes[j] = j < i ? vals[j] * k->scale : 0.0;
    return SW_OK;
}

static int design_value(const char *file, sw_design *d, const sw_key_info *k, struct fy_node *v)
{
    switch (k->type) {
    case SW_KEY_STRING:
        if (!strcmp(k->key, "name")) return get_name(file, v, k->key, d->name, sizeof d->name);
        return sw__yaml_err(file, v, SW_ERR_INTERNAL, "%s: no reader for this string key", k->key);
    case SW_KEY_LIST:
        if (!strcmp(k->key, "anchor.slope_holes_deg")) return design_slopes(file, d, k, v);
        return sw__yaml_err(file, v, SW_ERR_INTERNAL, "%s: no reader for this list key", k->key);
    case SW_KEY_NUMBER:
    case SW_KEY_INTEGER: {
        double x;
        if (!strcmp(k->key, "mass_g") && fy_node_is_scalar(v) && fy_node_get_style(v) == FYNS_PLAIN) {
            size_t tl;
            const char *tx = fy_node_get_scalar(v, &tl);
            if (tx && tl == 4 && !memcmp(tx, "auto", 4)) {
                d->mass_auto = 1; /* resolved after validation */
                return SW_OK;
            }
        }
        int st = sw__yaml_number(file, v, k->key, &x);
        if (st) return st;
        if (k->type == SW_KEY_INTEGER && x != floor(x))
            return sw__yaml_err(file, v, SW_ERR_RANGE, "%s = %g: must be a whole number", k->key, x);
        st = sw_design_set(d, k->key, x);
        if (st) return sw__yaml_prefix_err(file, v, st == SW_ERR_INVALID ? SW_ERR_PARSE : st);
        return SW_OK;
    }
    }
    return sw__yaml_err(file, v, SW_ERR_INTERNAL, "%s: unknown key type", k->key);
}

/* "did you mean" tail for an unknown key, or the list of known keys. */
static void design_hint(char *buf, size_t cap, const char *full, const char *section, size_t seclen,
                        const section_list *secs)
{
    const char *s = NULL;
    char secnames[MAX_SECTIONS][32];
    if (section) {
        const char *names[64];
        size_t n = 0;
        for (size_t i = 0; i < sw_design_key_count() && n < 64; i++) names[n++] = sw_design_key(i)->key;
        s = suggest_key(full, names, n);
    } else {
        const char *names[64];
        size_t n = 0;
        for (int i = 0; i < secs->n && n < 64; i++) {
            snprintf(secnames[i], sizeof secnames[i], "%.*s", (int)secs->len[i], secs->name[i]);
            names[n++] = secnames[i];
        }
        for (size_t i = 0; i < sw_design_key_count() && n < 64; i++) names[n++] = sw_design_key(i)->key;
        s = suggest_key(full, names, n);
    }
    if (s) {
        snprintf(buf, cap, " (did you mean '%s'?)", s);
        return;
    }
    /* no close key: list what is allowed here */
    size_t used = (size_t)snprintf(buf, cap, " (known keys here:");
    for (size_t i = 0; i < sw_design_key_count() && used < cap; i++) {
        const char *k = sw_design_key(i)->key;
        const char *dot = strchr(k, '.');
        const char *shown = NULL;
        if (section) {
            if (dot && (size_t)(dot - k) == seclen && !strncmp(k, section, seclen)) shown = dot + 1;
        } else if (!dot) {
            shown = k;
        }
        if (shown) used += (size_t)snprintf(buf + used, cap - used, " %s", shown);
    }
    if (!section)
        for (int i = 0; i < secs->n && used < cap; i++)
            used += (size_t)snprintf(buf + used, cap - used, " %.*s:", (int)secs->len[i], secs->name[i]);
    if (used < cap) snprintf(buf + used, cap - used, ")");
}

static int design_from_root(sw_design *d, const char *file, struct fy_node *root, int *name_given)
{
    section_list secs;
    design_sections(&secs);
    sw__yaml_seen top;
    top.n = 0;
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(root, &it))) {
        struct fy_node *kn = fy_node_pair_key(p), *v = fy_node_pair_value(p);
        char key[96];
        int st = sw__yaml_key(file, kn, NULL, &top, key, sizeof key);
        if (st) return st;
        int sec = -1;
        for (int i = 0; i < secs.n; i++)
            if (strlen(key) == secs.len[i] && !strncmp(key, secs.name[i], secs.len[i])) sec = i;
        const sw_key_info *k = sec < 0 ? sw_design_key_find(key) : NULL;
        if (sec < 0 && (!k || strchr(key, '.'))) {
            char hint[512];
            if (k) /* a dotted key at the top */
                return sw__yaml_err(file, kn, SW_ERR_PARSE,
                                "key '%s' must be nested under its section ('%.*s:' then '%s:')", key,
                                (int)(strchr(key, '.') - key), key, strchr(key, '.') + 1);
            if (is_terrain_word(key))
                return sw__yaml_err(file, kn, SW_ERR_PARSE, "unknown key '%s' (a terrain key: is this a terrain file?)",
                                key);
            design_hint(hint, sizeof hint, key, NULL, 0, &secs);
            return sw__yaml_err(file, kn, SW_ERR_PARSE, "unknown key '%s'%s", key, hint);
        }
        if (k) {
            st = design_value(file, d, k, v);
            if (st) return st;
            if (!strcmp(k->key, "name")) *name_given = 1;
            continue;
        }
        /* a section */
        if (!v || fy_node_get_type(v) != FYNT_MAPPING) {
            char what[96];
            sw__yaml_describe(v, what, sizeof what);
            return sw__yaml_err(file, v ? v : kn, SW_ERR_PARSE, "section '%s' must be a mapping of its keys, got %s",
                            key, what);
        }
        sw__yaml_seen inner;
        inner.n = 0;
        void *it2 = NULL;
        struct fy_node_pair *p2;
        while ((p2 = fy_node_mapping_iterate(v, &it2))) {
            struct fy_node *kn2 = fy_node_pair_key(p2), *v2 = fy_node_pair_value(p2);
            char full[200];
            st = sw__yaml_key(file, kn2, key, &inner, full, sizeof full);
            if (st) return st;
            const sw_key_info *k2 = sw_design_key_find(full);
            if (!k2) {
                char hint[512];
                design_hint(hint, sizeof hint, full, secs.name[sec], secs.len[sec], &secs);
                return sw__yaml_err(file, kn2, SW_ERR_PARSE, "unknown key '%s'%s", full, hint);
            }
            st = design_value(file, d, k2, v2);
            if (st) return st;
        }
    }
    return SW_OK;
}

int sw_design_load_string(sw_design *out, const char *text, size_t len, const char *name)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_design_load_string: out is NULL");
    const char *file = name ? name : "<string>";
    sw_design d;
    sw_design_default(&d);
    sw__yaml_doc y;
    struct fy_node *root;
    int st = sw__yaml_open(&y, text, len, file, "design", &root);
    if (st) return st;
    int name_given = 0;
    st = design_from_root(&d, file, root, &name_given);
    sw__yaml_close(&y);
    if (st) return st;
    if (!name_given) stem_name(name, d.name, sizeof d.name);
    st = sw_design_validate(&d);
    if (st) return sw__yaml_prefix_err(file, NULL, st);
    /* mass_g: auto stays d.mass_auto: the mass of the printed parts is the
     * parts subsystem's to compute, by whoever evaluates the design
     * (sw_parts_resolve_mass(), include/sidewind/parts.h). */
    *out = d;
    return SW_OK;
}

int sw_design_load(sw_design *out, const char *path)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_design_load: out is NULL");
    char *text;
    size_t len;
    int st = sw__read_text_file(path, "design", &text, &len);
    if (st) return st;
    st = sw_design_load_string(out, text, len, path);
    free(text);
    return st;
}

/* ---- terrains ------------------------------------------------------------ */

enum { T_NAME, T_SOURCE, T_NUM, T_ZETA, T_DHMODE, T_COEFS, T_OPTNUM /* written only when finite */ };

typedef struct {
    const char *key;
    int kind;
    size_t offset;
    double scale, min, max;
    int min_open, max_open;
    const char *help;
} terrain_key;

#define TF(field) offsetof(sw_terrain, field)

/* Ranges as in sw_terrain_validate(). */
static const terrain_key tkeys[] = {
    {"name", T_NAME, TF(name), 1, 0, 0, 0, 0, "terrain name"},
    {"source", T_SOURCE, TF(source), 1, 0, 0, 0, 0, "where the values come from"},
    {"zeta_N_per_cm3", T_ZETA, TF(zeta), NCM3, 0, 1e4, 1, 0, "scaling of the generic coefficients, N/cm^3"},
    {"coefficients", T_COEFS, TF(coef), NCM3, -1e4, 1e4, 0, 0, "the terrain's own coefficient, N/cm^3"},
    {"C", T_NUM, TF(C), 1, 0, 1e3, 0, 0, "DRFM f2 constant"},
    {"gamma0_deg", T_NUM, TF(gamma0), SW_DEG, 0, 90, 1, 1, "DRFM f2 angle gamma0, deg"},
    {"lambda", T_NUM, TF(lambda), 1, 0, 100, 0, 0, "speed-correction factor"},
    {"rho_c_kg_per_m3", T_NUM, TF(rho_c), 1, 0, 1e5, 0, 0, "critical bulk density, kg/m^3"},
    {"dh_k", T_NUM, TF(dh_k), 1, 0, 1e3, 0, 0, "k of the terrain correction dh = k v^2 / g"},
    {"dh_mode", T_DHMODE, TF(dh_mode), 1, 0, 0, 0, 0, "rear, front or off"},
    /* bed material for the MPM calibration (docs/mpm.md) */
    {"friction_angle_deg", T_NUM, TF(friction_angle), SW_DEG, 0, 60, 1, 1, "Drucker-Prager friction angle, deg"},
    {"youngs_modulus_MPa", T_NUM, TF(youngs_modulus), 1e6, 0, 1e6, 1, 0, "Young's modulus of the bed, MPa"},
    {"poisson_ratio", T_NUM, TF(poisson), 1, 0, 0.5, 0, 1, "Poisson ratio of the bed"},
    {"dh_k_residual_mm", T_OPTNUM, TF(dh_residual), 1e-3, 0, 1e3, 0, 0, "RMS residual of the MPM fit of dh_k, mm"},
    /* grazing faces (SPEC §3) */
    {"wall_friction_deg", T_NUM, TF(wall_friction), SW_DEG, 0, 60, 0, 1, "wall friction angle of a printed part on the bed, deg"},
    {"K0", T_OPTNUM, TF(K0), 1, 0, 3, 0, 0, "at-rest earth pressure coefficient (default 1 - sin(friction angle))"},
};
#define NTKEYS (sizeof tkeys / sizeof tkeys[0])

static int terrain_coefs(const char *file, sw_terrain *t, const terrain_key *tk, struct fy_node *v)
{
    if (!v || fy_node_get_type(v) != FYNT_MAPPING)
        return sw__yaml_expected(file, v, "coefficients",
                            "a mapping of all nine of A00 A10 B11 B01 Bm11 C11 C01 Cm11 D10 (N/cm^3)", "");
    double c[SW_NCOEF];
    int given[SW_NCOEF] = {0};
    sw__yaml_seen seen;
    seen.n = 0;
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(v, &it))) {
        struct fy_node *kn = fy_node_pair_key(p), *vn = fy_node_pair_value(p);
        char full[128];
        int st = sw__yaml_key(file, kn, "coefficients", &seen, full, sizeof full);
        if (st) return st;
        const char *leaf = full + strlen("coefficients.");
        int idx = -1;
        for (int i = 0; i < SW_NCOEF; i++)
            if (!strcmp(leaf, sw_coef_names[i])) idx = i;
        if (idx < 0) {
            /* "B-11" and "C-11" are written Bm11, Cm11 */
            char alt[sizeof full];
            snprintf(alt, sizeof alt, "%s", leaf);
            for (char *q = alt; *q; q++)
                if (*q == '-' || *q == '_') *q = 'm';
            const char *s = NULL;
            for (int i = 0; i < SW_NCOEF; i++)
                if (!strcmp(alt, sw_coef_names[i])) s = sw_coef_names[i];
            if (!s) s = sw__suggest_among(leaf, sw_coef_names, SW_NCOEF);
            if (s)
                return sw__yaml_err(file, kn, SW_ERR_PARSE, "unknown key '%s' (did you mean 'coefficients.%s'?)",
                                full, s);
            return sw__yaml_err(file, kn, SW_ERR_PARSE,
                            "unknown key '%s' (the coefficients are A00 A10 B11 B01 Bm11 C11 C01 Cm11 D10)", full);
        }
        double x;
        st = get_number_in(file, vn, full, tk->min, tk->max, tk->min_open, tk->max_open, tk->help, &x);
        if (st) return st;
        c[idx] = x;
        given[idx] = 1;
    }
    char missing[128] = "";
    size_t used = 0;
    for (int i = 0; i < SW_NCOEF; i++)
        if (!given[i]) used += (size_t)snprintf(missing + used, sizeof missing - used, " %s", sw_coef_names[i]);
    if (used)
        return sw__yaml_err(file, v, SW_ERR_PARSE, "coefficients: missing%s (give all nine, N/cm^3)", missing);
    for (int i = 0; i < SW_NCOEF; i++) t->coef[i] = c[i] * NCM3;
    t->zeta = 0.0;
    t->has_coefficients = 1;
    return SW_OK;
}

static int terrain_from_root(sw_terrain *t, const char *file, struct fy_node *root, int *name_given,
                             int *source_given)
{
    sw__yaml_seen seen;
    seen.n = 0;
    struct fy_node *zeta_node = NULL, *coef_node = NULL;
    double zeta = 0;
    void *it = NULL;
    struct fy_node_pair *p;
    while ((p = fy_node_mapping_iterate(root, &it))) {
        struct fy_node *kn = fy_node_pair_key(p), *v = fy_node_pair_value(p);
        char key[96];
        int st = sw__yaml_key(file, kn, NULL, &seen, key, sizeof key);
        if (st) return st;
        const terrain_key *tk = NULL;
        for (size_t i = 0; i < NTKEYS; i++)
            if (!strcmp(tkeys[i].key, key)) tk = &tkeys[i];
        if (!tk) {
            const char *names[NTKEYS + SW_NCOEF];
            size_t n = 0;
            for (size_t i = 0; i < NTKEYS; i++) names[n++] = tkeys[i].key;
            const char *s = suggest_key(key, names, n);
            int is_coef = 0;
            for (int i = 0; i < SW_NCOEF; i++)
                if (!strcmp(key, sw_coef_names[i])) is_coef = 1;
            if (is_coef)
                return sw__yaml_err(file, kn, SW_ERR_PARSE, "key '%s' belongs under 'coefficients:'", key);
            if (is_design_word(key))
                return sw__yaml_err(file, kn, SW_ERR_PARSE, "unknown key '%s' (a design key: is this a design file?)",
                                key);
            if (s) return sw__yaml_err(file, kn, SW_ERR_PARSE, "unknown key '%s' (did you mean '%s'?)", key, s);
            return sw__yaml_err(file, kn, SW_ERR_PARSE,
                            "unknown key '%s' (known keys: name source zeta_N_per_cm3 coefficients C gamma0_deg "
                            "lambda rho_c_kg_per_m3 dh_k dh_mode friction_angle_deg youngs_modulus_MPa "
                            "poisson_ratio dh_k_residual_mm wall_friction_deg K0)", key);
        }
        if ((tk->kind == T_ZETA && coef_node) || (tk->kind == T_COEFS && zeta_node)) {
            int l, c;
            sw__yaml_node_pos(coef_node ? coef_node : zeta_node, &l, &c);
            return sw__yaml_err(file, kn, SW_ERR_PARSE,
                            "give either zeta_N_per_cm3 (generic coefficients) or coefficients (own set), not "
                            "both ('%s' at line %d, column %d)", coef_node ? "coefficients" : "zeta_N_per_cm3",
                            l, c);
        }
        switch (tk->kind) {
        case T_NAME:
            st = get_name(file, v, key, t->name, sizeof t->name);
            *name_given = 1;
            break;
        case T_SOURCE:
            st = sw__yaml_string(file, v, key, t->source, sizeof t->source);
            *source_given = 1;
            break;
        case T_DHMODE: {
            char mode[32];
            st = sw__yaml_string(file, v, key, mode, sizeof mode);
            if (st == SW_ERR_LIMIT) st = sw__yaml_err(file, v, SW_ERR_PARSE, "dh_mode must be rear, front or off");
            if (st) break;
            sw_dh_mode m;
            if (sw_dh_mode_from_str(mode, &m)) {
                static const char *const modes[] = {"rear", "front", "off"};
                const char *s = sw__suggest_among(mode, modes, 3);
                st = sw__yaml_err(file, v, SW_ERR_PARSE, "dh_mode '%s' is not one of rear, front, off%s%s%s", mode,
                              s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
                break;
            }
            t->dh_mode = m;
            break;
        }
        case T_NUM:
        case T_OPTNUM: {
            double x;
            st = get_number_in(file, v, key, tk->min, tk->max, tk->min_open, tk->max_open, tk->help, &x);
            if (!st) *(double *)((char *)t + tk->offset) = x * tk->scale;
            break;
        }
        case T_ZETA:
            st = get_number_in(file, v, key, tk->min, tk->max, tk->min_open, tk->max_open, tk->help, &zeta);
            zeta_node = kn;
            break;
        case T_COEFS:
            coef_node = kn;
            st = terrain_coefs(file, t, tk, v);
            break;
        }
        if (st) return st;
    }
    if (zeta_node) sw_terrain_set_zeta(t, zeta * NCM3);
    return SW_OK;
}

int sw_terrain_load_string(sw_terrain *out, const char *text, size_t len, const char *name)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_terrain_load_string: out is NULL");
    const char *file = name ? name : "<string>";
    sw_terrain t;
    sw_terrain_default(&t);
    /* Coefficients of a zeta terrain are always zeta x generic, computed
     * by sw_terrain_set_zeta, so that files round-trip to the bit. */
    if (!t.has_coefficients) sw_terrain_set_zeta(&t, t.zeta);
    sw__yaml_doc y;
    struct fy_node *root;
    int st = sw__yaml_open(&y, text, len, file, "terrain", &root);
    if (st) return st;
    int name_given = 0, source_given = 0;
    st = terrain_from_root(&t, file, root, &name_given, &source_given);
    sw__yaml_close(&y);
    if (st) return st;
    if (!name_given) stem_name(name, t.name, sizeof t.name);
    if (!source_given)
        snprintf(t.source, sizeof t.source, "terrain file %.80s; keys not given there take glass-beads-1mm's values", file);
    st = sw_terrain_validate(&t);
    if (st) return sw__yaml_prefix_err(file, NULL, st);
    *out = t;
    return SW_OK;
}

int sw_terrain_load(sw_terrain *out, const char *path)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_terrain_load: out is NULL");
    char *text;
    size_t len;
    int st = sw__read_text_file(path, "terrain", &text, &len);
    if (st) return st;
    st = sw_terrain_load_string(out, text, len, path);
    free(text);
    return st;
}

int sw_terrain_resolve(sw_terrain *out, const char *s)
{
    if (!out || !s || !*s) return sw__seterr(SW_ERR_INVALID, "no terrain name or file given");
    if (sw_terrain_preset(out, s) == SW_OK) return SW_OK;
    struct stat sb;
    if (stat(s, &sb) == 0) return sw_terrain_load(out, s);
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", sw_errmsg());
    return sw__seterr(SW_ERR_INVALID, "%s and no such file", msg);
}

/* ---- writing ------------------------------------------------------------- */

/* Shortest of %.15g, %.16g, %.17g (of v0 or a neighbour a few ulps away)
 * whose value x satisfies ok(x): the file loads back to the same bits. */
typedef int (*exact_fn)(double x, const void *u);

static void fmt_exact(char *buf, size_t cap, double v0, exact_fn ok, const void *u)
{
    if (isnan(v0)) {
        snprintf(buf, cap, ".nan");
        return;
    }
    if (isinf(v0)) {
        snprintf(buf, cap, v0 > 0 ? ".inf" : "-.inf");
        return;
    }
    for (int prec = 15; prec <= 17; prec++) {
        for (int k = 0; k <= 8; k++) {
            /* v0, v0+1ulp, v0-1ulp, v0+2ulp, ... */
            double cand[2];
            int nc = 0;
            if (k == 0) cand[nc++] = v0;
            else {
                double up = v0, dn = v0;
                for (int j = 0; j < k; j++) {
                    up = nextafter(up, INFINITY);
                    dn = nextafter(dn, -INFINITY);
                }
                cand[nc++] = up;
                cand[nc++] = dn;
            }
            for (int j = 0; j < nc; j++) {
                snprintf(buf, cap, "%.*g", prec, cand[j]);
                double x = strtod(buf, NULL);
                if (ok(x, u)) return;
            }
        }
    }
    snprintf(buf, cap, "%.17g", v0);
}

typedef struct {
    const sw_design *d;
    const char *key;
} design_probe;

static int design_ok(double x, const void *u)
{
    const design_probe *p = u;
    sw_design c;
    memcpy(&c, p->d, sizeof c);
    if (sw_design_set(&c, p->key, x) != SW_OK) return 0;
    return memcmp(&c, p->d, sizeof c) == 0;
}

typedef struct {
    double field, scale;
} scaled_probe;

static int scaled_ok(double x, const void *u)
{
    const scaled_probe *p = u;
    return x * p->scale == p->field;
}

void sw_format_scaled(char *buf, size_t cap, double field, double scale)
{
    if (!buf || cap == 0) return;
    scaled_probe p = {field, scale};
    fmt_exact(buf, cap, field / scale, scaled_ok, &p);
}

int sw_design_format_number(char *buf, size_t cap, const sw_design *d, const char *key)
{
    if (!buf || cap == 0 || !d) return sw__seterr(SW_ERR_INVALID, "sw_design_format_number: NULL argument");
    buf[0] = '\0';
    double v0;
    int st = sw_design_get(d, key, &v0);
    if (st) return st;
    design_probe p = {d, key};
    fmt_exact(buf, cap, v0, design_ok, &p);
    return SW_OK;
}

/* A YAML string: plain when it is a safe word, else double-quoted. */
static void put_string(FILE *f, const char *s)
{
    int plain = ((s[0] >= 'a' && s[0] <= 'z') || (s[0] >= 'A' && s[0] <= 'Z'));
    for (const char *p = s; plain && *p; p++) {
        char c = *p;
        if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
              c == '_' || c == '.'))
            plain = 0;
    }
    static const char *const special[] = {"true", "True", "TRUE", "false", "False", "FALSE", "null", "Null",
                                          "NULL", "yes", "Yes", "YES", "no", "No", "NO", "on", "On", "ON",
                                          "off", "Off", "OFF", "y", "Y", "n", "N"};
    for (size_t i = 0; plain && i < sizeof special / sizeof special[0]; i++)
        if (!strcmp(s, special[i])) plain = 0;
    if (plain) {
        fputs(s, f);
        return;
    }
    fputc('"', f);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
        else if (*p == '\n') fputs("\\n", f);
        else if (*p == '\t') fputs("\\t", f);
        else if (*p < 0x20 || *p == 0x7F) fprintf(f, "\\x%02x", *p);
        else fputc(*p, f);
    }
    fputc('"', f);
}

/* "  key: value" padded so that the comments line up. */
static void put_line(FILE *f, int indent, const char *key, const char *value, const char *help)
{
    char left[800];
    snprintf(left, sizeof left, "%*s%s: %s", indent, "", key, value);
    if (help) fprintf(f, "%-40s # %s\n", left, help);
    else fprintf(f, "%s\n", left);
}

static void design_key_value(char *buf, size_t cap, const sw_design *d, const sw_key_info *k)
{
    buf[0] = '\0';
    if (k->type == SW_KEY_LIST && !strcmp(k->key, "anchor.slope_holes_deg")) {
        size_t used = (size_t)snprintf(buf, cap, "[");
        for (int i = 0; i < d->n_slope_holes && i < SW_MAX_SLOPE_HOLES && used < cap; i++) {
            char num[40];
            sw_format_scaled(num, sizeof num, d->slope_holes[i], k->scale);
            used += (size_t)snprintf(buf + used, cap - used, "%s%s", i ? ", " : "", num);
        }
        if (used < cap) snprintf(buf + used, cap - used, "]");
    } else if (d->mass_auto && !strcmp(k->key, "mass_g")) {
        snprintf(buf, cap, "auto");
    } else if (k->type == SW_KEY_NUMBER || k->type == SW_KEY_INTEGER) {
        sw_design_format_number(buf, cap, d, k->key);
    }
}

int sw_design_write_yaml(FILE *f, const sw_design *d)
{
    if (!f || !d) return sw__seterr(SW_ERR_INVALID, "sw_design_write_yaml: NULL argument");
    size_t nk = sw_design_key_count();
    fputs("# sidewind design: every key, resolved (lengths mm, angles deg, motor rev/s, mass g)\n", f);
    for (size_t i = 0; i < nk; i++) {
        const sw_key_info *k = sw_design_key(i);
        size_t sl;
        int starts = sw_design_key_starts_section(i, &sl);
        char value[600];
        if (!sl) {
            if (k->type == SW_KEY_STRING && !strcmp(k->key, "name")) {
                fputs("name: ", f);
                put_string(f, d->name);
                fputc('\n', f);
                continue;
            }
            design_key_value(value, sizeof value, d, k);
            put_line(f, 0, k->key, value, k->help);
            continue;
        }
        if (!starts) continue;
        fprintf(f, "%.*s:\n", (int)sl, k->key);
        for (size_t j = i; j < nk; j++) {
            const sw_key_info *kj = sw_design_key(j);
            if (strncmp(kj->key, k->key, sl) || kj->key[sl] != '.') continue;
            design_key_value(value, sizeof value, d, kj);
            put_line(f, 2, kj->key + sl + 1, value, kj->help);
        }
    }
    sw_derived dv;
    sw_design_derive(&dv, d);
    fputs("# derived (computed from the values above; comments, not read back):\n", f);
    fprintf(f, "#   amplitude_mm: %.6g\n", dv.amplitude * 1e3);
    fprintf(f, "#   axial_length_mm: %.6g\n", dv.axial_length * 1e3);
    fprintf(f, "#   wavelength_mm: %.6g\n", dv.wavelength * 1e3);
    fprintf(f, "#   wave_speed_bound_mm_s: %.6g\n", dv.wave_speed_bound * 1e3);
    fprintf(f, "#   backbone_length_mm: %.6g\n", dv.backbone_length * 1e3);
    fprintf(f, "#   helix_diameter_mm: %.6g\n", dv.helix_diameter * 1e3);
    fprintf(f, "#   inner_diameter_mm: %.6g\n", dv.inner_diameter * 1e3);
    fprintf(f, "#   helix_envelope_mm: %.6g\n", dv.helix_envelope * 1e3);
    fprintf(f, "#   min_bend_radius_mm: %.6g\n", dv.min_bend_radius * 1e3);
    fprintf(f, "#   shell_count: %d\n", dv.shell_count);
    fprintf(f, "#   slope_in_hole_set: %s\n", dv.slope_in_hole_set ? "true" : "false");
    if (ferror(f)) return sw__seterr(SW_ERR_IO, "cannot write the design: %s", strerror(errno));
    return SW_OK;
}

int sw_terrain_write_yaml(FILE *f, const sw_terrain *t)
{
    if (!f || !t) return sw__seterr(SW_ERR_INVALID, "sw_terrain_write_yaml: NULL argument");
    char v[64];
    fputs("# sidewind terrain: every key, resolved (zeta and coefficients in N/cm^3)\n", f);
    fputs("name: ", f);
    put_string(f, t->name);
    fputs("\nsource: ", f);
    put_string(f, t->source);
    fputc('\n', f);
    if (t->has_coefficients) {
        fputs("coefficients:                            # the terrain's own set (Li et al. 2013 form), N/cm^3\n", f);
        for (int i = 0; i < SW_NCOEF; i++) {
            sw_format_scaled(v, sizeof v, t->coef[i], NCM3);
            put_line(f, 2, sw_coef_names[i], v, NULL);
        }
    } else {
        sw_format_scaled(v, sizeof v, t->zeta, NCM3);
        put_line(f, 0, "zeta_N_per_cm3", v, "scales the generic coefficients of Li et al. 2013");
    }
    for (size_t i = 0; i < NTKEYS; i++) {
        if (tkeys[i].kind != T_NUM) continue;
        sw_format_scaled(v, sizeof v, *(const double *)((const char *)t + tkeys[i].offset), tkeys[i].scale);
        put_line(f, 0, tkeys[i].key, v, tkeys[i].help);
    }
    snprintf(v, sizeof v, "\"%s\"", sw_dh_mode_str(t->dh_mode));
    put_line(f, 0, "dh_mode", v, "rear, front or off");
    for (size_t i = 0; i < NTKEYS; i++) {
        if (tkeys[i].kind != T_OPTNUM) continue; /* only then is the field a double (UBSan) */
        double x = *(const double *)((const char *)t + tkeys[i].offset);
        if (!isfinite(x)) continue;
        sw_format_scaled(v, sizeof v, x, tkeys[i].scale);
        put_line(f, 0, tkeys[i].key, v, tkeys[i].help);
    }
    if (!t->has_coefficients) {
        fputs("# derived: coefficients = zeta x generic set, N/cm^3 (comments, not read back):\n", f);
        for (int i = 0; i < SW_NCOEF; i++) fprintf(f, "#   %s: %.6g\n", sw_coef_names[i], t->coef[i] / NCM3);
    }
    if (ferror(f)) return sw__seterr(SW_ERR_IO, "cannot write the terrain: %s", strerror(errno));
    return SW_OK;
}
