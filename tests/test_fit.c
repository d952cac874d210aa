/* Experiments files and terrains fitted to them (issue 14,
 * sidewind/experiments.h).  The reader: CSV and YAML give the same rows,
 * every bad file is refused with its file:line[:column].  The model beside
 * a row is sw_steady_solve of the row's design (the same bits).  The fit:
 * data made from known terrain constants are recovered (exactly without
 * noise; within two standard errors with noise, counted over seeds), data
 * that cannot separate two keys say so, and two algorithms (Levenberg-
 * Marquardt, NLopt's BOBYQA) find the same minimum. */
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

#include "sidewind/sidewind.h"

static char tmpdir[256];

static int setup_dir(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/sw-test-fit-XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int remove_dir(void **state)
{
    (void)state;
    char cmd[300];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static const char *write_file(const char *name, const char *text)
{
    static char path[4][512];
    static int k;
    char *p = path[k++ % 4];
    snprintf(p, 512, "%s/%s", tmpdir, name);
    FILE *f = fopen(p, "w");
    assert_non_null(f);
    fputs(text, f);
    fclose(f);
    return p;
}

/* The fit's tests run at a coarse resolution: data and fit use the same
 * model, so what is tested (recovery, separability) does not depend on it,
 * and a fit costs a quarter of the default's time. */
static sw_fit_options coarse_options(void)
{
    sw_fit_options o = SW_FIT_OPTIONS_INIT;
    o.model.n_phi = 48;
    o.model.n_psi = 8;
    o.threads = 1;
    return o;
}

/* ---- the reader ---------------------------------------------------------------- */

static const char design_yaml[] = "name: wide\nshell:\n  outer_diameter_mm: 44\n";

static void test_csv_and_yaml_same_rows(void **state)
{
    (void)state;
    write_file("wide.yaml", design_yaml);
    const char *csv = write_file("e.csv",
                                 "# a comment line\n"
                                 "design, slope_deg, motor_rps, rod.coils, speed_mm_s, sd_mm_s, trials, heading_deg, heading_sd_deg, stuck\n"
                                 "wide.yaml, 20, 1.5, 3, 12.5, 1.1, 4, 88, 2, false\n"
                                 ",0,1.5,,0,0,5,,,true\n"
                                 "\"wide.yaml\",22.5,2.0,2,15.0,1.5,,,,\n");
    const char *yaml = write_file("e.yaml",
                                  "notes: the same rows\n"
                                  "rows:\n"
                                  "  - {design: wide.yaml, slope_deg: 20, motor_rps: 1.5, rod.coils: 3, speed_mm_s: 12.5,\n"
                                  "     sd_mm_s: 1.1, trials: 4, heading_deg: 88, heading_sd_deg: 2, stuck: false}\n"
                                  "  - {slope_deg: 0, motor_rps: 1.5, speed_mm_s: 0, sd_mm_s: 0, trials: 5, stuck: true}\n"
                                  "  - design: wide.yaml\n"
                                  "    slope_deg: 22.5\n"
                                  "    motor_rps: 2.0\n"
                                  "    rod.coils: 2\n"
                                  "    speed_mm_s: 15.0\n"
                                  "    sd_mm_s: 1.5\n");
    const char *json = write_file("e.json",
                                  "{\"rows\": [{\"design\": \"wide.yaml\", \"slope_deg\": 20, \"motor_rps\": 1.5, \"rod.coils\": 3,\n"
                                  "  \"speed_mm_s\": 12.5, \"sd_mm_s\": 1.1, \"trials\": 4, \"heading_deg\": 88, \"heading_sd_deg\": 2},\n"
                                  " {\"slope_deg\": 0, \"motor_rps\": 1.5, \"speed_mm_s\": 0, \"sd_mm_s\": 0, \"trials\": 5, \"stuck\": true},\n"
                                  " {\"design\": \"wide.yaml\", \"slope_deg\": 22.5, \"motor_rps\": 2.0, \"rod.coils\": 2, \"speed_mm_s\": 15.0,\n"
                                  "  \"sd_mm_s\": 1.5}]}\n");
    sw_experiments a, b, c;
    assert_int_equal(sw_experiments_load(&a, csv), SW_OK);
    assert_int_equal(sw_experiments_load(&b, yaml), SW_OK);
    assert_int_equal(sw_experiments_load(&c, json), SW_OK); /* JSON is YAML */
    assert_int_equal(c.n, 3);
    for (size_t i = 0; i < 3; i++) {
        assert_memory_equal(&a.row[i].design, &c.row[i].design, sizeof a.row[i].design);
        assert_true(a.row[i].speed == c.row[i].speed && a.row[i].stuck == c.row[i].stuck);
    }
    sw_experiments_free(&c);
    assert_int_equal(a.n, 3);
    assert_int_equal(b.n, 3);
    assert_int_equal(a.row[0].line, 3);
    assert_int_equal(a.row[2].line, 5);
    assert_int_equal(strlen(a.sha256), 64);
    assert_string_not_equal(a.sha256, b.sha256);
    for (size_t i = 0; i < 3; i++) {
        const sw_experiment *x = &a.row[i], *y = &b.row[i];
        assert_memory_equal(&x->design, &y->design, sizeof x->design); /* the same design, to the bit */
        assert_true(x->speed == y->speed && x->speed_sd == y->speed_sd);
        assert_int_equal(x->trials, y->trials);
        assert_int_equal(x->stuck, y->stuck);
        assert_true((isnan(x->heading) && isnan(y->heading)) || x->heading == y->heading);
    }
    /* the values as written: design file, overrides, slope, motor speed */
    sw_design w;
    assert_int_equal(sw_design_load(&w, write_file("wide.yaml", design_yaml)), SW_OK);
    assert_true(a.row[0].design.shell_diameter == w.shell_diameter);
    assert_true(a.row[0].design.coils == 3 && a.row[2].design.coils == 2);
    assert_true(fabs(a.row[0].design.slope - 20 * SW_Q_DEG) < 1e-15);
    assert_true(a.row[2].design.motor_rps == 2.0);
    assert_true(a.row[0].speed == 12.5e-3 && a.row[0].speed_sd == 1.1e-3 && a.row[0].trials == 4);
    assert_true(fabs(a.row[0].heading_sd - 2 * SW_Q_DEG) < 1e-15);
    sw_design def;
    sw_design_default(&def);
    assert_true(a.row[1].design.shell_diameter == def.shell_diameter); /* empty design: the default */
    assert_int_equal(a.row[1].stuck, 1);
    assert_int_equal(a.row[2].trials, 1);                    /* trials left out: 1 */
    assert_int_equal(sw_experiments_residual_count(&a), 4);  /* 3 speeds and 1 fitted heading */
    sw_experiments_free(&a);
    sw_experiments_free(&b);
}

typedef struct bad_case {
    const char *name, *text;
    int status;
    const char *want; /* in the message, after the file's path */
} bad_case;

static void test_bad_files(void **state)
{
    (void)state;
    write_file("broken.yaml", "rod:\n  coils: two\n");
    static const bad_case cases[] = {
        {"nosd.csv", "slope_deg,speed_mm_s\n15,10\n", SW_ERR_PARSE, ":1: missing column sd_mm_s"},
        {"nosp.csv", "slope_deg,sd_mm_s\n15,10\n", SW_ERR_PARSE, ":1: missing column speed_mm_s"},
        {"neg.csv", "slope_deg,speed_mm_s,sd_mm_s\n15,10,1\n20,12,-1\n", SW_ERR_RANGE, ":3:7: sd_mm_s = -1 is negative"},
        {"key.csv", "slope_deg,rod.coil,speed_mm_s,sd_mm_s\n15,2,10,1\n", SW_ERR_PARSE,
         ":1:11: unknown column 'rod.coil' (did you mean 'rod.coils'?)"},
        {"text.csv", "slope_deg,rod.coils,speed_mm_s,sd_mm_s\n15,two,10,1\n", SW_ERR_PARSE,
         ":2:4: rod.coils: expected a number, got 'two'"},
        {"range.csv", "slope_deg,speed_mm_s,sd_mm_s\n95,10,1\n", SW_ERR_RANGE, ":2:1: slope_deg: "},
        {"row7.csv",
         "design,slope_deg,speed_mm_s,sd_mm_s\n,10,5,1\n,12,6,1\n,14,7,1\n,16,8,1\n,18,9,1\n,20,10,1\nbroken.yaml,22,11,1\n",
         SW_ERR_PARSE, ":8:1: design 'broken.yaml': "},
        {"fields.csv", "slope_deg,speed_mm_s,sd_mm_s\n15,10\n", SW_ERR_PARSE, ":2: 2 fields, the header has 3"},
        {"stuck.csv", "slope_deg,speed_mm_s,sd_mm_s,stuck\n15,10,1,true\n", SW_ERR_PARSE,
         ":2:9: stuck is true but speed_mm_s is 10"},
        {"zero.csv", "slope_deg,speed_mm_s,sd_mm_s\n15,10,0\n", SW_ERR_RANGE, ":2:7: sd_mm_s must be > 0"},
        {"twice.csv", "slope_deg,anchor.slope_deg,speed_mm_s,sd_mm_s\n15,15,10,1\n", SW_ERR_PARSE,
         ":1:11: column 'anchor.slope_deg' is given twice"},
        {"quote.csv", "design,speed_mm_s,sd_mm_s\n\"a.yaml,10,1\n", SW_ERR_PARSE, ":2:1: the quoted field has no closing quote"},
        {"empty.csv", "# nothing\n", SW_ERR_PARSE, ": empty (no header of column names)"},
        {"norows.csv", "speed_mm_s,sd_mm_s\n", SW_ERR_PARSE, ": no rows"},
        {"neg.yaml", "rows:\n  - {slope_deg: 15, speed_mm_s: 10, sd_mm_s: 1}\n  - {slope_deg: 20, speed_mm_s: 12, sd_mm_s: -2}\n",
         SW_ERR_RANGE, ":3:46: sd_mm_s = -2 is negative"},
        {"key.yaml", "rows:\n  - {slope_deg: 15, rod.coil: 2, speed_mm_s: 10, sd_mm_s: 1}\n", SW_ERR_PARSE,
         ":2:21: unknown column 'rod.coil' (did you mean 'rod.coils'?)"},
        {"top.yaml", "row:\n  - {speed_mm_s: 10, sd_mm_s: 1}\n", SW_ERR_PARSE, ":1:1: unknown key 'row'"},
        {"nosd.yaml", "rows:\n  - {slope_deg: 15, speed_mm_s: 10}\n", SW_ERR_PARSE, ":2: no sd_mm_s"},
    };
    for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
        const char *p = write_file(cases[i].name, cases[i].text);
        sw_experiments e;
        int st = sw_experiments_load(&e, p);
        char want[600];
        snprintf(want, sizeof want, "%s%s", p, cases[i].want);
        if (st != cases[i].status || !strstr(sw_errmsg(), want))
            fail_msg("%s: status %d, message '%s'; want %d and '%s'", cases[i].name, st, sw_errmsg(), cases[i].status,
                     want);
    }
    sw_experiments e;
    assert_int_equal(sw_experiments_load(&e, "/nonexistent/e.csv"), SW_ERR_IO);
}

/* ---- the model beside the rows ------------------------------------------------------ */

static void test_evaluate_is_the_steady_state(void **state)
{
    (void)state;
    const char *p = write_file("ev.csv",
                               "slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials,heading_deg,heading_sd_deg\n"
                               "15,1.5,11,1,4,80,5\n"
                               "0,1.5,3,0.5,1,,\n"
                               "22.5,2,20,2,9,,\n");
    sw_experiments e;
    assert_int_equal(sw_experiments_load(&e, p), SW_OK);
    sw_terrain t;
    sw_terrain_default(&t);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw_experiment_eval ev[3];
    assert_int_equal(sw_experiments_evaluate(&e, &t, &o, 2, ev), SW_OK);
    double chi2 = 0;
    for (size_t i = 0; i < e.n; i++) {
        sw_steady_result r;
        assert_int_equal(sw_steady_solve(&r, &e.row[i].design, &t, &o), SW_OK);
        assert_true(r.speed == ev[i].model.speed && r.stuck == ev[i].model.stuck); /* the same solve, the same bits */
        double sigma = e.row[i].speed_sd / sqrt(e.row[i].trials);
        assert_true(fabs(ev[i].sigma - sigma) <= 1e-15 * sigma);
        double want = r.stuck ? (-r.wave_bound * r.stick_margin / (e.row[i].design.mass * 9.80665) - e.row[i].speed) / sigma
                              : (r.speed - e.row[i].speed) / sigma;
        assert_true(fabs(ev[i].residual - want) <= 1e-12 * fabs(want));
        chi2 += want * want;
    }
    /* the first row's heading: (model - 80 deg) / (5 deg / sqrt(4)) */
    double hr = (ev[0].model.heading - 80 * SW_Q_DEG) / (5 * SW_Q_DEG / 2);
    assert_true(fabs(ev[0].heading_residual - hr) <= 1e-12 * fabs(hr));
    chi2 += hr * hr;
    assert_true(ev[1].model.stuck && !ev[1].verdict_ok && ev[0].verdict_ok); /* SPEC §8 finding 1: stuck at 0 deg */
    assert_true(fabs(sw_experiments_chi2(&e, ev) - chi2) <= 1e-12 * chi2);
    sw_experiments_free(&e);
}

/* A measured motion: the residual does not jump where the model starts to
 * move.  Between stuck and steady motion the model has a band of
 * stick-slip (it can start; no steady speed): bisect the slope at which
 * the default robot stops being stuck, then compare the residuals on
 * either side of it. */
static void test_residual_continuous_at_start(void **state)
{
    (void)state;
    const char *p = write_file("cont.csv", "slope_deg,speed_mm_s,sd_mm_s\n5,2,1\n");
    sw_experiments e;
    assert_int_equal(sw_experiments_load(&e, p), SW_OK);
    sw_terrain t;
    sw_terrain_default(&t);
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    double lo = 0, hi = 15 * SW_Q_DEG; /* stuck at 0 deg, moving at 15 deg (SPEC §8) */
    sw_experiment_eval a, b;
    for (int k = 0; k < 30; k++) {
        double mid = 0.5 * (lo + hi);
        e.row[0].design.slope = mid;
        int st = sw_experiments_evaluate(&e, &t, &o, 1, &a);
        if (st) fail_msg("slope %.12f deg: %s", mid / SW_Q_DEG, sw_errmsg());
        if (a.model.stuck) lo = mid;
        else hi = mid;
    }
    e.row[0].design.slope = lo;
    assert_int_equal(sw_experiments_evaluate(&e, &t, &o, 1, &a), SW_OK);
    e.row[0].design.slope = hi;
    assert_int_equal(sw_experiments_evaluate(&e, &t, &o, 1, &b), SW_OK);
    assert_true(a.model.stuck && !b.model.stuck);
    print_message("stuck up to %.9f deg: residual %.6f (margin %.3g N); beyond: %.6f (%s, speed %.3g mm/s)\n",
                  lo / SW_Q_DEG, a.residual, a.model.stick_margin, b.residual,
                  b.stick_slip ? "stick-slip" : "steady", b.stick_slip ? 0.0 : b.model.speed * 1e3);
    /* 15 deg / 2^30 apart: both residuals are -2 (the measured 2 mm/s in
     * units of 1 mm/s) to within the model's speed and margin at the edge:
     * 0.02 allows a square-root rise of either from the edge */
    assert_true(fabs(a.residual - b.residual) < 0.02);
    assert_true(fabs(a.residual + 2) < 0.02);
    sw_experiments_free(&e);
}

/* ---- the fit ------------------------------------------------------------------------- */

/* 12 conditions as the paper measured: slopes at 1.5 rev/s, motor speeds at 15 deg. */
static const char conditions[] =
    "slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials\n"
    "0,1.5,1,1,5\n7.5,1.5,1,1,5\n15,1.5,1,1,5\n22.5,1.5,1,1,5\n30,1.5,1,1,5\n"
    "15,0.5,1,1,5\n15,0.75,1,1,5\n15,1.0,1,1,5\n15,2.0,1,1,5\n15,2.5,1,1,5\n15,3.0,1,1,5\n15,3.5,1,1,5\n";

static uint64_t splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
}

