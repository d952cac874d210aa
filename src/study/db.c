/* The study database (issue 6): SQLite, one file per study (or per shard).
 *
 * Identification: PRAGMA application_id 'SWND', PRAGMA user_version = the
 * schema version, and a meta table (schema_version, study_hash, shard, ...).
 * A file without them, or failing SQLite's quick_check, is refused.
 * Tables: meta, variables, terrains, cases, inputs (the plan, written before
 * any case runs) and results (one row per case and terrain; PRIMARY KEY
 * (case_id, terrain), so a result can never be stored twice).
 * docs/study.md shows the schema and the reasons.  Every sqlite3 call's
 * return is checked; errors carry SQLite's message. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <sqlite3.h>

#include "base/internal.h"
#include "sidewind/quantities.h"
#include "sidewind/io.h"
#include "sidewind/version.h"
#include "study/db.h"

/* ---- result columns --------------------------------------------------------- */

/* The result columns, in the database's order: rows of the quantities
 * table (model/quantities.h, which computes each value), then elapsed_s. */
#define DB_COLUMNS(C)                                                                                     \
    C(SPEED) C(HEADING) C(AXIAL_SPEED) C(LATERAL_SPEED) C(RIDE_HEIGHT) C(SINKAGE) C(FOOT_DEPTH)            \
    C(BODY_LENGTHS_PER_CYCLE) C(WAVE_BOUND) C(EXCEEDS_WAVE_BOUND) C(POWER) C(TORQUE) C(COST_OF_TRANSPORT) \
    C(TORQUE_MARGIN) C(ROLL_MOMENT) C(ROLL_MOMENT_MGR) C(YAW_MOMENT) C(YAW_MOMENT_MGR) C(STICK_MARGIN)    \
    C(RESIDUAL) C(ITERATIONS) C(EVALUATIONS) C(MASS) C(BUILDABILITY_MARGIN)
#define C(id) SW_QROW_##id(SW_Q_NAME_OF),
static const char *const columns[SW_STUDY_NCOL] = {DB_COLUMNS(C) "elapsed_s"};
#undef C

/* The schema version that introduced each column: a database of an older
 * version has no such column, and reads as NULL (NaN) there. */
static int column_since(int i)
{
    if (!strcmp(columns[i], "mass_g") || !strcmp(columns[i], "buildability_margin")) return 3;
    return !strncmp(columns[i], "roll_moment_", 12) || !strncmp(columns[i], "yaw_moment_", 11) ? 2 : 1;
}

static int column_is_integer(int i)
{
    return !strcmp(columns[i], "exceeds_wave_bound") || !strcmp(columns[i], "iterations") ||
           !strcmp(columns[i], "evaluations");
}

const char *sw_study_result_column(int i) { return i >= 0 && i < SW_STUDY_NCOL ? columns[i] : NULL; }

static int column_index(const char *name)
{
    for (int i = 0; i < SW_STUDY_NCOL; i++)
        if (!strcmp(columns[i], name)) return i;
    return -1;
}

const char *sw_case_status_str(sw_case_status s)
{
    static const char *const names[SW_CASE_NSTATUS] = {"ok", "stuck", "invalid", "no_steady_state", "error"};
    return (unsigned)s < SW_CASE_NSTATUS ? names[s] : "unknown";
}

static int status_from_str(const char *s)
{
    for (int i = 0; i < SW_CASE_NSTATUS; i++)
        if (!strcmp(s, sw_case_status_str((sw_case_status)i))) return i;
    return -1;
}

void sw__study_result_values(double *v, sw_case_status st, const sw_steady_result *r, const sw_design *d,
                             double elapsed)
{
    for (int i = 0; i < SW_STUDY_NCOL; i++) v[i] = NAN;
    v[SW_STUDY_COL_ELAPSED] = elapsed;
    if (st != SW_CASE_OK && st != SW_CASE_STUCK) return;
    static const sw_qid q[] = {
#define C(id) SW_Q_##id,
        DB_COLUMNS(C)
#undef C
    };
    _Static_assert(sizeof q / sizeof q[0] == SW_STUDY_COL_ELAPSED, "every column but elapsed_s is a quantity");
    for (size_t i = 0; i < sizeof q / sizeof q[0]; i++) v[i] = sw_quantity_value(q[i], d, NULL, r);
}

void sw__study_num(char *buf, size_t cap, double v)
{
    if (isnan(v)) snprintf(buf, cap, "%s", "");
    else if (isinf(v)) snprintf(buf, cap, "%s", v > 0 ? "inf" : "-inf");
    else sw_format_scaled(buf, cap, v, 1.0);
}

