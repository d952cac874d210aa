/* Construction of the printable parts (src/parts/internal.h; docs/parts.md
 * explains every part): the rod, the shell and the two anchors built from
 * the tessellated primitives of tess.c in the frames the derived geometry
 * (geometry.c) describes, combined with CGAL Booleans (cgal/), then
 * translated onto the bed, rounded as the files hold them and checked, with
 * retries at other node offsets.  A file of its own: this is the parts'
 * shapes, between the numbers that size them and the files that hold them. */
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "parts/cgal/parts_cgal.h"
#include "parts/internal.h"

#define MAX_TRIANGLES ((size_t)20000000)

/* ------------------------------------------------------------------ */
/* CGAL glue                                                           */

static int cg_new(sw__cgm **out, mb *m, const char *what)
{
    if (m->oom) return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", what);
    int st = sw__cgm_new(out, m->v, m->nv, m->t, m->nt, what);
    mb_free(m);
    return st;
}

/* The cancel flag of the part this thread is building (sw_parts_options;
 * set by build_retry): every Boolean operation reads it at each of its
 * steps.  Per thread, because export builds its parts on several. */
static _Thread_local const volatile sig_atomic_t *build_cancel;

/* a := a op b, b consumed */
static int cg_op(sw__cgm *a, mb *b, int op, const char *what)
{
    sw__cgm *bm = NULL;
    int st = cg_new(&bm, b, what);
    if (!st) st = sw__cgm_boolean(a, bm, op, what, build_cancel);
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
    return prim_tube(m, 0, r, w0, w1, tess_circle_segs(ts, r), phase + ts->phase, f, what);
}

