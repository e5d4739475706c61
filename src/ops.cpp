// SPDX-License-Identifier: MIT
// Shared pieces of the QMS operators (ops.h): rejection names, the stamp-based scratch, the vertex
// relink every apply_* ends with, and the fold test of the geometric checks.
// Fold test: the normal of a quad is the cross product of its diagonals (robust for non-planar quads);
// a corner is convex when its own normal (cross product of its two edges) agrees with it.
#include "ops.h"

#include <algorithm>
#include <cmath>

#include "feature_curves.h"
#include "metrics.h"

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
        case Reject::deviation: return "deviation";
        case Reject::count: break;
    }
    return "?";
}

void ScratchMap::clear() {
    count_ = 0;
    if (++gen_ == 0) {  // wrap-around: no slot may carry the new generation
        for (Slot& sl : slots_) sl.gen = 0;
        gen_ = 1;
    }
}

void ScratchMap::grow() {
    const size_t n = std::max<size_t>(64, 2 * slots_.size());
    std::vector<Slot> old;
    old.swap(slots_);
    slots_.assign(n, Slot{0, 0, 0});
    shift_ = 32;
    for (size_t m = n; m > 1; m >>= 1) --shift_;
    const uint32_t mask = uint32_t(n - 1), g = gen_;
    gen_ = 1;
    count_ = 0;
    for (const Slot& sl : old) {
        if (sl.gen != g) continue;
        uint32_t i = slot_of(sl.key);
        while (slots_[i].gen == gen_) i = (i + 1) & mask;
        slots_[i] = {sl.key, gen_, sl.val};
        ++count_;
    }
}

void OpScratch::fit(const QuadStore&) {}

void OpScratch::recycle() {
    v_mark.clear();
    v_val.clear();
    v_mark2.clear();
    f_mark.clear();
    f_val.clear();
    f_mark2.clear();
}

size_t OpScratch::bytes() const {
    return v_mark.bytes() + v_val.bytes() + v_mark2.bytes() + f_mark.bytes() + f_val.bytes() + f_mark2.bytes() +
           trial.f_slot.bytes() + trial.v_saved.bytes();
}

uint32_t OpScratch::new_stamp() {
    if (++stamp == 0) {
        recycle();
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

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5), as barycentric
// weights; returns the squared distance.
double closest_on_triangle(Vec3d p, Vec3d a, Vec3d b, Vec3d c, double w[3]) {
    const Vec3d ab = b - a, ac = c - a, ap = p - a;
    const double d1 = dot(ab, ap), d2 = dot(ac, ap);
    auto set = [&](double u, double v, double x) {
        w[0] = u, w[1] = v, w[2] = x;
        const Vec3d q = a * u + b * v + c * x - p;
        return dot(q, q);
    };
    if (d1 <= 0 && d2 <= 0) return set(1, 0, 0);
    const Vec3d bp = p - b;
    const double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return set(0, 1, 0);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        const double v = d1 / (d1 - d3);
        return set(1 - v, v, 0);
    }
    const Vec3d cp = p - c;
    const double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return set(0, 0, 1);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        const double x = d2 / (d2 - d6);
        return set(1 - x, 0, x);
    }
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        const double x = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return set(0, 1 - x, x);
    }
    const double den = 1 / (va + vb + vc);
    return set(1 - (vb + vc) * den, vb * den, vc * den);
}

