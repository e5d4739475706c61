// SPDX-License-Identifier: MIT
// smooth_quads() (smooth.h): Zhang et al. 2007 normal + tangential steps with constraints and a
// per-move quality check, Gauss-Seidel over the vertices.
#include "smooth.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "metrics.h"

namespace qlod {
namespace {

enum Kind : uint8_t { kFree = 0, kCurve = 1, kFixed = 2 };

// Vertex-face and vertex-vertex adjacency (CSR) and the constraint kind of every vertex.
struct Topology {
    std::vector<uint32_t> vf_start, vf;  // faces around each vertex
    std::vector<uint32_t> vv_start, vv;  // edge neighbours of each vertex
    std::vector<uint8_t> kind;
    std::vector<uint32_t> curve;         // 2 per vertex: the far ends of its two constraint edges
    std::vector<uint8_t> pinned;         // on an open (boundary, non-manifold) edge or a given feature edge
    bool closed = true;                  // no boundary or non-manifold edge
};

// Area vector (Newell) and centroid of a face.
void face_geometry(const PolygonSoup& m, const std::vector<Vec3d>& p, uint32_t f, Vec3d& area, Vec3d& centre) {
    const uint32_t* q = m.face(f);
    const uint32_t n = m.face_size(f);
    area = {0, 0, 0};
    centre = {0, 0, 0};
    for (uint32_t k = 0; k < n; ++k) {
        area += cross(p[q[k]], p[q[(k + 1) % n]]);
        centre += p[q[k]];
    }
    area = area * 0.5;
    centre = centre * (1.0 / n);
}

uint64_t edge_key(uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a; }

Topology build_topology(const PolygonSoup& m, double crease_angle_deg) {
    Topology t;
    const size_t nv = m.num_vertices(), nf = m.num_faces();
    t.vf_start.assign(nv + 1, 0);
    for (size_t c = 0; c < m.num_corners(); ++c) ++t.vf_start[m.corner_vert[c] + 1];
    for (size_t v = 0; v < nv; ++v) t.vf_start[v + 1] += t.vf_start[v];
    t.vf.resize(m.num_corners());
    {
        std::vector<uint32_t> fill(t.vf_start.begin(), t.vf_start.end() - 1);
        for (size_t f = 0; f < nf; ++f)
            for (uint32_t k = 0; k < m.face_size(f); ++k) t.vf[fill[m.face(f)[k]]++] = uint32_t(f);
    }
    // Undirected edges by sorting one key per face side; the run length is the number of sides.
    std::vector<uint64_t> sides;
    sides.reserve(m.num_corners());
    for (size_t f = 0; f < nf; ++f) {
        const uint32_t* q = m.face(f);
        const uint32_t n = m.face_size(f);
        for (uint32_t k = 0; k < n; ++k)
            if (q[k] != q[(k + 1) % n]) sides.push_back(edge_key(q[k], q[(k + 1) % n]));
    }
    std::vector<uint64_t> features;
    // Creases: the two faces of an edge with normals more than the crease angle apart (sorted side keys
    // carry the face in a second array so the two faces of an edge can be compared).
    if (crease_angle_deg < 180) {
        std::vector<std::pair<uint64_t, uint32_t>> side_face;
        side_face.reserve(sides.size());
        for (size_t f = 0; f < nf; ++f) {
            const uint32_t* q = m.face(f);
            const uint32_t n = m.face_size(f);
            for (uint32_t k = 0; k < n; ++k)
                if (q[k] != q[(k + 1) % n]) side_face.push_back({edge_key(q[k], q[(k + 1) % n]), uint32_t(f)});
        }
        std::sort(side_face.begin(), side_face.end());
        const double cos_max = std::cos(crease_angle_deg * M_PI / 180);
        std::vector<Vec3d> pos(nv);
        for (size_t v = 0; v < nv; ++v) pos[v] = to_d(m.positions[v]);
        for (size_t i = 0; i + 1 < side_face.size(); ++i) {
            if (side_face[i].first != side_face[i + 1].first) continue;
            if (i + 2 < side_face.size() && side_face[i + 2].first == side_face[i].first) continue;
            if (i > 0 && side_face[i - 1].first == side_face[i].first) continue;
            Vec3d a0, a1, c;
            face_geometry(m, pos, side_face[i].second, a0, c);
            face_geometry(m, pos, side_face[i + 1].second, a1, c);
            if (dot(normalized(a0), normalized(a1)) < cos_max) features.push_back(side_face[i].first);
        }
    }
    std::sort(sides.begin(), sides.end());
    for (size_t i = 0; i + 1 < m.feature_edges.size(); i += 2)
        features.push_back(edge_key(m.feature_edges[i], m.feature_edges[i + 1]));
    std::sort(features.begin(), features.end());
    std::vector<uint32_t> ccount(nv, 0);
    t.curve.assign(2 * nv, kInvalid);
    t.pinned.assign(nv, 0);
    for (uint32_t v : m.feature_edges) t.pinned[v] = 1;
    std::vector<std::pair<uint32_t, uint32_t>> edges;
    for (size_t i = 0; i < sides.size();) {
        size_t j = i;
        while (j < sides.size() && sides[j] == sides[i]) ++j;
        const uint32_t a = uint32_t(sides[i] >> 32), b = uint32_t(sides[i]);
        edges.push_back({a, b});
        const bool open = j - i != 2;
        if (open) t.closed = false, t.pinned[a] = t.pinned[b] = 1;
        if (open || std::binary_search(features.begin(), features.end(), sides[i])) {
            for (auto [x, y] : {std::pair{a, b}, std::pair{b, a}}) {
                if (ccount[x] < 2) t.curve[2 * x + ccount[x]] = y;
                ++ccount[x];
            }
        }
        i = j;
    }
    t.vv_start.assign(nv + 1, 0);
    for (auto [a, b] : edges) ++t.vv_start[a + 1], ++t.vv_start[b + 1];
    for (size_t v = 0; v < nv; ++v) t.vv_start[v + 1] += t.vv_start[v];
    t.vv.resize(t.vv_start.back());
    {
        std::vector<uint32_t> fill(t.vv_start.begin(), t.vv_start.end() - 1);
        for (auto [a, b] : edges) t.vv[fill[a]++] = b, t.vv[fill[b]++] = a;
    }
    t.kind.assign(nv, kFixed);
    for (size_t v = 0; v < nv; ++v) {
        if (t.vf_start[v] == t.vf_start[v + 1]) continue;  // unused
        t.kind[v] = ccount[v] == 0 ? kFree : (ccount[v] == 2 ? kCurve : kFixed);
    }
    return t;
}

struct Smoother {
    PolygonSoup& m;
    const Topology& t;
    const SurfaceProjector* ref;
    const SmoothSettings& s;
    SmoothResult& r;
    std::vector<Vec3d> p;
    std::vector<uint32_t> hint;  // per vertex: the reference triangle its last projection found (a
                                 // query's first guess: the moves are short, SurfaceProjector::closest)

