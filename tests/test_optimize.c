/* Optimization (issue 4): a known optimum found by dense sampling, the best
 * design re-evaluating to the reported objective, constraints that hold,
 * gradients against central differences, smoothness of the evaluator,
 * failing evaluations recorded, reproducibility, study files with errors,
 * and Ipopt's silence.  Reference values come from sw_steady_solve directly,
 * never from the optimize module. */
#define _POSIX_C_SOURCE 200809L

#include <fcntl.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "sidewind/sidewind.h"

static const char *src_dir(void)
{
    const char *s = getenv("SW_SOURCE_DIR");
    return s && *s ? s : ".";
}

/* Speed (mm/s) of the default design with keys set, on glass beads, from
 * the evaluator itself; NaN without a steady state. */
static double speed_of(int n, const char *const *keys, const double *vals)
{
    sw_design d;
    sw_design_default(&d);
    for (int i = 0; i < n; i++) assert_int_equal(sw_design_set(&d, keys[i], vals[i]), SW_OK);
    sw_terrain t;
    sw_terrain_default(&t);
    sw_steady_result r;
    if (sw_steady_solve(&r, &d, &t, NULL) != SW_OK) return NAN;
    return r.speed * 1e3;
}

static double speed_foot_at_20(double width)
{
    const char *k[] = {"anchor.slope_deg", "anchor.foot_width_mm"};
    double v[] = {20, width};
    return speed_of(2, k, v);
}

/* The known-optimum problem: the feet's width at the 20 deg slope (1.5
 * rev/s) has an interior maximum of the speed, about 27 mm (the speed rises
 * with the width below it and falls beyond, smoothly).  The motor speed,
 * this problem until the physics of issue 12, has none in front mode: the
 * speed rises with it over 0.5-3.5 rev/s at every slope. */
#define FOOT_LO 10.0
#define FOOT_HI 50.0
#define FOOT_STEP 0.08 /* dense sampling: 500 steps over the range */
static void study_foot20(sw_problem *s, const char *alg)
{
    sw_problem_init(s);
    snprintf(s->name, sizeof s->name, "foot20");
    assert_int_equal(sw_design_set(&s->base, "anchor.slope_deg", 20), SW_OK);
    assert_int_equal(sw_problem_add_range(s, "anchor.foot_width_mm", FOOT_LO, FOOT_HI), SW_OK);
    snprintf(s->algorithm, sizeof s->algorithm, "%s", alg);
}

/* A cheap 1-D study for the tests of the run's machinery (silence, progress,
 * time limit): motor speed at 20 deg (about 1 ms an evaluation, ten times
 * faster than the feet's width). */
static void study_rps20(sw_problem *s, const char *alg)
{
    sw_problem_init(s);
    snprintf(s->name, sizeof s->name, "rps20");
    assert_int_equal(sw_design_set(&s->base, "anchor.slope_deg", 20), SW_OK);
    assert_int_equal(sw_problem_add_range(s, "motor.speed_rps", 0.5, 1.75), SW_OK);
    snprintf(s->algorithm, sizeof s->algorithm, "%s", alg);
}

/* Dense sampling (FOOT_STEP), then golden-section refinement in the best
 * sample's bracket. */
