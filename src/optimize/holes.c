/* The hole set of the head anchor for several terrains (issue 16;
 * include/sidewind/holes.h, docs/holes.md): each terrain's best speed over
 * its motor range on a grid of slopes (in parallel), exact enumeration of
 * the k-subsets of the grid's non-dominated slopes, a coordinate-wise
 * golden-section refinement of the winner, the same for k + 1 holes, and
 * the answer re-evaluated on the design that will be printed (its own
 * anchor ring and mass).  A file of its own: a discrete-continuous problem
 * beside sw_optimize's continuous one, sharing only the steady solver.
 * The problem's defaults, checks and file are holes_file.c's, the outputs
 * holes_output.c's. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <omp.h>

#include "base/internal.h"
#include "model/hood.h"
#include "sidewind/holes.h"
#include "sidewind/parts.h"

#define DEG (SW_PI / 180.0)
#define TOP 32 /* best subsets kept, for the buildability check (48 ms each) */

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* ---- the problem's slopes (its defaults and checks: holes_file.c) ---------- */

/* The span rule of the hood (src/parts/geometry.c, anchor.hole_span): the
 * pin holes' lugs above and below must not meet, span <= pi - 4 margin. */
static double span_limit_deg(const sw_design *d)
{
    sw__hood h;
    sw__hood_init(&h, d);
    return (SW_PI - 4 * h.hood_margin) / DEG;
}

/* The smallest angle between two holes that lets both sit in one row of
 * the hood's pins (src/model/hood.c, hole_rows: a lug wall between two
 * holes at the hood's mid radius), deg; closer holes go into further rows.
 * Each row lengthens the hood and shortens the tail journal's bearing
 * (tail.journal_engage fails with three rows on the paper's robot), and
 * checking a set's 36 margins takes 48 ms, too slow for millions of
 * subsets: the enumeration assigns rows as hole_rows does (first fit, in
 * ascending order) and admits sets of at most max_rows() rows; the winner
 * is then checked with sw_parts_margins.  The mid radius of a single
 * hole's hood (span 0) is the smallest any set has, so the angle is
 * conservative. */
static double gap_deg(const sw_design *d)
{
    sw_design one = *d;
    one.n_slope_holes = 1;
    one.slope_holes[0] = 0;
    one.slope = 0;
    sw__hood h;
    sw__hood_init(&h, &one);
    sw__hood_face(&h);
    sw__hood_size(&h);
    double rm = 0.5 * (h.R_hin + h.R_a), need = 2 * h.hole_r + h.lug_wall;
    if (!(rm > 0.5 * need)) return 180.0;
    return 2 * asin(need / (2 * rm)) / DEG + 1e-6;
}

/* Rows the first-fit assignment gives ascending holes h[0..k) (deg). */
static int rows_of(const double *h, int k, double gap)
{
    int row[SW_MAX_SLOPE_HOLES], rows = 0;
    for (int i = 0; i < k; i++) {
        int r = 0;
        for (;; r++) {
            int ok = 1;
            for (int j = 0; j < i && ok; j++)
                if (row[j] == r && h[i] - h[j] < gap) ok = 0;
            if (ok) break;
        }
        row[i] = r;
        if (r + 1 > rows) rows = r + 1;
    }
    return rows;
}

/* The most rows of pins the design's parts allow: sets of R holes 0.5 deg
 * apart (R rows, the shortest span) checked with sw_parts_margins, R = 1
 * up to `most`; at least 1 (an unbuildable base is flagged at the end). */
static int buildable_holes(const sw_design *d, const double *h, int k);
static int max_rows(const sw_design *d, int most)
{
    int r = 1;
    for (int R = 2; R <= most; R++) {
        double h[SW_MAX_SLOPE_HOLES];
        for (int i = 0; i < R; i++) h[i] = 0.5 * i;
        if (!buildable_holes(d, h, R)) break;
        r = R;
    }
    return r;
}

void sw_holes_slope_range(const sw_design *d, double *lo_deg, double *hi_deg)
{
    /* anchor.slope_deg is in [0, 90): the last hole a grid may hold stays
     * short of 90 by a hundredth of a degree */
    *lo_deg = 0.0;
    *hi_deg = fmin(89.99, span_limit_deg(d));
}

