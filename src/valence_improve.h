// SPDX-License-Identifier: MIT
// Valence improvement by local rotations (Tarini et al. 2010, "Practical quad mesh simplification",
// Sec. 4: edge rotations clockwise and counter-clockwise, vertex rotations; edge_rotate.h,
// vertex_rotate.h): applies rotations that lower the valence energy sum (valence - ideal)^2 (ideal 4
// inside, 3 on a boundary) until none is left around the seeds.
//
// Method: a work list of vertices, starting with the seeds. For a vertex v, every edge of every quad
// around v (so the edges v ends and the edges whose rotation would turn onto v) is tried in both
// directions, and the vertex rotation of every corner of those quads (v is in their rings). A rotation
// goes when its gain is positive (and, with keep_irregular, when it does not raise the number of
// irregular vertices), it is legal (check_*), and the new quads keep a scaled Jacobian of min_sj or more;
// the vertices it changed go back on the list. In terms of the signed deviations d = valence - ideal,
// an edge rotation gains 2 (d_u + d_w - d_a - d_b) - 4 (u, w its ends, a, b the corners it turns to), so
// it pays iff d_u + d_w - d_a - d_b >= 3; a vertex rotation gains 2 (sum d_n - sum d_d) - 2k. The energy
// is an integer that falls with every rotation, so the list empties; max_ops bounds the work anyway.
// Feature edges, seams, material boundaries and boundary edges never rotate (the check_* rules).
//
// Pair moves (pair_moves; not in Tarini et al., who move singularities by length-driven choices): a 3/5 pair
// of critical points is moved by an edge rotation that gains nothing (5 -> 4 and 3 -> 4 at two of its four
// vertices, 4 -> 3 and 4 -> 5 at the other two: energy and irregular count unchanged), which greedy
// rotations never take; two pairs that meet cancel with a paying rotation. So once no single rotation
// pays, every neutral edge rotation at a critical vertex whose four vertices hold both a deviation +1 and
// a deviation -1 is applied (checked as any rotation) and kept only when a paying rotation around its six
// corners follows it (the pair's energy then falls); otherwise it is rotated back (the opposite rotation
// of the new edge: the same quads, possibly in other slots). Each kept move lowers the energy, so the
// passes end; each try costs O(1) rotations and O(valence) scoring, and only critical vertices start one.
#pragma once

#include <cstdint>

#include "ops.h"

namespace qlod {

struct ValenceImproveSettings {
    bool edge_rotations = true;
    bool vertex_rotations = true;
    bool keep_irregular = true;  // refuse a rotation that raises the number of irregular vertices (the
                                 // % ideal figure), even when it lowers the squared energy (6,4 / 3,4 ->
                                 // 5,3 / 4,5 does: energy 5 -> 3, irregular 2 -> 3)
    double min_sj = 0.2;         // scaled Jacobian floor for the new quads (measured in simplify.h)
    // Geometric check (rotation_deviation.h): a rotation that moves the surface by more than this share of
    // the rotated quads' mean edge length is refused (Reject::deviation); <= 0: off. simplify() applies it
    // only on levels whose mean edge is under SimplifySettings::rotation_check_below_edge (1.3 % of
    // the diagonal); remesh.h on every level. Measured (session 18; qlod_bench_ooc --rotation-deviation,
    // qlod_bench_qms --set improve_max_deviation=): at 0.2, dragon_split2's worst point at 1/64 and 1/256
    // falls from 4.63e-3 and 6.74e-3 of the diagonal to 1.41e-3 and 3.69e-3 in core (1.67e-3 and 5.86e-3 to
    // 1.27e-3 and 4.01e-3 through blocks at 128M) for -0.06 and -0.59 points of % ideal; dragon_split1 at
    // 32M (four orders, medians) 1/16 to 1/256 worst points -32 / -33 / -34 % in core, -23 / -35 / -1 % in
    // blocks, % ideal within 1.1 points (bench/ooc_orders.sh with INCORE_ARGS and BLOCK_ARGS). On every
    // level it costs coarse levels valence quality (simplify.h rotation_check_below_edge). A limit against
    // the rise of the quadric error at the interior edges' midpoints was worse on the small models. At 0.1,
    // horse's 1/16 loses 12 points and bigguyhalf's 1/64 stops at 25 quads for 11.
    double max_deviation = 0.2;
    bool pair_moves = true;      // two-step moves of 3/5 pairs in improve_valences_all (see above)
    uint32_t pair_passes = 3;    // sweeps of pair moves at most (each stops the sweeps when it keeps none)
    uint64_t max_ops = ~0ull;    // rotations at most per call
};

struct ValenceImproveStats {
    uint64_t edge_rotations = 0;
    uint64_t vertex_rotations = 0;
    uint64_t pair_moves = 0;  // neutral rotations kept because a paying one followed (counted in edge_rotations too)
    uint64_t refused[size_t(Reject::count)] = {};  // rotations with a positive gain refused, by reason
    int64_t energy_gain = 0;                       // total fall of the valence energy
};

// Improves around seeds[0..n) (copied first: they may point into touched.vertices). Touched gets every
// rotation's vertices and quads. Returns the number of rotations applied.
uint64_t improve_valences(QuadStore& store, const uint32_t* seeds, uint32_t n, const ValenceImproveSettings& settings,
                          OpScratch& scratch, Touched& touched, ValenceImproveStats* stats = nullptr);

// The same over the whole mesh: one sweep over every live quad (its edges once, the vertices whose v_out
// lies in it), each applied rotation followed by the work list of what it changed.
uint64_t improve_valences_all(QuadStore& store, const ValenceImproveSettings& settings, OpScratch& scratch,
                              Touched& touched, ValenceImproveStats* stats = nullptr);

// Summed valence energy of the live vertices (tests, statistics).
int64_t valence_energy_sum(const QuadStore& store);

}  // namespace qlod
