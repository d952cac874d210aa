/* Internal pieces of the HTML report (src/report*.c; not installed):
 * a growable text buffer, the PLplot SVG plots, the mesh renderer, the
 * readers of the optimizer's and the parts export's output files and the
 * section "Against the paper". */
#ifndef SIDEWIND_REPORT_INTERNAL_H
#define SIDEWIND_REPORT_INTERNAL_H

#include <stddef.h>

#include "base/internal.h"
#include "sidewind/mesh.h"
#include "sidewind/validate.h"

/* ---- a growable text buffer (report_util.c) ------------------------------ */

typedef struct rb_buf {
    char *s;    /* NUL-terminated when n > 0 */
    size_t n, cap;
    int oom;    /* an allocation failed: the content is incomplete */
} rb_buf;

void rb_free(rb_buf *b);
void rb_write(rb_buf *b, const char *s, size_t n);
void rb_puts(rb_buf *b, const char *s);
void rb_printf(rb_buf *b, const char *fmt, ...) SW_PRINTF(2, 3);
/* Text escaped for HTML (& < > " '). */
void rb_html(rb_buf *b, const char *s);
/* Base64 of n bytes. */
void rb_base64(rb_buf *b, const unsigned char *p, size_t n);

/* ---- plots: PLplot's svg device (report_plot.c) ----------------------------
 *
 * Colours are indices into the report's palette: 0 black, 1.. the
 * candidates' colours (colour-blind safe), RP_GREY. Markers are Unicode
 * glyphs drawn as text (PLplot's svg device writes text elements). */

enum { RP_BLACK = 0, RP_GREY = 9, RP_LIGHTGREY = 10, RP_NCOLOURS = 11 };

typedef struct rp_series {
    const char *label;     /* legend text; NULL: not in the legend */
    int n;
    const double *x, *y;   /* NaN in x or y: a gap */
    int colour;
    int line_style;        /* 1..8 (PLplot's); 0: no line */
    double line_width;
    const char *marker;    /* UTF-8 glyph drawn at every point, or NULL */
    const char *legend_marker; /* glyph shown in the legend only (if marker is NULL) */
    double marker_scale;
    const double *value;   /* optional per-point values for the colour map (NULL: `colour`) */
} rp_series;

#define RP_MAX_SERIES 64
#define RP_MAX_NOTES 96

typedef struct rp_note {
    double x, y;           /* data coordinates (y before the log) */
    const char *text;
    int colour;
} rp_note;

typedef struct rp_plot {
    const char *title, *xlabel, *ylabel;
    double xmin, xmax, ymin, ymax;  /* NaN: from the data */
    int ymin_zero;         /* with automatic y range: start at 0 */
    int logy;              /* log10 y axis (values <= 0 are gaps) */
    int n_series;
    rp_series s[RP_MAX_SERIES];
    /* continuous colour map for series with `value` */
    int colour_bar;
    double vmin, vmax;
    const char *vlabel;
    int n_notes;           /* small text next to data points */
    rp_note notes[RP_MAX_NOTES];
    double width, height;  /* SVG size (px) */
} rp_plot;

/* Draw plot p with PLplot's "svg" device and append the SVG element
 * (no XML prolog, ids prefixed with id_prefix, scalable to its container).
 * Serialised internally (PLplot has one global state).  SW_ERR_INTERNAL
 * when the device is missing or PLplot aborts. */
int rp_plot_svg(rb_buf *out, const rp_plot *p, const char *id_prefix);
/* "#rrggbb" of palette colour c. */
void rp_colour_hex(int c, char out[8]);

/* ---- renders of part meshes (report_render.c) ------------------------------ */

/* Orthographic view of mesh m (any unit) from azimuth az and elevation el
 * (deg; the view looks from the direction (cos el cos az, cos el sin az,
 * sin el) at the mesh's centre, z up), flat shaded with feature lines, as a
 * PNG image of w x h pixels (h = 0: from the view's aspect); appended to out
 * as base64, with the height used in *h_out (may be NULL). */
int rr_render_png_base64(rb_buf *out, const sw_mesh *m, double az_deg, double el_deg, int w, int h,
                         const unsigned char rgb[3], int *h_out);

/* PNG (8-bit RGB, rows of w * 3 bytes, top first) of an image, appended to
 * png; also used by the MPM snapshots (src/mpm_io.c). */
int rr_png_encode(rb_buf *png, const unsigned char *rgb, int w, int h);

