/* The one YAML 1.2 / JSON reader of the library (base/yaml.h): reading a
 * file within the input limit, the UTF-8 check, parsing one document,
 * positions and messages, and the checked scalars every file kind uses.
 * Moved here from the design and terrain loader so that design, terrain,
 * problem and case-study files and the JSON outputs read back share one
 * set of rules (issue 13). */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/yaml.h"

/* ---- messages ---------------------------------------------------------- */

/* libfyaml's diagnostics are collected, never printed. */
static void silent_output(struct fy_diag *diag, void *user, const char *buf, size_t len)
{
    (void)diag;
    (void)user;
    (void)buf;
    (void)len;
}

/* A diagnostics object that collects errors and prints nothing (or NULL). */
struct fy_diag *sw__yaml_silent_diag(void)
{
    struct fy_diag_cfg cfg;
    fy_diag_cfg_default(&cfg);
    cfg.fp = NULL;
    cfg.output_fn = silent_output;
    cfg.colorize = false;
    struct fy_diag *diag = fy_diag_create(&cfg);
    if (diag) fy_diag_set_collect_errors(diag, true);
    return diag;
}

/* Line and column (1-based) of a node, from libfyaml's own report. */
void sw__yaml_node_pos(struct fy_node *n, int *line, int *col)
{
    *line = 0;
    *col = 0;
    if (!n) return;
    struct fy_diag *diag = sw__yaml_silent_diag();
    if (!diag) return;
    fy_diag_node_report(diag, n, FYET_ERROR, "position");
    void *it = NULL;
    struct fy_diag_error *e = fy_diag_errors_iterate(diag, &it);
    if (e) {
        *line = e->line;
        *col = e->column;
    }
    fy_diag_destroy(diag);
    if (*line > 0) return;
    /* An empty value has no position: use its key's. */
    struct fy_node *parent = fy_node_get_parent(n);
    if (parent && fy_node_get_type(parent) == FYNT_MAPPING) {
        void *pit = NULL;
        struct fy_node_pair *p;
        while ((p = fy_node_mapping_iterate(parent, &pit)))
            if (fy_node_pair_value(p) == n && fy_node_pair_key(p) && fy_node_pair_key(p) != n) {
                sw__yaml_node_pos(fy_node_pair_key(p), line, col);
                return;
            }
    }
}

/* "file:line:col: message" at node n (or "file: message" without a node). */
int sw__yaml_err(const char *file, struct fy_node *n, int status, const char *fmt, ...)
{
    char msg[768];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    int line, col;
    sw__yaml_node_pos(n, &line, &col);
    if (line > 0) return sw__seterr(status, "%s:%d:%d: %s", file, line, col, msg);
    return sw__seterr(status, "%s: %s", file, msg);
}

/* Prefix the current message (from another sidewind call) with a position. */
int sw__yaml_prefix_err(const char *file, struct fy_node *n, int status)
{
    char msg[1024];
    snprintf(msg, sizeof msg, "%s", sw_errmsg());
    return sw__yaml_err(file, n, status, "%s", msg);
}

/* ---- reading ------------------------------------------------------------ */

int sw__read_text_file(const char *path, const char *what, char **text, size_t *len)
{
    *text = NULL;
    *len = 0;
    if (!path || !*path) return sw__seterr(SW_ERR_INVALID, "no %s file name given", what);
    int err;
    switch (sw__read_whole(path, SW_MAX_INPUT_BYTES, text, len, &err)) {
    case 0: return SW_OK;
    case SW__READ_OPEN: return sw__seterr(SW_ERR_IO, "%s: cannot open %s file: %s", path, what, strerror(err));
    case SW__READ_LIMIT:
        return sw__seterr(SW_ERR_IO, "%s: %s file is larger than the limit of %zu bytes", path, what,
                          SW_MAX_INPUT_BYTES);
    case SW__READ_NOMEM: return sw__seterr(SW_ERR_NOMEM, "%s: out of memory reading the %s file", path, what);
    default: return sw__seterr(SW_ERR_IO, "%s: cannot read %s file: %s", path, what, strerror(err));
    }
}

