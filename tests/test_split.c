/* Tests of the printer check and the split rod (issue 15; src/parts/
 * geometry.c geo_printer, build.c build_rod_segment, export.c).
 *
 * The references are independent of the meshing: the segments of a split
 * rod are the whole rod cut into complements, less two pin holes per joint,
 * so their volumes add up to the whole rod's less the holes', and a pin
 * hole's volume in the rod is that of two crossing cylinders (radii a < b,
 * axes perpendicular and meeting), 8 int_0^a sqrt(a^2 - x^2) sqrt(b^2 - x^2)
 * dx, here by Simpson's rule; whether a rectangle fits a bed turned is
 * found by a finer scan than the library's; the joints' margins are driven
 * across their limits from the design's numbers. */
#define _POSIX_C_SOURCE 200809L

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "sidewind/sidewind.h"
#include "testutil.h"

#define PI 3.14159265358979323846


static char tmpdir[512];

static int group_setup(void **state)
{
    (void)state;
    return sw_test_mkdtemp(tmpdir, sizeof tmpdir, "test_split");
}

static int group_teardown(void **state)
{
    (void)state;
    sw_test_rm_rf(tmpdir);
    return 0;
}

/* The volume common to two solid cylinders of radii a <= b whose axes cross
 * at right angles: 8 int_0^a sqrt(a^2 - x^2) sqrt(b^2 - x^2) dx (x along
 * the common normal; the section at x is a 2 sqrt(a^2-x^2) by
 * 2 sqrt(b^2-x^2) rectangle), Simpson on 20000 intervals after x = a sin t
 * (a smooth integrand): far below the mesh's errors. */
static double crossing_cylinders(double a, double b)
{
    const int n = 20000;
    double acc = 0;
    for (int i = 0; i <= n; i++) {
        double t = 0.5 * PI * i / n, x = a * sin(t);
        double f = a * cos(t) * sqrt(a * a - x * x) * sqrt(b * b - x * x);
        acc += f * (i == 0 || i == n ? 1 : i % 2 ? 4 : 2);
    }
    return 8 * acc * (0.5 * PI / n) / 3;
}

/* The most room a w x h rectangle leaves on a bx x by bed at any turn
 * (0.01 deg steps, finer than the library's 0.25 deg). */
static double rect_room(double w, double h, double bx, double by)
{
    double best = -INFINITY;
    for (int i = 0; i <= 9000; i++) {
        double a = i * 0.01 * PI / 180, c = cos(a), s = sin(a);
        best = fmax(best, fmin(bx - (w * c + h * s), by - (w * s + h * c)));
    }
    return best;
}

static double margin(const sw_design *d, const char *name, int *failed_here)
{
    sw_parts_margin m[SW_PARTS_MAX_MARGINS];
    size_t n;
    int failed;
    assert_int_equal(sw_parts_margins(d, m, SW_PARTS_MAX_MARGINS, &n, &failed), SW_OK);
    for (size_t i = 0; i < n; i++)
        if (!strcmp(m[i].name, name)) {
            if (failed_here) *failed_here = failed == (int)i;
            return m[i].value;
        }
    fail_msg("no margin %s", name);
    return NAN;
}

/* A part's bounding box sizes, ascending. */
static void sorted_size(double s[3], const sw_part_info *p)
{
    for (int k = 0; k < 3; k++) s[k] = p->bbox_max_mm[k] - p->bbox_min_mm[k];
    for (int i = 0; i < 3; i++)
        for (int j = i + 1; j < 3; j++)
            if (s[j] < s[i]) {
                double t = s[i];
                s[i] = s[j], s[j] = t;
            }
}

/* The paper's rod (331 mm) on a 250 x 210 bed: split in two, each segment
 * fits the bed as written, and the segments' volumes add up to the whole
 * rod's less the joint's two pin holes. */
