// SPDX-License-Identifier: MIT
// stream_read_ply_quads(): a PLY file (Turk 1994; ascii, binary little- or big-endian) read once, in
// order, straight into file-backed columns of a scratch directory, for the out-of-core ingest
// (stream_ingest.h). Only positions and quads are kept; every other property and element is skipped
// by its declared size. A face that is not a quad is bad input (the out-of-core path needs quads).
//
// Method: the header (ply_header.h) gives the counts; they are checked against the bytes that follow
// before any column is made, then the two columns are made at their final size with their disk blocks
// reserved (a full scratch disk fails here, with the directory named), and the body is decoded through
// the LineReader's fixed buffer into the mapped columns. Binary vertices and quads of the common fixed
// layouts are decoded a 4 MiB chunk at a time in parallel (TBB), the first bad record in file order
// reported as a one-by-one read would. Errors are "PATH:LINE: what" for the header and ASCII bodies,
// "PATH: byte N: what" for binary bodies.
#pragma once

#include <cstdint>
#include <string>

#include "column.h"
#include "scratch_dir.h"
#include "status.h"
#include "vec.h"

namespace qlod {

// Positions and quads of an input, in file order, in file-backed columns.
struct StreamedQuads {
    Column<Vec3f> positions;  // one per input vertex
    Column<uint32_t> quads;   // four vertex indices per input face, as the file lists them
    Vec3f lo{0, 0, 0}, hi{0, 0, 0};  // bounding box of the positions
    uint64_t bytes_read = 0;         // size of the input file
};

// Reads PATH into out (columns in.pos.col and in.quad.col of dir). bad_input: malformed, a face that
// is not a quad, no faces; io: unreadable input or a full scratch disk.
Status stream_read_ply_quads(const std::string& path, ScratchDir& dir, StreamedQuads& out);

}  // namespace qlod
