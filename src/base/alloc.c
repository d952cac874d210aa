/* The library's allocator, and the fault-injection countdown of the tests.
 *
 * malloc, calloc, realloc, strdup and open_memstream with one test hook,
 * SQLite's habit (its test_malloc.c and sqlite3_test_control(
 * SQLITE_TESTCTRL_FAULT_INSTALL)): once armed with n, the n-th allocation
 * from then on fails as if memory had run out, once or, persistent, from
 * there on.  The output layer (fsutil.c) counts its system calls down with
 * the same countdown (sw__fault_io).  tests/test_faults.c loops n over
 * every allocation of the loaders, the evaluator and the writers, and over
 * every step of the writers, and checks what each failure gives.
 *
 * Disarmed (the only state outside the tests) the cost is one relaxed
 * atomic load per allocation or step. */
#define _GNU_SOURCE /* strdup, open_memstream */
#include <errno.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"

/* One countdown: events until the failing one (0: off), events since
 * armed, events failed, whether every event after the first failure fails
 * too, and the errno a failing event sets (0: none). */
typedef struct countdown {
    atomic_long left, count;
    atomic_int fired, persist, err;
} countdown;

static void cd_arm(countdown *c, long n, int persist, int err)
{
    atomic_store(&c->count, 0);
    atomic_store(&c->fired, 0);
    atomic_store(&c->persist, persist);
    atomic_store(&c->err, err);
    atomic_store(&c->left, n > 0 ? n : 0);
}

/* 1 if this event is to fail (errno set to the armed one, if any) */
static int cd_hit(countdown *c)
{
    if (atomic_load_explicit(&c->left, memory_order_relaxed) == 0 &&
        atomic_load_explicit(&c->fired, memory_order_relaxed) == 0)
        return 0;
    atomic_fetch_add(&c->count, 1);
    int fail = 0;
    if (atomic_load(&c->fired) > 0 && atomic_load(&c->persist)) {
        fail = 1;
    } else {
        long left = atomic_load(&c->left);
        while (left > 0 && !atomic_compare_exchange_weak(&c->left, &left, left - 1)) {
        }
        fail = left == 1;
    }
    if (!fail) return 0;
    atomic_fetch_add(&c->fired, 1);
    if (atomic_load(&c->err)) errno = atomic_load(&c->err);
    return 1;
}

static countdown alloc_cd, io_cd;

void sw__fault_arm(long n, int persist) { cd_arm(&alloc_cd, n, persist, 0); }
long sw__fault_count(void) { return atomic_load(&alloc_cd.count); }
int sw__fault_fired(void) { return atomic_load(&alloc_cd.fired); }

void sw__fault_io(long n, int err) { cd_arm(&io_cd, n, 0, err); }
long sw__fault_io_count(void) { return atomic_load(&io_cd.count); }
int sw__fault_io_fired(void) { return atomic_load(&io_cd.fired); }
int sw__fault_io_hit(void)
{
    if (!cd_hit(&io_cd)) return 0;
    if (!atomic_load(&io_cd.err)) errno = EIO; /* armed without an errno: some errno all the same */
    return errno;
}

void *sw__malloc(size_t n) { return cd_hit(&alloc_cd) ? NULL : malloc(n); }
void *sw__calloc(size_t n, size_t size) { return cd_hit(&alloc_cd) ? NULL : calloc(n, size); }
void *sw__realloc(void *p, size_t n) { return cd_hit(&alloc_cd) ? NULL : realloc(p, n); }
char *sw__strdup(const char *s) { return cd_hit(&alloc_cd) ? NULL : strdup(s); }

FILE *sw__open_memstream(char **buf, size_t *len)
{
    return cd_hit(&alloc_cd) ? NULL : open_memstream(buf, len);
}
