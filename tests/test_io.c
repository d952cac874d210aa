/* Design and terrain files: loading, errors with positions, round trips. */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "base/internal.h"
#include "sidewind/sidewind.h"

static const char *src_dir(void)
{
    const char *s = getenv("SW_SOURCE_DIR");
    return s && *s ? s : ".";
}

/* Path of a file under the source tree (static buffer rotation). */
static const char *src_path(const char *rel)
{
    static char buf[4][1024];
    static int k = 0;
    k = (k + 1) % 4;
    snprintf(buf[k], sizeof buf[k], "%s/%s", src_dir(), rel);
    return buf[k];
}

static const char *data(const char *name)
{
    char rel[256];
    snprintf(rel, sizeof rel, "tests/data/io/%s", name);
    return src_path(rel);
}

/* The status is `want` and the message holds every one of the strings. */
static void expect_err(int st, int want, ...)
{
    const char *msg = sw_errmsg();
    if (st != want) print_error("status %d (%s), want %d (%s); message: %s\n", st, sw_status_str(st), want,
                                sw_status_str(want), msg);
    assert_int_equal(st, want);
    va_list ap;
    va_start(ap, want);
    const char *s;
    while ((s = va_arg(ap, const char *))) {
        if (!strstr(msg, s)) print_error("message \"%s\" lacks \"%s\"\n", msg, s);
        assert_non_null(strstr(msg, s));
    }
    va_end(ap);
}

static int load_str(sw_design *d, const char *text)
{
    return sw_design_load_string(d, text, strlen(text), "t.yaml");
}

static int tload_str(sw_terrain *t, const char *text)
{
    return sw_terrain_load_string(t, text, strlen(text), "t.yaml");
}

/* ---- equality, field by field, exact ----------------------------------- */

static int design_diff(const sw_design *a, const sw_design *b)
{
    int bad = 0;
#define EQ(f)                                                                                   \
    if (!(a->f == b->f)) {                                                                      \
        print_error("design field %s: %.17g != %.17g\n", #f, (double)a->f, (double)b->f);       \
        bad++;                                                                                  \
    }
    EQ(helix_angle) EQ(coils) EQ(rod_length) EQ(rod_diameter) EQ(shell_diameter) EQ(shell_length)
    EQ(shell_wall) EQ(pin_diameter) EQ(clearance) EQ(n_slope_holes) EQ(slope) EQ(foot_width)
    EQ(foot_thickness) EQ(foot_below_axis) EQ(motor_rps) EQ(stall_torque) EQ(no_load_rps) EQ(mass)
#undef EQ
    for (int i = 0; i < a->n_slope_holes && i < SW_MAX_SLOPE_HOLES; i++)
        if (!(a->slope_holes[i] == b->slope_holes[i])) {
            print_error("design field slope_holes[%d]: %.17g != %.17g\n", i, a->slope_holes[i], b->slope_holes[i]);
            bad++;
        }
    if (strcmp(a->name, b->name)) {
        print_error("design name '%s' != '%s'\n", a->name, b->name);
        bad++;
    }
    return bad;
}

static int terrain_diff(const sw_terrain *a, const sw_terrain *b)
{
    int bad = 0;
#define EQ(f)                                                                                   \
    if (!(a->f == b->f)) {                                                                      \
        print_error("terrain %s field %s: %.17g != %.17g\n", a->name, #f, (double)a->f, (double)b->f); \
        bad++;                                                                                  \
    }
    EQ(zeta) EQ(has_coefficients) EQ(C) EQ(gamma0) EQ(lambda) EQ(rho_c) EQ(dh_k) EQ(dh_mode)
    EQ(friction_angle) EQ(youngs_modulus) EQ(poisson) EQ(wall_friction)
#undef EQ
    if (!(a->K0 == b->K0 || (isnan(a->K0) && isnan(b->K0)))) { /* NaN: Jaky's, from friction_angle */
        print_error("terrain %s field K0: %.17g != %.17g\n", a->name, a->K0, b->K0);
        bad++;
    }
    for (int i = 0; i < SW_NCOEF; i++)
        if (!(a->coef[i] == b->coef[i])) {
            print_error("terrain %s coef %s: %.17g != %.17g\n", a->name, sw_coef_names[i], a->coef[i], b->coef[i]);
            bad++;
        }
    if (strcmp(a->name, b->name) || strcmp(a->source, b->source)) {
        print_error("terrain name/source differ: '%s' '%s' vs '%s' '%s'\n", a->name, a->source, b->name, b->source);
        bad++;
    }
    return bad;
}

/* Write with the library's writer into memory, load it back. */
static void design_roundtrip(const sw_design *d)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    assert_non_null(f);
    assert_int_equal(sw_design_write_yaml(f, d), SW_OK);
    fclose(f);
    sw_design back;
    int st = sw_design_load_string(&back, buf, len, "roundtrip.yaml");
    if (st) print_error("%s\n--- written:\n%s", sw_errmsg(), buf);
    assert_int_equal(st, SW_OK);
    int bad = design_diff(&back, d);
    if (bad) print_error("--- written:\n%s", buf);
    free(buf);
    assert_int_equal(bad, 0);
}

static void terrain_roundtrip(const sw_terrain *t)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    assert_non_null(f);
    assert_int_equal(sw_terrain_write_yaml(f, t), SW_OK);
    fclose(f);
    sw_terrain back;
    int st = sw_terrain_load_string(&back, buf, len, "roundtrip.yaml");
    if (st) print_error("%s\n--- written:\n%s", sw_errmsg(), buf);
    assert_int_equal(st, SW_OK);
    int bad = terrain_diff(&back, t);
    if (bad) print_error("--- written:\n%s", buf);
    free(buf);
    assert_int_equal(bad, 0);
}