    Vec3d project(uint32_t v, Vec3d x) { return ref->closest(x, nullptr, &hint[v]); }

    Vec3d vertex_normal(uint32_t v) const {
        Vec3d n{0, 0, 0};
        for (uint32_t i = t.vf_start[v]; i < t.vf_start[v + 1]; ++i) {
            Vec3d a, c;
            face_geometry(m, p, t.vf[i], a, c);
            n += a;
        }
        return normalized(n);
    }

    // Worst scaled Jacobian of the quads around v with v at position x, and whether all their normals
    // keep pointing the way they pointed with v at p[v] (checked when `ref_normals` is given).
    double worst_sj(uint32_t v, Vec3d x, const Vec3d* ref_normals, bool& flipped, double& sum) const {
        double worst = 1;
        sum = 0;
        flipped = false;
        uint32_t j = 0;
        for (uint32_t i = t.vf_start[v]; i < t.vf_start[v + 1]; ++i, ++j) {
            const uint32_t f = t.vf[i];
            if (m.face_size(f) != 4) continue;
            const uint32_t* q = m.face(f);
            Vec3d c[4];
            for (int k = 0; k < 4; ++k) c[k] = q[k] == v ? x : p[q[k]];
            const double sj = quad_scaled_jacobian(c[0], c[1], c[2], c[3]);
            worst = std::min(worst, sj);
            sum += sj;
            const Vec3d n = cross(c[2] - c[0], c[3] - c[1]);
            if (ref_normals && dot(n, ref_normals[j]) <= 0) flipped = true;
        }
        return worst;
    }

