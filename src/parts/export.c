/* The parts' public entry points (sidewind/parts.h): the names of parts
 * and formats, the options, sw_parts_export (all four parts built in
 * parallel, written, the shells laid out on print plates, the manifest
 * parts.json; every file renamed into place together at the end) and
 * sw_parts_mass.  A file of its own: the
 * whole-design jobs and the manifest, above the single parts of build.c
 * and the files of meshfile.c. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <omp.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "parts/internal.h"
#include "parts/slicer.h"
#include "sidewind/text.h"

static int cancelled(const sw_parts_options *o) { return o && o->cancel && *o->cancel; }

/* ------------------------------------------------------------------ */
/* export of a whole design                                            */

static double now_s(void)
{
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}


typedef struct {
    sw_part_kind kind;
    int seg;       /* rod segment 1..N, 0: the whole part */
    char name[32]; /* "rod", "rod_1", "shell", ... */
    double room, turn; /* bed room (mm) and the turn about z it fits at (deg) */
    print_pose pose;   /* the print pose it is written in (orient.c) */
    slicer_settings ss; /* its slicer settings (slicer.c) */
    char cfg[1024];     /* ... as a 3MF's object settings */
    sw_part_mesh mesh;
    sw_mesh_checks chk;
    int st;
    char err[1024];
    double sec;
} job;

static void fill_info(sw_part_info *pi, const char *name, const char *file, const sw_parts_options *o, int count,
                      const sw_part_mesh *m, const sw_mesh_checks *c, const pgeo *p, double sec)
{
    memset(pi, 0, sizeof *pi);
    snprintf(pi->name, sizeof pi->name, "%s", name);
    snprintf(pi->file, sizeof pi->file, "%s", file);
    pi->format = o->format;
    pi->count = count;
    pi->triangles = m->n_tri;
    pi->vertices = m->n_vert;
    pi->volume_mm3 = c->volume_mm3;
    pi->mass_g = c->volume_mm3 * p->density_g_mm3;
    sw_part_mesh_bbox(m, pi->bbox_min_mm, pi->bbox_max_mm);
    pi->checks = *c;
    pi->seconds = sec;
    pi->bed_room_mm = NAN;
}

/* The part on the bed: the room it leaves (x, y turned about z as it fits
 * best, z), and, when it fits only turned, the mesh turned so (rounded as
 * the files hold it and checked again). */
static int fit_bed(job *jb, const pgeo *p, sw_part_format f)
{
    sw_part_mesh *m = &jb->mesh;
    double lo[3], hi[3];
    sw_part_mesh_bbox(m, lo, hi);
    jb->room = fmin(bed_room_points(m->xyz_mm, m->n_vert, 3, p->bed[0], p->bed[1], &jb->turn), p->bed[2] - (hi[2] - lo[2]));
    if (jb->room < 0)
        return sw__seterr(SW_ERR_RANGE,
                          "the %s (%.1f x %.1f x %.1f mm) does not fit the printer's bed (%g x %g x %g mm), not even "
                          "turned: use a larger printer (printer.bed_*_mm, or export's bed)",
                          jb->name, hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], p->bed[0], p->bed[1], p->bed[2]);
    if (jb->turn == 0) return SW_OK;
    double a = jb->turn * SW_DEG, c = cos(a), s = sin(a), cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
    for (size_t i = 0; i < m->n_vert; i++) {
        double x = m->xyz_mm[3 * i] - cx, y = m->xyz_mm[3 * i + 1] - cy;
        m->xyz_mm[3 * i] = file_value(cx + c * x - s * y, f);
        m->xyz_mm[3 * i + 1] = file_value(cy + s * x + c * y, f);
    }
    int st = sw_part_mesh_check(&jb->chk, m);
    if (!st && !jb->chk.ok)
        st = sw__seterr(SW_ERR_INTERNAL, "the %s turned by %g deg to fit the bed fails its check (%s)", jb->name,
                        jb->turn, check_failure(&jb->chk));
    return st;
}

