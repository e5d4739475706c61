// SPDX-License-Identifier: MIT
// The geometric loss of the doublet a quadrilateral collapse creates; see doublet_loss.h.
#include "doublet_loss.h"

#include <algorithm>

#include "closest_point.h"

namespace qlod {

double doublet_loss(const QuadStore& s, uint32_t f, uint32_t kb, Vec3d merged) {
    const uint32_t b = s.he_vert[4 * f + kb];
    if (s.is_boundary_vertex(b)) return 0;
    // A doublet on a feature curve is refused or goes by the synchronised collapse, which keeps b's place.
    if (s.v_flags[b] & (kVFeature | kVCorner | kVLocked)) return 0;
    const uint32_t a = s.he_vert[4 * f + ((kb + 3) & 3)], c = s.he_vert[4 * f + ((kb + 1) & 3)];
    // b's other quads and neighbours: valence 3 means two quads besides f and one neighbour e besides a, c.
    uint32_t n = 0, k = 0, opp[2] = {kInvalid, kInvalid}, e = kInvalid;
    s.for_each_outgoing(b, [&](uint32_t h) {
        ++n;
        const uint32_t w = s.head(h);
        if (w != a && w != c) e = w;
        if (he_face(h) != f && k < 2) opp[k++] = s.he_vert[h ^ 2];
    });
    if (n != 3 || k != 2 || e == kInvalid) return 0;
    const Vec3d pb = to_d(s.v_pos[b]), pe = to_d(s.v_pos[e]), p = to_d(s.v_pos[opp[0]]), q = to_d(s.v_pos[opp[1]]);
    // The quad (v~, p, e, q) in its two triangulations; b's distance to the nearer surface.
    auto dist = [&](Vec3d x, Vec3d y, Vec3d z) { return norm(closest_on_triangle(pb, x, y, z) - pb); };
    const double split_e = std::min(dist(merged, p, pe), dist(merged, pe, q));
    const double split_pq = std::min(dist(merged, p, q), dist(p, pe, q));
    return std::min(split_e, split_pq);
}

}  // namespace qlod