/* ---- reading the optimizer's and the parts export's files (report_files.c) */

#define RF_MAX_VARS 16
#define RF_MAX_TERRAINS 8
#define RF_MAX_CONSTRAINTS 32
#define RF_TEXT 256

typedef struct rf_constraint {
    char quantity[64];
    double min, max, value;
    int applies, holds, implicit;
} rf_constraint;

typedef struct rf_study {
    char dir[1024];
    char name[128];
    char objective[64];          /* "maximize speed" */
    char objective_quantity[64]; /* "speed_mm_s" */
    char algorithm[RF_TEXT], constraint_handling[64], discrete[RF_TEXT];
    char stop_reason[2 * RF_TEXT], best_status[32], best_design[RF_TEXT];
    int found, feasible, minimize;
    double best_objective, wall_time;
    long evaluations, failed, infeasible, stuck, best_evaluation, seed;
    int n_vars;
    char var[RF_MAX_VARS][64];
    double best_x[RF_MAX_VARS];
    int n_terrains;
    char terrain[RF_MAX_TERRAINS][64];
    char terrain_dh[RF_MAX_TERRAINS][16];
    double weight[RF_MAX_TERRAINS];
    int n_constraints;
    rf_constraint cons[RF_MAX_CONSTRAINTS];
    int n_phi, n_psi;
    double tol;
    /* history.csv: one row per evaluation */
    size_t n;
    long *index;
    double *x;        /* n * n_vars */
    double *obj;      /* NaN: failed; inf: stuck cost of transport */
    char (*stage)[12];
    char (*status)[20];
} rf_study;

/* Read dir/summary.json and dir/history.csv.  SW_ERR_IO (missing),
 * SW_ERR_PARSE (malformed, with the file and the reason). */
int rf_study_load(rf_study *s, const char *dir);
void rf_study_free(rf_study *s);

#define RF_MAX_PARTS 40

typedef struct rf_part {
    char name[64], file[256], format[16];
    int count, plate;
    long triangles, vertices;    /* -1: not given */
    double volume_mm3, mass_g;   /* NaN: not given */
    double bbox_min[3], bbox_max[3];
    int has_bbox;
    int checks_known, checks_ok; /* closed, manifold, outward, no self-intersection, no degenerate face, volume > 0 */
    char checks[RF_TEXT];        /* what failed, or "" */
} rf_part;

typedef struct rf_parts {
    char path[1100];             /* the manifest read */
    char dir[1024];
    char design[128];            /* "" when the manifest does not say */
    char generator[64], format[16];
    double tolerance_mm, angle_deg, density;
    double printed_g, motor_g, total_g;
    double bend_needed_deg, bend_allowed_deg;
    int n_parts;
    rf_part parts[RF_MAX_PARTS];
} rf_parts;

/* Read a parts.json manifest, tolerant of missing fields (they stay NaN,
 * -1 or ""); SW_ERR_IO / SW_ERR_PARSE when it cannot be read at all. */
int rf_parts_load(rf_parts *p, const char *path);

/* ---- the section "Against the paper" (report_validate.c) ------------------------
 *
 * sw_validate() on one design and terrain (the report's first candidate
 * and first terrain) at the report's model options, with the resolution
 * check; the page shows its findings and curves as they are in the result. */

typedef struct rv_section {
    int run;                   /* rv_compute was called: the section is in the page */
    sw_validate_result *res;   /* NULL when sw_validate could not run */
    char error[600];           /* why it could not run */
    char unchecked[600];       /* why the resolution check was not made, or "" */
    sw_design d;
    char label[96], terrain[64];
    rb_buf fig_slope, fig_motor;
    long solves;               /* steady states solved */
} rv_section;

/* Run the experiments and draw both curves.  An experiment that cannot run
 * (sw_validate's error) is not an error of the report: the section says
 * why.  SW_ERR_NOMEM / SW_ERR_INTERNAL (a plot) are returned. */
int rv_compute(rv_section *v, const sw_design *d, const char *label, const sw_terrain *t, const sw_model_options *m,
               int threads);
/* The navigation link, the summary's line and the section (secno). */
void rv_write_nav(rb_buf *b, const rv_section *v);
void rv_write_summary(rb_buf *b, const rv_section *v);
void rv_write(rb_buf *b, const rv_section *v, int secno);
void rv_free(rv_section *v);

#endif