/* ---- for the reader (db_read.c) ------------------------------------------------- */

int sw__study_column_since(int i) { return column_since(i); }
int sw__study_column_index(const char *name) { return column_index(name); }
int sw__study_status_from_str(const char *s) { return status_from_str(s); }


/* ---- small SQLite helpers ---------------------------------------------------------- */

int sw__db_fail(sqlite3 *db, int status, const char *path, const char *what)
{
    return sw__seterr(status, "%s: %s: %s", path, what, db ? sqlite3_errmsg(db) : "cannot open");
}

/* A failed statement's status: SW_ERR_WRITE where the database could not
 * be written (a full disk, an I/O error, a read-only or busy file: exit 1),
 * else SW_ERR_IO. */
static int sqlite_status(int rc)
{
    switch (rc & 0xff) {
    case SQLITE_FULL:
    case SQLITE_IOERR:
    case SQLITE_READONLY:
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
        return SW_ERR_WRITE;
    default:
        return SW_ERR_IO;
    }
}

static int exec(sqlite3 *db, const char *path, const char *sql)
{
    char *err = NULL;
    int rc = sqlite3_exec(db, sql, NULL, NULL, &err);
    if (rc == SQLITE_OK) return SW_OK;
    int st = sw__seterr(sqlite_status(rc), "%s: %s", path, err ? err : sqlite3_errstr(rc));
    sqlite3_free(err);
    return st;
}

/* One integer from a query (a PRAGMA), or an error. */
int sw__db_query_int(sqlite3 *db, const char *path, const char *sql, long long *out)
{
    sqlite3_stmt *q = NULL;
    int rc = sqlite3_prepare_v2(db, sql, -1, &q, NULL);
    if (rc != SQLITE_OK) return sw__db_fail(db, rc == SQLITE_NOTADB ? SW_ERR_PARSE : SW_ERR_IO, path, sql);
    rc = sqlite3_step(q);
    if (rc == SQLITE_ROW) *out = sqlite3_column_int64(q, 0);
    else *out = 0;
    int st = (rc == SQLITE_ROW || rc == SQLITE_DONE) ? SW_OK : sw__db_fail(db, SW_ERR_IO, path, sql);
    sqlite3_finalize(q);
    return st;
}

int sw__db_meta_get(sqlite3 *db, const char *path, const char *key, char *out, size_t cap)
{
    sqlite3_stmt *q = NULL;
    out[0] = '\0';
    if (sqlite3_prepare_v2(db, "SELECT value FROM meta WHERE key = ?1", -1, &q, NULL) != SQLITE_OK)
        return sw__db_fail(db, SW_ERR_PARSE, path, "no meta table (not a sidewind study database)");
    int st = SW_OK;
    if (sqlite3_bind_text(q, 1, key, -1, SQLITE_STATIC) != SQLITE_OK) st = sw__db_fail(db, SW_ERR_IO, path, "meta");
    int rc = st ? SQLITE_ERROR : sqlite3_step(q);
    if (rc == SQLITE_ROW) {
        const unsigned char *t = sqlite3_column_text(q, 0);
        snprintf(out, cap, "%s", t ? (const char *)t : "");
    } else if (rc == SQLITE_DONE) {
        st = sw__seterr(SW_ERR_PARSE, "%s: not a sidewind study database (meta has no '%s')", path, key);
    } else if (!st) {
        st = sw__db_fail(db, SW_ERR_IO, path, "reading meta");
    }
    sqlite3_finalize(q);
    return st;
}

static int meta_put(sqlite3_stmt *q, sqlite3 *db, const char *path, const char *key, const char *value)
{
    if (sqlite3_reset(q) != SQLITE_OK || sqlite3_bind_text(q, 1, key, -1, SQLITE_TRANSIENT) != SQLITE_OK ||
        sqlite3_bind_text(q, 2, value, -1, SQLITE_TRANSIENT) != SQLITE_OK || sqlite3_step(q) != SQLITE_DONE)
        return sw__db_fail(db, SW_ERR_WRITE, path, "writing meta");
    return SW_OK;
}

static int bind_real(sqlite3_stmt *q, int i, double v)
{
    return isnan(v) ? sqlite3_bind_null(q, i) : sqlite3_bind_double(q, i, v);
}

double sw__db_col_real(sqlite3_stmt *q, int i)
{
    return sqlite3_column_type(q, i) == SQLITE_NULL ? NAN : sqlite3_column_double(q, i);
}

