/* The analytic Jacobian of the cycle-averaged force (model/cycle_jac.c)
 * against central differences of the same force (model/cycle.c), at states
 * of the default design and of others: moving, near rest, the stuck state's
 * neighbourhood, other slopes and terrains, the front, rear and no-dh
 * modes, the body alone, the coarse resolution.  And at a kink (an anchor
 * face reaching the surface) what it does there: it declines.
 *
 * Step and tolerance.  Columns are compared in units of the state's scale
 * (A omega for v, R for h), each to 1e-6 of its largest entry.  The step
 * is 1e-7 of the scale, A omega for v but at most 1e-5 |V| near rest
 * (where the force turns on the scale |V|), 1e-7 R for h.  Truncation of
 * a central difference is (step / l)^2 / 6 times the third derivative
 * relative to the first, l the scale on which the force changes: 1e-14
 * to 1e-10.  Rounding is eps |F| / (step |J|): with |J| step ~ |F| step /
 * l and ~3000 summed elements, 2e-16 x 3000 / 1e-7 ~ 1e-8 (1e-5 near
 * rest: 1e-10).  Measured: 1e-5 steps leave 1e-6 from truncation, 1e-8
 * steps 2e-8 from rounding; these steps at most 3e-7 in every case here,
 * 1e-7 steps relative to |V| at 1e-3 A omega 1e-6 from rounding.  1e-6 is
 * the issue's * figure and has a margin of 10 over the worst case measured. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <cmocka.h>

#include "model/cycle.h"
#include "sidewind/sidewind.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

/* Compare at (fv_x, fv_y) A omega, h = fh R; returns the worst column error. */
static double check_at(const char *what, const sw_design *d, const sw_terrain *t, const sw_model_options *o,
                       double fvx, double fvy, double fh)
{
    sw__cycle c;
    assert_int_equal(sw__cycle_init(&c, d, t, o), 0);
    double Aw = c.A * c.omega, R = c.R;
    double x[3] = {fvx * Aw, fvy * Aw, fh * R}, J[3][3], Jf[3][3];
    sw__cycle_out e;
    int st = sw__cycle_evaluate_jac(&c, x[0], x[1], x[2], &e, J);
    if (st) fail_msg("%s: no Jacobian at this state", what);
    double sv = hypot(fvx, fvy) * Aw;
    double sc[3] = {fmin(Aw, 100.0 * sv), fmin(Aw, 100.0 * sv), R}, worst = 0;
    for (int k = 0; k < 3; k++) {
        double dk = 1e-7 * sc[k];
        double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]};
        xp[k] += dk;
        xm[k] -= dk;
        sw__cycle_out ep, em;
        sw__cycle_evaluate(&c, xp[0], xp[1], xp[2], &ep);
        sw__cycle_evaluate(&c, xm[0], xm[1], xm[2], &em);
        double mx = 0, err = 0;
        for (int i = 0; i < 3; i++) {
            Jf[i][k] = (ep.F[i] - em.F[i]) / (2.0 * dk);
            mx = fmax(mx, fabs(Jf[i][k]));
        }
        for (int i = 0; i < 3; i++) err = fmax(err, fabs(J[i][k] - Jf[i][k]));
        if (!(err <= 1e-6 * mx))
            fail_msg("%s: column %d: analytic (%.10g %.10g %.10g), central (%.10g %.10g %.10g): %.3g of %.3g",
                     what, k, J[0][k], J[1][k], J[2][k], Jf[0][k], Jf[1][k], Jf[2][k], err, mx);
        worst = fmax(worst, err / mx);
    }
    sw__cycle_free(&c);
    return worst;
}

/* At the steady state of (d, t), and at 3x and 0.01x its velocity (or,
 * stuck, at a few states near rest). */
static void check_around_steady(const char *what, const sw_design *d, const sw_terrain *t,
                                const sw_model_options *o)
{
    sw_steady_result r;
    assert_int_equal(sw_steady_solve(&r, d, t, o), 0);
    sw__cycle c;
    assert_int_equal(sw__cycle_init(&c, d, t, o), 0);
    double Aw = c.A * c.omega, R = c.R;
    sw__cycle_free(&c);
    double fx = r.vx / Aw, fy = r.vy / Aw, fh = r.ride_height / R;
    char name[160];
    if (r.stuck) {
        double at[3][2] = {{0.01, 0.2}, {-0.3, 0.05}, {1e-3, -2e-3}};
        for (int i = 0; i < 3; i++) {
            snprintf(name, sizeof name, "%s, stuck, near (%g, %g) A w", what, at[i][0], at[i][1]);
            double w = check_at(name, d, t, o, at[i][0], at[i][1], fh);
            print_message("%-55s worst %.2e\n", name, w);
        }
        return;
    }
    double sc[3] = {1.0, 3.0, 0.01}, dh[3] = {0.0, 0.02, -0.02};
    for (int i = 0; i < 3; i++) {
        snprintf(name, sizeof name, "%s, %g x steady V, h %+g R", what, sc[i], dh[i]);
        double w = check_at(name, d, t, o, sc[i] * fx, sc[i] * fy, fh + dh[i]);
        print_message("%-55s worst %.2e\n", name, w);
    }
}

