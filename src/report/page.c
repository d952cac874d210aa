/* The report page: the header and navigation, the summary, the candidates'
 * table (design keys and derived quantities), each terrain's table of
 * steady-state quantities with its figures, then the closing sections of
 * sections.c.  The table of the quantities shown per terrain and the
 * values it reads (as eval --json prints them) are here, beside the table
 * that shows them.  A file of its own: this is the page's text; the
 * numbers come from compute.c, the figures from figures.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "report/internal.h"
#include "sidewind/io.h"
#include "sidewind/optimize.h"
#include "sidewind/quantities.h"
#include "sidewind/version.h"

/* ---- eval's keys --------------------------------------------------------------- */

enum { R_NUM = 0, R_BOOL = 1, R_INT = 2, R_G = 3 };
enum { R_BEST_MAX = 4, R_BEST_MIN = 8, R_STATE = 16 };

typedef struct rrow {
    const char *key, *label, *unit;
    int kind, sig, flags;
} rrow;

static const rrow rrows[] = {
    {"speed_mm_s", "speed", "mm/s", R_NUM, 4, R_BEST_MAX | R_STATE},
    {"body_lengths_per_cycle", "body lengths per cycle", "", R_NUM, 4, R_BEST_MAX | R_STATE},
    {"heading_deg", "heading (90 = sideways)", "deg", R_NUM, 4, R_STATE},
    {"lateral_speed_mm_s", "lateral speed v<sub>y</sub>", "mm/s", R_NUM, 4, R_STATE},
    {"axial_speed_mm_s", "axial speed v<sub>x</sub>", "mm/s", R_NUM, 4, R_STATE},
    {"sinkage_mm", "sinkage (shells' lowest point)", "mm", R_NUM, 4, R_STATE},
    {"ride_height_mm", "ride height of the body axis", "mm", R_NUM, 4, R_STATE},
    {"foot_depth_mm", "depth of the feet", "mm", R_NUM, 4, R_STATE},
    {"power_W", "mechanical power P", "W", R_NUM, 4, R_STATE},
    {"torque_Nm", "motor torque P/&omega;", "N m", R_NUM, 4, R_STATE},
    {"cost_of_transport", "cost of transport P/(m g v)", "", R_NUM, 4, R_BEST_MIN | R_STATE},
    {"torque_margin_Nm", "torque margin (motor line)", "N m", R_NUM, 4, R_STATE},
    {"roll_moment_Nm", "roll moment about the body axis", "N m", R_NUM, 4, R_STATE},
    {"roll_moment_mgR", "roll moment / (m g R), R the shell radius", "", R_NUM, 3, R_STATE},
    {"yaw_moment_Nm", "yaw moment about the vertical", "N m", R_NUM, 4, R_STATE},
    {"yaw_moment_mgR", "yaw moment / (m g R)", "", R_NUM, 3, R_STATE},
    {"wave_bound_mm_s", "wave bound A&omega; cos&theta;", "mm/s", R_NUM, 4, 0},
    {"exceeds_wave_bound", "exceeds the wave bound", "", R_BOOL, 0, R_STATE},
    {"stuck", "stuck (cannot start)", "", R_BOOL, 0, R_STATE},
    {"stick_margin_mg", "stick margin (&gt; 0: stuck)", "m g", R_NUM, 3, R_STATE},
    {"converged", "converged (a steady state found)", "", R_BOOL, 0, 0},
    {"iterations", "solver iterations", "", R_INT, 0, 0},
    {"evaluations", "force evaluations", "", R_INT, 0, 0},
    {"residual_N", "force residual", "N", R_NUM, 3, 0},
    {"slope_deg", "slope &theta; of the hole in use", "deg", R_G, 6, 0},
    {"motor_rps", "motor speed", "rev/s", R_G, 6, 0},
    {"mass_g", "mass of the robot", "g", R_G, 6, 0},
};
#define N_RROWS (sizeof rrows / sizeof rrows[0])

