/* sidewind: steady-state speed of the robot (SPEC §4). */
#ifndef SIDEWIND_STEADY_H
#define SIDEWIND_STEADY_H

#include <stddef.h>
#include "design.h"
#include "terrain.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Resolution and solver settings.  Start from SW_MODEL_OPTIONS_INIT: a
 * field added later then keeps its default in old code (libgit2 style),
 * and `version` tells the library which layout the caller compiled. */
typedef struct sw_model_options {
    unsigned version;  /* SW_MODEL_OPTIONS_VERSION */
    int n_phi;         /* samples of the wave phase (cycle x body) */
    int n_psi;         /* elements around the submerged arc of each ring */
    int n_dir;         /* directions of the stick test */
    int max_iter;      /* Newton iterations */
    double tol;        /* residual tolerance, fraction of m g */
    int body_only;     /* 1: the body tube alone, without the anchors (for the
                        * decomposition of SPEC §4 and §6; not a robot) */
    int yaw_free;      /* 1: a yaw rate is an unknown too, with <M_z> = 0
                        * (SPEC §4 --yaw free; docs/model.md); 0: no yaw */
} sw_model_options;

#define SW_MODEL_OPTIONS_VERSION 1
#define SW_MODEL_OPTIONS_INIT                                                                         \
    {.version = SW_MODEL_OPTIONS_VERSION, .n_phi = 96, .n_psi = 16, .n_dir = 24, .max_iter = 60, .tol = 1e-9, \
     .body_only = 0, .yaw_free = 0}

/* Largest resolution accepted (elements per force evaluation). */
#define SW_MAX_ELEMENTS ((size_t)20000000)

/* Range checks of the options; SW_ERR_LIMIT (with the memory estimate) for
 * resolutions beyond SW_MAX_ELEMENTS. */
int sw_model_options_validate(const sw_model_options *o);

/* The cycle-averaged force on the whole robot at a given state. */
typedef struct sw_cycle_force {
    double force[3];  /* <F>, N (gravity not included) */
    double power;     /* -<sum dF . v>, W */
    double sinkage;   /* depth of the shells' lowest point, m (<0: above sand) */
    double foot_depth;/* depth of the feet's lower edge, m */
    double moment[3]; /* <M> about the body's centre (X/2, 0, h), N m: roll (x), pitch (y), yaw (z) */
    size_t elements;  /* elements carrying force */
} sw_cycle_force;

/* Evaluate <F> at body velocity (vx, vy) (m/s) and ride height h (m). */
int sw_cycle_force_eval(sw_cycle_force *out, const sw_design *d, const sw_terrain *t,
                        const sw_model_options *opt, double vx, double vy, double h);

typedef struct sw_steady_result {
    int converged;         /* 1: a steady state was found (moving or stuck) */
    int stuck;             /* 1: the robot cannot start (speed 0) */
    double vx, vy;         /* axial, lateral speed, m/s */
    double speed;          /* m/s */
    double heading;        /* atan2(vy, vx), rad */
    double ride_height;    /* h, m */
    double sinkage;        /* m */
    double foot_depth;     /* m */
    double body_lengths_per_cycle; /* speed * T / axial length */
    double wave_bound;     /* m/s */
    int exceeds_wave_bound;
    double power;          /* W */
    double torque;         /* N m */
    double cost_of_transport;
    double torque_margin;  /* tau(omega) - P/omega, N m; NAN without motor line */
    double residual;       /* |<F> - (0, 0, m g)|, N */
    double roll_moment;    /* <M_x> of the sand about the body axis through its centre, N m
                            * (> 0 turns the wave plane's upper side towards +y) */
    double yaw_moment;     /* <M_z> about the vertical through the body's centre, N m
                            * (> 0 turns the heading counter-clockwise seen from above) */
    double yaw_rate;       /* rad/s (> 0 counter-clockwise); 0 unless yaw_free */
    double turning_radius; /* speed / |yaw_rate|, m; INFINITY for a yaw rate of 0 */
    double stick_margin;   /* stuck: min over directions of -<F>.u at V -> 0 (N, > 0);
                            * moving: minus the push in the first pushing
                            * direction found (< 0; not the largest push) */
    int iterations;
    int evaluations;       /* cycle-force evaluations */
    char message[256];     /* why not converged, or "" */
} sw_steady_result;

/* Solve the steady state.  Returns SW_OK when converged or stuck,
 * SW_ERR_NO_STEADY (with the reason in sw_errmsg() and out->message) when the
 * sand cannot carry the weight or the solver fails; then every quantity of
 * the state is NaN (never made up), wave_bound and residual stay, and so
 * does stick_margin (< 0) when the robot can start but no steady motion
 * exists (stick-slip). */
int sw_steady_solve(sw_steady_result *out, const sw_design *d, const sw_terrain *t,
                    const sw_model_options *opt);

#ifdef __cplusplus
}
#endif
#endif
