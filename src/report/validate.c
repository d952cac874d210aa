/* The report's section "Against the paper" (issue 12 E): sw_validate() on
 * the report's first candidate and first terrain at the report's model
 * options, with the resolution check as `sidewind validate` makes it; the
 * findings table (the paper, the model's numbers, the verdicts) and both
 * curves as plots.  Everything shown is read from the sw_validate_result:
 * the verdicts and numbers are its text, the curves its points; nothing is
 * judged or computed again here. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "report/internal.h"
#include "sidewind/validate.h"

#define DOT "\xe2\x97\x8f"      /* ● */
#define DIAMOND "\xe2\x97\x87"  /* ◇ */
#define SQUARE "\xe2\x96\xa0"   /* ■ */
#define HSQUARE "\xe2\x96\xa1"  /* □ */
#define THETA "\xce\xb8"        /* θ */
#define DASH "\xe2\x80\x94"     /* — */

/* Colours (report_plot.c's palette): the reference candidate's blue, the
 * check at twice the resolution grey, stuck points brown (the stuck badge's
 * colour), the paper's marks black. */
enum { C_BASE = 1, C_STUCK = 7 };

/* Where the paper puts the maximum over slope and the levelling over motor
 * speed (SPEC §8, findings 3 and 4): vertical lines in the plots, no verdict. */
static const double paper_max_from_deg = 15, paper_max_to_deg = 20, paper_level_rps = 2;

void rv_free(rv_section *v)
{
    if (!v) return;
    free(v->res);
    rb_free(&v->fig_slope);
    rb_free(&v->fig_motor);
    memset(v, 0, sizeof *v);
}

static const sw_validate_point *curve_point(const sw_validate_curves *c, int motor, int i)
{
    return motor ? &c->motor[i] : &c->slope[i];
}

static int curve_points(int motor) { return motor ? SW_VALIDATE_MOTOR_POINTS : SW_VALIDATE_SLOPE_POINTS; }

/* The x of a point in the plot: deg or rev/s. */
static double point_x(const sw_validate_point *p, int motor) { return motor ? p->motor_rps : p->slope / SW_DEG; }

/* The speed drawn (mm/s): 0 when stuck, NaN without a steady state. */
static double point_speed(const sw_validate_point *p)
{
    if (p->status) return NAN;
    return p->r.stuck ? 0.0 : p->r.speed * 1e3;
}

