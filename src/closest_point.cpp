// SPDX-License-Identifier: MIT
// SurfaceProjector (closest_point.h): a BVH over the triangles in Morton order, ranges split in half, and
// Ericson's closest point on a triangle.
#include "closest_point.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <utility>

#include "morton_order.h"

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
    // Triangles in Morton order of their centroids: the tree then splits ranges in half, and every node's
    // triangles are contiguous in memory (a median split along the curve, no per-node partitioning).
    Vec3f lo{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(), std::numeric_limits<float>::max()};
    Vec3f hi{-lo.x, -lo.y, -lo.z};
    std::vector<std::pair<uint64_t, uint32_t>> key(tris_.size());
    std::vector<Vec3f> centroid(tris_.size());
    for (size_t t = 0; t < tris_.size(); ++t) {
        centroid[t] = to_f((tris_[t].a + tris_[t].b + tris_[t].c) * (1.0 / 3));
        lo = {std::min(lo.x, centroid[t].x), std::min(lo.y, centroid[t].y), std::min(lo.z, centroid[t].z)};
        hi = {std::max(hi.x, centroid[t].x), std::max(hi.y, centroid[t].y), std::max(hi.z, centroid[t].z)};
    }
    const MortonFrame frame = morton_frame(lo, hi);
    for (size_t t = 0; t < tris_.size(); ++t) key[t] = {morton_code(frame, centroid[t]), uint32_t(t)};
    std::sort(key.begin(), key.end());
    std::vector<Tri> sorted(tris_.size());
    for (size_t i = 0; i < key.size(); ++i) sorted[i] = tris_[key[i].second];
    tris_.swap(sorted);
    nodes_.reserve(2 * tris_.size() / 4 + 2);
    std::vector<uint64_t> codes(key.size());
    for (size_t i = 0; i < key.size(); ++i) codes[i] = key[i].first;
    nodes_.push_back({});
    build_nodes(codes);
}

// Builds the tree below the root (slot 0) with an explicit stack; children are pushed as a pair so
// they sit at first and first + 1; a node's range of Morton-ordered triangles is split where the highest
// bit in which its first and last codes differ turns to 1 (the Z-order cell boundary: compact children),
// or in half when the codes are equal or the split would leave one side empty.
void SurfaceProjector::build_nodes(const std::vector<uint64_t>& codes) {
    struct Job {
        uint32_t node, begin, end;
    };
    std::vector<Job> stack{{0, 0, uint32_t(tris_.size())}};
    while (!stack.empty()) {
        const Job j = stack.back();
        stack.pop_back();
        Node& n = nodes_[j.node];
        for (int i = 0; i < 3; ++i) n.lo[i] = std::numeric_limits<double>::max(), n.hi[i] = -std::numeric_limits<double>::max();
        for (uint32_t t = j.begin; t < j.end; ++t)
            for (Vec3d p : {tris_[t].a, tris_[t].b, tris_[t].c})
                for (int k = 0; k < 3; ++k) n.lo[k] = std::min(n.lo[k], get(p, k)), n.hi[k] = std::max(n.hi[k], get(p, k));
        if (j.end - j.begin <= 4) {
            n.first = j.begin;
            n.count = j.end - j.begin;
            continue;
        }
        uint32_t mid = j.begin + (j.end - j.begin) / 2;
        const uint64_t diff = codes[j.begin] ^ codes[j.end - 1];
        if (diff != 0) {
            uint64_t bit = uint64_t(1) << 63;
            while (!(diff & bit)) bit >>= 1;
            // first index whose code has the bit set (codes are sorted and share the bits above it)
            const uint32_t at = uint32_t(std::partition_point(codes.begin() + j.begin, codes.begin() + j.end,
                                                              [&](uint64_t c) { return !(c & bit); }) -
                                         codes.begin());
            if (at > j.begin && at < j.end) mid = at;
        }
        const uint32_t child = uint32_t(nodes_.size());
        nodes_[j.node].first = child;
        nodes_[j.node].count = 0;
        nodes_.push_back({});
        nodes_.push_back({});
        stack.push_back({child, j.begin, mid});
        stack.push_back({child + 1, mid, j.end});
    }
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
