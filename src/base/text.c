/* Text helpers every subsystem uses: the "did you mean" matcher (edit
 * distance), which design keys, terrain presets, file keys and quantity
 * names all suggest with. */
#include <string.h>

#include "base/internal.h"

/* Levenshtein distance, capped strings (keys are short). */
static size_t edit_distance(const char *a, const char *b)
{
    size_t la = strlen(a), lb = strlen(b);
    if (la > 63) la = 63;
    if (lb > 63) lb = 63;
    size_t row[64];
    for (size_t j = 0; j <= lb; j++) row[j] = j;
    for (size_t i = 1; i <= la; i++) {
        size_t diag = row[0];
        row[0] = i;
        for (size_t j = 1; j <= lb; j++) {
            size_t up = row[j];
            size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            size_t best = diag + cost;
            if (row[j] + 1 < best) best = row[j] + 1;
            if (row[j - 1] + 1 < best) best = row[j - 1] + 1;
            row[j] = best;
            diag = up;
        }
    }
    return row[lb];
}

/* 1 if name (or its part after the section) is key with a suffix after an
 * underscore: "anchor.slope" in "anchor.slope_deg", "zeta" in
 * "zeta_N_per_cm3". */
static int extends(const char *key, size_t kl, const char *name)
{
    const char *dot = strchr(name, '.');
    if (!strncmp(name, key, kl) && name[kl] == '_') return 1;
    return dot && !strncmp(dot + 1, key, kl) && dot[1 + kl] == '_';
}

const char *sw__suggest_among(const char *key, const char *const *names, size_t n)
{
    /* a key with its unit left out: the shortest name it extends
     * ("anchor.slope" -> anchor.slope_deg, not anchor.slope_holes_deg) */
    size_t kl = strlen(key);
    const char *pre = NULL;
    for (size_t i = 0; kl > 0 && i < n; i++)
        if (extends(key, kl, names[i]) && (!pre || strlen(names[i]) < strlen(pre))) pre = names[i];
    if (pre) return pre;
    const char *best = NULL;
    size_t bestd = (size_t)-1;
    for (size_t i = 0; i < n; i++) {
        size_t dist = edit_distance(key, names[i]);
        /* also match the part after the section: "helix_angle" */
        const char *dot = strchr(names[i], '.');
        if (dot) {
            size_t d2 = edit_distance(key, dot + 1);
            if (d2 < dist) dist = d2;
        }
        if (dist < bestd) {
            bestd = dist;
            best = names[i];
        }
    }
    size_t lim = strlen(key) / 2 + 2;
    return bestd <= lim ? best : NULL;
}