static int plot_curve(rb_buf *out, const rv_section *v, int motor)
{
    const sw_validate_result *r = v->res;
    enum { N = SW_VALIDATE_SLOPE_POINTS > SW_VALIDATE_MOTOR_POINTS ? SW_VALIDATE_SLOPE_POINTS : SW_VALIDATE_MOTOR_POINTS };
    const int n = curve_points(motor);
    const int nres = r->resolution_checked ? 2 : 1;
    double x[2][N], y[2][N], my[2][N], sx[2][N], sy[2][N];
    int ns[2] = {0, 0};
    double ymax = 0;
    for (int k = 0; k < nres; k++) {
        const sw_validate_curves *c = k ? &r->fine : &r->base;
        for (int i = 0; i < n; i++) {
            const sw_validate_point *p = curve_point(c, motor, i);
            x[k][i] = point_x(p, motor);
            y[k][i] = point_speed(p);
            my[k][i] = !p->status && !p->r.stuck ? y[k][i] : NAN; /* moving points get the curve's marker */
            if (!p->status && p->r.stuck) sx[k][ns[k]] = x[k][i], sy[k][ns[k]] = 0, ns[k]++;
            if (isfinite(y[k][i]) && y[k][i] > ymax) ymax = y[k][i];
        }
    }
    if (!(ymax > 0)) ymax = 1;
    /* the paper's marks: vertical lines over the data's height */
    double px[5], py[5];
    int np;
    if (motor) {
        px[0] = px[1] = paper_level_rps, py[0] = 0, py[1] = ymax;
        np = 2;
    } else {
        px[0] = px[1] = paper_max_from_deg, px[2] = NAN, px[3] = px[4] = paper_max_to_deg;
        py[0] = py[3] = 0, py[1] = py[4] = ymax, py[2] = NAN;
        np = 5;
    }
    char lab_base[96], lab_fine[96], title[200];
    snprintf(lab_base, sizeof lab_base, "model, %d x %d", r->base.model.n_phi, r->base.model.n_psi);
    snprintf(lab_fine, sizeof lab_fine, "model, %d x %d (check)", r->fine.model.n_phi, r->fine.model.n_psi);
    rp_plot p;
    memset(&p, 0, sizeof p);
    p.ymin = -0.035 * ymax; /* the stuck markers at 0 clear of the axis */
    p.ymax = NAN;
    const sw_validate_point *p0 = curve_point(&r->base, motor, 0), *pn = curve_point(&r->base, motor, n - 1);
    if (motor) {
        double step = r->base.motor[1].motor_rps - p0->motor_rps;
        p.xmin = p0->motor_rps - 0.2 * step, p.xmax = pn->motor_rps + 0.2 * step;
        snprintf(title, sizeof title, "Against the paper: speed vs motor speed at " THETA " = %g\xc2\xb0 (cf. Fig. 12)",
                 p0->slope / SW_DEG);
        p.xlabel = "motor speed (rev/s)";
    } else {
        double step = (r->base.slope[1].slope - p0->slope) / SW_DEG;
        p.xmin = p0->slope / SW_DEG - 0.4 * step, p.xmax = pn->slope / SW_DEG + 0.4 * step;
        snprintf(title, sizeof title, "Against the paper: speed vs slope at %g rev/s (cf. Fig. 10)", p0->motor_rps);
        p.xlabel = "slope " THETA " of the wave plane (deg)";
    }
    p.title = title;
    p.ylabel = "steady speed (mm/s)";
    const char *lab_paper = motor ? "paper: levels off from ~2 rev/s" : "paper: largest at 15\xe2\x80\x93" "20\xc2\xb0";
    /* drawn: the paper's lines behind, the base curve, the check over it
     * (thin, dashed: visible where they agree), the stuck points on top;
     * the legend in the order base, check, stuck, paper */
    p.s[p.n_series++] = (rp_series){NULL, np, px, py, RP_BLACK, 3, 1.0, NULL, NULL, 0, NULL};
    p.s[p.n_series++] = (rp_series){lab_base, n, x[0], y[0], C_BASE, 1, 2.2, NULL, DOT, 0.8, NULL};
    p.s[p.n_series++] = (rp_series){NULL, n, x[0], my[0], C_BASE, 0, 0, DOT, NULL, 0.8, NULL};
    if (nres == 2) {
        p.s[p.n_series++] = (rp_series){lab_fine, n, x[1], y[1], RP_GREY, 2, 1.3, NULL, DIAMOND, 0.9, NULL};
        p.s[p.n_series++] = (rp_series){NULL, n, x[1], my[1], RP_GREY, 0, 0, DIAMOND, NULL, 0.9, NULL};
        p.s[p.n_series++] = (rp_series){NULL, ns[1], sx[1], sy[1], C_STUCK, 0, 0, HSQUARE, NULL, 1.5, NULL};
    }
    p.s[p.n_series++] = (rp_series){"stuck (drawn at 0)", ns[0], sx[0], sy[0], C_STUCK, 0, 0, SQUARE, NULL, 1.1, NULL};
    p.s[p.n_series++] = (rp_series){lab_paper, 0, NULL, NULL, RP_BLACK, 3, 1.0, NULL, NULL, 0, NULL};
    return rp_plot_svg(out, &p, motor ? "v-motor" : "v-slope");
}

int rv_compute(rv_section *v, const sw_design *d, const char *label, const sw_terrain *t, const sw_model_options *m,
               int threads)
{
    if (!v || !d || !t || !m) return sw__seterr(SW_ERR_INVALID, "rv_compute: NULL argument");
    rv_free(v);
    v->run = 1;
    v->d = *d;
    snprintf(v->label, sizeof v->label, "%s", label ? label : d->name);
    snprintf(v->terrain, sizeof v->terrain, "%s", t->name);
    sw_validate_options o = SW_VALIDATE_OPTIONS_INIT;
    o.model = *m;
    o.threads = threads;
    /* validate's check at twice n_phi and n_psi; past the limits the
     * section says so and gives the verdicts at the report's resolution */
    sw_model_options fine = *m;
    fine.n_phi *= 2;
    fine.n_psi *= 2;
    if (sw_model_options_validate(&fine)) {
        snprintf(v->unchecked, sizeof v->unchecked, "%s", sw_errmsg());
        sw_errclear();
        o.resolution_check = 0;
    }
    v->res = sw__malloc(sizeof *v->res);
    if (!v->res) return sw__seterr(SW_ERR_NOMEM, "out of memory for the validation");
    int st = sw_validate(v->res, d, t, &o);
    if (st == SW_ERR_NOMEM) return st;
    if (st) {
        /* the report still stands: the section says why there are no verdicts */
        snprintf(v->error, sizeof v->error, "%s", sw_errmsg());
        sw_errclear();
        free(v->res);
        v->res = NULL;
    } else {
        v->solves = (long)(SW_VALIDATE_SLOPE_POINTS + SW_VALIDATE_MOTOR_POINTS) * (v->res->resolution_checked ? 2 : 1);
        if ((st = plot_curve(&v->fig_slope, v, 0)) || (st = plot_curve(&v->fig_motor, v, 1))) return st;
    }
    return SW_OK;
}

