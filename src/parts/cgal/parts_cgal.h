/* The C face of the CGAL part of libsidewind (src/cgal/parts_cgal.cpp):
 * Boolean operations and validity checks of closed triangle meshes
 * (CGAL::Surface_mesh, Polygon_mesh_processing, EPICK kernel).
 *
 * Internal (not installed).  Every function catches every C++ exception and
 * returns an sw_status with the message set by sw__seterr(); none prints.
 * Meshes are indexed triangle arrays in mm: xyz[3 v + k], tri[3 t + k],
 * each triangle counter-clockwise seen from outside. */
#ifndef SIDEWIND_PARTS_CGAL_H
#define SIDEWIND_PARTS_CGAL_H

#include <signal.h>
#include <stddef.h>
#include <stdint.h>

#include "sidewind/parts.h"

#ifdef __cplusplus
extern "C" {
#endif

/* An opaque CGAL::Surface_mesh. */
typedef struct sw__cgm sw__cgm;

enum { SW__CGM_UNION = 0, SW__CGM_DIFFERENCE = 1, SW__CGM_INTERSECTION = 2 };

/* Build a mesh from indexed triangles.  Fails (SW_ERR_INTERNAL, with `what`
 * in the message) if the triangles do not form an oriented 2-manifold
 * surface; no repair is attempted. */
int sw__cgm_new(sw__cgm **out, const double *xyz, size_t n_vert, const uint32_t *tri, size_t n_tri,
                const char *what);
void sw__cgm_free(sw__cgm *m);

/* a := a op b.  Both must be closed and bound a volume (the callers'
 * primitives do by construction).  SW_ERR_INTERNAL if CGAL cannot compute a
 * manifold result.  `cancel` (may be NULL) is read at every step of the
 * corefinement (each intersection filtered, each face triangulated, each
 * vertex added): once it is non-zero the operation stops there (a, as on
 * any failure, is left refined, for the caller to free), and the status is
 * SW_ERR_IO with the message "interrupted"
 * (the watchdog of issue 19: CGAL's loops were deaf to SIGTERM). */
int sw__cgm_boolean(sw__cgm *a, const sw__cgm *b, int op, const char *what, const volatile sig_atomic_t *cancel);

/* Copy out as indexed triangles (malloc'ed; the caller frees both). */
int sw__cgm_export(const sw__cgm *m, double **xyz, size_t *n_vert, uint32_t **tri, size_t *n_tri);

size_t sw__cgm_faces(const sw__cgm *m);

/* The checks of a printable part (see sw_mesh_checks in sidewind/parts.h):
 * oriented 2-manifold (edges and vertices), closed, no self-intersection,
 * no degenerate face, every connected component of positive volume. */
int sw__cgal_check(sw_mesh_checks *out, const double *xyz, size_t n_vert, const uint32_t *tri, size_t n_tri);

/* *out = 1 if the solids bounded by two closed meshes overlap (their
 * surfaces cross, or one lies inside the other), else 0. */
int sw__cgal_overlap(int *out, const double *xyz_a, size_t nv_a, const uint32_t *tri_a, size_t nt_a,
                     const double *xyz_b, size_t nv_b, const uint32_t *tri_b, size_t nt_b);

#ifdef __cplusplus
}
#endif
#endif
