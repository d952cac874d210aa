/* sidewind validate (SPEC §8): the curves are the steady solver's own
 * numbers, and each reported verdict is exactly what the §8 rule gives on
 * the reported curves (recomputed here, written out independently of
 * src/model/validate.c).  Only finding 1 (stuck at 0 deg) is asserted to hold:
 * the others are what the model says, not what we wish it said. */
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

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#define DEG (M_PI / 180.0)

/* The same deterministic solve of the same problem gives the same bits;
 * 1e-12 relative (1e-15 m/s absolute for speeds of 0) only allows for a
 * compiler reordering a sum.  Any larger difference means validate solved
 * a different point. */
static void assert_same(double a, double b)
{
    if (isnan(a) || isnan(b)) {
        assert_true(isnan(a) && isnan(b));
        return;
    }
    assert_true(fabs(a - b) <= 1e-12 * fmax(fabs(a), fabs(b)) + 1e-15);
}

/* ---- the rules of SPEC §8, on the reported curves ------------------------ */

/* speed in m/s with a stuck point as 0; NaN: no steady state */
static double v_of(const sw_validate_point *p)
{
    if (p->status == SW_ERR_NO_STEADY) return NAN;
    return p->r.stuck ? 0.0 : p->r.speed;
}

static const sw_validate_point *at_slope(const sw_validate_curves *c, double deg)
{
    int i = (int)lround(deg / 2.5);
    assert_true(fabs(c->slope[i].slope - deg * DEG) < 1e-12);
    return &c->slope[i];
}

static const sw_validate_point *at_rps(const sw_validate_curves *c, double rps)
{
    int i = (int)lround(rps / 0.5) - 1;
    assert_true(fabs(c->motor[i].motor_rps - rps) < 1e-12);
    return &c->motor[i];
}

/* 1: at 0 deg the robot does not move (stuck, a genuine steady state) */
static int rule1(const sw_validate_curves *c)
{
    const sw_validate_point *p = at_slope(c, 0);
    return p->status == SW_OK && p->r.stuck;
}

/* 2: moving at 7.5, 15, 22.5, 30 deg, and v(15) > v(7.5) */
static int rule2(const sw_validate_curves *c)
{
    const double s[4] = {7.5, 15, 22.5, 30};
    for (int k = 0; k < 4; k++) {
        const sw_validate_point *p = at_slope(c, s[k]);
        if (p->status != SW_OK || p->r.stuck) return 0;
    }
    return v_of(at_slope(c, 15)) > v_of(at_slope(c, 7.5));
}

/* 3: the maximum over 0..30 deg lies in [15, 20] deg and v(30) <= 0.95 max;
 * every point must have a steady state, and something must move */
static int rule3(const sw_validate_curves *c)
{
    double best = 0, best_deg = -1;
    for (int i = 0; i <= 12; i++) {
        double deg = 2.5 * i, v = v_of(at_slope(c, deg));
        if (isnan(v)) return 0;
        if (v > best) best = v, best_deg = deg;
    }
    if (best_deg < 0) return 0; /* stuck everywhere */
    return best_deg >= 15 && best_deg <= 20 && v_of(at_slope(c, 30)) <= 0.95 * best;
}

/* 4: at 15 deg v(2)/v(0.5) >= 2 and v(3)/v(2) <= 1.15 (multiplied out:
 * v(0.5) = 0 < v(2) is an infinite rise, v(2) = 0 fails) */
static int rule4(const sw_validate_curves *c)
{
    double a = v_of(at_rps(c, 0.5)), b = v_of(at_rps(c, 2)), e = v_of(at_rps(c, 3));
    if (isnan(a) || isnan(b) || isnan(e)) return 0;
    return b > 0 && b >= 2 * a && e <= 1.15 * b;
}

/* the bound: no checked point is faster than its bound (check_curves
 * checks the bound itself against L w cos(theta) cos(alpha)/(2 pi n)) */
