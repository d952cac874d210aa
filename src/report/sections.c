/* The page's closing sections: the optimization studies (their tables and
 * figures), the printable parts (manifest tables and renders) and the
 * model settings with what reproduces the page.  A file of its own: these
 * sections show what other commands wrote (sw_opt_output, sw_parts_manifest)
 * and the settings, not the steady states of page.c. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parts/internal.h"
#include "report/internal.h"
#include "sidewind/io.h"
#include "sidewind/version.h"

void rw_studies(rb_buf *b, const sw_report *r, int secno)
{
    if (!r->ns) return;
    rb_printf(b, "<section id=\"studies\"><h2>%d. Optimization studies</h2>\n", secno);
    for (int si = 0; si < r->ns; si++) {
        const sw_opt_output *s = &r->s[si];
        if (s->front) { /* a Pareto front: its own rows, figure and table (front.c) */
            rw_study_front(b, r, si);
            continue;
        }
        rb_printf(b, "<h3 id=\"study-%d\">Study ", si + 1);
        rb_html(b, s->name);
        rb_puts(b, " <span class=\"file\" style=\"display:inline\">");
        rh_path(b, s->dir);
        rb_puts(b, "</span></h3>\n<table class=\"study\"><tbody>\n");
        rb_puts(b, "<tr><td>objective</td>");
        rh_td_text(b, "", s->objective);
        rb_puts(b, "</tr>\n<tr><td>terrains (weight)</td><td>");
        for (int k = 0; k < s->n_terrains; k++) {
            rb_puts(b, k ? ", " : "");
            rb_html(b, s->terrain[k]);
            rb_printf(b, " (%.3g, dh %s)", s->weight[k], s->terrain_dh[k]);
        }
        rb_puts(b, "</td></tr>\n<tr><td>algorithm</td>");
        char alg[600];
        snprintf(alg, sizeof alg, "%s; constraints %s; discrete variables: %s", s->algorithm, s->constraint_handling,
                 s->discrete);
        rh_td_text(b, "", alg);
        rb_puts(b, "</tr>\n<tr><td>best</td><td>");
        if (s->found) {
            char v[48];
            rh_fmt_sig(v, sizeof v, s->best_objective, 6);
            rb_printf(b, "<b>%s = %s</b>", s->objective_quantity, v);
            for (int j = 0; j < s->n_vars; j++) {
                snprintf(v, sizeof v, "%.6g", s->best_x[j]);
                rb_puts(b, j ? ", " : " at ");
                rb_html(b, s->var[j]);
                rb_printf(b, " = %s", v);
            }
            rb_printf(b, " (evaluation %ld, %s%s)", s->best_evaluation, s->best_status,
                      s->feasible ? "" : ", violates a constraint");
        } else {
            rb_puts(b, "none (no valid design)");
        }
        rb_puts(b, "</td></tr>\n<tr><td>evaluations</td>");
        /* what the study did not record (a case-study database has no seed or
         * tolerance; an older summary no counts) is said so, not shown as -1 or nan */
        char ev[300];
        size_t l = (size_t)snprintf(ev, sizeof ev, "%ld", s->evaluations);
        if (s->failed >= 0 && s->infeasible >= 0 && s->stuck >= 0)
            l += (size_t)snprintf(ev + l, sizeof ev - l, " (%ld failed, %ld infeasible, %ld stuck)", s->failed,
                                  s->infeasible, s->stuck);
        if (isfinite(s->wall_time) && l < sizeof ev) l += (size_t)snprintf(ev + l, sizeof ev - l, " in %.3g s", s->wall_time);
        if (l < sizeof ev) {
            if (s->seed >= 0) snprintf(ev + l, sizeof ev - l, ", seed %ld", s->seed);
            else snprintf(ev + l, sizeof ev - l, ", seed not set");
        }
        rh_td_text(b, "", ev);
        rb_puts(b, "</tr>\n<tr><td>stop</td>");
        rh_td_text(b, "", s->stop_reason[0] ? s->stop_reason : "not recorded");
        rb_puts(b, "</tr>\n<tr><td>resolution</td><td>");
        if (s->n_phi > 0 && s->n_psi > 0) rb_printf(b, "n_phi %d, n_psi %d", s->n_phi, s->n_psi);
        else rb_puts(b, "n_phi, n_psi not recorded");
        if (isfinite(s->tol)) rb_printf(b, ", tol %g", s->tol);
        else rb_puts(b, ", tol not set (the solver's default)");
        rb_puts(b, "</td></tr>\n");
        rb_puts(b, "</tbody></table>\n");
        if (s->n_constraints) {
            rb_puts(b, "<table class=\"cons\"><thead><tr><th>constraint</th><th class=\"num\">min</th>"
                       "<th class=\"num\">max</th><th class=\"num\">value at the best</th><th>holds</th></tr></thead><tbody>\n");
            for (int j = 0; j < s->n_constraints; j++) {
                const sw_opt_output_constraint *c = &s->cons[j];
                rb_puts(b, "<tr><td class=\"key\">");
                rb_html(b, c->quantity);
                if (c->implicit) rb_puts(b, " <span class=\"small\">(implicit)</span>");
                rb_puts(b, "</td>");
                rh_num_cell(b, c->min, 6);
                rh_num_cell(b, c->max, 6);
                rh_num_cell(b, c->value, 6);
                rb_printf(b, "<td>%s</td></tr>\n", !c->applies ? "n/a" : c->holds ? "yes" : "<b>no</b>");
            }
            rb_puts(b, "</tbody></table>\n");
        }
        rw_study_optimum(b, s); /* active bounds, sensitivities (optimum.c) */
        rw_study_sensitivity(b, s);
        rb_puts(b, "<div class=\"figs\">\n<figure>");
        rb_write(b, r->fig_conv[si].s ? r->fig_conv[si].s : "", r->fig_conv[si].n);
        rb_printf(b, "<figcaption>The optimizer's convergence: %s of every evaluation in the history's order "
                     "(stages start, global, local, gradient), and the best feasible value so far. Failed "
                     "evaluations (invalid designs, no steady state) have no objective and are not drawn.</figcaption>"
                     "</figure>\n",
                  s->objective_quantity);
        for (int q = 0; q < r->n_pts[si]; q++) {
            rb_puts(b, "<figure>");
            rb_write(b, r->fig_pts[si][q].s ? r->fig_pts[si][q].s : "", r->fig_pts[si][q].n);
            rb_puts(b, "<figcaption>Explored points (");
            rb_html(b, r->pts_axes[si][q]);
            rb_puts(b, s->n_vars > 1 ? "), coloured by the objective; &#215;: infeasible or failed; &#9733;: the best."
                                     : "); &#9733;: the best.");
            rb_puts(b, "</figcaption></figure>\n");
        }
        rb_puts(b, "</div>\n");
    }
    rb_puts(b, "</section>\n");
}

