/* Fault injection, SQLite's habit (its malloc and I/O error tests): every
 * allocation of the loaders, the evaluator and the writers is made to fail
 * in turn (base/alloc.c), and every step of the output layer that the
 * system can refuse (base/fsutil.c) fails in turn with ENOSPC, EACCES and
 * EIO.
 *
 * What each failure must give, checked at every one of them:
 *   - an allocation: SW_ERR_NOMEM with a message that says so, and nothing
 *     leaked (the sanitizer build of the suite runs this program with
 *     LeakSanitizer on: a leak on any failure path fails it at exit);
 *   - a write: SW_ERR_WRITE with the system's reason in the message
 *     ("No space left on device"), no temporary file left behind, and the
 *     outputs that were there before untouched (a file, or optimize's three
 *     files, replaced as a unit or not at all).
 * The counts of failures injected are printed for the note.  The loops are
 * exhaustive (every allocation, every step) except where said. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <limits.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <cmocka.h>

#include "base/internal.h"
#include "sidewind/sidewind.h"
#include "testutil.h"

static char SRC[2048], TMP[1024];
static long allocs_failed, io_failed;

static void path_of(char *out, size_t cap, const char *rel) { snprintf(out, cap, "%s/%s", SRC, rel); }

/* ---- allocation failures ---- */

/* Run `op` once counting its allocations, then once per allocation with
 * that one failing (and, for every `persist_step`-th, with it and every
 * later one failing).  An operation that recovers from a failed
 * allocation (a workspace it can do without) must then give the answer it
 * gives without the fault: `same_answer`, or NULL where no recovery is
 * allowed.  Returns the number of allocations. */
static int recovered;
static long alloc_loop(const char *what, int (*op)(void), long persist_step, int (*same_answer)(void))
{
    sw__fault_arm(LONG_MAX, 0);
    int rc = op();
    long total = sw__fault_count();
    sw__fault_arm(0, 0);
    if (rc != SW_OK) fail_msg("%s: fails without any fault: %s", what, sw_errmsg());
    for (int persist = 0; persist <= (persist_step > 0); persist++) {
        for (long n = 1; n <= total; n += persist ? persist_step : 1) {
            sw_errclear();
            sw__fault_arm(n, persist);
            rc = op();
            int fired = sw__fault_fired();
            sw__fault_arm(0, 0);
            if (!fired) {
                if (rc != SW_OK) fail_msg("%s: no allocation failed (n = %ld), yet: %s", what, n, sw_errmsg());
                continue;
            }
            allocs_failed++;
            if (rc == SW_OK && same_answer) {
                if (!same_answer())
                    fail_msg("%s: recovered from failed allocation %ld of %ld with another answer", what, n, total);
                recovered++;
                continue;
            }
            if (rc != SW_ERR_NOMEM)
                fail_msg("%s: allocation %ld of %ld failed%s, the call returned %s: %s", what, n, total,
                         persist ? " (and all after it)" : "", sw_status_str(rc), sw_errmsg());
            if (!strstr(sw_errmsg(), "memory"))
                fail_msg("%s: allocation %ld of %ld failed, the message does not say so: \"%s\"", what, n, total,
                         sw_errmsg());
        }
    }
    printf("  %-34s %5ld allocations, each failed in turn\n", what, total);
    return total;
}

static sw_design g_design;
static sw_terrain g_terrain;

static int op_design_load(void)
{
    char p[2200];
    sw_design d;
    path_of(p, sizeof p, "designs/huang2023.yaml");
    return sw_design_load(&d, p);
}

static int op_terrain_load(void)
{
    char p[2200];
    sw_terrain t;
    path_of(p, sizeof p, "designs/terrains/poppy-seeds-cp.yaml");
    return sw_terrain_load(&t, p);
}

static int op_problem_load(void)
{
    char p[2200];
    sw_problem s;
    path_of(p, sizeof p, "designs/study-robust.yaml");
    return sw_problem_load(&s, p);
}

static int op_cases_load(void)
{
    char p[2200];
    sw_problem s;
    sw_study_cases c;
    path_of(p, sizeof p, "designs/study-paper-experiments.yaml");
    int rc = sw_study_load_cases(&s, &c, p);
    if (!rc) sw_study_cases_clear(&c);
    return rc;
}

