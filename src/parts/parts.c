/* Printable parts (issue 3): the helix rod, the body shell, the head and the
 * tail anchor, meshed from a design, combined with CGAL Booleans
 * (src/cgal/parts_cgal.cpp), checked, and written (assimp's C API, 3MF here).
 * docs/parts.md explains every part; the short version:
 *
 * Frames (mm).  Shell: axis z, pins on +-y (the wave-plane normal w, the
 * hinge axis), x the lateral direction in the wave plane; the rear pins at
 * z = r_l, the front pins at z = r_l + pitch, so the file spans z in
 * [0, pitch + 2 r_l].  Anchors: axis z towards the shells, y up, the rear
 * plate (the foot) on z = 0.  Rod: helix axis x, the hub's end at x = 0,
 * lying on z = 0.
 *
 * Tessellation.  A circle of radius r gets n segments with sagitta
 * r (1 - cos(pi/n)) <= tolerance and 2 pi / n <= the angular limit; straight
 * directions are never subdivided.  The helix tube is curved both ways: 60 %
 * of the tolerance goes to its circumference, 40 % to its length.  All
 * polygons are inscribed: a part is smaller than nominal by at most the
 * tolerance, never larger (the bounding box of a full circle is exact: its
 * nodes include 0, 90, 180 and 270 degrees).
 *
 * Booleans.  The operands are built in general position: no two operands
 * share a surface (where a part would have coincident faces, one operand
 * stands back by 0.05 mm), the tessellation nodes of different circles are
 * offset.  Every finished part is rounded to float (what the files hold)
 * and checked with CGAL; if the check fails the part is rebuilt with other
 * node offsets (3 tries), then it is an error.
 *
 * Files.  STL, OBJ and PLY through assimp's C API; 3MF by the writer below
 * (assimp 5.2's prints 6 significant digits, which breaks meshes).  Written
 * to a hidden temporary name in the same folder, read back (assimp; STL
 * through sw_mesh_load_stl), compared (triangles, volume, closedness), then
 * renamed: an interrupted export never leaves a partial file under a final
 * name; the manifest parts.json is written last. */
#define _POSIX_C_SOURCE 200809L

#include <assimp/cexport.h>
#include <assimp/cimport.h>
#include <assimp/scene.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#include "parts/cgal/parts_cgal.h"
#include "base/internal.h"
#include "sidewind/mesh.h"
#include "sidewind/parts.h"
#include "sidewind/sidewind.h"

#define MMPM 1e3 /* mm per m */
#define RAD2DEG (180.0 / SW_PI)
#define EPS_STEP 0.05   /* mm: how far an operand stands back from a surface it must not share */
#define MAX_TRIANGLES ((size_t)20000000)

/* ------------------------------------------------------------------ */
/* names                                                               */

static const char *const kind_names[SW_PART_KINDS] = {"rod", "shell", "head_anchor", "tail_anchor"};
static const char *const format_names[SW_FORMATS] = {"stlb", "stl", "3mf", "obj", "ply"};
static const char *const format_ids[SW_FORMATS] = {"stlb", "stl", "3mf", "objnomtl", "plyb"};
static const char *const format_exts[SW_FORMATS] = {".stl", ".stl", ".3mf", ".obj", ".ply"};

const char *sw_part_kind_str(sw_part_kind k) { return (unsigned)k < SW_PART_KINDS ? kind_names[k] : NULL; }
const char *sw_part_format_str(sw_part_format f) { return (unsigned)f < SW_FORMATS ? format_names[f] : NULL; }
const char *sw_part_format_ext(sw_part_format f) { return (unsigned)f < SW_FORMATS ? format_exts[f] : NULL; }

int sw_part_format_from_str(const char *s, sw_part_format *out)
{
    for (int i = 0; s && i < SW_FORMATS; i++)
        if (!strcmp(s, format_names[i])) {
            *out = (sw_part_format)i;
            return SW_OK;
        }
    return sw__seterr(SW_ERR_INVALID, "unknown part format '%s' (stlb, stl, 3mf, obj or ply)", s ? s : "(null)");
}

int sw_parts_options_validate(const sw_parts_options *o)
{
    if (!o) return sw__seterr(SW_ERR_INVALID, "parts options are NULL");
    if (!(o->tolerance_mm >= SW_PARTS_TOLERANCE_MIN_MM && o->tolerance_mm <= SW_PARTS_TOLERANCE_MAX_MM))
        return sw__seterr(SW_ERR_RANGE, "chord tolerance %g mm is out of range [%g, %g] mm", o->tolerance_mm,
                          SW_PARTS_TOLERANCE_MIN_MM, SW_PARTS_TOLERANCE_MAX_MM);
    if (!(o->angle_deg >= SW_PARTS_ANGLE_MIN_DEG && o->angle_deg <= SW_PARTS_ANGLE_MAX_DEG))
        return sw__seterr(SW_ERR_RANGE, "angular limit %g deg is out of range [%g, %g] deg", o->angle_deg,
                          SW_PARTS_ANGLE_MIN_DEG, SW_PARTS_ANGLE_MAX_DEG);
    if ((unsigned)o->format >= SW_FORMATS) return sw__seterr(SW_ERR_INVALID, "unknown part format %d", (int)o->format);
    for (int i = 0; i < 2; i++)
        if (!isfinite(o->bed_mm[i]) || o->bed_mm[i] < 0 || o->bed_mm[i] > 1e4)
            return sw__seterr(SW_ERR_RANGE, "bed size %g mm is out of range [0, 10000] mm", o->bed_mm[i]);
    if ((o->bed_mm[0] > 0) != (o->bed_mm[1] > 0))
        return sw__seterr(SW_ERR_RANGE, "give the bed's two sizes (x and y), or neither");
    return SW_OK;
}

static int cancelled(const sw_parts_options *o) { return o && o->cancel && *o->cancel; }

/* ------------------------------------------------------------------ */
/* small vector helpers                                                */

static void cross3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

/* A right-handed placement: p = o + u ex + v ey + w ez, ez = ex x ey. */
typedef struct {
    double o[3], ex[3], ey[3], ez[3];
} frame;

static frame fr(double ox, double oy, double oz, const double ex[3], const double ey[3])
{
    frame f = {{ox, oy, oz}, {ex[0], ex[1], ex[2]}, {ey[0], ey[1], ey[2]}, {0, 0, 0}};
    cross3(f.ex, f.ey, f.ez);
    return f;
}

static const double X_[3] = {1, 0, 0}, Y_[3] = {0, 1, 0}, Z_[3] = {0, 0, 1};
static const double MX_[3] = {-1, 0, 0}, MY_[3] = {0, -1, 0};

/* ------------------------------------------------------------------ */
/* mesh builder                                                        */

typedef struct {
    double *v;
    uint32_t *t;
    size_t nv, nt, cv, ct;
    int oom;
} mb;

static void mb_free(mb *m)
{
    free(m->v);
    free(m->t);
    memset(m, 0, sizeof *m);
}

static uint32_t mb_v(mb *m, const frame *f, double u, double v, double w)
{
    if (m->nv == m->cv) {
        size_t c = m->cv ? 2 * m->cv : 256;
        double *p = realloc(m->v, 3 * c * sizeof *p);
        if (!p || c > UINT32_MAX) {
            m->oom = 1;
            return 0;
        }
        m->v = p;
        m->cv = c;
    }
    double *x = m->v + 3 * m->nv;
    for (int k = 0; k < 3; k++) x[k] = f->o[k] + u * f->ex[k] + v * f->ey[k] + w * f->ez[k];
    return (uint32_t)m->nv++;
}

static void mb_t(mb *m, uint32_t a, uint32_t b, uint32_t c)
{
    if (m->oom) return;
    if (m->nt == m->ct) {
        size_t n = m->ct ? 2 * m->ct : 256;
        uint32_t *p = realloc(m->t, 3 * n * sizeof *p);
        if (!p) {
            m->oom = 1;
            return;
        }
        m->t = p;
        m->ct = n;
    }
    uint32_t *t = m->t + 3 * m->nt++;
    t[0] = a;
    t[1] = b;
    t[2] = c;
}

/* Append src to dst as further (disjoint) components. */
static void mb_append(mb *dst, const mb *src)
{
    static const frame id = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    uint32_t base = (uint32_t)dst->nv;
    for (size_t i = 0; i < src->nv; i++) mb_v(dst, &id, src->v[3 * i], src->v[3 * i + 1], src->v[3 * i + 2]);
    for (size_t i = 0; i < src->nt; i++)
        mb_t(dst, base + src->t[3 * i], base + src->t[3 * i + 1], base + src->t[3 * i + 2]);
    dst->oom |= src->oom;
}

/* ------------------------------------------------------------------ */
/* tessellation                                                        */

typedef struct {
    double tol;   /* mm */
    double amax;  /* rad */
    double phase; /* extra node offset (fraction of a segment) for retries */
} tess;

/* Segments for an arc of angle `arc` on radius r with `frac` of the tolerance. */
static int seg_count(const tess *ts, double r, double arc, double frac)
{
    double tol = ts->tol * frac, h;
    if (!(r > 0)) return 1;
    h = tol >= r ? SW_PI : 2.0 * acos(1.0 - tol / r);
    if (h > ts->amax) h = ts->amax;
    int n = (int)ceil(arc / h - 1e-9);
    return n < 1 ? 1 : n;
}

static int circle_segs(const tess *ts, double r)
{
    int n = seg_count(ts, r, 2.0 * SW_PI, 1.0);
    if (n < 8) n = 8;
    return (n + 3) / 4 * 4;
}

/* ---- 2D polygons ---- */

typedef struct {
    double *p; /* x, y pairs */
    int n, cap;
    int oom;
} poly;

static void pl_add(poly *q, double x, double y)
{
    if (q->n == q->cap) {
        int c = q->cap ? 2 * q->cap : 64;
        double *p = realloc(q->p, 2 * (size_t)c * sizeof *p);
        if (!p) {
            q->oom = 1;
            return;
        }
        q->p = p;
        q->cap = c;
    }
    q->p[2 * q->n] = x;
    q->p[2 * q->n + 1] = y;
    q->n++;
}

static void pl_free(poly *q)
{
    free(q->p);
    memset(q, 0, sizeof *q);
}

/* Arc of centre (cx, cy), radius r from angle a0 to a1 (either direction),
 * both ends included unless skip_first / skip_last. */
static void pl_arc(poly *q, const tess *ts, double cx, double cy, double r, double a0, double a1, int skip_first,
                   int skip_last)
{
    /* odd: no node on the arc's axis of symmetry, where the full circles
     * of other operands have theirs (general position) */
    int n = seg_count(ts, r, fabs(a1 - a0), 1.0) | 1;
    for (int i = skip_first ? 1 : 0; i <= (skip_last ? n - 1 : n); i++) {
        double a = a0 + (a1 - a0) * i / n;
        pl_add(q, cx + r * cos(a), cy + r * sin(a));
    }
}

static double pl_area(const poly *q)
{
    double a = 0;
    for (int i = 0; i < q->n; i++) {
        int j = (i + 1) % q->n;
        a += q->p[2 * i] * q->p[2 * j + 1] - q->p[2 * j] * q->p[2 * i + 1];
    }
    return 0.5 * a;
}

/* Drop repeated and collinear vertices (they would give zero-area ears). */
static void pl_clean(poly *q)
{
    int changed = 1;
    while (changed && q->n > 3) {
        changed = 0;
        for (int i = 0; i < q->n && q->n > 3; i++) {
            int a = (i + q->n - 1) % q->n, b = (i + 1) % q->n;
            double ax = q->p[2 * i] - q->p[2 * a], ay = q->p[2 * i + 1] - q->p[2 * a + 1];
            double bx = q->p[2 * b] - q->p[2 * i], by = q->p[2 * b + 1] - q->p[2 * i + 1];
            double cr = ax * by - ay * bx, sc = (fabs(ax) + fabs(ay)) * (fabs(bx) + fabs(by));
            if (fabs(cr) <= 1e-13 * sc || sc == 0) {
                memmove(q->p + 2 * i, q->p + 2 * i + 2, 2 * (size_t)(q->n - i - 1) * sizeof *q->p);
                q->n--;
                changed = 1;
                i--;
            }
        }
    }
}

static double orient2(const double *a, const double *b, const double *c)
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/* Ear clipping of a simple counter-clockwise polygon into n - 2 triangles
 * (indices into the polygon).  -1 if no ear is found (not simple). */
static int earclip(const poly *q, int *tri)
{
    int n = q->n, m = n, k = 0;
    int *idx = malloc((size_t)n * sizeof *idx);
    if (!idx) return -1;
    for (int i = 0; i < n; i++) idx[i] = i;
    int i = 0, miss = 0;
    while (m > 3) {
        int ia = (i + m - 1) % m, ib = i % m, ic = (i + 1) % m;
        const double *a = q->p + 2 * idx[ia], *b = q->p + 2 * idx[ib], *c = q->p + 2 * idx[ic];
        double o = orient2(a, b, c);
        int ear = o > 1e-14 * (fabs(b[0] - a[0]) + fabs(b[1] - a[1])) * (fabs(c[0] - b[0]) + fabs(c[1] - b[1]));
        for (int j = 0; ear && j < m; j++) {
            if (j == ia || j == ib || j == ic) continue;
            const double *p = q->p + 2 * idx[j];
            if ((p[0] == a[0] && p[1] == a[1]) || (p[0] == b[0] && p[1] == b[1]) || (p[0] == c[0] && p[1] == c[1]))
                continue;
            if (orient2(a, b, p) >= 0 && orient2(b, c, p) >= 0 && orient2(c, a, p) >= 0) ear = 0;
        }
        if (ear) {
            tri[3 * k] = idx[ia];
            tri[3 * k + 1] = idx[ib];
            tri[3 * k + 2] = idx[ic];
            k++;
            memmove(idx + ib, idx + ib + 1, (size_t)(m - ib - 1) * sizeof *idx);
            m--;
            if (i >= m) i = 0;
            miss = 0;
        } else {
            i = (i + 1) % m;
            if (++miss > m) {
                free(idx);
                return -1;
            }
        }
    }
    tri[3 * k] = idx[0];
    tri[3 * k + 1] = idx[1];
    tri[3 * k + 2] = idx[2];
    free(idx);
    return 0;
}

