/* sidewind: design optimization around the steady-state evaluator (issue 4).
 *
 * A study names a base design, one or more terrains with weights, an
 * objective, the variables (design keys in file units, each with bounds or a
 * discrete set of values), constraints on any named quantity (design keys,
 * derived quantities, steady-state results) and an algorithm: any NLopt
 * algorithm by name ("nlopt:LN_COBYLA"), "ipopt", or "auto" (a parallel
 * Latin-hypercube stage, then a local polish).  sw_optimize() runs it and
 * keeps every evaluation; sw_opt_write() writes the best design, the history
 * and a summary.  docs/optimize.md explains the choices.
 *
 * Units: every variable, bound and constrained quantity is in file units
 * (mm, deg, rev/s, g; the unit is in the name).  The library never prints;
 * failures return an sw_status with the message in sw_errmsg(). */
#ifndef SIDEWIND_OPTIMIZE_H
#define SIDEWIND_OPTIMIZE_H

#include <stddef.h>
#include "design.h"
#include "terrain.h"
#include "steady.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SW_OPT_MAX_VARS 16
#define SW_OPT_MAX_VALUES 64       /* values of one discrete variable */
#define SW_OPT_MAX_TERRAINS 8
#define SW_OPT_MAX_CONSTRAINTS 32  /* the study's own plus the implicit ones */
#define SW_OPT_KEY_MAX 64
#define SW_OPT_ALGO_MAX 64
#define SW_OPT_MSG_MAX 200

/* ---- objectives ---------------------------------------------------------- */

#define SW_OBJ_MAX_TERMS 4        /* terms of a weighted sum */
#define SW_OPT_MAX_OBJECTIVES 3   /* objectives of a Pareto front */
#define SW_OBJ_TEXT_MAX 192

/* How a term's steady-state quantity combines over the study's terrains
 * (design and derived quantities have one value: these do not apply). */
typedef enum {
    SW_OVER_MEAN = 0, /* the weighted mean (weights normalised to 1) */
    SW_OVER_WORST,    /* the least favourable terrain for the objective: the
                         smallest value of a term that should be large, the
                         largest of one that should be small */
    SW_OVER_TERRAIN   /* one terrain's value */
} sw_obj_over;

/* One term: weight x (quantity, combined over the terrains). */
typedef struct sw_obj_term {
    double weight;                 /* the coefficient, with its sign */
    char quantity[SW_OPT_KEY_MAX]; /* any name sw_opt_quantity_find() knows */
    int over;                      /* sw_obj_over */
    int terrain;                   /* SW_OVER_TERRAIN: the terrain's index in the study */
} sw_obj_term;

/* An objective: maximize or minimize a weighted sum of quantities, each a
 * design key, a derived quantity, a buildability margin or a steady-state
 * result combined over the terrains.  The four objectives of the first
 * studies are such sums of one term: "maximize speed" (mean speed_mm_s),
 * "maximize body_lengths_per_cycle", "minimize cost_of_transport" and
 * "maximize worst_case_speed" (worst speed_mm_s); docs/optimize.md. */
typedef struct sw_objective {
    int maximize;                  /* 1 maximize, 0 minimize */
    int n_terms;                   /* 1..SW_OBJ_MAX_TERMS */
    sw_obj_term terms[SW_OBJ_MAX_TERMS];
    char text[SW_OBJ_TEXT_MAX];    /* as outputs name it: "maximize speed", "minimize worst torque_Nm" */
    char quantity[SW_OPT_KEY_MAX]; /* its column name: "speed_mm_s", "worst_torque_Nm", "objective" */
} sw_objective;

