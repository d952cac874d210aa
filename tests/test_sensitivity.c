/* Sensitivities and active bounds at the optimum (issue 16,
 * src/optimize/sensitivity.c).  Every number sw_opt_sensitivities reports
 * is checked against an independent computation: the elasticities of the
 * paper-robot study against central differences of the RE-SOLVED optimum
 * (sw_optimize run again with the parameter moved up and down), the active
 * bounds' multipliers against a direct one-sided difference of the
 * objective into the range and against the re-solved optimum with the
 * bound moved, and a constraint's multiplier against the re-solved optimum
 * with the constraint's bound moved (d f* / d b = multiplier, the sign
 * convention of docs/optimize.md), together with the envelope theorem's
 * constraint term (elasticities of a problem whose optimum sits on a
 * constraint, not on a bound). */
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

static const char *src_dir(void)
{
    const char *s = getenv("SW_SOURCE_DIR");
    return s && *s ? s : ".";
}

/* The re-solved optimum f* of study s, as tight as the search goes: xtol
 * 1e-9 of each range, so that its error in f* (at most |slope| x 1e-9 x
 * range, ~1e-8 mm/s here) divided by the test's step is far below 1e-3 in
 * an elasticity. */
static double resolve(const sw_problem *s0)
{
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    *s = *s0;
    s->xtol = 1e-9;
    s->ftol_rel = 0;
    s->max_evaluations = 3000;
    s->no_sensitivities = 1;
    sw_opt_result *r = NULL;
    assert_int_equal(sw_optimize(&r, s, NULL, NULL), SW_OK);
    assert_true(r->feasible);
    assert_null(r->sensitivity);
    double f = r->best.objective;
    sw_opt_result_free(r);
    free(s);
    return f;
}

static const sw_opt_sens_param *param(const sw_opt_sensitivity *t, const char *name)
{
    for (int k = 0; k < t->n_params; k++)
        if (!strcmp(t->params[k].name, name)) return &t->params[k];
    fail_msg("no parameter %s", name);
    return NULL;
}

/* A design key or terrain 0's zeta set to v in a copy of s. */
static void set_param(sw_problem *s, const char *name, double v)
{
    if (!strncmp(name, "terrain.zeta_N_per_cm3", 22)) sw_terrain_set_zeta(&s->terrains[0], v * 1e6);
    else assert_int_equal(sw_design_set(&s->base, name, v), SW_OK);
}

/* Elasticity of the re-solved optimum: (f*(p(1+h)) - f*(p(1-h))) / (2 h f*).
 * h = 2e-3 (the library differences with 1e-3 at fixed x): the central
 * difference's truncation error is ~h^2 times the ratio of third to first
 * derivatives (O(1) in relative terms for these dependences), ~4e-6, and
 * the re-solve's error over 2h is ~1e-6: both well below the 1e-3
 * tolerance.  Larger steps see the model's discretisation: the speed has
 * small kinks on the scale of 0.5 % in the mass and of 0.1 mm in the shell
 * diameter (measured: mass elasticities at the power bound -1.26453,
 * -1.26461, -1.25845 with h = 1e-3, 2e-3, 5e-3), so h stays below it. */
static double resolved_elasticity(const sw_problem *s, const char *name, double p, double fstar)
{
    const double h = 2e-3;
    sw_problem *c = malloc(sizeof *c);
    assert_non_null(c);
    *c = *s;
    set_param(c, name, p * (1 + h));
    double fp = resolve(c);
    *c = *s;
    set_param(c, name, p * (1 - h));
    double fm = resolve(c);
    free(c);
    return (fp - fm) / (2 * h * fstar);
}

static void check_elasticities(const sw_problem *s, const sw_opt_result *r, const char *const *names, int n)
{
    const sw_opt_sensitivity *t = r->sensitivity;
    for (int i = 0; i < n; i++) {
        const sw_opt_sens_param *q = param(t, names[i]);
        assert_true(isfinite(q->elasticity));
        double e = resolved_elasticity(s, names[i], q->value, t->objective);
        print_message("  %-40s elasticity %+.6f, re-solved %+.6f\n", names[i], q->elasticity, e);
        assert_true(fabs(e) > 0.01); /* not a tiny one: the check means something */
        assert_true(fabs(q->elasticity - e) < 1e-3);
    }
}

static void load_paper(sw_problem *s)
{
    char path[512];
    snprintf(path, sizeof path, "%s/designs/study-paper-robot.yaml", src_dir());
    assert_int_equal(sw_problem_load(s, path), SW_OK);
}

