/* sw_optimize: the search over a study.  Per discrete combination, the
 * stages (auto: a Latin hypercube then local runs from its best points; an
 * algorithm of its own: the start point then extra starts); over the
 * discrete variables, the exact enumeration or the neighbourhood search;
 * then the histories merged in combination order and the best design
 * re-evaluated.  A file of its own because it is the order of evaluations,
 * which fixes the history a seed gives; what an evaluation computes is in
 * evaluate.c, the algorithms in nlopt.c and ipopt.c. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "base/rng.h"
#include "optimize/internal.h"

/* ---- runs of one combination ---------------------------------------------------------- */

/* n Latin-hypercube points in [0, 1]^nc (base/rng.h); out of memory:
 * uniform points from the same seed. */
static void lhs(int n, int nc, uint64_t seed, double *out)
{
    uint64_t s = seed;
    if (sw__latin_hypercube(n, nc, &s, out))
        for (int k = 0; k < n * nc; k++) out[k] = sw__unit_rand(&s);
}

static void start_point(const problem *p, double *y)
{
    const sw_problem *s = p->s;
    for (int i = 0; i < p->nc; i++) {
        const sw_opt_variable *v = &s->vars[p->cv[i]];
        double x = v->start;
        if (isnan(x) && sw_design_get(&s->base, v->key, &x) != SW_OK) x = 0.5 * (v->lower + v->upper);
        if (x < v->lower) x = v->lower;
        if (x > v->upper) x = v->upper;
        y[i] = (x - v->lower) / (v->upper - v->lower);
    }
}

static uint64_t run_seed(const problem *p, int combo, int start)
{
    uint64_t s = (uint64_t)p->s->seed * 0x100000001B3ULL ^ ((uint64_t)combo << 20) ^ (uint64_t)start;
    return sw__splitmix64(&s);
}

static void local_run(combo_ctx *c, double *y, double step, int start)
{
    problem *p = c->p;
    if (c->stop) return;
    if (p->local_kind == ALG_IPOPT) sw__opt_run_ipopt(c, y, start);
    else sw__opt_run_nlopt(c, p->nl_alg, y, step, start, (unsigned long)run_seed(p, c->combo, start));
}

/* auto: the start, a Latin hypercube, then local runs from the best
 * `starts` points found (distinct). */
static void stage_auto(combo_ctx *c, const double *y0)
{
    problem *p = c->p;
    const sw_problem *s = p->s;
    int nc = p->nc;
    int n = p->n_samples;
    if (n > c->budget / 2) n = (int)(c->budget / 2);
    if (n < 1) n = 1;
    double *ys = sw__malloc((size_t)(n + 1) * nc * sizeof *ys);
    long *idx = sw__malloc((size_t)(n + 1) * sizeof *idx);
    if (!ys || !idx) {
        free(ys);
        free(idx);
        c->oom = 1;
        return;
    }
    sw__opt_eval1(c, y0, SW_STAGE_START);
    lhs(n, nc, run_seed(p, c->combo, 0), ys);
    sw__opt_batch(c, n, ys, SW_STAGE_GLOBAL, idx);
    /* polish from the best `starts` points found so far (distinct) */
    double step = 0.5 * pow((double)n, -1.0 / nc);
    if (step > 0.2) step = 0.2;
    if (step < 0.02) step = 0.02;
    long *order = sw__malloc(c->nh * sizeof *order);
    int used = 0;
    if (order) {
        size_t m = c->nh;
        for (size_t k = 0; k < m; k++) order[k] = (long)k;
        /* stable selection of the best few (m is small) */
        for (int sidx = 0; sidx < s->starts && used < (int)m; sidx++) {
            long bi = -1;
            for (size_t k = (size_t)used; k < m; k++)
                if (bi < 0 || sw__opt_rec_better(p, &c->hist[order[k]], &c->hist[order[bi]]) ||
                    (!sw__opt_rec_better(p, &c->hist[order[bi]], &c->hist[order[k]]) && order[k] < order[bi]))
                    bi = (long)k;
            long t = order[used];
            order[used] = order[bi];
            order[bi] = t;
            used++;
        }
        for (int k = 0; k < used && !c->stop; k++) {
            double y[SW_OPT_MAX_VARS];
            memcpy(y, c->ys + (size_t)order[k] * nc, (size_t)nc * sizeof *y);
            local_run(c, y, step, k);
        }
        free(order);
    } else {
        c->oom = 1;
    }
    free(ys);
    free(idx);
}

