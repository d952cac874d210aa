/* The report's computations (sw_report_compute): every steady state the
 * page shows (each candidate's design point on every terrain, the slope
 * holes, the slope and motor-speed sweeps) solved in parallel, the rows of
 * an experiments file on every terrain (experiments.c), then the
 * figures (figures.c), the section "Against the paper" (validate.c) and
 * the renders of the exported parts (render.c).  A file of its own: it is
 * the one place the report runs the model; the page only formats. */
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "report/internal.h"
#include "sidewind/report.h"

int sw_report_options_validate(const sw_report_options *o)
{
    if (!o) return sw__seterr(SW_ERR_INVALID, "report: no options");
    int st = sw__check_version(o->version, SW_REPORT_OPTIONS_VERSION, "sw_report_options");
    if (st) return st;
    st = sw_model_options_validate(&o->model);
    if (st) return st;
    if (!(o->slope_from_deg >= 0) || !(o->slope_to_deg < 90) || !(o->slope_to_deg > o->slope_from_deg) ||
        !(o->slope_step_deg > 0))
        return sw__seterr(SW_ERR_RANGE,
                          "report: slope sweep %g:%g:%g deg: need 0 <= FROM < TO < 90 and STEP > 0",
                          o->slope_from_deg, o->slope_to_deg, o->slope_step_deg);
    if (!(o->rps_from > 0) || !(o->rps_to <= 1000) || !(o->rps_to > o->rps_from) || !(o->rps_step > 0))
        return sw__seterr(SW_ERR_RANGE,
                          "report: motor-speed sweep %g:%g:%g rev/s: need 0 < FROM < TO <= 1000 and STEP > 0",
                          o->rps_from, o->rps_to, o->rps_step);
    double ns = floor((o->slope_to_deg - o->slope_from_deg) / o->slope_step_deg + 1e-9) + 1;
    double nr = floor((o->rps_to - o->rps_from) / o->rps_step + 1e-9) + 1;
    if (ns > SW_REPORT_MAX_SWEEP || nr > SW_REPORT_MAX_SWEEP)
        return sw__seterr(SW_ERR_LIMIT, "report: %.0f slope and %.0f motor-speed points; at most %d per sweep", ns,
                          nr, SW_REPORT_MAX_SWEEP);
    if (o->threads < 0 || o->threads > 4096) return sw__seterr(SW_ERR_RANGE, "report: threads %d is not in 0..4096", o->threads);
    return SW_OK;
}

void rep_free_computed(sw_report *r)
{
    if (r->res) {
        for (int i = 0; i < r->nd * r->nt; i++) {
            free(r->res[i].slope);
            free(r->res[i].rps);
        }
        free(r->res);
        r->res = NULL;
    }
    free(r->slopes);
    free(r->rpss);
    r->slopes = r->rpss = NULL;
    for (int k = 0; k < SW_REPORT_MAX_TERRAINS; k++) {
        rb_free(&r->fig_slope[k]);
        rb_free(&r->fig_rps[k]);
        rb_free(&r->fig_cot[k]);
    }
    for (int s = 0; s < SW_REPORT_MAX_STUDIES; s++) {
        rb_free(&r->fig_conv[s]);
        for (int j = 0; j < 3; j++) rb_free(&r->fig_pts[s][j]);
        r->n_pts[s] = 0;
    }
    for (int i = 0; i < r->nd; i++) {
        cand *c = &r->c[i];
        if (c->renders && c->parts) {
            for (int p = 0; p < c->parts->n_parts; p++)
                for (int v = 0; v < 2; v++) rb_free(&c->renders[p].png[v]);
        }
        free(c->renders);
        c->renders = NULL;
    }
    rv_free(&r->val);
    rx_free_computed(r);
    if (r->default_terrain) {
        r->nt = 0;
        r->default_terrain = 0;
    }
    r->computed = 0;
}

/* ---- computing ----------------------------------------------------------------- */

enum { T_POINT, T_SLOPE, T_RPS, T_HOLE };

typedef struct task {
    int i, k, kind, j;
} task;

