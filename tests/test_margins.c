/* The buildability rules as named margins (issue 15, sw_parts_margins):
 * the default design meets every rule; each rule, driven across its limit
 * by a design key, changes sign there continuously (a margin, not a
 * flag), and on the failing side sw_parts_geometry refuses the design
 * naming the first failing margin, on the other it does not refuse it for
 * that rule.  The margins are computed past a failing rule, so that a
 * study sees all of them. */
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

static int find(const sw_parts_margin *m, size_t n, const char *name)
{
    for (size_t i = 0; i < n; i++)
        if (!strcmp(m[i].name, name)) return (int)i;
    return -1;
}

static int holds(const sw_parts_margin *m) { return m->strict ? m->value > 0 : m->value >= 0; }

static void test_default_meets_every_rule(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    sw_parts_margin m[SW_PARTS_MAX_MARGINS];
    size_t n;
    int failed;
    assert_int_equal(sw_parts_margins(&d, m, SW_PARTS_MAX_MARGINS, &n, &failed), SW_OK);
    assert_int_equal(failed, -1);
    assert_true(n >= 25 && n <= SW_PARTS_MAX_MARGINS);
    for (size_t i = 0; i < n; i++) {
        print_message("  %-20s %10.4g %s%s\n", m[i].name, m[i].value, m[i].unit, m[i].strict ? " (strict)" : "");
        assert_true(holds(&m[i]));
        assert_true(find(m, i, m[i].name) < 0); /* names are unique */
    }
    sw_part_geometry g;
    assert_int_equal(sw_parts_geometry(&g, &d), SW_OK);
}

/* A rule, the key that drives it, a value of the key where it fails, and
 * optionally keys set first (pre, pre2).  discrete: a rule that holds or
 * not (margin +1 / -1), not continuous.  Not driven here, because the
 * design's own checks or earlier rules bound them first within valid
 * designs (a scan of rod length x helix angle x coils and of five other key
 * pairs found no valid design where they fail first):
 * rod.helix_bend, anchor.end_tilt (0.11 deg at the default,
 * its least near 65 deg of helix angle, 0.045 deg), tail.bearing_fit, and
 * anchor.hole_span (the holes span at most 90 deg, 0 <= slope < 90; the
 * rule allows 138 deg at the default's hood: it cannot fail). */
typedef struct drive {
    const char *rule, *key;
    double bad;
    int discrete;
    const char *pre;
    double pre_value;
    const char *pre2; /* a second key set first (NULL: none) */
    double pre2_value;
} drive;

static const drive drives[] = {
    {"shell.clearance", "shell.clearance_mm", 0, 0, NULL, 0, NULL, 0},
    {"shell.lug_layer", "shell.wall_mm", 1.2, 0, NULL, 0, NULL, 0},
    {"shell.lug_room", "shell.side_length_mm", 14, 0, NULL, 0, NULL, 0},
    {"shell.web_fit", "shell.web_mm", 12, 0, NULL, 0, NULL, 0},
    {"shell.web_print", "shell.web_mm", 0.5, 0, NULL, 0, NULL, 0},
    {"rod.web_slot", "rod.diameter_mm", 7, 0, NULL, 0, NULL, 0},
    {"shell.bend", "shell.length_mm", 30, 0, NULL, 0, NULL, 0},
    {"shell.lug_swing", "shell.wall_mm", 4, 0, NULL, 0, NULL, 0},
    {"motor.coupling", "motor.coupling", 1.5, 1, NULL, 0, NULL, 0},
    {"motor.shaft_flat", "motor.shaft_flat_mm", 1.5, 0, NULL, 0, NULL, 0},
    {"rod.hub_socket", "rod.hub_diameter_mm", 5, 0, NULL, 0, NULL, 0},
    {"rod.hub_spoke", "rod.hub_diameter_mm", 3.5, 0, NULL, 0, NULL, 0},
    {"anchor.plate", "anchor.length_mm", 5.5, 0, NULL, 0, NULL, 0},
    {"anchor.plate_print", "anchor.foot_thickness_mm", 0.5, 0, NULL, 0, NULL, 0},
    {"anchor.hub_bore", "rod.hub_diameter_mm", 43, 0, NULL, 0, NULL, 0},
    {"anchor.feet_lowest", "anchor.foot_below_axis_mm", 18, 0, NULL, 0, NULL, 0},
    {"motor.screw_count", "motor.screw_count", 2.5, 1, NULL, 0, NULL, 0},
    {"head.motor_fit", "motor.body_diameter_mm", 60, 0, NULL, 0, NULL, 0},
    {"head.shaft_hole", "motor.boss_diameter_mm", 44, 0, NULL, 0, NULL, 0},
    {"head.screw_shaft", "motor.screw_circle_mm", 6, 0, NULL, 0, NULL, 0},
    {"head.screw_edge", "motor.screw_circle_mm", 48, 0, NULL, 0, NULL, 0},
    {"head.screw_spacing", "motor.screw_count", 12, 0, "motor.screw_diameter_mm", 6, NULL, 0},
    {"rod.shaft_engage", "motor.shaft_length_mm", 2, 0, NULL, 0, NULL, 0},
    {"rod.shaft_through", "motor.shaft_length_mm", 40, 0, NULL, 0, NULL, 0},
    {"tail.sleeve_room", "anchor.length_mm", 6.2, 0, NULL, 0, NULL, 0},
    {"tail.journal_engage", "rod.journal_length_mm", 2, 0, NULL, 0, NULL, 0},
    /* a short rod (80 mm, two coils) from a steep helix (83 deg): its turns
     * close up across the rod as it steepens (rod.turn_gap fails first
     * there, the design valid) */
    {"rod.turn_gap", "rod.helix_angle_deg", 85, 0, "rod.length_mm", 80, "rod.helix_angle_deg", 83},
};

