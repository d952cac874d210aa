/* STL meshes (read through assimp's C API) and the DRFM force on a rigid
 * triangulated body: the classic 3D-RFT calculator (SPEC §3).
 *
 * Reader.  assimp decides binary vs ASCII itself (binary when the size is
 * exactly 84 + 50 n, else ASCII when the text starts with "solid") and accepts
 * some broken files silently: a truncated binary STL whose 80-byte header
 * starts with "solid" (most exporters write that, both reference parts do) is
 * parsed as ASCII, an ASCII file cut short without "endsolid" loads with
 * whatever facets were complete, "nan" coordinates pass.  So the file is
 * checked here before (size, format, declared count, limit) and after
 * (triangle count, every face a triangle, finite coordinates) assimp.  assimp
 * (aiImportFileEx, with file callbacks so that the file's name does not
 * matter) is called without any post-processing step: the vertices keep the file's
 * order, so the STL winding (counter-clockwise seen from outside) gives the
 * outward normals; the file's stored normals are ignored.  Nothing is printed:
 * assimp logs only through its DefaultLogger, which does not exist unless
 * someone creates it (aiEnableVerboseLogging / aiAttachLogStream).
 *
 * Force.  Per triangle: outward normal from the winding, clip at the
 * effective free surface (Sutherland-Hodgman, keep z <= z_eff), area and
 * centroid of the submerged part, mean depth z_eff - z_centroid (exact:
 * depth is linear over a flat polygon).  The element's point, where its
 * velocity is taken and its force acts (moment arm), is the submerged part's
 * centre of pressure (the depth-weighted centroid), not its area centroid:
 * the quasi-static stress grows linearly with depth, so with the centroid a
 * long facet running down a slope (CAD exports are full of them) puts its
 * force at the wrong place and the moment converges only linearly with the
 * mesh; with the centre of pressure the moment of the quasi-static stress on
 * a translating flat facet is exact (the speed term, uniform over the facet,
 * is put there too: it is small, and so the power -sum dF.v still equals
 * -(F.V + M.omega) exactly), and the velocity is taken where the first-order
 * error of the depth-weighted integrand vanishes.  The local terrain correction dh = dh_k v_h^2 / g
 * uses the horizontal speed at the centroid of the whole triangle (the clip
 * needs z_eff before the submerged part is known).  The forces come from the
 * vectorised kernel sw_drfm_forces() in batches. */
#define _POSIX_C_SOURCE 200809L

#include <assimp/cfileio.h>
#include <assimp/cimport.h>
#include <assimp/scene.h>
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "base/internal.h"
#include "sidewind/drfm.h"
#include "sidewind/mesh.h"

/* ------------------------------------------------------------------ */
/* STL reader                                                          */

enum { STL_BINARY, STL_ASCII };

#define STL_HEAD_BYTES 512