/* Parse an objective:
 *   SENSE TERM [(+|-) TERM]...     SENSE: maximize | minimize
 *   TERM:  [COEFFICIENT [*]] [mean | worst] QUANTITY[@TERRAIN]
 * e.g. "maximize speed", "minimize torque_Nm", "maximize worst speed_mm_s",
 * "minimize cost_of_transport + 0.01 mass_g", "maximize speed_mm_s@poppy-seeds-lp".
 * The terrain names are those of the study's terrains (n of them; names may
 * be NULL when n is 0: then no term may name one).  "speed" stands for
 * speed_mm_s, "worst_case_speed" for worst speed_mm_s.  SW_ERR_INVALID with
 * a message (and a did-you-mean for an unknown quantity) otherwise. */
int sw_objective_parse(sw_objective *out, const char *text, int n_terrains, const char *const *terrain_names);
/* One of the four objectives of the first studies, by their text. */
void sw_objective_speed(sw_objective *out); /* "maximize speed" */
/* The objective's text and column name (NULL-safe). */
const char *sw_objective_str(const sw_objective *o);
const char *sw_objective_quantity(const sw_objective *o);

/* ---- named quantities (what constraints bound) --------------------------- */

typedef enum {
    SW_QTY_DESIGN = 0, /* a numeric design key (file units) */
    SW_QTY_DERIVED,    /* from sw_design_derive(): known before any solve */
    SW_QTY_RESULT      /* from the steady state, on each terrain */
} sw_quantity_kind;

typedef struct sw_opt_quantity_info {
    const char *name; /* "amplitude_mm", "torque_margin_Nm", "mass_g", ... */
    sw_quantity_kind kind;
    const char *help; /* one line, with the unit */
} sw_opt_quantity_info;

/* The derived and result quantities (design keys are not listed here, but
 * sw_opt_quantity_find() accepts every numeric design key). */
size_t sw_opt_quantity_count(void);
const sw_opt_quantity_info *sw_opt_quantity_at(size_t i);
/* A quantity or numeric design key by name; NULL if unknown. */
const sw_opt_quantity_info *sw_opt_quantity_find(const char *name);
/* Closest known name (for "did you mean"), or NULL. */
const char *sw_opt_quantity_suggest(const char *name);
/* Value of a quantity for design d and, for result quantities, steady state
 * r (NULL for design and derived ones).  *out is NaN when the quantity does
 * not apply (torque_margin_Nm without a motor torque line). */
int sw_opt_quantity_eval(double *out, const char *name, const sw_design *d, const sw_steady_result *r);

/* ---- the study ----------------------------------------------------------- */

typedef struct sw_opt_variable {
    char key[SW_OPT_KEY_MAX]; /* a numeric design key, file units */
    int discrete;             /* 0: continuous in [lower, upper]; 1: one of values[] */
    double lower, upper;
    double start;             /* continuous: NaN = the base design's value, clamped */
    int n_values;             /* discrete: in the order given (the search's neighbours) */
    double values[SW_OPT_MAX_VALUES];
} sw_opt_variable;

/* Where a value of a variable sits in its range: -1 on the lower bound,
 * 1 on the upper, 0 inside (within 1e-6 of the range; discrete: on the
 * smallest or largest of its values).  A best design on a bound says the
 * range, not the physics, stopped the search. */
int sw_opt_variable_at_bound(const sw_opt_variable *v, double x);
/* "lower", "upper" or "interior". */
const char *sw_opt_bound_str(int at_bound);

typedef struct sw_opt_constraint {
    char quantity[SW_OPT_KEY_MAX]; /* a name sw_opt_quantity_find() knows */
    double lower, upper;           /* -INFINITY / INFINITY: no bound */
    double scale;                  /* > 0: the unit of violation; 0: automatic */
    int implicit;                  /* 1: added by the library (helix fits, ...) */
} sw_opt_constraint;

