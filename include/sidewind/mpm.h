/* sidewind: a 2D plane-strain material point method (MPM) for dry granular
 * media, and the terrain calibration built on it (issue 7, docs/mpm.md).
 *
 * Solver: MLS-MPM transfers (Hu et al. 2018, an APIC variant), quadratic
 * B-splines, Drucker-Prager elastoplasticity with the Hencky-strain return
 * mapping and the friction hardening of Klar et al. (SIGGRAPH 2016),
 * gravity, a frictional container (left, right and bottom walls) and one
 * rigid body (cylinder or axis-aligned plate) moved at a prescribed
 * velocity with Coulomb contact; the force the sand exerts on it is
 * reported per unit depth (N/m).  P2G is race-free under OpenMP (one grid
 * per thread, summed over the rows each thread touched).
 *
 * Coordinates: x to the right, y up, metres; the container's walls are at
 * x = 0, x = width and y = 0.  SI units throughout.
 *
 * Calibration (sw_terrain_calibrate): settle a bed, drag a cylinder of the
 * shell's diameter through it at several speeds, measure the free surface in
 * front of and behind it once steady and fit dh = k v^2 / g (SPEC §3) by
 * least squares.  The library never prints: progress and cancellation go
 * through a callback. */
#ifndef SIDEWIND_MPM_H
#define SIDEWIND_MPM_H

#include <stddef.h>
#include "terrain.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- material ------------------------------------------------------------ */

typedef struct sw_mpm_material {
    double density;        /* bulk density of the bed, kg/m^3 */
    double friction_angle; /* Drucker-Prager friction angle phi, rad (the hardening's h0) */
    double youngs_modulus; /* Pa (the solver's; see docs/mpm.md on softening) */
    double poisson;        /* Poisson ratio, [0, 0.5) */
    /* Klar et al. 2016 hardening phi_F(q) = h0 + (h1 q - h3) exp(-h2 q),
     * deg, with h0 = friction_angle and q the accumulated plastic strain.
     * hardening = 0 keeps phi_F = friction_angle. */
    int hardening;
    double h1_deg, h2, h3_deg;
} sw_mpm_material;

/* Glass beads: 1500 kg/m^3, 24 deg, E = 1 MPa (softened), nu = 0.3, no hardening. */
/* (A value, not an options struct: no version field.) */
#define SW_MPM_MATERIAL_INIT                                                                              \
    {.density = 1500.0, .friction_angle = 24.0 * 3.14159265358979323846 / 180.0, .youngs_modulus = 1e6,     \
     .poisson = 0.3, .hardening = 0, .h1_deg = 9.0, .h2 = 0.2, .h3_deg = 10.0}

/* Material of a terrain (rho_c, friction angle, Poisson ratio) with the
 * solver's Young's modulus `youngs_modulus` (Pa; <= 0: the terrain's). */
void sw_mpm_material_from_terrain(sw_mpm_material *out, const sw_terrain *t, double youngs_modulus);

/* ---- solver options ------------------------------------------------------ */

enum { SW_MPM_WALL_LEFT = 1, SW_MPM_WALL_RIGHT = 2, SW_MPM_WALL_BOTTOM = 4, SW_MPM_WALLS_ALL = 7 };

typedef struct sw_mpm_options {
    unsigned version;     /* SW_MPM_OPTIONS_VERSION (start from SW_MPM_OPTIONS_INIT) */
    double dx;            /* grid spacing, m (> 0) */
    int ppc;              /* particles per cell per direction (1..4; 2 = 4 a cell) */
    double cfl;           /* fraction of the stability bound the step uses, (0, 1] */
    double dt;            /* time step, s; 0: cfl x bound; > bound: SW_ERR_INVALID */
    double max_speed;     /* speed the step must resolve besides waves, m/s (body, falls) */
    double gravity;       /* m/s^2, acting in -y */
    int walls;            /* SW_MPM_WALL_* bits */
    double wall_friction; /* Coulomb coefficient of the container walls */
    double body_friction; /* Coulomb coefficient sand-body */
    double damping;       /* 1/s, grid velocity damping (settling only; 0 in dynamics) */
    int threads;          /* OpenMP threads; 0: the OpenMP default */
    int sort_every;       /* steps between particle sorts by cell (0: never) */
} sw_mpm_options;

#define SW_MPM_OPTIONS_VERSION 1
#define SW_MPM_OPTIONS_INIT                                                                                  \
    {.version = SW_MPM_OPTIONS_VERSION, .dx = 2.5e-3, .ppc = 2, .cfl = 0.5, .dt = 0.0, .max_speed = 1.0,          \
     .gravity = 9.80665, .walls = SW_MPM_WALLS_ALL, .wall_friction = 0.3, .body_friction = 0.3, .damping = 0.0, \
     .threads = 0, .sort_every = 16}

/* Stable time step: cfl * dx / (c_p + max_speed), with c_p the elastic
 * P-wave speed sqrt((lambda + 2 mu) / rho) of plane strain.  NaN for
 * invalid input. */
