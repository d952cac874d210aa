/* The report's plots: PLplot's "svg" device writing into memory.
 *
 * Traps (DEPS.md): PLplot's CMake config is broken (we use pkg-config);
 * an unknown device name, or a device without an output file, makes PLplot
 * prompt on stdin, so the device is looked up in plgDevs() first and the
 * output is always given (an open_memstream stream, which plend1() closes).
 * PLplot keeps one global state: every plot runs under a mutex, on a
 * stream of its own (the caller's current stream is restored).  plabort()
 * messages go to our handler, never to stderr. */
#define _GNU_SOURCE /* open_memstream */
#include <math.h>
#include <plplot.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/dynlib.h"
#include "report/internal.h"

#ifndef SW_PLPLOT_SONAME
#error "SW_PLPLOT_SONAME: the build gives the SONAME of the PLplot it found (cmake/dynlib.cmake)"
#endif

/* PLplot, loaded on first use (base/dynlib.h).  plplot.h makes the names
 * macros (plline is c_plline): the fields and symbols follow them. */
#define PL_FUNCTIONS(X)                                                                                                \
    X(pladv) X(plbox) X(plcol0) X(plcol1) X(plend1) X(plfill) X(plgDevs) X(plgchr) X(plgspa) X(plgstrm)                \
    X(plgvpd) X(plgvpw) X(plinit) X(plline) X(pllsty) X(plmkstrm) X(plmtex) X(plptex) X(plsabort) X(plschr)            \
    X(plscmap0n) X(plscmap1l) X(plscmap1n) X(plscol0) X(plscolbg) X(plsdev) X(plsfile) X(plspage) X(plsstrm)           \
    X(plstring) X(plvpor) X(plwidth) X(plwind)

static struct {
#define PL_FIELD(f) __typeof__(f) *f;
    PL_FUNCTIONS(PL_FIELD)
#undef PL_FIELD
} pl_api;

static const sw__dynsym pl_syms[] = {
#define PL_SYM(f) SW__DYNSYM(pl_api, f)
    PL_FUNCTIONS(PL_SYM)
#undef PL_SYM
};

static sw__dynlib pl_lib = SW__DYNLIB_INIT("PLplot", SW_PLPLOT_SONAME, pl_syms);

static pthread_mutex_t pl_lock = PTHREAD_MUTEX_INITIALIZER;
static char pl_abort_msg[256];

static void pl_abort_handler(PLCHAR_VECTOR msg)
{
    if (!pl_abort_msg[0]) snprintf(pl_abort_msg, sizeof pl_abort_msg, "%s", msg ? msg : "PLplot error");
}

/* Palette (sRGB): black, the Okabe-Ito colours (colour-blind safe, distinct
 * in grey print together with the line styles), greys. */
static const unsigned char palette[RP_NCOLOURS][3] = {
    {0, 0, 0},       {0, 114, 178},   {213, 94, 0},    {0, 158, 115},   {204, 121, 167}, {230, 159, 0},
    {86, 180, 233},  {120, 60, 20},   {90, 90, 90},    {140, 140, 140}, {225, 225, 225},
};

void rp_colour_hex(int c, char out[8])
{
    if (c < 0 || c >= RP_NCOLOURS) c = 0;
    snprintf(out, 8, "#%02x%02x%02x", palette[c][0], palette[c][1], palette[c][2]);
}

static int has_svg_device(void)
{
    enum { MAXDEV = 128 };
    const char *menu[MAXDEV], *devs[MAXDEV];
    const char **pm = menu, **pd = devs;
    int n = MAXDEV;
    pl_api.plgDevs(&pm, &pd, &n);
    for (int i = 0; i < n && i < MAXDEV; i++)
        if (pd[i] && !strcmp(pd[i], "svg")) return 1;
    return 0;
}

/* PLplot's text escape character is '#': user text gets it doubled. */
static void pl_text(char *out, size_t cap, const char *s)
{
    size_t k = 0;
    for (; s && *s && k + 2 < cap; s++) {
        if (*s == '#') out[k++] = '#';
        out[k++] = *s;
    }
    out[k] = '\0';
}