/* ---- designs: good input ------------------------------------------------- */

/* designs/huang2023.yaml holds the embedded default, to the bit. */
static void test_huang2023_file_is_default(void **state)
{
    (void)state;
    sw_design d, def;
    sw_design_default(&def);
    int st = sw_design_load(&d, src_path("designs/huang2023.yaml"));
    if (st) print_error("%s\n", sw_errmsg());
    assert_int_equal(st, SW_OK);
    assert_int_equal(design_diff(&d, &def), 0);
}

static void test_partial_keeps_defaults(void **state)
{
    (void)state;
    sw_design d, def;
    sw_design_default(&def);
    int st = sw_design_load(&d, data("partial.yaml"));
    if (st) print_error("%s\n", sw_errmsg());
    assert_int_equal(st, SW_OK);
    assert_true(d.coils == 3.0);
    assert_true(d.motor_rps == 2.25);
    /* the name comes from the file name when the file gives none */
    assert_string_equal(d.name, "partial");
    def.coils = d.coils;
    def.motor_rps = d.motor_rps;
    snprintf(def.name, sizeof def.name, "partial");
    assert_int_equal(design_diff(&d, &def), 0);
}

static void test_json_input(void **state)
{
    (void)state;
    sw_design d, def;
    sw_design_default(&def);
    int st = sw_design_load(&d, data("design.json"));
    if (st) print_error("%s\n", sw_errmsg());
    assert_int_equal(st, SW_OK);
    assert_string_equal(d.name, "json-robot");
    assert_true(d.helix_angle == 62 * SW_DEG);
    assert_true(d.rod_length == 320 * 1e-3);
    assert_int_equal(d.n_slope_holes, 3);
    assert_true(d.slope_holes[1] == 10 * SW_DEG);
    assert_true(d.slope_holes[2] == 20 * SW_DEG);
    assert_true(d.slope == 10 * SW_DEG);
    assert_true(d.mass == 300.5 * 1e-3);
    assert_true(d.shell_diameter == def.shell_diameter);
    assert_true(d.foot_width == def.foot_width);
}

static void test_empty_mapping_is_default(void **state)
{
    (void)state;
    sw_design d, def;
    sw_design_default(&def);
    assert_int_equal(sw_design_load_string(&d, "{}", 2, "plain"), SW_OK);
    snprintf(def.name, sizeof def.name, "plain");
    assert_int_equal(design_diff(&d, &def), 0);
    /* a name argument that is no valid name keeps the default's */
    assert_int_equal(sw_design_load_string(&d, "{}\n", 3, "<string>"), SW_OK);
    assert_string_equal(d.name, "huang2023");
    /* quoted names and tags */
    assert_int_equal(load_str(&d, "name: \"my robot 2\"\nmass_g: !!float 250\n"), SW_OK);
    assert_string_equal(d.name, "my robot 2");
    assert_true(d.mass == 250 * 1e-3);
}

