/* The printed joints and the anchors' pin hood (model/hood.h; docs/parts.md
 * "The anchors"): the formulas that size the anchor ring over the hood,
 * shared by the evaluator (the ring's radius, src/model/anchor.c) and the
 * parts module (src/parts/geometry.c, which checks between the steps).  A
 * file of its own so that the force model gets the printed radius without
 * depending on the parts module: parts depends on the model, never the
 * other way.  Every operation here is the parts geometry's, in its order:
 * the radius the evaluator uses is bit for bit the one that is printed. */
#include <float.h>
#include <math.h>
#include <string.h>

#include "model/hood.h"
#include "base/internal.h"
#include "sidewind/design.h"

#define MMPM 1e3 /* mm per m */

void sw__hood_init(sw__hood *h, const sw_design *d)
{
    memset(h, 0, sizeof *h);
    h->R = 0.5 * d->shell_diameter * MMPM;
    h->Ri = h->R - d->shell_wall * MMPM;
    h->c = d->clearance * MMPM;
    h->pitch = d->shell_length * MMPM;
    h->lug_wall = d->lug_wall * MMPM;
    h->hole_r = 0.5 * (d->pin_diameter * MMPM + h->c);
    h->r_l = h->hole_r + h->lug_wall;
    h->q_h = h->r_l + h->c;
    h->wall = h->R - h->Ri;
    h->side = d->shell_side_length * MMPM;
    h->q_s = 0.5 * (h->pitch - h->side);
    h->s = (h->q_s - h->q_h) / h->R;
    h->tilt = SW_PI / 2 - d->helix_angle;
    h->La = d->anchor_length * MMPM;
    h->Ri_a = h->Ri; /* until the hood is sized */
    h->row_step = 2 * h->hole_r + h->lug_wall;
    h->nholes = d->n_slope_holes;
    for (int i = 0; i < h->nholes; i++) h->holes[i] = d->slope_holes[i];
    h->span = h->holes[h->nholes - 1] - h->holes[0];
    h->hood_margin = (h->r_l + 0.5) / h->R; /* angular room for a hole's lug */
}

double sw__hood_qf(const sw__hood *h, double x) { return h->q_h + h->s * fabs(x); }

static void cp_rot(const sw__jpoly *a, double b, sw__jpoly *out)
{
    double c = cos(b), s = sin(b);
    out->n = a->n;
    for (int i = 0; i < a->n; i++) {
        out->x[i] = a->x[i] * c + a->z[i] * s;
        out->z[i] = -a->x[i] * s + a->z[i] * c;
    }
}

