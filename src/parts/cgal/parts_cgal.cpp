// The CGAL part of libsidewind: Boolean operations on closed triangle meshes
// and the validity checks of printable parts (src/cgal/parts_cgal.h).
//
// All of libsidewind's CGAL code is in this one file: a translation unit
// with Polygon_mesh_processing costs ~45 s and ~1.7 GiB to compile.  Every
// entry point catches every C++ exception (CGAL throws on failed
// preconditions, the STL on allocation failure) and returns an sw_status.
//
// Kernel: EPICK (exact predicates, inexact constructions).  Corefinement
// with rounded constructions is robust as long as the operands meet in
// general position; parts.c builds its primitives so that they do (no
// coincident surfaces, tessellation nodes of different operands offset), and
// every finished part is checked here, after rounding to float, before it is
// written: a part that fails is an error, never a warning.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/corefinement.h>
#include <CGAL/Polygon_mesh_processing/intersection.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/shape_predicates.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>

#include <algorithm>
#include <cmath>
#include <array>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <utility>
#include <vector>

extern "C" {
#include "base/internal.h"
}
#include "parts/cgal/parts_cgal.h"

namespace {

typedef CGAL::Exact_predicates_inexact_constructions_kernel K;
typedef K::Point_3 Point;
typedef CGAL::Surface_mesh<Point> Mesh;
namespace PMP = CGAL::Polygon_mesh_processing;

typedef std::array<std::size_t, 3> Tri;

int index_check(const double *xyz, std::size_t nv, const uint32_t *tri, std::size_t nt, const char *what)
{
    if (nt == 0 || nv < 4 || !xyz || !tri)
        return sw__seterr(SW_ERR_INTERNAL, "%s: empty mesh (%zu vertices, %zu triangles)", what, nv, nt);
    for (std::size_t i = 0; i < 3 * nt; i++)
        if (tri[i] >= nv)
            return sw__seterr(SW_ERR_INTERNAL, "%s: triangle %zu refers to vertex %u of %zu", what, i / 3,
                              (unsigned)tri[i], nv);
    for (std::size_t i = 0; i < 3 * nv; i++)
        if (!std::isfinite(xyz[i]))
            return sw__seterr(SW_ERR_INTERNAL, "%s: vertex %zu is not finite", what, i / 3);
    return SW_OK;
}

void soup(const double *xyz, std::size_t nv, const uint32_t *tri, std::size_t nt, std::vector<Point> &pts,
          std::vector<Tri> &polys)
{
    pts.reserve(nv);
    for (std::size_t i = 0; i < nv; i++) pts.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    polys.reserve(nt);
    for (std::size_t t = 0; t < nt; t++) polys.push_back(Tri{tri[3 * t], tri[3 * t + 1], tri[3 * t + 2]});
}

// Undirected edge use counts: closed iff every edge is used exactly twice.
bool soup_closed(const std::vector<Tri> &polys)
{
    std::vector<std::pair<std::size_t, std::size_t>> e;
    e.reserve(3 * polys.size());
    for (const Tri &t : polys)
        for (int k = 0; k < 3; k++) {
            std::size_t a = t[k], b = t[(k + 1) % 3];
            e.emplace_back(std::min(a, b), std::max(a, b));
        }
    std::sort(e.begin(), e.end());
    for (std::size_t i = 0; i < e.size();) {
        std::size_t j = i;
        while (j < e.size() && e[j] == e[i]) j++;
        if (j - i != 2) return false;
        i = j;
    }
    return true;
}

} // namespace

struct sw__cgm {
    Mesh m;
};

