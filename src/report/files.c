/* A study for the report: a folder of sidewind optimize, read through the
 * optimizer's own reader (sw_opt_output_load, src/optimize/read.c), or a
 * case-study database of sidewind study (issue 6), read through the
 * sw_study_db_* API (sidewind/study.h) into the same struct.  A file of its
 * own: it is the one place the report decides what a study argument is. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <sys/stat.h>

#include "report/internal.h"
#include "sidewind/study.h"

/* A study database (sidewind study, issue 6): its cases are the explored
 * points, the study objective per case (sidewind/study.h) their value. */
static int load_study_db(sw_opt_output *s, const char *path)
{
    sw_study_db *db = NULL;
    int st = sw_study_db_open(&db, path);
    if (st) return st;
    snprintf(s->name, sizeof s->name, "%s", sw_study_db_name(db));
    snprintf(s->objective, sizeof s->objective, "%s", sw_study_db_objective(db));
    s->minimize = !strncmp(s->objective, "minimize", 8);
    snprintf(s->algorithm, sizeof s->algorithm, "a planned study (sidewind study database)");
    snprintf(s->constraint_handling, sizeof s->constraint_handling, "not applied");
    snprintf(s->discrete, sizeof s->discrete, "as planned");
    s->n_vars = sw_study_db_var_count(db) < SW_OPT_MAX_VARS ? sw_study_db_var_count(db) : SW_OPT_MAX_VARS;
    for (int v = 0; v < s->n_vars; v++) snprintf(s->var[v], sizeof s->var[0], "%s", sw_study_db_var_key(db, v));
    s->n_terrains = sw_study_db_terrain_count(db) < SW_OPT_MAX_TERRAINS ? sw_study_db_terrain_count(db) : SW_OPT_MAX_TERRAINS;
    for (int k = 0; k < s->n_terrains; k++) {
        sw_terrain t;
        snprintf(s->terrain[k], sizeof s->terrain[0], "%s", sw_study_db_terrain_name(db, k));
        snprintf(s->terrain_dh[k], sizeof s->terrain_dh[0], "%s",
                 sw_terrain_preset(&t, s->terrain[k]) == SW_OK ? sw_dh_mode_str(t.dh_mode) : "file");
        s->weight[k] = sw_study_db_terrain_weight(db, k);
    }
    {
        sw_objective o;
        const char *tn[SW_OPT_MAX_TERRAINS];
        for (int k = 0; k < s->n_terrains; k++) tn[k] = s->terrain[k];
        if (sw_objective_parse(&o, s->objective, s->n_terrains, tn) == SW_OK)
            snprintf(s->objective_quantity, sizeof s->objective_quantity, "%s", sw_objective_quantity(&o));
        sw_errclear();
    }
    sw_study_db_resolution(db, &s->n_phi, &s->n_psi);
    s->tol = NAN;
    s->seed = -1;
    size_t n = (size_t)sw_study_db_case_count(db), nv = (size_t)(s->n_vars ? s->n_vars : 1);
    s->index = sw__malloc((n + 1) * sizeof *s->index);
    s->x = sw__malloc((n + 1) * nv * sizeof *s->x);
    s->obj = sw__malloc((n + 1) * sizeof *s->obj);
    s->stage = sw__malloc((n + 1) * sizeof *s->stage);
    s->status = sw__malloc((n + 1) * sizeof *s->status);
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
    sw_study_db_free(db);
    if (st) sw_opt_output_free(s);
    return st;
}

int rf_study_load(sw_opt_output *s, const char *dir)
{
    struct stat sb;
    if (stat(dir, &sb) == 0 && S_ISREG(sb.st_mode)) {
        memset(s, 0, sizeof *s);
        snprintf(s->dir, sizeof s->dir, "%s", dir);
        return load_study_db(s, dir);
    }
    char sum[4200], fr[4200];
    snprintf(sum, sizeof sum, "%s/summary.json", dir);
    snprintf(fr, sizeof fr, "%s/front.json", dir);
    if (stat(sum, &sb) != 0 && stat(fr, &sb) == 0) return rf_front_load(s, dir); /* a Pareto front */
    return sw_opt_output_load(s, dir);
}
