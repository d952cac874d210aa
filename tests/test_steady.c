/* Steady state (SPEC §4) and the cycle-averaged force of the body tube and
 * the anchors, against independent values: the rigid-body mesh calculator
 * on a triangulated robot, symmetries, continuity, rate independence and
 * SPEC §6. */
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

/* The tube alone (the anchors are meshed by anchor_mesh). */
static sw_mesh robot_mesh(const sw_design *d, double h, int ns, int npsi)
{
    sw_mesh m;
    m.n_tri = 2 * (size_t)ns * npsi;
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
    m.n_tri = n;
    return m;
}

/* The anchors as the model describes the printed parts (docs/model.md):
 * without feet, a prism over the 48-gon of the printed ring's radius Ra
 * (vertices at 2 pi (j + 1/2) / 48), anchor.length_mm long, ending at the
 * body's ends x = 0 and X, with its face towards the shells open inside the
 * shells' radius R (an annulus); with feet, only the foot plates, as boxes
 * [rear face, + thickness] x [-W/2, W/2] x [h - b, h + R] (valid where the
 * ring is above the sand: the caller's h keeps it there). */
static sw_mesh anchor_mesh(const sw_design *d, double h)
{
    enum { SEG = 48 };
    sw_part_geometry g;
    memset(&g, 0, sizeof g);
    assert_int_equal(sw_parts_geometry(&g, d), SW_OK);
    double Ra = g.anchor_radius_mm * 1e-3, R = 0.5 * d->shell_diameter, La = d->anchor_length;
    double X = d->rod_length * sin(d->helix_angle), W = d->foot_width, T = d->foot_thickness;
    sw_mesh m;
    m.xyz = malloc(9 * (size_t)(2 * 5 * SEG + 24) * sizeof(double));
    size_t n = 0;
    if (W > 0) {
        double b = d->foot_below_axis;
        n += box(m.xyz + 9 * n, -La, -La + T, -0.5 * W, 0.5 * W, h - b, h + R);
        n += box(m.xyz + 9 * n, X + La - T, X + La, -0.5 * W, 0.5 * W, h - b, h + R);
        m.n_tri = n;
        return m;
    }
    for (int tail = 0; tail < 2; tail++) {
        /* sg: outward along x of the rear face */
        double sg = tail ? 1 : -1, xf = tail ? X : 0, xr = xf + sg * La;
        for (int j = 0; j < SEG; j++) {
            double a0 = 2 * M_PI * (j + 0.5) / SEG, a1 = 2 * M_PI * (j + 1.5) / SEG;
            double o0[3] = {0, Ra * cos(a0), h + Ra * sin(a0)}, o1[3] = {0, Ra * cos(a1), h + Ra * sin(a1)};
            double i0[3] = {0, R * cos(a0), h + R * sin(a0)}, i1[3] = {0, R * cos(a1), h + R * sin(a1)};
            double c[3] = {xr, 0, h}, rr0[3], rr1[3], rf0[3], rf1[3], fi0[3], fi1[3];
            memcpy(rr0, o0, sizeof o0);
            memcpy(rr1, o1, sizeof o1);
            memcpy(rf0, o0, sizeof o0);
            memcpy(rf1, o1, sizeof o1);
            memcpy(fi0, i0, sizeof i0);
            memcpy(fi1, i1, sizeof i1);
            rr0[0] = rr1[0] = xr;
            rf0[0] = rf1[0] = fi0[0] = fi1[0] = xf;
            /* side: outward radially */
            if (tail) {
                tri(m.xyz + 9 * n++, rf0, rr1, rr0);
                tri(m.xyz + 9 * n++, rf0, rf1, rr1);
            } else {
                tri(m.xyz + 9 * n++, rr0, rf1, rf0);
                tri(m.xyz + 9 * n++, rr0, rr1, rf1);
            }
            /* rear cap (normal sg x) and front annulus (normal -sg x) */
            if (tail) {
                tri(m.xyz + 9 * n++, c, rr0, rr1);
                tri(m.xyz + 9 * n++, rf0, fi0, fi1);
                tri(m.xyz + 9 * n++, rf0, fi1, rf1);
            } else {
                tri(m.xyz + 9 * n++, c, rr1, rr0);
                tri(m.xyz + 9 * n++, rf0, rf1, fi1);
                tri(m.xyz + 9 * n++, rf0, fi1, fi0);
            }
        }
    }
    m.n_tri = n;
    return m;
}

