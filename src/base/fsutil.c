/* File-system helpers shared by the modules that write outputs: mkdir -p,
 * reading a whole file, and the one output layer (sidewind/file.h): what a
 * target is, temporary files, the atomic writer. */
#define _GNU_SOURCE /* fopencookie */
#include <dirent.h>
#include <errno.h>
#include <fcntl.h>
#include <limits.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <time.h>
#include <unistd.h>

#include "base/internal.h"
#include "sidewind/file.h"
int sw__mkdir_p(const char *dir)
{
    char buf[4096];
    size_t n = strlen(dir);
    if (n == 0 || n >= sizeof buf) return sw__seterr(SW_ERR_WRITE, "output folder name '%s' is empty or too long", dir);
    memcpy(buf, dir, n + 1);
    for (size_t i = 1; i <= n; i++) {
        if (buf[i] != '/' && buf[i] != '\0') continue;
        char c = buf[i];
        buf[i] = '\0';
        struct stat sb;
        if (stat(buf, &sb) != 0) {
            if (mkdir(buf, 0777) != 0 && errno != EEXIST)
                return sw__seterr(SW_ERR_WRITE, "%s: cannot create the folder: %s", buf, strerror(errno));
        } else if (!S_ISDIR(sb.st_mode)) {
            return sw__seterr(SW_ERR_WRITE, "%s: exists and is not a folder", buf);
        }
        buf[i] = c;
    }
    return SW_OK;
}

/* ---- what an output path is (the table of sidewind/file.h) ---- */

/* The folder part of p ("." for a bare name, "/" for "/x"). */
static void dir_of(char *out, size_t cap, const char *p)
{
    const char *slash = strrchr(p, '/');
    if (!slash) snprintf(out, cap, ".");
    else if (slash == p) snprintf(out, cap, "/");
    else snprintf(out, cap, "%.*s", (int)(slash - p), p);
}

/* The link p may be followed: it is ours, or its folder's owner's (the
 * kernel's fs.protected_symlinks rule, here for every folder: a link that
 * another user planted in a shared folder is never followed). */
static int link_trusted(const char *p, const struct stat *sb)
{
    if (sb->st_uid == geteuid()) return 1;
    char d[4096];
    dir_of(d, sizeof d, p);
    struct stat ds;
    return stat(d, &ds) == 0 && ds.st_uid == sb->st_uid;
}

/* A link in /proc: 1 when it is this process's descriptor N (/proc/PID/fd/N,
 * which /dev/stdout and /dev/fd/N lead to), 2 for another /proc link
 * (opened in place), 0 otherwise.  Such links name what a descriptor holds
 * (a pipe, a deleted file), not a path that could be renamed over. */
static int proc_link(const char *p, int *fd)
{
    char d[4096], r[PATH_MAX], own[64];
    dir_of(d, sizeof d, p);
    if (!realpath(d, r) || strncmp(r, "/proc/", 6) != 0) return 0;
    snprintf(own, sizeof own, "/proc/%ld/fd", (long)getpid());
    const char *slash = strrchr(p, '/'), *base = slash ? slash + 1 : p;
    char *end = NULL;
    long n = strtol(base, &end, 10);
    if (strcmp(r, own) != 0 || end == base || *end || n < 0 || n > INT_MAX) return 2;
    *fd = (int)n;
    return 1;
}

static const char *special_kind(mode_t m)
{
    return S_ISBLK(m) ? "a block device" : S_ISSOCK(m) ? "a socket" : "a special file";
}

