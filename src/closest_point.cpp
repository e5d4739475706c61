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

double quad_distance(Vec3d x, const Vec3d q[4]) {
    auto dist = [&](Vec3d a, Vec3d b, Vec3d c) { return norm(closest_on_triangle(x, a, b, c) - x); };
    const double d02 = std::min(dist(q[0], q[1], q[2]), dist(q[0], q[2], q[3]));
    const double d13 = std::min(dist(q[1], q[2], q[3]), dist(q[1], q[3], q[0]));
    return std::min(d02, d13);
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

double get(Vec3f v, int axis) { return axis == 0 ? v.x : (axis == 1 ? v.y : v.z); }

}  // namespace

void SurfaceProjector::build(const PolygonSoup& m) {
    tris_.clear();
    nodes_.clear();
    // The triangles' corners (faces fanned from their first corner), their centroids' box, then their
    // Morton codes; tris_ is written once, in code order (fresh memory costs page faults: amo's 180k
    // triangles took 0.17 s to index with a copy of the corners in double and its permutation, 0.12 s
    // with one copy, less in float).
    std::vector<uint32_t> corner;
    corner.reserve(3 * (m.num_corners() >= 2 * m.num_faces() ? m.num_corners() - 2 * m.num_faces() : 0));
    for (size_t f = 0; f < m.num_faces(); ++f) {
        const uint32_t* v = m.face(f);
        for (uint32_t k = 1; k + 1 < m.face_size(f); ++k) corner.insert(corner.end(), {v[0], v[k], v[k + 1]});
    }
    const size_t nt = corner.size() / 3;
    if (nt == 0) return;
    auto centroid = [&](size_t t) {
        const uint32_t* c = &corner[3 * t];
        return to_f((to_d(m.positions[c[0]]) + to_d(m.positions[c[1]]) + to_d(m.positions[c[2]])) * (1.0 / 3));
    };
    // Triangles in Morton order of their centroids: the tree then splits ranges in half, and every node's
    // triangles are contiguous in memory (a median split along the curve, no per-node partitioning).
    Vec3f lo{std::numeric_limits<float>::max(), std::numeric_limits<float>::max(), std::numeric_limits<float>::max()};
    Vec3f hi{-lo.x, -lo.y, -lo.z};
    for (size_t t = 0; t < nt; ++t) {
        const Vec3f c = centroid(t);
        lo = {std::min(lo.x, c.x), std::min(lo.y, c.y), std::min(lo.z, c.z)};
        hi = {std::max(hi.x, c.x), std::max(hi.y, c.y), std::max(hi.z, c.z)};
    }
    const MortonFrame frame = morton_frame(lo, hi);
    std::vector<std::pair<uint64_t, uint32_t>> key(nt);
    for (size_t t = 0; t < nt; ++t) key[t] = {morton_code(frame, centroid(t)), uint32_t(t)};
    std::sort(key.begin(), key.end());
    tris_.resize(nt);
    std::vector<uint64_t> codes(nt);
    for (size_t i = 0; i < nt; ++i) {
        const uint32_t* c = &corner[3 * key[i].second];
        tris_[i] = {m.positions[c[0]], m.positions[c[1]], m.positions[c[2]]};
        codes[i] = key[i].first;
    }
    nodes_.reserve(2 * nt / 4 + 2);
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
    // Boxes bottom up (children come after their parent): a leaf's from its triangles, an inner node's
    // from its two children (the same boxes as from all its triangles, in one pass over them).
    for (size_t i = nodes_.size(); i-- > 0;) {
        Node& n = nodes_[i];
        for (int k = 0; k < 3; ++k) n.lo[k] = std::numeric_limits<double>::max(), n.hi[k] = -std::numeric_limits<double>::max();
        if (n.count > 0) {
            for (uint32_t t = n.first; t < n.first + n.count; ++t)
                for (Vec3f p : {tris_[t].a, tris_[t].b, tris_[t].c})
                    for (int k = 0; k < 3; ++k) n.lo[k] = std::min(n.lo[k], get(p, k)), n.hi[k] = std::max(n.hi[k], get(p, k));
            continue;
        }
        for (const Node* c : {&nodes_[n.first], &nodes_[n.first + 1]})
            for (int k = 0; k < 3; ++k) n.lo[k] = std::min(n.lo[k], c->lo[k]), n.hi[k] = std::max(n.hi[k], c->hi[k]);
    }
}

Vec3d SurfaceProjector::closest(Vec3d p, Vec3d* normal, uint32_t* hint) const {
    if (tris_.empty()) return p;
    double best = std::numeric_limits<double>::infinity();
    Vec3d best_p = p;
    uint32_t best_t = 0;
    if (hint && *hint < tris_.size()) {
        best_t = *hint;
        const Tri& t = tris_[best_t];
        best_p = closest_on_triangle(p, to_d(t.a), to_d(t.b), to_d(t.c));
        best = dot(best_p - p, best_p - p);
    }
    uint32_t stack[64];
    int sp = 0;
    stack[sp++] = 0;
    while (sp > 0) {
        const Node& n = nodes_[stack[--sp]];
        if (box_dist2(n.lo, n.hi, p) >= best) continue;
        if (n.count > 0) {
            for (uint32_t t = n.first; t < n.first + n.count; ++t) {
                const Vec3d q = closest_on_triangle(p, to_d(tris_[t].a), to_d(tris_[t].b), to_d(tris_[t].c));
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
        *normal = normalized(cross(to_d(t.b) - to_d(t.a), to_d(t.c) - to_d(t.a)));
    }
    if (hint) *hint = best_t;
    return best_p;
}

size_t SurfaceProjector::bytes() const { return tris_.size() * sizeof(Tri) + nodes_.size() * sizeof(Node); }

}  // namespace qlod
