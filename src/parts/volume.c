/* The volume of each part as designed, without meshing (geo_volumes): the
 * exact solids that build.c approximates with inscribed facets, operand by
 * operand, every Boolean overlap accounted for.  A file of its own: mass_g:
 * auto is resolved for every candidate design an optimizer or a study
 * evaluates, so the mass must cost microseconds, not the half second of
 * meshing the parts with CGAL (mass.c; sw__parts_mass_meshed is the check).
 *
 * Exact (closed form): the shell ring between its V faces (the chord of an
 * annulus times a length linear in |x|: primitives of sqrt(a^2 - x^2) and
 * x sqrt(a^2 - x^2)), the web disc, the slot; the anchors' ring, plate
 * (disc of R_a - EPS_STEP united with the foot's rectangle: circle-rectangle
 * areas), hood sectors and their overlaps with the ring, the motor recess,
 * shaft hole and screws (circle-circle lenses for a screw under the recess
 * and in the ring's foot), sleeve and bore; the rod's helix tube (Pappus:
 * pi r^2 times its arc length L + 2 r, exact because r kappa < 1 and the
 * turns stay apart, rules rod.helix_bend and rod.turn_gap), hub, socket
 * (hexagon or D), spokes, journal.
 * Quadrature (10-point Gauss-Legendre in theta after t = a sin(theta), one
 * panel between kinks, so that the square-root ends are integrated exactly;
 * the integrands are analytic in between, errors below 1e-9 relative): the
 * lugs' rounded ends times the annulus chord, the lug layer cuts, the pin
 * holes through the shell's lugs and the anchors' hoods (a cylinder across
 * an annulus: chord times the radial length at each offset), the spokes
 * through the hub and the journal.
 * Approximated: where a spoke enters the helix tube, the tube is its
 * osculating torus about the junction (torsion ignored: it moves the centre
 * line by kappa tau s^3 / 6, under 1e-3 mm over the spoke at the default),
 * and the tube's end cap is taken to lie outside the spoke, which holds for
 * r kappa <= 0.2 (the default: 0.036).  Where the hub or the journal
 * reaches into the tube too (a helix radius A below hub radius + r, which
 * the geometry study's steep, many-coiled helices reach), or r kappa > 0.2,
 * the overlap of the tube with the end pieces is a quadrature over the
 * tube's sections, exact along each ray (ends_in_tube: ~20 us a rod end,
 * within 0.02 % of the rod).
 * Measured against CGAL meshes at 0.004 mm (tests/test_volume.c, the
 * shipped design and 200 random ones): model - mesh at most +0.195 % (rod),
 * +0.033 % (shell), +0.024 % and +0.029 % (head and tail anchor), every
 * one positive and about the meshes' own inscribed deficit (the rod's
 * tube 0.14-0.19 % at that tolerance).  Against the meshes extrapolated
 * to zero tolerance (Richardson, 2 V(0.002 mm) - V(0.004 mm)) the default
 * design's parts agree within 0.012 % (rod) and 0.001 % (the others), a
 * small helix whose hub and journal reach the tube (3 coils, 80 deg: the
 * ray quadrature) within 0.006 %.
 * Where an assumption of the model does not hold (the hub or the journal
 * reaching the helix tube, a pin hole leaving its hood, two anchor holes
 * meeting inside it, a lug wider than the ring's bore), geo_volumes returns
 * SW_ERR_RANGE naming it, and the caller meshes instead. */
#include <math.h>

#include "parts/internal.h"

/* ---- primitives ---- */

/* sqrt(max(0, a^2 - x^2)) */
static double S(double a, double x)
{
    double q = a * a - x * x;
    return q > 0 ? sqrt(q) : 0.0;
}

/* int_0^x sqrt(a^2 - t^2) dt, x clamped to [-a, a] */
static double Sint(double a, double x)
{
    if (x >= a) return 0.25 * SW_PI * a * a;
    if (x <= -a) return -0.25 * SW_PI * a * a;
    return 0.5 * (x * S(a, x) + a * a * asin(x / a));
}

/* int_0^x t sqrt(a^2 - t^2) dt, 0 <= x, clamped to a */
static double XSint(double a, double x)
{
    double q = S(a, fmin(x, a));
    return (a * a * a - q * q * q) / 3.0;
}

