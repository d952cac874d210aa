/* The reader side of the study database (sidewind/study.h: sw_study_db_*):
 * opening a database read-only, its plan's names and counts, one value of a
 * case, a case's objective as sw_optimize() computes it, the summary
 * (bests per terrain) and the CSV export.  A file of its own because
 * reading never writes: db.c creates, fills, checks and merges databases,
 * and both share the SQLite helpers of study/db.h. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sqlite3.h>

#include "base/internal.h"
#include "optimize/objective.h"
#include "sidewind/text.h"
#include "study/db.h"

/* ---- the reader -------------------------------------------------------------------------- */

struct sw_study_db {
    sqlite3 *db;
    char path[4096];
    char name[SW_NAME_MAX + 64], objective[SW_OBJ_TEXT_MAX], hash[64];
    sw_objective obj; /* the objective parsed (n_terms 0: not one this build reads) */
    char term_col[SW_OBJ_MAX_TERMS][SW_OPT_KEY_MAX]; /* each term's column, or "NULL" */
    long n_cases, n_results, n_done;
    int n_vars, n_terrains, shard, n_shards, n_phi, n_psi, version;
    char (*var)[SW_OPT_KEY_MAX];
    char (*terrain)[64];
    double *weight;
};

static int load_names(sw_study_db *d)
{
    sqlite3_stmt *q = NULL;
    long long n = 0;
    int st = sw__db_query_int(d->db, d->path, "SELECT count(*) FROM variables", &n);
    if (st) return st;
    if (n < 1 || n > SW_OPT_MAX_VARS) return sw__seterr(SW_ERR_PARSE, "%s: %lld variables", d->path, n);
    d->n_vars = (int)n;
    if ((st = sw__db_query_int(d->db, d->path, "SELECT count(*) FROM terrains", &n))) return st;
    if (n < 1 || n > SW_OPT_MAX_TERRAINS) return sw__seterr(SW_ERR_PARSE, "%s: %lld terrains", d->path, n);
    d->n_terrains = (int)n;
    if ((st = sw__db_query_int(d->db, d->path, "SELECT count(*) FROM cases", &n))) return st;
    d->n_cases = (long)n;
    if ((st = sw__db_query_int(d->db, d->path, "SELECT count(*) FROM results", &n))) return st;
    d->n_results = (long)n;
    if ((st = sw__db_query_int(d->db, d->path, "SELECT count(DISTINCT case_id) FROM results", &n))) return st;
    d->n_done = (long)n;
    d->var = sw__calloc((size_t)d->n_vars, sizeof *d->var);
    d->terrain = sw__calloc((size_t)d->n_terrains, sizeof *d->terrain);
    d->weight = sw__calloc((size_t)d->n_terrains, sizeof *d->weight);
    if (!d->var || !d->terrain || !d->weight) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    if (sqlite3_prepare_v2(d->db, "SELECT idx, key FROM variables ORDER BY idx", -1, &q, NULL) != SQLITE_OK)
        return sw__db_fail(d->db, SW_ERR_PARSE, d->path, "variables");
    int rc, i = 0;
    while ((rc = sqlite3_step(q)) == SQLITE_ROW && i < d->n_vars) {
        const unsigned char *t = sqlite3_column_text(q, 1);
        if (sqlite3_column_int(q, 0) != i || !t) break;
        snprintf(d->var[i++], sizeof d->var[0], "%s", (const char *)t);
    }
    sqlite3_finalize(q);
    if (i != d->n_vars) return sw__seterr(SW_ERR_PARSE, "%s: the variables table is not 0..%d", d->path, d->n_vars - 1);
    if (sqlite3_prepare_v2(d->db, "SELECT idx, name, weight FROM terrains ORDER BY idx", -1, &q, NULL) != SQLITE_OK)
        return sw__db_fail(d->db, SW_ERR_PARSE, d->path, "terrains");
    i = 0;
    while ((rc = sqlite3_step(q)) == SQLITE_ROW && i < d->n_terrains) {
        const unsigned char *t = sqlite3_column_text(q, 1);
        if (sqlite3_column_int(q, 0) != i || !t) break;
        d->weight[i] = sqlite3_column_double(q, 2);
        snprintf(d->terrain[i++], sizeof d->terrain[0], "%s", (const char *)t);
    }
    sqlite3_finalize(q);
    if (i != d->n_terrains)
        return sw__seterr(SW_ERR_PARSE, "%s: the terrains table is not 0..%d", d->path, d->n_terrains - 1);
    return SW_OK;
}

