// SPDX-License-Identifier: MIT
// build_level_mesh(): one LOD level (a polygon soup) as glTF primitives: one per material, each with
// its own vertices (position, normal, optional UV) and triangle indices.
//
// Normals are computed per level, smooth except across feature edges (soup.feature_edges), open
// boundaries, non-manifold edges and orientation flips; a glTF vertex is one (vertex, smooth
// sector, UV) triple. Triangles: quads split along the shorter diagonal, other polygons as fans.
// With keep_quads each polygon is a fan from its first corner and consecutive polygons start at
// different glTF vertices (FB_ngon_encoding), so a reader rebuilds every polygon from the runs of
// triangles sharing their first index (gltf.h); quads may then start at another corner (a rotation
// of the same quad), which keeps the shorter diagonal where the rule allows.
#pragma once

#include <cstdint>
#include <vector>

#include "soup.h"
#include "status.h"
#include "vec.h"

namespace qlod {

struct GltfPrimitiveMesh {
    int material = -1;               // index into soup.materials; -1: no material
    std::vector<Vec3f> positions;    // per glTF vertex
    std::vector<Vec3f> normals;      // per glTF vertex, unit length
    std::vector<Vec2f> uvs;          // per glTF vertex in glTF's convention (v down); empty without UVs
    std::vector<uint32_t> indices;   // 3 per triangle
    uint32_t polygons = 0;           // soup faces in this primitive
    uint32_t quads = 0;              // of which quads
};

struct LevelMeshSettings {
    bool keep_quads = false;  // FB_ngon_encoding order (see above)
};

// Status::usage when a face refers to a vertex, UV or material the soup does not have.
Status build_level_mesh(const PolygonSoup& soup, const LevelMeshSettings& settings, std::vector<GltfPrimitiveMesh>& out);

}  // namespace qlod
