/* Design optimization around the steady-state evaluator (issue 4).
 *
 * How a study runs (docs/optimize.md gives the reasons):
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
 *   stencil points are evaluated in parallel.
 * - Evaluations run in parallel (OpenMP) in batches: the Latin hypercube of
 *   `auto`, the stencils, the terrains of one evaluation, and the discrete
 *   combinations (NLopt only: Ipopt's MUMPS is not thread-safe).  Every batch
 *   is recorded in a fixed order, so a seed gives the same history. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <omp.h>
#include <pthread.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include <IpStdCInterface.h>
#include <nlopt.h>

#include "base/internal.h"
#include "sidewind/io.h"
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

/* ---- objectives ------------------------------------------------------------ */

static const char *const obj_text[] = {"maximize speed", "maximize body_lengths_per_cycle",
                                       "minimize cost_of_transport", "maximize worst_case_speed"};
static const char *const obj_what[] = {"speed", "body_lengths_per_cycle", "cost_of_transport",
                                       "worst_case_speed"};
static const char *const obj_qty[] = {"speed_mm_s", "body_lengths_per_cycle", "cost_of_transport",
                                      "worst_case_speed_mm_s"};
#define NOBJ 4

const char *sw_objective_str(sw_objective o) { return (unsigned)o < NOBJ ? obj_text[o] : "unknown objective"; }

const char *sw_objective_quantity(sw_objective o) { return (unsigned)o < NOBJ ? obj_qty[o] : "objective"; }

int sw_objective_from_str(const char *s, sw_objective *out)
{
    if (!s || !out) return sw__seterr(SW_ERR_INVALID, "no objective given");
    char sense[32] = "", what[96] = "", extra[8] = "";
    int n = sscanf(s, "%31s %95s %7s", sense, what, extra);
    static const char *const opts = "maximize speed, maximize body_lengths_per_cycle, minimize cost_of_transport "
                                    "or maximize worst_case_speed";
    if (n != 2) return sw__seterr(SW_ERR_INVALID, "objective '%s': give one of %s", s, opts);
    int maxi;
    if (!strcmp(sense, "maximize") || !strcmp(sense, "maximise") || !strcmp(sense, "max")) maxi = 1;
    else if (!strcmp(sense, "minimize") || !strcmp(sense, "minimise") || !strcmp(sense, "min")) maxi = 0;
    else return sw__seterr(SW_ERR_INVALID, "objective '%s': start with maximize or minimize (%s)", s, opts);
    for (int i = 0; i < NOBJ; i++) {
        if (strcmp(what, obj_what[i]) && strcmp(what, obj_qty[i])) continue;
        int want_max = i != SW_OBJ_COST_OF_TRANSPORT;
        if (maxi != want_max)
            return sw__seterr(SW_ERR_INVALID, "objective '%s': %s can only be %s (give '%s')", s, obj_what[i],
                              want_max ? "maximized" : "minimized", obj_text[i]);
        *out = (sw_objective)i;
        return SW_OK;
    }
    const char *sug = sw_suggest_among(what, obj_what, NOBJ);
    return sw__seterr(SW_ERR_INVALID, "objective '%s': unknown quantity '%s'%s%s%s (%s)", s, what,
                      sug ? " (did you mean '" : "", sug ? sug : "", sug ? "'?)" : "", opts);
}

static const char *const status_text[] = {"ok", "stuck", "infeasible", "invalid", "no_steady_state"};
const char *sw_eval_status_str(sw_eval_status s) { return (unsigned)s < 5 ? status_text[s] : "unknown"; }

static const char *const stage_text[] = {"start", "global", "local", "gradient", "check"};
const char *sw_opt_stage_str(sw_opt_stage s) { return (unsigned)s < 5 ? stage_text[s] : "unknown"; }

/* ---- named quantities -------------------------------------------------------- */

/* A getter returns 1 and the value, or 0 when the quantity does not apply. */
typedef int (*qty_fn)(const sw_design *d, const sw_derived *v, const sw_steady_result *r, double *out);

typedef struct qty_entry {
    sw_opt_quantity_info info;
    qty_fn fn;
    double typical; /* a violation unit when a bound is 0 */
} qty_entry;

#define DER(fname, expr)                                                                      \
    static int fname(const sw_design *d, const sw_derived *v, const sw_steady_result *r, double *out) \
    {                                                                                         \
        (void)d;                                                                              \
        (void)v;                                                                              \
        (void)r;                                                                              \
        *out = (expr);                                                                        \
        return 1;                                                                             \
    }

DER(q_amplitude, v->amplitude * MM)
DER(q_axial_length, v->axial_length * MM)
DER(q_wavelength, v->wavelength * MM)
DER(q_wave_bound, v->wave_speed_bound * MM)
DER(q_backbone, v->backbone_length * MM)
DER(q_helix_d, v->helix_diameter * MM)
DER(q_inner_d, v->inner_diameter * MM)
DER(q_envelope, v->helix_envelope * MM)
DER(q_clearance, (v->inner_diameter - v->helix_envelope) * MM)
DER(q_bend_r, v->min_bend_radius * MM)
DER(q_bend_margin, (v->min_bend_radius - 0.5 * d->shell_diameter) * MM)
DER(q_curv, v->max_curvature)
DER(q_shells, (double)v->shell_count)
DER(q_in_holes, (double)v->slope_in_hole_set)
DER(q_speed, r->speed * MM)
DER(q_blpc, r->body_lengths_per_cycle)
DER(q_lateral, r->vy * MM)
DER(q_axial, r->vx * MM)
DER(q_heading, r->heading / SW_DEG)
DER(q_ride, r->ride_height * MM)
DER(q_sinkage, r->sinkage * MM)
DER(q_power, r->power)
DER(q_torque, r->torque)
DER(q_cot, r->cost_of_transport)
DER(q_wave_margin, (r->wave_bound - r->speed) * MM)
DER(q_stick, r->stick_margin / (d->mass * SW_G))

static int q_foot(const sw_design *d, const sw_derived *v, const sw_steady_result *r, double *out)
{
    (void)v;
    *out = r->foot_depth * MM;
    return d->foot_width > 0;
}

/* The cycle-averaged moments about the body's centre, in N m and in m g R
 * (R the shell radius, as sidewind eval); not applicable when the solver
 * gave none. */
#define MOMENT(fname, expr)                                                                   \
    static int fname(const sw_design *d, const sw_derived *v, const sw_steady_result *r, double *out) \
    {                                                                                         \
        (void)d;                                                                              \
        (void)v;                                                                              \
        *out = (expr);                                                                        \
        return !isnan(*out);                                                                  \
    }

MOMENT(q_roll, r->roll_moment)
MOMENT(q_roll_mgr, r->roll_moment / (d->mass * SW_G * 0.5 * d->shell_diameter))
MOMENT(q_yaw, r->yaw_moment)
MOMENT(q_yaw_mgr, r->yaw_moment / (d->mass * SW_G * 0.5 * d->shell_diameter))

static int q_torque_margin(const sw_design *d, const sw_derived *v, const sw_steady_result *r, double *out)
{
    (void)v;
    *out = r->torque_margin;
    return d->stall_torque > 0 && d->no_load_rps > 0;
}

/* The quantities constraints can bound, besides the design keys.  A new
 * one (for example the shell chain's bend check of the parts module,
 * `chain_bend_margin_deg`) is one row here: a name, its kind, a getter. */
static const qty_entry qtys[] = {
    {{"amplitude_mm", SW_QTY_DERIVED, "wave amplitude A = L cos(alpha) / (2 pi n), mm"}, q_amplitude, 10},
    {{"axial_length_mm", SW_QTY_DERIVED, "length along the body axis X = L sin(alpha), mm"}, q_axial_length, 300},
    {{"wavelength_mm", SW_QTY_DERIVED, "axial wavelength X / n, mm"}, q_wavelength, 150},
    {{"wave_speed_bound_mm_s", SW_QTY_DERIVED, "wave bound L omega cos(theta) cos(alpha) / (2 pi n), mm/s"}, q_wave_bound, 100},
    {{"backbone_length_mm", SW_QTY_DERIVED, "arc length of the planar backbone, mm"}, q_backbone, 300},
    {{"helix_diameter_mm", SW_QTY_DERIVED, "helix diameter 2A, mm"}, q_helix_d, 30},
    {{"inner_diameter_mm", SW_QTY_DERIVED, "shell inner diameter, mm"}, q_inner_d, 30},
    {{"helix_envelope_mm", SW_QTY_DERIVED, "helix diameter + rod diameter, mm"}, q_envelope, 30},
    {{"helix_clearance_mm", SW_QTY_DERIVED, "shell inner diameter - helix envelope (>= 0: the helix fits), mm"}, q_clearance, 1},
    {{"min_bend_radius_mm", SW_QTY_DERIVED, "smallest bend radius of the backbone, mm"}, q_bend_r, 40},
    {{"bend_radius_margin_mm", SW_QTY_DERIVED, "smallest bend radius - shell radius (> 0: the tube does not fold), mm"}, q_bend_margin, 10},
    {{"max_curvature_per_m", SW_QTY_DERIVED, "largest backbone curvature, 1/m"}, q_curv, 20},
    {{"shell_count", SW_QTY_DERIVED, "shells strung along the backbone"}, q_shells, 20},
    {{"slope_in_hole_set", SW_QTY_DERIVED, "1 if the slope is one of the anchor's holes, else 0"}, q_in_holes, 1},
    {{"speed_mm_s", SW_QTY_RESULT, "steady speed, mm/s"}, q_speed, 10},
    {{"body_lengths_per_cycle", SW_QTY_RESULT, "speed / motor rps / axial length"}, q_blpc, 0.02},
    {{"lateral_speed_mm_s", SW_QTY_RESULT, "lateral speed v_y, mm/s"}, q_lateral, 10},
    {{"axial_speed_mm_s", SW_QTY_RESULT, "axial speed v_x, mm/s"}, q_axial, 10},
    {{"heading_deg", SW_QTY_RESULT, "heading atan2(v_y, v_x), deg"}, q_heading, 90},
    {{"ride_height_mm", SW_QTY_RESULT, "ride height of the body axis, mm"}, q_ride, 10},
    {{"sinkage_mm", SW_QTY_RESULT, "depth of the shells' lowest point, mm"}, q_sinkage, 10},
    {{"foot_depth_mm", SW_QTY_RESULT, "depth of the feet's lower edge (no feet: not applicable), mm"}, q_foot, 10},
    {{"power_W", SW_QTY_RESULT, "mechanical power into the sand, W"}, q_power, 0.1},
    {{"torque_Nm", SW_QTY_RESULT, "motor torque P / omega, N m"}, q_torque, 0.01},
    {{"cost_of_transport", SW_QTY_RESULT, "P / (m g speed); infinite when stuck"}, q_cot, 10},
    {{"torque_margin_Nm", SW_QTY_RESULT, "motor torque line minus the torque needed (no line: not applicable), N m"}, q_torque_margin, 0.01},
    {{"roll_moment_Nm", SW_QTY_RESULT, "cycle-averaged roll moment of the sand about the body axis, N m"}, q_roll, 0.01},
    {{"roll_moment_mgR", SW_QTY_RESULT, "roll moment in m g R (R: shell radius)"}, q_roll_mgr, 0.1},
    {{"yaw_moment_Nm", SW_QTY_RESULT, "cycle-averaged yaw moment about the vertical through the centre, N m"}, q_yaw, 0.01},
    {{"yaw_moment_mgR", SW_QTY_RESULT, "yaw moment in m g R (R: shell radius)"}, q_yaw_mgr, 0.1},
    {{"wave_bound_margin_mm_s", SW_QTY_RESULT, "wave bound minus speed (>= 0: within the bound), mm/s"}, q_wave_margin, 10},
    {{"stick_margin_mg", SW_QTY_RESULT, "net force resisting a start, m g (> 0: stuck)"}, q_stick, 0.1},
};
#define NQTY (sizeof qtys / sizeof qtys[0])

size_t sw_opt_quantity_count(void) { return NQTY; }

const sw_opt_quantity_info *sw_opt_quantity_at(size_t i) { return i < NQTY ? &qtys[i].info : NULL; }

/* The numeric design keys as quantities (built once). */
static sw_opt_quantity_info dkeys[64];
static size_t n_dkeys;
static pthread_once_t dkeys_once = PTHREAD_ONCE_INIT;

static void dkeys_build(void)
{
    for (size_t i = 0; i < sw_design_key_count() && n_dkeys < 64; i++) {
        const sw_key_info *k = sw_design_key(i);
        if (k->type != SW_KEY_NUMBER && k->type != SW_KEY_INTEGER) continue;
        dkeys[n_dkeys].name = k->key;
        dkeys[n_dkeys].kind = SW_QTY_DESIGN;
        dkeys[n_dkeys].help = k->help;
        n_dkeys++;
    }
}

static const qty_entry *qty_entry_find(const char *name)
{
    for (size_t i = 0; i < NQTY; i++)
        if (!strcmp(qtys[i].info.name, name)) return &qtys[i];
    return NULL;
}

