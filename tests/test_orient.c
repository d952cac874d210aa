/* The print pose (src/parts/orient.c, issue 15): the first-layer and
 * overhang areas of closed-form solids (a box, a tube standing, a polygonal
 * cylinder on its end and on its side, a leaning prism) against their
 * exact values, and the pose the rule picks for a box, an L-shape and a
 * wedge (whose best face is not an axis face), placed on z = 0 and centred.
 *
 * The solids are polyhedra (the tessellated cylinder an n-gon prism), so
 * their values are exact in closed form; the tolerance is 1e-9 relative
 * (a few hundred double operations on coordinates of tens of mm: roundoff
 * stays below 1e-12 relative, 1e-9 leaves room), and 1e-6 relative after
 * orient_apply, which rounds coordinates to float (2^-24 = 6e-8 relative
 * on each coordinate, a few of them per area). */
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

#include "parts/internal.h"
#include "sidewind/sidewind.h"
#include "testutil.h"

#define LAYER 0.2 /* mm: the first layer is the section at 0.1 mm */
#define REL 1e-9
#define REL_FLOAT 1e-6

/* The mesh builder's mesh as a part mesh (owned by m). */
static sw_part_mesh as_part(mb *b)
{
    assert_false(b->oom);
    sw_part_mesh m = {b->nv, b->nt, b->v, b->t};
    memset(b, 0, sizeof *b);
    return m;
}

static sw_part_mesh box(double a, double b, double c)
{
    mb m = {0};
    poly q = {0};
    pl_add(&q, 0, 0);
    pl_add(&q, a, 0);
    pl_add(&q, a, b);
    pl_add(&q, 0, b);
    frame id = fr(0, 0, 0, X_, Y_);
    assert_int_equal(prim_prism(&m, &q, 0, c, &id, "box"), SW_OK);
    pl_free(&q);
    return as_part(&m);
}

/* A closed outward mesh has positive volume (a rotation keeps it). */
static void check_closed_outward(const sw_part_mesh *m, double volume)
{
    sw_test_near(sw_part_mesh_volume(m), volume, REL_FLOAT, "volume");
}

static void test_box(void **state)
{
    (void)state;
    sw_part_mesh m = box(30, 20, 10);
    print_stats s;
    orient_measure(&s, &m, LAYER);
    sw_test_near(s.first_layer_mm2, 600, REL, "box first layer");
    sw_test_near(s.overhang_mm2, 0, REL, "box overhang (the bottom face is below the first layer's middle)");
    sw_test_near(s.height_mm, 10, REL, "box height");
    assert_false(s.supports_needed);
    sw_test_near(orient_section_mm2(&m, 7.3), 600, REL, "box section");
    sw_part_mesh_free(&m);
}

static void test_tube_standing(void **state)
{
    (void)state;
    /* a hole counts negative: the section of a tube is the annulus of its two n-gons */
    mb b = {0};
    frame id = fr(0, 0, 0, X_, Y_);
    int n = 48;
    assert_int_equal(prim_tube(&b, 6, 10, 0, 25, n, 0.3, &id, "tube"), SW_OK);
    sw_part_mesh m = as_part(&b);
    double ngon = 0.5 * n * sin(2 * SW_PI / n); /* area of the unit-circumradius n-gon */
    print_stats s;
    orient_measure(&s, &m, LAYER);
    sw_test_near(s.first_layer_mm2, ngon * (100 - 36), REL, "tube first layer");
    sw_test_near(s.overhang_mm2, 0, REL, "tube overhang");
    sw_part_mesh_free(&m);
}

/* The n-gon prism of radius R along the frame's z from 0 to L, first node
 * at angle 2 pi phase / n. */
static sw_part_mesh cylinder(const frame *f, double R, double L, int n, double phase)
{
    mb b = {0};
    assert_int_equal(prim_tube(&b, 0, R, 0, L, n, phase, f, "cylinder"), SW_OK);
    return as_part(&b);
}

static void test_cylinder_on_its_end(void **state)
{
    (void)state;
    frame id = fr(0, 0, 0, X_, Y_);
    int n = 36;
    sw_part_mesh m = cylinder(&id, 8, 30, n, 0.5);
    print_stats s;
    orient_measure(&s, &m, LAYER);
    sw_test_near(s.first_layer_mm2, 0.5 * n * 64 * sin(2 * SW_PI / n), REL, "cylinder on its end: first layer");
    sw_test_near(s.overhang_mm2, 0, REL, "cylinder on its end: overhang");
    sw_part_mesh_free(&m);
}

/* A cylinder lying along x: its polygon in (y, z) computed here in 2D,
 * independently of the mesh code: the section is L times the polygon's
 * width at height h, the overhang L times the part above h of each side
 * whose outward normal is within 45 deg of straight down. */