typedef struct sw_problem {
    char name[SW_NAME_MAX];  /* used for the output folder */
    sw_design base;          /* variables are set on top of it */
    int n_terrains;
    sw_terrain terrains[SW_OPT_MAX_TERRAINS];
    double weights[SW_OPT_MAX_TERRAINS]; /* > 0; normalised to sum 1 */
    sw_objective objective;  /* a Pareto front: its first objective */
    int n_objectives;        /* 0 or 1: one objective; 2..3: a Pareto front of objectives[] */
    sw_objective objectives[SW_OPT_MAX_OBJECTIVES];
    int front_points;        /* points of the front asked for (>= 2) */
    int n_vars;
    sw_opt_variable vars[SW_OPT_MAX_VARS];
    int n_constraints;       /* the study's own (implicit ones are added by the run) */
    sw_opt_constraint constraints[SW_OPT_MAX_CONSTRAINTS];
    char algorithm[SW_OPT_ALGO_MAX];       /* "auto", "ipopt", "nlopt:<NAME>" */
    char local_algorithm[SW_OPT_ALGO_MAX]; /* auto's polish; AUGLAG/MLSL's local optimizer */
    int global_samples;      /* auto: Latin-hypercube points per run; 0 = 12 per variable, >= 24 */
    int starts;              /* local runs per discrete combination (1 = from the start point) */
    long max_evaluations;    /* per discrete combination (every evaluation counts) */
    double max_time;         /* s for the whole study; 0 = no limit (not reproducible) */
    double xtol;             /* stop when steps fall below this fraction of each range */
    double ftol_rel;         /* stop when the objective changes less than this, relative */
    double constraint_tol;   /* allowed violation, in units of each constraint's scale */
    double penalty;          /* weight of the exact penalty where an algorithm has no constraints */
    unsigned long seed;      /* Latin hypercube, NLopt's stochastic algorithms */
    int max_combinations;    /* enumerate discrete sets up to this many; beyond: neighbourhood search */
    int stuck_guidance;      /* 1: stuck points see -(stick margin) (docs/optimize.md); 0: flat 0 */
    int threads;             /* 0: OpenMP's default */
    int no_sensitivities;    /* 1: sw_optimize skips sw_opt_sensitivities (study key sensitivities: false) */
    sw_model_options model;  /* resolution of every evaluation */
} sw_problem;

/* Defaults: the embedded design, glass-beads-1mm with weight 1, maximize
 * speed, no variables, algorithm "auto" with local "nlopt:LN_COBYLA",
 * 500 evaluations, xtol 1e-4, ftol_rel 1e-9, seed 1, 64 combinations,
 * stuck guidance on, the default resolution. */
void sw_problem_init(sw_problem *out);

/* Helpers that append a variable or a constraint (SW_ERR_RANGE / LIMIT /
 * INVALID with a message when the key, bounds or count are bad). */
int sw_problem_add_range(sw_problem *s, const char *key, double lower, double upper);
int sw_problem_add_set(sw_problem *s, const char *key, int n, const double *values);
int sw_problem_add_constraint(sw_problem *s, const char *quantity, double lower, double upper);

/* Every check a run needs (keys, bounds inside the keys' ranges, terrains,
 * weights, algorithm names known to NLopt and built, stopping criteria).
 * SW_ERR_RANGE / SW_ERR_INVALID / SW_ERR_LIMIT with a message. */
int sw_problem_validate(const sw_problem *s);

/* Load a study file (YAML 1.2 or JSON; docs/optimize.md).  Paths in it
 * (design, terrain files) are relative to the file's folder.  Errors are
 * "file:line:column: message" with SW_ERR_PARSE / SW_ERR_RANGE / SW_ERR_IO. */
int sw_problem_load(sw_problem *out, const char *path);
/* The same from a string; `name` is used in messages, `base_dir` resolves
 * relative paths (NULL: the current folder). */
int sw_problem_load_string(sw_problem *out, const char *text, size_t len, const char *name,
                         const char *base_dir);

/* ---- evaluations ---------------------------------------------------------- */

