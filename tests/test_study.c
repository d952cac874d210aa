/* Unit tests of design studies (issue 6): plans, the database, resume,
 * shards and merge, refusals.  Values are checked against independent
 * computations: a direct sw_steady_solve() of the same design, the
 * optimizer's own history, the closed-form grid points and the defining
 * property of a Latin hypercube. */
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

/* |a - b| <= tol, with the numbers in the message */
#define assert_near(a, b, tol)                                                                  \
    do {                                                                                        \
        double a_ = (a), b_ = (b), t_ = (tol);                                                  \
        if (!(fabs(a_ - b_) <= t_)) fail_msg("%s = %.17g, want %.17g (tol %g)", #a, a_, b_, t_); \
    } while (0)

static char tmpdir[64];

static int setup_dir(void **state)
{
    (void)state;
    snprintf(tmpdir, sizeof tmpdir, "/tmp/test_study.XXXXXX");
    return mkdtemp(tmpdir) ? 0 : -1;
}

static int remove_dir(void **state)
{
    (void)state;
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", tmpdir);
    return system(cmd) == 0 ? 0 : -1;
}

static const char *tmp(const char *name)
{
    static char buf[4][256];
    static int i;
    i = (i + 1) % 4;
    snprintf(buf[i], sizeof buf[i], "%s/%s", tmpdir, name);
    return buf[i];
}

static const char *src_path(const char *rel)
{
    static char buf[1024];
    const char *root = getenv("SW_SOURCE_DIR");
    snprintf(buf, sizeof buf, "%s/%s", root ? root : "..", rel);
    return buf;
}

/* A study of the paper's robot over slope 20-30 deg x motor 1-2 rev/s. */
static sw_problem *small_study(void)
{
    sw_problem *s = malloc(sizeof *s);
    assert_non_null(s);
    sw_problem_init(s);
    assert_int_equal(sw_problem_add_range(s, "anchor.slope_deg", 20, 30), SW_OK);
    assert_int_equal(sw_problem_add_range(s, "motor.speed_rps", 1, 2), SW_OK);
    return s;
}

static sw_study_plan *grid_plan(const sw_problem *s, int a, int b)
{
    sw_study_cases c;
    sw_study_cases_init(&c);
    int pts[SW_OPT_MAX_VARS] = {a, b};
    assert_int_equal(sw_study_cases_add_grid(&c, s, pts), SW_OK);
    sw_study_plan *p = NULL;
    assert_int_equal(sw_study_plan_make(&p, s, &c), SW_OK);
    sw_study_cases_clear(&c);
    return p;
}

/* ---- plans ------------------------------------------------------------------- */

/* The shipped study: the same plan twice (bit for bit, same hash); its
 * optimize cases are exactly the history of a direct sw_optimize() run. */
static void test_plan_deterministic(void **state)
{
    (void)state;
    sw_problem *s = malloc(sizeof *s);
    sw_study_cases c;
    assert_non_null(s);
    int st = sw_study_load_cases(s, &c, src_path("designs/study-paper-grid.yaml"));
    if (st) fail_msg("%s", sw_errmsg());
    assert_int_equal(c.n, 4);
    sw_study_plan *p1 = NULL, *p2 = NULL;
    assert_int_equal(sw_study_plan_make(&p1, s, &c), SW_OK);
    assert_int_equal(sw_study_plan_make(&p2, s, &c), SW_OK);
    assert_int_equal(p1->n_cases, p2->n_cases);
    assert_true(p1->hash == p2->hash);
    assert_memory_equal(p1->cases, p2->cases, (size_t)p1->n_cases * sizeof *p1->cases);
    sw_opt_result *r = NULL;
    assert_int_equal(sw_optimize(&r, s, NULL, NULL), SW_OK);
    long n_opt = 0;
    for (long i = 0; i < p1->n_cases; i++) {
        const sw_study_case *k = &p1->cases[i];
        assert_int_equal(k->id, i);
        if (k->kind != SW_GEN_OPTIMIZE) continue;
        assert_true((size_t)k->row < r->n_history);
        assert_memory_equal(k->x, r->history[k->row].x, 2 * sizeof(double));
        n_opt++;
    }
    assert_int_equal((size_t)n_opt, r->n_history);
    assert_int_equal(p1->n_cases, 21 * 21 + 200 + 2 + n_opt);
    /* the hash follows what the results depend on */
    sw_problem s2 = *s;
    s2.model.n_phi = 64;
    sw_study_plan *p3 = NULL;
    assert_int_equal(sw_study_plan_make(&p3, &s2, &c), SW_OK);
    assert_true(p3->hash != p1->hash);
    sw_opt_result_free(r);
    sw_study_plan_free(p1);
    sw_study_plan_free(p2);
    sw_study_plan_free(p3);
    sw_study_cases_clear(&c);
    free(s);
}

/* Grid: the closed-form points lower + k (upper - lower) / (N - 1), ends
 * exact, discrete variables take every value, the last variable fastest. */
static void test_grid_points(void **state)
{
    (void)state;
    sw_problem *s = small_study();
    double coils[] = {1, 2, 3};
    assert_int_equal(sw_problem_add_set(s, "rod.coils", 3, coils), SW_OK);
    sw_study_cases c;
    sw_study_cases_init(&c);
    int pts[SW_OPT_MAX_VARS] = {5, 2, 0};
    assert_int_equal(sw_study_cases_add_grid(&c, s, pts), SW_OK);
    sw_study_plan *p = NULL;
    assert_int_equal(sw_study_plan_make(&p, s, &c), SW_OK);
    assert_int_equal(p->n_cases, 5 * 2 * 3);
    for (long i = 0; i < p->n_cases; i++) {
        long a = i / 6, b = (i / 3) % 2, k = i % 3;
        assert_near(p->cases[i].x[0], 20 + 10 * (double)a / 4, 1e-12);
        assert_true(p->cases[i].x[1] == (b ? 2.0 : 1.0));
        assert_true(p->cases[i].x[2] == coils[k]);
    }
    assert_true(p->cases[p->n_cases - 1].x[0] == 30.0);
    sw_study_plan_free(p);
    sw_study_cases_clear(&c);
    free(s);
}

/* Latin hypercube: each of the n strata of each continuous variable holds
 * exactly one case; a discrete variable's values are used floor or ceil of
 * n / (number of values) times. */
static void test_lhs_strata(void **state)
{
    (void)state;
    sw_problem *s = small_study();
    double coils[] = {1, 2, 3};
    assert_int_equal(sw_problem_add_set(s, "rod.coils", 3, coils), SW_OK);
    sw_study_cases c;
    sw_study_cases_init(&c);
    const long n = 37;
    assert_int_equal(sw_study_cases_add_lhs(&c, n, 5), SW_OK);
    sw_study_plan *p = NULL;
    assert_int_equal(sw_study_plan_make(&p, s, &c), SW_OK);
    assert_int_equal(p->n_cases, n);
    int seen[2][37] = {{0}}, count[3] = {0};
    for (long i = 0; i < n; i++) {
        for (int v = 0; v < 2; v++) {
            double lo = s->vars[v].lower, hi = s->vars[v].upper;
            int k = (int)((p->cases[i].x[v] - lo) / (hi - lo) * (double)n);
            assert_true(k >= 0 && k < n);
            seen[v][k]++;
        }
        count[(int)p->cases[i].x[2] - 1]++;
    }
    for (int v = 0; v < 2; v++)
        for (long k = 0; k < n; k++) assert_int_equal(seen[v][k], 1);
    for (int j = 0; j < 3; j++) assert_true(count[j] == 12 || count[j] == 13);
    sw_study_plan_free(p);
    sw_study_cases_clear(&c);
    free(s);
}

/* ---- running and reading -------------------------------------------------------- */

/* Two terrains with weights 1 and 3: each stored value equals a direct
 * sw_steady_solve() of the same design (the same bits), and the case
 * objective is the weighted mean speed (stuck: 0). */
static void test_run_values(void **state)
{
    (void)state;
    sw_problem *s = small_study();
    s->n_terrains = 2;
    assert_int_equal(sw_terrain_preset(&s->terrains[1], "poppy-seeds-cp"), SW_OK);
    s->weights[0] = 1;
    s->weights[1] = 3;
    sw_study_plan *p = grid_plan(s, 3, 3);
    sw_study_run_options o = SW_STUDY_RUN_OPTIONS_INIT;
    o.jobs = 2;
    sw_study_run_info info;
    const char *path = tmp("values.db");
    assert_int_equal(sw_study_run(&info, s, p, path, &o), SW_OK);
    assert_int_equal(info.done, 9);
    assert_int_equal(info.stopped, 0);
    sw_study_db *db = NULL;
    assert_int_equal(sw_study_db_open(&db, path), SW_OK);
    assert_int_equal(sw_study_db_case_count(db), 9);
    assert_int_equal(sw_study_db_result_count(db), 18);
    assert_string_equal(sw_study_db_terrain_name(db, 1), "poppy-seeds-cp");
    assert_near(sw_study_db_terrain_weight(db, 1), 0.75, 1e-15);
    int moving = 0;
    for (long i = 0; i < 9; i++) {
        sw_design d = s->base;
        assert_int_equal(sw_design_set(&d, "anchor.slope_deg", p->cases[i].x[0]), SW_OK);
        assert_int_equal(sw_design_set(&d, "motor.speed_rps", p->cases[i].x[1]), SW_OK);
        double mean = 0;
        for (int k = 0; k < 2; k++) {
            sw_steady_result r;
            assert_int_equal(sw_steady_solve(&r, &d, &s->terrains[k], &s->model), SW_OK);
            double v, sink;
            char status[32];
            assert_int_equal(sw_study_db_value(&v, status, sizeof status, db, i, k, "speed_mm_s"), SW_OK);
            assert_int_equal(sw_study_db_value(&sink, NULL, 0, db, i, k, "sinkage_mm"), SW_OK);
            assert_true(v == r.speed * 1e3); /* the same computation: bit-identical */
            assert_true(sink == r.sinkage * 1e3);
            /* the roll and yaw moments, in N m and in m g R (R the shell radius) */
            double mgr = d.mass * 9.80665 * 0.5 * d.shell_diameter;
            const char *mcol[4] = {"roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"};
            double mwant[4] = {r.roll_moment, r.roll_moment / mgr, r.yaw_moment, r.yaw_moment / mgr};
            for (int m = 0; m < 4; m++) {
                double got;
                assert_int_equal(sw_study_db_value(&got, NULL, 0, db, i, k, mcol[m]), SW_OK);
                assert_memory_equal(&got, &mwant[m], sizeof got); /* bit for bit; NaN too */
            }
            if (!r.stuck) assert_true(isfinite(r.roll_moment) && isfinite(r.yaw_moment));
            assert_string_equal(status, r.stuck ? "stuck" : "ok");
            moving += !r.stuck;
            mean += s->weights[k] / 4 * (r.stuck ? 0 : r.speed * 1e3);
        }
        double obj;
        assert_int_equal(sw_study_db_case(&obj, NULL, NULL, 0, NULL, db, i), SW_OK);
        assert_near(obj, mean, 1e-12 * (1 + fabs(mean)));
        double x;
        assert_int_equal(sw_study_db_value(&x, NULL, 0, db, i, 0, "anchor.slope_deg"), SW_OK);
        assert_true(x == p->cases[i].x[0]);
    }
    assert_true(moving > 0); /* the grid covers moving cases, not only stuck ones */
    double v;
    assert_int_equal(sw_study_db_value(&v, NULL, 0, db, 0, 0, "no_such_column"), SW_ERR_INVALID);
    assert_int_equal(sw_study_db_value(&v, NULL, 0, db, 9, 0, "speed_mm_s"), SW_ERR_INVALID);
    sw_study_summary sum;
    assert_int_equal(sw_study_db_summary(&sum, db), SW_OK);
    long total = 0;
    for (int k = 0; k < 2; k++)
        for (int j = 0; j < SW_CASE_NSTATUS; j++) total += sum.count[k][j];
    assert_int_equal(total, 18);
    sw_study_db_free(db);
    /* an existing database is never overwritten without resume */
    assert_int_equal(sw_study_run(&info, s, p, path, &o), SW_ERR_INVALID);
    sw_study_plan_free(p);
    free(s);
}

/* Failures are data: an out-of-range value and a helix that does not fit
 * the shells are stored as invalid with the reason; the study goes on. */
static void test_failed_cases(void **state)
{
    (void)state;
    sw_problem *s = small_study();
    assert_int_equal(sw_problem_add_range(s, "rod.helix_angle_deg", 30, 85), SW_OK);
    double rows[] = {95, 1.5, 60, /* slope out of range */
                     22.5, 1.5, 30, /* amplitude 350 cos30 / 4 pi = 24 mm: the helix does not fit 35 mm shells */
                     22.5, 1.5, 60}; /* fine */
    sw_study_cases c;
    sw_study_cases_init(&c);
    assert_int_equal(sw_study_cases_add_rows(&c, s, 3, rows), SW_OK);
    sw_study_plan *p = NULL;
    assert_int_equal(sw_study_plan_make(&p, s, &c), SW_OK);
    sw_study_run_info info;
    const char *path = tmp("failed.db");
    assert_int_equal(sw_study_run(&info, s, p, path, NULL), SW_OK);
    assert_int_equal(info.done, 3);
    assert_int_equal(info.failed, 2);
    sw_study_db *db = NULL;
    assert_int_equal(sw_study_db_open(&db, path), SW_OK);
    char st[32];
    double v;
    assert_int_equal(sw_study_db_value(&v, st, sizeof st, db, 0, 0, "speed_mm_s"), SW_OK);
    assert_string_equal(st, "invalid");
    assert_true(isnan(v));
    assert_int_equal(sw_study_db_value(&v, st, sizeof st, db, 1, 0, "speed_mm_s"), SW_OK);
    assert_string_equal(st, "invalid");
    /* no made-up moments for a failed case: NULL, read as NaN */
    const char *mcol[4] = {"roll_moment_Nm", "roll_moment_mgR", "yaw_moment_Nm", "yaw_moment_mgR"};
    for (int m = 0; m < 4; m++)
        for (long i = 0; i < 2; i++) {
            assert_int_equal(sw_study_db_value(&v, st, sizeof st, db, i, 0, mcol[m]), SW_OK);
            assert_string_equal(st, "invalid");
            assert_true(isnan(v));
        }
    assert_int_equal(sw_study_db_value(&v, st, sizeof st, db, 2, 0, "speed_mm_s"), SW_OK);
    assert_string_equal(st, "ok");
    assert_true(v > 0);
    sw_study_db_free(db);
    sw_case_status cs[SW_OPT_MAX_TERRAINS];
    sw_steady_result r[SW_OPT_MAX_TERRAINS];
    char msg[512];
    sw_study_case_eval(cs, r, msg, sizeof msg, s, rows + 3);
    assert_int_equal(cs[0], SW_CASE_INVALID);
    assert_non_null(strstr(msg, "helix"));
    sw_study_plan_free(p);
    sw_study_cases_clear(&c);
    free(s);
}

static int stop_after(const sw_study_progress *p, void *payload)
{
    return p->ran >= *(const long *)payload;
}

static void assert_same_content(const char *a, const char *b)
{
    sw_study_db *da = NULL, *dbb = NULL;
    assert_int_equal(sw_study_db_open(&da, a), SW_OK);
    assert_int_equal(sw_study_db_open(&dbb, b), SW_OK);
    long n = sw_study_db_case_count(da);
    assert_int_equal(n, sw_study_db_case_count(dbb));
    assert_int_equal(sw_study_db_result_count(da), sw_study_db_result_count(dbb));
    for (long i = 0; i < n; i++)
        for (int j = 0; sw_study_result_column(j); j++) {
            const char *col = sw_study_result_column(j);
            if (!strcmp(col, "elapsed_s")) continue; /* timing, not content */
            double x, y;
            char sx[32], sy[32];
            assert_int_equal(sw_study_db_value(&x, sx, sizeof sx, da, i, 0, col), SW_OK);
            assert_int_equal(sw_study_db_value(&y, sy, sizeof sy, dbb, i, 0, col), SW_OK);
            assert_string_equal(sx, sy);
            assert_true((isnan(x) && isnan(y)) || x == y);
        }
    sw_study_db_free(da);
    sw_study_db_free(dbb);
}

/* Stopped by the progress callback, then resumed: the same content as a
 * straight run; resuming a finished study runs nothing. */
static void test_stop_resume(void **state)
{
    (void)state;
    sw_problem *s = small_study();
    sw_study_plan *p = grid_plan(s, 5, 4);
    sw_study_run_info info;
    sw_study_run_options o = SW_STUDY_RUN_OPTIONS_INIT;
    assert_int_equal(sw_study_run(&info, s, p, tmp("straight.db"), &o), SW_OK);
    long limit = 5;
    o.jobs = 2;
    o.progress = stop_after;
    o.payload = &limit;
    assert_int_equal(sw_study_run(&info, s, p, tmp("stopped.db"), &o), SW_OK);
    assert_int_equal(info.stopped, 1);
    assert_true(info.done >= 5 && info.done < 20);
    long first = info.done;
    o.progress = NULL;
    o.resume = 1;
    assert_int_equal(sw_study_run(&info, s, p, tmp("stopped.db"), &o), SW_OK);
    assert_int_equal(info.before, first);
    assert_int_equal(info.ran, 20 - first);
    assert_int_equal(info.stopped, 0);
    assert_same_content(tmp("straight.db"), tmp("stopped.db"));
    assert_int_equal(sw_study_run(&info, s, p, tmp("stopped.db"), &o), SW_OK);
    assert_int_equal(info.ran, 0);
    sw_study_plan_free(p);
    free(s);
}

/* Three shards merged == one process; overlapping or foreign shards refused. */
static void test_shards_merge(void **state)
{
    (void)state;
    sw_problem *s = small_study();
    sw_study_plan *p = grid_plan(s, 4, 4);
    sw_study_run_info info;
    sw_study_run_options o = SW_STUDY_RUN_OPTIONS_INIT;
    assert_int_equal(sw_study_run(&info, s, p, tmp("one.db"), &o), SW_OK);
    const char *names[3] = {"sh0.db", "sh1.db", "sh2.db"};
    char paths[3][256];
    const char *pp[3];
    long sum = 0;
    for (int k = 0; k < 3; k++) {
        snprintf(paths[k], sizeof paths[k], "%s", tmp(names[k]));
        pp[k] = paths[k];
        o.shard = k;
        o.n_shards = 3;
        assert_int_equal(sw_study_run(&info, s, p, paths[k], &o), SW_OK);
        assert_int_equal(info.total, k == 0 ? 6 : 5); /* 16 cases, id % 3 */
        sum += info.done;
    }
    assert_int_equal(sum, 16);
    assert_int_equal(sw_study_merge(tmp("merged.db"), 3, pp), SW_OK);
    assert_same_content(tmp("one.db"), tmp("merged.db"));
    const char *twice[2] = {pp[0], pp[0]};
    assert_int_equal(sw_study_merge(tmp("bad.db"), 2, twice), SW_ERR_PARSE);
    /* resuming a shard as another shard is refused */
    o.shard = 1;
    o.resume = 1;
    assert_int_equal(sw_study_run(&info, s, p, pp[0], &o), SW_ERR_PARSE);
    sw_study_plan_free(p);
    free(s);
}

/* ---- refusals ---------------------------------------------------------------------- */

static void test_refused(void **state)
{
    (void)state;
    FILE *f = fopen(tmp("junk.db"), "wb");
    assert_non_null(f);
    for (int i = 0; i < 4096; i++) fputc((i * 7919) & 0xff, f);
    fclose(f);
    sw_study_db *db = NULL;
    assert_int_equal(sw_study_db_open(&db, tmp("junk.db")), SW_ERR_PARSE);
    assert_null(db);
    assert_non_null(strstr(sw_errmsg(), "not a sidewind study database"));
    assert_true(sw_status_is_input_error(SW_ERR_PARSE));
    assert_int_equal(sw_study_db_open(&db, tmp("missing.db")), SW_ERR_IO);
    /* a study database of another plan is not resumed */
    sw_problem *s = small_study();
    sw_study_plan *p = grid_plan(s, 2, 2), *q = grid_plan(s, 3, 2);
    sw_study_run_info info;
    sw_study_run_options o = SW_STUDY_RUN_OPTIONS_INIT;
    assert_int_equal(sw_study_run(&info, s, p, tmp("p.db"), &o), SW_OK);
    o.resume = 1;
    assert_int_equal(sw_study_run(&info, s, q, tmp("p.db"), &o), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "the study file changed"));
    sw_study_plan_free(p);
    sw_study_plan_free(q);
    free(s);
}

