/* sidewind: measured speeds, the model against them, and terrains fitted
 * to them (issue 14, docs/experiments.md).
 *
 * An experiments file holds one row per test condition: the design (a file,
 * or the embedded default), slope, motor speed, any design key overrides,
 * and what was measured: the mean speed, its standard deviation over the
 * trials, the number of trials, optionally the heading and a stuck flag.
 * It is CSV with a header or YAML (docs/experiments.md has both forms).
 *
 * sw_experiments_evaluate() puts the model beside every row on a terrain;
 * sw_terrain_fit() fits chosen terrain keys to the rows by weighted least
 * squares.  The library never prints; failures return an sw_status with the
 * message in sw_errmsg(), "file:line:column: message" for the file's rows. */
#ifndef SIDEWIND_EXPERIMENTS_H
#define SIDEWIND_EXPERIMENTS_H

#include <stddef.h>
#include <stdio.h>

#include "design.h"
#include "steady.h"
#include "terrain.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SW_EXPERIMENTS_MAX_ROWS 10000
#define SW_EXPERIMENT_MAX_OVERRIDES 16

typedef struct sw_experiment {
    int line;                /* line of the row in the file (1-based) */
    char design_path[1024];  /* as resolved (relative to the file's folder); "" = the embedded default */
    sw_design design;        /* the row's design: the file (or default), the overrides, slope, motor speed */
    int n_overrides;         /* design keys the row sets, in column order */
    char override_key[SW_EXPERIMENT_MAX_OVERRIDES][64];
    /* measured */
    double speed;            /* mean speed, m/s (0 for a stuck row) */
    double speed_sd;         /* standard deviation over the trials, m/s (>= 0) */
    int trials;              /* >= 1 */
    double heading;          /* rad, NaN when not measured */
    double heading_sd;       /* rad, NaN when not given: the heading is shown, not fitted */
    int stuck;               /* 1: measured stuck (speed 0) */
} sw_experiment;

typedef struct sw_experiments {
    char path[1024];         /* the file read */
    char sha256[65];         /* of its bytes, lower-case hex */
    size_t n;
    sw_experiment *row;      /* n rows (malloc'd; sw_experiments_free) */
} sw_experiments;

/* Read an experiments file (CSV if its first line is not YAML: a header
 * line of column names; YAML/JSON: a mapping with `rows:`).  Columns:
 *   design            design file (relative to the experiments file's folder); empty: the default
 *   slope_deg         slope of the wave plane (anchor.slope_deg), deg
 *   motor_rps         motor speed (motor.speed_rps), rev/s
 *   speed_mm_s        measured mean speed, mm/s (required)
 *   sd_mm_s           its standard deviation over the trials, mm/s (required, >= 0)
 *   trials            number of trials (default 1)
 *   heading_deg       measured heading, deg (optional)
 *   heading_sd_deg    its standard deviation; with it the heading is fitted too
 *   stuck             true/false or 1/0 (default: speed_mm_s == 0)
 *   any numeric design key ("rod.coils"), set on the row's design.
 * Status SW_ERR_IO, SW_ERR_PARSE (bad columns, values, a design that does
 * not load: "file:line:column: ...") or SW_ERR_RANGE. */
int sw_experiments_load(sw_experiments *out, const char *path);
void sw_experiments_free(sw_experiments *e);

/* The model beside one row. */
typedef struct sw_experiment_eval {
    int status;              /* of sw_steady_solve for the row */
    sw_steady_result model;  /* the steady state (NaN fields when status != SW_OK) */
    double sigma;            /* the row's scale: sd / sqrt(trials), m/s (stuck rows:
                              * docs/experiments.md) */
    double residual;         /* (model - measured) / sigma with the stuck rules below */
    double heading_residual; /* (heading model - measured) / heading sigma; NaN if not fitted */
    int verdict_ok;          /* 1: model and measurement agree on stuck / moving */
    int stick_slip;          /* 1: the robot can start but has no steady motion
                              * (status SW_ERR_NO_STEADY, model.stick_margin < 0):
                              * counted as moving at an unknown speed */
} sw_experiment_eval;

/* Solve every row on terrain t at resolution o (OpenMP, `threads`; 0: the
 * default) into out[0..e->n).  Residuals (docs/experiments.md):
 *   moving row, model moving:      (v - v_meas) / sigma
 *   moving row, model stuck:       (-V_w m/(m g) - v_meas) / sigma, m the stick margin, V_w the wave bound
 *   moving row, model stick-slip:  -v_meas / sigma
 *   stuck row,  model stuck:       0
 *   stuck row,  model moving:      v / sigma
 *   stuck row,  model stick-slip:  0 (the verdict disagrees)
 * so that the residual is continuous where the model starts to move.
 * Returns SW_OK when every row solved (or is stick-slip); else the first
 * failing row's status with its line in the message (out is filled for
 * every row). */
int sw_experiments_evaluate(const sw_experiments *e, const sw_terrain *t, const sw_model_options *o, int threads,
                            sw_experiment_eval *out);

/* chi^2 = sum of squared residuals (heading residuals included). */
double sw_experiments_chi2(const sw_experiments *e, const sw_experiment_eval *ev);
/* Number of residuals (rows plus fitted headings). */
size_t sw_experiments_residual_count(const sw_experiments *e);

