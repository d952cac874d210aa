/* Test helper for the CLI tests (SW_STEADY_CHECK): one sw_steady_solve()
 * straight from the library, its moments printed exactly, so that a test
 * can compare what `sidewind eval --json` and `sweep --csv` print with the
 * library's own value.
 *
 *   steady_check [DESIGN.yaml] [--terrain PRESET|FILE] [--slope DEG] [--rps X]
 *
 * prints one JSON object: status (the sw_status), converged, stuck,
 * roll_moment_Nm, yaw_moment_Nm (%.17g, null for NaN), mass_kg,
 * shell_diameter_m.  Exit 0 when it printed, 2 on bad arguments. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sidewind/sidewind.h"

static void num(const char *key, double v, const char *sep)
{
    if (isnan(v)) printf("\"%s\": null%s", key, sep);
    else printf("\"%s\": %.17g%s", key, v, sep);
}

int main(int argc, char **argv)
{
    sw_design d;
    sw_terrain t;
    sw_design_default(&d);
    sw_terrain_default(&t);
    for (int i = 1; i < argc; i++) {
        const char *o = argv[i], *val = i + 1 < argc ? argv[i + 1] : NULL;
        int st = SW_OK;
        if (!strcmp(o, "--terrain") && val) {
            st = strchr(val, '/') || strchr(val, '.') ? sw_terrain_load(&t, val) : sw_terrain_preset(&t, val);
            i++;
        } else if (!strcmp(o, "--slope") && val) {
            st = sw_design_set(&d, "anchor.slope_deg", atof(val));
            i++;
        } else if (!strcmp(o, "--rps") && val) {
            st = sw_design_set(&d, "motor.speed_rps", atof(val));
            i++;
        } else if (o[0] != '-') {
            st = sw_design_load(&d, o);
        } else {
            fprintf(stderr, "steady_check: bad argument '%s'\n", o);
            return 2;
        }
        if (st) {
            fprintf(stderr, "steady_check: %s\n", sw_errmsg());
            return 2;
        }
    }
    sw_model_options opt = SW_MODEL_OPTIONS_INIT;
    sw_steady_result r;
    int st = sw_steady_solve(&r, &d, &t, &opt);
    printf("{\"status\": %d, \"converged\": %s, \"stuck\": %s, ", st, r.converged ? "true" : "false",
           r.stuck ? "true" : "false");
    num("roll_moment_Nm", r.roll_moment, ", ");
    num("yaw_moment_Nm", r.yaw_moment, ", ");
    num("mass_kg", d.mass, ", ");
    num("shell_diameter_m", d.shell_diameter, "}\n");
    return 0;
}