/* One writer a database (issue 19, finding 7): two fresh studies on one
 * new database both passed the "exists" check, and one computed the whole
 * study into a deleted inode.  Here the second run starts from inside the
 * first's progress callback, while the first holds the database: it is
 * refused at once, naming this process, and the first finishes whole. */
typedef struct second_run {
    sw_problem *s;
    sw_study_plan *p;
    const char *path;
    int tried, status, resume_status;
    char msg[512];
} second_run;

static int start_second(const sw_study_progress *pr, void *payload)
{
    (void)pr;
    second_run *r = payload;
    if (r->tried++) return 0;
    sw_study_run_info info;
    sw_study_run_options o = SW_STUDY_RUN_OPTIONS_INIT;
    o.jobs = 1;
    r->status = sw_study_run(&info, r->s, r->p, r->path, &o);
    snprintf(r->msg, sizeof r->msg, "%s", sw_errmsg());
    o.resume = 1;
    r->resume_status = sw_study_run(&info, r->s, r->p, r->path, &o);
    return 0;
}

static void test_one_writer(void **state)
{
    (void)state;
    sw_problem *s = small_study();
    sw_study_plan *p = grid_plan(s, 3, 2);
    second_run r = {s, p, tmp("locked.db"), 0, 0, 0, ""};
    sw_study_run_info info;
    sw_study_run_options o = SW_STUDY_RUN_OPTIONS_INIT;
    o.jobs = 1;
    o.progress = start_second;
    o.payload = &r;
    assert_int_equal(sw_study_run(&info, s, p, r.path, &o), SW_OK);
    assert_int_equal(info.done, p->n_cases);
    assert_int_equal(r.status, SW_ERR_WRITE);
    assert_int_equal(r.resume_status, SW_ERR_WRITE);
    char want[64];
    snprintf(want, sizeof want, "is in use by process %ld", (long)getpid());
    if (!strstr(r.msg, want)) fail_msg("'%s' lacks '%s'", r.msg, want);
    /* the lock goes with the run: a resume now runs (nothing left) */
    char lock[600];
    snprintf(lock, sizeof lock, "%s.lock", r.path);
    assert_int_not_equal(access(lock, F_OK), 0);
    o.progress = NULL;
    o.resume = 1;
    assert_int_equal(sw_study_run(&info, s, p, r.path, &o), SW_OK);
    assert_int_equal(info.ran, 0);
    sw_study_plan_free(p);
    free(s);
}

