/* Experiments files (issue 14, docs/experiments.md): the reader of measured
 * speeds, CSV (base/csv.c) or YAML (base/yaml.c), both through one row
 * builder so that the two forms accept exactly the same rows, and the model
 * beside every row (sw_experiments_evaluate) with the residuals the fit
 * (optimize/fit.c) minimises.  Here in model/ because a row is a design and
 * a steady state; the fit, which needs NLopt, sits above in optimize/. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libfyaml.h>
#include <omp.h>

#include "base/csv.h"
#include "base/internal.h"
#include "base/yaml.h"
#include "sidewind/experiments.h"
#include "sidewind/io.h"

/* ---- columns --------------------------------------------------------------- */

enum { C_DESIGN, C_SLOPE, C_MOTOR, C_SPEED, C_SD, C_TRIALS, C_HEADING, C_HEADING_SD, C_STUCK, C_KEY, NCOLS };

static const char *const col_names[C_KEY] = {"design", "slope_deg", "motor_rps", "speed_mm_s", "sd_mm_s",
                                             "trials", "heading_deg", "heading_sd_deg", "stuck"};

/* A column name: its kind, and for C_KEY the design key. */
static int column_kind(const char *name, const sw_key_info **key)
{
    *key = NULL;
    for (int i = 0; i < C_KEY; i++)
        if (!strcmp(name, col_names[i])) return i;
    if (!strcmp(name, "anchor.slope_deg")) return C_SLOPE;
    if (!strcmp(name, "motor.speed_rps")) return C_MOTOR;
    const sw_key_info *k = sw_design_key_find(name);
    if (k && (k->type == SW_KEY_NUMBER || k->type == SW_KEY_INTEGER)) {
        *key = k;
        return C_KEY;
    }
    return k ? -2 : -1; /* -2: a design key that is not a number */
}

static int column_error(const char *file, int line, int col, const char *name, int kind)
{
    if (kind == -2)
        return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: column '%s' is a design key that is not a number", file, line,
                          col, name);
    const char *names[C_KEY + 64];
    size_t n = 0;
    for (int i = 0; i < C_KEY; i++) names[n++] = col_names[i];
    const char *s = sw__suggest_among(name, names, n);
    if (!s) s = sw_design_key_suggest(name);
    return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: unknown column '%s'%s%s%s (columns: design slope_deg motor_rps "
                      "speed_mm_s sd_mm_s trials heading_deg heading_sd_deg stuck, or a numeric design key)",
                      file, line, col, name, s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
}

/* ---- one row, as either form gives it ------------------------------------- */

typedef struct raw_row {
    int line;
    int given[NCOLS];
    int col[NCOLS];               /* column of each given value */
    double num[NCOLS];
    char design[1024];
    int stuck;
    int n_over;
    const sw_key_info *over[SW_EXPERIMENT_MAX_OVERRIDES];
    double over_val[SW_EXPERIMENT_MAX_OVERRIDES];
    int over_col[SW_EXPERIMENT_MAX_OVERRIDES];
} raw_row;

typedef struct reader {
    const char *file;
    char dir[1024];               /* the file's folder, for design paths */
    char last_path[1024];         /* the design loaded last, reused by the next row */
    sw_design last;
    int have_last;
    char default_design[1024];    /* YAML: `design:` for every row */
    int default_line, default_col;
} reader;

static int parse_bool(const char *t, int *out)
{
    static const char *const yes[] = {"true", "True", "TRUE", "yes", "Yes", "1"};
    static const char *const no[] = {"false", "False", "FALSE", "no", "No", "0"};
    for (size_t i = 0; i < 6; i++) {
        if (!strcmp(t, yes[i])) return *out = 1, 0;
        if (!strcmp(t, no[i])) return *out = 0, 0;
    }
    return -1;
}

