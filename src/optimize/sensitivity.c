/* Sensitivities and active bounds at the optimum (issue 16): which bounds
 * and constraints hold the best design where it is, their Lagrange
 * multipliers (least squares on the KKT stationarity of the Lagrangian over
 * the continuous variables), and the derivative and elasticity of the
 * optimal objective f* with respect to every design key that is not a
 * variable, every numeric terrain parameter and the variables themselves
 * (envelope theorem: d f* / dp = df/dp - sum over active constraints of
 * lambda_j dg_j/dp, each partial a central difference at the optimum).  A
 * file of its own because it is a post-processing of a finished run: it
 * only evaluates points (sw__opt_eval_point, in parallel) and never
 * searches.  The method and its tolerances are in docs/optimize.md,
 * "Sensitivities and active bounds". */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <omp.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "model/steady.h"
#include "optimize/internal.h"
#include "sidewind/text.h"

/* summary.json's "active" and "sensitivities" members (with their leading
 * comma), for sw_opt_write (output.c declares it too: internal.h is not
 * this file's). */
void sw__opt_sens_json(FILE *f, const sw_opt_result *r, const sw_problem *s);

/* Relative step of the parameters' central differences: truncation error
 * ~ (h/p)^2 = 1e-6 and the steady state's rounding (~1e-10 relative) over
 * h/p gives ~1e-7: both far below the 1e-3 the elasticities are good for. */
#define REL_STEP 1e-3
/* A constraint is active when its value is within this fraction of its
 * scale of a bound (docs/optimize.md). */
#define ACTIVE_TOL 1e-3

/* The sense of the objective, in one place (the objective's representation
 * is the lead's): 1 maximize, 0 minimize. */
static int obj_maximize(const problem *p) { return p->sense < 0; }
/* The objective's column name ("speed_mm_s"), for the advice. */
static const char *obj_name(const sw_problem *s) { return sw_objective_quantity(&s->objective); }

/* ---- the parameters -------------------------------------------------------- */

typedef struct tparam {
    const char *key;
    size_t offset;
    double scale; /* file value * scale = struct value */
} tparam;

#define TOFF(f) offsetof(sw_terrain, f)
/* The terrain's numeric parameters (as in terrain files, model/terrain_file.c). */
static const tparam tparams[] = {
    {"zeta_N_per_cm3", TOFF(zeta), 1e6},         {"C", TOFF(C), 1},
    {"gamma0_deg", TOFF(gamma0), SW_DEG},         {"lambda", TOFF(lambda), 1},
    {"rho_c_kg_per_m3", TOFF(rho_c), 1},          {"dh_k", TOFF(dh_k), 1},
    {"friction_angle_deg", TOFF(friction_angle), SW_DEG}, {"youngs_modulus_MPa", TOFF(youngs_modulus), 1e6},
    {"poisson_ratio", TOFF(poisson), 1},          {"wall_friction_deg", TOFF(wall_friction), SW_DEG},
    {"K0", TOFF(K0), 1},
};
#define NTP (int)(sizeof tparams / sizeof tparams[0])

/* One parameter being differenced: a design key, or terrain k's tparam. */
typedef struct pdef {
    int kind;              /* 0 design key, 1 terrain */
    const char *key;
    int terrain, tp;
} pdef;

static int is_variable(const sw_problem *s, const char *key)
{
    for (int i = 0; i < s->n_vars; i++)
        if (!strcmp(s->vars[i].key, key)) return 1;
    return 0;
}

/* The value of a parameter in s (file units). */
static double param_get(const sw_problem *s, const pdef *d)
{
    if (d->kind == 0) {
        double v = NAN;
        if (sw_design_get(&s->base, d->key, &v) != SW_OK) return NAN;
        return v;
    }
    const sw_terrain *t = &s->terrains[d->terrain];
    return *(const double *)((const char *)t + tparams[d->tp].offset) / tparams[d->tp].scale;
}

/* Set a parameter in s; nonzero when the value is refused. */
static int param_set(sw_problem *s, const pdef *d, double v)
{
    if (d->kind == 0) return sw_design_set(&s->base, d->key, v);
    sw_terrain *t = &s->terrains[d->terrain];
    if (!strcmp(tparams[d->tp].key, "zeta_N_per_cm3")) sw_terrain_set_zeta(t, v * 1e6);
    else *(double *)((char *)t + tparams[d->tp].offset) = v * tparams[d->tp].scale;
    return sw_terrain_validate(t);
}