int sw__output_target(sw__out_target *t, const char *path)
{
    char cur[4096];
    size_t n = path ? strlen(path) : 0;
    if (n == 0 || n >= sizeof cur) return sw__seterr(SW_ERR_WRITE, "output file name is empty or too long");
    memcpy(cur, path, n + 1);
    t->exists = 0, t->fd = -1, t->mode = 0;
    for (int hop = 0;; hop++) {
        struct stat sb;
        int kind = SW__OUT_FILE;
        if (lstat(cur, &sb) != 0) {
            if (errno != ENOENT) return sw__seterr(SW_ERR_WRITE, "%s: cannot write: %s", cur, strerror(errno));
        } else if (S_ISREG(sb.st_mode)) {
            t->exists = 1, t->mode = (unsigned)(sb.st_mode & 0777);
        } else if (S_ISDIR(sb.st_mode)) {
            return sw__seterr(SW_ERR_WRITE, "%s: is a folder, not a file", cur);
        } else if (S_ISCHR(sb.st_mode) || S_ISFIFO(sb.st_mode)) {
            kind = SW__OUT_DEVICE;
        } else if (!S_ISLNK(sb.st_mode)) {
            return sw__seterr(SW_ERR_WRITE, "%s: is %s; not written", cur, special_kind(sb.st_mode));
        } else {
            if (hop >= 40) return sw__seterr(SW_ERR_WRITE, "%s: too many levels of symbolic links", path);
            if (!link_trusted(cur, &sb))
                return sw__seterr(SW_ERR_WRITE, "%s: is a symbolic link of another user (uid %ld); not followed", cur,
                                  (long)sb.st_uid);
            int pk = proc_link(cur, &t->fd);
            if (pk) {
                t->kind = pk == 1 ? SW__OUT_DUP : SW__OUT_PROC;
                snprintf(t->path, sizeof t->path, "%s", pk == 1 ? path : cur);
                return SW_OK;
            }
            char to[4096];
            ssize_t k = readlink(cur, to, sizeof to - 1);
            if (k < 0) return sw__seterr(SW_ERR_WRITE, "%s: cannot read the link: %s", cur, strerror(errno));
            to[k] = '\0';
            char d[4096], next[4096];
            dir_of(d, sizeof d, cur);
            int w = to[0] == '/' ? snprintf(next, sizeof next, "%s", to) : snprintf(next, sizeof next, "%s/%s", d, to);
            if (w < 0 || (size_t)w >= sizeof next) return sw__seterr(SW_ERR_WRITE, "%s: link target too long", cur);
            memcpy(cur, next, (size_t)w + 1);
            continue;
        }
        t->kind = kind;
        memcpy(t->path, cur, strlen(cur) + 1);
        return SW_OK;
    }
}

/* ---- temporary files ---- */

static atomic_uint tmp_counter;

/* Eight letters and digits (62^8 names) from the kernel's random source,
 * so that nobody can plant a link at the name in advance; if it has none
 * (getrandom cannot fail for 8 bytes once the pool is ready), the clock,
 * the pid and a counter, mixed (splitmix64's finaliser). */
static void random_suffix(char out[9])
{
    static const char abc[] = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    unsigned char r[8];
    if (getrandom(r, sizeof r, GRND_NONBLOCK) != (ssize_t)sizeof r) {
        struct timespec ts;
        clock_gettime(CLOCK_REALTIME, &ts);
        uint64_t x = (uint64_t)ts.tv_nsec ^ ((uint64_t)ts.tv_sec << 30) ^ ((uint64_t)getpid() << 12) ^
                     ((uint64_t)atomic_fetch_add(&tmp_counter, 1u) << 48);
        x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9u;
        x = (x ^ (x >> 27)) * 0x94d049bb133111ebu;
        x ^= x >> 31;
        for (int i = 0; i < 8; i++) r[i] = (unsigned char)(x >> (8 * i));
    }
    for (int i = 0; i < 8; i++) out[i] = abc[r[i] % 62];
    out[8] = '\0';
}

/* Every step of the output layer that the system can refuse (creating or
 * opening the file, each write, the fsync, each link and rename) first
 * asks io_fault(): 0, or the errno the tests armed it to fail with
 * (sw__fault_io, base/alloc.c's countdown). */
#define io_fault() sw__fault_io_hit()

/* The one place that names temporary files: "dir/.stem.tmp-XXXXXXXX.ext"
 * for "dir/stem.ext" (the extension kept, for writers that pick the format
 * by it). */
