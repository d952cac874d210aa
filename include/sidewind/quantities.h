/* sidewind: the one table of reported quantities: every number a
 * command prints about a design or its steady state, by name, with its unit
 * in the name, a help line, and the expression that computes it from the
 * design d, its derived quantities v (sw_design_derive) and a steady state r.
 *
 * Everyone reads this table: sidewind eval --json and sweep --csv
 * (src/cli/cmd_eval.c), the report's result table (src/report/report.c),
 * the study database's columns (src/study/db.c) and the optimizer's named
 * quantities and best results (src/optimize/).  Each picks its own subset in
 * its own order (a list of ids); the value of a name is computed in one
 * place, so the same name has the same bits in every output.  Header-only
 * (static inline): a program reads the same table (the command line does).
 *
 * A row: X(ID, name, kind, format, bound, typical, value, applies, help)
 *   kind     SW_QK_DESIGN (from the design alone), SW_QK_DERIVED (needs v),
 *            SW_QK_RESULT (needs r);
 *   format   SW_QF_NUM, SW_QF_BOOL (printed true/false), SW_QF_INT;
 *   bound    1: an optimization constraint may bound it (sw_opt_quantity_*,
 *            which also accepts every numeric design key), in table order;
 *   typical  the violation unit of a constraint whose bound is 0;
 *   value    the expression (file units);
 *   applies  an expression in d, r and the value x: 0 when the quantity does
 *            not apply to this design (no feet, no motor line, no moment).
 * Each row is its own macro (SW_QROW_<ID>) so that a user can take one
 * row's name as a compile-time string (SW_QROW_SPEED(SW_Q_NAME_OF)).
 *
 * One formula per name: heading_deg is r->heading / SW_DEG, as the
 * optimizer and the study database always computed it (eval printed
 * heading * 180.0 / pi, which differs from it in the last bit of some
 * values but not in eval's ten printed digits); slope_deg is eval's. */
#ifndef SIDEWIND_QUANTITIES_H
#define SIDEWIND_QUANTITIES_H

#include <math.h>
#include <string.h>

#include "design.h"
#include "parts.h"
#include "steady.h"

/* The library's constants (the same values as its internal SW_PI, SW_G,
 * SW_DEG, so that the same expression gives the same bits). */
#define SW_Q_PI 3.14159265358979323846
#define SW_Q_G 9.80665 /* standard gravity, m/s^2 */
#define SW_Q_DEG (SW_Q_PI / 180.0)

#ifdef __cplusplus
extern "C" {
#endif

/* The least of the parts' buildability margins (sw_parts_margins, mm or
 * deg: >= 0 when every rule holds), NaN for an invalid design. */
static inline double sw_q_buildability_margin(const sw_design *d)
{
    sw_parts_margin m[SW_PARTS_MAX_MARGINS];
    size_t n = 0;
    if (sw_parts_margins(d, m, SW_PARTS_MAX_MARGINS, &n, NULL) != 0) return NAN;
    double least = INFINITY;
    for (size_t i = 0; i < n && i < SW_PARTS_MAX_MARGINS; i++)
        if (!(m[i].value >= least)) least = m[i].value; /* NaN wins: a rule that cannot be computed fails */
    return least;
}

enum { SW_QK_DESIGN = 0, SW_QK_DERIVED, SW_QK_RESULT };
enum { SW_QF_NUM = 0, SW_QF_BOOL, SW_QF_INT };

/* ---- derived quantities: known before any solve ---- */
#define SW_QROW_AMPLITUDE(X) X(AMPLITUDE, "amplitude_mm", SW_QK_DERIVED, SW_QF_NUM, 1, 10, v->amplitude * 1e3, 1, \
    "wave amplitude A = L cos(alpha) / (2 pi n), mm")
#define SW_QROW_AXIAL_LENGTH(X) X(AXIAL_LENGTH, "axial_length_mm", SW_QK_DERIVED, SW_QF_NUM, 1, 300, \
    v->axial_length * 1e3, 1, "length along the body axis X = L sin(alpha), mm")
