/* Internal entry points of the steady-state solver beyond the public
 * sw_steady_solve: a solve warm-started from a neighbouring case's result,
 * for the engines that walk a grid of cases (model/steady.c, used by
 * study/sweep.c); the stick test (model/stick.c); and the steady state of a
 * nearby problem predicted from a converged one (model/steady_step.c): one
 * Newton step of the implicit function theorem from the centre's state with
 * the centre's Jacobian, for the gradients of steady quantities in design
 * and terrain parameters (the optimizer's finite-difference stencils and
 * the sensitivities, docs/model.md "Gradients by the implicit function
 * theorem").  Internal to the library. */
#ifndef SIDEWIND_MODEL_STEADY_H
#define SIDEWIND_MODEL_STEADY_H

#include "model/cycle.h"
#include "sidewind/steady.h"

/* sw_steady_solve, with the moving state searched first by Newton from
 * start (a converged, moving result of a nearby design; NULL or any other
 * result: the cold route).  The stick test runs as in a cold solve, so the
 * verdict is the same; a moving state agrees with the cold solve's to the
 * polish of both (about 1e-12 relative: docs/model.md "Warm starts"). */
int sw__steady_solve_from(sw_steady_result *out, const sw_design *d, const sw_terrain *t,
                          const sw_model_options *opt, const sw_steady_result *start);

/* Step 2 of the solve, the stick test (model/stick.c): at rest height h,
 * the directions from th0, the vanishing speed eps; c at full resolution,
 * cc at the coarse one.  1 stuck, 0 moving, -1 no ride height near rest;
 * *worst is the largest push (N), along *best_dir. */
int sw__stick_verdict(sw__cycle *c, sw__cycle *cc, double h, double th0, int n_dir, double eps, double *worst,
                      double *best_dir);

/* ---- predictions (model/steady_step.c) ---- */


/* A converged moving steady state and the Jacobian of the force there. */
typedef struct sw__steady_lin {
    sw_steady_result centre; /* the solved state (sw_steady_solve) */
    double J[3][3];          /* dF_i / dx_k at it, x = (vx, vy, h): N s/m, N/m */
} sw__steady_lin;

/* Whether a solved state can be linearized: converged, moving, finite,
 * solved without a free yaw rate. */
int sw__steady_linearizable(const sw_steady_result *r, const sw_model_options *opt);
/* The Jacobian at centre (solved for d, t, opt): analytic where
 * model/cycle_jac.c has it, else forward differences.  SW_OK, or
 * SW_ERR_INVALID when the centre is not linearizable (the caller re-solves). */
int sw__steady_linearize(sw__steady_lin *out, const sw_design *d, const sw_terrain *t, const sw_model_options *opt,
                         const sw_steady_result *centre);
/* The steady state for (d, t) predicted from L (d, t validated by the
 * caller, near those of L): x = x0 - J0^-1 r(x0; d, t) and one chord step
 * more with J0 (model/steady_step.c), every quantity
 * then evaluated at x for (d, t) as sw_steady_solve does; the stick margin,
 * which needs the stick test, is the centre's.  Its error is second order
 * in the parameters' change and equal for opposite changes, so central
 * differences of predictions are the implicit function theorem's
 * derivative to O(h^2).  SW_OK, or an error (singular J0, no memory). */
int sw__steady_predict(sw_steady_result *out, const sw__steady_lin *L, const sw_design *d, const sw_terrain *t,
                       const sw_model_options *opt);

/* The result's quantities at state (vx, vy, h) with force e there
 * (model/steady.c's fill_result: power, moments, margins ...). */
void sw__steady_fill(sw__cycle *c, sw_steady_result *o, double vx, double vy, double h, const sw__cycle_out *e);

#endif
