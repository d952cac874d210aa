/* Tests of the STL reader and the rigid-body DRFM force (src/model/mesh.c).
 *
 * Every mesh is built here, written to a temporary STL file and read back
 * through sw_mesh_load_stl, so the reader is exercised too.  Reference values
 * come from routes independent of the element integral: SPEC §6, a 1-D
 * quadrature of the Li et al. stresses (sw_drfm_alpha, explicit angles and
 * trig) around the cylinder, closed forms for clipped triangles and boxes,
 * and symmetry.  Each tolerance is stated with its reason next to the check.
 *
 * Environment: SW_REFERENCE_DIR (the printed parts; tests that need them skip
 * with a message if it is absent), SW_SOURCE_DIR (tests/data/mesh). */
#define _POSIX_C_SOURCE 200809L

#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "base/internal.h"
#include "sidewind/sidewind.h"

/* ------------------------------------------------------------------ */
/* helpers                                                              */

#define CHECK_CLOSE(got, want, tol, what)                                                        \
    do {                                                                                         \
        double g_ = (got), w_ = (want), t_ = (tol);                                              \
        if (!(fabs(g_ - w_) <= t_))                                                              \
            fail_msg("%s: got %.12g, want %.12g (|diff| %.3g > tol %.3g)", what, g_, w_,       \
                     fabs(g_ - w_), t_);                                                         \
    } while (0)

static char tmpdir[512];

static int group_setup(void **state)
{
    (void)state;
    const char *base = getenv("TMPDIR");
    snprintf(tmpdir, sizeof tmpdir, "%s/sw_test_mesh_XXXXXX", (base && *base) ? base : "/tmp");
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
    for (int i = 0; i < nmade; i++) {
        struct stat st;
        if (stat(made[i], &st) == 0 && S_ISDIR(st.st_mode)) rmdir(made[i]);
        else remove(made[i]);
    }
    rmdir(tmpdir);
    return 0;
}

/* A growing triangle soup (file units). */
typedef struct {
    double *v;
    size_t n, cap;
} tris;

static void tri_add(tris *t, const double a[3], const double b[3], const double c[3])
{
    if (t->n == t->cap) {
        t->cap = t->cap ? 2 * t->cap : 256;
        t->v = realloc(t->v, t->cap * 9 * sizeof *t->v);
        assert_non_null(t->v);
    }
    double *d = t->v + 9 * t->n++;
    for (int k = 0; k < 3; k++) {
        d[k] = a[k];
        d[3 + k] = b[k];
        d[6 + k] = c[k];
    }
}

/* Add with the winding chosen so the normal points away from `in` (for
 * convex bodies); degenerate triangles are dropped. */
static void tri_add_out(tris *t, const double a[3], const double b[3], const double c[3], const double in[3])
{
    double u[3], w[3], n[3], g[3];
    for (int k = 0; k < 3; k++) {
        u[k] = b[k] - a[k];
        w[k] = c[k] - a[k];
        g[k] = (a[k] + b[k] + c[k]) / 3.0 - in[k];
    }
    n[0] = u[1] * w[2] - u[2] * w[1];
    n[1] = u[2] * w[0] - u[0] * w[2];
    n[2] = u[0] * w[1] - u[1] * w[0];
    double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (len == 0) return;
    if (n[0] * g[0] + n[1] * g[1] + n[2] * g[2] >= 0) tri_add(t, a, b, c);
    else tri_add(t, a, c, b);
}

static void tri_free(tris *t)
{
    free(t->v);
    t->v = NULL;
    t->n = t->cap = 0;
}

static void put_u32(FILE *f, uint32_t x)
{
    unsigned char b[4] = {(unsigned char)x, (unsigned char)(x >> 8), (unsigned char)(x >> 16),
                          (unsigned char)(x >> 24)};
    fwrite(b, 1, 4, f);
}

static void put_f32(FILE *f, double x)
{
    float v = (float)x;
    unsigned char b[4];
    memcpy(b, &v, 4); /* little-endian host (x86-64, aarch64) */
    fwrite(b, 1, 4, f);
}

/* Binary STL; the header starts with "solid" as most exporters write it. */
static void write_binary(const char *path, const double *v, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    char head[80];
    memset(head, ' ', sizeof head);
    memcpy(head, "solid sidewind test", 19);
    fwrite(head, 1, 80, f);
    put_u32(f, (uint32_t)n);
    for (size_t i = 0; i < n; i++) {
        for (int k = 0; k < 3; k++) put_f32(f, 0.0); /* normal: ignored by the reader */
        for (int k = 0; k < 9; k++) put_f32(f, v[9 * i + k]);
        fputc(0, f);
        fputc(0, f);
    }
    assert_int_equal(fclose(f), 0);
}

static void write_ascii(const char *path, const double *v, size_t n)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fprintf(f, "solid test\n");
    for (size_t i = 0; i < n; i++) {
        fprintf(f, "  facet normal 0 0 0\n    outer loop\n");
        for (int k = 0; k < 3; k++)
            fprintf(f, "      vertex %.9g %.9g %.9g\n", (float)v[9 * i + 3 * k], (float)v[9 * i + 3 * k + 1],
                    (float)v[9 * i + 3 * k + 2]);
        fprintf(f, "    endloop\n  endfacet\n");
    }
    fprintf(f, "endsolid test\n");
    assert_int_equal(fclose(f), 0);
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

/* Write the soup as a binary STL and read it back (scale: file unit -> m). */
static sw_mesh load_via_file(const tris *t, const char *name, double scale)
{
    const char *p = tpath(name);
    write_binary(p, t->v, t->n);
    sw_mesh m;
    int st = sw_mesh_load_stl(&m, p, scale);
    if (st) fail_msg("loading %s: %s", p, sw_errmsg());
    assert_int_equal(m.n_tri, t->n);
    return m;
}

/* cos and sin of 2 pi k / N, exactly symmetric: c(-a) = c(a), s(-a) = -s(a),
 * c(pi - a) = -c(a), s(pi - a) = s(a) (N a multiple of 4). */
static void sym_cs(long k, long N, double *c, double *s)
{
    k %= N;
    if (k < 0) k += N;
    double ss = 1, sc = 1;
    if (2 * k > N) {
        k = N - k;
        ss = -1;
    }
    if (4 * k > N) {
        k = N / 2 - k;
        sc = -1;
    }
    double a = 2.0 * SW_PI * (double)k / (double)N;
    *c = sc * cos(a);
    *s = ss * sin(a);
}

/* Closed cylinder along x from 0 to L (mm), radius R, axis at y = z = 0,
 * N facets around with a vertex line at the bottom (phi = 0 at -z). */
static void build_cylinder(tris *t, long N, double R, double L)
{
    double in[3] = {0.5 * L, 0, 0};
    for (long k = 0; k < N; k++) {
        double c0, s0, c1, s1;
        sym_cs(k, N, &c0, &s0);
        sym_cs(k + 1, N, &c1, &s1);
        double a0[3] = {0, R * s0, -R * c0}, a1[3] = {0, R * s1, -R * c1};
        double b0[3] = {L, R * s0, -R * c0}, b1[3] = {L, R * s1, -R * c1};
        tri_add_out(t, a0, a1, b1, in);
        tri_add_out(t, a0, b1, b0, in);
        double o0[3] = {0, 0, 0}, oL[3] = {L, 0, 0};
        tri_add_out(t, o0, a0, a1, in);
        tri_add_out(t, oL, b1, b0, in);
    }
}