#define SW_QROW_WAVELENGTH(X) X(WAVELENGTH, "wavelength_mm", SW_QK_DERIVED, SW_QF_NUM, 1, 150, v->wavelength * 1e3, 1, \
    "axial wavelength X / n, mm")
#define SW_QROW_WAVE_SPEED_BOUND(X) X(WAVE_SPEED_BOUND, "wave_speed_bound_mm_s", SW_QK_DERIVED, SW_QF_NUM, 1, 100, \
    v->wave_speed_bound * 1e3, 1, "wave bound L omega cos(theta) cos(alpha) / (2 pi n), mm/s")
#define SW_QROW_BACKBONE_LENGTH(X) X(BACKBONE_LENGTH, "backbone_length_mm", SW_QK_DERIVED, SW_QF_NUM, 1, 300, \
    v->backbone_length * 1e3, 1, "arc length of the planar backbone, mm")
#define SW_QROW_HELIX_DIAMETER(X) X(HELIX_DIAMETER, "helix_diameter_mm", SW_QK_DERIVED, SW_QF_NUM, 1, 30, \
    v->helix_diameter * 1e3, 1, "helix diameter 2A, mm")
#define SW_QROW_INNER_DIAMETER(X) X(INNER_DIAMETER, "inner_diameter_mm", SW_QK_DERIVED, SW_QF_NUM, 1, 30, \
    v->inner_diameter * 1e3, 1, "shell inner diameter, mm")
#define SW_QROW_HELIX_ENVELOPE(X) X(HELIX_ENVELOPE, "helix_envelope_mm", SW_QK_DERIVED, SW_QF_NUM, 1, 30, \
    v->helix_envelope * 1e3, 1, "helix diameter + rod diameter, mm")
#define SW_QROW_HELIX_CLEARANCE(X) X(HELIX_CLEARANCE, "helix_clearance_mm", SW_QK_DERIVED, SW_QF_NUM, 1, 1, \
    (v->inner_diameter - v->helix_envelope) * 1e3, 1, \
    "shell inner diameter - helix envelope (>= 0: the helix fits), mm")
#define SW_QROW_MIN_BEND_RADIUS(X) X(MIN_BEND_RADIUS, "min_bend_radius_mm", SW_QK_DERIVED, SW_QF_NUM, 1, 40, \
    v->min_bend_radius * 1e3, 1, "smallest bend radius of the backbone, mm")
#define SW_QROW_BEND_RADIUS_MARGIN(X) X(BEND_RADIUS_MARGIN, "bend_radius_margin_mm", SW_QK_DERIVED, SW_QF_NUM, 1, 10, \
    (v->min_bend_radius - 0.5 * d->shell_diameter) * 1e3, 1, \
    "smallest bend radius - shell radius (> 0: the tube does not fold), mm")
#define SW_QROW_MAX_CURVATURE(X) X(MAX_CURVATURE, "max_curvature_per_m", SW_QK_DERIVED, SW_QF_NUM, 1, 20, \
    v->max_curvature, 1, "largest backbone curvature, 1/m")
#define SW_QROW_SHELL_COUNT(X) X(SHELL_COUNT, "shell_count", SW_QK_DERIVED, SW_QF_INT, 1, 20, (double)v->shell_count, 1, \
    "shells strung along the backbone")
#define SW_QROW_SLOPE_IN_HOLE_SET(X) X(SLOPE_IN_HOLE_SET, "slope_in_hole_set", SW_QK_DERIVED, SW_QF_BOOL, 1, 1, \
    (double)v->slope_in_hole_set, 1, "1 if the slope is one of the anchor's holes, else 0")
#define SW_QROW_BUILDABILITY_MARGIN(X) X(BUILDABILITY_MARGIN, "buildability_margin", SW_QK_DERIVED, SW_QF_NUM, 1, 1, \
    sw_q_buildability_margin(d), 1, \
    "the least buildability margin of the parts (>= 0: they can be built; sw_parts_margins), mm or deg")

