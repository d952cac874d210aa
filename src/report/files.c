/* Reading what other commands wrote, for the report: a study's
 * summary.json and history.csv (sidewind optimize, src/optimize.c) and a
 * parts.json manifest (sidewind export, src/parts.c).  JSON is parsed with
 * libfyaml (diagnostics collected, never printed).  The manifest reader is
 * tolerant: a missing or odd field stays unknown and the report says so. */
#define _POSIX_C_SOURCE 200809L /* strtok_r: without it, an implicit int truncates the pointer */
#include <errno.h>
#include <libfyaml.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>

#include "base/yaml.h"
#include "report/internal.h"
#include "sidewind/study.h"

#define MAX_FILE_BYTES ((size_t)256 << 20)

static int read_file(const char *path, char **out, size_t *len)
{
    *out = NULL;
    *len = 0;
    FILE *f = fopen(path, "rb");
    if (!f) return sw__seterr(SW_ERR_IO, "%s: cannot read: %s", path, strerror(errno));
    size_t cap = 1 << 16, n = 0;
    char *buf = malloc(cap);
    if (!buf) {
        fclose(f);
        return sw__seterr(SW_ERR_NOMEM, "out of memory reading %s", path);
    }
    for (;;) {
        if (n + 1 >= cap) {
            if (cap >= MAX_FILE_BYTES) {
                free(buf);
                fclose(f);
                return sw__seterr(SW_ERR_LIMIT, "%s: larger than %zu bytes", path, MAX_FILE_BYTES);
            }
            char *nb = realloc(buf, cap * 2);
            if (!nb) {
                free(buf);
                fclose(f);
                return sw__seterr(SW_ERR_NOMEM, "out of memory reading %s", path);
            }
            buf = nb;
            cap *= 2;
        }
        size_t k = fread(buf + n, 1, cap - n - 1, f);
        n += k;
        if (k == 0) break;
    }
    int bad = ferror(f);
    fclose(f);
    if (bad) {
        free(buf);
        return sw__seterr(SW_ERR_IO, "%s: read error", path);
    }
    buf[n] = '\0';
    *out = buf;
    *len = n;
    return SW_OK;
}

/* ---- JSON through libfyaml ------------------------------------------------- */

static void silent_output(struct fy_diag *diag, void *user, const char *buf, size_t len)
{
    (void)diag, (void)user, (void)buf, (void)len;
}

typedef struct jdoc {
    char *text; /* the source: libfyaml's scalars point into it */
    struct fy_diag *diag;
    struct fy_document *doc;
    struct fy_node *root;
} jdoc;

static void jdoc_close(jdoc *j)
{
    if (j->doc) fy_document_destroy(j->doc);
    if (j->diag) fy_diag_destroy(j->diag);
    free(j->text);
    memset(j, 0, sizeof *j);
}

/* Parse `text` (taken over: freed by jdoc_close, also on failure). */
static int jdoc_open(jdoc *j, const char *path, char *text, size_t len)
{
    memset(j, 0, sizeof *j);
    j->text = text;
    int u8 = sw__check_utf8(path, text, len); /* libfyaml can hang on invalid UTF-8 */
    if (u8) {
        jdoc_close(j);
        return u8;
    }
    struct fy_diag_cfg dc;
    fy_diag_cfg_default(&dc);
    dc.fp = NULL;
    dc.output_fn = silent_output;
    dc.colorize = false;
    j->diag = fy_diag_create(&dc);
    if (!j->diag) {
        jdoc_close(j);
        return sw__seterr(SW_ERR_NOMEM, "%s: cannot create the JSON diagnostics", path);
    }
    fy_diag_set_collect_errors(j->diag, true);
    struct fy_parse_cfg pc;
    memset(&pc, 0, sizeof pc);
    pc.flags = (enum fy_parse_cfg_flags)(FYPCF_QUIET | FYPCF_JSON_FORCE);
    pc.diag = j->diag;
    j->doc = fy_document_build_from_string(&pc, text, len);
    if (!j->doc || fy_diag_got_error(j->diag)) {
        void *it = NULL;
        struct fy_diag_error *e;
        int st = sw__seterr(SW_ERR_PARSE, "%s: not valid JSON", path);
        while ((e = fy_diag_errors_iterate(j->diag, &it)))
            if (e->type >= FYET_ERROR) {
                st = sw__seterr(SW_ERR_PARSE, "%s:%d:%d: %s", path, e->line, e->column, e->msg ? e->msg : "syntax error");
                break;
            }
        jdoc_close(j);
        return st;
    }
    j->root = fy_document_root(j->doc);
    if (!j->root || fy_node_get_type(j->root) != FYNT_MAPPING) {
        jdoc_close(j);
        return sw__seterr(SW_ERR_PARSE, "%s: the JSON document is not an object", path);
    }
    return SW_OK;
}

