// SPDX-License-Identifier: MIT
// Vertex rotation (Tarini et al. 2010, Sec. 4 "vertex rotation"; vertex_rotate.h for the naming).
// Method: read v's k quads (spokes h_i, ring half-edges n_i -> d_i and d_i -> n_i+1 with their twins,
// flags and corner attributes), then rewrite each slot Q_i as (v, d_i-1, n_i, d_i): the two ring
// half-edges keep their data, the spokes are new and pair up between consecutive slots. Valences up to
// kMaxValence (fixed buffers, no allocation).
#include "vertex_rotate.h"

#include "edge_rotate.h"
#include "metrics.h"
#include "rotation_deviation.h"

namespace qlod {
namespace {

constexpr uint32_t kMaxValence = 16;

// v's outgoing half-edges counter-clockwise; 0 when v is not interior or its valence exceeds the buffer.
uint32_t spokes(const QuadStore& s, uint32_t v, uint32_t* h) {
    if (v >= s.num_vertices() || s.vertex_dead(v) || s.is_boundary_vertex(v)) return 0;
    uint32_t k = 0;
    bool over = false;
    s.for_each_outgoing(v, [&](uint32_t e) {
        if (k < kMaxValence) h[k++] = e;
        else over = true;
    });
    return over ? 0 : k;
}

bool joined(const QuadStore& s, uint32_t a, uint32_t b) {
    bool found = false;
    s.for_each_outgoing(a, [&](uint32_t h) {
        if (s.head(h) == b || s.he_vert[he_prev(h)] == b) found = true;
    });
    return found;
}

}  // namespace

int vertex_rotation_gain(const QuadStore& s, uint32_t v) {
    uint32_t h[kMaxValence];
    const uint32_t k = spokes(s, v, h);
    if (k < 3) return 0;
    int before = 0, after = 0;
    auto add = [&](uint32_t u, int delta) {
        const int n = int(s.valence(u));
        const bool b = s.is_boundary_vertex(u);
        before += valence_energy(n, b);
        after += valence_energy(n + delta, b);
    };
    for (uint32_t i = 0; i < k; ++i) {
        add(s.head(h[i]), -1);
        add(s.he_vert[he_opp(h[i])], +1);
    }
    return before - after;
}

Reject check_vertex_rotation(QuadStore& s, uint32_t v, OpScratch& sc, const RotationLimits& limits) {
    if (v >= s.num_vertices() || s.vertex_dead(v)) return Reject::stale;
    if (s.is_boundary_vertex(v)) return Reject::boundary;
    if (s.v_flags[v] & (kVFeature | kVCorner)) return Reject::feature;
    if (s.v_flags[v] & kVLocked) return Reject::locked;
    uint32_t h[kMaxValence];
    const uint32_t k = spokes(s, v, h);
    if (k == 0) return Reject::too_long;
    if (k < 3) return Reject::non_manifold;
    for (uint32_t i = 0; i < k; ++i) {
        if (!s.he_flags.empty() && (s.he_flags[h[i]] & (kHFeature | kHSeam | kHMaterial))) return Reject::feature;
        if (!s.f_material.empty() && s.f_material[he_face(h[i])] != s.f_material[he_face(h[0])]) return Reject::feature;
    }
    // Ring: n_i, d_i distinct, none is v, none locked.
    uint32_t ring[2 * kMaxValence];
    for (uint32_t i = 0; i < k; ++i) {
        ring[2 * i] = s.head(h[i]);
        ring[2 * i + 1] = s.he_vert[he_opp(h[i])];
    }
    for (uint32_t i = 0; i < 2 * k; ++i) {
        if (ring[i] == v) return Reject::non_manifold;
        if (s.v_flags[ring[i]] & kVLocked) return Reject::locked;
        for (uint32_t j = i + 1; j < 2 * k; ++j)
            if (ring[i] == ring[j]) return Reject::non_manifold;
    }
    for (uint32_t i = 0; i < k; ++i) {
        const uint32_t n = ring[2 * i], d = ring[2 * i + 1];
        if (int(s.valence(n)) - 1 < (s.is_boundary_vertex(n) ? 2 : 3)) return Reject::link_condition;
        if (joined(s, v, d)) return Reject::link_condition;
    }
    // The new quads' shape: (v, d_i-1, n_i, d_i).
    const Vec3d pv = to_d(s.v_pos[v]);
    for (uint32_t i = 0; i < k; ++i) {
        const uint32_t dp = ring[(2 * i + 2 * k - 1) % (2 * k)];
        const double q = quad_scaled_jacobian(pv, to_d(s.v_pos[dp]), to_d(s.v_pos[ring[2 * i]]),
                                              to_d(s.v_pos[ring[2 * i + 1]]));
        if (q < limits.min_sj) return Reject::normal_flip;
    }
    // Trial application (ops.h): folds, negative scaled Jacobians and UV flips.
    trial_begin(s, sc);
    trial_save_star(s, v, sc);
    for (uint32_t i = 0; i < 2 * k; ++i) trial_save_star(s, ring[i], sc);
    static thread_local Touched t;  // what the trial touched (not needed: the store is put back)
    t.clear();
    apply_vertex_rotation(s, v, t);
    if (const Reject why = trial_end(s, sc); why != Reject::none) return why;
    if (limits.max_deviation > 0 && vertex_rotation_deviation(s, v) > limits.max_deviation) return Reject::deviation;
    return Reject::none;
}

void apply_vertex_rotation(QuadStore& s, uint32_t v, Touched& touched) {
    uint32_t h[kMaxValence];
    const uint32_t k = spokes(s, v, h);
    const bool flags = !s.he_flags.empty(), uvs = !s.he_uv.empty(), nrms = !s.he_nrm.empty();
    // Per quad i: ring half-edges r0 = n_i -> d_i, r1 = d_i -> n_i+1 (twin, flags, attributes), v's corner.
    struct Half {
        uint32_t vert, twin, uv, nrm;
        uint8_t flags;
    };
    Half r0[kMaxValence], r1[kMaxValence];
    uint32_t v_uv[kMaxValence] = {}, v_nrm[kMaxValence] = {};
    uint8_t spoke_flags = flags ? s.he_flags[h[0]] : 0;
    auto read = [&](uint32_t e) {
        return Half{s.he_vert[e], s.he_twin[e], uvs ? s.he_uv[e] : 0u, nrms ? s.he_nrm[e] : 0u,
                    flags ? s.he_flags[e] : uint8_t(0)};
    };
    for (uint32_t i = 0; i < k; ++i) {
        r0[i] = read(he_next(h[i]));
        r1[i] = read(he_opp(h[i]));
        if (uvs) v_uv[i] = s.he_uv[h[i]];
        if (nrms) v_nrm[i] = s.he_nrm[h[i]];
    }
    auto write = [&](uint32_t e, const Half& x) {
        s.he_vert[e] = x.vert;
        s.he_twin[e] = x.twin;
        if (x.twin != kInvalid) s.he_twin[x.twin] = e;
        if (flags) s.he_flags[e] = x.flags;
        if (uvs) s.he_uv[e] = x.uv;
        if (nrms) s.he_nrm[e] = x.nrm;
    };
    // Slot i = face of h_i becomes (v, d_i-1, n_i, d_i).
    for (uint32_t i = 0; i < k; ++i) {
        const uint32_t f = he_face(h[i]), p = (i + k - 1) % k, nx = (i + 1) % k;
        const Half& prev_r1 = r1[p];  // d_i-1 -> n_i
        // Corner 0: v -> d_i-1, twin: corner 3 of slot i-1 (d_i-1 -> v).
        write(4 * f + 0, Half{v, 4 * he_face(h[p]) + 3, v_uv[i], v_nrm[i], spoke_flags});
        write(4 * f + 1, prev_r1);
        write(4 * f + 2, r0[i]);
        // Corner 3: d_i -> v, twin: corner 0 of slot i+1; d_i's corner takes its old corner's attributes.
        write(4 * f + 3, Half{r1[i].vert, 4 * he_face(h[nx]) + 0, r1[i].uv, r1[i].nrm, spoke_flags});
    }
    relink_vertex(s, v, 4 * he_face(h[0]));
    for (uint32_t i = 0; i < k; ++i) {
        const uint32_t f = he_face(h[i]);
        relink_vertex(s, r0[i].vert, 4 * f + 2);  // n_i
        relink_vertex(s, r1[i].vert, 4 * f + 3);  // d_i
    }
    touched.vertices.push_back(v);
    for (uint32_t i = 0; i < k; ++i) {
        touched.vertices.push_back(r0[i].vert);
        touched.vertices.push_back(r1[i].vert);
        touched.quads.push_back(he_face(h[i]));
    }
}

}  // namespace qlod
