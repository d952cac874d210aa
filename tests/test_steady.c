/* Steady state (SPEC §4) and the cycle-averaged force of the body tube and
 * feet, against independent values: the rigid-body mesh calculator on a
 * triangulated robot, symmetries, rate independence and SPEC §6. */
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

static sw_design paper(double slope_deg)
{
    sw_design d;
    sw_design_default(&d);
    d.slope = slope_deg * DEG;
    return d;
}

static sw_terrain beads(sw_dh_mode mode, double lambda, double k)
{
    sw_terrain t;
    sw_terrain_default(&t);
    t.dh_mode = mode;
    t.lambda = lambda;
    t.dh_k = k;
    return t;
}

/* ---- the tube and feet as a triangle soup, frozen at t = 0 ------------ */

static void tri(double *o, const double a[3], const double b[3], const double c[3])
{
    memcpy(o, a, 3 * sizeof *o);
    memcpy(o + 3, b, 3 * sizeof *o);
    memcpy(o + 6, c, 3 * sizeof *o);
}

/* Surface point P(s, psi) of SPEC §2 at t = 0. */
static void surface(const sw_design *d, double h, double s, double psi, double P[3])
{
    double sa = sin(d->helix_angle), ca = cos(d->helix_angle), st = sin(d->slope), ct = cos(d->slope);
    double A = d->rod_length * ca / (2 * M_PI * d->coils), k = 2 * M_PI * d->coils / d->rod_length;
    double ph = k * s, sp = sin(ph), cp = cos(ph);
    double p[3] = {s * sa, A * ct * cp, A * st * cp + h};
    double t[3] = {sa, -ca * sp * ct, -ca * sp * st}, g = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    for (int i = 0; i < 3; i++) t[i] /= g;
    double w[3] = {0, -st, ct};
    double u[3] = {w[1] * t[2] - w[2] * t[1], w[2] * t[0] - w[0] * t[2], w[0] * t[1] - w[1] * t[0]};
    double R = 0.5 * d->shell_diameter;
    for (int i = 0; i < 3; i++) P[i] = p[i] + R * (cos(psi) * u[i] + sin(psi) * w[i]);
}

