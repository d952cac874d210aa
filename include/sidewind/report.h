/* sidewind: an HTML report comparing candidate designs (issue 5).
 *
 * A report holds candidate designs, terrains (default: glass-beads-1mm),
 * optimization studies (folders written by sw_opt_write / `sidewind
 * optimize`) and the parts manifests found for the designs (parts.json of
 * sw_parts_export / `sidewind export`).  sw_report_compute() solves the
 * steady state of every candidate on every terrain and the sweeps behind the
 * plots (in parallel, OpenMP), draws the plots (PLplot's svg device),
 * renders the parts and runs the paper's experiments on the first candidate
 * and terrain (sw_validate: the section "Against the paper");
 * sw_report_save() writes one self-contained HTML file (inline SVG and PNG,
 * inline styles, no script, nothing loaded from anywhere) atomically.
 * docs/report.md describes the page.
 *
 * The numbers of the results tables are those of `sidewind eval --json`
 * for the same design, terrain and resolution: each cell carries the JSON
 * key and the value as eval prints it (data-key, data-value).
 *
 * The library never prints; failures return an sw_status with the message
 * in sw_errmsg(). */
#ifndef SIDEWIND_REPORT_H
#define SIDEWIND_REPORT_H

#include <stddef.h>
#include <stdio.h>

#include "design.h"
#include "steady.h"
#include "terrain.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SW_REPORT_MAX_DESIGNS 16
#define SW_REPORT_MAX_TERRAINS 8
#define SW_REPORT_MAX_STUDIES 8
#define SW_REPORT_MAX_SWEEP 1001 /* points of one sweep */

typedef struct sw_report_options {
    unsigned version;        /* SW_REPORT_OPTIONS_VERSION (start from SW_REPORT_OPTIONS_INIT) */
    sw_model_options model;  /* resolution of every solve */
    /* speed vs slope (at each candidate's motor speed), deg */
    double slope_from_deg, slope_to_deg, slope_step_deg;
    /* speed vs motor speed (at each candidate's slope), rev/s */
    double rps_from, rps_to, rps_step;
    int threads;             /* OpenMP threads; 0: OpenMP's default */
    int renders;             /* 1: render each exported part from two viewpoints */
    int validation;          /* 1: the section "Against the paper": sw_validate() on the
                              * first candidate and the first terrain at `model`, with
                              * the resolution check (sidewind/validate.h) */
    long long date;          /* shown in the page (Unix time, s); < 0: now */
    const char *title;       /* NULL: from the candidates' names */
    const char *command;     /* the command line that made the report (shown), or NULL */
} sw_report_options;

#define SW_REPORT_OPTIONS_VERSION 1
#define SW_REPORT_OPTIONS_INIT                                                                            \
    {.version = SW_REPORT_OPTIONS_VERSION, .model = SW_MODEL_OPTIONS_INIT, .slope_from_deg = 0.0,             \
     .slope_to_deg = 40.0, .slope_step_deg = 0.5, .rps_from = 0.25, .rps_to = 3.5, .rps_step = 0.05, .threads = 0, \
     .renders = 1, .validation = 1, .date = -1, .title = NULL, .command = NULL}

/* Range checks (SW_ERR_RANGE / SW_ERR_LIMIT with the numbers). */
int sw_report_options_validate(const sw_report_options *o);

typedef struct sw_report sw_report;

int sw_report_create(sw_report **out);
void sw_report_free(sw_report *r);

/* Add a candidate (validated: SW_ERR_RANGE for a design the model rejects).
 * `path` (may be NULL) is the file it came from; shown in the page and used
 * to find its parts, the first of: a parts.json beside the design file;
 * export/<design name>/parts.json of the current folder; the same in the
 * design file's folder and in its parent and grandparent (a manifest is used
 * when its "design" names this design or it names none).  A design file
 * that is a study's best design (a summary.json beside it whose best_design
 * is the file) also adds that study, as sw_report_add_study() would. */
int sw_report_add_design(sw_report *r, const sw_design *d, const char *path);
/* Add a terrain (validated).  Without any: glass-beads-1mm. */
int sw_report_add_terrain(sw_report *r, const sw_terrain *t);
/* Add a study folder: reads dir/summary.json and dir/history.csv now
 * (SW_ERR_IO when missing, SW_ERR_PARSE when malformed).  A folder already
 * added (the same real path) is not added twice. */
int sw_report_add_study(sw_report *r, const char *dir);
/* Use the parts export in `dir` (dir/parts.json) for the candidate its
 * manifest names (SW_ERR_INVALID if it names none of the candidates added
 * so far; SW_ERR_IO / SW_ERR_PARSE if it cannot be read). */
int sw_report_add_parts(sw_report *r, const char *dir);
/* Add the rows of an experiments file (sidewind/experiments.h; read now:
 * sw_experiments_load's status and its file:line:column message).  The
 * page then has the section "Against measurements": every row solved on
 * every terrain at the report's model options (sw_experiments_evaluate),
 * against its measured mean, with chi^2 and the stuck/moving verdicts; and
 * the rows that belong to a candidate (its design in every numeric key but
 * the plot's variable) are drawn with +- sd error bars on that terrain's
 * speed-vs-slope and speed-vs-motor-speed plots.  A second call replaces
 * the first file. */
int sw_report_add_experiments(sw_report *r, const char *path);

/* Solve, sweep, plot and render.  SW_ERR_INTERNAL / SW_ERR_NOMEM when a
 * plot or render cannot be made; a candidate without a steady state is not
 * an error (the page says so and shows no number for it). */
int sw_report_compute(sw_report *r, const sw_report_options *o);

/* Write the page (after sw_report_compute). */
int sw_report_write_html(const sw_report *r, FILE *f);

/* SW_OK if `path` can be written: its folder exists and takes a new file,
 * and path is not a folder.  SW_ERR_IO with the reason otherwise. */
int sw_report_check_output(const char *path);
/* Write the page to `path` atomically: a temporary file beside it, then a
 * rename; nothing is left behind on failure. */
int sw_report_save(const sw_report *r, const char *path);

/* ---- what a computed report holds (for programs and tests) -------------- */

size_t sw_report_design_count(const sw_report *r);
size_t sw_report_terrain_count(const sw_report *r);
/* The steady state of candidate i on terrain k and the status
 * sw_steady_solve returned for it. */
int sw_report_result(const sw_report *r, size_t i, size_t k, sw_steady_result *out, int *status);

typedef struct sw_report_stats {
    long solves;             /* steady states solved (points, sweeps, the experiments' rows) */
    int threads;
    int studies;             /* given and found (a candidate that is a study's best design) */
    int plots, renders;
    long validation_solves;  /* steady states of "Against the paper" (not in `solves`) */
    double solve_s, plot_s, render_s, total_s; /* wall time of sw_report_compute */
    double validation_s;     /* of it, "Against the paper" (its solves and plots) */
} sw_report_stats;

int sw_report_get_stats(const sw_report *r, sw_report_stats *out);

#ifdef __cplusplus
}
#endif
#endif
