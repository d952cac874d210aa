/* The slicer settings written beside each exported part (slicer.c; not
 * installed): a PrusaSlicer config file per part, and the brim rule behind
 * it.  A header of its own so that export.c and the tests reach slicer.c
 * without the module's shared internal.h growing. */
#ifndef SIDEWIND_PARTS_SLICER_H
#define SIDEWIND_PARTS_SLICER_H

#include "parts/internal.h"

#define SLICER_FIRST_LAYER_MM2 100.0 /* a part with a smaller first layer gets a brim (issue 15) */
#define SLICER_BRIM_MIN_MM 3.0       /* the narrowest brim written: about four first-layer lines */
#define SLICER_BRIM_MAX_MM 10.0      /* the widest: wider only costs peeling time */
#define SLICER_SUPPORT_DEG 45.0      /* support_material_threshold: orient.c's overhang limit */
/* The share of the brim's estimate the rule counts on: the estimate is high
 * where the brims of near loops overlap (measured: 26 % over PrusaSlicer's
 * brim on the default rod_1, whose contact strips lie 3-6 mm apart; 6 % on
 * the shell) */
#define SLICER_BRIM_CREDIT 0.75

/* The first layer's outline, the section of m at height h (orient.c's
 * first layer at zmin + layer / 2): its area, the perimeter of its outer
 * loops (counter-clockwise seen from +z: the ones a brim of type
 * outer_only goes around; holes are clockwise) and how many there are. */
typedef struct {
    double area_mm2;
    double outer_perimeter_mm;
    int outer_loops;
    int open_chains; /* section segments that did not close into a loop (0 for a closed mesh) */
} slicer_outline;

int slicer_outline_at(slicer_outline *out, const sw_part_mesh *m, double h);
/* The brim's area estimated by Steiner's formula for each outer loop,
 * P w + pi w^2 (exact for convex loops; an overestimate where the brims of
 * near loops overlap or a loop is concave enough to fold its offset). */
double slicer_brim_area_mm2(const slicer_outline *o, double w_mm);
/* The brim width (mm) of the rule: 0 when the first layer already has
 * SLICER_FIRST_LAYER_MM2; else the least whole millimetre from
 * SLICER_BRIM_MIN_MM with area + SLICER_BRIM_CREDIT x estimate >= that, at
 * most SLICER_BRIM_MAX_MM. */
double slicer_brim_mm(const slicer_outline *o);

/* What a part's settings file says. */
typedef struct {
    double layer_mm, nozzle_mm, bed_mm[3];
    int supports;       /* support_material with support_material_auto at SLICER_SUPPORT_DEG */
    double brim_mm;     /* 0: none */
    double first_layer_mm2, brim_estimate_mm2;
} slicer_settings;

/* The settings of part m (in its print pose, stats s at layer_mm) on the
 * printer of p: *out filled. */
int slicer_settings_for(slicer_settings *out, const sw_part_mesh *m, const print_stats *s, const pgeo *p,
                        double layer_mm);
/* Write them as a PrusaSlicer config, under a temporary name handed to
 * `set` (published with the export's other files), to dir/NAME.ini, for
 * the part's mesh file `file` (its name in dir); `label`
 * (parts_file_label) heads it. */
int slicer_write_ini(const slicer_settings *st, const char *dir, const char *name, const char *file,
                     const char *label, sw__out_set *set);

/* The part's object settings for a 3MF (PrusaSlicer's Metadata/Slic3r_PE_model.config): the
 * <metadata type="object"> lines for layer height, brim and supports; printer settings (nozzle,
 * bed, first layer height) are not object settings and stay in the .ini.  The length, or -1 when
 * cap is too small. */
int slicer_3mf_metadata(const slicer_settings *st, char *buf, size_t cap);

#endif
