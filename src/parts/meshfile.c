/* Mesh files of the parts (src/parts/internal.h, "Files"): reading a mesh
 * back (STL through sw_mesh_load_stl, the rest through assimp, welded),
 * writing one (STL, OBJ and PLY through assimp's C API, 3MF by the zip
 * writer here), always to a hidden temporary name that is read back and
 * compared before it is renamed; and the mesh object itself (free, bounding
 * box, volume), which build.c and export.c use.  A file of its own: it
 * knows the file formats and the libraries behind them, not the parts. */
#define _POSIX_C_SOURCE 200809L

#include <assimp/cexport.h>
#include <assimp/cfileio.h>
#include <assimp/cimport.h>
#include <assimp/scene.h>
#include <errno.h>
#include <float.h>
#include <limits.h>
#include <math.h>

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>
#include <zlib.h>

#include "model/assimp.h"
#include "parts/internal.h"
#include "sidewind/mesh.h"

/* ------------------------------------------------------------------ */
/* reading and writing through assimp                                  */

typedef struct {
    double x, y, z;
    uint32_t i;
} wv;

static int wv_cmp(const void *a, const void *b)
{
    const wv *u = a, *v = b;
    if (u->x != v->x) return u->x < v->x ? -1 : 1;
    if (u->y != v->y) return u->y < v->y ? -1 : 1;
    if (u->z != v->z) return u->z < v->z ? -1 : 1;
    return 0;
}

/* Weld identical positions of a soup (3 n_tri vertices) into *out. */
static int weld(const double *soup, size_t n_tri, sw_part_mesh *out)
{
    memset(out, 0, sizeof *out);
    size_t n = 3 * n_tri;
    wv *w = sw__malloc(n * sizeof *w);
    uint32_t *map = sw__malloc(n * sizeof *map);
    double *xyz = sw__malloc(3 * n * sizeof *xyz);
    uint32_t *tri = sw__malloc(n * sizeof *tri);
    if (!w || !map || !xyz || !tri || n > UINT32_MAX) {
        free(w);
        free(map);
        free(xyz);
        free(tri);
        return sw__seterr(SW_ERR_NOMEM, "out of memory welding %zu triangles", n_tri);
    }
    for (size_t i = 0; i < n; i++) w[i] = (wv){soup[3 * i], soup[3 * i + 1], soup[3 * i + 2], (uint32_t)i};
    qsort(w, n, sizeof *w, wv_cmp);
    size_t nv = 0;
    for (size_t i = 0; i < n; i++) {
        if (i == 0 || wv_cmp(&w[i], &w[i - 1])) {
            xyz[3 * nv] = w[i].x;
            xyz[3 * nv + 1] = w[i].y;
            xyz[3 * nv + 2] = w[i].z;
            nv++;
        }
        map[w[i].i] = (uint32_t)(nv - 1);
    }
    for (size_t i = 0; i < n; i++) tri[i] = map[i];
    free(w);
    free(map);
    out->xyz_mm = xyz;
    out->tri = tri;
    out->n_vert = nv;
    out->n_tri = n_tri;
    return SW_OK;
}

static void node_soup(const struct aiScene *sc, const struct aiNode *nd, struct aiMatrix4x4 M, double *soup,
                      size_t *k, int *bad)
{
    struct aiMatrix4x4 T = nd->mTransformation, R;
    /* R = M * T */
    const float *a = &M.a1, *b = &T.a1;
    float *r = &R.a1;
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 4; j++) {
            float s = 0;
            for (int q = 0; q < 4; q++) s += a[4 * i + q] * b[4 * q + j];
            r[4 * i + j] = s;
        }
    int ident = 1;
    for (int i = 0; i < 16; i++) ident &= r[i] == ((i % 5 == 0) ? 1.0f : 0.0f);
    for (unsigned mi = 0; mi < nd->mNumMeshes; mi++) {
        if (nd->mMeshes[mi] >= sc->mNumMeshes) {
            *bad = 1;
            return;
        }
        const struct aiMesh *me = sc->mMeshes[nd->mMeshes[mi]];
        for (unsigned f = 0; f < me->mNumFaces; f++) {
            const struct aiFace *fa = &me->mFaces[f];
            if (fa->mNumIndices != 3) {
                *bad = 2;
                return;
            }
            for (int q = 0; q < 3; q++) {
                if (fa->mIndices[q] >= me->mNumVertices) {
                    *bad = 1;
                    return;
                }
                const struct aiVector3D *v = &me->mVertices[fa->mIndices[q]];
                double x = v->x, y = v->y, z = v->z;
                if (!ident) { /* row-major, column vectors */
                    x = r[0] * v->x + r[1] * v->y + r[2] * v->z + r[3];
                    y = r[4] * v->x + r[5] * v->y + r[6] * v->z + r[7];
                    z = r[8] * v->x + r[9] * v->y + r[10] * v->z + r[11];
                }
                soup[3 * *k] = x;
                soup[3 * *k + 1] = y;
                soup[3 * *k + 2] = z;
                ++*k;
            }
        }
    }
    for (unsigned c = 0; c < nd->mNumChildren && !*bad; c++) node_soup(sc, nd->mChildren[c], R, soup, k, bad);
}

