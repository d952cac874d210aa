/* A discrete combination's history and budget: evaluating batches of
 * points in parallel and appending them in a fixed order, the cache of
 * recent points, the best record so far, the stop (budget, time, caller),
 * the progress callback, and the record of each local run.  A file of its
 * own because it is the bookkeeping every algorithm shares (nlopt.c,
 * ipopt.c, search.c all evaluate through sw__opt_batch), apart from what an
 * evaluation computes (evaluate.c). */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "optimize/internal.h"

static int rank_of(sw_eval_status s)
{
    switch (s) {
    case SW_EVAL_OK:
    case SW_EVAL_STUCK: return 0;
    case SW_EVAL_INFEASIBLE: return 1;
    case SW_EVAL_NO_STEADY: return 2;
    default: return 3;
    }
}

int sw__opt_rec_better(const problem *p, const sw_opt_record *a, const sw_opt_record *b)
{
    int ra = rank_of(a->status), rb = rank_of(b->status);
    if (ra != rb) return ra < rb;
    if (ra == 0) {
        if (a->objective != b->objective) return p->sense < 0 ? a->objective > b->objective : a->objective < b->objective;
        return a->merit < b->merit;
    }
    if (ra == 1) return a->violation < b->violation;
    return 0;
}

void sw__opt_y_to_x(const combo_ctx *c, const double *y, double *x)
{
    const problem *p = c->p;
    memcpy(x, c->xfix, sizeof c->xfix);
    for (int i = 0; i < p->nc; i++) {
        double yi = y[i] < 0 ? 0 : y[i] > 1 ? 1 : y[i];
        double v = p->lo[i] + yi * (p->hi[i] - p->lo[i]);
        if (v < p->lo[i]) v = p->lo[i];
        if (v > p->hi[i]) v = p->hi[i];
        x[p->cv[i]] = v;
    }
}

int sw__opt_check_stop(combo_ctx *c)
{
    problem *p = c->p;
    int cancel, tu;
#pragma omp atomic read
    cancel = p->cancel;
    if (cancel) c->stop = 3;
    if (!c->stop && p->s->max_time > 0 && sw__opt_now() - p->t0 > p->s->max_time) {
#pragma omp atomic write
        p->time_up = 1;
    }
#pragma omp atomic read
    tu = p->time_up;
    if (!c->stop && tu) c->stop = 2;
    if (!c->stop && (long)c->nh >= c->budget) c->stop = 1;
    return c->stop;
}

static void note_progress(problem *p, const sw_opt_record *rec, int predicted)
{
    long n;
#pragma omp atomic capture
    n = ++p->evals;
#pragma omp critical(sw_opt_progress)
    {
        if (!predicted && is_feasible(rec->status) && isfinite(rec->objective) &&
            (isnan(p->best_obj) || (p->sense < 0 ? rec->objective > p->best_obj : rec->objective < p->best_obj)))
            p->best_obj = rec->objective;
        if (p->progress) {
            sw_opt_progress pr = {n, p->best_obj, sw__opt_now() - p->t0, p->combos_done, p->combos_total};
            if (p->progress(&pr, p->payload)) {
#pragma omp atomic write
                p->cancel = 1;
            }
        }
    }
}

/* A recent record of y made the same way (solved: from = -1; predicted
 * from the same centre), or -1. */
static long find_cached(const combo_ctx *c, const double *y, long from)
{
    int nc = c->p->nc;
    /* recent points first: the algorithms ask again for the point they just had */
    for (size_t k = c->nh; k-- > 0 && c->nh - k <= 64;)
        if (c->from[k] == from && !memcmp(c->ys + k * (size_t)(nc > 0 ? nc : 1), y, (size_t)nc * sizeof *y)) return (long)k;
    return -1;
}

static int hist_grow(combo_ctx *c, size_t need)
{
    if (need <= c->cap) return 0;
    size_t cap = c->cap ? c->cap : 64;
    while (cap < need) cap *= 2;
    int nc = c->p->nc > 0 ? c->p->nc : 1;
    sw_opt_record *h = sw__realloc(c->hist, cap * sizeof *h);
    if (!h) return -1;
    c->hist = h;
    double *ys = sw__realloc(c->ys, cap * (size_t)nc * sizeof *ys);
    if (!ys) return -1;
    c->ys = ys;
    long *fr = sw__realloc(c->from, cap * sizeof *fr);
    if (!fr) return -1;
    c->from = fr;
    c->cap = cap;
    return 0;
}

const opt_states *sw__opt_states_of(const combo_ctx *c, long k)
{
    for (int i = 0; c->states && i < OPT_STATES; i++)
        if (c->states[i].index1 == k + 1) return &c->states[i];
    return NULL;
}

/* A slot for the states of the point about to be recorded at history index k. */
static opt_states *states_slot(combo_ctx *c, long k)
{
    if (!c->states && !(c->states = sw__calloc(OPT_STATES, sizeof *c->states))) return NULL;
    opt_states *s = &c->states[c->states_next];
    c->states_next = (c->states_next + 1) % OPT_STATES;
    s->index1 = k + 1;
    return s;
}

/* sw__opt_batch; from >= 0: every point predicted from lin, the centre of
 * that index (records marked); lin NULL only when every point is a cached
 * prediction from it (sw__opt_cached_all). */