static int finite2(double x, double y) { return isfinite(x) && isfinite(y); }

static double yval(const rp_plot *p, double y)
{
    if (!p->logy) return y;
    return y > 0 ? log10(y) : NAN;
}

/* Data range with a margin; "nice" enough for PLplot's own tick choice. */
static void data_range(const rp_plot *p, double *x0, double *x1, double *y0, double *y1)
{
    double xa = INFINITY, xb = -INFINITY, ya = INFINITY, yb = -INFINITY;
    for (int k = 0; k < p->n_series; k++) {
        const rp_series *s = &p->s[k];
        if (p->no_range[k]) continue;
        for (int i = 0; i < s->n; i++) {
            double y = yval(p, s->y[i]);
            if (!finite2(s->x[i], y)) continue;
            if (s->x[i] < xa) xa = s->x[i];
            if (s->x[i] > xb) xb = s->x[i];
            double lo = y, hi = y;
            const double *err = p->yerr[k];
            if (err && isfinite(err[i]) && err[i] > 0 && isfinite(yval(p, s->y[i] + err[i]))) {
                hi = yval(p, s->y[i] + err[i]);
                double l = yval(p, s->y[i] - err[i]);
                if (isfinite(l)) lo = l;
            }
            if (lo < ya) ya = lo;
            if (hi > yb) yb = hi;
        }
    }
    if (!(xa <= xb)) xa = 0, xb = 1;
    if (!(ya <= yb)) ya = 0, yb = 1;
    if (p->ymin_zero && !p->logy && ya > 0) ya = 0;
    if (xb - xa <= 1e-12 * (fabs(xa) + fabs(xb)) || xb == xa) {
        double d = xa != 0 ? 0.05 * fabs(xa) : 0.5;
        xa -= d, xb += d;
    }
    if (yb - ya <= 1e-12 * (fabs(ya) + fabs(yb)) || yb == ya) {
        double d = ya != 0 ? 0.1 * fabs(ya) : 0.5;
        if (p->ymin_zero && !p->logy && ya == 0) yb = ya + 2 * d;
        else ya -= d, yb += d;
    }
    double px = 0.02 * (xb - xa), py = 0.06 * (yb - ya);
    *x0 = isnan(p->xmin) ? xa - (isnan(p->xmax) ? px : 0) : p->xmin;
    *x1 = isnan(p->xmax) ? xb + px : p->xmax;
    /* a little room left of the first x tick, so that its label clears the y axis's lowest one */
    if (*x1 > *x0) *x0 -= 0.025 * (*x1 - *x0);
    if (p->logy) {
        *y0 = isnan(p->ymin) ? ya - py : log10(p->ymin);
        *y1 = isnan(p->ymax) ? yb + py : log10(p->ymax);
    } else {
        *y0 = isnan(p->ymin) ? (p->ymin_zero && ya >= 0 ? 0 : ya - py) : p->ymin;
        *y1 = isnan(p->ymax) ? yb + py : p->ymax;
    }
    if (!(*x1 > *x0)) *x1 = *x0 + 1;
    if (!(*y1 > *y0)) *y1 = *y0 + 1;
}

static void set_colour(int c) { pl_api.plcol0((c >= 0 && c < RP_NCOLOURS ? c : 0) + 1); }

static double cmap_frac(const rp_plot *p, double v)
{
    double f = p->vmax > p->vmin ? (v - p->vmin) / (p->vmax - p->vmin) : 0.5;
    return f < 0 ? 0 : f > 1 ? 1 : f;
}

