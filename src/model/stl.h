/* Internal to the mesh reader (src/model/mesh.c, stl.c): what stl.c knows
 * about STL files, and the reader's entry point that tests and benchmarks
 * use to compare the binary fast path with assimp. */
#ifndef SIDEWIND_MODEL_STL_H
#define SIDEWIND_MODEL_STL_H

#include <stddef.h>
#include <stdint.h>

#include "sidewind/mesh.h"

/* What a file is, decided from its size and first bytes (and, for the
 * formats that are not STL, its name). */
typedef enum {
    SW__MESH_STL_BINARY, /* size == 84 + 50 n */
    SW__MESH_STL_ASCII,  /* "solid" and text; checked by a scan */
    SW__MESH_OTHER       /* not STL, named like a format assimp reads */
} sw__mesh_kind;

/* Check the file before it is read: format, size, declared count (binary,
 * into *declared), facets and syntax (ASCII, count into *nfacet).  A file
 * that is neither kind of STL is SW__MESH_OTHER when other_ok, else refused
 * with the STL diagnosis (truncated, trailing data, not STL). */
int sw__stl_precheck(const char *path, int other_ok, sw__mesh_kind *kind, uint32_t *declared, size_t *nfacet);

/* Read the n facets of a binary STL that sw__stl_precheck accepted, without
 * assimp: the file's vertices in the file's order, times scale; the stored
 * normals are ignored (the winding gives the orientation); non-finite
 * coordinates refused.  On failure *out is empty. */
int sw__stl_read_binary(sw_mesh *out, const char *path, uint32_t n, double scale);

/* malloc for the reader's and the force's large arrays (free() frees
 * it).  A fresh process pays for the first touch of every page, ~10 us a
 * 4 kB page on the project's VM: 2 700 pages (~30 ms) for the 11 MB of
 * vertices of 154k facets, where reading the file takes 1 ms.  So arrays
 * from 256 kB up are asked for in transparent huge pages (2 MB, one fault
 * each) where the kernel offers them (madvise mode: on request). */
void *sw__mesh_alloc(size_t bytes);

/* sw_mesh_load_stl, with use_assimp = 1 reading a binary STL through assimp
 * as before the fast path (the same checks, the same triangles). */
int sw__mesh_load(sw_mesh *out, const char *path, double scale, int use_assimp);

#endif
