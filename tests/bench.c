/* Benchmarks (issue: core, Performance).  Prints:
 *  - element evaluations per second of the DRFM kernel on one core;
 *  - the median wall time of one steady-state solve of the default design
 *    at the default resolution (moving at 20 deg, and at the default 15 deg).
 * `bench --quick` runs a short version (a smoke test under ctest). */
#define _POSIX_C_SOURCE 200809L
#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sidewind/sidewind.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Reproducible pseudo-random numbers (xorshift). */
static unsigned long long rng = 88172645463325252ULL;
static double urand(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return (double)(rng >> 11) * (1.0 / 9007199254740992.0);
}

static double bench_kernel(size_t n, int reps)
{
    double *buf = malloc(11 * n * sizeof(double));
    double *a[11];
    for (int i = 0; i < 11; i++) a[i] = buf + (size_t)i * n;
    for (size_t i = 0; i < n; i++) {
        /* random unit normals and velocities, half of them leading */
        double z = 2 * urand() - 1, ph = 2 * M_PI * urand(), r = sqrt(1 - z * z);
        a[0][i] = r * cos(ph);
        a[1][i] = r * sin(ph);
        a[2][i] = z;
        a[3][i] = urand() - 0.5;
        a[4][i] = urand() - 0.5;
        a[5][i] = urand() - 0.5;
        a[6][i] = 0.01 * urand();
        a[7][i] = 1e-5;
    }
    sw_terrain t;
    sw_terrain_default(&t);
    sw_drfm_params p;
    sw_drfm_params_init(&p, &t);
    sw_elements e = {a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7]};
    double best = INFINITY, sink = 0;
    for (int r = 0; r < reps; r++) {
        double t0 = now();
        sw_drfm_forces(&p, n, &e, a[8], a[9], a[10]);
        double dt = now() - t0;
        if (dt < best) best = dt;
        sink += a[8][r % n];
    }
    if (sink == 12345.678) puts("");
    free(buf);
    return (double)n / best;
}

static double bench_solve(double slope_deg, int reps, sw_steady_result *last)
{
    sw_design d;
    sw_design_default(&d);
    d.slope = slope_deg * M_PI / 180;
    sw_terrain t;
    sw_terrain_default(&t);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    double *ts = malloc((size_t)reps * sizeof *ts);
    for (int r = 0; r < reps; r++) {
        double t0 = now();
        sw_steady_solve(last, &d, &t, &o);
        ts[r] = now() - t0;
    }
    qsort(ts, (size_t)reps, sizeof *ts, cmp);
    double med = ts[reps / 2];
    free(ts);
    return med;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && !strcmp(argv[1], "--quick");
    size_t n = 4096; /* fits L1/L2: the kernel, not memory, is measured */
    int reps = quick ? 200 : 20000;
    double eps = bench_kernel(n, reps);
    printf("drfm kernel: %.1f million element evaluations per second (one core, batch %zu, best of %d)\n",
           eps / 1e6, n, reps);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    printf("steady solve (default resolution n_phi %d, n_psi %d, glass-beads-1mm, 1.5 rev/s):\n", o.n_phi, o.n_psi);
    double slopes[] = {20.0, 15.0, 0.0};
    for (int i = 0; i < 3; i++) {
        sw_steady_result r;
        double med = bench_solve(slopes[i], quick ? 5 : 201, &r);
        printf("  slope %4.1f deg: median %.3f ms (%s, speed %.3f mm/s, %d force evaluations)\n", slopes[i],
               med * 1e3, r.stuck ? "stuck" : (r.converged ? "moving" : "not converged"), r.speed * 1e3,
               r.evaluations);
    }
    return 0;
}
