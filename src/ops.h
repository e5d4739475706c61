// SPDX-License-Identifier: MIT
// The contract every QMS operator follows (STYLE.md rule 6): trace/inspect it, check whether it is
// legal (and if not, why: a Reject reason that is counted), apply it, and report what it touched so
// the driver re-queues only that. The operators live one per file: polychord_collapse.cpp,
// quad_collapse.cpp, doublet_collapse.cpp; the link condition they share in link_condition.cpp.
// No allocation per candidate: every variable-size result goes into an OpScratch reused by the caller
// (vectors keep their capacity, marks are stamps, so nothing is cleared per candidate).
//
// Invariants every apply_* keeps (tests assert them after every single operation): validate()
// passes, the mesh is quad-only, V - E + F and the number of boundary loops do not change.
// Two quads may come to share two edges: if the edges are consecutive their middle vertex has valence
// 2, a doublet, which is allowed (the driver removes it right after with collapse_doublets, as the
// paper does); any other way the two quads share all four edges (a "pillow"), which is refused
// (Reject::non_manifold). Doublets already in the input: run collapse_doublets over every vertex once.
#pragma once

#include <cstdint>
#include <vector>

#include "store.h"
#include "vec.h"

namespace qlod {

// Why a collapse was refused. Counted per reason in the statistics.
enum class Reject : uint8_t {
    none = 0,
    link_condition,  // would change the topology (genus, boundary loops, pinch two sheets), or join two
                     // vertices by a second edge, or fold a quad onto itself (the link condition)
    normal_flip,     // a surviving quad would fold over or get a non-convex corner (it had none before)
    non_manifold,    // would leave an edge or a vertex without quads, or two quads glued on all 4 edges
    boundary,        // would merge boundary vertices illegally or destroy a boundary loop
    feature,         // would break a feature curve (merges two feature curves, moves a kVCorner)
    locked,          // touches a kVLocked vertex (block borders, user locks)
    too_long,        // poly-chord longer than the settings allow (trace_polychord's max_quads)
    stale,           // the candidate no longer exists (its quad or chord was changed)
    not_doublet,     // doublet collapse asked for a vertex that is not an interior valence-2 vertex
    deviation,       // would move the surface too far (rotations: rotation_deviation.h)
    count
};
const char* reject_name(Reject r);

// The geometric limits of a rotation (edge_rotate.h, vertex_rotate.h): the new quads' smallest scaled
// Jacobian, and the largest move of the surface as a share of the patch's edge length (rotation_deviation.h;
// 0: not checked).
struct RotationLimits {
    double min_sj = 0.0;
    double max_deviation = 0.0;
};

// A traced poly-chord: the quads it crosses and the vertex groups its collapse merges.
// Crossed edges: a closed chord of k quad visits crosses k edges, edges[i] being the half-edge through
// which it enters quads[i] (so opp(edges[i]) is twin of edges[i+1]); an open chord crosses k + 1 edges,
// edges[0] and edges[k] = opp(edges[k-1]) being boundary half-edges. The endpoints of every crossed edge
// end up in one group (union-find); groups with more than two vertices arise where the chord runs
// alongside itself or across itself (paper Fig. 3). A quad crossed twice (through both pairs of
// opposite edges) is a self-intersection: it appears twice in `quads` and all four corners join one group.
struct PolyChord {
    uint32_t start_he = kInvalid;     // the half-edge the trace started from
    bool closed = false;              // a loop (no boundary met)
    bool self_intersecting = false;   // some quad is crossed twice
    uint32_t self_intersections = 0;  // number of quads crossed twice
    uint32_t cycle_rank = 0;          // independent cycles in the graph of crossed edges; the collapse keeps
                                      // V - E + F only when this equals self_intersections
    std::vector<uint32_t> quads;      // quads crossed, in order (a self-intersecting quad appears twice)
    std::vector<uint32_t> edges;      // crossed half-edges (see above)
    std::vector<uint32_t> group_vert; // vertices of all groups, group by group, groups in order of first
                                      // appearance along the chord, vertices in order of appearance
    std::vector<uint32_t> group_start;// group g is group_vert[group_start[g] .. group_start[g+1])
    std::vector<uint32_t> vert_valence;         // valence of each group_vert entry before the collapse
    // Per group, for the paper's E_v and E_d (Sec. 3.2):
    std::vector<uint32_t> group_valence_after;  // valence of the merged vertex (edges at it after the collapse)
    std::vector<float> group_edge_length;       // summed length of the crossed edges inside the group
    std::vector<uint8_t> group_boundary;        // 1 when the merged vertex lies on a boundary
    float max_edge_length = 0;                  // longest crossed edge of the chord

