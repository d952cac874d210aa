/* The head and tail anchors as the bodies the parts module prints (SPEC §2,
 * issue 12 B; docs/model.md "The anchors"): internal to the evaluator.
 *
 * Each anchor is a rear plate (the foot: width w from b below the axis to
 * the shells' top, united with a disc of the anchor ring's radius; one
 * `foot_thickness` thick) and the anchor ring (radius R_a over the pin hood,
 * from the plate to `anchor.length_mm`), whose front face is exposed
 * between the shells' radius and R_a.  All faces are flat (the ring and
 * discs are polygons of SW__ANCHOR_SEG sides), and an anchor translates
 * rigidly, so the stress on a face is uniform times its depth: one element
 * per face, with the area and mean depth of its submerged part, is exact. */
#ifndef SIDEWIND_ANCHOR_H
#define SIDEWIND_ANCHOR_H

#include <stddef.h>

#include "sidewind/design.h"

#define SW__ANCHOR_SEG 48                /* sides of the ring and disc polygons */
#define SW__ANCHOR_OUTLINE (SW__ANCHOR_SEG + 16)
/* elements of both anchors at most: per anchor 3 flat faces normal to x,
 * the plate's outline edges and the ring's sides */
#define SW__ANCHOR_MAX_ELEMENTS (2 * (3 + SW__ANCHOR_OUTLINE + SW__ANCHOR_SEG))

typedef struct sw__anchor {
    double R;          /* shells' radius, m */
    double Ra;         /* anchor ring's outer radius, m */
    double length;     /* rear face to front face, m */
    double plate;      /* rear plate thickness, m */
    double foot_w, foot_b; /* foot width, lower edge below the axis (0: no foot), m */
    double x_head, x_tail; /* axial position of the head's and the tail's front face, m */
    int n_out;         /* plate outline (y, z about the axis), counter-clockwise */
    double oy[SW__ANCHOR_OUTLINE], oz[SW__ANCHOR_OUTLINE];
    double ry[SW__ANCHOR_SEG], rz[SW__ANCHOR_SEG]; /* the ring polygon (radius Ra) */
    double sy[SW__ANCHOR_SEG], sz[SW__ANCHOR_SEG]; /* the shells' polygon (radius R) */
    /* outward normals and lengths of the outline's and the ring's edges */
    double ony[SW__ANCHOR_OUTLINE], onz[SW__ANCHOR_OUTLINE], ol[SW__ANCHOR_OUTLINE];
    double rny[SW__ANCHOR_SEG], rnz[SW__ANCHOR_SEG], rl[SW__ANCHOR_SEG];
    int ra_from_parts; /* 1: Ra is the printed ring's; 0: the ring before its hood */
} sw__anchor;

/* The anchors of a design.  Ra comes from the parts geometry (the printed
 * ring over the pin hood); for a design the parts module cannot build, the
 * ring before its hood, R + clearance + shell wall.  x_head = 0 and
 * x_tail = the body's axial length X. */
void sw__anchor_init(sw__anchor *a, const sw_design *d);

/* Element arrays to append to (the evaluator's), with positions relative
 * to a reference point for the moments. */
typedef struct sw__anchor_out {
    double *nx, *ny, *nz, *vx, *vy, *vz, *depth, *area;
    double *px, *py, *pz;
} sw__anchor_out;

/* Append the submerged faces of both anchors, [0] the head, [1] the tail,
 * translating at vb[k] (m/s, horizontal; the same for both unless the body
 * yaws), axis height h (m).  An anchor's free surface is z = zs_lead[k] for
 * faces looking ahead or sideways and moves to zs_trail[k] with a face's
 * share looking backwards (the terrain correction); positions are relative
 * to (xc, 0, h).  Returns the number of elements written (at most
 * SW__ANCHOR_MAX_ELEMENTS). */
size_t sw__anchor_elements(const sw__anchor *a, const double vb[2][3], double h, const double zs_lead[2],
                           const double zs_trail[2], double xc, sw__anchor_out *o);

/* Depth of the anchors' lowest point below the surface z = 0 at axis
 * height h (m; < 0: above the sand). */
double sw__anchor_lowest(const sw__anchor *a, double h);

#endif
