// SPDX-License-Identifier: MIT
// Quadrilateral collapse (Daniels et al. 2008, Sec. 3.1 and "Topology Preservation"; Kinney 1997).
// Method: quad f = (a, b, c, d) seen as triangles abc and acd sharing the diagonal ac; collapsing ac is a
// triangle edge collapse, so its link condition is the triangle one (link_condition_diagonal). Apply:
// relabel c's corners to a, glue twin(ab) to twin(cb) and twin(ad) to twin(cd), kill f and c. The two
// poly-chords through f swap their connectivity there (the driver re-traces them lazily).
#include "quad_collapse.h"

#include "doublet_collapse.h"
#include "feature_curves.h"
#include "link_condition.h"

namespace qlod {

Reject check_quad_collapse(QuadStore& s, uint32_t f, uint32_t diag, Vec3f target, OpScratch& sc) {
    if (f >= s.num_faces() || s.face_dead(f) || diag > 1) return Reject::stale;
    const QuadCorners q = quad_collapse_corners(s, f, diag);
    const Vec3f asked = target;
    const uint32_t ac[2] = {q.a, q.c};
    target = feature_constrained_position(s, ac, 2, target);
    const uint8_t fa = s.v_flags[q.a], fc = s.v_flags[q.c];
    if ((fa | fc) & kVLocked) return Reject::locked;
    // Two feature vertices (corners are feature vertices too) are never joined by the diagonal, so they
    // never merge; a corner absorbs a non-feature vertex in place (feature_constrained_position).
    if ((fa & kVFeature) && (fc & kVFeature)) return Reject::feature;
    const bool ba = fa & kVBoundary, bc = fc & kVBoundary;
    if (ba && bc) return Reject::boundary;

    if (Reject r = link_condition_diagonal(s, f, diag, sc); r != Reject::none) return r;

    // b and d lose one edge: at interior valence 3 they become doublets (removed right after).
    const bool doublet_b = !s.is_boundary_vertex(q.b) && s.valence(q.b) <= 3;
    const bool doublet_d = !s.is_boundary_vertex(q.d) && s.valence(q.d) <= 3;

    // A merged interior vertex left at valence 2 after the doublets at b and d would start a cascade
    // that ends in two quads glued on all four edges (the cube).
    if (!ba && !bc && int32_t(s.valence(q.a) + s.valence(q.c)) - 2 - doublet_b - doublet_d <= 2)
        return Reject::link_condition;

    // No surviving quad around a or c may fold with the merged vertex at target. The corner of a coming
    // doublet is not tested (it cannot be convex); the quad its removal leaves is tested instead.
    auto moved = [&](uint32_t v) { return (v == q.a || v == q.c) ? target : s.v_pos[v]; };
    Reject r = Reject::none;
    auto test = [&](uint32_t h) {
        const uint32_t g = he_face(h);
        if (g == f || r != Reject::none) return;
        Vec3f before[4], after[4];
        uint32_t skip = 0;
        for (uint32_t k = 0; k < 4; ++k) {
            const uint32_t v = s.he_vert[4 * g + k];
            before[k] = s.v_pos[v];
            after[k] = moved(v);
            if ((v == q.b && doublet_b) || (v == q.d && doublet_d)) skip |= 1u << k;
        }
        if (quad_folds(before, after, skip)) r = Reject::normal_flip;
    };
    s.for_each_outgoing(q.a, test);
    s.for_each_outgoing(q.c, test);
    auto test_doublet = [&](uint32_t v) {
        // v's two outgoing half-edges outside f: quads (v, x, w, y) and (v, y, z, x) become (x, w, y, z).
        uint32_t g[2], n = 0;
        s.for_each_outgoing(v, [&](uint32_t h) {
            if (he_face(h) != f && n < 2) g[n++] = h;
        });
        if (n != 2 || r != Reject::none) return;
        const uint32_t quad[4] = {s.head(g[0]), s.he_vert[he_opp(g[0])], s.he_vert[he_prev(g[0])], s.he_vert[he_opp(g[1])]};
        Vec3f before[4], after[4];
        for (uint32_t k = 0; k < 4; ++k) {
            before[k] = s.v_pos[s.he_vert[4 * he_face(g[0]) + k]];
            after[k] = moved(quad[k]);
        }
        if (quad_folds(before, after)) r = Reject::normal_flip;
    };
    if (doublet_b) test_doublet(q.b);
    if (doublet_d) test_doublet(q.d);
    if (r != Reject::none) return r;

    // The exact test (ops.h, trial application): apply, run the doublet cascade, judge, put back.
    trial_begin(s, sc);
    for (uint32_t v : {q.a, q.b, q.c, q.d}) trial_save_star(s, v, sc);
    Touched& t = sc.trial.touched;
    apply_quad_collapse(s, f, diag, asked, t, sc);
    collapse_doublets(s, t.vertices.data(), uint32_t(t.vertices.size()), t, sc);
    // A doublet the cascade could not remove (along a feature whose synchronised collapse is refused)
    // would stay in the level: refused.
    bool doublet_left = false;
    for (uint32_t v : t.vertices) doublet_left = doublet_left || is_doublet(s, v);
    const Reject verdict = trial_end(s, sc);
    return verdict == Reject::none && doublet_left ? Reject::feature : verdict;
}

void apply_quad_collapse(QuadStore& s, uint32_t f, uint32_t diag, Vec3f target, Touched& touched, OpScratch& sc) {
    const uint32_t h0 = 4 * f + diag, h1 = he_next(h0), h2 = he_opp(h0), h3 = he_prev(h0);
    const QuadCorners q = quad_collapse_corners(s, f, diag);
    const uint32_t ac[2] = {q.a, q.c};
    target = feature_constrained_position(s, ac, 2, target);  // a feature vertex keeps its place

    // 1. Corners of a, then of c (old orbits), for the attributes; c's corners move to a.
    auto& corners = sc.b;
    auto& member = sc.c;
    corners.clear();
    member.clear();
    s.for_each_outgoing(q.a, [&](uint32_t h) {
        if (he_face(h) != f) corners.push_back(h), member.push_back(0);
    });
    const size_t from_c = corners.size();
    s.for_each_outgoing(q.c, [&](uint32_t h) {
        if (he_face(h) != f) corners.push_back(h), member.push_back(1);
    });
    blend_corner_attributes(s, corners, member, &f, 1, target);
    for (size_t i = from_c; i < corners.size(); ++i) s.he_vert[corners[i]] = q.a;

    // 2. Glue ab to cb and ad to cd across the dying quad.
    const bool flags_on = !s.he_flags.empty();
    auto glue = [&](uint32_t x, uint32_t y) {  // half-edges of f whose outer twins become one edge
        const uint32_t tx = s.he_twin[x], ty = s.he_twin[y];
        if (tx != kInvalid) s.he_twin[tx] = ty;
        if (ty != kInvalid) s.he_twin[ty] = tx;
        if (flags_on) {
            const uint8_t fl = uint8_t(s.he_flags[x] | s.he_flags[y]);
            if (tx != kInvalid) s.he_flags[tx] |= fl;
            if (ty != kInvalid) s.he_flags[ty] |= fl;
        }
        return tx != kInvalid ? tx : ty;  // a surviving half-edge of that edge
    };
    const uint32_t e_b = glue(h0, h1);  // a surviving half-edge of the merged edge a-b
    const uint32_t e_d = glue(h2, h3);  // a surviving half-edge of the merged edge a-d

    // 3. Kill f and c; a takes c's feature flags and goes to target.
    s.kill_face(f);
    s.v_flags[q.a] |= uint8_t(s.v_flags[q.c] & (kVFeature | kVCorner));
    s.kill_vertex(q.c);
    s.v_pos[q.a] = target;
    ++touched.removed_quads;
    ++touched.removed_vertices;

    // 4. Outgoing half-edges: any surviving one of each vertex, then relink_vertex.
    auto leaving = [&](uint32_t e, uint32_t v) { return s.he_vert[e] == v ? e : he_next(e); };
    relink_vertex(s, q.a, corners[0]);
    relink_vertex(s, q.b, leaving(e_b, q.b));
    relink_vertex(s, q.d, leaving(e_d, q.d));

    touched.vertices.push_back(q.a);
    touched.vertices.push_back(q.b);
    touched.vertices.push_back(q.d);
    s.for_each_outgoing(q.a, [&](uint32_t h) { touched.quads.push_back(he_face(h)); });
}

}  // namespace qlod
