/* sidewind: granular terrains (SPEC §3, §5). */
#ifndef SIDEWIND_TERRAIN_H
#define SIDEWIND_TERRAIN_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Local terrain correction dh = k v_h^2 / g (SPEC §3, docs/model.md):
 * front: sand piles up ahead of every leading element by dh of its own
 *        horizontal speed (the default);
 * rear:  the side of the body facing away from its motion sees the surface
 *        lowered by dh of the body's own speed (vanishes at rest);
 * off:   no correction. */
typedef enum { SW_DH_REAR = 0, SW_DH_FRONT = 1, SW_DH_OFF = 2 } sw_dh_mode;

/* Index of the nine Fourier coefficients of Li et al. (2013):
 * alpha_z = A00 + A10 cos2b + B11 sin(2b+g) + B01 sin g + Bm11 sin(g-2b)
 * alpha_x = C11 cos(2b+g) + C01 cos g + Cm11 cos(g-2b) + D10 sin2b */
enum { SW_A00, SW_A10, SW_B11, SW_B01, SW_BM11, SW_C11, SW_C01, SW_CM11, SW_D10, SW_NCOEF };

typedef struct sw_terrain {
    char name[64];
    double coef[SW_NCOEF];  /* N/m^3 (SI): zeta * generic, or the terrain's own */
    double zeta;            /* N/m^3 scaling of the generic set; 0 if own set */
    int has_coefficients;   /* 1: coef are the terrain's own set */
    double C;               /* DRFM f2 constant */
    double gamma0;          /* rad */
    double lambda;          /* speed-correction factor */
    double rho_c;           /* critical bulk density, kg/m^3 */
    double dh_k;            /* dimensionless k of dh = k v^2 / g */
    sw_dh_mode dh_mode;
    char source[384];       /* where the values come from */
    /* Material of the bed, for the MPM calibration (docs/mpm.md); its
     * density is rho_c.  Files that leave them out get glass beads'. */
    double friction_angle;  /* Drucker-Prager friction angle, rad */
    double youngs_modulus;  /* Young's modulus of the bed, Pa */
    double poisson;         /* Poisson ratio */
    double dh_residual;     /* RMS residual of the fit that gave dh_k, m; NaN: not fitted */
    /* Grazing faces (SPEC §3): a face sliding along itself is sheared by
     * wall friction mu_w sigma_n, with sigma_n the at-rest earth pressure
     * K0 rho_c g d on a vertical face (docs/model.md).  friction_angle
     * above is the internal friction angle phi. */
    double wall_friction;   /* wall friction angle delta_w of a printed part on the bed, rad */
    double K0;              /* at-rest earth pressure coefficient; NaN: 1 - sin(phi) (Jaky) */
} sw_terrain;

/* K0 of a terrain: its own, else Jaky's 1 - sin(friction_angle). */
double sw_terrain_K0(const sw_terrain *t);

/* Generic coefficients of Li et al. (2013), per unit zeta. */
extern const double sw_generic_coef[SW_NCOEF];
/* Coefficient names as in files: "A00" ... "Bm11" ... "D10". */
extern const char *const sw_coef_names[SW_NCOEF];

/* Built-in presets (SPEC §5). */
size_t sw_terrain_preset_count(void);
const sw_terrain *sw_terrain_preset_at(size_t i);
/* Copy the preset named `name` into *out; SW_ERR_INVALID if unknown. */
int sw_terrain_preset(sw_terrain *out, const char *name);
/* The default terrain: glass-beads-1mm. */
void sw_terrain_default(sw_terrain *out);

/* Fill coef from zeta (N/m^3) times the generic set. */
void sw_terrain_set_zeta(sw_terrain *t, double zeta_N_per_m3);

int sw_terrain_validate(const sw_terrain *t);

const char *sw_dh_mode_str(sw_dh_mode m);
/* Parse "rear" | "front" | "off"; SW_ERR_INVALID otherwise. */
int sw_dh_mode_from_str(const char *s, sw_dh_mode *out);

#ifdef __cplusplus
}
#endif
#endif
