/* Terrain presets and checks (SPEC §3, §5). */
#include <math.h>
#include <string.h>

#include "base/internal.h"
#include "model/files.h"
#include "sidewind/terrain.h"

/* Li, Zhang, Goldman (Science 2013), generic coefficients per unit zeta. */
const double sw_generic_coef[SW_NCOEF] = {0.206, 0.169, 0.212, 0.358, 0.055,
                                          -0.124, 0.253, 0.007, 0.088};
const char *const sw_coef_names[SW_NCOEF] = {"A00", "A10", "B11", "B01", "Bm11",
                                              "C11", "C01", "Cm11", "D10"};

#define NCM3 1e6 /* N/cm^3 -> N/m^3 */
#define G0 (13.8 * SW_DEG)
/* Bed material for the MPM calibration (docs/mpm.md): friction angle,
 * Young's modulus, Poisson ratio, no fit residual.  Glass beads: angle of
 * repose 22-25 deg; a loose bead pack's modulus is tens of MPa at the
 * confinement of a 10 cm bed.  Poppy seeds: placeholders until measured. */
#define GB_MATERIAL 24.0 * SW_DEG, 50e6, 0.3, NAN
#define POPPY_MATERIAL 30.0 * SW_DEG, 20e6, 0.3, NAN
/* Wall friction of a printed (PLA) part on the bed, delta_w = 2/3 phi (the
 * common estimate for a smooth wall against sand, e.g. Potyondy 1961, used
 * until a measurement is found), and K0 from Jaky (NaN).  Glass beads:
 * 16 deg; poppy seeds: 20 deg. */
#define GB_WALL 16.0 * SW_DEG, NAN
#define POPPY_WALL 20.0 * SW_DEG, NAN

static const sw_terrain presets[] = {
    {"glass-beads-1mm",
     {0.33 * NCM3 * 0.206, 0.33 * NCM3 * 0.169, 0.33 * NCM3 * 0.212, 0.33 * NCM3 * 0.358,
      0.33 * NCM3 * 0.055, 0.33 * NCM3 * -0.124, 0.33 * NCM3 * 0.253, 0.33 * NCM3 * 0.007,
      0.33 * NCM3 * 0.088},
     0.33 * NCM3, 0, 1.8, G0, 1.0, 1500.0, 1.0452266932963132, SW_DH_FRONT,
     "0.8-1 mm glass beads: zeta from the paper's code and refs; lambda: Agarwal et al. 2021; dh_k: "
     "sidewind terrain calibrate (MPM, 16 cells/D)",
     GB_MATERIAL, GB_WALL},
    {"poppy-seeds-lp",
     {0.051 * NCM3, 0.047 * NCM3, 0.053 * NCM3, 0.083 * NCM3, 0.020 * NCM3, -0.026 * NCM3,
      0.057 * NCM3, 0.0 * NCM3, 0.025 * NCM3},
     0.0, 1, 1.8, G0, 1.0, 638.0, 1.0, SW_DH_FRONT,
     "Li et al. 2013 loosely packed poppy seeds; C and gamma0 are placeholders until calibrated",
     POPPY_MATERIAL, POPPY_WALL},
    {"poppy-seeds-cp",
     {0.094 * NCM3, 0.092 * NCM3, 0.092 * NCM3, 0.151 * NCM3, 0.035 * NCM3, -0.039 * NCM3,
      0.086 * NCM3, 0.018 * NCM3, 0.046 * NCM3},
     0.0, 1, 1.8, G0, 1.0, 638.0, 1.0, SW_DH_FRONT,
     "Li et al. 2013 closely packed poppy seeds; C and gamma0 are placeholders until calibrated",
     POPPY_MATERIAL, POPPY_WALL},
};
#define NPRESETS (sizeof presets / sizeof presets[0])

size_t sw_terrain_preset_count(void) { return NPRESETS; }

const sw_terrain *sw_terrain_preset_at(size_t i) { return i < NPRESETS ? &presets[i] : NULL; }

const char *sw__terrain_preset_suggest(const char *name)
{
    const char *names[NPRESETS];
    for (size_t i = 0; i < NPRESETS; i++) names[i] = presets[i].name;
    return name ? sw__suggest_among(name, names, NPRESETS) : NULL;
}

