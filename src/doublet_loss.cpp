// SPDX-License-Identifier: MIT
// The geometric loss of the doublet a quadrilateral collapse creates; see doublet_loss.h.
#include "doublet_loss.h"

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
    // b's distance to the quad (v~, p, e, q) that replaces the doublet, the nearer of its two triangulations
    // (closest_point.h).
    const Vec3d quad[4] = {merged, to_d(s.v_pos[opp[0]]), to_d(s.v_pos[e]), to_d(s.v_pos[opp[1]])};
    return quad_distance(to_d(s.v_pos[b]), quad);
}

}  // namespace qlod
