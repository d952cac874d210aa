/* Reading a parts.json manifest back (sw_parts_manifest_load,
 * sidewind/parts.h) through the tolerant JSON reader of base/json_read.h.
 * A file of its own: the export writes the manifest (src/parts/parts.c)
 * and this is the one reader of it, so the report does not parse the
 * export's text itself. */
#include <libfyaml.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "base/internal.h"
#include "base/json_read.h"
#include "sidewind/parts.h"

/* The bounding box and the mesh checks of one part. */
static void load_bbox_checks(sw_parts_manifest_part *q, struct fy_node *n)
{
    struct fy_node *bb = sw__json_get(n, "bbox_mm");
    struct fy_node *mn = sw__json_get(bb, "min"), *mx = sw__json_get(bb, "max");
    if (mn && mx && fy_node_get_type(mn) == FYNT_SEQUENCE && fy_node_get_type(mx) == FYNT_SEQUENCE &&
        fy_node_sequence_item_count(mn) == 3 && fy_node_sequence_item_count(mx) == 3) {
        q->has_bbox = 1;
        for (int k = 0; k < 3; k++) {
            q->bbox_min[k] = sw__json_num_node(fy_node_sequence_get_by_index(mn, k));
            q->bbox_max[k] = sw__json_num_node(fy_node_sequence_get_by_index(mx, k));
            if (!isfinite(q->bbox_min[k]) || !isfinite(q->bbox_max[k])) q->has_bbox = 0;
        }
    }
    struct fy_node *ch = sw__json_get(n, "checks");
    if (!ch || fy_node_get_type(ch) != FYNT_MAPPING) return;
    static const struct {
        const char *key;
        int want; /* the value a printable part has: 1 true, 0 false */
        const char *fail;
    } checks[] = {{"closed", 1, "not closed"},
                  {"manifold", 1, "not 2-manifold"},
                  {"outward", 1, "not outward"},
                  {"self_intersecting", 0, "self-intersecting"},
                  {"positive_volume", 1, "volume not positive"}};
    q->checks_known = 1;
    q->checks_ok = 1;
    for (size_t k = 0; k < sizeof checks / sizeof checks[0]; k++) {
        int v = sw__json_bool(ch, checks[k].key);
        if (v < 0) continue;
        if (v != checks[k].want) {
            q->checks_ok = 0;
            size_t l = strlen(q->checks);
            snprintf(q->checks + l, sizeof q->checks - l, "%s%s", l ? ", " : "", checks[k].fail);
        }
    }
    double deg = sw__json_num(ch, "degenerate_faces");
    if (isfinite(deg) && deg > 0) {
        q->checks_ok = 0;
        size_t l = strlen(q->checks);
        snprintf(q->checks + l, sizeof q->checks - l, "%s%.0f degenerate faces", l ? ", " : "", deg);
    }
}

/* The print pose, the bed room and the segment of one part (issue 15). */
static void load_print(sw_parts_manifest_part *q, struct fy_node *n)
{
    q->segment = (int)sw__json_long(n, "segment", 0);
    struct fy_node *pr = sw__json_get(n, "print");
    q->first_layer_mm2 = sw__json_num(pr, "first_layer_mm2");
    q->overhang_mm2 = sw__json_num(pr, "overhang_mm2");
    q->supports_needed = sw__json_bool(pr, "supports_needed");
    sw__json_str(pr, "pose", q->pose, sizeof q->pose);
    q->bed_room_mm = sw__json_num(sw__json_get(n, "bed"), "room_mm");
}

