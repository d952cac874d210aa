/* The HTML report (issue 5): its numbers are the solver's (and eval's
 * formatting of them), failures show no number, differences are
 * highlighted, plots are inline SVG with ids of their own, studies and
 * parts manifests are read (tolerantly) or rejected with the right status,
 * renders are real shaded PNG images, the page is written atomically, and
 * neither the library nor PLplot prints anything.  Reference values come
 * from sw_steady_solve directly. */
#define _GNU_SOURCE /* open_memstream, RTLD_DEFAULT */

#include <dlfcn.h>
#include <fcntl.h>
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmocka.h>

#include "report/internal.h"
#include "sidewind/sidewind.h"

/* ---- helpers ------------------------------------------------------------------ */

static char tmpdir[256];

static int setup(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "%s/sw_test_report.XXXXXX", getenv("TMPDIR") ? getenv("TMPDIR") : "/tmp");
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

/* A 10 mm cube as a binary STL, outward facets. */
static void write_cube(const char *path)
{
    static const float v[8][3] = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0},
                                  {0, 0, 10}, {10, 0, 10}, {10, 10, 10}, {0, 10, 10}};
    static const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                 {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    FILE *o = fopen(path, "wb");
    assert_non_null(o);
    char hdr[80] = "cube";
    fwrite(hdr, 1, 80, o);
    uint32_t n = 12;
    fwrite(&n, 4, 1, o);
    for (int t = 0; t < 12; t++) {
        float nrm[3] = {0, 0, 0};
        fwrite(nrm, 4, 3, o);
        for (int k = 0; k < 3; k++) fwrite(v[f[t][k]], 4, 3, o);
        uint16_t attr = 0;
        fwrite(&attr, 2, 1, o);
    }
    assert_int_equal(fclose(o), 0);
}

static void cube_mesh(sw_mesh *m)
{
    static const double v[8][3] = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0},
                                   {0, 0, 10}, {10, 0, 10}, {10, 10, 10}, {0, 10, 10}};
    static const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                                 {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    m->n_tri = 12;
    m->xyz = malloc(12 * 9 * sizeof *m->xyz);
    assert_non_null(m->xyz);
    for (int t = 0; t < 12; t++)
        for (int k = 0; k < 3; k++)
            for (int c = 0; c < 3; c++) m->xyz[9 * t + 3 * k + c] = v[f[t][k]][c];
}

/* Run fn with stdout and stderr sent to a file; returns the bytes printed. */
static long printed_by(void (*fn)(void *), void *arg)
{
    char path[300];
    snprintf(path, sizeof path, "%s/printed.txt", tmpdir);
    fflush(stdout);
    fflush(stderr);
    int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    assert_true(fd >= 0);
    int o1 = dup(1), o2 = dup(2);
    dup2(fd, 1);
    dup2(fd, 2);
    fn(arg);
    fflush(stdout);
    fflush(stderr);
    dup2(o1, 1);
    dup2(o2, 2);
    close(o1);
    close(o2);
    close(fd);
    struct stat sb;
    assert_int_equal(stat(path, &sb), 0);
    return (long)sb.st_size;
}

/* The page as a string (caller frees). */
static char *page_of(const sw_report *r)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    assert_non_null(f);
    assert_int_equal(sw_report_write_html(r, f), SW_OK);
    fclose(f);
    return buf;
}

static int count_of(const char *s, const char *what)
{
    int n = 0;
    for (const char *p = s; (p = strstr(p, what)); p += strlen(what)) n++;
    return n;
}

/* Small sweeps: the tests are about the page, not the physics.  The
 * section "Against the paper" is left out (test_against_the_paper has it). */
static sw_report_options quick_options(void)
{
    sw_report_options o = SW_REPORT_OPTIONS_INIT;
    o.slope_from_deg = 10, o.slope_to_deg = 30, o.slope_step_deg = 5;
    o.rps_from = 1, o.rps_to = 2, o.rps_step = 0.5;
    o.date = 0;
    o.validation = 0;
    return o;
}

/* ---- options ---------------------------------------------------------------------- */

static void test_options(void **state)
{
    (void)state;
    sw_report_options o = SW_REPORT_OPTIONS_INIT;
    assert_int_equal(sw_report_options_validate(&o), SW_OK);
    o.slope_to_deg = 90;
    assert_int_equal(sw_report_options_validate(&o), SW_ERR_RANGE);
    o = (sw_report_options)SW_REPORT_OPTIONS_INIT;
    o.slope_step_deg = 0;
    assert_int_equal(sw_report_options_validate(&o), SW_ERR_RANGE);
    o = (sw_report_options)SW_REPORT_OPTIONS_INIT;
    o.rps_from = 0;
    assert_int_equal(sw_report_options_validate(&o), SW_ERR_RANGE);
    o = (sw_report_options)SW_REPORT_OPTIONS_INIT;
    o.rps_step = 1e-6;
    assert_int_equal(sw_report_options_validate(&o), SW_ERR_LIMIT);
    o = (sw_report_options)SW_REPORT_OPTIONS_INIT;
    o.model.n_phi = 3;
    assert_int_not_equal(sw_report_options_validate(&o), SW_OK);
    o = (sw_report_options)SW_REPORT_OPTIONS_INIT;
    o.threads = -1;
    assert_int_equal(sw_report_options_validate(&o), SW_ERR_RANGE);
}

/* ---- results: the solver's, bit for bit; eval's keys and formatting in the page ---------- */

typedef struct three {
    sw_report *r;
    sw_design d[3];
    sw_terrain t[2];
    int st;
} three;

