// SPDX-License-Identifier: MIT
// build_level_mesh(): soup -> glTF primitives (gltf_level_mesh.h).
//
// Method: (1) face normals by Newell's method (area-weighted). (2) Smooth sectors: every corner
// starts alone; the edges of all faces are sorted by their vertex pair, and across each edge shared
// by exactly two oppositely oriented faces that is not a feature edge the two corners at either end
// are merged (union-find). A vertex then has one sector per smooth fan, and the sector normal is the
// normalised sum of its faces' normals. (3) Per material, glTF vertices are the distinct (sector,
// UV) pairs in order of first use: each sector keeps its first glTF vertex, further UVs of the
// same sector (seams) are chained from it. (4) Faces are triangulated as gltf_level_mesh.h says.
#include "gltf_level_mesh.h"

#include <algorithm>
#include <string>

namespace qlod {

namespace {

uint32_t find_root(std::vector<uint32_t>& parent, uint32_t c) {
    while (parent[c] != c) {
        parent[c] = parent[parent[c]];
        c = parent[c];
    }
    return c;
}

void unite(std::vector<uint32_t>& parent, uint32_t a, uint32_t b) {
    a = find_root(parent, a);
    b = find_root(parent, b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

uint64_t edge_key(uint32_t a, uint32_t b) {
    return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a;
}

Vec3d newell_normal(const PolygonSoup& soup, size_t f) {
    const uint32_t* v = soup.face(f);
    const uint32_t n = soup.face_size(f);
    Vec3d s{0, 0, 0};
    for (uint32_t k = 0; k < n; ++k) {
        const Vec3d a = to_d(soup.positions[v[k]]), b = to_d(soup.positions[v[(k + 1) % n]]);
        s.x += (a.y - b.y) * (a.z + b.z);
        s.y += (a.z - b.z) * (a.x + b.x);
        s.z += (a.x - b.x) * (a.y + b.y);
    }
    return s;
}

// Smooth-sector id of every corner (stage 2), dense in [0, num_sectors).
std::vector<uint32_t> smooth_sectors(const PolygonSoup& soup, uint32_t& num_sectors) {
    const size_t nc = soup.num_corners();
    std::vector<uint32_t> parent(nc);
    for (size_t c = 0; c < nc; ++c) parent[c] = uint32_t(c);
    std::vector<uint64_t> features;
    for (size_t i = 0; i + 1 < soup.feature_edges.size(); i += 2)
        features.push_back(edge_key(soup.feature_edges[i], soup.feature_edges[i + 1]));
    std::sort(features.begin(), features.end());

    struct Edge { uint64_t key; uint32_t c, cn; };  // corner c runs to its next corner cn
    std::vector<Edge> edges;
    edges.reserve(nc);
    for (size_t f = 0; f < soup.num_faces(); ++f) {
        const uint32_t s = soup.face_start[f], n = soup.face_size(f);
        for (uint32_t k = 0; k < n; ++k) {
            const uint32_t c = s + k, cn = s + (k + 1) % n;
            const uint32_t a = soup.corner_vert[c], b = soup.corner_vert[cn];
            if (a != b) edges.push_back({edge_key(a, b), c, cn});
        }
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
        return x.key != y.key ? x.key < y.key : x.c < y.c;
    });
    for (size_t i = 0; i < edges.size();) {
        size_t j = i + 1;
        while (j < edges.size() && edges[j].key == edges[i].key) ++j;
        if (j - i == 2 && !std::binary_search(features.begin(), features.end(), edges[i].key)) {
            const Edge &e1 = edges[i], &e2 = edges[i + 1];
            if (soup.corner_vert[e1.c] == soup.corner_vert[e2.cn]) {  // opposite directions
                unite(parent, e1.c, e2.cn);
                unite(parent, e1.cn, e2.c);
            }
        }
        i = j;
    }
    // Dense sector ids in order of first corner: every corner points at its root (the smallest
    // corner of its set), then roots are numbered in order and the others copy their root's id.
    for (size_t c = 0; c < nc; ++c) parent[c] = find_root(parent, uint32_t(c));
    uint32_t sectors = 0;
    for (size_t c = 0; c < nc; ++c) parent[c] = parent[c] == c ? sectors++ : parent[parent[c]];
    num_sectors = sectors;
    return parent;
}

}  // namespace

Status build_level_mesh(const PolygonSoup& soup, const LevelMeshSettings& settings, std::vector<GltfPrimitiveMesh>& out) {
    out.clear();
    const size_t nf = soup.num_faces(), nc = soup.num_corners();
    const bool has_uv = !soup.corner_uv.empty();
    const size_t num_materials = soup.materials.size();
    if (!soup.face_material.empty() && num_materials == 0)
        return Status::error(ErrorKind::usage, "level mesh: face materials without material names");
    for (size_t c = 0; c < nc; ++c) {
        if (soup.corner_vert[c] >= soup.num_vertices())
            return Status::error(ErrorKind::usage, "level mesh: corner " + std::to_string(c) + " refers to a missing vertex");
        if (has_uv && soup.corner_uv[c] != kInvalid && soup.corner_uv[c] >= soup.uvs.size())
            return Status::error(ErrorKind::usage, "level mesh: corner " + std::to_string(c) + " refers to a missing UV");
    }
    for (size_t f = 0; f < soup.face_material.size(); ++f)
        if (soup.face_material[f] >= num_materials)
            return Status::error(ErrorKind::usage, "level mesh: face " + std::to_string(f) + " has no material");

    // Stages 1-2: sector normals.
    uint32_t num_sectors = 0;
    const std::vector<uint32_t> sector = smooth_sectors(soup, num_sectors);
    std::vector<Vec3d> sector_n(num_sectors, Vec3d{0, 0, 0});
    for (size_t f = 0; f < nf; ++f) {
        const Vec3d n = newell_normal(soup, f);
        for (uint32_t c = soup.face_start[f]; c < soup.face_start[f + 1]; ++c) sector_n[sector[c]] += n;
    }
    // glTF vertices of a sector: the first in sector_vertex (tagged with its primitive), further
    // ones (other UVs) chained through vertex_next.
    std::vector<uint32_t> sector_vertex(num_sectors, kInvalid), sector_prim(num_sectors, kInvalid);

    // Faces by material (counting sort keeps the soup order within a material).
    const size_t buckets = std::max<size_t>(num_materials, 1);
    auto material_of = [&](size_t f) -> size_t { return soup.face_material.empty() ? 0 : soup.face_material[f]; };
    std::vector<uint32_t> start(buckets + 1, 0), order(nf);
    for (size_t f = 0; f < nf; ++f) ++start[material_of(f) + 1];
    for (size_t b = 0; b < buckets; ++b) start[b + 1] += start[b];
    {
        std::vector<uint32_t> fill(start.begin(), start.end() - 1);
        for (size_t f = 0; f < nf; ++f) order[fill[material_of(f)]++] = uint32_t(f);
    }

    std::vector<uint32_t> gv;
    for (size_t b = 0; b < buckets; ++b) {
        if (start[b] == start[b + 1]) continue;
        GltfPrimitiveMesh prim;
        prim.material = num_materials == 0 ? -1 : int(b);
        size_t corners = 0, triangles = 0;
        for (uint32_t i = start[b]; i < start[b + 1]; ++i) {
            const uint32_t n = soup.face_size(order[i]);
            corners += n;
            triangles += n >= 3 ? n - 2 : 0;
        }
        prim.indices.reserve(3 * triangles);
        prim.positions.reserve(corners / 4 + 16), prim.normals.reserve(corners / 4 + 16);
        if (has_uv) prim.uvs.reserve(corners / 4 + 16);
        std::vector<uint32_t> vertex_uv, vertex_next;
        vertex_uv.reserve(corners / 4 + 16), vertex_next.reserve(corners / 4 + 16);
        const uint32_t prim_tag = uint32_t(out.size());
        uint32_t prev_first = kInvalid;
        for (uint32_t i = start[b]; i < start[b + 1]; ++i) {
            const uint32_t f = order[i], s = soup.face_start[f], n = soup.face_size(f);
            // Stage 3: glTF vertices of the face's corners.
            gv.resize(n);
            for (uint32_t k = 0; k < n; ++k) {
                const uint32_t c = s + k;
                const uint32_t uv = has_uv ? soup.corner_uv[c] : kInvalid, sc = sector[c];
                uint32_t id = sector_prim[sc] == prim_tag ? sector_vertex[sc] : kInvalid, last = kInvalid;
                while (id != kInvalid && vertex_uv[id] != uv) last = id, id = vertex_next[id];
                if (id == kInvalid) {
                    id = uint32_t(prim.positions.size());
                    if (last == kInvalid) sector_vertex[sc] = id, sector_prim[sc] = prim_tag;
                    else vertex_next[last] = id;
                    vertex_uv.push_back(uv);
                    vertex_next.push_back(kInvalid);
                    prim.positions.push_back(soup.positions[soup.corner_vert[c]]);
                    Vec3d nrm = normalized(sector_n[sc]);
                    if (nrm.x == 0 && nrm.y == 0 && nrm.z == 0) nrm = normalized(newell_normal(soup, f));
                    if (nrm.x == 0 && nrm.y == 0 && nrm.z == 0) nrm = {0, 0, 1};
                    prim.normals.push_back(to_f(nrm));
                    if (has_uv) {
                        const Vec2f t = uv == kInvalid ? Vec2f{0, 0} : soup.uvs[uv];
                        prim.uvs.push_back({t.x, 1.0f - t.y});
                    }
                }
                gv[k] = id;
            }
            if (n < 3) continue;
            // Stage 4: triangles.
            uint32_t first = 0;
            if (n == 4) {
                first = splits_along_13(soup, f) ? 1 : 0;
                if (settings.keep_quads && gv[first] == prev_first) first += 2;
                ++prim.quads;
            } else if (settings.keep_quads && gv[0] == prev_first) {
                first = 1;
            }
            for (uint32_t k = 1; k + 1 < n; ++k)
                prim.indices.insert(prim.indices.end(),
                                    {gv[first], gv[(first + k) % n], gv[(first + k + 1) % n]});
            prev_first = gv[first];
            ++prim.polygons;
        }
        out.push_back(std::move(prim));
    }
    return Status::ok();
}

}  // namespace qlod
