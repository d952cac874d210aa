/* The one reader of YAML 1.2 / JSON input files (design, terrain, problem,
 * case-study files and the JSON outputs read back): libfyaml underneath,
 * its diagnostics collected and never printed; our own checks of scalars
 * (numbers are plain decimal scalars, no quotes, booleans, null, .nan/.inf
 * or junk; strings are not null or booleans and hold no control
 * characters), duplicate keys reported with both positions, and every
 * message "file:line:col: message".  Internal to the library. */
#ifndef SIDEWIND_BASE_YAML_H
#define SIDEWIND_BASE_YAML_H

#include <stddef.h>

#include <libfyaml.h>

#include "base/internal.h"

/* One parsed document.  `file` is the name used in messages. */
typedef struct sw__yaml_doc {
    const char *file;
    struct fy_diag *diag;
    struct fy_parser *fyp;
    struct fy_document *doc;
} sw__yaml_doc;

/* A file's bytes (at most SW_MAX_INPUT_BYTES) into *text (malloc'd, the
 * caller frees); `what` names the kind of file in messages ("design"). */
int sw__read_text_file(const char *path, const char *what, char **text, size_t *len);

/* SW_ERR_PARSE "file:line:col: the file is not UTF-8 text" for the first
 * invalid byte (or a NUL) of s[0..n), else SW_OK.  Call it before any
 * libfyaml parse: libfyaml 0.8 can hang on invalid UTF-8. */
int sw__check_utf8(const char *file, const char *s, size_t n);
/* The code point of the UTF-8 sequence at s (at most n bytes), its length
 * in *len; -1 for a malformed one (overlong, surrogate, beyond U+10FFFF,
 * cut short). */
long sw__utf8_next(const unsigned char *s, size_t n, size_t *len);

/* Only blanks and comments (and a byte order mark) in s[0..n). */
int sw__yaml_blank(const char *s, size_t n);

/* Parse text as one YAML document whose root is a mapping into y, *root;
 * messages name the kind of file `what`.  sw__yaml_close() frees it (also
 * after a failure, and more than once). */
int sw__yaml_open(sw__yaml_doc *y, const char *text, size_t len, const char *file, const char *what,
                  struct fy_node **root);
void sw__yaml_close(sw__yaml_doc *y);
/* The first collected libfyaml error as "file:line:col: message". */
int sw__yaml_syntax_err(sw__yaml_doc *y);
/* A diagnostics object that collects errors and prints nothing (or NULL). */
struct fy_diag *sw__yaml_silent_diag(void);

/* Line and column (1-based; 0 if unknown) of a node, or of its key for an
 * empty value. */
void sw__yaml_node_pos(struct fy_node *n, int *line, int *col);
/* "file:line:col: message" at node n ("file: message" without a node). */
int sw__yaml_err(const char *file, struct fy_node *n, int status, const char *fmt, ...) SW_PRINTF(4, 5);
/* The current library message (from another call), placed at node n. */
int sw__yaml_prefix_err(const char *file, struct fy_node *n, int status);
/* "key: expected WANT, got <what n is>SUFFIX" at node n. */
int sw__yaml_expected(const char *file, struct fy_node *n, const char *key, const char *want, const char *suffix);
/* What a value is, for messages: "a mapping", "the string \"60\"", ... */
void sw__yaml_describe(struct fy_node *n, char *buf, size_t cap);

/* Scalars. */
int sw__yaml_is_plain(struct fy_node *n);
int sw__text_is(const char *t, size_t n, const char *w);
int sw__text_among(const char *t, size_t n, const char *const *w, size_t nw);
int sw__yaml_is_null_text(const char *t, size_t n);
int sw__yaml_is_bool_text(const char *t, size_t n);
int sw__yaml_is_nonfinite_text(const char *t, size_t n);
/* The YAML 1.2 core / JSON decimal grammar. */
int sw__yaml_decimal(const char *t, size_t n);
/* The text of scalar n given for `key` (an error for nothing, a collection,
 * an alias or a tag other than tag_a / tag_b); *tagged: n has a tag. */
int sw__yaml_scalar_text(const char *file, struct fy_node *n, const char *key, const char *want, const char *tag_a,
                         const char *tag_b, const char **t, size_t *len, int *tagged);
/* A finite number from a plain decimal scalar (or one tagged !!float/!!int). */
int sw__yaml_number(const char *file, struct fy_node *n, const char *key, double *out);
/* A string (any scalar style; not null or a boolean; no control characters),
 * shorter than cap. */
int sw__yaml_string(const char *file, struct fy_node *n, const char *key, char *out, size_t cap);

/* Keys of one mapping seen so far, to report a duplicate with both places;
 * start with {.n = 0}.  Keys past the first SW__YAML_SEEN_MAX are not
 * remembered (no file kind has that many keys in one mapping). */
#define SW__YAML_SEEN_MAX 48
typedef struct sw__yaml_seen {
    char key[SW__YAML_SEEN_MAX][128];
    struct fy_node *node[SW__YAML_SEEN_MAX];
    int n;
} sw__yaml_seen;
int sw__yaml_check_dup(const char *file, sw__yaml_seen *s, const char *full, struct fy_node *k);
/* The text of key node k into buf, "section.key" inside a section: an error
 * for a key that is not a plain scalar, holds a NUL, or was seen before. */
int sw__yaml_key(const char *file, struct fy_node *k, const char *section, sw__yaml_seen *seen, char *buf,
                 size_t cap);

#endif