/* Whether candidate c's design can be printed as its parts were exported:
 * every buildability margin of its design holds (the printer's bed among
 * them), in export's words when one fails (sw_parts_geometry's message);
 * and whether the parts on disk are of this design (the manifest's design
 * hash).  Returns 1 printable, 0 not (why says so). */
static int design_printable(const cand *c, char *why, size_t cap)
{
    why[0] = '\0';
    sw_parts_margin m[SW_PARTS_MAX_MARGINS];
    size_t n = 0;
    int failed = -1;
    if (sw_parts_margins(&c->d, m, SW_PARTS_MAX_MARGINS, &n, &failed) != SW_OK) {
        snprintf(why, cap, "%s", sw_errmsg());
        sw_errclear();
        return 0;
    }
    if (failed >= 0) {
        sw_part_geometry g;
        if (sw_parts_geometry(&g, &c->d) != SW_OK) snprintf(why, cap, "%s", sw_errmsg());
        else snprintf(why, cap, "margin %s = %.4g %s fails", m[failed].name, m[failed].value, m[failed].unit);
        sw_errclear();
        return 0;
    }
    char h[65];
    if (c->parts->design_sha256[0] && parts_design_sha256(&c->d, h) == SW_OK &&
        strcmp(h, c->parts->design_sha256)) {
        snprintf(why, cap, "these files were exported from another version of the design (design_sha256 %.12s, "
                           "this design's %.12s): export it again", c->parts->design_sha256, h);
        return 0;
    }
    return 1;
}