static int row_design(reader *rd, const raw_row *r, const char *rel, sw_experiment *x)
{
    if (!*rel) {
        x->design_path[0] = '\0';
        sw_design_default(&x->design);
        return SW_OK;
    }
    if (rel[0] == '/' || !*rd->dir) snprintf(x->design_path, sizeof x->design_path, "%s", rel);
    else if ((size_t)snprintf(x->design_path, sizeof x->design_path, "%s/%s", rd->dir, rel) >= sizeof x->design_path)
        return sw__seterr(SW_ERR_LIMIT, "%s:%d:%d: design path too long", rd->file, r->line, r->col[C_DESIGN]);
    if (rd->have_last && !strcmp(rd->last_path, x->design_path)) {
        x->design = rd->last;
        return SW_OK;
    }
    int st = sw_design_load(&x->design, x->design_path);
    if (st) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", sw_errmsg());
        return sw__seterr(st, "%s:%d:%d: design '%s': %s", rd->file, r->line,
                          r->given[C_DESIGN] ? r->col[C_DESIGN] : rd->default_col, rel, msg);
    }
    snprintf(rd->last_path, sizeof rd->last_path, "%s", x->design_path);
    rd->last = x->design;
    rd->have_last = 1;
    return SW_OK;
}

/* A raw row into a checked row x: the design with its overrides, and the measurement. */
static int finish_row(reader *rd, const raw_row *r, sw_experiment *x)
{
    const char *f = rd->file;
    int line = r->line;
    memset(x, 0, sizeof *x);
    x->line = line;
    const char *rel = r->given[C_DESIGN] ? r->design : rd->default_design;
    int st = row_design(rd, r, rel, x);
    if (st) return st;
    for (int i = 0; i < r->n_over; i++) {
        if ((st = sw_design_set(&x->design, r->over[i]->key, r->over_val[i])))
            return sw__seterr(st, "%s:%d:%d: %s", f, line, r->over_col[i], sw_errmsg());
        snprintf(x->override_key[i], sizeof x->override_key[i], "%s", r->over[i]->key);
    }
    x->n_overrides = r->n_over;
    if (r->given[C_SLOPE] && (st = sw_design_set(&x->design, "anchor.slope_deg", r->num[C_SLOPE])))
        return sw__seterr(st, "%s:%d:%d: slope_deg: %s", f, line, r->col[C_SLOPE], sw_errmsg());
    if (r->given[C_MOTOR] && (st = sw_design_set(&x->design, "motor.speed_rps", r->num[C_MOTOR])))
        return sw__seterr(st, "%s:%d:%d: motor_rps: %s", f, line, r->col[C_MOTOR], sw_errmsg());
    if ((st = sw_design_validate(&x->design)))
        return sw__seterr(st, "%s:%d: the row's design: %s", f, line, sw_errmsg());

    /* the measurement */
    int stuck_given = r->given[C_STUCK];
    if (!r->given[C_SPEED] && !(stuck_given && r->stuck))
        return sw__seterr(SW_ERR_PARSE, "%s:%d: no speed_mm_s (the measured mean speed; 0 or stuck=true for a robot "
                          "that did not move)", f, line);
    double v = r->given[C_SPEED] ? r->num[C_SPEED] : 0.0;
    if (v == 0) v = 0.0; /* "-0" too: a stuck row's speed is +0 (printed "0", not "-0") */
    if (v < 0)
        return sw__seterr(SW_ERR_RANGE, "%s:%d:%d: speed_mm_s = %g is negative (a speed is a magnitude; its "
                          "direction is heading_deg)", f, line, r->col[C_SPEED], v);
    x->stuck = stuck_given ? r->stuck : v == 0.0;
    if (x->stuck && v > 0)
        return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: stuck is true but speed_mm_s is %g", f, line, r->col[C_STUCK], v);
    if (!x->stuck && v == 0)
        return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: stuck is false but speed_mm_s is 0", f, line, r->col[C_STUCK]);
    x->speed = v * 1e-3;
    if (!r->given[C_SD] && !x->stuck)
        return sw__seterr(SW_ERR_PARSE, "%s:%d: no sd_mm_s (the standard deviation of the trials)", f, line);
    double sd = r->given[C_SD] ? r->num[C_SD] : 0.0;
    if (sd == 0) sd = 0.0; /* -0 as above */
    if (sd < 0) return sw__seterr(SW_ERR_RANGE, "%s:%d:%d: sd_mm_s = %g is negative", f, line, r->col[C_SD], sd);
    if (!x->stuck && !(sd > 0))
        return sw__seterr(SW_ERR_RANGE, "%s:%d:%d: sd_mm_s must be > 0 for a robot that moved (the residuals "
                          "are in units of it)", f, line, r->col[C_SD]);
    x->speed_sd = sd * 1e-3;
    x->trials = 1;
    if (r->given[C_TRIALS]) {
        double t = r->num[C_TRIALS];
        if (!(t >= 1 && t <= 1e6 && t == floor(t)))
            return sw__seterr(SW_ERR_RANGE, "%s:%d:%d: trials = %g is not a whole number >= 1", f, line,
                              r->col[C_TRIALS], t);
        x->trials = (int)t;
    }
    x->heading = x->heading_sd = NAN;
    if (r->given[C_HEADING]) {
        if (x->stuck)
            return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: heading_deg on a row where the robot did not move", f, line,
                              r->col[C_HEADING]);
        x->heading = r->num[C_HEADING] * SW_DEG;
    }
    if (r->given[C_HEADING_SD]) {
        if (!r->given[C_HEADING])
            return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: heading_sd_deg without heading_deg", f, line,
                              r->col[C_HEADING_SD]);
        if (!(r->num[C_HEADING_SD] > 0))
            return sw__seterr(SW_ERR_RANGE, "%s:%d:%d: heading_sd_deg = %g must be > 0", f, line,
                              r->col[C_HEADING_SD], r->num[C_HEADING_SD]);
        x->heading_sd = r->num[C_HEADING_SD] * SW_DEG;
    }
    return SW_OK;
}

