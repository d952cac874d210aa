/* The hole set for several terrains (issue 16, sw_holes_solve): the k = 1
 * answer against a brute-force grid over slope and motor speed, k = 2
 * against exhaustive enumeration of pairs, one more hole never worse, the
 * worst-case objective, the design written, the rows of pins the parts
 * allow (by sw_parts_margins directly), and problem files with errors.
 * Reference values come from sw_steady_solve directly (the test's own
 * loops), never from the holes module's tables. */
#define _POSIX_C_SOURCE 200809L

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
#include "testutil.h"

#define DEG (3.14159265358979323846 / 180.0)

static const char *src_dir(void)
{
    const char *s = getenv("SW_SOURCE_DIR");
    return s && *s ? s : ".";
}

/* The speed (mm/s) of the default design at slope theta (deg) and motor
 * speed rps on terrain t, by the problem's definition (docs/holes.md):
 * stuck 0; no steady state, faster than the wave bound or past the
 * motor's torque line: -1 (never chosen).  The anchor holds the one hole
 * theta, as the library's grid and a k = 1 answer have it. */
static double speed(const sw_terrain *t, double theta, double rps)
{
    sw_design d;
    sw_design_default(&d);
    d.slope = theta * DEG;
    d.n_slope_holes = 1; /* the anchor with this hole alone (its own ring): the design k = 1 prints */
    d.slope_holes[0] = d.slope;
    d.motor_rps = rps;
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw_steady_result r;
    if (sw_steady_solve(&r, &d, t, &o) != SW_OK) return -1;
    if (r.stuck) return 0;
    if (r.exceeds_wave_bound || (isfinite(r.torque_margin) && r.torque_margin < 0)) return -1;
    return r.speed * 1e3;
}

static void two_terrains(sw_holes_problem *p, const char *a, const char *b)
{
    sw_holes_problem_init(p);
    p->n_terrains = 2;
    assert_int_equal(sw_terrain_preset(&p->terrains[0], a), SW_OK);
    assert_int_equal(sw_terrain_preset(&p->terrains[1], b), SW_OK);
    p->weights[0] = 2.0; /* normalised by the library to 2/3, 1/3 */
    p->weights[1] = 1.0;
    p->threads = 2;
}

/* k = 1: max over theta of sum_t w_t max_rps V_t(theta, rps) on a brute-
 * force grid of dtheta = 1 deg by drps = 0.1 rev/s.  The library's answer
 * is a solve at a real (theta, rps) per terrain, so it is at most the true
 * maximum; the brute force's best node is within L_theta dtheta / 2 +
 * L_rps drps / 2 of the true maximum (each terrain's speed Lipschitz with
 * the largest neighbour differences of the brute-force grid itself, per
 * unit of each axis), so the two agree within that sum, weighted. */
static void test_k1_brute_force(void **state)
{
    (void)state;
    sw_holes_problem p;
    two_terrains(&p, "glass-beads-1mm", "poppy-seeds-lp");
    p.k = 1;
    p.slope_min_deg = 10, p.slope_max_deg = 40, p.step_deg = 0.5; /* past the start threshold (stick-slip at 6 deg, 2 rev/s) */
    for (int t = 0; t < 2; t++) p.rps_min[t] = 0.5, p.rps_max[t] = 2.0;
    enum { NT = 31, NR = 16 }; /* 10..40 deg by 1, 0.5..2 rev/s by 0.1 */
    static double V[2][NT][NR];
    double tol = 0;
    for (int t = 0; t < 2; t++) {
        double Lth = 0, Lr = 0;
        for (int i = 0; i < NT; i++)
            for (int j = 0; j < NR; j++) V[t][i][j] = speed(&p.terrains[t], 10 + i, 0.5 + 0.1 * j);
        for (int i = 0; i < NT; i++)
            for (int j = 0; j < NR; j++) {
                assert_true(V[t][i][j] >= 0); /* no untrusted point in this range: the bound applies */
                if (i + 1 < NT) Lth = fmax(Lth, fabs(V[t][i + 1][j] - V[t][i][j]) / 1.0);
                if (j + 1 < NR) Lr = fmax(Lr, fabs(V[t][i][j + 1] - V[t][i][j]) / 0.1);
            }
        tol += (t == 0 ? 2.0 / 3 : 1.0 / 3) * (0.5 * Lth * 1.0 + 0.5 * Lr * 0.1);
    }
    double bf = -1, bf_theta = NAN;
    for (int i = 0; i < NT; i++) {
        double f = 0;
        for (int t = 0; t < 2; t++) {
            double m = 0;
            for (int j = 0; j < NR; j++) m = fmax(m, V[t][i][j]);
            f += (t == 0 ? 2.0 / 3 : 1.0 / 3) * m;
        }
        if (f > bf) bf = f, bf_theta = 10 + i;
    }
    sw_holes_result *r = NULL;
    assert_int_equal(sw_holes_solve(&r, &p, NULL, NULL), SW_OK);
    print_message("k = 1: library %.6g mm/s at %.4g deg, brute force %.6g at %.4g deg, tolerance %.3g\n",
                  r->best.objective, r->best.holes_deg[0], bf, bf_theta, tol);
    CHECK_CLOSE(r->best.objective, bf, tol, "k = 1 objective against the brute-force grid");
    assert_true(r->best.objective <= bf + tol);
    /* each terrain's reported speed is a real solve at the reported point */
    for (int t = 0; t < 2; t++) {
        double v = speed(&p.terrains[t], r->best.pick[t].slope_deg, r->best.pick[t].motor_rps);
        CHECK_CLOSE(r->best.pick[t].speed_mm_s, v, 1e-6 * fmax(1, v), "pick re-solved");
    }
    sw_holes_result_free(r);
}

