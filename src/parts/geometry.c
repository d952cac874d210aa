/* The derived part geometry of a design (sw_parts_geometry, the sizes the
 * parts are built to) and the checks that refuse a design the parts cannot
 * be printed from, each with its reason.  The shells' joint and the
 * anchors' hood are the model's formulas (model/hood.h: the force model
 * uses the same anchor ring); the checks between them, and the rod, the
 * motor mount and the journal bearing, are here.  A file of its own: the
 * numbers every part is built from, before any mesh (build.c). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parts/internal.h"
#include "sidewind/design.h"

/* One buildability rule (sw_parts_margins): its margin is recorded; when
 * it fails (value < 0, or <= 0 for a strict rule; NaN fails), the first
 * failure's message is set, with the margin's name, and returned unless
 * the derivation keeps going to record every margin (p->keep_going). */
static int rule(pgeo *p, const char *name, const char *unit, double value, int strict, const char *fmt, ...)
    SW_PRINTF(6, 7);

static int rule(pgeo *p, const char *name, const char *unit, double value, int strict, const char *fmt, ...)
{
    if (p->nmg < SW_PARTS_MAX_MARGINS) {
        sw_parts_margin *m = &p->mg[p->nmg++];
        m->name = name;
        m->unit = unit;
        m->value = value;
        m->strict = strict;
    }
    int holds = strict ? value > 0 : value >= 0;
    if (holds) return SW_OK;
    if (!p->fail_st) {
        char buf[900];
        va_list ap;
        va_start(ap, fmt);
        vsnprintf(buf, sizeof buf, fmt, ap);
        va_end(ap);
        /* the margin, and the study constraint that holds it (the quantity
         * of src/optimize/quantity.c; optimize enforces it implicitly) */
        p->fail_st = sw__seterr(SW_ERR_RANGE, "%s [margin %s = %.4g %s; a study holds it with the constraint "
                                "margin.%s%s%s: {min: %s}]", buf, name, value, unit, name, unit[0] ? "_" : "", unit,
                                strict ? "1e-9" : "0");
    }
    return p->keep_going ? SW_OK : SW_ERR_RANGE;
}

/* The shell: the lug layers and the ring around the joint of
 * model/hood.h, and the web across the ring. */
static int geo_shell(pgeo *p, const sw_design *d, const sw_derived *dv)
{
    sw_part_geometry *g = &p->g;
    p->r_split = 0.5 * (p->h.R + p->h.Ri);
    double wall = p->h.wall, layer = 0.5 * (wall - p->h.c);
    g->shell_count = dv->shell_count;
    g->pitch_mm = p->h.pitch;
    g->outer_radius_mm = p->h.R;
    g->inner_radius_mm = p->h.Ri;
    g->layer_split_mm = p->r_split;
    g->lug_layer_mm = layer;
    g->lug_radius_mm = p->h.r_l;
    g->pin_hole_mm = 2 * p->h.hole_r;
    g->shell_print_length_mm = p->h.pitch + 2 * p->h.r_l;
    int st;
    if ((st = rule(p, "shell.clearance", "mm", p->h.c, 1,
                   "shell.clearance_mm = 0: the pinned lugs of neighbouring shells need a clearance to turn")))
        return st;
    if ((st = rule(p, "shell.lug_layer", "mm", layer - 0.6, 0,
                   "the lug layers are %.2f mm thick ((shell.wall_mm %.2f - shell.clearance_mm %.2f) / 2); "
                   "they need 0.6 mm at least: thicken the wall",
                   layer, wall, p->h.c)))
        return st;
    double b_side = p->h.side;
    double q_s = p->h.q_s;
    if ((st = rule(p, "shell.lug_room", "mm", q_s - p->h.q_h, 0,
                   "shell.side_length_mm = %.2f leaves no room for the pin lugs: with the %.2f mm pitch the ring "
                   "may be at most %.2f mm long at its sides (lug radius %.2f mm + clearance %.2f mm each end)",
                   b_side, p->h.pitch, p->h.pitch - 2 * p->h.q_h, p->h.r_l, p->h.c)))
        return st;
    g->gap_hinge_mm = 2 * p->h.q_h;
    g->gap_side_mm = 2 * q_s;
    g->ring_hinge_mm = p->h.pitch - 2 * p->h.q_h;
    g->ring_side_mm = b_side;
    /* web: inside the ring band everywhere, with 0.1 mm to spare */
    p->t_w = d->web_thickness * MMPM;
    p->r_web = p->h.Ri + 0.25 * wall;
    g->web_mm = p->t_w;
    g->web_radius_mm = p->r_web;
    double band_at_web = p->h.pitch - 2 * sw__hood_qf(&p->h, p->r_web);
    if ((st = rule(p, "shell.web_fit", "mm", band_at_web - (p->t_w + 0.1), 0,
                   "shell.web_mm = %.2f does not fit the ring: the ring is %.2f mm long where the web meets it "
                   "(%.2f mm from the axis); lengthen shell.side_length_mm or thin the web",
                   p->t_w, band_at_web, p->r_web)))
        return st;
    /* the web printed at least two nozzle lines thick: thinner, it does not
     * print, and a web of 1e-300 mm made CGAL's Booleans spin for minutes
     * (issue 19, finding 4) */
    double noz = d->nozzle * MMPM;
    return rule(p, "shell.web_print", "mm", p->t_w - 2 * noz, 0,
                "shell.web_mm = %.3g is thinner than two lines of the %.2f mm nozzle (%.2f mm): thicken the web",
                p->t_w, noz, 2 * noz);
}

