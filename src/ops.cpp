// SPDX-License-Identifier: MIT
// Shared pieces of the QMS operators (ops.h): rejection names, the stamp-based scratch, the vertex
// relink every apply_* ends with, and the fold test of the geometric checks.
// Fold test: the normal of a quad is the cross product of its diagonals (robust for non-planar quads);
// a corner is convex when its own normal (cross product of its two edges) agrees with it.
#include "ops.h"

#include <algorithm>

namespace qlod {

const char* reject_name(Reject r) {
    switch (r) {
        case Reject::none: return "none";
        case Reject::link_condition: return "link_condition";
        case Reject::normal_flip: return "normal_flip";
        case Reject::non_manifold: return "non_manifold";
        case Reject::boundary: return "boundary";
        case Reject::feature: return "feature";
        case Reject::locked: return "locked";
        case Reject::too_long: return "too_long";
        case Reject::stale: return "stale";
        case Reject::not_doublet: return "not_doublet";
        case Reject::count: break;
    }
    return "?";
}

void OpScratch::fit(const QuadStore& s) {
    const size_t nv = s.num_vertices(), nf = s.num_faces();
    if (v_mark.size() < nv) {
        const size_t n = std::max(nv, v_mark.size() + v_mark.size() / 2);
        v_mark.resize(n, 0);
        v_val.resize(n, 0);
        v_mark2.resize(n, 0);
    }
    if (f_mark.size() < nf) {
        const size_t n = std::max(nf, f_mark.size() + f_mark.size() / 2);
        f_mark.resize(n, 0);
        f_val.resize(n, 0);
        f_mark2.resize(n, 0);
    }
}

uint32_t OpScratch::new_stamp() {
    if (++stamp == 0) {
        std::fill(v_mark.begin(), v_mark.end(), 0);
        std::fill(v_mark2.begin(), v_mark2.end(), 0);
        std::fill(f_mark.begin(), f_mark.end(), 0);
        std::fill(f_mark2.begin(), f_mark2.end(), 0);
        stamp = 1;
    }
    return stamp;
}

void OpScratch::reserve_stamps(uint64_t n) {
    if (uint64_t(stamp) + n + 1 >= 0xffffffffull) {
        stamp = 0xffffffffu;
        new_stamp();
    }
}

void relink_vertex(QuadStore& s, uint32_t v, uint32_t any_outgoing) {
    // Clockwise: rotate_cw(h) = next(twin(h)); it stops at the half-edge whose twin is missing.
    uint32_t h = any_outgoing;
    const uint32_t nh = s.num_halfedges();
    for (uint32_t steps = 0; steps < nh; ++steps) {
        const uint32_t t = s.he_twin[h];
        if (t == kInvalid) {
            s.v_out[v] = h;
            s.v_flags[v] |= kVBoundary;
            return;
        }
        h = he_next(t);
        if (h == any_outgoing) break;
    }
    s.v_out[v] = any_outgoing;
    s.v_flags[v] &= uint8_t(~kVBoundary);
}

namespace {

// Single precision is enough for signs of corners of one quad (its coordinates are close together).
struct V3 {
    float x, y, z;
};
inline V3 sub(Vec3f a, Vec3f b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }

V3 diagonal_normal(const Vec3f p[4]) { return cross(sub(p[2], p[0]), sub(p[3], p[1])); }

// Is every corner not in skip convex with respect to the quad normal n?
bool convex(const Vec3f p[4], V3 n, uint32_t skip) {
    for (int k = 0; k < 4; ++k) {
        if (skip & (1u << k)) continue;
        const V3 c = cross(sub(p[(k + 1) & 3], p[k]), sub(p[(k + 3) & 3], p[k]));
        if (dot(c, n) < 0) return false;  // a straight corner (0) is allowed
    }
    return true;
}

}  // namespace

bool quad_folds(const Vec3f p[4], const Vec3f q[4], uint32_t skip_corners) {
    const V3 n0 = diagonal_normal(p), n1 = diagonal_normal(q);
    if (dot(n0, n1) <= 0) return true;
    if (convex(q, n1, skip_corners)) return false;
    return convex(p, n0, skip_corners);  // non-convex now: a fold unless it was already
}

namespace {

// One attribute column pair (per-corner index + values): see blend_corner_attributes.
template <class T, class Mean>
void blend_column(Column<uint32_t>& idx, Column<T>& values, const std::vector<uint32_t>& corners,
                  const std::vector<uint32_t>& member, Mean&& mean) {
    if (idx.empty() || corners.empty()) return;
    uint32_t first_seen = 0;
    bool seen = false, differ = false;
    for (size_t i = 0; i < corners.size();) {
        const uint32_t first = idx[corners[i]];
        size_t j = i;
        for (; j < corners.size() && member[j] == member[i]; ++j)
            if (idx[corners[j]] != first) return;  // a seam through this member: keep the corners
        if (!seen) first_seen = first, seen = true;
        else if (first != first_seen) differ = true;
        i = j;
    }
    if (!differ) return;
    const uint32_t fresh = mean(values, idx);
    for (uint32_t h : corners) idx[h] = fresh;
}

}  // namespace

void blend_corner_attributes(QuadStore& s, const std::vector<uint32_t>& corners, const std::vector<uint32_t>& member) {
    // Mean over members (one index each, the first corner of its run), appended as a new entry.
    auto member_indices = [&](const Column<uint32_t>& idx, auto&& add) {
        for (size_t i = 0; i < corners.size(); ++i)
            if (i == 0 || member[i] != member[i - 1])
                if (idx[corners[i]] != kInvalid) add(idx[corners[i]]);
    };
    blend_column(s.he_uv, s.uv, corners, member, [&](Column<Vec2f>& uv, const Column<uint32_t>& idx) {
        double x = 0, y = 0;
        uint32_t n = 0;
        member_indices(idx, [&](uint32_t i) { x += uv[i].x; y += uv[i].y; ++n; });
        if (n == 0) return kInvalid;
        uv.push_back(Vec2f{float(x / n), float(y / n)});
        return uint32_t(uv.size() - 1);
    });
    blend_column(s.he_nrm, s.nrm, corners, member, [&](Column<Vec3f>& nrm, const Column<uint32_t>& idx) {
        Vec3d sum{0, 0, 0};
        uint32_t n = 0;
        member_indices(idx, [&](uint32_t i) { sum += to_d(nrm[i]); ++n; });
        if (n == 0) return kInvalid;
        nrm.push_back(to_f(normalized(sum)));
        return uint32_t(nrm.size() - 1);
    });
}

}  // namespace qlod
