// SPDX-License-Identifier: MIT
// Morton (Z-order) codes of positions quantised in a bounding box (Morton 1966), the space-filling
// curve the out-of-core ingest orders vertices and quads by, so that what is close on the surface
// is close on disk.
//
// Method: each coordinate is mapped to an integer in [0, 2^21) over the box (one common scale for the
// three axes, so cells are cubes), and the three 21-bit integers are interleaved into 63 bits with
// the usual spread-by-masks (x in bit 0, y in bit 1, z in bit 2 of every triple). Plain double
// arithmetic, no threads: the same input gives the same codes everywhere.
#pragma once

#include <cstdint>

#include "vec.h"

namespace qlod {

struct MortonFrame {
    Vec3d lo{0, 0, 0};  // box corner mapped to cell 0
    double scale = 0;   // cells per unit length (one for the three axes)
};

// The frame of the box [lo, hi] (an empty or flat box is fine).
MortonFrame morton_frame(Vec3d lo, Vec3d hi);
inline MortonFrame morton_frame(Vec3f lo, Vec3f hi) { return morton_frame(to_d(lo), to_d(hi)); }

// The 63-bit Morton code of p's cell; points outside the box (and NaN coordinates) are clamped to it.
uint64_t morton_code(const MortonFrame& frame, Vec3d p);
inline uint64_t morton_code(const MortonFrame& frame, Vec3f p) { return morton_code(frame, to_d(p)); }

}  // namespace qlod
