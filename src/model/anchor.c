/* The anchors as printed bodies (src/anchor.h; docs/model.md "The anchors"). */
#include <math.h>
#include <string.h>

#include "model/anchor.h"
#include "model/hood.h"
#include "base/internal.h"

#define MM 1e-3

/* The printed ring's radius comes from the parts geometry, which searches
 * the end shell's swing under the pin hood (milliseconds): cached per
 * thread for the last design, keyed on every field but those the parts do
 * not depend on (the hole in use, motor speed and line, masses), so that
 * sweeps and optimizers over those reuse it. */
static double printed_ring_radius(const sw_design *d, int *from_parts)
{
    static _Thread_local struct {
        int valid, from_parts;
        sw_design key;
        double Ra;
    } cache;
    sw_design key;
    memcpy(&key, d, sizeof key);
    memset(key.name, 0, sizeof key.name);
    key.slope = key.motor_rps = key.stall_torque = key.no_load_rps = key.mass = 0;
    key.motor_mass = 0;
    key.mass_auto = 0;
    if (cache.valid && memcmp(&cache.key, &key, sizeof key) == 0) {
        *from_parts = cache.from_parts;
        return cache.Ra;
    }
    /* the parts' formulas run past the checks a design may fail (the
     * evaluator accepts designs the parts module refuses), so the ring
     * does not jump at the edge of what can be built; their messages must
     * not replace the caller's last error */
    char saved[1024];
    snprintf(saved, sizeof saved, "%s", sw_errmsg());
    double Ra = sw__hood_anchor_radius(d);
    sw__seterr(SW_OK, "%s", saved);
    int fp = Ra > 0;
    if (!fp) Ra = 0.5 * d->shell_diameter + d->clearance + d->shell_wall;
    memcpy(&cache.key, &key, sizeof key);
    cache.Ra = Ra;
    cache.from_parts = fp;
    cache.valid = 1;
    *from_parts = fp;
    return Ra;
}

/* Distance from the axis to the foot rectangle [-w/2, w/2] x [-b, R] along
 * the direction th in the (y, z) plane. */
static double rect_r(const sw__anchor *a, double th)
{
    double c = cos(th), s = sin(th), r = INFINITY;
    if (c > 1e-15) r = fmin(r, 0.5 * a->foot_w / c);
    if (c < -1e-15) r = fmin(r, -0.5 * a->foot_w / c);
    if (s > 1e-15) r = fmin(r, a->R / s);
    if (s < -1e-15) r = fmin(r, -a->foot_b / s);
    return r;
}

/* Distance to the ring polygon (SW__ANCHOR_SEG sides, vertices at
 * 2 pi (j + 1/2) / SEG) of radius r along th. */
static double gon_r(double r, double th)
{
    double side = 2.0 * SW_PI / SW__ANCHOR_SEG;
    double k = floor(th / side + 0.5), mid = k * side; /* the side's normal */
    return r * cos(0.5 * side) / cos(th - mid);
}

static double outline_r(const sw__anchor *a, double th)
{
    double rg = gon_r(a->Ra, th);
    if (!(a->foot_w > 0)) return rg;
    return fmax(rg, rect_r(a, th));
}

/* Plate outline: the union of the foot rectangle and the ring polygon,
 * star-shaped about the axis, sampled at every vertex angle of both and at
 * the angles where the larger of the two changes (bisection), so the
 * polygon is their union exactly. */
static void build_outline(sw__anchor *a)
{
    double th[2 * SW__ANCHOR_OUTLINE];
    int n = 0;
    for (int j = 0; j < SW__ANCHOR_SEG; j++) th[n++] = 2.0 * SW_PI * (j + 0.5) / SW__ANCHOR_SEG;
    if (a->foot_w > 0) {
        double cy[4] = {0.5 * a->foot_w, -0.5 * a->foot_w, -0.5 * a->foot_w, 0.5 * a->foot_w};
        double cz[4] = {a->R, a->R, -a->foot_b, -a->foot_b};
        for (int i = 0; i < 4; i++) {
            double t = atan2(cz[i], cy[i]);
            th[n++] = t < 0 ? t + 2.0 * SW_PI : t;
        }
    }
    /* sort (insertion: n <= 52) */
    for (int i = 1; i < n; i++)
        for (int j = i; j > 0 && th[j] < th[j - 1]; j--) {
            double t = th[j];
            th[j] = th[j - 1];
            th[j - 1] = t;
        }
    a->n_out = 0;
    for (int i = 0; i < n && a->n_out < SW__ANCHOR_OUTLINE; i++) {
        double t0 = th[i], t1 = i + 1 < n ? th[i + 1] : th[0] + 2.0 * SW_PI;
        double r0 = outline_r(a, t0);
        a->oy[a->n_out] = r0 * cos(t0);
        a->oz[a->n_out] = r0 * sin(t0);
        a->n_out++;
        if (!(a->foot_w > 0) || a->n_out >= SW__ANCHOR_OUTLINE) continue;
        /* does the larger shape change within (t0, t1)? */
        int g0 = gon_r(a->Ra, t0 + 1e-12) >= rect_r(a, t0 + 1e-12);
        int g1 = gon_r(a->Ra, t1 - 1e-12) >= rect_r(a, t1 - 1e-12);
        if (g0 == g1) continue;
        double lo = t0, hi = t1;
        for (int it = 0; it < 60; it++) {
            double m = 0.5 * (lo + hi);
            if ((gon_r(a->Ra, m) >= rect_r(a, m)) == g0) lo = m;
            else hi = m;
        }
        double tm = 0.5 * (lo + hi), rm = outline_r(a, tm);
        a->oy[a->n_out] = rm * cos(tm);
        a->oz[a->n_out] = rm * sin(tm);
        a->n_out++;
    }
}