extern "C" int sw__cgm_new(sw__cgm **out, const double *xyz, size_t n_vert, const uint32_t *tri, size_t n_tri,
                           const char *what)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw__cgm_new: out is NULL");
    *out = nullptr;
    if (!what) what = "mesh";
    int st = index_check(xyz, n_vert, tri, n_tri, what);
    if (st) return st;
    try {
        std::vector<Point> pts;
        std::vector<Tri> polys;
        soup(xyz, n_vert, tri, n_tri, pts, polys);
        if (!PMP::is_polygon_soup_a_polygon_mesh(polys))
            return sw__seterr(SW_ERR_INTERNAL, "%s: the triangles do not form an oriented 2-manifold surface", what);
        sw__cgm *m = new sw__cgm;
        PMP::polygon_soup_to_polygon_mesh(pts, polys, m->m);
        *out = m;
        return SW_OK;
    } catch (const std::bad_alloc &) {
        return sw__seterr(SW_ERR_NOMEM, "%s: out of memory building the mesh", what);
    } catch (const std::exception &e) {
        return sw__seterr(SW_ERR_INTERNAL, "%s: CGAL: %s", what, e.what());
    } catch (...) {
        return sw__seterr(SW_ERR_INTERNAL, "%s: CGAL: unknown exception", what);
    }
}

extern "C" void sw__cgm_free(sw__cgm *m) { delete m; }

extern "C" size_t sw__cgm_faces(const sw__cgm *m) { return m ? m->m.number_of_faces() : 0; }

namespace {
// Thrown from inside the corefinement when the cancel flag is set: CGAL's
// own state unwinds (RAII); the operands are discarded by the caller.
struct Cancelled {};

// The corefinement's progress callbacks (CGAL 5.1 and later), each a check
// of the flag: the long loops of a Boolean operation call one of them at
// every step.
struct Cancel_visitor : PMP::Corefinement::Default_visitor<Mesh> {
    const volatile sig_atomic_t *flag = nullptr;
    void check() const
    {
        if (flag && *flag) throw Cancelled();
    }
    void progress_filtering_intersections(double) const { check(); }
    void edge_face_intersections_step() const { check(); }
    void intersection_of_coplanar_faces_step() const { check(); }
    void triangulating_faces_step() const { check(); }
    void start_building_output() const { check(); }
    void new_vertex_added(std::size_t, boost::graph_traits<Mesh>::vertex_descriptor, const Mesh &) { check(); }
};
} // namespace

extern "C" int sw__cgm_boolean(sw__cgm *a, const sw__cgm *b, int op, const char *what,
                               const volatile sig_atomic_t *cancel)
{
    if (!a || !b) return sw__seterr(SW_ERR_INVALID, "sw__cgm_boolean: NULL mesh");
    if (!what) what = "Boolean operation";
    static const char *const names[] = {"union", "difference", "intersection"};
    if (op < 0 || op > 2) return sw__seterr(SW_ERR_INVALID, "sw__cgm_boolean: unknown operation %d", op);
    try {
        Mesh &aa = a->m; // refined in place, as on any failure: the caller frees it
        Mesh bb = b->m;  // corefinement refines both operands
        Mesh out;
        Cancel_visitor v;
        v.flag = cancel;
        auto np = CGAL::parameters::visitor(v);
        bool ok;
        if (op == SW__CGM_UNION) ok = PMP::corefine_and_compute_union(aa, bb, out, np);
        else if (op == SW__CGM_DIFFERENCE) ok = PMP::corefine_and_compute_difference(aa, bb, out, np);
        else ok = PMP::corefine_and_compute_intersection(aa, bb, out, np);
        if (!ok)
            return sw__seterr(SW_ERR_INTERNAL, "%s: the %s is not a 2-manifold (CGAL corefinement)", what, names[op]);
        if (out.number_of_faces() == 0)
            return sw__seterr(SW_ERR_INTERNAL, "%s: the %s is empty", what, names[op]);
        a->m = std::move(out);
        return SW_OK;
    } catch (const Cancelled &) {
        return sw__seterr(SW_ERR_IO, "interrupted");
    } catch (const std::bad_alloc &) {
        return sw__seterr(SW_ERR_NOMEM, "%s: out of memory in the %s", what, names[op]);
    } catch (const std::exception &e) {
        return sw__seterr(SW_ERR_INTERNAL, "%s: CGAL %s: %s", what, names[op], e.what());
    } catch (...) {
        return sw__seterr(SW_ERR_INTERNAL, "%s: CGAL %s: unknown exception", what, names[op]);
    }
}

