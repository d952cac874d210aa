/* A sweep (sidewind/sweep.h): the steady states of a design over a grid of
 * one or two design keys, solved in parallel on OpenMP threads, kept in
 * memory.  A file of its own: it is the engine of `sidewind sweep`, moved
 * out of the command line so that the CLI only parses, calls and prints;
 * unlike the case studies beside it (run.c) it keeps no database.  Each
 * case's solve depends only on its inputs and on the case before it in its
 * chunk (WARM_CHUNK: a warm start), so the results do not depend on the
 * number of threads or on the order the cases finish in. */
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "model/steady.h"
#include "sidewind/parts.h"
#include "sidewind/sweep.h"

/* Cases solved in order in chunks of this many, each warm-started from the
 * one before it on its row (model/steady.h); chunks run in parallel.  The
 * chunks are fixed by the case index, so every case has the same
 * predecessor whatever the number of threads: the results do not depend
 * on it. */
#define WARM_CHUNK 16

struct sw_sweep {
    int n_axes;
    size_t n2; /* values of the second axis: the length of a row */
    char key[SW_SWEEP_MAX_AXES][128];
    size_t total, done;
    sw_terrain terrain;
    sw_model_options opt;
    sw_sweep_case *cases;
};

int sw_sweep_create(sw_sweep **out, const sw_design *base, const sw_terrain *t, const sw_model_options *opt,
                    const sw_sweep_axis *axes, int n_axes)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sweep: out is NULL");
    *out = NULL;
    if (!base || !t || !opt || !axes) return sw__seterr(SW_ERR_INVALID, "sweep: NULL argument");
    if (n_axes < 1 || n_axes > SW_SWEEP_MAX_AXES)
        return sw__seterr(SW_ERR_INVALID, "sweep: %d keys, need 1 or 2", n_axes);
    for (int a = 0; a < n_axes; a++)
        if (!axes[a].key || strlen(axes[a].key) >= sizeof ((sw_sweep *)0)->key[0] || axes[a].n < 1)
            return sw__seterr(SW_ERR_INVALID, "sweep: axis %d has no key or no value", a + 1);
    if (n_axes == 2 && !strcmp(axes[0].key, axes[1].key)) return sw__seterr(SW_ERR_INVALID, "sweep: the same key twice");
    size_t n1 = axes[0].n, n2 = n_axes == 2 ? axes[1].n : 1, total = n1 * n2;
    if (total > SW_SWEEP_MAX_CASES)
        return sw__seterr(SW_ERR_LIMIT, "sweep: %zu cases is more than %zu", total, SW_SWEEP_MAX_CASES);
    sw_sweep *s = sw__calloc(1, sizeof *s);
    if (s) s->cases = sw__calloc(total, sizeof *s->cases);
    if (!s || !s->cases) {
        sw_sweep_free(s);
        return sw__seterr(SW_ERR_NOMEM, "sweep: out of memory");
    }
    s->n_axes = n_axes;
    s->n2 = n2;
    for (int a = 0; a < n_axes; a++) snprintf(s->key[a], sizeof s->key[a], "%s", axes[a].key);
    s->total = total;
    s->terrain = *t;
    s->opt = *opt;
    /* every case's design is set before any time is spent solving */
    for (size_t c = 0; c < total; c++) {
        sw_design *d = &s->cases[c].design;
        *d = *base;
        size_t i1 = c / n2, i2 = c % n2;
        int st = sw_design_set(d, axes[0].key, axes[0].start + (double)i1 * axes[0].step);
        if (!st && n_axes == 2) st = sw_design_set(d, axes[1].key, axes[1].start + (double)i2 * axes[1].step);
        if (st) {
            sw_sweep_free(s);
            return st;
        }
    }
    *out = s;
    return SW_OK;
}

int sw_sweep_run(sw_sweep *s, const sw_sweep_options *o)
{
    if (!s) return sw__seterr(SW_ERR_INVALID, "sweep: NULL sweep");
    sw_sweep_options def = SW_SWEEP_OPTIONS_INIT;
    if (!o) o = &def;
    if (o->jobs < 0) return sw__seterr(SW_ERR_INVALID, "sweep: jobs = %d must be >= 0", o->jobs);
    const size_t total = s->total;
    const int nt = o->jobs > 0 ? o->jobs : omp_get_max_threads();
    sw_sweep_case *cs = s->cases;
    size_t done = 0, row = s->n_axes == 2 ? s->n2 : total;
    const size_t nchunks = (total + WARM_CHUNK - 1) / WARM_CHUNK;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nt)
    for (size_t k = 0; k < nchunks; k++) {
        const sw_steady_result *prev = NULL;
        size_t end = (k + 1) * WARM_CHUNK < total ? (k + 1) * WARM_CHUNK : total;
        for (size_t c = k * WARM_CHUNK; c < end; c++) {
            if (o->stop && o->stop(o->payload)) break;
            /* mass_g: auto: the parts this case's design would print (an
             * axis over a geometry key changes them) */
            cs[c].status = sw_parts_resolve_mass(&cs[c].design, NULL);
            if (!cs[c].status) cs[c].status = sw_design_validate(&cs[c].design);
            /* warm from the case before it on the same row of the grid */
            if (c % row == 0) prev = NULL;
            if (!cs[c].status)
                cs[c].status = sw__steady_solve_from(&cs[c].result, &cs[c].design, &s->terrain, &s->opt, prev);
            if (cs[c].status) snprintf(cs[c].message, sizeof cs[c].message, "%s", sw_errmsg());
            prev = cs[c].status ? NULL : &cs[c].result;
#pragma omp atomic
            done++;
            if (omp_get_thread_num() == 0 && o->progress) o->progress(done, total, o->payload);
        }
    }
    s->done = done;
    if (o->progress && !(o->stop && o->stop(o->payload))) o->progress(total, total, o->payload);
    return SW_OK;
}

size_t sw_sweep_count(const sw_sweep *s) { return s ? s->total : 0; }
size_t sw_sweep_done(const sw_sweep *s) { return s ? s->done : 0; }
int sw_sweep_axes(const sw_sweep *s) { return s ? s->n_axes : 0; }
const char *sw_sweep_key(const sw_sweep *s, int axis)
{
    return s && axis >= 0 && axis < s->n_axes ? s->key[axis] : NULL;
}
const sw_sweep_case *sw_sweep_case_at(const sw_sweep *s, size_t c) { return s && c < s->total ? &s->cases[c] : NULL; }
const sw_terrain *sw_sweep_terrain(const sw_sweep *s) { return s ? &s->terrain : NULL; }

void sw_sweep_free(sw_sweep *s)
{
    if (!s) return;
    free(s->cases);
    free(s);
}