/* All N shells on plates of the bed: a grid of cells 5 mm larger than the shell's footprint as printed. */
static int make_plates(const pgeo *p, const sw_part_mesh *shell, const sw_parts_options *o, int count,
                       sw_part_mesh *plates, int *n_plates, int max_plates)
{
    (void)p;
    double lo[3], hi[3]; /* the shell's footprint in its print pose */
    sw_part_mesh_bbox(shell, lo, hi);
    double Dx = hi[0] - lo[0], Dy = hi[1] - lo[1], cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]);
    double gap = 5.0, cellx = Dx + gap, celly = Dy + gap;
    int cols = o->bed_mm[0] >= Dx ? (int)floor((o->bed_mm[0] - Dx) / cellx) + 1 : 0;
    int rows = o->bed_mm[1] >= Dy ? (int)floor((o->bed_mm[1] - Dy) / celly) + 1 : 0;
    int per = cols * rows;
    if (per == 0)
        return sw__seterr(SW_ERR_RANGE, "the bed (%g x %g mm) is smaller than one shell (%.1f x %.1f mm as printed)",
                          o->bed_mm[0], o->bed_mm[1], Dx, Dy);
    int np = (count + per - 1) / per;
    if (np > max_plates)
        return sw__seterr(SW_ERR_RANGE, "%d shells need %d plates of %g x %g mm; at most %d are written", count, np,
                          o->bed_mm[0], o->bed_mm[1], max_plates);
    for (int k = 0; k < np; k++) {
        int here = count - k * per < per ? count - k * per : per;
        sw_part_mesh *m = &plates[k];
        m->n_vert = shell->n_vert * (size_t)here;
        m->n_tri = shell->n_tri * (size_t)here;
        m->xyz_mm = sw__malloc(3 * m->n_vert * sizeof *m->xyz_mm);
        m->tri = sw__malloc(3 * m->n_tri * sizeof *m->tri);
        if (!m->xyz_mm || !m->tri || m->n_vert > UINT32_MAX) {
            for (int j = 0; j <= k; j++) sw_part_mesh_free(&plates[j]);
            return sw__seterr(SW_ERR_NOMEM, "out of memory for the print plates");
        }
        int used_cols = here < cols ? here : cols, used_rows = (here + cols - 1) / cols;
        for (int i = 0; i < here; i++) {
            double x = (i % cols - 0.5 * (used_cols - 1)) * cellx - cx, y = (i / cols - 0.5 * (used_rows - 1)) * celly - cy;
            size_t vb = shell->n_vert * (size_t)i, tb = shell->n_tri * (size_t)i;
            for (size_t v = 0; v < shell->n_vert; v++) {
                m->xyz_mm[3 * (vb + v)] = file_value(shell->xyz_mm[3 * v] + x, o->format);
                m->xyz_mm[3 * (vb + v) + 1] = file_value(shell->xyz_mm[3 * v + 1] + y, o->format);
                m->xyz_mm[3 * (vb + v) + 2] = shell->xyz_mm[3 * v + 2];
            }
            for (size_t t = 0; t < 3 * shell->n_tri; t++) m->tri[3 * tb + t] = (uint32_t)vb + shell->tri[t];
        }
    }
    *n_plates = np;
    return SW_OK;
}