static double gauss(uint64_t *s)
{
    double u1 = ((double)(splitmix(s) >> 11) + 0.5) / 9007199254740992.0;
    double u2 = (double)(splitmix(s) >> 11) / 9007199254740992.0;
    return sqrt(-2 * log(u1)) * cos(2 * SW_Q_PI * u2);
}

/* The truth: glass beads with zeta, dh_k and the wall friction moved. */
static void truth_terrain(sw_terrain *t)
{
    sw_terrain_default(t);
    sw_terrain_set_zeta(t, 0.40e6);
    t->dh_k = 0.7;
    t->wall_friction = 20 * SW_Q_DEG;
}

/* Measured values made by the model on `truth`, sd = 0.3 + 0.08 v mm/s,
 * plus noise * N(0, sd / sqrt(trials)) from the seed. */
static void synthesize(sw_experiments *e, const sw_terrain *truth, const sw_model_options *o, double noise,
                       uint64_t seed)
{
    sw_experiment_eval *ev = calloc(e->n, sizeof *ev);
    assert_non_null(ev);
    assert_int_equal(sw_experiments_evaluate(e, truth, o, 1, ev), SW_OK);
    for (size_t i = 0; i < e->n; i++) {
        sw_experiment *x = &e->row[i];
        double v = ev[i].model.stuck ? 0 : ev[i].model.speed;
        x->stuck = ev[i].model.stuck;
        x->speed_sd = x->stuck ? 0 : 0.3e-3 + 0.08 * v;
        double z = gauss(&seed);
        x->speed = x->stuck ? 0 : fabs(v + noise * z * x->speed_sd / sqrt(x->trials));
    }
    free(ev);
}