static size_t node_faces(const struct aiScene *sc, const struct aiNode *nd)
{
    size_t n = 0;
    for (unsigned mi = 0; mi < nd->mNumMeshes; mi++)
        if (nd->mMeshes[mi] < sc->mNumMeshes) n += sc->mMeshes[nd->mMeshes[mi]]->mNumFaces;
    for (unsigned c = 0; c < nd->mNumChildren; c++) n += node_faces(sc, nd->mChildren[c]);
    return n;
}

static int has_ext(const char *path, const char *ext)
{
    size_t n = strlen(path), e = strlen(ext);
    if (n < e) return 0;
    for (size_t i = 0; i < e; i++)
        if ((path[n - e + i] | 0x20) != (ext[i] | 0x20)) return 0;
    return 1;
}

int sw_part_mesh_read(sw_part_mesh *out, const char *path)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_part_mesh_read: out is NULL");
    memset(out, 0, sizeof *out);
    if (!path || !*path) return sw__seterr(SW_ERR_INVALID, "sw_part_mesh_read: no file name");
    if (has_ext(path, ".stl")) {
        sw_mesh m;
        int st = sw_mesh_load_stl(&m, path, 1.0); /* the file's unit (mm) kept */
        if (st) return st;
        st = weld(m.xyz, m.n_tri, out);
        sw_mesh_free(&m);
        return st;
    }
    struct stat sb;
    if (stat(path, &sb) != 0) return sw__seterr(SW_ERR_IO, "%s: %s", path, strerror(errno));
    int st = sw__assimp_need("reading part meshes other than STL");
    if (st) return st;
    const struct aiScene *sc = sw__ai.aiImportFile(path, 0);
    if (!sc || !sc->mRootNode) {
        const char *e = sw__ai.aiGetErrorString();
        if (sc) sw__ai.aiReleaseImport(sc);
        return sw__seterr(SW_ERR_PARSE, "%s: not a readable mesh (assimp: %s)", path, e && *e ? e : "no reason given");
    }
    size_t nf = node_faces(sc, sc->mRootNode);
    if (nf == 0 || nf > SW_MESH_MAX_TRIANGLES) {
        sw__ai.aiReleaseImport(sc);
        return sw__seterr(nf ? SW_ERR_LIMIT : SW_ERR_PARSE, "%s: %zu triangles", path, nf);
    }
    double *soup = sw__malloc(9 * nf * sizeof *soup);
    if (!soup) {
        sw__ai.aiReleaseImport(sc);
        return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", path);
    }
    size_t k = 0;
    int bad = 0;
    struct aiMatrix4x4 I = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    node_soup(sc, sc->mRootNode, I, soup, &k, &bad);
    sw__ai.aiReleaseImport(sc);
    if (bad) {
        free(soup);
        return sw__seterr(SW_ERR_PARSE, "%s: %s", path, bad == 2 ? "a face is not a triangle" : "broken mesh indices");
    }
    for (size_t i = 0; i < 3 * k; i++)
        if (!isfinite(soup[i])) {
            free(soup);
            return sw__seterr(SW_ERR_PARSE, "%s: non-finite coordinate", path);
        }
    st = weld(soup, k / 3, out);
    free(soup);
    return st;
}

