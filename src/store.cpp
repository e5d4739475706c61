// SPDX-License-Identifier: MIT
// QuadStore housekeeping: backing, element creation, tombstones, vertex links and compaction.
// See store.h for the layout and the orbit convention.
#include "store.h"

#include <cassert>

namespace qlod {

namespace {

template <class T>
Status make_column(Column<T>& c, const StoreBacking& b, const char* name) {
    if (b.dir.empty()) {
        c = Column<T>();
        return Status::ok();
    }
    return c.create_file(b.dir + "/" + name + ".col", 0, name);
}

// Keeps the entries of c whose map entry is valid, at their new index (a forward copy: new <= old).
// The written pages of a mapped column are flushed as they go (a memory cgroup reclaims clean pages only).
template <class T, class Map>
Status squeeze(Column<T>& c, const Map& map, size_t per_element) {
    if (c.empty()) return Status::ok();
    size_t kept = 0;
    for (size_t i = 0; i < map.size(); ++i) {
        if (map[i] == kInvalid) continue;
        for (size_t k = 0; k < per_element; ++k) c[map[i] * per_element + k] = c[i * per_element + k];
        kept = map[i] + 1;
    }
    c.resize(kept * per_element);
    return c.sync();
}

// compact()'s method with the old-to-new maps in any indexable of the right sizes (vectors in memory,
// columns in scratch files). Status io when flushing a mapped column fails (never in memory).
template <class Map>
Status compact_with(QuadStore& s, Map& face, Map& vertex) {
    const uint32_t nf = s.num_faces(), nv = s.num_vertices();
    uint32_t next_f = 0, next_v = 0;
    for (uint32_t f = 0; f < nf; ++f) face[f] = s.face_dead(f) ? kInvalid : next_f++;
    for (uint32_t v = 0; v < nv; ++v) vertex[v] = s.vertex_dead(v) ? kInvalid : next_v++;

    auto map_he = [&](uint32_t h) { return h == kInvalid ? kInvalid : 4 * face[h >> 2] + (h & 3); };
    for (uint32_t h = 0; h < 4 * nf; ++h) {
        if (face[h >> 2] == kInvalid) continue;
        s.he_vert[h] = vertex[s.he_vert[h]];
        s.he_twin[h] = map_he(s.he_twin[h]);
    }
    for (uint32_t v = 0; v < nv; ++v)
        if (vertex[v] != kInvalid) s.v_out[v] = map_he(s.v_out[v]);

    s.live_faces = next_f;
    s.live_vertices = next_v;
    for (Status st : {squeeze(s.he_vert, face, 4), squeeze(s.he_twin, face, 4), squeeze(s.he_flags, face, 4),
                      squeeze(s.he_uv, face, 4), squeeze(s.he_nrm, face, 4), squeeze(s.f_material, face, 1),
                      squeeze(s.v_pos, vertex, 1), squeeze(s.v_out, vertex, 1), squeeze(s.v_flags, vertex, 1),
                      squeeze(s.v_quadric, vertex, 1)})
        if (!st) return st;
    return Status::ok();
}

}  // namespace

void QuadStore::prefetch(uint32_t f0, uint32_t f1) const {
    if (!he_vert.file_backed() || f0 >= f1) return;
    const size_t h0 = 4 * size_t(f0), h1 = 4 * size_t(f1);
    he_vert.willneed(h0, h1), he_twin.willneed(h0, h1), he_flags.willneed(h0, h1);
    he_uv.willneed(h0, h1), he_nrm.willneed(h0, h1), f_material.willneed(f0, f1);
    const double per = double(num_vertices()) / double(std::max(1u, num_faces()));
    const size_t margin = 1024;
    const size_t v0 = size_t(double(f0) * per), v1 = size_t(double(f1) * per) + margin;
    const size_t lo = v0 > margin ? v0 - margin : 0;
    v_pos.willneed(lo, v1), v_out.willneed(lo, v1), v_flags.willneed(lo, v1), v_quadric.willneed(lo, v1);
}

Status QuadStore::init(const StoreBacking& b) {
    Status s;
    if (!(s = make_column(he_vert, b, "he_vert"))) return s;
    if (!(s = make_column(he_twin, b, "he_twin"))) return s;
    if (!(s = make_column(he_flags, b, "he_flags"))) return s;
    if (!(s = make_column(v_pos, b, "v_pos"))) return s;
    if (!(s = make_column(v_out, b, "v_out"))) return s;
    if (!(s = make_column(v_flags, b, "v_flags"))) return s;
    if (!(s = make_column(v_quadric, b, "v_quadric"))) return s;
    if (!(s = make_column(he_uv, b, "he_uv"))) return s;
    if (!(s = make_column(uv, b, "uv"))) return s;
    if (!(s = make_column(he_nrm, b, "he_nrm"))) return s;
    if (!(s = make_column(nrm, b, "nrm"))) return s;
    if (!(s = make_column(f_material, b, "f_material"))) return s;
    materials.clear();
    material_library.clear();
    live_faces = live_vertices = 0;
    return Status::ok();
}

uint32_t QuadStore::add_vertex(Vec3f p) {
    uint32_t v = num_vertices();
    v_pos.push_back(p);
    v_out.push_back(kInvalid);
    v_flags.push_back(0);
    ++live_vertices;
    return v;
}

uint32_t QuadStore::add_quad(uint32_t a, uint32_t b, uint32_t c, uint32_t d) {
    uint32_t f = num_faces();
    for (uint32_t v : {a, b, c, d}) {
        he_vert.push_back(v);
        he_twin.push_back(kInvalid);
    }
    ++live_faces;
    return f;
}

void QuadStore::kill_face(uint32_t f) {
    assert(!face_dead(f));
    for (uint32_t k = 0; k < 4; ++k) {
        he_vert[4 * f + k] = kInvalid;
        he_twin[4 * f + k] = kInvalid;
    }
    --live_faces;
}

void QuadStore::kill_vertex(uint32_t v) {
    assert(!vertex_dead(v));
    v_flags[v] = kVDead;
    v_out[v] = kInvalid;
    --live_vertices;
}

void QuadStore::rebuild_vertex_links() {
    const uint32_t nv = num_vertices();
    for (uint32_t v = 0; v < nv; ++v) {
        if (vertex_dead(v)) continue;
        v_out[v] = kInvalid;
        v_flags[v] &= uint8_t(~kVBoundary);
    }
    const uint32_t nh = num_halfedges();
    for (uint32_t h = 0; h < nh; ++h) {
        uint32_t v = he_vert[h];
        if (v == kInvalid) continue;
        if (he_twin[h] == kInvalid) {
            v_out[v] = h;  // the boundary outgoing half-edge wins
            v_flags[v] |= kVBoundary;
        } else if (v_out[v] == kInvalid) {
            v_out[v] = h;
        }
    }
}

CompactMap QuadStore::compact() {
    CompactMap m;
    m.face.resize(num_faces());
    m.vertex.resize(num_vertices());
    (void)compact_with(*this, m.face, m.vertex);  // in memory unless the store is mapped: see compact(dir, ...)
    return m;
}

Status QuadStore::compact(const std::string& dir, Column<uint32_t>& face_map) {
    Column<uint32_t> vertex_map;
    face_map = Column<uint32_t>();
    if (dir.empty()) {
        face_map.resize(num_faces());
        vertex_map.resize(num_vertices());
    } else {
        if (Status st = face_map.create_file(dir + "/compact_faces.col", num_faces(), "compact_faces"); !st) return st;
        if (Status st = vertex_map.create_file(dir + "/compact_vertices.col", num_vertices(), "compact_vertices"); !st)
            return st;
    }
    return compact_with(*this, face_map, vertex_map);
}

void QuadStore::shrink_to_fit() {
    he_vert.shrink_to_fit();
    he_twin.shrink_to_fit();
    he_flags.shrink_to_fit();
    v_pos.shrink_to_fit();
    v_out.shrink_to_fit();
    v_flags.shrink_to_fit();
    v_quadric.shrink_to_fit();
    he_uv.shrink_to_fit();
    uv.shrink_to_fit();
    he_nrm.shrink_to_fit();
    nrm.shrink_to_fit();
    f_material.shrink_to_fit();
}

size_t QuadStore::bytes() const {
    return he_vert.mapped_bytes() + he_twin.mapped_bytes() + he_flags.mapped_bytes() + v_pos.mapped_bytes() +
           v_out.mapped_bytes() + v_flags.mapped_bytes() + v_quadric.mapped_bytes() + he_uv.mapped_bytes() +
           uv.mapped_bytes() + he_nrm.mapped_bytes() + nrm.mapped_bytes() + f_material.mapped_bytes();
}

}  // namespace qlod
