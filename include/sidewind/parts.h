/* sidewind: printable parts of a design (issue 3).
 *
 * Four parts: the helix rod, the body shell (printed N times), the head
 * anchor (motor mount) and the tail anchor (journal bearing), meshed from
 * the design's dimensions, combined with CGAL Boolean operations, checked
 * (closed oriented 2-manifold, no self-intersection, positive volume) and
 * written through assimp as STL, 3MF, OBJ or PLY.  docs/parts.md describes
 * every part, its frame and the choices behind it.
 *
 * Units: part meshes, files and every field below are in mm, degrees and
 * grams (the names say so); designs stay SI. */
#ifndef SIDEWIND_PARTS_H
#define SIDEWIND_PARTS_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#include "design.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef enum {
    SW_PART_ROD = 0,
    SW_PART_SHELL = 1,
    SW_PART_HEAD_ANCHOR = 2,
    SW_PART_TAIL_ANCHOR = 3,
    SW_PART_KINDS = 4
} sw_part_kind;

/* "rod", "shell", "head_anchor", "tail_anchor" (NULL for other values). */
const char *sw_part_kind_str(sw_part_kind k);

typedef enum {
    SW_FORMAT_STLB = 0, /* binary STL (default) */
    SW_FORMAT_STL = 1,  /* ASCII STL */
    SW_FORMAT_3MF = 2,
    SW_FORMAT_OBJ = 3,  /* with a .mtl beside it */
    SW_FORMAT_PLY = 4,  /* binary PLY */
    SW_FORMATS = 5
} sw_part_format;

/* "stlb", "stl", "3mf", "obj", "ply"; file extension ".stl", ".3mf", ... */
const char *sw_part_format_str(sw_part_format f);
const char *sw_part_format_ext(sw_part_format f);
/* Parse a format name; SW_ERR_INVALID (with the list) otherwise. */
int sw_part_format_from_str(const char *s, sw_part_format *out);

typedef struct sw_parts_options {
    unsigned version;    /* SW_PARTS_OPTIONS_VERSION (start from SW_PARTS_OPTIONS_INIT) */
    double tolerance_mm; /* chord tolerance on curved surfaces, mm */
    double angle_deg;    /* angular limit: largest arc one facet spans, deg */
    sw_part_format format;
    /* the print bed x, y and height z, mm, overriding the design's printer.bed_*_mm (0: the
     * design's); x and y given also lay all shells out on print plates of that bed */
    double bed_mm[3];
    int rod_ends;        /* 1: coupling hub and tail journal; 0: the bare helix with flat ends */
    /* If non-NULL and set non-zero (by a signal handler, say), an export
     * stops at its next step, removes its temporary files and returns
     * SW_ERR_IO with the message "interrupted". */
    const volatile sig_atomic_t *cancel;
} sw_parts_options;

#define SW_PARTS_OPTIONS_VERSION 2
#define SW_PARTS_OPTIONS_INIT                                                                       \
    {.version = SW_PARTS_OPTIONS_VERSION, .tolerance_mm = 0.01, .angle_deg = 10.0, .format = SW_FORMAT_STLB, \
     .bed_mm = {0.0, 0.0, 0.0}, .rod_ends = 1, .cancel = NULL}

/* Limits of the options (SW_ERR_RANGE with the numbers). */
#define SW_PARTS_TOLERANCE_MIN_MM 0.001
#define SW_PARTS_TOLERANCE_MAX_MM 1.0
#define SW_PARTS_ANGLE_MIN_DEG 1.0
#define SW_PARTS_ANGLE_MAX_DEG 45.0
int sw_parts_options_validate(const sw_parts_options *o);

