// SPDX-License-Identifier: MIT
// hausdorff(): symmetric sampled Hausdorff distance (hausdorff.h).
// References: Cignoni, Rocchini, Scopigno 1998, "Metro: measuring error on simplified surfaces"
// (sampling one surface, nearest point on the other); Ericson 2005, "Real-Time Collision Detection",
// 5.1.5 (closest point on a triangle); Wald 2007 / Pharr et al., PBRT 4.3 (median-split BVH).
//
// Method: 1. triangulate both soups (fans) into flat triangle arrays. 2. Build a binary BVH per mesh:
// split the centroids at the median of the widest axis (nth_element) down to leaves of 4; each node
// holds both children's bounds in one cache line. The node count of every subtree is a function of
// its size, so both halves of the top levels build in parallel into their final slots and the layout
// does not depend on the thread count. 3. Samples:
// every referenced vertex plus face_samples points spread over the triangles by area (systematic:
// triangle t gets round(N C_t+1 / A) - round(N C_t / A), C the area prefix), placed inside a triangle
// by the R2 low-discrepancy sequence. 4. Each sample's exact distance to the other mesh by a
// nearest-first BVH walk, seeded with the previous sample's triangle; TBB deterministic reductions
// give max and mean. HausdorffReference keeps the first mesh's triangles and BVH (steps 1 and 2) for many
// comparisons: a chain's input against each of its levels.
#include "hausdorff.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/parallel_reduce.h>

#include "vec.h"

namespace qlod {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr uint32_t kLeafSize = 4;

struct Tri {
    Vec3f p[3];
};

std::vector<Tri> triangulate(const PolygonSoup& m, HausdorffSettings::QuadCut cut) {
    std::vector<uint64_t> first(m.num_faces() + 1, 0);
    for (size_t f = 0; f < m.num_faces(); ++f) first[f + 1] = first[f] + (m.face_size(f) >= 3 ? m.face_size(f) - 2 : 0);
    std::vector<Tri> tris(first.back());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, m.num_faces(), 4096), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t f = r.begin(); f < r.end(); ++f) {
            const uint32_t* v = m.face(f);
            if (cut == HausdorffSettings::QuadCut::shorter_diagonal && m.face_size(f) == 4 && splits_along_13(m, f)) {
                tris[first[f]] = {{m.positions[v[1]], m.positions[v[2]], m.positions[v[3]]}};
                tris[first[f] + 1] = {{m.positions[v[1]], m.positions[v[3]], m.positions[v[0]]}};
                continue;
            }
            for (uint64_t t = first[f], k = 1; t < first[f + 1]; ++t, ++k)
                tris[t] = {{m.positions[v[0]], m.positions[v[k]], m.positions[v[k + 1]]}};
        }
    });
    return tris;
}

// Axis-aligned bounds, in float like the positions.
struct Box {
    float lo[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(), std::numeric_limits<float>::max()};
    float hi[3] = {-std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(), -std::numeric_limits<float>::max()};
    void add(const float q[3]) {
        for (int k = 0; k < 3; ++k) { lo[k] = std::min(lo[k], q[k]); hi[k] = std::max(hi[k], q[k]); }
    }
    int widest_axis() const {
        int axis = 0;
        for (int k = 1; k < 3; ++k)
            if (hi[k] - lo[k] > hi[axis] - lo[axis]) axis = k;
        return axis;
    }
};

// Inner node: the bounds of both children in one cache line (one load tests both). Child s is an inner
// node (count[s] == 0, index first[s]) or a leaf over tris[first[s], first[s] + count[s]).
struct alignas(64) Node {
    float lo[2][3], hi[2][3];
    uint32_t first[2], count[2];
};

struct Bvh {
    std::vector<Tri> tris;   // reordered so that every leaf is a contiguous range
    std::vector<Node> nodes; // empty when there are at most kLeafSize triangles (then: test them all)
};

