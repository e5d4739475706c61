// SPDX-License-Identifier: MIT
// QuadStore: the compact quad half-edge store every algorithm works on.
//
// Method: implicit half-edges (halfedge.h): the quad index buffer he_vert is the half-edge-to-vertex
// column and only he_twin is added. Per vertex: position, one outgoing half-edge, flags, and optional
// columns for a quadric and attributes. Deleting marks tombstones (he_vert[4f] = kInvalid, kVDead);
// compact() between phases squeezes them out and returns the old-to-new permutations so that any
// column kept outside the store can follow. Every column is a Column<T>, in anonymous memory or in
// mapped files under one directory (StoreBacking), so the same code runs in core and out of core.
//
// Orbit convention: the outgoing half-edges of v, counter-clockwise, are h, twin(prev(h)), ...
// For a boundary vertex v_out[v] is the outgoing half-edge whose twin is kInvalid, so the
// counter-clockwise walk from it ends at the outgoing half-edge h with twin(prev(h)) == kInvalid.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "column.h"
#include "halfedge.h"
#include "status.h"
#include "vec.h"

namespace qlod {

enum VertexFlag : uint8_t {
    kVDead = 1,      // tombstone: removed by a collapse or by cleaning
    kVBoundary = 2,  // lies on an open boundary
    kVFeature = 4,   // lies on a feature curve
    kVCorner = 8,    // feature corner (feature valence other than 2): never moves
    kVLocked = 16,   // must not move or merge (block borders out of core, user locks)
};

enum HalfEdgeFlag : uint8_t {
    kHFeature = 1,   // the edge is a feature edge (set on both half-edges of a twin pair)
    kHSeam = 2,      // UV seam: the two sides carry different UVs
    kHMaterial = 4,  // material boundary
};

// Plane quadric of Garland and Heckbert, stored about its vertex's position o (v_pos in quadric.h's local
// frame): error(p) = (p - o)^T A (p - o) + 2 b^T (p - o) + c, A symmetric. About the vertex the float
// coefficients stay small where the quadric is evaluated; about the frame's origin (until session 17) a
// plane's c is up to w / 4 and error(p) cancelled to a noise of about 1e-4 of the diagonal (dragon_split1:
// a vertex's own quadric at its own position, exactly 0, gave q90 6.4e-5 and q99 1.2e-4 against a mean
// edge of 6.3e-4; about the vertex 4.5e-9 / 8.5e-9). So whatever moves a vertex re-writes its quadric about
// the new position (quadric.h: vertex_quadric, set_vertex_quadric); merges sum their members' quadrics
// and write the sum about the merged position.
struct Quadric {
    float a00, a01, a02, a11, a12, a22;
    float b0, b1, b2;
    float c;
};

// Where the columns live: anonymous memory (dir empty) or mapped files in dir.
struct StoreBacking {
    std::string dir;  // empty: anonymous memory; else a scratch directory for the column files
};

// Old-to-new index maps returned by compact(); kInvalid for removed elements.
struct CompactMap {
    std::vector<uint32_t> face;
    std::vector<uint32_t> vertex;
};

struct QuadStore {
    // Half-edges, 4 per quad.
    Column<uint32_t> he_vert;  // tail vertex of h; he_vert[4f] == kInvalid marks a dead quad
    Column<uint32_t> he_twin;  // opposite half-edge in the neighbouring quad; kInvalid on a boundary
    Column<uint8_t> he_flags;  // HalfEdgeFlag bits; empty when no edge is flagged
    // Vertices.
    Column<Vec3f> v_pos;       // position
    Column<uint32_t> v_out;    // one outgoing half-edge (the boundary one on a boundary); kInvalid if dead
    Column<uint8_t> v_flags;   // VertexFlag bits
    Column<Quadric> v_quadric; // empty until an algorithm accumulates quadrics
    // Optional attributes, per corner (one entry per half-edge, at the corner of its tail vertex).
    Column<uint32_t> he_uv;    // empty, or index into uv (kInvalid: none)
    Column<Vec2f> uv;
    Column<uint32_t> he_nrm;   // empty, or index into nrm (kInvalid: none)
    Column<Vec3f> nrm;
    Column<uint16_t> f_material;      // empty, or material index per quad
    std::vector<std::string> materials;
    std::string material_library;