const sw_opt_quantity_info *sw_opt_quantity_find(const char *name)
{
    if (!name) return NULL;
    const qty_entry *e = qty_entry_find(name);
    if (e) return &e->info;
    pthread_once(&dkeys_once, dkeys_build);
    for (size_t i = 0; i < n_dkeys; i++)
        if (!strcmp(dkeys[i].name, name)) return &dkeys[i];
    return NULL;
}

const char *sw_opt_quantity_suggest(const char *name)
{
    if (!name) return NULL;
    pthread_once(&dkeys_once, dkeys_build);
    const char *names[NQTY + 64];
    size_t n = 0;
    for (size_t i = 0; i < NQTY; i++) names[n++] = qtys[i].info.name;
    for (size_t i = 0; i < n_dkeys; i++) names[n++] = dkeys[i].name;
    /* the name with its unit left out ("amplitude" -> "amplitude_mm") */
    size_t l = strlen(name);
    for (size_t i = 0; i < n; i++)
        if (l > 0 && !strncmp(names[i], name, l) && names[i][l] == '_') return names[i];
    return sw_suggest_among(name, names, n);
}

/* Value of quantity e (NULL: design key `name`); returns 1, or 0 when it
 * does not apply. */
static int qty_value(const qty_entry *e, const char *name, const sw_design *d, const sw_derived *v,
                     const sw_steady_result *r, double *out)
{
    if (!e) {
        *out = NAN;
        return sw_design_get(d, name, out) == SW_OK;
    }
    if (e->info.kind == SW_QTY_RESULT && !r) {
        *out = NAN;
        return 0;
    }
    if (!e->fn(d, v, r, out)) {
        *out = NAN;
        return 0;
    }
    return 1;
}

int sw_opt_quantity_eval(double *out, const char *name, const sw_design *d, const sw_steady_result *r)
{
    if (!out || !name || !d) return sw__seterr(SW_ERR_INVALID, "sw_opt_quantity_eval: NULL argument");
    const sw_opt_quantity_info *q = sw_opt_quantity_find(name);
    if (!q) return sw__seterr(SW_ERR_INVALID, "unknown quantity '%s'", name);
    if (q->kind == SW_QTY_RESULT && !r)
        return sw__seterr(SW_ERR_INVALID, "quantity '%s' needs a steady-state result", name);
    sw_derived v;
    sw_design_derive(&v, d);
    qty_value(qty_entry_find(name), name, d, &v, r, out);
    return SW_OK;
}

/* ---- the study: defaults, helpers, validation ------------------------------------ */

void sw_study_init(sw_study *out)
{
    memset(out, 0, sizeof *out);
    snprintf(out->name, sizeof out->name, "study");
    sw_design_default(&out->base);
    out->n_terrains = 1;
    sw_terrain_default(&out->terrains[0]);
    out->weights[0] = 1.0;
    out->objective = SW_OBJ_SPEED;
    snprintf(out->algorithm, sizeof out->algorithm, "auto");
    snprintf(out->local_algorithm, sizeof out->local_algorithm, "nlopt:LN_COBYLA");
    out->global_samples = 0;
    out->starts = 1;
    out->max_evaluations = 500;
    out->max_time = 0;
    out->xtol = 1e-4;
    out->ftol_rel = 1e-9;
    out->constraint_tol = 0;
    out->penalty = 10;
    out->seed = 1;
    out->max_combinations = 64;
    out->stuck_guidance = 1;
    out->threads = 0;
    out->model = (sw_model_options)SW_MODEL_OPTIONS_INIT;
}

static int check_key(const char *key)
{
    const sw_key_info *k = sw_design_key_find(key);
    if (!k || (k->type != SW_KEY_NUMBER && k->type != SW_KEY_INTEGER)) {
        const char *s = sw_design_key_suggest(key);
        return sw__seterr(SW_ERR_INVALID, "'%s' is not a numeric design key%s%s%s", key, s ? " (did you mean '" : "",
                          s ? s : "", s ? "'?)" : "");
    }
    return SW_OK;
}

/* A value the key accepts (sw_design_set's range check and message). */
static int check_value(const sw_design *base, const char *key, double v)
{
    sw_design d = *base;
    return sw_design_set(&d, key, v);
}

int sw_study_add_range(sw_study *s, const char *key, double lower, double upper)
{
    if (!s || !key) return sw__seterr(SW_ERR_INVALID, "sw_study_add_range: NULL argument");
    if (s->n_vars >= SW_OPT_MAX_VARS) return sw__seterr(SW_ERR_LIMIT, "at most %d variables", SW_OPT_MAX_VARS);
    int st = check_key(key);
    if (st) return st;
    if (strlen(key) >= SW_OPT_KEY_MAX) return sw__seterr(SW_ERR_LIMIT, "key '%s' is too long", key);
    sw_opt_variable *v = &s->vars[s->n_vars];
    memset(v, 0, sizeof *v);
    snprintf(v->key, sizeof v->key, "%s", key);
    v->lower = lower;
    v->upper = upper;
    v->start = NAN;
    s->n_vars++;
    return SW_OK;
}

int sw_study_add_set(sw_study *s, const char *key, int n, const double *values)
{
    if (!s || !key || (n > 0 && !values)) return sw__seterr(SW_ERR_INVALID, "sw_study_add_set: NULL argument");
    if (s->n_vars >= SW_OPT_MAX_VARS) return sw__seterr(SW_ERR_LIMIT, "at most %d variables", SW_OPT_MAX_VARS);
    if (n < 1 || n > SW_OPT_MAX_VALUES)
        return sw__seterr(SW_ERR_LIMIT, "%s: %d values; give 1 to %d", key, n, SW_OPT_MAX_VALUES);
    int st = check_key(key);
    if (st) return st;
    if (strlen(key) >= SW_OPT_KEY_MAX) return sw__seterr(SW_ERR_LIMIT, "key '%s' is too long", key);
    sw_opt_variable *v = &s->vars[s->n_vars];
    memset(v, 0, sizeof *v);
    snprintf(v->key, sizeof v->key, "%s", key);
    v->discrete = 1;
    v->n_values = n;
    for (int i = 0; i < n; i++) v->values[i] = values[i];
    v->lower = v->upper = v->start = NAN;
    s->n_vars++;
    return SW_OK;
}

int sw_study_add_constraint(sw_study *s, const char *quantity, double lower, double upper)
{
    if (!s || !quantity) return sw__seterr(SW_ERR_INVALID, "sw_study_add_constraint: NULL argument");
    if (s->n_constraints >= SW_OPT_MAX_CONSTRAINTS - 4)
        return sw__seterr(SW_ERR_LIMIT, "at most %d constraints", SW_OPT_MAX_CONSTRAINTS - 4);
    if (!sw_opt_quantity_find(quantity)) {
        const char *sug = sw_opt_quantity_suggest(quantity);
        return sw__seterr(SW_ERR_INVALID, "unknown quantity '%s'%s%s%s", quantity, sug ? " (did you mean '" : "",
                          sug ? sug : "", sug ? "'?)" : "");
    }
    sw_opt_constraint *c = &s->constraints[s->n_constraints];
    memset(c, 0, sizeof *c);
    snprintf(c->quantity, sizeof c->quantity, "%s", quantity);
    c->lower = lower;
    c->upper = upper;
    s->n_constraints++;
    return SW_OK;
}

/* "nlopt:NAME" -> the algorithm; checks that this NLopt has it built and
 * that it runs on a box-bounded problem (a few evaluations of a quadratic). */
static double trial_f(unsigned n, const double *x, double *grad, void *data)
{
    (void)data;
    double f = 0;
    for (unsigned i = 0; i < n; i++) {
        double c = x[i] - 0.3 - 0.2 * i;
        f += c * c;
        if (grad) grad[i] = 2 * c;
    }
    return f;
}

static int nlopt_parse(const char *spec, nlopt_algorithm *out, const char *what)
{
    const char *name = spec + 6; /* after "nlopt:" */
    char up[SW_OPT_ALGO_MAX];
    size_t n = strlen(name);
    if (n == 0 || n >= sizeof up) return sw__seterr(SW_ERR_INVALID, "%s '%s': give nlopt:NAME, e.g. nlopt:LN_COBYLA", what, spec);
    for (size_t i = 0; i <= n; i++) up[i] = (char)(name[i] >= 'a' && name[i] <= 'z' ? name[i] - 32 : name[i]);
    const char *u = !strncmp(up, "NLOPT_", 6) ? up + 6 : up;
    int a = (int)nlopt_algorithm_from_string(u);
    if (a < 0 || a >= NLOPT_NUM_ALGORITHMS) {
        const char *names[NLOPT_NUM_ALGORITHMS];
        for (int i = 0; i < NLOPT_NUM_ALGORITHMS; i++) names[i] = nlopt_algorithm_to_string((nlopt_algorithm)i);
        const char *sug = sw_suggest_among(u, names, NLOPT_NUM_ALGORITHMS);
        return sw__seterr(SW_ERR_INVALID, "%s '%s': NLopt has no algorithm '%s'%s%s%s", what, spec, u,
                          sug ? " (did you mean 'nlopt:" : "", sug ? sug : "", sug ? "'?)" : "");
    }
    nlopt_opt o = nlopt_create((nlopt_algorithm)a, 2);
    if (!o) return sw__seterr(SW_ERR_INVALID, "%s '%s': NLopt cannot create it", what, spec);
    double lb[2] = {0, 0}, ub[2] = {1, 1}, x[2] = {0.5, 0.5}, f;
    nlopt_set_lower_bounds(o, lb);
    nlopt_set_upper_bounds(o, ub);
    nlopt_set_min_objective(o, trial_f, NULL);
    nlopt_set_maxeval(o, 30);
    nlopt_opt lo = nlopt_create(NLOPT_LN_BOBYQA, 2);
    if (lo) {
        nlopt_set_maxeval(lo, 10);
        nlopt_set_local_optimizer(o, lo);
        nlopt_destroy(lo);
    }
    nlopt_srand(1);
    nlopt_result r = nlopt_optimize(o, x, &f);
    int st = SW_OK;
    if (r < 0 && r != NLOPT_ROUNDOFF_LIMITED && r != NLOPT_FORCED_STOP) {
        const char *m = nlopt_get_errmsg(o);
        st = sw__seterr(SW_ERR_INVALID, "%s '%s' does not run in this NLopt build (%s%s%s)", what, spec,
                        nlopt_result_to_string(r), m ? ": " : "", m ? m : "");
    }
    nlopt_destroy(o);
    if (!st) *out = (nlopt_algorithm)a;
    return st;
}

static int name_ok(const char *s)
{
    size_t n = strlen(s);
    if (n == 0 || !strcmp(s, ".") || !strcmp(s, "..") || s[0] == ' ' || s[n - 1] == ' ') return 0;
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)s[i];
        if (c < 0x20 || c == 0x7F || strchr("/\\:*?\"<>|", c)) return 0;
    }
    return 1;
}

static long combos_product(const sw_study *s)
{
    long n = 1;
    for (int i = 0; i < s->n_vars; i++)
        if (s->vars[i].discrete) {
            n *= s->vars[i].n_values;
            if (n > 1000000000L) return 1000000001L;
        }
    return n;
}

