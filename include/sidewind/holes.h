/* sidewind: the hole set of the head anchor for several terrains (issue 16).
 *
 * The anchor carries k mounting holes (anchor.slope_holes_deg); on each
 * terrain the user mounts the rod in the best hole and runs the motor at
 * the best speed (within the terrain's motor range, or the design's speed).
 * sw_holes_solve() chooses the k slope angles that make the weighted mean
 * (or the worst case) over the terrains of that best steady speed largest:
 * every terrain's best speed V_t(theta) on a grid of slopes, exact
 * enumeration of the k-subsets of the grid, a local continuous refinement
 * of the winner, and the same for k + 1 holes to say what one more hole
 * would add.  docs/holes.md explains the method.
 *
 * Units as in files: deg, rev/s, mm/s.  The library never prints; failures
 * return an sw_status with the message in sw_errmsg(). */
#ifndef SIDEWIND_HOLES_H
#define SIDEWIND_HOLES_H

#include <stddef.h>
#include "design.h"
#include "terrain.h"
#include "steady.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SW_HOLES_MAX_K 6         /* holes chosen (k + 1 <= SW_MAX_SLOPE_HOLES) */
#define SW_HOLES_MAX_TERRAINS 8
#define SW_HOLES_MAX_GRID 4001   /* slopes on the grid */

typedef enum {
    SW_HOLES_MEAN = 0, /* maximize sum_t w_t max_h V_t(h) (weights normalised) */
    SW_HOLES_WORST     /* maximize min_t max_h V_t(h) */
} sw_holes_objective;

/* "mean" / "worst"; sw_holes_objective_from_str: SW_ERR_INVALID otherwise. */
const char *sw_holes_objective_str(sw_holes_objective o);
int sw_holes_objective_from_str(const char *s, sw_holes_objective *out);

typedef struct sw_holes_problem {
    char name[SW_NAME_MAX];  /* the output folder's name */
    sw_design base;          /* the robot; its holes and slope are replaced */
    int n_terrains;
    sw_terrain terrains[SW_HOLES_MAX_TERRAINS];
    double weights[SW_HOLES_MAX_TERRAINS];   /* > 0; normalised to sum 1 */
    double rps_min[SW_HOLES_MAX_TERRAINS];   /* motor range, rev/s; NaN: the */
    double rps_max[SW_HOLES_MAX_TERRAINS];   /*   design's motor.speed_rps */
    int k;                   /* holes to print, 1..SW_HOLES_MAX_K */
    sw_holes_objective objective;
    double step_deg;         /* grid spacing of the slopes, deg (> 0) */
    double slope_min_deg;    /* slopes allowed; NaN: the anchor's buildable */
    double slope_max_deg;    /*   range (sw_holes_slope_range) */
    int rps_samples;         /* coarse grid of a motor range before golden section (>= 3) */
    int rps_iterations;      /* golden-section steps after it */
    int refine;              /* 1: refine the winning angles continuously */
    int threads;             /* 0: OpenMP's default */
    sw_model_options model;
} sw_holes_problem;

/* Defaults: the embedded design, glass-beads-1mm with weight 1, the design's
 * motor speed, k = 3, mean, step 0.25 deg, the buildable range, 5 motor
 * samples and 10 golden steps, refinement on, the default resolution. */
void sw_holes_problem_init(sw_holes_problem *out);
/* The checks a run needs; SW_ERR_RANGE / SW_ERR_INVALID / SW_ERR_LIMIT. */
int sw_holes_problem_validate(const sw_holes_problem *p);

/* The slopes a hole of design d may have, deg: the key's range [0, 90)
 * narrowed to what the hood's span rule (anchor.hole_span) allows from 0. */
void sw_holes_slope_range(const sw_design *d, double *lo_deg, double *hi_deg);

/* Load a hole-set problem file (YAML 1.2 or JSON; docs/holes.md): name,
 * design, set, terrains (names or files, with weight and motor_rps {min,
 * max}), k, objective, grid {step_deg, slope_min_deg, slope_max_deg},
 * motor {samples, iterations}, refine, threads, model.  Paths relative to
 * the file's folder; errors "file:line:column: message" with a did-you-mean
 * for unknown keys. */