    uint32_t live_faces = 0;     // quads that are not tombstones
    uint32_t live_vertices = 0;  // vertices that are not tombstones

    // Creates empty columns on the given backing (files named <dir>/<column>.col).
    Status init(const StoreBacking& backing = {});

    uint32_t num_faces() const { return uint32_t(he_vert.size() / 4); }  // tombstones included
    uint32_t num_vertices() const { return uint32_t(v_pos.size()); }     // tombstones included
    uint32_t num_halfedges() const { return uint32_t(he_vert.size()); }

    bool face_dead(uint32_t f) const { return he_vert[4 * f] == kInvalid; }
    bool vertex_dead(uint32_t v) const { return (v_flags[v] & kVDead) != 0; }
    uint32_t vert(uint32_t h) const { return he_vert[h]; }
    uint32_t twin(uint32_t h) const { return he_twin[h]; }
    uint32_t head(uint32_t h) const { return he_vert[he_next(h)]; }
    bool is_boundary_he(uint32_t h) const { return he_twin[h] == kInvalid; }
    bool is_boundary_vertex(uint32_t v) const { return (v_flags[v] & kVBoundary) != 0; }
    // Whether h stands for its feature edge where each is listed once (a soup's feature_edges, OBJ `l`
    // lines): a kHFeature half-edge on the boundary, or the smaller id of its twin pair. he_flags not empty.
    bool lists_feature_edge(uint32_t h) const {
        return (he_flags[h] & kHFeature) && (he_twin[h] == kInvalid || h < he_twin[h]);
    }

    // Next outgoing half-edge of the same vertex, counter-clockwise; kInvalid past a boundary.
    uint32_t rotate_ccw(uint32_t h) const {
        uint32_t t = he_twin[he_prev(h)];
        return t;
    }

    // Calls f(h) for every outgoing half-edge of v, counter-clockwise from v_out[v].
    template <class F>
    void for_each_outgoing(uint32_t v, F&& f) const {
        const uint32_t start = v_out[v];
        if (start == kInvalid) return;
        uint32_t h = start;
        do {
            f(h);
            h = rotate_ccw(h);
        } while (h != kInvalid && h != start);
    }

    // Number of edges at v: outgoing half-edges, plus one on a boundary.
    uint32_t valence(uint32_t v) const {
        uint32_t n = 0;
        for_each_outgoing(v, [&](uint32_t) { ++n; });
        return n + (is_boundary_vertex(v) ? 1u : 0u);
    }

    uint32_t add_vertex(Vec3f p);
    uint32_t add_quad(uint32_t a, uint32_t b, uint32_t c, uint32_t d);  // twins left kInvalid
    void kill_face(uint32_t f);    // tombstone; twins of its neighbours are not touched
    void kill_vertex(uint32_t v);  // tombstone

    // Recomputes v_out and the kVBoundary flag of every live vertex from he_vert and he_twin.
    void rebuild_vertex_links();
    // Mapped columns: reads ahead (Column::willneed) the face columns of faces [f0, f1) and the vertex
    // columns of the same share of the vertices, with a margin: faces and vertices are kept in one
    // locality order (stream_ingest's Morton order; compaction and the block passes keep it), so a sweep
    // over faces meets its vertices in about that range.
    void prefetch(uint32_t f0, uint32_t f1) const;

    // Removes tombstones, renumbers faces and vertices (order kept) and returns the maps.
    CompactMap compact();
    // The same with the maps in columns, file-backed in `dir` (scratch files, for a mapped store whose
    // 4 B per quad of map may not fit the memory budget; removed with dir) or in memory when dir is empty;
    // face_map holds the old-to-new face map after. Status io when a map file cannot be made.
    Status compact(const std::string& dir, Column<uint32_t>& face_map);

    // Gives back every column's capacity slack (build_store grows them geometrically: up to 1.5x).
    void shrink_to_fit();

    // Bytes held by all columns (mapped size, headers included).
    size_t bytes() const;
};

}  // namespace qlod
