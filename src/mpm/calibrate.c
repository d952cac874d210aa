/* Terrain calibration with the MPM solver (issue 7, docs/mpm.md): settle a
 * bed, drag a cylinder of the shell's diameter through it at several
 * speeds, measure the free surface in front of and behind it once steady,
 * and fit dh = k v^2 / g (SPEC §3) by least squares. */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <omp.h>
#include <stdatomic.h>
#include <stdio.h>
#include <string.h>
#include <time.h>

#include "base/internal.h"
#include "mpm/internal.h"

int sw_dh_fit(const double *v, const double *dh, int n, double g, sw_cal_fit fit, double *k, double *a, double *rms)
{
    if (!v || !dh || !k || !a || !rms) return sw__seterr(SW_ERR_INVALID, "dh fit: NULL argument");
    if (!(g > 0)) return sw__seterr(SW_ERR_INVALID, "dh fit: gravity must be > 0");
    int need = fit == SW_CAL_FIT_INTERCEPT ? 2 : 1;
    if (n < need) return sw__seterr(SW_ERR_INVALID, "dh fit: %d speed(s) cannot fit %d parameter(s)", n, need);
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (int i = 0; i < n; i++) {
        if (!isfinite(v[i]) || !isfinite(dh[i])) return sw__seterr(SW_ERR_INVALID, "dh fit: point %d is not finite", i);
        double x = v[i] * v[i] / g;
        sx += x, sy += dh[i], sxx += x * x, sxy += x * dh[i];
    }
    if (fit == SW_CAL_FIT_ORIGIN) {
        if (!(sxx > 0)) return sw__seterr(SW_ERR_INVALID, "dh fit: all speeds are zero");
        *k = sxy / sxx;
        *a = 0;
    } else {
        double det = n * sxx - sx * sx;
        if (!(det > 1e-12 * n * sxx)) return sw__seterr(SW_ERR_INVALID, "dh fit: the speeds must differ to fit an intercept");
        *k = (n * sxy - sx * sy) / det;
        *a = (sy - *k * sx) / n;
    }
    double r2 = 0;
    for (int i = 0; i < n; i++) {
        double r = dh[i] - (*a + *k * v[i] * v[i] / g);
        r2 += r * r;
    }
    *rms = sqrt(r2 / n);
    return SW_OK;
}

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Shared by the drags, which run in parallel (one thread each). */
typedef struct cal_run {
    const sw_cal_options *o;
    double D, R, depth, dx, W, Hb, H, x0, L;
    long total_steps;
    atomic_long done_steps;
    atomic_int cancel;
} cal_run;

/* One simulation's own state: snapshots and the thread that reports. */
typedef struct cal_job {
    int snap_index;
    double next_snap;
    int reporter; /* 1: this job calls the progress callback */
} cal_job;

static int check_options(const sw_cal_options *o)
{
    if (!o) return sw__seterr(SW_ERR_INVALID, "calibrate: options are NULL");
    int vst = sw__check_version(o->version, SW_CAL_OPTIONS_VERSION, "sw_cal_options");
    if (!vst) vst = sw__check_version(o->mpm.version, SW_MPM_OPTIONS_VERSION, "sw_mpm_options");
    if (vst) return vst;
    if (!(o->diameter >= 5e-3 && o->diameter <= 0.5))
        return sw__seterr(SW_ERR_INVALID, "calibrate: diameter %g mm is not in [5, 500]", o->diameter * 1e3);
    if (o->n_speeds < 1 || o->n_speeds > SW_CAL_MAX_SPEEDS)
        return sw__seterr(SW_ERR_INVALID, "calibrate: give 1 to %d speeds", SW_CAL_MAX_SPEEDS);
    for (int i = 0; i < o->n_speeds; i++)
        if (!(o->speeds[i] > 0 && o->speeds[i] <= 5))
            return sw__seterr(SW_ERR_INVALID, "calibrate: speed %g m/s is not in (0, 5]", o->speeds[i]);
    if (o->cells_per_diameter < 4 || o->cells_per_diameter > 64)
        return sw__seterr(SW_ERR_INVALID, "calibrate: resolution %d cells per diameter is not in 4..64",
                          o->cells_per_diameter);
    if (!(o->drag_diameters >= 0.5 && o->drag_diameters <= 20))
        return sw__seterr(SW_ERR_INVALID, "calibrate: drag distance %g diameters is not in [0.5, 20]", o->drag_diameters);
    if (!(o->settle_time >= 0 && o->settle_time <= 10))
        return sw__seterr(SW_ERR_INVALID, "calibrate: settle time %g s is not in [0, 10]", o->settle_time);
    if (!(o->depth < 0 || (o->depth <= 2 * o->diameter && o->depth >= -1e-12)))
        return sw__seterr(SW_ERR_INVALID, "calibrate: axis depth %g mm is not in [0, 2 diameters]", o->depth * 1e3);
    if (o->fit != SW_CAL_FIT_ORIGIN && o->fit != SW_CAL_FIT_INTERCEPT)
        return sw__seterr(SW_ERR_INVALID, "calibrate: unknown fit %d", (int)o->fit);
    if (o->fit == SW_CAL_FIT_INTERCEPT && o->n_speeds < 2)
        return sw__seterr(SW_ERR_INVALID, "calibrate: the intercept fit needs at least 2 speeds");
    if (o->snapshot_dir && !(o->snapshot_every > 0))
        return sw__seterr(SW_ERR_INVALID, "calibrate: snapshot interval must be > 0 s");
    return SW_OK;
}