static int is_space_char(unsigned char c)
{
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/* ASCII STL as assimp sees it: "solid" after leading white space.  On top,
 * the first bytes must be text (no NUL, no control characters but white
 * space), which a binary header followed by its triangle count is not. */
static int looks_ascii(const unsigned char *buf, size_t n)
{
    size_t i = 0;
    while (i < n && is_space_char(buf[i])) i++;
    if (n - i < 5 || memcmp(buf + i, "solid", 5) != 0) return 0;
    for (size_t j = 0; j < n; j++)
        if (buf[j] == 0 || (buf[j] < 32 && !is_space_char(buf[j])) || buf[j] == 127) return 0;
    return 1;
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
    unsigned char *buf = malloc(chunk);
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

/* Check the file before assimp reads it: format, size, declared count. */
static int stl_precheck(const char *path, int *kind, uint32_t *declared, size_t *nfacet)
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
        rc = sw__seterr(SW_ERR_PARSE, "%s: file is empty (0 bytes), not an STL mesh", path);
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
        *kind = STL_BINARY;
        *declared = n;
        if (n == 0)
            rc = sw__seterr(SW_ERR_PARSE, "%s: binary STL with zero triangles (empty mesh)", path);
        else if ((size_t)n > SW_MESH_MAX_TRIANGLES)
            rc = sw__seterr(SW_ERR_LIMIT, "%s: %lu triangles, more than the limit of %zu", path,
                            (unsigned long)n, SW_MESH_MAX_TRIANGLES);
        goto done;
    }
    if (looks_ascii(head, nh)) {
        *kind = STL_ASCII;
        *declared = 0;
        rc = ascii_scan(f, path, nfacet);
        if (rc == SW_OK && *nfacet == 0)
            rc = sw__seterr(SW_ERR_PARSE, "%s: ASCII STL with zero triangles (empty mesh)", path);
        else if (rc == SW_OK && *nfacet > SW_MESH_MAX_TRIANGLES)
            rc = sw__seterr(SW_ERR_LIMIT, "%s: %zu triangles, more than the limit of %zu", path, *nfacet,
                            SW_MESH_MAX_TRIANGLES);
        goto done;
    }
    if (size < 84)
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

/* assimp picks its importer by the file name's extension before it looks at
 * the content: "part.bin", "part" or "part.obj" holding STL data would fail
 * or go to another reader.  So assimp is given a fixed name ending in .stl
 * and these callbacks, which open the real file whatever name they get. */
typedef struct {
    const char *path;
} stl_io_ctx;

static size_t io_read(struct aiFile *f, char *buf, size_t size, size_t count)
{
    return fread(buf, size, count, (FILE *)f->UserData);
}

static size_t io_write(struct aiFile *f, const char *buf, size_t size, size_t count)
{
    (void)f;
    (void)buf;
    (void)size;
    (void)count;
    return 0;
}

static size_t io_tell(struct aiFile *f)
{
    off_t p = ftello((FILE *)f->UserData);
    return p < 0 ? 0 : (size_t)p;
}

static size_t io_size(struct aiFile *f)
{
    struct stat st;
    if (fstat(fileno((FILE *)f->UserData), &st) != 0) return 0;
    return (size_t)st.st_size;
}

static enum aiReturn io_seek(struct aiFile *f, size_t off, enum aiOrigin origin)
{
    int whence = origin == aiOrigin_SET ? SEEK_SET : origin == aiOrigin_CUR ? SEEK_CUR : SEEK_END;
    /* a backward seek arrives as a wrapped-around size_t */
    off_t o = origin == aiOrigin_SET ? (off_t)off : (off_t)(long long)off;
    return fseeko((FILE *)f->UserData, o, whence) == 0 ? aiReturn_SUCCESS : aiReturn_FAILURE;
}

static void io_flush(struct aiFile *f) { (void)f; }

static struct aiFile *io_open(struct aiFileIO *io, const char *name, const char *mode)
{
    (void)name;
    if (!mode || mode[0] != 'r') return NULL;
    const stl_io_ctx *ctx = (const stl_io_ctx *)(void *)io->UserData;
    FILE *fp = fopen(ctx->path, "rb");
    if (!fp) return NULL;
    struct aiFile *f = calloc(1, sizeof *f);
    if (!f) {
        fclose(fp);
        return NULL;
    }
    f->ReadProc = io_read;
    f->WriteProc = io_write;
    f->TellProc = io_tell;
    f->FileSizeProc = io_size;
    f->SeekProc = io_seek;
    f->FlushProc = io_flush;
    f->UserData = (aiUserData)(void *)fp;
    return f;
}

static void io_close(struct aiFileIO *io, struct aiFile *f)
{
    (void)io;
    if (!f) return;
    fclose((FILE *)f->UserData);
    free(f);
}

int sw_mesh_load_stl(sw_mesh *out, const char *path, double scale)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_mesh_load_stl: out is NULL");
    out->n_tri = 0;
    out->xyz = NULL;
    if (!path || !*path) return sw__seterr(SW_ERR_INVALID, "sw_mesh_load_stl: no file name");
    if (!isfinite(scale) || !(scale > 0))
        return sw__seterr(SW_ERR_INVALID, "%s: scale %g is not a finite positive number", path, scale);

    int kind = STL_BINARY;
    uint32_t declared = 0;
    size_t nfacet = 0;
    int rc = stl_precheck(path, &kind, &declared, &nfacet);
    if (rc) return rc;

    stl_io_ctx ctx = {path};
    struct aiFileIO io = {io_open, io_close, (aiUserData)(void *)&ctx};
    const struct aiScene *sc = aiImportFileEx("sidewind-input.stl", 0, &io);
    if (!sc) {
        const char *e = aiGetErrorString();
        return sw__seterr(SW_ERR_PARSE, "%s: not a readable STL mesh (assimp: %s)", path,
                          (e && *e) ? e : "no reason given");
    }
    size_t n = 0;
    for (unsigned i = 0; i < sc->mNumMeshes; i++) {
        const struct aiMesh *me = sc->mMeshes[i];
        for (unsigned f = 0; f < me->mNumFaces; f++) {
            const struct aiFace *fa = &me->mFaces[f];
            if (fa->mNumIndices != 3) {
                rc = sw__seterr(SW_ERR_PARSE, "%s: facet %zu has %u vertices, not 3", path, n + 1,
                                fa->mNumIndices);
                goto fail;
            }
            for (int k = 0; k < 3; k++)
                if (fa->mIndices[k] >= me->mNumVertices) {
                    rc = sw__seterr(SW_ERR_PARSE, "%s: facet %zu refers to a missing vertex", path, n + 1);
                    goto fail;
                }
        }
        n += me->mNumFaces;
    }
    if (n == 0) {
        rc = sw__seterr(SW_ERR_PARSE, "%s: STL with zero triangles (empty mesh)", path);
        goto fail;
    }
    if (n > SW_MESH_MAX_TRIANGLES) {
        rc = sw__seterr(SW_ERR_LIMIT, "%s: %zu triangles, more than the limit of %zu", path, n,
                        SW_MESH_MAX_TRIANGLES);
        goto fail;
    }
    if (kind == STL_BINARY && n != (size_t)declared) {
        rc = sw__seterr(SW_ERR_PARSE, "%s: read %zu triangles but the header declares %lu", path, n,
                        (unsigned long)declared);
        goto fail;
    }
    if (kind == STL_ASCII && n != nfacet) {
        rc = sw__seterr(SW_ERR_PARSE, "%s: assimp read %zu triangles but the file has %zu facets", path, n,
                        nfacet);
        goto fail;
    }
    double *xyz = malloc(n * 9 * sizeof *xyz);
    if (!xyz) {
        rc = sw__seterr(SW_ERR_NOMEM, "%s: out of memory for %zu triangles", path, n);
        goto fail;
    }
    size_t t = 0;
    for (unsigned i = 0; i < sc->mNumMeshes; i++) {
        const struct aiMesh *me = sc->mMeshes[i];
        for (unsigned f = 0; f < me->mNumFaces; f++, t++) {
            const struct aiFace *fa = &me->mFaces[f];
            for (int k = 0; k < 3; k++) {
                const struct aiVector3D *p = &me->mVertices[fa->mIndices[k]];
                double c[3] = {p->x, p->y, p->z};
                for (int j = 0; j < 3; j++) {
                    double s = c[j] * scale;
                    if (!isfinite(c[j]) || !isfinite(s)) {
                        free(xyz);
                        rc = sw__seterr(SW_ERR_PARSE,
                                        "%s: triangle %zu of %zu has a non-finite coordinate (%g%s)", path,
                                        t + 1, n, c[j], isfinite(c[j]) ? " overflows after scaling" : "");
                        goto fail;
                    }
                    xyz[9 * t + 3 * (size_t)k + (size_t)j] = s;
                }
            }
        }
    }
    aiReleaseImport(sc);
    out->n_tri = n;
    out->xyz = xyz;
    return SW_OK;
fail:
    aiReleaseImport(sc);
    return rc;
}

