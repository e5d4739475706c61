// SPDX-License-Identifier: MIT
// The local two-sided deviation of a merge; see merge_deviation.h.
#include "merge_deviation.h"

#include <algorithm>
#include <cmath>

#include "closest_point.h"

namespace qlod {

namespace {

double segment_distance(Vec3d x, Vec3d a, Vec3d b) {
    const Vec3d ab = b - a;
    const double l2 = dot(ab, ab);
    const double t = l2 > 0 ? std::min(1.0, std::max(0.0, dot(x - a, ab) / l2)) : 0.0;
    return norm(a + ab * t - x);
}

}  // namespace

bool quad_merge_surely_within(const QuadStore& s, uint32_t f, uint32_t diag, Vec3d p, double limit) {
    Vec3d q[4];
    for (uint32_t k = 0; k < 4; ++k) q[k] = to_d(s.v_pos[s.he_vert[4 * f + ((diag + k) & 3)]]);  // a, b, c, d
    // The new surface holds the edges p-b and p-d; the old one holds f.
    for (uint32_t m : {0u, 2u})
        if (std::min(segment_distance(q[m], p, q[1]), segment_distance(q[m], p, q[3])) > limit) return false;
    return quad_distance(p, q) <= limit;
}

double merge_deviation(const QuadStore& s, const uint32_t* group, uint32_t n, Vec3d p) {
    if (n == 0) return 0;
    auto member = [&](uint32_t v) {
        for (uint32_t i = 0; i < n; ++i)
            if (group[i] == v) return true;
        return false;
    };
    // (1) p to the surface as it is; (2) the members to the surface after the merge. A quad around two
    // members is seen from each of them; seeing it twice changes no minimum.
    double to_old = HUGE_VAL;
    double worst_member = 0;
    for (uint32_t i = 0; i < n; ++i) {
        const Vec3d pv = to_d(s.v_pos[group[i]]);
        double to_new = HUGE_VAL;
        for (uint32_t j = 0; j < n; ++j) {
            s.for_each_outgoing(group[j], [&](uint32_t h) {
                const uint32_t* q = &s.he_vert[4 * he_face(h)];
                Vec3d before[4], after[4];
                uint32_t members = 0;
                for (uint32_t k = 0; k < 4; ++k) {
                    before[k] = to_d(s.v_pos[q[k]]);
                    const bool m = member(q[k]);
                    members += m;
                    after[k] = m ? p : before[k];
                }
                if (i == 0) to_old = std::min(to_old, quad_distance(p, before));
                if (members == 1) to_new = std::min(to_new, quad_distance(pv, after));
            });
        }
        if (!(to_new < HUGE_VAL)) to_new = norm(pv - p);
        worst_member = std::max(worst_member, to_new);
    }
    if (!(to_old < HUGE_VAL)) to_old = 0;
    return std::max(to_old, worst_member);
}

bool merge_deviation_exceeds(const QuadStore& s, const uint32_t* group, uint32_t n, Vec3d p, double limit) {
    if (n == 0) return 0 > limit;
    auto member = [&](uint32_t v) {
        for (uint32_t i = 0; i < n; ++i)
            if (group[i] == v) return true;
        return false;
    };
    // Calls near(corners) for the quads around the members, before (after = false) or after the merge
    // (quads around one member only), until it returns true; true if it did.
    auto any_quad = [&](bool after, auto&& near) {
        bool found = false;
        for (uint32_t j = 0; j < n && !found; ++j) {
            s.for_each_outgoing(group[j], [&](uint32_t h) {
                if (found) return;
                const uint32_t* q = &s.he_vert[4 * he_face(h)];
                Vec3d c[4];
                uint32_t members = 0;
                for (uint32_t k = 0; k < 4; ++k) {
                    const bool m = member(q[k]);
                    members += m;
                    c[k] = after && m ? p : to_d(s.v_pos[q[k]]);
                }
                if (!after || members == 1) found = near(c);
            });
        }
        return found;
    };
    bool any = false;  // does any quad surround the group at all (as merge_deviation: none gives 0)
    if (!any_quad(false, [&](const Vec3d c[4]) { any = true; return quad_distance(p, c) <= limit; }) && any)
        return true;
    for (uint32_t i = 0; i < n; ++i) {
        const Vec3d pv = to_d(s.v_pos[group[i]]);
        bool seen = false;
        if (!any_quad(true, [&](const Vec3d c[4]) { seen = true; return quad_distance(pv, c) <= limit; }) &&
            (seen || norm(pv - p) > limit))
            return true;
    }
    return false;
}

}  // namespace qlod