/* The rod: the slot in the web it turns in, and the helix tube itself. */
static int geo_rod(pgeo *p, const sw_design *d, const sw_derived *dv)
{
    sw_part_geometry *g = &p->g;
    p->A = dv->amplitude * MMPM;
    p->r = 0.5 * d->rod_diameter * MMPM;
    p->alpha = d->helix_angle;
    p->L = d->rod_length * MMPM;
    p->coils = d->coils;
    p->k = 2 * SW_PI * p->coils / p->L;
    p->X = p->L * sin(p->alpha);
    p->slot_long = 2 * p->A + 2 * p->r + p->h.c;
    p->slot_narrow = 2 * p->r + p->h.c;
    g->slot_long_mm = p->slot_long;
    g->slot_narrow_mm = p->slot_narrow;
    g->helix_radius_mm = p->A;
    g->rod_radius_mm = p->r;
    g->helix_axial_mm = p->X;
    g->rod_sweep_radius_mm = p->A + p->r;
    double web_edge = p->h.Ri - 0.5, corner = hypot(0.5 * p->slot_long, 0.5 * p->slot_narrow);
    int st;
    if ((st = rule(p, "rod.web_slot", "mm", web_edge - corner, 0,
                   "the rod (%.2f mm) is thicker than the web allows: the slot %.2f x %.2f mm (helix diameter "
                   "%.2f + rod + clearance by rod + clearance) reaches %.2f mm from the axis at its corners, the "
                   "web only %.2f mm (shell inner radius %.2f mm less a 0.5 mm rim)",
                   2 * p->r, p->slot_long, p->slot_narrow, 2 * p->A, corner, web_edge, p->h.Ri)))
        return st;
    /* the helix tube itself: no folding, turns apart */
    double kap = p->k * cos(p->alpha), turn = p->X / p->coils * cos(p->alpha);
    /* r kap <= 0.8 as a length: the helix's bend radius less r / 0.8 */
    if ((st = rule(p, "rod.helix_bend", "mm", 1 / kap - p->r / 0.8, 0,
                   "the rod (%.2f mm) is too thick for its helix: the helix bends with a %.2f mm radius", 2 * p->r,
                   1 / kap)))
        return st;
    return rule(p, "rod.turn_gap", "mm", turn - (2 * p->r + p->h.c), 0,
                "the helix's turns are %.2f mm apart across the rod, less than the rod (%.2f mm) + clearance", turn,
                2 * p->r);
}

/* Bending (SPEC §2): chords of the pitch along the backbone at its largest
 * curvature turn by 2 asin(pitch kappa / 2); the rings' faces (SAT in the
 * joint plane) and the lug layers limit it. */