/* The first byte that is not valid UTF-8 (line/col 1-based), or 0.  Every
 * text handed to libfyaml goes through this first: libfyaml 0.8 loops
 * forever on some invalid UTF-8 after a directive ("%#" then 0xff bytes;
 * found by tests/fuzz/fuzz_study), and YAML must be Unicode anyway. */
long sw__utf8_next(const unsigned char *s, size_t n, size_t *len)
{
    static const long min[5] = {0, 0, 0x80, 0x800, 0x10000};
    size_t k = s[0] < 0x80 ? 1 : (s[0] & 0xE0) == 0xC0 ? 2 : (s[0] & 0xF0) == 0xE0 ? 3 : (s[0] & 0xF8) == 0xF0 ? 4 : 0;
    if (!k || k > n) return -1;
    long c = k == 1 ? s[0] : s[0] & (0x7F >> k);
    for (size_t j = 1; j < k; j++) {
        if ((s[j] & 0xC0) != 0x80) return -1;
        c = (c << 6) | (s[j] & 0x3F);
    }
    if (c < min[k] || c > 0x10FFFF || (c >= 0xD800 && c <= 0xDFFF)) return -1;
    *len = k;
    return c;
}

int sw__check_utf8(const char *file, const char *s, size_t n)
{
    const unsigned char *p = (const unsigned char *)s;
    int line = 1, col = 1;
    for (size_t i = 0; i < n;) {
        unsigned c = p[i];
        size_t k = 1;
        int ok = sw__utf8_next(p + i, n - i, &k) > 0; /* a NUL is not text either */
        if (!ok)
            return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: the file is not UTF-8 text (byte 0x%02x)", file, line,
                              col, c);
        if (c == '\n') {
            line++;
            col = 1;
        } else {
            col++;
        }
        i += k;
    }
    return SW_OK;
}

/* ---- parsing ------------------------------------------------------------ */

void sw__yaml_close(sw__yaml_doc *y)
{
    if (y->doc) fy_parse_document_destroy(y->fyp, y->doc);
    if (y->fyp) fy_parser_destroy(y->fyp);
    if (y->diag) fy_diag_destroy(y->diag);
    memset(y, 0, sizeof *y);
}

/* The first collected libfyaml error as "file:line:col: message". */
int sw__yaml_syntax_err(sw__yaml_doc *y)
{
    void *it = NULL;
    struct fy_diag_error *e;
    while ((e = fy_diag_errors_iterate(y->diag, &it)))
        if (e->type >= FYET_ERROR)
            return sw__seterr(SW_ERR_PARSE, "%s:%d:%d: %s", y->file, e->line, e->column,
                              e->msg ? e->msg : "syntax error");
    return sw__seterr(SW_ERR_PARSE, "%s: YAML syntax error", y->file);
}

/* Only blanks and comments: the document is empty. */
int sw__yaml_blank(const char *s, size_t n)
{
    int in_comment = 0;
    for (size_t i = 0; i < n; i++) {
        char c = s[i];
        if (c == '\n' || c == '\r') in_comment = 0;
        else if (in_comment) continue;
        else if (c == '#') in_comment = 1;
        else if (c != ' ' && c != '\t' && c != '\f' && c != '\v') {
            /* a UTF-8 byte order mark at the very start */
            if (i == 0 && n >= 3 && (unsigned char)s[0] == 0xEF && (unsigned char)s[1] == 0xBB &&
                (unsigned char)s[2] == 0xBF) {
                i += 2;
                continue;
            }
            return 0;
        }
    }
    return 1;
}

/* Parse one YAML document whose root must be a mapping. */
int sw__yaml_open(sw__yaml_doc *y, const char *text, size_t len, const char *file, const char *what,
                     struct fy_node **root)
{
    memset(y, 0, sizeof *y);
    y->file = file;
    *root = NULL;
    if (len > SW_MAX_INPUT_BYTES)
        return sw__seterr(SW_ERR_IO, "%s: %s input is larger than the limit of %zu bytes", file, what,
                          SW_MAX_INPUT_BYTES);
    if (!text && len) return sw__seterr(SW_ERR_INVALID, "%s: no text given", file);
    int st = sw__check_utf8(file, text, len);
    if (st) return st;
    if (len == 0 || sw__yaml_blank(text, len))
        return sw__seterr(SW_ERR_PARSE,
                          "%s: the %s file is empty; give at least one key (an empty mapping '{}' means "
                          "all defaults)", file, what);

