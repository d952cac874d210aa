/* Internal entry points of the steady-state solver (model/steady.c) beyond
 * the public sw_steady_solve: a solve warm-started from a neighbouring
 * case's result, for the engines that walk a grid of cases (study/sweep.c).
 * Internal to the library. */
#ifndef SIDEWIND_MODEL_STEADY_H
#define SIDEWIND_MODEL_STEADY_H

#include "sidewind/steady.h"

/* sw_steady_solve, with the moving state searched first by Newton from
 * start (a converged, moving result of a nearby design; NULL or any other
 * result: the cold route).  The stick test runs as in a cold solve, so the
 * verdict is the same; a moving state agrees with the cold solve's to the
 * polish of both (about 1e-12 relative: docs/model.md "Warm starts"). */
int sw__steady_solve_from(sw_steady_result *out, const sw_design *d, const sw_terrain *t,
                          const sw_model_options *opt, const sw_steady_result *start);

#endif
