/* Running a study plan into its database (issue 6).
 *
 * Cases run in parallel on OpenMP threads; the database has one writer:
 * each finished case is stored and committed inside one critical section,
 * so the connection is never used by two threads at once.  Each case's
 * steady solves depend only on its inputs, so the stored values do not
 * depend on the number of threads or on the order cases finish in.
 * docs/study.md. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "base/internal.h"
#include "sidewind/parts.h"
#include "study/db.h"

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static sw_case_status status_of(int st)
{
    if (st == SW_OK) return SW_CASE_OK;
    if (st == SW_ERR_NO_STEADY) return SW_CASE_NO_STEADY;
    if (st == SW_ERR_RANGE || st == SW_ERR_INVALID) return SW_CASE_INVALID;
    return SW_CASE_ERROR;
}

/* One case, and the design it was solved for (*d: its own mass, for the
 * stick margin's weight in the stored values).  1 if memory ran out on
 * the way: then the statuses say nothing of the design, and the case is
 * not to be stored. */
static int case_eval(sw_case_status *status, sw_steady_result *r, char *message, size_t cap, const sw_problem *s,
                     const double *x, sw_design *dout)
{
    unsigned long nomem = sw__nomem_count();
    int oom = 0;
    if (message && cap) message[0] = '\0';
    sw_design local, *d = dout ? dout : &local;
    int st = sw_problem_design(d, s, x); /* mass_g: auto weighed for this case's parts */
    if (st) d->mass = s->base.mass;       /* an invalid case: no weighing, no stored values */
    if (!st) st = sw_design_validate(d);
    for (int k = 0; k < s->n_terrains; k++) {
        int sk = st;
        if (!st) sk = sw_steady_solve(&r[k], d, &s->terrains[k], &s->model);
        oom |= sk == SW_ERR_NOMEM; /* also when it was raised on another thread */
        status[k] = status_of(sk);
        if (!sk && r[k].stuck) status[k] = SW_CASE_STUCK;
        if (sk && message && cap && !message[0]) {
            if (st) snprintf(message, cap, "%s", sw_errmsg());
            else snprintf(message, cap, "%s: %s", s->terrains[k].name, sw_errmsg());
        }
    }
    return oom || sw__nomem_count() != nomem;
}

void sw_study_case_eval(sw_case_status *status, sw_steady_result *r, char *message, size_t cap, const sw_problem *s,
                        const double *x)
{
    if (case_eval(status, r, message, cap, s, x, NULL))
        for (int k = 0; k < s->n_terrains; k++) status[k] = SW_CASE_ERROR; /* the message says: out of memory */
}

static int check_options(const sw_problem *s, const sw_study_plan *p, const char *db, const sw_study_run_options *o)
{
    if (!s || !p || !db || !*db) return sw__seterr(SW_ERR_INVALID, "sw_study_run: NULL argument");
    int vst = sw__check_version(o->version, SW_STUDY_RUN_OPTIONS_VERSION, "sw_study_run_options");
    if (vst) return vst;
    if (o->n_shards < 1 || o->shard < 0 || o->shard >= o->n_shards)
        return sw__seterr(SW_ERR_INVALID, "shard %d of %d: need 0 <= shard < n_shards", o->shard, o->n_shards);
    if (o->jobs < 0 || o->jobs > 4096) return sw__seterr(SW_ERR_INVALID, "jobs = %d: give 0 (all cores) to 4096", o->jobs);
    if (p->n_vars != s->n_vars) return sw__seterr(SW_ERR_INVALID, "the plan was made for another study");
    return sw_problem_validate(s);
}

typedef struct writer {
    sqlite3 *db;
    sqlite3_stmt *ins;
    const char *path;
    const sw_study_run_options *o;
    sw_study_progress prog;
    double t0;
    int stop;    /* read by workers before each case */
    int error;   /* the first write failure's status */
    char errmsg[1100];
} writer;

/* Store one case (called inside the critical section). */
static void store(writer *w, long id, int nt, const sw_case_status *status, const double *values, const char *msg)
{
    if (w->error) return;
    int st = sw__study_db_put(w->db, w->ins, w->path, id, nt, status, values, msg);
    if (st) {
        w->error = st;
        snprintf(w->errmsg, sizeof w->errmsg, "%s", sw_errmsg());
        w->stop = 1;
        return;
    }
    w->prog.done++;
    w->prog.ran++;
    for (int k = 0; k < nt; k++)
        if (status[k] != SW_CASE_OK && status[k] != SW_CASE_STUCK) {
            w->prog.failed++;
            break;
        }
    w->prog.elapsed = now() - w->t0;
    if (w->o->progress && w->o->progress(&w->prog, w->o->payload)) w->stop = 1;
}

static void run_pending(writer *w, const sw_problem *s, const sw_study_plan *p, const long *todo, long ntodo)
{
    int nt = s->n_terrains, threads = w->o->jobs > 0 ? w->o->jobs : omp_get_max_threads();
#pragma omp parallel num_threads(threads) if (ntodo > 1)
    {
        sw_steady_result r[SW_OPT_MAX_TERRAINS];
        sw_case_status status[SW_OPT_MAX_TERRAINS];
        double values[SW_OPT_MAX_TERRAINS * SW_STUDY_NCOL];
        char msg[1024];
#pragma omp for schedule(dynamic, 1)
        for (long j = 0; j < ntodo; j++) {
            int stop;
#pragma omp atomic read
            stop = w->stop;
            if (stop) continue; /* an OpenMP loop cannot break: skip the rest */
            const sw_study_case *c = &p->cases[todo[j]];
            double t0 = now();
            sw_design d; /* for the weight in the stick margin: the case's own mass */
            if (case_eval(status, r, msg, sizeof msg, s, c->x, &d)) {
#pragma omp critical(sw_study_writer)
                if (!w->error) { /* not stored: --resume computes it again */
                    w->error = SW_ERR_NOMEM;
                    snprintf(w->errmsg, sizeof w->errmsg, "out of memory evaluating case %ld", c->id);
                    w->stop = 1;
                }
                continue;
            }
            double dt = (now() - t0) / nt;
            for (int k = 0; k < nt; k++) sw__study_result_values(values + k * SW_STUDY_NCOL, status[k], &r[k], &d, dt);
#pragma omp critical(sw_study_writer)
            store(w, c->id, nt, status, values, msg);
        }
    }
}

