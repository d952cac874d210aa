/* What the files of the optimizer share (not installed): the run-time
 * problem of a study, one evaluation (a point), a discrete combination's
 * runs and history (combo_ctx), and the functions each file gives the
 * others.  The files:
 *   problem.c   sw_problem: defaults, variables, constraints, validation, and
 *               the run-time problem (scales, implicit constraints);
 *   quantity.c  the named quantities constraints bound (model/quantities.h);
 *   evaluate.c  one evaluation, its objective and merit, the values handed
 *               to the algorithms, finite differences, sw_problem_evaluate
 *               and sw_problem_gradient;
 *   batch.c     a combination's history: parallel batches, the cache, the
 *               budget and stop, progress, the runs' records;
 *   nlopt.c     everything NLopt: algorithm names, the local run;
 *   ipopt.c     the Ipopt local run;
 *   search.c    sw_optimize: the stages of a combination (Latin hypercube,
 *               starts, local runs), the discrete enumeration and the
 *               neighbourhood search, the merged result;
 *   output.c    sw_opt_write: best.yaml, history.csv, summary.json;
 *   read.c      sw_opt_output_load: that folder read back (for the report);
 *   problem_file.c, cases_file.c  the problem file (sw_problem_load) and its
 *               case-study "cases:" section (optimize/reader.h).
 * How a study runs (the reasons are in docs/optimize.md):
 * - The optimizers see the continuous variables scaled to [0, 1] (y), so
 *   that steps, tolerances and finite differences are fractions of each
 *   variable's range whatever its unit.  Discrete variables are fixed per
 *   run: small products of their sets are enumerated exactly (each
 *   combination optimizes the continuous variables), large ones are searched
 *   by moving to the best of the +-1 neighbours in each set's order.
 * - One evaluation is the design on every terrain (sw_steady_solve).  A
 *   rejected design or a missing steady state is recorded with its reason
 *   and gets a merit worse than any evaluated point (derivative-free
 *   algorithms) or an evaluation error (Ipopt cuts its step back): it never
 *   ends the run.
 * - Stuck is a steady state with speed 0, so the speed objectives are flat
 *   over the stuck region; with stuck guidance (default) the optimizer sees
 *   -(stick margin) there instead, which is continuous with the speed at the
 *   boundary (both vanish) and points out of the region.  Reported
 *   objectives are always the true ones.
 * - Constraints go to the algorithm natively when it takes nonlinear
 *   inequality constraints (NLopt says so when they are added; Ipopt always),
 *   else as an exact penalty.  A constraint bounds any named quantity: a
 *   design key, a derived quantity or a steady-state result (worst terrain).
 * - Gradients (Ipopt, NLopt's LD_ algorithms) are central differences in y
 *   with step SW_OPT_FD_STEP, second-order one-sided at the bounds; the
 *   centre first, then the stencil points in parallel, each predicted from
 *   the centre's steady states by the implicit function theorem
 *   (model/steady.h) where the centre moves, else solved.
 * - Evaluations run in parallel (OpenMP) in batches: the Latin hypercube of
 *   `auto`, the stencils, the terrains of one evaluation, and the discrete
 *   combinations (NLopt only: Ipopt's MUMPS is not thread-safe).  Every batch
 *   is recorded in a fixed order, so a seed gives the same history. */
#ifndef SIDEWIND_OPTIMIZE_INTERNAL_H
#define SIDEWIND_OPTIMIZE_INTERNAL_H

#include <stddef.h>

#include <nlopt.h>

#include "sidewind/optimize.h"

#define MM 1e3 /* m -> mm */

/* Merit levels (scaled units; moving speeds give merits in about [-1, 0],
 * stuck ones the stick margin in m g, about [0, 0.5]). */
#define FAIL_MERIT_SPEED 2.0
#define STUCK_MERIT_COT 1e3
#define FAIL_MERIT_COT 2e3
#define ROW_CAP 1e6 /* largest scaled constraint value handed to an algorithm */
/* Constraints are handed to the algorithms tightened by this much (in units
 * of their scale): the algorithms converge onto an active constraint from
 * either side, to ~1e-9, and the best design must hold it exactly. */
#define TIGHTEN 1e-6

/* ---- the problem of one study (problem.c) ---- */

typedef struct cons_rt {
    int q;               /* the quantity's row (model/quantities.h); -1: a design key */
    sw_quantity_kind kind;
    double scale;
    int expr;            /* 1: an expression of terms (ex), as an objective's */
    sw_objective ex;
} cons_rt;