static const char *const fit_keys3[] = {"zeta_N_per_cm3", "dh_k", "wall_friction_deg"};

static void key_specs(sw_fit_key_spec *ks, const char *const *names, int n)
{
    for (int j = 0; j < n; j++) {
        snprintf(ks[j].key, sizeof ks[j].key, "%s", names[j]);
        ks[j].lo = ks[j].hi = NAN;
    }
}

static double truth_value(const sw_terrain *t, const char *key)
{
    if (!strcmp(key, "zeta_N_per_cm3")) return t->zeta / 1e6;
    if (!strcmp(key, "dh_k")) return t->dh_k;
    if (!strcmp(key, "wall_friction_deg")) return t->wall_friction / SW_Q_DEG;
    if (!strcmp(key, "C")) return t->C;
    return NAN;
}

static void test_fit_exact_data(void **state)
{
    (void)state;
    sw_experiments e;
    assert_int_equal(sw_experiments_load(&e, write_file("cond.csv", conditions)), SW_OK);
    sw_fit_options o = coarse_options();
    sw_terrain truth, start;
    truth_terrain(&truth);
    synthesize(&e, &truth, &o.model, 0, 1);
    sw_terrain_default(&start);
    sw_fit_key_spec ks[3];
    key_specs(ks, fit_keys3, 3);
    sw_fit_result r;
    assert_int_equal(sw_terrain_fit(&r, &e, &start, ks, 3, &o), SW_OK);
    print_message("exact data: chi2 %.3g after %d iterations, %d evaluations\n", r.chi2, r.iterations, r.evaluations);
    for (int j = 0; j < 3; j++) {
        double want = truth_value(&truth, fit_keys3[j]);
        print_message("  %-18s %.12g (truth %.12g, start %.6g)\n", r.key[j].key, r.value[j], want, r.start[j]);
        assert_true(fabs(r.value[j] - want) <= 1e-6 * want); /* the 1e-6 relative */
    }
    assert_true(r.converged);
    assert_int_equal(r.verdicts_ok, 12);
    assert_int_equal(r.stuck_total, r.stuck_ok);
    assert_true(r.chi2 < 1e-10 && r.chi2_start > 1);
    sw_fit_result_free(&r);
    sw_experiments_free(&e);
}