typedef enum {
    SW_EVAL_OK = 0,     /* evaluated, moving on every terrain, constraints hold */
    SW_EVAL_STUCK,      /* evaluated, constraints hold, stuck on at least one terrain */
    SW_EVAL_INFEASIBLE, /* evaluated, a constraint is violated */
    SW_EVAL_INVALID,    /* the design was rejected (key range, helix does not fit, ...) */
    SW_EVAL_NO_STEADY   /* no steady state on some terrain */
} sw_eval_status;

/* "ok", "stuck", "infeasible", "invalid", "no_steady_state" */
const char *sw_eval_status_str(sw_eval_status s);

typedef enum {
    SW_STAGE_START = 0, /* the starting point */
    SW_STAGE_GLOBAL,    /* auto's Latin hypercube, extra starts */
    SW_STAGE_LOCAL,     /* the algorithm's own evaluations */
    SW_STAGE_GRADIENT,  /* finite-difference stencil points */
    SW_STAGE_CHECK      /* sw_problem_evaluate() and pure enumeration */
} sw_opt_stage;

const char *sw_opt_stage_str(sw_opt_stage s);

/* One evaluation: a design on every terrain. */
typedef struct sw_opt_record {
    long index;              /* order in the history */
    int combination;         /* index of the discrete combination */
    sw_opt_stage stage;
    sw_eval_status status;
    double x[SW_OPT_MAX_VARS];                /* every variable, file units */
    double objective;        /* the objective in its unit (NaN: failed; inf: stuck for cost_of_transport) */
    double merit;            /* what the optimizer minimised (scaled; see docs/optimize.md) */
    double violation;        /* sum of the scaled constraint violations */
    double constraint[SW_OPT_MAX_CONSTRAINTS]; /* value of each constraint's quantity (worst terrain) */
    double speed[SW_OPT_MAX_TERRAINS];         /* mm/s on each terrain (NaN: failed) */
    int stuck[SW_OPT_MAX_TERRAINS];
    double stick_margin[SW_OPT_MAX_TERRAINS];  /* m g (> 0: stuck) */
    char message[SW_OPT_MSG_MAX];              /* why it failed / which constraint, or "" */
} sw_opt_record;

/* One local run (one discrete combination, one start). */
typedef struct sw_opt_run {
    int combination;
    int start;
    long evaluations;
    double best_objective;   /* best feasible of the run (NaN: none) */
    char stop_reason[SW_OPT_MSG_MAX];
} sw_opt_run;

typedef struct sw_opt_result {
    int found;               /* 1: some evaluation had a valid design */
    int feasible;            /* 1: best holds every constraint */
    sw_opt_record best;      /* best feasible; else the least violating */
    sw_design best_design;
    sw_steady_result best_steady[SW_OPT_MAX_TERRAINS];
    int n_constraints;       /* the study's plus the implicit ones, as in records */
    sw_opt_constraint constraints[SW_OPT_MAX_CONSTRAINTS];
    char algorithm[160];     /* what ran, e.g. "auto (32 samples, then nlopt:LN_COBYLA)" */
    char constraint_handling[32]; /* "native", "penalty", "native (ipopt)" */
    char discrete[256];      /* how discrete variables were handled */
    char stop_reason[2 * SW_OPT_MSG_MAX];
    long evaluations, failed, infeasible, stuck;
    int combinations_total;  /* size of the discrete product */
    int combinations_run;
    int n_runs;
    sw_opt_run *runs;        /* owned */
    double wall_time;        /* s */
    size_t n_history;
    sw_opt_record *history;  /* owned: every evaluation in a reproducible order */
    struct sw_opt_sensitivity *sensitivity; /* owned: at the best design (sw_opt_sensitivities); NULL: none */
} sw_opt_result;

/* Progress, reported after evaluations (never concurrently; possibly from a
 * worker thread).  Return nonzero to stop the run (it ends cleanly, with the
 * stop reason "stopped by the caller"). */
typedef struct sw_opt_progress {
    long evaluations;
    double best_objective;   /* best feasible so far; NaN: none yet */
    double elapsed;          /* s */
    int combinations_done, combinations_total;
} sw_opt_progress;