static int rule_bound(const sw_validate_curves *c)
{
    int checked = 0;
    for (int i = 0; i < 19; i++) {
        const sw_validate_point *p = i < 13 ? &c->slope[i] : &c->motor[i - 13];
        if (p->status) continue;
        checked++;
        if (v_of(p) > p->r.wave_bound * (1 + 1e-9)) return 0;
    }
    return checked > 0;
}

static int rule(int id, const sw_validate_curves *c)
{
    switch (id) {
    case 1: return rule1(c);
    case 2: return rule2(c);
    case 3: return rule3(c);
    case 4: return rule4(c);
    default: return rule_bound(c);
    }
}

/* The curves are direct solves: every point against sw_steady_solve. */
static void check_curves(const sw_validate_curves *c, const sw_design *d, const sw_terrain *t)
{
    for (int i = 0; i < 19; i++) {
        const sw_validate_point *p = i < 13 ? &c->slope[i] : &c->motor[i - 13];
        double slope = i < 13 ? 2.5 * i * DEG : 15 * DEG, rps = i < 13 ? 1.5 : 0.5 * (i - 12);
        assert_true(fabs(p->slope - slope) < 1e-12);
        assert_true(fabs(p->motor_rps - rps) < 1e-12);
        sw_design dp = *d;
        dp.slope = slope;
        dp.motor_rps = rps;
        sw_steady_result r;
        int st = sw_steady_solve(&r, &dp, t, &c->model);
        assert_int_equal(st, p->status);
        assert_int_equal(r.stuck, p->r.stuck);
        assert_int_equal(r.converged, p->r.converged);
        assert_int_equal(r.exceeds_wave_bound, p->r.exceeds_wave_bound);
        assert_same(r.speed, p->r.speed);
        assert_same(r.stick_margin, p->r.stick_margin);
        if (p->r.stuck) assert_true(p->r.speed == 0);
        double bound = d->rod_length * 2 * M_PI * rps * cos(slope) * cos(d->helix_angle) / (2 * M_PI * d->coils);
        assert_true(fabs(p->r.wave_bound - bound) <= 1e-12 * bound);
    }
}

/* validate on (d, t): curves at both resolutions are direct solves, the
 * verdicts are the rules' on them, a verdict holds only at both. */
static void check_validate(const sw_design *d, const sw_terrain *t, sw_validate_result *res)
{
    sw_validate_options o = SW_VALIDATE_OPTIONS_INIT;
    assert_int_equal(sw_validate(res, d, t, &o), SW_OK);
    assert_true(res->resolution_checked);
    assert_int_equal(res->base.model.n_phi, o.model.n_phi);
    assert_int_equal(res->base.model.n_psi, o.model.n_psi);
    assert_int_equal(res->fine.model.n_phi, 2 * o.model.n_phi);
    assert_int_equal(res->fine.model.n_psi, 2 * o.model.n_psi);
    check_curves(&res->base, d, t);
    check_curves(&res->fine, d, t);
    int changed = 0;
    for (int id = 0; id <= 4; id++) {
        const sw_validate_finding *f = id ? &res->findings[id - 1] : &res->wave_bound;
        assert_int_equal(f->id, id);
        assert_non_null(f->paper);
        assert_non_null(f->rule);
        assert_true(f->numbers[0] != '\0');
        int b = rule(id, &res->base), fi = rule(id, &res->fine);
        assert_int_equal(f->holds_base, b);
        assert_int_equal(f->holds_fine, fi);
        assert_int_equal(f->holds, b && fi);
        changed += b != fi;
    }
    assert_int_equal(res->verdicts_changed, changed);
}