/* ---- schema ---------------------------------------------------------------------- */

static int create_schema(sqlite3 *db, const char *path)
{
    char sql[4096];
    size_t u = (size_t)snprintf(sql, sizeof sql,
        "PRAGMA application_id = %d; PRAGMA user_version = %d;"
        "CREATE TABLE meta(key TEXT PRIMARY KEY NOT NULL, value TEXT NOT NULL) WITHOUT ROWID;"
        "CREATE TABLE variables(idx INTEGER PRIMARY KEY, key TEXT NOT NULL UNIQUE);"
        "CREATE TABLE terrains(idx INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE, weight REAL NOT NULL,"
        " definition TEXT NOT NULL);"
        "CREATE TABLE cases(id INTEGER PRIMARY KEY, generator INTEGER NOT NULL, kind TEXT NOT NULL,"
        " row INTEGER NOT NULL);"
        "CREATE TABLE inputs(case_id INTEGER NOT NULL REFERENCES cases(id), var INTEGER NOT NULL"
        " REFERENCES variables(idx), value REAL, PRIMARY KEY(case_id, var)) WITHOUT ROWID;"
        "CREATE TABLE results(case_id INTEGER NOT NULL REFERENCES cases(id), terrain INTEGER NOT NULL"
        " REFERENCES terrains(idx), status TEXT NOT NULL, message TEXT NOT NULL",
        SW_STUDY_APPLICATION_ID, SW_STUDY_SCHEMA_VERSION);
    for (int i = 0; i < SW_STUDY_NCOL && u < sizeof sql; i++)
        u += (size_t)snprintf(sql + u, sizeof sql - u, ", %s %s", columns[i],
                              column_is_integer(i) ? "INTEGER" : "REAL");
    if (u < sizeof sql) snprintf(sql + u, sizeof sql - u, ", PRIMARY KEY(case_id, terrain)) WITHOUT ROWID;");
    return exec(db, path, sql);
}

static int text_of(char **buf, const sw_design *d, const sw_terrain *t)
{
    size_t len = 0;
    *buf = NULL;
    FILE *f = sw__open_memstream(buf, &len);
    if (!f) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    int st = d ? sw_design_write_yaml(f, d) : sw_terrain_write_yaml(f, t);
    if (fclose(f) != 0 && !st) st = sw__seterr(SW_ERR_NOMEM, "out of memory");
    return st;
}

static int write_meta(sqlite3 *db, const char *path, const sw_problem *s, const sw_study_plan *p, int shard,
                      int n_shards)
{
    sqlite3_stmt *q = NULL;
    if (sqlite3_prepare_v2(db, "INSERT INTO meta(key, value) VALUES(?1, ?2)", -1, &q, NULL) != SQLITE_OK)
        return sw__db_fail(db, SW_ERR_IO, path, "meta");
    char b[64], *design = NULL;
    int st = text_of(&design, &s->base, NULL);
    snprintf(b, sizeof b, "%d", SW_STUDY_SCHEMA_VERSION);
    if (!st) st = meta_put(q, db, path, "schema_version", b);
    snprintf(b, sizeof b, "%016" PRIx64, p->hash);
    if (!st) st = meta_put(q, db, path, "study_hash", b);
    if (!st) st = meta_put(q, db, path, "study_name", s->name);
    if (!st) st = meta_put(q, db, path, "objective", sw_objective_str(&s->objective));
    if (!st) st = meta_put(q, db, path, "sidewind_version", sw_version());
    snprintf(b, sizeof b, "%ld", p->n_cases);
    if (!st) st = meta_put(q, db, path, "n_cases", b);
    snprintf(b, sizeof b, "%d", shard);
    if (!st) st = meta_put(q, db, path, "shard", b);
    snprintf(b, sizeof b, "%d", n_shards);
    if (!st) st = meta_put(q, db, path, "n_shards", b);
    snprintf(b, sizeof b, "%d %d", s->model.n_phi, s->model.n_psi);
    if (!st) st = meta_put(q, db, path, "resolution", b);
    if (!st) st = meta_put(q, db, path, "base_design", design ? design : "");
    free(design);
    sqlite3_finalize(q);
    return st;
}

