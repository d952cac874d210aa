/* Tests of the printable parts (src/parts/, src/parts/cgal/parts_cgal.cpp).
 *
 * Reference values come from routes independent of the meshing: the
 * backbone's curvature sampled from SPEC §2's formula, pi r^2 L for the swept
 * rod with the bound of an inscribed tessellation (the facets lie inside the
 * surface, within the chord tolerance: 0 <= V_exact - V_mesh <= tolerance x
 * area), the design's own dimensions for bounding boxes, and the paper's
 * printed parts (SW_REFERENCE_DIR).  Every file is read back through assimp
 * (STL through sw_mesh_load_stl) and checked again with CGAL. */
#define _POSIX_C_SOURCE 200809L

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <signal.h>
#include <time.h>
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
    return sw_test_mkdtemp(tmpdir, sizeof tmpdir, "test_parts");
}

static int group_teardown(void **state)
{
    (void)state;
    sw_test_rm_rf(tmpdir);
    return 0;
}

static const char *tpath(const char *name)
{
    static char buf[4][1024];
    static int k;
    char *b = buf[k++ & 3];
    snprintf(b, sizeof buf[0], "%s/%s", tmpdir, name);
    return b;
}

/* names in a folder (not . and ..), counted; also how many hold ".tmp-" */
static int count_files(const char *dir, int *temps)
{
    int n = 0;
    if (temps) *temps = 0;
    DIR *d = opendir(dir);
    struct dirent *e;
    while (d && (e = readdir(d))) {
        if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
        n++;
        if (temps && strstr(e->d_name, ".tmp-")) ++*temps;
    }
    if (d) closedir(d);
    return n;
}

static void check_ok(const sw_part_mesh *m, const char *what)
{
    sw_mesh_checks c;
    assert_int_equal(sw_part_mesh_check(&c, m), SW_OK);
    if (!c.ok)
        fail_msg("%s: manifold %d closed %d self-intersecting %d degenerate %d outward %d volume %g", what,
                 c.manifold, c.closed, c.self_intersecting, c.degenerate_faces, c.outward, c.volume_mm3);
    assert_int_equal(c.components, 1);
    CHECK_CLOSE(c.volume_mm3, sw_part_mesh_volume(m), 1e-9 * c.volume_mm3, "CGAL volume vs signed volume");
}

/* ------------------------------------------------------------------ */

/* The dimensions the issue names, from the design; the bend the wave
 * needs, from the backbone's curvature sampled independently (SPEC §2). */
static void test_geometry_default(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    sw_part_geometry g;
    assert_int_equal(sw_parts_geometry(&g, &d), SW_OK);
    double A = 350 * cos(60 * PI / 180) / (2 * PI * 2), rod = 4, c = 0.3;
    CHECK_CLOSE(g.helix_radius_mm, A, 1e-9, "A");
    CHECK_CLOSE(g.slot_long_mm, 2 * A + rod + c, 1e-9, "slot long side = helix diameter + rod + clearance");
    CHECK_CLOSE(g.slot_narrow_mm, rod + c, 1e-9, "slot narrow side = rod + clearance");
    CHECK_CLOSE(g.pin_hole_mm, 3 + c, 1e-9, "pin hole = pin + clearance");
    assert_int_equal(g.shell_count, 23);
    CHECK_CLOSE(g.pitch_mm, 14, 1e-12, "pitch");
    CHECK_CLOSE(g.shell_print_length_mm, 14 + 2 * g.lug_radius_mm, 1e-12, "printed length");
    /* backbone y = A cos(k s), x = s sin(alpha): curvature sampled */
    double k = 2 * PI * 2 / 350, sa = sin(60 * PI / 180), kmax = 0;
    for (int i = 0; i <= 20000; i++) {
        double s = 350.0 * i / 20000, y1 = -A * k * sin(k * s), y2 = -A * k * k * cos(k * s);
        double kap = fabs(sa * y2) / pow(sa * sa + y1 * y1, 1.5);
        if (kap > kmax) kmax = kap;
    }
    CHECK_CLOSE(g.max_curvature_per_mm, kmax, 1e-9 * kmax, "largest backbone curvature");
    CHECK_CLOSE(g.bend_needed_deg, 2 * asin(14 * kmax / 2) * 180 / PI, 1e-6, "bend needed over one pitch");
    /* V-faces standing q_s = (pitch - side length)/2 off the pin axis at the
     * sides (R = D/2): neighbours touch at 2 atan(q_s / R) */
    CHECK_CLOSE(g.bend_faces_deg, 2 * atan(6.0 / 20.0) * 180 / PI, 1e-3, "rings touch");
    assert_true(g.bend_allowed_deg >= g.bend_needed_deg);
    assert_true(g.bend_allowed_deg <= g.bend_faces_deg + 1e-12);
    CHECK_CLOSE(g.end_tilt_deg, 30, 1e-9, "end tilt 90 - alpha");
    assert_true(g.end_bend_allowed_deg >= g.end_tilt_deg);
    /* holes 7.5 deg apart are too close for one row: rows alternate */
    assert_int_equal(g.hole_rows, 2);
    for (int i = 0; i < 5; i++) assert_int_equal(g.hole_row[i], i & 1);
}