    y->diag = sw__yaml_silent_diag();
    if (!y->diag) return sw__seterr(SW_ERR_NOMEM, "%s: cannot create the YAML diagnostics", file);

    struct fy_parse_cfg pcfg;
    memset(&pcfg, 0, sizeof pcfg);
    /* Duplicate keys are allowed here so that we report them ourselves,
     * with the dotted key and both positions. */
    pcfg.flags = (enum fy_parse_cfg_flags)(FYPCF_QUIET | FYPCF_DEFAULT_VERSION_1_2 | FYPCF_JSON_NONE |
                                           FYPCF_ALLOW_DUPLICATE_KEYS);
    pcfg.diag = y->diag;
    y->fyp = fy_parser_create(&pcfg);
    if (!y->fyp) {
        sw__yaml_close(y);
        return sw__seterr(SW_ERR_NOMEM, "%s: cannot create the YAML parser", file);
    }
    if (fy_parser_set_string(y->fyp, text, len) != 0) {
        int e = sw__yaml_syntax_err(y);
        sw__yaml_close(y);
        return e;
    }
    y->doc = fy_parse_load_document(y->fyp);
    if (!y->doc || fy_diag_got_error(y->diag)) {
        int e = fy_diag_got_error(y->diag) ? sw__yaml_syntax_err(y)
                                           : sw__seterr(SW_ERR_PARSE, "%s: no YAML document found", file);
        sw__yaml_close(y);
        return e;
    }
    struct fy_document *second = fy_parse_load_document(y->fyp);
    if (second || fy_diag_got_error(y->diag)) {
        int e;
        if (second) {
            e = sw__yaml_err(file, fy_document_root(second), SW_ERR_PARSE,
                         "a second YAML document: a %s file holds one document", what);
            fy_parse_document_destroy(y->fyp, second);
        } else {
            e = sw__yaml_syntax_err(y);
        }
        sw__yaml_close(y);
        return e;
    }
    struct fy_node *r = fy_document_root(y->doc);
    if (!r) {
        sw__yaml_close(y);
        return sw__seterr(SW_ERR_PARSE, "%s: the %s file is empty; give at least one key", file, what);
    }
    if (fy_node_get_type(r) != FYNT_MAPPING) {
        int e = sw__yaml_err(file, r, SW_ERR_PARSE, "a %s file must be a mapping of keys to values", what);
        sw__yaml_close(y);
        return e;
    }
    *root = r;
    return SW_OK;
}

/* ---- scalars ------------------------------------------------------------ */

int sw__yaml_is_plain(struct fy_node *n) { return fy_node_get_style(n) == FYNS_PLAIN; }

int sw__text_is(const char *t, size_t n, const char *w) { return strlen(w) == n && memcmp(t, w, n) == 0; }

/* Whether t (n bytes) is one of the nw words w. */
int sw__text_among(const char *t, size_t n, const char *const *w, size_t nw)
{
    for (size_t i = 0; i < nw; i++)
        if (sw__text_is(t, n, w[i])) return 1;
    return 0;
}

int sw__yaml_is_null_text(const char *t, size_t n)
{
    static const char *const w[] = {"~", "null", "Null", "NULL"};
    return n == 0 || sw__text_among(t, n, w, sizeof w / sizeof w[0]);
}

int sw__yaml_is_bool_text(const char *t, size_t n)
{
    static const char *const w[] = {"true", "True", "TRUE", "false", "False", "FALSE"};
    return sw__text_among(t, n, w, sizeof w / sizeof w[0]);
}

int sw__yaml_is_nonfinite_text(const char *t, size_t n)
{
    if (n > 0 && (t[0] == '+' || t[0] == '-')) {
        t++;
        n--;
    }
    static const char *const w[] = {".inf", ".Inf", ".INF", ".nan", ".NaN", ".NAN"};
    return sw__text_among(t, n, w, sizeof w / sizeof w[0]);
}

/* The YAML 1.2 core / JSON decimal grammar:
 * [-+]? ( digits ( . digits? )? | . digits ) ( [eE] [-+]? digits )? */