/* The badge of one part: what its checks, the design's margins and the bed say. */
static void part_badge(rb_buf *b, const sw_parts_manifest_part *q, int printable, const char *fail_name)
{
    if (!q->checks_known) {
        rb_puts(b, "<td class=\"na\">not given</td>");
        return;
    }
    const char *bad = !q->checks_ok ? q->checks : NULL;
    char fit[96];
    if (!bad && isfinite(q->bed_room_mm) && q->bed_room_mm < 0) {
        snprintf(fit, sizeof fit, "does not fit the bed (%.1f mm short)", -q->bed_room_mm);
        bad = fit;
    }
    if (!bad && !printable) bad = fail_name;
    if (bad) {
        rb_puts(b, "<td><span class=\"badge b-fail\">");
        rb_html(b, bad);
        rb_puts(b, "</span></td>");
        return;
    }
    rb_puts(b, "<td><span class=\"badge b-ok\">printable</span>");
    if (q->supports_needed == 1) rb_puts(b, " <span class=\"small\">with supports</span>");
    rb_puts(b, "</td>");
}

/* How the part prints: the face down, its first layer and the overhang. */
static void part_print_cell(rb_buf *b, const sw_parts_manifest_part *q)
{
    if (!isfinite(q->first_layer_mm2)) {
        rh_td_text(b, "na", "\xe2\x80\x94");
        return;
    }
    rb_puts(b, "<td class=\"small\">");
    if (q->pose[0]) rb_html(b, q->pose);
    rb_printf(b, "; first layer %.0f mm&sup2;", q->first_layer_mm2);
    if (isfinite(q->overhang_mm2)) rb_printf(b, ", overhang %.0f mm&sup2;", q->overhang_mm2);
    if (q->supports_needed >= 0) rb_printf(b, "; supports %s", q->supports_needed ? "needed" : "none");
    rb_puts(b, "</td>");
}