/* A local or global algorithm of its own: from the start point (or, where
 * the start fails, the best of a small Latin hypercube), then from
 * Latin-hypercube points. */
static void stage_own(combo_ctx *c, const double *y0)
{
    problem *p = c->p;
    const sw_problem *s = p->s;
    int nc = p->nc;
    long k0 = sw__opt_eval1(c, y0, SW_STAGE_START);
    double y[SW_OPT_MAX_VARS];
    memcpy(y, y0, sizeof y);
    if (k0 >= 0 && is_failed(c->hist[k0].status)) {
        /* the start is a rejected design or has no steady state: a local
         * method (Ipopt above all) cannot start there; start from the best
         * of a small Latin hypercube instead */
        int nr = 4 * nc > 8 ? 4 * nc : 8;
        double *ys = sw__malloc((size_t)nr * nc * sizeof *ys);
        long *idx = sw__malloc((size_t)nr * sizeof *idx);
        if (ys && idx) {
            lhs(nr, nc, run_seed(p, c->combo, 999), ys);
            sw__opt_batch(c, nr, ys, SW_STAGE_GLOBAL, idx);
            if (c->best >= 0 && !is_failed(c->hist[c->best].status))
                memcpy(y, c->ys + (size_t)c->best * nc, (size_t)nc * sizeof *y);
        } else {
            c->oom = 1;
        }
        free(ys);
        free(idx);
    }
    local_run(c, y, 0.1, 0);
    if (s->starts > 1 && !c->stop) {
        int ns = s->starts - 1;
        double *ys = sw__malloc((size_t)ns * nc * sizeof *ys);
        if (!ys) {
            c->oom = 1;
            return;
        }
        lhs(ns, nc, run_seed(p, c->combo, 0), ys);
        for (int k = 0; k < ns && !c->stop; k++) {
            memcpy(y, ys + (size_t)k * nc, (size_t)nc * sizeof *y);
            local_run(c, y, 0.1, k + 1);
        }
        free(ys);
    }
}

static void run_combo_inner(combo_ctx *c)
{
    problem *p = c->p;
    const sw_problem *s = p->s;
    c->best = -1;
    c->budget = s->max_evaluations;
    double y0[SW_OPT_MAX_VARS] = {0};
    start_point(p, y0);
    if (p->nc == 0) { /* only discrete variables: the combination is the design */
        sw__opt_eval1(c, y0, SW_STAGE_CHECK);
        sw__opt_add_run(c, 0, (long)c->nh, "enumerated");
        return;
    }
    if (p->is_auto) stage_auto(c, y0);
    else stage_own(c, y0);
}

static void run_combo(combo_ctx *c)
{
    run_combo_inner(c);
    if (c->nruns == 0) { /* stopped before any local run */
        const char *why = sw__opt_stop_text(c->stop);
        char reason[SW_OPT_MSG_MAX];
        snprintf(reason, sizeof reason, "stopped before the local stage (%s)", why ? why : "no budget left");
        sw__opt_add_run(c, 0, (long)c->nh, reason);
    }
}

/* ---- combinations of the discrete variables ------------------------------------------ */

static void combo_values(const problem *p, const int *sel, double *xfix)
{
    const sw_problem *s = p->s;
    for (int i = 0; i < s->n_vars; i++) xfix[i] = NAN;
    for (int k = 0; k < p->nd; k++) xfix[p->dv[k]] = s->vars[p->dv[k]].values[sel[k]];
}

/* Run the combinations sel[0..n) (nd indices each) into cs[0..n). */
static void run_combos(problem *p, int n, const int *sel, int first_id, combo_ctx *cs)
{
    for (int k = 0; k < n; k++) {
        memset(&cs[k], 0, sizeof cs[k]);
        cs[k].p = p;
        cs[k].combo = first_id + k;
        combo_values(p, sel + (size_t)k * (p->nd > 0 ? p->nd : 1), cs[k].xfix);
    }
#pragma omp parallel for num_threads(p->nthreads) schedule(dynamic, 1) if (n > 1 && p->parallel_runs)
    for (int k = 0; k < n; k++) {
        run_combo(&cs[k]);
#pragma omp atomic
        p->combos_done++;
    }
}

