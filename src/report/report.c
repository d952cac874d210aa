/* The HTML report (issue 5): candidates, their steady states on every
 * terrain, the sweeps of the paper's figures, optimization studies and
 * printable parts, in one self-contained page.  docs/report.md describes
 * it.  This file holds the report object (options, inputs: designs,
 * terrains, studies, parts manifests found or named) and writing the page
 * to a file; compute.c runs the steady states, figures.c makes the plots'
 * data (plot.c draws them), render.c the parts, page.c and sections.c
 * write the page with html.c's helpers, files.c reads a study. */
#define _XOPEN_SOURCE 700 /* realpath */

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "report/internal.h"
#include "sidewind/report.h"

int sw_report_create(sw_report **out)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_report_create: out is NULL");
    *out = sw__calloc(1, sizeof **out);
    if (!*out) return sw__seterr(SW_ERR_NOMEM, "out of memory for a report");
    return SW_OK;
}

void sw_report_free(sw_report *r)
{
    if (!r) return;
    rep_free_computed(r);
    for (int i = 0; i < r->nd; i++) free(r->c[i].parts);
    for (int s = 0; s < r->ns; s++) sw_opt_output_free(&r->s[s]);
    if (r->exp) sw_experiments_free(r->exp);
    free(r->exp);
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
    sw_parts_manifest *p = sw__malloc(sizeof *p);
    if (!p) return 0;
    int st = sw_parts_manifest_load(p, path);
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
    if (r->computed) rep_free_computed(r);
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
    if (r->computed) rep_free_computed(r);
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
    if (r->computed) rep_free_computed(r);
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
    sw_opt_output *o = sw__malloc(sizeof *o);
    if (!o) return;
    int named = sw_opt_output_load(o, dir) == SW_OK && o->best_design[0] && !strcmp(o->best_design, base);
    sw_opt_output_free(o);
    free(o);
    if (!named) {
        sw_errclear();
        return;
    }
    sw_report_add_study(r, dir); /* a folder that does not read is left out: the design is still a candidate */
    sw_errclear();
}

int sw_report_add_parts(sw_report *r, const char *dir)
{
    if (!r || !dir || !*dir) return sw__seterr(SW_ERR_INVALID, "sw_report_add_parts: no folder");
    char path[1200];
    snprintf(path, sizeof path, "%s/parts.json", dir);
    sw_parts_manifest *p = sw__malloc(sizeof *p);
    if (!p) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    int st = sw_parts_manifest_load(p, path);
    if (st) {
        free(p);
        return st;
    }
    if (r->computed) rep_free_computed(r);
    int used = 0;
    for (int i = 0; i < r->nd; i++) {
        if (p->design[0] && strcmp(p->design, r->c[i].d.name)) continue;
        if (!p->design[0] && r->nd > 1) continue;
        sw_parts_manifest *q = sw__malloc(sizeof *q);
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

size_t sw_report_design_count(const sw_report *r) { return r ? (size_t)r->nd : 0; }
size_t sw_report_terrain_count(const sw_report *r) { return r ? (size_t)r->nt : 0; }

int sw_report_result(const sw_report *r, size_t i, size_t k, sw_steady_result *out, int *status)
{
    if (!r || !out || !r->computed || i >= (size_t)r->nd || k >= (size_t)r->nt)
        return sw__seterr(SW_ERR_INVALID, "sw_report_result: no such result (computed: %d)", r ? r->computed : 0);
    const tres *q = rep_res(r, (int)i, (int)k);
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

int sw_report_write_html(const sw_report *r, FILE *f)
{
    if (!f) return sw__seterr(SW_ERR_INVALID, "sw_report_write_html: no stream");
    rb_buf b = {0};
    int st = rw_page(&b, r);
    if (!st && fwrite(b.s, 1, b.n, f) != b.n) st = sw__seterr(SW_ERR_WRITE, "cannot write the page: %s", strerror(errno));
    rb_free(&b);
    return st;
}

/* The page's file can be written (sw_atomic_check: nothing is touched). */
int sw_report_check_output(const char *path)
{
    if (!path || !*path) return sw__seterr(SW_ERR_WRITE, "report: no output file name");
    size_t n = strlen(path);
    if (path[n - 1] == '/') return sw__seterr(SW_ERR_WRITE, "%s: is a folder name, not a file", path);
    return sw_atomic_check(path);
}

int sw_report_save(const sw_report *r, const char *path)
{
    int st = sw_report_check_output(path);
    if (st) return st;
    rb_buf b = {0};
    st = rw_page(&b, r);
    sw_atomic_file a;
    if (!st) st = sw_atomic_open(&a, path, "w");
    if (!st) {
        fwrite(b.s, 1, b.n, a.f); /* a short write: the commit reports it */
        st = sw_atomic_commit(&a, 1);
    }
    rb_free(&b);
    return st;
}