/* ---- the page ---------------------------------------------------------------- */

static const char *verdict(int holds) { return holds ? "holds" : "fails"; }

static const char *jbool(int b) { return b ? "true" : "false"; }

static void res_label(char *b, size_t cap, const sw_validate_curves *c)
{
    snprintf(b, cap, "%d x %d", c->model.n_phi, c->model.n_psi);
}

static void badge(rb_buf *b, int holds)
{
    rb_printf(b, "<span class=\"badge %s\">%s</span>", holds ? "b-ok" : "b-fail", verdict(holds));
}

void rv_write_nav(rb_buf *b, const rv_section *v)
{
    if (v && v->run) rb_puts(b, "<a href=\"#paper\">Against the paper</a>");
}

/* "1, 2 and 4": the ids of the findings whose verdict is `want`; their count */
static int list_ids(char *out, size_t cap, const sw_validate_result *r, int want)
{
    int ids[SW_VALIDATE_FINDINGS], n = 0;
    for (int i = 0; i < SW_VALIDATE_FINDINGS; i++)
        if (!!r->findings[i].holds == want) ids[n++] = r->findings[i].id;
    size_t l = 0;
    out[0] = '\0';
    for (int i = 0; i < n && l < cap; i++)
        l += (size_t)snprintf(out + l, cap - l, "%s%d", i == 0 ? "" : i == n - 1 ? " and " : ", ", ids[i]);
    return n;
}

void rv_write_summary(rb_buf *b, const rv_section *v)
{
    if (!v || !v->run) return;
    rb_puts(b, "<li><a href=\"#paper\">Against the paper</a> (<b>");
    rb_html(b, v->label);
    rb_puts(b, "</b> on ");
    rb_html(b, v->terrain);
    rb_puts(b, "): ");
    const sw_validate_result *r = v->res;
    if (!r) {
        rb_puts(b, "the experiments could not be run (");
        rb_html(b, v->error);
        rb_puts(b, ").</li>\n");
        return;
    }
    char hold[64], fail[64];
    int nh = list_ids(hold, sizeof hold, r, 1), nf = list_ids(fail, sizeof fail, r, 0);
    rb_printf(b, "%d of %d findings of the paper hold%s", nh, SW_VALIDATE_FINDINGS, nh == 1 ? "s" : "");
    if (nh) rb_printf(b, " (%s)", hold);
    if (nf) rb_printf(b, "; %s fail%s", fail, nf == 1 ? "s" : "");
    rb_printf(b, "; the wave bound %s", verdict(r->wave_bound.holds));
    char fine[32];
    res_label(fine, sizeof fine, &r->fine);
    if (r->resolution_checked)
        rb_printf(b, "; verdicts checked at twice the resolution (%s): %s", fine,
                  r->verdicts_changed ? "some changed" : "none changed");
    else rb_puts(b, "; not checked at twice the resolution");
    rb_puts(b, ".</li>\n");
}

