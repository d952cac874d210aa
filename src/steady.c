/* The cycle-averaged force on the robot and its steady state (SPEC §2, §4).
 *
 * Model choices (docs/model.md gives the reasons):
 * - Every quantity of the body tube depends on (s, t) only through the phase
 *   phi = 2 pi n s / L + omega t (the position along x does not enter the
 *   force), so the cycle average of the integral over s equals L times the
 *   average over phi.  The body is sampled at n_phi rings of uniform phase
 *   (midpoint rule); this is the SPEC's midpoint rule in omega t at each s.
 * - Each ring carries n_psi elements spread over its submerged arc only
 *   (the arc below the free surface is found in closed form), so elements
 *   are clipped at the surface exactly and the force is continuous in h.
 * - Elements are also clipped at the leading boundary n.v = 0 and at the
 *   rear/front switch of the dh correction, by linear interpolation between
 *   the element's edges, so the force is continuous in the state.
 * - Each anchor is its foot: a rectangular plate (SPEC §2) from the foot's
 *   lower edge to the top of the shells, translating with the body; a face
 *   of it has uniform stress, so one element per face is exact. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "internal.h"
#include "sidewind/drfm.h"
#include "sidewind/steady.h"

/* Most edges of one ring (n_psi + 1). */
#define SW_EDGE_MAX 1025

typedef struct ring {
    double g, t[3], u[3], om, kap, zc0, vw[3];
} ring;

typedef struct ctx {
    const sw_design *d;
    const sw_terrain *ter;
    sw_drfm_params P0;  /* full terrain */
    sw_drfm_params P;   /* current: lambda scaled by tau */
    double dh_k;        /* current: k scaled by tau */
    sw_dh_mode mode;
    double A, R, L, omega, mg, w_ring;
    double st, ct;
    double foot_w, foot_t, foot_b;
    int nphi, npsi;
    ring *rings;
    size_t cap, n;
    double *buf; /* 11 arrays of cap */
    double *nx, *ny, *nz, *vx, *vy, *vz, *dep, *area, *fx, *fy, *fz;
    int evals;
    double dfdh;        /* last slope dFz/dh seen by solve_h */
    double htol;        /* tolerance of the inner h solve, fraction of m g */
} ctx;

static void set_tau(ctx *c, double tau)
{
    c->P = c->P0;
    c->P.lambda_rho = c->P0.lambda_rho * tau;
    c->dh_k = c->ter->dh_k * tau;
}

static void ctx_free(ctx *c)
{
    free(c->rings);
    free(c->buf);
}

static int ctx_init(ctx *c, const sw_design *d, const sw_terrain *t, const sw_model_options *o)
{
    memset(c, 0, sizeof *c);
    if (o->n_phi < 4 || o->n_psi < 2 || o->n_psi > SW_EDGE_MAX - 1)
        return sw__seterr(SW_ERR_RANGE, "resolution n_phi = %d, n_psi = %d: need n_phi >= 4 and 2 <= n_psi <= %d",
                          o->n_phi, o->n_psi, SW_EDGE_MAX - 1);
    /* per ring at most n_psi + 4 elements (two arcs, rounded up), each
     * split at most once */
    size_t cap = 2 * (size_t)o->n_phi * ((size_t)o->n_psi + 4) + 16;
    if ((size_t)o->n_phi > SW_MAX_ELEMENTS || (size_t)o->n_psi > SW_MAX_ELEMENTS || cap > SW_MAX_ELEMENTS)
        return sw__seterr(SW_ERR_LIMIT,
                          "resolution n_phi = %d x n_psi = %d needs up to %.3g elements (%.3g GiB); the limit is %zu",
                          o->n_phi, o->n_psi, 2.0 * o->n_phi * o->n_psi,
                          2.0 * o->n_phi * o->n_psi * 11 * 8 / 1073741824.0, SW_MAX_ELEMENTS);
    c->d = d;
    c->ter = t;
    sw_drfm_params_init(&c->P0, t);
    c->mode = t->dh_mode;
    set_tau(c, 1.0);
    sw_derived dv;
    sw_design_derive(&dv, d);
    c->A = dv.amplitude;
    c->R = 0.5 * d->shell_diameter;
    c->L = d->rod_length;
    c->omega = dv.omega;
    c->mg = d->mass * SW_G;
    c->st = sin(d->slope);
    c->ct = cos(d->slope);
    c->foot_w = d->foot_width;
    c->foot_t = d->foot_thickness;
    c->foot_b = d->foot_below_axis;
    c->nphi = o->n_phi;
    c->npsi = o->n_psi;
    c->rings = malloc((size_t)c->nphi * sizeof *c->rings);
    c->buf = malloc(11 * cap * sizeof(double));
    if (!c->rings || !c->buf) {
        ctx_free(c);
        return sw__seterr(SW_ERR_NOMEM, "out of memory for %zu elements", cap);
    }
    c->cap = cap;
    double **arr[11] = {&c->nx, &c->ny, &c->nz, &c->vx, &c->vy, &c->vz,
                        &c->dep, &c->area, &c->fx, &c->fy, &c->fz};
    for (int i = 0; i < 11; i++) *arr[i] = c->buf + (size_t)i * cap;

    double sa = sin(d->helix_angle), ca = cos(d->helix_angle);
    double k = 2.0 * SW_PI * d->coils / c->L;
    double Aw = c->A * c->omega;
    for (int j = 0; j < c->nphi; j++) {
        ring *r = &c->rings[j];
        double ph = 2.0 * SW_PI * (j + 0.5) / c->nphi, sp = sin(ph), cp = cos(ph);
        double g = sqrt(sa * sa + ca * ca * sp * sp);
        double tx = sa / g, te = -ca * sp / g;
        r->g = g;
        /* tangent t = tx x + te e, e = (0, cos th, sin th) */
        r->t[0] = tx;
        r->t[1] = te * c->ct;
        r->t[2] = te * c->st;
        /* u = w x t = -te x + tx e, w = (0, -sin th, cos th) */
        r->u[0] = -te;
        r->u[1] = tx * c->ct;
        r->u[2] = tx * c->st;
        /* du/dt = om t: the shell turns with the tangent (SPEC §2) */
        r->om = c->omega * ca * sa * cp / (g * g);
        /* signed curvature about u: dA = R g (1 - kap R cos psi) ds dpsi */
        r->kap = -k * ca * sa * cp / (g * g * g);
        r->zc0 = c->A * c->st * cp;
        /* wave velocity of the axis: dp/dt = -A omega sin phi e */
        r->vw[0] = 0.0;
        r->vw[1] = -Aw * sp * c->ct;
        r->vw[2] = -Aw * sp * c->st;
    }
    /* weight of one ring: the integral over s is L times the phase mean */
    c->w_ring = c->L / c->nphi;
    c->htol = 1e-9;
    return SW_OK;
}

