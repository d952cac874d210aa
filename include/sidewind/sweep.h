/* sidewind: a sweep, the steady states of a design over a grid of one or two
 * numeric design keys (`sidewind sweep`), computed in parallel.
 *
 * Unlike a case study (sidewind/study.h) a sweep keeps no database: the
 * cases and their results live in memory until sw_sweep_free().  Case c
 * of a two-key sweep has values (c / n2, c % n2) of the two axes; the
 * results do not depend on the number of threads.  A failing case is data
 * (its status and message are kept) and the sweep goes on.  The library
 * never prints: progress and cancellation go through callbacks. */
#ifndef SIDEWIND_SWEEP_H
#define SIDEWIND_SWEEP_H

#include <stddef.h>
#include "design.h"
#include "terrain.h"
#include "steady.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SW_SWEEP_MAX_AXES 2
#define SW_SWEEP_MAX_CASES ((size_t)1000000)

/* One varied key: values start + i step for i = 0 .. n-1. */
typedef struct sw_sweep_axis {
    const char *key; /* a numeric design key ("anchor.slope_deg"); copied */
    double start, step;
    size_t n;
} sw_sweep_axis;

typedef struct sw_sweep_case {
    sw_design design;        /* the base design with the axes' values set */
    sw_steady_result result; /* meaningful when status is SW_OK or SW_ERR_NO_STEADY */
    int status;              /* of sw_design_validate, then sw_steady_solve */
    char message[200];       /* sw_errmsg() of a failing case, or "" */
} sw_sweep_case;

typedef struct sw_sweep sw_sweep;

/* progress(done, total, payload): from one thread at a time, after each case
 * the first thread finished and once at the end (done == total). */
typedef void (*sw_sweep_progress_fn)(size_t done, size_t total, void *payload);
/* stop(payload): polled before each case starts, from any thread; nonzero:
 * the cases not yet started are skipped (those running finish). */
typedef int (*sw_sweep_stop_fn)(void *payload);

typedef struct sw_sweep_options {
    unsigned version; /* SW_SWEEP_OPTIONS_VERSION */
    int jobs;         /* threads; 0 = OpenMP's default */
    sw_sweep_progress_fn progress; /* NULL: none */
    sw_sweep_stop_fn stop;         /* NULL: never */
    void *payload;
} sw_sweep_options;
#define SW_SWEEP_OPTIONS_VERSION 1
#define SW_SWEEP_OPTIONS_INIT {.version = SW_SWEEP_OPTIONS_VERSION, .jobs = 0, .progress = NULL, .stop = NULL, .payload = NULL}

/* The cases of a sweep over 1 or 2 axes of base on terrain t, each design
 * set (not yet validated) and nothing solved.  SW_ERR_INVALID (bad axes,
 * the same key twice), SW_ERR_LIMIT (more than SW_SWEEP_MAX_CASES cases),
 * SW_ERR_NOMEM, or sw_design_set()'s status for a value a key refuses.
 * Destroy *out with sw_sweep_free(). */
int sw_sweep_create(sw_sweep **out, const sw_design *base, const sw_terrain *t, const sw_model_options *opt,
                    const sw_sweep_axis *axes, int n_axes);

/* Validate and solve every case (o NULL: the defaults).  SW_OK, also when
 * stopped; a case's own failure is in its status and message. */
int sw_sweep_run(sw_sweep *s, const sw_sweep_options *o);

size_t sw_sweep_count(const sw_sweep *s);   /* cases */
size_t sw_sweep_done(const sw_sweep *s);    /* cases the last run finished */
int sw_sweep_axes(const sw_sweep *s);       /* 1 or 2 */
const char *sw_sweep_key(const sw_sweep *s, int axis);
const sw_sweep_case *sw_sweep_case_at(const sw_sweep *s, size_t c);
const sw_terrain *sw_sweep_terrain(const sw_sweep *s);

/* NULL-safe. */
void sw_sweep_free(sw_sweep *s);

#ifdef __cplusplus
}
#endif
#endif
