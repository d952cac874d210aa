/* The MPM time step: P2G, grid update, G2P ending in the material's return
 * mapping (src/mpm/material.c; see src/mpm/mpm.c for the overview,
 * docs/mpm.md for the choices). */
#include <limits.h>
#include <math.h>
#include <omp.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "mpm/internal.h"

/* Quadratic B-spline weights of the 3 nodes from base; f = x/dx - base in [0.5, 1.5). */
static inline void bspline(double f, double w[3])
{
    double a = 1.5 - f, b = f - 1.0, c = f - 0.5;
    w[0] = 0.5 * a * a;
    w[1] = 0.75 - b * b;
    w[2] = 0.5 * c * c;
}

/* ---- P2G ------------------------------------------------------------------- */

static void p2g_range(const sw_mpm *s, double *g, size_t i0, size_t i1, long *lo, long *hi)
{
    const double inv = s->inv_dx, dx = s->dx, mp = s->mp, ox = s->ox, oy = s->oy;
    const double kst = -s->dt * s->vol0 * 4.0 * inv * inv;
    const int nx = s->nx;
    double *const *p = s->p;
    long nlo = LONG_MAX, nhi = -1;
    for (size_t i = i0; i < i1; i++) {
        double xg = (p[PX][i] - ox) * inv, yg = (p[PY][i] - oy) * inv;
        int bi = (int)(xg - 0.5), bj = (int)(yg - 0.5);
        double fx = xg - bi, fy = yg - bj, wx[3], wy[3];
        bspline(fx, wx);
        bspline(fy, wy);
        double t01 = kst * p[T01][i];
        double a00 = kst * p[T00][i] + mp * p[C00][i], a01 = t01 + mp * p[C01][i];
        double a10 = t01 + mp * p[C10][i], a11 = kst * p[T11][i] + mp * p[C11][i];
        /* momentum at node offset (a, b): q0 + A (a dx, b dx) */
        double qx = mp * p[VX][i] - (a00 * fx + a01 * fy) * dx, qy = mp * p[VY][i] - (a10 * fx + a11 * fy) * dx;
        a00 *= dx, a01 *= dx, a10 *= dx, a11 *= dx;
        long base = (long)bj * nx + bi;
        for (int b = 0; b < 3; b++) {
            double *gn = g + 3 * (base + (long)b * nx);
            double qbx = qx + a01 * b, qby = qy + a11 * b;
            for (int a = 0; a < 3; a++) {
                double w = wx[a] * wy[b];
                gn[3 * a] += w * mp;
                gn[3 * a + 1] += w * (qbx + a00 * a);
                gn[3 * a + 2] += w * (qby + a10 * a);
            }
        }
        if (base < nlo) nlo = base;
        if (base + 2L * nx + 2 > nhi) nhi = base + 2L * nx + 2;
    }
    *lo = nlo, *hi = nhi;
}

static void p2g(sw_mpm *s)
{
    size_t nn = (size_t)s->nx * (size_t)s->ny;
    int T = s->nthreads;
    memset(s->grid, 0, 3 * nn * sizeof *s->grid);
    if (T == 1 || s->n < 2048) {
        long lo, hi;
        p2g_range(s, s->grid, 0, s->n, &lo, &hi);
        return;
    }
#pragma omp parallel num_threads(T)
    {
        int t = omp_get_thread_num(), nt = omp_get_num_threads();
        size_t i0 = s->n * (size_t)t / (size_t)nt, i1 = s->n * (size_t)(t + 1) / (size_t)nt;
        double *g = s->tgrid[t];
        long *r = s->trange + 2 * t;
        /* thread 0 scatters into the (cleared) main grid; the others clear
         * only what they touched last time */
        if (t > 0 && r[1] >= r[0]) memset(g + 3 * r[0], 0, 3 * (size_t)(r[1] - r[0] + 1) * sizeof *g);
        p2g_range(s, g, i0, i1, &r[0], &r[1]);
        if (i1 <= i0) r[0] = 1, r[1] = 0;
#pragma omp barrier
        for (int u = 1; u < nt; u++) {
            long lo = s->trange[2 * u], hi = s->trange[2 * u + 1];
            const double *gu = s->tgrid[u];
#pragma omp for schedule(static)
            for (long k = 3 * lo; k < 3 * (hi + 1); k++) s->grid[k] += gu[k];
        }
    }
}

/* ---- grid update ------------------------------------------------------------ */

/* Coulomb friction on a velocity whose normal part (vn < 0 into the
 * obstacle) is removed: shrink the tangential part by mu |vn|. */
static inline void coulomb(double *tx, double *ty, double vn, double mu)
{
    double t = sqrt(*tx * *tx + *ty * *ty);
    if (t <= -mu * vn) *tx = *ty = 0;
    else {
        double f = 1 + mu * vn / t;
        *tx *= f, *ty *= f;
    }
}