typedef int (*sw_opt_progress_fn)(const sw_opt_progress *p, void *payload);

/* Run a study.  *out is allocated and owned by the caller
 * (sw_opt_result_free).  Failing evaluations never end the run: they are
 * recorded.  Returns SW_OK when the run finished, also without a feasible
 * design (then (*out)->feasible is 0); an error status (and *out NULL) only
 * when the study is invalid or memory runs out. */
int sw_optimize(sw_opt_result **out, const sw_problem *s, sw_opt_progress_fn progress, void *payload);
void sw_opt_result_free(sw_opt_result *r);

/* Write into folder `dir` (created with its parents): best.yaml (the best
 * design, a design file as sw_design_load() reads it), history.csv (every
 * evaluation) and summary.json.  Each file is written to a temporary name and
 * renamed.  SW_ERR_IO with a message on failure. */
int sw_opt_write(const sw_opt_result *r, const sw_problem *s, const char *dir);

/* What an output folder of sw_opt_write() says, read back (the report
 * shows it; src/optimize/read.c): the summary.json's fields and the
 * history.csv's evaluations.  Tolerant: a missing value reads as unknown
 * (NaN, -1, "").  Texts are as written (a case-study database read into
 * the same struct, src/report/files.c, fills them its own way). */
typedef struct sw_opt_output_constraint {
    char quantity[64];
    double min, max, value;      /* NaN: no bound / not evaluated */
    int applies, holds, implicit;
} sw_opt_output_constraint;

typedef struct sw_opt_output {
    char dir[1024];              /* the folder (or file) read */
    char name[128];
    char objective[64];          /* "maximize speed" */
    char objective_quantity[64]; /* "speed_mm_s" */
    char algorithm[256], constraint_handling[64], discrete[256];
    char stop_reason[512], best_status[32], best_design[256];
    int found, feasible, minimize;
    double best_objective, wall_time;
    long evaluations, failed, infeasible, stuck, best_evaluation, seed;
    int n_vars;                  /* the history's variable columns */
    char var[SW_OPT_MAX_VARS][64];
    double best_x[SW_OPT_MAX_VARS];
    int n_terrains;
    char terrain[SW_OPT_MAX_TERRAINS][64];
    char terrain_dh[SW_OPT_MAX_TERRAINS][16];
    double weight[SW_OPT_MAX_TERRAINS];
    int n_constraints;
    sw_opt_output_constraint cons[SW_OPT_MAX_CONSTRAINTS];
    int n_phi, n_psi;
    double tol;
    /* history.csv: one row per evaluation (arrays from malloc) */
    size_t n;
    long *index;
    double *x;                   /* n * n_vars */
    double *obj;                 /* NaN: failed; inf: stuck cost of transport */
    char (*stage)[12];
    char (*status)[20];
    /* summary.json's "active" and "sensitivities" (malloc; NULL: none in the file) */
    struct sw_opt_sensitivity *sensitivity;
    /* a folder of a Pareto front (front.json, no summary.json): the report reads it (NULL: none) */
    struct sw_opt_front *front;
} sw_opt_output;

/* Read dir/summary.json and dir/history.csv into *out.  SW_ERR_IO
 * (missing), SW_ERR_PARSE (malformed, with the file and the reason). */
int sw_opt_output_load(sw_opt_output *out, const char *dir);
/* Free the history arrays *o holds (o itself is the caller's); NULL-safe. */
void sw_opt_output_free(sw_opt_output *o);

/* ---- Pareto fronts (objectives: with two or three entries) ---------------- */

typedef struct sw_opt_front_point {
    double f[SW_OPT_MAX_OBJECTIVES];   /* each objective's value (its unit) */
    double x[SW_OPT_MAX_VARS];         /* the variables, file units */
    double eps[SW_OPT_MAX_OBJECTIVES]; /* the levels the other objectives were held at (NaN: free) */
    int source;                        /* -1 - k: objective k's optimum alone; else the epsilon run */
    sw_design design;                  /* the design at x (mass as built when the base says auto) */
} sw_opt_front_point;

