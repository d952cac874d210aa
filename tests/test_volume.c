/* The volume model of the parts (src/parts/volume.c, issue 15) against an
 * independent algorithm: the CGAL-built meshes of the same parts, their
 * signed volume (divergence theorem over the triangles), for every shipped
 * design file and 200 random valid designs.  Per part the model must agree
 * within 0.5 % (the bound for mass_g: auto).
 *
 * The meshes are inscribed: every circle a polygon inside it, so a solid
 * is smaller than designed (and a hole smaller, the part larger) by about
 * 4/3 of the chord sagitta over the radius.  The comparison meshes at
 * TOL_MM = 0.004 mm (angle limit 10 deg; the rod: the shell and anchors at
 * the export's 0.01 mm, see measure()): the rod's 2 mm tube gets 60 % of
 * it, 0.0024 mm, 68 segments, 0.14 % low (a 1.5 mm one 0.19 %); the shell
 * (17.5-20 mm radii) and anchors under 0.05 %.  At the export's 0.01 mm
 * the rod would be 0.34 % low (44 segments) and eat most of the 0.5 %; at
 * 0.02 mm (the old meshed sw_parts_mass) 0.64 %, beyond it.  So the test's
 * 0.5 % holds the model's own error plus at most 0.2 % of the mesh's; the
 * worst errors printed (all model > mesh, as inscribed meshes are: rod
 * +0.19 %, shell +0.03 %, anchors +0.03 % at the commit) show how much of
 * the bound is used.
 *
 * Random designs: the geometry keys drawn around the default (x 0.75..1.3,
 * angles and counts within plausible ranges, the coupling and the slope
 * holes too) with the project's generator (src/base/rng.h), kept where
 * geo_derive accepts them (every buildability rule holds), until 200.
 * OpenMP over designs.  SW_VOLUME_RANDOM=n sets the count (the ASan build
 * runs fewer, tests/CMakeLists.txt). */
#include <dirent.h>
#include <math.h>
#include <omp.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "base/rng.h"
#include "parts/internal.h"
#include "sidewind/sidewind.h"

#define TOL_MM 0.004  /* the rod's mesh chord tolerance (see above) */
#define TOL_WIDE_MM 0.01 /* the other parts' (the export's) */
#define BOUND 0.005   /* the 0.5 % per part */
#define N_RANDOM 200

typedef struct {
    double model[SW_PART_KINDS], mesh[SW_PART_KINDS];
    int st; /* 0, or the status of geo_volumes / a build */
    char err[256];
} outcome;

static void measure(const sw_design *d, outcome *o)
{
    memset(o, 0, sizeof *o);
    pgeo p;
    if ((o->st = geo_derive(&p, d, 0)) || (o->st = geo_volumes(&p, o->model))) {
        snprintf(o->err, sizeof o->err, "%s", sw_errmsg());
        return;
    }
    sw_parts_options opt = SW_PARTS_OPTIONS_INIT;
    for (int k = 0; k < SW_PART_KINDS; k++) {
        /* the rod's thin tube at TOL_MM; the shell and anchors (radii of 10
         * mm and more) at the export's 0.01 mm, where they are 0.04 % and
         * 0.003 % below their 0.004 mm meshes (default design) and mesh in
         * about half the time */
        opt.tolerance_mm = k == SW_PART_ROD ? TOL_MM : TOL_WIDE_MM;
        sw_part_mesh m;
        if ((o->st = build_checked(&p, (sw_part_kind)k, &opt, 0, &m, NULL))) {
            snprintf(o->err, sizeof o->err, "%s", sw_errmsg());
            return;
        }
        o->mesh[k] = sw_part_mesh_volume(&m);
        sw_part_mesh_free(&m);
    }
}

static double rel(const outcome *o, int k) { return (o->model[k] - o->mesh[k]) / o->mesh[k]; }

