/* libFuzzer harness: the study database reader (issue 6, sw_study_db_open
 * and its accessors) on mutated database files.  Each input is written to
 * a file of its own (SQLite wants a real path; the folder is per process)
 * and opened read-only; what opens is then read the way `sidewind study
 * --export` and the report read it: names, counts, every value of the first
 * cases.  Seeds: small databases made by `sidewind study`. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sidewind/sidewind.h"
#include "sidewind/study.h"

static void read_all(sw_study_db *db)
{
    (void)sw_study_db_name(db);
    (void)sw_study_db_objective(db);
    int nv = sw_study_db_var_count(db), nt = sw_study_db_terrain_count(db), np, nq;
    long nc = sw_study_db_case_count(db);
    (void)sw_study_db_result_count(db);
    (void)sw_study_db_done_count(db);
    sw_study_db_resolution(db, &np, &nq);
    for (int i = 0; i <= nv; i++) (void)sw_study_db_var_key(db, i);
    for (int k = 0; k <= nt; k++) {
        (void)sw_study_db_terrain_name(db, k);
        (void)sw_study_db_terrain_weight(db, k);
    }
    double x[SW_OPT_MAX_VARS + 1];
    char status[64], kind[64];
    for (long id = -1; id <= nc && id < 8; id++) {
        double obj;
        (void)sw_study_db_case(&obj, status, kind, sizeof status, nv <= SW_OPT_MAX_VARS ? x : NULL, db, id);
        for (int k = 0; k < nt && k < 4; k++)
            for (int c = 0; sw_study_result_column(c); c++) {
                double v;
                (void)sw_study_db_value(&v, status, sizeof status, db, id, k, sw_study_result_column(c));
            }
    }
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char path[64];
    if (!path[0]) snprintf(path, sizeof path, "/tmp/sw_fuzz_studydb_%ld.db", (long)getpid());
    FILE *f = fopen(path, "wb");
    if (!f) return 0;
    if (size && fwrite(data, 1, size, f) != size) {
        fclose(f);
        return 0;
    }
    fclose(f);
    sw_study_db *db = NULL;
    if (sw_study_db_open(&db, path) == SW_OK) {
        read_all(db);
        sw_study_db_free(db);
    }
    unlink(path);
    return 0;
}