/* Why a parameter is not differenced, or NULL. */
static const char *param_skip(const sw_problem *s, const pdef *d)
{
    if (d->kind == 0) {
        if (!strcmp(d->key, "mass_g") && s->base.mass_auto)
            return "mass_g: auto: the mass follows the parts (motor.mass_g and material.density_g_per_cm3 move it)";
        return NULL;
    }
    const sw_terrain *t = &s->terrains[d->terrain];
    const char *k = tparams[d->tp].key;
    if (!strcmp(k, "zeta_N_per_cm3") && t->has_coefficients) return "the terrain has its own coefficients, no zeta";
    if (!strcmp(k, "dh_k") && t->dh_mode == SW_DH_OFF) return "dh_mode off: dh_k is not used";
    if (!strcmp(k, "K0") && isnan(t->K0)) return "K0 not given: 1 - sin(friction angle) (see friction_angle_deg)";
    return NULL;
}

/* ---- the evaluations -------------------------------------------------------- */

typedef struct task {
    sw_problem *sp; /* NULL: the study itself */
    problem *p;
    double x[SW_OPT_MAX_VARS];
    point pt;
} task;

/* Evaluate every task (in parallel; each has its own problem): the centre
 * (task 0) first, solved; the others predicted from its states by the
 * implicit function theorem (model/steady.h) where that applies (the
 * problem predictable, the centre moving on every terrain), else solved.
 * Predictions still show a kink of the force in p within the step: the
 * smoothness check compares the steps h and 2h of predictions. */
/* 1 if memory ran out in an evaluation (no value of the table can be trusted then) */
static int run_tasks(task *t, int n, int nthreads)
{
    if (n < 1 || !t[0].p) return 0;
    const problem *p0 = t[0].p;
    const sw_problem *s = p0->s;
    sw_design d0;
    sw_steady_result *rs = sw__calloc(SW_OPT_MAX_TERRAINS, sizeof *rs);
    sw__steady_lin *lin = sw__calloc(SW_OPT_MAX_TERRAINS, sizeof *lin);
    int use = rs && lin && sw__opt_predictable(p0);
    sw__opt_eval_point(p0, t[0].x, &t[0].pt, &d0, rs);
    use = use && !t[0].pt.failed;
    for (int k = 0; use && k < s->n_terrains; k++)
        use = sw__steady_linearizable(&rs[k], &s->model) &&
              sw__steady_linearize(&lin[k], &d0, &s->terrains[k], &s->model, &rs[k]) == SW_OK;
    if (!use) sw_errclear();
#pragma omp parallel for num_threads(nthreads) schedule(dynamic, 1)
    for (int k = 1; k < n; k++) {
        if (!t[k].p) continue;
        if (use) sw__opt_eval_point_from(t[k].p, t[k].x, &t[k].pt, lin);
        else sw__opt_eval_point(t[k].p, t[k].x, &t[k].pt, NULL, NULL);
    }
    free(rs);
    free(lin);
    int oom = 0;
    for (int k = 0; k < n; k++) oom |= t[k].p && t[k].pt.oom;
    return oom;
}

/* Evaluated and moving on every terrain (a stencil point past an active
 * constraint is infeasible, and counts). */
static int task_ok(const task *t)
{
    if (!t->p || t->pt.failed) return 0;
    for (int k = 0; k < t->p->s->n_terrains; k++)
        if (t->pt.rec.stuck[k]) return 0;
    return 1;
}

/* ---- linear algebra: least squares for the multipliers ---------------------- */

/* Solve min |g - A^T lam| (A: na rows of length nc) by the normal equations
 * with Gauss-Jordan elimination and partial pivoting; a dependent row
 * (pivot below 1e-12 of the largest diagonal) gets lam = 0.  Returns the
 * number of dependent rows. */
