/* Meshes (STL by sidewind's own reader or assimp's, other formats by
 * assimp's C API) and the DRFM force on a rigid triangulated body: the
 * classic 3D-RFT calculator (SPEC §3).
 *
 * Reader.  src/model/stl.c checks the file first (stl.h) and decides what
 * it is: binary STL (exactly 84 + 50 n bytes) is read there, without
 * assimp, at the speed of the disk cache; ASCII STL ("solid" and text,
 * scanned for what assimp would let through) goes to assimp as STL, under
 * a fixed name ending in .stl with file callbacks, so that the file's name
 * does not matter; anything else goes to assimp by its name (OBJ, PLY,
 * OFF, 3MF, glTF ... whatever the extension says assimp reads), and a file
 * that is neither STL nor named like another format gets the STL diagnosis
 * (truncated, trailing data, not STL).  assimp's result is checked again
 * (triangle count, every face a triangle, finite coordinates).  STL is
 * imported without any post-processing step, other formats with
 * aiProcess_Triangulate only (polygons, which keep their winding): the
 * vertices keep the file's order, so the winding (counter-clockwise seen
 * from outside) gives the outward normals; the file's stored normals are
 * ignored.  Other formats' scene graphs are applied (each node's
 * transform, in double; a mirroring one reverses the winding back).  The
 * file's coordinates are taken in the caller's unit (scale): a unit the
 * file declares (3MF, glTF) is not applied.  Nothing is printed: assimp
 * logs only through its DefaultLogger, which does not exist unless someone
 * creates it (aiEnableVerboseLogging / aiAttachLogStream).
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
#include <assimp/postprocess.h>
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
#include "model/assimp.h"
#include "model/stl.h"
#include "sidewind/mesh.h"

/* ------------------------------------------------------------------ */
/* Reading a mesh                                                      */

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
    struct aiFile *f = sw__calloc(1, sizeof *f);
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

/* A transform of the scene graph, double: x' = r[0..2] . x + r[3] etc.
 * (assimp's row-major 4x4 without its last row); flip when it mirrors (a
 * negative determinant), which reverses the winding. */
typedef struct {
    double r[12];
    int ident, flip;
} xform;

static const xform xform_identity = {{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}, 1, 0};

/* Every face of `me` a triangle of existing vertices; `what` names a face
 * in the message ("facet" for STL).  n0: faces before this mesh. */
static int mesh_check(const struct aiMesh *me, const char *path, const char *what, size_t n0)
{
    for (unsigned f = 0; f < me->mNumFaces; f++) {
        const struct aiFace *fa = &me->mFaces[f];
        if (fa->mNumIndices != 3)
            return sw__seterr(SW_ERR_PARSE, "%s: %s %zu has %u vertices, not 3", path, what, n0 + f + 1,
                              fa->mNumIndices);
        for (int k = 0; k < 3; k++)
            if (fa->mIndices[k] >= me->mNumVertices)
                return sw__seterr(SW_ERR_PARSE, "%s: %s %zu refers to a missing vertex", path, what, n0 + f + 1);
    }
    return SW_OK;
}

/* The faces of a checked mesh into xyz from triangle *t on, transformed
 * and scaled (with the identity: the file's float, converted and scaled,
 * nothing else: the binary fast path gives the same bits). */
static int mesh_emit(const struct aiMesh *me, const xform *T, double scale, const char *path, size_t n,
                     double *xyz, size_t *t)
{
    static const int order[2][3] = {{0, 1, 2}, {0, 2, 1}};
    for (unsigned f = 0; f < me->mNumFaces; f++, ++*t) {
        const struct aiFace *fa = &me->mFaces[f];
        for (int k = 0; k < 3; k++) {
            const struct aiVector3D *p = &me->mVertices[fa->mIndices[order[T->flip][k]]];
            double c[3] = {p->x, p->y, p->z};
            if (!T->ident) {
                const double *r = T->r, x = c[0], y = c[1], z = c[2];
                for (int j = 0; j < 3; j++) c[j] = r[4 * j] * x + r[4 * j + 1] * y + r[4 * j + 2] * z + r[4 * j + 3];
            }
            for (int j = 0; j < 3; j++) {
                double s = c[j] * scale;
                if (!isfinite(c[j]) || !isfinite(s))
                    return sw__seterr(SW_ERR_PARSE, "%s: triangle %zu of %zu has a non-finite coordinate (%g%s)",
                                      path, *t + 1, n, c[j], isfinite(c[j]) ? " overflows after scaling" : "");
                xyz[9 * *t + 3 * (size_t)k + (size_t)j] = s;
            }
        }
    }
    return SW_OK;
}

/* A walk over the scene graph: counts and checks the faces (xyz NULL),
 * then writes them, each mesh in the transform of every node that holds it. */
typedef struct {
    const struct aiScene *sc;
    const char *path;
    double scale, *xyz;
    size_t n, t;
} walk;

enum { MAX_NODE_DEPTH = 64 };