/* The bare helix: pi r^2 L within the inscribed tessellation's bound,
 * converging with the tolerance. */
static void test_rod_volume(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    double r = 2, L = 350, exact = PI * r * r * L, area = 2 * PI * r * L;
    double err[2];
    double tol[2] = {0.01, 0.0025};
    for (int i = 0; i < 2; i++) {
        sw_parts_options o = SW_PARTS_OPTIONS_INIT;
        o.rod_ends = 0;
        o.tolerance_mm = tol[i];
        o.angle_deg = 45; /* the chord tolerance rules */
        sw_part_mesh m;
        assert_int_equal(sw_part_build(&m, &d, SW_PART_ROD, &o), SW_OK);
        check_ok(&m, "bare rod");
        double v = sw_part_mesh_volume(&m);
        err[i] = exact - v;
        if (!(err[i] >= 0 && err[i] <= tol[i] * area))
            fail_msg("rod volume %.6f vs pi r^2 L = %.6f: deficit %.4g outside [0, tolerance x area = %.4g]", v,
                     exact, err[i], tol[i] * area);
        /* an inscribed polygon's mean depth is at least a third of its sagitta */
        assert_true(err[i] >= 0.2 * tol[i] * 0.6 * area);
        sw_part_mesh_free(&m);
    }
    assert_true(err[1] < 0.5 * err[0]);
}

/* The rod's projection along its axis: an annulus of mid radius A, width
 * the rod's diameter; from the file written and read back. */
static void test_rod_projection(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    double A = 350 * cos(60 * PI / 180) / (2 * PI * 2), r = 2, tol = 0.01;
    for (int ends = 0; ends < 2; ends++) {
        sw_parts_options o = SW_PARTS_OPTIONS_INIT;
        o.rod_ends = ends;
        sw_part_mesh m, back;
        assert_int_equal(sw_part_build(&m, &d, SW_PART_ROD, &o), SW_OK);
        const char *f = tpath(ends ? "rod_ends.stl" : "rod_bare.stl");
        assert_int_equal(sw_part_mesh_write(&m, f, SW_FORMAT_STLB), SW_OK);
        assert_int_equal(sw_part_mesh_read(&back, f), SW_OK);
        assert_int_equal(back.n_tri, m.n_tri);
        check_ok(&back, "rod read back");
        double lo[3], hi[3];
        sw_part_mesh_bbox(&back, lo, hi);
        CHECK_CLOSE(hi[1] - lo[1], 2 * (A + r), 2 * tol, "rod width across (y)");
        CHECK_CLOSE(hi[2] - lo[2], 2 * (A + r), 2 * tol, "rod height (z)");
        CHECK_CLOSE(lo[2], 0, 1e-6, "the rod lies on the bed");
        double yc = 0.5 * (lo[1] + hi[1]), zc = 0.5 * (lo[2] + hi[2]);
        /* helix vertices: away from the ends' spokes, hub and journal */
        double xlo = lo[0] + (ends ? 0.25 : 0.05) * (hi[0] - lo[0]), xhi = hi[0] - (ends ? 0.25 : 0.05) * (hi[0] - lo[0]);
        double rmin = 1e9, rmax = 0;
        for (size_t i = 0; i < back.n_vert; i++) {
            const double *p = back.xyz_mm + 3 * i;
            if (p[0] < xlo || p[0] > xhi) continue;
            double rr = hypot(p[1] - yc, p[2] - zc);
            rmin = fmin(rmin, rr);
            rmax = fmax(rmax, rr);
        }
        CHECK_CLOSE(rmax, A + r, tol, "outer radius of the projection");
        CHECK_CLOSE(rmin, A - r, tol, "inner radius of the projection");
        CHECK_CLOSE(0.5 * (rmin + rmax), A, tol, "the projection's mid radius is the amplitude A");
        if (ends) {
            /* rod = hub + helix + journal along x */
            sw_part_geometry g;
            assert_int_equal(sw_parts_geometry(&g, &d), SW_OK);
            CHECK_CLOSE(hi[0] - lo[0], g.hub_length_mm + g.helix_axial_mm + g.journal_length_mm, 0.05, "rod length");
        }
        sw_part_mesh_free(&m);
        sw_part_mesh_free(&back);
    }
}

/* Every part: a printable mesh; the shell's box is D x D x its length;
 * the anchors' feet are the force model's. */