void sw_holes_result_free(sw_holes_result *r)
{
    if (!r) return;
    free(r->grid_deg);
    free(r->V);
    free(r->V_rps);
    free(r);
}

/* ---- one terrain's best speed at one slope ------------------------------------ */

typedef struct run {
    const sw_holes_problem *p;
    sw_design grid_design; /* base; mass_g: auto weighed with one hole */
    double w[SW_HOLES_MAX_TERRAINS];
    long evals, untrusted;
    double t0, gap; /* gap: gap_deg() */
    int max_rows;   /* max_rows() */
    sw_holes_progress_fn progress;
    void *payload;
    int stop;
} run;

/* The steady speed (mm/s) of d on terrain t; -1 where the model is not to
 * be trusted (no steady state, faster than the no-slip wave, more torque
 * than the motor's line gives): such points are never chosen, as
 * sw_optimize's implicit constraints refuse them.  Stuck: 0. */
static double speed_at(run *R, const sw_design *d, int t, int *stuck)
{
    sw_steady_result r;
    int st = sw_steady_solve(&r, d, &R->p->terrains[t], &R->p->model);
#pragma omp atomic update
    R->evals++;
    *stuck = 0;
    if (st != SW_OK) return -1;
    if (r.stuck) {
        *stuck = 1;
        return 0;
    }
    if (r.exceeds_wave_bound || (isfinite(r.torque_margin) && r.torque_margin < 0)) return -1;
    return r.speed * 1e3;
}

/* V_t(theta): the best speed over the terrain's motor range (the design's
 * speed when it has none), in *rps the motor speed that gives it; alone:
 * on the anchor with this one hole (the grid), else with base's holes.  A coarse
 * grid of the range, then golden section in the bracket of its best sample
 * (the speed is smooth in the motor speed away from the wave bound; the
 * coarse grid guards against the edge where it drops to -1). */
static double best_speed(run *R, const sw_design *base, int t, double theta_deg, double *rps, int *stuck, int alone)
{
    const sw_holes_problem *p = R->p;
    sw_design d = *base;
    d.slope = theta_deg * DEG;
    if (alone) { /* the anchor with this hole alone: its own ring */
        d.n_slope_holes = 1;
        d.slope_holes[0] = d.slope;
    }
    double a = p->rps_min[t], b = p->rps_max[t];
    if (isnan(a) || a == b) {
        if (!isnan(a)) d.motor_rps = a;
        *rps = d.motor_rps;
        double v = speed_at(R, &d, t, stuck);
        if (v < 0) {
#pragma omp atomic update
            R->untrusted++;
        }
        return v;
    }
    int n = p->rps_samples, bi = -1, bstuck = 0;
    double bv = -INFINITY, h = (b - a) / (n - 1);
    for (int i = 0; i < n; i++) {
        d.motor_rps = a + i * h;
        int s;
        double v = speed_at(R, &d, t, &s);
        if (v > bv) bv = v, bi = i, bstuck = s;
    }
    double bx = a + bi * h;
    if (bv > 0 && p->rps_iterations > 0) {
        const double g = 0.5 * (sqrt(5.0) - 1);
        double lo = fmax(a, bx - h), hi = fmin(b, bx + h);
        double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
        int s1, s2;
        d.motor_rps = x1;
        double f1 = speed_at(R, &d, t, &s1);
        d.motor_rps = x2;
        double f2 = speed_at(R, &d, t, &s2);
        for (int it = 0; it < p->rps_iterations; it++) {
            if (f1 >= f2) { /* ties to the slower motor */
                hi = x2, x2 = x1, f2 = f1, s2 = s1;
                x1 = hi - g * (hi - lo);
                d.motor_rps = x1;
                f1 = speed_at(R, &d, t, &s1);
            } else {
                lo = x1, x1 = x2, f1 = f2, s1 = s2;
                x2 = lo + g * (hi - lo);
                d.motor_rps = x2;
                f2 = speed_at(R, &d, t, &s2);
            }
        }
        if (f1 > bv) bv = f1, bx = x1, bstuck = s1;
        if (f2 > bv) bv = f2, bx = x2, bstuck = s2;
    }
    if (bv < 0) {
#pragma omp atomic update
        R->untrusted++;
    }
    *rps = bx;
    *stuck = bstuck;
    return bv;
}