static void test_split_volumes(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.bed_mm[0] = 250, o.bed_mm[1] = 210;
    static sw_export_result r;
    char dir[600];
    snprintf(dir, sizeof dir, "%s/split", tmpdir);
    if (sw_parts_export(&r, &d, dir, &o)) fail_msg("%s", sw_errmsg());
    const sw_rod_split *sp = &r.rod_split;
    assert_int_equal(sp->segments, 2);
    CHECK_CLOSE(r.bed_mm[2], 210, 0, "the design's bed height when --bed gives none");
    sw_part_mesh rod;
    if (sw_part_build(&rod, &d, SW_PART_ROD, &o)) fail_msg("%s", sw_errmsg());
    double lo[3], hi[3];
    sw_part_mesh_bbox(&rod, lo, hi);
    /* one piece fits no turn of the bed: the fewest is two */
    assert_true(rect_room(hi[0] - lo[0], hi[1] - lo[1], 250, 210) < 0);
    double v_rod = sw_part_mesh_volume(&rod), v_seg = 0;
    for (int i = 0; i < sp->segments; i++) {
        const sw_part_info *p = &r.parts[i];
        char name[16];
        snprintf(name, sizeof name, "rod_%d", i + 1);
        assert_string_equal(p->name, name);
        assert_int_equal(p->segment, i + 1);
        assert_true(p->checks.ok);
        assert_int_equal(p->checks.components, 1);
        double sx = p->bbox_max_mm[0] - p->bbox_min_mm[0], sy = p->bbox_max_mm[1] - p->bbox_min_mm[1],
               sz = p->bbox_max_mm[2] - p->bbox_min_mm[2];
        /* written as it fits: x <= 250, y <= 210 (or turned: its box fits at some turn), z <= 210 */
        assert_true(((sx <= 250 && sy <= 210) || rect_room(sx, sy, 250, 210) >= 0) && sz <= 210);
        assert_true(p->bed_room_mm >= 0);
        v_seg += p->volume_mm3;
    }
    assert_string_equal(r.parts[sp->segments].name, "shell");
    /* Two pins per joint.  Both the rod and the holes are inscribed
     * tessellations: the hole's polygon (radius a = 1.025 mm, 36 sides at
     * the 10 deg limit) holds (1 - sin(10 deg)/(10 deg)) ~ 0.5 % less area,
     * the rod's circle lies within 0.6 x 0.01 mm inside r = 2 mm (the hole
     * ~0.35 % shorter), and the float coordinates of the files (~1e-5 mm
     * over ~5600 mm^2 of surface) move the volumes by < 0.06 mm^3, 0.25 % of
     * the holes: 1.5 % of the holes' volume bounds the sum. */
    double a = 0.5 * sp->pin_hole_mm, b = 0.5 * d.rod_diameter * 1e3;
    double holes = 2 * (sp->segments - 1) * crossing_cylinders(a, b);
    CHECK_CLOSE(v_rod - v_seg, holes, 0.015 * holes, "whole rod - segments = the pin holes");
    sw_part_mesh_free(&rod);
}

/* A rod that fits the bed is not split (the default bed 250 x 210 with the
 * rod shortened, and the paper's rod on a 400 x 400 bed). */
static void test_fits_not_split(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.bed_mm[0] = 400, o.bed_mm[1] = 400;
    static sw_export_result r;
    char dir[600];
    snprintf(dir, sizeof dir, "%s/whole", tmpdir);
    if (sw_parts_export(&r, &d, dir, &o)) fail_msg("%s", sw_errmsg());
    assert_int_equal(r.rod_split.segments, 1);
    assert_string_equal(r.parts[0].name, "rod");
    assert_int_equal(r.parts[0].segment, 0);
    double sz[3];
    sorted_size(sz, &r.parts[0]);
    assert_true(sz[2] > 250 && sz[2] < 400); /* longer than the default bed, shorter than this one */
    /* its room on the bed: at least its bounding rectangle's (which holds
     * its footprint; the library turns it in 0.25 deg steps, so up to
     * (331 + 32) mm x 0.125 deg = 0.8 mm less), and the height's */
    double height = r.parts[0].bbox_max_mm[2] - r.parts[0].bbox_min_mm[2];
    double rect = rect_room(r.parts[0].bbox_max_mm[0] - r.parts[0].bbox_min_mm[0],
                            r.parts[0].bbox_max_mm[1] - r.parts[0].bbox_min_mm[1], 400, 400);
    assert_true(r.parts[0].bed_room_mm >= fmin(rect - 0.8, 210 - height));
    assert_true(r.parts[0].bed_room_mm <= 210 - height + 1e-9);
    /* a rod of 240 mm arc length (208 mm along the axis + hub + journal) on the design's bed */
    assert_int_equal(sw_design_set(&d, "rod.length_mm", 240), SW_OK);
    sw_part_mesh rod;
    if (sw_part_build(&rod, &d, SW_PART_ROD, NULL)) fail_msg("%s", sw_errmsg());
    double lo[3], hi[3];
    sw_part_mesh_bbox(&rod, lo, hi); /* in the rod's frame: its axis x, lying on z = 0 */
    assert_true(hi[0] - lo[0] < 250);
    assert_true(isinf(margin(&d, "rod.joint_pin_wall", NULL))); /* not split: the joints' rules do not apply */
    /* the margin's closed form (hub + helix + journal by 2 (A + r)) against the mesh's box: the most
     * room is at a turn (both directions equal), which the library finds in 0.25 deg steps, this test
     * in 0.01 deg: the library's may be less by (236 + 23) mm x 0.125 deg = 0.57 mm, not more (but
     * for the chord tolerance, 0.01 mm) */
    double room = margin(&d, "printer.rod_fit", NULL);
    double want = fmin(rect_room(hi[0] - lo[0], hi[1] - lo[1], 250, 210), 210 - (hi[2] - lo[2]));
    if (!(room <= want + 0.01 && room >= want - 0.57))
        fail_msg("printer.rod_fit %.6g mm, the mesh's box leaves %.6g mm", room, want);
    sw_part_mesh_free(&rod);
}

