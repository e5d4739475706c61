// SPDX-License-Identifier: MIT
// decimate_triangles() (tri_decimate.h): passes of sorted half-edge collapse candidates.
#include "tri_decimate.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "morton_order.h"
#include "quadric.h"

namespace qlod {
namespace {

constexpr uint8_t kBoundary = 1;  // on an open boundary: slides only along boundary edges
constexpr uint8_t kFixed = 2;     // on a non-manifold edge: never removed
constexpr uint8_t kLocked = 4;    // touched by a collapse of this pass (cleared per pass)

struct Candidate {
    float cost;
    uint32_t tie;  // equal costs go in input vertex order (scattered over the surface, not along the curve)
    uint32_t from, to;
};

class Decimator {
public:
    Decimator(const PolygonSoup& in, const TriDecimateSettings& s) : in_(in), s_(s) {}
    Status run(PolygonSoup& out, TriDecimateResult& r);

private:
    void reorder_spatially();
    void build_frame_and_quadrics();
    void build_fans();
    bool try_collapse(uint32_t a, uint32_t b);
    uint32_t live() const { return live_; }

    const PolygonSoup& in_;
    const TriDecimateSettings& s_;
    std::vector<uint32_t> order_;   // vertex i of the decimator is input vertex order_[i] (Morton order)
    std::vector<Vec3d> p_;          // local frame (bbox centre at 0, diagonal 1)
    std::vector<QuadricD> q_;
    std::vector<uint8_t> flags_;
    std::vector<uint32_t> tri_;     // 3 per triangle; kInvalid: removed
    std::vector<uint32_t> tri_id_;  // per triangle: its index in the input
    std::vector<uint32_t> fan_start_, fan_;  // triangles around each vertex (this pass)
    std::vector<uint32_t> stamp_;   // per vertex: marks of the link condition
    uint32_t stamp_now_ = 0;
    uint32_t live_ = 0;
};

// Vertices in Morton order of their positions, triangles by their first vertex in that order (counting
// sort): a vertex's fan, its neighbours, their positions and quadrics are then near in memory. The input's
// order may be arbitrary (amo's triangles reference vertices 40k indices apart, median), and the candidate
// scan then missed the cache on nearly every neighbour. Every order-dependent step still follows the
// input's order (tri_id_ for the face quadric sums, the fans and the output; the candidates' ties), so the
// output is the one the input order gives (up to the rounding of boundary quadric sums).
void Decimator::reorder_spatially() {
    const size_t nv = in_.num_vertices();
    Vec3f lo{3e38f, 3e38f, 3e38f}, hi{-3e38f, -3e38f, -3e38f};
    for (const Vec3f& x : in_.positions) {
        lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
        hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
    }
    const MortonFrame frame = morton_frame(lo, hi);
    std::vector<std::pair<uint64_t, uint32_t>> key(nv);
    for (size_t v = 0; v < nv; ++v) key[v] = {morton_code(frame, in_.positions[v]), uint32_t(v)};
    std::sort(key.begin(), key.end());
    order_.resize(nv);
    std::vector<uint32_t> rank(nv);
    for (size_t i = 0; i < nv; ++i) {
        order_[i] = key[i].second;
        rank[key[i].second] = uint32_t(i);
    }
    const size_t nt = tri_.size() / 3;
    std::vector<uint32_t> start(nv + 1, 0);
    for (size_t t = 0; t < nt; ++t) {
        uint32_t* c = &tri_[3 * t];
        for (int k = 0; k < 3; ++k) c[k] = rank[c[k]];
        ++start[std::min({c[0], c[1], c[2]}) + 1];
    }
    for (size_t v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<uint32_t> sorted(tri_.size());
    tri_id_.resize(nt);
    for (size_t t = 0; t < nt; ++t) {
        const uint32_t* c = &tri_[3 * t];
        const uint32_t at = start[std::min({c[0], c[1], c[2]})]++;
        tri_id_[at] = uint32_t(t);
        for (int k = 0; k < 3; ++k) sorted[3 * at + k] = c[k];
    }
    tri_.swap(sorted);
}

void Decimator::build_frame_and_quadrics() {
    const size_t nv = in_.num_vertices();
    Vec3d lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (size_t v = 0; v < nv; ++v) {
        const Vec3d x = to_d(in_.positions[order_[v]]);
        lo = {std::min(lo.x, x.x), std::min(lo.y, x.y), std::min(lo.z, x.z)};
        hi = {std::max(hi.x, x.x), std::max(hi.y, x.y), std::max(hi.z, x.z)};
    }
    const Vec3d centre = (lo + hi) * 0.5;
    const double diag = nv ? norm(hi - lo) : 1.0;
    const double inv = diag > 0 ? 1.0 / diag : 1.0;
    p_.resize(nv);
    for (size_t v = 0; v < nv; ++v) p_[v] = (to_d(in_.positions[order_[v]]) - centre) * inv;
    build_fans();
    // Face planes, each vertex's summed over its fan in input triangle order (the fans' order).
    q_.resize(nv);
    auto face_normal = [this](uint32_t t) {
        const uint32_t* c = &tri_[3 * t];
        return cross(p_[c[1]] - p_[c[0]], p_[c[2]] - p_[c[0]]);
    };
    for (size_t v = 0; v < nv; ++v) {
        QuadricD q{};
        for (uint32_t i = fan_start_[v]; i < fan_start_[v + 1]; ++i) {
            const uint32_t t = fan_[i];
            const Vec3d n = face_normal(t);
            const double len = norm(n);
            if (!(len > 0)) continue;
            const Vec3d u = n * (1.0 / len);
            add(q, plane_quadric(u, -dot(u, p_[tri_[3 * t]]), 0.5 * len));
        }
        q_[v] = q;
    }
    // Open boundary edges (one triangle) and edges of 3+ triangles or of two alike oriented (fixed ends),
    // each edge a-b seen once from a < b: the triangles of a's fan that hold b, by direction.
    flags_.assign(nv, 0);
    for (uint32_t a = 0; a < uint32_t(nv); ++a) {
        for (uint32_t i = fan_start_[a]; i < fan_start_[a + 1]; ++i) {
            const uint32_t* c = &tri_[3 * fan_[i]];
            const uint32_t k = c[0] == a ? 0 : c[1] == a ? 1 : 2;
            for (const uint32_t b : {c[(k + 1) % 3], c[(k + 2) % 3]}) {
                if (b <= a) continue;
                uint32_t fwd = 0, bwd = 0, first = kInvalid, one = kInvalid;
                for (uint32_t j = fan_start_[a]; j < fan_start_[a + 1]; ++j) {
                    const uint32_t* d = &tri_[3 * fan_[j]];
                    const uint32_t m = d[0] == a ? 0 : d[1] == a ? 1 : 2;
                    const bool out = d[(m + 1) % 3] == b, in = d[(m + 2) % 3] == b;
                    if (!out && !in) continue;
                    if (first == kInvalid) first = j;
                    fwd += out, bwd += in, one = fan_[j];
                }
                if (first != i) continue;  // seen at its first triangle only
                const uint32_t n = fwd + bwd;
                if (n > 2 || (n == 2 && fwd != 1)) {
                    flags_[a] |= kFixed;
                    flags_[b] |= kFixed;
                } else if (n == 1) {
                    flags_[a] |= kBoundary;
                    flags_[b] |= kBoundary;
                    const Vec3d d = p_[b] - p_[a];
                    Vec3d m = cross(d, face_normal(one));
                    const double ml = norm(m);
                    if (ml > 0) {
                        m = m * (1.0 / ml);
                        const QuadricD bq = plane_quadric(m, -dot(m, p_[a]), s_.boundary_weight * dot(d, d));
                        add(q_[a], bq);
                        add(q_[b], bq);
                    }
                }
            }
        }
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
    // Each fan in input triangle order (the order its choices and ties follow).
    for (size_t v = 0; v < nv; ++v)
        for (uint32_t i = fan_start_[v] + 1; i < fan_start_[v + 1]; ++i)
            for (uint32_t j = i; j > fan_start_[v] && tri_id_[fan_[j - 1]] > tri_id_[fan_[j]]; --j)
                std::swap(fan_[j - 1], fan_[j]);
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
    reorder_spatially();
    build_frame_and_quadrics();
    stamp_.assign(p_.size(), 0);
    std::vector<Candidate> cand;
    std::vector<double> self(p_.size());
    while (live() > s_.target_triangles) {
        if (r.passes++ > 0) build_fans();  // the first pass has the fans build_frame_and_quadrics made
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
            if (to != kInvalid) cand.push_back({float(std::max(0.0, best)), order_[a], a, to});
        }
        if (cand.empty()) break;
        auto order = [](const Candidate& x, const Candidate& y) {
            return x.cost != y.cost ? x.cost < y.cost : x.tie < y.tie;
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
                tri_id_[w] = tri_id_[t];
                ++w;
            }
        tri_.resize(3 * w);
        tri_id_.resize(w);
        if (done == 0) break;
    }
    // Output: the triangles in input order, the vertices still used in order of first use.
    out = PolygonSoup();
    const uint32_t nt = uint32_t(tri_.size() / 3);
    std::vector<std::pair<uint32_t, uint32_t>> by_id(nt);
    for (uint32_t t = 0; t < nt; ++t) by_id[t] = {tri_id_[t], t};
    std::sort(by_id.begin(), by_id.end());
    std::vector<uint32_t> map(p_.size(), kInvalid);
    uint32_t next = 0;
    for (const auto& [id, t] : by_id) {
        uint32_t c[3];
        for (int k = 0; k < 3; ++k) {
            const uint32_t v = tri_[3 * t + k];
            if (map[v] == kInvalid) {
                map[v] = next++;
                out.positions.push_back(in_.positions[order_[v]]);
            }
            c[k] = map[v];
        }
        out.add_face(c, 3);
    }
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
