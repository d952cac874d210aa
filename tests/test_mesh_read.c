/* Tests of the mesh reader's routes (src/model/stl.c, mesh.c; issue 18):
 * binary STL by sidewind's own reader against assimp's import of the same
 * file (sw__mesh_load with use_assimp: the reader as it was before the
 * fast path), and the same body written as ASCII STL, OBJ, PLY (ASCII and
 * binary) and OFF, read through assimp by their extension.  The reference
 * of each check is another route to the same triangles: the other reader,
 * the floats written, or the same body in another format; the tolerances
 * are stated where they are not zero.  Error cases: the fast path must give
 * the status and the message the assimp path gives (and did before).
 * A file of its own: tests/test_mesh.c (the force, the STL checks) is past
 * 1100 lines. */
#define _POSIX_C_SOURCE 200809L

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "model/assimp.h"
#include "model/stl.h"
#include "sidewind/sidewind.h"

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static char tmpdir[512];

static int group_setup(void **state)
{
    (void)state;
    const char *base = getenv("TMPDIR");
    snprintf(tmpdir, sizeof tmpdir, "%s/sw_test_mesh_read_XXXXXX", (base && *base) ? base : "/tmp");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static char made[64][600];
static int nmade;

static const char *tpath(const char *name)
{
    static char p[8][600];
    static int k;
    k = (k + 1) % 8;
    snprintf(p[k], sizeof p[k], "%s/%s", tmpdir, name);
    int seen = 0;
    for (int i = 0; i < nmade; i++) seen |= !strcmp(made[i], p[k]);
    if (!seen && nmade < 64) snprintf(made[nmade++], sizeof made[0], "%s", p[k]);
    return p[k];
}

static int group_teardown(void **state)
{
    (void)state;
    for (int i = 0; i < nmade; i++) remove(made[i]);
    rmdir(tmpdir);
    return 0;
}

/* ------------------------------------------------------------------ */
/* a body and its files                                                 */

/* A triangle soup of floats (the files' precision), in mm: an ellipsoid
 * (semi-axes 20, 12, 8 mm) centred at (3, -2, 1), outward winding. */
typedef struct {
    float *v;
    size_t n;
} soup;

static soup ellipsoid(int nlon, int nlat)
{
    soup s = {malloc(sizeof(float) * 9 * 2 * (size_t)nlon * (size_t)nlat), 0};
    assert_non_null(s.v);
    const double a = 20, b = 12, c = 8, o[3] = {3, -2, 1};
    for (int i = 0; i < nlat; i++)
        for (int j = 0; j < nlon; j++) {
            double p[4][3];
            for (int q = 0; q < 4; q++) {
                int ii = i + (q >> 1), jj = j + (q & 1);
                double th = M_PI * ii / nlat, ph = 2 * M_PI * jj / nlon;
                p[q][0] = o[0] + a * sin(th) * cos(ph);
                p[q][1] = o[1] + b * sin(th) * sin(ph);
                p[q][2] = o[2] + c * cos(th);
            }
            /* (th, ph) -> outward: ph x th ... the order 0, 2, 1 / 1, 2, 3
             * points outward (checked by the volume below) */
            const int tri[2][3] = {{0, 2, 1}, {1, 2, 3}};
            for (int t = 0; t < 2; t++) {
                if ((i == 0 && t == 0) || (i == nlat - 1 && t == 1)) continue; /* the poles' slivers */
                for (int k = 0; k < 3; k++)
                    for (int d = 0; d < 3; d++) s.v[9 * s.n + 3 * (size_t)k + (size_t)d] = (float)p[tri[t][k]][d];
                s.n++;
            }
        }
    return s;
}

static void put_u32(FILE *f, uint32_t x)
{
    for (int k = 0; k < 4; k++) fputc((int)((x >> (8 * k)) & 0xff), f);
}

static void put_f32(FILE *f, float x)
{
    uint32_t u;
    memcpy(&u, &x, 4);
    put_u32(f, u);
}

static void write_binary_stl(const char *path, const soup *s)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    char head[80];
    memset(head, ' ', sizeof head);
    memcpy(head, "solid test_mesh_read", 20);
    fwrite(head, 1, 80, f);
    put_u32(f, (uint32_t)s->n);
    for (size_t i = 0; i < s->n; i++) {
        for (int k = 0; k < 3; k++) put_f32(f, 0.0f);
        for (int k = 0; k < 9; k++) put_f32(f, s->v[9 * i + (size_t)k]);
        fputc(0, f);
        fputc(0, f);
    }
    assert_int_equal(fclose(f), 0);
}