static int write_plan(sqlite3 *db, const char *path, const sw_problem *s, const sw_study_plan *p)
{
    sqlite3_stmt *qv = NULL, *qt = NULL, *qc = NULL, *qi = NULL;
    int st = SW_OK;
    if (sqlite3_prepare_v2(db, "INSERT INTO variables(idx, key) VALUES(?1, ?2)", -1, &qv, NULL) != SQLITE_OK ||
        sqlite3_prepare_v2(db, "INSERT INTO terrains(idx, name, weight, definition) VALUES(?1, ?2, ?3, ?4)", -1,
                           &qt, NULL) != SQLITE_OK ||
        sqlite3_prepare_v2(db, "INSERT INTO cases(id, generator, kind, row) VALUES(?1, ?2, ?3, ?4)", -1, &qc,
                           NULL) != SQLITE_OK ||
        sqlite3_prepare_v2(db, "INSERT INTO inputs(case_id, var, value) VALUES(?1, ?2, ?3)", -1, &qi, NULL) !=
            SQLITE_OK) {
        st = sw__db_fail(db, SW_ERR_IO, path, "preparing the plan");
        goto cleanup;
    }
    for (int i = 0; i < s->n_vars && !st; i++)
        if (sqlite3_reset(qv) != SQLITE_OK || sqlite3_bind_int(qv, 1, i) != SQLITE_OK ||
            sqlite3_bind_text(qv, 2, s->vars[i].key, -1, SQLITE_STATIC) != SQLITE_OK || sqlite3_step(qv) != SQLITE_DONE)
            st = sw__db_fail(db, SW_ERR_WRITE, path, "writing the variables");
    double wn[SW_OPT_MAX_TERRAINS];
    sw__normalize_weights(s->weights, s->n_terrains, wn);
    for (int k = 0; k < s->n_terrains && !st; k++) {
        char *def = NULL;
        if ((st = text_of(&def, NULL, &s->terrains[k]))) {
            free(def);
            break;
        }
        if (sqlite3_reset(qt) != SQLITE_OK || sqlite3_bind_int(qt, 1, k) != SQLITE_OK ||
            sqlite3_bind_text(qt, 2, s->terrains[k].name, -1, SQLITE_STATIC) != SQLITE_OK ||
            sqlite3_bind_double(qt, 3, wn[k]) != SQLITE_OK ||
            sqlite3_bind_text(qt, 4, def, -1, SQLITE_TRANSIENT) != SQLITE_OK || sqlite3_step(qt) != SQLITE_DONE)
            st = sw__db_fail(db, SW_ERR_WRITE, path, "writing the terrains");
        free(def);
    }
    for (long c = 0; c < p->n_cases && !st; c++) {
        const sw_study_case *k = &p->cases[c];
        if (sqlite3_reset(qc) != SQLITE_OK || sqlite3_bind_int64(qc, 1, k->id) != SQLITE_OK ||
            sqlite3_bind_int(qc, 2, k->generator) != SQLITE_OK ||
            sqlite3_bind_text(qc, 3, sw_gen_kind_str(k->kind), -1, SQLITE_STATIC) != SQLITE_OK ||
            sqlite3_bind_int64(qc, 4, k->row) != SQLITE_OK || sqlite3_step(qc) != SQLITE_DONE) {
            st = sw__db_fail(db, SW_ERR_WRITE, path, "writing the cases");
            break;
        }
        for (int i = 0; i < s->n_vars && !st; i++)
            if (sqlite3_reset(qi) != SQLITE_OK || sqlite3_bind_int64(qi, 1, k->id) != SQLITE_OK ||
                sqlite3_bind_int(qi, 2, i) != SQLITE_OK || bind_real(qi, 3, k->x[i]) != SQLITE_OK ||
                sqlite3_step(qi) != SQLITE_DONE)
                st = sw__db_fail(db, SW_ERR_WRITE, path, "writing the inputs");
    }
cleanup:
    sqlite3_finalize(qv);
    sqlite3_finalize(qt);
    sqlite3_finalize(qc);
    sqlite3_finalize(qi);
    return st;
}

/* Remove the journal files a database at `path` may have left: a new file
 * renamed onto that name must never meet an old write-ahead log. */
static void remove_journals(const char *path)
{
    char p[4400];
    snprintf(p, sizeof p, "%s-wal", path);
    unlink(p);
    snprintf(p, sizeof p, "%s-shm", path);
    unlink(p);
    snprintf(p, sizeof p, "%s-journal", path);
    unlink(p);
}

/* Open a new database for `path` at a temporary file beside it (the output
 * layer's, sidewind/file.h: created O_EXCL, never through a link), in
 * rollback-journal mode so that it is one file when renamed; the file it
 * will be renamed over into target (a followed link's).  A database is a
 * file: a device or a FIFO is refused. */
