/* The slicer settings of an exported part (src/parts/slicer.h): the first
 * layer's outline (its outer loops, chained from the section's segments),
 * the brim rule that brings a small first layer to SLICER_FIRST_LAYER_MM2,
 * and a PrusaSlicer config file per part written beside it, from the
 * design's printer and the part's print stats (orient.c).  A file of its
 * own: it is the one place that knows a slicer's key names; the parts and
 * their poses do not.  One self-contained file per part (shell.ini,
 * rod_1.ini, ...) rather than a print.ini with per-part overrides: the few
 * keys that differ (brim, supports) are most of the file, PrusaSlicer's GUI
 * imports one config at a time, and `prusa-slicer --load PART.ini` alone
 * slices the part as intended. */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parts/slicer.h"
#include "sidewind/file.h"

/* ------------------------------------------------------------------ */
/* the first layer's outline                                           */

typedef struct {
    uint64_t from, to; /* the crossed edges (vertex index pair) it starts and ends on */
    double a[2], b[2]; /* its start (the down crossing) and end (the up crossing) */
} seg;

typedef struct {
    uint64_t key;
    size_t i;
} start_key;

static int key_cmp(const void *x, const void *y)
{
    uint64_t a = ((const start_key *)x)->key, b = ((const start_key *)y)->key;
    return a < b ? -1 : a > b;
}

static uint64_t edge_key(uint32_t a, uint32_t b) { return a < b ? (uint64_t)a << 32 | b : (uint64_t)b << 32 | a; }

/* The segments the triangles of m cut at height h, as orient_section_mm2
 * walks them (z >= h above; down crossing to up crossing runs
 * counter-clockwise around the material seen from +z), about (cx, cy). */
static seg *section_segments(const sw_part_mesh *m, double h, double cx, double cy, size_t *n)
{
    size_t cap = 64, k = 0;
    seg *s = sw__malloc(cap * sizeof *s);
    if (!s) return NULL;
    for (size_t t = 0; t < m->n_tri; t++) {
        const uint32_t *ix = m->tri + 3 * t;
        const double *p[3] = {m->xyz_mm + 3 * (size_t)ix[0], m->xyz_mm + 3 * (size_t)ix[1],
                              m->xyz_mm + 3 * (size_t)ix[2]};
        int up[3] = {p[0][2] >= h, p[1][2] >= h, p[2][2] >= h};
        if (up[0] == up[1] && up[1] == up[2]) continue;
        if (k == cap) {
            seg *g = sw__realloc(s, 2 * cap * sizeof *s);
            if (!g) {
                free(s);
                return NULL;
            }
            s = g, cap *= 2;
        }
        seg *q = &s[k++];
        for (int e = 0; e < 3; e++) {
            int f = (e + 1) % 3;
            if (up[e] == up[f]) continue;
            const double *u = p[e], *v = p[f];
            double r = (h - u[2]) / (v[2] - u[2]);
            double *xy = up[e] ? q->a : q->b;
            xy[0] = u[0] + r * (v[0] - u[0]) - cx;
            xy[1] = u[1] + r * (v[1] - u[1]) - cy;
            *(up[e] ? &q->from : &q->to) = edge_key(ix[e], ix[f]);
        }
    }
    *n = k;
    return s;
}

int slicer_outline_at(slicer_outline *out, const sw_part_mesh *m, double h)
{
    memset(out, 0, sizeof *out);
    if (!m || !m->n_tri) return SW_OK;
    double lo[3], hi[3];
    sw_part_mesh_bbox(m, lo, hi);
    double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
    size_t n = 0;
    seg *s = section_segments(m, h, cx, cy, &n);
    start_key *ks = s ? sw__malloc((n ? n : 1) * sizeof *ks) : NULL;
    unsigned char *seen = ks ? sw__calloc(n ? n : 1, 1) : NULL;
    if (!seen) {
        free(s), free(ks);
        return sw__seterr(SW_ERR_NOMEM, "out of memory for the first layer's outline");
    }
    for (size_t i = 0; i < n; i++) ks[i] = (start_key){s[i].from, i};
    qsort(ks, n, sizeof *ks, key_cmp);
    /* each loop: follow a segment's end edge to the segment starting on it (the
     * neighbouring triangle's), summing the shoelace terms and the lengths */
    for (size_t i0 = 0; i0 < n; i0++) {
        if (seen[i0]) continue;
        double area2 = 0, len = 0;
        size_t i = i0;
        int closed = 0;
        for (;;) {
            seen[i] = 1;
            area2 += s[i].a[0] * s[i].b[1] - s[i].b[0] * s[i].a[1];
            len += hypot(s[i].b[0] - s[i].a[0], s[i].b[1] - s[i].a[1]);
            start_key want = {s[i].to, 0};
            const start_key *nx = bsearch(&want, ks, n, sizeof *ks, key_cmp);
            if (!nx) break;
            if (nx->i == i0) {
                closed = 1;
                break;
            }
            if (seen[nx->i]) break;
            i = nx->i;
        }
        out->area_mm2 += 0.5 * area2;
        if (!closed) out->open_chains++;
        if (area2 > 0 || !closed) { /* an open chain counts as outer: the estimate stays on the safe side */
            out->outer_perimeter_mm += len;
            out->outer_loops++;
        }
    }
    free(s), free(ks), free(seen);
    return SW_OK;
}

