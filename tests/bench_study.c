/* Benchmark of design studies (issue 6): a 1000-case study of the paper's
 * robot on glass beads (a Latin hypercube over anchor slope 0-30 deg and
 * motor speed 0.5-3 rev/s, default resolution), run into a fresh SQLite
 * database with 1 and with 2 threads: cases per second and the scaling.
 * Also the same cases evaluated without a database on one thread, which
 * separates the solver's cost from the database's.  Prints the mix of
 * moving, stuck and failed cases the figure covers, with each kind's share
 * of the time and its force evaluations a case (a case without a steady
 * state runs every fallback).  Median of `reps` runs.
 *
 *   build/tests/bench_study            (1000 cases, 3 repetitions)
 *   build/tests/bench_study --quick    (50 cases, 1 repetition: a smoke test) */
#define _POSIX_C_SOURCE 200809L

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <sidewind/sidewind.h>

#include "benchutil.h"

static int fail(const char *what)
{
    fprintf(stderr, "bench_study: %s: %s\n", what, sw_errmsg());
    return 1;
}

/* One run into a new database; returns the wall time or a negative value. */
static double run_once(const sw_problem *s, const sw_study_plan *p, const char *dir, int jobs, int rep)
{
    char db[512];
    snprintf(db, sizeof db, "%s/j%d-r%d.db", dir, jobs, rep);
    sw_study_run_options o = SW_STUDY_RUN_OPTIONS_INIT;
    o.jobs = jobs;
    sw_study_run_info info;
    double t0 = bench_now();
    if (sw_study_run(&info, s, p, db, &o) != SW_OK || info.done != p->n_cases) return -1;
    double t = bench_now() - t0;
    unlink(db);
    return t;
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && !strcmp(argv[1], "--quick");
    long n = quick ? 50 : 1000;
    int reps = quick ? 1 : 3;
    sw_problem *s = malloc(sizeof *s);
    if (!s) return 1;
    sw_problem_init(s);
    snprintf(s->name, sizeof s->name, "bench");
    if (sw_problem_add_range(s, "anchor.slope_deg", 0, 30) || sw_problem_add_range(s, "motor.speed_rps", 0.5, 3))
        return fail("variables");
    sw_study_cases cases;
    sw_study_cases_init(&cases);
    if (sw_study_cases_add_lhs(&cases, n, 1)) return fail("cases");
    sw_study_plan *p = NULL;
    double tp = bench_now();
    if (sw_study_plan_make(&p, s, &cases)) return fail("plan");
    tp = bench_now() - tp;

    char dir[] = "/tmp/bench_study.XXXXXX";
    if (!mkdtemp(dir)) return fail("mkdtemp");

    /* the solver alone, one thread, no database; and the mix of cases */
    long moving = 0, stuck = 0, failed = 0;
    /* time and force evaluations by kind of case: moving, stuck, none */
    double tk[3] = {0, 0, 0};
    long ek[3] = {0, 0, 0};
    double t0 = bench_now();
    for (long i = 0; i < p->n_cases; i++) {
        sw_case_status st[SW_OPT_MAX_TERRAINS];
        sw_steady_result r[SW_OPT_MAX_TERRAINS];
        char msg[256];
        double tc = bench_now();
        sw_study_case_eval(st, r, msg, sizeof msg, s, p->cases[i].x);
        int k = st[0] == SW_CASE_OK ? 0 : st[0] == SW_CASE_STUCK ? 1 : 2;
        tk[k] += bench_now() - tc;
        ek[k] += r[0].evaluations;
        moving += k == 0;
        stuck += k == 1;
        failed += k == 2;
    }
    double t_solve = bench_now() - t0;

    double t1[8], t2[8];
    for (int r = 0; r < reps; r++) {
        t1[r] = run_once(s, p, dir, 1, r);
        t2[r] = run_once(s, p, dir, 2, r);
        if (t1[r] < 0 || t2[r] < 0) {
            rmdir(dir);
            return fail("run");
        }
    }
    rmdir(dir);
    double m1 = bench_median(t1, reps), m2 = bench_median(t2, reps);
    printf("bench_study: %ld cases (Latin hypercube: slope 0-30 deg x motor 0.5-3 rev/s, glass-beads-1mm, "
           "n_phi %d x n_psi %d): %ld moving, %ld stuck, %ld without a steady state\n",
           p->n_cases, s->model.n_phi, s->model.n_psi, moving, stuck, failed);
    printf("  plan                          %8.4f s\n", tp);
    printf("  solver only, 1 thread, no db  %8.3f s  %7.0f cases/s\n", t_solve, (double)n / t_solve);
    static const char *const kind[3] = {"moving", "stuck", "without a steady state"};
    long nk[3] = {moving, stuck, failed};
    for (int k = 0; k < 3; k++)
        if (nk[k] > 0)
            printf("    %-22s %5ld cases: %5.1f %% of the time, %.3f ms and %.0f force evaluations a case\n", kind[k],
                   nk[k], 100.0 * tk[k] / t_solve, tk[k] / (double)nk[k] * 1e3, (double)ek[k] / (double)nk[k]);
    printf("  study, 1 job                  %8.3f s  %7.0f cases/s  (median of %d)\n", m1, (double)n / m1, reps);
    printf("  study, 2 jobs                 %8.3f s  %7.0f cases/s  (median of %d)\n", m2, (double)n / m2, reps);
    printf("  scaling 1 -> 2 jobs           %8.2fx\n", m1 / m2);
    printf("  database cost per case        %8.1f us (1 job, vs the solver alone)\n", (m1 - t_solve) / (double)n * 1e6);
    printf("  target: >= 500 cases/s on 2 cores (issue 6): %s; >= 5000 cases/s (issue 18): %s\n",
           (double)n / m2 >= 500 ? "met" : "NOT met", (double)n / m2 >= 5000 ? "met" : "NOT met");
    sw_study_plan_free(p);
    sw_study_cases_clear(&cases);
    free(s);
    /* a failed case is data (a near-stuck design may have no steady motion);
     * the figure must cover both kinds of solve */
    return moving > 0 && stuck > 0 ? 0 : 1;
}