/* Value of `key` in mapping n (NULL if absent or n is not a mapping). */
static struct fy_node *jget(struct fy_node *n, const char *key)
{
    if (!n || fy_node_get_type(n) != FYNT_MAPPING) return NULL;
    void *it = NULL;
    struct fy_node_pair *p;
    size_t kl = strlen(key);
    while ((p = fy_node_mapping_iterate(n, &it))) {
        size_t l;
        const char *k = fy_node_get_scalar(fy_node_pair_key(p), &l);
        if (k && l == kl && !memcmp(k, key, kl)) return fy_node_pair_value(p);
    }
    return NULL;
}

/* Scalar text of n (NULL if not a scalar), copied into buf. */
static const char *jscalar(struct fy_node *n, char *buf, size_t cap)
{
    if (!n || fy_node_get_type(n) != FYNT_SCALAR) return NULL;
    size_t l;
    const char *s = fy_node_get_scalar(n, &l);
    if (!s) return NULL;
    if (l >= cap) l = cap - 1;
    memcpy(buf, s, l);
    buf[l] = '\0';
    return buf;
}

static double jnum_node(struct fy_node *n)
{
    char b[64];
    const char *s = jscalar(n, b, sizeof b);
    if (!s || !*s) return NAN;
    char *end;
    double v = strtod(s, &end);
    return *end ? NAN : v;
}

static double jnum(struct fy_node *n, const char *key) { return jnum_node(jget(n, key)); }

static long jlong(struct fy_node *n, const char *key, long def)
{
    double v = jnum(n, key);
    return isfinite(v) ? (long)v : def;
}

/* 1 true, 0 false, -1 absent or not a boolean. */
static int jbool(struct fy_node *n, const char *key)
{
    char b[16];
    const char *s = jscalar(jget(n, key), b, sizeof b);
    if (!s) return -1;
    return !strcmp(s, "true") ? 1 : !strcmp(s, "false") ? 0 : -1;
}

static void jstr(struct fy_node *n, const char *key, char *out, size_t cap)
{
    out[0] = '\0';
    const char *s = jscalar(jget(n, key), out, cap);
    if (!s || !strcmp(out, "null")) out[0] = '\0';
}

/* ---- studies --------------------------------------------------------------- */

void rf_study_free(rf_study *s)
{
    free(s->index);
    free(s->x);
    free(s->obj);
    free(s->stage);
    free(s->status);
    s->index = NULL;
    s->x = s->obj = NULL;
    s->stage = NULL;
    s->status = NULL;
    s->n = 0;
}

/* Split one CSV line (no embedded newlines: the writer replaces them) in
 * place; quoted fields may hold commas and doubled quotes. */
static int csv_split(char *line, char **f, int maxf)
{
    int n = 0;
    char *p = line;
    for (;;) {
        if (n == maxf) return -1;
        if (*p == '"') {
            char *w = ++p;
            f[n++] = w;
            for (;;) {
                if (*p == '\0') break;
                if (*p == '"') {
                    if (p[1] == '"') {
                        *w++ = '"';
                        p += 2;
                        continue;
                    }
                    p++;
                    break;
                }
                *w++ = *p++;
            }
            *w = '\0';
            while (*p && *p != ',') p++;
        } else {
            f[n++] = p;
            while (*p && *p != ',') p++;
        }
        if (*p != ',') break;
        *p++ = '\0';
    }
    return n;
}

static double csv_num(const char *s)
{
    if (!s || !*s) return NAN;
    if (!strcmp(s, "inf")) return INFINITY;
    if (!strcmp(s, "-inf")) return -INFINITY;
    char *end;
    double v = strtod(s, &end);
    return *end ? NAN : v;
}

#define MAX_COLS 512

