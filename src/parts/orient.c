/* Print orientation of a part (src/parts/internal.h, "Print pose"): a mesh
 * measured the way a slicer sees it (the first layer's area, the overhang
 * steeper than 45 degrees, whether supports are needed) and the pose a part
 * is printed in, chosen among its flat supporting faces and the axis
 * directions of its frame, applied as a rotation and a translation onto
 * z = 0, centred on the bed's origin.  A file of its own: it looks at a
 * finished mesh only, never at the design, so that any part (a rod segment
 * too) gets its pose by the same rule. */
#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "parts/internal.h"

/* ------------------------------------------------------------------ */
/* measuring                                                           */

static const double *vtx(const sw_part_mesh *m, size_t t, int k) { return m->xyz_mm + 3 * m->tri[3 * t + (size_t)k]; }

/* The cross-section at height h, by the shoelace formula over the segments
 * the triangles cut: with z >= h counted as above, each triangle crossing
 * h has one edge going down and one going up (walked counter-clockwise
 * from outside); the segment from the down crossing to the up crossing
 * runs counter-clockwise around the material seen from +z, so the
 * segments' x dy - y dx sum to twice the section's area without joining
 * them into loops (holes count negative, as they must). */
double orient_section_mm2(const sw_part_mesh *m, double h)
{
    double lo[3], hi[3];
    sw_part_mesh_bbox(m, lo, hi);
    double cx = 0.5 * (lo[0] + hi[0]), cy = 0.5 * (lo[1] + hi[1]); /* about the centre: less cancellation */
    double a = 0;
    for (size_t t = 0; t < m->n_tri; t++) {
        const double *p[3] = {vtx(m, t, 0), vtx(m, t, 1), vtx(m, t, 2)};
        int up[3] = {p[0][2] >= h, p[1][2] >= h, p[2][2] >= h};
        if (up[0] == up[1] && up[1] == up[2]) continue;
        double s[2][2] = {{0, 0}, {0, 0}}; /* s[0]: the down crossing, s[1]: the up crossing */
        for (int k = 0; k < 3; k++) {
            const double *u = p[k], *v = p[(k + 1) % 3];
            if (up[k] == up[(k + 1) % 3]) continue;
            double f = (h - u[2]) / (v[2] - u[2]);
            double *q = s[up[k] ? 0 : 1];
            q[0] = u[0] + f * (v[0] - u[0]) - cx;
            q[1] = u[1] + f * (v[1] - u[1]) - cy;
        }
        a += s[0][0] * s[1][1] - s[1][0] * s[0][1];
    }
    return 0.5 * a;
}

/* Area of the part of triangle p with z >= h (a planar polygon clipped by
 * one plane, Sutherland-Hodgman). */
static double area_above(const double *p[3], double h)
{
    double q[4][3];
    int n = 0;
    for (int k = 0; k < 3; k++) {
        const double *u = p[k], *v = p[(k + 1) % 3];
        int iu = u[2] >= h, iv = v[2] >= h;
        if (iu) memcpy(q[n++], u, sizeof q[0]);
        if (iu != iv) {
            double f = (h - u[2]) / (v[2] - u[2]);
            for (int j = 0; j < 3; j++) q[n][j] = u[j] + f * (v[j] - u[j]);
            n++;
        }
    }
    double s[3] = {0, 0, 0};
    for (int i = 1; i + 1 < n; i++) {
        double e1[3], e2[3], c[3];
        for (int j = 0; j < 3; j++) {
            e1[j] = q[i][j] - q[0][j];
            e2[j] = q[i + 1][j] - q[0][j];
        }
        sw__cross3(e1, e2, c);
        for (int j = 0; j < 3; j++) s[j] += c[j];
    }
    return 0.5 * sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
}

void orient_measure(print_stats *out, const sw_part_mesh *m, double layer_mm)
{
    memset(out, 0, sizeof *out);
    if (!m || !m->n_tri) return;
    double lo[3], hi[3];
    sw_part_mesh_bbox(m, lo, hi);
    double h = lo[2] + 0.5 * layer_mm, c45 = cos(ORIENT_OVERHANG_DEG * SW_DEG);
    out->first_layer_mm2 = orient_section_mm2(m, h);
    out->height_mm = hi[2] - lo[2];
    out->footprint_mm = fmin(hi[0] - lo[0], hi[1] - lo[1]);
    for (size_t t = 0; t < m->n_tri; t++) {
        const double *p[3] = {vtx(m, t, 0), vtx(m, t, 1), vtx(m, t, 2)};
        double e1[3], e2[3], n[3];
        for (int j = 0; j < 3; j++) {
            e1[j] = p[1][j] - p[0][j];
            e2[j] = p[2][j] - p[0][j];
        }
        sw__cross3(e1, e2, n);
        double len = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        if (!(len > 0) || n[2] >= -c45 * len) continue; /* not facing down more than 45 deg from vertical */
        out->overhang_mm2 += area_above(p, h);
    }
    out->supports_needed = out->overhang_mm2 > ORIENT_SUPPORT_MM2;
}

