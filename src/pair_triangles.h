// SPDX-License-Identifier: MIT
// pair_triangles(): quads back from a triangle soup whose triangles are quads cut along a diagonal
// (a glTF level written without FB_ngon_encoding, gltf_level_mesh.h), so that a viewer can draw the
// quads' edges and the quality figures are the quads'.
//
// Method: every edge with exactly two triangles, oriented alike, proposes the quad of their union;
// its score is the quad's scaled Jacobian (metrics.h), plus 1 when the shared edge is the quad's
// shorter diagonal (the writer's cut; within 1e-4 relative, for quantized positions); folded or
// non-convex unions (coarse levels have such quads) serve only the second pass. Convex candidates
// best first (ties: lower edge key), each triangle at most once: a greedy matching, exact on regular regions
// where a true pair scores about 2 and a false one below 1.8; then augmenting paths (breadth first,
// no blossoms, over convex candidates, then over all) pair the triangles the greedy pass left: a quad
// mesh cut in two always has a complete pairing, but the one found need not be the original where
// quads are irregular. Unpaired triangles stay triangles; other faces are copied. Deterministic;
// O(n log n) plus at most 8192 triangles visited per triangle the greedy pass left.
#pragma once

#include <cstdint>

#include "soup.h"

namespace qlod {

struct PairTrianglesResult {
    uint64_t quads = 0;         // quads made from two triangles
    uint64_t triangles_left = 0;  // triangles left unpaired
};

// out gets in's positions and the faces (quads first in the order of their first triangle).
PairTrianglesResult pair_triangles(const PolygonSoup& in, PolygonSoup& out);

}  // namespace qlod