static void copy_file(const char *from, const char *to)
{
    FILE *a = fopen(from, "rb"), *b = fopen(to, "wb");
    assert_non_null(a);
    assert_non_null(b);
    char buf[8192];
    size_t n;
    while ((n = fread(buf, 1, sizeof buf, a)) > 0) assert_int_equal(fwrite(buf, 1, n, b), n);
    fclose(a);
    assert_int_equal(fclose(b), 0);
}

/* A database of schema version 1, made by sidewind 0.1.0 before the roll
 * and yaw moments (tests/data/study/schema1.db: slopes 15 (stuck), 22.5,
 * 30 and a listed 95 (invalid) on glass beads and poppy seeds), still
 * reads: its values as stored, the moment columns it has not NaN.  It is
 * not resumed or merged (rows with and without moments would mix). */
static void test_schema1_readable(void **state)
{
    (void)state;
    const char *path = tmp("schema1.db");
    copy_file(src_path("tests/data/study/schema1.db"), path);
    sw_study_db *db = NULL;
    assert_int_equal(sw_study_db_open(&db, path), SW_OK);
    assert_int_equal(sw_study_db_schema_version(db), 1);
    assert_int_equal(sw_study_db_case_count(db), 4);
    assert_int_equal(sw_study_db_terrain_count(db), 2);
    /* the values stored (Python's sqlite3 reads them as these shortest round-trip texts) */
    const double speed[3][2] = {{0.0, 0.0}, {7.244957756740543, 5.240830245865101},
                                {10.604763031303397, 8.223317007027504}};
    const char *want_status[4] = {"stuck", "ok", "ok", "invalid"};
    for (long i = 0; i < 4; i++)
        for (int k = 0; k < 2; k++) {
            double v;
            char st[32];
            assert_int_equal(sw_study_db_value(&v, st, sizeof st, db, i, k, "speed_mm_s"), SW_OK);
            assert_string_equal(st, want_status[i]);
            if (i < 3) assert_true(v == speed[i][k]);
            else assert_true(isnan(v));
            for (int j = 0; sw_study_result_column(j); j++) {
                const char *col = sw_study_result_column(j);
                assert_int_equal(sw_study_db_value(&v, st, sizeof st, db, i, k, col), SW_OK);
                if (strstr(col, "_moment_") || !strcmp(col, "mass_g") || !strcmp(col, "buildability_margin"))
                    assert_true(isnan(v)); /* columns of versions 2 and 3 */
            }
        }
    sw_study_summary sum;
    assert_int_equal(sw_study_db_summary(&sum, db), SW_OK);
    assert_int_equal(sum.fastest[0].id, 2);
    /* the export has every column of this version; the moments are empty */
    const char *csv = tmp("schema1.csv");
    assert_int_equal(sw_study_db_export_csv(db, csv, 0), SW_OK);
    sw_study_db_free(db);
    FILE *f = fopen(csv, "r");
    assert_non_null(f);
    char head[4096], row[4096];
    assert_non_null(fgets(head, sizeof head, f));
    assert_non_null(strstr(head, ",torque_margin_Nm,roll_moment_Nm,roll_moment_mgR,yaw_moment_Nm,yaw_moment_mgR,"));
    assert_non_null(fgets(row, sizeof row, f)); /* case 0, glass beads: stuck */
    assert_non_null(fgets(row, sizeof row, f));
    assert_non_null(fgets(row, sizeof row, f)); /* case 1, glass beads: moving */
    fclose(f);
    int field = 0, roll = -1;
    for (char *t = strtok(head, ","); t; t = strtok(NULL, ","), field++)
        if (!strcmp(t, "roll_moment_Nm")) roll = field;
    assert_true(roll > 0);
    const char *p = row;
    for (int j = 0; j < roll; j++) p = strchr(p, ',') + 1;
    assert_true(!strncmp(p, ",,,,", 4)); /* four empty moment fields */
    const char *start = "1,0,grid,1,22.5,glass-beads-1mm,ok,\"\",7.244957756740543,";
    assert_true(!strncmp(row, start, strlen(start)));
    /* resume and merge refuse it, saying why */
    sw_problem *s = small_study();
    sw_study_plan *plan = grid_plan(s, 2, 2);
    sw_study_run_info info;
    sw_study_run_options o = SW_STUDY_RUN_OPTIONS_INIT;
    o.resume = 1;
    assert_int_equal(sw_study_run(&info, s, plan, path, &o), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "schema version 1, made by an older sidewind"));
    assert_non_null(strstr(sw_errmsg(), "new database"));
    const char *shards[1] = {path};
    assert_int_equal(sw_study_merge(tmp("merged1.db"), 1, shards), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "does not merge it"));
    assert_int_equal(access(tmp("merged1.db"), F_OK), -1);
    /* untouched: still version 1 and readable */
    assert_int_equal(sw_study_db_open(&db, path), SW_OK);
    assert_int_equal(sw_study_db_schema_version(db), 1);
    sw_study_db_free(db);
    /* a new database is of the current version, with each case's mass
     * (the base design's 245 g: the study does not weigh) and buildability
     * margin (the least of sw_parts_margins of the case's design) */
    assert_int_equal(sw_study_run(&info, s, plan, tmp("schema3.db"), NULL), SW_OK);
    assert_int_equal(sw_study_db_open(&db, tmp("schema3.db")), SW_OK);
    assert_int_equal(sw_study_db_schema_version(db), SW_STUDY_SCHEMA_VERSION);
    assert_int_equal(SW_STUDY_SCHEMA_VERSION, 3);
    double mass, bm;
    char st[32];
    assert_int_equal(sw_study_db_value(&mass, st, sizeof st, db, 1, 0, "mass_g"), SW_OK);
    assert_int_equal(sw_study_db_value(&bm, st, sizeof st, db, 1, 0, "buildability_margin"), SW_OK);
    assert_true(mass == s->base.mass * 1e3);
    double x[SW_OPT_MAX_VARS];
    for (int i = 0; i < s->n_vars; i++) x[i] = plan->cases[1].x[i];
    sw_design dc;
    assert_int_equal(sw_problem_design(&dc, s, x), SW_OK);
    sw_parts_margin mg[SW_PARTS_MAX_MARGINS];
    size_t nm;
    assert_int_equal(sw_parts_margins(&dc, mg, SW_PARTS_MAX_MARGINS, &nm, NULL), SW_OK);
    double least = INFINITY;
    for (size_t i = 0; i < nm; i++) least = fmin(least, mg[i].value);
    assert_true(bm == least);
    sw_study_db_free(db);
    sw_study_plan_free(plan);
    free(s);
}