static void push(ctx *c, const double n[3], const double v[3], double depth, double area)
{
    size_t i = c->n++;
    c->nx[i] = n[0];
    c->ny[i] = n[1];
    c->nz[i] = n[2];
    c->vx[i] = v[0];
    c->vy[i] = v[1];
    c->vz[i] = v[2];
    c->dep[i] = depth;
    c->area[i] = area;
}

/* Shrink [lo, hi] to where the linear function with values a at t1 and b at
 * t1 + span is positive (empty: hi = lo).  Branch-free for vectorisation. */
static inline void clip_pos(double a, double b, double t1, double span, double *lo, double *hi)
{
    double den = a - b;
    double q = a / (den != 0.0 ? den : 1.0);
    double ts = t1 + (den != 0.0 ? q : 0.0) * span;
    int pa = a > 0.0, pb = b > 0.0;
    double l = *lo, h = *hi;
    l = ((!pa) & pb) ? (ts > l ? ts : l) : l;
    h = (pa & (!pb)) ? (ts < h ? ts : h) : h;
    h = ((!pa) & (!pb)) ? l : h;
    *lo = l;
    *hi = h;
}

/* Edge values of one ring, structure of arrays (index = edge). */
typedef struct edges {
    double nx[SW_EDGE_MAX], ny[SW_EDGE_MAX], nz[SW_EDGE_MAX];
    double vx[SW_EDGE_MAX], vy[SW_EDGE_MAX], vz[SW_EDGE_MAX];
    double dep[SW_EDGE_MAX], dh[SW_EDGE_MAX], lead[SW_EDGE_MAX], rear[SW_EDGE_MAX];
    double af[SW_EDGE_MAX], cx[SW_EDGE_MAX], sx[SW_EDGE_MAX];
} edges;

/* The part [t1, t2] of the element between edges a = i and b = i + 1 that
 * is leading and below the surface shifted by soff * dh, written to slot o:
 * normal and velocity interpolated at the middle of the part, the mean depth
 * of the part, and its area (0 when nothing is left). */
typedef struct outs {
    double *restrict nx, *restrict ny, *restrict nz, *restrict vx, *restrict vy, *restrict vz;
    double *restrict dep, *restrict area;
} outs;

static inline void piece(outs O, const edges *restrict E, int i, double t1, double t2, double soff,
                         size_t o)
{
    int j = i + 1;
    double span = t2 - t1, lo = t1, hi = t2;
    double dl = E->lead[j] - E->lead[i];
    clip_pos(E->lead[i] + dl * t1, E->lead[i] + dl * t2, t1, span, &lo, &hi);
    double da = E->dep[i] + soff * E->dh[i], db = E->dep[j] + soff * E->dh[j], dd = db - da;
    clip_pos(da + dd * t1, da + dd * t2, t1, span, &lo, &hi);
    double w = hi - lo;
    double tm = 0.5 * (lo + hi);
    double nx = E->nx[i] + (E->nx[j] - E->nx[i]) * tm;
    double ny = E->ny[i] + (E->ny[j] - E->ny[i]) * tm;
    double nz = E->nz[i] + (E->nz[j] - E->nz[i]) * tm;
    double inv = 1.0 / sqrt(nx * nx + ny * ny + nz * nz);
    O.nx[o] = nx * inv;
    O.ny[o] = ny * inv;
    O.nz[o] = nz * inv;
    O.vx[o] = E->vx[i] + (E->vx[j] - E->vx[i]) * tm;
    O.vy[o] = E->vy[i] + (E->vy[j] - E->vy[i]) * tm;
    O.vz[o] = E->vz[i] + (E->vz[j] - E->vz[i]) * tm;
    O.dep[o] = da + dd * tm;
    double af = E->af[i] + (E->af[j] - E->af[i]) * tm;
    O.area[o] = w > 0.0 ? af * w : 0.0;
}

