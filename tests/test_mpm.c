/* MPM solver: physical checks with known answers (issue 7, docs/mpm.md). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <cmocka.h>

#include "sidewind/sidewind.h"
#include "sidewind/mpm.h"
#include "mpm/internal.h" /* sw__mpm_alpha */

#define DEG (3.14159265358979323846 / 180.0)

static sw_mpm *make(const sw_mpm_material *m, sw_mpm_options *o, double W, double H)
{
    sw_mpm *s = NULL;
    int st = sw_mpm_create(&s, m, o, W, H);
    if (st) fprintf(stderr, "create: %s\n", sw_errmsg());
    assert_int_equal(st, SW_OK);
    return s;
}

/* Run until the kinetic energy per unit mass falls below e (J/kg) or t_max. */
static double run_to_rest(sw_mpm *s, double t_max, double e)
{
    double mass = sw_mpm_particle_mass(s) * (double)sw_mpm_particle_count(s);
    long chunk = (long)(0.01 / sw_mpm_dt(s)) + 1;
    while (sw_mpm_time(s) < t_max) {
        int st = sw_mpm_step(s, chunk);
        if (st) fprintf(stderr, "%s\n", sw_errmsg());
        assert_int_equal(st, SW_OK);
        if (sw_mpm_time(s) > 0.1 && sw_mpm_kinetic_energy(s, NULL) / mass < e) break;
    }
    return sw_mpm_time(s);
}

/* A settled bed carries its own weight: sigma_yy at a particle equals
 * -rho0 g (H0 - y0), the weight of the column above it per unit area
 * (mass is conserved, so this holds in the compressed bed too).
 * Frictionless walls: no Janssen arching. */
static void test_hydrostatic(void **state)
{
    (void)state;
    sw_mpm_material m = SW_MPM_MATERIAL_INIT;
    sw_mpm_options o = SW_MPM_OPTIONS_INIT;
    o.dx = 5e-3;
    o.wall_friction = 0;
    /* near-critical damping of the bed's first mode (omega = pi c / 2 H,
     * about 470/s): the end state is static and does not depend on it */
    o.damping = 400;
    o.sort_every = 0; /* keep indices: each particle's initial height is used */
    o.threads = 1;    /* short runs: barriers would cost more than they gain */
    const double W = 0.2, H0 = 0.1;
    sw_mpm *s = make(&m, &o, W, 0.15);
    assert_int_equal(sw_mpm_add_box(s, 0, 0, W, H0, 0, 0), SW_OK);
    size_t n = sw_mpm_particle_count(s);
    double *y0 = malloc(n * sizeof *y0);
    for (size_t i = 0; i < n; i++) {
        double x[2];
        sw_mpm_particle(s, i, x, NULL, NULL, NULL);
        y0[i] = x[1];
    }
    double t = run_to_rest(s, 0.5, 1e-10);
    /* depth bins one cell deep, central half of the width */
    enum { NB = 20 };
    double sum[NB] = {0}, want[NB] = {0};
    int cnt[NB] = {0};
    const double rg = m.density * 9.80665;
    for (size_t i = 0; i < n; i++) {
        double x[2], sig[3];
        sw_mpm_particle(s, i, x, NULL, sig, NULL);
        if (x[0] < 0.25 * W || x[0] > 0.75 * W) continue;
        int b = (int)((H0 - y0[i]) / o.dx);
        /* the lowest cell: its B-splines reach into the floor, whose nodes
         * take the load, so particle stress there is not resolved */
        if (b < 0 || b >= NB - 1) continue;
        sum[b] += sig[2];
        want[b] += -rg * (H0 - y0[i]);
        cnt[b]++;
    }
    double worst = 0, bottom = rg * H0;
    for (int b = 0; b < NB; b++) {
        if (!cnt[b]) continue;
        double err = fabs(sum[b] - want[b]) / cnt[b];
        printf("# depth %5.1f mm: sigma_yy %8.1f Pa, rho g d %8.1f Pa\n", (b + 0.5) * o.dx * 1e3, sum[b] / cnt[b],
               want[b] / cnt[b]);
        if (err > worst) worst = err;
    }
    printf("# hydrostatic: settled in %.2f s, worst bin error %.1f Pa = %.2f %% of rho g H\n", t, worst,
           100 * worst / bottom);
    /* 2 % of the bottom stress: discretisation of a linear field is exact
     * in the bulk; what is left is the rounding of the free surface over
     * one cell and the residual motion of the settled bed. */
    assert_true(worst < 0.02 * bottom);
    free(y0);
    sw_mpm_free(s);
}