/* With the motor nearly still the robot is a rigid body translating at Vb,
 * and (the body holding n whole wavelengths) its instantaneous force equals
 * the cycle average.  The mesh calculator (triangle clipping, an
 * independent algorithm) must agree with the ring quadrature for the tube
 * (the paper's formula) and with the anchors' faces (the grazing-face
 * treatment, its --wall-friction option).  feet: 1 keeps the default feet
 * (then h must keep the anchor ring above the sand, see anchor_mesh). */
static void check_against_mesh(sw_dh_mode mode, double slope_deg, double vx, double vy, double h, int feet)
{
    sw_design d = paper(slope_deg);
    if (feet == 0) d.foot_width = 0;
    else d.foot_below_axis = 0.040; /* the foot reaches the sand below the ring */
    d.motor_rps = 1e-9;
    sw_terrain t = beads(mode, 1.0, 1.0);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw_cycle_force cf;
    assert_int_equal(sw_cycle_force_eval(&cf, &d, &t, &o, vx, vy, h), SW_OK);
    sw_mesh m = robot_mesh(&d, h, 3000, 360), ma = anchor_mesh(&d, h);
    sw_rigid_motion mo = {{vx, vy, 0}, {0, 0, 0}, {0, 0, 0}};
    sw_body_force bf, ba;
    sw_mesh_force_options wall = SW_MESH_FORCE_OPTIONS_INIT;
    wall.wall_friction = 1;
    assert_int_equal(sw_mesh_force(&bf, &m, &mo, &t, 0.0), SW_OK);
    assert_int_equal(sw_mesh_force_ex(&ba, &ma, &mo, &t, 0.0, &wall), SW_OK);
    sw_mesh_free(&m);
    sw_mesh_free(&ma);
    /* the anchors' share is not vacuous */
    assert_true(fabs(ba.force[0]) + fabs(ba.force[1]) + fabs(ba.force[2]) > 0.01 * fabs(bf.force[2] + ba.force[2]));
    for (int i = 0; i < 3; i++) bf.force[i] += ba.force[i];
    double scale = sqrt(bf.force[0] * bf.force[0] + bf.force[1] * bf.force[1] + bf.force[2] * bf.force[2]);
    /* mesh: 3000 x 360 facets, chord error ~(pi/360)^2/2 ~ 4e-5; tube:
     * default resolution (convergence study: ~1e-4); 1e-3 of |F| covers
     * both with margin, and is far below what a modelling error gives
     * (an inward winding, for one, changed Fz by half) */
    int bad = 0;
    for (int i = 0; i < 3; i++) bad |= fabs(cf.force[i] - bf.force[i]) > 1e-3 * scale;
    if (bad || getenv("SW_VERBOSE")) {
        sw_model_options bo = o;
        bo.body_only = 1;
        sw_cycle_force cb;
        assert_int_equal(sw_cycle_force_eval(&cb, &d, &t, &bo, vx, vy, h), SW_OK);
        printf("mode %d slope %g: model (%.6f %.6f %.6f) mesh (%.6f %.6f %.6f) N; anchors: model (%.6f %.6f "
               "%.6f) mesh (%.6f %.6f %.6f) N\n",
               mode, slope_deg, cf.force[0], cf.force[1], cf.force[2], bf.force[0], bf.force[1], bf.force[2],
               cf.force[0] - cb.force[0], cf.force[1] - cb.force[1], cf.force[2] - cb.force[2], ba.force[0],
               ba.force[1], ba.force[2]);
    }
    assert_false(bad);
    assert_true(scale > 0.5); /* the comparison is not vacuous */
}