/* With noise of the stated sd, each key lands within 2 standard errors of
 * the truth with probability ~0.95 if the standard errors are right.  Over
 * 6 seeds x 3 keys = 18 recoveries, at least 15 must (P(<= 14 | 0.954) ~
 * 4 %; a fixed set of seeds, so the test is deterministic, not flaky).  A
 * key without a standard error (a row changing regime at the fit) counts
 * as a miss.  Measured: 18 of 18.  In two seeds the optimum sits at zeta
 * ~ 0.49, where the 30 deg row's speed bends sharply (docs/experiments.md):
 * there zeta's linearised se depends on where exactly the fit stops (0.026
 * to 0.058 between two stopping rules), so 15 of 18 is the honest floor. */
static void test_fit_noisy_data_within_two_se(void **state)
{
    (void)state;
    sw_experiments e;
    assert_int_equal(sw_experiments_load(&e, write_file("cond2.csv", conditions)), SW_OK);
    sw_fit_options o = coarse_options();
    sw_terrain truth, start;
    truth_terrain(&truth);
    sw_terrain_default(&start);
    sw_fit_key_spec ks[3];
    key_specs(ks, fit_keys3, 3);
    o.global = 1; /* chi2 has local minima with noisy data (seed 6 has one): DIRECT-L first */
    int within = 0, total = 0;
    for (uint64_t seed = 1; seed <= 6; seed++) {
        synthesize(&e, &truth, &o.model, 1, seed);
        sw_fit_result r;
        assert_int_equal(sw_terrain_fit(&r, &e, &start, ks, 3, &o), SW_OK);
        for (int j = 0; j < 3; j++) {
            double z = (r.value[j] - truth_value(&truth, fit_keys3[j])) / r.se[j];
            if (r.regime_line[j]) print_message("  (%s: row %d changes regime at the fit)\n", r.key[j].key, r.regime_line[j]);
            within += fabs(z) <= 2;
            total++;
            print_message("seed %d %-18s %.6g +- %.3g (%+.2f se)\n", (int)seed, r.key[j].key, r.value[j], r.se[j], z);
        }
        /* chi2 at the optimum below chi2 at the truth: it is the minimum (to
         * the fit's stopping tolerance on chi2, 1e-3: docs/experiments.md) */
        sw_experiment_eval *ev = calloc(e.n, sizeof *ev);
        assert_int_equal(sw_experiments_evaluate(&e, &truth, &o.model, 1, ev), SW_OK);
        double chi_truth = sw_experiments_chi2(&e, ev);
        print_message("seed %d: chi2 %.6f at the fit, %.6f at the truth\n", (int)seed, r.chi2, chi_truth);
        assert_true(r.chi2 <= chi_truth + 1e-3);
        free(ev);
        sw_fit_result_free(&r);
    }
    print_message("%d of %d keys within 2 se\n", within, total);
    assert_true(within >= 15);
    sw_experiments_free(&e);
}