static void draw_series(const rp_plot *p, const rp_series *s, double x0, double x1, double y0, double y1)
{
    double *xs = sw__malloc((size_t)(s->n > 0 ? s->n : 1) * sizeof *xs);
    double *ys = sw__malloc((size_t)(s->n > 0 ? s->n : 1) * sizeof *ys);
    if (!xs || !ys) {
        free(xs);
        free(ys);
        return;
    }
    if (s->line_style > 0 && s->n > 1) {
        set_colour(s->colour);
        pl_api.pllsty(s->line_style);
        pl_api.plwidth(s->line_width > 0 ? s->line_width : 2.0);
        int m = 0;
        for (int i = 0; i <= s->n; i++) {
            double y = i < s->n ? yval(p, s->y[i]) : NAN;
            if (i < s->n && finite2(s->x[i], y)) {
                xs[m] = s->x[i];
                ys[m] = y;
                m++;
                continue;
            }
            if (m > 1) pl_api.plline(m, xs, ys);
            m = 0;
        }
        pl_api.pllsty(1);
    }
    if (s->marker) {
        char glyph[32];
        pl_text(glyph, sizeof glyph, s->marker);
        pl_api.plschr(0, s->marker_scale > 0 ? s->marker_scale : 0.9);
        pl_api.plwidth(1.0);
        for (int i = 0; i < s->n; i++) {
            double y = yval(p, s->y[i]);
            if (!finite2(s->x[i], y) || s->x[i] < x0 || s->x[i] > x1 || y < y0 || y > y1) continue;
            if ((!isnan(p->xmin) && s->x[i] < p->xmin) || (!isnan(p->xmax) && s->x[i] > p->xmax)) continue;
            if (s->value) {
                if (!isfinite(s->value[i])) continue;
                pl_api.plcol1(cmap_frac(p, s->value[i]));
            } else {
                set_colour(s->colour);
            }
            double xx = s->x[i];
            pl_api.plstring(1, &xx, &y, glyph);
        }
    }
    free(xs);
    free(ys);
}

/* The legend is HTML beside the SVG (a list that wraps, below the plot):
 * text laid out by the browser can neither overlap another entry nor be
 * cut off, whatever the number of candidates or the length of a label.
 * Each entry's sample is a small SVG of its own: the line in the series'
 * colour and dash pattern (PLplot's pllsty patterns, in mm, at the scale
 * at which the page shows a plot: ~2.4 px per mm), with its marker. */
static int legend_entries(const rp_plot *p)
{
    int n = 0;
    for (int k = 0; k < p->n_series; k++) n += p->s[k].label != NULL;
    return n;
}

static const char *const dash_mm[9] = {"", "", "1 1", "2 2", "2 1", "2.5 1 1 1", "2 2 1 1", "1 1 1.5 1.5 2 2",
                                       "1 1 1.5 1 2 1"};

static void write_legend(rb_buf *out, const rp_plot *p)
{
    if (!legend_entries(p)) return;
    rb_puts(out, "<div class=\"legend\">");
    for (int k = 0; k < p->n_series; k++) {
        const rp_series *s = &p->s[k];
        if (!s->label) continue;
        char hex[8];
        rp_colour_hex(s->colour, hex);
        rb_puts(out, "<span class=\"lg\"><svg class=\"lgs\" viewBox=\"0 0 40 16\" width=\"40\" height=\"16\" "
                     "aria-hidden=\"true\">");
        if (s->line_style > 0) {
            rb_printf(out, "<line x1=\"1\" y1=\"8\" x2=\"39\" y2=\"8\" stroke=\"%s\" stroke-width=\"%.2g\"", hex,
                      (s->line_width > 0 ? s->line_width : 2.0) * 0.8);
            int ls = s->line_style <= 8 ? s->line_style : 1;
            if (dash_mm[ls][0]) {
                rb_puts(out, " stroke-dasharray=\"");
                const char *d = dash_mm[ls];
                for (int first = 1; *d; first = 0) {
                    char *e;
                    double v = strtod(d, &e);
                    if (e == d) break;
                    rb_printf(out, "%s%.3g", first ? "" : " ", 2.4 * v);
                    d = e;
                }
                rb_puts(out, "\"");
            }
            rb_puts(out, "/>");
        }
        const char *lm = s->marker ? s->marker : s->legend_marker;
        if (lm) {
            char mhex[8] = "#21918c"; /* the colour map's middle for coloured points */
            if (!s->value) memcpy(mhex, hex, sizeof mhex);
            double sc = s->marker_scale > 0 ? s->marker_scale : 0.9;
            double fs = 10.5 * (sc < 1.2 ? sc : 1.2);
            rb_printf(out, "<text x=\"20\" y=\"8\" dy=\"0.35em\" text-anchor=\"middle\" font-size=\"%.3g\" fill=\"%s\">", fs, mhex);
            rb_html(out, lm);
            rb_puts(out, "</text>");
        }
        rb_puts(out, "</svg>");
        rb_html(out, s->label);
        rb_puts(out, "</span>");
    }
    rb_puts(out, "</div>");
}

