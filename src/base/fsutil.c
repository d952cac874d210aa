/* File-system helpers shared by the modules that write outputs. */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdlib.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

#include "base/internal.h"
#include "sidewind/file.h"

int sw__mkdir_p(const char *dir)
{
    char buf[4096];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof buf) return sw__seterr(SW_ERR_IO, "output folder name '%s' is empty or too long", dir);
    memcpy(buf, dir, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] != '/' && buf[i] != '\0') continue;
        char c = buf[i];
        buf[i] = '\0';
        struct stat sb;
        if (stat(buf, &sb) != 0) {
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return sw__seterr(SW_ERR_IO, "%s: cannot create the folder: %s", buf, strerror(errno));
        } else if (!S_ISDIR(sb.st_mode)) {
            return sw__seterr(SW_ERR_IO, "%s: exists and is not a folder", buf);
        }
        buf[i] = c;
    }
    return SW_OK;
}

static atomic_uint tmp_counter;

/* The one place that names temporary files (include/sidewind/file.h). */
int sw_temp_name(char *out, size_t cap, const char *path)
{
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    const char *dot = strrchr(base, '.');
    if (dot == base) dot = NULL; /* ".name": no extension */
    size_t dl = (size_t)(base - path), bl = dot ? (size_t)(dot - base) : strlen(base);
    unsigned n = atomic_fetch_add(&tmp_counter, 1u);
    int w = snprintf(out, cap, "%.*s.%.*s.tmp-%ld-%u%s", (int)dl, path, (int)bl, base, (long)getpid(), n,
                     dot ? dot : "");
    return w > 0 && (size_t)w < cap ? 0 : -1;
}

int sw_atomic_open_in(sw_atomic_file *a, const char *dir, const char *name)
{
    char path[4096];
    int n = snprintf(path, sizeof path, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= sizeof path) return sw__seterr(SW_ERR_IO, "%s/%s: path too long", dir, name);
    return sw_atomic_open(a, path, "w");
}

int sw_atomic_open(sw_atomic_file *a, const char *path, const char *mode)
{
    a->f = NULL;
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof a->path) return sw__seterr(SW_ERR_IO, "output file name is empty or too long");
    memcpy(a->path, path, n + 1);
    if (sw_temp_name(a->tmp, sizeof a->tmp, path)) return sw__seterr(SW_ERR_IO, "output file name is too long");
    a->f = fopen(a->tmp, mode);
    if (!a->f) return sw__seterr(SW_ERR_IO, "%s: cannot write: %s", path, strerror(errno));
    return SW_OK;
}

int sw_atomic_commit(sw_atomic_file *a, int ok)
{
    if (!a->f) return SW_ERR_IO;
    int bad = ferror(a->f);
    if (fclose(a->f) != 0) bad = 1;
    a->f = NULL;
    if (!ok || bad || rename(a->tmp, a->path) != 0) {
        int e = errno;
        remove(a->tmp);
        if (!ok) return SW_ERR_IO;
        return sw__seterr(SW_ERR_IO, "%s: cannot write: %s", a->path, strerror(bad ? EIO : e));
    }
    return SW_OK;
}

int sw__read_whole(const char *path, size_t limit, char **out, size_t *len, int *err)
{
    *out = NULL;
    *len = 0;
    *err = 0;
    FILE *f = fopen(path, "rb");
    if (!f) {
        *err = errno;
        return SW__READ_OPEN;
    }
    size_t cap = 0, n = 0;
    char *buf = NULL;
    int why = 0;
    for (;;) {
        if (n + 1 >= cap) { /* room for one byte past the limit and the NUL */
            size_t ncap = cap ? 2 * cap : 65536;
            if (ncap > limit + 2) ncap = limit + 2;
            if (ncap <= cap) {
                why = SW__READ_LIMIT;
                break;
            }
            char *nb = realloc(buf, ncap);
            if (!nb) {
                why = SW__READ_NOMEM;
                break;
            }
            buf = nb;
            cap = ncap;
        }
        size_t got = fread(buf + n, 1, cap - n - 1, f);
        n += got;
        if (got == 0) break;
    }
    if (!why && ferror(f)) {
        why = SW__READ_ERROR;
        *err = errno;
    }
    fclose(f);
    if (!why && n > limit) why = SW__READ_LIMIT;
    if (why) {
        free(buf);
        return why;
    }
    buf[n] = '\0';
    *out = buf;
    *len = n;
    return 0;
}
