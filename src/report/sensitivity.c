/* The report's table of a case study's global sensitivities (issue 16): for
 * a study database, the first-order Sobol index of every variable for the
 * main quantities on each terrain, with the elementary effects on a full
 * grid (sw_study_gsa_compute, src/study/sensitivity.c).  A file of its own:
 * sections.c lays out what a study folder holds; this reads a database's
 * sample as a whole, which only a case study has. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include <sys/stat.h>

#include "report/internal.h"
#include "sidewind/study.h"

static const char *const main_quantities[] = {"speed_mm_s", "cost_of_transport", "body_lengths_per_cycle",
                                              "power_W", "torque_Nm", "stick_margin_mg"};

/* A row: one quantity's entries, a cell per variable (the largest in bold). */
static void index_row(rb_buf *b, const sw_study_gsa *g, const char *label, const sw_gsa_index *row)
{
    int top = -1;
    for (int i = 0; i < g->n_vars; i++)
        if (isfinite(row[i].s1) && (top < 0 || row[i].s1 > row[top].s1)) top = i;
    rb_puts(b, "<tr><td class=\"key\">");
    rb_html(b, label);
    rb_puts(b, "</td>");
    long n = 0;
    for (int i = 0; i < g->n_vars; i++) {
        const sw_gsa_index *e = &row[i];
        char v[48];
        rh_fmt_sig(v, sizeof v, e->s1, 3);
        int noise = isfinite(e->s1) && e->s1 < 2 * e->floor;
        char se[128] = "";
        if (isfinite(e->se)) {
            char t[48];
            rh_fmt_sig(t, sizeof t, e->se, 2);
            snprintf(se, sizeof se, " <span class=\"small\">&#177; %s</span>", t);
        }
        rb_printf(b, "<td class=\"num%s\">%s%s%s%s%s</td>", isfinite(e->s1) ? "" : " na", i == top ? "<b>" : "", v,
                  i == top ? "</b>" : "", se, noise ? " <span class=\"small\">(noise)</span>" : "");
        if (g->grid) rh_num_cell(b, e->mu_star_range, 3);
        if (e->n > n) n = e->n;
    }
    rb_printf(b, "<td class=\"num\">%ld</td></tr>\n", n);
}

/* One terrain's table (k = n_terrains: the objective, the terrains
 * together): a row per main quantity, a column per variable. */
static void terrain_table(rb_buf *b, const sw_study_gsa *g, int k)
{
    rb_puts(b, "<table class=\"cons\"><thead><tr><th>");
    rb_html(b, k < g->n_terrains ? g->terrain[k] : "the terrains together");
    rb_puts(b, "</th>");
    for (int i = 0; i < g->n_vars; i++) {
        rb_puts(b, "<th class=\"num\">S1 ");
        rb_html(b, g->var[i]);
        rb_puts(b, "</th>");
        if (g->grid) {
            rb_puts(b, "<th class=\"num\">&#956;* &#215; range</th>");
        }
    }
    rb_puts(b, "<th class=\"num\">cases</th></tr></thead><tbody>\n");
    if (k == g->n_terrains) index_row(b, g, g->objective_name, g->objective);
    for (size_t m = 0; m < sizeof main_quantities / sizeof main_quantities[0] && k < g->n_terrains; m++) {
        int q = sw_study_gsa_quantity(g, main_quantities[m]);
        if (q >= 0) index_row(b, g, main_quantities[m], sw_study_gsa_at(g, k, q, 0));
    }
    rb_puts(b, "</tbody></table>\n");
}

void rw_study_sensitivity(rb_buf *b, const sw_opt_output *s)
{
    struct stat sb;
    if (stat(s->dir, &sb) != 0 || !S_ISREG(sb.st_mode)) return; /* an optimize folder: no sample */
    sw_study_gsa *g = NULL;
    if (sw_study_gsa_compute(&g, s->dir) != SW_OK) {
        rb_puts(b, "<p class=\"small\">Global sensitivities: ");
        rb_html(b, sw_errmsg());
        rb_puts(b, "</p>\n");
        sw_errclear();
        return;
    }
    rb_printf(b, "<h4>Global sensitivities</h4>\n<p class=\"small\">First-order Sobol indices S1 = Var(E[Y|X<sub>i</sub>]) "
                 "/ Var(Y) from the %s sample (%ld cases), by binning, &#177; a bootstrap standard error: the share of a quantity's variance over the "
                 "sampled ranges that one variable explains alone (the largest in bold; &#8220;noise&#8221;: below "
                 "twice the estimate's scatter when the quantity does not depend on the variable; &#8212;: too few "
                 "valid cases, under %d for a random sample).",
              g->sample, g->sample_cases, SW_GSA_MIN_CASES);
    if (g->grid)
        rb_puts(b, " &#956;* &#215; range: the mean |elementary effect| of one-step neighbours on the full grid "
                   "times the variable's range, in the quantity's unit.");
    rb_puts(b, " Failed cases are left out:");
    for (int k = 0; k < g->n_terrains; k++) {
        rb_puts(b, k ? "," : "");
        rb_printf(b, " %ld on ", g->excluded[k]);
        rb_html(b, g->terrain[k]);
    }
    rb_puts(b, ". The indices describe this sample's ranges, not the design's sensitivity at one point "
               "(docs/study.md, Global sensitivities).</p>\n");
    for (int k = 0; k <= g->n_terrains; k++) terrain_table(b, g, k);
    sw_study_gsa_free(g);
}