static void json_part(FILE *f, const sw_part_info *pi, int last)
{
    const sw_mesh_checks *c = &pi->checks;
    fprintf(f, "    {\"name\": ");
    sw_json_string(f, pi->name);
    fprintf(f, ", \"file\": ");
    sw_json_string(f, pi->file);
    fprintf(f, ", \"format\": \"%s\", \"count\": %d, \"plate\": %s,\n", part_format_names[pi->format], pi->count,
            pi->is_plate ? "true" : "false");
    fprintf(f, "     \"triangles\": %zu, \"vertices\": %zu, \"volume_mm3\": %.10g, \"mass_g\": %.6g,\n", pi->triangles,
            pi->vertices, pi->volume_mm3, pi->mass_g);
    fprintf(f, "     \"bbox_mm\": {\"min\": [%.6g, %.6g, %.6g], \"max\": [%.6g, %.6g, %.6g], "
               "\"size\": [%.6g, %.6g, %.6g]},\n",
            pi->bbox_min_mm[0], pi->bbox_min_mm[1], pi->bbox_min_mm[2], pi->bbox_max_mm[0], pi->bbox_max_mm[1],
            pi->bbox_max_mm[2], pi->bbox_max_mm[0] - pi->bbox_min_mm[0], pi->bbox_max_mm[1] - pi->bbox_min_mm[1],
            pi->bbox_max_mm[2] - pi->bbox_min_mm[2]);
    fprintf(f, "     \"checks\": {\"closed\": %s, \"manifold\": %s, \"outward\": %s, \"self_intersecting\": %s, "
               "\"degenerate_faces\": %d, \"positive_volume\": %s, \"components\": %d},\n",
            c->closed ? "true" : "false", c->manifold ? "true" : "false", c->outward ? "true" : "false",
            c->self_intersecting ? "true" : "false", c->degenerate_faces, c->volume_mm3 > 0 ? "true" : "false",
            c->components);
    if (pi->segment) fprintf(f, "     \"segment\": %d,\n", pi->segment);
    if (!pi->is_plate) /* the print pose (orient.c) */
        fprintf(f, "     \"print\": {\"first_layer_mm2\": %.6g, \"overhang_mm2\": %.6g, \"supports_needed\": %s, "
                   "\"pose\": \"%s\"},\n",
                pi->first_layer_mm2, pi->overhang_mm2, pi->supports_needed ? "true" : "false", pi->pose);
    if (pi->print_settings[0]) /* slicer.c: the PrusaSlicer config written beside it */
        fprintf(f, "     \"print_settings\": \"%s\", \"brim_mm\": %.6g, \"brim_estimate_mm2\": %.6g,\n",
                pi->print_settings, pi->brim_mm, pi->brim_estimate_mm2);
    if (isfinite(pi->bed_room_mm))
        fprintf(f, "     \"bed\": {\"room_mm\": %.6g, \"turn_deg\": %.6g},\n", pi->bed_room_mm, pi->bed_turn_deg);
    fprintf(f, "     \"checks_passed\": [");
    int n = 0;
    if (c->closed) fprintf(f, "%s\"closed\"", n++ ? ", " : "");
    if (c->manifold) fprintf(f, "%s\"2-manifold\"", n++ ? ", " : "");
    if (c->outward) fprintf(f, "%s\"outward-oriented\"", n++ ? ", " : "");
    if (!c->self_intersecting) fprintf(f, "%s\"no self-intersections\"", n++ ? ", " : "");
    if (!c->degenerate_faces) fprintf(f, "%s\"no degenerate faces\"", n++ ? ", " : "");
    if (c->volume_mm3 > 0) fprintf(f, "%s\"positive volume\"", n++ ? ", " : "");
    fprintf(f, "]}%s\n", last ? "" : ",");
}

