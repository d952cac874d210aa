/* What the C unit tests share (include after <cmocka.h>, with
 * _POSIX_C_SOURCE 200809L defined first: mkdtemp, lstat): a closeness check
 * that names the quantity, and a temporary folder per test program that is
 * removed with everything in it.  A header of its own so that each test
 * program does not carry its own copy. */
#ifndef SW_TESTUTIL_H
#define SW_TESTUTIL_H

#include <dirent.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

/* |got - want| <= tol (absolute), else the test fails naming `what`. */
#define CHECK_CLOSE(got, want, tol, what)                                                                  \
    do {                                                                                                   \
        double g_ = (got), w_ = (want), t_ = (tol);                                                        \
        if (!(fabs(g_ - w_) <= t_))                                                                        \
            fail_msg("%s: got %.12g, want %.12g (|diff| %.3g > tol %.3g)", what, g_, w_, fabs(g_ - w_), t_); \
    } while (0)

/* |got - want| <= rel max(1, |want|), else the test fails naming `what`. */
static inline void sw_test_near(double got, double want, double rel, const char *what)
{
    double tol = rel * fmax(1.0, fabs(want));
    if (!(fabs(got - want) <= tol)) fail_msg("%s: %.12g, expected %.12g (tolerance %.3g)", what, got, want, tol);
}

/* A new folder $TMPDIR/sw_<name>.XXXXXX into dir[cap]; 0, or -1. */
static inline int sw_test_mkdtemp(char *dir, size_t cap, const char *name)
{
    const char *base = getenv("TMPDIR");
    snprintf(dir, cap, "%s/sw_%s.XXXXXX", base && *base ? base : "/tmp", name);
    return mkdtemp(dir) ? 0 : -1;
}

/* Remove path and, if it is a folder, everything in it (no symlink followed). */
static inline void sw_test_rm_rf(const char *path)
{
    struct stat st;
    if (lstat(path, &st) != 0) return;
    if (S_ISDIR(st.st_mode)) {
        DIR *d = opendir(path);
        struct dirent *e;
        while (d && (e = readdir(d))) {
            if (!strcmp(e->d_name, ".") || !strcmp(e->d_name, "..")) continue;
            char p[1300]; /* a folder of the tests' own: short paths */
            if (snprintf(p, sizeof p, "%s/%.255s", path, e->d_name) < (int)sizeof p) sw_test_rm_rf(p);
        }
        if (d) closedir(d);
        rmdir(path);
    } else {
        unlink(path);
    }
}

#endif
