// SPDX-License-Identifier: MIT
// SurfaceProjector: closest point on a polygon soup's surface, for reprojection after smoothing and
// remeshing (smooth.h, remesh.h). References: Ericson 2005, "Real-Time Collision Detection", 5.1.5
// (closest point on a triangle); a median-split BVH (Wald 2007).
//
// Method: faces fanned into triangles (quads into two, larger polygons from their first corner), a
// binary BVH split at the median centroid of the widest axis down to leaves of 4, and a nearest-first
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

class SurfaceProjector {
public:
    // Builds the hierarchy over the faces of `mesh` (copies the triangles; `mesh` may go away).
    void build(const PolygonSoup& mesh);
    bool empty() const { return tris_.empty(); }

    // The point of the surface nearest to p (p itself when there is no surface); `normal` (optional)
    // receives the unit normal of the triangle it lies on.
    Vec3d closest(Vec3d p, Vec3d* normal = nullptr) const;

    // Working memory: 72 B per triangle and about 64 B per leaf.
    size_t bytes() const;

private:
    struct Tri {
        Vec3d a, b, c;
    };
    struct Node {
        double lo[3], hi[3];
        uint32_t first, count;  // leaf: triangles [first, first + count); inner: count == 0, children first, first + 1
    };
    void build_nodes(std::vector<Vec3d>& centroid);
    std::vector<Tri> tris_;
    std::vector<Node> nodes_;
};

}  // namespace qlod