static int walk_node(walk *w, const struct aiNode *nd, const xform *P, int depth)
{
    if (depth > MAX_NODE_DEPTH)
        return sw__seterr(SW_ERR_PARSE, "%s: scene nodes nested deeper than %d", w->path, MAX_NODE_DEPTH);
    const float *m = &nd->mTransformation.a1; /* row-major a1 a2 a3 a4, b1 ... */
    xform T = {{0}, 1, 0};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 4; j++) {
            double v = (j == 3) ? P->r[4 * i + 3] : 0;
            for (int q = 0; q < 3; q++) v += P->r[4 * i + q] * m[4 * q + j];
            T.r[4 * i + j] = v;
            T.ident &= v == xform_identity.r[4 * i + j];
        }
    const double *r = T.r;
    double det = r[0] * (r[5] * r[10] - r[6] * r[9]) - r[1] * (r[4] * r[10] - r[6] * r[8]) +
                 r[2] * (r[4] * r[9] - r[5] * r[8]);
    T.flip = det < 0;
    for (unsigned i = 0; i < nd->mNumMeshes; i++) {
        if (nd->mMeshes[i] >= w->sc->mNumMeshes)
            return sw__seterr(SW_ERR_PARSE, "%s: a scene node refers to a missing mesh", w->path);
        const struct aiMesh *me = w->sc->mMeshes[nd->mMeshes[i]];
        int rc;
        if (!w->xyz) {
            if ((rc = mesh_check(me, w->path, "face", w->n))) return rc;
            w->n += me->mNumFaces;
        } else if ((rc = mesh_emit(me, &T, w->scale, w->path, w->n, w->xyz, &w->t))) {
            return rc;
        }
    }
    for (unsigned c = 0; c < nd->mNumChildren; c++) {
        int rc = walk_node(w, nd->mChildren[c], &T, depth + 1);
        if (rc) return rc;
    }
    return SW_OK;
}

/* STL through assimp: every solid is one of sc->mMeshes, in the file's
 * order, with no transform; the count must be the one the precheck found. */
static int collect_stl(const struct aiScene *sc, const char *path, double scale, sw__mesh_kind kind,
                       uint32_t declared, size_t nfacet, sw_mesh *out)
{
    size_t n = 0;
    int rc;
    for (unsigned i = 0; i < sc->mNumMeshes; i++) {
        if ((rc = mesh_check(sc->mMeshes[i], path, "facet", n))) return rc;
        n += sc->mMeshes[i]->mNumFaces;
    }
    if (n == 0) return sw__seterr(SW_ERR_PARSE, "%s: STL with zero triangles (empty mesh)", path);
    if (n > SW_MESH_MAX_TRIANGLES)
        return sw__seterr(SW_ERR_LIMIT, "%s: %zu triangles, more than the limit of %zu", path, n,
                          SW_MESH_MAX_TRIANGLES);
    if (kind == SW__MESH_STL_BINARY && n != (size_t)declared)
        return sw__seterr(SW_ERR_PARSE, "%s: read %zu triangles but the header declares %lu", path, n,
                          (unsigned long)declared);
    if (kind == SW__MESH_STL_ASCII && n != nfacet)
        return sw__seterr(SW_ERR_PARSE, "%s: assimp read %zu triangles but the file has %zu facets", path, n,
                          nfacet);
    double *xyz = sw__malloc(n * 9 * sizeof *xyz);
    if (!xyz) return sw__seterr(SW_ERR_NOMEM, "%s: out of memory for %zu triangles", path, n);
    size_t t = 0;
    for (unsigned i = 0; i < sc->mNumMeshes && rc == SW_OK; i++)
        rc = mesh_emit(sc->mMeshes[i], &xform_identity, scale, path, n, xyz, &t);
    if (rc) {
        free(xyz);
        return rc;
    }
    out->n_tri = n;
    out->xyz = xyz;
    return SW_OK;
}

/* Another format: the triangles of the scene graph, with its transforms. */
static int collect_scene(const struct aiScene *sc, const char *path, double scale, sw_mesh *out)
{
    if (!sc->mRootNode) return sw__seterr(SW_ERR_PARSE, "%s: the file holds no scene (no mesh)", path);
    walk w = {sc, path, scale, NULL, 0, 0};
    int rc = walk_node(&w, sc->mRootNode, &xform_identity, 0);
    if (rc) return rc;
    if (w.n == 0) return sw__seterr(SW_ERR_PARSE, "%s: no triangles (empty mesh)", path);
    if (w.n > SW_MESH_MAX_TRIANGLES)
        return sw__seterr(SW_ERR_LIMIT, "%s: %zu triangles, more than the limit of %zu", path, w.n,
                          SW_MESH_MAX_TRIANGLES);
    w.xyz = sw__malloc(w.n * 9 * sizeof *w.xyz);
    if (!w.xyz) return sw__seterr(SW_ERR_NOMEM, "%s: out of memory for %zu triangles", path, w.n);
    if ((rc = walk_node(&w, sc->mRootNode, &xform_identity, 0))) {
        free(w.xyz);
        return rc;
    }
    out->n_tri = w.n;
    out->xyz = w.xyz;
    return SW_OK;
}