static int geo_bend(pgeo *p, const sw_derived *dv)
{
    sw_part_geometry *g = &p->g;
    double kmax = dv->max_curvature / MMPM;
    g->max_curvature_per_mm = kmax;
    double need = 2 * asin(fmin(1.0, 0.5 * p->h.pitch * kmax));
    sw__jpoly a, b;
    sw__hood_ring_section(&p->h, 0, &a);
    sw__hood_ring_section(&p->h, 1, &b);
    double faces = sw__hood_bend_limit(&a, &b);
    double rho2 = p->h.r_l * p->h.r_l + p->h.q_h * p->h.q_h;
    double layers = asin(fmin(1.0, 2 * p->r_split * p->h.c / rho2));
    double allowed = fmin(faces, layers);
    g->bend_needed_deg = need * RAD2DEG;
    g->bend_faces_deg = faces * RAD2DEG;
    g->bend_layers_deg = layers * RAD2DEG;
    g->bend_allowed_deg = allowed * RAD2DEG;
    int st;
    if ((st = rule(p, "shell.bend", "deg", g->bend_allowed_deg - g->bend_needed_deg, 0,
                   "the shells cannot bend as far as the wave needs: %.2f deg between neighbours at the "
                   "backbone's tightest bend (radius %.1f mm over the %.1f mm pitch), the chain allows %.2f deg "
                   "(rings touch at %.2f deg, lug layers at %.2f deg); shorten shell.length_mm or "
                   "shell.side_length_mm, or raise shell.clearance_mm",
                   g->bend_needed_deg, 1 / kmax, p->h.pitch, g->bend_allowed_deg, g->bend_faces_deg,
                   g->bend_layers_deg)))
        return st;
    /* the inner lug layer turns inwards as the chain bends: keep it off the rod */
    double rin = sqrt(fmax(0.0, p->h.Ri * p->h.Ri - rho2 * sin(allowed)));
    return rule(p, "shell.lug_swing", "mm", rin - (p->A + p->r + 0.5 * p->h.c), 0,
                "the inner pin lugs swing to %.2f mm from the axis as the chain bends, into the spinning "
                "helix (%.2f mm): thicken the shell wall or narrow the helix",
                rin, p->A + p->r);
}

/* The rod's ends: the spoke to the axis, the hub with the motor shaft's
 * socket, the journal. */
static int geo_rod_ends(pgeo *p, const sw_design *d)
{
    sw_part_geometry *g = &p->g;
    p->r_sp = 0.8 * p->r;
    g->spoke_diameter_mm = 2 * p->r_sp;
    p->hub_r = 0.5 * d->hub_diameter * MMPM;
    g->hub_diameter_mm = 2 * p->hub_r;
    p->hex = d->coupling == 2.0;
    int st;
    if ((st = rule(p, "motor.coupling", "", d->coupling == 1.0 || d->coupling == 2.0 ? 1.0 : -1.0, 0,
                   "motor.coupling = %g: give 1 (D-flat) or 2 (hex)", d->coupling)))
        return st;
    double shaft = d->shaft_diameter * MMPM;
    p->sock_r = 0.5 * (shaft + p->h.c);
    double sock_outer = p->sock_r;
    if (p->hex) {
        p->sock_flat = 0;
        sock_outer = p->sock_r / cos(SW_PI / 6);
    } else {
        double f = d->shaft_flat * MMPM;
        /* 0.5 shaft <= f < shaft: the distance to the nearer end (the upper one strict) */
        double lo = f - 0.5 * shaft, hi = shaft - f;
        if ((st = rule(p, "motor.shaft_flat", "mm", hi <= 0 ? hi : fmin(lo, hi), hi <= 0 || lo >= hi,
                       "motor.shaft_flat_mm = %.2f: a D-flat shaft of %.2f mm measures between %.2f and %.2f "
                       "mm across its flat",
                       f, shaft, 0.5 * shaft, shaft)))
            return st;
        p->sock_flat = f - 0.5 * shaft + 0.5 * p->h.c;
    }
    g->socket_across_mm = 2 * p->sock_r;
    g->socket_flat_mm = p->sock_flat;
    if ((st = rule(p, "rod.hub_socket", "mm", p->hub_r - (sock_outer + 1.0), 0,
                   "rod.hub_diameter_mm = %.2f leaves less than 1 mm around the %.2f mm shaft socket", 2 * p->hub_r,
                   2 * sock_outer)))
        return st;
    if ((st = rule(p, "rod.hub_spoke", "mm", p->hub_r - (p->r_sp + 0.3), 1,
                   "rod.hub_diameter_mm = %.2f: the hub must be thicker than the rod's spoke (%.2f mm)", 2 * p->hub_r,
                   2 * p->r_sp)))
        return st;
    p->journal_len = d->journal_length * MMPM;
    g->journal_length_mm = p->journal_len;
    return SW_OK;
}

/* The anchors' ring over the pin hood (model/hood.h, with the checks
 * between its steps), the bore the hub turns in, the feet below it. */