/* The dimensions that define the parts, derived from a design (mm, deg). */
typedef struct sw_part_geometry {
    int shell_count;            /* shells to print (N, sw_derived.shell_count) */
    /* body shell (pins at the two ends of the pitch, on the wave-plane normal) */
    double pitch_mm;            /* pin axis to pin axis = shell.length_mm */
    double shell_print_length_mm; /* pitch + the two lug ends */
    double outer_radius_mm, inner_radius_mm;
    double layer_split_mm;      /* radius of the clearance between the two lug layers */
    double lug_layer_mm;        /* thickness of each lug layer, (wall - clearance) / 2 */
    double lug_radius_mm;       /* lug end radius about the pin axis */
    double pin_hole_mm;         /* pin hole diameter (pin + clearance) */
    double gap_hinge_mm;        /* gap between neighbouring rings next to the pins */
    double gap_side_mm;         /* ... and at the sides, 90 deg from the pins */
    double ring_hinge_mm, ring_side_mm; /* ring length there */
    double web_mm;              /* web thickness */
    double web_radius_mm;       /* web disc radius (inside the wall) */
    double slot_long_mm;        /* helix diameter + rod + clearance, along the pin axis */
    double slot_narrow_mm;      /* rod + clearance, across */
    /* bending of the chain (SPEC §2 backbone) */
    double max_curvature_per_mm;
    double bend_needed_deg;     /* between neighbouring shells at the backbone's largest curvature */
    double bend_faces_deg;      /* allowed before neighbouring rings touch */
    double bend_layers_deg;     /* allowed before the lug layers touch */
    double bend_allowed_deg;    /* min of the two */
    double end_tilt_deg;        /* tilt of the first and last shell against an anchor, 90 - alpha */
    double end_bend_allowed_deg;/* allowed at the anchor joints */
    /* rod */
    double helix_radius_mm;     /* A */
    double rod_radius_mm;
    double helix_axial_mm;      /* X = L sin(alpha) */
    double hub_diameter_mm, hub_length_mm, socket_depth_mm;
    double socket_across_mm;    /* shaft + clearance (D-flat: round side; hex: across flats) */
    double socket_flat_mm;      /* D-flat: centre to flat; hex: 0 */
    double journal_length_mm;
    double spoke_diameter_mm;   /* radial spokes from the helix ends to the axis */
    double rod_sweep_radius_mm; /* largest radius the spinning helix reaches, A + rod radius */
    /* anchors */
    double anchor_radius_mm;    /* outer radius of the anchor ring (over the hood) */
    double anchor_bore_mm;      /* inner radius of the anchor ring */
    double hood_inner_mm;       /* inner radius of the lug hood over the end shell */
    double anchor_length_mm;    /* rear face to front face */
    double anchor_pin_line_mm;  /* rear face to the pin axes of the end shell (first row) */
    double anchor_face_gap_mm;  /* front face to the first row of pin axes */
    double hole_row_step_mm;    /* axial step between rows of pin holes */
    int hole_rows;              /* rows: neighbouring slope holes too close for one row alternate */
    int hole_row[SW_MAX_SLOPE_HOLES]; /* row of each slope hole (0 = nearest the anchor) */
    double plate_mm;            /* thickness of the rear plate (foot or bulkhead) */
    double motor_recess_mm;     /* depth of the motor body recess in the head anchor */
    double shaft_hole_mm;       /* head anchor: hole for the shaft and its boss */
    double journal_hole_mm;     /* tail anchor: bearing bore */
    double anchor_pin_length_mm;/* pins through the hood into the end shell */
} sw_part_geometry;

/* Derive and check the part dimensions: SW_ERR_RANGE with the reason and
 * the numbers when a design cannot be built or cannot bend as far as its
 * wave needs (then *out holds what was computed). */
int sw_parts_geometry(sw_part_geometry *out, const sw_design *d);

/* Every rule the parts are built to (the helix in the web slot, the
 * clearances, the lug layers, the bend between shells and at the anchors,
 * the hub, socket, screws and bearing, ...) as a named margin in mm or deg:
 * >= 0 holds (> 0 for a strict rule), NaN could not be computed.  The
 * rules sw_parts_geometry and every export enforce, in the order they
 * check them; a refused design's message names the first failing one as
 * "[margin NAME = VALUE UNIT]".  docs/parts.md lists them. */
