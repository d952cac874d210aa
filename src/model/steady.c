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

#include "model/anchor.h"
#include "base/internal.h"
#include "sidewind/drfm.h"
#include "sidewind/steady.h"

/* Most Gauss nodes per arc. */
#define SW_PSI_MAX 1024

/* One ring of the body tube at phase phi (SPEC §2). */
typedef struct ring {
    double g, t[3], u[3], om, kap, zc0, yc0, vw[3];
    double w_ring; /* its share of the body: L times its phase weight / 2 pi */
} ring;

/* Per-ring constants of one evaluation. */
typedef struct ring_state {
    const ring *r;
    double zc, rho, cl, sl; /* axis height; ring radius factor; cos, sin of psi_low */
    double w[3];            /* axis velocity: wave + body */
} ring_state;

/* A ring with what depends on the body velocity only. */
typedef struct ring_cache {
    ring r;
    ring_state rs;
    double dlead;
    int leads;
} ring_cache;

typedef struct ctx {
    const sw_design *d;
    const sw_terrain *ter;
    sw_drfm_params P0;  /* full terrain */
    sw_drfm_params P;   /* current: lambda scaled by tau */
    double dh_k;        /* current: k scaled by tau */
    sw_dh_mode mode;
    double A, R, L, omega, mg;
    double st, ct;
    sw__anchor anc;     /* the head and tail anchors (src/anchor.c) */
    double xc;          /* the body's centre along x, X / 2 */
    double dh_rear;     /* rear mode: k |Vb| / g at this evaluation (arc_nodes) */
    int nphi, npsi;
    size_t cap, n, n_tube; /* elements: [0, n_tube) the tube's, then the anchors' */
    double *buf; /* 11 arrays of cap */
    double *nx, *ny, *nz, *vx, *vy, *vz, *dep, *area, *fx, *fy, *fz;
    double *apx, *apy, *apz; /* anchor elements' positions about (xc, 0, h) */
    int *ring_end;      /* ring_end[j]: end of ring j's elements */
    int want_moments;
    int body_only;      /* no anchors (sw_model_options.body_only) */
    double yaw;         /* yaw rate, rad/s (yaw_balance); 0: the phase collapse holds */
    int evals;
    double dfdh;        /* last slope dFz/dh seen by solve_h */
    double htol;        /* tolerance of the inner h solve, fraction of m g */
    double *gl_x, *gl_w; /* Gauss-Legendre nodes and weights on [-1, 1], n_psi */
    double *gl_phi_x, *gl_phi_w; /* the same, n_phi / 2 */
    double sa, ca, kw;   /* sin, cos of the helix angle; 2 pi n / L */
    ring_cache *rc;      /* n_phi rings at the cached body velocity */
    double rc_vb[2], rc_p1;
    int rc_valid, rc_split;
    int limit_split;     /* stick test: phase split of the limit |Vb| -> 0 */
    int polar;           /* unknowns of residual(): polar, else Cartesian */
    int scan_ray;        /* ray_solve brackets on a ladder of speeds */
} ctx;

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

static void set_tau(ctx *c, double tau)
{
    c->P = c->P0;
    c->P.lambda_rho = c->P0.lambda_rho * tau;
    c->dh_k = c->ter->dh_k * tau;
}

static void ctx_free(ctx *c)
{
    free(c->apx);
    free(c->ring_end);
    free(c->gl_phi_x);
    free(c->gl_phi_w);
    free(c->rc);
    free(c->gl_x);
    free(c->buf);
}

