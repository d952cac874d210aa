/* One evaluation of a problem's design: the design at a point on every
 * terrain, the worst terrain of each constrained result, the objective
 * (optimize/objective.h) and what the optimizer sees where the robot is
 * stuck, the constraint violation, the merit.  A file of its own because
 * it is the one place a point becomes numbers: the batches (batch.c), the
 * search (search.c) and the algorithms (nlopt.c, ipopt.c) only order
 * evaluations; what the algorithms are handed from them is values.c. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "model/steady.h"
#include "sidewind/parts.h"
#include "sidewind/quantities.h"
#include "optimize/internal.h"
#include "optimize/objective.h"

/* ---- one evaluation ---------------------------------------------------------------- */

/* Scaled violation of constraint j at value v (< 0: slack); NaN v: 0. */
static double violation_of(const problem *p, int j, double v)
{
    if (isnan(v)) return -INFINITY;
    const sw_opt_constraint *c = &p->cons[j];
    double sc = p->crt[j].scale, vi = -INFINITY;
    if (isfinite(c->lower)) vi = (c->lower - v) / sc;
    if (isfinite(c->upper)) {
        double u = (v - c->upper) / sc;
        if (u > vi) vi = u;
    }
    if (isnan(vi)) vi = ROW_CAP; /* inf - inf */
    return vi;
}

/* The record of a point before evaluation: x, everything else unknown. */
static void eval_clear(const problem *p, const double *x, point *pt)
{
    sw_opt_record *rec = &pt->rec;
    memset(pt, 0, sizeof *pt);
    pt->guided = NAN;
    rec->objective = NAN;
    rec->merit = NAN;
    for (int i = 0; i < p->s->n_vars; i++) rec->x[i] = x[i];
    for (int k = 0; k < SW_OPT_MAX_TERRAINS; k++) rec->speed[k] = rec->stick_margin[k] = NAN;
    for (int j = 0; j < SW_OPT_MAX_CONSTRAINTS; j++) rec->constraint[j] = NAN;
}

/* The steady state on every terrain (in parallel), solved, or predicted
 * from lin[k]; the record gets each terrain's speed, stuck flag and margin,
 * or why a terrain failed. */
static void eval_solve(const problem *p, const sw_design *d, point *pt, sw_steady_result *rs, const sw__steady_lin *lin)
{
    const sw_problem *s = p->s;
    sw_opt_record *rec = &pt->rec;
    int nt = s->n_terrains;
    int sts[SW_OPT_MAX_TERRAINS];
    char msgs[SW_OPT_MAX_TERRAINS][SW_OPT_MSG_MAX];
#pragma omp parallel for num_threads(p->nthreads) schedule(static, 1) if (nt > 1 && !omp_in_parallel())
    for (int k = 0; k < nt; k++) {
        if (lin) sts[k] = sw__steady_predict(&rs[k], &lin[k], d, &s->terrains[k], &s->model);
        else sts[k] = sw_steady_solve(&rs[k], d, &s->terrains[k], &s->model);
        msgs[k][0] = '\0';
        if (sts[k]) snprintf(msgs[k], sizeof msgs[k], "%.190s", rs[k].message[0] ? rs[k].message : sw_errmsg());
    }
    for (int k = 0; k < nt; k++) {
        if (sts[k] == SW_ERR_NOMEM) pt->oom = 1; /* on a worker thread: its count is not the caller's */
        if (sts[k]) {
            if (!pt->failed)
                snprintf(rec->message, sizeof rec->message, "no steady state on %.40s: %.130s", s->terrains[k].name,
                         msgs[k]);
            rec->status = SW_EVAL_NO_STEADY;
            pt->failed = 1;
            continue;
        }
        rec->speed[k] = sw_quantity_value(SW_Q_SPEED, d, NULL, &rs[k]);
        rec->stuck[k] = rs[k].stuck;
        rec->stick_margin[k] = sw_quantity_value(SW_Q_STICK_MARGIN, d, NULL, &rs[k]);
    }
}

/* What sw__objective_combine asks of a point: term i's value on terrain k
 * (k = -1: a design or derived quantity), or its guided value. */
typedef struct obj_ctx {
    const problem *p;
    const sw_objective *o;
    const sw_design *d;
    const sw_derived *dv;
    const sw_steady_result *rs; /* NULL: before any solve */
    const sw_opt_record *rec;
    int guided;
} obj_ctx;

static double obj_get(void *ctx, int i, int k)
{
    const obj_ctx *c = ctx;
    const sw_obj_term *t = &c->o->terms[i];
    if (c->guided && k >= 0 && c->p->guided_term[i] && c->rs[k].stuck)
        return -c->rec->stick_margin[k] * c->p->gscale[i]; /* stuck: continuous with the speed at the boundary */
    if (k >= 0 && !c->rs) return NAN;
    double v;
    if (!sw__opt_qty_value(sw__objective_qty_find(t->quantity), t->quantity, c->d, c->dv, k >= 0 ? &c->rs[k] : NULL, &v))
        return NAN;
    return v;
}