// The UV at `place`: its projection onto the quads of the given corners (each split into two
// triangles along corner 0-2), interpolated linearly in the nearest triangle.
bool uv_by_projection(const QuadStore& s, const std::vector<uint32_t>& corners, const uint32_t* removed,
                      uint32_t n_removed, Vec3f place, Vec2f& out) {
    const Vec3d p = to_d(place);
    double best = HUGE_VAL;
    const size_t n = corners.size() + n_removed;
    for (size_t i = 0; i < n; ++i) {
        const uint32_t f = i < corners.size() ? he_face(corners[i]) : removed[i - corners.size()];
        uint32_t t[4];
        Vec3d P[4];
        for (uint32_t k = 0; k < 4; ++k) {
            t[k] = s.he_uv[4 * f + k];
            if (t[k] == kInvalid) break;
            P[k] = to_d(s.v_pos[s.he_vert[4 * f + k]]);
        }
        if (t[3] == kInvalid || t[0] == kInvalid || t[1] == kInvalid || t[2] == kInvalid) continue;
        static const uint32_t kTris[2][3] = {{0, 1, 2}, {0, 2, 3}};
        for (const uint32_t* tri : kTris) {
            double w[3];
            const double d = closest_on_triangle(p, P[tri[0]], P[tri[1]], P[tri[2]], w);
            if (d >= best) continue;
            best = d;
            double x = 0, y = 0;
            for (int i = 0; i < 3; ++i) x += w[i] * s.uv[t[tri[i]]].x, y += w[i] * s.uv[t[tri[i]]].y;
            out = {float(x), float(y)};
        }
    }
    return best < HUGE_VAL;
}

// Per-thread scratch for blend_uvs' choices (no allocation once grown).
std::vector<uint32_t>& uv_pick_scratch() {
    static thread_local std::vector<uint32_t> v;
    return v;
}