/* key = x in d; a fraction for an integer key straight into the struct:
 * sw_design_set refuses it (issue 19), a program that fills the struct
 * itself can still give one, and the margin must say so. */
static int set_key(sw_design *d, const char *key, double x)
{
    if (x != floor(x) && !strcmp(key, "motor.coupling")) d->coupling = x;
    else if (x != floor(x) && !strcmp(key, "motor.screw_count")) d->screw_count = x;
    else return sw_design_set(d, key, x);
    return SW_OK;
}

/* The margin `rule` of d with key = x (NAN if the design is invalid). */
static double margin_at(const sw_design *base, const char *key, double x, const char *rule, int *first_failed,
                        sw_parts_margin *m, size_t *n)
{
    sw_design d = *base;
    if (set_key(&d, key, x) != SW_OK) return NAN;
    int failed;
    if (sw_parts_margins(&d, m, SW_PARTS_MAX_MARGINS, n, &failed) != SW_OK) return NAN;
    *first_failed = failed;
    int i = find(m, *n, rule);
    assert_true(i >= 0);
    return m[i].value;
}

static void test_each_rule_at_both_sides_of_its_limit(void **state)
{
    (void)state;
    sw_design base;
    sw_design_default(&base);
    sw_parts_margin m[SW_PARTS_MAX_MARGINS];
    size_t n;
    for (size_t k = 0; k < sizeof drives / sizeof drives[0]; k++) {
        const drive *dr = &drives[k];
        sw_design_default(&base);
        if (dr->pre) assert_int_equal(sw_design_set(&base, dr->pre, dr->pre_value), SW_OK);
        if (dr->pre2) assert_int_equal(sw_design_set(&base, dr->pre2, dr->pre2_value), SW_OK);
        double good, bad = dr->bad;
        assert_int_equal(sw_design_get(&base, dr->key, &good), SW_OK);
        int ff;
        double vg = margin_at(&base, dr->key, good, dr->rule, &ff, m, &n);
        double vb = margin_at(&base, dr->key, bad, dr->rule, &ff, m, &n);
        if (!(vg >= 0) || !(vb < 0 || (vb == 0 && m[find(m, n, dr->rule)].strict))) {
            fail_msg("%s: %s = %g gives %g, %g gives %g: not a crossing", dr->rule, dr->key, good, vg, bad, vb);
        }
        /* bisect the key to the limit: margins change sign there */
        const sw_key_info *ki = sw_design_key_find(dr->key);
        int integer = ki->type == SW_KEY_INTEGER || (!strcmp(dr->key, "motor.screw_count") && !dr->discrete);
        for (int it = 0; it < 200; it++) {
            double mid = integer ? floor(0.5 * (good + bad)) : 0.5 * (good + bad);
            if (integer && (mid == good || mid == bad)) mid = good < bad ? good + 1 : good - 1;
            if (mid == good || mid == bad || fabs(good - bad) < 1e-12 * fmax(1, fabs(good))) break;
            double v = margin_at(&base, dr->key, mid, dr->rule, &ff, m, &n);
            int i = find(m, n, dr->rule);
            if (holds(&m[i]) && !isnan(v)) good = mid;
            else bad = mid;
        }
        vg = margin_at(&base, dr->key, good, dr->rule, &ff, m, &n);
        assert_true(holds(&m[find(m, n, dr->rule)]));
        vb = margin_at(&base, dr->key, bad, dr->rule, &ff, m, &n);
        int ib = find(m, n, dr->rule);
        assert_false(holds(&m[ib]));
        assert_true(ff >= 0 && ff <= ib); /* it, or a rule checked before it, fails first */
        print_message("  %-20s limit at %s = %.10g: %+.3g / %+.3g %s%s\n", dr->rule, dr->key, good, vg, vb, m[ib].unit,
                      dr->discrete ? " (holds or not)" : integer ? " (whole numbers)" : "");
        /* a margin, not a flag: continuous through the limit (a whole-number key steps by 1) */
        if (!integer && !dr->discrete) assert_true(fabs(vg - vb) < 1e-6);
        /* the failing side is refused, naming the first failing margin */
        sw_design d = base;
        assert_int_equal(set_key(&d, dr->key, bad), SW_OK);
        sw_part_geometry g;
        assert_int_equal(sw_parts_geometry(&g, &d), SW_ERR_RANGE);
        char want[96];
        snprintf(want, sizeof want, "[margin %s = ", m[ff].name);
        if (!strstr(sw_errmsg(), want)) fail_msg("%s: message '%s' lacks '%s'", dr->rule, sw_errmsg(), want);
        /* the holding side: not refused for this rule */
        d = base;
        assert_int_equal(set_key(&d, dr->key, good), SW_OK);
        if (sw_parts_geometry(&g, &d) != SW_OK) {
            snprintf(want, sizeof want, "[margin %s = ", dr->rule);
            assert_null(strstr(sw_errmsg(), want));
        }
    }
}

