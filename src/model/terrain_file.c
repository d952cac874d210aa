/* Terrain files: YAML 1.2 (JSON accepted) through the library's reader
 * (base/yaml.c), SPEC §7: the key table with units and ranges, the loader,
 * presets by name (sw_terrain_resolve), and the terrain written back. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <libfyaml.h>

#include "base/internal.h"
#include "base/yaml.h"
#include "model/files.h"
#include "sidewind/io.h"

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
        st = sw__file_number_in(file, vn, full, tk->min, tk->max, tk->min_open, tk->max_open, tk->help, &x);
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
            const char *s = sw__file_suggest_key(key, names, n);
            int is_coef = 0;
            for (int i = 0; i < SW_NCOEF; i++)
                if (!strcmp(key, sw_coef_names[i])) is_coef = 1;
            if (is_coef)
                return sw__yaml_err(file, kn, SW_ERR_PARSE, "key '%s' belongs under 'coefficients:'", key);
            if (sw__file_is_design_word(key))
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
            st = sw__file_name(file, v, key, t->name, sizeof t->name);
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
            st = sw__file_number_in(file, v, key, tk->min, tk->max, tk->min_open, tk->max_open, tk->help, &x);
            if (!st) *(double *)((char *)t + tk->offset) = x * tk->scale;
            break;
        }
        case T_ZETA:
            st = sw__file_number_in(file, v, key, tk->min, tk->max, tk->min_open, tk->max_open, tk->help, &zeta);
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

/* The provenance of a terrain read from `file`, the whole path (it was cut
 * at 80 characters, losing the file name in a deep folder): with the note
 * on defaults when it fits, else the path alone, else its last characters
 * (the file name kept) after "...". */
static void source_of_file(char *out, size_t cap, const char *file)
{
    static const char tail[] = "; keys not given there take glass-beads-1mm's values";
    size_t n = strlen(file), room = cap - sizeof "terrain file ";
    if (n + sizeof tail <= room) snprintf(out, cap, "terrain file %s%s", file, tail);
    else if (n <= room) snprintf(out, cap, "terrain file %s", file);
    else snprintf(out, cap, "terrain file ...%s", file + n - (room - 3));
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
    if (!name_given) sw__file_stem_name(name, t.name, sizeof t.name);
    if (!source_given) source_of_file(t.source, sizeof t.source, file);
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

int sw_terrain_write_yaml(FILE *f, const sw_terrain *t)
{
    if (!f || !t) return sw__seterr(SW_ERR_INVALID, "sw_terrain_write_yaml: NULL argument");
    char v[64];
    fputs("# sidewind terrain: every key, resolved (zeta and coefficients in N/cm^3)\n", f);
    fputs("name: ", f);
    sw__file_put_string(f, t->name);
    fputs("\nsource: ", f);
    sw__file_put_string(f, t->source);
    fputc('\n', f);
    if (t->has_coefficients) {
        fputs("coefficients:                            # the terrain's own set (Li et al. 2013 form), N/cm^3\n", f);
        for (int i = 0; i < SW_NCOEF; i++) {
            sw_format_scaled(v, sizeof v, t->coef[i], NCM3);
            sw__file_put_line(f, 2, sw_coef_names[i], v, NULL);
        }
    } else {
        sw_format_scaled(v, sizeof v, t->zeta, NCM3);
        sw__file_put_line(f, 0, "zeta_N_per_cm3", v, "scales the generic coefficients of Li et al. 2013");
    }
    for (size_t i = 0; i < NTKEYS; i++) {
        if (tkeys[i].kind != T_NUM) continue;
        sw_format_scaled(v, sizeof v, *(const double *)((const char *)t + tkeys[i].offset), tkeys[i].scale);
        sw__file_put_line(f, 0, tkeys[i].key, v, tkeys[i].help);
    }
    snprintf(v, sizeof v, "\"%s\"", sw_dh_mode_str(t->dh_mode));
    sw__file_put_line(f, 0, "dh_mode", v, "rear, front or off");
    for (size_t i = 0; i < NTKEYS; i++) {
        if (tkeys[i].kind != T_OPTNUM) continue; /* only then is the field a double (UBSan) */
        double x = *(const double *)((const char *)t + tkeys[i].offset);
        if (!isfinite(x)) continue;
        sw_format_scaled(v, sizeof v, x, tkeys[i].scale);
        sw__file_put_line(f, 0, tkeys[i].key, v, tkeys[i].help);
    }
    if (!t->has_coefficients) {
        fputs("# derived: coefficients = zeta x generic set, N/cm^3 (comments, not read back):\n", f);
        for (int i = 0; i < SW_NCOEF; i++) fprintf(f, "#   %s: %.6g\n", sw_coef_names[i], t->coef[i] / NCM3);
    }
    if (ferror(f)) return sw__seterr(SW_ERR_WRITE, "cannot write the terrain: %s", strerror(errno));
    return SW_OK;
}