static int lsq(int na, int nc, const double *A, const double *g, double *lam)
{
    double M[SW_SENS_MAX_ACTIVE][SW_SENS_MAX_ACTIVE + 1];
    double dmax = 0;
    for (int a = 0; a < na; a++) {
        for (int b = 0; b < na; b++) {
            double s = 0;
            for (int i = 0; i < nc; i++) s += A[a * nc + i] * A[b * nc + i];
            M[a][b] = s;
        }
        double r = 0;
        for (int i = 0; i < nc; i++) r += A[a * nc + i] * g[i];
        M[a][na] = r;
        if (M[a][a] > dmax) dmax = M[a][a];
    }
    int dep = 0, used[SW_SENS_MAX_ACTIVE] = {0}, row_of[SW_SENS_MAX_ACTIVE];
    for (int c = 0; c < na; c++) {
        int piv = -1;
        for (int a = 0; a < na; a++)
            if (!used[a] && (piv < 0 || fabs(M[a][c]) > fabs(M[piv][c]))) piv = a;
        row_of[c] = -1;
        if (piv < 0 || !(fabs(M[piv][c]) > 1e-12 * dmax)) {
            dep++;
            for (int a = 0; a < na; a++) M[a][c] = 0; /* lam_c = 0 */
            continue;
        }
        used[piv] = 1;
        row_of[c] = piv;
        for (int a = 0; a < na; a++) {
            if (a == piv || M[a][c] == 0) continue;
            double f = M[a][c] / M[piv][c];
            for (int b = c; b <= na; b++) M[a][b] -= f * M[piv][b];
        }
    }
    for (int c = 0; c < na; c++) lam[c] = row_of[c] < 0 ? 0 : M[row_of[c]][na] / M[row_of[c]][c];
    return dep;
}

/* ---- the active set ---------------------------------------------------------- */

static double cons_scale(const problem *p, const sw_opt_result *r, int j)
{
    if (j < p->ncons && !strcmp(p->cons[j].quantity, r->constraints[j].quantity)) return p->crt[j].scale;
    const sw_opt_constraint *c = &r->constraints[j];
    double sc = isfinite(c->lower) ? fabs(c->lower) : 0;
    if (isfinite(c->upper) && fabs(c->upper) > sc) sc = fabs(c->upper);
    return sc > 0 ? sc : 1.0;
}

/* The variables on a bound and the constraints on one (tolerance ACTIVE_TOL of the scale). */
static void find_active(sw_opt_sensitivity *t, const problem *p, const sw_problem *s, const sw_opt_result *r)
{
    t->n_active = 0;
    for (int i = 0; i < s->n_vars; i++) {
        const sw_opt_variable *v = &s->vars[i];
        int b = sw_opt_variable_at_bound(v, r->best.x[i]);
        if (!b) continue;
        sw_opt_active *a = &t->active[t->n_active++];
        memset(a, 0, sizeof *a);
        a->constraint = 0;
        a->index = i;
        snprintf(a->name, sizeof a->name, "%s", v->key);
        a->side = b;
        a->value = r->best.x[i];
        double lo = v->lower, hi = v->upper;
        if (v->discrete) {
            lo = hi = v->values[0];
            for (int k = 1; k < v->n_values; k++) {
                if (v->values[k] < lo) lo = v->values[k];
                if (v->values[k] > hi) hi = v->values[k];
            }
        }
        a->bound = b < 0 ? lo : hi;
        a->scale = hi - lo;
        a->multiplier = a->widen_gain = NAN;
    }
    for (int j = 0; j < r->n_constraints && t->n_active < SW_SENS_MAX_ACTIVE; j++) {
        const sw_opt_constraint *c = &r->constraints[j];
        double v = r->best.constraint[j], sc = cons_scale(p, r, j);
        if (isnan(v)) continue;
        int side = 0;
        if (isfinite(c->lower) && fabs(v - c->lower) <= ACTIVE_TOL * sc) side = -1;
        else if (isfinite(c->upper) && fabs(v - c->upper) <= ACTIVE_TOL * sc) side = 1;
        if (!side) continue;
        sw_opt_active *a = &t->active[t->n_active++];
        memset(a, 0, sizeof *a);
        a->constraint = 1;
        a->index = j;
        snprintf(a->name, sizeof a->name, "%s", c->quantity);
        a->side = side;
        a->value = v;
        a->bound = side < 0 ? c->lower : c->upper;
        a->scale = sc;
        a->multiplier = a->widen_gain = NAN;
    }
}

/* The advice sentence of an active bound or constraint. */
static void advise(sw_opt_active *a, int maximize, const char *q)
{
    const char *side = a->side < 0 ? "lower" : "upper";
    if (isnan(a->multiplier)) {
        snprintf(a->advice, sizeof a->advice, "%s at the %s end of its set (%.6g): add values beyond it or accept it",
                 a->name, a->side < 0 ? "low" : "high", a->bound);
        return;
    }
    /* widening (moving the bound outwards) helps when the gain has the objective's sense */
    int helps = maximize ? a->widen_gain > 0 : a->widen_gain < 0;
    if (!a->constraint)
        snprintf(a->advice, sizeof a->advice,
                 "%s at its %s bound %.6g: %s (10 %% more range: %+.4g %s)", a->name, side, a->bound,
                 helps ? "widen the range or accept it" : "the objective does not gain beyond it (check convergence)",
                 a->widen_gain, q);
    else
        snprintf(a->advice, sizeof a->advice,
                 "%s at its %s bound %.6g: relaxing it by 10 %% of %.4g gives %+.4g %s%s", a->name, side,
                 a->bound, a->scale, a->widen_gain, q, helps ? "" : " (it does not bind: check convergence)");
}

