/* The optional-library loader of base/dynlib.h: dlopen by SONAME, dlsym of
 * a symbol list into typed function pointers, once per library, under one
 * mutex.  A file of its own so that the three clients (assimp:
 * model/assimp.c, Ipopt: optimize/ipopt.c, PLplot: report/plot.c) share
 * one mechanism. */
#define _POSIX_C_SOURCE 200809L

#include "base/dynlib.h"

#include <dlfcn.h>
#include <pthread.h>
#include <stdio.h>
#include <string.h>

#include "base/internal.h"

/* dlsym's void * is copied into a function pointer's bytes (POSIX: the two
 * have one representation). */
_Static_assert(sizeof(void (*)(void)) == sizeof(void *), "function and data pointers differ in size");

static pthread_mutex_t dyn_lock = PTHREAD_MUTEX_INITIALIZER;

static void set_why(sw__dynlib *lib, const char *prefix, const char *text)
{
    snprintf(lib->why, sizeof lib->why, "%s%s", prefix, text && *text ? text : "no reason given");
}

/* Under dyn_lock: 1 loaded, -1 failed with lib->why set. */
static int open_resolve(sw__dynlib *lib)
{
    dlerror();
    void *h = dlopen(lib->soname, RTLD_NOW | RTLD_LOCAL);
    if (!h) {
        set_why(lib, "", dlerror());
        return -1;
    }
    for (size_t i = 0; i < lib->n_syms; i++) {
        dlerror();
        void *f = dlsym(h, lib->syms[i].name);
        if (!f) {
            char pre[96];
            snprintf(pre, sizeof pre, "no symbol %s: ", lib->syms[i].name);
            set_why(lib, pre, dlerror());
            dlclose(h);
            return -1;
        }
        memcpy(lib->syms[i].slot, &f, sizeof f);
    }
    return 1; /* never closed: the table points into it */
}

int sw__dynlib_load(sw__dynlib *lib, const char *purpose)
{
    /* a mutex on every call, not double-checked locking: the callers load
     * a mesh, a plot or a problem per call, and thread checkers follow it */
    pthread_mutex_lock(&dyn_lock);
    if (lib->state == 0) lib->state = open_resolve(lib);
    int s = lib->state;
    pthread_mutex_unlock(&dyn_lock);
    if (s > 0) return SW_OK;
    return sw__seterr(SW_ERR_IO, "%s needs %s (%s), which could not be loaded: %s", purpose, lib->what, lib->soname,
                      lib->why);
}

void sw__dynlib_test_reset(sw__dynlib *lib, const char *soname)
{
    pthread_mutex_lock(&dyn_lock);
    if (soname) lib->soname = soname;
    lib->why[0] = '\0';
    lib->state = 0;
    pthread_mutex_unlock(&dyn_lock);
}