static double now_s(void) { return omp_get_wtime(); }

static void solve_task(sw_report *r, const task *tk)
{
    tres *q = rep_res(r, tk->i, tk->k);
    sw_design d = r->c[tk->i].d;
    const sw_terrain *t = &r->t[tk->k];
    int st = SW_OK;
    if (tk->kind == T_SLOPE) st = sw_design_set(&d, "anchor.slope_deg", r->slopes[tk->j]);
    else if (tk->kind == T_RPS) st = sw_design_set(&d, "motor.speed_rps", r->rpss[tk->j]);
    else if (tk->kind == T_HOLE) d.slope = d.slope_holes[tk->j];
    if (!st) st = sw_design_validate(&d);
    sw_steady_result res;
    memset(&res, 0, sizeof res);
    if (!st) st = sw_steady_solve(&res, &d, t, &r->o.model);
    if (tk->kind == T_POINT) {
        q->r = res;
        q->st = st;
        snprintf(q->msg, sizeof q->msg, "%s", st ? sw_errmsg() : "");
        return;
    }
    pt p = {NAN, NAN, 0, st};
    if (!st) {
        p.speed = res.speed * 1e3;
        p.cot = res.cost_of_transport;
        p.stuck = res.stuck;
    }
    if (tk->kind == T_SLOPE) q->slope[tk->j] = p;
    else if (tk->kind == T_RPS) q->rps[tk->j] = p;
    else q->holes[tk->j] = p;
}

static void part_colour(const char *name, unsigned char rgb[3])
{
    static const unsigned char rod[3] = {222, 150, 40}, shell[3] = {88, 140, 200}, anchor[3] = {95, 170, 120},
                               other[3] = {160, 160, 170};
    const unsigned char *c = strstr(name, "rod") ? rod : strstr(name, "shell") ? shell
                             : strstr(name, "anchor") ? anchor : other;
    memcpy(rgb, c, 3);
}

/* The two viewpoints: from the front, right and above, and from the
 * opposite side, below. */
const double rc_view_az[2] = {-55, 125}, rc_view_el[2] = {28, -28};

/* The earlier candidate whose exported parts are the same meshes as
 * candidate i's (name, triangles, volume and size of every part), or -1. */
int rc_same_parts(const sw_report *r, int i)
{
    const sw_parts_manifest *a = r->c[i].parts;
    if (!a) return -1;
    for (int j = 0; j < i; j++) {
        const sw_parts_manifest *b = r->c[j].parts;
        if (!b || b->n_parts != a->n_parts || !a->n_parts) continue;
        int same = 1;
        for (int k = 0; k < a->n_parts && same; k++) {
            const sw_parts_manifest_part *p = &a->parts[k], *q = &b->parts[k];
            same = !strcmp(p->name, q->name) && p->triangles == q->triangles && p->triangles >= 0 &&
                   p->volume_mm3 == q->volume_mm3 && p->has_bbox && q->has_bbox &&
                   !memcmp(p->bbox_min, q->bbox_min, sizeof p->bbox_min) &&
                   !memcmp(p->bbox_max, q->bbox_max, sizeof p->bbox_max);
        }
        if (same) return j;
    }
    return -1;
}

/* Render every exported part of every candidate: the meshes are read one
 * after the other (assimp), the views drawn in parallel. */
typedef struct rjob {
    int i, p, v;
    sw_mesh *m;
    int st;
    char err[300];
} rjob;

