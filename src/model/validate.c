/* The model against the paper's experiments (SPEC §8): two curves, the
 * four findings judged on them by the rules of §8, the same at twice the
 * resolution, and the findings' sensitivity to the assumed parameters. */
#include <math.h>
#include <omp.h>
#include <stdarg.h>
#include <stdatomic.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "sidewind/validate.h"

/* The experiments (SPEC §8): slope 0..30 deg in 2.5 deg steps at 1.5 rev/s;
 * motor 0.5..3 rev/s in 0.5 rev/s steps at 15 deg. */
#define SLOPE_STEP_DEG 2.5
#define SLOPE_RPS 1.5
#define MOTOR_STEP_RPS 0.5
#define MOTOR_SLOPE_DEG 15.0
#define NPOINTS (SW_VALIDATE_SLOPE_POINTS + SW_VALIDATE_MOTOR_POINTS)

/* indices of the points the rules name */
enum { S0 = 0, S7_5 = 3, S15 = 6, S20 = 8, S22_5 = 9, S30 = 12 };
enum { M0_5 = 0, M2 = 3, M3 = 5 };

static const char *const paper_text[SW_VALIDATE_FINDINGS + 1] = {
    "the speed never exceeds the wave bound L w cos(theta) cos(alpha)/(2 pi n)",
    "at slope 0 deg the robot does not move",
    "at 1.5 rev/s it moves at 7.5, 15, 22.5, 30 deg, faster at 15 than at 7.5",
    "the speed is largest between 15 and 20 deg, lower at 22.5 and 30 deg",
    "at 15 deg the speed rises with motor speed to ~2 rev/s, then barely to 3",
};
static const char *const rule_text[SW_VALIDATE_FINDINGS + 1] = {
    "no point of either curve exceeds the bound (points without a steady state are not checked)",
    "stuck at 0 deg (1.5 rev/s)",
    "not stuck at 7.5, 15, 22.5, 30 deg; v(15) > v(7.5)",
    "the largest v over 0-30 deg (2.5 deg steps) lies in [15, 20] deg; v(30) <= 0.95 of it",
    "at 15 deg: v(2)/v(0.5) >= 2 and v(3)/v(2) <= 1.15",
};

static int cancelled_err(void) { return sw__seterr(SW_ERR_INTERNAL, "validation cancelled"); }

/* ---- the curves -------------------------------------------------------- */

typedef struct progress_map {
    const sw_validate_options *o;
    double lo, span;   /* this stage's share of the call's fraction */
    const char *what;
    atomic_int *cancel;
} progress_map;

static void report(const progress_map *pm, double f)
{
    if (pm->o->progress && !atomic_load(pm->cancel) &&
        pm->o->progress(pm->lo + pm->span * f, pm->what, pm->o->payload))
        atomic_store(pm->cancel, 1);
}

/* Point i of both experiments: the slope curve, then the motor curve. */
static sw_validate_point *point_at(sw_validate_curves *c, int i)
{
    return i < SW_VALIDATE_SLOPE_POINTS ? &c->slope[i] : &c->motor[i - SW_VALIDATE_SLOPE_POINTS];
}

static const sw_validate_point *cpoint_at(const sw_validate_curves *c, int i)
{
    return point_at((sw_validate_curves *)c, i);
}

static void point_inputs(int i, double *slope, double *rps)
{
    if (i < SW_VALIDATE_SLOPE_POINTS) {
        *slope = i * SLOPE_STEP_DEG * SW_DEG;
        *rps = SLOPE_RPS;
    } else {
        *slope = MOTOR_SLOPE_DEG * SW_DEG;
        *rps = (i - SW_VALIDATE_SLOPE_POINTS + 1) * MOTOR_STEP_RPS;
    }
}

/* Solve every point of both experiments at model options m.  Points run in
 * parallel; thread 0 (the caller's) reports progress. */