static void finding_row(rb_buf *b, const sw_validate_result *r, const sw_validate_finding *f)
{
    char base[32], fine[32];
    res_label(base, sizeof base, &r->base);
    res_label(fine, sizeof fine, &r->fine);
    rb_printf(b, "<tr class=\"%s\" data-finding=\"%d\" data-holds=\"%s\" data-holds-base=\"%s\" data-holds-fine=\"%s\">",
              f->id ? "finding" : "bound", f->id, jbool(f->holds), jbool(f->holds_base),
              f->holds_fine < 0 ? "null" : jbool(f->holds_fine));
    if (f->id) rb_printf(b, "<td class=\"num\">%d</td>", f->id);
    else rb_puts(b, "<td>bound</td>");
    rb_puts(b, "<td class=\"paper\">");
    rb_html(b, f->paper);
    rb_puts(b, "<br><span class=\"small\">rule: ");
    rb_html(b, f->rule);
    rb_puts(b, "</span></td><td class=\"numbers\"><span data-numbers=\"base\">");
    rb_html(b, f->numbers);
    rb_puts(b, "</span>");
    if (f->numbers_fine[0]) {
        rb_printf(b, "<br><span class=\"small\" data-numbers=\"fine\">at %s: ", fine);
        rb_html(b, f->numbers_fine);
        rb_puts(b, "</span>");
    }
    rb_puts(b, "</td><td class=\"verdict\">");
    badge(b, f->holds);
    if (f->holds_fine >= 0 && f->holds_fine != f->holds_base)
        rb_printf(b, "<br><span class=\"small\">%s at %s, %s at %s</span>", verdict(f->holds_base), base,
                  verdict(f->holds_fine), fine);
    rb_puts(b, "</td></tr>\n");
}

/* The points of one curve without a steady state, by reason: "at 96 x 16:
 * 27.5, 30 deg (reason)"; nothing when every point has one. */
static int list_missing(rb_buf *b, const sw_validate_curves *c, int motor, const char *res, int first)
{
    const int n = curve_points(motor);
    int done[SW_VALIDATE_SLOPE_POINTS] = {0}, any = 0;
    for (int i = 0; i < n; i++) {
        const sw_validate_point *p = curve_point(c, motor, i);
        if (!p->status || done[i]) continue;
        rb_puts(b, first && !any ? "" : "; ");
        if (!any) rb_printf(b, "at %s: ", res);
        any = 1;
        int k = 0;
        for (int j = i; j < n; j++) {
            const sw_validate_point *q = curve_point(c, motor, j);
            if (!q->status || done[j] || strcmp(q->r.message, p->r.message)) continue;
            done[j] = 1;
            rb_printf(b, "%s%g", k++ ? ", " : "", point_x(q, motor));
        }
        rb_puts(b, motor ? " rev/s (" : "&deg; (");
        rb_html(b, p->r.message[0] ? p->r.message : "no steady state");
        rb_puts(b, ")");
    }
    return any;
}

static void figure(rb_buf *b, const rv_section *v, int motor)
{
    const sw_validate_result *r = v->res;
    const rb_buf *svg = motor ? &v->fig_motor : &v->fig_slope;
    char base[32], fine[32];
    res_label(base, sizeof base, &r->base);
    res_label(fine, sizeof fine, &r->fine);
    const int n = curve_points(motor);
    const sw_validate_point *p0 = curve_point(&r->base, motor, 0), *pn = curve_point(&r->base, motor, n - 1);
    rb_printf(b, "<figure data-curve=\"%s\">", motor ? "motor" : "slope");
    rb_write(b, svg->s ? svg->s : "", svg->n);
    if (motor)
        rb_printf(b, "<figcaption>Speed over the motor speed, %g&ndash;%g rev/s in steps of %g, at &theta; = %g&deg;",
                  p0->motor_rps, pn->motor_rps, r->base.motor[1].motor_rps - p0->motor_rps, p0->slope / SW_DEG);
    else
        rb_printf(b, "<figcaption>Speed over the slope &theta;, %g&ndash;%g&deg; in steps of %g&deg;, at %g rev/s",
                  p0->slope / SW_DEG, pn->slope / SW_DEG, (r->base.slope[1].slope - p0->slope) / SW_DEG,
                  p0->motor_rps);
    rb_printf(b, ". Solid: %s (the verdicts' numbers)", base);
    if (r->resolution_checked) rb_printf(b, "; dashed: %s (the resolution check)", fine);
    rb_printf(b, ". &#9632;%s: stuck, drawn at speed 0. Vertical lines: %s. ", r->resolution_checked ? "/&#9633;" : "",
              motor ? "the paper's levelling from about 2 rev/s" : "the paper's maximum, between 15 and 20&deg;");
    rb_printf(b, "<span data-missing=\"%s\">", motor ? "motor" : "slope");
    rb_puts(b, "No steady state (left out of the curve): ");
    int any = list_missing(b, &r->base, motor, base, 1);
    if (r->resolution_checked) any |= list_missing(b, &r->fine, motor, fine, !any);
    if (!any) rb_puts(b, "none, every point has one");
    rb_puts(b, ".</span></figcaption></figure>\n");
}