/* ---- primitives (closed, outward) ---- */

/* Prism of a simple polygon (in u, v) from w0 to w1. */
static int prim_prism(mb *m, poly *q, double w0, double w1, const frame *f, const char *what)
{
    if (q->oom) return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", what);
    pl_clean(q);
    if (q->n < 3) return sw__seterr(SW_ERR_INTERNAL, "%s: degenerate outline", what);
    if (pl_area(q) < 0) { /* make it counter-clockwise */
        for (int i = 0; i < q->n / 2; i++)
            for (int k = 0; k < 2; k++) {
                double t = q->p[2 * i + k];
                q->p[2 * i + k] = q->p[2 * (q->n - 1 - i) + k];
                q->p[2 * (q->n - 1 - i) + k] = t;
            }
    }
    int n = q->n;
    int *tri = malloc(3 * (size_t)(n - 2) * sizeof *tri);
    if (!tri) return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", what);
    if (earclip(q, tri)) {
        free(tri);
        return sw__seterr(SW_ERR_INTERNAL, "%s: the outline is not a simple polygon", what);
    }
    uint32_t b0 = (uint32_t)m->nv;
    for (int i = 0; i < n; i++) mb_v(m, f, q->p[2 * i], q->p[2 * i + 1], w0);
    for (int i = 0; i < n; i++) mb_v(m, f, q->p[2 * i], q->p[2 * i + 1], w1);
    uint32_t t0 = b0 + (uint32_t)n;
    for (int k = 0; k < n - 2; k++) {
        mb_t(m, b0 + (uint32_t)tri[3 * k], b0 + (uint32_t)tri[3 * k + 2], b0 + (uint32_t)tri[3 * k + 1]);
        mb_t(m, t0 + (uint32_t)tri[3 * k], t0 + (uint32_t)tri[3 * k + 1], t0 + (uint32_t)tri[3 * k + 2]);
    }
    for (int i = 0; i < n; i++) {
        uint32_t j = (uint32_t)((i + 1) % n);
        mb_t(m, b0 + (uint32_t)i, b0 + j, t0 + j);
        mb_t(m, b0 + (uint32_t)i, t0 + j, t0 + (uint32_t)i);
    }
    free(tri);
    return m->oom ? sw__seterr(SW_ERR_NOMEM, "%s: out of memory", what) : SW_OK;
}

/* Tube (ri > 0) or solid cylinder (ri = 0) about the frame's w axis, n
 * nodes starting at angle 2 pi phase / n. */
static int prim_tube(mb *m, double ri, double ro, double w0, double w1, int n, double phase, const frame *f,
                     const char *what)
{
    uint32_t base = (uint32_t)m->nv;
    for (int j = 0; j < n; j++) {
        double a = 2.0 * SW_PI * (j + phase) / n, c = cos(a), s = sin(a);
        mb_v(m, f, ro * c, ro * s, w0);
        mb_v(m, f, ro * c, ro * s, w1);
        if (ri > 0) {
            mb_v(m, f, ri * c, ri * s, w0);
            mb_v(m, f, ri * c, ri * s, w1);
        }
    }
    uint32_t st = ri > 0 ? 4 : 2, c0 = 0, c1 = 0;
    if (ri <= 0) {
        c0 = mb_v(m, f, 0, 0, w0);
        c1 = mb_v(m, f, 0, 0, w1);
    }
    for (int j = 0; j < n; j++) {
        uint32_t a = base + st * (uint32_t)j, b = base + st * (uint32_t)((j + 1) % n);
        uint32_t O0 = a, O1 = a + 1, P0 = b, P1 = b + 1;
        mb_t(m, O0, P0, P1);
        mb_t(m, O0, P1, O1);
        if (ri > 0) {
            uint32_t I0 = a + 2, I1 = a + 3, J0 = b + 2, J1 = b + 3;
            mb_t(m, I0, I1, J1);
            mb_t(m, I0, J1, J0);
            mb_t(m, O1, P1, J1);
            mb_t(m, O1, J1, I1);
            mb_t(m, O0, I0, J0);
            mb_t(m, O0, J0, P0);
        } else {
            mb_t(m, c1, O1, P1);
            mb_t(m, c0, P0, O0);
        }
    }
    return m->oom ? sw__seterr(SW_ERR_NOMEM, "%s: out of memory", what) : SW_OK;
}

/* ------------------------------------------------------------------ */
/* part geometry                                                       */

typedef struct {
    sw_part_geometry g;
    /* everything in mm and rad */
    double R, Ri, c, r_split, hole_r, r_l, lug_wall, pitch;
    double q_h, s;        /* a ring face stands q(X) = q_h + s |X| from its pin axis */
    double t_w, r_web, slot_long, slot_narrow;
    double A, r, alpha, k, L, X, coils, r_sp, hub_r, hub_len, sock_r, sock_flat, sock_depth, journal_len;
    int hex;
    double R_a, R_hin, Ri_a, q_a, La, t_p, z_pl0, row_step, hood_end, hood_margin; /* hood_end: rel. to row 0 */
    int nholes, rows, row[SW_MAX_SLOPE_HOLES];
    double holes[SW_MAX_SLOPE_HOLES];
    double foot_w, foot_b, has_foot;
    double motor_r, recess, shaft_hole_r, screw_r, screw_circle_r;
    int screws;
    double bore_r, sleeve_r, sleeve_top;
    double density_g_mm3, motor_mass_g;
    double tilt; /* end tilt, rad */
    int keep_going, first_err; /* GEO_FAIL */
} pgeo;

/* A convex polygon in the joint plane (x, z relative to the pin axis). */
typedef struct {
    double x[8], z[8];
    int n;
} cpoly;

static void cp_rot(const cpoly *a, double b, cpoly *out)
{
    double c = cos(b), s = sin(b);
    out->n = a->n;
    for (int i = 0; i < a->n; i++) {
        out->x[i] = a->x[i] * c + a->z[i] * s;
        out->z[i] = -a->x[i] * s + a->z[i] * c;
    }
}

/* Separating axis test of two convex polygons: 1 if their interiors overlap. */
static int cp_overlap(const cpoly *a, const cpoly *b)
{
    const cpoly *P[2] = {a, b};
    for (int w = 0; w < 2; w++)
        for (int i = 0; i < P[w]->n; i++) {
            int j = (i + 1) % P[w]->n;
            double nx = P[w]->z[j] - P[w]->z[i], nz = -(P[w]->x[j] - P[w]->x[i]);
            double lo[2] = {DBL_MAX, DBL_MAX}, hi[2] = {-DBL_MAX, -DBL_MAX};
            for (int q = 0; q < 2; q++)
                for (int k = 0; k < P[q]->n; k++) {
                    double d = P[q]->x[k] * nx + P[q]->z[k] * nz;
                    if (d < lo[q]) lo[q] = d;
                    if (d > hi[q]) hi[q] = d;
                }
            double len = hypot(nx, nz);
            if (hi[0] <= lo[1] + 1e-9 * len || hi[1] <= lo[0] + 1e-9 * len) return 0;
        }
    return 1;
}

/* Largest bend (rad, both ways) before `moving` rotated about the pin axis
 * overlaps `fixed`. */
static double bend_limit(const cpoly *fixed, const cpoly *moving)
{
    double best = SW_PI / 2;
    for (int sg = -1; sg <= 1; sg += 2) {
        double lo = 0, hi = -1, step = 0.25 * SW_DEG;
        cpoly r;
        for (double b = step; b < SW_PI / 2; b += step) {
            cp_rot(moving, sg * b, &r);
            if (cp_overlap(fixed, &r)) {
                hi = b;
                break;
            }
            lo = b;
        }
        if (hi < 0) continue;
        for (int it = 0; it < 40; it++) {
            double mid = 0.5 * (lo + hi);
            cp_rot(moving, sg * mid, &r);
            if (cp_overlap(fixed, &r)) hi = mid;
            else lo = mid;
        }
        if (lo < best) best = lo;
    }
    return best;
}

static double qf(const pgeo *p, double x) { return p->q_h + p->s * fabs(x); }

/* The ring of a shell in the joint plane y = 0, relative to its rear pin
 * (rear = 1) or its front pin (rear = 0). */
static void ring_section(const pgeo *p, int rear, cpoly *o)
{
    double R = p->R, P = p->pitch;
    double xs[6] = {-R, 0, R, R, 0, -R};
    double zs[6] = {qf(p, R), p->q_h, qf(p, R), P - qf(p, R), P - p->q_h, P - qf(p, R)};
    o->n = 6;
    for (int i = 0; i < 6; i++) {
        o->x[i] = xs[i];
        o->z[i] = rear ? zs[i] : zs[i] - P;
    }
}

static double end_bend(const pgeo *p, double q_a)
{
    cpoly anchor = {{-p->R_a, p->R_a, p->R_a, -p->R_a}, {-q_a - p->La, -q_a - p->La, -q_a, -q_a}, 4}, shell;
    ring_section(p, 1, &shell);
    return bend_limit(&anchor, &shell);
}

/* Largest radius the end shell's outer surface reaches under the hood of an
 * anchor while it tilts up to p->tilt either way (the hood spans the slope
 * holes' angles +- the margin about the pin axis, from the anchor's face to
 * hood_end beyond the first row of pins). */
static double hood_clearance_radius(const pgeo *p, double span)
{
    double R = p->R, best = R;
    double lim = span + p->hood_margin;
    for (double b = -p->tilt; b <= p->tilt + 1e-12; b += 0.5 * SW_DEG) {
        double cb = cos(b), sb = sin(b);
        for (double x = -R; x <= R + 1e-12; x += 0.25) {
            double y = sqrt(fmax(0.0, R * R - x * x));
            for (double z = qf(p, x); z <= p->pitch - qf(p, x) + 1e-12; z += 0.25) {
                double xr = x * cb + z * sb, zr = -x * sb + z * cb;
                if (zr > p->hood_end || zr < -p->q_a) continue;
                if (fabs(atan2(xr, y)) > lim) continue;
                double rr = hypot(xr, y);
                if (rr > best) best = rr;
            }
        }
    }
    return best;
}

/* Rows of anchor pin holes: a hole goes into the first row where it keeps
 * a lug wall to every hole already there (at the hood's mid radius). */
static void hole_rows(pgeo *p)
{
    double rm = 0.5 * (p->R_hin + p->R_a), need = 2 * p->hole_r + p->lug_wall;
    p->rows = 0;
    for (int i = 0; i < p->nholes; i++) {
        int r = 0;
        for (;; r++) {
            int ok = 1;
            for (int j = 0; j < i && ok; j++)
                if (p->row[j] == r) {
                    double d = 2 * rm * sin(0.5 * fabs(p->holes[i] - p->holes[j]));
                    if (d < need) ok = 0;
                }
            if (ok) break;
        }
        p->row[i] = r;
        if (r + 1 > p->rows) p->rows = r + 1;
    }
}

static int geo_err(const char *fmt, ...) SW_PRINTF(1, 2);
static int geo_derive(pgeo *p, const sw_design *d);

/* A failed check: return its status, or with p->keep_going remember the
 * first and go on (sw__parts_anchor_radius: the anchor ring's radius of a
 * design the checks refuse, computed by the same formulas, so that the
 * force model's anchor does not jump at the edge of what can be built). */
#define GEO_FAIL(...)                                \
    do {                                             \
        int st_ = geo_err(__VA_ARGS__);              \
        if (!p->keep_going) return st_;              \
        if (!p->first_err) p->first_err = st_;       \
    } while (0)

