/* Internal: the writer side of the study database (study_db.c), used by
 * study_run.c.  Not installed. */
#ifndef SIDEWIND_STUDY_DB_H
#define SIDEWIND_STUDY_DB_H

#include <sqlite3.h>

#include "study/internal.h"

/* Create a database with the plan at path (temporary name, renamed). */
int sw__study_db_create(const char *path, const sw_study *s, const sw_study_plan *p, int shard, int n_shards);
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

#endif