typedef struct sw_opt_front {
    char name[SW_NAME_MAX];
    int n_objectives;
    char objective[SW_OPT_MAX_OBJECTIVES][SW_OBJ_TEXT_MAX];
    char quantity[SW_OPT_MAX_OBJECTIVES][SW_OPT_KEY_MAX];
    int maximize[SW_OPT_MAX_OBJECTIVES];
    int n_vars;
    char var[SW_OPT_MAX_VARS][SW_OPT_KEY_MAX];
    int n_points, cap;                 /* the non-dominated points, best first objective first */
    sw_opt_front_point *points;        /* owned */
    double payoff[SW_OPT_MAX_OBJECTIVES][SW_OPT_MAX_OBJECTIVES]; /* [k][j]: objective j at objective k's optimum */
    int runs, infeasible_runs;         /* optimizations run; those without a feasible design */
    int solutions, dominated;          /* feasible solutions found; of them dominated */
    int stopped;                       /* the progress callback stopped it */
    long evaluations;
    double wall_time;                  /* s */
} sw_opt_front;

/* The Pareto front of s->objectives (2 or 3 of them) with about
 * s->front_points points, by the epsilon-constraint method: each objective
 * optimized alone (the ends), then the first with the others held at
 * levels between their ends, every run an sw_optimize() of the study's
 * settings; the non-dominated solutions (docs/optimize.md).  *out owned by
 * the caller (sw_opt_front_free).  The progress callback is each run's. */
int sw_opt_front_run(sw_opt_front **out, const sw_problem *s, sw_opt_progress_fn progress, void *payload);
void sw_opt_front_free(sw_opt_front *f);
/* Write dir/front.csv, dir/front.json and dir/points/point-NN.yaml (a
 * design file per point), each atomically.  SW_ERR_IO with a message. */
int sw_opt_front_write(const sw_opt_front *f, const sw_problem *s, const char *dir);
/* Read dir/front.json back (objectives, variables and points; no designs). */
int sw_opt_front_load(sw_opt_front **out, const char *dir);

/* The design at x (every variable, file units, in study order): the base
 * design with each variable set, and a base design that says mass_g: auto
 * weighed as this design would print (sw_parts_mass: the parts follow the
 * geometry; an invalid design keeps the base mass, unweighed).  Not
 * validated: a run records an invalid design as such.
 * SW_ERR_RANGE / SW_ERR_INVALID for a value outside its key's range. */
int sw_problem_design(sw_design *out, const sw_problem *s, const double *x);

/* One evaluation at x (every variable, file units, in study order), as a run
 * makes it (stage SW_STAGE_CHECK, combination 0). */
int sw_problem_evaluate(sw_opt_record *out, const sw_problem *s, const double *x);

/* The finite-difference derivatives the gradient-based algorithms use, at x
 * (file units): grad[i] = d objective / d x_i (objective unit per file unit;
 * where the robot is stuck, of the guided objective of docs/optimize.md)
 * and, if jac is not NULL, jac[j * nc + i] = d constraint_j / d x_i for the
 * constraints of sw_opt_result (the study's, then the implicit ones), over
 * the continuous variables i in study order (nc of them).  Discrete
 * variables keep their value in x.  *n_constraints_out (if not NULL) gets
 * the number of constraint rows.  Where the centre moves on every terrain,
 * the stencil's steady states are predicted from the centre's by the
 * implicit function theorem (docs/optimize.md, "Gradients"); else they are
 * solved.  SW_ERR_NO_STEADY if a stencil point fails. */
int sw_problem_gradient(double *grad, double *jac, int *n_constraints_out, const sw_problem *s,
                      const double *x);

/* Step of the central differences, as a fraction of each variable's range. */
#define SW_OPT_FD_STEP 1e-4

