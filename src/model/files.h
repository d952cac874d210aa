/* Internal to the design and terrain file modules (src/model/files.c,
 * design_file.c, terrain_file.c); the names' rule is also the study
 * files' (optimize/problem.c, problem_file.c). */
#ifndef SIDEWIND_MODEL_FILES_H
#define SIDEWIND_MODEL_FILES_H

#include <stddef.h>
#include <stdio.h>

struct fy_node;

#define NCM3 1e6 /* N/cm^3 -> N/m^3 */

/* Why s cannot be a name (it becomes an output folder name), or NULL. */
const char *sw__file_name_problem(const char *s);
/* s for a message: controls and bidirectional marks as \uXXXX, bytes of
 * malformed UTF-8 as \xXX, so that a refused name cannot rearrange the
 * line it is shown on. */
void sw__file_name_shown(const char *s, char *out, size_t cap);
/* A string value that is a valid name, shorter than cap. */
int sw__file_name(const char *file, struct fy_node *n, const char *key, char *out, size_t cap);
/* The file name without folder and extension into out, if it makes a valid
 * name that fits (else out is left alone). */
void sw__file_stem_name(const char *path, char *out, size_t cap);
/* A known key that is `key` with its unit left out, else the closest. */
const char *sw__file_suggest_key(const char *key, const char *const *names, size_t n);
/* The preset name closest to an unknown terrain name, or NULL (terrain.c). */
const char *sw__terrain_preset_suggest(const char *name);
/* Keys of the other kind of file, to say "is this a terrain file?". */
int sw__file_is_terrain_word(const char *k);
int sw__file_is_design_word(const char *k);
/* A number within [lo, hi] (open ends as flagged), in file units. */
int sw__file_number_in(const char *file, struct fy_node *n, const char *key, double lo, double hi, int lo_open,
                       int hi_open, const char *help, double *out);
/* A YAML string: plain when it is a safe word, else double-quoted. */
void sw__file_put_string(FILE *f, const char *s);
/* "  key: value" padded so that the comments line up. */
void sw__file_put_line(FILE *f, int indent, const char *key, const char *value, const char *help);

#endif
