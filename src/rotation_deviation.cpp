// SPDX-License-Identifier: MIT
// Method and references: rotation_deviation.h.
#include "rotation_deviation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "closest_point.h"

namespace qlod {
namespace {

constexpr uint32_t kMaxQuads = 64;

// Quads and their centroids (the fans' centres), computed once by set_centroids when the quads are in.
struct Patch {
    Vec3d quad[kMaxQuads][4];
    Vec3d centre[kMaxQuads];
    uint32_t n = 0;

    void set_centroids() {
        for (uint32_t i = 0; i < n; ++i) centre[i] = (quad[i][0] + quad[i][1] + quad[i][2] + quad[i][3]) * 0.25;
    }
};

// The distance from x to p's triangles, or some distance <= floor as soon as one triangle is that near
// (the caller keeps a maximum at least floor: the early answer cannot change it).
double distance_to(const Patch& p, const Vec3d& x, double floor) {
    double best = std::numeric_limits<double>::infinity();
    for (uint32_t i = 0; i < p.n; ++i) {
        const Vec3d* q = p.quad[i];
        const Vec3d& c = p.centre[i];
        for (int k = 0; k < 4; ++k) {
            best = std::min(best, norm(closest_on_triangle(x, c, q[k], q[(k + 1) & 3]) - x));
            if (best <= floor) return best;
        }
    }
    return best;
}

// Largest distance from a sample of `from` (centroids, centroid-corner midpoints, `inner` edge midpoints)
// to the triangles of `to`.
double one_sided(const Patch& from, const Vec3d (*inner)[2], uint32_t num_inner, const Patch& to) {
    double worst = 0;
    for (uint32_t i = 0; i < from.n; ++i) {
        const Vec3d* q = from.quad[i];
        const Vec3d& c = from.centre[i];
        worst = std::max(worst, distance_to(to, c, worst));
        for (int k = 0; k < 4; ++k) worst = std::max(worst, distance_to(to, (c + q[k]) * 0.5, worst));
    }
    for (uint32_t i = 0; i < num_inner; ++i)
        worst = std::max(worst, distance_to(to, (inner[i][0] + inner[i][1]) * 0.5, worst));
    return worst;
}

}  // namespace

double edge_rotation_deviation(const QuadStore& s, const Hexagon& hex, Rotation dir) {
    Vec3d p[6];
    for (int j = 0; j < 6; ++j) p[j] = to_d(s.v_pos[hex.vert[j]]);
    const uint32_t st = uint32_t(dir);
    Patch before, after;
    before.n = after.n = 2;
    for (int k = 0; k < 4; ++k) {
        before.quad[0][k] = p[k];
        before.quad[1][k] = p[(3 + k) % 6];
        after.quad[0][k] = p[(st + k) % 6];
        after.quad[1][k] = p[(st + 3 + k) % 6];
    }
    const Vec3d old_edge[1][2] = {{p[0], p[3]}};
    const Vec3d new_edge[1][2] = {{p[st], p[st + 3]}};
    double length = norm(p[3] - p[0]);
    for (int j = 0; j < 6; ++j) length += norm(p[(j + 1) % 6] - p[j]);
    length /= 7;
    if (!(length > 0)) return 0;
    before.set_centroids();
    after.set_centroids();
    const double d = std::max(one_sided(before, old_edge, 1, after), one_sided(after, new_edge, 1, before));
    return d / length;
}

double vertex_rotation_deviation(const QuadStore& s, uint32_t v) {
    // Q_i = (v, n_i, d_i, n_i+1) is the quad of the spoke h_i; after the rotation the spoke to n_i bounds
    // (v, d_i-1, n_i, d_i), d_i-1 being the far corner of the quad on the other side (vertex_rotate.h).
    Patch before, after;
    Vec3d old_spokes[kMaxQuads][2], new_spokes[kMaxQuads][2];
    bool fits = true;
    double length = 0;
    const Vec3d pv = to_d(s.v_pos[v]);
    s.for_each_outgoing(v, [&](uint32_t h) {
        if (before.n == kMaxQuads) {
            fits = false;
            return;
        }
        const uint32_t t = s.he_twin[h];
        const Vec3d n = to_d(s.v_pos[s.head(h)]), d = to_d(s.v_pos[s.he_vert[he_opp(h)]]);
        const Vec3d dp = t == kInvalid ? n : to_d(s.v_pos[s.he_vert[he_prev(t)]]);
        const uint32_t i = before.n++;
        after.n = before.n;
        for (int k = 0; k < 4; ++k) before.quad[i][k] = to_d(s.v_pos[s.he_vert[(h & ~3u) | ((h + k) & 3u)]]);
        after.quad[i][0] = pv;
        after.quad[i][1] = dp;
        after.quad[i][2] = n;
        after.quad[i][3] = d;
        old_spokes[i][0] = new_spokes[i][0] = pv;
        old_spokes[i][1] = n;
        new_spokes[i][1] = d;
        length += norm(n - pv) + norm(d - n);  // the spoke and the ring edge n_i -> d_i
    });
    if (!fits) return std::numeric_limits<double>::infinity();
    if (before.n == 0) return 0;
    length /= 2.0 * before.n;
    if (!(length > 0)) return 0;
    before.set_centroids();
    after.set_centroids();
    const double d = std::max(one_sided(before, old_spokes, before.n, after), one_sided(after, new_spokes, after.n, before));
    return d / length;
}

}  // namespace qlod