static int run_curves(sw_validate_curves *c, const sw_design *d, const sw_terrain *t, const sw_model_options *m,
                      const progress_map *pm)
{
    c->model = *m;
    int T = pm->o->threads > 0 ? pm->o->threads : omp_get_max_threads();
    if (T > NPOINTS) T = NPOINTS;
    if (T < 1) T = 1;
    int done = 0, fail = -1, fail_st = SW_OK;
    char msg[512] = "";
    report(pm, 0.0);
#pragma omp parallel for num_threads(T) schedule(dynamic, 1) if (T > 1 && !omp_in_parallel())
    for (int i = 0; i < NPOINTS; i++) {
        if (atomic_load(pm->cancel)) continue;
        sw_validate_point *p = point_at(c, i);
        sw_design dp = *d;
        point_inputs(i, &dp.slope, &dp.motor_rps);
        p->slope = dp.slope;
        p->motor_rps = dp.motor_rps;
        p->status = sw_steady_solve(&p->r, &dp, t, m);
        if (p->status && p->status != SW_ERR_NO_STEADY) {
#pragma omp critical(sw_validate_error)
            if (fail < 0 || i < fail) {
                fail = i, fail_st = p->status;
                snprintf(msg, sizeof msg, "%s", sw_errmsg());
            }
        }
        int n;
#pragma omp atomic capture
        n = ++done;
        if (omp_get_thread_num() == 0) report(pm, (double)n / NPOINTS);
    }
    if (atomic_load(pm->cancel)) return cancelled_err();
    if (fail >= 0) {
        const sw_validate_point *p = point_at(c, fail);
        return sw__seterr(fail_st, "%s (slope %g deg, %g rev/s)", msg, p->slope / SW_DEG, p->motor_rps);
    }
    report(pm, 1.0);
    return SW_OK;
}

/* ---- the rules of SPEC §8 ---------------------------------------------- */

/* Speed of a point, m/s: 0 when stuck, NaN without a steady state. */
static double speed_of(const sw_validate_point *p)
{
    if (p->status) return NAN;
    return p->r.stuck ? 0.0 : p->r.speed;
}

static int moving(const sw_validate_point *p) { return p->status == SW_OK && !p->r.stuck; }

/* Append to a text buffer (truncating safely). */
typedef struct text {
    char *b;
    size_t cap, n;
} text;

static void add(text *t, const char *fmt, ...) SW_PRINTF(2, 3);

static void add(text *t, const char *fmt, ...)
{
    if (t->n >= t->cap) return;
    va_list ap;
    va_start(ap, fmt);
    int k = vsnprintf(t->b + t->n, t->cap - t->n, fmt, ap);
    va_end(ap);
    if (k > 0) t->n += (size_t)k;
}

/* "v(LABEL) = 12.34 mm/s" / "= 0 (stuck)" / "= no steady state" */
static void add_speed(text *t, const char *label, const sw_validate_point *p)
{
    if (p->status) add(t, "v(%s) = no steady state", label);
    else if (p->r.stuck) add(t, "v(%s) = 0 (stuck)", label);
    else add(t, "v(%s) = %.4g mm/s", label, p->r.speed * 1e3);
}

/* The reason of the first point without a steady state among pts. */
static void add_no_steady(text *t, const sw_validate_point *const *pts, int n)
{
    for (int i = 0; i < n; i++)
        if (pts[i]->status) {
            add(t, "; no steady state at %g deg, %g rev/s: %s", pts[i]->slope / SW_DEG, pts[i]->motor_rps,
                pts[i]->r.message);
            return;
        }
}

static void add_ratio(text *t, const char *label, double a, double b)
{
    if (b > 0) add(t, "%s = %.3g", label, a / b);
    else if (a > 0) add(t, "%s = inf", label);
    else add(t, "%s undefined (0/0)", label);
}