static void test_margins_past_a_failing_rule(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "shell.wall_mm", 1.2), SW_OK); /* the lug layers fail first */
    sw_parts_margin m[SW_PARTS_MAX_MARGINS], m0[SW_PARTS_MAX_MARGINS];
    size_t n, n0;
    int failed;
    assert_int_equal(sw_parts_margins(&d, m, SW_PARTS_MAX_MARGINS, &n, &failed), SW_OK);
    sw_design def;
    sw_design_default(&def);
    assert_int_equal(sw_parts_margins(&def, m0, SW_PARTS_MAX_MARGINS, &n0, NULL), SW_OK);
    assert_int_equal(n, n0); /* every rule, not only up to the failing one */
    assert_string_equal(m[failed].name, "shell.lug_layer");
    /* a rule the wall does not enter is the default's */
    int i = find(m, n, "head.screw_spacing");
    assert_true(m[i].value == m0[i].value);
    /* cap smaller than the count: n still says how many */
    assert_int_equal(sw_parts_margins(&d, m, 3, &n, NULL), SW_OK);
    assert_int_equal(n, n0);
    /* an invalid design is not a margin */
    d.rod_length = -1;
    assert_int_equal(sw_parts_margins(&d, m, SW_PARTS_MAX_MARGINS, &n, &failed), SW_ERR_RANGE);
}

/* Each margin is a quantity a study may bound, "margin.NAME_UNIT", whose
 * value is the margin's own (the same bits), NaN where the rule does not
 * apply; and a constraint on it decides feasibility as the margin says. */