/* ---- steady-state results, on one terrain ---- */
#define SW_QROW_SPEED(X) X(SPEED, "speed_mm_s", SW_QK_RESULT, SW_QF_NUM, 1, 10, r->speed * 1e3, 1, "steady speed, mm/s")
#define SW_QROW_BODY_LENGTHS_PER_CYCLE(X) X(BODY_LENGTHS_PER_CYCLE, "body_lengths_per_cycle", SW_QK_RESULT, SW_QF_NUM, 1, \
    0.02, r->body_lengths_per_cycle, 1, "speed / motor rps / axial length")
#define SW_QROW_LATERAL_SPEED(X) X(LATERAL_SPEED, "lateral_speed_mm_s", SW_QK_RESULT, SW_QF_NUM, 1, 10, r->vy * 1e3, 1, \
    "lateral speed v_y, mm/s")
#define SW_QROW_AXIAL_SPEED(X) X(AXIAL_SPEED, "axial_speed_mm_s", SW_QK_RESULT, SW_QF_NUM, 1, 10, r->vx * 1e3, 1, \
    "axial speed v_x, mm/s")
#define SW_QROW_HEADING(X) X(HEADING, "heading_deg", SW_QK_RESULT, SW_QF_NUM, 1, 90, r->heading / SW_Q_DEG, 1, \
    "heading atan2(v_y, v_x), deg")
#define SW_QROW_RIDE_HEIGHT(X) X(RIDE_HEIGHT, "ride_height_mm", SW_QK_RESULT, SW_QF_NUM, 1, 10, r->ride_height * 1e3, 1, \
    "ride height of the body axis, mm")
#define SW_QROW_SINKAGE(X) X(SINKAGE, "sinkage_mm", SW_QK_RESULT, SW_QF_NUM, 1, 10, r->sinkage * 1e3, 1, \
    "depth of the shells' lowest point, mm")
#define SW_QROW_FOOT_DEPTH(X) X(FOOT_DEPTH, "foot_depth_mm", SW_QK_RESULT, SW_QF_NUM, 1, 10, r->foot_depth * 1e3, \
    d->foot_width > 0, "depth of the feet's lower edge (no feet: not applicable), mm")
#define SW_QROW_POWER(X) X(POWER, "power_W", SW_QK_RESULT, SW_QF_NUM, 1, 0.1, r->power, 1, \
    "mechanical power into the sand, W")
#define SW_QROW_TORQUE(X) X(TORQUE, "torque_Nm", SW_QK_RESULT, SW_QF_NUM, 1, 0.01, r->torque, 1, \
    "motor torque P / omega, N m")
#define SW_QROW_COST_OF_TRANSPORT(X) X(COST_OF_TRANSPORT, "cost_of_transport", SW_QK_RESULT, SW_QF_NUM, 1, 10, \
    r->cost_of_transport, 1, "P / (m g speed); infinite when stuck")
#define SW_QROW_TORQUE_MARGIN(X) X(TORQUE_MARGIN, "torque_margin_Nm", SW_QK_RESULT, SW_QF_NUM, 1, 0.01, r->torque_margin, \
    d->stall_torque > 0 && d->no_load_rps > 0, \
    "motor torque line minus the torque needed (no line: not applicable), N m")
#define SW_QROW_ROLL_MOMENT(X) X(ROLL_MOMENT, "roll_moment_Nm", SW_QK_RESULT, SW_QF_NUM, 1, 0.01, r->roll_moment, \
    !isnan(x), "cycle-averaged roll moment of the sand about the body axis, N m")
#define SW_QROW_ROLL_MOMENT_MGR(X) X(ROLL_MOMENT_MGR, "roll_moment_mgR", SW_QK_RESULT, SW_QF_NUM, 1, 0.1, \
    r->roll_moment / (d->mass * SW_Q_G * 0.5 * d->shell_diameter), !isnan(x), "roll moment in m g R (R: shell radius)")
#define SW_QROW_YAW_MOMENT(X) X(YAW_MOMENT, "yaw_moment_Nm", SW_QK_RESULT, SW_QF_NUM, 1, 0.01, r->yaw_moment, !isnan(x), \
    "cycle-averaged yaw moment about the vertical through the centre, N m")
#define SW_QROW_YAW_MOMENT_MGR(X) X(YAW_MOMENT_MGR, "yaw_moment_mgR", SW_QK_RESULT, SW_QF_NUM, 1, 0.1, \
    r->yaw_moment / (d->mass * SW_Q_G * 0.5 * d->shell_diameter), !isnan(x), "yaw moment in m g R (R: shell radius)")