static int finding1(const sw_validate_curves *c, text *t, double mg)
{
    const sw_validate_point *p = &c->slope[S0];
    if (p->status) {
        add(t, "v(0) = no steady state: %s", p->r.message);
        return 0;
    }
    if (p->r.stuck) {
        add(t, "v(0) = 0: stuck (a start is resisted by %.3g m g)", p->r.stick_margin / mg);
        return 1;
    }
    add(t, "v(0) = %.4g mm/s: moves", p->r.speed * 1e3);
    return 0;
}

static int finding2(const sw_validate_curves *c, text *t)
{
    static const int idx[4] = {S7_5, S15, S22_5, S30};
    static const char *const lab[4] = {"7.5", "15", "22.5", "30"};
    const sw_validate_point *pts[4];
    int all = 1;
    for (int k = 0; k < 4; k++) {
        pts[k] = &c->slope[idx[k]];
        add(t, k ? ", " : "");
        add_speed(t, lab[k], pts[k]);
        all &= moving(pts[k]);
    }
    add_no_steady(t, pts, 4);
    return all && speed_of(pts[1]) > speed_of(pts[0]);
}

static int finding3(const sw_validate_curves *c, text *t)
{
    const sw_validate_point *pts[SW_VALIDATE_SLOPE_POINTS];
    int imax = -1, missing = 0;
    double vmax = -1;
    for (int i = 0; i < SW_VALIDATE_SLOPE_POINTS; i++) {
        pts[i] = &c->slope[i];
        double v = speed_of(pts[i]);
        if (isnan(v)) missing++;
        else if (v > vmax) vmax = v, imax = i; /* first of equal maxima */
    }
    if (missing) {
        add(t, "%d of %d slopes without a steady state", missing, SW_VALIDATE_SLOPE_POINTS);
        add_no_steady(t, pts, SW_VALIDATE_SLOPE_POINTS);
        return 0;
    }
    if (!(vmax > 0)) {
        add(t, "stuck at every slope: no maximum");
        return 0;
    }
    double v30 = speed_of(pts[S30]);
    add(t, "largest v = %.4g mm/s at %g deg; v(30) = %.4g mm/s, v(30)/max = %.3g", vmax * 1e3,
        pts[imax]->slope / SW_DEG, v30 * 1e3, v30 / vmax);
    return imax >= S15 && imax <= S20 && v30 <= 0.95 * vmax;
}

static int finding4(const sw_validate_curves *c, text *t)
{
    const sw_validate_point *pts[3] = {&c->motor[M0_5], &c->motor[M2], &c->motor[M3]};
    static const char *const lab[3] = {"0.5", "2", "3"};
    for (int k = 0; k < 3; k++) {
        add(t, k ? ", " : "");
        add_speed(t, lab[k], pts[k]);
    }
    double a = speed_of(pts[0]), b = speed_of(pts[1]), e = speed_of(pts[2]);
    if (isnan(a) || isnan(b) || isnan(e)) {
        add_no_steady(t, pts, 3);
        return 0;
    }
    add(t, "; ");
    add_ratio(t, "v(2)/v(0.5)", b, a);
    add(t, ", ");
    add_ratio(t, "v(3)/v(2)", e, b);
    /* a stuck start (v(0.5) = 0) with v(2) > 0 is an infinite rise; 0/0 fails */
    int rise = b > 0 && (a == 0 || b / a >= 2);
    int level = b > 0 && e / b <= 1.15;
    return rise && level;
}