/* The loader: a cases section with a key that is not a variable is an
 * error at its line and column; sw_problem_load() reads the file as an
 * optimize study. */
static void test_loader(void **state)
{
    (void)state;
    const char *bad = "objective: maximize speed\n"
                      "variables:\n"
                      "  motor.speed_rps: {min: 0.5, max: 3}\n"
                      "cases:\n"
                      "  - list:\n"
                      "      - {rod.coils: 2}\n";
    const char *path = tmp("bad.yaml");
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs(bad, f);
    fclose(f);
    sw_problem *s = malloc(sizeof *s);
    sw_study_cases c;
    assert_non_null(s);
    assert_int_equal(sw_study_load_cases(s, &c, path), SW_ERR_PARSE);
    assert_non_null(strstr(sw_errmsg(), "bad.yaml:6:10: list: 'rod.coils' is not one of the study's variables"));
    assert_int_equal(sw_problem_load(s, path), SW_ERR_PARSE); /* the cases are checked there too */
    f = fopen(path, "w");
    assert_non_null(f);
    fputs("objective: maximize speed\nvariables:\n  motor.speed_rps: {min: 0.5, max: 3}\n"
          "cases:\n  - grid: 4\n  - lhs: {n: 3}\n  - optimize: {max_evaluations: 5}\n", f);
    fclose(f);
    assert_int_equal(sw_problem_load(s, path), SW_OK);
    assert_int_equal(sw_study_load_cases(s, &c, path), SW_OK);
    assert_int_equal(c.n, 3);
    assert_int_equal(c.gen[1].seed, s->seed); /* lhs without a seed: the study's */
    assert_int_equal(c.gen[2].max_evaluations, 5);
    sw_study_cases_clear(&c);
    free(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_plan_deterministic), cmocka_unit_test(test_grid_points),
        cmocka_unit_test(test_lhs_strata),         cmocka_unit_test(test_run_values),
        cmocka_unit_test(test_failed_cases),       cmocka_unit_test(test_stop_resume),
        cmocka_unit_test(test_shards_merge),       cmocka_unit_test(test_refused),
        cmocka_unit_test(test_one_writer),
        cmocka_unit_test(test_loader),             cmocka_unit_test(test_schema1_readable),
    };
    return cmocka_run_group_tests(tests, setup_dir, remove_dir);
}