/* int_0^U (a - sqrt(a^2 - u^2)) du, 0 <= U < a, without the cancellation
 * of the closed form when U << a (series of 1 - sqrt(1 - t^2)) */
static double cap_gap(double a, double U)
{
    double x = U / a;
    if (x >= 0.05) return a * U - Sint(a, U);
    double x2 = x * x;
    return a * a * x * x2 * (1.0 / 6 + x2 * (1.0 / 40 + x2 * (1.0 / 112 + x2 * 5.0 / 1152)));
}

/* Area of two discs' intersection, radii r1, r2, centres d apart. */
static double lens(double r1, double r2, double d)
{
    if (d >= r1 + r2) return 0.0;
    double m = fmin(r1, r2);
    if (d <= fabs(r1 - r2)) return SW_PI * m * m;
    double a1 = acos(fmax(-1.0, fmin(1.0, (d * d + r1 * r1 - r2 * r2) / (2 * d * r1))));
    double a2 = acos(fmax(-1.0, fmin(1.0, (d * d + r2 * r2 - r1 * r1) / (2 * d * r2))));
    double k = (-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2);
    return r1 * r1 * a1 + r2 * r2 * a2 - 0.5 * sqrt(fmax(0.0, k));
}

/* Area of the disc of radius a about the origin within [x0, x1] x [y0, y1]:
 * int of max(0, min(y1, S) - max(y0, -S)) dx, piecewise between the x
 * where S = |y0| or |y1|, each piece a constant or +-S. */
static double disc_rect(double a, double x0, double x1, double y0, double y1)
{
    double lo = fmax(x0, -a), hi = fmin(x1, a);
    if (!(hi > lo)) return 0.0;
    double b[8];
    int n = 0;
    b[n++] = lo;
    double ys[2] = {y0, y1};
    for (int i = 0; i < 2; i++)
        if (fabs(ys[i]) < a) {
            double xb = S(a, ys[i]);
            if (xb > lo && xb < hi) b[n++] = xb;
            if (-xb > lo && -xb < hi) b[n++] = -xb;
        }
    b[n++] = hi;
    for (int i = 1; i < n; i++) /* insertion sort, n <= 6 */
        for (int j = i; j > 0 && b[j] < b[j - 1]; j--) {
            double t = b[j];
            b[j] = b[j - 1];
            b[j - 1] = t;
        }
    double area = 0;
    for (int i = 0; i + 1 < n; i++) {
        double u = b[i], v = b[i + 1], m = 0.5 * (u + v), s = S(a, m);
        int top_s = s < y1, bot_s = -s > y0;
        double top = top_s ? s : y1, bot = bot_s ? -s : y0;
        if (!(top > bot)) continue;
        double is = Sint(a, v) - Sint(a, u);
        area += (top_s ? is : y1 * (v - u)) - (bot_s ? -is : y0 * (v - u));
    }
    return area;
}

/* ---- quadrature ---- */

typedef double (*even_fn)(double t, double c, const void *ctx);

/* int_{-a}^{a} g(t) dt for g even in t, with t = a sin(theta): g gets t and
 * c = sqrt(a^2 - t^2) (exact, a cos(theta)).  One 10-point Gauss-Legendre
 * panel between 0, the kinks `br` (values of t in (0, a)) and a. */
static double even_int(double a, even_fn g, const void *ctx, const double *br, int nb)
{
    static const double gx[5] = {0.1488743389816312, 0.4333953941292472, 0.6794095682990244, 0.8650633666889845,
                                 0.9739065285171717};
    static const double gw[5] = {0.2955242247147529, 0.2692667193099963, 0.2190863625159820, 0.1494513491505806,
                                 0.0666713443086881};
    double th[6];
    int n = 0;
    th[n++] = 0;
    for (int i = 0; i < nb && n < 5; i++)
        if (br[i] > 0 && br[i] < a) th[n++] = asin(br[i] / a);
    th[n++] = 0.5 * SW_PI;
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && th[j] < th[j - 1]; j--) {
            double t = th[j];
            th[j] = th[j - 1];
            th[j - 1] = t;
        }
    double sum = 0;
    for (int p = 0; p + 1 < n; p++) {
        double m = 0.5 * (th[p] + th[p + 1]), h = 0.5 * (th[p + 1] - th[p]);
        for (int i = 0; i < 5; i++)
            for (int sg = -1; sg <= 1; sg += 2) {
                double q = m + sg * h * gx[i], c = a * cos(q);
                sum += gw[i] * h * g(a * sin(q), c, ctx) * c;
            }
    }
    return 2 * sum;
}