static int snapshot(const cal_run *r, cal_job *j, sw_mpm *s, const char *tag)
{
    const sw_cal_options *o = r->o;
    if (!o->snapshot_dir || sw_mpm_time(s) + 1e-12 < j->next_snap) return SW_OK;
    j->next_snap += o->snapshot_every;
    char path[4200];
    int n = snprintf(path, sizeof path, "%s/%s_%04d.%s", o->snapshot_dir, tag, j->snap_index++, o->snapshot_png ? "png" : "csv");
    if (n < 0 || (size_t)n >= sizeof path) return sw__seterr(SW_ERR_WRITE, "snapshot folder name too long");
    return o->snapshot_png ? sw_mpm_write_png(s, path, 800) : sw_mpm_write_csv(s, path);
}

static int report(cal_run *r, const cal_job *j, sw_mpm *s, const char *stage, int idx, double v, double t0, double dh)
{
    if (r->o->progress && j->reporter) {
        double f = (double)atomic_load(&r->done_steps) / (double)r->total_steps;
        sw_cal_progress p = {stage, idx, v, f < 1 ? f : 1, sw_mpm_time(s) - t0, dh};
        if (r->o->progress(&p, r->o->payload)) atomic_store(&r->cancel, 1);
    }
    if (atomic_load(&r->cancel)) return sw__seterr(SW_ERR_INTERNAL, "calibration cancelled");
    return SW_OK;
}

/* Run n steps in chunks, with snapshots and progress between them. */
static int advance(cal_run *r, cal_job *j, sw_mpm *s, long n, const char *stage, const char *tag, int idx, double v,
                   double t0, double dh)
{
    const long chunk = 200;
    while (n > 0) {
        long k = n < chunk ? n : chunk;
        int st = sw_mpm_step(s, k);
        if (st) return st;
        n -= k;
        atomic_fetch_add(&r->done_steps, k);
        if ((st = snapshot(r, j, s, tag)) || (st = report(r, j, s, stage, idx, v, t0, dh))) return st;
    }
    return SW_OK;
}

static int settle(cal_run *r, sw_mpm **out, const sw_mpm_material *m)
{
    sw_mpm_options mo = r->o->mpm;
    mo.dx = r->dx;
    mo.max_speed = 0;
    for (int i = 0; i < r->o->n_speeds; i++) mo.max_speed = fmax(mo.max_speed, r->o->speeds[i]);
    mo.damping = 0;
    /* one thread per simulation: the drags run in parallel instead, which
     * needs no barriers (OpenMP barriers every step cost more than the step
     * on a loaded machine) */
    mo.threads = 1;
    int st = sw_mpm_create(out, m, &mo, r->W, r->H);
    if (st) return st;
    sw_mpm *s = *out;
    if ((st = sw_mpm_set_body(s, SW_MPM_BODY_CYLINDER, r->x0, r->Hb - r->depth, r->R, 0))) return st;
    if ((st = sw_mpm_add_box(s, 0, 0, r->W, r->Hb, 0, 0))) return st;
    /* damping only while settling, near-critical for the bed's first
     * mode (omega = pi c_p / 2 H); the static end state does not depend on it */
    double cp = r->dx / sw_mpm_stable_dt(m, r->dx, 1.0, 0.0);
    sw_mpm_set_damping(s, SW_PI * cp / (2 * r->Hb));
    long n = (long)ceil(r->o->settle_time / sw_mpm_dt(s));
    cal_job j = {0, 0.0, 1};
    st = advance(r, &j, s, n, "settle", "settle", -1, 0, 0, NAN);
    sw_mpm_set_damping(s, 0.0);
    return st;
}

