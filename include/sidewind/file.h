/* sidewind: output files that are never seen half-written.  The bytes go
 * to a temporary file next to the target (".NAME.tmp-PID-N.EXT", unique per
 * process and call), renamed over the target once complete; a failure or
 * an interruption removes it.  Every output of the library is written so,
 * and a program writing next to them can do the same. */
#ifndef SIDEWIND_FILE_H
#define SIDEWIND_FILE_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

/* The temporary name for `path`: "dir/.stem.tmp-PID-N.ext" for
 * "dir/stem.ext" (the extension kept, for writers that pick the format by
 * it).  0, or -1 when it does not fit in cap. */
int sw_temp_name(char *out, size_t cap, const char *path);

typedef struct sw_atomic_file {
    FILE *f;            /* write here */
    char path[4096];    /* the target */
    char tmp[4200];     /* the temporary file */
} sw_atomic_file;

/* Open a temporary file for path with fopen mode `mode` ("w", "wb").
 * SW_ERR_IO (with the reason) if it cannot be created. */
int sw_atomic_open(sw_atomic_file *a, const char *path, const char *mode);
/* The same for the file `name` in folder `dir` (dir/name; "w" mode). */
int sw_atomic_open_in(sw_atomic_file *a, const char *dir, const char *name);
/* Close the temporary file and rename it over the target, or remove it
 * when `ok` is 0 or writing failed; SW_ERR_IO then (with a message only for
 * a write failure). */
int sw_atomic_commit(sw_atomic_file *a, int ok);

#ifdef __cplusplus
}
#endif
#endif
