/* mass_g: auto resolved where a design is evaluated (the loaders of the
 * model only mark it, so that loading a design never meshes parts). */
#include <stddef.h>
#include <stdio.h>

#include "base/internal.h"
#include "sidewind/parts.h"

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
