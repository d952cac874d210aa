/* Gradients of steady quantities by the implicit function theorem: the
 * steady state x*(p) solves r(x, p) = <F>(x; p) - (0, 0, m g) = 0, so
 * dx/dp = -J^-1 dr/dp at x* with J = dr/dx at x*.  Instead of forming dr/dp
 * for every parameter (design keys move the mesh, the mass, the anchors;
 * terrain keys the coefficients), a perturbed parameter set p' gets the
 * state of a Newton step from the centre, x' = x* - J^-1 r(x*, p'), and a
 * second chord step with the same J, and its quantities there under p'.
 * x' - x*(p') is O(|p' - p|^2) with the same leading term for p + h and
 * p - h, so central differences of these predictions equal the implicit
 * function theorem's derivative up to O(h^2); the chord step removes most
 * of the odd O(h^3) part the difference keeps.  Four force evaluations a
 * point instead of a steady solve (~60 and a stick test).  A file of its
 * own because it is the one place a state is predicted rather than solved;
 * steady.c solves. */
#include <math.h>
#include <string.h>

#include "base/internal.h"
#include "model/cycle.h"
#include "model/steady.h"

/* Chord steps of a prediction (sw__steady_predict). */
#ifndef PREDICT_STEPS
#define PREDICT_STEPS 2
#endif

int sw__steady_linearizable(const sw_steady_result *r, const sw_model_options *opt)
{
    return r->converged && !r->stuck && !(opt && opt->yaw_free) && r->speed > 0 && isfinite(r->vx) &&
           isfinite(r->vy) && isfinite(r->ride_height);
}

/* Forward differences of the force in (vx, vy, h), where the analytic
 * Jacobian is not available (as steady.c's jacobian()). */
static void fd_jac(sw__cycle *c, const double x[3], const sw__cycle_out *e0, double J[3][3])
{
    const double scale[3] = {c->A * c->omega, c->A * c->omega, c->R};
    for (int k = 0; k < 3; k++) {
        double xp[3] = {x[0], x[1], x[2]};
        double hk = 1e-7 * scale[k] * (1.0 + fabs(x[k]) / scale[k]);
        xp[k] += hk;
        sw__cycle_out e;
        sw__cycle_evaluate(c, xp[0], xp[1], xp[2], &e);
        for (int i = 0; i < 3; i++) J[i][k] = (e.F[i] - e0->F[i]) / hk;
    }
}

int sw__steady_linearize(sw__steady_lin *out, const sw_design *d, const sw_terrain *t, const sw_model_options *opt,
                         const sw_steady_result *centre)
{
    sw_model_options def = SW_MODEL_OPTIONS_INIT;
    if (!opt) opt = &def;
    if (!out || !d || !t || !centre) return sw__seterr(SW_ERR_INVALID, "NULL argument");
    if (!sw__steady_linearizable(centre, opt))
        return sw__seterr(SW_ERR_INVALID, "the centre is not a converged moving state without yaw");
    out->centre = *centre;
    sw__cycle c;
    int st = sw__cycle_init(&c, d, t, opt);
    if (st) return st;
    double x[3] = {centre->vx, centre->vy, centre->ride_height};
    sw__cycle_out e;
    if (sw__cycle_evaluate_jac(&c, x[0], x[1], x[2], &e, out->J)) {
        sw__cycle_evaluate(&c, x[0], x[1], x[2], &e);
        fd_jac(&c, x, &e, out->J);
    }
    sw__cycle_free(&c);
    return SW_OK;
}

/* J dx = b by Gaussian elimination with partial pivoting; -1 singular. */
static int solve3(double J[3][3], double b[3], double dx[3])
{
    int piv[3] = {0, 1, 2};
    double A[3][4];
    for (int i = 0; i < 3; i++) {
        for (int k = 0; k < 3; k++) A[i][k] = J[i][k];
        A[i][3] = b[i];
    }
    for (int col = 0; col < 3; col++) {
        int best = col;
        for (int i = col + 1; i < 3; i++)
            if (fabs(A[piv[i]][col]) > fabs(A[piv[best]][col])) best = i;
        int tmp = piv[col];
        piv[col] = piv[best];
        piv[best] = tmp;
        double a = A[piv[col]][col];
        if (!(fabs(a) > 0) || !isfinite(a)) return -1;
        for (int i = col + 1; i < 3; i++) {
            double f = A[piv[i]][col] / a;
            for (int k = col; k < 4; k++) A[piv[i]][k] -= f * A[piv[col]][k];
        }
    }
    for (int col = 2; col >= 0; col--) {
        double s = A[piv[col]][3];
        for (int k = col + 1; k < 3; k++) s -= A[piv[col]][k] * dx[k];
        dx[col] = s / A[piv[col]][col];
    }
    return isfinite(dx[0]) && isfinite(dx[1]) && isfinite(dx[2]) ? 0 : -1;
}

int sw__steady_predict(sw_steady_result *out, const sw__steady_lin *L, const sw_design *d, const sw_terrain *t,
                       const sw_model_options *opt)
{
    sw_model_options def = SW_MODEL_OPTIONS_INIT;
    if (!opt) opt = &def;
    if (!out || !L || !d || !t) return sw__seterr(SW_ERR_INVALID, "NULL argument");
    memset(out, 0, sizeof *out);
    sw__cycle c;
    int st = sw__cycle_init(&c, d, t, opt);
    if (st) return st;
    const sw_steady_result *r0 = &L->centre;
    double x[3] = {r0->vx, r0->vy, r0->ride_height}, b[3], dx[3], J[3][3];
    sw__cycle_out e;
    sw__cycle_evaluate(&c, x[0], x[1], x[2], &e);
    /* PREDICT_STEPS chord steps with the centre's Jacobian: the first is
     * the implicit function theorem's; its error is O(h^2), with an odd
     * O(h^3) part that a central difference keeps (at 1e-4 steps up to
     * 2e-5 relative where the force depends strongly on p, the motor
     * speed), and the second multiplies that error by |I - J0^-1 J(p')| =
     * O(h): one force evaluation more for a derivative as good as a
     * re-solved one */
    for (int it = 0; it < PREDICT_STEPS; it++) {
        b[0] = -e.F[0];
        b[1] = -e.F[1];
        b[2] = -(e.F[2] - c.mg);
        memcpy(J, L->J, sizeof J);
        if (solve3(J, b, dx)) {
            sw__cycle_free(&c);
            return sw__seterr(SW_ERR_NO_STEADY, "the Jacobian of the force at the centre is singular");
        }
        for (int k = 0; k < 3; k++) x[k] += dx[k];
        sw__cycle_evaluate(&c, x[0], x[1], x[2], &e);
    }
    sw__steady_fill(&c, out, x[0], x[1], x[2], &e);
    out->converged = 1;
    out->stick_margin = r0->stick_margin;
    out->evaluations = c.evals;
    sw__cycle_free(&c);
    return SW_OK;
}
