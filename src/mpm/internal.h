/* Internals of the MPM solver and the calibration (src/mpm*.c,
 * src/calibrate.c; not installed). */
#ifndef SIDEWIND_MPM_INTERNAL_H
#define SIDEWIND_MPM_INTERNAL_H

#include <stddef.h>
#include <math.h>
#include <stdio.h>

#include "sidewind/mpm.h"

typedef struct sw_mpm_body {
    sw_mpm_body_kind kind;
    double cx, cy, a, b; /* centre; radius or half widths, m */
    double vx, vy;       /* prescribed velocity, m/s */
    double fx, fy;       /* force of the sand during the last step, N/m */
} sw_mpm_body;

/* Particle arrays: position, velocity, affine velocity C, deformation
 * gradient F (elastic part), Kirchhoff stress tau (symmetric), hardening
 * state q, volume correction log J (Tampubolon et al. 2017). */
enum { PX, PY, VX, VY, C00, C01, C10, C11, F00, F01, F10, F11, T00, T01, T11, PQ, PV, SW_MPM_NARR };
#define NARR SW_MPM_NARR

struct sw_mpm {
    sw_mpm_material mat;
    sw_mpm_options opt;
    double W, H;               /* container, m */
    double dx, inv_dx, ox, oy; /* grid spacing and the position of node (0, 0) */
    int nx, ny;                /* nodes; node (i, j) at index j * nx + i */
    double dt, time;
    long steps;
    double mu, la, alpha0;     /* Lame constants, Drucker-Prager alpha at q = 0 */
    double mp, vol0;           /* mass and initial volume of every particle */
    size_t n, cap;
    double *p[SW_MPM_NARR];    /* structure of arrays, indexed by the enum above */
    double *grid;              /* 3 per node: m, then p, then v after the grid update */
    double **tgrid;            /* per-thread grids; tgrid[0] == grid */
    long *trange;              /* per thread: first and last node index touched */
    int nthreads;
    sw_mpm_body body;
    /* sort scratch */
    unsigned *sort_key;
    size_t *sort_count;
    double *scratch;
    size_t sort_cap, count_cap;
};

/* Signed distance to the body (negative inside) and its outward normal. */
static inline double sw__body_sdf(const sw_mpm_body *b, double x, double y, double *nx, double *ny)
{
    double dx = x - b->cx, dy = y - b->cy;
    if (b->kind == SW_MPM_BODY_CYLINDER) {
        double r = sqrt(dx * dx + dy * dy);
        if (r > 1e-300) *nx = dx / r, *ny = dy / r;
        else *nx = 0, *ny = 1;
        return r - b->a;
    }
    double qx = fabs(dx) - b->a, qy = fabs(dy) - b->b;
    if (qx > 0 || qy > 0) {
        double ex = qx > 0 ? qx : 0, ey = qy > 0 ? qy : 0, d = sqrt(ex * ex + ey * ey);
        *nx = copysign(ex / d, dx);
        *ny = copysign(ey / d, dy);
        return d;
    }
    /* inside: the nearer face */
    if (qx > qy) *nx = copysign(1.0, dx), *ny = 0;
    else *nx = 0, *ny = copysign(1.0, dy);
    return qx > qy ? qx : qy;
}

/* Drucker-Prager cone ||dev tau|| <= -alpha tr tau of the 2D model (Klar et
 * al. 2016 with d = 2).  In the plane it is the Mohr-Coulomb condition
 * (s1 - s2)/2 <= sin(phi_2D) (-(s1 + s2)/2) with sin(phi_2D) = sqrt(2) alpha,
 * so alpha = sin(phi)/sqrt(2) makes the in-plane friction angle phi.  (Klar's
 * 3D fit sqrt(2/3) 2 sin(phi)/(3 - sin(phi)) would give 21 deg for 24.) */
static inline double sw__dp_alpha(double phi) { return sin(phi) * 0.70710678118654752; }

/* Cone alpha of material m at accumulated plastic strain q (hardening). */
double sw__mpm_alpha(const sw_mpm_material *m, double q);

/* Kirchhoff stress of particle i from its F (elastic, no return mapping). */
void sw__mpm_stress(sw_mpm *s, size_t i);


#endif
