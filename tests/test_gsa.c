/* Global sensitivities of sampled studies (issue 16; sidewind/study.h,
 * sw_gsa_* and sw_study_gsa_*): the binning estimator of first-order Sobol
 * indices against closed forms (the Ishigami function, a linear additive
 * function, a function of one input only), the elementary effects on a
 * grid against exact derivatives, and one end-to-end study database. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <cmocka.h>

#include "sidewind/status.h"
#include "sidewind/study.h"

/* splitmix64: a reproducible uniform generator, independent of the library's */
static uint64_t sm_state;
static double urand(void)
{
    uint64_t z = (sm_state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return (double)(z >> 11) * 0x1.0p-53;
}

#define PI 3.14159265358979323846

/* Ishigami, a = 7, b = 0.1, X_i uniform on [-pi, pi]: V = a^2/8 + b pi^4/5 +
 * b^2 pi^8/18 + 1/2, V1 = (1 + b pi^4/5)^2 / 2, V2 = a^2/8, V3 = 0. */
static double ishigami(const double *x) { return sin(x[0]) + 7 * sin(x[1]) * sin(x[1]) + 0.1 * pow(x[2], 4) * sin(x[0]); }

static void ishigami_exact(double s[3])
{
    double a = 7, b = 0.1, p4 = pow(PI, 4);
    double v1 = 0.5 * (1 + b * p4 / 5) * (1 + b * p4 / 5), v2 = a * a / 8;
    double v = v1 + v2 + b * b * pow(PI, 8) * (1.0 / 18 - 1.0 / 50); /* + V13 */
    s[0] = v1 / v;
    s[1] = v2 / v;
    s[2] = 0;
}

/* One Ishigami sample of n random points; s1 of each input. */
static void ishigami_run(double s[3], double fl[3], double se[3], long n, uint64_t seed)
{
    double *x = malloc((size_t)n * 3 * sizeof *x), *y = malloc((size_t)n * sizeof *y), *xi = malloc((size_t)n * sizeof *xi);
    assert_non_null(x);
    assert_non_null(y);
    assert_non_null(xi);
    sm_state = seed;
    for (long j = 0; j < n; j++) {
        for (int i = 0; i < 3; i++) x[j * 3 + i] = -PI + 2 * PI * urand();
        y[j] = ishigami(&x[j * 3]);
    }
    for (int i = 0; i < 3; i++) {
        for (long j = 0; j < n; j++) xi[j] = x[j * 3 + i];
        int bins = 0;
        long used = 0;
        assert_int_equal(sw_gsa_first_order(&s[i], &fl[i], &se[i], &bins, &used, xi, y, n, 0), SW_OK);
        assert_int_equal(used, n);
        assert_true(bins >= 2 && bins <= SW_GSA_MAX_BINS);
    }
    free(x);
    free(y);
    free(xi);
}

/* The closed form first (S1 = 0.3139, S2 = 0.4424, S3 = 0: the issue's
 * values), then 20 random samples of 20 000 points.  Measured with this
 * estimator over 200 seeds (n = 20 000, 53 bins): standard deviations
 * 0.0048, 0.0060, 0.00074 for S1, S2, S3 and biases -0.0005, -0.0026,
 * 0.0000 (each +- 0.0004).  S2's bias is the binning's: the within-bin
 * variance of 7 sin^2 x over bins of width h = 2 pi / 53 is h^2/12
 * E[g'^2] = 0.029, 0.0021 of Var Y.  Tolerance of one sample: 4 sigma +
 * |bias| (0.020, 0.027, 0.003); of the mean of 20: 4 sigma / sqrt(20) +
 * |bias|.  The test prints what it measured, so a change of estimator
 * shows. */
static void test_ishigami(void **state)
{
    (void)state;
    double ex[3];
    ishigami_exact(ex);
    assert_true(fabs(ex[0] - 0.3139) < 1e-4);
    assert_true(fabs(ex[1] - 0.4424) < 1e-4);
    enum { R = 20 };
    const long n = 20000;
    double sum[3] = {0}, sum2[3] = {0}, floor3 = 0, se_sum[3] = {0};
    const double sig[3] = {0.0048, 0.0060, 0.00074}, bias[3] = {0.0005, 0.0026, 0.0001};
    for (int r = 0; r < R; r++) {
        double s[3], fl[3], se[3];
        ishigami_run(s, fl, se, n, 1000 + 17 * (uint64_t)r);
        for (int i = 0; i < 3; i++) {
            se_sum[i] += se[i];
            assert_true(fabs(s[i] - ex[i]) < 4 * sig[i] + bias[i]);
            sum[i] += s[i];
            sum2[i] += s[i] * s[i];
        }
        floor3 = fl[2];
    }
    for (int i = 0; i < 3; i++) {
        double m = sum[i] / R, sd = sqrt((sum2[i] - R * m * m) / (R - 1));
        printf("ishigami S%d: exact %.4f, mean of %d samples %.4f (error %+.4f), sd %.4f\n", i + 1, ex[i], R, m,
               m - ex[i], sd);
        assert_true(fabs(m - ex[i]) < 4 * sig[i] / sqrt(R) + bias[i]);
        assert_true(sd < 2 * sig[i]); /* the scatter is what the tolerance assumes */
        /* the bootstrap's standard error (the mean of 20, each good to about
         * 11 %, so the mean to 3 %) against the scatter measured over 200
         * seeds (itself good to 5 %).  Measured: 0.0050 / 0.0048 (S1), 0.0052
         * / 0.0060 (S2), 0.0012 / 0.00074 (S3): within 25 % for the nonzero
         * indices; for S3 = 0 the bootstrap overstates the error (by 1.7:
         * its resamples' duplicated points add between-bin variance of their
         * own), which errs on the safe side: between 1 and 2 sigma. */
        double se = se_sum[i] / R;
        printf("ishigami S%d: bootstrap se %.5f, measured sd %.5f\n", i + 1, se, sig[i]);
        if (ex[i] > 0) assert_true(fabs(se - sig[i]) < 0.25 * sig[i]);
        else assert_true(se >= sig[i] && se < 2 * sig[i]);
    }
    /* S3 = 0 exactly: its scatter is the noise floor the estimator reports
     * (the Beta null law), within a factor 2 */
    printf("ishigami noise floor %.4f\n", floor3);
    assert_true(floor3 > 0.5 * sig[2] && floor3 < 2 * sig[2]);
}

/* Y = sum a_i X_i, X_i independent uniform on [lo_i, hi_i]: S_i = a_i^2
 * var_i / sum_j a_j^2 var_j (var = (hi - lo)^2 / 12).  Here S_i is the
 * squared correlation r^2 of Y with X_i, whose standard error is about
 * sqrt(4 r^2 (1 - r^2)^2 / n) <= 0.0034 at n = 50 000 (r^2 = 0.29 the
 * worst); the binning bias, (1/M)^2 of S_i with M = 76 bins, is 2e-4.
 * Tolerance 4 sigma + bias = 0.015 each, 0.045 for their sum. */
static void test_linear(void **state)
{
    (void)state;
    const long n = 50000;
    const double a[3] = {1, -2, 0.5}, lo[3] = {0, 1, -3}, hi[3] = {1, 2, 3};
    double *x = malloc((size_t)n * 3 * sizeof *x), *y = malloc((size_t)n * sizeof *y), *xi = malloc((size_t)n * sizeof *xi);
    assert_non_null(x);
    assert_non_null(y);
    assert_non_null(xi);
    sm_state = 42;
    double tot = 0, v[3];
    for (int i = 0; i < 3; i++) tot += v[i] = a[i] * a[i] * (hi[i] - lo[i]) * (hi[i] - lo[i]) / 12;
    for (long j = 0; j < n; j++) {
        y[j] = 0;
        for (int i = 0; i < 3; i++) {
            x[j * 3 + i] = lo[i] + (hi[i] - lo[i]) * urand();
            y[j] += a[i] * x[j * 3 + i];
        }
    }
    double sum = 0;
    for (int i = 0; i < 3; i++) {
        double s;
        for (long j = 0; j < n; j++) xi[j] = x[j * 3 + i];
        assert_int_equal(sw_gsa_first_order(&s, NULL, NULL, NULL, NULL, xi, y, n, 0), SW_OK);
        printf("linear S%d = %.4f (exact %.4f)\n", i + 1, s, v[i] / tot);
        assert_true(fabs(s - v[i] / tot) < 0.015);
        sum += s;
    }
    assert_true(fabs(sum - 1) < 0.045); /* additive: the first-order indices sum to 1 */
    free(x);
    free(y);
    free(xi);
}

/* Y = g(X_1) only: S_1 = 1, S_2 = 0 (up to the bins' within-bin variation
 * of g and the noise floor).  A random sample of 2000 and a full 21 x 21
 * grid (balanced: S_2 is exactly 0 there, S_1 exactly 1). */
static void test_one_input(void **state)
{
    (void)state;
    const long n = 2000;
    double *x1 = malloc((size_t)n * sizeof *x1), *x2 = malloc((size_t)n * sizeof *x2), *y = malloc((size_t)n * sizeof *y);
    assert_non_null(x1);
    assert_non_null(x2);
    assert_non_null(y);
    sm_state = 7;
    for (long j = 0; j < n; j++) {
        x1[j] = urand();
        x2[j] = urand();
        y[j] = exp(2 * x1[j]);
    }
    double s1, s2, f2;
    assert_int_equal(sw_gsa_first_order(&s1, NULL, NULL, NULL, NULL, x1, y, n, 0), SW_OK);
    assert_int_equal(sw_gsa_first_order(&s2, &f2, NULL, NULL, NULL, x2, y, n, 0), SW_OK);
    printf("one input: S1 = %.5f, S2 = %.5f (noise floor %.4f)\n", s1, s2, f2);
    /* the within-bin variance of g = exp(2x) over 21 bins of width h = 1/21:
     * h^2/12 E[g'^2] / Var(g) = 1.9e-4 * 53.6 / 3.2 = 3.2e-3 (a bias that
     * lowers S1; with S1 near 1 the bins' noise is far smaller) */
    assert_true(fabs(s1 - 1) < 5e-3);
    assert_true(fabs(s2) < 4 * f2);
    /* the grid: 21 x 21 points of [0,1]^2 */
    long m = 0;
    for (int i = 0; i < 21; i++)
        for (int k = 0; k < 21; k++, m++) {
            x1[m] = i / 20.0;
            x2[m] = k / 20.0;
            y[m] = exp(2 * x1[m]);
        }
    assert_int_equal(sw_gsa_first_order(&s1, NULL, NULL, NULL, NULL, x1, y, m, 1), SW_OK);
    assert_int_equal(sw_gsa_first_order(&s2, &f2, NULL, NULL, NULL, x2, y, m, 1), SW_OK);
    assert_true(fabs(s1 - 1) < 1e-12 && fabs(s2) < 1e-12 && f2 == 0);
    /* too small: 59 random cases give no index, 60 do */
    assert_int_equal(sw_gsa_first_order(&s1, NULL, NULL, NULL, NULL, x1, y, SW_GSA_MIN_CASES - 1, 0), SW_OK);
    assert_true(isnan(s1));
    assert_int_equal(sw_gsa_first_order(&s1, NULL, NULL, NULL, NULL, x1, y, SW_GSA_MIN_CASES, 0), SW_OK);
    assert_false(isnan(s1));
    free(x1);
    free(x2);
    free(y);
}

/* Elementary effects on a 5 x 4 x 3 grid: f = 3 x0 - 2 x1 + x2^2 gives
 * EE_0 = 3 and EE_1 = -2 at every step (mu* = |mu|, sigma = 0, to
 * rounding), and EE_2 = x2 + x2' (the exact difference quotient of x^2 over
 * a step): mean and sigma over the grid's steps from the levels. */
static void test_grid_effects(void **state)
{
    (void)state;
    const int pts[3] = {5, 4, 3};
    double lev[12];
    int o = 0;
    for (int i = 0; i < 5; i++) lev[o++] = 0.5 * i;
    for (int i = 0; i < 4; i++) lev[o++] = 1 + i * i; /* uneven steps 1, 3, 5 */
    const double l2[3] = {-1, 0, 2};
    for (int i = 0; i < 3; i++) lev[o++] = l2[i];
    double y[60];
    int c = 0;
    for (int a = 0; a < 5; a++)
        for (int b = 0; b < 4; b++)
            for (int d = 0; d < 3; d++) y[c++] = 3 * lev[a] - 2 * lev[5 + b] + l2[d] * l2[d];
    sw_gsa_effects e;
    assert_int_equal(sw_gsa_grid_effects(&e, 3, pts, lev, y, 0), SW_OK);
    assert_int_equal(e.n, 4 * 4 * 3);
    assert_true(fabs(e.mu - 3) < 1e-12 && fabs(e.mu_star - 3) < 1e-12 && e.sigma < 1e-10);
    assert_int_equal(sw_gsa_grid_effects(&e, 3, pts, lev, y, 1), SW_OK);
    assert_int_equal(e.n, 5 * 3 * 3);
    assert_true(fabs(e.mu + 2) < 1e-12 && fabs(e.mu_star - 2) < 1e-12 && e.sigma < 1e-10);
    assert_int_equal(sw_gsa_grid_effects(&e, 3, pts, lev, y, 2), SW_OK);
    /* steps -1 -> 0 (EE -1) and 0 -> 2 (EE 2), 20 of each */
    assert_int_equal(e.n, 5 * 4 * 2);
    double sd = sqrt(40 * 1.5 * 1.5 / 39); /* both effects 1.5 from their mean 0.5 */
    assert_true(fabs(e.mu - 0.5) < 1e-12 && fabs(e.mu_star - 1.5) < 1e-12 && fabs(e.sigma - sd) < 1e-12);
    /* a failed case (NaN) takes out the effects it is part of: the point
     * (0, 0, 0) of variable 0 has one neighbour */
    y[0] = NAN;
    assert_int_equal(sw_gsa_grid_effects(&e, 3, pts, lev, y, 0), SW_OK);
    assert_int_equal(e.n, 4 * 4 * 3 - 1);
    assert_true(fabs(e.mu - 3) < 1e-12);
}

/* A real study: the paper robot on glass beads over a 9 x 9 x 3 grid of
 * motor.speed_rps, anchor.slope_deg and motor.screw_circle_mm (the motor's
 * face-screw circle: a part dimension that changes nothing in the steady
 * state with the file's fixed mass_g), plus an LHS study of the same.
 * The speed's indices: screw circle 0 (exactly, on the balanced grid: every
 * level of it holds the same speeds), the sum of first-order indices <= 1
 * (+ 1e-9: on a balanced grid the first-order parts are orthogonal; the
 * sum is exactly <= 1), and the speed depends on the motor speed by its
 * elementary effects' sign (faster motor, faster robot). */
static void run_study(const char *dir, const char *name, const char *terrains, const char *cases, char *db, size_t cap)
{
    char yaml[4096];
    snprintf(yaml, sizeof yaml, "%s/%s.yaml", dir, name);
    FILE *f = fopen(yaml, "w");
    assert_non_null(f);
    const char *src = getenv("SW_SOURCE_DIR");
    fprintf(f,
            "name: %s\ndesign: %s/designs/huang2023.yaml\nterrains: [%s]\nobjective: maximize speed\n"
            "variables:\n  motor.speed_rps: {min: 0.5, max: 3}\n  anchor.slope_deg: {min: 0, max: 30}\n"
            "  motor.screw_circle_mm: {min: 16, max: 18}\ncases:\n%s",
            name, src ? src : "..", terrains, cases);
    fclose(f);
    snprintf(db, cap, "%s/%s.db", dir, name);
    long done = 0;
    int st = sw_study_run_file(&done, yaml, db, 0, 2);
    if (st) printf("study: %s\n", sw_errmsg());
    assert_int_equal(st, SW_OK);
}

static void test_study_db(void **state)
{
    (void)state;
    char dir[] = "/tmp/sw_test_gsa_XXXXXX", db[4200];
    assert_non_null(mkdtemp(dir));
    run_study(dir, "grid", "glass-beads-1mm", "  - grid: {motor.speed_rps: 9, anchor.slope_deg: 9, motor.screw_circle_mm: 3}\n", db,
              sizeof db);
    sw_study_gsa *g = NULL;
    assert_int_equal(sw_study_gsa_compute(&g, db), SW_OK);
    assert_int_equal(g->n_vars, 3);
    assert_true(g->grid);
    assert_int_equal(g->sample_cases, 243);
    assert_int_equal(g->used[0] + g->excluded[0], 243);
    int q = sw_study_gsa_quantity(g, "speed_mm_s");
    assert_true(q >= 0);
    double sum = 0;
    for (int i = 0; i < 3; i++) {
        const sw_gsa_index *e = sw_study_gsa_at(g, 0, q, i);
        printf("grid study: speed S1(%s) = %.4f, mu* %.4g (%.4g mm/s over the range), n %ld, excluded %ld\n",
               g->var[i], e->s1, e->ee.mu_star, e->mu_star_range, e->n, g->excluded[0]);
        if (!g->excluded[0]) sum += e->s1;
    }
    const sw_gsa_index *sc = sw_study_gsa_at(g, 0, q, 2), *rps = sw_study_gsa_at(g, 0, q, 0);
    if (!g->excluded[0]) assert_true(sum <= 1 + 1e-9);
    assert_true(fabs(sc->s1) < 1e-9 || (g->excluded[0] && fabs(sc->s1) < 4 * sc->floor + 1e-9));
    assert_true(sc->ee.mu_star < 1e-9 * (1 + rps->ee.mu_star));
    assert_true(rps->ee.mu > 0 && rps->s1 > 0.05);
    /* one terrain, maximize speed: the objective is the speed (stuck: 0 in
     * both), so its indices are the speed's, to the bit */
    assert_int_equal(g->objective_used, g->used[0]);
    for (int i = 0; i < 3; i++) {
        const sw_gsa_index *e = sw_study_gsa_at(g, 0, q, i);
        assert_true(g->objective[i].s1 == e->s1 && g->objective[i].ee.mu_star == e->ee.mu_star);
    }
    char sum_path[4300];
    snprintf(sum_path, sizeof sum_path, "%s/summary.json", dir);
    assert_int_equal(sw_study_gsa_write_summary(g, "grid", db, sum_path), SW_OK);
    sw_study_gsa_free(g);

    /* LHS of 300 on two terrains: the same statements on each, within the
     * estimator's noise floor (4 of it: a 4-sigma bound; the sum has three
     * indices' noise, 4 sqrt(3) of it) */
    run_study(dir, "lhs", "glass-beads-1mm, poppy-seeds-lp", "  - lhs: {n: 300, seed: 3}\n", db, sizeof db);
    assert_int_equal(sw_study_gsa_compute(&g, db), SW_OK);
    assert_false(g->grid);
    assert_int_equal(g->n_terrains, 2);
    q = sw_study_gsa_quantity(g, "speed_mm_s");
    for (int k = 0; k < 2; k++) {
        sum = 0;
        assert_int_equal(g->used[k] + g->excluded[k], 300);
        for (int i = 0; i < 3; i++) {
            const sw_gsa_index *e = sw_study_gsa_at(g, k, q, i);
            printf("lhs study, %s: speed S1(%s) = %.4f (noise floor %.4f, %d bins, n %ld)\n", g->terrain[k], g->var[i],
                   e->s1, e->floor, e->bins, e->n);
            sum += e->s1;
        }
        sc = sw_study_gsa_at(g, k, q, 2);
        assert_true(fabs(sc->s1) < 4 * sc->floor);
        assert_true(sum <= 1 + 4 * sqrt(3.0) * sc->floor);
    }
    sw_study_gsa_free(g);
    char cmd[4400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
    assert_int_equal(system(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ishigami),     cmocka_unit_test(test_linear),      cmocka_unit_test(test_one_input),
        cmocka_unit_test(test_grid_effects), cmocka_unit_test(test_study_db),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
