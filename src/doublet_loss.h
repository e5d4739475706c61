// SPDX-License-Identifier: MIT
// doublet_loss(): the shape a quadrilateral collapse loses through the doublet it creates (issue 3,
// fidelity; not in Daniels et al. 2008, whose E_q prices the merged vertex only).
//
// Method: collapsing quad (a, b, c, d) along a-c takes an edge from b and from d; an interior corner of
// valence 3 is then a doublet, and its removal (doublet_collapse.h) deletes the vertex outright: the two
// quads (b, e, p, v~) and (b, v~, q, e) left around it (e its third neighbour, p and q the corners
// opposite b) become (v~, p, e, q) with nothing at b's place. The loss is the distance from b to that
// quad, taken as the nearer of its two triangulations' surfaces (closest point on a triangle: Ericson
// 2005, 5.1.5). Measured on blub at 1/16 -> 1/64 (issue 3): one quad collapse with E_q 0.44 of the error
// gate and a merge that moved 0.012 of the diagonal removed a doublet at the rim of the fin and raised
// the Hausdorff distance to the input from 1.0 to 5.0 % of the diagonal.
#pragma once

#include <cstdint>

#include "store.h"
#include "vec.h"

namespace qlod {

// Distance (world units) from corner kb of quad f to the quad its doublet removal would leave after the
// collapse of f along the other diagonal (corners kb + 1 and kb + 3 merged at `merged`). 0 when that
// corner is on a boundary or its valence is not 3 (no doublet), or when it is a feature, corner or
// locked vertex (that doublet is refused or collapsed at b's place: doublet_collapse.h).
double doublet_loss(const QuadStore& store, uint32_t f, uint32_t kb, Vec3d merged);

}  // namespace qlod