static int open_new(sqlite3 **db, char *tmp, size_t cap, char target[4096], const char *path)
{
    *db = NULL;
    sw__out_target t;
    int st = sw__output_target(&t, path);
    if (!st && t.kind != SW__OUT_FILE)
        st = sw__seterr(SW_ERR_WRITE, "%s: is not a file; a database is written only as a file", path);
    int fd = -1;
    if (!st) st = sw__temp_create(&fd, tmp, cap, t.path);
    if (st) return st;
    if (t.exists) (void)fchmod(fd, (mode_t)t.mode); /* a replaced database keeps its permissions */
    close(fd);                                     /* an empty file is an empty database */
    memcpy(target, t.path, strlen(t.path) + 1);
    remove_journals(tmp);
    int rc = sqlite3_open_v2(tmp, db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOFOLLOW, NULL);
    if (rc != SQLITE_OK) {
        st = sw__seterr(SW_ERR_WRITE, "%s: cannot create the database: %s", tmp,
                        *db ? sqlite3_errmsg(*db) : sqlite3_errstr(rc));
        sqlite3_close(*db);
        *db = NULL;
        unlink(tmp);
        return st;
    }
    return SW_OK;
}

static int finish_new(sqlite3 *db, const char *tmp, const char *path, int st)
{
    if (sqlite3_close(db) != SQLITE_OK && !st) st = sw__seterr(SW_ERR_WRITE, "%s: cannot close the database", tmp);
    if (!st) {
        remove_journals(path);
        if (rename(tmp, path) != 0) st = sw__seterr(SW_ERR_WRITE, "%s: cannot write: %s", path, strerror(errno));
    }
    if (st) {
        unlink(tmp);
        remove_journals(tmp);
    }
    return st;
}

int sw__study_db_create(const char *path, const sw_problem *s, const sw_study_plan *p, int shard, int n_shards)
{
    char tmp[4200], target[4096];
    const char *slash = strrchr(path, '/');
    if (slash && slash != path) { /* the database's folder, as other outputs create theirs */
        char dir[4096];
        snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
        int mst = sw__mkdir_p(dir);
        if (mst) return mst;
    }
    sqlite3 *db;
    int st = open_new(&db, tmp, sizeof tmp, target, path);
    if (st) return st;
    st = exec(db, tmp, "BEGIN");
    if (!st) st = create_schema(db, tmp);
    if (!st) st = write_meta(db, tmp, s, p, shard, n_shards);
    if (!st) st = write_plan(db, tmp, s, p);
    if (!st) st = exec(db, tmp, "COMMIT");
    return finish_new(db, tmp, target, st);
}

/* ---- opening and checking ------------------------------------------------------------- */

/* The oldest schema version this sidewind reads.  Version 1 (sidewind
 * before the roll and yaw moments) has the same tables without the moment
 * columns: it is read with those columns NULL, never written to. */
#define SCHEMA_VERSION_MIN 1

/* The checks every open makes: SQLite can read it, it is ours, its schema
 * version is known, and SQLite's quick_check finds it intact.  *version
 * gets the schema version (SCHEMA_VERSION_MIN..SW_STUDY_SCHEMA_VERSION). */
int sw__db_check(sqlite3 *db, const char *path, char *hash, size_t hcap, int *shard, int *n_shards,
                 int *version)
{
    long long app = 0, ver = 0;
    int st = sw__db_query_int(db, path, "PRAGMA application_id", &app);
    if (st) {
        char m[600];
        snprintf(m, sizeof m, "%s", sqlite3_errmsg(db));
        return sw__seterr(SW_ERR_PARSE, "%s: not a sidewind study database (%s)", path, m);
    }
    if (app != SW_STUDY_APPLICATION_ID)
        return sw__seterr(SW_ERR_PARSE, "%s: not a sidewind study database (a SQLite file of another application, "
                                        "application_id %lld)", path, app);
    if ((st = sw__db_query_int(db, path, "PRAGMA user_version", &ver))) return st;
    if (ver < SCHEMA_VERSION_MIN || ver > SW_STUDY_SCHEMA_VERSION)
        return sw__seterr(SW_ERR_PARSE, "%s: study database schema version %lld; this sidewind reads versions %d to %d",
                          path, ver, SCHEMA_VERSION_MIN, SW_STUDY_SCHEMA_VERSION);
    *version = (int)ver;
    sqlite3_stmt *q = NULL;
    if (sqlite3_prepare_v2(db, "PRAGMA quick_check", -1, &q, NULL) != SQLITE_OK)
        return sw__seterr(SW_ERR_PARSE, "%s: the database is corrupt (%s)", path, sqlite3_errmsg(db));
    int rc = sqlite3_step(q);
    char first[300] = "";
    if (rc == SQLITE_ROW) {
        const unsigned char *t = sqlite3_column_text(q, 0);
        snprintf(first, sizeof first, "%s", t ? (const char *)t : "");
    }
    sqlite3_finalize(q);
    if (rc != SQLITE_ROW || strcmp(first, "ok"))
        return sw__seterr(SW_ERR_PARSE, "%s: the database is corrupt (quick_check: %s)", path,
                          rc == SQLITE_ROW ? first : sqlite3_errmsg(db));
    char b[64];
    if ((st = sw__db_meta_get(db, path, "schema_version", b, sizeof b))) return st;
    if ((st = sw__db_meta_get(db, path, "study_hash", hash, hcap))) return st;
    if ((st = sw__db_meta_get(db, path, "shard", b, sizeof b))) return st;
    *shard = atoi(b);
    if ((st = sw__db_meta_get(db, path, "n_shards", b, sizeof b))) return st;
    *n_shards = atoi(b);
    if (*n_shards < 1 || *shard < 0 || *shard >= *n_shards)
        return sw__seterr(SW_ERR_PARSE, "%s: the database's shard %d of %d makes no sense", path, *shard, *n_shards);
    return SW_OK;
}