/* ---- the whole study ------------------------------------------------------------------ */

static void combo_summary(const problem *p, const combo_ctx *c, char *buf, size_t cap)
{
    size_t u = 0;
    buf[0] = '\0';
    for (int k = 0; k < p->nd && u < cap; k++) {
        int i = p->dv[k];
        u += (size_t)snprintf(buf + u, cap - u, "%s%s = %g", k ? ", " : "", p->s->vars[i].key, c->xfix[i]);
    }
}

static long combos_product(const sw_problem *s)
{
    long n = 1;
    for (int i = 0; i < s->n_vars; i++)
        if (s->vars[i].discrete) {
            n *= s->vars[i].n_values;
            if (n > 1000000000L) return 1000000001L;
        }
    return n;
}

/* The combinations a run made (cs[0..n), their selections sel, nd each). */
typedef struct combos {
    combo_ctx *cs;
    int *sel;
    int n, nd;
} combos;

/* Every combination of the discrete sets (mixed radix, the last variable
 * fastest).  0, or -1 out of memory. */
static int enumerate(problem *p, sw_opt_result *r, long total, combos *k)
{
    const sw_problem *s = p->s;
    int nd = k->nd;
    k->cs = sw__calloc((size_t)total, sizeof *k->cs);
    k->sel = sw__calloc((size_t)total * nd, sizeof *k->sel);
    if (!k->cs || !k->sel) return -1;
    k->n = (int)total;
    for (int c = 0; c < k->n; c++) {
        int rem = c;
        for (int j = p->nd - 1; j >= 0; j--) {
            int nv = s->vars[p->dv[j]].n_values;
            k->sel[(size_t)c * nd + j] = rem % nv;
            rem /= nv;
        }
    }
    run_combos(p, k->n, k->sel, 0, k->cs);
    if (p->nd == 0) snprintf(r->discrete, sizeof r->discrete, "none");
    else snprintf(r->discrete, sizeof r->discrete, "enumerated: all %d combinations", k->n);
    return 0;
}

/* The unseen +-1 neighbours of cur in each set's order, into cand (nd
 * each); returns how many. */
static int neighbours(const problem *p, const combos *k, const int *cur, int *cand)
{
    const sw_problem *s = p->s;
    int nd = k->nd, nn = 0;
    for (int j = 0; j < p->nd; j++)
        for (int dlt = -1; dlt <= 1; dlt += 2) {
            int v = cur[j] + dlt;
            if (v < 0 || v >= s->vars[p->dv[j]].n_values) continue;
            int cand_sel[SW_OPT_MAX_VARS];
            memcpy(cand_sel, cur, sizeof cand_sel);
            cand_sel[j] = v;
            int seen = 0;
            for (int c = 0; c < k->n && !seen; c++)
                if (!memcmp(k->sel + (size_t)c * nd, cand_sel, (size_t)p->nd * sizeof *cand_sel)) seen = 1;
            for (int c = 0; c < nn && !seen; c++)
                if (!memcmp(cand + (size_t)c * nd, cand_sel, (size_t)p->nd * sizeof *cand_sel)) seen = 1;
            if (!seen) memcpy(cand + (size_t)nn++ * nd, cand_sel, (size_t)p->nd * sizeof *cand_sel);
        }
    return nn;
}

/* Neighbourhood search: from the base design's values (or each set's
 * middle), move to the best of the +-1 neighbours in each set's order
 * until none is better or max_combinations have been run.  0, or -1 out
 * of memory. */