/* The ring polygon of radius r. */
static void gon(double r, double *y, double *z)
{
    for (int j = 0; j < SW__ANCHOR_SEG; j++) {
        double t = 2.0 * SW_PI * (j + 0.5) / SW__ANCHOR_SEG;
        y[j] = r * cos(t);
        z[j] = r * sin(t);
    }
}

/* Outward normals (counter-clockwise polygon) and lengths of its edges. */
static void edges(int n, const double *y, const double *z, double *ny, double *nz, double *len)
{
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        double dy = y[j] - y[i], dz = z[j] - z[i], l = hypot(dy, dz);
        len[i] = l;
        ny[i] = l > 0 ? dz / l : 0.0;
        nz[i] = l > 0 ? -dy / l : 0.0;
    }
}

void sw__anchor_init(sw__anchor *a, const sw_design *d)
{
    memset(a, 0, sizeof *a);
    a->R = 0.5 * d->shell_diameter;
    a->Ra = printed_ring_radius(d, &a->ra_from_parts);
    a->length = d->anchor_length;
    a->plate = d->foot_thickness < d->anchor_length ? d->foot_thickness : d->anchor_length;
    a->foot_w = d->foot_width > 0 ? d->foot_width : 0.0;
    a->foot_b = a->foot_w > 0 ? d->foot_below_axis : 0.0;
    a->x_head = 0.0;
    a->x_tail = d->rod_length * sin(d->helix_angle);
    build_outline(a);
    gon(a->Ra, a->ry, a->rz);
    gon(a->R, a->sy, a->sz);
    edges(a->n_out, a->oy, a->oz, a->ony, a->onz, a->ol);
    edges(SW__ANCHOR_SEG, a->ry, a->rz, a->rny, a->rnz, a->rl);
}

/* Area and centroid of the part of a polygon (y, z) below z = zs
 * (one Sutherland-Hodgman pass, then the shoelace formula). */
static double poly_below(int n, const double *y, const double *z, double zs, double *yc, double *zc)
{
    double py[2 * SW__ANCHOR_OUTLINE + 4], pz[2 * SW__ANCHOR_OUTLINE + 4];
    int m = 0;
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        int in_i = z[i] <= zs, in_j = z[j] <= zs;
        if (in_i) {
            py[m] = y[i];
            pz[m] = z[i];
            m++;
        }
        if (in_i != in_j) {
            double t = (zs - z[i]) / (z[j] - z[i]);
            py[m] = y[i] + t * (y[j] - y[i]);
            pz[m] = zs;
            m++;
        }
    }
    double A = 0, cy = 0, cz = 0;
    for (int i = 0; i < m; i++) {
        int j = (i + 1) % m;
        double cr = py[i] * pz[j] - py[j] * pz[i];
        A += cr;
        cy += (py[i] + py[j]) * cr;
        cz += (pz[i] + pz[j]) * cr;
    }
    A *= 0.5;
    if (!(A > 0)) {
        *yc = *zc = 0;
        return 0.0;
    }
    *yc = cy / (6.0 * A);
    *zc = cz / (6.0 * A);
    return A;
}


typedef struct emit {
    sw__anchor_out *o;
    size_t n;
    const double *vb;
    double inv_v;  /* 1 / |vb|, 0 at rest */
    double zl, zt; /* surface for leading / trailing faces, relative to the axis */
    /* clipped polygons of this anchor (the outline and the ring polygon
     * serve two faces each, mostly at the same surface) */
    struct {
        const double *py;
        double zs, A, yc, zc;
    } memo[4];
    int n_memo;
} emit;

static double clipped(emit *e, int n, const double *y, const double *z, double zs, double *yc, double *zc)
{
    for (int k = 0; k < e->n_memo; k++)
        if (e->memo[k].py == y && e->memo[k].zs == zs) {
            *yc = e->memo[k].yc;
            *zc = e->memo[k].zc;
            return e->memo[k].A;
        }
    double A = poly_below(n, y, z, zs, yc, zc);
    if (e->n_memo < 4) {
        int k = e->n_memo++;
        e->memo[k].py = y;
        e->memo[k].zs = zs;
        e->memo[k].A = A;
        e->memo[k].yc = *yc;
        e->memo[k].zc = *zc;
    }
    return A;
}

