/* Objectives of any quantity and Pareto fronts (issue 16).  References
 * come from sw_steady_solve directly or from other algorithms: an
 * objective's value against the quantity table on each terrain combined by
 * hand; the ends of a front against single-objective optima found by a
 * different algorithm (BOBYQA, and Ipopt); non-domination checked pair by
 * pair; every point's design file loaded and solved again. */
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

static const char *src_dir(void)
{
    const char *s = getenv("SW_SOURCE_DIR");
    return s && *s ? s : ".";
}

/* ---- parsing: texts, names, errors ---------------------------------------------- */

static void test_parse(void **state)
{
    (void)state;
    const char *tn[] = {"glass-beads-1mm", "poppy-seeds-lp"};
    sw_objective o;
    /* the first studies' four keep their texts and column names */
    assert_int_equal(sw_objective_parse(&o, "maximize speed", 2, tn), SW_OK);
    assert_string_equal(o.text, "maximize speed");
    assert_string_equal(o.quantity, "speed_mm_s");
    assert_int_equal(sw_objective_parse(&o, "maximize   worst_case_speed", 2, tn), SW_OK);
    assert_string_equal(o.text, "maximize worst_case_speed");
    assert_string_equal(o.quantity, "worst_case_speed_mm_s");
    assert_int_equal(o.terms[0].over, SW_OVER_WORST);
    assert_int_equal(sw_objective_parse(&o, "maximize worst speed_mm_s", 2, tn), SW_OK);
    assert_string_equal(o.text, "maximize worst_case_speed"); /* the same objective, the same name */
    /* any quantity, sums, one terrain */
    assert_int_equal(sw_objective_parse(&o, "minimize torque_Nm", 2, tn), SW_OK);
    assert_string_equal(o.quantity, "torque_Nm");
    assert_int_equal(o.maximize, 0);
    assert_int_equal(sw_objective_parse(&o, "minimize cost_of_transport + 0.01 * mass_g - 2 worst speed_mm_s", 2, tn),
                     SW_OK);
    assert_int_equal(o.n_terms, 3);
    assert_true(o.terms[1].weight == 0.01 && o.terms[2].weight == -2);
    assert_int_equal(o.terms[2].over, SW_OVER_WORST);
    assert_string_equal(o.quantity, "objective");
    assert_string_equal(o.text, "minimize cost_of_transport + 0.01 mass_g - 2 worst speed_mm_s");
    assert_int_equal(sw_objective_parse(&o, "maximize speed_mm_s@poppy-seeds-lp", 2, tn), SW_OK);
    assert_int_equal(o.terms[0].over, SW_OVER_TERRAIN);
    assert_int_equal(o.terms[0].terrain, 1);
    assert_int_equal(sw_objective_parse(&o, "minimize margin.shell.bend_deg", 2, tn), SW_OK);
    assert_int_equal(sw_objective_parse(&o, "maximize wave_bound_mm_s", 2, tn), SW_OK); /* a row no constraint bounds */
    /* errors */
    assert_int_equal(sw_objective_parse(&o, "minimize torqe_Nm", 2, tn), SW_ERR_INVALID);
    assert_non_null(strstr(sw_errmsg(), "did you mean 'torque_Nm'"));
    assert_int_equal(sw_objective_parse(&o, "maximize speed_mm_s@sand", 2, tn), SW_ERR_INVALID);
    assert_int_equal(sw_objective_parse(&o, "enlarge speed", 2, tn), SW_ERR_INVALID);
    assert_int_equal(sw_objective_parse(&o, "maximize", 2, tn), SW_ERR_INVALID);
    assert_int_equal(sw_objective_parse(&o, "maximize speed *", 2, tn), SW_ERR_INVALID);
    assert_int_equal(sw_objective_parse(&o, "maximize speed + + mass_g", 2, tn), SW_ERR_INVALID);
    assert_int_equal(sw_objective_parse(&o, "maximize a + b + c + d + e", 2, tn), SW_ERR_INVALID);
}

/* ---- values: the objective against the quantities on each terrain ------------------- */

