/* The HTML report (issue 5): candidates, their steady states on every
 * terrain, the sweeps of the paper's figures, optimization studies and
 * printable parts, in one self-contained page.  docs/report.md describes
 * it; src/report_plot.c draws the plots (PLplot), src/report_render.c the
 * parts, src/report_files.c reads the optimizer's and the export's files. */
#define _XOPEN_SOURCE 700 /* realpath, open_memstream */

#include <errno.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "report/internal.h"
#include "sidewind/io.h"
#include "sidewind/optimize.h"
#include "sidewind/report.h"
#include "sidewind/sidewind.h"

#define PI_EVAL 3.14159265358979323846 /* as src/cli/cmd_eval.c writes it */
#define G_EVAL 9.80665

/* ---- the report ------------------------------------------------------------ */

typedef struct pt {
    double speed;  /* mm/s; NaN without a steady state */
    double cot;    /* cost of transport; inf when stuck */
    int stuck, st; /* st: sw_steady_solve's status (or the design's) */
} pt;

typedef struct tres {
    sw_steady_result r;
    int st;
    char msg[256];
    pt *slope, *rps;            /* the sweeps */
    pt holes[SW_MAX_SLOPE_HOLES];
} tres;

typedef struct render {
    rb_buf png[2];  /* base64 */
    int h[2];
    char note[300]; /* why there is no render */
} render;

typedef struct cand {
    sw_design d;
    char path[1024];
    char label[96];
    rf_parts *parts;
    char parts_note[1400];
    render *renders; /* one per part of the manifest */
} cand;

struct sw_report {
    int nd, nt, ns;
    cand c[SW_REPORT_MAX_DESIGNS];
    sw_terrain t[SW_REPORT_MAX_TERRAINS];
    int default_terrain;
    rf_study s[SW_REPORT_MAX_STUDIES];
    char study_real[SW_REPORT_MAX_STUDIES][4096]; /* to add a folder once */
    int computed;
    sw_report_options o;
    char title[300];
    char command[4096];
    long long date;
    int nslope, nrps;
    double *slopes, *rpss;
    tres *res; /* nd * nt */
    rb_buf fig_slope[SW_REPORT_MAX_TERRAINS], fig_rps[SW_REPORT_MAX_TERRAINS], fig_cot[SW_REPORT_MAX_TERRAINS];
    rb_buf fig_conv[SW_REPORT_MAX_STUDIES], fig_pts[SW_REPORT_MAX_STUDIES][3];
    int n_pts[SW_REPORT_MAX_STUDIES];
    char pts_axes[SW_REPORT_MAX_STUDIES][3][160];
    rv_section val; /* "Against the paper" (report_validate.c) */
    sw_report_stats stats;
};

static tres *RES(const sw_report *r, int i, int k) { return &r->res[(size_t)i * (size_t)r->nt + (size_t)k]; }

int sw_report_options_validate(const sw_report_options *o)
{
    if (!o) return sw__seterr(SW_ERR_INVALID, "report: no options");
    int st = sw_model_options_validate(&o->model);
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

int sw_report_create(sw_report **out)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_report_create: out is NULL");
    *out = calloc(1, sizeof **out);
    if (!*out) return sw__seterr(SW_ERR_NOMEM, "out of memory for a report");
    return SW_OK;
}

static void free_computed(sw_report *r)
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
    if (r->default_terrain) {
        r->nt = 0;
        r->default_terrain = 0;
    }
    r->computed = 0;
}

void sw_report_free(sw_report *r)
{
    if (!r) return;
    free_computed(r);
    for (int i = 0; i < r->nd; i++) free(r->c[i].parts);
    for (int s = 0; s < r->ns; s++) rf_study_free(&r->s[s]);
    free(r);
}

/* ---- inputs -------------------------------------------------------------------- */

static int file_exists(const char *p)
{
    struct stat sb;
    return stat(p, &sb) == 0 && S_ISREG(sb.st_mode);
}

/* Attach the manifest at `path` to candidate c if it names c's design. */
static int try_parts(cand *c, const char *path_given, int explicit_)
{
    if (!file_exists(path_given)) return 0;
    char path[4096];
    if (!realpath(path_given, path)) snprintf(path, sizeof path, "%s", path_given);
    rf_parts *p = malloc(sizeof *p);
    if (!p) return 0;
    int st = rf_parts_load(p, path);
    size_t l = strlen(c->parts_note);
    if (st) {
        snprintf(c->parts_note + l, sizeof c->parts_note - l, "%s%s could not be read (%s). ", l ? " " : "", path,
                 sw_errmsg());
        free(p);
        return 0;
    }
    if (p->design[0] && strcmp(p->design, c->d.name)) {
        if (!explicit_)
            snprintf(c->parts_note + l, sizeof c->parts_note - l, "%s%s is the manifest of design '%s', not '%s'. ",
                     l ? " " : "", path, p->design, c->d.name);
        free(p);
        return 0;
    }
    free(c->parts);
    c->parts = p;
    return 1;
}

/* Where a design's parts are looked for, first found wins: beside the
 * design file; export/<name>/ of the current folder; export/<name>/ in the
 * design's folder and in its two parents (the project's export/ seen from
 * designs/ or export/<study>/). */
static void find_parts(cand *c)
{
    char path[1400], dir[1100] = "";
    if (c->path[0]) {
        const char *slash = strrchr(c->path, '/');
        if (slash) snprintf(dir, sizeof dir, "%.*s", (int)(slash - c->path), c->path);
        else snprintf(dir, sizeof dir, ".");
        snprintf(path, sizeof path, "%s/parts.json", dir);
        if (try_parts(c, path, 0)) return;
    }
    if (!c->d.name[0] || strchr(c->d.name, '/') || !strcmp(c->d.name, ".") || !strcmp(c->d.name, "..")) return;
    snprintf(path, sizeof path, "export/%s/parts.json", c->d.name);
    if (try_parts(c, path, 0)) return;
    if (!dir[0]) return;
    static const char *const up[3] = {"", "/..", "/../.."};
    for (int k = 0; k < 3; k++) {
        snprintf(path, sizeof path, "%s%s/export/%s/parts.json", dir, up[k], c->d.name);
        if (try_parts(c, path, 0)) return;
    }
}

static void find_study(sw_report *r, const char *path);

int sw_report_add_design(sw_report *r, const sw_design *d, const char *path)
{
    if (!r || !d) return sw__seterr(SW_ERR_INVALID, "sw_report_add_design: NULL argument");
    if (r->nd >= SW_REPORT_MAX_DESIGNS)
        return sw__seterr(SW_ERR_LIMIT, "report: more than %d candidate designs", SW_REPORT_MAX_DESIGNS);
    int st = sw_design_validate(d);
    if (st) return st;
    if (r->computed) free_computed(r);
    cand *c = &r->c[r->nd];
    memset(c, 0, sizeof *c);
    c->d = *d;
    snprintf(c->path, sizeof c->path, "%s", path ? path : "");
    /* a label of its own: the name, numbered when two candidates share it */
    int same = 0;
    for (int i = 0; i < r->nd; i++) same += !strcmp(r->c[i].d.name, d->name);
    if (same) snprintf(c->label, sizeof c->label, "%.80s (%d)", d->name[0] ? d->name : "design", same + 1);
    else snprintf(c->label, sizeof c->label, "%.80s", d->name[0] ? d->name : "design");
    find_parts(c);
    r->nd++;
    if (path && *path) find_study(r, path);
    return SW_OK;
}

int sw_report_add_terrain(sw_report *r, const sw_terrain *t)
{
    if (!r || !t) return sw__seterr(SW_ERR_INVALID, "sw_report_add_terrain: NULL argument");
    if (r->computed) free_computed(r);
    if (r->nt >= SW_REPORT_MAX_TERRAINS)
        return sw__seterr(SW_ERR_LIMIT, "report: more than %d terrains", SW_REPORT_MAX_TERRAINS);
    int st = sw_terrain_validate(t);
    if (st) return st;
    r->t[r->nt++] = *t;
    return SW_OK;
}

int sw_report_add_study(sw_report *r, const char *dir)
{
    if (!r || !dir || !*dir) return sw__seterr(SW_ERR_INVALID, "sw_report_add_study: no folder");
    if (r->ns >= SW_REPORT_MAX_STUDIES)
        return sw__seterr(SW_ERR_LIMIT, "report: more than %d studies", SW_REPORT_MAX_STUDIES);
    struct stat sb;
    if (stat(dir, &sb) != 0 || !(S_ISDIR(sb.st_mode) || S_ISREG(sb.st_mode))) /* a folder or a study database */
        return sw__seterr(SW_ERR_IO, "study folder %s: %s", dir, stat(dir, &sb) != 0 ? strerror(errno) : "not a folder");
    char real[4096];
    if (!realpath(dir, real)) snprintf(real, sizeof real, "%s", dir);
    for (int i = 0; i < r->ns; i++)
        if (!strcmp(r->study_real[i], real)) return SW_OK; /* already there */
    if (r->computed) free_computed(r);
    int st = rf_study_load(&r->s[r->ns], dir);
    if (st) return st;
    snprintf(r->study_real[r->ns], sizeof r->study_real[0], "%s", real);
    r->ns++;
    return SW_OK;
}