    // Moves v by d (then through `place`, e.g. a reprojection), halving d up to four times while the
    // quality check refuses it; `improve`: also refuse moves that lower the sum of v's quads' scaled
    // Jacobians (the tangential step is there for quality; 1e-9 of slack so that moves near a regular
    // configuration, where the sum is flat to second order, are not refused by rounding), unless v has
    // an inverted quad and the move raises its worst one (untangling first). Returns whether it moved.
    // Largest distance to the reference surface of the samples the position of v shapes: v at x, the
    // midpoints of its edges and the centres of its faces.
    double local_distance(uint32_t v, Vec3d x) const {
        auto dist = [this](Vec3d q) { return norm(ref->closest(q) - q); };
        double d = dist(x);
        for (uint32_t i = t.vv_start[v]; i < t.vv_start[v + 1]; ++i) d = std::max(d, dist((x + p[t.vv[i]]) * 0.5));
        for (uint32_t i = t.vf_start[v]; i < t.vf_start[v + 1]; ++i) {
            const uint32_t f = t.vf[i];
            const uint32_t* q = m.face(f);
            Vec3d c{0, 0, 0};
            for (uint32_t k = 0; k < m.face_size(f); ++k) c += q[k] == v ? x : p[q[k]];
            d = std::max(d, dist(c * (1.0 / m.face_size(f))));
        }
        return d;
    }

    template <class Place>
    bool try_move(uint32_t v, Vec3d d, bool improve, Place&& place) {
        Vec3d normals[64];
        const uint32_t nf = t.vf_start[v + 1] - t.vf_start[v];
        const bool check_flip = nf <= 64;
        uint32_t j = 0;
        for (uint32_t i = t.vf_start[v]; i < t.vf_start[v + 1] && check_flip; ++i, ++j) {
            const uint32_t f = t.vf[i];
            if (m.face_size(f) != 4) continue;
            const uint32_t* q = m.face(f);
            normals[j] = cross(p[q[2]] - p[q[0]], p[q[3]] - p[q[1]]);
        }
        bool flipped = false;
        double sum_before = 0, sum = 0;
        const double before = worst_sj(v, p[v], nullptr, flipped, sum_before);
        const double floor = std::min(before, s.min_sj);
        const bool guard = improve && ref && s.keep_distance;
        const double dist_before = guard ? local_distance(v, p[v]) : 0;
        for (int attempt = 0; attempt < 5; ++attempt, d = d * 0.5) {
            const Vec3d x = place(p[v] + d);
            const double worst = worst_sj(v, x, check_flip ? normals : nullptr, flipped, sum);
            if (worst >= floor && !flipped && (!improve || sum >= sum_before - 1e-9 || (before < 0 && worst > before)) &&
                (!guard || local_distance(v, x) <= dist_before * s.distance_slack)) {
                p[v] = x;
                ++r.moves;
                r.halved += attempt > 0;
                return true;
            }
        }
        ++r.dropped;
        return false;
    }

    // Normal step: one factor of Taubin's pair on the umbrella Laplacian's normal component.
    void normal_pass(double factor) {
        for (uint32_t v = 0; v < p.size(); ++v) {
            if (t.kind[v] != kFree || t.vv_start[v] == t.vv_start[v + 1]) continue;
            Vec3d mean{0, 0, 0};
            for (uint32_t i = t.vv_start[v]; i < t.vv_start[v + 1]; ++i) mean += p[t.vv[i]];
            mean = mean * (1.0 / (t.vv_start[v + 1] - t.vv_start[v]));
            const Vec3d n = vertex_normal(v);
            const Vec3d d = n * (factor * dot(mean - p[v], n));
            try_move(v, d, false, [](Vec3d x) { return x; });
        }
    }