static int report(run *R, const char *stage, long done, long total)
{
    if (!R->progress || R->stop) return R->stop;
    sw_holes_progress pr = {stage, done, total, R->evals, now() - R->t0};
    if (R->progress(&pr, R->payload)) R->stop = 1;
    return R->stop;
}

static int nthreads(const sw_holes_problem *p) { return p->threads > 0 ? p->threads : omp_get_max_threads(); }

/* The grid: V[t n + i] (untrusted points count 0: a hole there is no use
 * on that terrain), each on the anchor with that hole alone: the ring the
 * hood gives one hole (exact for k = 1; a set's holes widen the hood a
 * little, which eval_set sees: every set is re-evaluated on its own ring
 * before it is refined and reported). */
static int make_grid(run *R, sw_holes_result *res, double lo, double hi)
{
    const sw_holes_problem *p = R->p;
    int n = (int)floor((hi - lo) / p->step_deg + 1e-9) + 1, T = p->n_terrains;
    res->n_grid = n;
    res->grid_deg = sw__malloc(sizeof(double) * (size_t)n);
    res->V = sw__malloc(sizeof(double) * (size_t)(n * T));
    res->V_rps = sw__malloc(sizeof(double) * (size_t)(n * T));
    if (!res->grid_deg || !res->V || !res->V_rps) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    for (int i = 0; i < n; i++) res->grid_deg[i] = lo + i * p->step_deg;
    long done = 0;
#pragma omp parallel for num_threads(nthreads(p)) schedule(dynamic, 1)
    for (int j = 0; j < n * T; j++) {
        int t = j / n, i = j % n, stuck;
        double rps;
        double v = R->stop ? 0 : best_speed(R, &R->grid_design, t, res->grid_deg[i], &rps, &stuck, 1);
        res->V[j] = v > 0 ? v : 0;
        res->V_rps[j] = rps;
#pragma omp critical(sw_holes_progress)
        report(R, "grid", ++done, (long)n * T);
    }
    return R->stop ? sw__seterr(SW_ERR_INVALID, "stopped by the caller") : SW_OK;
}

/* ---- enumeration ---------------------------------------------------------------- */

typedef struct subset {
    double f;
    int idx[SW_MAX_SLOPE_HOLES];
} subset;

static double set_objective(const sw_holes_problem *p, const double *w, const double *best)
{
    double f = p->objective == SW_HOLES_WORST ? INFINITY : 0;
    for (int t = 0; t < p->n_terrains; t++)
        f = p->objective == SW_HOLES_WORST ? fmin(f, best[t]) : f + w[t] * best[t];
    return f;
}

/* a before b: the larger objective; ties to the narrower span (holes no
 * terrain needs then sit next to the used ones: the hood, and with it the
 * anchor ring, grows least), then to the lower angles (the order then does
 * not depend on how the threads shared the work) */
static int before(const subset *a, const subset *b, int kk)
{
    if (a->f != b->f) return a->f > b->f;
    int sa = a->idx[kk - 1] - a->idx[0], sb = b->idx[kk - 1] - b->idx[0];
    if (sa != sb) return sa < sb;
    for (int i = 0; i < kk; i++)
        if (a->idx[i] != b->idx[i]) return a->idx[i] < b->idx[i];
    return 0;
}

static void top_insert(subset *top, int *ntop, const subset *s, int kk)
{
    int n = *ntop, at = n;
    while (at > 0 && before(s, &top[at - 1], kk)) at--;
    if (at >= TOP) return;
    if (n < TOP) n++;
    for (int i = n - 1; i > at; i--) top[i] = top[i - 1];
    top[at] = *s;
    *ntop = n;
}

/* Every kk-subset of the candidates c[0..nc) (ascending grid indices) whose
 * span the hood allows, by depth-first recursion carrying each terrain's
 * best speed so far; the best TOP into top. */