static void test_parts_default(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    sw_part_geometry g;
    assert_int_equal(sw_parts_geometry(&g, &d), SW_OK);
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    for (int k = 0; k < SW_PART_KINDS; k++) {
        sw_part_mesh m;
        assert_int_equal(sw_part_build(&m, &d, (sw_part_kind)k, &o), SW_OK);
        check_ok(&m, sw_part_kind_str((sw_part_kind)k));
        double lo[3], hi[3];
        sw_part_mesh_bbox(&m, lo, hi);
        CHECK_CLOSE(lo[2], 0, 1e-9, "every part stands on z = 0");
        if (k == SW_PART_SHELL) {
            CHECK_CLOSE(hi[0] - lo[0], 40, 1e-4, "shell across x = D");
            CHECK_CLOSE(hi[1] - lo[1], 40, 1e-4, "shell across y = D");
            CHECK_CLOSE(hi[2] - lo[2], g.shell_print_length_mm, 2 * o.tolerance_mm, "shell length");
            CHECK_CLOSE(g.shell_print_length_mm, 14 + 2 * g.lug_radius_mm, 1e-12, "pitch + lug ends");
            /* the ring at its sides (x = +-R, y = 0): shell.side_length_mm long */
            double zl = 1e9, zh = -1e9;
            for (size_t i = 0; i < m.n_vert; i++) {
                const double *p = m.xyz_mm + 3 * i;
                if (fabs(fabs(p[0]) - 20) < 1e-3 && fabs(p[1]) < 1e-3) {
                    zl = fmin(zl, p[2]);
                    zh = fmax(zh, p[2]);
                }
            }
            CHECK_CLOSE(zh - zl, 2.0, 1e-4, "ring length at the sides");
        } else if (k != SW_PART_ROD) {
            CHECK_CLOSE(hi[0] - lo[0], 50, 1e-4, "foot width");
            CHECK_CLOSE(lo[1], -25, 1e-4, "foot lower edge below the axis");
            /* below the ring only the foot: a 5 mm plate from z = 0 */
            for (size_t i = 0; i < m.n_vert; i++) {
                const double *p = m.xyz_mm + 3 * i;
                if (p[1] < -g.anchor_radius_mm - 0.01 && !(p[2] == 0 || fabs(p[2] - 5) < 1e-5))
                    fail_msg("anchor vertex below the ring off the foot's faces: z = %g", p[2]);
            }
        }
        sw_part_mesh_free(&m);
    }
}

/* Every format: written, read back (assimp), the same triangles, the same
 * volume, and the CGAL checks pass again. */
static void test_formats_roundtrip(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    static const char *const names[] = {"stlb", "stl", "3mf", "obj", "ply"};
    for (int k = 0; k < SW_PART_KINDS; k++) {
        sw_parts_options o = SW_PARTS_OPTIONS_INIT;
        sw_part_mesh m;
        assert_int_equal(sw_part_build(&m, &d, (sw_part_kind)k, &o), SW_OK);
        for (int f = 0; f < SW_FORMATS; f++) {
            if (k != SW_PART_SHELL && f != SW_FORMAT_STLB && f != SW_FORMAT_3MF) continue; /* time */
            sw_part_format pf;
            assert_int_equal(sw_part_format_from_str(names[f], &pf), SW_OK);
            assert_int_equal((int)pf, f);
            char name[64];
            snprintf(name, sizeof name, "%s_%s%s", sw_part_kind_str((sw_part_kind)k), names[f], sw_part_format_ext(pf));
            const char *path = tpath(name);
            assert_int_equal(sw_part_mesh_write(&m, path, pf), SW_OK);
            sw_part_mesh back;
            if (sw_part_mesh_read(&back, path)) fail_msg("%s: %s", name, sw_errmsg());
            assert_int_equal(back.n_tri, m.n_tri);
            assert_int_equal(back.n_vert, m.n_vert);
            CHECK_CLOSE(sw_part_mesh_volume(&back), sw_part_mesh_volume(&m), 1e-9 * sw_part_mesh_volume(&m), name);
            check_ok(&back, name);
            sw_part_mesh_free(&back);
        }
        sw_part_mesh_free(&m);
    }
    sw_part_format pf;
    assert_int_equal(sw_part_format_from_str("step", &pf), SW_ERR_INVALID);
    assert_non_null(strstr(sw_errmsg(), "stlb, stl, 3mf, obj or ply"));
}

static void expect_range(const sw_design *d, const char *part1, const char *part2)
{
    sw_part_geometry g;
    int st = sw_parts_geometry(&g, d);
    if (st == SW_OK) fail_msg("design accepted, expected a rejection with '%s'", part1);
    assert_int_equal(st, SW_ERR_RANGE);
    if (!strstr(sw_errmsg(), part1) || (part2 && !strstr(sw_errmsg(), part2)))
        fail_msg("message '%s' lacks '%s' / '%s'", sw_errmsg(), part1, part2 ? part2 : "");
    sw_part_mesh m;
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    assert_int_equal(sw_part_build(&m, d, SW_PART_SHELL, &o), SW_ERR_RANGE);
}