static inline void wall(double *vx, double *vy, double nx, double ny, double mu)
{
    double vn = *vx * nx + *vy * ny;
    if (vn >= 0) return;
    double tx = *vx - vn * nx, ty = *vy - vn * ny;
    coulomb(&tx, &ty, vn, mu);
    *vx = tx, *vy = ty;
}

static void grid_update(sw_mpm *s)
{
    const int nx = s->nx, ny = s->ny, walls = s->opt.walls;
    const double dt = s->dt, g = s->opt.gravity, damp = 1.0 / (1.0 + dt * s->opt.damping);
    const double muw = s->opt.wall_friction, mub = s->opt.body_friction, eps = 1e-9 * s->dx;
    const sw_mpm_body b = s->body;
    double fx = 0, fy = 0;
    double *gr = s->grid;
#pragma omp parallel for num_threads(s->nthreads) reduction(+ : fx, fy) schedule(static) if (s->n >= 2048)
    for (int j = 0; j < ny; j++) {
        double y = s->oy + j * s->dx;
        for (int i = 0; i < nx; i++) {
            double *n = gr + 3 * ((long)j * nx + i), m = n[0];
            if (m <= 0) {
                n[1] = n[2] = 0;
                continue;
            }
            double x = s->ox + i * s->dx;
            double vx = n[1] / m * damp, vy = (n[2] / m - dt * g) * damp;
            if (b.kind != SW_MPM_BODY_NONE) {
                double bnx, bny;
                if (sw__body_sdf(&b, x, y, &bnx, &bny) < 0) {
                    double rx = vx - b.vx, ry = vy - b.vy, vn = rx * bnx + ry * bny;
                    if (vn < 0) {
                        double tx = rx - vn * bnx, ty = ry - vn * bny;
                        coulomb(&tx, &ty, vn, mub);
                        double nvx = b.vx + tx, nvy = b.vy + ty;
                        fx -= m * (nvx - vx) / dt;
                        fy -= m * (nvy - vy) / dt;
                        vx = nvx, vy = nvy;
                    }
                }
            }
            if ((walls & SW_MPM_WALL_LEFT) && x <= eps) wall(&vx, &vy, 1, 0, muw);
            if ((walls & SW_MPM_WALL_RIGHT) && x >= s->W - eps) wall(&vx, &vy, -1, 0, muw);
            if ((walls & SW_MPM_WALL_BOTTOM) && y <= eps) wall(&vx, &vy, 0, 1, muw);
            n[1] = vx, n[2] = vy;
        }
    }
    s->body.fx = fx, s->body.fy = fy;
}

/* ---- G2P --------------------------------------------------------------------- */

static int g2p(sw_mpm *s)
{
    const double inv = s->inv_dx, dx = s->dx, dt = s->dt, ox = s->ox, oy = s->oy;
    const double c4 = 4.0 * inv * inv;
    const int nx = s->nx;
    const double xlo = ox + 0.5 * dx + 1e-9 * dx, xhi = ox + (s->nx - 1.5) * dx - 1e-9 * dx;
    const double ylo = oy + 0.5 * dx + 1e-9 * dx, yhi = oy + (s->ny - 1.5) * dx - 1e-9 * dx;
    const double *gr = s->grid;
    double *const *p = s->p;
    long bad = -1;
    const long n = (long)s->n;
#pragma omp parallel for num_threads(s->nthreads) schedule(static) reduction(max : bad) if (n >= 2048)
    for (long i = 0; i < n; i++) {
        double xg = (p[PX][i] - ox) * inv, yg = (p[PY][i] - oy) * inv;
        int bi = (int)(xg - 0.5), bj = (int)(yg - 0.5);
        double fx = xg - bi, fy = yg - bj, wx[3], wy[3];
        bspline(fx, wx);
        bspline(fy, wy);
        double vx = 0, vy = 0, b00 = 0, b01 = 0, b10 = 0, b11 = 0;
        const double *base = gr + 3 * ((long)bj * nx + bi);
        for (int b = 0; b < 3; b++) {
            const double *gn = base + 3L * b * nx;
            double dpy = b - fy;
            for (int a = 0; a < 3; a++) {
                double w = wx[a] * wy[b], gvx = gn[3 * a + 1] * w, gvy = gn[3 * a + 2] * w, dpx = a - fx;
                vx += gvx, vy += gvy;
                b00 += gvx * dpx, b01 += gvx * dpy, b10 += gvy * dpx, b11 += gvy * dpy;
            }
        }
        /* dpos was in cells: C = 4/dx^2 sum w v (dpos dx)^T */
        double c00 = b00 * c4 * dx, c01 = b01 * c4 * dx, c10 = b10 * c4 * dx, c11 = b11 * c4 * dx;
        double x = p[PX][i] + dt * vx, y = p[PY][i] + dt * vy;
        if (!(x >= xlo && x <= xhi && y >= ylo && y <= yhi)) {
            if (i > bad) bad = i;
            x = fmin(fmax(x, xlo), xhi);
            y = fmin(fmax(y, ylo), yhi);
            if (!isfinite(x)) x = xlo;
            if (!isfinite(y)) y = ylo;
        }
        p[PX][i] = x, p[PY][i] = y, p[VX][i] = vx, p[VY][i] = vy;
        p[C00][i] = c00, p[C01][i] = c01, p[C10][i] = c10, p[C11][i] = c11;
        /* F <- (I + dt C) F */
        double f00 = p[F00][i], f01 = p[F01][i], f10 = p[F10][i], f11 = p[F11][i];
        double g00 = f00 + dt * (c00 * f00 + c01 * f10), g01 = f01 + dt * (c00 * f01 + c01 * f11);
        double g10 = f10 + dt * (c10 * f00 + c11 * f10), g11 = f11 + dt * (c10 * f01 + c11 * f11);
        sw__mpm_return_map(s, (size_t)i, g00, g01, g10, g11);
        if (!isfinite(p[F00][i] + p[F01][i] + p[F10][i] + p[F11][i] + vx + vy) && i > bad) bad = i;
    }
    if (bad >= 0) {
        size_t i = (size_t)bad;
        return sw__seterr(SW_ERR_INTERNAL,
                          "mpm: the simulation became unstable at t = %.6g s (step %ld): particle %zu at (%.4g, %.4g) m, "
                          "velocity (%.3g, %.3g) m/s, left the grid or became non-finite; lower cfl or dt",
                          s->time, s->steps, i, p[PX][i], p[PY][i], p[VX][i], p[VY][i]);
    }
    return SW_OK;
}

