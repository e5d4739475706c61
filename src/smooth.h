// SPDX-License-Identifier: MIT
// smooth_quads(): the a-posteriori smoothing of Daniels et al. 2008 (Sec. 3.5), after Zhang, Bajaj and
// Xu 2007, "Surface smoothing and quality improvement of quadrilateral/hexahedral meshes with geometric
// flow": vertices move along their normal to remove noise while keeping the volume, and in their tangent
// plane to improve the quads' aspect ratio; applied once per level after simplification.
//
// Method, per iteration: 1. normal step: Taubin's lambda|mu pair (Taubin 1995) of the umbrella
// Laplacian's normal component (a low-pass filter that, unlike one Laplacian step, barely shrinks),
// then on closed meshes one uniform shift along the normals that restores the enclosed volume.
// 2. tangential step (Zhang et al.'s mass centre): toward the area-weighted centroid of the adjacent
// faces' centres (or of the quads' parallelogram completions), projected onto the tangent plane, then
// optionally slid back onto a reference surface (closest point, closest_point.h). Boundary and feature
// vertices move only along their curve (toward the arc-length midpoint of the polyline through their
// two curve neighbours), and so do vertices on creases sharper than crease_angle; corners (feature/boundary
// valence other than 2, or a curve turning more than corner_angle) never move. Every move is Gauss-Seidel (in place, vertex order) and is checked against
// the vertex's quads: it is halved up to four times, then dropped, when a quad would get a scaled
// Jacobian below min(its old minimum, min_sj) or a quad normal would turn over; a tangential move must
// also not lower the sum of its quads' scaled Jacobians (unless it untangles an inverted quad) and, with
// a reference, not take v, its edge midpoints or face centres farther from the reference (keep_distance:
// measured on spot, blub and fandisk at 1/4, 1/16, 1/64 it keeps the Hausdorff distance unchanged). So no
// quad is ever made inverted, and none gets worse than it was below min_sj.
#pragma once

#include <cstdint>
#include <functional>

#include "closest_point.h"
#include "soup.h"
#include "status.h"

namespace qlod {

struct SmoothSettings {
    uint32_t iterations = 5;            // rounds of normal + tangential steps
    // Normal step (noise removal): Taubin lambda|mu along the vertex normal; lambda 0 turns it off.
    double normal_lambda = 0.0;
    double normal_mu = -0.53;           // the second (inflating) factor, |mu| slightly above lambda
    bool keep_volume = true;            // closed meshes: shift along the normals to the initial volume
    // Tangential step (element quality).
    double tangential = 0.5;            // share of the way to the target per iteration (0: off)
    enum class Target : uint8_t {
        mass_centre,   // Zhang et al. 2007: area-weighted mean of the adjacent faces' centroids
        parallelogram, // area-weighted mean of the positions that make each adjacent quad a parallelogram
    } target = Target::mass_centre;
    // Reprojection of the free vertices after each tangential move, onto the reference surface.
    enum class Reproject : uint8_t {
        none,     // stay in the tangent plane
        surface,  // onto the closest point of the reference surface
        offset,   // onto the closest point, plus the vertex's offset from the surface before the move
    } reproject = Reproject::offset;
    bool keep_distance = true;          // with a reference: refuse tangential moves that take v, its edge
                                        // midpoints or face centres farther from it than they were ...
    double distance_slack = 1.0;        // ... times this (so the Hausdorff distance barely moves)
    bool project_first = false;         // before the iterations, put every vertex on the reference surface,
                                        // crease, curve and corner vertices too (checked like every move;
                                        // remesh.h's quarter variant: its split's crease points sat off the
                                        // surface, rocker-arm's worst vertex 0.84 -> 0.51 % of the diagonal)
    bool untangle = false;              // before and after the iterations, move the vertices of quads with a
                                        // negative scaled Jacobian (not those on an open edge or a given
                                        // feature edge) by compass search to raise their quads' worst
                                        // scaled Jacobian, their other quads' normals kept
    // Constraints.
    double min_sj = 0.2;                // a move may not take a quad's scaled Jacobian below min(this, before)
    double corner_angle_deg = 40;       // a boundary/feature vertex whose curve turns more than this is fixed
    double crease_angle_deg = 40;       // edges whose two faces' normals differ more than this act as feature
                                        // edges (sharp creases not annotated in the input); >= 180: off
    // Called after each iteration with the iterations done and asked for (a progress display; cheap).
    std::function<void(uint32_t done, uint32_t iterations)> progress;
};

struct SmoothResult {
    uint32_t free_vertices = 0;     // move in 3D (normal and tangent)
    uint32_t curve_vertices = 0;    // move along a boundary or feature curve
    uint32_t fixed_vertices = 0;    // corners, non-manifold spots, unused vertices
    uint64_t moves = 0;             // moves applied (all steps, all iterations)
    uint64_t halved = 0;            // moves shortened by the quality check
    uint64_t dropped = 0;           // moves left out by the quality check
    uint64_t untangled = 0;         // vertex moves of the untangling step
    uint64_t inverted_after = 0;    // quads with a negative scaled Jacobian at the end
    double sj_mean_before = 0, sj_mean_after = 0;  // mean scaled Jacobian over the quads
    double sj_min_before = 0, sj_min_after = 0;
};

// Smooths `mesh` in place (positions only; connectivity, attributes and feature edges unchanged).
// `reference`: the surface to reproject onto (e.g. the input of the LOD chain); null: the mesh as it
// enters. Faces of any size take part; only quads are checked. Feature edges are mesh.feature_edges.
// Status: usage for bad settings (negative iterations share, min_sj outside [-1, 1]).
Status smooth_quads(PolygonSoup& mesh, const SurfaceProjector* reference, const SmoothSettings& settings,
                    SmoothResult* result = nullptr);

}  // namespace qlod
