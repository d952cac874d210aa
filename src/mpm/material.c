/* The material law of the sand in the MPM solver, in one place: its
 * parameters (checks, Lame constants, the stable time step, the material of
 * a terrain), the Drucker-Prager cone with hardening, the Hencky-strain
 * Kirchhoff stress and the return mapping G2P applies to every particle.
 * A file of its own so that the grid and particle code (mpm.c) and the time
 * step (step.c) both call it and neither calls the other. */
#include <math.h>

#include "base/internal.h"
#include "mpm/internal.h"

/* Drucker-Prager cone ||dev tau|| <= -alpha tr tau of the 2D model (Klar et
 * al. 2016 with d = 2).  In the plane it is the Mohr-Coulomb condition
 * (s1 - s2)/2 <= sin(phi_2D) (-(s1 + s2)/2) with sin(phi_2D) = sqrt(2) alpha,
 * so alpha = sin(phi)/sqrt(2) makes the in-plane friction angle phi.  (Klar's
 * 3D fit sqrt(2/3) 2 sin(phi)/(3 - sin(phi)) would give 21 deg for 24.) */
static inline double dp_alpha(double phi) { return sin(phi) * 0.70710678118654752; }

double sw__mpm_alpha(const sw_mpm_material *m, double q)
{
    double phi = m->friction_angle;
    /* Klar et al. 2016 eq. 29: phi_F = h0 + (h1 q - h3) exp(-h2 q), h0 = phi */
    if (m->hardening) phi += ((m->h1_deg * q - m->h3_deg) * exp(-m->h2 * q)) * SW_DEG;
    if (phi < 0) phi = 0;
    return dp_alpha(phi);
}

void sw_mpm_material_from_terrain(sw_mpm_material *out, const sw_terrain *t, double E)
{
    sw_mpm_material m = SW_MPM_MATERIAL_INIT;
    m.density = t->rho_c;
    m.friction_angle = t->friction_angle;
    m.poisson = t->poisson;
    m.youngs_modulus = E > 0 ? E : t->youngs_modulus;
    *out = m;
}

int sw__mpm_material_check(const sw_mpm_material *m)
{
    if (!m) return sw__seterr(SW_ERR_INVALID, "mpm: material is NULL");
    if (!(m->density > 0) || !isfinite(m->density) || m->density > 1e5)
        return sw__seterr(SW_ERR_INVALID, "mpm: density %g kg/m^3 is not in (0, 1e5]", m->density);
    if (!(m->friction_angle >= 0) || !(m->friction_angle < 60 * SW_DEG))
        return sw__seterr(SW_ERR_INVALID, "mpm: friction angle %g deg is not in [0, 60)", m->friction_angle / SW_DEG);
    if (!(m->youngs_modulus > 0) || !isfinite(m->youngs_modulus) || m->youngs_modulus > 1e12)
        return sw__seterr(SW_ERR_INVALID, "mpm: Young's modulus %g Pa is not in (0, 1e12]", m->youngs_modulus);
    if (!(m->poisson >= 0) || !(m->poisson < 0.49))
        return sw__seterr(SW_ERR_INVALID, "mpm: Poisson ratio %g is not in [0, 0.49)", m->poisson);
    if (m->hardening && (!isfinite(m->h1_deg) || !(m->h2 >= 0) || !isfinite(m->h2) || !isfinite(m->h3_deg)))
        return sw__seterr(SW_ERR_INVALID, "mpm: hardening parameters must be finite, h2 >= 0");
    return SW_OK;
}

void sw__mpm_lame(const sw_mpm_material *m, double *mu, double *la)
{
    double E = m->youngs_modulus, nu = m->poisson;
    *mu = E / (2 * (1 + nu));
    *la = E * nu / ((1 + nu) * (1 - 2 * nu));
}

double sw_mpm_stable_dt(const sw_mpm_material *m, double dx, double cfl, double vmax)
{
    if (!m || !(m->density > 0) || !(m->youngs_modulus > 0) || !(m->poisson >= 0) || !(m->poisson < 0.5) ||
        !(dx > 0) || !(cfl > 0) || !(vmax >= 0))
        return NAN;
    double mu, la;
    sw__mpm_lame(m, &mu, &la);
    double cp = sqrt((la + 2 * mu) / m->density);
    return cfl * dx / (cp + vmax);
}

/* ---- 2x2 SVD in closed form (sqrt only) -----------------------------------
 * F = R S (polar), S = V diag(s1, s2) V^T, so F = U diag V^T with U = R V.
 * Rotations are kept as (cos, sin) pairs. */
typedef struct {
    double cu, su, cv, sv, s1, s2;
} svd2;