// Inner nodes of a subtree over n triangles (median split, leaves of at most kLeafSize); memoised,
// since the sizes met at one depth take at most two values.
uint64_t inner_nodes(uint64_t n, std::map<uint64_t, uint64_t>& memo) {
    if (n <= kLeafSize) return 0;
    auto it = memo.find(n);
    if (it != memo.end()) return it->second;
    const uint64_t c = 1 + inner_nodes(n / 2, memo) + inner_nodes(n - n / 2, memo);
    memo.emplace(n, c);
    return c;
}

struct Item {
    float c[3];  // centroid
    uint32_t tri;
};

struct BvhBuilder {
    std::vector<Item>& items;
    std::vector<Node>& nodes;
    const std::vector<Tri>& tris;

    // Splits items [begin, end) (more than kLeafSize, centroid bounds cbox) into inner node `node`;
    // its inner children take node + 1 and node + 1 + inner_nodes(left size).
    void build(uint32_t node, uint32_t begin, uint32_t end, const Box& cbox) {
        const int axis = cbox.widest_axis();
        const uint32_t mid = begin + (end - begin) / 2;
        std::nth_element(items.begin() + begin, items.begin() + mid, items.begin() + end,
                         [axis](const Item& a, const Item& b) {
                             return a.c[axis] < b.c[axis] || (a.c[axis] == b.c[axis] && a.tri < b.tri);
                         });
        const uint32_t range[2][2] = {{begin, mid}, {mid, end}};
        Box cb[2];
        Node& nd = nodes[node];
        std::map<uint64_t, uint64_t> memo;
        for (int s = 0; s < 2; ++s) {
            Box tb;
            for (uint32_t i = range[s][0]; i < range[s][1]; ++i) {
                for (const Vec3f& p : tris[items[i].tri].p) {
                    const float q[3] = {p.x, p.y, p.z};
                    tb.add(q);
                }
                cb[s].add(items[i].c);
            }
            for (int k = 0; k < 3; ++k) { nd.lo[s][k] = tb.lo[k]; nd.hi[s][k] = tb.hi[k]; }
            const uint32_t n = range[s][1] - range[s][0];
            const bool leaf = n <= kLeafSize;
            nd.count[s] = leaf ? n : 0;
            nd.first[s] = leaf ? range[s][0] : s == 0 ? node + 1 : node + 1 + uint32_t(inner_nodes(mid - begin, memo));
        }
        auto child = [&](int s) {
            if (nd.count[s] == 0) build(nd.first[s], range[s][0], range[s][1], cb[s]);
        };
        if (end - begin > 65536) tbb::parallel_invoke([&] { child(0); }, [&] { child(1); });
        else { child(0); child(1); }
    }
};

// Builds the BVH over `tris`, which it takes over and reorders in place into bvh.tris.
Bvh build_bvh(std::vector<Tri> tris) {
    Bvh bvh;
    std::vector<Item> items(tris.size());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, tris.size(), 8192), [&](const tbb::blocked_range<size_t>& r) {
        for (size_t i = r.begin(); i < r.end(); ++i) {
            const Tri& t = tris[i];
            items[i] = {{(t.p[0].x + t.p[1].x + t.p[2].x) / 3, (t.p[0].y + t.p[1].y + t.p[2].y) / 3,
                         (t.p[0].z + t.p[1].z + t.p[2].z) / 3}, uint32_t(i)};
        }
    });
    if (tris.size() > kLeafSize) {
        std::map<uint64_t, uint64_t> memo;
        bvh.nodes.resize(inner_nodes(tris.size(), memo));
        Box cbox;
        for (const Item& it : items) cbox.add(it.c);
        BvhBuilder{items, bvh.nodes, tris}.build(0, 0, uint32_t(tris.size()), cbox);
    }
    // Permute in place, cycle by cycle: slot i takes tris[items[i].tri]; a finished slot is marked
    // by kInvalid in items, so no second triangle array is needed.
    for (uint32_t i = 0; i < tris.size(); ++i) {
        if (items[i].tri == kInvalid) continue;
        const Tri first = tris[i];
        uint32_t j = i;
        while (items[j].tri != i) {
            const uint32_t src = items[j].tri;
            tris[j] = tris[src];
            items[j].tri = kInvalid;
            j = src;
        }
        tris[j] = first;
        items[j].tri = kInvalid;
    }
    bvh.tris = std::move(tris);
    return bvh;
}