/* A column's text value into r (CSV fields; YAML scalars go through the
 * YAML checks first and arrive here as text too). */
static int put_value(reader *rd, raw_row *r, int kind, const sw_key_info *key, const char *name, const char *t,
                     int col)
{
    if (kind == C_DESIGN) {
        if (strlen(t) >= sizeof r->design)
            return sw__seterr(SW_ERR_LIMIT, "%s:%d:%d: design path too long", rd->file, r->line, col);
        snprintf(r->design, sizeof r->design, "%s", t);
        r->given[C_DESIGN] = 1;
        r->col[C_DESIGN] = col;
        return SW_OK;
    }
    if (!*t) return SW_OK; /* left out */
    if (kind == C_STUCK) {
        if (parse_bool(t, &r->stuck))
            return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: stuck: expected true or false, got '%s'", rd->file, r->line,
                              col, t);
        r->given[C_STUCK] = 1;
        r->col[C_STUCK] = col;
        return SW_OK;
    }
    char *end;
    errno = 0;
    double v = strtod(t, &end);
    if (*end || end == t || (!isfinite(v) && errno != ERANGE)) /* "nan", "inf" */
        return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: %s: expected a number, got '%s'", rd->file, r->line, col, name, t);
    /* a subnormal (CSV "0x1p-1074", exact, so strtod gives no ERANGE) turns 0 in m/s or in sd/sqrt(trials) */
    if (errno == ERANGE || fpclassify(v) == FP_SUBNORMAL)
        return sw__seterr(SW_ERR_RANGE, "%s:%d:%d: %s = '%s' is outside the range of a double (magnitude "
                          "2.2e-308 to 1.8e308, or 0)", rd->file, r->line, col, name, t);
    if (kind == C_KEY) {
        if (r->n_over >= SW_EXPERIMENT_MAX_OVERRIDES)
            return sw__seterr(SW_ERR_LIMIT, "%s:%d:%d: more than %d design keys on one row", rd->file, r->line, col,
                              SW_EXPERIMENT_MAX_OVERRIDES);
        r->over[r->n_over] = key;
        r->over_val[r->n_over] = v;
        r->over_col[r->n_over++] = col;
        return SW_OK;
    }
    r->num[kind] = v;
    r->given[kind] = 1;
    r->col[kind] = col;
    return SW_OK;
}