/* Body shell, in the pin frame (rear pins at z = 0, front pins at z = pitch). */
static int build_shell(const pgeo *p, const tess *ts, mb *out)
{
    const char *what = "shell";
    frame id = fr(0, 0, 0, X_, Y_);
    double P = p->h.pitch, Rp = p->h.R + 1;
    mb T = {0}, K = {0}, C = {0}, W = {0}, H = {0};
    poly k = {0};
    sw__cgm *cg = NULL;
    int st = prim_tube(&T, p->h.Ri, p->h.R, -p->h.r_l - 1, P + p->h.r_l + 1, tess_circle_segs(ts, p->h.R), 0, &id,
                       what);
    if (st) goto done;
    /* the ring band between its two V-shaped faces, and the four lugs at
     * +-y, as one outline in (x, z) extruded along y */
    pl_add(&k, Rp, sw__hood_qf(&p->h, Rp));
    pl_add(&k, Rp, P - sw__hood_qf(&p->h, Rp));
    pl_add(&k, p->h.r_l, P - sw__hood_qf(&p->h, p->h.r_l));
    pl_add(&k, p->h.r_l, P);
    pl_arc(&k, ts, 0, P, p->h.r_l, 0, SW_PI, 1, 1);
    pl_add(&k, -p->h.r_l, P);
    pl_add(&k, -p->h.r_l, P - sw__hood_qf(&p->h, p->h.r_l));
    pl_add(&k, -Rp, P - sw__hood_qf(&p->h, Rp));
    pl_add(&k, -Rp, sw__hood_qf(&p->h, Rp));
    pl_add(&k, -p->h.r_l, sw__hood_qf(&p->h, p->h.r_l));
    pl_add(&k, -p->h.r_l, 0);
    pl_arc(&k, ts, 0, 0, p->h.r_l, SW_PI, 2 * SW_PI, 1, 1);
    pl_add(&k, p->h.r_l, 0);
    pl_add(&k, p->h.r_l, sw__hood_qf(&p->h, p->h.r_l));
    frame fk = fr(0, 0, 0, X_, Z_);
    if ((st = prim_prism(&K, &k, -Rp, Rp, &fk, what))) goto done;
    if ((st = cg_new(&cg, &T, what))) goto done;
    if ((st = cg_op(cg, &K, SW__CGM_INTERSECTION, "shell: ring and lugs"))) goto done;
    /* lug layers: the front lugs keep the outer layer, the rear lugs the
     * inner one; the cuts stand EPS_STEP off the ring's faces */
    double w = p->h.r_l + 0.4;
    for (int side = 0; side < 2; side++) {
        frame fs = side ? fr(0, 0, 0, MX_, MY_) : id;
        poly a = {0}, b = {0};
        strip_outline(&a, ts, p->h.Ri - 0.6, p->r_split + 0.5 * p->h.c, w);
        strip_outline(&b, ts, p->r_split - 0.5 * p->h.c, p->h.R + 0.6, w);
        st = prim_prism(&C, &a, P - p->h.q_h + EPS_STEP, P + p->h.r_l + 1, &fs, what);
        if (!st) st = prim_prism(&C, &b, -p->h.r_l - 1, p->h.q_h - EPS_STEP, &fs, what);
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
        st = cylinder(&H, ts, p->h.hole_r, p->h.Ri - 0.7, p->h.R + 0.6, 0.25, &fh, what);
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
    apt *pts = sw__malloc((size_t)cap * sizeof *pts);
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

/* The hole labels (label.c) as prisms from outside the rear face (z = -1)
 * to their depth, into the holes' operand: they stand clear of every hole
 * (anchor.label_room), so its components stay disjoint. */
static int anchor_labels(const pgeo *p, int tail, mb *H, const char *what)
{
    label_stroke *ls = sw__malloc(LABEL_MAX_STROKES * sizeof *ls);
    if (!ls) return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", what);
    int n = label_strokes(p, tail, ls, LABEL_MAX_STROKES), st = SW_OK;
    if (n > LABEL_MAX_STROKES) st = sw__seterr(SW_ERR_INTERNAL, "%s: %d label strokes", what, n);
    frame id = fr(0, 0, 0, X_, Y_);
    for (int i = 0; i < n && !st; i++) {
        poly q = {0};
        for (int j = 0; j < ls[i].n; j++) pl_add(&q, ls[i].x[j], ls[i].y[j]);
        st = prim_prism(H, &q, -1, label_depth(p), &id, what);
        pl_free(&q);
    }
    free(ls);
    return st;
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
    double rd = p->h.R_a - EPS_STEP;
    int nd = tess_circle_segs(ts, rd);
    for (int j = 0; j < nd; j++) {
        double a = 2 * SW_PI * (j + 0.5 + ts->phase) / nd;
        pl_add(&disc, rd * cos(a), rd * sin(a));
    }
    if (p->has_foot) {
        double hw = 0.5 * p->foot_w;
        pl_add(&rect, -hw, -p->foot_b);
        pl_add(&rect, hw, -p->foot_b);
        pl_add(&rect, hw, p->h.R);
        pl_add(&rect, -hw, p->h.R);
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
    if ((st = prim_tube(&Rg, p->h.Ri_a, p->h.R_a, p->t_p - 0.5, p->h.La, tess_circle_segs(ts, p->h.R_a), 0, &id,
                        what)))
        goto done;
    double sg = tail ? -1 : 1, a0 = 0.5 * SW_PI + sg * p->h.holes[0];
    double a1 = 0.5 * SW_PI + sg * p->h.holes[p->h.nholes - 1];
    double lo = fmin(a0, a1) - p->h.hood_margin, hi = fmax(a0, a1) + p->h.hood_margin;
    for (int side = 0; side < 2 && !st; side++) {
        poly q = {0};
        sector_outline(&q, ts, p->h.R_hin, p->h.R_a - EPS_STEP, lo + side * SW_PI, hi + side * SW_PI);
        st = prim_prism(&PH, &q, p->h.La - 0.5, p->z_pl0 + p->h.hood_end, &id, what);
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
    for (int i = 0; i < p->h.nholes && !st; i++)
        for (int side = 0; side < 2 && !st; side++) {
            double a = 0.5 * SW_PI + sg * p->h.holes[i] + side * SW_PI;
            double u[3] = {sin(a), -cos(a), 0};
            frame fp = fr(0, 0, p->z_pl0 + p->h.row[i] * p->h.row_step, Z_, u);
            st = cylinder(&H, ts, p->h.hole_r, p->h.R_hin - 0.5, p->h.R_a + 0.6, 0.25, &fp, what);
        }
    if (st) goto done;
    if (p->labels && (st = anchor_labels(p, tail, &H, what))) goto done;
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
    int na = tess_segs(ts, r, 2 * SW_PI, 0.6);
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
            for (int j = 0; j < 6; j++)
                pl_add(&q, rc * cos(SW_PI / 6 + j * SW_PI / 3), rc * sin(SW_PI / 6 + j * SW_PI / 3));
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

/* The helix's centre line, tangent and normal at arc length s (SPEC §2 at
 * t = 0, as helix_tube draws it). */
static void helix_at(const pgeo *p, double s, double C[3], double T[3], double N[3])
{
    double ca = cos(p->alpha), sa = sin(p->alpha), c = cos(p->k * s), sn = sin(p->k * s);
    C[0] = s * sa, C[1] = p->A * c, C[2] = p->A * sn;
    T[0] = sa, T[1] = -ca * sn, T[2] = ca * c;
    N[0] = 0, N[1] = -c, N[2] = -sn;
}

/* Segment seg (1..nseg) of the split rod: the whole rod less, at each of
 * its joints, the other segment's side.  At joint i (frame u along the
 * tangent, v along the normal, w the binormal, at the joint's middle) the
 * segment before it keeps {u < -lap/2} and the lap's half v < 0, the
 * segment after it the rest: the two are complements, so that together
 * they are the rod less the two pin holes through the lap (at u = +-lap/4,
 * along v).  Far from the joint the cut is the plane x = x_c +- cut_e. */
static int build_rod_segment(const pgeo *p, const tess *ts, int seg, mb *out)
{
    const char *what = "rod segment";
    mb R = {0}, X = {0};
    sw__cgm *cg = NULL;
    int st = build_rod(p, ts, 1, &R);
    if (st) return st;
    if ((st = cg_new(&cg, &R, what))) goto done;
    double big = 2 * (p->A + p->r + p->hub_r) + 20, xlo = -p->hub_len - 20, xhi = p->X + p->journal_len + 20;
    for (int j = seg - 1; j <= seg; j++) {
        if (j < 1 || j >= p->nseg) continue;
        int after = j == seg - 1; /* this segment lies after joint j */
        double C[3], T[3], N[3], sa = sin(p->alpha);
        helix_at(p, p->cut_s[j], C, T, N);
        double xc = C[0], l2 = 0.5 * p->lap, U = p->box_u, M = p->box_m;
        /* the far side: the half-space beyond x_c +- cut_e, a box */
        {
            poly q = {0};
            double xa = after ? xlo : xc + p->cut_e, xb = after ? xc - p->cut_e : xhi;
            pl_add(&q, xa, -big);
            pl_add(&q, xb, -big);
            pl_add(&q, xb, big);
            pl_add(&q, xa, big);
            frame fz = fr(0, 0, 0, X_, Y_);
            st = prim_prism(&X, &q, -big, big, &fz, what);
            pl_free(&q);
            if (st) goto done;
            if ((st = cg_op(cg, &X, SW__CGM_DIFFERENCE, "rod segment: far side"))) goto done;
        }
        /* the near side: an L in (u, v) across w in [-M, M] */
        {
            poly q = {0};
            double g = after ? -1 : 1; /* the segment after: the L turned by 180 deg */
            pl_add(&q, g * -l2, 0);
            pl_add(&q, g * l2, 0);
            pl_add(&q, g * l2, g * -M);
            pl_add(&q, g * U, g * -M);
            pl_add(&q, g * U, g * M);
            pl_add(&q, g * -l2, g * M);
            frame fl = fr(C[0], C[1], C[2], T, N);
            st = prim_prism(&X, &q, -M, M, &fl, what);
            pl_free(&q);
            if (st) goto done;
            if ((st = cg_op(cg, &X, SW__CGM_DIFFERENCE, "rod segment: lap"))) goto done;
        }
        /* the two pin holes along v */
        for (int k = -1; k <= 1 && !st; k += 2) {
            double B[3];
            sw__cross3(T, N, B);
            frame fp = fr(C[0] + k * 0.25 * p->lap * T[0], C[1] + k * 0.25 * p->lap * T[1],
                          C[2] + k * 0.25 * p->lap * T[2], T, B); /* axis T x B = -N */
            st = cylinder(&X, ts, p->pin_r, -M, M, 0.3, &fp, what);
        }
        if (st) goto done;
        if ((st = cg_op(cg, &X, SW__CGM_DIFFERENCE, "rod segment: pin holes"))) goto done;
        (void)sa;
    }
    st = cg_out(cg, out);
done:
    mb_free(&R);
    mb_free(&X);
    sw__cgm_free(cg);
    return st;
}

double bed_room_points(const double *xy, size_t n, size_t stride, double bx, double by, double *turn_deg)
{
    double best = -INFINITY, best_a = 0, room0 = -INFINITY, room90 = -INFINITY;
    for (int i = 0; i <= 360; i++) {
        double a = i * (0.25 * SW_DEG), c = cos(a), sn = sin(a);
        double lo[2] = {DBL_MAX, DBL_MAX}, hi[2] = {-DBL_MAX, -DBL_MAX};
        for (size_t j = 0; j < n; j++) {
            double x = xy[j * stride], y = xy[j * stride + 1];
            double u = c * x - sn * y, v = sn * x + c * y;
            lo[0] = fmin(lo[0], u), hi[0] = fmax(hi[0], u);
            lo[1] = fmin(lo[1], v), hi[1] = fmax(hi[1], v);
        }
        double room = fmin(bx - (hi[0] - lo[0]), by - (hi[1] - lo[1]));
        if (room > best + 1e-9) best = room, best_a = i * 0.25;
        if (i == 0) room0 = room;
        if (i == 360) room90 = room;
    }
    /* turned only when it must be: unturned, or by 90 deg, if it fits so */
    if (turn_deg) *turn_deg = room0 >= 0 ? 0 : room90 >= 0 ? 90 : best_a;
    return best;
}

/* ------------------------------------------------------------------ */
/* build, round, check                                                 */

int sw_part_mesh_check(sw_mesh_checks *out, const sw_part_mesh *m)
{
    if (!out || !m) return sw__seterr(SW_ERR_INVALID, "sw_part_mesh_check: NULL argument");
    return sw__cgal_check(out, m->xyz_mm, m->n_vert, m->tri, m->n_tri);
}

/* What the files hold of a coordinate: a float (sidewind's own 3MF writer
 * prints floats exactly, 9 significant digits). */
double file_value(double x, sw_part_format f)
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

const char *check_failure(const sw_mesh_checks *c)
{
    if (!c->manifold) return "not an oriented 2-manifold";
    if (!c->closed) return "not closed";
    if (c->self_intersecting) return "self-intersecting";
    if (c->degenerate_faces) return "degenerate faces";
    if (!c->outward) return "not outward-oriented";
    return "no positive volume";
}

static int build_once(const pgeo *p, sw_part_kind kind, int seg, const tess *ts, int rod_ends, sw_part_format f,
                      sw_part_mesh *out)
{
    mb m = {0};
    int st;
    double t[3] = {0, 0, 0};
    if (seg > 0) { /* a rod segment: from x = 0, on z = 0 */
        st = build_rod_segment(p, ts, seg, &m);
        for (size_t i = 0; !st && i < m.nv; i++) {
            t[0] = i ? fmax(t[0], -m.v[3 * i]) : -m.v[0];
            t[2] = i ? fmax(t[2], -m.v[3 * i + 2]) : -m.v[2];
        }
        if (!st) st = finish(&m, t, f, out);
        mb_free(&m);
        return st;
    }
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
 * with other node offsets.  seg > 0: that segment of the split rod. */
static int build_retry(const pgeo *p, sw_part_kind kind, int seg, const sw_parts_options *o, int check,
                       sw_part_mesh *out, sw_mesh_checks *chk)
{
    memset(out, 0, sizeof *out);
    sw_mesh_checks c = {0};
    int st = SW_OK;
    for (int attempt = 0; attempt < 3; attempt++) {
        tess ts = {o->tolerance_mm, o->angle_deg * SW_DEG, 0.2371 * attempt};
        sw_part_mesh m;
        build_cancel = o->cancel;
        st = build_once(p, kind, seg, &ts, o->rod_ends, o->format, &m);
        build_cancel = NULL;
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
                      "%s%s: the mesh fails its check (%s: manifold %d, closed %d, self-intersecting %d, %d degenerate "
                      "faces, outward %d, volume %.6g mm^3)",
                      part_kind_names[kind], seg > 0 ? " segment" : "", check_failure(&c), c.manifold, c.closed,
                      c.self_intersecting, c.degenerate_faces, c.outward, c.volume_mm3);
}

int build_checked(const pgeo *p, sw_part_kind kind, const sw_parts_options *o, int check, sw_part_mesh *out,
                  sw_mesh_checks *chk)
{
    return build_retry(p, kind, 0, o, check, out, chk);
}

int build_checked_segment(const pgeo *p, int seg, const sw_parts_options *o, int check, sw_part_mesh *out,
                          sw_mesh_checks *chk)
{
    if (seg < 1 || seg > p->nseg) return sw__seterr(SW_ERR_INVALID, "rod segment %d of %d", seg, p->nseg);
    return build_retry(p, SW_PART_ROD, seg, o, check, out, chk);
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
    if ((st = geo_derive(&p, d, 0))) return st;
    return build_checked(&p, kind, o, 1, out, NULL);
}