static void test_paper_robot(void **state)
{
    (void)state;
    sw_design d;
    sw_terrain t;
    sw_design_default(&d);
    sw_terrain_default(&t);
    sw_validate_result *res = malloc(sizeof *res);
    assert_non_null(res);
    check_validate(&d, &t, res);
    /* SPEC §8 finding 1 holds in the model: the lateral forces are
     * symmetric at 0 deg and the feet stop the axial creep (SPEC §4) */
    assert_true(res->findings[0].holds);
    assert_true(res->base.slope[0].r.stuck && res->fine.slope[0].r.stuck);
    /* the speed at the paper's operating point appears in finding 2's text */
    char v15[64];
    snprintf(v15, sizeof v15, "v(15) = %.4g mm/s", res->base.slope[6].r.speed * 1e3);
    if (!res->base.slope[6].r.stuck && res->base.slope[6].status == SW_OK)
        assert_non_null(strstr(res->findings[1].numbers, v15));
    free(res);
}

/* Other designs and terrains reach other branches of the rules. */
static void test_variants(void **state)
{
    (void)state;
    sw_validate_result *res = malloc(sizeof *res);
    assert_non_null(res);
    sw_design d;
    sw_terrain t;
    sw_design_default(&d);
    d.foot_below_axis = 0.020;
    sw_terrain_default(&t);
    check_validate(&d, &t, res);
    sw_design_default(&d);
    assert_int_equal(sw_terrain_preset(&t, "poppy-seeds-lp"), SW_OK);
    check_validate(&d, &t, res);
    sw_design_default(&d);
    d.foot_width = 0; /* no feet */
    sw_terrain_default(&t);
    check_validate(&d, &t, res);
    free(res);
}

/* No steady state anywhere (the sand cannot carry 100 kg): every finding
 * fails and says why; the bound has nothing to check; still SW_OK. */
static void test_no_steady_state(void **state)
{
    (void)state;
    sw_validate_result *res = malloc(sizeof *res);
    assert_non_null(res);
    sw_design d;
    sw_terrain t;
    sw_design_default(&d);
    d.mass = 100;
    sw_terrain_default(&t);
    check_validate(&d, &t, res);
    for (int i = 0; i < 4; i++) {
        assert_false(res->findings[i].holds);
        assert_non_null(strstr(res->findings[i].numbers, "no steady state"));
    }
    assert_false(res->wave_bound.holds);
    for (int i = 0; i < 13; i++) {
        assert_int_equal(res->base.slope[i].status, SW_ERR_NO_STEADY);
        assert_true(isnan(res->base.slope[i].r.speed));
    }
    free(res);
}

static void test_without_resolution_check(void **state)
{
    (void)state;
    sw_validate_result *res = malloc(sizeof *res);
    assert_non_null(res);
    sw_design d;
    sw_terrain t;
    sw_design_default(&d);
    sw_terrain_default(&t);
    sw_validate_options o = SW_VALIDATE_OPTIONS_INIT;
    o.resolution_check = 0;
    o.model.n_phi = 48;
    o.model.n_psi = 8;
    o.threads = 1;
    assert_int_equal(sw_validate(res, &d, &t, &o), SW_OK);
    assert_false(res->resolution_checked);
    assert_int_equal(res->verdicts_changed, 0);
    check_curves(&res->base, &d, &t);
    for (int id = 1; id <= 4; id++) {
        const sw_validate_finding *f = &res->findings[id - 1];
        assert_int_equal(f->holds_fine, -1);
        assert_int_equal(f->holds_base, rule(id, &res->base));
        assert_int_equal(f->holds, f->holds_base);
        assert_string_equal(f->numbers_fine, "");
    }
    free(res);
}

typedef struct progress_log {
    int calls, stop_at;
    double last;
    int monotone;
} progress_log;

static int on_progress(double f, const char *what, void *payload)
{
    progress_log *p = payload;
    assert_non_null(what);
    if (f < p->last - 1e-15 || f < 0 || f > 1) p->monotone = 0;
    p->last = f;
    return ++p->calls == p->stop_at;
}

