/* The steady state of the robot (SPEC §4): the body velocity and ride
 * height at which the cycle-averaged horizontal force vanishes and the
 * weight is carried, or "stuck" when no direction moves; with a free yaw
 * rate, also <M_z> = 0.  The force at one state is model/cycle.c; the
 * model choices are listed there and argued in docs/model.md. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "model/cycle.h"
#include "model/steady.h"

typedef sw__cycle ctx;
typedef sw__cycle_out eval_out;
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
    sw__cycle_evaluate(c, vx, vy, h, eo);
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

/* The Jacobian of residual() at x: analytic (model/cycle_jac.c), through
 * the unknowns' scaling (and the polar map); a forward difference where
 * the analytic one is not available (a yawing body, a face at the
 * surface). */
static void jacobian(ctx *c, const double x[3], const double r[3], double J[3][3])
{
    double vx, vy, h, JF[3][3];
    state_of(c, x, &vx, &vy, &h);
    eval_out eo;
    if (sw__cycle_evaluate_jac(c, vx, vy, h, &eo, JF)) {
        fd_jacobian(c, x, r, J);
        return;
    }
    /* d(vx, vy, h) / dx */
    double Aw = c->A * c->omega, D[3][3] = {{Aw, 0, 0}, {0, Aw, 0}, {0, 0, c->R}};
    if (c->polar) {
        double cs = cos(x[1]), sn = sin(x[1]);
        D[0][0] = Aw * cs;
        D[0][1] = -x[0] * Aw * sn;
        D[1][0] = Aw * sn;
        D[1][1] = x[0] * Aw * cs;
    }
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 3; k++)
            J[i][k] = (JF[i][0] * D[0][k] + JF[i][1] * D[1][k] + JF[i][2] * D[2][k]) / c->mg;
}

/* Steps over which Newton must at least halve the residual (newton_j). */
#define STALL_WINDOW 10

/* Damped quasi-Newton on the 3 x 3 system from x (in place): a forward-
 * difference Jacobian, Broyden updates while steps succeed, a fresh
 * Jacobian when the line search fails, backtracking on |r|. */