/* Headings are fitted too: exact speeds and headings from the truth, one
 * key (the wall friction, which turns the heading), recovered to 1e-6;
 * chi^2 counts the heading residuals. */
static void test_fit_with_headings(void **state)
{
    (void)state;
    sw_experiments e;
    assert_int_equal(sw_experiments_load(&e, write_file("head.csv", "slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials,heading_deg,heading_sd_deg\n"
                                                                    "15,1.5,1,1,5,90,2\n22.5,1.5,1,1,5,90,2\n30,1.5,1,1,5,90,2\n"
                                                                    "15,2.5,1,1,5,90,2\n")),
                     SW_OK);
    assert_int_equal(sw_experiments_residual_count(&e), 8);
    sw_fit_options o = coarse_options();
    sw_terrain truth, start;
    truth_terrain(&truth);
    sw_experiment_eval ev[4];
    assert_int_equal(sw_experiments_evaluate(&e, &truth, &o.model, 1, ev), SW_OK);
    for (int i = 0; i < 4; i++) {
        assert_false(ev[i].model.stuck);
        e.row[i].speed = ev[i].model.speed;
        e.row[i].heading = ev[i].model.heading;
    }
    start = truth;
    start.wall_friction = 16 * SW_Q_DEG;
    assert_int_equal(sw_experiments_evaluate(&e, &start, &o.model, 1, ev), SW_OK);
    double hsum = 0;
    for (int i = 0; i < 4; i++) hsum += ev[i].heading_residual * ev[i].heading_residual;
    assert_true(hsum > 0); /* the wall friction turns the heading */
    sw_fit_key_spec ks[1];
    key_specs(ks, (const char *const[]){"wall_friction_deg"}, 1);
    sw_fit_result r;
    assert_int_equal(sw_terrain_fit(&r, &e, &start, ks, 1, &o), SW_OK);
    print_message("headings: wall friction %.10g (truth 20), chi2 %.3g from %.3g (headings %.3g of it)\n", r.value[0],
                  r.chi2, r.chi2_start, hsum);
    assert_true(fabs(r.value[0] - 20) <= 1e-6 * 20);
    assert_int_equal(r.dof, 7);
    sw_fit_result_free(&r);
    sw_experiments_free(&e);
}