static void test_values(void **state)
{
    (void)state;
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    sw_problem_init(s);
    s->n_terrains = 2;
    assert_int_equal(sw_terrain_preset(&s->terrains[1], "poppy-seeds-lp"), SW_OK);
    s->weights[0] = 3; /* normalised: 0.75, 0.25 */
    s->weights[1] = 1;
    assert_int_equal(sw_problem_add_range(s, "anchor.slope_deg", 10, 30), SW_OK);
    const char *tn[] = {s->terrains[0].name, s->terrains[1].name};
    double x[] = {24};
    /* the reference: each terrain solved here, combined by hand */
    sw_design d = s->base;
    assert_int_equal(sw_design_set(&d, "anchor.slope_deg", 24), SW_OK);
    sw_steady_result r[2];
    for (int k = 0; k < 2; k++) assert_int_equal(sw_steady_solve(&r[k], &d, &s->terrains[k], &s->model), SW_OK);
    assert_false(r[0].stuck || r[1].stuck);
    double v[2], tq[2];
    for (int k = 0; k < 2; k++) {
        v[k] = r[k].speed * 1e3;
        tq[k] = r[k].torque;
    }
    struct {
        const char *text;
        double want;
    } cases[] = {
        {"maximize speed", 0.75 * v[0] + 0.25 * v[1]},
        {"maximize worst speed_mm_s", fmin(v[0], v[1])},
        {"minimize worst torque_Nm", fmax(tq[0], tq[1])},
        {"maximize speed_mm_s@poppy-seeds-lp", v[1]},
        {"maximize mean speed_mm_s - 0.05 mass_g", 0.75 * v[0] + 0.25 * v[1] - 0.05 * d.mass * 1e3},
        {"minimize axial_length_mm", 0},
    };
    sw_derived dv;
    sw_design_derive(&dv, &d);
    cases[5].want = dv.axial_length * 1e3;
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        assert_int_equal(sw_objective_parse(&s->objective, cases[i].text, 2, tn), SW_OK);
        sw_opt_record rec;
        assert_int_equal(sw_problem_evaluate(&rec, s, x), SW_OK);
        /* the same operations in another order: a few ulp apart at most */
        print_message("%-42s %.12g (by hand %.12g)\n", cases[i].text, rec.objective, cases[i].want);
        CHECK_CLOSE(rec.objective, cases[i].want, 1e-12 * fabs(cases[i].want) + 1e-15, cases[i].text);
    }
    /* a constraint on an expression holds the mean, not the worst terrain */
    assert_int_equal(sw_objective_parse(&s->objective, "maximize speed", 2, tn), SW_OK);
    assert_int_equal(sw_problem_add_constraint(s, "mean speed_mm_s", 0, INFINITY), SW_OK);
    sw_opt_record rec;
    assert_int_equal(sw_problem_evaluate(&rec, s, x), SW_OK);
    CHECK_CLOSE(rec.constraint[0], 0.75 * v[0] + 0.25 * v[1], 1e-12 * v[0], "mean speed_mm_s");
    assert_int_equal(sw_problem_add_constraint(s, "mean spead_mm_s", 0, INFINITY), SW_ERR_INVALID);
    free(s);
}

/* ---- a front: speed against cost of transport on glass beads ------------------------ */

static void front_problem(sw_problem *s, int points)
{
    char path[1024];
    snprintf(path, sizeof path, "%s/designs/study-front.yaml", src_dir());
    assert_int_equal(sw_problem_load(s, path), SW_OK);
    s->front_points = points;
}

/* The single-objective optimum of objective j by another algorithm. */
static double alone(const sw_problem *s0, int j, const char *alg)
{
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    *s = *s0;
    s->n_objectives = 0;
    s->objective = s0->objectives[j];
    s->no_sensitivities = 1;
    snprintf(s->algorithm, sizeof s->algorithm, "%s", alg);
    s->xtol = 1e-8;
    s->max_evaluations = 2000;
    sw_opt_result *r;
    assert_int_equal(sw_optimize(&r, s, NULL, NULL), SW_OK);
    assert_true(r->feasible);
    double f = r->best.objective;
    print_message("objective %d alone by %s: %.10g at", j + 1, alg, f);
    for (int i = 0; i < s->n_vars; i++) print_message(" %.8g", r->best.x[i]);
    print_message(" (%ld evaluations)\n", r->evaluations);
    sw_opt_result_free(r);
    free(s);
    return f;
}

