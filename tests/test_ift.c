/* Gradients of steady quantities by the implicit function theorem
 * (model/steady_step.c): central differences of states predicted by one
 * Newton step from the centre (sw__steady_predict) against central
 * differences of fully re-solved steady states (sw_steady_solve), for
 * design keys (anchor slope, motor speed, helix angle, rod length) and
 * terrain parameters (zeta, C) on two designs and terrains that move; and
 * the optimizer's public gradient (sw_problem_gradient, which predicts its
 * stencil) against re-solved differences, on one terrain and on two.
 *
 * Step and tolerance.  The relative step is 1e-4 of the parameter (the
 * optimizer's SW_OPT_FD_STEP is 1e-4 of a range).  Truncation of either
 * central difference is ~(h/p)^2 f'''/f' ~ 1e-8; at 1e-3 the re-solved
 * differences at h and 2h already disagree by up to 3e-4 at the default
 * slope (a kink within a few h), at 1e-4 by at most 3e-6 here.
 * A re-solved state meets |r| <= 1e-9 m g; Newton ends well below that
 * (quadratic convergence), so its rounding over the difference, bounded by
 * 1e-9 / 1e-4 = 1e-5 relative, is in practice ~1e-6 (measured: at most
 * 4e-6 between prediction and re-solve over the cases here).  The
 * prediction's own error, x' - x*(p') = O(h^2), is equal for +h and -h and
 * cancels.  1e-5 relative is the figure: it is the bound of the
 * re-solved reference's noise, with a margin of ~3 over the worst case
 * measured.  Points where the re-solved differences at h and 2h disagree by
 * more than 1e-5 (a kink within 2h) are not used: the test then fails, so
 * that the chosen points stay smooth ones. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "model/steady.h"
#include "sidewind/sidewind.h"

/* A parameter: a design key, or a terrain field (zeta or C). */
typedef struct param {
    const char *key; /* design key, or "terrain.zeta", "terrain.C" */
} param;

static double get_p(const param *q, const sw_design *d, const sw_terrain *t)
{
    if (!strcmp(q->key, "terrain.zeta")) return t->zeta;
    if (!strcmp(q->key, "terrain.C")) return t->C;
    double v = NAN;
    assert_int_equal(sw_design_get(d, q->key, &v), SW_OK);
    return v;
}

static void set_p(const param *q, sw_design *d, sw_terrain *t, double v)
{
    if (!strcmp(q->key, "terrain.zeta")) sw_terrain_set_zeta(t, v);
    else if (!strcmp(q->key, "terrain.C")) t->C = v;
    else assert_int_equal(sw_design_set(d, q->key, v), SW_OK);
}

enum { NQ = 4 };
static const char *const qname[NQ] = {"speed", "power", "ride_height", "vy"};

static void quantities(const sw_steady_result *r, double *q)
{
    q[0] = r->speed;
    q[1] = r->power;
    q[2] = r->ride_height;
    q[3] = r->vy;
}

/* The state at parameter value v: re-solved (pred NULL) or predicted. */
static void state_at(const param *q, const sw_design *d0, const sw_terrain *t0, double v, const sw__steady_lin *pred,
                     double *out)
{
    sw_design d = *d0;
    sw_terrain t = *t0;
    set_p(q, &d, &t, v);
    sw_steady_result r;
    if (pred) assert_int_equal(sw__steady_predict(&r, pred, &d, &t, NULL), SW_OK);
    else assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_OK);
    assert_true(r.converged && !r.stuck);
    quantities(&r, out);
}

/* IFT against re-solved central differences for parameter q at (d, t). */
static void check_param(const char *what, const sw_design *d, const sw_terrain *t, const param *q)
{
    sw_steady_result r0;
    assert_int_equal(sw_steady_solve(&r0, d, t, NULL), SW_OK);
    assert_true(r0.converged && !r0.stuck && r0.speed > 0);
    sw__steady_lin L;
    assert_int_equal(sw__steady_linearize(&L, d, t, NULL, &r0), SW_OK);
    double v = get_p(q, d, t), h = 1e-4 * fabs(v);
    double pp[NQ], pm[NQ], sp[NQ], sm[NQ], s2p[NQ], s2m[NQ], c0[NQ];
    quantities(&r0, c0);
    state_at(q, d, t, v + h, &L, pp);
    state_at(q, d, t, v - h, &L, pm);
    state_at(q, d, t, v + h, NULL, sp);
    state_at(q, d, t, v - h, NULL, sm);
    state_at(q, d, t, v + 2 * h, NULL, s2p);
    state_at(q, d, t, v - 2 * h, NULL, s2m);
    for (int i = 0; i < NQ; i++) {
        double ift = (pp[i] - pm[i]) / (2 * h), ref = (sp[i] - sm[i]) / (2 * h), ref2 = (s2p[i] - s2m[i]) / (4 * h);
        /* the floor: quantities that barely move with p (a derivative below
         * 1e-6 of the quantity per unit relative change) are compared in
         * that unit, where the re-solved rounding (1e-9 / 1e-4) sits */
        double floor = 1e-6 * fabs(c0[i]) / fabs(v) + 1e-300;
        double err = fabs(ift - ref) / (fabs(ref) + floor);
        print_message("%-24s d %-11s / d %-20s: IFT %.10g  re-solved %.10g (2h %.10g)  rel %.2e\n", what, qname[i],
                      q->key, ift, ref, ref2, err);
        assert_true(fabs(ref - ref2) <= 1e-5 * fabs(ref) + floor); /* smooth here: no kink within 2h */
        assert_true(err <= 1e-5);
    }
}

static const param params[] = {
    {"anchor.slope_deg"}, {"motor.speed_rps"}, {"rod.helix_angle_deg"}, {"rod.length_mm"},
    {"terrain.zeta"},     {"terrain.C"},
};
#define NP (int)(sizeof params / sizeof params[0])

