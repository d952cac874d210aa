/* The Ipopt local run: the problem's callbacks (objective, constraints and
 * their finite-difference derivatives, all onto the combination's history;
 * a limited-memory Hessian), the options, and the status texts.  A file of
 * its own so that Ipopt's C interface is named in one place; Ipopt keeps
 * global state (MUMPS), so search.c runs one at a time. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <string.h>

#include <IpStdCInterface.h>

#include "base/dynlib.h"
#include "base/internal.h"
#include "optimize/internal.h"

#ifndef SW_IPOPT_SONAME
#error "SW_IPOPT_SONAME: the build gives the SONAME of the Ipopt it found (cmake/dynlib.cmake)"
#endif

/* ---- Ipopt's C interface, loaded on first use (base/dynlib.h) ----------------------- */

#define IP_FUNCTIONS(X)                                                                                                \
    X(CreateIpoptProblem)                                                                                              \
    X(FreeIpoptProblem)                                                                                                \
    X(AddIpoptStrOption)                                                                                               \
    X(AddIpoptNumOption)                                                                                               \
    X(AddIpoptIntOption)                                                                                               \
    X(SetIntermediateCallback)                                                                                         \
    X(IpoptSolve)

static struct {
#define IP_FIELD(f) __typeof__(f) *f;
    IP_FUNCTIONS(IP_FIELD)
#undef IP_FIELD
} ip_api;

static const sw__dynsym ip_syms[] = {
#define IP_SYM(f) SW__DYNSYM(ip_api, f)
    IP_FUNCTIONS(IP_SYM)
#undef IP_SYM
};

static sw__dynlib ip_lib = SW__DYNLIB_INIT("Ipopt", SW_IPOPT_SONAME, ip_syms);

int sw__opt_ipopt_need(void) { return sw__dynlib_load(&ip_lib, "the ipopt algorithm"); }

/* ---- Ipopt -------------------------------------------------------------------------- */

static Bool ip_f(Index n, Number *y, Bool new_x, Number *obj, UserDataPtr ud)
{
    combo_ctx *c = ud;
    (void)n;
    (void)new_x;
    long k = sw__opt_eval1(c, y, SW_STAGE_LOCAL);
    if (k < 0 || is_failed(c->hist[k].status)) return FALSE;
    *obj = c->hist[k].merit;
    return TRUE;
}

static Bool ip_grad(Index n, Number *y, Bool new_x, Number *g, UserDataPtr ud)
{
    (void)n;
    (void)new_x;
    return sw__opt_fd(ud, y, EX_MERIT, g) == 0;
}

static Bool ip_g(Index n, Number *y, Bool new_x, Index m, Number *g, UserDataPtr ud)
{
    combo_ctx *c = ud;
    (void)n;
    (void)new_x;
    (void)m;
    long k = sw__opt_eval1(c, y, SW_STAGE_LOCAL);
    if (k < 0 || is_failed(c->hist[k].status)) return FALSE;
    sw__opt_extract(c, &c->hist[k], EX_IPROWS, g);
    return TRUE;
}

static Bool ip_jac(Index n, Number *y, Bool new_x, Index m, Index nele, Index *iRow, Index *jCol, Number *v,
                   UserDataPtr ud)
{
    (void)new_x;
    (void)nele;
    if (!v) { /* dense structure, row-major like sw__opt_fd()'s output */
        for (Index j = 0; j < m; j++)
            for (Index i = 0; i < n; i++) {
                iRow[j * n + i] = j;
                jCol[j * n + i] = i;
            }
        return TRUE;
    }
    return sw__opt_fd(ud, y, EX_IPROWS, v) == 0;
}

/* Never called with a limited-memory Hessian, but Ipopt needs a non-NULL
 * callback (DEPS.md: NULL -> status -11, silently). */
static Bool ip_h(Index n, Number *x, Bool new_x, Number obj_factor, Index m, Number *lambda, Bool new_lambda,
                 Index nele_hess, Index *iRow, Index *jCol, Number *values, UserDataPtr ud)
{
    (void)n, (void)x, (void)new_x, (void)obj_factor, (void)m, (void)lambda, (void)new_lambda;
    (void)nele_hess, (void)iRow, (void)jCol, (void)values, (void)ud;
    return FALSE;
}

static Bool ip_iter(Index alg_mod, Index iter, Number obj, Number inf_pr, Number inf_du, Number mu, Number d_norm,
                    Number reg, Number alpha_du, Number alpha_pr, Index ls, UserDataPtr ud)
{
    combo_ctx *c = ud;
    (void)alg_mod, (void)obj, (void)inf_pr, (void)inf_du, (void)mu, (void)d_norm, (void)reg, (void)alpha_du;
    (void)alpha_pr, (void)ls;
    c->ip_iters = iter;
    return sw__opt_check_stop(c) ? FALSE : TRUE;
}

