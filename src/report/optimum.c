/* The report's account of an optimize folder's optimum (issue 16): the
 * active bounds and constraints with their advice and slopes (Lagrange
 * multipliers), the five largest elasticities as sentences and the full
 * table of every parameter's d f* / dp, as summary.json's "active" and
 * "sensitivities" say (read back by sw_opt_output_load into
 * s->sensitivity; written by src/optimize/sensitivity.c).  A file of its
 * own: sections.c lays out what a study folder holds, this is the one
 * part of it that is a derivative of the optimum rather than its value. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "report/internal.h"

static void active_table(rb_buf *b, const sw_opt_output *s, const sw_opt_sensitivity *t)
{
    rb_puts(b, "<table class=\"cons\"><thead><tr><th>active at the optimum</th><th>side</th>"
               "<th class=\"num\">value</th><th class=\"num\">bound</th><th class=\"num\">slope d f*/d bound</th>"
               "<th class=\"num\">10&#160;% wider gives</th><th>what to do</th></tr></thead><tbody>\n");
    for (int a = 0; a < t->n_active; a++) {
        const sw_opt_active *ac = &t->active[a];
        rb_puts(b, "<tr><td class=\"key\">");
        rb_html(b, ac->name);
        rb_printf(b, " <span class=\"small\">(%s)</span></td><td>%s</td>", ac->constraint ? "constraint" : "bound",
                  ac->side < 0 ? "lower" : "upper");
        rh_num_cell(b, ac->value, 6);
        rh_num_cell(b, ac->bound, 6);
        rh_num_cell(b, ac->multiplier, 4);
        rh_num_cell(b, ac->widen_gain, 4);
        rh_td_text(b, "", ac->advice);
        rb_puts(b, "</tr>\n");
    }
    rb_puts(b, "</tbody></table>\n");
    rb_puts(b, "<p class=\"small\">The slope is the Lagrange multiplier: how much ");
    rb_html(b, s->objective_quantity);
    rb_puts(b, " would change per unit the bound moves (first order); &#8220;10&#160;% wider&#8221; moves a "
               "variable's bound outwards by a tenth of its range, a constraint's by a tenth of its scale.</p>\n");
}

static void sentences(rb_buf *b, const sw_opt_output *s, const sw_opt_sensitivity *t, const int *idx)
{
    rb_puts(b, "<ul>\n");
    int shown = 0;
    for (int k = 0; k < t->n_params && shown < 5; k++) {
        const sw_opt_sens_param *q = &t->params[idx[k]];
        if (q->kind == 2 || !isfinite(q->elasticity)) continue;
        rb_puts(b, "<li>10&#160;% more <span class=\"key\">");
        rb_html(b, q->name);
        rb_puts(b, "</span> changes ");
        rb_html(b, s->objective_quantity);
        rb_printf(b, " by %+.3g&#160;%% (elasticity %.4g)</li>\n", 10 * q->elasticity, q->elasticity);
        shown++;
    }
    rb_puts(b, "</ul>\n");
}

static void full_table(rb_buf *b, const sw_opt_sensitivity *t, const int *idx)
{
    rb_printf(b, "<details><summary>All %d parameters (%ld evaluations, relative step %g)</summary>\n",
              t->n_params, t->evaluations, t->rel_step);
    rb_puts(b, "<table class=\"cons\"><thead><tr><th>parameter</th><th class=\"num\">value</th>"
               "<th class=\"num\">d f*/dp</th><th class=\"num\">elasticity</th><th>note</th></tr></thead><tbody>\n");
    for (int k = 0; k < t->n_params; k++) {
        const sw_opt_sens_param *q = &t->params[idx[k]];
        rb_puts(b, "<tr><td class=\"key\">");
        rb_html(b, q->name);
        rb_puts(b, "</td>");
        rh_num_cell(b, q->value, 6);
        rh_num_cell(b, q->dfdp, 4);
        rh_num_cell(b, q->elasticity, 4);
        rh_td_text(b, "", q->note);
        rb_puts(b, "</tr>\n");
    }
    rb_puts(b, "</tbody></table></details>\n");
}

void rw_study_optimum(rb_buf *b, const sw_opt_output *s)
{
    const sw_opt_sensitivity *t = s->sensitivity;
    if (!t) return;
    rb_puts(b, "<h4>At the optimum: active bounds and sensitivities</h4>\n");
    if (t->n_active) active_table(b, s, t);
    else rb_puts(b, "<p>No bound or constraint holds the optimum: it is inside every range.</p>\n");
    if (!t->ok) {
        rb_puts(b, "<p class=\"small\">Sensitivities: ");
        rb_html(b, t->message[0] ? t->message : "not computed");
        rb_puts(b, "</p>\n");
        return;
    }
    int *idx = sw__malloc((size_t)(t->n_params > 0 ? t->n_params : 1) * sizeof *idx);
    if (!idx) return;
    sw_opt_sensitivity_order(t, idx);
    rb_puts(b, "<p>The largest elasticities of the optimum (d ln f* / d ln p, first order, with the optimum "
               "re-adjusting to every active constraint):</p>\n");
    sentences(b, s, t, idx);
    full_table(b, t, idx);
    free(idx);
}