/* ------------------------------------------------------------------ */
/* poses                                                               */

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

/* The rotation taking unit vector d to (0, 0, -1): exact (a signed
 * permutation) for the axis directions, Rodrigues' formula otherwise. */
static void rotation_down(const double d[3], double R[3][3])
{
    memset(R, 0, 9 * sizeof R[0][0]);
    for (int k = 0; k < 3; k++)
        if (fabs(d[k]) == 1.0) {
            double s = d[k];
            int a = (k + 1) % 3, b = (k + 2) % 3; /* (a, b, k) is a cyclic, right-handed order */
            /* d = s e_k -> -e_z; e_a -> e_x; e_b -> -s e_y keeps det R = +1 */
            R[2][k] = -s;
            R[0][a] = 1;
            R[1][b] = -s;
            return;
        }
    const double t[3] = {0, 0, -1};
    double k[3], c = dot3(d, t);
    sw__cross3(d, t, k);
    double s = sqrt(dot3(k, k)); /* > 0: d is not an axis direction */
    for (int j = 0; j < 3; j++) k[j] /= s;
    double K[3][3] = {{0, -k[2], k[1]}, {k[2], 0, -k[0]}, {-k[1], k[0], 0}};
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) {
            double kk = 0;
            for (int l = 0; l < 3; l++) kk += K[i][l] * K[l][j];
            R[i][j] = (i == j) + s * K[i][j] + (1 - c) * kk;
        }
}

/* xyz = R v + t of every vertex of m into out (n_vert x 3). */
static void transform(const sw_part_mesh *m, double R[3][3], const double t[3], double *out)
{
    for (size_t i = 0; i < m->n_vert; i++) {
        const double *v = m->xyz_mm + 3 * i;
        for (int r = 0; r < 3; r++) out[3 * i + r] = R[r][0] * v[0] + R[r][1] * v[1] + R[r][2] * v[2] + t[r];
    }
}

/* The pose of direction d down: R, then t so that the mesh's lowest point
 * is on z = 0 and its footprint's bounding box centred on x = y = 0; the
 * stats of the mesh so placed.  scratch: 3 n_vert doubles. */
static void place(print_pose *p, const sw_part_mesh *m, const double d[3], int face, double layer_mm,
                  double *scratch)
{
    memset(p, 0, sizeof *p);
    memcpy(p->down, d, sizeof p->down);
    p->face = face;
    rotation_down(d, p->R);
    const double zero[3] = {0, 0, 0};
    transform(m, p->R, zero, scratch);
    sw_part_mesh r = {m->n_vert, m->n_tri, scratch, m->tri};
    double lo[3], hi[3];
    sw_part_mesh_bbox(&r, lo, hi);
    p->t[0] = -0.5 * (lo[0] + hi[0]);
    p->t[1] = -0.5 * (lo[1] + hi[1]);
    p->t[2] = -lo[2];
    for (size_t i = 0; i < m->n_vert; i++)
        for (int k = 0; k < 3; k++) scratch[3 * i + k] += p->t[k];
    orient_measure(&p->s, &r, layer_mm);
}

typedef struct {
    int key[3]; /* the unit normal quantized */
    double n[3], area, offset;
} facet;

static int facet_cmp(const void *a, const void *b)
{
    const facet *u = a, *v = b;
    for (int k = 0; k < 3; k++)
        if (u->key[k] != v->key[k]) return u->key[k] < v->key[k] ? -1 : 1;
    return 0;
}

typedef struct {
    double n[3], area;
} cluster;

static int cluster_cmp(const void *a, const void *b)
{
    double x = ((const cluster *)a)->area, y = ((const cluster *)b)->area;
    return x > y ? -1 : x < y;
}

/* The flat supporting faces of m: facets grouped by their normal
 * (quantized to 1/ORIENT_NORMAL_Q, about 0.03 deg), each group's area
 * counted over the facets on the plane where the mesh ends in that
 * direction (within ORIENT_PLANE_MM); the largest `cap` groups with at
 * least ORIENT_FACE_MM2 on it, largest first, into out.  -1: out of memory. */
