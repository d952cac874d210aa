/* Reading back the JSON files sidewind itself writes (src/base/json_read.c;
 * not installed): the optimizer's summary.json, the export's parts.json.
 * Tolerant by design: a missing or odd value reads as "unknown" (NaN, -1,
 * ""), not as an error, so that a reader can say what a file does not
 * tell.  Input files that people write (designs, terrains, problems) go
 * through the strict reader of base/yaml.h instead. */
#ifndef SIDEWIND_BASE_JSON_READ_H
#define SIDEWIND_BASE_JSON_READ_H

#include <stddef.h>

struct fy_node;
struct fy_diag;
struct fy_document;

/* A whole output file (at most 256 MiB) into *out (malloc'd, NUL-terminated,
 * the caller frees).  SW_ERR_IO "PATH: cannot read: REASON", SW_ERR_LIMIT,
 * SW_ERR_NOMEM. */
int sw__output_read(const char *path, char **out, size_t *len);

/* One parsed JSON document whose root is an object. */
typedef struct sw__json {
    char *text; /* the source: libfyaml's scalars point into it */
    struct fy_diag *diag;
    struct fy_document *doc;
    struct fy_node *root;
} sw__json;

/* Parse `text` (taken over: freed by sw__json_close, also on failure) of
 * file `path` (for messages).  SW_ERR_PARSE "PATH:LINE:COL: reason" or
 * "PATH: the JSON document is not an object". */
int sw__json_open(sw__json *j, const char *path, char *text, size_t len);
void sw__json_close(sw__json *j);

/* Value of `key` in mapping n (NULL if absent or n is not a mapping). */
struct fy_node *sw__json_get(struct fy_node *n, const char *key);
/* Scalar text of n (NULL if not a scalar), copied into buf (truncated). */
const char *sw__json_scalar(struct fy_node *n, char *buf, size_t cap);
/* A number (strtod of the whole scalar), NaN when n is not one. */
double sw__json_num_node(struct fy_node *n);
double sw__json_num(struct fy_node *n, const char *key);
/* The number of `key` converted to long, or def when it is not finite. */
long sw__json_long(struct fy_node *n, const char *key, long def);
/* 1 true, 0 false, -1 absent or not a boolean. */
int sw__json_bool(struct fy_node *n, const char *key);
/* The string of `key` (truncated to cap), "" when absent or null. */
void sw__json_str(struct fy_node *n, const char *key, char *out, size_t cap);

#endif
