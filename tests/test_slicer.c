/* The slicer settings (src/parts/slicer.c, issue 15): the first layer's
 * outline of closed-form solids (an n-gon cylinder on its end, a tube, two
 * separate cylinders, a box) against their exact areas and outer
 * perimeters; the brim's estimate against Steiner's formula for a convex
 * polygon (the area a disc of radius w swept around it adds: P w + pi w^2,
 * exact), the brim rule against the width solved in closed form from that
 * quadratic; and the settings file as written (its keys, no temporary left).
 *
 * The solids are polyhedra, so areas and perimeters are exact in closed
 * form; 1e-9 relative leaves room for the roundoff of a few hundred double
 * operations on coordinates of tens of mm (below 1e-12 relative). */
#define _POSIX_C_SOURCE 200809L
#include <dirent.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <cmocka.h>

#include "parts/slicer.h"
#include "sidewind/sidewind.h"
#include "testutil.h"

#define LAYER 0.2 /* mm: the first layer is the section at 0.1 mm */
#define REL 1e-9

static sw_part_mesh as_part(mb *b)
{
    assert_false(b->oom);
    sw_part_mesh m = {b->nv, b->nt, b->v, b->t};
    memset(b, 0, sizeof *b);
    return m;
}

/* Standing n-gon tubes (ri = 0: solid cylinders) of outer radius ro, 20 mm tall, centred at (x, 0). */
static void add_tube(mb *b, double x, double ri, double ro, int n)
{
    frame f = fr(x, 0, 0, X_, Y_);
    assert_int_equal(prim_tube(b, ri, ro, 0, 20, n, 0.25, &f, "tube"), SW_OK);
}

static double ngon_area(double R, int n) { return 0.5 * n * R * R * sin(2 * SW_PI / n); }
static double ngon_perimeter(double R, int n) { return 2 * n * R * sin(SW_PI / n); }

static void outline(slicer_outline *o, const sw_part_mesh *m)
{
    assert_int_equal(slicer_outline_at(o, m, 0.5 * LAYER), SW_OK);
    assert_int_equal(o->open_chains, 0); /* a closed mesh's section closes */
}

static void test_cylinder_outline_and_brim(void **state)
{
    (void)state;
    int n = 48;
    double R = 2; /* 12.5 mm^2 on the bed: a brim */
    mb b = {0};
    add_tube(&b, 0, 0, R, n);
    sw_part_mesh m = as_part(&b);
    slicer_outline o;
    outline(&o, &m);
    sw_test_near(o.area_mm2, ngon_area(R, n), REL, "cylinder: first layer");
    sw_test_near(o.outer_perimeter_mm, ngon_perimeter(R, n), REL, "cylinder: outer perimeter");
    assert_int_equal(o.outer_loops, 1);
    /* Steiner: the brim of a convex polygon adds P w + pi w^2 */
    for (double w = 1; w <= 10; w += 1.5)
        sw_test_near(slicer_brim_area_mm2(&o, w), ngon_perimeter(R, n) * w + SW_PI * w * w, REL, "cylinder: brim area");
    /* the rule: the least whole mm >= 3 with A + c (P w + pi w^2) >= 100, c = the credit; the
     * root of c pi w^2 + c P w + (A - 100) = 0 here 4.4 mm, so 5 */
    double A = ngon_area(R, n), P = ngon_perimeter(R, n), c = SLICER_BRIM_CREDIT;
    double root = (-c * P + sqrt(c * c * P * P - 4 * c * SW_PI * (A - SLICER_FIRST_LAYER_MM2))) / (2 * c * SW_PI);
    assert_true(root > SLICER_BRIM_MIN_MM && root < SLICER_BRIM_MAX_MM - 1);
    sw_test_near(slicer_brim_mm(&o), ceil(root), 0, "cylinder: brim width");
    sw_part_mesh_free(&m);
}

