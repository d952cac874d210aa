/* DRFM element force (SPEC §3) against SPEC §6 reference values and against
 * an independent implementation that computes beta and gamma with atan2 and
 * the stresses with trigonometric functions, exactly as SPEC §3 writes them
 * (the kernel uses vector components and angle-sum identities instead). */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>

#include "sidewind/sidewind.h"

#define DEG (M_PI / 180.0)
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static sw_drfm_params glass(double lambda)
{
    sw_terrain t;
    sw_terrain_default(&t);
    t.lambda = lambda;
    sw_drfm_params p;
    sw_drfm_params_init(&p, &t);
    return p;
}

/* SPEC §6: alpha values per unit zeta, given to 3 decimals (tolerance 5e-4). */
static void test_alpha_reference(void **state)
{
    (void)state;
    sw_drfm_params p = glass(1.0);
    const double zeta = 0.33e6;
    struct { double b, g, az, ax; int has_az, has_ax; } ref[] = {
        {0, 90, 1.000, 0, 1, 0},  {0, -90, -0.250, 0, 1, 0}, {0, 0, 0.375, 0.136, 1, 1},
        {90, 0, 0.037, 0.370, 1, 1}, {30, 45, 0.734, 0.294, 1, 1}, {45, 0, 0, 0.341, 0, 1},
        {-45, 0, 0, 0.165, 0, 1},
    };
    for (size_t i = 0; i < sizeof ref / sizeof ref[0]; i++) {
        double az, ax;
        sw_drfm_alpha(&p, ref[i].b * DEG, ref[i].g * DEG, &az, &ax);
        if (ref[i].has_az) assert_float_equal(az / zeta, ref[i].az, 5e-4);
        if (ref[i].has_ax) assert_float_equal(ax / zeta, ref[i].ax, 5e-4);
    }
}

/* SPEC §6: f2max = 2.74804; f2 at |v23| = 0.5, 0.2, 0.1 = 0.770, 0.486, 0.283. */
static void test_f2_reference(void **state)
{
    (void)state;
    sw_drfm_params p = glass(1.0);
    assert_float_equal(1.0 / p.inv_f2max, 2.74804, 5e-6);
    assert_float_equal(sw_drfm_f2(&p, 1.0), 1.0, 1e-15);
    assert_float_equal(sw_drfm_f2(&p, 0.5), 0.770, 5e-4);
    assert_float_equal(sw_drfm_f2(&p, 0.2), 0.486, 5e-4);
    assert_float_equal(sw_drfm_f2(&p, 0.1), 0.283, 5e-4);
}

/* SPEC §3 written out with angles, as an independent reference. */
static void reference_force(const sw_drfm_params *p, const double n[3], const double v[3], double d,
                            double dA, double f[3])
{
    f[0] = f[1] = f[2] = 0;
    double V = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    if (V == 0 || d <= 0) return;
    double vh[3] = {v[0] / V, v[1] / V, v[2] / V};
    if (n[0] * vh[0] + n[1] * vh[1] + n[2] * vh[2] <= 0) return;
    double e2[3] = {n[0], n[1], 0};
    double h = hypot(n[0], n[1]);
    if (h <= 1e-6) {
        e2[0] = vh[0];
        e2[1] = vh[1];
        h = hypot(vh[0], vh[1]);
        if (h <= 1e-6 * 1.0) {
            e2[0] = 1;
            e2[1] = 0;
            h = 1;
        }
    }
    e2[0] /= h;
    e2[1] /= h;
    double e1[3] = {e2[1], -e2[0], 0}; /* e2 x z */
    double beta = atan2(n[2], n[0] * e2[0] + n[1] * e2[1]) + M_PI / 2;
    while (beta > M_PI / 2) beta -= M_PI;
    while (beta < -M_PI / 2) beta += M_PI;
    double v1 = vh[0] * e1[0] + vh[1] * e1[1];
    double v23[3] = {vh[0] - v1 * e1[0], vh[1] - v1 * e1[1], vh[2]};
    double m = sqrt(v23[0] * v23[0] + v23[1] * v23[1] + v23[2] * v23[2]);
    double gamma = m > 0 ? -atan2(v23[2], v23[0] * e2[0] + v23[1] * e2[1]) : 0.0;
    double az, ax, ax0, tmp;
    sw_drfm_alpha(p, beta, gamma, &az, &ax);
    sw_drfm_alpha(p, 0, 0, &tmp, &ax0);
    double f1 = fabs(v1);
    double f2 = (1 + p->C / sqrt(p->tan2_gamma0 + m * m)) * m * p->inv_f2max;
    double sgn = v1 > 0 ? 1 : (v1 < 0 ? -1 : 0);
    double nv = n[0] * vh[0] + n[1] * vh[1] + n[2] * vh[2];
    for (int i = 0; i < 3; i++) {
        double sig = f2 * (-ax * e2[i] + az * (i == 2)) - sgn * f1 * ax0 * e1[i];
        f[i] = sig * d * dA - p->lambda_rho * V * V * vh[i] * nv * dA;
    }
}