void sw_mesh_free(sw_mesh *m)
{
    if (!m) return;
    free(m->xyz);
    m->xyz = NULL;
    m->n_tri = 0;
}

/* ------------------------------------------------------------------ */
/* Force on a rigid body                                               */

#define BATCH 4096

/* Structure-of-arrays buffers of one batch of submerged elements. */
enum { B_NX, B_NY, B_NZ, B_VX, B_VY, B_VZ, B_DEPTH, B_AREA, B_CX, B_CY, B_CZ, B_FX, B_FY, B_FZ, B_N };

typedef struct {
    double *a[B_N];
    size_t n;
} batch;

typedef struct {
    double f[3], m[3], p;
    size_t active;
} sums;

static void flush(batch *b, const sw_drfm_params *p, int grazing, const double origin[3], sums *s)
{
    if (b->n == 0) return;
    double **a = b->a;
    sw_elements e = {a[B_NX], a[B_NY], a[B_NZ], a[B_VX], a[B_VY], a[B_VZ], a[B_DEPTH], a[B_AREA]};
    if (grazing) sw_drfm_forces_grazing(p, b->n, &e, a[B_FX], a[B_FY], a[B_FZ]);
    else sw_drfm_forces(p, b->n, &e, a[B_FX], a[B_FY], a[B_FZ]);
    /* sum the batch first, then add it to the totals (blocked summation) */
    double f[3] = {0, 0, 0}, m[3] = {0, 0, 0}, pw = 0;
    for (size_t i = 0; i < b->n; i++) {
        double fx = a[B_FX][i], fy = a[B_FY][i], fz = a[B_FZ][i];
        if (fx == 0.0 && fy == 0.0 && fz == 0.0) continue;
        s->active++;
        double r[3] = {a[B_CX][i] - origin[0], a[B_CY][i] - origin[1], a[B_CZ][i] - origin[2]};
        double df[3] = {fx, fy, fz}, rf[3];
        sw__cross3(r, df, rf);
        for (int k = 0; k < 3; k++) {
            f[k] += df[k];
            m[k] += rf[k];
        }
        pw -= fx * a[B_VX][i] + fy * a[B_VY][i] + fz * a[B_VZ][i];
    }
    for (int k = 0; k < 3; k++) {
        s->f[k] += f[k];
        s->m[k] += m[k];
    }
    s->p += pw;
    b->n = 0;
}