static void dense_optimum(double *x_out, double *f_out)
{
    double bx = 0, bf = -1;
    for (int i = 0; i <= 500; i++) {
        double x = FOOT_LO + FOOT_STEP * i, f = speed_foot_at_20(x);
        if (f > bf) {
            bf = f;
            bx = x;
        }
    }
    double a = bx - FOOT_STEP, b = bx + FOOT_STEP, g = 0.5 * (sqrt(5.0) - 1);
    double c = b - g * (b - a), d = a + g * (b - a), fc = speed_foot_at_20(c), fd = speed_foot_at_20(d);
    for (int it = 0; it < 30; it++) {
        if (fc > fd) {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = speed_foot_at_20(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = speed_foot_at_20(d);
        }
    }
    *x_out = 0.5 * (a + b);
    *f_out = fc > fd ? fc : fd;
    if (bf > *f_out) {
        *f_out = bf;
        *x_out = bx;
    }
}

static double ref_x, ref_f;

static void test_known_optimum(void **state)
{
    (void)state;
    dense_optimum(&ref_x, &ref_f);
    print_message("dense sampling: %.6f mm/s at foot width %.4f mm\n", ref_f, ref_x);
    assert_true(ref_x > FOOT_LO + 5 && ref_x < FOOT_HI - 5); /* interior */
    static const char *const algs[] = {"nlopt:LN_BOBYQA", "nlopt:LN_COBYLA", "nlopt:LD_SLSQP", "ipopt", "auto"};
    for (size_t k = 0; k < sizeof algs / sizeof algs[0]; k++) {
        sw_problem s;
        study_foot20(&s, algs[k]);
        sw_opt_result *r = NULL;
        assert_int_equal(sw_optimize(&r, &s, NULL, NULL), SW_OK);
        assert_true(r->feasible);
        print_message("%-16s %.6f mm/s at %.4f mm, %ld evaluations (%s)\n", algs[k], r->best.objective,
                      r->best.x[0], r->evaluations, r->stop_reason);
        assert_true(r->best.objective >= 0.995 * ref_f);
        assert_true(r->best.objective <= ref_f * (1 + 1e-6)); /* no better than the true maximum */
        assert_true(fabs(r->best.x[0] - ref_x) < 0.05); /* mm */
        /* the reported objective is the evaluator's at the reported point */
        assert_true(r->best.objective == speed_foot_at_20(r->best.x[0]));
        sw_opt_result_free(r);
    }
}

/* ---- outputs: the best design file re-evaluates to the objective --------- */

static char tmpdir[256];

static void make_tmp(void)
{
    if (tmpdir[0]) return;
    snprintf(tmpdir, sizeof tmpdir, "%s/sw_test_optimize.XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    assert_non_null(mkdtemp(tmpdir));
}

static long count_lines(const char *path)
{
    FILE *f = fopen(path, "r");
    assert_non_null(f);
    long n = 0;
    int c;
    while ((c = fgetc(f)) != EOF) n += c == '\n';
    fclose(f);
    return n;
}

static void test_best_design_reevaluates(void **state)
{
    (void)state;
    make_tmp();
    char path[512], dir[400];
    snprintf(path, sizeof path, "%s/designs/study-paper-robot.yaml", src_dir());
    sw_problem s;
    assert_int_equal(sw_problem_load(&s, path), SW_OK);
    sw_opt_result *r = NULL;
    assert_int_equal(sw_optimize(&r, &s, NULL, NULL), SW_OK);
    assert_true(r->feasible);
    snprintf(dir, sizeof dir, "%s/paper/out", tmpdir);
    assert_int_equal(sw_opt_write(r, &s, dir), SW_OK);
    snprintf(path, sizeof path, "%s/best.yaml", dir);
    sw_design d;
    assert_int_equal(sw_design_load(&d, path), SW_OK);
    assert_memory_equal(&d.helix_angle, &r->best_design.helix_angle,
                        sizeof d - offsetof(sw_design, helix_angle)); /* every value, to the bit */
    sw_terrain t;
    sw_terrain_default(&t);
    sw_steady_result sr;
    assert_int_equal(sw_steady_solve(&sr, &d, &t, &s.model), SW_OK);
    assert_true(sr.speed * 1e3 == r->best.objective);
    /* every evaluation is a row of the history, and the files are complete */
    snprintf(path, sizeof path, "%s/history.csv", dir);
    assert_int_equal(count_lines(path), r->evaluations + 1);
    snprintf(path, sizeof path, "%s/summary.json", dir);
    assert_true(count_lines(path) > 10);
    /* the paper study: the model's best slope is the range's upper end */
    print_message("paper-robot study: %.4f mm/s at slope %.4g deg, %.4g rev/s (%ld evaluations, %.3f s)\n",
                  r->best.objective, r->best.x[0], r->best.x[1], r->evaluations, r->wall_time);
    assert_true(r->best.x[0] > 29.9);
    sw_opt_result_free(r);
}

/* ---- constraints hold in the best design ------------------------------------ */

static void test_constraints_hold(void **state)
{
    (void)state;
    /* a motor torque line that the fastest motor speed overloads: the torque
     * margin constraint (implicit) is active */
    static const char *const algs[] = {"nlopt:LN_COBYLA", "nlopt:LN_BOBYQA", "ipopt", "auto"};
    for (size_t k = 0; k < sizeof algs / sizeof algs[0]; k++) {
        sw_problem s;
        sw_problem_init(&s);
        assert_int_equal(sw_design_set(&s.base, "anchor.slope_deg", 30), SW_OK);
        assert_int_equal(sw_design_set(&s.base, "motor.stall_torque_Nm", 0.025), SW_OK);
        assert_int_equal(sw_design_set(&s.base, "motor.no_load_rps", 3), SW_OK);
        assert_int_equal(sw_design_set(&s.base, "motor.speed_rps", 1.0), SW_OK);
        assert_int_equal(sw_problem_add_range(&s, "motor.speed_rps", 0.5, 2.5), SW_OK);
        assert_int_equal(sw_problem_add_constraint(&s, "sinkage_mm", -INFINITY, 9.6), SW_OK);
        snprintf(s.algorithm, sizeof s.algorithm, "%s", algs[k]);
        sw_opt_result *r = NULL;
        assert_int_equal(sw_optimize(&r, &s, NULL, NULL), SW_OK);
        assert_true(r->feasible);
        int found = 0;
        for (int j = 0; j < r->n_constraints; j++) found += !strcmp(r->constraints[j].quantity, "torque_margin_Nm");
        assert_int_equal(found, 1);
        /* check from an independent evaluation of the best design */
        sw_terrain t;
        sw_terrain_default(&t);
        sw_steady_result sr;
        assert_int_equal(sw_steady_solve(&sr, &r->best_design, &t, NULL), SW_OK);
        print_message("%-16s %.5f rev/s: %.4f mm/s, torque margin %.3g N m, sinkage %.4f mm\n", algs[k], r->best.x[0],
                      sr.speed * 1e3, sr.torque_margin, sr.sinkage * 1e3);
        assert_true(sr.torque_margin >= 0);
        assert_true(sr.sinkage * 1e3 <= 9.6);
        assert_true(sr.speed <= sr.wave_bound);
        /* active: the unconstrained optimum (the range's end, 2.5 rev/s: the speed rises with the
         * motor speed) is beyond it */
        assert_true(r->best.x[0] < 1.5 && r->best.x[0] > 1.0);
        assert_true(sr.torque_margin < 2e-4 || sr.sinkage * 1e3 > 9.59);
        /* and the quantities agree with sw_opt_quantity_eval */
        double v;
        assert_int_equal(sw_opt_quantity_eval(&v, "torque_margin_Nm", &r->best_design, &sr), SW_OK);
        assert_true(v == sr.torque_margin);
        /* the moments, in N m and in m g R (R the shell radius), bit for bit */
        double mgr = r->best_design.mass * 9.80665 * 0.5 * r->best_design.shell_diameter;
        const char *mq[4] = {"roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"};
        double mw[4] = {sr.roll_moment, sr.roll_moment / mgr, sr.yaw_moment, sr.yaw_moment / mgr};
        for (int m = 0; m < 4; m++) {
            assert_non_null(sw_opt_quantity_find(mq[m]));
            assert_int_equal(sw_opt_quantity_find(mq[m])->kind, SW_QTY_RESULT);
            assert_int_equal(sw_opt_quantity_eval(&v, mq[m], &r->best_design, &sr), SW_OK);
            assert_memory_equal(&v, &mw[m], sizeof v);
            assert_true(isfinite(v)); /* moving: the solver gives them */
        }
        /* no moments (no steady state): not applicable, NaN */
        sw_steady_result none = sr;
        none.roll_moment = none.yaw_moment = NAN;
        for (int m = 0; m < 4; m++) {
            assert_int_equal(sw_opt_quantity_eval(&v, mq[m], &r->best_design, &none), SW_OK);
            assert_true(isnan(v));
        }
        sw_opt_result_free(r);
    }
}

/* The helix-fit constraint of a geometry study, and exact enumeration. */
static void test_geometry_discrete(void **state)
{
    (void)state;
    sw_problem s;
    sw_problem_init(&s);
    assert_int_equal(sw_design_set(&s.base, "anchor.slope_deg", 22.5), SW_OK);
    assert_int_equal(sw_problem_add_range(&s, "rod.helix_angle_deg", 40, 85), SW_OK);
    double coils[] = {1, 2, 3};
    assert_int_equal(sw_problem_add_set(&s, "rod.coils", 3, coils), SW_OK);
    assert_int_equal(sw_problem_add_range(&s, "rod.length_mm", 250, 450), SW_OK);
    s.max_evaluations = 300;
    sw_opt_result *r = NULL;
    assert_int_equal(sw_optimize(&r, &s, NULL, NULL), SW_OK);
    assert_true(r->feasible);
    assert_int_equal(r->combinations_run, 3);
    assert_int_equal(r->n_runs, 3);
    /* the best is the best of the combinations' runs */
    double best = -1;
    for (int k = 0; k < r->n_runs; k++)
        if (r->runs[k].best_objective > best) best = r->runs[k].best_objective;
    assert_true(best == r->best.objective);
    /* the helix fits the shells in the best design, the design is valid,
     * and its parts can be built (the implicit buildability_margin >= 0) */
    sw_part_geometry geo;
    assert_int_equal(sw_parts_geometry(&geo, &r->best_design), SW_OK);
    sw_derived dv;
    sw_design_derive(&dv, &r->best_design);
    assert_true(dv.helix_envelope <= dv.inner_diameter);
    assert_int_equal(sw_design_validate(&r->best_design), SW_OK);
    /* some evaluations were rejected designs (helix too wide): recorded */
    assert_true(r->failed > 0);
    for (size_t i = 0; i < r->n_history; i++)
        if (r->history[i].status == SW_EVAL_INVALID) assert_non_null(strstr(r->history[i].message, "helix"));
    print_message("geometry: %.4f mm/s at alpha %.4g deg, n %g, L %.4g mm (%ld evaluations, %ld failed)\n",
                  r->best.objective, r->best.x[0], r->best.x[1], r->best.x[2], r->evaluations, r->failed);
    sw_opt_result_free(r);
}

/* Only discrete variables: the combinations are the designs. */
static void test_pure_enumeration(void **state)
{
    (void)state;
    sw_problem s;
    sw_problem_init(&s);
    double holes[] = {0, 7.5, 15, 22.5, 30};
    assert_int_equal(sw_problem_add_set(&s, "anchor.slope_deg", 5, holes), SW_OK);
    sw_opt_result *r = NULL;
    assert_int_equal(sw_optimize(&r, &s, NULL, NULL), SW_OK);
    assert_int_equal(r->evaluations, 5);
    double best = -1, bx = 0;
    for (int i = 0; i < 5; i++) {
        const char *k[] = {"anchor.slope_deg"};
        double f = speed_of(1, k, &holes[i]);
        assert_true(r->history[i].objective == f);
        if (f > best) best = f, bx = holes[i];
    }
    assert_true(r->best.objective == best);
    assert_true(r->best.x[0] == bx);
    assert_int_equal(r->stuck, 2); /* 0 and 7.5 deg: stuck, a valid result */
    sw_opt_result_free(r);
}

/* ---- gradients against central differences -------------------------------- */

static void test_gradient_check(void **state)
{
    (void)state;
    /* two variables at a moving point, an interior one and one on a bound.
     * The slope range starts at 19.5 deg: at 0.5 rev/s the speed (continuous,
     * piecewise smooth) has a kink near 20.01 deg, inside the reference's
     * forward stencil from 20 deg; 19.4-19.7 deg is free of kinks. */
    struct {
        double slope, rps;
    } pts[] = {{25, 1.2}, {21.3, 0.9}, {30, 2.0}, {19.5, 0.5}};
    for (size_t k = 0; k < sizeof pts / sizeof pts[0]; k++) {
        sw_problem s;
        sw_problem_init(&s);
        assert_int_equal(sw_design_set(&s.base, "motor.stall_torque_Nm", 0.05), SW_OK);
        assert_int_equal(sw_design_set(&s.base, "motor.no_load_rps", 4), SW_OK);
        /* a bed the rod fits whole: a split rod's pinned joints hold 0.025 N m,
         * less than this motor's line gives (0.035 N m at 1.2 rev/s), and the
         * test is of the gradients, not of the joints (test_split) */
        assert_int_equal(sw_design_set(&s.base, "printer.bed_x_mm", 400), SW_OK);
        assert_int_equal(sw_problem_add_range(&s, "anchor.slope_deg", 19.5, 30), SW_OK);
        assert_int_equal(sw_problem_add_range(&s, "motor.speed_rps", 0.5, 2.5), SW_OK);
        double x[2] = {pts[k].slope, pts[k].rps}, g[2], jac[2 * SW_OPT_MAX_CONSTRAINTS];
        int m = 0;
        assert_int_equal(sw_problem_gradient(g, jac, &m, &s, x), SW_OK);
        /* reference: central differences of the evaluator at two steps */
        const char *keys[] = {"motor.stall_torque_Nm", "motor.no_load_rps", "anchor.slope_deg", "motor.speed_rps"};
        for (int i = 0; i < 2; i++) {
            double range = i == 0 ? 10.5 : 2, ref[2];
            for (int q = 0; q < 2; q++) {
                double h = (q == 0 ? 2e-4 : 1e-3) * range;
                double vp[4] = {0.05, 4, x[0], x[1]}, vm[4] = {0.05, 4, x[0], x[1]};
                double lo = i == 0 ? 19.5 : 0.5;
                if (x[i] - h < lo) { /* forward at the bound */
                    double v1[4] = {0.05, 4, x[0], x[1]}, v2[4] = {0.05, 4, x[0], x[1]};
                    v1[2 + i] += h;
                    v2[2 + i] += 2 * h;
                    ref[q] = (-3 * speed_of(4, keys, vm) + 4 * speed_of(4, keys, v1) - speed_of(4, keys, v2)) / (2 * h);
                } else {
                    vp[2 + i] += h;
                    vm[2 + i] -= h;
                    ref[q] = (speed_of(4, keys, vp) - speed_of(4, keys, vm)) / (2 * h);
                }
            }
            print_message("slope %g, rps %g: d speed / d %s = %.8g (reference %.8g, %.8g)\n", x[0], x[1],
                          keys[2 + i], g[i], ref[0], ref[1]);
            /* the reference agrees with itself (the point is not on a kink) */
            assert_true(fabs(ref[0] - ref[1]) <= 2e-3 * fabs(ref[0]) + 1e-6);
            assert_true(fabs(g[i] - ref[0]) <= 2e-3 * fabs(ref[0]) + 1e-6);
        }
        /* the Jacobian row of the torque margin against the evaluator */
        sw_opt_record rec;
        assert_int_equal(sw_problem_evaluate(&rec, &s, x), SW_OK);
        assert_int_equal(rec.status, SW_EVAL_OK);
        int tm = m - 1; /* implicit constraints: helix, bend, wave bound, torque margin */
        double h = 1e-3 * 2;
        double tq[2];
        for (int q = 0; q < 2; q++) {
            sw_design d = s.base;
            sw_design_set(&d, "anchor.slope_deg", x[0]);
            sw_design_set(&d, "motor.speed_rps", x[1] + (q ? -h : h));
            sw_terrain t;
            sw_terrain_default(&t);
            sw_steady_result sr;
            assert_int_equal(sw_steady_solve(&sr, &d, &t, NULL), SW_OK);
            tq[q] = sr.torque_margin;
        }
        if (x[1] - h >= 0.5) {
            double ref = (tq[0] - tq[1]) / (2 * h);
            print_message("  d torque_margin / d rps = %.8g (reference %.8g)\n", jac[tm * 2 + 1], ref);
            assert_true(fabs(jac[tm * 2 + 1] - ref) <= 2e-3 * fabs(ref) + 1e-9);
        }
    }
}

/* ---- the evaluator is smooth: no steps over small ranges -------------------- */

/* Largest |f(x_{i+1}) - f(x_i)| over n steps; fails on a local step. */
static double max_step(const char *key, double a, double b, double slope, double rps, int n)
{
    double *f = malloc((size_t)(n + 1) * sizeof *f);
    assert_non_null(f);
    for (int i = 0; i <= n; i++) {
        const char *k[] = {"anchor.slope_deg", "motor.speed_rps", key};
        double v[] = {slope, rps, a + (b - a) * i / n};
        f[i] = speed_of(3, k, v);
        assert_false(isnan(f[i]));
    }
    double m = 0;
    for (int i = 0; i < n; i++) m = fmax(m, fabs(f[i + 1] - f[i]));
    /* a step shows as one difference far from its neighbours' mean */
    for (int i = 1; i + 1 < n; i++) {
        double d = f[i + 1] - f[i], nb = 0.5 * ((f[i] - f[i - 1]) + (f[i + 2] - f[i + 1]));
        assert_true(fabs(d - nb) <= 0.3 * m);
    }
    free(f);
    return m;
}

static void test_smooth_evaluator(void **state)
{
    (void)state;
    struct {
        const char *key;
        double a, b, slope, rps;
    } c[] = {{"motor.speed_rps", 1.2, 1.4, 20, 1.1},
             {"anchor.slope_deg", 21, 23, 20, 1.1},
             {"rod.helix_angle_deg", 62, 66, 22.5, 1.1},
             {"rod.length_mm", 340, 360, 22.5, 1.5}};
    for (size_t k = 0; k < sizeof c / sizeof c[0]; k++) {
        double m1 = max_step(c[k].key, c[k].a, c[k].b, c[k].slope, c[k].rps, 100);
        double m2 = max_step(c[k].key, c[k].a, c[k].b, c[k].slope, c[k].rps, 200);
        print_message("%s over [%g, %g]: largest change per sample %.3g (100 samples), %.3g (200)\n", c[k].key,
                      c[k].a, c[k].b, m1, m2);
        /* continuous: halving the sample spacing halves the largest change */
        assert_true(m2 <= 0.6 * m1);
    }
}

/* ---- failing evaluations are recorded and the run finishes ------------------- */

static void test_failures_recorded(void **state)
{
    (void)state;
    /* above about 14 kg the sand cannot carry the robot: no steady state */
    static const char *const algs[] = {"auto", "nlopt:LN_COBYLA", "nlopt:GN_ISRES"};
    for (size_t k = 0; k < sizeof algs / sizeof algs[0]; k++) {
        sw_problem s;
        sw_problem_init(&s);
        assert_int_equal(sw_design_set(&s.base, "anchor.slope_deg", 22.5), SW_OK);
        assert_int_equal(sw_problem_add_range(&s, "mass_g", 100, 30000), SW_OK);
        assert_int_equal(sw_problem_add_range(&s, "motor.speed_rps", 0.5, 2), SW_OK);
        s.vars[0].start = 13000; /* near the edge: a step goes over it */
        s.max_evaluations = 300;
        snprintf(s.algorithm, sizeof s.algorithm, "%s", algs[k]);
        sw_opt_result *r = NULL;
        assert_int_equal(sw_optimize(&r, &s, NULL, NULL), SW_OK);
        long first = -1, nfail = 0;
        for (size_t i = 0; i < r->n_history; i++)
            if (r->history[i].status == SW_EVAL_NO_STEADY) {
                if (first < 0) first = (long)i;
                nfail++;
                assert_non_null(strstr(r->history[i].message, "no steady state on glass-beads-1mm: "));
                assert_true(isnan(r->history[i].objective));
                assert_true(r->history[i].x[0] > 2000);
            }
        print_message("%-16s %ld of %ld evaluations failed (first at %ld); best %.4f mm/s at %.0f g (%s)\n", algs[k],
                      nfail, r->evaluations, first, r->best.objective, r->best.x[0], r->stop_reason);
        assert_true(nfail > 0);
        assert_true(first > 0 && first < (long)r->n_history - 1); /* mid-run, and the run went on */
        assert_int_equal(r->failed, nfail);
        assert_true(r->feasible);
        assert_true(r->best.x[0] < 2000);
        sw_opt_result_free(r);
    }
    /* Ipopt on a rod geometry whose optimum is on the helix-fit boundary:
     * stencil points beyond it are rejected designs (recorded; the
     * derivative falls back to the one-sided difference) and Ipopt goes on;
     * its start point is itself rejected (helix 60 deg with one coil) and is
     * replaced by the best of a small Latin hypercube */
    sw_problem s;
    sw_problem_init(&s);
    assert_int_equal(sw_design_set(&s.base, "anchor.slope_deg", 22.5), SW_OK);
    assert_int_equal(sw_design_set(&s.base, "rod.coils", 1), SW_OK);
    assert_int_equal(sw_problem_add_range(&s, "rod.helix_angle_deg", 55, 85), SW_OK);
    assert_int_equal(sw_problem_add_range(&s, "rod.length_mm", 250, 500), SW_OK);
    assert_int_equal(sw_problem_add_constraint(&s, "axial_length_mm", -INFINITY, 450), SW_OK);
    /* the parts' margins would bind before the helix fit (the web's slot
     * needs 1.6 mm of it): bounded by the study itself, far below, the
     * implicit buildability_margin >= 0 is off and the helix fit binds */
    assert_int_equal(sw_problem_add_constraint(&s, "buildability_margin", -1000, INFINITY), SW_OK);
    snprintf(s.algorithm, sizeof s.algorithm, "ipopt");
    sw_opt_result *r = NULL;
    assert_int_equal(sw_optimize(&r, &s, NULL, NULL), SW_OK);
    long late = 0, ninv = 0;
    for (size_t i = 0; i < r->n_history; i++)
        if (r->history[i].status == SW_EVAL_INVALID) {
            ninv++;
            assert_non_null(strstr(r->history[i].message, "the helix does not fit the shells"));
            if (r->history[i].stage == SW_STAGE_LOCAL || r->history[i].stage == SW_STAGE_GRADIENT) late++;
        }
    print_message("ipopt            %ld of %ld evaluations rejected (%ld by Ipopt itself); best %.4f mm/s (%s)\n", ninv,
                  r->evaluations, late, r->best.objective, r->stop_reason);
    assert_int_equal(r->history[0].status, SW_EVAL_INVALID);
    assert_true(late > 0);
    assert_true(r->feasible);
    assert_non_null(strstr(r->stop_reason, "Solve_Succeeded"));
    sw_opt_result_free(r);
}

/* ---- the same seed gives the same result -------------------------------------- */

static void run_hist(const char *alg, unsigned long seed, int threads, sw_opt_result **out)
{
    sw_problem s;
    sw_problem_init(&s);
    assert_int_equal(sw_design_set(&s.base, "anchor.slope_deg", 22.5), SW_OK);
    assert_int_equal(sw_problem_add_range(&s, "rod.helix_angle_deg", 45, 85), SW_OK);
    double coils[] = {1, 2};
    assert_int_equal(sw_problem_add_set(&s, "rod.coils", 2, coils), SW_OK);
    assert_int_equal(sw_problem_add_range(&s, "motor.speed_rps", 0.5, 2.5), SW_OK);
    s.max_evaluations = 150;
    s.seed = seed;
    s.threads = threads;
    snprintf(s.algorithm, sizeof s.algorithm, "%s", alg);
    assert_int_equal(sw_optimize(out, &s, NULL, NULL), SW_OK);
}

static int same_history(const sw_opt_result *a, const sw_opt_result *b)
{
    if (a->n_history != b->n_history) return 0;
    for (size_t i = 0; i < a->n_history; i++) {
        const sw_opt_record *x = &a->history[i], *y = &b->history[i];
        if (memcmp(x->x, y->x, sizeof x->x) || x->status != y->status || x->stage != y->stage ||
            !(x->objective == y->objective || (isnan(x->objective) && isnan(y->objective))))
            return 0;
    }
    return 1;
}

static void test_same_seed(void **state)
{
    (void)state;
    static const char *const algs[] = {"auto", "nlopt:GN_ISRES", "nlopt:GN_CRS2_LM"};
    for (size_t k = 0; k < sizeof algs / sizeof algs[0]; k++) {
        sw_opt_result *a, *b, *c, *d;
        run_hist(algs[k], 7, 2, &a);
        run_hist(algs[k], 7, 2, &b);
        run_hist(algs[k], 7, 1, &c);
        run_hist(algs[k], 8, 2, &d);
        assert_true(same_history(a, b));
        assert_true(same_history(a, c)); /* and whatever the number of threads */
        assert_true(a->best.objective == b->best.objective);
        assert_false(same_history(a, d)); /* another seed: other samples */
        sw_opt_result_free(a);
        sw_opt_result_free(b);
        sw_opt_result_free(c);
        sw_opt_result_free(d);
    }
}

/* ---- stuck: flat objective, and the guidance out of it -------------------------- */

static void test_stuck_guidance(void **state)
{
    (void)state;
    for (int guide = 0; guide <= 1; guide++) {
        sw_problem s;
        sw_problem_init(&s);
        assert_int_equal(sw_problem_add_range(&s, "anchor.slope_deg", 0, 30), SW_OK);
        s.vars[0].start = 1; /* stuck there, and at the first step (6 deg: a fifth of the range) */
        s.stuck_guidance = guide;
        snprintf(s.algorithm, sizeof s.algorithm, "nlopt:LN_COBYLA");
        sw_opt_result *r = NULL;
        assert_int_equal(sw_optimize(&r, &s, NULL, NULL), SW_OK);
        assert_int_equal(r->history[0].status, SW_EVAL_STUCK);
        assert_true(r->history[0].objective == 0); /* a legitimate value, not a failure */
        print_message("stuck guidance %s: best %.4f mm/s at %.4g deg after %ld evaluations\n", guide ? "on" : "off",
                      r->best.objective, r->best.x[0], r->evaluations);
        if (guide) assert_true(r->best.objective > 10);
        else assert_true(r->best.objective == 0); /* flat: a local method does not move */
        sw_opt_result_free(r);
    }
}

/* ---- study files with errors: file:line:col ----------------------------------- */

static void expect_error(const char *text, int status, const char *where, const char *what)
{
    sw_problem s;
    int st = sw_problem_load_string(&s, text, strlen(text), "s.yaml", src_dir());
    const char *m = sw_errmsg();
    if (st != status || !strstr(m, where) || !strstr(m, what))
        print_error("status %d (want %d), message: %s\n(want '%s' and '%s')\n", st, status, m, where, what);
    assert_int_equal(st, status);
    assert_non_null(strstr(m, where));
    assert_non_null(strstr(m, what));
}

static void test_study_errors(void **state)
{
    (void)state;
    const char *ok = "objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\n";
    sw_problem s;
    assert_int_equal(sw_problem_load_string(&s, ok, strlen(ok), "s.yaml", NULL), SW_OK);
    assert_string_equal(s.name, "s");
    expect_error("objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\nalgoritm: auto\n",
                 SW_ERR_PARSE, "s.yaml:4:1:", "did you mean 'algorithm'");
    expect_error("objective: maximize speed\nvariables:\n  rod.lenght_mm: {min: 300, max: 400}\n", SW_ERR_PARSE,
                 "s.yaml:3:3:", "did you mean 'rod.length_mm'");
    expect_error("objective: maximize speed\nvariables:\n  anchor.slope_deg: {min: 0, max: 95}\n", SW_ERR_RANGE,
                 "s.yaml:3:35:", "out of range");
    expect_error("objective: minimize torqe_Nm\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\n", SW_ERR_INVALID,
                 "s.yaml:1:12:", "did you mean 'torque_Nm'");
    expect_error("objective: maximize speed_mm_s@sand-of-mars\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\n",
                 SW_ERR_INVALID, "s.yaml:1:12:", "not one of the study's terrains");
    expect_error("objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\n"
                 "algorithm: nlopt:LN_COBYLAA\n", SW_ERR_INVALID, "s.yaml:4:12:", "did you mean 'nlopt:LN_COBYLA'");
    expect_error("objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\n"
                 "constraints:\n  amplitude: {max: 10}\n", SW_ERR_PARSE, "s.yaml:5:3:", "did you mean 'amplitude_mm'");
    expect_error("objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: three}\n", SW_ERR_PARSE,
                 "s.yaml:3:36:", "expected a number");
    expect_error("objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\ndesign: nope.yaml\n",
                 SW_ERR_IO, "s.yaml:4:9:", "cannot open");
    expect_error("objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3\n", SW_ERR_PARSE,
                 "s.yaml:", ":");
    expect_error("variables:\n  motor.speed_rps: {min: 0.5, max: 3}\n", SW_ERR_PARSE, "s.yaml:1:1:", "no objective");
    expect_error("objective: maximize speed\nvariables:\n  rod.coils: [1, 2, 2]\n", SW_ERR_PARSE, "s.yaml:3:21:",
                 "given twice");
    expect_error("objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\n"
                 "terrains: [glass-beads-1mm, sand-of-mars]\n", SW_ERR_INVALID, "s.yaml:4:29:", "neither a preset");
    expect_error("objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\n"
                 "stop: {max_evaluations: 0}\n", SW_ERR_RANGE, "s.yaml:4:25:", "out of range");
    /* a study naming files relative to itself */
    char path[512];
    snprintf(path, sizeof path, "%s/designs/study-robust.yaml", src_dir());
    assert_int_equal(sw_problem_load(&s, path), SW_OK);
    assert_int_equal(s.n_terrains, 3);
    assert_int_equal(s.objective.n_terms, 1);
    assert_int_equal(s.objective.maximize, 1);
    assert_int_equal(s.objective.terms[0].over, SW_OVER_WORST);
    assert_string_equal(s.objective.terms[0].quantity, "speed_mm_s");
    assert_string_equal(sw_objective_str(&s.objective), "maximize worst_case_speed"); /* the first studies' text */
    snprintf(path, sizeof path, "%s/designs/study-geometry.yaml", src_dir());
    assert_int_equal(sw_problem_load(&s, path), SW_OK);
    assert_int_equal(s.vars[1].discrete, 1);
    assert_int_equal(s.vars[1].n_values, 3);
}

/* ---- Ipopt prints nothing -------------------------------------------------------- */

static void test_ipopt_silent(void **state)
{
    (void)state;
    make_tmp();
    char out[400];
    snprintf(out, sizeof out, "%s/ipopt-output.txt", tmpdir);
    /* an ipopt.opt in the working folder must not be read either */
    char cwd[1024], opt[600];
    assert_non_null(getcwd(cwd, sizeof cwd));
    assert_int_equal(chdir(tmpdir), 0);
    snprintf(opt, sizeof opt, "%s/ipopt.opt", tmpdir);
    FILE *f = fopen(opt, "w");
    assert_non_null(f);
    fputs("print_level 5\n", f);
    fclose(f);
    fflush(stdout);
    fflush(stderr);
    int fd = open(out, O_WRONLY | O_CREAT | O_TRUNC, 0644);
    assert_true(fd >= 0);
    int so = dup(1), se = dup(2);
    dup2(fd, 1);
    dup2(fd, 2);
    sw_problem s;
    study_rps20(&s, "ipopt");
    sw_opt_result *r = NULL;
    int st = sw_optimize(&r, &s, NULL, NULL);
    fflush(stdout);
    fflush(stderr);
    dup2(so, 1);
    dup2(se, 2);
    close(so);
    close(se);
    close(fd);
    assert_int_equal(chdir(cwd), 0);
    remove(opt);
    assert_int_equal(st, SW_OK);
    assert_true(r->feasible);
    struct stat sb;
    assert_int_equal(stat(out, &sb), 0);
    assert_int_equal(sb.st_size, 0);
    sw_opt_result_free(r);
}

/* ---- progress callback, stop by the caller --------------------------------------- */

static int stop_after(const sw_opt_progress *p, void *payload)
{
    long *n = payload;
    (*n)++;
    return p->evaluations >= 10;
}

static void test_progress_stop(void **state)
{
    (void)state;
    sw_problem s;
    study_rps20(&s, "auto");
    long calls = 0;
    sw_opt_result *r = NULL;
    assert_int_equal(sw_optimize(&r, &s, stop_after, &calls), SW_OK);
    assert_true(calls >= 10);
    assert_true(r->evaluations >= 10 && r->evaluations < 40);
    assert_non_null(strstr(r->stop_reason, "stopped by the caller"));
    sw_opt_result_free(r);
}

/* max_time_s ends the run cleanly (the stop reason says so) */
static void test_max_time(void **state)
{
    (void)state;
    sw_problem s;
    study_rps20(&s, "nlopt:GN_ISRES");
    s.max_evaluations = 100000000L;
    s.max_time = 0.3;
    sw_opt_result *r = NULL;
    assert_int_equal(sw_optimize(&r, &s, NULL, NULL), SW_OK);
    print_message("max_time_s 0.3: %ld evaluations in %.3f s (%s)\n", r->evaluations, r->wall_time, r->stop_reason);
    assert_true(r->wall_time < 2.0);
    assert_true(r->evaluations > 10);
    assert_true(r->feasible);
    assert_non_null(strstr(r->stop_reason, "MAXTIME_REACHED") ? r->stop_reason : strstr(r->stop_reason, "max_time_s"));
    sw_opt_result_free(r);
}

static int cleanup(void **state)
{
    (void)state;
    if (tmpdir[0]) {
        char cmd[400];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
        if (system(cmd) != 0) return -1;
    }
    return 0;
}

/* Where a best value sits in its range: on a bound within 1e-6 of the
 * range, else interior; discrete variables by their smallest and largest
 * value, in any order. */
static void test_at_bound(void **state)
{
    (void)state;
    sw_opt_variable v;
    memset(&v, 0, sizeof v);
    v.lower = 0.5;
    v.upper = 3.0;
    assert_int_equal(sw_opt_variable_at_bound(&v, 3.0), 1);
    assert_int_equal(sw_opt_variable_at_bound(&v, 3.0 - 2e-6), 1);   /* within 1e-6 of 2.5 */
    assert_int_equal(sw_opt_variable_at_bound(&v, 3.0 - 3e-6), 0);
    assert_int_equal(sw_opt_variable_at_bound(&v, 0.5), -1);
    assert_int_equal(sw_opt_variable_at_bound(&v, 1.7), 0);
    assert_string_equal(sw_opt_bound_str(1), "upper");
    assert_string_equal(sw_opt_bound_str(-1), "lower");
    assert_string_equal(sw_opt_bound_str(0), "interior");
    v.discrete = 1;
    v.n_values = 3;
    v.values[0] = 15;
    v.values[1] = 0;
    v.values[2] = 30;
    assert_int_equal(sw_opt_variable_at_bound(&v, 0), -1);
    assert_int_equal(sw_opt_variable_at_bound(&v, 30), 1);
    assert_int_equal(sw_opt_variable_at_bound(&v, 15), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_known_optimum),
        cmocka_unit_test(test_best_design_reevaluates),
        cmocka_unit_test(test_constraints_hold),
        cmocka_unit_test(test_geometry_discrete),
        cmocka_unit_test(test_pure_enumeration),
        cmocka_unit_test(test_gradient_check),
        cmocka_unit_test(test_smooth_evaluator),
        cmocka_unit_test(test_failures_recorded),
        cmocka_unit_test(test_same_seed),
        cmocka_unit_test(test_stuck_guidance),
        cmocka_unit_test(test_study_errors),
        cmocka_unit_test(test_ipopt_silent),
        cmocka_unit_test(test_progress_stop),
        cmocka_unit_test(test_max_time),
        cmocka_unit_test(test_at_bound),
    };
    return cmocka_run_group_tests(tests, NULL, cleanup);
}