static void test_design_roundtrip(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    design_roundtrip(&d);
    assert_int_equal(sw_design_load(&d, data("design.json")), SW_OK);
    design_roundtrip(&d);
    assert_int_equal(sw_design_load(&d, data("partial.yaml")), SW_OK);
    design_roundtrip(&d);
    /* awkward decimals through every numeric key */
    sw_design_default(&d);
    assert_int_equal(sw_design_set(&d, "rod.helix_angle_deg", 61.234567890123), SW_OK);
    assert_int_equal(sw_design_set(&d, "rod.coils", 2.0000000000000004), SW_OK);
    assert_int_equal(sw_design_set(&d, "rod.length_mm", 351.1111111111111), SW_OK);
    assert_int_equal(sw_design_set(&d, "rod.diameter_mm", 3.3333333333333335), SW_OK);
    assert_int_equal(sw_design_set(&d, "shell.wall_mm", 2.7182818284590451), SW_OK);
    assert_int_equal(sw_design_set(&d, "shell.clearance_mm", 0.1), SW_OK);
    assert_int_equal(sw_design_set(&d, "anchor.slope_deg", 17.3), SW_OK);
    assert_int_equal(sw_design_set(&d, "motor.speed_rps", 0.7), SW_OK);
    assert_int_equal(sw_design_set(&d, "motor.stall_torque_Nm", 0.0123), SW_OK);
    assert_int_equal(sw_design_set(&d, "motor.no_load_rps", 3.1), SW_OK);
    assert_int_equal(sw_design_set(&d, "mass_g", 1e-3), SW_OK);
    d.n_slope_holes = 3;
    d.slope_holes[0] = 1.1 * SW_DEG;
    d.slope_holes[1] = 17.3 * SW_DEG;
    d.slope_holes[2] = 89.9 * SW_DEG;
    snprintf(d.name, sizeof d.name, "odd name #1 (v2)");
    assert_int_equal(sw_design_validate(&d), SW_OK);
    design_roundtrip(&d);
}

/* The writer's output: every key, the derived block as comments. */
static void test_design_write_content(void **state)
{
    (void)state;
    sw_design d;
    sw_design_default(&d);
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    assert_int_equal(sw_design_write_yaml(f, &d), SW_OK);
    fclose(f);
    for (size_t i = 0; i < sw_design_key_count(); i++) {
        const char *k = sw_design_key(i)->key, *dot = strchr(k, '.');
        char line[128];
        snprintf(line, sizeof line, "%s%s:", dot ? "  " : "", dot ? dot + 1 : k);
        if (!strstr(buf, line)) print_error("missing '%s' in\n%s", line, buf);
        assert_non_null(strstr(buf, line));
    }
    assert_non_null(strstr(buf, "slope_holes_deg: [0, 7.5, 15, 22.5, 30]"));
    assert_non_null(strstr(buf, "helix_angle_deg: 60 "));
    assert_non_null(strstr(buf, "\n# derived"));
    assert_non_null(strstr(buf, "#   amplitude_mm: 13.9261"));
    assert_non_null(strstr(buf, "#   shell_count: "));
    assert_non_null(strstr(buf, "#   slope_in_hole_set: true"));
    free(buf);
}

/* ---- designs: bad input ---------------------------------------------------- */

static void test_bad_files(void **state)
{
    (void)state;
    sw_design d;
    char pos[1100];
    snprintf(pos, sizeof pos, "%s:3:2: ", data("bad_syntax.yaml"));
    expect_err(sw_design_load(&d, data("bad_syntax.yaml")), SW_ERR_PARSE, pos, "indentation", NULL);
    snprintf(pos, sizeof pos, "%s:3:10: ", data("bad_type.yaml"));
    expect_err(sw_design_load(&d, data("bad_type.yaml")), SW_ERR_PARSE, pos, "rod.coils", "expected a number",
               "'two'", NULL);
    snprintf(pos, sizeof pos, "%s:3:3: ", data("bad_unknown.yaml"));
    expect_err(sw_design_load(&d, data("bad_unknown.yaml")), SW_ERR_PARSE, pos,
               "unknown key 'rod.helix_angel_deg'", "did you mean 'rod.helix_angle_deg'?", NULL);
    snprintf(pos, sizeof pos, "%s:4:3: ", data("bad_dup.yaml"));
    expect_err(sw_design_load(&d, data("bad_dup.yaml")), SW_ERR_PARSE, pos, "duplicate key 'shell.wall_mm'",
               "line 2, column 3", NULL);
    snprintf(pos, sizeof pos, "%s:2:14: ", data("bad_range.yaml"));
    expect_err(sw_design_load(&d, data("bad_range.yaml")), SW_ERR_RANGE, pos, "rod.length_mm = -350",
               "out of range", NULL);
    snprintf(pos, sizeof pos, "%s: the helix does not fit", data("nofit.yaml"));
    expect_err(sw_design_load(&d, data("nofit.yaml")), SW_ERR_RANGE, pos, "27.85 mm", "4.00 mm", "31.85 mm",
               "25.00 mm", NULL);
    snprintf(pos, sizeof pos, "%s: the design file is empty", data("empty.yaml"));
    expect_err(sw_design_load(&d, data("empty.yaml")), SW_ERR_PARSE, pos, NULL);
    expect_err(sw_design_load(&d, data("no-such-file.yaml")), SW_ERR_IO, "no-such-file.yaml: cannot open",
               "No such file", NULL);
    expect_err(sw_design_load(&d, src_dir()), SW_ERR_IO, "cannot read", NULL);
}