static int geo_derive_mode(pgeo *p, const sw_design *d, int keep_going)
{
    memset(p, 0, sizeof *p);
    p->keep_going = keep_going;
    sw_part_geometry *g = &p->g;
    int st = sw_design_validate(d);
    if (st) return st;
    sw_derived dv;
    sw_design_derive(&dv, d);
    p->R = 0.5 * d->shell_diameter * MMPM;
    p->Ri = p->R - d->shell_wall * MMPM;
    p->c = d->clearance * MMPM;
    p->pitch = d->shell_length * MMPM;
    p->lug_wall = d->lug_wall * MMPM;
    p->hole_r = 0.5 * (d->pin_diameter * MMPM + p->c);
    p->r_l = p->hole_r + p->lug_wall;
    p->r_split = 0.5 * (p->R + p->Ri);
    p->q_h = p->r_l + p->c;
    double wall = p->R - p->Ri, layer = 0.5 * (wall - p->c);
    g->shell_count = dv.shell_count;
    g->pitch_mm = p->pitch;
    g->outer_radius_mm = p->R;
    g->inner_radius_mm = p->Ri;
    g->layer_split_mm = p->r_split;
    g->lug_layer_mm = layer;
    g->lug_radius_mm = p->r_l;
    g->pin_hole_mm = 2 * p->hole_r;
    g->shell_print_length_mm = p->pitch + 2 * p->r_l;
    if (!(p->c > 0))
        GEO_FAIL("shell.clearance_mm = 0: the pinned lugs of neighbouring shells need a clearance to turn");
    if (layer < 0.6)
        GEO_FAIL("the lug layers are %.2f mm thick ((shell.wall_mm %.2f - shell.clearance_mm %.2f) / 2); "
                       "they need 0.6 mm at least: thicken the wall",
                       layer, wall, p->c);
    double b_side = d->shell_side_length * MMPM;
    double q_s = 0.5 * (p->pitch - b_side);
    if (q_s < p->q_h)
        GEO_FAIL("shell.side_length_mm = %.2f leaves no room for the pin lugs: with the %.2f mm pitch the ring "
                       "may be at most %.2f mm long at its sides (lug radius %.2f mm + clearance %.2f mm each end)",
                       b_side, p->pitch, p->pitch - 2 * p->q_h, p->r_l, p->c);
    p->s = (q_s - p->q_h) / p->R;
    g->gap_hinge_mm = 2 * p->q_h;
    g->gap_side_mm = 2 * q_s;
    g->ring_hinge_mm = p->pitch - 2 * p->q_h;
    g->ring_side_mm = b_side;
    /* web: inside the ring band everywhere, with 0.1 mm to spare */
    p->t_w = d->web_thickness * MMPM;
    p->r_web = p->Ri + 0.25 * wall;
    g->web_mm = p->t_w;
    g->web_radius_mm = p->r_web;
    double band_at_web = p->pitch - 2 * qf(p, p->r_web);
    if (p->t_w + 0.1 > band_at_web)
        GEO_FAIL("shell.web_mm = %.2f does not fit the ring: the ring is %.2f mm long where the web meets it "
                       "(%.2f mm from the axis); lengthen shell.side_length_mm or thin the web",
                       p->t_w, band_at_web, p->r_web);
    /* rod and slot */
    p->A = dv.amplitude * MMPM;
    p->r = 0.5 * d->rod_diameter * MMPM;
    p->alpha = d->helix_angle;
    p->L = d->rod_length * MMPM;
    p->coils = d->coils;
    p->k = 2 * SW_PI * p->coils / p->L;
    p->X = p->L * sin(p->alpha);
    p->slot_long = 2 * p->A + 2 * p->r + p->c;
    p->slot_narrow = 2 * p->r + p->c;
    g->slot_long_mm = p->slot_long;
    g->slot_narrow_mm = p->slot_narrow;
    g->helix_radius_mm = p->A;
    g->rod_radius_mm = p->r;
    g->helix_axial_mm = p->X;
    g->rod_sweep_radius_mm = p->A + p->r;
    double web_edge = p->Ri - 0.5, corner = hypot(0.5 * p->slot_long, 0.5 * p->slot_narrow);
    if (corner > web_edge)
        GEO_FAIL("the rod (%.2f mm) is thicker than the web allows: the slot %.2f x %.2f mm (helix diameter "
                       "%.2f + rod + clearance by rod + clearance) reaches %.2f mm from the axis at its corners, the "
                       "web only %.2f mm (shell inner radius %.2f mm less a 0.5 mm rim)",
                       2 * p->r, p->slot_long, p->slot_narrow, 2 * p->A, corner, web_edge, p->Ri);
    /* the helix tube itself: no folding, turns apart */
    double kap = p->k * cos(p->alpha), turn = p->X / p->coils * cos(p->alpha);
    if (p->r * kap > 0.8)
        GEO_FAIL("the rod (%.2f mm) is too thick for its helix: the helix bends with a %.2f mm radius",
                       2 * p->r, 1 / kap);
    if (turn < 2 * p->r + p->c)
        GEO_FAIL("the helix's turns are %.2f mm apart across the rod, less than the rod (%.2f mm) + clearance",
                       turn, 2 * p->r);
    /* bending (SPEC §2): chords of the pitch along the backbone at its
     * largest curvature turn by 2 asin(pitch kappa / 2) */
    double kmax = dv.max_curvature / MMPM;
    g->max_curvature_per_mm = kmax;
    double need = 2 * asin(fmin(1.0, 0.5 * p->pitch * kmax));
    cpoly a, b;
    ring_section(p, 0, &a);
    ring_section(p, 1, &b);
    double faces = bend_limit(&a, &b);
    double rho2 = p->r_l * p->r_l + p->q_h * p->q_h;
    double layers = asin(fmin(1.0, 2 * p->r_split * p->c / rho2));
    double allowed = fmin(faces, layers);
    g->bend_needed_deg = need * RAD2DEG;
    g->bend_faces_deg = faces * RAD2DEG;
    g->bend_layers_deg = layers * RAD2DEG;
    g->bend_allowed_deg = allowed * RAD2DEG;
    if (allowed < need)
        GEO_FAIL("the shells cannot bend as far as the wave needs: %.2f deg between neighbours at the "
                       "backbone's tightest bend (radius %.1f mm over the %.1f mm pitch), the chain allows %.2f deg "
                       "(rings touch at %.2f deg, lug layers at %.2f deg); shorten shell.length_mm or "
                       "shell.side_length_mm, or raise shell.clearance_mm",
                       g->bend_needed_deg, 1 / kmax, p->pitch, g->bend_allowed_deg, g->bend_faces_deg,
                       g->bend_layers_deg);
    /* the inner lug layer turns inwards as the chain bends: keep it off the rod */
    double rin = sqrt(fmax(0.0, p->Ri * p->Ri - rho2 * sin(allowed)));
    if (rin < p->A + p->r + 0.5 * p->c)
        GEO_FAIL("the inner pin lugs swing to %.2f mm from the axis as the chain bends, into the spinning "
                       "helix (%.2f mm): thicken the shell wall or narrow the helix",
                       rin, p->A + p->r);
    /* rod ends */
    p->r_sp = 0.8 * p->r;
    g->spoke_diameter_mm = 2 * p->r_sp;
    p->hub_r = 0.5 * d->hub_diameter * MMPM;
    g->hub_diameter_mm = 2 * p->hub_r;
    p->hex = d->coupling == 2.0;
    if (d->coupling != 1.0 && d->coupling != 2.0)
        GEO_FAIL("motor.coupling = %g: give 1 (D-flat) or 2 (hex)", d->coupling);
    double shaft = d->shaft_diameter * MMPM;
    p->sock_r = 0.5 * (shaft + p->c);
    double sock_outer = p->sock_r;
    if (p->hex) {
        p->sock_flat = 0;
        sock_outer = p->sock_r / cos(SW_PI / 6);
    } else {
        double f = d->shaft_flat * MMPM;
        if (!(f < shaft) || f < 0.5 * shaft)
            GEO_FAIL("motor.shaft_flat_mm = %.2f: a D-flat shaft of %.2f mm measures between %.2f and %.2f "
                           "mm across its flat",
                           f, shaft, 0.5 * shaft, shaft);
        p->sock_flat = f - 0.5 * shaft + 0.5 * p->c;
    }
    g->socket_across_mm = 2 * p->sock_r;
    g->socket_flat_mm = p->sock_flat;
    if (p->hub_r < sock_outer + 1.0)
        GEO_FAIL("rod.hub_diameter_mm = %.2f leaves less than 1 mm around the %.2f mm shaft socket",
                       2 * p->hub_r, 2 * sock_outer);
    if (p->hub_r <= p->r_sp + 0.3)
        GEO_FAIL("rod.hub_diameter_mm = %.2f: the hub must be thicker than the rod's spoke (%.2f mm)",
                       2 * p->hub_r, 2 * p->r_sp);
    p->journal_len = d->journal_length * MMPM;
    g->journal_length_mm = p->journal_len;
    /* anchors */
    p->tilt = SW_PI / 2 - p->alpha;
    g->end_tilt_deg = p->tilt * RAD2DEG;
    p->La = d->anchor_length * MMPM;
    p->t_p = d->foot_thickness * MMPM;
    p->Ri_a = p->Ri; /* until the hood is sized, below */
    p->has_foot = d->foot_width > 0;
    p->foot_w = d->foot_width * MMPM;
    p->foot_b = d->foot_below_axis * MMPM;
    if (p->La < p->t_p + 1.0)
        GEO_FAIL("anchor.length_mm = %.2f: the anchor ring must be longer than its rear plate "
                       "(anchor.foot_thickness_mm %.2f) by 1 mm at least",
                       p->La, p->t_p);
    /* the anchor's face stands back from the first row of pins as far as the
     * end shells' tilt needs (SAT in the joint plane), 2 deg to spare */
    p->R_hin = p->R + p->c;
    p->R_a = p->R_hin + wall;
    double qa = p->q_h, eb = 0;
    for (; qa <= 3 * p->pitch + 1e-9; qa += 0.1) {
        eb = end_bend(p, qa);
        if (eb >= p->tilt + 2 * SW_DEG) break;
    }
    if (eb < p->tilt + 2 * SW_DEG)
        GEO_FAIL("the end shells tilt up to %.1f deg against the anchors (90 deg - rod.helix_angle_deg), more "
                       "than an anchor joint allows (%.1f deg): raise rod.helix_angle_deg",
                       p->tilt * RAD2DEG, eb * RAD2DEG);
    p->q_a = qa;
    p->z_pl0 = p->La + p->q_a;
    p->row_step = 2 * p->hole_r + p->lug_wall;
    p->nholes = d->n_slope_holes;
    for (int i = 0; i < p->nholes; i++) p->holes[i] = d->slope_holes[i];
    double span = p->holes[p->nholes - 1] - p->holes[0];
    p->hood_margin = (p->r_l + 0.5) / p->R; /* angular room for a hole's lug */
    if (span + 2 * p->hood_margin > SW_PI - 2 * p->hood_margin)
        GEO_FAIL("anchor.slope_holes_deg spans %.1f deg: the upper and lower pin holes' lugs would overlap "
                       "(at most %.1f deg)",
                       span * RAD2DEG, (SW_PI - 4 * p->hood_margin) * RAD2DEG);
    for (int it = 0; it < 3; it++) {
        hole_rows(p);
        p->hood_end = (p->rows - 1) * p->row_step + p->r_l;
        double rr = hood_clearance_radius(p, span);
        double rh = fmax(p->R + p->c, rr + p->c);
        if (rh <= p->R_hin + 1e-9 && it > 0) break;
        p->R_hin = fmax(p->R_hin, rh);
        p->R_a = p->R_hin + wall;
    }
    /* the anchor ring carries the hood: its wall is the hood's and 1 mm more
     * inwards (no shared surface); the hub turns inside it */
    p->Ri_a = p->R_hin - 1.0;
    /* sw__parts_anchor_radius: the ring is sized; the rest is not needed */
    if (p->keep_going) return p->first_err;
    if (p->hub_r + p->c > p->Ri_a)
        return geo_err("rod.hub_diameter_mm = %.2f does not turn inside the anchor's bore (%.2f mm)", 2 * p->hub_r,
                       2 * p->Ri_a);
    if (p->has_foot && p->R_a > p->foot_b - 0.2)
        return geo_err("the anchors' ring (%.2f mm radius, over the pin hood) reaches below their feet "
                       "(anchor.foot_below_axis_mm = %.2f): the feet must be the anchors' lowest part",
                       p->R_a, p->foot_b);
    g->anchor_radius_mm = p->R_a;
    g->anchor_bore_mm = p->Ri_a;
    g->hood_inner_mm = p->R_hin;
    g->anchor_length_mm = p->La;
    g->anchor_pin_line_mm = p->z_pl0;
    g->anchor_face_gap_mm = p->q_a;
    g->hole_row_step_mm = p->row_step;
    g->hole_rows = p->rows;
    for (int i = 0; i < p->nholes; i++) g->hole_row[i] = p->row[i];
    g->end_bend_allowed_deg = end_bend(p, p->q_a) * RAD2DEG;
    g->anchor_pin_length_mm = p->R_a - p->Ri;
    g->plate_mm = p->t_p;
    /* head anchor: motor recess, shaft hole, screws */
    p->motor_r = 0.5 * (d->motor_diameter * MMPM + p->c);
    p->recess = fmin(1.5, 0.3 * p->t_p);
    g->motor_recess_mm = p->recess;
    double boss = d->boss_diameter * MMPM;
    p->shaft_hole_r = 0.5 * (fmax(boss, shaft) + 2 * p->c);
    g->shaft_hole_mm = 2 * p->shaft_hole_r;
    p->screws = (int)d->screw_count;
    if (d->screw_count != floor(d->screw_count) || p->screws < 0)
        return geo_err("motor.screw_count = %g: give a whole number", d->screw_count);
    p->screw_r = 0.5 * (d->screw_diameter * MMPM + p->c);
    p->screw_circle_r = 0.5 * d->screw_circle * MMPM;
    if (p->motor_r + 1.0 > p->R_a)
        return geo_err("motor.body_diameter_mm = %.2f does not fit the head anchor (%.2f mm across)",
                       d->motor_diameter * MMPM, 2 * p->R_a);
    if (p->shaft_hole_r + 0.5 > p->Ri_a)
        return geo_err("the motor's shaft hole (%.2f mm) does not fit the anchor's bore", 2 * p->shaft_hole_r);
    if (p->screws > 0) {
        if (p->screw_circle_r - p->screw_r < p->shaft_hole_r + 0.8)
            return geo_err("motor.screw_circle_mm = %.2f: the screw holes (%.2f mm) run into the shaft hole "
                           "(%.2f mm)",
                           2 * p->screw_circle_r, 2 * p->screw_r, 2 * p->shaft_hole_r);
        if (p->screw_circle_r + p->screw_r + 0.8 > p->R_a)
            return geo_err("motor.screw_circle_mm = %.2f: the screw holes leave the head anchor", 2 * p->screw_circle_r);
        if (p->screws > 1 && 2 * p->screw_circle_r * sin(SW_PI / p->screws) < 2 * p->screw_r + 0.8)
            return geo_err("motor.screw_count = %d: the screw holes overlap on the %.2f mm circle", p->screws,
                           2 * p->screw_circle_r);
    }
    /* the hub fills the head anchor's chamber: from the plate (+ clearance)
     * to the first row of pins, where the helix starts */
    double hub0 = p->t_p + p->c;
    p->hub_len = p->z_pl0 - hub0;
    double engage = p->recess + d->shaft_length * MMPM - hub0;
    if (engage < 3.0)
        return geo_err("motor.shaft_length_mm = %.2f reaches only %.2f mm into the rod's hub (the hub starts %.2f mm "
                       "beyond the motor face); it needs 3 mm",
                       d->shaft_length * MMPM, engage, hub0 - p->recess);
    p->sock_depth = engage + p->c;
    if (p->sock_depth > p->hub_len - p->r_sp - 1.0)
        return geo_err("motor.shaft_length_mm = %.2f: the shaft would run through the rod's hub (%.2f mm long)",
                       d->shaft_length * MMPM, p->hub_len);
    g->hub_length_mm = p->hub_len;
    g->socket_depth_mm = p->sock_depth;
    /* tail anchor: the journal slides in a bearing sleeve on the plate; it
     * takes up the difference between the chain's length and the rod's */
    p->bore_r = 0.5 * (2 * p->r + p->c);
    p->sleeve_r = p->bore_r + 2.0;
    g->journal_hole_mm = 2 * p->bore_r;
    double slack = fmax(2.0, (p->rows - 1) * p->row_step);
    p->sleeve_top = p->z_pl0 - p->r_sp - p->c - slack;
    double in_sleeve = p->journal_len - (p->r_sp + p->c + slack);
    if (p->sleeve_top < p->t_p + 1.0 || in_sleeve < 3.0)
        return geo_err("rod.journal_length_mm = %.2f: the journal would reach only %.2f mm into the tail anchor's "
                       "bearing; it needs 3 mm (lengthen the journal or anchor.length_mm)",
                       p->journal_len, in_sleeve);
    if (p->sleeve_r + 0.5 > p->Ri_a) return geo_err("the rod's journal bearing does not fit the tail anchor's bore");
    p->density_g_mm3 = d->density * 1e-6; /* kg/m^3 -> g/mm^3 */
    p->motor_mass_g = d->motor_mass * 1e3;
    return SW_OK;
}