int sw_study_validate(const sw_study *s)
{
    if (!s) return sw__seterr(SW_ERR_INVALID, "study is NULL");
    if (!name_ok(s->name))
        return sw__seterr(SW_ERR_RANGE, "study name '%s' is not usable as a folder name", s->name);
    /* The base design itself need not be valid (the variables change it;
     * a rejected start point is replaced, see run_combo): each point is
     * validated when it is evaluated. */
    int st;
    if (s->n_terrains < 1 || s->n_terrains > SW_OPT_MAX_TERRAINS)
        return sw__seterr(SW_ERR_RANGE, "%d terrains: give 1 to %d", s->n_terrains, SW_OPT_MAX_TERRAINS);
    for (int i = 0; i < s->n_terrains; i++) {
        if ((st = sw_terrain_validate(&s->terrains[i]))) return st;
        if (!(s->weights[i] > 0) || !isfinite(s->weights[i]))
            return sw__seterr(SW_ERR_RANGE, "terrain %s: weight %g must be a positive number", s->terrains[i].name,
                              s->weights[i]);
    }
    if ((unsigned)s->objective >= NOBJ) return sw__seterr(SW_ERR_RANGE, "unknown objective %d", (int)s->objective);
    if (s->n_vars < 1 || s->n_vars > SW_OPT_MAX_VARS)
        return sw__seterr(SW_ERR_RANGE, "%d variables: give 1 to %d", s->n_vars, SW_OPT_MAX_VARS);
    int nc = 0;
    for (int i = 0; i < s->n_vars; i++) {
        const sw_opt_variable *v = &s->vars[i];
        if ((st = check_key(v->key))) return st;
        for (int j = 0; j < i; j++)
            if (!strcmp(s->vars[j].key, v->key)) return sw__seterr(SW_ERR_INVALID, "variable %s is given twice", v->key);
        if (v->discrete) {
            if (v->n_values < 1 || v->n_values > SW_OPT_MAX_VALUES)
                return sw__seterr(SW_ERR_LIMIT, "%s: %d values; give 1 to %d", v->key, v->n_values, SW_OPT_MAX_VALUES);
            for (int k = 0; k < v->n_values; k++) {
                if ((st = check_value(&s->base, v->key, v->values[k]))) return st;
                for (int j = 0; j < k; j++)
                    if (v->values[j] == v->values[k])
                        return sw__seterr(SW_ERR_INVALID, "%s: the value %g is given twice", v->key, v->values[k]);
            }
        } else {
            nc++;
            if (!isfinite(v->lower) || !isfinite(v->upper) || !(v->lower < v->upper))
                return sw__seterr(SW_ERR_RANGE, "%s: bounds [%g, %g]: need finite min < max", v->key, v->lower, v->upper);
            if ((st = check_value(&s->base, v->key, v->lower)) || (st = check_value(&s->base, v->key, v->upper))) {
                char m[900];
                snprintf(m, sizeof m, "%s", sw_errmsg());
                return sw__seterr(st, "bounds of %s: %s", v->key, m);
            }
            if (!isnan(v->start) && !(v->start >= v->lower && v->start <= v->upper))
                return sw__seterr(SW_ERR_RANGE, "%s: start %g is outside [%g, %g]", v->key, v->start, v->lower, v->upper);
        }
    }
    if (s->n_constraints < 0 || s->n_constraints > SW_OPT_MAX_CONSTRAINTS - 4)
        return sw__seterr(SW_ERR_LIMIT, "%d constraints: at most %d", s->n_constraints, SW_OPT_MAX_CONSTRAINTS - 4);
    for (int i = 0; i < s->n_constraints; i++) {
        const sw_opt_constraint *c = &s->constraints[i];
        if (!sw_opt_quantity_find(c->quantity)) {
            const char *sug = sw_opt_quantity_suggest(c->quantity);
            return sw__seterr(SW_ERR_INVALID, "constraint on unknown quantity '%s'%s%s%s", c->quantity,
                              sug ? " (did you mean '" : "", sug ? sug : "", sug ? "'?)" : "");
        }
        for (int j = 0; j < i; j++)
            if (!strcmp(s->constraints[j].quantity, c->quantity))
                return sw__seterr(SW_ERR_INVALID, "constraint %s is given twice (give min and max in one)", c->quantity);
        if (isnan(c->lower) || isnan(c->upper) || (isinf(c->lower) && isinf(c->upper)) || c->lower > c->upper ||
            c->lower == INFINITY || c->upper == -INFINITY)
            return sw__seterr(SW_ERR_RANGE, "constraint %s: need a min, a max or both, with min <= max", c->quantity);
        if (!(c->scale >= 0) || !isfinite(c->scale))
            return sw__seterr(SW_ERR_RANGE, "constraint %s: scale must be >= 0 (0: automatic)", c->quantity);
    }
    nlopt_algorithm a;
    int uses_ipopt = 0;
    if (!strcmp(s->algorithm, "auto")) {
        if (!strcmp(s->local_algorithm, "ipopt")) uses_ipopt = 1;
        else if (strncmp(s->local_algorithm, "nlopt:", 6))
            return sw__seterr(SW_ERR_INVALID, "local_algorithm '%s': give nlopt:NAME or ipopt", s->local_algorithm);
        else if ((st = nlopt_parse(s->local_algorithm, &a, "local_algorithm"))) return st;
    } else if (!strcmp(s->algorithm, "ipopt")) {
        uses_ipopt = 1;
    } else if (!strncmp(s->algorithm, "nlopt:", 6)) {
        if ((st = nlopt_parse(s->algorithm, &a, "algorithm"))) return st;
        if (strncmp(s->local_algorithm, "nlopt:", 6))
            return sw__seterr(SW_ERR_INVALID, "local_algorithm '%s': with an NLopt algorithm give nlopt:NAME",
                              s->local_algorithm);
        if ((st = nlopt_parse(s->local_algorithm, &a, "local_algorithm"))) return st;
    } else {
        return sw__seterr(SW_ERR_INVALID, "algorithm '%s': give auto, ipopt or nlopt:NAME (e.g. nlopt:LN_COBYLA)",
                          s->algorithm);
    }
    (void)uses_ipopt;
    (void)nc;
    if (s->global_samples < 0 || s->global_samples > 100000)
        return sw__seterr(SW_ERR_RANGE, "global_samples = %d: give 0 (automatic) to 100000", s->global_samples);
    if (s->starts < 1 || s->starts > 1000) return sw__seterr(SW_ERR_RANGE, "starts = %d: give 1 to 1000", s->starts);
    if (s->max_evaluations < 1 || s->max_evaluations > 100000000L)
        return sw__seterr(SW_ERR_RANGE, "max_evaluations = %ld: give 1 to 1e8", s->max_evaluations);
    if (!(s->max_time >= 0) || !isfinite(s->max_time))
        return sw__seterr(SW_ERR_RANGE, "max_time_s must be >= 0 (0: no limit)");
    if (!(s->xtol >= 0 && s->xtol < 1)) return sw__seterr(SW_ERR_RANGE, "xtol = %g: give 0 <= xtol < 1", s->xtol);
    if (!(s->ftol_rel >= 0 && s->ftol_rel < 1))
        return sw__seterr(SW_ERR_RANGE, "ftol_rel = %g: give 0 <= ftol_rel < 1", s->ftol_rel);
    if (!(s->constraint_tol >= 0) || !isfinite(s->constraint_tol))
        return sw__seterr(SW_ERR_RANGE, "constraint_tolerance must be >= 0");
    if (!(s->penalty > 0) || !isfinite(s->penalty)) return sw__seterr(SW_ERR_RANGE, "penalty must be > 0");
    if (s->max_combinations < 1 || s->max_combinations > 1000000)
        return sw__seterr(SW_ERR_RANGE, "max_combinations = %d: give 1 to 1000000", s->max_combinations);
    if (s->threads < 0 || s->threads > 4096) return sw__seterr(SW_ERR_RANGE, "threads = %d: give 0 to 4096", s->threads);
    if ((st = sw_model_options_validate(&s->model))) return st;
    return SW_OK;
}

/* ---- the problem of one study --------------------------------------------------- */

typedef struct cons_rt {
    const qty_entry *q;  /* NULL: a design key */
    sw_quantity_kind kind;
    double scale;
} cons_rt;

typedef enum { ALG_NLOPT, ALG_IPOPT } alg_kind;