/* The test's own table at the design's motor speed (1.5 rev/s). */
static void table(const sw_holes_problem *p, int n, const double *theta, double V[][16])
{
    for (int t = 0; t < p->n_terrains; t++)
        for (int i = 0; i < n; i++) {
            double v = speed(&p->terrains[t], theta[i], 1.5);
            V[t][i] = v > 0 ? v : 0;
        }
}

/* k = 2 on a coarse grid (0..75 deg by 15, at the design's motor speed, no
 * refinement): the enumeration's grid objective equals the best of the 15
 * pairs from the test's own table (the same solves: to rounding), and
 * three holes are never worse than two on that table. */
static void test_k2_pairs(void **state)
{
    (void)state;
    sw_holes_problem p;
    two_terrains(&p, "glass-beads-1mm", "poppy-seeds-cp");
    p.k = 2;
    p.slope_min_deg = 0, p.slope_max_deg = 75, p.step_deg = 15;
    p.refine = 0;
    enum { N = 6 };
    double theta[N], V[2][16];
    for (int i = 0; i < N; i++) theta[i] = 15.0 * i;
    table(&p, N, theta, V);
    double best = -1;
    for (int i = 0; i < N; i++)
        for (int j = i + 1; j < N; j++) {
            double f = 0;
            for (int t = 0; t < 2; t++) f += (t == 0 ? 2.0 / 3 : 1.0 / 3) * fmax(V[t][i], V[t][j]);
            best = fmax(best, f);
        }
    sw_holes_result *r = NULL;
    assert_int_equal(sw_holes_solve(&r, &p, NULL, NULL), SW_OK);
    assert_true(r->gap_deg < 15); /* every pair of this grid may be printed */
    assert_int_equal(r->best.k, 2);
    CHECK_CLOSE(r->best.objective_grid, best, 1e-9 * best, "k = 2 grid objective against every pair");
    /* monotonicity: a third hole (the k + 1 pass) never loses on the grid
     * (a superset of every pair is admitted: 15 deg apart, one row).  On the
     * set's own anchor ring it may: a hole widens the hood and the ring
     * (docs/holes.md), so gain_mm_s is not checked for sign */
    assert_true(r->next.objective_grid >= r->best.objective_grid);
    CHECK_CLOSE(r->gain_mm_s, r->next.objective - r->best.objective, 1e-12, "gain");
    /* the design written carries the holes, its slope one of them */
    assert_int_equal(r->design.n_slope_holes, 2);
    int in = 0;
    for (int i = 0; i < 2; i++) {
        CHECK_CLOSE(r->design.slope_holes[i] / DEG, r->best.holes_deg[i], 1e-9, "hole written");
        in |= fabs(r->design.slope - r->design.slope_holes[i]) < 1e-12;
    }
    assert_true(in);
    sw_holes_result_free(r);
}

/* The worst case: max over one hole of min_t V_t from the test's table;
 * and the reported objective is the smallest of the terrains' speeds. */
