// SPDX-License-Identifier: MIT
// build_store(): connectivity from a quad soup; store_to_soup(): back again for writers and metrics.
#pragma once

#include <cstdint>

#include "soup.h"
#include "status.h"
#include "store.h"

namespace qlod {

struct BuildSettings {
    StoreBacking backing;            // where the store's columns live
    bool fix_orientation = true;     // flip faces to agree with their neighbours where possible
};

// What cleaning did to the input; every count is reported by `qlod stats` and the build report.
struct BuildReport {
    uint32_t degenerate_faces = 0;       // repeated vertex or zero area: dropped
    uint32_t duplicate_faces = 0;        // same vertex set as an earlier face: dropped
    uint32_t nonmanifold_edges = 0;      // edges shared by more than two faces (or twice in one direction): split
    uint32_t nonmanifold_vertices = 0;   // vertices whose faces form several fans: split into one vertex per fan
    uint32_t unreferenced_vertices = 0;  // vertices no face uses: dropped
    uint32_t flipped_faces = 0;          // faces reoriented to agree with their neighbours
    uint32_t orientation_conflicts = 0;  // edges left cut because no consistent orientation exists (Moebius)
    uint32_t non_quad_faces = 0;         // faces that are not quads (build_store refuses them)
    uint32_t feature_edges = 0;          // soup feature edges found in the mesh and flagged
};

// Builds a QuadStore from a soup whose faces are all quads (split other inputs first, catmull_clark.h).
// Twins are found by sorting half-edge keys: no hash or map node per edge. Bad topology is cleaned as
// BuildReport says; the result passes validate(). Memory: 8 B per half-edge key (32 B per quad) plus
// a 4 B permutation per half-edge while sorting, on top of the store itself.
Status build_store(const PolygonSoup& soup, QuadStore& out, BuildReport& report, const BuildSettings& settings = {});

// Writes the live quads of a store into a soup (vertices renumbered densely, attributes kept).
void store_to_soup(const QuadStore& store, PolygonSoup& out);

}  // namespace qlod