static double objective_at(const sw_problem *s, const double *x)
{
    sw_opt_record rec;
    assert_int_equal(sw_problem_evaluate(&rec, s, x), SW_OK);
    assert_int_equal(rec.status, SW_EVAL_OK);
    return rec.objective;
}

/* The paper-robot study: its optimum is the corner (30 deg, 3 rev/s); both
 * bounds are active, their multipliers are the objective's slopes there. */
static void test_paper_robot(void **state)
{
    (void)state;
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    load_paper(s);
    sw_opt_result *r = NULL;
    assert_int_equal(sw_optimize(&r, s, NULL, NULL), SW_OK);
    assert_true(r->feasible);
    const sw_opt_sensitivity *t = r->sensitivity;
    assert_non_null(t);
    assert_true(t->ok);
    print_message("paper robot: f* = %.6f mm/s, %d active, %d parameters, %ld evaluations, %.3f s\n", t->objective,
                  t->n_active, t->n_params, t->evaluations, t->wall_time);
    /* the active set: both variables on their upper bounds, no constraint */
    assert_int_equal(t->n_active, 2);
    for (int a = 0; a < 2; a++) {
        const sw_opt_active *ac = &t->active[a];
        assert_int_equal(ac->constraint, 0);
        assert_int_equal(ac->side, 1);
        assert_string_equal(ac->name, s->vars[ac->index].key);
        assert_true(ac->bound == s->vars[ac->index].upper);
        assert_non_null(strstr(ac->advice, "upper bound"));
        /* the one-sided slope into the range, directly: Richardson's
         * second-order combination of two backward differences (steps d and
         * 2d, d = 1e-3 of the range: truncation ~d^2 f''' ~1e-6 relative,
         * rounding ~1e-10 / 1e-3) against the library's second-order
         * three-point formula with step 1e-4 of the range */
        double x[SW_OPT_MAX_VARS];
        memcpy(x, r->best.x, sizeof x);
        int i = ac->index;
        double d = 1e-3 * (s->vars[i].upper - s->vars[i].lower);
        double f0 = objective_at(s, x);
        x[i] = r->best.x[i] - d;
        double f1 = objective_at(s, x);
        x[i] = r->best.x[i] - 2 * d;
        double f2 = objective_at(s, x);
        double d1 = (f0 - f1) / d, d2 = (f0 - f2) / (2 * d), slope = 2 * d1 - d2;
        print_message("  %-18s multiplier %.6f, direct slope %.6f\n", ac->name, ac->multiplier, slope);
        assert_true(ac->multiplier > 0); /* maximize: the bound holds the speed back */
        assert_true(fabs(ac->multiplier - slope) < 1e-4 * fabs(slope));
        assert_true(fabs(ac->widen_gain - ac->multiplier * 0.1 * (s->vars[i].upper - s->vars[i].lower)) <
                    1e-12 * fabs(ac->widen_gain));
    }
    /* the multiplier is d f* / d bound: the re-solved optimum with the motor
     * speed's upper bound moved by +-0.1 % (central: error ~ (3e-3)^2
     * relative; the re-solve's ~1e-8; +-1 % gives 4e-4 off: curvature) */
    for (int a = 0; a < 2; a++) {
        const sw_opt_active *ac = &t->active[a];
        if (strcmp(ac->name, "motor.speed_rps")) continue;
        sw_problem *c = malloc(sizeof *c);
        assert_non_null(c);
        *c = *s;
        double db = 1e-3 * ac->bound;
        c->vars[ac->index].upper = ac->bound + db;
        double fp = resolve(c);
        c->vars[ac->index].upper = ac->bound - db;
        double fm = resolve(c);
        free(c);
        double dfdb = (fp - fm) / (2 * db);
        print_message("  motor.speed_rps bound: multiplier %.6f, re-solved d f*/d b %.6f\n", ac->multiplier, dfdb);
        assert_true(fabs(ac->multiplier - dfdb) < 1e-3 * fabs(dfdb));
    }
    /* elasticities against the re-solved optimum: design keys of every
     * part and a terrain parameter */
    static const char *const names[] = {"mass_g", "terrain.zeta_N_per_cm3@glass-beads-1mm", "rod.length_mm",
                                        "rod.helix_angle_deg", "rod.coils",
                                        "anchor.foot_below_axis_mm"};
    check_elasticities(s, r, names, 6);
    /* the variables: on a bound, the multiplier times x / f* */
    for (int a = 0; a < 2; a++) {
        const sw_opt_sens_param *q = param(t, t->active[a].name);
        assert_int_equal(q->kind, 2);
        assert_true(fabs(q->elasticity - t->active[a].multiplier * q->value / t->objective) <
                    1e-12 * fabs(q->elasticity));
    }
    sw_opt_result_free(r);
    free(s);
}