static int geo_anchor(pgeo *p, const sw_design *d)
{
    sw_part_geometry *g = &p->g;
    g->end_tilt_deg = p->h.tilt * RAD2DEG;
    p->t_p = d->foot_thickness * MMPM;
    p->has_foot = d->foot_width > 0;
    p->foot_w = d->foot_width * MMPM;
    p->foot_b = d->foot_below_axis * MMPM;
    int st;
    if ((st = rule(p, "anchor.plate", "mm", p->h.La - (p->t_p + 1.0), 0,
                   "anchor.length_mm = %.2f: the anchor ring must be longer than its rear plate "
                   "(anchor.foot_thickness_mm %.2f) by 1 mm at least",
                   p->h.La, p->t_p)))
        return st;
    /* the rear plate and the feet printed at least two nozzle lines thick
     * and wide: a foot of 1e-300 mm reached CGAL, whose check then found
     * the anchor self-intersecting (issue 19, finding 3) */
    double noz = d->nozzle * MMPM, thin = fmin(p->t_p, p->has_foot ? p->foot_w : INFINITY);
    if ((st = rule(p, "anchor.plate_print", "mm", thin - 2 * noz, 0,
                   "the anchors' rear plate and feet (anchor.foot_thickness_mm %.3g, anchor.foot_width_mm %.3g) "
                   "are thinner than two lines of the %.2f mm nozzle (%.2f mm)",
                   p->t_p, p->has_foot ? p->foot_w : 0.0, noz, 2 * noz)))
        return st;
    /* the anchor's face stands back from the first row of pins as far as the
     * end shells' tilt needs (SAT in the joint plane), 2 deg to spare */
    sw__hood_face(&p->h);
    double eb = p->h.face_bend;
    if ((st = rule(p, "anchor.end_tilt", "deg", (eb - (p->h.tilt + 2 * SW_DEG)) * RAD2DEG, 0,
                   "the end shells tilt up to %.1f deg against the anchors (90 deg - rod.helix_angle_deg), more "
                   "than an anchor joint allows (%.1f deg): raise rod.helix_angle_deg",
                   p->h.tilt * RAD2DEG, eb * RAD2DEG)))
        return st;
    p->z_pl0 = p->h.La + p->h.q_a;
    double span = p->h.span;
    if ((st = rule(p, "anchor.hole_span", "deg", (SW_PI - 4 * p->h.hood_margin - span) * RAD2DEG, 0,
                   "anchor.slope_holes_deg spans %.1f deg: the upper and lower pin holes' lugs would overlap "
                   "(at most %.1f deg)",
                   span * RAD2DEG, (SW_PI - 4 * p->h.hood_margin) * RAD2DEG)))
        return st;
    sw__hood_size(&p->h);
    if ((st = rule(p, "anchor.hub_bore", "mm", p->h.Ri_a - (p->hub_r + p->h.c), 0,
                   "rod.hub_diameter_mm = %.2f does not turn inside the anchor's bore (%.2f mm)", 2 * p->hub_r,
                   2 * p->h.Ri_a)))
        return st;
    if ((st = rule(p, "anchor.feet_lowest", "mm", p->has_foot ? (p->foot_b - 0.2) - p->h.R_a : INFINITY, 0,
                   "the anchors' ring (%.2f mm radius, over the pin hood) reaches below their feet "
                   "(anchor.foot_below_axis_mm = %.2f): the feet must be the anchors' lowest part",
                   p->h.R_a, p->foot_b)))
        return st;
    g->anchor_radius_mm = p->h.R_a;
    g->anchor_bore_mm = p->h.Ri_a;
    g->hood_inner_mm = p->h.R_hin;
    g->anchor_length_mm = p->h.La;
    g->anchor_pin_line_mm = p->z_pl0;
    g->anchor_face_gap_mm = p->h.q_a;
    g->hole_row_step_mm = p->h.row_step;
    g->hole_rows = p->h.rows;
    for (int i = 0; i < p->h.nholes; i++) g->hole_row[i] = p->h.row[i];
    g->end_bend_allowed_deg = sw__hood_end_bend(&p->h, p->h.q_a) * RAD2DEG;
    g->anchor_pin_length_mm = p->h.R_a - p->h.Ri;
    g->plate_mm = p->t_p;
    return SW_OK;
}