typedef enum { ALG_NLOPT, ALG_IPOPT } alg_kind;

typedef struct problem {
    const sw_problem *s;
    int nc, nd;
    int cv[SW_OPT_MAX_VARS], dv[SW_OPT_MAX_VARS]; /* indices into s->vars */
    double lo[SW_OPT_MAX_VARS], hi[SW_OPT_MAX_VARS]; /* of the continuous ones, by position */
    double w[SW_OPT_MAX_TERRAINS];
    int ncons;
    sw_opt_constraint cons[SW_OPT_MAX_CONSTRAINTS];
    cons_rt crt[SW_OPT_MAX_CONSTRAINTS];
    int nrows; /* one per finite bound (NLopt's rows) */
    double fscale;
    double sense; /* -1 maximize, +1 minimize */
    int speed_like;                    /* every term a guided speed: failures merit FAIL_MERIT_SPEED */
    int guided_term[SW_OBJ_MAX_TERMS]; /* stuck terrains seen as -(stick margin) x gscale */
    double gscale[SW_OBJ_MAX_TERMS];
    int nthreads;
    int is_auto;
    alg_kind local_kind;        /* what the local runs use */
    nlopt_algorithm nl_alg, nl_local;
    int parallel_runs;
    int n_samples;
    /* shared between threads */
    double t0;
    long evals;
    int cancel, time_up;
    double best_obj;
    int combos_done, combos_total;
    sw_opt_progress_fn progress;
    void *payload;
} problem;

/* Monotonic seconds. */
double sw__opt_now(void);
/* A problem for study s on the heap (validated; freed with free()). */
int sw__opt_prob_new(problem **out, const sw_problem *s);

/* A constraint's quantity text: 0 for a name sw_opt_quantity_find knows;
 * 1 for an expression of terms (parsed into *ex; lower: it has a lower
 * bound, which sets a worst term's side); -1 with the error set. */
int sw__opt_constraint_expr(sw_objective *ex, const char *text, int lower, int nt, const char *const *tnames);

/* ---- named quantities (quantity.c) ---- */

/* The row of a quantity constraints may bound, or -1 (then perhaps a design key). */
int sw__opt_qty_find(const char *name);
/* Value of quantity row q (-1: design key `name`); returns 1, or 0 (and
 * NaN) when it does not apply or, for a result, r is NULL. */
int sw__opt_qty_value(int q, const char *name, const sw_design *d, const sw_derived *v, const sw_steady_result *r,
                      double *out);

/* ---- one evaluation (evaluate.c) ---- */

typedef struct point {
    sw_opt_record rec;
    double guided; /* objective the optimizer sees (objective units); NaN: none */
    int failed;    /* invalid design or no steady state */
    int oom;       /* memory ran out: not a property of the design (the run stops) */
} point;

static inline int is_failed(sw_eval_status s) { return s == SW_EVAL_INVALID || s == SW_EVAL_NO_STEADY; }
static inline int is_feasible(sw_eval_status s) { return s == SW_EVAL_OK || s == SW_EVAL_STUCK; }

/* Evaluate the design at x (every variable, file units) on every terrain.
 * Pure: safe to call from several threads.  dout and rs_out (if not NULL)
 * get the design and the steady states. */
void sw__opt_eval_point(const problem *p, const double *x, point *pt, sw_design *dout, sw_steady_result *rs_out);
/* The same with each terrain's steady state predicted from lin[k] (the
 * centre's linearization, model/steady.h) instead of solved. */
typedef struct sw__steady_lin sw__steady_lin;
void sw__opt_eval_point_from(const problem *p, const double *x, point *pt, const sw__steady_lin *lin);
/* Whether the stencils of p may be predicted from a centre (docs/optimize.md,
 * "Gradients"): no free yaw, and no quantity of the solver itself (stick
 * margin, iterations, evaluations, residual, converged, stuck) in the
 * objective or the constraints. */
int sw__opt_predictable(const problem *p);
/* The merit the optimizers minimise (scaled); penalty: add the exact penalty. */
double sw__opt_merit(const problem *p, const point *pt, int penalty);

/* ---- a combination: its runs, history and budget (batch.c) ---- */