/* An optimum on a constraint, inside every range: the paper robot at its
 * 15 deg hole with the motor speed free in [0.5, 3] and its power at most
 * what 2 rev/s takes.  The speed and the power both rise with the motor
 * speed, so the optimum is where the power reaches its bound. */
static void test_active_constraint(void **state)
{
    (void)state;
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    sw_problem_init(s);
    snprintf(s->name, sizeof s->name, "power-bound");
    assert_int_equal(sw_problem_add_range(s, "motor.speed_rps", 0.5, 3), SW_OK);
    s->xtol = 1e-9;
    s->ftol_rel = 0;
    s->max_evaluations = 3000;
    /* the power at 2 rev/s, from the evaluator */
    sw_design d = s->base;
    assert_int_equal(sw_design_set(&d, "motor.speed_rps", 2), SW_OK);
    sw_steady_result sr;
    assert_int_equal(sw_steady_solve(&sr, &d, &s->terrains[0], &s->model), SW_OK);
    double pmax = sr.power;
    assert_int_equal(sw_problem_add_constraint(s, "power_W", -INFINITY, pmax), SW_OK);
    sw_opt_result *r = NULL;
    assert_int_equal(sw_optimize(&r, s, NULL, NULL), SW_OK);
    assert_true(r->feasible);
    const sw_opt_sensitivity *t = r->sensitivity;
    assert_non_null(t);
    assert_true(t->ok);
    print_message("power bound %.6g W: optimum %.6f rev/s, f* %.6f mm/s\n", pmax, r->best.x[0], t->objective);
    assert_true(fabs(r->best.x[0] - 2) < 1e-4);
    assert_int_equal(t->n_active, 1);
    const sw_opt_active *ac = &t->active[0];
    assert_int_equal(ac->constraint, 1);
    assert_string_equal(ac->name, "power_W");
    assert_int_equal(ac->side, 1);
    assert_true(ac->multiplier > 0); /* more power allowed: faster */
    /* the stationarity holds with the multiplier: one variable, one constraint */
    assert_true(t->kkt_residual < 1e-6);
    /* d f* / d b from the re-solved optimum with the bound moved by +-0.5 %
     * (central: error ~ (5e-3)^2 relative; the re-solve meets the
     * constraint to ~1e-6 of its scale in both, which cancels) */
    sw_problem *c = malloc(sizeof *c);
    assert_non_null(c);
    double db = 5e-3 * pmax;
    *c = *s;
    c->constraints[0].upper = pmax + db;
    double fp = resolve(c);
    *c = *s;
    c->constraints[0].upper = pmax - db;
    double fm = resolve(c);
    free(c);
    double dfdb = (fp - fm) / (2 * db);
    print_message("  power_W multiplier %.6f mm/s per W, re-solved %.6f\n", ac->multiplier, dfdb);
    assert_true(fabs(ac->multiplier - dfdb) < 1e-3 * fabs(dfdb));
    /* the envelope theorem's constraint term: these parameters move both the
     * speed and the power, and the re-solved optimum moves along the bound */
    static const char *const names[] = {"mass_g", "terrain.zeta_N_per_cm3@glass-beads-1mm", "rod.length_mm",
                                        "anchor.slope_deg"};
    check_elasticities(s, r, names, 4);
    for (int k = 0; k < 4; k++) assert_true(isfinite(param(t, names[k])->dg[0]));
    sw_opt_result_free(r);
    free(s);
}

/* sensitivities: false: none computed, the run unchanged. */
static void test_switch(void **state)
{
    (void)state;
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    load_paper(s);
    sw_opt_result *a = NULL, *b = NULL;
    assert_int_equal(sw_optimize(&a, s, NULL, NULL), SW_OK);
    s->no_sensitivities = 1;
    assert_int_equal(sw_optimize(&b, s, NULL, NULL), SW_OK);
    assert_non_null(a->sensitivity);
    assert_null(b->sensitivity);
    assert_int_equal(a->evaluations, b->evaluations); /* not in the history */
    assert_true(a->best.objective == b->best.objective);
    sw_opt_result_free(a);
    sw_opt_result_free(b);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_paper_robot),
        cmocka_unit_test(test_active_constraint),
        cmocka_unit_test(test_switch),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