static int write_manifest(const char *dir, const sw_design *d, const sw_parts_options *o, const pgeo *p,
                          const sw_export_result *r, sw__out_set *set)
{
    sw_atomic_file a;
    int st = sw_atomic_open_in(&a, dir, "parts.json");
    if (st) return st;
    FILE *f = a.f;
    const sw_part_geometry *g = &r->geometry;
    fprintf(f, "{\n  \"design\": ");
    sw_json_string(f, d->name);
    fprintf(f, ",\n  \"design_sha256\": \"%s\"", r->design_sha256); /* provenance.c: what is hashed */
    fprintf(f, ",\n  \"generator\": \"sidewind %s\",\n  \"units\": {\"length\": \"mm\", \"mass\": \"g\"},\n",
            sw_version());
    fprintf(f, "  \"tolerance_mm\": %.6g,\n  \"angle_deg\": %.6g,\n  \"format\": \"%s\",\n", o->tolerance_mm,
            o->angle_deg, part_format_names[o->format]);
    fprintf(f, "  \"material_density_g_per_cm3\": %.6g,\n  \"shell_count\": %d,\n", d->density * 1e-3, g->shell_count);
    fprintf(f, "  \"parts\": [\n");
    for (int i = 0; i < r->n_parts; i++) json_part(f, &r->parts[i], i == r->n_parts - 1);
    fprintf(f, "  ],\n");
    fprintf(f, "  \"mass_g\": {\"printed\": %.6g, \"motor\": %.6g, \"total\": %.6g},\n", r->printed_mass_g,
            r->motor_mass_g, r->total_mass_g);
    fprintf(f, "  \"bend\": {\"needed_deg\": %.4f, \"allowed_deg\": %.4f, \"rings_touch_deg\": %.4f, "
               "\"lug_layers_touch_deg\": %.4f, \"end_tilt_deg\": %.4f, \"end_allowed_deg\": %.4f, "
               "\"max_curvature_per_mm\": %.6g},\n",
            g->bend_needed_deg, g->bend_allowed_deg, g->bend_faces_deg, g->bend_layers_deg, g->end_tilt_deg,
            g->end_bend_allowed_deg, g->max_curvature_per_mm);
    fprintf(f, "  \"shell\": {\"pitch_mm\": %.6g, \"print_length_mm\": %.6g, \"outer_diameter_mm\": %.6g, "
               "\"slot_mm\": [%.6g, %.6g], \"web_mm\": %.6g, \"ring_length_mm\": {\"at_pins\": %.6g, \"at_sides\": "
               "%.6g}},\n",
            g->pitch_mm, g->shell_print_length_mm, 2 * g->outer_radius_mm, g->slot_long_mm, g->slot_narrow_mm,
            g->web_mm, g->ring_hinge_mm, g->ring_side_mm);
    fprintf(f, "  \"printer\": {\"bed_mm\": [%.6g, %.6g, %.6g], \"nozzle_mm\": %.6g, \"layer_mm\": %.6g},\n",
            p->bed[0], p->bed[1], p->bed[2], p->nozzle, d->layer_height * MMPM);
    const sw_rod_split *sp = &r->rod_split;
    fprintf(f, "  \"rod_split\": {\"segments\": %d", sp->segments);
    if (sp->segments > 1) {
        fprintf(f, ", \"joint\": \"half-lap, two pins through the lap\", \"joints_s_mm\": [");
        for (int i = 0; i < sp->segments - 1; i++) fprintf(f, "%s%.6g", i ? ", " : "", sp->joint_s_mm[i]);
        fprintf(f, "],\n    \"lap_length_mm\": %.6g, \"pins\": {\"count\": %d, \"diameter_mm\": %.6g, \"hole_mm\": %.6g, "
                   "\"length_mm\": %.6g, \"what\": \"1.75 mm filament, pushed through and trimmed flush\"},\n",
                sp->lap_length_mm, 2 * (sp->segments - 1), sp->pin_diameter_mm, sp->pin_hole_mm, sp->pin_length_mm);
        fprintf(f, "    \"torque_Nm\": %.6g, \"torque_assumed\": %s, \"joint_capacity_Nm\": %.6g, "
                   "\"rod_capacity_Nm\": %.6g, \"allowed_stress_MPa\": %.6g,\n",
                sp->torque_Nm, sp->torque_assumed ? "true" : "false", sp->joint_capacity_Nm, sp->rod_capacity_Nm,
                SW_ROD_JOINT_STRESS_MPA);
        fprintf(f, "    \"how_to_join\": \"lay rod_i's lap on rod_(i+1)'s (the flat faces together), push a pin "
                   "through both holes, trim it flush; join all segments before threading the rod through the "
                   "shells: the joint is no thicker than the rod\"");
    }
    fprintf(f, "},\n");
    fprintf(f, "  \"anchor_holes\": [");
    for (int i = 0; i < p->h.nholes; i++) /* in_use: the hole of the design's slope (to 1e-9 rad, as sw_derived) */
        fprintf(f, "%s{\"slope_deg\": %.6g, \"row\": %d, \"pin_line_mm\": %.6g, \"in_use\": %s}", i ? ", " : "",
                p->h.holes[i] * RAD2DEG, p->h.row[i], p->z_pl0 + p->h.row[i] * p->h.row_step,
                fabs(p->h.holes[i] - d->slope) <= 1e-9 ? "true" : "false");
    fprintf(f, "],\n");
    if (p->labels) fprintf(f, "  \"hole_labels\": {\"engraved\": true, \"depth_mm\": %.6g},\n", label_depth(p));
    else fprintf(f, "  \"hole_labels\": {\"engraved\": false, \"short_mm\": %.6g},\n", p->label_short);
    /* the buildability margins (sw_parts_margins), every one held; null: the rule does not apply */
    fprintf(f, "  \"margins\": {");
    for (int i = 0; i < p->nmg; i++) {
        fprintf(f, "%s\"%s\": ", i ? ", " : "", p->mg[i].name);
        if (isfinite(p->mg[i].value)) fprintf(f, "%.6g", p->mg[i].value);
        else fputs("null", f);
    }
    fprintf(f, "},\n");
    int N = g->shell_count;
    fprintf(f, "  \"hardware\": {\"shell_pins\": {\"count\": %d, \"diameter_mm\": %.6g, \"length_mm\": %.6g}, "
               "\"anchor_pins\": {\"count\": 4, \"diameter_mm\": %.6g, \"length_mm\": %.6g}, "
               "\"motor_screws\": {\"count\": %d, \"diameter_mm\": %.6g}}\n}\n",
            2 * (N - 1), d->pin_diameter * MMPM, p->h.R - p->h.Ri, d->pin_diameter * MMPM, p->h.R_a - p->h.Ri,
            p->screws, d->screw_diameter * MMPM);
    return sw__out_set_finish(set, &a, 1);
}