// Squared distance from p to the closest point of triangle (a, b, c) (Ericson 5.1.5, by Voronoi regions).
double point_triangle_d2(Vec3d p, Vec3d a, Vec3d b, Vec3d c) {
    const Vec3d ab = b - a, ac = c - a, ap = p - a;
    const Vec3d nrm = cross(ab, ac);
    if (dot(nrm, nrm) == 0) {  // zero area (also any zero-length side): the nearest of its three sides
        auto seg = [&](Vec3d s, Vec3d t) {
            const Vec3d st = t - s;
            const double l = dot(st, st);
            const double u = l > 0 ? std::max(0.0, std::min(1.0, dot(p - s, st) / l)) : 0;
            const Vec3d q = s + st * u - p;
            return dot(q, q);
        };
        return std::min(seg(a, b), std::min(seg(b, c), seg(c, a)));
    }
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return dot(ap, ap);
    const Vec3d bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return dot(bp, bp);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const Vec3d q = a + ab * (d1 / (d1 - d3)) - p;
        return dot(q, q);
    }
    const Vec3d cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return dot(cp, cp);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const Vec3d q = a + ac * (d2 / (d2 - d6)) - p;
        return dot(q, q);
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const Vec3d q = b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))) - p;
        return dot(q, q);
    }
    const double sum = va + vb + vc;  // > 0 up to rounding: the area is not zero
    const double v = sum != 0 ? vb / sum : 0, w = sum != 0 ? vc / sum : 0;
    const Vec3d q = a + ab * v + ac * w - p;
    return dot(q, q);
}

double tri_d2(const Tri& t, Vec3d p) { return point_triangle_d2(p, to_d(t.p[0]), to_d(t.p[1]), to_d(t.p[2])); }

// Squared distance from p to child s's box (0 inside); branch-free.
double box_d2(const Node& n, int s, const double q[3]) {
    double d2 = 0;
    for (int k = 0; k < 3; ++k) {
        const double d = std::max(std::max(double(n.lo[s][k]) - q[k], q[k] - double(n.hi[s][k])), 0.0);
        d2 += d * d;
    }
    return d2;
}

// Squared distance from p to the nearest triangle. `hint` is a triangle to start from (kInvalid: none)
// whose distance bounds the search; it becomes the nearest triangle.
double nearest_d2(const Bvh& bvh, Vec3d p, uint32_t& hint) {
    if (bvh.tris.empty()) return kInf;
    double best = hint != kInvalid ? tri_d2(bvh.tris[hint], p) : kInf;
    auto leaf = [&](uint32_t first, uint32_t count) {
        for (uint32_t t = first; t < first + count; ++t) {
            const double d2 = tri_d2(bvh.tris[t], p);
            if (d2 < best) { best = d2; hint = t; }
        }
    };
    if (bvh.nodes.empty()) {
        leaf(0, uint32_t(bvh.tris.size()));
        return best;
    }
    const double q[3] = {p.x, p.y, p.z};
    struct Entry {
        uint32_t node;
        double d2;
    };
    Entry stack[64];
    int top = 0;
    stack[top++] = {0, 0.0};
    while (top > 0) {
        const Entry e = stack[--top];
        if (e.d2 >= best) continue;
        const Node& n = bvh.nodes[e.node];
        const double d[2] = {box_d2(n, 0, q), box_d2(n, 1, q)};
        const int near = d[1] < d[0] ? 1 : 0, far = 1 - near;
        // Leaves now, nearer first; inner children onto the stack, the nearer one on top.
        if (n.count[near] && d[near] < best) leaf(n.first[near], n.count[near]);
        if (n.count[far] && d[far] < best) leaf(n.first[far], n.count[far]);
        if (!n.count[far] && d[far] < best) stack[top++] = {n.first[far], d[far]};
        if (!n.count[near] && d[near] < best) stack[top++] = {n.first[near], d[near]};
    }
    return best;
}

