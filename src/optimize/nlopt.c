/* NLopt's runs: whether an algorithm takes the constraints natively, and
 * a local run (objective and constraint callbacks onto the
 * combination's history, bounds, tolerances, budget, seed).  A file of its
 * own with algorithm.c (the names) so that NLopt's API is named in these
 * two places of the optimizer only (with the combo_ctx member that forces
 * a stop). */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <nlopt.h>

#include "base/internal.h"
#include "optimize/internal.h"

/* ---- NLopt ------------------------------------------------------------------------- */

static double nl_f(unsigned n, const double *y, double *grad, void *data)
{
    combo_ctx *c = data;
    (void)n;
    long k = sw__opt_eval1(c, y, SW_STAGE_LOCAL);
    if (k < 0) {
        nlopt_force_stop(c->nl);
        return HUGE_VAL;
    }
    double m = c->hist[k].merit;
    if (grad && sw__opt_fd(c, y, EX_MERIT, grad)) {
        if (c->stop) nlopt_force_stop(c->nl);
        for (unsigned i = 0; i < n; i++) grad[i] = 0;
    }
    return m;
}

static void nl_c(unsigned m, double *res, unsigned n, const double *y, double *grad, void *data)
{
    combo_ctx *c = data;
    long k = sw__opt_eval1(c, y, SW_STAGE_LOCAL);
    if (k < 0) {
        nlopt_force_stop(c->nl);
        for (unsigned j = 0; j < m; j++) res[j] = 0;
        return;
    }
    sw__opt_extract(c, &c->hist[k], EX_NLROWS, res);
    if (grad && sw__opt_fd(c, y, EX_NLROWS, grad)) {
        if (c->stop) nlopt_force_stop(c->nl);
        for (size_t i = 0; i < (size_t)m * n; i++) grad[i] = 0;
    }
}

int sw__opt_nlopt_native(const problem *p)
{
    /* whether NLopt takes the constraints: try once */
    int native = p->nrows == 0;
    if (!native && p->nc > 0) {
        nlopt_opt o = nlopt_create(p->nl_alg, (unsigned)p->nc);
        double tol[2 * SW_OPT_MAX_CONSTRAINTS] = {0};
        if (o) {
            native = nlopt_add_inequality_mconstraint(o, (unsigned)p->nrows, nl_c, NULL, tol) >= 0;
            nlopt_destroy(o);
        }
    }
    return native;
}

void sw__opt_run_nlopt(combo_ctx *c, nlopt_algorithm alg, double *y, double step, int start, unsigned long seed)
{
    problem *p = c->p;
    const sw_problem *s = p->s;
    int nc = p->nc;
    long before = (long)c->nh;
    char reason[SW_OPT_MSG_MAX];
    nlopt_opt o = nlopt_create(alg, (unsigned)nc);
    if (!o) {
        sw__opt_add_run(c, start, 0, "nlopt: cannot create the algorithm");
        return;
    }
    double lb[SW_OPT_MAX_VARS], ub[SW_OPT_MAX_VARS], tol[2 * SW_OPT_MAX_CONSTRAINTS];
    for (int i = 0; i < nc; i++) {
        lb[i] = 0;
        ub[i] = 1;
    }
    nlopt_set_lower_bounds(o, lb);
    nlopt_set_upper_bounds(o, ub);
    nlopt_set_min_objective(o, nl_f, c);
    c->penalty_mode = 0;
    if (p->nrows > 0) {
        for (int j = 0; j < p->nrows; j++) tol[j] = s->constraint_tol > 0 ? s->constraint_tol : 0;
        if (nlopt_add_inequality_mconstraint(o, (unsigned)p->nrows, nl_c, c, tol) < 0) {
            nlopt_remove_inequality_constraints(o);
            c->penalty_mode = 1;
        }
    }
    nlopt_opt lo = nlopt_create(p->nl_local, (unsigned)nc);
    if (lo) {
        nlopt_set_xtol_abs1(lo, s->xtol);
        nlopt_set_ftol_rel(lo, s->ftol_rel);
        nlopt_set_local_optimizer(o, lo);
        nlopt_destroy(lo);
    }
    long room = c->budget - (long)c->nh;
    nlopt_set_maxeval(o, (int)(room > 0x3fffffff ? 0x3fffffff : room < 1 ? 1 : room));
    nlopt_set_xtol_abs1(o, s->xtol);
    nlopt_set_ftol_rel(o, s->ftol_rel);
    if (s->max_time > 0) {
        double left = s->max_time - (sw__opt_now() - p->t0);
        nlopt_set_maxtime(o, left > 1e-3 ? left : 1e-3);
    }
    nlopt_set_initial_step1(o, step);
    c->nl = o;
    nlopt_srand(seed);
    double f = 0;
    nlopt_result r = nlopt_optimize(o, y, &f);
    c->nl = NULL;
    const char *why = sw__opt_stop_text(c->stop);
    const char *m = r < 0 ? nlopt_get_errmsg(o) : NULL;
    snprintf(reason, sizeof reason, "nlopt:%s %s%s%s%s%s%s", nlopt_algorithm_to_string(alg), nlopt_result_to_string(r),
             why ? " (" : "", why ? why : "", why ? ")" : "", m ? ": " : "", m ? m : "");
    nlopt_destroy(o);
    sw__opt_add_run(c, start, (long)c->nh - before, reason);
}