static int load_history(rf_study *s, const char *path)
{
    char *text;
    size_t len;
    int st = read_file(path, &text, &len);
    if (st) return st;
    char **f = malloc(MAX_COLS * sizeof *f);
    if (!f) {
        free(text);
        return sw__seterr(SW_ERR_NOMEM, "out of memory");
    }
    size_t rows = 0;
    for (size_t i = 0; i < len; i++) rows += text[i] == '\n';
    char *save = NULL, *line = strtok_r(text, "\n", &save);
    if (!line) {
        st = sw__seterr(SW_ERR_PARSE, "%s: empty (no header line)", path);
        goto out;
    }
    size_t ll = strlen(line);
    if (ll && line[ll - 1] == '\r') line[ll - 1] = '\0';
    int nh = csv_split(line, f, MAX_COLS);
    int c_index = -1, c_stage = -1, c_obj = -1, c_status = -1;
    for (int k = 0; k < nh; k++) {
        if (!strcmp(f[k], "index")) c_index = k;
        else if (!strcmp(f[k], "stage")) c_stage = k;
        else if (!strcmp(f[k], "status")) c_status = k;
        else if (c_obj < 0 && s->objective_quantity[0] && !strcmp(f[k], s->objective_quantity)) c_obj = k;
    }
    if (nh < 0 || c_index != 0 || c_stage < 0 || c_obj <= c_stage || c_status < 0) {
        st = sw__seterr(SW_ERR_PARSE, "%s: not a sidewind optimize history (want columns index, combination, stage, "
                                      "the variables, %s, ..., status)",
                        path, s->objective_quantity[0] ? s->objective_quantity : "the objective");
        goto out;
    }
    /* the variables are the columns between stage and the objective */
    s->n_vars = 0;
    for (int k = c_stage + 1; k < c_obj && s->n_vars < RF_MAX_VARS; k++)
        snprintf(s->var[s->n_vars++], sizeof s->var[0], "%s", f[k]);
    int nv = s->n_vars;
    s->index = malloc((rows + 1) * sizeof *s->index);
    s->x = malloc((rows + 1) * (size_t)(nv ? nv : 1) * sizeof *s->x);
    s->obj = malloc((rows + 1) * sizeof *s->obj);
    s->stage = malloc((rows + 1) * sizeof *s->stage);
    s->status = malloc((rows + 1) * sizeof *s->status);
    if (!s->index || !s->x || !s->obj || !s->stage || !s->status) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory for %s", path);
        goto out;
    }
    int lineno = 1;
    while ((line = strtok_r(NULL, "\n", &save))) {
        lineno++;
        ll = strlen(line);
        if (ll && line[ll - 1] == '\r') line[--ll] = '\0';
        if (!ll) continue;
        int n = csv_split(line, f, MAX_COLS);
        if (n != nh) {
            st = sw__seterr(SW_ERR_PARSE, "%s:%d: %d fields, the header has %d", path, lineno, n, nh);
            goto out;
        }
        size_t r = s->n++;
        s->index[r] = strtol(f[c_index], NULL, 10);
        for (int v = 0; v < nv; v++) s->x[r * (size_t)nv + (size_t)v] = csv_num(f[c_stage + 1 + v]);
        s->obj[r] = csv_num(f[c_obj]);
        snprintf(s->stage[r], sizeof s->stage[0], "%s", f[c_stage]);
        snprintf(s->status[r], sizeof s->status[0], "%s", f[c_status]);
    }
out:
    free(f);
    free(text);
    return st;
}

/* A study database (sidewind study, issue 6): its cases are the explored
 * points, the study objective per case (sidewind/study.h) their value. */