typedef struct problem {
    const sw_study *s;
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

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void add_implicit(problem *p, const char *q, double lower)
{
    for (int i = 0; i < p->ncons; i++)
        if (!strcmp(p->cons[i].quantity, q)) return; /* the study bounds it itself */
    if (p->ncons >= SW_OPT_MAX_CONSTRAINTS) return;
    sw_opt_constraint *c = &p->cons[p->ncons++];
    memset(c, 0, sizeof *c);
    snprintf(c->quantity, sizeof c->quantity, "%s", q);
    c->lower = lower;
    c->upper = INFINITY;
    c->implicit = 1;
}

static int prob_init(problem *p, const sw_study *s)
{
    memset(p, 0, sizeof *p);
    int st = sw_study_validate(s);
    if (st) return st;
    p->s = s;
    for (int i = 0; i < s->n_vars; i++) {
        if (s->vars[i].discrete) {
            p->dv[p->nd++] = i;
        } else {
            p->lo[p->nc] = s->vars[i].lower;
            p->hi[p->nc] = s->vars[i].upper;
            p->cv[p->nc++] = i;
        }
    }
    double ws = 0;
    for (int i = 0; i < s->n_terrains; i++) ws += s->weights[i];
    for (int i = 0; i < s->n_terrains; i++) p->w[i] = s->weights[i] / ws;
    p->sense = s->objective == SW_OBJ_COST_OF_TRANSPORT ? 1.0 : -1.0;
    sw_derived bv;
    sw_design_derive(&bv, &s->base);
    /* objective scale: the base design's wave bound, an upper bound of its speed */
    switch (s->objective) {
    case SW_OBJ_SPEED:
    case SW_OBJ_WORST_CASE_SPEED: p->fscale = bv.wave_speed_bound * MM; break;
    case SW_OBJ_BODY_LENGTHS_PER_CYCLE: p->fscale = bv.wave_speed_bound / (s->base.motor_rps * bv.axial_length); break;
    case SW_OBJ_COST_OF_TRANSPORT: p->fscale = 10.0; break;
    }
    if (!(p->fscale > 0) || !isfinite(p->fscale)) p->fscale = 1.0;
    /* constraints: the study's, then the implicit ones it does not bound itself */
    for (int i = 0; i < s->n_constraints; i++) p->cons[p->ncons++] = s->constraints[i];
    add_implicit(p, "helix_clearance_mm", 0.0);
    add_implicit(p, "bend_radius_margin_mm", 0.0);
    add_implicit(p, "wave_bound_margin_mm_s", 0.0);
    int motor = s->base.stall_torque > 0 && s->base.no_load_rps > 0;
    for (int i = 0; i < s->n_vars; i++)
        if (!strcmp(s->vars[i].key, "motor.stall_torque_Nm") || !strcmp(s->vars[i].key, "motor.no_load_rps")) motor = 1;
    if (motor) add_implicit(p, "torque_margin_Nm", 0.0);
    p->nrows = 0;
    for (int i = 0; i < p->ncons; i++) {
        sw_opt_constraint *c = &p->cons[i];
        cons_rt *r = &p->crt[i];
        r->q = qty_entry_find(c->quantity);
        r->kind = r->q ? r->q->info.kind : SW_QTY_DESIGN;
        double sc = c->scale;
        if (!(sc > 0)) {
            sc = 0;
            if (isfinite(c->lower)) sc = fabs(c->lower);
            if (isfinite(c->upper) && fabs(c->upper) > sc) sc = fabs(c->upper);
            if (!(sc > 0)) {
                if (r->q) sc = r->q->typical;
                else if (sw_design_get(&s->base, c->quantity, &sc) != SW_OK || !(fabs(sc) > 0)) sc = 1.0;
                sc = fabs(sc);
            }
        }
        r->scale = sc;
        p->nrows += isfinite(c->lower) + isfinite(c->upper);
    }
    p->nthreads = s->threads > 0 ? s->threads : omp_get_max_threads();
    if (p->nthreads < 1) p->nthreads = 1;
    p->is_auto = !strcmp(s->algorithm, "auto");
    const char *local = p->is_auto ? s->local_algorithm : s->algorithm;
    if (!strcmp(local, "ipopt")) {
        p->local_kind = ALG_IPOPT;
    } else {
        p->local_kind = ALG_NLOPT;
        nlopt_parse(local, &p->nl_alg, "algorithm");
    }
    if (!strncmp(s->local_algorithm, "nlopt:", 6)) nlopt_parse(s->local_algorithm, &p->nl_local, "local_algorithm");
    else p->nl_local = NLOPT_LN_BOBYQA;
    /* Ipopt's linear solver (MUMPS) keeps global state: one Ipopt at a time */
    p->parallel_runs = p->local_kind != ALG_IPOPT;
    p->n_samples = s->global_samples > 0 ? s->global_samples : (12 * p->nc > 24 ? 12 * p->nc : 24);
    p->best_obj = NAN;
    p->t0 = now_s();
    return SW_OK;
}

/* ---- one evaluation ---------------------------------------------------------------- */

typedef struct point {
    sw_opt_record rec;
    double guided; /* objective the optimizer sees (objective units); NaN: none */
    int failed;    /* invalid design or no steady state */
} point;

static int is_failed(sw_eval_status s) { return s == SW_EVAL_INVALID || s == SW_EVAL_NO_STEADY; }
static int is_feasible(sw_eval_status s) { return s == SW_EVAL_OK || s == SW_EVAL_STUCK; }

/* Scaled violation of constraint j at value v (< 0: slack); NaN v: 0. */
static double violation_of(const problem *p, int j, double v)
{
    if (isnan(v)) return -INFINITY;
    const sw_opt_constraint *c = &p->cons[j];
    double sc = p->crt[j].scale, vi = -INFINITY;
    if (isfinite(c->lower)) vi = (c->lower - v) / sc;
    if (isfinite(c->upper)) {
        double u = (v - c->upper) / sc;
        if (u > vi) vi = u;
    }
    if (isnan(vi)) vi = ROW_CAP; /* inf - inf */
    return vi;
}

/* Evaluate the design at x (every variable, file units) on every terrain.
 * Pure: safe to call from several threads.  rs (if not NULL) gets the
 * steady states. */
static void eval_point(const problem *p, const double *x, point *pt, sw_design *dout, sw_steady_result *rs_out)
{
    const sw_study *s = p->s;
    sw_opt_record *rec = &pt->rec;
    memset(pt, 0, sizeof *pt);
    pt->guided = NAN;
    rec->objective = NAN;
    rec->merit = NAN;
    for (int i = 0; i < s->n_vars; i++) rec->x[i] = x[i];
    for (int k = 0; k < SW_OPT_MAX_TERRAINS; k++) rec->speed[k] = rec->stick_margin[k] = NAN;
    for (int j = 0; j < SW_OPT_MAX_CONSTRAINTS; j++) rec->constraint[j] = NAN;
    sw_design d = s->base;
    for (int i = 0; i < s->n_vars; i++)
        if (sw_design_set(&d, s->vars[i].key, x[i]) != SW_OK) {
            rec->status = SW_EVAL_INVALID;
            snprintf(rec->message, sizeof rec->message, "%s", sw_errmsg());
            pt->failed = 1;
            if (dout) *dout = d;
            return;
        }
    if (dout) *dout = d;
    sw_derived dv;
    sw_design_derive(&dv, &d);
    /* design and derived quantities: known before any solve */
    for (int j = 0; j < p->ncons; j++)
        if (p->crt[j].kind != SW_QTY_RESULT) qty_value(p->crt[j].q, p->cons[j].quantity, &d, &dv, NULL, &rec->constraint[j]);
    if (sw_design_validate(&d) != SW_OK) {
        rec->status = SW_EVAL_INVALID;
        snprintf(rec->message, sizeof rec->message, "%s", sw_errmsg());
        pt->failed = 1;
    } else {
        int nt = s->n_terrains;
        sw_steady_result rsl[SW_OPT_MAX_TERRAINS];
        sw_steady_result *rs = rs_out ? rs_out : rsl;
        int sts[SW_OPT_MAX_TERRAINS];
        char msgs[SW_OPT_MAX_TERRAINS][SW_OPT_MSG_MAX];
#pragma omp parallel for num_threads(p->nthreads) schedule(static, 1) if (nt > 1 && !omp_in_parallel())
        for (int k = 0; k < nt; k++) {
            sts[k] = sw_steady_solve(&rs[k], &d, &s->terrains[k], &s->model);
            msgs[k][0] = '\0';
            if (sts[k]) snprintf(msgs[k], sizeof msgs[k], "%.190s", rs[k].message[0] ? rs[k].message : sw_errmsg());
        }
        double mg = d.mass * SW_G;
        for (int k = 0; k < nt; k++) {
            if (sts[k]) {
                if (!pt->failed)
                    snprintf(rec->message, sizeof rec->message, "no steady state on %.40s: %.130s", s->terrains[k].name,
                             msgs[k]);
                rec->status = SW_EVAL_NO_STEADY;
                pt->failed = 1;
                continue;
            }
            rec->speed[k] = rs[k].speed * MM;
            rec->stuck[k] = rs[k].stuck;
            rec->stick_margin[k] = rs[k].stick_margin / mg;
        }
        if (!pt->failed) {
            /* result quantities: the worst terrain of each */
            for (int j = 0; j < p->ncons; j++) {
                if (p->crt[j].kind != SW_QTY_RESULT) continue;
                double worst = NAN, wv = -INFINITY;
                for (int k = 0; k < nt; k++) {
                    double v;
                    if (!qty_value(p->crt[j].q, p->cons[j].quantity, &d, &dv, &rs[k], &v)) continue;
                    double vi = violation_of(p, j, v);
                    if (isnan(worst) || vi > wv) {
                        worst = v;
                        wv = vi;
                    }
                }
                rec->constraint[j] = worst;
            }
            /* the objective, and what the optimizer sees */
            double obj = 0, guided = 0;
            int any_stuck = 0;
            for (int k = 0; k < nt; k++) any_stuck |= rs[k].stuck;
            switch (s->objective) {
            case SW_OBJ_SPEED:
            case SW_OBJ_BODY_LENGTHS_PER_CYCLE:
            case SW_OBJ_WORST_CASE_SPEED: {
                int worst = s->objective == SW_OBJ_WORST_CASE_SPEED;
                double ob = worst ? INFINITY : 0, gd = worst ? INFINITY : 0;
                for (int k = 0; k < nt; k++) {
                    double v = s->objective == SW_OBJ_BODY_LENGTHS_PER_CYCLE ? rs[k].body_lengths_per_cycle
                                                                            : rs[k].speed * MM;
                    double g = v;
                    if (rs[k].stuck && s->stuck_guidance) g = -rec->stick_margin[k] * p->fscale;
                    if (worst) {
                        if (v < ob) ob = v;
                        if (g < gd) gd = g;
                    } else {
                        ob += p->w[k] * v;
                        gd += p->w[k] * g;
                    }
                }
                obj = ob;
                guided = gd;
                break;
            }
            case SW_OBJ_COST_OF_TRANSPORT:
                for (int k = 0; k < nt; k++) obj += p->w[k] * rs[k].cost_of_transport;
                if (any_stuck) obj = INFINITY;
                guided = any_stuck ? NAN : obj;
                break;
            }
            rec->objective = obj;
            pt->guided = guided;
            rec->status = any_stuck ? SW_EVAL_STUCK : SW_EVAL_OK;
            if (any_stuck) {
                for (int k = 0; k < nt; k++)
                    if (rs[k].stuck) {
                        snprintf(rec->message, sizeof rec->message, "stuck on %s (margin %.3g m g)", s->terrains[k].name,
                                 rec->stick_margin[k]);
                        break;
                    }
            }
        }
    }
    /* violation and the constraint status */
    double viol = 0;
    int first = -1;
    for (int j = 0; j < p->ncons; j++) {
        double vi = violation_of(p, j, rec->constraint[j]);
        if (vi > 0) {
            viol += vi > ROW_CAP ? ROW_CAP : vi;
            if (vi > s->constraint_tol && first < 0) first = j;
        }
    }
    rec->violation = viol;
    if (!pt->failed && first >= 0) {
        rec->status = SW_EVAL_INFEASIBLE;
        const sw_opt_constraint *c = &p->cons[first];
        double v = rec->constraint[first];
        int low = isfinite(c->lower) && v < c->lower;
        snprintf(rec->message, sizeof rec->message, "%s = %.6g %s %.6g%s", c->quantity, v,
                 low ? "is below its minimum" : "is above its maximum", low ? c->lower : c->upper,
                 c->implicit ? " (implicit constraint)" : "");
    }
}

/* The merit the optimizers minimise (scaled); penalty: add the exact penalty. */
static double merit_of(const problem *p, const point *pt, int penalty)
{
    const sw_study *s = p->s;
    double pen = penalty ? s->penalty * pt->rec.violation : 0.0;
    int cot = s->objective == SW_OBJ_COST_OF_TRANSPORT;
    if (pt->failed) return (cot ? FAIL_MERIT_COT : FAIL_MERIT_SPEED) + pen;
    if (cot && isnan(pt->guided)) {
        double m = STUCK_MERIT_COT;
        for (int k = 0; k < s->n_terrains; k++)
            if (pt->rec.stuck[k]) m += pt->rec.stick_margin[k];
        return m + pen;
    }
    return p->sense * pt->guided / p->fscale + pen;
}

/* ---- a combination: its runs, history and budget ----------------------------------- */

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
} combo_ctx;

static int rank_of(sw_eval_status s)
{
    switch (s) {
    case SW_EVAL_OK:
    case SW_EVAL_STUCK: return 0;
    case SW_EVAL_INFEASIBLE: return 1;
    case SW_EVAL_NO_STEADY: return 2;
    default: return 3;
    }
}

/* a strictly better than b */
static int rec_better(const problem *p, const sw_opt_record *a, const sw_opt_record *b)
{
    int ra = rank_of(a->status), rb = rank_of(b->status);
    if (ra != rb) return ra < rb;
    if (ra == 0) {
        if (a->objective != b->objective) return p->sense < 0 ? a->objective > b->objective : a->objective < b->objective;
        return a->merit < b->merit;
    }
    if (ra == 1) return a->violation < b->violation;
    return 0;
}

static void y_to_x(const combo_ctx *c, const double *y, double *x)
{
    const problem *p = c->p;
    memcpy(x, c->xfix, sizeof c->xfix);
    for (int i = 0; i < p->nc; i++) {
        double yi = y[i] < 0 ? 0 : y[i] > 1 ? 1 : y[i];
        double v = p->lo[i] + yi * (p->hi[i] - p->lo[i]);
        if (v < p->lo[i]) v = p->lo[i];
        if (v > p->hi[i]) v = p->hi[i];
        x[p->cv[i]] = v;
    }
}

static int check_stop(combo_ctx *c)
{
    problem *p = c->p;
    int cancel, tu;
#pragma omp atomic read
    cancel = p->cancel;
    if (cancel) c->stop = 3;
    if (!c->stop && p->s->max_time > 0 && now_s() - p->t0 > p->s->max_time) {
#pragma omp atomic write
        p->time_up = 1;
    }
#pragma omp atomic read
    tu = p->time_up;
    if (!c->stop && tu) c->stop = 2;
    if (!c->stop && (long)c->nh >= c->budget) c->stop = 1;
    return c->stop;
}

static void note_progress(problem *p, const sw_opt_record *rec)
{
    long n;
#pragma omp atomic capture
    n = ++p->evals;
#pragma omp critical(sw_opt_progress)
    {
        if (is_feasible(rec->status) && isfinite(rec->objective) &&
            (isnan(p->best_obj) || (p->sense < 0 ? rec->objective > p->best_obj : rec->objective < p->best_obj)))
            p->best_obj = rec->objective;
        if (p->progress) {
            sw_opt_progress pr = {n, p->best_obj, now_s() - p->t0, p->combos_done, p->combos_total};
            if (p->progress(&pr, p->payload)) {
#pragma omp atomic write
                p->cancel = 1;
            }
        }
    }
}

static long find_cached(const combo_ctx *c, const double *y)
{
    int nc = c->p->nc;
    /* recent points first: the algorithms ask again for the point they just had */
    for (size_t k = c->nh; k-- > 0 && c->nh - k <= 64;)
        if (!memcmp(c->ys + k * (size_t)(nc > 0 ? nc : 1), y, (size_t)nc * sizeof *y)) return (long)k;
    return -1;
}

static int hist_grow(combo_ctx *c, size_t need)
{
    if (need <= c->cap) return 0;
    size_t cap = c->cap ? c->cap : 64;
    while (cap < need) cap *= 2;
    int nc = c->p->nc > 0 ? c->p->nc : 1;
    sw_opt_record *h = realloc(c->hist, cap * sizeof *h);
    if (!h) return -1;
    c->hist = h;
    double *ys = realloc(c->ys, cap * (size_t)nc * sizeof *ys);
    if (!ys) return -1;
    c->ys = ys;
    c->cap = cap;
    return 0;
}

/* Evaluate n points (scaled, nc each), in parallel, and append them to the
 * history in order; points seen recently are not evaluated again.  idx[j]
 * gets the history index, or -1 when the run had to stop first. */
static void batch(combo_ctx *c, int n, const double *ys, sw_opt_stage stage, long *idx)
{
    problem *p = c->p;
    int nc = p->nc;
    int *todo = malloc((size_t)(n > 0 ? n : 1) * sizeof *todo);
    point *pts = malloc((size_t)(n > 0 ? n : 1) * sizeof *pts);
    if (!todo || !pts || hist_grow(c, c->nh + (size_t)n)) {
        free(todo);
        free(pts);
        c->oom = 1;
        c->stop = 3;
        for (int j = 0; j < n; j++) idx[j] = -1;
        return;
    }
    int ntodo = 0;
    check_stop(c);
    long room = c->budget - (long)c->nh;
    for (int j = 0; j < n; j++) {
        idx[j] = find_cached(c, ys + (size_t)j * nc);
        /* the same point twice in one batch: evaluate it once */
        for (int i = 0; idx[j] < 0 && i < j; i++)
            if (idx[i] <= -2 && !memcmp(ys + (size_t)i * nc, ys + (size_t)j * nc, (size_t)nc * sizeof *ys)) idx[j] = idx[i];
        if (idx[j] >= 0 || idx[j] <= -2) continue;
        if (c->stop || ntodo >= room) {
            if (!c->stop) c->stop = 1;
            idx[j] = -1;
            continue;
        }
        idx[j] = -2 - ntodo;
        todo[ntodo++] = j;
    }
#pragma omp parallel for num_threads(p->nthreads) schedule(dynamic, 1) if (ntodo > 1 && !omp_in_parallel())
    for (int t = 0; t < ntodo; t++) {
        double x[SW_OPT_MAX_VARS];
        y_to_x(c, ys + (size_t)todo[t] * nc, x);
        eval_point(p, x, &pts[t], NULL, NULL);
    }
    long base = (long)c->nh;
    for (int t = 0; t < ntodo; t++) {
        sw_opt_record *r = &c->hist[c->nh];
        *r = pts[t].rec;
        r->merit = merit_of(p, &pts[t], c->penalty_mode);
        r->stage = stage;
        r->combination = c->combo;
        r->index = (long)c->nh;
        if (nc > 0) memcpy(c->ys + c->nh * (size_t)nc, ys + (size_t)todo[t] * nc, (size_t)nc * sizeof *ys);
        if (c->best < 0 || rec_better(p, r, &c->hist[c->best])) c->best = (long)c->nh;
        c->nh++;
        note_progress(p, r);
    }
    for (int j = 0; j < n; j++)
        if (idx[j] <= -2) idx[j] = base + (-2 - idx[j]);
    free(todo);
    free(pts);
}

