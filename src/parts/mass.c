/* The robot's mass from its parts (sw_parts_mass) and mass_g: auto,
 * resolved where a design is evaluated (the loaders of the model only mark
 * it, so that loading a design never meshes parts).  The mass is the
 * volume model's (volume.c: microseconds, within 0.5 % of the CGAL meshes,
 * tests/test_volume.c), so that every candidate design of an optimizer or a
 * study is weighed as built; the meshed mass is kept as its reference and
 * as the fallback where a design leaves the model's assumptions.  A file of
 * its own: the one place a design's mass is made from its parts. */
#include <math.h>
#include <omp.h>
#include <stddef.h>
#include <stdio.h>

#include "base/internal.h"
#include "parts/internal.h"
#include "sidewind/parts.h"

static double robot_kg(const pgeo *p, const double vol[SW_PART_KINDS], const sw_design *d)
{
    double v = vol[SW_PART_ROD] + p->g.shell_count * vol[SW_PART_SHELL] + vol[SW_PART_HEAD_ANCHOR] +
               vol[SW_PART_TAIL_ANCHOR];
    return v * p->density_g_mm3 * 1e-3 + d->motor_mass;
}

static int meshed(const pgeo *p, const sw_design *d, double tol_mm, double *out_kg)
{
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    o.tolerance_mm = tol_mm;
    double vol[SW_PART_KINDS] = {0, 0, 0, 0};
    int sts[SW_PART_KINDS] = {0, 0, 0, 0};
    char err[SW_PART_KINDS][512];
    int nth = omp_get_max_threads() < 4 ? omp_get_max_threads() : 4;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
    for (int i = 0; i < SW_PART_KINDS; i++) {
        sw_part_mesh m;
        sts[i] = build_checked(p, (sw_part_kind)i, &o, 0, &m, NULL);
        if (sts[i]) snprintf(err[i], sizeof err[i], "%s", sw_errmsg());
        else vol[i] = sw_part_mesh_volume(&m);
        sw_part_mesh_free(&m);
    }
    for (int i = 0; i < SW_PART_KINDS; i++)
        if (sts[i]) return sw__seterr(sts[i], "%s", err[i]);
    *out_kg = robot_kg(p, vol, d);
    return SW_OK;
}

int sw__parts_mass_meshed(const sw_design *d, double tol_mm, double *out_kg)
{
    if (!d || !out_kg) return sw__seterr(SW_ERR_INVALID, "sw__parts_mass_meshed: NULL argument");
    *out_kg = NAN;
    pgeo p;
    int st = geo_derive(&p, d, 0);
    if (st) return st;
    return meshed(&p, d, tol_mm, out_kg);
}

int sw_parts_mass(const sw_design *d, double *out_kg)
{
    if (!d || !out_kg) return sw__seterr(SW_ERR_INVALID, "sw_parts_mass: NULL argument");
    *out_kg = NAN;
    pgeo p;
    /* past a failing buildability rule: the solids as designed still have a
     * volume, and an optimizer needs the mass on both sides of the rule's
     * boundary (the margin is its constraint, docs/optimize.md) */
    int st = geo_derive(&p, d, 1);
    if (st && !p.fail_st) return st; /* an invalid design, not a margin */
    char why[900];
    if (st) snprintf(why, sizeof why, "%s", sw_errmsg());
    double vol[SW_PART_KINDS];
    int vst = geo_volumes(&p, vol);
    double kg = vst == SW_OK ? robot_kg(&p, vol, d) : NAN;
    if (isfinite(kg) && kg > 0) {
        *out_kg = kg;
        return SW_OK;
    }
    /* a failing rule the model cannot weigh past: that rule is the reason */
    if (st) return sw__seterr(st, "%s", why);
    /* outside the model's assumptions (rare: a hub as wide as the helix, a
     * pin hole leaving its hood): mesh, at the export's tolerance */
    return meshed(&p, d, 0.01, out_kg);
}

int sw_parts_resolve_mass(sw_design *d, const char *file)
{
    if (!d) return sw__seterr(SW_ERR_INVALID, "sw_parts_resolve_mass: NULL design");
    if (!d->mass_auto) return SW_OK;
    double kg;
    int st = sw_parts_mass(d, &kg);
    if (st) {
        char msg[900]; /* a copy: the message buffer is what sw__seterr writes */
        snprintf(msg, sizeof msg, "%s", sw_errmsg());
        if (file) return sw__seterr(st, "%s: mass_g: auto: %s", file, msg);
        return sw__seterr(st, "mass_g: auto: %s", msg);
    }
    d->mass = kg;
    return SW_OK;
}
