/* Reading an optimizer's output folder back (sw_opt_output_load,
 * sidewind/optimize.h): summary.json through the tolerant JSON reader of
 * base/json_read.h, history.csv split here.  A file of its own: the writer
 * (sw_opt_write) and this reader are the only code that knows the layout
 * of the folder, so the report reads it through here instead of parsing
 * text of its own. */
#define _POSIX_C_SOURCE 200809L /* strtok_r: without it, an implicit int truncates the pointer */
#include <libfyaml.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "base/json_read.h"
#include "sidewind/optimize.h"

void sw_opt_output_free(sw_opt_output *s)
{
    if (!s) return;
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
    sw_opt_sensitivity_free(s->sensitivity);
    s->sensitivity = NULL;
    sw_opt_front_free(s->front);
    s->front = NULL;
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

/* A number as the writer's csv_num writes it: "" (NaN), inf, -inf, %.10g. */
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

/* history.csv: the variables are the columns between stage and the
 * objective's column. */
static int load_history(sw_opt_output *s, const char *path)
{
    char *text;
    size_t len;
    int st = sw__output_read(path, &text, &len);
    if (st) return st;
    char **f = sw__malloc(MAX_COLS * sizeof *f);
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
    s->n_vars = 0;
    for (int k = c_stage + 1; k < c_obj && s->n_vars < SW_OPT_MAX_VARS; k++)
        snprintf(s->var[s->n_vars++], sizeof s->var[0], "%s", f[k]);
    int nv = s->n_vars;
    s->index = sw__malloc((rows + 1) * sizeof *s->index);
    s->x = sw__malloc((rows + 1) * (size_t)(nv ? nv : 1) * sizeof *s->x);
    s->obj = sw__malloc((rows + 1) * sizeof *s->obj);
    s->stage = sw__malloc((rows + 1) * sizeof *s->stage);
    s->status = sw__malloc((rows + 1) * sizeof *s->status);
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

/* The terrains, constraints and model of summary.json. */
static void load_lists(sw_opt_output *s, struct fy_node *r)
{
    struct fy_node *ts = sw__json_get(r, "terrains");
    void *it = NULL;
    struct fy_node *t;
    while (ts && fy_node_get_type(ts) == FYNT_SEQUENCE && (t = fy_node_sequence_iterate(ts, &it)) &&
           s->n_terrains < SW_OPT_MAX_TERRAINS) {
        int k = s->n_terrains++;
        sw__json_str(t, "name", s->terrain[k], sizeof s->terrain[0]);
        sw__json_str(t, "dh_mode", s->terrain_dh[k], sizeof s->terrain_dh[0]);
        s->weight[k] = sw__json_num(t, "weight");
    }
    struct fy_node *cs = sw__json_get(r, "constraints");
    it = NULL;
    while (cs && fy_node_get_type(cs) == FYNT_SEQUENCE && (t = fy_node_sequence_iterate(cs, &it)) &&
           s->n_constraints < SW_OPT_MAX_CONSTRAINTS) {
        sw_opt_output_constraint *c = &s->cons[s->n_constraints++];
        sw__json_str(t, "quantity", c->quantity, sizeof c->quantity);
        c->min = sw__json_num(t, "min");
        c->max = sw__json_num(t, "max");
        c->value = sw__json_num(t, "value");
        c->applies = sw__json_bool(t, "applies") == 1;
        c->holds = sw__json_bool(t, "holds") == 1;
        c->implicit = sw__json_bool(t, "implicit") == 1;
    }
    struct fy_node *model = sw__json_get(r, "model");
    s->n_phi = (int)sw__json_long(model, "n_phi", 0);
    s->n_psi = (int)sw__json_long(model, "n_psi", 0);
    s->tol = sw__json_num(model, "tol");
}

/* summary.json's "active" (the bounds and constraints at the optimum) and
 * "sensitivities" (optimize/sensitivity.c writes them) into a
 * sw_opt_sensitivity; NULL when the file has neither (older folders). */
static sw_opt_sensitivity *load_sensitivity(struct fy_node *r)
{
    struct fy_node *as = sw__json_get(r, "active"), *sn = sw__json_get(r, "sensitivities"), *n;
    if (!as && !sn) return NULL;
    sw_opt_sensitivity *t = sw__calloc(1, sizeof *t);
    if (!t) return NULL;
    void *it = NULL;
    while (as && fy_node_get_type(as) == FYNT_SEQUENCE && (n = fy_node_sequence_iterate(as, &it)) &&
           t->n_active < SW_SENS_MAX_ACTIVE) {
        sw_opt_active *a = &t->active[t->n_active++];
        char w[16];
        sw__json_str(n, "kind", w, sizeof w);
        a->constraint = !strcmp(w, "constraint");
        a->index = -1;
        sw__json_str(n, "name", a->name, sizeof a->name);
        sw__json_str(n, "side", w, sizeof w);
        a->side = !strcmp(w, "lower") ? -1 : 1;
        a->value = sw__json_num(n, "value");
        a->bound = sw__json_num(n, "bound");
        a->multiplier = sw__json_num(n, "multiplier");
        a->widen_gain = sw__json_num(n, "widen_gain");
        a->scale = sw__json_num(n, "scale");
        sw__json_str(n, "advice", a->advice, sizeof a->advice);
    }
    t->ok = sn && sw__json_bool(sn, "computed") == 1;
    sw__json_str(sn, "message", t->message, sizeof t->message);
    t->objective = sw__json_num(sn, "objective");
    t->rel_step = sw__json_num(sn, "relative_step");
    t->kkt_residual = sw__json_num(sn, "kkt_residual");
    t->evaluations = sw__json_long(sn, "evaluations", -1);
    t->wall_time = sw__json_num(sn, "wall_time_s");
    struct fy_node *ps = sw__json_get(sn, "parameters");
    size_t np = ps && fy_node_get_type(ps) == FYNT_SEQUENCE ? (size_t)fy_node_sequence_item_count(ps) : 0;
    t->params = np ? sw__calloc(np, sizeof *t->params) : NULL;
    it = NULL;
    while (t->params && (n = fy_node_sequence_iterate(ps, &it)) && (size_t)t->n_params < np) {
        static const char *const kinds[] = {"design", "terrain", "variable"};
        sw_opt_sens_param *q = &t->params[t->n_params++];
        char w[16];
        sw__json_str(n, "name", q->name, sizeof q->name);
        sw__json_str(n, "kind", w, sizeof w);
        for (int k = 0; k < 3; k++)
            if (!strcmp(w, kinds[k])) q->kind = k;
        q->value = sw__json_num(n, "value");
        q->step = sw__json_num(n, "step");
        q->dfdp = sw__json_num(n, "dfdp");
        q->elasticity = sw__json_num(n, "elasticity");
        sw__json_str(n, "note", q->note, sizeof q->note);
        for (int a = 0; a < SW_SENS_MAX_ACTIVE; a++) q->dg[a] = q->eg[a] = NAN;
        /* each active constraint's derivative, matched by name to active[] */
        struct fy_node *cs = sw__json_get(n, "constraints"), *cn;
        void *ci = NULL;
        while (cs && fy_node_get_type(cs) == FYNT_SEQUENCE && (cn = fy_node_sequence_iterate(cs, &ci))) {
            char name[SW_OPT_KEY_MAX];
            sw__json_str(cn, "name", name, sizeof name);
            for (int a = 0; a < t->n_active; a++)
                if (t->active[a].constraint && !strcmp(t->active[a].name, name)) {
                    q->dg[a] = sw__json_num(cn, "dgdp");
                    q->eg[a] = sw__json_num(cn, "elasticity");
                }
        }
    }
    return t;
}

int sw_opt_output_load(sw_opt_output *s, const char *dir)
{
    if (!s || !dir) return sw__seterr(SW_ERR_INVALID, "sw_opt_output_load: NULL argument");
    memset(s, 0, sizeof *s);
    snprintf(s->dir, sizeof s->dir, "%s", dir);
    char path[1200];
    snprintf(path, sizeof path, "%s/summary.json", dir);
    char *text;
    size_t len;
    int st = sw__output_read(path, &text, &len);
    if (st) {
        char why[600];
        snprintf(why, sizeof why, "%s", sw_errmsg());
        return sw__seterr(st, "%s (a study folder holds the summary.json and history.csv of sidewind optimize)", why);
    }
    sw__json j;
    st = sw__json_open(&j, path, text, len);
    if (st) return st;
    struct fy_node *r = j.root;
    sw__json_str(r, "study", s->name, sizeof s->name);
    sw__json_str(r, "objective", s->objective, sizeof s->objective);
    sw__json_str(r, "objective_quantity", s->objective_quantity, sizeof s->objective_quantity);
    if (!s->objective[0] || !s->objective_quantity[0] || !sw__json_get(r, "evaluations")) {
        sw__json_close(&j);
        return sw__seterr(SW_ERR_PARSE, "%s: not a sidewind optimize summary (no study, objective or evaluations)",
                          path);
    }
    s->minimize = !strncmp(s->objective, "minimize", 8);
    sw__json_str(r, "algorithm", s->algorithm, sizeof s->algorithm);
    sw__json_str(r, "constraint_handling", s->constraint_handling, sizeof s->constraint_handling);
    sw__json_str(r, "discrete", s->discrete, sizeof s->discrete);
    sw__json_str(r, "stop_reason", s->stop_reason, sizeof s->stop_reason);
    sw__json_str(r, "best_status", s->best_status, sizeof s->best_status);
    sw__json_str(r, "best_design", s->best_design, sizeof s->best_design);
    s->found = sw__json_bool(r, "found") == 1;
    s->feasible = sw__json_bool(r, "feasible") == 1;
    s->best_objective = sw__json_num(r, "best_objective");
    s->wall_time = sw__json_num(r, "wall_time_s");
    s->evaluations = sw__json_long(r, "evaluations", -1);
    s->failed = sw__json_long(r, "failed", -1);
    s->infeasible = sw__json_long(r, "infeasible", -1);
    s->stuck = sw__json_long(r, "stuck", -1);
    s->best_evaluation = sw__json_long(r, "best_evaluation", -1);
    s->seed = sw__json_long(r, "seed", -1);
    /* the best point by name: the history's header orders the variables */
    struct fy_node *best = sw__json_get(r, "best");
    void *it = NULL;
    struct fy_node_pair *p;
    int nb = 0;
    char bestkey[SW_OPT_MAX_VARS][64];
    double bestval[SW_OPT_MAX_VARS];
    while (best && fy_node_get_type(best) == FYNT_MAPPING && (p = fy_node_mapping_iterate(best, &it)) &&
           nb < SW_OPT_MAX_VARS) {
        sw__json_scalar(fy_node_pair_key(p), bestkey[nb], sizeof bestkey[0]);
        bestval[nb] = sw__json_num_node(fy_node_pair_value(p));
        nb++;
    }
    load_lists(s, r);
    s->sensitivity = load_sensitivity(r);
    sw__json_close(&j);

    snprintf(path, sizeof path, "%s/history.csv", dir);
    st = load_history(s, path);
    if (st) {
        sw_opt_output_free(s);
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