static int op_experiments_load(void)
{
    char p[2200];
    sw_experiments e;
    path_of(p, sizeof p, "designs/experiments-synthetic.csv");
    int rc = sw_experiments_load(&e, p);
    if (!rc) sw_experiments_free(&e);
    return rc;
}

static char g_stl[1200]; /* a binary STL of the test's own (setup) */
static int op_mesh_load(void)
{
    const char *p = g_stl;
    sw_mesh m;
    int rc = sw_mesh_load_stl(&m, p, 1e-3);
    if (!rc) sw_mesh_free(&m);
    return rc;
}

/* the steady state: without a workspace for the analytic Jacobian the
 * solver takes finite differences, and must land on the same state: to
 * its own tolerance, 1e-9 (measured: 1e-15, Newton converges to the same
 * iterate) */
static double g_speed, g_speed_ref = NAN;
static int op_steady(void)
{
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    o.n_phi = 48;
    o.n_psi = 8;
    sw_steady_result r;
    int rc = sw_steady_solve(&r, &g_design, &g_terrain, &o);
    g_speed = r.speed;
    if (isnan(g_speed_ref) && !rc) g_speed_ref = r.speed;
    return rc;
}
static int same_value(double got, double ref) { return fabs(got - ref) <= 1e-9 * fabs(ref); }
static int same_speed(void) { return same_value(g_speed, g_speed_ref); }

static int op_cycle_force(void)
{
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    sw_cycle_force f;
    return sw_cycle_force_eval(&f, &g_design, &g_terrain, &o, 0.01, 0.0, 0.01);
}

static double g_obj, g_obj_ref = NAN;
static int op_problem_evaluate(void)
{
    char p[2200];
    sw_problem s;
    path_of(p, sizeof p, "designs/study-paper-robot.yaml");
    int rc = sw_problem_load(&s, p);
    if (rc) return rc;
    s.model.n_phi = 48;
    s.model.n_psi = 8;
    double x[SW_OPT_MAX_VARS];
    for (int i = 0; i < s.n_vars; i++) x[i] = 0.5 * (s.vars[i].lower + s.vars[i].upper);
    sw_opt_record rec;
    rc = sw_problem_evaluate(&rec, &s, x);
    g_obj = rec.objective;
    if (isnan(g_obj_ref) && !rc) g_obj_ref = rec.objective;
    return rc;
}
static int same_objective(void) { return same_value(g_obj, g_obj_ref); }

static int op_margins(void)
{
    sw_parts_margin m[64];
    size_t n;
    int failed;
    return sw_parts_margins(&g_design, m, 64, &n, &failed);
}

/* writers: a part mesh, optimize's files, a study's database */
static int op_mesh_write(void);
static int op_opt_write(void);
static int op_study(void);
static int same_case(void);

static void test_allocations(void **state)
{
    (void)state;
    printf("allocation failures:\n");
    alloc_loop("design file", op_design_load, 7, NULL);
    alloc_loop("terrain file", op_terrain_load, 0, NULL);
    alloc_loop("study file", op_problem_load, 5, NULL);
    alloc_loop("study file with its cases", op_cases_load, 5, NULL);
    alloc_loop("experiments file", op_experiments_load, 5, NULL);
    alloc_loop("binary STL", op_mesh_load, 0, NULL);
    alloc_loop("cycle force", op_cycle_force, 0, NULL);
    alloc_loop("steady state", op_steady, 3, same_speed);
    alloc_loop("study evaluation of one design", op_problem_evaluate, 3, same_objective);
    alloc_loop("buildability margins", op_margins, 0, NULL);
    alloc_loop("part mesh write (binary STL)", op_mesh_write, 0, NULL);
    alloc_loop("optimize's output files", op_opt_write, 0, NULL);
    alloc_loop("study of one case (database)", op_study, 4, same_case);
}

/* ---- write failures ---- */

/* The folder's files (names and bytes), sorted by name, as one buffer
 * (binary: compared with same()). */
typedef struct snap {
    char *buf;
    size_t len;
} snap;
static int same_files(snap a, snap b) { return a.len == b.len && !memcmp(a.buf, b.buf, a.len); }