/* Rows that all measure one condition cannot separate two keys: J has rank
 * one, the correlation is +-1, and the note says so. */
static void test_fit_degenerate_data(void **state)
{
    (void)state;
    const char *p = write_file("one.csv", "slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials\n"
                                          "15,1.5,9.6,1.0,5\n15,1.5,10.4,1.1,5\n15,1.5,10.1,0.9,5\n");
    sw_experiments e;
    assert_int_equal(sw_experiments_load(&e, p), SW_OK);
    sw_fit_options o = coarse_options();
    sw_terrain start;
    sw_terrain_default(&start);
    sw_fit_key_spec ks[2];
    key_specs(ks, (const char *const[]){"zeta_N_per_cm3", "dh_k"}, 2);
    sw_fit_result r;
    assert_int_equal(sw_terrain_fit(&r, &e, &start, ks, 2, &o), SW_OK);
    print_message("one condition: correlation %.6f; note: %s\n", r.corr[0][1], r.note);
    assert_true(fabs(r.corr[0][1]) > 0.95);
    assert_non_null(strstr(r.note, "zeta_N_per_cm3 and dh_k cannot be separated by these data"));
    sw_fit_result_free(&r);
    sw_experiments_free(&e);
}

/* Two algorithms, one minimum: on exact data (no noise) Levenberg-Marquardt
 * and BOBYQA (NLopt, derivative-free, on chi^2 alone) both reach the truth.
 * On noisy data BOBYQA's stop depends on the last bits of a chi^2 that is
 * rough at ~1e-7 (the steady solver's tolerance): measured, it stopped at
 * chi^2 13.368092, .368253 or .442 (zeta 0.6 se off) by the build's flags,
 * so the noisy comparison is not a test.  Tolerance 1e-5 relative: BOBYQA
 * stops at xtol 1e-9 of the bounds' width (1e-8 of the value), on a chi^2
 * whose floor is ~1e-14 here. */
