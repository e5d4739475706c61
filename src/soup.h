// SPDX-License-Identifier: MIT
// PolygonSoup: what every reader produces and every writer takes: faces of any size as index
// lists, with optional per-corner UV and normal indices, feature edges and materials. No
// connectivity; build_store() (build_store.h) turns a quad soup into a QuadStore. Columns, so a
// soup can be file-backed for inputs larger than RAM.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "column.h"
#include "vec.h"

namespace qlod {

struct PolygonSoup {
    Column<Vec3f> positions;       // one per vertex
    Column<uint32_t> face_start;   // num_faces() + 1 offsets into corner_vert; empty means no faces
    Column<uint32_t> corner_vert;  // vertex index of each face corner, counter-clockwise
    Column<uint32_t> corner_uv;    // empty, or one per corner: index into uvs (kInvalid: none)
    Column<uint32_t> corner_nrm;   // empty, or one per corner: index into normals (kInvalid: none)
    Column<Vec2f> uvs;
    Column<Vec3f> normals;
    Column<uint16_t> face_material;  // empty, or one per face: index into materials
    std::vector<std::string> materials;  // names (OBJ usemtl, glTF material names)
    std::string material_library;        // OBJ mtllib, kept so writers can refer to it
    std::vector<uint32_t> feature_edges;  // pairs of vertex indices (OBJ `l` lines, --features)

    size_t num_vertices() const { return positions.size(); }
    size_t num_faces() const { return face_start.empty() ? 0 : face_start.size() - 1; }
    size_t num_corners() const { return corner_vert.size(); }
    uint32_t face_size(size_t f) const { return face_start[f + 1] - face_start[f]; }
    const uint32_t* face(size_t f) const { return corner_vert.data() + face_start[f]; }

    // Appends a face; uv and nrm may be null (then kInvalid is stored when the column is in use).
    void add_face(const uint32_t* verts, uint32_t n, const uint32_t* uv = nullptr, const uint32_t* nrm = nullptr) {
        if (face_start.empty()) face_start.push_back(0);
        for (uint32_t i = 0; i < n; ++i) corner_vert.push_back(verts[i]);
        if (uv || !corner_uv.empty()) {
            while (corner_uv.size() + n < corner_vert.size()) corner_uv.push_back(kInvalid);
            for (uint32_t i = 0; i < n; ++i) corner_uv.push_back(uv ? uv[i] : kInvalid);
        }
        if (nrm || !corner_nrm.empty()) {
            while (corner_nrm.size() + n < corner_vert.size()) corner_nrm.push_back(kInvalid);
            for (uint32_t i = 0; i < n; ++i) corner_nrm.push_back(nrm ? nrm[i] : kInvalid);
        }
        face_start.push_back(uint32_t(corner_vert.size()));
    }
};

// Whether quad face f (4 corners) is split along its diagonal 1-3 rather than 0-2 (vec.h's rule: only when
// 1-3 is strictly shorter). The glTF writer (formats/gltf_level_mesh.cpp), the report's viewer
// (formats/html_report.cpp) and the Hausdorff measure with HausdorffSettings::QuadCut::shorter_diagonal
// (hausdorff.h) split a soup's quads by it.
inline bool splits_along_13(const PolygonSoup& m, size_t f) {
    const uint32_t* v = m.face(f);
    return splits_along_13(m.positions[v[0]], m.positions[v[1]], m.positions[v[2]], m.positions[v[3]]);
}

}  // namespace qlod