/* No point exceeds the wave bound (the solver's own flag, SPEC §4). */
static int wave_bound_check(const sw_validate_curves *c, text *t)
{
    int over = 0, missing = 0;
    double worst = -1;
    const sw_validate_point *wp = NULL;
    for (int i = 0; i < NPOINTS; i++) {
        const sw_validate_point *p = cpoint_at(c, i);
        if (p->status) {
            missing++;
            continue;
        }
        over += p->r.exceeds_wave_bound != 0;
        double q = speed_of(p) / p->r.wave_bound;
        if (q > worst) worst = q, wp = p;
    }
    if (wp) add(t, "largest v/bound = %.3g (%g deg, %g rev/s)", worst, wp->slope / SW_DEG, wp->motor_rps);
    else add(t, "no point has a steady state: nothing to check");
    if (over) add(t, "; %d point%s exceed%s the bound", over, over > 1 ? "s" : "", over > 1 ? "" : "s");
    if (missing) add(t, "; %d point%s without a steady state not checked", missing, missing > 1 ? "s" : "");
    return wp && over == 0;
}

/* Verdict of check id (0: wave bound, 1..4: the findings) with its numbers. */
static int judge(const sw_validate_curves *c, int id, char *buf, size_t cap, double mg)
{
    text t = {buf, cap, 0};
    buf[0] = '\0';
    switch (id) {
    case 1: return finding1(c, &t, mg);
    case 2: return finding2(c, &t);
    case 3: return finding3(c, &t);
    case 4: return finding4(c, &t);
    default: return wave_bound_check(c, &t);
    }
}

int sw_validate_judge(sw_validate_result *out, const sw_design *d)
{
    if (!out || !d) return sw__seterr(SW_ERR_INVALID, "validate: NULL argument");
    double mg = d->mass * SW_G;
    out->verdicts_changed = 0;
    for (int id = 0; id <= SW_VALIDATE_FINDINGS; id++) {
        sw_validate_finding *f = id ? &out->findings[id - 1] : &out->wave_bound;
        f->id = id;
        f->paper = paper_text[id];
        f->rule = rule_text[id];
        f->holds_base = judge(&out->base, id, f->numbers, sizeof f->numbers, mg);
        f->holds_fine = -1;
        f->numbers_fine[0] = '\0';
        if (out->resolution_checked) {
            f->holds_fine = judge(&out->fine, id, f->numbers_fine, sizeof f->numbers_fine, mg);
            if (!strcmp(f->numbers_fine, f->numbers)) f->numbers_fine[0] = '\0';
            out->verdicts_changed += f->holds_fine != f->holds_base;
        }
        f->holds = f->holds_base && f->holds_fine != 0;
    }
    return SW_OK;
}

static int validate_at(sw_validate_result *out, const sw_design *d, const sw_terrain *t,
                       const sw_validate_options *o, atomic_int *cancel)
{
    memset(out, 0, sizeof *out);
    int st = sw_design_validate(d);
    if (!st) st = sw_terrain_validate(t);
    if (!st) st = sw_model_options_validate(&o->model);
    if (st) return st;
    sw_model_options fine = o->model;
    fine.n_phi *= 2;
    fine.n_psi *= 2;
    if (o->resolution_check && (st = sw_model_options_validate(&fine))) {
        char msg[1024];
        snprintf(msg, sizeof msg, "%s", sw_errmsg());
        return sw__seterr(st, "the resolution check at twice n_phi and n_psi: %s", msg);
    }
    /* the fine run has 4x the elements: ~4/5 of the time */
    double base_share = o->resolution_check ? 0.2 : 1.0;
    char w1[160], w2[160];
    snprintf(w1, sizeof w1, "validate %d x %d", o->model.n_phi, o->model.n_psi);
    snprintf(w2, sizeof w2, "validate %d x %d", fine.n_phi, fine.n_psi);
    progress_map pm = {o, 0.0, base_share, w1, cancel};
    if ((st = run_curves(&out->base, d, t, &o->model, &pm))) return st;
    if (o->resolution_check) {
        progress_map pf = {o, base_share, 1.0 - base_share, w2, cancel};
        if ((st = run_curves(&out->fine, d, t, &fine, &pf))) return st;
        out->resolution_checked = 1;
    }
    return sw_validate_judge(out, d);
}