/* The printer, the rod's split and the margins of the whole export. */
static void load_printer_margins(sw_parts_manifest *p, struct fy_node *r)
{
    sw__json_str(r, "design_sha256", p->design_sha256, sizeof p->design_sha256);
    struct fy_node *bed = sw__json_get(sw__json_get(r, "printer"), "bed_mm");
    for (int k = 0; k < 3; k++) p->bed_mm[k] = NAN;
    if (bed && fy_node_get_type(bed) == FYNT_SEQUENCE && fy_node_sequence_item_count(bed) == 3)
        for (int k = 0; k < 3; k++) p->bed_mm[k] = sw__json_num_node(fy_node_sequence_get_by_index(bed, k));
    struct fy_node *split = sw__json_get(r, "rod_split");
    p->rod_segments = (int)sw__json_long(split, "segments", 0);
    sw__json_str(split, "how_to_join", p->how_to_join, sizeof p->how_to_join);
    struct fy_node *mg = sw__json_get(r, "margins");
    if (!mg || fy_node_get_type(mg) != FYNT_MAPPING) return;
    void *it = NULL;
    struct fy_node_pair *pair;
    while ((pair = fy_node_mapping_iterate(mg, &it))) {
        char name[64];
        if (!sw__json_scalar(fy_node_pair_key(pair), name, sizeof name)) continue;
        char txt[40];
        const char *vs = sw__json_scalar(fy_node_pair_value(pair), txt, sizeof txt);
        if (!vs || !strcmp(vs, "null")) continue; /* a rule that does not apply (+inf) */
        double v = sw__json_num_node(fy_node_pair_value(pair));
        p->n_margins++;
        if (v < 0 || isnan(v)) {
            if (!p->margins_failing++) snprintf(p->first_failing_margin, sizeof p->first_failing_margin, "%s", name);
        }
    }
}

int sw_parts_manifest_load(sw_parts_manifest *p, const char *path)
{
    if (!p || !path) return sw__seterr(SW_ERR_INVALID, "sw_parts_manifest_load: NULL argument");
    memset(p, 0, sizeof *p);
    snprintf(p->path, sizeof p->path, "%s", path);
    snprintf(p->dir, sizeof p->dir, "%s", path);
    char *slash = strrchr(p->dir, '/');
    if (slash) *slash = '\0';
    else snprintf(p->dir, sizeof p->dir, ".");
    char *text;
    size_t len;
    int st = sw__output_read(path, &text, &len);
    if (st) return st;
    sw__json j;
    st = sw__json_open(&j, path, text, len);
    if (st) return st;
    struct fy_node *r = j.root;
    sw__json_str(r, "design", p->design, sizeof p->design);
    sw__json_str(r, "generator", p->generator, sizeof p->generator);
    sw__json_str(r, "format", p->format, sizeof p->format);
    p->tolerance_mm = sw__json_num(r, "tolerance_mm");
    p->angle_deg = sw__json_num(r, "angle_deg");
    p->density = sw__json_num(r, "material_density_g_per_cm3");
    struct fy_node *mass = sw__json_get(r, "mass_g");
    p->printed_g = sw__json_num(mass, "printed");
    p->motor_g = sw__json_num(mass, "motor");
    p->total_g = sw__json_num(mass, "total");
    if (mass && fy_node_get_type(mass) == FYNT_SCALAR) p->total_g = sw__json_num_node(mass);
    load_printer_margins(p, r);
    struct fy_node *bend = sw__json_get(r, "bend");
    p->bend_needed_deg = sw__json_num(bend, "needed_deg");
    p->bend_allowed_deg = sw__json_num(bend, "allowed_deg");
    struct fy_node *parts = sw__json_get(r, "parts");
    if (!parts || fy_node_get_type(parts) != FYNT_SEQUENCE) {
        sw__json_close(&j);
        return sw__seterr(SW_ERR_PARSE, "%s: no \"parts\" list", path);
    }
    void *it = NULL;
    struct fy_node *n;
    while ((n = fy_node_sequence_iterate(parts, &it)) && p->n_parts < SW_PARTS_MAX) {
        sw_parts_manifest_part *q = &p->parts[p->n_parts++];
        sw__json_str(n, "name", q->name, sizeof q->name);
        sw__json_str(n, "file", q->file, sizeof q->file);
        sw__json_str(n, "format", q->format, sizeof q->format);
        if (!q->format[0]) snprintf(q->format, sizeof q->format, "%s", p->format);
        q->count = (int)sw__json_long(n, "count", 1);
        q->plate = sw__json_bool(n, "plate") == 1;
        q->triangles = sw__json_long(n, "triangles", -1);
        q->vertices = sw__json_long(n, "vertices", -1);
        q->volume_mm3 = sw__json_num(n, "volume_mm3");
        q->mass_g = sw__json_num(n, "mass_g");
        load_bbox_checks(q, n);
        load_print(q, n);
    }
    sw__json_close(&j);
    return SW_OK;
}
