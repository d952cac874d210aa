/* The cycle-averaged force on the robot at one state (model/cycle.c), what
 * the steady-state solver (model/steady.c) iterates on: the evaluation
 * context (design, terrain, resolution, the element arrays of the body tube
 * and the anchors, the per-velocity ring cache) and its entry points.
 * Internal to src/model/. */
#ifndef SIDEWIND_MODEL_CYCLE_H
#define SIDEWIND_MODEL_CYCLE_H

#include <stddef.h>

#include "model/anchor.h"
#include "sidewind/drfm.h"
#include "sidewind/steady.h"

/* Most Gauss nodes per arc. */
#define SW_PSI_MAX 1024

/* One ring of the body tube at phase phi (SPEC §2). */
typedef struct ring {
    double g, t[3], u[3], om, kap, zc0, yc0, vw[3];
    double w_ring; /* its share of the body: L times its phase weight / 2 pi */
    double sp, cp; /* sin, cos of its phase */
} ring;

/* Per-ring constants of one evaluation. */
typedef struct ring_state {
    const ring *r;
    double zc, rho, cl, sl; /* axis height; ring radius factor; cos, sin of psi_low */
    double w[3];            /* axis velocity: wave + body */
} ring_state;

/* A ring with what depends on the body velocity only. */
typedef struct ring_cache {
    ring r;
    ring_state rs;
    double dlead;
    int leads;
} ring_cache;

typedef struct sw__cycle {
    const sw_design *d;
    const sw_terrain *ter;
    sw_drfm_params P0;  /* full terrain */
    sw_drfm_params P;   /* current: lambda scaled by tau */
    double dh_k;        /* current: k scaled by tau */
    sw_dh_mode mode;
    double A, R, L, omega, mg;
    double st, ct;
    sw__anchor anc;     /* the head and tail anchors (src/anchor.c) */
    double xc;          /* the body's centre along x, X / 2 */
    double dh_rear;     /* rear mode: k |Vb| / g at this evaluation (arc_nodes) */
    int nphi, npsi;
    size_t cap, n, n_tube; /* elements: [0, n_tube) the tube's, then the anchors' */
    double *buf; /* 11 arrays of cap */
    double *nx, *ny, *nz, *vx, *vy, *vz, *dep, *area, *fx, *fy, *fz;
    double *apx, *apy, *apz; /* anchor elements' positions about (xc, 0, h) */
    int *ring_end;      /* ring_end[j]: end of ring j's elements */
    int want_moments;
    int body_only;      /* no anchors (sw_model_options.body_only) */
    double yaw;         /* yaw rate, rad/s (yaw_balance); 0: the phase collapse holds */
    int evals;
    double dfdh;        /* last slope dFz/dh seen by solve_h */
    double htol;        /* tolerance of the inner h solve, fraction of m g */
    double *gl_x, *gl_w; /* Gauss-Legendre nodes and weights on [-1, 1], n_psi */
    double *gl_phi_x, *gl_phi_w; /* the same, n_phi / 2 */
    double sa, ca, kw;   /* sin, cos of the helix angle; 2 pi n / L */
    ring_cache *rc;      /* n_phi rings at the cached body velocity */
    double rc_vb[2], rc_p1;
    int rc_valid, rc_split;
    int limit_split;     /* stick test: phase split of the limit |Vb| -> 0 */
    int polar;           /* unknowns of residual(): polar, else Cartesian */
    int scan_ray;        /* ray_solve brackets on a ladder of speeds */
    double *tg;          /* element tangents of one block (model/cycle_jac.c) */
} sw__cycle;

typedef struct sw__cycle_out {
    double F[3], power, lowest;
    double M[3]; /* moments about (xc, 0, h), when c->want_moments */
} sw__cycle_out;

/* Set up c for design d on terrain t at resolution o (validated by the
 * caller); sw__cycle_free() releases it. */
int sw__cycle_init(sw__cycle *c, const sw_design *d, const sw_terrain *t, const sw_model_options *o);
void sw__cycle_free(sw__cycle *c);
/* Scale the speed-dependent terms (lambda, dh k) by tau in [0, 1]
 * (the solver's continuation). */
void sw__cycle_set_tau(sw__cycle *c, double tau);
/* The cycle-averaged force, power, lowest point (and moments when
 * c->want_moments) at body velocity (vx, vy) and height h. */
void sw__cycle_evaluate(sw__cycle *c, double vx, double vy, double h, sw__cycle_out *o);
/* The force as sw__cycle_evaluate and its Jacobian J[i][k] = dF_i / dx_k,
 * x = (vx, vy, h) (N s/m, N/m; model/cycle_jac.c): the derivative of the
 * discrete force, arc ends and phase split included.  0, or -1 where it is
 * not available (a yawing body; anchor faces changing within 1e-6 R of
 * the state): then o holds the force and J is not to be used. */
int sw__cycle_evaluate_jac(sw__cycle *c, double vx, double vy, double h, sw__cycle_out *o, double J[3][3]);
/* Ride height carrying the weight at (vx, vy): 0, -1 when no height does,
 * -2 when the sand lifts the body off at every height. */
int sw__cycle_solve_h(sw__cycle *c, double vx, double vy, double *h, double tol, sw__cycle_out *o);
/* The horizontal force along u = (ux, uy) at speed s (m/s) along u, with h
 * re-solved (from *h, to c->htol) to carry the weight: 0, or -1 as
 * sw__cycle_solve_h. */
int sw__cycle_push(sw__cycle *c, double ux, double uy, double s, double *h, double *out, sw__cycle_out *eo);

#endif