/* Text that must fit: the font size at character scale 1 in SVG units
 * (the svg device's page is W x H units), from PLplot's sizes in mm. */
static double char_units(double W)
{
    PLFLT def, cur, xmin, xmax, ymin, ymax;
    pl_api.plgchr(&def, &cur);
    pl_api.plgspa(&xmin, &xmax, &ymin, &ymax);
    double wmm = xmax - xmin;
    /* the device writes font-size = 1.29 x its character height (measured: scale 1.2 on an
     * 820-unit page, 5.01 mm characters on 289 mm, gives font-size 22); 1.3 rounds it up */
    return 1.3 * (wmm > 0 && def > 0 ? def * W / wmm : 14.2);
}

/* Estimated width of text in units of its font size: DejaVu Sans's
 * advance widths, rounded up (0.7 em for capitals and wide glyphs, 0.64
 * for lower case and digits, 0.35 for narrow ones). */
static double text_em(const char *s)
{
    double w = 0;
    for (const unsigned char *c = (const unsigned char *)s; c && *c; c++) {
        if ((*c & 0xc0) == 0x80) continue;
        if (strchr(" .,:;'!|()[]ijlft/-", *c)) w += 0.4;
        else if ((*c >= 'A' && *c <= 'Z') || *c == 'm' || *c == 'w' || *c >= 0x80) w += 0.85;
        else w += 0.66;
    }
    return w;
}

/* The character scale at which text fits in `width` SVG units, at most `want`. */
static double fit_scale(const char *t, double want, double width, double cu)
{
    double em = text_em(t);
    if (em <= 0 || cu <= 0) return want;
    double s = width / (em * cu);
    return s < want ? s : want;
}

static void draw_colour_bar(const rp_plot *p, double x0, double y0, double y1)
{
    pl_api.plvpor(x0, x0 + 0.03, y0, y1);
    pl_api.plwind(0, 1, p->vmin, p->vmax);
    enum { NB = 64 };
    for (int j = 0; j < NB; j++) {
        double a = p->vmin + (p->vmax - p->vmin) * j / NB, b = p->vmin + (p->vmax - p->vmin) * (j + 1) / NB;
        double fx[4] = {0, 1, 1, 0}, fy[4] = {a, a, b, b};
        pl_api.plcol1((j + 0.5) / NB);
        pl_api.plfill(4, fx, fy);
    }
    set_colour(RP_BLACK);
    pl_api.plwidth(1.0);
    pl_api.plschr(0, 0.95);
    pl_api.plbox("bc", 0, 0, "bcmstv", 0, 0);
    if (p->vlabel) {
        char t[256];
        pl_text(t, sizeof t, p->vlabel);
        pl_api.plschr(0, 1.1);
        pl_api.plmtex("r", 4.2, 0.5, 0.5, t);
    }
}

/* The notes (small text beside data points), each where it overlaps no
 * note already drawn and lies inside the plot box: with many candidates
 * the curves run close and their labels would collide.  Boxes in SVG
 * units, from the viewport and window as PLplot reports them and the
 * text's estimated extent (text_em, rounded up; PLplot centres the text
 * vertically on its point); a note that does not fit is left out. */
