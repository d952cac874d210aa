/* Tessellation of the parts (src/parts/internal.h, "Tessellation"): the
 * mesh builder the parts are assembled in, the segment counts that keep
 * every curved surface within the chord tolerance and the angular limit,
 * 2D outlines (arcs, cleaning, ear clipping) and the closed primitives the
 * construction combines (prisms of outlines, tubes and cylinders).  A file
 * of its own: it knows nothing of the parts, only of meshes and outlines,
 * and build.c reads as the parts' shapes with these below it. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "parts/internal.h"

/* ------------------------------------------------------------------ */
/* mesh builder                                                        */

void mb_free(mb *m)
{
    free(m->v);
    free(m->t);
    memset(m, 0, sizeof *m);
}

uint32_t mb_v(mb *m, const frame *f, double u, double v, double w)
{
    if (m->nv == m->cv) {
        size_t c = m->cv ? 2 * m->cv : 256;
        double *p = sw__realloc(m->v, 3 * c * sizeof *p);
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

void mb_t(mb *m, uint32_t a, uint32_t b, uint32_t c)
{
    if (m->oom) return;
    if (m->nt == m->ct) {
        size_t n = m->ct ? 2 * m->ct : 256;
        uint32_t *p = sw__realloc(m->t, 3 * n * sizeof *p);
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
void mb_append(mb *dst, const mb *src)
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

/* Segments for an arc of angle `arc` on radius r with `frac` of the tolerance. */
int tess_segs(const tess *ts, double r, double arc, double frac)
{
    double tol = ts->tol * frac, h;
    if (!(r > 0)) return 1;
    h = tol >= r ? SW_PI : 2.0 * acos(1.0 - tol / r);
    if (h > ts->amax) h = ts->amax;
    int n = (int)ceil(arc / h - 1e-9);
    return n < 1 ? 1 : n;
}

int tess_circle_segs(const tess *ts, double r)
{
    int n = tess_segs(ts, r, 2.0 * SW_PI, 1.0);
    if (n < 8) n = 8;
    return (n + 3) / 4 * 4;
}

/* ---- 2D polygons ---- */

void pl_add(poly *q, double x, double y)
{
    if (q->n == q->cap) {
        int c = q->cap ? 2 * q->cap : 64;
        double *p = sw__realloc(q->p, 2 * (size_t)c * sizeof *p);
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

void pl_free(poly *q)
{
    free(q->p);
    memset(q, 0, sizeof *q);
}

/* Arc of centre (cx, cy), radius r from angle a0 to a1 (either direction),
 * both ends included unless skip_first / skip_last. */
void pl_arc(poly *q, const tess *ts, double cx, double cy, double r, double a0, double a1, int skip_first,
            int skip_last)
{
    /* odd: no node on the arc's axis of symmetry, where the full circles
     * of other operands have theirs (general position) */
    int n = tess_segs(ts, r, fabs(a1 - a0), 1.0) | 1;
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

/* Ear clipping of a simple counter-clockwise polygon into n - 2 triangles
 * (indices into the polygon).  -1 if no ear is found (not simple). */
static int earclip(const poly *q, int *tri)
{
    int n = q->n, m = n, k = 0;
    int *idx = sw__malloc((size_t)n * sizeof *idx);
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
int prim_prism(mb *m, poly *q, double w0, double w1, const frame *f, const char *what)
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
    int *tri = sw__malloc(3 * (size_t)(n - 2) * sizeof *tri);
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
int prim_tube(mb *m, double ri, double ro, double w0, double w1, int n, double phase, const frame *f,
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