static int ctx_init(ctx *c, const sw_design *d, const sw_terrain *t, const sw_model_options *o)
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
    sw__anchor_init(&c->anc, d);
    c->body_only = o->body_only != 0;
    c->xc = 0.5 * dv.axial_length;
    c->nphi = o->n_phi;
    c->npsi = o->n_psi;
    c->buf = malloc(11 * cap * sizeof(double));
    c->gl_x = malloc(2 * (size_t)c->npsi * sizeof(double));
    if (!c->buf || !c->gl_x) {
        ctx_free(c);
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
    c->gl_phi_x = malloc((size_t)c->nphi * sizeof(double));
    c->gl_phi_w = malloc((size_t)c->nphi * sizeof(double));
    c->rc = malloc((size_t)c->nphi * sizeof *c->rc);
    c->apx = malloc(3 * SW__ANCHOR_MAX_ELEMENTS * sizeof(double));
    c->ring_end = malloc((size_t)c->nphi * sizeof(int));
    if (!c->gl_phi_x || !c->gl_phi_w || !c->rc || !c->apx || !c->ring_end) {
        ctx_free(c);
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

typedef struct eval_out {
    double F[3], power, lowest;
    double M[3]; /* moments about (xc, 0, h), when c->want_moments */
} eval_out;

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

static void evaluate(ctx *c, double vx, double vy, double h, eval_out *o)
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
static int solve_h(ctx *c, double vx, double vy, double *h, double tol, eval_out *o)
{
    const double mg = c->mg, R = c->R;
    const double reach = fmax(fmax(R, c->anc.Ra), c->anc.foot_b);
    const double hmax = R + reach + 0.1 * R;
    const double hmin = -4.0 * R - c->anc.foot_b;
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
/* The state of unknowns x: Cartesian (vx/Aw, vy/Aw, h/R), or polar
 * (|V|/Aw, direction, h/R).  Polar coordinates suit the rear mode, where
 * the force depends steeply on the direction of V near V = 0 (a rotation of
 * the rear side): steep in (vx, vy), smooth in the direction. */
static void state_of(const ctx *c, const double x[3], double *vx, double *vy, double *h)
{
    double Aw = c->A * c->omega;
    if (c->polar) {
        *vx = x[0] * Aw * cos(x[1]);
        *vy = x[0] * Aw * sin(x[1]);
    } else {
        *vx = x[0] * Aw;
        *vy = x[1] * Aw;
    }
    *h = x[2] * c->R;
}

static void to_polar(double x[3])
{
    double s = hypot(x[0], x[1]), th = atan2(x[1], x[0]);
    x[0] = s;
    x[1] = th;
}

static void to_cartesian(double x[3])
{
    double s = x[0], th = x[1];
    x[0] = s * cos(th);
    x[1] = s * sin(th);
}

static int residual(ctx *c, const double x[3], double r[3], eval_out *eo)
{
    double vx, vy, h;
    state_of(c, x, &vx, &vy, &h);
    evaluate(c, vx, vy, h, eo);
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
static int newton_j(ctx *c, double x[3], double tol, int max_iter, int *iters, eval_out *eo,
                    double J[3][3], int have_j)
{
    double r[3];
    residual(c, x, r, eo);
    double nr = norm3(r);
    int fresh = 0;
    for (int it = 0; it < max_iter; it++) {
        if (nr < tol) {
            *iters += it;
            return 0;
        }
        if (it == 0 && !have_j) {
            fd_jacobian(c, x, r, J);
            fresh = 1;
        }
        double dx[3], mr[3] = {-r[0], -r[1], -r[2]};
        int ok = 0;
        if (solve3(J, mr, dx) == 0) {
            double lam = 1.0;
            for (int ls = 0; ls < 20; ls++) {
                double xn[3] = {x[0] + lam * dx[0], x[1] + lam * dx[1], x[2] + lam * dx[2]}, rn[3];
                if (c->polar && !(xn[0] > 0)) { /* the speed stays positive */
                    lam *= 0.5;
                    continue;
                }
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

static int newton(ctx *c, double x[3], double tol, int max_iter, int *iters, eval_out *eo)
{
    double J[3][3];
    return newton_j(c, x, tol, max_iter, iters, eo, J, 0);
}

/* Push along direction th at a vanishing speed eps: the horizontal force
 * along u = (cos th, sin th).  Exact: with h re-solved to carry the weight.
 * Screening (lin): at the ride height of the first direction, corrected to
 * first order for the weight residual, P - (dP/dh)/(dFz/dh) (Fz - m g),
 * with the slopes taken once in the first direction: one evaluation per
 * direction.  Screening verdicts are confirmed exactly (sw_steady_solve). */
typedef struct pusher {
    ctx *c;
    double eps, h;
    int lin, ready;
    double ratio;
} pusher;

static int push_at(pusher *p, double th, double *fu)
{
    ctx *c = p->c;
    double ux = cos(th), uy = sin(th), s = p->eps;
    eval_out eo;
    if (!p->lin || !p->ready) {
        if (ray_force(c, ux, uy, s, &p->h, fu, &eo)) return -1;
        if (p->lin) {
            eval_out e2;
            double dh = 1e-4 * c->R;
            evaluate(c, s * ux, s * uy, p->h + dh, &e2);
            double dp = (e2.F[0] * ux + e2.F[1] * uy - *fu) / dh, dz = (e2.F[2] - eo.F[2]) / dh;
            p->ratio = dz != 0.0 ? dp / dz : 0.0;
            p->ready = 1;
        }
        return 0;
    }
    evaluate(c, s * ux, s * uy, p->h, &eo);
    *fu = eo.F[0] * ux + eo.F[1] * uy - p->ratio * (eo.F[2] - c->mg);
    return 0;
}

/* Stick test (SPEC §4): at a vanishing speed eps in direction u, does the
 * net horizontal force oppose u for every u?  n_dir directions from th0
 * (where the body pushes at rest), stopping at the first positive push;
 * if none, the largest push is refined by golden-section search between
 * its neighbours.  *best: the largest push found (N), *best_th its
 * direction.  Returns 1 stuck, 0 not stuck, -1 no weight-carrying h. */
static int stick_test(ctx *c, double h, double th0, int n_dir, double eps, int screen, double *best,
                      double *best_th)
{
    pusher P = {c, eps, h, screen, 0, 0.0};
    double fu, dth = 2.0 * SW_PI / n_dir;
    *best = -INFINITY;
    *best_th = th0;
    int kbest = 0;
    for (int k = 0; k < n_dir; k++) {
        double th = th0 + dth * k;
        if (push_at(&P, th, &fu)) return -1;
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
    if (push_at(&P, x1, &f1) || push_at(&P, x2, &f2)) return -1;
    /* 8 steps narrow the bracket to 2 (0.618)^8 / n_dir of a turn (0.7 deg
     * at 24 directions); the push is flat there, its error second order */
    for (int it = 0; it < 8; it++) {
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
            if (push_at(&P, x1, &f1)) return -1;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + gr * (b - a);
            if (push_at(&P, x2, &f2)) return -1;
        }
    }
    return *best > 0 ? 0 : 1;
}

/* Bracket and solve, along direction (ux, uy), the speed where the push
 * vanishes (Illinois; loose: Newton polishes).  0 on success. */
static int ray_solve(ctx *c, double ux, double uy, double eps, double tol, double *s_out, double *h,
                     double *across)
{
    double Aw = c->A * c->omega;
    double sa = eps, sb = 1.5 * Aw, fa, fb;
    double ha = *h, hb = *h;
    eval_out ea, eb, ec;
    if (ray_force(c, ux, uy, sa, &ha, &fa, &ea)) return -1;
    if (c->scan_ray) {
        /* the push along u need not be monotone in the speed: the first
         * change from + to - on a ladder of speeds brackets a stable root */
        static const double ladder[] = {0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5};
        int found = 0;
        for (size_t i = 0; i < sizeof ladder / sizeof ladder[0]; i++) {
            double s = ladder[i] * Aw, f, hh = ha;
            eval_out eo;
            if (ray_force(c, ux, uy, s, &hh, &f, &eo)) return -1;
            if (fa > 0 && !(f > 0)) {
                sb = s;
                fb = f;
                hb = hh;
                found = 1;
                break;
            }
            sa = s;
            fa = f;
            ha = hh;
        }
        if (!found) return -1;
    } else {
        if (ray_force(c, ux, uy, sb, &hb, &fb, &eb)) return -1;
        if (!(fa > 0) || !(fb < 0)) return -1;
    }
    double hc = ha, sc = sa;
    int side = 0;
    for (int it = 0; it < 60; it++) {
        double fc;
        sc = (sa * fb - sb * fa) / (fb - fa);
        if (ray_force(c, ux, uy, sc, &hc, &fc, &ec)) return -1;
        if (fabs(fc) < tol * c->mg || fabs(sb - sa) < 1e-9 * Aw) break;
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
    if (across) *across = -ec.F[0] * uy + ec.F[1] * ux;
    return 0;
}

/* Robust fallback (SPEC §4 warns that a root finder started far away often
 * fails here): nested 1-D roots.  For a direction th, the speed s(th) where
 * the push along u vanishes (bracketed); then the direction where the
 * force across u vanishes too, bracketed between sampled directions where
 * it changes sign from + to - (a stable balance: the across force turns
 * the velocity towards it).  Both roots are continuous, so brackets hold.
 * Fills x with Cartesian unknowns; 0 on success. */
static int nested_solve_scan(ctx *c, double eps, double h, double x[3]);

static int nested_solve(ctx *c, double eps, double h, double x[3])
{
    c->scan_ray = 1;
    int r = nested_solve_scan(c, eps, h, x);
    c->scan_ray = 0;
    return r;
}

static int nested_solve_scan(ctx *c, double eps, double h, double x[3])
{
    enum { ND = 36 };
    double th[ND + 1], sv[ND + 1], hv[ND + 1], ac[ND + 1];
    int ok[ND + 1];
    double hs = h;
    for (int k = 0; k <= ND; k++) {
        if (k == ND) {
            th[k] = th[0] + 2.0 * SW_PI;
            sv[k] = sv[0];
            hv[k] = hv[0];
            ac[k] = ac[0];
            ok[k] = ok[0];
            break;
        }
        th[k] = 2.0 * SW_PI * k / ND;
        hv[k] = hs;
        ok[k] = ray_solve(c, cos(th[k]), sin(th[k]), eps, 1e-7, &sv[k], &hv[k], &ac[k]) == 0;
        if (ok[k]) hs = hv[k];
    }
    for (int k = 0; k < ND; k++) {
        if (!ok[k] || !ok[k + 1] || !(ac[k] > 0) || !(ac[k + 1] <= 0)) continue;
        double ta = th[k], tb = th[k + 1], fa = ac[k], fb = ac[k + 1], hc = hv[k], sc = sv[k];
        int side = 0;
        for (int it = 0; it < 60; it++) {
            double tc = (ta * fb - tb * fa) / (fb - fa), fc;
            if (ray_solve(c, cos(tc), sin(tc), eps, 1e-9, &sc, &hc, &fc)) break;
            double Aw = c->A * c->omega;
            x[0] = sc * cos(tc) / Aw;
            x[1] = sc * sin(tc) / Aw;
            x[2] = hc / c->R;
            if (fabs(fc) < 1e-9 * c->mg || fabs(tb - ta) < 1e-12) return 0;
            if ((fc > 0) == (fa > 0)) {
                ta = tc;
                fa = fc;
                if (side == 1) fb *= 0.5;
                side = 1;
            } else {
                tb = tc;
                fb = fc;
                if (side == -1) fa *= 0.5;
                side = -1;
            }
        }
    }
    return -1;
}

/* The starting point on the ray: x = (s u / Aw, h / R) where the push
 * along u vanishes. */
static int ray_start(ctx *c, double ux, double uy, double eps, double h, double x[3])
{
    double s, hr = h, Aw = c->A * c->omega;
    if (ray_solve(c, ux, uy, eps, 1e-2, &s, &hr, NULL)) return -1;
    x[0] = s * ux / Aw;
    x[1] = s * uy / Aw;
    x[2] = hr / c->R;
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
    if ((st = sw_model_options_validate(opt))) return st;
    ctx c;
    st = ctx_init(&c, d, t, opt);
    if (st) return st;
    eval_out e;
    c.want_moments = 1;
    evaluate(&c, vx, vy, h, &e);
    memcpy(out->force, e.F, sizeof e.F);
    memcpy(out->moment, e.M, sizeof e.M);
    out->power = e.power;
    out->sinkage = e.lowest;
    out->foot_depth = c.anc.foot_w > 0 ? c.anc.foot_b - h : NAN;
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
    o->foot_depth = c->anc.foot_w > 0 ? c->anc.foot_b - h : NAN;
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
    /* the moments at the steady state (SPEC §4) */
    eval_out em;
    c->want_moments = 1;
    evaluate(c, vx, vy, h, &em);
    c->want_moments = 0;
    o->roll_moment = em.M[0];
    o->yaw_moment = em.M[2];
    o->yaw_rate = c->yaw;
    o->turning_radius = c->yaw != 0.0 ? o->speed / fabs(c->yaw) : INFINITY;
}

/* <M_z> at the steady state with yaw rate om, by Newton from x (Cartesian
 * unknowns, updated).  0 on success. */
static int yaw_moment_at(ctx *c, double om, double x[3], const sw_model_options *opt, double *mz)
{
    c->yaw = om;
    c->rc_valid = 0;
    int it = 0;
    eval_out e;
    if (newton(c, x, opt->tol, opt->max_iter, &it, &e)) return -1;
    double vx, vy, h;
    state_of(c, x, &vx, &vy, &h);
    c->want_moments = 1;
    evaluate(c, vx, vy, h, &e);
    c->want_moments = 0;
    *mz = e.M[2];
    return 0;
}

/* --yaw free (SPEC §4): the yaw rate where <M_z> vanishes, by secant steps
 * from the moving state without yaw (x, Cartesian), each step a steady
 * state at that yaw rate.  The yaw resistance grows with the rate, so the
 * root has the sign of the moment at rest; the first step turns at a radius
 * of 20 body lengths.  Converged at |M_z| <= tol m g R.  0 on success. */
static int yaw_balance(ctx *c, double x[3], sw_steady_result *out, const sw_model_options *opt)
{
    const double mgR = c->mg * c->R, X = 2.0 * c->xc, Aw = c->A * c->omega;
    double m0 = out->yaw_moment, om0 = 0.0;
    if (!(fabs(m0) > opt->tol * mgR)) return 0;
    double om1 = (m0 > 0 ? 0.05 : -0.05) * out->speed / X, m1, x1[3] = {x[0], x[1], x[2]};
    if (yaw_moment_at(c, om1, x1, opt, &m1)) return -1;
    for (int it = 0; it < 40 && fabs(m1) > opt->tol * mgR; it++) {
        if (m1 == m0) return -1;
        double om2 = om1 - m1 * (om1 - om0) / (m1 - m0);
        double lim = 4.0 * fabs(om1 - om0) + 1e-12;
        if (om2 - om1 > lim) om2 = om1 + lim;
        if (om1 - om2 > lim) om2 = om1 - lim;
        double x2[3] = {x1[0], x1[1], x1[2]}, m2;
        if (yaw_moment_at(c, om2, x2, opt, &m2)) return -1;
        om0 = om1;
        m0 = m1;
        om1 = om2;
        m1 = m2;
        memcpy(x1, x2, sizeof x1);
    }
    if (fabs(m1) > opt->tol * mgR) return -1;
    memcpy(x, x1, sizeof x1);
    c->yaw = om1;
    eval_out e;
    double rr[3];
    residual(c, x, rr, &e);
    fill_result(c, out, x[0] * Aw, x[1] * Aw, x[2] * c->R, &e);
    return 0;
}

int sw_model_options_validate(const sw_model_options *o)
{
    if (!o) return sw__seterr(SW_ERR_INVALID, "model options are NULL");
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

/* No steady state: every state quantity is unknown (NaN), never made up;
 * what depends on the design alone stays. */
static void fill_failed(const ctx *c, sw_steady_result *o)
{
    sw_derived dv;
    sw_design_derive(&dv, c->d);
    o->converged = 0;
    o->stuck = 0;
    o->vx = o->vy = o->speed = o->heading = NAN;
    o->ride_height = o->sinkage = o->foot_depth = o->body_lengths_per_cycle = NAN;
    o->power = o->torque = o->cost_of_transport = o->torque_margin = NAN;
    o->stick_margin = o->residual = NAN;
    o->roll_moment = o->yaw_moment = o->yaw_rate = o->turning_radius = NAN;
    o->exceeds_wave_bound = 0;
    o->wave_bound = dv.wave_speed_bound;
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
    if ((st = sw_model_options_validate(opt))) return st;
    /* Two resolutions: a coarse one (half the nodes each way) screens the
     * stick test and finds the starting point; every reported number comes
     * from the full resolution (the verdict of the stick test is confirmed
     * there, and the full test is rerun whenever the two disagree). */
    sw_model_options co = *opt;
    co.n_phi = (opt->n_phi / 4) * 2;
    if (co.n_phi < 8) co.n_phi = opt->n_phi;
    co.n_psi = opt->n_psi / 2 < 4 ? opt->n_psi : opt->n_psi / 2;
    ctx c, cc;
    st = ctx_init(&c, d, t, opt);
    if (st) return st;
    st = ctx_init(&cc, d, t, &co);
    if (st) {
        ctx_free(&c);
        return st;
    }
    double Aw = c.A * c.omega, R = c.R;
    double tol = opt->tol;
    eval_out e;

    /* 1. ride height at rest (the feet carry no force at V = 0) */
    double h = R, hc;
    eval_out ec;
    int sh = solve_h(&cc, 0.0, 0.0, &h, 1e-6, &ec);
    if (!sh) sh = solve_h(&c, 0.0, 0.0, &h, 1e-11, &e);
    if (sh) {
        if (sh == -2)
            snprintf(out->message, sizeof out->message,
                     "no ride height balances the weight (%.3g N): the sand lifts the body off at every height "
                     "(the terrain correction dh_k = %.3g raises the surface by %.3g mm at the wave speed)",
                     c.mg, t->dh_k, t->dh_k * c.A * c.omega * c.A * c.omega / SW_G * 1e3);
        else
            snprintf(out->message, sizeof out->message,
                     "the sand cannot carry the weight (%.3g N): no ride height balances it", c.mg);
        st = sw__seterr(SW_ERR_NO_STEADY, "%s", out->message);
        fill_failed(&c, out);
        goto done;
    }
    /* 2. stick test (SPEC §4).  The sign test needs h only well enough that
     * the push it finds is off by much less than the margins it resolves:
     * |Fz - m g| <= 1e-4 m g moves the push by ~1e-4 m g (|dG/dh| < |dFz/dh|
     * here), against margins of 1e-2 m g.  The limit |Vb| -> 0 fixes the
     * phase split at 0 and pi. */
    double eps = 1e-6 * Aw, worst, best_dir, th0 = atan2(e.F[1], e.F[0]);
    cc.htol = c.htol = 1e-4;
    cc.limit_split = c.limit_split = 1;
    hc = h;
    int stuck = stick_test(&cc, hc, th0, opt->n_dir, eps, 1, &worst, &best_dir);
    if (stuck >= 0) {
        /* confirm exactly at full resolution in the screen's decisive
         * direction; rerun the whole test there if the verdict differs */
        c.htol = 1e-10;
        pusher P = {&c, eps, h, 0, 0, 0.0};
        double fu;
        if (push_at(&P, best_dir, &fu)) {
            stuck = -1;
        } else if ((fu > 0) == (stuck == 0)) {
            worst = fu;
        } else {
            c.htol = 1e-4;
            stuck = stick_test(&c, h, th0, opt->n_dir, eps, 0, &worst, &best_dir);
            c.htol = 1e-10;
            P.h = h;
            if (stuck == 1 && push_at(&P, best_dir, &worst)) stuck = -1;
        }
    }
    cc.limit_split = c.limit_split = 0;
    cc.rc_valid = c.rc_valid = 0;
    cc.htol = c.htol = 1e-10;
    if (stuck < 0) {
        snprintf(out->message, sizeof out->message, "the sand cannot carry the weight near rest");
        st = sw__seterr(SW_ERR_NO_STEADY, "%s", out->message);
        fill_failed(&c, out);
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
     * vanishes (coarse), then quasi-Newton in (V/Aw, h/R) at full
     * resolution.  If that fails, the route of SPEC §4: solve the
     * rate-independent model (lambda = 0, k = 0) and continue lambda and k
     * to the full model. */
    {
        double ux = cos(best_dir), uy = sin(best_dir);
        double x[3] = {0, 0, h / R};
        int iters = 0, ok = -1;
        int rate_dep = c.P0.lambda_rho > 0 || (t->dh_k > 0 && t->dh_mode != SW_DH_OFF);
        /* coarse: ray, then quasi-Newton in polar unknowns; full: Newton
         * from there, starting with the coarse Jacobian (Broyden updates
         * correct it); then the same from a ray at full resolution; then
         * Cartesian unknowns */
        double J[3][3];
        eval_out eco;
        cc.polar = c.polar = 1;
        if (ray_start(&cc, ux, uy, eps, h, x) == 0) {
            to_polar(x);
            if (newton_j(&cc, x, 1e-6, opt->max_iter, &iters, &eco, J, 0) == 0)
                ok = newton_j(&c, x, tol, opt->max_iter, &iters, &e, J, 1);
        }
        if (ok && ray_start(&c, ux, uy, eps, h, x) == 0) {
            to_polar(x);
            ok = newton(&c, x, tol, opt->max_iter, &iters, &e);
        }
        if (ok == 0) to_cartesian(x);
        cc.polar = c.polar = 0;
        if (ok && ray_start(&c, ux, uy, eps, h, x) == 0) ok = newton(&c, x, tol, opt->max_iter, &iters, &e);
        if (ok && nested_solve(&cc, eps, h, x) == 0) {
            /* polish the coarse nested root at full resolution */
            cc.polar = c.polar = 1;
            to_polar(x);
            ok = newton(&c, x, tol, opt->max_iter, &iters, &e);
            if (ok) {
                to_cartesian(x);
                c.polar = 0;
                ok = nested_solve(&c, eps, h, x);
                if (ok == 0) {
                    double rr[3];
                    residual(&c, x, rr, &e);
                    ok = norm3(rr) < 1e-6 ? 0 : -1; /* nested roots meet 1e-9 m g on two equations */
                }
            } else {
                to_cartesian(x);
            }
            cc.polar = c.polar = 0;
        }
        if (ok && rate_dep) {
            set_tau(&c, 0.0);
            ok = ray_start(&c, ux, uy, eps, h, x);
            if (ok == 0) ok = newton(&c, x, tol, opt->max_iter, &iters, &e);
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
                     "no steady motion: the robot can start (push %.3g m g at %.0f deg) but no speed and "
                     "heading balance the forces (36 headings searched); expect stick-slip",
                     -out->stick_margin / c.mg, best_dir * 180.0 / SW_PI);
            st = sw__seterr(SW_ERR_NO_STEADY, "%s", out->message);
            double rr[3];
            residual(&c, x, rr, &e);
            fill_failed(&c, out);
            out->residual = norm3(rr) * c.mg;
            goto done;
        }
        double rr[3];
        residual(&c, x, rr, &e);
        fill_result(&c, out, x[0] * Aw, x[1] * Aw, x[2] * R, &e);
        out->converged = 1;
        if (opt->yaw_free && yaw_balance(&c, x, out, opt)) {
            snprintf(out->message, sizeof out->message,
                     "no steady turn: the robot moves (%.4g mm/s without yaw) but no yaw rate balances its yaw "
                     "moment (%.3g m g R)",
                     out->speed * 1e3, out->yaw_moment / (c.mg * R));
            st = sw__seterr(SW_ERR_NO_STEADY, "%s", out->message);
            fill_failed(&c, out);
            goto done;
        }
    }
done:
    out->evaluations = c.evals + cc.evals;
    ctx_free(&c);
    ctx_free(&cc);
    return st;
}