/* A design that is the best design of a study folder (best.yaml beside
 * the summary.json naming it) brings its study. */
static void find_study(sw_report *r, const char *path)
{
    const char *slash = strrchr(path, '/');
    char dir[1100], sum[1200];
    if (slash) snprintf(dir, sizeof dir, "%.*s", (int)(slash - path), path);
    else snprintf(dir, sizeof dir, ".");
    const char *base = slash ? slash + 1 : path;
    snprintf(sum, sizeof sum, "%s/summary.json", dir);
    if (!file_exists(sum) || r->ns >= SW_REPORT_MAX_STUDIES) return;
    FILE *f = fopen(sum, "r");
    if (!f) return;
    char buf[8192];
    size_t n = fread(buf, 1, sizeof buf - 1, f);
    fclose(f);
    buf[n] = '\0';
    char want[600];
    snprintf(want, sizeof want, "\"best_design\": \"%s\"", base);
    if (!strstr(buf, want)) return;
    sw_report_add_study(r, dir); /* a folder that does not read is left out: the design is still a candidate */
    sw_errclear();
}

int sw_report_add_parts(sw_report *r, const char *dir)
{
    if (!r || !dir || !*dir) return sw__seterr(SW_ERR_INVALID, "sw_report_add_parts: no folder");
    char path[1200];
    snprintf(path, sizeof path, "%s/parts.json", dir);
    rf_parts *p = malloc(sizeof *p);
    if (!p) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    int st = rf_parts_load(p, path);
    if (st) {
        free(p);
        return st;
    }
    if (r->computed) free_computed(r);
    int used = 0;
    for (int i = 0; i < r->nd; i++) {
        if (p->design[0] && strcmp(p->design, r->c[i].d.name)) continue;
        if (!p->design[0] && r->nd > 1) continue;
        rf_parts *q = malloc(sizeof *q);
        if (!q) {
            free(p);
            return sw__seterr(SW_ERR_NOMEM, "out of memory");
        }
        *q = *p;
        free(r->c[i].parts);
        r->c[i].parts = q;
        r->c[i].parts_note[0] = '\0';
        used++;
    }
    if (!used) {
        int e = sw__seterr(SW_ERR_INVALID, "%s is the manifest of design '%s', which is none of the candidates", path,
                           p->design[0] ? p->design : "(unnamed)");
        free(p);
        return e;
    }
    free(p);
    return SW_OK;
}

/* ---- computing ----------------------------------------------------------------- */

enum { T_POINT, T_SLOPE, T_RPS, T_HOLE };

typedef struct task {
    int i, k, kind, j;
} task;

static double now_s(void) { return omp_get_wtime(); }

