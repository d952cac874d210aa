/* The stick test of the steady state (SPEC §4, step 2 of model/steady.c):
 * at a vanishing speed, does the sand push back in every direction?  The
 * directions are screened at the coarse resolution, one evaluation each,
 * and the verdict is confirmed at the full one.  A file of its own: the
 * steady solver's largest step after the moving solve, with its own
 * pusher; docs/model.md "Steady state" argues its choices. */
#include <math.h>
#include <string.h>

#include "base/internal.h"
#include "model/cycle.h"
#include "model/steady.h"

typedef sw__cycle ctx;
typedef sw__cycle_out eval_out;

/* Push along direction th at a vanishing speed eps: the horizontal force
 * along u = (cos th, sin th).  Exact: with h re-solved to carry the weight.
 * Screening (lin): at the ride height of the first direction, corrected to
 * first order for the weight residual, P - (dP/dh)/(dFz/dh) (Fz - m g),
 * with the slopes taken once in the first direction: one evaluation per
 * direction.  Screening verdicts are confirmed exactly (sw_steady_solve). */
typedef struct pusher {
    ctx *c;
    double eps, h;
    int lin, ready;
    double ratio;
} pusher;

static int push_at(pusher *p, double th, double *fu)
{
    ctx *c = p->c;
    double ux = cos(th), uy = sin(th), s = p->eps;
    eval_out eo;
    if (!p->lin || !p->ready) {
        if (sw__cycle_push(c, ux, uy, s, &p->h, fu, &eo)) return -1;
        if (p->lin) {
            eval_out e2;
            double dh = 1e-4 * c->R;
            sw__cycle_evaluate(c, s * ux, s * uy, p->h + dh, &e2);
            double dp = (e2.F[0] * ux + e2.F[1] * uy - *fu) / dh, dz = (e2.F[2] - eo.F[2]) / dh;
            p->ratio = dz != 0.0 ? dp / dz : 0.0;
            p->ready = 1;
        }
        return 0;
    }
    sw__cycle_evaluate(c, s * ux, s * uy, p->h, &eo);
    *fu = eo.F[0] * ux + eo.F[1] * uy - p->ratio * (eo.F[2] - c->mg);
    return 0;
}

/* The search of stick_test with the pusher P (its h updated). */
static int stick_search(pusher *P, double th0, int n_dir, double *best, double *best_th)
{
    double fu, dth = 2.0 * SW_PI / n_dir;
    *best = -INFINITY;
    *best_th = th0;
    int kbest = 0;
    for (int k = 0; k < n_dir; k++) {
        double th = th0 + dth * k;
        if (push_at(P, th, &fu)) return -1;
        if (fu > *best) {
            *best = fu;
            *best_th = th;
            kbest = k;
        }
        if (fu > 0) return 0;
    }
    /* golden-section refinement of the largest push on its neighbours */
    const double gr = 0.6180339887498949;
    double a = th0 + dth * (kbest - 1), b = th0 + dth * (kbest + 1);
    double x1 = b - gr * (b - a), x2 = a + gr * (b - a), f1, f2;
    if (push_at(P, x1, &f1) || push_at(P, x2, &f2)) return -1;
    /* 8 steps narrow the bracket to 2 (0.618)^8 / n_dir of a turn (0.7 deg
     * at 24 directions); the push is flat there, its error second order */
    for (int it = 0; it < 8; it++) {
        double fm = f1 > f2 ? f1 : f2;
        if (fm > *best) {
            *best = fm;
            *best_th = f1 > f2 ? x1 : x2;
        }
        if (fm > 0) return 0;
        if (f1 > f2) {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - gr * (b - a);
            if (push_at(P, x1, &f1)) return -1;
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + gr * (b - a);
            if (push_at(P, x2, &f2)) return -1;
        }
    }
    return *best > 0 ? 0 : 1;
}


/* Stick test (SPEC §4): at a vanishing speed eps in direction u, does the
 * net horizontal force oppose u for every u?  n_dir directions from th0
 * (where the body pushes at rest), stopping at the first positive push;
 * if none, the largest push is refined by golden-section search between
 * its neighbours.  *best: the largest push found (N), *best_th its
 * direction.  Returns 1 stuck, 0 not stuck, -1 no weight-carrying h. */
static int stick_test(ctx *c, double *h, double th0, int n_dir, double eps, int screen, double *best,
                      double *best_th)
{
    pusher P = {c, eps, *h, screen, 0, 0.0};
    int r = stick_search(&P, th0, n_dir, best, best_th);
    *h = P.h;
    return r;
}
/* Step 2 of sw_steady_solve, the stick test (SPEC §4): screened at the
 * coarse resolution cc, confirmed at the full one c in the screen's
 * decisive direction (the whole test rerun there if the verdict differs).
 * The sign test needs h only well enough that the push it finds is off by
 * much less than the margins it resolves: |Fz - m g| <= 1e-4 m g moves the
 * push by ~1e-4 m g (|dG/dh| < |dFz/dh| here), against margins of 1e-2 m g.
 * The limit |Vb| -> 0 fixes the phase split at 0 and pi.  Returns 1 stuck,
 * 0 moving, -1 no ride height near rest; *worst is the largest push, along
 * *best_dir. */
int sw__stick_verdict(ctx *c, ctx *cc, double h, double th0, int n_dir, double eps, double *worst,
                      double *best_dir)
{
    cc->htol = c->htol = 1e-4;
    cc->limit_split = c->limit_split = 1;
    double he = h; /* the screen's height near rest: where the confirmation starts */
    int stuck = stick_test(cc, &he, th0, n_dir, eps, 1, worst, best_dir);
    if (stuck >= 0) {
        /* confirm exactly at full resolution in the screen's decisive
         * direction; rerun the whole test there if the verdict differs */
        c->htol = 1e-10;
        pusher P = {c, eps, he, 0, 0, 0.0};
        double fu;
        if (push_at(&P, *best_dir, &fu)) {
            stuck = -1;
        } else if ((fu > 0) == (stuck == 0)) {
            *worst = fu;
        } else {
            c->htol = 1e-4;
            double hf = h;
            stuck = stick_test(c, &hf, th0, n_dir, eps, 0, worst, best_dir);
            c->htol = 1e-10;
            P.h = h;
            if (stuck == 1 && push_at(&P, *best_dir, worst)) stuck = -1;
        }
    }
    cc->limit_split = c->limit_split = 0;
    cc->rc_valid = c->rc_valid = 0;
    cc->htol = c->htol = 1e-10;
    return stuck;
}
