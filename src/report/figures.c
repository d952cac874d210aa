/* The report's figures: the data of each terrain's sweep plots (speed vs
 * slope, cf. paper Fig. 10; speed vs motor speed, Fig. 12; cost of
 * transport vs speed) and of each study's plots (convergence, explored
 * points), handed to plot.c as series.  A file of its own: what is drawn
 * is decided here, how it is drawn in plot.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "report/internal.h"

static const char *const hole_glyph[] = {"\xe2\x97\x8f", "\xe2\x96\xa0", "\xe2\x96\xb2", "\xe2\x97\x86",
                                         "\xe2\x96\xbc", "\xe2\x98\x85"}; /* ● ■ ▲ ◆ ▼ ★ */
#define N_GLYPHS 6
#define RING "\xe2\x97\x8b"   /* ○ */
#define STAR "\xe2\x98\x85"   /* ★ */
#define CROSS "\xc3\x97"      /* × */
#define DOT "\xe2\x97\x8f"    /* ● */
#define TRI "\xe2\x96\xb2"    /* ▲ */
#define THETA "\xce\xb8"      /* θ */
#define DIAMOND "\xe2\x97\x87"  /* ◇ */
#define HSQUARE "\xe2\x96\xa1"  /* □ */

/* Scratch arrays of one terrain's three figures (the series point into them
 * until the figure is drawn). */
typedef struct tfig {
    double *hx, *hy;       /* nd * SW_MAX_SLOPE_HOLES: the slope holes; the motor-speed marks */
    double *sy;            /* nd * ms: each candidate's sweep */
    double *cx, *cy;       /* nd * nrps: the cost-of-transport curves */
    size_t ms;             /* the longer sweep */
    char labels[SW_REPORT_MAX_DESIGNS][160];
    double dp_x[SW_REPORT_MAX_DESIGNS], dp_y[SW_REPORT_MAX_DESIGNS], dp_c[SW_REPORT_MAX_DESIGNS];
    char title[300], pre[32];
    /* the measured points of each candidate (experiments.c): nd * nx each */
    size_t nx;
    double *mx, *my, *mz, *me;  /* x, the moving rows' means (NaN for stuck), the stuck rows' 0 (NaN else), sd */
    int *mtag, *mstk;
} tfig;

/* Candidate i's measured points on the slope (motor 0) or motor plot as two
 * series (the moving rows with error bars, the stuck rows at 0); the number
 * of points drawn, into *n_moving and *n_stuck. */
static void measured_series(sw_report *r, rp_plot *p, tfig *f, int i, int motor, int *n_moving, int *n_stuck)
{
    if (!r->exp || !f->nx || p->n_series + 2 > RP_MAX_SERIES) return;
    size_t o = (size_t)i * f->nx;
    double *x = f->mx + o, *y = f->my + o, *s = f->mz + o, *e = f->me + o;
    int *tag = f->mtag + o, *stk = f->mstk + o;
    int n = rx_plot_points(r, i, motor, x, y, e, tag, stk);
    double lo = p->xmin, hi = p->xmax;
    for (int j = 0; j < n; j++) {
        int in = x[j] >= lo && x[j] <= hi;
        s[j] = stk[j] ? 0.0 : NAN;
        if (stk[j]) y[j] = NAN;
        *n_moving += in && !stk[j];
        *n_stuck += in && stk[j];
    }
    p->yerr[p->n_series] = e;
    p->tag[p->n_series] = tag;
    p->s[p->n_series++] = (rp_series){NULL, n, x, y, rep_cand_colour(i), 0, 0, DIAMOND, NULL, 1.0, NULL};
    p->s[p->n_series++] = (rp_series){NULL, n, x, s, rep_cand_colour(i), 0, 0, HSQUARE, NULL, 1.6, NULL};
}