/* Worst relative error per part over n outcomes, printed; every one within BOUND. */
static void check_all(const char *what, const outcome *o, int n, char names[][64])
{
    double worst[SW_PART_KINDS] = {0};
    int at[SW_PART_KINDS] = {0};
    for (int i = 0; i < n; i++) {
        if (o[i].st) print_message("%s %s: %s\n", what, names ? names[i] : "", o[i].err);
        assert_int_equal(o[i].st, SW_OK);
        for (int k = 0; k < SW_PART_KINDS; k++)
            if (fabs(rel(&o[i], k)) > fabs(worst[k])) {
                worst[k] = rel(&o[i], k);
                at[k] = i;
            }
    }
    print_message("%s, %d designs, model - mesh (rod at %.3g mm, the others %.3g mm) worst per part:\n", what, n,
                  TOL_MM, TOL_WIDE_MM);
    for (int k = 0; k < SW_PART_KINDS; k++)
        print_message("  %-12s %+8.4f %%  (%s: model %.2f, mesh %.2f mm^3)\n", part_kind_names[k], 100 * worst[k],
                      names ? names[at[k]] : "design", o[at[k]].model[k], o[at[k]].mesh[k]);
    for (int i = 0; i < n; i++)
        for (int k = 0; k < SW_PART_KINDS; k++) {
            if (!(fabs(rel(&o[i], k)) <= BOUND))
                print_message("%s %s: %s %.4f %%\n", what, names ? names[i] : "", part_kind_names[k],
                              100 * rel(&o[i], k));
            assert_true(fabs(rel(&o[i], k)) <= BOUND);
        }
}

/* Every design file shipped in designs/ (the *.yaml that load as a design;
 * the study files do not). */
static void test_shipped_designs(void **state)
{
    (void)state;
    const char *src = getenv("SW_SOURCE_DIR");
    if (!src) {
        print_message("SW_SOURCE_DIR not set: shipped designs skipped\n");
        skip();
    }
    char dir[4096], path[8192];
    snprintf(dir, sizeof dir, "%s/designs", src);
    DIR *dp = opendir(dir);
    assert_non_null(dp);
    sw_design ds[32];
    char names[32][64];
    int n = 0;
    struct dirent *e;
    while ((e = readdir(dp)) && n < 32) {
        size_t len = strlen(e->d_name);
        if (len < 6 || strcmp(e->d_name + len - 5, ".yaml")) continue;
        snprintf(path, sizeof path, "%s/%s", dir, e->d_name);
        if (sw_design_load(&ds[n], path) != SW_OK) continue;
        snprintf(names[n], sizeof names[n], "%s", e->d_name);
        n++;
    }
    closedir(dp);
    assert_true(n >= 1);
    outcome o[32];
#pragma omp parallel for schedule(dynamic, 1)
    for (int i = 0; i < n; i++) measure(&ds[i], &o[i]);
    check_all("shipped designs", o, n, names);
}

static double urand(uint64_t *s, double lo, double hi) { return lo + (hi - lo) * sw__unit_rand(s); }

/* A random design around the default: the geometry keys scaled, angles,
 * counts and the slope holes drawn. */
