/* sidewind export: the printable parts of a design (library: sidewind/parts.h). */
#define _POSIX_C_SOURCE 200809L

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli/cli.h"
#include "sidewind/parts.h"

static const char export_usage[] =
    "usage: sidewind export [DESIGN] [--set KEY=VALUE]... [-o DIR] [--format stlb|stl|3mf|obj|ply]\n"
    "                       [--tolerance MM] [--angle DEG] [--bed XxY[xZ]] [--json]\n"
    "Mesh the printable parts of a design (default: the embedded huang2023): the helix rod,\n"
    "the body shell (printed N times), the head anchor (motor mount) and the tail anchor\n"
    "(journal bearing).  Every mesh is checked (closed 2-manifold, outward, no\n"
    "self-intersections, positive volume), checked against the printer's bed (the design's\n"
    "printer: section) and written into DIR (default export/<design name>/) with the\n"
    "manifest parts.json, all files replaced together when all are written.  A rod longer\n"
    "than the bed is written in segments (rod_1, rod_2, ...) joined by pinned half-laps; a\n"
    "part that fits no bed is an error.\n"
    "  --set KEY=VALUE   set a design key as a design file would (rod.coils=3; repeatable,\n"
    "                    after the file, the last setting of a key wins); design_sha256 in\n"
    "                    parts.json is the hash of the design as set\n"
    "  -o DIR            output folder\n"
    "  --format F        stlb (binary STL, default), stl (ASCII), 3mf, obj, ply (binary)\n"
    "  --tolerance MM    chord tolerance on curved surfaces (default 0.01)\n"
    "  --angle DEG       angular limit: largest arc one facet spans (default 10)\n"
    "  --bed XxY[xZ]     the printer's bed (and height), mm, instead of the design's printer;\n"
    "                    also lays all shells out on print plates of it (e.g. 250x210x210)\n"
    "  --json            print the manifest instead of the summary\n"
    "Exit 2 for a design the parts cannot be built from (with the reason), 1 when meshing or\n"
    "writing fails, 130 when interrupted (nothing is written: an old export there stays).\n";

/* XxY or XxYxZ, mm, each > 0 (Z 0 when not given: the design's) */
static int parse_bed(const char *s, double bed[3])
{
    if (!s) return -1;
    char buf[64];
    snprintf(buf, sizeof buf, "%s", s);
    int n = 1;
    for (char *p = buf; *p; p++)
        if (*p == 'x' || *p == 'X') *p = ',', n++;
    bed[2] = 0;
    if (n < 2 || n > 3 || cli_parse_vec(buf, bed, n)) return -1;
    for (int i = 0; i < n; i++)
        if (!(bed[i] > 0)) return -1;
    return 0;
}

/* The printer and, for a split rod, its joints and how to join them. */
static void print_printer_and_split(const sw_design *d, const sw_export_result *r)
{
    printf("  printer        bed %g x %g x %g mm, %g mm nozzle, %g mm layers; every part fits\n", r->bed_mm[0],
           r->bed_mm[1], r->bed_mm[2], d->nozzle * 1e3, d->layer_height * 1e3);
    const sw_rod_split *sp = &r->rod_split;
    if (sp->segments < 2) return;
    printf("  rod joints     %d segments, %d half-lap joint%s (%.3g mm laps), each held by 2 pins of %.3g mm filament\n"
           "                 (holes %.3g mm, trimmed flush at %.3g mm): lay each lap on the next, push the pins through,\n"
           "                 then thread the joined rod through the shells as one\n",
           sp->segments, sp->segments - 1, sp->segments > 2 ? "s" : "", sp->lap_length_mm, sp->pin_diameter_mm,
           sp->pin_hole_mm, sp->pin_length_mm);
    printf("  rod torque     the joints hold %.3g N m (the whole rod %.3g N m) at %g MPa in PLA;\n"
           "                 checked for %.3g N m%s\n",
           sp->joint_capacity_Nm, sp->rod_capacity_Nm, SW_ROD_JOINT_STRESS_MPA, sp->torque_Nm,
           sp->torque_assumed ? " (assumed: the motor has no torque line)"
                              : " (the motor's torque at its speed, from motor.stall_torque_Nm)");
}

/* Which slope hole the end shells are pinned in, and the buildability
 * margins nearest their limits (sw_parts_margins). */
