/* The Jacobian of the cycle-averaged force (model/cycle.c) with respect to
 * the state (v_x, v_y, h), by forward differentiation of the discrete
 * force: the same rings, arcs and Gauss nodes as sw__cycle_evaluate, each
 * carrying its derivative in the three state directions, through the
 * moving phase split, the moving arc ends (free surface, leading boundary,
 * the front mode's fixed-point ends) and the DRFM element formula.  The
 * result is the derivative of the very function the solver drives to
 * zero, so it agrees with central differences of it up to their own
 * truncation and rounding (tests/test_jacobian.c; docs/model.md
 * "Jacobian").  A file of its own: cycle.c holds the force, this file only
 * its derivative. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "model/cycle.h"

typedef sw__cycle ctx;

/* d/dstate of one ring's quantities (k: v_x, v_y, h). */
typedef struct ring_d {
    double g[3], t[3][3], u[3][3], om[3], kap[3], zc[3], wr[3];
    double rho[3], cl[3], sl[3], w[3][3], dlead[3], psil[3];
} ring_d;

/* Derivatives of the ring at phase ph (sin sp, cos cp) per unit phase. */
static void ring_dph(const ctx *c, const ring *r, double sp, double cp, ring_d *o, const double dph[3],
                     double dwr_dp1, const double dp1[3])
{
    const double sa = c->sa, ca = c->ca, g = r->g;
    double gp = ca * ca * sp * cp / g;
    double txp = -sa * gp / (g * g), tep = -ca * (cp * g - sp * gp) / (g * g);
    double omp = c->omega * ca * sa * (-sp / (g * g) - 2.0 * cp * gp / (g * g * g));
    double kapp = -c->kw * ca * sa * (-sp / (g * g * g) - 3.0 * cp * gp / (g * g * g * g));
    double zcp = -c->A * c->st * sp, Aw = c->A * c->omega;
    double vwp[3] = {0.0, -Aw * cp * c->ct, -Aw * cp * c->st};
    for (int k = 0; k < 3; k++) {
        double d = dph[k];
        o->g[k] = gp * d;
        o->t[k][0] = txp * d;
        o->t[k][1] = tep * c->ct * d;
        o->t[k][2] = tep * c->st * d;
        o->u[k][0] = -tep * d;
        o->u[k][1] = txp * c->ct * d;
        o->u[k][2] = txp * c->st * d;
        o->om[k] = omp * d;
        o->kap[k] = kapp * d;
        o->zc[k] = zcp * d + (k == 2);
        o->wr[k] = dwr_dp1 * dp1[k];
        for (int i = 0; i < 3; i++) o->w[k][i] = vwp[i] * d + (i == k && k < 2);
    }
}

/* The ring state's derivatives (rho, psi_low, the lead direction). */
static void ring_state_d(const ctx *c, const ring_cache *kc, ring_d *o)
{
    const ring *r = &kc->r;
    const ring_state *rs = &kc->rs;
    const double st = c->st, ct = c->ct, uz = r->u[2], rho = rs->rho;
    const double a = r->u[0] * rs->w[0] + r->u[1] * rs->w[1] + r->u[2] * rs->w[2];
    const double b = -st * rs->w[1] + ct * rs->w[2];
    const double Y = -a * rs->sl + b * rs->cl, X = a * rs->cl + b * rs->sl, XY = X * X + Y * Y;
    for (int k = 0; k < 3; k++) {
        double duz = o->u[k][2];
        o->rho[k] = uz * duz / rho;
        o->cl[k] = -(duz * rho - uz * o->rho[k]) / (rho * rho);
        o->sl[k] = ct * o->rho[k] / (rho * rho);
        o->psil[k] = rs->cl * o->sl[k] - rs->sl * o->cl[k];
        double da = 0, db = -st * o->w[k][1] + ct * o->w[k][2];
        for (int i = 0; i < 3; i++) da += o->u[k][i] * rs->w[i] + r->u[i] * o->w[k][i];
        double dY = -da * rs->sl - a * o->sl[k] + db * rs->cl + b * o->cl[k];
        double dX = da * rs->cl + a * o->cl[k] + db * rs->sl + b * o->sl[k];
        o->dlead[k] = XY > 0 ? (X * dY - Y * dX) / XY : 0.0;
    }
}