/* The stored objective, parsed against the database's terrains, and the
 * column each term reads (a quantity that is no column of this schema
 * reads NULL: the cases have no objective value then). */
static void objective_columns(sw_study_db *d)
{
    const char *tn[SW_OPT_MAX_TERRAINS];
    for (int k = 0; k < d->n_terrains; k++) tn[k] = d->terrain[k];
    if (sw_objective_parse(&d->obj, d->objective, d->n_terrains, tn) != SW_OK) {
        d->obj.n_terms = 0;
        sw_errclear();
    }
    for (int i = 0; i < d->obj.n_terms; i++) {
        int col = sw__study_column_index(d->obj.terms[i].quantity);
        snprintf(d->term_col[i], sizeof d->term_col[i], "%s",
                 col >= 0 && sw__study_column_since(col) <= d->version ? sw_study_result_column(col) : "NULL");
    }
}

int sw_study_db_open(sw_study_db **out, const char *path)
{
    if (!out || !path) return sw__seterr(SW_ERR_INVALID, "sw_study_db_open: NULL argument");
    *out = NULL;
    sw_study_db *d = sw__calloc(1, sizeof *d);
    if (!d) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    snprintf(d->path, sizeof d->path, "%s", path);
    int st = sw__db_open_existing(&d->db, path, SQLITE_OPEN_READONLY);
    if (!st) st = sw__db_check(d->db, path, d->hash, sizeof d->hash, &d->shard, &d->n_shards, &d->version);
    if (!st) st = sw__db_meta_get(d->db, path, "study_name", d->name, sizeof d->name);
    if (!st) st = sw__db_meta_get(d->db, path, "objective", d->objective, sizeof d->objective);
    if (!st) st = load_names(d);
    if (!st) objective_columns(d);
    char res[64];
    if (!st) st = sw__db_meta_get(d->db, path, "resolution", res, sizeof res);
    if (!st && sscanf(res, "%d %d", &d->n_phi, &d->n_psi) != 2)
        st = sw__seterr(SW_ERR_PARSE, "%s: meta resolution '%s' is not two numbers", path, res);
    if (st) {
        sw_study_db_free(d);
        return st;
    }
    *out = d;
    return SW_OK;
}

void sw_study_db_free(sw_study_db *d)
{
    if (!d) return;
    sqlite3_close(d->db);
    free(d->var);
    free(d->terrain);
    free(d->weight);
    free(d);
}

const char *sw_study_db_name(const sw_study_db *d) { return d ? d->name : NULL; }
const char *sw_study_db_objective(const sw_study_db *d) { return d ? d->objective : NULL; }
long sw_study_db_case_count(const sw_study_db *d) { return d ? d->n_cases : 0; }
int sw_study_db_var_count(const sw_study_db *d) { return d ? d->n_vars : 0; }
int sw_study_db_terrain_count(const sw_study_db *d) { return d ? d->n_terrains : 0; }
long sw_study_db_result_count(const sw_study_db *d) { return d ? d->n_results : 0; }
long sw_study_db_done_count(const sw_study_db *d) { return d ? d->n_done : 0; }
int sw_study_db_schema_version(const sw_study_db *d) { return d ? d->version : 0; }
const char *sw_study_db_var_key(const sw_study_db *d, int i) { return d && i >= 0 && i < d->n_vars ? d->var[i] : NULL; }
void sw_study_db_resolution(const sw_study_db *d, int *n_phi, int *n_psi)
{
    if (n_phi) *n_phi = d ? d->n_phi : 0;
    if (n_psi) *n_psi = d ? d->n_psi : 0;
}

double sw_study_db_terrain_weight(const sw_study_db *d, int k)
{
    return d && k >= 0 && k < d->n_terrains ? d->weight[k] : NAN;
}