/* Ellipsoid with semi-axes a, b, c about the origin: nlon (multiple of 4)
 * around, nlat from pole to pole; each quad gets a centre vertex (4
 * triangles), so the mesh is mirror symmetric in x and in y. */
static void build_ellipsoid(tris *t, long nlon, long nlat, double a, double b, double c)
{
    double in[3] = {0, 0, 0};
    for (long i = 0; i < nlat; i++) {
        for (long j = 0; j < nlon; j++) {
            double P[4][3];
            long ii[4] = {i, i + 1, i + 1, i}, jj[4] = {j, j, j + 1, j + 1};
            for (int q = 0; q < 4; q++) {
                double ct, st, cp, sp;
                sym_cs(ii[q], 2 * nlat, &ct, &st);
                sym_cs(jj[q], nlon, &cp, &sp);
                P[q][0] = a * st * cp;
                P[q][1] = b * st * sp;
                P[q][2] = c * ct;
            }
            if (i == 0) {
                tri_add_out(t, P[0], P[1], P[2], in);
            } else if (i == nlat - 1) {
                tri_add_out(t, P[0], P[1], P[3], in);
            } else {
                double m[3];
                for (int k = 0; k < 3; k++) m[k] = 0.25 * (P[0][k] + P[1][k] + P[2][k] + P[3][k]);
                for (int q = 0; q < 4; q++) tri_add_out(t, P[q], P[(q + 1) % 4], m, in);
            }
        }
    }
}