/* The element tangents of a block of elements (one arc, or the anchors):
 * T[q * 3 + k][i - first], q = n_x, n_y, n_z, v_x, v_y, v_z,
 * depth, area, k the state direction. */
enum { TQ = 8 };

/* d(force) of one element in one direction (the tangents a*); the base
 * quantities are those of the element (drfm.c's formula). */
typedef struct elem_base {
    double nx, ny, nz, vx, vy, vz, D, Ar, nv, hn2, ex, ey, ihe, pe, ir2, c2b, s2b, iv, q, wz, m, im, cg, sg;
    double ax, az, S, f2, s1, s2, s3, da, sp, sn, tk, act, use_n, use_v;
} elem_base;

static inline __attribute__((always_inline)) void dir_force(const sw_drfm_params *p, const elem_base *b,
                                                            const double an[3], const double av[3], double dD,
                                                            double dA, const int grazing, double g[3])
{
    const double *cf = p->coef;
    double dv2h = b->vx * av[0] + b->vy * av[1] + b->vz * av[2];
    double dnv = an[0] * b->vx + an[1] * b->vy + an[2] * b->vz + b->nx * av[0] + b->ny * av[1] + b->nz * av[2];
    double dev0 = grazing ? -av[1] : av[0], dev1 = grazing ? av[0] : av[1];
    double de0 = b->use_n != 0.0 ? an[0] : (b->use_v != 0.0 ? dev0 : 0.0);
    double de1 = b->use_n != 0.0 ? an[1] : (b->use_v != 0.0 ? dev1 : 0.0);
    double ed = b->ex * de0 + b->ey * de1, dex = (de0 - b->ex * ed) * b->ihe, dey = (de1 - b->ey * ed) * b->ihe;
    double dpe = an[0] * b->ex + b->nx * dex + an[1] * b->ey + b->ny * dey;
    double dr2 = 2.0 * (b->pe * dpe + b->nz * an[2]);
    double dc2b = (2.0 * (b->nz * an[2] - b->pe * dpe) - b->c2b * dr2) * b->ir2;
    double ds2b = (-2.0 * (dpe * b->nz + b->pe * an[2]) - b->s2b * dr2) * b->ir2;
    double div = -b->iv * b->iv * b->iv * dv2h;
    double dq = (av[0] * b->ex + b->vx * dex + av[1] * b->ey + b->vy * dey) * b->iv +
                (b->vx * b->ex + b->vy * b->ey) * div;
    double dw1 = (av[0] * b->ey + b->vx * dey - av[1] * b->ex - b->vy * dex) * b->iv +
                 (b->vx * b->ey - b->vy * b->ex) * div;
    double dwz = av[2] * b->iv + b->vz * div;
    double dm2 = 2.0 * (b->q * dq + b->wz * dwz), dm = 0.5 * dm2 * b->im;
    double dcg = (dq - b->cg * dm) * b->im, dsg = (-dwz - b->sg * dm) * b->im;
    double cg = b->cg, sg = b->sg, c2b = b->c2b, s2b = b->s2b;
    double ds2bg = ds2b * cg + s2b * dcg + dc2b * sg + c2b * dsg;
    double dc2bg = dc2b * cg + c2b * dcg - ds2b * sg - s2b * dsg;
    double dsg2b = dsg * c2b + sg * dc2b - dcg * s2b - cg * ds2b;
    double dcg2b = dcg * c2b + cg * dc2b + dsg * s2b + sg * ds2b;
    double daz = cf[SW_A10] * dc2b + cf[SW_B11] * ds2bg + cf[SW_B01] * dsg + cf[SW_BM11] * dsg2b;
    double dax = cf[SW_C11] * dc2bg + cf[SW_C01] * dcg + cf[SW_CM11] * dcg2b + cf[SW_D10] * ds2b;
    double df2 = p->inv_f2max * ((1.0 + p->C / b->S) * dm - p->C * b->m * 0.5 * dm2 / (b->S * b->S * b->S));
    double ds1 = grazing ? 0.0 : -dw1 * p->ax00, ds2 = -(df2 * b->ax + b->f2 * dax);
    double ds3 = df2 * b->az + b->f2 * daz;
    double dda = dD * b->Ar + b->D * dA, dsp = p->lambda_rho * (dnv * b->Ar + b->nv * dA);
    double ex = b->ex, ey = b->ey, s1 = b->s1, s2 = b->s2, da = b->da, sp = b->sp;
    g[0] = b->act * ((ds1 * ey + s1 * dey + ds2 * ex + s2 * dex) * da + (s1 * ey + s2 * ex) * dda - dsp * b->vx -
                     sp * av[0]);
    g[1] = b->act * ((-ds1 * ex - s1 * dex + ds2 * ey + s2 * dey) * da + (-s1 * ex + s2 * ey) * dda -
                     dsp * b->vy - sp * av[1]);
    g[2] = b->act * (ds3 * da + b->s3 * dda - dsp * b->vz - sp * av[2]);
    if (grazing) {
        double K0 = p->K0, nz = b->nz;
        double dsn = p->rho_g * (dD * (K0 * b->hn2 + nz * nz) +
                                 b->D * (2.0 * K0 * (b->nx * an[0] + b->ny * an[1]) + 2.0 * nz * an[2]));
        double dtk = -p->wall_mu * (dsn * b->Ar * b->iv + b->sn * dA * b->iv + b->sn * b->Ar * div);
        double n3[3] = {b->nx, b->ny, nz}, v3[3] = {b->vx, b->vy, b->vz};
        for (int i = 0; i < 3; i++)
            g[i] += dtk * (v3[i] - b->nv * n3[i]) + b->tk * (av[i] - dnv * n3[i] - b->nv * an[i]);
    }
}