const char *sw_study_db_terrain_name(const sw_study_db *d, int k)
{
    return d && k >= 0 && k < d->n_terrains ? d->terrain[k] : NULL;
}

int sw_study_db_value(double *out, char *status, size_t cap, sw_study_db *d, long id, int k, const char *column)
{
    if (!out || !d || !column) return sw__seterr(SW_ERR_INVALID, "sw_study_db_value: NULL argument");
    *out = NAN;
    if (status && cap) status[0] = '\0';
    if (id < 0 || id >= d->n_cases || k < 0 || k >= d->n_terrains)
        return sw__seterr(SW_ERR_INVALID, "case %ld, terrain %d: out of range (%ld cases, %d terrains)", id, k,
                          d->n_cases, d->n_terrains);
    int var = -1, col = sw__study_column_index(column);
    for (int i = 0; i < d->n_vars; i++)
        if (!strcmp(d->var[i], column)) var = i;
    if (var < 0 && col < 0) return sw__seterr(SW_ERR_INVALID, "'%s' is neither a result column nor a variable", column);
    char sql[256];
    snprintf(sql, sizeof sql, "SELECT status, %s FROM results WHERE case_id = ?1 AND terrain = ?2",
             col >= 0 && sw__study_column_since(col) <= d->version ? sw_study_result_column(col) : "NULL");
    sqlite3_stmt *q = NULL;
    if (sqlite3_prepare_v2(d->db, sql, -1, &q, NULL) != SQLITE_OK) return sw__db_fail(d->db, SW_ERR_IO, d->path, "query");
    int st = SW_OK;
    if (sqlite3_bind_int64(q, 1, id) != SQLITE_OK || sqlite3_bind_int(q, 2, k) != SQLITE_OK) st = SW_ERR_IO;
    int rc = st ? SQLITE_ERROR : sqlite3_step(q);
    if (rc == SQLITE_ROW) {
        const unsigned char *t = sqlite3_column_text(q, 0);
        if (status && cap) snprintf(status, cap, "%s", t ? (const char *)t : "");
        if (col >= 0) *out = sw__db_col_real(q, 1);
    } else if (rc != SQLITE_DONE) {
        st = sw__db_fail(d->db, SW_ERR_IO, d->path, "query");
    }
    sqlite3_finalize(q);
    if (st || var < 0) return st;
    if (sqlite3_prepare_v2(d->db, "SELECT value FROM inputs WHERE case_id = ?1 AND var = ?2", -1, &q, NULL) !=
        SQLITE_OK)
        return sw__db_fail(d->db, SW_ERR_IO, d->path, "query");
    if (sqlite3_bind_int64(q, 1, id) != SQLITE_OK || sqlite3_bind_int(q, 2, var) != SQLITE_OK) st = SW_ERR_IO;
    rc = st ? SQLITE_ERROR : sqlite3_step(q);
    if (rc == SQLITE_ROW) *out = sw__db_col_real(q, 0);
    else if (rc != SQLITE_DONE) st = sw__db_fail(d->db, SW_ERR_IO, d->path, "query");
    sqlite3_finalize(q);
    return st;
}

/* ---- per-case objective ------------------------------------------------------------------- */

/* What sw_optimize() calls the objective, from a case's rows: each term's
 * stored value per terrain (stuck: speed and body lengths per cycle 0,
 * cost of transport infinite, as the optimizer sees them), combined by the
 * optimizer's one formula; NaN if a terrain failed or has no result. */
typedef struct case_acc {
    int rows, failed, worst;
    double w[SW_OPT_MAX_TERRAINS];
    double v[SW_OBJ_MAX_TERMS][SW_OPT_MAX_TERRAINS]; /* per term and terrain (the row's) */
} case_acc;

static void acc_reset(case_acc *a) { memset(a, 0, sizeof *a); }

