/* sidewind: the model against the paper's experiments (SPEC §8).
 *
 * sw_validate() runs the paper's two experiments on a design and terrain --
 * speed against slope (0-30 deg in 2.5 deg steps at 1.5 rev/s) and against
 * motor speed (0.5-3 rev/s in 0.5 rev/s steps at 15 deg) -- and applies the
 * rules of SPEC §8 to the curves: four findings, each holds or fails, plus
 * the wave bound.  A verdict holds only if it holds at the given resolution
 * and at twice it (n_phi, n_psi doubled), because a coarse grid can show a
 * maximum that converges away.  sw_validate_sensitivity() repeats the
 * findings with each assumed parameter 20 % lower and higher.
 *
 * The verdicts are data: a finding that fails is not an error.  The
 * functions return an error only when they cannot run (bad arguments or
 * options, a design or terrain that fails validation, out of memory, the
 * progress callback stopped the run).  The library never prints. */
#ifndef SIDEWIND_VALIDATE_H
#define SIDEWIND_VALIDATE_H

#include "design.h"
#include "terrain.h"
#include "steady.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SW_VALIDATE_FINDINGS 4
#define SW_VALIDATE_SLOPE_POINTS 13 /* 0, 2.5, ..., 30 deg at 1.5 rev/s */
#define SW_VALIDATE_MOTOR_POINTS 6  /* 0.5, 1, ..., 3 rev/s at 15 deg */
#define SW_VALIDATE_TEXT_MAX 320
#define SW_VALIDATE_SENS_MAX 32

/* Progress: fraction of the call's work done (0..1) and what runs now.
 * Called on the caller's thread, never concurrently; return nonzero to
 * stop (the call then returns SW_ERR_INTERNAL, "validation cancelled"). */
typedef int (*sw_validate_progress_fn)(double fraction, const char *what, void *payload);

typedef struct sw_validate_options {
    unsigned version;         /* SW_VALIDATE_OPTIONS_VERSION (start from SW_VALIDATE_OPTIONS_INIT) */
    sw_model_options model;   /* the base resolution and solver settings */
    int resolution_check;     /* 1: also run at twice n_phi and n_psi */
    int threads;              /* points solved in parallel; 0 = OpenMP's default */
    sw_validate_progress_fn progress; /* NULL: none */
    void *payload;
    /* If not NULL, called on each design the sensitivity derives (after
     * its change, before it is validated), with prepare_payload: a caller
     * with mass_g: auto passes a wrapper of sw_parts_resolve_mass (parts.h)
     * so that the mass follows the feet and the shell.  Nonzero: the row
     * is invalid, with the library's message. */
    int (*prepare)(sw_design *d, void *payload);
    void *prepare_payload;
} sw_validate_options;

#define SW_VALIDATE_OPTIONS_VERSION 1
#define SW_VALIDATE_OPTIONS_INIT                                                                  \
    {.version = SW_VALIDATE_OPTIONS_VERSION, .model = SW_MODEL_OPTIONS_INIT, .resolution_check = 1, .threads = 0, \
     .progress = NULL, .payload = NULL, .prepare = NULL, .prepare_payload = NULL}

/* One point of an experiment. */
typedef struct sw_validate_point {
    double slope;        /* theta, rad */
    double motor_rps;    /* rev/s */
    int status;          /* SW_OK (moving or stuck) or SW_ERR_NO_STEADY (r.message says why) */
    sw_steady_result r;  /* the solve: r.speed (0 when stuck, NaN without a steady
                          * state), r.stuck, r.converged, r.stick_margin (N), ... */
} sw_validate_point;

/* Both experiments at one resolution. */
typedef struct sw_validate_curves {
    sw_model_options model;  /* the resolution they were computed at */
    sw_validate_point slope[SW_VALIDATE_SLOPE_POINTS];
    sw_validate_point motor[SW_VALIDATE_MOTOR_POINTS];
} sw_validate_curves;

