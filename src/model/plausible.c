/* Plausibility of a valid design (sw_design_plausibility, issue 17): values
 * inside a key's range that are far outside what a single-motor sidewinding
 * robot of this kind can be, and that a unit slip explains (an angle typed in
 * radians, a motor speed in rad/s or rpm, a mass in kg, a length in m or
 * cm).  Warnings, not errors; a file of its own because the ranges below are
 * judgement about robots, not the model's contract (SPEC §7 keeps the hard
 * ranges in design.c's key table).  The reference is the paper's robot:
 * anchor slope 15 deg, helix 60 deg, motor 1.5 rev/s, 245 g, rod 350 mm,
 * shell 40 mm (docs/cli.md, "Plausibility warnings"). */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "sidewind/io.h"

#define PI 3.14159265358979323846

/* "KEY = V: WHAT? V UNIT = X TARGET" */
static void add(sw_plausibility *w, const char *key, double v, const char *what, const char *unit, double x,
                const char *target)
{
    if (w->n >= SW_MAX_PLAUSIBILITY) return;
    snprintf(w->msg[w->n++], sizeof w->msg[0], "%s = %g: %s? %g %s = %.3g %s", key, v, what, v, unit, x, target);
}

/* An angle in deg below 1.6 (a quarter turn is 1.571 rad): no anchor slope
 * or helix of a robot that moves is under 1.6 deg, every such number reads as
 * a plausible angle in radians. */
static void angle(sw_plausibility *w, const char *key, double deg)
{
    if (deg > 0 && deg < 1.6)
        add(w, key, deg, "radians", "rad", deg * 180 / PI, "deg");
}

/* A speed in rev/s over 20 (1200 rpm at the rod: the gear motors that
 * turn such a rod through sand give 0.5-5 rev/s): rad/s when /2pi is
 * plausible, else rpm. */
static void speed(sw_plausibility *w, const char *key, double rps)
{
    if (!(rps > 20)) return;
    if (rps / (2 * PI) <= 20)
        add(w, key, rps, "rad/s", "rad/s", rps / (2 * PI), "rev/s");
    else
        add(w, key, rps, "rpm", "rpm", rps / 60, "rev/s");
}

/* A mass in g under `lo` that is plausible in kg (times 1000 within the
 * robot's range). */
static void mass(sw_plausibility *w, const char *key, double g, double lo)
{
    if (g > 0 && g < lo) add(w, key, g, "kg", "kg", g * 1000, "g");
}

/* A length in mm under `lo` mm: in m when times 1000 is at least lo, else
 * in cm when times 10 is. */
static void length(sw_plausibility *w, const char *key, double mm, double lo)
{
    if (!(mm > 0 && mm < lo)) return;
    if (mm < 1 && mm * 1000 >= lo) add(w, key, mm, "metres", "m", mm * 1000, "mm");
    else if (mm * 10 >= lo) add(w, key, mm, "centimetres", "cm", mm * 10, "mm");
}

static double get(const sw_design *d, const char *key)
{
    double v = NAN;
    if (sw_design_get(d, key, &v)) return NAN;
    return v;
}

int sw_design_plausibility(const sw_design *d, sw_plausibility *w)
{
    memset(w, 0, sizeof *w);
    if (!d) return 0;
    angle(w, "anchor.slope_deg", get(d, "anchor.slope_deg"));
    for (int i = 0; i < d->n_slope_holes; i++) {
        char key[48];
        snprintf(key, sizeof key, "anchor.slope_holes_deg[%d]", i);
        angle(w, key, d->slope_holes[i] * 180 / PI);
    }
    angle(w, "rod.helix_angle_deg", get(d, "rod.helix_angle_deg"));
    speed(w, "motor.speed_rps", get(d, "motor.speed_rps"));
    speed(w, "motor.no_load_rps", get(d, "motor.no_load_rps"));
    /* the robot carries its motor (95 g here, 10 g for the smallest gear
     * motors): under 5 g it cannot be; a motor under 1 g neither */
    if (!d->mass_auto) mass(w, "mass_g", get(d, "mass_g"), 5);
    mass(w, "motor.mass_g", get(d, "motor.mass_g"), 1);
    /* the lengths that set the robot's size; the small ones (walls,
     * clearances) are plausible in mm and in cm alike and are not checked.
     * A rod must coil around a shell that holds a motor: under 50 mm it
     * cannot; a shell under 10 mm holds no motor; no motor is under 8 mm;
     * no printer bed is under 50 mm. */
    length(w, "rod.length_mm", get(d, "rod.length_mm"), 50);
    length(w, "shell.outer_diameter_mm", get(d, "shell.outer_diameter_mm"), 10);
    length(w, "motor.body_diameter_mm", get(d, "motor.body_diameter_mm"), 8);
    length(w, "printer.bed_x_mm", get(d, "printer.bed_x_mm"), 50);
    length(w, "printer.bed_y_mm", get(d, "printer.bed_y_mm"), 50);
    length(w, "printer.bed_z_mm", get(d, "printer.bed_z_mm"), 50);
    return w->n;
}
