/* STL files without assimp: what the mesh reader (src/model/mesh.c) checks
 * before it reads a file, and the reader of binary STL itself.
 *
 * Precheck.  assimp decides binary vs ASCII itself (binary when the size is
 * exactly 84 + 50 n, else ASCII when the text starts with "solid") and
 * accepts some broken files silently: a truncated binary STL whose 80-byte
 * header starts with "solid" (most exporters write that, both reference
 * parts do) is parsed as ASCII, an ASCII file cut short without "endsolid"
 * loads with whatever facets were complete, "nan" coordinates pass.  So the
 * file is checked here first (size, format, declared count, limit; for
 * ASCII a scan of the whole text) and mesh.c checks assimp's result after.
 * A file that is neither kind of STL goes to assimp as another format when
 * its name says so (sw__stl_precheck's other_ok), else it gets the STL
 * diagnosis (truncated, trailing data, not STL).
 *
 * Binary reader.  A binary STL is 84 + 50 n bytes of fixed records, so it
 * is read here directly, at the speed of the disk cache (a few ms for
 * 154 000 facets, where assimp's import took ~0.2 s): the 9 little-endian
 * floats of each facet are decoded byte by byte (any host), converted to
 * double exactly and scaled, in the file's order, exactly as assimp's
 * importer stores them (its float vertices, converted and scaled in
 * mesh.c), so both give the same triangles bit for bit (tests/
 * test_mesh_read.c).  A file of its own: it knows the STL format, mesh.c
 * the libraries and the force. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE /* madvise, MADV_HUGEPAGE */

#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/stat.h>

#include "base/internal.h"
#include "model/stl.h"

#define STL_HEAD_BYTES 512

