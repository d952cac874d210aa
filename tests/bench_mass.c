/* Benchmark of sw_parts_mass (the volume model, src/parts/volume.c) against
 * a steady solve of the same design (the evaluation it is part of when
 * mass_g: auto is resolved for every candidate of optimize, study and
 * sweep; issue 15: under 5 % of a solve).  Prints the median times and the
 * ratio for: the default design, called again and again; a design whose
 * hub reaches into its helix tube (coils 3, helix angle 80 deg: the slower
 * path of the model); and new designs one after another (rod length and
 * helix angle changed each call, each solved first as an evaluator would,
 * which also fills the per-thread cache of the anchors' hood the parts
 * geometry shares with the force model).
 *
 *   bench_mass            2001 calls per case (the solves: 201)
 *   bench_mass --quick    a smoke test under ctest */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sidewind/sidewind.h"
#include "benchutil.h"

/* Median time of sw_parts_mass on d, n calls. */
static double time_mass(const sw_design *d, int n, double *kg)
{
    double *t = malloc((size_t)n * sizeof *t);
    for (int i = 0; i < n; i++) {
        double t0 = bench_now();
        if (sw_parts_mass(d, kg)) {
            fprintf(stderr, "bench_mass: %s\n", sw_errmsg());
            exit(1);
        }
        t[i] = bench_now() - t0;
    }
    double m = bench_median(t, n);
    free(t);
    return m;
}

static double time_solve(const sw_design *d, const sw_terrain *tr, int n)
{
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw_steady_result r;
    double *t = malloc((size_t)n * sizeof *t);
    for (int i = 0; i < n; i++) {
        double t0 = bench_now();
        sw_steady_solve(&r, d, tr, &o);
        t[i] = bench_now() - t0;
    }
    double m = bench_median(t, n);
    free(t);
    return m;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && !strcmp(argv[1], "--quick");
    int nm = quick ? 21 : 2001, ns = quick ? 5 : 201;
    sw_design d, steep;
    sw_design_default(&d);
    sw_terrain tr;
    sw_terrain_default(&tr);
    double kg, kg2;
    double solve = time_solve(&d, &tr, ns);
    double mass = time_mass(&d, nm, &kg);
    printf("default design: steady solve median %.3f ms; sw_parts_mass median %.1f us (%.2f g), %.2f %% of the "
           "solve\n",
           solve * 1e3, mass * 1e6, kg * 1e3, 100 * mass / solve);
    steep = d;
    sw_design_set(&steep, "rod.coils", 3);
    sw_design_set(&steep, "rod.helix_angle_deg", 80);
    double solve2 = time_solve(&steep, &tr, ns);
    double mass2 = time_mass(&steep, nm, &kg2);
    printf("hub in the helix (3 coils, 80 deg): solve %.3f ms; mass %.1f us (%.2f g), %.2f %%\n", solve2 * 1e3,
           mass2 * 1e6, kg2 * 1e3, 100 * mass2 / solve2);
    /* new designs in turn, each solved, then weighed */
    int nn = quick ? 5 : 101;
    double *tm = malloc((size_t)nn * sizeof *tm), *tsv = malloc((size_t)nn * sizeof *tsv);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    for (int i = 0; i < nn; i++) {
        sw_design x = d;
        sw_design_set(&x, "rod.length_mm", 330 + 0.4 * i);
        sw_design_set(&x, "rod.helix_angle_deg", 58 + 0.04 * i);
        sw_steady_result r;
        double t0 = bench_now();
        sw_steady_solve(&r, &x, &tr, &o);
        double t1 = bench_now();
        if (sw_parts_mass(&x, &kg)) {
            fprintf(stderr, "bench_mass: %s\n", sw_errmsg());
            return 1;
        }
        tm[i] = bench_now() - t1;
        tsv[i] = t1 - t0;
    }
    double m3 = bench_median(tm, nn), s3 = bench_median(tsv, nn);
    printf("new designs in turn (rod length and helix angle): solve %.3f ms; mass %.1f us, %.2f %%\n", s3 * 1e3,
           m3 * 1e6, 100 * m3 / s3);
    free(tm);
    free(tsv);
    return 0;
}