static snap snapshot(const char *dir)
{
    char *buf = NULL;
    size_t len = 0;
    FILE *f = open_memstream(&buf, &len);
    struct dirent **names;
    int n = scandir(dir, &names, NULL, alphasort);
    for (int i = 0; i < n; i++) {
        if (names[i]->d_name[0] != '.' || strstr(names[i]->d_name, ".tmp-")) {
            char p[2400], *data = NULL;
            size_t dl = 0;
            int e;
            snprintf(p, sizeof p, "%s/%s", dir, names[i]->d_name);
            fprintf(f, "== %s\n", names[i]->d_name);
            if (sw__read_whole(p, 64u << 20, &data, &dl, &e) == 0) fwrite(data, 1, dl, f);
            free(data);
        }
        free(names[i]);
    }
    free(names);
    fclose(f);
    return (snap){buf, len};
}

typedef struct io_case {
    const char *what;
    int (*old_op)(void); /* writes the outputs that must survive a failure */
    int (*new_op)(void); /* writes other outputs in their place */
    const char *dir;     /* where they are */
    long step;           /* every step-th step of the new write fails (1: all) */
    int enospc_only;     /* 1: ENOSPC alone (an export takes a second: the other
                          * writers cover EACCES and EIO on the same code) */
    long tail;           /* with step > 1: and each of the last tail steps */
} io_case;

static void io_loop(const io_case *c)
{
    static const int errs[] = {ENOSPC, EACCES, EIO};
    if (c->old_op() != SW_OK) fail_msg("%s: the first write fails without a fault: %s", c->what, sw_errmsg());
    snap before = snapshot(c->dir);
    sw__fault_io(LONG_MAX, 0);
    int rc = c->new_op();
    long total = sw__fault_io_count();
    sw__fault_io(0, 0);
    if (rc != SW_OK) fail_msg("%s: the second write fails without a fault: %s", c->what, sw_errmsg());
    snap after = snapshot(c->dir);
    if (same_files(before, after)) fail_msg("%s: the two writes give the same files: the test proves nothing", c->what);
    free(after.buf);
    free(before.buf);
    if (c->old_op() != SW_OK) fail_msg("%s: rewriting the first outputs fails: %s", c->what, sw_errmsg());
    before = snapshot(c->dir); /* as rewritten (a report holds its timings) */
    long injected = 0;
    for (size_t k = 0; k < (c->enospc_only ? 1 : sizeof errs / sizeof *errs); k++) {
        /* sampled: every step-th, and each of the last `tail` (the
         * publishing: a link and a rename per file) */
        const long t = total - c->tail;
        for (long n = 1; n <= total; n = (c->step <= 1 || n + 1 >= t) ? n + 1 : n + c->step < t ? n + c->step : t) {
            sw_errclear();
            sw__fault_io(n, errs[k]);
            rc = c->new_op();
            int fired = sw__fault_io_fired();
            sw__fault_io(0, 0);
            if (!fired) fail_msg("%s: step %ld of %ld was not reached", c->what, n, total);
            injected++;
            if (rc != SW_ERR_WRITE)
                fail_msg("%s: step %ld of %ld failed with %s, the call returned %s: %s", c->what, n, total,
                         strerror(errs[k]), sw_status_str(rc), sw_errmsg());
            if (!strstr(sw_errmsg(), strerror(errs[k])))
                fail_msg("%s: step %ld of %ld failed with %s, the message does not say so: \"%s\"", c->what, n,
                         total, strerror(errs[k]), sw_errmsg());
            after = snapshot(c->dir);
            if (!same_files(before, after))
                fail_msg("%s: step %ld of %ld failed with %s, and the folder changed (a partial output, or a "
                         "temporary file left)", c->what, n, total, strerror(errs[k]));
            free(after.buf);
        }
    }
    free(before.buf);
    io_failed += injected;
    printf("  %-44s %5ld steps, %ld failures injected (%s)\n", c->what, total, injected,
           c->enospc_only ? "ENOSPC" : "ENOSPC, EACCES, EIO");
}