/* Per-ring constants of one evaluation. */
typedef struct ring_state {
    const ring *r;
    double zc, cl, sl;     /* axis height; cos, sin of the lowest point's psi */
    double w[3];           /* axis velocity: wave + body */
} ring_state;

/* Elements on chi in [p, q] (psi = psi_low + chi) of one ring, m of them:
 * edge values (vectorised), then whole elements in their slots, then the
 * few that straddle the rear/front switch of the dh correction redone as two
 * pieces, the second appended. */
static void arc_elements(ctx *c, const ring_state *rs, const double vb[3], double p, double q, int m)
{
    const ring *r = rs->r;
    const double R = c->R, st = c->st, ct = c->ct, dhk = c->dh_k / SW_G;
    const double vb0 = vb[0], vb1 = vb[1];
    const int mode = c->mode;
    edges E;
    double dl = (q - p) / m;
    double cd = cos(dl), sd = sin(dl);
    E.cx[0] = cos(p);
    E.sx[0] = sin(p);
    for (int e = 1; e <= m; e++) {
        E.cx[e] = E.cx[e - 1] * cd - E.sx[e - 1] * sd;
        E.sx[e] = E.sx[e - 1] * cd + E.cx[e - 1] * sd;
    }
    const double cl = rs->cl, sl = rs->sl;
    const double u0 = r->u[0], u1 = r->u[1], u2 = r->u[2];
    const double t0 = r->t[0], t1 = r->t[1], t2 = r->t[2];
    const double w0 = rs->w[0], w1 = rs->w[1], w2 = rs->w[2];
    const double om = r->om * R, zcr = rs->zc;
    const double afc = R * r->g * dl * c->w_ring, kR = r->kap * R;
#pragma omp simd
    for (int e = 0; e <= m; e++) {
        double cps = cl * E.cx[e] - sl * E.sx[e];
        double sps = sl * E.cx[e] + cl * E.sx[e];
        /* n = cos psi u + sin psi w, w = (0, -sin th, cos th) */
        double nx = cps * u0, ny = cps * u1 - sps * st, nz = cps * u2 + sps * ct;
        /* v = axis wave velocity + body velocity + the shell turning with
         * the tangent (SPEC §2) */
        double tw = om * cps;
        double vx = w0 + tw * t0, vy = w1 + tw * t1, vz = w2 + tw * t2;
        E.nx[e] = nx;
        E.ny[e] = ny;
        E.nz[e] = nz;
        E.vx[e] = vx;
        E.vy[e] = vy;
        E.vz[e] = vz;
        E.dep[e] = -(zcr + R * nz);
        E.dh[e] = dhk * (vx * vx + vy * vy);
        E.lead[e] = nx * vx + ny * vy + nz * vz;
        E.rear[e] = nx * vb0 + ny * vb1;
        E.af[e] = afc * (1.0 - kR * cps);
    }
    size_t base = c->n;
    double *restrict Onx = c->nx + base, *restrict Ony = c->ny + base, *restrict Onz = c->nz + base;
    double *restrict Ovx = c->vx + base, *restrict Ovy = c->vy + base, *restrict Ovz = c->vz + base;
    double *restrict Odep = c->dep + base, *restrict Oar = c->area + base;
    const double rear = mode == SW_DH_REAR ? -1.0 : 0.0, front = mode == SW_DH_FRONT ? 1.0 : 0.0;
#pragma omp simd
    for (int e = 0; e < m; e++) {
        int f = e + 1;
        double soff = front + (E.rear[e] < 0.0 ? rear : 0.0);
        double lo = 0.0, hi = 1.0;
        clip_pos(E.lead[e], E.lead[f], 0.0, 1.0, &lo, &hi);
        double da = E.dep[e] + soff * E.dh[e], db = E.dep[f] + soff * E.dh[f], dd = db - da;
        clip_pos(da, db, 0.0, 1.0, &lo, &hi);
        double w = hi - lo, tm = 0.5 * (lo + hi);
        double nx = E.nx[e] + (E.nx[f] - E.nx[e]) * tm;
        double ny = E.ny[e] + (E.ny[f] - E.ny[e]) * tm;
        double nz = E.nz[e] + (E.nz[f] - E.nz[e]) * tm;
        double inv = 1.0 / sqrt(nx * nx + ny * ny + nz * nz);
        Onx[e] = nx * inv;
        Ony[e] = ny * inv;
        Onz[e] = nz * inv;
        Ovx[e] = E.vx[e] + (E.vx[f] - E.vx[e]) * tm;
        Ovy[e] = E.vy[e] + (E.vy[f] - E.vy[e]) * tm;
        Ovz[e] = E.vz[e] + (E.vz[f] - E.vz[e]) * tm;
        Odep[e] = da + dd * tm;
        double af = E.af[e] + (E.af[f] - E.af[e]) * tm;
        Oar[e] = w > 0.0 ? af * w : 0.0;
    }
    size_t o = base + (size_t)m;
    if (mode == SW_DH_REAR) {
        outs O = {c->nx, c->ny, c->nz, c->vx, c->vy, c->vz, c->dep, c->area};
        for (int e = 0; e < m; e++) {
            if ((E.rear[e] < 0.0) == (E.rear[e + 1] < 0.0)) continue;
            double sa = E.rear[e] < 0.0 ? -1.0 : 0.0, sb = -1.0 - sa;
            double tr = E.rear[e] / (E.rear[e] - E.rear[e + 1]);
            piece(O, &E, e, 0.0, tr, sa, base + (size_t)e);
            piece(O, &E, e, tr, 1.0, sb, o++);
        }
    }
    c->n = o;
}

