/* The report's measurements (issue 14), through the public API: which rows
 * of an experiments file a candidate's plots show (the design equal in
 * every numeric key but the plot's variable, the name ignored: counted
 * from the page's error bars, against rows built to belong or not), the
 * section's table has every row with the solver's speed (sw_steady_solve
 * on the row's design, the same bits), and a bad file is refused with its
 * file:line while the report stays as it was.  A file of its own:
 * test_report.c is the page without measurements and is long already;
 * tests/cli_report.sh checks the bars' positions and Chromium's drawing. */
#define _GNU_SOURCE /* open_memstream */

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

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "%s/sw_test_rexp.XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int teardown(void **state)
{
    (void)state;
    char cmd[400];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static void write_text(const char *path, const char *text)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(text, f);
    assert_int_equal(fclose(f), 0);
}

static void write_design(const char *path, const sw_design *d)
{
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    assert_int_equal(sw_design_write_yaml(f, d), SW_OK);
    assert_int_equal(fclose(f), 0);
}

static char *page_of(const sw_report *r)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    assert_non_null(f);
    assert_int_equal(sw_report_write_html(r, f), SW_OK);
    fclose(f);
    char *page = strdup(buf); /* (a copy: GCC takes buf for a pointer into this frame) */
    free(buf);
    assert_non_null(page);
    return page;
}

static int count_of(const char *s, const char *end, const char *what)
{
    int n = 0;
    for (const char *p = s; (p = strstr(p, what)) && (!end || p < end); p += strlen(what)) n++;
    return n;
}

/* The plot whose ids start with `prefix` ("t0-slope"): [*from, *to). */
static void plot_of(const char *page, const char *prefix, const char **from, const char **to)
{
    char id[64];
    snprintf(id, sizeof id, "id=\"%s-", prefix);
    const char *p = strstr(page, id);
    assert_non_null(p);
    const char *s = page;
    for (const char *q = page; (q = strstr(q, "<svg class=\"plot\"")) && q < p; q++) s = q;
    *from = s;
    *to = strstr(p, "</svg>");
    assert_non_null(*to);
}

static int bars_of_line(const char *from, const char *to, int line)
{
    char tag[48];
    snprintf(tag, sizeof tag, "class=\"errbar\" data-tag=\"%d\"", line);
    return count_of(from, to, tag);
}

static sw_report_options quick(void)
{
    sw_report_options o = SW_REPORT_OPTIONS_INIT;
    o.model.n_phi = 32;
    o.model.n_psi = 8;
    o.slope_from_deg = 0, o.slope_to_deg = 30, o.slope_step_deg = 10;
    o.rps_from = 0.5, o.rps_to = 3, o.rps_step = 0.5;
    o.renders = 0;
    o.validation = 0;
    o.threads = 1;
    o.date = 0;
    return o;
}