static int supporting_faces(const sw_part_mesh *m, cluster *out, int cap)
{
    facet *f = sw__malloc(m->n_tri * sizeof *f);
    cluster *c = sw__malloc(m->n_tri * sizeof *c);
    if (!f || !c) {
        free(f);
        free(c);
        return -1;
    }
    size_t nf = 0, nc = 0;
    for (size_t t = 0; t < m->n_tri; t++) {
        const double *p0 = vtx(m, t, 0), *p1 = vtx(m, t, 1), *p2 = vtx(m, t, 2);
        double e1[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]}, e2[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
        facet *q = &f[nf];
        sw__cross3(e1, e2, q->n);
        double len = sqrt(dot3(q->n, q->n));
        if (!(len > 0)) continue;
        for (int k = 0; k < 3; k++) {
            q->n[k] /= len;
            q->key[k] = (int)lround(q->n[k] * ORIENT_NORMAL_Q);
        }
        q->area = 0.5 * len;
        q->offset = dot3(q->n, p0);
        nf++;
    }
    qsort(f, nf, sizeof *f, facet_cmp);
    for (size_t i = 0; i < nf;) {
        size_t j = i;
        double n[3] = {0, 0, 0};
        while (j < nf && !facet_cmp(&f[i], &f[j])) {
            for (int k = 0; k < 3; k++) n[k] += f[j].area * f[j].n[k];
            j++;
        }
        double len = sqrt(dot3(n, n)); /* the group's area (the normals nearly agree) */
        if (len >= ORIENT_FACE_MM2) { /* smaller groups cannot have that much on the plane: no scan */
            for (int k = 0; k < 3; k++) n[k] /= len;
            double top = -DBL_MAX; /* where the mesh ends in direction n */
            for (size_t v = 0; v < m->n_vert; v++) top = fmax(top, dot3(n, m->xyz_mm + 3 * v));
            double a = 0;
            for (size_t q = i; q < j; q++)
                if (f[q].offset >= top - ORIENT_PLANE_MM) a += f[q].area;
            if (a >= ORIENT_FACE_MM2) c[nc++] = (cluster){{n[0], n[1], n[2]}, a};
        }
        i = j;
    }
    qsort(c, nc, sizeof *c, cluster_cmp);
    int n = 0;
    for (size_t i = 0; i < nc && n < cap; i++) out[n++] = c[i];
    free(f);
    free(c);
    return n;
}

int orient_candidates(print_pose *out, int cap, const sw_part_mesh *m, double layer_mm)
{
    if (!m || !m->n_tri || cap < 6) return sw__seterr(SW_ERR_INVALID, "orient_candidates: no mesh or no room");
    double *scratch = sw__malloc(3 * m->n_vert * sizeof *scratch);
    cluster faces[ORIENT_MAX_FACES];
    int nf = scratch ? supporting_faces(m, faces, ORIENT_MAX_FACES) : -1;
    if (nf < 0) {
        free(scratch);
        return sw__seterr(SW_ERR_NOMEM, "out of memory choosing a print pose");
    }
    /* the part frame's -z first: the pose it is built in wins a tie */
    static const double axes[6][3] = {{0, 0, -1}, {0, 0, 1}, {-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}};
    int n = 0;
    for (int i = 0; i < 6; i++) {
        int face = 0;
        for (int j = 0; j < nf; j++) face |= dot3(faces[j].n, axes[i]) > cos(ORIENT_SAME_DEG * SW_DEG);
        place(&out[n++], m, axes[i], face, layer_mm, scratch);
    }
    for (int j = 0; j < nf && n < cap; j++) {
        int dup = 0;
        for (int i = 0; i < n && !dup; i++) dup = dot3(out[i].down, faces[j].n) > cos(ORIENT_SAME_DEG * SW_DEG);
        if (!dup) place(&out[n++], m, faces[j].n, 1, layer_mm, scratch);
    }
    free(scratch);
    return n;
}

