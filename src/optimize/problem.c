/* The optimization problem, sw_problem: the objectives' names, the defaults,
 * the helpers that add variables and constraints, the validation of a
 * whole study, and the run-time problem a run builds from it (the
 * continuous and discrete variables, the normalised weights, the objective
 * scale, the implicit constraints and every constraint's scale).  A file of
 * its own because it is what a study *is*, before anything is evaluated;
 * the files that run it are listed in optimize/internal.h. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "base/internal.h"
#include "sidewind/quantities.h"
#include "optimize/internal.h"
#include "model/files.h"
#include "optimize/objective.h"


static const char *const status_text[] = {"ok", "stuck", "infeasible", "invalid", "no_steady_state"};
const char *sw_eval_status_str(sw_eval_status s) { return (unsigned)s < 5 ? status_text[s] : "unknown"; }

static const char *const stage_text[] = {"start", "global", "local", "gradient", "check"};
const char *sw_opt_stage_str(sw_opt_stage s) { return (unsigned)s < 5 ? stage_text[s] : "unknown"; }


/* ---- the study: defaults, helpers, validation ------------------------------------ */

void sw_problem_init(sw_problem *out)
{
    memset(out, 0, sizeof *out);
    snprintf(out->name, sizeof out->name, "study");
    sw_design_default(&out->base);
    out->n_terrains = 1;
    sw_terrain_default(&out->terrains[0]);
    out->weights[0] = 1.0;
    sw_objective_speed(&out->objective);
    out->n_objectives = 0;
    out->front_points = 11;
    snprintf(out->algorithm, sizeof out->algorithm, "auto");
    snprintf(out->local_algorithm, sizeof out->local_algorithm, "nlopt:LN_COBYLA");
    out->global_samples = 0;
    out->starts = 1;
    out->max_evaluations = 500;
    out->max_time = 0;
    out->xtol = 1e-4;
    out->ftol_rel = 1e-9;
    out->constraint_tol = 0;
    out->penalty = 10;
    out->seed = 1;
    out->max_combinations = 64;
    out->stuck_guidance = 1;
    out->threads = 0;
    out->model = (sw_model_options)SW_MODEL_OPTIONS_INIT;
}

static int check_key(const char *key)
{
    const sw_key_info *k = sw_design_key_find(key);
    if (!k || (k->type != SW_KEY_NUMBER && k->type != SW_KEY_INTEGER)) {
        const char *s = sw_design_key_suggest(key);
        return sw__seterr(SW_ERR_INVALID, "'%s' is not a numeric design key%s%s%s", key, s ? " (did you mean '" : "",
                          s ? s : "", s ? "'?)" : "");
    }
    return SW_OK;
}

/* A value the key accepts (sw_design_set's range check and message). */
static int check_value(const sw_design *base, const char *key, double v)
{
    sw_design d = *base;
    return sw_design_set(&d, key, v);
}

int sw_problem_add_range(sw_problem *s, const char *key, double lower, double upper)
{
    if (!s || !key) return sw__seterr(SW_ERR_INVALID, "sw_problem_add_range: NULL argument");
    if (s->n_vars >= SW_OPT_MAX_VARS) return sw__seterr(SW_ERR_LIMIT, "at most %d variables", SW_OPT_MAX_VARS);
    int st = check_key(key);
    if (st) return st;
    if (strlen(key) >= SW_OPT_KEY_MAX) return sw__seterr(SW_ERR_LIMIT, "key '%s' is too long", key);
    sw_opt_variable *v = &s->vars[s->n_vars];
    memset(v, 0, sizeof *v);
    snprintf(v->key, sizeof v->key, "%s", key);
    v->lower = lower;
    v->upper = upper;
    v->start = NAN;
    s->n_vars++;
    return SW_OK;
}