// UVs of a merged vertex (see blend_corner_attributes).
void blend_uvs(QuadStore& s, const std::vector<uint32_t>& corners, const std::vector<uint32_t>& member,
               const uint32_t* removed, uint32_t n_removed, Vec3f place) {
    if (s.he_uv.empty() || corners.empty()) return;
    // Per member run: one UV index, or several (a seam runs through the member).
    // The seam member is the one in most charts (a seam corner absorbing a curve vertex: the corner).
    uint32_t seam_members = 0, seam_member = kInvalid, first_index = kInvalid, most_charts = 1;
    bool differ = false;
    for (size_t i = 0; i < corners.size();) {
        const uint32_t first = s.he_uv[corners[i]];
        uint32_t charts = 1;  // distinct UV indices of the run (runs are short: quadratic is fine)
        size_t j = i;
        for (; j < corners.size() && member[j] == member[i]; ++j) {
            bool fresh = true;
            for (size_t k = i; k < j && fresh; ++k) fresh = s.he_uv[corners[k]] != s.he_uv[corners[j]];
            charts += fresh && j > i;
        }
        // The member's corners in the removed quads count too: a seam vertex whose only quad on one side
        // of the seam is removed shows one UV among its surviving corners, yet the other members' corners
        // come from that side and must take its UV there (spot with crease planes: a projected UV on
        // every corner closed the seam and joined two charts).
        const uint32_t v = s.he_vert[corners[i]];
        auto removed_corner = [&](uint32_t x) { return 4 * removed[x >> 2] + (x & 3); };
        for (uint32_t x = 0; x < 4 * n_removed; ++x) {
            const uint32_t h = removed_corner(x);
            if (s.he_vert[h] != v || s.he_uv[h] == kInvalid) continue;
            bool fresh = true;
            for (size_t c = i; c < j && fresh; ++c) fresh = s.he_uv[corners[c]] != s.he_uv[h];
            for (uint32_t y = 0; y < x && fresh; ++y)
                fresh = !(s.he_vert[removed_corner(y)] == v && s.he_uv[removed_corner(y)] == s.he_uv[h]);
            charts += fresh;
        }
        if (charts > 1) ++seam_members;
        if (charts > most_charts) most_charts = charts, seam_member = member[i];
        if (first_index == kInvalid) first_index = first;
        else differ |= first != first_index;
        i = j;
    }
    if (seam_members == 0) {
        if (!differ || first_index == kInvalid) return;
        Vec2f uv{0, 0};
        if (!uv_by_projection(s, corners, removed, n_removed, place, uv)) return;
        s.uv.push_back(uv);
        const uint32_t fresh = uint32_t(s.uv.size() - 1);
        for (uint32_t h : corners) s.he_uv[h] = fresh;
        return;
    }
    // Members on a seam (feature vertices: the merged vertex takes the place of one, or lies on the seam
    // edge between two, feature_curves.h): every corner of another member takes the first seam member's
    // UV of its own chart, the one nearest to its UV, so each chart sees one UV at the merged vertex.
    // The chart of a member without a seam is the chart of any quad holding it; a quad that holds the
    // seam member too names the seam member's UV in that chart. Such a quad is among the removed ones
    // (the two were joined by a crossed edge or the collapsed diagonal) or around them; only when there
    // is none (a member joined through a third one) the nearest UV in UV space is taken.
    uint32_t seam_vertex = kInvalid;
    for (size_t i = 0; i < corners.size() && seam_vertex == kInvalid; ++i)
        if (member[i] == seam_member) seam_vertex = s.he_vert[corners[i]];
    // The seam member's UV in the chart of u's UV `mine`: from a quad holding both with `mine` at u.
    auto uv_in_shared_quad = [&](uint32_t u, uint32_t mine) {
        const size_t n = corners.size() + n_removed;
        for (size_t i = 0; i < n; ++i) {
            const uint32_t f = i < corners.size() ? he_face(corners[i]) : removed[i - corners.size()];
            uint32_t at_seam = kInvalid;
            bool has_u = false;
            for (uint32_t k = 0; k < 4; ++k) {
                const uint32_t v = s.he_vert[4 * f + k];
                if (v == seam_vertex) at_seam = s.he_uv[4 * f + k];
                has_u |= v == u && s.he_uv[4 * f + k] == mine;
            }
            if (has_u && at_seam != kInvalid) return at_seam;
        }
        return kInvalid;
    };
    // Every corner of another member takes the seam member's UV of its own chart, found through a shared
    // quad (a second seam member, in several charts, is matched corner by corner), else the seam
    // member's UV nearest to its own in UV space. Decided first, written after (the search reads UVs).
    std::vector<uint32_t>& pick = uv_pick_scratch();
    pick.assign(corners.size(), kInvalid);
    for (size_t i = 0; i < corners.size(); ++i) {
        if (member[i] == seam_member) continue;
        const uint32_t mine = s.he_uv[corners[i]];
        if (mine == kInvalid) continue;
        uint32_t best = uv_in_shared_quad(s.he_vert[corners[i]], mine);
        if (best == kInvalid) {
            best = mine;
            double best_d = HUGE_VAL;
            for (size_t j = 0; j < corners.size(); ++j) {
                if (member[j] != seam_member) continue;
                const uint32_t t = s.he_uv[corners[j]];
                if (t == kInvalid) continue;
                const double dx = double(s.uv[t].x) - s.uv[mine].x, dy = double(s.uv[t].y) - s.uv[mine].y;
                if (dx * dx + dy * dy < best_d) best_d = dx * dx + dy * dy, best = t;
            }
        }
        pick[i] = best;
    }
    for (size_t i = 0; i < corners.size(); ++i)
        if (pick[i] != kInvalid) s.he_uv[corners[i]] = pick[i];
}

// Normals: when every member carries one index and they differ, all corners get their renormalised mean.
void blend_normals(QuadStore& s, const std::vector<uint32_t>& corners, const std::vector<uint32_t>& member) {
    if (s.he_nrm.empty() || corners.empty()) return;
    uint32_t first_seen = kInvalid;
    bool differ = false;
    Vec3d sum{0, 0, 0};
    for (size_t i = 0; i < corners.size();) {
        const uint32_t first = s.he_nrm[corners[i]];
        size_t j = i;
        for (; j < corners.size() && member[j] == member[i]; ++j)
            if (s.he_nrm[corners[j]] != first) return;  // a crease through this member: keep the corners
        if (first == kInvalid) return;
        if (first_seen == kInvalid) first_seen = first;
        else differ |= first != first_seen;
        sum += to_d(s.nrm[first]);
        i = j;
    }
    if (!differ) return;
    s.nrm.push_back(to_f(normalized(sum)));
    const uint32_t fresh = uint32_t(s.nrm.size() - 1);
    for (uint32_t h : corners) s.he_nrm[h] = fresh;
}

}  // namespace