double sw_mpm_stable_dt(const sw_mpm_material *m, double dx, double cfl, double max_speed);

/* ---- the solver ------------------------------------------------------------ */

typedef struct sw_mpm sw_mpm;

/* A container of inner size width x height (m; the height includes the air
 * above the bed).  Checks material and options (SW_ERR_INVALID with the
 * reason, e.g. a dt above the stability bound).  Free with sw_mpm_free. */
int sw_mpm_create(sw_mpm **out, const sw_mpm_material *m, const sw_mpm_options *o, double width, double height);
void sw_mpm_free(sw_mpm *s);
/* A deep copy (state, particles, body), to restart runs from one bed. */
int sw_mpm_clone(sw_mpm **out, const sw_mpm *s);

/* Fill the box [x0,x1] x [y0,y1] with particles on a regular lattice
 * (ppc^2 per cell) at velocity (vx, vy), unstressed; points inside the body
 * (if set) are left out. */
int sw_mpm_add_box(sw_mpm *s, double x0, double y0, double x1, double y1, double vx, double vy);
/* Add one particle with velocity, affine velocity C (row-major 2x2, may be
 * NULL) and deformation gradient F (row-major, NULL: identity). */
int sw_mpm_add_particle(sw_mpm *s, double x, double y, double vx, double vy, const double C[4], const double F[4]);

typedef enum { SW_MPM_BODY_NONE = 0, SW_MPM_BODY_CYLINDER, SW_MPM_BODY_PLATE } sw_mpm_body_kind;

/* The rigid body: a cylinder of radius a (b ignored) or a plate of half
 * widths a (x) and b (y), centred at (cx, cy), moving at (vx, vy). */
int sw_mpm_set_body(sw_mpm *s, sw_mpm_body_kind kind, double cx, double cy, double a, double b);
void sw_mpm_set_body_velocity(sw_mpm *s, double vx, double vy);
/* Body centre now. */
void sw_mpm_body_position(const sw_mpm *s, double *cx, double *cy);
/* Force of the sand on the body during the last step, N per metre of depth. */
void sw_mpm_body_force(const sw_mpm *s, double f[2]);

void sw_mpm_set_damping(sw_mpm *s, double per_second);
void sw_mpm_set_gravity(sw_mpm *s, double g);

/* Advance n steps.  SW_ERR_INTERNAL if the state becomes non-finite or a
 * particle leaves the grid (with where and when). */
int sw_mpm_step(sw_mpm *s, long n);

double sw_mpm_dt(const sw_mpm *s);
double sw_mpm_time(const sw_mpm *s);
double sw_mpm_dx(const sw_mpm *s);
size_t sw_mpm_particle_count(const sw_mpm *s);
double sw_mpm_particle_mass(const sw_mpm *s);
int sw_mpm_threads(const sw_mpm *s);

/* Particle i: position, velocity, Cauchy stress (sxx, sxy, syy; Pa,
 * compression negative), accumulated plastic strain q. Any pointer may be NULL. */
void sw_mpm_particle(const sw_mpm *s, size_t i, double x[2], double v[2], double sigma[3], double *q);

/* Total linear momentum (kg m/s per m) and angular momentum about the
 * origin, including the affine (APIC) part. */
void sw_mpm_momentum(const sw_mpm *s, double p[2], double *L);
/* Kinetic energy per metre of depth, J/m, and the largest particle speed. */
double sw_mpm_kinetic_energy(const sw_mpm *s, double *max_speed);

/* Free-surface height (m) over x in [x0, x1]: the mean over columns one
 * particle spacing wide of the top particle's y plus half a spacing;
 * NaN if no particle lies there. */
double sw_mpm_surface_height(const sw_mpm *s, double x0, double x1);

/* Snapshots, written atomically (temp file + rename): CSV with a header
 * x_m,y_m,vx_m_s,vy_m_s,pressure_Pa,q; PNG of w pixels wide (particles
 * coloured by pressure, the body grey). */
int sw_mpm_write_csv(const sw_mpm *s, const char *path);
int sw_mpm_write_png(const sw_mpm *s, const char *path, int w);

/* ---- terrain calibration (src/mpm/calibrate.c) ----------------------------------- */

#define SW_CAL_MAX_SPEEDS 16

typedef enum { SW_CAL_FIT_ORIGIN = 0, SW_CAL_FIT_INTERCEPT = 1 } sw_cal_fit;

typedef struct sw_cal_progress {
    const char *stage;    /* "settle" or "drag" */
    int speed_index;      /* -1 while settling */
    double speed;         /* m/s */
    double fraction;      /* of the whole calibration's work, 0..1 */
    double sim_time;      /* simulated time of this stage, s */
    double dh;            /* latest front-back height difference, m (NaN: none yet) */
} sw_cal_progress;

/* Return non-zero to stop (the calibration then returns SW_ERR_INTERNAL
 * with the message "calibration cancelled"). */
typedef int (*sw_cal_progress_fn)(const sw_cal_progress *p, void *payload);