/* ---- fitting a terrain ---------------------------------------------------- */

#define SW_FIT_MAX_KEYS 10

/* The terrain keys that can be fitted, by their terrain-file names:
 * zeta_N_per_cm3 (terrains on the generic set), coefficients (a terrain's
 * own set: one factor on all nine), C, gamma0_deg, lambda, rho_c_kg_per_m3,
 * dh_k, friction_angle_deg, wall_friction_deg, K0. */
size_t sw_fit_key_count(void);
const char *sw_fit_key(size_t i);

typedef enum { SW_FIT_LM = 0, SW_FIT_BOBYQA = 1 } sw_fit_method;

typedef struct sw_fit_options {
    unsigned version;        /* SW_FIT_OPTIONS_VERSION (start from SW_FIT_OPTIONS_INIT) */
    sw_model_options model;  /* resolution of every solve */
    sw_fit_method method;    /* local method: Levenberg-Marquardt (default) or NLopt's BOBYQA on chi^2 */
    int global;              /* 1: a global search first (NLopt DIRECT-L over the bounds) */
    int global_evals;        /* its budget of chi^2 evaluations; 0: 40 per key */
    int max_iter;            /* local iterations (LM) or chi^2 evaluations (BOBYQA) */
    double xtol;             /* stop when a step moves no key by more than xtol of its bounds' width */
    int threads;             /* OpenMP threads for the rows; 0: the default */
    /* progress: called after every chi^2 evaluation (may be NULL); a
     * nonzero return stops the fit with SW_ERR_INTERNAL ("stopped") */
    int (*progress)(void *ctx, int evaluations, double chi2);
    void *progress_ctx;
} sw_fit_options;

#define SW_FIT_OPTIONS_VERSION 1
#define SW_FIT_OPTIONS_INIT                                                                           \
    {.version = SW_FIT_OPTIONS_VERSION, .model = SW_MODEL_OPTIONS_INIT, .method = SW_FIT_LM, .global = 0, \
     .global_evals = 0, .max_iter = 100, .xtol = 1e-10, .threads = 0, .progress = NULL, .progress_ctx = NULL}

/* A key to fit, with bounds in file units (NaN: the defaults of
 * docs/experiments.md around the start value). */
typedef struct sw_fit_key_spec {
    char key[32];
    double lo, hi;
} sw_fit_key_spec;

typedef struct sw_fit_result {
    int n_keys;
    sw_fit_key_spec key[SW_FIT_MAX_KEYS]; /* the keys, with the bounds used */
    double start[SW_FIT_MAX_KEYS];        /* file units */
    double value[SW_FIT_MAX_KEYS];        /* fitted, file units */
    double se[SW_FIT_MAX_KEYS];           /* standard error from (J^T J)^-1; INFINITY: not determined;
                                           * NaN: a row changes regime at the optimum (regime_line) */
    int regime_line[SW_FIT_MAX_KEYS];     /* the line of a row whose model changes between stuck,
                                           * stick-slip and moving within the difference step of
                                           * the key at the optimum, else 0 */
    double corr[SW_FIT_MAX_KEYS][SW_FIT_MAX_KEYS];
    int at_bound[SW_FIT_MAX_KEYS];        /* -1 at the lower bound, +1 at the upper, 0 inside */
    double chi2, chi2_start;
    long dof;                             /* residuals - keys */
    int verdicts_ok, verdicts_total;      /* rows whose stuck/moving verdict the fit reproduces */
    int stuck_ok, stuck_total;            /* of them, the measured stuck rows */
    int iterations, evaluations;          /* chi^2 evaluations, each a solve of every row */
    int converged;                        /* 1: the local method met xtol (else max_iter) */
    char note[512];                       /* pairs the data cannot separate, keys at a bound, or "" */
    sw_terrain terrain;                   /* the start terrain with the fitted values */
    sw_experiment_eval *eval;             /* the rows at the fitted terrain (n rows, malloc'd) */
    size_t n_eval;
} sw_fit_result;

/* Fit keys[0..n_keys) of terrain `start` to the rows of e.  SW_ERR_INVALID
 * for an unknown key or one that does not apply (zeta_N_per_cm3 of a
 * terrain with its own coefficients), SW_ERR_RANGE for bad bounds or more
 * keys than residuals, SW_ERR_NO_STEADY when a row has no steady state at
 * the start.  sw_fit_result_free() releases out->eval. */
int sw_terrain_fit(sw_fit_result *out, const sw_experiments *e, const sw_terrain *start,
                   const sw_fit_key_spec *keys, int n_keys, const sw_fit_options *o);
void sw_fit_result_free(sw_fit_result *r);

/* Set the fitted terrain's source to its provenance (the experiments
 * file's name and sha256, the keys, chi^2/dof, the date `date` as Unix
 * time, the start terrain's name); then write it as sw_terrain_write_yaml
 * does, followed by comment lines with the standard errors and
 * correlations.  The file loads as any terrain file. */
int sw_fit_write_terrain(FILE *f, sw_fit_result *r, const sw_experiments *e, const char *start_name,
                         long long date);

#ifdef __cplusplus
}
#endif
#endif