int sw__yaml_decimal(const char *t, size_t n)
{
    size_t i = 0, digits = 0;
    if (i < n && (t[i] == '+' || t[i] == '-')) i++;
    while (i < n && t[i] >= '0' && t[i] <= '9') { i++; digits++; }
    if (i < n && t[i] == '.') {
        i++;
        while (i < n && t[i] >= '0' && t[i] <= '9') { i++; digits++; }
    }
    if (digits == 0) return 0;
    if (i < n && (t[i] == 'e' || t[i] == 'E')) {
        i++;
        if (i < n && (t[i] == '+' || t[i] == '-')) i++;
        size_t ed = 0;
        while (i < n && t[i] >= '0' && t[i] <= '9') { i++; ed++; }
        if (ed == 0) return 0;
    }
    return i == n;
}

/* Kind of a value, for messages: "a mapping", "the string \"60\"", ... */
void sw__yaml_describe(struct fy_node *n, char *buf, size_t cap)
{
    if (!n) {
        snprintf(buf, cap, "nothing");
        return;
    }
    switch (fy_node_get_type(n)) {
    case FYNT_MAPPING: snprintf(buf, cap, "a mapping"); return;
    case FYNT_SEQUENCE: snprintf(buf, cap, "a sequence"); return;
    default: break;
    }
    if (fy_node_is_alias(n)) {
        snprintf(buf, cap, "an alias");
        return;
    }
    size_t len = 0;
    const char *t = fy_node_get_scalar(n, &len);
    if (!t) t = "";
    int shown = len > 40 ? 40 : (int)len;
    const char *more = len > 40 ? "..." : "";
    if (!sw__yaml_is_plain(n)) snprintf(buf, cap, "the string \"%.*s%s\"", shown, t, more);
    else if (sw__yaml_is_null_text(t, len)) snprintf(buf, cap, "null (an empty value)");
    else if (sw__yaml_is_bool_text(t, len)) snprintf(buf, cap, "the boolean '%.*s'", shown, t);
    else snprintf(buf, cap, "'%.*s%s'", shown, t, more);
}

/* "key: expected WANT, got <what n is>SUFFIX" at node n. */
int sw__yaml_expected(const char *file, struct fy_node *n, const char *key, const char *want, const char *suffix)
{
    char what[96];
    sw__yaml_describe(n, what, sizeof what);
    return sw__yaml_err(file, n, SW_ERR_PARSE, "%s: expected %s, got %s%s", key, want, what, suffix);
}

/* The text of the scalar n given for `key`, which should be WANT ("a
 * number"): an error for nothing, a collection, an alias or a tag other
 * than tag_a or tag_b (may be NULL); *tagged says whether n has a tag. */
int sw__yaml_scalar_text(const char *file, struct fy_node *n, const char *key, const char *want, const char *tag_a,
                       const char *tag_b, const char **t, size_t *len, int *tagged)
{
    if (!n || fy_node_get_type(n) != FYNT_SCALAR || fy_node_is_alias(n)) return sw__yaml_expected(file, n, key, want, "");
    size_t tl = 0;
    const char *tag = fy_node_get_tag(n, &tl);
    *tagged = tag != NULL && tl > 0;
    if (*tagged && !sw__text_is(tag, tl, tag_a) && !(tag_b && sw__text_is(tag, tl, tag_b)))
        return sw__yaml_err(file, n, SW_ERR_PARSE, "%s: expected %s, got a value tagged '%.*s'", key, want, (int)tl,
                        tag);
    *len = 0;
    *t = fy_node_get_scalar(n, len);
    if (!*t) *t = "";
    return SW_OK;
}