#define NOTE_SCALE 0.8
static void draw_notes(const rp_plot *p, double x0, double x1, double y0, double y1, double W, double H, double cu)
{
    PLFLT dx0, dx1, dy0, dy1;
    pl_api.plgvpd(&dx0, &dx1, &dy0, &dy1);
    double box[RP_MAX_NOTES][4];
    int nb = 0;
    for (int k = 0; k < p->n_notes; k++) {
        const rp_note *nt = &p->notes[k];
        double y = yval(p, nt->y);
        if (!finite2(nt->x, y) || nt->x < x0 || nt->x > x1 || y < y0 || y > y1) continue;
        double tx = nt->x + 0.012 * (x1 - x0), ty = y + 0.015 * (y1 - y0);
        double fs = NOTE_SCALE * cu;
        double bx0 = W * (dx0 + (tx - x0) / (x1 - x0) * (dx1 - dx0)), by = H * (dy0 + (ty - y0) / (y1 - y0) * (dy1 - dy0));
        double b[4] = {bx0 - 1.5, by - 0.75 * fs, bx0 + text_em(nt->text) * fs + 1.5, by + 0.75 * fs};
        if (b[0] < W * dx0 || b[2] > W * dx1 || b[1] < H * dy0 || b[3] > H * dy1) continue;
        int hit = 0;
        for (int j = 0; j < nb && !hit; j++)
            hit = b[0] < box[j][2] && box[j][0] < b[2] && b[1] < box[j][3] && box[j][1] < b[3];
        if (hit) continue;
        memcpy(box[nb++], b, sizeof b);
        char t[64];
        pl_text(t, sizeof t, nt->text);
        pl_api.plschr(0, NOTE_SCALE);
        set_colour(nt->colour);
        pl_api.plptex(tx, ty, 1, 0, 0, t);
    }
}

/* The error bars of every series as SVG paths (PLplot draws no element
 * that could be told apart): in the coordinates of PLplot's svg device,
 * its page of W x H with y up (the same flip as its own drawing group),
 * from the plot box's viewport and window as PLplot reports them, so that
 * a bar is where PLplot would put a line through the same points.  Caps
 * are 5 units wide each side; bars outside the x range are left out and
 * clipped to the y range. */
#define BAR_CAP 5.0
static void collect_bars(rb_buf *out, const rp_plot *p, double W, double H)
{
    PLFLT dx0, dx1, dy0, dy1, wx0, wx1, wy0, wy1;
    pl_api.plgvpd(&dx0, &dx1, &dy0, &dy1);
    pl_api.plgvpw(&wx0, &wx1, &wy0, &wy1);
    int any = 0;
    for (int k = 0; k < p->n_series; k++) {
        const rp_series *s = &p->s[k];
        const double *err = p->yerr[k];
        const int *tag = p->tag[k];
        if (!err) continue;
        char hex[8];
        rp_colour_hex(s->colour, hex);
        for (int i = 0; i < s->n; i++) {
            double e = err[i], x = s->x[i];
            if (!finite2(x, s->y[i]) || !isfinite(e) || !(e > 0) || x < wx0 || x > wx1) continue;
            if ((!isnan(p->xmin) && x < p->xmin) || (!isnan(p->xmax) && x > p->xmax)) continue; /* not the padding */
            double lo = yval(p, s->y[i] - e), hi = yval(p, s->y[i] + e);
            if (!isfinite(hi)) continue;
            if (!isfinite(lo) || lo < wy0) lo = wy0;
            if (hi > wy1) hi = wy1;
            if (!(hi > lo)) continue;
            double px = W * (dx0 + (x - wx0) / (wx1 - wx0) * (dx1 - dx0));
            double plo = H * (dy0 + (lo - wy0) / (wy1 - wy0) * (dy1 - dy0));
            double phi = H * (dy0 + (hi - wy0) / (wy1 - wy0) * (dy1 - dy0));
            if (!any) rb_printf(out, "<g class=\"errbars\" transform=\"matrix(1 0 0 -1 0 %g)\" fill=\"none\">", H);
            any = 1;
            rb_printf(out, "<path class=\"errbar\"");
            if (tag) rb_printf(out, " data-tag=\"%d\"", tag[i]);
            rb_printf(out, " stroke=\"%s\" stroke-width=\"1.8\" d=\"M%.2f %.2fV%.2fM%.2f %.2fH%.2fM%.2f %.2fH%.2f\"/>",
                      hex, px, plo, phi, px - BAR_CAP, plo, px + BAR_CAP, px - BAR_CAP, phi, px + BAR_CAP);
        }
    }
    if (any) rb_puts(out, "</g>");
}

