/* The report's measurements (issue 14): an experiments file
 * (sidewind/experiments.h) read by sw_report_add_experiments(), its rows
 * evaluated on every terrain at the report's model options
 * (sw_experiments_evaluate), the measured points handed to figures.c for
 * the speed-vs-slope and speed-vs-motor-speed plots, and the section
 * "Against measurements": per terrain, a table of every row (measured mean,
 * sd and trials; the model's speed; the residual; whether model and
 * measurement agree on stuck or moving) with chi^2 and the verdict counts.
 * A file of its own: everything the report does with measured data is
 * here; the model's numbers come from the experiments module, nothing is
 * judged again. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "report/internal.h"
#include "sidewind/experiments.h"
#include "sidewind/quantities.h"
#include "sidewind/report.h"

#define DASH "\xe2\x80\x94"   /* — */
#define PM "\xc2\xb1"         /* ± */
#define CHI "\xcf\x87"        /* χ */

/* ---- input ------------------------------------------------------------------ */

int sw_report_add_experiments(sw_report *r, const char *path)
{
    if (!r || !path || !*path) return sw__seterr(SW_ERR_INVALID, "sw_report_add_experiments: no file");
    sw_experiments *e = sw__calloc(1, sizeof *e);
    if (!e) return sw__seterr(SW_ERR_NOMEM, "out of memory for the experiments");
    int st = sw_experiments_load(e, path);
    if (st) {
        free(e);
        return st; /* the reader's message, file:line:column */
    }
    if (r->computed) rep_free_computed(r);
    if (r->exp) {
        sw_experiments_free(r->exp);
        free(r->exp);
    }
    r->exp = e;
    return SW_OK;
}

/* ---- which rows a candidate's plots show --------------------------------------- */

/* Equal design values: the same file value, up to the rounding of a unit
 * conversion (a value set from a file and one set by sw_design_set differ
 * by an ulp at most). */
static int same_value(double a, double b)
{
    if (a == b) return 1;
    return isfinite(a) && isfinite(b) && fabs(a - b) <= 1e-12 * fmax(fabs(a), fabs(b));
}

int rx_row_belongs(const sw_experiment *e, const sw_design *d, const char *except)
{
    size_t nk = sw_design_key_count();
    for (size_t k = 0; k < nk; k++) {
        const sw_key_info *ki = sw_design_key(k);
        if (!ki || (ki->type != SW_KEY_NUMBER && ki->type != SW_KEY_INTEGER)) continue;
        if (except && !strcmp(ki->key, except)) continue;
        double a, b;
        if (sw_design_get(&e->design, ki->key, &a) || sw_design_get(d, ki->key, &b)) {
            sw_errclear();
            return 0;
        }
        if (!same_value(a, b)) return 0;
    }
    return 1;
}

static const char *plot_key(int motor) { return motor ? "motor.speed_rps" : "anchor.slope_deg"; }

int rx_plot_points(const sw_report *r, int i, int motor, double *x, double *y, double *err, int *tag, int *stuck)
{
    const sw_experiments *e = r->exp;
    if (!e || !r->exp_member) return 0;
    int n = 0;
    for (size_t j = 0; j < e->n; j++) {
        const sw_experiment *w = &e->row[j];
        if (!(r->exp_member[j * (size_t)r->nd + (size_t)i] & (motor ? 2 : 1))) continue;
        double v;
        if (sw_design_get(&w->design, plot_key(motor), &v)) {
            sw_errclear();
            continue;
        }
        x[n] = v;
        y[n] = w->stuck ? 0.0 : w->speed * 1e3;
        err[n] = w->stuck ? NAN : w->speed_sd * 1e3;
        tag[n] = w->line;
        stuck[n] = w->stuck;
        n++;
    }
    return n;
}

/* ---- computing -------------------------------------------------------------------- */

void rx_free_computed(sw_report *r)
{
    free(r->exp_member);
    r->exp_member = NULL;
    for (int k = 0; k < SW_REPORT_MAX_TERRAINS; k++) {
        free(r->exp_t[k].ev);
        memset(&r->exp_t[k], 0, sizeof r->exp_t[k]);
    }
}