static double urand(uint64_t *s)
{
    *s ^= *s << 13;
    *s ^= *s >> 7;
    *s ^= *s << 17;
    return (double)(*s >> 11) / 9007199254740992.0;
}

/* The vectorised kernel equals the angle-based reference for random
 * elements, to rounding (1e-11 relative to the largest force component). */
static void test_kernel_matches_reference(void **state)
{
    (void)state;
    sw_drfm_params p = glass(1.0);
    uint64_t s = 12345;
    int leading = 0;
    for (int k = 0; k < 20000; k++) {
        double z = 2 * urand(&s) - 1, ph = 2 * M_PI * urand(&s), r = sqrt(1 - z * z);
        double n[3] = {r * cos(ph), r * sin(ph), z};
        if (k % 10 == 0) { n[0] = 0; n[1] = 0; n[2] = k % 20 ? 1 : -1; } /* vertical normals */
        double v[3] = {urand(&s) - 0.5, urand(&s) - 0.5, urand(&s) - 0.5};
        if (k % 7 == 0) { v[0] = 0; v[1] = 0; } /* straight up or down */
        double d = 0.02 * urand(&s), dA = 1e-4, f[3], g[3];
        sw_drfm_element(&p, n, v, d, dA, f);
        reference_force(&p, n, v, d, dA, g);
        double scale = fabs(g[0]) + fabs(g[1]) + fabs(g[2]) + 1e-300;
        for (int i = 0; i < 3; i++) assert_true(fabs(f[i] - g[i]) <= 1e-11 * scale + 1e-300);
        leading += scale > 1e-299;
    }
    assert_true(leading > 5000); /* the comparison exercised real forces */
}

/* A horizontal plate pushed straight down: F = alpha_z(0, 90) d A = zeta d A
 * up (generic coefficients sum to exactly 1.000), minus lambda rho v^2 A. */
static void test_plate_down(void **state)
{
    (void)state;
    sw_drfm_params p = glass(0.0);
    double n[3] = {0, 0, -1}, v[3] = {0, 0, -0.1}, f[3];
    sw_drfm_element(&p, n, v, 0.01, 1e-3, f);
    assert_float_equal(f[2], 0.33e6 * 1.000 * 0.01 * 1e-3, 1e-9);
    assert_float_equal(f[0], 0.0, 1e-12);
    assert_float_equal(f[1], 0.0, 1e-12);
    sw_drfm_params q = glass(1.0);
    sw_drfm_element(&q, n, v, 0.01, 1e-3, f);
    /* the speed term opposes the motion: down -> adds lambda rho v^2 A up */
    assert_float_equal(f[2], 3.3 + 1500 * 0.01 * 1e-3, 1e-9);
}