static const char *ip_status_text(int st)
{
    switch (st) {
    case Solve_Succeeded: return "Solve_Succeeded";
    case Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Diverging_Iterates: return "Diverging_Iterates";
    case User_Requested_Stop: return "User_Requested_Stop";
    case Feasible_Point_Found: return "Feasible_Point_Found";
    case Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Restoration_Failed: return "Restoration_Failed";
    case Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Invalid_Option: return "Invalid_Option";
    case Invalid_Number_Detected: return "Invalid_Number_Detected";
    default: return "internal error";
    }
}

/* Options are checked one by one (DEPS.md: a bad name is ignored with a
 * line on stdout; none of ours may be bad, and a test runs them all). */
static int ip_options(IpoptProblem ip, long max_iter, char *err, size_t cap)
{
    struct {
        const char *k;
        int type; /* 0 str, 1 num, 2 int */
        const char *s;
        double v;
    } opts[] = {
        {"option_file_name", 0, "", 0},          /* never read ./ipopt.opt */
        {"sb", 0, "yes", 0},                     /* no banner */
        {"print_level", 2, NULL, 0},             /* nothing on stdout */
        {"hessian_approximation", 0, "limited-memory", 0},
        {"mu_strategy", 0, "adaptive", 0},
        {"tol", 1, NULL, 1e-6},                  /* gradients are central differences (~1e-8) */
        {"acceptable_tol", 1, NULL, 1e-4},
        {"acceptable_iter", 2, NULL, 5},
        {"max_iter", 2, NULL, (double)max_iter},
    };
    for (size_t i = 0; i < sizeof opts / sizeof opts[0]; i++) {
        Bool ok;
        if (opts[i].type == 0) ok = ip_api.AddIpoptStrOption(ip, (char *)opts[i].k, (char *)opts[i].s);
        else if (opts[i].type == 1) ok = ip_api.AddIpoptNumOption(ip, (char *)opts[i].k, opts[i].v);
        else ok = ip_api.AddIpoptIntOption(ip, (char *)opts[i].k, (Int)opts[i].v);
        if (!ok) {
            snprintf(err, cap, "ipopt rejected its option '%s'", opts[i].k);
            return -1;
        }
    }
    return 0;
}

void sw__opt_run_ipopt(combo_ctx *c, double *y, int start)
{
    problem *p = c->p;
    int nc = p->nc, m = p->ncons;
    long before = (long)c->nh;
    char reason[SW_OPT_MSG_MAX];
    double xl[SW_OPT_MAX_VARS], xu[SW_OPT_MAX_VARS], gl[SW_OPT_MAX_CONSTRAINTS], gu[SW_OPT_MAX_CONSTRAINTS];
    double g[SW_OPT_MAX_CONSTRAINTS], obj = 0;
    for (int i = 0; i < nc; i++) {
        xl[i] = 0;
        xu[i] = 1;
    }
    for (int j = 0; j < m; j++) {
        double sc = p->crt[j].scale;
        gl[j] = isfinite(p->cons[j].lower) ? p->cons[j].lower / sc + TIGHTEN : -2e19;
        gu[j] = isfinite(p->cons[j].upper) ? p->cons[j].upper / sc - TIGHTEN : 2e19;
    }
    c->penalty_mode = 0;
    if (sw__opt_ipopt_need()) { /* loaded by sw__opt_prob_new(): not reached */
        sw__opt_add_run(c, start, 0, "ipopt: the library is not loaded");
        return;
    }
    IpoptProblem ip = ip_api.CreateIpoptProblem(nc, xl, xu, m, gl, gu, m * nc, 0, 0, ip_f, ip_g, ip_grad, ip_jac, ip_h);
    if (!ip) {
        sw__opt_add_run(c, start, 0, "ipopt: cannot create the problem");
        return;
    }
    long per_iter = 2 * nc + 3;
    long room = c->budget - (long)c->nh;
    long max_iter = room / per_iter + 5;
    if (max_iter > 3000) max_iter = 3000;
    if (ip_options(ip, max_iter, reason, sizeof reason) || !ip_api.SetIntermediateCallback(ip, ip_iter)) {
        if (!reason[0]) snprintf(reason, sizeof reason, "ipopt: cannot set the callback");
        ip_api.FreeIpoptProblem(ip);
        sw__opt_add_run(c, start, 0, reason);
        return;
    }
    c->ip_iters = 0;
    int st = ip_api.IpoptSolve(ip, y, m > 0 ? g : NULL, &obj, NULL, NULL, NULL, c);
    ip_api.FreeIpoptProblem(ip);
    const char *why = sw__opt_stop_text(c->stop);
    snprintf(reason, sizeof reason, "ipopt %s after %d iterations%s%s%s", ip_status_text(st), c->ip_iters,
             why ? " (" : "", why ? why : "", why ? ")" : "");
    sw__opt_add_run(c, start, (long)c->nh - before, reason);
}