static void put(emit *e, const double n[3], double depth, double area, double px, double py, double pz)
{
    if (!(area > 0) || !(depth > 0)) return;
    sw__anchor_out *o = e->o;
    size_t i = e->n++;
    o->nx[i] = n[0];
    o->ny[i] = n[1];
    o->nz[i] = n[2];
    o->vx[i] = e->vb[0];
    o->vy[i] = e->vb[1];
    o->vz[i] = e->vb[2];
    o->depth[i] = depth;
    o->area[i] = area;
    o->px[i] = px;
    o->py[i] = py;
    o->pz[i] = pz;
}

/* The surface a face meets: zs_lead, moving towards zs_trail with the
 * share of the face looking backwards, max(0, -n.Vb/|Vb|) (continuous in
 * the direction; the same for both when they are equal). */
static double surf(const emit *e, const double n[3])
{
    double back = -(n[0] * e->vb[0] + n[1] * e->vb[1]) * e->inv_v;
    return e->zl + (e->zt - e->zl) * (back > 0 ? back : 0.0);
}

/* A flat face normal to x (sg = +-1): polygon P minus polygon Q (Q inside
 * P, or NULL), at axial position x. */
static void x_face(emit *e, double sg, double x, int np, const double *py, const double *pz, int nq,
                   const double *qy, const double *qz)
{
    double n[3] = {sg, 0, 0}, zs = surf(e, n), y1, z1, y2 = 0, z2 = 0;
    double A = clipped(e, np, py, pz, zs, &y1, &z1), B = nq ? clipped(e, nq, qy, qz, zs, &y2, &z2) : 0.0;
    double area = A - B;
    if (!(area > 1e-14 * (A + 1e-30))) return;
    double yc = (A * y1 - B * y2) / area, zc = (A * z1 - B * z2) / area;
    put(e, n, zs - zc, area, x, yc, zc);
}

/* The sides of a prism over a polygon's edges (outward normals ny, nz,
 * lengths l), length len along x, centred at x. */
static void sides(emit *e, double x, double len, int n, const double *y, const double *z, const double *ny,
                  const double *nz, const double *el)
{
    for (int i = 0; i < n; i++) {
        int j = (i + 1) % n;
        double dy = y[j] - y[i], dz = z[j] - z[i], l = el[i];
        if (!(l > 0)) continue;
        double nn[3] = {0, ny[i], nz[i]}, zs = surf(e, nn);
        /* the part of the edge below zs */
        double t0 = 0, t1 = 1;
        if (dz != 0) {
            double t = (zs - z[i]) / dz;
            if (dz > 0) t1 = fmin(t1, t);
            else t0 = fmax(t0, t);
        } else if (z[i] > zs) {
            continue;
        }
        if (!(t1 > t0)) continue;
        double tm = 0.5 * (t0 + t1), ym = y[i] + tm * dy, zm = z[i] + tm * dz;
        put(e, nn, zs - zm, (t1 - t0) * l * len, x, ym, zm);
    }
}

size_t sw__anchor_elements(const sw__anchor *a, const double vb[2][3], double h, const double zs_lead[2],
                           const double zs_trail[2], double xc, sw__anchor_out *o)
{
    emit e;
    memset(&e, 0, sizeof e);
    e.o = o;
    const double *ry = a->ry, *rz = a->rz, *sy = a->sy, *sz = a->sz;
    double ring = a->length - a->plate;
    for (int tail = 0; tail < 2; tail++) {
        double v = sqrt(vb[tail][0] * vb[tail][0] + vb[tail][1] * vb[tail][1]);
        e.vb = vb[tail];
        e.inv_v = v > 0 ? 1.0 / v : 0.0;
        e.zl = zs_lead[tail] - h;
        e.zt = zs_trail[tail] - h;
        e.n_memo = 0;
        /* sg: the outward direction of the anchor's rear face */
        double sg = tail ? 1.0 : -1.0, front = tail ? a->x_tail : a->x_head;
        double rear = front + sg * a->length, inner = front + sg * ring;
        x_face(&e, sg, rear - xc, a->n_out, a->oy, a->oz, 0, NULL, NULL);
        x_face(&e, -sg, inner - xc, a->n_out, a->oy, a->oz, SW__ANCHOR_SEG, ry, rz);
        if (a->Ra > a->R) x_face(&e, -sg, front - xc, SW__ANCHOR_SEG, ry, rz, SW__ANCHOR_SEG, sy, sz);
        sides(&e, 0.5 * (rear + inner) - xc, a->plate, a->n_out, a->oy, a->oz, a->ony, a->onz, a->ol);
        if (ring > 0) sides(&e, 0.5 * (inner + front) - xc, ring, SW__ANCHOR_SEG, ry, rz, a->rny, a->rnz, a->rl);
    }
    return e.n;
}

double sw__anchor_lowest(const sw__anchor *a, double h)
{
    double zmin = 0;
    for (int i = 0; i < a->n_out; i++) zmin = fmin(zmin, a->oz[i]);
    return -(h + zmin);
}