static void compute_three(void *arg)
{
    three *x = arg;
    sw_report_options o = quick_options();
    x->st = sw_report_compute(x->r, &o);
}

static void test_results_are_the_solvers(void **state)
{
    (void)state;
    three x;
    assert_int_equal(sw_report_create(&x.r), SW_OK);
    sw_design_default(&x.d[0]);
    assert_int_equal(sw_design_set(&x.d[0], "anchor.slope_deg", 0), SW_OK); /* stuck (SPEC §8 finding 1) */
    sw_design_default(&x.d[1]);
    assert_int_equal(sw_design_set(&x.d[1], "anchor.slope_deg", 22.5), SW_OK); /* moves */
    strcpy(x.d[1].name, "moving");
    sw_design_default(&x.d[2]);
    assert_int_equal(sw_design_set(&x.d[2], "mass_g", 1e6), SW_OK); /* the sand cannot carry it */
    strcpy(x.d[2].name, "heavy");
    for (int i = 0; i < 3; i++) assert_int_equal(sw_report_add_design(x.r, &x.d[i], NULL), SW_OK);
    assert_int_equal(sw_terrain_preset(&x.t[0], "glass-beads-1mm"), SW_OK);
    assert_int_equal(sw_terrain_preset(&x.t[1], "poppy-seeds-lp"), SW_OK);
    for (int k = 0; k < 2; k++) assert_int_equal(sw_report_add_terrain(x.r, &x.t[k]), SW_OK);
    /* neither the library nor PLplot prints */
    assert_int_equal(printed_by(compute_three, &x), 0);
    assert_int_equal(x.st, SW_OK);
    assert_int_equal(sw_report_design_count(x.r), 3);
    assert_int_equal(sw_report_terrain_count(x.r), 2);
    sw_model_options mo = SW_MODEL_OPTIONS_INIT;
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 2; k++) {
            sw_steady_result want, got;
            int wst = sw_steady_solve(&want, &x.d[i], &x.t[k], &mo), gst;
            assert_int_equal(sw_report_result(x.r, (size_t)i, (size_t)k, &got, &gst), SW_OK);
            assert_int_equal(gst, wst);
            assert_int_equal(got.stuck, want.stuck);
            assert_int_equal(got.converged, want.converged);
            assert_memory_equal(&got.speed, &want.speed, sizeof got.speed);
            assert_memory_equal(&got.heading, &want.heading, sizeof got.heading);
            assert_memory_equal(&got.sinkage, &want.sinkage, sizeof got.sinkage);
            assert_memory_equal(&got.power, &want.power, sizeof got.power);
            assert_memory_equal(&got.stick_margin, &want.stick_margin, sizeof got.stick_margin);
            assert_memory_equal(&got.roll_moment, &want.roll_moment, sizeof got.roll_moment);
            assert_memory_equal(&got.yaw_moment, &want.yaw_moment, sizeof got.yaw_moment);
        }
    sw_steady_result r0, r1, r2;
    int s2;
    sw_report_result(x.r, 0, 0, &r0, NULL);
    sw_report_result(x.r, 1, 0, &r1, NULL);
    sw_report_result(x.r, 2, 0, &r2, &s2);
    assert_true(r0.stuck);
    assert_true(!r1.stuck && r1.speed > 0);
    assert_int_equal(s2, SW_ERR_NO_STEADY);

    char *html = page_of(x.r);
    char want[200], v[48];
    /* moving: eval's key and its %.10g */
    snprintf(v, sizeof v, "%.10g", r1.speed * 1e3);
    snprintf(want, sizeof want, "data-design=\"1\" data-key=\"speed_mm_s\" data-value=\"%s\"", v);
    assert_non_null(strstr(html, want));
    snprintf(v, sizeof v, "%.10g", r1.heading * 180.0 / 3.14159265358979323846);
    snprintf(want, sizeof want, "data-design=\"1\" data-key=\"heading_deg\" data-value=\"%s\"", v);
    assert_non_null(strstr(html, want));
    snprintf(v, sizeof v, "%.10g", r0.stick_margin / (x.d[0].mass * 9.80665));
    snprintf(want, sizeof want, "data-design=\"0\" data-key=\"stick_margin_mg\" data-value=\"%s\"", v);
    assert_non_null(strstr(html, want));
    /* the roll and yaw moments of each candidate on the first terrain: eval's
     * keys and values (N m, and m g R with R the shell radius); none without
     * a steady state */
    const sw_steady_result *rr[3] = {&r0, &r1, &r2};
    for (int i = 0; i < 3; i++) {
        double mgr = x.d[i].mass * 9.80665 * 0.5 * x.d[i].shell_diameter;
        const char *key[4] = {"roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"};
        double val[4] = {rr[i]->roll_moment, rr[i]->roll_moment / mgr, rr[i]->yaw_moment, rr[i]->yaw_moment / mgr};
        for (int m = 0; m < 4; m++) {
            if (isnan(val[m])) snprintf(v, sizeof v, "null");
            else snprintf(v, sizeof v, "%.10g", val[m]);
            snprintf(want, sizeof want, "data-design=\"%d\" data-key=\"%s\" data-value=\"%s\"", i, key[m], v);
            assert_non_null(strstr(html, want));
        }
    }
    assert_true(isfinite(r1.roll_moment) && isfinite(r1.yaw_moment)); /* moving: the solver gives them */
    assert_non_null(strstr(html, "data-design=\"2\" data-key=\"roll_moment_Nm\" data-value=\"null\">\xe2\x80\x94<"));
    assert_non_null(strstr(html, "data-design=\"2\" data-key=\"yaw_moment_mgR\" data-value=\"null\">\xe2\x80\x94<"));
    /* stuck: shown as such, cost of transport null (infinite), no heading made up */
    assert_non_null(strstr(html, "data-design=\"0\" data-key=\"stuck\" data-value=\"true\">yes<"));
    assert_non_null(strstr(html, "data-design=\"0\" data-key=\"cost_of_transport\" data-value=\"null\">\xe2\x88\x9e (stuck)<"));
    assert_non_null(strstr(html, "data-design=\"0\" data-key=\"speed_mm_s\" data-value=\"0\">0 (stuck)<"));
    assert_non_null(strstr(html, "data-design=\"0\" data-key=\"heading_deg\" data-value=\"0\">\xe2\x80\x94 (stuck)<"));
    /* no steady state: no number, the reason, the wave bound stays */
    assert_non_null(strstr(html, "data-design=\"2\" data-key=\"speed_mm_s\" data-value=\"null\">\xe2\x80\x94<"));
    assert_non_null(strstr(html, "data-design=\"2\" data-key=\"converged\" data-value=\"false\">no<"));
    assert_non_null(strstr(html, "the sand cannot carry the weight"));
    snprintf(v, sizeof v, "%.10g", r2.wave_bound * 1e3);
    snprintf(want, sizeof want, "data-design=\"2\" data-key=\"wave_bound_mm_s\" data-value=\"%s\"", v);
    assert_non_null(strstr(html, want));
    /* both terrains have their table and three plots */
    assert_non_null(strstr(html, "data-terrain=\"0\" data-terrain-name=\"glass-beads-1mm\""));
    assert_non_null(strstr(html, "data-terrain=\"1\" data-terrain-name=\"poppy-seeds-lp\""));
    assert_int_equal(count_of(html, "<svg class=\"plot\""), 6);
    /* self-contained */
    assert_null(strstr(html, "http"));
    assert_null(strstr(html, "<script"));
    assert_null(strstr(html, "<link"));
    assert_null(strstr(html, "<?xml"));
    assert_non_null(strstr(html, "</html>"));
    /* every id once (PLplot numbers its clip paths from 0 in every plot) */
    int nid = 0;
    for (const char *p = html; (p = strstr(p, " id=\"")); p += 5) {
        const char *e = strchr(p + 5, '"');
        assert_non_null(e);
        char id[128];
        snprintf(id, sizeof id, " id=\"%.*s\"", (int)(e - p - 5), p + 5);
        assert_int_equal(count_of(html, id), 1);
        nid++;
    }
    assert_true(nid > 10);
    assert_non_null(strstr(html, "url(#t1-cot-"));
    free(html);
    sw_report_free(x.r);
}

