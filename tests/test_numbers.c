/* Numbers and names at the edges (issue 19, "Numbers"): terrain weights
 * of 1e308 normalised without overflow, against the same study with
 * weights 1 (normalised weights are scale-free: the same objective);
 * integer keys refuse fractions from every caller (a sweep, a study's
 * range, a program), as design files always did; names hold valid UTF-8
 * of characters that show as themselves, and a refused one is shown
 * escaped. */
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

/* motor.coupling = 1.5 was taken by sw_design_set (a sweep ran with it)
 * where a design file says "must be a whole number". */
static void test_integer_keys(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "motor.coupling", 1.5), SW_ERR_RANGE);
    assert_non_null(strstr(sw_errmsg(), "must be a whole number"));
    assert_int_equal(sw_design_set(&d, "motor.screw_count", 2.0), SW_OK);
    assert_int_equal(sw_design_set(&d, "motor.screw_count", 3.5), SW_ERR_RANGE);
    /* the sweep of the finding: refused before anything is solved */
    sw_terrain t;
    sw_terrain_default(&t);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw_sweep_axis ax = {"motor.coupling", 1.0, 0.5, 3};
    sw_sweep *sw = NULL;
    assert_int_equal(sw_sweep_create(&sw, &d, &t, &o, &ax, 1), SW_ERR_RANGE);
    assert_null(sw);
    sw_sweep_axis ok = {"motor.coupling", 1.0, 1.0, 2};
    assert_int_equal(sw_sweep_create(&sw, &d, &t, &o, &ok, 1), SW_OK);
    sw_sweep_free(sw);
    /* a continuous range over an integer key: a set is the way */
    sw_problem p;
    sw_problem_init(&p);
    snprintf(p.name, sizeof p.name, "x");
    assert_int_equal(sw_problem_add_range(&p, "motor.screw_count", 0, 4), SW_OK);
    assert_int_equal(sw_problem_validate(&p), SW_ERR_INVALID);
    assert_non_null(strstr(sw_errmsg(), "whole numbers"));
}

/* Names: U+202E (right-to-left override) and U+0085 (a C1 control) were
 * accepted as design names and printed raw; malformed UTF-8 too. */
static void test_names(void **state)
{
    (void)state;
    static const struct {
        const char *name, *shown; /* as the YAML file writes it, as the message shows it */
        int ok;
    } cases[] = {
        {"a\\u202Eb", "a\\u202Eb", 0}, {"a\\u0085b", "a\\u0085b", 0}, {"a\\u2066b", "a\\u2066b", 0},
        {"a\\u2028b", "a\\u2028b", 0}, {"a\\x7Fb", "control characters are not allowed", 0} /* the string reader's own check */,  {"poppy \\u00E9 \\u6F22", "", 1},
        {"caf\\u00E9-2", "", 1},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        char text[256];
        snprintf(text, sizeof text, "name: \"%s\"\n", cases[i].name);
        sw_design d;
        int st = sw_design_load_string(&d, text, strlen(text), "n.yaml");
        if (cases[i].ok) {
            assert_int_equal(st, SW_OK);
            continue;
        }
        assert_int_equal(st, SW_ERR_PARSE);
        const char *m = sw_errmsg();
        assert_non_null(strstr(m, cases[i].shown));
        /* nothing of the name's bytes above U+007F or below U+0020 is in the message */
        for (const unsigned char *q = (const unsigned char *)m; *q; q++) assert_true(*q >= 0x20 && *q < 0x7F);
    }
    /* malformed UTF-8 (a lone continuation byte): the reader under every
     * file refuses it before any name is read (shown as 0x80) */
    const char *study = "name: \"a\x80" "b\"\nobjective: maximize speed\nvariables:\n  anchor.slope_deg: {min: 10, max: 30}\n";
    sw_problem p;
    assert_int_not_equal(sw_problem_load_string(&p, study, strlen(study), "s.yaml", NULL), SW_OK);
    assert_non_null(strstr(sw_errmsg(), "not UTF-8 text (byte 0x80)"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_weights_no_overflow),
        cmocka_unit_test(test_integer_keys),
        cmocka_unit_test(test_names),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
