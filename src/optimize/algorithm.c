/* NLopt algorithm names ("nlopt:LN_COBYLA"): each checked to be built into
 * this NLopt and to run.  Below the problem's validation (problem.c), which
 * refuses an unknown name when the file is loaded; the runs are nlopt.c. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <nlopt.h>

#include "base/internal.h"
#include "optimize/internal.h"

/* ---- algorithm names ------------------------------------------------------------- */

/* "nlopt:NAME" -> the algorithm; checks that this NLopt has it built and
 * that it runs on a box-bounded problem (a few evaluations of a quadratic). */
static double trial_f(unsigned n, const double *x, double *grad, void *data)
{
    (void)data;
    double f = 0;
    for (unsigned i = 0; i < n; i++) {
        double c = x[i] - 0.3 - 0.2 * i;
        f += c * c;
        if (grad) grad[i] = 2 * c;
    }
    return f;
}

int sw__opt_nlopt_parse(const char *spec, nlopt_algorithm *out, const char *what)
{
    const char *name = spec + 6; /* after "nlopt:" */
    char up[SW_OPT_ALGO_MAX];
    size_t n = strlen(name);
    if (n == 0 || n >= sizeof up) return sw__seterr(SW_ERR_INVALID, "%s '%s': give nlopt:NAME, e.g. nlopt:LN_COBYLA", what, spec);
    for (size_t i = 0; i <= n; i++) up[i] = (char)(name[i] >= 'a' && name[i] <= 'z' ? name[i] - 32 : name[i]);
    const char *u = !strncmp(up, "NLOPT_", 6) ? up + 6 : up;
    int a = (int)nlopt_algorithm_from_string(u);
    if (a < 0 || a >= NLOPT_NUM_ALGORITHMS) {
        const char *names[NLOPT_NUM_ALGORITHMS];
        for (int i = 0; i < NLOPT_NUM_ALGORITHMS; i++) names[i] = nlopt_algorithm_to_string((nlopt_algorithm)i);
        const char *sug = sw__suggest_among(u, names, NLOPT_NUM_ALGORITHMS);
        return sw__seterr(SW_ERR_INVALID, "%s '%s': NLopt has no algorithm '%s'%s%s%s", what, spec, u,
                          sug ? " (did you mean 'nlopt:" : "", sug ? sug : "", sug ? "'?)" : "");
    }
    nlopt_opt o = nlopt_create((nlopt_algorithm)a, 2);
    if (!o) return sw__seterr(SW_ERR_INVALID, "%s '%s': NLopt cannot create it", what, spec);
    double lb[2] = {0, 0}, ub[2] = {1, 1}, x[2] = {0.5, 0.5}, f;
    nlopt_set_lower_bounds(o, lb);
    nlopt_set_upper_bounds(o, ub);
    nlopt_set_min_objective(o, trial_f, NULL);
    nlopt_set_maxeval(o, 30);
    nlopt_opt lo = nlopt_create(NLOPT_LN_BOBYQA, 2);
    if (lo) {
        nlopt_set_maxeval(lo, 10);
        nlopt_set_local_optimizer(o, lo);
        nlopt_destroy(lo);
    }
    nlopt_srand(1);
    nlopt_result r = nlopt_optimize(o, x, &f);
    int st = SW_OK;
    if (r < 0 && r != NLOPT_ROUNDOFF_LIMITED && r != NLOPT_FORCED_STOP) {
        const char *m = nlopt_get_errmsg(o);
        st = sw__seterr(SW_ERR_INVALID, "%s '%s' does not run in this NLopt build (%s%s%s)", what, spec,
                        nlopt_result_to_string(r), m ? ": " : "", m ? m : "");
    }
    nlopt_destroy(o);
    if (!st) *out = (nlopt_algorithm)a;
    return st;
}