/* Linear momentum is conserved to round-off without gravity and walls
 * (P2G and G2P conserve it exactly; internal forces sum to zero). */
static void test_momentum(void **state)
{
    (void)state;
    sw_mpm_material m = SW_MPM_MATERIAL_INIT;
    sw_mpm_options o = SW_MPM_OPTIONS_INIT;
    o.dx = 5e-3;
    o.gravity = 0;
    o.walls = 0;
    o.max_speed = 2;
    o.threads = 2; /* exercise the per-thread grids of P2G */
    sw_mpm *s = make(&m, &o, 0.3, 0.3);
    srand(7);
    double vsum = 0;
    for (int k = 0; k < 3000; k++) {
        double x = 0.1 + 0.1 * rand() / (double)RAND_MAX, y = 0.1 + 0.1 * rand() / (double)RAND_MAX;
        double vx = 0.5 * (rand() / (double)RAND_MAX - 0.5), vy = 0.5 * (rand() / (double)RAND_MAX - 0.5);
        double F[4] = {1 - 0.02 * rand() / RAND_MAX, 0.01, -0.01, 1 - 0.02 * rand() / RAND_MAX};
        double C[4] = {0.3, -0.2, 0.1, 0.4};
        assert_int_equal(sw_mpm_add_particle(s, x, y, vx, vy, C, F), SW_OK);
        vsum += fabs(vx) + fabs(vy);
    }
    double p0[2], p1[2], L0, L1;
    sw_mpm_momentum(s, p0, &L0);
    assert_int_equal(sw_mpm_step(s, 300), SW_OK);
    sw_mpm_momentum(s, p1, &L1);
    double scale = sw_mpm_particle_mass(s) * vsum;
    printf("# momentum: dP = (%.3g, %.3g) of scale %.3g; dL = %.3g of %.3g\n", p1[0] - p0[0], p1[1] - p0[1], scale,
           L1 - L0, scale * 0.1);
    /* 300 steps of ~2000 x 9 summands each: 1e-12 of the scale is far
     * above double round-off and far below any real leak */
    assert_true(fabs(p1[0] - p0[0]) < 1e-12 * scale);
    assert_true(fabs(p1[1] - p0[1]) < 1e-12 * scale);
    sw_mpm_free(s);
}

/* A column collapsing slowly (grid velocity damping 100/s, so that inertia
 * does not carry it past the angle at which it can stand) comes to rest
 * with the friction angle.  Returns the slope angle of the flank and the distance
 * from the wall at which the surface is at half the peak height. */