static void cylinder_on_side_exact(double R, double L, int n, double phase, double h, double *first, double *over)
{
    double y[400], z[400], zmin = 1e300;
    for (int j = 0; j < n; j++) {
        double a = 2 * SW_PI * (j + phase) / n;
        /* the frame below maps (u, v, w) to (w, u, v): y = R cos a, z = R sin a */
        y[j] = R * cos(a);
        z[j] = R * sin(a);
        zmin = fmin(zmin, z[j]);
    }
    double hz = zmin + h, lo = 1e300, hi = -1e300;
    *over = 0;
    for (int j = 0; j < n; j++) {
        int k = (j + 1) % n;
        double za = z[j], zb = z[k];
        if ((za - hz) * (zb - hz) <= 0 && za != zb) {
            double t = (hz - za) / (zb - za), yc = y[j] + t * (y[k] - y[j]);
            lo = fmin(lo, yc);
            hi = fmax(hi, yc);
        }
        double ny = zb - za, nz = -(y[k] - y[j]), len = hypot(ny, nz); /* outward: the polygon runs counter-clockwise */
        if (nz / len < -cos(SW_PI / 4)) {
            double top = fmax(za, zb), bot = fmin(za, zb);
            double frac = top <= hz ? 0 : bot >= hz ? 1 : (top - hz) / (top - bot);
            *over += L * len * frac;
        }
    }
    *first = L * (hi - lo);
}

static void test_cylinder_on_its_side(void **state)
{
    (void)state;
    const double R = 10, L = 40;
    frame fx = fr(0, 0, 0, Y_, Z_); /* the cylinder's axis (frame w) along x */
    /* n = 36, a node at the bottom (phase 0.75: angle 270 deg) and a facet
     * at the bottom (phase 0.25); n = 40 with its bottom facet's edges
     * both below the first layer's middle */
    const struct {
        int n;
        double phase;
    } cases[] = {{36, 0.75}, {36, 0.25}, {40, 0.5}, {24, 0.1}};
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        sw_part_mesh m = cylinder(&fx, R, L, cases[i].n, cases[i].phase);
        double first, over;
        cylinder_on_side_exact(R, L, cases[i].n, cases[i].phase, 0.5 * LAYER, &first, &over);
        print_stats s;
        orient_measure(&s, &m, LAYER);
        sw_test_near(s.first_layer_mm2, first, REL, "cylinder on its side: first layer");
        sw_test_near(s.overhang_mm2, over, REL, "cylinder on its side: overhang");
        /* and the smooth cylinder's: the chord 2 sqrt(2 R h) at h = 0.1 mm
         * within the polygon's sagitta R (1 - cos(pi / n)) of height; the
         * overhang within two facets (one either side of the +-45 deg
         * range, whole facets count) and the strip under the first layer's
         * middle of the arc of +-45 deg */
        double sag = R * (1 - cos(SW_PI / cases[i].n));
        double cmax = 2 * sqrt(2 * R * (0.1 + sag)) * L;
        assert_true(s.first_layer_mm2 <= cmax + 1e-9);
        double arc = R * SW_PI / 2 * L, facet = 2 * R * sin(SW_PI / cases[i].n) * L;
        double below = 2 * sqrt(2 * R * (0.1 + sag)) * L; /* at most this lies under the first layer's middle */
        if (!(fabs(s.overhang_mm2 - arc) <= 2 * facet + below))
            fail_msg("n %d: overhang %g, the smooth arc %g, facet %g, below %g", cases[i].n, s.overhang_mm2, arc, facet,
                     below);
        sw_part_mesh_free(&m);
    }
}

/* A square prism s x s leaning by phi from vertical towards +x, slant
 * length l: every horizontal section is the square moved (s^2); the face
 * on the +x side faces down at phi from horizontal... i.e. its normal is
 * phi from straight down: it overhangs when phi > 45 deg, by s l (1 - h /
 * (l cos phi)) above the first layer's middle h. */