/* The head anchor: the motor's recess, shaft hole and screws. */
static int geo_head(pgeo *p, const sw_design *d)
{
    sw_part_geometry *g = &p->g;
    double shaft = d->shaft_diameter * MMPM;
    p->motor_r = 0.5 * (d->motor_diameter * MMPM + p->h.c);
    p->recess = fmin(1.5, 0.3 * p->t_p);
    g->motor_recess_mm = p->recess;
    double boss = d->boss_diameter * MMPM;
    p->shaft_hole_r = 0.5 * (fmax(boss, shaft) + 2 * p->h.c);
    g->shaft_hole_mm = 2 * p->shaft_hole_r;
    p->screws = (int)d->screw_count;
    int st;
    if ((st = rule(p, "motor.screw_count", "", d->screw_count == floor(d->screw_count) && p->screws >= 0 ? 1.0 : -1.0,
                   0, "motor.screw_count = %g: give a whole number", d->screw_count)))
        return st;
    p->screw_r = 0.5 * (d->screw_diameter * MMPM + p->h.c);
    p->screw_circle_r = 0.5 * d->screw_circle * MMPM;
    if ((st = rule(p, "head.motor_fit", "mm", p->h.R_a - (p->motor_r + 1.0), 0,
                   "motor.body_diameter_mm = %.2f does not fit the head anchor (%.2f mm across)",
                   d->motor_diameter * MMPM, 2 * p->h.R_a)))
        return st;
    if ((st = rule(p, "head.shaft_hole", "mm", p->h.Ri_a - (p->shaft_hole_r + 0.5), 0,
                   "the motor's shaft hole (%.2f mm) does not fit the anchor's bore", 2 * p->shaft_hole_r)))
        return st;
    int sc = p->screws > 0; /* without screws their rules hold */
    if ((st = rule(p, "head.screw_shaft", "mm",
                   sc ? (p->screw_circle_r - p->screw_r) - (p->shaft_hole_r + 0.8) : INFINITY, 0,
                   "motor.screw_circle_mm = %.2f: the screw holes (%.2f mm) run into the shaft hole (%.2f mm)",
                   2 * p->screw_circle_r, 2 * p->screw_r, 2 * p->shaft_hole_r)))
        return st;
    if ((st = rule(p, "head.screw_edge", "mm", sc ? p->h.R_a - (p->screw_circle_r + p->screw_r + 0.8) : INFINITY, 0,
                   "motor.screw_circle_mm = %.2f: the screw holes leave the head anchor", 2 * p->screw_circle_r)))
        return st;
    return rule(p, "head.screw_spacing", "mm",
                sc && p->screws > 1 ? 2 * p->screw_circle_r * sin(SW_PI / p->screws) - (2 * p->screw_r + 0.8)
                                    : INFINITY,
                0, "motor.screw_count = %d: the screw holes overlap on the %.2f mm circle", p->screws,
                2 * p->screw_circle_r);
}

/* The hub in the head anchor's chamber and the tail anchor's journal
 * bearing, between the plates and the first row of pins. */
static int geo_hub_journal(pgeo *p, const sw_design *d)
{
    sw_part_geometry *g = &p->g;
    /* the hub fills the head anchor's chamber: from the plate (+ clearance)
     * to the first row of pins, where the helix starts */
    double hub0 = p->t_p + p->h.c;
    p->hub_len = p->z_pl0 - hub0;
    double engage = p->recess + d->shaft_length * MMPM - hub0;
    int st;
    if ((st = rule(p, "rod.shaft_engage", "mm", engage - 3.0, 0,
                   "motor.shaft_length_mm = %.2f reaches only %.2f mm into the rod's hub (the hub starts %.2f mm "
                   "beyond the motor face); it needs 3 mm",
                   d->shaft_length * MMPM, engage, hub0 - p->recess)))
        return st;
    p->sock_depth = engage + p->h.c;
    if ((st = rule(p, "rod.shaft_through", "mm", (p->hub_len - p->r_sp - 1.0) - p->sock_depth, 0,
                   "motor.shaft_length_mm = %.2f: the shaft would run through the rod's hub (%.2f mm long)",
                   d->shaft_length * MMPM, p->hub_len)))
        return st;
    g->hub_length_mm = p->hub_len;
    g->socket_depth_mm = p->sock_depth;
    /* tail anchor: the journal slides in a bearing sleeve on the plate; it
     * takes up the difference between the chain's length and the rod's */
    p->bore_r = 0.5 * (2 * p->r + p->h.c);
    p->sleeve_r = p->bore_r + 2.0;
    g->journal_hole_mm = 2 * p->bore_r;
    double slack = fmax(2.0, (p->h.rows - 1) * p->h.row_step);
    p->sleeve_top = p->z_pl0 - p->r_sp - p->h.c - slack;
    double in_sleeve = p->journal_len - (p->r_sp + p->h.c + slack);
    if ((st = rule(p, "tail.sleeve_room", "mm", p->sleeve_top - (p->t_p + 1.0), 0,
                   "rod.journal_length_mm = %.2f: the journal would reach only %.2f mm into the tail anchor's "
                   "bearing; it needs 3 mm (lengthen the journal or anchor.length_mm)",
                   p->journal_len, in_sleeve)))
        return st;
    if ((st = rule(p, "tail.journal_engage", "mm", in_sleeve - 3.0, 0,
                   "rod.journal_length_mm = %.2f: the journal would reach only %.2f mm into the tail anchor's "
                   "bearing; it needs 3 mm (lengthen the journal or anchor.length_mm)",
                   p->journal_len, in_sleeve)))
        return st;
    return rule(p, "tail.bearing_fit", "mm", p->h.Ri_a - (p->sleeve_r + 0.5), 0,
                "the rod's journal bearing does not fit the tail anchor's bore");
}

