/* sidewind: design and terrain files (YAML 1.2; JSON accepted), SPEC §7.
 *
 * Keys carry their unit (lengths mm, angles deg, motor rev/s, mass g).  Keys
 * left out take the embedded default's values.  Errors name
 * "file:line:column: message" and the key; unknown keys get a
 * "did you mean" suggestion. */
#ifndef SIDEWIND_IO_H
#define SIDEWIND_IO_H

#include <stdio.h>
#include "status.h"
#include "design.h"
#include "terrain.h"

#ifdef __cplusplus
extern "C" {
#endif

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

/* ---- for writers of other formats (the CLI's JSON) -----------------------
 *
 * Numbers as the YAML writers print them: the shortest of %.15g, %.16g and
 * %.17g (of the value or one a few ulps away) that reads back to the same
 * stored bits; 40 bytes of buf are enough.  Non-finite values are written
 * ".nan", ".inf" or "-.inf".
 *
 * sw_format_scaled: a value stored as `field` in SI units, shown in units of
 * `scale` (1e6 for N/cm^3): the text x with x * scale == field.
 * sw_design_format_number: number key `key` of d in file units: the text x
 * with which sw_design_set(key, x) gives back d exactly.  Status
 * SW_ERR_INVALID (buf empty) for a key that is not a number key. */
void sw_format_scaled(char *buf, size_t cap, double field, double scale);
int sw_design_format_number(char *buf, size_t cap, const sw_design *d, const char *key);

/* For writers that group the design keys by section ("rod" of
 * "rod.coils"): *section_len (may be NULL) gets the length of the section
 * name of sw_design_key(i), 0 for a top-level key such as "name"; returns
 * 1 if key i is the first key of its section in that order, else 0. */
int sw_design_key_starts_section(size_t i, size_t *section_len);

/* ---- first contact: the kind of a file, values that look like a unit slip ----
 *
 * sw_file_kind_of: what kind of sidewind file `path` is, told by its
 * top-level keys (a file that cannot be read or parsed, or whose keys fit no
 * kind, is SW_FILE_UNKNOWN): a design (rod, shell, anchor, motor, ... and no
 * design:), a terrain (zeta_N_per_cm3, coefficients, dh_k, ...), a study
 * (design: with variables: or objective:), a case study (design: with
 * cases:), a hole-set problem (design: with k:, grid: or refine:), an
 * experiments file (rows:, or a CSV with a speed_mm_s column).  For telling
 * a user which command reads a file given to the wrong one; it sets no
 * error message.  sw_file_kind_str: "design file", "terrain file", "study
 * file", "case study", "hole-set problem", "experiments file", "unknown". */
typedef enum sw_file_kind {
    SW_FILE_UNKNOWN = 0,
    SW_FILE_DESIGN,
    SW_FILE_TERRAIN,
    SW_FILE_STUDY,
    SW_FILE_CASE_STUDY,
    SW_FILE_HOLES,
    SW_FILE_EXPERIMENTS
} sw_file_kind;
sw_file_kind sw_file_kind_of(const char *path);
const char *sw_file_kind_str(sw_file_kind k);

/* sw_design_plausibility: values of a valid design that look like a unit
 * mistake (an angle in radians, a motor speed in rad/s or rpm, a mass in kg,
 * a length in m or cm), each a sentence naming the key, the value and what
 * it suspects ("anchor.slope_deg = 0.3927: radians? 0.3927 rad = 22.5
 * deg").  Up to SW_MAX_PLAUSIBILITY messages into w; returns their number.
 * Warnings, not errors: such a design still loads and runs. */
#define SW_MAX_PLAUSIBILITY 16
typedef struct sw_plausibility {
    int n;
    char msg[SW_MAX_PLAUSIBILITY][200];
} sw_plausibility;
int sw_design_plausibility(const sw_design *d, sw_plausibility *w);

#ifdef __cplusplus
}
#endif
#endif
