/* What the files of the parts module share (not installed).  The module:
 *   tess.c      tessellation: the mesh builder, 2D outlines, primitives
 *   geometry.c  the derived part geometry of a design (and its checks)
 *   build.c     construction: the four parts, CGAL Booleans, round, check
 *   meshfile.c  mesh files: reading back, STL/OBJ/PLY through assimp, 3MF
 *   export.c    names, options and the public export of a whole design
 *   read.c      reading a parts.json manifest back
 *   orient.c    the print pose: a mesh measured as a slicer sees it, turned
 *               onto its best face
 *   provenance.c  the design's hash and the label in every mesh file
 *   slicer.c    the PrusaSlicer settings beside each part: brim, supports,
 *               the printer (its own header, slicer.h)
 *   volume.c    the parts' volumes as designed, closed form (no mesh)
 *   mass.c      the robot's mass from them; mass_g: auto, resolved where a
 *               design is evaluated
 *   label.c     the anchors' hole labels: a stroke font and its layout
 *   cgal/       the CGAL Booleans and checks behind a C header
 * docs/parts.md explains every part; the short version:
 *
 * Frames (mm).  Shell: axis z, pins on +-y (the wave-plane normal w, the
 * hinge axis), x the lateral direction in the wave plane; the rear pins at
 * z = r_l, the front pins at z = r_l + pitch, so the file spans z in
 * [0, pitch + 2 r_l].  Anchors: axis z towards the shells, y up, the rear
 * plate (the foot) on z = 0.  Rod: helix axis x, the hub's end at x = 0,
 * lying on z = 0.
 *
 * Tessellation.  A circle of radius r gets n segments with sagitta
 * r (1 - cos(pi/n)) <= tolerance and 2 pi / n <= the angular limit; straight
 * directions are never subdivided.  The helix tube is curved both ways: 60 %
 * of the tolerance goes to its circumference, 40 % to its length.  All
 * polygons are inscribed: a part is smaller than nominal by at most the
 * tolerance, never larger (the bounding box of a full circle is exact: its
 * nodes include 0, 90, 180 and 270 degrees).
 *
 * Booleans.  The operands are built in general position: no two operands
 * share a surface (where a part would have coincident faces, one operand
 * stands back by 0.05 mm), the tessellation nodes of different circles are
 * offset.  Every finished part is rounded to float (what the files hold)
 * and checked with CGAL; if the check fails the part is rebuilt with other
 * node offsets (3 tries), then it is an error.
 *
 * Files.  STL, OBJ and PLY through assimp's C API; 3MF by the module's own
 * writer (assimp 5.2's prints 6 significant digits, which breaks meshes).
 * Written to a hidden temporary name in the same folder, read back (assimp;
 * STL through sw_mesh_load_stl), compared (triangles, volume, closedness),
 * then renamed: an interrupted export never leaves a partial file under a
 * final name; the manifest parts.json is written last. */
#ifndef SIDEWIND_PARTS_INTERNAL_H
#define SIDEWIND_PARTS_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "base/internal.h"
#include "model/hood.h"
#include "sidewind/design.h"
#include "sidewind/parts.h"
#include "sidewind/version.h"

#define MMPM 1e3 /* mm per m */
#define RAD2DEG (180.0 / SW_PI)
#define EPS_STEP 0.05 /* mm: how far an operand stands back from a surface it must not share */

/* ---- names (export.c) ---- */

extern const char *const part_kind_names[SW_PART_KINDS];  /* "rod", "shell", ... */
extern const char *const part_format_names[SW_FORMATS];   /* "stlb", "stl", ... */
extern const char *const part_format_ids[SW_FORMATS];     /* assimp's exporter ids */
extern const char *const part_format_exts[SW_FORMATS];    /* ".stl", ... */

/* ---- tessellation (tess.c) ---- */

/* A right-handed placement: p = o + u ex + v ey + w ez, ez = ex x ey. */
typedef struct {
    double o[3], ex[3], ey[3], ez[3];
} frame;

static inline frame fr(double ox, double oy, double oz, const double ex[3], const double ey[3])
{
    frame f = {{ox, oy, oz}, {ex[0], ex[1], ex[2]}, {ey[0], ey[1], ey[2]}, {0, 0, 0}};
    sw__cross3(f.ex, f.ey, f.ez);
    return f;
}