int sw_holes_problem_load(sw_holes_problem *out, const char *path);
int sw_holes_problem_load_string(sw_holes_problem *out, const char *text, size_t len, const char *name,
                                 const char *base_dir);

/* What one terrain gets from a hole set. */
typedef struct sw_holes_pick {
    int hole;          /* index into the set's angles */
    double slope_deg;  /* that hole's angle */
    double motor_rps;  /* the best motor speed there */
    double speed_mm_s; /* the steady speed (0: stuck or no trusted speed) */
    int stuck;         /* 1: stuck at the best point (speed 0) */
} sw_holes_pick;

typedef struct sw_holes_set {
    int k;
    double holes_deg[SW_MAX_SLOPE_HOLES]; /* ascending */
    sw_holes_pick pick[SW_HOLES_MAX_TERRAINS];
    double objective;      /* mm/s, on the grid's ring and mass (see below) */
    double objective_grid; /* the best grid subset's, before refinement */
} sw_holes_set;

typedef struct sw_holes_result {
    sw_holes_set best;     /* k holes */
    sw_holes_set next;     /* k + 1 holes; next.k = 0 when k + 1 holes do not fit */
    double gain_mm_s;      /* next.objective - best.objective (NaN: no k + 1 set); may be < 0:
                            * a hole no terrain uses still widens the hood and the ring */
    /* the answer re-evaluated on the design that will be printed: its own
     * anchor ring (the hood grows with the holes' span) and, for mass_g:
     * auto, its own mass */
    sw_design design;      /* base with the chosen holes; slope: the heaviest terrain's hole */
    double objective_built;
    double speed_built_mm_s[SW_HOLES_MAX_TERRAINS];
    double mass_grid_g, mass_built_g;
    int buildable;         /* sw_parts_margins of `design` all hold */
    char margin_failed[64];/* the first failing margin, or "" */
    long sets_skipped;     /* better subsets refused by sw_parts_margins */
    /* the grid: V[t * n_grid + i] = terrain t's best speed at grid_deg[i] */
    int n_grid;
    double *grid_deg;      /* owned */
    double *V;             /* owned, mm/s */
    double *V_rps;         /* owned, the motor speed of each V */
    int n_candidates;      /* grid slopes no other slope dominates on every terrain (all are enumerated) */
    double gap_deg;        /* least angle between two holes in one row of pins */
    int max_rows;          /* rows of pins the parts allow (closer holes take further rows) */
    long subsets;          /* subsets enumerated (k and k + 1) */
    long evaluations;      /* steady solves */
    long untrusted;        /* points past the wave bound or the motor's torque line (not counted) */
    double time_grid, time_enumerate, time_refine, wall_time; /* s */
} sw_holes_result;

void sw_holes_result_free(sw_holes_result *r);

/* Progress after grid points and stages (never concurrently; possibly
 * from a worker thread).  Nonzero stops the run: sw_holes_solve() then
 * returns SW_ERR_INVALID ("stopped by the caller") and no result. */
typedef struct sw_holes_progress {
    const char *stage;  /* "grid", "enumerate", "refine", "check" */
    long done, total;   /* within the stage */
    long evaluations;
    double elapsed;     /* s */
} sw_holes_progress;
typedef int (*sw_holes_progress_fn)(const sw_holes_progress *p, void *payload);

/* Solve the problem.  *out is allocated and owned by the caller
 * (sw_holes_result_free). */
int sw_holes_solve(sw_holes_result **out, const sw_holes_problem *p, sw_holes_progress_fn progress, void *payload);

/* Write dir/holes.yaml (the design to print, a design file), dir/holes.json
 * (the answer) and dir/grid.csv (the V_t table), each atomically; dir is
 * created. */
int sw_holes_write(const sw_holes_result *r, const sw_holes_problem *p, const char *dir);

#ifdef __cplusplus
}
#endif
#endif
