/* The steady state does not depend on the path the solver takes to it
 * (issue 18): a solve at the default tolerance against the same state
 * solved to a much tighter one (the convergence cases of the README), and
 * a sweep's warm-started solves (model/steady.h) against cold solves of
 * the same designs, case by case; and the warm starts in use (a sweep
 * needs fewer force evaluations than its cases solved cold), with the
 * same results on 1 and 2 threads. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "sidewind/sidewind.h"

#define DEG (3.14159265358979323846 / 180.0)

/* The 36 cases of tests/convergence.c at the default resolution: slope x
 * motor speed x dh mode on glass beads.  Each solved at the default
 * tolerance (1e-9 m g) and at 1e-13 m g.  The issue asks the speed to
 * 1e-9 relative; the solver polishes past tol (docs/model.md "Warm
 * starts"), measured worst 3.5e-12; before the polish 1.4e-8 (the residual
 * tolerance alone allows that on slow, stiff cases). */
static void test_tolerance_independent(void **s)
{
    (void)s;
    static const double ths[] = {20, 22.5, 30}, rpss[] = {1.0, 1.5, 2.0, 2.5};
    int moving = 0;
    for (int a = 0; a < 3; a++)
        for (int b = 0; b < 4; b++)
            for (int m = 0; m < 3; m++) {
                sw_design d;
                sw_design_default(&d);
                d.slope = ths[a] * DEG;
                d.motor_rps = rpss[b];
                sw_terrain t;
                sw_terrain_default(&t);
                t.dh_mode = (sw_dh_mode)m;
                sw_model_options o = SW_MODEL_OPTIONS_INIT, tight = SW_MODEL_OPTIONS_INIT;
                tight.tol = 1e-13;
                sw_steady_result r, ref;
                assert_int_equal(sw_steady_solve(&r, &d, &t, &o), SW_OK);
                assert_int_equal(sw_steady_solve(&ref, &d, &t, &tight), SW_OK);
                assert_int_equal(r.stuck, ref.stuck);
                if (r.stuck) continue;
                moving++;
                double dv = fabs(r.speed - ref.speed) / ref.speed;
                if (dv > 1e-9)
                    fail_msg("slope %g, %g rev/s, mode %d: speed %.17g against %.17g (%.2e relative)", ths[a],
                             rpss[b], m, r.speed, ref.speed, dv);
                /* the heading to the same order, in radians */
                assert_true(fabs(r.heading - ref.heading) < 1e-9);
            }
    /* the grid was chosen for moving cases (tests/convergence.c) */
    assert_true(moving >= 30);
}

/* A sweep over the anchor slope, 4 to 24 deg by 0.5 (stuck up to ~8 deg,
 * then moving, and the turn of the heading near 20 deg), against each
 * design solved cold: the same verdict; speeds within 1e-9 relative, as
 * the issue asks of results (both solves polished: measured worst 2e-11);
 * and the warm starts used: fewer force evaluations in all than the cold
 * solves (on 10-30 deg, 1215 against 2136). */
static void test_sweep_warm_equals_cold(void **s)
{
    (void)s;
    sw_design base;
    sw_design_default(&base);
    sw_terrain t;
    sw_terrain_default(&t);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw_sweep_axis ax = {"anchor.slope_deg", 4.0, 0.5, 41};
    sw_sweep *sw[2] = {NULL, NULL};
    for (int k = 0; k < 2; k++) {
        assert_int_equal(sw_sweep_create(&sw[k], &base, &t, &o, &ax, 1), SW_OK);
        sw_sweep_options so = SW_SWEEP_OPTIONS_INIT;
        so.jobs = k + 1;
        assert_int_equal(sw_sweep_run(sw[k], &so), SW_OK);
    }
    long warm_evals = 0, cold_evals = 0;
    int moving = 0;
    for (size_t c = 0; c < ax.n; c++) {
        const sw_sweep_case *w = sw_sweep_case_at(sw[0], c), *w2 = sw_sweep_case_at(sw[1], c);
        /* the chunks are fixed by the case index: the same bits on 2 threads */
        assert_memory_equal(&w->result, &w2->result, sizeof w->result);
        sw_steady_result cold;
        int st = sw_steady_solve(&cold, &w->design, &t, &o);
        assert_int_equal(st, w->status);
        if (st) continue;
        warm_evals += w->result.evaluations;
        cold_evals += cold.evaluations;
        assert_int_equal(w->result.stuck, cold.stuck);
        if (cold.stuck) {
            /* the stick test and the rest height are solved as cold */
            assert_true(fabs(w->result.stick_margin - cold.stick_margin) <= 1e-8 * fabs(cold.stick_margin));
            continue;
        }
        moving++;
        double dv = fabs(w->result.speed - cold.speed) / cold.speed;
        if (dv > 1e-9)
            fail_msg("slope %g: warm %.17g, cold %.17g (%.2e relative)", 4.0 + 0.5 * (double)c, w->result.speed,
                     cold.speed, dv);
        assert_true(fabs(w->result.ride_height - cold.ride_height) <= 1e-9 * cold.ride_height);
    }
    assert_true(moving >= 20 && moving <= 38); /* both kinds of case were there */
    if (!(warm_evals < 0.9 * cold_evals))
        fail_msg("warm starts unused: %ld force evaluations against %ld cold", warm_evals, cold_evals);
    sw_sweep_free(sw[0]);
    sw_sweep_free(sw[1]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tolerance_independent),
        cmocka_unit_test(test_sweep_warm_equals_cold),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