/* A closed box [x0,x1] x [y0,y1] x [z0,z1], outward winding. */
static size_t box(double *o, double x0, double x1, double y0, double y1, double z0, double z1)
{
    double v[8][3];
    for (int i = 0; i < 8; i++) {
        v[i][0] = i & 1 ? x1 : x0;
        v[i][1] = i & 2 ? y1 : y0;
        v[i][2] = i & 4 ? z1 : z0;
    }
    static const int f[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    size_t n = 0;
    for (int i = 0; i < 6; i++) {
        tri(o + 9 * n++, v[f[i][0]], v[f[i][1]], v[f[i][2]]);
        tri(o + 9 * n++, v[f[i][0]], v[f[i][2]], v[f[i][3]]);
    }
    return n;
}

static sw_mesh robot_mesh(const sw_design *d, double h, int ns, int npsi)
{
    sw_mesh m;
    m.n_tri = 2 * (size_t)ns * npsi + 24;
    m.xyz = malloc(9 * m.n_tri * sizeof(double));
    size_t n = 0;
    for (int i = 0; i < ns; i++)
        for (int j = 0; j < npsi; j++) {
            double s0 = d->rod_length * i / ns, s1 = d->rod_length * (i + 1) / ns;
            double a0 = 2 * M_PI * j / npsi, a1 = 2 * M_PI * (j + 1) / npsi;
            double P00[3], P10[3], P01[3], P11[3];
            surface(d, h, s0, a0, P00);
            surface(d, h, s1, a0, P10);
            surface(d, h, s0, a1, P01);
            surface(d, h, s1, a1, P11);
            /* outward: dP/dpsi x dP/ds points along the radial normal
             * (t x (-sin psi u + cos psi w) = -n with u = w x t) */
            tri(m.xyz + 9 * n++, P00, P11, P10);
            tri(m.xyz + 9 * n++, P00, P01, P11);
        }
    double R = 0.5 * d->shell_diameter, W = d->foot_width, T = d->foot_thickness, b = d->foot_below_axis;
    double X = d->rod_length * sin(d->helix_angle);
    if (W > 0) {
        n += box(m.xyz + 9 * n, -0.5 * T, 0.5 * T, -0.5 * W, 0.5 * W, h - b, h + R);
        n += box(m.xyz + 9 * n, X - 0.5 * T, X + 0.5 * T, -0.5 * W, 0.5 * W, h - b, h + R);
    }
    m.n_tri = n;
    return m;
}

/* With the motor nearly still the robot is a rigid body translating at Vb,
 * and (the body holding n whole wavelengths) its instantaneous force equals
 * the cycle average.  The mesh calculator (triangle clipping, an
 * independent algorithm) must agree with the ring quadrature. */
static void check_against_mesh(sw_dh_mode mode, double slope_deg, double vx, double vy, double h, int feet)
{
    sw_design d = paper(slope_deg);
    if (feet == 0) d.foot_width = 0;
    d.motor_rps = 1e-9;
    sw_terrain t = beads(mode, 1.0, 1.0);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw_cycle_force cf;
    assert_int_equal(sw_cycle_force_eval(&cf, &d, &t, &o, vx, vy, h), SW_OK);
    sw_mesh m = robot_mesh(&d, h, 3000, 360);
    sw_rigid_motion mo = {{vx, vy, 0}, {0, 0, 0}, {0, 0, 0}};
    sw_body_force bf;
    assert_int_equal(sw_mesh_force(&bf, &m, &mo, &t, 0.0), SW_OK);
    sw_mesh_free(&m);
    double scale = fabs(bf.force[2]);
    /* mesh: 3000 x 360 facets, chord error ~(pi/360)^2/2 ~ 4e-5; tube:
     * default resolution (convergence study: ~1e-4); 1e-3 of |Fz| covers
     * both with margin, and is far below what a modelling error gives
     * (an inward winding, for one, changed Fz by half) */
    int bad = 0;
    for (int i = 0; i < 3; i++) bad |= fabs(cf.force[i] - bf.force[i]) > 1e-3 * scale;
    if (bad || getenv("SW_VERBOSE"))
        printf("mode %d slope %g: tube (%.6f %.6f %.6f) mesh (%.6f %.6f %.6f) N\n", mode, slope_deg,
               cf.force[0], cf.force[1], cf.force[2], bf.force[0], bf.force[1], bf.force[2]);
    assert_false(bad);
    assert_true(scale > 0.5); /* the comparison is not vacuous */
}

static void test_tube_vs_mesh_off(void **s)
{
    (void)s;
    check_against_mesh(SW_DH_OFF, 15.0, 0.004, 0.010, 0.013, 1);
    check_against_mesh(SW_DH_OFF, 0.0, -0.010, 0.002, 0.010, 1);
    check_against_mesh(SW_DH_OFF, 30.0, 0.001, -0.008, 0.016, 1);
    check_against_mesh(SW_DH_OFF, 15.0, 0.004, 0.010, 0.013, 0);
    check_against_mesh(SW_DH_OFF, 7.5, 0.0, 0.020, 0.0, 0); /* axis at the surface */
}

static void test_tube_vs_mesh_front(void **s)
{
    (void)s;
    check_against_mesh(SW_DH_FRONT, 20.0, 0.05, 0.2, 0.014, 1);
    check_against_mesh(SW_DH_FRONT, 10.0, -0.1, 0.3, 0.012, 0);
}

/* theta = 0: the body is symmetric under y -> -y with phi -> phi + pi, so at
 * vy = 0 the cycle-averaged lateral force vanishes (SPEC §6). */
static void test_symmetry_theta0(void **s)
{
    (void)s;
    sw_design d = paper(0.0);
    sw_terrain t = beads(SW_DH_REAR, 1.0, 1.0);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    double vxs[] = {0.0, 0.003, -0.02};
    for (int i = 0; i < 3; i++) {
        sw_cycle_force f;
        assert_int_equal(sw_cycle_force_eval(&f, &d, &t, &o, vxs[i], 0.0, 0.014), SW_OK);
        assert_true(fabs(f.force[1]) < 1e-9 * f.force[2]);
    }
}

/* SPEC §6: with the default feet the paper's robot is stuck at theta = 0,
 * with a resisting margin of the order of 0.1 m g. */
static void test_stuck_with_feet(void **s)
{
    (void)s;
    sw_design d = paper(0.0);
    sw_terrain t = beads(SW_DH_REAR, 1.0, 1.0);
    sw_steady_result r;
    assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_OK);
    assert_true(r.stuck);
    assert_true(r.converged);
    assert_true(r.speed == 0.0);
    double mg = d.mass * 9.80665;
    printf("theta 0 stick margin %.4f m g\n", r.stick_margin / mg);
    assert_true(r.stick_margin > 0.05 * mg && r.stick_margin < 0.5 * mg);
    assert_true(r.sinkage > 0 && r.sinkage < d.shell_diameter);
}

/* Without feet the body creeps along its axis at theta = 0 and has no
 * lateral speed (SPEC §4, §6). */
