/* sidewind: design studies with a results database (issue 6).
 *
 * A study is an optimize study file (sidewind/optimize.h, docs/optimize.md)
 * with a `cases:` section of case generators: full factorial grids, Latin
 * hypercubes with a seed, explicit lists (inline or from a CSV file) and
 * optimizer runs whose evaluations become cases.  The plan, the list of
 * cases, is a deterministic function of the study: sw_study_plan_make()
 * gives the same cases, in the same order, every time.
 *
 * sw_study_run() keeps every case and result in a SQLite database: the plan
 * is stored before any case runs, then one row per (case, terrain) with its
 * status, message and the steady-state outputs, each case committed in its
 * own transaction.  A failing case is data (its status and message are
 * stored) and the study goes on.  Resuming runs only the cases without a
 * result.  Cases run in parallel (OpenMP threads, one writer); the results
 * do not depend on the number of threads.  A run may take "shard k of n" of
 * the plan (cases with index % n == k) into its own database;
 * sw_study_merge() joins the shards into one database whose content equals
 * a one-process run.  The library needs no MPI: the CLI maps MPI ranks onto
 * shards.  docs/study.md explains the choices and the database schema.
 *
 * Units are file units (mm, deg, rev/s, g; the unit is in each name).  The
 * library never prints; failures return an sw_status with the message in
 * sw_errmsg().  A database that is not a sidewind study database (a
 * foreign or corrupt file), or one made from a different study, is refused
 * with SW_ERR_PARSE (an input error). */
#ifndef SIDEWIND_STUDY_H
#define SIDEWIND_STUDY_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include "optimize.h"