/* ---- the computation --------------------------------------------------------- */

typedef struct ctx {
    const sw_problem *s;
    const sw_opt_result *r;
    problem *p0;
    int nc;            /* continuous variables */
    int ng;            /* gradient tasks: 2 per continuous variable, after the centre */
    int np;            /* parameters */
    pdef *defs;
    double *h;         /* parameter steps (file units), NaN: skipped */
    const char **skip; /* notes */
    task *tasks;       /* centre, gradient, then 2 per parameter */
    int nt;
} ctx;

/* Parameter definitions: the design keys, then each terrain's parameters. */
static int build_params(ctx *c)
{
    const sw_problem *s = c->s;
    size_t nk = sw_design_key_count();
    int cap = (int)nk + s->n_terrains * NTP;
    c->defs = sw__calloc((size_t)cap, sizeof *c->defs);
    if (!c->defs) return SW_ERR_NOMEM;
    c->np = 0;
    for (size_t i = 0; i < nk; i++) {
        const sw_key_info *k = sw_design_key(i);
        if ((k->type != SW_KEY_NUMBER && k->type != SW_KEY_INTEGER) || is_variable(s, k->key)) continue;
        c->defs[c->np++] = (pdef){0, k->key, 0, k->type == SW_KEY_INTEGER ? -1 : 0};
    }
    for (int k = 0; k < s->n_terrains; k++)
        for (int j = 0; j < NTP; j++) c->defs[c->np++] = (pdef){1, tparams[j].key, k, j};
    return SW_OK;
}

static int new_task(task *t, const sw_problem *s, const double *x, const pdef *d, double v)
{
    memset(t, 0, sizeof *t);
    memcpy(t->x, x, sizeof t->x);
    const sw_problem *use = s;
    if (d) {
        t->sp = sw__malloc(sizeof *t->sp);
        if (!t->sp) return SW_ERR_NOMEM;
        *t->sp = *s;
        if (param_set(t->sp, d, v) != SW_OK) {
            sw_errclear();
            return SW_OK; /* refused: p stays NULL */
        }
        use = t->sp;
    }
    if (sw__opt_prob_new(&t->p, use) != SW_OK) {
        sw_errclear();
        t->p = NULL;
    }
    return SW_OK;
}

/* The tasks: the centre, the gradient stencil, two per parameter. */
static int build_tasks(ctx *c)
{
    const sw_problem *s = c->s;
    const double *xs = c->r->best.x;
    c->ng = 2 * c->nc;
    c->nt = 1 + c->ng + 4 * c->np;
    c->tasks = sw__calloc((size_t)c->nt, sizeof *c->tasks);
    c->h = sw__calloc((size_t)c->np, sizeof *c->h);
    c->skip = sw__calloc((size_t)c->np, sizeof *c->skip);
    if (!c->tasks || !c->h || !c->skip) return SW_ERR_NOMEM;
    if (new_task(&c->tasks[0], s, xs, NULL, 0)) return SW_ERR_NOMEM;
    for (int i = 0; i < c->nc; i++) {
        int vi = c->p0->cv[i];
        double hx = SW_OPT_FD_STEP * (c->p0->hi[i] - c->p0->lo[i]);
        int b = sw_opt_variable_at_bound(&s->vars[vi], xs[vi]);
        double x1[SW_OPT_MAX_VARS], x2[SW_OPT_MAX_VARS];
        memcpy(x1, xs, sizeof x1);
        memcpy(x2, xs, sizeof x2);
        /* interior: x +- h; on a bound: x + h, x + 2h into the range */
        double d1 = b < 0 ? hx : b > 0 ? -hx : hx, d2 = b < 0 ? 2 * hx : b > 0 ? -2 * hx : -hx;
        x1[vi] += d1;
        x2[vi] += d2;
        if (new_task(&c->tasks[1 + 2 * i], s, x1, NULL, 0) || new_task(&c->tasks[2 + 2 * i], s, x2, NULL, 0))
            return SW_ERR_NOMEM;
    }
    for (int k = 0; k < c->np; k++) {
        const pdef *d = &c->defs[k];
        task *ta = &c->tasks[1 + c->ng + 4 * k], *tb = ta + 1;
        memset(ta, 0, 4 * sizeof *ta);
        double v = param_get(s, d);
        c->h[k] = NAN;
        if (d->kind == 0 && d->tp < 0) c->skip[k] = "an integer key: no derivative";
        else c->skip[k] = param_skip(s, d);
        if (!c->skip[k] && !isfinite(v)) c->skip[k] = "no value";
        if (c->skip[k]) continue;
        double h = v != 0 ? REL_STEP * fabs(v) : REL_STEP; /* 0: an absolute step in the key's unit */
        c->h[k] = h;
        /* p +- h, and p +- 2h: the two central differences agree where f is smooth */
        if (new_task(ta, s, xs, d, v + h) || new_task(tb, s, xs, d, v - h) || new_task(ta + 2, s, xs, d, v + 2 * h) ||
            new_task(ta + 3, s, xs, d, v - 2 * h))
            return SW_ERR_NOMEM;
    }
    return SW_OK;
}