/* The length of {y0 <= y <= y1, a <= sqrt(t^2 + y^2) <= b}, y > 0: a
 * cylinder crossing an annulus a..b at offset t from its centre. */
typedef struct {
    double a, b, y0, y1, k; /* k: factor */
} radial;

static double radial_len(double t, const radial *r)
{
    double lo = fmax(S(r->a, t), r->y0), hi = fmin(S(r->b, t), r->y1);
    return hi > lo ? hi - lo : 0.0;
}

/* 2 c radial_len: a hole of radius a (c its half chord) through the annulus */
static double g_hole(double t, double c, const void *ctx)
{
    const radial *r = ctx;
    return 2 * c * r->k * radial_len(t, r);
}

/* The annulus chord 2 (S(b, t) - S(a, t)) times (c + k): a lug end (c its
 * rounded outline) with a straight part k over the ring a..b, both sides. */
static double g_lug(double t, double c, const void *ctx)
{
    const radial *r = ctx;
    return 2 * (S(r->b, t) - S(r->a, t)) * (c + r->k);
}

/* The spoke (radius a, along y from -y0 to y1) through a cylinder of radius
 * b about the axis perpendicular to both (hub or journal): chord 2 c times
 * the length of [-y0, y1] within [-S(b, t), S(b, t)]. */
static double g_cross(double t, double c, const void *ctx)
{
    const radial *r = ctx;
    double s = S(r->b, t), len = fmin(s, r->y1) - fmax(-s, -r->y0);
    return len > 0 ? 2 * c * len : 0.0;
}

/* The spoke (radius r_sp) entering the helix tube (radius r) up to r / 2
 * past its centre line, the tube its osculating torus (centre line radius
 * rho = 1 / kappa): at offset v along the binormal, the tube's section
 * w = sqrt(r^2 - v^2); across the spoke's chord 2 U, the length from the
 * torus' inner surface to the spoke's end, r / 2 + w plus the inner
 * surface's sag (cap_gap). */
typedef struct {
    double r, rho;
} torus;

static double g_torus(double v, double U, const void *ctx)
{
    const torus *q = ctx;
    double w = S(q->r, v);
    return 2 * U * (0.5 * q->r + w) + 2 * cap_gap(q->rho - w, U);
}

/* ---- the parts ---- */

/* In the pin frame (build_shell): the ring tube Ri..R cut to the band
 * between its V faces q(x) = q_h + s |x| and the four lugs (|x| < r_l, out
 * to r_l beyond the pins), less the lug layers' cuts, with the web, less
 * the slot and the pin holes. */
static double shell_volume(const pgeo *p)
{
    const sw__hood *h = &p->h;
    double R = h->R, Ri = h->Ri, P = h->pitch, rl = h->r_l, qh = h->q_h, s = h->s, hr = h->hole_r;
    /* the band: 2 int_0^R (P - 2 q_h - 2 s x) 2 (S(R, x) - S(Ri, x)) dx */
    double a0 = Sint(R, R) - Sint(Ri, Ri), a1 = XSint(R, R) - XSint(Ri, Ri);
    double v = 4 * ((P - 2 * qh) * a0 - 2 * s * a1);
    /* |x| < r_l: the lugs replace the faces: + (2 q_h + 2 s |x| + 2 S(r_l, x)) chord */
    double b0 = Sint(R, rl) - Sint(Ri, rl), b1 = XSint(R, rl) - XSint(Ri, rl);
    v += 4 * (2 * qh * b0 + 2 * s * b1);
    radial ann = {Ri, R, 0, 0, 0};
    v += 2 * even_int(rl, g_lug, &ann, NULL, 0); /* int 2 S(r_l, x) chord */
    /* lug layers: front lugs lose Ri..r_split + c/2, rear ones r_split - c/2..R,
     * from EPS_STEP inside the face at the pins out to the lug's end:
     * length q_h - EPS_STEP + S(r_l, x) */
    radial fr_ = {Ri, p->r_split + 0.5 * h->c, 0, 0, qh - EPS_STEP};
    radial re_ = {p->r_split - 0.5 * h->c, R, 0, 0, qh - EPS_STEP};
    v -= even_int(rl, g_lug, &fr_, NULL, 0) + even_int(rl, g_lug, &re_, NULL, 0);
    /* the web fills the bore across t_w (the ring band covers it there:
     * rule shell.web_fit); the slot lies inside the bore (rod.web_slot) */
    v += (SW_PI * Ri * Ri - p->slot_narrow * p->slot_long) * p->t_w;
    /* pin holes along y, both sides: the rear ones through the inner layer,
     * the front ones through the outer layer */
    radial hi_ = {Ri, p->r_split - 0.5 * h->c, Ri - 0.7, R + 0.6, 1};
    radial ho_ = {p->r_split + 0.5 * h->c, R, Ri - 0.7, R + 0.6, 1};
    v -= 2 * (even_int(hr, g_hole, &hi_, NULL, 0) + even_int(hr, g_hole, &ho_, NULL, 0));
    return v;
}

