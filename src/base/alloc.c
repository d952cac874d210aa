/* The library's allocator: malloc, calloc, realloc, strdup and
 * open_memstream with one test hook, SQLite's habit (its test_malloc.c and
 * sqlite3_test_control(SQLITE_TESTCTRL_FAULT_INSTALL)): once armed with n,
 * the n-th allocation from then on fails as if memory had run out, once
 * or, persistent, from there on.  tests/test_nomem.c loops n over every
 * allocation of the loaders, the evaluator and the writers and checks that
 * each failure comes back as SW_ERR_NOMEM, with nothing leaked (ASan).
 *
 * Disarmed (the only state outside the tests) the cost is one relaxed
 * atomic load per allocation. */
#define _GNU_SOURCE /* strdup, open_memstream */
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"

static atomic_long fault_left;    /* allocations until the failing one; 0: off */
static atomic_long fault_count;   /* allocations since armed */
static atomic_int fault_persist;  /* fail every allocation after the first */
static atomic_int fault_fired;    /* number of allocations failed */

void sw__fault_arm(long n, int persist)
{
    atomic_store(&fault_count, 0);
    atomic_store(&fault_fired, 0);
    atomic_store(&fault_persist, persist);
    atomic_store(&fault_left, n > 0 ? n : 0);
}

long sw__fault_count(void) { return atomic_load(&fault_count); }
int sw__fault_fired(void) { return atomic_load(&fault_fired); }

/* 1 if this allocation is to fail */
static int fault_now(void)
{
    if (atomic_load_explicit(&fault_left, memory_order_relaxed) == 0 &&
        atomic_load_explicit(&fault_fired, memory_order_relaxed) == 0)
        return 0;
    atomic_fetch_add(&fault_count, 1);
    if (atomic_load(&fault_fired) > 0 && atomic_load(&fault_persist)) {
        atomic_fetch_add(&fault_fired, 1);
        return 1;
    }
    long left = atomic_load(&fault_left);
    while (left > 0 && !atomic_compare_exchange_weak(&fault_left, &left, left - 1)) {
    }
    if (left == 1) {
        atomic_fetch_add(&fault_fired, 1);
        return 1;
    }
    return 0;
}

void *sw__malloc(size_t n) { return fault_now() ? NULL : malloc(n); }
void *sw__calloc(size_t n, size_t size) { return fault_now() ? NULL : calloc(n, size); }
void *sw__realloc(void *p, size_t n) { return fault_now() ? NULL : realloc(p, n); }

char *sw__strdup(const char *s)
{
    return fault_now() ? NULL : strdup(s);
}

FILE *sw__open_memstream(char **buf, size_t *len)
{
    return fault_now() ? NULL : open_memstream(buf, len);
}
