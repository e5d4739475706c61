// SPDX-License-Identifier: MIT
// Morton codes of quantised positions. See morton_order.h.
#include "morton_order.h"

#include <algorithm>

namespace qlod {

namespace {

constexpr uint32_t kCells = 1u << 21;

// Spreads the low 21 bits of x so that bit i lands in bit 3i.
uint64_t spread3(uint64_t x) {
    x &= 0x1fffff;
    x = (x | x << 32) & 0x1f00000000ffffull;
    x = (x | x << 16) & 0x1f0000ff0000ffull;
    x = (x | x << 8) & 0x100f00f00f00f00full;
    x = (x | x << 4) & 0x10c30c30c30c30c3ull;
    x = (x | x << 2) & 0x1249249249249249ull;
    return x;
}

uint32_t cell(double t, double lo, double scale) {
    const double c = (t - lo) * scale;
    if (!(c > 0)) return 0;  // also NaN
    if (c >= double(kCells - 1)) return kCells - 1;
    return uint32_t(c);
}

}  // namespace

MortonFrame morton_frame(Vec3d lo, Vec3d hi) {
    MortonFrame f;
    f.lo = lo;
    const double ext = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    f.scale = ext > 0 ? double(kCells - 1) / ext : 0;
    return f;
}

uint64_t morton_code(const MortonFrame& f, Vec3d p) {
    return spread3(cell(p.x, f.lo.x, f.scale)) | spread3(cell(p.y, f.lo.y, f.scale)) << 1 |
           spread3(cell(p.z, f.lo.z, f.scale)) << 2;
}

}  // namespace qlod