static void test_rows_on_the_plots(void **state)
{
    (void)state;
    sw_design d, renamed, coils;
    sw_design_default(&d);
    renamed = d;
    snprintf(renamed.name, sizeof renamed.name, "another-name");
    coils = d;
    double c0;
    assert_int_equal(sw_design_get(&d, "rod.coils", &c0), SW_OK);
    assert_int_equal(sw_design_set(&coils, "rod.coils", c0 + 1), SW_OK);
    char p1[400], p2[400], csv[400];
    snprintf(p1, sizeof p1, "%s/renamed.yaml", tmpdir);
    snprintf(p2, sizeof p2, "%s/coils.yaml", tmpdir);
    write_design(p1, &renamed);
    write_design(p2, &coils);
    snprintf(csv, sizeof csv, "%s/rows.csv", tmpdir);
    /* lines: 2 the default at 20 deg (slope plot); 3 the renamed file at 25 deg (slope plot: the name is
     * not a design value); 4 the coils file (neither); 5 the default with rod.coils set to its own value
     * (slope plot); 6 the default at 2 rev/s (motor plot); 7 slope and motor both off (neither);
     * 8 the design point (both) */
    char text[1024];
    snprintf(text, sizeof text,
             "design,slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials,rod.coils\n"
             ",20,1.5,10,2,3,\nrenamed.yaml,25,1.5,11,2,3,\ncoils.yaml,20,1.5,9,2,3,\n,10,1.5,3,1,3,%g\n"
             ",15,2,14,2,3,\n,20,2.5,20,2,3,\n,15,1.5,9,1,3,\n",
             c0);
    write_text(csv, text);
    sw_report *r;
    assert_int_equal(sw_report_create(&r), SW_OK);
    assert_int_equal(sw_report_add_design(r, &d, NULL), SW_OK);
    assert_int_equal(sw_report_add_experiments(r, csv), SW_OK);
    sw_report_options o = quick();
    assert_int_equal(sw_report_compute(r, &o), SW_OK);
    char *page = page_of(r);
    const char *s0, *s1, *m0, *m1;
    plot_of(page, "t0-slope", &s0, &s1);
    plot_of(page, "t0-rps", &m0, &m1);
    static const int on_slope[9] = {0, 0, 1, 1, 0, 1, 0, 0, 1}, on_motor[9] = {0, 0, 0, 0, 0, 0, 1, 0, 1};
    for (int line = 2; line <= 8; line++) {
        assert_int_equal(bars_of_line(s0, s1, line), on_slope[line]);
        assert_int_equal(bars_of_line(m0, m1, line), on_motor[line]);
    }
    assert_int_equal(count_of(s0, s1, "class=\"errbar\""), 4);
    assert_int_equal(count_of(m0, m1, "class=\"errbar\""), 2);
    /* the table: every row, its speed the solver's on the row's design (eval's %.10g of the same bits) */
    assert_int_equal(count_of(page, NULL, "<tr class=\"agree\" data-line=") + count_of(page, NULL, "<tr class=\"disagree\" data-line="), 7);
    static const double slope[9] = {0, 0, 20, 25, 20, 10, 15, 20, 15}, rps[9] = {0, 0, 1.5, 1.5, 1.5, 1.5, 2, 2.5, 1.5};
    const sw_terrain *t = NULL;
    sw_terrain gb;
    sw_terrain_default(&gb);
    t = &gb;
    for (int line = 2; line <= 8; line++) {
        sw_design x = line == 3 ? renamed : line == 4 ? coils : d;
        assert_int_equal(sw_design_set(&x, "anchor.slope_deg", slope[line]), SW_OK);
        assert_int_equal(sw_design_set(&x, "motor.speed_rps", rps[line]), SW_OK);
        sw_steady_result res;
        assert_int_equal(sw_steady_solve(&res, &x, t, &o.model), SW_OK);
        char want[160];
        snprintf(want, sizeof want, "data-key=\"speed_mm_s\" data-value=\"%.10g\"", res.speed * 1e3);
        char row[48];
        snprintf(row, sizeof row, "data-line=\"%d\">", line);
        const char *p = strstr(page, row);
        assert_non_null(p);
        const char *e = strstr(p, "</tr>");
        const char *q = strstr(p, want);
        assert_true(q && q < e);
    }
    free(page);
    sw_report_free(r);
}

static void test_bad_file(void **state)
{
    (void)state;
    char good[400], bad[400], missing[400];
    snprintf(good, sizeof good, "%s/good.csv", tmpdir);
    snprintf(bad, sizeof bad, "%s/bad.csv", tmpdir);
    snprintf(missing, sizeof missing, "%s/none.csv", tmpdir);
    write_text(good, "design,slope_deg,motor_rps,speed_mm_s,sd_mm_s\n,20,1.5,10,2\n");
    write_text(bad, "design,slope_deg,motor_rps,speed_mm_s,sd_mm_s\n# a comment\n,20,1.5,10,-2\n");
    sw_design d;
    sw_design_default(&d);
    sw_report *r;
    assert_int_equal(sw_report_create(&r), SW_OK);
    assert_int_equal(sw_report_add_design(r, &d, NULL), SW_OK);
    assert_int_equal(sw_report_add_experiments(r, good), SW_OK);
    int st = sw_report_add_experiments(r, bad);
    assert_true(st == SW_ERR_PARSE || st == SW_ERR_RANGE);
    char where[420];
    snprintf(where, sizeof where, "%s:3:", bad);
    assert_non_null(strstr(sw_errmsg(), where));
    assert_int_equal(sw_report_add_experiments(r, missing), SW_ERR_IO);
    assert_int_equal(sw_report_add_experiments(r, NULL), SW_ERR_INVALID);
    /* the good file stays: its one row is in the page */
    sw_report_options o = quick();
    assert_int_equal(sw_report_compute(r, &o), SW_OK);
    char *page = page_of(r);
    assert_int_equal(count_of(page, NULL, " data-line=\"2\">"), 1);
    assert_non_null(strstr(page, "good.csv"));
    assert_null(strstr(page, "bad.csv"));
    free(page);
    sw_report_free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rows_on_the_plots),
        cmocka_unit_test(test_bad_file),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