static void test_creep_without_feet(void **s)
{
    (void)s;
    sw_design d = paper(0.0);
    d.foot_width = 0;
    sw_terrain t = beads(SW_DH_REAR, 1.0, 1.0);
    sw_steady_result r;
    assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_OK);
    assert_false(r.stuck);
    assert_true(r.converged);
    printf("no feet, theta 0: vx %.4f mm/s vy %.3g mm/s\n", r.vx * 1e3, r.vy * 1e3);
    assert_true(fabs(r.vx) > 1e-3);            /* > 1 mm/s axial creep */
    assert_true(fabs(r.vy) < 1e-6 * fabs(r.vx)); /* no lateral motion */
    assert_false(r.exceeds_wave_bound);
}

/* lambda = 0, k = 0: the model depends on directions only, so the speed is
 * proportional to the motor speed and the sinkage does not change. */
static void test_rate_independence(void **s)
{
    (void)s;
    sw_terrain t = beads(SW_DH_OFF, 0.0, 0.0);
    double rps[] = {0.5, 1.5, 3.0}, per_rev[3], sink[3];
    for (int i = 0; i < 3; i++) {
        sw_design d = paper(25.0);
        d.motor_rps = rps[i];
        sw_steady_result r;
        assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_OK);
        assert_false(r.stuck);
        per_rev[i] = r.speed / rps[i];
        sink[i] = r.sinkage;
    }
    for (int i = 1; i < 3; i++) {
        assert_float_equal(per_rev[i], per_rev[0], 1e-7 * per_rev[0]);
        assert_float_equal(sink[i], sink[0], 1e-9);
    }
}

/* The solved state balances the weight and the result's derived values are
 * consistent; the speed stays below the wave bound (SPEC §1). */
static void test_moving_solution(void **s)
{
    (void)s;
    sw_terrain t = beads(SW_DH_REAR, 1.0, 1.0);
    double slopes[] = {22.5, 30.0};
    for (int i = 0; i < 2; i++) {
        sw_design d = paper(slopes[i]);
        sw_steady_result r;
        assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_OK);
        assert_true(r.converged && !r.stuck);
        double mg = d.mass * 9.80665;
        assert_true(r.residual < 1e-6 * mg);
        sw_cycle_force f;
        assert_int_equal(sw_cycle_force_eval(&f, &d, &t, NULL, r.vx, r.vy, r.ride_height), SW_OK);
        assert_true(fabs(f.force[0]) < 1e-6 * mg && fabs(f.force[1]) < 1e-6 * mg);
        assert_float_equal(f.force[2], mg, 1e-6 * mg);
        assert_float_equal(r.speed, hypot(r.vx, r.vy), 1e-15);
        assert_true(r.speed > 0 && r.speed <= r.wave_bound);
        assert_true(fabs(r.heading / DEG - 90) < 45); /* sidewinding: mostly lateral */
        assert_true(r.power > 0);
        assert_float_equal(r.torque, r.power / (2 * M_PI * d.motor_rps), 1e-15);
        assert_float_equal(r.cost_of_transport, r.power / (mg * r.speed), 1e-12);
        double X = d.rod_length * sin(d.helix_angle);
        assert_float_equal(r.body_lengths_per_cycle, r.speed / d.motor_rps / X, 1e-12);
    }
}

/* The speed is continuous in a design parameter (clipped elements): over a
 * small slope range the second differences are far below the first. */
static void test_smooth_in_slope(void **s)
{
    (void)s;
    sw_terrain t = beads(SW_DH_REAR, 1.0, 1.0);
    enum { N = 21 };
    double v[N];
    for (int i = 0; i < N; i++) {
        sw_design d = paper(25.0 + 0.01 * i);
        sw_steady_result r;
        assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_OK);
        v[i] = r.speed;
    }
    double d1 = fabs(v[N - 1] - v[0]) / (N - 1), d2 = 0;
    for (int i = 1; i < N - 1; i++) {
        double dd = fabs(v[i + 1] - 2 * v[i] + v[i - 1]);
        if (dd > d2) d2 = dd;
    }
    printf("slope 25-25.2 deg: mean step %.3g mm/s, largest 2nd difference %.3g mm/s\n", d1 * 1e3, d2 * 1e3);
    assert_true(d1 > 0);
    assert_true(d2 < 0.1 * d1);
}

/* A body lifted clear of the sand carries nothing; the sand that cannot
 * carry the weight gives SW_ERR_NO_STEADY with a reason. */
static void test_no_support(void **s)
{
    (void)s;
    sw_design d = paper(15.0);
    sw_terrain t = beads(SW_DH_REAR, 1.0, 1.0);
    sw_cycle_force f;
    assert_int_equal(sw_cycle_force_eval(&f, &d, &t, NULL, 0.0, 0.01, 0.2), SW_OK);
    assert_true(f.force[0] == 0 && f.force[1] == 0 && f.force[2] == 0);
    d.mass = 1e4;
    sw_steady_result r;
    assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_ERR_NO_STEADY);
    assert_false(r.converged);
    assert_non_null(strstr(sw_errmsg(), "cannot carry"));
}