/* Each constrained result quantity on its worst terrain; an expression
 * (mean, worst, one terrain, sums) by the objectives' formula. */
static void eval_results(const problem *p, const sw_design *d, const sw_derived *dv, const sw_steady_result *rs,
                         sw_opt_record *rec)
{
    for (int j = 0; j < p->ncons; j++) {
        if (p->crt[j].kind != SW_QTY_RESULT) continue;
        if (p->crt[j].expr) {
            obj_ctx c = {p, &p->crt[j].ex, d, dv, rs, rec, 0};
            rec->constraint[j] = sw__objective_combine(&p->crt[j].ex, p->s->n_terrains, p->w, obj_get, &c);
            continue;
        }
        double worst = NAN, wv = -INFINITY;
        for (int k = 0; k < p->s->n_terrains; k++) {
            double v;
            if (!sw__opt_qty_value(p->crt[j].q, p->cons[j].quantity, d, dv, &rs[k], &v)) continue;
            double vi = violation_of(p, j, v);
            if (isnan(worst) || vi > wv) {
                worst = v;
                wv = vi;
            }
        }
        rec->constraint[j] = worst;
    }
}

/* The objective, what the optimizer sees (guided) and the stuck status. */
static void eval_objective(const problem *p, const sw_design *d, const sw_derived *dv, const sw_steady_result *rs,
                           point *pt)
{
    const sw_problem *s = p->s;
    sw_opt_record *rec = &pt->rec;
    int nt = s->n_terrains, any_stuck = 0;
    for (int k = 0; k < nt; k++) any_stuck |= rs[k].stuck;
    obj_ctx c = {p, &s->objective, d, dv, rs, rec, 0};
    rec->objective = sw__objective_combine(&s->objective, nt, p->w, obj_get, &c);
    c.guided = 1;
    pt->guided = sw__objective_combine(&s->objective, nt, p->w, obj_get, &c);
    if (!isfinite(pt->guided)) pt->guided = NAN; /* a stuck cost of transport: infinite */
    rec->status = any_stuck ? SW_EVAL_STUCK : SW_EVAL_OK;
    if (any_stuck) {
        for (int k = 0; k < nt; k++)
            if (rs[k].stuck) {
                snprintf(rec->message, sizeof rec->message, "stuck on %s (margin %.3g m g)", s->terrains[k].name,
                         rec->stick_margin[k]);
                break;
            }
    }
}

/* The violation, and the status infeasible with the first violated constraint. */
static void eval_violation(const problem *p, point *pt)
{
    sw_opt_record *rec = &pt->rec;
    double viol = 0;
    int first = -1;
    for (int j = 0; j < p->ncons; j++) {
        double vi = violation_of(p, j, rec->constraint[j]);
        if (vi > 0) {
            viol += vi > ROW_CAP ? ROW_CAP : vi;
            if (vi > p->s->constraint_tol && first < 0) first = j;
        }
    }
    rec->violation = viol;
    if (!pt->failed && first >= 0) {
        rec->status = SW_EVAL_INFEASIBLE;
        const sw_opt_constraint *c = &p->cons[first];
        double v = rec->constraint[first];
        int low = isfinite(c->lower) && v < c->lower;
        snprintf(rec->message, sizeof rec->message, "%s = %.6g %s %.6g%s", c->quantity, v,
                 low ? "is below its minimum" : "is above its maximum", low ? c->lower : c->upper,
                 c->implicit ? " (implicit constraint)" : "");
    }
}

int sw_problem_design(sw_design *out, const sw_problem *s, const double *x)
{
    if (!out || !s || !x) return sw__seterr(SW_ERR_INVALID, "sw_problem_design: NULL argument");
    *out = s->base;
    for (int i = 0; i < s->n_vars; i++) {
        if (isnan(x[i])) return sw__seterr(SW_ERR_INVALID, "%s has no value", s->vars[i].key);
        int st = sw_design_set(out, s->vars[i].key, x[i]);
        if (st) return st;
    }
    /* mass_g: auto follows the geometry: the parts this design would print
     * (sw_parts_mass's volume model, ~15 us; docs/parts.md).  An invalid
     * design has no parts: its validation, not its weight, is the reason
     * the caller reports */
    if (out->mass_auto && sw_design_validate(out) != SW_OK) {
        sw_errclear();
        return SW_OK;
    }
    return sw_parts_resolve_mass(out, NULL);
}

/* Whether quantity row q is one of the solver's own (no derivative a
 * prediction gives: the stick margin needs the stick test). */