static void test_progress_and_cancel(void **state)
{
    (void)state;
    sw_validate_result *res = malloc(sizeof *res);
    assert_non_null(res);
    sw_design d;
    sw_terrain t;
    sw_design_default(&d);
    sw_terrain_default(&t);
    sw_validate_options o = SW_VALIDATE_OPTIONS_INIT;
    progress_log log = {0, -1, 0, 1};
    o.progress = on_progress;
    o.payload = &log;
    assert_int_equal(sw_validate(res, &d, &t, &o), SW_OK);
    assert_true(log.monotone);
    assert_true(log.calls >= 2);
    assert_true(fabs(log.last - 1.0) < 1e-12);
    progress_log stop = {0, 3, 0, 1};
    o.payload = &stop;
    assert_int_equal(sw_validate(res, &d, &t, &o), SW_ERR_INTERNAL);
    assert_string_equal(sw_errmsg(), "validation cancelled");
    free(res);
}

static void test_bad_arguments(void **state)
{
    (void)state;
    sw_validate_result *res = malloc(sizeof *res);
    assert_non_null(res);
    sw_design d;
    sw_terrain t;
    sw_design_default(&d);
    sw_terrain_default(&t);
    assert_int_equal(sw_validate(NULL, &d, &t, NULL), SW_ERR_INVALID);
    assert_int_equal(sw_validate(res, NULL, &t, NULL), SW_ERR_INVALID);
    sw_validate_options o = SW_VALIDATE_OPTIONS_INIT;
    o.model.n_psi = 1024; /* the largest n_psi: twice it is refused */
    o.model.n_phi = 8;
    int st = sw_validate(res, &d, &t, &o);
    assert_int_equal(st, SW_ERR_RANGE);
    assert_non_null(strstr(sw_errmsg(), "twice"));
    d.shell_diameter = 0.030; /* the helix does not fit */
    assert_int_equal(sw_validate(res, &d, &t, NULL), SW_ERR_RANGE);
    free(res);
}

/* ---- the rules on curves made by hand (sw_validate_judge) ------------------ */

/* A moving point at speed v (mm/s); v = 0: stuck; v < 0: no steady state. */
static void set_point(sw_validate_point *p, double slope_deg, double rps, double v)
{
    memset(p, 0, sizeof *p);
    p->slope = slope_deg * DEG;
    p->motor_rps = rps;
    p->r.wave_bound = 0.1 * rps; /* 100 mm/s per rev/s: far above the speeds below */
    p->r.converged = 1;
    p->r.speed = v * 1e-3;
    p->r.stick_margin = v > 0 ? -0.01 : 0.05;
    if (v == 0) p->r.stuck = 1;
    if (v < 0) {
        p->status = SW_ERR_NO_STEADY;
        p->r.converged = 0;
        p->r.speed = p->r.stick_margin = NAN;
        snprintf(p->r.message, sizeof p->r.message, "made up for the test");
    }
}

/* slope curve v(0), v(2.5), ..., v(30) and motor curve v(0.5) ... v(3) */
static void set_curves(sw_validate_curves *c, const double vs[13], const double vm[6])
{
    for (int i = 0; i < 13; i++) set_point(&c->slope[i], 2.5 * i, 1.5, vs[i]);
    for (int i = 0; i < 6; i++) set_point(&c->motor[i], 15, 0.5 * (i + 1), vm[i]);
}

/* a curve the paper would recognise: peak at 17.5 deg, v(30) = 0.9 max;
 * at 15 deg v(2)/v(0.5) = 4, v(3)/v(2) = 1.1 */
static const double paper_s[13] = {0, 0, 2, 4, 6, 8, 9, 10, 9.8, 9.6, 9.4, 9.2, 9};
static const double paper_m[6] = {2.5, 5, 9, 10, 10.5, 11};

