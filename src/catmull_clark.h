// SPDX-License-Identifier: MIT
// catmull_clark_split(): one Catmull-Clark split step, so that any polygon soup becomes quad-only
// (Daniels et al. 2008, Sec. 4.1 and Fig. 8; the rules of Catmull and Clark 1978, with the boundary
// and crease rules of Hoppe et al. 1994 / DeRose et al. 1998).
#pragma once

#include "soup.h"
#include "status.h"

namespace qlod {

struct SplitSettings {
    // Where the new points go.
    //  on_surface: edge points at edge midpoints, face points at face centroids, original vertices
    //              kept: the output lies on the input surface (the default for remeshing).
    //  smooth:     the Catmull-Clark rules. Face point: centroid. Edge point: average of the two
    //              endpoints and the two face points for an interior edge; midpoint for a boundary,
    //              feature or non-manifold edge ("sharp" edges). Vertex point by the number s of sharp
    //              edges at the vertex: s = 0: (Q + 2R + (n-3)S)/n (Q mean of the adjacent face
    //              points, R mean of the incident edge midpoints, S the old point, n the number of
    //              incident edges); s = 2: crease/boundary rule 1/8 a + 6/8 S + 1/8 b with a, b the far
    //              ends of the two sharp edges, except a boundary vertex with a single face (a corner
    //              of an open grid), which is kept; s = 1 or s >= 3: a corner, kept where it is (like
    //              the store's kVCorner: feature valence other than 2).
    enum class Points { smooth, on_surface } points = Points::on_surface;
};

// Splits every n-gon of `in` into n quads (corner i of face f becomes the quad
//   (v_i, edge point of side (v_i, v_i+1), face point of f, edge point of side (v_i-1, v_i)),
// counter-clockwise like the parent). Output face j is the child of input corner j, so children of
// a face are consecutive and in corner order.
//
// Output vertex order (deterministic): the V original vertices first (same indices), then one edge
// point per undirected edge in increasing (min vertex, max vertex) order, then one face point per
// face in face order: V' = V + E + F, F' = number of input corners. Every undirected edge gets a
// single edge point shared by all its faces, also when it is non-manifold (3+ faces; build_store
// splits those later).
//
// Carried through: per-corner UVs and normals (the original corner keeps its UV/normal; a new edge
// corner gets the midpoint of the face side's two corner UVs, shared with the other faces of the
// edge that use the same UV pair, so seams stay seams and nothing else becomes one; the face centre
// gets the mean of the face's corner UVs; normals the same, normalised; a new corner whose inputs
// lack a UV/normal gets kInvalid). New UVs and normals are appended after the old ones in the same
// order as the vertices (edge points by sorted edge, then face centres). Face materials: each child
// inherits its parent's. Feature edges: each feature edge a-b that is an edge of the mesh becomes
// a-m and m-b (m its edge point), listed in sorted edge order; duplicates are merged; feature pairs
// that are not edges of the mesh are kept unchanged, after the others.
//
// Edges are found by sorting one 16-byte key (vertex pair, corner, next corner) per corner: no map
// or hash node per edge. Working memory besides `out`: 16 B per input corner (the key array, sorted
// in place by tbb::parallel_sort), 8 B per feature edge, and with Points::smooth 88 B per input
// vertex (sums for the vertex rule). UVs, normals and edge points are written straight into `out`.
//
// Errors: bad_input when a face or feature edge refers to a vertex, UV or normal that does not
// exist, when the attribute columns do not match the corner or face count, or when the output
// would not fit 32-bit indices; `out` is then empty. `out` must not be `in`.
Status catmull_clark_split(const PolygonSoup& in, PolygonSoup& out, const SplitSettings& s = {});

}  // namespace qlod