int rx_compute(sw_report *r, int threads)
{
    rx_free_computed(r);
    const sw_experiments *e = r->exp;
    if (!e) return SW_OK;
    /* which rows each candidate's plots show (the rule of rx_row_belongs), once */
    r->exp_member = sw__calloc(e->n * (size_t)r->nd + 1, 1);
    if (!r->exp_member) return sw__seterr(SW_ERR_NOMEM, "out of memory for the experiments");
    for (size_t j = 0; j < e->n; j++)
        for (int i = 0; i < r->nd; i++)
            r->exp_member[j * (size_t)r->nd + (size_t)i] =
                (unsigned char)(rx_row_belongs(&e->row[j], &r->c[i].d, plot_key(0)) |
                                2 * rx_row_belongs(&e->row[j], &r->c[i].d, plot_key(1)));
    for (int k = 0; k < r->nt; k++) {
        rx_terrain *x = &r->exp_t[k];
        x->ev = sw__calloc(e->n ? e->n : 1, sizeof *x->ev);
        if (!x->ev) return sw__seterr(SW_ERR_NOMEM, "out of memory for the experiments");
        x->st = sw_experiments_evaluate(e, &r->t[k], &r->o.model, threads, x->ev);
        if (x->st == SW_ERR_NOMEM) return x->st;
        /* a row without a steady state is shown as such, not an error of the page */
        snprintf(x->msg, sizeof x->msg, "%s", x->st ? sw_errmsg() : "");
        sw_errclear();
        x->chi2 = sw_experiments_chi2(e, x->ev);
        x->n_res = sw_experiments_residual_count(e);
        for (size_t j = 0; j < e->n; j++) {
            x->verdicts_ok += x->ev[j].verdict_ok != 0;
            if (e->row[j].stuck) {
                x->stuck_total++;
                x->stuck_ok += x->ev[j].verdict_ok != 0;
            }
        }
        r->stats.solves += (long)e->n;
    }
    return SW_OK;
}

/* ---- the page ----------------------------------------------------------------------- */

void rx_write_nav(rb_buf *b, const sw_report *r)
{
    if (r->exp) rb_puts(b, "<a href=\"#measurements\">Against measurements</a>");
}

static void chi2_text(char *out, size_t cap, const rx_terrain *x)
{
    char c[48], cn[48];
    rh_fmt_sig(c, sizeof c, x->chi2, 4);
    rh_fmt_sig(cn, sizeof cn, x->n_res ? x->chi2 / (double)x->n_res : NAN, 3);
    snprintf(out, cap, CHI "\xc2\xb2/dof = %s (" CHI "\xc2\xb2 = %s, %zu residuals)", cn, c, x->n_res);
}

static const char *file_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

void rx_write_summary(rb_buf *b, const sw_report *r)
{
    const sw_experiments *e = r->exp;
    if (!e) return;
    rb_puts(b, "<li><a href=\"#measurements\">Against measurements</a> (<code>");
    rb_html(b, file_name(e->path));
    rb_printf(b, "</code>, %zu row%s): ", e->n, e->n == 1 ? "" : "s");
    for (int k = 0; k < r->nt; k++) {
        const rx_terrain *x = &r->exp_t[k];
        char c[160];
        chi2_text(c, sizeof c, x);
        rb_puts(b, k ? "; on " : "on ");
        rb_html(b, r->t[k].name);
        rb_puts(b, " ");
        rb_html(b, c);
        rb_printf(b, ", %d of %zu rows agree on stuck or moving", x->verdicts_ok, e->n);
    }
    rb_puts(b, ".</li>\n");
}

/* As JSON writes a string, for a data-value attribute (escaped for HTML by rb_html). */
static void json_attr(rb_buf *b, const char *s)
{
    char tmp[2200];
    size_t l = 0;
    tmp[l++] = '"';
    for (; *s && l + 8 < sizeof tmp; s++) {
        unsigned char c = (unsigned char)*s;
        if (c == '"' || c == '\\') tmp[l++] = '\\', tmp[l++] = (char)c;
        else if (c < 0x20) l += (size_t)snprintf(tmp + l, sizeof tmp - l, "\\u%04x", c);
        else tmp[l++] = (char)c;
    }
    tmp[l++] = '"';
    tmp[l] = '\0';
    rb_html(b, tmp);
}

static void num_td(rb_buf *b, const char *key, double v, const char *shown, const char *cls)
{
    char js[48];
    rh_fmt_json(js, sizeof js, v);
    rb_printf(b, "<td class=\"%s\" data-key=\"%s\" data-value=\"%s\">", cls ? cls : "num", key, js);
    rb_html(b, shown);
    rb_puts(b, "</td>");
}

/* The value `sidewind eval --json` prints for `key` (the quantities table, as page.c reads it). */
static double eval_key(const char *key, const sw_design *d, const sw_steady_result *m)
{
    int q = sw_quantity_find(key);
    return q < 0 ? NAN : sw_quantity_value((sw_qid)q, d, NULL, m);
}