/* The legend entries of the measured points, and room below 0 for the stuck ones. */
static void measured_legend(rp_plot *p, int n_moving, int n_stuck, double ymax)
{
    if (n_moving && p->n_series < RP_MAX_SERIES)
        p->s[p->n_series++] = (rp_series){"measured, mean \xc2\xb1 sd", 0, NULL, NULL, RP_BLACK, 0, 0, DIAMOND, NULL, 1.0, NULL};
    if (n_stuck && p->n_series < RP_MAX_SERIES)
        p->s[p->n_series++] = (rp_series){"measured stuck (at 0)", 0, NULL, NULL, RP_BLACK, 0, 0, HSQUARE, NULL, 1.3, NULL};
    if (n_stuck && isfinite(ymax) && ymax > 0) {
        p->ymin_zero = 0;
        p->ymin = -0.035 * ymax; /* the stuck markers clear of the axis */
    }
}

/* The largest finite value of n values (NaN if none). */
static double max_of(const double *v, size_t n, double m)
{
    for (size_t j = 0; j < n; j++)
        if (isfinite(v[j]) && !(v[j] <= m)) m = v[j];
    return m;
}

/* Speed vs slope (cf. paper Fig. 10): the sweep, the slope holes and the
 * design point of every candidate. */
static int fig_slope(sw_report *r, int k, tfig *f)
{
    rp_plot p;
    memset(&p, 0, sizeof p);
    p.xmin = r->o.slope_from_deg, p.xmax = r->o.slope_to_deg;
    p.ymin = p.ymax = NAN;
    p.ymin_zero = 1;
    snprintf(f->title, sizeof f->title, "Speed vs slope on %s (cf. paper Fig. 10)", r->t[k].name);
    p.title = f->title;
    p.xlabel = "slope " THETA " of the wave plane (deg)";
    p.ylabel = "steady speed (mm/s)";
    int n_moving = 0, n_stuck = 0;
    double ymax = NAN;
    for (int i = 0; i < r->nd && p.n_series + 3 + 2 + 2 + 2 <= RP_MAX_SERIES; i++) {
        const cand *c = &r->c[i];
        tres *q = rep_res(r, i, k);
        double *y = f->sy + (size_t)i * f->ms;
        for (int j = 0; j < r->nslope; j++) y[j] = q->slope[j].speed;
        ymax = max_of(y, (size_t)r->nslope, ymax);
        snprintf(f->labels[i], sizeof f->labels[i], "%s, %.4g rev/s", c->label, c->d.motor_rps);
        rp_series *s = &p.s[p.n_series++];
        *s = (rp_series){f->labels[i], r->nslope, r->slopes, y, rep_cand_colour(i), rep_cand_style(i), 2.2, NULL, NULL, 0, NULL};
        s->legend_marker = hole_glyph[i % N_GLYPHS];
        int nh = c->d.n_slope_holes;
        for (int j = 0; j < nh; j++) {
            f->hx[i * SW_MAX_SLOPE_HOLES + j] = rep_deg(c->d.slope_holes[j]);
            f->hy[i * SW_MAX_SLOPE_HOLES + j] = q->holes[j].speed;
        }
        s = &p.s[p.n_series++];
        *s = (rp_series){NULL, nh, f->hx + i * SW_MAX_SLOPE_HOLES, f->hy + i * SW_MAX_SLOPE_HOLES, rep_cand_colour(i), 0, 0,
                         hole_glyph[i % N_GLYPHS], NULL, 0.85, NULL};
        f->dp_x[i] = rep_deg(c->d.slope);
        f->dp_y[i] = q->st ? NAN : q->r.speed * 1e3;
        s = &p.s[p.n_series++];
        *s = (rp_series){NULL, 1, &f->dp_x[i], &f->dp_y[i], rep_cand_colour(i), 0, 0, RING, NULL, 1.7, NULL};
        measured_series(r, &p, f, i, 0, &n_moving, &n_stuck);
    }
    p.s[p.n_series++] = (rp_series){"slope holes", 0, NULL, NULL, RP_BLACK, 0, 0, NULL, DOT, 0.85, NULL};
    p.s[p.n_series++] = (rp_series){"design point", 0, NULL, NULL, RP_BLACK, 0, 0, RING, NULL, 1.4, NULL};
    if (r->exp) ymax = max_of(f->my, (size_t)r->nd * f->nx, ymax);
    measured_legend(&p, n_moving, n_stuck, ymax);
    snprintf(f->pre, sizeof f->pre, "t%d-slope", k);
    return rp_plot_svg(&r->fig_slope[k], &p, f->pre);
}