/* Parts larger than the bed and not split are refused, naming the margin. */
static void test_too_large(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.bed_mm[0] = 39, o.bed_mm[1] = 300;
    static sw_export_result r;
    char dir[600];
    snprintf(dir, sizeof dir, "%s/small", tmpdir);
    assert_int_equal(sw_parts_export(&r, &d, dir, &o), SW_ERR_RANGE);
    assert_non_null(strstr(sw_errmsg(), "printer.shell_fit"));
    /* the shell (40 mm across) on the limit's two sides */
    int f;
    assert_int_equal(sw_design_set(&d, "printer.bed_y_mm", 40.01), SW_OK);
    CHECK_CLOSE(margin(&d, "printer.shell_fit", &f), 0.01, 1e-9, "40.01 mm bed - 40 mm shell");
    assert_false(f);
    assert_int_equal(sw_design_set(&d, "printer.bed_y_mm", 39.99), SW_OK);
    CHECK_CLOSE(margin(&d, "printer.shell_fit", &f), -0.01, 1e-9, "39.99 mm bed - 40 mm shell");
    assert_true(f);
    /* too low a printer for the anchors */
    sw_design_default(&d);
    o.bed_mm[0] = 250, o.bed_mm[1] = 210, o.bed_mm[2] = 25;
    assert_int_equal(sw_parts_export(&r, &d, dir, &o), SW_ERR_RANGE);
    assert_non_null(strstr(sw_errmsg(), "printer.anchor_fit"));
    struct stat st;
    snprintf(dir, sizeof dir, "%s/small/parts.json", tmpdir);
    assert_int_not_equal(stat(dir, &st), 0); /* nothing written as if it were complete */
}

/* The joints' rules across their limits: the wall beside the pin hole
 * (rod radius - hole radius - two nozzle widths), and the torque (the
 * margin is the rod diameter less the one the joint needs, which grows as
 * the cube root of the torque: zero at the joint's capacity). */
static void test_joint_margins(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d); /* split on the design's 250 x 210 bed */
    double hole = 0.5 * (1.75 + 0.3);
    for (int side = -1; side <= 1; side += 2) {
        double nozzle = 0.5 * (2.0 - hole) - side * 0.01; /* the wall's limit +- 0.01 mm */
        assert_int_equal(sw_design_set(&d, "printer.nozzle_mm", nozzle), SW_OK);
        int f;
        double m = margin(&d, "rod.joint_pin_wall", &f);
        CHECK_CLOSE(m, 2.0 - hole - 2 * nozzle, 1e-9, "rod.joint_pin_wall");
        assert_true(side > 0 ? m > 0 && !f : m < 0 && f);
    }
    sw_design_default(&d);
    double cap;
    {
        static sw_export_result r;
        sw_parts_options o = SW_PARTS_OPTIONS_INIT;
        char dir[600];
        snprintf(dir, sizeof dir, "%s/torque", tmpdir);
        if (sw_parts_export(&r, &d, dir, &o)) fail_msg("%s", sw_errmsg());
        cap = r.rod_split.joint_capacity_Nm;
        assert_true(r.rod_split.torque_assumed);
        CHECK_CLOSE(r.rod_split.torque_Nm, SW_ROD_JOINT_TORQUE_NM, 0, "the assumed torque");
        /* the whole rod's section: 4x the half disc's bending modulus and more in torsion */
        assert_true(r.rod_split.rod_capacity_Nm > 4 * cap);
    }
    CHECK_CLOSE(margin(&d, "rod.joint_torque", NULL), 4.0 * (1 - cbrt(SW_ROD_JOINT_TORQUE_NM / cap)), 1e-9,
                "the assumed torque's margin");
    /* with a torque line the joint carries the line's torque at the design's
     * speed, T_s (1 - n / n0): a stall torque that puts it 5 % either side
     * of the joint's capacity */
    double n;
    assert_int_equal(sw_design_get(&d, "motor.speed_rps", &n), SW_OK);
    for (int side = -1; side <= 1; side += 2) {
        double T = cap * (1 + side * 0.05);
        assert_int_equal(sw_design_set(&d, "motor.stall_torque_Nm", T / (1 - n / 3)), SW_OK);
        assert_int_equal(sw_design_set(&d, "motor.no_load_rps", 3), SW_OK);
        int f;
        double m = margin(&d, "rod.joint_torque", &f);
        CHECK_CLOSE(m, 4.0 * (1 - cbrt(T / cap)), 1e-9, "rod.joint_torque at the line's torque");
        assert_true(side < 0 ? m > 0 && !f : m < 0 && f);
    }
    /* a motor whose stall torque the joints cannot carry: the export is refused, naming the margin */
    static sw_export_result r;
    char dir[600];
    snprintf(dir, sizeof dir, "%s/strong_motor", tmpdir);
    assert_int_equal(sw_design_set(&d, "motor.stall_torque_Nm", 0.4), SW_OK);
    assert_int_equal(sw_parts_export(&r, &d, dir, NULL), SW_ERR_RANGE);
    assert_non_null(strstr(sw_errmsg(), "[margin rod.joint_torque = -"));
    assert_non_null(strstr(sw_errmsg(), "motor.stall_torque_Nm"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_split_volumes),
        cmocka_unit_test(test_fits_not_split),
        cmocka_unit_test(test_too_large),
        cmocka_unit_test(test_joint_margins),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