/* Resume and merge write the current schema only: an older database would
 * mix rows with and without the newer columns. */
static int check_current(const char *path, int version, const char *what)
{
    if (version == SW_STUDY_SCHEMA_VERSION) return SW_OK;
    return sw__seterr(SW_ERR_PARSE, "%s: a study database of schema version %d, made by an older sidewind (without "
                                    "the newer columns: %s): this sidewind reads it but does not %s it; run the study "
                                    "into a new database", path, version,
                      version == 1 ? "the roll and yaw moments, each case's mass and buildability margin"
                                   : "each case's mass and buildability margin", what);
}

int sw__db_open_existing(sqlite3 **db, const char *path, int flags)
{
    *db = NULL;
    struct stat sb;
    if (stat(path, &sb) != 0) return sw__seterr(SW_ERR_IO, "%s: cannot open the database: %s", path, strerror(errno));
    if (!S_ISREG(sb.st_mode)) return sw__seterr(SW_ERR_IO, "%s: not a file", path);
    if (sb.st_size == 0) return sw__seterr(SW_ERR_PARSE, "%s: an empty file, not a sidewind study database", path);
    int rc = sqlite3_open_v2(path, db, flags, NULL);
    if (rc != SQLITE_OK) {
        int st = sw__seterr(SW_ERR_IO, "%s: cannot open the database: %s", path,
                            *db ? sqlite3_errmsg(*db) : sqlite3_errstr(rc));
        sqlite3_close(*db);
        *db = NULL;
        return st;
    }
    /* a busy writer (a running study) holds the lock for a moment only */
    if (sqlite3_busy_timeout(*db, 5000) != SQLITE_OK) {
        int st = sw__db_fail(*db, SW_ERR_IO, path, "busy timeout");
        sqlite3_close(*db);
        *db = NULL;
        return st;
    }
    return SW_OK;
}

int sw__study_db_open_rw(sqlite3 **out, const char *path, uint64_t hash, int shard, int n_shards)
{
    sqlite3 *db;
    int st = sw__db_open_existing(&db, path, SQLITE_OPEN_READWRITE);
    if (st) return st;
    char h[64], want[64];
    int sh = 0, ns = 1, ver = 0;
    st = sw__db_check(db, path, h, sizeof h, &sh, &ns, &ver);
    if (!st) st = check_current(path, ver, "resume");
    snprintf(want, sizeof want, "%016" PRIx64, hash);
    if (!st && strcmp(h, want))
        st = sw__seterr(SW_ERR_PARSE, "%s: the database holds a different study (plan hash %s; the study file now "
                                      "gives %s): the study file changed since the database was made; run it into "
                                      "a new database instead of resuming", path, h, want);
    if (!st && (sh != shard || ns != n_shards))
        st = sw__seterr(SW_ERR_PARSE, "%s: the database is shard %d of %d, this run is shard %d of %d", path, sh, ns,
                        shard, n_shards);
    /* WAL: a commit appends to the log (no rewrite of the file), readers
     * see a consistent snapshot while the study runs, and a kill -9 at any
     * moment leaves the last committed case in place.  synchronous=NORMAL:
     * after a power loss the last few commits may be rolled back (never a
     * corrupt file); resume runs those cases again (docs/study.md). */
    if (!st) st = exec(db, path, "PRAGMA journal_mode = WAL; PRAGMA synchronous = NORMAL");
    if (st) {
        sqlite3_close(db);
        return st;
    }
    *out = db;
    return SW_OK;
}