/* Mean front and back heights over the last 40 % of the drag. */
static int drag(cal_run *r, const sw_mpm *bed, int idx, double h0, int reporter, sw_calibration *c)
{
    double v = r->o->speeds[idx];
    sw_mpm *s = NULL;
    int st = sw_mpm_clone(&s, bed);
    if (st) return st;
    sw_mpm_set_body_velocity(s, v, 0);
    double dt = sw_mpm_dt(s), t0 = sw_mpm_time(s);
    long n = (long)ceil(r->L / (v * dt));
    /* sample about every tenth of a diameter travelled */
    long every = (long)ceil(0.1 * r->D / (v * dt));
    if (every < 1) every = 1;
    long start = (long)(0.6 * (double)n);
    double sdh = 0, sdh2 = 0, sf = 0, sb = 0, fx = 0, fy = 0, last = NAN;
    int cnt = 0;
    char tag[48];
    snprintf(tag, sizeof tag, "v%.3f", v);
    cal_job j = {0, t0, reporter};
    for (long done = 0; done < n && !st;) {
        long k = n - done < every ? n - done : every;
        st = advance(r, &j, s, k, "drag", tag, idx, v, t0, last);
        done += k;
        if (st) break;
        double cx, cy, f[2];
        sw_mpm_body_position(s, &cx, &cy);
        double hf = sw_mpm_surface_height(s, cx + r->R, cx + 2 * r->R) - h0;
        double hb = sw_mpm_surface_height(s, cx - 2 * r->R, cx - r->R) - h0;
        last = hf - hb;
        if (done < start || !isfinite(last)) continue;
        sw_mpm_body_force(s, f);
        sdh += last, sdh2 += last * last, sf += hf, sb += hb, fx += f[0], fy += f[1];
        cnt++;
    }
    sw_mpm_free(s);
    if (st) return st;
    if (cnt < 1) return sw__seterr(SW_ERR_INTERNAL, "calibrate: no surface sample at %g m/s", v);
    double m = sdh / cnt;
    c->speed[idx] = v;
    c->dh[idx] = m;
    c->dh_sd[idx] = sqrt(fmax(0.0, sdh2 / cnt - m * m));
    c->h_front[idx] = sf / cnt;
    c->h_back[idx] = sb / cnt;
    /* the drag resists the motion: report it positive */
    c->drag[idx] = -fx / cnt;
    c->lift[idx] = fy / cnt;
    return SW_OK;
}

/* The drags in parallel, slowest first (dynamic schedule: the longest runs
 * start at once).  Error messages are thread-local: the first failure's is
 * carried back to the calling thread. */
static int drag_all(cal_run *r, const sw_mpm *bed, double h0, sw_calibration *c)
{
    const sw_cal_options *o = r->o;
    int order[SW_CAL_MAX_SPEEDS], n = o->n_speeds;
    for (int i = 0; i < n; i++) order[i] = i;
    for (int i = 1; i < n; i++)
        for (int k = i; k > 0 && o->speeds[order[k]] < o->speeds[order[k - 1]]; k--) {
            int t = order[k];
            order[k] = order[k - 1], order[k - 1] = t;
        }
    int T = o->mpm.threads > 0 ? o->mpm.threads : omp_get_max_threads();
    if (T > n) T = n;
    if (T < 1) T = 1;
    int first_st = SW_OK;
    char msg[512] = "";
#pragma omp parallel for schedule(dynamic, 1) num_threads(T)
    for (int k = 0; k < n; k++) {
        /* the thread that runs the slowest drag reports progress */
        int st = drag(r, bed, order[k], h0, k == 0, c);
        if (st) {
            atomic_store(&r->cancel, 1);
#pragma omp critical(sw_calibrate_error)
            if (first_st == SW_OK || !strcmp(msg, "calibration cancelled")) {
                first_st = st;
                snprintf(msg, sizeof msg, "%s", sw_errmsg());
            }
        }
    }
    return first_st ? sw__seterr(first_st, "%s", msg) : SW_OK;
}

