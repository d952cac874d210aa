/* Benchmark of the optimizer (issue 4, Performance): the paper-robot study
 * (slope and motor speed on glass beads) and the geometry study (helix
 * angle, coils, rod length), with the study's own algorithm and with
 * others, over repeated runs: wall time (median) and evaluations.  Target:
 * the paper-robot study in <= 10 s on the project's 2-core machine.
 *
 *   bench_optimize [--quick] [--gradients] [--repeat N] [DESIGNS_DIR]
 *
 * --gradients runs only the study's algorithm and ipopt (the one that uses
 * the gradient stencils).
 * --quick (the ctest smoke run) runs each study once with its own
 * algorithm and fails if the paper-robot study takes more than 10 s. */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sidewind/sidewind.h"

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* Median wall time of `repeat` runs; the last run's result in *last. */
static int bench(const sw_problem *s, const char *alg, int repeat, double *median, sw_opt_result **last)
{
    sw_problem t = *s;
    if (alg) snprintf(t.algorithm, sizeof t.algorithm, "%s", alg);
    double *w = malloc((size_t)repeat * sizeof *w);
    if (!w) return -1;
    *last = NULL;
    for (int i = 0; i < repeat; i++) {
        sw_opt_result *r = NULL;
        int st = sw_optimize(&r, &t, NULL, NULL);
        if (st) {
            fprintf(stderr, "bench_optimize: %s\n", sw_errmsg());
            free(w);
            return -1;
        }
        w[i] = r->wall_time;
        if (*last) sw_opt_result_free(*last);
        *last = r;
    }
    qsort(w, (size_t)repeat, sizeof *w, cmp);
    *median = w[repeat / 2];
    free(w);
    return 0;
}

static void row(const char *study, const char *alg, double t, const sw_opt_result *r, const sw_problem *s)
{
    long ng = 0;
    for (size_t i = 0; i < r->n_history; i++) ng += r->history[i].stage == SW_STAGE_GRADIENT;
    printf("| %s | %s | %.3f s | %ld (%ld failed) | %ld | %.3f s | %.4f |", study, alg, t, r->evaluations, r->failed,
           ng, r->sensitivity ? r->sensitivity->wall_time : 0.0, r->best.objective);
    for (int i = 0; i < s->n_vars; i++) printf(" %s %.8g%s", s->vars[i].key, r->best.x[i], i + 1 < s->n_vars ? "," : "");
    printf(" |\n");
}

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* The gradient stage alone: sw_problem_gradient (what LD_ and Ipopt are
 * handed) at x, median wall time of `repeat` calls. */
static void gradient_row(const char *study, const sw_problem *s, const double *x, int repeat)
{
    double *w = malloc((size_t)repeat * sizeof *w), g[SW_OPT_MAX_VARS];
    if (!w) return;
    for (int i = 0; i < repeat; i++) {
        double t0 = now();
        if (sw_problem_gradient(g, NULL, NULL, s, x)) {
            printf("| %s | gradient failed: %s |\n", study, sw_errmsg());
            free(w);
            return;
        }
        w[i] = now() - t0;
    }
    qsort(w, (size_t)repeat, sizeof *w, cmp);
    int nc = 0;
    for (int i = 0; i < s->n_vars; i++) nc += !s->vars[i].discrete;
    printf("| %s | sw_problem_gradient at the best point (median of %d) | %.3f ms | %d | %d | - | - | d objective / dx:",
           study, repeat, 1e3 * w[repeat / 2], 1 + 2 * nc, 2 * nc);
    for (int i = 0; i < nc; i++) printf(" %.10g", g[i]);
    printf(" |\n");
    free(w);
}

int main(int argc, char **argv)
{
    int quick = 0, repeat = 5, grads = 0;
    const char *dir = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) quick = 1;
        else if (!strcmp(argv[i], "--gradients")) grads = 1;
        else if (!strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = atoi(argv[++i]);
        else dir = argv[i];
    }
    if (repeat < 1) repeat = 1;
    if (quick) repeat = 1;
    char base[1024];
    if (!dir) {
        const char *src = getenv("SW_SOURCE_DIR");
        snprintf(base, sizeof base, "%s/designs", src && *src ? src : ".");
        dir = base;
    }
    const char *studies[] = {"study-paper-robot.yaml", "study-geometry.yaml"};
    const char *names[] = {"paper-robot", "geometry"};
    const char *algs_full[] = {NULL, "ipopt", "nlopt:LN_COBYLA", "nlopt:LN_BOBYQA", "nlopt:GN_ISRES",
                               "nlopt:GN_ORIG_DIRECT_L"};
    int nalg = quick ? 1 : grads ? 2 : (int)(sizeof algs_full / sizeof algs_full[0]);
    printf("| study | algorithm | wall time (median of %d) | evaluations | of them gradient stencils | sensitivities | best "
           "objective | best point |\n",
           repeat);
    printf("|---|---|---|---|---|---|---|---|\n");
    int rc = 0;
    for (int k = 0; k < 2; k++) {
        char path[1400];
        snprintf(path, sizeof path, "%s/%s", dir, studies[k]);
        sw_problem s;
        if (sw_problem_load(&s, path)) {
            fprintf(stderr, "bench_optimize: %s\n", sw_errmsg());
            return 2;
        }
        for (int a = 0; a < nalg; a++) {
            double t;
            sw_opt_result *r;
            if (bench(&s, algs_full[a], repeat, &t, &r)) return 1;
            char label[200];
            snprintf(label, sizeof label, "%s%s", algs_full[a] ? algs_full[a] : s.algorithm,
                     algs_full[a] ? "" : " (the study's)");
            row(names[k], label, t, r, &s);
            if (k == 0 && !algs_full[a] && t > 10.0) {
                fprintf(stderr, "bench_optimize: the paper-robot study took %.2f s (target <= 10 s)\n", t);
                rc = 1;
            }
            if (!r->feasible) {
                fprintf(stderr, "bench_optimize: %s with %s found no feasible design\n", names[k], label);
                if (!algs_full[a]) rc = 1;
            }
            if (a == 0 && r->found) gradient_row(names[k], &s, r->best.x, quick ? 3 : 21);
            sw_opt_result_free(r);
        }
    }
    return rc;
}