typedef struct combo_ctx {
    problem *p;
    int combo;
    double xfix[SW_OPT_MAX_VARS]; /* discrete values set; continuous filled per point */
    sw_opt_record *hist;
    double *ys;                   /* the scaled point of each record, nc per record */
    size_t nh, cap;
    long budget;
    int penalty_mode;             /* of the current local run */
    int stop;                     /* 1 budget, 2 time, 3 cancel */
    long best;                    /* index into hist, -1 */
    int oom;
    nlopt_opt nl;                 /* the running NLopt (to force a stop) */
    int ip_iters;
    sw_opt_run *runs;
    int nruns, runs_cap;
    long *from;                   /* per record: -1 solved; else predicted (a stencil
                                   * point, values.c) from the centre of that index:
                                   * never the best, a cache hit only for the same centre */
    struct opt_states *states;    /* the steady states of the last points evaluated alone */
    int states_next;
} combo_ctx;

/* The design and steady states of one point evaluated alone (batch.c keeps
 * the last OPT_STATES, for the stencils' centres). */
#define OPT_STATES 4
typedef struct opt_states {
    long index1; /* history index + 1; 0: empty */
    sw_design d;
    sw_steady_result rs[SW_OPT_MAX_TERRAINS];
} opt_states;

/* a strictly better than b */
int sw__opt_rec_better(const problem *p, const sw_opt_record *a, const sw_opt_record *b);
/* Sets and returns c->stop: 1 budget, 2 time, 3 cancel, 0 go on. */
int sw__opt_check_stop(combo_ctx *c);
/* Evaluate n points (scaled, nc each), in parallel, and append them to the
 * history in order; points seen recently are not evaluated again.  idx[j]
 * gets the history index, or -1 when the run had to stop first. */
void sw__opt_batch(combo_ctx *c, int n, const double *ys, sw_opt_stage stage, long *idx);
/* sw__opt_batch with every point predicted from lin (one per terrain), the
 * linearization at the centre of history index centre: the records are
 * marked predicted from it. */
void sw__opt_batch_from(combo_ctx *c, int n, const double *ys, sw_opt_stage stage, long *idx, const sw__steady_lin *lin,
                        long centre);
/* Whether each of the n points is a recent record predicted from the
 * centre of index centre (then sw__opt_batch_from needs no lin). */
int sw__opt_cached_all(const combo_ctx *c, int n, const double *ys, long centre);
/* The states kept for history index k, or NULL. */
const opt_states *sw__opt_states_of(const combo_ctx *c, long k);
/* The variables (file units) of scaled point y. */
void sw__opt_y_to_x(const combo_ctx *c, const double *y, double *x);
/* One point: its history index, or -1. */
long sw__opt_eval1(combo_ctx *c, const double *y, sw_opt_stage stage);
/* Record a local run of the combination. */
void sw__opt_add_run(combo_ctx *c, int start, long evals, const char *reason);
/* Text of a stop (c->stop), or NULL. */
const char *sw__opt_stop_text(int stop);
void sw__opt_combo_free(combo_ctx *c);

/* ---- values handed to the algorithms (evaluate.c) ---- */

enum { EX_MERIT, EX_NLROWS, EX_IPROWS, EX_VALUES };
/* The values `what` of record r (1, nrows, ncons or 1 + ncons of them). */
void sw__opt_extract(const combo_ctx *c, const sw_opt_record *r, int what, double *out);
/* Finite differences in y of the values `what` at y, d[j * nc + i];
 * 0, or -1 (a point failed or the run had to stop). */
int sw__opt_fd(combo_ctx *c, const double *y, int what, double *d);

/* ---- the local runs (nlopt.c, ipopt.c) ---- */

/* "nlopt:NAME" -> the algorithm, checked to be built and to run. */
int sw__opt_nlopt_parse(const char *spec, nlopt_algorithm *out, const char *what);
/* Whether the local NLopt algorithm takes the constraints natively. */
int sw__opt_nlopt_native(const problem *p);
void sw__opt_run_nlopt(combo_ctx *c, nlopt_algorithm alg, double *y, double step, int start, unsigned long seed);
void sw__opt_run_ipopt(combo_ctx *c, double *y, int start);
/* SW_OK once Ipopt is loaded (the first call loads it: base/dynlib.h), else
 * SW_ERR_IO with why; sw__opt_run_ipopt() needs it to have succeeded. */
int sw__opt_ipopt_need(void);

/* ---- the case list of a case study (cases.c) ---- */

/* Read explicit cases from a CSV file: a header of variable keys (a subset
 * of s's variables, any order), then one row of numbers per case (an empty
 * field: the base design's value, NaN here).  *rows is malloc'ed,
 * n_rows x SW_OPT_MAX_VARS.  Errors "file:line: message" (SW_ERR_PARSE,
 * SW_ERR_IO, SW_ERR_LIMIT). */
int sw__cases_read_csv(double **rows, long *n_rows, const sw_problem *s, const char *path);

#endif
