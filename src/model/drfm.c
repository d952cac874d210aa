/* The DRFM element force (SPEC §3): Li et al. (2013) stresses with the DRFM
 * scaling, the speed correction (paper eq. 6), for arrays of elements. */
#include <math.h>

#include "base/internal.h"
#include "sidewind/drfm.h"

void sw_drfm_params_init(sw_drfm_params *out, const sw_terrain *t)
{
    for (int i = 0; i < SW_NCOEF; i++) out->coef[i] = t->coef[i];
    out->ax00 = t->coef[SW_C11] + t->coef[SW_C01] + t->coef[SW_CM11];
    out->C = t->C;
    double tg = tan(t->gamma0);
    out->tan2_gamma0 = tg * tg;
    out->inv_f2max = 1.0 / (1.0 + t->C / sqrt(out->tan2_gamma0 + 1.0));
    out->lambda_rho = t->lambda * t->rho_c;
    out->wall_mu = tan(t->wall_friction);
    out->K0 = sw_terrain_K0(t);
    out->rho_g = t->rho_c * SW_G;
}

/* Normals nearly vertical (horizontal part below 1e-6) take e2 from the
 * velocity (SPEC §3); below that too, e2 = x.  A grazing face takes e2
 * normal to the horizontal velocity instead: a horizontal face moving
 * horizontally slides along itself, so that motion is edgewise (e1, whose
 * DRFM shear the grazing rule replaces by wall friction), and only its
 * vertical intrusion meets the DRFM stress: continuous in the direction of
 * the motion, unlike the horizontal plate's drag of the paper's formula. */
#define HORIZ_EPS2 1e-12

/* The kernel of both entry points; `grazing` is a compile-time constant
 * there, so each gets its own branch-free loop. */
static inline void forces(const sw_drfm_params *p, size_t n, const sw_elements *e, double *restrict fx,
                          double *restrict fy, double *restrict fz, const int grazing)
{
    const double *restrict Nx = e->nx, *restrict Ny = e->ny, *restrict Nz = e->nz;
    const double *restrict Vx = e->vx, *restrict Vy = e->vy, *restrict Vz = e->vz;
    const double *restrict D = e->depth, *restrict Ar = e->area;
    const double A00 = p->coef[SW_A00], A10 = p->coef[SW_A10], B11 = p->coef[SW_B11];
    const double B01 = p->coef[SW_B01], Bm11 = p->coef[SW_BM11], C11 = p->coef[SW_C11];
    const double C01 = p->coef[SW_C01], Cm11 = p->coef[SW_CM11], D10 = p->coef[SW_D10];
    const double ax00 = p->ax00, Cc = p->C, t2 = p->tan2_gamma0, if2 = p->inv_f2max;
    const double lr = p->lambda_rho;
    const double mu = p->wall_mu, K0 = p->K0, rg = p->rho_g;

#pragma omp simd
    for (size_t i = 0; i < n; i++) {
        double nx = Nx[i], ny = Ny[i], nz = Nz[i];
        double vx = Vx[i], vy = Vy[i], vz = Vz[i];
        double v2 = vx * vx + vy * vy + vz * vz;
        double nv = nx * vx + ny * vy + nz * vz;
        double hn2 = nx * nx + ny * ny, hv2 = vx * vx + vy * vy;
        /* e2: horizontal projection of n, else of v, else x (SPEC §3) */
        int use_n = hn2 > HORIZ_EPS2;
        int use_v = hv2 > HORIZ_EPS2 * v2;
        double ex = use_n ? nx : (use_v ? (grazing ? -vy : vx) : 1.0);
        double ey = use_n ? ny : (use_v ? (grazing ? vx : vy) : 0.0);
        double inv_he = 1.0 / sqrt(ex * ex + ey * ey);
        ex *= inv_he;
        ey *= inv_he;
        /* e1 = e2 x z = (ey, -ex, 0) */
        /* beta = atan2(nz, n.e2) + pi/2: cos 2b = (nz^2 - p^2)/r^2,
         * sin 2b = -2 p nz / r^2 with p = n.e2 */
        double pe = nx * ex + ny * ey;
        double inv_r2 = 1.0 / (pe * pe + nz * nz);
        double c2b = (nz * nz - pe * pe) * inv_r2;
        double s2b = -2.0 * pe * nz * inv_r2;
        /* unit velocity components */
        double inv_v = v2 > 0.0 ? 1.0 / sqrt(v2) : 0.0;
        double q = (vx * ex + vy * ey) * inv_v;  /* v.e2 */
        double w1 = (vx * ey - vy * ex) * inv_v; /* v.e1 */
        double wz = vz * inv_v;
        /* gamma = -atan2(v23.z, v23.e2): cos g = q/m, sin g = -wz/m */
        double m2 = q * q + wz * wz;
        double m = sqrt(m2);
        int has_m = m2 > 1e-30;
        double inv_m = has_m ? 1.0 / m : 0.0;
        double cg = has_m ? q * inv_m : 1.0;
        double sg = -wz * inv_m;
        /* Li et al. stresses by angle-sum identities */
        double s2bg = s2b * cg + c2b * sg;  /* sin(2b + g) */
        double c2bg = c2b * cg - s2b * sg;  /* cos(2b + g) */
        double sg2b = sg * c2b - cg * s2b;  /* sin(g - 2b) */
        double cg2b = cg * c2b + sg * s2b;  /* cos(g - 2b) */
        double az = A00 + A10 * c2b + B11 * s2bg + B01 * sg + Bm11 * sg2b;
        double ax = C11 * c2bg + C01 * cg + Cm11 * cg2b + D10 * s2b;
        /* DRFM scaling of the e2-e3 part */
        double f2 = (1.0 + Cc / sqrt(t2 + m2)) * m * if2;
        /* sigma = f2(-ax e2 + az z) - sign(v.e1) f1 ax(0,0) e1, f1 = |v.e1| */
        double s1 = grazing ? 0.0 : -w1 * ax00, s2 = -f2 * ax, s3 = f2 * az;
        double da = D[i] * Ar[i];
        double sp = lr * nv * Ar[i]; /* speed term: lambda rho |v|^2 vhat (n.vhat) dA */
        double gx = (s1 * ey + s2 * ex) * da - sp * vx;
        double gy = (-s1 * ex + s2 * ey) * da - sp * vy;
        double gz = s3 * da - sp * vz;
        int active = (nv > 0.0) & (D[i] > 0.0) & (Ar[i] > 0.0) & (v2 > 0.0);
        fx[i] = active ? gx : 0.0;
        fy[i] = active ? gy : 0.0;
        fz[i] = active ? gz : 0.0;
        if (grazing) {
            /* wall friction on every submerged face: tau = mu_w sigma_n
             * against the tangential velocity, times its share of |v| */
            int wet = (D[i] > 0.0) & (Ar[i] > 0.0) & (v2 > 0.0);
            double sn = rg * D[i] * (K0 * hn2 + nz * nz); /* n.sigma.n at rest */
            double tk = wet ? -mu * sn * Ar[i] * inv_v : 0.0;
            fx[i] += tk * (vx - nv * nx);
            fy[i] += tk * (vy - nv * ny);
            fz[i] += tk * (vz - nv * nz);
        }
    }
}