static void test_default_design(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    /* at its own slope an anchor face nears the surface (the power's
     * re-solved differences at h and 2h differ by 4e-5: a kink close by) */
    assert_int_equal(sw_design_set(&d, "anchor.slope_deg", 20.0), SW_OK);
    sw_terrain t;
    sw_terrain_default(&t);
    for (int k = 0; k < NP; k++) check_param("default design, slope 20", &d, &t, &params[k]);
}

/* Another design (slope, motor speed) on another terrain preset that moves. */
static void test_other_design_terrain(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "anchor.slope_deg", 26.0), SW_OK);
    assert_int_equal(sw_design_set(&d, "motor.speed_rps", 1.7), SW_OK);
    int done = 0;
    for (size_t i = 0; i < sw_terrain_preset_count() && done < 1; i++) {
        sw_terrain t = *sw_terrain_preset_at(i);
        sw_terrain def;
        sw_terrain_default(&def);
        if (!strcmp(t.name, def.name)) continue;
        sw_steady_result r;
        if (sw_steady_solve(&r, &d, &t, NULL) != SW_OK || r.stuck) continue;
        char what[96];
        snprintf(what, sizeof what, "slope 26, 1.7 rps, %.40s", t.name);
        for (int k = 0; k < NP; k++)
            if (!t.has_coefficients || strcmp(params[k].key, "terrain.zeta")) /* its own set: no zeta */
                check_param(what, &d, &t, &params[k]);
        done++;
    }
    assert_int_equal(done, 1);
}

/* The paper's robot (designs/huang2023.yaml) at 20 deg and 2 rev/s: where
 * the force depends strongly on the motor speed, one chord step left
 * 1.7e-5 relative in d speed / d motor speed at this step (the odd O(h^3)
 * part of its error); two leave 1e-7. */
static void test_paper_robot(void **state)
{
    (void)state;
    const char *src = getenv("SW_SOURCE_DIR");
    char path[1024];
    snprintf(path, sizeof path, "%s/designs/huang2023.yaml", src && *src ? src : ".");
    sw_design d;
    assert_int_equal(sw_design_load(&d, path), SW_OK);
    assert_int_equal(sw_design_set(&d, "anchor.slope_deg", 20.0), SW_OK);
    assert_int_equal(sw_design_set(&d, "motor.speed_rps", 2.0), SW_OK);
    sw_terrain t;
    sw_terrain_default(&t);
    /* not rod.length_mm: there the re-solved differences at h and 2h differ
     * by 1.7e-5 (rough at this step; the prediction agrees with the h one
     * to 4e-9 all the same) */
    for (int k = 0; k < NP; k++)
        if (strcmp(params[k].key, "rod.length_mm")) check_param("huang2023, 20 deg, 2 rps", &d, &t, &params[k]);
}

/* The objective at x, re-solved (sw_problem_evaluate solves every point). */
static double objective_at(const sw_problem *s, const double *x)
{
    sw_opt_record rec;
    assert_int_equal(sw_problem_evaluate(&rec, s, x), SW_OK);
    assert_int_equal(rec.status, SW_EVAL_OK);
    return rec.objective;
}

/* sw_problem_gradient (stencil predicted from its centre) against central
 * differences of re-solved speeds.  Its step is SW_OPT_FD_STEP of the range
 * (1e-4 x 20 deg = 2e-3 deg, 1e-4 x 2 rps): the re-solved reference takes
 * the same steps and twice them; tolerance as above (the steps are of the
 * same relative size, 1e-4 to 2e-4). */
static void test_problem_gradient(void **state)
{
    (void)state;
    sw_problem s;
    sw_problem_init(&s);
    assert_int_equal(sw_problem_add_range(&s, "anchor.slope_deg", 10.0, 30.0), SW_OK);
    assert_int_equal(sw_problem_add_range(&s, "motor.speed_rps", 0.5, 2.5), SW_OK);
    const double pts[3][2] = {{20.0, 1.0}, {24.0, 1.6}, {22.0, 1.3}};
    for (int k = 0; k < 3; k++) {
        if (k == 2) { /* two terrains: each predicted from its own centre */
            s.n_terrains = 2;
            s.terrains[1] = *sw_terrain_preset_at(1);
            s.weights[1] = 1.0;
            assert_int_equal(sw_problem_validate(&s), SW_OK);
        }
        double x[2] = {pts[k][0], pts[k][1]}, g[2];
        assert_int_equal(sw_problem_gradient(g, NULL, NULL, &s, x), SW_OK);
        const double range[2] = {20.0, 2.0};
        for (int i = 0; i < 2; i++) {
            double ref[2];
            for (int m = 0; m < 2; m++) {
                double h = (m + 1) * SW_OPT_FD_STEP * range[i];
                double a[2] = {x[0], x[1]}, b[2] = {x[0], x[1]};
                a[i] += h;
                b[i] -= h;
                ref[m] = (objective_at(&s, a) - objective_at(&s, b)) / (2 * h);
            }
            double err = fabs(g[i] - ref[0]) / fabs(ref[0]);
            print_message("gradient at (%g deg, %g rps, %d terrains): d speed / d x%d = %.10g, re-solved %.10g (2h %.10g), rel %.2e\n",
                          x[0], x[1], s.n_terrains, i, g[i], ref[0], ref[1], err);
            assert_true(fabs(ref[0] - ref[1]) <= 1e-5 * fabs(ref[0])); /* smooth */
            assert_true(err <= 1e-5);
        }
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_design),
        cmocka_unit_test(test_other_design_terrain),
        cmocka_unit_test(test_paper_robot),
        cmocka_unit_test(test_problem_gradient),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
