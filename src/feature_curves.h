// SPDX-License-Identifier: MIT
// (Not named features.h: that name is glibc's <features.h>, which src/ on the include path would shadow.)
// Feature curves (Daniels et al. 2008, Sec. 3.4 "Sharp Features"): which edges are features, which
// vertices lie on them and which are corners, and where a merged vertex that holds feature vertices goes.
//
// Sources of feature edges, or-ed: edges flagged in the input (OBJ `l` lines, `--features FILE`: the soup's
// feature_edges, flagged by build_store), edges whose dihedral angle exceeds a threshold, UV seams (the
// two sides carry different UVs: charts stay whole) and material boundaries. Vertices on a feature edge get
// kVFeature; corners (kVCorner, never moved) are the vertices whose feature valence (feature edges at
// them) is not 2, and feature vertices on an open boundary. The operators then keep the feature graph
// homeomorphic: two corners never merge, feature vertices merge only with each other along a feature
// edge (or with non-feature vertices, taking the feature vertex's place; a corner absorbs non-feature
// vertices so too, as the paper's degree-3 link condition allows), two feature edges never become one,
// and a doublet whose two edges are features goes by the synchronised collapse of its two quads (a
// collapse whose cascade would leave a doublet it cannot remove is refused).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "status.h"
#include "store.h"

namespace qlod {

struct FeatureSettings {
    double angle_deg = 0;             // > 0: edges whose quads' normals differ by more than this are features
    bool uv_seams = true;             // UV seams are features (kHSeam too)
    bool material_boundaries = true;  // edges between quads of different materials are features (kHMaterial too)
};

struct FeatureReport {
    uint32_t input_edges = 0;     // edges already flagged (OBJ `l` lines, --features)
    uint32_t angle_edges = 0;     // edges over the dihedral angle
    uint32_t seam_edges = 0;      // UV seams
    uint32_t material_edges = 0;  // material boundaries
    uint32_t edges = 0;           // feature edges in all (each counted once)
    uint32_t vertices = 0;        // vertices on a feature edge
    uint32_t corners = 0;         // of those, corners
};

// Flags kHFeature (and kHSeam, kHMaterial) on both half-edges of every feature edge, then recomputes
// kVFeature and kVCorner of every live vertex from the flagged edges. O(half-edges). Allocates
// he_flags when it was empty and some edge is a feature.
void annotate_features(QuadStore& store, const FeatureSettings& settings, FeatureReport* report = nullptr);
// Whether the two sides of interior half-edge h carry different UVs at either end (corner UVs compared by
// index, then by value): the test by which annotate_features flags a UV seam (kHSeam), and by which a
// trial application must not close one (ops.h seam_closed).
bool uv_sides_differ(const QuadStore& store, uint32_t h);

// Recomputes kVFeature / kVCorner from the kHFeature edges alone (after flags were set by hand).
void mark_feature_vertices(QuadStore& store, FeatureReport* report = nullptr);

// Reads a feature file: one edge per line, two vertex indices separated by blanks; `#` starts a comment;
// blank lines are skipped. Indices are 1-based, as in OBJ, unless some index is 0 (then all are 0-based)
// or the first statement is `base 0` or `base 1`, which says so. Appends the pairs, 0-based, to `pairs`.
// Errors: "FILE:LINE: what is wrong" (not two integers, an index past num_vertices).
Status read_feature_file(const std::string& path, size_t num_vertices, std::vector<uint32_t>& pairs);

// Where a merged vertex of the group goes, given the placement asked for: a corner's (or locked
// member's) position when the group holds one; unchanged when no member is a feature vertex; the
// feature vertex's position when one is; the point of the feature edge between two
// feature members nearest to `proposed` when two are (the operators allow no other case, corners never
// merge). So feature curves never leave their place, they only lose vertices. Without feature members, a
// group that holds open-boundary vertices goes to the position of the boundary member nearest to
// `proposed`: boundary vertices stay at input boundary positions.
Vec3f feature_constrained_position(const QuadStore& store, const uint32_t* group, uint32_t n, Vec3f proposed);

}  // namespace qlod
