/* A Pareto front in the report (issue 16): a folder of `sidewind optimize`
 * with objectives: (front.json, src/optimize/front.c) read back, drawn as
 * the first objective against the second (coloured by the third when there
 * is one, the ends marked) and listed point by point with its design file.
 * A file of its own because a front is not one optimization's history:
 * the study's section for it has other rows, one figure and a table. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "report/internal.h"

#define DOT "\xe2\x97\x8f"  /* ● */
#define STAR "\xe2\x98\x85" /* ★ */

int rf_front_load(sw_opt_output *s, const char *dir)
{
    memset(s, 0, sizeof *s);
    snprintf(s->dir, sizeof s->dir, "%s", dir);
    int st = sw_opt_front_load(&s->front, dir);
    if (st) return st;
    const sw_opt_front *f = s->front;
    snprintf(s->name, sizeof s->name, "%s", f->name);
    size_t u = 0;
    for (int j = 0; j < f->n_objectives && u < sizeof s->objective; j++)
        u += (size_t)snprintf(s->objective + u, sizeof s->objective - u, "%s%s", j ? " vs " : "", f->objective[j]);
    snprintf(s->objective_quantity, sizeof s->objective_quantity, "%s", f->quantity[0]);
    snprintf(s->algorithm, sizeof s->algorithm, "epsilon-constraint (Pareto front)");
    s->n_vars = f->n_vars;
    for (int i = 0; i < f->n_vars; i++) snprintf(s->var[i], sizeof s->var[i], "%s", f->var[i]);
    s->evaluations = f->evaluations;
    s->wall_time = f->wall_time;
    return SW_OK;
}

/* an axis label: "speed_mm_s" -> "speed_mm_s (maximized)" */
static void front_label(char *out, size_t cap, const sw_opt_front *f, int j)
{
    snprintf(out, cap, "%s (%s)", f->quantity[j], f->maximize[j] ? "maximized" : "minimized");
}

int rg_plot_front(sw_report *r, int si)
{
    const sw_opt_front *f = r->s[si].front;
    int n = f->n_points;
    double *x = sw__malloc((size_t)(n + 1) * 3 * sizeof *x);
    if (!x) return sw__seterr(SW_ERR_NOMEM, "out of memory for the front's plot");
    double *y = x + n + 1, *v = y + n + 1, ex[2], ey[2];
    int ne = 0;
    for (int p = 0; p < n; p++) {
        x[p] = f->points[p].f[0];
        y[p] = f->points[p].f[1];
        v[p] = f->n_objectives > 2 ? f->points[p].f[2] : NAN;
    }
    if (n > 0) ex[ne] = x[0], ey[ne++] = y[0];
    if (n > 1) ex[ne] = x[n - 1], ey[ne++] = y[n - 1];
    rp_plot p;
    memset(&p, 0, sizeof p);
    p.xmin = p.xmax = p.ymin = p.ymax = NAN;
    char title[200], xl[120], yl[120], vl[120], lab[64];
    snprintf(title, sizeof title, "Study %s: Pareto front", f->name);
    front_label(xl, sizeof xl, f, 0);
    front_label(yl, sizeof yl, f, 1);
    p.title = title;
    p.xlabel = xl;
    p.ylabel = yl;
    snprintf(lab, sizeof lab, "non-dominated designs (%d)", n);
    p.s[p.n_series++] = (rp_series){lab, n, x, y, 1, 1, 1.0, DOT, NULL, 0.9, f->n_objectives > 2 ? v : NULL};
    p.s[p.n_series++] = (rp_series){"an objective alone (the ends)", ne, ex, ey, RP_BLACK, 0, 0, STAR, NULL, 1.5, NULL};
    if (f->n_objectives > 2) {
        double lo = INFINITY, hi = -INFINITY;
        for (int k = 0; k < n; k++) lo = fmin(lo, v[k]), hi = fmax(hi, v[k]);
        if (hi > lo) {
            p.colour_bar = 1;
            p.vmin = lo, p.vmax = hi;
            front_label(vl, sizeof vl, f, 2);
            p.vlabel = vl;
        }
    }
    char pre[32];
    snprintf(pre, sizeof pre, "s%d-front", si);
    int st = rp_plot_svg(&r->fig_conv[si], &p, pre);
    free(x);
    if (!st) r->stats.plots++;
    return st;
}

void rw_study_front(rb_buf *b, const sw_report *r, int si)
{
    const sw_opt_output *s = &r->s[si];
    const sw_opt_front *f = s->front;
    rb_printf(b, "<h3 id=\"study-%d\">Study ", si + 1);
    rb_html(b, s->name);
    rb_puts(b, " <span class=\"file\" style=\"display:inline\">");
    rb_html(b, s->dir);
    rb_puts(b, "</span></h3>\n<table class=\"study\"><tbody>\n<tr><td>objectives</td>");
    rh_td_text(b, "", s->objective);
    char m[300];
    snprintf(m, sizeof m, "epsilon-constraint: each objective alone, then the first with the others held at levels "
                          "between the ends; %d non-dominated points", f->n_points);
    rb_puts(b, "</tr>\n<tr><td>method</td>");
    rh_td_text(b, "", m);
    snprintf(m, sizeof m, "%ld in %d optimizations, %.3g s", f->evaluations, f->runs, f->wall_time);
    rb_puts(b, "</tr>\n<tr><td>evaluations</td>");
    rh_td_text(b, "", m);
    rb_puts(b, "</tr>\n</tbody></table>\n<table class=\"front\"><thead><tr><th>point</th>");
    for (int j = 0; j < f->n_objectives; j++) {
        rb_puts(b, "<th class=\"num\">");
        rb_html(b, f->quantity[j]);
        rb_puts(b, "</th>");
    }
    for (int i = 0; i < f->n_vars; i++) {
        rb_puts(b, "<th class=\"num\">");
        rb_html(b, f->var[i]);
        rb_puts(b, "</th>");
    }
    rb_puts(b, "<th>design file</th></tr></thead><tbody>\n");
    for (int p = 0; p < f->n_points; p++) {
        rb_printf(b, "<tr><td>%d</td>", p + 1);
        for (int j = 0; j < f->n_objectives; j++) rh_num_cell(b, f->points[p].f[j], 6);
        for (int i = 0; i < f->n_vars; i++) rh_num_cell(b, f->points[p].x[i], 6);
        rb_printf(b, "<td class=\"file\">points/point-%02d.yaml</td></tr>\n", p + 1);
    }
    rb_puts(b, "</tbody></table>\n<div class=\"figs\">\n<figure>");
    rb_write(b, r->fig_conv[si].s ? r->fig_conv[si].s : "", r->fig_conv[si].n);
    rb_puts(b, "<figcaption>The Pareto front: every design on it is better than each other one in at least one "
               "objective; the stars are the ends, each objective optimized alone. Each point is a design file "
               "that <code>sidewind eval</code> and <code>sidewind export</code> take.</figcaption></figure>\n</div>\n");
}
