// SPDX-License-Identifier: MIT
// rotation_deviation(): how far an edge or vertex rotation (edge_rotate.h, vertex_rotate.h) moves the
// surface, as a share of the rotated quads' edge length; the geometric check of the valence improvement
// (valence_improve.h, ValenceImproveSettings::max_deviation).
//
// References: Tarini et al. 2010 (the rotations; they change connectivity only, "no vertex moves", and
// check nothing but the quads' shape); Hoppe et al. 1993 and Garland and Heckbert 1997 for measuring a
// local operation by the distance between the surface before and after it; Ericson 2005, 5.1.5 (closest
// point on a triangle).
//
// Why: a rotation keeps the six (edge) or 2k + 1 (vertex) corners in place but re-spans the patch they
// bound. Where the patch is flat that changes nothing; across a ridge, a fold or a spike of a scan it cuts
// the ridge off or raises a new one, by up to the patch's width. Nothing gated it: on dragon_split2's 1/4
// level the worst points of both the in-core run and the out-of-core run were rotations at the level's end
// (two edge rotations across a spike of the scan, 1.25e-4 and 1.70e-4 of the diagonal).
//
// Method: the patch before and after, each quad fanned into four triangles about its centroid (a
// non-planar quad has no one surface; the fan is symmetric in its corners). Samples on each side: every
// quad's centroid, the midpoints from the centroid to its corners and the midpoints of the interior edges
// (the boundary of the patch is the same on both sides). The deviation is the largest distance from a
// sample of one side to the other side's triangles, over both sides, divided by a mean edge length of the
// old patch: an edge rotation's six boundary edges and its interior one; a vertex rotation's spokes and,
// per quad, the ring edge after its spoke. O(k^2) for a patch of k quads (k = 2 for an edge rotation).
#pragma once

#include <cstdint>

#include "edge_rotate.h"
#include "store.h"

namespace qlod {

// The rotation of hexagon `hex` (edge_hexagon) by `dir`: its deviation (see above); 0 for a flat patch.
double edge_rotation_deviation(const QuadStore& store, const Hexagon& hex, Rotation dir);

// The rotation of the interior vertex v; infinity for a ring of more than 64 quads (refused, not measured).
double vertex_rotation_deviation(const QuadStore& store, uint32_t v);

}  // namespace qlod