/* Bad designs: rejected with the reason and the numbers. */
static void test_bad_designs(void **state)
{
    (void)state;
    sw_design d;
    /* a rod that fits the shell's inside but not the web's slot */
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "rod.diameter_mm", 6.5), SW_OK);
    assert_int_equal(sw_design_validate(&d), SW_OK);
    expect_range(&d, "thicker than the web allows", "6.50 mm");
    /* negative clearance: out of the key's range; zero: lugs cannot turn */
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "shell.clearance_mm", -0.1), SW_ERR_RANGE);
    assert_non_null(strstr(sw_errmsg(), "shell.clearance_mm"));
    assert_int_equal(sw_design_set(&d, "shell.clearance_mm", 0), SW_OK);
    expect_range(&d, "clearance", NULL);
    /* a helix wider than the shell's inside */
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "shell.wall_mm", 4.5), SW_OK);
    sw_part_geometry g;
    assert_int_equal(sw_parts_geometry(&g, &d), SW_ERR_RANGE);
    assert_non_null(strstr(sw_errmsg(), "does not fit the shells"));
    /* a tighter wave (3.5 coils): the default shells cannot bend as far as
     * it needs */
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "rod.coils", 3.5), SW_OK);
    assert_int_equal(sw_design_validate(&d), SW_OK);
    {
        double a = 60 * PI / 180, kap = cos(a) * (2 * PI * 3.5 / 350) / (sin(a) * sin(a));
        char need[64];
        snprintf(need, sizeof need, "%.2f deg between neighbours", 2 * asin(14 * kap / 2) * 180 / PI);
        expect_range(&d, "cannot bend as far as the wave needs", need);
    }
    /* rings too long at the sides leave no room for the lugs */
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "shell.side_length_mm", 7.5), SW_OK);
    expect_range(&d, "shell.side_length_mm = 7.50 leaves no room for the pin lugs", NULL);
    /* lugs thinner than two perimeters */
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "shell.wall_mm", 1.2), SW_OK);
    expect_range(&d, "lug layers", NULL);
    /* a shaft too short to reach into the hub */
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "motor.shaft_length_mm", 4), SW_OK);
    expect_range(&d, "motor.shaft_length_mm", "3 mm");
    /* options */
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.tolerance_mm = 0;
    assert_int_equal(sw_parts_options_validate(&o), SW_ERR_RANGE);
    o.tolerance_mm = 0.01;
    o.bed_mm[0] = 100;
    assert_int_equal(sw_parts_options_validate(&o), SW_ERR_RANGE);
}

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *b = malloc((size_t)n + 1);
    if (b && fread(b, 1, (size_t)n, f) != (size_t)n) {
        free(b);
        b = NULL;
    }
    if (b) b[n] = '\0';
    fclose(f);
    return b;
}

/* A whole export: the four files and the manifest, which matches them;
 * the print plate holds all N shells; the mass adds up. */
static void test_export_manifest(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.bed_mm[0] = o.bed_mm[1] = 220;
    const char *dir = tpath("export/huang2023");
    static sw_export_result r;
    if (sw_parts_export(&r, &d, dir, &o)) fail_msg("%s", sw_errmsg());
    /* the rod in two segments (331 mm fits no turn of a 220 mm bed), shell, head, tail, one plate of 25 places */
    assert_int_equal(r.n_parts, 6);
    assert_int_equal(r.rod_split.segments, 2);
    assert_string_equal(r.parts[2].name, "shell");
    int temps;
    assert_int_equal(count_files(dir, &temps), 12); /* 5 parts, their 5 slicer settings (NAME.ini), the plate, parts.json */
    assert_int_equal(temps, 0);
    char *js = slurp(tpath("export/huang2023/parts.json"));
    assert_non_null(js);
    assert_non_null(strstr(js, "\"shell_count\": 23"));
    assert_non_null(strstr(js, "\"file\": \"shell.stl\", \"format\": \"stlb\", \"count\": 23"));
    assert_non_null(strstr(js, "\"mass_g\":"));
    assert_non_null(strstr(js, "\"bbox_mm\":"));
    assert_non_null(strstr(js, "\"checks_passed\": [\"closed\", \"2-manifold\""));
    double printed = 0;
    for (int i = 0; i < r.n_parts; i++) {
        const sw_part_info *p = &r.parts[i];
        char key[128], path[1200];
        snprintf(key, sizeof key, "\"triangles\": %zu,", p->triangles);
        assert_non_null(strstr(js, key));
        snprintf(path, sizeof path, "%s/%s", dir, p->file);
        sw_part_mesh back;
        assert_int_equal(sw_part_mesh_read(&back, path), SW_OK);
        assert_int_equal(back.n_tri, p->triangles);
        sw_mesh_checks c;
        assert_int_equal(sw_part_mesh_check(&c, &back), SW_OK);
        assert_true(c.ok);
        assert_int_equal(c.components, p->is_plate ? 23 : 1);
        CHECK_CLOSE(c.volume_mm3, p->volume_mm3, 1e-9 * p->volume_mm3, p->name);
        CHECK_CLOSE(p->mass_g, p->volume_mm3 * 1.24e-3, 1e-9, "mass at 1.24 g/cm^3");
        if (!p->is_plate) printed += p->mass_g * p->count;
        else CHECK_CLOSE(p->volume_mm3, 23 * r.parts[2].volume_mm3, 1e-6 * p->volume_mm3, "plate = 23 shells");
        sw_part_mesh_free(&back);
    }
    CHECK_CLOSE(r.printed_mass_g, printed, 1e-9, "printed mass");
    CHECK_CLOSE(r.total_mass_g, printed + 95, 1e-9, "total = printed + motor");
    double kg;
    assert_int_equal(sw_parts_mass(&d, &kg), SW_OK);
    CHECK_CLOSE(kg * 1e3, r.total_mass_g, 0.003 * r.total_mass_g, "sw_parts_mass vs the export");
    free(js);
    /* a second export replaces the files, no temporary left */
    o.bed_mm[0] = o.bed_mm[1] = 0;
    assert_int_equal(sw_parts_export(&r, &d, dir, &o), SW_OK);
    assert_int_equal(count_files(dir, &temps), 12); /* the old plate stays, the manifest lists 5 */
    assert_int_equal(temps, 0);
}