static int shell_assumptions(const pgeo *p)
{
    const sw__hood *h = &p->h;
    if (!(h->r_l + 0.4 < h->Ri - 0.6))
        return sw__seterr(SW_ERR_RANGE, "volume model: the lugs (%.3g mm) are as wide as the shell's bore", h->r_l);
    if (!(h->s >= 0) || !(0.5 * p->h.pitch - 0.5 * p->t_w > h->hole_r))
        return sw__seterr(SW_ERR_RANGE, "volume model: the shell's faces or web out of its assumptions");
    return SW_OK;
}

/* Anchor (build_anchor): ring Ri_a..R_a from t_p - 0.5 to La, plate (disc
 * R_a - EPS_STEP and the foot) 0..t_p, two hood sectors R_hin..R_a -
 * EPS_STEP from La - 0.5; the head less the motor recess, shaft hole and
 * screws, the tail with the sleeve, bored; less the pin holes. */
static double anchor_volume(const pgeo *p, int tail)
{
    const sw__hood *h = &p->h;
    double Ra = h->R_a, Ria = h->Ri_a, rd = Ra - EPS_STEP, tp = p->t_p, La = h->La, PI = SW_PI;
    double v = PI * (Ra * Ra - Ria * Ria) * (La - tp + 0.5);
    /* plate: disc rd united with the foot, less its overlap with the ring
     * (0.5 mm: the ring's annulus within the plate) */
    double plate = PI * rd * rd, in_ring = PI * (rd * rd - Ria * Ria);
    if (p->has_foot) {
        double hw = 0.5 * p->foot_w, yb = -p->foot_b, yt = h->R;
        double rect = 2 * hw * (yt - yb), rr = disc_rect(rd, -hw, hw, yb, yt);
        plate += rect - rr;
        in_ring += disc_rect(Ra, -hw, hw, yb, yt) - rr;
    }
    v += plate * tp - 0.5 * in_ring;
    /* hoods: two sectors, 0.5 mm of them inside the ring */
    double sg = tail ? -1 : 1, a0 = 0.5 * PI + sg * h->holes[0], a1 = 0.5 * PI + sg * h->holes[h->nholes - 1];
    double span = fabs(a1 - a0) + 2 * h->hood_margin, sect = span * (rd * rd - h->R_hin * h->R_hin);
    v += sect * (p->z_pl0 + h->hood_end - La + 0.5) - sect * 0.5;
    if (!tail) {
        double mr = p->motor_r, rc = p->recess, sh = p->shaft_hole_r, sr = p->screw_r, sc = p->screw_circle_r;
        v -= PI * mr * mr * rc;
        v -= PI * sh * sh * tp - PI * fmin(sh, mr) * fmin(sh, mr) * rc;
        /* a screw: through the plate, less what the recess took, and into
         * the ring's foot above the plate (0.5 mm) where it reaches it */
        double one = PI * sr * sr * tp - lens(sr, mr, sc) * rc + 0.5 * (lens(sr, Ra, sc) - lens(sr, Ria, sc));
        v -= p->screws * one;
    } else {
        v += PI * p->sleeve_r * p->sleeve_r * (p->sleeve_top - tp);
        v -= PI * p->bore_r * p->bore_r * p->sleeve_top;
    }
    /* radial pin holes through the hood, two per slope hole */
    radial hd = {h->R_hin, rd, h->R_hin - 0.5, Ra + 0.6, 1};
    v -= 2 * h->nholes * even_int(h->hole_r, g_hole, &hd, NULL, 0);
    return v;
}