int sw__temp_create(int *fd, char *out, size_t cap, const char *target)
{
    *fd = -1;
    const char *slash = strrchr(target, '/'), *base = slash ? slash + 1 : target;
    const char *dot = strrchr(base, '.');
    if (dot == base) dot = NULL; /* ".name": no extension */
    size_t dl = (size_t)(base - target), bl = dot ? (size_t)(dot - base) : strlen(base);
    for (int attempt = 0; attempt < 100; attempt++) {
        char sfx[9];
        random_suffix(sfx);
        int w = snprintf(out, cap, "%.*s.%.*s.tmp-%s%s", (int)dl, target, (int)bl, base, sfx, dot ? dot : "");
        if (w < 0 || (size_t)w >= cap) return sw__seterr(SW_ERR_WRITE, "%s: file name too long", target);
        *fd = io_fault() ? -1 : open(out, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
        if (*fd >= 0) return SW_OK;
        if (errno != EEXIST) break;
    }
    int e = errno;
    out[0] = '\0';
    return sw__seterr(SW_ERR_WRITE, "%s: cannot write there: %s", target, strerror(e));
}

/* The temporary files of `target` that a killed writer left (the names of
 * sw__temp_create, with SQLite's "-journal", "-wal", "-shm" after them):
 * removed.  Only for a caller that holds the target's lock (sw__lock_take),
 * so that no live writer's file is among them.  Returns how many. */
int sw__temp_sweep(const char *target)
{
    char dir[4096];
    const char *slash = strrchr(target, '/'), *base = slash ? slash + 1 : target;
    const char *dot = strrchr(base, '.');
    if (dot == base) dot = NULL;
    size_t dl = (size_t)(base - target), bl = dot ? (size_t)(dot - base) : strlen(base);
    if (dl >= sizeof dir) return 0;
    if (dl) memcpy(dir, target, dl);
    else dir[dl++] = '.', dir[dl++] = '/';
    dir[dl] = '\0';
    DIR *d = opendir(dir);
    if (!d) return 0;
    char prefix[600];
    int pl = snprintf(prefix, sizeof prefix, ".%.*s.tmp-", (int)bl, base);
    const char *ext = dot ? dot : "";
    size_t el = strlen(ext);
    int n = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        const char *nm = e->d_name;
        if (pl <= 0 || (size_t)pl >= sizeof prefix || strncmp(nm, prefix, (size_t)pl)) continue;
        const char *r = nm + pl;
        int ok = 1;
        for (int i = 0; i < 8 && ok; i++) /* stops at the first other character (the NUL of a short name) */
            if (!((r[i] >= 'a' && r[i] <= 'z') || (r[i] >= 'A' && r[i] <= 'Z') || (r[i] >= '0' && r[i] <= '9'))) ok = 0;
        if (!ok || strncmp(r + 8, ext, el)) continue;
        const char *tail = r + 8 + el;
        if (*tail && strcmp(tail, "-journal") && strcmp(tail, "-wal") && strcmp(tail, "-shm")) continue;
        char p[4400];
        snprintf(p, sizeof p, "%s%s", dir, nm);
        struct stat sb;
        if (lstat(p, &sb) == 0 && S_ISREG(sb.st_mode) && unlink(p) == 0) n++;
    }
    closedir(d);
    return n;
}

/* ---- the atomic writer ---- */

/* The stream's descriptor and its first error: a stdio stream forgets
 * errno once it has discarded its buffer, and the reason ("No space left
 * on device") is what the user needs. */
typedef struct out_state {
    int fd, err, regular;
} out_state;

static ssize_t os_write(void *c, const char *buf, size_t n)
{
    out_state *o = c;
    size_t done = 0;
    while (done < n) {
        ssize_t w = io_fault() ? -1 : write(o->fd, buf + done, n - done);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) {
            if (!o->err) o->err = w < 0 ? errno : EIO;
            break;
        }
        done += (size_t)w;
    }
    return (ssize_t)done; /* short: the stream sets its error flag */
}

static int os_seek(void *c, off64_t *off, int whence)
{
    off_t r = lseek(((out_state *)c)->fd, (off_t)*off, whence);
    if (r < 0) return -1;
    *off = (off64_t)r;
    return 0;
}