/* ---- the candidates table: differences from the first highlighted -------------------- */

static void test_differences_highlighted(void **state)
{
    (void)state;
    sw_report *r;
    assert_int_equal(sw_report_create(&r), SW_OK);
    sw_design a, b;
    sw_design_default(&a);
    sw_design_default(&b);
    assert_int_equal(sw_design_set(&b, "rod.length_mm", 360), SW_OK);
    assert_int_equal(sw_report_add_design(r, &a, NULL), SW_OK);
    assert_int_equal(sw_report_add_design(r, &b, NULL), SW_OK); /* same name: a label of its own */
    sw_report_options o = quick_options();
    o.renders = 0;
    assert_int_equal(sw_report_compute(r, &o), SW_OK);
    char *html = page_of(r);
    assert_non_null(strstr(html, "<td class=\"num diff\" data-design=\"1\" data-key=\"rod.length_mm\" data-value=\"360\">360<"));
    assert_non_null(strstr(html, "<td class=\"num\" data-design=\"0\" data-key=\"rod.length_mm\" data-value=\"350\">350<"));
    assert_non_null(strstr(html, "<td class=\"num\" data-design=\"1\" data-key=\"rod.coils\" data-value=\"2\">2<"));
    /* a derived quantity that follows the rod length differs too, one that does not stays */
    assert_non_null(strstr(html, "<td class=\"num diff\" data-design=\"1\" data-key=\"amplitude_mm\""));
    assert_non_null(strstr(html, "<td class=\"num\" data-design=\"1\" data-key=\"inner_diameter_mm\""));
    assert_non_null(strstr(html, "huang2023 (2)"));
    /* the row filter: rows that differ are marked, the others can be hidden */
    assert_non_null(strstr(html, "#onlydiff:checked~table.cands tr.same,"));
    free(html);
    sw_report_free(r);
}

/* ---- studies ------------------------------------------------------------------------- */

