// SPDX-License-Identifier: MIT
// Feature-turn collapse (feature_turn_collapse.h): a curve that turns around one quad B at a
// valence-3 vertex w loses w and two edges. References: the feature rule of Daniels et al. 2008,
// Sec. 3.4 (feature vertices merge only along their curve, corners never move); the quad collapse of
// Sec. 3.1 and the doublet collapse of Fig. 3 g-i, which it chains.
// Method: (1) find B: the quad between w's two feature edges; (2) legality: flags, the link condition of
// B's diagonal u-x, the doublet w will be; (3) the exact test: apply for real with the doublet cascade,
// judge, put back (ops.h trial); (4) apply: quad collapse of u-x at target, then the doublet at w;
// (5) with relax, the free vertices around the merged one to their quadric's minimiser (quadric.h)
// pulled towards their neighbours' mean (a constrained Laplacian step, as in the smoothing, smooth.h).
#include "feature_turn_collapse.h"

#include <algorithm>

#include "doublet_collapse.h"
#include "link_condition.h"
#include "quad_collapse.h"
#include "quadric.h"

namespace qlod {

namespace {

bool feature_he(const QuadStore& s, uint32_t h) { return !s.he_flags.empty() && (s.he_flags[h] & kHFeature); }

bool same_place(Vec3f a, Vec3f b) { return a.x == b.x && a.y == b.y && a.z == b.z; }

// Stage 1: B's quad collapse, u and x become one (feature flags or-ed: a corner stays one), at target
// (apply_quad_collapse would put two feature vertices on the segment between them). Returns the survivor.
uint32_t merge_turn_ends(QuadStore& s, const FeatureTurn& t, Vec3f target, Touched& touched, OpScratch& sc) {
    const uint32_t survivor = quad_collapse_corners(s, t.b_quad, t.diag).a;
    apply_quad_collapse(s, t.b_quad, t.diag, target, touched, sc);
    s.v_pos[survivor] = target;
    return survivor;
}

// Stage 3 (with relax): the free vertices (no feature, boundary or lock) of the quads around the survivor
// m, in vertex order, each go to the minimiser of its own quadric pulled towards the mean of its edge
// neighbours (quadric.h minimize: the pull is the regularisation, a small share of the quadric's weight):
// on a flat part that is the umbrella centre dropped onto the plane, where the quadric is curved the
// vertex stays near its place. Inside a trial every moved vertex's star is saved first (the quads the
// operation wrote are saved already).
void relax_ring(QuadStore& s, uint32_t m, const TurnRelax& relax, OpScratch& sc) {
    auto& ring = sc.d;
    ring.clear();
    if (s.v_quadric.size() != s.num_vertices()) return;
    s.for_each_outgoing(m, [&](uint32_t h) {
        for (uint32_t k = 1; k < 4; ++k) ring.push_back(s.he_vert[(h & ~3u) | ((h + k) & 3u)]);
    });
    std::sort(ring.begin(), ring.end());
    ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
    for (uint32_t v : ring) {
        if (s.v_flags[v] & (kVFeature | kVCorner | kVBoundary | kVLocked | kVDead)) continue;
        Vec3d c{0, 0, 0};
        uint32_t k = 0;
        s.for_each_outgoing(v, [&](uint32_t h) {
            c += to_d(s.v_pos[s.head(h)]);
            ++k;
        });
        if (k == 0) continue;
        Vec3d p;
        const QuadricD q = vertex_quadric(s, *relax.frame, v);
        if (!minimize(q, relax.frame->to_local(to_f(c * (1.0 / k))), 0, *relax.quadric, p)) continue;
        if (sc.trial.active) trial_save_star(s, v, sc);  // saves the quadric too
        s.v_pos[v] = relax.frame->to_world(p);
        set_vertex_quadric(s, *relax.frame, v, q);  // about its new place
    }
}

}  // namespace

FeatureTurn find_feature_turn(const QuadStore& s, uint32_t w) {
    FeatureTurn t;
    if (w >= s.num_vertices() || s.vertex_dead(w) || s.v_out[w] == kInvalid) return t;
    if ((s.v_flags[w] & (kVFeature | kVCorner)) != kVFeature || s.is_boundary_vertex(w)) return t;
    uint32_t out[3], n = 0, nfeat = 0;
    bool more = false;
    s.for_each_outgoing(w, [&](uint32_t h) {
        if (n < 3) out[n] = h;
        more = more || n >= 3;
        ++n;
        nfeat += feature_he(s, h);
    });
    if (more || n != 3 || nfeat != 2) return t;
    for (uint32_t i = 0; i < 3; ++i) {
        const uint32_t h = out[i], g = s.rotate_ccw(h);  // face(h) lies between h and g
        if (!feature_he(s, h) || !feature_he(s, g)) continue;
        t.b_quad = he_face(h);
        t.h = h;
        t.w = w;
        t.u = s.head(h);
        t.x = s.he_vert[he_prev(h)];
        t.b = s.he_vert[he_opp(h)];
        t.q = s.head(out[(i + 2) % 3]);  // the third edge: the one before h
        t.diag = he_corner(he_next(h)) & 1;
        return t;
    }
    return t;
}

Reject check_feature_turn(QuadStore& s, uint32_t w, Vec3f target, OpScratch& sc, const TurnRelax* relax) {
    const FeatureTurn t = find_feature_turn(s, w);
    if (t.b_quad == kInvalid) return Reject::stale;
    const uint8_t fu = s.v_flags[t.u], fx = s.v_flags[t.x];
    if ((fu | fx | s.v_flags[w] | s.v_flags[t.b]) & kVLocked) return Reject::locked;
    if ((fu & kVCorner) && (fx & kVCorner)) return Reject::feature;
    if ((fu | fx) & kVBoundary) return Reject::boundary;
    // The merged vertex stays on the curve: at the corner, or at u, w or x.
    if (fu & kVCorner) {
        if (!same_place(target, s.v_pos[t.u])) return Reject::feature;
    } else if (fx & kVCorner) {
        if (!same_place(target, s.v_pos[t.x])) return Reject::feature;
    } else if (!same_place(target, s.v_pos[t.u]) && !same_place(target, s.v_pos[t.w]) &&
               !same_place(target, s.v_pos[t.x])) {
        return Reject::feature;
    }
    // u-b and x-b become one edge: not two feature edges.
    const uint32_t ub = he_next(t.h), bx = he_opp(t.h);
    if (feature_he(s, ub) && feature_he(s, bx)) return Reject::feature;
    if (Reject r = link_condition_diagonal(s, t.b_quad, t.diag, sc); r != Reject::none) return r;
    // The merged vertex: v(u) + v(x) - 2 after B, one less after the doublet at w; b loses one (a doublet
    // then, when interior of valence 3: the cascade removes it).
    if (s.valence(t.u) + s.valence(t.x) - 3 <= 2) return Reject::link_condition;

    // The exact test (ops.h, trial application): apply, run the doublet cascade, judge, put back.
    trial_begin(s, sc);
    for (uint32_t v : {t.u, t.x, w, t.b, t.q}) trial_save_star(s, v, sc);
    s.for_each_outgoing(w, [&](uint32_t h) {  // the doublet's far corners (c, d) are relinked too
        if (he_face(h) != t.b_quad) trial_save_star(s, s.he_vert[he_opp(h)], sc);
    });
    Touched& tt = sc.trial.touched;
    const uint32_t m = merge_turn_ends(s, t, target, tt, sc);
    const Reject shape = check_doublet_shape(s, w);  // normal_flip is trial_end's to judge (merge noted)
    if (shape != Reject::none && shape != Reject::normal_flip) {
        trial_end(s, sc);
        return shape;
    }
    const uint32_t h1 = s.v_out[w];
    trial_note_merge(he_face(h1), he_face(s.rotate_ccw(h1)), sc);
    apply_doublet_collapse(s, w, tt);
    if (relax) relax_ring(s, m, *relax, sc);
    collapse_doublets(s, tt.vertices.data(), uint32_t(tt.vertices.size()), tt, sc);
    bool doublet_left = false;
    for (uint32_t v : tt.vertices) doublet_left = doublet_left || is_doublet(s, v);
    const Reject verdict = trial_end(s, sc);
    return verdict == Reject::none && doublet_left ? Reject::feature : verdict;
}

uint32_t apply_feature_turn(QuadStore& s, uint32_t w, Vec3f target, Touched& touched, OpScratch& sc,
                            const TurnRelax* relax) {
    const FeatureTurn t = find_feature_turn(s, w);
    const uint32_t survivor = merge_turn_ends(s, t, target, touched, sc);
    // 2. w is now a doublet (edges w - survivor, the curve's stub, and w - q): it goes with the stub.
    apply_doublet_collapse(s, w, touched);
    // 3. With relax, the free vertices around the survivor move as far as their quadrics allow.
    if (relax) {
        relax_ring(s, survivor, *relax, sc);
        for (uint32_t v : sc.d) touched.vertices.push_back(v);
    }
    return survivor;
}

}  // namespace qlod
