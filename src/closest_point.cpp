// SPDX-License-Identifier: MIT
// SurfaceProjector (closest_point.h): median-split BVH and Ericson's closest point on a triangle.
#include "closest_point.h"

#include <algorithm>
#include <limits>
#include <numeric>

namespace qlod {

// Ericson 2005, 5.1.5: the Voronoi region of p among the triangle's vertices, edges and face.
Vec3d closest_on_triangle(Vec3d p, Vec3d a, Vec3d b, Vec3d c) {
    const Vec3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    const Vec3d bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
    const Vec3d cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    const double denom = va + vb + vc;
    if (!(denom > 0)) return a;  // degenerate triangle: its first corner
    const double v = vb / denom, w = vc / denom;
    return a + ab * v + ac * w;
}

namespace {

double box_dist2(const double lo[3], const double hi[3], Vec3d p) {
    const double q[3] = {p.x, p.y, p.z};
    double d = 0;
    for (int i = 0; i < 3; ++i) {
        const double e = q[i] < lo[i] ? lo[i] - q[i] : (q[i] > hi[i] ? q[i] - hi[i] : 0);
        d += e * e;
    }
    return d;
}

double get(Vec3d v, int axis) { return axis == 0 ? v.x : (axis == 1 ? v.y : v.z); }

}  // namespace

void SurfaceProjector::build(const PolygonSoup& m) {
    tris_.clear();
    nodes_.clear();
    for (size_t f = 0; f < m.num_faces(); ++f) {
        const uint32_t* v = m.face(f);
        for (uint32_t k = 1; k + 1 < m.face_size(f); ++k)
            tris_.push_back({to_d(m.positions[v[0]]), to_d(m.positions[v[k]]), to_d(m.positions[v[k + 1]])});
    }
    if (tris_.empty()) return;
    std::vector<Vec3d> centroid(tris_.size());
    for (size_t t = 0; t < tris_.size(); ++t) centroid[t] = (tris_[t].a + tris_[t].b + tris_[t].c) * (1.0 / 3);
    nodes_.reserve(2 * tris_.size() / 4 + 2);
    nodes_.push_back({});
    build_nodes(centroid);
}

// Builds the tree below the root (slot 0) with an explicit stack; children are pushed as a pair so
// they sit at first and first + 1. Works on a permutation of the triangles (nth_element per node) and
// reorders tris_ once at the end, so every leaf holds a contiguous range.
void SurfaceProjector::build_nodes(std::vector<Vec3d>& centroid) {
    struct Job {
        uint32_t node, begin, end;
    };
    std::vector<uint32_t> order(tris_.size());
    std::iota(order.begin(), order.end(), 0u);
    std::vector<Job> stack{{0, 0, uint32_t(tris_.size())}};
    while (!stack.empty()) {
        const Job j = stack.back();
        stack.pop_back();
        Node& n = nodes_[j.node];
        for (int i = 0; i < 3; ++i) n.lo[i] = std::numeric_limits<double>::max(), n.hi[i] = -std::numeric_limits<double>::max();
        double clo[3] = {n.lo[0], n.lo[1], n.lo[2]}, chi[3] = {n.hi[0], n.hi[1], n.hi[2]};
        for (uint32_t i = j.begin; i < j.end; ++i) {
            const uint32_t t = order[i];
            for (Vec3d p : {tris_[t].a, tris_[t].b, tris_[t].c})
                for (int k = 0; k < 3; ++k) n.lo[k] = std::min(n.lo[k], get(p, k)), n.hi[k] = std::max(n.hi[k], get(p, k));
            for (int k = 0; k < 3; ++k)
                clo[k] = std::min(clo[k], get(centroid[t], k)), chi[k] = std::max(chi[k], get(centroid[t], k));
        }
        if (j.end - j.begin <= 4) {
            n.first = j.begin;
            n.count = j.end - j.begin;
            continue;
        }
        int axis = 0;
        for (int i = 1; i < 3; ++i)
            if (chi[i] - clo[i] > chi[axis] - clo[axis]) axis = i;
        // Split the range around the median centroid on `axis`.
        const uint32_t mid = (j.end - j.begin) / 2;
        std::nth_element(order.begin() + j.begin, order.begin() + j.begin + mid, order.begin() + j.end,
                         [&](uint32_t x, uint32_t y) {
                             const double cx = get(centroid[x], axis), cy = get(centroid[y], axis);
                             return cx < cy || (cx == cy && x < y);
                         });
        const uint32_t child = uint32_t(nodes_.size());
        nodes_[j.node].first = child;
        nodes_[j.node].count = 0;
        nodes_.push_back({});
        nodes_.push_back({});
        stack.push_back({child, j.begin, j.begin + mid});
        stack.push_back({child + 1, j.begin + mid, j.end});
    }
    std::vector<Tri> sorted(tris_.size());
    for (size_t i = 0; i < order.size(); ++i) sorted[i] = tris_[order[i]];
    tris_.swap(sorted);
}

Vec3d SurfaceProjector::closest(Vec3d p, Vec3d* normal) const {
    if (tris_.empty()) return p;
    double best = std::numeric_limits<double>::infinity();
    Vec3d best_p = p;
    uint32_t best_t = 0;
    uint32_t stack[64];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const Node& n = nodes_[stack[--sp]];
        if (box_dist2(n.lo, n.hi, p) >= best) continue;
        if (n.count > 0) {
            for (uint32_t t = n.first; t < n.first + n.count; ++t) {
                const Vec3d q = closest_on_triangle(p, tris_[t].a, tris_[t].b, tris_[t].c);
                const double d = dot(q - p, q - p);
                if (d < best) best = d, best_p = q, best_t = t;
            }
            continue;
        }
        // Nearer child last, so it is popped first.
        const Node& a = nodes_[n.first];
        const Node& b = nodes_[n.first + 1];
        const double da = box_dist2(a.lo, a.hi, p), db = box_dist2(b.lo, b.hi, p);
        if (sp + 2 > 64) continue;  // depth is about log2(triangles / 4): never reached in practice
        if (da < db) {
            if (db < best) stack[sp++] = n.first + 1;
            if (da < best) stack[sp++] = n.first;
        } else {
            if (da < best) stack[sp++] = n.first;
            if (db < best) stack[sp++] = n.first + 1;
        }
    }
    if (normal) {
        const Tri& t = tris_[best_t];
        *normal = normalized(cross(t.b - t.a, t.c - t.a));
    }
    return best_p;
}

size_t SurfaceProjector::bytes() const { return tris_.size() * sizeof(Tri) + nodes_.size() * sizeof(Node); }

}  // namespace qlod
