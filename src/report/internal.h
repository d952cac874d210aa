/* Internal pieces of the HTML report (src/report/; not installed): a
 * growable text buffer, the PLplot SVG plots, the mesh renderer, the
 * report's own state (struct sw_report) shared by its files, the HTML
 * helpers, the figures, the computations, the page's writers and the
 * section "Against the paper".  The optimizer's and the export's output
 * files are read through their modules' readers (sw_opt_output_load,
 * sw_parts_manifest_load). */
#ifndef SIDEWIND_REPORT_INTERNAL_H
#define SIDEWIND_REPORT_INTERNAL_H

#include <stddef.h>

#include "base/internal.h"
#include "sidewind/experiments.h"
#include "sidewind/mesh.h"
#include "sidewind/optimize.h"
#include "sidewind/parts.h"
#include "sidewind/report.h"
#include "sidewind/validate.h"

/* ---- a growable text buffer (util.c) ------------------------------ */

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

/* ---- plots: PLplot's svg device (plot.c) ----------------------------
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

#define RP_MAX_SERIES 96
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
    /* optional error bars of series k: a vertical bar y +- yerr[k][i] with caps at
     * every point of the series (NaN or <= 0: none), drawn as <path class="errbar">
     * over the plot; tag[k] (may be NULL): each bar's data-tag attribute (the
     * report: the experiments file's line) */
    const double *yerr[RP_MAX_SERIES];
    const int *tag[RP_MAX_SERIES];
    /* 1: series k is left out of the automatic axis ranges (drawn where it
     * falls inside them): failed or invalid cases */
    unsigned char no_range[RP_MAX_SERIES];
    double width, height;  /* SVG size (px) */
} rp_plot;

/* Draw plot p with PLplot's "svg" device and append the SVG element
 * (no XML prolog, ids prefixed with id_prefix, scalable to its container),
 * then its legend as HTML (<div class="legend">, if a series has a label).
 * Serialised internally (PLplot has one global state).  SW_ERR_INTERNAL
 * when the device is missing or PLplot aborts. */
int rp_plot_svg(rb_buf *out, const rp_plot *p, const char *id_prefix);
/* "#rrggbb" of palette colour c. */
void rp_colour_hex(int c, char out[8]);

/* ---- renders of part meshes (render.c) ------------------------------ */

/* Orthographic view of mesh m (any unit) from azimuth az and elevation el
 * (deg; the view looks from the direction (cos el cos az, cos el sin az,
 * sin el) at the mesh's centre, z up), flat shaded with feature lines, as a
 * PNG image of w x h pixels (h = 0: from the view's aspect); appended to out
 * as base64, with the height used in *h_out (may be NULL). */
int rr_render_png_base64(rb_buf *out, const sw_mesh *m, double az_deg, double el_deg, int w, int h,
                         const unsigned char rgb[3], int *h_out);

/* ---- a study folder or a case-study database (files.c) ------------------- */

/* A study for the page: `dir` a folder of sidewind optimize (read with
 * sw_opt_output_load) or a case-study database file (sidewind study, read
 * through the sw_study_db_* API into the same struct). */
int rf_study_load(sw_opt_output *s, const char *dir);
/* A folder of a Pareto front (front.json, no summary.json; front.c). */
int rf_front_load(sw_opt_output *s, const char *dir);

/* ---- the section "Against the paper" (validate.c) ------------------------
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

/* ---- the section "Against measurements" (experiments.c) --------------------
 *
 * An experiments file (sidewind/experiments.h) read by
 * sw_report_add_experiments(): its rows evaluated on every terrain at the
 * report's model options, drawn as measured points with error bars on the
 * terrain's speed-vs-slope and speed-vs-motor-speed plots (for the rows
 * that belong to a candidate), and tabled against the model. */

