// SPDX-License-Identifier: MIT
// compute_stats(): connectivity and element-quality metrics of any polygon soup (the figures of
// Table 1 and Fig. 7 in Daniels et al. 2008, "Quadrilateral mesh simplification").
//
// Connectivity comes from sorting the half-edge keys (no hash or map node per edge); the genus is
// taken from the Euler characteristic per component with non-manifold vertices split into their
// face fans, so it is the genus of the surface build_store() would make. Quality is measured per
// quad: corner angles and the scaled Jacobian. Every figure is deterministic (same input, same
// output, whatever the thread count). Rules are stated on the fields and repeated in the JSON
// (stats_json.h) so a reader never has to guess.
#pragma once

#include <cstdint>
#include <vector>

#include "soup.h"
#include "vec.h"

namespace qlod {

struct StatsSettings {
    uint32_t angle_bins = 18;  // corner-angle histogram: this many equal bins over [0, 180] degrees
    uint32_t sj_bins = 20;     // scaled-Jacobian histogram: this many equal bins over [-1, 1]
};

// Equal-width bins: edges.size() == counts.size() + 1; bin i holds edges[i] <= x < edges[i+1], the last
// bin also holds x == edges.back().
struct Histogram {
    std::vector<double> edges;
    std::vector<uint64_t> counts;
};

// The valence rule of ideal_pct, critical and worst_valence (also written into the JSON).
constexpr const char* kIdealRule = "interior vertex valence 4, boundary vertex valence 3";

struct MeshStats {
    // Counts. A face of k corners has k sides; a side whose two corners are the same vertex is no edge.
    uint64_t vertices = 0;               // positions in the soup
    uint64_t unreferenced_vertices = 0;  // positions no face uses (left out of every other figure)
    uint64_t faces = 0;
    uint64_t triangles = 0;              // faces with 3 corners
    uint64_t quads = 0;                  // faces with 4 corners
    uint64_t polygons = 0;               // faces with 5 or more corners
    uint64_t degenerate_faces = 0;       // faces with fewer than 3 corners or a repeated vertex
    uint64_t edges = 0;                  // distinct undirected vertex pairs
    uint64_t boundary_edges = 0;         // edges with exactly one face side
    uint64_t nonmanifold_edges = 0;      // edges with more than two face sides
    uint64_t nonmanifold_vertices = 0;   // vertices whose faces form more than one fan across edges
    uint64_t orientation_conflicts = 0;  // two-sided edges whose two sides run the same way
    // Topology. Vertices are counted per fan (a non-manifold vertex counts once per fan).
    uint64_t boundary_loops = 0;         // cycles of boundary edges
    uint64_t components = 0;             // faces connected across shared edges
    int64_t euler = 0;                   // V - E + F with V counted per fan
    // False when the faces across two-sided edges cannot all be oriented alike (a Moebius band; edges
    // with more than two faces are ignored here); orientation_conflicts alone can be fixed by flipping.
    bool orientable = true;
    // Sum over components of (2 - chi_c - b_c) / 2; -1 (JSON null) when undefined: some edge has more
    // than two faces, or a component gives an odd or negative value (non-orientable, or inconsistent).
    int64_t genus = -1;
    // Valences (number of distinct edges at a referenced vertex), by kIdealRule.
    double ideal_pct = 0;                // 100 * ideal / referenced vertices
    uint64_t critical = 0;               // referenced vertices that are not ideal
    uint32_t worst_valence = 0;          // the valence farthest from its ideal (ties: the larger valence)
    uint64_t boundary_vertices = 0;      // referenced vertices on a boundary edge
    uint64_t interior_irregular = 0;     // referenced interior vertices whose valence is not 4
    uint32_t max_valence = 0;
    // Quad quality. Scaled Jacobian of a quad p0..p3: the minimum over its corners i of
    // dot(n, e_in x e_out) / (|e_in| |e_out|), e_in = p_i - p_(i-1), e_out = p_(i+1) - p_i, n the unit
    // normal along (p2 - p0) x (p3 - p1) (the diagonals' cross product, which is half the sum of the four
    // corner cross products, so both usual choices agree). 1 for a rectangle, 0 with three collinear
    // corners, negative when the quad is not convex. 0 for a quad with a zero-length edge or zero normal.
    // NaN (JSON null) when there are no quads.
    double sj_min = 0;
    double sj_mean = 0;
    double sj_p5 = 0;                    // 5th percentile, nearest rank: the ceil(0.05 n)-th smallest
    double sj_below_0_3_pct = 0;         // 100 * (quads with sj < 0.3) / quads
    uint64_t degenerate_quads = 0;       // quads with a zero-length edge or a zero normal
    Histogram sj_hist;                   // per quad, over [-1, 1]
    // Angle between the two edges at every quad corner, in degrees, in [0, 180] (unsigned: a reflex
    // corner of 200 degrees counts as 160), rounded to 1e-6 degrees before binning so that right
    // angles land in the bin that starts at 90.
    Histogram angle_hist;
    double angle_min = 0, angle_max = 0; // NaN when there are no quads
    // Bounding box of the referenced vertices (all zero when there are none).
    Vec3d bbox_min{0, 0, 0}, bbox_max{0, 0, 0};
    double bbox_diagonal = 0;
};

// Computes every figure above. Working memory, freed on return: 21 B per corner (sorted side keys 8,
// corner-to-face 4, two union-finds 8, a flag 1), 18 B per vertex, 25 B per quad (17 per other face).
// Faces must refer to existing vertices (the readers check it).
MeshStats compute_stats(const PolygonSoup& mesh, const StatsSettings& settings = {});

// Scaled Jacobian of one quad (the rule above); exposed for tests and for the QMS quality checks.
double quad_scaled_jacobian(Vec3d p0, Vec3d p1, Vec3d p2, Vec3d p3);

}  // namespace qlod