static int cmp_u64(const void *a, const void *b)
{
    uint64_t x = *(const uint64_t *)a, y = *(const uint64_t *)b;
    return x < y ? -1 : x > y;
}

/* Every undirected edge in exactly two triangles. */
static int edges_closed(const sw_part_mesh *m)
{
    size_t n = 3 * m->n_tri;
    uint64_t *e = sw__malloc(n * sizeof *e);
    if (!e) return -1;
    for (size_t t = 0; t < m->n_tri; t++)
        for (int k = 0; k < 3; k++) {
            uint64_t a = m->tri[3 * t + k], b = m->tri[3 * t + (k + 1) % 3];
            e[3 * t + (size_t)k] = a < b ? (a << 32 | b) : (b << 32 | a);
        }
    qsort(e, n, sizeof *e, cmp_u64);
    int ok = 1;
    for (size_t i = 0; i < n && ok;) {
        size_t j = i;
        while (j < n && e[j] == e[i]) j++;
        if (j - i != 2) ok = 0;
        i = j;
    }
    free(e);
    return ok;
}

/* A scene of one mesh on a child of the root, identity transforms, one
 * (empty) material, shared vertices (DEPS.md: what assimp's exporters need). */
typedef struct {
    struct aiScene sc;
    struct aiNode root, child, *children[1];
    unsigned mesh_index[1];
    struct aiMesh mesh, *meshes[1];
    struct aiMaterial mat, *mats[1];
} scene_store;

static void set_identity(struct aiMatrix4x4 *m)
{
    memset(m, 0, sizeof *m);
    m->a1 = m->b2 = m->c3 = m->d4 = 1.0f;
}

static void set_name(struct aiString *s, const char *n)
{
    size_t l = strlen(n);
    if (l >= sizeof s->data) l = sizeof s->data - 1;
    memcpy(s->data, n, l);
    s->data[l] = '\0';
    s->length = (ai_uint32)l;
}

/* ---- 3MF, written here: assimp 5.2's 3MF writer prints coordinates with 6
 * significant digits, which moves vertices by up to 5e-4 mm at 300 mm and
 * breaks meshes (measured: the default tail anchor self-intersects after
 * that rounding).  A 3MF is a zip (OPC package) of three XML files; they are
 * stored uncompressed, which the format allows; the CRC is zlib's. */

static void put16(FILE *f, unsigned v)
{
    fputc((int)(v & 0xFF), f);
    fputc((int)((v >> 8) & 0xFF), f);
}

static void put32(FILE *f, uint32_t v)
{
    put16(f, v & 0xFFFF);
    put16(f, v >> 16);
}

typedef struct {
    const char *name;
    const char *data;
    size_t len;
} zentry;

/* The zip (stored, no compression) into f; -1 when an entry is too large
 * for the 32-bit format (a write error is the stream's, seen at its close). */
static int zip_stored(FILE *f, const zentry *e, int n)
{
    uint32_t off[8], crc[8], pos = 0;
    const unsigned dostime = 0, dosdate = (1 << 5) | 1; /* 1980-01-01: reproducible files */
    for (int i = 0; i < n; i++) {
        if (e[i].len > 0xFFFFFFF0u || pos > 0xF0000000u) return -1;
        size_t nl = strlen(e[i].name);
        off[i] = pos;
        crc[i] = (uint32_t)crc32_z(0, (const Bytef *)e[i].data, e[i].len); /* CRC-32 (IEEE), as zip wants */
        put32(f, 0x04034b50);
        put16(f, 20);
        put16(f, 0);
        put16(f, 0);
        put16(f, dostime);
        put16(f, dosdate);
        put32(f, crc[i]);
        put32(f, (uint32_t)e[i].len);
        put32(f, (uint32_t)e[i].len);
        put16(f, (unsigned)nl);
        put16(f, 0);
        fwrite(e[i].name, 1, nl, f);
        fwrite(e[i].data, 1, e[i].len, f);
        pos += (uint32_t)(30 + nl + e[i].len);
    }
    uint32_t cd = pos;
    for (int i = 0; i < n; i++) {
        size_t nl = strlen(e[i].name);
        put32(f, 0x02014b50);
        put16(f, 20);
        put16(f, 20);
        put16(f, 0);
        put16(f, 0);
        put16(f, dostime);
        put16(f, dosdate);
        put32(f, crc[i]);
        put32(f, (uint32_t)e[i].len);
        put32(f, (uint32_t)e[i].len);
        put16(f, (unsigned)nl);
        put16(f, 0);
        put16(f, 0);
        put16(f, 0);
        put16(f, 0);
        put32(f, 0);
        put32(f, off[i]);
        fwrite(e[i].name, 1, nl, f);
        pos += (uint32_t)(46 + nl);
    }
    put32(f, 0x06054b50);
    put16(f, 0);
    put16(f, 0);
    put16(f, (unsigned)n);
    put16(f, (unsigned)n);
    put32(f, pos - cd);
    put32(f, cd);
    put16(f, 0);
    return 0;
}