static int os_close(void *c)
{
    out_state *o = c;
    int r = o->fd >= 0 ? close(o->fd) : 0;
    if (r != 0 && !o->err) o->err = errno;
    o->fd = -1;
    return r ? -1 : 0;
}

int sw_atomic_open_in(sw_atomic_file *a, const char *dir, const char *name)
{
    char path[4096];
    int n = snprintf(path, sizeof path, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= sizeof path) return sw__seterr(SW_ERR_WRITE, "%s/%s: path too long", dir, name);
    return sw_atomic_open(a, path, "w");
}

/* The descriptor to write target t through (temporary name into a->tmp). */
static int open_target(int *fd, sw_atomic_file *a, const sw__out_target *t)
{
    a->tmp[0] = '\0';
    if (t->kind == SW__OUT_FILE) {
        int st = sw__temp_create(fd, a->tmp, sizeof a->tmp, t->path);
        if (!st && t->exists) (void)fchmod(*fd, (mode_t)t->mode); /* as cp onto a file: its permissions stay */
        return st;
    }
    if (t->kind == SW__OUT_DUP) *fd = fcntl(t->fd, F_DUPFD_CLOEXEC, 0);
    else if (io_fault()) *fd = -1;
    else *fd = open(t->path, O_WRONLY | O_TRUNC | O_NOCTTY | O_CLOEXEC | (t->kind == SW__OUT_DEVICE ? O_NOFOLLOW : 0));
    return *fd < 0 ? sw__seterr(SW_ERR_WRITE, "%s: cannot write: %s", t->path, strerror(errno)) : SW_OK;
}

int sw_atomic_open(sw_atomic_file *a, const char *path, const char *mode)
{
    (void)mode; /* text and binary are the same on POSIX */
    a->f = NULL;
    a->state = NULL;
    a->path[0] = a->tmp[0] = '\0';
    sw__out_target t;
    int st = sw__output_target(&t, path);
    if (st) return st;
    /* the name renamed over, or, written in place, the name given (for messages) */
    const char *name = t.kind == SW__OUT_FILE ? t.path : path;
    memcpy(a->path, name, strlen(name) + 1);
    int fd = -1;
    if ((st = open_target(&fd, a, &t))) return st;
    out_state *o = sw__malloc(sizeof *o);
    cookie_io_functions_t io = {.write = os_write, .seek = os_seek, .close = os_close};
    if (o) *o = (out_state){.fd = fd, .regular = t.kind == SW__OUT_FILE};
    a->f = o ? fopencookie(o, "w", io) : NULL;
    if (!a->f) {
        close(fd);
        if (a->tmp[0]) unlink(a->tmp);
        free(o);
        return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", a->path);
    }
    a->state = o;
    return SW_OK;
}

/* sw_atomic_commit in two steps, for outputs that are replaced together
 * (sw__out_set): finish (flush, fsync, close; the temporary file kept,
 * SW_OK or the reason, the temporary removed), then publish (rename over
 * the target) or discard (remove the temporary).  A file written in place
 * has no temporary: finish is its write. */
static void atomic_discard(sw_atomic_file *a);
static int atomic_finish(sw_atomic_file *a, int ok)
{
    if (!a->f) return SW_ERR_WRITE;
    out_state *o = a->state;
    int e = 0;
    if (fflush(a->f) != 0 || ferror(a->f)) e = o->err ? o->err : EIO;
    if (!e && ok && o->regular && (io_fault() || fsync(o->fd) != 0)) e = errno; /* the bytes on disk before the name */
    if (fclose(a->f) != 0 && !e) e = o->err ? o->err : EIO;
    a->f = NULL;
    a->state = NULL;
    free(o);
    if (ok && !e) return SW_OK;
    atomic_discard(a);
    if (!e) return SW_ERR_WRITE; /* given up by the caller, the stream fine: the caller's reason stands */
    return sw__seterr(SW_ERR_WRITE, "%s: cannot write: %s", a->path, strerror(e));
}