void blend_corner_attributes(QuadStore& s, const std::vector<uint32_t>& corners, const std::vector<uint32_t>& member,
                             const uint32_t* removed, uint32_t n_removed, Vec3f place) {
    blend_uvs(s, corners, member, removed, n_removed, place);
    blend_normals(s, corners, member);
}

// ---------------------------------------------------------------- trial application

bool negative_scaled_jacobian(Vec3f p0, Vec3f p1, Vec3f p2, Vec3f p3) {
    return quad_scaled_jacobian(to_d(p0), to_d(p1), to_d(p2), to_d(p3)) < 0;
}

bool negative_scaled_jacobian(const QuadStore& s, uint32_t f) {
    const uint32_t* q = &s.he_vert[4 * f];
    return negative_scaled_jacobian(s.v_pos[q[0]], s.v_pos[q[1]], s.v_pos[q[2]], s.v_pos[q[3]]);
}

double signed_uv_area(const QuadStore& s, uint32_t f) {
    if (s.he_uv.empty()) return 0;
    double a = 0;
    for (uint32_t k = 0; k < 4; ++k) {
        const uint32_t i = s.he_uv[4 * f + k], j = s.he_uv[4 * f + ((k + 1) & 3)];
        if (i == kInvalid || j == kInvalid) return 0;
        a += double(s.uv[i].x) * s.uv[j].y - double(s.uv[j].x) * s.uv[i].y;
    }
    return 0.5 * a;
}

namespace {

Vec3f quad_normal(const QuadStore& s, uint32_t f) {
    const uint32_t* q = &s.he_vert[4 * f];
    const Vec3f p[4] = {s.v_pos[q[0]], s.v_pos[q[1]], s.v_pos[q[2]], s.v_pos[q[3]]};
    const V3 n = diagonal_normal(p);
    return {n.x, n.y, n.z};
}

}  // namespace

void trial_begin(const QuadStore& s, OpScratch& sc) {
    auto& t = sc.trial;
    t.f_slot.clear();
    t.v_saved.clear();
    t.active = true;
    t.doublet_loss = 0;
    t.removed_doublets.clear();
    t.faces.clear();
    t.he_vert.clear();
    t.he_twin.clear();
    t.he_uv.clear();
    t.he_nrm.clear();
    t.he_flags.clear();
    t.bad_before.clear();
    t.normal_before.clear();
    t.uv_area_before.clear();
    t.verts.clear();
    t.v_pos.clear();
    t.v_quadric.clear();
    t.v_out.clear();
    t.v_flags.clear();
    t.uv_size = s.uv.size();
    t.nrm_size = s.nrm.size();
    t.live_faces = s.live_faces;
    t.live_vertices = s.live_vertices;
    t.touched.clear();
}

void trial_save_face(const QuadStore& s, uint32_t f, OpScratch& sc) {
    auto& t = sc.trial;
    uint32_t& slot = t.f_slot[f];
    if (slot != 0) return;
    slot = uint32_t(t.faces.size()) + 1;
    t.faces.push_back(f);
    for (uint32_t k = 0; k < 4; ++k) {
        const uint32_t h = 4 * f + k;
        t.he_vert.push_back(s.he_vert[h]);
        t.he_twin.push_back(s.he_twin[h]);
        t.he_uv.push_back(s.he_uv.empty() ? kInvalid : s.he_uv[h]);
        t.he_nrm.push_back(s.he_nrm.empty() ? kInvalid : s.he_nrm[h]);
        t.he_flags.push_back(s.he_flags.empty() ? 0 : s.he_flags[h]);
    }
    const bool dead = s.face_dead(f);
    t.bad_before.push_back(dead ? 0 : uint8_t(negative_scaled_jacobian(s, f)));
    t.normal_before.push_back(dead ? Vec3f{0, 0, 0} : quad_normal(s, f));
    t.uv_area_before.push_back(dead ? 0.0f : float(signed_uv_area(s, f)));
}