static void test_studies(void **state)
{
    (void)state;
    sw_problem s;
    sw_problem_init(&s);
    snprintf(s.name, sizeof s.name, "mini");
    assert_int_equal(sw_problem_add_range(&s, "anchor.slope_deg", 15, 30), SW_OK);
    assert_int_equal(sw_problem_add_range(&s, "motor.speed_rps", 1, 2), SW_OK);
    s.max_evaluations = 40;
    sw_opt_result *res;
    assert_int_equal(sw_optimize(&res, &s, NULL, NULL), SW_OK);
    char dir[400];
    snprintf(dir, sizeof dir, "%s/study", tmpdir);
    assert_int_equal(sw_opt_write(res, &s, dir), SW_OK);
    sw_report *r;
    assert_int_equal(sw_report_create(&r), SW_OK);
    sw_design d = res->best_design;
    assert_int_equal(sw_report_add_design(r, &d, NULL), SW_OK);
    assert_int_equal(sw_report_add_study(r, dir), SW_OK);
    sw_report_options o = quick_options();
    assert_int_equal(sw_report_compute(r, &o), SW_OK);
    char *html = page_of(r);
    assert_non_null(strstr(html, "id=\"studies\""));
    assert_non_null(strstr(html, "Study mini"));
    assert_non_null(strstr(html, "url(#s0-conv-"));
    assert_non_null(strstr(html, "url(#s0-pts0-"));
    char v[64];
    snprintf(v, sizeof v, "<b>speed_mm_s = %s</b>", "");
    assert_non_null(strstr(html, "<b>speed_mm_s = "));
    assert_int_equal(count_of(html, "<svg class=\"plot\""), 3 + 2);
    free(html);
    sw_report_free(r);
    sw_opt_result_free(res);

    /* missing, malformed and inconsistent study folders */
    assert_int_equal(sw_report_create(&r), SW_OK);
    char bad[400], path[500];
    snprintf(bad, sizeof bad, "%s/nostudy", tmpdir);
    assert_int_equal(sw_report_add_study(r, bad), SW_ERR_IO);
    snprintf(bad, sizeof bad, "%s/badstudy", tmpdir);
    mkdir(bad, 0777);
    assert_int_equal(sw_report_add_study(r, bad), SW_ERR_IO); /* no summary.json */
    snprintf(path, sizeof path, "%s/summary.json", bad);
    write_text(path, "{\"study\": \"x\", ");
    assert_int_equal(sw_report_add_study(r, bad), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "summary.json"));
    write_text(path, "{\"study\": \"x\", \"objective\": \"maximize speed\", \"objective_quantity\": \"speed_mm_s\", "
                     "\"evaluations\": 2}");
    assert_int_equal(sw_report_add_study(r, bad), SW_ERR_IO); /* no history.csv */
    snprintf(path, sizeof path, "%s/history.csv", bad);
    write_text(path, "index,combination,stage,anchor.slope_deg,speed_mm_s,status,message\n0,0,start,15,0,stuck,\"x\"\n1,0\n");
    assert_int_equal(sw_report_add_study(r, bad), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "history.csv:3"));
    write_text(path, "index,combination,stage,anchor.slope_deg,speed_mm_s,status,message\n0,0,start,15,0,stuck,\"a, \"\"b\"\"\"\n");
    assert_int_equal(sw_report_add_study(r, bad), SW_OK);
    sw_report_free(r);
}

/* ---- parts: manifests found beside the design or named; renders ------------------------- */

static void test_parts(void **state)
{
    (void)state;
    char dir[400], path[500], design_path[500];
    snprintf(dir, sizeof dir, "%s/cubebot", tmpdir);
    mkdir(dir, 0777);
    snprintf(path, sizeof path, "%s/cube.stl", dir);
    write_cube(path);
    snprintf(path, sizeof path, "%s/parts.json", dir);
    write_text(path, "{\"design\": \"cubebot\", \"generator\": \"by hand\", \"mass_g\": {\"printed\": 10, \"motor\": 5, "
                     "\"total\": 15}, \"parts\": [{\"name\": \"shell\", \"file\": \"cube.stl\", \"format\": \"stlb\", "
                     "\"count\": 7, \"triangles\": 12, \"volume_mm3\": 1000, \"mass_g\": 1.24, \"bbox_mm\": {\"min\": "
                     "[0, 0, 0], \"max\": [10, 10, 10]}, \"checks\": {\"closed\": true, \"manifold\": true, "
                     "\"outward\": true, \"self_intersecting\": false, \"degenerate_faces\": 0, \"positive_volume\": "
                     "true}}, {\"name\": \"odd\", \"file\": \"../../etc/passwd\"}]}");
    snprintf(design_path, sizeof design_path, "%s/cubebot.yaml", dir);
    write_text(design_path, "name: cubebot\n");
    sw_design d;
    assert_int_equal(sw_design_load(&d, design_path), SW_OK);
    sw_report *r;
    assert_int_equal(sw_report_create(&r), SW_OK);
    assert_int_equal(sw_report_add_design(r, &d, design_path), SW_OK); /* finds the manifest beside it */
    sw_report_options o = quick_options();
    assert_int_equal(sw_report_compute(r, &o), SW_OK);
    sw_report_stats st;
    assert_int_equal(sw_report_get_stats(r, &st), SW_OK);
    assert_int_equal(st.renders, 2);
    char *html = page_of(r);
    assert_non_null(strstr(html, "cubebot/</span><wbr><span class=\"nw\">parts.json")); /* a path breaks only after its '/' */
    assert_int_equal(count_of(html, "src=\"data:image/png;base64,"), 2);
    assert_non_null(strstr(html, "<td class=\"num\">7</td><td class=\"num\">12</td>"));
    assert_non_null(strstr(html, "printable"));
    assert_non_null(strstr(html, "no usable file name")); /* a path out of the folder is not followed */
    assert_non_null(strstr(html, "<b>15 g</b>"));
    free(html);
    sw_report_free(r);

    /* named explicitly: for the design it names, else an input error */
    assert_int_equal(sw_report_create(&r), SW_OK);
    sw_design other;
    sw_design_default(&other);
    assert_int_equal(sw_report_add_design(r, &other, NULL), SW_OK);
    assert_int_equal(sw_report_add_parts(r, dir), SW_ERR_INVALID);
    assert_non_null(strstr(sw_errmsg(), "cubebot"));
    snprintf(path, sizeof path, "%s/none", tmpdir);
    assert_int_equal(sw_report_add_parts(r, path), SW_ERR_IO);
    assert_int_equal(sw_report_add_design(r, &d, NULL), SW_OK);
    assert_int_equal(sw_report_add_parts(r, dir), SW_OK);
    sw_report_free(r);
}