static long eval1(combo_ctx *c, const double *y, sw_opt_stage stage)
{
    long k;
    batch(c, 1, y, stage, &k);
    return k;
}

/* Values handed to the algorithms, extracted from a record. */
enum { EX_MERIT, EX_NLROWS, EX_IPROWS, EX_VALUES };

static int n_extract(const problem *p, int what)
{
    switch (what) {
    case EX_MERIT: return 1;
    case EX_NLROWS: return p->nrows;
    case EX_IPROWS: return p->ncons;
    default: return 1 + p->ncons;
    }
}

static double cap(double v) { return v > ROW_CAP ? ROW_CAP : v < -ROW_CAP ? -ROW_CAP : v; }

static void extract(const combo_ctx *c, const sw_opt_record *r, int what, double *out)
{
    const problem *p = c->p;
    int failed = is_failed(r->status);
    switch (what) {
    case EX_MERIT: out[0] = r->merit; return;
    case EX_NLROWS: {
        /* c(y) <= 0, in units of the constraint's scale; unknown (failed) results
         * count as violated, quantities that do not apply as satisfied */
        int m = 0;
        for (int j = 0; j < p->ncons; j++) {
            const sw_opt_constraint *k = &p->cons[j];
            double v = r->constraint[j], sc = p->crt[j].scale;
            int unknown = isnan(v) && failed && p->crt[j].kind == SW_QTY_RESULT;
            if (isfinite(k->lower)) out[m++] = unknown ? 1.0 : isnan(v) ? -1.0 : cap((k->lower - v) / sc + TIGHTEN);
            if (isfinite(k->upper)) out[m++] = unknown ? 1.0 : isnan(v) ? -1.0 : cap((v - k->upper) / sc + TIGHTEN);
        }
        return;
    }
    case EX_IPROWS:
        for (int j = 0; j < p->ncons; j++) {
            const sw_opt_constraint *k = &p->cons[j];
            double v = r->constraint[j], sc = p->crt[j].scale;
            if (isnan(v)) out[j] = isfinite(k->lower) ? k->lower / sc + 1.0 : k->upper / sc - 1.0;
            else out[j] = cap(v / sc);
        }
        return;
    default: /* the guided objective (objective units) and the raw constraint values */
        out[0] = p->sense * r->merit * p->fscale;
        for (int j = 0; j < p->ncons; j++) out[1 + j] = r->constraint[j];
        return;
    }
}

/* Finite differences in y of the values `what` at y: central with step
 * SW_OPT_FD_STEP (truncation ~h^2 f''' against solver noise ~1e-12 / h,
 * both ~1e-8 here: docs/optimize.md), second-order one-sided within a step
 * of a bound, first-order with the centre where a stencil point fails.
 * d[j * nc + i] = d value_j / d y_i.  Returns 0, or -1 (the centre failed,
 * both sides failed, or the run had to stop). */
static int fd(combo_ctx *c, const double *y, int what, double *d)
{
    const problem *p = c->p;
    int nc = p->nc, no = n_extract(p, what);
    const double h = SW_OPT_FD_STEP;
    int np = 1 + 2 * nc;
    double *ys = malloc((size_t)np * nc * sizeof *ys);
    long *idx = malloc((size_t)np * sizeof *idx);
    double *f0 = malloc((size_t)(3 * no + 1) * sizeof *f0);
    int *mode = malloc((size_t)(nc + 1) * sizeof *mode);
    int rc = -1;
    if (!ys || !idx || !f0 || !mode) goto done;
    double *fa = f0 + no, *fb = fa + no;
    for (int k = 0; k < np; k++) memcpy(ys + (size_t)k * nc, y, (size_t)nc * sizeof *y);
    for (int i = 0; i < nc; i++) {
        double yi = y[i];
        double *a = ys + (size_t)(1 + 2 * i) * nc, *b = ys + (size_t)(2 + 2 * i) * nc;
        if (yi - h >= 0 && yi + h <= 1) {
            mode[i] = 0;
            a[i] = yi + h;
            b[i] = yi - h;
        } else if (yi - h < 0) {
            mode[i] = 1;
            a[i] = yi + h;
            b[i] = yi + 2 * h;
        } else {
            mode[i] = 2;
            a[i] = yi - h;
            b[i] = yi - 2 * h;
        }
    }
    batch(c, np, ys, SW_STAGE_GRADIENT, idx);
    if (idx[0] < 0 || is_failed(c->hist[idx[0]].status)) goto done;
    extract(c, &c->hist[idx[0]], what, f0);
    for (int i = 0; i < nc; i++) {
        long ia = idx[1 + 2 * i], ib = idx[2 + 2 * i];
        int oka = ia >= 0 && !is_failed(c->hist[ia].status), okb = ib >= 0 && !is_failed(c->hist[ib].status);
        if (oka) extract(c, &c->hist[ia], what, fa);
        if (okb) extract(c, &c->hist[ib], what, fb);
        for (int j = 0; j < no; j++) {
            double g;
            if (mode[i] == 0) {
                if (oka && okb) g = (fa[j] - fb[j]) / (2 * h);
                else if (oka) g = (fa[j] - f0[j]) / h;
                else if (okb) g = (f0[j] - fb[j]) / h;
                else goto done;
            } else {
                double sgn = mode[i] == 1 ? 1.0 : -1.0;
                if (oka && okb) g = sgn * (-3 * f0[j] + 4 * fa[j] - fb[j]) / (2 * h);
                else if (oka) g = sgn * (fa[j] - f0[j]) / h;
                else goto done;
            }
            d[(size_t)j * nc + i] = g;
        }
    }
    rc = 0;
done:
    free(ys);
    free(idx);
    free(f0);
    free(mode);
    return rc;
}

static void add_run(combo_ctx *c, int start, long evals, const char *reason)
{
    if (c->nruns == c->runs_cap) {
        int cap2 = c->runs_cap ? 2 * c->runs_cap : 4;
        sw_opt_run *r = realloc(c->runs, (size_t)cap2 * sizeof *r);
        if (!r) {
            c->oom = 1;
            return;
        }
        c->runs = r;
        c->runs_cap = cap2;
    }
    sw_opt_run *r = &c->runs[c->nruns++];
    memset(r, 0, sizeof *r);
    r->combination = c->combo;
    r->start = start;
    r->evaluations = evals;
    r->best_objective = NAN;
    snprintf(r->stop_reason, sizeof r->stop_reason, "%s", reason);
}

static const char *stop_text(int stop)
{
    switch (stop) {
    case 1: return "max_evaluations reached";
    case 2: return "max_time_s reached";
    case 3: return "stopped by the caller";
    default: return NULL;
    }
}

/* ---- NLopt ------------------------------------------------------------------------- */

static double nl_f(unsigned n, const double *y, double *grad, void *data)
{
    combo_ctx *c = data;
    (void)n;
    long k = eval1(c, y, SW_STAGE_LOCAL);
    if (k < 0) {
        nlopt_force_stop(c->nl);
        return HUGE_VAL;
    }
    double m = c->hist[k].merit;
    if (grad && fd(c, y, EX_MERIT, grad)) {
        if (c->stop) nlopt_force_stop(c->nl);
        for (unsigned i = 0; i < n; i++) grad[i] = 0;
    }
    return m;
}

static void nl_c(unsigned m, double *res, unsigned n, const double *y, double *grad, void *data)
{
    combo_ctx *c = data;
    long k = eval1(c, y, SW_STAGE_LOCAL);
    if (k < 0) {
        nlopt_force_stop(c->nl);
        for (unsigned j = 0; j < m; j++) res[j] = 0;
        return;
    }
    extract(c, &c->hist[k], EX_NLROWS, res);
    if (grad && fd(c, y, EX_NLROWS, grad)) {
        if (c->stop) nlopt_force_stop(c->nl);
        for (size_t i = 0; i < (size_t)m * n; i++) grad[i] = 0;
    }
}

static void run_nlopt(combo_ctx *c, nlopt_algorithm alg, double *y, double step, int start, unsigned long seed)
{
    problem *p = c->p;
    const sw_study *s = p->s;
    int nc = p->nc;
    long before = (long)c->nh;
    char reason[SW_OPT_MSG_MAX];
    nlopt_opt o = nlopt_create(alg, (unsigned)nc);
    if (!o) {
        add_run(c, start, 0, "nlopt: cannot create the algorithm");
        return;
    }
    double lb[SW_OPT_MAX_VARS], ub[SW_OPT_MAX_VARS], tol[2 * SW_OPT_MAX_CONSTRAINTS];
    for (int i = 0; i < nc; i++) {
        lb[i] = 0;
        ub[i] = 1;
    }
    nlopt_set_lower_bounds(o, lb);
    nlopt_set_upper_bounds(o, ub);
    nlopt_set_min_objective(o, nl_f, c);
    c->penalty_mode = 0;
    if (p->nrows > 0) {
        for (int j = 0; j < p->nrows; j++) tol[j] = s->constraint_tol > 0 ? s->constraint_tol : 0;
        if (nlopt_add_inequality_mconstraint(o, (unsigned)p->nrows, nl_c, c, tol) < 0) {
            nlopt_remove_inequality_constraints(o);
            c->penalty_mode = 1;
        }
    }
    nlopt_opt lo = nlopt_create(p->nl_local, (unsigned)nc);
    if (lo) {
        nlopt_set_xtol_abs1(lo, s->xtol);
        nlopt_set_ftol_rel(lo, s->ftol_rel);
        nlopt_set_local_optimizer(o, lo);
        nlopt_destroy(lo);
    }
    long room = c->budget - (long)c->nh;
    nlopt_set_maxeval(o, (int)(room > 0x3fffffff ? 0x3fffffff : room < 1 ? 1 : room));
    nlopt_set_xtol_abs1(o, s->xtol);
    nlopt_set_ftol_rel(o, s->ftol_rel);
    if (s->max_time > 0) {
        double left = s->max_time - (now_s() - p->t0);
        nlopt_set_maxtime(o, left > 1e-3 ? left : 1e-3);
    }
    nlopt_set_initial_step1(o, step);
    c->nl = o;
    nlopt_srand(seed);
    double f = 0;
    nlopt_result r = nlopt_optimize(o, y, &f);
    c->nl = NULL;
    const char *why = stop_text(c->stop);
    const char *m = r < 0 ? nlopt_get_errmsg(o) : NULL;
    snprintf(reason, sizeof reason, "nlopt:%s %s%s%s%s%s%s", nlopt_algorithm_to_string(alg), nlopt_result_to_string(r),
             why ? " (" : "", why ? why : "", why ? ")" : "", m ? ": " : "", m ? m : "");
    nlopt_destroy(o);
    add_run(c, start, (long)c->nh - before, reason);
}

/* ---- Ipopt -------------------------------------------------------------------------- */

static Bool ip_f(Index n, Number *y, Bool new_x, Number *obj, UserDataPtr ud)
{
    combo_ctx *c = ud;
    (void)n;
    (void)new_x;
    long k = eval1(c, y, SW_STAGE_LOCAL);
    if (k < 0 || is_failed(c->hist[k].status)) return FALSE;
    *obj = c->hist[k].merit;
    return TRUE;
}

static Bool ip_grad(Index n, Number *y, Bool new_x, Number *g, UserDataPtr ud)
{
    (void)n;
    (void)new_x;
    return fd(ud, y, EX_MERIT, g) == 0;
}

static Bool ip_g(Index n, Number *y, Bool new_x, Index m, Number *g, UserDataPtr ud)
{
    combo_ctx *c = ud;
    (void)n;
    (void)new_x;
    (void)m;
    long k = eval1(c, y, SW_STAGE_LOCAL);
    if (k < 0 || is_failed(c->hist[k].status)) return FALSE;
    extract(c, &c->hist[k], EX_IPROWS, g);
    return TRUE;
}

static Bool ip_jac(Index n, Number *y, Bool new_x, Index m, Index nele, Index *iRow, Index *jCol, Number *v,
                   UserDataPtr ud)
{
    (void)new_x;
    (void)nele;
    if (!v) { /* dense structure, row-major like fd()'s output */
        for (Index j = 0; j < m; j++)
            for (Index i = 0; i < n; i++) {
                iRow[j * n + i] = j;
                jCol[j * n + i] = i;
            }
        return TRUE;
    }
    return fd(ud, y, EX_IPROWS, v) == 0;
}

/* Never called with a limited-memory Hessian, but Ipopt needs a non-NULL
 * callback (DEPS.md: NULL -> status -11, silently). */
static Bool ip_h(Index n, Number *x, Bool new_x, Number obj_factor, Index m, Number *lambda, Bool new_lambda,
                 Index nele_hess, Index *iRow, Index *jCol, Number *values, UserDataPtr ud)
{
    (void)n, (void)x, (void)new_x, (void)obj_factor, (void)m, (void)lambda, (void)new_lambda;
    (void)nele_hess, (void)iRow, (void)jCol, (void)values, (void)ud;
    return FALSE;
}