static void test_fit_lm_and_bobyqa_agree(void **state)
{
    (void)state;
    sw_experiments e;
    assert_int_equal(sw_experiments_load(&e, write_file("cond3.csv", conditions)), SW_OK);
    sw_fit_options o = coarse_options();
    sw_terrain truth, start;
    truth_terrain(&truth);
    synthesize(&e, &truth, &o.model, 0, 7);
    sw_terrain_default(&start);
    sw_fit_key_spec ks[3];
    key_specs(ks, fit_keys3, 3);
    sw_fit_result a, b;
    assert_int_equal(sw_terrain_fit(&a, &e, &start, ks, 3, &o), SW_OK);
    o.method = SW_FIT_BOBYQA;
    o.max_iter = 400;
    o.xtol = 1e-9;
    assert_int_equal(sw_terrain_fit(&b, &e, &start, ks, 3, &o), SW_OK);
    print_message("LM %d evaluations, chi2 %.3g; BOBYQA %d, chi2 %.3g\n", a.evaluations, a.chi2, b.evaluations, b.chi2);
    for (int j = 0; j < 3; j++) {
        double want = truth_value(&truth, fit_keys3[j]);
        print_message("  %s: LM %.10g, BOBYQA %.10g (truth %.10g)\n", a.key[j].key, a.value[j], b.value[j], want);
        assert_true(fabs(a.value[j] - want) <= 1e-6 * want);
        assert_true(fabs(b.value[j] - want) <= 1e-5 * want);
    }
    sw_fit_result_free(&a);
    sw_fit_result_free(&b);
    sw_experiments_free(&e);
}

/* The fitted terrain file: loads as a terrain, with the fitted values to the
 * bit and the provenance in its source. */
