// SPDX-License-Identifier: MIT
// decimate_triangles() (tri_decimate.h): passes of sorted half-edge collapse candidates.
#include "tri_decimate.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "quadric.h"

namespace qlod {
namespace {

constexpr uint8_t kBoundary = 1;  // on an open boundary: slides only along boundary edges
constexpr uint8_t kFixed = 2;     // on a non-manifold edge: never removed
constexpr uint8_t kLocked = 4;    // touched by a collapse of this pass (cleared per pass)

struct Candidate {
    float cost;
    uint32_t from, to;
};

class Decimator {
public:
    Decimator(const PolygonSoup& in, const TriDecimateSettings& s) : in_(in), s_(s) {}
    Status run(PolygonSoup& out, TriDecimateResult& r);

private:
    void build_frame_and_quadrics();
    void build_fans();
    bool try_collapse(uint32_t a, uint32_t b);
    uint32_t live() const { return live_; }

    const PolygonSoup& in_;
    const TriDecimateSettings& s_;
    std::vector<Vec3d> p_;          // local frame (bbox centre at 0, diagonal 1)
    std::vector<QuadricD> q_;
    std::vector<uint8_t> flags_;
    std::vector<uint32_t> tri_;     // 3 per triangle; kInvalid: removed
    std::vector<uint32_t> fan_start_, fan_;  // triangles around each vertex (this pass)
    std::vector<uint32_t> stamp_;   // per vertex: marks of the link condition
    uint32_t stamp_now_ = 0;
    uint32_t live_ = 0;
};

void Decimator::build_frame_and_quadrics() {
    const size_t nv = in_.num_vertices();
    Vec3d lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (size_t v = 0; v < nv; ++v) {
        const Vec3d x = to_d(in_.positions[v]);
        lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
        hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
    }
    const Vec3d centre = (lo + hi) * 0.5;
    const double diag = nv ? norm(hi - lo) : 1.0;
    const double inv = diag > 0 ? 1.0 / diag : 1.0;
    p_.resize(nv);
    for (size_t v = 0; v < nv; ++v) p_[v] = (to_d(in_.positions[v]) - centre) * inv;
    q_.assign(nv, QuadricD{});
    const uint32_t nt = uint32_t(tri_.size() / 3);
    for (uint32_t t = 0; t < nt; ++t) {
        const uint32_t* c = &tri_[3 * t];
        const Vec3d n = cross(p_[c[1]] - p_[c[0]], p_[c[2]] - p_[c[0]]);
        const double len = norm(n);
        if (!(len > 0)) continue;
        const Vec3d u = n * (1.0 / len);
        const QuadricD pq = plane_quadric(u, -dot(u, p_[c[0]]), 0.5 * len);
        for (int k = 0; k < 3; ++k) add(q_[c[k]], pq);
    }
    // Open boundary edges: a directed edge without its reverse. Edges of 3+ triangles: fixed ends.
    struct E {
        uint32_t lo, hi, t;
        bool fwd;
    };
    std::vector<E> edges;
    edges.reserve(tri_.size());
    for (uint32_t t = 0; t < nt; ++t)
        for (int k = 0; k < 3; ++k) {
            const uint32_t a = tri_[3 * t + k], b = tri_[3 * t + (k + 1) % 3];
            edges.push_back({std::min(a, b), std::max(a, b), t, a < b});
        }
    std::sort(edges.begin(), edges.end(),
              [](const E& x, const E& y) { return x.lo != y.lo ? x.lo < y.lo : x.hi < y.hi; });
    flags_.assign(nv, 0);
    for (size_t i = 0; i < edges.size();) {
        size_t j = i;
        while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
        const size_t n = j - i;
        if (n > 2 || (n == 2 && edges[i].fwd == edges[i + 1].fwd)) {
            flags_[edges[i].lo] |= kFixed;
            flags_[edges[i].hi] |= kFixed;
        } else if (n == 1) {
            const E& e = edges[i];
            flags_[e.lo] |= kBoundary;
            flags_[e.hi] |= kBoundary;
            const uint32_t* c = &tri_[3 * e.t];
            const Vec3d fn = cross(p_[c[1]] - p_[c[0]], p_[c[2]] - p_[c[0]]);
            const Vec3d d = p_[e.hi] - p_[e.lo];
            Vec3d m = cross(d, fn);
            const double ml = norm(m);
            if (ml > 0) {
                m = m * (1.0 / ml);
                const QuadricD bq = plane_quadric(m, -dot(m, p_[e.lo]), s_.boundary_weight * dot(d, d));
                add(q_[e.lo], bq);
                add(q_[e.hi], bq);
            }
        }
        i = j;
    }
}

void Decimator::build_fans() {
    const size_t nv = p_.size();
    fan_start_.assign(nv + 1, 0);
    const uint32_t nt = uint32_t(tri_.size() / 3);
    for (uint32_t t = 0; t < nt; ++t)
        if (tri_[3 * t] != kInvalid)
            for (int k = 0; k < 3; ++k) ++fan_start_[tri_[3 * t + k] + 1];
    for (size_t v = 0; v < nv; ++v) fan_start_[v + 1] += fan_start_[v];
    fan_.resize(fan_start_[nv]);
    std::vector<uint32_t> fill(fan_start_.begin(), fan_start_.end() - 1);
    for (uint32_t t = 0; t < nt; ++t)
        if (tri_[3 * t] != kInvalid)
            for (int k = 0; k < 3; ++k) fan_[fill[tri_[3 * t + k]]++] = t;
}

// Collapse a -> b if legal on this pass's adjacency; marks the one-ring of a locked.
bool Decimator::try_collapse(uint32_t a, uint32_t b) {
    if ((flags_[a] | flags_[b]) & (kLocked | kFixed)) return false;
    // Triangles shared by a and b, and a's neighbours.
    if (++stamp_now_ == 0) {
        std::fill(stamp_.begin(), stamp_.end(), 0);
        stamp_now_ = 1;
    }
    const uint32_t mark_a = stamp_now_;
    uint32_t shared = 0;
    uint32_t opposite[2] = {kInvalid, kInvalid};
    for (uint32_t i = fan_start_[a]; i < fan_start_[a + 1]; ++i) {
        const uint32_t* c = &tri_[3 * fan_[i]];
        bool has_b = false;
        for (int k = 0; k < 3; ++k) has_b |= c[k] == b;
        for (int k = 0; k < 3; ++k)
            if (c[k] != a) stamp_[c[k]] = mark_a;
        if (has_b) {
            if (shared == 2) return false;  // non-manifold
            for (int k = 0; k < 3; ++k)
                if (c[k] != a && c[k] != b) opposite[shared] = c[k];
            ++shared;
        }
    }
    if (shared == 0) return false;
    if ((flags_[a] & kBoundary) && shared != 1) return false;  // a boundary vertex moves along the boundary only
    if (shared == 1 && !(flags_[a] & kBoundary)) return false;
    // Link condition: the common neighbours of a and b are the opposite vertices of their shared triangles.
    uint32_t common = 0;
    for (uint32_t i = fan_start_[b]; i < fan_start_[b + 1]; ++i) {
        const uint32_t* c = &tri_[3 * fan_[i]];
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = c[k];
            if (v == b || stamp_[v] != mark_a) continue;
            if (v != opposite[0] && v != opposite[1]) return false;
            stamp_[v] = mark_a - 1;  // count once (mark_a - 1 is never a live stamp of a's ring this call)
            ++common;
        }
    }
    (void)common;
    // Fan triangles that stay may not flip, turn too far or degenerate.
    for (uint32_t i = fan_start_[a]; i < fan_start_[a + 1]; ++i) {
        const uint32_t* c = &tri_[3 * fan_[i]];
        if (c[0] == b || c[1] == b || c[2] == b) continue;
        Vec3d x[3], y[3];
        for (int k = 0; k < 3; ++k) {
            x[k] = p_[c[k]];
            y[k] = c[k] == a ? p_[b] : x[k];
        }
        const Vec3d n0 = cross(x[1] - x[0], x[2] - x[0]), n1 = cross(y[1] - y[0], y[2] - y[0]);
        const double l0 = norm(n0), l1 = norm(n1);
        if (!(l1 > 1e-14) || dot(n0, n1) < s_.min_normal_cos * l0 * l1) return false;
    }
    // Apply: a's triangles take b, the shared ones go.
    for (uint32_t i = fan_start_[a]; i < fan_start_[a + 1]; ++i) {
        uint32_t* c = &tri_[3 * fan_[i]];
        if (c[0] == b || c[1] == b || c[2] == b) {
            for (int k = 0; k < 3; ++k) flags_[c[k]] |= kLocked;
            c[0] = c[1] = c[2] = kInvalid;
            --live_;
            continue;
        }
        for (int k = 0; k < 3; ++k) {
            if (c[k] == a) c[k] = b;
            flags_[c[k]] |= kLocked;
        }
    }
    add(q_[b], q_[a]);
    flags_[a] |= kLocked | kFixed;  // gone
    flags_[b] |= kLocked;
    return true;
}

Status Decimator::run(PolygonSoup& out, TriDecimateResult& r) {
    const size_t nf = in_.num_faces();
    tri_.resize(3 * nf);
    for (size_t f = 0; f < nf; ++f) {
        if (in_.face_size(f) != 3) return Status::error(ErrorKind::bad_input, "decimate_triangles: a face is not a triangle");
        const uint32_t* c = in_.face(f);
        for (int k = 0; k < 3; ++k) tri_[3 * f + k] = c[k];
    }
    live_ = uint32_t(nf);
    build_frame_and_quadrics();
    stamp_.assign(p_.size(), 0);
    std::vector<Candidate> cand;
    std::vector<double> self(p_.size());
    while (live() > s_.target_triangles) {
        ++r.passes;
        build_fans();
        // One candidate per vertex: its cheapest collapse onto a neighbour, (Q_a + Q_b)(p_b).
        for (size_t v = 0; v < p_.size(); ++v) self[v] = fan_start_[v + 1] > fan_start_[v] ? evaluate(q_[v], p_[v]) : 0;
        cand.clear();
        for (uint32_t a = 0; a < uint32_t(p_.size()); ++a) {
            if ((flags_[a] & kFixed) || fan_start_[a + 1] == fan_start_[a]) continue;
            const bool on_boundary = (flags_[a] & kBoundary) != 0;
            double best = 1e300;
            uint32_t to = kInvalid;
            for (uint32_t i = fan_start_[a]; i < fan_start_[a + 1]; ++i) {
                const uint32_t* c = &tri_[3 * fan_[i]];
                const uint32_t k = c[0] == a ? 0 : c[1] == a ? 1 : 2;
                // a -> next corner; a boundary vertex only along its outgoing boundary edge (the triangle
                // whose next corner it is, when no other triangle of the fan holds that corner)
                const uint32_t b = c[(k + 1) % 3];
                if (on_boundary) {
                    uint32_t holds = 0;
                    for (uint32_t j = fan_start_[a]; j < fan_start_[a + 1]; ++j) {
                        const uint32_t* d = &tri_[3 * fan_[j]];
                        holds += d[0] == b || d[1] == b || d[2] == b;
                    }
                    if (holds != 1) continue;
                }
                // every neighbour is the next corner of one fan triangle (a boundary vertex's other
                // boundary neighbour is not, and a vertex does not slide along that edge backwards)
                const double cost = evaluate(q_[a], p_[b]) + self[b];
                if (cost < best) best = cost, to = b;
            }
            if (to != kInvalid) cand.push_back({float(std::max(0.0, best)), a, to});
        }
        if (cand.empty()) break;
        auto order = [](const Candidate& x, const Candidate& y) {
            return x.cost != y.cost ? x.cost < y.cost : x.from < y.from;
        };
        const size_t look = std::min(cand.size(), std::max<size_t>(1, size_t(s_.pass_share * double(cand.size()))));
        std::nth_element(cand.begin(), cand.begin() + (look - 1), cand.end(), order);
        std::sort(cand.begin(), cand.begin() + look, order);
        uint32_t done = 0;
        for (size_t i = 0; i < look && live() > s_.target_triangles; ++i) done += try_collapse(cand[i].from, cand[i].to);
        for (uint8_t& f : flags_) f &= uint8_t(~kLocked);
        // Compact the triangle list.
        const uint32_t nt = uint32_t(tri_.size() / 3);
        size_t w = 0;
        for (size_t t = 0; t < nt; ++t)
            if (tri_[3 * t] != kInvalid) {
                for (int k = 0; k < 3; ++k) tri_[3 * w + k] = tri_[3 * t + k];
                ++w;
            }
        tri_.resize(3 * w);
        if (done == 0) break;
    }
    // Output: the vertices still used, in order of first use.
    out = PolygonSoup();
    std::vector<uint32_t> map(p_.size(), kInvalid);
    uint32_t next = 0;
    for (uint32_t& v : tri_) {
        if (map[v] == kInvalid) {
            map[v] = next++;
            out.positions.push_back(in_.positions[v]);
        }
        v = map[v];
    }
    const uint32_t nt = uint32_t(tri_.size() / 3);
    for (uint32_t t = 0; t < nt; ++t) out.add_face(&tri_[3 * t], 3);
    r.triangles = nt;
    r.vertices = next;
    return Status::ok();
}

}  // namespace

Status decimate_triangles(const PolygonSoup& in, PolygonSoup& out, const TriDecimateSettings& settings,
                          TriDecimateResult* result) {
    TriDecimateResult local;
    TriDecimateResult& r = result ? *result : local;
    r = TriDecimateResult{};
    Decimator d(in, settings);
    return d.run(out, r);
}

}  // namespace qlod
