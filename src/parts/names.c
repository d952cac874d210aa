/* The parts' names (kinds, file formats and their extensions) and the
 * check of the export options: what every other file of src/parts/ reads,
 * so it sits below them all. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "parts/internal.h"

const char *const part_kind_names[SW_PART_KINDS] = {"rod", "shell", "head_anchor", "tail_anchor"};
const char *const part_format_names[SW_FORMATS] = {"stlb", "stl", "3mf", "obj", "ply"};
const char *const part_format_ids[SW_FORMATS] = {"stlb", "stl", "3mf", "objnomtl", "plyb"};
const char *const part_format_exts[SW_FORMATS] = {".stl", ".stl", ".3mf", ".obj", ".ply"};

const char *sw_part_kind_str(sw_part_kind k) { return (unsigned)k < SW_PART_KINDS ? part_kind_names[k] : NULL; }
const char *sw_part_format_str(sw_part_format f) { return (unsigned)f < SW_FORMATS ? part_format_names[f] : NULL; }
const char *sw_part_format_ext(sw_part_format f) { return (unsigned)f < SW_FORMATS ? part_format_exts[f] : NULL; }

int sw_part_format_from_str(const char *s, sw_part_format *out)
{
    for (int i = 0; s && i < SW_FORMATS; i++)
        if (!strcmp(s, part_format_names[i])) {
            *out = (sw_part_format)i;
            return SW_OK;
        }
    return sw__seterr(SW_ERR_INVALID, "unknown part format '%s' (stlb, stl, 3mf, obj or ply)", s ? s : "(null)");
}

int sw_parts_options_validate(const sw_parts_options *o)
{
    if (!o) return sw__seterr(SW_ERR_INVALID, "parts options are NULL");
    int vst = sw__check_version(o->version, SW_PARTS_OPTIONS_VERSION, "sw_parts_options");
    if (vst) return vst;
    if (!(o->tolerance_mm >= SW_PARTS_TOLERANCE_MIN_MM && o->tolerance_mm <= SW_PARTS_TOLERANCE_MAX_MM))
        return sw__seterr(SW_ERR_RANGE, "chord tolerance %g mm is out of range [%g, %g] mm", o->tolerance_mm,
                          SW_PARTS_TOLERANCE_MIN_MM, SW_PARTS_TOLERANCE_MAX_MM);
    if (!(o->angle_deg >= SW_PARTS_ANGLE_MIN_DEG && o->angle_deg <= SW_PARTS_ANGLE_MAX_DEG))
        return sw__seterr(SW_ERR_RANGE, "angular limit %g deg is out of range [%g, %g] deg", o->angle_deg,
                          SW_PARTS_ANGLE_MIN_DEG, SW_PARTS_ANGLE_MAX_DEG);
    if ((unsigned)o->format >= SW_FORMATS) return sw__seterr(SW_ERR_INVALID, "unknown part format %d", (int)o->format);
    for (int i = 0; i < 3; i++)
        if (!isfinite(o->bed_mm[i]) || o->bed_mm[i] < 0 || o->bed_mm[i] > 1e4)
            return sw__seterr(SW_ERR_RANGE, "bed size %g mm is out of range [0, 10000] mm", o->bed_mm[i]);
    if ((o->bed_mm[0] > 0) != (o->bed_mm[1] > 0))
        return sw__seterr(SW_ERR_RANGE, "give the bed's two sizes (x and y), or neither");
    return SW_OK;
}