/* Interrupted or failing exports leave no partial file and no manifest. */
static void test_export_interrupted(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    volatile sig_atomic_t stop = 1;
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.cancel = &stop;
    const char *dir = tpath("interrupted");
    static sw_export_result r;
    assert_int_equal(sw_parts_export(&r, &d, dir, &o), SW_ERR_IO);
    assert_string_equal(sw_errmsg(), "interrupted");
    int temps;
    assert_int_equal(count_files(dir, &temps), 0);
    /* a folder that is a file */
    FILE *f = fopen(tpath("not_a_dir"), "w");
    assert_non_null(f);
    fclose(f);
    o.cancel = NULL;
    assert_int_equal(sw_parts_export(&r, &d, tpath("not_a_dir/sub"), &o), SW_ERR_WRITE);
    /* a mesh write into a missing folder: an error, nothing left behind */
    sw_part_mesh m;
    assert_int_equal(sw_part_build(&m, &d, SW_PART_SHELL, &o), SW_OK);
    assert_int_equal(sw_part_mesh_write(&m, tpath("missing/shell.stl"), SW_FORMAT_STLB), SW_ERR_WRITE);
    sw_part_mesh_free(&m);
    /* an export is replaced as a whole or not at all (issue 19): an
     * interrupted one over an old one leaves it, its manifest included */
    const char *dir2 = tpath("again");
    assert_int_equal(sw_parts_export(&r, &d, dir2, &o), SW_OK);
    stop = 1;
    o.cancel = &stop;
    assert_int_equal(sw_parts_export(&r, &d, dir2, &o), SW_ERR_IO);
    struct stat sb;
    assert_int_equal(stat(tpath("again/parts.json"), &sb), 0);
    /* the manifest, the five part files of the first run (the rod in two on the design's 250 x 210 bed) and
     * their slicer settings */
    assert_int_equal(count_files(dir2, &temps), 11);
    assert_int_equal(temps, 0);
}

/* The paper's printed shell (shared/reference): the defaults that claim to
 * come from it do. */
/* The watchdog inside CGAL (issue 19, finding 4): a cancel flag set while
 * a part is being meshed stops the Boolean operation it is in, at its next
 * step (the corefinement's progress callbacks), not when the part is
 * done.  Set before the build, the first Boolean operation stops at its
 * first callback; set by another thread 0.2 s into a build that takes
 * seconds (a fine tolerance), the time from the flag to the return is
 * printed (docs/hardening.md gives it). */
static volatile sig_atomic_t cgal_stop;
static struct timespec cgal_t_set;
static void *stop_later(void *arg)
{
    (void)arg;
    struct timespec d = {0, 200000000};
    nanosleep(&d, NULL);
    clock_gettime(CLOCK_MONOTONIC, &cgal_t_set);
    cgal_stop = 1;
    return NULL;
}

static void test_build_interrupted_in_cgal(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.cancel = &cgal_stop;
    /* set before the build: only the corefinement's callbacks read it (the
     * build itself does not), so a build that is not stopped inside its
     * first Boolean operation comes back whole */
    cgal_stop = 1;
    sw_part_mesh m0;
    int st0 = sw_part_build(&m0, &d, SW_PART_SHELL, &o);
    if (st0 == SW_OK) sw_part_mesh_free(&m0);
    assert_int_equal(st0, SW_ERR_IO);
    assert_string_equal(sw_errmsg(), "interrupted");
    /* set from another thread during a build of seconds: how soon it stops */
    o.tolerance_mm = 0.002;
    cgal_stop = 0;
    pthread_t th;
    assert_int_equal(pthread_create(&th, NULL, stop_later, NULL), 0);
    sw_part_mesh m;
    struct timespec t0, t1;
    clock_gettime(CLOCK_MONOTONIC, &t0);
    int st = sw_part_build(&m, &d, SW_PART_SHELL, &o);
    clock_gettime(CLOCK_MONOTONIC, &t1);
    pthread_join(th, NULL);
    double total = (double)(t1.tv_sec - t0.tv_sec) + 1e-9 * (double)(t1.tv_nsec - t0.tv_nsec);
    if (st == SW_OK) {
        sw_part_mesh_free(&m);
        fail_msg("the shell was built in %.3f s, before the flag came: the test needs a slower build", total);
    }
    assert_int_equal(st, SW_ERR_IO);
    assert_string_equal(sw_errmsg(), "interrupted");
    double after = (double)(t1.tv_sec - cgal_t_set.tv_sec) + 1e-9 * (double)(t1.tv_nsec - cgal_t_set.tv_nsec);
    printf("  interrupted %.3f s after the flag (%.3f s into the build)\n", after, total);
}

