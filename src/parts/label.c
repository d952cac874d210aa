/* The anchors' hole labels (issue 15; docs/parts.md, "Hole labels"): a
 * stroke font of 7-segment digits, the point, the minus and the degree
 * sign, and the layout that engraves each slope hole's angle into the rear
 * face of the anchor's plate (z = 0, the face on the bed), read from
 * outside.  At the holes the ring has no room for a label beside each one
 * (7.5 deg of arc is 3.2 mm at the ring's rim), so under each lower hole of
 * a pair a radial tick marks its polar angle and the angles are written in
 * one row along the plate's bottom edge in the ticks' order, the last with
 * the degree sign.  Every stroke is a convex polygon apart from every other
 * (segments end 0.2 mm short of their nodes, in 45-degree points), so the
 * strokes are disjoint prisms: one difference operand (build.c), and the
 * volume they remove is their area times the depth.  A file of its own:
 * the font and its layout are neither the part's shapes nor its sizes. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "parts/internal.h"

/* The font, in units of the stroke width s: a digit is W = 3.25 s wide and
 * H = 5.5 s high (4.4 mm at a 0.4 mm nozzle: counters 1.25 s square),
 * the segments' centre lines s / 2 inside its box. */
#define F_W 3.25
#define F_H 5.5
#define F_TIP 0.25    /* a segment ends this far before its node (the gap between two: sqrt 2 of it) */
#define F_CHAR 1.0    /* space between the characters of a label */
#define F_LABEL 3.0   /* space between labels */
#define F_MARGIN 1.0  /* from the plate's edge and from the recess, the screws, the bore */
#define F_TICK 3.0    /* tick length */
#define F_TICK_GAP 1.0 /* from the ticks' ends to the row */
#define F_MIN_STROKE 0.8 /* mm: the stroke at a nozzle finer than 0.4 mm */

enum { SA = 1, SB = 2, SC = 4, SD = 8, SE = 16, SF = 32, SG = 64 };
static const unsigned char digit_segs[10] = {
    SA | SB | SC | SD | SE | SF, SB | SC,      SA | SB | SG | SE | SD, SA | SB | SG | SC | SD,
    SF | SG | SB | SC,           SA | SF | SG | SC | SD, SA | SF | SG | SE | SD | SC, SA | SB | SC,
    SA | SB | SC | SD | SE | SF | SG, SA | SB | SC | SD | SF | SG};
#define DEGREE_SEGS (SA | SB | SF | SG)

/* Width of a character (units of s): '1' is one full-height bar, '.' a
 * square; '\x01' stands for the degree sign. */
static double char_w(char c)
{
    return c == '1' || c == '.' ? 1.0 : F_W;
}

static double text_w(const char *t)
{
    double w = 0;
    for (int i = 0; t[i]; i++) w += (i ? F_CHAR : 0) + char_w(t[i]);
    return w;
}

typedef struct {
    int n, order[SW_MAX_SLOPE_HOLES]; /* order: the labels along +x */
    char txt[SW_MAX_SLOPE_HOLES][16];
    double s, depth, rf;                 /* stroke, depth, the forbidden radius (+ margin), mm */
    double y_bot, x0;                    /* the row's lower edge, its first label's left end (anchor x) */
    double rho_in[SW_MAX_SLOPE_HOLES], rho_out[SW_MAX_SLOPE_HOLES];
    double room;
} layout;

/* The plate's half-width (mm) at height y, less the margin m: the disc
 * closing the ring and the foot (build_anchor's plate); < 0 outside. */
static double half_width(const pgeo *p, double y, double m)
{
    double rd = p->h.R_a - EPS_STEP - m, hw = -1;
    if (fabs(y) < rd) hw = sqrt(rd * rd - y * y);
    if (p->has_foot && y >= -p->foot_b + m && y <= p->h.R - m) hw = fmax(hw, 0.5 * p->foot_w - m);
    return hw;
}