static void test_tube_vs_mesh_off(void **s)
{
    (void)s;
    check_against_mesh(SW_DH_OFF, 15.0, 0.004, 0.010, 0.013, 0);
    check_against_mesh(SW_DH_OFF, 0.0, -0.010, 0.002, 0.010, 0);
    check_against_mesh(SW_DH_OFF, 30.0, 0.001, -0.008, 0.016, 0);
    check_against_mesh(SW_DH_OFF, 7.5, 0.0, 0.020, 0.0, 0); /* axis at the surface */
    check_against_mesh(SW_DH_OFF, 30.0, 0.003, 0.010, 0.026, 1); /* the feet: ring above the sand */
}

static void test_tube_vs_mesh_front(void **s)
{
    (void)s;
    check_against_mesh(SW_DH_FRONT, 20.0, 0.05, 0.2, 0.014, 0);
    check_against_mesh(SW_DH_FRONT, 10.0, -0.1, 0.3, 0.012, 0);
    check_against_mesh(SW_DH_FRONT, 25.0, 0.02, 0.1, 0.027, 1);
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

/* The body alone (no anchors) creeps along its axis at theta = 0 and has
 * no lateral speed (SPEC §4, §6); with the anchors it is stuck (above). */
static void test_body_alone_creeps(void **s)
{
    (void)s;
    sw_design d = paper(0.0);
    d.foot_width = 0;
    sw_terrain t = beads(SW_DH_REAR, 1.0, 1.0);
    sw_steady_result r;
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    o.body_only = 1;
    assert_int_equal(sw_steady_solve(&r, &d, &t, &o), SW_OK);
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
    /* the other way round: a front correction so large (k = 9.46, the MPM's
     * origin fit; dh 39 mm at the wave speed of 2.5 rev/s) that the raised
     * surface lifts the body at every ride height: said so, not "cannot
     * carry" */
    d = paper(15.0);
    d.motor_rps = 2.5;
    t = beads(SW_DH_FRONT, 1.0, 9.46);
    assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_ERR_NO_STEADY);
    assert_non_null(strstr(sw_errmsg(), "lifts the body off"));
    assert_true(isnan(r.speed));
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

/* Two designs of the first round's rear mode, whose verdicts were
 * artefacts of its switch at V_b = 0 (SPEC §3, withdrawn): on one the
 * force depended steeply on the direction of V near rest (only polar
 * unknowns converged), the other had "no steady motion" (the force had no
 * root: stick-slip).  With the rear lowering driven by the body's own
 * speed both are regular steady states: the first stuck with a margin,
 * the second moving, balanced to the solver's tolerance.  (The no-steady-
 * state path itself is tested by test_no_support.) */
static void test_rear_artefacts_gone(void **s)
{
    (void)s;
    sw_design d;
    sw_terrain t;
    if (load_case("polar.yaml", "polar_terrain.yaml", &d, &t)) skip();
    sw_steady_result r;
    double mg = d.mass * 9.80665;
    assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_OK);
    assert_true(r.converged && r.stuck && r.stick_margin > 0.01 * mg);
    if (load_case("stick_slip.yaml", "stick_slip_terrain.yaml", &d, &t)) skip();
    mg = d.mass * 9.80665;
    assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_OK);
    assert_true(r.converged && !r.stuck && r.speed > 0 && r.speed < r.wave_bound);
    assert_true(r.residual < 1e-6 * mg);
    sw_cycle_force f;
    assert_int_equal(sw_cycle_force_eval(&f, &d, &t, NULL, r.vx, r.vy, r.ride_height), SW_OK);
    assert_true(hypot(f.force[0], f.force[1]) < 1e-6 * mg);
}