static int finite3(const double v[3]) { return isfinite(v[0]) && isfinite(v[1]) && isfinite(v[2]); }

/* Keep the part of the polygon p[0..n-1] with z <= zc (Sutherland-Hodgman
 * against one plane).  A triangle gives at most 4 vertices. */
static int clip_below(const double p[][3], int n, double zc, double q[][3])
{
    int m = 0;
    for (int i = 0; i < n; i++) {
        const double *a = p[i], *b = p[(i + 1) % n];
        int ina = a[2] <= zc, inb = b[2] <= zc;
        if (ina) {
            q[m][0] = a[0];
            q[m][1] = a[1];
            q[m][2] = a[2];
            m++;
        }
        if (ina != inb) {
            double t = (zc - a[2]) / (b[2] - a[2]);
            q[m][0] = a[0] + t * (b[0] - a[0]);
            q[m][1] = a[1] + t * (b[1] - a[1]);
            q[m][2] = zc;
            m++;
        }
    }
    return m;
}

/* The element of triangle x (9 coordinates) in the rigid motion (V, W
 * about O): its submerged part below the effective free surface (SPEC §3),
 * as normal, velocity, mean depth, area and centre of pressure into
 * e[B_NX..B_CZ].  0 when no part of it is submerged (or it has no area). */