typedef struct rx_terrain {
    sw_experiment_eval *ev; /* n rows (NULL until computed) */
    int st;                 /* sw_experiments_evaluate's status */
    char msg[600];          /* its message when st != SW_OK */
    double chi2;
    size_t n_res;           /* residuals (rows plus fitted headings) */
    int verdicts_ok, stuck_ok, stuck_total;
} rx_terrain;

/* Whether row e of the experiments belongs to design d on the plot over
 * `except` ("anchor.slope_deg" or "motor.speed_rps"): equal in every other
 * numeric design key (the name ignored). */
int rx_row_belongs(const sw_experiment *e, const sw_design *d, const char *except);

/* ---- the report's state (shared by report.c, compute.c, figures.c, page.c, sections.c) */

#define PI_EVAL 3.14159265358979323846 /* as src/cli/cmd_eval.c writes it */
#define G_EVAL 9.80665

typedef struct pt {
    double speed;  /* mm/s; NaN without a steady state */
    double cot;    /* cost of transport; inf when stuck */
    int stuck, st; /* st: sw_steady_solve's status (or the design's) */
} pt;

typedef struct tres {
    sw_steady_result r;
    int st;
    char msg[256];
    pt *slope, *rps;            /* the sweeps */
    pt holes[SW_MAX_SLOPE_HOLES];
} tres;

typedef struct render {
    rb_buf png[2];  /* base64 */
    int h[2];
    char note[300]; /* why there is no render */
} render;

typedef struct cand {
    sw_design d;
    char path[1024];
    char label[96];
    sw_parts_manifest *parts;
    char parts_note[1400];
    render *renders; /* one per part of the manifest */
} cand;

struct sw_report {
    int nd, nt, ns;
    cand c[SW_REPORT_MAX_DESIGNS];
    sw_terrain t[SW_REPORT_MAX_TERRAINS];
    int default_terrain;
    sw_opt_output s[SW_REPORT_MAX_STUDIES];
    char study_real[SW_REPORT_MAX_STUDIES][4096]; /* to add a folder once */
    int computed;
    sw_report_options o;
    char title[300];
    char command[4096];
    long long date;
    int nslope, nrps;
    double *slopes, *rpss;
    tres *res; /* nd * nt */
    rb_buf fig_slope[SW_REPORT_MAX_TERRAINS], fig_rps[SW_REPORT_MAX_TERRAINS], fig_cot[SW_REPORT_MAX_TERRAINS];
    rb_buf fig_conv[SW_REPORT_MAX_STUDIES], fig_pts[SW_REPORT_MAX_STUDIES][3];
    int n_pts[SW_REPORT_MAX_STUDIES];
    char pts_axes[SW_REPORT_MAX_STUDIES][3][160];
    rv_section val; /* "Against the paper" (validate.c) */
    sw_experiments *exp;                    /* sw_report_add_experiments (NULL: none) */
    unsigned char *exp_member;              /* rows x candidates: 1 on the slope plot, 2 on the motor plot */
    rx_terrain exp_t[SW_REPORT_MAX_TERRAINS]; /* its rows on each terrain (experiments.c) */
    sw_report_stats stats;
};

/* Candidate i's result on terrain k. */
static inline tres *rep_res(const sw_report *r, int i, int k) { return &r->res[(size_t)i * (size_t)r->nt + (size_t)k]; }
static inline double rep_deg(double rad) { return rad * 180.0 / PI_EVAL; }
/* Candidate i's colour and line style in every figure and table. */
static inline int rep_cand_colour(int i) { return 1 + i % 8; }
static inline int rep_cand_style(int i)
{
    static const int styles[8] = {1, 3, 4, 5, 2, 6, 7, 8}; /* solid, long dashes, ... */
    return styles[i % 8];
}

/* Drop what sw_report_compute() made (report.c). */
void rep_free_computed(sw_report *r);

/* ---- computations (compute.c) ------------------------------------------------ */

/* The two viewpoints of the renders (deg): from the front, right and
 * above, and from the opposite side, below. */
