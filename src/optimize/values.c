/* What the algorithms are handed from the evaluations: the rows of values
 * for NLopt and Ipopt, the finite differences (a batch of points, batch.c),
 * and the public single evaluation and gradient.  Above batch.c, which
 * evaluates through evaluate.c: the calls run one way. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "model/steady.h"
#include "optimize/internal.h"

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

/* The linearization of every terrain's steady state at the centre (history
 * index i0, point y) for the stencil's predictions, when they apply: the
 * problem predictable, the centre evaluated and moving on every terrain.
 * Its states are those kept by batch.c, or solved again (the same numbers:
 * the solve is deterministic; not recorded).  1 with lin filled, else 0. */
static int centre_lin(combo_ctx *c, long i0, const double *y, sw__steady_lin *lin)
{
    const problem *p = c->p;
    const sw_problem *s = p->s;
    sw_eval_status st = c->hist[i0].status;
    if (!sw__opt_predictable(p) || (st != SW_EVAL_OK && st != SW_EVAL_INFEASIBLE)) return 0;
    const opt_states *ks = sw__opt_states_of(c, i0);
    opt_states *own = NULL;
    if (!ks) {
        if (!(own = sw__malloc(sizeof *own))) return 0;
        double x[SW_OPT_MAX_VARS];
        point pt;
        sw__opt_y_to_x(c, y, x);
        sw__opt_eval_point(p, x, &pt, &own->d, own->rs);
        ks = own;
        if (pt.failed) {
            free(own);
            return 0;
        }
    }
    int ok = 1;
    for (int k = 0; k < s->n_terrains && ok; k++)
        ok = sw__steady_linearizable(&ks->rs[k], &s->model) &&
             sw__steady_linearize(&lin[k], &ks->d, &s->terrains[k], &s->model, &ks->rs[k]) == SW_OK;
    if (!ok) sw_errclear();
    free(own);
    return ok;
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
    double *ys = sw__malloc((size_t)np * nc * sizeof *ys);
    long *idx = sw__malloc((size_t)np * sizeof *idx);
    double *f0 = sw__malloc((size_t)(3 * no + 1) * sizeof *f0);
    int *mode = sw__malloc((size_t)(nc + 1) * sizeof *mode);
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
    /* the centre first; then the stencil predicted from its states by the
     * implicit function theorem (model/steady.h) where that applies,
     * else solved (docs/optimize.md, "Gradients") */
    sw__opt_batch(c, 1, ys, SW_STAGE_GRADIENT, idx);
    if (idx[0] < 0 || is_failed(c->hist[idx[0]].status)) goto done;
    sw__steady_lin lin[SW_OPT_MAX_TERRAINS];
    if (np > 1 && sw__opt_cached_all(c, np - 1, ys + nc, idx[0])) /* the same gradient asked again (Ipopt) */
        sw__opt_batch_from(c, np - 1, ys + nc, SW_STAGE_GRADIENT, idx + 1, NULL, idx[0]);
    else if (np > 1 && centre_lin(c, idx[0], y, lin))
        sw__opt_batch_from(c, np - 1, ys + nc, SW_STAGE_GRADIENT, idx + 1, lin, idx[0]);
    else if (np > 1)
        sw__opt_batch(c, np - 1, ys + nc, SW_STAGE_GRADIENT, idx + 1);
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
    return pt.oom ? sw__seterr(SW_ERR_NOMEM, "out of memory evaluating the design") : SW_OK;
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
    double *d = sw__malloc((size_t)no * (p->nc > 0 ? p->nc : 1) * sizeof *d);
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

