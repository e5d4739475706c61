// SPDX-License-Identifier: MIT
// Doublet collapse (Daniels et al. 2008, Sec. 3.1 and Fig. 3 g-l): two quads sharing two consecutive
// edges, i.e. an interior vertex of valence 2, become one quad. Run after every collapse, cascades
// included.
//
// Boundary: a boundary vertex is never a doublet. Two quads sharing two consecutive edges always meet
// at an interior valence-2 vertex (if the middle vertex were on a boundary its fan would have to close),
// and a boundary vertex of valence 2 with one quad is an ordinary corner of an open mesh.
#pragma once

#include <cstdint>

#include "ops.h"

namespace qlod {

// An interior live vertex of valence 2 (its two quads are then distinct).
bool is_doublet(const QuadStore& store, uint32_t v);

// Is the collapse of the doublet at v legal? With quads (v, x, w, y) and (v, y, z, x):
//  not_doublet    v is dead, on a boundary or not of valence 2;
//  locked/feature v is kVLocked / kVCorner, or one of its two edges is a feature edge (the paper's
//                 synchronised double collapse along features is not done: refused deliberately);
//  non_manifold   w == z (the merged quad would repeat a vertex), or the merged quad (x, w, y, z) would
//                 share all four edges with one other quad (a two-quad "pillow").
//  normal_flip    the merged quad would have a negative scaled Jacobian and neither of the two had one
//                 (never on a flat doublet: one of its quads always has a reflex corner at v).
Reject check_doublet_collapse(const QuadStore& store, uint32_t v);
// The same without the flag tests (locked, corner, feature edges): not_doublet, non_manifold, normal_flip
// only. For operators that remove a doublet whose feature edge is a stub they made (feature_turn_collapse.h).
Reject check_doublet_shape(const QuadStore& store, uint32_t v);

// Applies a legal doublet collapse: the first quad of v becomes (x, w, y, z) (its corners x, w, y keep
// their attributes, z takes the second quad's), the second quad and v die. Touched: x, y, z, w and the
// merged quad. O(valence(x) + valence(y) + valence(z)).
void apply_doublet_collapse(QuadStore& store, uint32_t v, Touched& touched);

// The synchronised doublet collapse along a feature (Daniels et al. 2008, Fig. 3 j-l, "Sharp Features"):
// at a doublet v whose two edges v-x and v-y are feature edges (the curve runs x - v - y), removing v
// would cut the curve, so both quads go at once instead: q1 = (v, x, w, y) by the quad collapse of v-w,
// then q2 = (v, y, z, x) by that of the merged vertex and z, everything at v's place. The curve keeps
// x - v - y; x and y lose two edges each. Legal when:
//  not_doublet / locked / feature  v is no doublet, is locked or a corner, or its edges are not features;
//  non_manifold   w == z;
//  locked/feature/boundary  w or z is locked, on a feature, or on a boundary;
//  link_condition x or y would keep fewer than two edges, the merged vertex fewer than three, or w and z
//                 share a neighbour besides v, x, y, are joined by an edge, or share another quad.
Reject check_feature_doublet(const QuadStore& store, uint32_t v, OpScratch& scratch);
// Applies it (two apply_quad_collapse calls; Touched gets what they touch).
void apply_feature_doublet(QuadStore& store, uint32_t v, Touched& touched, OpScratch& scratch);

// Collapses the doublets among seeds[0..n) and every doublet the removals create (x, y, z and w of each
// removal are re-examined: x and y lose an edge, all four get a new quad), until none is left. A doublet
// refused because its edges are features goes by check/apply_feature_doublet when that is legal (and,
// outside a trial, when it inverts no quad: it is judged as a trial and kept if good); it counts as one. Returns how many were removed; a refused doublet is
// counted in reject_counts[reason] (an array of Reject::count entries) when given. The seeds may point
// into touched.vertices (they are copied first). Inside a trial application (ops.h) every removal saves
// what it writes first, so trial_end can put the store back.
uint32_t collapse_doublets(QuadStore& store, const uint32_t* seeds, uint32_t n, Touched& touched,
                           OpScratch& scratch, uint32_t* reject_counts = nullptr);

}  // namespace qlod