int sw_terrain_preset(sw_terrain *out, const char *name)
{
    for (size_t i = 0; i < NPRESETS; i++)
        if (name && strcmp(presets[i].name, name) == 0) {
            *out = presets[i];
            return SW_OK;
        }
    const char *s = sw__terrain_preset_suggest(name);
    return sw__seterr(SW_ERR_INVALID, "unknown terrain '%s'%s%s%s (presets: glass-beads-1mm, poppy-seeds-lp, poppy-seeds-cp)",
                      name ? name : "(null)", s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
}

void sw_terrain_default(sw_terrain *out) { *out = presets[0]; }

double sw_terrain_K0(const sw_terrain *t) { return isnan(t->K0) ? 1.0 - sin(t->friction_angle) : t->K0; }

void sw_terrain_set_zeta(sw_terrain *t, double zeta)
{
    t->zeta = zeta;
    t->has_coefficients = 0;
    for (int i = 0; i < SW_NCOEF; i++) t->coef[i] = zeta * sw_generic_coef[i];
}

const char *sw_dh_mode_str(sw_dh_mode m)
{
    switch (m) {
    case SW_DH_REAR: return "rear";
    case SW_DH_FRONT: return "front";
    case SW_DH_OFF: return "off";
    }
    return "?";
}

int sw_dh_mode_from_str(const char *s, sw_dh_mode *out)
{
    if (s && strcmp(s, "rear") == 0) *out = SW_DH_REAR;
    else if (s && strcmp(s, "front") == 0) *out = SW_DH_FRONT;
    else if (s && strcmp(s, "off") == 0) *out = SW_DH_OFF;
    else return sw__seterr(SW_ERR_INVALID, "dh_mode '%s' is not one of rear, front, off", s ? s : "(null)");
    return SW_OK;
}

int sw_terrain_validate(const sw_terrain *t)
{
    if (!t) return sw__seterr(SW_ERR_INVALID, "terrain is NULL");
    for (int i = 0; i < SW_NCOEF; i++)
        if (!isfinite(t->coef[i]) || fabs(t->coef[i]) > 1e10)
            return sw__seterr(SW_ERR_RANGE, "coefficient %s = %g is not a finite value below 1e4 N/cm^3",
                              sw_coef_names[i], t->coef[i] / NCM3);
    double az_down = t->coef[SW_A00] + t->coef[SW_A10] + t->coef[SW_B11] + t->coef[SW_B01] + t->coef[SW_BM11];
    if (!(az_down > 0))
        return sw__seterr(SW_ERR_RANGE, "terrain '%s': alpha_z of a plate pushed straight down is %g N/cm^3, "
                          "not positive: the sand would not carry anything", t->name, az_down / NCM3);
    if (!(t->zeta >= 0) || !isfinite(t->zeta))
        return sw__seterr(SW_ERR_RANGE, "zeta_N_per_cm3 must be finite and >= 0");
    if (!isfinite(t->C) || t->C < 0 || t->C > 1e3)
        return sw__seterr(SW_ERR_RANGE, "C = %g is out of range [0, 1000]", t->C);
    if (!isfinite(t->gamma0) || !(t->gamma0 > 0) || !(t->gamma0 < 0.5 * SW_PI))
        return sw__seterr(SW_ERR_RANGE, "gamma0_deg = %g is out of range (0, 90)", t->gamma0 / SW_DEG);
    if (!isfinite(t->lambda) || t->lambda < 0 || t->lambda > 100)
        return sw__seterr(SW_ERR_RANGE, "lambda = %g is out of range [0, 100]", t->lambda);
    if (!isfinite(t->rho_c) || t->rho_c < 0 || t->rho_c > 1e5)
        return sw__seterr(SW_ERR_RANGE, "rho_c_kg_per_m3 = %g is out of range [0, 100000]", t->rho_c);
    if (!isfinite(t->dh_k) || t->dh_k < 0 || t->dh_k > 1e3)
        return sw__seterr(SW_ERR_RANGE, "dh_k = %g is out of range [0, 1000]", t->dh_k);
    if (!isfinite(t->friction_angle) || !(t->friction_angle > 0) || !(t->friction_angle < 60 * SW_DEG))
        return sw__seterr(SW_ERR_RANGE, "friction_angle_deg = %g is out of range (0, 60)", t->friction_angle / SW_DEG);
    if (!isfinite(t->youngs_modulus) || !(t->youngs_modulus > 0) || t->youngs_modulus > 1e12)
        return sw__seterr(SW_ERR_RANGE, "youngs_modulus_MPa = %g is out of range (0, 1e6]", t->youngs_modulus / 1e6);
    if (!isfinite(t->poisson) || t->poisson < 0 || !(t->poisson < 0.5))
        return sw__seterr(SW_ERR_RANGE, "poisson_ratio = %g is out of range [0, 0.5)", t->poisson);
    if (!isnan(t->dh_residual) && !(t->dh_residual >= 0 && t->dh_residual <= 1))
        return sw__seterr(SW_ERR_RANGE, "dh_k_residual_mm = %g is out of range [0, 1000]", t->dh_residual * 1e3);
    if (!isfinite(t->wall_friction) || t->wall_friction < 0 || !(t->wall_friction < 60 * SW_DEG))
        return sw__seterr(SW_ERR_RANGE, "wall_friction_deg = %g is out of range [0, 60)", t->wall_friction / SW_DEG);
    if (!isnan(t->K0) && !(t->K0 >= 0 && t->K0 <= 3))
        return sw__seterr(SW_ERR_RANGE, "K0 = %g is out of range [0, 3]", t->K0);
    if (t->dh_mode != SW_DH_REAR && t->dh_mode != SW_DH_FRONT && t->dh_mode != SW_DH_OFF)
        return sw__seterr(SW_ERR_RANGE, "dh_mode is not one of rear, front, off");
    return SW_OK;
}
