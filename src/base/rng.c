/* The random numbers of the library: splitmix64 and the Latin hypercube
 * built on it (base/rng.h).  A file of its own because the optimizer
 * (src/optimize/search.c) and the study plans (src/study/plan.c) both draw
 * from it and must draw the same sequence for a seed; it depends on
 * nothing but the C library and the library's allocator. */
#include <stdlib.h>

#include "base/internal.h"
#include "base/rng.h"

uint64_t sw__splitmix64(uint64_t *state)
{
    uint64_t z = (*state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

double sw__unit_rand(uint64_t *state) { return (double)(sw__splitmix64(state) >> 11) * (1.0 / 9007199254740992.0); }

int sw__latin_hypercube(long n, int dim, uint64_t *state, double *out)
{
    long *perm = sw__malloc((size_t)(n > 0 ? n : 1) * sizeof *perm);
    if (!perm) return -1;
    for (int i = 0; i < dim; i++) {
        for (long k = 0; k < n; k++) perm[k] = k;
        for (long k = n - 1; k > 0; k--) {
            long j = (long)(sw__splitmix64(state) % (uint64_t)(k + 1));
            long t = perm[k];
            perm[k] = perm[j];
            perm[j] = t;
        }
        for (long k = 0; k < n; k++) out[(size_t)k * (size_t)dim + (size_t)i] = ((double)perm[k] + sw__unit_rand(state)) / (double)n;
    }
    free(perm);
    return 0;
}