static void print_holes_and_margins(const sw_design *dd, const sw_part_geometry *g, const sw_export_result *r)
{
    /* the margins of the export: the bed it checked the parts against */
    sw_design dv = *dd;
    const sw_design *d = &dv;
    dv.bed_x = r->bed_mm[0] * 1e-3;
    dv.bed_y = r->bed_mm[1] * 1e-3;
    dv.bed_z = r->bed_mm[2] * 1e-3;
    int use = -1;
    char holes[160] = "";
    size_t used = 0;
    for (int i = 0; i < d->n_slope_holes && used < sizeof holes; i++) {
        used += (size_t)snprintf(holes + used, sizeof holes - used, "%s%g", i ? ", " : "", d->slope_holes[i] / SW_Q_DEG);
        if (fabs(d->slope_holes[i] - d->slope) <= 1e-9) use = i;
    }
    if (use >= 0)
        printf("  anchors        the end shells pinned in the %g deg hole (row %d; holes %s deg)\n",
               d->slope_holes[use] / SW_Q_DEG, g->hole_row[use], holes);
    else
        printf("  anchors        the design's slope %g deg is none of the holes (%s deg)\n", d->slope / SW_Q_DEG, holes);
    if (r->hole_labels) printf("                 each hole's angle engraved on the plate's rear face (ticks in order)\n");
    else
        printf("                 the holes are not labelled on the part: the labels lack %.2f mm of room\n",
               r->label_short_mm);
    sw_parts_margin m[SW_PARTS_MAX_MARGINS];
    size_t n;
    if (sw_parts_margins(d, m, SW_PARTS_MAX_MARGINS, &n, NULL) != SW_OK || n == 0) return;
    int a = -1, b = -1; /* the two least finite margins with a unit */
    for (int i = 0; i < (int)n; i++) {
        if (!isfinite(m[i].value) || !*m[i].unit) continue;
        if (a < 0 || m[i].value < m[a].value) b = a, a = i;
        else if (b < 0 || m[i].value < m[b].value) b = i;
    }
    printf("  margins        %zu rules hold (parts.json \"margins\")", n);
    if (a >= 0) printf("; the least: %s %.3g %s", m[a].name, m[a].value, m[a].unit);
    if (b >= 0) printf(", %s %.3g %s", m[b].name, m[b].value, m[b].unit);
    putchar('\n');
}

