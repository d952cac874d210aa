/* MPM snapshots (CSV, PNG); files are written atomically (sw_atomic_open,
 * src/fsutil.c). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "base/internal.h"
#include "base/png.h"
#include "mpm/internal.h"

static double pressure_of(const sw_mpm *s, size_t i)
{
    double sig[3];
    sw_mpm_particle(s, i, NULL, NULL, sig, NULL);
    return -0.5 * (sig[0] + sig[2]);
}

int sw_mpm_write_csv(const sw_mpm *s, const char *path)
{
    if (!s || !path) return sw__seterr(SW_ERR_INVALID, "mpm: NULL argument to write_csv");
    sw_atomic_file a;
    int st = sw_atomic_open(&a, path, "w");
    if (st) return st;
    fprintf(a.f, "x_m,y_m,vx_m_s,vy_m_s,pressure_Pa,q\n");
    for (size_t i = 0; i < s->n; i++) {
        double x[2], v[2], q;
        sw_mpm_particle(s, i, x, v, NULL, &q);
        fprintf(a.f, "%.6g,%.6g,%.5g,%.5g,%.5g,%.4g\n", x[0], x[1], v[0], v[1], pressure_of(s, i), q);
    }
    return sw_atomic_commit(&a, 1);
}

/* Pressure colour map: light sand (free surface) to dark brown (deep). */
static void colour(double t, unsigned char rgb[3])
{
    if (!(t >= 0)) t = 0;
    if (t > 1) t = 1;
    static const double c0[3] = {250, 225, 150}, c1[3] = {120, 60, 20};
    for (int k = 0; k < 3; k++) rgb[k] = (unsigned char)lround(c0[k] + t * (c1[k] - c0[k]));
}

int sw_mpm_write_png(const sw_mpm *s, const char *path, int w)
{
    if (!s || !path) return sw__seterr(SW_ERR_INVALID, "mpm: NULL argument to write_png");
    if (w < 16 || w > 8192) return sw__seterr(SW_ERR_INVALID, "mpm: PNG width %d is not in 16..8192", w);
    int h = (int)lround(w * s->H / s->W);
    if (h < 8) h = 8;
    if (h > 8192) h = 8192;
    unsigned char *rgb = sw__malloc((size_t)w * (size_t)h * 3);
    if (!rgb) return sw__seterr(SW_ERR_NOMEM, "mpm: out of memory for a PNG");
    memset(rgb, 255, (size_t)w * (size_t)h * 3);
    double sc = w / s->W, pmax = 1e-9;
    for (size_t i = 0; i < s->n; i++) pmax = fmax(pmax, pressure_of(s, i));
    /* each particle a square of its spacing (at least one pixel) */
    int r = (int)ceil(0.5 * sc * s->dx / s->opt.ppc);
    if (r < 1) r = 1;
    for (size_t i = 0; i < s->n; i++) {
        double x[2];
        sw_mpm_particle(s, i, x, NULL, NULL, NULL);
        unsigned char c[3];
        colour(pressure_of(s, i) / pmax, c);
        int px = (int)(x[0] * sc), py = h - 1 - (int)(x[1] * sc);
        for (int dy = -r + 1; dy < r; dy++)
            for (int dx = -r + 1; dx < r; dx++) {
                int X = px + dx, Y = py + dy;
                if (X < 0 || Y < 0 || X >= w || Y >= h) continue;
                memcpy(rgb + 3 * ((size_t)Y * (size_t)w + (size_t)X), c, 3);
            }
    }
    if (s->body.kind != SW_MPM_BODY_NONE)
        for (int Y = 0; Y < h; Y++)
            for (int X = 0; X < w; X++) {
                double nx, ny, x = (X + 0.5) / sc, y = (h - 1 - Y + 0.5) / sc;
                if (sw__body_sdf(&s->body, x, y, &nx, &ny) < 0) memset(rgb + 3 * ((size_t)Y * (size_t)w + (size_t)X), 90, 3);
            }
    unsigned char *png = NULL;
    size_t n = 0;
    int st = sw__png_encode(&png, &n, rgb, w, h);
    free(rgb);
    if (st) return st;
    sw_atomic_file a;
    st = sw_atomic_open(&a, path, "wb");
    if (!st) {
        fwrite(png, 1, n, a.f);
        st = sw_atomic_commit(&a, 1);
    }
    free(png);
    return st;
}