static void test_front(void **state)
{
    (void)state;
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    front_problem(s, 12);
    assert_int_equal(s->n_objectives, 2);
    sw_opt_front *f;
    assert_int_equal(sw_opt_front_run(&f, s, NULL, NULL), SW_OK);
    print_message("front: %d points of %d solutions, %ld evaluations, %.3g s\n", f->n_points, f->solutions,
                  f->evaluations, f->wall_time);
    for (int p = 0; p < f->n_points; p++)
        print_message("  %2d  %.8g mm/s  %.8g  x = %.6g %.6g\n", p + 1, f->points[p].f[0], f->points[p].f[1],
                      f->points[p].x[0], f->points[p].x[1]);
    assert_true(f->n_points >= 10);
    /* non-dominated, pair by pair: each better in one objective than every other is in it */
    for (int a = 0; a < f->n_points; a++)
        for (int b = 0; b < f->n_points; b++) {
            if (a == b) continue;
            const double *fa = f->points[a].f, *fb = f->points[b].f;
            int b_dominates = fb[0] >= fa[0] && fb[1] <= fa[1] && (fb[0] > fa[0] || fb[1] < fa[1]);
            assert_false(b_dominates);
        }
    /* the ends against the single objectives' optima found by other
     * algorithms: BOBYQA's quadratic models (speed at the bounds' corner)
     * and Ipopt (the cost of transport's interior minimum); 1e-4 relative
     * is the tolerance, ~100x the runs' xtol in f at a smooth
     * optimum */
    double vmax = alone(s, 0, "nlopt:LN_BOBYQA"), cmin = alone(s, 1, "ipopt");
    const sw_opt_front_point *first = &f->points[0], *last = &f->points[f->n_points - 1];
    assert_true(fabs(first->f[0] - vmax) <= 1e-4 * vmax);
    assert_true(fabs(last->f[1] - cmin) <= 1e-4 * cmin);
    /* no point beats the optima (within the same tolerance) */
    for (int p = 0; p < f->n_points; p++) {
        assert_true(f->points[p].f[0] <= vmax * (1 + 1e-4));
        assert_true(f->points[p].f[1] >= cmin * (1 - 1e-4));
    }
    /* every point's design: written, loaded back and solved again gives its objectives */
    char dir[512];
    assert_int_equal(sw_test_mkdtemp(dir, sizeof dir, "front"), 0);
    assert_int_equal(sw_opt_front_write(f, s, dir), SW_OK);
    for (int p = 0; p < f->n_points; p++) {
        char path[1200];
        snprintf(path, sizeof path, "%s/points/point-%02d.yaml", dir, p + 1);
        sw_design d;
        assert_int_equal(sw_design_load(&d, path), SW_OK);
        sw_steady_result r;
        assert_int_equal(sw_steady_solve(&r, &d, &s->terrains[0], &s->model), SW_OK);
        assert_true(r.speed * 1e3 == f->points[p].f[0]); /* the same bits: the design file round-trips */
        assert_true(r.cost_of_transport == f->points[p].f[1]);
    }
    sw_opt_front *g;
    assert_int_equal(sw_opt_front_load(&g, dir), SW_OK);
    assert_int_equal(g->n_points, f->n_points);
    for (int p = 0; p < f->n_points; p++) CHECK_CLOSE(g->points[p].f[1], f->points[p].f[1], 1e-9 * f->points[p].f[1], "front.json"); /* 10 digits */
    sw_opt_front_free(g);
    sw_test_rm_rf(dir);
    sw_opt_front_free(f);
    free(s);
}

/* Three objectives: a grid of levels of the second and third; the ends
 * stay (each best in its own objective), every point non-dominated. */
static void test_front3(void **state)
{
    (void)state;
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    front_problem(s, 9);
    const char *tn[] = {s->terrains[0].name};
    assert_int_equal(sw_objective_parse(&s->objectives[2], "minimize power_W", 1, tn), SW_OK);
    s->n_objectives = 3;
    sw_opt_front *f;
    assert_int_equal(sw_opt_front_run(&f, s, NULL, NULL), SW_OK);
    print_message("three objectives: %d points of %d solutions (%d runs, %d infeasible), %.3g s\n", f->n_points,
                  f->solutions, f->runs, f->infeasible_runs, f->wall_time);
    assert_int_equal(f->runs, 3 + 9);
    assert_true(f->n_points >= 3);
    for (int a = 0; a < f->n_points; a++)
        for (int b = 0; b < f->n_points; b++) {
            if (a == b) continue;
            const double *fa = f->points[a].f, *fb = f->points[b].f;
            int ge = fb[0] >= fa[0] && fb[1] <= fa[1] && fb[2] <= fa[2];
            int gt = fb[0] > fa[0] || fb[1] < fa[1] || fb[2] < fa[2];
            assert_false(ge && gt);
        }
    /* each objective's best over the front is its end's (the payoff table's
     * diagonal): never worse (the end, or a point dominating it, is on the
     * front), better only by the runs' convergence (1e-6 relative: xtol
     * 1e-4 of the ranges at a smooth optimum moves f by ~1e-8; measured
     * 6.5e-10 for the cost of transport) */
    for (int j = 0; j < 3; j++) {
        double best = f->maximize[j] ? -INFINITY : INFINITY;
        for (int p = 0; p < f->n_points; p++)
            best = f->maximize[j] ? fmax(best, f->points[p].f[j]) : fmin(best, f->points[p].f[j]);
        print_message("objective %d: best on the front %.12g, its end %.12g\n", j + 1, best, f->payoff[j][j]);
        double e = f->payoff[j][j], tol = 1e-6 * fabs(e);
        if (f->maximize[j]) assert_true(best >= e && best <= e + tol);
        else assert_true(best <= e && best >= e - tol);
    }
    sw_opt_front_free(f);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse),
        cmocka_unit_test(test_values),
        cmocka_unit_test(test_front),
        cmocka_unit_test(test_front3),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