int cmd_export(int argc, char **argv)
{
    const char *design = NULL, *dir = NULL;
    int json = 0, c;
    sw_parts_options o = SW_PARTS_OPTIONS_INIT;
    cli_sets sets = {.n = 0};
    for (int i = 1; i < argc; i++) {
        char *a = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
#define TAKE()                                                                 \
    do {                                                                       \
        if (!val) return cli_missing_value("export", a);                      \
        i++;                                                               \
    } while (0)
        if (cli_is_help(a)) {
            fputs(export_usage, stdout);
            return CLI_OK;
        } else if (!strcmp(a, "-o") || !strcmp(a, "--output")) {
            TAKE();
            dir = val;
        } else if (!strcmp(a, "--format")) {
            TAKE();
            char low[16]; /* STL, 3MF as well as stl, 3mf */
            size_t n = 0;
            for (; val[n] && n + 1 < sizeof low; n++) low[n] = (char)tolower((unsigned char)val[n]);
            low[n] = '\0';
            if (val[n] || sw_part_format_from_str(low, &o.format)) {
                sw_part_format_from_str(val, &o.format); /* the library's message, of the text given */
                return cli_fail_status(SW_ERR_INVALID);
            }
        } else if (!strcmp(a, "--tolerance")) {
            TAKE();
            if (cli_parse_double(val, &o.tolerance_mm)) return cli_fail(CLI_INPUT, "--tolerance needs a number (mm)");
        } else if (!strcmp(a, "--angle")) {
            TAKE();
            if (cli_parse_double(val, &o.angle_deg)) return cli_fail(CLI_INPUT, "--angle needs a number (deg)");
        } else if (!strcmp(a, "--bed")) {
            TAKE();
            if (parse_bed(val, o.bed_mm))
                return cli_fail(CLI_INPUT, "--bed needs the bed's size as XxY or XxYxZ in mm, e.g. 250x210 or 250x210x210");
        } else if (!strcmp(a, "--json")) {
            json = 1;
        } else if ((c = cli_opt_set(&sets, argc, argv, &i)) >= 0) {
            if (c) return c;
        } else if (a[0] == '-' && a[1]) {
            return cli_fail(CLI_INPUT, "export: unknown option '%s' (see sidewind export --help)", a);
        } else if (!design) {
            design = a;
        } else {
            return cli_fail(CLI_INPUT, "export: more than one design given ('%s')", a);
        }
#undef TAKE
    }
    int st = sw_parts_options_validate(&o);
    if (st) return cli_fail_status(st);
    if (cli_parse_only) return CLI_OK;
    sw_design d;
    int rc = cli_load_design_sets(&d, design, &sets);
    if (rc) return rc;
    char def[sizeof d.name + 16];
    if (!dir) {
        const char *n = d.name[0] && !strchr(d.name, '/') && strcmp(d.name, ".") && strcmp(d.name, "..") ? d.name : "design";
        snprintf(def, sizeof def, "export/%s", n);
        dir = def;
    }
    o.cancel = &cli_interrupted;
    cli_catch_signals(CLI_SIG_RESTART); /* a second one ends it at once */
    sw_export_result *r = malloc(sizeof *r);
    if (!r) return cli_fail(CLI_RUNTIME, "out of memory");
    st = sw_parts_export(r, &d, dir, &o);
    if (st) {
        int code = cli_interrupted ? CLI_INTERRUPTED : (st == SW_ERR_IO || !sw_status_is_input_error(st)) ? CLI_RUNTIME : CLI_INPUT;
        if (cli_interrupted && !strcmp(sw_errmsg(), "interrupted")) /* all files or none: an old export stays */
            cli_fail(code, "interrupted: nothing written in %s/", dir);
        else
            cli_fail(code, "%s", sw_errmsg());
        free(r);
        return code;
    }
    if (json) {
        char path[4200];
        snprintf(path, sizeof path, "%s/parts.json", dir);
        FILE *f = fopen(path, "r");
        if (!f) {
            free(r);
            return cli_fail(CLI_RUNTIME, "cannot read %s", path);
        }
        char buf[8192];
        size_t n;
        while ((n = fread(buf, 1, sizeof buf, f)) > 0) fwrite(buf, 1, n, stdout);
        fclose(f);
        free(r);
        return CLI_OK;
    }
    const sw_part_geometry *g = &r->geometry;
    printf("design %s: %d files in %s/ (%s, tolerance %g mm, %g deg), manifest parts.json\n", d.name, r->n_parts,
           dir, sw_part_format_str(o.format), o.tolerance_mm, o.angle_deg);
    /* layer 1 / overhang: the print pose's first-layer and >45 deg overhang areas, mm^2 (parts.json "print") */
    printf("  %-14s %-20s %5s %9s %12s %8s %9s %9s %8s  %s\n", "part", "file", "count", "triangles", "volume mm^3",
           "mass g", "layer 1", "overhang", "supports", "size mm");
    int all_ok = 1;
    for (int i = 0; i < r->n_parts; i++) {
        const sw_part_info *p = &r->parts[i];
        char l1[16] = "-", ov[16] = "-";
        if (!p->is_plate) snprintf(l1, sizeof l1, "%.1f", p->first_layer_mm2), snprintf(ov, sizeof ov, "%.1f", p->overhang_mm2);
        printf("  %-14s %-20s %5d %9zu %12.1f %8.2f %9s %9s %8s  %.1f x %.1f x %.1f\n", p->name, p->file, p->count,
               p->triangles, p->volume_mm3, p->mass_g, l1, ov, p->is_plate ? "-" : p->supports_needed ? "yes" : "no",
               p->bbox_max_mm[0] - p->bbox_min_mm[0], p->bbox_max_mm[1] - p->bbox_min_mm[1],
               p->bbox_max_mm[2] - p->bbox_min_mm[2]);
        all_ok &= p->checks.ok;
    }
    /* the PrusaSlicer settings written beside each part (parts.json "print_settings") */
    printf("  slicer        ");
    for (int i = 0, n = 0; i < r->n_parts; i++) {
        const sw_part_info *p = &r->parts[i];
        if (p->is_plate || !p->print_settings[0]) continue;
        char brim[24] = "no brim";
        if (p->brim_mm > 0) snprintf(brim, sizeof brim, "brim %g mm", p->brim_mm);
        if (n && n % 2 == 0) printf(";\n                "); /* two a line */
        printf("%s %s: %s%s", n % 2 ? ";" : "", p->print_settings, brim, p->supports_needed ? ", supports" : "");
        n++;
    }
    putchar('\n');
    printf("  bend           %.2f deg needed between shells, %.2f allowed (rings touch at %.2f, lug layers at %.2f);\n"
           "                 end shells tilt %.2f deg, the anchor joints allow %.2f\n",
           g->bend_needed_deg, g->bend_allowed_deg, g->bend_faces_deg, g->bend_layers_deg, g->end_tilt_deg,
           g->end_bend_allowed_deg);
    print_holes_and_margins(&d, g, r);
    print_printer_and_split(&d, r);
    printf("  mass           printed %.1f g + motor %.1f g = %.1f g (of these meshes; mass_g: auto uses the volume model)\n", r->printed_mass_g,
           r->motor_mass_g, r->total_mass_g);
    printf("  hardware       %d pins %.3g mm x %.3g mm for the shells, 4 pins %.3g mm x %.3g mm for the anchors\n",
           2 * (g->shell_count - 1), g->pin_hole_mm - d.clearance * 1e3, g->outer_radius_mm - g->inner_radius_mm,
           g->pin_hole_mm - d.clearance * 1e3, g->anchor_pin_length_mm);
    printf("  checks         %s\n", all_ok ? "every mesh closed, 2-manifold, outward, no self-intersections, positive volume"
                                           : "FAILED");
    printf("  time           %.2f s\n", r->seconds);
    free(r);
    return CLI_OK;
}