/* 1 for a name that assimp reads as a format other than STL (by its
 * extension), 0 if not; asking loads assimp, so a status (< 0) if it cannot
 * be loaded.  A .stl name never loads it (the binary fast path). */
static int other_format_name(const char *path)
{
    const char *slash = strrchr(path, '/'), *dot = strrchr(path, '.');
    if (!dot || (slash && dot < slash) || dot[1] == '\0') return 0;
    char ext[16], purpose[48];
    size_t n = strlen(dot);
    if (n >= sizeof ext) return 0;
    for (size_t i = 0; i <= n; i++) ext[i] = (char)(dot[i] >= 'A' && dot[i] <= 'Z' ? dot[i] + 32 : dot[i]);
    if (!strcmp(ext, ".stl")) return 0;
    char fmt[16]; /* "OBJ": the extension without its dot, upper case, NUL included */
    for (size_t i = 0; i < n; i++) {
        char c = ext[i + 1];
        fmt[i] = (char)(c >= 'a' && c <= 'z' ? c - 32 : c);
    }
    snprintf(purpose, sizeof purpose, "reading %s meshes", fmt);
    int st = sw__assimp_need(purpose);
    if (st) return st;
    return sw__ai.aiIsExtensionSupported(ext) == AI_TRUE;
}

int sw__mesh_load(sw_mesh *out, const char *path, double scale, int use_assimp)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw_mesh_load_stl: out is NULL");
    out->n_tri = 0;
    out->xyz = NULL;
    if (!path || !*path) return sw__seterr(SW_ERR_INVALID, "sw_mesh_load_stl: no file name");
    if (!isfinite(scale) || !(scale > 0))
        return sw__seterr(SW_ERR_INVALID, "%s: scale %g is not a finite positive number", path, scale);

    sw__mesh_kind kind = SW__MESH_STL_BINARY;
    uint32_t declared = 0;
    size_t nfacet = 0;
    int other = other_format_name(path);
    if (other < 0) return other;
    int rc = sw__stl_precheck(path, other, &kind, &declared, &nfacet);
    if (rc) return rc;
    if (kind == SW__MESH_STL_BINARY && !use_assimp) return sw__stl_read_binary(out, path, declared, scale);
    if (kind != SW__MESH_OTHER &&
        (rc = sw__assimp_need(kind == SW__MESH_STL_ASCII ? "reading ASCII STL meshes" : "reading STL through assimp")))
        return rc;

    const struct aiScene *sc;
    if (kind == SW__MESH_OTHER) {
        /* assimp's own file access (an OBJ finds its .mtl beside it);
         * polygons split into triangles, keeping their winding */
        sc = sw__ai.aiImportFile(path, aiProcess_Triangulate);
    } else {
        stl_io_ctx ctx = {path};
        struct aiFileIO io = {io_open, io_close, (aiUserData)(void *)&ctx};
        sc = sw__ai.aiImportFileEx("sidewind-input.stl", 0, &io);
    }
    if (!sc) {
        const char *e = sw__ai.aiGetErrorString();
        return sw__seterr(SW_ERR_PARSE, "%s: not a readable %smesh (assimp: %s)", path,
                          kind == SW__MESH_OTHER ? "" : "STL ", (e && *e) ? e : "no reason given");
    }
    rc = kind == SW__MESH_OTHER ? collect_scene(sc, path, scale, out)
                                : collect_stl(sc, path, scale, kind, declared, nfacet, out);
    sw__ai.aiReleaseImport(sc);
    return rc;
}

int sw_mesh_load_stl(sw_mesh *out, const char *path, double scale) { return sw__mesh_load(out, path, scale, 0); }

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
/* min and max(x, 0) of finite values (sw_mesh_force_ex checks every
 * vertex): fmin/fmax are libm calls unless -ffinite-math-only, 3 % of a
 * whole `sidewind force` run in calls (issue 18); these compile to minsd/maxsd. */
static inline double min3(double a, double b, double c)
{
    double m = a < b ? a : b;
    return m < c ? m : c;
}
static inline double positive_part(double x) { return x > 0 ? x : 0.0; }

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
    if (!(min3(p[0][2], p[1][2], p[2][2]) < zc)) return 0; /* all above */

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
        double e0 = positive_part(zc - v0[2]), e1 = positive_part(zc - v1[2]), e2 = positive_part(zc - v2[2]);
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
    /* a batch of BATCH elements (458 kB), or of the whole mesh when it is
     * smaller: no flush happens before the last either way, so the sums
     * are the same */
    const size_t cap = m->n_tri < BATCH ? (m->n_tri ? m->n_tri : 1) : BATCH;
    double *block = sw__mesh_alloc((size_t)B_N * cap * sizeof *block);
    if (!block) return sw__seterr(SW_ERR_NOMEM, "out of memory for the element buffers");
    batch b = {.n = 0};
    for (int k = 0; k < B_N; k++) b.a[k] = block + (size_t)k * cap;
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
        if (b.n == cap) flush(&b, &prm, grazing, O, &s);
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
