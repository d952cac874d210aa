/* Design files: YAML 1.2 (JSON accepted) through the library's reader
 * (base/yaml.c), SPEC §7, and the design written back as YAML with every
 * number in its shortest exact form.
 *
 * The checks of types, keys and values are ours: numbers must be plain
 * decimal scalars (no quotes, booleans, null, .nan/.inf or trailing junk),
 * every key must be known (with a "did you mean"), no key may be repeated.
 * Messages are "file:line:column: message" with the full dotted key. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libfyaml.h>

#include "base/internal.h"
#include "base/yaml.h"
#include "model/files.h"
#include "sidewind/io.h"

#define MAX_SECTIONS 16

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
        int st = sw__file_number_in(file, item, ik, k->min, k->max, k->min_open, k->max_open, k->help, &x);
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
        if (!strcmp(k->key, "name")) return sw__file_name(file, v, k->key, d->name, sizeof d->name);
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
        st = sw_design_set(d, k->key, x); /* a fraction for an integer key too */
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
        s = sw__file_suggest_key(full, names, n);
    } else {
        const char *names[64];
        size_t n = 0;
        for (int i = 0; i < secs->n && n < 64; i++) {
            snprintf(secnames[i], sizeof secnames[i], "%.*s", (int)secs->len[i], secs->name[i]);
            names[n++] = secnames[i];
        }
        for (size_t i = 0; i < sw_design_key_count() && n < 64; i++) names[n++] = sw_design_key(i)->key;
        s = sw__file_suggest_key(full, names, n);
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
            if (sw__file_is_terrain_word(key))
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

/* ---- one key from its text (a command line's KEY=VALUE) ------------------ */

/* The name the one-line document of sw_design_set_text() has in messages;
 * stripped (with its line:column) before the message is seen. */
#define SET_TAG "<design value>"

/* The current message without its "SET_TAG[:line:col]: " position, and
 * led by the key when it does not name it already. */
static int set_text_err(int status, const char *key)
{
    char msg[1024];
    const char *m = sw_errmsg();
    size_t tl = strlen(SET_TAG);
    if (!strncmp(m, SET_TAG, tl)) {
        m += tl;
        while (*m == ':' || (*m >= '0' && *m <= '9')) m++;
        while (*m == ' ') m++;
    }
    size_t kl = strlen(key);
    int named = !strncmp(m, key, kl) && (m[kl] == ':' || m[kl] == ' ' || m[kl] == '[');
    snprintf(msg, sizeof msg, "%s%s%s", named ? "" : key, named ? "" : ": ", m);
    return sw__seterr(status, "%s", msg);
}

/* An unknown key: the file reader's message and "did you mean". */
static int set_unknown_key(const char *key)
{
    section_list secs;
    design_sections(&secs);
    const char *dot = strchr(key, '.');
    int sec = -1;
    for (int i = 0; i < secs.n; i++) {
        size_t l = dot ? (size_t)(dot - key) : strlen(key);
        if (l == secs.len[i] && !strncmp(key, secs.name[i], l)) sec = i;
    }
    if (sec >= 0 && !dot)
        return sw__seterr(SW_ERR_PARSE, "'%s' is a section, not a key: give one of its keys, such as '%s'", key,
                          secs.name[sec]);
    if (!dot && sw__file_is_terrain_word(key))
        return sw__seterr(SW_ERR_PARSE, "unknown key '%s' (a terrain key, not a design key)", key);
    char hint[512];
    if (sec >= 0) design_hint(hint, sizeof hint, key, secs.name[sec], secs.len[sec], &secs);
    else design_hint(hint, sizeof hint, key, NULL, 0, &secs);
    return sw__seterr(SW_ERR_PARSE, "unknown key '%s'%s", key, hint);
}

int sw_design_set_text(sw_design *d, const char *key, const char *text)
{
    if (!d || !key || !text) return sw__seterr(SW_ERR_INVALID, "sw_design_set_text: NULL argument");
    const sw_key_info *k = sw_design_key_find(key);
    if (!k) return set_unknown_key(key);
    size_t len = strlen(text);
    for (size_t i = 0; i < len; i++)
        if ((unsigned char)text[i] < 0x20 && text[i] != '\t')
            return sw__seterr(SW_ERR_PARSE, "%s: control characters are not allowed in a value", key);
    if (len > 4096) return sw__seterr(SW_ERR_LIMIT, "%s: a value of %zu bytes is too long (at most 4096)", key, len);
    /* "v: TEXT": one line, so TEXT is read as the value of a key in a file
     * (block context): numbers, auto, [lists], quoted or plain strings */
    char doc[4100];
    size_t n = (size_t)snprintf(doc, sizeof doc, "v: %s", text);
    sw__yaml_doc y;
    struct fy_node *root;
    int st = sw__yaml_open(&y, doc, n, SET_TAG, "design value", &root);
    if (!st && fy_node_mapping_item_count(root) != 1)
        st = sw__seterr(SW_ERR_PARSE, "%s: '%s' is more than one value", key, text);
    if (!st) {
        sw_design c = *d; /* d is left alone on an error */
        st = design_value(SET_TAG, &c, k, fy_node_mapping_lookup_by_string(root, "v", 1));
        if (!st) *d = c;
    }
    sw__yaml_close(&y);
    return st ? set_text_err(st, key) : SW_OK;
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
    if (!name_given) sw__file_stem_name(name, d.name, sizeof d.name);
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
                sw__file_put_string(f, d->name);
                fputc('\n', f);
                continue;
            }
            design_key_value(value, sizeof value, d, k);
            sw__file_put_line(f, 0, k->key, value, k->help);
            continue;
        }
        if (!starts) continue;
        fprintf(f, "%.*s:\n", (int)sl, k->key);
        for (size_t j = i; j < nk; j++) {
            const sw_key_info *kj = sw_design_key(j);
            if (strncmp(kj->key, k->key, sl) || kj->key[sl] != '.') continue;
            design_key_value(value, sizeof value, d, kj);
            sw__file_put_line(f, 2, kj->key + sl + 1, value, kj->help);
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
    if (ferror(f)) return sw__seterr(SW_ERR_WRITE, "cannot write the design: %s", strerror(errno));
    return SW_OK;
}