static int render_all(sw_report *r, int nth)
{
    int nj = 0, nm = 0;
    for (int i = 0; i < r->nd; i++)
        if (r->c[i].parts) nm += r->c[i].parts->n_parts;
    if (!nm) return SW_OK;
    sw_mesh *meshes = sw__calloc((size_t)nm, sizeof *meshes);
    rjob *jobs = sw__calloc((size_t)nm * 2, sizeof *jobs);
    int st = SW_OK;
    if (!meshes || !jobs) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory for the renders");
        goto out;
    }
    int mi = 0;
    for (int i = 0; i < r->nd && !st; i++) {
        cand *c = &r->c[i];
        if (!c->parts) continue;
        if (rc_same_parts(r, i) >= 0) {
            mi += c->parts->n_parts;
            continue;
        }
        c->renders = sw__calloc((size_t)(c->parts->n_parts ? c->parts->n_parts : 1), sizeof *c->renders);
        if (!c->renders) {
            st = sw__seterr(SW_ERR_NOMEM, "out of memory for the renders");
            break;
        }
        for (int p = 0; p < c->parts->n_parts; p++) {
            sw_parts_manifest_part *q = &c->parts->parts[p];
            render *rd = &c->renders[p];
            sw_mesh *m = &meshes[mi++];
            if (q->plate) {
                snprintf(rd->note, sizeof rd->note, "a print plate of shells (not rendered)");
                continue;
            }
            if (!q->file[0] || strstr(q->file, "..") || q->file[0] == '/') {
                snprintf(rd->note, sizeof rd->note, "no usable file name in the manifest");
                continue;
            }
            char path[1400];
            snprintf(path, sizeof path, "%s/%s", c->parts->dir, q->file);
            if (sw_mesh_load_stl(m, path, 1.0)) {
                snprintf(rd->note, sizeof rd->note, "not rendered: %s", sw_errmsg());
                continue;
            }
            for (int v = 0; v < 2; v++) jobs[nj++] = (rjob){i, p, v, m, 0, ""};
        }
    }
    if (!st) {
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
        for (int j = 0; j < nj; j++) {
            rjob *jb = &jobs[j];
            cand *c = &r->c[jb->i];
            render *rd = &c->renders[jb->p];
            unsigned char rgb[3];
            part_colour(c->parts->parts[jb->p].name, rgb);
            jb->st = rr_render_png_base64(&rd->png[jb->v], jb->m, rc_view_az[jb->v], rc_view_el[jb->v], 560, 0, rgb,
                                          &rd->h[jb->v]);
            if (jb->st) snprintf(jb->err, sizeof jb->err, "%s", sw_errmsg());
        }
        for (int j = 0; j < nj; j++) {
            render *rd = &r->c[jobs[j].i].renders[jobs[j].p];
            if (jobs[j].st == SW_ERR_NOMEM) st = sw__seterr(SW_ERR_NOMEM, "%s", jobs[j].err);
            else if (jobs[j].st) {
                snprintf(rd->note, sizeof rd->note, "not rendered: %s", jobs[j].err);
                rb_free(&rd->png[0]);
                rb_free(&rd->png[1]);
            } else {
                r->stats.renders++;
            }
        }
    }
out:
    for (int k = 0; meshes && k < nm; k++) sw_mesh_free(&meshes[k]);
    free(meshes);
    free(jobs);
    return st;
}

