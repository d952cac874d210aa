/* Provenance of exported parts: the design's SHA-256 (parts.json
 * "design_sha256") and the label every mesh file carries (the 80-byte
 * header of a binary STL, the 3MF's metadata) naming the tool's version,
 * the design and the part.  A file of its own: what identifies an export,
 * apart from the shapes (build.c) and the file formats (meshfile.c). */
#define _POSIX_C_SOURCE 200809L

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "parts/internal.h"
#include "sidewind/io.h"

/* The hash of the design as the tool writes it: the text of
 * sw_design_write_yaml (what `sidewind design show` prints and optimize
 * writes as best.yaml: every key resolved, `mass_g: auto` kept as "auto",
 * the derived quantities as comments), so that a design loaded from any
 * file, or built in code, hashes the same as its canonical text. */
int parts_design_sha256(const sw_design *d, char out[65])
{
    out[0] = '\0';
    char *buf = NULL;
    size_t len = 0;
    FILE *f = sw__open_memstream(&buf, &len);
    if (!f) return sw__seterr(SW_ERR_NOMEM, "out of memory hashing the design");
    int st = sw_design_write_yaml(f, d);
    if (fclose(f) != 0 && !st) st = sw__seterr(SW_ERR_NOMEM, "out of memory hashing the design");
    if (!st) sw__sha256_hex(buf, len, out);
    free(buf);
    return st;
}

/* "sidewind 0.1.0 design huang2023 part shell sha256 0123456789ab": at
 * most 79 characters (the design's name shortened if it must be), never
 * starting with "solid" (a binary STL header that does reads as ASCII). */
void parts_file_label(char *buf, size_t cap, const char *design, const char *part, const char *sha256)
{
    char tail[96];
    snprintf(tail, sizeof tail, " part %s sha256 %.12s", part, sha256 && *sha256 ? sha256 : "-");
    char head[32];
    snprintf(head, sizeof head, "sidewind %s design ", sw_version());
    size_t room = PARTS_LABEL_MAX > strlen(head) + strlen(tail) ? PARTS_LABEL_MAX - strlen(head) - strlen(tail) : 0;
    snprintf(buf, cap, "%s%.*s%s", head, (int)room, design && *design ? design : "-", tail);
}