/* The result on terrain k: row q's columns from `first` on are the terms'. */
static void acc_add(case_acc *a, const sw_study_db *d, int k, int status, sqlite3_stmt *q, int first)
{
    a->rows++;
    if (status > a->worst) a->worst = status;
    if (status != SW_CASE_OK && status != SW_CASE_STUCK) {
        a->failed = 1;
        return;
    }
    int stuck = status == SW_CASE_STUCK;
    a->w[k] = d->weight[k];
    for (int i = 0; i < d->obj.n_terms; i++) {
        const char *qn = d->obj.terms[i].quantity;
        double v = sw__db_col_real(q, first + i);
        if (stuck && (!strcmp(qn, "speed_mm_s") || !strcmp(qn, "body_lengths_per_cycle"))) v = 0;
        if (stuck && !strcmp(qn, "cost_of_transport")) v = INFINITY;
        a->v[i][k] = v;
    }
}

static double acc_get(void *ctx, int term, int k)
{
    const case_acc *a = ctx;
    return a->v[term][k < 0 ? 0 : k]; /* a design quantity: the same on every row */
}

/* The study's objective over the case's terrains (optimize/objective.h). */
static double acc_objective(const case_acc *a, const sw_study_db *d)
{
    if (a->failed || a->rows != d->n_terrains || d->obj.n_terms < 1) return NAN;
    return sw__objective_combine(&d->obj, d->n_terrains, a->w, acc_get, (void *)a);
}

/* ", col, col" of the objective's terms. */
static void term_columns(const sw_study_db *d, char *buf, size_t cap)
{
    size_t u = 0;
    buf[0] = '\0';
    for (int i = 0; i < d->obj.n_terms && u < cap; i++) u += (size_t)snprintf(buf + u, cap - u, ", %s", d->term_col[i]);
}


/* Terrain k and status s of a results row, checked against the database. */
static int result_row(sqlite3_stmt *q, const sw_study_db *d, long id, int *k, int *s)
{
    *k = sqlite3_column_int(q, 1);
    const unsigned char *t = sqlite3_column_text(q, 2);
    *s = t ? sw__study_status_from_str((const char *)t) : -1;
    if (*k < 0 || *k >= d->n_terrains || *s < 0)
        return sw__seterr(SW_ERR_PARSE, "%s: case %ld has a malformed result", d->path, id);
    return SW_OK;
}


int sw_study_db_case(double *objective, char *status, char *kind, size_t cap, double *x, sw_study_db *d, long id)
{
    if (!d) return sw__seterr(SW_ERR_INVALID, "sw_study_db_case: NULL argument");
    if (objective) *objective = NAN;
    if (status && cap) status[0] = '\0';
    if (kind && cap) kind[0] = '\0';
    if (id < 0 || id >= d->n_cases) return sw__seterr(SW_ERR_INVALID, "case %ld: out of range", id);
    sqlite3_stmt *q = NULL;
    char cols[SW_OBJ_MAX_TERMS * (SW_OPT_KEY_MAX + 2) + 8], sql[sizeof cols + 128];
    term_columns(d, cols, sizeof cols);
    snprintf(sql, sizeof sql, "SELECT case_id, terrain, status%s FROM results WHERE case_id = ?1 ORDER BY terrain", cols);
    if (sqlite3_prepare_v2(d->db, sql, -1, &q, NULL) != SQLITE_OK)
        return sw__db_fail(d->db, SW_ERR_IO, d->path, "query");
    int st = sqlite3_bind_int64(q, 1, id) == SQLITE_OK ? SW_OK : SW_ERR_IO, rc;
    case_acc a;
    acc_reset(&a);
    while (!st && (rc = sqlite3_step(q)) == SQLITE_ROW) {
        int k, s;
        if ((st = result_row(q, d, id, &k, &s))) break;
        acc_add(&a, d, k, s, q, 3);
    }
    if (!st && rc != SQLITE_DONE) st = sw__db_fail(d->db, SW_ERR_IO, d->path, "query");
    sqlite3_finalize(q);
    if (st) return st;
    if (objective) *objective = acc_objective(&a, d);
    if (status && cap && a.rows) snprintf(status, cap, "%s", sw_case_status_str((sw_case_status)a.worst));
    if (sqlite3_prepare_v2(d->db, "SELECT kind FROM cases WHERE id = ?1", -1, &q, NULL) != SQLITE_OK)
        return sw__db_fail(d->db, SW_ERR_IO, d->path, "query");
    if (sqlite3_bind_int64(q, 1, id) == SQLITE_OK && sqlite3_step(q) == SQLITE_ROW && kind && cap) {
        const unsigned char *t = sqlite3_column_text(q, 0);
        snprintf(kind, cap, "%s", t ? (const char *)t : "");
    }
    sqlite3_finalize(q);
    for (int i = 0; x && i < d->n_vars && !st; i++) {
        char sname[8];
        st = sw_study_db_value(&x[i], sname, sizeof sname, d, id, 0, d->var[i]);
    }
    return st;
}