static void lay_out(layout *L, const pgeo *p, int tail)
{
    memset(L, 0, sizeof *L);
    /* two nozzle widths, and no less than 0.8 mm: characters 4.4 mm high at least */
    double s = fmax(2 * p->nozzle, F_MIN_STROKE), m = F_MARGIN * s, H = F_H * s, sg = tail ? -1 : 1;
    L->s = s;
    L->depth = label_depth(p);
    L->n = p->h.nholes;
    double rf = tail ? p->bore_r : fmax(p->motor_r, p->shaft_hole_r);
    if (!tail && p->screws > 0) rf = fmax(rf, p->screw_circle_r + p->screw_r);
    L->rf = rf += m;
    /* the row: along the foot's lower edge, or without feet as high as the
     * ticks above it allow */
    double y_top;
    if (p->has_foot) {
        L->y_bot = -p->foot_b + m;
        y_top = L->y_bot + H;
    } else {
        y_top = -(rf + (F_TICK + F_TICK_GAP + 0.5) * s);
        L->y_bot = y_top - H;
    }
    double X = fmin(half_width(p, L->y_bot, m), half_width(p, y_top, m));
    /* the texts; the labels along +x in the ticks' order (x = sg |y| tan theta) */
    double T = 0, xm = 0, room = INFINITY;
    for (int k = 0; k < L->n; k++) {
        int i = tail ? L->n - 1 - k : k;
        L->order[k] = i;
        double deg = round(p->h.holes[i] * RAD2DEG * 10) / 10;
        snprintf(L->txt[i], sizeof L->txt[i], deg == round(deg) ? "%.0f" : "%.1f", deg);
    }
    /* read from outside, +x is to the left: the label at the least x reads last */
    strcat(L->txt[L->order[0]], "\x01");
    for (int k = 0; k < L->n; k++) {
        int i = L->order[k];
        T += (k ? F_LABEL * s : 0) + text_w(L->txt[i]) * s;
        double th = p->h.holes[i], c = cos(th), sn = sin(th);
        xm += sg * fabs(y_top) * sn / c / L->n;
        /* the tick: along the hole's polar angle (direction (sg sin, -cos)),
         * its lowest corner F_TICK_GAP above the row */
        L->rho_out[i] = (fabs(y_top) - F_TICK_GAP * s - 0.5 * s * sn) / c;
        L->rho_in[i] = L->rho_out[i] - F_TICK * s;
        room = fmin(room, L->rho_in[i] - rf);
        double xo = L->rho_out[i] * sn + 0.5 * s * c, yo = -L->rho_out[i] * c - 0.5 * s * sn;
        room = fmin(room, half_width(p, yo, m) - xo);
        if (k) { /* a rib of s between neighbouring ticks at their inner ends */
            double dth = fabs(th - p->h.holes[L->order[k - 1]]);
            room = fmin(room, fmin(L->rho_in[i], L->rho_in[L->order[k - 1]]) * sin(dth) - 2 * s);
        }
    }
    room = fmin(room, 2 * X - T);
    room = fmin(room, fabs(y_top) - rf);
    room = fmin(room, p->t_p - 2 * L->depth); /* as much plate left under the engraving */
    L->x0 = fmin(fmax(xm - 0.5 * T, -X), X - T);
    L->room = room;
}

double label_depth(const pgeo *p)
{
    return 3 * (p->layer > 0 ? p->layer : 0.2);
}

double label_room(const pgeo *p, int tail)
{
    layout L;
    lay_out(&L, p, tail);
    return L.room;
}

/* ---- strokes ---- */

typedef struct {
    label_stroke *out; /* NULL: only their area */
    int cap, n;
    double area;
} sink;

static double stroke_area(const label_stroke *o)
{
    double a = 0;
    for (int j = 0; j < o->n; j++) {
        int k = (j + 1) % o->n;
        a += o->x[j] * o->y[k] - o->x[k] * o->y[j];
    }
    return 0.5 * a;
}

/* A polygon in text coordinates (u to the right, v up, as read from
 * outside: u = -x) at the text origin (u0, v0), into the anchor frame. */
static void put(sink *k, const label_stroke *o)
{
    k->area += stroke_area(o);
    if (k->out && k->n < k->cap) k->out[k->n] = *o;
    k->n++;
}