/* Objective and constraint j (-1: the objective) of a task. */
static double tval(const task *t, int j) { return j < 0 ? t->pt.rec.objective : t->pt.rec.constraint[j]; }

/* The gradient of the objective (j = -1) or of constraint j over the continuous variables. */
static void gradient(const ctx *c, int j, double *g)
{
    const double *xs = c->r->best.x;
    double f0 = tval(&c->tasks[0], j);
    for (int i = 0; i < c->nc; i++) {
        int vi = c->p0->cv[i];
        double hx = SW_OPT_FD_STEP * (c->p0->hi[i] - c->p0->lo[i]);
        int b = sw_opt_variable_at_bound(&c->s->vars[vi], xs[vi]);
        const task *ta = &c->tasks[1 + 2 * i], *tb = ta + 1;
        if (!task_ok(ta) || !task_ok(tb)) {
            g[i] = NAN;
            continue;
        }
        double fa = tval(ta, j), fb = tval(tb, j);
        if (!b) g[i] = (fa - fb) / (2 * hx);
        else g[i] = (b < 0 ? 1.0 : -1.0) * (-3 * f0 + 4 * fa - fb) / (2 * hx);
    }
}

/* Multipliers of the active set (least squares over the continuous variables); *res: the stationarity residual. */
static void multipliers(sw_opt_sensitivity *t, const ctx *c, double *res)
{
    int nc = c->nc;
    double gf[SW_OPT_MAX_VARS], A[SW_SENS_MAX_ACTIVE * SW_OPT_MAX_VARS], lam[SW_SENS_MAX_ACTIVE];
    int rows[SW_SENS_MAX_ACTIVE], na = 0;
    gradient(c, -1, gf);
    for (int a = 0; a < t->n_active; a++) {
        sw_opt_active *ac = &t->active[a];
        double *row = A + na * nc;
        if (!ac->constraint) {
            if (c->s->vars[ac->index].discrete) continue; /* no slope */
            for (int i = 0; i < nc; i++) row[i] = c->p0->cv[i] == ac->index;
        } else {
            gradient(c, ac->index, row);
        }
        rows[na++] = a;
    }
    int bad = 0;
    for (int i = 0; i < nc; i++) {
        res[i] = gf[i];
        bad |= !isfinite(gf[i]);
    }
    for (int k = 0; k < na * nc; k++) bad |= !isfinite(A[k]);
    if (bad) { /* a stencil point failed: no multipliers */
        snprintf(t->message, sizeof t->message, "a point next to the optimum failed: no multipliers");
        for (int a = 0; a < t->n_active; a++) advise(&t->active[a], t->maximize, obj_name(c->s));
        t->kkt_residual = NAN;
        return;
    }
    if (na > 0 && nc > 0) lsq(na, nc, A, gf, lam);
    for (int k = 0; k < na; k++) {
        sw_opt_active *ac = &t->active[rows[k]];
        ac->multiplier = lam[k];
        for (int i = 0; i < nc; i++) res[i] -= lam[k] * A[k * nc + i];
        /* widening moves the bound outwards: + at an upper bound, - at a lower one */
        ac->widen_gain = lam[k] * 0.1 * ac->scale * (ac->side > 0 ? 1 : -1);
    }
    double n1 = 0, n2 = 0;
    for (int i = 0; i < nc; i++) {
        n1 += res[i] * res[i];
        n2 += gf[i] * gf[i];
    }
    t->kkt_residual = n2 > 0 ? sqrt(n1 / n2) : 0;
    for (int a = 0; a < t->n_active; a++) advise(&t->active[a], t->maximize, obj_name(c->s));
}