typedef struct enum_ctx {
    const sw_holes_problem *p;
    const double *w, *V;
    const int *c;
    int nc, n, kk;
    double span;
    const double *grid;
    double gap;
    int max_rows;
    int row[SW_MAX_SLOPE_HOLES]; /* the row of each hole so far */
    const double *suf;           /* suf[t (nc + 1) + j]: max of V_t over candidates j.. */
    subset *top;
    int ntop;
    long count;
} enum_ctx;

static void enum_rec(enum_ctx *e, int depth, int from, int *idx, const double *best)
{
    int T = e->p->n_terrains;
    for (int j = from; j <= e->nc - (e->kk - depth); j++) {
        int g = e->c[j];
        if (depth > 0 && e->grid[g] - e->grid[e->c[idx[0]]] > e->span + 1e-9) break;
        int r = 0; /* its row, first fit as hole_rows() */
        for (;; r++) {
            int ok = 1;
            for (int i = 0; i < depth && ok; i++)
                if (e->row[i] == r && e->grid[g] - e->grid[e->c[idx[i]]] < e->gap) ok = 0;
            if (ok) break;
        }
        if (r + 1 > e->max_rows) continue;
        double b[SW_HOLES_MAX_TERRAINS];
        for (int t = 0; t < T; t++) b[t] = fmax(best[t], e->V[t * e->n + g]);
        idx[depth] = j;
        e->row[depth] = r;
        if (depth + 1 < e->kk) {
            /* bound: the rest at best adds each terrain's best speed to its
             * right; a completion that can at best tie with the last kept
             * set is dropped too when its span cannot be narrower (the
             * order of before(); later sets lose equal spans) */
            if (e->ntop == TOP) {
                double u[SW_HOLES_MAX_TERRAINS];
                for (int t = 0; t < T; t++) u[t] = fmax(b[t], e->suf[t * (e->nc + 1) + j + 1]);
                double ub = set_objective(e->p, e->w, u);
                const subset *w = &e->top[TOP - 1];
                int span_min = g - e->c[idx[0]] + (e->kk - depth - 1), span_w = w->idx[e->kk - 1] - w->idx[0];
                if (ub < w->f || (ub == w->f && span_min >= span_w)) continue;
            }
            enum_rec(e, depth + 1, j + 1, idx, b);
            continue;
        }
        e->count++;
        subset s;
        s.f = set_objective(e->p, e->w, b);
        if (e->ntop == TOP && s.f < e->top[TOP - 1].f) continue;
        for (int i = 0; i < e->kk; i++) s.idx[i] = e->c[idx[i]];
        top_insert(e->top, &e->ntop, &s, e->kk);
    }
}

/* Slopes no other slope beats or equals on every terrain (a dominated one
 * can be swapped for its dominator without loss, so the optimum over the
 * candidates is the optimum over the grid while the hood's span rule does
 * not bind, which the caller checks).  Among equal columns the first. */
static int candidates(const sw_holes_result *res, int T, int *c)
{
    int n = res->n_grid, nc = 0;
    for (int i = 0; i < n; i++) {
        int dominated = 0;
        for (int j = 0; j < n && !dominated; j++) {
            if (j == i) continue;
            int ge = 1, gt = 0;
            for (int t = 0; t < T && ge; t++) {
                double a = res->V[t * n + j], b = res->V[t * n + i];
                if (a < b) ge = 0;
                if (a > b) gt = 1;
            }
            if (ge && (gt || j < i)) dominated = 1;
        }
        if (!dominated) c[nc++] = i;
    }
    return nc;
}