static int anchor_assumptions(const pgeo *p)
{
    const sw__hood *h = &p->h;
    /* a hole stays within its hood's sector and does not meet another of
     * its row inside the hood (the strips about two radial axes at angle d
     * apart meet out to hole_r / sin(d / 2) from the axis) */
    if (!(h->hole_r < h->R_hin) || asin(h->hole_r / h->R_hin) > h->hood_margin)
        return sw__seterr(SW_ERR_RANGE, "volume model: an anchor pin hole leaves its hood");
    for (int i = 0; i < h->nholes; i++)
        for (int j = 0; j < i; j++)
            if (h->row[i] == h->row[j] && h->hole_r >= h->R_hin * sin(0.5 * fabs(h->holes[i] - h->holes[j])))
                return sw__seterr(SW_ERR_RANGE, "volume model: two anchor pin holes meet inside the hood");
    if (!(p->screw_circle_r + p->screw_r < h->R_a - EPS_STEP) || !(p->recess < p->t_p))
        return sw__seterr(SW_ERR_RANGE, "volume model: the motor mount out of its assumptions");
    return SW_OK;
}

/* ---- where the rod's ends meet its helix tube, in the tube's coordinates ----
 * A point of the tube is C(s) + rho (cos psi N + sin psi B), s in [-r, L + r]
 * (the flat end caps included), rho <= r, volume element
 * rho (1 - kappa rho cos psi) drho dpsi ds.  Along each ray (s, psi) every
 * end piece (a cylinder cut by planes, a prism) is an interval of rho, from
 * a quadratic and linear inequalities, so the overlap of the tube with the
 * union of the end pieces is integrated exactly along rho and by
 * quadrature over s (Gauss-Legendre panels) and psi (periodic midpoints).
 * Used where the hub or the journal reaches into the tube (small helix
 * radius A < hub radius + r); the spokes alone take the torus formula. */

typedef struct {
    double lo, hi;
} ivl;

static ivl ivl_and(ivl a, ivl b) { return (ivl){fmax(a.lo, b.lo), fmin(a.hi, b.hi)}; }

/* {rho: |o + rho d|^2 < R^2} for 2-vectors o, d */
static ivl ivl_disc(const double o[2], const double d[2], double R)
{
    double a = d[0] * d[0] + d[1] * d[1], b = o[0] * d[0] + o[1] * d[1], c = o[0] * o[0] + o[1] * o[1] - R * R;
    if (a < 1e-300) return c < 0 ? (ivl){-INFINITY, INFINITY} : (ivl){1, 0};
    double q = b * b - a * c;
    if (q <= 0) return (ivl){1, 0};
    q = sqrt(q);
    return (ivl){(-b - q) / a, (-b + q) / a};
}

/* {rho: lo <= o + rho d <= hi} */
static ivl ivl_slab(double o, double d, double lo, double hi)
{
    if (fabs(d) < 1e-300) return o >= lo && o <= hi ? (ivl){-INFINITY, INFINITY} : (ivl){1, 0};
    double t0 = (lo - o) / d, t1 = (hi - o) / d;
    return t0 < t1 ? (ivl){t0, t1} : (ivl){t1, t0};
}

/* int over [lo, hi] within [0, r] of rho (1 - kc rho) */
static double ivl_w(ivl a, double r, double kc)
{
    double lo = fmax(a.lo, 0.0), hi = fmin(a.hi, r);
    if (!(hi > lo)) return 0.0;
    return 0.5 * (hi * hi - lo * lo) - kc * (hi * hi * hi - lo * lo * lo) / 3.0;
}

/* The weighted length of the union of up to 3 pieces along a ray, by
 * inclusion-exclusion; sub (the socket) is taken out of piece 0. */
static double ray_union(const ivl *pc, int n, ivl sub, double r, double kc)
{
    double w = 0;
    for (int i = 0; i < n; i++) w += ivl_w(pc[i], r, kc);
    if (n == 2) {
        w -= ivl_w(ivl_and(pc[0], pc[1]), r, kc);
        w -= ivl_w(ivl_and(pc[0], sub), r, kc) - ivl_w(ivl_and(ivl_and(pc[0], sub), pc[1]), r, kc);
    }
    return w;
}