static void test_reference_parts(void **state)
{
    (void)state;
    const char *ref = getenv("SW_REFERENCE_DIR");
    char path[1024];
    snprintf(path, sizeof path, "%s/body_shell.stl", ref ? ref : "");
    struct stat sb;
    if (!ref || stat(path, &sb) != 0) {
        print_message("SW_REFERENCE_DIR not set or body_shell.stl missing: skipped\n");
        return;
    }
    sw_part_mesh m;
    assert_int_equal(sw_part_mesh_read(&m, path), SW_OK);
    double lo[3], hi[3];
    sw_part_mesh_bbox(&m, lo, hi);
    double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
    CHECK_CLOSE(hi[0] - lo[0], 40.4, 1e-3, "reference shell outside");
    CHECK_CLOSE(hi[2] - lo[2], 14, 1e-3, "reference shell length");
    /* its ring at the sides, away from the lugs (on +-y): 2.0 mm long, our
     * shell.side_length_mm default; 2.7 mm thick (our wall 2.5 at D = 40) */
    double zl = 1e9, zh = -1e9, rin = 1e9;
    for (size_t i = 0; i < m.n_vert; i++) {
        const double *p = m.xyz_mm + 3 * i;
        if (fabs(p[1] - cy) < 0.01 && fabs(p[0] - cx) > 15) {
            zl = fmin(zl, p[2]);
            zh = fmax(zh, p[2]);
            rin = fmin(rin, fabs(p[0] - cx));
        }
    }
    CHECK_CLOSE(zh - zl, 2.0, 1e-3, "reference ring length at the sides");
    CHECK_CLOSE(2 * rin, 35.0, 0.05, "reference inner diameter");
    sw_mesh_checks c;
    assert_int_equal(sw_part_mesh_check(&c, &m), SW_OK);
    assert_true(c.closed && c.manifold);
    CHECK_CLOSE(c.volume_mm3, 1267, 1, "reference volume (admesh 1267 mm^3)");
    sw_part_mesh_free(&m);
    sw_design d;
    sw_design_default(&d);
    double v;
    assert_int_equal(sw_design_get(&d, "shell.side_length_mm", &v), SW_OK);
    CHECK_CLOSE(v, zh - zl, 1e-3, "default side length = the paper's");
    assert_int_equal(sw_design_get(&d, "anchor.length_mm", &v), SW_OK);
    snprintf(path, sizeof path, "%s/head_anchor1.stl", ref);
    assert_int_equal(sw_part_mesh_read(&m, path), SW_OK);
    sw_part_mesh_bbox(&m, lo, hi);
    CHECK_CLOSE(hi[2] - lo[2], v, 0.2, "default anchor length = the paper's head anchor");
    sw_part_mesh_free(&m);
}

/* ---- assembly: neighbouring parts placed as in the robot, bent ---- */

/* out = R (p - pivot) + pivot + t for every vertex of in (a copy) */
static void placed(sw_part_mesh *out, const sw_part_mesh *in, const double R[9], const double pivot[3],
                   const double t[3])
{
    out->n_vert = in->n_vert;
    out->n_tri = in->n_tri;
    out->xyz_mm = malloc(3 * in->n_vert * sizeof *out->xyz_mm);
    out->tri = malloc(3 * in->n_tri * sizeof *out->tri);
    assert_non_null(out->xyz_mm);
    assert_non_null(out->tri);
    memcpy(out->tri, in->tri, 3 * in->n_tri * sizeof *in->tri);
    for (size_t i = 0; i < in->n_vert; i++) {
        const double *p = in->xyz_mm + 3 * i;
        double q[3] = {p[0] - pivot[0], p[1] - pivot[1], p[2] - pivot[2]};
        for (int k = 0; k < 3; k++)
            out->xyz_mm[3 * i + k] = R[3 * k] * q[0] + R[3 * k + 1] * q[1] + R[3 * k + 2] * q[2] + pivot[k] + t[k];
    }
}

static void mat_mul(const double A[9], const double B[9], double C[9])
{
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}

/* rotation by b about the y axis (the shells' hinge axis, the pins) */
static void rot_y(double b, double R[9])
{
    double c = cos(b), s = sin(b), M[9] = {c, 0, s, 0, 1, 0, -s, 0, c};
    memcpy(R, M, sizeof M);
}

static int overlap(const sw_part_mesh *a, const sw_part_mesh *b)
{
    int o = -1;
    if (sw_part_mesh_overlap(&o, a, b)) fail_msg("overlap test: %s", sw_errmsg());
    return o;
}

/* A pin: a cylinder of radius r along the unit direction (ux, uy, 0) from
 * r0 to r1 off the z axis, at height z (32 sides). */
