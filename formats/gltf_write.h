// SPDX-License-Identifier: MIT
// write_gltf_lods(): a whole LOD chain as one glTF 2.0 asset (.glb or .gltf), progressive.
//
// Layout (GLTF-DRACO-NOTES.md): one mesh and one node per level; the finest node carries
// MSFT_lod {ids: the coarser nodes, finest to coarsest} and is the only node in the scene; MSFT_lod
// is in extensionsUsed only. Node extras: "MSFT_screencoverage" (finest node, one value per level,
// see screen_coverage()) and "qlod" {level, error_abs, error_rel, quads, polygons, triangles,
// vertices, bytes, stats}. Every primitive is KHR_draco_mesh_compression (Draco ExpertEncoder on
// deduplicated attribute values, except with keep_quads; one
// explicit quantization box for positions and one for UVs shared by all levels, so levels never
// crack against each other; accessor counts from the encoder, min/max from decoding the blob
// again) unless draco is off, then plain accessors. In a .glb each level's bytes are contiguous in
// the BIN chunk, coarsest level first (a range request for the first bytes gets the coarsest
// level); a .gltf gets one .bin per level, <stem>_lod<k>.bin. split also writes <stem>_lod<k>.<ext>,
// one standalone asset per level (split .gltf files share the main file's .bin files). Attributes: POSITION, NORMAL (per level, sharp at feature edges),
// TEXCOORD_0 when the level has UVs; one primitive per material; see gltf_level_mesh.h.
//
// keep_quads: triangles in FB_ngon_encoding order (declared in extensionsUsed and on every
// primitive) and Draco's sequential encoding, which keeps that order (Edgebreaker does not). A
// reader rebuilds the polygons from the runs of consecutive triangles that share their first index:
// (a,b,c), (a,c,d) is the quad (a,b,c,d); read_gltf() (gltf.h) does so, welding the vertices that
// glTF split at normal and UV seams by their identical positions.
//
// Every file is written atomically (temporary in the same directory, then renamed): an error leaves
// no partial output and keeps an existing file.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "soup.h"
#include "status.h"
#include "store.h"

namespace qlod {

struct GltfWriteSettings {
    int qp = 14, qn = 10, qt = 12;  // Draco quantization bits: positions, normals, texture coordinates (1..30)
    bool draco = true;              // KHR_draco_mesh_compression; false: plain accessors
    bool keep_quads = false;        // FB_ngon_encoding order + Draco sequential encoding (see above)
    bool split = false;             // also write one standalone file per level, <stem>_lod<k>.<ext>
    int encode_speed = 5;           // Draco speed options, 0 (smallest) .. 10 (fastest), as gltf-transform's defaults
    int decode_speed = 5;
    double pixel_error = 1.0;       // MSFT_screencoverage: on-screen error allowed, in pixels ...
    double screen_pixels = 1080.0;  // ... on a screen this many pixels high
    std::string material_source;    // input file whose material definitions are copied (.gltf, .glb, .obj + mtllib)
    std::string generator = "qlod"; // asset.generator
    // Streamed levels (below) with draco: encoded in chunks of this many quads of their storage order,
    // one primitive each (a chunk's memory is that of an in-memory level of its size; at most
    // kStreamedChunksInFlight chunks are encoded at once, whatever the thread count, and the chunking
    // does not depend on it, so the bytes do not either). 0: streamed levels stay plain accessors.
    uint32_t streamed_chunk_quads = 0;
    // Called after each level is encoded (streamed levels included) with the levels done and their
    // number (a progress display).
    std::function<void(size_t done, size_t levels)> progress;
};

// A level already written as plain accessors into a file (gltf_store_level.h: a level too large for the
// memory budget, streamed from a mapped store): POSITION and NORMAL (float VEC3) and triangle indices, two
// per quad, at these offsets of `file`, the default material. The writer copies the ranges into the output
// in pieces, never holding them whole: one primitive; or, with draco and streamed_chunk_quads, reads the
// file through a read-only mapping a chunk at a time and appends each chunk's Draco blob to `draco_file`,
// which the output then copies from.
constexpr unsigned kStreamedChunksInFlight = 2;

// GltfWriteSettings::streamed_chunk_quads for a memory budget (`--memory`, the whole process's): the
// kStreamedChunksInFlight chunks at kChunkEncodeBytesPerQuad fill half of the budget's data share (above
// memory_budget.h kProcessBytes), between 1,024 and kMaxChunkQuads quads (8,192 at 32M, 57,344 at 128M,
// 131,072 from 272M).
// The encoder and its decode check peaked at 347 to 425 B a quad of each chunk in flight on dragon_split1
// with two threads (chunks of 28,672 to 131,072 quads; `qlod_bench_chunks FILE 28672 57344 131072`, the
// anonymous peak): the allowance is about 1.3x that. Larger chunks cost more a quad for hardly fewer bytes
// (same bench: 1.02 us a quad and 10,467,771 B at 131,072 quads; 1.40 us and 10,184,514 B at 262,144; 1.89
// us and 10,043,355 B at 524,288: Draco's point deduplication and corner tables leave the caches); small
// ones cost bytes (15,103,417 B at 8,192, 12,588,585 at 28,672).
constexpr uint64_t kChunkEncodeBytesPerQuad = 512;
constexpr uint32_t kMaxChunkQuads = uint32_t(1) << 17;
uint32_t chunk_quads_for_budget(uint64_t budget);

struct GltfStreamedLevel {
    std::string file;
    std::string draco_file;  // where the encoded chunks go (a scratch file); empty: plain only
    uint64_t position_offset = 0, normal_offset = 0, index_offset = 0;
    uint64_t vertices = 0, triangles = 0, quads = 0;
    int index_type = 5125;  // 5123 (uint16) or 5125 (uint32)
    float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // POSITION min and max
};

// One level, finest first. Exactly one of soup, store and streamed is set (store: its live quads).
struct LodLevelOut {
    const PolygonSoup* soup = nullptr;
    const QuadStore* store = nullptr;
    const GltfStreamedLevel* streamed = nullptr;
    const char* error_source = nullptr;  // when set: extras.qlod.error_source (e.g. the error is an estimate)
    double error_abs = 0;   // measured error in object units (e.g. Hausdorff distance to the input)
    double error_rel = 0;   // the same relative to the input's bounding-box diagonal
    nlohmann::json stats;   // written as extras.qlod.stats (e.g. the qlod stats JSON of the level)
};

// Status: usage for bad settings or levels; io when a file cannot be written; internal when Draco
// fails or its output disagrees with what was encoded.
struct GltfWriteResult {
    std::vector<uint64_t> level_bytes;  // per level, finest first: the bytes of its buffer views (extras.qlod.bytes)
    uint64_t file_bytes = 0;            // the main file's size (a .gltf's .bin files not included)
};
Status write_gltf_lods(const std::string& path, const std::vector<LodLevelOut>& levels, const GltfWriteSettings& settings,
                       GltfWriteResult* result = nullptr);

// MSFT_screencoverage from the levels' relative errors e_i (finest first). Coverage c is the
// fraction of the screen height the bounding-box diagonal covers; level i shows an error of about
// e_i * c * screen_pixels pixels, so it is good enough while c <= pixel_error / (e_i * screen_pixels).
// The value for level i is the coverage below which level i+1 is good enough:
// value_i = min(1, pixel_error / (e_{i+1} * screen_pixels)), made non-increasing, and the last value
// is 0 (the coarsest level never culls). A single level gives {0}.
std::vector<double> screen_coverage(const std::vector<double>& error_rel, double pixel_error, double screen_pixels);

}  // namespace qlod