/* d(sum of the forces of elements [i0, i1)) / d(state), added to J: the
 * DRFM element formula of model/drfm.c, differentiated; T the tangents. */
static inline __attribute__((always_inline)) void jac_kernel(const sw_drfm_params *p, const ctx *c, size_t i0,
                                                             size_t i1, double *const *T, const int grazing,
                                                             double J[3][3])
{
    const double *cf = p->coef;
    double j00 = 0, j01 = 0, j02 = 0, j10 = 0, j11 = 0, j12 = 0, j20 = 0, j21 = 0, j22 = 0;
    for (size_t i = i0; i < i1; i++) {
        const size_t t = i - i0;
        elem_base b;
        b.nx = c->nx[i], b.ny = c->ny[i], b.nz = c->nz[i];
        b.vx = c->vx[i], b.vy = c->vy[i], b.vz = c->vz[i];
        b.D = c->dep[i], b.Ar = c->area[i];
        double v2 = b.vx * b.vx + b.vy * b.vy + b.vz * b.vz;
        b.nv = b.nx * b.vx + b.ny * b.vy + b.nz * b.vz;
        b.hn2 = b.nx * b.nx + b.ny * b.ny;
        double hv2 = b.vx * b.vx + b.vy * b.vy;
        int use_n = b.hn2 > 1e-12, use_v = hv2 > 1e-12 * v2;
        b.use_n = use_n;
        b.use_v = use_v;
        double gv0 = grazing ? -b.vy : b.vx, gv1 = grazing ? b.vx : b.vy;
        double e0 = use_n ? b.nx : (use_v ? gv0 : 1.0), e1 = use_n ? b.ny : (use_v ? gv1 : 0.0);
        double he = sqrt(e0 * e0 + e1 * e1);
        b.ihe = 1.0 / he;
        b.ex = e0 * b.ihe;
        b.ey = e1 * b.ihe;
        b.pe = b.nx * b.ex + b.ny * b.ey;
        b.ir2 = 1.0 / (b.pe * b.pe + b.nz * b.nz);
        b.c2b = (b.nz * b.nz - b.pe * b.pe) * b.ir2;
        b.s2b = -2.0 * b.pe * b.nz * b.ir2;
        int live = (v2 > 0.0) & (b.Ar > 0.0) & (b.D > 0.0);
        b.iv = live ? 1.0 / sqrt(v2) : 0.0;
        b.q = (b.vx * b.ex + b.vy * b.ey) * b.iv;
        double w1 = (b.vx * b.ey - b.vy * b.ex) * b.iv;
        b.wz = b.vz * b.iv;
        double m2 = b.q * b.q + b.wz * b.wz;
        b.m = sqrt(m2);
        int has_m = m2 > 1e-30;
        b.im = has_m ? 1.0 / b.m : 0.0;
        b.cg = has_m ? b.q * b.im : 1.0;
        b.sg = -b.wz * b.im;
        double s2bg = b.s2b * b.cg + b.c2b * b.sg, c2bg = b.c2b * b.cg - b.s2b * b.sg;
        double sg2b = b.sg * b.c2b - b.cg * b.s2b, cg2b = b.cg * b.c2b + b.sg * b.s2b;
        b.az = cf[SW_A00] + cf[SW_A10] * b.c2b + cf[SW_B11] * s2bg + cf[SW_B01] * b.sg + cf[SW_BM11] * sg2b;
        b.ax = cf[SW_C11] * c2bg + cf[SW_C01] * b.cg + cf[SW_CM11] * cg2b + cf[SW_D10] * b.s2b;
        b.S = sqrt(p->tan2_gamma0 + m2);
        b.f2 = (1.0 + p->C / b.S) * b.m * p->inv_f2max;
        b.s1 = grazing ? 0.0 : -w1 * p->ax00;
        b.s2 = -b.f2 * b.ax;
        b.s3 = b.f2 * b.az;
        b.da = b.D * b.Ar;
        b.sp = p->lambda_rho * b.nv * b.Ar;
        b.act = live && b.nv > 0.0 ? 1.0 : 0.0;
        b.sn = p->rho_g * b.D * (p->K0 * b.hn2 + b.nz * b.nz);
        b.tk = live ? -p->wall_mu * b.sn * b.Ar * b.iv : 0.0;
        double g0[3], g1[3], g2[3];
        double an0[3] = {T[0][t], T[3][t], T[6][t]}, av0[3] = {T[9][t], T[12][t], T[15][t]};
        double an1[3] = {T[1][t], T[4][t], T[7][t]}, av1[3] = {T[10][t], T[13][t], T[16][t]};
        double an2[3] = {T[2][t], T[5][t], T[8][t]}, av2[3] = {T[11][t], T[14][t], T[17][t]};
        dir_force(p, &b, an0, av0, T[18][t], T[21][t], grazing, g0);
        dir_force(p, &b, an1, av1, T[19][t], T[22][t], grazing, g1);
        dir_force(p, &b, an2, av2, T[20][t], T[23][t], grazing, g2);
        if (!live) g0[0] = g0[1] = g0[2] = g1[0] = g1[1] = g1[2] = g2[0] = g2[1] = g2[2] = 0.0;
        j00 += g0[0], j10 += g0[1], j20 += g0[2];
        j01 += g1[0], j11 += g1[1], j21 += g1[2];
        j02 += g2[0], j12 += g2[1], j22 += g2[2];
    }
    J[0][0] += j00, J[0][1] += j01, J[0][2] += j02;
    J[1][0] += j10, J[1][1] += j11, J[1][2] += j12;
    J[2][0] += j20, J[2][1] += j21, J[2][2] += j22;
}