static void test_bad_values(void **state)
{
    (void)state;
    sw_design d;
    expect_err(load_str(&d, "rod: {length_mm: .nan}\n"), SW_ERR_RANGE, "t.yaml:1:18: ", "rod.length_mm",
               "finite", NULL);
    expect_err(load_str(&d, "mass_g: .inf\n"), SW_ERR_RANGE, "t.yaml:1:9: ", "mass_g", "finite", NULL);
    expect_err(load_str(&d, "mass_g: -.Inf\n"), SW_ERR_RANGE, "t.yaml:1:9: ", "mass_g", NULL);
    expect_err(load_str(&d, "mass_g: 1e999\n"), SW_ERR_RANGE, "t.yaml:1:9: ", "mass_g", "finite", NULL);
    expect_err(load_str(&d, "rod:\n  coils: 0.5\n"), SW_ERR_RANGE, "t.yaml:2:10: ", "rod.coils = 0.5",
               "[1, 100]", NULL);
    expect_err(load_str(&d, "rod:\n  helix_angle_deg: 90\n"), SW_ERR_RANGE, "t.yaml:2:20: ",
               "rod.helix_angle_deg = 90", "(0, 90)", NULL);
    expect_err(load_str(&d, "anchor:\n  slope_deg: 90\n"), SW_ERR_RANGE, "t.yaml:2:14: ",
               "anchor.slope_deg = 90", "[0, 90)", NULL);
    expect_err(load_str(&d, "anchor: {slope_holes_deg: [0, 45, 90]}\n"), SW_ERR_RANGE, "t.yaml:1:35: ",
               "anchor.slope_holes_deg[2] = 90", NULL);
    expect_err(load_str(&d, "anchor: {slope_holes_deg: [0, 15, 7.5]}\n"), SW_ERR_RANGE, "t.yaml:1:35: ",
               "anchor.slope_holes_deg must be strictly ascending", "7.5 after 15", NULL);
    expect_err(load_str(&d, "anchor: {slope_holes_deg: 15}\n"), SW_ERR_PARSE, "t.yaml:1:27: ",
               "anchor.slope_holes_deg", "expected a sequence", NULL);
    expect_err(load_str(&d, "anchor: {slope_holes_deg: []}\n"), SW_ERR_RANGE, "t.yaml:1:27: ",
               "anchor.slope_holes_deg", NULL);
    expect_err(load_str(&d, "anchor: {slope_holes_deg: [0,1,2,3,4,5,6,7,8,9,10,11,12,13,14,15,16]}\n"),
               SW_ERR_LIMIT, "t.yaml:1:27: ", "anchor.slope_holes_deg", "17", "at most 16", NULL);
    /* types */
    expect_err(load_str(&d, "mass_g: true\n"), SW_ERR_PARSE, "t.yaml:1:9: ", "mass_g", "boolean", NULL);
    expect_err(load_str(&d, "mass_g: ~\n"), SW_ERR_PARSE, "t.yaml:1:9: ", "mass_g", "null", NULL);
    expect_err(load_str(&d, "mass_g:\n"), SW_ERR_PARSE, "t.yaml:1:1: ", "mass_g", "null", NULL);
    expect_err(load_str(&d, "mass_g: 245 g\n"), SW_ERR_PARSE, "t.yaml:1:9: ", "mass_g", "'245 g'", NULL);
    expect_err(load_str(&d, "mass_g: 245g\n"), SW_ERR_PARSE, "t.yaml:1:9: ", "mass_g", NULL);
    expect_err(load_str(&d, "mass_g: 0x10\n"), SW_ERR_PARSE, "t.yaml:1:9: ", "mass_g", NULL);
    expect_err(load_str(&d, "mass_g: \"245\"\n"), SW_ERR_PARSE, "t.yaml:1:10: ", "mass_g", "string", NULL);
    expect_err(load_str(&d, "mass_g: !!str 245\n"), SW_ERR_PARSE, "t.yaml:1:15: ", "mass_g", NULL);
    expect_err(load_str(&d, "mass_g: [245]\n"), SW_ERR_PARSE, "t.yaml:1:9: ", "mass_g", "sequence", NULL);
    expect_err(load_str(&d, "a: &x 1\nmass_g: *x\n"), SW_ERR_PARSE, "t.yaml:1:1: ", "unknown key 'a'", NULL);
    expect_err(load_str(&d, "mass_g: &x 1\nrod: {coils: *x}\n"), SW_ERR_PARSE, "t.yaml:2:15: ", "rod.coils",
               "alias", NULL);
    expect_err(load_str(&d, "rod: [1, 2]\n"), SW_ERR_PARSE, "t.yaml:1:6: ", "section 'rod'", "mapping", NULL);
    expect_err(load_str(&d, "- 1\n- 2\n"), SW_ERR_PARSE, "t.yaml:1:1: ", "mapping", NULL);
    expect_err(load_str(&d, "245\n"), SW_ERR_PARSE, "t.yaml:1:1: ", "mapping", NULL);
    expect_err(load_str(&d, "name: a/b\n"), SW_ERR_PARSE, "t.yaml:1:7: ", "name 'a/b'", NULL);
    expect_err(load_str(&d, "name: 0123456789012345678901234567890123456789012345678901234567890123456789\n"),
               SW_ERR_LIMIT, "t.yaml:1:7: ", "name", NULL);
    /* keys */
    expect_err(load_str(&d, "rods:\n  coils: 2\n"), SW_ERR_PARSE, "t.yaml:1:1: ", "unknown key 'rods'",
               "did you mean 'rod'?", NULL);
    expect_err(load_str(&d, "helix_angle_deg: 60\n"), SW_ERR_PARSE, "t.yaml:1:1: ",
               "did you mean 'rod.helix_angle_deg'?", NULL);
    expect_err(load_str(&d, "shell:\n  outer_diameter: 40\n"), SW_ERR_PARSE, "t.yaml:2:3: ",
               "unknown key 'shell.outer_diameter'", "did you mean 'shell.outer_diameter_mm'?", NULL);
    expect_err(load_str(&d, "rod:\n  length: 350\n"), SW_ERR_PARSE, "t.yaml:2:3: ", "unknown key 'rod.length'",
               "did you mean 'rod.length_mm'?", NULL);
    expect_err(load_str(&d, "zeta_N_per_cm3: 0.33\n"), SW_ERR_PARSE, "t.yaml:1:1: ", "is this a terrain file?", NULL);
    expect_err(load_str(&d, "rod.coils: 2\n"), SW_ERR_PARSE, "t.yaml:1:1: ", "'rod.coils'", "nested", NULL);
    expect_err(load_str(&d, "rod: {coils: 2}\nrod: {coils: 3}\n"), SW_ERR_PARSE, "t.yaml:2:1: ",
               "duplicate key 'rod'", NULL);
    expect_err(load_str(&d, "mass_g: 1\nmass_g: 2\n"), SW_ERR_PARSE, "t.yaml:2:1: ", "duplicate key 'mass_g'",
               NULL);
    /* syntax, documents, encoding */
    expect_err(load_str(&d, "rod: {coils: 2, length_mm: 350\n"), SW_ERR_PARSE, "t.yaml:2:1: ", NULL);
    expect_err(load_str(&d, "rod:\n  coils: 2\n\tlength_mm: 3\n"), SW_ERR_PARSE, "t.yaml:3:2: ", "tab", NULL);
    expect_err(load_str(&d, "mass_g: 1\n---\nmass_g: 2\n"), SW_ERR_PARSE, "t.yaml:3:1: ", "second YAML document",
               NULL);
    expect_err(load_str(&d, "name: caf\xff\n"), SW_ERR_PARSE, "t.yaml:1:10: ", "UTF-8", NULL);
    expect_err(load_str(&d, "# nothing but a comment\n\n"), SW_ERR_PARSE, "t.yaml: ", "empty", NULL);
    expect_err(sw_design_load_string(&d, "", 0, "e.yaml"), SW_ERR_PARSE, "e.yaml: ", "empty", NULL);
    /* validation after loading: "file: " and the numbers */
    expect_err(load_str(&d, "motor: {stall_torque_Nm: 0.1}\n"), SW_ERR_RANGE, "t.yaml: motor", NULL);
}

