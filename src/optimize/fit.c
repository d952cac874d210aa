/* Terrains fitted to measured speeds (issue 14, docs/experiments.md):
 * weighted least squares over chosen terrain keys, the residuals of
 * sw_experiments_evaluate (model/experiments.c) in units of each row's
 * standard error.  The local method is Levenberg-Marquardt on a
 * finite-difference Jacobian (the Gauss-Newton family that calibration
 * tools such as Dakota's NL2SOL use: it sees the sum of squares, converges
 * in a few iterations on a zero-residual problem and leaves the Jacobian
 * that the standard errors need), or NLopt's BOBYQA on chi^2 as a second
 * algorithm; a global start, when asked, is NLopt's DIRECT-L over the
 * bounds.  Every key is searched in its bounds mapped to [0, 1]. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <nlopt.h>

#include "base/internal.h"
#include "sidewind/experiments.h"
#include "sidewind/io.h"

#define NCM3 1e6

/* ---- the keys ---------------------------------------------------------------- */

enum { K_ZETA, K_COEF, K_C, K_GAMMA0, K_LAMBDA, K_RHO, K_DHK, K_PHI, K_WALL, K_K0, NKEYS };

typedef struct key_def {
    const char *name;
    double flo, fhi;      /* range of the terrain file (file units) */
    int angle;            /* 1: default bounds are [alo, ahi]; 0: [x0 / 10, 10 x0] */
    double alo, ahi;      /* angle bounds, or the upper bound when x0 is 0 */
} key_def;

static const key_def keys[NKEYS] = {
    {"zeta_N_per_cm3", 1e-6, 1e4, 0, 0, 1.0},
    {"coefficients", 1e-6, 1e4, 0, 0, 10.0},
    {"C", 0, 1e3, 0, 0, 10.0},
    {"gamma0_deg", 0.01, 89.99, 1, 1.0, 89.0},
    {"lambda", 0, 100, 0, 0, 10.0},
    {"rho_c_kg_per_m3", 1, 1e5, 0, 0, 3000.0},
    {"dh_k", 0, 1e3, 0, 0, 5.0},
    {"friction_angle_deg", 0.01, 59.99, 1, 5.0, 55.0},
    {"wall_friction_deg", 0, 59.99, 1, 0.0, 45.0},
    {"K0", 0, 3, 0, 0, 1.0},
};

size_t sw_fit_key_count(void) { return NKEYS; }
const char *sw_fit_key(size_t i) { return i < NKEYS ? keys[i].name : NULL; }

/* Value of key k of t in file units; `base` for the coefficient factor. */
static double key_get(int k, const sw_terrain *t, const sw_terrain *base)
{
    switch (k) {
    case K_ZETA: return t->zeta / NCM3;
    case K_COEF: {
        /* the factor on the start terrain's set: the largest coefficient's ratio */
        int j = 0;
        for (int i = 1; i < SW_NCOEF; i++)
            if (fabs(base->coef[i]) > fabs(base->coef[j])) j = i;
        return t->coef[j] / base->coef[j];
    }
    case K_C: return t->C;
    case K_GAMMA0: return t->gamma0 / SW_DEG;
    case K_LAMBDA: return t->lambda;
    case K_RHO: return t->rho_c;
    case K_DHK: return t->dh_k;
    case K_PHI: return t->friction_angle / SW_DEG;
    case K_WALL: return t->wall_friction / SW_DEG;
    case K_K0: return sw_terrain_K0(t);
    }
    return NAN;
}

static void key_set(int k, sw_terrain *t, const sw_terrain *base, double v)
{
    switch (k) {
    case K_ZETA: sw_terrain_set_zeta(t, v * NCM3); break;
    case K_COEF:
        for (int i = 0; i < SW_NCOEF; i++) t->coef[i] = base->coef[i] * v;
        break;
    case K_C: t->C = v; break;
    case K_GAMMA0: t->gamma0 = v * SW_DEG; break;
    case K_LAMBDA: t->lambda = v; break;
    case K_RHO: t->rho_c = v; break;
    case K_DHK: t->dh_k = v; break;
    case K_PHI: t->friction_angle = v * SW_DEG; break;
    case K_WALL: t->wall_friction = v * SW_DEG; break;
    case K_K0: t->K0 = v; break;
    }
}