static void jac_tube(const ctx *c, size_t i0, size_t i1, double *const *T, double J[3][3])
{
    jac_kernel(&c->P, c, i0, i1, T, 0, J);
}

static void jac_grazing(const ctx *c, size_t i0, size_t i1, double *const *T, double J[3][3])
{
    jac_kernel(&c->P, c, i0, i1, T, 1, J);
}

/* Half circles about d (tangent dd) cut from intervals in[] with tangents
 * din[], as cut_half in cycle.c: out, dout. */
static int cut_half_d(double in[][2], double din[][2][3], int n, double d, const double dd[3], double out[][2],
                      double dout[][2][3])
{
    int m = 0;
    for (int i = 0; i < n; i++)
        for (int k = -1; k <= 1; k++) {
            double lo = d - 0.5 * SW_PI + 2.0 * SW_PI * k, hi = lo + SW_PI;
            int lo_in = lo < in[i][0], hi_in = hi > in[i][1];
            if (lo_in) lo = in[i][0];
            if (hi_in) hi = in[i][1];
            if (hi > lo) {
                out[m][0] = lo;
                out[m][1] = hi;
                for (int j = 0; j < 3; j++) {
                    dout[m][0][j] = lo_in ? din[i][0][j] : dd[j];
                    dout[m][1][j] = hi_in ? din[i][1][j] : dd[j];
                }
                m++;
            }
        }
    return m;
}

/* The tangents of the elements [*idx, *idx + n_psi) of the arc [p, q]
 * (half width hw; made by arc_nodes), each element's force derivative
 * added to J.  cps, sps of a node come back from its normal (u, w are
 * orthonormal), gw R g hw w_ring from its area. */