    void volume_area(double& volume, double& area) const {
        volume = 0, area = 0;
        for (size_t f = 0; f < m.num_faces(); ++f) {
            const uint32_t* q = m.face(f);
            for (uint32_t k = 1; k + 1 < m.face_size(f); ++k) volume += dot(p[q[0]], cross(p[q[k]], p[q[k + 1]])) / 6;
            Vec3d a, c;
            face_geometry(m, p, uint32_t(f), a, c);
            area += norm(a);
        }
    }

    Vec3d tangential_target(uint32_t v) const {
        Vec3d sum{0, 0, 0};
        double wsum = 0;
        for (uint32_t i = t.vf_start[v]; i < t.vf_start[v + 1]; ++i) {
            const uint32_t f = t.vf[i];
            Vec3d a, c;
            face_geometry(m, p, f, a, c);
            const double w = norm(a);
            if (s.target == SmoothSettings::Target::parallelogram && m.face_size(f) == 4) {
                const uint32_t* q = m.face(f);
                int k = 0;
                while (q[k] != v) ++k;
                c = p[q[(k + 1) & 3]] + p[q[(k + 3) & 3]] - p[q[(k + 2) & 3]];
            }
            sum += c * w;
            wsum += w;
        }
        return wsum > 0 ? sum * (1.0 / wsum) : p[v];
    }

    // Tangential step of every movable vertex, in place.
    void tangential_pass() {
        for (uint32_t v = 0; v < p.size(); ++v) {
            if (t.kind[v] == kCurve) {
                // Toward the arc-length midpoint of the polyline a - v - b: stays on the polyline.
                const Vec3d a = p[t.curve[2 * v]], b = p[t.curve[2 * v + 1]];
                const double l1 = norm(p[v] - a), l2 = norm(b - p[v]);
                if (!(l1 > 0 && l2 > 0)) continue;
                const double h = s.tangential * (l1 + l2) / 2 + (1 - s.tangential) * l1;  // arc length from a
                const Vec3d x = h <= l1 ? a + (p[v] - a) * (h / l1) : p[v] + (b - p[v]) * ((h - l1) / l2);
                // Halving the step keeps it on the same polyline piece only if it stays on the near side:
                // moving along one piece is a straight line, so the halved points are on it too.
                try_move(v, x - p[v], true, [](Vec3d y) { return y; });
                continue;
            }
            if (t.kind[v] != kFree) continue;
            const Vec3d n = vertex_normal(v);
            Vec3d d = tangential_target(v) - p[v];
            d = (d - n * dot(d, n)) * s.tangential;
            if (!ref || s.reproject == SmoothSettings::Reproject::none) {
                try_move(v, d, true, [](Vec3d x) { return x; });
            } else if (s.reproject == SmoothSettings::Reproject::surface) {
                try_move(v, d, true, [this, v](Vec3d x) { return project(v, x); });
            } else {
                const Vec3d offset = p[v] - project(v, p[v]);
                try_move(v, d, true, [this, v, offset](Vec3d x) { return project(v, x) + offset; });
            }
        }
    }

    // Untangling: every vertex of a quad with a negative scaled Jacobian (but those on an open edge or a
    // given feature edge; crease corners may move) looks by compass search (six axis directions, steps
    // from half its mean edge length, halved) for where its quads' worst scaled Jacobian is highest, its
    // other quads' normals kept, and goes the shortest part of the way there that lifts the worst to
    // min(that, 0.1); rounds until no quad is inverted or a round moves nothing.
    uint32_t inverted_quads(std::vector<uint32_t>* verts) const {
        uint32_t n = 0;
        for (size_t f = 0; f < m.num_faces(); ++f) {
            if (m.face_size(f) != 4) continue;
            const uint32_t* q = m.face(f);
            if (!(quad_scaled_jacobian(p[q[0]], p[q[1]], p[q[2]], p[q[3]]) < 0)) continue;
            ++n;
            if (verts) verts->insert(verts->end(), q, q + 4);
        }
        return n;
    }