static int key_index(const char *name, const sw_terrain *t)
{
    for (int k = 0; k < NKEYS; k++)
        if (!strcmp(name, keys[k].name)) {
            if (k == K_ZETA && t->has_coefficients)
                return sw__seterr(SW_ERR_INVALID, "terrain '%s' has its own coefficients: fit 'coefficients' (one "
                                  "factor on all nine), not zeta_N_per_cm3", t->name);
            if (k == K_COEF && !t->has_coefficients)
                return sw__seterr(SW_ERR_INVALID, "terrain '%s' scales the generic coefficients: fit "
                                  "zeta_N_per_cm3, not coefficients", t->name);
            return k;
        }
    const char *names[NKEYS];
    for (int k = 0; k < NKEYS; k++) names[k] = keys[k].name;
    const char *s = sw__suggest_among(name, names, NKEYS);
    size_t kl = strlen(name);
    for (int k = 0; k < NKEYS && kl; k++)
        if (!strncmp(keys[k].name, name, kl) && keys[k].name[kl] == '_') s = keys[k].name;
    return sw__seterr(SW_ERR_INVALID, "'%s' is not a terrain key that can be fitted%s%s%s (keys: zeta_N_per_cm3 "
                      "coefficients C gamma0_deg lambda rho_c_kg_per_m3 dh_k friction_angle_deg wall_friction_deg K0)",
                      name, s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
}

/* ---- chi^2 and the residual vector -------------------------------------------- */

typedef struct fit_ctx {
    const sw_experiments *e;
    const sw_fit_options *o;
    sw_terrain base;
    int n, idx[SW_FIT_MAX_KEYS];
    double lo[SW_FIT_MAX_KEYS], hi[SW_FIT_MAX_KEYS];
    size_t m;                 /* residuals */
    sw_experiment_eval *ev;   /* scratch: e->n rows */
    int evals, stopped;
    double best_chi2;         /* of the global search */
    double best_u[SW_FIT_MAX_KEYS];
} fit_ctx;

static void terrain_at(const fit_ctx *c, const double *u, sw_terrain *t)
{
    *t = c->base;
    for (int j = 0; j < c->n; j++) key_set(c->idx[j], t, &c->base, c->lo[j] + u[j] * (c->hi[j] - c->lo[j]));
}

/* The residuals at u into r[0..m); SW_OK, or the failure (no steady state,
 * a terrain out of range, stopped by the progress callback). */
static int residuals(fit_ctx *c, const double *u, double *r)
{
    if (c->stopped) return SW_ERR_INTERNAL;
    sw_terrain t;
    terrain_at(c, u, &t);
    int st = sw_terrain_validate(&t);
    if (!st) st = sw_experiments_evaluate(c->e, &t, &c->o->model, c->o->threads, c->ev);
    c->evals++;
    double chi2 = 0;
    if (!st) {
        size_t k = 0;
        for (size_t i = 0; i < c->e->n; i++) {
            r[k++] = c->ev[i].residual;
            if (!isnan(c->e->row[i].heading_sd)) r[k++] = c->ev[i].heading_residual;
        }
        for (size_t i = 0; i < c->m; i++) chi2 += r[i] * r[i];
    }
    if (c->o->progress && c->o->progress(c->o->progress_ctx, c->evals, st ? NAN : chi2)) {
        c->stopped = 1;
        return sw__seterr(SW_ERR_INTERNAL, "the fit was stopped after %d evaluations", c->evals);
    }
    return st;
}

static double sumsq(const double *r, size_t m)
{
    double s = 0;
    for (size_t i = 0; i < m; i++) s += r[i] * r[i];
    return s;
}

/* The regime of a row's model: 0 stuck, 1 stick-slip, 2 moving. */
static int regime(const sw_experiment_eval *v) { return v->model.stuck ? 0 : v->stick_slip ? 1 : 2; }

/* The line of the first row whose regime at the model differs from
 * center's (c->ev just evaluated), or 0. */
static int regime_change(const fit_ctx *c, const sw_experiment_eval *center)
{
    for (size_t i = 0; center && i < c->e->n; i++)
        if (regime(&c->ev[i]) != regime(&center[i])) return c->e->row[i].line;
    return 0;
}

/* J[i * n + j] = d r_i / d u_j by differences (central when `central`);
 * jump[j] (if not NULL): the line of a row whose regime changes within the
 * step of key j (there the residual is not differentiable), else 0. */
static int jacobian(fit_ctx *c, const double *u, const double *r, double *J, double *rp, double *rm, int central,
                    const sw_experiment_eval *center, int *jump)
{
    const double h = 1e-5; /* of the bounds' width: see docs/experiments.md */
    for (int j = 0; j < c->n; j++) {
        double up[SW_FIT_MAX_KEYS], um[SW_FIT_MAX_KEYS];
        memcpy(up, u, sizeof up);
        memcpy(um, u, sizeof um);
        double hp = u[j] + h <= 1 ? h : -h; /* stay inside the bounds */
        up[j] = u[j] + hp;
        int st = residuals(c, up, rp);
        if (st) return st;
        if (jump) jump[j] = regime_change(c, center);
        if (central && u[j] - hp >= 0 && u[j] - hp <= 1) {
            um[j] = u[j] - hp;
            if ((st = residuals(c, um, rm))) return st;
            if (jump && !jump[j]) jump[j] = regime_change(c, center);
            for (size_t i = 0; i < c->m; i++) J[i * c->n + j] = (rp[i] - rm[i]) / (2 * hp);
        } else {
            for (size_t i = 0; i < c->m; i++) J[i * c->n + j] = (rp[i] - r[i]) / hp;
        }
    }
    return SW_OK;
}

/* Solve the symmetric positive definite system A x = b of order n (Cholesky);
 * -1 if A is not positive definite. */
static int chol_solve(int n, const double *A, const double *b, double *x)
{
    double L[SW_FIT_MAX_KEYS * SW_FIT_MAX_KEYS] = {0};
    for (int i = 0; i < n; i++)
        for (int j = 0; j <= i; j++) {
            double s = A[i * n + j];
            for (int k = 0; k < j; k++) s -= L[i * n + k] * L[j * n + k];
            if (i == j) {
                if (!(s > 0)) return -1;
                L[i * n + i] = sqrt(s);
            } else {
                L[i * n + j] = s / L[j * n + j];
            }
        }
    double y[SW_FIT_MAX_KEYS];
    for (int i = 0; i < n; i++) {
        double s = b[i];
        for (int k = 0; k < i; k++) s -= L[i * n + k] * y[k];
        y[i] = s / L[i * n + i];
    }
    for (int i = n - 1; i >= 0; i--) {
        double s = y[i];
        for (int k = i + 1; k < n; k++) s -= L[k * n + i] * x[k];
        x[i] = s / L[i * n + i];
    }
    return 0;
}

/* ---- Levenberg-Marquardt ------------------------------------------------------- */

typedef struct lm_work {
    double *r, *rt, *J, *rp, *rm;
    sw_experiment_eval *ev; /* the rows at u (c->ev also holds trial points) */
} lm_work;

/* One Marquardt step from u (residuals r, Jacobian J): the free keys (not
 * pressed against a bound by the gradient) solve (A + mu diag A) d = -g. */
static double lm_step(const fit_ctx *c, const double *u, const double *J, const double *r, double mu, double *d)
{
    int n = c->n;
    double A[SW_FIT_MAX_KEYS * SW_FIT_MAX_KEYS], g[SW_FIT_MAX_KEYS];
    for (int a = 0; a < n; a++) {
        g[a] = 0;
        for (size_t i = 0; i < c->m; i++) g[a] += J[i * n + a] * r[i];
        for (int b = 0; b < n; b++) {
            double s = 0;
            for (size_t i = 0; i < c->m; i++) s += J[i * n + a] * J[i * n + b];
            A[a * n + b] = s;
        }
    }
    int fr[SW_FIT_MAX_KEYS], nf = 0;
    for (int a = 0; a < n; a++) {
        d[a] = 0;
        if ((u[a] <= 0 && g[a] > 0) || (u[a] >= 1 && g[a] < 0)) continue; /* held at its bound */
        fr[nf++] = a;
    }
    double dmax = 0;
    for (int a = 0; a < n; a++) dmax = fmax(dmax, A[a * n + a]);
    double As[SW_FIT_MAX_KEYS * SW_FIT_MAX_KEYS], gs[SW_FIT_MAX_KEYS], ds[SW_FIT_MAX_KEYS];
    for (int a = 0; a < nf; a++) {
        gs[a] = -g[fr[a]];
        for (int b = 0; b < nf; b++) As[a * nf + b] = A[fr[a] * n + fr[b]];
        As[a * nf + a] += mu * fmax(A[fr[a] * n + fr[a]], 1e-12 * dmax + 1e-300);
    }
    if (nf && chol_solve(nf, As, gs, ds) == 0)
        for (int a = 0; a < nf; a++) d[fr[a]] = ds[a];
    /* the drop of chi^2 the linear model predicts: -(2 g.d + d.A.d) */
    double pred = 0;
    for (int a = 0; a < n; a++) {
        double Ad = 0;
        for (int b = 0; b < n; b++) Ad += A[a * n + b] * d[b];
        pred -= 2 * g[a] * d[a] + d[a] * Ad;
    }
    return pred;
}

/* From u, whose residuals w->r and rows w->ev are known. */
static int lm(fit_ctx *c, double *u, sw_fit_result *out, lm_work *w)
{
    int n = c->n, st;
    double chi = sumsq(w->r, c->m), mu = 1e-3;
    /* Stop when the undamped (Gauss-Newton) step promises less than ftol
     * chi^2: an exact fit lowers chi^2 by about chi^2 itself each step and
     * goes on to floor_chi; with noisy data (chi^2 ~ dof) the keys are then
     * within ~1e-3 standard errors of the minimum. */
    const double ftol = 1e-5, floor_chi = 1e-16 * (double)c->m;
    /* Where the residuals curve more than the Gauss-Newton model knows (a
     * regime change of the robot nearby), steps that promise less than
     * `tiny` (a change of chi^2 that moves the keys by ~0.03 standard
     * errors) and fail `patience` times in a row end the search there. */
    const double tiny = 1e-3, slow = 1e-4;
    const int patience = 4;
    int need_j = 1, fails = 0, slow_steps = 0;
    double pred_gn = HUGE_VAL;
    out->converged = 0;
    for (out->iterations = 0; out->iterations < c->o->max_iter; out->iterations++) {
        if (chi <= floor_chi) { /* an exact fit to the model's precision */
            out->converged = 1;
            break;
        }
        double d[SW_FIT_MAX_KEYS], ut[SW_FIT_MAX_KEYS];
        if (need_j) {
            if ((st = jacobian(c, u, w->r, w->J, w->rp, w->rm, 0, NULL, NULL))) return st;
            need_j = 0;
            pred_gn = lm_step(c, u, w->J, w->r, 1e-9, d);
            if (!(pred_gn > ftol * chi)) {
                out->converged = 1;
                break;
            }
        }
        double pred = lm_step(c, u, w->J, w->r, mu, d), move = 0;
        for (int j = 0; j < n; j++) {
            ut[j] = fmin(1.0, fmax(0.0, u[j] + d[j]));
            move = fmax(move, fabs(ut[j] - u[j]));
        }
        if (move < c->o->xtol || !(pred > 0)) { /* no step left to take */
            out->converged = 1;
            break;
        }
        st = residuals(c, ut, w->rt);
        if (c->stopped) return st;
        double cht = st ? HUGE_VAL : sumsq(w->rt, c->m); /* no steady state there: a shorter step */
        if (cht < chi) {
            memcpy(u, ut, (size_t)n * sizeof *u);
            memcpy(w->r, w->rt, c->m * sizeof *w->r);
            memcpy(w->ev, c->ev, c->e->n * sizeof *w->ev);
            double drop = chi - cht;
            chi = cht;
            mu = fmax(mu / 10, 1e-7);
            need_j = 1;
            fails = 0;
            /* two steps in a row that gained less than slow * chi^2: the
             * residuals curve more than Gauss-Newton sees, and what is left
             * moves the keys by ~0.01 standard errors */
            slow_steps = drop < slow * chi ? slow_steps + 1 : 0;
            if (slow_steps >= 2) {
                out->converged = 1;
                break;
            }
        } else {
            mu = fmax(mu * 10, 1e-3);
            if (++fails >= patience && pred_gn < tiny) {
                out->converged = 1;
                break;
            }
            if (mu > 1e12) { /* no step lowers chi^2: a minimum to the model's precision */
                out->converged = 1;
                break;
            }
        }
    }
    return SW_OK;
}

/* ---- NLopt: the global start and BOBYQA ----------------------------------------- */

typedef struct nl_ctx {
    fit_ctx *c;
    double *r;
    nlopt_opt opt;
} nl_ctx;

static double nl_chi2(unsigned n, const double *u, double *grad, void *data)
{
    (void)n;
    (void)grad;
    nl_ctx *x = data;
    if (residuals(x->c, u, x->r)) {
        if (x->c->stopped) nlopt_force_stop(x->opt);
        return HUGE_VAL;
    }
    double chi = sumsq(x->r, x->c->m);
    if (chi < x->c->best_chi2) {
        x->c->best_chi2 = chi;
        memcpy(x->c->best_u, u, n * sizeof *u);
    }
    return chi;
}

static int nl_run(fit_ctx *c, nlopt_algorithm alg, double *u, int maxeval, double xtol, double *r)
{
    nlopt_opt opt = nlopt_create(alg, (unsigned)c->n);
    if (!opt) return sw__seterr(SW_ERR_NOMEM, "NLopt: cannot create the optimizer");
    double lo[SW_FIT_MAX_KEYS], hi[SW_FIT_MAX_KEYS], step[SW_FIT_MAX_KEYS];
    for (int j = 0; j < c->n; j++) lo[j] = 0, hi[j] = 1, step[j] = 0.1;
    nl_ctx x = {c, r, opt};
    nlopt_set_lower_bounds(opt, lo);
    nlopt_set_upper_bounds(opt, hi);
    nlopt_set_min_objective(opt, nl_chi2, &x);
    nlopt_set_maxeval(opt, maxeval);
    if (xtol > 0) nlopt_set_xtol_abs1(opt, xtol);
    if (alg == NLOPT_LN_BOBYQA) nlopt_set_initial_step(opt, step);
    c->best_chi2 = HUGE_VAL;
    double f;
    nlopt_result res = nlopt_optimize(opt, u, &f);
    nlopt_destroy(opt);
    if (c->stopped) return sw__seterr(SW_ERR_INTERNAL, "the fit was stopped after %d evaluations", c->evals);
    if (c->best_chi2 == HUGE_VAL)
        return sw__seterr(SW_ERR_NO_STEADY, "no point of the search had a steady state for every row");
    memcpy(u, c->best_u, (size_t)c->n * sizeof *u);
    return res == NLOPT_XTOL_REACHED || res == NLOPT_FTOL_REACHED || res == NLOPT_STOPVAL_REACHED;
}

/* ---- the covariance ------------------------------------------------------------ */

/* Eigen decomposition of the symmetric n x n matrix A (cyclic Jacobi):
 * eigenvalues in w, eigenvectors in the columns of V. */
static void jacobi_eigen(int n, double *A, double *w, double *V)
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) V[i * n + j] = i == j;
    for (int sweep = 0; sweep < 100; sweep++) {
        double off = 0;
        for (int p = 0; p < n; p++)
            for (int q = p + 1; q < n; q++) off += A[p * n + q] * A[p * n + q];
        if (off < 1e-30) break;
        for (int p = 0; p < n; p++)
            for (int q = p + 1; q < n; q++) {
                if (A[p * n + q] == 0) continue;
                double th = 0.5 * atan2(2 * A[p * n + q], A[q * n + q] - A[p * n + p]);
                double cs = cos(th), sn = sin(th);
                for (int k = 0; k < n; k++) {
                    double akp = A[k * n + p], akq = A[k * n + q];
                    A[k * n + p] = cs * akp - sn * akq;
                    A[k * n + q] = sn * akp + cs * akq;
                }
                for (int k = 0; k < n; k++) {
                    double apk = A[p * n + k], aqk = A[q * n + k];
                    A[p * n + k] = cs * apk - sn * aqk;
                    A[q * n + k] = sn * apk + cs * aqk;
                }
                for (int k = 0; k < n; k++) {
                    double vkp = V[k * n + p], vkq = V[k * n + q];
                    V[k * n + p] = cs * vkp - sn * vkq;
                    V[k * n + q] = sn * vkp + cs * vkq;
                }
            }
    }
    for (int i = 0; i < n; i++) w[i] = A[i * n + i];
}

