// SPDX-License-Identifier: MIT
// Edge rotation (Tarini et al. 2010, Sec. 4 "edge rotation"; edge_rotate.h for the hexagon naming).
// Method: read the six boundary half-edges of the two quads (tail, twin, flags, corner attributes),
// write them back into the two slots in the rotated order, and let the two slots' corner-3 half-edges be
// the new diagonal (twins of each other). The legality test is local (distinct corners, new edge absent,
// valences), the geometric one is the trial application of ops.h plus a scaled-Jacobian floor.
#include "edge_rotate.h"

#include "metrics.h"
#include "rotation_deviation.h"

namespace qlod {
namespace {

// Is there an edge a-b? Both directions around a (a boundary vertex's last quad has its edge to the
// boundary neighbour only as the incoming half-edge).
bool joined(const QuadStore& s, uint32_t a, uint32_t b) {
    bool found = false;
    s.for_each_outgoing(a, [&](uint32_t h) {
        if (s.head(h) == b || s.he_vert[he_prev(h)] == b) found = true;
    });
    return found;
}

double sj(const QuadStore& s, uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    return quad_scaled_jacobian(to_d(s.v_pos[a]), to_d(s.v_pos[b]), to_d(s.v_pos[c]), to_d(s.v_pos[d]));
}

}  // namespace

bool edge_hexagon(const QuadStore& s, uint32_t h, Hexagon& x) {
    if (h >= s.num_halfedges() || s.face_dead(he_face(h))) return false;
    const uint32_t t = s.he_twin[h];
    if (t == kInvalid) return false;
    const uint32_t b[6] = {he_next(t), he_opp(t), he_prev(t), he_next(h), he_opp(h), he_prev(h)};
    for (int j = 0; j < 6; ++j) {
        x.he[j] = b[j];
        x.vert[j] = s.he_vert[b[j]];
    }
    return true;
}

int edge_rotation_gain(const QuadStore& s, uint32_t h, Rotation dir) {
    Hexagon x;
    if (!edge_hexagon(s, h, x)) return 0;
    const uint32_t st = uint32_t(dir);
    int before = 0, after = 0;
    auto add = [&](uint32_t v, int delta) {
        const int n = int(s.valence(v));
        const bool b = s.is_boundary_vertex(v);
        before += valence_energy(n, b);
        after += valence_energy(n + delta, b);
    };
    add(x.vert[0], -1);
    add(x.vert[3], -1);
    add(x.vert[st], +1);
    add(x.vert[st + 3], +1);
    return before - after;
}

Reject check_edge_rotation(QuadStore& s, uint32_t h, Rotation dir, OpScratch& sc, const RotationLimits& limits) {
    if (h >= s.num_halfedges() || s.face_dead(he_face(h))) return Reject::stale;
    if (s.he_twin[h] == kInvalid) return Reject::boundary;
    if (dir != Rotation::ccw && dir != Rotation::cw) return Reject::stale;
    Hexagon x;
    edge_hexagon(s, h, x);
    const uint32_t f1 = he_face(h), f2 = he_face(s.he_twin[h]);
    if (!s.he_flags.empty() && (s.he_flags[h] & (kHFeature | kHSeam | kHMaterial))) return Reject::feature;
    if (!s.f_material.empty() && s.f_material[f1] != s.f_material[f2]) return Reject::feature;
    for (uint32_t v : x.vert)
        if (s.v_flags[v] & kVLocked) return Reject::locked;
    for (int i = 0; i < 6; ++i)
        for (int j = i + 1; j < 6; ++j)
            if (x.vert[i] == x.vert[j]) return Reject::non_manifold;
    const uint32_t st = uint32_t(dir);
    const uint32_t a = x.vert[st], b = x.vert[st + 3];
    if (joined(s, a, b)) return Reject::link_condition;
    for (uint32_t v : {x.vert[0], x.vert[3]})
        if (int(s.valence(v)) - 1 < (s.is_boundary_vertex(v) ? 2 : 3)) return Reject::link_condition;

    // The two new quads' shape.
    const uint32_t* hv = x.vert;
    const double sja = sj(s, hv[st], hv[(st + 1) % 6], hv[(st + 2) % 6], hv[(st + 3) % 6]);
    const double sjb = sj(s, hv[(st + 3) % 6], hv[(st + 4) % 6], hv[(st + 5) % 6], hv[st]);
    if (sja < limits.min_sj || sjb < limits.min_sj) return Reject::normal_flip;

    // Trial application (ops.h): folds, negative scaled Jacobians and UV flips.
    trial_begin(s, sc);
    for (uint32_t v : x.vert) trial_save_star(s, v, sc);
    static thread_local Touched t;  // what the trial touched (not needed: the store is put back)
    t.clear();
    apply_edge_rotation(s, h, dir, t);
    if (const Reject why = trial_end(s, sc); why != Reject::none) return why;
    if (limits.max_deviation > 0 && edge_rotation_deviation(s, x, dir) > limits.max_deviation) return Reject::deviation;
    return Reject::none;
}

void apply_edge_rotation(QuadStore& s, uint32_t h, Rotation dir, Touched& touched) {
    Hexagon x;
    edge_hexagon(s, h, x);
    const uint32_t t = s.he_twin[h];
    const uint32_t f1 = he_face(h), f2 = he_face(t);
    const uint32_t st = uint32_t(dir);
    const bool flags = !s.he_flags.empty(), uvs = !s.he_uv.empty(), nrms = !s.he_nrm.empty();

    // 1. Read the six boundary half-edges.
    uint32_t twin[6], uv[6] = {}, nrm[6] = {};
    uint8_t fl[6] = {};
    for (int j = 0; j < 6; ++j) {
        twin[j] = s.he_twin[x.he[j]];
        if (flags) fl[j] = s.he_flags[x.he[j]];
        if (uvs) uv[j] = s.he_uv[x.he[j]];
        if (nrms) nrm[j] = s.he_nrm[x.he[j]];
    }
    const uint8_t diag_flags = flags ? s.he_flags[h] : 0;

    // 2. Write them back in the rotated order: slot positions 0..2 of F1 get B_st.., of F2 B_st+3...
    uint32_t pos[6];  // new half-edge of Bj
    for (uint32_t k = 0; k < 3; ++k) {
        pos[(st + k) % 6] = 4 * f1 + k;
        pos[(st + 3 + k) % 6] = 4 * f2 + k;
    }
    for (int j = 0; j < 6; ++j) {
        const uint32_t n = pos[j];
        s.he_vert[n] = x.vert[j];
        s.he_twin[n] = twin[j];
        if (twin[j] != kInvalid) s.he_twin[twin[j]] = n;
        if (flags) s.he_flags[n] = fl[j];
        if (uvs) s.he_uv[n] = uv[j];
        if (nrms) s.he_nrm[n] = nrm[j];
    }
    // 3. The new diagonal: F1's corner 3 runs hex[st+3] -> hex[st], F2's the other way; each new corner
    // takes the attributes of its vertex's (only) corner in the hexagon.
    const uint32_t a = st, b = (st + 3) % 6;
    const uint32_t d1 = 4 * f1 + 3, d2 = 4 * f2 + 3;
    s.he_vert[d1] = x.vert[b];
    s.he_vert[d2] = x.vert[a];
    s.he_twin[d1] = d2;
    s.he_twin[d2] = d1;
    if (flags) s.he_flags[d1] = s.he_flags[d2] = diag_flags;
    if (uvs) s.he_uv[d1] = uv[b], s.he_uv[d2] = uv[a];
    if (nrms) s.he_nrm[d1] = nrm[b], s.he_nrm[d2] = nrm[a];

    // 4. Outgoing half-edges.
    for (int j = 0; j < 6; ++j) relink_vertex(s, x.vert[j], pos[j]);
    for (int j = 0; j < 6; ++j) touched.vertices.push_back(x.vert[j]);
    touched.quads.push_back(f1);
    touched.quads.push_back(f2);
}

}  // namespace qlod
