/* Solver robustness over random designs: every valid design ends in one of
 * the outcomes SPEC §4 allows (moving and balanced, stuck, or no steady
 * state with a reason: the sand cannot carry it, or no steady motion), and
 * never in a bare non-convergence; moving solutions balance to 1e-6 m g. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "sidewind/sidewind.h"

static uint64_t rs = 20261212;
static double U(double a, double b)
{
    rs ^= rs << 13;
    rs ^= rs >> 7;
    rs ^= rs << 17;
    return a + (b - a) * (double)(rs >> 11) / 9007199254740992.0;
}

static void test_random_designs(void **state)
{
    (void)state;
    const char *terr[] = {"glass-beads-1mm", "poppy-seeds-lp", "poppy-seeds-cp"};
    int valid = 0, moving = 0, stuck = 0, none = 0;
    for (int i = 0; i < 600; i++) {
        sw_design d;
        sw_design_default(&d);
        sw_design_set(&d, "rod.helix_angle_deg", U(35, 80));
        sw_design_set(&d, "rod.coils", floor(U(1, 4)));
        sw_design_set(&d, "rod.length_mm", U(200, 600));
        sw_design_set(&d, "shell.outer_diameter_mm", U(30, 60));
        sw_design_set(&d, "anchor.slope_deg", U(0, 50));
        sw_design_set(&d, "motor.speed_rps", U(0.3, 3.5));
        sw_design_set(&d, "mass_g", U(100, 600));
        if (U(0, 1) < 0.25) sw_design_set(&d, "anchor.foot_width_mm", 0);
        sw_terrain t;
        sw_terrain_preset(&t, terr[(int)floor(U(0, 3))]);
        t.dh_mode = (sw_dh_mode)floor(U(0, 3));
        if (sw_design_validate(&d)) continue;
        valid++;
        sw_steady_result r;
        int st = sw_steady_solve(&r, &d, &t, NULL);
        if (st == SW_OK && r.stuck) {
            stuck++;
            assert_true(r.stick_margin > 0 && r.speed == 0);
        } else if (st == SW_OK) {
            moving++;
            assert_true(r.converged && r.speed > 0);
            assert_true(r.residual < 1e-6 * d.mass * 9.80665);
        } else {
            assert_int_equal(st, SW_ERR_NO_STEADY);
            if (!strstr(r.message, "cannot carry") && !strstr(r.message, "no steady motion"))
                fail_msg("design %d: %s", i, r.message);
            assert_true(isnan(r.speed));
            none++;
        }
    }
    printf("%d valid designs: %d moving, %d stuck, %d without a steady state\n", valid, moving, stuck, none);
    assert_true(valid > 150 && moving > 100 && stuck > 10);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_random_designs)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