/* Standard errors and correlations from J (in the [0, 1] coordinates):
 * cov = (J^T J)^-1 mapped to file units.  Directions the data do not see
 * (eigenvalue below 1e-12 of the largest) leave their keys' se INFINITY;
 * the correlations come from the pseudo-inverse with those directions at
 * the threshold, so an exact degeneracy shows as a correlation of +-1. */
static void covariance(const fit_ctx *c, const double *J, sw_fit_result *out)
{
    int n = c->n;
    double A[SW_FIT_MAX_KEYS * SW_FIT_MAX_KEYS], w[SW_FIT_MAX_KEYS], V[SW_FIT_MAX_KEYS * SW_FIT_MAX_KEYS];
    for (int a = 0; a < n; a++)
        for (int b = 0; b < n; b++) {
            double s = 0;
            for (size_t i = 0; i < c->m; i++) s += J[i * n + a] * J[i * n + b];
            A[a * n + b] = s;
        }
    jacobi_eigen(n, A, w, V);
    double wmax = 0;
    for (int k = 0; k < n; k++) wmax = fmax(wmax, w[k]);
    double floor_w = 1e-12 * wmax;
    int undetermined[SW_FIT_MAX_KEYS] = {0};
    double cov[SW_FIT_MAX_KEYS * SW_FIT_MAX_KEYS] = {0};
    for (int k = 0; k < n; k++) {
        int weak = !(w[k] > floor_w);
        double inv = 1.0 / (weak ? (floor_w > 0 ? floor_w : 1e-300) : w[k]);
        for (int a = 0; a < n; a++) {
            if (weak && fabs(V[a * n + k]) > 1e-3) undetermined[a] = 1;
            for (int b = 0; b < n; b++) cov[a * n + b] += V[a * n + k] * V[b * n + k] * inv;
        }
    }
    for (int a = 0; a < n; a++) {
        double wa = c->hi[a] - c->lo[a];
        out->se[a] = undetermined[a] ? INFINITY : sqrt(cov[a * n + a]) * wa;
        for (int b = 0; b < n; b++) {
            double den = sqrt(cov[a * n + a] * cov[b * n + b]);
            out->corr[a][b] = a == b ? 1.0 : den > 0 ? cov[a * n + b] / den : 0.0;
        }
    }
}

