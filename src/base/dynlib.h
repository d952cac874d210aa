/* Loading an optional shared library on first use (base/dynlib.c).
 *
 * assimp, Ipopt and PLplot cost a process ~15 ms to map and relocate, and
 * most commands never call them (issue 18), so libsidewind does not link
 * them: each client keeps a table of typed function pointers
 * (`__typeof__(aiImportFile) *aiImportFile;`), described by an sw__dynsym
 * list, and calls sw__dynlib_load() before it uses the table.  The library
 * is opened by the SONAME CMake found at configure time (a compile
 * definition), once per process, thread-safely; a failure is kept and
 * reported the same way on every later call. */
#ifndef SIDEWIND_BASE_DYNLIB_H
#define SIDEWIND_BASE_DYNLIB_H

#include <stddef.h>

/* One symbol: its name and the address of the function-pointer field that
 * receives it. */
typedef struct {
    const char *name;
    void *slot;
} sw__dynsym;

/* For the X-macro lists: SW__DYNSYM(table, f) is the entry of field f of
 * table.  The name is macro-expanded first (plplot.h's plline is c_plline). */
#define SW__DYNSTR_(x) #x
#define SW__DYNSTR(x) SW__DYNSTR_(x)
#define SW__DYNSYM(table, f) {SW__DYNSTR(f), (void *)&(table).f},

typedef struct {
    const char *what;       /* for people: "assimp" */
    const char *soname;     /* for dlopen(): "libassimp.so.5" */
    const sw__dynsym *syms; /* what to resolve */
    size_t n_syms;
    int state;              /* 0 not tried, 1 loaded, -1 failed (set once, under a mutex) */
    char why[384];          /* dlerror()'s text when failed */
} sw__dynlib;

#define SW__DYNLIB_INIT(what, soname, syms) {(what), (soname), (syms), sizeof(syms) / sizeof((syms)[0]), 0, {0}}

/* Open lib and fill its table, the first time; SW_OK, or SW_ERR_IO with
 * "<purpose> needs <what> (<soname>), which could not be loaded: <why>"
 * (purpose: "reading OBJ meshes").  Safe to call from several threads
 * (the table is filled before any of them returns SW_OK). */
int sw__dynlib_load(sw__dynlib *lib, const char *purpose);

/* Tests only: forget what happened and use `soname` from now on (NULL: keep
 * the name), while no other thread uses the library; a library once
 * loaded stays mapped. */
void sw__dynlib_test_reset(sw__dynlib *lib, const char *soname);

#endif