/* Speed vs motor speed (cf. paper Fig. 12). */
static int fig_rps(sw_report *r, int k, tfig *f)
{
    rp_plot p;
    memset(&p, 0, sizeof p);
    p.xmin = r->o.rps_from, p.xmax = r->o.rps_to;
    p.ymin = p.ymax = NAN;
    p.ymin_zero = 1;
    snprintf(f->title, sizeof f->title, "Speed vs motor speed on %s (cf. paper Fig. 12)", r->t[k].name);
    p.title = f->title;
    p.xlabel = "motor speed (rev/s)";
    p.ylabel = "steady speed (mm/s)";
    int n_moving = 0, n_stuck = 0;
    double ymax = NAN;
    for (int i = 0; i < r->nd && p.n_series + 2 + 1 + 2 + 2 <= RP_MAX_SERIES; i++) {
        const cand *c = &r->c[i];
        tres *q = rep_res(r, i, k);
        double *y = f->sy + (size_t)i * f->ms;
        for (int j = 0; j < r->nrps; j++) y[j] = q->rps[j].speed;
        ymax = max_of(y, (size_t)r->nrps, ymax);
        snprintf(f->labels[i], sizeof f->labels[i], "%s, " THETA " = %.4g\xc2\xb0", c->label, rep_deg(c->d.slope));
        p.s[p.n_series++] = (rp_series){f->labels[i], r->nrps, r->rpss, y, rep_cand_colour(i), rep_cand_style(i), 2.2, NULL, NULL, 0, NULL};
        f->dp_x[i] = c->d.motor_rps;
        f->dp_y[i] = q->st ? NAN : q->r.speed * 1e3;
        p.s[p.n_series++] = (rp_series){NULL, 1, &f->dp_x[i], &f->dp_y[i], rep_cand_colour(i), 0, 0, RING, NULL, 1.7, NULL};
        measured_series(r, &p, f, i, 1, &n_moving, &n_stuck);
    }
    p.s[p.n_series++] = (rp_series){"design point", 0, NULL, NULL, RP_BLACK, 0, 0, RING, NULL, 1.4, NULL};
    if (r->exp) ymax = max_of(f->my, (size_t)r->nd * f->nx, ymax);
    measured_legend(&p, n_moving, n_stuck, ymax);
    snprintf(f->pre, sizeof f->pre, "t%d-rps", k);
    return rp_plot_svg(&r->fig_rps[k], &p, f->pre);
}

/* Cost of transport vs speed over the motor-speed sweep, with the motor
 * speed marked along each curve. */