static void arc_jac(const ctx *c, const ring_cache *kc, const ring_d *rd, double hw, const double dp[3],
                    const double dq[3], double kf, double cr, const double dcr[3], const double vb[3], size_t *idx,
                    double *const *T, double J[3][3])
{
    const ring *r = &kc->r;
    const double R = c->R, st = c->st, ct = c->ct;
    const size_t e0 = *idx, tc = (size_t)(T[1] - T[0]);
    const int m = c->npsi;
    /* per direction: dpsi = a + b x (the node's Gauss abscissa x), the
     * ring's constants */
    double a[3], b[3], lg[3], dk[3];
    for (int k = 0; k < 3; k++) {
        a[k] = rd->psil[k] + 0.5 * (dp[k] + dq[k]);
        b[k] = 0.5 * (dq[k] - dp[k]);
        lg[k] = rd->g[k] / r->g + rd->wr[k] / r->w_ring + b[k] / hw;
        dk[k] = rd->kap[k];
    }
    const double u0 = r->u[0], u1 = r->u[1], u2 = r->u[2], t0 = r->t[0], t1 = r->t[1], t2 = r->t[2];
    const double om = r->om, kap = r->kap, bx = vb[0], by = vb[1];
    const double *restrict Nx = c->nx + e0, *restrict Ny = c->ny + e0, *restrict Nz = c->nz + e0;
    const double *restrict Vx = c->vx + e0, *restrict Vy = c->vy + e0;
    const double *restrict Dp = c->dep + e0, *restrict Ar = c->area + e0, *restrict gx = c->gl_x;
    double *restrict tb = T[0];
    for (int k = 0; k < 3; k++) {
        const double ak = a[k], bk = b[k], lgk = lg[k], dkk = dk[k], dom = rd->om[k], dzc = rd->zc[k];
        const double du0 = rd->u[k][0], du1 = rd->u[k][1], du2 = rd->u[k][2];
        const double dw0 = rd->w[k][0], dw1 = rd->w[k][1], dw2 = rd->w[k][2];
        const double dt0 = rd->t[k][0], dt1 = rd->t[k][1], dt2 = rd->t[k][2];
        const double dcrk = dcr[k], ex = k == 0 ? 1.0 : 0.0, ey = k == 1 ? 1.0 : 0.0;
#pragma GCC ivdep
        for (int i = 0; i < m; i++) {
            double nx = Nx[i], ny = Ny[i], nz = Nz[i];
            double cps = nx * u0 + ny * u1 + nz * u2, sps = -ny * st + nz * ct;
            double tw = R * om * cps, back = -(nx * bx + ny * by);
            double base = Ar[i] / (1.0 - kap * R * cps);
            double dpsi = ak + bk * gx[i], dc = -sps * dpsi, ds = cps * dpsi;
            double dnx = dc * u0 + cps * du0, dny = dc * u1 + cps * du1 - ds * st, dnz = dc * u2 + cps * du2 + ds * ct;
            double dtw = R * (dom * cps + om * dc);
            double dvx = dw0 + dtw * t0 + tw * dt0, dvy = dw1 + dtw * t1 + tw * dt1, dvz = dw2 + dtw * t2 + tw * dt2;
            double dback = -(dnx * bx + dny * by) - (ex * nx + ey * ny);
            double dD = -(dzc + R * dnz) + 2.0 * kf * (Vx[i] * dvx + Vy[i] * dvy) -
                        (back > 0.0 ? dcrk * back + cr * dback : 0.0);
            tb[(size_t)(0 + k) * tc + i] = dnx;
            tb[(size_t)(3 + k) * tc + i] = dny;
            tb[(size_t)(6 + k) * tc + i] = dnz;
            tb[(size_t)(9 + k) * tc + i] = dvx;
            tb[(size_t)(12 + k) * tc + i] = dvy;
            tb[(size_t)(15 + k) * tc + i] = dvz;
            tb[(size_t)(18 + k) * tc + i] = Dp[i] > 0.0 ? dD : 0.0;
            tb[(size_t)(21 + k) * tc + i] = Ar[i] * lgk - base * R * (dkk * cps + kap * dc);
        }
    }
    *idx = e0 + (size_t)m;
    jac_tube(c, e0, *idx, T, J);
}

