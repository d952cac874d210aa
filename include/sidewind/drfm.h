/* sidewind: the DRFM element force (SPEC §3).
 *
 * The kernel works on arrays (structure of arrays) so that the compiler can
 * vectorise it; it has no branches and calls no trigonometric function: the
 * cosines and sines of beta and gamma come from vector components. */
#ifndef SIDEWIND_DRFM_H
#define SIDEWIND_DRFM_H

#include <stddef.h>
#include "terrain.h"

/* C99 restrict, which C++ lacks (the public headers compile as both). */
#if defined(__cplusplus)
#if defined(__GNUC__)
#define SW_RESTRICT __restrict__
#else
#define SW_RESTRICT
#endif
#else
#define SW_RESTRICT restrict
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Terrain constants prepared once for the kernel. */
typedef struct sw_drfm_params {
    double coef[SW_NCOEF]; /* N/m^3 */
    double ax00;           /* alpha_x(0,0), N/m^3 */
    double C;
    double tan2_gamma0;    /* tan^2(gamma0) */
    double inv_f2max;      /* 1 / (1 + C / sqrt(tan^2 gamma0 + 1)) */
    double lambda_rho;     /* lambda * rho_c, kg/m^3 */
    /* grazing faces (SPEC §3): wall friction mu_w sigma_n with the at-rest
     * normal stress sigma_n = rho_c g d (K0 (1 - n_z^2) + n_z^2) */
    double wall_mu;        /* mu_w = tan(delta_w) */
    double K0;             /* at-rest earth pressure coefficient */
    double rho_g;          /* rho_c g, N/m^3 */
} sw_drfm_params;

void sw_drfm_params_init(sw_drfm_params *out, const sw_terrain *t);

/* A batch of surface elements.  n: outward unit normal; v: velocity (m/s);
 * depth: effective depth of the element's submerged part (m, >= 0; SPEC §3:
 * the mean depth of the clipped part, already corrected by dh); area: the
 * submerged area (m^2).  Elements with depth <= 0, area <= 0, |v| = 0 or
 * n.v <= 0 (trailing) carry no force. */
typedef struct sw_elements {
    const double *nx, *ny, *nz;
    const double *vx, *vy, *vz;
    const double *depth, *area;
} sw_elements;

/* Force on each element, written to fx, fy, fz (N).  Arrays must not alias. */
void sw_drfm_forces(const sw_drfm_params *p, size_t n, const sw_elements *e,
                    double *SW_RESTRICT fx, double *SW_RESTRICT fy, double *SW_RESTRICT fz);

/* The same for faces that may slide along themselves (SPEC §3, grazing
 * faces; docs/model.md): leading faces keep the DRFM stress without its
 * edgewise e1 term; every submerged face (leading or not) is sheared by wall
 * friction -mu_w sigma_n (v - (n.v) n) / |v| dA, which grows with the
 * tangential share of v and is continuous in the direction of v. */
void sw_drfm_forces_grazing(const sw_drfm_params *p, size_t n, const sw_elements *e,
                            double *SW_RESTRICT fx, double *SW_RESTRICT fy, double *SW_RESTRICT fz);

/* One element (convenience for tests and the mesh calculator). */
void sw_drfm_element(const sw_drfm_params *p, const double n[3], const double v[3],
                     double depth, double area, double f_out[3]);
void sw_drfm_element_grazing(const sw_drfm_params *p, const double n[3], const double v[3],
                             double depth, double area, double f_out[3]);

/* Reference forms with explicit angles (calls trig; for tests and reports):
 * alpha_z, alpha_x in N/m^3 at attack angle beta and intrusion angle gamma. */
void sw_drfm_alpha(const sw_drfm_params *p, double beta, double gamma,
                   double *az_out, double *ax_out);
/* Normalised DRFM scaling f2 at |v23| = m in [0, 1]. */
double sw_drfm_f2(const sw_drfm_params *p, double m);

#ifdef __cplusplus
}
#endif
#endif