/* The value eval --json prints for `key`: the quantities table's
 * (model/quantities.h), so the same bits. */
static double eval_value(const char *key, const sw_design *d, const sw_steady_result *r)
{
    int q = sw_quantity_find(key);
    if (q < 0 || sw_quantity_row((sw_qid)q)->kind == SW_QK_DERIVED) return NAN; /* not eval's */
    return sw_quantity_value((sw_qid)q, d, NULL, r);
}

static void write_header(rb_buf *b, const sw_report *r)
{
    char date[64];
    rh_date_str(date, sizeof date, r->date);
    rb_puts(b, "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
               "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    rb_printf(b, "<meta name=\"generator\" content=\"sidewind %s\">\n<title>", sw_version());
    rb_html(b, r->title);
    rb_puts(b, "</title>\n<style>\n");
    rh_css(b);
    rb_puts(b, "</style>\n</head>\n<body>\n");
    rb_puts(b, "<header class=\"top\"><div class=\"wrap\"><h1>");
    rb_html(b, r->title);
    rb_puts(b, "</h1><p class=\"sub\">");
    rb_printf(b, "%d candidate%s on %d terrain%s", r->nd, r->nd == 1 ? "" : "s", r->nt, r->nt == 1 ? "" : "s");
    rb_puts(b, " (");
    for (int k = 0; k < r->nt; k++) {
        if (k) rb_puts(b, ", ");
        rb_html(b, r->t[k].name);
    }
    rb_puts(b, ")");
    if (r->ns) rb_printf(b, ", %d optimization stud%s", r->ns, r->ns == 1 ? "y" : "ies");
    rb_printf(b, " &middot; sidewind %s &middot; %s</p></div></header>\n", sw_version(), date);
    rb_puts(b, "<nav class=\"toc\"><div class=\"wrap\"><a href=\"#summary\">Summary</a><a href=\"#candidates\">"
               "Candidates</a>");
    for (int k = 0; k < r->nt; k++) {
        rb_printf(b, "<a href=\"#terrain-%d\">", k + 1);
        rb_html(b, r->t[k].name);
        rb_puts(b, "</a>");
    }
    rx_write_nav(b, r);
    rv_write_nav(b, &r->val);
    if (r->ns) rb_puts(b, "<a href=\"#studies\">Studies</a>");
    rb_puts(b, "<a href=\"#parts\">Parts</a><a href=\"#settings\">Settings &amp; reproduction</a></div></nav>\n");
}

static int moving(const tres *q) { return !q->st && q->r.converged && !q->r.stuck; }