static int is_space_char(unsigned char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* Text: no NUL, no control characters but white space, which a binary
 * header followed by its triangle count is not. */
static int looks_text(const unsigned char *buf, size_t n)
{
    for (size_t j = 0; j < n; j++)
        if (buf[j] == 0 || (buf[j] < 32 && !is_space_char(buf[j])) || buf[j] == 127) return 0;
    return 1;
}

/* ASCII STL as assimp sees it: "solid" after leading white space; on top,
 * the first bytes must be text. */
static int looks_ascii(const unsigned char *buf, size_t n)
{
    size_t i = 0;
    while (i < n && is_space_char(buf[i])) i++;
    if (n - i < 5 || memcmp(buf + i, "solid", 5) != 0) return 0;
    return looks_text(buf, n);
}

/* Scan an ASCII STL for what assimp lets through: every facet must have
 * exactly three vertices (assimp only logs a wrong count and fails later
 * only if its vertex and normal totals happen not to match), every vertex
 * coordinate must be a finite number (assimp reads "abc" as 0 and "nan" as
 * NaN), and the file must end with "endsolid" (assimp loads a file cut short
 * between two facets without complaint).  Tokens are read as assimp reads
 * them: "solid" takes the next token on its line as the name, "endsolid"
 * the rest of its line.  Counts the facets into *nfacet.  Messages are
 * "path:line: ...". */
/* The scanner's state between tokens. */
typedef struct stl_scan {
    const char *path;
    size_t nf;                  /* facets opened */
    long line, tokline, facet_line, num_line;
    int toolong, skip_line, skip_name, ended, in_facet, verts, coords_left;
    /* assimp reads "facet normal nx ny nz" and "vertex x y z" each from one
     * line and throws otherwise (leaking its half-built mesh; found by
     * tests/fuzz/fuzz_stl): check that here, with a message of our own */
    int want_normal, normal_left;
} stl_scan;

/* One number of a "facet normal" or "vertex" line. */
static int scan_number(stl_scan *s, const char *tok)
{
    const char *path = s->path;
    if (s->tokline != s->num_line)
        return sw__seterr(SW_ERR_PARSE, "%s:%ld: '%s' needs its three numbers on its own line", path, s->num_line,
                          s->normal_left > 0 ? "facet normal" : "vertex");
    char *end;
    if (s->normal_left > 0) {
        if (s->toolong || (strtod(tok, &end), *end != '\0'))
            return sw__seterr(SW_ERR_PARSE, "%s:%ld: facet normal component '%.32s%s' is not a number", path,
                              s->tokline, tok, s->toolong ? "..." : "");
        s->normal_left--;
        return SW_OK;
    }
    double v = s->toolong ? NAN : strtod(tok, &end);
    if (s->toolong || *end != '\0')
        return sw__seterr(SW_ERR_PARSE, "%s:%ld: vertex coordinate '%.32s%s' is not a number", path, s->tokline,
                          tok, s->toolong ? "..." : "");
    if (!isfinite(v))
        return sw__seterr(SW_ERR_PARSE, "%s:%ld: non-finite vertex coordinate '%s'", path, s->tokline, tok);
    s->coords_left--;
    return SW_OK;
}

/* A keyword: solid / endsolid, facet / endfacet, vertex (others pass). */
static int scan_keyword(stl_scan *s, const char *tok)
{
    const char *path = s->path;
    long tokline = s->tokline;
    if (!strcmp(tok, "solid") || !strcmp(tok, "endsolid")) {
        if (s->in_facet)
            return sw__seterr(SW_ERR_PARSE, "%s:%ld: '%s' inside the facet of line %ld", path, tokline, tok,
                              s->facet_line);
        if (tok[0] == 's') {
            s->skip_name = 1;
            s->ended = 0;
        } else {
            s->skip_line = 1;
            s->ended = 1;
        }
    } else if (!strcmp(tok, "facet") || !strcmp(tok, "endfacet")) {
        int open = tok[0] == 'f';
        if ((s->in_facet && open) || (!s->in_facet && !open) || (!open && s->verts != 3)) {
            if (s->in_facet && s->verts != 3)
                return sw__seterr(SW_ERR_PARSE, "%s:%ld: the facet of line %ld has %d vertices, not 3", path,
                                  tokline, s->facet_line, s->verts);
            return sw__seterr(SW_ERR_PARSE, "%s:%ld: '%s' without %s", path, tokline, tok,
                              open ? "'endfacet' before it" : "a 'facet' before it");
        }
        s->in_facet = open;
        s->ended = 0;
        if (open) {
            s->nf++;
            s->verts = 0;
            s->facet_line = tokline;
            s->want_normal = 1;
        }
    } else if (!strcmp(tok, "vertex")) {
        if (!s->in_facet || s->verts >= 3)
            return s->in_facet ? sw__seterr(SW_ERR_PARSE, "%s:%ld: the facet of line %ld has more than 3 vertices",
                                            path, tokline, s->facet_line)
                               : sw__seterr(SW_ERR_PARSE, "%s:%ld: 'vertex' outside a facet", path, tokline);
        s->verts++;
        s->coords_left = 3;
        s->num_line = tokline;
        s->ended = 0;
    }
    return SW_OK;
}

/* One whole token. */
static int scan_token(stl_scan *s, const char *tok)
{
    if (s->skip_line) return SW_OK; /* the rest of an endsolid line */
    if (s->skip_name) {
        s->skip_name = 0; /* the solid's name */
        return SW_OK;
    }
    if (s->want_normal) {
        s->want_normal = 0;
        if (strcmp(tok, "normal") != 0 || s->tokline != s->facet_line)
            return sw__seterr(SW_ERR_PARSE, "%s:%ld: 'facet' must be followed by 'normal nx ny nz' on its line",
                              s->path, s->facet_line);
        s->normal_left = 3;
        s->num_line = s->tokline;
        return SW_OK;
    }
    if (s->normal_left > 0 || s->coords_left > 0) return scan_number(s, tok);
    return scan_keyword(s, tok);
}

static int ascii_scan(FILE *f, const char *path, size_t *nfacet)
{
    enum { TOKMAX = 64 };
    static const size_t chunk = (size_t)1 << 16;
    unsigned char *buf = sw__malloc(chunk);
    if (!buf) return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", path);
    char tok[TOKMAX + 1];
    size_t toklen = 0;
    stl_scan s = {.path = path, .line = 1, .tokline = 1};
    int rc = SW_OK;
    if (fseeko(f, 0, SEEK_SET) != 0) {
        free(buf);
        return sw__seterr(SW_ERR_IO, "%s: cannot seek: %s", path, strerror(errno));
    }
    for (;;) {
        size_t got = fread(buf, 1, chunk, f);
        if (got == 0 && ferror(f)) {
            rc = sw__seterr(SW_ERR_IO, "%s: read error: %s", path, strerror(errno));
            break;
        }
        int eof = got == 0;
        for (size_t i = 0; i <= got; i++) {
            int c = (i < got) ? buf[i] : (eof ? ' ' : -1);
            if (c < 0) break;
            if (!is_space_char((unsigned char)c) && c != 0) {
                if (toklen == 0) s.tokline = s.line;
                if (toklen < TOKMAX) tok[toklen++] = (char)c;
                else s.toolong = 1;
                continue;
            }
            if (toklen > 0) {
                tok[toklen] = '\0';
                if ((rc = scan_token(&s, tok))) goto out;
                toklen = 0;
                s.toolong = 0;
            }
            if (c == '\n') {
                s.line++;
                s.skip_line = 0;
                s.skip_name = 0;
            }
        }
        if (eof) break;
    }
    if (rc == SW_OK && (s.coords_left > 0 || s.in_facet))
        rc = sw__seterr(SW_ERR_PARSE, "%s:%ld: the file ends inside the facet of line %ld (truncated?)", path, s.line,
                        s.facet_line);
    else if (rc == SW_OK && s.nf > 0 && !s.ended)
        rc = sw__seterr(SW_ERR_PARSE, "%s:%ld: ASCII STL does not end with 'endsolid' (truncated?)", path, s.line);
out:
    free(buf);
    *nfacet = s.nf;
    return rc;
}

int sw__stl_precheck(const char *path, int other_ok, sw__mesh_kind *kind, uint32_t *declared, size_t *nfacet)
{
    struct stat st;
    if (stat(path, &st) != 0) return sw__seterr(SW_ERR_IO, "%s: %s", path, strerror(errno));
    if (S_ISDIR(st.st_mode)) return sw__seterr(SW_ERR_IO, "%s: is a directory, not an STL file", path);
    if (!S_ISREG(st.st_mode)) return sw__seterr(SW_ERR_IO, "%s: not a regular file", path);
    FILE *f = fopen(path, "rb");
    if (!f) return sw__seterr(SW_ERR_IO, "%s: %s", path, strerror(errno));
    long long size = (long long)st.st_size;
    int rc = SW_OK;
    unsigned char head[STL_HEAD_BYTES];
    size_t nh = fread(head, 1, sizeof head, f);
    if (ferror(f)) {
        rc = sw__seterr(SW_ERR_IO, "%s: read error: %s", path, strerror(errno));
        goto done;
    }
    if (size == 0 || nh == 0) {
        rc = sw__seterr(SW_ERR_PARSE, "%s: file is empty (0 bytes), not %s mesh", path, other_ok ? "a" : "an STL");
        goto done;
    }
    uint32_t n = 0;
    if (nh >= 84) {
        /* the STL count is little-endian */
        const unsigned char *c = head + 80;
        n = (uint32_t)c[0] | (uint32_t)c[1] << 8 | (uint32_t)c[2] << 16 | (uint32_t)c[3] << 24;
    }
    long long expect = 84 + 50 * (long long)n;
    if (size >= 84 && size == expect) {
        *kind = SW__MESH_STL_BINARY;
        *declared = n;
        if (n == 0)
            rc = sw__seterr(SW_ERR_PARSE, "%s: binary STL with zero triangles (empty mesh)", path);
        else if ((size_t)n > SW_MESH_MAX_TRIANGLES)
            rc = sw__seterr(SW_ERR_LIMIT, "%s: %lu triangles, more than the limit of %zu", path,
                            (unsigned long)n, SW_MESH_MAX_TRIANGLES);
        goto done;
    }
    if (looks_ascii(head, nh)) {
        *kind = SW__MESH_STL_ASCII;
        *declared = 0;
        rc = ascii_scan(f, path, nfacet);
        if (rc == SW_OK && *nfacet == 0)
            rc = sw__seterr(SW_ERR_PARSE, "%s: ASCII STL with zero triangles (empty mesh)", path);
        else if (rc == SW_OK && *nfacet > SW_MESH_MAX_TRIANGLES)
            rc = sw__seterr(SW_ERR_LIMIT, "%s: %zu triangles, more than the limit of %zu", path, *nfacet,
                            SW_MESH_MAX_TRIANGLES);
        goto done;
    }
    if (other_ok) {
        *kind = SW__MESH_OTHER; /* assimp reads it, mesh.c checks its result */
        *declared = 0;
    } else if (looks_text(head, nh))
        rc = sw__seterr(SW_ERR_PARSE,
                        "%s: not an STL file: text that does not start with 'solid' (a mesh in another format "
                        "is read by its file name's extension: .obj, .ply, .off, .3mf ...)",
                        path);
    else if (size < 84)
        rc = sw__seterr(SW_ERR_PARSE,
                        "%s: not an STL file: %lld bytes is shorter than a binary STL header (84 bytes) "
                        "and the text does not start with 'solid'",
                        path, size);
    else if (size < expect)
        rc = sw__seterr(SW_ERR_PARSE,
                        "%s: truncated binary STL: the header declares %lu triangles (84 + 50 x %lu = %lld "
                        "bytes) but the file has %lld bytes",
                        path, (unsigned long)n, (unsigned long)n, expect, size);
    else
        rc = sw__seterr(SW_ERR_PARSE,
                        "%s: malformed binary STL: the header declares %lu triangles (84 + 50 x %lu = %lld "
                        "bytes) but the file has %lld bytes (corrupt count or trailing data)",
                        path, (unsigned long)n, (unsigned long)n, expect, size);
done:
    fclose(f);
    return rc;
}

/* ------------------------------------------------------------------ */
/* binary STL                                                          */

/* IEEE-754 binary32 floats, as the STL format stores them. */
_Static_assert(sizeof(float) == 4 && FLT_MANT_DIG == 24 && FLT_MAX_EXP == 128, "float is not IEEE binary32");

enum { REC = 50, CHUNK = 4096 }; /* bytes a facet; facets read at once (200 kB) */

static float le_f32(const unsigned char *b)
{
    uint32_t u = (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
    float v;
    memcpy(&v, &u, sizeof v);
    return v;
}

/* Decode m facets of buf into xyz (9 doubles each, times scale).  Returns
 * 0 if every scaled value is finite (then every file value is too: scale
 * is finite and positive), else the index of the first bad value + 1.  The
 * finiteness test is x - x == 0, branch-free so that the loop vectorises. */
static size_t decode(const unsigned char *buf, size_t m, double scale, double *xyz)
{
    int ok = 1;
    for (size_t i = 0; i < m; i++) {
        const unsigned char *p = buf + REC * i + 12; /* after the normal */
        for (int k = 0; k < 9; k++) {
            double s = (double)le_f32(p + 4 * k) * scale;
            xyz[9 * i + (size_t)k] = s;
            ok &= s - s == 0.0;
        }
    }
    if (ok) return 0;
    for (size_t j = 0; j < 9 * m; j++)
        if (!isfinite(xyz[j])) return j + 1;
    return 0; /* not reached */
}

void *sw__mesh_alloc(size_t bytes)
{
#ifdef MADV_HUGEPAGE
    const size_t huge = (size_t)2 << 20;
    if (bytes >= huge / 8) {
        size_t sz = (bytes + huge - 1) / huge * huge;
        void *p = aligned_alloc(huge, sz);
        if (p) (void)madvise(p, sz, MADV_HUGEPAGE);
        return p;
    }
#endif
    return sw__malloc(bytes);
}

int sw__stl_read_binary(sw_mesh *out, const char *path, uint32_t n, double scale)
{
    out->n_tri = 0;
    out->xyz = NULL;
    size_t nt = n;
    double *xyz = sw__mesh_alloc(nt * 9 * sizeof *xyz);
    unsigned char *buf = sw__malloc((size_t)CHUNK * REC);
    FILE *f = NULL;
    int rc = SW_OK;
    if (!xyz || !buf) {
        rc = sw__seterr(SW_ERR_NOMEM, "%s: out of memory for %zu triangles", path, nt);
        goto fail;
    }
    f = fopen(path, "rb");
    if (!f) {
        rc = sw__seterr(SW_ERR_IO, "%s: %s", path, strerror(errno));
        goto fail;
    }
    if (fseeko(f, 84, SEEK_SET) != 0) {
        rc = sw__seterr(SW_ERR_IO, "%s: cannot seek: %s", path, strerror(errno));
        goto fail;
    }
    for (size_t t0 = 0; t0 < nt; t0 += CHUNK) {
        size_t m = nt - t0 < CHUNK ? nt - t0 : CHUNK;
        if (fread(buf, REC, m, f) != m) {
            rc = ferror(f) ? sw__seterr(SW_ERR_IO, "%s: read error: %s", path, strerror(errno))
                           : sw__seterr(SW_ERR_PARSE, "%s: truncated binary STL: the file shrank while it was read",
                                        path);
            goto fail;
        }
        size_t bad = decode(buf, m, scale, xyz + 9 * t0);
        if (bad) {
            /* the message of the assimp path: the file's value, and whether
             * only the scaling made it overflow */
            size_t j = bad - 1, t = t0 + j / 9;
            double c = le_f32(buf + REC * (j / 9) + 12 + 4 * (j % 9));
            rc = sw__seterr(SW_ERR_PARSE, "%s: triangle %zu of %zu has a non-finite coordinate (%g%s)", path,
                            t + 1, nt, c, isfinite(c) ? " overflows after scaling" : "");
            goto fail;
        }
    }
    fclose(f);
    free(buf);
    out->n_tri = nt;
    out->xyz = xyz;
    return SW_OK;
fail:
    if (f) fclose(f);
    free(buf);
    free(xyz);
    return rc;
}