void rw_parts(rb_buf *b, const sw_report *r, int secno)
{
    rb_printf(b, "<section id=\"parts\"><h2>%d. Printable parts</h2>\n", secno);
    int any = 0;
    for (int i = 0; i < r->nd; i++) {
        const cand *c = &r->c[i];
        if (!c->parts) continue;
        any = 1;
        const sw_parts_manifest *p = c->parts;
        rb_printf(b, "<h3 id=\"parts-%d\">", i + 1);
        rb_html(b, c->label);
        rb_puts(b, " <span class=\"file\" style=\"display:inline\">");
        rh_path(b, p->path);
        rb_puts(b, "</span></h3>\n<p class=\"note\">");
        rb_html(b, p->generator[0] ? p->generator : "generator not given");
        if (isfinite(p->tolerance_mm)) rb_printf(b, ", chord tolerance %g mm", p->tolerance_mm);
        if (isfinite(p->angle_deg)) rb_printf(b, ", %g&deg; per facet at most", p->angle_deg);
        if (isfinite(p->density)) rb_printf(b, ", material %g g/cm&sup3;", p->density);
        if (isfinite(p->total_g)) {
            rb_printf(b, ". Mass: printed %.4g g + motor %.4g g = <b>%.4g g</b> (the design's mass_g: %.4g g)",
                      p->printed_g, p->motor_g, p->total_g, c->d.mass * 1e3);
        }
        if (isfinite(p->bend_needed_deg) && isfinite(p->bend_allowed_deg))
            rb_printf(b, ". Bend between shells: %.2f&deg; needed, %.2f&deg; allowed", p->bend_needed_deg,
                      p->bend_allowed_deg);
        rb_puts(b, ".</p>\n");
        /* the verdict: printable only when every margin holds and every part
         * fits the printer, else what fails in export's words */
        char why[1200];
        int printable = design_printable(c, why, sizeof why);
        char fail_name[96] = "not printable";
        if (!printable) {
            const char *mg = strstr(why, "[margin ");
            if (mg) snprintf(fail_name, sizeof fail_name, "fails %.*s", (int)strcspn(mg + 8, " ="), mg + 8);
            rb_puts(b, "<p><span class=\"badge b-fail\">not printable</span> ");
            rb_html(b, why);
            rb_puts(b, "</p>\n");
        } else {
            rb_printf(b, "<p><span class=\"badge b-ok\">printable</span> every buildability margin holds");
            if (isfinite(p->bed_mm[0]))
                rb_printf(b, " and every part fits the %g &times; %g &times; %g mm bed", p->bed_mm[0], p->bed_mm[1],
                          p->bed_mm[2]);
            rb_puts(b, ".</p>\n");
        }
        if (p->rod_segments > 1) {
            rb_printf(b, "<p class=\"note\">The rod prints in %d segments: ", p->rod_segments);
            rb_html(b, p->how_to_join[0] ? p->how_to_join : "see parts.json's rod_split");
            rb_puts(b, ".</p>\n");
        }
        rb_puts(b, "<table class=\"manifest\"><thead><tr><th>part</th><th>file</th><th>format</th>"
                   "<th class=\"num\">count</th><th class=\"num\">triangles</th><th class=\"num\">volume<br>"
                   "<span class=\"unit\">mm&sup3;</span></th><th class=\"num\">mass each<br><span class=\"unit\">g</span>"
                   "</th><th class=\"num\">bounding box<br><span class=\"unit\">mm</span></th><th>as printed</th>"
                   "<th>checks</th></tr></thead><tbody>\n");
        for (int j = 0; j < p->n_parts; j++) {
            const sw_parts_manifest_part *q = &p->parts[j];
            rb_puts(b, "<tr>");
            rh_td_text(b, "", q->name);
            rh_td_text(b, "key", q->file);
            rh_td_text(b, q->format[0] ? "" : "na", q->format[0] ? q->format : "\xe2\x80\x94");
            rb_printf(b, "<td class=\"num\">%d</td>", q->count);
            if (q->triangles >= 0) rb_printf(b, "<td class=\"num\">%ld</td>", q->triangles);
            else rh_td_text(b, "num na", "\xe2\x80\x94");
            rh_num_cell(b, q->volume_mm3, 5);
            rh_num_cell(b, q->mass_g, 4);
            if (q->has_bbox)
                rb_printf(b, "<td class=\"num\">%.1f &times; %.1f &times; %.1f</td>", q->bbox_max[0] - q->bbox_min[0],
                          q->bbox_max[1] - q->bbox_min[1], q->bbox_max[2] - q->bbox_min[2]);
            else rh_td_text(b, "num na", "\xe2\x80\x94");
            part_print_cell(b, q);
            part_badge(b, q, printable, fail_name);
            rb_puts(b, "</tr>\n");
        }
        rb_puts(b, "</tbody></table>\n");
        int same = rc_same_parts(r, i);
        if (same >= 0) {
            rb_puts(b, "<p class=\"note\">The same meshes as <b>");
            rb_html(b, r->c[same].label);
            rb_puts(b, "</b>'s parts (every part has the same triangles, volume and size): see the renders there.</p>\n");
        }
        if (c->renders) {
            rb_printf(b, "<p class=\"note\">Each part in its print frame (z up), flat shaded: left from azimuth %g&deg;, "
                         "elevation %g&deg; (front, right, above); right from azimuth %g&deg;, elevation %g&deg; "
                         "(the opposite side, from below).</p>\n",
                      rc_view_az[0], rc_view_el[0], rc_view_az[1], rc_view_el[1]);
            rb_puts(b, "<div class=\"renders\">\n");
            for (int j = 0; j < p->n_parts; j++) {
                const sw_parts_manifest_part *q = &p->parts[j];
                const render *rd = &c->renders[j];
                if (q->plate) continue;
                rb_puts(b, "<figure><div class=\"pair\">");
                for (int v = 0; v < 2; v++) {
                    if (!rd->png[v].n) continue;
                    rb_printf(b, "<img alt=\"%s, view %d\" width=\"560\" height=\"%d\" src=\"data:image/png;base64,",
                              q->name, v + 1, rd->h[v]);
                    rb_write(b, rd->png[v].s, rd->png[v].n);
                    rb_puts(b, "\">");
                }
                rb_puts(b, "</div><figcaption><b>");
                rb_html(b, q->name);
                rb_puts(b, "</b>");
                if (q->count > 1) rb_printf(b, " &times; %d", q->count);
                if (q->has_bbox)
                    rb_printf(b, ", %.1f &times; %.1f &times; %.1f mm", q->bbox_max[0] - q->bbox_min[0],
                              q->bbox_max[1] - q->bbox_min[1], q->bbox_max[2] - q->bbox_min[2]);
                if (!rd->png[0].n) {
                    rb_puts(b, " &mdash; ");
                    rb_html(b, rd->note);
                }
                rb_puts(b, "</figcaption></figure>\n");
            }
            rb_puts(b, "</div>\n");
        }
    }
    if (!any) rb_puts(b, "<p>No candidate has exported parts.</p>\n");
    int notes = 0;
    for (int i = 0; i < r->nd; i++) notes |= !r->c[i].parts;
    if (notes) {
        rb_puts(b, "<p class=\"note\">Parts are looked for in a <code>parts.json</code> beside the design file, then "
                   "in <code>export/&lt;design name&gt;/parts.json</code> (of the current folder, then of the design's "
                   "folder and its two parents); make them with <code>sidewind export DESIGN</code>, or name the "
                   "folder with <code>--parts DIR</code>. Without parts: ");
        int first = 1;
        for (int i = 0; i < r->nd; i++) {
            if (r->c[i].parts) continue;
            rb_puts(b, first ? "" : "; ");
            first = 0;
            rb_html(b, r->c[i].label);
            if (r->c[i].parts_note[0]) {
                rb_puts(b, " (");
                rb_html(b, r->c[i].parts_note);
                rb_puts(b, ")");
            }
        }
        rb_puts(b, ".</p>\n");
    }
    rb_puts(b, "</section>\n");
}