int sw_problem_add_set(sw_problem *s, const char *key, int n, const double *values)
{
    if (!s || !key || (n > 0 && !values)) return sw__seterr(SW_ERR_INVALID, "sw_problem_add_set: NULL argument");
    if (s->n_vars >= SW_OPT_MAX_VARS) return sw__seterr(SW_ERR_LIMIT, "at most %d variables", SW_OPT_MAX_VARS);
    if (n < 1 || n > SW_OPT_MAX_VALUES)
        return sw__seterr(SW_ERR_LIMIT, "%s: %d values; give 1 to %d", key, n, SW_OPT_MAX_VALUES);
    int st = check_key(key);
    if (st) return st;
    if (strlen(key) >= SW_OPT_KEY_MAX) return sw__seterr(SW_ERR_LIMIT, "key '%s' is too long", key);
    sw_opt_variable *v = &s->vars[s->n_vars];
    memset(v, 0, sizeof *v);
    snprintf(v->key, sizeof v->key, "%s", key);
    v->discrete = 1;
    v->n_values = n;
    for (int i = 0; i < n; i++) v->values[i] = values[i];
    v->lower = v->upper = v->start = NAN;
    s->n_vars++;
    return SW_OK;
}

int sw_problem_add_constraint(sw_problem *s, const char *quantity, double lower, double upper)
{
    if (!s || !quantity) return sw__seterr(SW_ERR_INVALID, "sw_problem_add_constraint: NULL argument");
    if (s->n_constraints >= SW_OPT_MAX_CONSTRAINTS - 4)
        return sw__seterr(SW_ERR_LIMIT, "at most %d constraints", SW_OPT_MAX_CONSTRAINTS - 4);
    if (strlen(quantity) >= SW_OPT_KEY_MAX)
        return sw__seterr(SW_ERR_LIMIT, "constraint '%s': longer than %d characters", quantity, SW_OPT_KEY_MAX - 1);
    if (!sw_opt_quantity_find(quantity)) {
        sw_objective ex;
        const char *tn[SW_OPT_MAX_TERRAINS];
        for (int k = 0; k < s->n_terrains && k < SW_OPT_MAX_TERRAINS; k++) tn[k] = s->terrains[k].name;
        int st = sw__opt_constraint_expr(&ex, quantity, 1, s->n_terrains, tn);
        if (st < 0) return SW_ERR_INVALID;
    }
    sw_opt_constraint *c = &s->constraints[s->n_constraints];
    memset(c, 0, sizeof *c);
    snprintf(c->quantity, sizeof c->quantity, "%s", quantity);
    c->lower = lower;
    c->upper = upper;
    s->n_constraints++;
    return SW_OK;
}

/* An objective's terms: known quantities, terrains of the study. */
static int objective_check(const sw_problem *s, const sw_objective *o, const char *what)
{
    if (o->n_terms < 1 || o->n_terms > SW_OBJ_MAX_TERMS)
        return sw__seterr(SW_ERR_RANGE, "%s: %d terms; give 1 to %d", what, o->n_terms, SW_OBJ_MAX_TERMS);
    for (int i = 0; i < o->n_terms; i++) {
        const sw_obj_term *t = &o->terms[i];
        if (!sw__objective_qty_known(t->quantity))
            return sw__seterr(SW_ERR_INVALID, "%s: unknown quantity '%s'", what, t->quantity);
        if (!isfinite(t->weight)) return sw__seterr(SW_ERR_RANGE, "%s: the weight of %s is not finite", what, t->quantity);
        if (t->over < SW_OVER_MEAN || t->over > SW_OVER_TERRAIN ||
            (t->over == SW_OVER_TERRAIN && (t->terrain < 0 || t->terrain >= s->n_terrains)))
            return sw__seterr(SW_ERR_RANGE, "%s: %s names terrain %d of %d", what, t->quantity, t->terrain, s->n_terrains);
    }
    return SW_OK;
}

int sw__opt_constraint_expr(sw_objective *ex, const char *text, int lower, int nt, const char *const *tnames)
{
    memset(ex, 0, sizeof *ex);
    if (sw_opt_quantity_find(text)) return 0;
    /* not a name: an expression of terms, as an objective's (a worst term
     * is the least favourable terrain for the bound: the smallest value of
     * a term with a positive weight under a min) */
    ex->maximize = lower;
    int st = sw__objective_parse_terms(ex, text, text, nt, tnames);
    if (st) {
        char m[600];
        snprintf(m, sizeof m, "%s", sw_errmsg());
        const char *sug = sw_opt_quantity_suggest(text);
        if (!strpbrk(text, " +-@") && sug)
            sw__seterr(SW_ERR_INVALID, "unknown quantity '%s' (did you mean '%s'?)", text, sug);
        else if (!strpbrk(text, " +-@"))
            sw__seterr(SW_ERR_INVALID, "unknown quantity '%s'", text);
        else sw__seterr(st, "'%s': %s", text, m);
        return -1;
    }
    snprintf(ex->text, sizeof ex->text, "%s", text);
    snprintf(ex->quantity, sizeof ex->quantity, "%s", text);
    return 1;
}

