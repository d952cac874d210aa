/* sidewind force: the DRFM force on a rigid triangulated body in sand (the
 * classic 3D-RFT calculator), read from STL or any mesh format assimp reads.  Lengths in --units (mesh, surface height,
 * origin; velocity in units per second), angular velocity in rad/s about the
 * origin; results in SI. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "cli/cli.h"

static const char force_usage[] =
    "usage: sidewind force MESH [options]\n"
    "\n"
    "DRFM force on a rigid body (a triangle mesh, outward winding) moving in sand\n"
    "whose free surface is the plane z = Z (z up).\n"
    "\n"
    "MESH: binary or ASCII STL (recognised by its content, whatever the name), or,\n"
    "by its extension, any format assimp reads (tested: .obj .ply .off .3mf; also\n"
    ".amf .gltf .glb .dae .fbx .3ds ...): polygons split into triangles, scene\n"
    "transforms applied, coordinates in --units whatever unit the file declares.\n"
    "\n"
    "options:\n"
    "  --units mm|cm|m        unit of the mesh, Z, origin and velocity (default mm)\n"
    "  --surface-z Z          height of the sand surface (default 0)\n"
    "  --velocity vx,vy,vz    velocity of the origin, units/s (default 0,0,-1: down)\n"
    "  --omega wx,wy,wz       angular velocity about the origin, rad/s (default 0,0,0)\n"
    "  --origin x,y,z         reference point of the motion and the moment (default 0,0,0)\n"
    "  --terrain NAME|FILE    terrain preset or file (default glass-beads-1mm)\n"
    "  --wall-friction        grazing faces: wall friction instead of the edgewise DRFM shear\n"
    "                         (the evaluator's anchor treatment; default: the paper's formula)\n"
    "  --json                 print one JSON object\n"
    "  -h, --help             this help\n"
    "\n"
    "Output: force (N), moment about the origin (N m), mechanical power -sum dF.v (W),\n"
    "elements carrying force / triangles.\n";

/* Value of option `name` at argv[*i] ("--name value"; main() has split
 * "--name=value").
 * Returns 1 if argv[*i] is this option (value in *val, NULL if missing),
 * 0 otherwise. */
static int opt_value(int argc, char **argv, int *i, const char *name, const char **val)
{
    const char *a = argv[*i];
    if (strcmp(a, name) != 0) return 0;
    *val = (*i + 1 < argc) ? argv[++*i] : NULL;
    return 1;
}