/* A note when the objective is not smooth in p at the step: the central
 * differences with steps h and 2h differ by ~f_ppp h^2 / 2 for a smooth f
 * (~1e-6 relative at h = 1e-3 p); more than 1 % says a kink or a jump (a
 * count that changes, a contact that starts) within 2h. */
static void smooth_note(sw_opt_sens_param *q, const task *ta, double h)
{
    const task *tc = ta + 2, *td = ta + 3;
    if (!task_ok(tc) || !task_ok(td)) return;
    double d1 = (ta->pt.rec.objective - ta[1].pt.rec.objective) / (2 * h);
    double d2 = (tc->pt.rec.objective - td->pt.rec.objective) / (4 * h);
    double f = fabs(ta->pt.rec.objective) + fabs(ta[1].pt.rec.objective);
    if (fabs(d1 - d2) > 1e-2 * fabs(d1) + 1e-9 * f / h)
        snprintf(q->note, sizeof q->note, "not smooth at this step: d f / dp is %.4g with step %.3g and %.4g with %.3g",
                 d1, h, d2, 2 * h);
}

/* Every parameter's d f* / dp and elasticity; the variables last. */
static void fill_params(sw_opt_sensitivity *t, const ctx *c, const double *res)
{
    double f = t->objective;
    int n = 0;
    for (int k = 0; k < c->np; k++) {
        const pdef *d = &c->defs[k];
        sw_opt_sens_param *q = &t->params[n++];
        memset(q, 0, sizeof *q);
        if (d->kind == 0) snprintf(q->name, sizeof q->name, "%s", d->key);
        else snprintf(q->name, sizeof q->name, "terrain.%s@%s", d->key, c->s->terrains[d->terrain].name);
        q->kind = d->kind;
        q->value = param_get(c->s, d);
        q->step = c->h[k];
        q->dfdp = q->elasticity = NAN;
        for (int a = 0; a < SW_SENS_MAX_ACTIVE; a++) q->dg[a] = q->eg[a] = NAN;
        if (c->skip[k]) {
            snprintf(q->note, sizeof q->note, "%s", c->skip[k]);
            continue;
        }
        const task *ta = &c->tasks[1 + c->ng + 4 * k], *tb = ta + 1;
        if (!task_ok(ta) || !task_ok(tb)) {
            const task *bad = !task_ok(ta) ? ta : tb;
            snprintf(q->note, sizeof q->note, "%s: %.120s", bad == ta ? "invalid or stuck above" : "invalid or stuck below",
                     !bad->p ? "the value is refused" : bad->pt.rec.message);
            continue;
        }
        double h = c->h[k], dfdp = (ta->pt.rec.objective - tb->pt.rec.objective) / (2 * h);
        for (int a = 0; a < t->n_active; a++) {
            const sw_opt_active *ac = &t->active[a];
            if (!ac->constraint) continue; /* the bounds do not depend on p */
            int j = ac->index;
            double dg = (tval(ta, j) - tval(tb, j)) / (2 * h);
            q->dg[a] = dg;
            q->eg[a] = q->value != 0 && ac->value != 0 ? q->value / ac->value * dg : NAN;
            if (isfinite(ac->multiplier)) dfdp -= ac->multiplier * dg;
        }
        q->dfdp = dfdp;
        smooth_note(q, ta, h);
        q->elasticity = q->value != 0 && f != 0 ? q->value / f * dfdp : NAN;
    }
    /* the variables: d f* / d(bound) = the multiplier on a bound; interior: the stationarity residual (~0) */
    for (int i = 0; i < c->s->n_vars; i++) {
        const sw_opt_variable *v = &c->s->vars[i];
        sw_opt_sens_param *q = &t->params[n++];
        memset(q, 0, sizeof *q);
        snprintf(q->name, sizeof q->name, "%s", v->key);
        q->kind = 2;
        q->value = c->r->best.x[i];
        q->step = NAN;
        q->dfdp = q->elasticity = NAN;
        for (int a = 0; a < SW_SENS_MAX_ACTIVE; a++) q->dg[a] = q->eg[a] = NAN;
        if (v->discrete) {
            snprintf(q->note, sizeof q->note, "a discrete variable: no derivative");
            continue;
        }
        int pos = 0;
        while (c->p0->cv[pos] != i) pos++;
        q->step = SW_OPT_FD_STEP * (v->upper - v->lower);
        q->dfdp = res[pos];
        for (int a = 0; a < t->n_active; a++)
            if (!t->active[a].constraint && t->active[a].index == i) {
                q->dfdp = t->active[a].multiplier;
                snprintf(q->note, sizeof q->note, "on its %s bound: the multiplier",
                         t->active[a].side < 0 ? "lower" : "upper");
            }
        if (!q->note[0]) snprintf(q->note, sizeof q->note, "interior: ~0 at an optimum (the stationarity residual)");
        q->elasticity = q->value != 0 && f != 0 ? q->value / f * q->dfdp : NAN;
    }
    t->n_params = n;
}