int sw_problem_validate(const sw_problem *s)
{
    if (!s) return sw__seterr(SW_ERR_INVALID, "study is NULL");
    const char *bad = sw__file_name_problem(s->name);
    char shown[1100];
    sw__file_name_shown(s->name, shown, sizeof shown);
    if (bad) return sw__seterr(SW_ERR_RANGE, "study name '%s' %s (names are used for output folders)", shown, bad);
    /* The base design itself need not be valid (the variables change it;
     * a rejected start point is replaced, see run_combo): each point is
     * validated when it is evaluated. */
    int st;
    if (s->n_terrains < 1 || s->n_terrains > SW_OPT_MAX_TERRAINS)
        return sw__seterr(SW_ERR_RANGE, "%d terrains: give 1 to %d", s->n_terrains, SW_OPT_MAX_TERRAINS);
    for (int i = 0; i < s->n_terrains; i++) {
        if ((st = sw_terrain_validate(&s->terrains[i]))) return st;
        if (!(s->weights[i] > 0) || !isfinite(s->weights[i]))
            return sw__seterr(SW_ERR_RANGE, "terrain %s: weight %g must be a positive number", s->terrains[i].name,
                              s->weights[i]);
    }
    if ((st = objective_check(s, &s->objective, "objective"))) return st;
    if (s->n_objectives < 0 || s->n_objectives > SW_OPT_MAX_OBJECTIVES || s->n_objectives == 1)
        return sw__seterr(SW_ERR_RANGE, "%d objectives: give 2 or 3 for a Pareto front (or one objective)",
                          s->n_objectives);
    for (int i = 0; i < s->n_objectives; i++)
        if ((st = objective_check(s, &s->objectives[i], "objectives"))) return st;
    if (s->n_objectives > 0 && (s->front_points < 2 || s->front_points > 1000))
        return sw__seterr(SW_ERR_RANGE, "front: points = %d: give 2 to 1000", s->front_points);
    if (s->n_vars < 1 || s->n_vars > SW_OPT_MAX_VARS)
        return sw__seterr(SW_ERR_RANGE, "%d variables: give 1 to %d", s->n_vars, SW_OPT_MAX_VARS);
    int nc = 0;
    for (int i = 0; i < s->n_vars; i++) {
        const sw_opt_variable *v = &s->vars[i];
        if ((st = check_key(v->key))) return st;
        for (int j = 0; j < i; j++)
            if (!strcmp(s->vars[j].key, v->key)) return sw__seterr(SW_ERR_INVALID, "variable %s is given twice", v->key);
        if (v->discrete) {
            if (v->n_values < 1 || v->n_values > SW_OPT_MAX_VALUES)
                return sw__seterr(SW_ERR_LIMIT, "%s: %d values; give 1 to %d", v->key, v->n_values, SW_OPT_MAX_VALUES);
            for (int k = 0; k < v->n_values; k++) {
                if ((st = check_value(&s->base, v->key, v->values[k]))) return st;
                for (int j = 0; j < k; j++)
                    if (v->values[j] == v->values[k])
                        return sw__seterr(SW_ERR_INVALID, "%s: the value %g is given twice", v->key, v->values[k]);
            }
        } else {
            nc++;
            const sw_key_info *ki = sw_design_key_find(v->key);
            if (ki->type == SW_KEY_INTEGER)
                return sw__seterr(SW_ERR_INVALID, "%s takes whole numbers: give it a set of values, not a range",
                                  v->key);
            if (!isfinite(v->lower) || !isfinite(v->upper) || !(v->lower < v->upper))
                return sw__seterr(SW_ERR_RANGE, "%s: bounds [%g, %g]: need finite min < max", v->key, v->lower, v->upper);
            if ((st = check_value(&s->base, v->key, v->lower)) || (st = check_value(&s->base, v->key, v->upper))) {
                char m[900];
                snprintf(m, sizeof m, "%s", sw_errmsg());
                return sw__seterr(st, "bounds of %s: %s", v->key, m);
            }
            if (!isnan(v->start) && !(v->start >= v->lower && v->start <= v->upper))
                return sw__seterr(SW_ERR_RANGE, "%s: start %g is outside [%g, %g]", v->key, v->start, v->lower, v->upper);
        }
    }
    if (s->n_constraints < 0 || s->n_constraints > SW_OPT_MAX_CONSTRAINTS - 4)
        return sw__seterr(SW_ERR_LIMIT, "%d constraints: at most %d", s->n_constraints, SW_OPT_MAX_CONSTRAINTS - 4);
    for (int i = 0; i < s->n_constraints; i++) {
        const sw_opt_constraint *c = &s->constraints[i];
        if (!sw_opt_quantity_find(c->quantity)) {
            sw_objective ex;
            const char *tn[SW_OPT_MAX_TERRAINS];
            for (int k = 0; k < s->n_terrains; k++) tn[k] = s->terrains[k].name;
            if (sw__opt_constraint_expr(&ex, c->quantity, isfinite(c->lower), s->n_terrains, tn) < 0) {
                char m[700];
                snprintf(m, sizeof m, "%s", sw_errmsg());
                return sw__seterr(SW_ERR_INVALID, "constraint on %s", m);
            }
            if (isfinite(c->lower) && isfinite(c->upper))
                for (int k = 0; k < ex.n_terms; k++)
                    if (ex.terms[k].over == SW_OVER_WORST)
                        return sw__seterr(SW_ERR_INVALID, "constraint %s: a worst term takes a min or a max, not both",
                                          c->quantity);
        }
        for (int j = 0; j < i; j++)
            if (!strcmp(s->constraints[j].quantity, c->quantity))
                return sw__seterr(SW_ERR_INVALID, "constraint %s is given twice (give min and max in one)", c->quantity);
        if (isnan(c->lower) || isnan(c->upper) || (isinf(c->lower) && isinf(c->upper)) || c->lower > c->upper ||
            c->lower == INFINITY || c->upper == -INFINITY)
            return sw__seterr(SW_ERR_RANGE, "constraint %s: need a min, a max or both, with min <= max", c->quantity);
        if (!(c->scale >= 0) || !isfinite(c->scale))
            return sw__seterr(SW_ERR_RANGE, "constraint %s: scale must be >= 0 (0: automatic)", c->quantity);
    }
    nlopt_algorithm a;
    int uses_ipopt = 0;
    if (!strcmp(s->algorithm, "auto")) {
        if (!strcmp(s->local_algorithm, "ipopt")) uses_ipopt = 1;
        else if (strncmp(s->local_algorithm, "nlopt:", 6))
            return sw__seterr(SW_ERR_INVALID, "local_algorithm '%s': give nlopt:NAME or ipopt", s->local_algorithm);
        else if ((st = sw__opt_nlopt_parse(s->local_algorithm, &a, "local_algorithm"))) return st;
    } else if (!strcmp(s->algorithm, "ipopt")) {
        uses_ipopt = 1;
    } else if (!strncmp(s->algorithm, "nlopt:", 6)) {
        if ((st = sw__opt_nlopt_parse(s->algorithm, &a, "algorithm"))) return st;
        if (strncmp(s->local_algorithm, "nlopt:", 6))
            return sw__seterr(SW_ERR_INVALID, "local_algorithm '%s': with an NLopt algorithm give nlopt:NAME",
                              s->local_algorithm);
        if ((st = sw__opt_nlopt_parse(s->local_algorithm, &a, "local_algorithm"))) return st;
    } else {
        return sw__seterr(SW_ERR_INVALID, "algorithm '%s': give auto, ipopt or nlopt:NAME (e.g. nlopt:LN_COBYLA)",
                          s->algorithm);
    }
    (void)uses_ipopt;
    (void)nc;
    if (s->global_samples < 0 || s->global_samples > 100000)
        return sw__seterr(SW_ERR_RANGE, "global_samples = %d: give 0 (automatic) to 100000", s->global_samples);
    if (s->starts < 1 || s->starts > 1000) return sw__seterr(SW_ERR_RANGE, "starts = %d: give 1 to 1000", s->starts);
    if (s->max_evaluations < 1 || s->max_evaluations > 100000000L)
        return sw__seterr(SW_ERR_RANGE, "max_evaluations = %ld: give 1 to 1e8", s->max_evaluations);
    if (!(s->max_time >= 0) || !isfinite(s->max_time))
        return sw__seterr(SW_ERR_RANGE, "max_time_s must be >= 0 (0: no limit)");
    if (!(s->xtol >= 0 && s->xtol < 1)) return sw__seterr(SW_ERR_RANGE, "xtol = %g: give 0 <= xtol < 1", s->xtol);
    if (!(s->ftol_rel >= 0 && s->ftol_rel < 1))
        return sw__seterr(SW_ERR_RANGE, "ftol_rel = %g: give 0 <= ftol_rel < 1", s->ftol_rel);
    if (!(s->constraint_tol >= 0) || !isfinite(s->constraint_tol))
        return sw__seterr(SW_ERR_RANGE, "constraint_tolerance must be >= 0");
    if (!(s->penalty > 0) || !isfinite(s->penalty)) return sw__seterr(SW_ERR_RANGE, "penalty must be > 0");
    if (s->max_combinations < 1 || s->max_combinations > 1000000)
        return sw__seterr(SW_ERR_RANGE, "max_combinations = %d: give 1 to 1000000", s->max_combinations);
    if (s->threads < 0 || s->threads > 4096) return sw__seterr(SW_ERR_RANGE, "threads = %d: give 0 to 4096", s->threads);
    if ((st = sw_model_options_validate(&s->model))) return st;
    return SW_OK;
}

