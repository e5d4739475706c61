// SPDX-License-Identifier: MIT
// qlod's library API: one header, one call. Give build_lods() a mesh (quads, or any polygons: they are
// split into quads by one Catmull-Clark step first, Daniels et al. 2008 Sec. 4.1) and a LodSettings;
// it returns the chain of levels (the cleaned input first, then one per target), each with its quads
// and its figures: % ideal vertices, worst valence, scaled Jacobians and the Hausdorff distance to the
// input. The levels are QMS simplifications (Daniels, Silva, Shepherd, Cohen, "Quadrilateral Mesh
// Simplification", SIGGRAPH Asia 2008) followed by the a-posteriori smoothing of their Sec. 3.5.
//
// This header depends on the standard library only. After `cmake --install`, use it with
//   find_package(qlod REQUIRED)
//   target_link_libraries(app PRIVATE qlod::qlod)
//   #include <qlod/qlod.h>
// Errors are returned, never thrown: LodResult::ok, error_kind and error (one line).
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace qlod {

// A polygon mesh as flat arrays.
struct LodMesh {
    std::vector<float> positions;      // x, y, z per vertex
    std::vector<uint32_t> indices;     // the faces' vertex indices, counter-clockwise, face after face
    std::vector<uint32_t> face_sizes;  // corners per face; empty: every face is a quad (4 indices each)
    std::vector<float> uvs;            // empty, or u, v per corner (one pair per entry of indices)

    size_t num_vertices() const { return positions.size() / 3; }
    size_t num_faces() const { return face_sizes.empty() ? indices.size() / 4 : face_sizes.size(); }
};

struct LodSettings {
    double ratio = 0.25;                // each level keeps this share of the previous level's quads ...
    uint32_t levels = 4;                // ... for this many levels after the input
    std::vector<uint32_t> target_quads; // or explicit quad counts, finest first (overrides ratio and levels)
    double max_error = std::numeric_limits<double>::infinity();  // collapses' RMS quadric distance / bbox diagonal
    double alpha_q = 0.049, alpha_d = 0.001, alpha_v = 0.95;     // the priority weights (sum 1; priority.h)
    double feature_angle = 0;           // > 0: edges with a dihedral angle above this (degrees) are features
    bool smooth = true;                 // the a-posteriori smoothing of every level but the input
    bool measure = true;                // Hausdorff distance of every level to the input
    uint64_t hausdorff_samples = 200000;  // area-weighted face samples per direction
};

struct LodLevelStats {
    uint32_t level = 0;          // 0: the cleaned input
    uint32_t target = 0;         // the quad count asked for (level 0: its own)
    uint32_t quads = 0, vertices = 0;
    bool reached = true;         // quads <= target
    std::string stop_reason;     // "reached", or why the chain stopped short
    double ideal_pct = 0;        // interior vertices of valence 4, boundary ones of valence 3, in %
    uint32_t worst_valence = 0;
    double sj_min = 0, sj_mean = 0;  // scaled Jacobian of the quads
    double hausdorff = 0, hausdorff_rel = 0;  // to the input, absolute and / its bbox diagonal (0 unless measured)
    double seconds = 0;          // simplification time of this level
};

struct ChainLevel {
    LodMesh mesh;                // quads only (face_sizes empty); uvs when the input had them
    LodLevelStats stats;
};

struct LodResult {
    bool ok = false;
    int error_kind = 0;          // 0 ok; else the command line's exit code class: 2 usage, 3 bad input,
                                 // 4 I/O, 5 memory (exhausted), 6 internal
    std::string error;           // one line
    std::vector<ChainLevel> levels;  // finest (the cleaned input) first
};

// Builds the chain. Not reaching a target is a result (stats.reached false), not an error.
LodResult build_lods(const LodMesh& input, const LodSettings& settings = {});

// The library's version, "MAJOR.MINOR.PATCH".
const char* version();

}  // namespace qlod