static const double X_[3] = {1, 0, 0}, Y_[3] = {0, 1, 0}, Z_[3] = {0, 0, 1};
static const double MX_[3] = {-1, 0, 0}, MY_[3] = {0, -1, 0};

static inline double orient2(const double *a, const double *b, const double *c)
{
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
}

/* A mesh being built: vertices (x, y, z) and triangles; oom once an
 * allocation failed (then triangles are no longer added). */
typedef struct {
    double *v;
    uint32_t *t;
    size_t nv, nt, cv, ct;
    int oom;
} mb;

void mb_free(mb *m);
uint32_t mb_v(mb *m, const frame *f, double u, double v, double w); /* the vertex (u, v, w) in f */
void mb_t(mb *m, uint32_t a, uint32_t b, uint32_t c);
void mb_append(mb *dst, const mb *src); /* src as further (disjoint) components */

typedef struct {
    double tol;   /* mm */
    double amax;  /* rad */
    double phase; /* extra node offset (fraction of a segment) for retries */
} tess;

/* Segments for an arc of angle `arc` on radius r with `frac` of the tolerance. */
int tess_segs(const tess *ts, double r, double arc, double frac);
/* Segments of a full circle: at least 8, a multiple of 4. */
int tess_circle_segs(const tess *ts, double r);

/* A 2D polygon; oom once an allocation failed. */
typedef struct {
    double *p; /* x, y pairs */
    int n, cap;
    int oom;
} poly;

void pl_add(poly *q, double x, double y);
void pl_free(poly *q);
/* Arc of centre (cx, cy), radius r from angle a0 to a1 (either direction),
 * both ends included unless skip_first / skip_last. */
void pl_arc(poly *q, const tess *ts, double cx, double cy, double r, double a0, double a1, int skip_first,
            int skip_last);

/* Closed, outward primitives appended to m; `what` names the part in
 * messages.  A prism of a simple polygon (in u, v) from w0 to w1 (q is
 * cleaned and made counter-clockwise); a tube (ri > 0) or a solid cylinder
 * (ri = 0) about the frame's w axis, n nodes starting at angle
 * 2 pi phase / n. */
int prim_prism(mb *m, poly *q, double w0, double w1, const frame *f, const char *what);
int prim_tube(mb *m, double ri, double ro, double w0, double w1, int n, double phase, const frame *f,
              const char *what);

/* ---- the part geometry (geometry.c) ---- */

typedef struct {
    sw_part_geometry g;
    sw__hood h; /* the shells' joint and the anchors' hood (model/hood.h) */
    /* everything in mm and rad */
    double r_split;
    double t_w, r_web, slot_long, slot_narrow;
    double A, r, alpha, k, L, X, coils, r_sp, hub_r, hub_len, sock_r, sock_flat, sock_depth, journal_len;
    int hex;
    double t_p, z_pl0; /* z_pl0: the anchor's first row of pins from its rear face */
    double foot_w, foot_b, has_foot;
    double motor_r, recess, shaft_hole_r, screw_r, screw_circle_r;
    int screws;
    double bore_r, sleeve_r, sleeve_top;
    double density_g_mm3, motor_mass_g;
    /* the printer (printer.*, or export's bed) and the rod's split (geometry.c, geo_printer) */
    double bed[3], nozzle;
    double layer; /* printer.layer_mm (the hole labels' depth, label.c) */
    int labels;   /* 1: the anchors' holes labelled (geo_derive; a test may clear it), 0: no room */
    double label_short; /* with labels = 0: how far they are from fitting, mm (anchor.label_room) */
    int nseg;                          /* rod segments, 1 = not split */
    double cut_s[SW_ROD_MAX_SEGMENTS]; /* joint i (1..nseg-1): arc length of its middle along the helix */
    double lap, pin_r, box_u, box_m;   /* lap length, pin hole radius, the cut boxes' half-extents */
    double cut_e;                      /* how far a segment reaches past its joint's middle, along x */
    sw_rod_split split;
    /* the buildability rules met on the way, as margins (sw_parts_margins) */
    sw_parts_margin mg[SW_PARTS_MAX_MARGINS];
    int nmg;
    int keep_going; /* 1: past a failed rule, to record every margin */
    int fail_st;    /* the first failed rule's status (its message is set) */
} pgeo;

