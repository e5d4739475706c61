// SPDX-License-Identifier: MIT
// Poly-chord collapse (Daniels et al. 2008, Sec. 3.1 and "Topology Preservation"): removes every quad a
// poly-chord crosses and merges the endpoints of every crossed edge, group by group.
#pragma once

#include <cstdint>

#include "ops.h"
#include "quadric.h"

namespace qlod {

// Traces the poly-chord that crosses the quad of h through h and opp(h): opposite edge, cross to the
// twin, repeat, until back at h (a loop) or at a boundary (then also backwards from h, so an open chord
// runs border to border). Fills `out` (see PolyChord): quads, crossed edges, self-intersections, the
// vertex groups (union-find over the endpoints of the crossed edges) and per group the valence the
// merged vertex will have, the summed crossed-edge length and whether it lies on a boundary.
// Returns false, with `out` unusable, when h is not a live half-edge, when the chord visits more than
// max_quads quads (the driver counts that as Reject::too_long), or when the chord crosses a quad twice
// in the same direction (impossible on an oriented store; reported instead of looping).
// Cost: O(chord length + sum of the valences of the group vertices); no allocation once `out` and
// `scratch` have grown.
bool trace_polychord(const QuadStore& store, uint32_t h, PolyChord& out, OpScratch& scratch,
                     uint32_t max_quads = kInvalid);

// Is the collapse of a freshly traced chord legal? Reject::none when it is. In order:
//  stale          a quad is dead or the chord / its groups no longer match the store;
//  locked/feature a group holds a kVLocked vertex or two kVCorner ones; a group joins two feature vertices not
//                 joined by crossed feature edges; two feature edges would become one;
//  link_condition V - E + F would change (cycle_rank != self_intersections);
//  boundary       a group holds boundary vertices not joined along the boundary by crossed boundary
//                 edges (it would pinch or join boundary loops), or an edge would lose both its quads;
//  non_manifold   a closed ring of side edges would vanish, a merged vertex keeps no quad, or two quads
//                 would be glued along all four edges (a degenerate two-quad "pillow");
//  link_condition (the paper's group rule) for each group V_i, with every other group already merged:
//                 the surviving quads around the merged vertex form one fan (disk or half-disk), none
//                 of them holds the merged vertex twice or two vertices that merge, and no neighbour is
//                 joined to it by two edges (Lk(V_i) intersections beyond the links of its edges);
//  normal_flip    only when group_positions is given: a surviving quad would fold (quad_folds), or after
//                 the collapse and its doublet cascade some quad would have a negative scaled Jacobian it
//                 did not have, or a turned normal (trial application, ops.h: the store is changed and
//                 put back exactly, so it is not const).
// With group_positions, scratch.trial.doublet_loss receives what the trial's doublet cascade lost (world
// units): the farthest that a vertex it deleted, or a member of a group whose survivor it deleted, lay
// before the collapse from the nearest live quad the trial saved; 0 when it deleted none. The global
// poly-chord rounds gate on it (global_polychord.h GlobalPolychordSettings::doublet_loss).
// Cost: O(chord length + sum of the valences of the group vertices), and when the cascade deletes a
// doublet O(those vertices x the quads saved).
Reject check_polychord_collapse(QuadStore& store, const PolyChord& chord, OpScratch& scratch,
                                const Vec3f* group_positions = nullptr);

// Applies a legal collapse: every group becomes its first vertex (group_vert[group_start[g]]; the others
// die), placed at group_positions[g] (or the group's centroid when null), moved onto its feature vertex
// or feature edge when it holds feature vertices (feature_curves.h); the chord's quads die; the two
// side edges of each removed quad become one (twin(prev side) <-> twin(next side), following chains of
// removed quads); v_out and kVBoundary of the survivors are fixed; vertex flags are or-ed into the
// survivor, half-edge flags along merged edges are or-ed; per-corner UVs / normals as
// blend_corner_attributes (ops.h) says, at the group's place. v_quadric is not touched (the caller sums the members' quadrics into the
// survivor: sum_group_quadrics before, set_vertex_quadric after). Touched gets the survivors and the quads around them.
void apply_polychord_collapse(QuadStore& store, const PolyChord& chord, const Vec3f* group_positions,
                              Touched& touched, OpScratch& scratch);

// out[g]: the sum of group g's members' quadrics (about the local frame's origin), read before the collapse
// moves them; after it, set_vertex_quadric(store, frame, chord.group(g)[0], out[g]) gives the survivors theirs.
void sum_group_quadrics(const QuadStore& store, const QuadricFrame& frame, const PolyChord& chord,
                        std::vector<QuadricD>& out);

}  // namespace qlod