/* SPEC §3 continuity (issue 12 A), for the default design in each dh
 * mode.  The tube's elements move with the wave even at rest, so its
 * cycle-averaged force at V_b = 0 and at 1e-9 A w u agree to 1e-6 m g for
 * 24 directions u (a term switched on by "any nonzero body velocity" would
 * show as a jump of order dh's share, 0.1 m g before).  The whole robot's
 * force at a vanishing speed eps u turns continuously with u: between u and
 * u rotated by 1e-6 rad it changes by less than 1e-3 m g (the anchors are
 * Coulomb-like in the speed but not in the direction), pure axial and pure
 * lateral included (0, 90, 180, 270 deg are among the 24). */
static void test_continuity_at_rest(void **s)
{
    (void)s;
    sw_dh_mode modes[] = {SW_DH_FRONT, SW_DH_REAR, SW_DH_OFF};
    for (int im = 0; im < 3; im++) {
        sw_design d = paper(15.0);
        sw_terrain t;
        sw_terrain_default(&t);
        t.dh_mode = modes[im];
        sw_derived dv;
        sw_design_derive(&dv, &d);
        double Aw = dv.amplitude * dv.omega, mg = d.mass * 9.80665, h = 0.0155;
        sw_model_options tube = SW_MODEL_OPTIONS_INIT, whole = SW_MODEL_OPTIONS_INIT;
        tube.body_only = 1;
        sw_cycle_force f0;
        assert_int_equal(sw_cycle_force_eval(&f0, &d, &t, &tube, 0.0, 0.0, h), SW_OK);
        assert_true(f0.force[2] > 0.3 * mg); /* the tube carries weight there */
        double worst_tube = 0, worst_dir = 0;
        for (int k = 0; k < 24; k++) {
            double th = 2 * M_PI * k / 24, e = 1e-9 * Aw;
            sw_cycle_force f1, fa, fb;
            assert_int_equal(sw_cycle_force_eval(&f1, &d, &t, &tube, e * cos(th), e * sin(th), h), SW_OK);
            for (int i = 0; i < 3; i++) worst_tube = fmax(worst_tube, fabs(f1.force[i] - f0.force[i]) / mg);
            double ee = 1e-6 * Aw, th2 = th + 1e-6;
            assert_int_equal(sw_cycle_force_eval(&fa, &d, &t, &whole, ee * cos(th), ee * sin(th), h), SW_OK);
            assert_int_equal(sw_cycle_force_eval(&fb, &d, &t, &whole, ee * cos(th2), ee * sin(th2), h), SW_OK);
            for (int i = 0; i < 3; i++) worst_dir = fmax(worst_dir, fabs(fb.force[i] - fa.force[i]) / mg);
        }
        printf("dh %s: tube |F(1e-9 Aw u) - F(0)| <= %.2e m g; robot |F(u') - F(u)| <= %.2e m g\n",
               sw_dh_mode_str(modes[im]), worst_tube, worst_dir);
        assert_true(worst_tube < 1e-6);
        assert_true(worst_dir < 1e-3);
    }
}

/* The anchors' faces: the paper's edgewise shear jumps when a face that
 * slides along itself turns from trailing to leading; the grazing-face
 * rule does not.  One vertical face (normal x) moved along y at angles
 * +-1e-6 rad across its plane: the paper's formula jumps by the full
 * alpha_x(0,0) d A, the grazing kernel changes by O(1e-6) of its force; and
 * its shear is mu_w K0 rho_c g d A (SPEC §3), against the closed form. */