/* front_ends of cycle.c with the tangents of its three fixed-point steps;
 * returns 0 where the ring is out of reach (no arc). */
static int front_ends_d(const ctx *c, const ring_cache *kc, const ring_d *rd, double kf, double c0,
                        const double dc0[3], double e[2], double de[2][3])
{
    const ring *r = &kc->r;
    const ring_state *rs = &kc->rs;
    const double R = c->R, inv = 1.0 / (R * rs->rho);
    double wh = sqrt(rs->w[0] * rs->w[0] + rs->w[1] * rs->w[1]) + R * fabs(r->om);
    if (c0 - kf * wh * wh * inv >= 1.0) return 0;
    double x[2], dx[2][3];
    for (int s = 0; s < 2; s++) {
        int cl = c0 > 1.0 || c0 < -1.0;
        x[s] = c0 > 1.0 ? 1.0 : (c0 < -1.0 ? -1.0 : c0);
        for (int k = 0; k < 3; k++) dx[s][k] = cl ? 0.0 : dc0[k];
    }
    for (int it = 0; it < 3; it++)
        for (int s = 0; s < 2; s++) {
            double cc = x[s], sq = sqrt(1.0 - cc * cc), sc = s == 0 ? sq : -sq;
            double cps = rs->cl * cc - rs->sl * sc, tw = R * r->om * cps;
            double vx = rs->w[0] + tw * r->t[0], vy = rs->w[1] + tw * r->t[1];
            double num = rs->zc - kf * (vx * vx + vy * vy), xn = num * inv;
            int clamp = xn > 1.0 || xn < -1.0;
            for (int k = 0; k < 3; k++) {
                double dsc = sq > 0.0 ? -cc * dx[s][k] / sc : 0.0;
                double dcps = rd->cl[k] * cc + rs->cl * dx[s][k] - rd->sl[k] * sc - rs->sl * dsc;
                double dtw = R * (rd->om[k] * cps + r->om * dcps);
                double dvx = rd->w[k][0] + dtw * r->t[0] + tw * rd->t[k][0];
                double dvy = rd->w[k][1] + dtw * r->t[1] + tw * rd->t[k][1];
                double dnum = rd->zc[k] - 2.0 * kf * (vx * dvx + vy * dvy);
                dx[s][k] = clamp ? 0.0 : dnum * inv - num * inv * rd->rho[k] / rs->rho;
            }
            x[s] = xn > 1.0 ? 1.0 : (xn < -1.0 ? -1.0 : xn);
        }
    /* e[0] = hp (the + side), e[1] = hm */
    for (int s = 0; s < 2; s++) {
        e[s] = acos(x[s]);
        double sq = sqrt(1.0 - x[s] * x[s]);
        for (int k = 0; k < 3; k++) de[s][k] = sq > 0.0 ? -dx[s][k] / sq : 0.0;
    }
    return e[0] + e[1] > 0;
}

/* The ring's derivatives at state vb: through the phase split (p1 moves
 * with vb) and the axis velocity w = v_wave + vb. */
static void ring_derivs(const ctx *c, int jr, const double dp1[3], ring_d *rd)
{
    const ring_cache *kc = &c->rc[jr];
    int half_n = c->nphi / 2;
    double dph[3] = {0, 0, 0}, dwr = 0.0;
    if (c->rc_split && !c->limit_split) {
        int part = jr / half_n, i = jr % half_n;
        double xi = c->gl_phi_x[i], wi = c->gl_phi_w[i];
        for (int k = 0; k < 3; k++) dph[k] = (part ? xi : -xi) * dp1[k];
        dwr = c->L * (part ? wi : -wi) / (2.0 * SW_PI);
    }
    ring_dph(c, &kc->r, kc->r.sp, kc->r.cp, rd, dph, dwr, dp1);
    ring_state_d(c, kc, rd);
}

/* The tube's elements' derivatives, ring by ring, as build_tube made
 * them; 0, or -1 where the elements do not match (never expected). */
