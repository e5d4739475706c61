// SPDX-License-Identifier: MIT
// The link condition of Edelsbrunner (2006) as the QMS operators use it (Daniels et al. 2008,
// "Topology Preservation"), on a quad store, plus the marks the poly-chord checks share.
#pragma once

#include <cstdint>

#include "ops.h"

namespace qlod {

// Quadrilateral collapse of quad f along its diagonal a-c (a = corner diag, b, c, d the next ones), seen
// as the edge collapse of the diagonal of the two triangles abc and acd: the vertices linked to both a
// and c by an edge must be exactly b and d, a and c must not be joined by an edge, and no quad other
// than f may hold both (it would hold the merged vertex twice). Reject::link_condition otherwise.
// Cost: O(valence(a) + valence(c)).
Reject link_condition_diagonal(const QuadStore& store, uint32_t f, uint32_t diag, OpScratch& scratch);

// Marks of a traced poly-chord: v_mark[v] == vertex_stamp for group vertices, with v_val[v] = group index;
// f_mark[f] == face_stamp for quads the chord removes, with f_val[f] = number of visits (2: crossed twice).
struct ChordMarks {
    uint32_t vertex_stamp = 0;
    uint32_t face_stamp = 0;
};
ChordMarks mark_polychord(const QuadStore& store, const PolyChord& chord, OpScratch& scratch);

// The twin a surviving half-edge p will have after the collapse: its twin, or, when that lies in a
// removed quad, the far end of the chain of removed quads glued side to side (kInvalid: a boundary).
inline uint32_t chord_new_twin(const QuadStore& s, uint32_t p, const ChordMarks& m, const OpScratch& sc,
                               uint32_t max_steps) {
    uint32_t t = s.he_twin[p];
    for (uint32_t i = 0; t != kInvalid && sc.f_mark[he_face(t)] == m.face_stamp; ++i) {
        if (i > max_steps) return kInvalid;
        t = s.he_twin[he_opp(t)];
    }
    return t;
}

// The paper's group rule for a poly-chord collapse (see check_polychord_collapse): for every group, with
// all other groups merged, walks the fan the merged vertex will have. Needs the marks of
// mark_polychord. Appends the surviving quads it visits to scratch.d (for the geometric check).
// Cost: O(sum of the valences of the group vertices).
Reject link_condition_groups(const QuadStore& store, const PolyChord& chord, const ChordMarks& marks,
                             OpScratch& scratch);

}  // namespace qlod