/* Build the elements of the body tube at state (vb, h).  Per ring, the
 * elements cover only the part of the ring that is both below the surface
 * (an arc about the lowest point, in closed form) and leading: n.v is a
 * pure sinusoid in psi, because u and w are normal to the tangent, so the
 * leading part is a half circle.  Their intersection is one or two arcs. */
static void build_tube(ctx *c, const double vb[3], double h, double *lowest)
{
    const double R = c->R, ct = c->ct, dhk = c->dh_k / SW_G;
    const double vbh = sqrt(vb[0] * vb[0] + vb[1] * vb[1]);
    const int np = c->npsi, mode = c->mode;
    *lowest = -1e300;
    for (int jr = 0; jr < c->nphi; jr++) {
        const ring *r = &c->rings[jr];
        ring_state rs;
        rs.r = r;
        rs.zc = r->zc0 + h;
        double uz = r->u[2], wz = ct;
        double rho = sqrt(uz * uz + wz * wz);
        double low = R * rho - rs.zc; /* depth of the ring's lowest point */
        if (low > *lowest) *lowest = low;
        /* the arc is cut at z = 0, raised by the largest dh in front mode */
        double ztop = 0.0;
        if (mode == SW_DH_FRONT && dhk > 0) {
            double vmax = fabs(r->vw[1]) + fabs(r->vw[2]) + vbh + R * fabs(r->om);
            ztop = dhk * vmax * vmax;
        }
        double c0 = (rs.zc - ztop) / (R * rho);
        if (c0 >= 1.0) continue; /* ring above the sand */
        double hw = c0 <= -1.0 ? SW_PI : acos(c0);
        rs.cl = -uz / rho;
        rs.sl = -wz / rho;
        for (int i = 0; i < 3; i++) rs.w[i] = r->vw[i] + vb[i];
        /* n.v = cos psi (u.w) + sin psi (w.w): leading within pi/2 of its
         * peak; the peak's angle relative to the lowest point is d */
        double a = r->u[0] * rs.w[0] + r->u[1] * rs.w[1] + r->u[2] * rs.w[2];
        double b = -c->st * rs.w[1] + ct * rs.w[2];
        if (a == 0.0 && b == 0.0) continue; /* nothing leads */
        double ar = a * rs.cl + b * rs.sl, br = -a * rs.sl + b * rs.cl;
        double d = atan2(br, ar);
        /* intersect [-hw, hw] with [d - pi/2, d + pi/2] + 2 pi k */
        double seg[3][2];
        int ns = 0;
        double tot = 0.0;
        for (int k = -1; k <= 1; k++) {
            double lo = d - 0.5 * SW_PI + 2.0 * SW_PI * k, hi = lo + SW_PI;
            if (lo < -hw) lo = -hw;
            if (hi > hw) hi = hw;
            if (hi > lo) {
                seg[ns][0] = lo;
                seg[ns][1] = hi;
                tot += hi - lo;
                ns++;
            }
        }
        for (int k = 0; k < ns; k++) {
            int m = ns == 1 ? np : (int)ceil(np * (seg[k][1] - seg[k][0]) / tot);
            if (m < 2) m = 2;
            arc_elements(c, &rs, vb, seg[k][0], seg[k][1], m);
        }
    }
}

/* The two feet: plates normal to x, from z = h - b up to the shells' top. */
static void build_feet(ctx *c, const double vb[3], double h)
{
    if (!(c->foot_w > 0)) return;
    static const double N[5][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, -1}};
    double zbot = h - c->foot_b, ztopf = h + c->R;
    double vh2 = vb[0] * vb[0] + vb[1] * vb[1];
    double dh = c->dh_k * vh2 / SW_G;
    for (int f = 0; f < 5; f++) {
        const double *n = N[f];
        double nv = n[0] * vb[0] + n[1] * vb[1];
        double zs = 0.0;
        if (c->mode == SW_DH_FRONT) zs = dh;
        else if (c->mode == SW_DH_REAR && nv < 0) zs = -dh;
        double depth, area;
        if (f < 4) {
            double top = ztopf < zs ? ztopf : zs;
            double hs = top - zbot;
            if (!(hs > 0)) continue;
            double width = f < 2 ? c->foot_w : c->foot_t;
            depth = zs - 0.5 * (zbot + top);
            area = 2.0 * width * hs; /* head and tail feet */
        } else {
            depth = zs - zbot;
            area = 2.0 * c->foot_w * c->foot_t;
        }
        if (depth > 0) push(c, n, vb, depth, area);
    }
}