/* The note: keys at a bound, pairs the data cannot separate, undetermined keys. */
static void write_note(sw_fit_result *out)
{
    size_t used = 0, cap = sizeof out->note;
    out->note[0] = '\0';
#define NOTE(...)                                                                      \
    do {                                                                               \
        if (used < cap) used += (size_t)snprintf(out->note + used, cap - used, __VA_ARGS__); \
    } while (0)
    for (int a = 0; a < out->n_keys; a++)
        for (int b = a + 1; b < out->n_keys; b++)
            if (fabs(out->corr[a][b]) > 0.95)
                NOTE("%s%s and %s cannot be separated by these data (correlation %.3f)", used ? "; " : "",
                     out->key[a].key, out->key[b].key, out->corr[a][b]);
    for (int a = 0; a < out->n_keys; a++) {
        if (out->regime_line[a])
            NOTE("%sno standard error for %s: the row on line %d changes between stuck, stick-slip and steady "
                 "motion right at the fitted value", used ? "; " : "", out->key[a].key, out->regime_line[a]);
        if (isinf(out->se[a])) NOTE("%s%s is not determined by these data", used ? "; " : "", out->key[a].key);
        if (out->at_bound[a])
            NOTE("%s%s is at its %s bound %g", used ? "; " : "", out->key[a].key,
                 out->at_bound[a] < 0 ? "lower" : "upper", out->at_bound[a] < 0 ? out->key[a].lo : out->key[a].hi);
    }
#undef NOTE
}