struct OneSided {
    double max = 0, sum = 0;
    uint64_t count = 0;
    Vec3d where{0, 0, 0};
    void add(double d, Vec3d p) {
        if (d > max) max = d, where = p;
        sum += d;
        ++count;
    }
    static OneSided join(OneSided a, const OneSided& b) {
        if (b.max > a.max) a.max = b.max, a.where = b.where;
        a.sum += b.sum;
        a.count += b.count;
        return a;
    }
};

// Distances from the samples of mesh `from` (its vertices `verts`, its triangles `src`) to `to`; with
// `dist` each sample's distance too, in sample order (vertices, then faces).
OneSided one_sided(const PolygonSoup& from, const std::vector<Tri>& src, const Bvh& to, const HausdorffSettings& s,
                   std::vector<float>* dist) {
    OneSided total;
    if (s.vertex_samples) {
        std::vector<uint8_t> used(from.num_vertices(), 0);
        for (size_t c = 0; c < from.num_corners(); ++c) used[from.corner_vert[c]] = 1;
        // The unused vertices' slots hold -1 and are dropped below (the quantile is over samples only).
        if (dist) dist->assign(from.num_vertices(), -1.0f);
        total = OneSided::join(total, tbb::parallel_deterministic_reduce(
            tbb::blocked_range<size_t>(0, from.num_vertices(), 1024), OneSided{},
            [&](const tbb::blocked_range<size_t>& r, OneSided acc) {
                uint32_t hint = kInvalid;
                for (size_t v = r.begin(); v < r.end(); ++v)
                    if (used[v]) {
                        const Vec3d p = to_d(from.positions[v]);
                        const double d = std::sqrt(nearest_d2(to, p, hint));
                        acc.add(d, p);
                        if (dist) (*dist)[v] = float(d);
                    }
                return acc;
            },
            OneSided::join));
        if (dist) dist->erase(std::remove(dist->begin(), dist->end(), -1.0f), dist->end());
    }
    if (s.face_samples == 0 || src.empty()) return total;
    // Area prefix, then systematic sampling: sample j of N falls where the prefix passes (j + 0.5) A / N.
    std::vector<double> prefix(src.size() + 1, 0);
    for (size_t t = 0; t < src.size(); ++t) {
        const Tri& tr = src[t];
        prefix[t + 1] = prefix[t] + 0.5 * norm(cross(to_d(tr.p[1]) - to_d(tr.p[0]), to_d(tr.p[2]) - to_d(tr.p[0])));
    }
    const double area = prefix.back();
    if (!(area > 0)) return total;
    const double n = double(s.face_samples);
    auto samples_before = [&](size_t t) { return uint64_t(std::floor(prefix[t] / area * n + 0.5)); };
    const double g = 1.32471795724474602596;  // plastic number: R2 sequence steps 1/g, 1/g^2
    const double a1 = 1 / g, a2 = 1 / (g * g);
    const size_t base = dist ? dist->size() : 0;
    if (dist) dist->resize(base + size_t(s.face_samples), 0.0f);
    total = OneSided::join(total, tbb::parallel_deterministic_reduce(
        tbb::blocked_range<size_t>(0, src.size(), 512), OneSided{},
        [&](const tbb::blocked_range<size_t>& r, OneSided acc) {
            uint32_t hint = kInvalid;
            for (size_t t = r.begin(); t < r.end(); ++t) {
                const uint64_t k0 = samples_before(t), k1 = std::min<uint64_t>(samples_before(t + 1), s.face_samples);
                if (k1 <= k0) continue;
                const Vec3d a = to_d(src[t].p[0]), ab = to_d(src[t].p[1]) - a, ac = to_d(src[t].p[2]) - a;
                for (uint64_t j = 0; j < k1 - k0; ++j) {
                    double u = std::fmod(0.5 + a1 * double(j), 1.0), v = std::fmod(0.5 + a2 * double(j), 1.0);
                    if (u + v > 1) { u = 1 - u; v = 1 - v; }
                    const Vec3d p = a + ab * u + ac * v;
                    const double d = std::sqrt(nearest_d2(to, p, hint));
                    acc.add(d, p);
                    if (dist) (*dist)[base + k0 + j] = float(d);
                }
            }
            return acc;
        },
        OneSided::join));
    // Systematic sampling places exactly face_samples points unless rounding leaves the last few out.
    if (dist) dist->resize(base + size_t(std::min<uint64_t>(samples_before(src.size()), s.face_samples)));
    return total;
}