/* The overlap of the helix tube with the head's (tail = 0) or the tail's
 * end pieces. */
#ifndef SW_VOL_PANELS
/* 8 s nodes x 24 psi nodes per end (~20 us): against 32 x 192 the
 * overlap is within 2 %, under 0.02 % of the rod; where only the spoke
 * enters the tube it converges to the torus formula (22.756 mm^3 at the
 * default design at 32 x 192, the formula 22.7560) */
#define SW_VOL_PANELS 2 /* s: panels of 4 Gauss points */
#define SW_VOL_NPSI 24  /* psi: midpoints */
#endif

static double ends_in_tube(const pgeo *p, int tail)
{
    static const double gx[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
    static const double gw[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
    enum { PANELS = SW_VOL_PANELS, NPSI = SW_VOL_NPSI };
    double cps[NPSI], sps[NPSI], hx[6][2];
    for (int j = 0; j < NPSI; j++) {
        cps[j] = cos(2 * SW_PI * (j + 0.5) / NPSI);
        sps[j] = sin(2 * SW_PI * (j + 0.5) / NPSI);
    }
    for (int e = 0; e < 6; e++) {
        hx[e][0] = cos(e * SW_PI / 3);
        hx[e][1] = sin(e * SW_PI / 3);
    }
    double r = p->r, A = p->A, k = p->k, ca = cos(p->alpha), sa = sin(p->alpha), kap = k * ca, rsp = p->r_sp;
    double s0, s1;
    if (!tail) {
        s0 = -r;
        s1 = fmin(p->L + r, (rsp + 0.5 + r * ca) / sa + r * ca);
    } else {
        s1 = p->L + r;
        s0 = fmax(-r, p->L - (r + r * ca) / sa - r * ca);
    }
    double cL = cos(k * p->L), sL = sin(k * p->L), total = 0;
    for (int pn = 0; pn < PANELS; pn++) {
        double a = s0 + (s1 - s0) * pn / PANELS, b = s0 + (s1 - s0) * (pn + 1) / PANELS;
        for (int g = 0; g < 4; g++) {
            double s = 0.5 * (a + b) + 0.5 * (b - a) * gx[g], c = cos(k * s), sn = sin(k * s);
            double C[3] = {s * sa, A * c, A * sn}, N[3] = {0, -c, -sn}, B[3] = {ca, sa * sn, -sa * c};
            double acc = 0;
            for (int j = 0; j < NPSI; j++) {
                double cp = cps[j], sp = sps[j];
                double D[3] = {cp * N[0] + sp * B[0], cp * N[1] + sp * B[1], cp * N[2] + sp * B[2]};
                ivl pc[2], sub = {1, 0};
                if (!tail) {
                    /* hub (socket out of it), spoke along y */
                    double oyz[2] = {C[1], C[2]}, dyz[2] = {D[1], D[2]};
                    pc[0] = ivl_and(ivl_disc(oyz, dyz, p->hub_r), ivl_slab(C[0], D[0], -p->hub_len, rsp + 0.5));
                    ivl sk = ivl_slab(C[0], D[0], -p->hub_len - 1, -p->hub_len + p->sock_depth);
                    if (p->hex)
                        for (int e = 0; e < 6; e++) {
                            double ce = hx[e][0], se = hx[e][1];
                            sk = ivl_and(sk, ivl_slab(ce * C[1] + se * C[2], ce * D[1] + se * D[2], -INFINITY,
                                                      p->sock_r));
                        }
                    else
                        sk = ivl_and(ivl_and(sk, ivl_disc(oyz, dyz, p->sock_r)),
                                     ivl_slab(C[1], D[1], -INFINITY, p->sock_flat));
                    sub = sk;
                    double oxz[2] = {C[0], C[2]}, dxz[2] = {D[0], D[2]};
                    pc[1] = ivl_and(ivl_disc(oxz, dxz, rsp), ivl_slab(C[1], D[1], -0.5 * r, A + 0.5 * r));
                } else {
                    /* journal along x, spoke along the radial direction at the end */
                    double oyz[2] = {C[1], C[2]}, dyz[2] = {D[1], D[2]};
                    pc[0] = ivl_and(ivl_disc(oyz, dyz, r), ivl_slab(C[0], D[0], p->X - r, p->X + p->journal_len));
                    double ou[2] = {C[0] - p->X, sL * C[1] - cL * C[2]}, du[2] = {D[0], sL * D[1] - cL * D[2]};
                    pc[1] = ivl_and(ivl_disc(ou, du, rsp),
                                    ivl_slab(cL * C[1] + sL * C[2], cL * D[1] + sL * D[2], -0.5 * r, A + 0.5 * r));
                }
                acc += ray_union(pc, 2, sub, r, kap * cp);
            }
            total += 0.5 * (b - a) * gw[g] * acc * 2 * SW_PI / NPSI;
        }
    }
    return total;
}

/* Rod with its ends (build_rod): the helix tube from s = -r to L + r, the
 * hub (less the socket) and spoke at the head, the spoke and journal at the
 * tail; the pieces' overlaps subtracted. */
static double rod_volume(const pgeo *p)
{
    double r = p->r, A = p->A, rsp = p->r_sp, PI = SW_PI, kap = p->k * cos(p->alpha);
    double v = PI * r * r * (p->L + 2 * r); /* Pappus */
    double sock = p->hex ? 2 * sqrt(3.0) * p->sock_r * p->sock_r
                         : PI * p->sock_r * p->sock_r - (p->sock_r * p->sock_r * acos(p->sock_flat / p->sock_r) -
                                                         p->sock_flat * S(p->sock_r, p->sock_flat));
    v += PI * p->hub_r * p->hub_r * (p->hub_len + rsp + 0.5) - sock * p->sock_depth;
    v += 2 * PI * rsp * rsp * (A + r) + PI * r * r * (p->journal_len + r);
    /* spoke through the hub (kinks where S(hub_r, t) = r / 2 or A + r / 2)
     * and through the journal */
    radial hub = {0, p->hub_r, 0.5 * r, A + 0.5 * r, 0}, jr = {0, r, 0.5 * r, A + 0.5 * r, 0};
    double kink[2] = {S(p->hub_r, 0.5 * r), S(p->hub_r, A + 0.5 * r)};
    v -= even_int(rsp, g_cross, &hub, kink, 2);
    double kj[2] = {S(r, 0.5 * r), S(r, A + 0.5 * r)};
    v -= even_int(rsp, g_cross, &jr, kj, 2);
    /* the ends into the tube: the spoke alone (torus), or all of them */
    torus q = {r, 1 / kap};
    int torus_ok = kap * r <= 0.2;
    v -= torus_ok && p->hub_r < A - r ? even_int(rsp, g_torus, &q, NULL, 0) : ends_in_tube(p, 0);
    v -= torus_ok && r < A - r ? even_int(rsp, g_torus, &q, NULL, 0) : ends_in_tube(p, 1);
    return v;
}

static int rod_assumptions(const pgeo *p)
{
    /* the socket stays inside the hub, clear of the spoke (rules
     * rod.hub_socket, rod.shaft_through) */
    if (!(p->hub_len > p->r_sp))
        return sw__seterr(SW_ERR_RANGE, "volume model: the rod's hub out of its assumptions");
    return SW_OK;
}

int geo_volumes(const pgeo *p, double vol_mm3[SW_PART_KINDS])
{
    for (int i = 0; i < SW_PART_KINDS; i++) vol_mm3[i] = NAN;
    int st;
    if ((st = shell_assumptions(p)) || (st = anchor_assumptions(p)) || (st = rod_assumptions(p))) return st;
    vol_mm3[SW_PART_ROD] = rod_volume(p);
    vol_mm3[SW_PART_SHELL] = shell_volume(p);
    vol_mm3[SW_PART_HEAD_ANCHOR] = anchor_volume(p, 0);
    vol_mm3[SW_PART_TAIL_ANCHOR] = anchor_volume(p, 1);
    /* the hole labels (label.c): disjoint prisms engraved from the rear
     * face, their area times their depth, exactly */
    if (p->labels) {
        vol_mm3[SW_PART_HEAD_ANCHOR] -= label_area(p, 0) * label_depth(p);
        vol_mm3[SW_PART_TAIL_ANCHOR] -= label_area(p, 1) * label_depth(p);
    }
    return SW_OK;
}
