// SPDX-License-Identifier: MIT
// merge_deviation(): how far merging a vertex group moves the surface, measured locally in both
// directions (issue 3, fidelity; not in Daniels et al. 2008, whose E_q prices the merge by the quadric).
//
// Method: the members of the group go to p. (1) p's distance to the surface as it is: the nearest of the
// quads around the members. (2) each member's distance to the surface after the merge: the nearest of
// the same quads with every member replaced by p, leaving out those holding two members (they die with
// the collapse). The deviation is the largest of (1) and the (2)s; a quad's distance is the nearer of
// its two triangulations' (closest point on a triangle: Ericson 2005, 5.1.5). E_q (quadric.h) is an
// area-weighted mean over everything the group has absorbed: a merge that lifts a vertex off a small
// part of that area (a rim, a tip, a thin part whose two sides give the same plane) barely raises it,
// while the Hausdorff distance takes the whole lift. Measured on blub 1/16 -> 1/64: quad collapses with
// E_q 0.0165 of the diagonal (under the error gate 0.022) raised the level's distance to the input
// from 4.0 to 5.2 % of the diagonal. Cost: O(members x quads around them).
#pragma once

#include <cstdint>

#include "store.h"
#include "vec.h"

namespace qlod {

// Deviation (world units) of merging group[0..n) at p; 0 for an empty group.
double merge_deviation(const QuadStore& store, const uint32_t* group, uint32_t n, Vec3d p);
// merge_deviation(...) > limit, with early exits (each minimum stops at the first quad within the limit):
// what a gate needs, at a few quads per call on a smooth part instead of all of them.
bool merge_deviation_exceeds(const QuadStore& store, const uint32_t* group, uint32_t n, Vec3d p, double limit);
// A sufficient test that the collapse of quad f along the diagonal of corners diag, diag + 2 at p stays
// within the limit (true: merge_deviation <= limit; false: unknown): p within the limit of f, and each
// merged corner within it of the edges p-b or p-d the collapse leaves. Four segments and one quad.
bool quad_merge_surely_within(const QuadStore& store, uint32_t f, uint32_t diag, Vec3d p, double limit);

}  // namespace qlod