static Bool ip_iter(Index alg_mod, Index iter, Number obj, Number inf_pr, Number inf_du, Number mu, Number d_norm,
                    Number reg, Number alpha_du, Number alpha_pr, Index ls, UserDataPtr ud)
{
    combo_ctx *c = ud;
    (void)alg_mod, (void)obj, (void)inf_pr, (void)inf_du, (void)mu, (void)d_norm, (void)reg, (void)alpha_du;
    (void)alpha_pr, (void)ls;
    c->ip_iters = iter;
    return check_stop(c) ? FALSE : TRUE;
}

static const char *ip_status_text(int st)
{
    switch (st) {
    case Solve_Succeeded: return "Solve_Succeeded";
    case Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Diverging_Iterates: return "Diverging_Iterates";
    case User_Requested_Stop: return "User_Requested_Stop";
    case Feasible_Point_Found: return "Feasible_Point_Found";
    case Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Restoration_Failed: return "Restoration_Failed";
    case Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Invalid_Option: return "Invalid_Option";
    case Invalid_Number_Detected: return "Invalid_Number_Detected";
    default: return "internal error";
    }
}

/* Options are checked one by one (DEPS.md: a bad name is ignored with a
 * line on stdout; none of ours may be bad, and a test runs them all). */
static int ip_options(IpoptProblem ip, long max_iter, char *err, size_t cap)
{
    struct {
        const char *k;
        int type; /* 0 str, 1 num, 2 int */
        const char *s;
        double v;
    } opts[] = {
        {"option_file_name", 0, "", 0},          /* never read ./ipopt.opt */
        {"sb", 0, "yes", 0},                     /* no banner */
        {"print_level", 2, NULL, 0},             /* nothing on stdout */
        {"hessian_approximation", 0, "limited-memory", 0},
        {"mu_strategy", 0, "adaptive", 0},
        {"tol", 1, NULL, 1e-6},                  /* gradients are central differences (~1e-8) */
        {"acceptable_tol", 1, NULL, 1e-4},
        {"acceptable_iter", 2, NULL, 5},
        {"max_iter", 2, NULL, (double)max_iter},
    };
    for (size_t i = 0; i < sizeof opts / sizeof opts[0]; i++) {
        Bool ok;
        if (opts[i].type == 0) ok = AddIpoptStrOption(ip, (char *)opts[i].k, (char *)opts[i].s);
        else if (opts[i].type == 1) ok = AddIpoptNumOption(ip, (char *)opts[i].k, opts[i].v);
        else ok = AddIpoptIntOption(ip, (char *)opts[i].k, (Int)opts[i].v);
        if (!ok) {
            snprintf(err, cap, "ipopt rejected its option '%s'", opts[i].k);
            return -1;
        }
    }
    return 0;
}

static void run_ipopt(combo_ctx *c, double *y, int start)
{
    problem *p = c->p;
    int nc = p->nc, m = p->ncons;
    long before = (long)c->nh;
    char reason[SW_OPT_MSG_MAX];
    double xl[SW_OPT_MAX_VARS], xu[SW_OPT_MAX_VARS], gl[SW_OPT_MAX_CONSTRAINTS], gu[SW_OPT_MAX_CONSTRAINTS];
    double g[SW_OPT_MAX_CONSTRAINTS], obj = 0;
    for (int i = 0; i < nc; i++) {
        xl[i] = 0;
        xu[i] = 1;
    }
    for (int j = 0; j < m; j++) {
        double sc = p->crt[j].scale;
        gl[j] = isfinite(p->cons[j].lower) ? p->cons[j].lower / sc + TIGHTEN : -2e19;
        gu[j] = isfinite(p->cons[j].upper) ? p->cons[j].upper / sc - TIGHTEN : 2e19;
    }
    c->penalty_mode = 0;
    IpoptProblem ip = CreateIpoptProblem(nc, xl, xu, m, gl, gu, m * nc, 0, 0, ip_f, ip_g, ip_grad, ip_jac, ip_h);
    if (!ip) {
        add_run(c, start, 0, "ipopt: cannot create the problem");
        return;
    }
    long per_iter = 2 * nc + 3;
    long room = c->budget - (long)c->nh;
    long max_iter = room / per_iter + 5;
    if (max_iter > 3000) max_iter = 3000;
    if (ip_options(ip, max_iter, reason, sizeof reason) || !SetIntermediateCallback(ip, ip_iter)) {
        if (!reason[0]) snprintf(reason, sizeof reason, "ipopt: cannot set the callback");
        FreeIpoptProblem(ip);
        add_run(c, start, 0, reason);
        return;
    }
    c->ip_iters = 0;
    int st = IpoptSolve(ip, y, m > 0 ? g : NULL, &obj, NULL, NULL, NULL, c);
    FreeIpoptProblem(ip);
    const char *why = stop_text(c->stop);
    snprintf(reason, sizeof reason, "ipopt %s after %d iterations%s%s%s", ip_status_text(st), c->ip_iters,
             why ? " (" : "", why ? why : "", why ? ")" : "");
    add_run(c, start, (long)c->nh - before, reason);
}

/* ---- runs of one combination ---------------------------------------------------------- */

