/* The printed joints of the chain (docs/parts.md): where neighbouring
 * shells and the end shells and the anchors meet, and the pin hood over
 * the anchor ring that carries the end shell's pins.  Internal to the
 * library; computed by the same formulas for the evaluator (the anchor
 * ring's radius, src/model/anchor.c) and for the parts module (which adds
 * its checks between the steps, src/parts/geometry.c).
 *
 * Frame of the joint plane (the wave plane, mm): x lateral, z along the
 * chain from a pin axis.  A shell's ring face stands q(x) = q_h + s |x|
 * from its pin axis (V-shaped faces, closest at the pins). */
#ifndef SIDEWIND_HOOD_H
#define SIDEWIND_HOOD_H

#include "sidewind/design.h"

typedef struct sw__hood {
    /* the shells' joint, mm */
    double R, Ri, wall, c, pitch, lug_wall, hole_r, r_l;
    double q_h, side, q_s, s; /* face at the pins, ring length and face at the sides, slope of the face */
    /* the anchors' joint, mm and rad */
    double tilt;      /* the end shells' largest tilt against the anchors, rad */
    double La;        /* anchor length */
    double q_a;       /* the anchor's face stands q_a back from the first row of pins */
    double face_bend; /* the end joint's bend limit at q_a, rad */
    /* the hood: pin holes in rows, spanning the slope holes' angles +- the margin */
    int nholes, rows, row[SW_MAX_SLOPE_HOLES];
    double holes[SW_MAX_SLOPE_HOLES]; /* slope angles, rad, ascending */
    double span, hood_margin;         /* rad */
    double row_step, hood_end;        /* hood_end: beyond the first row of pins */
    double R_hin, R_a, Ri_a;          /* hood's inner radius, anchor ring's outer radius and bore */
} sw__hood;

/* A convex polygon in the joint plane (x, z relative to a pin axis). */
typedef struct sw__jpoly {
    double x[8], z[8];
    int n;
} sw__jpoly;

/* The joint's lengths from design d (no checks: d validated or not). */
void sw__hood_init(sw__hood *h, const sw_design *d);

/* The ring face's stand-off q(x) from its pin axis. */
double sw__hood_qf(const sw__hood *h, double x);

/* The ring of a shell in the joint plane y = 0, relative to its rear pin
 * (rear = 1) or its front pin (rear = 0). */
void sw__hood_ring_section(const sw__hood *h, int rear, sw__jpoly *o);

/* Largest bend (rad, both ways) before `moving` rotated about the pin axis
 * overlaps `fixed` (at most 90 deg). */
double sw__hood_bend_limit(const sw__jpoly *fixed, const sw__jpoly *moving);

/* Bend limit of the end shell against an anchor whose face stands q_a
 * back from the pins (rad). */
double sw__hood_end_bend(const sw__hood *h, double q_a);

/* The anchor's face (after sw__hood_init): R_hin and R_a before the hood
 * is sized, q_a the first stand-off (0.1 mm steps from q_h, at most 3
 * pitches) where the end joint bends tilt + 2 deg, face_bend its limit
 * there (less than tilt + 2 deg when no stand-off is enough). */
void sw__hood_face(sw__hood *h);

/* The hood (after sw__hood_face): the holes' rows, the hood's length and
 * the radius over the end shell's swing under it; the ring's bore Ri_a. */
void sw__hood_size(sw__hood *h);

/* The anchor ring's outer radius the parts module prints for design d, m,
 * computed even for a design whose parts checks fail (the evaluator
 * accepts designs the parts module refuses, and the ring must not jump at
 * the edge of what can be built); 0 if d fails sw_design_validate (whose
 * message is then the last error).  Milliseconds. */
double sw__hood_anchor_radius(const sw_design *d);

#endif