typedef struct eval_out {
    double F[3], power, lowest;
} eval_out;

static void evaluate(ctx *c, double vx, double vy, double h, eval_out *o)
{
    double vb[3] = {vx, vy, 0.0};
    c->n = 0;
    build_tube(c, vb, h, &o->lowest);
    build_feet(c, vb, h);
    c->evals++;
    size_t n = c->n;
    sw_elements e = {c->nx, c->ny, c->nz, c->vx, c->vy, c->vz, c->dep, c->area};
    sw_drfm_forces(&c->P, n, &e, c->fx, c->fy, c->fz);
    double Fx = 0, Fy = 0, Fz = 0, P = 0;
#pragma omp simd reduction(+ : Fx, Fy, Fz) reduction(- : P)
    for (size_t i = 0; i < n; i++) {
        Fx += c->fx[i];
        Fy += c->fy[i];
        Fz += c->fz[i];
        P -= c->fx[i] * c->vx[i] + c->fy[i] * c->vy[i] + c->fz[i] * c->vz[i];
    }
    o->F[0] = Fx;
    o->F[1] = Fy;
    o->F[2] = Fz;
    o->power = P;
}

/* Ride height carrying the weight at body velocity (vx, vy): the 1-D root
 * of Fz(h) = m g, |Fz - m g| <= tol m g (SPEC §4: Fz falls as h rises).
 * Secant steps from the guess with the last known slope; once the root is
 * bracketed, Illinois regula falsi.  Returns 0 on success, -1 when no
 * height in the physical range carries the weight. */
static int solve_h(ctx *c, double vx, double vy, double *h, double tol, eval_out *o)
{
    const double mg = c->mg, R = c->R;
    const double hmax = R + (c->foot_b > R ? c->foot_b : R) + 0.1 * R;
    const double hmin = -4.0 * R - c->foot_b;
    double h0 = *h < hmax ? (*h > hmin ? *h : hmin) : hmax;
    eval_out e0, e1;
    evaluate(c, vx, vy, h0, &e0);
    double f0 = e0.F[2] - mg;
    if (fabs(f0) <= tol * mg) {
        *o = e0;
        *h = h0;
        return 0;
    }
    double slope = c->dfdh < 0 ? c->dfdh : -mg / (0.1 * R);
    double h1, f1;
    for (int it = 0;; it++) {
        double dh = -f0 / slope;
        double lim = 0.5 * R * (it < 8 ? 1.0 : (double)(1 << (it - 7)));
        if (dh > lim) dh = lim;
        if (dh < -lim) dh = -lim;
        h1 = h0 + dh;
        if (h1 > hmax) h1 = hmax;
        if (h1 < hmin) h1 = hmin;
        evaluate(c, vx, vy, h1, &e1);
        f1 = e1.F[2] - mg;
        if (fabs(f1) <= tol * mg) {
            if (h1 != h0 && (f1 - f0) / (h1 - h0) < 0) c->dfdh = (f1 - f0) / (h1 - h0);
            *o = e1;
            *h = h1;
            return 0;
        }
        if ((f0 > 0) != (f1 > 0)) break;
        if ((h1 <= hmin && f1 < 0) || (h1 >= hmax && f1 > 0) || it > 40) return -1;
        double sl = h1 != h0 ? (f1 - f0) / (h1 - h0) : 0.0;
        /* keep a secant slope only if it points the right way */
        slope = sl < 0 ? sl : slope * 0.5;
        h0 = h1;
        f0 = f1;
        e0 = e1;
    }
    /* bracket [h0, h1] with f of opposite signs */
    double ha = h0, fa = f0, hb = h1, fb = f1;
    int side = 0;
    for (int it = 0; it < 100; it++) {
        double hc = (ha * fb - hb * fa) / (fb - fa);
        eval_out ec;
        evaluate(c, vx, vy, hc, &ec);
        double fc = ec.F[2] - mg;
        if (fabs(fc) <= tol * mg || fabs(hb - ha) < 1e-13) {
            c->dfdh = (fb - fa) / (hb - ha);
            *h = hc;
            *o = ec;
            return 0;
        }
        if ((fc > 0) == (fb > 0)) {
            hb = hc;
            fb = fc;
            if (side == -1) fa *= 0.5;
            side = -1;
        } else {
            ha = hc;
            fa = fc;
            if (side == 1) fb *= 0.5;
            side = 1;
        }
    }
    *h = 0.5 * (ha + hb);
    evaluate(c, vx, vy, *h, o);
    return 0;
}

/* Horizontal force along u at speed s (m/s) in direction (ux, uy), with h
 * carrying the weight. */
static int ray_force(ctx *c, double ux, double uy, double s, double *h, double *out, eval_out *eo)
{
    if (solve_h(c, s * ux, s * uy, h, c->htol, eo)) return -1;
    *out = eo->F[0] * ux + eo->F[1] * uy;
    return 0;
}