static void ctx_free(ctx *c)
{
    for (int k = 0; c->tasks && k < c->nt; k++) {
        free(c->tasks[k].p);
        free(c->tasks[k].sp);
    }
    free(c->tasks);
    free(c->h);
    free(c->skip);
    free(c->defs);
    free(c->p0);
}

static int sens_run(sw_opt_sensitivity *t, ctx *c)
{
    const sw_opt_result *r = c->r;
    int st = sw__opt_prob_new(&c->p0, c->s);
    if (st) return st;
    c->nc = c->p0->nc;
    t->maximize = obj_maximize(c->p0);
    t->objective = r->best.objective;
    find_active(t, c->p0, c->s, r);
    if ((st = build_params(c)) || (st = build_tasks(c))) return st;
    t->params = sw__calloc((size_t)(c->np + c->s->n_vars), sizeof *t->params);
    if (!t->params) return SW_ERR_NOMEM;
    if (run_tasks(c->tasks, c->nt, c->p0->nthreads)) return sw__seterr(SW_ERR_NOMEM, "out of memory in the sensitivities");
    for (int k = 0; k < c->nt; k++) t->evaluations += c->tasks[k].p != NULL;
    if (!task_ok(&c->tasks[0])) {
        snprintf(t->message, sizeof t->message, "the best design re-evaluated is not moving: %.150s",
                 c->tasks[0].pt.rec.message);
        return SW_OK;
    }
    t->objective = c->tasks[0].pt.rec.objective;
    double res[SW_OPT_MAX_VARS] = {0};
    multipliers(t, c, res);
    fill_params(t, c, res);
    t->ok = 1;
    return SW_OK;
}

int sw_opt_sensitivities(sw_opt_sensitivity **out, const sw_problem *s, const sw_opt_result *r)
{
    if (!out || !s || !r) return sw__seterr(SW_ERR_INVALID, "sw_opt_sensitivities: NULL argument");
    *out = NULL;
    sw_opt_sensitivity *t = sw__calloc(1, sizeof *t);
    if (!t) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    t->rel_step = REL_STEP;
    t->objective = NAN;
    t->kkt_residual = NAN;
    double t0 = sw__opt_now();
    if (!r->found || !r->feasible || r->best.status != SW_EVAL_OK) {
        snprintf(t->message, sizeof t->message, "no sensitivities: the best design is %s",
                 !r->found ? "missing" : !r->feasible ? "not feasible" : "stuck");
        *out = t;
        return SW_OK;
    }
    ctx c;
    memset(&c, 0, sizeof c);
    c.s = s;
    c.r = r;
    int st = sens_run(t, &c);
    ctx_free(&c);
    t->wall_time = sw__opt_now() - t0;
    if (st) {
        sw_opt_sensitivity_free(t);
        return st == SW_ERR_NOMEM ? sw__seterr(SW_ERR_NOMEM, "out of memory in the sensitivities") : st;
    }
    *out = t;
    return SW_OK;
}

void sw_opt_sensitivity_free(sw_opt_sensitivity *t)
{
    if (!t) return;
    free(t->params);
    free(t);
}

void sw_opt_sensitivity_order(const sw_opt_sensitivity *t, int *idx)
{
    if (!t || !idx) return;
    for (int i = 0; i < t->n_params; i++) idx[i] = i;
    /* insertion sort (stable; qsort's comparator has no context) */
    for (int i = 1; i < t->n_params; i++) {
        int v = idx[i], j = i - 1;
        double ev = t->params[v].elasticity, fv = isnan(ev) ? -1 : fabs(ev);
        while (j >= 0) {
            double ej = t->params[idx[j]].elasticity, fj = isnan(ej) ? -1 : fabs(ej);
            if (fj >= fv) break;
            idx[j + 1] = idx[j];
            j--;
        }
        idx[j + 1] = v;
    }
}

/* ---- summary.json: "active" and "sensitivities" (output.c calls this) -------- */