static void write_summary(rb_buf *b, const sw_report *r)
{
    rb_puts(b, "<section id=\"summary\"><h2>1. Summary</h2>\n");
    rb_puts(b, "<table class=\"glance\">");
    rb_puts(b, "<thead><tr><th>candidate</th><th class=\"num\">design point</th>");
    for (int k = 0; k < r->nt; k++) {
        rb_puts(b, "<th class=\"num\">speed on ");
        rb_html(b, r->t[k].name);
        rb_puts(b, "<br><span class=\"unit\">mm/s (body lengths per cycle)</span></th>");
    }
    rb_puts(b, "</tr></thead>\n<tbody>\n");
    for (int i = 0; i < r->nd; i++) {
        const cand *c = &r->c[i];
        char hex[8];
        rp_colour_hex(rep_cand_colour(i), hex);
        rb_printf(b, "<tr><td><span class=\"sw\" style=\"background:%s\"></span><b>", hex);
        rb_html(b, c->label);
        rb_printf(b, "</b></td><td class=\"num\">&theta; = %.4g&deg;, %.4g rev/s, %.4g g</td>", rep_deg(c->d.slope),
                  c->d.motor_rps, c->d.mass * 1e3);
        for (int k = 0; k < r->nt; k++) {
            const tres *q = rep_res(r, i, k);
            char v[64], js[64], bl[64];
            double sp = eval_value("speed_mm_s", &c->d, &q->r);
            rh_fmt_json(js, sizeof js, sp);
            rb_printf(b, "<td class=\"num\" data-design=\"%d\" data-terrain=\"%d\" data-key=\"speed_mm_s\" "
                         "data-value=\"%s\">",
                      i, k, js);
            if (moving(q)) {
                rh_fmt_sig(v, sizeof v, sp, 4);
                rh_fmt_sig(bl, sizeof bl, q->r.body_lengths_per_cycle, 3);
                rb_printf(b, "<b>%s</b> <span class=\"small\">(%s)</span>", v, bl);
            } else {
                rh_state_badge(b, q, c->d.mass * G_EVAL);
            }
            rb_puts(b, "</td>");
        }
        rb_puts(b, "</tr>\n");
    }
    rb_puts(b, "</tbody></table>\n<ul class=\"find\">\n");
    for (int k = 0; k < r->nt; k++) {
        int best = -1;
        for (int i = 0; i < r->nd; i++) {
            const tres *q = rep_res(r, i, k);
            if (moving(q) && (best < 0 || q->r.speed > rep_res(r, best, k)->r.speed)) best = i;
        }
        rb_puts(b, "<li>On <b>");
        rb_html(b, r->t[k].name);
        rb_puts(b, "</b>: ");
        if (best < 0) {
            rb_puts(b, "no candidate moves");
        } else {
            const tres *q = rep_res(r, best, k);
            char v[40], bl[40], cot[40], hd[40];
            rh_fmt_sig(v, sizeof v, q->r.speed * 1e3, 4);
            rh_fmt_sig(bl, sizeof bl, q->r.body_lengths_per_cycle, 3);
            rh_fmt_sig(cot, sizeof cot, q->r.cost_of_transport, 3);
            rh_fmt_sig(hd, sizeof hd, rep_deg(q->r.heading), 3);
            rb_puts(b, r->nd > 1 ? "fastest is <b>" : "<b>");
            rb_html(b, r->c[best].label);
            rb_printf(b, "</b>, %s mm/s (%s body lengths per cycle, heading %s&deg;, cost of transport %s)", v, bl, hd,
                      cot);
        }
        int first = 1;
        for (int i = 0; i < r->nd; i++) {
            const tres *q = rep_res(r, i, k);
            if (moving(q)) continue;
            rb_puts(b, first ? "; " : ", ");
            first = 0;
            rb_html(b, r->c[i].label);
            if (!q->st && q->r.stuck) {
                char m[40];
                rh_fmt_sig(m, sizeof m, q->r.stick_margin / (r->c[i].d.mass * G_EVAL), 3);
                rb_printf(b, " is stuck (it cannot start: margin %s m g)", m);
            } else {
                rb_puts(b, " has no steady state (");
                rb_html(b, q->msg[0] ? q->msg : q->r.message);
                rb_puts(b, ")");
            }
        }
        rb_puts(b, ".</li>\n");
    }
    for (int s = 0; s < r->ns; s++) {
        const sw_opt_output *st = &r->s[s];
        char v[40];
        rh_fmt_sig(v, sizeof v, st->best_objective, 5);
        rb_puts(b, "<li>Study <b>");
        rb_html(b, st->name);
        rb_puts(b, "</b> (");
        rb_html(b, st->objective);
        rb_puts(b, "): ");
        if (st->found) {
            rb_printf(b, "best %s = %s", st->objective_quantity, v);
            for (int j = 0; j < st->n_vars; j++) {
                char x[40];
                snprintf(x, sizeof x, "%.6g", st->best_x[j]);
                rb_printf(b, "%s<code>", j ? ", " : " at ");
                rb_html(b, st->var[j]);
                rb_printf(b, "</code> = %s", x);
            }
            rb_printf(b, "%s", st->feasible ? "" : " (no feasible design)");
        } else {
            rb_puts(b, "no valid design found");
        }
        rb_printf(b, ", %ld evaluations.</li>\n", st->evaluations);
    }
    rx_write_summary(b, r);
    rv_write_summary(b, &r->val);
    rb_puts(b, "</ul>\n<p class=\"note\">Speeds are steady states of the DRFM model (docs/model.md) at each "
               "candidate's own slope hole and motor speed. A stuck robot is a genuine steady state with speed 0; "
               "where no steady state exists the tables show no number. Every value in the tables below equals "
               "<code>sidewind eval DESIGN --terrain T --json</code> at the resolution listed under Settings.</p>\n");
    rb_puts(b, "</section>\n");
}