/* ---- sensitivities and active bounds at the optimum (sensitivity.c) ------- */

/* What stops the optimum from improving: a variable on a bound of its range
 * or a constraint on its bound (docs/optimize.md, "Sensitivities and active
 * bounds").  multiplier = d f* / d bound, the Lagrange multiplier: how the
 * optimal objective f* (its unit) changes per unit the bound moves (first
 * order; NaN for a discrete variable, which has no slope). */
typedef struct sw_opt_active {
    int constraint;            /* 0: variable `index`'s bound; 1: r->constraints[index] */
    int index;
    char name[SW_OPT_KEY_MAX]; /* the variable's key or the constraint's quantity */
    int side;                  /* -1 lower, 1 upper */
    double value, bound;       /* at the optimum (file units) */
    double multiplier;         /* d f* / d bound (objective unit per unit) */
    double widen_gain;         /* bound: f* change when the range widens by 10 % on that side (multiplier x
                                * 0.1 range, signed); constraint: when the bound moves by 10 % of its scale */
    double scale;              /* the constraint's scale (its unit); a bound: the range */
    char advice[240];          /* one sentence for people */
} sw_opt_active;

#define SW_SENS_NAME_MAX 96
#define SW_SENS_MAX_ACTIVE (SW_OPT_MAX_VARS + SW_OPT_MAX_CONSTRAINTS)

/* One parameter: a design key that is not a variable, a terrain parameter
 * of one of the terrains, or a variable itself. */
typedef struct sw_opt_sens_param {
    char name[SW_SENS_NAME_MAX]; /* "shell.outer_diameter_mm", "terrain.zeta_N_per_cm3@glass-beads-1mm" */
    int kind;                    /* 0 design key, 1 terrain parameter, 2 variable */
    double value, step;          /* file units; the central difference's step */
    double dfdp;                 /* d f* / d p (objective unit per parameter unit); NaN: skipped (note) */
    double elasticity;           /* (p / f*) d f* / d p; NaN when p or f* is 0 */
    double dg[SW_SENS_MAX_ACTIVE]; /* d g / d p at the optimum of each active constraint (active[] order) */
    double eg[SW_SENS_MAX_ACTIVE]; /* (p / g) d g / d p; NaN when g is 0 */
    char note[160];              /* why skipped, or "" */
} sw_opt_sens_param;

typedef struct sw_opt_sensitivity {
    int ok;                      /* 1: computed; 0: see message */
    char message[SW_OPT_MSG_MAX];
    double objective;            /* f* */
    int maximize;
    int n_active;
    sw_opt_active active[SW_SENS_MAX_ACTIVE];
    double kkt_residual;         /* |grad f - sum multiplier grad g| / |grad f| over the continuous variables */
    double rel_step;             /* relative step of the parameters' central differences */
    int n_params;
    sw_opt_sens_param *params;   /* owned */
    long evaluations;            /* made for this (not in the history) */
    double wall_time;            /* s */
} sw_opt_sensitivity;

/* The active bounds and constraints at r's best design, their multipliers
 * and the sensitivities of f* to every parameter (envelope theorem, central
 * differences of sw_problem_evaluate; in parallel).  *out is allocated
 * (sw_opt_sensitivity_free), also when nothing could be computed: then
 * ok = 0 and message says why (no feasible best, stuck, a failed
 * evaluation at the optimum).  SW_ERR_NOMEM / SW_ERR_INVALID otherwise. */
int sw_opt_sensitivities(sw_opt_sensitivity **out, const sw_problem *s, const sw_opt_result *r);
void sw_opt_sensitivity_free(sw_opt_sensitivity *t);
/* Indices into t->params by |elasticity|, largest first (skipped ones and
 * NaN last); idx has t->n_params entries. */
void sw_opt_sensitivity_order(const sw_opt_sensitivity *t, int *idx);

#ifdef __cplusplus
}
#endif
#endif