    void untangle() {
        std::vector<uint32_t> verts;
        for (int round = 0; round < 8; ++round) {
            verts.clear();
            if (inverted_quads(&verts) == 0) return;
            std::sort(verts.begin(), verts.end());
            verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
            uint64_t moved = 0;
            for (uint32_t v : verts) {
                if (t.pinned[v] || t.vf_start[v] == t.vf_start[v + 1]) continue;
                double len = 0;
                for (uint32_t i = t.vv_start[v]; i < t.vv_start[v + 1]; ++i) len += norm(p[t.vv[i]] - p[v]);
                len /= t.vv_start[v + 1] - t.vv_start[v];
                // The normals of v's quads that are not inverted must not turn over.
                Vec3d normals[64];
                const uint32_t nf = t.vf_start[v + 1] - t.vf_start[v];
                if (nf > 64) continue;
                for (uint32_t i = 0; i < nf; ++i) {
                    const uint32_t f = t.vf[t.vf_start[v] + i];
                    normals[i] = {0, 0, 0};
                    if (m.face_size(f) != 4) continue;
                    const uint32_t* q = m.face(f);
                    if (quad_scaled_jacobian(p[q[0]], p[q[1]], p[q[2]], p[q[3]]) >= 0)
                        normals[i] = cross(p[q[2]] - p[q[0]], p[q[3]] - p[q[1]]);
                }
                auto judge = [&](Vec3d y, double& sum) {
                    bool flipped = false;
                    const double w = worst_sj(v, y, nullptr, flipped, sum);
                    for (uint32_t i = 0; i < nf; ++i) {
                        const uint32_t f = t.vf[t.vf_start[v] + i];
                        if (normals[i].x == 0 && normals[i].y == 0 && normals[i].z == 0) continue;
                        const uint32_t* q = m.face(f);
                        Vec3d c[4];
                        for (int k = 0; k < 4; ++k) c[k] = q[k] == v ? y : p[q[k]];
                        if (dot(cross(c[2] - c[0], c[3] - c[1]), normals[i]) <= 0) return -2.0;
                    }
                    return w;
                };
                double best_sum;
                double best = judge(p[v], best_sum);
                const double start = best;
                Vec3d x = p[v];
                for (double step = 0.5 * len; step > len / 512; step *= 0.5) {
                    for (int tries = 0; tries < 16; ++tries) {
                        Vec3d best_x = x;
                        for (int d = 0; d < 6; ++d) {
                            Vec3d y = x;
                            (d / 2 == 0 ? y.x : d / 2 == 1 ? y.y : y.z) += d % 2 ? -step : step;
                            double sum;
                            const double w = judge(y, sum);
                            if (w > best || (w == best && sum > best_sum)) best = w, best_sum = sum, best_x = y;
                        }
                        if (best_x.x == x.x && best_x.y == x.y && best_x.z == x.z) break;
                        x = best_x;
                    }
                }
                if (best > start) {
                    // The shortest part of the way p[v] -> x that reaches min(best, 0.1) (bisection): the
                    // vertex leaves the surface no farther than untangling needs.
                    const double goal = std::min(best, 0.1);
                    double lo = 0, hi = 1;
                    for (int it = 0; it < 24; ++it) {
                        const double mid = 0.5 * (lo + hi);
                        double sum;
                        (judge(p[v] + (x - p[v]) * mid, sum) >= goal ? hi : lo) = mid;
                    }
                    p[v] = p[v] + (x - p[v]) * hi;
                    ++moved;
                }
            }
            r.untangled += moved;
            if (!moved) return;
        }
    }