int cmd_force(int argc, char **argv)
{
    const char *mesh_path = NULL, *units = "mm", *terrain = NULL;
    const char *s_surface = NULL, *s_vel = NULL, *s_omega = NULL, *s_origin = NULL;
    int json = 0, no_more_opts = 0;
    sw_mesh_force_options fo = SW_MESH_FORCE_OPTIONS_INIT;

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = NULL;
        if (!no_more_opts && a[0] == '-' && a[1] != '\0') {
            if (!strcmp(a, "--")) {
                no_more_opts = 1;
                continue;
            }
            if (cli_is_help(a)) {
                fputs(force_usage, stdout);
                return CLI_OK;
            }
            if (!strcmp(a, "--json")) {
                json = 1;
                continue;
            }
            if (!strcmp(a, "--wall-friction")) {
                fo.wall_friction = 1;
                continue;
            }
            static const char *const names[] = {"--units", "--surface-z", "--velocity", "--omega",
                                                "--origin", "--terrain"};
            const char **slots[] = {&units, &s_surface, &s_vel, &s_omega, &s_origin, &terrain};
            int hit = 0;
            for (size_t k = 0; k < sizeof names / sizeof names[0] && !hit; k++) {
                if (opt_value(argc, argv, &i, names[k], &v)) {
                    hit = 1;
                    if (!v || !*v)
                        return cli_fail(CLI_INPUT, "force: option %s needs a value (see 'sidewind force --help')",
                                        names[k]);
                    *slots[k] = v;
                }
            }
            if (!hit)
                return cli_fail(CLI_INPUT, "force: unknown option '%s' (see 'sidewind force --help')", a);
            continue;
        }
        if (mesh_path)
            return cli_fail(CLI_INPUT, "force: one mesh file expected, got '%s' and '%s'", mesh_path, a);
        mesh_path = a;
    }
    if (!mesh_path)
        return cli_fail(CLI_INPUT, "force: no mesh file given (usage: sidewind force MESH [options])");

    double scale;
    if (!strcmp(units, "mm"))
        scale = 1e-3;
    else if (!strcmp(units, "cm"))
        scale = 1e-2;
    else if (!strcmp(units, "m"))
        scale = 1.0;
    else
        return cli_fail(CLI_INPUT, "force: --units '%s' is not one of mm, cm, m", units);

    double surface = 0, vel[3] = {0, 0, -1}, omega[3] = {0, 0, 0}, origin[3] = {0, 0, 0};
    if (s_surface && cli_parse_double(s_surface, &surface))
        return cli_fail(CLI_INPUT, "force: --surface-z '%s' is not a finite number", s_surface);
    if (s_vel && cli_parse_vec(s_vel, vel, 3))
        return cli_fail(CLI_INPUT, "force: --velocity '%s' is not three finite numbers vx,vy,vz", s_vel);
    if (s_omega && cli_parse_vec(s_omega, omega, 3))
        return cli_fail(CLI_INPUT, "force: --omega '%s' is not three finite numbers wx,wy,wz", s_omega);
    if (s_origin && cli_parse_vec(s_origin, origin, 3))
        return cli_fail(CLI_INPUT, "force: --origin '%s' is not three finite numbers x,y,z", s_origin);

    if (cli_parse_only) return CLI_OK;
    sw_terrain t;
    int code = cli_load_terrain(&t, terrain);
    if (code) return code;

    sw_mesh mesh;
    int st = sw_mesh_load_stl(&mesh, mesh_path, scale);
    if (st) return cli_fail_status(st);

    sw_rigid_motion mo;
    for (int k = 0; k < 3; k++) {
        mo.velocity[k] = vel[k] * scale;
        mo.omega[k] = omega[k];
        mo.origin[k] = origin[k] * scale;
    }
    sw_body_force bf;
    st = sw_mesh_force_ex(&bf, &mesh, &mo, &t, surface * scale, &fo);
    size_t ntri = mesh.n_tri;
    sw_mesh_free(&mesh);
    if (st) return cli_fail_status(st);

    if (json) {
        printf("{\"force_N\":[%.10g,%.10g,%.10g],\"moment_Nm\":[%.10g,%.10g,%.10g],\"power_W\":%.10g,"
               "\"elements_active\":%zu,\"elements_total\":%zu,\"terrain\":",
               bf.force[0], bf.force[1], bf.force[2], bf.moment[0], bf.moment[1], bf.moment[2], bf.power,
               bf.elements_active, bf.elements_total);
        sw_json_string(stdout, t.name);
        fputs(",\"units\":", stdout);
        sw_json_string(stdout, units);
        printf(",\"wall_friction\":%s", fo.wall_friction ? "true" : "false");
        fputs("}\n", stdout);
    } else {
        printf("mesh:      %s (%zu triangles, %s)\n", mesh_path, ntri, units);
        printf("terrain:   %s%s\n", t.name, fo.wall_friction ? " (grazing faces: wall friction)" : "");
        printf("surface:   z = %g %s; velocity (%g, %g, %g) %s/s, omega (%g, %g, %g) rad/s about (%g, %g, %g) %s\n",
               surface, units, vel[0], vel[1], vel[2], units, omega[0], omega[1], omega[2], origin[0],
               origin[1], origin[2], units);
        printf("force:     %12.6g %12.6g %12.6g  N\n", bf.force[0], bf.force[1], bf.force[2]);
        printf("moment:    %12.6g %12.6g %12.6g  N m (about the origin)\n", bf.moment[0], bf.moment[1],
               bf.moment[2]);
        printf("power:     %12.6g  W\n", bf.power);
        printf("elements:  %zu active of %zu\n", bf.elements_active, bf.elements_total);
    }
    return cli_stdout_check(CLI_OK);
}