/* ---- the renderer: a PNG image, shaded --------------------------------------------------- */

typedef int (*uncompress_fn)(unsigned char *, unsigned long *, const unsigned char *, unsigned long);

static int b64val(int c)
{
    return c >= 'A' && c <= 'Z' ? c - 'A' : c >= 'a' && c <= 'z' ? c - 'a' + 26 : c >= '0' && c <= '9' ? c - '0' + 52
           : c == '+' ? 62 : c == '/' ? 63 : -1;
}

static unsigned char *b64decode(const char *s, size_t n, size_t *out_n)
{
    unsigned char *o = malloc(n / 4 * 3 + 3);
    size_t k = 0;
    unsigned v = 0;
    int bits = 0;
    for (size_t i = 0; i < n && s[i] != '='; i++) {
        int x = b64val(s[i]);
        assert_true(x >= 0);
        v = v << 6 | (unsigned)x;
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            o[k++] = (unsigned char)(v >> bits);
        }
    }
    *out_n = k;
    return o;
}

static uint32_t be32(const unsigned char *p) { return (uint32_t)p[0] << 24 | (uint32_t)p[1] << 16 | (uint32_t)p[2] << 8 | p[3]; }

/* Decode our PNG (8-bit RGB, filters 0/1) into rgb; returns the pixel count. */
static size_t png_pixels(const unsigned char *png, size_t n, int *w, int *h, unsigned char **rgb)
{
    static const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    assert_memory_equal(png, sig, 8);
    *w = *h = 0;
    size_t pos = 8;
    unsigned char *idat = malloc(n);
    size_t ni = 0;
    while (pos + 12 <= n) {
        uint32_t len = be32(png + pos);
        const unsigned char *type = png + pos + 4, *body = png + pos + 8;
        if (!memcmp(type, "IHDR", 4)) {
            *w = (int)be32(body);
            *h = (int)be32(body + 4);
            assert_int_equal(body[8], 8);
            assert_int_equal(body[9], 2);
        } else if (!memcmp(type, "IDAT", 4)) {
            memcpy(idat + ni, body, len);
            ni += len;
        }
        pos += 12 + len;
    }
    uncompress_fn unz = (uncompress_fn)(uintptr_t)dlsym(RTLD_DEFAULT, "uncompress"); /* zlib, loaded by libsidewind */
    assert_non_null(unz);
    assert_true(*w > 0 && *h > 0);
    size_t stride = (size_t)*w * 3 + 1;
    unsigned long rn = stride * (size_t)*h;
    unsigned char *raw = malloc(rn);
    assert_int_equal(unz(raw, &rn, idat, ni), 0);
    assert_int_equal(rn, stride * (size_t)*h);
    *rgb = malloc((size_t)*w * (size_t)*h * 3);
    for (int y = 0; y < *h; y++) {
        const unsigned char *row = raw + stride * (size_t)y;
        unsigned char *o = *rgb + (size_t)y * (size_t)*w * 3;
        assert_true(row[0] == 0 || row[0] == 1);
        for (int i = 0; i < *w * 3; i++) o[i] = (unsigned char)(row[1 + i] + (row[0] == 1 && i >= 3 ? o[i - 3] : 0));
    }
    free(raw);
    free(idat);
    return (size_t)*w * (size_t)*h;
}

static void test_render(void **state)
{
    (void)state;
    sw_mesh m;
    cube_mesh(&m);
    static const unsigned char blue[3] = {88, 140, 200};
    rb_buf b[2] = {{0}, {0}};
    int hh[2];
    assert_int_equal(rr_render_png_base64(&b[0], &m, -55, 28, 200, 150, blue, &hh[0]), SW_OK);
    assert_int_equal(rr_render_png_base64(&b[1], &m, 125, -28, 200, 0, blue, &hh[1]), SW_OK);
    assert_int_equal(hh[0], 150);
    assert_true(hh[1] >= 70 && hh[1] <= 180); /* from the view's aspect */
    assert_true(strcmp(b[0].s, b[1].s) != 0); /* two different views */
    for (int v = 0; v < 2; v++) {
        size_t n;
        unsigned char *png = b64decode(b[v].s, b[v].n, &n), *rgb;
        int w, h;
        size_t np = png_pixels(png, n, &w, &h, &rgb);
        assert_true(w > 0 && h > 0);
        assert_int_equal(w, 200);
        assert_int_equal(h, hh[v]);
        /* white background at the corner, the cube in the middle, three faces in three shades */
        assert_int_equal(rgb[0] + rgb[1] + rgb[2], 3 * 255);
        const unsigned char *c = rgb + 3 * ((size_t)(h / 2) * (size_t)w + (size_t)(w / 2));
        assert_true(c[0] + c[1] + c[2] < 3 * 250);
        int shades = 0;
        unsigned seen[64][3];
        size_t big = 0;
        for (size_t i = 0; i < np; i++) {
            const unsigned char *p = rgb + 3 * i;
            if (p[0] == 255 && p[1] == 255 && p[2] == 255) continue;
            big++;
            int found = 0;
            for (int s = 0; s < shades; s++) found |= seen[s][0] == p[0] && seen[s][1] == p[1] && seen[s][2] == p[2];
            if (!found && shades < 64) seen[shades][0] = p[0], seen[shades][1] = p[1], seen[shades][2] = p[2], shades++;
        }
        assert_true(big > np / 10); /* the cube fills the view */
        assert_true(shades >= 4);   /* faces, edges, anti-aliasing */
        free(png);
        free(rgb);
        rb_free(&b[v]);
    }
    assert_int_equal(rr_render_png_base64(&b[0], &m, 0, 0, 4, 4, blue, NULL), SW_ERR_INVALID);
    sw_mesh_free(&m);
}