/* Residual in units of m g at x = (vx/Aw, vy/Aw, h/R). */
static int residual(ctx *c, const double x[3], double r[3], eval_out *eo)
{
    double Aw = c->A * c->omega;
    evaluate(c, x[0] * Aw, x[1] * Aw, x[2] * c->R, eo);
    r[0] = eo->F[0] / c->mg;
    r[1] = eo->F[1] / c->mg;
    r[2] = eo->F[2] / c->mg - 1.0;
    return 0;
}

static double norm3(const double r[3]) { return sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]); }

static int solve3(double J[3][3], const double b[3], double x[3])
{
    double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) -
                 J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
                 J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
    if (!(fabs(det) > 1e-300) || !isfinite(det)) return -1;
    for (int k = 0; k < 3; k++) {
        double M[3][3];
        memcpy(M, J, sizeof M);
        for (int i = 0; i < 3; i++) M[i][k] = b[i];
        x[k] = (M[0][0] * (M[1][1] * M[2][2] - M[1][2] * M[2][1]) -
                M[0][1] * (M[1][0] * M[2][2] - M[1][2] * M[2][0]) +
                M[0][2] * (M[1][0] * M[2][1] - M[1][1] * M[2][0])) / det;
    }
    return 0;
}

static void fd_jacobian(ctx *c, const double x[3], const double r[3], double J[3][3])
{
    for (int k = 0; k < 3; k++) {
        double xp[3] = {x[0], x[1], x[2]}, rp[3];
        double hk = 1e-7 * (1.0 + fabs(x[k]));
        xp[k] += hk;
        eval_out tmp;
        residual(c, xp, rp, &tmp);
        for (int i = 0; i < 3; i++) J[i][k] = (rp[i] - r[i]) / hk;
    }
}

/* Damped quasi-Newton on the 3 x 3 system from x (in place): a forward-
 * difference Jacobian, Broyden updates while steps succeed, a fresh
 * Jacobian when the line search fails, backtracking on |r|. */
static int newton(ctx *c, double x[3], double tol, int max_iter, int *iters, eval_out *eo)
{
    double r[3], J[3][3];
    residual(c, x, r, eo);
    double nr = norm3(r);
    int fresh = 0;
    for (int it = 0; it < max_iter; it++) {
        if (nr < tol) {
            *iters += it;
            return 0;
        }
        if (it == 0) {
            fd_jacobian(c, x, r, J);
            fresh = 1;
        }
        double dx[3], mr[3] = {-r[0], -r[1], -r[2]};
        int ok = 0;
        if (solve3(J, mr, dx) == 0) {
            double lam = 1.0;
            for (int ls = 0; ls < 20; ls++) {
                double xn[3] = {x[0] + lam * dx[0], x[1] + lam * dx[1], x[2] + lam * dx[2]}, rn[3];
                eval_out en;
                residual(c, xn, rn, &en);
                double nn = norm3(rn);
                if (nn < (1.0 - 1e-4 * lam) * nr) {
                    /* Broyden: J += (dr - J ds) ds^T / (ds . ds) */
                    double ds[3] = {xn[0] - x[0], xn[1] - x[1], xn[2] - x[2]};
                    double dd = ds[0] * ds[0] + ds[1] * ds[1] + ds[2] * ds[2];
                    for (int i = 0; i < 3 && dd > 0; i++) {
                        double y = rn[i] - r[i] - (J[i][0] * ds[0] + J[i][1] * ds[1] + J[i][2] * ds[2]);
                        for (int k = 0; k < 3; k++) J[i][k] += y * ds[k] / dd;
                    }
                    memcpy(x, xn, sizeof xn);
                    memcpy(r, rn, sizeof rn);
                    nr = nn;
                    *eo = en;
                    ok = 1;
                    fresh = 0;
                    break;
                }
                lam *= 0.5;
            }
        }
        if (!ok) {
            if (fresh) {
                *iters += it + 1;
                return nr < tol ? 0 : -1;
            }
            fd_jacobian(c, x, r, J);
            fresh = 1;
        }
    }
    *iters += max_iter;
    return nr < tol ? 0 : -1;
}

/* Push along direction th at a vanishing speed eps, h carrying the weight. */
static int push_at(ctx *c, double th, double eps, double *h, double *fu)
{
    eval_out eo;
    return ray_force(c, cos(th), sin(th), eps, h, fu, &eo);
}

/* Stick test (SPEC §4): at a vanishing speed eps in direction u, does the
 * net horizontal force oppose u for every u?  n_dir directions from th0
 * (where the body pushes at rest), stopping at the first positive push;
 * if none, the largest push is refined by golden-section search between
 * its neighbours.  *best: the largest push found (N), *best_th its
 * direction.  Returns 1 stuck, 0 not stuck, -1 no weight-carrying h. */