static void batch_run(combo_ctx *c, int n, const double *ys, sw_opt_stage stage, long *idx, const sw__steady_lin *lin,
                      long from)
{
    problem *p = c->p;
    int nc = p->nc;
    int *todo = sw__malloc((size_t)(n > 0 ? n : 1) * sizeof *todo);
    point *pts = sw__malloc((size_t)(n > 0 ? n : 1) * sizeof *pts);
    if (!todo || !pts || hist_grow(c, c->nh + (size_t)n)) {
        free(todo);
        free(pts);
        c->oom = 1;
        c->stop = 3;
        for (int j = 0; j < n; j++) idx[j] = -1;
        return;
    }
    int ntodo = 0;
    sw__opt_check_stop(c);
    long room = c->budget - (long)c->nh;
    for (int j = 0; j < n; j++) {
        /* predictions never take a solved point's record (a central
         * difference of one of each is only first-order accurate), nor one
         * predicted from another centre */
        idx[j] = find_cached(c, ys + (size_t)j * nc, from);
        /* the same point twice in one batch: evaluate it once */
        for (int i = 0; idx[j] < 0 && i < j; i++)
            if (idx[i] <= -2 && !memcmp(ys + (size_t)i * nc, ys + (size_t)j * nc, (size_t)nc * sizeof *ys)) idx[j] = idx[i];
        if (idx[j] >= 0 || idx[j] <= -2) continue;
        if (c->stop || ntodo >= room) {
            if (!c->stop) c->stop = 1;
            idx[j] = -1;
            continue;
        }
        idx[j] = -2 - ntodo;
        todo[ntodo++] = j;
    }
    /* a point evaluated alone keeps its states (a stencil's centre, values.c) */
    opt_states *keep = ntodo == 1 && !lin ? states_slot(c, (long)c->nh) : NULL;
#pragma omp parallel for num_threads(p->nthreads) schedule(dynamic, 1) if (ntodo > 1 && !omp_in_parallel())
    for (int t = 0; t < ntodo; t++) {
        double x[SW_OPT_MAX_VARS];
        sw__opt_y_to_x(c, ys + (size_t)todo[t] * nc, x);
        if (lin) sw__opt_eval_point_from(p, x, &pts[t], lin);
        else if (keep) sw__opt_eval_point(p, x, &pts[t], &keep->d, keep->rs);
        else sw__opt_eval_point(p, x, &pts[t], NULL, NULL);
    }
    for (int t = 0; t < ntodo; t++)
        if (pts[t].oom) c->oom = 1; /* recorded as failed points, and the run stops with SW_ERR_NOMEM */
    long base = (long)c->nh;
    for (int t = 0; t < ntodo; t++) {
        sw_opt_record *r = &c->hist[c->nh];
        *r = pts[t].rec;
        r->merit = sw__opt_merit(p, &pts[t], c->penalty_mode);
        r->stage = stage;
        r->combination = c->combo;
        r->index = (long)c->nh;
        if (nc > 0) memcpy(c->ys + c->nh * (size_t)nc, ys + (size_t)todo[t] * nc, (size_t)nc * sizeof *ys);
        c->from[c->nh] = lin ? from : -1; /* lin NULL: solved (the caller's guarantee did not hold) */
        if (!lin && (c->best < 0 || sw__opt_rec_better(p, r, &c->hist[c->best]))) c->best = (long)c->nh;
        c->nh++;
        note_progress(p, r, lin != NULL);
    }
    for (int j = 0; j < n; j++)
        if (idx[j] <= -2) idx[j] = base + (-2 - idx[j]);
    free(todo);
    free(pts);
}

void sw__opt_batch(combo_ctx *c, int n, const double *ys, sw_opt_stage stage, long *idx)
{
    batch_run(c, n, ys, stage, idx, NULL, -1);
}

int sw__opt_cached_all(const combo_ctx *c, int n, const double *ys, long centre)
{
    for (int j = 0; j < n; j++)
        if (find_cached(c, ys + (size_t)j * c->p->nc, centre) < 0) return 0;
    return 1;
}

void sw__opt_batch_from(combo_ctx *c, int n, const double *ys, sw_opt_stage stage, long *idx, const sw__steady_lin *lin,
                        long centre)
{
    batch_run(c, n, ys, stage, idx, lin, centre);
}

long sw__opt_eval1(combo_ctx *c, const double *y, sw_opt_stage stage)
{
    long k;
    sw__opt_batch(c, 1, y, stage, &k);
    return k;
}

/* ---- the runs' records ------------------------------------------------------------ */

void sw__opt_add_run(combo_ctx *c, int start, long evals, const char *reason)
{
    if (c->nruns == c->runs_cap) {
        int cap2 = c->runs_cap ? 2 * c->runs_cap : 4;
        sw_opt_run *r = sw__realloc(c->runs, (size_t)cap2 * sizeof *r);
        if (!r) {
            c->oom = 1;
            return;
        }
        c->runs = r;
        c->runs_cap = cap2;
    }
    sw_opt_run *r = &c->runs[c->nruns++];
    memset(r, 0, sizeof *r);
    r->combination = c->combo;
    r->start = start;
    r->evaluations = evals;
    r->best_objective = NAN;
    snprintf(r->stop_reason, sizeof r->stop_reason, "%s", reason);
}

const char *sw__opt_stop_text(int stop)
{
    switch (stop) {
    case 1: return "max_evaluations reached";
    case 2: return "max_time_s reached";
    case 3: return "stopped by the caller";
    default: return NULL;
    }
}

void sw__opt_combo_free(combo_ctx *c)
{
    free(c->hist);
    free(c->ys);
    free(c->runs);
    free(c->from);
    free(c->states);
    memset(c, 0, sizeof *c);
}