    uint32_t num_groups() const { return group_start.empty() ? 0 : uint32_t(group_start.size() - 1); }
    uint32_t num_distinct_quads() const { return uint32_t(quads.size()) - self_intersections; }
    uint32_t group_size(uint32_t g) const { return group_start[g + 1] - group_start[g]; }
    const uint32_t* group(uint32_t g) const { return group_vert.data() + group_start[g]; }
};

// What an applied operation changed: surviving vertices whose neighbourhood changed (their quads need
// new costs), and the surviving quads whose shape or vertices changed (the poly-chords through them
// are stale: re-trace lazily).
struct Touched {
    std::vector<uint32_t> vertices;
    std::vector<uint32_t> quads;     // surviving quads whose shape or vertices changed
    uint32_t removed_quads = 0;
    uint32_t removed_vertices = 0;
    void clear() { vertices.clear(); quads.clear(); removed_quads = removed_vertices = 0; }
};

// A map from element index (vertex or quad) to a 32-bit value that reads 0 for every index not written
// since the last clear(), in memory proportional to the indices touched, not to the mesh: open addressing
// (linear probing, Fibonacci hash) over a power-of-two slot array that grows when half full and is kept
// across clears, each slot tagged with the generation that wrote it, so clear() is O(1). The operators
// use it like a per-element array: m[i] (the non-const form inserts i with 0), m[i] = x, ++m[i]; a
// reference it returns is valid until the next insertion. No allocation once the slot array has grown
// to the largest operation seen.
class ScratchMap {
public:
    // Inline: the operators look keys up in their innermost loops (a call each was 6 % of the global
    // poly-chord pass's samples on dragon_split2).
    uint32_t& operator[](uint32_t key) {
        if (2 * (count_ + 1) > slots_.size()) grow();
        const uint32_t mask = uint32_t(slots_.size() - 1);
        for (uint32_t i = slot_of(key);; i = (i + 1) & mask) {
            Slot& sl = slots_[i];
            if (sl.gen != gen_) {
                sl = {key, gen_, 0};
                ++count_;
                return sl.val;
            }
            if (sl.key == key) return sl.val;
        }
    }
    uint32_t operator[](uint32_t key) const {  // 0 when absent
        if (count_ == 0) return 0;
        const uint32_t mask = uint32_t(slots_.size() - 1);
        for (uint32_t i = slot_of(key);; i = (i + 1) & mask) {
            const Slot& sl = slots_[i];
            if (sl.gen != gen_) return 0;
            if (sl.key == key) return sl.val;
        }
    }
    void clear();                             // every key reads 0 again; O(1)
    size_t size() const { return count_; }
    size_t bytes() const { return slots_.capacity() * sizeof(Slot); }

private:
    struct Slot {
        uint32_t key, gen, val;
    };
    uint32_t slot_of(uint32_t key) const { return uint32_t((key * 0x9E3779B1u) >> shift_); }
    void grow();
    std::vector<Slot> slots_;
    uint32_t gen_ = 1, count_ = 0, shift_ = 32;
};

// Reusable buffers for the operators. Marks are stamps: an entry is in the current set when it equals
// the set's stamp, so starting a new set is O(1). The per-element marks are ScratchMaps (memory in the
// size of the operations, not of the mesh); recycle() forgets them all at once: the driver calls it
// between candidates, when no stamp taken before is still in use. Owned by one thread.
struct OpScratch {
    ScratchMap v_mark, v_val;  // per vertex: membership stamp and a value (e.g. group index)
    ScratchMap v_mark2;        // per vertex: a second set (neighbours during a fan walk)
    ScratchMap f_mark, f_val;  // per quad: membership stamp and a value (e.g. visit count)
    ScratchMap f_mark2;        // per quad: a second set
    uint32_t stamp = 0;
    std::vector<uint32_t> a, b, c, d;     // temporaries (contents undefined between calls)
    std::vector<float> fa;
    std::vector<Vec3f> fpos;              // per poly-chord group: its position after the feature rule
    // Trial application (trial_begin .. trial_end): what it saved, to put the store back exactly.
    struct Trial {
        bool active = false;
        ScratchMap f_slot, v_saved;           // per saved quad: 1 + its slot; per saved vertex: 1 (cleared
                                              // by trial_begin)
        std::vector<uint32_t> faces;          // saved quads, in order
        std::vector<uint32_t> he_vert, he_twin, he_uv, he_nrm;  // 4 per saved quad
        std::vector<uint8_t> he_flags;        // 4 per saved quad
        std::vector<uint8_t> bad_before;      // per saved quad: negative scaled Jacobian before (or merged
                                              // with a quad that had one)
        std::vector<Vec3f> normal_before;     // per saved quad: diagonal normal before
        std::vector<float> uv_area_before;    // per saved quad: signed UV area before (0: none or no UVs)
        std::vector<uint32_t> verts;          // saved vertices
        std::vector<Vec3f> v_pos;
        std::vector<Quadric> v_quadric;       // per saved vertex when the store has quadrics (a move
                                              // re-writes its vertex's quadric: feature_turn_collapse.cpp)
        std::vector<uint32_t> v_out;
        std::vector<uint8_t> v_flags;
        size_t uv_size = 0, nrm_size = 0;
        uint32_t live_faces = 0, live_vertices = 0;
        Touched touched;                      // what the trial's operation and cascade touched
        std::vector<uint32_t> removed_doublets;  // vertices the cascade's plain doublet removals deleted
        double doublet_loss = 0;              // world units, set by check_polychord_collapse's trial
                                              // (polychord_collapse.h); 0 otherwise
    } trial;