enum { F_ASCII_STL, F_OBJ, F_PLY_ASCII, F_PLY_BINARY, F_OFF };

/* The soup in another format, three vertices of its own a triangle (the
 * text formats with %.9g: the float back exactly, read by strtof). */
static void write_other(const char *path, const soup *s, int fmt)
{
    FILE *f = fopen(path, fmt == F_PLY_BINARY ? "wb" : "w");
    assert_non_null(f);
    size_t n = s->n;
    if (fmt == F_ASCII_STL) fprintf(f, "solid t\n");
    if (fmt == F_PLY_ASCII || fmt == F_PLY_BINARY)
        fprintf(f, "ply\nformat %s 1.0\nelement vertex %zu\nproperty float x\nproperty float y\n"
                   "property float z\nelement face %zu\nproperty list uchar int vertex_indices\nend_header\n",
                fmt == F_PLY_ASCII ? "ascii" : "binary_little_endian", 3 * n, n);
    if (fmt == F_OFF) fprintf(f, "OFF\n%zu %zu 0\n", 3 * n, n);
    if (fmt == F_OBJ) fprintf(f, "# test_mesh_read\no body\n");
    for (size_t i = 0; i < n; i++) {
        if (fmt == F_ASCII_STL) fprintf(f, "facet normal 0 0 0\nouter loop\n");
        for (int k = 0; k < 3; k++) {
            const float *p = s->v + 9 * i + 3 * (size_t)k;
            if (fmt == F_PLY_BINARY) {
                for (int d = 0; d < 3; d++) put_f32(f, p[d]);
                continue;
            }
            fprintf(f, "%s%.9g %.9g %.9g\n", fmt == F_ASCII_STL ? "vertex " : fmt == F_OBJ ? "v " : "",
                    (double)p[0], (double)p[1], (double)p[2]);
        }
        if (fmt == F_ASCII_STL) fprintf(f, "endloop\nendfacet\n");
    }
    for (size_t i = 0; i < n && fmt != F_ASCII_STL; i++) {
        unsigned long a = 3 * (unsigned long)i;
        if (fmt == F_OBJ) fprintf(f, "f %lu %lu %lu\n", a + 1, a + 2, a + 3);
        else if (fmt == F_PLY_BINARY) {
            fputc(3, f);
            for (int k = 0; k < 3; k++) put_u32(f, (uint32_t)(a + (unsigned long)k));
        } else fprintf(f, "3 %lu %lu %lu\n", a, a + 1, a + 2);
    }
    if (fmt == F_ASCII_STL) fprintf(f, "endsolid t\n");
    assert_int_equal(fclose(f), 0);
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

static sw_mesh load(const char *path, int use_assimp)
{
    sw_mesh m;
    int st = sw__mesh_load(&m, path, 1e-3, use_assimp);
    if (st) fail_msg("loading %s: %s", path, sw_errmsg());
    return m;
}

/* The force in an oblique motion with a turn (no facet edge-on), the body
 * half in the sand. */
static sw_body_force force_of(const sw_mesh *m)
{
    sw_terrain t;
    sw_terrain_default(&t);
    sw_rigid_motion mo = {{0.004, 0.010, -0.003}, {0.2, -0.1, 0.3}, {0.003, -0.002, 0.001}};
    sw_body_force bf;
    if (sw_mesh_force(&bf, m, &mo, &t, 0.002)) fail_msg("force: %s", sw_errmsg());
    return bf;
}

static double volume(const sw_mesh *m)
{
    double v = 0;
    for (size_t i = 0; i < m->n_tri; i++) {
        const double *a = m->xyz + 9 * i, *b = a + 3, *c = a + 6;
        v += (a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
              a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0;
    }
    return v;
}

/* ------------------------------------------------------------------ */
/* same triangles, same force                                           */

static void test_binary_fast_equals_assimp(void **state)
{
    (void)state;
    soup s = ellipsoid(96, 48);
    const char *p = tpath("body.stl");
    write_binary_stl(p, &s);
    sw_mesh fast = load(p, 0), ai = load(p, 1);
    assert_int_equal(fast.n_tri, s.n);
    assert_int_equal(ai.n_tri, s.n);
    /* the written floats, in order, exactly (float -> double is exact,
     * the scale 1e-3 applied by one multiplication in both readers) */
    for (size_t i = 0; i < 9 * s.n; i++)
        if (fast.xyz[i] != (double)s.v[i] * 1e-3) fail_msg("fast reader: value %zu", i);
    assert_memory_equal(fast.xyz, ai.xyz, 9 * s.n * sizeof(double));
    /* outward: the ellipsoid's volume 4/3 pi a b c (m^3) within the
     * polyhedron's inscribed deficit (< 1 % at 96 x 48) */
    double v = volume(&fast), want = 4.0 / 3.0 * M_PI * 20e-3 * 12e-3 * 8e-3;
    assert_true(v > 0.99 * want && v < want);
    /* the same triangles give the same force bit for bit */
    sw_body_force a = force_of(&fast), b = force_of(&ai);
    assert_memory_equal(&a, &b, sizeof a);
    assert_true(a.elements_active > 0 && a.elements_active < a.elements_total);
    /* under a name assimp does not know, and under another format's name:
     * STL by its content, the fast reader */
    const char *q = tpath("body.data"), *r = tpath("body-stl.obj");
    write_binary_stl(q, &s);
    write_binary_stl(r, &s);
    sw_mesh mq = load(q, 0), mr = load(r, 0);
    assert_memory_equal(mq.xyz, fast.xyz, 9 * s.n * sizeof(double));
    assert_memory_equal(mr.xyz, fast.xyz, 9 * s.n * sizeof(double));
    sw_mesh_free(&mq);
    sw_mesh_free(&mr);
    sw_mesh_free(&fast);
    sw_mesh_free(&ai);
    free(s.v);
}

static void test_formats_same_triangles(void **state)
{
    (void)state;
    soup s = ellipsoid(48, 24);
    const char *pb = tpath("ref.stl");
    write_binary_stl(pb, &s);
    sw_mesh ref = load(pb, 0);
    sw_body_force fr = force_of(&ref);
    static const struct {
        int fmt;
        const char *name;
    } cases[] = {{F_ASCII_STL, "t_ascii.stl"}, {F_OBJ, "t.obj"}, {F_PLY_ASCII, "t_ascii.ply"},
                 {F_PLY_BINARY, "t_bin.ply"},  {F_OFF, "t.off"}};
    for (size_t c = 0; c < sizeof cases / sizeof cases[0]; c++) {
        const char *p = tpath(cases[c].name);
        write_other(p, &s, cases[c].fmt);
        sw_mesh m = load(p, 0);
        if (m.n_tri != ref.n_tri) fail_msg("%s: %zu triangles, want %zu", cases[c].name, m.n_tri, ref.n_tri);
        /* the same vertices in the same order: the binary formats exactly;
         * the text ones through assimp's fast_atof, which is not always
         * correctly rounded (test_mesh: a few float ulps, 4e-7 relative) */
        int exact = cases[c].fmt == F_PLY_BINARY;
        double maxrel = 0;
        for (size_t i = 0; i < 9 * m.n_tri; i++) {
            double d = fabs(m.xyz[i] - ref.xyz[i]), rel = d / (fabs(ref.xyz[i]) + 1e-12);
            if (rel > maxrel) maxrel = rel;
            if (exact ? d != 0 : d > 4e-7 * fabs(ref.xyz[i]) + 1e-15)
                fail_msg("%s: value %zu: %.9g vs %.9g", cases[c].name, i, m.xyz[i], ref.xyz[i]);
        }
        /* the force: bit for bit when the vertices are; else within 1e-5 of
         * the largest component: the vertices moved by <= 4e-7 relative
         * (1e-8 m on a 20 mm body), which moves the clipped areas and
         * depths (2 mm of immersion: 5e-6 relative at most) and the
         * normals by the same order; no facet is edge-on to this motion */
        sw_body_force f = force_of(&m);
        double scale = fmax(fabs(fr.force[0]), fmax(fabs(fr.force[1]), fabs(fr.force[2])));
        for (int k = 0; k < 3; k++) {
            double tol = maxrel == 0 ? 0 : 1e-5 * scale;
            if (!(fabs(f.force[k] - fr.force[k]) <= tol))
                fail_msg("%s: force %d: %.12g vs %.12g", cases[c].name, k, f.force[k], fr.force[k]);
        }
        print_message("%-12s %zu triangles, largest relative vertex difference %.1e, Fz %.9g N (binary %.9g)\n",
                      cases[c].name, m.n_tri, maxrel, f.force[2], fr.force[2]);
        sw_mesh_free(&m);
    }
    sw_mesh_free(&ref);
    free(s.v);
}

/* OBJ quads (a box's faces) are split into triangles with the winding kept:
 * the force of the box pushed straight down is the plate's closed form of
 * tests/cli_force.sh (zeta A d plus the speed term). */
static void test_obj_quads_box(void **state)
{
    (void)state;
    const char *p = tpath("box.obj");
    write_text(p, "v 0 0 -10\nv 20 0 -10\nv 0 30 -10\nv 20 30 -10\n"
                  "v 0 0 10\nv 20 0 10\nv 0 30 10\nv 20 30 10\n"
                  "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n");
    sw_mesh m = load(p, 0);
    assert_int_equal(m.n_tri, 12);
    assert_true(fabs(volume(&m) - 20e-3 * 30e-3 * 20e-3) < 1e-15); /* outward, exact box */
    sw_terrain t;
    sw_terrain_default(&t);
    sw_rigid_motion mo = {{0, 0, -1e-3}, {0, 0, 0}, {0, 0, 0}};
    sw_body_force bf;
    assert_int_equal(sw_mesh_force(&bf, &m, &mo, &t, 0.0), SW_OK);
    /* the cli test's figure with its terrain constants; 1e-6 as there */
    double want = 0.33e6 * (0.02 * 0.03) * 0.010 + 1.0 * 1500 * 1e-6 * (0.02 * 0.03);
    if (!(fabs(bf.force[2] - want) <= 1e-6 * want)) fail_msg("box Fz %.12g, want %.12g", bf.force[2], want);
    assert_int_equal(bf.elements_active, 2);
    sw_mesh_free(&m);
}

/* ------------------------------------------------------------------ */
/* errors                                                               */

/* Both routes refuse `path` with the same status and the same message. */
static void same_failure(const char *path, int status, const char *fragment)
{
    sw_mesh m = {7, NULL};
    int st = sw__mesh_load(&m, path, 1e-3, 0);
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", sw_errmsg());
    if (st != status) fail_msg("%s: status %s, want %s (%s)", path, sw_status_str(st), sw_status_str(status), msg);
    assert_int_equal(m.n_tri, 0);
    assert_null(m.xyz);
    if (!strstr(msg, fragment)) fail_msg("'%s' does not say '%s'", msg, fragment);
    int sa = sw__mesh_load(&m, path, 1e-3, 1);
    if (sa != st || strcmp(sw_errmsg(), msg) != 0)
        fail_msg("%s: the fast path says %s '%s', assimp %s '%s'", path, sw_status_str(st), msg, sw_status_str(sa),
                 sw_errmsg());
}

static void test_binary_errors_as_before(void **state)
{
    (void)state;
    soup s = ellipsoid(8, 4);
    const char *good = tpath("e_good.stl");
    write_binary_stl(good, &s);
    long long size = 84 + 50 * (long long)s.n;

    const char *p = tpath("e_trunc.stl");
    write_binary_stl(p, &s);
    assert_int_equal(truncate(p, (off_t)(size - 1)), 0);
    same_failure(p, SW_ERR_PARSE, "truncated binary STL");
    p = tpath("e_long.stl");
    write_binary_stl(p, &s);
    assert_int_equal(truncate(p, (off_t)(size + 50)), 0); /* one record too many */
    same_failure(p, SW_ERR_PARSE, "corrupt count or trailing data");
    p = tpath("e_empty.stl");
    write_text(p, "");
    same_failure(p, SW_ERR_PARSE, "file is empty");
    p = tpath("e_zero.stl");
    soup none = {s.v, 0};
    write_binary_stl(p, &none);
    same_failure(p, SW_ERR_PARSE, "zero triangles");

    /* non-finite values: in the middle of the file (the message names the
     * triangle), and a finite float that overflows once scaled */
    const float bad[3] = {NAN, INFINITY, -INFINITY};
    const char *names[3] = {"e_nan.stl", "e_inf.stl", "e_minf.stl"};
    for (int k = 0; k < 3; k++) {
        float keep = s.v[9 * 5 + 4];
        s.v[9 * 5 + 4] = bad[k];
        p = tpath(names[k]);
        write_binary_stl(p, &s);
        s.v[9 * 5 + 4] = keep;
        same_failure(p, SW_ERR_PARSE, "triangle 6 of");
        same_failure(p, SW_ERR_PARSE, "non-finite coordinate");
    }
    s.v[9 * 2 + 7] = 3e38f; /* finite as a float, 3e338 m once scaled */
    p = tpath("e_big.stl");
    write_binary_stl(p, &s);
    sw_mesh m;
    assert_int_equal(sw__mesh_load(&m, p, 1.0, 0), SW_OK);
    sw_mesh_free(&m);
    assert_int_equal(sw__mesh_load(&m, p, 1e300, 0), SW_ERR_PARSE);
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", sw_errmsg());
    assert_non_null(strstr(msg, "overflows after scaling"));
    assert_non_null(strstr(msg, "triangle 3 of"));
    assert_int_equal(sw__mesh_load(&m, p, 1e300, 1), SW_ERR_PARSE);
    assert_string_equal(sw_errmsg(), msg);
    free(s.v);
}

static void test_other_format_errors(void **state)
{
    (void)state;
    sw_mesh m = {7, NULL};
    const char *p = tpath("x_empty.obj");
    write_text(p, "");
    assert_int_equal(sw_mesh_load_stl(&m, p, 1e-3), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "empty"));
    p = tpath("x_lines.obj");
    write_text(p, "v 0 0 0\nv 1 0 0\nv 1 1 0\nl 1 2\nl 2 3\n");
    assert_int_equal(sw_mesh_load_stl(&m, p, 1e-3), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "face 1 has 2 vertices, not 3"));
    p = tpath("x_nan.obj");
    write_text(p, "v 0 0 0\nv 1 nan 0\nv 1 1 0\nf 1 2 3\n");
    /* assimp 5.2 reads "nan" as NaN: refused here as in STL */
    assert_int_equal(sw_mesh_load_stl(&m, p, 1e-3), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "triangle 1 of 1 has a non-finite coordinate"));
    p = tpath("x_garbage.ply");
    write_text(p, "this is not a ply file\n");
    assert_int_equal(sw_mesh_load_stl(&m, p, 1e-3), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "not a readable mesh (assimp: "));
    assert_int_equal(m.n_tri, 0);
    assert_null(m.xyz);
    /* OBJ text under a name no format claims: the STL diagnosis, which
     * says how other formats are recognised */
    p = tpath("x_obj.dat");
    write_text(p, "v 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
    assert_int_equal(sw_mesh_load_stl(&m, p, 1e-3), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "not an STL file: text that does not start with 'solid'"));
    assert_non_null(strstr(sw_errmsg(), "extension"));
}