static void design_value(char *buf, size_t cap, const sw_design *d, const sw_key_info *k)
{
    buf[0] = '\0';
    if (k->type == SW_KEY_STRING) {
        snprintf(buf, cap, "%s", d->name);
    } else if (k->type == SW_KEY_LIST) {
        size_t l = 0;
        for (int j = 0; j < d->n_slope_holes && l + 1 < cap; j++) {
            char v[48];
            sw_format_scaled(v, sizeof v, d->slope_holes[j], k->scale);
            l += (size_t)snprintf(buf + l, cap - l, "%s%s", j ? ", " : "", v);
        }
    } else if (sw_design_format_number(buf, cap, d, k->key)) {
        snprintf(buf, cap, "?");
    }
}

/* A design value for reading: numbers (and each number of a list) to 6
 * significant digits (1.5339092210055727 -> 1.53391), text as it is. */
static void copy_text(char *out, size_t cap, const char *v)
{
    size_t n = strlen(v);
    if (n >= cap) n = cap - 1;
    memcpy(out, v, n);
    out[n] = '\0';
}

static void shown_value(char *out, size_t cap, const char *v, const sw_key_info *k)
{
    if (k->type == SW_KEY_STRING) {
        copy_text(out, cap, v);
        return;
    }
    size_t l = 0;
    out[0] = '\0';
    for (const char *p = v; *p && l + 1 < cap;) {
        char *e;
        double x = strtod(p, &e);
        if (e == p) { /* not a number: as it is */
            copy_text(out, cap, v);
            return;
        }
        l += (size_t)snprintf(out + l, cap - l, "%.6g", x);
        p = e;
        while (*p == ',' || *p == ' ') {
            if (l + 1 < cap) out[l++] = *p, out[l] = '\0';
            p++;
        }
    }
}

