/* Benchmark of `sidewind force` in process (issue 18, "mesh input at file
 * speed"): the read of a binary STL by sidewind's own reader and by assimp,
 * the force on it (sw_mesh_force: clipping and the DRFM kernel) and their
 * sum, for meshes of 10k to 500k facets of one body.
 *
 * The body ("a 15-degree sine body"): a closed tube of radius 5 mm whose
 * axis is the sine y = A sin(2 pi x / lambda), lambda = 150 mm, two
 * wavelengths long, its amplitude A = lambda tan(15 deg) / (2 pi) = 6.40 mm
 * making the axis cross x at 15 degrees; NA = 140 vertices around, NL rings
 * along (2 NA NL facets of the wall, NA of each flat cap, outward winding).
 * 154 000 facets (NL = 549) make the 7.7 MB file of the issue.  It lies in
 * the sand with its axis at z = 0 under a surface at z = 2 mm, moving at
 * (0, 10, -1) mm/s and turning at 0.1 rad/s about z through (150, 0, 0) mm.
 *
 *   bench_force                 the table (10k, 50k, 154k, 500k facets)
 *   bench_force --quick         a smoke run (10k facets, one repetition)
 *   bench_force --write FILE [--facets N]   write the body (default 154 000
 *                               facets) as a binary STL and exit (to time
 *                               the whole `sidewind force FILE` process)
 *
 * It checks on the way that both readers give the same triangles bit for
 * bit, and the same force, and that the body's volume (divergence theorem)
 * is positive (outward winding).  The recorded figure of the peer,
 * a vectorised Octave implementation with its STL read, is 0.2 s end to
 * end for the 154k-facet file (Octave is not installed here to run it). */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include "benchutil.h"
#include "model/stl.h"
#include "sidewind/sidewind.h"

enum { NA = 140 };
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
static const double OCTAVE_PEER_S = 0.2; /* the recorded figure */

static void put_f32(unsigned char *b, double x)
{
    float v = (float)x;
    uint32_t u;
    memcpy(&u, &v, 4);
    for (int k = 0; k < 4; k++) b[k] = (unsigned char)(u >> (8 * k));
}

/* Rings along the axis for about `facets` facets. */
static int rings_for(long facets)
{
    long nl = (facets - 2 * NA + NA) / (2 * NA);
    return nl < 2 ? 2 : (int)nl;
}

/* Point j of ring i (mm). */
static void ring_point(int i, int nl, int j, double p[3])
{
    const double lam = 150.0, R = 5.0, A = lam * tan(15.0 * M_PI / 180.0) / (2 * M_PI);
    double x = 2 * lam * i / nl, k = 2 * M_PI / lam;
    double y = A * sin(k * x), dy = A * k * cos(k * x), nrm = sqrt(1 + dy * dy);
    double th = 2 * M_PI * j / NA, c = cos(th), s = sin(th);
    /* n1 = (-dy, 1, 0) / |.|, n2 = z */
    p[0] = x + R * c * (-dy / nrm);
    p[1] = y + R * c * (1 / nrm);
    p[2] = R * s;
}

static void centre(int i, int nl, double p[3])
{
    const double lam = 150.0, A = lam * tan(15.0 * M_PI / 180.0) / (2 * M_PI);
    double x = 2 * lam * i / nl;
    p[0] = x;
    p[1] = A * sin(2 * M_PI * x / lam);
    p[2] = 0;
}

static unsigned char *put_tri(unsigned char *b, const double *a, const double *c, const double *d)
{
    memset(b, 0, 12); /* normal: ignored by the readers */
    const double *v[3] = {a, c, d};
    for (int q = 0; q < 3; q++)
        for (int k = 0; k < 3; k++) put_f32(b + 12 + 12 * q + 4 * k, v[q][k]);
    b[48] = b[49] = 0;
    return b + 50;
}