void sw_drfm_forces(const sw_drfm_params *p, size_t n, const sw_elements *e,
                    double *restrict fx, double *restrict fy, double *restrict fz)
{
    forces(p, n, e, fx, fy, fz, 0);
}

void sw_drfm_forces_grazing(const sw_drfm_params *p, size_t n, const sw_elements *e,
                            double *restrict fx, double *restrict fy, double *restrict fz)
{
    forces(p, n, e, fx, fy, fz, 1);
}

void sw_drfm_element(const sw_drfm_params *p, const double n[3], const double v[3],
                     double depth, double area, double f_out[3])
{
    sw_elements e = {&n[0], &n[1], &n[2], &v[0], &v[1], &v[2], &depth, &area};
    sw_drfm_forces(p, 1, &e, &f_out[0], &f_out[1], &f_out[2]);
}

void sw_drfm_element_grazing(const sw_drfm_params *p, const double n[3], const double v[3],
                             double depth, double area, double f_out[3])
{
    sw_elements e = {&n[0], &n[1], &n[2], &v[0], &v[1], &v[2], &depth, &area};
    sw_drfm_forces_grazing(p, 1, &e, &f_out[0], &f_out[1], &f_out[2]);
}

void sw_drfm_alpha(const sw_drfm_params *p, double beta, double gamma, double *az_out,
                   double *ax_out)
{
    const double *c = p->coef;
    double b2 = 2.0 * beta;
    *az_out = c[SW_A00] + c[SW_A10] * cos(b2) + c[SW_B11] * sin(b2 + gamma) +
              c[SW_B01] * sin(gamma) + c[SW_BM11] * sin(gamma - b2);
    /* the C-11 term is a cosine (SPEC §3) */
    *ax_out = c[SW_C11] * cos(b2 + gamma) + c[SW_C01] * cos(gamma) +
              c[SW_CM11] * cos(gamma - b2) + c[SW_D10] * sin(b2);
}

double sw_drfm_f2(const sw_drfm_params *p, double m)
{
    return (1.0 + p->C / sqrt(p->tan2_gamma0 + m * m)) * m * p->inv_f2max;
}
