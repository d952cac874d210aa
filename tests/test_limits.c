/* Size limits (issue 8, docs/hardening.md): every size a user controls has
 * an upper bound that is accepted at the bound and refused one step past
 * it, with a message that names the limit; size arithmetic near the bounds
 * (and at absurd values such as INT_MAX or a 4-billion-triangle header)
 * does not overflow.  The bounds come from the public headers, so these
 * tests follow the limits if they are ever changed. */
#define _POSIX_C_SOURCE 200809L
#include <limits.h>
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

#include "sidewind/sidewind.h"

/* status st, and the message holds `what` */
static void expect_msg(int st, int want, const char *what)
{
    if (st != want || (what && !strstr(sw_errmsg(), what)))
        fail_msg("status %d (want %d), message '%s' (want '%s')", st, want, sw_errmsg(), what ? what : "");
}

/* ---- resolution ------------------------------------------------------------ */

/* need = 4 n_phi n_psi + 16 elements <= SW_MAX_ELEMENTS (steady.c); the
 * largest even n_phi with n_psi = 1 is accepted, the next even one is not. */
static void test_resolution(void **state)
{
    (void)state;
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    long max_phi = (long)((SW_MAX_ELEMENTS - 16) / 4) & ~1L;
    o.n_psi = 1;
    o.n_phi = (int)max_phi;
    expect_msg(sw_model_options_validate(&o), SW_OK, NULL);
    o.n_phi = (int)max_phi + 2;
    expect_msg(sw_model_options_validate(&o), SW_ERR_LIMIT, "the limit is");
    /* products far past int: computed in double, refused, not wrapped */
    o.n_phi = INT_MAX - 1;
    o.n_psi = 1024;
    expect_msg(sw_model_options_validate(&o), SW_ERR_LIMIT, "the limit is");
    /* n_psi has its own bound (1024 nodes per ring arc) */
    o.n_phi = 4;
    o.n_psi = 1024;
    expect_msg(sw_model_options_validate(&o), SW_OK, NULL);
    o.n_psi = 1025;
    expect_msg(sw_model_options_validate(&o), SW_ERR_RANGE, "n_psi <= 1024");
}

/* ---- design files ------------------------------------------------------------ */

static void holes_yaml(char *buf, size_t cap, int n)
{
    size_t l = (size_t)snprintf(buf, cap, "anchor:\n  slope_holes_deg: [");
    for (int i = 0; i < n; i++) l += (size_t)snprintf(buf + l, cap - l, "%s%d", i ? ", " : "", i);
    snprintf(buf + l, cap - l, "]\n");
}

static void test_slope_holes(void **state)
{
    (void)state;
    char y[512];
    sw_design d;
    holes_yaml(y, sizeof y, SW_MAX_SLOPE_HOLES);
    expect_msg(sw_design_load_string(&d, y, strlen(y), "holes.yaml"), SW_OK, NULL);
    assert_int_equal(d.n_slope_holes, SW_MAX_SLOPE_HOLES);
    holes_yaml(y, sizeof y, SW_MAX_SLOPE_HOLES + 1);
    expect_msg(sw_design_load_string(&d, y, strlen(y), "holes.yaml"), SW_ERR_LIMIT, "at most 16");
}

/* A text of exactly n bytes: "name: big" and a comment that fills it. */
static char *big_text(size_t n, const char *first_line)
{
    char *t = malloc(n);
    assert_non_null(t);
    size_t l = strlen(first_line);
    memcpy(t, first_line, l);
    t[l] = '#';
    memset(t + l + 1, 'x', n - l - 2);
    t[n - 1] = '\n';
    return t;
}