static int add_row(sw_experiments *e, size_t *cap, const sw_experiment *x, const char *file, int line)
{
    if (e->n >= SW_EXPERIMENTS_MAX_ROWS)
        return sw__seterr(SW_ERR_LIMIT, "%s:%d: more than %d rows", file, line, SW_EXPERIMENTS_MAX_ROWS);
    if (e->n == *cap) {
        size_t nc = *cap ? 2 * *cap : 16;
        sw_experiment *p = sw__realloc(e->row, nc * sizeof *p);
        if (!p) return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", file);
        e->row = p;
        *cap = nc;
    }
    e->row[e->n++] = *x;
    return SW_OK;
}

/* ---- the CSV form ---------------------------------------------------------- */

#define MAX_COLS (C_KEY + SW_EXPERIMENT_MAX_OVERRIDES)

static int read_csv(reader *rd, sw_experiments *e, const char *text, size_t len)
{
    sw__csv csv;
    sw__csv_init(&csv, rd->file, text, len);
    char *field[MAX_COLS];
    int col[MAX_COLS], kind[MAX_COLS], ncol = -1, k, st;
    const sw_key_info *key[MAX_COLS];
    char name[MAX_COLS][64];
    size_t cap = 0;
    sw_experiment *x = sw__malloc(sizeof *x);
    raw_row *r = sw__malloc(sizeof *r);
    if (!x || !r) {
        st = sw__seterr(SW_ERR_NOMEM, "%s: out of memory", rd->file);
        goto out;
    }
    while ((st = sw__csv_next(&csv, field, col, MAX_COLS, &k)) == 1) {
        st = SW_OK;
        if (ncol < 0) {
            ncol = k;
            int have_speed = 0, have_sd = 0;
            for (int j = 0; j < k && !st; j++) {
                snprintf(name[j], sizeof name[j], "%s", field[j]);
                kind[j] = column_kind(field[j], &key[j]);
                if (kind[j] < 0) st = column_error(rd->file, csv.line, col[j], field[j], kind[j]);
                for (int i = 0; i < j && !st; i++)
                    if (kind[i] == kind[j] && (kind[j] != C_KEY || key[i] == key[j]))
                        st = sw__seterr(SW_ERR_PARSE, "%s:%d:%d: column '%s' is given twice (also column %d)",
                                        rd->file, csv.line, col[j], field[j], i + 1);
                have_speed |= kind[j] == C_SPEED;
                have_sd |= kind[j] == C_SD;
            }
            if (!st && (!have_speed || !have_sd))
                st = sw__seterr(SW_ERR_PARSE, "%s:%d: missing column%s %s%s%s (the measured mean speed and its "
                                "standard deviation)", rd->file, csv.line, !have_speed && !have_sd ? "s" : "",
                                have_speed ? "" : "speed_mm_s", !have_speed && !have_sd ? " and " : "",
                                have_sd ? "" : "sd_mm_s");
            if (st) break;
            continue;
        }
        if (k != ncol) {
            st = sw__seterr(SW_ERR_PARSE, "%s:%d: %d fields, the header has %d", rd->file, csv.line, k, ncol);
            break;
        }
        memset(r, 0, sizeof *r);
        r->line = csv.line;
        for (int j = 0; j < k && !st; j++) st = put_value(rd, r, kind[j], key[j], name[j], field[j], col[j]);
        if (!st) st = finish_row(rd, r, x);
        if (!st) st = add_row(e, &cap, x, rd->file, csv.line);
        if (st) break;
    }
    if (!st && ncol < 0) st = sw__seterr(SW_ERR_PARSE, "%s: empty (no header of column names)", rd->file);
out:
    sw__csv_free(&csv);
    free(x);
    free(r);
    return st;
}