static int fig_cot(sw_report *r, int k, tfig *f)
{
    rp_plot p;
    memset(&p, 0, sizeof p);
    p.xmin = p.xmax = p.ymin = p.ymax = NAN;
    p.logy = 1;
    snprintf(f->title, sizeof f->title, "Cost of transport vs speed on %s", r->t[k].name);
    p.title = f->title;
    p.xlabel = "steady speed (mm/s)";
    p.ylabel = "cost of transport P/(m g v)";
    int any = 0;
    for (int i = 0; i < r->nd && p.n_series + 3 + 2 <= RP_MAX_SERIES; i++) {
        const cand *c = &r->c[i];
        tres *q = rep_res(r, i, k);
        double *x = f->cx + (size_t)i * (size_t)r->nrps, *y = f->cy + (size_t)i * (size_t)r->nrps;
        int moving = 0;
        for (int j = 0; j < r->nrps; j++) {
            int ok = !q->rps[j].st && !q->rps[j].stuck && isfinite(q->rps[j].cot) && q->rps[j].cot > 0;
            x[j] = ok ? q->rps[j].speed : NAN;
            y[j] = ok ? q->rps[j].cot : NAN;
            moving += ok;
        }
        any += moving;
        snprintf(f->labels[i], sizeof f->labels[i], "%s%s", c->label, moving ? "" : " (never moves)");
        p.s[p.n_series++] = (rp_series){f->labels[i], r->nrps, x, y, rep_cand_colour(i), rep_cand_style(i), 2.2, NULL, NULL, 0, NULL};
        /* motor speeds along the curve: a dot and its value every 0.5 rev/s */
        static const char *const mark_text[] = {"0.5", "1", "1.5", "2", "2.5", "3", "3.5", "4", "4.5", "5"};
        double *mx = f->hx + (size_t)i * SW_MAX_SLOPE_HOLES, *my = f->hy + (size_t)i * SW_MAX_SLOPE_HOLES;
        int nm = 0;
        for (int m = 0; m < 10 && nm < SW_MAX_SLOPE_HOLES; m++) {
            double want = 0.5 * (m + 1);
            int j = (int)floor((want - r->o.rps_from) / r->o.rps_step + 0.5);
            if (j < 0 || j >= r->nrps || fabs(r->rpss[j] - want) > 0.26 * r->o.rps_step || !isfinite(x[j])) continue;
            mx[nm] = x[j], my[nm] = y[j], nm++;
            if (p.n_notes < RP_MAX_NOTES) p.notes[p.n_notes++] = (rp_note){x[j], y[j], mark_text[m], rep_cand_colour(i)};
        }
        p.s[p.n_series++] = (rp_series){NULL, nm, mx, my, rep_cand_colour(i), 0, 0, DOT, NULL, 0.55, NULL};
        f->dp_x[i] = !q->st && !q->r.stuck ? q->r.speed * 1e3 : NAN;
        f->dp_c[i] = !q->st && !q->r.stuck ? q->r.cost_of_transport : NAN;
        p.s[p.n_series++] = (rp_series){NULL, 1, &f->dp_x[i], &f->dp_c[i], rep_cand_colour(i), 0, 0, RING, NULL, 1.7, NULL};
    }
    if (!any) p.xmin = 0, p.xmax = 1, p.ymin = 1, p.ymax = 10;
    p.s[p.n_series++] = (rp_series){"design point", 0, NULL, NULL, RP_BLACK, 0, 0, RING, NULL, 1.4, NULL};
    snprintf(f->pre, sizeof f->pre, "t%d-cot", k);
    return rp_plot_svg(&r->fig_cot[k], &p, f->pre);
}

int rg_plot_terrain(sw_report *r, int k)
{
    tfig *f = sw__calloc(1, sizeof *f);
    int st = SW_OK;
    if (!f) return sw__seterr(SW_ERR_NOMEM, "out of memory for the plots");
    f->hx = sw__calloc((size_t)r->nd * SW_MAX_SLOPE_HOLES, sizeof *f->hx);
    f->hy = sw__calloc((size_t)r->nd * SW_MAX_SLOPE_HOLES, sizeof *f->hy);
    f->sy = sw__calloc((size_t)r->nd * (size_t)(r->nslope > r->nrps ? r->nslope : r->nrps), sizeof *f->sy);
    f->cx = sw__calloc((size_t)r->nd * (size_t)r->nrps, sizeof *f->cx);
    f->cy = sw__calloc((size_t)r->nd * (size_t)r->nrps, sizeof *f->cy);
    f->ms = (size_t)(r->nslope > r->nrps ? r->nslope : r->nrps);
    f->nx = r->exp ? r->exp->n : 0;
    size_t nm = (size_t)r->nd * (f->nx ? f->nx : 1);
    f->mx = sw__calloc(nm, sizeof *f->mx);
    f->my = sw__calloc(nm, sizeof *f->my);
    f->mz = sw__calloc(nm, sizeof *f->mz);
    f->me = sw__calloc(nm, sizeof *f->me);
    f->mtag = sw__calloc(nm, sizeof *f->mtag);
    f->mstk = sw__calloc(nm, sizeof *f->mstk);
    if (!f->hx || !f->hy || !f->sy || !f->cx || !f->cy || !f->mx || !f->my || !f->mz || !f->me || !f->mtag || !f->mstk) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory for the plots");
        goto out;
    }
    if ((st = fig_slope(r, k, f))) goto out;
    r->stats.plots++;
    if ((st = fig_rps(r, k, f))) goto out;
    r->stats.plots++;
    if ((st = fig_cot(r, k, f))) goto out;
    r->stats.plots++;
