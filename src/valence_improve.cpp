// SPDX-License-Identifier: MIT
// Valence improvement by edge and vertex rotations (Tarini et al. 2010; valence_improve.h).
// Method: a work list of vertices; around each, every candidate rotation is scored from the signed
// valence deviations of the vertices it changes, and the paying ones are checked and applied.
#include "valence_improve.h"

#include <algorithm>
#include <vector>

#include "edge_rotate.h"
#include "vertex_rotate.h"

namespace qlod {
namespace {

int deviation(const QuadStore& s, uint32_t v) {
    return int(s.valence(v)) - (s.is_boundary_vertex(v) ? 3 : 4);
}

// Energy gain and change of the irregular count of moving vertices' valences by delta.
struct Score {
    int gain = 0;       // energy before - after
    int irregular = 0;  // irregular after - before
    void add(int d, int delta) {
        gain += d * d - (d + delta) * (d + delta);
        irregular += int(d + delta != 0) - int(d != 0);
    }
};

// An edge rotation's score: its ends u, w lose one edge each, the corners a, b it turns to gain one.
Score edge_score(int du, int dw, int da, int db) {
    Score sc;
    sc.add(du, -1);
    sc.add(dw, -1);
    sc.add(da, +1);
    sc.add(db, +1);
    return sc;
}

class Improver {
public:
    Improver(QuadStore& s, const ValenceImproveSettings& cfg, OpScratch& sc, Touched& t, ValenceImproveStats& st)
        : s_(s), cfg_(cfg), sc_(sc), touched_(t), st_(st) {}

    // Every live quad once: its edges (from the half-edge below its twin) and the corners whose v_out
    // lies in it (every vertex once); what a rotation changes goes to the work list, emptied by run().
    uint64_t sweep() {
        uint64_t applied = 0;
        for (uint32_t f = 0; f < s_.num_faces() && applied < cfg_.max_ops; ++f) {
            if (s_.face_dead(f)) continue;
            for (uint32_t k = 0; k < 4 && applied < cfg_.max_ops; ++k) {
                const uint32_t h = 4 * f + k;
                bool changed = false;
                if (cfg_.edge_rotations && s_.he_twin[h] != kInvalid && h < s_.he_twin[h]) changed = try_edge(h);
                const uint32_t v = s_.he_vert[h];
                if (!changed && cfg_.vertex_rotations && s_.v_out[v] == h) changed = try_vertex(v);
                if (changed) {
                    ++applied;
                    applied += run(touched_.vertices.data() + mark_, uint32_t(touched_.vertices.size() - mark_),
                                   cfg_.max_ops - applied);
                }
            }
        }
        return applied;
    }

    // One sweep of pair moves (valence_improve.h) over the critical vertices in index order; returns the
    // rotations applied (each kept move is two, plus what the work list then finds).
    uint64_t pair_sweep(uint64_t max_ops) {
        uint64_t applied = 0;
        for (uint32_t v = 0; v < s_.num_vertices() && applied < max_ops; ++v) {
            if (s_.vertex_dead(v) || s_.v_out[v] == kInvalid || deviation(s_, v) == 0) continue;
            uint32_t quads[32], nq = 0;
            s_.for_each_outgoing(v, [&](uint32_t h) {
                if (nq < 32) quads[nq++] = he_face(h);
            });
            bool moved = false;
            for (uint32_t i = 0; i < nq && !moved; ++i) {
                if (s_.face_dead(quads[i])) continue;
                for (uint32_t k = 0; k < 4 && !moved; ++k) moved = try_pair_move(4 * quads[i] + k);
            }
            if (moved) {
                applied += 2;
                applied += run(touched_.vertices.data() + mark_, uint32_t(touched_.vertices.size() - mark_),
                               max_ops - std::min(max_ops, applied));
            }
        }
        return applied;
    }