/* Resolutions are range-checked; a huge one is refused before allocating. */
static void test_resolution_limits(void **s)
{
    (void)s;
    sw_design d = paper(15.0);
    sw_terrain t = beads(SW_DH_REAR, 1.0, 1.0);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw_cycle_force f;
    o.n_phi = 7;
    assert_int_equal(sw_cycle_force_eval(&f, &d, &t, &o, 0, 0, 0.01), SW_ERR_RANGE);
    o.n_phi = 100000000;
    o.n_psi = 1000;
    assert_int_equal(sw_cycle_force_eval(&f, &d, &t, &o, 0, 0, 0.01), SW_ERR_LIMIT);
    assert_non_null(strstr(sw_errmsg(), "GiB"));
}

/* The speed never exceeds the wave bound (SPEC §1) for the shipped designs
 * over their slope range and motor speeds, in every dh mode. */
static void test_wave_bound_shipped(void **s)
{
    (void)s;
    const char *src = getenv("SW_SOURCE_DIR");
    if (!src) skip();
    const char *files[] = {"designs/huang2023.yaml"};
    for (size_t f = 0; f < sizeof files / sizeof files[0]; f++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/%s", src, files[f]);
        sw_design base;
        assert_int_equal(sw_design_load(&base, path), SW_OK);
        int moving = 0;
        for (int mode = 0; mode < 3; mode++)
            for (double th = 0; th <= 45.0; th += 7.5)
                for (double rps = 0.5; rps <= 3.0; rps += 1.25) {
                    sw_design d = base;
                    d.slope = th * DEG;
                    d.motor_rps = rps;
                    sw_terrain t = beads((sw_dh_mode)mode, 1.0, 1.0);
                    sw_steady_result r;
                    assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_OK);
                    assert_true(r.converged);
                    assert_false(r.exceeds_wave_bound);
                    assert_true(r.speed <= r.wave_bound);
                    moving += !r.stuck;
                }
        assert_true(moving > 20);
    }
}

static int load_case(const char *design, const char *terrain, sw_design *d, sw_terrain *t)
{
    const char *src = getenv("SW_SOURCE_DIR");
    if (!src) return -1;
    char p[4096];
    snprintf(p, sizeof p, "%s/tests/data/steady/%s", src, design);
    assert_int_equal(sw_design_load(d, p), SW_OK);
    snprintf(p, sizeof p, "%s/tests/data/steady/%s", src, terrain);
    assert_int_equal(sw_terrain_load(t, p), SW_OK);
    return 0;
}

/* Rear mode at 3 rev/s: the force depends steeply on the direction of V
 * near V = 0 (the rear side rotates with it).  A Cartesian Newton failed on
 * this design; the polar unknowns converge.  The solution balances. */
static void test_rear_steep_polar(void **s)
{
    (void)s;
    sw_design d;
    sw_terrain t;
    if (load_case("polar.yaml", "polar_terrain.yaml", &d, &t)) skip();
    sw_steady_result r;
    assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_OK);
    assert_true(r.converged && !r.stuck && r.speed > 0);
    assert_true(r.residual < 1e-6 * d.mass * 9.80665);
}

/* A design that can start but has no steady motion: the robot is not
 * stuck (a direction pushes), yet over a dense grid of velocities the
 * horizontal force never vanishes (minimum 0.01 m g, found by brute force
 * when this case was analysed).  The solver must say so, with no made-up
 * numbers. */
static void test_no_steady_motion(void **s)
{
    (void)s;
    sw_design d;
    sw_terrain t;
    if (load_case("stick_slip.yaml", "stick_slip_terrain.yaml", &d, &t)) skip();
    sw_steady_result r;
    assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_ERR_NO_STEADY);
    assert_false(r.converged);
    assert_false(r.stuck);
    assert_true(isnan(r.speed) && isnan(r.ride_height) && isnan(r.power));
    assert_non_null(strstr(r.message, "no steady motion"));
    assert_true(r.wave_bound > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tube_vs_mesh_off),  cmocka_unit_test(test_tube_vs_mesh_front),
        cmocka_unit_test(test_symmetry_theta0),   cmocka_unit_test(test_stuck_with_feet),
        cmocka_unit_test(test_creep_without_feet), cmocka_unit_test(test_rate_independence),
        cmocka_unit_test(test_moving_solution),   cmocka_unit_test(test_smooth_in_slope),
        cmocka_unit_test(test_no_support),        cmocka_unit_test(test_resolution_limits),
        cmocka_unit_test(test_wave_bound_shipped), cmocka_unit_test(test_rear_steep_polar),
        cmocka_unit_test(test_no_steady_motion),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
