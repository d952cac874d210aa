/* 2D plane-strain MLS-MPM for dry granular media (issue 7, docs/mpm.md).
 *
 * One step (Hu et al. 2018, "A moving least squares material point method"):
 *   P2G   scatter mass and affine momentum m v + (m C - dt V0 (4/dx^2) tau) (x_i - x_p)
 *         with quadratic B-spline weights (tau: Kirchhoff stress);
 *   grid  v = p/m + dt g, container walls and the rigid body (Coulomb);
 *   G2P   gather v and C = (4/dx^2) sum w v (x_i - x_p)^T, move particles,
 *         F <- (I + dt C) F, then the Drucker-Prager return mapping of Klar et
 *         al. 2016 on the Hencky strain, which also gives the next tau.
 * tau is kept per particle so that the SVD and logarithms run once a step.
 *
 * Data: structure of arrays (particles sorted by cell every sort_every steps
 * for locality); the grid is node-major (m, px, py) triples.  Under OpenMP
 * each thread scatters a contiguous run of (sorted) particles into its own
 * grid, remembering the node range it touched, and the grids are summed over
 * those ranges: no atomics, no races, deterministic for a fixed thread count. */
#include <math.h>
#include <omp.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "mpm/internal.h"

static int options_check(const sw_mpm_material *m, const sw_mpm_options *o, double W, double H, double *dt)
{
    if (!o) return sw__seterr(SW_ERR_INVALID, "mpm: options are NULL");
    int vst = sw__check_version(o->version, SW_MPM_OPTIONS_VERSION, "sw_mpm_options");
    if (vst) return vst;
    if (!(o->dx > 0) || !isfinite(o->dx)) return sw__seterr(SW_ERR_INVALID, "mpm: grid spacing dx = %g m must be > 0", o->dx);
    if (!(W > 0) || !(H > 0) || !isfinite(W) || !isfinite(H))
        return sw__seterr(SW_ERR_INVALID, "mpm: container %g x %g m must have positive size", W, H);
    double cells = (W / o->dx + 2 * PAD + 1) * (H / o->dx + 2 * PAD + 1);
    if (cells > 5e7) return sw__seterr(SW_ERR_INVALID, "mpm: %.3g grid nodes is too many (dx too small)", cells);
    if (W / o->dx < 2 || H / o->dx < 2) return sw__seterr(SW_ERR_INVALID, "mpm: the container must span at least 2 cells");
    if (o->ppc < 1 || o->ppc > 4) return sw__seterr(SW_ERR_INVALID, "mpm: ppc = %d is not in 1..4", o->ppc);
    if (!(o->cfl > 0) || !(o->cfl <= 1))
        return sw__seterr(SW_ERR_INVALID, "mpm: cfl = %g is not in (0, 1]: above 1 the explicit step is unstable", o->cfl);
    if (!(o->max_speed >= 0) || !isfinite(o->max_speed))
        return sw__seterr(SW_ERR_INVALID, "mpm: max_speed = %g must be >= 0", o->max_speed);
    if (!isfinite(o->gravity) || fabs(o->gravity) > 1e3) return sw__seterr(SW_ERR_INVALID, "mpm: gravity %g is not sane", o->gravity);
    if (!(o->wall_friction >= 0) || !(o->body_friction >= 0) || !isfinite(o->wall_friction) || !isfinite(o->body_friction))
        return sw__seterr(SW_ERR_INVALID, "mpm: friction coefficients must be finite and >= 0");
    if (!(o->damping >= 0) || !isfinite(o->damping)) return sw__seterr(SW_ERR_INVALID, "mpm: damping must be >= 0");
    if (o->threads < 0 || o->threads > 1024) return sw__seterr(SW_ERR_INVALID, "mpm: threads = %d is not in 0..1024", o->threads);
    if (o->sort_every < 0) return sw__seterr(SW_ERR_INVALID, "mpm: sort_every must be >= 0");
    /* velocity CFL also covers a free fall through the container */
    double vmax = o->max_speed + sqrt(2 * fabs(o->gravity) * H);
    double bound = sw_mpm_stable_dt(m, o->dx, 1.0, vmax);
    if (o->dt < 0 || !isfinite(o->dt)) return sw__seterr(SW_ERR_INVALID, "mpm: dt = %g s must be >= 0", o->dt);
    if (o->dt > bound)
        return sw__seterr(SW_ERR_INVALID,
                          "mpm: dt = %g s exceeds the stability bound %g s (dx / (elastic wave speed + %g m/s)); "
                          "lower dt, or raise dx, or soften Young's modulus", o->dt, bound, vmax);
    *dt = o->dt > 0 ? o->dt : o->cfl * bound;
    return SW_OK;
}