static int geo_err(const char *fmt, ...)
{
    char buf[900];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return sw__seterr(SW_ERR_RANGE, "%s", buf);
}

static int geo_derive(pgeo *p, const sw_design *d) { return geo_derive_mode(p, d, 0); }

double sw__parts_anchor_radius(const sw_design *d)
{
    pgeo p;
    (void)geo_derive_mode(&p, d, 1);
    return p.R_a > 0 ? p.R_a * 1e-3 : 0.0;
}

int sw_parts_geometry(sw_part_geometry *out, const sw_design *d)
{
    if (!out || !d) return sw__seterr(SW_ERR_INVALID, "sw_parts_geometry: NULL argument");
    pgeo p;
    int st = geo_derive(&p, d);
    *out = p.g;
    return st;
}

/* ------------------------------------------------------------------ */
/* CGAL glue                                                           */

static int cg_new(sw__cgm **out, mb *m, const char *what)
{
    if (m->oom) return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", what);
    int st = sw__cgm_new(out, m->v, m->nv, m->t, m->nt, what);
    mb_free(m);
    return st;
}

/* a := a op b, b consumed */
static int cg_op(sw__cgm *a, mb *b, int op, const char *what)
{
    sw__cgm *bm = NULL;
    int st = cg_new(&bm, b, what);
    if (!st) st = sw__cgm_boolean(a, bm, op, what);
    sw__cgm_free(bm);
    return st;
}

static int cg_out(sw__cgm *m, mb *out)
{
    memset(out, 0, sizeof *out);
    size_t nv, nt;
    int st = sw__cgm_export(m, &out->v, &nv, &out->t, &nt);
    if (st) return st;
    out->nv = out->cv = nv;
    out->nt = out->ct = nt;
    return SW_OK;
}

/* ------------------------------------------------------------------ */
/* the parts                                                           */

/* The annular strip {r_in <= r <= r_out, |x| <= w, y > 0}. */
static void strip_outline(poly *q, const tess *ts, double r_in, double r_out, double w)
{
    double ao = acos(w / r_out), ai = acos(w / r_in);
    pl_arc(q, ts, 0, 0, r_out, ao, SW_PI - ao, 0, 0);
    pl_arc(q, ts, 0, 0, r_in, SW_PI - ai, ai, 0, 0);
}

/* The annular sector {r_in <= r <= r_out, a0 <= angle <= a1}. */
static void sector_outline(poly *q, const tess *ts, double r_in, double r_out, double a0, double a1)
{
    pl_arc(q, ts, 0, 0, r_out, a0, a1, 0, 0);
    pl_arc(q, ts, 0, 0, r_in, a1, a0, 0, 0);
}

static int cylinder(mb *m, const tess *ts, double r, double w0, double w1, double phase, const frame *f,
                    const char *what)
{
    return prim_tube(m, 0, r, w0, w1, circle_segs(ts, r), phase + ts->phase, f, what);
}

/* Body shell, in the pin frame (rear pins at z = 0, front pins at z = pitch). */
static int build_shell(const pgeo *p, const tess *ts, mb *out)
{
    const char *what = "shell";
    frame id = fr(0, 0, 0, X_, Y_);
    double P = p->pitch, Rp = p->R + 1;
    mb T = {0}, K = {0}, C = {0}, W = {0}, H = {0};
    poly k = {0};
    sw__cgm *cg = NULL;
    int st = prim_tube(&T, p->Ri, p->R, -p->r_l - 1, P + p->r_l + 1, circle_segs(ts, p->R), 0, &id, what);
    if (st) goto done;
    /* the ring band between its two V-shaped faces, and the four lugs at
     * +-y, as one outline in (x, z) extruded along y */
    pl_add(&k, Rp, qf(p, Rp));
    pl_add(&k, Rp, P - qf(p, Rp));
    pl_add(&k, p->r_l, P - qf(p, p->r_l));
    pl_add(&k, p->r_l, P);
    pl_arc(&k, ts, 0, P, p->r_l, 0, SW_PI, 1, 1);
    pl_add(&k, -p->r_l, P);
    pl_add(&k, -p->r_l, P - qf(p, p->r_l));
    pl_add(&k, -Rp, P - qf(p, Rp));
    pl_add(&k, -Rp, qf(p, Rp));
    pl_add(&k, -p->r_l, qf(p, p->r_l));
    pl_add(&k, -p->r_l, 0);
    pl_arc(&k, ts, 0, 0, p->r_l, SW_PI, 2 * SW_PI, 1, 1);
    pl_add(&k, p->r_l, 0);
    pl_add(&k, p->r_l, qf(p, p->r_l));
    frame fk = fr(0, 0, 0, X_, Z_);
    if ((st = prim_prism(&K, &k, -Rp, Rp, &fk, what))) goto done;
    if ((st = cg_new(&cg, &T, what))) goto done;
    if ((st = cg_op(cg, &K, SW__CGM_INTERSECTION, "shell: ring and lugs"))) goto done;
    /* lug layers: the front lugs keep the outer layer, the rear lugs the
     * inner one; the cuts stand EPS_STEP off the ring's faces */
    double w = p->r_l + 0.4;
    for (int side = 0; side < 2; side++) {
        frame fs = side ? fr(0, 0, 0, MX_, MY_) : id;
        poly a = {0}, b = {0};
        strip_outline(&a, ts, p->Ri - 0.6, p->r_split + 0.5 * p->c, w);
        strip_outline(&b, ts, p->r_split - 0.5 * p->c, p->R + 0.6, w);
        st = prim_prism(&C, &a, P - p->q_h + EPS_STEP, P + p->r_l + 1, &fs, what);
        if (!st) st = prim_prism(&C, &b, -p->r_l - 1, p->q_h - EPS_STEP, &fs, what);
        pl_free(&a);
        pl_free(&b);
        if (st) goto done;
    }
    if ((st = cg_op(cg, &C, SW__CGM_DIFFERENCE, "shell: lug layers"))) goto done;
    /* the web across the ring's middle */
    if ((st = cylinder(&W, ts, p->r_web, 0.5 * P - 0.5 * p->t_w, 0.5 * P + 0.5 * p->t_w, 0.5, &id, what))) goto done;
    if ((st = cg_op(cg, &W, SW__CGM_UNION, "shell: web"))) goto done;
    /* the slot (long side along the pins) and the four pin holes */
    {
        poly r = {0};
        double a = 0.5 * p->slot_narrow, b = 0.5 * p->slot_long;
        pl_add(&r, -a, -b);
        pl_add(&r, a, -b);
        pl_add(&r, a, b);
        pl_add(&r, -a, b);
        st = prim_prism(&H, &r, 0.5 * P - 0.5 * p->t_w - 1, 0.5 * P + 0.5 * p->t_w + 1, &id, what);
        pl_free(&r);
        if (st) goto done;
    }
    for (int i = 0; i < 4 && !st; i++) {
        double z = (i & 1) ? P : 0;
        frame fh = (i & 2) ? fr(0, 0, z, Z_, MX_) : fr(0, 0, z, Z_, X_);
        st = cylinder(&H, ts, p->hole_r, p->Ri - 0.7, p->R + 0.6, 0.25, &fh, what);
    }
    if (st) goto done;
    if ((st = cg_op(cg, &H, SW__CGM_DIFFERENCE, "shell: slot and pin holes"))) goto done;
    st = cg_out(cg, out);
done:
    pl_free(&k);
    mb_free(&T);
    mb_free(&K);
    mb_free(&C);
    mb_free(&W);
    mb_free(&H);
    sw__cgm_free(cg);
    return st;
}

/* Union of two polygons that both contain the origin (star-shaped about
 * it): the vertices of each outside the other and the edge crossings,
 * sorted by angle. */
static int inside_convex(const poly *q, double x, double y)
{
    for (int i = 0; i < q->n; i++) {
        int j = (i + 1) % q->n;
        double pt[2] = {x, y};
        if (orient2(q->p + 2 * i, q->p + 2 * j, pt) <= 0) return 0;
    }
    return 1;
}

typedef struct {
    double a, x, y;
} apt;

static int apt_cmp(const void *u, const void *v)
{
    double a = ((const apt *)u)->a, b = ((const apt *)v)->a;
    return a < b ? -1 : a > b;
}

static int star_union(const poly *A, const poly *B, poly *out)
{
    int cap = 2 * (A->n + B->n) + A->n * B->n / 4 + 16, n = 0;
    apt *pts = malloc((size_t)cap * sizeof *pts);
    if (!pts) return -1;
    const poly *P[2] = {A, B};
    for (int w = 0; w < 2; w++)
        for (int i = 0; i < P[w]->n; i++) {
            double x = P[w]->p[2 * i], y = P[w]->p[2 * i + 1];
            if (!inside_convex(P[1 - w], x, y) && n < cap) pts[n++] = (apt){atan2(y, x), x, y};
        }
    for (int i = 0; i < A->n; i++) {
        const double *a0 = A->p + 2 * i, *a1 = A->p + 2 * ((i + 1) % A->n);
        for (int j = 0; j < B->n; j++) {
            const double *b0 = B->p + 2 * j, *b1 = B->p + 2 * ((j + 1) % B->n);
            double d1 = orient2(a0, a1, b0), d2 = orient2(a0, a1, b1), d3 = orient2(b0, b1, a0),
                   d4 = orient2(b0, b1, a1);
            if (((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0)) && d1 != d2) {
                double t = d1 / (d1 - d2);
                double x = b0[0] + t * (b1[0] - b0[0]), y = b0[1] + t * (b1[1] - b0[1]);
                if (n < cap) pts[n++] = (apt){atan2(y, x), x, y};
            }
        }
    }
    qsort(pts, (size_t)n, sizeof *pts, apt_cmp);
    for (int i = 0; i < n; i++) {
        if (out->n > 0) {
            double dx = pts[i].x - out->p[2 * out->n - 2], dy = pts[i].y - out->p[2 * out->n - 1];
            if (dx * dx + dy * dy < 1e-12) continue;
        }
        pl_add(out, pts[i].x, pts[i].y);
    }
    free(pts);
    return out->oom ? -1 : 0;
}

/* Head (tail = 0) or tail anchor, in its frame: axis z towards the shells,
 * y up, plate on z = 0.  The slope hole theta sits at the polar angle
 * 90 deg + theta (head) or 90 deg - theta (tail) about z: the world's
 * lateral y axis is +x in the head's frame and -x in the tail's. */