static int load_study_db(rf_study *s, const char *path)
{
    sw_study_db *db = NULL;
    int st = sw_study_db_open(&db, path);
    if (st) return st;
    sw_objective o = SW_OBJ_SPEED;
    snprintf(s->name, sizeof s->name, "%s", sw_study_db_name(db));
    snprintf(s->objective, sizeof s->objective, "%s", sw_study_db_objective(db));
    if (sw_objective_from_str(s->objective, &o) == SW_OK)
        snprintf(s->objective_quantity, sizeof s->objective_quantity, "%s", sw_objective_quantity(o));
    s->minimize = !strncmp(s->objective, "minimize", 8);
    snprintf(s->algorithm, sizeof s->algorithm, "a planned study (sidewind study database)");
    snprintf(s->constraint_handling, sizeof s->constraint_handling, "not applied");
    snprintf(s->discrete, sizeof s->discrete, "as planned");
    s->n_vars = sw_study_db_var_count(db) < RF_MAX_VARS ? sw_study_db_var_count(db) : RF_MAX_VARS;
    for (int v = 0; v < s->n_vars; v++) snprintf(s->var[v], sizeof s->var[0], "%s", sw_study_db_var_key(db, v));
    s->n_terrains = sw_study_db_terrain_count(db) < RF_MAX_TERRAINS ? sw_study_db_terrain_count(db) : RF_MAX_TERRAINS;
    for (int k = 0; k < s->n_terrains; k++) {
        sw_terrain t;
        snprintf(s->terrain[k], sizeof s->terrain[0], "%s", sw_study_db_terrain_name(db, k));
        snprintf(s->terrain_dh[k], sizeof s->terrain_dh[0], "%s",
                 sw_terrain_preset(&t, s->terrain[k]) == SW_OK ? sw_dh_mode_str(t.dh_mode) : "file");
        s->weight[k] = sw_study_db_terrain_weight(db, k);
    }
    sw_study_db_resolution(db, &s->n_phi, &s->n_psi);
    s->tol = NAN;
    s->seed = -1;
    size_t n = (size_t)sw_study_db_case_count(db), nv = (size_t)(s->n_vars ? s->n_vars : 1);
    s->index = malloc((n + 1) * sizeof *s->index);
    s->x = malloc((n + 1) * nv * sizeof *s->x);
    s->obj = malloc((n + 1) * sizeof *s->obj);
    s->stage = malloc((n + 1) * sizeof *s->stage);
    s->status = malloc((n + 1) * sizeof *s->status);
    if (!s->index || !s->x || !s->obj || !s->stage || !s->status) st = sw__seterr(SW_ERR_NOMEM, "out of memory");
    s->best_evaluation = -1;
    for (size_t i = 0; i < n && !st; i++) {
        double x[SW_OPT_MAX_VARS], obj, t;
        char status[32], kind[32];
        if ((st = sw_study_db_case(&obj, status, kind, sizeof kind, x, db, (long)i))) break;
        if (!status[0]) continue; /* no result yet */
        size_t r = s->n++;
        s->index[r] = (long)i;
        for (size_t v = 0; v < (size_t)s->n_vars; v++) s->x[r * nv + v] = x[v];
        s->obj[r] = obj;
        snprintf(s->stage[r], sizeof s->stage[0], "%.11s", kind);
        snprintf(s->status[r], sizeof s->status[0], "%.19s", status);
        s->failed += strcmp(status, "ok") && strcmp(status, "stuck");
        s->stuck += !strcmp(status, "stuck");
        for (int k = 0; k < sw_study_db_terrain_count(db) && !st; k++)
            if (!(st = sw_study_db_value(&t, NULL, 0, db, (long)i, k, "elapsed_s")) && isfinite(t)) s->wall_time += t;
        if (isfinite(obj) && (!s->found || (s->minimize ? obj < s->best_objective : obj > s->best_objective))) {
            s->found = s->feasible = 1;
            s->best_objective = obj;
            s->best_evaluation = (long)i;
            snprintf(s->best_status, sizeof s->best_status, "%s", status);
            for (int v = 0; v < s->n_vars; v++) s->best_x[v] = x[v];
        }
    }
    s->evaluations = (long)s->n;
    snprintf(s->stop_reason, sizeof s->stop_reason, "%zu of %zu cases done", s->n, n);
    sw_study_db_close(db);
    if (st) rf_study_free(s);
    return st;
}