/* The slicer settings beside each part (slicer.c, computed from the printer
 * and its print stats as it was written), NAME.ini; a plate of shells prints
 * with the shell's. */
static int write_settings(sw_export_result *out, const job *jobs, int nseg, const char *dir, const sw_design *d,
                          sw__out_set *set)
{
    for (int k = 0; k < out->n_parts; k++) {
        sw_part_info *pi = &out->parts[k];
        if (pi->is_plate) { /* after the parts: the shell's settings are known */
            memcpy(pi->print_settings, out->parts[nseg].print_settings, sizeof pi->print_settings);
            pi->brim_mm = out->parts[nseg].brim_mm;
            continue;
        }
        const job *jb = &jobs[k < nseg ? k : k == nseg ? nseg + 2 : k - 1]; /* the manifest's order */
        char label[96];
        parts_file_label(label, sizeof label, d->name, jb->name, out->design_sha256);
        int st = slicer_write_ini(&jb->ss, dir, jb->name, pi->file, label, set);
        if (st) return st;
        snprintf(pi->print_settings, sizeof pi->print_settings, "%s.ini", jb->name);
        pi->brim_mm = jb->ss.brim_mm;
        pi->brim_estimate_mm2 = jb->ss.brim_estimate_mm2;
    }
    return SW_OK;
}

