// SPDX-License-Identifier: MIT
// Quadric error metric for quad meshes (Garland and Heckbert 1997; Daniels et al. 2008, Sec. 2:
// "subdividing each quadrilateral into four triangular elements and connecting the centroid to each
// corner, we accumulate planar equations for the original vertices").
//
// Method: positions are first mapped into a local frame (centre of the bounding box at the origin,
// bounding-box diagonal 1), so the float quadrics of QuadStore::v_quadric keep ~7 significant digits
// of a unit-size problem whatever the model's units, and each is stored about its own vertex's position
// (store.h Quadric: about the origin their evaluation cancelled to a noise of ~1e-4 of the diagonal;
// summed and solved in double about the origin, written back about the merged vertex). Each live quad is
// cut into four triangles (v_k, v_k+1, centroid); each triangle's plane, weighted by its area, is added to
// its two mesh corners. Open boundary edges add a plane through the edge, perpendicular to the quad, weighted by
// boundary_weight * edge length^2, so boundaries do not shrink. Interior edges add a crease plane (through
// the edge and the difference n1 - n2 of its quads' unit normals), weighted by crease_weight * (1 - cos
// theta) / 2 * edge length^2 with theta the angle between the normals: nothing on a flat part, theta^2/4
// on a smooth one, a boundary plane on a thin sheet's rim (theta 180 degrees, where the two sides give
// the same plane and nothing else stops the rim from sliding inwards; issue 3, blub's fin). Because
// every plane normal is a unit vector, trace(A) of a quadric is its total weight: Q(p) / trace(A) is the
// area-weighted mean squared distance to the planes, in units of the diagonal squared, with no extra
// column.
// A merge of a vertex group is placed at the quadric's minimiser, found relative to the group's centroid
// with a small Tikhonov term (A + eps I, eps = regularization * trace A; solved by Cramer's rule): where A
// is rank-deficient (a plane, a crease) this picks the optimum closest to the centroid, like the
// truncated SVD of Lindstrom (2000), without an eigen-decomposition. If the result leaves the group's
// neighbourhood the best of the centroid and the group's own vertices is used instead.
#pragma once

#include <cstdint>

#include "store.h"
#include "vec.h"