// The smallest distance that at most a share 1 - q of the samples exceed (0 for no samples).
double quantile_of(std::vector<float>& d, double q) {
    if (d.empty()) return 0;
    // Ascending, d[k] with k = ceil(q n) - 1 has n - ceil(q n) <= (1 - q) n samples above it (0 < q < 1).
    const size_t k = std::min(d.size(), std::max<size_t>(1, size_t(std::ceil(q * double(d.size()))))) - 1;
    std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(k), d.end());
    return d[k];
}

double bbox_diagonal(const PolygonSoup& m) {
    Vec3d lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
    for (size_t c = 0; c < m.num_corners(); ++c) {
        const Vec3d p = to_d(m.positions[m.corner_vert[c]]);
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
    }
    return m.num_corners() ? norm(hi - lo) : 0;
}

// Both sides of the comparison, each mesh's BVH built.
HausdorffResult compare(const PolygonSoup& a, const Bvh& ba, double diagonal_a, const PolygonSoup& b, const Bvh& bb,
                        const HausdorffSettings& settings) {
    HausdorffResult r;
    // Face samples are taken on the BVH's triangle order: deterministic, and neighbouring samples
    // are near each other, which keeps the nearest-triangle hint good.
    const bool want_q = settings.quantile > 0 && settings.quantile < 1;
    std::vector<float> dist;
    const OneSided ab = one_sided(a, ba.tris, bb, settings, want_q ? &dist : nullptr);
    if (want_q) r.a_to_b_quantile = quantile_of(dist, settings.quantile);
    const OneSided bab = one_sided(b, bb.tris, ba, settings, want_q ? &dist : nullptr);
    if (want_q) r.b_to_a_quantile = quantile_of(dist, settings.quantile);
    r.a_samples = ab.count;
    r.b_samples = bab.count;
    r.a_to_b_max = ab.max;
    r.a_to_b_mean = ab.count ? ab.sum / double(ab.count) : 0;
    r.b_to_a_max = bab.max;
    r.b_to_a_mean = bab.count ? bab.sum / double(bab.count) : 0;
    r.a_to_b_where = ab.where;
    r.b_to_a_where = bab.where;
    r.max = std::max(r.a_to_b_max, r.b_to_a_max);
    r.mean = 0.5 * (r.a_to_b_mean + r.b_to_a_mean);
    r.diagonal = diagonal_a;
    const double inv = r.diagonal > 0 ? 1 / r.diagonal : std::numeric_limits<double>::quiet_NaN();
    r.max_rel = r.max * inv;
    r.mean_rel = r.mean * inv;
    r.quantile = std::max(r.a_to_b_quantile, r.b_to_a_quantile);
    r.quantile_rel = r.quantile * inv;
    return r;
}

}  // namespace

struct HausdorffReference::Prepared {
    Bvh bvh;
    double diagonal = 0;
};

HausdorffReference::HausdorffReference(const PolygonSoup& a, HausdorffSettings::QuadCut cut)
    : a_(a), p_(std::make_unique<Prepared>()) {
    p_->bvh = build_bvh(triangulate(a, cut));
    p_->diagonal = bbox_diagonal(a);
}

HausdorffReference::~HausdorffReference() = default;

HausdorffResult HausdorffReference::measure(const PolygonSoup& b, const HausdorffSettings& settings) const {
    return compare(a_, p_->bvh, p_->diagonal, b, build_bvh(triangulate(b, settings.quad_cut)), settings);
}

HausdorffResult hausdorff(const PolygonSoup& a, const PolygonSoup& b, const HausdorffSettings& settings) {
    Bvh ba, bb;
    tbb::parallel_invoke([&] { ba = build_bvh(triangulate(a, settings.quad_cut)); },
                         [&] { bb = build_bvh(triangulate(b, settings.quad_cut)); });
    return compare(a, ba, bbox_diagonal(a), b, bb, settings);
}

}  // namespace qlod