/* The candidates table's derived quantities (the optimizer's), under a section row of their own. */
static void derived_rows(rb_buf *b, const sw_report *r)
{
    rb_buf drows = {0};
    int ddiff = 0;
    for (size_t qi = 0; qi < sw_opt_quantity_count(); qi++) {
        const sw_opt_quantity_info *q = sw_opt_quantity_at(qi);
        if (q->kind != SW_QTY_DERIVED) continue;
        /* each buildability margin by itself: the parts section's verdict
         * says which fails; the table keeps the least (buildability_margin) */
        if (!strncmp(q->name, "margin.", 7)) continue;
        char js[SW_REPORT_MAX_DESIGNS][48], disp[SW_REPORT_MAX_DESIGNS][48];
        int diff = 0;
        for (int i = 0; i < r->nd; i++) {
            double v = NAN;
            sw_opt_quantity_eval(&v, q->name, &r->c[i].d, NULL);
            rh_fmt_json(js[i], sizeof js[i], v);
            if (!strcmp(q->name, "slope_in_hole_set")) snprintf(disp[i], sizeof disp[i], "%s", v != 0 ? "yes" : "no");
            else if (isfinite(v)) snprintf(disp[i], sizeof disp[i], "%.6g", v);
            else snprintf(disp[i], sizeof disp[i], "n/a");
            diff |= i > 0 && strcmp(disp[i], disp[0]);
        }
        ddiff |= diff;
        rb_printf(&drows, "<tr class=\"%s\"><td class=\"key\">", diff ? "differs" : "same");
        rb_html(&drows, q->name);
        rb_puts(&drows, "</td>");
        rh_td_text(&drows, "help", q->help);
        for (int i = 0; i < r->nd; i++) {
            rb_printf(&drows, "<td class=\"num%s\" data-design=\"%d\" data-key=\"", i > 0 && strcmp(disp[i], disp[0]) ? " diff" : "", i);
            rb_html(&drows, q->name);
            rb_printf(&drows, "\" data-value=\"%s\"", js[i]);
            if (strcmp(js[i], "null") && strcmp(disp[i], js[i]) && strcmp(q->name, "slope_in_hole_set"))
                rb_printf(&drows, " title=\"%s\"", js[i]); /* the value in full */
            rb_puts(&drows, ">");
            rb_html(&drows, disp[i]);
            rb_puts(&drows, "</td>");
        }
        rb_puts(&drows, "</tr>\n");
    }
    rb_printf(b, "<tr class=\"sect%s\"><th colspan=\"%d\">derived (computed from the keys above)</th></tr>\n",
              ddiff ? "" : " same", 2 + r->nd);
    if (drows.s) rb_write(b, drows.s, drows.n);
    rb_free(&drows);
}

static void write_candidates(rb_buf *b, const sw_report *r)
{
    rb_puts(b, "<section id=\"candidates\"><h2>2. Candidates</h2>\n");
    rb_puts(b, "<p>Every design key (file units, as <code>sidewind design show</code> prints them) and every "
               "quantity derived from the design. ");
    if (r->nd > 1) {
        rb_puts(b, "Cells that differ from the first candidate (<b>");
        rb_html(b, r->c[0].label);
        rb_puts(b, "</b>) are <span style=\"background:#fff0b3;font-weight:700;padding:0 3px\">highlighted</span>.");
    }
    rb_puts(b, "</p>\n");
    /* more than two candidates: most rows are the same, so only those that differ are shown at first */
    if (r->nd > 1)
        rb_printf(b, "<input type=\"checkbox\" id=\"onlydiff\" class=\"onlydiff\"%s><label for=\"onlydiff\" "
                     "class=\"onlydiff\">show only the rows that differ</label>\n",
                  r->nd > 2 ? " checked" : "");
    /* many candidates: the table scrolls sideways (its header then no longer sticks) */
    int scroll = r->nd > 5;
    if (scroll) rb_puts(b, "<div class=\"tscroll\">");
    rb_puts(b, "<table class=\"cands\">");
    rh_cand_head(b, r, "<th>key</th><th>meaning</th>", 1);
    rb_puts(b, "<tbody>\n");
    size_t nk = sw_design_key_count();
    /* rows grouped by section; a section row is hidden with its rows when nothing in it differs */
    char sect[64] = "";
    rb_buf rows = {0};
    int sect_diff = 0;
    char vals[SW_REPORT_MAX_DESIGNS][256];
    for (size_t ki = 0; ki <= nk; ki++) {
        const sw_key_info *k = ki < nk ? sw_design_key(ki) : NULL;
        char s[64] = "";
        if (k) {
            const char *dot = strchr(k->key, '.');
            snprintf(s, sizeof s, "%.*s", dot ? (int)(dot - k->key) : 0, k->key);
            if (!dot) snprintf(s, sizeof s, "robot");
            if (!strcmp(k->key, "name")) snprintf(s, sizeof s, "design");
        }
        if (!k || strcmp(s, sect)) {
            if (rows.n) {
                rb_printf(b, "<tr class=\"sect%s\"><th colspan=\"%d\">", sect_diff ? "" : " same", 2 + r->nd);
                rb_html(b, sect);
                rb_puts(b, "</th></tr>\n");
                rb_write(b, rows.s, rows.n);
            }
            rb_free(&rows);
            sect_diff = 0;
            snprintf(sect, sizeof sect, "%s", s);
        }
        if (!k) break;
        int diff = 0;
        for (int i = 0; i < r->nd; i++) {
            design_value(vals[i], sizeof vals[i], &r->c[i].d, k);
            diff |= i > 0 && strcmp(vals[i], vals[0]);
        }
        sect_diff |= diff;
        rb_printf(&rows, "<tr%s><td class=\"key\">", diff ? " class=\"differs\"" : " class=\"same\"");
        rb_html(&rows, k->key);
        rb_puts(&rows, "</td>");
        rh_td_text(&rows, "help", k->help);
        for (int i = 0; i < r->nd; i++) {
            rb_printf(&rows, "<td class=\"num%s\" data-design=\"%d\" data-key=\"", i > 0 && strcmp(vals[i], vals[0]) ? " diff" : "", i);
            rb_html(&rows, k->key);
            rb_puts(&rows, "\" data-value=\"");
            /* as `sidewind design show --json` writes it */
            if (k->type == SW_KEY_STRING) rb_puts(&rows, "&quot;"), rb_html(&rows, vals[i]), rb_puts(&rows, "&quot;");
            else if (k->type == SW_KEY_LIST) rb_puts(&rows, "["), rb_html(&rows, vals[i]), rb_puts(&rows, "]");
            else rb_html(&rows, vals[i]);
            rb_puts(&rows, "\"");
            /* shown to 6 significant digits; the file's value in full in the tooltip */
            char shown[256];
            shown_value(shown, sizeof shown, vals[i], k);
            if (strcmp(shown, vals[i])) rb_puts(&rows, " title=\""), rb_html(&rows, vals[i]), rb_puts(&rows, "\"");
            rb_puts(&rows, ">");
            rb_html(&rows, shown);
            rb_puts(&rows, "</td>");
        }
        rb_puts(&rows, "</tr>\n");
    }
    rb_free(&rows);
    derived_rows(b, r);
    rb_puts(b, scroll ? "</tbody></table></div>\n</section>\n" : "</tbody></table>\n</section>\n");
}

