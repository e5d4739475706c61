// SPDX-License-Identifier: MIT
// glTF 2.0 input (.gltf with external or data: buffers, and .glb) into a PolygonSoup.
//
// What is read: every mesh primitive of every node of the default scene (scene 0 when none is
// set), with the node transforms applied (normals by the inverse transpose; winding reversed under
// a mirroring transform). Modes TRIANGLES, TRIANGLE_STRIP and TRIANGLE_FAN; points and lines are
// skipped. Attributes POSITION, NORMAL, TEXCOORD_0 and the indices, plain or Draco-compressed
// (KHR_draco_mesh_compression, decoded with Draco's own decoder). A node with MSFT_lod is read as
// itself, the finest level; its coarser levels are not in the scene and are not read.
//
// The soup: glTF splits vertices wherever an attribute changes (UV seams, sharp normals); the
// reader welds vertices with bit-identical positions (after transforming) back into one, so the
// surface stays connected, and keeps the attributes per corner: corner_nrm / corner_uv index the
// soup's normals and uvs (one entry per glTF vertex that had them). UVs follow the OBJ convention
// (v grows upwards): v_soup = 1 - v_gltf. Materials: soup.materials holds the glTF material
// names ("material_<i>" when unnamed, "default" for primitives without a material) and
// face_material the index per face; both stay empty when no primitive has a material.
//
// Quads: with FB_ngon_encoding (declared in extensionsUsed, or on the primitive) each polygon is a
// run of consecutive triangles sharing their first index, a fan (a,b,c), (a,c,d), ...; the reader
// rebuilds the polygon (a,b,c,d,...). A run whose triangles do not chain as a fan is kept as
// triangles.
//
// Errors: Status::bad_input "PATH: what: problem" naming the mesh, primitive and accessor (or the
// byte offset in a GLB header): malformed JSON, missing or short buffers, accessors or buffer views
// out of range, indices out of range, NaN or infinite positions, truncated GLB, bad Draco data.
// Status::io when the file cannot be read.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "soup.h"
#include "status.h"

namespace qlod {

struct GltfReadSettings {
    bool rebuild_ngons = true;   // rebuild polygons from FB_ngon_encoding fans where the file declares it
    bool assume_ngons = false;   // treat every triangle primitive as FB_ngon_encoding even when undeclared
    bool weld = true;            // merge vertices with bit-identical positions (see above)
    bool allow_no_faces = false; // accept a scene without triangles (else bad_input)
};

Status read_gltf(const std::string& path, PolygonSoup& out, const GltfReadSettings& settings);
Status read_gltf(const std::string& path, PolygonSoup& out);

// The material definitions of a glTF/GLB file, for writers that copy them (gltf_materials.h).
struct GltfMaterialSource {
    nlohmann::json materials, textures, samplers, images;  // the file's arrays (null when absent)
    std::vector<std::vector<uint8_t>> image_bytes;  // per image: its bytes when in a buffer view or data URI, else empty
    std::vector<std::string> extensions_used, extensions_required;
    std::string dir;  // the file's directory, "" or ending in '/', for relative image URIs
};
Status read_gltf_materials(const std::string& path, GltfMaterialSource& out);

}  // namespace qlod
