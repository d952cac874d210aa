/* The cycle-averaged force on the robot at one state (SPEC §2, §3): the
 * body tube by phase quadrature, the anchors as printed bodies, the ride
 * height that carries the weight.  The solver for the steady state is
 * model/steady.c.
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
 * - Each anchor is the body the parts module prints (src/anchor.c): flat
 *   faces translating with the body, one element per face (exact), with
 *   the grazing-face rule of SPEC §3 (wall friction on faces sliding along
 *   themselves) instead of the edgewise DRFM shear.
 * - dh (SPEC §3): front mode raises the surface ahead of every leading
 *   element by dh of its own horizontal speed; rear mode lowers it on the
 *   side facing away from the body's motion by dh of the body's own speed,
 *   so both vanish continuously at rest (the tube's elements move with the
 *   wave even then). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "model/cycle.h"

typedef sw__cycle ctx;
typedef sw__cycle_out eval_out;

/* Gauss-Legendre nodes and weights on [-1, 1] (Newton on P_n). */
static void gauss_legendre(int n, double *x, double *w)
{
    for (int i = 0; i < n; i++) {
        double z = cos(SW_PI * (i + 0.75) / (n + 0.5)), dp = 1.0;
        for (int it = 0; it < 30; it++) {
            double p0 = 1.0, p1 = z;
            for (int k = 2; k <= n; k++) {
                double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            if (n == 1) {
                p1 = z;
                p0 = 1.0;
            }
            dp = n * (z * p1 - p0) / (z * z - 1.0);
            double dz = p1 / dp;
            z -= dz;
            if (fabs(dz) <= 1e-15) break; /* quadratic: the next step is ~1e-30 */
        }
        x[i] = z;
        w[i] = 2.0 / ((1.0 - z * z) * dp * dp);
    }
}

/* Gauss-Legendre nodes of order n, remembered per thread for the last few
 * orders (every solve builds two contexts; the nodes cost as much as a
 * force evaluation). */
static void gauss_nodes(int n, double *x, double *w)
{
    enum { SLOTS = 4, MAXN = SW_PSI_MAX };
    static _Thread_local struct {
        int n[SLOTS], next;
        double x[SLOTS][MAXN], w[SLOTS][MAXN];
    } cache;
    if (n > MAXN) {
        gauss_legendre(n, x, w);
        return;
    }
    for (int k = 0; k < SLOTS; k++)
        if (cache.n[k] == n) {
            memcpy(x, cache.x[k], (size_t)n * sizeof *x);
            memcpy(w, cache.w[k], (size_t)n * sizeof *w);
            return;
        }
    gauss_legendre(n, x, w);
    int k = cache.next;
    cache.next = (k + 1) % SLOTS;
    cache.n[k] = n;
    memcpy(cache.x[k], x, (size_t)n * sizeof *x);
    memcpy(cache.w[k], w, (size_t)n * sizeof *w);
}

void sw__cycle_set_tau(ctx *c, double tau)
{
    c->P = c->P0;
    c->P.lambda_rho = c->P0.lambda_rho * tau;
    c->dh_k = c->ter->dh_k * tau;
}

void sw__cycle_free(ctx *c)
{
    free(c->tg);
    free(c->apx);
    free(c->ring_end);
    free(c->gl_phi_x);
    free(c->gl_phi_w);
    free(c->rc);
    free(c->gl_x);
    free(c->buf);
}

int sw__cycle_init(ctx *c, const sw_design *d, const sw_terrain *t, const sw_model_options *o)
{
    memset(c, 0, sizeof *c);
    if (o->n_phi < 4 || o->n_phi % 2 || o->n_psi < 1 || o->n_psi > SW_PSI_MAX)
        return sw__seterr(SW_ERR_RANGE, "resolution n_phi = %d, n_psi = %d: need an even n_phi >= 4 and 1 <= n_psi <= %d",
                          o->n_phi, o->n_psi, SW_PSI_MAX);
    /* per ring at most 4 arcs of n_psi Gauss nodes (rear mode: two leading
     * pieces on each side of the rear/front switch) */
    size_t cap = 4 * (size_t)o->n_phi * (size_t)o->n_psi + SW__ANCHOR_MAX_ELEMENTS;
    if ((size_t)o->n_phi > SW_MAX_ELEMENTS || (size_t)o->n_psi > SW_MAX_ELEMENTS || cap > SW_MAX_ELEMENTS)
        return sw__seterr(SW_ERR_LIMIT,
                          "resolution n_phi = %d x n_psi = %d needs up to %.3g elements (%.3g GiB); the limit is %zu",
                          o->n_phi, o->n_psi, 4.0 * o->n_phi * o->n_psi,
                          4.0 * o->n_phi * o->n_psi * 11 * 8 / 1073741824.0, SW_MAX_ELEMENTS);
    c->d = d;
    c->ter = t;
    sw_drfm_params_init(&c->P0, t);
    c->mode = t->dh_mode;
    sw__cycle_set_tau(c, 1.0);
    sw_derived dv;
    sw_design_derive(&dv, d);
    c->A = dv.amplitude;
    c->R = 0.5 * d->shell_diameter;
    c->L = d->rod_length;
    c->omega = dv.omega;
    c->mg = d->mass * SW_G;
    c->st = sin(d->slope);
    c->ct = cos(d->slope);
    sw__anchor_init(&c->anc, d);
    c->body_only = o->body_only != 0;
    c->xc = 0.5 * dv.axial_length;
    c->nphi = o->n_phi;
    c->npsi = o->n_psi;
    c->buf = sw__malloc(11 * cap * sizeof(double));
    c->gl_x = sw__malloc(2 * (size_t)c->npsi * sizeof(double));
    if (!c->buf || !c->gl_x) {
        sw__cycle_free(c);
        return sw__seterr(SW_ERR_NOMEM, "out of memory for %zu elements", cap);
    }
    c->cap = cap;
    double **arr[11] = {&c->nx, &c->ny, &c->nz, &c->vx, &c->vy, &c->vz,
                        &c->dep, &c->area, &c->fx, &c->fy, &c->fz};
    for (int i = 0; i < 11; i++) *arr[i] = c->buf + (size_t)i * cap;
    c->gl_w = c->gl_x + c->npsi;
    gauss_nodes(c->npsi, c->gl_x, c->gl_w);

    c->sa = sin(d->helix_angle);
    c->ca = cos(d->helix_angle);
    c->kw = 2.0 * SW_PI * d->coils / c->L;
    c->gl_phi_x = sw__malloc((size_t)c->nphi * sizeof(double));
    c->gl_phi_w = sw__malloc((size_t)c->nphi * sizeof(double));
    c->rc = sw__malloc((size_t)c->nphi * sizeof *c->rc);
    c->apx = sw__malloc(3 * SW__ANCHOR_MAX_ELEMENTS * sizeof(double));
    c->ring_end = sw__malloc((size_t)c->nphi * sizeof(int));
    if (!c->gl_phi_x || !c->gl_phi_w || !c->rc || !c->apx || !c->ring_end) {
        sw__cycle_free(c);
        return sw__seterr(SW_ERR_NOMEM, "out of memory");
    }
    c->apy = c->apx + SW__ANCHOR_MAX_ELEMENTS;
    c->apz = c->apy + SW__ANCHOR_MAX_ELEMENTS;
    gauss_nodes(c->nphi / 2, c->gl_phi_x, c->gl_phi_w);
    c->htol = 1e-9;
    return SW_OK;
}

/* Geometry of the ring at phase phi (sin, cos given). */
static void ring_at(const ctx *c, double sp, double cp, ring *r)
{
    const double sa = c->sa, ca = c->ca, Aw = c->A * c->omega;
    double g = sqrt(sa * sa + ca * ca * sp * sp);
    double tx = sa / g, te = -ca * sp / g;
    r->g = g;
    r->sp = sp;
    r->cp = cp;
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
    r->kap = -c->kw * ca * sa * cp / (g * g * g);
    r->zc0 = c->A * c->st * cp;
    r->yc0 = c->A * c->ct * cp;
    /* wave velocity of the axis: dp/dt = -A omega sin phi e */
    r->vw[0] = 0.0;
    r->vw[1] = -Aw * sp * c->ct;
    r->vw[2] = -Aw * sp * c->st;
}

/* sin and cos of |y| <= pi/2 by their Taylor series to degree 25/24
 * (truncation below 1e-17): vectorisable, no libm call. */
static inline void sincos_poly(double y, double *sn, double *cs)
{
    /* 1 / ((2k)(2k+1)) and 1 / ((2k-1)(2k)), k = 1..12 */
    static const double is[12] = {1.0 / 6, 1.0 / 20, 1.0 / 42, 1.0 / 72, 1.0 / 110, 1.0 / 156,
                                  1.0 / 210, 1.0 / 272, 1.0 / 342, 1.0 / 420, 1.0 / 506, 1.0 / 600};
    static const double ic[12] = {1.0 / 2, 1.0 / 12, 1.0 / 30, 1.0 / 56, 1.0 / 90, 1.0 / 132,
                                  1.0 / 182, 1.0 / 240, 1.0 / 306, 1.0 / 380, 1.0 / 462, 1.0 / 552};
    double y2 = y * y, s = 1.0, c = 1.0;
    for (int k = 11; k >= 0; k--) {
        s = 1.0 - y2 * is[k] * s;
        c = 1.0 - y2 * ic[k] * c;
    }
    *sn = y * s;
    *cs = c;
}

/* Horizontal speed squared at chi (psi = psi_low + chi) of a ring. */
static double vh2_at(const ctx *c, const ring_state *rs, double cchi, double schi)
{
    double cps = rs->cl * cchi - rs->sl * schi;
    double tw = c->R * rs->r->om * cps;
    double vx = rs->w[0] + tw * rs->r->t[0], vy = rs->w[1] + tw * rs->r->t[1];
    return vx * vx + vy * vy;
}

/* The two ends of the arc where the surface raised by kf v_h^2 cuts the
 * ring (front mode): cos chi = (zc - kf v_h^2(chi)) / (R rho) on each side
 * of the lowest point, by three fixed-point steps from the plain end c0
 * (dh varies slowly with chi; three steps leave an error of third order in
 * dh, and keep the ends continuous in the state).  Both sides in one loop:
 * two independent chains.  Half-widths in [0, pi]; 0, 0 for a ring that
 * even the largest dh of the ring cannot reach. */
static void front_ends(const ctx *c, const ring_state *rs, double kf, double c0, double *hp, double *hm)
{
    const double inv = 1.0 / (c->R * rs->rho);
    /* bound on v_h over the ring: |w_h| + R |om| */
    double wh = sqrt(rs->w[0] * rs->w[0] + rs->w[1] * rs->w[1]) + c->R * fabs(rs->r->om);
    if (c0 - kf * wh * wh * inv >= 1.0) {
        *hp = *hm = 0.0;
        return;
    }
    double cp = c0 > 1.0 ? 1.0 : (c0 < -1.0 ? -1.0 : c0), cm = cp;
    for (int it = 0; it < 3; it++) {
        double sp = sqrt(1.0 - cp * cp), sm = sqrt(1.0 - cm * cm);
        cp = (rs->zc - kf * vh2_at(c, rs, cp, sp)) * inv;
        cm = (rs->zc - kf * vh2_at(c, rs, cm, -sm)) * inv;
        cp = cp > 1.0 ? 1.0 : (cp < -1.0 ? -1.0 : cp);
        cm = cm > 1.0 ? 1.0 : (cm < -1.0 ? -1.0 : cm);
    }
    *hp = acos(cp);
    *hm = acos(cm);
}

/* Intersect intervals (chi, within [-pi, pi]) with the half circle centred
 * at d: out holds up to 2 n intervals. */
static int cut_half(double in[][2], int n, double d, double out[][2])
{
    int m = 0;
    for (int i = 0; i < n; i++)
        for (int k = -1; k <= 1; k++) {
            double lo = d - 0.5 * SW_PI + 2.0 * SW_PI * k, hi = lo + SW_PI;
            if (lo < in[i][0]) lo = in[i][0];
            if (hi > in[i][1]) hi = in[i][1];
            if (hi > lo) {
                out[m][0] = lo;
                out[m][1] = hi;
                m++;
            }
        }
    return m;
}

/* Gauss-Legendre nodes on chi in [p, q] of a ring, all leading, below the
 * surface raised by kf v_h^2 and lowered by cr max(0, -n.(bx, by)) (rear
 * mode: cr = k |Vb| / g with b = Vb, so the lowering is dh of the body's
 * speed straight behind, fading to 0 where the element faces sideways;
 * 0 otherwise; a node lifted out of the sand gets depth 0): one element each, weight = Gauss weight
 * times the surface metric R g (1 - kappa R cos psi) and the ring's share
 * L / n_phi of the body (SPEC §2: dA = |dP/ds x dP/dpsi| ds dpsi). */
static void arc_nodes(ctx *c, const ring_state *rs, double p, double q, double kf, double cr, double bx,
                      double by)
{
    const ring *r = rs->r;
    const int m = c->npsi;
    const double R = c->R, st = c->st, ct = c->ct;
    const double mid = 0.5 * (p + q), half = 0.5 * (q - p);
    double cm, sm, sh, ch;
    sincos_poly(0.5 * mid, &sh, &ch); /* |mid| <= pi */
    cm = ch * ch - sh * sh;
    sm = 2.0 * sh * ch;
    /* psi_mid = psi_low + mid */
    const double cpm = rs->cl * cm - rs->sl * sm, spm = rs->sl * cm + rs->cl * sm;
    const double u0 = r->u[0], u1 = r->u[1], u2 = r->u[2];
    const double t0 = r->t[0], t1 = r->t[1], t2 = r->t[2];
    const double w0 = rs->w[0], w1 = rs->w[1], w2 = rs->w[2];
    const double om = r->om * R, zc = rs->zc;
    const double afc = R * r->g * half * r->w_ring, kR = r->kap * R;
    const double *restrict gx = c->gl_x, *restrict gw = c->gl_w;
    size_t base = c->n;
    double *restrict Onx = c->nx + base, *restrict Ony = c->ny + base, *restrict Onz = c->nz + base;
    double *restrict Ovx = c->vx + base, *restrict Ovy = c->vy + base, *restrict Ovz = c->vz + base;
    double *restrict Odep = c->dep + base, *restrict Oar = c->area + base;
#pragma omp simd
    for (int i = 0; i < m; i++) {
        double sy, cy;
        sincos_poly(half * gx[i], &sy, &cy);
        double cps = cpm * cy - spm * sy, sps = spm * cy + cpm * sy;
        /* n = cos psi u + sin psi w, w = (0, -sin th, cos th) */
        double nx = cps * u0, ny = cps * u1 - sps * st, nz = cps * u2 + sps * ct;
        /* v = axis wave velocity + body velocity + the shell turning with
         * the tangent (SPEC §2) */
        double tw = om * cps;
        double vx = w0 + tw * t0, vy = w1 + tw * t1, vz = w2 + tw * t2;
        Onx[i] = nx;
        Ony[i] = ny;
        Onz[i] = nz;
        Ovx[i] = vx;
        Ovy[i] = vy;
        Ovz[i] = vz;
        double back = -(nx * bx + ny * by);
        double dep = -(zc + R * nz) + kf * (vx * vx + vy * vy) - cr * (back > 0.0 ? back : 0.0);
        Odep[i] = dep > 0.0 ? dep : 0.0;
        Oar[i] = gw[i] * afc * (1.0 - kR * cps);
    }
    c->n = base + (size_t)m;
}

/* Phase nodes and the rings there, with everything that depends on the
 * body velocity only (not on h), cached between evaluations at the same Vb
 * (the inner ride-height solve).
 * Where the axis velocity's component along u changes sign,
 * sin phi* = sin a cos th vy / (A w sin a - cos a vx), the leading half of
 * the rings flips within a phase width ~ |Vb| / (A w): a near jump of the
 * ring force.  The phase integral is split there and each part integrated
 * by Gauss-Legendre (nodes cluster at the ends); with no such point (|Vb|
 * beyond the wave), the midpoint rule over the period. */
static void prepare_rings(ctx *c, const double vb[3])
{
    if (c->rc_valid && c->rc_vb[0] == vb[0] && c->rc_vb[1] == vb[1]) return;
    const double st = c->st, ct = c->ct;
    double den = c->A * c->omega * c->sa - c->ca * vb[0];
    double q = den != 0.0 ? c->sa * ct * vb[1] / den : 2.0;
    if (c->limit_split) q = 0.0; /* |Vb| -> 0: the flip is a jump at 0, pi */
    int split = fabs(q) < 1.0;
    double p1 = split ? asin(q) : 0.0, p2 = SW_PI - p1;
    int half_n = c->nphi / 2;
    /* the geometry depends on the phase nodes only */
    int same_nodes = c->rc_valid && c->rc_split == split && c->rc_p1 == p1;
    for (int jr = 0; jr < 2 * half_n && !same_nodes; jr++) {
        ring *r = &c->rc[jr].r;
        double ph, wgt;
        if (split) {
            int part = jr / half_n, i = jr % half_n;
            double a = part ? p2 : p1, len = part ? 2.0 * SW_PI - (p2 - p1) : p2 - p1;
            ph = a + 0.5 * len * (1.0 + c->gl_phi_x[i]);
            wgt = 0.5 * len * c->gl_phi_w[i];
        } else {
            ph = 2.0 * SW_PI * (jr + 0.5) / (2 * half_n);
            wgt = 2.0 * SW_PI / (2 * half_n);
        }
        ring_at(c, sin(ph), cos(ph), r);
        /* the integral over s is L times the phase mean (file header) */
        r->w_ring = c->L * wgt / (2.0 * SW_PI);
    }
    c->rc_split = split;
    c->rc_p1 = p1;
    for (int jr = 0; jr < 2 * half_n; jr++) {
        ring_cache *k = &c->rc[jr];
        ring *r = &k->r;
        ring_state *rs = &k->rs;
        rs->r = r;
        double uz = r->u[2], wz = ct;
        rs->rho = sqrt(uz * uz + wz * wz);
        rs->cl = -uz / rs->rho;
        rs->sl = -wz / rs->rho;
        for (int i = 0; i < 3; i++) rs->w[i] = r->vw[i] + vb[i];
        rs->w[0] -= c->yaw * r->yc0; /* yaw: -Omega y of the axis (docs/model.md) */
        /* leading: n.v = a cos psi + b sin psi > 0 (relative to psi_low:
         * centred at dlead) */
        double a = r->u[0] * rs->w[0] + r->u[1] * rs->w[1] + r->u[2] * rs->w[2];
        double b = -st * rs->w[1] + ct * rs->w[2];
        k->leads = !(a == 0.0 && b == 0.0);
        k->dlead = k->leads ? atan2(-a * rs->sl + b * rs->cl, a * rs->cl + b * rs->sl) : 0.0;
    }
    c->rc_vb[0] = vb[0];
    c->rc_vb[1] = vb[1];
    c->rc_valid = 1;
}

/* Build the elements of the body tube at state (vb, h).  On each ring the
 * force is integrated by Gauss-Legendre over the arcs that are both below
 * the (corrected) surface and leading, so elements never straddle either
 * boundary and the force is continuous in the state:
 * - below the plain surface is an arc about the ring's lowest point, in
 *   closed form; the dh-corrected surface moves its ends (arc_end);
 * - n.v is a pure sinusoid in psi (u and w are normal to the tangent), so
 *   the leading part is a half circle, and so is the rear side n.Vb < 0. */
static void build_tube(ctx *c, const double vb[3], double h, double *lowest)
{
    const double R = c->R;
    const int mode = c->mode;
    const int dh_on = c->dh_k > 0 && mode != SW_DH_OFF;
    const int plain = !dh_on || mode == SW_DH_REAR;
    const double kf = c->dh_k / SW_G;
    prepare_rings(c, vb);
    *lowest = -1e300;
    for (int jr = 0; jr < c->nphi; jr++) {
        ring_cache *k = &c->rc[jr];
        ring_state *rs = &k->rs;
        rs->zc = k->r.zc0 + h;
        double low = R * rs->rho - rs->zc; /* depth of the ring's lowest point */
        if (low > *lowest) *lowest = low;
        c->ring_end[jr] = (int)c->n;
        if (!k->leads) continue; /* nothing leads */
        double c0 = rs->zc / (R * rs->rho);
        double arcs[2][2], cut[4][2];
        if (plain) {
            if (c0 >= 1.0) continue;
            double hw = c0 <= -1.0 ? SW_PI : acos(c0);
            arcs[0][0] = -hw;
            arcs[0][1] = hw;
            int n = cut_half(arcs, 1, k->dlead, cut);
            /* rear: the side facing away from the body's motion sees the
             * surface lowered by dh of the body's speed times its share
             * facing backwards, node by node: continuous in the state, and
             * vanishing with the speed */
            for (int i = 0; i < n; i++) arc_nodes(c, rs, cut[i][0], cut[i][1], 0.0, c->dh_rear, vb[0], vb[1]);
        } else if (mode == SW_DH_FRONT) {
            /* sand piles up ahead: every leading element sees z + dh */
            double hp, hm;
            front_ends(c, rs, kf, c0, &hp, &hm);
            if (!(hp + hm > 0)) {
                c->ring_end[jr] = (int)c->n;
                continue;
            }
            arcs[0][0] = -hm;
            arcs[0][1] = hp;
            int n = cut_half(arcs, 1, k->dlead, cut);
            for (int i = 0; i < n; i++) arc_nodes(c, rs, cut[i][0], cut[i][1], kf, 0.0, 0.0, 0.0);
        }
        c->ring_end[jr] = (int)c->n;
    }
}

/* The anchors' faces (src/anchor.c), after the tube's elements.  Each
 * translates at vb plus the yaw's Omega z x (its centre - the body's). */
static void build_anchors(ctx *c, const double vb[3], double h)
{
    if (c->body_only) return;
    const sw__anchor *a = &c->anc;
    double xa[2] = {a->x_head - 0.5 * a->length, a->x_tail + 0.5 * a->length};
    double va[2][3], zl[2], zt[2];
    for (int k = 0; k < 2; k++) {
        va[k][0] = vb[0];
        va[k][1] = vb[1] + c->yaw * (xa[k] - c->xc);
        va[k][2] = 0.0;
        double vh2 = va[k][0] * va[k][0] + va[k][1] * va[k][1];
        double dh = c->mode == SW_DH_OFF ? 0.0 : c->dh_k * vh2 / SW_G;
        zl[k] = c->mode == SW_DH_FRONT ? dh : 0.0;
        zt[k] = c->mode == SW_DH_REAR ? -dh : zl[k];
    }
    size_t b = c->n;
    sw__anchor_out o = {c->nx + b, c->ny + b, c->nz + b, c->vx + b, c->vy + b, c->vz + b,
                        c->dep + b, c->area + b, c->apx, c->apy, c->apz};
    c->n += sw__anchor_elements(a, (const double(*)[3])va, h, zl, zt, c->xc, &o);
}

/* Cycle-averaged moments about the body's centre (xc, 0, h).  The tube's
 * elements at body coordinate s sit at x = s sin(alpha), but every ring's
 * force is the phase mean, the same at every s, so the x lever averages
 * to zero over the body (int_0^L (s sin a - X/2) ds = 0): only the levers
 * in y and z remain, which depend on the phase alone. */
static void moments(const ctx *c, double M[3])
{
    double mx = 0, my = 0, mz = 0, R = c->R;
    int i0 = 0;
    for (int jr = 0; jr < c->nphi && c->n_tube > 0; jr++) {
        const ring *r = &c->rc[jr].r;
        for (int i = i0; i < c->ring_end[jr]; i++) {
            double y = r->yc0 + R * c->ny[i], z = r->zc0 + R * c->nz[i];
            mx += y * c->fz[i] - z * c->fy[i];
            my += z * c->fx[i];
            mz -= y * c->fx[i];
        }
        i0 = c->ring_end[jr];
    }
    for (size_t i = c->n_tube; i < c->n; i++) {
        size_t k = i - c->n_tube;
        double x = c->apx[k], y = c->apy[k], z = c->apz[k];
        mx += y * c->fz[i] - z * c->fy[i];
        my += z * c->fx[i] - x * c->fz[i];
        mz += x * c->fy[i] - y * c->fx[i];
    }
    M[0] = mx;
    M[1] = my;
    M[2] = mz;
}

static void evaluate_yawing(ctx *c, double vx, double vy, double h, eval_out *o);

void sw__cycle_evaluate(ctx *c, double vx, double vy, double h, eval_out *o)
{
    if (c->yaw != 0.0) {
        evaluate_yawing(c, vx, vy, h, o);
        return;
    }
    double vb[3] = {vx, vy, 0.0};
    c->n = 0;
    /* rear mode: cr of arc_nodes */
    c->dh_rear = c->mode == SW_DH_REAR ? c->dh_k * sqrt(vx * vx + vy * vy) / SW_G : 0.0;
    build_tube(c, vb, h, &o->lowest);
    c->n_tube = c->n;
    build_anchors(c, vb, h);
    c->evals++;
    size_t n = c->n, nt = c->n_tube;
    sw_elements e = {c->nx, c->ny, c->nz, c->vx, c->vy, c->vz, c->dep, c->area};
    sw_drfm_forces(&c->P, nt, &e, c->fx, c->fy, c->fz);
    sw_elements ea = {c->nx + nt, c->ny + nt, c->nz + nt, c->vx + nt, c->vy + nt, c->vz + nt, c->dep + nt, c->area + nt};
    sw_drfm_forces_grazing(&c->P, n - nt, &ea, c->fx + nt, c->fy + nt, c->fz + nt);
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
    if (c->want_moments) moments(c, o->M);
    else o->M[0] = o->M[1] = o->M[2] = NAN;
}

/* Forces, power and (want_moments) moments of elements [i0, n), added. */
static void add_range(ctx *c, size_t i0, double w, double F[3], double *P)
{
    double Fx = 0, Fy = 0, Fz = 0, Pw = 0;
    for (size_t i = i0; i < c->n; i++) {
        Fx += c->fx[i];
        Fy += c->fy[i];
        Fz += c->fz[i];
        Pw -= c->fx[i] * c->vx[i] + c->fy[i] * c->vy[i] + c->fz[i] * c->vz[i];
    }
    F[0] += w * Fx;
    F[1] += w * Fy;
    F[2] += w * Fz;
    *P += w * Pw;
}

/* A yawing body (yaw rate c->yaw): a point at x moves with
 * Vb + Omega z x (r - centre), so the tube's force depends on x along the
 * body and the phase collapse no longer holds.  The body is cut into
 * SW_YAW_SLICES slices of equal length, each a phase average (the rings)
 * at its own translation Vb + Omega (x_s - xc) y; the -Omega y part is
 * taken at the ring's axis (docs/model.md).  The x lever of each slice
 * enters the moments. */
#define SW_YAW_SLICES 8
static void evaluate_yawing(ctx *c, double vx, double vy, double h, eval_out *o)
{
    double F[3] = {0, 0, 0}, P = 0, M[3] = {0, 0, 0}, X = 2.0 * c->xc, w = 1.0 / SW_YAW_SLICES;
    o->lowest = -1e300;
    c->evals++;
    for (int is = 0; is < SW_YAW_SLICES; is++) {
        double xs = X * (is + 0.5) / SW_YAW_SLICES, lever = xs - c->xc;
        double vb[3] = {vx, vy + c->yaw * lever, 0.0}, low;
        c->n = 0;
        c->dh_rear = c->mode == SW_DH_REAR ? c->dh_k * hypot(vb[0], vb[1]) / SW_G : 0.0;
        build_tube(c, vb, h, &low);
        if (low > o->lowest) o->lowest = low;
        c->n_tube = c->n;
        sw_elements e = {c->nx, c->ny, c->nz, c->vx, c->vy, c->vz, c->dep, c->area};
        sw_drfm_forces(&c->P, c->n, &e, c->fx, c->fy, c->fz);
        double Fs[3] = {0, 0, 0}, Ps = 0;
        add_range(c, 0, 1.0, Fs, &Ps);
        for (int k = 0; k < 3; k++) F[k] += w * Fs[k];
        P += w * Ps;
        if (c->want_moments) {
            double Ms[3];
            moments(c, Ms);
            M[0] += w * Ms[0];
            M[1] += w * (Ms[1] - lever * Fs[2]);
            M[2] += w * (Ms[2] + lever * Fs[1]);
        }
    }
    /* the anchors, each at its own translation */
    c->n = 0;
    c->n_tube = 0;
    double vb[3] = {vx, vy, 0.0};
    build_anchors(c, vb, h);
    sw_elements ea = {c->nx, c->ny, c->nz, c->vx, c->vy, c->vz, c->dep, c->area};
    sw_drfm_forces_grazing(&c->P, c->n, &ea, c->fx, c->fy, c->fz);
    add_range(c, 0, 1.0, F, &P);
    if (c->want_moments) {
        double Ma[3];
        moments(c, Ma);
        for (int k = 0; k < 3; k++) M[k] += Ma[k];
    }
    memcpy(o->F, F, sizeof F);
    o->power = P;
    if (c->want_moments) memcpy(o->M, M, sizeof M);
    else o->M[0] = o->M[1] = o->M[2] = NAN;
    c->rc_valid = 0; /* the ring cache holds the last slice */
}

/* Ride height carrying the weight at body velocity (vx, vy): the 1-D root
 * of Fz(h) = m g, |Fz - m g| <= tol m g (SPEC §4: Fz falls as h rises).
 * Secant steps from the guess with the last known slope; once the root is
 * bracketed, Illinois regula falsi.  Returns 0 on success, -1 when no
 * height in the physical range carries the weight. */
int sw__cycle_solve_h(ctx *c, double vx, double vy, double *h, double tol, eval_out *o)
{
    const double mg = c->mg, R = c->R;
    const double reach = fmax(fmax(R, c->anc.Ra), c->anc.foot_b);
    const double hmax = R + reach + 0.1 * R;
    const double hmin = -4.0 * R - c->anc.foot_b;
    double h0 = *h < hmax ? (*h > hmin ? *h : hmin) : hmax;
    eval_out e0, e1;
    sw__cycle_evaluate(c, vx, vy, h0, &e0);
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
        sw__cycle_evaluate(c, vx, vy, h1, &e1);
        f1 = e1.F[2] - mg;
        if (fabs(f1) <= tol * mg) {
            if (h1 != h0 && (f1 - f0) / (h1 - h0) < 0) c->dfdh = (f1 - f0) / (h1 - h0);
            *o = e1;
            *h = h1;
            return 0;
        }
        if ((f0 > 0) != (f1 > 0)) break;
        if (h1 >= hmax && f1 > 0) return -2; /* lifted off at every height */
        if ((h1 <= hmin && f1 < 0) || it > 40) return -1;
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
        sw__cycle_evaluate(c, vx, vy, hc, &ec);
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
    sw__cycle_evaluate(c, vx, vy, *h, o);
    return 0;
}

int sw__cycle_push(ctx *c, double ux, double uy, double s, double *h, double *out, eval_out *eo)
{
    if (sw__cycle_solve_h(c, s * ux, s * uy, h, c->htol, eo)) return -1;
    *out = eo->F[0] * ux + eo->F[1] * uy;
    return 0;
}

int sw_model_options_validate(const sw_model_options *o)
{
    if (!o) return sw__seterr(SW_ERR_INVALID, "model options are NULL");
    int st = sw__check_version(o->version, SW_MODEL_OPTIONS_VERSION, "sw_model_options");
    if (st) return st;
    if (o->n_phi < 4 || o->n_phi % 2 || o->n_psi < 1 || o->n_psi > SW_PSI_MAX)
        return sw__seterr(SW_ERR_RANGE, "resolution n_phi = %d, n_psi = %d: need an even n_phi >= 4 and 1 <= n_psi <= %d",
                          o->n_phi, o->n_psi, SW_PSI_MAX);
    double need = 4.0 * o->n_phi * o->n_psi + 16;
    if (need > (double)SW_MAX_ELEMENTS)
        return sw__seterr(SW_ERR_LIMIT,
                          "resolution n_phi = %d x n_psi = %d needs up to %.3g elements (%.3g GiB); the limit is %zu",
                          o->n_phi, o->n_psi, need, need * 11 * 8 / 1073741824.0, SW_MAX_ELEMENTS);
    if (o->n_dir < 4 || o->n_dir > 100000 || o->max_iter < 1 || o->max_iter > 100000 || !(o->tol > 0) || !(o->tol < 1))
        return sw__seterr(SW_ERR_RANGE, "solver options: need n_dir in [4, 100000], max_iter in [1, 100000], tol in (0, 1)");
    return SW_OK;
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
    if ((st = sw_model_options_validate(opt))) return st;
    ctx c;
    st = sw__cycle_init(&c, d, t, opt);
    if (st) return st;
    eval_out e;
    c.want_moments = 1;
    sw__cycle_evaluate(&c, vx, vy, h, &e);
    memcpy(out->force, e.F, sizeof e.F);
    memcpy(out->moment, e.M, sizeof e.M);
    out->power = e.power;
    out->sinkage = e.lowest;
    out->foot_depth = c.anc.foot_w > 0 ? c.anc.foot_b - h : NAN;
    size_t act = 0;
    for (size_t i = 0; i < c.n; i++) act += (c.fx[i] != 0 || c.fy[i] != 0 || c.fz[i] != 0);
    out->elements = act;
    sw__cycle_free(&c);
    return SW_OK;
}