/* A failed load leaves *out untouched. */
static void test_failed_load_keeps_out(void **state)
{
    (void)state;
    sw_design d, before;
    memset(&d, 0x5a, sizeof d);
    memcpy(&before, &d, sizeof d);
    assert_int_not_equal(load_str(&d, "rod: {coils: 3}\nmass_g: -1\n"), SW_OK);
    assert_memory_equal(&d, &before, sizeof d);
}

static void test_oversize(void **state)
{
    (void)state;
    char path[] = "/tmp/sw_test_io_big_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    FILE *f = fdopen(fd, "wb");
    assert_non_null(f);
    /* a sparse file one byte over the limit */
    fputs("mass_g: 1\n", f);
    assert_int_equal(fseek(f, (long)SW_MAX_INPUT_BYTES, SEEK_SET), 0);
    fputc('\n', f);
    fclose(f);
    sw_design d;
    sw_terrain t;
    expect_err(sw_design_load(&d, path), SW_ERR_IO, path, "larger than", NULL);
    expect_err(sw_terrain_load(&t, path), SW_ERR_IO, path, "larger than", NULL);
    unlink(path);
}

/* libfyaml must not print: its diagnostics go into the message. */
static void test_quiet(void **state)
{
    (void)state;
    char path[] = "/tmp/sw_test_io_err_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    fflush(stderr);
    int saved = dup(2);
    dup2(fd, 2);
    sw_design d;
    sw_terrain t;
    int st1 = sw_design_load(&d, data("bad_syntax.yaml"));
    int st2 = load_str(&d, "rod: {coils: [1, 2}\n");
    int st3 = tload_str(&t, "C: [\n");
    fflush(stderr);
    dup2(saved, 2);
    close(saved);
    off_t size = lseek(fd, 0, SEEK_END);
    close(fd);
    unlink(path);
    assert_int_equal(st1, SW_ERR_PARSE);
    assert_int_equal(st2, SW_ERR_PARSE);
    assert_int_equal(st3, SW_ERR_PARSE);
    assert_int_equal((int)size, 0);
}