int sw_report_compute(sw_report *r, const sw_report_options *o)
{
    if (!r) return sw__seterr(SW_ERR_INVALID, "sw_report_compute: NULL report");
    sw_report_options def = SW_REPORT_OPTIONS_INIT;
    if (!o) o = &def;
    int st = sw_report_options_validate(o);
    if (st) return st;
    if (r->computed) rep_free_computed(r);
    if (r->nd == 0) return sw__seterr(SW_ERR_INVALID, "report: no candidate design");
    double t0 = now_s();
    memset(&r->stats, 0, sizeof r->stats);
    r->o = *o;
    snprintf(r->command, sizeof r->command, "%s", o->command ? o->command : "");
    r->o.command = NULL;
    if (o->title && *o->title) snprintf(r->title, sizeof r->title, "%s", o->title);
    else {
        size_t l = (size_t)snprintf(r->title, sizeof r->title, "sidewind report: ");
        for (int i = 0; i < r->nd && l < sizeof r->title; i++)
            l += (size_t)snprintf(r->title + l, sizeof r->title - l, "%s%s", i ? (i == r->nd - 1 ? " vs " : ", ") : "",
                                  r->c[i].label);
    }
    r->o.title = NULL;
    r->date = o->date >= 0 ? o->date : (long long)time(NULL);
    if (r->nt == 0) {
        sw_terrain_default(&r->t[0]);
        r->nt = 1;
        r->default_terrain = 1;
    }
    r->nslope = (int)(floor((o->slope_to_deg - o->slope_from_deg) / o->slope_step_deg + 1e-9) + 1);
    r->nrps = (int)(floor((o->rps_to - o->rps_from) / o->rps_step + 1e-9) + 1);
    r->slopes = sw__malloc((size_t)r->nslope * sizeof *r->slopes);
    r->rpss = sw__malloc((size_t)r->nrps * sizeof *r->rpss);
    r->res = sw__calloc((size_t)r->nd * (size_t)r->nt, sizeof *r->res);
    if (!r->slopes || !r->rpss || !r->res) goto oom;
    for (int j = 0; j < r->nslope; j++) r->slopes[j] = o->slope_from_deg + j * o->slope_step_deg;
    for (int j = 0; j < r->nrps; j++) r->rpss[j] = o->rps_from + j * o->rps_step;
    size_t ntask = 0;
    for (int i = 0; i < r->nd; i++)
        for (int k = 0; k < r->nt; k++) {
            tres *q = rep_res(r, i, k);
            q->slope = sw__malloc((size_t)r->nslope * sizeof *q->slope);
            q->rps = sw__malloc((size_t)r->nrps * sizeof *q->rps);
            if (!q->slope || !q->rps) goto oom;
            ntask += 1 + (size_t)r->nslope + (size_t)r->nrps + (size_t)r->c[i].d.n_slope_holes;
        }
    task *tasks = sw__malloc(ntask * sizeof *tasks);
    if (!tasks) goto oom;
    size_t m = 0;
    /* the points first (they are what the tables show), then the sweeps */
    for (int i = 0; i < r->nd; i++)
        for (int k = 0; k < r->nt; k++) tasks[m++] = (task){i, k, T_POINT, 0};
    for (int i = 0; i < r->nd; i++)
        for (int k = 0; k < r->nt; k++) {
            for (int j = 0; j < r->c[i].d.n_slope_holes; j++) tasks[m++] = (task){i, k, T_HOLE, j};
            for (int j = 0; j < r->nslope; j++) tasks[m++] = (task){i, k, T_SLOPE, j};
            for (int j = 0; j < r->nrps; j++) tasks[m++] = (task){i, k, T_RPS, j};
        }
    int nth = o->threads > 0 ? o->threads : omp_get_max_threads();
    r->stats.threads = nth;
    r->stats.studies = r->ns;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
    for (size_t j = 0; j < m; j++) solve_task(r, &tasks[j]);
    free(tasks);
    r->stats.solves = (long)m;
    if ((st = rx_compute(r, nth))) goto fail; /* the measured rows on every terrain (adds to solves) */
    double t1 = now_s();
    r->stats.solve_s = t1 - t0;
    for (int k = 0; k < r->nt; k++)
        if ((st = rg_plot_terrain(r, k))) goto fail;
    for (int s = 0; s < r->ns; s++)
        if ((st = rg_plot_study(r, s))) goto fail;
    double t2 = now_s();
    r->stats.plot_s = t2 - t1;
    if (o->validation) {
        /* the paper's experiments on the first candidate and terrain */
        if ((st = rv_compute(&r->val, &r->c[0].d, r->c[0].label, &r->t[0], &r->o.model, nth)))
            goto fail;
        r->stats.validation_solves = r->val.solves;
        r->stats.plots += r->val.res ? 2 : 0;
    }
    double t2v = now_s();
    r->stats.validation_s = t2v - t2;
    if (o->renders && (st = render_all(r, nth))) goto fail;
    double t3 = now_s();
    r->stats.render_s = t3 - t2v;
    r->stats.total_s = t3 - t0;
    r->computed = 1;
    return SW_OK;
oom:
    st = sw__seterr(SW_ERR_NOMEM, "out of memory for the report");
fail:
    rep_free_computed(r);
    return st;
}
