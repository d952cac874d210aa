/* Internal helpers shared by the library's modules (not installed). */
#ifndef SIDEWIND_INTERNAL_H
#define SIDEWIND_INTERNAL_H

#include <stddef.h>
#include <stdio.h>

#include "sidewind/status.h"

#if defined(__GNUC__)
#define SW_PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define SW_PRINTF(a, b)
#endif

/* The library's allocator (base/alloc.c): malloc, calloc, realloc, strdup
 * and open_memstream, which every module calls instead of the C library's
 * own (free stays free), so that a test can make any one of them fail:
 * sw__fault_arm(n, persist) fails the n-th allocation from now (and, if
 * persist, every one after it; n = 0 disarms), sw__fault_count() counts
 * the allocations since armed and sw__fault_fired() those that failed. */
void *sw__malloc(size_t n);
void *sw__calloc(size_t n, size_t size);
void *sw__realloc(void *p, size_t n);
char *sw__strdup(const char *s);
FILE *sw__open_memstream(char **buf, size_t *len);
void sw__fault_arm(long n, int persist);
long sw__fault_count(void);
int sw__fault_fired(void);

/* Write failures for the tests, in the output layer (base/fsutil.c; the
 * countdown is base/alloc.c's): after
 * sw__fault_io(n, err), the n-th step of sw_atomic_open/commit and
 * sw__temp_create that the system could refuse (creating or opening the
 * file, each write, the fsync, the rename) fails with errno `err` (ENOSPC,
 * EACCES, EIO); n = 0 disarms.  sw__fault_io_count() counts the steps
 * since armed, sw__fault_io_fired() those that failed. */
void sw__fault_io(long n, int err);
long sw__fault_io_count(void);
int sw__fault_io_fired(void);
/* The output layer's question before each such step: 0, or the errno it
 * is to fail with (errno set to it). */
int sw__fault_io_hit(void);

/* Record the message of a failure on this thread and return `status`. */
int sw__seterr(int status, const char *fmt, ...) SW_PRINTF(2, 3);
/* How many times this thread has set SW_ERR_NOMEM: a caller that turns
 * failures into data (an optimizer's failed point, a study's failed case)
 * compares it before and after, so that running out of memory stops the
 * run instead of being recorded as a property of the design. */
unsigned long sw__nomem_count(void);

/* Closest of `names` to `key` by edit distance, or NULL if none is close. */
const char *sw__suggest_among(const char *key, const char *const *names, size_t n);

/* The YAML / JSON reader, positions and the UTF-8 check: base/yaml.h. */

/* SW_ERR_INVALID unless an options struct's version field is `want`, the
 * layout this library was built with (the caller started from the _INIT
 * macro of other headers, or of none).  `type` names the struct. */
int sw__check_version(unsigned got, unsigned want, const char *type);

/* The whole file at path into *out (malloc'd, NUL-terminated, the caller
 * frees) if it holds at most `limit` bytes.  0, or why not: SW__READ_OPEN,
 * _LIMIT, _NOMEM, _ERROR (with errno in *err); no message (the callers
 * word it for their kind of file: base/yaml.c, base/json_read.c). */
enum { SW__READ_OPEN = 1, SW__READ_LIMIT, SW__READ_NOMEM, SW__READ_ERROR };
int sw__read_whole(const char *path, size_t limit, char **out, size_t *len, int *err);

/* mkdir -p: create dir and its parents; SW_ERR_WRITE with the reason. */
int sw__mkdir_p(const char *dir);

/* SHA-256 (FIPS 180-4) of n bytes: the 32-byte digest, or 64 lower-case
 * hex digits and a NUL (base/sha256.c). */
void sw__sha256(const void *data, size_t n, unsigned char out[32]);
void sw__sha256_hex(const void *data, size_t n, char out[65]);

/* Weights w[0..n) (each > 0, finite) scaled to sum 1: divided by the
 * largest first, so that no sum overflows (two weights of 1e308 add up to
 * infinity, and each would become 0). */
static inline void sw__normalize_weights(const double *w, int n, double *out)
{
    double big = 0.0, sum = 0.0;
    for (int i = 0; i < n; i++)
        if (w[i] > big) big = w[i];
    for (int i = 0; i < n; i++) sum += w[i] / big;
    for (int i = 0; i < n; i++) out[i] = w[i] / big / sum;
}

/* Atomic output: sidewind/file.h (base/fsutil.c), and beneath it, for
 * writers that open their files themselves (the study database): */
#include "sidewind/file.h"
/* What writing `path` means (the table of sidewind/file.h): FILE, a
 * temporary file beside `path` (the target, a followed link's) renamed over
 * it, keeping `mode`'s permission bits when it exists (`exists`); DEVICE, a
 * character device or a FIFO opened in place (without following a link);
 * PROC, a file named through /proc opened in place (following it); DUP,
 * this process's descriptor `fd`.  SW_ERR_WRITE with the reason for a kind of
 * file that is refused. */
enum { SW__OUT_FILE, SW__OUT_DEVICE, SW__OUT_PROC, SW__OUT_DUP };
typedef struct sw__out_target {
    int kind, exists, fd;
    unsigned mode;
    char path[4096];
} sw__out_target;
int sw__output_target(sw__out_target *t, const char *path);
/* A new temporary file for `target` in its folder (the one naming of
 * sidewind/file.h, created O_EXCL|O_NOFOLLOW, retried on a name taken):
 * its name into out, its descriptor (open for writing, close-on-exec) into
 * *fd.  SW_ERR_WRITE with the reason. */
int sw__temp_create(int *fd, char *out, size_t cap, const char *target);
/* Remove the temporary files of `target` a killed writer left (its
 * sw__temp_create names, and SQLite's journals of them); only while
 * holding the target's lock (sw__lock_take).  The number removed. */
int sw__temp_sweep(const char *target);

/* A set of outputs replaced together (an export's folder, optimize's
 * three files): each file is
 * opened with sw_atomic_open and written as usual, then handed to the set
 * by sw__out_set_finish (flushed, synced and closed; its temporary file
 * kept; safe from several threads); sw__out_set_publish renames them all
 * or none (kept under second names, the renames undone if one fails; the
 * last file's old target removed first: hand the manifest in last);
 * sw__out_set_free removes the temporary files of what was not
 * published. */
typedef struct sw__out_set sw__out_set;
int sw__out_set_new(sw__out_set **out);
int sw__out_set_finish(sw__out_set *s, sw_atomic_file *a, int ok);
int sw__out_set_publish(sw__out_set *s);
void sw__out_set_free(sw__out_set *s);

/* An exclusive lock for the writer of `path` (a study database): the
 * record lock of `path`.lock, held until sw__lock_release, which removes
 * the lock file.  A second writer, in this process or another, is refused
 * at once: SW_ERR_WRITE "PATH is in use by process PID ..."; SW_ERR_WRITE
 * too when the lock file cannot be made (a read-only folder).  `path` is
 * the database as the output layer resolves it (sw__output_target: a
 * followed link's target), so that two names of one file take one lock. */
typedef struct sw__lock {
    int fd;
    char path[4200];
} sw__lock;
int sw__lock_take(sw__lock *l, const char *path);
void sw__lock_release(sw__lock *l);

/* a x b into o (o may not alias a or b) */
static inline void sw__cross3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

#define SW_PI 3.14159265358979323846
#define SW_G 9.80665 /* standard gravity, m/s^2 */
#define SW_DEG (SW_PI / 180.0)

#endif
