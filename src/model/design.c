/* The parametric design: defaults, keys with units, validation, derived
 * quantities (SPEC §1-§2). */
#include <math.h>
#include <stddef.h>
#include <string.h>

#include "base/internal.h"
#include "sidewind/design.h"

void sw_design_default(sw_design *out)
{
    /* The paper robot (SPEC §1).  Values the paper does not give are marked
     * "assumption" and documented in docs/model.md.  Set through the key
     * table, so that the values are bit-equal to designs/huang2023.yaml. */
    static const struct {
        const char *key;
        double value;
    } v[] = {
        {"rod.helix_angle_deg", 60.0},     {"rod.coils", 2.0},
        {"rod.length_mm", 350.0},          {"rod.diameter_mm", 4.0},       /* assumption */
        {"shell.outer_diameter_mm", 40.0}, {"shell.length_mm", 14.0},
        {"shell.wall_mm", 2.5},            /* 35.0 mm inside at D = 40 mm */
        {"shell.pin_diameter_mm", 3.0},    /* assumption */
        {"shell.clearance_mm", 0.3},       /* assumption: common FDM clearance */
        {"anchor.slope_deg", 15.0},        {"anchor.foot_width_mm", 50.0}, /* SPEC §2 defaults */
        {"anchor.foot_thickness_mm", 5.0}, {"anchor.foot_below_axis_mm", 25.0},
        {"motor.speed_rps", 1.5},          {"motor.stall_torque_Nm", 0.0},
        {"motor.no_load_rps", 0.0},        {"mass_g", 245.0},
        /* printable parts (docs/parts.md): all assumptions but the two
         * measured on the paper's printed parts (shared/reference) */
        {"rod.hub_diameter_mm", 8.0},      {"rod.journal_length_mm", 12.0},
        {"shell.side_length_mm", 2.0},     /* paper: the printed shell's ring is 2.0 mm long at its sides */
        {"shell.web_mm", 2.0},             {"shell.lug_wall_mm", 1.5},
        {"anchor.length_mm", 16.0},        /* paper: the printed head anchor is 16 mm long */
        {"motor.body_diameter_mm", 25.0},  /* a 25 mm gear motor (JGA25-370 class) */
        {"motor.shaft_diameter_mm", 4.0},  {"motor.shaft_flat_mm", 3.5},
        {"motor.shaft_length_mm", 10.0},   {"motor.boss_diameter_mm", 7.0},
        {"motor.coupling", 1.0},           {"motor.screw_diameter_mm", 3.0},
        {"motor.screw_count", 2.0},        {"motor.screw_circle_mm", 17.0},
        {"motor.mass_g", 95.0},            {"material.density_g_per_cm3", 1.24}, /* PLA */
        /* a Prusa MK3S-class printer: 250 x 210 x 210 mm, 0.4 mm nozzle, 0.2 mm layers */
        {"printer.bed_x_mm", 250.0},       {"printer.bed_y_mm", 210.0},
        {"printer.bed_z_mm", 210.0},       {"printer.nozzle_mm", 0.4},
        {"printer.layer_mm", 0.2},
    };
    memset(out, 0, sizeof *out);
    strcpy(out->name, "huang2023");
    for (size_t i = 0; i < sizeof v / sizeof v[0]; i++) sw_design_set(out, v[i].key, v[i].value);
    out->n_slope_holes = 5;
    for (int i = 0; i < 5; i++) out->slope_holes[i] = (7.5 * i) * SW_DEG;
}

#define F(field) offsetof(sw_design, field)
#define MM 1e-3

typedef struct {
    sw_key_info info;
    size_t offset;
} key_entry;