static void judge_case(const double vs[13], const double vm[6], const int want[5])
{
    sw_design d;
    sw_design_default(&d);
    sw_validate_result *res = calloc(1, sizeof *res);
    assert_non_null(res);
    set_curves(&res->base, vs, vm);
    assert_int_equal(sw_validate_judge(res, &d), SW_OK);
    for (int id = 0; id <= 4; id++) {
        const sw_validate_finding *f = id ? &res->findings[id - 1] : &res->wave_bound;
        assert_int_equal(f->holds_base, rule(id, &res->base)); /* the rule here agrees ... */
        if (f->holds_base != want[id]) fail_msg("check %d: %d, want %d (%s)", id, f->holds_base, want[id], f->numbers);
        assert_int_equal(f->holds, want[id]);                      /* ... and both give what §8 says */
        assert_int_equal(f->holds_fine, -1);
    }
    free(res);
}

static void test_rules_by_hand(void **state)
{
    (void)state;
    double vs[13];
    /* the paper's picture: everything holds */
    judge_case(paper_s, paper_m, (int[]){1, 1, 1, 1, 1});
    /* 1: moving at 0 deg; no steady state at 0 deg (also fails 3) */
    memcpy(vs, paper_s, sizeof vs);
    vs[0] = 0.5;
    judge_case(vs, paper_m, (int[]){1, 0, 1, 1, 1});
    vs[0] = -1;
    judge_case(vs, paper_m, (int[]){1, 0, 1, 0, 1});
    /* 2: stuck at 7.5; v(15) = v(7.5) (strictly faster needed); no steady
     * state at 22.5 (3 fails too) */
    memcpy(vs, paper_s, sizeof vs);
    vs[3] = 0;
    judge_case(vs, paper_m, (int[]){1, 1, 0, 1, 1});
    vs[3] = vs[6];
    judge_case(vs, paper_m, (int[]){1, 1, 0, 1, 1});
    memcpy(vs, paper_s, sizeof vs);
    vs[9] = -1;
    judge_case(vs, paper_m, (int[]){1, 1, 0, 0, 1});
    /* 3: peak at 15 and at 20 deg hold (closed interval); at 12.5 and 22.5
     * fail; v(30) = 0.95 max holds, 0.96 fails; rising to 30 fails */
    for (int peak = 5; peak <= 9; peak++) {
        for (int i = 0; i < 13; i++) vs[i] = i == 0 ? 0 : 10 - 0.1 * abs(i - peak);
        vs[12] = 9.0;
        judge_case(vs, paper_m, (int[]){1, 1, vs[6] > vs[3], peak >= 6 && peak <= 8, 1});
    }
    memcpy(vs, paper_s, sizeof vs);
    vs[12] = 9.5;
    judge_case(vs, paper_m, (int[]){1, 1, 1, 1, 1});
    vs[12] = 9.6;
    judge_case(vs, paper_m, (int[]){1, 1, 1, 0, 1});
    for (int i = 1; i < 13; i++) vs[i] = i;
    judge_case(vs, paper_m, (int[]){1, 1, 1, 0, 1});
    /* stuck everywhere: no maximum */
    memset(vs, 0, sizeof vs);
    judge_case(vs, paper_m, (int[]){1, 1, 0, 0, 1});
    /* 4: v(2)/v(0.5) = 2 holds, 1.9 fails; v(3)/v(2) = 1.15 holds, 1.2
     * fails; stuck at 0.5 rev/s is an infinite rise; stuck at 2 fails; no
     * steady state at 3 fails */
    double m[6];
    memcpy(m, paper_m, sizeof m);
    m[0] = 5;
    judge_case(paper_s, m, (int[]){1, 1, 1, 1, 1});
    m[0] = 10 / 1.9;
    judge_case(paper_s, m, (int[]){1, 1, 1, 1, 0});
    memcpy(m, paper_m, sizeof m);
    m[5] = 11.5;
    judge_case(paper_s, m, (int[]){1, 1, 1, 1, 1});
    m[5] = 12;
    judge_case(paper_s, m, (int[]){1, 1, 1, 1, 0});
    memcpy(m, paper_m, sizeof m);
    m[0] = 0;
    judge_case(paper_s, m, (int[]){1, 1, 1, 1, 1});
    m[3] = 0;
    judge_case(paper_s, m, (int[]){1, 1, 1, 1, 0});
    memcpy(m, paper_m, sizeof m);
    m[5] = -1;
    judge_case(paper_s, m, (int[]){1, 1, 1, 1, 0});
}