static void put_xml_text(FILE *f, const char *s)
{
    for (const char *c = s; *c; c++) /* names and labels: no markup characters expected, but escape anyway */
        if (*c == '<' || *c == '>' || *c == '&' || *c == '"') fputc('_', f);
        else fputc(*c, f);
}

/* PrusaSlicer's per-object settings of a 3MF (Metadata/Slic3r_PE_model.config): the object's
 * metadata lines `cfg` (slicer.c), its one volume spanning every triangle (without a volume
 * PrusaSlicer loads an empty object). */
static char *slic3r_model_config(const sw_part_mesh *m, const char *name, const char *cfg, size_t *len)
{
    char *buf = NULL;
    FILE *f = sw__open_memstream(&buf, len);
    if (!f) return NULL;
    fputs("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<config>\n<object id=\"1\" instances_count=\"1\">\n"
          "<metadata type=\"object\" key=\"name\" value=\"", f);
    put_xml_text(f, name);
    fprintf(f, "\"/>\n%s<volume firstid=\"0\" lastid=\"%zu\">\n<metadata type=\"volume\" key=\"name\" value=\"", cfg,
            m->n_tri - 1);
    put_xml_text(f, name);
    fputs("\"/>\n</volume>\n</object>\n</config>\n", f);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad) {
        free(buf);
        return NULL;
    }
    return buf;
}

static int write_3mf(const sw_part_mesh *m, FILE *out, const char *name, const char *label, const char *cfg)
{
    static const char types[] =
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">"
        "<Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>"
        "<Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>"
        "</Types>\n";
    static const char rels[] =
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
        "<Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">"
        "<Relationship Target=\"/3D/3dmodel.model\" Id=\"rel0\" "
        "Type=\"http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel\"/></Relationships>\n";
    char *buf = NULL;
    size_t len = 0;
    FILE *f = sw__open_memstream(&buf, &len);
    if (!f) return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", name);
    fprintf(f, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<model unit=\"millimeter\" xml:lang=\"en-US\" "
               "xmlns=\"http://schemas.microsoft.com/3dmanufacturing/core/2015/02\">\n"
               "<metadata name=\"Application\">sidewind %s</metadata>\n<metadata name=\"Description\">",
            sw_version());
    put_xml_text(f, label);
    fputs("</metadata>\n<resources>\n<object id=\"1\" type=\"model\" name=\"", f);
    put_xml_text(f, name);
    fputs("\">\n<mesh>\n<vertices>\n", f);
    for (size_t i = 0; i < m->n_vert; i++)
        fprintf(f, "<vertex x=\"%.9g\" y=\"%.9g\" z=\"%.9g\"/>\n", (double)(float)m->xyz_mm[3 * i],
                (double)(float)m->xyz_mm[3 * i + 1], (double)(float)m->xyz_mm[3 * i + 2]);
    fputs("</vertices>\n<triangles>\n", f);
    for (size_t t = 0; t < m->n_tri; t++)
        fprintf(f, "<triangle v1=\"%u\" v2=\"%u\" v3=\"%u\"/>\n", (unsigned)m->tri[3 * t], (unsigned)m->tri[3 * t + 1],
                (unsigned)m->tri[3 * t + 2]);
    fputs("</triangles>\n</mesh>\n</object>\n</resources>\n<build>\n<item objectid=\"1\"/>\n</build>\n</model>\n", f);
    int bad = ferror(f);
    if (fclose(f) != 0 || bad || !buf) {
        free(buf);
        return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", name);
    }
    size_t clen = 0;
    char *cbuf = cfg && *cfg ? slic3r_model_config(m, name, cfg, &clen) : NULL;
    if (cfg && *cfg && !cbuf) {
        free(buf);
        return sw__seterr(SW_ERR_NOMEM, "%s: out of memory", name);
    }
    zentry e[4] = {{"[Content_Types].xml", types, sizeof types - 1},
                   {"_rels/.rels", rels, sizeof rels - 1},
                   {"3D/3dmodel.model", buf, len},
                   {"Metadata/Slic3r_PE_model.config", cbuf, clen}};
    int rc = zip_stored(out, e, cbuf ? 4 : 3);
    free(buf);
    free(cbuf);
    return rc ? sw__seterr(SW_ERR_LIMIT, "%s: too large for a 3MF file (4 GiB)", name) : SW_OK;
}