static void solve_task(sw_report *r, const task *tk)
{
    tres *q = RES(r, tk->i, tk->k);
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

static const char *const hole_glyph[] = {"\xe2\x97\x8f", "\xe2\x96\xa0", "\xe2\x96\xb2", "\xe2\x97\x86",
                                         "\xe2\x96\xbc", "\xe2\x98\x85"}; /* ● ■ ▲ ◆ ▼ ★ */
#define N_GLYPHS 6
#define RING "\xe2\x97\x8b"   /* ○ */
#define STAR "\xe2\x98\x85"   /* ★ */
#define CROSS "\xc3\x97"      /* × */
#define DOT "\xe2\x97\x8f"    /* ● */
#define TRI "\xe2\x96\xb2"    /* ▲ */
#define THETA "\xce\xb8"      /* θ */

static int cand_colour(int i) { return 1 + i % 8; }
static int cand_style(int i)
{
    static const int styles[8] = {1, 3, 4, 5, 2, 6, 7, 8}; /* solid, long dashes, ... */
    return styles[i % 8];
}

static double deg_of(double rad) { return rad * 180.0 / PI_EVAL; }

static int plot_terrain(sw_report *r, int k)
{
    rp_plot p;
    char title[300], labels[SW_REPORT_MAX_DESIGNS][160];
    double *hx = calloc((size_t)r->nd * SW_MAX_SLOPE_HOLES, sizeof *hx);
    double *hy = calloc((size_t)r->nd * SW_MAX_SLOPE_HOLES, sizeof *hy);
    double *sy = calloc((size_t)r->nd * (size_t)(r->nslope > r->nrps ? r->nslope : r->nrps), sizeof *sy);
    double *cx = calloc((size_t)r->nd * (size_t)r->nrps, sizeof *cx);
    double *cy = calloc((size_t)r->nd * (size_t)r->nrps, sizeof *cy);
    double dp_x[SW_REPORT_MAX_DESIGNS], dp_y[SW_REPORT_MAX_DESIGNS], dp_c[SW_REPORT_MAX_DESIGNS];
    int st = SW_OK;
    if (!hx || !hy || !sy || !cx || !cy) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory for the plots");
        goto out;
    }
    char pre[32];
    /* speed vs slope */
    memset(&p, 0, sizeof p);
    p.xmin = r->o.slope_from_deg, p.xmax = r->o.slope_to_deg;
    p.ymin = p.ymax = NAN;
    p.ymin_zero = 1;
    snprintf(title, sizeof title, "Speed vs slope on %s (cf. paper Fig. 10)", r->t[k].name);
    p.title = title;
    p.xlabel = "slope " THETA " of the wave plane (deg)";
    p.ylabel = "steady speed (mm/s)";
    size_t ms = (size_t)(r->nslope > r->nrps ? r->nslope : r->nrps);
    for (int i = 0; i < r->nd && p.n_series + 3 + 2 <= RP_MAX_SERIES; i++) {
        const cand *c = &r->c[i];
        tres *q = RES(r, i, k);
        double *y = sy + (size_t)i * ms;
        for (int j = 0; j < r->nslope; j++) y[j] = q->slope[j].speed;
        snprintf(labels[i], sizeof labels[i], "%s, %.4g rev/s", c->label, c->d.motor_rps);
        rp_series *s = &p.s[p.n_series++];
        *s = (rp_series){labels[i], r->nslope, r->slopes, y, cand_colour(i), cand_style(i), 2.2, NULL, NULL, 0, NULL};
        s->legend_marker = hole_glyph[i % N_GLYPHS];
        int nh = c->d.n_slope_holes;
        for (int j = 0; j < nh; j++) {
            hx[i * SW_MAX_SLOPE_HOLES + j] = deg_of(c->d.slope_holes[j]);
            hy[i * SW_MAX_SLOPE_HOLES + j] = q->holes[j].speed;
        }
        s = &p.s[p.n_series++];
        *s = (rp_series){NULL, nh, hx + i * SW_MAX_SLOPE_HOLES, hy + i * SW_MAX_SLOPE_HOLES, cand_colour(i), 0, 0,
                         hole_glyph[i % N_GLYPHS], NULL, 0.85, NULL};
        dp_x[i] = deg_of(c->d.slope);
        dp_y[i] = q->st ? NAN : q->r.speed * 1e3;
        s = &p.s[p.n_series++];
        *s = (rp_series){NULL, 1, &dp_x[i], &dp_y[i], cand_colour(i), 0, 0, RING, NULL, 1.7, NULL};
    }
    p.s[p.n_series++] = (rp_series){"slope holes", 0, NULL, NULL, RP_BLACK, 0, 0, NULL, DOT, 0.85, NULL};
    p.s[p.n_series++] = (rp_series){"design point", 0, NULL, NULL, RP_BLACK, 0, 0, RING, NULL, 1.4, NULL};
    snprintf(pre, sizeof pre, "t%d-slope", k);
    if ((st = rp_plot_svg(&r->fig_slope[k], &p, pre))) goto out;
    r->stats.plots++;

    /* speed vs motor speed */
    memset(&p, 0, sizeof p);
    p.xmin = r->o.rps_from, p.xmax = r->o.rps_to;
    p.ymin = p.ymax = NAN;
    p.ymin_zero = 1;
    snprintf(title, sizeof title, "Speed vs motor speed on %s (cf. paper Fig. 12)", r->t[k].name);
    p.title = title;
    p.xlabel = "motor speed (rev/s)";
    p.ylabel = "steady speed (mm/s)";
    for (int i = 0; i < r->nd && p.n_series + 2 + 1 <= RP_MAX_SERIES; i++) {
        const cand *c = &r->c[i];
        tres *q = RES(r, i, k);
        double *y = sy + (size_t)i * ms;
        for (int j = 0; j < r->nrps; j++) y[j] = q->rps[j].speed;
        snprintf(labels[i], sizeof labels[i], "%s, " THETA " = %.4g\xc2\xb0", c->label, deg_of(c->d.slope));
        p.s[p.n_series++] = (rp_series){labels[i], r->nrps, r->rpss, y, cand_colour(i), cand_style(i), 2.2, NULL, NULL, 0, NULL};
        dp_x[i] = c->d.motor_rps;
        dp_y[i] = q->st ? NAN : q->r.speed * 1e3;
        p.s[p.n_series++] = (rp_series){NULL, 1, &dp_x[i], &dp_y[i], cand_colour(i), 0, 0, RING, NULL, 1.7, NULL};
    }
    p.s[p.n_series++] = (rp_series){"design point", 0, NULL, NULL, RP_BLACK, 0, 0, RING, NULL, 1.4, NULL};
    snprintf(pre, sizeof pre, "t%d-rps", k);
    if ((st = rp_plot_svg(&r->fig_rps[k], &p, pre))) goto out;
    r->stats.plots++;

    /* cost of transport vs speed, over the motor-speed sweep */
    memset(&p, 0, sizeof p);
    p.xmin = p.xmax = p.ymin = p.ymax = NAN;
    p.logy = 1;
    snprintf(title, sizeof title, "Cost of transport vs speed on %s", r->t[k].name);
    p.title = title;
    p.xlabel = "steady speed (mm/s)";
    p.ylabel = "cost of transport P/(m g v)";
    int any = 0;
    for (int i = 0; i < r->nd && p.n_series + 3 + 2 <= RP_MAX_SERIES; i++) {
        const cand *c = &r->c[i];
        tres *q = RES(r, i, k);
        double *x = cx + (size_t)i * (size_t)r->nrps, *y = cy + (size_t)i * (size_t)r->nrps;
        int moving = 0;
        for (int j = 0; j < r->nrps; j++) {
            int ok = !q->rps[j].st && !q->rps[j].stuck && isfinite(q->rps[j].cot) && q->rps[j].cot > 0;
            x[j] = ok ? q->rps[j].speed : NAN;
            y[j] = ok ? q->rps[j].cot : NAN;
            moving += ok;
        }
        any += moving;
        snprintf(labels[i], sizeof labels[i], "%s%s", c->label, moving ? "" : " (never moves)");
        p.s[p.n_series++] = (rp_series){labels[i], r->nrps, x, y, cand_colour(i), cand_style(i), 2.2, NULL, NULL, 0, NULL};
        /* motor speeds along the curve: a dot and its value every 0.5 rev/s */
        static const char *const mark_text[] = {"0.5", "1", "1.5", "2", "2.5", "3", "3.5", "4", "4.5", "5"};
        double *mx = hx + (size_t)i * SW_MAX_SLOPE_HOLES, *my = hy + (size_t)i * SW_MAX_SLOPE_HOLES;
        int nm = 0;
        for (int m = 0; m < 10 && nm < SW_MAX_SLOPE_HOLES; m++) {
            double want = 0.5 * (m + 1);
            int j = (int)floor((want - r->o.rps_from) / r->o.rps_step + 0.5);
            if (j < 0 || j >= r->nrps || fabs(r->rpss[j] - want) > 0.26 * r->o.rps_step || !isfinite(x[j])) continue;
            mx[nm] = x[j], my[nm] = y[j], nm++;
            if (p.n_notes < RP_MAX_NOTES) p.notes[p.n_notes++] = (rp_note){x[j], y[j], mark_text[m], cand_colour(i)};
        }
        p.s[p.n_series++] = (rp_series){NULL, nm, mx, my, cand_colour(i), 0, 0, DOT, NULL, 0.55, NULL};
        dp_x[i] = !q->st && !q->r.stuck ? q->r.speed * 1e3 : NAN;
        dp_c[i] = !q->st && !q->r.stuck ? q->r.cost_of_transport : NAN;
        p.s[p.n_series++] = (rp_series){NULL, 1, &dp_x[i], &dp_c[i], cand_colour(i), 0, 0, RING, NULL, 1.7, NULL};
    }
    if (!any) p.xmin = 0, p.xmax = 1, p.ymin = 1, p.ymax = 10;
    p.s[p.n_series++] = (rp_series){"design point", 0, NULL, NULL, RP_BLACK, 0, 0, RING, NULL, 1.4, NULL};
    snprintf(pre, sizeof pre, "t%d-cot", k);
    if ((st = rp_plot_svg(&r->fig_cot[k], &p, pre))) goto out;
    r->stats.plots++;
out:
    free(hx);
    free(hy);
    free(sy);
    free(cx);
    free(cy);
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

static int plot_study(sw_report *r, int si)
{
    rf_study *s = &r->s[si];
    size_t n = s->n;
    int st = SW_OK;
    double *ix = malloc((n + 1) * sizeof *ix), *best = malloc((n + 1) * sizeof *best);
    double *y[4];
    for (int c = 0; c < 4; c++) y[c] = malloc((n + 1) * sizeof *y[c]);
    double *px = malloc((n + 1) * 4 * sizeof *px), *py = malloc((n + 1) * 4 * sizeof *py);
    double *pv = malloc((n + 1) * sizeof *pv);
    if (!ix || !best || !y[0] || !y[1] || !y[2] || !y[3] || !px || !py || !pv) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory for the study plots");
        goto out;
    }
    char title[300], ylab[160], pre[32], lab[4][96];
    /* convergence: objective vs evaluation, by status, and the best so far */
    rp_plot p;
    memset(&p, 0, sizeof p);
    p.xmin = p.xmax = p.ymin = p.ymax = NAN;
    snprintf(title, sizeof title, "Study %s: objective vs evaluation", s->name);
    axis_label(ylab, sizeof ylab, s->objective_quantity);
    char xlab[2][160];
    p.title = title;
    p.xlabel = "evaluation (history order)";
    p.ylabel = ylab;
    double run = NAN;
    int logy = !strcmp(s->objective_quantity, "cost_of_transport");
    size_t cnt[4] = {0, 0, 0, 0};
    for (size_t j = 0; j < n; j++) {
        ix[j] = (double)s->index[j];
        double o = s->obj[j];
        int cls = !strcmp(s->status[j], "ok") ? 0 : !strcmp(s->status[j], "stuck") ? 1
                  : !strcmp(s->status[j], "infeasible") ? 2 : 3;
        for (int c = 0; c < 4; c++) y[c][j] = NAN;
        if (isfinite(o)) y[cls][j] = o, cnt[cls]++;
        if (is_feasible_status(s->status[j]) && isfinite(o))
            run = isnan(run) ? o : s->minimize ? fmin(run, o) : fmax(run, o);
        best[j] = run;
        if (logy && !(o > 0)) y[cls][j] = NAN;
    }
    p.logy = logy;
    snprintf(lab[0], sizeof lab[0], "moving (%zu)", cnt[0]);
    snprintf(lab[1], sizeof lab[1], "stuck (%zu)", cnt[1]);
    snprintf(lab[2], sizeof lab[2], "infeasible (%zu)", cnt[2]);
    p.s[p.n_series++] = (rp_series){"best so far", (int)n, ix, best, RP_BLACK, 1, 2.0, NULL, NULL, 0, NULL};
    p.s[p.n_series++] = (rp_series){lab[0], (int)n, ix, y[0], 1, 0, 0, DOT, NULL, 0.7, NULL};
    p.s[p.n_series++] = (rp_series){cnt[1] ? lab[1] : NULL, (int)n, ix, y[1], RP_GREY, 0, 0, RING, NULL, 0.8, NULL};
    p.s[p.n_series++] = (rp_series){cnt[2] ? lab[2] : NULL, (int)n, ix, y[2], 2, 0, 0, TRI, NULL, 0.7, NULL};
    snprintf(pre, sizeof pre, "s%d-conv", si);
    if ((st = rp_plot_svg(&r->fig_conv[si], &p, pre))) goto out;
    r->stats.plots++;

    /* explored points */
    int nv = s->n_vars;
    int pairs[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    int np = nv >= 3 ? 3 : nv == 2 ? 1 : nv == 1 ? 1 : 0;
    for (int q = 0; q < np; q++) {
        memset(&p, 0, sizeof p);
        p.xmin = p.xmax = p.ymin = p.ymax = NAN;
        double bx[1], by[1];
        if (nv == 1) {
            /* one variable: the objective over it */
            snprintf(title, sizeof title, "Study %s: explored points", s->name);
            p.title = title;
            axis_label(xlab[0], sizeof xlab[0], s->var[0]);
            p.xlabel = xlab[0];
            p.ylabel = ylab;
            p.logy = logy;
            for (size_t j = 0; j < n; j++) px[j] = s->x[j];
            p.s[p.n_series++] = (rp_series){lab[0], (int)n, px, y[0], 1, 0, 0, DOT, NULL, 0.7, NULL};
            p.s[p.n_series++] = (rp_series){cnt[1] ? lab[1] : NULL, (int)n, px, y[1], RP_GREY, 0, 0, RING, NULL, 0.8, NULL};
            p.s[p.n_series++] = (rp_series){cnt[2] ? lab[2] : NULL, (int)n, px, y[2], 2, 0, 0, TRI, NULL, 0.7, NULL};
            bx[0] = s->best_x[0];
            by[0] = s->found ? s->best_objective : NAN;
            snprintf(r->pts_axes[si][q], sizeof r->pts_axes[si][q], "%s", s->var[0]);
        } else {
            int a = pairs[q][0], b = pairs[q][1];
            snprintf(title, sizeof title, "Study %s: explored points", s->name);
            p.title = title;
            axis_label(xlab[0], sizeof xlab[0], s->var[a]);
            axis_label(xlab[1], sizeof xlab[1], s->var[b]);
            p.xlabel = xlab[0];
            p.ylabel = xlab[1];
            double vmin = INFINITY, vmax = -INFINITY;
            size_t m0 = 0, m1 = 0;
            double *fx = px, *fy = py, *gx = px + 2 * (n + 1), *gy = py + 2 * (n + 1);
            for (size_t j = 0; j < n; j++) {
                double xa = s->x[j * (size_t)nv + (size_t)a], xb = s->x[j * (size_t)nv + (size_t)b];
                double o = s->obj[j];
                if (is_feasible_status(s->status[j]) && isfinite(o)) {
                    fx[m0] = xa, fy[m0] = xb, pv[m0] = o, m0++;
                    if (o < vmin) vmin = o;
                    if (o > vmax) vmax = o;
                } else {
                    gx[m1] = xa, gy[m1] = xb, m1++;
                }
            }
            snprintf(lab[0], sizeof lab[0], "evaluated (%zu)", m0);
            snprintf(lab[3], sizeof lab[3], "infeasible or failed (%zu)", m1);
            p.s[p.n_series++] = (rp_series){m1 ? lab[3] : NULL, (int)m1, gx, gy, RP_GREY, 0, 0, CROSS, NULL, 0.8, NULL};
            p.s[p.n_series++] = (rp_series){lab[0], (int)m0, fx, fy, 1, 0, 0, DOT, NULL, 0.75, pv};
            if (vmax > vmin) {
                p.colour_bar = 1;
                p.vmin = vmin, p.vmax = vmax;
                p.vlabel = ylab;
            }
            bx[0] = s->best_x[a];
            by[0] = s->best_x[b];
            snprintf(r->pts_axes[si][q], sizeof r->pts_axes[si][q], "%s, %s", s->var[a], s->var[b]);
        }
        p.s[p.n_series++] = (rp_series){"best", s->found ? 1 : 0, bx, by, RP_BLACK, 0, 0, STAR, NULL, 1.5, NULL};
        snprintf(pre, sizeof pre, "s%d-pts%d", si, q);
        if ((st = rp_plot_svg(&r->fig_pts[si][q], &p, pre))) goto out;
        r->stats.plots++;
        r->n_pts[si]++;
    }
out:
    free(ix);
    free(best);
    for (int c = 0; c < 4; c++) free(y[c]);
    free(px);
    free(py);
    free(pv);
    return st;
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
static const double view_az[2] = {-55, 125}, view_el[2] = {28, -28};

/* The earlier candidate whose exported parts are the same meshes as
 * candidate i's (name, triangles, volume and size of every part), or -1. */
static int same_parts_as(const sw_report *r, int i)
{
    const rf_parts *a = r->c[i].parts;
    if (!a) return -1;
    for (int j = 0; j < i; j++) {
        const rf_parts *b = r->c[j].parts;
        if (!b || b->n_parts != a->n_parts || !a->n_parts) continue;
        int same = 1;
        for (int k = 0; k < a->n_parts && same; k++) {
            const rf_part *p = &a->parts[k], *q = &b->parts[k];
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
    sw_mesh *meshes = calloc((size_t)nm, sizeof *meshes);
    rjob *jobs = calloc((size_t)nm * 2, sizeof *jobs);
    int st = SW_OK;
    if (!meshes || !jobs) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory for the renders");
        goto out;
    }
    int mi = 0;
    for (int i = 0; i < r->nd && !st; i++) {
        cand *c = &r->c[i];
        if (!c->parts) continue;
        if (same_parts_as(r, i) >= 0) {
            mi += c->parts->n_parts;
            continue;
        }
        c->renders = calloc((size_t)(c->parts->n_parts ? c->parts->n_parts : 1), sizeof *c->renders);
        if (!c->renders) {
            st = sw__seterr(SW_ERR_NOMEM, "out of memory for the renders");
            break;
        }
        for (int p = 0; p < c->parts->n_parts; p++) {
            rf_part *q = &c->parts->parts[p];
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
            jb->st = rr_render_png_base64(&rd->png[jb->v], jb->m, view_az[jb->v], view_el[jb->v], 560, 0, rgb,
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
    if (r->computed) free_computed(r);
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
    r->slopes = malloc((size_t)r->nslope * sizeof *r->slopes);
    r->rpss = malloc((size_t)r->nrps * sizeof *r->rpss);
    r->res = calloc((size_t)r->nd * (size_t)r->nt, sizeof *r->res);
    if (!r->slopes || !r->rpss || !r->res) goto oom;
    for (int j = 0; j < r->nslope; j++) r->slopes[j] = o->slope_from_deg + j * o->slope_step_deg;
    for (int j = 0; j < r->nrps; j++) r->rpss[j] = o->rps_from + j * o->rps_step;
    size_t ntask = 0;
    for (int i = 0; i < r->nd; i++)
        for (int k = 0; k < r->nt; k++) {
            tres *q = RES(r, i, k);
            q->slope = malloc((size_t)r->nslope * sizeof *q->slope);
            q->rps = malloc((size_t)r->nrps * sizeof *q->rps);
            if (!q->slope || !q->rps) goto oom;
            ntask += 1 + (size_t)r->nslope + (size_t)r->nrps + (size_t)r->c[i].d.n_slope_holes;
        }
    task *tasks = malloc(ntask * sizeof *tasks);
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
    double t1 = now_s();
    r->stats.solve_s = t1 - t0;
    for (int k = 0; k < r->nt; k++)
        if ((st = plot_terrain(r, k))) goto fail;
    for (int s = 0; s < r->ns; s++)
        if ((st = plot_study(r, s))) goto fail;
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
    free_computed(r);
    return st;
}

size_t sw_report_design_count(const sw_report *r) { return r ? (size_t)r->nd : 0; }
size_t sw_report_terrain_count(const sw_report *r) { return r ? (size_t)r->nt : 0; }

int sw_report_result(const sw_report *r, size_t i, size_t k, sw_steady_result *out, int *status)
{
    if (!r || !out || !r->computed || i >= (size_t)r->nd || k >= (size_t)r->nt)
        return sw__seterr(SW_ERR_INVALID, "sw_report_result: no such result (computed: %d)", r ? r->computed : 0);
    const tres *q = RES(r, (int)i, (int)k);
    *out = q->r;
    if (status) *status = q->st;
    return SW_OK;
}

int sw_report_get_stats(const sw_report *r, sw_report_stats *out)
{
    if (!r || !out || !r->computed) return sw__seterr(SW_ERR_INVALID, "sw_report_get_stats: not computed");
    *out = r->stats;
    return SW_OK;
}

/* ---- formatting ------------------------------------------------------------------ */

/* As `sidewind eval --json` writes a number (%.10g; null if not finite). */
static void fmt_json(char *b, size_t cap, double v)
{
    if (isfinite(v)) snprintf(b, cap, "%.10g", v);
    else snprintf(b, cap, "null");
}

/* For reading: `sig` significant digits, fixed notation between 1e-4 and
 * 1e7 (trailing zeros kept: the digits shown are the digits known). */
static void fmt_sig(char *b, size_t cap, double v, int sig)
{
    if (!isfinite(v)) {
        snprintf(b, cap, "%s", isnan(v) ? "\xe2\x80\x94" : v > 0 ? "\xe2\x88\x9e" : "-\xe2\x88\x9e");
        return;
    }
    if (v == 0) {
        snprintf(b, cap, "0");
        return;
    }
    double a = fabs(v);
    if (a < 1e-4 || a >= 1e7) {
        snprintf(b, cap, "%.*e", sig - 1, v);
        return;
    }
    int e = (int)floor(log10(a));
    int dec = sig - 1 - e;
    if (dec < 0) dec = 0;
    snprintf(b, cap, "%.*f", dec, v);
    /* rounding may have added a digit (9.9996 -> 10.000): one decimal fewer */
    double back = strtod(b, NULL);
    if (dec > 0 && fabs(back) >= pow(10, e + 1)) snprintf(b, cap, "%.*f", dec - 1, v);
    if (!strcmp(b, "-0") || !strncmp(b, "-0.", 3)) {
        /* -0.000 is shown as 0.000 */
        int allzero = 1;
        for (const char *p = b + 1; *p; p++)
            if (*p != '0' && *p != '.') allzero = 0;
        if (allzero) memmove(b, b + 1, strlen(b));
    }
}

static void date_str(char *b, size_t cap, long long t)
{
    time_t tt = (time_t)t;
    struct tm tm;
    if (gmtime_r(&tt, &tm)) strftime(b, cap, "%Y-%m-%d %H:%M UTC", &tm);
    else snprintf(b, cap, "%lld", t);
}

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

/* The value eval --json prints for `key` (the same expressions, so the
 * same bits). */
static double eval_value(const char *key, const sw_design *d, const sw_steady_result *r)
{
    if (!strcmp(key, "speed_mm_s")) return r->speed * 1e3;
    if (!strcmp(key, "heading_deg")) return r->heading * 180.0 / 3.14159265358979323846;
    if (!strcmp(key, "lateral_speed_mm_s")) return r->vy * 1e3;
    if (!strcmp(key, "axial_speed_mm_s")) return r->vx * 1e3;
    if (!strcmp(key, "body_lengths_per_cycle")) return r->body_lengths_per_cycle;
    if (!strcmp(key, "ride_height_mm")) return r->ride_height * 1e3;
    if (!strcmp(key, "sinkage_mm")) return r->sinkage * 1e3;
    if (!strcmp(key, "foot_depth_mm")) return r->foot_depth * 1e3;
    if (!strcmp(key, "wave_bound_mm_s")) return r->wave_bound * 1e3;
    if (!strcmp(key, "exceeds_wave_bound")) return (double)r->exceeds_wave_bound;
    if (!strcmp(key, "power_W")) return r->power;
    if (!strcmp(key, "torque_Nm")) return r->torque;
    if (!strcmp(key, "cost_of_transport")) return r->cost_of_transport;
    if (!strcmp(key, "torque_margin_Nm")) return r->torque_margin;
    if (!strcmp(key, "roll_moment_Nm")) return r->roll_moment;
    if (!strcmp(key, "roll_moment_mgR")) return r->roll_moment / (d->mass * 9.80665 * 0.5 * d->shell_diameter);
    if (!strcmp(key, "yaw_moment_Nm")) return r->yaw_moment;
    if (!strcmp(key, "yaw_moment_mgR")) return r->yaw_moment / (d->mass * 9.80665 * 0.5 * d->shell_diameter);
    if (!strcmp(key, "stuck")) return (double)r->stuck;
    if (!strcmp(key, "stick_margin_mg")) return r->stick_margin / (d->mass * 9.80665);
    if (!strcmp(key, "converged")) return (double)r->converged;
    if (!strcmp(key, "iterations")) return (double)r->iterations;
    if (!strcmp(key, "evaluations")) return (double)r->evaluations;
    if (!strcmp(key, "residual_N")) return r->residual;
    if (!strcmp(key, "slope_deg")) return d->slope * 180.0 / 3.14159265358979323846;
    if (!strcmp(key, "motor_rps")) return d->motor_rps;
    if (!strcmp(key, "mass_g")) return d->mass * 1e3;
    return NAN;
}

/* ---- HTML ------------------------------------------------------------------------ */

static const char *const css[] = {
    ":root{--fg:#1b2230;--muted:#5d6675;--line:#d9dde4;--head:#e9eef4;--navy:#1f3b57;--diff:#fff0b3;"
    "--diffbar:#d39e00;--best:#dcf2e2}\n",
    "*{box-sizing:border-box}\n",
    "html{-webkit-print-color-adjust:exact;print-color-adjust:exact}\n",
    "body{margin:0;font:15px/1.45 'DejaVu Sans',system-ui,-apple-system,'Segoe UI',Helvetica,Arial,sans-serif;"
    "color:var(--fg);background:#fff}\n",
    "header.top{background:var(--navy);color:#fff;padding:20px 0 16px}\n",
    ".wrap{max-width:1280px;margin:0 auto;padding:0 24px}\n",
    "h1{font-size:25px;margin:0 0 6px;font-weight:700;letter-spacing:.2px}\n",
    "header .sub{margin:0;color:#d5e1ed;font-size:14px}\n",
    "nav.toc{background:#f3f5f8;border-bottom:1px solid var(--line);font-size:14px}\n",
    "nav.toc .wrap{padding-top:8px;padding-bottom:8px}\n",
    "nav.toc a{color:var(--navy);text-decoration:none;margin-right:18px;white-space:nowrap}\n",
    "nav.toc a:hover{text-decoration:underline}\n",
    "main{padding-bottom:40px}\n",
    "h2{font-size:21px;color:var(--navy);border-bottom:2px solid var(--navy);padding-bottom:4px;margin:34px 0 12px}\n",
    "h3{font-size:17px;margin:22px 0 8px}\n",
    "p{margin:6px 0 10px;max-width:1000px}\n",
    ".note{color:var(--muted);font-size:13.5px}\n",
    "table{border-collapse:collapse;font-variant-numeric:tabular-nums;margin:6px 0 14px;font-size:14px}\n",
    "th,td{border-bottom:1px solid var(--line);padding:3px 10px;text-align:left;vertical-align:baseline}\n",
    "thead th{position:sticky;top:0;background:var(--head);z-index:2;border-bottom:2px solid #9aa6b6;"
    "vertical-align:bottom}\n",
    "td.num,th.num{text-align:right}td.num{white-space:nowrap}\n",
    "tbody tr:nth-child(even) td{background:#fafbfc}\n",
    "tr.sect th{background:#f1f4f8;color:var(--navy);font-weight:700;padding-top:7px;border-bottom:1px solid #c5ccd6}\n",
    "td.diff{background:var(--diff)!important;font-weight:700;box-shadow:inset 3px 0 0 var(--diffbar)}\n",
    "td.best{background:var(--best)!important;font-weight:700}\n",
    "td.na{color:#8a919c}\n",
    ".key{font-family:'DejaVu Sans Mono',ui-monospace,Menlo,Consolas,monospace;font-size:12.5px}\n",
    "td.help{color:var(--muted);font-size:12.5px;max-width:420px;min-width:180px}\n",
    ".tscroll{overflow-x:auto;max-width:100%}\n",
    ".unit{color:var(--muted);font-size:12.5px;white-space:nowrap}\n",
    ".sw{display:inline-block;width:22px;height:4px;vertical-align:middle;margin-right:6px;border-radius:2px}\n",
    ".file{display:block;font-weight:400;color:var(--muted);font-size:11.5px;font-family:'DejaVu Sans Mono',"
    "ui-monospace,monospace;word-break:break-all;max-width:300px;margin-left:auto}\n",
    ".badge{display:inline-block;padding:0 7px;border-radius:9px;font-size:12px;font-weight:700;line-height:18px}\n",
    ".b-ok{background:#d4efdc;color:#17492a}.b-stuck{background:#fde1c6;color:#873600}"
    ".b-fail{background:#f9d2d2;color:#8b0000}\n",
    ".small{font-size:12px;color:var(--muted)}\n",
    "ul.find{margin:6px 0 12px 0;padding-left:22px;max-width:1050px}ul.find li{margin:3px 0}\n",
    ".figs{display:grid;grid-template-columns:repeat(auto-fit,minmax(540px,1fr));gap:16px;margin:10px 0 8px}\n",
    "figure{margin:0;border:1px solid var(--line);border-radius:6px;padding:8px 10px 8px;background:#fff;"
    "break-inside:avoid}\n",
    "figcaption{font-size:13px;color:var(--muted);margin-top:4px}\n",
    "svg.plot{width:100%;height:auto;display:block}\n",
    ".renders{display:grid;grid-template-columns:repeat(auto-fill,minmax(430px,1fr));gap:12px;margin:8px 0 16px;"
    "align-items:start}\n",
    ".renders figure{padding:6px}\n",
    ".renders .pair{display:flex;gap:6px}.renders .pair img{width:50%;height:auto;border:1px solid #eceef2;"
    "border-radius:3px;background:#fff}\n",
    "details{margin:6px 0}summary{cursor:pointer;color:var(--navy)}\n",
    "pre{background:#f6f7f9;border:1px solid var(--line);border-radius:4px;padding:8px 10px;font-size:12px;"
    "overflow-x:auto;max-height:420px}\n",
    "code{font-family:'DejaVu Sans Mono',ui-monospace,monospace;font-size:12.5px;background:#f1f3f6;padding:0 3px;"
    "border-radius:3px}\n",
    "input.onlydiff{margin:0 6px 0 0;vertical-align:middle}label.onlydiff{font-size:13.5px;color:var(--navy);"
    "cursor:pointer}\n",
    "#onlydiff:checked~table.cands tr.same,#onlydiff:checked~.tscroll table.cands tr.same{display:none}\n",
    "footer{border-top:1px solid var(--line);color:var(--muted);font-size:12.5px;padding:10px 0 30px}\n",
    "@media print{header.top{background:none;color:#000;border-bottom:2px solid #000;padding:0 0 6px}"
    "header .sub{color:#333}nav.toc,input.onlydiff,label.onlydiff{display:none}.wrap{max-width:none;padding:0}"
    "thead th{position:static}body{font-size:11pt}table{font-size:9.5pt}"
    ".figs{grid-template-columns:1fr 1fr;gap:8px}figure,tr{break-inside:avoid}h2,h3{break-after:avoid}"
    "pre{max-height:none;white-space:pre-wrap}details{display:none}td.help{font-size:8pt}.file{font-size:7.5pt;"
    "max-width:170px}.renders{grid-template-columns:1fr 1fr 1fr}.renders figure{break-inside:avoid}"
    "figcaption{font-size:8.5pt}}\n"};

static void td_text(rb_buf *b, const char *cls, const char *text)
{
    rb_puts(b, "<td");
    if (cls && *cls) rb_printf(b, " class=\"%s\"", cls);
    rb_puts(b, ">");
    rb_html(b, text);
    rb_puts(b, "</td>");
}

static void cand_head(rb_buf *b, const sw_report *r, const char *first, int files)
{
    rb_puts(b, "<thead><tr>");
    rb_puts(b, first);
    for (int i = 0; i < r->nd; i++) {
        char hex[8];
        rp_colour_hex(cand_colour(i), hex);
        rb_printf(b, "<th class=\"num\" data-design=\"%d\"><span class=\"sw\" style=\"background:%s\"></span>", i, hex);
        rb_html(b, r->c[i].label);
        if (files) {
            rb_puts(b, "<span class=\"file\">");
            rb_html(b, r->c[i].path[0] ? r->c[i].path : "(embedded default)");
            rb_puts(b, "</span>");
        }
        rb_puts(b, "</th>");
    }
    rb_puts(b, "</tr></thead>\n");
}

static void state_badge(rb_buf *b, const tres *q, double mg)
{
    if (q->st == SW_ERR_NO_STEADY || (!q->st && !q->r.converged)) {
        rb_puts(b, "<span class=\"badge b-fail\">no steady state</span>");
    } else if (q->st) {
        rb_puts(b, "<span class=\"badge b-fail\">failed</span>");
    } else if (q->r.stuck) {
        char m[40];
        fmt_sig(m, sizeof m, q->r.stick_margin / mg, 3);
        rb_printf(b, "<span class=\"badge b-stuck\">stuck</span> <span class=\"small\">margin %s m g</span>", m);
    } else {
        rb_puts(b, "<span class=\"badge b-ok\">moving</span>");
    }
}

static void write_header(rb_buf *b, const sw_report *r)
{
    char date[64];
    date_str(date, sizeof date, r->date);
    rb_puts(b, "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
               "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n");
    rb_printf(b, "<meta name=\"generator\" content=\"sidewind %s\">\n<title>", sw_version());
    rb_html(b, r->title);
    rb_puts(b, "</title>\n<style>\n");
    for (size_t i = 0; i < sizeof css / sizeof css[0]; i++) rb_puts(b, css[i]);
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
        rp_colour_hex(cand_colour(i), hex);
        rb_printf(b, "<tr><td><span class=\"sw\" style=\"background:%s\"></span><b>", hex);
        rb_html(b, c->label);
        rb_printf(b, "</b></td><td class=\"num\">&theta; = %.4g&deg;, %.4g rev/s, %.4g g</td>", deg_of(c->d.slope),
                  c->d.motor_rps, c->d.mass * 1e3);
        for (int k = 0; k < r->nt; k++) {
            const tres *q = RES(r, i, k);
            char v[64], js[64], bl[64];
            double sp = eval_value("speed_mm_s", &c->d, &q->r);
            fmt_json(js, sizeof js, sp);
            rb_printf(b, "<td class=\"num\" data-design=\"%d\" data-terrain=\"%d\" data-key=\"speed_mm_s\" "
                         "data-value=\"%s\">",
                      i, k, js);
            if (moving(q)) {
                fmt_sig(v, sizeof v, sp, 4);
                fmt_sig(bl, sizeof bl, q->r.body_lengths_per_cycle, 3);
                rb_printf(b, "<b>%s</b> <span class=\"small\">(%s)</span>", v, bl);
            } else {
                state_badge(b, q, c->d.mass * G_EVAL);
            }
            rb_puts(b, "</td>");
        }
        rb_puts(b, "</tr>\n");
    }
    rb_puts(b, "</tbody></table>\n<ul class=\"find\">\n");
    for (int k = 0; k < r->nt; k++) {
        int best = -1;
        for (int i = 0; i < r->nd; i++) {
            const tres *q = RES(r, i, k);
            if (moving(q) && (best < 0 || q->r.speed > RES(r, best, k)->r.speed)) best = i;
        }
        rb_puts(b, "<li>On <b>");
        rb_html(b, r->t[k].name);
        rb_puts(b, "</b>: ");
        if (best < 0) {
            rb_puts(b, "no candidate moves");
        } else {
            const tres *q = RES(r, best, k);
            char v[40], bl[40], cot[40], hd[40];
            fmt_sig(v, sizeof v, q->r.speed * 1e3, 4);
            fmt_sig(bl, sizeof bl, q->r.body_lengths_per_cycle, 3);
            fmt_sig(cot, sizeof cot, q->r.cost_of_transport, 3);
            fmt_sig(hd, sizeof hd, deg_of(q->r.heading), 3);
            rb_puts(b, r->nd > 1 ? "fastest is <b>" : "<b>");
            rb_html(b, r->c[best].label);
            rb_printf(b, "</b>, %s mm/s (%s body lengths per cycle, heading %s&deg;, cost of transport %s)", v, bl, hd,
                      cot);
        }
        int first = 1;
        for (int i = 0; i < r->nd; i++) {
            const tres *q = RES(r, i, k);
            if (moving(q)) continue;
            rb_puts(b, first ? "; " : ", ");
            first = 0;
            rb_html(b, r->c[i].label);
            if (!q->st && q->r.stuck) {
                char m[40];
                fmt_sig(m, sizeof m, q->r.stick_margin / (r->c[i].d.mass * G_EVAL), 3);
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
        const rf_study *st = &r->s[s];
        char v[40];
        fmt_sig(v, sizeof v, st->best_objective, 5);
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
    if (r->nd > 1)
        rb_puts(b, "<input type=\"checkbox\" id=\"onlydiff\" class=\"onlydiff\"><label for=\"onlydiff\" "
                   "class=\"onlydiff\">show only the rows that differ</label>\n");
    /* many candidates: the table scrolls sideways (its header then no longer sticks) */
    int scroll = r->nd > 5;
    if (scroll) rb_puts(b, "<div class=\"tscroll\">");
    rb_puts(b, "<table class=\"cands\">");
    cand_head(b, r, "<th>key</th><th>meaning</th>", 1);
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
        td_text(&rows, "help", k->help);
        for (int i = 0; i < r->nd; i++) {
            rb_printf(&rows, "<td class=\"num%s\" data-design=\"%d\" data-key=\"", i > 0 && strcmp(vals[i], vals[0]) ? " diff" : "", i);
            rb_html(&rows, k->key);
            rb_puts(&rows, "\" data-value=\"");
            /* as `sidewind design show --json` writes it */
            if (k->type == SW_KEY_STRING) rb_puts(&rows, "&quot;"), rb_html(&rows, vals[i]), rb_puts(&rows, "&quot;");
            else if (k->type == SW_KEY_LIST) rb_puts(&rows, "["), rb_html(&rows, vals[i]), rb_puts(&rows, "]");
            else rb_html(&rows, vals[i]);
            rb_puts(&rows, "\">");
            rb_html(&rows, vals[i]);
            rb_puts(&rows, "</td>");
        }
        rb_puts(&rows, "</tr>\n");
    }
    rb_free(&rows);
    /* derived quantities */
    rb_buf drows = {0};
    int ddiff = 0;
    for (size_t qi = 0; qi < sw_opt_quantity_count(); qi++) {
        const sw_opt_quantity_info *q = sw_opt_quantity_at(qi);
        if (q->kind != SW_QTY_DERIVED) continue;
        char js[SW_REPORT_MAX_DESIGNS][48], disp[SW_REPORT_MAX_DESIGNS][48];
        int diff = 0;
        for (int i = 0; i < r->nd; i++) {
            double v = NAN;
            sw_opt_quantity_eval(&v, q->name, &r->c[i].d, NULL);
            fmt_json(js[i], sizeof js[i], v);
            if (!strcmp(q->name, "slope_in_hole_set")) snprintf(disp[i], sizeof disp[i], "%s", v != 0 ? "yes" : "no");
            else if (isfinite(v)) snprintf(disp[i], sizeof disp[i], "%.6g", v);
            else snprintf(disp[i], sizeof disp[i], "n/a");
            diff |= i > 0 && strcmp(disp[i], disp[0]);
        }
        ddiff |= diff;
        rb_printf(&drows, "<tr class=\"%s\"><td class=\"key\">", diff ? "differs" : "same");
        rb_html(&drows, q->name);
        rb_puts(&drows, "</td>");
        td_text(&drows, "help", q->help);
        for (int i = 0; i < r->nd; i++) {
            rb_printf(&drows, "<td class=\"num%s\" data-design=\"%d\" data-key=\"", i > 0 && strcmp(disp[i], disp[0]) ? " diff" : "", i);
            rb_html(&drows, q->name);
            rb_printf(&drows, "\" data-value=\"%s\">", js[i]);
            rb_html(&drows, disp[i]);
            rb_puts(&drows, "</td>");
        }
        rb_puts(&drows, "</tr>\n");
    }
    rb_printf(b, "<tr class=\"sect%s\"><th colspan=\"%d\">derived (computed from the keys above)</th></tr>\n",
              ddiff ? "" : " same", 2 + r->nd);
    if (drows.s) rb_write(b, drows.s, drows.n);
    rb_free(&drows);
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
    cand_head(b, r, "<th>quantity</th><th>unit</th>", 0);
    rb_puts(b, "<tbody>\n<tr><td>state</td><td></td>");
    for (int i = 0; i < r->nd; i++) {
        rb_puts(b, "<td class=\"num\">");
        state_badge(b, RES(r, i, k), r->c[i].d.mass * G_EVAL);
        rb_puts(b, "</td>");
    }
    rb_puts(b, "</tr>\n");
    for (size_t ri = 0; ri < N_RROWS; ri++) {
        const rrow *w = &rrows[ri];
        int best = -1;
        double bv = NAN;
        if ((w->flags & (R_BEST_MAX | R_BEST_MIN)) && r->nd > 1)
            for (int i = 0; i < r->nd; i++) {
                const tres *q = RES(r, i, k);
                if (!moving(q)) continue;
                double v = eval_value(w->key, &r->c[i].d, &q->r);
                if (!isfinite(v)) continue;
                if (best < 0 || ((w->flags & R_BEST_MAX) ? v > bv : v < bv)) best = i, bv = v;
            }
        rb_printf(b, "<tr><td>%s</td><td class=\"unit\">%s</td>", w->label, w->unit);
        for (int i = 0; i < r->nd; i++) {
            const tres *q = RES(r, i, k);
            const sw_design *d = &r->c[i].d;
            double v = eval_value(w->key, d, &q->r);
            int invalid = q->st && q->st != SW_ERR_NO_STEADY; /* no eval output at all */
            char js[48], disp[80];
            const char *cls = "num";
            if (w->kind == R_BOOL) snprintf(js, sizeof js, "%s", invalid ? "null" : v != 0 ? "true" : "false");
            else fmt_json(js, sizeof js, invalid ? NAN : v);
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
                fmt_sig(disp, sizeof disp, v, w->sig);
            }
            if (i == best) cls = "num best";
            rb_printf(b, "<td class=\"%s\" data-design=\"%d\" data-key=\"%s\" data-value=\"%s\">", cls, i, w->key, js);
            rb_html(b, disp);
            rb_puts(b, "</td>");
        }
        rb_puts(b, "</tr>\n");
    }
    int anymsg = 0;
    for (int i = 0; i < r->nd; i++) anymsg |= RES(r, i, k)->msg[0] || RES(r, i, k)->r.message[0];
    if (anymsg) {
        rb_puts(b, "<tr><td>solver message</td><td></td>");
        for (int i = 0; i < r->nd; i++) {
            const tres *q = RES(r, i, k);
            rb_printf(b, "<td class=\"help\" data-design=\"%d\" data-key=\"message\">", i);
            rb_html(b, q->r.message[0] ? q->r.message : q->msg);
            rb_puts(b, "</td>");
        }
        rb_puts(b, "</tr>\n");
    }
    rb_puts(b, r->nd > 5 ? "</tbody></table></div>\n" : "</tbody></table>\n");
    if (r->nd > 1) rb_puts(b, "<p class=\"note\">Green: the best moving candidate (fastest; lowest cost of transport).</p>\n");
    rb_puts(b, "<div class=\"figs\">\n<figure>");
    rb_write(b, r->fig_slope[k].s ? r->fig_slope[k].s : "", r->fig_slope[k].n);
    rb_printf(b, "<figcaption>Speed over the slope &theta; of the wave plane, %g&ndash;%g&deg; in steps of %g&deg;, at "
                 "each candidate's motor speed. Markers: the anchor's slope holes; &#9675;: the candidate's design "
                 "point. Speed 0: stuck (a steady state); gaps: no steady state.</figcaption></figure>\n",
              r->o.slope_from_deg, r->o.slope_to_deg, r->o.slope_step_deg);
    rb_puts(b, "<figure>");
    rb_write(b, r->fig_rps[k].s ? r->fig_rps[k].s : "", r->fig_rps[k].n);
    rb_printf(b, "<figcaption>Speed over the motor speed, %g&ndash;%g rev/s in steps of %g, at each candidate's slope "
                 "hole. &#9675;: the design point.</figcaption></figure>\n",
              r->o.rps_from, r->o.rps_to, r->o.rps_step);
    rb_puts(b, "<figure>");
    rb_write(b, r->fig_cot[k].s ? r->fig_cot[k].s : "", r->fig_cot[k].n);
    rb_printf(b, "<figcaption>Cost of transport P/(m g v) against speed along the motor-speed sweep (%g&ndash;%g "
                 "rev/s) at each candidate's slope: the numbers on the curves are the motor speed in rev/s; stuck "
                 "points (infinite cost) are left out. &#9675;: the design point.</figcaption></figure>\n</div>\n"
                 "</section>\n",
              r->o.rps_from, r->o.rps_to);
}

static void num_cell(rb_buf *b, double v, int sig)
{
    char s[48];
    fmt_sig(s, sizeof s, v, sig);
    td_text(b, isfinite(v) ? "num" : "num na", s);
}

static void write_studies(rb_buf *b, const sw_report *r, int secno)
{
    if (!r->ns) return;
    rb_printf(b, "<section id=\"studies\"><h2>%d. Optimization studies</h2>\n", secno);
    for (int si = 0; si < r->ns; si++) {
        const rf_study *s = &r->s[si];
        rb_printf(b, "<h3 id=\"study-%d\">Study ", si + 1);
        rb_html(b, s->name);
        rb_puts(b, " <span class=\"file\" style=\"display:inline\">");
        rb_html(b, s->dir);
        rb_puts(b, "</span></h3>\n<table class=\"study\"><tbody>\n");
        rb_puts(b, "<tr><td>objective</td>");
        td_text(b, "", s->objective);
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
        td_text(b, "", alg);
        rb_puts(b, "</tr>\n<tr><td>best</td><td>");
        if (s->found) {
            char v[48];
            fmt_sig(v, sizeof v, s->best_objective, 6);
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
        char ev[200];
        snprintf(ev, sizeof ev, "%ld (%ld failed, %ld infeasible, %ld stuck) in %.3g s, seed %ld", s->evaluations,
                 s->failed, s->infeasible, s->stuck, s->wall_time, s->seed);
        td_text(b, "", ev);
        rb_puts(b, "</tr>\n<tr><td>stop</td>");
        td_text(b, "", s->stop_reason);
        rb_printf(b, "</tr>\n<tr><td>resolution</td><td>n_phi %d, n_psi %d, tol %g</td></tr>\n", s->n_phi, s->n_psi,
                  s->tol);
        rb_puts(b, "</tbody></table>\n");
        if (s->n_constraints) {
            rb_puts(b, "<table class=\"cons\"><thead><tr><th>constraint</th><th class=\"num\">min</th>"
                       "<th class=\"num\">max</th><th class=\"num\">value at the best</th><th>holds</th></tr></thead><tbody>\n");
            for (int j = 0; j < s->n_constraints; j++) {
                const rf_constraint *c = &s->cons[j];
                rb_puts(b, "<tr><td class=\"key\">");
                rb_html(b, c->quantity);
                if (c->implicit) rb_puts(b, " <span class=\"small\">(implicit)</span>");
                rb_puts(b, "</td>");
                num_cell(b, c->min, 6);
                num_cell(b, c->max, 6);
                num_cell(b, c->value, 6);
                rb_printf(b, "<td>%s</td></tr>\n", !c->applies ? "n/a" : c->holds ? "yes" : "<b>no</b>");
            }
            rb_puts(b, "</tbody></table>\n");
        }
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

static void write_parts(rb_buf *b, const sw_report *r, int secno)
{
    rb_printf(b, "<section id=\"parts\"><h2>%d. Printable parts</h2>\n", secno);
    int any = 0;
    for (int i = 0; i < r->nd; i++) {
        const cand *c = &r->c[i];
        if (!c->parts) continue;
        any = 1;
        const rf_parts *p = c->parts;
        rb_printf(b, "<h3 id=\"parts-%d\">", i + 1);
        rb_html(b, c->label);
        rb_puts(b, " <span class=\"file\" style=\"display:inline\">");
        rb_html(b, p->path);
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
        rb_puts(b, ".</p>\n<table class=\"manifest\"><thead><tr><th>part</th><th>file</th><th>format</th>"
                   "<th class=\"num\">count</th><th class=\"num\">triangles</th><th class=\"num\">volume<br>"
                   "<span class=\"unit\">mm&sup3;</span></th><th class=\"num\">mass each<br><span class=\"unit\">g</span>"
                   "</th><th class=\"num\">bounding box<br><span class=\"unit\">mm</span></th><th>checks</th></tr></thead>"
                   "<tbody>\n");
        for (int j = 0; j < p->n_parts; j++) {
            const rf_part *q = &p->parts[j];
            rb_puts(b, "<tr>");
            td_text(b, "", q->name);
            td_text(b, "key", q->file);
            td_text(b, q->format[0] ? "" : "na", q->format[0] ? q->format : "\xe2\x80\x94");
            rb_printf(b, "<td class=\"num\">%d</td>", q->count);
            if (q->triangles >= 0) rb_printf(b, "<td class=\"num\">%ld</td>", q->triangles);
            else td_text(b, "num na", "\xe2\x80\x94");
            num_cell(b, q->volume_mm3, 5);
            num_cell(b, q->mass_g, 4);
            if (q->has_bbox)
                rb_printf(b, "<td class=\"num\">%.1f &times; %.1f &times; %.1f</td>", q->bbox_max[0] - q->bbox_min[0],
                          q->bbox_max[1] - q->bbox_min[1], q->bbox_max[2] - q->bbox_min[2]);
            else td_text(b, "num na", "\xe2\x80\x94");
            if (!q->checks_known) rb_puts(b, "<td class=\"na\">not given</td>");
            else if (q->checks_ok) rb_puts(b, "<td><span class=\"badge b-ok\">printable</span></td>");
            else {
                rb_puts(b, "<td><span class=\"badge b-fail\">");
                rb_html(b, q->checks);
                rb_puts(b, "</span></td>");
            }
            rb_puts(b, "</tr>\n");
        }
        rb_puts(b, "</tbody></table>\n");
        int same = same_parts_as(r, i);
        if (same >= 0) {
            rb_puts(b, "<p class=\"note\">The same meshes as <b>");
            rb_html(b, r->c[same].label);
            rb_puts(b, "</b>'s parts (every part has the same triangles, volume and size): see the renders there.</p>\n");
        }
        if (c->renders) {
            rb_printf(b, "<p class=\"note\">Each part in its print frame (z up), flat shaded: left from azimuth %g&deg;, "
                         "elevation %g&deg; (front, right, above); right from azimuth %g&deg;, elevation %g&deg; "
                         "(the opposite side, from below).</p>\n",
                      view_az[0], view_el[0], view_az[1], view_el[1]);
            rb_puts(b, "<div class=\"renders\">\n");
            for (int j = 0; j < p->n_parts; j++) {
                const rf_part *q = &p->parts[j];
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

static void write_yaml_block(rb_buf *b, int is_design, const void *obj)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) return;
    if (is_design) sw_design_write_yaml(f, (const sw_design *)obj);
    else sw_terrain_write_yaml(f, (const sw_terrain *)obj);
    fclose(f);
    rb_puts(b, "<pre>");
    if (buf) rb_html(b, buf);
    rb_puts(b, "</pre>");
    free(buf);
}

static void write_settings(rb_buf *b, const sw_report *r, int secno)
{
    char date[64];
    date_str(date, sizeof date, r->date);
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
        td_text(b, "key", t->name);
        if (t->has_coefficients) {
            size_t l = 0;
            char co[400];
            co[0] = '\0';
            for (int j = 0; j < SW_NCOEF && l < sizeof co; j++) {
                sw_format_scaled(z, sizeof z, t->coef[j], 1e6);
                l += (size_t)snprintf(co + l, sizeof co - l, "%s%s %s", j ? ", " : "own set: ", sw_coef_names[j], z);
            }
            td_text(b, "help", co);
        } else {
            sw_format_scaled(z, sizeof z, t->zeta, 1e6);
            td_text(b, "num", z);
        }
        rb_printf(b, "<td class=\"num\">%.6g</td><td class=\"num\">%.6g</td><td class=\"num\">%.6g</td>"
                     "<td class=\"num\">%.6g</td><td class=\"num\">%.6g</td><td>%s</td>",
                  t->C, t->gamma0 / SW_DEG, t->lambda, t->rho_c, t->dh_k, sw_dh_mode_str(t->dh_mode));
        td_text(b, "help", t->source);
        rb_puts(b, "</tr>\n");
    }
    rb_puts(b, "</tbody></table>\n<h3>Inputs</h3>\n<ul class=\"find\">\n");
    for (int i = 0; i < r->nd; i++) {
        rb_puts(b, "<li><b>");
        rb_html(b, r->c[i].label);
        rb_puts(b, "</b>: <code>");
        rb_html(b, r->c[i].path[0] ? r->c[i].path : "(the embedded default design)");
        rb_puts(b, "</code><details><summary>the complete resolved design (YAML; loads back to the same values)"
                   "</summary>");
        write_yaml_block(b, 1, &r->c[i].d);
        rb_puts(b, "</details></li>\n");
    }
    for (int k = 0; k < r->nt; k++) {
        rb_puts(b, "<li>terrain <b>");
        rb_html(b, r->t[k].name);
        rb_puts(b, "</b><details><summary>every value (YAML)</summary>");
        write_yaml_block(b, 0, &r->t[k]);
        rb_puts(b, "</details></li>\n");
    }
    for (int s = 0; s < r->ns; s++) {
        rb_puts(b, "<li>study folder <code>");
        rb_html(b, r->s[s].dir);
        rb_puts(b, "</code> (summary.json, history.csv)</li>\n");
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

static int build_html(rb_buf *b, const sw_report *r)
{
    if (!r || !r->computed) return sw__seterr(SW_ERR_INVALID, "report: write after sw_report_compute()");
    write_header(b, r);
    rb_puts(b, "<main><div class=\"wrap\">\n");
    write_summary(b, r);
    write_candidates(b, r);
    int sec = 3;
    for (int k = 0; k < r->nt; k++) write_terrain(b, r, k, sec++);
    if (r->val.run) rv_write(b, &r->val, sec++);
    if (r->ns) write_studies(b, r, sec++);
    write_parts(b, r, sec++);
    write_settings(b, r, sec++);
    char date[64];
    date_str(date, sizeof date, r->date);
    rb_printf(b, "</div></main>\n<footer><div class=\"wrap\" id=\"end\">sidewind %s &middot; %s &middot; one "
                 "self-contained file: no scripts, nothing loaded from elsewhere.</div></footer>\n</body>\n</html>\n",
              sw_version(), date);
    return b->oom ? sw__seterr(SW_ERR_NOMEM, "out of memory for the page") : SW_OK;
}

int sw_report_write_html(const sw_report *r, FILE *f)
{
    if (!f) return sw__seterr(SW_ERR_INVALID, "sw_report_write_html: no stream");
    rb_buf b = {0};
    int st = build_html(&b, r);
    if (!st && fwrite(b.s, 1, b.n, f) != b.n) st = sw__seterr(SW_ERR_IO, "cannot write the page: %s", strerror(errno));
    rb_free(&b);
    return st;
}

/* "dir/.name.tmp.PID" for path "dir/name". */
static int temp_path(char *out, size_t cap, const char *path)
{
    const char *slash = strrchr(path, '/');
    int n = slash ? snprintf(out, cap, "%.*s/.%s.tmp.%ld", (int)(slash - path), path, slash + 1, (long)getpid())
                  : snprintf(out, cap, ".%s.tmp.%ld", path, (long)getpid());
    return n < 0 || (size_t)n >= cap ? -1 : 0;
}

int sw_report_check_output(const char *path)
{
    if (!path || !*path) return sw__seterr(SW_ERR_IO, "report: no output file name");
    size_t n = strlen(path);
    if (path[n - 1] == '/') return sw__seterr(SW_ERR_IO, "%s: is a folder name, not a file", path);
    struct stat sb;
    if (stat(path, &sb) == 0 && S_ISDIR(sb.st_mode)) return sw__seterr(SW_ERR_IO, "%s: is a folder", path);
    char tmp[4200];
    if (temp_path(tmp, sizeof tmp, path)) return sw__seterr(SW_ERR_IO, "%s: name too long", path);
    FILE *f = fopen(tmp, "wx");
    if (!f) return sw__seterr(SW_ERR_IO, "%s: cannot write there: %s", path, strerror(errno));
    fclose(f);
    remove(tmp);
    return SW_OK;
}

int sw_report_save(const sw_report *r, const char *path)
{
    int st = sw_report_check_output(path);
    if (st) return st;
    rb_buf b = {0};
    st = build_html(&b, r);
    if (st) {
        rb_free(&b);
        return st;
    }
    char tmp[4200];
    temp_path(tmp, sizeof tmp, path);
    FILE *f = fopen(tmp, "w");
    if (!f) {
        rb_free(&b);
        return sw__seterr(SW_ERR_IO, "%s: cannot write: %s", tmp, strerror(errno));
    }
    int bad = fwrite(b.s, 1, b.n, f) != b.n;
    bad |= ferror(f);
    int e = errno;
    bad |= fclose(f) != 0;
    rb_free(&b);
    if (bad || rename(tmp, path) != 0) {
        if (!bad) e = errno;
        remove(tmp);
        return sw__seterr(SW_ERR_IO, "%s: cannot write: %s", path, strerror(e));
    }
    return SW_OK;
}