/* ------------------------------------------------------------------ */
/* assimp missing (base/dynlib.c, issue 18)                             */

static const char *box_obj(void)
{
    const char *p = tpath("lazy_box.obj");
    write_text(p, "v 0 0 -10\nv 20 0 -10\nv 0 30 -10\nv 20 30 -10\n"
                  "v 0 0 10\nv 20 0 10\nv 0 30 10\nv 20 30 10\n"
                  "f 1 3 4 2\nf 5 6 8 7\nf 1 2 6 5\nf 3 7 8 4\nf 1 5 7 3\nf 2 4 8 6\n");
    return p;
}

static void *load_obj_thread(void *path)
{
    sw_mesh m;
    intptr_t st = sw__mesh_load(&m, path, 1e-3, 0);
    if (!st && m.n_tri != 12) st = -100;
    sw_mesh_free(&m);
    return (void *)st;
}

/* The loader pointed at a name that does not exist: an OBJ is refused with
 * SW_ERR_IO and a message that ends in the loader's own reason (dlerror()
 * of the same dlopen, asked here), the same on a second call (the failure
 * is kept, not retried); a binary STL still reads (it never needs assimp).
 * Pointed back at the real SONAME, four threads load at once and read the
 * box (12 triangles: its 6 quads split). */
static void test_assimp_missing(void **state)
{
    (void)state;
    const char *obj = box_obj(), *real = sw__assimp_lib.soname, *none = "libsidewind-test-no-such-library.so.0";
    soup s = ellipsoid(8, 5);
    const char *stl = tpath("lazy.stl");
    write_binary_stl(stl, &s);
    size_t n_written = s.n;
    free(s.v);
    assert_null(dlopen(none, RTLD_NOW | RTLD_LOCAL));
    char want[1024];
    snprintf(want, sizeof want, "reading OBJ meshes needs assimp (%s), which could not be loaded: %s", none, dlerror());

    sw__dynlib_test_reset(&sw__assimp_lib, none);
    char first[1024];
    for (int call = 0; call < 2; call++) {
        sw_mesh m = {7, NULL};
        int st = sw__mesh_load(&m, obj, 1e-3, 0);
        if (st != SW_ERR_IO) fail_msg("call %d: status %s, want SW_ERR_IO (%s)", call, sw_status_str(st), sw_errmsg());
        assert_int_equal(m.n_tri, 0);
        assert_null(m.xyz);
        if (call == 0) snprintf(first, sizeof first, "%s", sw_errmsg());
        else if (strcmp(sw_errmsg(), first)) fail_msg("second call says '%s', first '%s'", sw_errmsg(), first);
    }
    if (strcmp(first, want)) fail_msg("message '%s', want '%s'", first, want);
    assert_int_equal(sw__assimp_lib.state, -1);
    sw_mesh b = load(stl, 0);
    assert_int_equal(b.n_tri, n_written);
    sw_mesh_free(&b);
    assert_int_equal(sw__assimp_lib.state, -1); /* not tried again */

    sw__dynlib_test_reset(&sw__assimp_lib, real);
    pthread_t th[4];
    for (int i = 0; i < 4; i++) assert_int_equal(pthread_create(&th[i], NULL, load_obj_thread, (void *)obj), 0);
    for (int i = 0; i < 4; i++) {
        void *r;
        assert_int_equal(pthread_join(th[i], &r), 0);
        if (r) fail_msg("thread %d: status %ld", i, (long)(intptr_t)r);
    }
    assert_int_equal(sw__assimp_lib.state, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_binary_fast_equals_assimp),
        cmocka_unit_test(test_formats_same_triangles),
        cmocka_unit_test(test_obj_quads_box),
        cmocka_unit_test(test_binary_errors_as_before),
        cmocka_unit_test(test_other_format_errors),
        cmocka_unit_test(test_assimp_missing),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