/* The 80-byte header of the binary STL in f: the label, NUL-padded.
 * assimp's exporter writes "AssimpScene" there and takes no header, so
 * the bytes are replaced after it wrote the file (before it is read back). */
static int stl_header(FILE *f, const char *label, const char *name)
{
    char h[80];
    memset(h, 0, sizeof h);
    size_t n = strlen(label);
    memcpy(h, label, n < sizeof h ? n : sizeof h);
    if (fseeko(f, 0, SEEK_SET) != 0) /* a device written in place: the header stays assimp's */
        return SW_OK;
    fwrite(h, 1, sizeof h, f); /* a write error is the stream's, seen at its close */
    if (fseeko(f, 0, SEEK_END) != 0) return sw__seterr(SW_ERR_WRITE, "%s: cannot write: %s", name, strerror(errno));
    return SW_OK;
}

/* assimp writes through the stream of sw_atomic_open, never opening a file
 * by name itself (the one output layer, sidewind/file.h): one file, once. */
static size_t wio_write(struct aiFile *f, const char *buf, size_t size, size_t count)
{
    return fwrite(buf, size, count, (FILE *)(void *)f->UserData);
}

static size_t wio_read(struct aiFile *f, char *buf, size_t size, size_t count)
{
    (void)f, (void)buf, (void)size, (void)count;
    return 0;
}

static size_t wio_tell(struct aiFile *f)
{
    off_t p = ftello((FILE *)(void *)f->UserData);
    return p < 0 ? 0 : (size_t)p;
}

static size_t wio_size(struct aiFile *f)
{
    FILE *fp = (FILE *)(void *)f->UserData;
    off_t cur = ftello(fp), end = -1;
    if (cur >= 0 && fseeko(fp, 0, SEEK_END) == 0) end = ftello(fp);
    if (cur >= 0) fseeko(fp, cur, SEEK_SET);
    return end < 0 ? 0 : (size_t)end;
}

static enum aiReturn wio_seek(struct aiFile *f, size_t off, enum aiOrigin origin)
{
    int whence = origin == aiOrigin_SET ? SEEK_SET : origin == aiOrigin_CUR ? SEEK_CUR : SEEK_END;
    off_t o = origin == aiOrigin_SET ? (off_t)off : (off_t)(long long)off; /* backward: a wrapped size_t */
    return fseeko((FILE *)(void *)f->UserData, o, whence) == 0 ? aiReturn_SUCCESS : aiReturn_FAILURE;
}

static void wio_flush(struct aiFile *f) { fflush((FILE *)(void *)f->UserData); }

/* The one stream assimp may open, and whether opening it ran out of
 * memory (assimp then says only that it failed). */
typedef struct wio_ctx {
    FILE *fp;
    int oom;
} wio_ctx;

static struct aiFile *wio_open(struct aiFileIO *io, const char *name, const char *mode)
{
    (void)name;
    wio_ctx *c = (wio_ctx *)(void *)io->UserData;
    FILE *fp = c->fp;
    if (!fp || !mode || mode[0] != 'w') return NULL;
    struct aiFile *f = sw__calloc(1, sizeof *f);
    if (!f) {
        c->oom = 1;
        return NULL;
    }
    c->fp = NULL; /* a second file (an OBJ's .mtl) is refused */
    f->ReadProc = wio_read;
    f->WriteProc = wio_write;
    f->TellProc = wio_tell;
    f->FileSizeProc = wio_size;
    f->SeekProc = wio_seek;
    f->FlushProc = wio_flush;
    f->UserData = (aiUserData)(void *)fp;
    return f;
}