/* A verdict holds only at both resolutions; the fine numbers are kept
 * where they read differently; the change is counted. */
static void test_resolution_rule(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    sw_validate_result *res = calloc(1, sizeof *res);
    assert_non_null(res);
    double vs[13];
    memcpy(vs, paper_s, sizeof vs);
    set_curves(&res->base, paper_s, paper_m);
    vs[9] = 10.5; /* at twice the resolution the peak moves to 22.5 deg */
    set_curves(&res->fine, vs, paper_m);
    res->resolution_checked = 1;
    res->fine.slope[11].r.wave_bound = 0.009; /* and the bound fails there */
    res->fine.slope[11].r.exceeds_wave_bound = 1;
    assert_int_equal(sw_validate_judge(res, &d), SW_OK);
    const sw_validate_finding *f3 = &res->findings[2];
    assert_int_equal(f3->holds_base, 1);
    assert_int_equal(f3->holds_fine, 0);
    assert_int_equal(f3->holds, 0);
    assert_non_null(strstr(f3->numbers, "at 17.5 deg"));
    assert_non_null(strstr(f3->numbers_fine, "at 22.5 deg"));
    assert_int_equal(res->wave_bound.holds_base, 1);
    assert_int_equal(res->wave_bound.holds, 0);
    for (int id = 1; id <= 4; id++) {
        assert_int_equal(res->findings[id - 1].holds, id != 3);
        assert_int_equal(res->findings[id - 1].holds_fine, id != 3);
    }
    assert_string_equal(res->findings[0].numbers_fine, ""); /* reads the same */
    assert_string_equal(res->findings[3].numbers_fine, "");
    assert_non_null(strstr(res->findings[1].numbers_fine, "v(22.5) = 10.5 mm/s"));
    assert_int_equal(res->verdicts_changed, 2);
    free(res);
}

/* ---- sensitivity ----------------------------------------------------------- */

static void base_only(const sw_design *d, const sw_terrain *t, int holds[4])
{
    sw_validate_result *res = malloc(sizeof *res);
    assert_non_null(res);
    sw_validate_options o = SW_VALIDATE_OPTIONS_INIT;
    o.resolution_check = 0;
    assert_int_equal(sw_validate(res, d, t, &o), SW_OK);
    for (int k = 0; k < 4; k++) holds[k] = rule(k + 1, &res->base);
    free(res);
}

static const sw_validate_sens_row *row_of(const sw_validate_sens_result *s, const char *key, double change)
{
    for (int i = 0; i < s->n_rows; i++)
        if (!strcmp(s->rows[i].parameter, key) && s->rows[i].change == change) return &s->rows[i];
    fail_msg("no sensitivity row %s %+g", key, change);
    return NULL;
}

static void assert_holds(const sw_validate_sens_row *w, const int holds[4])
{
    assert_int_equal(w->status, SW_SENS_OK);
    for (int k = 0; k < 4; k++) assert_int_equal(w->holds[k], holds[k]);
}

