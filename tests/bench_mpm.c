/* MPM throughput: particle-steps per second on one thread and on all
 * threads, for the calibration's scene (a settled glass-bead bed with a
 * cylinder dragged through it).  Prints figures; asserts nothing but that
 * the runs succeed.  --quick: a small smoke run (ctest bench_mpm_smoke).
 *
 *   bench_mpm [--quick] [--cells N]   (N cells per 40 mm diameter, default 16) */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sidewind/mpm.h"
#include "sidewind/status.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* The calibration's geometry: D = 40 mm, axis one radius deep, bed 2 D
 * deep, container 6 D x 3 D. */
static sw_mpm *scene(int cells, int threads)
{
    const double D = 0.04;
    sw_mpm_material m = SW_MPM_MATERIAL_INIT;
    sw_mpm_options o = SW_MPM_OPTIONS_INIT;
    o.dx = D / cells;
    o.threads = threads;
    o.max_speed = 0.26;
    sw_mpm *s = NULL;
    if (sw_mpm_create(&s, &m, &o, 6 * D, 3 * D) || sw_mpm_set_body(s, SW_MPM_BODY_CYLINDER, 1.5 * D, 1.5 * D, D / 2, 0) ||
        sw_mpm_add_box(s, 0, 0, 6 * D, 2 * D, 0, 0)) {
        fprintf(stderr, "bench_mpm: %s\n", sw_errmsg());
        sw_mpm_free(s);
        return NULL;
    }
    sw_mpm_set_body_velocity(s, 0.2, 0);
    return s;
}

static int run(int cells, int threads, long steps, double *rate, size_t *np)
{
    sw_mpm *s = scene(cells, threads);
    if (!s) return 1;
    /* warm-up: first touch, first sort */
    if (sw_mpm_step(s, 20)) goto fail;
    double t0 = now();
    if (sw_mpm_step(s, steps)) goto fail;
    double t = now() - t0;
    *np = sw_mpm_particle_count(s);
    *rate = (double)*np * (double)steps / t;
    sw_mpm_free(s);
    return 0;
fail:
    fprintf(stderr, "bench_mpm: %s\n", sw_errmsg());
    sw_mpm_free(s);
    return 1;
}

int main(int argc, char **argv)
{
    int quick = 0, cells = 16;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) quick = 1;
        else if (!strcmp(argv[i], "--cells") && i + 1 < argc) cells = atoi(argv[++i]);
        else {
            fprintf(stderr, "usage: bench_mpm [--quick] [--cells N]\n");
            return 2;
        }
    }
    if (quick) cells = 8;
    if (cells < 4 || cells > 64) return 2;
    long steps = quick ? 50 : 2000;
    int all = omp_get_max_threads();
    double r1, rn = 0;
    size_t np;
    if (run(cells, 1, steps, &r1, &np)) return 1;
    printf("bench_mpm: %zu particles (dx %.3g mm), %ld steps\n", np, 40.0 / cells, steps);
    printf("  1 thread : %.3g particle-steps/s\n", r1);
    if (all > 1) {
        if (run(cells, all, steps, &rn, &np)) return 1;
        printf("  %d threads: %.3g particle-steps/s (%.2f x; %.3g per thread)\n", all, rn, rn / r1, rn / all);
    }
    printf("  target: 5e6 particle-steps/s per core\n");
    return 0;
}