static int tri_element(const double *x, const double *V, const double *W, const double *O, double surface_z,
                       sw_dh_mode mode, double kg, double vb2, double e[B_N])
{
    /* work relative to the first vertex: less cancellation far from 0 */
    const double *A = x;
    double p[3][3] = {{0, 0, 0},
                      {x[3] - A[0], x[4] - A[1], x[5] - A[2]},
                      {x[6] - A[0], x[7] - A[1], x[8] - A[2]}};
    double nrm[3];
    sw__cross3(p[1], p[2], nrm);
    double len = sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
    double scale2 = p[1][0] * p[1][0] + p[1][1] * p[1][1] + p[1][2] * p[1][2] + p[2][0] * p[2][0] +
                    p[2][1] * p[2][1] + p[2][2] * p[2][2];
    if (!(len > 1e-14 * scale2)) return 0; /* degenerate: no area, no normal */
    for (int k = 0; k < 3; k++) nrm[k] /= len;

    /* effective free surface for this element (SPEC §3) */
    double zeff = surface_z;
    if (mode != SW_DH_OFF && kg > 0) {
        double g[3], r[3], wr[3];
        for (int k = 0; k < 3; k++) {
            g[k] = A[k] + (p[1][k] + p[2][k]) / 3.0;
            r[k] = g[k] - O[k];
        }
        sw__cross3(W, r, wr);
        double vx = V[0] + wr[0], vy = V[1] + wr[1];
        double dh = kg * (vx * vx + vy * vy);
        if (mode == SW_DH_FRONT)
            zeff = surface_z + dh;
        else if (vb2 > 0 && nrm[0] * V[0] + nrm[1] * V[1] + nrm[2] * V[2] < 0)
            zeff = surface_z - dh;
    }
    double zc = zeff - A[2]; /* the surface in local coordinates */
    if (!(fmin(fmin(p[0][2], p[1][2]), p[2][2]) < zc)) return 0; /* all above */

    double q[4][3];
    int nq = clip_below((const double(*)[3])p, 3, zc, q);
    if (nq < 3) return 0;
    /* area, centroid and centre of pressure of the convex submerged
     * polygon (fan from q0).  Over a flat triangle the depth d is linear,
     * so int d dA = A (d0 + d1 + d2) / 3 and
     * int x d dA = A / 12 (sum d_i x_i + (sum d_i)(sum x_i)). */
    double area = 0, c[3] = {0, 0, 0}, dint = 0, xd[3] = {0, 0, 0};
    for (int j = 1; j + 1 < nq; j++) {
        const double *v0 = q[0], *v1 = q[j], *v2 = q[j + 1];
        double u[3], w[3], cr[3];
        for (int k = 0; k < 3; k++) {
            u[k] = v1[k] - v0[k];
            w[k] = v2[k] - v0[k];
        }
        sw__cross3(u, w, cr);
        double aj = 0.5 * (cr[0] * nrm[0] + cr[1] * nrm[1] + cr[2] * nrm[2]);
        double e0 = fmax(zc - v0[2], 0.0), e1 = fmax(zc - v1[2], 0.0), e2 = fmax(zc - v2[2], 0.0);
        double es = e0 + e1 + e2;
        area += aj;
        dint += aj * es / 3.0;
        for (int k = 0; k < 3; k++) {
            double xs = v0[k] + v1[k] + v2[k];
            c[k] += aj * xs / 3.0;
            xd[k] += aj / 12.0 * (e0 * v0[k] + e1 * v1[k] + e2 * v2[k] + es * xs);
        }
    }
    if (!(area > 0)) return 0;
    for (int k = 0; k < 3; k++) c[k] /= area;
    double depth = zc - c[2]; /* mean depth: exact, d is linear */
    if (depth < 0) depth = 0;
    /* the element's point: the centre of pressure of the quasi-static
     * stress (depth-weighted centroid), where the moment of a flat facet
     * is exact; the area centroid if the part has no depth */
    double cp[3];
    for (int k = 0; k < 3; k++) cp[k] = dint > 0 ? xd[k] / dint : c[k];
    double cw[3], r[3], wr[3];
    for (int k = 0; k < 3; k++) {
        cw[k] = A[k] + cp[k];
        r[k] = cw[k] - O[k];
    }
    sw__cross3(W, r, wr);

    e[B_NX] = nrm[0];
    e[B_NY] = nrm[1];
    e[B_NZ] = nrm[2];
    e[B_VX] = V[0] + wr[0];
    e[B_VY] = V[1] + wr[1];
    e[B_VZ] = V[2] + wr[2];
    e[B_DEPTH] = depth;
    e[B_AREA] = area;
    e[B_CX] = cw[0];
    e[B_CY] = cw[1];
    e[B_CZ] = cw[2];
    return 1;
}