int orient_choose(print_pose *best, const sw_part_mesh *m, double layer_mm, double max_height_mm)
{
    print_pose *c = sw__malloc(ORIENT_MAX_CANDIDATES * sizeof *c);
    if (!c) return sw__seterr(SW_ERR_NOMEM, "out of memory choosing a print pose");
    int n = orient_candidates(c, ORIENT_MAX_CANDIDATES, m, layer_mm);
    if (n < 0) {
        free(c);
        return n;
    }
    /* the rule (docs/parts.md, "Print orientation"): poses that fit the
     * printer's height and are not slender (height at most ORIENT_SLENDER
     * times the narrower side of the part's footprint: a tall thin part
     * sways under the nozzle) -- all, if none is; of those, the ones with
     * at least half the largest first layer; of those, the least overhang
     * (within 1 mm^2 + 1 %), then the largest first layer by more than
     * 1 mm^2 + 10 %, then the candidates' order (the part frame's -z
     * first, the axis directions before the turned faces: a face a few
     * degrees off an axis -- a facet of a tessellated cylinder -- that
     * gains a little first layer is not worth a turned, re-rounded file) */
    int fits = 0;
    for (int i = 0; i < n; i++) {
        c[i].admissible = (!(max_height_mm > 0) || c[i].s.height_mm <= max_height_mm) &&
                          c[i].s.height_mm <= ORIENT_SLENDER * c[i].s.footprint_mm;
        fits |= c[i].admissible;
    }
    double amax = 0;
    for (int i = 0; i < n; i++) {
        c[i].admissible |= !fits;
        if (c[i].admissible) amax = fmax(amax, c[i].s.first_layer_mm2);
    }
    double omin = DBL_MAX;
    for (int i = 0; i < n; i++) {
        c[i].admissible &= c[i].s.first_layer_mm2 >= 0.5 * amax;
        if (c[i].admissible) omin = fmin(omin, c[i].s.overhang_mm2);
    }
    int b = -1;
    for (int i = 0; i < n; i++) {
        if (!c[i].admissible || c[i].s.overhang_mm2 > omin + 1.0 + 0.01 * omin) continue;
        if (b < 0 || c[i].s.first_layer_mm2 > c[b].s.first_layer_mm2 * 1.1 + 1.0) b = i;
    }
    *best = c[b];
    free(c);
    return SW_OK;
}

void orient_apply(sw_part_mesh *m, const print_pose *p)
{
    for (size_t i = 0; i < m->n_vert; i++) {
        double *v = m->xyz_mm + 3 * i, w[3];
        for (int r = 0; r < 3; r++) w[r] = p->R[r][0] * v[0] + p->R[r][1] * v[1] + p->R[r][2] * v[2] + p->t[r];
        for (int r = 0; r < 3; r++) v[r] = (double)(float)w[r]; /* what the files hold: file_value() */
    }
}

int orient_is_identity(const print_pose *p)
{
    for (int i = 0; i < 3; i++) {
        if (p->t[i] != 0) return 0;
        for (int j = 0; j < 3; j++)
            if (p->R[i][j] != (i == j)) return 0;
    }
    return 1;
}

void orient_describe(char *buf, size_t cap, const print_pose *p)
{
    static const char *const ax[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; k++)
        if (fabs(p->down[k]) == 1.0) {
            snprintf(buf, cap, "%s%s down%s", p->down[k] < 0 ? "-" : "+", ax[k], p->face ? " (a flat face)" : "");
            return;
        }
    snprintf(buf, cap, "(%.4f, %.4f, %.4f) down (a flat face)", p->down[0], p->down[1], p->down[2]);
}

/* ------------------------------------------------------------------ */
/* a part in its print pose                                            */

int orient_part(print_pose *out, sw_part_mesh *m, sw_mesh_checks *chk, double layer_mm, double max_height_mm)
{
    int st = orient_choose(out, m, layer_mm, max_height_mm);
    if (st || orient_is_identity(out)) return st;
    size_t nb = 3 * m->n_vert * sizeof *m->xyz_mm;
    double *keep = sw__malloc(nb);
    if (!keep) return sw__seterr(SW_ERR_NOMEM, "out of memory turning a part to its print pose");
    memcpy(keep, m->xyz_mm, nb);
    orient_apply(m, out);
    sw_mesh_checks c;
    st = sw_part_mesh_check(&c, m); /* rotated and rounded again: checked again */
    if (!st && c.ok) {
        if (chk) *chk = c;
    } else if (!st) {
        /* rounding the turned mesh broke it (never seen): print it as built */
        memcpy(m->xyz_mm, keep, nb);
        memset(out, 0, sizeof *out);
        for (int k = 0; k < 3; k++) out->R[k][k] = 1;
        out->down[2] = -1;
        orient_measure(&out->s, m, layer_mm);
    }
    free(keep);
    return st;
}