static void design_td(rb_buf *b, const sw_experiment *w)
{
    rb_puts(b, "<td data-key=\"design\" data-value=\"");
    json_attr(b, w->design_path);
    rb_puts(b, "\"><b>");
    rb_html(b, w->design.name[0] ? w->design.name : "design");
    rb_puts(b, "</b>");
    if (w->design_path[0]) {
        rb_puts(b, " <span class=\"small\">");
        rb_html(b, file_name(w->design_path));
        rb_puts(b, "</span>");
    } else {
        rb_puts(b, " <span class=\"small\">(embedded default)</span>");
    }
    for (int o = 0; o < w->n_overrides; o++) {
        double v = NAN;
        char t[96];
        if (sw_design_get(&w->design, w->override_key[o], &v)) sw_errclear();
        snprintf(t, sizeof t, "%s%.48s = %.6g", o ? ", " : "; ", w->override_key[o], v);
        rb_puts(b, "<span class=\"key\">");
        rb_html(b, t);
        rb_puts(b, "</span>");
    }
    rb_puts(b, "</td>");
}

static int any_heading(const sw_experiments *e)
{
    for (size_t j = 0; j < e->n; j++)
        if (isfinite(e->row[j].heading)) return 1;
    return 0;
}

static void write_row(rb_buf *b, const sw_experiment *w, const sw_experiment_eval *v, int headings)
{
    const sw_steady_result *m = &v->model;
    int solved = v->status == SW_OK;
    rb_printf(b, "<tr class=\"%s\" data-line=\"%d\">", v->verdict_ok ? "agree" : "disagree", w->line);
    rb_printf(b, "<td class=\"num\" data-key=\"line\" data-value=\"%d\">%d</td>", w->line, w->line);
    design_td(b, w);
    char s[96], t[64];
    double slope = eval_key("slope_deg", &w->design, NULL), rps = eval_key("motor_rps", &w->design, NULL);
    snprintf(s, sizeof s, "%.6g", slope);
    num_td(b, "slope_deg", slope, s, NULL);
    snprintf(s, sizeof s, "%.6g", rps);
    num_td(b, "motor_rps", rps, s, NULL);
    rh_fmt_sig(s, sizeof s, w->speed * 1e3, 4);
    num_td(b, "measured_speed_mm_s", w->speed * 1e3, w->stuck ? "0 (stuck)" : s, NULL);
    rh_fmt_sig(t, sizeof t, w->speed_sd * 1e3, 3);
    snprintf(s, sizeof s, PM "%s", t);
    num_td(b, "sd_mm_s", w->speed_sd * 1e3, s, NULL);
    rb_printf(b, "<td class=\"num\" data-key=\"trials\" data-value=\"%d\">%d</td>", w->trials, w->trials);
    /* the model: as eval --json prints it (null without a steady state) */
    double sp = solved || v->status == SW_ERR_NO_STEADY ? eval_key("speed_mm_s", &w->design, m) : NAN;
    if (!solved || !isfinite(sp))
        snprintf(s, sizeof s, DASH " (%s)", v->stick_slip ? "stick-slip" : v->status == SW_ERR_NO_STEADY ? "no steady state" : "failed");
    else if (m->stuck) snprintf(s, sizeof s, "0 (stuck)");
    else rh_fmt_sig(s, sizeof s, sp, 4);
    num_td(b, "speed_mm_s", solved ? sp : NAN, s, solved ? "num" : "num na");
    rb_printf(b, "<td data-key=\"stuck\" data-value=\"%s\">%s</td>", !solved ? "null" : m->stuck ? "true" : "false",
              v->stick_slip ? "stick-slip" : !solved ? DASH : m->stuck ? "stuck" : "moving");
    rh_fmt_sig(s, sizeof s, v->residual, 3);
    num_td(b, "residual", v->residual, isfinite(v->residual) ? s : DASH, isfinite(v->residual) ? "num" : "num na");
    if (headings) {
        double hm = isfinite(w->heading) ? w->heading / SW_DEG : NAN;
        rh_fmt_sig(s, sizeof s, hm, 4);
        num_td(b, "measured_heading_deg", hm, isfinite(hm) ? s : DASH, isfinite(hm) ? "num" : "num na");
        double h = solved ? eval_key("heading_deg", &w->design, m) : NAN;
        rh_fmt_sig(s, sizeof s, h, 4);
        num_td(b, "heading_deg", h, isfinite(h) ? s : DASH, isfinite(h) ? "num" : "num na");
        rh_fmt_sig(s, sizeof s, v->heading_residual, 3);
        num_td(b, "heading_residual", v->heading_residual, isfinite(v->heading_residual) ? s : DASH,
               isfinite(v->heading_residual) ? "num" : "num na");
    }
    const char *why = v->verdict_ok ? "agree"
                      : v->stick_slip ? "disagree: the model starts (stick-slip)"
                      : !solved     ? "no model state"
                      : w->stuck    ? "disagree: the model moves"
                                    : "disagree: the model is stuck";
    rb_printf(b, "<td data-key=\"verdict_ok\" data-value=\"%s\"><span class=\"badge %s\">%s</span></td></tr>\n",
              v->verdict_ok ? "true" : "false", v->verdict_ok ? "b-ok" : "b-fail", why);
}