static inline svd2 svd2_of(double f00, double f01, double f10, double f11)
{
    svd2 r;
    double a = f00 + f11, b = f10 - f01, n = sqrt(a * a + b * b);
    double c = 1, s = 0;
    if (n > 1e-300) c = a / n, s = b / n;
    double s00 = c * f00 + s * f10, s01 = c * f01 + s * f11, s11 = -s * f01 + c * f11;
    double m = 0.5 * (s00 + s11), d = 0.5 * (s00 - s11), h = sqrt(d * d + s01 * s01);
    double cp = 1, sp = 0;
    if (h > 1e-300) {
        double c2 = d / h; /* cos 2phi; sin 2phi = s01 / h */
        cp = sqrt(0.5 * (1 + c2));
        sp = copysign(sqrt(fmax(0.0, 0.5 * (1 - c2))), s01);
    }
    r.cv = cp, r.sv = sp;
    r.cu = c * cp - s * sp, r.su = s * cp + c * sp;
    r.s1 = m + h, r.s2 = m - h;
    return r;
}

/* Kirchhoff stress tau = U (2 mu eps + lambda tr(eps) I) U^T of Hencky
 * strains (e1, e2), written to t[0..2] = (t00, t01, t11). */
static inline void kirchhoff(const svd2 *r, double mu, double la, double e1, double e2, double *t00, double *t01,
                             double *t11)
{
    double tr = e1 + e2, a = 2 * mu * e1 + la * tr, b = 2 * mu * e2 + la * tr;
    double cc = r->cu * r->cu, ss = r->su * r->su, cs = r->cu * r->su;
    *t00 = a * cc + b * ss;
    *t01 = (a - b) * cs;
    *t11 = a * ss + b * cc;
}

/* Singular values floored: a particle crushed to (near) zero volume must not
 * give log(0); 1e-4 is far beyond any physical compression of sand. */
#define SIG_MIN 1e-4

void sw__mpm_stress(sw_mpm *s, size_t i)
{
    double **p = s->p;
    svd2 r = svd2_of(p[F00][i], p[F01][i], p[F10][i], p[F11][i]);
    double e1 = log(fmax(r.s1, SIG_MIN)), e2 = log(fmax(r.s2, SIG_MIN));
    kirchhoff(&r, s->mu, s->la, e1, e2, &p[T00][i], &p[T01][i], &p[T11][i]);
}

/* Drucker-Prager return mapping on the Hencky strain (Klar et al. 2016,
 * sec. 7.3, with d = 2): project (e1, e2) onto the cone; returns the
 * plastic increment dq (0: elastic). */
static inline double dp_project(double *e1, double *e2, double alpha, double mu, double la)
{
    double tr = *e1 + *e2;
    if (tr >= 0) { /* expansion: cohesionless sand carries no tension, to the tip */
        double dq = sqrt(*e1 * *e1 + *e2 * *e2);
        *e1 = *e2 = 0;
        return dq;
    }
    double eh = 0.5 * (*e1 - *e2); /* deviatoric part (eh, -eh) */
    double nh = 1.4142135623730951 * fabs(eh);
    double dg = nh + (la + mu) / mu * tr * alpha; /* (d lambda + 2 mu) / (2 mu), d = 2 */
    if (dg <= 0 || nh <= 0) return 0;
    double f = dg / nh;
    *e1 -= f * eh;
    *e2 += f * eh;
    return dg;
}

/* The material update of particle i at the end of G2P, from its trial
 * elastic deformation gradient G = (I + dt C) F = (g00 g01; g10 g11): the
 * Hencky strain of G with the volume correction, the Drucker-Prager return
 * mapping (hardening: the cone of the particle's q), then the new F, q,
 * log-volume correction and Kirchhoff stress of the particle. */
void sw__mpm_return_map(const sw_mpm *s, size_t i, double g00, double g01, double g10, double g11)
{
    double *const *p = s->p;
    const double mu = s->mu, la = s->la, alpha0 = s->alpha0;
    const int hard = s->mat.hardening;
    svd2 r = svd2_of(g00, g01, g10, g11);
    double e1 = log(fmax(r.s1, SIG_MIN)), e2 = log(fmax(r.s2, SIG_MIN));
    /* volume correction (Tampubolon et al. 2017): the log-volume a
     * projection to the tip took away is given back, so that sand that
     * dilated is stress-free until compressed to its former volume
     * instead of locking in the expansion (the "volume gain") */
    double vc = p[PV][i], tr_trial = e1 + e2;
    e1 += 0.5 * vc, e2 += 0.5 * vc;
    double alpha = hard ? sw__mpm_alpha(&s->mat, p[PQ][i]) : alpha0;
    double dq = dp_project(&e1, &e2, alpha, mu, la);
    p[PV][i] = dq > 0 ? vc + tr_trial - (e1 + e2) : 0.0;
    if (dq > 0 || vc != 0 || r.s2 < SIG_MIN) {
        double s1 = exp(e1), s2 = exp(e2);
        g00 = s1 * r.cu * r.cv + s2 * r.su * r.sv;
        g01 = s1 * r.cu * r.sv - s2 * r.su * r.cv;
        g10 = s1 * r.su * r.cv - s2 * r.cu * r.sv;
        g11 = s1 * r.su * r.sv + s2 * r.cu * r.cv;
        p[PQ][i] += dq;
    }
    p[F00][i] = g00, p[F01][i] = g01, p[F10][i] = g10, p[F11][i] = g11;
    kirchhoff(&r, mu, la, e1, e2, &p[T00][i], &p[T01][i], &p[T11][i]);
}