extern "C" int sw__cgm_export(const sw__cgm *m, double **xyz, size_t *n_vert, uint32_t **tri, size_t *n_tri)
{
    if (!m || !xyz || !n_vert || !tri || !n_tri) return sw__seterr(SW_ERR_INVALID, "sw__cgm_export: NULL argument");
    *xyz = nullptr;
    *tri = nullptr;
    *n_vert = *n_tri = 0;
    try {
        const Mesh &g = m->m;
        std::size_t nv = g.number_of_vertices(), nf = g.number_of_faces();
        if (nv > UINT32_MAX) return sw__seterr(SW_ERR_LIMIT, "mesh of %zu vertices is too large", nv);
        double *x = static_cast<double *>(std::malloc(3 * nv * sizeof(double)));
        uint32_t *t = static_cast<uint32_t *>(std::malloc(3 * nf * sizeof(uint32_t)));
        if (!x || !t) {
            std::free(x);
            std::free(t);
            return sw__seterr(SW_ERR_NOMEM, "out of memory for a mesh of %zu faces", nf);
        }
        // compact indices over the valid (not removed) elements
        std::vector<uint32_t> idx(g.num_vertices(), UINT32_MAX);
        std::size_t k = 0;
        for (Mesh::Vertex_index v : g.vertices()) {
            const Point &p = g.point(v);
            x[3 * k] = p.x();
            x[3 * k + 1] = p.y();
            x[3 * k + 2] = p.z();
            idx[v.idx()] = static_cast<uint32_t>(k++);
        }
        std::size_t f = 0;
        for (Mesh::Face_index fi : g.faces()) {
            int c = 0;
            for (Mesh::Vertex_index v : CGAL::vertices_around_face(g.halfedge(fi), g)) {
                if (c == 3) break;
                t[3 * f + c++] = idx[v.idx()];
            }
            if (c != 3) {
                std::free(x);
                std::free(t);
                return sw__seterr(SW_ERR_INTERNAL, "mesh face %zu is not a triangle", f);
            }
            f++;
        }
        *xyz = x;
        *tri = t;
        *n_vert = k;
        *n_tri = f;
        return SW_OK;
    } catch (const std::exception &e) {
        return sw__seterr(SW_ERR_INTERNAL, "CGAL: %s", e.what());
    } catch (...) {
        return sw__seterr(SW_ERR_INTERNAL, "CGAL: unknown exception");
    }
}

