// SPDX-License-Identifier: MIT
// stream_ingest(): a quad mesh larger than RAM turned into a file-backed QuadStore in a scratch
// directory, within a memory budget, without ever holding the whole input in anonymous memory
// (issue 6, the out-of-core ingest). The in-core path is build_store() (build_store.h).
//
// Method, one pass or one external sort (external_sort.h) per stage, each sized from the budget:
//  1. read the input once, in order, into file-backed columns (PLY: ply_stream.h, sized from its
//     header; OBJ and OFF: their readers filling a file-backed soup, scratch_soup.h; glTF in core);
//  2. drop quads with a repeated vertex or zero area (as build_store), mark referenced vertices;
//  3. order vertices along the Morton curve of their positions (morton_order.h): external sort of
//     (code, index, position); unreferenced vertices are dropped;
//  4. order quads by their smallest new vertex index (then input order): external sort;
//  5. twins: external sort of half-edge keys (min vertex, max vertex, half-edge); a run of two
//     half-edges in opposite directions is a twin pair; a run of three or more, or two in the same
//     direction, is left cut (boundary) and counted (faces are not reoriented here);
//  6. vertices whose quads form several fans are split (one vertex per extra fan, as build_store),
//     then v_out and the boundary flags (QuadStore::rebuild_vertex_links, one linear pass).
// Every sort key is unique, so the store is byte-identical for any budget and any thread count.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "scratch_dir.h"
#include "status.h"
#include "store.h"

namespace qlod {

struct IngestSettings {
    size_t memory_budget = size_t(256) << 20;  // bytes of anonymous memory for sort runs, merge blocks, bitmaps
    int threads = 0;                           // TBB threads; 0: all cores
};

struct IngestReport {
    uint64_t input_vertices = 0, input_faces = 0;
    uint32_t vertices = 0, quads = 0;      // in the store
    uint32_t degenerate_faces = 0;         // repeated vertex or zero area: dropped
    uint32_t unreferenced_vertices = 0;    // no quad uses them: dropped
    uint32_t nonmanifold_edges = 0;        // edges of three or more half-edges: left cut
    uint32_t same_direction_edges = 0;     // edges whose two half-edges run the same way: left cut
    uint32_t nonmanifold_vertices = 0;     // vertices added, one per extra fan around a vertex
    uint32_t boundary_halfedges = 0;       // half-edges without a twin in the store
    uint64_t bytes_read = 0;               // input file size
    uint64_t bytes_written = 0;            // scratch bytes written: columns and sort runs
    uint32_t sort_runs = 0;                // sorted runs spilled to disk, all sorts
    uint32_t merge_passes = 0;             // merge passes over runs on disk, all sorts
    size_t peak_run_bytes = 0;             // largest run buffer in memory
    double seconds_read = 0, seconds_clean = 0, seconds_vertex_order = 0, seconds_face_order = 0,
           seconds_twins = 0, seconds_links = 0;
};

// Reads INPUT (.ply, .obj, .off streamed; .gltf/.glb in core) into out, whose columns become files of scratch
// (which must outlive out's use). bad_input: malformed input, a face that is not a quad (the
// out-of-core path needs quads); io: unreadable input, or a full scratch disk ("DIR: no space left
// on device ..."). On error out is left empty.
Status stream_ingest(const std::string& input, ScratchDir& scratch, QuadStore& out, IngestReport& report,
                     const IngestSettings& settings = {});

}  // namespace qlod