static void pin_mesh(sw_part_mesh *m, double r, double ux, double uy, double r0, double r1, double z)
{
    enum { N = 32 };
    m->n_vert = 2 * N + 2;
    m->n_tri = 4 * N;
    m->xyz_mm = malloc(3 * m->n_vert * sizeof *m->xyz_mm);
    m->tri = malloc(3 * m->n_tri * sizeof *m->tri);
    assert_non_null(m->xyz_mm);
    assert_non_null(m->tri);
    double e1[3] = {-uy, ux, 0}, e2[3] = {0, 0, 1}; /* e1 x e2 = u */
    for (int j = 0; j < N; j++) {
        double a = 2 * PI * j / N, c = r * cos(a), sn = r * sin(a);
        for (int e = 0; e < 2; e++) {
            double w = e ? r1 : r0;
            double *v = m->xyz_mm + 3 * (2 * j + e);
            v[0] = w * ux + c * e1[0] + sn * e2[0];
            v[1] = w * uy + c * e1[1] + sn * e2[1];
            v[2] = z + c * e1[2] + sn * e2[2];
        }
    }
    double *c0 = m->xyz_mm + 6 * N, *c1 = c0 + 3;
    c0[0] = r0 * ux, c0[1] = r0 * uy, c0[2] = z;
    c1[0] = r1 * ux, c1[1] = r1 * uy, c1[2] = z;
    uint32_t C0 = 2 * N, C1 = 2 * N + 1, k = 0;
    for (uint32_t j = 0; j < N; j++) {
        uint32_t a0 = 2 * j, a1 = 2 * j + 1, b0 = 2 * ((j + 1) % N), b1 = b0 + 1;
        uint32_t t[4][3] = {{a0, b0, b1}, {a0, b1, a1}, {C1, a1, b1}, {C0, b0, a0}};
        for (int q = 0; q < 4; q++)
            for (int i = 0; i < 3; i++) m->tri[3 * k + (uint32_t)q * 3 + (uint32_t)i] = t[q][i];
        k += 4;
    }
    sw_mesh_checks ch;
    assert_int_equal(sw_part_mesh_check(&ch, m), SW_OK);
    assert_true(ch.ok);
}

/* Two shells pinned together bend as far as the geometry says and no
 * further (rings touch); the end shells tilt by 90 - alpha at every slope
 * hole of both anchors without touching them. */
static void test_assembly_bends(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    sw_part_geometry g;
    assert_int_equal(sw_parts_geometry(&g, &d), SW_OK);
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    sw_part_mesh sh, head, tail, b;
    assert_int_equal(sw_part_build(&sh, &d, SW_PART_SHELL, &o), SW_OK);
    assert_int_equal(sw_part_build(&head, &d, SW_PART_HEAD_ANCHOR, &o), SW_OK);
    assert_int_equal(sw_part_build(&tail, &d, SW_PART_TAIL_ANCHOR, &o), SW_OK);
    double lo[3], hi[3], P = g.pitch_mm;
    sw_part_mesh_bbox(&sh, lo, hi);
    double z_rear = 0.5 * (hi[2] - lo[2] - P), z_front = z_rear + P; /* the lug ends are symmetric */
    /* shell to shell: the next one's rear pins on this one's front pins */
    double bends[] = {0, 0.97 * g.bend_allowed_deg, -0.97 * g.bend_allowed_deg, 1.03 * g.bend_faces_deg,
                      -1.03 * g.bend_faces_deg};
    for (int i = 0; i < 5; i++) {
        double R[9], piv[3] = {0, 0, z_rear}; /* turn about the rear pins, then move them onto the front pins */
        rot_y(bends[i] * PI / 180, R);
        placed(&b, &sh, R, piv, (double[3]){0, 0, z_front - z_rear});
        int ov = overlap(&sh, &b);
        if (ov != (i >= 3)) fail_msg("neighbouring shells bent %.2f deg: overlap %d, want %d", bends[i], ov, i >= 3);
        /* the pins (nominal diameter) pass through both shells' holes, above and below */
        for (int side = 0; side < 2 && i < 3; side++) {
            sw_part_mesh pin;
            pin_mesh(&pin, 0.5 * (g.pin_hole_mm - d.clearance * 1e3), 0, side ? -1 : 1, g.inner_radius_mm + 0.1,
                     g.outer_radius_mm - 0.1, z_front);
            if (overlap(&pin, &sh) || overlap(&pin, &b)) fail_msg("a shell pin does not pass its holes at %.2f deg", bends[i]);
            sw_part_mesh_free(&pin);
        }
        sw_part_mesh_free(&b);
    }
    /* anchors: every hole, the end shell tilted both ways to the full tilt */
    for (int tl = 0; tl < 2; tl++)
        for (int h = 0; h < d.n_slope_holes; h++) {
            double th = d.slope_holes[h], c = cos(th), s = sin(th);
            double zp = g.anchor_pin_line_mm + g.hole_row[h] * g.hole_row_step_mm;
            for (int k = -1; k <= 1; k++) {
                double B[9], M[9], R[9];
                rot_y(k * g.end_tilt_deg * PI / 180, B);
                /* shell (X, Y, Z) -> anchor: head X = (c, s, 0), Y = (-s, c, 0), Z = z;
                 * tail X = (-c, s, 0), Y = (s, c, 0), Z = -z (docs/parts.md, frames) */
                double Mh[9] = {c, -s, 0, s, c, 0, 0, 0, 1}, Mt[9] = {-c, s, 0, s, c, 0, 0, 0, -1};
                memcpy(M, tl ? Mt : Mh, sizeof M);
                mat_mul(M, B, R);
                double piv[3] = {0, 0, tl ? z_front : z_rear};
                placed(&b, &sh, R, piv, (double[3]){0, 0, zp - piv[2]});
                const sw_part_mesh *an = tl ? &tail : &head;
                int ov = overlap(an, &b);
                if (ov)
                    fail_msg("%s anchor, %.1f deg hole, end shell tilted %.1f deg: it touches the anchor",
                             tl ? "tail" : "head", th * 180 / PI, k * g.end_tilt_deg);
                /* the pins: through the anchor's hood and the end shell's lugs, on
                 * the wave plane's normal at this slope (head: polar angle 90 + theta) */
                for (int side = 0; side < 2; side++) {
                    double a = PI / 2 + (tl ? -th : th) + side * PI;
                    sw_part_mesh pin;
                    double rin = (tl ? g.layer_split_mm + 0.5 * d.clearance * 1e3 : g.inner_radius_mm) + 0.1;
                    pin_mesh(&pin, 0.5 * (g.pin_hole_mm - d.clearance * 1e3), cos(a), sin(a), rin,
                             g.anchor_radius_mm - 0.1, zp);
                    if (overlap(&pin, an) || overlap(&pin, &b))
                        fail_msg("%s anchor, %.1f deg hole, tilt %.1f deg: the pin does not pass the holes",
                                 tl ? "tail" : "head", th * 180 / PI, k * g.end_tilt_deg);
                    sw_part_mesh_free(&pin);
                    if (k == 0 && side == 0) { /* between two holes: the hood is there */
                        a += 0.5 * (d.slope_holes[1] - d.slope_holes[0]) * (tl ? -1 : 1);
                        pin_mesh(&pin, 0.5 * (g.pin_hole_mm - d.clearance * 1e3), cos(a), sin(a), rin,
                                 g.anchor_radius_mm - 0.1, zp);
                        assert_int_equal(overlap(&pin, an), 1);
                        sw_part_mesh_free(&pin);
                    }
                }
                sw_part_mesh_free(&b);
            }
        }
    sw_part_mesh_free(&sh);
    sw_part_mesh_free(&head);
    sw_part_mesh_free(&tail);
}

