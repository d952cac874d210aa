/* Reading back the JSON files sidewind writes (base/json_read.h): the file
 * read whole, parsed with libfyaml in JSON mode (diagnostics collected by
 * base/yaml.h's silent sink, never printed), and tolerant accessors.  A
 * file of its own because the optimizer's and the export's readers
 * (src/optimize/read.c, src/parts/read.c) share it, and it is looser than
 * the strict reader of input files (base/yaml.c) on purpose. */
#include <errno.h>
#include <libfyaml.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "base/json_read.h"
#include "base/yaml.h"

#define MAX_FILE_BYTES ((size_t)256 << 20)

int sw__output_read(const char *path, char **out, size_t *len)
{
    int err;
    switch (sw__read_whole(path, MAX_FILE_BYTES, out, len, &err)) {
    case 0: return SW_OK;
    case SW__READ_OPEN: return sw__seterr(SW_ERR_IO, "%s: cannot read: %s", path, strerror(err));
    case SW__READ_LIMIT: return sw__seterr(SW_ERR_LIMIT, "%s: larger than %zu bytes", path, MAX_FILE_BYTES);
    case SW__READ_NOMEM: return sw__seterr(SW_ERR_NOMEM, "out of memory reading %s", path);
    default: return sw__seterr(SW_ERR_IO, "%s: read error", path);
    }
}

void sw__json_close(sw__json *j)
{
    if (j->doc) fy_document_destroy(j->doc);
    if (j->diag) fy_diag_destroy(j->diag);
    free(j->text);
    memset(j, 0, sizeof *j);
}

int sw__json_open(sw__json *j, const char *path, char *text, size_t len)
{
    memset(j, 0, sizeof *j);
    j->text = text;
    int u8 = sw__check_utf8(path, text, len); /* libfyaml can hang on invalid UTF-8 */
    if (u8) {
        sw__json_close(j);
        return u8;
    }
    j->diag = sw__yaml_silent_diag();
    if (!j->diag) {
        sw__json_close(j);
        return sw__seterr(SW_ERR_NOMEM, "%s: cannot create the JSON diagnostics", path);
    }
    struct fy_parse_cfg pc;
    memset(&pc, 0, sizeof pc);
    pc.flags = (enum fy_parse_cfg_flags)(FYPCF_QUIET | FYPCF_JSON_FORCE);
    pc.diag = j->diag;
    j->doc = fy_document_build_from_string(&pc, text, len);
    if (!j->doc || fy_diag_got_error(j->diag)) {
        void *it = NULL;
        struct fy_diag_error *e;
        int st = sw__seterr(SW_ERR_PARSE, "%s: not valid JSON", path);
        while ((e = fy_diag_errors_iterate(j->diag, &it)))
            if (e->type >= FYET_ERROR) {
                st = sw__seterr(SW_ERR_PARSE, "%s:%d:%d: %s", path, e->line, e->column, e->msg ? e->msg : "syntax error");
                break;
            }
        sw__json_close(j);
        return st;
    }
    j->root = fy_document_root(j->doc);
    if (!j->root || fy_node_get_type(j->root) != FYNT_MAPPING) {
        sw__json_close(j);
        return sw__seterr(SW_ERR_PARSE, "%s: the JSON document is not an object", path);
    }
    return SW_OK;
}

struct fy_node *sw__json_get(struct fy_node *n, const char *key)
{
    if (!n || fy_node_get_type(n) != FYNT_MAPPING) return NULL;
    void *it = NULL;
    struct fy_node_pair *p;
    size_t kl = strlen(key);
    while ((p = fy_node_mapping_iterate(n, &it))) {
        size_t l;
        const char *k = fy_node_get_scalar(fy_node_pair_key(p), &l);
        if (k && l == kl && !memcmp(k, key, kl)) return fy_node_pair_value(p);
    }
    return NULL;
}

const char *sw__json_scalar(struct fy_node *n, char *buf, size_t cap)
{
    if (!n || fy_node_get_type(n) != FYNT_SCALAR) return NULL;
    size_t l;
    const char *s = fy_node_get_scalar(n, &l);
    if (!s) return NULL;
    if (l >= cap) l = cap - 1;
    memcpy(buf, s, l);
    buf[l] = '\0';
    return buf;
}

double sw__json_num_node(struct fy_node *n)
{
    char b[64];
    const char *s = sw__json_scalar(n, b, sizeof b);
    if (!s || !*s) return NAN;
    char *end;
    double v = strtod(s, &end);
    return *end ? NAN : v;
}

double sw__json_num(struct fy_node *n, const char *key) { return sw__json_num_node(sw__json_get(n, key)); }

long sw__json_long(struct fy_node *n, const char *key, long def)
{
    double v = sw__json_num(n, key);
    return isfinite(v) ? (long)v : def;
}

int sw__json_bool(struct fy_node *n, const char *key)
{
    char b[16];
    const char *s = sw__json_scalar(sw__json_get(n, key), b, sizeof b);
    if (!s) return -1;
    return !strcmp(s, "true") ? 1 : !strcmp(s, "false") ? 0 : -1;
}

void sw__json_str(struct fy_node *n, const char *key, char *out, size_t cap)
{
    out[0] = '\0';
    const char *s = sw__json_scalar(sw__json_get(n, key), out, cap);
    if (!s || !strcmp(out, "null")) out[0] = '\0';
}
