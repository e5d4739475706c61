// SPDX-License-Identifier: MIT
// The contract every QMS operator follows (STYLE.md rule 6): trace/inspect it, check whether it is
// legal (and if not, why: a Reject reason that is counted), apply it, and report what it touched so
// the driver re-queues only that. The operators live one per file: polychord_collapse.cpp,
// quad_collapse.cpp, doublet_collapse.cpp; the link condition they share in link_condition.cpp.
// No allocation per candidate: every variable-size result goes into an OpScratch reused by the caller.
#pragma once

#include <cstdint>
#include <vector>

#include "store.h"
#include "vec.h"

namespace qlod {

// Why a collapse was refused. Counted per reason in the statistics.
enum class Reject : uint8_t {
    none = 0,
    link_condition,  // would change the topology (genus, boundary loops, pinch two sheets)
    normal_flip,     // a surviving quad would fold over
    non_manifold,    // would create a non-manifold edge or vertex, or a degenerate quad
    boundary,        // would merge boundary vertices illegally or destroy a boundary loop
    feature,         // would break a feature curve (features issue)
    locked,          // touches a locked vertex (block borders, user locks)
    too_long,        // poly-chord longer than the settings allow
    stale,           // the candidate no longer exists (its quad or chord was changed)
    count
};
const char* reject_name(Reject r);

// A traced poly-chord: the quads it crosses and the vertex groups its collapse merges.
// For crossed edge i (dual edge of the chord), both endpoints end up in one group; groups with more
// than two vertices arise where the chord runs alongside or across itself (paper Fig. 3).
struct PolyChord {
    uint32_t start_he = kInvalid;     // a half-edge crossed by the chord (its quad is in the chord)
    bool closed = false;              // a loop (no boundary met)
    bool self_intersecting = false;   // some quad is crossed twice (through both pairs of opposite edges)
    std::vector<uint32_t> quads;      // quads crossed, in order (a self-intersecting quad appears twice)
    std::vector<uint32_t> edges;      // crossed half-edges, one per dual edge, in order
    std::vector<uint32_t> group_vert; // vertices of all groups, group by group
    std::vector<uint32_t> group_start;// group g is group_vert[group_start[g] .. group_start[g+1])
    uint32_t num_groups() const { return group_start.empty() ? 0 : uint32_t(group_start.size() - 1); }
};

// What an applied operation changed: surviving vertices whose neighbourhood changed (their quads need
// new costs), and the chords whose poly-chords changed (re-trace lazily).
struct Touched {
    std::vector<uint32_t> vertices;
    std::vector<uint32_t> quads;     // surviving quads whose shape or vertices changed
    uint32_t removed_quads = 0;
    uint32_t removed_vertices = 0;
    void clear() { vertices.clear(); quads.clear(); removed_quads = removed_vertices = 0; }
};

// Reusable buffers for checks (visited marks by stamp, link sets as sorted small vectors).
struct OpScratch {
    std::vector<uint32_t> mark;  // per vertex or per face stamp; sized on first use
    uint32_t stamp = 0;
    std::vector<uint32_t> a, b, c;
};

}  // namespace qlod
