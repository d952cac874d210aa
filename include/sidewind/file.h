/* sidewind: output files that are never seen half-written, and never
 * written through a name someone else planted.
 *
 * The bytes go to a new temporary file next to the target
 * (".STEM.tmp-XXXXXXXX.EXT", eight random letters and digits), created
 * with O_CREAT|O_EXCL|O_NOFOLLOW (mode 0666 less the umask; a replaced
 * file's permission bits are kept), so that a link planted at any name is
 * never followed; once complete it is flushed, synced and renamed over the
 * target; a failure or an interruption removes it.  What the target is
 * decides how it is written (docs/hardening.md, "Output paths"):
 *
 *   missing or a regular file   temporary file and rename, as above
 *   symbolic link               followed when it is the caller's own or its
 *                               folder owner's (the kernel's
 *                               protected_symlinks rule), and what it names
 *                               is written by these rules, so that the link
 *                               stays a link; another user's link is refused
 *   character device, FIFO      written in place, never replaced by a file
 *                               (/dev/null, /dev/full, /dev/tty, a pipe)
 *   this process's open file    written through that descriptor, as the
 *   (/dev/stdout, /dev/fd/N)    shell opened it (appending after >>)
 *   folder, block device,       refused (SW_ERR_IO)
 *   socket
 *
 * Every output of the library is written so, and a program writing next to
 * them can do the same. */
#ifndef SIDEWIND_FILE_H
#define SIDEWIND_FILE_H

#include <stddef.h>
#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct sw_atomic_file {
    FILE *f;            /* write here */
    char path[4096];    /* the file renamed over (a followed link's target),
                           or the name given when written in place */
    char tmp[4200];     /* the temporary file; "" when written in place */
    void *state;        /* private: the descriptor and its first error */
} sw_atomic_file;

/* Open the output `path` (mode: "w" or "wb"; the same on POSIX).
 * SW_ERR_IO with the reason if it cannot be written, or is a kind of file
 * that is refused. */
int sw_atomic_open(sw_atomic_file *a, const char *path, const char *mode);
/* The same for the file `name` in folder `dir` (dir/name; "w" mode). */
int sw_atomic_open_in(sw_atomic_file *a, const char *dir, const char *name);
/* Flush, sync and close, and rename the temporary file over the target; or
 * remove it when `ok` is 0 or writing failed.  SW_ERR_IO then; when a
 * write failed (whatever `ok`), with the system's reason for the first
 * write that failed ("FILE: cannot write: No space left on device"),
 * else with no message of its own (the caller's stands).  An output
 * written in place cannot be taken back: with `ok` 0 what was written
 * stays written. */
int sw_atomic_commit(sw_atomic_file *a, int ok);
/* Whether `path` can be written as sw_atomic_open would write it, without
 * touching it: a temporary file is created beside the target and removed
 * at once (a device is opened and closed; a FIFO only checked).  For a
 * check before long work.  SW_OK, or SW_ERR_IO with the reason. */
int sw_atomic_check(const char *path);

#ifdef __cplusplus
}
#endif
#endif