out:
    free(f->hx);
    free(f->hy);
    free(f->sy);
    free(f->cx);
    free(f->cy);
    free(f->mx);
    free(f->my);
    free(f->mz);
    free(f->me);
    free(f->mtag);
    free(f->mstk);
    free(f);
    return st;
}

/* An axis label from a quantity or key name: "anchor.slope_deg" ->
 * "anchor.slope (deg)", "speed_mm_s" -> "speed (mm/s)". */
static void axis_label(char *out, size_t cap, const char *name)
{
    static const struct {
        const char *suffix, *unit;
    } u[] = {{"_mm_s", "mm/s"}, {"_mm3", "mm^3"}, {"_mm", "mm"}, {"_deg", "deg"}, {"_rps", "rev/s"},
             {"_Nm", "N m"}, {"_W", "W"}, {"_N", "N"}, {"_g_per_cm3", "g/cm^3"}, {"_g", "g"},
             {"_mg", "m g"}, {"_per_m", "1/m"}};
    size_t n = strlen(name);
    for (size_t i = 0; i < sizeof u / sizeof u[0]; i++) {
        size_t l = strlen(u[i].suffix);
        if (n > l && !strcmp(name + n - l, u[i].suffix)) {
            char base[128];
            snprintf(base, sizeof base, "%.*s", (int)(n - l), name);
            for (char *p = strchr(base, '.') ? strchr(base, '.') : base; *p; p++)
                if (*p == '_') *p = ' ';
            snprintf(out, cap, "%s (%s)", base, u[i].unit);
            return;
        }
    }
    snprintf(out, cap, "%s", name);
    for (char *p = strchr(out, '.') ? strchr(out, '.') : out; *p; p++)
        if (*p == '_') *p = ' ';
}

static int is_feasible_status(const char *s) { return !strcmp(s, "ok") || !strcmp(s, "stuck"); }

/* Scratch of one study's figures: the history by status, the best so far,
 * the explored points (the series point into them until drawn). */
typedef struct sfig {
    size_t n;              /* evaluations */
    double *ix, *best;
    double *y[4];          /* the objective of the moving, stuck, infeasible, failed ones (NaN elsewhere) */
    double *px, *py, *pv;  /* 4 (n + 1) points: the feasible ones first, the others from 2 (n + 1) */
    size_t cnt[4];
    int logy;
    char title[300], ylab[160], pre[32], lab[4][96], xlab[2][160];
    char axes[sizeof ((sw_report *)0)->pts_axes[0][0]]; /* the figure's axes, for its caption */
} sfig;