/* The room (mm) a w x h rectangle leaves on a bx x by bed, turned about z
 * by the best of 0.25 deg steps: min of the two directions' bed - extent. */
static double rect_room(double w, double h, double bx, double by)
{
    double best = -INFINITY, c = 1, sn = 0;
    const double cd = cos(0.25 * SW_DEG), sd = sin(0.25 * SW_DEG); /* turned by recurrence: no trig in the loop */
    for (int i = 0; i <= 360; i++) {
        double room = fmin(bx - (w * c + h * sn), by - (w * sn + h * c));
        if (room > best) best = room;
        double c1 = c * cd - sn * sd;
        sn = sn * cd + c * sd, c = c1;
    }
    return best;
}

/* The half-lap's weakest section, the half disc at a lap's shoulder, at
 * torque T (N mm) about the rod's axis: von Mises of the bending T cos(alpha)
 * on the half disc's weak-axis section modulus 0.1908 r^3 and the torsion
 * T sin(alpha) on its inscribed circle's pi r^3 / 16 (docs/parts.md), MPa. */
static double joint_stress(double T, double r, double alpha)
{
    double sb = T * cos(alpha) / (0.1908 * r * r * r), tt = T * sin(alpha) / (SW_PI * r * r * r / 16);
    return sqrt(sb * sb + 3 * tt * tt);
}

/* The same for the whole rod (a full disc: pi r^3 / 4 and pi r^3 / 2). */
static double rod_stress(double T, double r, double alpha)
{
    double sb = T * cos(alpha) / (SW_PI * r * r * r / 4), tt = T * sin(alpha) / (SW_PI * r * r * r / 2);
    return sqrt(sb * sb + 3 * tt * tt);
}

/* The printer: every part against its bed (the shell standing on its
 * axis, the anchors on their plate, the rod lying), and a rod longer than
 * the bed split into the fewest segments that fit, joined by pinned
 * half-laps (docs/parts.md); the joints' margins. */