/* Trailing, unsubmerged and resting elements carry nothing. */
static void test_inactive(void **state)
{
    (void)state;
    sw_drfm_params p = glass(1.0);
    double n[3] = {1, 0, 0}, f[3];
    double back[3] = {-1, 0, 0}, zero[3] = {0, 0, 0}, fwd[3] = {1, 0, 0};
    sw_drfm_element(&p, n, back, 0.01, 1e-3, f);
    assert_true(f[0] == 0 && f[1] == 0 && f[2] == 0);
    sw_drfm_element(&p, n, zero, 0.01, 1e-3, f);
    assert_true(f[0] == 0 && f[1] == 0 && f[2] == 0);
    sw_drfm_element(&p, n, fwd, 0.0, 1e-3, f);
    assert_true(f[0] == 0 && f[1] == 0 && f[2] == 0);
    sw_drfm_element(&p, n, fwd, 0.01, 1e-3, f);
    assert_true(f[0] < 0); /* resists the motion */
}

/* Mirroring normal and velocity in y mirrors the force. */
static void test_mirror(void **state)
{
    (void)state;
    sw_drfm_params p = glass(1.0);
    uint64_t s = 99;
    for (int k = 0; k < 1000; k++) {
        double n[3] = {urand(&s) - 0.5, urand(&s) - 0.5, urand(&s) - 0.5};
        double nn = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        for (int i = 0; i < 3; i++) n[i] /= nn;
        double v[3] = {urand(&s) - 0.5, urand(&s) - 0.5, urand(&s) - 0.5};
        double nm[3] = {n[0], -n[1], n[2]}, vm[3] = {v[0], -v[1], v[2]}, f[3], g[3];
        sw_drfm_element(&p, n, v, 0.01, 1e-3, f);
        sw_drfm_element(&p, nm, vm, 0.01, 1e-3, g);
        assert_float_equal(g[0], f[0], 1e-12);
        assert_float_equal(g[1], -f[1], 1e-12);
        assert_float_equal(g[2], f[2], 1e-12);
    }
}

/* A nearly vertical normal switches e2 from n's projection to v's: the
 * force is continuous across the switch (SPEC §3 makes the choice only
 * where it does not matter for a plate whose beta is 0). */
static void test_vertical_switch_continuous(void **state)
{
    (void)state;
    sw_drfm_params p = glass(1.0);
    double v[3] = {0.3, 0.1, -1.0}, f0[3], f1[3];
    double n0[3] = {0, 0, -1};
    double e = 1e-5, n1[3] = {e, 0, -sqrt(1 - e * e)};
    sw_drfm_element(&p, n0, v, 0.01, 1e-3, f0);
    sw_drfm_element(&p, n1, v, 0.01, 1e-3, f1);
    for (int i = 0; i < 3; i++) assert_true(fabs(f1[i] - f0[i]) < 1e-3 * fabs(f0[2]));
}

/* The batch kernel gives the same bits as element by element. */
static void test_batch_equals_single(void **state)
{
    (void)state;
    sw_drfm_params p = glass(1.0);
    enum { N = 1037 };
    static double a[8][N], fx[N], fy[N], fz[N];
    uint64_t s = 7;
    for (int i = 0; i < N; i++) {
        double z = 2 * urand(&s) - 1, ph = 2 * M_PI * urand(&s), r = sqrt(1 - z * z);
        a[0][i] = r * cos(ph); a[1][i] = r * sin(ph); a[2][i] = z;
        a[3][i] = urand(&s) - 0.5; a[4][i] = urand(&s) - 0.5; a[5][i] = urand(&s) - 0.5;
        a[6][i] = 0.01 * urand(&s); a[7][i] = 1e-4;
    }
    sw_elements e = {a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]};
    sw_drfm_forces(&p, N, &e, fx, fy, fz);
    for (int i = 0; i < N; i++) {
        double n[3] = {a[0][i], a[1][i], a[2][i]}, v[3] = {a[3][i], a[4][i], a[5][i]}, f[3];
        sw_drfm_element(&p, n, v, a[6][i], a[7][i], f);
        assert_true(f[0] == fx[i] && f[1] == fy[i] && f[2] == fz[i]);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_alpha_reference),      cmocka_unit_test(test_f2_reference),
        cmocka_unit_test(test_kernel_matches_reference), cmocka_unit_test(test_plate_down),
        cmocka_unit_test(test_inactive),             cmocka_unit_test(test_mirror),
        cmocka_unit_test(test_vertical_switch_continuous), cmocka_unit_test(test_batch_equals_single),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