#define SW_PARTS_MAX_MARGINS 40
typedef struct sw_parts_margin {
    const char *name;  /* "shell.lug_layer", static */
    const char *unit;  /* "mm", "deg", or "" for a rule that holds (1) or not (-1) */
    double value;      /* +INFINITY: the rule does not apply (no feet, no screws) */
    int strict;        /* 1: holds only when value > 0 */
} sw_parts_margin;

/* Every margin of design d into out[0..min(*n, cap)) (*n: how many there
 * are), all of them, past a failing one; *failed (may be NULL) gets the
 * index of the first that fails, or -1.  SW_OK also when margins fail;
 * SW_ERR_RANGE when the design itself is invalid (sw_design_validate). */
int sw_parts_margins(const sw_design *d, sw_parts_margin *out, size_t cap, size_t *n, int *failed);

/* An indexed triangle mesh in mm; triangles counter-clockwise seen from
 * outside.  Owned by the caller: sw_part_mesh_free(). */
typedef struct sw_part_mesh {
    size_t n_vert, n_tri;
    double *xyz_mm; /* 3 n_vert */
    uint32_t *tri;  /* 3 n_tri */
} sw_part_mesh;

void sw_part_mesh_free(sw_part_mesh *m);
void sw_part_mesh_bbox(const sw_part_mesh *m, double lo_mm[3], double hi_mm[3]);
/* Signed volume (mm^3; positive for an outward-oriented closed mesh). */
double sw_part_mesh_volume(const sw_part_mesh *m);

/* Mesh one part (in its print frame, docs/parts.md), checked with CGAL.
 * SW_ERR_RANGE for a design the part cannot be built from. */
int sw_part_build(sw_part_mesh *out, const sw_design *d, sw_part_kind kind, const sw_parts_options *o);

/* What CGAL found.  A printable part has ok = 1. */
typedef struct sw_mesh_checks {
    int manifold;          /* oriented 2-manifold: every edge in at most two faces, opposite ways; no pinched vertex */
    int closed;            /* no border edge */
    int self_intersecting; /* two faces intersect */
    int degenerate_faces;  /* number of faces of zero area */
    int components;        /* connected components */
    int outward;           /* every component has positive signed volume */
    double volume_mm3;
    double area_mm2;
    int ok;                /* manifold, closed, no self-intersection or degenerate face, outward, volume > 0 */
} sw_mesh_checks;

int sw_part_mesh_check(sw_mesh_checks *out, const sw_part_mesh *m);

/* *out = 1 if the solids of two closed meshes overlap (surfaces crossing or
 * one inside the other; touching counts as overlap), else 0: an assembly
 * check (test_parts bends neighbouring shells with it). */
int sw_part_mesh_overlap(int *out, const sw_part_mesh *a, const sw_part_mesh *b);

/* Read a mesh file (STL, 3MF, OBJ, PLY: anything assimp reads), positions
 * as in the file, identical positions welded into one vertex. */
int sw_part_mesh_read(sw_part_mesh *out, const char *path);

/* Write atomically (a temporary file beside it, then rename), then read
 * the file back and compare its triangle count and volume. */
int sw_part_mesh_write(const sw_part_mesh *m, const char *path, sw_part_format format);

/* ---- export of a whole design --------------------------------------- */

/* A rod longer than the printer's bed is printed in segments joined by
 * half-lap joints, each held by two pins through the lap (docs/parts.md:
 * the joint, its torque check, how to join the segments). */
#define SW_ROD_MAX_SEGMENTS 8
#define SW_ROD_JOINT_TORQUE_NM 0.02    /* the torque assumed without a motor torque line, N m */
#define SW_ROD_JOINT_STRESS_MPA 25.0   /* allowed stress in PLA: 50 MPa tensile strength / 2 */
#define SW_ROD_JOINT_PIN_MM 1.75       /* the pins: pieces of 1.75 mm filament */