static int geo_printer(pgeo *p, const sw_design *d)
{
    p->bed[0] = d->bed_x * MMPM;
    p->bed[1] = d->bed_y * MMPM;
    p->bed[2] = d->bed_z * MMPM;
    p->nozzle = d->nozzle * MMPM;
    const double *b = p->bed;
    int st;
    double D = 2 * p->h.R, sh_h = p->h.pitch + 2 * p->h.r_l;
    if ((st = rule(p, "printer.shell_fit", "mm", fmin(fmin(b[0], b[1]) - D, b[2] - sh_h), 0,
                   "the shell (%.1f mm across, %.1f mm high) does not fit the printer's bed (%g x %g x %g mm)", D,
                   sh_h, b[0], b[1], b[2])))
        return st;
    double ax = fmax(p->h.R_a, p->has_foot ? 0.5 * p->foot_w : 0);
    double ay = p->h.R_a + fmax(p->h.R_a, p->has_foot ? p->foot_b : 0);
    double az = fmax(p->h.La, p->z_pl0 + p->h.hood_end);
    if ((st = rule(p, "printer.anchor_fit", "mm", fmin(rect_room(2 * ax, ay, b[0], b[1]), b[2] - az), 0,
                   "the anchors (%.1f x %.1f mm on their plate, %.1f mm high) do not fit the printer's bed "
                   "(%g x %g x %g mm)",
                   2 * ax, ay, az, b[0], b[1], b[2])))
        return st;
    /* the rod, lying: x from the hub's end to the journal's, 2 (A + r) across and high */
    double sa = sin(p->alpha), ca = cos(p->alpha);
    double x0 = -fmax(p->hub_len, p->r * (sa + ca)), x1 = p->X + fmax(p->journal_len, p->r * (sa + ca));
    double Lx = x1 - x0, w = 2 * fmax(p->A + p->r, p->hub_r);
    p->pin_r = 0.5 * (SW_ROD_JOINT_PIN_MM + p->h.c);
    p->lap = fmax(6 * p->r, 8 * p->pin_r);
    /* a cut reaches U along the rod each way and M across it (the helix bends
     * kappa U^2 / 2 off its tangent); a segment reaches cut_e past its joint
     * along x: the half-space cut stands 0.5 mm beyond the lap's end */
    double kap = p->k * ca;
    p->box_u = 0.5 * p->lap + 1.5 + 2 * p->r * ca / sa;
    p->box_m = p->r + 0.5 * kap * p->box_u * p->box_u + 0.3;
    p->cut_e = (0.5 * p->lap + 0.5) * sa + p->r * ca;
    int n = 1;
    double room = -INFINITY;
    for (n = 1; n <= SW_ROD_MAX_SEGMENTS; n++) {
        double len = Lx / n + (n > 1 ? 2 * p->cut_e : 0);
        room = fmin(rect_room(len, w, b[0], b[1]), b[2] - w);
        if (room >= 0) break;
    }
    if (n > SW_ROD_MAX_SEGMENTS) n = SW_ROD_MAX_SEGMENTS;
    p->nseg = n;
    sw_rod_split *sp = &p->split;
    memset(sp, 0, sizeof *sp);
    sp->segments = n;
    if ((st = rule(p, "printer.rod_fit", "mm", room, 0,
                   "the rod (%.1f mm long, %.1f mm across) does not fit the printer's bed (%g x %g x %g mm) even "
                   "in %d segments",
                   Lx, w, b[0], b[1], b[2], n)))
        return st;
    double jroom = INFINITY;
    for (int i = 1; i < n; i++) {
        p->cut_s[i] = (x0 + i * Lx / n) / sa;
        sp->joint_s_mm[i - 1] = p->cut_s[i];
        /* clear of the helix's ends (spokes) and of the next joint */
        jroom = fmin(jroom, fmin(p->cut_s[i], p->L - p->cut_s[i]) - (p->box_u + p->r_sp + p->r));
        if (i > 1) jroom = fmin(jroom, p->cut_s[i] - p->cut_s[i - 1] - 2 * p->box_u);
    }
    double turn = p->X / p->coils * ca;
    if (n > 1) jroom = fmin(jroom, turn - p->r - sqrt(2.0) * p->box_m); /* the cut's box off the next turn */
    sp->lap_length_mm = p->lap;
    sp->pin_diameter_mm = SW_ROD_JOINT_PIN_MM;
    sp->pin_hole_mm = 2 * p->pin_r;
    sp->pin_length_mm = 2 * p->r;
    /* the most the rod carries turning at the design's speed: the motor's
     * torque line there (a steady state needs no more: torque_margin_Nm),
     * the stall torque without a no-load speed; a jam at stall is not
     * covered (the whole rod would not carry a strong gear motor's stall
     * either: docs/parts.md) */
    sp->torque_assumed = !(d->stall_torque > 0);
    double line = d->no_load_rps > 0 ? d->stall_torque * fmax(0.0, 1.0 - d->motor_rps / d->no_load_rps)
                                     : d->stall_torque;
    sp->torque_Nm = sp->torque_assumed ? SW_ROD_JOINT_TORQUE_NM : line;
    double T = sp->torque_Nm * 1e3; /* N mm */
    sp->joint_capacity_Nm = SW_ROD_JOINT_STRESS_MPA / joint_stress(1.0, p->r, p->alpha) * 1e-3;
    sp->rod_capacity_Nm = SW_ROD_JOINT_STRESS_MPA / rod_stress(1.0, p->r, p->alpha) * 1e-3;
    /* stress ~ 1 / r^3: the rod diameter the joint needs for T */
    double d_need = 2 * p->r * cbrt(joint_stress(T, p->r, p->alpha) / SW_ROD_JOINT_STRESS_MPA);
    if ((st = rule(p, "rod.joint_room", "mm", jroom, 0,
                   "the rod's %d segments leave no room for their joints (%.1f mm along the rod each) between the "
                   "helix's ends and the next turn",
                   n, 2 * p->box_u)))
        return st;
    if ((st = rule(p, "rod.joint_pin_wall", "mm", n > 1 ? p->r - p->pin_r - 2 * p->nozzle : INFINITY, 0,
                   "the rod (%.2f mm) is too thin for its joints' %.2f mm pin holes: less than two lines of the "
                   "%.2f mm nozzle beside them",
                   2 * p->r, 2 * p->pin_r, p->nozzle)))
        return st;
    return rule(p, "rod.joint_torque", "mm", n > 1 ? 2 * p->r - d_need : INFINITY, 0,
                "the rod's joints do not carry %.3g N m (%s): they hold %.3g N m at %g MPa; a %.2f mm rod would",
                sp->torque_Nm, sp->torque_assumed ? "assumed: the motor has no torque line"
                                   : d->no_load_rps > 0 ? "motor.stall_torque_Nm's line at motor.speed_rps"
                                                        : "motor.stall_torque_Nm",
                sp->joint_capacity_Nm, SW_ROD_JOINT_STRESS_MPA, d_need);
}