static int stick_test(ctx *c, double h, double th0, int n_dir, double eps, double *best, double *best_th)
{
    double hs = h, fu, dth = 2.0 * SW_PI / n_dir;
    *best = -INFINITY;
    *best_th = th0;
    int kbest = 0;
    for (int k = 0; k < n_dir; k++) {
        double th = th0 + dth * k;
        if (push_at(c, th, eps, &hs, &fu)) return -1;
        if (fu > *best) {
            *best = fu;
            *best_th = th;
            kbest = k;
        }
        if (fu > 0) return 0;
    }
    /* golden-section refinement of the largest push on its neighbours */
    const double gr = 0.6180339887498949;
    double a = th0 + dth * (kbest - 1), b = th0 + dth * (kbest + 1);
    double x1 = b - gr * (b - a), x2 = a + gr * (b - a), f1, f2;
    if (push_at(c, x1, eps, &hs, &f1) || push_at(c, x2, eps, &hs, &f2)) return -1;
    for (int it = 0; it < 12; it++) {
        double fm = f1 > f2 ? f1 : f2;
        if (fm > *best) {
            *best = fm;
            *best_th = f1 > f2 ? x1 : x2;
        }
        if (fm > 0) return 0;
        if (f1 > f2) {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - gr * (b - a);
            if (push_at(c, x1, eps, &hs, &f1)) return -1;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + gr * (b - a);
            if (push_at(c, x2, eps, &hs, &f2)) return -1;
        }
    }
    return *best > 0 ? 0 : 1;
}

/* Bracket and solve, along direction (ux, uy), the speed where the push
 * vanishes (Illinois; loose: Newton polishes).  0 on success. */
static int ray_solve(ctx *c, double ux, double uy, double eps, double *s_out, double *h)
{
    double Aw = c->A * c->omega;
    double sa = eps, sb = 1.5 * Aw, fa, fb;
    double ha = *h, hb = *h;
    eval_out ea, eb;
    if (ray_force(c, ux, uy, sa, &ha, &fa, &ea) || ray_force(c, ux, uy, sb, &hb, &fb, &eb)) return -1;
    if (!(fa > 0) || !(fb < 0)) return -1;
    double hc = ha, sc = sa;
    int side = 0;
    for (int it = 0; it < 30; it++) {
        double fc;
        eval_out ec;
        sc = (sa * fb - sb * fa) / (fb - fa);
        if (ray_force(c, ux, uy, sc, &hc, &fc, &ec)) return -1;
        if (fabs(fc) < 1e-2 * c->mg || fabs(sb - sa) < 1e-4 * Aw) break;
        if ((fc > 0) == (fa > 0)) {
            sa = sc;
            fa = fc;
            if (side == 1) fb *= 0.5;
            side = 1;
        } else {
            sb = sc;
            fb = fc;
            if (side == -1) fa *= 0.5;
            side = -1;
        }
    }
    *s_out = sc;
    *h = hc;
    return 0;
}

int sw_cycle_force_eval(sw_cycle_force *out, const sw_design *d, const sw_terrain *t,
                        const sw_model_options *opt, double vx, double vy, double h)
{
    sw_model_options def = SW_MODEL_OPTIONS_INIT;
    if (!opt) opt = &def;
    if (!out || !d || !t) return sw__seterr(SW_ERR_INVALID, "NULL argument");
    int st = sw_design_validate(d);
    if (st) return st;
    st = sw_terrain_validate(t);
    if (st) return st;
    if (!isfinite(vx) || !isfinite(vy) || !isfinite(h))
        return sw__seterr(SW_ERR_RANGE, "state (vx, vy, h) must be finite");
    ctx c;
    st = ctx_init(&c, d, t, opt);
    if (st) return st;
    eval_out e;
    evaluate(&c, vx, vy, h, &e);
    memcpy(out->force, e.F, sizeof e.F);
    out->power = e.power;
    out->sinkage = e.lowest;
    out->foot_depth = c.foot_w > 0 ? c.foot_b - h : NAN;
    size_t act = 0;
    for (size_t i = 0; i < c.n; i++) act += (c.fx[i] != 0 || c.fy[i] != 0 || c.fz[i] != 0);
    out->elements = act;
    ctx_free(&c);
    return SW_OK;
}

static void fill_result(ctx *c, sw_steady_result *o, double vx, double vy, double h,
                        const eval_out *e)
{
    const sw_design *d = c->d;
    sw_derived dv;
    sw_design_derive(&dv, d);
    o->vx = vx;
    o->vy = vy;
    o->speed = sqrt(vx * vx + vy * vy);
    o->heading = o->speed > 0 ? atan2(vy, vx) : 0.0;
    o->ride_height = h;
    o->sinkage = e->lowest;
    o->foot_depth = c->foot_w > 0 ? c->foot_b - h : NAN;
    o->body_lengths_per_cycle = o->speed / d->motor_rps / dv.axial_length;
    o->wave_bound = dv.wave_speed_bound;
    o->exceeds_wave_bound = o->speed > dv.wave_speed_bound * (1.0 + 1e-9);
    o->power = e->power;
    o->torque = e->power / c->omega;
    o->cost_of_transport = o->speed > 0 ? e->power / (c->mg * o->speed) : INFINITY;
    if (d->stall_torque > 0 && d->no_load_rps > 0)
        o->torque_margin = d->stall_torque * (1.0 - d->motor_rps / d->no_load_rps) - o->torque;
    else
        o->torque_margin = NAN;
    double rz = e->F[2] - c->mg;
    double rx = o->stuck ? 0.0 : e->F[0], ry = o->stuck ? 0.0 : e->F[1];
    o->residual = sqrt(rx * rx + ry * ry + rz * rz);
}