/* Box [x0,x1] x [y0,y1] x [z0,z1], 12 triangles. */
static void build_box(tris *t, const double lo[3], const double hi[3])
{
    double in[3] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
    double P[8][3];
    for (int i = 0; i < 8; i++) {
        P[i][0] = (i & 1) ? hi[0] : lo[0];
        P[i][1] = (i & 2) ? hi[1] : lo[1];
        P[i][2] = (i & 4) ? hi[2] : lo[2];
    }
    static const int F[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
    for (int f = 0; f < 6; f++) {
        tri_add_out(t, P[F[f][0]], P[F[f][1]], P[F[f][2]], in);
        tri_add_out(t, P[F[f][0]], P[F[f][2]], P[F[f][3]], in);
    }
}

/* Rotate (Rz(c) Ry(b) Rx(a)) and translate every vertex. */
static void transform(tris *t, double a, double b, double c, const double d[3])
{
    double ca = cos(a), sa = sin(a), cb = cos(b), sb = sin(b), cc = cos(c), sc = sin(c);
    double R[3][3] = {{cc * cb, cc * sb * sa - sc * ca, cc * sb * ca + sc * sa},
                      {sc * cb, sc * sb * sa + cc * ca, sc * sb * ca - cc * sa},
                      {-sb, cb * sa, cb * ca}};
    for (size_t i = 0; i < 3 * t->n; i++) {
        double *p = t->v + 3 * i, q[3];
        for (int r = 0; r < 3; r++) q[r] = R[r][0] * p[0] + R[r][1] * p[1] + R[r][2] * p[2] + d[r];
        memcpy(p, q, sizeof q);
    }
}

/* The glass beads of SPEC §6 with only the quasi-static part. */
static sw_terrain spec6_terrain(void)
{
    sw_terrain t;
    assert_int_equal(sw_terrain_preset(&t, "glass-beads-1mm"), SW_OK);
    sw_terrain_set_zeta(&t, 0.33e6);
    t.lambda = 0;
    t.dh_mode = SW_DH_OFF;
    return t;
}

static sw_body_force force_or_fail(const sw_mesh *m, const sw_rigid_motion *mo, const sw_terrain *t, double zs)
{
    sw_body_force f;
    int st = sw_mesh_force(&f, m, mo, t, zs);
    if (st) fail_msg("sw_mesh_force: %s (%s)", sw_status_str(st), sw_errmsg());
    return f;
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

static const char *refdir(void)
{
    const char *d = getenv("SW_REFERENCE_DIR");
    return (d && *d) ? d : NULL;
}

static const char *ref_file(const char *name)
{
    static char p[1024];
    const char *d = refdir();
    if (!d) return NULL;
    snprintf(p, sizeof p, "%s/%s", d, name);
    if (access(p, R_OK) != 0) return NULL;
    return p;
}

/* ------------------------------------------------------------------ */
/* the horizontal cylinder of SPEC §6                                   */

#define CYL_R 10.0  /* mm */
#define CYL_L 320.0 /* mm */

static sw_rigid_motion down_motion(void)
{
    sw_rigid_motion mo = {{0, 0, -0.1}, {0, 0, 0}, {0, 0, 0}};
    return mo;
}

/* F_z on the cylinder (radius R, length L, m) with its lowest line d deep,
 * by a 1-D Simpson quadrature around the section of the stresses from
 * explicit angles: beta = phi (the angle from the bottom), gamma = 90 deg,
 * f2 = f2(1), depth d - R (1 - cos phi).  Horizontal parts cancel by
 * symmetry; the flat ends are edge-on to the motion and carry nothing. */
static double cylinder_fz_quadrature(const sw_drfm_params *p, double R, double L, double d)
{
    double phi0 = acos(1.0 - d / R);
    const int n = 4000;
    double h = phi0 / n, s = 0, f2 = sw_drfm_f2(p, 1.0);
    for (int i = 0; i <= n; i++) {
        double ph = i * h, az, ax;
        sw_drfm_alpha(p, ph, 0.5 * SW_PI, &az, &ax);
        double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
        s += w * f2 * az * (d - R + R * cos(ph));
    }
    return 2.0 * L * R * s * h / 3.0;
}

static double cylinder_fz_mesh(const sw_mesh *m, const sw_terrain *t, double d_m)
{
    sw_rigid_motion mo = down_motion();
    sw_body_force f = force_or_fail(m, &mo, t, -CYL_R * 1e-3 + d_m);
    return f.force[2];
}

static void test_cylinder_spec6_force(void **state)
{
    (void)state;
    tris t = {0};
    build_cylinder(&t, 720, CYL_R, CYL_L);
    sw_mesh m = load_via_file(&t, "cyl720.stl", 1e-3);
    sw_terrain ter = spec6_terrain();
    sw_drfm_params p;
    sw_drfm_params_init(&p, &ter);

    sw_rigid_motion mo = down_motion();
    sw_body_force f = force_or_fail(&m, &mo, &ter, -0.005);
    double quad = cylinder_fz_quadrature(&p, 0.01, 0.32, 0.005);
    print_message("cylinder 720 facets, 0.5 cm deep: Fz = %.6f N (quadrature %.6f N, SPEC 6.07 N), "
                  "Fx = %.3g, Fy = %.3g, active %zu of %zu\n",
                  f.force[2], quad, f.force[0], f.force[1], f.elements_active, f.elements_total);
    /* SPEC §6 gives 3 digits: half a unit of the last one (0.005 N) plus 0.1 %
     * for the mesh (the measured mesh error against the quadrature is < 1e-5,
     * checked below, so this is loose on purpose: it is the SPEC check). */
    CHECK_CLOSE(f.force[2], 6.07, 0.005 + 6.07e-3, "cylinder F_z vs SPEC §6");
    /* Against the independent quadrature: 720 facets (0.5 deg) leave a
     * faceting error of order (pi/720)^2 ~ 2e-5 relative; allow 1e-4. */
    CHECK_CLOSE(f.force[2], quad, 1e-4 * quad, "cylinder F_z vs quadrature of sw_drfm_alpha");
    /* symmetric body, vertical motion: no horizontal force (rounding only) */
    CHECK_CLOSE(f.force[0], 0, 1e-12 * f.force[2], "cylinder F_x");
    CHECK_CLOSE(f.force[1], 0, 1e-12 * f.force[2], "cylinder F_y");
    /* power of a vertical push: -F.v = F_z |v_z| */
    CHECK_CLOSE(f.power, f.force[2] * 0.1, 1e-12 * f.force[2], "cylinder power");
    /* the submerged part is 60 deg either side of the bottom: 2 x 120 side
     * facets (2 triangles each), plus at most a float-rounding sliver of the
     * next facet on each side; the end caps are edge-on and carry nothing */
    assert_int_equal(f.elements_total, 4 * 720);
    assert_in_range(f.elements_active, 2 * 2 * 120, 2 * 2 * 121);
    sw_mesh_free(&m);
    tri_free(&t);
}

static void test_cylinder_spec6_sinkage(void **state)
{
    (void)state;
    tris t = {0};
    build_cylinder(&t, 720, CYL_R, CYL_L);
    sw_mesh m = load_via_file(&t, "cyl720s.stl", 1e-3);
    sw_terrain ter = spec6_terrain();
    sw_drfm_params p;
    sw_drfm_params_init(&p, &ter);
    const double W[3] = {2, 5, 10}, want_cm[3] = {0.226, 0.434, 0.728};
    for (int i = 0; i < 3; i++) {
        double lo = 0, hi = 0.01, qlo = 0, qhi = 0.01; /* m; F_z rises with depth */
        for (int it = 0; it < 50; it++) {
            double mid = 0.5 * (lo + hi);
            if (cylinder_fz_mesh(&m, &ter, mid) < W[i]) lo = mid;
            else hi = mid;
            double qm = 0.5 * (qlo + qhi);
            if (cylinder_fz_quadrature(&p, 0.01, 0.32, qm) < W[i]) qlo = qm;
            else qhi = qm;
        }
        double d_cm = 50 * (lo + hi), q_cm = 50 * (qlo + qhi);
        print_message("sinkage for W = %g N: %.5f cm (quadrature %.5f cm, SPEC %.3f cm)\n", W[i], d_cm, q_cm,
                      want_cm[i]);
        /* SPEC's 3 digits: +-0.001 cm, plus 0.0002 cm for the mesh (measured
         * against the quadrature below: < 1e-5 cm) */
        CHECK_CLOSE(d_cm, want_cm[i], 0.001 + 0.0002, "sinkage vs SPEC §6");
        /* 720 facets vs quadrature: relative force error < 1e-4 turns into a
         * depth error < 1e-4 d / (dlnF/dlnd ~ 1.5) */
        CHECK_CLOSE(d_cm, q_cm, 1e-4 * q_cm, "sinkage vs quadrature");
    }
    sw_mesh_free(&m);
    tri_free(&t);
}

static void test_cylinder_resolution(void **state)
{
    (void)state;
    tris t1 = {0}, t2 = {0};
    build_cylinder(&t1, 180, CYL_R, CYL_L);
    build_cylinder(&t2, 720, CYL_R, CYL_L);
    sw_mesh m1 = load_via_file(&t1, "cyl180.stl", 1e-3), m2 = load_via_file(&t2, "cyl720r.stl", 1e-3);
    sw_terrain ter;
    sw_terrain_default(&ter); /* the full model: speed term and dh (rear) */
    /* straight down, and an oblique push with a turn: both must agree */
    sw_rigid_motion mos[2] = {{{0, 0, -0.1}, {0, 0, 0}, {0.16, 0, 0}},
                              {{0.03, 0.05, -0.08}, {0.2, -0.3, 0.5}, {0.16, 0, 0}}};
    for (int c = 0; c < 2; c++) {
        sw_body_force a = force_or_fail(&m1, &mos[c], &ter, -0.004);
        sw_body_force b = force_or_fail(&m2, &mos[c], &ter, -0.004);
        double fa = norm3(a.force), fb = norm3(b.force);
        double df[3] = {a.force[0] - b.force[0], a.force[1] - b.force[1], a.force[2] - b.force[2]};
        double dm[3] = {a.moment[0] - b.moment[0], a.moment[1] - b.moment[1], a.moment[2] - b.moment[2]};
        /* moment scale: |F| times the radius (the moment of case 0 about the
         * cylinder's centre is 0 by symmetry) */
        double mscale = norm3(b.moment) + fb * 0.01;
        print_message("resolution, case %d: |F| 180 facets %.6f N, 720 facets %.6f N, |dF|/|F| = %.2e, "
                      "|dM|/(|M| + |F| R) = %.2e\n",
                      c, fa, fb, norm3(df) / fb, norm3(dm) / mscale);
        /* faceting: the inscribed polygon lies up to R (1 - cos(pi/N)) =
         * 1.5e-4 R inside the circle at 180 facets, a depth change of order
         * 2e-4 relative at this 6 mm sinkage (1/16 of that at 720).  Allow
         * 1e-3. */
        assert_true(fb > 0);
        CHECK_CLOSE(norm3(df) / fb, 0, 1e-3, "force at 180 vs 720 facets");
        CHECK_CLOSE(norm3(dm) / mscale, 0, 1e-3, "moment at 180 vs 720 facets");
    }
    sw_mesh_free(&m1);
    sw_mesh_free(&m2);
    tri_free(&t1);
    tri_free(&t2);
}

/* ------------------------------------------------------------------ */
/* invariances                                                          */

/* A generic body: a rotated, shifted ellipsoid, about half submerged. */
static void build_generic_body(tris *t)
{
    build_ellipsoid(t, 48, 24, 30, 12, 8);
    double d[3] = {5, -3, 2};
    transform(t, 0.3, 0.5, 0.7, d);
}

static void check_vec_close(const double *a, const double *b, double tol, const char *what)
{
    for (int k = 0; k < 3; k++) {
        char w[128];
        snprintf(w, sizeof w, "%s[%d]", what, k);
        CHECK_CLOSE(a[k], b[k], tol, w);
    }
}

static void test_rigid_translation(void **state)
{
    (void)state;
    tris t = {0};
    build_generic_body(&t);
    sw_mesh m = load_via_file(&t, "generic.stl", 1e-3);
    sw_terrain ter;
    sw_terrain_default(&ter); /* full model, dh rear */
    const double s[3] = {0.0123, -0.0371, 0}; /* sideways shift, m */
    sw_mesh ms = {m.n_tri, malloc(m.n_tri * 9 * sizeof(double))};
    assert_non_null(ms.xyz);
    for (size_t i = 0; i < 3 * m.n_tri; i++)
        for (int k = 0; k < 3; k++) ms.xyz[3 * i + k] = m.xyz[3 * i + k] + s[k];

    /* 1. a general motion (with rotation), mesh and origin shifted together:
     *    force and moment unchanged.  Rounding only (the shifted vertices are
     *    rounded once): 1e-12 relative. */
    sw_rigid_motion mo = {{0.03, -0.02, -0.05}, {0.4, -0.7, 0.9}, {0.004, -0.002, 0.001}};
    sw_rigid_motion mos = mo;
    for (int k = 0; k < 3; k++) mos.origin[k] += s[k];
    sw_body_force a = force_or_fail(&m, &mo, &ter, 0.0);
    sw_body_force b = force_or_fail(&ms, &mos, &ter, 0.0);
    print_message("generic body: F = (%.6f, %.6f, %.6f) N, M = (%.3e, %.3e, %.3e) N m, P = %.4e W, "
                  "%zu of %zu active\n",
                  a.force[0], a.force[1], a.force[2], a.moment[0], a.moment[1], a.moment[2], a.power,
                  a.elements_active, a.elements_total);
    assert_true(norm3(a.force) > 0.1 && a.elements_active > 100);
    double fs = norm3(a.force), msc = norm3(a.moment) + 0.05 * fs;
    check_vec_close(b.force, a.force, 1e-12 * fs, "shifted with origin: force");
    check_vec_close(b.moment, a.moment, 1e-12 * msc, "shifted with origin: moment");
    CHECK_CLOSE(b.power, a.power, 1e-12 * fabs(a.power), "shifted with origin: power");
    assert_int_equal(a.elements_active, b.elements_active);
    /* power of a rigid motion: P = -(F.V + M.omega), exactly by construction */
    double pr = -(a.force[0] * mo.velocity[0] + a.force[1] * mo.velocity[1] + a.force[2] * mo.velocity[2] +
                  a.moment[0] * mo.omega[0] + a.moment[1] * mo.omega[1] + a.moment[2] * mo.omega[2]);
    CHECK_CLOSE(a.power, pr, 1e-12 * (fabs(a.power) + fs * 0.1), "P = -(F.V + M.omega)");

    /* 2. a translation (no rotation), mesh shifted, origin kept: the same
     *    force, the moment changes by s x F. */
    sw_rigid_motion mt = {{0.03, -0.02, -0.05}, {0, 0, 0}, {0.004, -0.002, 0.001}};
    sw_body_force c = force_or_fail(&m, &mt, &ter, 0.0);
    sw_body_force d = force_or_fail(&ms, &mt, &ter, 0.0);
    double want[3] = {c.moment[0] + s[1] * c.force[2] - s[2] * c.force[1],
                      c.moment[1] + s[2] * c.force[0] - s[0] * c.force[2],
                      c.moment[2] + s[0] * c.force[1] - s[1] * c.force[0]};
    fs = norm3(c.force);
    check_vec_close(d.force, c.force, 1e-12 * fs, "shifted, origin kept: force");
    check_vec_close(d.moment, want, 1e-12 * (norm3(c.moment) + norm3(s) * fs), "shifted, origin kept: M + s x F");
    free(ms.xyz);
    sw_mesh_free(&m);
    tri_free(&t);
}

static void test_mirror_y(void **state)
{
    (void)state;
    tris t = {0}, tm = {0};
    build_generic_body(&t);
    /* mirror y and reverse the winding (a, c, b) so the normals stay outward;
     * negating a float is exact, so the files hold an exact mirror image */
    for (size_t i = 0; i < t.n; i++) {
        const double *v = t.v + 9 * i;
        double a[3] = {v[0], -v[1], v[2]}, b[3] = {v[3], -v[4], v[5]}, c[3] = {v[6], -v[7], v[8]};
        tri_add(&tm, a, c, b);
    }
    sw_mesh m = load_via_file(&t, "generic_m0.stl", 1e-3), mm = load_via_file(&tm, "generic_m1.stl", 1e-3);
    sw_terrain ter;
    sw_terrain_default(&ter);
    sw_rigid_motion mo = {{0.03, -0.02, -0.05}, {0.4, -0.7, 0.9}, {0.004, -0.002, 0.001}};
    /* mirror: vectors (x, y, z) -> (x, -y, z); omega is a pseudovector:
     * (wx, wy, wz) -> (-wx, wy, -wz); so is the moment */
    sw_rigid_motion mr = {{mo.velocity[0], -mo.velocity[1], mo.velocity[2]},
                          {-mo.omega[0], mo.omega[1], -mo.omega[2]},
                          {mo.origin[0], -mo.origin[1], mo.origin[2]}};
    sw_body_force a = force_or_fail(&m, &mo, &ter, 0.0);
    sw_body_force b = force_or_fail(&mm, &mr, &ter, 0.0);
    double fs = norm3(a.force), ms = norm3(a.moment);
    double fw[3] = {a.force[0], -a.force[1], a.force[2]};
    double mw[3] = {-a.moment[0], a.moment[1], -a.moment[2]};
    print_message("mirror: Fy %.9f -> %.9f N, |dF| = %.2e N\n", a.force[1], b.force[1],
                  fabs(b.force[0] - fw[0]) + fabs(b.force[1] - fw[1]) + fabs(b.force[2] - fw[2]));
    assert_true(fabs(a.force[1]) > 1e-3 * fs); /* the test means something */
    /* rounding only: 1e-12 relative */
    check_vec_close(b.force, fw, 1e-12 * fs, "mirrored force");
    check_vec_close(b.moment, mw, 1e-12 * ms, "mirrored moment");
    CHECK_CLOSE(b.power, a.power, 1e-12 * fabs(a.power), "mirrored power");
    assert_int_equal(a.elements_active, b.elements_active);
    sw_mesh_free(&m);
    sw_mesh_free(&mm);
    tri_free(&t);
    tri_free(&tm);
}

static void test_vertical_descent_symmetric(void **state)
{
    (void)state;
    tris t = {0};
    build_ellipsoid(&t, 64, 32, 10, 10, 10); /* sphere, mirror symmetric in x and y */
    sw_mesh m = load_via_file(&t, "sphere.stl", 1e-3);
    sw_terrain ter;
    sw_terrain_default(&ter); /* speed term on; dh is 0 (no horizontal speed) */
    sw_rigid_motion mo = {{0, 0, -0.2}, {0, 0, 0}, {0, 0, 0}};
    const double zs[3] = {-0.007, 0.0, 0.003};
    for (int i = 0; i < 3; i++) {
        sw_body_force f = force_or_fail(&m, &mo, &ter, zs[i]);
        print_message("sphere r = 1 cm, surface %+.1f mm: F = (%.2e, %.2e, %.6f) N, M = (%.1e, %.1e, %.1e)\n",
                      zs[i] * 1e3, f.force[0], f.force[1], f.force[2], f.moment[0], f.moment[1], f.moment[2]);
        assert_true(f.force[2] > 0);
        /* horizontal parts cancel pairwise: rounding only, 1e-12 relative */
        CHECK_CLOSE(f.force[0], 0, 1e-12 * f.force[2], "sphere F_x");
        CHECK_CLOSE(f.force[1], 0, 1e-12 * f.force[2], "sphere F_y");
        for (int k = 0; k < 3; k++) CHECK_CLOSE(f.moment[k], 0, 1e-12 * f.force[2] * 0.01, "sphere moment");
    }
    sw_mesh_free(&m);
    tri_free(&t);
}

/* ------------------------------------------------------------------ */
/* clipping and the terrain correction, against closed forms            */

static void test_clipped_triangle_closed_form(void **state)
{
    (void)state;
    /* triangles in the plane x = 0, normal +x, coordinates in cm */
    tris down = {0}, up = {0};
    double d0[3] = {0, 0, -2}, d1[3] = {0, 1, 0}, d2[3] = {0, -1, 0};
    double u0[3] = {0, 0, 0}, u1[3] = {0, -1, -2}, u2[3] = {0, 1, -2};
    tri_add(&down, d0, d1, d2);
    tri_add(&up, u0, u1, u2);
    sw_mesh md = load_via_file(&down, "tri_down.stl", 1e-2), mu = load_via_file(&up, "tri_up.stl", 1e-2);
    sw_terrain ter;
    sw_terrain_default(&ter);
    ter.dh_mode = SW_DH_OFF;
    sw_drfm_params p;
    sw_drfm_params_init(&p, &ter);
    sw_rigid_motion mo = {{0.1, 0.02, -0.05}, {0, 0, 0}, {0, 0, 0}};
    const double n[3] = {1, 0, 0};
    /* surface (cm), submerged area (cm^2), its centroid z (cm) by hand; the
     * width of the triangle at height z is w(z) = up ? -z : z + 2 on [-2, 0] */
    struct {
        const sw_mesh *m;
        int up;
        double zs, area, cz;
    } cases[] = {
        {&md, 0, -1.0, 0.5, -4.0 / 3.0},   /* apex down, cut half way: similar triangle */
        {&md, 0, -1.5, 0.125, -5.0 / 3.0}, /* a quarter of the height */
        {&md, 0, 0.5, 2.0, -2.0 / 3.0},    /* fully submerged */
        {&mu, 1, -1.0, 1.5, -14.0 / 9.0},  /* apex up: a trapezoid (4-vertex clip) */
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        double zs = cases[i].zs;
        sw_body_force f = force_or_fail(cases[i].m, &mo, &ter, zs * 1e-2);
        double want[3];
        sw_drfm_element(&p, n, mo.velocity, (zs - cases[i].cz) * 1e-2, cases[i].area * 1e-4, want);
        /* the force acts at the centre of pressure z_p = int z w d dz /
         * int w d dz, d = zs - z (Simpson: exact for these cubics) */
        double z0 = -2.0, z1 = fmin(zs, 0.0), I0 = 0, I1 = 0;
        for (int k = 0; k <= 2; k++) {
            double z = z0 + 0.5 * k * (z1 - z0), w = cases[i].up ? -z : z + 2.0, wt = k == 1 ? 4 : 1;
            I0 += wt * w * (zs - z);
            I1 += wt * z * w * (zs - z);
        }
        double c[3] = {0, 0, I1 / I0 * 1e-2}; /* x = 0, y = 0 by symmetry */
        double mw[3] = {c[1] * want[2] - c[2] * want[1], c[2] * want[0] - c[0] * want[2],
                        c[0] * want[1] - c[1] * want[0]};
        double fs = norm3(want);
        /* rounding only: 1e-12 relative */
        check_vec_close(f.force, want, 1e-12 * fs, "clipped triangle force");
        check_vec_close(f.moment, mw, 1e-12 * fs * 0.02, "clipped triangle moment (centre of pressure)");
        /* power: the velocity is uniform here */
        CHECK_CLOSE(f.power, -(want[0] * mo.velocity[0] + want[1] * mo.velocity[1] + want[2] * mo.velocity[2]),
                    1e-12 * fs * 0.1, "clipped triangle power");
        assert_int_equal(f.elements_active, 1);
    }
    /* above the surface: nothing */
    sw_body_force f = force_or_fail(&md, &mo, &ter, -0.025);
    assert_int_equal(f.elements_active, 0);
    assert_true(f.force[0] == 0 && f.force[1] == 0 && f.force[2] == 0);
    /* continuity across a vertex level (z = 0 for the apex-down triangle):
     * the force is Lipschitz in the surface height */
    sw_body_force f1 = force_or_fail(&md, &mo, &ter, -1e-9), f2 = force_or_fail(&md, &mo, &ter, 1e-9);
    CHECK_CLOSE(f1.force[0], f2.force[0], 1e-6 * fabs(f2.force[0]), "continuity at a vertex");
    sw_mesh_free(&md);
    sw_mesh_free(&mu);
    tri_free(&down);
    tri_free(&up);
}

static void test_dh_front_box(void **state)
{
    (void)state;
    /* box 20 x 30 x 20 mm, half submerged, towed along +x at 0.2 m/s: only
     * the front face leads (the bottom and sides are edge-on), and in
     * `front` mode it sees the surface raised by dh = k v^2 / g, so with
     * lambda = 0 the force grows by ((D + dh) / D)^2 exactly. */
    tris t = {0};
    double lo[3] = {-10, -15, -10}, hi[3] = {10, 15, 10};
    build_box(&t, lo, hi);
    sw_mesh m = load_via_file(&t, "box.stl", 1e-3);
    sw_terrain ter;
    sw_terrain_default(&ter);
    ter.lambda = 0;
    ter.dh_k = 1.0;
    sw_rigid_motion mo = {{0.2, 0, 0}, {0, 0, 0}, {0, 0, 0}};
    ter.dh_mode = SW_DH_OFF;
    sw_body_force off = force_or_fail(&m, &mo, &ter, 0.0);
    ter.dh_mode = SW_DH_FRONT;
    sw_body_force front = force_or_fail(&m, &mo, &ter, 0.0);
    ter.dh_mode = SW_DH_REAR;
    sw_body_force rear = force_or_fail(&m, &mo, &ter, 0.0);
    double D = 0.01, dh = 0.04 / SW_G, r = (D + dh) / D;
    print_message("towed box: Fx off %.6f N, front %.6f N (ratio %.6f, closed form %.6f), rear %.6f N\n",
                  off.force[0], front.force[0], front.force[0] / off.force[0], r * r, rear.force[0]);
    assert_true(off.force[0] < 0); /* resists the motion */
    for (int k = 0; k < 3; k++)
        CHECK_CLOSE(front.force[k], off.force[k] * r * r, 1e-12 * norm3(off.force) * r * r, "front-mode box");
    /* rear: the lowered surface acts on faces with n.Vb < 0, which trail in a
     * pure translation: no change at all */
    check_vec_close(rear.force, off.force, 1e-15 * norm3(off.force), "rear-mode box");
    sw_mesh_free(&m);
    tri_free(&t);
}

static void test_dh_rule_single_triangle(void **state)
{
    (void)state;
    /* A triangle in the plane x = 0 with normal -x (the rear side for the
     * body's travel +x) on a body turning about z so that it leads: rear mode
     * must equal `off` with the surface lowered by dh = k v_h^2 / g, v_h the
     * horizontal speed at the triangle's centroid; front mode the surface
     * raised by the same dh. */
    tris t = {0};
    double a[3] = {0, 10, -10}, b[3] = {0, 30, -10}, c[3] = {0, 20, 5}; /* mm */
    double in[3] = {1, 20, 0};
    tri_add_out(&t, a, b, c, in);
    sw_mesh m = load_via_file(&t, "tri_rear.stl", 1e-3);
    sw_terrain ter;
    sw_terrain_default(&ter);
    ter.dh_k = 1.7;
    sw_rigid_motion mo = {{0.01, 0, 0}, {0, 0, 5.0}, {0, 0, 0}};
    const double g[3] = {0, 0.020, (-0.010 - 0.010 + 0.005) / 3.0}; /* centroid (m) */
    double vx = mo.velocity[0] - mo.omega[2] * g[1], vy = mo.omega[2] * g[0];
    double dh = ter.dh_k * (vx * vx + vy * vy) / SW_G;
    const double zs = -0.002;
    ter.dh_mode = SW_DH_REAR;
    sw_body_force rear = force_or_fail(&m, &mo, &ter, zs);
    ter.dh_mode = SW_DH_FRONT;
    sw_body_force front = force_or_fail(&m, &mo, &ter, zs);
    ter.dh_mode = SW_DH_OFF;
    sw_body_force off_lo = force_or_fail(&m, &mo, &ter, zs - dh);
    sw_body_force off_hi = force_or_fail(&m, &mo, &ter, zs + dh);
    sw_body_force off = force_or_fail(&m, &mo, &ter, zs);
    print_message("rear-facing leading triangle: dh = %.3f mm, |F| off %.5f, rear %.5f, front %.5f N\n", dh * 1e3,
                  norm3(off.force), norm3(rear.force), norm3(front.force));
    assert_int_equal(off.elements_active, 1);
    assert_true(norm3(rear.force) < norm3(off.force) && norm3(front.force) > norm3(off.force));
    check_vec_close(rear.force, off_lo.force, 1e-12 * norm3(off.force), "rear = off at surface - dh");
    check_vec_close(front.force, off_hi.force, 1e-12 * norm3(off.force), "front = off at surface + dh");
    /* no body translation: no rear correction (the rear side is undefined) */
    sw_rigid_motion spin = {{0, 0, 0}, {0, 0, 5.0}, {0, 0, 0}};
    ter.dh_mode = SW_DH_REAR;
    sw_body_force r0 = force_or_fail(&m, &spin, &ter, zs);
    ter.dh_mode = SW_DH_OFF;
    sw_body_force o0 = force_or_fail(&m, &spin, &ter, zs);
    check_vec_close(r0.force, o0.force, 0, "rear mode with V_b = 0");
    sw_mesh_free(&m);
    tri_free(&t);
}

/* ------------------------------------------------------------------ */
/* the reader                                                           */

static void test_reader_reference_shell(void **state)
{
    (void)state;
    const char *p = ref_file("body_shell.stl");
    if (!p) {
        print_message("SW_REFERENCE_DIR/body_shell.stl not available: reference-file checks skipped\n");
        skip();
    }
    sw_mesh m;
    int st = sw_mesh_load_stl(&m, p, 1.0); /* keep mm */
    if (st) fail_msg("%s", sw_errmsg());
    assert_int_equal(m.n_tri, 30342);
    double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL}, vol = 0;
    for (size_t i = 0; i < m.n_tri; i++) {
        const double *a = m.xyz + 9 * i, *b = a + 3, *c = a + 6;
        for (int j = 0; j < 9; j++) {
            lo[j % 3] = fmin(lo[j % 3], a[j]);
            hi[j % 3] = fmax(hi[j % 3], a[j]);
        }
        /* divergence theorem: V = 1/6 sum a . (b x c) */
        vol += (a[0] * (b[1] * c[2] - b[2] * c[1]) + a[1] * (b[2] * c[0] - b[0] * c[2]) +
                a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0;
    }
    print_message("body_shell.stl: %zu triangles, box %.4f x %.4f x %.4f mm, volume %.2f mm^3\n", m.n_tri,
                  hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], vol);
    /* 40.4 mm across (float coordinates: 1e-3 mm), 14 mm long */
    CHECK_CLOSE(hi[0] - lo[0], 40.4, 1e-3, "shell x extent");
    CHECK_CLOSE(hi[1] - lo[1], 40.4, 1e-3, "shell y extent");
    CHECK_CLOSE(hi[2] - lo[2], 14.0, 1e-3, "shell length");
    /* 1267 mm^3 (admesh) within 1 %: positive = the winding is outward */
    CHECK_CLOSE(vol, 1267.0, 12.67, "shell volume");

    /* the same triangles through an ASCII file (9 significant digits give
     * the float back; assimp parses with its own fast_atof, hence a few
     * float ulps: 4e-7 relative) */
    const char *pa = tpath("shell_ascii.stl");
    write_ascii(pa, m.xyz, m.n_tri);
    sw_mesh ma;
    st = sw_mesh_load_stl(&ma, pa, 1.0);
    if (st) fail_msg("%s", sw_errmsg());
    assert_int_equal(ma.n_tri, m.n_tri);
    double maxd = 0;
    for (size_t i = 0; i < 9 * m.n_tri; i++) {
        double d = fabs(ma.xyz[i] - m.xyz[i]);
        if (d > maxd) maxd = d;
        if (d > 4e-7 * fabs(m.xyz[i]) + 1e-12) fail_msg("ASCII vs binary: value %zu: %.9g vs %.9g", i, ma.xyz[i], m.xyz[i]);
    }
    print_message("ASCII copy: same %zu triangles, largest coordinate difference %.2e mm\n", ma.n_tri, maxd);

    /* scale: the same file in metres */
    sw_mesh mm;
    assert_int_equal(sw_mesh_load_stl(&mm, p, 1e-3), SW_OK);
    for (size_t i = 0; i < 9 * m.n_tri; i++)
        if (mm.xyz[i] != m.xyz[i] * 1e-3) fail_msg("scale: value %zu", i);
    sw_mesh_free(&mm);
    sw_mesh_free(&ma);
    sw_mesh_free(&m);
}

static void test_reader_roundtrip_and_order(void **state)
{
    (void)state;
    tris t = {0};
    build_cylinder(&t, 36, CYL_R, 50);
    const char *pb = tpath("rt.stl");
    write_binary(pb, t.v, t.n);
    sw_mesh m;
    assert_int_equal(sw_mesh_load_stl(&m, pb, 1.0), SW_OK);
    assert_int_equal(m.n_tri, t.n);
    /* binary: exactly the file's floats, in the file's order (winding kept) */
    for (size_t i = 0; i < 9 * t.n; i++) assert_true(m.xyz[i] == (double)(float)t.v[i]);
    sw_mesh_free(&m);
    /* the same file under a name assimp does not know: still read as STL */
    const char *pn = tpath("rt.data");
    write_binary(pn, t.v, t.n);
    assert_int_equal(sw_mesh_load_stl(&m, pn, 1.0), SW_OK);
    assert_int_equal(m.n_tri, t.n);
    sw_mesh_free(&m);

    /* two solids in one ASCII file, concatenated in order */
    const char *src = getenv("SW_SOURCE_DIR");
    if (src && *src) {
        char p[1024];
        snprintf(p, sizeof p, "%s/tests/data/mesh/two_solids.stl", src);
        assert_int_equal(sw_mesh_load_stl(&m, p, 1e-3), SW_OK);
        assert_int_equal(m.n_tri, 3);
        const double first[9] = {0, 0, 0, 0, 10e-3, 0, 10e-3, 10e-3, 0};
        for (int k = 0; k < 9; k++) CHECK_CLOSE(m.xyz[k], first[k], 1e-15, "first triangle");
        CHECK_CLOSE(m.xyz[9 * 2 + 2], -1e-3, 1e-15, "third triangle z");
        sw_mesh_free(&m);
        snprintf(p, sizeof p, "%s/tests/data/mesh/bad_vertex_counts.stl", src);
        assert_int_equal(sw_mesh_load_stl(&m, p, 1e-3), SW_ERR_PARSE);
        assert_non_null(strstr(sw_errmsg(), "facet of line 2 has 2 vertices"));
    } else {
        print_message("SW_SOURCE_DIR not set: fixture checks skipped\n");
    }
    tri_free(&t);
}

static void expect_fail(const char *path, double scale, int status, const char *fragment)
{
    sw_mesh m = {123, (double *)&m};
    int st = sw_mesh_load_stl(&m, path, scale);
    if (st != status)
        fail_msg("%s: status %s, want %s (%s)", path, sw_status_str(st), sw_status_str(status), sw_errmsg());
    assert_int_equal(m.n_tri, 0);
    assert_null(m.xyz);
    if (path && *path && status != SW_ERR_INVALID && strncmp(sw_errmsg(), path, strlen(path)) != 0)
        fail_msg("message does not start with the path: %s", sw_errmsg());
    if (fragment && !strstr(sw_errmsg(), fragment))
        fail_msg("message '%s' does not say '%s'", sw_errmsg(), fragment);
    sw_mesh_free(&m); /* safe after a failure */
}

static void test_reader_errors(void **state)
{
    (void)state;
    tris t = {0};
    build_cylinder(&t, 8, 10, 20);
    const char *good = tpath("good.stl");
    write_binary(good, t.v, t.n);
    long long size = 84 + 50 * (long long)t.n;

    expect_fail(tpath("does-not-exist.stl"), 1e-3, SW_ERR_IO, "No such file");
    const char *dir = tpath("a-directory.stl");
    assert_int_equal(mkdir(dir, 0700), 0);
    expect_fail(dir, 1e-3, SW_ERR_IO, "directory");
    const char *empty = tpath("empty.stl");
    write_text(empty, "");
    expect_fail(empty, 1e-3, SW_ERR_PARSE, "empty");

    /* truncated binary (its header starts with "solid": assimp alone would
     * read it as an empty ASCII file) */
    const char *trunc = tpath("trunc.stl");
    write_binary(trunc, t.v, t.n);
    assert_int_equal(truncate(trunc, (off_t)(size - 7)), 0);
    expect_fail(trunc, 1e-3, SW_ERR_PARSE, "truncated");
    /* trailing bytes: the size does not fit the count either */
    const char *longer = tpath("longer.stl");
    write_binary(longer, t.v, t.n);
    assert_int_equal(truncate(longer, (off_t)(size + 3)), 0);
    expect_fail(longer, 1e-3, SW_ERR_PARSE, "84 + 50");

    /* zero triangles */
    const char *zero = tpath("zero.stl");
    write_binary(zero, t.v, 0);
    expect_fail(zero, 1e-3, SW_ERR_PARSE, "zero triangles");
    const char *zeroa = tpath("zero_ascii.stl");
    write_text(zeroa, "solid nothing\nendsolid nothing\n");
    expect_fail(zeroa, 1e-3, SW_ERR_PARSE, "zero triangles");

    /* non-finite coordinates, binary and ASCII */
    tris bad = {0};
    double a[3] = {0, 0, 0}, b[3] = {1, NAN, 0}, c[3] = {1, 1, 0}, d[3] = {0, 1, INFINITY};
    tri_add(&bad, a, c, b);
    const char *nanb = tpath("nan.stl");
    write_binary(nanb, bad.v, bad.n);
    expect_fail(nanb, 1e-3, SW_ERR_PARSE, "non-finite");
    bad.n = 0;
    tri_add(&bad, a, c, d);
    const char *infb = tpath("inf.stl");
    write_binary(infb, bad.v, bad.n);
    expect_fail(infb, 1e-3, SW_ERR_PARSE, "non-finite");
    const char *nana = tpath("nan_ascii.stl");
    write_text(nana, "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 nan 0\n"
                     "endloop\nendfacet\nendsolid x\n");
    expect_fail(nana, 1e-3, SW_ERR_PARSE, ":6: non-finite");
    /* a finite float that overflows once scaled */
    bad.n = 0;
    double big[3] = {3e38, 0, 0};
    tri_add(&bad, a, c, big);
    const char *ovf = tpath("overflow.stl");
    write_binary(ovf, bad.v, bad.n);
    expect_fail(ovf, 1e300, SW_ERR_PARSE, "non-finite");
    tri_free(&bad);

    /* ASCII cut short: between facets (assimp alone keeps the first facets)
     * and inside one; a coordinate that is not a number */
    const char *cut = tpath("cut.stl");
    write_text(cut, "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
                    "endloop\nendfacet\n");
    expect_fail(cut, 1e-3, SW_ERR_PARSE, "endsolid");
    write_text(cut, "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1");
    expect_fail(cut, 1e-3, SW_ERR_PARSE, "truncated");
    write_text(cut, "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 zero 0\nvertex 1 1 0\n"
                    "endloop\nendfacet\nendsolid x\n");
    expect_fail(cut, 1e-3, SW_ERR_PARSE, ":5: vertex coordinate 'zero' is not a number");
    /* neither binary nor ASCII */
    const char *junk = tpath("junk.stl");
    write_text(junk, "this is not a mesh\n");
    expect_fail(junk, 1e-3, SW_ERR_PARSE, "not an STL");

    /* bad arguments */
    expect_fail(good, 0.0, SW_ERR_INVALID, NULL);
    expect_fail(good, -1e-3, SW_ERR_INVALID, NULL);
    expect_fail(good, NAN, SW_ERR_INVALID, NULL);
    expect_fail(NULL, 1e-3, SW_ERR_INVALID, NULL);
    assert_int_equal(sw_mesh_load_stl(NULL, good, 1e-3), SW_ERR_INVALID);
    sw_mesh_free(NULL);

    /* over the limit: a sparse file of 84 + 50 (max + 1) bytes (2.5 GB,
     * no disk space used); refused from the header, nothing read */
    const char *huge = tpath("huge.stl");
    FILE *f = fopen(huge, "wb");
    assert_non_null(f);
    char head[80];
    memset(head, ' ', sizeof head);
    fwrite(head, 1, 80, f);
    uint32_t n = (uint32_t)SW_MESH_MAX_TRIANGLES + 1;
    put_u32(f, n);
    fclose(f);
    if (truncate(huge, (off_t)(84 + 50 * (long long)n)) == 0)
        expect_fail(huge, 1e-3, SW_ERR_LIMIT, "limit");
    else
        print_message("cannot make a sparse 2.5 GB file here (%s): limit check skipped\n", strerror(errno));
    remove(huge);
    tri_free(&t);
}

/* assimp must print nothing, not even for broken files. */
static void test_reader_is_silent(void **state)
{
    (void)state;
    const char *log = tpath("captured.txt");
    const char *files[3] = {tpath("s_nonormal.stl"), tpath("s_color.stl"), tpath("s_ok.stl")};
    /* assimp warns about the missing "normal", then fails */
    write_text(files[0], "solid x\nfacet\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
                         "endloop\nendfacet\nendsolid x\n");
    /* a Materialise colour header: assimp logs an info line */
    FILE *cf = fopen(files[1], "wb");
    assert_non_null(cf);
    char head[80];
    memset(head, ' ', sizeof head);
    memcpy(head, "COLOR=\x80\x80\x80\xff", 10);
    fwrite(head, 1, 80, cf);
    put_u32(cf, 1);
    const float tri[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 1, 1, 0};
    fwrite(tri, sizeof tri[0], 12, cf);
    fputc(0, cf);
    fputc(0, cf);
    fclose(cf);
    write_text(files[2], "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\n"
                         "endloop\nendfacet\nendsolid x\n");
    fflush(stdout);
    fflush(stderr);
    int save1 = dup(1), save2 = dup(2);
    int fd = open(log, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    assert_true(fd >= 0 && save1 >= 0 && save2 >= 0);
    dup2(fd, 1);
    dup2(fd, 2);
    int st[3];
    for (int i = 0; i < 3; i++) {
        sw_mesh m;
        st[i] = sw_mesh_load_stl(&m, files[i], 1e-3);
        sw_mesh_free(&m);
    }
    fflush(stdout);
    fflush(stderr);
    dup2(save1, 1);
    dup2(save2, 2);
    close(save1);
    close(save2);
    close(fd);
    struct stat sb;
    assert_int_equal(stat(log, &sb), 0);
    assert_int_equal(st[0], SW_ERR_PARSE);
    assert_int_equal(st[1], SW_OK);
    assert_int_equal(st[2], SW_OK);
    if (sb.st_size != 0) fail_msg("the reader printed %lld bytes", (long long)sb.st_size);
}

/* ------------------------------------------------------------------ */
/* the real head anchor                                                 */

static void test_head_anchor(void **state)
{
    (void)state;
    const char *p = ref_file("head_anchor1.stl");
    if (!p) {
        print_message("SW_REFERENCE_DIR/head_anchor1.stl not available: skipped\n");
        skip();
    }
    sw_mesh m;
    assert_int_equal(sw_mesh_load_stl(&m, p, 1e-3), SW_OK);
    assert_int_equal(m.n_tri, 73438);
    double zmin = HUGE_VAL;
    for (size_t i = 0; i < 3 * m.n_tri; i++) zmin = fmin(zmin, m.xyz[3 * i + 2]);
    sw_terrain ter;
    sw_terrain_default(&ter);
    /* pushed 3 mm into the sand, straight down and, second case, moving
     * sideways while turning (dh on) */
    sw_rigid_motion mos[2] = {{{0, 0, -0.01}, {0, 0, 0}, {0.0202, 0.0202, 0.008}},
                              {{0.02, 0.01, -0.005}, {0.3, 0.2, 0.5}, {0.0202, 0.0202, 0.008}}};
    double zs = zmin + 0.003;

    /* the same part in metres: a binary file of float(x_mm * 1e-3), scale 1 */
    tris tm = {0};
    for (size_t i = 0; i < m.n_tri; i++) tri_add(&tm, m.xyz + 9 * i, m.xyz + 9 * i + 3, m.xyz + 9 * i + 6);
    const char *pm = tpath("head_anchor_m.stl");
    write_binary(pm, tm.v, tm.n);
    tri_free(&tm);
    sw_mesh mm;
    assert_int_equal(sw_mesh_load_stl(&mm, pm, 1.0), SW_OK);

    for (int c = 0; c < 2; c++) {
        sw_body_force f = force_or_fail(&m, &mos[c], &ter, zs);
        sw_body_force g = force_or_fail(&mm, &mos[c], &ter, zs);
        print_message("head anchor 3 mm deep, case %d: F = (%.5f, %.5f, %.5f) N, %zu of %zu active; "
                      "from the file in metres Fz = %.5f N\n",
                      c, f.force[0], f.force[1], f.force[2], f.elements_active, f.elements_total, g.force[2]);
        assert_true(isfinite(f.force[0]) && isfinite(f.force[1]) && isfinite(f.force[2]));
        assert_true(f.force[2] > 0);
        assert_true(f.elements_active > 0 && f.elements_active < f.elements_total);
        /* The coordinates differ by one float rounding (6e-8 relative).
         * Moving obliquely and turning (case 1) no facet is edge-on, and the
         * force follows the geometry: 1e-5 relative.  Pushed straight down
         * (case 0), the ~20 000 submerged near-vertical wall facets are edge-on
         * and float noise in their normals (|n_z| up to 1e-4) decides SPEC's
         * strict "leading" test n.v > 0, which carries alpha_z(90, 90) =
         * 0.128 zeta: about 2 500 of them flip between the two files, 5e-4 of
         * the force.  Allow 2e-3 there (a property of the model, see the
         * report, not of the units). */
        double fs = norm3(f.force), tol = c == 0 ? 2e-3 : 1e-5;
        check_vec_close(g.force, f.force, tol * fs, "head anchor: mm file vs metre file");
    }
    sw_mesh_free(&mm);
    sw_mesh_free(&m);
}

/* ------------------------------------------------------------------ */
/* argument checks of the force                                         */

static void test_force_arguments(void **state)
{
    (void)state;
    tris t = {0};
    build_cylinder(&t, 16, 10, 20);
    sw_mesh m = load_via_file(&t, "args.stl", 1e-3);
    sw_terrain ter;
    sw_terrain_default(&ter);
    sw_rigid_motion mo = {{0, 0, -0.1}, {0, 0, 0}, {0, 0, 0}};
    sw_body_force f;
    assert_int_equal(sw_mesh_force(NULL, &m, &mo, &ter, 0), SW_ERR_INVALID);
    assert_int_equal(sw_mesh_force(&f, NULL, &mo, &ter, 0), SW_ERR_INVALID);
    assert_int_equal(sw_mesh_force(&f, &m, NULL, &ter, 0), SW_ERR_INVALID);
    assert_int_equal(sw_mesh_force(&f, &m, &mo, NULL, 0), SW_ERR_INVALID);
    assert_int_equal(sw_mesh_force(&f, &m, &mo, &ter, NAN), SW_ERR_RANGE);
    sw_rigid_motion bad = mo;
    bad.velocity[1] = NAN;
    assert_int_equal(sw_mesh_force(&f, &m, &bad, &ter, 0), SW_ERR_RANGE);
    bad = mo;
    bad.omega[2] = INFINITY;
    assert_int_equal(sw_mesh_force(&f, &m, &bad, &ter, 0), SW_ERR_RANGE);
    bad = mo;
    bad.origin[0] = NAN;
    assert_int_equal(sw_mesh_force(&f, &m, &bad, &ter, 0), SW_ERR_RANGE);
    sw_terrain tb = ter;
    tb.C = NAN;
    assert_int_equal(sw_mesh_force(&f, &m, &mo, &tb, 0), SW_ERR_RANGE);
    m.xyz[4] = NAN;
    assert_int_equal(sw_mesh_force(&f, &m, &mo, &ter, 0), SW_ERR_INVALID);
    /* an empty mesh carries nothing */
    sw_mesh none = {0, NULL};
    assert_int_equal(sw_mesh_force(&f, &none, &mo, &ter, 0), SW_OK);
    assert_true(f.force[2] == 0 && f.elements_total == 0);
    sw_mesh_free(&m);
    tri_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_cylinder_spec6_force),
        cmocka_unit_test(test_cylinder_spec6_sinkage),
        cmocka_unit_test(test_cylinder_resolution),
        cmocka_unit_test(test_rigid_translation),
        cmocka_unit_test(test_mirror_y),
        cmocka_unit_test(test_vertical_descent_symmetric),
        cmocka_unit_test(test_clipped_triangle_closed_form),
        cmocka_unit_test(test_dh_front_box),
        cmocka_unit_test(test_dh_rule_single_triangle),
        cmocka_unit_test(test_reader_reference_shell),
        cmocka_unit_test(test_reader_roundtrip_and_order),
        cmocka_unit_test(test_reader_errors),
        cmocka_unit_test(test_reader_is_silent),
        cmocka_unit_test(test_head_anchor),
        cmocka_unit_test(test_force_arguments),
    };
    return cmocka_run_group_tests(tests, group_setup, group_teardown);
}
