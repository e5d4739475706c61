// SPDX-License-Identifier: MIT
// Feature-turn collapse (issue 5; not in Daniels et al. 2008, whose feature rule lets a curve shorten
// only where a poly-chord crosses it): shortens a feature curve by two edges where it turns around one
// quad. At a non-corner feature vertex w of valence 3 whose two curve edges w-u and w-x bound one quad
// B = (w, u, b, x) on one side (two quads C, D on the other, sharing w's third edge w-q):
//
//        u ====== w ====== x        ==  feature edges (the curve u - w - x)
//        |    C   |   D    |
//        c ------ q ------ d        after: u and x are one vertex M, at the place of u, w or x;
//     (B is the quad on the far side of u - w - x, its fourth corner b)   B and w gone, C + D one quad
//
// Method: the quad collapse of B's diagonal u-x (quad_collapse.h; the edges u-b and x-b become one),
// which leaves w a doublet whose edges are the curve's stub w-M and w-q; removing that doublet
// (doublet_collapse.h) takes the stub with it. The curve ... - u - w - x - ... becomes ... - M - ...:
// two edges and two vertices fewer, its ends (corners) unchanged. Found where QMS stalls on feature
// models: fandisk at 1/16 stopped with 94 of its 138 quads having four feature corners (no quad collapse
// may touch them) and one self-crossing poly-chord through every quad; 28 of its curve vertices were of
// valence 3 with one quad on a side. V - E + F: -2 vertices, -4 edges, -2 quads.
#pragma once

#include <cstdint>

#include "ops.h"
#include "quadric.h"

namespace qlod {

// The configuration at w, or kInvalid in `b_quad` when w has none: the outgoing half-edge h = w -> u of
// B (prev(h) = x -> w), so B = face(h); the diagonal of B's quad collapse (corners u and x).
struct FeatureTurn {
    uint32_t b_quad = kInvalid;
    uint32_t h = kInvalid;     // w -> u in B
    uint32_t w = kInvalid, u = kInvalid, x = kInvalid, b = kInvalid, q = kInvalid;
    uint32_t diag = 0;         // B's diagonal holding u and x (quad_collapse_corners: a = survivor)
};
FeatureTurn find_feature_turn(const QuadStore& store, uint32_t w);

// Where the merged vertex may go: a corner's place when u or x is one (corners never move), else one of
// the places of u, w and x (all on the curve), given to the check and the application as `target`.

// Is the collapse at w, with the merged vertex at target, legal? Reject::none when it is.
//  stale          w is dead, or not a non-corner feature vertex of valence 3 with one quad between its
//                 two feature edges (find_feature_turn finds none);
//  locked         u, w, x or b is kVLocked;
//  feature        u and x are both corners (two corners would merge), target is not at u, w or x (or
//                 not at the corner), u-b and x-b are both feature edges (two feature edges would become
//                 one), or the cascade would leave a doublet it cannot remove;
//  boundary       w, u or x lies on an open boundary (feature vertices there are corners: this keeps the
//                 boundary rule of quad_collapse.h);
//  link_condition link_condition_diagonal() of B's u-x (u and x share a neighbour besides w and b, are
//                 joined by an edge (a closed loop of three edges), or share another quad: a loop of four
//                 would become a double edge), or the merged vertex would end at valence 2 or less;
//  non_manifold   the doublet at w would merge into a quad that repeats a vertex or makes a pillow;
//  normal_flip    after the collapse, the doublet removal and the cascade, a quad has a negative scaled
//                 Jacobian it did not have, a turned normal or a flipped UV area (trial application, ops.h).
// Cost: O(stars of u, w, x, b, q) plus the cascade.
// With relax (not null), the operation includes stage 3: after the doublet at w, every free vertex (not
// feature, boundary or locked) of the quads around the merged vertex goes to the minimiser of its own
// v_quadric pulled towards the mean of its neighbours (quadric.h minimize, in relax's frame): where the
// surface is flat it slides in its plane, where it is curved it stays near its place. For turns whose
// neighbouring quads would otherwise invert; the driver tries it after every plain turn was refused.
struct TurnRelax {
    const QuadricFrame* frame;       // the frame of v_quadric
    const QuadricSettings* quadric;  // its regularisation is the pull
};
Reject check_feature_turn(QuadStore& store, uint32_t w, Vec3f target, OpScratch& scratch,
                          const TurnRelax* relax = nullptr);

// Applies a legal collapse: B's quad collapse (u survives when it is a corner or when diag names it,
// else x: the corner survives), the merged vertex at target, then the doublet at w. v_quadric is not
// touched (the caller sums w's and the dying member's into the survivor). Touched: the survivor, b, q,
// the doublet's other corners and the quads around them. Returns the survivor.
uint32_t apply_feature_turn(QuadStore& store, uint32_t w, Vec3f target, Touched& touched, OpScratch& scratch,
                            const TurnRelax* relax = nullptr);

}  // namespace qlod