static void wio_close(struct aiFileIO *io, struct aiFile *f)
{
    (void)io;
    free(f); /* the stream is the caller's */
}

static int write_file(const sw_part_mesh *m, FILE *out, sw_part_format f, const char *name, const char *label,
                      const char *cfg)
{
    if (f == SW_FORMAT_3MF) return write_3mf(m, out, name, label, cfg);
    if (m->n_vert > UINT_MAX || m->n_tri > UINT_MAX) return sw__seterr(SW_ERR_LIMIT, "%s: mesh too large", name);
    scene_store *s = sw__calloc(1, sizeof *s);
    struct aiVector3D *v = sw__malloc(m->n_vert * sizeof *v);
    struct aiFace *fa = sw__malloc(m->n_tri * sizeof *fa);
    unsigned *idx = sw__malloc(3 * m->n_tri * sizeof *idx);
    int st = SW_OK;
    if (!s || !v || !fa || !idx) {
        st = sw__seterr(SW_ERR_NOMEM, "%s: out of memory", name);
        goto done;
    }
    for (size_t i = 0; i < m->n_vert; i++) {
        v[i].x = (ai_real)m->xyz_mm[3 * i];
        v[i].y = (ai_real)m->xyz_mm[3 * i + 1];
        v[i].z = (ai_real)m->xyz_mm[3 * i + 2];
    }
    for (size_t t = 0; t < m->n_tri; t++) {
        for (int k = 0; k < 3; k++) idx[3 * t + (size_t)k] = m->tri[3 * t + (size_t)k];
        fa[t].mNumIndices = 3;
        fa[t].mIndices = idx + 3 * t;
    }
    s->mesh.mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
    s->mesh.mNumVertices = (unsigned)m->n_vert;
    s->mesh.mVertices = v;
    s->mesh.mNumFaces = (unsigned)m->n_tri;
    s->mesh.mFaces = fa;
    s->mesh.mMaterialIndex = 0;
    set_name(&s->mesh.mName, name);
    s->meshes[0] = &s->mesh;
    s->mats[0] = &s->mat;
    set_identity(&s->root.mTransformation);
    set_identity(&s->child.mTransformation);
    set_name(&s->root.mName, "sidewind");
    set_name(&s->child.mName, name);
    s->children[0] = &s->child;
    s->root.mNumChildren = 1;
    s->root.mChildren = s->children;
    s->child.mParent = &s->root;
    s->mesh_index[0] = 0;
    s->child.mNumMeshes = 1;
    s->child.mMeshes = s->mesh_index;
    s->sc.mFlags = AI_SCENE_FLAGS_NON_VERBOSE_FORMAT;
    s->sc.mRootNode = &s->root;
    s->sc.mNumMeshes = 1;
    s->sc.mMeshes = s->meshes;
    s->sc.mNumMaterials = 1;
    s->sc.mMaterials = s->mats;
    const char *why = f == SW_FORMAT_OBJ   ? "writing OBJ parts"
                      : f == SW_FORMAT_PLY ? "writing PLY parts"
                                           : "writing STL parts";
    if ((st = sw__assimp_need(why))) goto done;
    wio_ctx wc = {out, 0};
    struct aiFileIO io = {wio_open, wio_close, (aiUserData)(void *)&wc};
    if (sw__ai.aiExportSceneEx(&s->sc, part_format_ids[f], name, &io, 0) != aiReturn_SUCCESS) {
        const char *e = sw__ai.aiGetErrorString();
        if (wc.oom) st = sw__seterr(SW_ERR_NOMEM, "%s: out of memory", name);
        else st = sw__seterr(SW_ERR_WRITE, "%s: assimp could not write it (%s)", name, e && *e ? e : "no reason given");
    }
    if (!st && f == SW_FORMAT_STLB) st = stl_header(out, label, name);
done:
    free(s);
    free(v);
    free(fa);
    free(idx);
    return st;
}