int sw_mpm_create(sw_mpm **out, const sw_mpm_material *m, const sw_mpm_options *o, double W, double H)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "mpm: out is NULL");
    *out = NULL;
    int st = sw__mpm_material_check(m);
    double dt = 0;
    if (!st) st = options_check(m, o, W, H, &dt);
    if (st) return st;
    sw_mpm *s = sw__calloc(1, sizeof *s);
    if (!s) return sw__seterr(SW_ERR_NOMEM, "mpm: out of memory");
    s->mat = *m;
    s->opt = *o;
    s->W = W;
    s->H = H;
    s->dx = o->dx;
    s->inv_dx = 1.0 / o->dx;
    s->nx = (int)ceil(W / o->dx - 1e-9) + 1 + 2 * PAD;
    s->ny = (int)ceil(H / o->dx - 1e-9) + 1 + 2 * PAD;
    s->ox = -PAD * o->dx;
    s->oy = -PAD * o->dx;
    s->dt = dt;
    double sp = o->dx / o->ppc;
    s->vol0 = sp * sp;
    s->mp = m->density * s->vol0;
    sw__mpm_lame(m, &s->mu, &s->la);
    s->alpha0 = sw__mpm_alpha(m, 0.0);
    s->nthreads = o->threads > 0 ? o->threads : omp_get_max_threads();
    if (s->nthreads < 1) s->nthreads = 1;
    size_t nn = (size_t)s->nx * (size_t)s->ny;
    s->grid = sw__calloc(3 * nn, sizeof *s->grid);
    s->tgrid = sw__calloc((size_t)s->nthreads, sizeof *s->tgrid);
    s->trange = sw__calloc(2 * (size_t)s->nthreads, sizeof *s->trange);
    if (!s->grid || !s->tgrid || !s->trange) goto oom;
    for (int t = 1; t < s->nthreads; t++)
        if (!(s->tgrid[t] = sw__calloc(3 * nn, sizeof **s->tgrid))) goto oom;
    s->tgrid[0] = s->grid;
    return *out = s, SW_OK;
oom:
    sw_mpm_free(s);
    return sw__seterr(SW_ERR_NOMEM, "mpm: out of memory for the grid");
}

void sw_mpm_free(sw_mpm *s)
{
    if (!s) return;
    for (int i = 0; i < NARR; i++) free(s->p[i]);
    if (s->tgrid)
        for (int t = 1; t < s->nthreads; t++) free(s->tgrid[t]);
    free(s->tgrid);
    free(s->trange);
    free(s->grid);
    free(s->sort_key);
    free(s->sort_count);
    free(s->scratch);
    free(s);
}

static int reserve(sw_mpm *s, size_t n)
{
    if (n <= s->cap) return SW_OK;
    size_t cap = s->cap ? s->cap : 1024;
    while (cap < n) cap *= 2;
    if (cap > ((size_t)1 << 27)) return sw__seterr(SW_ERR_LIMIT, "mpm: more than %zu particles", (size_t)1 << 27);
    for (int i = 0; i < NARR; i++) {
        double *q = sw__realloc(s->p[i], cap * sizeof *q);
        if (!q) return sw__seterr(SW_ERR_NOMEM, "mpm: out of memory for %zu particles", cap);
        s->p[i] = q;
    }
    s->cap = cap;
    return SW_OK;
}

int sw_mpm_clone(sw_mpm **out, const sw_mpm *s)
{
    if (!out || !s) return sw__seterr(SW_ERR_INVALID, "mpm: NULL argument to clone");
    int st = sw_mpm_create(out, &s->mat, &s->opt, s->W, s->H);
    if (st) return st;
    sw_mpm *c = *out;
    if ((st = reserve(c, s->n))) {
        sw_mpm_free(c);
        *out = NULL;
        return st;
    }
    for (int i = 0; i < NARR; i++)
        if (s->n) memcpy(c->p[i], s->p[i], s->n * sizeof(double));
    c->n = s->n;
    c->dt = s->dt;
    c->time = s->time;
    c->steps = s->steps;
    c->body = s->body;
    c->opt = s->opt;
    return SW_OK;
}