typedef struct sw_rod_split {
    int segments;               /* rod_1 ... rod_N; 1: not split (rod) */
    double joint_s_mm[SW_ROD_MAX_SEGMENTS]; /* joint i (0..N-2): its middle, arc length along the helix */
    double lap_length_mm;       /* the half-lap along the rod */
    double pin_diameter_mm;     /* two pins per joint */
    double pin_hole_mm;         /* pin + clearance */
    double pin_length_mm;       /* through the rod: its diameter, trimmed flush */
    double torque_Nm;           /* the torque the joints are checked for */
    int torque_assumed;         /* 1: no motor torque line, SW_ROD_JOINT_TORQUE_NM */
    double joint_capacity_Nm;   /* torque at which the joint's weakest section reaches the allowed stress */
    double rod_capacity_Nm;     /* ... and the whole rod's */
} sw_rod_split;

#define SW_PARTS_MAX 40

typedef struct sw_part_info {
    char name[32];          /* "rod", "shell", "head_anchor", "tail_anchor", "shell_plate_1", ... */
    char file[64];          /* file name inside the output folder */
    sw_part_format format;
    int count;              /* copies to print */
    int is_plate;           /* 1: a print plate of shells (not counted in the mass again) */
    size_t triangles, vertices;
    double volume_mm3;      /* one copy */
    double mass_g;          /* one copy at material.density_g_per_cm3 */
    double bbox_min_mm[3], bbox_max_mm[3];
    sw_mesh_checks checks;  /* of the mesh as written (coordinates rounded to float) */
    double seconds;         /* meshing, checks and writing */
    int segment;            /* rod segment 1..N of a split rod, else 0 */
    double bed_room_mm;     /* room left on the bed (the least of x, y, z; >= 0: fits), NaN for plates */
    double bed_turn_deg;    /* turned about z by this to fit (written so) */
    /* the print pose it is written in (docs/parts.md, "Print orientation"),
     * measured as a slicer slices it: at printer.layer_mm */
    double first_layer_mm2; /* the cross-section half a layer above the bed: the first layer */
    double overhang_mm2;    /* facets facing down more than 45 deg from vertical, above the first layer */
    int supports_needed;    /* overhang_mm2 > 10 mm^2 */
    char pose[64];          /* which way of the part's frame is down: "-z down (a flat face)", ... */
    /* the slicer settings written beside it (docs/parts.md, "Slicer settings") */
    char print_settings[64]; /* its PrusaSlicer config file in the output folder ("shell.ini"), "" none */
    double brim_mm;          /* the brim those settings ask for, 0: none */
    double brim_estimate_mm2; /* the brim's first-layer area, estimated from the outline */
} sw_part_info;

typedef struct sw_export_result {
    sw_part_geometry geometry;
    int n_parts;
    sw_part_info parts[SW_PARTS_MAX];
    double printed_mass_g;  /* every printed part times its count */
    double motor_mass_g;
    double total_mass_g;    /* printed + motor: what `mass: auto` means */
    double bed_mm[3];       /* the bed the parts were checked against (x, y, z) */
    sw_rod_split rod_split;
    char design_sha256[65]; /* of the design's canonical text (sw_design_write_yaml), as given */
    int hole_labels;        /* 1: the anchors' hole angles engraved; 0: no room (docs/parts.md) */
    double label_short_mm;  /* with hole_labels 0: how far the labels are from fitting */
    double seconds;         /* wall time of the whole export */
} sw_export_result;

/* Mesh, check and write every part of a design into `dir` (created if
 * missing), with the manifest dir/parts.json: each file under a temporary
 * name until every one is written, then all renamed into place together
 * (an old export there is replaced as a whole, or, on any failure or an
 * interruption, left as it was).  Input errors (design, options) are
 * SW_ERR_RANGE / SW_ERR_INVALID;
 * meshing failures SW_ERR_INTERNAL, writing failures SW_ERR_WRITE. */