/* ---- terrains --------------------------------------------------------------- */

static void test_terrain_files(void **state)
{
    (void)state;
    sw_terrain t, p;
    /* own coefficients */
    int st = sw_terrain_load(&t, data("terrain_own.yaml"));
    if (st) print_error("%s\n", sw_errmsg());
    assert_int_equal(st, SW_OK);
    assert_string_equal(t.name, "test-own");
    assert_int_equal(t.has_coefficients, 1);
    assert_true(t.zeta == 0.0);
    assert_true(t.coef[SW_A00] == 0.1 * 1e6);
    assert_true(t.coef[SW_C11] == -0.03 * 1e6);
    assert_true(t.coef[SW_CM11] == 0.004 * 1e6);
    assert_true(t.C == 2.5);
    assert_true(t.gamma0 == 12.5 * SW_DEG);
    assert_true(t.rho_c == 1234.5);
    assert_int_equal(t.dh_mode, SW_DH_FRONT);
    sw_terrain_default(&p);
    assert_true(t.lambda == p.lambda); /* left out: glass-beads-1mm's */
    assert_true(t.dh_k == p.dh_k);
    /* zeta, defaults, name from the file */
    st = sw_terrain_load(&t, data("terrain_zeta.yaml"));
    if (st) print_error("%s\n", sw_errmsg());
    assert_int_equal(st, SW_OK);
    assert_string_equal(t.name, "terrain_zeta");
    assert_int_equal(t.has_coefficients, 0);
    assert_true(t.zeta == 0.41 * 1e6);
    for (int i = 0; i < SW_NCOEF; i++) assert_true(t.coef[i] == 0.41 * 1e6 * sw_generic_coef[i]);
    assert_true(t.lambda == 0.5);
    assert_true(t.dh_k == 0.75);
    assert_int_equal(t.dh_mode, SW_DH_OFF);
    assert_true(t.C == p.C);
    assert_non_null(strstr(t.source, "terrain_zeta.yaml"));
    /* the example files shipped in designs/terrains */
    st = sw_terrain_load(&t, src_path("designs/terrains/poppy-seeds-cp.yaml"));
    if (st) print_error("%s\n", sw_errmsg());
    assert_int_equal(st, SW_OK);
    assert_int_equal(sw_terrain_preset(&p, "poppy-seeds-cp"), SW_OK);
    snprintf(p.name, sizeof p.name, "%s", t.name);
    assert_int_equal(terrain_diff(&t, &p), 0);
    st = sw_terrain_load(&t, src_path("designs/terrains/glass-beads-1mm.yaml"));
    if (st) print_error("%s\n", sw_errmsg());
    assert_int_equal(st, SW_OK);
    assert_true(t.zeta == 0.33 * 1e6);
    assert_true(t.gamma0 == 13.8 * SW_DEG);
    sw_terrain_default(&p); /* the file holds the preset's values */
    assert_int_equal(t.dh_mode, SW_DH_FRONT);
    assert_int_equal(t.dh_mode, p.dh_mode);
    assert_true(t.dh_k == p.dh_k);
    assert_true(t.wall_friction == 16.0 * SW_DEG);
    snprintf(p.name, sizeof p.name, "%s", t.name);
    snprintf(p.source, sizeof p.source, "%s", t.source);
    assert_int_equal(terrain_diff(&t, &p), 0);
}