/* A finite number from a plain decimal scalar. */
int sw__yaml_number(const char *file, struct fy_node *n, const char *key, double *out)
{
    const char *t = "";
    size_t len = 0;
    int tagged = 0;
    int st = sw__yaml_scalar_text(file, n, key, "a number", "tag:yaml.org,2002:float", "tag:yaml.org,2002:int", &t, &len,
                         &tagged);
    if (st) return st;
    if (!sw__yaml_is_plain(n) && !tagged) return sw__yaml_expected(file, n, key, "a number", " (leave out the quotes)");
    if (sw__yaml_is_nonfinite_text(t, len))
        return sw__yaml_err(file, n, SW_ERR_RANGE, "%s: value must be a finite number, got '%.*s'", key,
                        (int)len, t);
    if (!sw__yaml_decimal(t, len)) return sw__yaml_expected(file, n, key, "a number", "");
    char buf[512];
    if (len >= sizeof buf)
        return sw__yaml_err(file, n, SW_ERR_LIMIT, "%s: number of %zu characters is too long", key, len);
    memcpy(buf, t, len);
    buf[len] = '\0';
    errno = 0;
    char *end;
    double v = strtod(buf, &end);
    if (*end != '\0')
        return sw__yaml_err(file, n, SW_ERR_PARSE, "%s: expected a number, got '%s'", key, buf);
    if (!isfinite(v))
        return sw__yaml_err(file, n, SW_ERR_RANGE, "%s: value must be a finite number, got '%s'", key, buf);
    *out = v;
    return SW_OK;
}

/* A string value (any scalar style; not null, not a collection). */
int sw__yaml_string(const char *file, struct fy_node *n, const char *key, char *out, size_t cap)
{
    const char *t = "";
    size_t len = 0;
    int tagged = 0;
    int st = sw__yaml_scalar_text(file, n, key, "a string", "tag:yaml.org,2002:str", NULL, &t, &len, &tagged);
    if (st) return st;
    if (sw__yaml_is_plain(n) && !tagged && (sw__yaml_is_null_text(t, len) || sw__yaml_is_bool_text(t, len)))
        return sw__yaml_expected(file, n, key, "a string", "");
    if (len >= cap)
        return sw__yaml_err(file, n, SW_ERR_LIMIT, "%s: %zu bytes is too long (at most %zu)", key, len, cap - 1);
    for (size_t i = 0; i < len; i++) {
        unsigned char c = (unsigned char)t[i];
        if (c < 0x20 || c == 0x7F)
            return sw__yaml_err(file, n, SW_ERR_PARSE, "%s: control characters are not allowed", key);
    }
    memcpy(out, t, len);
    out[len] = '\0';
    return SW_OK;
}

int sw__yaml_check_dup(const char *file, sw__yaml_seen *s, const char *full, struct fy_node *k)
{
    for (int i = 0; i < s->n; i++)
        if (!strcmp(s->key[i], full)) {
            int l, c;
            sw__yaml_node_pos(s->node[i], &l, &c);
            return sw__yaml_err(file, k, SW_ERR_PARSE, "duplicate key '%s' (first given at line %d, column %d)",
                            full, l, c);
        }
    if (s->n < SW__YAML_SEEN_MAX) {
        snprintf(s->key[s->n], sizeof s->key[0], "%s", full);
        s->node[s->n] = k;
        s->n++;
    }
    return SW_OK;
}

/* The text of key node k of a mapping into buf, "section.key" inside a
 * section: an error for a key that is not a plain scalar or was given
 * before in the same mapping (seen). */
int sw__yaml_key(const char *file, struct fy_node *k, const char *section, sw__yaml_seen *seen, char *buf,
                    size_t cap)
{
    if (!k || fy_node_get_type(k) != FYNT_SCALAR || fy_node_is_alias(k))
        return sw__yaml_err(file, k, SW_ERR_PARSE, "%s%skeys must be plain names, not %s", section ? section : "",
                        section ? ": " : "",
                        !k ? "empty" : fy_node_get_type(k) == FYNT_MAPPING ? "mappings" :
                        fy_node_get_type(k) == FYNT_SEQUENCE ? "sequences" : "aliases");
    size_t len = 0;
    const char *t = fy_node_get_scalar(k, &len);
    if (!t) t = "";
    char leaf[96];
    if (len >= sizeof leaf) len = sizeof leaf - 1;
    memcpy(leaf, t, len);
    leaf[len] = '\0';
    if (strlen(leaf) != len) /* an embedded NUL */
        return sw__yaml_err(file, k, SW_ERR_PARSE, "key holds a NUL character");
    if (section) snprintf(buf, cap, "%s.%s", section, leaf);
    else snprintf(buf, cap, "%s", leaf);
    return sw__yaml_check_dup(file, seen, buf, k);
}