/* ---- the fit -------------------------------------------------------------------- */

static int setup(fit_ctx *c, sw_fit_result *out, const sw_terrain *start, const sw_fit_key_spec *ks, int nk,
                 double *u)
{
    if (nk < 1 || nk > SW_FIT_MAX_KEYS)
        return sw__seterr(SW_ERR_RANGE, "fit 1 to %d terrain keys, not %d", SW_FIT_MAX_KEYS, nk);
    c->n = nk;
    out->n_keys = nk;
    for (int j = 0; j < nk; j++) {
        int k = key_index(ks[j].key, start);
        if (k < 0) return k;
        for (int i = 0; i < j; i++)
            if (c->idx[i] == k) return sw__seterr(SW_ERR_INVALID, "terrain key '%s' is given twice", ks[j].key);
        c->idx[j] = k;
        const key_def *d = &keys[k];
        double x0 = key_get(k, start, start), lo = ks[j].lo, hi = ks[j].hi;
        if (isnan(lo)) lo = d->angle ? d->alo : x0 > 0 ? x0 / 10 : d->flo;
        if (isnan(hi)) hi = d->angle ? d->ahi : x0 > 0 ? 10 * x0 : d->ahi;
        lo = fmax(lo, d->flo);
        hi = fmin(hi, d->fhi);
        if (!(lo < hi) || !isfinite(lo) || !isfinite(hi))
            return sw__seterr(SW_ERR_RANGE, "%s: the bounds [%g, %g] are empty or outside the key's range [%g, %g]",
                              d->name, ks[j].lo, ks[j].hi, d->flo, d->fhi);
        c->lo[j] = lo;
        c->hi[j] = hi;
        snprintf(out->key[j].key, sizeof out->key[j].key, "%s", d->name);
        out->key[j].lo = lo;
        out->key[j].hi = hi;
        out->start[j] = x0;
        u[j] = fmin(1.0, fmax(0.0, (x0 - lo) / (hi - lo)));
    }
    if (c->m < (size_t)nk)
        return sw__seterr(SW_ERR_RANGE, "%d keys to fit but only %zu measured values: give more rows or fit fewer "
                          "keys", nk, c->m);
    return SW_OK;
}