/* One point's speed and state cells. */
static void point_cells(rb_buf *b, const sw_validate_point *p, const char *curve, int i, const char *res, double mg)
{
    char js[40], disp[60];
    if (p->status) snprintf(js, sizeof js, "null");
    else snprintf(js, sizeof js, "%.10g", p->r.speed * 1e3);
    if (p->status) snprintf(disp, sizeof disp, DASH);
    else if (p->r.stuck) snprintf(disp, sizeof disp, "0 (stuck)");
    else snprintf(disp, sizeof disp, "%.4g", p->r.speed * 1e3);
    rb_printf(b, "<td class=\"num%s\" data-curve=\"%s\" data-index=\"%d\" data-res=\"%s\" data-key=\"speed_mm_s\" "
                 "data-value=\"%s\">%s</td>",
              p->status ? " na" : "", curve, i, res, js, disp);
    rb_puts(b, "<td>");
    if (p->status) {
        rb_puts(b, "<span class=\"badge b-fail\">no steady state</span> <span class=\"small\">");
        rb_html(b, p->r.message);
        rb_puts(b, "</span>");
    } else if (p->r.stuck) {
        rb_printf(b, "<span class=\"badge b-stuck\">stuck</span> <span class=\"small\">margin %.3g m g</span>",
                  p->r.stick_margin / mg);
    } else {
        rb_puts(b, "<span class=\"badge b-ok\">moving</span>");
    }
    rb_puts(b, "</td>");
}

static void points_table(rb_buf *b, const rv_section *v)
{
    const sw_validate_result *r = v->res;
    char base[32], fine[32];
    res_label(base, sizeof base, &r->base);
    res_label(fine, sizeof fine, &r->fine);
    double mg = v->d.mass * SW_G;
    rb_printf(b, "<details><summary>the %d points of both curves (speed and state at %s%s%s)</summary>\n",
              SW_VALIDATE_SLOPE_POINTS + SW_VALIDATE_MOTOR_POINTS, base, r->resolution_checked ? " and " : "",
              r->resolution_checked ? fine : "");
    rb_printf(b, "<table class=\"vpoints\"><thead><tr><th>experiment</th><th class=\"num\">slope<br><span "
                 "class=\"unit\">deg</span></th><th class=\"num\">motor<br><span class=\"unit\">rev/s</span></th>"
                 "<th class=\"num\">speed at %s<br><span class=\"unit\">mm/s</span></th><th>state</th>",
              base);
    if (r->resolution_checked)
        rb_printf(b, "<th class=\"num\">speed at %s<br><span class=\"unit\">mm/s</span></th><th>state</th>", fine);
    rb_puts(b, "</tr></thead><tbody>\n");
    for (int motor = 0; motor < 2; motor++)
        for (int i = 0; i < curve_points(motor); i++) {
            const sw_validate_point *p = curve_point(&r->base, motor, i);
            const char *curve = motor ? "motor" : "slope";
            rb_printf(b, "<tr><td>%s</td><td class=\"num\">%g</td><td class=\"num\">%g</td>", curve, p->slope / SW_DEG,
                      p->motor_rps);
            point_cells(b, p, curve, i, "base", mg);
            if (r->resolution_checked) point_cells(b, curve_point(&r->fine, motor, i), curve, i, "fine", mg);
            rb_puts(b, "</tr>\n");
        }
    rb_puts(b, "</tbody></table></details>\n");
}