#ifdef __cplusplus
extern "C" {
#endif

#define SW_STUDY_MAX_GENERATORS 16
#define SW_STUDY_MAX_CASES 2000000L /* cases of one plan */
#define SW_STUDY_SCHEMA_VERSION 3   /* of the database; PRAGMA user_version (2: the roll and yaw moments;
                                     * 3: each case's mass and buildability margin) */
#define SW_STUDY_APPLICATION_ID 0x53574e44 /* 'SWND': PRAGMA application_id */

/* ---- case generators ------------------------------------------------------ */

typedef enum {
    SW_GEN_GRID = 0, /* full factorial: points per continuous variable, every value of a discrete one */
    SW_GEN_LHS,      /* Latin hypercube of n cases over the variables' ranges, with a seed */
    SW_GEN_LIST,     /* explicit cases given inline */
    SW_GEN_CSV,      /* explicit cases read from a CSV file */
    SW_GEN_OPTIMIZE  /* sw_optimize() on the study: each evaluation of its history is a case */
} sw_gen_kind;

/* "grid", "lhs", "list", "csv", "optimize" */
const char *sw_gen_kind_str(sw_gen_kind k);

typedef struct sw_case_generator {
    sw_gen_kind kind;
    int points[SW_OPT_MAX_VARS]; /* grid: points of each continuous variable (>= 2); discrete: unused */
    long n;                      /* lhs: number of cases */
    unsigned long seed;          /* lhs; optimize when has_seed */
    int has_seed;                /* optimize: 0 = the study's seed */
    char algorithm[SW_OPT_ALGO_MAX]; /* optimize: "" = the study's */
    long max_evaluations;        /* optimize: 0 = the study's */
    long n_rows;                 /* list, csv */
    double *rows;                /* list, csv: n_rows x SW_OPT_MAX_VARS, variable order; NaN = the base
                                  * design's value; owned (sw_study_cases_clear frees it) */
    char source[1024];           /* csv: the file read */
} sw_case_generator;

typedef struct sw_study_cases {
    int n;
    sw_case_generator gen[SW_STUDY_MAX_GENERATORS];
} sw_study_cases;

void sw_study_cases_init(sw_study_cases *c);
/* Free the rows the generators own and empty c (NULL-safe). */
void sw_study_cases_clear(sw_study_cases *c);

/* Append a generator.  grid: points[i] for each continuous variable i of s
 * (discrete variables take all their values; points of them are ignored);
 * lhs: n cases with a seed; rows: n_rows explicit cases, each
 * s->n_vars values in variable order (NaN: the base design's value), copied.
 * SW_ERR_LIMIT / SW_ERR_RANGE / SW_ERR_NOMEM with a message. */
int sw_study_cases_add_grid(sw_study_cases *c, const sw_problem *s, const int *points);
int sw_study_cases_add_lhs(sw_study_cases *c, long n, unsigned long seed);
int sw_study_cases_add_rows(sw_study_cases *c, const sw_problem *s, long n_rows, const double *rows);
int sw_study_cases_add_optimize(sw_study_cases *c);

/* Load a study file with its `cases:` section (docs/study.md); sw_problem_load()
 * reads the same files and ignores the cases.  *cases is initialised here
 * and owned by the caller (sw_study_cases_clear).  Errors as sw_problem_load(). */
int sw_study_load_cases(sw_problem *out, sw_study_cases *cases, const char *path);

/* ---- the plan --------------------------------------------------------------- */

typedef struct sw_study_case {
    long id;          /* position in the plan, 0-based */
    int generator;    /* index of its generator */
    sw_gen_kind kind;
    long row;         /* position within its generator */
    double x[SW_OPT_MAX_VARS]; /* every variable, file units, study order */
} sw_study_case;

typedef struct sw_study_plan {
    int n_vars;
    long n_cases;
    sw_study_case *cases;
    uint64_t hash;    /* of everything the results depend on (docs/study.md) */
} sw_study_plan;

/* Expand the generators into the plan (optimize generators run the
 * optimizer; their budget must not depend on time).  *out is owned by the
 * caller (sw_study_plan_free).  SW_ERR_LIMIT beyond SW_STUDY_MAX_CASES,
 * SW_ERR_INVALID without generators. */
int sw_study_plan_make(sw_study_plan **out, const sw_problem *s, const sw_study_cases *c);
void sw_study_plan_free(sw_study_plan *p);

/* ---- running ------------------------------------------------------------------ */

/* Status of one (case, terrain) result. */
typedef enum {
    SW_CASE_OK = 0,   /* moving steady state */
    SW_CASE_STUCK,    /* stuck: a valid steady state with speed 0 */
    SW_CASE_INVALID,  /* the design was rejected (key range, helix does not fit, ...) */
    SW_CASE_NO_STEADY,/* no steady state (the sand cannot carry it, no convergence) */
    SW_CASE_ERROR,    /* any other failure of the evaluation */
    SW_CASE_NSTATUS
} sw_case_status;

/* "ok", "stuck", "invalid", "no_steady_state", "error" */
const char *sw_case_status_str(sw_case_status s);

typedef struct sw_study_progress {
    long done;        /* cases with a result in this database (this shard) */
    long total;       /* cases of this shard */
    long ran;         /* cases run by this call */
    long failed;      /* of them, with a failure on some terrain */
    double elapsed;   /* s since the call began */
} sw_study_progress;

/* Called by the writer after each committed case (never concurrently),
 * and once before the first case (ran = 0), so that a stop asked for
 * already is heard before any work.  Return nonzero to stop: cases already
 * running finish and are stored, no new case starts, and sw_study_run()
 * returns SW_OK with stopped = 1. */
typedef int (*sw_study_progress_fn)(const sw_study_progress *p, void *payload);

typedef struct sw_study_run_options {
    unsigned version; /* SW_STUDY_RUN_OPTIONS_VERSION (start from SW_STUDY_RUN_OPTIONS_INIT) */
    int resume;       /* 1: continue an existing database of the same study; 0: it must not exist */
    int jobs;         /* threads; 0 = all cores (OpenMP's default) */
    int shard;        /* this run takes the cases with id % n_shards == shard */
    int n_shards;     /* 1: the whole plan */
    sw_study_progress_fn progress;
    void *payload;
} sw_study_run_options;

#define SW_STUDY_RUN_OPTIONS_VERSION 1
#define SW_STUDY_RUN_OPTIONS_INIT                                                                       \
    {.version = SW_STUDY_RUN_OPTIONS_VERSION, .resume = 0, .jobs = 0, .shard = 0, .n_shards = 1, .progress = NULL, \
     .payload = NULL}

typedef struct sw_study_run_info {
    long total;       /* cases of this shard */
    long before;      /* with a result before the call (resume) */
    long ran;         /* run by this call */
    long failed;      /* of them, failing on some terrain */
    long done;        /* with a result at the end */
    int stopped;      /* 1: the progress callback stopped the run */
    double wall_time; /* s */
} sw_study_run_info;

/* Run the plan into the database at db_path.  A new database is created
 * under a temporary name with the plan and renamed (so a database file
 * always holds its whole plan).  With resume, an existing database must be
 * a sidewind study database of the same plan (hash) and shard.  SW_OK when
 * the run finished or was stopped (*out says which); SW_ERR_INVALID (bad
 * options, database exists without resume), SW_ERR_PARSE (foreign, corrupt
 * or other study's database), SW_ERR_IO (cannot write). */
int sw_study_run(sw_study_run_info *out, const sw_problem *s, const sw_study_plan *plan, const char *db_path,
                 const sw_study_run_options *opt);

/* Everything `sidewind study FILE --db DB` does, in one call that needs no
 * structs (for scripting languages, e.g. Python's ctypes): load the study
 * file with its cases, make the plan, run it with `jobs` threads (0: all
 * cores), resuming if `resume` is 1.  *done_out (may be NULL) gets the
 * number of cases with a result at the end.  Errors as sw_study_load_cases,
 * sw_study_plan_make and sw_study_run. */
int sw_study_run_file(long *done_out, const char *study_path, const char *db_path, int resume, int jobs);

/* Evaluate one case on every terrain of s: status[k] and, for ok and stuck,
 * r[k] (arrays of s->n_terrains).  message (cap bytes) gets the first
 * failure's reason, or "".  This is what sw_study_run() stores. */
void sw_study_case_eval(sw_case_status *status, sw_steady_result *r, char *message, size_t cap, const sw_problem *s,
                        const double *x);

/* Merge shard databases of one plan into a new database out_path (written
 * under a temporary name and renamed; an existing out_path is replaced).
 * Every shard must hold the same plan; a (case, terrain) result in two
 * shards is an error.  SW_ERR_PARSE / SW_ERR_IO with a message. */
int sw_study_merge(const char *out_path, int n_shards, const char *const *shard_paths);

/* ---- reading a database ------------------------------------------------------ */

typedef struct sw_study_db sw_study_db; /* opaque, read-only */

/* Open and check a database (application id, schema version, meta table,
 * an integrity check).  *out is owned by the caller (sw_study_db_free).
 * A database of schema version 1 (an older sidewind, without the roll and
 * yaw moment columns) opens too and reads NaN in those columns; resuming
 * or merging it is refused (SW_ERR_PARSE). */
int sw_study_db_open(sw_study_db **out, const char *path);
void sw_study_db_free(sw_study_db *db);

/* The database's schema version (1 .. SW_STUDY_SCHEMA_VERSION; 0 for NULL). */
int sw_study_db_schema_version(const sw_study_db *db);

/* The study's name, objective ("maximize speed"), shard and hash text. */
const char *sw_study_db_name(const sw_study_db *db);
const char *sw_study_db_objective(const sw_study_db *db);
/* Counts: planned cases, variables, terrains, result rows, cases with results. */
long sw_study_db_case_count(const sw_study_db *db);
int sw_study_db_var_count(const sw_study_db *db);
int sw_study_db_terrain_count(const sw_study_db *db);
long sw_study_db_result_count(const sw_study_db *db);
long sw_study_db_done_count(const sw_study_db *db);
/* Names (NULL past the end). */
const char *sw_study_db_var_key(const sw_study_db *db, int i);
const char *sw_study_db_terrain_name(const sw_study_db *db, int k);
/* The resolution every case was solved at (model n_phi, n_psi). */
void sw_study_db_resolution(const sw_study_db *db, int *n_phi, int *n_psi);
/* The terrain's weight, normalised to sum 1 (NaN past the end). */
double sw_study_db_terrain_weight(const sw_study_db *db, int k);

/* Names of the result columns ("speed_mm_s", ..., "elapsed_s"; NULL past
 * the end), the same as in the exported CSV. */
const char *sw_study_result_column(int i);

/* One value of case `id` (0-based) on terrain k: a result column or a
 * variable key.  *out is NaN where the value does not apply (no result,
 * a failed case, no motor line).  status (cap bytes, may be NULL) gets the
 * status text, or "" when the case has no result yet.  SW_ERR_INVALID for
 * an unknown column or out-of-range id or k. */
int sw_study_db_value(double *out, char *status, size_t cap, sw_study_db *db, long id, int k, const char *column);

/* Per case (across terrains): the study objective's value as sw_optimize
 * defines it (weighted mean speed / body lengths per cycle / cost of
 * transport, or the worst speed; NaN when some terrain failed or has no
 * result) and the case's worst status text.  x gets the variables (may be
 * NULL); kind (cap bytes, may be NULL) the generator kind. */
int sw_study_db_case(double *objective, char *status, char *kind, size_t cap, double *x, sw_study_db *db, long id);

/* Write every result as CSV (one row per case and terrain, sorted by case
 * and terrain; with_timing 0 leaves the elapsed_s column out, for
 * comparing databases), to a temporary name then renamed. */
int sw_study_db_export_csv(sw_study_db *db, const char *path, int with_timing);

/* What a study's end prints: counts by status on each terrain and the best
 * cases per objective. */
typedef struct sw_study_best {
    long id;          /* -1: none */
    double value;
} sw_study_best;

typedef struct sw_study_summary {
    long cases, done, results;
    int n_terrains;
    long count[SW_OPT_MAX_TERRAINS][SW_CASE_NSTATUS];
    sw_study_best fastest[SW_OPT_MAX_TERRAINS];       /* speed_mm_s, max */
    sw_study_best farthest[SW_OPT_MAX_TERRAINS];      /* body_lengths_per_cycle, max (moving) */
    sw_study_best cheapest[SW_OPT_MAX_TERRAINS];      /* cost_of_transport, min (moving) */
    sw_study_best objective;                          /* the study's objective over cases */
    long unbuildable; /* cases whose parts cannot be built (buildability_margin < 0, schema 3): never a best */
} sw_study_summary;

int sw_study_db_summary(sw_study_summary *out, sw_study_db *db);

/* ---- global sensitivities of a sampled study (issue 16) ----------------------
 *
 * From the stored sample alone (no new solve), for every variable of the
 * study, every stored quantity and every terrain: the first-order Sobol
 * index S_i = Var(E[Y|X_i]) / Var(Y) by the given-data (binning, correlation
 * ratio) estimator, and on a full grid the elementary effects of one-step
 * grid neighbours (Morris: mean |EE|, the mean EE and its sigma).  The
 * sample is the cases of the grid and lhs generators (optimizer, list and
 * csv cases are not a design of experiments; all cases when there are no
 * grid or lhs cases).  Failed cases (invalid, no steady state, error, no
 * result) and non-finite values are left out and counted.  docs/study.md,
 * "Global sensitivities", gives the estimator, its bin rule and thresholds. */

#define SW_GSA_MIN_CASES 60 /* a random/LHS sample smaller than this gives no index (docs/study.md) */
#define SW_GSA_MAX_BINS 100

/* One first-order index from n pairs (x[j], y[j]) (NaN pairs skipped).
 * balanced 1: the sample is a full grid (every level of x holds the same
 * points of the other inputs): one bin per level of x and no noise
 * correction; 0: a random or LHS sample: about n^0.4 bins of equal count
 * (ties kept in one bin) and the null-bias correction
 * S = 1 - (n-1)/(n-M) SSW/SST.  s1 NaN (and SW_OK) when the sample is too
 * small (n < SW_GSA_MIN_CASES unbalanced; < 3 levels balanced) or Y is
 * constant.  floor_out (may be NULL): the index's standard deviation when
 * Y does not depend on x at all (0 for a balanced grid); se_out (may be
 * NULL): its standard error by a bootstrap of the pairs (NaN for a
 * balanced grid, which has no sampling error, and beyond 100 000 pairs,
 * where it would cost more than the rest); bins_out, n_out (may be
 * NULL): the bins and pairs used. */
int sw_gsa_first_order(double *s1, double *floor_out, double *se_out, int *bins_out, long *n_out, const double *x,
                       const double *y, long n, int balanced);

typedef struct sw_gsa_effects {
    double mu_star;   /* mean |EE|, output units per input unit */
    double mu;        /* mean EE (signed) */
    double sigma;     /* standard deviation of EE (n - 1); NaN with one effect */
    long n;           /* effects used (both neighbours finite) */
} sw_gsa_effects;

/* Elementary effects of variable `var` on a full grid: points[i] levels of
 * variable i (levels: the concatenated sorted levels, points[0] of variable
 * 0 first), y the values in grid order (the last variable fastest, as the
 * grid generator orders its cases; NaN: a failed case, its effects left
 * out).  EE = (y(x + d e_var) - y(x)) / d over every pair of one-step
 * neighbours. */
int sw_gsa_grid_effects(sw_gsa_effects *out, int n_vars, const int *points, const double *levels, const double *y,
                        int var);

/* The indices of one (terrain, quantity, variable). */
typedef struct sw_gsa_index {
    double s1;        /* first-order Sobol index; NaN: not computed (too few cases, constant Y) */
    double floor;     /* its standard deviation if Y did not depend on the variable (0: full grid) */
    double se;        /* its standard error (bootstrap; NaN on a full grid) */
    int bins;
    long n;           /* cases used */
    sw_gsa_effects ee;       /* on the full grid; n = 0 without one */
    double mu_star_range;    /* ee.mu_star times the variable's range: output units */
    double sigma_range;      /* ee.sigma times the range */
} sw_gsa_index;

typedef struct sw_study_gsa {
    int n_vars, n_terrains, n_quantities;
    char var[SW_OPT_MAX_VARS][SW_OPT_KEY_MAX];
    double lo[SW_OPT_MAX_VARS], hi[SW_OPT_MAX_VARS]; /* range of each variable in the sample */
    char terrain[SW_OPT_MAX_TERRAINS][64];
    const char *quantity[32];                        /* result column names (sw_study_result_column) */
    char sample[64];   /* "grid", "lhs", "grid+lhs", "all cases (no grid or lhs)" */
    long sample_cases; /* cases of the sample */
    long used[SW_OPT_MAX_TERRAINS];     /* of them, a valid steady state on terrain k */
    long excluded[SW_OPT_MAX_TERRAINS]; /* failed (invalid, no steady state, error) or without a result */
    int grid;          /* 1: a full grid in the sample: elementary effects computed */
    int grid_points[SW_OPT_MAX_VARS];
    sw_gsa_index *index; /* [(k * n_quantities + q) * n_vars + i], owned */
    char objective_name[64];              /* the study's objective ("maximize speed") */
    long objective_used;                  /* sample cases with an objective (valid on every terrain) */
    sw_gsa_index objective[SW_OPT_MAX_VARS]; /* its indices, the terrains together */
} sw_study_gsa;

/* Compute the table from a study database (read only).  *out is owned by
 * the caller (sw_study_gsa_free).  Errors as sw_study_db_open. */
int sw_study_gsa_compute(sw_study_gsa **out, const char *db_path);
void sw_study_gsa_free(sw_study_gsa *g);
/* The entry of terrain k, quantity q, variable i (NULL out of range). */
const sw_gsa_index *sw_study_gsa_at(const sw_study_gsa *g, int k, int q, int i);
/* Index of a quantity by column name, or -1. */
int sw_study_gsa_quantity(const sw_study_gsa *g, const char *name);
/* The table as one JSON object (the value of a "sensitivity" key; the
 * objective's indices under "objective"), indented by `indent` spaces. */
void sw_study_gsa_json(FILE *f, const sw_study_gsa *g, int indent);
/* Write {"study": name, "database": db_path, "sensitivity": {...}} to path
 * atomically.  SW_ERR_IO with a message. */
int sw_study_gsa_write_summary(const sw_study_gsa *g, const char *study_name, const char *db_path, const char *path);

#ifdef __cplusplus
}
#endif
#endif