/* ---- plots: inline SVG, ids prefixed, gaps for NaN, nothing printed ---------------------- */

typedef struct plot_arg {
    rb_buf out;
    int st;
} plot_arg;

static void make_plot(void *arg)
{
    plot_arg *a = arg;
    static const double x[6] = {0, 1, 2, 3, 4, 5}, y[6] = {1, 10, NAN, 100, 1000, -1};
    rp_plot p;
    memset(&p, 0, sizeof p);
    p.xmin = p.xmax = p.ymin = p.ymax = NAN;
    p.logy = 1;
    p.title = "a #title with a hash";
    p.xlabel = "x (mm)";
    p.ylabel = "y (W)";
    p.n_series = 1;
    p.s[0] = (rp_series){"series # one", 6, x, y, 1, 1, 2, "\xe2\x97\x8f", NULL, 1, NULL};
    a->st = rp_plot_svg(&a->out, &p, "p7");
}

static void test_plot_svg(void **state)
{
    (void)state;
    plot_arg a = {{0}, 0};
    assert_int_equal(printed_by(make_plot, &a), 0);
    assert_int_equal(a.st, SW_OK);
    const char *s = a.out.s;
    assert_non_null(s);
    assert_true(!strncmp(s, "<svg class=\"plot\"", 17));
    assert_non_null(strstr(s, "viewBox="));
    assert_null(strstr(s, "<?xml"));
    assert_null(strstr(s, "width=\"820pt\""));
    assert_non_null(strstr(s, "id=\"p7-"));
    assert_null(strstr(s, "url(#text"));
    /* the SVG, then its legend as HTML (text the browser lays out: it cannot overlap or be cut off) */
    const char *end = strstr(s, "</svg>");
    assert_non_null(end);
    const char *lead = "</svg><div class=\"legend\"><span class=\"lg\"><svg class=\"lgs\"";
    assert_true(!strncmp(end, lead, strlen(lead)));
    assert_non_null(strstr(end, "</svg>series # one</span></div>"));
    assert_true(a.out.n > 6 && !strcmp(s + a.out.n - 6, "</div>"));
    assert_null(strstr(s, "&#x73;&#x65;&#x72;&#x69;&#x65;&#x73;")); /* "series": no longer PLplot's text in the SVG */
    /* the NaN and the negative value (log axis) break the line: two polylines of the series' colour */
    assert_true(count_of(s, "stroke=\"#0072B2\"") >= 2);
    /* '#' in text is literal, not PLplot's escape */
    assert_non_null(strstr(s, "&#x23;"));
    rb_free(&a.out);
}

/* ---- "Against the paper": sw_validate's verdicts and numbers, as they are ------------------ */

typedef struct paper_run {
    sw_report *r;
    sw_report_options o;
    int st;
} paper_run;

static void compute_paper(void *arg)
{
    paper_run *x = arg;
    x->st = sw_report_compute(x->r, &x->o);
}

/* s as the page writes text (HTML-escaped); caller frees */
static char *escaped(const char *s)
{
    rb_buf b = {0};
    rb_html(&b, s);
    return b.s ? b.s : strdup("");
}

/* The section "Against the paper" of a page (caller frees), NULL if absent. */
__attribute__((noinline)) static char *paper_section(const char *html)
{
    const char *a = strstr(html, "<section id=\"paper\">");
    if (!a) return NULL;
    const char *e = strstr(a, "</section>");
    assert_non_null(e);
    return strndup(a, (size_t)(e - a));
}

/* The table row of finding id (0: the bound), as a string (caller frees). */
static char *finding_row(const char *sec, const sw_validate_finding *f)
{
    char want[200];
    snprintf(want, sizeof want, "data-finding=\"%d\" data-holds=\"%s\" data-holds-base=\"%s\" data-holds-fine=\"%s\">",
             f->id, f->holds ? "true" : "false", f->holds_base ? "true" : "false",
             f->holds_fine < 0 ? "null" : f->holds_fine ? "true" : "false");
    const char *a = strstr(sec, want);
    assert_non_null(a);
    const char *e = strstr(a, "</tr>");
    assert_non_null(e);
    return strndup(a, (size_t)(e - a));
}