int sw__study_db_done(sqlite3 *db, const char *path, unsigned char *done, long n_cases)
{
    sqlite3_stmt *q = NULL;
    if (sqlite3_prepare_v2(db, "SELECT DISTINCT case_id FROM results", -1, &q, NULL) != SQLITE_OK)
        return sw__db_fail(db, SW_ERR_IO, path, "reading the results");
    int rc, st = SW_OK;
    while ((rc = sqlite3_step(q)) == SQLITE_ROW) {
        long long id = sqlite3_column_int64(q, 0);
        if (id < 0 || id >= n_cases) {
            st = sw__seterr(SW_ERR_PARSE, "%s: a result of case %lld, beyond the plan's %ld cases", path, id, n_cases);
            break;
        }
        done[id] = 1;
    }
    if (!st && rc != SQLITE_DONE) st = sw__db_fail(db, SW_ERR_IO, path, "reading the results");
    sqlite3_finalize(q);
    return st;
}

int sw__study_db_prepare_insert(sqlite3 *db, const char *path, sqlite3_stmt **out)
{
    char sql[2048];
    size_t u = (size_t)snprintf(sql, sizeof sql, "INSERT INTO results(case_id, terrain, status, message");
    for (int i = 0; i < SW_STUDY_NCOL; i++) u += (size_t)snprintf(sql + u, sizeof sql - u, ", %s", columns[i]);
    u += (size_t)snprintf(sql + u, sizeof sql - u, ") VALUES(?, ?, ?, ?");
    for (int i = 0; i < SW_STUDY_NCOL; i++) u += (size_t)snprintf(sql + u, sizeof sql - u, ", ?");
    snprintf(sql + u, sizeof sql - u, ")");
    if (sqlite3_prepare_v2(db, sql, -1, out, NULL) != SQLITE_OK) return sw__db_fail(db, SW_ERR_IO, path, "preparing");
    return SW_OK;
}

int sw__study_db_put(sqlite3 *db, sqlite3_stmt *ins, const char *path, long id, int n_terrains,
                     const sw_case_status *status, const double *values, const char *message)
{
    int st = exec(db, path, "BEGIN IMMEDIATE");
    if (st) return st;
    for (int k = 0; k < n_terrains && !st; k++) {
        int ok = sqlite3_reset(ins) == SQLITE_OK && sqlite3_bind_int64(ins, 1, id) == SQLITE_OK &&
                 sqlite3_bind_int(ins, 2, k) == SQLITE_OK &&
                 sqlite3_bind_text(ins, 3, sw_case_status_str(status[k]), -1, SQLITE_STATIC) == SQLITE_OK &&
                 sqlite3_bind_text(ins, 4, status[k] == SW_CASE_OK || status[k] == SW_CASE_STUCK ? "" : message,
                                   -1, SQLITE_TRANSIENT) == SQLITE_OK;
        for (int i = 0; i < SW_STUDY_NCOL && ok; i++)
            ok = bind_real(ins, 5 + i, values[k * SW_STUDY_NCOL + i]) == SQLITE_OK;
        if (!ok || sqlite3_step(ins) != SQLITE_DONE) st = sw__db_fail(db, SW_ERR_WRITE, path, "storing a result");
    }
    if (st) {
        char m[1100];
        snprintf(m, sizeof m, "%s", sw_errmsg());
        sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
        return sw__seterr(st, "%s", m);
    }
    return exec(db, path, "COMMIT");
}

int sw__study_db_finish(sqlite3 *db, const char *path, int tidy)
{
    int st = SW_OK;
    /* a finished study becomes one self-contained file again (no -wal) */
    if (tidy) st = exec(db, path, "PRAGMA journal_mode = DELETE");
    if (sqlite3_close(db) != SQLITE_OK && !st) st = sw__seterr(SW_ERR_WRITE, "%s: cannot close the database", path);
    return st;
}

/* ---- merge ------------------------------------------------------------------------------- */

static int attach(sqlite3 *db, const char *tmp, const char *shard)
{
    sqlite3_stmt *q = NULL;
    if (sqlite3_prepare_v2(db, "ATTACH DATABASE ?1 AS shard", -1, &q, NULL) != SQLITE_OK)
        return sw__db_fail(db, SW_ERR_IO, tmp, "attach");
    int st = SW_OK;
    if (sqlite3_bind_text(q, 1, shard, -1, SQLITE_STATIC) != SQLITE_OK || sqlite3_step(q) != SQLITE_DONE)
        st = sw__db_fail(db, SW_ERR_IO, shard, "cannot attach");
    sqlite3_finalize(q);
    return st;
}