int sw_parts_export(sw_export_result *out, const sw_design *d, const char *dir, const sw_parts_options *o)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_parts_export: out is NULL");
    memset(out, 0, sizeof *out);
    if (!d || !dir || !*dir) return sw__seterr(SW_ERR_INVALID, "sw_parts_export: NULL argument");
    sw_parts_options def = SW_PARTS_OPTIONS_INIT;
    if (!o) o = &def;
    double t0 = now_s();
    int st = sw_parts_options_validate(o);
    if (st) return st;
    if ((st = parts_design_sha256(d, out->design_sha256))) return st; /* the design as given, before the bed */
    /* the bed given in the options overrides the design's printer */
    sw_design db = *d;
    if (o->bed_mm[0] > 0) db.bed_x = o->bed_mm[0] / MMPM, db.bed_y = o->bed_mm[1] / MMPM;
    if (o->bed_mm[2] > 0) db.bed_z = o->bed_mm[2] / MMPM;
    d = &db;
    pgeo p;
    st = geo_derive(&p, d, 0);
    out->geometry = p.g;
    if (st) return st;
    for (int k = 0; k < 3; k++) out->bed_mm[k] = p.bed[k];
    out->rod_split = p.split;
    if ((st = sw__mkdir_p(dir))) return st;
    /* every file under its temporary name until all are written: then all
     * renamed together (an old export there stays whole until then, and
     * whole if anything fails) */
    sw__out_set *set = NULL;
    if ((st = sw__out_set_new(&set))) return st;
    /* the rod (or its segments) first: it is the largest */
    job jobs[SW_ROD_MAX_SEGMENTS + 3];
    memset(jobs, 0, sizeof jobs);
    int nseg = p.nseg, njobs = nseg + 3;
    for (int i = 0; i < nseg; i++) {
        jobs[i].kind = SW_PART_ROD;
        jobs[i].seg = nseg > 1 ? i + 1 : 0;
    }
    jobs[nseg].kind = SW_PART_HEAD_ANCHOR;
    jobs[nseg + 1].kind = SW_PART_TAIL_ANCHOR;
    jobs[nseg + 2].kind = SW_PART_SHELL;
    for (int i = 0; i < njobs; i++)
        if (jobs[i].seg) snprintf(jobs[i].name, sizeof jobs[i].name, "rod_%d", jobs[i].seg);
        else snprintf(jobs[i].name, sizeof jobs[i].name, "%s", part_kind_names[jobs[i].kind]);
    const char *ext = part_format_exts[o->format];
    double layer_mm = d->layer_height > 0 ? d->layer_height * MMPM : 0.2; /* printer.layer_mm */
    int nth = omp_get_max_threads() < 4 ? omp_get_max_threads() : 4;