/* Separating axis test of two convex polygons: 1 if their interiors overlap. */
static int cp_overlap(const sw__jpoly *a, const sw__jpoly *b)
{
    const sw__jpoly *P[2] = {a, b};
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

static double bend_limit(const sw__jpoly *fixed, const sw__jpoly *moving);

/* The search depends on the two polygons alone (tens of microseconds): the
 * last few inputs and results are kept per thread, so that the parts
 * geometry, the margins and the mass of one design search once.  The
 * polygons are compared in full (every vertex, unused ones zeroed). */
#define BEND_CACHE 4
typedef struct {
    int valid;
    sw__jpoly f, m;
    double out;
} bend_entry;

static void jpoly_canon(sw__jpoly *o, const sw__jpoly *a)
{
    memset(o, 0, sizeof *o);
    o->n = a->n;
    for (int i = 0; i < a->n && i < 8; i++) o->x[i] = a->x[i], o->z[i] = a->z[i];
}

double sw__hood_bend_limit(const sw__jpoly *fixed, const sw__jpoly *moving)
{
    static _Thread_local bend_entry c[BEND_CACHE];
    static _Thread_local int next;
    sw__jpoly f, m;
    jpoly_canon(&f, fixed);
    jpoly_canon(&m, moving);
    for (int i = 0; i < BEND_CACHE; i++)
        if (c[i].valid && !memcmp(&c[i].f, &f, sizeof f) && !memcmp(&c[i].m, &m, sizeof m)) return c[i].out;
    double out = bend_limit(&f, &m);
    bend_entry *e = &c[next];
    next = (next + 1) % BEND_CACHE;
    e->f = f;
    e->m = m;
    e->out = out;
    e->valid = 1;
    return out;
}

static double bend_limit(const sw__jpoly *fixed, const sw__jpoly *moving)
{
    double best = SW_PI / 2;
    for (int sg = -1; sg <= 1; sg += 2) {
        double lo = 0, hi = -1, step = 0.25 * SW_DEG;
        sw__jpoly r;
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

void sw__hood_ring_section(const sw__hood *h, int rear, sw__jpoly *o)
{
    double R = h->R, P = h->pitch;
    double xs[6] = {-R, 0, R, R, 0, -R};
    double zs[6] = {sw__hood_qf(h, R), h->q_h, sw__hood_qf(h, R), P - sw__hood_qf(h, R), P - h->q_h,
                    P - sw__hood_qf(h, R)};
    o->n = 6;
    for (int i = 0; i < 6; i++) {
        o->x[i] = xs[i];
        o->z[i] = rear ? zs[i] : zs[i] - P;
    }
}

double sw__hood_end_bend(const sw__hood *h, double q_a)
{
    sw__jpoly anchor = {{-h->R_a, h->R_a, h->R_a, -h->R_a}, {-q_a - h->La, -q_a - h->La, -q_a, -q_a}, 4}, shell;
    sw__hood_ring_section(h, 1, &shell);
    return sw__hood_bend_limit(&anchor, &shell);
}

/* The anchor's face stands back from the first row of pins as far as the
 * end shells' tilt needs (SAT in the joint plane), 2 deg to spare. */
/* sw__hood_face and sw__hood_size search (the second for milliseconds) and
 * depend on *h alone: each keeps the last input and output per thread, so
 * that the force model's ring radius, the parts geometry and the
 * buildability margins of one design search once. */
typedef struct hood_cache {
    int valid;
    sw__hood in, out;
} hood_cache;

static int hood_cached(hood_cache *c, sw__hood *h)
{
    if (!c->valid || memcmp(&c->in, h, sizeof *h) != 0) return 0;
    *h = c->out;
    return 1;
}

static void hood_keep(hood_cache *c, const sw__hood *in, const sw__hood *out)
{
    c->in = *in;
    c->out = *out;
    c->valid = 1;
}

static void hood_face(sw__hood *h);
static void hood_size(sw__hood *h);

void sw__hood_face(sw__hood *h)
{
    static _Thread_local hood_cache c;
    sw__hood in = *h;
    if (hood_cached(&c, h)) return;
    hood_face(h);
    hood_keep(&c, &in, h);
}

void sw__hood_size(sw__hood *h)
{
    static _Thread_local hood_cache c;
    sw__hood in = *h;
    if (hood_cached(&c, h)) return;
    hood_size(h);
    hood_keep(&c, &in, h);
}

static void hood_face(sw__hood *h)
{
    h->R_hin = h->R + h->c;
    h->R_a = h->R_hin + h->wall;
    double qa = h->q_h, eb = 0;
    for (; qa <= 3 * h->pitch + 1e-9; qa += 0.1) {
        eb = sw__hood_end_bend(h, qa);
        if (eb >= h->tilt + 2 * SW_DEG) break;
    }
    h->face_bend = eb;
    h->q_a = qa;
}

/* Largest radius the end shell's outer surface reaches under the hood of an
 * anchor while it tilts up to h->tilt either way (the hood spans the slope
 * holes' angles +- the margin about the pin axis, from the anchor's face to
 * hood_end beyond the first row of pins). */
static double hood_clearance_radius(const sw__hood *h, double span)
{
    double R = h->R, best = R;
    double lim = span + h->hood_margin;
    for (double b = -h->tilt; b <= h->tilt + 1e-12; b += 0.5 * SW_DEG) {
        double cb = cos(b), sb = sin(b);
        for (double x = -R; x <= R + 1e-12; x += 0.25) {
            double y = sqrt(fmax(0.0, R * R - x * x));
            const double z_end = h->pitch - sw__hood_qf(h, x) + 1e-12;
            for (double z = sw__hood_qf(h, x); z <= z_end; z += 0.25) {
                double xr = x * cb + z * sb, zr = -x * sb + z * cb;
                if (zr > h->hood_end || zr < -h->q_a) continue;
                /* a point that cannot raise best (its radius below best by
                 * far more than rounding) is skipped before the atan2: the
                 * same points raise best, in the same order */
                if (xr * xr + y * y < best * best * (1.0 - 1e-12)) continue;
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
static void hole_rows(sw__hood *h)
{
    double rm = 0.5 * (h->R_hin + h->R_a), need = 2 * h->hole_r + h->lug_wall;
    h->rows = 0;
    for (int i = 0; i < h->nholes; i++) {
        int r = 0;
        for (;; r++) {
            int ok = 1;
            for (int j = 0; j < i && ok; j++)
                if (h->row[j] == r) {
                    double d = 2 * rm * sin(0.5 * fabs(h->holes[i] - h->holes[j]));
                    if (d < need) ok = 0;
                }
            if (ok) break;
        }
        h->row[i] = r;
        if (r + 1 > h->rows) h->rows = r + 1;
    }
}

static void hood_size(sw__hood *h)
{
    for (int it = 0; it < 3; it++) {
        hole_rows(h);
        h->hood_end = (h->rows - 1) * h->row_step + h->r_l;
        double rr = hood_clearance_radius(h, h->span);
        double rh = fmax(h->R + h->c, rr + h->c);
        if (rh <= h->R_hin + 1e-9 && it > 0) break;
        h->R_hin = fmax(h->R_hin, rh);
        h->R_a = h->R_hin + h->wall;
    }
    /* the anchor ring carries the hood: its wall is the hood's and 1 mm more
     * inwards (no shared surface); the hub turns inside it */
    h->Ri_a = h->R_hin - 1.0;
}

double sw__hood_anchor_radius(const sw_design *d)
{
    if (sw_design_validate(d)) return 0.0;
    sw__hood h;
    sw__hood_init(&h, d);
    sw__hood_face(&h);
    sw__hood_size(&h);
    return h.R_a > 0 ? h.R_a * 1e-3 : 0.0;
}