static void test_small_and_large_first_layers(void **state)
{
    (void)state;
    /* R = 4.5 mm (64 mm^2): 2 mm would do, so the least brim, 3 mm */
    mb b = {0};
    add_tube(&b, 0, 0, 4.5, 64);
    sw_part_mesh m = as_part(&b);
    slicer_outline o;
    outline(&o, &m);
    double A = ngon_area(4.5, 64), P = ngon_perimeter(4.5, 64), c = SLICER_BRIM_CREDIT;
    assert_true(A < SLICER_FIRST_LAYER_MM2 && A + c * (P * 2 + SW_PI * 4) >= SLICER_FIRST_LAYER_MM2);
    sw_test_near(slicer_brim_mm(&o), SLICER_BRIM_MIN_MM, 0, "R 4.5 mm: the least brim");
    sw_part_mesh_free(&m);
    /* R = 6 mm (113 mm^2 as an n-gon of 64): no brim */
    add_tube(&b, 0, 0, 6, 64);
    m = as_part(&b);
    outline(&o, &m);
    assert_true(o.area_mm2 >= SLICER_FIRST_LAYER_MM2);
    sw_test_near(slicer_brim_mm(&o), 0, 0, "R 6 mm: no brim");
    sw_part_mesh_free(&m);
}

static void test_tube_and_two_cylinders(void **state)
{
    (void)state;
    /* a tube: the hole's loop is clockwise, no outer loop; the outer perimeter is the outer n-gon's */
    int n = 40;
    mb b = {0};
    add_tube(&b, 0, 3, 5, n);
    sw_part_mesh m = as_part(&b);
    slicer_outline o;
    outline(&o, &m);
    sw_test_near(o.area_mm2, ngon_area(5, n) - ngon_area(3, n), REL, "tube: first layer");
    sw_test_near(o.outer_perimeter_mm, ngon_perimeter(5, n), REL, "tube: outer perimeter");
    assert_int_equal(o.outer_loops, 1);
    sw_test_near(slicer_brim_area_mm2(&o, 3), ngon_perimeter(5, n) * 3 + 9 * SW_PI, REL, "tube: brim area");
    sw_part_mesh_free(&m);
    /* two cylinders 30 mm apart: two outer loops, each with its own pi w^2 */
    add_tube(&b, -15, 0, 2, n);
    add_tube(&b, 15, 0, 3, n);
    m = as_part(&b);
    outline(&o, &m);
    assert_int_equal(o.outer_loops, 2);
    sw_test_near(o.area_mm2, ngon_area(2, n) + ngon_area(3, n), REL, "two cylinders: first layer");
    sw_test_near(o.outer_perimeter_mm, ngon_perimeter(2, n) + ngon_perimeter(3, n), REL, "two cylinders: perimeter");
    sw_test_near(slicer_brim_area_mm2(&o, 4), o.outer_perimeter_mm * 4 + 2 * SW_PI * 16, REL, "two cylinders: brim area");
    sw_part_mesh_free(&m);
}

/* The default design's parts in their print poses (CGAL meshes, welded): every section segment
 * chains into a closed loop, and the loops' area is orient.c's section of the mesh as rounded (the
 * same segments, summed unchained: 1e-9 relative); the shell gets a brim, the tail anchor on its plate none. */
