// SPDX-License-Identifier: MIT
// SurfaceProjector: closest point on a polygon soup's surface, for reprojection after smoothing and
// remeshing (smooth.h, remesh.h). References: Ericson 2005, "Real-Time Collision Detection", 5.1.5
// (closest point on a triangle); a BVH over Morton-ordered primitives (Lauterbach et al. 2009, LBVH).
//
// Method: faces fanned into triangles (quads into two, larger polygons from their first corner), a
// binary BVH over the triangles sorted by the Morton code of their centroids, each range split at the
// highest bit in which its codes differ, down to leaves of 4 (one sort, no per-node partitioning; measured on amo's 180k triangles it builds
// several times faster than a median split of the widest axis), and a nearest-first
// walk that skips every box farther than the best distance found. Read-only after build(): queries may
// run from several threads.
#pragma once

#include <cstdint>
#include <vector>

#include "soup.h"
#include "vec.h"

namespace qlod {

// The point of triangle (a, b, c) nearest to p (Ericson 2005, 5.1.5); a degenerate triangle gives a.
Vec3d closest_on_triangle(Vec3d p, Vec3d a, Vec3d b, Vec3d c);
// Distance from x to the quad (q0, q1, q2, q3): the nearer of its two triangulations' surfaces.
double quad_distance(Vec3d x, const Vec3d q[4]);

class SurfaceProjector {
public:
    // Builds the hierarchy over the faces of `mesh` (copies the triangles; `mesh` may go away).
    void build(const PolygonSoup& mesh);
    bool empty() const { return tris_.empty(); }

    // The point of the surface nearest to p (p itself when there is no surface); `normal` (optional)
    // receives the unit normal of the triangle it lies on. `hint` (optional, in and out): a triangle
    // to measure first, e.g. the one the previous query of a nearby point returned (~0u: none); the
    // walk then skips every box farther than it from the start. Receives the triangle found. The distance
    // is the same with or without it, and so is the point but where two triangles tie (a shared edge).
    Vec3d closest(Vec3d p, Vec3d* normal = nullptr, uint32_t* hint = nullptr) const;

    // Working memory: 36 B per triangle and about 64 B per leaf.
    size_t bytes() const;

private:
    struct Tri {
        Vec3f a, b, c;  // the soup's float corners (exact in double: the same closest points)
    };
    struct Node {
        double lo[3], hi[3];
        uint32_t first, count;  // leaf: triangles [first, first + count); inner: count == 0, children first, first + 1
    };
    void build_nodes(const std::vector<uint64_t>& codes);
    std::vector<Tri> tris_;
    std::vector<Node> nodes_;
};

}  // namespace qlod