static double collapse(double dx, double phi, double *x_half, double *h_peak)
{
    sw_mpm_material m = SW_MPM_MATERIAL_INIT;
    m.friction_angle = phi;
    /* soft (0.3 % settling strain under the column's weight): a long
     * step for a quasi-static test */
    m.youngs_modulus = 0.1e6;
    sw_mpm_options o = SW_MPM_OPTIONS_INIT;
    o.dx = dx;
    o.wall_friction = tan(phi); /* a rough floor */
    o.damping = 100;
    o.threads = 1;
    const double a = 0.03; /* column 3 cm wide and high against the left wall */
    sw_mpm *s = make(&m, &o, 0.15, 0.045);
    assert_int_equal(sw_mpm_add_box(s, 0, 0, a, a, 0, 0), SW_OK);
    assert_int_equal(sw_mpm_step(s, (long)(2.0 / sw_mpm_dt(s))), SW_OK);
    double sp = dx / o.ppc, xs[400], hs[400], hmax = 0;
    int nb = 0;
    for (double x = 0; x + sp <= 0.15 && nb < 400; x += sp, nb++) {
        xs[nb] = x + 0.5 * sp;
        hs[nb] = sw_mpm_surface_height(s, x, x + sp);
        if (!isfinite(hs[nb])) hs[nb] = 0;
        if (hs[nb] > hmax) hmax = hs[nb];
    }
    /* the chord from the last point at 80 % of the peak to the last at
     * 20 %: the deposit is lumpy at this resolution (steps of a particle
     * spacing), a chord over most of the flank averages that out */
    double x80 = NAN, x20 = NAN;
    *x_half = NAN;
    for (int b = 0; b < nb; b++) {
        if (hs[b] >= 0.8 * hmax) x80 = xs[b];
        if (hs[b] >= 0.5 * hmax) *x_half = xs[b];
        if (hs[b] >= 0.2 * hmax) x20 = xs[b];
    }
    *h_peak = hmax;
    sw_mpm_free(s);
    return atan(0.6 * hmax / (x20 - x80));
}

static void test_column_collapse(void **state)
{
    (void)state;
    double phi = 24 * DEG, xh, hp, xh2, hp2;
    double slope = collapse(2.5e-3, phi, &xh, &hp);
    printf("# collapse (dx 2.5 mm): slope %.1f deg (phi %.0f), peak %.1f mm, half height at %.1f mm\n",
           slope / DEG, phi / DEG, hp * 1e3, xh * 1e3);
    /* 4 deg: each end of the chord is uncertain by half a particle
     * spacing (0.6 mm) over a chord about 30 mm long (+-1.6 deg), and the
     * damped creep has not quite stopped (the slope is still a little
     * steep) */
    assert_true(fabs(slope - phi) < 4 * DEG);
    /* resolution doubling: the deposit's shape changes by less than 10 % */
    double slope2 = collapse(1.25e-3, phi, &xh2, &hp2);
    printf("# collapse (dx 1.25 mm): slope %.1f deg, peak %.1f mm, half height at %.1f mm (change %.1f %%)\n",
           slope2 / DEG, hp2 * 1e3, xh2 * 1e3, 100 * (xh2 - xh) / xh);
    assert_true(fabs(xh2 - xh) < 0.1 * xh);
    assert_true(fabs(hp2 - hp) < 0.1 * hp);
    assert_true(fabs(slope2 - phi) < 4 * DEG);
}

/* The stable step and the error for an unstable user step. */
static void test_stability_bound(void **state)
{
    (void)state;
    sw_mpm_material m = SW_MPM_MATERIAL_INIT;
    double dt = sw_mpm_stable_dt(&m, 2e-3, 1.0, 0.0);
    /* closed form: dx / sqrt((lambda + 2 mu) / rho), E(1-nu)/((1+nu)(1-2nu)) */
    double M = m.youngs_modulus * (1 - m.poisson) / ((1 + m.poisson) * (1 - 2 * m.poisson));
    assert_true(fabs(dt - 2e-3 / sqrt(M / m.density)) < 1e-12 * dt);
    sw_mpm_options o = SW_MPM_OPTIONS_INIT;
    o.dt = 1e-3; /* far above ~5e-5 s */
    sw_mpm *s = NULL;
    assert_int_equal(sw_mpm_create(&s, &m, &o, 0.1, 0.1), SW_ERR_INVALID);
    assert_null(s);
    o.dt = 0;
    o.cfl = 1.5;
    assert_int_equal(sw_mpm_create(&s, &m, &o, 0.1, 0.1), SW_ERR_INVALID);
    o.cfl = 0.5;
    m.poisson = 0.5;
    assert_int_equal(sw_mpm_create(&s, &m, &o, 0.1, 0.1), SW_ERR_INVALID);
}