int rf_study_load(rf_study *s, const char *dir)
{
    memset(s, 0, sizeof *s);
    snprintf(s->dir, sizeof s->dir, "%s", dir);
    struct stat sb;
    if (stat(dir, &sb) == 0 && S_ISREG(sb.st_mode)) return load_study_db(s, dir);
    char path[1200];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    char *text;
    size_t len;
    int st = read_file(path, &text, &len);
    if (st) {
        char why[600];
        snprintf(why, sizeof why, "%s", sw_errmsg());
        return sw__seterr(st, "%s (a study folder holds the summary.json and history.csv of sidewind optimize)", why);
    }
    jdoc j;
    st = jdoc_open(&j, path, text, len);
    if (st) return st;
    struct fy_node *r = j.root;
    jstr(r, "study", s->name, sizeof s->name);
    jstr(r, "objective", s->objective, sizeof s->objective);
    jstr(r, "objective_quantity", s->objective_quantity, sizeof s->objective_quantity);
    if (!s->objective[0] || !s->objective_quantity[0] || !jget(r, "evaluations")) {
        jdoc_close(&j);
        return sw__seterr(SW_ERR_PARSE, "%s: not a sidewind optimize summary (no study, objective or evaluations)",
                          path);
    }
    s->minimize = !strncmp(s->objective, "minimize", 8);
    jstr(r, "algorithm", s->algorithm, sizeof s->algorithm);
    jstr(r, "constraint_handling", s->constraint_handling, sizeof s->constraint_handling);
    jstr(r, "discrete", s->discrete, sizeof s->discrete);
    jstr(r, "stop_reason", s->stop_reason, sizeof s->stop_reason);
    jstr(r, "best_status", s->best_status, sizeof s->best_status);
    jstr(r, "best_design", s->best_design, sizeof s->best_design);
    s->found = jbool(r, "found") == 1;
    s->feasible = jbool(r, "feasible") == 1;
    s->best_objective = jnum(r, "best_objective");
    s->wall_time = jnum(r, "wall_time_s");
    s->evaluations = jlong(r, "evaluations", -1);
    s->failed = jlong(r, "failed", -1);
    s->infeasible = jlong(r, "infeasible", -1);
    s->stuck = jlong(r, "stuck", -1);
    s->best_evaluation = jlong(r, "best_evaluation", -1);
    s->seed = jlong(r, "seed", -1);
    struct fy_node *best = jget(r, "best");
    void *it = NULL;
    struct fy_node_pair *p;
    int nb = 0;
    char bestkey[RF_MAX_VARS][64];
    double bestval[RF_MAX_VARS];
    while (best && fy_node_get_type(best) == FYNT_MAPPING && (p = fy_node_mapping_iterate(best, &it)) &&
           nb < RF_MAX_VARS) {
        jscalar(fy_node_pair_key(p), bestkey[nb], sizeof bestkey[0]);
        bestval[nb] = jnum_node(fy_node_pair_value(p));
        nb++;
    }
    struct fy_node *ts = jget(r, "terrains");
    it = NULL;
    struct fy_node *t;
    while (ts && fy_node_get_type(ts) == FYNT_SEQUENCE && (t = fy_node_sequence_iterate(ts, &it)) &&
           s->n_terrains < RF_MAX_TERRAINS) {
        int k = s->n_terrains++;
        jstr(t, "name", s->terrain[k], sizeof s->terrain[0]);
        jstr(t, "dh_mode", s->terrain_dh[k], sizeof s->terrain_dh[0]);
        s->weight[k] = jnum(t, "weight");
    }
    struct fy_node *cs = jget(r, "constraints");
    it = NULL;
    while (cs && fy_node_get_type(cs) == FYNT_SEQUENCE && (t = fy_node_sequence_iterate(cs, &it)) &&
           s->n_constraints < RF_MAX_CONSTRAINTS) {
        rf_constraint *c = &s->cons[s->n_constraints++];
        jstr(t, "quantity", c->quantity, sizeof c->quantity);
        c->min = jnum(t, "min");
        c->max = jnum(t, "max");
        c->value = jnum(t, "value");
        c->applies = jbool(t, "applies") == 1;
        c->holds = jbool(t, "holds") == 1;
        c->implicit = jbool(t, "implicit") == 1;
    }
    struct fy_node *model = jget(r, "model");
    s->n_phi = (int)jlong(model, "n_phi", 0);
    s->n_psi = (int)jlong(model, "n_psi", 0);
    s->tol = jnum(model, "tol");
    jdoc_close(&j);

    snprintf(path, sizeof path, "%s/history.csv", dir);
    st = load_history(s, path);
    if (st) {
        rf_study_free(s);
        return st;
    }
    /* the best point's variables, in the history's order */
    for (int v = 0; v < s->n_vars; v++) {
        s->best_x[v] = NAN;
        for (int k = 0; k < nb; k++)
            if (!strcmp(bestkey[k], s->var[v])) s->best_x[v] = bestval[k];
    }
    return SW_OK;
}

/* ---- parts manifest -------------------------------------------------------- */