static int atomic_publish(sw_atomic_file *a)
{
    if (a->tmp[0] && (io_fault() || rename(a->tmp, a->path) != 0)) {
        int e = errno;
        atomic_discard(a);
        return sw__seterr(SW_ERR_WRITE, "%s: cannot write: %s", a->path, strerror(e));
    }
    a->tmp[0] = '\0';
    return SW_OK;
}

/* The temporary names of n finished files renamed over their targets as
 * one: each existing target is first kept under a second name
 * (".NAME.old-XXXXXXXX": a hard link, or, on a file system without them,
 * the old file moved there), and if a rename fails, those already made are
 * undone from the kept names (new files where there were none are
 * removed), so that the folder holds all the new files or all the old
 * ones.  The last file's old target (a manifest that says the folder is
 * complete: parts.json, optimize's summary.json) goes before the first
 * rename, so that a kill between the renames leaves no old manifest over
 * new files.  Only a
 * second failure while undoing (or a kill between the renames) can leave a
 * mix; the message then says which. */
enum { KEEP_NONE, KEEP_LINK, KEEP_MOVED };
typedef struct kept {
    char name[4200];   /* the old file's second name; "" when none */
    int how, renamed;  /* KEEP_*; 1 once the new file is in place */
} kept;
static int keep_old(const char *path, char *keep, size_t cap, int *how)
{
    *how = KEEP_NONE;
    const char *slash = strrchr(path, '/'), *base = slash ? slash + 1 : path;
    for (int attempt = 0; attempt < 100; attempt++) {
        char sfx[9];
        random_suffix(sfx);
        snprintf(keep, cap, "%.*s.%s.old-%s", (int)(base - path), path, base, sfx);
        int e = io_fault();
        if (!e && link(path, keep) == 0) {
            *how = KEEP_LINK;
            return SW_OK;
        }
        if (!e) e = errno;
        if (e == EEXIST) continue;
        /* no hard links here (vfat, some network and FUSE file systems,
         * protected_hardlinks): the old file moved aside instead */
        if ((e == EPERM || e == ENOTSUP || e == EOPNOTSUPP || e == ENOSYS || e == EMLINK || e == EXDEV) &&
            rename(path, keep) == 0) {
            *how = KEEP_MOVED;
            return SW_OK;
        }
        keep[0] = '\0';
        return sw__seterr(SW_ERR_WRITE, "%s: cannot write: %s", path, strerror(e));
    }
    keep[0] = '\0';
    return sw__seterr(SW_ERR_WRITE, "%s: cannot write: no free name beside it", path);
}

static int publish_all(sw_atomic_file *a, int n)
{
    int st = SW_OK;
    kept *k = sw__calloc((size_t)(n > 0 ? n : 1), sizeof *k);
    if (!k) {
        for (int i = 0; i < n; i++) atomic_discard(&a[i]);
        return sw__seterr(SW_ERR_NOMEM, "out of memory publishing %d files", n);
    }
    for (int i = 0; i < n && !st; i++) {
        struct stat sb;
        if (!a[i].tmp[0] || lstat(a[i].path, &sb) != 0 || !S_ISREG(sb.st_mode)) continue;
        st = keep_old(a[i].path, k[i].name, sizeof k[i].name, &k[i].how);
    }
    int gone_last = 0; /* the last file's old target removed (kept under its second name) */
    if (!st && n > 0 && k[n - 1].how == KEEP_LINK) {
        if (unlink(a[n - 1].path) == 0) gone_last = 1;
        else st = sw__seterr(SW_ERR_WRITE, "%s: cannot write: %s", a[n - 1].path, strerror(errno));
    }
    for (int i = 0; i < n && !st; i++) {
        if (!a[i].tmp[0]) continue; /* written in place: nothing to rename */
        if (io_fault() || rename(a[i].tmp, a[i].path) != 0) {
            st = sw__seterr(SW_ERR_WRITE, "%s: cannot write: %s", a[i].path, strerror(errno));
            break;
        }
        a[i].tmp[0] = '\0';
        k[i].renamed = 1;
    }
    if (st) { /* undo: the old files back, the new ones where there were none removed */
        char msg[1200];
        snprintf(msg, sizeof msg, "%s", sw_errmsg());
        int mixed = 0;
        for (int i = 0; i < n; i++) {
            int away = k[i].renamed || k[i].how == KEEP_MOVED || (gone_last && i == n - 1); /* the old one not in place */
            if (!away) continue; /* untouched (its link, if any, is removed below) */
            int ok = k[i].how != KEEP_NONE ? rename(k[i].name, a[i].path) == 0 /* the old one back */
                                           : unlink(a[i].path) == 0;        /* a new file where there was none */
            if (ok) k[i].name[0] = '\0';
            else mixed = 1;
        }
        if (mixed) sw__seterr(SW_ERR_WRITE, "%s (and putting the old files back failed: the folder mixes old and new)", msg);
        for (int i = 0; i < n; i++) atomic_discard(&a[i]);
    }
    for (int i = 0; i < n; i++)
        if (k[i].name[0]) unlink(k[i].name);
    free(k);
    return st;
}