static int tube_jac(ctx *c, const double vb[3], double *const *T, double J[3][3])
{
    const double R = c->R;
    const int mode = c->mode, dh_on = c->dh_k > 0 && mode != SW_DH_OFF;
    const int plain = !dh_on || mode == SW_DH_REAR;
    const double kf = c->dh_k / SW_G;
    double dp1[3] = {0, 0, 0};
    if (c->rc_split && !c->limit_split) {
        double den = c->A * c->omega * c->sa - c->ca * vb[0];
        double q = c->sa * c->ct * vb[1] / den, iq = 1.0 / sqrt(1.0 - q * q);
        dp1[0] = c->sa * c->ct * vb[1] * c->ca / (den * den) * iq;
        dp1[1] = c->sa * c->ct / den * iq;
    }
    double sv = sqrt(vb[0] * vb[0] + vb[1] * vb[1]), dcr[3] = {0, 0, 0};
    if (mode == SW_DH_REAR && sv > 0)
        for (int k = 0; k < 2; k++) dcr[k] = c->dh_k * vb[k] / (sv * SW_G);
    const double zero[3] = {0, 0, 0};
    size_t idx = 0;
    for (int jr = 0; jr < c->nphi; jr++) {
        ring_cache *k = &c->rc[jr];
        ring_state *rs = &k->rs;
        if (!k->leads) continue;
        double c0 = rs->zc / (R * rs->rho);
        ring_d rd;
        ring_derivs(c, jr, dp1, &rd);
        double dc0[3];
        for (int j = 0; j < 3; j++) dc0[j] = (rd.zc[j] - rs->zc * rd.rho[j] / rs->rho) / (R * rs->rho);
        double arcs[1][2], darcs[1][2][3], cut[4][2], dcut[4][2][3];
        int n;
        if (plain) {
            if (c0 >= 1.0) continue;
            double hw = c0 <= -1.0 ? SW_PI : acos(c0), sq = sqrt(1.0 - c0 * c0);
            arcs[0][0] = -hw;
            arcs[0][1] = hw;
            for (int j = 0; j < 3; j++) {
                double d = c0 <= -1.0 ? 0.0 : -dc0[j] / sq;
                darcs[0][0][j] = -d;
                darcs[0][1][j] = d;
            }
        } else if (mode == SW_DH_FRONT) {
            double e[2], de[2][3];
            if (!front_ends_d(c, k, &rd, kf, c0, dc0, e, de)) continue;
            arcs[0][0] = -e[1];
            arcs[0][1] = e[0];
            for (int j = 0; j < 3; j++) {
                darcs[0][0][j] = -de[1][j];
                darcs[0][1][j] = de[0][j];
            }
        } else {
            continue;
        }
        n = cut_half_d(arcs, darcs, 1, k->dlead, rd.dlead, cut, dcut);
        for (int i = 0; i < n; i++) {
            if (idx + (size_t)c->npsi > c->n_tube) return -1;
            arc_jac(c, k, &rd, 0.5 * (cut[i][1] - cut[i][0]), dcut[i][0], dcut[i][1], plain ? 0.0 : kf,
                    plain ? c->dh_rear : 0.0, plain ? dcr : zero, vb, &idx, T, J);
        }
        if ((int)idx != c->ring_end[jr]) return -1;
    }
    return idx == c->n_tube ? 0 : -1;
}

/* Elements per tangent block: an arc's n_psi or the anchors'. */
static size_t jac_tcap(const ctx *c)
{
    return c->npsi > SW__ANCHOR_MAX_ELEMENTS ? (size_t)c->npsi : SW__ANCHOR_MAX_ELEMENTS;
}

/* The anchors' elements' derivatives.  A face translates at vb (dv = the
 * unit vectors, dn = 0), and its submerged area and mean depth depend on
 * the state only through the level zs of the surface it meets, relative to
 * the axis: zs = zl - h + (zt - zl) max(0, back), back = -n.vb / |vb|
 * (model/anchor.c), differentiated here in closed form.  The polygon
 * clipping's d(area)/dzs and d(depth)/dzs are central differences of
 * sw__anchor_elements in h at the state's velocity (a shift of every zs):
 * the clipped area is quadratic in zs between polygon vertices (exact
 * there), the centroid depth smooth (truncation ~ (dz / R)^2 = 1e-12).
 * -1 where the faces differ between the three levels (a face at the
 * surface, a kink). */