int sw_mpm_add_particle(sw_mpm *s, double x, double y, double vx, double vy, const double C[4], const double F[4])
{
    if (!s) return sw__seterr(SW_ERR_INVALID, "mpm: solver is NULL");
    if (!isfinite(x) || !isfinite(y) || !isfinite(vx) || !isfinite(vy))
        return sw__seterr(SW_ERR_INVALID, "mpm: particle position and velocity must be finite");
    if (x < s->ox + s->dx || y < s->oy + s->dx || x > s->ox + (s->nx - 2) * s->dx || y > s->oy + (s->ny - 2) * s->dx)
        return sw__seterr(SW_ERR_INVALID, "mpm: particle (%g, %g) m is outside the grid", x, y);
    int st = reserve(s, s->n + 1);
    if (st) return st;
    size_t i = s->n++;
    double **p = s->p;
    p[PX][i] = x, p[PY][i] = y, p[VX][i] = vx, p[VY][i] = vy;
    p[C00][i] = C ? C[0] : 0, p[C01][i] = C ? C[1] : 0, p[C10][i] = C ? C[2] : 0, p[C11][i] = C ? C[3] : 0;
    p[F00][i] = F ? F[0] : 1, p[F01][i] = F ? F[1] : 0, p[F10][i] = F ? F[2] : 0, p[F11][i] = F ? F[3] : 1;
    p[PQ][i] = 0;
    p[PV][i] = 0;
    /* the stress of the given F, through the same map the step uses */
    sw__mpm_stress(s, i);
    return SW_OK;
}

int sw_mpm_add_box(sw_mpm *s, double x0, double y0, double x1, double y1, double vx, double vy)
{
    if (!s) return sw__seterr(SW_ERR_INVALID, "mpm: solver is NULL");
    if (!(x1 > x0) || !(y1 > y0)) return sw__seterr(SW_ERR_INVALID, "mpm: empty box [%g,%g] x [%g,%g]", x0, x1, y0, y1);
    double sp = s->dx / s->opt.ppc;
    long nx = lround((x1 - x0) / sp), ny = lround((y1 - y0) / sp);
    if (nx < 1) nx = 1;
    if (ny < 1) ny = 1;
    if ((double)nx * (double)ny > 1e8) return sw__seterr(SW_ERR_LIMIT, "mpm: box of %ld x %ld particles is too large", nx, ny);
    int st = reserve(s, s->n + (size_t)(nx * ny));
    if (st) return st;
    double ex = (x1 - x0) / (double)nx, ey = (y1 - y0) / (double)ny;
    for (long j = 0; j < ny; j++)
        for (long i = 0; i < nx; i++) {
            double x = x0 + (i + 0.5) * ex, y = y0 + (j + 0.5) * ey, nxv, nyv;
            if (s->body.kind != SW_MPM_BODY_NONE && sw__body_sdf(&s->body, x, y, &nxv, &nyv) < 0) continue;
            if ((st = sw_mpm_add_particle(s, x, y, vx, vy, NULL, NULL))) return st;
        }
    return SW_OK;
}

int sw_mpm_set_body(sw_mpm *s, sw_mpm_body_kind kind, double cx, double cy, double a, double b)
{
    if (!s) return sw__seterr(SW_ERR_INVALID, "mpm: solver is NULL");
    if (kind != SW_MPM_BODY_NONE && kind != SW_MPM_BODY_CYLINDER && kind != SW_MPM_BODY_PLATE)
        return sw__seterr(SW_ERR_INVALID, "mpm: unknown body kind %d", (int)kind);
    if (kind != SW_MPM_BODY_NONE && (!(a > 0) || !isfinite(a) || (kind == SW_MPM_BODY_PLATE && (!(b > 0) || !isfinite(b)))))
        return sw__seterr(SW_ERR_INVALID, "mpm: body size must be > 0");
    if (!isfinite(cx) || !isfinite(cy)) return sw__seterr(SW_ERR_INVALID, "mpm: body centre must be finite");
    s->body.kind = kind;
    s->body.cx = cx, s->body.cy = cy, s->body.a = a, s->body.b = b;
    s->body.vx = s->body.vy = 0;
    s->body.fx = s->body.fy = 0;
    return SW_OK;
}