static void test_worst_case(void **state)
{
    (void)state;
    sw_holes_problem p;
    two_terrains(&p, "poppy-seeds-lp", "poppy-seeds-cp");
    p.k = 1;
    p.objective = SW_HOLES_WORST;
    p.slope_min_deg = 0, p.slope_max_deg = 75, p.step_deg = 15;
    p.refine = 0;
    enum { N = 6 };
    double theta[N], V[2][16];
    for (int i = 0; i < N; i++) theta[i] = 15.0 * i;
    table(&p, N, theta, V);
    double best = -1;
    for (int i = 0; i < N; i++) best = fmax(best, fmin(V[0][i], V[1][i]));
    sw_holes_result *r = NULL;
    assert_int_equal(sw_holes_solve(&r, &p, NULL, NULL), SW_OK);
    CHECK_CLOSE(r->best.objective_grid, best, 1e-9 * best, "worst-case grid objective");
    CHECK_CLOSE(r->best.objective, fmin(r->best.pick[0].speed_mm_s, r->best.pick[1].speed_mm_s), 1e-12,
                "worst case is the smaller speed");
    sw_holes_result_free(r);
}

static void test_files(void **state)
{
    (void)state;
    sw_holes_problem p;
    char path[2048];
    snprintf(path, sizeof path, "%s/designs/holes-three-terrains.yaml", src_dir());
    assert_int_equal(sw_holes_problem_load(&p, path), SW_OK);
    assert_int_equal(p.n_terrains, 3);
    assert_int_equal(p.k, 3);
    CHECK_CLOSE(p.rps_max[2], 3.0, 0, "motor range");
    const char *typo = "terrains: [glass-beads-1mm]\nk: 2\ngrid: {step_dg: 1}\n";
    int st = sw_holes_problem_load_string(&p, typo, strlen(typo), "typo.yaml", NULL);
    assert_int_equal(st, SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "typo.yaml:3:"));
    assert_non_null(strstr(sw_errmsg(), "did you mean 'step_deg'"));
    const char *top = "terrains: [glass-beads-1mm]\nobjectve: worst\n";
    assert_int_equal(sw_holes_problem_load_string(&p, top, strlen(top), "top.yaml", NULL), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "did you mean 'objective'"));
    const char *range = "terrains: [{terrain: poppy-seeds-cp, motor_rps: {min: 3, max: 1}}]\n";
    assert_int_equal(sw_holes_problem_load_string(&p, range, strlen(range), "range.yaml", NULL), SW_ERR_RANGE);
    assert_non_null(strstr(sw_errmsg(), "range.yaml:1:"));
    const char *bigk = "k: 9\n";
    assert_int_equal(sw_holes_problem_load_string(&p, bigk, strlen(bigk), "k.yaml", NULL), SW_ERR_RANGE);
}

/* Rows of pins: the paper's robot prints two holes 0.5 deg apart (two
 * rows) but not three (three rows: tail.journal_engage), by
 * sw_parts_margins directly; so three holes within 2 deg cannot be
 * printed, and two can, without a third. */
static int margins_hold(int n, double step)
{
    sw_design d;
    sw_design_default(&d);
    d.n_slope_holes = n;
    for (int i = 0; i < n; i++) d.slope_holes[i] = (20 + step * i) * DEG;
    d.slope = d.slope_holes[0];
    sw_parts_margin m[96];
    size_t cnt = 0;
    int failed = -1;
    assert_int_equal(sw_parts_margins(&d, m, 96, &cnt, &failed), SW_OK);
    return failed < 0;
}

static void test_rows(void **state)
{
    (void)state;
    assert_true(margins_hold(2, 0.5));
    assert_false(margins_hold(3, 0.5));
    sw_holes_problem p;
    sw_holes_problem_init(&p);
    p.k = 3;
    p.slope_min_deg = 20, p.slope_max_deg = 22, p.step_deg = 1;
    sw_holes_result *r = NULL;
    assert_int_equal(sw_holes_solve(&r, &p, NULL, NULL), SW_ERR_RANGE);
    assert_null(r);
    assert_non_null(strstr(sw_errmsg(), "rows of pins"));
    p.k = 2;
    assert_int_equal(sw_holes_solve(&r, &p, NULL, NULL), SW_OK);
    assert_int_equal(r->max_rows, 2);
    assert_int_equal(r->best.k, 2);
    sw_parts_margin m[96]; /* the design to print, checked here */
    size_t cnt = 0;
    int failed = -1;
    assert_int_equal(sw_parts_margins(&r->design, m, 96, &cnt, &failed), SW_OK);
    assert_int_equal(failed, -1);
    assert_true(r->buildable);
    assert_int_equal(r->next.k, 0); /* three do not fit */
    assert_true(isnan(r->gain_mm_s));
    sw_holes_result_free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_files),
        cmocka_unit_test(test_rows),
        cmocka_unit_test(test_k2_pairs),
        cmocka_unit_test(test_worst_case),
        cmocka_unit_test(test_k1_brute_force),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