static void test_fit_writes_a_terrain(void **state)
{
    (void)state;
    sw_experiments e;
    assert_int_equal(sw_experiments_load(&e, write_file("cond4.csv", conditions)), SW_OK);
    sw_fit_options o = coarse_options();
    sw_terrain truth, start;
    truth_terrain(&truth);
    synthesize(&e, &truth, &o.model, 1, 3);
    sw_terrain_default(&start);
    sw_fit_key_spec ks[1];
    key_specs(ks, (const char *const[]){"dh_k"}, 1);
    ks[0].lo = 0.1;
    ks[0].hi = 2;
    sw_fit_result r;
    assert_int_equal(sw_terrain_fit(&r, &e, &start, ks, 1, &o), SW_OK);
    assert_true(r.key[0].lo == 0.1 && r.key[0].hi == 2);
    char path[600];
    snprintf(path, sizeof path, "%s/fitted.yaml", tmpdir);
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(sw_fit_write_terrain(f, &r, &e, start.name, 1797465600 /* 2026-12-17 */), SW_OK);
    fclose(f);
    sw_terrain back;
    assert_int_equal(sw_terrain_load(&back, path), SW_OK);
    assert_true(back.dh_k == r.value[0]);
    assert_true(back.C == start.C && back.zeta == start.zeta);
    assert_non_null(strstr(back.source, e.sha256));
    assert_non_null(strstr(back.source, "2026-12-17"));
    assert_non_null(strstr(back.source, "dh_k"));
    /* provenance never cut (it was at 80 characters of the file name): a
     * 200-character file name and a start terrain deep in a folder */
    char name[256], start_path[400];
    memset(name, 'e', 196);
    memcpy(name + 196, ".csv", 5);
    sw_experiments e2;
    assert_int_equal(sw_experiments_load(&e2, write_file(name, conditions)), SW_OK);
    memset(start_path, 'd', 300);
    memcpy(start_path + 300, "/my-start-terrain.yaml", 23);
    f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(sw_fit_write_terrain(f, &r, &e2, start_path, 1797465600), SW_OK);
    fclose(f);
    assert_int_equal(sw_terrain_load(&back, path), SW_OK);
    if (!strstr(back.source, name) || !strstr(back.source, e2.sha256))
        fail_msg("the file name or its digest was cut: \"%s\"", back.source);
    assert_non_null(strstr(back.source, "my-start-terrain.yaml")); /* its folder left out, not its name */
    sw_experiments_free(&e2);
    sw_fit_result_free(&r);
    sw_experiments_free(&e);
}

static void test_fit_errors(void **state)
{
    (void)state;
    sw_experiments e;
    assert_int_equal(sw_experiments_load(&e, write_file("cond5.csv", "slope_deg,speed_mm_s,sd_mm_s\n15,10,1\n")), SW_OK);
    sw_fit_options o = coarse_options();
    sw_terrain start, poppy;
    sw_terrain_default(&start);
    assert_int_equal(sw_terrain_preset(&poppy, "poppy-seeds-lp"), SW_OK);
    sw_fit_result r;
    sw_fit_key_spec ks[2];
    key_specs(ks, (const char *const[]){"gama0_deg", "C"}, 2);
    assert_int_equal(sw_terrain_fit(&r, &e, &start, ks, 1, &o), SW_ERR_INVALID);
    assert_non_null(strstr(sw_errmsg(), "did you mean 'gamma0_deg'"));
    key_specs(ks, (const char *const[]){"zeta_N_per_cm3"}, 1);
    assert_int_equal(sw_terrain_fit(&r, &e, &poppy, ks, 1, &o), SW_ERR_INVALID);
    assert_non_null(strstr(sw_errmsg(), "fit 'coefficients'"));
    key_specs(ks, (const char *const[]){"C", "dh_k"}, 2);
    assert_int_equal(sw_terrain_fit(&r, &e, &start, ks, 2, &o), SW_ERR_RANGE); /* 2 keys, 1 value */
    assert_non_null(strstr(sw_errmsg(), "only 1 measured values"));
    key_specs(ks, (const char *const[]){"C", "C"}, 2);
    assert_int_equal(sw_terrain_fit(&r, &e, &start, ks, 2, &o), SW_ERR_INVALID);
    key_specs(ks, (const char *const[]){"gamma0_deg"}, 1);
    ks[0].lo = 95, ks[0].hi = 99;
    assert_int_equal(sw_terrain_fit(&r, &e, &start, ks, 1, &o), SW_ERR_RANGE);
    o.version = 99;
    assert_int_equal(sw_terrain_fit(&r, &e, &start, ks, 1, &o), SW_ERR_INVALID);
    sw_experiments_free(&e);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_csv_and_yaml_same_rows),
        cmocka_unit_test(test_bad_files),
        cmocka_unit_test(test_evaluate_is_the_steady_state),
        cmocka_unit_test(test_residual_continuous_at_start),
        cmocka_unit_test(test_fit_exact_data),
        cmocka_unit_test(test_fit_noisy_data_within_two_se),
        cmocka_unit_test(test_fit_with_headings),
        cmocka_unit_test(test_fit_degenerate_data),
        cmocka_unit_test(test_fit_lm_and_bobyqa_agree),
        cmocka_unit_test(test_fit_writes_a_terrain),
        cmocka_unit_test(test_fit_errors),
    };
    return cmocka_run_group_tests(tests, setup_dir, remove_dir);
}
