/* One evaluation of a study's design and what the algorithms are handed
 * from it: the design at a point on every terrain, the worst terrain of
 * each constrained result, the objective (optimize/objective.h) and what
 * the optimizer sees where the robot is stuck, the constraint violation,
 * the merit; the rows of values for NLopt and Ipopt; the finite
 * differences; and the public single evaluation and gradient.  A file of
 * its own because it is the one place a point becomes numbers: the
 * search (search.c) and the algorithms (nlopt.c, ipopt.c) only order
 * evaluations. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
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

/* The steady state on every terrain (in parallel); the record gets each
 * terrain's speed, stuck flag and margin, or why a terrain failed. */
static void eval_solve(const problem *p, const sw_design *d, point *pt, sw_steady_result *rs)
{
    const sw_problem *s = p->s;
    sw_opt_record *rec = &pt->rec;
    int nt = s->n_terrains;
    int sts[SW_OPT_MAX_TERRAINS];
    char msgs[SW_OPT_MAX_TERRAINS][SW_OPT_MSG_MAX];
#pragma omp parallel for num_threads(p->nthreads) schedule(static, 1) if (nt > 1 && !omp_in_parallel())
    for (int k = 0; k < nt; k++) {
        sts[k] = sw_steady_solve(&rs[k], d, &s->terrains[k], &s->model);
        msgs[k][0] = '\0';
        if (sts[k]) snprintf(msgs[k], sizeof msgs[k], "%.190s", rs[k].message[0] ? rs[k].message : sw_errmsg());
    }
    for (int k = 0; k < nt; k++) {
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

/* Each constrained result quantity on its worst terrain. */
static void eval_results(const problem *p, const sw_design *d, const sw_derived *dv, const sw_steady_result *rs,
                         sw_opt_record *rec)
{
    for (int j = 0; j < p->ncons; j++) {
        if (p->crt[j].kind != SW_QTY_RESULT) continue;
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
static void eval_objective(const problem *p, const sw_steady_result *rs, point *pt)
{
    const sw_problem *s = p->s;
    sw_opt_record *rec = &pt->rec;
    int nt = s->n_terrains, any_stuck = 0, stuck[SW_OPT_MAX_TERRAINS];
    double val[SW_OPT_MAX_TERRAINS], guide[SW_OPT_MAX_TERRAINS];
    for (int k = 0; k < nt; k++) {
        stuck[k] = rs[k].stuck;
        any_stuck |= rs[k].stuck;
        val[k] = s->objective == SW_OBJ_COST_OF_TRANSPORT        ? rs[k].cost_of_transport
                 : s->objective == SW_OBJ_BODY_LENGTHS_PER_CYCLE ? rs[k].body_lengths_per_cycle
                                                                 : rec->speed[k];
        /* stuck: -(stick margin), continuous with the speed at the boundary */
        guide[k] = rs[k].stuck && s->stuck_guidance ? -rec->stick_margin[k] * p->fscale : val[k];
    }
    rec->objective = sw__objective_combine(s->objective, nt, p->w, val, stuck);
    if (s->objective == SW_OBJ_COST_OF_TRANSPORT) pt->guided = any_stuck ? NAN : rec->objective;
    else pt->guided = sw__objective_combine(s->objective, nt, p->w, guide, stuck);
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

void sw__opt_eval_point(const problem *p, const double *x, point *pt, sw_design *dout, sw_steady_result *rs_out)
{
    const sw_problem *s = p->s;
    sw_opt_record *rec = &pt->rec;
    eval_clear(p, x, pt);
    sw_design d = s->base;
    for (int i = 0; i < s->n_vars; i++)
        if (sw_design_set(&d, s->vars[i].key, x[i]) != SW_OK) {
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
    for (int j = 0; j < p->ncons; j++)
        if (p->crt[j].kind != SW_QTY_RESULT)
            sw__opt_qty_value(p->crt[j].q, p->cons[j].quantity, &d, &dv, NULL, &rec->constraint[j]);
    if (sw_design_validate(&d) != SW_OK) {
        rec->status = SW_EVAL_INVALID;
        snprintf(rec->message, sizeof rec->message, "%s", sw_errmsg());
        pt->failed = 1;
    } else {
        sw_steady_result rsl[SW_OPT_MAX_TERRAINS];
        sw_steady_result *rs = rs_out ? rs_out : rsl;
        eval_solve(p, &d, pt, rs);
        if (!pt->failed) {
            eval_results(p, &d, &dv, rs, rec);
            eval_objective(p, rs, pt);
        }
    }
    eval_violation(p, pt);
}

double sw__opt_merit(const problem *p, const point *pt, int penalty)
{
    const sw_problem *s = p->s;
    double pen = penalty ? s->penalty * pt->rec.violation : 0.0;
    int cot = s->objective == SW_OBJ_COST_OF_TRANSPORT;
    if (pt->failed) return (cot ? FAIL_MERIT_COT : FAIL_MERIT_SPEED) + pen;
    if (cot && isnan(pt->guided)) {
        double m = STUCK_MERIT_COT;
        for (int k = 0; k < s->n_terrains; k++)
            if (pt->rec.stuck[k]) m += pt->rec.stick_margin[k];
        return m + pen;
    }
    return p->sense * pt->guided / p->fscale + pen;
}

/* ---- values handed to the algorithms ------------------------------------------------ */

static int n_extract(const problem *p, int what)
{
    switch (what) {
    case EX_MERIT: return 1;
    case EX_NLROWS: return p->nrows;
    case EX_IPROWS: return p->ncons;
    default: return 1 + p->ncons;
    }
}

static double cap(double v) { return v > ROW_CAP ? ROW_CAP : v < -ROW_CAP ? -ROW_CAP : v; }

void sw__opt_extract(const combo_ctx *c, const sw_opt_record *r, int what, double *out)
{
    const problem *p = c->p;
    int failed = is_failed(r->status);
    switch (what) {
    case EX_MERIT: out[0] = r->merit; return;
    case EX_NLROWS: {
        /* c(y) <= 0, in units of the constraint's scale; unknown (failed) results
         * count as violated, quantities that do not apply as satisfied */
        int m = 0;
        for (int j = 0; j < p->ncons; j++) {
            const sw_opt_constraint *k = &p->cons[j];
            double v = r->constraint[j], sc = p->crt[j].scale;
            int unknown = isnan(v) && failed && p->crt[j].kind == SW_QTY_RESULT;
            if (isfinite(k->lower)) out[m++] = unknown ? 1.0 : isnan(v) ? -1.0 : cap((k->lower - v) / sc + TIGHTEN);
            if (isfinite(k->upper)) out[m++] = unknown ? 1.0 : isnan(v) ? -1.0 : cap((v - k->upper) / sc + TIGHTEN);
        }
        return;
    }
    case EX_IPROWS:
        for (int j = 0; j < p->ncons; j++) {
            const sw_opt_constraint *k = &p->cons[j];
            double v = r->constraint[j], sc = p->crt[j].scale;
            if (isnan(v)) out[j] = isfinite(k->lower) ? k->lower / sc + 1.0 : k->upper / sc - 1.0;
            else out[j] = cap(v / sc);
        }
        return;
    default: /* the guided objective (objective units) and the raw constraint values */
        out[0] = p->sense * r->merit * p->fscale;
        for (int j = 0; j < p->ncons; j++) out[1 + j] = r->constraint[j];
        return;
    }
}

/* Finite differences in y of the values `what` at y: central with step
 * SW_OPT_FD_STEP (truncation ~h^2 f''' against solver noise ~1e-12 / h,
 * both ~1e-8 here: docs/optimize.md), second-order one-sided within a step
 * of a bound, first-order with the centre where a stencil point fails.
 * d[j * nc + i] = d value_j / d y_i.  Returns 0, or -1 (the centre failed,
 * both sides failed, or the run had to stop). */
int sw__opt_fd(combo_ctx *c, const double *y, int what, double *d)
{
    const problem *p = c->p;
    int nc = p->nc, no = n_extract(p, what);
    const double h = SW_OPT_FD_STEP;
    int np = 1 + 2 * nc;
    double *ys = malloc((size_t)np * nc * sizeof *ys);
    long *idx = malloc((size_t)np * sizeof *idx);
    double *f0 = malloc((size_t)(3 * no + 1) * sizeof *f0);
    int *mode = malloc((size_t)(nc + 1) * sizeof *mode);
    int rc = -1;
    if (!ys || !idx || !f0 || !mode) goto done;
    double *fa = f0 + no, *fb = fa + no;
    for (int k = 0; k < np; k++) memcpy(ys + (size_t)k * nc, y, (size_t)nc * sizeof *y);
    for (int i = 0; i < nc; i++) {
        double yi = y[i];
        double *a = ys + (size_t)(1 + 2 * i) * nc, *b = ys + (size_t)(2 + 2 * i) * nc;
        if (yi - h >= 0 && yi + h <= 1) {
            mode[i] = 0;
            a[i] = yi + h;
            b[i] = yi - h;
        } else if (yi - h < 0) {
            mode[i] = 1;
            a[i] = yi + h;
            b[i] = yi + 2 * h;
        } else {
            mode[i] = 2;
            a[i] = yi - h;
            b[i] = yi - 2 * h;
        }
    }
    sw__opt_batch(c, np, ys, SW_STAGE_GRADIENT, idx);
    if (idx[0] < 0 || is_failed(c->hist[idx[0]].status)) goto done;
    sw__opt_extract(c, &c->hist[idx[0]], what, f0);
    for (int i = 0; i < nc; i++) {
        long ia = idx[1 + 2 * i], ib = idx[2 + 2 * i];
        int oka = ia >= 0 && !is_failed(c->hist[ia].status), okb = ib >= 0 && !is_failed(c->hist[ib].status);
        if (oka) sw__opt_extract(c, &c->hist[ia], what, fa);
        if (okb) sw__opt_extract(c, &c->hist[ib], what, fb);
        for (int j = 0; j < no; j++) {
            double g;
            if (mode[i] == 0) {
                if (oka && okb) g = (fa[j] - fb[j]) / (2 * h);
                else if (oka) g = (fa[j] - f0[j]) / h;
                else if (okb) g = (f0[j] - fb[j]) / h;
                else goto done;
            } else {
                double sgn = mode[i] == 1 ? 1.0 : -1.0;
                if (oka && okb) g = sgn * (-3 * f0[j] + 4 * fa[j] - fb[j]) / (2 * h);
                else if (oka) g = sgn * (fa[j] - f0[j]) / h;
                else goto done;
            }
            d[(size_t)j * nc + i] = g;
        }
    }
    rc = 0;
done:
    free(ys);
    free(idx);
    free(f0);
    free(mode);
    return rc;
}


/* ---- single evaluations and derivatives ------------------------------------------------ */

int sw_problem_evaluate(sw_opt_record *out, const sw_problem *s, const double *x)
{
    if (!out || !s || !x) return sw__seterr(SW_ERR_INVALID, "sw_problem_evaluate: NULL argument");
    problem *p = NULL;
    int st = sw__opt_prob_new(&p, s);
    if (st) return st;
    point pt;
    sw__opt_eval_point(p, x, &pt, NULL, NULL);
    pt.rec.merit = sw__opt_merit(p, &pt, 0);
    pt.rec.stage = SW_STAGE_CHECK;
    *out = pt.rec;
    free(p);
    return SW_OK;
}

int sw_problem_gradient(double *grad, double *jac, int *n_constraints_out, const sw_problem *s, const double *x)
{
    if (!grad || !s || !x) return sw__seterr(SW_ERR_INVALID, "sw_problem_gradient: NULL argument");
    problem *p = NULL;
    int st = sw__opt_prob_new(&p, s);
    if (st) return st;
    if (n_constraints_out) *n_constraints_out = p->ncons;
    combo_ctx c;
    memset(&c, 0, sizeof c);
    c.p = p;
    c.best = -1;
    c.budget = 1000000;
    memcpy(c.xfix, x, (size_t)s->n_vars * sizeof *x);
    double y[SW_OPT_MAX_VARS];
    for (int i = 0; i < p->nc; i++) y[i] = (x[p->cv[i]] - p->lo[i]) / (p->hi[i] - p->lo[i]);
    int no = 1 + p->ncons;
    double *d = malloc((size_t)no * (p->nc > 0 ? p->nc : 1) * sizeof *d);
    st = d ? SW_OK : sw__seterr(SW_ERR_NOMEM, "out of memory");
    if (!st && p->nc > 0 && sw__opt_fd(&c, y, EX_VALUES, d)) {
        const char *m = c.nh > 0 ? c.hist[0].message : "";
        st = sw__seterr(SW_ERR_NO_STEADY, "a finite-difference point failed%s%s", m[0] ? ": " : "", m);
    }
    if (!st) {
        for (int i = 0; i < p->nc; i++) {
            double range = p->hi[i] - p->lo[i];
            grad[i] = d[i] / range;
            if (jac)
                for (int j = 0; j < p->ncons; j++) jac[(size_t)j * p->nc + i] = d[(size_t)(1 + j) * p->nc + i] / range;
        }
    }
    free(d);
    sw__opt_combo_free(&c);
    free(p);
    return st;
}