static int neighbourhood(problem *p, sw_opt_result *r, long total, combos *k)
{
    const sw_problem *s = p->s;
    int cap = s->max_combinations, nd = k->nd;
    k->cs = sw__calloc((size_t)cap, sizeof *k->cs);
    k->sel = sw__calloc((size_t)cap * nd, sizeof *k->sel);
    int *cand = sw__calloc((size_t)2 * nd * nd, sizeof *cand);
    if (!k->cs || !k->sel || !cand) {
        free(cand);
        return -1;
    }
    int cur[SW_OPT_MAX_VARS];
    for (int j = 0; j < p->nd; j++) {
        const sw_opt_variable *v = &s->vars[p->dv[j]];
        double bv;
        cur[j] = v->n_values / 2;
        if (sw_design_get(&s->base, v->key, &bv) == SW_OK)
            for (int c = 0; c < v->n_values; c++)
                if (v->values[c] == bv) cur[j] = c;
    }
    memcpy(k->sel, cur, (size_t)p->nd * sizeof *cur);
    run_combos(p, 1, k->sel, 0, k->cs);
    k->n = 1;
    long best_c = 0;
    int moves = 0, lattice_opt = 0;
    while (k->n < cap) {
        int nn = neighbours(p, k, cur, cand);
        if (nn > cap - k->n) nn = cap - k->n;
        if (nn == 0) {
            lattice_opt = 1;
            break;
        }
        memcpy(k->sel + (size_t)k->n * nd, cand, (size_t)nn * nd * sizeof *cand);
        run_combos(p, nn, k->sel + (size_t)k->n * nd, k->n, k->cs + k->n);
        long bc = best_c;
        for (int c = k->n; c < k->n + nn; c++) {
            const combo_ctx *a = &k->cs[c], *b = &k->cs[bc];
            if (a->best >= 0 && (b->best < 0 || sw__opt_rec_better(p, &a->hist[a->best], &b->hist[b->best]))) bc = c;
        }
        k->n += nn;
        int stop;
#pragma omp atomic read
        stop = p->cancel;
        if (bc == best_c) {
            lattice_opt = 1;
            break;
        }
        best_c = bc;
        moves++;
        memcpy(cur, k->sel + (size_t)bc * nd, (size_t)p->nd * sizeof *cur);
        if (stop || p->time_up) break;
    }
    free(cand);
    snprintf(r->discrete, sizeof r->discrete,
             "neighbourhood search (%ld combinations > max_combinations %d): %d run, %d moves, %s", total,
             s->max_combinations, k->n, moves,
             lattice_opt ? "no better neighbour (a local optimum of the lattice, not proven global)"
                         : "stopped at max_combinations");
    return 0;
}

/* The combinations' histories and runs merged in combination order, the
 * counts, and the best record (*bc its combination, *bk its index there;
 * -1: none).  0, or -1 out of memory. */
static int merge(const problem *p, sw_opt_result *r, const combos *k, int *bc, long *bk)
{
    size_t nh = 0;
    int nruns = 0, oom = 0;
    for (int c = 0; c < k->n; c++) {
        nh += k->cs[c].nh;
        nruns += k->cs[c].nruns;
        oom |= k->cs[c].oom;
    }
    if (oom) return -1;
    r->history = sw__malloc((nh > 0 ? nh : 1) * sizeof *r->history);
    r->runs = sw__malloc((size_t)(nruns > 0 ? nruns : 1) * sizeof *r->runs);
    if (!r->history || !r->runs) return -1;
    size_t at = 0;
    *bc = -1;
    *bk = -1;
    for (int c = 0; c < k->n; c++) {
        const combo_ctx *cc = &k->cs[c];
        for (int j = 0; j < cc->nruns; j++) r->runs[r->n_runs++] = cc->runs[j];
        for (size_t j = 0; j < cc->nh; j++) {
            sw_opt_record *rec = &r->history[at];
            *rec = cc->hist[j];
            rec->index = (long)at;
            at++;
            r->evaluations++;
            r->failed += is_failed(rec->status);
            r->infeasible += rec->status == SW_EVAL_INFEASIBLE;
            r->stuck += rec->status == SW_EVAL_STUCK;
        }
        if (cc->best >= 0 && (*bc < 0 || sw__opt_rec_better(p, &cc->hist[cc->best], &k->cs[*bc].hist[*bk]))) {
            *bc = c;
            *bk = cc->best;
        }
    }
    r->n_history = at;
    /* best objective of each run: over the evaluations of its combination */
    for (int j = 0; j < r->n_runs; j++) {
        const combo_ctx *cc = NULL;
        for (int c = 0; c < k->n; c++)
            if (k->cs[c].combo == r->runs[j].combination) cc = &k->cs[c];
        if (cc && cc->best >= 0 && is_feasible(cc->hist[cc->best].status))
            r->runs[j].best_objective = cc->hist[cc->best].objective;
    }
    return 0;
}