/* ---- the YAML form --------------------------------------------------------- */

static int yaml_value(reader *rd, raw_row *r, struct fy_node *kn, struct fy_node *v, const char *name)
{
    const sw_key_info *key;
    int kind = column_kind(name, &key), line, col;
    sw__yaml_node_pos(kn, &line, &col);
    if (kind < 0) return column_error(rd->file, line, col, name, kind);
    if (r->given[kind] && kind != C_KEY)
        return sw__yaml_err(rd->file, kn, SW_ERR_PARSE, "'%s' is given twice (also at column %d)", name, r->col[kind]);
    int vl, vc;
    sw__yaml_node_pos(v, &vl, &vc);
    char text[1024];
    int st;
    if (kind == C_DESIGN) {
        st = sw__yaml_string(rd->file, v, name, text, sizeof text);
    } else if (kind == C_STUCK) {
        const char *t;
        size_t n;
        int tagged;
        st = sw__yaml_scalar_text(rd->file, v, name, "true or false", "tag:yaml.org,2002:bool", NULL, &t, &n, &tagged);
        if (!st) snprintf(text, sizeof text, "%.*s", (int)n, t);
    } else {
        double x;
        st = sw__yaml_number(rd->file, v, name, &x);
        if (!st) snprintf(text, sizeof text, "%.17g", x);
    }
    if (st) return st;
    return put_value(rd, r, kind, key, name, text, vc);
}

static int read_yaml(reader *rd, sw_experiments *e, const char *text, size_t len)
{
    sw__yaml_doc y;
    struct fy_node *root, *rows = NULL;
    int st = sw__yaml_open(&y, text, len, rd->file, "experiments", &root);
    if (st) return st;
    sw__yaml_seen seen = {.n = 0};
    void *it = NULL;
    struct fy_node_pair *p;
    sw_experiment *x = sw__malloc(sizeof *x);
    raw_row *r = sw__malloc(sizeof *r);
    size_t cap = 0;
    if (!x || !r) {
        st = sw__seterr(SW_ERR_NOMEM, "%s: out of memory", rd->file);
        goto out;
    }
    while (!st && (p = fy_node_mapping_iterate(root, &it))) {
        struct fy_node *kn = fy_node_pair_key(p), *v = fy_node_pair_value(p);
        char key[96];
        if ((st = sw__yaml_key(rd->file, kn, NULL, &seen, key, sizeof key))) break;
        if (!strcmp(key, "design")) {
            st = sw__yaml_string(rd->file, v, key, rd->default_design, sizeof rd->default_design);
            sw__yaml_node_pos(v, &rd->default_line, &rd->default_col);
        } else if (!strcmp(key, "rows")) {
            rows = v;
        } else if (strcmp(key, "notes") != 0) {
            st = sw__yaml_err(rd->file, kn, SW_ERR_PARSE, "unknown key '%s' (an experiments file has design, notes "
                              "and rows)", key);
        }
    }
    if (st) goto out;
    if (!rows || fy_node_get_type(rows) != FYNT_SEQUENCE || fy_node_sequence_item_count(rows) == 0) {
        st = sw__yaml_expected(rd->file, rows ? rows : root, "rows", "a sequence of rows (mappings of column: value)",
                               "");
        goto out;
    }
    void *ri = NULL;
    struct fy_node *row;
    while (!st && (row = fy_node_sequence_iterate(rows, &ri))) {
        if (fy_node_get_type(row) != FYNT_MAPPING) {
            st = sw__yaml_expected(rd->file, row, "rows", "a mapping of column: value", "");
            break;
        }
        memset(r, 0, sizeof *r);
        int col;
        sw__yaml_node_pos(row, &r->line, &col);
        sw__yaml_seen rs = {.n = 0};
        void *ci = NULL;
        struct fy_node_pair *cp;
        while (!st && (cp = fy_node_mapping_iterate(row, &ci))) {
            char name[96];
            if ((st = sw__yaml_key(rd->file, fy_node_pair_key(cp), NULL, &rs, name, sizeof name))) break;
            st = yaml_value(rd, r, fy_node_pair_key(cp), fy_node_pair_value(cp), name);
        }
        if (!st) st = finish_row(rd, r, x);
        if (!st) st = add_row(e, &cap, x, rd->file, r->line);
    }
out:
    sw__yaml_close(&y);
    free(x);
    free(r);
    return st;
}

