/* The assimp function table of model/assimp.h and its loader: one file so
 * that the two users (mesh import, part-mesh export and import) share one
 * dlopen of the SONAME CMake found (SW_ASSIMP_SONAME, cmake/dynlib.cmake). */
#include "model/assimp.h"

#include "base/internal.h"

#ifndef SW_ASSIMP_SONAME
#error "SW_ASSIMP_SONAME: the build gives the SONAME of the assimp it found (cmake/dynlib.cmake)"
#endif

struct sw__assimp_fns sw__ai;

static const sw__dynsym ai_syms[] = {
#define SW__AI_SYM(f) SW__DYNSYM(sw__ai, f)
    SW__ASSIMP_FUNCTIONS(SW__AI_SYM)
#undef SW__AI_SYM
};

sw__dynlib sw__assimp_lib = SW__DYNLIB_INIT("assimp", SW_ASSIMP_SONAME, ai_syms);

int sw__assimp_need(const char *purpose) { return sw__dynlib_load(&sw__assimp_lib, purpose); }