/* a tetrahedron, and a tetrahedron twice its size */
static sw_part_mesh tet(double s)
{
    static double xyz[2][12];
    static uint32_t tri[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    double *v = xyz[s > 1.5];
    double c[12] = {0, 0, 0, 10, 0, 0, 0, 10, 0, 0, 0, 10};
    for (int i = 0; i < 12; i++) v[i] = c[i] * s;
    return (sw_part_mesh){.n_vert = 4, .n_tri = 4, .xyz_mm = v, .tri = tri};
}

static char g_dir[1200], g_file[1400];
static sw_part_format g_format;

static int mesh_write(double s)
{
    sw_part_mesh m = tet(s);
    return sw_part_mesh_write(&m, g_file, g_format);
}
static int mesh_old(void) { return mesh_write(1.0); }
static int mesh_new(void) { return mesh_write(2.0); }

static sw_problem g_study;
static sw_opt_result *g_res_a, *g_res_b;

static int opt_old(void) { return sw_opt_write(g_res_a, &g_study, g_dir); }
static int opt_new(void) { return sw_opt_write(g_res_b, &g_study, g_dir); }

static int report_write(const char *title)
{
    sw_report *r = NULL;
    int rc = sw_report_create(&r);
    if (!rc) rc = sw_report_add_design(r, &g_design, "huang2023.yaml");
    if (!rc) rc = sw_report_add_terrain(r, &g_terrain);
    sw_report_options o = SW_REPORT_OPTIONS_INIT;
    o.model.n_phi = 32;
    o.model.n_psi = 8;
    o.slope_step_deg = 10;
    o.rps_step = 1;
    o.renders = 0;
    o.validation = 0;
    o.date = 0;
    o.title = title;
    o.threads = 1;
    if (!rc) rc = sw_report_compute(r, &o);
    if (!rc) rc = sw_report_save(r, g_file);
    sw_report_free(r);
    return rc;
}
static int report_old(void) { return report_write("first"); }
static int report_new(void) { return report_write("second"); }

/* an export's folder: replaced as a unit (two designs: other parts) */
static int export_design(double coils)
{
    sw_design d = g_design;
    int st = sw_design_set(&d, "rod.coils", coils);
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.tolerance_mm = 0.2; /* the files' number and path, not their detail, matter here */
    o.angle_deg = 20;
    static sw_export_result r;
    return st ? st : sw_parts_export(&r, &d, g_dir, &o);
}
static int export_old(void) { return export_design(2); }
static int export_new(void) { return export_design(3); }

static sw_study_db *g_db;
static int csv_old(void) { return sw_study_db_export_csv(g_db, g_file, 0); }
static int csv_new(void) { return sw_study_db_export_csv(g_db, g_file, 1); }

static int study_db(const char *name)
{
    char p[2200], study[1400];
    path_of(p, sizeof p, "designs/huang2023.yaml");
    snprintf(study, sizeof study, "%s/study.yaml", TMP);
    FILE *f = fopen(study, "w");
    if (!f) return SW_ERR_IO;
    fprintf(f, "name: %s\ndesign: %s\nterrains: [glass-beads-1mm]\nobjective: maximize speed\n"
               "variables:\n  motor.speed_rps: {min: 0.5, max: 3}\n"
               "model: {n_phi: 32, n_psi: 8}\ncases:\n  - list: [{motor.speed_rps: 1}]\n",
            name, p);
    fclose(f);
    long done;
    return sw_study_run_file(&done, study, g_file, 0, 1);
}
static int db_old(void) { return study_db("first"); }

static int op_mesh_write(void)
{
    snprintf(g_file, sizeof g_file, "%s/alloc.stl", TMP);
    g_format = SW_FORMAT_STLB;
    return mesh_new();
}

static int op_opt_write(void)
{
    snprintf(g_dir, sizeof g_dir, "%s/alloc-opt", TMP);
    return sw_opt_write(g_res_a, &g_study, g_dir);
}

/* the study's case as stored, read back (the reader's allocations fail in
 * turn too): its speed (the steady state recovers from a failed Jacobian
 * workspace, see op_steady) */
static double g_case, g_case_ref = NAN;
static int op_study(void)
{
    snprintf(g_file, sizeof g_file, "%s/alloc.db", TMP);
    unlink(g_file);
    int rc = study_db("alloc");
    if (rc) return rc;
    sw_study_db *db;
    if ((rc = sw_study_db_open(&db, g_file))) return rc;
    rc = sw_study_db_value(&g_case, NULL, 0, db, 0, 0, "speed_mm_s");
    sw_study_db_free(db);
    if (isnan(g_case_ref) && !rc) g_case_ref = g_case;
    return rc;
}
static int same_case(void) { return same_value(g_case, g_case_ref); }

static void test_writes(void **state)
{
    (void)state;
    printf("write failures:\n");
    static const struct {
        sw_part_format f;
        const char *name, *what;
    } formats[] = {{SW_FORMAT_STLB, "part.stl", "part mesh, binary STL"},
                   {SW_FORMAT_3MF, "part.3mf", "part mesh, 3MF"},
                   {SW_FORMAT_OBJ, "part.obj", "part mesh, OBJ (assimp)"}};
    for (size_t i = 0; i < 3; i++) {
        snprintf(g_dir, sizeof g_dir, "%s/mesh%zu", TMP, i);
        assert_int_equal(sw__mkdir_p(g_dir), 0);
        snprintf(g_file, sizeof g_file, "%s/%s", g_dir, formats[i].name);
        g_format = formats[i].f;
        io_case c = {formats[i].what, mesh_old, mesh_new, g_dir, 1, 0, 0};
        io_loop(&c);
    }

    /* optimize's three files, replaced together */
    snprintf(g_dir, sizeof g_dir, "%s/opt", TMP);
    io_case oc = {"optimize's best, history, summary", opt_old, opt_new, g_dir, 1, 0, 0};
    io_loop(&oc);

    snprintf(g_dir, sizeof g_dir, "%s/report", TMP);
    assert_int_equal(sw__mkdir_p(g_dir), 0);
    snprintf(g_file, sizeof g_file, "%s/report.html", g_dir);
    io_case rc = {"report (HTML)", report_old, report_new, g_dir, 1, 0, 0};
    io_loop(&rc);

    /* sampled, as each failure is a whole export (2 s under ASan; 28 took
     * 217 s of the sanitizer stage): 6 steps of the parts' writes and the
     * manifest's last 6, its write and the publishing's end.  The
     * publishing itself (a link and a rename per file, undone on a
     * failure) is the same set of outputs as optimize's files, failed at
     * every step above */
    snprintf(g_dir, sizeof g_dir, "%s/export", TMP);
    sw__fault_io(LONG_MAX, 0);
    assert_int_equal(export_new(), SW_OK);
    long steps = sw__fault_io_count();
    sw__fault_io(0, 0);
    io_case ec = {"export's folder (parts, settings, manifest)", export_old, export_new, g_dir, steps / 6 + 1, 1, 6};
    io_loop(&ec);

    snprintf(g_dir, sizeof g_dir, "%s/db", TMP);
    assert_int_equal(sw__mkdir_p(g_dir), 0);
    snprintf(g_file, sizeof g_file, "%s/study.db", g_dir);
    assert_int_equal(db_old(), 0);
    assert_int_equal(sw_study_db_open(&g_db, g_file), 0);
    snprintf(g_file, sizeof g_file, "%s/cases.csv", g_dir);
    io_case cc = {"study export --csv", csv_old, csv_new, g_dir, 1, 0, 0};
    io_loop(&cc);
    sw_study_db_free(g_db);
    printf("%ld write failures injected\n", io_failed);
}

static int setup(void **state)
{
    (void)state;
    const char *s = getenv("SW_SOURCE_DIR");
    snprintf(SRC, sizeof SRC, "%s", s ? s : ".");
    if (sw_test_mkdtemp(TMP, sizeof TMP, "faults")) return -1;
    char p[2200];
    path_of(p, sizeof p, "designs/huang2023.yaml");
    if (sw_design_load(&g_design, p)) return -1;
    if (sw_terrain_preset(&g_terrain, "glass-beads-1mm")) return -1;
    snprintf(g_stl, sizeof g_stl, "%s/tet.stl", TMP);
    sw_part_mesh t = tet(1.0);
    if (sw_part_mesh_write(&t, g_stl, SW_FORMAT_STLB)) return -1;
    /* two short optimizations: two different outputs to write */
    path_of(p, sizeof p, "designs/study-paper-robot.yaml");
    if (sw_problem_load(&g_study, p)) return -1;
    g_study.model.n_phi = 32;
    g_study.model.n_psi = 8;
    g_study.max_evaluations = 6;
    g_study.threads = 1;
    if (sw_optimize(&g_res_a, &g_study, NULL, NULL)) return -1;
    g_study.max_evaluations = 9;
    return sw_optimize(&g_res_b, &g_study, NULL, NULL);
}

static int teardown(void **state)
{
    (void)state;
    printf("%ld allocation failures (%d recovered from with the same answer) and %ld write failures injected in all\n",
           allocs_failed, recovered, io_failed);
    sw_opt_result_free(g_res_a);
    sw_opt_result_free(g_res_b);
    sw_test_rm_rf(TMP);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_allocations),
        cmocka_unit_test(test_writes),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}