/* ---- the run-time problem ------------------------------------------------------- */

double sw__opt_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void add_implicit(problem *p, const char *q, double lower)
{
    for (int i = 0; i < p->ncons; i++)
        if (!strcmp(p->cons[i].quantity, q)) return; /* the study bounds it itself */
    if (p->ncons >= SW_OPT_MAX_CONSTRAINTS) return;
    sw_opt_constraint *c = &p->cons[p->ncons++];
    memset(c, 0, sizeof *c);
    snprintf(c->quantity, sizeof c->quantity, "%s", q);
    c->lower = lower;
    c->upper = INFINITY;
    c->implicit = 1;
}

static int prob_init(problem *p, const sw_problem *s)
{
    memset(p, 0, sizeof *p);
    int st = sw_problem_validate(s);
    if (st) return st;
    p->s = s;
    for (int i = 0; i < s->n_vars; i++) {
        if (s->vars[i].discrete) {
            p->dv[p->nd++] = i;
        } else {
            p->lo[p->nc] = s->vars[i].lower;
            p->hi[p->nc] = s->vars[i].upper;
            p->cv[p->nc++] = i;
        }
    }
    sw__normalize_weights(s->weights, s->n_terrains, p->w);
    p->sense = s->objective.maximize ? -1.0 : 1.0;
    /* objective scale: for a speed, the base design's wave bound, an upper
     * bound of its speed; typical magnitudes for other quantities */
    p->fscale = sw__objective_scale(&s->objective, &s->base);
    p->speed_like = 1;
    for (int i = 0; i < s->objective.n_terms; i++) {
        const sw_obj_term *t = &s->objective.terms[i];
        p->gscale[i] = sw__objective_term_scale(t, &s->base);
        p->guided_term[i] = s->stuck_guidance && sw__objective_term_guided(&s->objective, t);
        if (!sw__objective_term_guided(&s->objective, t)) p->speed_like = 0;
    }
    /* constraints: the study's, then the implicit ones it does not bound itself */
    for (int i = 0; i < s->n_constraints; i++) p->cons[p->ncons++] = s->constraints[i];
    add_implicit(p, "helix_clearance_mm", 0.0);
    add_implicit(p, "bend_radius_margin_mm", 0.0);
    add_implicit(p, "wave_bound_margin_mm_s", 0.0);
    add_implicit(p, "buildability_margin", 0.0); /* the best design always exports (issue 15) */
    int motor = s->base.stall_torque > 0 && s->base.no_load_rps > 0;
    for (int i = 0; i < s->n_vars; i++)
        if (!strcmp(s->vars[i].key, "motor.stall_torque_Nm") || !strcmp(s->vars[i].key, "motor.no_load_rps")) motor = 1;
    if (motor) add_implicit(p, "torque_margin_Nm", 0.0);
    p->nrows = 0;
    for (int i = 0; i < p->ncons; i++) {
        sw_opt_constraint *c = &p->cons[i];
        cons_rt *r = &p->crt[i];
        r->q = sw__opt_qty_find(c->quantity);
        const char *tn[SW_OPT_MAX_TERRAINS];
        for (int k = 0; k < s->n_terrains; k++) tn[k] = s->terrains[k].name;
        r->expr = sw__opt_constraint_expr(&r->ex, c->quantity, isfinite(c->lower), s->n_terrains, tn) == 1;
        if (r->expr) {
            r->kind = SW_QTY_DERIVED;
            for (int k = 0; k < r->ex.n_terms; k++)
                if (sw__objective_term_is_result(&r->ex.terms[k])) r->kind = SW_QTY_RESULT;
            r->q = -1;
        } else
        r->kind = r->q == -1 ? SW_QTY_DESIGN
                  : r->q < 0 || sw_quantity_row((sw_qid)r->q)->kind != SW_QK_RESULT ? SW_QTY_DERIVED
                             : SW_QTY_RESULT; /* q <= -2: a buildability margin */
        double sc = c->scale;
        if (!(sc > 0)) {
            sc = 0;
            if (isfinite(c->lower)) sc = fabs(c->lower);
            if (isfinite(c->upper) && fabs(c->upper) > sc) sc = fabs(c->upper);
            if (!(sc > 0) && r->expr) sc = sw__objective_scale(&r->ex, &s->base);
            if (!(sc > 0)) {
                if (r->q >= 0) sc = sw_quantity_row((sw_qid)r->q)->typical;
                else if (r->q <= -2) sc = 1.0; /* a margin: mm or deg */
                else if (sw_design_get(&s->base, c->quantity, &sc) != SW_OK || !(fabs(sc) > 0)) sc = 1.0;
                sc = fabs(sc);
            }
        }
        r->scale = sc;
        p->nrows += isfinite(c->lower) + isfinite(c->upper);
    }
    p->nthreads = s->threads > 0 ? s->threads : omp_get_max_threads();
    if (p->nthreads < 1) p->nthreads = 1;
    p->is_auto = !strcmp(s->algorithm, "auto");
    const char *local = p->is_auto ? s->local_algorithm : s->algorithm;
    if (!strcmp(local, "ipopt")) {
        p->local_kind = ALG_IPOPT;
        if ((st = sw__opt_ipopt_need())) return st; /* loaded here, not at the first local run */
    } else {
        p->local_kind = ALG_NLOPT;
        sw__opt_nlopt_parse(local, &p->nl_alg, "algorithm");
    }
    if (!strncmp(s->local_algorithm, "nlopt:", 6)) sw__opt_nlopt_parse(s->local_algorithm, &p->nl_local, "local_algorithm");
    else p->nl_local = NLOPT_LN_BOBYQA;
    /* Ipopt's linear solver (MUMPS) keeps global state: one Ipopt at a time */
    p->parallel_runs = p->local_kind != ALG_IPOPT;
    p->n_samples = s->global_samples > 0 ? s->global_samples : (12 * p->nc > 24 ? 12 * p->nc : 24);
    p->best_obj = NAN;
    p->t0 = sw__opt_now();
    return SW_OK;
}

int sw__opt_prob_new(problem **out, const sw_problem *s)
{
    problem *p = sw__malloc(sizeof *p);
    if (!p) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    int st = prob_init(p, s);
    if (st) {
        free(p);
        return st;
    }
    *out = p;
    return SW_OK;
}

/* ---- where a value sits in its range ---- */

int sw_opt_variable_at_bound(const sw_opt_variable *v, double x)
{
    double lo = v->lower, hi = v->upper;
    if (v->discrete) {
        lo = hi = v->values[0];
        for (int i = 1; i < v->n_values; i++) {
            if (v->values[i] < lo) lo = v->values[i];
            if (v->values[i] > hi) hi = v->values[i];
        }
    }
    double tol = 1e-6 * (hi - lo);
    if (!(hi > lo)) return 0;
    if (x <= lo + tol) return -1;
    if (x >= hi - tol) return 1;
    return 0;
}

const char *sw_opt_bound_str(int at_bound)
{
    return at_bound < 0 ? "lower" : (at_bound > 0 ? "upper" : "interior");
}