static void compact_svg(rb_buf *out, const char *svg, size_t len, const char *prefix, const char *title)
{
    const char *start = strstr(svg, "<svg");
    if (!start) return;
    size_t i = (size_t)(start - svg);
    /* the root element's attributes: drop width/height (the viewBox stays) */
    const char *gt = strchr(start, '>');
    if (!gt) return;
    rb_puts(out, "<svg class=\"plot\" role=\"img\" aria-label=\"");
    rb_html(out, title ? title : "plot");
    rb_puts(out, "\"");
    const char *vb = strstr(start, "viewBox=\"");
    if (vb && vb < gt) {
        const char *e = strchr(vb + 9, '"');
        if (e) {
            rb_puts(out, " ");
            rb_write(out, vb, (size_t)(e - vb + 1));
        }
    }
    rb_puts(out, ">"); /* inline SVG in HTML needs no namespace */
    i = (size_t)(gt - svg) + 1;
    size_t plen = strlen(prefix);
    char prev = '>';
    while (i < len) {
        char c = svg[i];
        if (c == '\n' || c == '\r') {
            while (i < len && (svg[i] == '\n' || svg[i] == '\r' || svg[i] == ' ' || svg[i] == '\t')) i++;
            if (prev != '>' && i < len && svg[i] != '>' && svg[i] != '/') {
                rb_write(out, " ", 1);
                prev = ' ';
            }
            continue;
        }
        if (!strncmp(svg + i, "id=\"", 4)) {
            rb_write(out, "id=\"", 4);
            rb_write(out, prefix, plen);
            rb_write(out, "-", 1);
            i += 4;
            prev = '-';
            continue;
        }
        if (!strncmp(svg + i, "url(#", 5)) {
            rb_write(out, "url(#", 5);
            rb_write(out, prefix, plen);
            rb_write(out, "-", 1);
            i += 5;
            prev = '-';
            continue;
        }
        rb_write(out, &c, 1);
        prev = c;
        i++;
    }
}