#pragma omp parallel for schedule(dynamic, 1) num_threads(nth)
    for (int i = 0; i < njobs; i++) {
        job *jb = &jobs[i];
        double ts = now_s();
        if (cancelled(o)) {
            jb->st = sw__seterr(SW_ERR_IO, "interrupted");
        } else {
            jb->st = jb->seg ? build_checked_segment(&p, jb->seg, o, 1, &jb->mesh, &jb->chk)
                             : build_checked(&p, jb->kind, o, 1, &jb->mesh, &jb->chk);
            if (!jb->st) /* turned to its print pose first: the bed sees that footprint */
                jb->st = orient_part(&jb->pose, &jb->mesh, &jb->chk, layer_mm, p.bed[2]);
            if (!jb->st) jb->st = fit_bed(jb, &p, o->format);
            if (!jb->st) jb->st = slicer_settings_for(&jb->ss, &jb->mesh, &jb->pose.s, &p, layer_mm);
            if (!jb->st && slicer_3mf_metadata(&jb->ss, jb->cfg, sizeof jb->cfg) < 0)
                jb->st = sw__seterr(SW_ERR_INTERNAL, "the %s's slicer settings are too long", jb->name);
            if (!jb->st && cancelled(o)) jb->st = sw__seterr(SW_ERR_IO, "interrupted");
            if (!jb->st) {
                char fp[4200];
                snprintf(fp, sizeof fp, "%s/%s%s", dir, jb->name, ext);
                char label[96];
                parts_file_label(label, sizeof label, d->name, jb->name, out->design_sha256);
                jb->st = mesh_write_configured(&jb->mesh, fp, o->format, label, jb->cfg, set);
            }
        }
        if (jb->st) snprintf(jb->err, sizeof jb->err, "%s", sw_errmsg());
        jb->sec = now_s() - ts;
    }
    if (cancelled(o)) {
        st = sw__seterr(SW_ERR_IO, "interrupted");
        goto done;
    }
    for (int i = 0; i < njobs; i++)
        if (jobs[i].st) {
            st = sw__seterr(jobs[i].st, "%s", jobs[i].err);
            goto done;
        }
    int N = p.g.shell_count;
    for (int k = 0; k < njobs; k++) { /* manifest order: rod (segments), shell, head, tail */
        const job *jb = &jobs[k < nseg ? k : k == nseg ? nseg + 2 : k - 1];
        char file[64];
        snprintf(file, sizeof file, "%s%s", jb->name, ext);
        sw_part_info *pi = &out->parts[out->n_parts++];
        fill_info(pi, jb->name, file, o, jb->kind == SW_PART_SHELL ? N : 1, &jb->mesh, &jb->chk, &p, jb->sec);
        pi->segment = jb->seg;
        pi->bed_room_mm = jb->room;
        pi->bed_turn_deg = jb->turn;
        pi->first_layer_mm2 = jb->pose.s.first_layer_mm2;
        pi->overhang_mm2 = jb->pose.s.overhang_mm2;
        pi->supports_needed = jb->pose.s.supports_needed;
        orient_describe(pi->pose, sizeof pi->pose, &jb->pose);
        out->printed_mass_g += pi->mass_g * pi->count;
    }
    if (o->bed_mm[0] > 0) {
        sw_part_mesh plates[SW_PARTS_MAX];
        int np = 0;
        memset(plates, 0, sizeof plates);
        if ((st = make_plates(&p, &jobs[nseg + 2].mesh, o, N, plates, &np, SW_PARTS_MAX - njobs))) goto done;
        for (int k = 0; k < np && !st; k++) {
            double ts = now_s();
            sw_mesh_checks c;
            if (cancelled(o)) st = sw__seterr(SW_ERR_IO, "interrupted");
            if (!st) st = sw_part_mesh_check(&c, &plates[k]);
            if (!st && !c.ok)
                st = sw__seterr(SW_ERR_INTERNAL, "shell plate %d fails its check (%s)", k + 1, check_failure(&c));
            char name[32], file[64], fp[4200];
            snprintf(name, sizeof name, "shell_plate_%d", k + 1);
            snprintf(file, sizeof file, "%s%s", name, ext);
            snprintf(fp, sizeof fp, "%s/%s", dir, file);
            char label[96];
            parts_file_label(label, sizeof label, d->name, name, out->design_sha256);
            if (!st) st = mesh_write_configured(&plates[k], fp, o->format, label, jobs[nseg + 2].cfg, set); /* the shell's */
            if (!st) {
                sw_part_info *pi = &out->parts[out->n_parts++];
                fill_info(pi, name, file, o, 1, &plates[k], &c, &p, now_s() - ts);
                pi->is_plate = 1;
            }
        }
        for (int k = 0; k < np; k++) sw_part_mesh_free(&plates[k]);
        if (st) goto done;
    }
    out->motor_mass_g = p.motor_mass_g;
    out->hole_labels = p.labels;
    out->label_short_mm = p.labels ? 0.0 : p.label_short;
    out->total_mass_g = out->printed_mass_g + out->motor_mass_g;
    if (cancelled(o)) {
        st = sw__seterr(SW_ERR_IO, "interrupted");
        goto done;
    }
    if ((st = write_settings(out, jobs, nseg, dir, d, set))) goto done;
    out->seconds = now_s() - t0;
    if ((st = write_manifest(dir, d, o, &p, out, set))) goto done;
    st = sw__out_set_publish(set); /* after the last check for an interruption */
done:
    sw__out_set_free(set); /* on a failure: every temporary file removed, the folder as it was */
    for (int i = 0; i < njobs; i++) sw_part_mesh_free(&jobs[i].mesh);
    out->seconds = now_s() - t0;
    return st;
}
