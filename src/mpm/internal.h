/* Internals of the MPM solver and the calibration (src/mpm/: mpm.c the
 * solver object and its particles, step.c the time step, material.c the
 * material law, io.c snapshots, calibrate.c the dh calibration; not
 * installed).  Calls run one way: mpm.c and step.c call material.c, never
 * each other. */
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

enum { PAD = 3 }; /* grid nodes outside the container on each side */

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

/* ---- the material law (src/mpm/material.c) ---- */

/* SW_OK, or SW_ERR_INVALID with the reason the material is not usable. */
int sw__mpm_material_check(const sw_mpm_material *m);
/* Lame constants mu, lambda of the material's E and Poisson ratio. */
void sw__mpm_lame(const sw_mpm_material *m, double *mu, double *la);
/* Cone alpha of material m at accumulated plastic strain q (hardening). */
double sw__mpm_alpha(const sw_mpm_material *m, double q);
/* Kirchhoff stress of particle i from its F (elastic, no return mapping). */
void sw__mpm_stress(sw_mpm *s, size_t i);
/* End of G2P for particle i: from the trial elastic deformation gradient
 * (g00 g01; g10 g11) = (I + dt C) F, the return mapping and the particle's
 * new F, hardening state q, volume correction and Kirchhoff stress. */
void sw__mpm_return_map(const sw_mpm *s, size_t i, double g00, double g01, double g10, double g11);

#endif