/* Every verdict, number and point of the section equals r's. */
static void expect_section_is(const char *sec, const sw_validate_result *r)
{
    char want[600];
    assert_int_equal(count_of(sec, "<tr class=\"finding\""), SW_VALIDATE_FINDINGS);
    assert_int_equal(count_of(sec, "<tr class=\"bound\""), 1);
    for (int i = 0; i <= SW_VALIDATE_FINDINGS; i++) {
        const sw_validate_finding *f = i < SW_VALIDATE_FINDINGS ? &r->findings[i] : &r->wave_bound;
        char *row = finding_row(sec, f), *e;
        snprintf(want, sizeof want, "<td class=\"verdict\"><span class=\"badge %s\">%s</span>", f->holds ? "b-ok" : "b-fail",
                 f->holds ? "holds" : "fails");
        assert_non_null(strstr(row, want));
        e = escaped(f->numbers);
        snprintf(want, sizeof want, "<span data-numbers=\"base\">%s</span>", e);
        assert_non_null(strstr(row, want));
        free(e);
        if (f->numbers_fine[0]) {
            e = escaped(f->numbers_fine);
            snprintf(want, sizeof want, "data-numbers=\"fine\">at %d x %d: %s</span>", r->fine.model.n_phi,
                     r->fine.model.n_psi, e);
            assert_non_null(strstr(row, want));
            free(e);
        } else {
            assert_null(strstr(row, "data-numbers=\"fine\""));
        }
        e = escaped(f->paper);
        assert_non_null(strstr(row, e));
        free(e);
        e = escaped(f->rule);
        assert_non_null(strstr(row, e));
        free(e);
        free(row);
    }
    snprintf(want, sizeof want, "data-resolution-check=\"%s\" data-verdicts-changed=\"%d\">",
             r->resolution_checked ? "true" : "false", r->verdicts_changed);
    assert_non_null(strstr(sec, want));
    /* every point's speed: the solve's, as %.10g (0 when stuck, null without a steady state) */
    for (int k = 0; k < (r->resolution_checked ? 2 : 1); k++)
        for (int m = 0; m < 2; m++)
            for (int i = 0; i < (m ? SW_VALIDATE_MOTOR_POINTS : SW_VALIDATE_SLOPE_POINTS); i++) {
                const sw_validate_curves *c = k ? &r->fine : &r->base;
                const sw_validate_point *p = m ? &c->motor[i] : &c->slope[i];
                char v[40];
                if (p->status) snprintf(v, sizeof v, "null");
                else snprintf(v, sizeof v, "%.10g", p->r.speed * 1e3);
                snprintf(want, sizeof want, "data-curve=\"%s\" data-index=\"%d\" data-res=\"%s\" data-key=\"speed_mm_s\" "
                         "data-value=\"%s\">%s", m ? "motor" : "slope", i, k ? "fine" : "base", v,
                         p->status ? "\xe2\x80\x94" : p->r.stuck ? "0 (stuck)" : "");
                assert_non_null(strstr(sec, want));
                assert_true(!p->r.stuck || p->r.speed == 0);
            }
    /* both curves as plots, ids of their own */
    assert_int_equal(count_of(sec, "<svg class=\"plot\""), 2);
    assert_non_null(strstr(sec, "id=\"v-slope-"));
    assert_non_null(strstr(sec, "id=\"v-motor-"));
}

static void test_against_the_paper(void **state)
{
    (void)state;
    sw_design d, other;
    sw_design_default(&d); /* the reference: the first candidate */
    sw_design_default(&other);
    assert_int_equal(sw_design_set(&other, "mass_g", 1e6), SW_OK); /* not the one judged */
    strcpy(other.name, "other");
    sw_terrain t[2];
    assert_int_equal(sw_terrain_preset(&t[0], "glass-beads-1mm"), SW_OK);
    assert_int_equal(sw_terrain_preset(&t[1], "poppy-seeds-lp"), SW_OK);
    paper_run x = {NULL, quick_options(), 0};
    x.o.validation = 1;
    assert_int_equal(sw_report_create(&x.r), SW_OK);
    assert_int_equal(sw_report_add_design(x.r, &d, NULL), SW_OK);
    assert_int_equal(sw_report_add_design(x.r, &other, NULL), SW_OK);
    for (int k = 0; k < 2; k++) assert_int_equal(sw_report_add_terrain(x.r, &t[k]), SW_OK);
    assert_int_equal(printed_by(compute_paper, &x), 0); /* the library prints nothing */
    assert_int_equal(x.st, SW_OK);

    /* the direct call: the first design, the first terrain, the report's model options, the check on */
    sw_validate_options vo = SW_VALIDATE_OPTIONS_INIT;
    vo.model = x.o.model;
    sw_validate_result *want = malloc(sizeof *want);
    assert_non_null(want);
    assert_int_equal(sw_validate(want, &d, &t[0], &vo), SW_OK);
    assert_true(want->resolution_checked);
    assert_int_equal(want->fine.model.n_phi, 2 * x.o.model.n_phi);

    char *html = page_of(x.r), *sec = paper_section(html);
    assert_non_null(sec);
    assert_non_null(strstr(sec, ". Against the paper</h2>"));
    assert_non_null(strstr(html, "<a href=\"#paper\">Against the paper</a>"));
    assert_non_null(strstr(sec, "<b>huang2023</b> (the first candidate) on <b>glass-beads-1mm</b>"));
    expect_section_is(sec, want);
    assert_non_null(strstr(sec, want->verdicts_changed ? "changed</b>" : "(192 x 32 against 96 x 16, n_phi &times; "
                                                                         "n_psi): none changed."));
    /* before the studies and parts; the summary says how many hold */
    assert_true(strstr(html, "<section id=\"paper\">") < strstr(html, "<section id=\"parts\">"));
    int nh = 0;
    for (int i = 0; i < SW_VALIDATE_FINDINGS; i++) nh += want->findings[i].holds;
    char line[200];
    snprintf(line, sizeof line, "%d of 4 findings of the paper hold", nh);
    assert_non_null(strstr(html, line));
    sw_report_stats st;
    assert_int_equal(sw_report_get_stats(x.r, &st), SW_OK);
    assert_int_equal(st.validation_solves, 2 * (SW_VALIDATE_SLOPE_POINTS + SW_VALIDATE_MOTOR_POINTS));
    assert_int_equal(st.plots, 2 * 3 + 2);
    free(sec);
    free(html);

    /* left out: no section, no link, no solves */
    x.o.validation = 0;
    assert_int_equal(sw_report_compute(x.r, &x.o), SW_OK);
    html = page_of(x.r);
    assert_null(strstr(html, "id=\"paper\""));
    assert_null(strstr(html, "#paper"));
    assert_int_equal(sw_report_get_stats(x.r, &st), SW_OK);
    assert_int_equal(st.validation_solves, 0);
    assert_int_equal(st.plots, 2 * 3);
    free(html);
    sw_report_free(x.r);

    /* a reference without any steady state: every point left out of the curves and listed, every finding fails */
    x.o.validation = 1;
    assert_int_equal(sw_report_create(&x.r), SW_OK);
    assert_int_equal(sw_report_add_design(x.r, &other, NULL), SW_OK);
    assert_int_equal(sw_report_compute(x.r, &x.o), SW_OK);
    assert_int_equal(sw_validate(want, &other, &t[0], &vo), SW_OK);
    html = page_of(x.r);
    sec = paper_section(html);
    assert_non_null(sec);
    expect_section_is(sec, want);
    for (int i = 0; i < SW_VALIDATE_FINDINGS; i++) assert_false(want->findings[i].holds);
    const char *miss = strstr(sec, "<span data-missing=\"slope\">");
    assert_non_null(miss);
    char *reason = escaped(want->base.slope[0].r.message);
    assert_true(reason[0]);
    snprintf(line, sizeof line, "at 96 x 16: 0, 2.5, 5, 7.5, 10, 12.5, 15, 17.5, 20, 22.5, 25, 27.5, 30&deg; (%.100s", reason);
    assert_non_null(strstr(miss, line));
    miss = strstr(sec, "<span data-missing=\"motor\">");
    assert_non_null(miss);
    snprintf(line, sizeof line, "at 96 x 16: 0.5, 1, 1.5, 2, 2.5, 3 rev/s (%.100s", reason);
    assert_non_null(strstr(miss, line));
    free(reason);
    free(sec);
    free(html);
    sw_report_free(x.r);

    /* twice the resolution past the limits: the verdicts at the report's, and the page says why */
    x.o.model.n_phi = 4, x.o.model.n_psi = 600; /* 1200 > the largest n_psi */
    assert_int_equal(sw_report_create(&x.r), SW_OK);
    assert_int_equal(sw_report_add_design(x.r, &d, NULL), SW_OK);
    assert_int_equal(sw_report_compute(x.r, &x.o), SW_OK);
    vo.model = x.o.model;
    vo.resolution_check = 0;
    assert_int_equal(sw_validate(want, &d, &t[0], &vo), SW_OK);
    html = page_of(x.r);
    sec = paper_section(html);
    assert_non_null(sec);
    expect_section_is(sec, want);
    assert_non_null(strstr(sec, "the verdicts are those at 4 x 600 only: the check at twice the resolution could not "
                                "be made (resolution n_phi = 8, n_psi = 1200"));
    assert_int_equal(sw_report_get_stats(x.r, &st), SW_OK);
    assert_int_equal(st.validation_solves, SW_VALIDATE_SLOPE_POINTS + SW_VALIDATE_MOTOR_POINTS);
    free(sec);
    free(html);
    sw_report_free(x.r);
    free(want);
}