/* The body as a binary STL; returns the facet count (0 on failure). */
static long write_body(const char *path, long facets)
{
    int nl = rings_for(facets);
    long n = 2L * NA * nl + 2L * NA;
    unsigned char *buf = malloc(84 + 50 * (size_t)n);
    if (!buf) return 0;
    memset(buf, ' ', 80);
    memcpy(buf, "solid sine body, 15 deg (sidewind bench_force)", 46);
    for (int k = 0; k < 4; k++) buf[80 + k] = (unsigned char)((uint32_t)n >> (8 * k));
    unsigned char *b = buf + 84;
    double p00[3], p10[3], p01[3], p11[3], c[3];
    for (int i = 0; i < nl; i++)
        for (int j = 0; j < NA; j++) {
            ring_point(i, nl, j, p00);
            ring_point(i + 1, nl, j, p10);
            ring_point(i, nl, (j + 1) % NA, p01);
            ring_point(i + 1, nl, (j + 1) % NA, p11);
            /* along x then around: (x-ring) x (around) points inward, so
             * the around direction comes first */
            b = put_tri(b, p00, p01, p10);
            b = put_tri(b, p10, p01, p11);
        }
    for (int e = 0; e < 2; e++) {
        int i = e ? nl : 0;
        centre(i, nl, c);
        for (int j = 0; j < NA; j++) {
            ring_point(i, nl, j, p00);
            ring_point(i, nl, (j + 1) % NA, p01);
            b = e ? put_tri(b, c, p00, p01) : put_tri(b, c, p01, p00);
        }
    }
    FILE *f = fopen(path, "wb");
    int ok = f && fwrite(buf, 1, 84 + 50 * (size_t)n, f) == 84 + 50 * (size_t)n;
    if (f && fclose(f) != 0) ok = 0;
    free(buf);
    return ok ? n : 0;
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

/* Median seconds of `reps` loads (use_assimp) of path; the last mesh kept. */
static double time_load(const char *path, int use_assimp, int reps, sw_mesh *keep)
{
    double t[16];
    for (int r = 0; r < reps; r++) {
        sw_mesh m;
        double t0 = bench_now();
        int st = sw__mesh_load(&m, path, 1e-3, use_assimp);
        t[r] = bench_now() - t0;
        if (st) {
            fprintf(stderr, "bench_force: %s\n", sw_errmsg());
            exit(1);
        }
        if (r + 1 < reps) sw_mesh_free(&m);
        else *keep = m;
    }
    return bench_median(t, reps);
}

static double time_force(const sw_mesh *m, int reps, sw_body_force *bf)
{
    sw_terrain ter;
    sw_terrain_default(&ter);
    sw_rigid_motion mo = {{0, 0.010, -0.001}, {0, 0, 0.1}, {0.150, 0, 0}};
    double t[16];
    for (int r = 0; r < reps; r++) {
        double t0 = bench_now();
        int st = sw_mesh_force(bf, m, &mo, &ter, 0.002);
        t[r] = bench_now() - t0;
        if (st) {
            fprintf(stderr, "bench_force: %s\n", sw_errmsg());
            exit(1);
        }
    }
    return bench_median(t, reps);
}

/* One row of the table; 0 if the two readers agree. */
static int row(const char *path, long facets, int reps)
{
    long n = write_body(path, facets);
    if (!n) {
        fprintf(stderr, "bench_force: cannot write %s\n", path);
        return 1;
    }
    sw_mesh mf, ma;
    sw_body_force ff, fa;
    double tf = time_load(path, 0, reps, &mf);
    double ta = time_load(path, 1, reps > 3 ? 3 : reps, &ma);
    double tk = time_force(&mf, reps, &ff);
    (void)time_force(&ma, 1, &fa);
    int same = mf.n_tri == ma.n_tri && memcmp(mf.xyz, ma.xyz, 9 * mf.n_tri * sizeof *mf.xyz) == 0 &&
               memcmp(&ff, &fa, sizeof ff) == 0;
    double vol = volume(&mf);
    printf("%8ld %6.1f | %8.2f %8.2f %8.2f | %8.1f %8.1f | %6.0fx | %s, Fy %.6g N, %zu active\n", n,
           (84 + 50.0 * n) / 1e6, 1e3 * tf, 1e3 * tk, 1e3 * (tf + tk), 1e3 * ta, 1e3 * (ta + tk), ta / tf,
           same && vol > 0 ? "same" : "DIFFERENT", ff.force[1], ff.elements_active);
    sw_mesh_free(&mf);
    sw_mesh_free(&ma);
    return !(same && vol > 0);
}

int main(int argc, char **argv)
{
    int quick = 0;
    const char *write = NULL;
    long facets = 154000;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) quick = 1;
        else if (!strcmp(argv[i], "--write") && i + 1 < argc) write = argv[++i];
        else if (!strcmp(argv[i], "--facets") && i + 1 < argc) facets = atol(argv[++i]);
        else {
            fprintf(stderr, "usage: bench_force [--quick] [--write FILE [--facets N]]\n");
            return 2;
        }
    }
    if (write) {
        long n = write_body(write, facets);
        if (!n) {
            fprintf(stderr, "bench_force: cannot write %s\n", write);
            return 1;
        }
        printf("%s: %ld facets, %ld bytes\n", write, n, 84 + 50 * n);
        return 0;
    }
#ifdef __GLIBC__
    /* every large array fresh from the kernel, as in a new process: glibc
     * would otherwise raise its mmap threshold after the first free and
     * hand the next read warm pages (its first touches, ~10 us a 4 kB page
     * on the project's VM, are most of a cold read) */
    mallopt(M_MMAP_THRESHOLD, 128 * 1024);
#endif
    char path[256];
    const char *tmp = getenv("TMPDIR");
    snprintf(path, sizeof path, "%s/sw_bench_force_%ld.stl", tmp && *tmp ? tmp : "/tmp", (long)getpid());
    printf("sine body (15 deg), binary STL; times in ms, median of %d (assimp: of %d); memory fresh from the\n"
           "kernel for each read, as in a new process\n",
           quick ? 1 : 9, quick ? 1 : 3);
    printf("  facets     MB |  fast rd   kernel    total | assimp rd   total | rd gain | check\n");
    static const long sizes[] = {10000, 50000, 154000, 500000};
    int bad = 0;
    for (size_t s = 0; s < (quick ? 1 : sizeof sizes / sizeof sizes[0]); s++)
        bad |= row(path, sizes[s], quick ? 1 : 9);
    remove(path);
    printf("target: sidewind force on the 154k-facet file >= 10x the Octave peer's recorded %.1f s end to\n"
           "end, i.e. <= %.0f ms for the whole process (start, read, force, output; time it from outside)\n",
           OCTAVE_PEER_S, 1e3 * OCTAVE_PEER_S / 10);
    if (bad) fprintf(stderr, "bench_force: the fast reader and assimp disagree (or the winding is inward)\n");
    return bad;
}