static void test_terrain_bad(void **state)
{
    (void)state;
    sw_terrain t;
    char pos[1100];
    snprintf(pos, sizeof pos, "%s:3:1: ", data("terrain_both.yaml"));
    expect_err(sw_terrain_load(&t, data("terrain_both.yaml")), SW_ERR_PARSE, pos, "either zeta_N_per_cm3",
               "not both", "line 2, column 1", NULL);
    expect_err(tload_str(&t, "coefficients: {A00: 0.1}\n"), SW_ERR_PARSE, "t.yaml:1:15: ", "missing A10 B11",
               "D10", NULL);
    expect_err(tload_str(&t, "coefficients:\n  B-11: 0.02\n"), SW_ERR_PARSE, "t.yaml:2:3: ",
               "unknown key 'coefficients.B-11'", "did you mean 'coefficients.Bm11'?", NULL);
    expect_err(tload_str(&t, "coefficients: 0.3\n"), SW_ERR_PARSE, "t.yaml:1:15: ", "coefficients", NULL);
    expect_err(tload_str(&t, "zeta: 0.3\n"), SW_ERR_PARSE, "t.yaml:1:1: ", "unknown key 'zeta'",
               "did you mean 'zeta_N_per_cm3'?", NULL);
    expect_err(sw_terrain_load(&t, src_path("designs/huang2023.yaml")), SW_ERR_PARSE, "huang2023.yaml:", "'rod'",
               "is this a design file?", NULL);
    expect_err(tload_str(&t, "A00: 0.3\n"), SW_ERR_PARSE, "t.yaml:1:1: ", "coefficients", NULL);
    expect_err(tload_str(&t, "dh_mode: rare\n"), SW_ERR_PARSE, "t.yaml:1:10: ", "dh_mode 'rare'",
               "did you mean 'rear'?", NULL);
    expect_err(tload_str(&t, "gamma0_deg: 95\n"), SW_ERR_RANGE, "t.yaml:1:13: ", "gamma0_deg = 95", NULL);
    expect_err(tload_str(&t, "zeta_N_per_cm3: -1\n"), SW_ERR_RANGE, "t.yaml:1:17: ", "zeta_N_per_cm3 = -1",
               NULL);
    expect_err(tload_str(&t, "C: .nan\n"), SW_ERR_RANGE, "t.yaml:1:4: ", "C", "finite", NULL);
    expect_err(tload_str(&t, "lambda: yes\n"), SW_ERR_PARSE, "t.yaml:1:9: ", "lambda", "'yes'", NULL);
    expect_err(tload_str(&t, "dh_k: 1\ndh_k: 2\n"), SW_ERR_PARSE, "t.yaml:2:1: ", "duplicate key 'dh_k'", NULL);
    /* validation after loading: no bearing */
    expect_err(tload_str(&t, "coefficients: {A00: -0.1, A10: 0, B11: 0, B01: 0, Bm11: 0, C11: 0, C01: 0, Cm11: 0, "
                             "D10: 0}\n"),
               SW_ERR_RANGE, "t.yaml: ", "not positive", NULL);
    expect_err(sw_terrain_load(&t, data("no-such-terrain.yaml")), SW_ERR_IO, "cannot open", NULL);
}

