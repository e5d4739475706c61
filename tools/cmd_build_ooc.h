// SPDX-License-Identifier: MIT
// The out-of-core branch of `qlod build` (issue 6): when --memory is below the in-core working set, the
// chain is built by block passes (block_simplify.h) in a scratch directory, then finished in core; a
// budget below the block path's own minimum is refused up front, stating it (issue 7).
//
// Method: the caller checks the in-core working set first (memory_budget.h); when it does not fit it calls
// check_out_of_core_budget() before building the store, then build_lod_chain_out_of_core() instead of
// build_lod_chain(). The stores of the block passes live as mapped column files in a scratch directory
// (scratch_dir.h: PARENT/qlod-scratch-XXXXXX, PARENT = --scratch DIR or the output's directory), removed
// when the function returns, on error, and on SIGINT/SIGTERM.
#pragma once

#include <cstdint>
#include <string>

#include "block_simplify.h"
#include "gltf_write.h"
#include "scratch_dir.h"
#include "soup.h"
#include "stream_ingest.h"
#include "lod.h"
#include "memory_budget.h"
#include "status.h"
#include "store.h"

namespace qlod::cli {

struct OutOfCoreOptions {
    uint64_t budget = 0;      // --memory, bytes
    std::string output;       // the output path (the default scratch directory goes beside it)
    std::string scratch_dir;  // --scratch DIR (the parent of the scratch directory); empty: beside the output
    bool check = false;       // --check: validate() after every block pass
};

// What the whole in-core command needs for an input (`qlod build` without the file-backed path): the
// in-core working set (memory_budget.h, the process included) and 1 KiB per quad for what comes after the
// simplification (the levels' stats, glTF primitives, Draco encoding and the Hausdorff measure: an
// allowance; `memcap 128M qlod build` of a 113,664-quad input whose working set, 35 MiB, fits, was killed
// measuring and writing with the working set alone as the test). Above the budget, a PLY input takes the
// file-backed path.
uint64_t in_core_command_bytes(const WorkingSetInput& in);

// The least --memory the build runs in: the block path's minimum (its fixed allowance plus two blocks of
// the smallest size, with the pass stores in scratch files), or the in-core working set when smaller.
uint64_t out_of_core_minimum(const WorkingSetInput& in);

// ok when budget >= out_of_core_minimum(in); else Status budget "<what>: --memory B is below the minimum
// working set of N for Q quads (blocks of at least K quads out of core; in core it needs I)".
Status check_out_of_core_budget(uint64_t budget, const WorkingSetInput& in, const std::string& what);

// build_lod_chain() within the budget: level 0 is the input (a snapshot, as build_lod_chain), the levels
// that do not fit come from block passes, the rest from simplify() in core; every LevelInfo as
// block_simplify() says. `store` ends as the last level (mapped files of the removed scratch directory).
Status build_lod_chain_out_of_core(QuadStore& store, const SimplifySettings& settings, const OutOfCoreOptions& o,
                                   LodChain& out, BlockResult* blocks = nullptr);

// --- The file-backed path (a PLY input whose in-core working set is above --memory) ---------------------
// The input is never read into memory: stream_ingest() (half the budget for its sort runs) makes a
// file-backed store in the scratch directory, block_simplify() (presorted) runs the block passes there and
// then the in-core phase. Each level is kept according to what it costs: a level whose in-core working set
// (memory_budget.h) fits the budget, and whose encoding does too (an allowance of 1 KiB per quad for the
// soup, its stats, the glTF primitives and Draco), is snapshotted as a soup (as build_lod_chain does) and
// Draco-encoded at the end; a larger one, the input included, is written at once into a scratch file as
// plain glTF data (gltf_store_level.h) when want_streamed, and never held in memory; the glTF writer then
// Draco-encodes it a chunk of chunk_quads_for_budget(budget) quads at a time (gltf_write.h), one primitive
// per chunk. Hausdorff distances are not measured on this path (the input is not in memory) and the
// levels are not smoothed: both are logged.

// Vertex and face counts from a PLY header (ply_header.h, the readers' own parser), without reading the
// body; uv: it has texture coordinates (per vertex or per corner). bad_input when the
// header is malformed, io when unreadable.
Status read_ply_counts(const std::string& path, uint64_t& vertices, uint64_t& faces, bool& uv);

// The same for OBJ (one pass counting `v`, `f` and `vt` statements, about a second per gigabyte) and OFF
// (the counts of its header, ASCII or binary). Used to choose the out-of-core path before reading; the
// readers check the files in full later.
Status read_text_counts(const std::string& path, uint64_t& vertices, uint64_t& faces, bool& uv);

struct StreamedBuildOptions {
    uint64_t budget = 0;
    std::string input, output;
    std::string scratch_dir;    // --scratch parent; empty: beside the output
    bool want_streamed = true;  // write levels that do not fit into scratch files (glTF output)
    bool keep_quads = false;    // their triangle order (gltf_store_level.h)
    bool check = false;
    int threads = 0;            // ingest threads (0: all)
    bool progress = true;       // Progress bars/lines of the block passes
    uint32_t block_quads = 0;   // BlockSettings::block_quads (tests: small blocks under a tiny budget)
    std::string obj_dir;        // --obj-dir (existing): every level also as obj_dir/lodK.obj, from the store
};

struct StreamedLevel {
    LevelInfo info;
    bool in_memory = false;    // mesh holds the level
    PolygonSoup mesh;
    bool streamed = false;     // file holds the level (in the scratch directory)
    GltfStreamedLevel file;
};

struct StreamedChain {
    std::vector<StreamedLevel> levels;  // input first
    SimplifyResult result;              // reason, input and final quads
    IngestReport ingest;
    BlockResult blocks;
    double diagonal = 0;                // of the input's bounding box
};

// The chain as described above; `scratch` must be created by the caller and outlive the use of the
// streamed level files. Status: what stream_ingest and block_simplify return, io for scratch files.
Status build_lod_chain_streamed(const SimplifySettings& settings, const StreamedBuildOptions& o, ScratchDir& scratch,
                                StreamedChain& out);

}  // namespace qlod::cli