/* Convergence: objective vs evaluation, by status, and the best so far. */
static int fig_convergence(sw_report *r, int si, sfig *f)
{
    const sw_opt_output *s = &r->s[si];
    size_t n = f->n;
    double **y = f->y;
    rp_plot p;
    memset(&p, 0, sizeof p);
    p.xmin = p.xmax = p.ymin = p.ymax = NAN;
    snprintf(f->title, sizeof f->title, "Study %s: objective vs evaluation", s->name);
    axis_label(f->ylab, sizeof f->ylab, s->objective_quantity);
    p.title = f->title;
    p.xlabel = "evaluation (history order)";
    p.ylabel = f->ylab;
    double run = NAN;
    int logy = !strcmp(s->objective_quantity, "cost_of_transport");
    for (size_t j = 0; j < n; j++) {
        f->ix[j] = (double)s->index[j];
        double o = s->obj[j];
        int cls = !strcmp(s->status[j], "ok") ? 0 : !strcmp(s->status[j], "stuck") ? 1
                  : !strcmp(s->status[j], "infeasible") ? 2 : 3;
        for (int c = 0; c < 4; c++) y[c][j] = NAN;
        if (isfinite(o)) y[cls][j] = o, f->cnt[cls]++;
        if (is_feasible_status(s->status[j]) && isfinite(o))
            run = isnan(run) ? o : s->minimize ? fmin(run, o) : fmax(run, o);
        f->best[j] = run;
        if (logy && !(o > 0)) y[cls][j] = NAN;
    }
    f->logy = logy;
    p.logy = logy;
    snprintf(f->lab[0], sizeof f->lab[0], "moving (%zu)", f->cnt[0]);
    snprintf(f->lab[1], sizeof f->lab[1], "stuck (%zu)", f->cnt[1]);
    snprintf(f->lab[2], sizeof f->lab[2], "infeasible (%zu)", f->cnt[2]);
    p.s[p.n_series++] = (rp_series){"best so far", (int)n, f->ix, f->best, RP_BLACK, 1, 2.0, NULL, NULL, 0, NULL};
    p.s[p.n_series++] = (rp_series){f->lab[0], (int)n, f->ix, y[0], 1, 0, 0, DOT, NULL, 0.7, NULL};
    p.s[p.n_series++] = (rp_series){f->cnt[1] ? f->lab[1] : NULL, (int)n, f->ix, y[1], RP_GREY, 0, 0, RING, NULL, 0.8, NULL};
    p.s[p.n_series++] = (rp_series){f->cnt[2] ? f->lab[2] : NULL, (int)n, f->ix, y[2], 2, 0, 0, TRI, NULL, 0.7, NULL};
    snprintf(f->pre, sizeof f->pre, "s%d-conv", si);
    return rp_plot_svg(&r->fig_conv[si], &p, f->pre);
}

/* Explored points, figure q: with one variable the objective over it;
 * with more, variable pair q coloured by the objective.  After
 * fig_convergence (its series by status). */
static int fig_points(sw_report *r, int si, int q, sfig *f)
{
    const sw_opt_output *s = &r->s[si];
    size_t n = f->n;
    double *px = f->px, *py = f->py, *pv = f->pv;
    char (*lab)[96] = f->lab, (*xlab)[160] = f->xlab;
    int nv = s->n_vars;
    static const int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    rp_plot p;
    memset(&p, 0, sizeof p);
    p.xmin = p.xmax = p.ymin = p.ymax = NAN;
    double bx[1], by[1];
    if (nv == 1) {
        /* one variable: the objective over it */
        snprintf(f->title, sizeof f->title, "Study %s: explored points", s->name);
        p.title = f->title;
        axis_label(xlab[0], sizeof xlab[0], s->var[0]);
        p.xlabel = xlab[0];
        p.ylabel = f->ylab;
        p.logy = f->logy;
        for (size_t j = 0; j < n; j++) px[j] = s->x[j];
        p.s[p.n_series++] = (rp_series){lab[0], (int)n, px, f->y[0], 1, 0, 0, DOT, NULL, 0.7, NULL};
        p.s[p.n_series++] = (rp_series){f->cnt[1] ? lab[1] : NULL, (int)n, px, f->y[1], RP_GREY, 0, 0, RING, NULL, 0.8, NULL};
        p.s[p.n_series++] = (rp_series){f->cnt[2] ? lab[2] : NULL, (int)n, px, f->y[2], 2, 0, 0, TRI, NULL, 0.7, NULL};
        bx[0] = s->best_x[0];
        by[0] = s->found ? s->best_objective : NAN;
        snprintf(f->axes, sizeof f->axes, "%s", s->var[0]);
    } else {
        int a = pairs[q][0], b = pairs[q][1];
        snprintf(f->title, sizeof f->title, "Study %s: explored points", s->name);
        p.title = f->title;
        axis_label(xlab[0], sizeof xlab[0], s->var[a]);
        axis_label(xlab[1], sizeof xlab[1], s->var[b]);
        p.xlabel = xlab[0];
        p.ylabel = xlab[1];
        double vmin = INFINITY, vmax = -INFINITY;
        size_t m0 = 0, m1 = 0, m2 = 0;
        /* feasible; infeasible (a design that violates a constraint: in the axis
         * ranges); invalid or failed (no result, perhaps not even a design, e.g.
         * a slope past 90 deg: drawn only where inside the others' ranges) */
        double *fx = px, *fy = py, *gx = px + 2 * (n + 1), *gy = py + 2 * (n + 1);
        double *hx = px + 3 * (n + 1), *hy = py + 3 * (n + 1);
        for (size_t j = 0; j < n; j++) {
            double xa = s->x[j * (size_t)nv + (size_t)a], xb = s->x[j * (size_t)nv + (size_t)b];
            double o = s->obj[j];
            if (is_feasible_status(s->status[j]) && isfinite(o)) {
                fx[m0] = xa, fy[m0] = xb, pv[m0] = o, m0++;
                if (o < vmin) vmin = o;
                if (o > vmax) vmax = o;
            } else if (!strcmp(s->status[j], "infeasible")) {
                gx[m1] = xa, gy[m1] = xb, m1++;
            } else {
                hx[m2] = xa, hy[m2] = xb, m2++;
            }
        }
        snprintf(lab[0], sizeof lab[0], "evaluated (%zu)", m0);
        snprintf(lab[3], sizeof lab[3], "infeasible or failed (%zu)", m1 + m2);
        p.s[p.n_series++] = (rp_series){m1 + m2 ? lab[3] : NULL, (int)m1, gx, gy, RP_GREY, 0, 0, CROSS, NULL, 0.8, NULL};
        p.no_range[p.n_series] = 1;
        p.s[p.n_series++] = (rp_series){NULL, (int)m2, hx, hy, RP_GREY, 0, 0, CROSS, NULL, 0.8, NULL};
        p.s[p.n_series++] = (rp_series){lab[0], (int)m0, fx, fy, 1, 0, 0, DOT, NULL, 0.75, pv};
        if (vmax > vmin) {
            p.colour_bar = 1;
            p.vmin = vmin, p.vmax = vmax;
            p.vlabel = f->ylab;
        }
        bx[0] = s->best_x[a];
        by[0] = s->best_x[b];
        snprintf(f->axes, sizeof f->axes, "%s, %s", s->var[a], s->var[b]);
    }
    memcpy(r->pts_axes[si][q], f->axes, sizeof r->pts_axes[si][q]);
    p.s[p.n_series++] = (rp_series){"best", s->found ? 1 : 0, bx, by, RP_BLACK, 0, 0, STAR, NULL, 1.5, NULL};
    snprintf(f->pre, sizeof f->pre, "s%d-pts%d", si, q);
    return rp_plot_svg(&r->fig_pts[si][q], &p, f->pre);
}