int rp_plot_svg(rb_buf *out, const rp_plot *p, const char *id_prefix)
{
    if (!out || !p) return sw__seterr(SW_ERR_INVALID, "rp_plot_svg: NULL argument");
    int st = sw__dynlib_load(&pl_lib, "the report's plots");
    if (st) return st;
    pthread_mutex_lock(&pl_lock);
    if (!has_svg_device()) {
        pthread_mutex_unlock(&pl_lock);
        return sw__seterr(SW_ERR_INTERNAL, "PLplot has no 'svg' device (install libplplot's drivers)");
    }
    char *buf = NULL;
    size_t len = 0;
    FILE *f = sw__open_memstream(&buf, &len);
    if (!f) {
        pthread_mutex_unlock(&pl_lock);
        return sw__seterr(SW_ERR_NOMEM, "out of memory for a plot");
    }
    PLINT old = 0, strm = 0;
    pl_api.plgstrm(&old);
    pl_api.plmkstrm(&strm);
    pl_abort_msg[0] = '\0';
    pl_api.plsabort(pl_abort_handler);
    pl_api.plsdev("svg");
    pl_api.plsfile(f); /* pl_api.plend1() closes it */
    double W = p->width > 0 ? p->width : 820, H = p->height > 0 ? p->height : 600;
    pl_api.plspage(0, 0, (PLINT)W, (PLINT)H, 0, 0);
    pl_api.plscmap0n(16);
    pl_api.plscolbg(255, 255, 255);
    for (int c = 0; c < RP_NCOLOURS; c++) pl_api.plscol0(c + 1, palette[c][0], palette[c][1], palette[c][2]);
    {
        /* viridis-like colour map for values */
        PLFLT pos[5] = {0, 0.25, 0.5, 0.75, 1};
        PLFLT r[5] = {68 / 255., 59 / 255., 33 / 255., 94 / 255., 253 / 255.};
        PLFLT g[5] = {1 / 255., 82 / 255., 145 / 255., 201 / 255., 231 / 255.};
        PLFLT b[5] = {84 / 255., 139 / 255., 140 / 255., 98 / 255., 37 / 255.};
        pl_api.plscmap1n(256);
        pl_api.plscmap1l(1, 5, pos, r, g, b, NULL);
    }
    pl_api.plinit();
    pl_api.pladv(0);
    double x0, x1, y0, y1;
    data_range(p, &x0, &x1, &y0, &y1);
    int bar = p->colour_bar && p->vmax > p->vmin;
    double cu = char_units(W);
    /* the box leaves room for the tick labels and axis labels (the legend is HTML, below) */
    double vx0 = 0.125, vx1 = bar ? 0.78 : 0.975, vy0 = 0.17, vy1 = p->title ? 0.885 : 0.965;
    pl_api.plvpor(vx0, vx1, vy0, vy1);
    pl_api.plwind(x0, x1, y0, y1);
    /* grid first, then the data, then the frame on top */
    pl_api.plschr(0, 1.2);
    set_colour(RP_LIGHTGREY);
    pl_api.plwidth(0.8);
    pl_api.plbox("g", 0, 0, p->logy ? "gl" : "g", 0, 0);
    for (int k = 0; k < p->n_series; k++) draw_series(p, &p->s[k], x0, x1, y0, y1);
    draw_notes(p, x0, x1, y0, y1, W, H, cu);
    /* back to the plot box (the markers may have moved the window) */
    pl_api.plvpor(vx0, vx1, vy0, vy1);
    pl_api.plwind(x0, x1, y0, y1);
    set_colour(RP_BLACK);
    pl_api.plwidth(1.2);
    pl_api.pllsty(1);
    pl_api.plschr(0, 1.2);
    pl_api.plbox("bcnst", 0, 0, p->logy ? "bcnstvl" : "bcnstv", 0, 0);
    rb_buf bars = {0};
    collect_bars(&bars, p, W, H);
    char t[512];
    /* axis labels and the title scaled down where they would not fit */
    if (p->xlabel) {
        pl_text(t, sizeof t, p->xlabel);
        pl_api.plschr(0, fit_scale(p->xlabel, 1.3, 0.95 * (vx1 - vx0) * W, cu));
        pl_api.plmtex("b", 3.1, 0.5, 0.5, t);
    }
    if (p->ylabel) {
        pl_text(t, sizeof t, p->ylabel);
        pl_api.plschr(0, fit_scale(p->ylabel, 1.3, 0.95 * (vy1 - vy0) * H, cu));
        pl_api.plmtex("l", 4.0, 0.5, 0.5, t);
    }
    if (p->title) {
        pl_text(t, sizeof t, p->title);
        pl_api.plschr(0, fit_scale(p->title, 1.3, 0.96 * W, cu));
        /* centred on the page, not on the box, so that a long title has the whole width */
        pl_api.plvpor(0, 1, vy0, vy1);
        pl_api.plmtex("t", 1.5, 0.5, 0.5, t);
        pl_api.plvpor(vx0, vx1, vy0, vy1);
    }
    if (bar) draw_colour_bar(p, vx1 + 0.02, vy0, vy1);
    pl_api.plend1();
    if (old != strm) pl_api.plsstrm(old);
    if (pl_abort_msg[0]) st = sw__seterr(SW_ERR_INTERNAL, "PLplot: %s", pl_abort_msg);
    else if (!buf || len == 0 || !strstr(buf, "</svg>"))
        st = sw__seterr(SW_ERR_INTERNAL, "PLplot's svg device wrote no complete SVG");
    pthread_mutex_unlock(&pl_lock);
    if (!st) {
        size_t start = out->n;
        compact_svg(out, buf, len, id_prefix ? id_prefix : "p", p->title);
        if (bars.n && !out->oom) {
            /* the bars go last, inside the root element */
            size_t e = out->n;
            while (e > start + 6 && strncmp(out->s + e - 6, "</svg>", 6)) e--;
            if (e > start + 6) {
                char tail[64];
                snprintf(tail, sizeof tail, "%s", out->s + e - 6);
                out->n = e - 6;
                rb_write(out, bars.s, bars.n);
                rb_puts(out, tail);
            }
        }
        write_legend(out, p);
        if (out->oom || bars.oom) st = sw__seterr(SW_ERR_NOMEM, "out of memory for a plot");
    }
    rb_free(&bars);
    free(buf);
    return st;
}
