/* The kind of a sidewind file (sw_file_kind_of, issue 17): design,
 * terrain, study, case study, hole-set problem or experiments file, told by
 * its top-level keys, so that a command given the wrong kind can say which
 * command reads it instead of "did you mean" over its own keys.  Here in
 * optimize/ because that is the lowest layer that knows every kind (the
 * study and hole-set readers are problem_file.c, cases_file.c and
 * holes_file.c; design and terrain keys come from model/).  Reads the file
 * once, parses it silently and leaves the error message alone. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libfyaml.h>

#include "base/internal.h"
#include "base/yaml.h"
#include "model/files.h"
#include "sidewind/io.h"

const char *sw_file_kind_str(sw_file_kind k)
{
    switch (k) {
    case SW_FILE_DESIGN: return "design file";
    case SW_FILE_TERRAIN: return "terrain file";
    case SW_FILE_STUDY: return "study file";
    case SW_FILE_CASE_STUDY: return "case study";
    case SW_FILE_HOLES: return "hole-set problem";
    case SW_FILE_EXPERIMENTS: return "experiments file";
    default: return "unknown";
    }
}

/* A CSV experiments file: its first line that is neither blank nor a
 * comment is a header with a speed_mm_s column (docs/experiments.md). */
static int csv_experiments(const char *t, size_t n)
{
    size_t i = 0;
    while (i < n) {
        size_t e = i;
        while (e < n && t[e] != '\n') e++;
        size_t b = i;
        while (b < e && (t[b] == ' ' || t[b] == '\t' || t[b] == '\r')) b++;
        if (b < e && t[b] != '#') {
            const char *w = "speed_mm_s";
            size_t wl = strlen(w);
            for (size_t j = b; j + wl <= e; j++)
                if (!memcmp(t + j, w, wl) && (j == b || t[j - 1] == ',') && (j + wl == e || t[j + wl] == ',' ||
                                                                              t[j + wl] == '\r'))
                    return memchr(t + b, ',', e - b) != NULL;
            return 0;
        }
        i = e + 1;
    }
    return 0;
}

typedef struct keys_seen {
    int design, cases, study, holes, rows, terrain, design_word;
} keys_seen;

static void see(keys_seen *s, const char *k)
{
    if (!strcmp(k, "design")) s->design = 1;
    else if (!strcmp(k, "cases")) s->cases = 1;
    else if (!strcmp(k, "variables") || !strcmp(k, "objective") || !strcmp(k, "objectives") || !strcmp(k, "front"))
        s->study = 1;
    else if (!strcmp(k, "k") || !strcmp(k, "grid") || !strcmp(k, "refine")) s->holes = 1;
    else if (!strcmp(k, "rows")) s->rows = 1;
    else if (sw__file_is_terrain_word(k)) s->terrain = 1;
    else if (sw__file_is_design_word(k)) s->design_word = 1;
}

static sw_file_kind from_keys(const keys_seen *s)
{
    if (s->rows) return SW_FILE_EXPERIMENTS; /* design:, notes:, rows: */
    if (s->design) {
        if (s->holes) return SW_FILE_HOLES;
        if (s->cases) return SW_FILE_CASE_STUDY;
        if (s->study) return SW_FILE_STUDY;
        return SW_FILE_UNKNOWN;
    }
    if (s->terrain) return SW_FILE_TERRAIN;
    if (s->design_word) return SW_FILE_DESIGN;
    return SW_FILE_UNKNOWN;
}

static sw_file_kind kind_of_text(const char *path, const char *text, size_t len)
{
    if (csv_experiments(text, len)) return SW_FILE_EXPERIMENTS;
    sw__yaml_doc y;
    struct fy_node *root = NULL;
    sw_file_kind k = SW_FILE_UNKNOWN;
    if (!sw__yaml_open(&y, text, len, path, "sidewind", &root)) {
        keys_seen s = {0};
        void *it = NULL;
        struct fy_node_pair *p;
        while ((p = fy_node_mapping_iterate(root, &it))) {
            struct fy_node *kn = fy_node_pair_key(p);
            size_t kl = 0;
            const char *kt = kn && fy_node_is_scalar(kn) ? fy_node_get_scalar(kn, &kl) : NULL;
            char key[96];
            if (!kt || kl >= sizeof key) continue;
            memcpy(key, kt, kl);
            key[kl] = '\0';
            see(&s, key);
        }
        k = from_keys(&s);
    }
    sw__yaml_close(&y);
    return k;
}

sw_file_kind sw_file_kind_of(const char *path)
{
    if (!path || !*path) return SW_FILE_UNKNOWN;
    char saved[1024]; /* the caller's error message, kept */
    snprintf(saved, sizeof saved, "%s", sw_errmsg());
    char *text = NULL;
    size_t len = 0;
    sw_file_kind k = SW_FILE_UNKNOWN;
    if (!sw__read_text_file(path, "sidewind", &text, &len)) k = kind_of_text(path, text, len);
    free(text);
    if (saved[0]) sw__seterr(SW_OK, "%s", saved);
    else sw_errclear();
    return k;
}