static uint64_t splitmix(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static double urand(uint64_t *s) { return (double)(splitmix(s) >> 11) * (1.0 / 9007199254740992.0); }

/* n Latin-hypercube points in [0, 1]^nc (each axis cut in n strata, one
 * point in each, randomly paired). */
static void lhs(int n, int nc, uint64_t seed, double *out)
{
    uint64_t s = seed;
    int *perm = malloc((size_t)n * sizeof *perm);
    if (!perm) {
        for (int k = 0; k < n * nc; k++) out[k] = urand(&s);
        return;
    }
    for (int i = 0; i < nc; i++) {
        for (int k = 0; k < n; k++) perm[k] = k;
        for (int k = n - 1; k > 0; k--) {
            int j = (int)(splitmix(&s) % (uint64_t)(k + 1));
            int t = perm[k];
            perm[k] = perm[j];
            perm[j] = t;
        }
        for (int k = 0; k < n; k++) out[(size_t)k * nc + i] = (perm[k] + urand(&s)) / n;
    }
    free(perm);
}

static void start_point(const problem *p, double *y)
{
    const sw_study *s = p->s;
    for (int i = 0; i < p->nc; i++) {
        const sw_opt_variable *v = &s->vars[p->cv[i]];
        double x = v->start;
        if (isnan(x) && sw_design_get(&s->base, v->key, &x) != SW_OK) x = 0.5 * (v->lower + v->upper);
        if (x < v->lower) x = v->lower;
        if (x > v->upper) x = v->upper;
        y[i] = (x - v->lower) / (v->upper - v->lower);
    }
}

static uint64_t run_seed(const problem *p, int combo, int start)
{
    uint64_t s = (uint64_t)p->s->seed * 0x100000001B3ULL ^ ((uint64_t)combo << 20) ^ (uint64_t)start;
    return splitmix(&s);
}

static void local_run(combo_ctx *c, double *y, double step, int start)
{
    problem *p = c->p;
    if (c->stop) return;
    if (p->local_kind == ALG_IPOPT) run_ipopt(c, y, start);
    else run_nlopt(c, p->nl_alg, y, step, start, (unsigned long)run_seed(p, c->combo, start));
}

static void run_combo_inner(combo_ctx *c)
{
    problem *p = c->p;
    const sw_study *s = p->s;
    int nc = p->nc;
    c->best = -1;
    c->budget = s->max_evaluations;
    double y0[SW_OPT_MAX_VARS] = {0};
    start_point(p, y0);
    if (nc == 0) { /* only discrete variables: the combination is the design */
        eval1(c, y0, SW_STAGE_CHECK);
        add_run(c, 0, (long)c->nh, "enumerated");
        return;
    }
    int n = p->n_samples;
    if (p->is_auto) {
        if (n > c->budget / 2) n = (int)(c->budget / 2);
        if (n < 1) n = 1;
        double *ys = malloc((size_t)(n + 1) * nc * sizeof *ys);
        long *idx = malloc((size_t)(n + 1) * sizeof *idx);
        if (!ys || !idx) {
            free(ys);
            free(idx);
            c->oom = 1;
            return;
        }
        eval1(c, y0, SW_STAGE_START);
        lhs(n, nc, run_seed(p, c->combo, 0), ys);
        batch(c, n, ys, SW_STAGE_GLOBAL, idx);
        /* polish from the best `starts` points found so far (distinct) */
        double step = 0.5 * pow((double)n, -1.0 / nc);
        if (step > 0.2) step = 0.2;
        if (step < 0.02) step = 0.02;
        long *order = malloc(c->nh * sizeof *order);
        int used = 0;
        if (order) {
            size_t m = c->nh;
            for (size_t k = 0; k < m; k++) order[k] = (long)k;
            /* stable selection of the best few (m is small) */
            for (int sidx = 0; sidx < s->starts && used < (int)m; sidx++) {
                long bi = -1;
                for (size_t k = (size_t)used; k < m; k++)
                    if (bi < 0 || rec_better(p, &c->hist[order[k]], &c->hist[order[bi]]) ||
                        (!rec_better(p, &c->hist[order[bi]], &c->hist[order[k]]) && order[k] < order[bi]))
                        bi = (long)k;
                long t = order[used];
                order[used] = order[bi];
                order[bi] = t;
                used++;
            }
            for (int k = 0; k < used && !c->stop; k++) {
                double y[SW_OPT_MAX_VARS];
                memcpy(y, c->ys + (size_t)order[k] * nc, (size_t)nc * sizeof *y);
                local_run(c, y, step, k);
            }
            free(order);
        } else {
            c->oom = 1;
        }
        free(ys);
        free(idx);
        return;
    }
    /* a local or global algorithm of its own: from the start point, then
     * from Latin-hypercube points */
    long k0 = eval1(c, y0, SW_STAGE_START);
    double y[SW_OPT_MAX_VARS];
    memcpy(y, y0, sizeof y);
    if (k0 >= 0 && is_failed(c->hist[k0].status)) {
        /* the start is a rejected design or has no steady state: a local
         * method (Ipopt above all) cannot start there; start from the best
         * of a small Latin hypercube instead */
        int nr = 4 * nc > 8 ? 4 * nc : 8;
        double *ys = malloc((size_t)nr * nc * sizeof *ys);
        long *idx = malloc((size_t)nr * sizeof *idx);
        if (ys && idx) {
            lhs(nr, nc, run_seed(p, c->combo, 999), ys);
            batch(c, nr, ys, SW_STAGE_GLOBAL, idx);
            if (c->best >= 0 && !is_failed(c->hist[c->best].status))
                memcpy(y, c->ys + (size_t)c->best * nc, (size_t)nc * sizeof *y);
        } else {
            c->oom = 1;
        }
        free(ys);
        free(idx);
    }
    local_run(c, y, 0.1, 0);
    if (s->starts > 1 && !c->stop) {
        int ns = s->starts - 1;
        double *ys = malloc((size_t)ns * nc * sizeof *ys);
        if (!ys) {
            c->oom = 1;
            return;
        }
        lhs(ns, nc, run_seed(p, c->combo, 0), ys);
        for (int k = 0; k < ns && !c->stop; k++) {
            memcpy(y, ys + (size_t)k * nc, (size_t)nc * sizeof *y);
            local_run(c, y, 0.1, k + 1);
        }
        free(ys);
    }
}

static void run_combo(combo_ctx *c)
{
    run_combo_inner(c);
    if (c->nruns == 0) { /* stopped before any local run */
        const char *why = stop_text(c->stop);
        char reason[SW_OPT_MSG_MAX];
        snprintf(reason, sizeof reason, "stopped before the local stage (%s)", why ? why : "no budget left");
        add_run(c, 0, (long)c->nh, reason);
    }
}

/* ---- combinations of the discrete variables ------------------------------------------ */

static void combo_values(const problem *p, const int *sel, double *xfix)
{
    const sw_study *s = p->s;
    for (int i = 0; i < s->n_vars; i++) xfix[i] = NAN;
    for (int k = 0; k < p->nd; k++) xfix[p->dv[k]] = s->vars[p->dv[k]].values[sel[k]];
}

static void combo_free(combo_ctx *c)
{
    free(c->hist);
    free(c->ys);
    free(c->runs);
    memset(c, 0, sizeof *c);
}

/* Run the combinations sel[0..n) (nd indices each) into cs[0..n). */
static void run_combos(problem *p, int n, const int *sel, int first_id, combo_ctx *cs)
{
    for (int k = 0; k < n; k++) {
        memset(&cs[k], 0, sizeof cs[k]);
        cs[k].p = p;
        cs[k].combo = first_id + k;
        combo_values(p, sel + (size_t)k * (p->nd > 0 ? p->nd : 1), cs[k].xfix);
    }
#pragma omp parallel for num_threads(p->nthreads) schedule(dynamic, 1) if (n > 1 && p->parallel_runs)
    for (int k = 0; k < n; k++) {
        run_combo(&cs[k]);
#pragma omp atomic
        p->combos_done++;
    }
}

/* ---- the whole study ------------------------------------------------------------------ */

static void combo_summary(const problem *p, const combo_ctx *c, char *buf, size_t cap)
{
    size_t u = 0;
    buf[0] = '\0';
    for (int k = 0; k < p->nd && u < cap; k++) {
        int i = p->dv[k];
        u += (size_t)snprintf(buf + u, cap - u, "%s%s = %g", k ? ", " : "", p->s->vars[i].key, c->xfix[i]);
    }
}

/* A problem for study s on the heap (freed with free()). */
static int prob_new(problem **out, const sw_study *s)
{
    problem *p = malloc(sizeof *p);
    if (!p) return sw__seterr(SW_ERR_NOMEM, "out of memory");
    int st = prob_init(p, s);
    if (st) {
        free(p);
        return st;
    }
    *out = p;
    return SW_OK;
}

int sw_optimize(sw_opt_result **out, const sw_study *s, sw_opt_progress_fn progress, void *payload)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_optimize: out is NULL");
    *out = NULL;
    problem *p = NULL;
    int st = prob_new(&p, s);
    if (st) return st;
    p->progress = progress;
    p->payload = payload;
    sw_opt_result *r = calloc(1, sizeof *r);
    if (!r) {
        free(p);
        return sw__seterr(SW_ERR_NOMEM, "out of memory");
    }
    long total = combos_product(s);
    int nd = p->nd > 0 ? p->nd : 1;
    int exhaustive = total <= s->max_combinations;
    r->combinations_total = total > 0x7fffffff ? 0x7fffffff : (int)total;
    p->combos_total = exhaustive ? (int)total : s->max_combinations;
    combo_ctx *cs = NULL;
    int ncs = 0;
    int *sel = NULL;
    if (exhaustive) {
        ncs = (int)total;
        cs = calloc((size_t)ncs, sizeof *cs);
        sel = calloc((size_t)ncs * nd, sizeof *sel);
        if (!cs || !sel) goto nomem;
        for (int k = 0; k < ncs; k++) { /* mixed radix, the last variable fastest */
            int rem = k;
            for (int j = p->nd - 1; j >= 0; j--) {
                int nv = s->vars[p->dv[j]].n_values;
                sel[(size_t)k * nd + j] = rem % nv;
                rem /= nv;
            }
        }
        run_combos(p, ncs, sel, 0, cs);
        if (p->nd == 0) snprintf(r->discrete, sizeof r->discrete, "none");
        else snprintf(r->discrete, sizeof r->discrete, "enumerated: all %d combinations", ncs);
    } else {
        /* neighbourhood search: from the base design's values (or each set's
         * middle), move to the best of the +-1 neighbours in each set's order
         * until none is better or max_combinations have been run */
        int cap = s->max_combinations;
        cs = calloc((size_t)cap, sizeof *cs);
        sel = calloc((size_t)cap * nd, sizeof *sel);
        int *cand = calloc((size_t)2 * nd * nd, sizeof *cand);
        if (!cs || !sel || !cand) {
            free(cand);
            goto nomem;
        }
        int cur[SW_OPT_MAX_VARS];
        for (int j = 0; j < p->nd; j++) {
            const sw_opt_variable *v = &s->vars[p->dv[j]];
            double bv;
            cur[j] = v->n_values / 2;
            if (sw_design_get(&s->base, v->key, &bv) == SW_OK)
                for (int k = 0; k < v->n_values; k++)
                    if (v->values[k] == bv) cur[j] = k;
        }
        memcpy(sel, cur, (size_t)p->nd * sizeof *cur);
        run_combos(p, 1, sel, 0, cs);
        ncs = 1;
        long best_c = 0;
        int moves = 0, lattice_opt = 0;
        while (ncs < cap) {
            int nn = 0;
            for (int j = 0; j < p->nd; j++)
                for (int dlt = -1; dlt <= 1; dlt += 2) {
                    int v = cur[j] + dlt;
                    if (v < 0 || v >= s->vars[p->dv[j]].n_values) continue;
                    int cand_sel[SW_OPT_MAX_VARS];
                    memcpy(cand_sel, cur, sizeof cand_sel);
                    cand_sel[j] = v;
                    int seen = 0;
                    for (int k = 0; k < ncs && !seen; k++)
                        if (!memcmp(sel + (size_t)k * nd, cand_sel, (size_t)p->nd * sizeof *cand_sel)) seen = 1;
                    for (int k = 0; k < nn && !seen; k++)
                        if (!memcmp(cand + (size_t)k * nd, cand_sel, (size_t)p->nd * sizeof *cand_sel)) seen = 1;
                    if (!seen) memcpy(cand + (size_t)nn++ * nd, cand_sel, (size_t)p->nd * sizeof *cand_sel);
                }
            if (nn > cap - ncs) nn = cap - ncs;
            if (nn == 0) {
                lattice_opt = 1;
                break;
            }
            memcpy(sel + (size_t)ncs * nd, cand, (size_t)nn * nd * sizeof *cand);
            run_combos(p, nn, sel + (size_t)ncs * nd, ncs, cs + ncs);
            long bc = best_c;
            for (int k = ncs; k < ncs + nn; k++) {
                const combo_ctx *a = &cs[k], *b = &cs[bc];
                if (a->best >= 0 && (b->best < 0 || rec_better(p, &a->hist[a->best], &b->hist[b->best]))) bc = k;
            }
            ncs += nn;
            int stop;
#pragma omp atomic read
            stop = p->cancel;
            if (bc == best_c) {
                lattice_opt = 1;
                break;
            }
            best_c = bc;
            moves++;
            memcpy(cur, sel + (size_t)bc * nd, (size_t)p->nd * sizeof *cur);
            if (stop || p->time_up) break;
        }
        free(cand);
        snprintf(r->discrete, sizeof r->discrete,
                 "neighbourhood search (%ld combinations > max_combinations %d): %d run, %d moves, %s", total,
                 s->max_combinations, ncs, moves,
                 lattice_opt ? "no better neighbour (a local optimum of the lattice, not proven global)"
                             : "stopped at max_combinations");
    }
    r->combinations_run = ncs;
    /* merge in combination order */
    size_t nh = 0;
    int nruns = 0, oom = 0;
    for (int k = 0; k < ncs; k++) {
        nh += cs[k].nh;
        nruns += cs[k].nruns;
        oom |= cs[k].oom;
    }
    if (oom) goto nomem;
    r->history = malloc((nh > 0 ? nh : 1) * sizeof *r->history);
    r->runs = malloc((size_t)(nruns > 0 ? nruns : 1) * sizeof *r->runs);
    if (!r->history || !r->runs) goto nomem;
    size_t at = 0;
    int bc = -1;
    long bk = -1;
    for (int k = 0; k < ncs; k++) {
        combo_ctx *c = &cs[k];
        for (int j = 0; j < c->nruns; j++) {
            sw_opt_run *ru = &r->runs[r->n_runs++];
            *ru = c->runs[j];
        }
        for (size_t j = 0; j < c->nh; j++) {
            sw_opt_record *rec = &r->history[at];
            *rec = c->hist[j];
            rec->index = (long)at;
            at++;
            r->evaluations++;
            r->failed += is_failed(rec->status);
            r->infeasible += rec->status == SW_EVAL_INFEASIBLE;
            r->stuck += rec->status == SW_EVAL_STUCK;
        }
        if (c->best >= 0 && (bc < 0 || rec_better(p, &c->hist[c->best], &cs[bc].hist[bk]))) {
            bc = k;
            bk = c->best;
        }
    }
    r->n_history = at;
    /* best objective of each run: over the evaluations of its combination */
    for (int k = 0; k < r->n_runs; k++) {
        const combo_ctx *c = NULL;
        for (int j = 0; j < ncs; j++)
            if (cs[j].combo == r->runs[k].combination) c = &cs[j];
        if (c && c->best >= 0 && is_feasible(c->hist[c->best].status)) r->runs[k].best_objective = c->hist[c->best].objective;
    }
    r->n_constraints = p->ncons;
    memcpy(r->constraints, p->cons, sizeof p->cons);
    if (p->is_auto)
        snprintf(r->algorithm, sizeof r->algorithm, "auto (%d Latin-hypercube samples, then %s)", p->n_samples,
                 s->local_algorithm);
    else
        snprintf(r->algorithm, sizeof r->algorithm, "%s", s->algorithm);
    if (p->local_kind == ALG_IPOPT) snprintf(r->constraint_handling, sizeof r->constraint_handling, "native (ipopt)");
    else {
        /* whether NLopt took the constraints: try once */
        int native = p->nrows == 0;
        if (!native && p->nc > 0) {
            nlopt_opt o = nlopt_create(p->nl_alg, (unsigned)p->nc);
            double tol[2 * SW_OPT_MAX_CONSTRAINTS] = {0};
            if (o) {
                native = nlopt_add_inequality_mconstraint(o, (unsigned)p->nrows, nl_c, NULL, tol) >= 0;
                nlopt_destroy(o);
            }
        }
        snprintf(r->constraint_handling, sizeof r->constraint_handling, "%s", native ? "native" : "penalty");
    }
    if (bc >= 0) {
        combo_ctx *c = &cs[bc];
        r->best = c->hist[bk];
        /* its index in the merged history */
        size_t off = 0;
        for (int k = 0; k < bc; k++) off += cs[k].nh;
        r->best.index = (long)(off + (size_t)bk);
        r->found = r->best.status != SW_EVAL_INVALID;
        r->feasible = is_feasible(r->best.status);
        point pt;
        eval_point(p, r->best.x, &pt, &r->best_design, r->best_steady);
        snprintf(r->best_design.name, sizeof r->best_design.name, "%.*s-best", (int)sizeof r->best_design.name - 6,
                 s->name);
        char what[400];
        combo_summary(p, c, what, sizeof what);
        const char *reason = "";
        for (int j = 0; j < c->nruns; j++) reason = c->runs[j].stop_reason;
        if (ncs == 1)
            snprintf(r->stop_reason, sizeof r->stop_reason, "%s", reason);
        else
            snprintf(r->stop_reason, sizeof r->stop_reason, "%d combinations; best from %.150s: %.200s", ncs, what, reason);
    } else {
        snprintf(r->stop_reason, sizeof r->stop_reason, "no evaluation was made (%s)",
                 p->cancel ? "stopped by the caller" : p->time_up ? "max_time_s reached" : "budget");
    }
    r->wall_time = now_s() - p->t0;
    for (int k = 0; k < ncs; k++) combo_free(&cs[k]);
    free(cs);
    free(sel);
    free(p);
    *out = r;
    return SW_OK;
nomem:
    for (int k = 0; k < ncs; k++) combo_free(&cs[k]);
    free(cs);
    free(sel);
    free(p);
    sw_opt_result_free(r);
    return sw__seterr(SW_ERR_NOMEM, "out of memory in the optimization");
}

void sw_opt_result_free(sw_opt_result *r)
{
    if (!r) return;
    free(r->history);
    free(r->runs);
    free(r);
}

/* ---- single evaluations and derivatives ------------------------------------------------ */


int sw_study_evaluate(sw_opt_record *out, const sw_study *s, const double *x)
{
    if (!out || !s || !x) return sw__seterr(SW_ERR_INVALID, "sw_study_evaluate: NULL argument");
    problem *p = NULL;
    int st = prob_new(&p, s);
    if (st) return st;
    point pt;
    eval_point(p, x, &pt, NULL, NULL);
    pt.rec.merit = merit_of(p, &pt, 0);
    pt.rec.stage = SW_STAGE_CHECK;
    *out = pt.rec;
    free(p);
    return SW_OK;
}

int sw_study_gradient(double *grad, double *jac, int *n_constraints_out, const sw_study *s, const double *x)
{
    if (!grad || !s || !x) return sw__seterr(SW_ERR_INVALID, "sw_study_gradient: NULL argument");
    problem *p = NULL;
    int st = prob_new(&p, s);
    if (st) return st;
    if (n_constraints_out) *n_constraints_out = p->ncons;
    combo_ctx c;
    memset(&c, 0, sizeof c);
    c.p = p;
    c.best = -1;
    c.budget = 1000000;
    memcpy(c.xfix, x, (size_t)s->n_vars * sizeof *x);
    double y[SW_OPT_MAX_VARS];
    for (int i = 0; i < p->nc; i++) y[i] = (x[p->cv[i]] - p->lo[i]) / (p->hi[i] - p->lo[i]);
    int no = 1 + p->ncons;
    double *d = malloc((size_t)no * (p->nc > 0 ? p->nc : 1) * sizeof *d);
    st = d ? SW_OK : sw__seterr(SW_ERR_NOMEM, "out of memory");
    if (!st && p->nc > 0 && fd(&c, y, EX_VALUES, d)) {
        const char *m = c.nh > 0 ? c.hist[0].message : "";
        st = sw__seterr(SW_ERR_NO_STEADY, "a finite-difference point failed%s%s", m[0] ? ": " : "", m);
    }
    if (!st) {
        for (int i = 0; i < p->nc; i++) {
            double range = p->hi[i] - p->lo[i];
            grad[i] = d[i] / range;
            if (jac)
                for (int j = 0; j < p->ncons; j++) jac[(size_t)j * p->nc + i] = d[(size_t)(1 + j) * p->nc + i] / range;
        }
    }
    free(d);
    combo_free(&c);
    free(p);
    return st;
}