int sw_validate(sw_validate_result *out, const sw_design *d, const sw_terrain *t, const sw_validate_options *o)
{
    sw_validate_options def = SW_VALIDATE_OPTIONS_INIT;
    if (!o) o = &def;
    if (!out || !d || !t) return sw__seterr(SW_ERR_INVALID, "validate: NULL argument");
    int st = sw__check_version(o->version, SW_VALIDATE_OPTIONS_VERSION, "sw_validate_options");
    if (st) return st;
    atomic_int cancel = 0;
    return validate_at(out, d, t, o, &cancel);
}

/* ---- sensitivity --------------------------------------------------------- */

typedef enum { P_DESIGN, P_TERRAIN, P_ZETA } param_kind;

typedef struct param {
    const char *key;   /* file key */
    param_kind kind;
    size_t off;        /* P_TERRAIN: field of sw_terrain */
    double scale;      /* P_TERRAIN: file value * scale = field (SI) */
    int needs_feet;    /* meaningless without feet */
} param;

#define TF(f) offsetof(sw_terrain, f)
static const param params[] = {
    {"anchor.foot_width_mm", P_DESIGN, 0, 1, 0},
    {"anchor.foot_below_axis_mm", P_DESIGN, 0, 1, 1},
    {"anchor.foot_thickness_mm", P_DESIGN, 0, 1, 1},
    {"mass_g", P_DESIGN, 0, 1, 0},
    {"shell.outer_diameter_mm", P_DESIGN, 0, 1, 0},
    {"zeta_N_per_cm3", P_ZETA, 0, 1e6, 0},
    {"C", P_TERRAIN, TF(C), 1, 0},
    {"gamma0_deg", P_TERRAIN, TF(gamma0), SW_DEG, 0},
    {"lambda", P_TERRAIN, TF(lambda), 1, 0},
    {"rho_c_kg_per_m3", P_TERRAIN, TF(rho_c), 1, 0},
    {"dh_k", P_TERRAIN, TF(dh_k), 1, 0},
    {"wall_friction_deg", P_TERRAIN, TF(wall_friction), SW_DEG, 0},
    {"friction_angle_deg", P_TERRAIN, TF(friction_angle), SW_DEG, 0},
};
#define NPARAMS (sizeof params / sizeof params[0])
_Static_assert(2 * NPARAMS <= SW_VALIDATE_SENS_MAX, "SW_VALIDATE_SENS_MAX too small");

static double *terrain_field(sw_terrain *t, const param *p) { return (double *)((char *)t + p->off); }

/* The varied design and terrain of one row; SW_OK, or the row's status and
 * message when it is skipped or invalid. */
static sw_sens_status vary(sw_validate_sens_row *row, const param *p, sw_design *d, sw_terrain *t,
                           const sw_validate_options *o)
{
    double f = 1.0 + row->change;
    int st = SW_OK;
    if (p->needs_feet && d->foot_width == 0) {
        snprintf(row->message, sizeof row->message, "no feet (anchor.foot_width_mm = 0)");
        return SW_SENS_SKIPPED;
    }
    switch (p->kind) {
    case P_DESIGN:
        sw_design_get(d, p->key, &row->base);
        break;
    case P_ZETA:
        /* a terrain's own coefficients are scaled as a set: base 1 */
        if (t->has_coefficients) row->parameter = "coefficients";
        row->base = t->has_coefficients ? 1.0 : t->zeta / p->scale;
        break;
    case P_TERRAIN:
        row->base = *terrain_field(t, p) / p->scale;
        break;
    }
    row->varied = row->base * f;
    if (row->base == 0) {
        snprintf(row->message, sizeof row->message, "the base value is 0: nothing to scale");
        return SW_SENS_SKIPPED;
    }
    switch (p->kind) {
    case P_DESIGN:
        st = sw_design_set(d, p->key, row->varied);
        if (!st && o->prepare) st = o->prepare(d, o->prepare_payload) ? SW_ERR_INVALID : SW_OK;
        if (!st) st = sw_design_validate(d);
        break;
    case P_ZETA:
        if (t->has_coefficients)
            for (int i = 0; i < SW_NCOEF; i++) t->coef[i] *= f;
        else sw_terrain_set_zeta(t, t->zeta * f);
        st = sw_terrain_validate(t);
        break;
    case P_TERRAIN:
        *terrain_field(t, p) = row->varied * p->scale;
        st = sw_terrain_validate(t);
        break;
    }
    if (st) {
        snprintf(row->message, sizeof row->message, "%s", sw_errmsg());
        return SW_SENS_INVALID;
    }
    /* changes that cannot act on this terrain still run (the verdicts must
     * then equal the base's), with a note */
    if (!strcmp(p->key, "friction_angle_deg") && !isnan(t->K0))
        snprintf(row->message, sizeof row->message, "the terrain sets K0 = %g: the friction angle does not act", t->K0);
    else if (!strcmp(p->key, "dh_k") && t->dh_mode == SW_DH_OFF)
        snprintf(row->message, sizeof row->message, "dh_mode off: dh_k does not act");
    return SW_SENS_OK;
}