/* The part geometry of design d, checked: SW_ERR_RANGE with the first
 * rule that fails (p->g then holds what was derived before it), its
 * margin's name in the message.  With keep_going every rule is evaluated
 * (p->mg) and the first failure still returned. */
int geo_derive(pgeo *p, const sw_design *d, int keep_going);

/* ---- construction (build.c) ---- */

/* Build part `kind`, rounded as the files hold it, and with check = 1
 * check it with CGAL (the checks in *chk if not NULL); a failed Boolean or
 * check is retried with other node offsets, 3 tries. */
int build_checked(const pgeo *p, sw_part_kind kind, const sw_parts_options *o, int check, sw_part_mesh *out,
                  sw_mesh_checks *chk);
/* The same for segment seg (1..p->nseg) of a split rod (build.c). */
int build_checked_segment(const pgeo *p, int seg, const sw_parts_options *o, int check, sw_part_mesh *out,
                          sw_mesh_checks *chk);
/* The largest room (mm) a footprint with these 2D points leaves on a bed
 * bx x by turned about z in 0.25 deg steps: min over the two directions of
 * bed - extent; negative: no fit.  *turn_deg (may be NULL): the turn to
 * print it at: 0 or 90 deg when it fits so, else the best. */
double bed_room_points(const double *xy, size_t n, size_t stride, double bx, double by, double *turn_deg);
/* What the files hold of a coordinate (a float). */
double file_value(double x, sw_part_format f);
/* The first check in c that fails, in words. */
const char *check_failure(const sw_mesh_checks *c);

/* ---- the anchors' hole labels (label.c; docs/parts.md, "Hole labels") ---- */

/* One stroke: a convex polygon, counter-clockwise in the anchor frame
 * (x, y), engraved from the plate's rear face z = 0 to label_depth. */
typedef struct {
    double x[6], y[6];
    int n;
} label_stroke;

#define LABEL_MAX_STROKES (SW_MAX_SLOPE_HOLES * 32) /* 3 digits, point, degree sign and tick: 25 at most */
/* anchor.label_room of the head (tail = 0) or tail anchor, mm (>= 0: the
 * labels fit: the row, the ticks clear of the recess, screws or bore and
 * of each other, the plate under them). */
double label_room(const pgeo *p, int tail);
/* Depth of the engraving: 3 layers, mm. */
double label_depth(const pgeo *p);
/* The strokes into out[0..cap); the count (more than cap: the rest left out). */
int label_strokes(const pgeo *p, int tail, label_stroke *out, int cap);
/* Their total area, mm^2 (times label_depth: the volume they remove; no
 * mesh, a few microseconds). */
double label_area(const pgeo *p, int tail);

/* ---- volumes as designed (volume.c, mass.c) ---- */

/* The volume of each part (mm^3, indexed by sw_part_kind; the rod with its
 * ends) of the exact solids build.c approximates, in closed form or by
 * quadrature (microseconds).  SW_ERR_RANGE, naming it, where a design leaves
 * an assumption of the model (then mesh instead). */
int geo_volumes(const pgeo *p, double vol_mm3[SW_PART_KINDS]);
/* sw_parts_mass from CGAL meshes at tolerance tol_mm (no checks): the
 * slow reference (tests/test_volume.c) and the fallback of the model. */
int sw__parts_mass_meshed(const sw_design *d, double tol_mm, double *out_kg);

/* ---- mesh files (meshfile.c) ---- */

/* Mesh files are written through sw_atomic_open (sidewind/file.h), whose
 * temporary names keep the extension, as the files are read back by it. */

/* sw_part_mesh_write with a label (parts_file_label): the 80-byte header of
 * a binary STL, the Description metadata of a 3MF; other formats ignore it.
 * sw_part_mesh_write labels its files "sidewind VERSION". */
