/* Benchmarks (issue: core, Performance).  Prints:
 *  - element evaluations per second of the DRFM kernel on one core;
 *  - the median wall time of one steady-state solve of the default design
 *    at the default resolution (moving at 20 deg, and at the default 15 deg).
 *  - the cost of one force evaluation and of one with its analytic Jacobian
 *    (model/cycle_jac.c) at the default design's steady state (15 deg), and
 *    what a forward-difference Jacobian would cost (3 more evaluations),
 *    and what an evaluation costs by part;
 *  - a 241-point sweep of the anchor slope (0-30 deg by 0.125) on one
 *    thread, warm-started case to case (study/sweep.c), median of 5;
 * each against issue 18's target.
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

#include "model/cycle.h"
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

/* Median wall time of the 241-point slope sweep of the default design on
 * one thread (the anchor ring of the design found once before: a sweep
 * over the slope keeps it). */
static double bench_sweep(int reps, long *evals)
{
    sw_design d;
    sw_design_default(&d);
    sw_terrain t;
    sw_terrain_default(&t);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw_sweep_axis ax = {"anchor.slope_deg", 0.0, 0.125, 241};
    sw_sweep_options so = SW_SWEEP_OPTIONS_INIT;
    so.jobs = 1;
    double *ts = malloc((size_t)reps * sizeof *ts);
    for (int r = 0; r < reps; r++) {
        sw_sweep *sw = NULL;
        if (sw_sweep_create(&sw, &d, &t, &o, &ax, 1)) return NAN;
        double t0 = now();
        sw_sweep_run(sw, &so);
        ts[r] = now() - t0;
        *evals = 0;
        for (size_t c = 0; c < ax.n; c++) *evals += sw_sweep_case_at(sw, c)->result.evaluations;
        sw_sweep_free(sw);
    }
    qsort(ts, (size_t)reps, sizeof *ts, cmp);
    double med = ts[reps / 2];
    free(ts);
    return med;
}

static double bench_solve_at(double slope_deg, int n_phi, int n_psi, int reps, sw_steady_result *last)
{
    sw_design d;
    sw_design_default(&d);
    d.slope = slope_deg * M_PI / 180;
    sw_terrain t;
    sw_terrain_default(&t);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    if (n_phi > 0) o.n_phi = n_phi;
    if (n_psi > 0) o.n_psi = n_psi;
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

static double bench_solve(double slope_deg, int reps, sw_steady_result *last)
{
    return bench_solve_at(slope_deg, 0, 0, reps, last);
}

/* Median times of a force evaluation and of one with its Jacobian at the
 * state of r (the ring cache defeated: every solver step moves V). */
static void bench_jacobian(const sw_steady_result *r, int reps, int n_phi, int n_psi, int body_only, double *t_eval,
                           double *t_jac)
{
    sw_design d;
    sw_design_default(&d);
    d.slope = 15.0 * M_PI / 180;
    sw_terrain t;
    sw_terrain_default(&t);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    o.n_phi = n_phi;
    o.n_psi = n_psi;
    o.body_only = body_only;
    sw__cycle c;
    if (sw__cycle_init(&c, &d, &t, &o)) return;
    double *te = malloc(2 * (size_t)reps * sizeof *te), *tj = te + reps, J[3][3];
    sw__cycle_out e;
    for (int i = 0; i < reps; i++) {
        double dv = 1e-9 * (i + 1), t0 = now();
        sw__cycle_evaluate(&c, r->vx, r->vy + dv, r->ride_height, &e);
        double t1 = now();
        sw__cycle_evaluate_jac(&c, r->vx + dv, r->vy, r->ride_height, &e, J);
        double t2 = now();
        te[i] = t1 - t0;
        tj[i] = t2 - t1;
    }
    qsort(te, (size_t)reps, sizeof *te, cmp);
    qsort(tj, (size_t)reps, sizeof *tj, cmp);
    *t_eval = te[reps / 2];
    *t_jac = tj[reps / 2];
    free(te);
    sw__cycle_free(&c);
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
    sw_steady_result r15;
    for (int i = 0; i < 3; i++) {
        sw_steady_result r;
        double med = bench_solve(slopes[i], quick ? 5 : 201, &r);
        printf("  slope %4.1f deg: median %.3f ms (%s, speed %.3f mm/s, %d force evaluations)%s\n", slopes[i],
               med * 1e3, r.stuck ? "stuck" : (r.converged ? "moving" : "not converged"), r.speed * 1e3,
               r.evaluations, slopes[i] == 15.0 ? (med <= 0.3e-3 ? "; target <= 0.3 ms: met" : "; target <= 0.3 ms: not met") : "");
        if (slopes[i] == 15.0) r15 = r;
    }
    double te = 0, tj = 0;
    bench_jacobian(&r15, quick ? 20 : 2001, o.n_phi, o.n_psi, 0, &te, &tj);
    printf("force at the 15 deg steady state: median %.1f us; with its analytic Jacobian %.1f us (%.2f evaluations; "
           "a forward-difference one: 4)\n",
           te * 1e6, tj * 1e6, tj / te);
    /* what an evaluation costs by part: the solver's coarse resolution
     * (half the nodes each way, model/steady.c) and the body without the
     * anchors */
    double tc = 0, tb = 0, tcb = 0;
    bench_jacobian(&r15, quick ? 20 : 2001, (o.n_phi / 4) * 2, o.n_psi / 2, 0, &tc, &tj);
    bench_jacobian(&r15, quick ? 20 : 2001, o.n_phi, o.n_psi, 1, &tb, &tj);
    bench_jacobian(&r15, quick ? 20 : 2001, (o.n_phi / 4) * 2, o.n_psi / 2, 1, &tcb, &tj);
    printf("  by part: coarse (n_phi %d, n_psi %d) %.1f us; body alone %.1f us, coarse %.1f us (anchors %.1f us)\n",
           (o.n_phi / 4) * 2, o.n_psi / 2, tc * 1e6, tb * 1e6, tcb * 1e6, (te - tb) * 1e6);
    /* how a solve grows with the resolution (elements ~ n_phi n_psi) */
    static const int res[][2] = {{48, 8}, {96, 8}, {96, 16}, {192, 16}, {96, 32}, {192, 32}};
    printf("the 15 deg solve by resolution (n_phi x n_psi: median, evaluations):");
    for (size_t i = 0; i < sizeof res / sizeof res[0]; i++) {
        sw_steady_result r;
        double med = bench_solve_at(15.0, res[i][0], res[i][1], quick ? 3 : 51, &r);
        printf("%s %dx%d %.3f ms (%d)", i ? "," : "", res[i][0], res[i][1], med * 1e3, r.evaluations);
    }
    printf("\n");
    long sev = 0;
    double tsw = bench_sweep(quick ? 1 : 5, &sev);
    printf("slope sweep, 241 points (0-30 deg by 0.125, one thread, warm starts): median %.1f ms, %ld force "
           "evaluations (%.3f ms a case)%s\n",
           tsw * 1e3, sev, tsw * 1e3 / 241, tsw <= 30e-3 ? "; target <= 30 ms: met" : "; target <= 30 ms: not met");
    return 0;
}