static void random_design(sw_design *d, uint64_t *s)
{
    static const char *scaled[] = {
        "rod.length_mm",           "rod.diameter_mm",          "rod.hub_diameter_mm",    "rod.journal_length_mm",
        "shell.outer_diameter_mm", "shell.length_mm",          "shell.wall_mm",          "shell.pin_diameter_mm",
        "shell.clearance_mm",      "shell.side_length_mm",     "shell.web_mm",           "shell.lug_wall_mm",
        "anchor.foot_width_mm",    "anchor.foot_thickness_mm", "anchor.foot_below_axis_mm", "anchor.length_mm",
        "motor.body_diameter_mm",  "motor.shaft_diameter_mm",  "motor.shaft_flat_mm",    "motor.shaft_length_mm",
        "motor.boss_diameter_mm",  "motor.screw_diameter_mm",  "motor.screw_circle_mm",
    };
    sw_design_default(d);
    for (size_t i = 0; i < sizeof scaled / sizeof scaled[0]; i++) {
        double v;
        assert_int_equal(sw_design_get(d, scaled[i], &v), SW_OK);
        sw_design_set(d, scaled[i], v * urand(s, 0.75, 1.3)); /* out of range: stays (rare) */
    }
    sw_design_set(d, "rod.helix_angle_deg", urand(s, 45, 75));
    sw_design_set(d, "rod.coils", urand(s, 1.5, 3));
    sw_design_set(d, "motor.coupling", sw__unit_rand(s) < 0.5 ? 1 : 2);
    sw_design_set(d, "motor.screw_count", floor(urand(s, 0, 5)));
    if (sw__unit_rand(s) < 0.15) sw_design_set(d, "anchor.foot_width_mm", 0);
    int nh = 1 + (int)floor(urand(s, 0, 5));
    double step = urand(s, 5, 12), a0 = urand(s, 0, 10);
    d->n_slope_holes = nh;
    for (int i = 0; i < nh; i++) d->slope_holes[i] = (a0 + step * i) * SW_DEG;
    d->slope = d->slope_holes[(int)floor(urand(s, 0, nh))];
}

static void test_random_designs(void **state)
{
    (void)state;
    int n = N_RANDOM;
    const char *env = getenv("SW_VOLUME_RANDOM");
    if (env) n = atoi(env);
    if (n < 1) skip();
    sw_design *ds = malloc((size_t)n * sizeof *ds);
    outcome *o = malloc((size_t)n * sizeof *o);
    assert_true(ds && o);
    uint64_t seed = 15;
    int kept = 0, tried = 0;
    while (kept < n && tried < 200000) {
        tried++;
        random_design(&ds[kept], &seed);
        pgeo p;
        if (geo_derive(&p, &ds[kept], 0) == SW_OK) kept++;
    }
    print_message("%d random designs kept of %d drawn\n", kept, tried);
    assert_int_equal(kept, n);
    /* the model's two ways for the rod's ends (volume.c): the spokes alone
     * in the tube, or the hub / journal too: both must be exercised */
    int reach = 0;
    for (int i = 0; i < n; i++) {
        pgeo p;
        assert_int_equal(geo_derive(&p, &ds[i], 0), SW_OK);
        reach += p.hub_r >= p.A - p.r || p.r >= p.A - p.r;
    }
    print_message("%d of them with the hub or the journal reaching into the helix tube\n", reach);
    assert_true(reach > 0 && reach < n);
#pragma omp parallel for schedule(dynamic, 1)
    for (int i = 0; i < n; i++) measure(&ds[i], &o[i]);
    check_all("random designs", o, n, NULL);
    free(ds);
    free(o);
}

/* The public sw_parts_mass (the model) against the meshed mass it
 * replaced (sw__parts_mass_meshed, at TOL_MM): the default design and a
 * small helix whose hub and journal reach into the tube (the model's ray
 * quadrature), within 0.5 % (the parts' bound holds for their sum; the
 * motor's 95 g, the same in both, only makes it easier). */
static void test_public_mass(void **state)
{
    (void)state;
    for (int c = 0; c < 2; c++) {
        sw_design d;
        sw_design_default(&d);
        if (c) {
            sw_design_set(&d, "rod.coils", 3);
            sw_design_set(&d, "rod.helix_angle_deg", 80);
        }
        double kg, ref;
        assert_int_equal(sw_parts_mass(&d, &kg), SW_OK);
        assert_int_equal(sw__parts_mass_meshed(&d, TOL_MM, &ref), SW_OK);
        print_message("%s: sw_parts_mass %.3f g, meshed %.3f g (%+.4f %%)\n", c ? "3 coils, 80 deg" : "default",
                      kg * 1e3, ref * 1e3, 100 * (kg - ref) / ref);
        assert_true(fabs(kg - ref) <= BOUND * ref);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_public_mass),
        cmocka_unit_test(test_shipped_designs),
        cmocka_unit_test(test_random_designs),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