/* The cone of the 2D model and Klar's hardening against their closed
 * forms: alpha = sin(phi_F)/sqrt(2), phi_F(q) = h0 + (h1 q - h3) e^(-h2 q). */
static void test_cone_and_hardening(void **state)
{
    (void)state;
    sw_mpm_material m = SW_MPM_MATERIAL_INIT;
    const double phi = m.friction_angle;
    assert_true(fabs(sw__mpm_alpha(&m, 0.0) - sin(phi) / sqrt(2.0)) < 1e-15);
    assert_true(fabs(sw__mpm_alpha(&m, 5.0) - sin(phi) / sqrt(2.0)) < 1e-15); /* off: no change with q */
    m.hardening = 1;
    /* fresh sand: h0 - h3 */
    assert_true(fabs(sw__mpm_alpha(&m, 0.0) - sin(phi - m.h3_deg * DEG) / sqrt(2.0)) < 1e-15);
    /* the peak, at q* = (h1/h2 + h3)/h1, is h0 + (h1/h2) e^(-h2 q*) */
    double qs = (m.h1_deg / m.h2 + m.h3_deg) / m.h1_deg, peak = phi + m.h1_deg / m.h2 * exp(-m.h2 * qs) * DEG;
    assert_true(fabs(sw__mpm_alpha(&m, qs) - sin(peak) / sqrt(2.0)) < 1e-14);
    assert_true(sw__mpm_alpha(&m, qs * 1.1) < sw__mpm_alpha(&m, qs) && sw__mpm_alpha(&m, qs * 0.9) < sw__mpm_alpha(&m, qs));
    /* and back to h0 for large q */
    assert_true(fabs(sw__mpm_alpha(&m, 400.0) - sin(phi) / sqrt(2.0)) < 1e-12);
}

/* Least-squares fits on synthetic dh data recover k (and the intercept). */
static void test_fit(void **state)
{
    (void)state;
    const double g = 9.80665, v[5] = {0.05, 0.1, 0.15, 0.2, 0.26};
    double dh[5], k, a, rms;
    for (int i = 0; i < 5; i++) dh[i] = 0.7 * v[i] * v[i] / g;
    assert_int_equal(sw_dh_fit(v, dh, 5, g, SW_CAL_FIT_ORIGIN, &k, &a, &rms), SW_OK);
    assert_true(fabs(k - 0.7) < 1e-12 && rms < 1e-15 && a == 0);
    for (int i = 0; i < 5; i++) dh[i] = 2e-3 + 1.3 * v[i] * v[i] / g;
    assert_int_equal(sw_dh_fit(v, dh, 5, g, SW_CAL_FIT_INTERCEPT, &k, &a, &rms), SW_OK);
    assert_true(fabs(k - 1.3) < 1e-9 && fabs(a - 2e-3) < 1e-12 && rms < 1e-12);
    /* symmetric noise +-e on alternate points: the slope fit's k changes
     * by less than e / (v^2/g spread); the RMS residual is about e */
    for (int i = 0; i < 5; i++) dh[i] = 1.3 * v[i] * v[i] / g + (i % 2 ? 1e-4 : -1e-4);
    assert_int_equal(sw_dh_fit(v, dh, 5, g, SW_CAL_FIT_ORIGIN, &k, &a, &rms), SW_OK);
    assert_true(fabs(k - 1.3) < 1e-4 / (0.26 * 0.26 / g) && rms > 0.5e-4 && rms < 1.5e-4);
    assert_int_equal(sw_dh_fit(v, dh, 1, g, SW_CAL_FIT_INTERCEPT, &k, &a, &rms), SW_ERR_INVALID);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_stability_bound), cmocka_unit_test(test_fit), cmocka_unit_test(test_cone_and_hardening),
        cmocka_unit_test(test_momentum),        cmocka_unit_test(test_hydrostatic),
        cmocka_unit_test(test_column_collapse),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