static void write_file(const char *path, const char *t, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(t, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

/* SW_MAX_INPUT_BYTES, for strings and files, designs, terrains and studies */
static void test_input_bytes(void **state)
{
    (void)state;
    const size_t N = SW_MAX_INPUT_BYTES;
    sw_design d;
    sw_terrain t;
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    char *txt = big_text(N + 1, "name: big\n");
    expect_msg(sw_design_load_string(&d, txt, N, "big.yaml"), SW_OK, NULL);
    assert_string_equal(d.name, "big");
    expect_msg(sw_design_load_string(&d, txt, N + 1, "big.yaml"), SW_ERR_IO, "larger than the limit");
    expect_msg(sw_terrain_load_string(&t, txt, N, "big.yaml"), SW_OK, NULL);
    expect_msg(sw_terrain_load_string(&t, txt, N + 1, "big.yaml"), SW_ERR_IO, "larger than the limit");

    char path[] = "/tmp/sw_test_limits_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    write_file(path, txt, N);
    expect_msg(sw_design_load(&d, path), SW_OK, NULL);
    write_file(path, txt, N + 1);
    expect_msg(sw_design_load(&d, path), SW_ERR_IO, "larger than the limit");
    free(txt);

    /* a study: the same bound (the study's keys, then the filler) */
    txt = big_text(N + 1, "objective: maximize speed\nvariables: {anchor.slope_deg: {min: 0, max: 30}}\n");
    expect_msg(sw_problem_load_string(s, txt, N, "big.yaml", NULL), SW_OK, NULL);
    expect_msg(sw_problem_load_string(s, txt, N + 1, "big.yaml", NULL), SW_ERR_IO, "larger than the limit");
    write_file(path, txt, N);
    expect_msg(sw_problem_load(s, path), SW_OK, NULL);
    write_file(path, txt, N + 1);
    expect_msg(sw_problem_load(s, path), SW_ERR_IO, "larger than the limit");
    free(txt);
    unlink(path);
    free(s);
}

/* ---- studies ------------------------------------------------------------------- */

/* The i-th numeric design key (continuous variables need numbers). */
static const sw_key_info *number_key(int i)
{
    for (size_t k = 0; k < sw_design_key_count(); k++) {
        const sw_key_info *ki = sw_design_key(k);
        if (ki->type == SW_KEY_NUMBER && i-- == 0) return ki;
    }
    return NULL;
}

static void test_study_counts(void **state)
{
    (void)state;
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    sw_problem_init(s);
    /* variables: SW_OPT_MAX_VARS accepted, one more refused */
    for (int i = 0; i <= SW_OPT_MAX_VARS; i++) {
        const sw_key_info *ki = number_key(i);
        assert_non_null(ki); /* the design has more number keys than the limit */
        double x;
        assert_int_equal(sw_design_get(&s->base, ki->key, &x), SW_OK);
        int st = sw_problem_add_range(s, ki->key, x, x); /* bounds are checked by validate, not here */
        expect_msg(st, i < SW_OPT_MAX_VARS ? SW_OK : SW_ERR_LIMIT, i < SW_OPT_MAX_VARS ? NULL : "at most 16 variables");
    }
    assert_int_equal(s->n_vars, SW_OPT_MAX_VARS);

    /* discrete values: SW_OPT_MAX_VALUES accepted, one more refused */
    sw_problem_init(s);
    double v[SW_OPT_MAX_VALUES + 1];
    for (int i = 0; i <= SW_OPT_MAX_VALUES; i++) v[i] = 0.25 * i; /* slopes 0 .. 16 deg */
    expect_msg(sw_problem_add_set(s, "anchor.slope_deg", SW_OPT_MAX_VALUES, v), SW_OK, NULL);
    expect_msg(sw_problem_add_set(s, "motor.speed_rps", SW_OPT_MAX_VALUES + 1, v + 1), SW_ERR_LIMIT, "give 1 to 64");

    /* constraints: the study's own are SW_OPT_MAX_CONSTRAINTS - 4 (4 slots
     * are kept for the implicit ones) */
    sw_problem_init(s);
    int own = SW_OPT_MAX_CONSTRAINTS - 4;
    for (int i = 0; i <= own; i++)
        expect_msg(sw_problem_add_constraint(s, "speed_mm_s", -1e9 + i, INFINITY), i < own ? SW_OK : SW_ERR_LIMIT,
                   i < own ? NULL : "at most 28 constraints");
    free(s);
}

/* the same counts through a study file, with the file's position */
static void test_study_file_counts(void **state)
{
    (void)state;
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    char y[4096];
    /* terrains: each must be a different one, so files t0.yaml, t1.yaml, ... */
    char dir[] = "/tmp/sw_test_limits_dir_XXXXXX";
    assert_non_null(mkdtemp(dir));
    for (int i = 0; i <= SW_OPT_MAX_TERRAINS; i++) {
        char p[128], t[64];
        snprintf(p, sizeof p, "%s/t%d.yaml", dir, i);
        int n = snprintf(t, sizeof t, "name: t%d\nzeta_N_per_cm3: %d\n", i, i + 1);
        write_file(p, t, (size_t)n);
    }
    for (int n = SW_OPT_MAX_TERRAINS; n <= SW_OPT_MAX_TERRAINS + 1; n++) {
        size_t l = (size_t)snprintf(y, sizeof y, "objective: maximize speed\n"
                                                 "variables: {anchor.slope_deg: {min: 0, max: 30}}\nterrains: [");
        for (int i = 0; i < n; i++) l += (size_t)snprintf(y + l, sizeof y - l, "%st%d.yaml", i ? ", " : "", i);
        snprintf(y + l, sizeof y - l, "]\n");
        int st = sw_problem_load_string(s, y, strlen(y), "t.yaml", dir);
        expect_msg(st, n <= SW_OPT_MAX_TERRAINS ? SW_OK : SW_ERR_LIMIT, n <= SW_OPT_MAX_TERRAINS ? NULL : "t.yaml:3:");
    }
    for (int i = 0; i <= SW_OPT_MAX_TERRAINS; i++) {
        char p[128];
        snprintf(p, sizeof p, "%s/t%d.yaml", dir, i);
        unlink(p);
    }
    rmdir(dir);
    for (int n = SW_OPT_MAX_VARS; n <= SW_OPT_MAX_VARS + 1; n++) {
        size_t l = (size_t)snprintf(y, sizeof y, "objective: maximize speed\nvariables:\n");
        sw_design d0;
        sw_design_default(&d0);
        for (int i = 0; i < n; i++) { /* each key fixed at the default's value: a valid one-value set */
            const sw_key_info *ki = number_key(i);
            assert_non_null(ki);
            char num[48];
            assert_int_equal(sw_design_format_number(num, sizeof num, &d0, ki->key), SW_OK);
            l += (size_t)snprintf(y + l, sizeof y - l, "  %s: [%s]\n", ki->key, num);
        }
        int st = sw_problem_load_string(s, y, strlen(y), "v.yaml", NULL);
        expect_msg(st, n <= SW_OPT_MAX_VARS ? SW_OK : SW_ERR_LIMIT, n <= SW_OPT_MAX_VARS ? NULL : "at most 16 variables");
    }
    /* a discrete set of SW_OPT_MAX_VALUES values, and one more */
    for (int n = SW_OPT_MAX_VALUES; n <= SW_OPT_MAX_VALUES + 1; n++) {
        size_t l = (size_t)snprintf(y, sizeof y, "objective: maximize speed\nvariables:\n  anchor.slope_deg: [");
        for (int i = 0; i < n; i++) l += (size_t)snprintf(y + l, sizeof y - l, "%s%g", i ? ", " : "", 0.25 * i);
        snprintf(y + l, sizeof y - l, "]\n");
        int st = sw_problem_load_string(s, y, strlen(y), "s.yaml", NULL);
        expect_msg(st, n <= SW_OPT_MAX_VALUES ? SW_OK : SW_ERR_LIMIT, n <= SW_OPT_MAX_VALUES ? NULL : "at most 64");
    }
    free(s);
}

static void test_max_evaluations(void **state)
{
    (void)state;
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    sw_problem_init(s);
    assert_int_equal(sw_problem_add_range(s, "anchor.slope_deg", 0, 30), SW_OK);
    s->max_evaluations = 100000000L;
    expect_msg(sw_problem_validate(s), SW_OK, NULL);
    s->max_evaluations = 100000001L;
    expect_msg(sw_problem_validate(s), SW_ERR_RANGE, "give 1 to 1e8");
    free(s);
}

/* ---- report and export options --------------------------------------------------- */

/* points = floor((to - from) / step) + 1 <= SW_REPORT_MAX_SWEEP; a step of
 * 1/16 deg keeps the division exact, so the count is not a rounding matter */
static void test_report_sweep(void **state)
{
    (void)state;
    sw_report_options o = SW_REPORT_OPTIONS_INIT;
    o.slope_from_deg = 0;
    o.slope_step_deg = 0.0625;
    o.slope_to_deg = 0.0625 * (SW_REPORT_MAX_SWEEP - 1);
    expect_msg(sw_report_options_validate(&o), SW_OK, NULL);
    o.slope_to_deg = 0.0625 * SW_REPORT_MAX_SWEEP;
    expect_msg(sw_report_options_validate(&o), SW_ERR_LIMIT, "at most 1001 per sweep");
}

static void test_parts_options(void **state)
{
    (void)state;
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.tolerance_mm = SW_PARTS_TOLERANCE_MIN_MM;
    expect_msg(sw_parts_options_validate(&o), SW_OK, NULL);
    o.tolerance_mm = nextafter(SW_PARTS_TOLERANCE_MIN_MM, 0);
    assert_int_not_equal(sw_parts_options_validate(&o), SW_OK);
    o.tolerance_mm = SW_PARTS_TOLERANCE_MAX_MM;
    expect_msg(sw_parts_options_validate(&o), SW_OK, NULL);
    o.tolerance_mm = nextafter(SW_PARTS_TOLERANCE_MAX_MM, 2);
    assert_int_not_equal(sw_parts_options_validate(&o), SW_OK);
    o = (sw_parts_options)SW_PARTS_OPTIONS_INIT;
    o.angle_deg = SW_PARTS_ANGLE_MIN_DEG;
    expect_msg(sw_parts_options_validate(&o), SW_OK, NULL);
    o.angle_deg = nextafter(SW_PARTS_ANGLE_MIN_DEG, 0);
    assert_int_not_equal(sw_parts_options_validate(&o), SW_OK);
}

/* ---- meshes --------------------------------------------------------------------------- */

/* A sparse binary STL whose header declares n triangles and whose size
 * matches (84 + 50 n bytes, nothing written but the header): the reader must
 * refuse it on the count before reading or allocating anything. */
static int sparse_stl(const char *path, uint32_t n)
{
    FILE *f = fopen(path, "wb");
    if (!f) return -1;
    unsigned char h[84] = {0};
    memcpy(h, "binary", 6);
    for (int i = 0; i < 4; i++) h[80 + i] = (unsigned char)(n >> (8 * i));
    int ok = fwrite(h, 1, 84, f) == 84 && fflush(f) == 0 &&
             ftruncate(fileno(f), (off_t)(84 + 50 * (long long)n)) == 0;
    fclose(f);
    return ok ? 0 : -1;
}

static void test_mesh_triangles(void **state)
{
    (void)state;
    char path[] = "/tmp/sw_test_limits_stl_XXXXXX";
    int fd = mkstemp(path);
    assert_true(fd >= 0);
    close(fd);
    sw_mesh m;
    /* one past the limit: 2.5 GB on paper, refused from the header */
    assert_int_equal(sparse_stl(path, (uint32_t)SW_MESH_MAX_TRIANGLES + 1), 0);
    expect_msg(sw_mesh_load_stl(&m, path, 1e-3), SW_ERR_LIMIT, "more than the limit of 50000000");
    assert_null(m.xyz);
    /* the largest count a header can hold: 84 + 50 x (2^32 - 1) bytes, whose
     * arithmetic overflows 32 bits (skipped where the file system cannot
     * hold a 214 GB sparse file) */
    if (sparse_stl(path, UINT32_MAX) == 0) {
        expect_msg(sw_mesh_load_stl(&m, path, 1e-3), SW_ERR_LIMIT, "4294967295 triangles");
        assert_null(m.xyz);
    }
    unlink(path);
    /* at the limit itself the reader would allocate 3.6 GB: not run here
     * (docs/hardening.md); a small mesh loads (tests/test_mesh.c) */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_resolution),      cmocka_unit_test(test_slope_holes),
        cmocka_unit_test(test_input_bytes),     cmocka_unit_test(test_study_counts),
        cmocka_unit_test(test_study_file_counts), cmocka_unit_test(test_max_evaluations),
        cmocka_unit_test(test_report_sweep),    cmocka_unit_test(test_parts_options),
        cmocka_unit_test(test_mesh_triangles),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