int sw_validate_sensitivity(sw_validate_sens_result *out, const sw_design *d, const sw_terrain *t,
                            const sw_validate_options *o)
{
    sw_validate_options def = SW_VALIDATE_OPTIONS_INIT;
    if (!o) o = &def;
    if (!out || !d || !t) return sw__seterr(SW_ERR_INVALID, "validate: NULL argument");
    int vst = sw__check_version(o->version, SW_VALIDATE_OPTIONS_VERSION, "sw_validate_options");
    if (vst) return vst;
    memset(out, 0, sizeof *out);
    out->model = o->model;
    sw_validate_result *res = sw__malloc(sizeof *res);
    if (!res) return sw__seterr(SW_ERR_NOMEM, "validate: out of memory");
    atomic_int cancel = 0;
    /* one share of the progress for the base and one for each row */
    const double share = 1.0 / (1.0 + 2.0 * (double)NPARAMS);
    sw_validate_options op = *o;
    op.resolution_check = 0;
    op.progress = NULL; /* each row reports once, below */
    int st = SW_OK;
    for (int r = -1; r < (int)(2 * NPARAMS); r++) {
        sw_validate_sens_row *row = r >= 0 ? &out->rows[out->n_rows] : NULL;
        sw_design dv = *d;
        sw_terrain tv = *t;
        char what[160] = "sensitivity: unchanged";
        if (row) {
            const param *p = &params[r / 2];
            row->parameter = p->key;
            row->change = r % 2 ? 0.2 : -0.2;
            for (int k = 0; k < SW_VALIDATE_FINDINGS; k++) row->holds[k] = -1;
            out->n_rows++;
            row->status = vary(row, p, &dv, &tv, o);
            if (row->status != SW_SENS_OK) continue;
            snprintf(what, sizeof what, "sensitivity: %s %+.0f %%", row->parameter, 100 * row->change);
        }
        if (o->progress && o->progress((double)(r + 1) * share, what, o->payload)) {
            st = cancelled_err();
            break;
        }
        st = validate_at(res, &dv, &tv, &op, &cancel);
        if (st && row && sw_status_is_input_error(st)) {
            /* e.g. a point of the varied design outside a limit */
            row->status = SW_SENS_INVALID;
            snprintf(row->message, sizeof row->message, "%s", sw_errmsg());
            st = SW_OK;
            continue;
        }
        if (st) break;
        for (int k = 0; k < SW_VALIDATE_FINDINGS; k++) {
            int h = res->findings[k].holds;
            if (row) row->holds[k] = h;
            else out->base_holds[k] = h;
        }
    }
    if (!st && o->progress && o->progress(1.0, "sensitivity", o->payload)) st = cancelled_err();
    free(res);
    return st;
}
