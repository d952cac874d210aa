/* sidewind: design and terrain files (YAML 1.2; JSON accepted), SPEC §7.
 *
 * Keys carry their unit (lengths mm, angles deg, motor rev/s, mass g).  Keys
 * left out take the embedded default's values.  Errors name
 * "file:line:column: message" and the key; unknown keys get a
 * "did you mean" suggestion. */
#ifndef SIDEWIND_IO_H
#define SIDEWIND_IO_H

#include <stdio.h>
#include "design.h"
#include "terrain.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Largest input file read (bytes). */
#define SW_MAX_INPUT_BYTES ((size_t)16 << 20)

/* Load a design file on top of the embedded default, then validate it.
 * Status SW_ERR_IO (missing file), SW_ERR_PARSE (syntax, types, unknown
 * keys) or SW_ERR_RANGE (values). */
int sw_design_load(sw_design *out, const char *path);
/* Same from a string; `name` is used in messages in place of a path. */
int sw_design_load_string(sw_design *out, const char *text, size_t len, const char *name);

/* Load a terrain file (keys of SPEC §5), on top of glass-beads-1mm. */
int sw_terrain_load(sw_terrain *out, const char *path);
int sw_terrain_load_string(sw_terrain *out, const char *text, size_t len, const char *name);

/* A preset name or a file path. */
int sw_terrain_resolve(sw_terrain *out, const char *name_or_path);

/* Write the complete resolved design as YAML (every key, file units), so
 * that the output loads back to the same design. */
int sw_design_write_yaml(FILE *f, const sw_design *d);
int sw_terrain_write_yaml(FILE *f, const sw_terrain *t);

#ifdef __cplusplus
}
#endif
#endif