#define SW_QROW_WAVE_BOUND_MARGIN(X) X(WAVE_BOUND_MARGIN, "wave_bound_margin_mm_s", SW_QK_RESULT, SW_QF_NUM, 1, 10, \
    (r->wave_bound - r->speed) * 1e3, 1, "wave bound minus speed (>= 0: within the bound), mm/s")
#define SW_QROW_STICK_MARGIN(X) X(STICK_MARGIN, "stick_margin_mg", SW_QK_RESULT, SW_QF_NUM, 1, 0.1, \
    r->stick_margin / (d->mass * SW_Q_G), 1, "net force resisting a start, m g (> 0: stuck)")
/* results the optimizer does not bound */
#define SW_QROW_WAVE_BOUND(X) X(WAVE_BOUND, "wave_bound_mm_s", SW_QK_RESULT, SW_QF_NUM, 0, 10, r->wave_bound * 1e3, 1, \
    "wave bound A omega cos(theta) of the steady state, mm/s")
#define SW_QROW_EXCEEDS_WAVE_BOUND(X) X(EXCEEDS_WAVE_BOUND, "exceeds_wave_bound", SW_QK_RESULT, SW_QF_BOOL, 0, 1, \
    (double)r->exceeds_wave_bound, 1, "1 if the speed exceeds the wave bound, else 0")
#define SW_QROW_STUCK(X) X(STUCK, "stuck", SW_QK_RESULT, SW_QF_BOOL, 0, 1, (double)r->stuck, 1, \
    "1 if the robot cannot start (speed 0), else 0")
#define SW_QROW_CONVERGED(X) X(CONVERGED, "converged", SW_QK_RESULT, SW_QF_BOOL, 0, 1, (double)r->converged, 1, \
    "1 if the solver found a steady state, else 0")
#define SW_QROW_ITERATIONS(X) X(ITERATIONS, "iterations", SW_QK_RESULT, SW_QF_INT, 0, 1, (double)r->iterations, 1, \
    "solver iterations")
#define SW_QROW_EVALUATIONS(X) X(EVALUATIONS, "evaluations", SW_QK_RESULT, SW_QF_INT, 0, 1, (double)r->evaluations, 1, \
    "force evaluations of the solver")
#define SW_QROW_RESIDUAL(X) X(RESIDUAL, "residual_N", SW_QK_RESULT, SW_QF_NUM, 0, 1, r->residual, 1, \
    "force residual of the steady state, N")

/* ---- the design's own values, as eval prints them ---- */
#define SW_QROW_SLOPE(X) X(SLOPE, "slope_deg", SW_QK_DESIGN, SW_QF_NUM, 0, 1, d->slope * 180.0 / SW_Q_PI, 1, \
    "slope theta of the hole in use, deg")
#define SW_QROW_MOTOR_RPS(X) X(MOTOR_RPS, "motor_rps", SW_QK_DESIGN, SW_QF_NUM, 0, 1, d->motor_rps, 1, \
    "motor speed, rev/s")
#define SW_QROW_MASS(X) X(MASS, "mass_g", SW_QK_DESIGN, SW_QF_NUM, 0, 1, d->mass * 1e3, 1, "mass of the robot, g")