/* What ran: the algorithm's text, the constraint handling, the constraints. */
static void describe(const problem *p, sw_opt_result *r)
{
    const sw_problem *s = p->s;
    r->n_constraints = p->ncons;
    memcpy(r->constraints, p->cons, sizeof p->cons);
    if (p->is_auto)
        snprintf(r->algorithm, sizeof r->algorithm, "auto (%d Latin-hypercube samples, then %s)", p->n_samples,
                 s->local_algorithm);
    else
        snprintf(r->algorithm, sizeof r->algorithm, "%s", s->algorithm);
    if (p->local_kind == ALG_IPOPT) snprintf(r->constraint_handling, sizeof r->constraint_handling, "native (ipopt)");
    else
        snprintf(r->constraint_handling, sizeof r->constraint_handling, "%s",
                 sw__opt_nlopt_native(p) ? "native" : "penalty");
}

/* The best record (combination bc, index bk; bc < 0: none), its design and
 * steady states re-evaluated, and the stop reason. */
static void best_of(const problem *p, sw_opt_result *r, const combos *k, int bc, long bk)
{
    const sw_problem *s = p->s;
    if (bc < 0) {
        snprintf(r->stop_reason, sizeof r->stop_reason, "no evaluation was made (%s)",
                 p->cancel ? "stopped by the caller" : p->time_up ? "max_time_s reached" : "budget");
        return;
    }
    const combo_ctx *c = &k->cs[bc];
    r->best = c->hist[bk];
    /* its index in the merged history */
    size_t off = 0;
    for (int j = 0; j < bc; j++) off += k->cs[j].nh;
    r->best.index = (long)(off + (size_t)bk);
    r->found = r->best.status != SW_EVAL_INVALID;
    r->feasible = is_feasible(r->best.status);
    point pt;
    sw__opt_eval_point(p, r->best.x, &pt, &r->best_design, r->best_steady);
    snprintf(r->best_design.name, sizeof r->best_design.name, "%.*s-best", (int)sizeof r->best_design.name - 6,
             s->name);
    char what[400];
    combo_summary(p, c, what, sizeof what);
    const char *reason = "";
    for (int j = 0; j < c->nruns; j++) reason = c->runs[j].stop_reason;
    if (k->n == 1)
        snprintf(r->stop_reason, sizeof r->stop_reason, "%s", reason);
    else
        snprintf(r->stop_reason, sizeof r->stop_reason, "%d combinations; best from %.150s: %.200s", k->n, what,
                 reason);
}

int sw_optimize(sw_opt_result **out, const sw_problem *s, sw_opt_progress_fn progress, void *payload)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_optimize: out is NULL");
    *out = NULL;
    problem *p = NULL;
    int st = sw__opt_prob_new(&p, s);
    if (st) return st;
    p->progress = progress;
    p->payload = payload;
    sw_opt_result *r = sw__calloc(1, sizeof *r);
    if (!r) {
        free(p);
        return sw__seterr(SW_ERR_NOMEM, "out of memory");
    }
    combos k = {NULL, NULL, 0, p->nd > 0 ? p->nd : 1};
    int bc;
    long bk;
    long total = combos_product(s);
    int exhaustive = total <= s->max_combinations;
    r->combinations_total = total > 0x7fffffff ? 0x7fffffff : (int)total;
    p->combos_total = exhaustive ? (int)total : s->max_combinations;
    if ((exhaustive ? enumerate(p, r, total, &k) : neighbourhood(p, r, total, &k)) || merge(p, r, &k, &bc, &bk))
        goto nomem;
    r->combinations_run = k.n;
    describe(p, r);
    best_of(p, r, &k, bc, bk);
    r->wall_time = sw__opt_now() - p->t0;
    /* at the optimum: active bounds, multipliers, sensitivities (sensitivity.c; not in the history) */
    if (!s->no_sensitivities && r->found && sw_opt_sensitivities(&r->sensitivity, s, r)) sw_errclear();
    for (int c = 0; c < k.n; c++) sw__opt_combo_free(&k.cs[c]);
    free(k.cs);
    free(k.sel);
    free(p);
    *out = r;
    return SW_OK;
nomem:
    for (int c = 0; c < k.n; c++) sw__opt_combo_free(&k.cs[c]);
    free(k.cs);
    free(k.sel);
    free(p);
    sw_opt_result_free(r);
    return sw__seterr(SW_ERR_NOMEM, "out of memory in the optimization");
}

void sw_opt_result_free(sw_opt_result *r)
{
    if (!r) return;
    free(r->history);
    free(r->runs);
    sw_opt_sensitivity_free(r->sensitivity);
    free(r);
}