static void test_terrain_roundtrip(void **state)
{
    (void)state;
    sw_terrain t;
    assert_int_equal(sw_terrain_preset(&t, "poppy-seeds-lp"), SW_OK);
    terrain_roundtrip(&t);
    assert_int_equal(sw_terrain_preset(&t, "poppy-seeds-cp"), SW_OK);
    terrain_roundtrip(&t);
    assert_int_equal(sw_terrain_load(&t, data("terrain_own.yaml")), SW_OK);
    terrain_roundtrip(&t);
    assert_int_equal(sw_terrain_load(&t, data("terrain_zeta.yaml")), SW_OK);
    terrain_roundtrip(&t);
    assert_int_equal(tload_str(&t, "name: x\nsource: \"a \\\"quoted\\\" source: with # and \\\\\"\n"), SW_OK);
    assert_string_equal(t.source, "a \"quoted\" source: with # and \\");
    terrain_roundtrip(&t);
}

/* The built-in default preset through a file, to the bit. */
static void test_terrain_roundtrip_glass_beads(void **state)
{
    (void)state;
    sw_terrain t;
    sw_terrain_default(&t);
    terrain_roundtrip(&t);
}

static void test_terrain_resolve(void **state)
{
    (void)state;
    sw_terrain t;
    assert_int_equal(sw_terrain_resolve(&t, "glass-beads-1mm"), SW_OK);
    assert_string_equal(t.name, "glass-beads-1mm");
    assert_int_equal(sw_terrain_resolve(&t, "poppy-seeds-lp"), SW_OK);
    assert_int_equal(t.has_coefficients, 1);
    assert_int_equal(sw_terrain_resolve(&t, data("terrain_own.yaml")), SW_OK);
    assert_string_equal(t.name, "test-own");
    expect_err(sw_terrain_resolve(&t, "nosuch"), SW_ERR_INVALID, "unknown terrain 'nosuch'", "and no such file",
               NULL);
    expect_err(sw_terrain_resolve(&t, "poppy-seeds-l"), SW_ERR_INVALID, "did you mean 'poppy-seeds-lp'?",
               "and no such file", NULL);
    /* an existing file with an error reports the file's error */
    char pos[1100];
    snprintf(pos, sizeof pos, "%s:3:1: ", data("terrain_both.yaml"));
    expect_err(sw_terrain_resolve(&t, data("terrain_both.yaml")), SW_ERR_PARSE, pos, NULL);
}

/* A terrain file's provenance keeps its whole path (issue 19, finding 15:
 * it was cut at 80 characters, so a checkout in a deep folder lost the file
 * name, and this file's own check above failed there): a folder 200+
 * characters deep, the file read from it, its path whole in the source. */
static void test_terrain_source_long_path(void **state)
{
    (void)state;
    char dir[512];
    snprintf(dir, sizeof dir, "/tmp/sw_test_io_XXXXXX");
    assert_non_null(mkdtemp(dir));
    char deep[512], path[600];
    snprintf(deep, sizeof deep, "%s", dir);
    while (strlen(deep) < 200) {
        size_t n = strlen(deep);
        snprintf(deep + n, sizeof deep - n, "/a-folder-with-a-long-name");
        assert_int_equal(mkdir(deep, 0700), 0);
    }
    snprintf(path, sizeof path, "%s/terrain_zeta.yaml", deep);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("zeta_N_per_cm3: 0.41\n", f);
    assert_int_equal(fclose(f), 0);
    sw_terrain t;
    assert_int_equal(sw_terrain_load(&t, path), SW_OK);
    assert_true(strlen(path) > 200);
    if (!strstr(t.source, path)) fail_msg("source '%s' lacks the path '%s'", t.source, path);
    assert_non_null(strstr(t.source, "keys not given there take"));
    unlink(path);
    /* remove the folders, deepest first */
    while (strlen(deep) > strlen(dir)) {
        rmdir(deep);
        *strrchr(deep, '/') = '\0';
    }
    rmdir(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_huang2023_file_is_default),
        cmocka_unit_test(test_partial_keeps_defaults),
        cmocka_unit_test(test_json_input),
        cmocka_unit_test(test_empty_mapping_is_default),
        cmocka_unit_test(test_design_roundtrip),
        cmocka_unit_test(test_design_write_content),
        cmocka_unit_test(test_bad_files),
        cmocka_unit_test(test_bad_values),
        cmocka_unit_test(test_failed_load_keeps_out),
        cmocka_unit_test(test_oversize),
        cmocka_unit_test(test_quiet),
        cmocka_unit_test(test_terrain_files),
        cmocka_unit_test(test_terrain_bad),
        cmocka_unit_test(test_terrain_roundtrip),
        cmocka_unit_test(test_terrain_roundtrip_glass_beads),
        cmocka_unit_test(test_terrain_resolve),
        cmocka_unit_test(test_terrain_source_long_path),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
