// SPDX-License-Identifier: MIT
// Edge rotation (Tarini et al. 2010, "Practical quad mesh simplification", Sec. 4, "edge rotation",
// clockwise and counter-clockwise): the two quads sharing an interior edge form a hexagon; the edge is
// turned to the next pair of opposite hexagon corners, so its two endpoints lose one edge each and the
// two corners it turns to gain one. No vertex moves; it changes valences only, the quad count stays.
//
// Hexagon naming (the two quads' half-edges, in their own counter-clockwise order): with h = u -> w in
// quad F1 and t = twin(h) = w -> u in F2, the boundary runs B0 = next(t), B1 = opp(t), B2 = prev(t),
// B3 = next(h), B4 = opp(h), B5 = prev(h), and hex[j] = tail of Bj = u, q1, q2, w, p1, p2. The edge joins
// hex[0] and hex[3]; the rotation of `step` 1 (counter-clockwise: both ends advance one corner) joins
// hex[1] = q1 and hex[4] = p1, step 2 (clockwise) joins hex[2] = q2 and hex[5] = p2.
#pragma once

#include <cstdint>

#include "ops.h"

namespace qlod {

enum class Rotation : uint8_t { ccw = 1, cw = 2 };

// The hexagon of the interior half-edge h (false when h is dead or a boundary half-edge).
struct Hexagon {
    uint32_t he[6];    // B0..B5 (see above)
    uint32_t vert[6];  // their tails
};
bool edge_hexagon(const QuadStore& store, uint32_t h, Hexagon& hex);

// Valence energy of a vertex: (valence - ideal)^2, ideal 4 inside and 3 on a boundary (metrics.h rule).
inline int valence_energy(int valence, bool boundary) {
    const int d = valence - (boundary ? 3 : 4);
    return d * d;
}

// How much the rotation lowers the summed valence energy of the four vertices whose valence changes
// (positive: better). Reads valences from the store; O(valences of the four).
int edge_rotation_gain(const QuadStore& store, uint32_t h, Rotation dir);

// Is the rotation legal? Reject::none when it is.
//  stale          h is dead or on a boundary of the mesh (no twin): Reject::boundary for the latter;
//  feature        h is a feature edge, a UV seam or a material boundary (or the two quads' materials differ);
//  locked         one of the six hexagon corners is kVLocked;
//  non_manifold   the six corners are not distinct (the two quads share more than the edge);
//  link_condition the new edge exists already, or an endpoint of h would go below valence 3 inside (a
//                 doublet) or 2 on a boundary;
//  normal_flip    a new quad would have a scaled Jacobian below limits.min_sj (or negative where the old pair had
//                 none), fold, or flip its UVs (trial application, ops.h: applied and put back exactly);
//  deviation      limits.max_deviation > 0 and the rotation would move the surface by more than that share of the
//                 patch's edge length (rotation_deviation.h; the last test, after every other).
Reject check_edge_rotation(QuadStore& store, uint32_t h, Rotation dir, OpScratch& scratch,
                           const RotationLimits& limits = {});

// Applies a legal rotation in place: F1's slot becomes (B_s, B_s+1, B_s+2, hex[s+3] -> hex[s]) and F2's
// (B_s+3, B_s+4, B_s+5, hex[s] -> hex[s+3]) (indices mod 6, s = step), the diagonal pair at corner 3 of
// each; twins, flags and corner attributes travel with the boundary half-edges; the new corners take the
// attributes of the same vertex's corner in the hexagon. v_out of the six corners fixed. Touched: the
// six corners and the two quads.
void apply_edge_rotation(QuadStore& store, uint32_t h, Rotation dir, Touched& touched);

}  // namespace qlod