namespace qlod {

// Local frame of the quadrics: local = (world - centre) * inv_scale; inv_scale = 1 / bbox diagonal.
struct QuadricFrame {
    Vec3d centre{0, 0, 0};
    double scale = 1;      // the bounding-box diagonal of the live vertices (world units)
    double inv_scale = 1;
    Vec3d to_local(Vec3f p) const { return (to_d(p) - centre) * inv_scale; }
    Vec3f to_world(Vec3d q) const { return to_f(q * scale + centre); }
};

// Bounding box of the live vertices; a degenerate box (one point) gets scale 1.
QuadricFrame compute_quadric_frame(const QuadStore& store);

// Double-precision quadric used while summing and solving: Q(p) = p^T A p + 2 b^T p + c.
struct QuadricD {
    double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;
    double b0 = 0, b1 = 0, b2 = 0;
    double c = 0;
};

// A stored quadric (about `anchor`, local frame: its vertex's position) about the origin of the local
// frame, and back: see Quadric (store.h).
// (to_double and add are inline: every merge evaluation sums a group's quadrics through them.)
// A o for the quadric's symmetric A: the shift of b between two anchors.
inline Vec3d quadric_times(const QuadricD& q, Vec3d o) {
    return {q.a00 * o.x + q.a01 * o.y + q.a02 * o.z, q.a01 * o.x + q.a11 * o.y + q.a12 * o.z,
            q.a02 * o.x + q.a12 * o.y + q.a22 * o.z};
}
inline QuadricD to_double(const Quadric& q, Vec3d o) {
    // About the origin: b = b' - A o, c = c' - 2 b'.o + o^T A o (in double: the cancellation is harmless).
    QuadricD d{q.a00, q.a01, q.a02, q.a11, q.a12, q.a22, q.b0, q.b1, q.b2, q.c};
    const Vec3d ao = quadric_times(d, o);
    d.c = d.c - 2 * (d.b0 * o.x + d.b1 * o.y + d.b2 * o.z) + (o.x * ao.x + o.y * ao.y + o.z * ao.z);
    d.b0 -= ao.x;
    d.b1 -= ao.y;
    d.b2 -= ao.z;
    return d;
}
Quadric to_float(const QuadricD& q, Vec3d anchor);
// Vertex v's quadric about the local frame's origin, and a quadric written as v's about its position now
// (call it after moving v, with the quadric read before the move).
QuadricD vertex_quadric(const QuadStore& s, const QuadricFrame& frame, uint32_t v);
void set_vertex_quadric(QuadStore& s, const QuadricFrame& frame, uint32_t v, const QuadricD& q);
inline void add(QuadricD& s, const QuadricD& q) {
    s.a00 += q.a00; s.a01 += q.a01; s.a02 += q.a02; s.a11 += q.a11; s.a12 += q.a12; s.a22 += q.a22;
    s.b0 += q.b0; s.b1 += q.b1; s.b2 += q.b2; s.c += q.c;
}
// weight * (n.p + d)^2 with n a unit normal.
QuadricD plane_quadric(Vec3d n, double d, double weight);
double evaluate(const QuadricD& q, Vec3d p);
double weight(const QuadricD& q);  // trace(A): the summed plane weights

struct QuadricSettings {
    double boundary_weight = 1.0;   // boundary planes: this * edge length^2 (local units)
    // Crease planes: this * (1 - cos theta) / 2 * edge length^2 (see above), on edges whose (1 - cos theta)
    // / 2 exceeds crease_min and that are not feature edges. On (session 7) once the UV blend kept seams
    // whose vertex loses its only quad on one side (ops.cpp): measured with qlod_bench_qms --quality
    // --samples 100000, the twelve levels' Hausdorff ratio against meshopt: 0 (off) geometric mean 1.87,
    // worst 5.36 (horse 1/64 stuck at 70 quads for 37), three levels above 3; 1 (the default) 1.82, worst
    // 2.87, none above 3 (horse 1/64 reaches 51); 0.5 and 2 put one or two levels above 3 again (3.1 to
    // 4.4): the level figures hang on a few collapses. The feature models stop elsewhere with it (gear
    // 656 for 621 at 1/16, fandisk 138, rocker-arm 1637; 632, 138, 1634 with the valence cap 6 as well:
    // tests/test_features.cpp).
    double crease_weight = 1.0;
    double crease_min = 1e-6;
    double regularization = 1e-3;   // pull towards the centroid, relative to trace(A)
    double max_offset = 2.0;        // a minimiser farther than this * group radius from the centroid is refused
};

// Fills store.v_quadric (resized to num_vertices) from the live quads, in the local frame.
void compute_vertex_quadrics(QuadStore& store, const QuadricFrame& frame, const QuadricSettings& settings = {});
// The crease plane of interior half-edge h as compute_vertex_quadrics adds it to both ends (see above);
// false when there is none (boundary or feature edge, dead face, crease planes off, below crease_min).
bool crease_plane(const QuadStore& store, const QuadricFrame& frame, const QuadricSettings& settings, uint32_t h,
                  QuadricD& out);
// crease_plane()'s two steps, for callers that keep the faces' normals (global_polychord.cpp): the unit
// normal of quad f in the local frame (its diagonals' cross product), and the crease plane of an interior
// edge from its two faces' unit normals and its ends pa -> pb (local frame; false below crease_min).
// crease_plane() is exactly face_unit_normal() on both faces, then crease_plane_of().
Vec3d face_unit_normal(const QuadStore& store, const QuadricFrame& frame, uint32_t f);
// Whether interior half-edge h can have a crease plane at all: crease planes on, an interior edge of a live
// quad, not a feature edge (kept by the feature rules). crease_plane() checks it first.
bool crease_edge(const QuadStore& store, const QuadricSettings& settings, uint32_t h);
bool crease_plane_of(const QuadricSettings& settings, Vec3d n1, Vec3d n2, Vec3d pa, Vec3d pb, QuadricD& out);

// Where a merged group goes and what it costs.
struct MergeResult {
    Vec3f position;       // world coordinates
    double error = 0;     // Q(p) of the summed quadric, local units (area * diagonal^2)
    double mean_sq = 0;   // error / weight: mean squared distance, in diagonal^2 units
    bool fallback = false; // the minimiser was refused; position is the best of centroid and vertices
};

enum class Placement : uint8_t {
    quadric,   // quadric minimiser (with the fallback above)
    midpoint,  // centroid of the group (for comparison)
};

// Merges the quadrics of verts[0..n) and places the merged vertex. Reads store.v_quadric.
MergeResult evaluate_merge(const QuadStore& store, const QuadricFrame& frame, const uint32_t* verts, uint32_t n,
                           Placement placement = Placement::quadric, const QuadricSettings& settings = {});

// The minimiser alone, for a summed quadric, a centroid and group radius (local units).
// Returns false when the minimiser is refused (then out = centroid).
bool minimize(const QuadricD& q, Vec3d centroid, double radius, const QuadricSettings& settings, Vec3d& out);

}  // namespace qlod