static int merge_one(sqlite3 *db, const char *tmp, const char *shard, int first)
{
    int st = attach(db, tmp, shard);
    if (st) return st;
    /* one transaction per shard: DETACH is not allowed inside one (the
     * merged file is renamed into place only at the end, so it is atomic) */
    st = exec(db, tmp, "BEGIN");
    if (!st && first)
        st = exec(db, tmp,
                  "INSERT INTO meta SELECT key, value FROM shard.meta WHERE key NOT IN ('shard', 'n_shards');"
                  "INSERT INTO meta VALUES('shard', '0'), ('n_shards', '1');"
                  "INSERT INTO variables SELECT * FROM shard.variables;"
                  "INSERT INTO terrains SELECT * FROM shard.terrains;"
                  "INSERT INTO cases SELECT * FROM shard.cases;"
                  "INSERT INTO inputs SELECT * FROM shard.inputs;");
    if (!st) {
        char *err = NULL;
        int rc = sqlite3_exec(db, "INSERT INTO results SELECT * FROM shard.results", NULL, NULL, &err);
        if (rc == SQLITE_CONSTRAINT)
            st = sw__seterr(SW_ERR_PARSE, "%s: holds a result that an earlier shard holds too (shards of one run "
                                          "never overlap): %s", shard, err ? err : "");
        else if (rc != SQLITE_OK)
            st = sw__seterr(sqlite_status(rc), "%s: %s", shard, err ? err : sqlite3_errstr(rc));
        sqlite3_free(err);
    }
    if (!st) st = exec(db, tmp, "COMMIT");
    else sqlite3_exec(db, "ROLLBACK", NULL, NULL, NULL);
    int dst = exec(db, tmp, "DETACH DATABASE shard");
    return st ? st : dst;
}

int sw_study_merge(const char *out_path, int n_shards, const char *const *shard_paths)
{
    if (!out_path || n_shards < 1 || !shard_paths) return sw__seterr(SW_ERR_INVALID, "merge: give shards");
    char hash0[64] = "", h[64];
    int *seen = sw__calloc((size_t)n_shards, sizeof *seen);
    if (!seen) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    int st = SW_OK, ns0 = 0;
    /* check every shard before writing anything */
    for (int i = 0; i < n_shards && !st; i++) {
        sqlite3 *db;
        if ((st = sw__db_open_existing(&db, shard_paths[i], SQLITE_OPEN_READONLY))) break;
        int sh = 0, ns = 1, ver = 0;
        st = sw__db_check(db, shard_paths[i], h, sizeof h, &sh, &ns, &ver);
        sqlite3_close(db);
        if (!st) st = check_current(shard_paths[i], ver, "merge");
        if (st) break;
        if (i == 0) {
            snprintf(hash0, sizeof hash0, "%s", h);
            ns0 = ns;
        } else if (strcmp(h, hash0)) {
            st = sw__seterr(SW_ERR_PARSE, "%s: holds another study than %s (plan hash %s, not %s)", shard_paths[i],
                            shard_paths[0], h, hash0);
        } else if (ns != ns0) {
            st = sw__seterr(SW_ERR_PARSE, "%s: shard of %d, %s is a shard of %d", shard_paths[i], ns, shard_paths[0],
                            ns0);
        }
        for (int j = 0; j < i && !st; j++)
            if (seen[j] == sh + 1)
                st = sw__seterr(SW_ERR_PARSE, "%s and %s are the same shard (%d of %d)", shard_paths[j],
                                shard_paths[i], sh, ns);
        seen[i] = sh + 1;
    }
    free(seen);
    if (st) return st;
    char tmp[4200], target[4096];
    sqlite3 *db;
    sw__lock lk; /* OUT has one writer, as a study's database */
    if ((st = sw__lock_take(&lk, out_path))) return st;
    if ((st = open_new(&db, tmp, sizeof tmp, target, out_path))) {
        sw__lock_release(&lk);
        return st;
    }
    st = create_schema(db, tmp);
    for (int i = 0; i < n_shards && !st; i++) st = merge_one(db, tmp, shard_paths[i], i == 0);
    st = finish_new(db, tmp, target, st);
    sw__lock_release(&lk);
    return st;
}