static void test_grazing_face(void **s)
{
    (void)s;
    sw_terrain t;
    sw_terrain_default(&t);
    sw_drfm_params p;
    sw_drfm_params_init(&p, &t);
    double n[3] = {1, 0, 0}, d = 0.01, A = 1e-4, fp[3], fm[3], gp[3], gm[3];
    double vp[3] = {1e-6 * 0.1, 0.1, 0}, vm[3] = {-1e-6 * 0.1, 0.1, 0};
    sw_drfm_element(&p, n, vp, d, A, fp);
    sw_drfm_element(&p, n, vm, d, A, fm);
    sw_drfm_element_grazing(&p, n, vp, d, A, gp);
    sw_drfm_element_grazing(&p, n, vm, d, A, gm);
    double ax00 = t.coef[SW_C11] + t.coef[SW_C01] + t.coef[SW_CM11];
    assert_float_equal(fabs(fp[1] - fm[1]), ax00 * d * A, 1e-3 * ax00 * d * A); /* the jump */
    double K0 = 1 - sin(t.friction_angle), tau = tan(t.wall_friction) * K0 * t.rho_c * 9.80665 * d * A;
    assert_float_equal(gm[1], -tau, 1e-9 * tau);           /* trailing: friction only */
    assert_float_equal(gp[1], gm[1], 1e-5 * tau);          /* continuous across the plane */
    assert_true(tau < 0.15 * ax00 * d * A && tau > 0.03 * ax00 * d * A); /* SPEC §3: 5-15 % of it */
}

/* --yaw free (SPEC §4): the yaw rate balances the yaw moment.  On the
 * default design at 15 deg: the steady state holds all four balances, the
 * turning radius is speed / |yaw rate|, and the rate has the sign of the
 * moment without yaw (the yaw resistance grows with the rate, so the body
 * turns the way the moment pushes it).  By symmetry the body alone at
 * theta = 0 has no yaw moment: no yaw rate, the same state as without. */
static void test_yaw_free(void **s)
{
    (void)s;
    sw_design d = paper(15.0);
    sw_terrain t;
    sw_terrain_default(&t);
    sw_model_options o = SW_MODEL_OPTIONS_INIT, f = o;
    f.yaw_free = 1;
    sw_steady_result r0, r;
    assert_int_equal(sw_steady_solve(&r0, &d, &t, &o), SW_OK);
    assert_int_equal(sw_steady_solve(&r, &d, &t, &f), SW_OK);
    double mg = d.mass * 9.80665, mgR = mg * 0.5 * d.shell_diameter;
    assert_true(r0.converged && !r0.stuck && r0.yaw_rate == 0.0 && isinf(r0.turning_radius));
    assert_true(r.converged && !r.stuck);
    assert_true(fabs(r.yaw_moment) <= o.tol * mgR);
    assert_true(r.residual < 1e-6 * mg);
    assert_true(r.yaw_rate != 0.0 && (r.yaw_rate > 0) == (r0.yaw_moment > 0));
    assert_float_equal(r.turning_radius, r.speed / fabs(r.yaw_rate), 1e-15 * r.turning_radius);
    printf("yaw free at 15 deg: %.4f mm/s (fixed %.4f), yaw rate %.4f deg/s, radius %.3f m\n", r.speed * 1e3,
           r0.speed * 1e3, r.yaw_rate / DEG, r.turning_radius);
    /* the body alone at theta = 0: symmetric, no yaw */
    sw_design d0 = paper(0.0);
    o.body_only = f.body_only = 1;
    assert_int_equal(sw_steady_solve(&r0, &d0, &t, &o), SW_OK);
    assert_int_equal(sw_steady_solve(&r, &d0, &t, &f), SW_OK);
    assert_true(!r.stuck && r.speed > 1e-3);
    assert_true(r.yaw_rate == 0.0);
    assert_true(r.speed == r0.speed && r.ride_height == r0.ride_height);
}

/* The anchors are what the parts module prints, also for a design it
 * refuses (its formulas run past the failed check), so the force model has
 * no jump at the edge of what can be built: the first fallback (the ring
 * without its hood, 22.8 against 24.6 mm) made the speed jump by 15 % at
 * such an edge, and an optimizer sat on the unbuildable side.  Bisect the
 * helix angle of the default design where the parts' web check starts to
 * fail (between 58 and 59 deg) and compare the speeds 1e-6 rad either
 * side: they differ by a smooth step only. */