static void best_update(sw_study_best *b, long id, double v, int minimize)
{
    if (!isfinite(v)) return;
    if (b->id < 0 || (minimize ? v < b->value : v > b->value)) {
        b->id = id;
        b->value = v;
    }
}

int sw_study_db_summary(sw_study_summary *out, sw_study_db *d)
{
    if (!out || !d) return sw__seterr(SW_ERR_INVALID, "sw_study_db_summary: NULL argument");
    memset(out, 0, sizeof *out);
    out->cases = d->n_cases;
    out->done = d->n_done;
    out->results = d->n_results;
    out->n_terrains = d->n_terrains;
    sw_study_best none = {-1, NAN};
    out->objective = none;
    for (int k = 0; k < SW_OPT_MAX_TERRAINS; k++) out->fastest[k] = out->farthest[k] = out->cheapest[k] = none;
    sqlite3_stmt *q = NULL;
    /* the case's buildability margin (schema 3): a case whose parts cannot
     * be built is no best case (as optimize enforces buildability_margin >= 0) */
    char cols[SW_OBJ_MAX_TERMS * (SW_OPT_KEY_MAX + 2) + 8], sql[sizeof cols + 320];
    term_columns(d, cols, sizeof cols);
    snprintf(sql, sizeof sql, "SELECT case_id, terrain, status, speed_mm_s, body_lengths_per_cycle, "
                              "cost_of_transport, %s%s FROM results ORDER BY case_id, terrain",
             d->version >= 3 ? "buildability_margin" : "NULL", cols);
    if (sqlite3_prepare_v2(d->db, sql, -1, &q, NULL) != SQLITE_OK)
        return sw__db_fail(d->db, SW_ERR_IO, d->path, "query");
    int st = SW_OK, rc, minimize = !d->obj.maximize, cur_bad = 0;
    long cur = -1;
    case_acc a;
    acc_reset(&a);
    while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
        long id = (long)sqlite3_column_int64(q, 0);
        int k, s;
        if ((st = result_row(q, d, id, &k, &s))) break;
        if (id != cur) {
            if (cur >= 0 && !cur_bad)
                best_update(&out->objective, cur, acc_objective(&a, d), minimize);
            acc_reset(&a);
            cur = id;
            cur_bad = 0;
        }
        double sp = sw__db_col_real(q, 3), bl = sw__db_col_real(q, 4), cot = sw__db_col_real(q, 5);
        double bm = sw__db_col_real(q, 6); /* NaN: not stored (older schema, or no result) */
        acc_add(&a, d, k, s, q, 7);
        out->count[k][s]++;
        if (bm < 0) {
            if (!cur_bad) out->unbuildable++;
            cur_bad = 1;
        }
        if (cur_bad) continue;
        best_update(&out->fastest[k], id, sp, 0);
        if (s == SW_CASE_OK) {
            best_update(&out->farthest[k], id, bl, 0);
            best_update(&out->cheapest[k], id, cot, 1);
        }
    }
    if (!st && rc != SQLITE_DONE) st = sw__db_fail(d->db, SW_ERR_IO, d->path, "query");
    if (!st && cur >= 0 && !cur_bad)
        best_update(&out->objective, cur, acc_objective(&a, d), minimize);
    sqlite3_finalize(q);
    return st;
}

/* ---- export -------------------------------------------------------------------------------- */