void rw_settings(rb_buf *b, const sw_report *r, int secno)
{
    char date[64];
    rh_date_str(date, sizeof date, r->date);
    rb_printf(b, "<section id=\"settings\"><h2>%d. Model settings and reproduction</h2>\n", secno);
    rb_puts(b, "<h3>Resolution and solver</h3>\n<table class=\"settings\"><tbody>\n");
    rb_printf(b, "<tr><td>phase nodes per cycle</td><td class=\"key\">n_phi</td><td class=\"num\">%d</td></tr>\n",
              r->o.model.n_phi);
    rb_printf(b, "<tr><td>nodes per submerged ring arc</td><td class=\"key\">n_psi</td><td class=\"num\">%d</td></tr>\n",
              r->o.model.n_psi);
    rb_printf(b, "<tr><td>directions of the stick test</td><td class=\"key\">n_dir</td><td class=\"num\">%d</td></tr>\n",
              r->o.model.n_dir);
    rb_printf(b, "<tr><td>Newton iterations at most</td><td class=\"key\">max_iter</td><td class=\"num\">%d</td></tr>\n",
              r->o.model.max_iter);
    rb_printf(b, "<tr><td>force-balance tolerance (fraction of m g)</td><td class=\"key\">tol</td><td class=\"num\">%g"
                 "</td></tr>\n",
              r->o.model.tol);
    rb_printf(b, "<tr><td>slope sweep (deg)</td><td class=\"key\">--slopes</td><td class=\"num\">%g:%g:%g (%d points)"
                 "</td></tr>\n",
              r->o.slope_from_deg, r->o.slope_to_deg, r->o.slope_step_deg, r->nslope);
    rb_printf(b, "<tr><td>motor-speed sweep (rev/s)</td><td class=\"key\">--rps</td><td class=\"num\">%g:%g:%g (%d "
                 "points)</td></tr>\n",
              r->o.rps_from, r->o.rps_to, r->o.rps_step, r->nrps);
    rb_puts(b, "</tbody></table>\n<h3>Terrains</h3>\n<table class=\"terrains\"><thead><tr><th>terrain</th>"
               "<th class=\"num\">&zeta;<br><span class=\"unit\">N/cm&sup3;</span></th><th class=\"num\">C</th>"
               "<th class=\"num\">&gamma;<sub>0</sub><br><span class=\"unit\">deg</span></th><th class=\"num\">&lambda;"
               "</th><th class=\"num\">&rho;<sub>c</sub><br><span class=\"unit\">kg/m&sup3;</span></th>"
               "<th class=\"num\">dh_k</th><th>dh_mode</th><th>source</th></tr></thead><tbody>\n");
    for (int k = 0; k < r->nt; k++) {
        const sw_terrain *t = &r->t[k];
        char z[48];
        rb_puts(b, "<tr>");
        rh_td_text(b, "key", t->name);
        if (t->has_coefficients) {
            size_t l = 0;
            char co[400];
            co[0] = '\0';
            for (int j = 0; j < SW_NCOEF && l < sizeof co; j++) {
                sw_format_scaled(z, sizeof z, t->coef[j], 1e6);
                l += (size_t)snprintf(co + l, sizeof co - l, "%s%s %s", j ? ", " : "own set: ", sw_coef_names[j], z);
            }
            rh_td_text(b, "help", co);
        } else {
            sw_format_scaled(z, sizeof z, t->zeta, 1e6);
            rh_td_text(b, "num", z);
        }
        rb_printf(b, "<td class=\"num\">%.6g</td><td class=\"num\">%.6g</td><td class=\"num\">%.6g</td>"
                     "<td class=\"num\">%.6g</td><td class=\"num\">%.6g</td><td>%s</td>",
                  t->C, t->gamma0 / SW_DEG, t->lambda, t->rho_c, t->dh_k, sw_dh_mode_str(t->dh_mode));
        rh_td_text(b, "help", t->source);
        rb_puts(b, "</tr>\n");
    }
    rb_puts(b, "</tbody></table>\n<h3>Inputs</h3>\n<ul class=\"find\">\n");
    for (int i = 0; i < r->nd; i++) {
        rb_puts(b, "<li><b>");
        rb_html(b, r->c[i].label);
        rb_puts(b, "</b>: <code>");
        rh_path(b, r->c[i].path[0] ? r->c[i].path : "(the embedded default design)");
        rb_puts(b, "</code><details><summary>the complete resolved design (YAML; loads back to the same values)"
                   "</summary>");
        rh_yaml_block(b, 1, &r->c[i].d);
        rb_puts(b, "</details></li>\n");
    }
    for (int k = 0; k < r->nt; k++) {
        rb_puts(b, "<li>terrain <b>");
        rb_html(b, r->t[k].name);
        rb_puts(b, "</b><details><summary>every value (YAML)</summary>");
        rh_yaml_block(b, 0, &r->t[k]);
        rb_puts(b, "</details></li>\n");
    }
    for (int s = 0; s < r->ns; s++) {
        rb_puts(b, "<li>study folder <code>");
        rh_path(b, r->s[s].dir);
        rb_puts(b, "</code> (summary.json, history.csv)</li>\n");
    }
    if (r->exp) {
        rb_puts(b, "<li>experiments file <code>");
        rh_path(b, r->exp->path);
        rb_printf(b, "</code> (%zu rows, sha256 <code>%s</code>); each row's model speed: <code>sidewind eval "
                     "DESIGN --slope S --rps M --terrain TERRAIN --json</code> at the resolution above</li>\n",
                  r->exp->n, r->exp->sha256);
    }
    rb_puts(b, "</ul>\n<h3>Reproduce</h3>\n<p>");
    if (r->command[0]) {
        rb_puts(b, "This page: <code>");
        rb_html(b, r->command);
        rb_puts(b, "</code>. ");
    }
    rb_printf(b, "Each steady state in the tables: <code>sidewind eval DESIGN --terrain TERRAIN --json --n-phi %d "
                 "--n-psi %d --tol %g</code>.</p>\n",
              r->o.model.n_phi, r->o.model.n_psi, r->o.model.tol);
    int vplots = r->val.res ? 2 : 0; /* "Against the paper": its own time */
    rb_printf(b, "<p class=\"note\">sidewind %s, generated %s. %ld steady states (%ld per candidate and terrain on "
                 "average) in %.2f s on %d thread%s, %d plots in %.2f s, ",
              sw_version(), date, r->stats.solves, r->stats.solves / (r->nd * r->nt), r->stats.solve_s,
              r->stats.threads, r->stats.threads == 1 ? "" : "s", r->stats.plots - vplots, r->stats.plot_s);
    if (r->val.run)
        rb_printf(b, "against the paper %ld steady states and %d plots in %.2f s, ", r->stats.validation_solves, vplots,
                  r->stats.validation_s);
    rb_printf(b, "%d renders in %.2f s: %.2f s in all.</p>\n", r->stats.renders, r->stats.render_s, r->stats.total_s);
    rb_puts(b, "</section>\n");
}
