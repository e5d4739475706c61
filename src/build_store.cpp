// SPDX-License-Identifier: MIT
// build_store: half-edge connectivity from a quad soup, with the bad topology of real scans cleaned.
//
// Method (no map or hash node per edge):
//  1. drop faces with a repeated vertex or zero area, then duplicates (same vertex set, found by sorting
//     the faces' sorted corner keys), then unreferenced vertices (dense renumbering);
//  2. sort all half-edges by their undirected key (min, max vertex): each run of equal keys is one edge;
//     a run of two becomes a twin pair, a longer run (an edge shared by 3+ faces) keeps its first
//     opposite pair and cuts the rest, so the edge splits into manifold pieces;
//  3. make orientation consistent: a breadth-first walk over faces flips those whose shared edge runs in
//     the same direction as their neighbour's (per component, the smaller side flips); an edge that still
//     disagrees (a Moebius band) is cut;
//  4. split non-manifold vertices: every fan of quads around a vertex beyond its first gets its own copy;
//  5. flag soup feature edges, copy attributes, link vertices.
// Memory while building: 16 B per half-edge key (64 B per quad) plus 1 B per half-edge, on top of the store.
#include "build_store.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <spdlog/spdlog.h>
#include <tbb/parallel_sort.h>

namespace qlod {

namespace {

struct EdgeKey {
    uint64_t key;  // (min vertex << 32) | max vertex
    uint32_t h;    // half-edge
    bool operator<(const EdgeKey& o) const { return key < o.key || (key == o.key && h < o.h); }
};

uint64_t undirected(uint32_t a, uint32_t b) {
    return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a;
}

double quad_area2(const Vec3f* p, const uint32_t* q) {
    // Twice the vector area of a (possibly non-planar) quad: the cross product of its diagonals.
    Vec3d d0 = to_d(p[q[2]]) - to_d(p[q[0]]);
    Vec3d d1 = to_d(p[q[3]]) - to_d(p[q[1]]);
    return norm(cross(d0, d1));
}

}  // namespace

Status build_store(const PolygonSoup& soup, QuadStore& out, BuildReport& report, const BuildSettings& settings) {
    report = BuildReport{};
    const size_t nf_in = soup.num_faces();
    const size_t nv_in = soup.num_vertices();
    if (nf_in >= (size_t(1) << 30)) return Status::error(ErrorKind::budget, "too many faces for 32-bit half-edges");

    // Bounding box diagonal, for the zero-area test.
    double diag2 = 0;
    if (nv_in > 0) {
        Vec3d lo = to_d(soup.positions[0]), hi = lo;
        for (size_t v = 0; v < nv_in; ++v) {
            Vec3d p = to_d(soup.positions[v]);
            lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
            hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
        }
        diag2 = dot(hi - lo, hi - lo);
    }
    const double min_area2 = diag2 * 1e-24;

    // 1. Keep faces that are proper quads.
    std::vector<uint32_t> kept;  // soup face ids
    kept.reserve(nf_in);
    for (size_t f = 0; f < nf_in; ++f) {
        const uint32_t n = soup.face_size(f);
        const uint32_t* q = soup.face(f);
        if (n != 4) {
            ++report.non_quad_faces;
            continue;
        }
        bool bad = false;
        for (int i = 0; i < 4; ++i) {
            if (q[i] >= nv_in)
                return Status::bad_input("face " + std::to_string(f) + " references vertex " + std::to_string(q[i]) +
                                         " of " + std::to_string(nv_in));
            for (int j = 0; j < i; ++j) bad |= q[i] == q[j];
        }
        if (bad || quad_area2(soup.positions.data(), q) <= min_area2) {
            ++report.degenerate_faces;
            continue;
        }
        kept.push_back(uint32_t(f));
    }
    if (report.non_quad_faces)
        return Status::bad_input(std::to_string(report.non_quad_faces) +
                                 " faces are not quads; split the mesh first (catmull_clark_split)");
    {
        // Duplicates: same vertex set as an earlier face.
        struct FaceKey {
            uint32_t v[4];
            uint32_t f;
        };
        std::vector<FaceKey> keys(kept.size());
        for (size_t i = 0; i < kept.size(); ++i) {
            const uint32_t* q = soup.face(kept[i]);
            FaceKey k{{q[0], q[1], q[2], q[3]}, uint32_t(i)};
            std::sort(k.v, k.v + 4);
            keys[i] = k;
        }
        tbb::parallel_sort(keys.begin(), keys.end(), [](const FaceKey& a, const FaceKey& b) {
            for (int i = 0; i < 4; ++i)
                if (a.v[i] != b.v[i]) return a.v[i] < b.v[i];
            return a.f < b.f;
        });
        std::vector<uint8_t> dup(kept.size(), 0);
        for (size_t i = 1; i < keys.size(); ++i)
            if (std::equal(keys[i].v, keys[i].v + 4, keys[i - 1].v)) dup[keys[i].f] = 1;
        size_t w = 0;
        for (size_t i = 0; i < kept.size(); ++i) {
            if (dup[i]) ++report.duplicate_faces;
            else kept[w++] = kept[i];
        }
        kept.resize(w);
    }
    const uint32_t nf = uint32_t(kept.size());

    // Dense vertex renumbering over referenced vertices.
    std::vector<uint32_t> vmap(nv_in, kInvalid);
    for (uint32_t f : kept)
        for (int k = 0; k < 4; ++k) vmap[soup.face(f)[k]] = 0;
    uint32_t nv = 0;
    for (size_t v = 0; v < nv_in; ++v)
        if (vmap[v] != kInvalid) vmap[v] = nv++;
    report.unreferenced_vertices = uint32_t(nv_in - nv);

    Status s = out.init(settings.backing);
    if (!s) return s;
    out.v_pos.reserve(nv);
    for (size_t v = 0; v < nv_in; ++v)
        if (vmap[v] != kInvalid) out.add_vertex(soup.positions[v]);
    out.he_vert.reserve(size_t(4) * nf);
    out.he_twin.reserve(size_t(4) * nf);
    for (uint32_t f : kept) {
        const uint32_t* q = soup.face(f);
        out.add_quad(vmap[q[0]], vmap[q[1]], vmap[q[2]], vmap[q[3]]);
    }
    const uint32_t nh = 4 * nf;

    // 2. Sort half-edges by undirected key.
    std::vector<EdgeKey> ek(nh);
    for (uint32_t h = 0; h < nh; ++h) ek[h] = {undirected(out.he_vert[h], out.he_vert[he_next(h)]), h};
    tbb::parallel_sort(ek.begin(), ek.end());

    // Pairs: for each edge run, the first two half-edges (preferring an opposite pair) become partners;
    // `same_dir` marks partners that run the same way (one of the two faces must flip).
    std::vector<uint32_t> partner(nh, kInvalid);
    for (size_t i = 0; i < nh;) {
        size_t j = i + 1;
        while (j < nh && ek[j].key == ek[i].key) ++j;
        const size_t run = j - i;
        if (run > 2) ++report.nonmanifold_edges;
        if (run >= 2) {
            // Prefer an opposite-direction pair among the run; else the first two.
            size_t a = i, b = i + 1;
            bool found = false;
            for (size_t x = i; x < j && !found; ++x)
                for (size_t y = x + 1; y < j && !found; ++y)
                    if (out.he_vert[ek[x].h] != out.he_vert[ek[y].h]) { a = x; b = y; found = true; }
            if (run == 2 || found) {
                partner[ek[a].h] = ek[b].h;
                partner[ek[b].h] = ek[a].h;
            }
        }
        i = j;
    }

    // 3. Orientation: breadth-first over faces, flip[f] chosen so that partners run opposite ways.
    std::vector<uint8_t> flip(nf, 0), seen(nf, 0);
    if (settings.fix_orientation) {
        std::vector<uint32_t> queue, comp;
        for (uint32_t root = 0; root < nf; ++root) {
            if (seen[root]) continue;
            queue.assign(1, root);
            comp.clear();
            seen[root] = 1;
            size_t flipped = 0;
            for (size_t qi = 0; qi < queue.size(); ++qi) {
                uint32_t f = queue[qi];
                comp.push_back(f);
                flipped += flip[f];
                for (uint32_t k = 0; k < 4; ++k) {
                    uint32_t h = 4 * f + k, t = partner[h];
                    if (t == kInvalid) continue;
                    uint32_t g = he_face(t);
                    bool same = out.he_vert[h] == out.he_vert[t];
                    uint8_t want = uint8_t(flip[f] ^ (same ? 1 : 0));
                    if (!seen[g]) {
                        seen[g] = 1;
                        flip[g] = want;
                        queue.push_back(g);
                    }
                }
            }
            if (2 * flipped > comp.size())
                for (uint32_t f : comp) flip[f] ^= 1;
        }
    }
    // Apply the flips: (v0 v1 v2 v3) -> (v0 v3 v2 v1); edge k becomes edge 3 - k, corner k becomes (4 - k) & 3.
    auto new_he = [&](uint32_t h) { return flip[he_face(h)] ? (h & ~3u) | (3 - (h & 3)) : h; };
    for (uint32_t f = 0; f < nf; ++f) {
        if (!flip[f]) continue;
        std::swap(out.he_vert[4 * f + 1], out.he_vert[4 * f + 3]);
        ++report.flipped_faces;
    }
    for (uint32_t h = 0; h < nh; ++h) {
        uint32_t t = partner[h];
        if (t == kInvalid) continue;
        uint32_t nh_ = new_he(h), nt = new_he(t);
        if (out.he_vert[nh_] == out.he_vert[nt]) {
            // Still the same direction: no consistent orientation (Moebius): cut the edge.
            if (h < t) ++report.orientation_conflicts;
            continue;
        }
        out.he_twin[nh_] = nt;
    }

    // 4. Split non-manifold vertices: one vertex per fan.
    {
        std::vector<uint8_t> visited(nh, 0);
        std::vector<uint8_t> owned(nv, 0);
        for (uint32_t h0 = 0; h0 < nh; ++h0) {
            if (visited[h0]) continue;
            const uint32_t v = out.he_vert[h0];
            // Rotate clockwise to the start of the fan (or all the way round).
            uint32_t start = h0;
            for (;;) {
                uint32_t t = out.he_twin[start];
                if (t == kInvalid) break;
                uint32_t cw = he_next(t);
                if (cw == h0) break;
                start = cw;
            }
            uint32_t target = v;
            if (owned[v]) {
                target = out.add_vertex(out.v_pos[v]);
                ++report.nonmanifold_vertices;
            }
            owned[v] = 1;
            uint32_t h = start;
            do {
                visited[h] = 1;
                out.he_vert[h] = target;
                h = out.he_twin[he_prev(h)];
            } while (h != kInvalid && h != start);
        }
    }

    // 5. Attributes, features, vertex links.
    auto corner_of = [&](uint32_t f, uint32_t k) {
        // Soup corner feeding store corner k of quad f, flips undone.
        uint32_t sk = flip[f] ? ((4 - k) & 3) : k;
        return soup.face_start[kept[f]] + sk;
    };
    if (!soup.corner_uv.empty()) {
        out.uv.resize(soup.uvs.size());
        std::copy(soup.uvs.begin(), soup.uvs.end(), out.uv.begin());
        out.he_uv.resize(nh);
        for (uint32_t h = 0; h < nh; ++h) out.he_uv[h] = soup.corner_uv[corner_of(he_face(h), h & 3)];
    }
    if (!soup.corner_nrm.empty()) {
        out.nrm.resize(soup.normals.size());
        std::copy(soup.normals.begin(), soup.normals.end(), out.nrm.begin());
        out.he_nrm.resize(nh);
        for (uint32_t h = 0; h < nh; ++h) out.he_nrm[h] = soup.corner_nrm[corner_of(he_face(h), h & 3)];
    }
    if (!soup.face_material.empty()) {
        out.f_material.resize(nf);
        for (uint32_t f = 0; f < nf; ++f) out.f_material[f] = soup.face_material[kept[f]];
    }
    out.materials = soup.materials;
    out.material_library = soup.material_library;
    if (!soup.feature_edges.empty()) {
        out.he_flags.resize(nh);
        for (size_t i = 0; i + 1 < soup.feature_edges.size(); i += 2) {
            uint32_t a = soup.feature_edges[i], b = soup.feature_edges[i + 1];
            if (a >= nv_in || b >= nv_in || vmap[a] == kInvalid || vmap[b] == kInvalid) continue;
            uint64_t key = undirected(vmap[a], vmap[b]);
            auto it = std::lower_bound(ek.begin(), ek.end(), EdgeKey{key, 0});
            bool found = false;
            for (; it != ek.end() && it->key == key; ++it) {
                out.he_flags[new_he(it->h)] |= kHFeature;
                found = true;
            }
            report.feature_edges += found;
        }
    }
    out.rebuild_vertex_links();

    if (report.degenerate_faces || report.duplicate_faces || report.nonmanifold_edges || report.nonmanifold_vertices ||
        report.unreferenced_vertices || report.flipped_faces || report.orientation_conflicts)
        spdlog::info(
            "cleaned input: {} degenerate and {} duplicate faces dropped, {} non-manifold edges and {} vertices split, "
            "{} unreferenced vertices dropped, {} faces reoriented, {} orientation conflicts cut",
            report.degenerate_faces, report.duplicate_faces, report.nonmanifold_edges, report.nonmanifold_vertices,
            report.unreferenced_vertices, report.flipped_faces, report.orientation_conflicts);
    return Status::ok();
}

void store_to_soup(const QuadStore& store, PolygonSoup& out) {
    out = PolygonSoup();
    const uint32_t nv = store.num_vertices(), nf = store.num_faces();
    std::vector<uint32_t> vmap(nv, kInvalid);
    uint32_t n = 0;
    for (uint32_t v = 0; v < nv; ++v)
        if (!store.vertex_dead(v)) vmap[v] = n++;
    out.positions.reserve(n);
    for (uint32_t v = 0; v < nv; ++v)
        if (vmap[v] != kInvalid) out.positions.push_back(store.v_pos[v]);
    const bool has_uv = !store.he_uv.empty(), has_nrm = !store.he_nrm.empty();
    const bool has_mat = !store.f_material.empty(), has_feat = !store.he_flags.empty();
    if (has_uv) std::copy(store.uv.begin(), store.uv.end(), (out.uvs.resize(store.uv.size()), out.uvs.begin()));
    if (has_nrm) std::copy(store.nrm.begin(), store.nrm.end(), (out.normals.resize(store.nrm.size()), out.normals.begin()));
    out.face_start.reserve(size_t(store.live_faces) + 1);
    out.corner_vert.reserve(size_t(store.live_faces) * 4);
    for (uint32_t f = 0; f < nf; ++f) {
        if (store.face_dead(f)) continue;
        uint32_t q[4], uv[4], nr[4];
        for (uint32_t k = 0; k < 4; ++k) {
            q[k] = vmap[store.he_vert[4 * f + k]];
            if (has_uv) uv[k] = store.he_uv[4 * f + k];
            if (has_nrm) nr[k] = store.he_nrm[4 * f + k];
        }
        out.add_face(q, 4, has_uv ? uv : nullptr, has_nrm ? nr : nullptr);
        if (has_mat) out.face_material.push_back(store.f_material[f]);
        if (has_feat)
            for (uint32_t k = 0; k < 4; ++k) {
                if (store.lists_feature_edge(4 * f + k)) {
                    out.feature_edges.push_back(q[k]);
                    out.feature_edges.push_back(q[(k + 1) & 3]);
                }
            }
    }
    out.materials = store.materials;
    out.material_library = store.material_library;
}

}  // namespace qlod