/* ---- outputs ----------------------------------------------------------------------------- */


/* dir/name, written atomically (src/fsutil.c) */
static int afile_open(sw__atomic_file *a, const char *dir, const char *name)
{
    char path[4096];
    int n = snprintf(path, sizeof path, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= sizeof path) return sw__seterr(SW_ERR_IO, "%s/%s: path too long", dir, name);
    return sw__atomic_open(a, path, "w");
}

static void json_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (const unsigned char *q = (const unsigned char *)s; *q; q++) {
        if (*q == '"' || *q == '\\') fprintf(f, "\\%c", *q);
        else if (*q == '\n') fputs("\\n", f);
        else if (*q < 0x20) fprintf(f, "\\u%04x", *q);
        else fputc(*q, f);
    }
    fputc('"', f);
}

static void json_num(FILE *f, double v)
{
    if (isfinite(v)) fprintf(f, "%.10g", v);
    else fputs("null", f);
}

static void csv_num(FILE *f, double v)
{
    if (isnan(v)) return;
    if (isinf(v)) fputs(v > 0 ? "inf" : "-inf", f);
    else fprintf(f, "%.10g", v);
}

static void csv_str(FILE *f, const char *s)
{
    fputc('"', f);
    for (const char *q = s; *q; q++) fputc(*q == '"' ? '\'' : *q == '\n' ? ' ' : *q, f);
    fputc('"', f);
}

static int write_history(const sw_opt_result *r, const sw_study *s, FILE *f)
{
    const char *oq = sw_objective_quantity(s->objective);
    fputs("index,combination,stage", f);
    for (int i = 0; i < s->n_vars; i++) fprintf(f, ",%s", s->vars[i].key);
    fprintf(f, ",%s,merit,violation", oq);
    for (int j = 0; j < r->n_constraints; j++) {
        /* a column name of its own when the quantity is also the objective or a variable */
        const char *q = r->constraints[j].quantity;
        int clash = !strcmp(q, oq);
        for (int i = 0; i < s->n_vars; i++) clash |= !strcmp(q, s->vars[i].key);
        fprintf(f, ",%s%s", q, clash ? "_constraint" : "");
    }
    for (int k = 0; k < s->n_terrains; k++) fprintf(f, ",speed_mm_s@%s,stick_margin_mg@%s", s->terrains[k].name, s->terrains[k].name);
    fputs(",feasible,status,message\n", f);
    for (size_t n = 0; n < r->n_history; n++) {
        const sw_opt_record *h = &r->history[n];
        fprintf(f, "%ld,%d,%s", h->index, h->combination, sw_opt_stage_str(h->stage));
        for (int i = 0; i < s->n_vars; i++) {
            fputc(',', f);
            csv_num(f, h->x[i]);
        }
        fputc(',', f);
        csv_num(f, h->objective);
        fputc(',', f);
        csv_num(f, h->merit);
        fputc(',', f);
        csv_num(f, h->violation);
        for (int j = 0; j < r->n_constraints; j++) {
            fputc(',', f);
            csv_num(f, h->constraint[j]);
        }
        for (int k = 0; k < s->n_terrains; k++) {
            fputc(',', f);
            csv_num(f, h->speed[k]);
            fputc(',', f);
            csv_num(f, h->stick_margin[k]);
        }
        fprintf(f, ",%s,%s,", is_feasible(h->status) ? "true" : "false", sw_eval_status_str(h->status));
        csv_str(f, h->message);
        fputc('\n', f);
    }
    return SW_OK;
}

static void write_summary(const sw_opt_result *r, const sw_study *s, FILE *f, int wrote_design)
{
    fputs("{\n  \"study\": ", f);
    json_str(f, s->name);
    fputs(",\n  \"objective\": ", f);
    json_str(f, sw_objective_str(s->objective));
    fputs(",\n  \"objective_quantity\": ", f);
    json_str(f, sw_objective_quantity(s->objective));
    fputs(",\n  \"algorithm\": ", f);
    json_str(f, r->algorithm);
    fputs(",\n  \"constraint_handling\": ", f);
    json_str(f, r->constraint_handling);
    fputs(",\n  \"discrete\": ", f);
    json_str(f, r->discrete);
    fputs(",\n  \"terrains\": [", f);
    double ws = 0;
    for (int k = 0; k < s->n_terrains; k++) ws += s->weights[k];
    for (int k = 0; k < s->n_terrains; k++) {
        fputs(k ? ", {\"name\": " : "{\"name\": ", f);
        json_str(f, s->terrains[k].name);
        fputs(", \"dh_mode\": ", f);
        json_str(f, sw_dh_mode_str(s->terrains[k].dh_mode));
        fputs(", \"weight\": ", f);
        json_num(f, s->weights[k] / ws);
        fputs("}", f);
    }
    fprintf(f, "],\n  \"found\": %s,\n  \"feasible\": %s,\n  \"best_objective\": ", r->found ? "true" : "false",
            r->feasible ? "true" : "false");
    json_num(f, r->found ? r->best.objective : NAN);
    fputs(",\n  \"best\": {", f);
    for (int i = 0; i < s->n_vars && r->found; i++) {
        fputs(i ? ", " : "", f);
        json_str(f, s->vars[i].key);
        fputs(": ", f);
        json_num(f, r->best.x[i]);
    }
    fputs("},\n  \"best_at_bound\": {", f);
    for (int i = 0; i < s->n_vars && r->found; i++) {
        fputs(i ? ", " : "", f);
        json_str(f, s->vars[i].key);
        fputs(": ", f);
        json_str(f, sw_opt_bound_str(sw_opt_variable_at_bound(&s->vars[i], r->best.x[i])));
    }
    fputs("},\n  \"best_status\": ", f);
    json_str(f, r->found ? sw_eval_status_str(r->best.status) : "none");
    fputs(",\n  \"best_message\": ", f);
    json_str(f, r->found ? r->best.message : "");
    fprintf(f, ",\n  \"best_evaluation\": %ld,\n  \"best_design\": ", r->found ? r->best.index : -1L);
    if (wrote_design) json_str(f, "best.yaml");
    else fputs("null", f);
    fputs(",\n  \"best_results\": [", f);
    for (int k = 0; k < s->n_terrains && r->found && r->best.status != SW_EVAL_NO_STEADY; k++) {
        const sw_steady_result *b = &r->best_steady[k];
        double mg = r->best_design.mass * SW_G;
        fputs(k ? ",\n    {\"terrain\": " : "\n    {\"terrain\": ", f);
        json_str(f, s->terrains[k].name);
        fputs(", \"speed_mm_s\": ", f);
        json_num(f, b->speed * MM);
        fputs(", \"heading_deg\": ", f);
        json_num(f, b->heading / SW_DEG);
        fputs(", \"body_lengths_per_cycle\": ", f);
        json_num(f, b->body_lengths_per_cycle);
        fputs(", \"sinkage_mm\": ", f);
        json_num(f, b->sinkage * MM);
        fputs(", \"power_W\": ", f);
        json_num(f, b->power);
        fputs(", \"cost_of_transport\": ", f);
        json_num(f, b->cost_of_transport);
        fputs(", \"torque_margin_Nm\": ", f);
        json_num(f, b->torque_margin);
        double mgr = mg * 0.5 * r->best_design.shell_diameter; /* m g R, R the shell radius */
        fputs(", \"roll_moment_Nm\": ", f);
        json_num(f, b->roll_moment);
        fputs(", \"roll_moment_mgR\": ", f);
        json_num(f, b->roll_moment / mgr);
        fputs(", \"yaw_moment_Nm\": ", f);
        json_num(f, b->yaw_moment);
        fputs(", \"yaw_moment_mgR\": ", f);
        json_num(f, b->yaw_moment / mgr);
        fputs(", \"wave_bound_mm_s\": ", f);
        json_num(f, b->wave_bound * MM);
        fprintf(f, ", \"stuck\": %s, \"stick_margin_mg\": ", b->stuck ? "true" : "false");
        json_num(f, b->stick_margin / mg);
        fputs("}", f);
    }
    fputs("],\n  \"constraints\": [", f);
    for (int j = 0; j < r->n_constraints; j++) {
        const sw_opt_constraint *c = &r->constraints[j];
        double v = r->found ? r->best.constraint[j] : NAN;
        int applies = !isnan(v);
        int holds = !applies || ((!isfinite(c->lower) || v >= c->lower) && (!isfinite(c->upper) || v <= c->upper));
        fputs(j ? ",\n    {\"quantity\": " : "\n    {\"quantity\": ", f);
        json_str(f, c->quantity);
        fputs(", \"min\": ", f);
        json_num(f, c->lower);
        fputs(", \"max\": ", f);
        json_num(f, c->upper);
        fputs(", \"value\": ", f);
        json_num(f, v);
        fprintf(f, ", \"applies\": %s, \"holds\": %s, \"implicit\": %s}", applies ? "true" : "false",
                r->found && holds ? "true" : "false", c->implicit ? "true" : "false");
    }
    fprintf(f, "],\n  \"evaluations\": %ld,\n  \"failed\": %ld,\n  \"infeasible\": %ld,\n  \"stuck\": %ld,\n",
            r->evaluations, r->failed, r->infeasible, r->stuck);
    fprintf(f, "  \"combinations\": {\"total\": %d, \"run\": %d},\n  \"runs\": [", r->combinations_total,
            r->combinations_run);
    for (int k = 0; k < r->n_runs; k++) {
        const sw_opt_run *ru = &r->runs[k];
        fprintf(f, "%s{\"combination\": %d, \"start\": %d, \"evaluations\": %ld, \"best_objective\": ",
                k ? ",\n    " : "\n    ", ru->combination, ru->start, ru->evaluations);
        json_num(f, ru->best_objective);
        fputs(", \"stop_reason\": ", f);
        json_str(f, ru->stop_reason);
        fputs("}", f);
    }
    fputs("],\n  \"wall_time_s\": ", f);
    json_num(f, r->wall_time);
    fputs(",\n  \"stop_reason\": ", f);
    json_str(f, r->stop_reason);
    fprintf(f, ",\n  \"seed\": %lu,\n  \"max_evaluations\": %ld,\n  \"stuck_guidance\": %s,\n", s->seed,
            s->max_evaluations, s->stuck_guidance ? "true" : "false");
    fprintf(f, "  \"model\": {\"n_phi\": %d, \"n_psi\": %d, \"tol\": ", s->model.n_phi, s->model.n_psi);
    json_num(f, s->model.tol);
    fputs("},\n  \"files\": {\"history\": \"history.csv\", \"summary\": \"summary.json\"}\n}\n", f);
}

int sw_opt_write(const sw_opt_result *r, const sw_study *s, const char *dir)
{
    if (!r || !s || !dir) return sw__seterr(SW_ERR_INVALID, "sw_opt_write: NULL argument");
    int st = sw__mkdir_p(dir);
    if (st) return st;
    sw__atomic_file a;
    int wrote_design = 0;
    if (r->found) {
        if ((st = afile_open(&a, dir, "best.yaml"))) return st;
        fprintf(a.f, "# best design of study %s: %s, %s = %.10g (%s)\n", s->name, sw_objective_str(s->objective),
                sw_objective_quantity(s->objective), r->best.objective, sw_eval_status_str(r->best.status));
        fprintf(a.f, "# re-evaluate: sidewind eval best.yaml --terrain %s --json\n", s->terrains[0].name);
        int ok = sw_design_write_yaml(a.f, &r->best_design) == SW_OK;
        if ((st = sw__atomic_commit(&a, ok))) return ok ? st : sw__seterr(SW_ERR_IO, "%s/best.yaml: cannot write", dir);
        wrote_design = 1;
    }
    if ((st = afile_open(&a, dir, "history.csv"))) return st;
    write_history(r, s, a.f);
    if ((st = sw__atomic_commit(&a, 1))) return st;
    if ((st = afile_open(&a, dir, "summary.json"))) return st;
    write_summary(r, s, a.f, wrote_design);
    if ((st = sw__atomic_commit(&a, 1))) return st;
    return SW_OK;
}

int sw_opt_variable_at_bound(const sw_opt_variable *v, double x)
{
    double lo = v->lower, hi = v->upper;
    if (v->discrete) {
        lo = hi = v->values[0];
        for (int i = 1; i < v->n_values; i++) {
            if (v->values[i] < lo) lo = v->values[i];
            if (v->values[i] > hi) hi = v->values[i];
        }
    }
    double tol = 1e-6 * (hi - lo);
    if (!(hi > lo)) return 0;
    if (x <= lo + tol) return -1;
    if (x >= hi - tol) return 1;
    return 0;
}

const char *sw_opt_bound_str(int at_bound)
{
    return at_bound < 0 ? "lower" : (at_bound > 0 ? "upper" : "interior");
}
