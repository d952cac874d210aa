/* The library's one random-number generator and Latin hypercube (not
 * installed).  splitmix64 gives a sequence fixed by its seed on every
 * platform (the C library's rand() is not), which is what makes a seed
 * reproduce an optimizer's history (src/optimize/) and a study's plan
 * (src/study/plan.c) bit for bit.  The callers own the seeding. */
#ifndef SIDEWIND_BASE_RNG_H
#define SIDEWIND_BASE_RNG_H

#include <stdint.h>

/* The next 64 random bits; advances *state. */
uint64_t sw__splitmix64(uint64_t *state);

/* A uniform double in [0, 1) from the top 53 bits of the next draw. */
double sw__unit_rand(uint64_t *state);

/* n Latin-hypercube points in [0, 1)^dim, out[k * dim + i] (each axis cut
 * in n strata, one point in each, the strata paired by an independent
 * Fisher-Yates shuffle per axis, axis by axis, then a uniform point inside
 * each stratum).  Returns 0, or -1 when out of memory (then out is
 * untouched and *state is not advanced). */
int sw__latin_hypercube(long n, int dim, uint64_t *state, double *out);

#endif