/* Read back what was written and compare: triangles, closedness, volume. */
static int verify_file(const sw_part_mesh *m, const char *tmp, const char *name)
{
    sw_part_mesh r;
    int st = sw_part_mesh_read(&r, tmp);
    if (st)
        return sw__seterr(st == SW_ERR_NOMEM ? st : SW_ERR_WRITE, "%s: reading the written file back failed: %s", name,
                          sw_errmsg());
    double v0 = sw_part_mesh_volume(m), v1 = sw_part_mesh_volume(&r);
    int closed = edges_closed(&r);
    if (r.n_tri != m->n_tri)
        st = sw__seterr(SW_ERR_WRITE, "%s: the file holds %zu triangles, %zu were written", name, r.n_tri, m->n_tri);
    else if (closed < 0)
        st = sw__seterr(SW_ERR_NOMEM, "%s: out of memory checking the file read back", name);
    else if (closed != 1)
        st = sw__seterr(SW_ERR_WRITE, "%s: the file read back is not closed", name);
    else if (!(fabs(v1 - v0) <= 1e-6 * fabs(v0)))
        st = sw__seterr(SW_ERR_WRITE, "%s: the file read back has volume %.9g mm^3, %.9g was written", name, v1, v0);
    sw_part_mesh_free(&r);
    return st;
}

int sw_part_mesh_write(const sw_part_mesh *m, const char *path, sw_part_format format)
{
    char label[64];
    snprintf(label, sizeof label, "sidewind %s", sw_version());
    return mesh_write_labelled(m, path, format, label);
}

int mesh_write_labelled(const sw_part_mesh *m, const char *path, sw_part_format format, const char *label)
{
    return mesh_write_configured(m, path, format, label, NULL, NULL);
}

int mesh_write_configured(const sw_part_mesh *m, const char *path, sw_part_format format, const char *label,
                          const char *slicer_cfg, sw__out_set *set)
{
    if (!m || !path || !*path) return sw__seterr(SW_ERR_INVALID, "sw_part_mesh_write: NULL argument");
    if ((unsigned)format >= SW_FORMATS) return sw__seterr(SW_ERR_INVALID, "unknown part format %d", (int)format);
    if (!m->n_tri) return sw__seterr(SW_ERR_INVALID, "%s: empty mesh", path);
    const char *base = strrchr(path, '/');
    base = base ? base + 1 : path;
    sw_atomic_file a;
    int st = sw_atomic_open(&a, path, "wb");
    if (st) return st;
    st = write_file(m, a.f, format, base, label ? label : "", slicer_cfg);
    /* read back before the rename; a device written in place cannot be */
    if (!st && a.tmp[0] && fflush(a.f) == 0) st = verify_file(m, a.tmp, base);
    int cst = set ? sw__out_set_finish(set, &a, !st) : sw_atomic_commit(&a, !st);
    return st ? st : cst;
}

/* ---- the mesh object ---- */

void sw_part_mesh_free(sw_part_mesh *m)
{
    if (!m) return;
    free(m->xyz_mm);
    free(m->tri);
    memset(m, 0, sizeof *m);
}

void sw_part_mesh_bbox(const sw_part_mesh *m, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; k++) {
        lo[k] = m && m->n_vert ? DBL_MAX : 0;
        hi[k] = m && m->n_vert ? -DBL_MAX : 0;
    }
    for (size_t i = 0; m && i < m->n_vert; i++)
        for (int k = 0; k < 3; k++) {
            double x = m->xyz_mm[3 * i + k];
            if (x < lo[k]) lo[k] = x;
            if (x > hi[k]) hi[k] = x;
        }
}

double sw_part_mesh_volume(const sw_part_mesh *m)
{
    double v = 0;
    for (size_t t = 0; m && t < m->n_tri; t++) {
        const double *a = m->xyz_mm + 3 * m->tri[3 * t], *b = m->xyz_mm + 3 * m->tri[3 * t + 1],
                     *c = m->xyz_mm + 3 * m->tri[3 * t + 2];
        double bc[3];
        sw__cross3(b, c, bc);
        v += a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
    }
    return v / 6.0;
}