static int build_anchor(const pgeo *p, const tess *ts, int tail, mb *out)
{
    const char *what = tail ? "tail anchor" : "head anchor";
    frame id = fr(0, 0, 0, X_, Y_);
    mb Rg = {0}, PH = {0}, M = {0}, H = {0};
    poly rect = {0}, disc = {0}, plate = {0};
    sw__cgm *cg = NULL;
    int st;
    /* rear plate: the foot (SPEC §2, as the force model draws it: width,
     * thickness, lower edge below the axis, top at the shells' top) merged
     * with a disc that closes the ring (EPS_STEP inside it: no shared surface) */
    double rd = p->R_a - EPS_STEP;
    int nd = circle_segs(ts, rd);
    for (int j = 0; j < nd; j++) {
        double a = 2 * SW_PI * (j + 0.5 + ts->phase) / nd;
        pl_add(&disc, rd * cos(a), rd * sin(a));
    }
    if (p->has_foot) {
        double hw = 0.5 * p->foot_w;
        pl_add(&rect, -hw, -p->foot_b);
        pl_add(&rect, hw, -p->foot_b);
        pl_add(&rect, hw, p->R);
        pl_add(&rect, -hw, p->R);
        if (star_union(&rect, &disc, &plate)) {
            st = sw__seterr(SW_ERR_NOMEM, "%s: out of memory", what);
            goto done;
        }
    } else {
        for (int i = 0; i < disc.n; i++) pl_add(&plate, disc.p[2 * i], disc.p[2 * i + 1]);
    }
    if ((st = prim_prism(&PH, &plate, 0, p->t_p, &id, what))) goto done;
    /* ring and hoods: the hoods carry the pin holes over the end shell's
     * lugs, outside the shell (docs/parts.md) */
    if ((st = prim_tube(&Rg, p->Ri_a, p->R_a, p->t_p - 0.5, p->La, circle_segs(ts, p->R_a), 0, &id, what))) goto done;
    double sg = tail ? -1 : 1, a0 = 0.5 * SW_PI + sg * p->holes[0], a1 = 0.5 * SW_PI + sg * p->holes[p->nholes - 1];
    double lo = fmin(a0, a1) - p->hood_margin, hi = fmax(a0, a1) + p->hood_margin;
    for (int side = 0; side < 2 && !st; side++) {
        poly q = {0};
        sector_outline(&q, ts, p->R_hin, p->R_a - EPS_STEP, lo + side * SW_PI, hi + side * SW_PI);
        st = prim_prism(&PH, &q, p->La - 0.5, p->z_pl0 + p->hood_end, &id, what);
        pl_free(&q);
    }
    if (st) goto done;
    if ((st = cg_new(&cg, &Rg, what))) goto done;
    if ((st = cg_op(cg, &PH, SW__CGM_UNION, tail ? "tail anchor: plate and hoods" : "head anchor: plate and hoods")))
        goto done;
    if (!tail) {
        /* motor: recess for the body, then the shaft hole and the screws */
        if ((st = cylinder(&M, ts, p->motor_r, -1, p->recess, 0.3, &id, what))) goto done;
        if ((st = cg_op(cg, &M, SW__CGM_DIFFERENCE, "head anchor: motor recess"))) goto done;
        if ((st = cylinder(&H, ts, p->shaft_hole_r, -1, p->t_p + 0.5, 0.35, &id, what))) goto done;
        for (int i = 0; i < p->screws && !st; i++) {
            double a = 2 * SW_PI * i / p->screws;
            frame fs = fr(p->screw_circle_r * cos(a), p->screw_circle_r * sin(a), 0, X_, Y_);
            st = cylinder(&H, ts, p->screw_r, -1, p->t_p + 0.5, 0.4, &fs, what);
        }
    } else {
        /* journal bearing: a sleeve on the plate, bored through */
        if ((st = cylinder(&M, ts, p->sleeve_r, p->t_p - 0.5, p->sleeve_top, 0.3, &id, what))) goto done;
        if ((st = cg_op(cg, &M, SW__CGM_UNION, "tail anchor: bearing sleeve"))) goto done;
        st = cylinder(&H, ts, p->bore_r, -1, p->sleeve_top + 1, 0.35, &id, what);
    }
    if (st) goto done;
    /* pin holes for the end shell: one pair per slope angle, radial */
    for (int i = 0; i < p->nholes && !st; i++)
        for (int side = 0; side < 2 && !st; side++) {
            double a = 0.5 * SW_PI + sg * p->holes[i] + side * SW_PI;
            double u[3] = {sin(a), -cos(a), 0};
            frame fp = fr(0, 0, p->z_pl0 + p->row[i] * p->row_step, Z_, u);
            st = cylinder(&H, ts, p->hole_r, p->R_hin - 0.5, p->R_a + 0.6, 0.25, &fp, what);
        }
    if (st) goto done;
    if ((st = cg_op(cg, &H, SW__CGM_DIFFERENCE, tail ? "tail anchor: holes" : "head anchor: holes"))) goto done;
    st = cg_out(cg, out);
done:
    pl_free(&rect);
    pl_free(&disc);
    pl_free(&plate);
    mb_free(&Rg);
    mb_free(&PH);
    mb_free(&M);
    mb_free(&H);
    sw__cgm_free(cg);
    return st;
}

/* The helix (SPEC §2 at t = 0) swept by the rod's circle, rotation-
 * minimising frame: the Frenet frame turned back by the torsion. */
static int helix_tube(const pgeo *p, const tess *ts, double s0, double s1, mb *m)
{
    double r = p->r, ca = cos(p->alpha), sa = sin(p->alpha), k = p->k;
    double kap = k * ca, tau = k * sa;
    int na = seg_count(ts, r, 2 * SW_PI, 0.6);
    if (na < 8) na = 8;
    na = (na + 3) / 4 * 4;
    double tl = 0.4 * ts->tol, kr = kap * r;
    double ds = sqrt(8 * tl * (1 - kr) / kap) / (1 + kr);
    if (ds > ts->amax / kap) ds = ts->amax / kap;
    int ns = (int)ceil((s1 - s0) / ds);
    if (ns < 2) ns = 2;
    static const frame id = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    uint32_t base = (uint32_t)m->nv;
    for (int i = 0; i <= ns; i++) {
        double s = s0 + (s1 - s0) * i / ns, c = cos(k * s), sn = sin(k * s);
        double C[3] = {s * sa, p->A * c, p->A * sn};
        double N[3] = {0, -c, -sn}, B[3] = {ca, sa * sn, -sa * c}; /* T = (sa, -ca sn, ca c) = N x B */
        double ph = -tau * s;
        for (int j = 0; j < na; j++) {
            double psi = 2 * SW_PI * (j + ts->phase) / na + ph, cp = cos(psi), sp = sin(psi);
            mb_v(m, &id, C[0] + r * (cp * N[0] + sp * B[0]), C[1] + r * (cp * N[1] + sp * B[1]),
                 C[2] + r * (cp * N[2] + sp * B[2]));
        }
    }
    uint32_t c0 = mb_v(m, &id, s0 * sa, p->A * cos(k * s0), p->A * sin(k * s0));
    uint32_t c1 = mb_v(m, &id, s1 * sa, p->A * cos(k * s1), p->A * sin(k * s1));
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < na; j++) {
            uint32_t a0 = base + (uint32_t)(i * na + j), a1 = base + (uint32_t)(i * na + (j + 1) % na);
            uint32_t b0 = a0 + (uint32_t)na, b1 = a1 + (uint32_t)na;
            mb_t(m, a0, a1, b1);
            mb_t(m, a0, b1, b0);
        }
    for (int j = 0; j < na; j++) {
        uint32_t a0 = base + (uint32_t)j, a1 = base + (uint32_t)((j + 1) % na);
        mb_t(m, c0, a1, a0);
        uint32_t b0 = base + (uint32_t)(ns * na + j), b1 = base + (uint32_t)(ns * na + (j + 1) % na);
        mb_t(m, c1, b0, b1);
    }
    return m->oom ? sw__seterr(SW_ERR_NOMEM, "rod: out of memory") : SW_OK;
}

/* Helix rod in the rod frame (axis x, helix from x = 0 to X); with ends,
 * the hub and its socket at the head end (x < 0), the journal at the tail. */
static int build_rod(const pgeo *p, const tess *ts, int ends, mb *out)
{
    const char *what = "rod";
    mb Hx = {0}, E = {0}, S = {0}, E2 = {0}, J = {0};
    sw__cgm *cg = NULL, *ce = NULL, *ct = NULL;
    int st;
    if (!ends) return helix_tube(p, ts, 0, p->L, out);
    if ((st = helix_tube(p, ts, -p->r, p->L + p->r, &Hx))) goto done;
    /* head: hub on the axis, spoke out to the helix's start, socket */
    frame fx = fr(0, 0, 0, Y_, Z_);
    if ((st = cylinder(&E, ts, p->hub_r, -p->hub_len, p->r_sp + 0.5, 0.25, &fx, what))) goto done;
    if ((st = cg_new(&ce, &E, what))) goto done;
    frame fy = fr(0, 0, 0, Z_, X_);
    if ((st = cylinder(&S, ts, p->r_sp, -0.5 * p->r, p->A + 0.5 * p->r, 0.5, &fy, what))) goto done;
    if ((st = cg_op(ce, &S, SW__CGM_UNION, "rod: hub and spoke"))) goto done;
    {
        poly q = {0};
        if (p->hex) {
            double rc = p->sock_r / cos(SW_PI / 6);
            for (int j = 0; j < 6; j++) pl_add(&q, rc * cos(SW_PI / 6 + j * SW_PI / 3), rc * sin(SW_PI / 6 + j * SW_PI / 3));
        } else {
            double a1 = acos(p->sock_flat / p->sock_r);
            pl_arc(&q, ts, 0, 0, p->sock_r, a1, 2 * SW_PI - a1, 0, 0);
        }
        st = prim_prism(&S, &q, -p->hub_len - 1, -p->hub_len + p->sock_depth, &fx, what);
        pl_free(&q);
        if (st) goto done;
    }
    if ((st = cg_op(ce, &S, SW__CGM_DIFFERENCE, "rod: shaft socket"))) goto done;
    /* tail: spoke from the helix's end to the axis, journal along it */
    double c = cos(p->k * p->L), s = sin(p->k * p->L);
    double ey[3] = {0, s, -c}; /* with ex = x: ez = the radial direction (0, c, s) */
    frame ft = fr(p->X, 0, 0, X_, ey);
    if ((st = cylinder(&E2, ts, p->r_sp, -0.5 * p->r, p->A + 0.5 * p->r, 0.5, &ft, what))) goto done;
    if ((st = cg_new(&ct, &E2, what))) goto done;
    if ((st = cylinder(&J, ts, p->r, p->X - p->r, p->X + p->journal_len, 0.5, &fx, what))) goto done;
    if ((st = cg_op(ct, &J, SW__CGM_UNION, "rod: spoke and journal"))) goto done;
    {
        mb a = {0}, b = {0};
        if ((st = cg_out(ce, &a))) goto done;
        if ((st = cg_out(ct, &b))) {
            mb_free(&a);
            goto done;
        }
        mb_append(&a, &b);
        mb_free(&b);
        if ((st = cg_new(&cg, &Hx, what))) {
            mb_free(&a);
            goto done;
        }
        st = cg_op(cg, &a, SW__CGM_UNION, "rod: helix and ends");
        if (st) goto done;
    }
    st = cg_out(cg, out);
done:
    mb_free(&Hx);
    mb_free(&E);
    mb_free(&S);
    mb_free(&E2);
    mb_free(&J);
    sw__cgm_free(cg);
    sw__cgm_free(ce);
    sw__cgm_free(ct);
    return st;
}

/* ------------------------------------------------------------------ */
/* build, round, check                                                 */

void sw_part_mesh_free(sw_part_mesh *m)
{
    if (!m) return;
    free(m->xyz_mm);
    free(m->tri);
    memset(m, 0, sizeof *m);
}

void sw_part_mesh_bbox(const sw_part_mesh *m, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; k++) {
        lo[k] = m && m->n_vert ? DBL_MAX : 0;
        hi[k] = m && m->n_vert ? -DBL_MAX : 0;
    }
    for (size_t i = 0; m && i < m->n_vert; i++)
        for (int k = 0; k < 3; k++) {
            double x = m->xyz_mm[3 * i + k];
            if (x < lo[k]) lo[k] = x;
            if (x > hi[k]) hi[k] = x;
        }
}

double sw_part_mesh_volume(const sw_part_mesh *m)
{
    double v = 0;
    for (size_t t = 0; m && t < m->n_tri; t++) {
        const double *a = m->xyz_mm + 3 * m->tri[3 * t], *b = m->xyz_mm + 3 * m->tri[3 * t + 1],
                     *c = m->xyz_mm + 3 * m->tri[3 * t + 2];
        double bc[3];
        cross3(b, c, bc);
        v += a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
    }
    return v / 6.0;
}

int sw_part_mesh_check(sw_mesh_checks *out, const sw_part_mesh *m)
{
    if (!out || !m) return sw__seterr(SW_ERR_INVALID, "sw_part_mesh_check: NULL argument");
    return sw__cgal_check(out, m->xyz_mm, m->n_vert, m->tri, m->n_tri);
}

/* What the files hold of a coordinate: a float (sidewind's own 3MF writer
 * prints floats exactly, 9 significant digits). */
static double file_value(double x, sw_part_format f)
{
    (void)f;
    return (double)(float)x;
}

int sw_part_mesh_overlap(int *out, const sw_part_mesh *a, const sw_part_mesh *b)
{
    if (!out || !a || !b) return sw__seterr(SW_ERR_INVALID, "sw_part_mesh_overlap: NULL argument");
    return sw__cgal_overlap(out, a->xyz_mm, a->n_vert, a->tri, a->n_tri, b->xyz_mm, b->n_vert, b->tri, b->n_tri);
}

/* Move a built mesh into *out: translated by t, rounded as the format's
 * files hold it. */
static int finish(mb *m, const double t[3], sw_part_format f, sw_part_mesh *out)
{
    memset(out, 0, sizeof *out);
    if (m->oom) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    if (m->nt > MAX_TRIANGLES)
        return sw__seterr(SW_ERR_LIMIT, "%zu triangles, more than the limit of %zu: raise the tolerance", m->nt,
                          MAX_TRIANGLES);
    for (size_t i = 0; i < m->nv; i++)
        for (int k = 0; k < 3; k++) m->v[3 * i + k] = file_value(m->v[3 * i + k] + t[k], f);
    out->xyz_mm = m->v;
    out->tri = m->t;
    out->n_vert = m->nv;
    out->n_tri = m->nt;
    memset(m, 0, sizeof *m);
    return SW_OK;
}

static const char *check_failure(const sw_mesh_checks *c)
{
    if (!c->manifold) return "not an oriented 2-manifold";
    if (!c->closed) return "not closed";
    if (c->self_intersecting) return "self-intersecting";
    if (c->degenerate_faces) return "degenerate faces";
    if (!c->outward) return "not outward-oriented";
    return "no positive volume";
}