/* ---- a set of outputs published together ---- */

struct sw__out_set {
    pthread_mutex_t mu;
    sw_atomic_file *a;
    int n, cap;
};

int sw__out_set_new(sw__out_set **out)
{
    *out = sw__calloc(1, sizeof **out);
    if (!*out) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    pthread_mutex_init(&(*out)->mu, NULL);
    return SW_OK;
}

int sw__out_set_finish(sw__out_set *s, sw_atomic_file *a, int ok)
{
    int st = atomic_finish(a, ok);
    if (st || !a->tmp[0]) return st; /* failed (its temporary removed), or written in place */
    pthread_mutex_lock(&s->mu);
    if (s->n == s->cap) {
        int nc = s->cap ? 2 * s->cap : 16;
        sw_atomic_file *g = sw__realloc(s->a, (size_t)nc * sizeof *g);
        if (g) s->a = g, s->cap = nc;
    }
    if (s->n < s->cap) s->a[s->n++] = *a;
    else st = -1;
    pthread_mutex_unlock(&s->mu);
    if (st) {
        atomic_discard(a);
        return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", a->path);
    }
    return SW_OK;
}

int sw__out_set_publish(sw__out_set *s)
{
    int st = publish_all(s->a, s->n); /* the last file handed in (a manifest) removed first */
    s->n = 0; /* renamed, or discarded */
    return st;
}

void sw__out_set_free(sw__out_set *s)
{
    if (!s) return;
    for (int i = 0; i < s->n; i++) atomic_discard(&s->a[i]);
    free(s->a);
    pthread_mutex_destroy(&s->mu);
    free(s);
}

static void atomic_discard(sw_atomic_file *a)
{
    if (a->tmp[0]) unlink(a->tmp);
    a->tmp[0] = '\0';
}

int sw_atomic_commit(sw_atomic_file *a, int ok)
{
    int st = atomic_finish(a, ok);
    return st ? st : atomic_publish(a);
}

