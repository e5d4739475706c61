// SPDX-License-Identifier: MIT
// Doublet collapse (Daniels et al. 2008, Sec. 3.1, Fig. 3 g-l).
// Method: at an interior valence-2 vertex v with outgoing half-edges h1 (quad Q1 = v, x, w, y) and
// h2 = twin(prev(h1)) (quad Q2 = v, y, z, x), Q1's slot becomes the quad (z, x, w, y): the half-edge
// of v becomes z -> x (Q2's, with its twin), the half-edge y -> v becomes y -> z (Q2's, with its twin);
// Q2 and v die. x and y lose one edge each, so they may become doublets: the cascade re-examines them.
#include "doublet_collapse.h"

#include "quad_collapse.h"

namespace qlod {

bool is_doublet(const QuadStore& s, uint32_t v) {
    if (v >= s.num_vertices() || s.vertex_dead(v) || s.is_boundary_vertex(v)) return false;
    const uint32_t h1 = s.v_out[v];
    const uint32_t h2 = s.rotate_ccw(h1);
    return h2 != kInvalid && h2 != h1 && s.rotate_ccw(h2) == h1;
}

Reject check_doublet_collapse(const QuadStore& s, uint32_t v) {
    if (!is_doublet(s, v)) return Reject::not_doublet;
    if (s.v_flags[v] & kVLocked) return Reject::locked;
    if (s.v_flags[v] & kVCorner) return Reject::feature;
    const uint32_t h1 = s.v_out[v], h2 = s.rotate_ccw(h1);
    if (!s.he_flags.empty() && ((s.he_flags[h1] | s.he_flags[h2]) & kHFeature)) return Reject::feature;
    return check_doublet_shape(s, v);
}

Reject check_doublet_shape(const QuadStore& s, uint32_t v) {
    if (!is_doublet(s, v)) return Reject::not_doublet;
    const uint32_t h1 = s.v_out[v], h2 = s.rotate_ccw(h1);
    if (he_face(h1) == he_face(h2)) return Reject::non_manifold;
    const uint32_t w = s.he_vert[he_opp(h1)], z = s.he_vert[he_opp(h2)];
    if (w == z) return Reject::non_manifold;
    // The merged quad's four edges: x->w and w->y from Q1, y->z and z->x from Q2.
    const uint32_t t[4] = {s.he_twin[he_next(h1)], s.he_twin[he_opp(h1)], s.he_twin[he_next(h2)],
                           s.he_twin[he_opp(h2)]};
    if (t[0] != kInvalid && t[1] != kInvalid && t[2] != kInvalid && t[3] != kInvalid &&
        he_face(t[0]) == he_face(t[1]) && he_face(t[0]) == he_face(t[2]) && he_face(t[0]) == he_face(t[3]))
        return Reject::non_manifold;
    // No inverted quad (ops.h, trial application): the merged quad (z, x, w, y) may have a negative
    // scaled Jacobian only when one of the two did (on a flat doublet one always does: v's two corners
    // sum to 360 degrees).
    const uint32_t x = s.head(h1), y = s.he_vert[he_prev(h1)];
    if (negative_scaled_jacobian(s.v_pos[z], s.v_pos[x], s.v_pos[w], s.v_pos[y]) &&
        !negative_scaled_jacobian(s, he_face(h1)) && !negative_scaled_jacobian(s, he_face(h2)))
        return Reject::normal_flip;
    return Reject::none;
}

void apply_doublet_collapse(QuadStore& s, uint32_t v, Touched& touched) {
    const uint32_t h1 = s.v_out[v], h2 = s.rotate_ccw(h1);
    const uint32_t q1 = he_face(h1), q2 = he_face(h2);
    const uint32_t x = s.head(h1), w = s.he_vert[he_opp(h1)], y = s.he_vert[he_prev(h1)], z = s.he_vert[he_opp(h2)];
    const uint32_t hy = he_prev(h1);                       // y -> v, becomes y -> z
    const uint32_t g_yz = he_next(h2), g_zx = he_opp(h2);  // Q2's y -> z and z -> x
    const uint32_t t_yz = s.he_twin[g_yz], t_zx = s.he_twin[g_zx];

    // 1. h1 becomes z -> x, hy becomes y -> z, each with Q2's twin and corner attributes.
    s.he_vert[h1] = z;
    s.he_twin[h1] = t_zx;
    if (t_zx != kInvalid) s.he_twin[t_zx] = h1;
    s.he_twin[hy] = t_yz;
    if (t_yz != kInvalid) s.he_twin[t_yz] = hy;
    if (!s.he_flags.empty()) {
        s.he_flags[h1] = s.he_flags[g_zx];
        s.he_flags[hy] = s.he_flags[g_yz];
    }
    if (!s.he_uv.empty()) s.he_uv[h1] = s.he_uv[g_zx];
    if (!s.he_nrm.empty()) s.he_nrm[h1] = s.he_nrm[g_zx];

    // 2. Q2 and v die.
    s.kill_face(q2);
    s.kill_vertex(v);
    ++touched.removed_quads;
    ++touched.removed_vertices;

    // 3. x, y, z may have pointed into Q2.
    relink_vertex(s, x, he_next(h1));
    relink_vertex(s, y, hy);
    relink_vertex(s, z, h1);
    touched.vertices.push_back(x);
    touched.vertices.push_back(y);
    touched.vertices.push_back(z);
    touched.vertices.push_back(w);
    touched.quads.push_back(q1);
}

namespace {

// Calls f(neighbour) for every vertex joined to v by an edge, and g(quad) for every quad around v.
template <class F, class G>
void for_each_neighbour_and_quad(const QuadStore& s, uint32_t v, F&& f, G&& g) {
    uint32_t last = kInvalid;
    s.for_each_outgoing(v, [&](uint32_t h) {
        f(s.head(h));
        g(he_face(h));
        last = h;
    });
    if (s.is_boundary_vertex(v) && last != kInvalid) f(s.he_vert[he_prev(last)]);
}

}  // namespace

Reject check_feature_doublet(const QuadStore& s, uint32_t v, OpScratch& sc) {
    if (!is_doublet(s, v)) return Reject::not_doublet;
    if (s.v_flags[v] & kVLocked) return Reject::locked;
    if (s.v_flags[v] & kVCorner) return Reject::feature;
    const uint32_t h1 = s.v_out[v], h2 = s.rotate_ccw(h1);
    if (s.he_flags.empty() || !(s.he_flags[h1] & kHFeature) || !(s.he_flags[h2] & kHFeature)) return Reject::feature;
    const uint32_t q1 = he_face(h1), q2 = he_face(h2);
    if (q1 == q2) return Reject::non_manifold;
    const uint32_t x = s.head(h1), y = s.head(h2), w = s.he_vert[he_opp(h1)], z = s.he_vert[he_opp(h2)];
    if (w == z) return Reject::non_manifold;
    // w and z join v on the curve: they must be free to move there.
    for (uint32_t u : {w, z}) {
        if (s.v_flags[u] & kVLocked) return Reject::locked;
        if (s.v_flags[u] & (kVFeature | kVCorner)) return Reject::feature;
        if (s.is_boundary_vertex(u)) return Reject::boundary;
    }
    // Valences: x and y lose two edges each, the merged vertex has v(w) + v(z) - 2.
    for (uint32_t u : {x, y})
        if (s.valence(u) < 4) return Reject::link_condition;
    if (s.valence(w) + s.valence(z) < 5) return Reject::link_condition;
    // Link condition of merging w and z (the second of the two quad collapses): their common neighbours
    // are exactly v, x, y; they are not joined by an edge; no quad but q1, q2 holds both.
    sc.fit(s);
    sc.reserve_stamps(2);
    const uint32_t vs = sc.new_stamp(), fs = sc.new_stamp();
    for_each_neighbour_and_quad(s, w, [&](uint32_t n) { sc.v_mark[n] = vs; }, [&](uint32_t q) { sc.f_mark[q] = fs; });
    Reject r = Reject::none;
    for_each_neighbour_and_quad(
        s, z,
        [&](uint32_t n) {
            if (n == w || (sc.v_mark[n] == vs && n != v && n != x && n != y)) r = Reject::link_condition;
        },
        [&](uint32_t q) {
            if (q != q1 && q != q2 && sc.f_mark[q] == fs) r = Reject::link_condition;
        });
    return r;
}

void apply_feature_doublet(QuadStore& s, uint32_t v, Touched& touched, OpScratch& sc) {
    const uint32_t h1 = s.v_out[v], h2 = s.rotate_ccw(h1);
    const uint32_t q1 = he_face(h1), q2 = he_face(h2);
    const Vec3f p = s.v_pos[v];
    // Quad collapse of q1 merging v and w, then of q2 merging the result and z; both at v's place. The
    // diagonal of a quad collapse is named by its corner parity (corner k and k + 2).
    apply_quad_collapse(s, q1, (h1 & 3) & 1, p, touched, sc);
    // The first collapse left the merged vertex (v or w, whichever survived) at q2's corner h2 & 3.
    apply_quad_collapse(s, q2, (h2 & 3) & 1, p, touched, sc);
}

uint32_t collapse_doublets(QuadStore& s, const uint32_t* seeds, uint32_t n, Touched& touched, OpScratch& sc,
                           uint32_t* reject_counts) {
    auto& work = sc.a;
    work.assign(seeds, seeds + n);
    uint32_t removed = 0;
    while (!work.empty()) {
        const uint32_t v = work.back();
        work.pop_back();
        if (!is_doublet(s, v)) continue;
        Reject r = check_doublet_collapse(s, v);
        if (r == Reject::feature && check_feature_doublet(s, v, sc) == Reject::none) {
            // The synchronised collapse of the two quads along the feature (Fig. 3 j-l).
            const uint32_t h1 = s.v_out[v], h2 = s.rotate_ccw(h1);
            const uint32_t x = s.head(h1), y = s.head(h2);
            const bool own_trial = !sc.trial.active;  // a standalone cascade judges its own result
            if (own_trial) trial_begin(s, sc);
            for (uint32_t u : {v, x, y, s.he_vert[he_opp(h1)], s.he_vert[he_opp(h2)]}) trial_save_star(s, u, sc);
            const size_t mark = touched.vertices.size();
            apply_feature_doublet(s, v, touched, sc);
            if (own_trial && trial_end(s, sc, /*keep_if_good=*/true) != Reject::none) {
                touched.vertices.resize(mark);
                if (reject_counts) ++reject_counts[size_t(Reject::normal_flip)];
                continue;
            }
            ++removed;
            for (size_t i = mark; i < touched.vertices.size(); ++i) work.push_back(touched.vertices[i]);
            continue;
        }
        if (r != Reject::none) {
            if (reject_counts) ++reject_counts[size_t(r)];
            continue;
        }
        const uint32_t h1 = s.v_out[v];
        const uint32_t x = s.head(h1), y = s.he_vert[he_prev(h1)];
        if (sc.trial.active) {  // inside a trial application (ops.h): save what the removal writes
            const uint32_t h2 = s.rotate_ccw(h1);
            for (uint32_t u : {v, x, y, s.he_vert[he_opp(h2)]}) trial_save_star(s, u, sc);
            trial_note_merge(he_face(h1), he_face(h2), sc);
        }
        const uint32_t w = s.he_vert[he_opp(h1)], z = s.he_vert[he_opp(s.rotate_ccw(h1))];
        apply_doublet_collapse(s, v, touched);
        ++removed;
        if (sc.trial.active) sc.trial.removed_doublets.push_back(v);
        // x and y lost an edge; z and w (like x and y) have a new quad, which may make a doublet refused
        // for its shape acceptable now.
        work.push_back(z);
        work.push_back(w);
        work.push_back(x);
        work.push_back(y);
    }
    return removed;
}

}  // namespace qlod