void sw_mpm_set_body_velocity(sw_mpm *s, double vx, double vy)
{
    if (s) s->body.vx = vx, s->body.vy = vy;
}
void sw_mpm_body_position(const sw_mpm *s, double *cx, double *cy)
{
    if (cx) *cx = s ? s->body.cx : NAN;
    if (cy) *cy = s ? s->body.cy : NAN;
}
void sw_mpm_body_force(const sw_mpm *s, double f[2])
{
    f[0] = s ? s->body.fx : NAN;
    f[1] = s ? s->body.fy : NAN;
}
void sw_mpm_set_damping(sw_mpm *s, double d)
{
    if (s && d >= 0 && isfinite(d)) s->opt.damping = d;
}
void sw_mpm_set_gravity(sw_mpm *s, double g)
{
    if (s && isfinite(g)) s->opt.gravity = g;
}
double sw_mpm_dt(const sw_mpm *s) { return s ? s->dt : NAN; }
double sw_mpm_time(const sw_mpm *s) { return s ? s->time : NAN; }
double sw_mpm_dx(const sw_mpm *s) { return s ? s->dx : NAN; }
size_t sw_mpm_particle_count(const sw_mpm *s) { return s ? s->n : 0; }
double sw_mpm_particle_mass(const sw_mpm *s) { return s ? s->mp : NAN; }
int sw_mpm_threads(const sw_mpm *s) { return s ? s->nthreads : 0; }

void sw_mpm_particle(const sw_mpm *s, size_t i, double x[2], double v[2], double sig[3], double *q)
{
    double *const *p = s->p;
    if (x) x[0] = p[PX][i], x[1] = p[PY][i];
    if (v) v[0] = p[VX][i], v[1] = p[VY][i];
    if (sig) {
        /* Cauchy = Kirchhoff / J */
        double J = p[F00][i] * p[F11][i] - p[F01][i] * p[F10][i];
        sig[0] = p[T00][i] / J, sig[1] = p[T01][i] / J, sig[2] = p[T11][i] / J;
    }
    if (q) *q = p[PQ][i];
}

void sw_mpm_momentum(const sw_mpm *s, double P[2], double *L)
{
    double px = 0, py = 0, l = 0;
    /* APIC angular momentum: x x (m v) plus the affine part m (C^T : eps)
     * D with D = dx^2/4 I for quadratic B-splines (Jiang et al. 2015). */
    double D = 0.25 * s->dx * s->dx;
    for (size_t i = 0; i < s->n; i++) {
        double vx = s->p[VX][i], vy = s->p[VY][i];
        px += vx, py += vy;
        l += s->p[PX][i] * vy - s->p[PY][i] * vx + D * (s->p[C10][i] - s->p[C01][i]);
    }
    P[0] = px * s->mp, P[1] = py * s->mp;
    if (L) *L = l * s->mp;
}

double sw_mpm_kinetic_energy(const sw_mpm *s, double *vmax)
{
    double e = 0, m2 = 0;
    for (size_t i = 0; i < s->n; i++) {
        double v2 = s->p[VX][i] * s->p[VX][i] + s->p[VY][i] * s->p[VY][i];
        e += v2;
        if (v2 > m2) m2 = v2;
    }
    if (vmax) *vmax = sqrt(m2);
    return 0.5 * s->mp * e;
}

double sw_mpm_surface_height(const sw_mpm *s, double x0, double x1)
{
    double sp = s->dx / s->opt.ppc;
    if (!(x1 > x0)) return NAN;
    int nb = (int)ceil((x1 - x0) / sp);
    if (nb < 1) nb = 1;
    if (nb > 100000) return NAN;
    double *top = sw__malloc((size_t)nb * sizeof *top);
    if (!top) return NAN;
    for (int b = 0; b < nb; b++) top[b] = -INFINITY;
    double bw = (x1 - x0) / nb;
    for (size_t i = 0; i < s->n; i++) {
        double x = s->p[PX][i];
        if (x < x0 || x >= x1) continue;
        int b = (int)((x - x0) / bw);
        if (b >= nb) b = nb - 1;
        if (s->p[PY][i] > top[b]) top[b] = s->p[PY][i];
    }
    double sum = 0;
    int cnt = 0;
    for (int b = 0; b < nb; b++)
        if (isfinite(top[b])) sum += top[b] + 0.5 * sp, cnt++;
    free(top);
    return cnt ? sum / cnt : NAN;
}