double slicer_brim_area_mm2(const slicer_outline *o, double w_mm)
{
    return o->outer_perimeter_mm * w_mm + SW_PI * w_mm * w_mm * o->outer_loops;
}

double slicer_brim_mm(const slicer_outline *o)
{
    if (o->area_mm2 >= SLICER_FIRST_LAYER_MM2) return 0;
    double w = SLICER_BRIM_MIN_MM;
    while (w < SLICER_BRIM_MAX_MM &&
           o->area_mm2 + SLICER_BRIM_CREDIT * slicer_brim_area_mm2(o, w) < SLICER_FIRST_LAYER_MM2)
        w += 1;
    return w;
}

/* ------------------------------------------------------------------ */
/* the settings file                                                   */

int slicer_settings_for(slicer_settings *out, const sw_part_mesh *m, const print_stats *s, const pgeo *p,
                        double layer_mm)
{
    memset(out, 0, sizeof *out);
    out->layer_mm = layer_mm;
    out->nozzle_mm = p->nozzle;
    for (int k = 0; k < 3; k++) out->bed_mm[k] = p->bed[k];
    out->supports = s->supports_needed;
    double lo[3], hi[3];
    sw_part_mesh_bbox(m, lo, hi);
    slicer_outline o;
    int st = slicer_outline_at(&o, m, lo[2] + 0.5 * layer_mm); /* where orient.c and PrusaSlicer slice layer 1 */
    if (st) return st;
    out->first_layer_mm2 = s->first_layer_mm2;
    out->brim_mm = slicer_brim_mm(&o);
    out->brim_estimate_mm2 = out->brim_mm > 0 ? slicer_brim_area_mm2(&o, out->brim_mm) : 0;
    return SW_OK;
}

int slicer_write_ini(const slicer_settings *st, const char *dir, const char *name, const char *file, const char *label,
                     sw__out_set *set)
{
    char path[4200];
    if (snprintf(path, sizeof path, "%s/%s.ini", dir, name) >= (int)sizeof path)
        return sw__seterr(SW_ERR_IO, "%s/%s.ini: name too long", dir, name);
    sw_atomic_file a;
    int rc = sw_atomic_open(&a, path, "w");
    if (rc) return rc;
    FILE *f = a.f;
    fprintf(f, "# %s\n# PrusaSlicer settings for %s: prusa-slicer --load %s.ini --export-gcode %s\n", label, name,
            name, file);
    fprintf(f, "# first layer %.1f mm^2 in its print pose", st->first_layer_mm2);
    if (st->brim_mm > 0)
        fprintf(f, ", under %g mm^2: a %g mm brim adds about %.0f mm^2", SLICER_FIRST_LAYER_MM2, st->brim_mm,
                st->brim_estimate_mm2);
    fprintf(f, "\n# the printer: the design's printer section (or export's bed)\n");
    fprintf(f, "layer_height = %g\nfirst_layer_height = %g\nnozzle_diameter = %g\n", st->layer_mm, st->layer_mm,
            st->nozzle_mm);
    fprintf(f, "bed_shape = 0x0,%gx0,%gx%g,0x%g\nmax_print_height = %g\n", st->bed_mm[0], st->bed_mm[0],
            st->bed_mm[1], st->bed_mm[1], st->bed_mm[2]);
    if (st->supports)
        fprintf(f, "# overhang steeper than %g deg from vertical: supports from the bed and on the part\n"
                   "support_material = 1\nsupport_material_auto = 1\nsupport_material_threshold = %g\n",
                SLICER_SUPPORT_DEG, SLICER_SUPPORT_DEG);
    else
        fprintf(f, "support_material = 0\n");
    if (st->brim_mm > 0) fprintf(f, "brim_type = outer_only\nbrim_width = %g\n", st->brim_mm);
    else fprintf(f, "brim_width = 0\n");
    return sw__out_set_finish(set, &a, 1); /* a write that failed: removed, with the reason */
}

int slicer_3mf_metadata(const slicer_settings *st, char *buf, size_t cap)
{
#define META "<metadata type=\"object\" key=\"%s\" value=\"%g\"/>\n"
    int n = snprintf(buf, cap, META META, "layer_height", st->layer_mm, "brim_width", st->brim_mm);
    if (n >= 0 && (size_t)n < cap && st->brim_mm > 0)
        n += snprintf(buf + n, cap - (size_t)n, "<metadata type=\"object\" key=\"brim_type\" value=\"outer_only\"/>\n");
    if (n >= 0 && (size_t)n < cap)
        n += st->supports ? snprintf(buf + n, cap - (size_t)n, META META META, "support_material", 1.0,
                                     "support_material_auto", 1.0, "support_material_threshold", SLICER_SUPPORT_DEG)
                          : snprintf(buf + n, cap - (size_t)n, META, "support_material", 0.0);
#undef META
    return n >= 0 && (size_t)n < cap ? n : -1;
}