/* ---- loading ------------------------------------------------------------------ */

/* YAML when the first line that is not blank or a comment is a mapping key
 * ("rows:", "design:", "notes:") or starts a JSON object; else CSV. */
static int looks_yaml(const char *t, size_t n)
{
    size_t i = 0;
    if (n >= 3 && !memcmp(t, "\xEF\xBB\xBF", 3)) i = 3;
    while (i < n) {
        size_t j = i;
        while (j < n && (t[j] == ' ' || t[j] == '\t' || t[j] == '\r')) j++;
        if (j < n && t[j] != '\n' && t[j] != '#') {
            if (t[j] == '{' || (n - j >= 3 && !memcmp(t + j, "---", 3))) return 1;
            size_t e = j;
            while (e < n && t[e] != '\n' && t[e] != ',' && t[e] != ':') e++;
            return e < n && t[e] == ':';
        }
        while (j < n && t[j] != '\n') j++;
        i = j + 1;
    }
    return 0;
}

int sw_experiments_load(sw_experiments *out, const char *path)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_experiments_load: out is NULL");
    memset(out, 0, sizeof *out);
    char *text;
    size_t len;
    int st = sw__read_text_file(path, "experiments", &text, &len);
    if (st) return st;
    if ((st = sw__check_utf8(path, text, len))) {
        free(text);
        return st;
    }
    sw_experiments e;
    memset(&e, 0, sizeof e);
    snprintf(e.path, sizeof e.path, "%s", path);
    sw__sha256_hex(text, len, e.sha256);
    reader *rd = sw__calloc(1, sizeof *rd);
    if (!rd) {
        free(text);
        return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", path);
    }
    rd->file = path;
    const char *slash = strrchr(path, '/');
    if (slash) snprintf(rd->dir, sizeof rd->dir, "%.*s", (int)(slash - path), path);
    if (slash == path) snprintf(rd->dir, sizeof rd->dir, "/");
    st = looks_yaml(text, len) ? read_yaml(rd, &e, text, len) : read_csv(rd, &e, text, len);
    if (!st && e.n == 0) st = sw__seterr(SW_ERR_PARSE, "%s: no rows", path);
    free(rd);
    free(text);
    if (st) {
        free(e.row);
        return st;
    }
    *out = e;
    return SW_OK;
}

void sw_experiments_free(sw_experiments *e)
{
    if (!e) return;
    free(e->row);
    e->row = NULL;
    e->n = 0;
}

/* ---- the model beside the rows ---------------------------------------------- */

size_t sw_experiments_residual_count(const sw_experiments *e)
{
    size_t n = e ? e->n : 0;
    for (size_t i = 0; e && i < e->n; i++) n += !isnan(e->row[i].heading_sd);
    return n;
}

/* sigma of a stuck row given sd 0: the median sigma of the moving rows,
 * else 1 mm/s (docs/experiments.md). */