/* Random valid designs: every part builds and passes its checks, or the
 * design is rejected with a reason (SW_ERR_RANGE): never a meshing failure. */
static uint64_t rs = 20261212;
static double U(double a, double b)
{
    rs ^= rs << 13;
    rs ^= rs >> 7;
    rs ^= rs << 17;
    return a + (b - a) * (double)(rs >> 11) / 9007199254740992.0;
}

static void test_random_designs(void **state)
{
    (void)state;
    /* 8; SW_PARTS_RANDOM=n sets the count (the sanitizer build: 4, the
     * same code paths at 11 s a design under ASan) */
    int want = 8, built = 0, rejected = 0;
    const char *env = getenv("SW_PARTS_RANDOM");
    if (env) want = atoi(env);
    if (want < 1) skip();
    for (int i = 0; i < 400 && built < want; i++) {
        sw_design d;
        sw_design_default(&d);
        sw_design_set(&d, "rod.helix_angle_deg", U(52, 72));
        sw_design_set(&d, "rod.coils", U(1.3, 3));
        sw_design_set(&d, "rod.length_mm", U(260, 450));
        sw_design_set(&d, "rod.diameter_mm", U(3, 5));
        sw_design_set(&d, "shell.outer_diameter_mm", U(34, 50));
        sw_design_set(&d, "shell.length_mm", U(10, 18));
        sw_design_set(&d, "shell.wall_mm", U(2, 3.5));
        sw_design_set(&d, "shell.pin_diameter_mm", U(1.5, 3));
        sw_design_set(&d, "shell.clearance_mm", U(0.15, 0.4));
        sw_design_set(&d, "shell.side_length_mm", U(1.5, 4));
        sw_design_set(&d, "anchor.foot_width_mm", U(0, 1) < 0.2 ? 0 : U(45, 70));
        sw_design_set(&d, "anchor.foot_below_axis_mm", U(28, 36));
        sw_design_set(&d, "motor.coupling", U(0, 1) < 0.5 ? 1 : 2);
        if (sw_design_validate(&d)) continue;
        sw_part_geometry g;
        int st = sw_parts_geometry(&g, &d);
        if (st) {
            assert_int_equal(st, SW_ERR_RANGE);
            rejected++;
            continue;
        }
        sw_parts_options o = SW_PARTS_OPTIONS_INIT;
        o.tolerance_mm = 0.02;
        for (int k = 0; k < SW_PART_KINDS; k++) {
            sw_part_mesh m;
            st = sw_part_build(&m, &d, (sw_part_kind)k, &o);
            if (st) fail_msg("design %d, %s: %s", i, sw_part_kind_str((sw_part_kind)k), sw_errmsg());
            sw_part_mesh_free(&m);
        }
        built++;
    }
    print_message("%d random designs built, %d rejected with a reason\n", built, rejected);
    assert_int_equal(built, want);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_geometry_default),   cmocka_unit_test(test_rod_volume),
        cmocka_unit_test(test_rod_projection),     cmocka_unit_test(test_parts_default),
        cmocka_unit_test(test_formats_roundtrip),  cmocka_unit_test(test_bad_designs),
        cmocka_unit_test(test_export_manifest),    cmocka_unit_test(test_export_interrupted),
        cmocka_unit_test(test_reference_parts),    cmocka_unit_test(test_assembly_bends),
        cmocka_unit_test(test_random_designs),     cmocka_unit_test(test_build_interrupted_in_cgal),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
