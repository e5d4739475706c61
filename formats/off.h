// SPDX-License-Identifier: MIT
// OFF (Geomview's Object File Format) input.
//
// ASCII: the header keyword [ST][C][N]OFF (optional, as Geomview allows), then "NV NF [NE]",
// NV vertex lines "x y z [nx ny nz] [colour] [s t]" and NF face lines "n v1 .. vn [colour]"; '#'
// starts a comment anywhere. One vertex or face per line. Normals (N) and texture coordinates
// (ST) are kept per vertex; colours are skipped. 4OFF and nOFF (other dimensions) are refused.
// Binary: "[ST][C][N]OFF BINARY" then big-endian int32 counts, float32 vertices and faces as int32
// n, n int32 indices, int32 colour count and that many float32 colour values, as Geomview writes.
#pragma once

#include <string>

#include "line_reader.h"
#include "mesh_io.h"
#include "soup.h"
#include "status.h"

namespace qlod {

Status read_off(const std::string& path, PolygonSoup& out, const ReadSettings& settings = {});

// What an OFF header declares: the keyword's fields (ST texture coordinates, C colours, N normals),
// BINARY, and the vertex and face counts.
struct OffHeader {
    bool st = false, color = false, normal = false, binary = false;
    uint64_t nv = 0, nf = 0;
};

// Reads the header alone from in (opened, at the start), with read_off's checks and messages (counts
// the rest of the file cannot hold included), leaving in at the first vertex. For callers that need
// the counts before reading (the CLI's choice of the out-of-core path).
Status read_off_header(LineReader& in, OffHeader& h);

}  // namespace qlod