typedef struct sw_validate_finding {
    int id;             /* 1..4 as in SPEC §8; 0: the wave bound */
    const char *paper;  /* what the paper says (static text) */
    const char *rule;   /* the check applied to the curves (static text) */
    int holds;          /* 1: holds at the base resolution and, if checked, at twice it */
    int holds_base;     /* the verdict at the base resolution */
    int holds_fine;     /* at twice the resolution; -1 when not checked */
    char numbers[SW_VALIDATE_TEXT_MAX];      /* the model's numbers (base resolution) */
    char numbers_fine[SW_VALIDATE_TEXT_MAX]; /* at twice the resolution, "" when not
                                              * checked or when they read the same */
} sw_validate_finding;

typedef struct sw_validate_result {
    sw_validate_curves base;  /* at the options' resolution */
    sw_validate_curves fine;  /* at twice n_phi and n_psi (when resolution_checked) */
    int resolution_checked;
    sw_validate_finding findings[SW_VALIDATE_FINDINGS]; /* findings[i].id = i + 1 */
    sw_validate_finding wave_bound; /* id 0: no point exceeds L w cos(theta) cos(alpha)/(2 pi n) */
    int verdicts_changed;     /* findings (and bound) whose verdict differs between the resolutions */
} sw_validate_result;

/* Run both experiments on d (its slope and motor_rps are replaced point by
 * point; nothing else changes) on t and judge the findings.  *out is owned
 * by the caller.  SW_OK whatever the verdicts. */
int sw_validate(sw_validate_result *out, const sw_design *d, const sw_terrain *t,
                const sw_validate_options *o);

/* Judge the findings (and the bound) on the curves already in out->base
 * and, when out->resolution_checked, out->fine: fills findings[],
 * wave_bound and verdicts_changed.  sw_validate() ends with it; curves
 * filled by other means (measured speeds, an edited curve) can be judged
 * the same way.  The rules read each point's status, r.stuck, r.speed,
 * r.stick_margin, r.wave_bound and r.exceeds_wave_bound; d gives m g for
 * the stick margin's text. */
int sw_validate_judge(sw_validate_result *out, const sw_design *d);

/* ---- sensitivity: the findings with one assumed parameter changed ------- */

typedef enum {
    SW_SENS_OK = 0,      /* run: holds[] are the verdicts */
    SW_SENS_SKIPPED,     /* the base value is 0 (or the part is absent): nothing to scale */
    SW_SENS_INVALID      /* the varied design or terrain fails validation (message says why) */
} sw_sens_status;

typedef struct sw_validate_sens_row {
    const char *parameter; /* the file key ("anchor.foot_width_mm", "zeta_N_per_cm3",
                            * "coefficients" for a terrain's own set: a scale, base 1) */
    double change;         /* relative change: -0.2 or +0.2 */
    double base, varied;   /* the parameter in file units */
    sw_sens_status status;
    int holds[SW_VALIDATE_FINDINGS]; /* SW_SENS_OK: 1 holds, 0 fails; else -1 */
    char message[256];     /* why skipped or invalid; a note when the change cannot act */
} sw_validate_sens_row;

typedef struct sw_validate_sens_result {
    sw_model_options model;               /* the resolution used: the base one only */
    int base_holds[SW_VALIDATE_FINDINGS]; /* the unchanged design and terrain */
    int n_rows;
    sw_validate_sens_row rows[SW_VALIDATE_SENS_MAX];
} sw_validate_sens_result;

/* Vary each assumed parameter by -20 % and +20 %, one at a time, and record
 * which findings hold.  For speed each variant runs at the base resolution
 * only (o->resolution_check is ignored).  Design: anchor.foot_width_mm,
 * anchor.foot_below_axis_mm, anchor.foot_thickness_mm, mass_g,
 * shell.outer_diameter_mm; terrain: zeta (all nine coefficients with it),
 * C, gamma0_deg, lambda, rho_c_kg_per_m3, dh_k, wall_friction_deg,
 * friction_angle_deg (K0 follows it unless the terrain sets K0). */
int sw_validate_sensitivity(sw_validate_sens_result *out, const sw_design *d, const sw_terrain *t,
                            const sw_validate_options *o);

#ifdef __cplusplus
}
#endif
#endif