void trial_save_star(const QuadStore& s, uint32_t v, OpScratch& sc) {
    auto& t = sc.trial;
    uint32_t& saved = t.v_saved[v];
    if (saved == 0) {
        saved = uint32_t(t.verts.size()) + 1;  // 1 + its index in verts / v_pos
        t.verts.push_back(v);
        t.v_pos.push_back(s.v_pos[v]);
        if (!s.v_quadric.empty()) t.v_quadric.push_back(v < s.v_quadric.size() ? s.v_quadric[v] : Quadric{});
        t.v_out.push_back(s.v_out[v]);
        t.v_flags.push_back(s.v_flags[v]);
    }
    s.for_each_outgoing(v, [&](uint32_t h) { trial_save_face(s, he_face(h), sc); });
}

void trial_note_merge(uint32_t kept, uint32_t gone, OpScratch& sc) {
    auto& t = sc.trial;
    const auto& slots = t.f_slot;  // const: look up without inserting
    const uint32_t k = slots[kept], g = slots[gone];
    if (k == 0 || g == 0) return;
    t.bad_before[k - 1] |= t.bad_before[g - 1];
}

bool seam_closed(const QuadStore& s, uint32_t f) {
    if (s.he_uv.empty() || s.he_flags.empty()) return false;
    for (uint32_t h = 4 * f; h < 4 * f + 4; ++h) {
        const uint32_t t = s.he_twin[h];
        if ((s.he_flags[h] & kHSeam) && t != kInvalid && !s.face_dead(he_face(t)) && !uv_sides_differ(s, h)) return true;
    }
    return false;
}

Reject trial_end(QuadStore& s, OpScratch& sc, bool keep_if_good) {
    auto& t = sc.trial;
    // 1. Judge every saved quad that is alive now.
    Reject r = Reject::none;
    for (size_t i = 0; i < t.faces.size() && r == Reject::none; ++i) {
        const uint32_t f = t.faces[i];
        if (s.face_dead(f) || t.he_vert[4 * i] == kInvalid) continue;
        if (!t.bad_before[i] && negative_scaled_jacobian(s, f)) r = Reject::normal_flip;
        const Vec3f n0 = t.normal_before[i], n1 = quad_normal(s, f);
        if (double(n0.x) * n1.x + double(n0.y) * n1.y + double(n0.z) * n1.z <= 0) r = Reject::normal_flip;
        const float a0 = t.uv_area_before[i];
        if (a0 != 0) {
            const double a1 = signed_uv_area(s, f);
            if ((a0 > 0 && a1 <= 0) || (a0 < 0 && a1 >= 0)) r = Reject::normal_flip;
        }
        if (r == Reject::none && seam_closed(s, f)) r = Reject::feature;
    }
    // 2. Put everything back.
    if (keep_if_good && r == Reject::none) {
        t.active = false;
        return r;
    }
    for (size_t i = 0; i < t.faces.size(); ++i) {
        const uint32_t f = t.faces[i];
        for (uint32_t k = 0; k < 4; ++k) {
            const uint32_t h = 4 * f + k;
            s.he_vert[h] = t.he_vert[4 * i + k];
            s.he_twin[h] = t.he_twin[4 * i + k];
            if (!s.he_uv.empty()) s.he_uv[h] = t.he_uv[4 * i + k];
            if (!s.he_nrm.empty()) s.he_nrm[h] = t.he_nrm[4 * i + k];
            if (!s.he_flags.empty()) s.he_flags[h] = t.he_flags[4 * i + k];
        }
    }
    for (size_t i = 0; i < t.verts.size(); ++i) {
        const uint32_t v = t.verts[i];
        s.v_pos[v] = t.v_pos[i];
        if (i < t.v_quadric.size() && v < s.v_quadric.size()) s.v_quadric[v] = t.v_quadric[i];
        s.v_out[v] = t.v_out[i];
        s.v_flags[v] = t.v_flags[i];
    }
    s.uv.resize(t.uv_size);
    s.nrm.resize(t.nrm_size);
    s.live_faces = t.live_faces;
    s.live_vertices = t.live_vertices;
    t.active = false;
    return r;
}

}  // namespace qlod