/* The whole table; the rows with bound 1 in the optimizer's order. */
#define SW_QUANTITIES(X)                                                                                       \
    SW_QROW_AMPLITUDE(X) SW_QROW_AXIAL_LENGTH(X) SW_QROW_WAVELENGTH(X) SW_QROW_WAVE_SPEED_BOUND(X)             \
    SW_QROW_BACKBONE_LENGTH(X) SW_QROW_HELIX_DIAMETER(X) SW_QROW_INNER_DIAMETER(X) SW_QROW_HELIX_ENVELOPE(X)   \
    SW_QROW_HELIX_CLEARANCE(X) SW_QROW_MIN_BEND_RADIUS(X) SW_QROW_BEND_RADIUS_MARGIN(X)                        \
    SW_QROW_MAX_CURVATURE(X) SW_QROW_SHELL_COUNT(X) SW_QROW_SLOPE_IN_HOLE_SET(X) SW_QROW_BUILDABILITY_MARGIN(X) \
    SW_QROW_SPEED(X) SW_QROW_BODY_LENGTHS_PER_CYCLE(X) SW_QROW_LATERAL_SPEED(X) SW_QROW_AXIAL_SPEED(X)         \
    SW_QROW_HEADING(X) SW_QROW_RIDE_HEIGHT(X) SW_QROW_SINKAGE(X) SW_QROW_FOOT_DEPTH(X) SW_QROW_POWER(X)        \
    SW_QROW_TORQUE(X) SW_QROW_COST_OF_TRANSPORT(X) SW_QROW_TORQUE_MARGIN(X) SW_QROW_ROLL_MOMENT(X)             \
    SW_QROW_ROLL_MOMENT_MGR(X) SW_QROW_YAW_MOMENT(X) SW_QROW_YAW_MOMENT_MGR(X) SW_QROW_WAVE_BOUND_MARGIN(X)    \
    SW_QROW_STICK_MARGIN(X) SW_QROW_WAVE_BOUND(X) SW_QROW_EXCEEDS_WAVE_BOUND(X) SW_QROW_STUCK(X)               \
    SW_QROW_CONVERGED(X) SW_QROW_ITERATIONS(X) SW_QROW_EVALUATIONS(X) SW_QROW_RESIDUAL(X) SW_QROW_SLOPE(X)     \
    SW_QROW_MOTOR_RPS(X) SW_QROW_MASS(X)

/* Picking one column of a row. */
#define SW_Q_NAME_OF(id, name, kind, format, bound, typical, value, applies, help) name

typedef enum {
#define SW_Q_ENUM_(id, name, kind, format, bound, typical, value, applies, help) SW_Q_##id,
    SW_QUANTITIES(SW_Q_ENUM_)
#undef SW_Q_ENUM_
    SW_Q_COUNT
} sw_qid;

typedef struct sw_quantity {
    const char *name;
    int kind, format, bound;
    double typical;
    const char *help;
} sw_quantity;

/* Row q of the table (q < SW_Q_COUNT). */
static inline const sw_quantity *sw_quantity_row(sw_qid q)
{
    static const sw_quantity rows[SW_Q_COUNT] = {
#define SW_Q_ROW_(id, name, kind, format, bound, typical, value, applies, help) {name, kind, format, bound, typical, help},
        SW_QUANTITIES(SW_Q_ROW_)
#undef SW_Q_ROW_
    };
    return &rows[q];
}

static inline const char *sw_quantity_name(sw_qid q) { return sw_quantity_row(q)->name; }

/* The id of a name, or -1. */
static inline int sw_quantity_find(const char *name)
{
    for (int q = 0; q < SW_Q_COUNT; q++)
        if (!strcmp(sw_quantity_row((sw_qid)q)->name, name)) return q;
    return -1;
}

/* The value of q: d always, v for SW_QK_DERIVED, r for SW_QK_RESULT (the
 * others may be NULL).  The value even where it does not apply. */
static inline double sw_quantity_value(sw_qid q, const sw_design *d, const sw_derived *v, const sw_steady_result *r)
{
    (void)d, (void)v, (void)r;
    switch (q) {
#define SW_Q_CASE_(id, name, kind, format, bound, typical, value, applies, help) \
    case SW_Q_##id: return (value);
        SW_QUANTITIES(SW_Q_CASE_)
#undef SW_Q_CASE_
    default: return NAN;
    }
}

/* Whether q applies to design d (with steady state r for results); x is
 * its value. */
static inline int sw_quantity_applies(sw_qid q, const sw_design *d, const sw_steady_result *r, double x)
{
    (void)d, (void)r, (void)x;
    switch (q) {
#define SW_Q_CASE_(id, name, kind, format, bound, typical, value, applies, help) \
    case SW_Q_##id: return (applies);
        SW_QUANTITIES(SW_Q_CASE_)
#undef SW_Q_CASE_
    default: return 0;
    }
}

#ifdef __cplusplus
}
#endif
#endif