static void finish(fit_ctx *c, sw_fit_result *out, const double *u)
{
    terrain_at(c, u, &out->terrain);
    for (int j = 0; j < c->n; j++) {
        out->value[j] = c->lo[j] + u[j] * (c->hi[j] - c->lo[j]);
        out->at_bound[j] = u[j] <= 0 ? -1 : u[j] >= 1 ? 1 : 0;
    }
    out->verdicts_ok = out->verdicts_total = out->stuck_ok = out->stuck_total = 0;
    for (size_t i = 0; i < c->e->n; i++) {
        out->verdicts_total++;
        out->verdicts_ok += c->ev[i].verdict_ok;
        if (c->e->row[i].stuck) {
            out->stuck_total++;
            out->stuck_ok += c->ev[i].verdict_ok;
        }
    }
    out->dof = (long)c->m - c->n;
}

int sw_terrain_fit(sw_fit_result *out, const sw_experiments *e, const sw_terrain *start, const sw_fit_key_spec *ks,
                   int nk, const sw_fit_options *o)
{
    if (!out || !e || !start || !ks || !o) return sw__seterr(SW_ERR_INVALID, "sw_terrain_fit: NULL argument");
    memset(out, 0, sizeof *out);
    int st = sw__check_version(o->version, SW_FIT_OPTIONS_VERSION, "sw_fit_options");
    if (st) return st;
    if ((st = sw_model_options_validate(&o->model)) || (st = sw_terrain_validate(start))) return st;
    if (o->max_iter < 1 || o->max_iter > 100000 || !(o->xtol > 0 && o->xtol < 1) || o->global_evals < 0 ||
        o->threads < 0 || (o->method != SW_FIT_LM && o->method != SW_FIT_BOBYQA))
        return sw__seterr(SW_ERR_RANGE, "fit options: max_iter in [1, 100000], xtol in (0, 1), global_evals >= 0, "
                          "threads >= 0, method LM or BOBYQA");
    if (e->n == 0) return sw__seterr(SW_ERR_INVALID, "no experiments to fit");
    fit_ctx c;
    memset(&c, 0, sizeof c);
    c.e = e;
    c.o = o;
    c.base = *start;
    c.m = sw_experiments_residual_count(e);
    double u[SW_FIT_MAX_KEYS];
    if ((st = setup(&c, out, start, ks, nk, u))) return st;
    lm_work w = {0};
    c.ev = sw__calloc(e->n, sizeof *c.ev);
    w.ev = sw__calloc(e->n, sizeof *w.ev);
    w.r = sw__malloc(c.m * sizeof *w.r);
    w.rt = sw__malloc(c.m * sizeof *w.rt);
    w.rp = sw__malloc(c.m * sizeof *w.rp);
    w.rm = sw__malloc(c.m * sizeof *w.rm);
    w.J = sw__malloc(c.m * (size_t)nk * sizeof *w.J);
    if (!c.ev || !w.ev || !w.r || !w.rt || !w.rp || !w.rm || !w.J) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory for the fit");
        goto out;
    }
    if ((st = residuals(&c, u, w.r))) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", sw_errmsg());
        st = sw__seterr(st, "at the start terrain: %s", msg);
        goto out;
    }
    out->chi2_start = sumsq(w.r, c.m);
    memcpy(w.ev, c.ev, e->n * sizeof *w.ev);
    int moved = 0; /* u moved away from where w.r and w.ev were computed */
    if (o->global) {
        int budget = o->global_evals ? o->global_evals : 40 * nk;
        st = nl_run(&c, NLOPT_GN_DIRECT_L, u, budget, 0, w.rt);
        if (st < 0) goto out;
        moved = 1;
    }
    if (o->method == SW_FIT_BOBYQA) {
        st = nl_run(&c, NLOPT_LN_BOBYQA, u, o->max_iter * (nk + 1), o->xtol, w.rt);
        if (st < 0) goto out;
        out->converged = st;
        moved = 1;
    } else {
        if (moved && (st = residuals(&c, u, w.r))) goto out;
        if (moved) memcpy(w.ev, c.ev, e->n * sizeof *w.ev);
        if ((st = lm(&c, u, out, &w))) goto out;
        moved = 0;
    }
    if (moved) { /* the rows at the optimum */
        if ((st = residuals(&c, u, w.r))) goto out;
        memcpy(w.ev, c.ev, e->n * sizeof *w.ev);
    }
    out->chi2 = sumsq(w.r, c.m);
    memcpy(c.ev, w.ev, e->n * sizeof *c.ev);
    finish(&c, out, u);
    out->eval = sw__malloc(e->n * sizeof *out->eval);
    if (!out->eval) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory for the fit");
        goto out;
    }
    memcpy(out->eval, w.ev, e->n * sizeof *out->eval);
    out->n_eval = e->n;
    /* the Jacobian at the optimum, central differences, for the standard errors */
    if ((st = jacobian(&c, u, w.r, w.J, w.rp, w.rm, 1, w.ev, out->regime_line))) goto out;
    covariance(&c, w.J, out);
    for (int j = 0; j < nk; j++)
        if (out->regime_line[j]) out->se[j] = NAN; /* not differentiable there: no standard error */
    write_note(out);