extern "C" int sw__cgal_check(sw_mesh_checks *out, const double *xyz, size_t n_vert, const uint32_t *tri,
                              size_t n_tri)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw__cgal_check: out is NULL");
    std::memset(out, 0, sizeof *out);
    int st = index_check(xyz, n_vert, tri, n_tri, "mesh check");
    if (st) return st;
    try {
        std::vector<Point> pts;
        std::vector<Tri> polys;
        soup(xyz, n_vert, tri, n_tri, pts, polys);
        out->closed = soup_closed(polys);
        out->manifold = PMP::is_polygon_soup_a_polygon_mesh(polys);
        if (!out->manifold) return SW_OK; // the other checks need a halfedge mesh
        Mesh g;
        PMP::polygon_soup_to_polygon_mesh(pts, polys, g);
        out->closed = out->closed && CGAL::is_closed(g);
        int degenerate = 0;
        for (Mesh::Face_index f : g.faces())
            if (PMP::is_degenerate_triangle_face(f, g)) degenerate++;
        out->degenerate_faces = degenerate;
        out->self_intersecting = PMP::does_self_intersect(g);
        out->area_mm2 = PMP::area(g);
        // per component signed volume (tetrahedra from the origin): each
        // component must bound a positive volume, i.e. face outwards
        Mesh::Property_map<Mesh::Face_index, std::size_t> comp =
            g.add_property_map<Mesh::Face_index, std::size_t>("f:sw_comp", 0).first;
        std::size_t nc = PMP::connected_components(g, comp);
        std::vector<double> vol(nc, 0.0);
        for (Mesh::Face_index f : g.faces()) {
            Mesh::Halfedge_index h = g.halfedge(f);
            const Point &a = g.point(g.source(h)), &b = g.point(g.target(h)), &c = g.point(g.target(g.next(h)));
            vol[comp[f]] += (a.x() * (b.y() * c.z() - b.z() * c.y()) - a.y() * (b.x() * c.z() - b.z() * c.x()) +
                             a.z() * (b.x() * c.y() - b.y() * c.x())) /
                            6.0;
        }
        out->components = static_cast<int>(nc);
        double total = 0.0;
        int outward = nc > 0;
        for (double v : vol) {
            total += v;
            if (!(v > 0.0)) outward = 0;
        }
        out->outward = outward;
        out->volume_mm3 = total;
        out->ok = out->manifold && out->closed && !out->self_intersecting && out->degenerate_faces == 0 &&
                  out->outward && total > 0.0;
        return SW_OK;
    } catch (const std::bad_alloc &) {
        return sw__seterr(SW_ERR_NOMEM, "out of memory checking a mesh of %zu triangles", n_tri);
    } catch (const std::exception &e) {
        return sw__seterr(SW_ERR_INTERNAL, "mesh check: CGAL: %s", e.what());
    } catch (...) {
        return sw__seterr(SW_ERR_INTERNAL, "mesh check: CGAL: unknown exception");
    }
}

extern "C" int sw__cgal_overlap(int *out, const double *xyz_a, size_t nv_a, const uint32_t *tri_a, size_t nt_a,
                                const double *xyz_b, size_t nv_b, const uint32_t *tri_b, size_t nt_b)
{
    if (!out) return sw__seterr(SW_ERR_INVALID, "sw__cgal_overlap: out is NULL");
    *out = 0;
    int st = index_check(xyz_a, nv_a, tri_a, nt_a, "overlap test (first mesh)");
    if (!st) st = index_check(xyz_b, nv_b, tri_b, nt_b, "overlap test (second mesh)");
    if (st) return st;
    try {
        std::vector<Point> pa, pb;
        std::vector<Tri> qa, qb;
        soup(xyz_a, nv_a, tri_a, nt_a, pa, qa);
        soup(xyz_b, nv_b, tri_b, nt_b, pb, qb);
        if (!PMP::is_polygon_soup_a_polygon_mesh(qa) || !PMP::is_polygon_soup_a_polygon_mesh(qb))
            return sw__seterr(SW_ERR_INVALID, "overlap test: a mesh is not an oriented 2-manifold");
        Mesh a, b;
        PMP::polygon_soup_to_polygon_mesh(pa, qa, a);
        PMP::polygon_soup_to_polygon_mesh(pb, qb, b);
        if (!CGAL::is_closed(a) || !CGAL::is_closed(b))
            return sw__seterr(SW_ERR_INVALID, "overlap test: a mesh is not closed");
        *out = PMP::do_intersect(a, b, CGAL::parameters::do_overlap_test_of_bounded_sides(true),
                                 CGAL::parameters::do_overlap_test_of_bounded_sides(true))
                   ? 1
                   : 0;
        return SW_OK;
    } catch (const std::bad_alloc &) {
        return sw__seterr(SW_ERR_NOMEM, "out of memory in the overlap test");
    } catch (const std::exception &e) {
        return sw__seterr(SW_ERR_INTERNAL, "overlap test: CGAL: %s", e.what());
    } catch (...) {
        return sw__seterr(SW_ERR_INTERNAL, "overlap test: CGAL: unknown exception");
    }
}