static int build_once(const pgeo *p, sw_part_kind kind, const tess *ts, int rod_ends, sw_part_format f,
                      sw_part_mesh *out)
{
    mb m = {0};
    int st;
    double t[3] = {0, 0, 0};
    switch (kind) {
    case SW_PART_ROD:
        st = build_rod(p, ts, rod_ends, &m);
        if (!st) {
            double zmin = DBL_MAX;
            for (size_t i = 0; i < m.nv; i++) zmin = fmin(zmin, m.v[3 * i + 2]);
            t[0] = rod_ends ? p->hub_len : 0;
            t[2] = -zmin;
        }
        break;
    case SW_PART_SHELL:
        st = build_shell(p, ts, &m);
        /* on the bed (-min z: the lug ends' inscribed arcs stand up to the
         * tolerance inside r_l) */
        for (size_t i = 0; !st && i < m.nv; i++) t[2] = i ? fmax(t[2], -m.v[3 * i + 2]) : -m.v[2];
        break;
    case SW_PART_HEAD_ANCHOR:
    case SW_PART_TAIL_ANCHOR:
        st = build_anchor(p, ts, kind == SW_PART_TAIL_ANCHOR, &m);
        break;
    default:
        return sw__seterr(SW_ERR_INVALID, "unknown part %d", (int)kind);
    }
    if (!st) st = finish(&m, t, f, out);
    mb_free(&m);
    return st;
}

/* Build, round and (check = 1) check with CGAL; on a failed check rebuild
 * with other node offsets. */
static int build_checked(const pgeo *p, sw_part_kind kind, const sw_parts_options *o, int check, sw_part_mesh *out,
                         sw_mesh_checks *chk)
{
    memset(out, 0, sizeof *out);
    sw_mesh_checks c = {0};
    int st = SW_OK;
    for (int attempt = 0; attempt < 3; attempt++) {
        tess ts = {o->tolerance_mm, o->angle_deg * SW_DEG, 0.2371 * attempt};
        sw_part_mesh m;
        st = build_once(p, kind, &ts, o->rod_ends, o->format, &m);
        if (st == SW_ERR_INTERNAL && attempt < 2) continue; /* a Boolean failed: try other offsets */
        if (st) return st;
        if (!check) {
            *out = m;
            return SW_OK;
        }
        st = sw_part_mesh_check(&c, &m);
        if (st) {
            sw_part_mesh_free(&m);
            return st;
        }
        if (c.ok) {
            *out = m;
            if (chk) *chk = c;
            return SW_OK;
        }
        sw_part_mesh_free(&m);
    }
    if (st) return st;
    return sw__seterr(SW_ERR_INTERNAL,
                      "%s: the mesh fails its check (%s: manifold %d, closed %d, self-intersecting %d, %d degenerate "
                      "faces, outward %d, volume %.6g mm^3)",
                      kind_names[kind], check_failure(&c), c.manifold, c.closed, c.self_intersecting,
                      c.degenerate_faces, c.outward, c.volume_mm3);
}

int sw_part_build(sw_part_mesh *out, const sw_design *d, sw_part_kind kind, const sw_parts_options *o)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_part_build: out is NULL");
    memset(out, 0, sizeof *out);
    if (!d) return sw__seterr(SW_ERR_INVALID, "sw_part_build: design is NULL");
    sw_parts_options def = SW_PARTS_OPTIONS_INIT;
    if (!o) o = &def;
    int st = sw_parts_options_validate(o);
    if (st) return st;
    if ((unsigned)kind >= SW_PART_KINDS) return sw__seterr(SW_ERR_INVALID, "unknown part %d", (int)kind);
    pgeo p;
    if ((st = geo_derive(&p, d))) return st;
    return build_checked(&p, kind, o, 1, out, NULL);
}

/* ------------------------------------------------------------------ */
/* reading and writing through assimp                                  */

typedef struct {
    double x, y, z;
    uint32_t i;
} wv;

static int wv_cmp(const void *a, const void *b)
{
    const wv *u = a, *v = b;
    if (u->x != v->x) return u->x < v->x ? -1 : 1;
    if (u->y != v->y) return u->y < v->y ? -1 : 1;
    if (u->z != v->z) return u->z < v->z ? -1 : 1;
    return 0;
}

/* Weld identical positions of a soup (3 n_tri vertices) into *out. */
static int weld(const double *soup, size_t n_tri, sw_part_mesh *out)
{
    memset(out, 0, sizeof *out);
    size_t n = 3 * n_tri;
    wv *w = malloc(n * sizeof *w);
    uint32_t *map = malloc(n * sizeof *map);
    double *xyz = malloc(3 * n * sizeof *xyz);
    uint32_t *tri = malloc(n * sizeof *tri);
    if (!w || !map || !xyz || !tri || n > UINT32_MAX) {
        free(w);
        free(map);
        free(xyz);
        free(tri);
        return sw__seterr(SW_ERR_NOMEM, "out of memory welding %zu triangles", n_tri);
    }
    for (size_t i = 0; i < n; i++) w[i] = (wv){soup[3 * i], soup[3 * i + 1], soup[3 * i + 2], (uint32_t)i};
    qsort(w, n, sizeof *w, wv_cmp);
    size_t nv = 0;
    for (size_t i = 0; i < n; i++) {
        if (i == 0 || wv_cmp(&w[i], &w[i - 1])) {
            xyz[3 * nv] = w[i].x;
            xyz[3 * nv + 1] = w[i].y;
            xyz[3 * nv + 2] = w[i].z;
            nv++;
        }
        map[w[i].i] = (uint32_t)(nv - 1);
    }
    for (size_t i = 0; i < n; i++) tri[i] = map[i];
    free(w);
    free(map);
    out->xyz_mm = xyz;
    out->tri = tri;
    out->n_vert = nv;
    out->n_tri = n_tri;
    return SW_OK;
}

static void node_soup(const struct aiScene *sc, const struct aiNode *nd, struct aiMatrix4x4 M, double *soup,
                      size_t *k, int *bad)
{
    struct aiMatrix4x4 T = nd->mTransformation, R;
    /* R = M * T */
    const float *a = &M.a1, *b = &T.a1;
    float *r = &R.a1;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            float s = 0;
            for (int q = 0; q < 4; q++) s += a[4 * i + q] * b[4 * q + j];
            r[4 * i + j] = s;
        }
    int ident = 1;
    for (int i = 0; i < 16; i++) ident &= r[i] == ((i % 5 == 0) ? 1.0f : 0.0f);
    for (unsigned mi = 0; mi < nd->mNumMeshes; mi++) {
        if (nd->mMeshes[mi] >= sc->mNumMeshes) {
            *bad = 1;
            return;
        }
        const struct aiMesh *me = sc->mMeshes[nd->mMeshes[mi]];
        for (unsigned f = 0; f < me->mNumFaces; f++) {
            const struct aiFace *fa = &me->mFaces[f];
            if (fa->mNumIndices != 3) {
                *bad = 2;
                return;
            }
            for (int q = 0; q < 3; q++) {
                if (fa->mIndices[q] >= me->mNumVertices) {
                    *bad = 1;
                    return;
                }
                const struct aiVector3D *v = &me->mVertices[fa->mIndices[q]];
                double x = v->x, y = v->y, z = v->z;
                if (!ident) { /* row-major, column vectors */
                    x = r[0] * v->x + r[1] * v->y + r[2] * v->z + r[3];
                    y = r[4] * v->x + r[5] * v->y + r[6] * v->z + r[7];
                    z = r[8] * v->x + r[9] * v->y + r[10] * v->z + r[11];
                }
                soup[3 * *k] = x;
                soup[3 * *k + 1] = y;
                soup[3 * *k + 2] = z;
                ++*k;
            }
        }
    }
    for (unsigned c = 0; c < nd->mNumChildren && !*bad; c++) node_soup(sc, nd->mChildren[c], R, soup, k, bad);
}

static size_t node_faces(const struct aiScene *sc, const struct aiNode *nd)
{
    size_t n = 0;
    for (unsigned mi = 0; mi < nd->mNumMeshes; mi++)
        if (nd->mMeshes[mi] < sc->mNumMeshes) n += sc->mMeshes[nd->mMeshes[mi]]->mNumFaces;
    for (unsigned c = 0; c < nd->mNumChildren; c++) n += node_faces(sc, nd->mChildren[c]);
    return n;
}

static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    if (n < e) return 0;
    for (size_t i = 0; i < e; i++)
        if ((path[n - e + i] | 0x20) != (ext[i] | 0x20)) return 0;
    return 1;
}

int sw_part_mesh_read(sw_part_mesh *out, const char *path)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_part_mesh_read: out is NULL");
    memset(out, 0, sizeof *out);
    if (!path || !*path) return sw__seterr(SW_ERR_INVALID, "sw_part_mesh_read: no file name");
    if (has_ext(path, ".stl")) {
        sw_mesh m;
        int st = sw_mesh_load_stl(&m, path, 1.0); /* the file's unit (mm) kept */
        if (st) return st;
        st = weld(m.xyz, m.n_tri, out);
        sw_mesh_free(&m);
        return st;
    }
    struct stat sb;
    if (stat(path, &sb) != 0) return sw__seterr(SW_ERR_IO, "%s: %s", path, strerror(errno));
    const struct aiScene *sc = aiImportFile(path, 0);
    if (!sc || !sc->mRootNode) {
        const char *e = aiGetErrorString();
        if (sc) aiReleaseImport(sc);
        return sw__seterr(SW_ERR_PARSE, "%s: not a readable mesh (assimp: %s)", path, e && *e ? e : "no reason given");
    }
    size_t nf = node_faces(sc, sc->mRootNode);
    if (nf == 0 || nf > SW_MESH_MAX_TRIANGLES) {
        aiReleaseImport(sc);
        return sw__seterr(nf ? SW_ERR_LIMIT : SW_ERR_PARSE, "%s: %zu triangles", path, nf);
    }
    double *soup = malloc(9 * nf * sizeof *soup);
    if (!soup) {
        aiReleaseImport(sc);
        return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", path);
    }
    size_t k = 0;
    int bad = 0;
    struct aiMatrix4x4 I = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    node_soup(sc, sc->mRootNode, I, soup, &k, &bad);
    aiReleaseImport(sc);
    if (bad) {
        free(soup);
        return sw__seterr(SW_ERR_PARSE, "%s: %s", path, bad == 2 ? "a face is not a triangle" : "broken mesh indices");
    }
    for (size_t i = 0; i < 3 * k; i++)
        if (!isfinite(soup[i])) {
            free(soup);
            return sw__seterr(SW_ERR_PARSE, "%s: non-finite coordinate", path);
        }
    int st = weld(soup, k / 3, out);
    free(soup);
    return st;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* Every undirected edge in exactly two triangles. */
static int edges_closed(const sw_part_mesh *m)
{
    size_t n = 3 * m->n_tri;
    uint64_t *e = malloc(n * sizeof *e);
    if (!e) return -1;
    for (size_t t = 0; t < m->n_tri; t++)
        for (int k = 0; k < 3; k++) {
            uint64_t a = m->tri[3 * t + k], b = m->tri[3 * t + (k + 1) % 3];
            e[3 * t + (size_t)k] = a < b ? (a << 32 | b) : (b << 32 | a);
        }
    qsort(e, n, sizeof *e, cmp_u64);
    int ok = 1;
    for (size_t i = 0; i < n && ok;) {
        size_t j = i;
        while (j < n && e[j] == e[i]) j++;
        if (j - i != 2) ok = 0;
        i = j;
    }
    free(e);
    return ok;
}

static atomic_uint tmp_counter;

/* dir/.name.tmp-PID-N.ext for dir/name.ext */
static int temp_name(char *buf, size_t cap, const char *path)
{
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    const char *dot = strrchr(base, '.');
    size_t dl = (size_t)(base - path), bl = dot ? (size_t)(dot - base) : strlen(base);
    unsigned n = atomic_fetch_add(&tmp_counter, 1u);
    int w = snprintf(buf, cap, "%.*s.%.*s.tmp-%ld-%u%s", (int)dl, path, (int)bl, base, (long)getpid(), n,
                     dot ? dot : "");
    return w > 0 && (size_t)w < cap ? 0 : -1;
}

/* A scene of one mesh on a child of the root, identity transforms, one
 * (empty) material, shared vertices (DEPS.md: what assimp's exporters need). */
typedef struct {
    struct aiScene sc;
    struct aiNode root, child, *children[1];
    unsigned mesh_index[1];
    struct aiMesh mesh, *meshes[1];
    struct aiMaterial mat, *mats[1];
} scene_store;

static void set_identity(struct aiMatrix4x4 *m)
{
    memset(m, 0, sizeof *m);
    m->a1 = m->b2 = m->c3 = m->d4 = 1.0f;
}

static void set_name(struct aiString *s, const char *n)
{
    size_t l = strlen(n);
    if (l >= sizeof s->data) l = sizeof s->data - 1;
    memcpy(s->data, n, l);
    s->data[l] = '\0';
    s->length = (ai_uint32)l;
}

/* ---- 3MF, written here: assimp 5.2's 3MF writer prints coordinates with 6
 * significant digits, which moves vertices by up to 5e-4 mm at 300 mm and
 * breaks meshes (measured: the default tail anchor self-intersects after
 * that rounding).  A 3MF is a zip (OPC package) of three XML files; they are
 * stored uncompressed, which the format allows. */

static uint32_t crc32_table[256];

static void crc32_init(void)
{
    for (uint32_t i = 0; i < 256; i++) {
        uint32_t c = i;
        for (int k = 0; k < 8; k++) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
        crc32_table[i] = c;
    }
}

static uint32_t crc32_of(const unsigned char *p, size_t n)
{
    static int ready; /* set under the OpenMP critical section below */
#pragma omp critical(sw_parts_crc)
    {
        if (!ready) {
            crc32_init();
            ready = 1;
        }
    }
    uint32_t c = 0xFFFFFFFFu;
    for (size_t i = 0; i < n; i++) c = crc32_table[(c ^ p[i]) & 0xFF] ^ (c >> 8);
    return c ^ 0xFFFFFFFFu;
}

static void put16(FILE *f, unsigned v)
{
    fputc((int)(v & 0xFF), f);
    fputc((int)((v >> 8) & 0xFF), f);
}

static void put32(FILE *f, uint32_t v)
{
    put16(f, v & 0xFFFF);
    put16(f, v >> 16);
}

typedef struct {
    const char *name;
    const char *data;
    size_t len;
} zentry;