static void geometry(cal_run *r, const sw_cal_options *o)
{
    r->o = o;
    r->D = o->diameter;
    r->R = 0.5 * r->D;
    r->depth = o->depth < 0 ? r->R : o->depth;
    r->dx = r->D / o->cells_per_diameter;
    /* one diameter of sand under the cylinder, one of air over the bed;
     * 1.5 D behind the start, 2 D ahead of the end */
    r->Hb = r->depth + r->R + r->D;
    r->H = r->Hb + r->D;
    r->x0 = 1.5 * r->D;
    r->L = o->drag_diameters * r->D;
    r->W = r->x0 + r->L + 2 * r->D;
}

int sw_terrain_calibrate(sw_calibration *out, const sw_terrain *t, const sw_cal_options *o)
{
    if (!out || !t) return sw__seterr(SW_ERR_INVALID, "calibrate: NULL argument");
    memset(out, 0, sizeof *out);
    int st = check_options(o);
    if (!st) st = sw_terrain_validate(t);
    if (st) return st;
    double t_start = now();
    cal_run r;
    memset(&r, 0, sizeof r);
    atomic_init(&r.done_steps, 0);
    atomic_init(&r.cancel, 0);
    geometry(&r, o);
    sw_mpm_material m;
    sw_mpm_material_from_terrain(&m, t, o->youngs_modulus);
    if (o->snapshot_dir && (st = sw__mkdir_p(o->snapshot_dir))) return st;
    /* total work, for the progress fraction */
    double vmax = 0;
    for (int i = 0; i < o->n_speeds; i++) vmax = fmax(vmax, o->speeds[i]);
    double dt = o->mpm.dt > 0 ? o->mpm.dt
                              : sw_mpm_stable_dt(&m, r.dx, o->mpm.cfl, vmax + sqrt(2 * fabs(o->mpm.gravity) * r.H));
    if (!isfinite(dt) || !(dt > 0)) return sw__seterr(SW_ERR_INVALID, "calibrate: no stable time step for this material");
    r.total_steps = (long)ceil(o->settle_time / dt);
    for (int i = 0; i < o->n_speeds; i++) r.total_steps += (long)ceil(r.L / (o->speeds[i] * dt));
    sw_mpm *bed = NULL;
    st = settle(&r, &bed, &m);
    if (st) goto done;
    double h0 = sw_mpm_surface_height(bed, r.W - 1.5 * r.D, r.W - 0.5 * r.D);
    st = drag_all(&r, bed, h0, out);
    if (st) goto done;
    out->n = o->n_speeds;
    double a;
    st = sw_dh_fit(out->speed, out->dh, out->n, o->mpm.gravity, SW_CAL_FIT_ORIGIN, &out->k_origin, &a,
                   &out->residual_origin);
    if (!st && out->n >= 2)
        st = sw_dh_fit(out->speed, out->dh, out->n, o->mpm.gravity, SW_CAL_FIT_INTERCEPT, &out->k_slope,
                       &out->intercept, &out->residual_slope);
    else out->k_slope = out->intercept = out->residual_slope = NAN;
    if (st) goto done;
    /* lambda from the drag's speed dependence: the fit in x = v^2 (g = 1) */
    out->lambda = out->drag0 = out->lambda_residual = NAN;
    double A = fmin(fmax(r.depth + r.R, 0.0), r.D);
    if (out->n >= 2 && A > 0 && m.density > 0) {
        double slope;
        if (sw_dh_fit(out->speed, out->drag, out->n, 1.0, SW_CAL_FIT_INTERCEPT, &slope, &out->drag0,
                      &out->lambda_residual) == SW_OK)
            out->lambda = slope / (m.density * A);
        sw_errclear();
    }
        out->k = o->fit == SW_CAL_FIT_ORIGIN ? out->k_origin : out->k_slope;
    out->residual = o->fit == SW_CAL_FIT_ORIGIN ? out->residual_origin : out->residual_slope;
    out->dx = r.dx;
    out->dt = sw_mpm_dt(bed);
    out->youngs_modulus = m.youngs_modulus;
    out->particles = sw_mpm_particle_count(bed);
    out->steps = atomic_load(&r.done_steps);
done:
    sw_mpm_free(bed);
    out->wall_time = now() - t_start;
    return st;
}

