// SPDX-License-Identifier: MIT
// decimate_triangles(): a fast quadric-error decimation of a triangle soup by half-edge collapses, the
// first stage of remesh() (remesh.h) on dense triangle inputs: splitting 180k triangles into 540k quads
// and letting QMS remove 530k of them costs ten times what the remesh may take, while QMS needs only a
// few times the requested quads to choose from.
//
// Method (Garland and Heckbert 1997 quadrics; the per-pass candidate sort of meshoptimizer's simplifier,
// Kapoulkine, rather than a heap): per pass, every directed edge a -> b is a candidate "remove a, keep b
// where it is" costing (Q_a + Q_b)(p_b); candidates are sorted and taken cheapest first, each one only
// when no earlier collapse of the pass touched its vertices' one-rings (so the checks made on the pass's
// adjacency stay true), when it passes the link condition, and when no remaining triangle of a's fan turns
// by more than max_normal_turn or degenerates. Kept vertices never move: the output's vertices are input
// vertices, on the input surface. Open boundary vertices slide only along boundary edges, a vertex of a
// non-manifold edge stays. Stops at the target triangle count, or when a pass collapses nothing.
// Internally vertices are in Morton order and triangles by their first vertex (cache locality; the
// input's order may be random), while every order-dependent choice follows the input's order: the same
// output as without the reordering.
#pragma once

#include <cstdint>

#include "soup.h"
#include "status.h"

namespace qlod {

struct TriDecimateSettings {
    uint32_t target_triangles = 0;  // stop at or below this many triangles
    double pass_share = 1.0;        // a pass tries at most this share of its candidates, cheapest first
                                    // (measured on amo to 8000: 0.25 takes 25 passes for 10666 triangles,
                                    // 1.0 14 passes, same Hausdorff after the remesh, 0.28 and 0.29 %)
    double min_normal_cos = 0.3;    // a triangle of the removed vertex's fan may not turn further than this
    double boundary_weight = 4.0;   // boundary planes (through the edge, normal to its triangle), * length^2
};

struct TriDecimateResult {
    uint32_t triangles = 0;  // in the output
    uint32_t vertices = 0;
    uint32_t passes = 0;
};

// in: faces of size 3 only (bad_input otherwise). out: the kept vertices (their input positions) and the
// remaining triangles, same orientation; no UVs, normals, materials or feature edges.
Status decimate_triangles(const PolygonSoup& in, PolygonSoup& out, const TriDecimateSettings& settings,
                          TriDecimateResult* result = nullptr);

}  // namespace qlod