static int newton_j(ctx *c, double x[3], double tol, int max_iter, int *iters, eval_out *eo,
                    double J[3][3], int have_j)
{
    double r[3];
    residual(c, x, r, eo);
    double nr = norm3(r), hist[STALL_WINDOW];
    int fresh = 0;
    for (int it = 0; it < max_iter; it++) {
        if (nr < tol) {
            *iters += it;
            return 0;
        }
        /* stalled far from the root: less than halved over the last
         * STALL_WINDOW steps (at that pace max_iter steps gain at most
         * 2^6: this route cannot reach tol), where the force is not rough
         * (above 1e3 tol); the next route starts instead of ~20 line-search
         * evaluations a step */
        if (it >= STALL_WINDOW && nr > 0.5 * hist[it % STALL_WINDOW] && nr > 1e3 * tol) {
            *iters += it;
            return -1;
        }
        hist[it % STALL_WINDOW] = nr;
        if (it == 0 && !have_j) {
            jacobian(c, x, r, J);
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
            jacobian(c, x, r, J);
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

/* Bracket and solve, along direction (ux, uy), the speed where the push
 * vanishes (Illinois; loose: Newton polishes).  0 on success. */
static int ray_solve(ctx *c, double ux, double uy, double eps, double tol, double *s_out, double *h,
                     double *across)
{
    double Aw = c->A * c->omega;
    double sa = eps, sb = 1.5 * Aw, fa, fb;
    double ha = *h, hb = *h;
    eval_out ea, eb, ec;
    if (sw__cycle_push(c, ux, uy, sa, &ha, &fa, &ea)) return -1;
    if (c->scan_ray) {
        /* the push along u need not be monotone in the speed: the first
         * change from + to - on a ladder of speeds brackets a stable root */
        static const double ladder[] = {0.02, 0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5};
        int found = 0;
        for (size_t i = 0; i < sizeof ladder / sizeof ladder[0]; i++) {
            double s = ladder[i] * Aw, f, hh = ha;
            eval_out eo;
            if (sw__cycle_push(c, ux, uy, s, &hh, &f, &eo)) return -1;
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
        if (sw__cycle_push(c, ux, uy, sb, &hb, &fb, &eb)) return -1;
        if (!(fa > 0) || !(fb < 0)) return -1;
    }
    double hc = ha, sc = sa;
    int side = 0;
    for (int it = 0; it < 60; it++) {
        double fc;
        sc = (sa * fb - sb * fa) / (fb - fa);
        if (sw__cycle_push(c, ux, uy, sc, &hc, &fc, &ec)) return -1;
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
        /* the scan wants the sign of the across force at each heading's
         * root: the root to 1e-5 m g of the push, the weight to 1e-6 m g
         * (the across force moves by about as much); the brackets are
         * solved tight below */
        double ht = c->htol;
        c->htol = 1e-6;
        ok[k] = ray_solve(c, cos(th[k]), sin(th[k]), eps, 1e-5, &sv[k], &hv[k], &ac[k]) == 0;
        c->htol = ht;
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
    double s, hr = h, Aw = c->A * c->omega, ht = c->htol;
    /* a root to 1e-2 m g of the push needs the weight carried to no better
     * than 1e-4 m g (it moves the push by about as much: stick_verdict) */
    c->htol = 1e-4;
    int st = ray_solve(c, ux, uy, eps, 1e-2, &s, &hr, NULL);
    c->htol = ht;
    if (st) return -1;
    x[0] = s * ux / Aw;
    x[1] = s * uy / Aw;
    x[2] = hr / c->R;
    return 0;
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
    /* the moments at the steady state (SPEC §4): e's when it has them */
    eval_out em = *e;
    if (isnan(e->M[0])) {
        c->want_moments = 1;
        sw__cycle_evaluate(c, vx, vy, h, &em);
        c->want_moments = 0;
    }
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
    sw__cycle_evaluate(c, vx, vy, h, &e);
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

/* Step 3 of sw_steady_solve, moving: along the ray of the strongest push
 * (best_dir) to where the push vanishes (coarse, cc), then quasi-Newton in
 * (V/Aw, h/R) at full resolution (c).  If that fails, the route of SPEC §4:
 * solve the rate-independent model (lambda = 0, k = 0) and continue lambda
 * and k to the full model.  0 with the state x (Cartesian) and e there;
 * otherwise nonzero with the last x tried. */
/* The residual (fraction of m g) at which a point that Newton or the
 * nested solve could not bring to the tolerance is still taken. */
#define STALL_ACCEPT 1e-6

static int move_solve(ctx *c, ctx *cc, const sw_terrain *t, const sw_model_options *opt, double best_dir,
                      double eps, double h, double x[3], int *iters, eval_out *e)
{
    const double tol = opt->tol;
    double ux = cos(best_dir), uy = sin(best_dir);
    x[0] = 0;
    x[1] = 0;
    x[2] = h / c->R;
    int ok = -1;
    int rate_dep = c->P0.lambda_rho > 0 || (t->dh_k > 0 && t->dh_mode != SW_DH_OFF);
    /* coarse: ray, then quasi-Newton in polar unknowns; full: Newton
     * from there, starting with the coarse Jacobian (Broyden updates
     * correct it); then the same from a ray at full resolution; then
     * Cartesian unknowns */
    double J[3][3];
    eval_out eco;
    cc->polar = c->polar = 1;
    if (ray_start(cc, ux, uy, eps, h, x) == 0) {
        to_polar(x);
        if (newton_j(cc, x, 1e-6, opt->max_iter, iters, &eco, J, 0) == 0) {
            ok = newton_j(c, x, tol, opt->max_iter, iters, e, J, 1);
            /* polish: up to two steps more towards 1e-3 tol (Newton
             * converges quadratically: about one evaluation), so that the
             * state does not depend on the path that reached tol, the
             * starting point of a warm start for one (docs/model.md) */
            if (ok == 0) {
                int pit = 0;
                newton_j(c, x, 1e-3 * tol, 2, &pit, e, J, 1);
            }
            /* Newton stalled short of tol where the force is not smooth to
             * that level (at some states it is rough at ~5e-8 m g): a point
             * within the nested solve's own acceptance (below) is taken
             * here, instead of after the routes below (~5000 force
             * evaluations that end at the same residual) */
            if (ok) {
                double rr[3];
                eval_out es;
                residual(c, x, rr, &es);
                if (norm3(rr) < STALL_ACCEPT) {
                    ok = 0;
                    *e = es;
                }
            }
        }
    }
    if (ok && ray_start(c, ux, uy, eps, h, x) == 0) {
        to_polar(x);
        ok = newton(c, x, tol, opt->max_iter, iters, e);
    }
    if (ok == 0) to_cartesian(x);
    cc->polar = c->polar = 0;
    if (ok && ray_start(c, ux, uy, eps, h, x) == 0) ok = newton(c, x, tol, opt->max_iter, iters, e);
    if (ok && nested_solve(cc, eps, h, x) == 0) {
        /* polish the coarse nested root at full resolution */
        cc->polar = c->polar = 1;
        to_polar(x);
        ok = newton(c, x, tol, opt->max_iter, iters, e);
        if (ok) {
            to_cartesian(x);
            c->polar = 0;
            ok = nested_solve(c, eps, h, x);
            if (ok == 0) {
                double rr[3];
                residual(c, x, rr, e);
                ok = norm3(rr) < STALL_ACCEPT ? 0 : -1; /* nested roots meet 1e-9 m g on two equations */
            }
        } else {
            to_cartesian(x);
        }
        cc->polar = c->polar = 0;
    }
    if (ok && rate_dep) {
        sw__cycle_set_tau(c, 0.0);
        ok = ray_start(c, ux, uy, eps, h, x);
        if (ok == 0) ok = newton(c, x, tol, opt->max_iter, iters, e);
        /* continuation lambda, k: 0 -> 1 with step control */
        double step = 0.5, tau = 0.0;
        while (ok == 0 && tau < 1.0) {
            double tn = tau + step > 1.0 ? 1.0 : tau + step;
            double xs[3] = {x[0], x[1], x[2]};
            sw__cycle_set_tau(c, tn);
            if (newton(c, xs, tol, opt->max_iter, iters, e) == 0) {
                memcpy(x, xs, sizeof xs);
                tau = tn;
                step *= 1.5;
            } else if ((step *= 0.25) < 1.0 / 256) {
                ok = -1;
            }
        }
        sw__cycle_set_tau(c, 1.0);
    }
    return ok;
}

/* Step 3 from a warm start: Newton at full resolution from the state of
 * a neighbouring case (polar unknowns, a fresh Jacobian), polished as in
 * move_solve.  0 with x (Cartesian) and e; otherwise the cold route runs. */
static int warm_solve(ctx *c, const sw_model_options *opt, const sw_steady_result *start, double x[3], int *iters,
                      eval_out *e)
{
    double Aw = c->A * c->omega, J[3][3];
    x[0] = start->speed / Aw;
    x[1] = start->heading;
    x[2] = start->ride_height / c->R;
    c->polar = 1;
    int ok = newton_j(c, x, opt->tol, opt->max_iter, iters, e, J, 0);
    if (ok == 0) {
        int pit = 0;
        newton_j(c, x, 1e-3 * opt->tol, 2, &pit, e, J, 1);
        to_cartesian(x);
    }
    c->polar = 0;
    return ok;
}

static int usable_start(const sw_steady_result *s)
{
    return s && s->converged && !s->stuck && s->speed > 0 && isfinite(s->speed) && isfinite(s->heading) &&
           isfinite(s->ride_height);
}

int sw_steady_solve(sw_steady_result *out, const sw_design *d, const sw_terrain *t,
                    const sw_model_options *opt)
{
    return sw__steady_solve_from(out, d, t, opt, NULL);
}

int sw__steady_solve_from(sw_steady_result *out, const sw_design *d, const sw_terrain *t,
                          const sw_model_options *opt, const sw_steady_result *start)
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
    st = sw__cycle_init(&c, d, t, opt);
    if (st) return st;
    st = sw__cycle_init(&cc, d, t, &co);
    if (st) {
        sw__cycle_free(&c);
        return st;
    }
    double Aw = c.A * c.omega, R = c.R;
    eval_out e;

    /* 1. ride height at rest (the feet carry no force at V = 0) */
    if (!usable_start(start) || opt->yaw_free) start = NULL;
    double h = start ? start->ride_height : R;
    eval_out ec;
    int sh = sw__cycle_solve_h(&cc, 0.0, 0.0, &h, 1e-6, &ec);
    c.dfdh = cc.dfdh; /* the coarse slope dFz/dh starts the full solve's secant */
    if (!sh) sh = sw__cycle_solve_h(&c, 0.0, 0.0, &h, 1e-11, &e);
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
    /* 2. stick test (SPEC §4) */
    double eps = 1e-6 * Aw, worst, best_dir, th0 = atan2(e.F[1], e.F[0]);
    int stuck = sw__stick_verdict(&c, &cc, h, th0, opt->n_dir, eps, &worst, &best_dir);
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
    /* 3. moving (move_solve) */
    {
        double x[3];
        int iters = 0;
        int ok = start ? warm_solve(&c, opt, start, x, &iters, &e) : -1;
        if (ok) ok = move_solve(&c, &cc, t, opt, best_dir, eps, h, x, &iters, &e);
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
            out->stick_margin = -worst; /* < 0: it can start (stick-slip), what tells this case apart */
            goto done;
        }
        double rr[3];
        c.want_moments = 1;
        residual(&c, x, rr, &e);
        c.want_moments = 0;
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
    sw__cycle_free(&c);
    sw__cycle_free(&cc);
    return st;
}

/* For model/steady_step.c: the quantities at a predicted state. */
void sw__steady_fill(sw__cycle *c, sw_steady_result *o, double vx, double vy, double h, const sw__cycle_out *e)
{
    fill_result(c, o, vx, vy, h, e);
}