typedef struct sw_cal_options {
    unsigned version;        /* SW_CAL_OPTIONS_VERSION (start from SW_CAL_OPTIONS_INIT) */
    double diameter;         /* cylinder diameter, m (the shell's) */
    double depth;            /* depth of the cylinder's axis below the surface, m; < 0: = radius */
    int n_speeds;
    double speeds[SW_CAL_MAX_SPEEDS]; /* m/s, > 0 */
    int cells_per_diameter;  /* resolution: dx = diameter / this (4..64) */
    double drag_diameters;   /* distance dragged, in diameters */
    double settle_time;      /* s */
    double youngs_modulus;   /* solver's E, Pa; <= 0: the terrain's */
    /* INTERCEPT (default): k is the slope of dh against v^2/g, the
     * intercept the quasi-static heap and trench (docs/mpm.md says why);
     * ORIGIN: dh = k v^2/g forced through zero */
    sw_cal_fit fit;
    sw_mpm_options mpm;      /* dx is set from cells_per_diameter */
    const char *snapshot_dir;/* NULL: none */
    double snapshot_every;   /* s of simulated time between snapshots */
    int snapshot_png;        /* 1: PNG frames, 0: CSV */
    sw_cal_progress_fn progress;
    void *payload;
} sw_cal_options;

#define SW_CAL_OPTIONS_VERSION 1
#define SW_CAL_OPTIONS_INIT                                                                                 \
    {.version = SW_CAL_OPTIONS_VERSION, .diameter = 0.040, .depth = -1.0, .n_speeds = 5,                         \
     .speeds = {0.05, 0.10, 0.15, 0.20, 0.26}, .cells_per_diameter = 16, .drag_diameters = 2.5,                 \
     .settle_time = 0.25, .youngs_modulus = 1e6, .fit = SW_CAL_FIT_INTERCEPT, .mpm = SW_MPM_OPTIONS_INIT,        \
     .snapshot_dir = NULL, .snapshot_every = 0.02, .snapshot_png = 0, .progress = NULL, .payload = NULL}

typedef struct sw_calibration {
    int n;
    double speed[SW_CAL_MAX_SPEEDS];   /* m/s */
    double dh[SW_CAL_MAX_SPEEDS];      /* front - back surface height, steady mean, m */
    double dh_sd[SW_CAL_MAX_SPEEDS];   /* its standard deviation over the steady window, m */
    double h_front[SW_CAL_MAX_SPEEDS], h_back[SW_CAL_MAX_SPEEDS]; /* above the settled surface, m */
    double drag[SW_CAL_MAX_SPEEDS], lift[SW_CAL_MAX_SPEEDS];      /* mean force on the cylinder, N/m */
    double k;                /* fitted dh_k (of the chosen fit) */
    double residual;         /* RMS of dh - fit, m */
    double k_origin, residual_origin;            /* fit dh = k v^2/g */
    double k_slope, intercept, residual_slope;   /* fit dh = a + k v^2/g */
    /* Optional lambda (SPEC §3 speed term, summed over the cylinder's leading
     * half: lambda rho_c A v^2 with A the submerged frontal height): from
     * drag = F0 + lambda rho_c A v^2 by least squares (NaN: < 2 speeds) */
    double lambda, drag0, lambda_residual; /* -, N/m, N/m */
    double dx, dt, youngs_modulus;
    size_t particles;
    long steps;
    double wall_time;        /* s */
} sw_calibration;

/* Run the calibration for terrain t (its material keys).  SW_ERR_INVALID for
 * bad options, SW_ERR_INTERNAL for a failed or cancelled simulation. */
int sw_terrain_calibrate(sw_calibration *out, const sw_terrain *t, const sw_cal_options *o);

/* Optional: the RFT scale zeta from a vertical penetration.  A horizontal
 * plate (width = o->diameter, 4 cells thick) is pushed straight down into
 * the settled bed at 50 mm/s to one width deep; the force per unit plate
 * area sigma(d) at plate depth d is fitted by sigma = zeta d (SPEC §3: the
 * generic alpha_z of a horizontal plate moving down is 1.000 zeta) over the
 * deeper 80 % of the stroke. */
typedef struct sw_zeta_calibration {
    double zeta;          /* N/m^3 */
    double residual;      /* RMS of sigma - zeta d, Pa */
    double depth_max;     /* m */
    int n;                /* samples in the fit */
    double dx, wall_time;
    size_t particles;
} sw_zeta_calibration;
int sw_terrain_calibrate_zeta(sw_zeta_calibration *out, const sw_terrain *t, const sw_cal_options *o);

/* Least-squares fit of dh = k v^2/g (fit ORIGIN) or dh = a + k v^2/g
 * (INTERCEPT) to n points; *a = 0 for ORIGIN; *rms: RMS residual (m).
 * SW_ERR_INVALID for fewer points than parameters or degenerate speeds. */
int sw_dh_fit(const double *v, const double *dh, int n, double g, sw_cal_fit fit, double *k, double *a, double *rms);

#ifdef __cplusplus
}
#endif
#endif