    uint64_t run(const uint32_t* seeds, uint32_t n, uint64_t max_ops) {
        static thread_local std::vector<uint32_t> work;
        work.assign(seeds, seeds + n);
        uint64_t applied = 0;
        while (!work.empty() && applied < max_ops) {
            const uint32_t v = work.back();
            work.pop_back();
            if (try_around(v)) {
                ++applied;
                work.push_back(v);  // look again around v
                for (size_t j = mark_; j < touched_.vertices.size(); ++j) work.push_back(touched_.vertices[j]);
            }
        }
        return applied;
    }

private:
    bool try_edge(uint32_t h) {
        // One half-edge per edge (a rotation is the same seen from either quad).
        if (s_.he_twin[h] == kInvalid) return false;
        if (s_.he_twin[h] < h) h = s_.he_twin[h];
        Hexagon x;
        if (!edge_hexagon(s_, h, x)) return false;
        const int du = deviation(s_, x.vert[0]), dw = deviation(s_, x.vert[3]);
        if (du + dw < 1) return false;  // the corners' deviations are >= -1: no gain possible
        for (Rotation r : {Rotation::ccw, Rotation::cw}) {
            const uint32_t st = uint32_t(r);
            const int da = deviation(s_, x.vert[st]), db = deviation(s_, x.vert[st + 3]);
            if (du + dw - da - db < 3) continue;  // no gain (valence_improve.h)
            const Score sc = edge_score(du, dw, da, db);
            if (sc.gain <= 0 || (cfg_.keep_irregular && sc.irregular > 0)) continue;
            if (const Reject why = check_edge_rotation(s_, h, r, sc_, {cfg_.min_sj, cfg_.max_deviation});
                why != Reject::none) {
                ++st_.refused[size_t(why)];
                continue;
            }
            mark_ = touched_.vertices.size();
            apply_edge_rotation(s_, h, r, touched_);
            ++st_.edge_rotations;
            st_.energy_gain += sc.gain;
            return true;
        }
        return false;
    }

    // A neutral edge rotation of h that moves a 3/5 pair, kept when a paying rotation around its corners
    // follows; else rotated back. True when kept (mark_ then covers both rotations' touched vertices).
    bool try_pair_move(uint32_t h) {
        if (s_.he_twin[h] == kInvalid) return false;
        if (s_.he_twin[h] < h) h = s_.he_twin[h];
        Hexagon x;
        if (!edge_hexagon(s_, h, x)) return false;
        const int du = deviation(s_, x.vert[0]), dw = deviation(s_, x.vert[3]);
        for (Rotation r : {Rotation::ccw, Rotation::cw}) {
            const uint32_t st = uint32_t(r);
            const int da = deviation(s_, x.vert[st]), db = deviation(s_, x.vert[st + 3]);
            const bool plus = du == 1 || dw == 1 || da == 1 || db == 1;
            const bool minus = du == -1 || dw == -1 || da == -1 || db == -1;
            if (!plus || !minus) continue;
            const Score sc = edge_score(du, dw, da, db);
            if (sc.gain != 0 || sc.irregular > 0) continue;
            if (check_edge_rotation(s_, h, r, sc_, {cfg_.min_sj, cfg_.max_deviation}) != Reject::none) continue;
            const size_t mark = touched_.vertices.size();
            const uint32_t f1 = he_face(h);
            apply_edge_rotation(s_, h, r, touched_);
            // The six corners, copied: a following rotation appends to touched_.
            uint32_t corners[6];
            for (int j = 0; j < 6; ++j) corners[j] = x.vert[j];
            const ValenceImproveStats before = st_;
            bool paid = false;
            for (int j = 0; j < 6 && !paid; ++j) paid = try_around(corners[j]);
            if (paid) {
                mark_ = mark;
                ++st_.edge_rotations;
                ++st_.pair_moves;
                return true;
            }
            st_ = before;  // the refusals counted while looking are not the sweep's
            // Back: the new edge is F1's corner 3 (edge_rotate.h); the opposite rotation restores the pair.
            apply_edge_rotation(s_, 4 * f1 + 3, r == Rotation::ccw ? Rotation::cw : Rotation::ccw, touched_);
            return false;
        }
        return false;
    }