int sw_mesh_force(sw_body_force *out, const sw_mesh *m, const sw_rigid_motion *motion,
                  const sw_terrain *t, double surface_z)
{
    return sw_mesh_force_ex(out, m, motion, t, surface_z, NULL);
}

int sw_mesh_force_ex(sw_body_force *out, const sw_mesh *m, const sw_rigid_motion *motion,
                     const sw_terrain *t, double surface_z, const sw_mesh_force_options *opt)
{
    const int grazing = opt ? opt->wall_friction != 0 : 0;
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_mesh_force: out is NULL");
    if (opt) {
        int vst = sw__check_version(opt->version, SW_MESH_FORCE_OPTIONS_VERSION, "sw_mesh_force_options");
        if (vst) return vst;
    }
    memset(out, 0, sizeof *out);
    if (!m || !motion || !t) return sw__seterr(SW_ERR_INVALID, "sw_mesh_force: NULL argument");
    if (m->n_tri > 0 && !m->xyz) return sw__seterr(SW_ERR_INVALID, "sw_mesh_force: mesh has no vertex array");
    if (!finite3(motion->velocity))
        return sw__seterr(SW_ERR_RANGE, "body velocity is not finite");
    if (!finite3(motion->omega))
        return sw__seterr(SW_ERR_RANGE, "body angular velocity is not finite");
    if (!finite3(motion->origin))
        return sw__seterr(SW_ERR_RANGE, "origin of the rigid motion is not finite");
    if (!isfinite(surface_z)) return sw__seterr(SW_ERR_RANGE, "surface height is not finite");
    int rc = sw_terrain_validate(t);
    if (rc) return rc;

    sw_drfm_params prm;
    sw_drfm_params_init(&prm, t);
    double *block = malloc((size_t)B_N * BATCH * sizeof *block);
    if (!block) return sw__seterr(SW_ERR_NOMEM, "out of memory for the element buffers");
    batch b = {.n = 0};
    for (int k = 0; k < B_N; k++) b.a[k] = block + (size_t)k * BATCH;
    sums s = {{0, 0, 0}, {0, 0, 0}, 0, 0};

    const double *V = motion->velocity, *W = motion->omega, *O = motion->origin;
    const double vb2 = V[0] * V[0] + V[1] * V[1] + V[2] * V[2];
    const sw_dh_mode mode = t->dh_mode;
    const double kg = t->dh_k / SW_G;

    for (size_t i = 0; i < m->n_tri; i++) {
        const double *x = m->xyz + 9 * i;
        int ok = 1;
        for (int k = 0; k < 9; k++) ok &= isfinite(x[k]) != 0;
        if (!ok) {
            free(block);
            memset(out, 0, sizeof *out);
            return sw__seterr(SW_ERR_INVALID, "mesh triangle %zu has a non-finite vertex", i + 1);
        }
        double e[B_N];
        if (!tri_element(x, V, W, O, surface_z, mode, kg, vb2, e)) continue;
        size_t j = b.n++;
        for (int k = B_NX; k <= B_CZ; k++) b.a[k][j] = e[k];
        if (b.n == BATCH) flush(&b, &prm, grazing, O, &s);
    }
    flush(&b, &prm, grazing, O, &s);
    free(block);

    for (int k = 0; k < 3; k++) {
        out->force[k] = s.f[k];
        out->moment[k] = s.m[k];
    }
    out->power = s.p;
    out->elements_active = s.active;
    out->elements_total = m->n_tri;
    if (!finite3(out->force) || !finite3(out->moment) || !isfinite(out->power)) {
        memset(out, 0, sizeof *out);
        return sw__seterr(SW_ERR_RANGE, "the force on the mesh is not finite (velocity or size too large?)");
    }
    return SW_OK;
}