static void enumerate(run *R, sw_holes_result *res, const int *cand, int nc, int kk, double span, subset *top, int *ntop)
{
    const sw_holes_problem *p = R->p;
    int T = p->n_terrains;
    *ntop = 0;
    if (nc < kk) return; /* fewer slopes than holes: no set */
    /* each terrain's best speed right of each candidate (the bound) */
    double *suf = sw__malloc(sizeof(double) * (size_t)(T * (nc + 1)));
    if (!suf) return;
    for (int t = 0; t < T; t++) {
        suf[t * (nc + 1) + nc] = 0;
        for (int j = nc - 1; j >= 0; j--)
            suf[t * (nc + 1) + j] = fmax(suf[t * (nc + 1) + j + 1], res->V[t * res->n_grid + cand[j]]);
    }
    /* the first hole's index splits the work between threads */
    subset tops[64][TOP];
    int nt = nthreads(p) > 64 ? 64 : nthreads(p), ntops[64] = {0};
    long counts[64] = {0};
#pragma omp parallel num_threads(nt)
    {
        int me = omp_get_thread_num();
        enum_ctx e = {.p = p, .w = R->w, .V = res->V, .c = cand, .nc = nc, .n = res->n_grid, .kk = kk, .span = span,
                      .grid = res->grid_deg, .gap = R->gap, .max_rows = R->max_rows, .suf = suf, .top = tops[me]};
#pragma omp for schedule(dynamic, 1)
        for (int j = 0; j <= nc - kk; j++) {
            int idx[SW_MAX_SLOPE_HOLES];
            double b[SW_HOLES_MAX_TERRAINS];
            for (int t = 0; t < T; t++) b[t] = 0;
            idx[0] = j;
            e.row[0] = 0;
            for (int t = 0; t < T; t++) b[t] = res->V[t * res->n_grid + cand[j]];
            if (kk == 1) {
                subset s;
                s.f = set_objective(p, R->w, b);
                s.idx[0] = cand[j];
                e.count++;
                top_insert(e.top, &e.ntop, &s, kk);
            } else {
                enum_rec(&e, 1, j + 1, idx, b);
            }
        }
        ntops[me] = e.ntop;
        counts[me] = e.count;
    }
    for (int m = 0; m < nt; m++) {
        res->subsets += counts[m];
        for (int i = 0; i < ntops[m]; i++) top_insert(top, ntop, &tops[m][i], kk);
    }
    free(suf);
}

/* ---- a set of continuous angles --------------------------------------------------- */

/* V at every hole of the set (parallel over holes and terrains), each
 * terrain's pick and the objective. */
typedef double hole_speeds[SW_HOLES_MAX_TERRAINS][SW_MAX_SLOPE_HOLES];

/* mass_g: auto: the design with these holes weighed (12 ms; the speed at a
 * hole on the wave bound's edge is sensitive to a gram) */
static void own_mass(const run *R, sw_design *d)
{
    if (!R->p->base.mass_auto) return;
    d->mass_auto = 1;
    if (sw_parts_resolve_mass(d, NULL) != SW_OK) d->mass = R->grid_design.mass; /* keeps the grid's */
    d->mass_auto = 0;
}

static double eval_set(run *R, sw_holes_set *s, hole_speeds V)
{
    const sw_holes_problem *p = R->p;
    int T = p->n_terrains, k = s->k;
    double rps[SW_HOLES_MAX_TERRAINS][SW_MAX_SLOPE_HOLES];
    int stk[SW_HOLES_MAX_TERRAINS][SW_MAX_SLOPE_HOLES];
    sw_design own = R->grid_design; /* the set's own anchor ring and, for mass_g: auto, mass */
    own.n_slope_holes = k;
    for (int i = 0; i < k; i++) own.slope_holes[i] = s->holes_deg[i] * DEG;
    own_mass(R, &own);
#pragma omp parallel for num_threads(nthreads(p)) schedule(dynamic, 1) collapse(2)
    for (int t = 0; t < T; t++)
        for (int i = 0; i < k; i++) V[t][i] = best_speed(R, &own, t, s->holes_deg[i], &rps[t][i], &stk[t][i], 0);
    double best[SW_HOLES_MAX_TERRAINS];
    for (int t = 0; t < T; t++) {
        int bi = 0;
        for (int i = 1; i < k; i++)
            if (V[t][i] > V[t][bi]) bi = i;
        sw_holes_pick *pk = &s->pick[t];
        pk->hole = bi;
        pk->slope_deg = s->holes_deg[bi];
        pk->motor_rps = rps[t][bi];
        pk->speed_mm_s = V[t][bi] > 0 ? V[t][bi] : 0;
        pk->stuck = V[t][bi] <= 0 ? stk[t][bi] : 0;
        best[t] = pk->speed_mm_s;
    }
    s->objective = set_objective(p, R->w, best);
    return s->objective;
}