int rg_plot_study(sw_report *r, int si)
{
    if (r->s[si].front) return rg_plot_front(r, si);
    size_t n = r->s[si].n;
    int st = SW_OK;
    sfig *f = sw__calloc(1, sizeof *f);
    if (!f) return sw__seterr(SW_ERR_NOMEM, "out of memory for the study plots");
    f->n = n;
    f->ix = sw__malloc((n + 1) * sizeof *f->ix), f->best = sw__malloc((n + 1) * sizeof *f->best);
    for (int c = 0; c < 4; c++) f->y[c] = sw__malloc((n + 1) * sizeof *f->y[c]);
    f->px = sw__malloc((n + 1) * 4 * sizeof *f->px), f->py = sw__malloc((n + 1) * 4 * sizeof *f->py);
    f->pv = sw__malloc((n + 1) * sizeof *f->pv);
    if (!f->ix || !f->best || !f->y[0] || !f->y[1] || !f->y[2] || !f->y[3] || !f->px || !f->py || !f->pv) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory for the study plots");
        goto out;
    }
    if ((st = fig_convergence(r, si, f))) goto out;
    r->stats.plots++;
    int nv = r->s[si].n_vars;
    int np = nv >= 3 ? 3 : nv == 2 ? 1 : nv == 1 ? 1 : 0;
    for (int q = 0; q < np; q++) {
        if ((st = fig_points(r, si, q, f))) goto out;
        r->stats.plots++;
        r->n_pts[si]++;
    }
out:
    free(f->ix);
    free(f->best);
    for (int c = 0; c < 4; c++) free(f->y[c]);
    free(f->px);
    free(f->py);
    free(f->pv);
    free(f);
    return st;
}