static void test_leaning_prism(void **state)
{
    (void)state;
    const double s = 12, l = 30, phis[] = {30, 50, 60, 75};
    for (size_t i = 0; i < sizeof phis / sizeof phis[0]; i++) {
        double phi = phis[i] * SW_DEG;
        frame f = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {sin(phi), 0, cos(phi)}};
        mb b = {0};
        poly q = {0};
        pl_add(&q, 0, 0);
        pl_add(&q, s, 0);
        pl_add(&q, s, s);
        pl_add(&q, 0, s);
        assert_int_equal(prim_prism(&b, &q, 0, l, &f, "prism"), SW_OK);
        pl_free(&q);
        sw_part_mesh m = as_part(&b);
        print_stats st;
        orient_measure(&st, &m, LAYER);
        sw_test_near(st.first_layer_mm2, s * s, REL, "leaning prism: first layer");
        double h = 0.5 * LAYER, want = phis[i] > 45 ? s * l * (1 - h / (l * cos(phi))) : 0;
        sw_test_near(st.overhang_mm2, want, REL, "leaning prism: overhang");
        assert_int_equal(st.supports_needed, want > ORIENT_SUPPORT_MM2);
        sw_test_near(st.height_mm, l * cos(phi), REL, "leaning prism: height");
        sw_part_mesh_free(&m);
    }
}

/* The pose picked and applied: on z = 0, centred, volume kept. */
static void check_placed(sw_part_mesh *m, const print_pose *p, double volume)
{
    orient_apply(m, p);
    double lo[3], hi[3];
    sw_part_mesh_bbox(m, lo, hi);
    sw_test_near(lo[2], 0, REL_FLOAT, "on the bed");
    sw_test_near(0.5 * (lo[0] + hi[0]), 0, REL_FLOAT, "centred in x");
    sw_test_near(0.5 * (lo[1] + hi[1]), 0, REL_FLOAT, "centred in y");
    check_closed_outward(m, volume);
    print_stats s; /* the applied mesh measures as the candidate did */
    orient_measure(&s, m, LAYER);
    sw_test_near(s.first_layer_mm2, p->s.first_layer_mm2, REL_FLOAT, "first layer after apply");
    sw_test_near(s.overhang_mm2, p->s.overhang_mm2, REL_FLOAT, "overhang after apply");
}

static void test_pose_of_a_box(void **state)
{
    (void)state;
    /* built standing on its smallest face: laid on its largest */
    sw_part_mesh m = box(10, 20, 40);
    print_pose p;
    assert_int_equal(orient_choose(&p, &m, LAYER, 0), SW_OK);
    sw_test_near(p.s.first_layer_mm2, 800, REL, "box: largest face down");
    sw_test_near(p.s.height_mm, 10, REL, "box: height");
    sw_test_near(p.s.overhang_mm2, 0, REL, "box: no overhang");
    assert_true(p.face);
    check_placed(&m, &p, 8000);
    sw_part_mesh_free(&m);
}

static void test_pose_of_an_l_shape(void **state)
{
    (void)state;
    /* legs [0,40] x [0,4] and [0,4] x [0,20], 30 thick: on its long leg's
     * outer face (-y: 40 x 30, nothing over air); +y down would rest on
     * the short leg's end (4 x 30) with the long leg's inner face (36 x 30)
     * 16 mm over the bed */
    mb b = {0};
    poly q = {0};
    double xy[][2] = {{0, 0}, {40, 0}, {40, 4}, {4, 4}, {4, 20}, {0, 20}};
    for (int i = 0; i < 6; i++) pl_add(&q, xy[i][0], xy[i][1]);
    frame id = fr(0, 0, 0, X_, Y_);
    assert_int_equal(prim_prism(&b, &q, 0, 30, &id, "L"), SW_OK);
    pl_free(&q);
    sw_part_mesh m = as_part(&b);
    print_pose c[ORIENT_MAX_CANDIDATES];
    int n = orient_candidates(c, ORIENT_MAX_CANDIDATES, &m, LAYER);
    assert_true(n >= 6);
    int seen = 0;
    for (int i = 0; i < n; i++)
        if (c[i].down[1] == 1.0) { /* +y down */
            sw_test_near(c[i].s.first_layer_mm2, 120, REL, "L on +y: the short leg's end");
            sw_test_near(c[i].s.overhang_mm2, 1080, REL, "L on +y: the long leg's inner face");
            assert_true(c[i].s.supports_needed);
            seen = 1;
        }
    assert_true(seen);
    print_pose p;
    assert_int_equal(orient_choose(&p, &m, LAYER, 0), SW_OK);
    assert_true(p.down[1] == -1.0);
    sw_test_near(p.s.first_layer_mm2, 1200, REL, "L: on the long leg's outer face");
    sw_test_near(p.s.overhang_mm2, 0, REL, "L: no overhang");
    check_placed(&m, &p, (40 * 4 + 4 * 16) * 30.0);
    sw_part_mesh_free(&m);
}