static void write_terrain_table(rb_buf *b, const sw_report *r, int k)
{
    const sw_experiments *e = r->exp;
    const rx_terrain *x = &r->exp_t[k];
    int headings = any_heading(e);
    rb_printf(b, "<h3 id=\"measurements-%d\">On ", k + 1);
    rb_html(b, r->t[k].name);
    rb_puts(b, "</h3>\n");
    char c[160];
    chi2_text(c, sizeof c, x);
    rb_printf(b, "<p data-terrain=\"%d\" data-chi2=\"", k);
    char js[48];
    rh_fmt_json(js, sizeof js, x->chi2);
    rb_printf(b, "%s\" data-residuals=\"%zu\" data-verdicts-ok=\"%d\" data-rows=\"%zu\" data-stuck-ok=\"%d\" "
                 "data-stuck-total=\"%d\"><b>",
              js, x->n_res, x->verdicts_ok, e->n, x->stuck_ok, x->stuck_total);
    rb_html(b, c);
    rb_printf(b, "</b>; %d of %zu rows agree on stuck or moving (of the %d measured stuck, %d).", x->verdicts_ok, e->n,
              x->stuck_total, x->stuck_ok);
    if (x->st) {
        rb_puts(b, " <span class=\"small\">Not every row solved: ");
        rb_html(b, x->msg);
        rb_puts(b, "</span>");
    }
    rb_puts(b, "</p>\n<div class=\"tscroll\">");
    rb_printf(b, "<table class=\"experiments\" data-terrain=\"%d\" data-terrain-name=\"", k);
    rb_html(b, r->t[k].name);
    rb_puts(b, "\"><thead><tr><th class=\"num\">line</th><th>design</th><th class=\"num\">slope<br><span "
               "class=\"unit\">deg</span></th><th class=\"num\">motor<br><span class=\"unit\">rev/s</span></th>"
               "<th class=\"num\">measured<br><span class=\"unit\">mm/s</span></th><th class=\"num\">sd<br><span "
               "class=\"unit\">mm/s</span></th><th class=\"num\">n</th><th class=\"num\">model<br><span "
               "class=\"unit\">mm/s</span></th><th>model state</th><th class=\"num\">residual<br><span "
               "class=\"unit\">(model &minus; measured)/&sigma;</span></th>");
    if (headings)
        rb_puts(b, "<th class=\"num\">heading measured<br><span class=\"unit\">deg</span></th><th class=\"num\">"
                   "heading model<br><span class=\"unit\">deg</span></th><th class=\"num\">heading residual</th>");
    rb_puts(b, "<th>stuck / moving</th></tr></thead>\n<tbody>\n");
    for (size_t j = 0; j < e->n; j++) write_row(b, &e->row[j], &x->ev[j], headings);
    rb_puts(b, "</tbody></table></div>\n");
}

void rx_write(rb_buf *b, const sw_report *r, int secno)
{
    const sw_experiments *e = r->exp;
    if (!e) return;
    rb_printf(b, "<section id=\"measurements\"><h2>%d. Against measurements</h2>\n<p>", secno);
    rb_printf(b, "%zu row%s of <code>", e->n, e->n == 1 ? "" : "s");
    rb_html(b, e->path);
    rb_printf(b, "</code> <span class=\"small\">(sha256 %.16s&hellip;)</span>, each solved at the report's resolution "
                 "on every terrain, as <code>sidewind eval</code> would solve its design at its slope and motor "
                 "speed (the model column equals <code>eval --json</code>'s <code>speed_mm_s</code>). "
                 "&sigma; = sd/&radic;n; a measured stuck row counts 0 when the model is stuck too, and a row where "
                 "model and measurement disagree on stuck or moving counts by the model's speed or stick margin "
                 "(docs/experiments.md). " CHI "&sup2;/dof divides by the number of residuals: nothing is fitted "
                 "here (<code>sidewind terrain fit</code> fits a terrain to these rows).</p>\n",
              e->sha256);
    int ns = 0, nm = 0;
    for (size_t j = 0; j < e->n; j++) {
        int s = 0;
        for (int i = 0; i < r->nd; i++) s |= r->exp_member[j * (size_t)r->nd + (size_t)i];
        ns += s & 1, nm += (s & 2) != 0;
    }
    rb_printf(b, "<p class=\"note\">On the plots of each terrain: %d row%s on speed vs slope, %d on speed vs motor "
                 "speed, the rows whose design is a candidate's in every numeric design key but the plot's "
                 "variable (the name aside); &#9671; with a bar: the measured mean &plusmn; sd, &#9633;: measured "
                 "stuck (at 0), in the candidate's colour.</p>\n",
              ns, ns == 1 ? "" : "s", nm);
    for (int k = 0; k < r->nt; k++) write_terrain_table(b, r, k);
    rb_puts(b, "</section>\n");
}