static void test_default_parts(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    pgeo p;
    assert_int_equal(geo_derive(&p, &d, 0), SW_OK);
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    const sw_part_kind kinds[2] = {SW_PART_SHELL, SW_PART_TAIL_ANCHOR};
    for (int k = 0; k < 2; k++) {
        sw_part_mesh m;
        assert_int_equal(build_checked(&p, kinds[k], &o, 0, &m, NULL), SW_OK);
        print_pose pose;
        assert_int_equal(orient_choose(&pose, &m, LAYER, 210), SW_OK);
        orient_apply(&m, &pose);
        slicer_outline ol;
        outline(&ol, &m);
        double lo[3], hi[3];
        sw_part_mesh_bbox(&m, lo, hi);
        sw_test_near(ol.area_mm2, orient_section_mm2(&m, lo[2] + 0.5 * LAYER), REL, "default part: outline = orient's section");
        assert_true(ol.outer_loops >= 1 && ol.outer_perimeter_mm > 0);
        slicer_settings st;
        assert_int_equal(slicer_settings_for(&st, &m, &pose.s, &p, LAYER), SW_OK);
        if (kinds[k] == SW_PART_SHELL) assert_true(st.brim_mm >= SLICER_BRIM_MIN_MM && st.supports);
        else sw_test_near(st.brim_mm, 0, 0, "tail anchor: no brim");
        sw_test_near(st.nozzle_mm, d.nozzle * 1e3, REL, "nozzle from the design's printer");
        sw_part_mesh_free(&m);
    }
}

/* The file: the printer's values under PrusaSlicer's key names, supports and brim as asked. */
static void test_settings_file(void **state)
{
    (void)state;
    char dir[] = "/tmp/sw_test_slicer_XXXXXX";
    assert_non_null(mkdtemp(dir));
    slicer_settings s = {.layer_mm = 0.15, .nozzle_mm = 0.6, .bed_mm = {250, 210, 200}, .supports = 1,
                         .brim_mm = 4, .first_layer_mm2 = 40, .brim_estimate_mm2 = 120};
    sw__out_set *set;
    assert_int_equal(sw__out_set_new(&set), SW_OK);
    assert_int_equal(slicer_write_ini(&s, dir, "shell", "shell.3mf", "a label", set), SW_OK);
    s.supports = 0, s.brim_mm = 0;
    assert_int_equal(slicer_write_ini(&s, dir, "anchor", "anchor.stl", "a label", set), SW_OK);
    assert_int_equal(sw__out_set_publish(set), SW_OK);
    sw__out_set_free(set);
    char path[512], text[4096];
    const char *want[2][8] = {
        {"layer_height = 0.15\n", "first_layer_height = 0.15\n", "nozzle_diameter = 0.6\n",
         "bed_shape = 0x0,250x0,250x210,0x210\n", "max_print_height = 200\n", "support_material = 1\n",
         "support_material_threshold = 45\n", "brim_width = 4\n"},
        {"layer_height = 0.15\n", "nozzle_diameter = 0.6\n", "support_material = 0\n", "brim_width = 0\n", NULL}};
    const char *names[2] = {"shell", "anchor"};
    for (int k = 0; k < 2; k++) {
        snprintf(path, sizeof path, "%s/%s.ini", dir, names[k]);
        FILE *f = fopen(path, "r");
        assert_non_null(f);
        size_t n = fread(text, 1, sizeof text - 1, f);
        fclose(f);
        text[n] = 0;
        assert_true(strncmp(text, "# a label\n", 10) == 0);
        if (!strstr(text, k ? "--export-gcode anchor.stl\n" : "--export-gcode shell.3mf\n"))
            fail_msg("%s.ini does not name its mesh file:\n%s", names[k], text);
        for (int i = 0; i < 8 && want[k][i]; i++)
            if (!strstr(text, want[k][i])) fail_msg("%s.ini lacks '%s':\n%s", names[k], want[k][i], text);
        if (k == 1) assert_null(strstr(text, "support_material_auto"));
        remove(path);
    }
    DIR *dd = opendir(dir);
    struct dirent *e;
    int left = 0;
    while ((e = readdir(dd)))
        left += strcmp(e->d_name, ".") && strcmp(e->d_name, ".."); /* both files were removed: anything is left over */
    closedir(dd);
    assert_int_equal(left, 0); /* no temporary left behind */
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cylinder_outline_and_brim),
        cmocka_unit_test(test_small_and_large_first_layers),
        cmocka_unit_test(test_tube_and_two_cylinders),
        cmocka_unit_test(test_default_parts),
        cmocka_unit_test(test_settings_file),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