int sw_atomic_check(const char *path)
{
    sw__out_target t;
    int st = sw__output_target(&t, path);
    if (st) return st;
    if (t.kind == SW__OUT_DUP) {
        int fl = fcntl(t.fd, F_GETFL);
        if (fl < 0 || (fl & O_ACCMODE) == O_RDONLY)
            return sw__seterr(SW_ERR_WRITE, "%s: cannot write: %s", path, strerror(fl < 0 ? errno : EBADF));
        return SW_OK;
    }
    if (t.kind != SW__OUT_FILE) {
        /* a FIFO is not opened: its reader would see the end of the data */
        struct stat sb;
        if (stat(t.path, &sb) == 0 && S_ISFIFO(sb.st_mode)) return SW_OK;
        int fd = open(t.path, O_WRONLY | O_NONBLOCK | O_NOCTTY | O_CLOEXEC);
        if (fd < 0 && errno != ENXIO) return sw__seterr(SW_ERR_WRITE, "%s: cannot write: %s", t.path, strerror(errno));
        if (fd >= 0) close(fd);
        return SW_OK;
    }
    char tmp[4200];
    int fd;
    if ((st = sw__temp_create(&fd, tmp, sizeof tmp, t.path))) return st;
    close(fd);
    unlink(tmp);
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
            char *nb = sw__realloc(buf, ncap);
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

/* ---- the writer's lock -------------------------------------------------------------- */

/* Held locks of this process: POSIX record locks do not exclude the
 * process holding them, so a second writer in the same process (two
 * threads of a program, a Python session) is found here. */
static pthread_mutex_t lock_mu = PTHREAD_MUTEX_INITIALIZER;
static struct {
    dev_t dev;
    ino_t ino;
} held[16];
static int n_held;

static int held_find(const struct stat *st)
{
    for (int i = 0; i < n_held; i++)
        if (held[i].dev == st->st_dev && held[i].ino == st->st_ino) return i;
    return -1;
}

int sw__lock_take(sw__lock *l, const char *path)
{
    l->fd = -1;
    if ((size_t)snprintf(l->path, sizeof l->path, "%s.lock", path) >= sizeof l->path)
        return sw__seterr(SW_ERR_LIMIT, "%s: the path is too long", path);
    for (int tries = 0; tries < 16; tries++) {
        int fd = open(l->path, O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
        if (fd < 0)
            return sw__seterr(SW_ERR_WRITE, "%s: cannot make its lock file %s: %s", path, l->path, strerror(errno));
        struct stat a, b;
        pthread_mutex_lock(&lock_mu);
        int mine = fstat(fd, &a) == 0 && held_find(&a) >= 0;
        pthread_mutex_unlock(&lock_mu);
        struct flock fl = {.l_type = F_WRLCK, .l_whence = SEEK_SET};
        if (mine || fcntl(fd, F_SETLK, &fl) < 0) {
            int e = mine ? EAGAIN : errno;
            long pid = mine ? (long)getpid() : 0;
            struct flock q = {.l_type = F_WRLCK, .l_whence = SEEK_SET};
            if (!mine && (e == EACCES || e == EAGAIN) && fcntl(fd, F_GETLK, &q) == 0 && q.l_type != F_UNLCK)
                pid = (long)q.l_pid;
            close(fd);
            if (e == EACCES || e == EAGAIN)
                return sw__seterr(SW_ERR_WRITE,
                                  "%s is in use by process %ld (a study writing it): wait for it to finish, or use "
                                  "another database",
                                  path, pid);
            return sw__seterr(SW_ERR_WRITE, "%s: cannot lock %s: %s", path, l->path, strerror(e));
        }
        /* the last holder removes the file as it lets go: a lock taken on
         * the file it removed locks nothing; take the new one */
        if (stat(l->path, &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino) {
            pthread_mutex_lock(&lock_mu);
            int room = n_held < (int)(sizeof held / sizeof held[0]);
            if (room) {
                held[n_held].dev = a.st_dev;
                held[n_held].ino = a.st_ino;
                n_held++;
            }
            pthread_mutex_unlock(&lock_mu);
            if (!room) {
                close(fd);
                return sw__seterr(SW_ERR_LIMIT, "%s: more than 16 databases written at once", path);
            }
            char pid[32];
            int n = snprintf(pid, sizeof pid, "%ld\n", (long)getpid());
            if (ftruncate(fd, 0) == 0) { /* the pid: a courtesy to a reader of the file */
                ssize_t w = write(fd, pid, (size_t)n);
                (void)w;
            }
            l->fd = fd;
            return SW_OK;
        }
        close(fd);
    }
    return sw__seterr(SW_ERR_WRITE, "%s: its lock file %s keeps changing", path, l->path);
}

void sw__lock_release(sw__lock *l)
{
    if (!l || l->fd < 0) return;
    struct stat a;
    if (fstat(l->fd, &a) == 0) {
        pthread_mutex_lock(&lock_mu);
        int i = held_find(&a);
        if (i >= 0) held[i] = held[--n_held];
        pthread_mutex_unlock(&lock_mu);
    }
    unlink(l->path); /* while held: a writer waiting on it sees it gone and makes a new one */
    close(l->fd);
    l->fd = -1;
}