/* ---- sort by cell (counting sort) ---------------------------------------------- */

static int sort_particles(sw_mpm *s)
{
    size_t n = s->n, nn = (size_t)s->nx * (size_t)s->ny;
    if (n < 2) return SW_OK;
    if (s->sort_cap < s->cap) {
        free(s->sort_key);
        free(s->scratch);
        s->sort_key = sw__malloc(s->cap * sizeof *s->sort_key);
        s->scratch = sw__malloc(s->cap * sizeof *s->scratch);
        if (!s->sort_key || !s->scratch) {
            free(s->sort_key), free(s->scratch);
            s->sort_key = NULL, s->scratch = NULL, s->sort_cap = 0;
            return sw__seterr(SW_ERR_NOMEM, "mpm: out of memory for the sort");
        }
        s->sort_cap = s->cap;
    }
    if (s->count_cap < nn + 1) {
        free(s->sort_count);
        if (!(s->sort_count = sw__malloc((nn + 1) * sizeof *s->sort_count))) {
            s->count_cap = 0;
            return sw__seterr(SW_ERR_NOMEM, "mpm: out of memory for the sort");
        }
        s->count_cap = nn + 1;
    }
    size_t *cnt = s->sort_count;
    memset(cnt, 0, (nn + 1) * sizeof *cnt);
    for (size_t i = 0; i < n; i++) {
        int bi = (int)((s->p[PX][i] - s->ox) * s->inv_dx - 0.5), bj = (int)((s->p[PY][i] - s->oy) * s->inv_dx - 0.5);
        unsigned k = (unsigned)((long)bj * s->nx + bi);
        s->sort_key[i] = k;
        cnt[k + 1]++;
    }
    for (size_t k = 0; k < nn; k++) cnt[k + 1] += cnt[k];
    /* sort_key becomes the destination of each particle */
    for (size_t i = 0; i < n; i++) s->sort_key[i] = (unsigned)cnt[s->sort_key[i]]++;
    for (int a = 0; a < NARR; a++) {
        double *src = s->p[a], *dst = s->scratch;
        for (size_t i = 0; i < n; i++) dst[s->sort_key[i]] = src[i];
        s->p[a] = dst;
        s->scratch = src;
    }
    return SW_OK;
}

int sw_mpm_step(sw_mpm *s, long nsteps)
{
    if (!s) return sw__seterr(SW_ERR_INVALID, "mpm: solver is NULL");
    for (long k = 0; k < nsteps; k++) {
        if (s->opt.sort_every > 0 && s->steps % s->opt.sort_every == 0) {
            int st = sort_particles(s);
            if (st) return st;
        }
        p2g(s);
        grid_update(s);
        int st = g2p(s);
        if (st) return st;
        /* the body moves with its prescribed velocity */
        s->body.cx += s->dt * s->body.vx;
        s->body.cy += s->dt * s->body.vy;
        s->time += s->dt;
        s->steps++;
    }
    return SW_OK;
}
