// SPDX-License-Identifier: MIT
// Quadrilateral collapse (Daniels et al. 2008, Sec. 3.1; "quadrilateral close" of Kinney 1997): merges
// two diagonally opposite corners of one quad; the quad dies, its two pairs of edges at the other two
// corners become one edge each.
#pragma once

#include <cstdint>

#include "ops.h"

namespace qlod {

// The corners of quad f for a collapse along diagonal diag (0: corners 0-2, 1: corners 1-3), in the
// paper's naming: a = corner diag (the survivor), b, c = corner diag + 2 (merged into a), d.
struct QuadCorners {
    uint32_t a, b, c, d;
};
inline QuadCorners quad_collapse_corners(const QuadStore& s, uint32_t f, uint32_t diag) {
    const uint32_t h = 4 * f + diag;
    return {s.he_vert[h], s.he_vert[he_next(h)], s.he_vert[he_opp(h)], s.he_vert[he_prev(h)]};
}

// Valences after the collapse (edges at the vertex): the merged vertex gets v(a) + v(c) - 2, b and d
// lose one each (a b or d left at interior valence 2 is a doublet: collapse_doublets removes it).

// Is the collapse of f along diag, with the merged vertex at `target`, legal? Reject::none when it is.
//  stale          f is dead or diag is not 0 or 1;
//  locked/feature a or c is kVLocked, or both are feature vertices (a corner is one; a corner absorbs a
//                 non-feature vertex in place);
//  boundary       a and c both lie on a boundary (the diagonal would pinch, or ab/cb are both borders);
//  link_condition link_condition_diagonal() (a common neighbour besides b, d; a and c joined by an edge
//                 or in another common quad), or the merged vertex would end at interior valence 2 or
//                 less once the doublets at b and d are gone (a quad whose corners are all of valence 3,
//                 as on a cube: the cascade ends in a degenerate two-quad "pillow");
//  normal_flip    a surviving quad around a or c would fold with the merged vertex at target (quad_folds),
//                 or, after the collapse and the doublet cascade it triggers, some quad would have a
//                 negative scaled Jacobian it did not have, or a turned normal (trial application, ops.h:
//                 the store is changed and put back exactly, so it is not const).
// Cost: O(valence(a) + valence(c) + valence(b) + valence(d)), plus the cascade's stars.
Reject check_quad_collapse(QuadStore& store, uint32_t f, uint32_t diag, Vec3f target, OpScratch& scratch);

// Target: when a or c is a feature vertex the merged vertex goes to its place instead (feature_curves.h,
// feature_constrained_position), in the check and in the application alike.
// Applies a legal collapse: c's corners move to a, a goes to target; twin(ab) <-> twin(cb) and
// twin(ad) <-> twin(cd) (half-edge flags or-ed); f and c die; v_out/kVBoundary of a, b, d fixed; corner
// attributes blended as in blend_corner_attributes; v_quadric is not touched (the caller adds c's into
// a's). Touched: a, b, d and the quads around a.
void apply_quad_collapse(QuadStore& store, uint32_t f, uint32_t diag, Vec3f target, Touched& touched,
                         OpScratch& scratch);

}  // namespace qlod