static int zip_stored(const char *path, const zentry *e, int n)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    uint32_t off[8], crc[8], pos = 0;
    const unsigned dostime = 0, dosdate = (1 << 5) | 1; /* 1980-01-01: reproducible files */
    for (int i = 0; i < n; i++) {
        if (e[i].len > 0xFFFFFFF0u || pos > 0xF0000000u) {
            fclose(f);
            return -1;
        }
        size_t nl = strlen(e[i].name);
        off[i] = pos;
        crc[i] = crc32_of((const unsigned char *)e[i].data, e[i].len);
        put32(f, 0x04034b50);
        put16(f, 20);
        put16(f, 0);
        put16(f, 0);
        put16(f, dostime);
        put16(f, dosdate);
        put32(f, crc[i]);
        put32(f, (uint32_t)e[i].len);
        put32(f, (uint32_t)e[i].len);
        put16(f, (unsigned)nl);
        put16(f, 0);
        fwrite(e[i].name, 1, nl, f);
        fwrite(e[i].data, 1, e[i].len, f);
        pos += (uint32_t)(30 + nl + e[i].len);
    }
    uint32_t cd = pos;
    for (int i = 0; i < n; i++) {
        size_t nl = strlen(e[i].name);
        put32(f, 0x02014b50);
        put16(f, 20);
        put16(f, 20);
        put16(f, 0);
        put16(f, 0);
        put16(f, dostime);
        put16(f, dosdate);
        put32(f, crc[i]);
        put32(f, (uint32_t)e[i].len);
        put32(f, (uint32_t)e[i].len);
        put16(f, (unsigned)nl);
        put16(f, 0);
        put16(f, 0);
        put16(f, 0);
        put16(f, 0);
        put32(f, 0);
        put32(f, off[i]);
        fwrite(e[i].name, 1, nl, f);
        pos += (uint32_t)(46 + nl);
    }
    put32(f, 0x06054b50);
    put16(f, 0);
    put16(f, 0);
    put16(f, (unsigned)n);
    put16(f, (unsigned)n);
    put32(f, pos - cd);
    put32(f, cd);
    put16(f, 0);
    int bad = ferror(f);
    return fclose(f) != 0 || bad ? -1 : 0;
}

static int write_3mf(const sw_part_mesh *m, const char *tmp, const char *name)
{
    static const char types[] =
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">"
        "<Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>"
        "<Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>"
        "</Types>\n";
    static const char rels[] =
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">"
        "<Relationship Target=\"/3D/3dmodel.model\" Id=\"rel0\" "
        "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/></Relationships>\n";
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    if (!f) return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", name);
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"millimeter\" xml:lang=\"en-US\" "
               "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n"
               "<metadata name=\"Application\">sidewind %s</metadata>\n<resources>\n"
               "<object id=\"1\" type=\"model\" name=\"",
            sw_version());
    for (const char *c = name; *c; c++) /* a file name: no markup characters expected, but escape anyway */
        if (*c == '<' || *c == '>' || *c == '&' || *c == '"') fputc('_', f);
        else fputc(*c, f);
    fputs("\">\n<mesh>\n<vertices>\n", f);
    for (size_t i = 0; i < m->n_vert; i++)
        fprintf(f, "<vertex x=\"%.9g\" y=\"%.9g\" z=\"%.9g\"/>\n", (double)(float)m->xyz_mm[3 * i],
                (double)(float)m->xyz_mm[3 * i + 1], (double)(float)m->xyz_mm[3 * i + 2]);
    fputs("</vertices>\n<triangles>\n", f);
    for (size_t t = 0; t < m->n_tri; t++)
        fprintf(f, "<triangle v1=\"%u\" v2=\"%u\" v3=\"%u\"/>\n", (unsigned)m->tri[3 * t], (unsigned)m->tri[3 * t + 1],
                (unsigned)m->tri[3 * t + 2]);
    fputs("</triangles>\n</mesh>\n</object>\n</resources>\n<build>\n<item objectid=\"1\"/>\n</build>\n</model>\n", f);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad || !buf) {
        free(buf);
        return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", name);
    }
    zentry e[3] = {{"[Content_Types].xml", types, sizeof types - 1},
                   {"_rels/.rels", rels, sizeof rels - 1},
                   {"3D/3dmodel.model", buf, len}};
    int rc = zip_stored(tmp, e, 3);
    free(buf);
    return rc ? sw__seterr(SW_ERR_IO, "%s: cannot write %s: %s", name, tmp, strerror(errno)) : SW_OK;
}

static int write_file(const sw_part_mesh *m, const char *tmp, sw_part_format f, const char *name)
{
    if (f == SW_FORMAT_3MF) return write_3mf(m, tmp, name);
    if (m->n_vert > UINT_MAX || m->n_tri > UINT_MAX) return sw__seterr(SW_ERR_LIMIT, "%s: mesh too large", name);
    scene_store *s = calloc(1, sizeof *s);
    struct aiVector3D *v = malloc(m->n_vert * sizeof *v);
    struct aiFace *fa = malloc(m->n_tri * sizeof *fa);
    unsigned *idx = malloc(3 * m->n_tri * sizeof *idx);
    int st = SW_OK;
    if (!s || !v || !fa || !idx) {
        st = sw__seterr(SW_ERR_NOMEM, "%s: out of memory", name);
        goto done;
    }
    for (size_t i = 0; i < m->n_vert; i++) {
        v[i].x = (ai_real)m->xyz_mm[3 * i];
        v[i].y = (ai_real)m->xyz_mm[3 * i + 1];
        v[i].z = (ai_real)m->xyz_mm[3 * i + 2];
    }
    for (size_t t = 0; t < m->n_tri; t++) {
        for (int k = 0; k < 3; k++) idx[3 * t + (size_t)k] = m->tri[3 * t + (size_t)k];
        fa[t].mNumIndices = 3;
        fa[t].mIndices = idx + 3 * t;
    }
    s->mesh.mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    s->mesh.mNumVertices = (unsigned)m->n_vert;
    s->mesh.mVertices = v;
    s->mesh.mNumFaces = (unsigned)m->n_tri;
    s->mesh.mFaces = fa;
    s->mesh.mMaterialIndex = 0;
    set_name(&s->mesh.mName, name);
    s->meshes[0] = &s->mesh;
    s->mats[0] = &s->mat;
    set_identity(&s->root.mTransformation);
    set_identity(&s->child.mTransformation);
    set_name(&s->root.mName, "sidewind");
    set_name(&s->child.mName, name);
    s->children[0] = &s->child;
    s->root.mNumChildren = 1;
    s->root.mChildren = s->children;
    s->child.mParent = &s->root;
    s->mesh_index[0] = 0;
    s->child.mNumMeshes = 1;
    s->child.mMeshes = s->mesh_index;
    s->sc.mFlags = AI_SCENE_FLAGS_NON_VERBOSE_FORMAT;
    s->sc.mRootNode = &s->root;
    s->sc.mNumMeshes = 1;
    s->sc.mMeshes = s->meshes;
    s->sc.mNumMaterials = 1;
    s->sc.mMaterials = s->mats;
    if (aiExportScene(&s->sc, format_ids[f], tmp, 0) != aiReturn_SUCCESS) {
        const char *e = aiGetErrorString();
        st = sw__seterr(SW_ERR_IO, "%s: assimp could not write %s (%s)", name, tmp, e && *e ? e : "no reason given");
    }
done:
    free(s);
    free(v);
    free(fa);
    free(idx);
    return st;
}

/* Read back what was written and compare: triangles, closedness, volume. */
static int verify_file(const sw_part_mesh *m, const char *tmp, const char *name)
{
    sw_part_mesh r;
    int st = sw_part_mesh_read(&r, tmp);
    if (st) return sw__seterr(SW_ERR_IO, "%s: reading the written file back failed: %s", name, sw_errmsg());
    double v0 = sw_part_mesh_volume(m), v1 = sw_part_mesh_volume(&r);
    int closed = edges_closed(&r);
    if (r.n_tri != m->n_tri)
        st = sw__seterr(SW_ERR_IO, "%s: the file holds %zu triangles, %zu were written", name, r.n_tri, m->n_tri);
    else if (closed != 1)
        st = sw__seterr(SW_ERR_IO, "%s: the file read back is not closed", name);
    else if (!(fabs(v1 - v0) <= 1e-6 * fabs(v0)))
        st = sw__seterr(SW_ERR_IO, "%s: the file read back has volume %.9g mm^3, %.9g was written", name, v1, v0);
    sw_part_mesh_free(&r);
    return st;
}

int sw_part_mesh_write(const sw_part_mesh *m, const char *path, sw_part_format format)
{
    if (!m || !path || !*path) return sw__seterr(SW_ERR_INVALID, "sw_part_mesh_write: NULL argument");
    if ((unsigned)format >= SW_FORMATS) return sw__seterr(SW_ERR_INVALID, "unknown part format %d", (int)format);
    if (!m->n_tri) return sw__seterr(SW_ERR_INVALID, "%s: empty mesh", path);
    char tmp[4200];
    if (temp_name(tmp, sizeof tmp, path)) return sw__seterr(SW_ERR_IO, "%s: file name too long", path);
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    int st = write_file(m, tmp, format, base);
    if (!st) st = verify_file(m, tmp, base);
    if (!st && rename(tmp, path) != 0) st = sw__seterr(SW_ERR_IO, "cannot write %s: %s", path, strerror(errno));
    if (st) remove(tmp);
    return st;
}

/* ------------------------------------------------------------------ */
/* export of a whole design                                            */

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}


typedef struct {
    sw_part_kind kind;
    sw_part_mesh mesh;
    sw_mesh_checks chk;
    int st;
    int written; /* its file is complete under its final name */
    char err[1024];
    double sec;
} job;

/* The message of an interrupted export: what is complete on disk and what
 * is not, so that the user knows what to keep (the manifest, written last,
 * never is).  Just "interrupted" when nothing was written. */
static int interrupted_msg(const job *jobs, int n, const char *dir, const char *ext)
{
    int any = 0;
    for (int i = 0; i < n; i++) any |= jobs[i].written;
    if (!any) return sw__seterr(SW_ERR_IO, "interrupted");
    char done[256] = "", todo[256] = "";
    for (int i = 0; i < n; i++) {
        char *l = jobs[i].written ? done : todo;
        size_t k = strlen(l);
        snprintf(l + k, sizeof done - k, "%s%s%s", k ? ", " : "", kind_names[jobs[i].kind], ext);
    }
    return sw__seterr(SW_ERR_IO, "interrupted: complete: %s in %s/; not written: %s%sparts.json (the manifest)", done,
                      dir, todo, todo[0] ? ", " : "");
}

static void fill_info(sw_part_info *pi, const char *name, const char *file, const sw_parts_options *o, int count,
                      const sw_part_mesh *m, const sw_mesh_checks *c, const pgeo *p, double sec)
{
    memset(pi, 0, sizeof *pi);
    snprintf(pi->name, sizeof pi->name, "%s", name);
    snprintf(pi->file, sizeof pi->file, "%s", file);
    pi->format = o->format;
    pi->count = count;
    pi->triangles = m->n_tri;
    pi->vertices = m->n_vert;
    pi->volume_mm3 = c->volume_mm3;
    pi->mass_g = c->volume_mm3 * p->density_g_mm3;
    sw_part_mesh_bbox(m, pi->bbox_min_mm, pi->bbox_max_mm);
    pi->checks = *c;
    pi->seconds = sec;
}

/* All N shells on plates of the bed: a grid of D + 5 mm cells. */
static int make_plates(const pgeo *p, const sw_part_mesh *shell, const sw_parts_options *o, int count,
                       sw_part_mesh *plates, int *n_plates, int max_plates)
{
    double D = 2 * p->R, gap = 5.0, cell = D + gap;
    int cols = o->bed_mm[0] >= D ? (int)floor((o->bed_mm[0] - D) / cell) + 1 : 0;
    int rows = o->bed_mm[1] >= D ? (int)floor((o->bed_mm[1] - D) / cell) + 1 : 0;
    int per = cols * rows;
    if (per == 0)
        return sw__seterr(SW_ERR_RANGE, "the bed (%g x %g mm) is smaller than one shell (%.1f mm across)",
                          o->bed_mm[0], o->bed_mm[1], D);
    int np = (count + per - 1) / per;
    if (np > max_plates)
        return sw__seterr(SW_ERR_RANGE, "%d shells need %d plates of %g x %g mm; at most %d are written", count, np,
                          o->bed_mm[0], o->bed_mm[1], max_plates);
    for (int k = 0; k < np; k++) {
        int here = count - k * per < per ? count - k * per : per;
        sw_part_mesh *m = &plates[k];
        m->n_vert = shell->n_vert * (size_t)here;
        m->n_tri = shell->n_tri * (size_t)here;
        m->xyz_mm = malloc(3 * m->n_vert * sizeof *m->xyz_mm);
        m->tri = malloc(3 * m->n_tri * sizeof *m->tri);
        if (!m->xyz_mm || !m->tri || m->n_vert > UINT32_MAX) {
            for (int j = 0; j <= k; j++) sw_part_mesh_free(&plates[j]);
            return sw__seterr(SW_ERR_NOMEM, "out of memory for the print plates");
        }
        int used_cols = here < cols ? here : cols, used_rows = (here + cols - 1) / cols;
        for (int i = 0; i < here; i++) {
            double x = (i % cols - 0.5 * (used_cols - 1)) * cell, y = (i / cols - 0.5 * (used_rows - 1)) * cell;
            size_t vb = shell->n_vert * (size_t)i, tb = shell->n_tri * (size_t)i;
            for (size_t v = 0; v < shell->n_vert; v++) {
                m->xyz_mm[3 * (vb + v)] = file_value(shell->xyz_mm[3 * v] + x, o->format);
                m->xyz_mm[3 * (vb + v) + 1] = file_value(shell->xyz_mm[3 * v + 1] + y, o->format);
                m->xyz_mm[3 * (vb + v) + 2] = shell->xyz_mm[3 * v + 2];
            }
            for (size_t t = 0; t < 3 * shell->n_tri; t++) m->tri[3 * tb + t] = (uint32_t)vb + shell->tri[t];
        }
    }
    *n_plates = np;
    return SW_OK;
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (; *s; s++) {
        if (*s == '"' || *s == '\\') fprintf(f, "\\%c", *s);
        else if ((unsigned char)*s < 0x20) fprintf(f, "\\u%04x", (unsigned char)*s);
        else fputc(*s, f);
    }
    fputc('"', f);
}