    void quad_sj(double& mean, double& worst) const {
        double sum = 0;
        uint64_t n = 0;
        worst = 1;
        for (size_t f = 0; f < m.num_faces(); ++f) {
            if (m.face_size(f) != 4) continue;
            const uint32_t* q = m.face(f);
            const double sj = quad_scaled_jacobian(p[q[0]], p[q[1]], p[q[2]], p[q[3]]);
            sum += sj, ++n;
            worst = std::min(worst, sj);
        }
        mean = n ? sum / n : 0;
        if (!n) worst = 0;
    }
};

// The curve vertices whose curve turns by more than the corner angle become fixed.
void mark_sharp_turns(Topology& t, const std::vector<Vec3d>& p, double corner_angle_deg) {
    const double cos_max = std::cos(corner_angle_deg * M_PI / 180);
    for (size_t v = 0; v < p.size(); ++v) {
        if (t.kind[v] != kCurve) continue;
        const Vec3d in = normalized(p[v] - p[t.curve[2 * v]]), out = normalized(p[t.curve[2 * v + 1]] - p[v]);
        if (dot(in, out) < cos_max) t.kind[v] = kFixed;
    }
}

}  // namespace

Status smooth_quads(PolygonSoup& mesh, const SurfaceProjector* reference, const SmoothSettings& s,
                    SmoothResult* result) {
    if (!(s.tangential >= 0 && s.tangential <= 1))
        return Status::error(ErrorKind::usage, "smooth: the tangential share must be in [0, 1]");
    if (!(s.min_sj >= -1 && s.min_sj <= 1))
        return Status::error(ErrorKind::usage, "smooth: min_sj must be in [-1, 1]");
    SmoothResult local;
    SmoothResult& r = result ? *result : local;
    r = SmoothResult{};

    Topology t = build_topology(mesh, s.crease_angle_deg);
    std::vector<Vec3d> p(mesh.num_vertices());
    for (size_t v = 0; v < p.size(); ++v) p[v] = to_d(mesh.positions[v]);
    mark_sharp_turns(t, p, s.corner_angle_deg);
    for (uint8_t k : t.kind) (k == kFree ? r.free_vertices : k == kCurve ? r.curve_vertices : r.fixed_vertices)++;

    // Without a reference the mesh as it enters is the surface to stay on.
    SurfaceProjector own;
    if (!reference && ((s.reproject != SmoothSettings::Reproject::none && s.tangential > 0) || s.project_first)) {
        own.build(mesh);
        reference = &own;
    }
    Smoother sm{mesh, t, reference, s, r, std::move(p), std::vector<uint32_t>(mesh.num_vertices(), kInvalid)};
    sm.quad_sj(r.sj_mean_before, r.sj_min_before);
    double volume0 = 0, area0 = 0;
    if (t.closed && s.keep_volume) sm.volume_area(volume0, area0);

    // 0. Onto the reference surface, where the quality check allows it.
    if (s.project_first && reference)
        for (uint32_t v = 0; v < sm.p.size(); ++v)
            if (t.vf_start[v] != t.vf_start[v + 1]) sm.try_move(v, sm.project(v, sm.p[v]) - sm.p[v], false, [](Vec3d x) { return x; });
    if (s.untangle) sm.untangle();
    for (uint32_t it = 0; it < s.iterations; ++it) {
        // 1. Normal step: noise removal, then the volume back (closed meshes).
        if (s.normal_lambda != 0) {
            sm.normal_pass(s.normal_lambda);
            sm.normal_pass(s.normal_mu);
            if (t.closed && s.keep_volume) {
                double volume, area;
                sm.volume_area(volume, area);
                const double shift = area > 0 ? (volume0 - volume) / area : 0;
                if (shift != 0)
                    for (uint32_t v = 0; v < sm.p.size(); ++v)
                        if (t.kind[v] == kFree) sm.try_move(v, sm.vertex_normal(v) * shift, false, [](Vec3d x) { return x; });
            }
        }
        // 2. Tangential step: element quality, on the reference surface.
        if (s.tangential > 0) sm.tangential_pass();
        if (s.progress) s.progress(it + 1, s.iterations);
    }

    if (s.untangle) sm.untangle();
    sm.quad_sj(r.sj_mean_after, r.sj_min_after);
    for (size_t v = 0; v < sm.p.size(); ++v) mesh.positions[v] = to_f(sm.p[v]);
    for (size_t v = 0; v < sm.p.size(); ++v) sm.p[v] = to_d(mesh.positions[v]);  // counted as stored
    r.inverted_after = sm.inverted_quads(nullptr);
    return Status::ok();
}

}  // namespace qlod