int sw_study_db_export_csv(sw_study_db *d, const char *path, int with_timing)
{
    if (!d || !path) return sw__seterr(SW_ERR_INVALID, "sw_study_db_export_csv: NULL argument");
    size_t nx = (size_t)(d->n_cases ? d->n_cases : 1) * (size_t)d->n_vars;
    double *x = sw__malloc(nx * sizeof *x);
    if (!x) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    for (size_t i = 0; i < nx; i++) x[i] = NAN;
    sqlite3_stmt *q = NULL;
    int st = SW_OK, rc;
    if (sqlite3_prepare_v2(d->db, "SELECT case_id, var, value FROM inputs", -1, &q, NULL) != SQLITE_OK) {
        free(x);
        return sw__db_fail(d->db, SW_ERR_IO, d->path, "reading the inputs");
    }
    while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
        long long id = sqlite3_column_int64(q, 0);
        int v = sqlite3_column_int(q, 1);
        if (id >= 0 && id < d->n_cases && v >= 0 && v < d->n_vars) x[id * d->n_vars + v] = sw__db_col_real(q, 2);
    }
    if (rc != SQLITE_DONE) st = sw__db_fail(d->db, SW_ERR_IO, d->path, "reading the inputs");
    sqlite3_finalize(q);
    q = NULL;
    char sql[2048];
    size_t u = (size_t)snprintf(sql, sizeof sql,
                                "SELECT r.case_id, c.generator, c.kind, c.row, r.terrain, r.status, r.message");
    for (int i = 0; i < SW_STUDY_NCOL; i++) /* a column the database's version has not: NULL */
        u += (size_t)snprintf(sql + u, sizeof sql - u, sw__study_column_since(i) <= d->version ? ", r.%s" : ", NULL AS %s",
                              sw_study_result_column(i));
    snprintf(sql + u, sizeof sql - u, " FROM results r JOIN cases c ON c.id = r.case_id ORDER BY r.case_id, r.terrain");
    if (!st && sqlite3_prepare_v2(d->db, sql, -1, &q, NULL) != SQLITE_OK)
        st = sw__db_fail(d->db, SW_ERR_IO, d->path, "reading the results");
    sw_atomic_file a = {.f = NULL};
    if (!st) st = sw_atomic_open(&a, path, "w");
    if (!st) {
        fputs("case,generator,kind,row", a.f);
        for (int i = 0; i < d->n_vars; i++) fprintf(a.f, ",%s", d->var[i]);
        fputs(",terrain,status,message", a.f);
        int ncol = with_timing ? SW_STUDY_NCOL : SW_STUDY_COL_ELAPSED;
        for (int i = 0; i < ncol; i++) fprintf(a.f, ",%s", sw_study_result_column(i));
        fputc('\n', a.f);
        char num[48];
        while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
            long long id = sqlite3_column_int64(q, 0);
            int k = sqlite3_column_int(q, 4);
            const unsigned char *kind = sqlite3_column_text(q, 2), *stt = sqlite3_column_text(q, 5),
                                *msg = sqlite3_column_text(q, 6);
            fprintf(a.f, "%lld,%d,%s,%lld", id, sqlite3_column_int(q, 1), kind ? (const char *)kind : "",
                    (long long)sqlite3_column_int64(q, 3));
            for (int i = 0; i < d->n_vars; i++) {
                sw__study_num(num, sizeof num, id >= 0 && id < d->n_cases ? x[id * d->n_vars + i] : NAN);
                fprintf(a.f, ",%s", num);
            }
            fprintf(a.f, ",%s,%s,", k >= 0 && k < d->n_terrains ? d->terrain[k] : "?", stt ? (const char *)stt : "");
            sw_csv_text(a.f, msg ? (const char *)msg : "");
            for (int i = 0; i < ncol; i++) {
                sw__study_num(num, sizeof num, sw__db_col_real(q, 7 + i));
                fprintf(a.f, ",%s", num);
            }
            fputc('\n', a.f);
        }
        if (rc != SQLITE_DONE) st = sw__db_fail(d->db, SW_ERR_IO, d->path, "reading the results");
        int cst = sw_atomic_commit(&a, !st);
        if (!st) st = cst;
    }
    sqlite3_finalize(q);
    free(x);
    return st;
}