static void json_part(FILE *f, const sw_part_info *pi, int last)
{
    const sw_mesh_checks *c = &pi->checks;
    fprintf(f, "    {\"name\": ");
    json_str(f, pi->name);
    fprintf(f, ", \"file\": ");
    json_str(f, pi->file);
    fprintf(f, ", \"format\": \"%s\", \"count\": %d, \"plate\": %s,\n", format_names[pi->format], pi->count,
            pi->is_plate ? "true" : "false");
    fprintf(f, "     \"triangles\": %zu, \"vertices\": %zu, \"volume_mm3\": %.10g, \"mass_g\": %.6g,\n", pi->triangles,
            pi->vertices, pi->volume_mm3, pi->mass_g);
    fprintf(f, "     \"bbox_mm\": {\"min\": [%.6g, %.6g, %.6g], \"max\": [%.6g, %.6g, %.6g], "
               "\"size\": [%.6g, %.6g, %.6g]},\n",
            pi->bbox_min_mm[0], pi->bbox_min_mm[1], pi->bbox_min_mm[2], pi->bbox_max_mm[0], pi->bbox_max_mm[1],
            pi->bbox_max_mm[2], pi->bbox_max_mm[0] - pi->bbox_min_mm[0], pi->bbox_max_mm[1] - pi->bbox_min_mm[1],
            pi->bbox_max_mm[2] - pi->bbox_min_mm[2]);
    fprintf(f, "     \"checks\": {\"closed\": %s, \"manifold\": %s, \"outward\": %s, \"self_intersecting\": %s, "
               "\"degenerate_faces\": %d, \"positive_volume\": %s, \"components\": %d},\n",
            c->closed ? "true" : "false", c->manifold ? "true" : "false", c->outward ? "true" : "false",
            c->self_intersecting ? "true" : "false", c->degenerate_faces, c->volume_mm3 > 0 ? "true" : "false",
            c->components);
    fprintf(f, "     \"checks_passed\": [");
    int n = 0;
    if (c->closed) fprintf(f, "%s\"closed\"", n++ ? ", " : "");
    if (c->manifold) fprintf(f, "%s\"2-manifold\"", n++ ? ", " : "");
    if (c->outward) fprintf(f, "%s\"outward-oriented\"", n++ ? ", " : "");
    if (!c->self_intersecting) fprintf(f, "%s\"no self-intersections\"", n++ ? ", " : "");
    if (!c->degenerate_faces) fprintf(f, "%s\"no degenerate faces\"", n++ ? ", " : "");
    if (c->volume_mm3 > 0) fprintf(f, "%s\"positive volume\"", n++ ? ", " : "");
    fprintf(f, "]}%s\n", last ? "" : ",");
}

static int write_manifest(const char *dir, const sw_design *d, const sw_parts_options *o, const pgeo *p,
                          const sw_export_result *r)
{
    char path[4200], tmp[4300];
    snprintf(path, sizeof path, "%s/parts.json", dir);
    if (temp_name(tmp, sizeof tmp, path)) return sw__seterr(SW_ERR_IO, "%s: name too long", path);
    FILE *f = fopen(tmp, "w");
    if (!f) return sw__seterr(SW_ERR_IO, "cannot write %s: %s", tmp, strerror(errno));
    const sw_part_geometry *g = &r->geometry;
    fprintf(f, "{\n  \"design\": ");
    json_str(f, d->name);
    fprintf(f, ",\n  \"generator\": \"sidewind %s\",\n  \"units\": {\"length\": \"mm\", \"mass\": \"g\"},\n",
            sw_version());
    fprintf(f, "  \"tolerance_mm\": %.6g,\n  \"angle_deg\": %.6g,\n  \"format\": \"%s\",\n", o->tolerance_mm,
            o->angle_deg, format_names[o->format]);
    fprintf(f, "  \"material_density_g_per_cm3\": %.6g,\n  \"shell_count\": %d,\n", d->density * 1e-3, g->shell_count);
    fprintf(f, "  \"parts\": [\n");
    for (int i = 0; i < r->n_parts; i++) json_part(f, &r->parts[i], i == r->n_parts - 1);
    fprintf(f, "  ],\n");
    fprintf(f, "  \"mass_g\": {\"printed\": %.6g, \"motor\": %.6g, \"total\": %.6g},\n", r->printed_mass_g,
            r->motor_mass_g, r->total_mass_g);
    fprintf(f, "  \"bend\": {\"needed_deg\": %.4f, \"allowed_deg\": %.4f, \"rings_touch_deg\": %.4f, "
               "\"lug_layers_touch_deg\": %.4f, \"end_tilt_deg\": %.4f, \"end_allowed_deg\": %.4f, "
               "\"max_curvature_per_mm\": %.6g},\n",
            g->bend_needed_deg, g->bend_allowed_deg, g->bend_faces_deg, g->bend_layers_deg, g->end_tilt_deg,
            g->end_bend_allowed_deg, g->max_curvature_per_mm);
    fprintf(f, "  \"shell\": {\"pitch_mm\": %.6g, \"print_length_mm\": %.6g, \"outer_diameter_mm\": %.6g, "
               "\"slot_mm\": [%.6g, %.6g], \"web_mm\": %.6g, \"ring_length_mm\": {\"at_pins\": %.6g, \"at_sides\": "
               "%.6g}},\n",
            g->pitch_mm, g->shell_print_length_mm, 2 * g->outer_radius_mm, g->slot_long_mm, g->slot_narrow_mm,
            g->web_mm, g->ring_hinge_mm, g->ring_side_mm);
    fprintf(f, "  \"anchor_holes\": [");
    for (int i = 0; i < p->nholes; i++)
        fprintf(f, "%s{\"slope_deg\": %.6g, \"row\": %d, \"pin_line_mm\": %.6g}", i ? ", " : "",
                p->holes[i] * RAD2DEG, p->row[i], p->z_pl0 + p->row[i] * p->row_step);
    fprintf(f, "],\n");
    int N = g->shell_count;
    fprintf(f, "  \"hardware\": {\"shell_pins\": {\"count\": %d, \"diameter_mm\": %.6g, \"length_mm\": %.6g}, "
               "\"anchor_pins\": {\"count\": 4, \"diameter_mm\": %.6g, \"length_mm\": %.6g}, "
               "\"motor_screws\": {\"count\": %d, \"diameter_mm\": %.6g}}\n}\n",
            2 * (N - 1), d->pin_diameter * MMPM, p->R - p->Ri, d->pin_diameter * MMPM, p->R_a - p->Ri, p->screws,
            d->screw_diameter * MMPM);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad || rename(tmp, path) != 0) {
        remove(tmp);
        return sw__seterr(SW_ERR_IO, "cannot write %s: %s", path, strerror(errno));
    }
    return SW_OK;
}

int sw_parts_export(sw_export_result *out, const sw_design *d, const char *dir, const sw_parts_options *o)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_parts_export: out is NULL");
    memset(out, 0, sizeof *out);
    if (!d || !dir || !*dir) return sw__seterr(SW_ERR_INVALID, "sw_parts_export: NULL argument");
    sw_parts_options def = SW_PARTS_OPTIONS_INIT;
    if (!o) o = &def;
    double t0 = now_s();
    int st = sw_parts_options_validate(o);
    if (st) return st;
    pgeo p;
    st = geo_derive(&p, d);
    out->geometry = p.g;
    if (st) return st;
    if ((st = sw__mkdir_p(dir))) return st;
    char path[4200];
    snprintf(path, sizeof path, "%s/parts.json", dir);
    if (remove(path) != 0 && errno != ENOENT) return sw__seterr(SW_ERR_IO, "cannot remove the old %s: %s", path, strerror(errno));
    /* the rod first: it is the largest */
    job jobs[4];
    memset(jobs, 0, sizeof jobs);
    jobs[0].kind = SW_PART_ROD;
    jobs[1].kind = SW_PART_HEAD_ANCHOR;
    jobs[2].kind = SW_PART_TAIL_ANCHOR;
    jobs[3].kind = SW_PART_SHELL;
    const char *ext = format_exts[o->format];
    int nth = omp_get_max_threads() < 4 ? omp_get_max_threads() : 4;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
    for (int i = 0; i < 4; i++) {
        job *jb = &jobs[i];
        double ts = now_s();
        if (cancelled(o)) {
            jb->st = sw__seterr(SW_ERR_IO, "interrupted");
        } else {
            jb->st = build_checked(&p, jb->kind, o, 1, &jb->mesh, &jb->chk);
            if (!jb->st && cancelled(o)) jb->st = sw__seterr(SW_ERR_IO, "interrupted");
            if (!jb->st) {
                char fp[4200];
                snprintf(fp, sizeof fp, "%s/%s%s", dir, kind_names[jb->kind], ext);
                jb->st = sw_part_mesh_write(&jb->mesh, fp, o->format);
                jb->written = !jb->st;
            }
        }
        if (jb->st) snprintf(jb->err, sizeof jb->err, "%s", sw_errmsg());
        jb->sec = now_s() - ts;
    }
    if (cancelled(o)) {
        st = interrupted_msg(jobs, 4, dir, ext);
        goto done;
    }
    for (int i = 0; i < 4; i++)
        if (jobs[i].st) {
            st = sw__seterr(jobs[i].st, "%s", jobs[i].err);
            goto done;
        }
    static const int order[4] = {0, 3, 1, 2}; /* manifest order: rod, shell, head, tail */
    int N = p.g.shell_count;
    for (int k = 0; k < 4; k++) {
        const job *jb = &jobs[order[k]];
        char file[64];
        snprintf(file, sizeof file, "%s%s", kind_names[jb->kind], ext);
        fill_info(&out->parts[out->n_parts++], kind_names[jb->kind], file, o, jb->kind == SW_PART_SHELL ? N : 1,
                  &jb->mesh, &jb->chk, &p, jb->sec);
        out->printed_mass_g += out->parts[out->n_parts - 1].mass_g * out->parts[out->n_parts - 1].count;
    }
    if (o->bed_mm[0] > 0) {
        sw_part_mesh plates[SW_PARTS_MAX];
        int np = 0;
        memset(plates, 0, sizeof plates);
        if ((st = make_plates(&p, &jobs[3].mesh, o, N, plates, &np, SW_PARTS_MAX - 4))) goto done;
        for (int k = 0; k < np && !st; k++) {
            double ts = now_s();
            sw_mesh_checks c;
            if (cancelled(o)) st = sw__seterr(SW_ERR_IO, "interrupted");
            if (!st) st = sw_part_mesh_check(&c, &plates[k]);
            if (!st && !c.ok)
                st = sw__seterr(SW_ERR_INTERNAL, "shell plate %d fails its check (%s)", k + 1, check_failure(&c));
            char name[32], file[64], fp[4200];
            snprintf(name, sizeof name, "shell_plate_%d", k + 1);
            snprintf(file, sizeof file, "%s%s", name, ext);
            snprintf(fp, sizeof fp, "%s/%s", dir, file);
            if (!st) st = sw_part_mesh_write(&plates[k], fp, o->format);
            if (!st) {
                sw_part_info *pi = &out->parts[out->n_parts++];
                fill_info(pi, name, file, o, 1, &plates[k], &c, &p, now_s() - ts);
                pi->is_plate = 1;
            }
        }
        for (int k = 0; k < np; k++) sw_part_mesh_free(&plates[k]);
        if (st) goto done;
    }
    out->motor_mass_g = p.motor_mass_g;
    out->total_mass_g = out->printed_mass_g + out->motor_mass_g;
    if (cancelled(o)) {
        st = interrupted_msg(jobs, 4, dir, ext);
        goto done;
    }
    out->seconds = now_s() - t0;
    st = write_manifest(dir, d, o, &p, out);
done:
    for (int i = 0; i < 4; i++) sw_part_mesh_free(&jobs[i].mesh);
    out->seconds = now_s() - t0;
    return st;
}

int sw_parts_mass(const sw_design *d, double *out_kg)
{
    if (!d || !out_kg) return sw__seterr(SW_ERR_INVALID, "sw_parts_mass: NULL argument");
    *out_kg = NAN;
    pgeo p;
    int st = geo_derive(&p, d);
    if (st) return st;
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.tolerance_mm = 0.02; /* volumes 0.1 % below the exact solids (inscribed facets), twice as fast */
    double vol[4] = {0, 0, 0, 0};
    int sts[4] = {0, 0, 0, 0};
    char err[4][512];
    int nth = omp_get_max_threads() < 4 ? omp_get_max_threads() : 4;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
    for (int i = 0; i < 4; i++) {
        sw_part_mesh m;
        sts[i] = build_checked(&p, (sw_part_kind)i, &o, 0, &m, NULL);
        if (sts[i]) snprintf(err[i], sizeof err[i], "%s", sw_errmsg());
        else vol[i] = sw_part_mesh_volume(&m);
        sw_part_mesh_free(&m);
    }
    for (int i = 0; i < 4; i++)
        if (sts[i]) return sw__seterr(sts[i], "%s", err[i]);
    double v = vol[SW_PART_ROD] + p.g.shell_count * vol[SW_PART_SHELL] + vol[SW_PART_HEAD_ANCHOR] +
               vol[SW_PART_TAIL_ANCHOR];
    *out_kg = v * p.density_g_mm3 * 1e-3 + d->motor_mass;
    return SW_OK;
}