int mesh_write_labelled(const sw_part_mesh *m, const char *path, sw_part_format format, const char *label);
/* The same, and for a 3MF slicer_cfg (may be NULL): PrusaSlicer's per-object settings, metadata
 * lines (slicer_3mf_metadata, slicer.h) written as Metadata/Slic3r_PE_model.config.  With
 * `set` (may be NULL) the file is handed to it, to be published with the others (export). */
int mesh_write_configured(const sw_part_mesh *m, const char *path, sw_part_format format, const char *label,
                          const char *slicer_cfg, sw__out_set *set);

/* ---- provenance (provenance.c) ---- */

#define PARTS_LABEL_MAX 79 /* characters of a file label: a binary STL header holds 80 bytes */
/* SHA-256 (hex) of the design's canonical text, sw_design_write_yaml's. */
int parts_design_sha256(const sw_design *d, char out[65]);
/* "sidewind VERSION design NAME part PART sha256 FIRST-12-HEX", at most
 * PARTS_LABEL_MAX characters (NAME shortened). */
void parts_file_label(char *buf, size_t cap, const char *design, const char *part, const char *sha256);

/* ---- print pose (orient.c; docs/parts.md, "Print orientation") ---- */

#define ORIENT_OVERHANG_DEG 45.0 /* a facet facing down more than this from vertical needs support */
#define ORIENT_SUPPORT_MM2 10.0  /* supports needed above this much overhang (see orient_measure) */
#define ORIENT_NORMAL_Q 2000.0   /* facet normals grouped to 1/2000 (0.03 deg) */
#define ORIENT_PLANE_MM 0.01     /* a facet within this of the mesh's end plane lies on it */
#define ORIENT_FACE_MM2 1.0      /* smallest flat face tried as a base */
#define ORIENT_SAME_DEG 1.0      /* candidate directions closer than this are one */
#define ORIENT_SLENDER 3.0       /* a pose taller than this times its footprint's narrow side is slender */
#define ORIENT_MAX_FACES 24
#define ORIENT_MAX_CANDIDATES (6 + ORIENT_MAX_FACES)

/* A mesh as a slicer sees it, z up, printed with layers of layer_mm. */
typedef struct {
    double first_layer_mm2; /* the cross-section at z = zmin + layer / 2, where PrusaSlicer slices layer 1 */
    double overhang_mm2;    /* facets facing down more than 45 deg from vertical, above that plane */
    double height_mm;
    double footprint_mm;    /* the narrower side of the part's bounding box on the bed */
    int supports_needed;    /* overhang_mm2 > ORIENT_SUPPORT_MM2 */
} print_stats;

/* The area (mm^2) of the cross-section of a closed outward mesh at height z. */
double orient_section_mm2(const sw_part_mesh *m, double z);
void orient_measure(print_stats *out, const sw_part_mesh *m, double layer_mm);

/* A print pose: print = R part + t. */
typedef struct {
    double R[3][3], t[3];
    double down[3];   /* the part frame's direction that points down */
    int face;         /* 1: a flat face of the part lies on the bed there */
    int admissible;   /* orient_choose's bookkeeping */
    print_stats s;    /* of the part so placed */
} print_pose;

/* Candidate poses of m into out[0..cap) (cap >= 6), measured: the six
 * axis directions of its frame (-z first), then its flat supporting faces
 * (facets of one normal on the plane where the mesh ends that way),
 * largest first; the count, or a negative status. */
int orient_candidates(print_pose *out, int cap, const sw_part_mesh *m, double layer_mm);
/* The pose the rule of orient.c picks among the candidates; max_height_mm
 * > 0: the printer's height. */
int orient_choose(print_pose *best, const sw_part_mesh *m, double layer_mm, double max_height_mm);
/* m := R m + t, rounded to float (what the files hold). */
void orient_apply(sw_part_mesh *m, const print_pose *p);
int orient_is_identity(const print_pose *p);
/* "-z down (a flat face)", "(0.1, 0, -0.99) down (a flat face)", ... */
void orient_describe(char *buf, size_t cap, const print_pose *p);
/* A built, checked part turned to the pose orient_choose picks: checked
 * again (*chk) when it moved; as built if the turned mesh fails. */
int orient_part(print_pose *out, sw_part_mesh *m, sw_mesh_checks *chk, double layer_mm, double max_height_mm);

#endif