    // The rotations around one vertex (the quads around it copied first: a rotation rewrites them), edges
    // then corners of each quad; true when one was applied.
    bool try_around(uint32_t v) {
        if (v >= s_.num_vertices() || s_.vertex_dead(v)) return false;
        uint32_t quads[32], nq = 0;
        s_.for_each_outgoing(v, [&](uint32_t h) {
            if (nq < 32) quads[nq++] = he_face(h);
        });
        for (uint32_t i = 0; i < nq; ++i) {
            const uint32_t f = quads[i];
            if (s_.face_dead(f)) continue;
            if (cfg_.edge_rotations)
                for (uint32_t k = 0; k < 4; ++k)
                    if (try_edge(4 * f + k)) return true;
            if (cfg_.vertex_rotations)
                for (uint32_t k = 0; k < 4; ++k)
                    if (try_vertex(s_.he_vert[4 * f + k])) return true;
        }
        return false;
    }

    bool try_vertex(uint32_t v) {
        if (s_.is_boundary_vertex(v) || (s_.v_flags[v] & (kVFeature | kVCorner | kVLocked))) return false;
        int sum_n = 0;
        s_.for_each_outgoing(v, [&](uint32_t h) { sum_n += deviation(s_, s_.head(h)); });
        if (sum_n < 1) return false;  // the far corners' deviations are >= -1: no gain possible
        Score sc;
        int sum = 0, k = 0;
        s_.for_each_outgoing(v, [&](uint32_t h) {
            const int dn = deviation(s_, s_.head(h)), dd = deviation(s_, s_.he_vert[he_opp(h)]);
            sum += dn - dd;
            sc.add(dn, -1);
            sc.add(dd, +1);
            ++k;
        });
        if (k < 3 || sum <= k) return false;  // no gain (valence_improve.h)
        if (sc.gain <= 0 || (cfg_.keep_irregular && sc.irregular > 0)) return false;
        if (const Reject why = check_vertex_rotation(s_, v, sc_, {cfg_.min_sj, cfg_.max_deviation}); why != Reject::none) {
            ++st_.refused[size_t(why)];
            return false;
        }
        mark_ = touched_.vertices.size();
        apply_vertex_rotation(s_, v, touched_);
        ++st_.vertex_rotations;
        st_.energy_gain += sc.gain;
        return true;
    }

    QuadStore& s_;
    const ValenceImproveSettings& cfg_;
    OpScratch& sc_;
    Touched& touched_;
    ValenceImproveStats& st_;
    size_t mark_ = 0;
};

}  // namespace

uint64_t improve_valences(QuadStore& s, const uint32_t* seeds, uint32_t n, const ValenceImproveSettings& cfg,
                          OpScratch& sc, Touched& touched, ValenceImproveStats* stats) {
    ValenceImproveStats local;
    Improver im(s, cfg, sc, touched, stats ? *stats : local);
    return im.run(seeds, n, cfg.max_ops);
}

uint64_t improve_valences_all(QuadStore& s, const ValenceImproveSettings& cfg, OpScratch& sc, Touched& touched,
                              ValenceImproveStats* stats) {
    ValenceImproveStats local;
    Improver im(s, cfg, sc, touched, stats ? *stats : local);
    uint64_t applied = im.sweep();
    if (cfg.pair_moves && cfg.edge_rotations)
        for (uint32_t pass = 0; pass < cfg.pair_passes && applied < cfg.max_ops; ++pass) {
            const uint64_t n = im.pair_sweep(cfg.max_ops - applied);
            applied += n;
            if (n == 0) break;
        }
    return applied;
}

int64_t valence_energy_sum(const QuadStore& s) {
    int64_t e = 0;
    for (uint32_t v = 0; v < s.num_vertices(); ++v) {
        if (s.vertex_dead(v) || s.v_out[v] == kInvalid) continue;
        const int d = deviation(s, v);
        e += d * d;
    }
    return e;
}

}  // namespace qlod
