/* Benchmark of the terrain fit (issue 14, Performance): the shipped
 * synthetic experiments (designs/experiments-synthetic.csv, 12 rows) fitted
 * on one thread at the default resolution, for one, two and three keys,
 * with Levenberg-Marquardt and with BOBYQA: wall time (median of the
 * repeats), chi^2 evaluations (each a solve of every row) and solves per
 * second.  Target: 3 keys to 12 rows in under 2 s on one core.
 *
 *   bench_fit [--quick] [--repeat N] [DESIGNS_DIR]
 *
 * --quick (the ctest smoke run): the 3-key LM fit once, at a coarse
 * resolution; fails only if the fit fails (timings belong to the full run). */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "sidewind/sidewind.h"

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static int bench(const sw_experiments *e, const char *keys, sw_fit_options o, int repeat)
{
    sw_fit_key_spec ks[SW_FIT_MAX_KEYS];
    int n = 0;
    char buf[256];
    snprintf(buf, sizeof buf, "%s", keys);
    for (char *save = NULL, *t = strtok_r(buf, ",", &save); t; t = strtok_r(NULL, ",", &save)) {
        snprintf(ks[n].key, sizeof ks[n].key, "%s", t);
        ks[n].lo = ks[n].hi = NAN;
        n++;
    }
    sw_terrain start;
    sw_terrain_default(&start);
    double w[64];
    sw_fit_result r;
    memset(&r, 0, sizeof r);
    for (int i = 0; i < repeat; i++) {
        sw_fit_result_free(&r);
        double t0 = now_s();
        int st = sw_terrain_fit(&r, e, &start, ks, n, &o);
        w[i] = now_s() - t0;
        if (st) {
            fprintf(stderr, "bench_fit: %s: %s\n", keys, sw_errmsg());
            return -1;
        }
    }
    qsort(w, (size_t)repeat, sizeof *w, cmp);
    double med = w[repeat / 2];
    printf("| %s | %s | %.3f s | %d | %.0f | %.4g |", keys, o.method == SW_FIT_LM ? "lm" : "bobyqa", med,
           r.evaluations, (double)r.evaluations * (double)e->n / med, r.dof > 0 ? r.chi2 / (double)r.dof : NAN);
    for (int j = 0; j < r.n_keys; j++) printf(" %s %.5g,", r.key[j].key, r.value[j]);
    printf(" |\n");
    sw_fit_result_free(&r);
    return 0;
}

int main(int argc, char **argv)
{
    int quick = 0, repeat = 5;
    const char *dir = NULL;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) quick = 1;
        else if (!strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = atoi(argv[++i]);
        else dir = argv[i];
    }
    if (repeat < 1 || repeat > 64) repeat = 5;
    char path[2048];
    if (dir) snprintf(path, sizeof path, "%s/experiments-synthetic.csv", dir);
    else if (getenv("SW_SOURCE_DIR"))
        snprintf(path, sizeof path, "%s/designs/experiments-synthetic.csv", getenv("SW_SOURCE_DIR"));
    else snprintf(path, sizeof path, "designs/experiments-synthetic.csv");
    sw_experiments e;
    if (sw_experiments_load(&e, path)) {
        fprintf(stderr, "bench_fit: %s\n", sw_errmsg());
        return 1;
    }
    sw_fit_options o = SW_FIT_OPTIONS_INIT;
    o.threads = 1;
    int rc = 0;
    printf("| keys | method | wall (median of %d) | chi^2 evaluations | row solves/s | chi^2/dof | fitted |\n",
           quick ? 1 : repeat);
    printf("|---|---|---|---|---|---|---|\n");
    if (quick) {
        o.model.n_phi = 24;
        o.model.n_psi = 4;
        rc |= bench(&e, "C,gamma0_deg,dh_k", o, 1);
    } else {
        static const char *const sets[] = {"dh_k", "C,dh_k", "C,gamma0_deg,dh_k", "zeta_N_per_cm3,dh_k,wall_friction_deg"};
        for (size_t i = 0; i < sizeof sets / sizeof sets[0]; i++) rc |= bench(&e, sets[i], o, repeat);
        o.method = SW_FIT_BOBYQA;
        o.xtol = 1e-6;
        rc |= bench(&e, "C,gamma0_deg,dh_k", o, repeat);
    }
    sw_experiments_free(&e);
    return rc ? 1 : 0;
}