static void design_at(sw_design *d, double slope_deg)
{
    sw_design_default(d);
    d->slope = slope_deg * M_PI / 180.0;
}

static void test_default_design(void **state)
{
    (void)state;
    sw_design d;
    sw_terrain t;
    sw_terrain_default(&t);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    double slopes[] = {15.0, 20.0, 0.0, 25.0};
    for (int i = 0; i < 4; i++) {
        design_at(&d, slopes[i]);
        char name[64];
        snprintf(name, sizeof name, "default, %g deg", slopes[i]);
        check_around_steady(name, &d, &t, &o);
    }
}

static void test_dh_modes(void **state)
{
    (void)state;
    sw_design d;
    design_at(&d, 15.0);
    sw_terrain t;
    sw_terrain_default(&t);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw_dh_mode modes[] = {SW_DH_FRONT, SW_DH_REAR, SW_DH_OFF};
    for (int i = 0; i < 3; i++) {
        t.dh_mode = modes[i];
        char name[64];
        snprintf(name, sizeof name, "dh %s", sw_dh_mode_str(modes[i]));
        check_around_steady(name, &d, &t, &o);
    }
    /* rear mode without the speed term, and with a larger k */
    t.dh_mode = SW_DH_REAR;
    t.lambda = 0.0;
    check_around_steady("dh rear, lambda 0", &d, &t, &o);
    t.lambda = 1.0;
    t.dh_k = 3.0;
    check_around_steady("dh rear, k 3", &d, &t, &o);
}

static void test_terrains_and_options(void **state)
{
    (void)state;
    sw_design d;
    design_at(&d, 15.0);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    for (size_t i = 0; i < sw_terrain_preset_count(); i++) {
        sw_terrain t = *sw_terrain_preset_at(i);
        check_around_steady(t.name, &d, &t, &o);
    }
    sw_terrain t;
    sw_terrain_default(&t);
    o.body_only = 1;
    check_around_steady("body only", &d, &t, &o);
    o.body_only = 0;
    o.n_phi = 48;
    o.n_psi = 8;
    check_around_steady("coarse 48 x 8", &d, &t, &o);
    /* another design: no feet, another slope */
    sw_model_options o2 = SW_MODEL_OPTIONS_INIT;
    design_at(&d, 10.0);
    d.foot_width = 0.0;
    check_around_steady("no feet, 10 deg", &d, &t, &o2);
}

/* Where the element set changes, the force has two one-sided slopes (or,
 * as here, one slope it reaches as a square root or a square).  When the
 * anchors' lowest face reaches the surface (the feet's lower edge at z =
 * 0), the faces differ between h -+ 1e-6 R: within that distance the
 * Jacobian declines (-1) and the solver takes a forward difference; just
 * outside it, it agrees with central differences as everywhere.  (This one
 * is smooth to first order: the new face's force grows as its depth
 * squared.)  The tube's kinks (a Gauss node's depth or its rear share
 * crossing zero in rear mode, a front end clamped at the ring's top, a
 * ring starting to lead) are isolated states where the analytic value is
 * one of the one-sided slopes and central differences their mean.  A face
 * sliding exactly along itself (n.v = 0, e.g. the anchors' faces normal to
 * x at v_x = 0) counts as trailing: its force vanishes there to first
 * order on both sides, and the analytic slope misses that first-order
 * term (hence v_x = 0.05 A omega below). */
static void test_kink(void **state)
{
    (void)state;
    sw_design d;
    design_at(&d, 15.0);
    sw_terrain t;
    sw_terrain_default(&t);
    t.dh_mode = SW_DH_OFF; /* the surface at z = 0 */
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw__cycle c;
    assert_int_equal(sw__cycle_init(&c, &d, &t, &o), 0);
    double h = sw__anchor_lowest(&c.anc, 0.0), J[3][3]; /* the lowest point at z = 0 */
    sw__cycle_out e;
    double Aw = c.A * c.omega, R = c.R;
    assert_int_equal(sw__cycle_evaluate_jac(&c, 0.0, 0.2 * Aw, h - 0.5e-6 * R, &e, J), -1);
    sw__cycle_free(&c);
    check_at("feet 2e-6 R deep", &d, &t, &o, 0.05, 0.2, h / R - 2e-6);
    check_at("feet 2e-6 R above", &d, &t, &o, 0.05, 0.2, h / R + 2e-6);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_design),
        cmocka_unit_test(test_dh_modes),
        cmocka_unit_test(test_terrains_and_options),
        cmocka_unit_test(test_kink),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
