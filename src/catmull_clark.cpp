// SPDX-License-Identifier: MIT
// One Catmull-Clark split step (Catmull and Clark 1978; Daniels et al. 2008, Fig. 8), with the
// boundary and crease rules of Hoppe et al. 1994 for Points::smooth.
//
// Method: one key per corner (the undirected vertex pair of the side that starts at the corner,
// plus the corner and the next corner) is sorted, so the sides of one edge become a run and the
// edges come out numbered in key order. Pass 1 writes the child quads' original corners and face
// ids; pass 2 sorts; pass 3 counts the edges; pass 4 places the face points; pass 5 walks the runs,
// places each edge point and writes it into the two child quads that touch each side, sharing
// edge-midpoint UVs and normals between sides with the same attribute pair; pass 6 moves the
// original vertices (smooth only); pass 7 adds the face-centre UVs and normals.
#include "catmull_clark.h"

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/parallel_sort.h>

namespace qlod {
namespace {

// The side of a face that starts at corner c and ends at corner cn, keyed by its undirected edge.
struct SideKey {
    uint64_t edge;  // (min vertex << 32) | max vertex
    uint32_t c;     // corner where the side starts
    uint32_t cn;    // the next corner of the same face
};
static_assert(sizeof(SideKey) == 16, "one 16-byte key per corner");

inline uint64_t edge_key(uint32_t a, uint32_t b) {
    return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a;
}
inline uint32_t key_lo(uint64_t k) { return uint32_t(k >> 32); }
inline uint32_t key_hi(uint64_t k) { return uint32_t(k); }

// Per-vertex sums for the smooth vertex rule.
struct VertexSums {
    Vec3d face_sum;   // sum of the adjacent face points (one per corner at the vertex)
    Vec3d nb_sum;     // sum of the far ends of the incident edges
    Vec3d sharp_sum;  // sum of the far ends of the incident sharp edges
    uint32_t faces;   // corners at the vertex
    uint32_t edges;   // incident edges
    uint32_t sharp;   // incident sharp (boundary, feature, non-manifold) edges
};

// An attribute pair seen on one edge: the attribute index at the lower and at the higher vertex.
struct AttrPair {
    uint32_t at_lo, at_hi, out;
};

// Midpoint attribute of the side (c, cn) of an edge run, shared with earlier sides of the run that
// carry the same pair. Returns the new attribute index or kInvalid; appends to `values` when new.
template <class T, class Mid>
uint32_t side_attribute(const Column<uint32_t>& corner_attr, const Column<T>& in_values, Column<T>& values,
                        uint32_t c, uint32_t cn, bool c_is_lo, AttrPair* seen, int& num_seen, Mid mid) {
    uint32_t ac = corner_attr[c], an = corner_attr[cn];
    if (ac == kInvalid || an == kInvalid) return kInvalid;
    uint32_t lo = c_is_lo ? ac : an, hi = c_is_lo ? an : ac;
    for (int i = 0; i < num_seen; ++i)
        if (seen[i].at_lo == lo && seen[i].at_hi == hi) return seen[i].out;
    uint32_t idx = uint32_t(values.size());
    values.push_back(mid(in_values[ac], in_values[an]));
    constexpr int kMaxSeen = 8;  // runs with more distinct pairs (non-manifold fans) stop sharing
    if (num_seen < kMaxSeen) seen[num_seen++] = {lo, hi, idx};
    return idx;
}

Vec2f mid_uv(Vec2f a, Vec2f b) { return (a + b) * 0.5f; }
Vec3f mid_normal(Vec3f a, Vec3f b) { return to_f(normalized(to_d(a) + to_d(b))); }

Status check_input(const PolygonSoup& in) {
    const size_t nv = in.num_vertices(), nc = in.num_corners(), nf = in.num_faces();
    if (!in.corner_uv.empty() && in.corner_uv.size() != nc)
        return Status::bad_input("catmull_clark_split: " + std::to_string(in.corner_uv.size()) +
                                 " corner UVs for " + std::to_string(nc) + " corners");
    if (!in.corner_nrm.empty() && in.corner_nrm.size() != nc)
        return Status::bad_input("catmull_clark_split: " + std::to_string(in.corner_nrm.size()) +
                                 " corner normals for " + std::to_string(nc) + " corners");
    if (!in.face_material.empty() && in.face_material.size() != nf)
        return Status::bad_input("catmull_clark_split: " + std::to_string(in.face_material.size()) +
                                 " face materials for " + std::to_string(nf) + " faces");
    if (nf > 0 && (in.face_start[0] != 0 || in.face_start[nf] != nc))
        return Status::bad_input("catmull_clark_split: face offsets do not cover the corner list");
    if (4 * uint64_t(nc) >= kInvalid)
        return Status::bad_input("catmull_clark_split: " + std::to_string(nc) +
                                 " corners: the quads would not fit 32-bit indices");
    if (in.feature_edges.size() % 2 != 0)
        return Status::bad_input("catmull_clark_split: odd number of feature edge indices");
    for (uint32_t v : in.feature_edges)
        if (v >= nv)
            return Status::bad_input("catmull_clark_split: feature edge vertex " + std::to_string(v) +
                                     " is out of range (" + std::to_string(nv) + " vertices)");
    for (size_t f = 0; f < nf; ++f) {
        if (in.face_start[f + 1] < in.face_start[f])
            return Status::bad_input("catmull_clark_split: face " + std::to_string(f) + ": offsets decrease");
        for (uint32_t c = in.face_start[f]; c < in.face_start[f + 1]; ++c) {
            if (in.corner_vert[c] >= nv)
                return Status::bad_input("catmull_clark_split: face " + std::to_string(f) + ": vertex index " +
                                         std::to_string(in.corner_vert[c]) + " is out of range (" +
                                         std::to_string(nv) + " vertices)");
            if (!in.corner_uv.empty() && in.corner_uv[c] != kInvalid && in.corner_uv[c] >= in.uvs.size())
                return Status::bad_input("catmull_clark_split: face " + std::to_string(f) + ": UV index " +
                                         std::to_string(in.corner_uv[c]) + " is out of range (" +
                                         std::to_string(in.uvs.size()) + " UVs)");
            if (!in.corner_nrm.empty() && in.corner_nrm[c] != kInvalid && in.corner_nrm[c] >= in.normals.size())
                return Status::bad_input("catmull_clark_split: face " + std::to_string(f) + ": normal index " +
                                         std::to_string(in.corner_nrm[c]) + " is out of range (" +
                                         std::to_string(in.normals.size()) + " normals)");
        }
    }
    return Status::ok();
}

}  // namespace

Status catmull_clark_split(const PolygonSoup& in, PolygonSoup& out, const SplitSettings& s) {
    assert(&in != &out);
    out = PolygonSoup{};
    if (Status st = check_input(in); !st) return st;
    const bool smooth = s.points == SplitSettings::Points::smooth;
    const bool has_uv = !in.corner_uv.empty(), has_nrm = !in.corner_nrm.empty();
    const bool has_mat = !in.face_material.empty();
    const uint32_t nv = uint32_t(in.num_vertices()), nf = uint32_t(in.num_faces());
    const uint32_t nc = uint32_t(in.num_corners());

    out.materials = in.materials;
    out.material_library = in.material_library;
    out.face_start.resize(size_t(nc) + 1);
    for (uint32_t j = 0; j <= nc; ++j) out.face_start[j] = 4 * j;
    out.corner_vert.resize(4 * size_t(nc));
    if (has_uv) out.corner_uv.resize(4 * size_t(nc));
    if (has_nrm) out.corner_nrm.resize(4 * size_t(nc));
    if (has_mat) out.face_material.resize(nc);

    // Pass 1: one side key per corner; the child quad of corner c starts at its original corner and
    // holds its parent's face id in slot 2 until the face points are numbered.
    std::unique_ptr<SideKey[]> sides(new SideKey[nc]);  // every entry is written below: no zero fill
    for (uint32_t f = 0; f < nf; ++f) {
        const uint32_t b = in.face_start[f], e = in.face_start[f + 1];
        for (uint32_t c = b; c < e; ++c) {
            const uint32_t cn = c + 1 < e ? c + 1 : b;
            sides[c] = {edge_key(in.corner_vert[c], in.corner_vert[cn]), c, cn};
            out.corner_vert[4 * size_t(c)] = in.corner_vert[c];
            out.corner_vert[4 * size_t(c) + 2] = f;
            if (has_uv) out.corner_uv[4 * size_t(c)] = in.corner_uv[c];
            if (has_nrm) out.corner_nrm[4 * size_t(c)] = in.corner_nrm[c];
            if (has_mat) out.face_material[c] = in.face_material[f];
        }
    }

    // Pass 2: sort, so the sides of an edge are adjacent and edges come in key order.
    tbb::parallel_sort(sides.get(), sides.get() + nc, [](const SideKey& x, const SideKey& y) {
        return x.edge < y.edge || (x.edge == y.edge && x.c < y.c);
    });

    // Pass 3: count the edges and size the vertex array.
    uint64_t ne64 = 0;
    for (uint32_t i = 0; i < nc; ++i) ne64 += (i == 0 || sides[i].edge != sides[i - 1].edge);
    if (uint64_t(nv) + ne64 + nf >= kInvalid) {
        out = PolygonSoup{};
        return Status::bad_input("catmull_clark_split: " + std::to_string(uint64_t(nv) + ne64 + nf) +
                                 " output vertices would not fit 32-bit indices");
    }
    const uint32_t ne = uint32_t(ne64);
    const uint32_t face_base = nv + ne;
    out.positions.resize(size_t(face_base) + nf);
    for (uint32_t v = 0; v < nv; ++v) out.positions[v] = in.positions[v];

    // The input UVs and normals keep their indices; the new ones are appended.
    out.uvs.resize(in.uvs.size());
    std::copy(in.uvs.begin(), in.uvs.end(), out.uvs.begin());
    out.normals.resize(in.normals.size());
    std::copy(in.normals.begin(), in.normals.end(), out.normals.begin());

    std::vector<VertexSums> sums(smooth ? nv : 0, VertexSums{});

    // Pass 4: face points (centroids), numbered after the edge points.
    for (uint32_t f = 0; f < nf; ++f) {
        const uint32_t b = in.face_start[f], e = in.face_start[f + 1];
        if (b == e) continue;
        Vec3d centroid{0, 0, 0};
        for (uint32_t c = b; c < e; ++c) centroid += to_d(in.positions[in.corner_vert[c]]);
        centroid = centroid * (1.0 / (e - b));
        out.positions[face_base + f] = to_f(centroid);
        for (uint32_t c = b; c < e; ++c) {
            out.corner_vert[4 * size_t(c) + 2] = face_base + f;
            if (smooth) {
                VertexSums& vs = sums[in.corner_vert[c]];
                vs.face_sum += centroid;
                vs.faces += 1;
            }
        }
    }

    // Feature edges as sorted unique keys, matched against the edge runs below.
    std::vector<uint64_t> features;
    features.reserve(in.feature_edges.size() / 2);
    for (size_t i = 0; i + 1 < in.feature_edges.size(); i += 2)
        features.push_back(edge_key(in.feature_edges[i], in.feature_edges[i + 1]));
    std::sort(features.begin(), features.end());
    features.erase(std::unique(features.begin(), features.end()), features.end());
    std::vector<uint64_t> unmatched_features;
    size_t next_feature = 0;

    // Pass 5: edge points, one per run of equal keys, written into the two child quads at each side.
    uint32_t boundary_edges = 0, nonmanifold_edges = 0;
    AttrPair seen_uv[8], seen_nrm[8];
    for (uint32_t i = 0, edge = 0; i < nc; ++edge) {
        const uint64_t key = sides[i].edge;
        uint32_t j = i + 1;
        while (j < nc && sides[j].edge == key) ++j;
        const uint32_t a = key_lo(key), b = key_hi(key), k = j - i, m = nv + edge;

        while (next_feature < features.size() && features[next_feature] < key)
            unmatched_features.push_back(features[next_feature++]);
        const bool feature = next_feature < features.size() && features[next_feature] == key;
        if (feature) {
            ++next_feature;
            out.feature_edges.insert(out.feature_edges.end(), {a, m, m, b});
        }
        boundary_edges += (k == 1);
        nonmanifold_edges += (k > 2);

        const Vec3d pa = to_d(in.positions[a]), pb = to_d(in.positions[b]);
        const bool sharp = k != 2 || feature || a == b;
        if (smooth && !sharp) {
            const Vec3d f0 = to_d(out.positions[out.corner_vert[4 * size_t(sides[i].c) + 2]]);
            const Vec3d f1 = to_d(out.positions[out.corner_vert[4 * size_t(sides[i + 1].c) + 2]]);
            out.positions[m] = to_f((pa + pb + f0 + f1) * 0.25);
        } else {
            out.positions[m] = to_f((pa + pb) * 0.5);
        }
        if (smooth && a != b) {
            sums[a].nb_sum += pb;
            sums[a].edges += 1;
            sums[b].nb_sum += pa;
            sums[b].edges += 1;
            if (sharp) {
                sums[a].sharp_sum += pb;
                sums[a].sharp += 1;
                sums[b].sharp_sum += pa;
                sums[b].sharp += 1;
            }
        }

        int num_uv = 0, num_nrm = 0;
        for (uint32_t r = i; r < j; ++r) {
            const uint32_t c = sides[r].c, cn = sides[r].cn;
            out.corner_vert[4 * size_t(c) + 1] = m;
            out.corner_vert[4 * size_t(cn) + 3] = m;
            const bool c_is_lo = in.corner_vert[c] == a;
            if (has_uv) {
                uint32_t uv = side_attribute(in.corner_uv, in.uvs, out.uvs, c, cn, c_is_lo, seen_uv, num_uv, mid_uv);
                out.corner_uv[4 * size_t(c) + 1] = uv;
                out.corner_uv[4 * size_t(cn) + 3] = uv;
            }
            if (has_nrm) {
                uint32_t n = side_attribute(in.corner_nrm, in.normals, out.normals, c, cn, c_is_lo, seen_nrm,
                                            num_nrm, mid_normal);
                out.corner_nrm[4 * size_t(c) + 1] = n;
                out.corner_nrm[4 * size_t(cn) + 3] = n;
            }
        }
        i = j;
    }
    sides.reset();
    unmatched_features.insert(unmatched_features.end(), features.begin() + next_feature, features.end());
    for (uint64_t key : unmatched_features) out.feature_edges.insert(out.feature_edges.end(), {key_lo(key), key_hi(key)});

    // Pass 6 (smooth): vertex points by the number of sharp edges at each vertex.
    if (smooth) {
        for (uint32_t v = 0; v < nv; ++v) {
            const VertexSums& vs = sums[v];
            const Vec3d p = to_d(in.positions[v]);
            if (vs.edges == 0) continue;  // unreferenced, or only degenerate sides: keep
            if (vs.sharp == 0) {
                const double n = vs.edges;
                const Vec3d q = vs.face_sum * (1.0 / vs.faces);
                const Vec3d r = (p + vs.nb_sum * (1.0 / n)) * 0.5;
                out.positions[v] = to_f((q + 2.0 * r + (n - 3.0) * p) * (1.0 / n));
            } else if (vs.sharp == 2 && vs.faces > 1) {
                out.positions[v] = to_f(vs.sharp_sum * 0.125 + p * 0.75);
            }  // else a corner (or a boundary vertex with one face): kept
        }
    }

    // Pass 7: face-centre UVs and normals, after the edge-midpoint ones.
    auto add_face_centres = [&](const Column<uint32_t>& corner_attr, Column<uint32_t>& out_attr, auto&& mean) {
        for (uint32_t f = 0; f < nf; ++f) {
            const uint32_t b = in.face_start[f], e = in.face_start[f + 1];
            bool all = b < e;
            for (uint32_t c = b; c < e && all; ++c) all = corner_attr[c] != kInvalid;
            const uint32_t idx = all ? mean(b, e) : kInvalid;
            for (uint32_t c = b; c < e; ++c) out_attr[4 * size_t(c) + 2] = idx;
        }
    };
    if (has_uv)
        add_face_centres(in.corner_uv, out.corner_uv, [&](uint32_t b, uint32_t e) {
            double x = 0, y = 0;
            for (uint32_t c = b; c < e; ++c) {
                x += in.uvs[in.corner_uv[c]].x;
                y += in.uvs[in.corner_uv[c]].y;
            }
            out.uvs.push_back(Vec2f{float(x / (e - b)), float(y / (e - b))});
            return uint32_t(out.uvs.size() - 1);
        });
    if (has_nrm)
        add_face_centres(in.corner_nrm, out.corner_nrm, [&](uint32_t b, uint32_t e) {
            Vec3d sum{0, 0, 0};
            for (uint32_t c = b; c < e; ++c) sum += to_d(in.normals[in.corner_nrm[c]]);
            out.normals.push_back(to_f(normalized(sum)));
            return uint32_t(out.normals.size() - 1);
        });

    spdlog::debug("catmull_clark_split: {} faces -> {} quads, {} vertices ({} edges: {} boundary, {} non-manifold)",
                  nf, nc, out.positions.size(), ne, boundary_edges, nonmanifold_edges);
    return Status::ok();
}

}  // namespace qlod