/* The one table of design keys: name, type, unit scale, range, help. */
static const key_entry keys[] = {
    {{"name", SW_KEY_STRING, 1, 0, 0, 0, 0, "design name (used for output folders)"}, F(name)},
    {{"rod.helix_angle_deg", SW_KEY_NUMBER, SW_DEG, 0, 90, 1, 1, "helix angle alpha, deg"}, F(helix_angle)},
    {{"rod.coils", SW_KEY_NUMBER, 1, 1, 100, 0, 0, "number of coils n"}, F(coils)},
    {{"rod.length_mm", SW_KEY_NUMBER, MM, 0, 1e5, 1, 0, "arc length L of the helix rod, mm"}, F(rod_length)},
    {{"rod.diameter_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "rod diameter, mm"}, F(rod_diameter)},
    {{"rod.hub_diameter_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "coupling hub at the rod's head end, mm"}, F(hub_diameter)},
    {{"rod.journal_length_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "journal at the rod's tail end, mm"}, F(journal_length)},
    {{"shell.outer_diameter_mm", SW_KEY_NUMBER, MM, 0, 1e4, 1, 0, "shell outer diameter D, mm"}, F(shell_diameter)},
    {{"shell.length_mm", SW_KEY_NUMBER, MM, 0, 1e4, 1, 0, "shell length along the body, mm"}, F(shell_length)},
    {{"shell.wall_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "shell wall thickness, mm"}, F(shell_wall)},
    {{"shell.pin_diameter_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "link pin diameter, mm"}, F(pin_diameter)},
    {{"shell.clearance_mm", SW_KEY_NUMBER, MM, 0, 10, 0, 0, "print clearance, mm"}, F(clearance)},
    {{"shell.side_length_mm", SW_KEY_NUMBER, MM, 0, 1e4, 1, 0, "ring length at its sides, 90 deg from the pins, mm"}, F(shell_side_length)},
    {{"shell.web_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "web thickness (the plate with the slot), mm"}, F(web_thickness)},
    {{"shell.lug_wall_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "material around the pin holes, mm"}, F(lug_wall)},
    {{"anchor.slope_holes_deg", SW_KEY_LIST, SW_DEG, 0, 90, 0, 1, "slope angles of the mounting holes, deg"}, F(slope_holes)},
    {{"anchor.slope_deg", SW_KEY_NUMBER, SW_DEG, 0, 90, 0, 1, "slope theta of the hole in use, deg"}, F(slope)},
    {{"anchor.foot_width_mm", SW_KEY_NUMBER, MM, 0, 1e4, 0, 0, "foot plate width (0 = no feet), mm"}, F(foot_width)},
    {{"anchor.foot_thickness_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "foot plate thickness, mm"}, F(foot_thickness)},
    {{"anchor.foot_below_axis_mm", SW_KEY_NUMBER, MM, 0, 1e4, 0, 0, "foot lower edge below the body axis, mm"}, F(foot_below_axis)},
    {{"anchor.length_mm", SW_KEY_NUMBER, MM, 0, 1e4, 1, 0, "anchor ring, rear face to front face, mm"}, F(anchor_length)},
    {{"motor.speed_rps", SW_KEY_NUMBER, 1, 0, 1000, 1, 0, "motor speed, rev/s"}, F(motor_rps)},
    {{"motor.stall_torque_Nm", SW_KEY_NUMBER, 1, 0, 1e4, 0, 0, "stall torque (0 = no torque line), N m"}, F(stall_torque)},
    {{"motor.no_load_rps", SW_KEY_NUMBER, 1, 0, 1e4, 0, 0, "no-load speed (0 = no torque line), rev/s"}, F(no_load_rps)},
    {{"motor.body_diameter_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "motor body diameter, mm"}, F(motor_diameter)},
    {{"motor.shaft_diameter_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "motor shaft diameter (hex: across flats), mm"}, F(shaft_diameter)},
    {{"motor.shaft_flat_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "D-flat shaft: thickness across the flat, mm"}, F(shaft_flat)},
    {{"motor.shaft_length_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "shaft length beyond the motor face, mm"}, F(shaft_length)},
    {{"motor.boss_diameter_mm", SW_KEY_NUMBER, MM, 0, 1e3, 0, 0, "bearing boss on the motor face (0 = none), mm"}, F(boss_diameter)},
    {{"motor.coupling", SW_KEY_INTEGER, 1, 1, 2, 0, 0, "rod socket for the shaft: 1 = D-flat, 2 = hex"}, F(coupling)},
    {{"motor.screw_diameter_mm", SW_KEY_NUMBER, MM, 0, 1e3, 1, 0, "motor face screws, mm"}, F(screw_diameter)},
    {{"motor.screw_count", SW_KEY_INTEGER, 1, 0, 12, 0, 0, "motor face screws (0 = none)"}, F(screw_count)},
    {{"motor.screw_circle_mm", SW_KEY_NUMBER, MM, 0, 1e3, 0, 0, "diameter of the motor's screw circle, mm"}, F(screw_circle)},
    {{"motor.mass_g", SW_KEY_NUMBER, 1e-3, 0, 1e7, 0, 0, "motor mass (for mass_g: auto), g"}, F(motor_mass)},
    {{"material.density_g_per_cm3", SW_KEY_NUMBER, 1e3, 0, 100, 1, 0, "density of the printing material, g/cm^3"}, F(density)},
    {{"printer.bed_x_mm", SW_KEY_NUMBER, MM, 0, 1e4, 1, 0, "printer's bed along x, mm"}, F(bed_x)},
    {{"printer.bed_y_mm", SW_KEY_NUMBER, MM, 0, 1e4, 1, 0, "printer's bed along y, mm"}, F(bed_y)},
    {{"printer.bed_z_mm", SW_KEY_NUMBER, MM, 0, 1e4, 1, 0, "printer's build height, mm"}, F(bed_z)},
    {{"printer.nozzle_mm", SW_KEY_NUMBER, MM, 0, 5, 1, 0, "printer's nozzle diameter, mm"}, F(nozzle)},
    {{"printer.layer_mm", SW_KEY_NUMBER, MM, 0, 5, 1, 0, "layer height (at most the nozzle), mm"}, F(layer_height)},
    {{"mass_g", SW_KEY_NUMBER, 1e-3, 0, 1e7, 1, 0, "mass of the whole robot, g"}, F(mass)},
};
#define NKEYS (sizeof keys / sizeof keys[0])

size_t sw_design_key_count(void) { return NKEYS; }

const sw_key_info *sw_design_key(size_t i) { return i < NKEYS ? &keys[i].info : NULL; }

static const key_entry *find(const char *key)
{
    if (!key) return NULL;
    for (size_t i = 0; i < NKEYS; i++)
        if (strcmp(keys[i].info.key, key) == 0) return &keys[i];
    return NULL;
}

const sw_key_info *sw_design_key_find(const char *key)
{
    const key_entry *e = find(key);
    return e ? &e->info : NULL;
}

const char *sw_design_key_suggest(const char *key)
{
    const char *names[NKEYS];
    for (size_t i = 0; i < NKEYS; i++) names[i] = keys[i].info.key;
    return key ? sw__suggest_among(key, names, NKEYS) : NULL;
}

static int check_range(const sw_key_info *k, double v)
{
    if (!isfinite(v)) return sw__seterr(SW_ERR_RANGE, "%s: value must be a finite number", k->key);
    int lo_bad = k->min_open ? !(v > k->min) : !(v >= k->min);
    int hi_bad = k->max_open ? !(v < k->max) : !(v <= k->max);
    if (lo_bad || hi_bad)
        return sw__seterr(SW_ERR_RANGE, "%s = %g is out of range %c%g, %g%c (%s)", k->key, v,
                          k->min_open ? '(' : '[', k->min, k->max, k->max_open ? ')' : ']',
                          k->help);
    return SW_OK;
}

int sw_design_set(sw_design *d, const char *key, double value)
{
    const key_entry *e = find(key);
    if (!e) {
        const char *s = sw_design_key_suggest(key);
        return sw__seterr(SW_ERR_INVALID, "unknown design key '%s'%s%s%s", key ? key : "(null)",
                          s ? " (did you mean '" : "", s ? s : "", s ? "'?)" : "");
    }
    if (e->info.type != SW_KEY_NUMBER && e->info.type != SW_KEY_INTEGER)
        return sw__seterr(SW_ERR_INVALID, "design key '%s' is not a number", key);
    int st = check_range(&e->info, value);
    if (st) return st;
    /* an integer key takes whole numbers from every caller, as from a file */
    if (e->info.type == SW_KEY_INTEGER && value != floor(value))
        return sw__seterr(SW_ERR_RANGE, "%s = %g: must be a whole number", key, value);
    *(double *)((char *)d + e->offset) = value * e->info.scale;
    if (e->offset == offsetof(sw_design, mass)) d->mass_auto = 0; /* a mass given is no longer weighed */
    return SW_OK;
}

int sw_design_get(const sw_design *d, const char *key, double *out)
{
    const key_entry *e = find(key);
    if (!e || (e->info.type != SW_KEY_NUMBER && e->info.type != SW_KEY_INTEGER))
        return sw__seterr(SW_ERR_INVALID, "unknown numeric design key '%s'", key ? key : "(null)");
    *out = *(const double *)((const char *)d + e->offset) / e->info.scale;
    return SW_OK;
}

void sw_design_derive(sw_derived *out, const sw_design *d)
{
    memset(out, 0, sizeof *out);
    double sa = sin(d->helix_angle), ca = cos(d->helix_angle);
    double n = d->coils, L = d->rod_length;
    out->amplitude = L * ca / (2.0 * SW_PI * n);
    out->axial_length = L * sa;
    out->wavelength = out->axial_length / n;
    out->omega = 2.0 * SW_PI * d->motor_rps;
    out->wave_speed_bound = out->amplitude * out->omega * cos(d->slope);
    out->helix_diameter = 2.0 * out->amplitude;
    out->inner_diameter = d->shell_diameter - 2.0 * d->shell_wall;
    out->helix_envelope = out->helix_diameter + d->rod_diameter;
    /* Backbone (SPEC §2): dp/ds = (sin a, -cos a cos t sin phi, -cos a sin t
     * sin phi), |dp/ds| = g = sqrt(sin^2 a + cos^2 a sin^2 phi); its arc
     * length is L <g>, averaged over one phase period (Simpson). */
    const int m = 256;
    double acc = 0.0;
    for (int i = 0; i <= m; i++) {
        double ph = 2.0 * SW_PI * i / m, sp = sin(ph);
        double g = sqrt(sa * sa + ca * ca * sp * sp);
        acc += g * ((i == 0 || i == m) ? 1.0 : (i % 2 ? 4.0 : 2.0));
    }
    out->backbone_length = L * acc / (3.0 * m);
    /* Curvature |kappa| = sin a cos a k |cos phi| / g^3 (k = 2 pi n / L),
     * largest at phi = 0: cos a k / sin^2 a. */
    double k = 2.0 * SW_PI * n / L;
    out->max_curvature = ca * k / (sa * sa);
    out->min_bend_radius = 1.0 / out->max_curvature;
    out->shell_count = d->shell_length > 0 ? (int)floor(out->backbone_length / d->shell_length + 0.5) : 0;
    if (out->shell_count < 1) out->shell_count = 1;
    out->slope_in_hole_set = 0;
    for (int i = 0; i < d->n_slope_holes; i++)
        if (fabs(d->slope_holes[i] - d->slope) < 1e-9) out->slope_in_hole_set = 1;
}

int sw_design_validate(const sw_design *d)
{
    if (!d) return sw__seterr(SW_ERR_INVALID, "design is NULL");
    for (size_t i = 0; i < NKEYS; i++) {
        const sw_key_info *k = &keys[i].info;
        if (k->type != SW_KEY_NUMBER) continue;
        double v = *(const double *)((const char *)d + keys[i].offset) / k->scale;
        int st = check_range(k, v);
        if (st) return st;
    }
    if (d->n_slope_holes < 1 || d->n_slope_holes > SW_MAX_SLOPE_HOLES)
        return sw__seterr(SW_ERR_RANGE, "anchor.slope_holes_deg: %d holes; give 1 to %d",
                          d->n_slope_holes, SW_MAX_SLOPE_HOLES);
    for (int i = 0; i < d->n_slope_holes; i++) {
        double v = d->slope_holes[i] / SW_DEG;
        if (!isfinite(v) || v < 0 || v >= 90)
            return sw__seterr(SW_ERR_RANGE, "anchor.slope_holes_deg[%d] = %g is out of range [0, 90)", i, v);
        if (i > 0 && !(d->slope_holes[i] > d->slope_holes[i - 1]))
            return sw__seterr(SW_ERR_RANGE, "anchor.slope_holes_deg must be strictly ascending (%g after %g)",
                              v, d->slope_holes[i - 1] / SW_DEG);
    }
    if (!(2.0 * d->shell_wall < d->shell_diameter))
        return sw__seterr(SW_ERR_RANGE, "shell.wall_mm = %g leaves no inside in a %g mm shell",
                          d->shell_wall / MM, d->shell_diameter / MM);
    if ((d->stall_torque > 0) != (d->no_load_rps > 0))
        return sw__seterr(SW_ERR_RANGE, "motor: give both stall_torque_Nm and no_load_rps, or neither");
    sw_derived dv;
    sw_design_derive(&dv, d);
    if (dv.helix_envelope > dv.inner_diameter)
        return sw__seterr(SW_ERR_RANGE,
                          "the helix does not fit the shells: helix diameter %.2f mm + rod %.2f mm = %.2f mm "
                          "> shell inner diameter %.2f mm (D %.2f mm - 2 x wall %.2f mm)",
                          dv.helix_diameter / MM, d->rod_diameter / MM, dv.helix_envelope / MM,
                          dv.inner_diameter / MM, d->shell_diameter / MM, d->shell_wall / MM);
    /* The body tube (radius D/2) around the backbone folds on itself where
     * the backbone bends tighter than D/2: the surface model is then void. */
    double R = 0.5 * d->shell_diameter;
    if (dv.min_bend_radius <= R)
        return sw__seterr(SW_ERR_RANGE,
                          "the body bends too tightly: backbone bend radius %.2f mm <= shell radius %.2f mm "
                          "(raise rod.helix_angle_deg or rod.length_mm, or lower rod.coils)",
                          dv.min_bend_radius / MM, R / MM);
    if (d->layer_height > d->nozzle)
        return sw__seterr(SW_ERR_RANGE, "printer.layer_mm = %g is thicker than the nozzle (printer.nozzle_mm = %g)",
                          d->layer_height / MM, d->nozzle / MM);
    if (d->foot_width > 0 && d->foot_below_axis <= 0)
        return sw__seterr(SW_ERR_RANGE, "anchor.foot_below_axis_mm must be > 0 when the anchors have feet");
    return SW_OK;
}