static void test_pose_of_a_wedge(void **state)
{
    (void)state;
    /* a right triangle with legs a = 30 (x) and b = 20 (z), 20 wide (y):
     * its largest face, the hypotenuse (c x 20, 20 % more than the bottom
     * leg's face: more than the 10 % the rule wants of a turned face), is
     * down; the section a
     * distance d inside it is c (1 - d / h_c) long, h_c = a b / c the
     * altitude onto the hypotenuse (similar triangles) */
    const double a = 30, bz = 20, w = 20, c = hypot(a, bz), hc = a * bz / c;
    mb b = {0};
    poly q = {0};
    pl_add(&q, 0, 0);
    pl_add(&q, a, 0);
    pl_add(&q, 0, bz);
    frame fxz = fr(0, 0, 0, X_, Z_); /* the outline in (x, z), extruded along -y */
    assert_int_equal(prim_prism(&b, &q, 0, w, &fxz, "wedge"), SW_OK);
    pl_free(&q);
    sw_part_mesh m = as_part(&b);
    print_pose p;
    assert_int_equal(orient_choose(&p, &m, LAYER, 0), SW_OK);
    sw_test_near(p.down[0], bz / c, REL, "wedge: the hypotenuse's normal, x");
    sw_test_near(p.down[2], a / c, REL, "wedge: the hypotenuse's normal, z");
    sw_test_near(p.s.first_layer_mm2, w * c * (1 - 0.5 * LAYER / hc), REL, "wedge: first layer");
    sw_test_near(p.s.overhang_mm2, 0, REL, "wedge: no overhang");
    sw_test_near(p.s.height_mm, hc, REL, "wedge: height, the altitude");
    check_placed(&m, &p, 0.5 * a * bz * w);
    sw_part_mesh_free(&m);
}

static void test_slender_and_tall_poses_avoided(void **state)
{
    (void)state;
    /* a 10 x 10 x 100 bar: standing has the least overhang (none, like
     * lying) but is 10 times taller than wide; it lies.  A printer 50 mm
     * high excludes standing by height alone, too. */
    sw_part_mesh m = box(10, 10, 100);
    print_pose p;
    assert_int_equal(orient_choose(&p, &m, LAYER, 0), SW_OK);
    sw_test_near(p.s.height_mm, 10, REL, "bar lies");
    sw_test_near(p.s.first_layer_mm2, 1000, REL, "bar lies on a long face");
    sw_part_mesh_free(&m);
    /* a cylinder R 10, 25 long stands on its end (its section 314 mm^2,
     * no overhang; lying, ~70 mm^2 and the lower quarter overhangs), but
     * not on a printer 21 mm high: then it lies (20 mm high) */
    frame id = fr(0, 0, 0, X_, Y_);
    m = cylinder(&id, 10, 25, 36, 0.5);
    assert_int_equal(orient_choose(&p, &m, LAYER, 0), SW_OK);
    sw_test_near(p.s.height_mm, 25, REL, "short cylinder stands");
    assert_int_equal(orient_choose(&p, &m, LAYER, 21), SW_OK);
    assert_true(p.s.height_mm <= 21 && p.down[2] == 0);
    sw_part_mesh_free(&m);
}

static void test_default_parts_posed(void **state)
{
    (void)state;
    /* the default design's shell as built stands axis-vertical on its lug
     * tips: the pose chosen has more first layer and less overhang than
     * that; the tail anchor stands on its plate (its frame's -z) */
    sw_design d;
    sw_design_default(&d);
    pgeo p;
    assert_int_equal(geo_derive(&p, &d, 0), SW_OK);
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    sw_part_mesh m;
    assert_int_equal(build_checked(&p, SW_PART_SHELL, &o, 0, &m, NULL), SW_OK);
    print_stats built;
    orient_measure(&built, &m, LAYER);
    print_pose best;
    assert_int_equal(orient_choose(&best, &m, LAYER, 210), SW_OK);
    assert_true(best.s.first_layer_mm2 > 4 * built.first_layer_mm2);
    assert_true(best.s.overhang_mm2 < 0.5 * built.overhang_mm2);
    sw_part_mesh_free(&m);
    assert_int_equal(build_checked(&p, SW_PART_TAIL_ANCHOR, &o, 0, &m, NULL), SW_OK);
    assert_int_equal(orient_choose(&best, &m, LAYER, 210), SW_OK);
    assert_true(best.down[2] == -1.0 && best.face);
    sw_part_mesh_free(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_box),
        cmocka_unit_test(test_tube_standing),
        cmocka_unit_test(test_cylinder_on_its_end),
        cmocka_unit_test(test_cylinder_on_its_side),
        cmocka_unit_test(test_leaning_prism),
        cmocka_unit_test(test_pose_of_a_box),
        cmocka_unit_test(test_pose_of_an_l_shape),
        cmocka_unit_test(test_pose_of_a_wedge),
        cmocka_unit_test(test_slender_and_tall_poses_avoided),
        cmocka_unit_test(test_default_parts_posed),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