int sw_parts_export(sw_export_result *out, const sw_design *d, const char *dir, const sw_parts_options *o);

/* Mass of the robot from its parts: the printed parts at the material
 * density (rod whole, N shells, both anchors) plus motor.mass_g, in kg.
 * No mesh: the parts' volumes come from a model of the solids as designed
 * (closed forms and quadrature, src/parts/volume.c), within 0.2 % of CGAL
 * meshes of the parts (tests/test_volume.c: the shipped design and 200
 * random ones).  About 15 us a call for the default design (1.4 % of a
 * steady solve; tests/bench_mass).  A design outside the model's
 * assumptions is meshed instead (0.01 mm, a second).  A design that fails
 * a buildability margin is still weighed (the solids as designed: an
 * optimizer needs the mass on both sides of the rule); SW_ERR_RANGE for an
 * invalid design or one whose dimensions cannot be derived. */
int sw_parts_mass(const sw_design *d, double *out_kg);
/* A design that says mass_g: auto (d->mass_auto) gets d->mass from
 * sw_parts_mass(); others are left alone.  Call it after loading a design
 * (or a problem's base design) and before evaluating it: the loaders do not
 * mesh parts.  `file` (may be NULL) names the design in the message. */
int sw_parts_resolve_mass(sw_design *d, const char *file);

/* A parts.json manifest read back (the report shows it; src/parts/read.c).
 * Tolerant of missing fields: they stay unknown (NaN, -1 or ""), so a
 * manifest by hand or by an older version still reads. */
typedef struct sw_parts_manifest_part {
    char name[64], file[256], format[16];
    int count, plate;
    long triangles, vertices;    /* -1: not given */
    double volume_mm3, mass_g;   /* NaN: not given */
    double bbox_min[3], bbox_max[3];
    int has_bbox;
    int checks_known, checks_ok; /* closed, manifold, outward, no self-intersection, no degenerate face, volume > 0 */
    char checks[256];            /* what failed, or "" */
    int segment;                 /* rod segment 1, 2, ...; 0: not a segment */
    double first_layer_mm2, overhang_mm2; /* "print": as the slicer sees it (NaN: not given) */
    int supports_needed;         /* 1 yes, 0 no, -1 not given */
    char pose[96];               /* what face is down, "" not given */
    double bed_room_mm;          /* room left on the bed (< 0: does not fit), NaN not given */
} sw_parts_manifest_part;

typedef struct sw_parts_manifest {
    char path[1100];             /* the manifest read */
    char dir[1024];              /* its folder: part files are relative to it */
    char design[128];            /* "" when the manifest does not say */
    char generator[64], format[16];
    double tolerance_mm, angle_deg, density;
    double printed_g, motor_g, total_g;
    double bend_needed_deg, bend_allowed_deg;
    char design_sha256[65];      /* of the design exported, "" not given */
    double bed_mm[3];            /* the printer's bed the parts were checked for, NaN not given */
    int rod_segments;            /* 0: not given; 1: one piece */
    char how_to_join[640];       /* the rod's joints, "" when not given */
    int n_margins, margins_failing; /* "margins": how many, and how many fail (value < 0) */
    char first_failing_margin[64];  /* its name, "" when none fails */
    int n_parts;                 /* the first SW_PARTS_MAX */
    sw_parts_manifest_part parts[SW_PARTS_MAX];
} sw_parts_manifest;

/* Read the manifest at `path` into *out; SW_ERR_IO / SW_ERR_PARSE when it
 * cannot be read at all (not JSON, no "parts" list). */
int sw_parts_manifest_load(sw_parts_manifest *out, const char *path);

#ifdef __cplusplus
}
#endif
#endif