static int solver_qty(int q)
{
    return q == SW_Q_STICK_MARGIN || q == SW_Q_ITERATIONS || q == SW_Q_EVALUATIONS || q == SW_Q_RESIDUAL ||
           q == SW_Q_CONVERGED || q == SW_Q_STUCK;
}

static int terms_predictable(const sw_objective *o)
{
    for (int i = 0; i < o->n_terms; i++)
        if (solver_qty(sw__objective_qty_find(o->terms[i].quantity))) return 0;
    return 1;
}

int sw__opt_predictable(const problem *p)
{
    if (p->s->model.yaw_free || !terms_predictable(&p->s->objective)) return 0;
    for (int j = 0; j < p->ncons; j++) {
        if (p->crt[j].expr ? !terms_predictable(&p->crt[j].ex) : solver_qty(p->crt[j].q)) return 0;
    }
    return 1;
}

static void eval_point(const problem *p, const double *x, point *pt, sw_design *dout, sw_steady_result *rs_out,
                       const sw__steady_lin *lin);
static void eval_body(const problem *p, const double *x, point *pt, sw_design *dout, sw_steady_result *rs_out,
                      const sw__steady_lin *lin);

void sw__opt_eval_point(const problem *p, const double *x, point *pt, sw_design *dout, sw_steady_result *rs_out)
{
    eval_point(p, x, pt, dout, rs_out, NULL);
}

void sw__opt_eval_point_from(const problem *p, const double *x, point *pt, const sw__steady_lin *lin)
{
    eval_point(p, x, pt, NULL, NULL, lin);
}

static void eval_point(const problem *p, const double *x, point *pt, sw_design *dout, sw_steady_result *rs_out,
                       const sw__steady_lin *lin)
{
    sw_opt_record *rec = &pt->rec;
    unsigned long nomem = sw__nomem_count();
    eval_clear(p, x, pt);
    eval_body(p, x, pt, dout, rs_out, lin);
    if (sw__nomem_count() != nomem || pt->oom) {
        pt->oom = pt->failed = 1;
        rec->status = SW_EVAL_INVALID;
        snprintf(rec->message, sizeof rec->message, "out of memory");
    }
}

static void eval_body(const problem *p, const double *x, point *pt, sw_design *dout, sw_steady_result *rs_out,
                      const sw__steady_lin *lin)
{
    const sw_problem *s = p->s;
    sw_opt_record *rec = &pt->rec;
    sw_design d;
    if (sw_problem_design(&d, s, x) != SW_OK) {
        rec->status = SW_EVAL_INVALID;
        snprintf(rec->message, sizeof rec->message, "%s", sw_errmsg());
        pt->failed = 1;
        if (dout) *dout = d;
        return;
    }
    if (dout) *dout = d;
    sw_derived dv;
    sw_design_derive(&dv, &d);
    /* design and derived quantities: known before any solve */
    for (int j = 0; j < p->ncons; j++) {
        if (p->crt[j].kind == SW_QTY_RESULT) continue;
        if (p->crt[j].expr) {
            obj_ctx c = {p, &p->crt[j].ex, &d, &dv, NULL, rec, 0};
            rec->constraint[j] = sw__objective_combine(&p->crt[j].ex, s->n_terrains, p->w, obj_get, &c);
        } else {
            sw__opt_qty_value(p->crt[j].q, p->cons[j].quantity, &d, &dv, NULL, &rec->constraint[j]);
        }
    }
    if (sw_design_validate(&d) != SW_OK) {
        rec->status = SW_EVAL_INVALID;
        snprintf(rec->message, sizeof rec->message, "%s", sw_errmsg());
        pt->failed = 1;
    } else {
        sw_steady_result rsl[SW_OPT_MAX_TERRAINS];
        sw_steady_result *rs = rs_out ? rs_out : rsl;
        eval_solve(p, &d, pt, rs, lin);
        if (!pt->failed) {
            eval_results(p, &d, &dv, rs, rec);
            eval_objective(p, &d, &dv, rs, pt);
        }
    }
    eval_violation(p, pt);
}

double sw__opt_merit(const problem *p, const point *pt, int penalty)
{
    const sw_problem *s = p->s;
    double pen = penalty ? s->penalty * pt->rec.violation : 0.0;
    double fail = p->speed_like ? FAIL_MERIT_SPEED : FAIL_MERIT_COT;
    if (pt->failed) return fail + pen;
    if (isnan(pt->guided)) {
        /* stuck with an objective that is infinite there (cost of transport):
         * above every moving design, the margin pointing out */
        if (pt->rec.status != SW_EVAL_STUCK) return fail + pen; /* the quantity does not apply */
        double m = STUCK_MERIT_COT;
        for (int k = 0; k < s->n_terrains; k++)
            if (pt->rec.stuck[k]) m += pt->rec.stick_margin[k];
        return m + pen;
    }
    return p->sense * pt->guided / p->fscale + pen;
}
