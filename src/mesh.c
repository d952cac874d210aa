/* STUB: STL meshes and the rigid-body force -- to be written (mesh helper). */
#include <stdlib.h>
#include "internal.h"
#include "sidewind/mesh.h"
int sw_mesh_load_stl(sw_mesh *out, const char *path, double scale) { (void)out; (void)scale; return sw__seterr(SW_ERR_IO, "%s: not supported yet", path); }
void sw_mesh_free(sw_mesh *m) { if (m) { free(m->xyz); m->xyz = NULL; m->n_tri = 0; } }
int sw_mesh_force(sw_body_force *out, const sw_mesh *m, const sw_rigid_motion *motion, const sw_terrain *t, double surface_z) { (void)out; (void)m; (void)motion; (void)t; (void)surface_z; return SW_ERR_INTERNAL; }