static void emit(sink *k, const double *uv, int n, double u0, double v0)
{
    label_stroke o;
    o.n = n;
    for (int j = 0; j < n; j++) { /* mirrored: reverse the order to stay counter-clockwise */
        o.x[j] = -(u0 + uv[2 * (n - 1 - j)]);
        o.y[j] = v0 + uv[2 * (n - 1 - j) + 1];
    }
    put(k, &o);
}

/* The segment from node P to node Q, width s, pointed ends F_TIP s short. */
static void segment(sink *k, double s, double pu, double pv, double qu, double qv, double u0, double v0)
{
    double L = hypot(qu - pu, qv - pv), tu = (qu - pu) / L, tv = (qv - pv) / L, nu = -tv, nv = tu;
    double d = F_TIP * s, h = 0.5 * s, a = d + h;
    double uv[12] = {pu + d * tu,          pv + d * tv,          pu + a * tu - h * nu, pv + a * tv - h * nv,
                     qu - a * tu - h * nu, qv - a * tv - h * nv, qu - d * tu,          qv - d * tv,
                     qu - a * tu + h * nu, qv - a * tv + h * nv, pu + a * tu + h * nu, pv + a * tv + h * nv};
    emit(k, uv, 6, u0, v0);
}

static void rect(sink *k, double u_lo, double v_lo, double u_hi, double v_hi, double u0, double v0)
{
    double uv[8] = {u_lo, v_lo, u_hi, v_lo, u_hi, v_hi, u_lo, v_hi};
    emit(k, uv, 4, u0, v0);
}

/* Character c with its box's lower left corner at (u0, v0). */
static void glyph(sink *k, double s, char c, double u0, double v0)
{
    double W = F_W * s, H = F_H * s, h = 0.5 * s;
    if (c == '1' || c == '.') {
        rect(k, 0, 0, s, c == '1' ? H : s, u0, v0);
        return;
    }
    unsigned segs = c == '\x01' ? DEGREE_SEGS : c == '-' ? SG : c >= '0' && c <= '9' ? digit_segs[c - '0'] : 0;
    double l = h, r = W - h, b = h, mid = 0.5 * H, t = H - h;
    if (segs & SA) segment(k, s, l, t, r, t, u0, v0);
    if (segs & SB) segment(k, s, r, mid, r, t, u0, v0);
    if (segs & SC) segment(k, s, r, b, r, mid, u0, v0);
    if (segs & SD) segment(k, s, l, b, r, b, u0, v0);
    if (segs & SE) segment(k, s, l, b, l, mid, u0, v0);
    if (segs & SF) segment(k, s, l, mid, l, t, u0, v0);
    if (segs & SG) segment(k, s, l, mid, r, mid, u0, v0);
}

static void strokes(sink *k, const pgeo *p, int tail)
{
    layout L;
    lay_out(&L, p, tail);
    double s = L.s, sg = tail ? -1 : 1, x = L.x0;
    for (int q = 0; q < L.n; q++) {
        int i = L.order[q];
        const char *t = L.txt[i];
        /* the label spans x in [x, x + w]; read from outside it starts at u = -(x + w) */
        double w = text_w(t) * s, u = -(x + w);
        for (int j = 0; t[j]; j++) {
            glyph(k, s, t[j], u, L.y_bot);
            u += (char_w(t[j]) + F_CHAR) * s;
        }
        x += w + F_LABEL * s;
        /* the tick, in the anchor frame directly */
        double th = p->h.holes[i], dx = sg * sin(th), dy = -cos(th), nx = -dy, ny = dx, h = 0.5 * s;
        double a = L.rho_in[i], b = L.rho_out[i];
        label_stroke o = {{a * dx - h * nx, b * dx - h * nx, b * dx + h * nx, a * dx + h * nx},
                          {a * dy - h * ny, b * dy - h * ny, b * dy + h * ny, a * dy + h * ny},
                          4};
        put(k, &o);
    }
}

int label_strokes(const pgeo *p, int tail, label_stroke *out, int cap)
{
    sink k = {out, cap, 0, 0};
    strokes(&k, p, tail);
    return k.n;
}

double label_area(const pgeo *p, int tail)
{
    sink k = {NULL, 0, 0, 0};
    strokes(&k, p, tail);
    return k.area;
}