static void test_anchor_at_buildability_edge(void **s)
{
    (void)s;
    sw_design d = paper(22.5);
    sw_part_geometry g;
    double lo = 58.0 * DEG, hi = 59.0 * DEG;
    d.helix_angle = lo;
    int ok_lo = sw_parts_geometry(&g, &d) == SW_OK;
    d.helix_angle = hi;
    int ok_hi = sw_parts_geometry(&g, &d) == SW_OK;
    assert_true(!ok_lo && ok_hi); /* an edge lies between */
    for (int it = 0; it < 40; it++) {
        d.helix_angle = 0.5 * (lo + hi);
        if (sw_parts_geometry(&g, &d) == SW_OK) hi = d.helix_angle;
        else lo = d.helix_angle;
    }
    double v[2], a[2] = {lo - 1e-6, hi + 1e-6};
    sw_terrain t;
    sw_terrain_default(&t);
    for (int k = 0; k < 2; k++) {
        d.helix_angle = a[k];
        assert_int_equal(sw_parts_geometry(&g, &d) == SW_OK, k == 1);
        sw_steady_result r;
        assert_int_equal(sw_steady_solve(&r, &d, &t, NULL), SW_OK);
        assert_true(!r.stuck);
        v[k] = r.speed;
    }
    printf("buildability edge at alpha = %.6f deg: %.6f | %.6f mm/s\n", lo / DEG, v[0] * 1e3, v[1] * 1e3);
    /* the speed changes by ~1 mm/s per degree here: 2e-6 rad moves it by
     * ~1e-4 mm/s; a jump of the ring's radius by 1.8 mm would be mm/s */
    assert_true(fabs(v[1] - v[0]) < 1e-3 * v[0]);
}

/* Option structs carry the layout version they were compiled with (issue
 * 13): one from its _INIT macro is accepted; a version the library does not
 * have, as from a struct zeroed by hand, is SW_ERR_INVALID with a message
 * naming the struct, and nothing is solved. */
static void test_options_version(void **s)
{
    (void)s;
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    assert_int_equal(o.version, SW_MODEL_OPTIONS_VERSION);
    assert_int_equal(sw_model_options_validate(&o), SW_OK);
    o.version = 0;
    assert_int_equal(sw_model_options_validate(&o), SW_ERR_INVALID);
    assert_non_null(strstr(sw_errmsg(), "sw_model_options: version 0"));
    sw_design d;
    sw_design_default(&d);
    sw_terrain t;
    sw_terrain_default(&t);
    sw_steady_result r;
    assert_int_equal(sw_steady_solve(&r, &d, &t, &o), SW_ERR_INVALID);
    o.version = SW_MODEL_OPTIONS_VERSION + 1;
    assert_int_equal(sw_steady_solve(&r, &d, &t, &o), SW_ERR_INVALID);
    sw_mesh_force_options fo = SW_MESH_FORCE_OPTIONS_INIT;
    fo.version = 7;
    sw_mesh m = {0};
    sw_rigid_motion mo = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    sw_body_force f;
    assert_int_equal(sw_mesh_force_ex(&f, &m, &mo, &t, 0.0, &fo), SW_ERR_INVALID);
    assert_non_null(strstr(sw_errmsg(), "sw_mesh_force_options"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_tube_vs_mesh_off),  cmocka_unit_test(test_tube_vs_mesh_front),
        cmocka_unit_test(test_symmetry_theta0),   cmocka_unit_test(test_stuck_with_feet),
        cmocka_unit_test(test_body_alone_creeps), cmocka_unit_test(test_rate_independence),
        cmocka_unit_test(test_moving_solution),   cmocka_unit_test(test_smooth_in_slope),
        cmocka_unit_test(test_no_support),        cmocka_unit_test(test_resolution_limits),
        cmocka_unit_test(test_wave_bound_shipped), cmocka_unit_test(test_rear_artefacts_gone),
        cmocka_unit_test(test_continuity_at_rest),
        cmocka_unit_test(test_grazing_face),      cmocka_unit_test(test_yaw_free),
        cmocka_unit_test(test_anchor_at_buildability_edge), cmocka_unit_test(test_options_version),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
