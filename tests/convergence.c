/* Convergence study behind the default resolution (README, "Resolution and
 * convergence").  For each candidate (n_phi, n_psi), every case of a grid
 * (slope 20, 22.5, 30 deg x motor 1, 1.5, 2, 2.5 rev/s x dh_mode rear,
 * front, off, on glass beads) is solved at that resolution and at 4x in
 * both directions; printed: the largest and mean relative speed
 * difference over the moving cases, the largest sinkage difference, and
 * any case where the stuck verdict differs.  Also the default design
 * (stuck) sinkage and margin.  Run by hand: build/tests/convergence. */
#include <math.h>
#include <stdio.h>

#include "sidewind/sidewind.h"

#define DEG (3.14159265358979323846 / 180.0)

static void solve(double th, double rps, int mode, int nphi, int npsi, sw_steady_result *r)
{
    sw_design d;
    sw_design_default(&d);
    d.slope = th * DEG;
    d.motor_rps = rps;
    sw_terrain t;
    sw_terrain_default(&t);
    t.dh_mode = (sw_dh_mode)mode;
    sw_model_options o = SW_MODEL_OPTIONS_INIT;
    o.n_phi = nphi;
    o.n_psi = npsi;
    sw_steady_solve(r, &d, &t, &o);
}

int main(void)
{
    static const int res[][2] = {{24, 6}, {48, 8}, {48, 12}, {64, 16}, {96, 16}, {96, 24}};
    static const double ths[] = {20, 22.5, 30}, rpss[] = {1.0, 1.5, 2.0, 2.5};
    const double mg = 0.245 * 9.80665;
    printf("resolution  moving  max|dv|/v  mean|dv|/v  max|dsink|/sink  default: sinkage, margin vs 4x\n");
    for (size_t k = 0; k < sizeof res / sizeof res[0]; k++) {
        int np = res[k][0], ns = res[k][1], n = 0;
        double maxe = 0, sume = 0, maxs = 0;
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 4; b++)
                for (int m = 0; m < 3; m++) {
                    sw_steady_result r1, r4;
                    solve(ths[a], rpss[b], m, np, ns, &r1);
                    solve(ths[a], rpss[b], m, 4 * np, 4 * ns, &r4);
                    if (r1.stuck != r4.stuck)
                        printf("  %dx%d: stuck verdict differs at %g deg %g rev/s mode %d\n", np, ns, ths[a],
                               rpss[b], m);
                    if (r1.stuck || r4.stuck) continue;
                    double e = fabs(r1.speed - r4.speed) / r4.speed;
                    double es = fabs(r1.sinkage - r4.sinkage) / r4.sinkage;
                    maxe = e > maxe ? e : maxe;
                    maxs = es > maxs ? es : maxs;
                    sume += e;
                    n++;
                }
        sw_steady_result d1, d4;
        solve(15, 1.5, 0, np, ns, &d1);
        solve(15, 1.5, 0, 4 * np, 4 * ns, &d4);
        printf("%4d x %-3d  %6d  %8.3f%%  %9.3f%%  %14.3f%%   %+.3f%%, %+.5f mg\n", np, ns, n, 100 * maxe,
               n ? 100 * sume / n : 0, 100 * maxs, 100 * (d1.sinkage - d4.sinkage) / d4.sinkage,
               (d1.stick_margin - d4.stick_margin) / mg);
    }
    return 0;
}