    // Kept for the operators' calling convention: the maps need no sizing (no-op).
    void fit(const QuadStore& s);
    // A stamp no entry carries yet; on wrap-around every mark is reset.
    uint32_t new_stamp();
    // Forgets every mark (all stamps taken so far become void); O(1). Call only between operations.
    void recycle();
    // Bytes held by the maps (their slot arrays).
    size_t bytes() const;
    // Makes sure the next n stamps do not wrap around (call before taking several that must coexist).
    void reserve_stamps(uint64_t n);
};

// Trial application: the geometric check of every operator (the "no inverted quad" rule). Every operator
// is applied for real, with the doublet cascade the driver runs after it (collapse_doublets saves what
// each doublet removal writes while a trial is active), its result is judged, and the store is put back
// bit for bit (columns, v_out choices, live counts, appended UV / normal entries). Judged on every quad
// the operation or its cascade wrote or moved: a quad whose scaled Jacobian (metrics.h, the very formula
// the statistics use, on the same float positions) is negative after but was not before, or whose
// diagonal normal turned by 90 degrees or more, or whose signed UV area (shoelace over its corners' UVs)
// changed sign (a UV flip), refuses the operation (Reject::normal_flip). A quad a
// doublet removal merged counts as "negative before" when either of its two quads was: so the number of
// negative-SJ quads never grows, and a level never has more than its input. Cost: one extra application
// and restore per checked candidate, O(stars of the vertices written).
void trial_begin(const QuadStore& s, OpScratch& sc);
// Saves the vertex v and every quad around it (call before the operation writes them).
void trial_save_star(const QuadStore& s, uint32_t v, OpScratch& sc);
// Whether a UV seam edge of quad f (kHSeam) has the same UVs on its two sides at both ends: the seam
// closed and two charts became one. trial_end refuses an operation that leaves one (Reject::feature).
bool seam_closed(const QuadStore& s, uint32_t f);
// Saves one quad (no-op when already saved).
void trial_save_face(const QuadStore& s, uint32_t f, OpScratch& sc);
// A doublet removal merged quad `gone` into `kept` (both saved).
void trial_note_merge(uint32_t kept, uint32_t gone, OpScratch& sc);
// Judges the saved quads as they are now, restores the store, and returns Reject::normal_flip (a fold, a
// new negative scaled Jacobian, a UV flip), Reject::feature (a seam closed: seam_closed) or none. With
// keep_if_good the store is restored only when the verdict is not none.
Reject trial_end(QuadStore& s, OpScratch& sc, bool keep_if_good = false);

// Signed area of quad f in UV space (counter-clockwise positive); 0 without UVs or with a corner without.
double signed_uv_area(const QuadStore& s, uint32_t f);

// Is the scaled Jacobian of the quad with these corners negative (quad_scaled_jacobian < 0)?
bool negative_scaled_jacobian(Vec3f p0, Vec3f p1, Vec3f p2, Vec3f p3);
bool negative_scaled_jacobian(const QuadStore& s, uint32_t f);

// Sets v_out[v] and the kVBoundary flag of v from its current orbit, given any live half-edge leaving
// v (walks clockwise to the boundary half-edge, if any). O(valence).
void relink_vertex(QuadStore& s, uint32_t v, uint32_t any_outgoing);

// Per-corner attributes of a merged vertex placed at `place`: `corners` are the half-edges (corners) that
// now belong to it, in runs by `member` (which of the merged vertices each came from); call it before the
// corners are relabelled and before the vertex moves (it reads their quads as they were).
// UVs (issue 5: "interpolated within its chart"; projection rather than an attribute quadric):
//  - no seam through any member (each carries one UV index) and they differ: one new UV, the UV of
//    `place` projected onto the old quads around the members and the quads the collapse removes
//    (removed_quads: they cover the place between the members) (nearest point of their triangles,
//    interpolated linearly). The mean of the members' UVs is right only when `place` is their centroid;
//    the quadric placement puts the vertex elsewhere, and the projection gives the texture point that
//    is actually there (the surface the chart maps). An attribute quadric (Hoppe 1999) would also move
//    the position to fit the UVs, which the placement here does not allow; the projection needs no extra
//    per-vertex state.
//  - members on a seam (with seams as features they are feature vertices, and the merged vertex takes
//    the place of one, or a point of the seam edge between two): the other members' corners take the
//    first seam member's UV of their own chart (the nearest one in UV space: charts are disjoint there),
//    so each chart has one UV at the merged vertex and no chart splits. Along a seam edge that is that
//    end's UV, not the interpolated one (known approximation).
// Normals: when every member carries one index and they differ, one new entry, their renormalised mean.
void blend_corner_attributes(QuadStore& s, const std::vector<uint32_t>& corners, const std::vector<uint32_t>& member,
                             const uint32_t* removed_quads, uint32_t n_removed, Vec3f place);

// The geometric part of every check: would the quad with corners p (before) and q (after) fold over
// (its diagonal normal turns by more than 90 degrees, or collapses to zero) or get a corner that is
// non-convex (corner normal against the quad normal; straight is allowed) when none was before? Corners in
// skip_corners (bit k: corner k) are not tested for convexity: a vertex about to become a doublet has
// one non-convex corner whatever its position (its two corners sum to 360 degrees).
bool quad_folds(const Vec3f p[4], const Vec3f q[4], uint32_t skip_corners = 0);

}  // namespace qlod
