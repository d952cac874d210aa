/* Internal: the study database.  The writer side (db.c) is used by run.c;
 * the SQLite helpers below are shared by db.c and the reader (db_read.c).
 * Not installed. */
#ifndef SIDEWIND_STUDY_DB_H
#define SIDEWIND_STUDY_DB_H

#include <sqlite3.h>

#include "study/internal.h"

/* Create a database with the plan at path (temporary name, renamed). */
int sw__study_db_create(const char *path, const sw_problem *s, const sw_study_plan *p, int shard, int n_shards);
/* Open one for writing: checks it is ours, of this plan and shard; WAL. */
int sw__study_db_open_rw(sqlite3 **out, const char *path, uint64_t hash, int shard, int n_shards);
/* done[id] = 1 for every case with a result. */
int sw__study_db_done(sqlite3 *db, const char *path, unsigned char *done, long n_cases);
int sw__study_db_prepare_insert(sqlite3 *db, const char *path, sqlite3_stmt **out);
/* One case's rows on every terrain in one transaction; values holds
 * n_terrains x SW_STUDY_NCOL. */
int sw__study_db_put(sqlite3 *db, sqlite3_stmt *ins, const char *path, long id, int n_terrains,
                     const sw_case_status *status, const double *values, const char *message);
/* Close; tidy 1 folds the write-ahead log back into the file. */
int sw__study_db_finish(sqlite3 *db, const char *path, int tidy);

/* ---- shared by the writer and the reader ---------------------------------- */

/* "path: what: SQLite's message" with status. */
int sw__db_fail(sqlite3 *db, int status, const char *path, const char *what);
/* One integer from a query (a PRAGMA), or an error. */
int sw__db_query_int(sqlite3 *db, const char *path, const char *sql, long long *out);
/* meta[key] into out (cap bytes); SW_ERR_PARSE when it is missing. */
int sw__db_meta_get(sqlite3 *db, const char *path, const char *key, char *out, size_t cap);
/* Column i of the row as a double, NaN for NULL. */
double sw__db_col_real(sqlite3_stmt *q, int i);
/* Open an existing database file (flags of sqlite3_open_v2), busy timeout set. */
int sw__db_open_existing(sqlite3 **db, const char *path, int flags);
/* The checks every open makes: SQLite can read it, it is ours, its schema
 * version is known, quick_check finds it intact; gives its plan hash, shard
 * and schema version. */
int sw__db_check(sqlite3 *db, const char *path, char *hash, size_t hcap, int *shard, int *n_shards, int *version);
/* The schema version that introduced result column i. */
int sw__study_column_since(int i);
/* Index of a result column by name, or -1. */
int sw__study_column_index(const char *name);
/* sw_case_status of its name, or -1. */
int sw__study_status_from_str(const char *s);

#endif
