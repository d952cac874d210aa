/* Numbers at the edge of the doubles (issue 19, "Numbers"): terrain
 * weights of 1e308 normalised without overflow, against the same study
 * with weights 1 (normalised weights are scale-free: the same values, the
 * same objective, the same best). */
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

static const char *study_with(const char *w1, const char *w2, char *buf, size_t n)
{
    snprintf(buf, n,
             "name: w\n"
             "terrains:\n"
             "  - {terrain: glass-beads-1mm, weight: %s}\n"
             "  - {terrain: poppy-seeds-lp, weight: %s}\n"
             "objective: maximize speed\n"
             "variables:\n"
             "  anchor.slope_deg: {min: 10, max: 30}\n",
             w1, w2);
    return buf;
}

/* Two weights of 1e308 summed to infinity and were normalised to 0 each:
 * the objective (the weighted mean speed) was 0 for every design, so a
 * study returned a stuck design as its best.  Against weights 1, 1: the
 * same objective to the last bit for a moving design (w / max / sum is
 * exactly 1/2 in both), and 3:1 against 3e307:1e307 (the same ratio after
 * division by the largest, to rounding: 1e-15). */
static void test_weights_no_overflow(void **state)
{
    (void)state;
    char buf[512];
    const char *pairs[][4] = {{"1", "1", "1e308", "1e308"}, {"3", "1", "3e307", "1e307"}, {"1", "1", "1e-300", "1e-300"}};
    for (size_t k = 0; k < sizeof pairs / sizeof pairs[0]; k++) {
        sw_problem a, b;
        const char *ta = study_with(pairs[k][0], pairs[k][1], buf, sizeof buf);
        assert_int_equal(sw_problem_load_string(&a, ta, strlen(ta), "a.yaml", NULL), SW_OK);
        const char *tb = study_with(pairs[k][2], pairs[k][3], buf, sizeof buf);
        assert_int_equal(sw_problem_load_string(&b, tb, strlen(tb), "b.yaml", NULL), SW_OK);
        double x[1] = {20.0};
        sw_opt_record ra, rb;
        assert_int_equal(sw_problem_evaluate(&ra, &a, x), SW_OK);
        assert_int_equal(sw_problem_evaluate(&rb, &b, x), SW_OK);
        assert_int_equal(ra.status, SW_EVAL_OK);
        assert_int_equal(rb.status, SW_EVAL_OK);
        /* a moving design: the mean speed is positive */
        assert_true(ra.objective > 1.0);
        assert_true(isfinite(rb.objective));
        assert_true(fabs(rb.objective - ra.objective) <= 1e-15 * ra.objective);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_weights_no_overflow),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