static void json_active(FILE *f, const sw_opt_active *a)
{
    fputs("{\"kind\": ", f);
    sw_json_string(f, a->constraint ? "constraint" : "bound");
    fputs(", \"name\": ", f);
    sw_json_string(f, a->name);
    fprintf(f, ", \"side\": \"%s\", \"value\": ", a->side < 0 ? "lower" : "upper");
    sw_json_number(f, a->value);
    fputs(", \"bound\": ", f);
    sw_json_number(f, a->bound);
    fputs(", \"multiplier\": ", f);
    sw_json_number(f, a->multiplier);
    fputs(", \"widen_gain\": ", f);
    sw_json_number(f, a->widen_gain);
    fputs(", \"scale\": ", f);
    sw_json_number(f, a->scale);
    fputs(", \"advice\": ", f);
    sw_json_string(f, a->advice);
    fputs("}", f);
}

static void json_param(FILE *f, const sw_opt_sensitivity *t, const sw_opt_sens_param *q)
{
    static const char *const kinds[] = {"design", "terrain", "variable"};
    fputs("{\"name\": ", f);
    sw_json_string(f, q->name);
    fprintf(f, ", \"kind\": \"%s\", \"value\": ", kinds[q->kind < 0 || q->kind > 2 ? 0 : q->kind]);
    sw_json_number(f, q->value);
    fputs(", \"step\": ", f);
    sw_json_number(f, q->step);
    fputs(", \"dfdp\": ", f);
    sw_json_number(f, q->dfdp);
    fputs(", \"elasticity\": ", f);
    sw_json_number(f, q->elasticity);
    fputs(", \"constraints\": [", f);
    int n = 0;
    for (int a = 0; a < t->n_active; a++) {
        if (!t->active[a].constraint) continue;
        fputs(n++ ? ", {\"name\": " : "{\"name\": ", f);
        sw_json_string(f, t->active[a].name);
        fputs(", \"dgdp\": ", f);
        sw_json_number(f, q->dg[a]);
        fputs(", \"elasticity\": ", f);
        sw_json_number(f, q->eg[a]);
        fputs("}", f);
    }
    fputs("], \"note\": ", f);
    sw_json_string(f, q->note);
    fputs("}", f);
}

void sw__opt_sens_json(FILE *f, const sw_opt_result *r, const sw_problem *s)
{
    const sw_opt_sensitivity *t = r->sensitivity;
    fputs(",\n  \"active\": [", f);
    if (t && t->ok) {
        for (int a = 0; a < t->n_active; a++) {
            fputs(a ? ",\n    " : "\n    ", f);
            json_active(f, &t->active[a]);
        }
    } else {
        /* not computed: the variables on a bound, without a slope */
        int n = 0;
        for (int i = 0; r->found && i < s->n_vars; i++) {
            int b = sw_opt_variable_at_bound(&s->vars[i], r->best.x[i]);
            if (!b) continue;
            sw_opt_active a;
            memset(&a, 0, sizeof a);
            snprintf(a.name, sizeof a.name, "%s", s->vars[i].key);
            a.side = b;
            a.value = a.bound = r->best.x[i];
            a.multiplier = a.widen_gain = a.scale = NAN;
            snprintf(a.advice, sizeof a.advice, "%s at its %s bound %.6g: widen the range or accept it", a.name,
                     b < 0 ? "lower" : "upper", a.bound);
            fputs(n++ ? ",\n    " : "\n    ", f);
            json_active(f, &a);
        }
    }
    fputs("],\n  \"sensitivities\": ", f);
    if (!t) {
        fputs(s->no_sensitivities ? "{\"computed\": false, \"message\": \"not asked for (sensitivities: false)\"}"
                                  : "{\"computed\": false, \"message\": \"not computed\"}",
              f);
        return;
    }
    fprintf(f, "{\"computed\": %s, \"message\": ", t->ok ? "true" : "false");
    sw_json_string(f, t->message);
    fputs(", \"objective\": ", f);
    sw_json_number(f, t->objective);
    fputs(", \"relative_step\": ", f);
    sw_json_number(f, t->rel_step);
    fputs(", \"kkt_residual\": ", f);
    sw_json_number(f, t->kkt_residual);
    fprintf(f, ", \"evaluations\": %ld,\n    \"wall_time_s\": ", t->evaluations);
    sw_json_number(f, t->wall_time);
    fputs(",\n    \"parameters\": [", f);
    for (int k = 0; k < t->n_params; k++) {
        fputs(k ? ",\n      " : "\n      ", f);
        json_param(f, t, &t->params[k]);
    }
    fputs("]}", f);
}