extern const double rc_view_az[2], rc_view_el[2];
/* The earlier candidate whose exported parts are the same meshes as
 * candidate i's (name, triangles, volume and size of every part), or -1. */
int rc_same_parts(const sw_report *r, int i);

/* ---- figures (figures.c) --------------------------------------------------- */

/* Terrain k's sweep plots (fig_slope, fig_rps, fig_cot) and study si's
 * plots (fig_conv, fig_pts); SW_ERR_NOMEM / SW_ERR_INTERNAL. */
int rg_plot_terrain(sw_report *r, int k);
int rg_plot_study(sw_report *r, int si);
/* The front of study si (s->front) into fig_conv[si] (front.c). */
int rg_plot_front(sw_report *r, int si);

/* ---- measurements (experiments.c) ------------------------------------------ */

/* Evaluate the rows on every terrain (a row without a steady state is not
 * an error: the table says so); SW_ERR_NOMEM. */
int rx_compute(sw_report *r, int threads);
void rx_free_computed(sw_report *r);
/* The measured points of candidate i on terrain k's slope plot (motor 0)
 * or motor-speed plot (motor 1): x (deg or rev/s), y = mean speed (mm/s)
 * and its sd for the moving rows, y = 0 and err NaN for the stuck ones, the
 * row's line in tag; at most e->n points; returns their count (0 without
 * experiments). */
int rx_plot_points(const sw_report *r, int i, int motor, double *x, double *y, double *err, int *tag, int *stuck);
void rx_write_nav(rb_buf *b, const sw_report *r);
void rx_write_summary(rb_buf *b, const sw_report *r);
void rx_write(rb_buf *b, const sw_report *r, int secno);

/* ---- HTML helpers (html.c) ------------------------------------------------- */

/* As `sidewind eval --json` writes a number (%.10g; null if not finite). */
void rh_fmt_json(char *b, size_t cap, double v);
/* For reading: `sig` significant digits, fixed notation between 1e-4 and
 * 1e7 (trailing zeros kept: the digits shown are the digits known). */
void rh_fmt_sig(char *b, size_t cap, double v, int sig);
/* "YYYY-MM-DD HH:MM UTC" of a time in seconds. */
void rh_date_str(char *b, size_t cap, long long t);
/* The page's style sheet. */
void rh_css(rb_buf *b);
void rh_td_text(rb_buf *b, const char *cls, const char *text);
/* A file path, HTML-escaped, breakable only after its '/' separators. */
void rh_path(rb_buf *b, const char *path);
/* A table head: `first` header cells, then one per candidate (with its file). */
void rh_cand_head(rb_buf *b, const sw_report *r, const char *first, int files);
/* "moving", "stuck" (with its margin in m g) or why there is no state. */
void rh_state_badge(rb_buf *b, const tres *q, double mg);
void rh_num_cell(rb_buf *b, double v, int sig);
/* A design (is_design) or a terrain as YAML in a <pre>. */
void rh_yaml_block(rb_buf *b, int is_design, const void *obj);

/* ---- the page (page.c, sections.c) ------------------------------------------- */

/* The whole page into b (after sw_report_compute); SW_ERR_INVALID before,
 * SW_ERR_NOMEM when b ran out of memory. */
int rw_page(rb_buf *b, const sw_report *r);

void rw_studies(rb_buf *b, const sw_report *r, int secno);
/* The section of a front's study (front.c). */
void rw_study_front(rb_buf *b, const sw_report *r, int si);
/* A case-study database's global sensitivities (sensitivity.c); nothing for an optimize folder. */
void rw_study_sensitivity(rb_buf *b, const sw_opt_output *s);
/* An optimize folder's active bounds, constraints and sensitivities at the optimum (optimum.c). */
void rw_study_optimum(rb_buf *b, const sw_opt_output *s);
void rw_parts(rb_buf *b, const sw_report *r, int secno);
void rw_settings(rb_buf *b, const sw_report *r, int secno);

#endif