/* The objective with hole i moved to theta (the other holes' speeds V as
 * eval_set left them, the moved hole's solved). */
static double moved(run *R, const sw_holes_set *s, hole_speeds V, int i, double theta)
{
    const sw_holes_problem *p = R->p;
    int T = p->n_terrains;
    double best[SW_HOLES_MAX_TERRAINS], v[SW_HOLES_MAX_TERRAINS], h[SW_MAX_SLOPE_HOLES];
    sw_design own = R->grid_design; /* the moved set's own anchor ring */
    own.n_slope_holes = s->k;
    for (int j = 0; j < s->k; j++) own.slope_holes[j] = (h[j] = j == i ? theta : s->holes_deg[j]) * DEG;
    if (rows_of(h, s->k, R->gap) > R->max_rows) return -INFINITY; /* more rows of pins than the parts allow */
    own_mass(R, &own);
#pragma omp parallel for num_threads(nthreads(p)) schedule(dynamic, 1)
    for (int t = 0; t < T; t++) {
        double rps;
        int stuck;
        v[t] = best_speed(R, &own, t, theta, &rps, &stuck, 0);
    }
    for (int t = 0; t < T; t++) {
        /* the terrain's best among the other holes: its pick unless the pick is hole i */
        double other = 0;
        for (int j = 0; j < s->k; j++)
            if (j != i) other = fmax(other, V[t][j]);
        best[t] = fmax(other, v[t] > 0 ? v[t] : 0);
    }
    return set_objective(p, R->w, best);
}

/* Coordinate-wise golden section of each hole within a grid step either
 * side (the grid's best subset brackets the continuous optimum to a step
 * when V is unimodal there), never crossing a neighbour; a move is kept
 * only when the whole set, re-evaluated, is better. */
static void refine(run *R, sw_holes_set *s, hole_speeds V, double lo, double hi)
{
    const sw_holes_problem *p = R->p;
    const double g = 0.5 * (sqrt(5.0) - 1), sep = 0.01;
    for (int i = 0; i < s->k && !R->stop; i++) {
        double a = fmax(lo, s->holes_deg[i] - p->step_deg), b = fmin(hi, s->holes_deg[i] + p->step_deg);
        if (i > 0) a = fmax(a, s->holes_deg[i - 1] + sep);
        if (i + 1 < s->k) b = fmin(b, s->holes_deg[i + 1] - sep);
        int used = 0; /* a hole no terrain picks stays: moving it within a step cannot beat the picked ones' */
        for (int t = 0; t < p->n_terrains; t++) used |= s->pick[t].hole == i;
        if (!used || !(b > a)) continue;
        double x1 = b - g * (b - a), x2 = a + g * (b - a);
        double f1 = moved(R, s, V, i, x1), f2 = moved(R, s, V, i, x2);
        while (b - a > 0.01) {
            if (f1 >= f2) {
                b = x2, x2 = x1, f2 = f1;
                x1 = b - g * (b - a);
                f1 = moved(R, s, V, i, x1);
            } else {
                a = x1, x1 = x2, f1 = f2;
                x2 = a + g * (b - a);
                f2 = moved(R, s, V, i, x2);
            }
        }
        double x = f1 >= f2 ? x1 : x2, f = fmax(f1, f2);
        x = round(x * 1000) / 1000; /* a printable angle: 0.001 deg */
        if (!(f > s->objective)) continue;
        sw_holes_set t = *s;
        t.holes_deg[i] = x;
        hole_speeds Vt;
        if (rows_of(t.holes_deg, t.k, R->gap) <= R->max_rows && eval_set(R, &t, Vt) > s->objective) {
            *s = t;
            memcpy(V, Vt, sizeof Vt);
        }
        report(R, "refine", i + 1, s->k);
    }
}

/* ---- the design to print ------------------------------------------------------------ */

static void design_with(sw_design *d, const sw_design *base, const sw_holes_set *s, int slope_hole)
{
    *d = *base;
    d->n_slope_holes = s->k;
    for (int i = 0; i < s->k; i++) d->slope_holes[i] = s->holes_deg[i] * DEG;
    d->slope = d->slope_holes[slope_hole];
}