out:
    out->evaluations = c.evals;
    free(c.ev);
    free(w.ev);
    free(w.r);
    free(w.rt);
    free(w.rp);
    free(w.rm);
    free(w.J);
    if (st) {
        free(out->eval);
        out->eval = NULL;
        out->n_eval = 0;
    }
    return st;
}

void sw_fit_result_free(sw_fit_result *r)
{
    if (!r) return;
    free(r->eval);
    r->eval = NULL;
    r->n_eval = 0;
}

/* ---- the fitted terrain file ----------------------------------------------------- */

int sw_fit_write_terrain(FILE *f, sw_fit_result *r, const sw_experiments *e, const char *start_name, long long date)
{
    if (!f || !r || !e) return sw__seterr(SW_ERR_INVALID, "sw_fit_write_terrain: NULL argument");
    char day[32] = "unknown date";
    time_t tt = (time_t)date;
    struct tm tm;
    if (date >= 0 && gmtime_r(&tt, &tm)) strftime(day, sizeof day, "%Y-%m-%d", &tm);
    const char *base = strrchr(e->path, '/');
    base = base ? base + 1 : e->path;
    char ks[256] = "";
    size_t used = 0;
    for (int j = 0; j < r->n_keys && used < sizeof ks; j++)
        used += (size_t)snprintf(ks + used, sizeof ks - used, "%s%s", j ? " " : "", r->key[j].key);
    double red = r->dof > 0 ? r->chi2 / (double)r->dof : NAN;
    /* the provenance whole: the experiments' file name and digest are
     * never cut (they were at 80 characters); what does not fit in the
     * field goes from the end: the start terrain's folder, then the start
     * terrain, then the fit's figures */
    const char *start = start_name ? start_name : "the start terrain";
    const char *sslash = strrchr(start, '/');
    const char *forms[] = {start, sslash ? sslash + 1 : start};
    char *src = r->terrain.source;
    size_t cap = sizeof r->terrain.source;
    int w = -1;
    for (int k = 0; k < 2 && (w < 0 || (size_t)w >= cap); k++)
        w = snprintf(src, cap, "fitted by sidewind terrain fit to %s (sha256 %s): %s; chi2/dof %.4g; %s; other keys from %s",
                     base, e->sha256, ks, red, day, forms[k]);
    if (w < 0 || (size_t)w >= cap)
        w = snprintf(src, cap, "fitted by sidewind terrain fit to %s (sha256 %s): %s; chi2/dof %.4g; %s", base,
                     e->sha256, ks, red, day);
    if (w < 0 || (size_t)w >= cap) snprintf(src, cap, "fitted by sidewind terrain fit to %s (sha256 %s)", base, e->sha256);
    int st = sw_terrain_write_yaml(f, &r->terrain);
    if (st) return st;
    fprintf(f, "# fit (comments, not read back): %zu rows of %s, sha256 %s\n", e->n, e->path, e->sha256);
    fprintf(f, "#   chi2 %.6g for %ld degrees of freedom (chi2/dof %.4g); start chi2 %.6g\n", r->chi2, r->dof, red,
            r->chi2_start);
    fprintf(f, "#   verdicts reproduced: %d of %d rows (measured stuck: %d of %d)\n", r->verdicts_ok,
            r->verdicts_total, r->stuck_ok, r->stuck_total);
    for (int j = 0; j < r->n_keys; j++)
        fprintf(f, "#   %-20s %.10g +- %.3g (start %.6g, bounds [%g, %g])\n", r->key[j].key, r->value[j], r->se[j],
                r->start[j], r->key[j].lo, r->key[j].hi);
    if (r->n_keys > 1) {
        fputs("#   correlation:", f);
        for (int a = 0; a < r->n_keys; a++)
            for (int b = a + 1; b < r->n_keys; b++)
                fprintf(f, " %s/%s %.3f", r->key[a].key, r->key[b].key, r->corr[a][b]);
        fputc('\n', f);
    }
    if (r->note[0]) fprintf(f, "#   note: %s\n", r->note);
    if (ferror(f)) return sw__seterr(SW_ERR_WRITE, "cannot write the fitted terrain");
    return SW_OK;
}
