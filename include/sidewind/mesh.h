/* sidewind: triangle meshes and the force on a rigid body in sand
 * (the classic 3D-RFT calculator, issue "core" item 4). */
#ifndef SIDEWIND_MESH_H
#define SIDEWIND_MESH_H

#include <stddef.h>
#include "terrain.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A triangle soup: vertex i of triangle t is xyz[9 t + 3 i .. + 2] (m). */
typedef struct sw_mesh {
    size_t n_tri;
    double *xyz;
} sw_mesh;

/* Largest mesh the tool reads (triangles). */
#define SW_MESH_MAX_TRIANGLES ((size_t)50000000)

/* Read a mesh file: binary STL (by sidewind's own reader), ASCII STL and,
 * by the file name's extension, every other format assimp reads (OBJ, PLY,
 * OFF, 3MF, glTF ...; polygons split into triangles, scene transforms
 * applied).  STL is recognised by its content whatever the name.  `scale`
 * converts the file's coordinates to metres (1e-3 for mm; a unit the file
 * declares is not applied).  The winding gives the outward side (stored
 * normals are ignored).  Refuses empty, truncated and non-finite meshes
 * with a message.  *out is owned by the caller: sw_mesh_free(). */
int sw_mesh_load_stl(sw_mesh *out, const char *path, double scale);
void sw_mesh_free(sw_mesh *m);

/* Rigid motion: velocity of a point r is v + omega x (r - origin). */
typedef struct sw_rigid_motion {
    double velocity[3]; /* m/s */
    double omega[3];    /* rad/s */
    double origin[3];   /* m */
} sw_rigid_motion;

typedef struct sw_body_force {
    double force[3];    /* N */
    double moment[3];   /* N m, about the origin */
    double power;       /* -sum dF . v, W */
    size_t elements_active;
    size_t elements_total;
} sw_body_force;

/* DRFM force on a triangulated body in rigid motion in sand whose free
 * surface is z = surface_z (m).  Triangles cut by the (corrected) surface
 * contribute their clipped submerged part. */
int sw_mesh_force(sw_body_force *out, const sw_mesh *m, const sw_rigid_motion *motion,
                  const sw_terrain *t, double surface_z);

/* Options of the mesh calculator.  wall_friction = 0 (default): the
 * paper's element formula exactly (SPEC §3), to compare with published
 * 3D-RFT codes; 1: the grazing-face treatment the evaluator uses for the
 * anchors (sw_drfm_forces_grazing: no edgewise DRFM shear, wall friction
 * on every submerged face). */
typedef struct sw_mesh_force_options {
    unsigned version;  /* SW_MESH_FORCE_OPTIONS_VERSION */
    int wall_friction;
} sw_mesh_force_options;
#define SW_MESH_FORCE_OPTIONS_VERSION 1
#define SW_MESH_FORCE_OPTIONS_INIT {.version = SW_MESH_FORCE_OPTIONS_VERSION, .wall_friction = 0}

/* sw_mesh_force with options (NULL: the defaults). */
int sw_mesh_force_ex(sw_body_force *out, const sw_mesh *m, const sw_rigid_motion *motion,
                     const sw_terrain *t, double surface_z, const sw_mesh_force_options *opt);

#ifdef __cplusplus
}
#endif
#endif