int rf_parts_load(rf_parts *p, const char *path)
{
    memset(p, 0, sizeof *p);
    snprintf(p->path, sizeof p->path, "%s", path);
    snprintf(p->dir, sizeof p->dir, "%s", path);
    char *slash = strrchr(p->dir, '/');
    if (slash) *slash = '\0';
    else snprintf(p->dir, sizeof p->dir, ".");
    char *text;
    size_t len;
    int st = read_file(path, &text, &len);
    if (st) return st;
    jdoc j;
    st = jdoc_open(&j, path, text, len);
    if (st) return st;
    struct fy_node *r = j.root;
    jstr(r, "design", p->design, sizeof p->design);
    jstr(r, "generator", p->generator, sizeof p->generator);
    jstr(r, "format", p->format, sizeof p->format);
    p->tolerance_mm = jnum(r, "tolerance_mm");
    p->angle_deg = jnum(r, "angle_deg");
    p->density = jnum(r, "material_density_g_per_cm3");
    struct fy_node *mass = jget(r, "mass_g");
    p->printed_g = jnum(mass, "printed");
    p->motor_g = jnum(mass, "motor");
    p->total_g = jnum(mass, "total");
    if (mass && fy_node_get_type(mass) == FYNT_SCALAR) p->total_g = jnum_node(mass);
    struct fy_node *bend = jget(r, "bend");
    p->bend_needed_deg = jnum(bend, "needed_deg");
    p->bend_allowed_deg = jnum(bend, "allowed_deg");
    struct fy_node *parts = jget(r, "parts");
    if (!parts || fy_node_get_type(parts) != FYNT_SEQUENCE) {
        jdoc_close(&j);
        return sw__seterr(SW_ERR_PARSE, "%s: no \"parts\" list", path);
    }
    void *it = NULL;
    struct fy_node *n;
    while ((n = fy_node_sequence_iterate(parts, &it)) && p->n_parts < RF_MAX_PARTS) {
        rf_part *q = &p->parts[p->n_parts++];
        jstr(n, "name", q->name, sizeof q->name);
        jstr(n, "file", q->file, sizeof q->file);
        jstr(n, "format", q->format, sizeof q->format);
        if (!q->format[0]) snprintf(q->format, sizeof q->format, "%s", p->format);
        q->count = (int)jlong(n, "count", 1);
        q->plate = jbool(n, "plate") == 1;
        q->triangles = jlong(n, "triangles", -1);
        q->vertices = jlong(n, "vertices", -1);
        q->volume_mm3 = jnum(n, "volume_mm3");
        q->mass_g = jnum(n, "mass_g");
        struct fy_node *bb = jget(n, "bbox_mm");
        struct fy_node *mn = jget(bb, "min"), *mx = jget(bb, "max");
        if (mn && mx && fy_node_get_type(mn) == FYNT_SEQUENCE && fy_node_get_type(mx) == FYNT_SEQUENCE &&
            fy_node_sequence_item_count(mn) == 3 && fy_node_sequence_item_count(mx) == 3) {
            q->has_bbox = 1;
            for (int k = 0; k < 3; k++) {
                q->bbox_min[k] = jnum_node(fy_node_sequence_get_by_index(mn, k));
                q->bbox_max[k] = jnum_node(fy_node_sequence_get_by_index(mx, k));
                if (!isfinite(q->bbox_min[k]) || !isfinite(q->bbox_max[k])) q->has_bbox = 0;
            }
        }
        struct fy_node *ch = jget(n, "checks");
        if (ch && fy_node_get_type(ch) == FYNT_MAPPING) {
            static const struct {
                const char *key;
                int want; /* the value a printable part has: 1 true, 0 false */
                const char *fail;
            } checks[] = {{"closed", 1, "not closed"},
                          {"manifold", 1, "not 2-manifold"},
                          {"outward", 1, "not outward"},
                          {"self_intersecting", 0, "self-intersecting"},
                          {"positive_volume", 1, "volume not positive"}};
            q->checks_known = 1;
            q->checks_ok = 1;
            for (size_t k = 0; k < sizeof checks / sizeof checks[0]; k++) {
                int v = jbool(ch, checks[k].key);
                if (v < 0) continue;
                if (v != checks[k].want) {
                    q->checks_ok = 0;
                    size_t l = strlen(q->checks);
                    snprintf(q->checks + l, sizeof q->checks - l, "%s%s", l ? ", " : "", checks[k].fail);
                }
            }
            double deg = jnum(ch, "degenerate_faces");
            if (isfinite(deg) && deg > 0) {
                q->checks_ok = 0;
                size_t l = strlen(q->checks);
                snprintf(q->checks + l, sizeof q->checks - l, "%s%.0f degenerate faces", l ? ", " : "", deg);
            }
        }
    }
    jdoc_close(&j);
    return SW_OK;
}
