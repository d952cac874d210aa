/* Benchmark of `sidewind export` on the embedded default design: all four
 * parts at the default tolerance, meshed, checked, written (binary STL) and
 * read back, as sw_parts_export does it.  Prints the wall time of each run,
 * the median, and the triangle counts.  Target (issue 3): <= 3 s wall on
 * the project's 2-core machine.
 *
 *   bench_export            5 runs (and one per format)
 *   bench_export --quick    1 run: a smoke test under ctest (fails above 30 s) */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "sidewind/sidewind.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp_d(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && !strcmp(argv[1], "--quick");
    int runs = quick ? 1 : 5;
    char dir[256];
    const char *base = getenv("TMPDIR");
    snprintf(dir, sizeof dir, "%s/sw_bench_export.XXXXXX", base && *base ? base : "/tmp");
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    sw_design d;
    sw_design_default(&d);
    static sw_export_result r;
    double t[8];
    printf("export of the default design (%s): all parts, tolerance 0.01 mm, 10 deg, binary STL\n", d.name);
    for (int i = 0; i < runs; i++) {
        sw_parts_options o = SW_PARTS_OPTIONS_INIT;
        double t0 = now_s();
        if (sw_parts_export(&r, &d, dir, &o)) {
            fprintf(stderr, "bench_export: %s\n", sw_errmsg());
            return 1;
        }
        t[i] = now_s() - t0;
        printf("  run %d: %.3f s\n", i + 1, t[i]);
    }
    qsort(t, (size_t)runs, sizeof t[0], cmp_d);
    size_t total = 0;
    printf("  %-12s %10s %14s %9s\n", "part", "triangles", "volume mm^3", "seconds");
    for (int i = 0; i < r.n_parts; i++) {
        printf("  %-12s %10zu %14.1f %9.3f\n", r.parts[i].name, r.parts[i].triangles, r.parts[i].volume_mm3,
               r.parts[i].seconds);
        total += r.parts[i].triangles;
    }
    printf("  all parts: %zu triangles; wall time median %.3f s, best %.3f s (target <= 3 s)\n", total,
           t[runs / 2], t[0]);
    if (!quick) {
        static const char *const fmts[] = {"stl", "3mf", "obj", "ply"};
        for (int f = 0; f < 4; f++) {
            sw_parts_options o = SW_PARTS_OPTIONS_INIT;
            sw_part_format_from_str(fmts[f], &o.format);
            double t0 = now_s();
            if (sw_parts_export(&r, &d, dir, &o)) {
                fprintf(stderr, "bench_export: %s\n", sw_errmsg());
                return 1;
            }
            printf("  --format %-4s %.3f s\n", fmts[f], now_s() - t0);
        }
    }
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    if (system(cmd) != 0) fprintf(stderr, "bench_export: could not remove %s\n", dir);
    return t[runs / 2] > 30 ? 1 : 0;
}