static void test_sensitivity(void **state)
{
    (void)state;
    sw_design d;
    sw_terrain t;
    sw_design_default(&d);
    sw_terrain_default(&t);
    sw_validate_sens_result *s = malloc(sizeof *s);
    assert_non_null(s);
    assert_int_equal(sw_validate_sensitivity(s, &d, &t, NULL), SW_OK);
    static const char *const keys[] = {"anchor.foot_width_mm", "anchor.foot_below_axis_mm", "anchor.foot_thickness_mm",
                                       "mass_g", "shell.outer_diameter_mm", "zeta_N_per_cm3", "C", "gamma0_deg",
                                       "lambda", "rho_c_kg_per_m3", "dh_k", "wall_friction_deg",
                                       "friction_angle_deg"};
    assert_int_equal(s->n_rows, 26);
    for (int i = 0; i < 26; i++) {
        assert_string_equal(s->rows[i].parameter, keys[i / 2]);
        assert_true(s->rows[i].change == (i % 2 ? 0.2 : -0.2));
        if (s->rows[i].status != SW_SENS_SKIPPED)
            assert_true(fabs(s->rows[i].varied - s->rows[i].base * (1 + s->rows[i].change)) <=
                        1e-12 * s->rows[i].base);
    }
    int h[4];
    base_only(&d, &t, h);
    for (int k = 0; k < 4; k++) assert_int_equal(s->base_holds[k], h[k]);
    /* rows against variants built here */
    sw_design dv = d;
    dv.mass = d.mass * 1.2;
    base_only(&dv, &t, h);
    assert_holds(row_of(s, "mass_g", 0.2), h);
    assert_true(fabs(row_of(s, "mass_g", 0.2)->varied - 294) < 1e-9);
    dv = d;
    dv.foot_below_axis = d.foot_below_axis * 0.8;
    base_only(&dv, &t, h);
    assert_holds(row_of(s, "anchor.foot_below_axis_mm", -0.2), h);
    sw_terrain tv = t;
    sw_terrain_set_zeta(&tv, t.zeta * 0.8);
    base_only(&d, &tv, h);
    assert_holds(row_of(s, "zeta_N_per_cm3", -0.2), h);
    tv = t;
    tv.friction_angle = t.friction_angle * 1.2;
    base_only(&d, &tv, h);
    assert_holds(row_of(s, "friction_angle_deg", 0.2), h);
    /* D 32 mm: the 27.9 mm helix and 4 mm rod do not fit inside 27 mm */
    const sw_validate_sens_row *w = row_of(s, "shell.outer_diameter_mm", -0.2);
    assert_int_equal(w->status, SW_SENS_INVALID);
    assert_true(w->message[0] != '\0');
    for (int k = 0; k < 4; k++) assert_int_equal(w->holds[k], -1);

    /* no feet: the foot rows are skipped; own coefficients scale as a set */
    sw_design nf = d;
    nf.foot_width = 0;
    assert_int_equal(sw_terrain_preset(&tv, "poppy-seeds-lp"), SW_OK);
    sw_validate_options o = SW_VALIDATE_OPTIONS_INIT;
    o.model.n_phi = 48;
    o.model.n_psi = 8;
    assert_int_equal(sw_validate_sensitivity(s, &nf, &tv, &o), SW_OK);
    for (int i = 0; i < 6; i++) assert_int_equal(s->rows[i].status, SW_SENS_SKIPPED);
    assert_int_equal(s->model.n_phi, 48);
    w = row_of(s, "coefficients", 0.2);
    assert_true(w->base == 1.0 && fabs(w->varied - 1.2) < 1e-15);
    sw_terrain tc = tv;
    for (int i = 0; i < SW_NCOEF; i++) tc.coef[i] *= 1.2;
    sw_validate_result *res = malloc(sizeof *res);
    assert_non_null(res);
    o.resolution_check = 0;
    assert_int_equal(sw_validate(res, &nf, &tc, &o), SW_OK);
    for (int k = 0; k < 4; k++) h[k] = res->findings[k].holds;
    assert_holds(w, h);
    free(res);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_paper_robot),        cmocka_unit_test(test_variants),
        cmocka_unit_test(test_no_steady_state),    cmocka_unit_test(test_without_resolution_check),
        cmocka_unit_test(test_progress_and_cancel), cmocka_unit_test(test_bad_arguments),
        cmocka_unit_test(test_sensitivity),        cmocka_unit_test(test_rules_by_hand),
        cmocka_unit_test(test_resolution_rule),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
