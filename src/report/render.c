/* Renders of part meshes for the report: an orthographic view, z-buffered,
 * flat shaded (one colour per facet, two lights), with feature lines
 * (silhouettes, creases, depth steps), rendered at twice the size and
 * averaged down, written as a PNG (src/base/png.c).  A file of its own: a
 * small software rasteriser that knows nothing of the page. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "base/png.h"
#include "report/internal.h"

#define SS 2 /* supersampling per axis */

typedef struct { double x, y, z; } v3;

static v3 v3_sub(v3 a, v3 b) { return (v3){a.x - b.x, a.y - b.y, a.z - b.z}; }
static double v3_dot(v3 a, v3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
static v3 v3_cross(v3 a, v3 b) { return (v3){a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
static v3 v3_scale(v3 a, double s) { return (v3){a.x * s, a.y * s, a.z * s}; }
static v3 v3_add(v3 a, v3 b) { return (v3){a.x + b.x, a.y + b.y, a.z + b.z}; }
static v3 v3_norm(v3 a)
{
    double l = sqrt(v3_dot(a, a));
    return l > 0 ? v3_scale(a, 1 / l) : a;
}

/* The camera and the mesh as it sees it. */
typedef struct view {
    v3 d, right, up;             /* towards the camera; the image's x and y axes */
    v3 c;                        /* centre of the mesh's bounding box */
    double size;                 /* its diagonal */
    double sx0, sx1, sy0, sy1;   /* the projected extent */
    int W, H;                    /* the supersampled image */
    double scale, xm, ym;        /* mesh to pixel: (p - (xm, ym)) * scale about the image centre */
} view;

/* The z-buffer and what each pixel shows. */
typedef struct raster {
    size_t np;                   /* W * H */
    float *zb;                   /* depth towards the camera */
    int32_t *tri;                /* the triangle seen, or -1 */
    float *nrm;                  /* a normal per triangle, facing the camera */
    unsigned char *shade;        /* an RGB per triangle */
} raster;

/* The view basis from azimuth and elevation, the centre and size of the
 * mesh and its projected extent.  SW_ERR_INVALID for a mesh of no extent. */
static int view_setup(view *v, const sw_mesh *m, double az_deg, double el_deg)
{
    const double az = az_deg * SW_DEG, el = el_deg * SW_DEG;
    v3 d = {cos(el) * cos(az), cos(el) * sin(az), sin(el)}; /* towards the camera */
    v3 fwd = v3_scale(d, -1), zup = {0, 0, 1};
    v3 right = v3_norm(v3_cross(fwd, zup));
    if (!(v3_dot(right, right) > 0.5)) right = (v3){0, 1, 0};
    v3 up = v3_cross(right, fwd);
    v->d = d, v->right = right, v->up = up;
    /* centre and projected extent */
    v3 lo = {INFINITY, INFINITY, INFINITY}, hi = {-INFINITY, -INFINITY, -INFINITY};
    size_t nv = m->n_tri * 3;
    for (size_t i = 0; i < nv; i++) {
        const double *p = m->xyz + 3 * i;
        if (p[0] < lo.x) lo.x = p[0];
        if (p[1] < lo.y) lo.y = p[1];
        if (p[2] < lo.z) lo.z = p[2];
        if (p[0] > hi.x) hi.x = p[0];
        if (p[1] > hi.y) hi.y = p[1];
        if (p[2] > hi.z) hi.z = p[2];
    }
    v3 c = v3_scale(v3_add(lo, hi), 0.5);
    double size = sqrt(v3_dot(v3_sub(hi, lo), v3_sub(hi, lo)));
    if (!(size > 0) || !isfinite(size)) return sw__seterr(SW_ERR_INVALID, "render: the mesh has no extent");
    v->c = c, v->size = size;
    double sx0 = INFINITY, sx1 = -INFINITY, sy0 = INFINITY, sy1 = -INFINITY;
    for (size_t i = 0; i < nv; i++) {
        v3 p = v3_sub((v3){m->xyz[3 * i], m->xyz[3 * i + 1], m->xyz[3 * i + 2]}, c);
        double x = v3_dot(p, right), y = v3_dot(p, up);
        if (x < sx0) sx0 = x;
        if (x > sx1) sx1 = x;
        if (y < sy0) sy0 = y;
        if (y > sy1) sy1 = y;
    }
    v->sx0 = sx0, v->sx1 = sx1, v->sy0 = sy0, v->sy1 = sy1;
    return SW_OK;
}

/* The image height from the view's aspect, within [0.35 w, 0.9 w]. */
static int auto_height(const view *v, int w)
{
    double a = (v->sy1 - v->sy0) / fmax(v->sx1 - v->sx0, 1e-12 * v->size);
    a = a < 0.35 ? 0.35 : a > 0.9 ? 0.9 : a;
    return (int)(w * a + 0.5);
}

/* The supersampled image's size and the scale that fits the mesh in it. */
static void view_fit(view *v, int w, int h)
{
    const int W = w * SS, H = h * SS;
    const double margin = 0.06 * (W < H ? W : H);
    v->W = W, v->H = H;
    v->scale = fmin((W - 2 * margin) / fmax(v->sx1 - v->sx0, 1e-12 * v->size),
                    (H - 2 * margin) / fmax(v->sy1 - v->sy0, 1e-12 * v->size));
    v->xm = 0.5 * (v->sx0 + v->sx1), v->ym = 0.5 * (v->sy0 + v->sy1);
}

/* Triangle t's normal (towards the camera) and flat shade under the key
 * and fill lights, with a specular highlight. */
static void shade_triangle(raster *ra, const view *v, const double *q, size_t t, v3 key, v3 fill,
                           const unsigned char rgb[3])
{
    v3 a = {q[0], q[1], q[2]}, b = {q[3], q[4], q[5]}, cc = {q[6], q[7], q[8]};
    v3 n = v3_norm(v3_cross(v3_sub(b, a), v3_sub(cc, a)));
    if (v3_dot(n, v->d) < 0) n = v3_scale(n, -1); /* two-sided: what is seen faces the camera */
    ra->nrm[3 * t] = (float)n.x;
    ra->nrm[3 * t + 1] = (float)n.y;
    ra->nrm[3 * t + 2] = (float)n.z;
    double I = 0.28 + 0.62 * fmax(0, v3_dot(n, key)) + 0.2 * fmax(0, v3_dot(n, fill));
    v3 hv = v3_norm(v3_add(key, v->d));
    double spec = pow(fmax(0, v3_dot(n, hv)), 40) * 0.25;
    for (int k = 0; k < 3; k++) {
        double val = rgb[k] * I + 255 * spec;
        ra->shade[3 * t + k] = (unsigned char)(val > 255 ? 255 : val < 0 ? 0 : val + 0.5);
    }
}

/* Project triangle t (vertices q) and write it into the z-buffer, row by
 * row: each row's span is where it crosses the edges. */
static void raster_triangle(raster *ra, const view *v, const double *q, size_t t)
{
    const int W = v->W, H = v->H;
    double px[3], py[3], pz[3];
    for (int k = 0; k < 3; k++) {
        v3 p = v3_sub((v3){q[3 * k], q[3 * k + 1], q[3 * k + 2]}, v->c);
        px[k] = (v3_dot(p, v->right) - v->xm) * v->scale + 0.5 * W;
        py[k] = 0.5 * H - (v3_dot(p, v->up) - v->ym) * v->scale;
        pz[k] = v3_dot(p, v->d);
    }
    double area = (px[1] - px[0]) * (py[2] - py[0]) - (px[2] - px[0]) * (py[1] - py[0]);
    if (fabs(area) < 1e-12) return;
    int x0 = (int)floor(fmin(px[0], fmin(px[1], px[2]))), x1 = (int)ceil(fmax(px[0], fmax(px[1], px[2])));
    int y0 = (int)floor(fmin(py[0], fmin(py[1], py[2]))), y1 = (int)ceil(fmax(py[0], fmax(py[1], py[2])));
    if (x0 < 0) x0 = 0;
    if (y0 < 0) y0 = 0;
    if (x1 > W - 1) x1 = W - 1;
    if (y1 > H - 1) y1 = H - 1;
    double inv = 1.0 / area;
    for (int y = y0; y <= y1; y++) {
        double cy = y + 0.5;
        /* the row's span inside the triangle: where it crosses the edges */
        double xl = INFINITY, xr = -INFINITY;
        for (int e = 0; e < 3; e++) {
            int ea = e, eb = (e + 1) % 3;
            double ya = py[ea], yb = py[eb];
            if ((cy < ya && cy < yb) || (cy > ya && cy > yb)) continue;
            double xx;
            if (ya == yb) {
                xl = fmin(xl, fmin(px[ea], px[eb]));
                xr = fmax(xr, fmax(px[ea], px[eb]));
                continue;
            }
            xx = px[ea] + (cy - ya) * (px[eb] - px[ea]) / (yb - ya);
            xl = fmin(xl, xx);
            xr = fmax(xr, xx);
        }
        if (!(xl <= xr)) continue;
        int xa = (int)floor(xl - 0.5), xb = (int)ceil(xr - 0.5);
        if (xa < x0) xa = x0;
        if (xb > x1) xb = x1;
        for (int x = xa; x <= xb; x++) {
            double cx = x + 0.5;
            double w0 = ((px[1] - cx) * (py[2] - cy) - (px[2] - cx) * (py[1] - cy)) * inv;
            double w1 = ((px[2] - cx) * (py[0] - cy) - (px[0] - cx) * (py[2] - cy)) * inv;
            double w2 = 1 - w0 - w1;
            if (w0 < 0 || w1 < 0 || w2 < 0) continue;
            float z = (float)(w0 * pz[0] + w1 * pz[1] + w2 * pz[2]);
            size_t idx = (size_t)y * (size_t)W + (size_t)x;
            if (z > ra->zb[idx]) {
                ra->zb[idx] = z;
                ra->tri[idx] = (int32_t)t;
            }
        }
    }
}

/* Every triangle shaded and drawn into the z-buffer. */
static void raster_mesh(raster *ra, const view *v, const sw_mesh *m, const unsigned char rgb[3])
{
    for (size_t i = 0; i < ra->np; i++) {
        ra->zb[i] = -INFINITY;
        ra->tri[i] = -1;
    }
    /* lights (view space): a key light from the upper left in front, a fill from the right */
    v3 key = v3_norm(v3_add(v3_add(v3_scale(v->d, 0.85), v3_scale(v->up, 0.4)), v3_scale(v->right, -0.35)));
    v3 fill = v3_norm(v3_add(v3_add(v3_scale(v->d, 0.5), v3_scale(v->up, -0.3)), v3_scale(v->right, 0.8)));
    for (size_t t = 0; t < m->n_tri; t++) {
        const double *q = m->xyz + 9 * t;
        shade_triangle(ra, v, q, t, key, fill, rgb);
        raster_triangle(ra, v, q, t);
    }
}

/* The image: each pixel's facet colour (white background), then feature
 * lines darkened: silhouette, creases over 35 deg, depth steps. */
static void colour_and_lines(unsigned char *img, const raster *ra, const view *v)
{
    const int W = v->W, H = v->H;
    const int32_t *tri = ra->tri;
    const float *nrm = ra->nrm, *zb = ra->zb;
    const unsigned char bg[3] = {255, 255, 255};
    for (size_t i = 0; i < ra->np; i++) {
        const unsigned char *s = tri[i] >= 0 ? ra->shade + 3 * (size_t)tri[i] : bg;
        img[3 * i] = s[0];
        img[3 * i + 1] = s[1];
        img[3 * i + 2] = s[2];
    }
    const float crease = 0.82f;
    const float zstep = (float)(0.02 * v->size);
    for (int y = 0; y < H; y++)
        for (int x = 0; x < W; x++) {
            size_t i = (size_t)y * (size_t)W + (size_t)x;
            for (int k = 0; k < 2; k++) {
                int nx = x + (k == 0), ny = y + (k == 1);
                if (nx >= W || ny >= H) continue;
                size_t j = (size_t)ny * (size_t)W + (size_t)nx;
                int a = tri[i], b = tri[j];
                if (a < 0 && b < 0) continue;
                int edge = 0;
                if (a < 0 || b < 0) edge = 1;
                else if (a != b) {
                    float dot = nrm[3 * a] * nrm[3 * b] + nrm[3 * a + 1] * nrm[3 * b + 1] + nrm[3 * a + 2] * nrm[3 * b + 2];
                    edge = dot < crease || fabsf(zb[i] - zb[j]) > zstep;
                }
                if (!edge) continue;
                size_t e[2] = {i, j};
                for (int q = 0; q < 2; q++) {
                    if (tri[e[q]] < 0) continue;
                    img[3 * e[q]] = (unsigned char)(img[3 * e[q]] * 0.3);
                    img[3 * e[q] + 1] = (unsigned char)(img[3 * e[q] + 1] * 0.3);
                    img[3 * e[q] + 2] = (unsigned char)(img[3 * e[q] + 2] * 0.3);
                }
            }
        }
}

/* Average the supersampled image (W = w * SS wide) down to w x h. */
static void average_down(unsigned char *small, const unsigned char *img, int w, int h, int W)
{
    for (int y = 0; y < h; y++)
        for (int x = 0; x < w; x++)
            for (int k = 0; k < 3; k++) {
                unsigned sum = 0;
                for (int j = 0; j < SS; j++)
                    for (int i = 0; i < SS; i++) sum += img[3 * ((size_t)(y * SS + j) * (size_t)W + (size_t)(x * SS + i)) + (size_t)k];
                small[3 * ((size_t)y * (size_t)w + (size_t)x) + (size_t)k] = (unsigned char)((sum + SS * SS / 2) / (SS * SS));
            }
}

/* The image as a PNG, appended to out in base64. */
static int append_png_base64(rb_buf *out, const unsigned char *small, int w, int h)
{
    unsigned char *png = NULL;
    size_t n = 0;
    int st = sw__png_encode(&png, &n, small, w, h);
    if (!st) {
        rb_base64(out, png, n);
        if (out->oom) st = sw__seterr(SW_ERR_NOMEM, "out of memory for a render");
    }
    free(png);
    return st;
}

int rr_render_png_base64(rb_buf *out, const sw_mesh *m, double az_deg, double el_deg, int w, int h,
                         const unsigned char rgb[3], int *h_out)
{
    if (!out || !m || !m->xyz || m->n_tri == 0 || w < 8 || h < 0 || (h > 0 && h < 8) || w > 4096 || h > 4096)
        return sw__seterr(SW_ERR_INVALID, "render: no mesh or a bad image size");
    view v;
    memset(&v, 0, sizeof v);
    int st = view_setup(&v, m, az_deg, el_deg);
    if (st) return st;
    if (h == 0) h = auto_height(&v, w);
    if (h_out) *h_out = h;
    view_fit(&v, w, h);
    raster ra;
    ra.np = (size_t)v.W * (size_t)v.H;
    ra.zb = sw__malloc(ra.np * sizeof *ra.zb);
    ra.tri = sw__malloc(ra.np * sizeof *ra.tri);
    ra.nrm = sw__malloc(m->n_tri * 3 * sizeof *ra.nrm);
    ra.shade = sw__malloc(m->n_tri * 3);
    unsigned char *img = sw__malloc(ra.np * 3);
    unsigned char *small = sw__malloc((size_t)w * (size_t)h * 3);
    if (!ra.zb || !ra.tri || !ra.nrm || !ra.shade || !img || !small || m->n_tri > (size_t)INT32_MAX) {
        st = sw__seterr(SW_ERR_NOMEM, "out of memory for a render");
        goto done;
    }
    raster_mesh(&ra, &v, m, rgb);
    colour_and_lines(img, &ra, &v);
    average_down(small, img, w, h, v.W);
    st = append_png_base64(out, small, w, h);
done:
    free(ra.zb);
    free(ra.tri);
    free(ra.nrm);
    free(ra.shade);
    free(img);
    free(small);
    return st;
}