static void test_each_margin_is_a_quantity(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    sw_parts_margin m[SW_PARTS_MAX_MARGINS];
    size_t n;
    assert_int_equal(sw_parts_margins(&d, m, SW_PARTS_MAX_MARGINS, &n, NULL), SW_OK);
    for (size_t i = 0; i < n; i++) {
        char q[96];
        snprintf(q, sizeof q, "margin.%s%s%s", m[i].name, m[i].unit[0] ? "_" : "", m[i].unit);
        const sw_opt_quantity_info *info = sw_opt_quantity_find(q);
        assert_non_null(info);
        assert_int_equal(info->kind, SW_QTY_DERIVED);
        double v;
        assert_int_equal(sw_opt_quantity_eval(&v, q, &d, NULL), SW_OK);
        if (isinf(m[i].value)) assert_true(isnan(v));
        else assert_true(v == m[i].value);
    }
    /* a refused design's message names the constraint that would hold it */
    sw_design t = d;
    assert_int_equal(sw_design_set(&t, "rod.diameter_mm", 6), SW_OK);
    sw_part_geometry g;
    assert_int_equal(sw_parts_geometry(&g, &t), SW_ERR_RANGE);
    assert_non_null(strstr(sw_errmsg(), "the constraint margin.rod.web_slot_mm: {min: 0}"));
    /* a study bounding it: rod diameter 3..6 mm, margin.rod.web_slot_mm >= 0.5 */
    sw_problem s;
    sw_problem_init(&s);
    s.base = d;
    assert_int_equal(sw_problem_add_range(&s, "rod.diameter_mm", 3, 6), SW_OK);
    assert_int_equal(sw_problem_add_constraint(&s, "margin.rod.web_slot_mm", 0.5, INFINITY), SW_OK);
    for (double x = 3; x <= 6; x += 0.5) {
        sw_design dx = d;
        assert_int_equal(sw_design_set(&dx, "rod.diameter_mm", x), SW_OK);
        double want;
        assert_int_equal(sw_opt_quantity_eval(&want, "margin.rod.web_slot_mm", &dx, NULL), SW_OK);
        sw_opt_record rec;
        assert_int_equal(sw_problem_evaluate(&rec, &s, &x), SW_OK);
        assert_true(rec.constraint[0] == want);
        int infeasible = rec.status == SW_EVAL_INFEASIBLE;
        /* 0.5 mm: far from the constraint tolerance, either side */
        if (want < 0.5 - 1e-3) assert_true(infeasible);
        if (want > 0.5 + 1e-3) assert_false(infeasible && strstr(rec.message, "margin.rod.web_slot_mm"));
        if (infeasible && want < 0) assert_non_null(strstr(rec.message, "margin."));
    }
}

/* mass_g: auto follows each design of a study: sw_problem_design weighs the
 * design at x as sw_parts_mass weighs that design loaded on its own; a
 * mass given as a variable is not weighed over. */
static void test_problem_design_weighs_each_candidate(void **state)
{
    (void)state;
    sw_problem s;
    sw_problem_init(&s);
    sw_design_default(&s.base);
    s.base.mass_auto = 1;
    /* 300..340 mm: the default helix fits the shells there (at 400 mm it does not) */
    assert_int_equal(sw_problem_add_range(&s, "rod.length_mm", 300, 340), SW_OK);
    double prev = 0;
    for (double x = 300; x <= 340; x += 20) {
        sw_design d, e;
        assert_int_equal(sw_problem_design(&d, &s, &x), SW_OK);
        e = s.base;
        assert_int_equal(sw_design_set(&e, "rod.length_mm", x), SW_OK);
        double kg;
        assert_int_equal(sw_parts_mass(&e, &kg), SW_OK);
        assert_true(d.mass == kg);
        assert_true(d.mass > prev); /* a longer rod and more shells weigh more */
        prev = d.mass;
    }
    sw_problem_init(&s);
    sw_design_default(&s.base);
    s.base.mass_auto = 1;
    assert_int_equal(sw_problem_add_range(&s, "mass_g", 100, 400), SW_OK);
    double x = 321;
    sw_design d;
    assert_int_equal(sw_problem_design(&d, &s, &x), SW_OK);
    assert_true(d.mass == 0.321 && !d.mass_auto);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_meets_every_rule),
        cmocka_unit_test(test_each_rule_at_both_sides_of_its_limit),
        cmocka_unit_test(test_margins_past_a_failing_rule),
        cmocka_unit_test(test_each_margin_is_a_quantity),
        cmocka_unit_test(test_problem_design_weighs_each_candidate),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