void rv_write(rb_buf *b, const rv_section *v, int secno)
{
    if (!v || !v->run) return;
    rb_printf(b, "<section id=\"paper\"><h2>%d. Against the paper</h2>\n", secno);
    const sw_validate_result *r = v->res;
    rb_puts(b, "<p>The paper's two experiments (SPEC &sect;8; <code>sidewind validate</code>, docs/validate.md) on "
               "the reference design <b>");
    rb_html(b, v->label);
    rb_puts(b, "</b> (the first candidate) on <b>");
    rb_html(b, v->terrain);
    rb_puts(b, "</b> (the first terrain)");
    if (!r) {
        rb_puts(b, " could not be run: ");
        rb_html(b, v->error);
        rb_puts(b, ".</p>\n</section>\n");
        return;
    }
    const sw_validate_point *s0 = &r->base.slope[0], *sn = &r->base.slope[SW_VALIDATE_SLOPE_POINTS - 1];
    const sw_validate_point *m0 = &r->base.motor[0], *mn = &r->base.motor[SW_VALIDATE_MOTOR_POINTS - 1];
    rb_printf(b, ": speed against slope, %g&ndash;%g&deg; in steps of %g&deg; at %g rev/s, and against motor speed, "
                 "%g&ndash;%g rev/s at %g&deg;; only the design's slope and motor speed are replaced. The paper "
                 "tabulates none of its curves, so each finding is judged in kind: it holds or fails by the rule "
                 "under it, on the model's numbers beside it. A finding that fails is a result of the model, not "
                 "an error.</p>\n",
              s0->slope / SW_DEG, sn->slope / SW_DEG, (r->base.slope[1].slope - s0->slope) / SW_DEG, s0->motor_rps,
              m0->motor_rps, mn->motor_rps, m0->slope / SW_DEG);
    char base[32], fine[32];
    res_label(base, sizeof base, &r->base);
    res_label(fine, sizeof fine, &r->fine);
    rb_printf(b, "<table class=\"paper\" data-design=\"0\" data-terrain=\"0\" data-n-phi=\"%d\" data-n-psi=\"%d\">"
                 "<thead><tr><th>finding</th><th>the paper</th><th>the model (at %s)</th><th>verdict</th></tr>"
                 "</thead><tbody>\n",
              r->base.model.n_phi, r->base.model.n_psi, base);
    for (int i = 0; i < SW_VALIDATE_FINDINGS; i++) finding_row(b, r, &r->findings[i]);
    finding_row(b, r, &r->wave_bound);
    rb_puts(b, "</tbody></table>\n");
    /* the resolution check */
    rb_printf(b, "<p data-resolution-check=\"%s\" data-verdicts-changed=\"%d\">", r->resolution_checked ? "true" : "false",
              r->verdicts_changed);
    if (r->resolution_checked) {
        rb_printf(b, "<b>Resolution:</b> the verdicts were checked at twice the resolution (%s against %s, n_phi "
                     "&times; n_psi): ",
                  fine, base);
        if (!r->verdicts_changed) {
            rb_puts(b, "none changed.");
        } else {
            int k = 0;
            rb_printf(b, "<b>%d changed</b> (", r->verdicts_changed);
            for (int i = 0; i <= SW_VALIDATE_FINDINGS; i++) {
                const sw_validate_finding *f = i < SW_VALIDATE_FINDINGS ? &r->findings[i] : &r->wave_bound;
                if (f->holds_fine == f->holds_base) continue;
                rb_puts(b, k++ ? ", " : "");
                if (f->id) rb_printf(b, "finding %d", f->id);
                else rb_puts(b, "the bound");
            }
            rb_puts(b, "); a verdict holds only if it holds at both.");
        }
    } else {
        rb_printf(b, "<b>Resolution:</b> the verdicts are those at %s only: the check at twice the resolution could "
                     "not be made (",
                  base);
        rb_html(b, v->unchecked);
        rb_puts(b, ").");
    }
    rb_puts(b, "</p>\n<div class=\"figs\">\n");
    figure(b, v, 0);
    figure(b, v, 1);
    rb_puts(b, "</div>\n");
    points_table(b, v);
    sw_model_options def = SW_MODEL_OPTIONS_INIT;
    rb_printf(b, "<p class=\"note\">The same as <code>sidewind validate DESIGN --terrain TERRAIN --n-phi %d --n-psi "
                 "%d</code> with the design and terrain above",
              r->base.model.n_phi, r->base.model.n_psi);
    if (r->base.model.tol != def.tol || r->base.model.n_dir != def.n_dir || r->base.model.max_iter != def.max_iter)
        rb_printf(b, " (here at tol %g, n_dir %d, max_iter %d; the command has its defaults, %g, %d, %d)",
                  r->base.model.tol, r->base.model.n_dir, r->base.model.max_iter, def.tol, def.n_dir, def.max_iter);
    rb_printf(b, ": %ld steady states (the times are under Settings).</p>\n</section>\n", v->solves);
}