/* ---- zeta from a plate penetration (optional) ---------------------------- */

int sw_terrain_calibrate_zeta(sw_zeta_calibration *out, const sw_terrain *t, const sw_cal_options *o)
{
    if (!out || !t) return sw__seterr(SW_ERR_INVALID, "calibrate zeta: NULL argument");
    memset(out, 0, sizeof *out);
    int st = check_options(o);
    if (!st) st = sw_terrain_validate(t);
    if (st) return st;
    double t_start = now();
    const double w = o->diameter, v = 0.05, dx = w / o->cells_per_diameter, b = 2 * dx;
    const double Hb = 2.5 * w, W = 5 * w, H = Hb + w, dmax = w;
    sw_mpm_material m;
    sw_mpm_material_from_terrain(&m, t, o->youngs_modulus);
    sw_mpm_options mo = o->mpm;
    mo.dx = dx;
    mo.max_speed = v;
    mo.threads = 1; /* as the drags: no per-step barriers (see drag_all) */
    sw_mpm *s = NULL;
    if ((st = sw_mpm_create(&s, &m, &mo, W, H))) return st;
    /* the plate starts just above the bed, resting */
    if ((st = sw_mpm_set_body(s, SW_MPM_BODY_PLATE, 0.5 * W, Hb + b + dx, 0.5 * w, b)) ||
        (st = sw_mpm_add_box(s, 0, 0, W, Hb, 0, 0)))
        goto done;
    cal_run r;
    memset(&r, 0, sizeof r);
    r.o = o;
    atomic_init(&r.done_steps, 0);
    atomic_init(&r.cancel, 0);
    double dt = sw_mpm_dt(s);
    long nset = (long)ceil(o->settle_time / dt), npush = (long)ceil((dmax + b + dx) / (v * dt));
    r.total_steps = nset + npush;
    double cp = dx / sw_mpm_stable_dt(&m, dx, 1.0, 0.0);
    sw_mpm_set_damping(s, SW_PI * cp / (2 * Hb));
    cal_job j = {0, 0.0, 1};
    if ((st = advance(&r, &j, s, nset, "settle", "zeta_settle", -1, 0, 0, NAN))) goto done;
    sw_mpm_set_damping(s, 0.0);
    double h0 = sw_mpm_surface_height(s, 0.05 * W, 0.2 * W);
    sw_mpm_set_body_velocity(s, 0, -v);
    long every = (long)ceil(0.02 * w / (v * dt));
    double sdd = 0, sds = 0, t0 = sw_mpm_time(s);
    double d_s[512], sig_s[512];
    int n = 0;
    j.next_snap = t0;
    j.snap_index = 0;
    for (long done = 0; done < npush;) {
        long k = npush - done < every ? npush - done : every;
        if ((st = advance(&r, &j, s, k, "penetrate", "zeta", 0, v, t0, NAN))) goto done;
        done += k;
        double cx, cy, f[2];
        sw_mpm_body_position(s, &cx, &cy);
        sw_mpm_body_force(s, f);
        double d = h0 - (cy - b), sig = f[1] / w;
        if (d < 0.2 * dmax || d > dmax || n >= 512) continue;
        d_s[n] = d, sig_s[n] = sig, n++;
        sdd += d * d, sds += d * sig;
    }
    if (n < 2 || !(sdd > 0)) {
        st = sw__seterr(SW_ERR_INTERNAL, "calibrate zeta: the plate made no contact with the bed");
        goto done;
    }
    out->zeta = sds / sdd;
    double r2 = 0;
    for (int i = 0; i < n; i++) r2 += (sig_s[i] - out->zeta * d_s[i]) * (sig_s[i] - out->zeta * d_s[i]);
    out->residual = sqrt(r2 / n);
    out->depth_max = dmax;
    out->n = n;
    out->dx = dx;
    out->particles = sw_mpm_particle_count(s);
done:
    sw_mpm_free(s);
    out->wall_time = now() - t_start;
    return st;
}