static int anchor_jac(ctx *c, const double vb[3], double h, double *const *T, double J[3][3])
{
    if (c->body_only || c->n == c->n_tube) return 0;
    enum { MX = SW__ANCHOR_MAX_ELEMENTS };
    const sw__anchor *a = &c->anc;
    const size_t nt = c->n_tube, na = c->n - nt;
    double vh2 = vb[0] * vb[0] + vb[1] * vb[1];
    double dh = c->mode == SW_DH_OFF ? 0.0 : c->dh_k * vh2 / SW_G;
    double zl = c->mode == SW_DH_FRONT ? dh : 0.0, zt = c->mode == SW_DH_REAR ? -dh : zl;
    double ddh[3] = {0, 0, 0}, dzl[3], dzt[3];
    for (int k = 0; k < 2 && c->mode != SW_DH_OFF; k++) ddh[k] = 2.0 * c->dh_k * vb[k] / SW_G;
    for (int k = 0; k < 3; k++) {
        dzl[k] = c->mode == SW_DH_FRONT ? ddh[k] : 0.0;
        dzt[k] = c->mode == SW_DH_REAR ? -ddh[k] : dzl[k];
    }
    /* the faces at h -+ dz (zs +- dz) */
    /* the clipping at both levels, after the tangents in c->tg */
    double (*buf)[11][MX] = (double (*)[11][MX])(c->tg + 3 * TQ * jac_tcap(c));
    const double dz = 1e-6 * c->R;
    double va[2][3] = {{vb[0], vb[1], 0.0}, {vb[0], vb[1], 0.0}}, zla[2] = {zl, zl}, zta[2] = {zt, zt};
    for (int s = 0; s < 2; s++) {
        double *b[11];
        for (int i = 0; i < 11; i++) b[i] = buf[s][i];
        sw__anchor_out o = {b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7], b[8], b[9], b[10]};
        size_t m = sw__anchor_elements(a, (const double(*)[3])va, s ? h + dz : h - dz, zla, zta, c->xc, &o);
        if (m != na) return -1;
        for (size_t i = 0; i < na; i++)
            if (b[0][i] != c->nx[nt + i] || b[1][i] != c->ny[nt + i] || b[2][i] != c->nz[nt + i]) return -1;
    }
    double sv = sqrt(vh2), iv = sv > 0 ? 1.0 / sv : 0.0;
    for (size_t i = 0; i < na; i++) {
        size_t e = nt + i;
        double n[3] = {c->nx[e], c->ny[e], c->nz[e]};
        double nvb = n[0] * vb[0] + n[1] * vb[1], back = -nvb * iv, bk = back > 0 ? back : 0.0;
        double dDz = (buf[0][6][i] - buf[1][6][i]) / (2.0 * dz), dAz = (buf[0][7][i] - buf[1][7][i]) / (2.0 * dz);
        for (int k = 0; k < 3; k++) {
            double dback = k < 2 ? -n[k] * iv + nvb * vb[k] * iv * iv * iv : 0.0;
            double dzs = dzl[k] - (k == 2) + (dzt[k] - dzl[k]) * bk + (back > 0 ? (zt - zl) * dback : 0.0);
            T[18 + k][i] = dDz * dzs;
            T[21 + k][i] = dAz * dzs;
            for (int j = 0; j < 3; j++) {
                T[j * 3 + k][i] = 0.0;                         /* flat faces: n fixed */
                T[9 + j * 3 + k][i] = j == k && k < 2 ? 1.0 : 0.0; /* v = vb */
            }
        }
    }
    jac_grazing(c, nt, nt + na, T, J);
    return 0;
}

int sw__cycle_evaluate_jac(ctx *c, double vx, double vy, double h, sw__cycle_out *o, double J[3][3])
{
    if (c->yaw != 0.0) return -1;
    sw__cycle_evaluate(c, vx, vy, h, o);
    memset(J, 0, 9 * sizeof(double));
    /* tangents for one block at a time: an arc (n_psi) or the anchors */
    size_t tcap = jac_tcap(c);
    if (!c->tg && !(c->tg = sw__malloc((3 * TQ * tcap + 2 * 11 * SW__ANCHOR_MAX_ELEMENTS) * sizeof(double)))) return -1;
    double *T[3 * TQ];
    for (int q = 0; q < 3 * TQ; q++) T[q] = c->tg + (size_t)q * tcap;
    double vb[3] = {vx, vy, 0.0};
    if (tube_jac(c, vb, T, J) || anchor_jac(c, vb, h, T, J)) return -1;
    return 0;
}