int sw_steady_solve(sw_steady_result *out, const sw_design *d, const sw_terrain *t,
                    const sw_model_options *opt)
{
    sw_model_options def = SW_MODEL_OPTIONS_INIT;
    if (!opt) opt = &def;
    if (!out || !d || !t) return sw__seterr(SW_ERR_INVALID, "NULL argument");
    memset(out, 0, sizeof *out);
    out->torque_margin = NAN;
    int st = sw_design_validate(d);
    if (st) return st;
    st = sw_terrain_validate(t);
    if (st) return st;
    if (opt->n_dir < 4 || opt->n_dir > 100000 || opt->max_iter < 1 || !(opt->tol > 0))
        return sw__seterr(SW_ERR_RANGE, "solver options: need n_dir in [4, 100000], max_iter >= 1, tol > 0");
    ctx c;
    st = ctx_init(&c, d, t, opt);
    if (st) return st;
    double Aw = c.A * c.omega, R = c.R;
    double tol = opt->tol;
    eval_out e;

    /* 1. ride height at rest (the feet carry no force at V = 0) */
    double h = R;
    if (solve_h(&c, 0.0, 0.0, &h, 1e-11, &e)) {
        snprintf(out->message, sizeof out->message,
                 "the sand cannot carry the weight (%.3g N): no ride height balances it", c.mg);
        st = sw__seterr(SW_ERR_NO_STEADY, "%s", out->message);
        goto done;
    }
    /* 2. stick test (SPEC §4) */
    double eps = 1e-6 * Aw, worst, best_dir;
    c.htol = 1e-8;
    int stuck = stick_test(&c, h, atan2(e.F[1], e.F[0]), opt->n_dir, eps, &worst, &best_dir);
    c.htol = 1e-10;
    if (stuck < 0) {
        snprintf(out->message, sizeof out->message, "the sand cannot carry the weight near rest");
        st = sw__seterr(SW_ERR_NO_STEADY, "%s", out->message);
        goto done;
    }
    out->stick_margin = -worst;
    if (stuck) {
        out->stuck = 1;
        out->converged = 1;
        fill_result(&c, out, 0.0, 0.0, h, &e);
        goto done;
    }
    /* 3. moving: along the ray of the strongest push to where the push
     * vanishes, then quasi-Newton in (V/Aw, h/R).  If that fails, the route
     * of SPEC §4: solve the rate-independent model (lambda = 0, k = 0) and
     * continue lambda and k to the full model. */
    {
        double ux = cos(best_dir), uy = sin(best_dir);
        double x[3] = {0, 0, h / R}, sr, hr;
        int iters = 0, ok = -1;
        int rate_dep = c.P0.lambda_rho > 0 || (t->dh_k > 0 && t->dh_mode != SW_DH_OFF);
        hr = h;
        if (ray_solve(&c, ux, uy, eps, &sr, &hr) == 0) {
            x[0] = sr * ux / Aw;
            x[1] = sr * uy / Aw;
            x[2] = hr / R;
            ok = newton(&c, x, tol, opt->max_iter, &iters, &e);
        }
        if (ok && rate_dep) {
            set_tau(&c, 0.0);
            hr = h;
            if (ray_solve(&c, ux, uy, eps, &sr, &hr) == 0) {
                x[0] = sr * ux / Aw;
                x[1] = sr * uy / Aw;
                x[2] = hr / R;
                ok = newton(&c, x, tol, opt->max_iter, &iters, &e);
            }
            /* continuation lambda, k: 0 -> 1 with step control */
            double step = 0.5, tau = 0.0;
            while (ok == 0 && tau < 1.0) {
                double tn = tau + step > 1.0 ? 1.0 : tau + step;
                double xs[3] = {x[0], x[1], x[2]};
                set_tau(&c, tn);
                if (newton(&c, xs, tol, opt->max_iter, &iters, &e) == 0) {
                    memcpy(x, xs, sizeof xs);
                    tau = tn;
                    step *= 1.5;
                } else if ((step *= 0.25) < 1.0 / 256) {
                    ok = -1;
                }
            }
            set_tau(&c, 1.0);
        }
        out->iterations = iters;
        if (ok) {
            snprintf(out->message, sizeof out->message,
                     "the steady-state solver did not converge (%d iterations)", iters);
            st = sw__seterr(SW_ERR_NO_STEADY, "%s", out->message);
            fill_result(&c, out, x[0] * Aw, x[1] * Aw, x[2] * R, &e);
            out->converged = 0;
            goto done;
        }
        double rr[3];
        residual(&c, x, rr, &e);
        fill_result(&c, out, x[0] * Aw, x[1] * Aw, x[2] * R, &e);
        out->converged = 1;
    }
done:
    out->evaluations = c.evals;
    ctx_free(&c);
    return st;
}
