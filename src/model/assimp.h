/* assimp, loaded on first use (base/dynlib.h): the functions the mesh
 * readers (model/mesh.c) and the part-mesh files (parts/meshfile.c) call,
 * as a table of typed pointers.  Call sw__assimp_need() before using sw__ai. */
#ifndef SIDEWIND_MODEL_ASSIMP_H
#define SIDEWIND_MODEL_ASSIMP_H

#include <assimp/cexport.h>
#include <assimp/cimport.h>

#include "base/dynlib.h"

#define SW__ASSIMP_FUNCTIONS(X)                                                                                        \
    X(aiImportFile)                                                                                                    \
    X(aiImportFileEx)                                                                                                  \
    X(aiReleaseImport)                                                                                                 \
    X(aiGetErrorString)                                                                                                \
    X(aiIsExtensionSupported)                                                                                          \
    X(aiExportSceneEx)

struct sw__assimp_fns {
#define SW__AI_FIELD(f) __typeof__(f) *f;
    SW__ASSIMP_FUNCTIONS(SW__AI_FIELD)
#undef SW__AI_FIELD
};

/* Filled by sw__assimp_need(); call as sw__ai.aiImportFile(...). */
extern struct sw__assimp_fns sw__ai;
/* The loader's state (tests point it at another name: sw__dynlib_test_reset). */
extern sw__dynlib sw__assimp_lib;

/* SW_OK once assimp is loaded, else SW_ERR_IO "<purpose> needs assimp
 * (libassimp.so.N), which could not be loaded: ..." (base/dynlib.h). */
int sw__assimp_need(const char *purpose);

#endif