/* The anchors' hole labels (label.c): each hole's angle engraved into the
 * plate's rear face, in strokes of two nozzle widths, 3 layers deep.
 * Where they do not fit (a coarser nozzle, narrow feet, many holes) the
 * anchors are built without them, p->label_short says by how much, and
 * the margin does not apply (+INFINITY): the labels help assembly, the
 * part works without them (parts.json lists each hole's angle and row),
 * and refusing would make optimize and study reject designs, and a 0.6 mm
 * nozzle the paper's robot, for an engraving. */
static int geo_labels(pgeo *p, const sw_design *d)
{
    p->layer = d->layer_height * MMPM;
    double room = fmin(label_room(p, 0), label_room(p, 1));
    p->labels = room >= 0;
    p->label_short = p->labels ? 0 : -room;
    return rule(p, "anchor.label_room", "mm", p->labels ? room : INFINITY, 0, "the anchors' hole labels");
}

/* The steps run in this order, each returning at its first failed check
 * (sw_parts_geometry returns what the steps before it derived). */
int geo_derive(pgeo *p, const sw_design *d, int keep_going)
{
    memset(p, 0, sizeof *p);
    p->keep_going = keep_going;
    int st = sw_design_validate(d);
    if (st) return st;
    sw_derived dv;
    sw_design_derive(&dv, d);
    sw__hood_init(&p->h, d);
    if ((st = geo_shell(p, d, &dv)) || (st = geo_rod(p, d, &dv)) || (st = geo_bend(p, &dv)) ||
        (st = geo_rod_ends(p, d)) || (st = geo_anchor(p, d)) || (st = geo_head(p, d)) ||
        (st = geo_hub_journal(p, d)) || (st = geo_printer(p, d)) ||
        (st = geo_labels(p, d)))
        return st;
    p->density_g_mm3 = d->density * 1e-6; /* kg/m^3 -> g/mm^3 */
    p->motor_mass_g = d->motor_mass * 1e3;
    return p->fail_st;
}

int sw_parts_geometry(sw_part_geometry *out, const sw_design *d)
{
    if (!out || !d) return sw__seterr(SW_ERR_INVALID, "sw_parts_geometry: NULL argument");
    pgeo p;
    int st = geo_derive(&p, d, 0);
    *out = p.g;
    return st;
}

int sw_parts_margins(const sw_design *d, sw_parts_margin *out, size_t cap, size_t *n, int *failed)
{
    if (!d || !n || (cap && !out)) return sw__seterr(SW_ERR_INVALID, "sw_parts_margins: NULL argument");
    *n = 0;
    if (failed) *failed = -1;
    pgeo *p = sw__malloc(sizeof *p);
    if (!p) return sw__seterr(SW_ERR_NOMEM, "sw_parts_margins: out of memory");
    int st = geo_derive(p, d, 1);
    if (st == SW_ERR_RANGE && p->nmg == 0) { /* the design itself is invalid: no rule was reached */
        free(p);
        return st;
    }
    for (int i = 0; i < p->nmg; i++) {
        const sw_parts_margin *m = &p->mg[i];
        int holds = m->strict ? m->value > 0 : m->value >= 0;
        if (!holds && failed && *failed < 0) *failed = i;
        if ((size_t)i < cap) out[i] = *m;
    }
    *n = (size_t)p->nmg;
    free(p);
    return SW_OK;
}