static int run_locked(sw_study_run_info *out, const sw_problem *s, const sw_study_plan *p, const char *db_path,
                      sw_study_run_options *op, double t0);

int sw_study_run(sw_study_run_info *out, const sw_problem *s, const sw_study_plan *p, const char *db_path,
                 const sw_study_run_options *opt)
{
    sw_study_run_options o = SW_STUDY_RUN_OPTIONS_INIT;
    if (opt) o = *opt;
    if (out) memset(out, 0, sizeof *out);
    int st = check_options(s, p, db_path, &o);
    if (st) return st;
    double t0 = now();
    /* one writer a database, from before the check that it exists to the
     * end (two fresh studies on one new database both passed that check),
     * locked by the file the name resolves to (a link to the database and
     * its own name take one lock) */
    sw__out_target t;
    const char *real = sw__output_target(&t, db_path) == SW_OK && t.kind == SW__OUT_FILE ? t.path : db_path;
    sw_errclear();
    sw__lock lk;
    if ((st = sw__lock_take(&lk, real))) return st;
    /* no other writer now: a new database's temporary file that a kill -9
     * during the plan left (with its journal) is no one's */
    sw__temp_sweep(real);
    st = run_locked(out, s, p, db_path, &o, t0);
    sw__lock_release(&lk);
    return st;
}

static int run_locked(sw_study_run_info *out, const sw_problem *s, const sw_study_plan *p, const char *db_path,
                      sw_study_run_options *op, double t0)
{
    sw_study_run_options o = *op;
    int st;
    struct stat sb;
    int exists = stat(db_path, &sb) == 0;
    if (exists && !o.resume)
        return sw__seterr(SW_ERR_INVALID, "%s exists: resume it, or give another database", db_path);
    if (!exists && (st = sw__study_db_create(db_path, s, p, o.shard, o.n_shards))) return st;
    writer w = {.path = db_path, .o = &o, .t0 = t0};
    if ((st = sw__study_db_open_rw(&w.db, db_path, p->hash, o.shard, o.n_shards))) return st;
    unsigned char *done = sw__calloc((size_t)(p->n_cases ? p->n_cases : 1), 1);
    long *todo = sw__malloc((size_t)(p->n_cases ? p->n_cases : 1) * sizeof *todo);
    long ntodo = 0, total = 0, before = 0;
    if (!done || !todo) st = sw__seterr(SW_ERR_NOMEM, "out of memory for %ld cases", p->n_cases);
    if (!st) st = sw__study_db_done(w.db, db_path, done, p->n_cases);
    if (!st) st = sw__study_db_prepare_insert(w.db, db_path, &w.ins);
    for (long c = 0; c < p->n_cases && !st; c++) {
        if (c % o.n_shards != o.shard) continue;
        total++;
        if (done[c]) before++;
        else todo[ntodo++] = c;
    }
    if (!st) {
        w.prog.total = total;
        w.prog.done = before;
        /* a first report before any case: a stop asked for already (an
         * interrupt during the plan) is heard before the work starts, not
         * after a batch of cases as long as the threads */
        if (ntodo > 0 && o.progress && o.progress(&w.prog, o.payload)) w.stop = 1;
        run_pending(&w, s, p, todo, ntodo);
        if (w.error) st = sw__seterr(w.error, "%s", w.errmsg);
    }
    sqlite3_finalize(w.ins);
    int stopped = w.stop && !w.error && w.prog.ran < ntodo;
    int cst = sw__study_db_finish(w.db, db_path, !st && !stopped);
    if (!st) st = cst;
    free(done);
    free(todo);
    if (out) {
        out->total = total;
        out->before = before;
        out->ran = w.prog.ran;
        out->failed = w.prog.failed;
        out->done = before + w.prog.ran;
        out->stopped = stopped;
        out->wall_time = now() - t0;
    }
    return st;
}

int sw_study_run_file(long *done_out, const char *study_path, const char *db_path, int resume, int jobs)
{
    if (done_out) *done_out = 0;
    if (!study_path || !db_path) return sw__seterr(SW_ERR_INVALID, "sw_study_run_file: NULL argument");
    sw_problem *s = sw__malloc(sizeof *s);
    sw_study_cases *c = sw__malloc(sizeof *c);
    sw_study_plan *p = NULL;
    int st = s && c ? SW_OK : sw__seterr(SW_ERR_NOMEM, "out of memory");
    if (!st) st = sw_study_load_cases(s, c, study_path);
    if (!st) st = sw_parts_resolve_mass(&s->base, study_path); /* the base design's mass_g: auto */
    if (!st) {
        if (jobs > 0) s->threads = jobs;
        st = sw_study_plan_make(&p, s, c);
        sw_study_cases_clear(c);
    }
    sw_study_run_options o = SW_STUDY_RUN_OPTIONS_INIT;
    o.resume = resume;
    o.jobs = jobs;
    sw_study_run_info info;
    if (!st) st = sw_study_run(&info, s, p, db_path, &o);
    if (!st && done_out) *done_out = info.done;
    sw_study_plan_free(p);
    free(c);
    free(s);
    return st;
}