/* ---- output: checked first, written atomically --------------------------------------------- */

static void test_output(void **state)
{
    (void)state;
    char path[500];
    assert_int_equal(sw_report_check_output(tmpdir), SW_ERR_WRITE); /* a folder */
    snprintf(path, sizeof path, "%s/no/such/r.html", tmpdir);
    assert_int_equal(sw_report_check_output(path), SW_ERR_WRITE);
    snprintf(path, sizeof path, "%s/plain", tmpdir);
    write_text(path, "x");
    snprintf(path, sizeof path, "%s/plain/r.html", tmpdir);
    assert_int_equal(sw_report_check_output(path), SW_ERR_WRITE);
    char outdir[400];
    snprintf(outdir, sizeof outdir, "%s/out", tmpdir);
    mkdir(outdir, 0777);
    snprintf(path, sizeof path, "%s/r.html", outdir);
    assert_int_equal(sw_report_check_output(path), SW_OK);
    struct stat sb;
    assert_int_not_equal(stat(path, &sb), 0); /* the check leaves nothing */

    sw_report *r;
    assert_int_equal(sw_report_create(&r), SW_OK);
    sw_design d;
    sw_design_default(&d);
    assert_int_equal(sw_report_add_design(r, &d, NULL), SW_OK);
    assert_int_equal(sw_report_save(r, path), SW_ERR_INVALID); /* not computed */
    assert_int_not_equal(stat(path, &sb), 0);
    sw_report_options o = quick_options();
    assert_int_equal(sw_report_compute(r, &o), SW_OK);
    assert_int_equal(sw_report_save(r, path), SW_OK);
    assert_int_equal(stat(path, &sb), 0);
    assert_true(sb.st_size > 10000);
    char cmd[600];
    snprintf(cmd, sizeof cmd, "test \"$(ls -A '%s')\" = r.html", outdir);
    assert_int_equal(system(cmd), 0); /* no temporary file left */
    FILE *f = fopen(path, "r");
    char tail[64] = "";
    fseek(f, -16, SEEK_END);
    size_t k = fread(tail, 1, sizeof tail - 1, f);
    tail[k] = '\0';
    fclose(f);
    assert_non_null(strstr(tail, "</html>"));
    /* the date and the default title */
    char *html = page_of(r);
    assert_non_null(strstr(html, "1970-01-01 00:00 UTC"));
    assert_non_null(strstr(html, "<title>sidewind report: huang2023</title>"));
    free(html);
    sw_report_free(r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_options),
        cmocka_unit_test(test_results_are_the_solvers),
        cmocka_unit_test(test_differences_highlighted),
        cmocka_unit_test(test_studies),
        cmocka_unit_test(test_parts),
        cmocka_unit_test(test_render),
        cmocka_unit_test(test_plot_svg),
        cmocka_unit_test(test_against_the_paper),
        cmocka_unit_test(test_output),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