static void terrain_line(rb_buf *b, const sw_terrain *t)
{
    char v[48];
    if (t->has_coefficients) rb_puts(b, "own coefficient set (Li et al. form)");
    else {
        sw_format_scaled(v, sizeof v, t->zeta, 1e6);
        rb_printf(b, "&zeta; = %s N/cm&sup3;", v);
    }
    rb_printf(b, ", C = %.4g, &gamma;<sub>0</sub> = %.4g&deg;, &lambda; = %.4g, &rho;<sub>c</sub> = %.5g kg/m&sup3;, "
                 "&delta;h: k = %.4g, mode %s",
              t->C, t->gamma0 / SW_DEG, t->lambda, t->rho_c, t->dh_k, sw_dh_mode_str(t->dh_mode));
}

static void write_terrain(rb_buf *b, const sw_report *r, int k, int secno)
{
    const sw_terrain *t = &r->t[k];
    rb_printf(b, "<section id=\"terrain-%d\"><h2>%d. Steady state on ", k + 1, secno);
    rb_html(b, t->name);
    rb_puts(b, "</h2>\n<p class=\"note\">");
    terrain_line(b, t);
    rb_puts(b, ". ");
    rb_html(b, t->source);
    rb_puts(b, "</p>\n");
    if (r->nd > 5) rb_puts(b, "<div class=\"tscroll\">");
    rb_printf(b, "<table class=\"results\" data-terrain=\"%d\" data-terrain-name=\"", k);
    rb_html(b, t->name);
    rb_puts(b, "\">");
    rh_cand_head(b, r, "<th>quantity</th><th>unit</th>", 0);
    rb_puts(b, "<tbody>\n<tr><td>state</td><td></td>");
    for (int i = 0; i < r->nd; i++) {
        rb_puts(b, "<td class=\"num\">");
        rh_state_badge(b, rep_res(r, i, k), r->c[i].d.mass * G_EVAL);
        rb_puts(b, "</td>");
    }
    rb_puts(b, "</tr>\n");
    for (size_t ri = 0; ri < N_RROWS; ri++) {
        const rrow *w = &rrows[ri];
        int best = -1;
        double bv = NAN;
        if ((w->flags & (R_BEST_MAX | R_BEST_MIN)) && r->nd > 1)
            for (int i = 0; i < r->nd; i++) {
                const tres *q = rep_res(r, i, k);
                if (!moving(q)) continue;
                double v = eval_value(w->key, &r->c[i].d, &q->r);
                if (!isfinite(v)) continue;
                if (best < 0 || ((w->flags & R_BEST_MAX) ? v > bv : v < bv)) best = i, bv = v;
            }
        rb_printf(b, "<tr><td>%s</td><td class=\"unit\">%s</td>", w->label, w->unit);
        for (int i = 0; i < r->nd; i++) {
            const tres *q = rep_res(r, i, k);
            const sw_design *d = &r->c[i].d;
            double v = eval_value(w->key, d, &q->r);
            int invalid = q->st && q->st != SW_ERR_NO_STEADY; /* no eval output at all */
            char js[48], disp[80];
            const char *cls = "num";
            if (w->kind == R_BOOL) snprintf(js, sizeof js, "%s", invalid ? "null" : v != 0 ? "true" : "false");
            else rh_fmt_json(js, sizeof js, invalid ? NAN : v);
            if (invalid) {
                snprintf(disp, sizeof disp, "\xe2\x80\x94");
                cls = "num na";
            } else if (w->kind == R_BOOL) {
                snprintf(disp, sizeof disp, "%s", v != 0 ? "yes" : "no");
            } else if (w->kind == R_INT) {
                snprintf(disp, sizeof disp, "%.0f", v);
            } else if (w->kind == R_G) {
                snprintf(disp, sizeof disp, "%.6g", v);
            } else if (isnan(v)) {
                const char *why = !strcmp(w->key, "torque_margin_Nm") && q->r.converged ? "n/a (no torque line)"
                                  : !strcmp(w->key, "foot_depth_mm") && q->r.converged ? "n/a (no feet)"
                                                                                      : "\xe2\x80\x94";
                snprintf(disp, sizeof disp, "%s", why);
                cls = "num na";
            } else if (q->r.stuck && !strcmp(w->key, "cost_of_transport")) {
                snprintf(disp, sizeof disp, "\xe2\x88\x9e (stuck)");
            } else if (q->r.stuck && !strcmp(w->key, "heading_deg")) {
                snprintf(disp, sizeof disp, "\xe2\x80\x94 (stuck)");
                cls = "num na";
            } else if (q->r.stuck && !strcmp(w->key, "speed_mm_s")) {
                snprintf(disp, sizeof disp, "0 (stuck)");
            } else {
                rh_fmt_sig(disp, sizeof disp, v, w->sig);
            }
            if (i == best) cls = "num best";
            rb_printf(b, "<td class=\"%s\" data-design=\"%d\" data-key=\"%s\" data-value=\"%s\">", cls, i, w->key, js);
            rb_html(b, disp);
            rb_puts(b, "</td>");
        }
        rb_puts(b, "</tr>\n");
    }
    int anymsg = 0;
    for (int i = 0; i < r->nd; i++) anymsg |= rep_res(r, i, k)->msg[0] || rep_res(r, i, k)->r.message[0];
    if (anymsg) {
        rb_puts(b, "<tr><td>solver message</td><td></td>");
        for (int i = 0; i < r->nd; i++) {
            const tres *q = rep_res(r, i, k);
            rb_printf(b, "<td class=\"help\" data-design=\"%d\" data-key=\"message\">", i);
            rb_html(b, q->r.message[0] ? q->r.message : q->msg);
            rb_puts(b, "</td>");
        }
        rb_puts(b, "</tr>\n");
    }
    rb_puts(b, r->nd > 5 ? "</tbody></table></div>\n" : "</tbody></table>\n");
    if (r->nd > 1) rb_puts(b, "<p class=\"note\">Green: the best moving candidate (fastest; lowest cost of transport).</p>\n");
    /* with an experiments file: what its points are (experiments.c decides which rows are drawn) */
    const char *measured = r->exp ? " &#9671; with a bar: a row of the experiments file (measured mean &plusmn; sd) "
                                    "whose design is the candidate's but for the plot's variable; &#9633;: measured "
                                    "stuck (<a href=\"#measurements\">Against measurements</a>)."
                                  : "";
    rb_puts(b, "<div class=\"figs\">\n<figure>");
    rb_write(b, r->fig_slope[k].s ? r->fig_slope[k].s : "", r->fig_slope[k].n);
    rb_printf(b, "<figcaption>Speed over the slope &theta; of the wave plane, %g&ndash;%g&deg; in steps of %g&deg;, at "
                 "each candidate's motor speed. Markers: the anchor's slope holes; &#9675;: the candidate's design "
                 "point. Speed 0: stuck (a steady state); gaps: no steady state.%s</figcaption></figure>\n",
              r->o.slope_from_deg, r->o.slope_to_deg, r->o.slope_step_deg, measured);
    rb_puts(b, "<figure>");
    rb_write(b, r->fig_rps[k].s ? r->fig_rps[k].s : "", r->fig_rps[k].n);
    rb_printf(b, "<figcaption>Speed over the motor speed, %g&ndash;%g rev/s in steps of %g, at each candidate's slope "
                 "hole. &#9675;: the design point.%s</figcaption></figure>\n",
              r->o.rps_from, r->o.rps_to, r->o.rps_step, measured);
    rb_puts(b, "<figure>");
    rb_write(b, r->fig_cot[k].s ? r->fig_cot[k].s : "", r->fig_cot[k].n);
    rb_printf(b, "<figcaption>Cost of transport P/(m g v) against speed along the motor-speed sweep (%g&ndash;%g "
                 "rev/s) at each candidate's slope: the numbers on the curves are the motor speed in rev/s; stuck "
                 "points (infinite cost) are left out. &#9675;: the design point.</figcaption></figure>\n</div>\n"
                 "</section>\n",
              r->o.rps_from, r->o.rps_to);
}

int rw_page(rb_buf *b, const sw_report *r)
{
    if (!r || !r->computed) return sw__seterr(SW_ERR_INVALID, "report: write after sw_report_compute()");
    write_header(b, r);
    rb_puts(b, "<main><div class=\"wrap\">\n");
    write_summary(b, r);
    write_candidates(b, r);
    int sec = 3;
    for (int k = 0; k < r->nt; k++) write_terrain(b, r, k, sec++);
    if (r->exp) rx_write(b, r, sec++);
    if (r->val.run) rv_write(b, &r->val, sec++);
    if (r->ns) rw_studies(b, r, sec++);
    rw_parts(b, r, sec++);
    rw_settings(b, r, sec++);
    char date[64];
    rh_date_str(date, sizeof date, r->date);
    rb_printf(b, "</div></main>\n<footer><div class=\"wrap\" id=\"end\">sidewind %s &middot; %s &middot; one "
                 "self-contained file: no scripts, nothing loaded from elsewhere.</div></footer>\n</body>\n</html>\n",
              sw_version(), date);
    return b->oom ? sw__seterr(SW_ERR_NOMEM, "out of memory for the page") : SW_OK;
}