/* All of sw_parts_margins hold for the holes h[0..k) (deg, ascending). */
static int buildable_holes(const sw_design *base, const double *h, int k)
{
    sw_design d = *base;
    d.n_slope_holes = k;
    for (int i = 0; i < k; i++) d.slope_holes[i] = h[i] * DEG;
    d.slope = d.slope_holes[0];
    sw_parts_margin m[96];
    size_t n = 0;
    int failed = -1;
    int st = sw_parts_margins(&d, m, sizeof m / sizeof m[0], &n, &failed);
    return st == SW_OK && failed < 0;
}

/* All of sw_parts_margins hold for the set (first failing name into why). */
static int buildable(const sw_design *base, const sw_holes_set *s, char *why, size_t cap)
{
    sw_design d;
    design_with(&d, base, s, 0);
    sw_parts_margin m[96];
    size_t n = 0;
    int failed = -1;
    int st = sw_parts_margins(&d, m, sizeof m / sizeof m[0], &n, &failed);
    if (why) snprintf(why, cap, "%s", st ? "the design is invalid" : failed >= 0 ? m[failed].name : "");
    return st == SW_OK && failed < 0;
}

static void set_from(sw_holes_set *s, const subset *b, int kk, const sw_holes_result *res)
{
    memset(s, 0, sizeof *s);
    s->k = kk;
    for (int i = 0; i < kk; i++) s->holes_deg[i] = res->grid_deg[b->idx[i]];
    s->objective_grid = b->f;
}

/* One pass: the best buildable grid subset of kk holes, refined. */
static int solve_k(run *R, sw_holes_result *res, const int *cand, int nc, int kk, double span, double lo, double hi,
                   sw_holes_set *out)
{
    subset top[TOP];
    int ntop = 0;
    double t0 = now();
    enumerate(R, res, cand, nc, kk, span, top, &ntop);
    res->time_enumerate += now() - t0;
    if (report(R, "enumerate", kk, kk)) return sw__seterr(SW_ERR_INVALID, "stopped by the caller");
    if (ntop == 0)
        return sw__seterr(SW_ERR_RANGE, "no set of %d holes fits the slope range [%g, %g] deg in %d rows of pins "
                                        "(holes closer than %.3g deg share no row): widen the range",
                          kk, lo, hi, R->max_rows, R->gap);
    int chosen = 0;
    for (int i = 0; i < ntop; i++) {
        sw_holes_set s;
        set_from(&s, &top[i], kk, res);
        if (buildable(&R->grid_design, &s, NULL, 0)) {
            chosen = i;
            break;
        }
        res->sets_skipped++;
        chosen = i + 1 < ntop ? i + 1 : 0; /* none buildable among the best: the best, flagged later */
    }
    set_from(out, &top[chosen], kk, res);
    t0 = now();
    hole_speeds V;
    eval_set(R, out, V);
    if (R->p->refine) refine(R, out, V, lo, hi);
    res->time_refine += now() - t0;
    return R->stop ? sw__seterr(SW_ERR_INVALID, "stopped by the caller") : SW_OK;
}

/* The answer on the design to print: its own ring and, for mass_g: auto,
 * its own mass; slope in the hole of the heaviest terrain. */
static int check_built(run *R, sw_holes_result *res)
{
    const sw_holes_problem *p = R->p;
    int T = p->n_terrains, heavy = 0;
    for (int t = 1; t < T; t++)
        if (p->weights[t] > p->weights[heavy]) heavy = t;
    design_with(&res->design, &p->base, &res->best, res->best.pick[heavy].hole);
    res->buildable = buildable(&res->design, &res->best, res->margin_failed, sizeof res->margin_failed);
    sw_design weighed = res->design;
    if (weighed.mass_auto) {
        int st = sw_parts_resolve_mass(&weighed, NULL);
        if (st) return st;
    }
    res->mass_built_g = weighed.mass * 1e3;
    double best[SW_HOLES_MAX_TERRAINS];
#pragma omp parallel for num_threads(nthreads(p)) schedule(dynamic, 1)
    for (int t = 0; t < T; t++) {
        sw_design d = weighed;
        d.slope = res->best.pick[t].slope_deg * DEG;
        d.motor_rps = res->best.pick[t].motor_rps;
        int stuck;
        double v = speed_at(R, &d, t, &stuck);
        best[t] = v > 0 ? v : 0;
    }
    for (int t = 0; t < T; t++) res->speed_built_mm_s[t] = best[t];
    res->objective_built = set_objective(p, R->w, best);
    return SW_OK;
}