static double stuck_sigma(const sw_experiments *e)
{
    double *s = sw__malloc(e->n * sizeof *s);
    size_t m = 0;
    for (size_t i = 0; s && i < e->n; i++)
        if (!e->row[i].stuck) s[m++] = e->row[i].speed_sd / sqrt((double)e->row[i].trials);
    double med = 1e-3;
    if (m) {
        for (size_t i = 1; i < m; i++) /* insertion sort: m is small */
            for (size_t j = i; j > 0 && s[j - 1] > s[j]; j--) {
                double t = s[j];
                s[j] = s[j - 1];
                s[j - 1] = t;
            }
        med = m % 2 ? s[m / 2] : 0.5 * (s[m / 2 - 1] + s[m / 2]);
    }
    free(s);
    return med;
}

static void residual_of(const sw_experiment *x, sw_experiment_eval *v, double sig_stuck)
{
    const sw_steady_result *m = &v->model;
    v->sigma = x->stuck && !(x->speed_sd > 0) ? sig_stuck : x->speed_sd / sqrt((double)x->trials);
    v->heading_residual = isnan(x->heading_sd) ? NAN : 0.0;
    v->stick_slip = v->status == SW_ERR_NO_STEADY && m->stick_margin < 0;
    if (v->stick_slip) { /* it starts, at no steady speed: moving at an unknown speed */
        v->verdict_ok = !x->stuck;
        v->residual = x->stuck ? 0.0 : -x->speed / v->sigma;
        return;
    }
    if (v->status != SW_OK) {
        v->residual = NAN;
        v->verdict_ok = 0;
        if (!isnan(x->heading_sd)) v->heading_residual = NAN;
        return;
    }
    v->verdict_ok = (m->stuck != 0) == (x->stuck != 0);
    if (x->stuck) {
        v->residual = m->stuck ? 0.0 : m->speed / v->sigma;
    } else if (m->stuck) {
        double mg = x->design.mass * SW_G;
        v->residual = (-m->wave_bound * m->stick_margin / mg - x->speed) / v->sigma;
    } else {
        v->residual = (m->speed - x->speed) / v->sigma;
        if (!isnan(x->heading_sd)) {
            double dh = remainder(m->heading - x->heading, 2 * SW_PI);
            v->heading_residual = dh / (x->heading_sd / sqrt((double)x->trials));
        }
    }
}

int sw_experiments_evaluate(const sw_experiments *e, const sw_terrain *t, const sw_model_options *o, int threads,
                            sw_experiment_eval *out)
{
    if (!e || !t || !o || !out) return sw__seterr(SW_ERR_INVALID, "sw_experiments_evaluate: NULL argument");
    int st = sw_model_options_validate(o);
    if (st) return st;
    if ((st = sw_terrain_validate(t))) return st;
    for (size_t i = 0; i < e->n; i++)
        if (e->row[i].design.mass_auto)
            return sw__seterr(SW_ERR_INVALID, "%s:%d: the row's design has mass_g: auto, not resolved to a mass "
                              "(sw_parts_resolve_mass)", e->path, e->row[i].line);
    double sig_stuck = stuck_sigma(e);
    long n = (long)e->n;
    int nt = threads > 0 ? threads : omp_get_max_threads();
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt) if (n > 1)
    for (long i = 0; i < n; i++) {
        sw_experiment_eval *v = &out[i];
        memset(v, 0, sizeof *v);
        v->status = sw_steady_solve(&v->model, &e->row[i].design, t, o);
        residual_of(&e->row[i], v, sig_stuck);
    }
    for (long i = 0; i < n; i++)
        if (out[i].status != SW_OK && !out[i].stick_slip)
            return sw__seterr(out[i].status, "%s:%d: no steady state on %s: %s", e->path, e->row[i].line, t->name,
                              out[i].model.message);
    return SW_OK;
}

double sw_experiments_chi2(const sw_experiments *e, const sw_experiment_eval *ev)
{
    double c = 0;
    for (size_t i = 0; e && ev && i < e->n; i++) {
        c += ev[i].residual * ev[i].residual;
        if (!isnan(e->row[i].heading_sd)) c += ev[i].heading_residual * ev[i].heading_residual;
    }
    return c;
}
