/* sidewind: the parametric robot design (SPEC §1-§2).
 *
 * sw_design is a plain struct so that C programs and ctypes scripts can set
 * fields directly.  Fields are SI (m, rad, kg) unless their name says
 * otherwise.  Files name every value by a key with its unit
 * ("rod.helix_angle_deg"); sw_design_set()/sw_design_get() convert. */
#ifndef SIDEWIND_DESIGN_H
#define SIDEWIND_DESIGN_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define SW_MAX_SLOPE_HOLES 16
#define SW_NAME_MAX 64

typedef struct sw_design {
    char name[SW_NAME_MAX];
    /* helix rod */
    double helix_angle;    /* alpha, rad, in (0, pi/2) */
    double coils;          /* n, >= 1 */
    double rod_length;     /* L, arc length of the helix, m */
    double rod_diameter;   /* m */
    /* body shells */
    double shell_diameter; /* D, outer, m */
    double shell_length;   /* along the body axis, m */
    double shell_wall;     /* radial wall thickness, m */
    double pin_diameter;   /* link pins, m */
    double clearance;      /* print clearance, m */
    /* head and tail anchors */
    int n_slope_holes;
    double slope_holes[SW_MAX_SLOPE_HOLES]; /* rad, ascending */
    double slope;          /* theta: the hole in use, rad, in [0, pi/2) */
    double foot_width;     /* m; 0 = no feet */
    double foot_thickness; /* m */
    double foot_below_axis;/* lower edge of the foot below the body axis, m */
    /* motor */
    double motor_rps;      /* rev/s */
    double stall_torque;   /* N m; 0 = no torque line given */
    double no_load_rps;    /* rev/s; 0 = no torque line given */
    /* whole robot */
    double mass;           /* kg */
    /* printable parts (issue 3; docs/parts.md) */
    double hub_diameter;   /* rod coupling hub at the head end, m */
    double journal_length; /* rod journal at the tail end, m */
    double shell_side_length; /* ring length at the sides, 90 deg from the pins, m */
    double web_thickness;  /* shell web holding the slot, m */
    double lug_wall;       /* material around the pin holes, m */
    double anchor_length;  /* anchor ring, rear face to front face, m */
    double motor_diameter; /* motor body, m */
    double shaft_diameter; /* motor shaft, m */
    double shaft_flat;     /* D-flat shaft: across the flat, m */
    double shaft_length;   /* shaft beyond the motor face, m */
    double boss_diameter;  /* bearing boss on the motor face, m */
    double coupling;       /* rod socket: 1 = D-flat, 2 = hex (a whole number) */
    double screw_diameter; /* motor face screws, m */
    double screw_count;    /* a whole number; 0 = none */
    double screw_circle;   /* diameter of the screw circle, m */
    double motor_mass;     /* kg */
    double density;        /* printing material, kg/m^3 */
    /* mass_g: auto in a design file: mass is to be the printed parts' (at
     * density, N shells) plus motor_mass; the loader only sets this flag,
     * sw_parts_resolve_mass() (parts.h) sets mass; written back as "auto" */
    int mass_auto;
    /* the user's printer (printer.*; docs/parts.md): every part is checked
     * against its bed, a rod longer than the bed is split (sw_parts_export) */
    double bed_x, bed_y, bed_z; /* build volume, m */
    double nozzle;         /* nozzle diameter, m */
    double layer_height;   /* layer height, m */
} sw_design;

/* Quantities derived from a design, computed once by sw_design_derive(). */
typedef struct sw_derived {
    double amplitude;        /* A = L cos(alpha) / (2 pi n), m */
    double axial_length;     /* X = L sin(alpha), m */
    double wavelength;       /* axial wavelength X / n, m */
    double omega;            /* motor speed, rad/s */
    double wave_speed_bound; /* L omega cos(theta) cos(alpha) / (2 pi n), m/s */
    double backbone_length;  /* arc length of the planar backbone, m */
    double helix_diameter;   /* 2A, m */
    double inner_diameter;   /* D - 2 wall, m */
    double helix_envelope;   /* helix diameter + rod diameter, m */
    double max_curvature;    /* of the backbone, 1/m */
    double min_bend_radius;  /* 1 / max_curvature, m */
    int shell_count;         /* shells strung along the backbone */
    int slope_in_hole_set;   /* slope equals one of the holes (to 1e-9 rad) */
} sw_derived;

/* The embedded default: the paper's robot (Huang, Ming, Yin), 15 deg hole,
 * 1.5 rev/s.  designs/huang2023.yaml holds the same values. */
void sw_design_default(sw_design *out);

/* Range checks of every field and the geometric checks (the helix fits
 * inside the shells, the shell tube does not fold on itself).  Returns
 * SW_ERR_RANGE with a message naming the key and the numbers. */
int sw_design_validate(const sw_design *d);

/* Derived quantities; does not validate. */
void sw_design_derive(sw_derived *out, const sw_design *d);

/* ---- keys: the names files, sweeps and optimizers use ------------------ */

typedef enum { SW_KEY_NUMBER, SW_KEY_INTEGER, SW_KEY_STRING, SW_KEY_LIST } sw_key_type;

typedef struct sw_key_info {
    const char *key;     /* "rod.helix_angle_deg" */
    sw_key_type type;
    double scale;        /* file value * scale = struct (SI) value */
    double min, max;     /* range in file units */
    int min_open, max_open; /* 1 if the bound itself is excluded */
    const char *help;    /* one line, with the unit */
} sw_key_info;

/* Number of design keys, and the i-th (NULL past the end). */
size_t sw_design_key_count(void);
const sw_key_info *sw_design_key(size_t i);
/* Look a key up by name; NULL if unknown. */
const sw_key_info *sw_design_key_find(const char *key);
/* The known key closest to an unknown one (for "did you mean"), or NULL. */
const char *sw_design_key_suggest(const char *key);

/* Set or get a numeric key in file units (mm, deg, rps, g).  Set checks the
 * key's range (SW_ERR_RANGE) and rejects unknown keys (SW_ERR_INVALID). */
int sw_design_set(sw_design *d, const char *key, double value);
int sw_design_get(const sw_design *d, const char *key, double *out);
/* Set any key (number, list, string) from its text as a design file gives
 * it, with the file reader's checks: "3", "auto" (mass_g), "[0, 15, 30]"
 * (anchor.slope_holes_deg), "my-robot" (name).  An unknown key gets the
 * file reader's "did you mean".  Checks the key's own range only, not the
 * whole design (sw_design_validate() once all keys are set); d is left
 * alone on an error.  SW_ERR_PARSE (unknown key, wrong type, bad syntax),
 * SW_ERR_RANGE or SW_ERR_LIMIT; messages start with the key. */
int sw_design_set_text(sw_design *d, const char *key, const char *text);

#ifdef __cplusplus
}
#endif
#endif