int sw_holes_solve(sw_holes_result **out, const sw_holes_problem *p, sw_holes_progress_fn progress, void *payload)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_holes_solve: out is NULL");
    *out = NULL;
    int st = sw_holes_problem_validate(p);
    if (st) return st;
    if (p->k + 1 > SW_MAX_SLOPE_HOLES) return sw__seterr(SW_ERR_RANGE, "k = %d: at most %d", p->k, SW_MAX_SLOPE_HOLES - 1);
    sw_holes_result *res = sw__calloc(1, sizeof *res);
    run *R = sw__calloc(1, sizeof *R);
    int *cand = NULL;
    if (!res || !R) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory");
        goto cleanup;
    }
    R->p = p;
    R->t0 = now();
    R->gap = gap_deg(&p->base);
    res->gap_deg = R->gap;
    R->max_rows = max_rows(&p->base, p->k + 1);
    res->max_rows = R->max_rows;
    R->progress = progress;
    R->payload = payload;
    sw__normalize_weights(p->weights, p->n_terrains, R->w);
    /* the grid's design: the base's ring (its own holes) and mass (weighed
     * once with them); the answer is re-evaluated on its own (check_built) */
    double lo, hi;
    sw_holes_slope_range(&p->base, &lo, &hi);
    if (!isnan(p->slope_min_deg)) lo = p->slope_min_deg;
    if (!isnan(p->slope_max_deg)) hi = p->slope_max_deg;
    R->grid_design = p->base;
    if (R->grid_design.mass_auto) { /* weighed with one hole mid-range, as the grid's anchors have one */
        sw_design one = p->base;
        one.n_slope_holes = 1;
        one.slope_holes[0] = one.slope = 0.5 * (lo + hi) * DEG;
        if ((st = sw_parts_resolve_mass(&one, NULL))) goto cleanup;
        R->grid_design.mass = one.mass;
        R->grid_design.mass_auto = 0;
    }
    res->mass_grid_g = R->grid_design.mass * 1e3;
    double span = span_limit_deg(&p->base);
    if ((st = make_grid(R, res, lo, hi))) goto cleanup;
    res->time_grid = now() - R->t0;
    cand = sw__malloc(sizeof(int) * (size_t)res->n_grid);
    if (!cand) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory");
        goto cleanup;
    }
    if (res->n_grid < p->k) {
        st = sw__seterr(SW_ERR_RANGE, "the slope grid has %d points, fewer than k = %d holes: a smaller step",
                        res->n_grid, p->k);
        goto cleanup;
    }
    /* every grid slope is a candidate: with the spacing rule a slope another
     * dominates may be the one that fits (candidates() is exact only
     * without it; its count is reported) */
    int nc = res->n_grid;
    for (int i = 0; i < nc; i++) cand[i] = i;
    int nd = candidates(res, p->n_terrains, cand);
    for (int i = 0; i < nc; i++) cand[i] = i;
    res->n_candidates = nd;
    if ((st = solve_k(R, res, cand, nc, p->k, span, lo, hi, &res->best))) goto cleanup;
    if ((st = solve_k(R, res, cand, nc, p->k + 1, span, lo, hi, &res->next))) {
        if (st != SW_ERR_RANGE || R->stop) goto cleanup;
        memset(&res->next, 0, sizeof res->next); /* k + 1 holes do not fit: next.k = 0, no gain */
        res->next.objective = res->next.objective_grid = NAN;
        st = SW_OK;
    }
    res->gain_mm_s = res->next.objective - res->best.objective;
    report(R, "check", 0, 1);
    if ((st = check_built(R, res))) goto cleanup;
    res->evaluations = R->evals;
    res->untrusted = R->untrusted;
    res->wall_time = now() - R->t0;
    *out = res;
    res = NULL;
cleanup:
    sw_holes_result_free(res);
    free(cand);
    free(R);
    return st;
}
