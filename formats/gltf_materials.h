// SPDX-License-Identifier: MIT
// gltf_material_definitions(): glTF materials (with their textures, samplers and images) for the
// material names a LOD chain uses, copied from the input where it had definitions.
//
// Sources: a .gltf/.glb input (materials matched by name, or "material_<i>" for unnamed ones as
// read_gltf names them; textures, samplers and images they refer to are copied and renumbered;
// image files are referred to by a path relative to the output; images stored in the input's
// buffers are carried as bytes), or an .obj whose mtllib names an .mtl (Kd, d/Tr, Ke, map_Kd,
// map_Bump/bump/norm, map_Ke become baseColorFactor, alpha, emissiveFactor and the textures). A name
// without a definition, or no source, gets a plain dielectric material (base colour 0.8 grey,
// metallic 0, roughness 0.5) so that viewers do not fall back to glTF's fully metallic default.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "status.h"

namespace qlod {

struct GltfMaterialDefs {
    nlohmann::json materials = nlohmann::json::array();  // one per requested name, in order
    nlohmann::json textures = nlohmann::json::array();
    nlohmann::json samplers = nlohmann::json::array();
    nlohmann::json images = nlohmann::json::array();     // {uri} or {mimeType, "qlod_bytes": k}
    std::vector<std::vector<uint8_t>> image_bytes;       // bytes of the images marked "qlod_bytes": k
    std::vector<std::string> extensions_used;            // extensions the copied definitions use
    std::vector<std::string> extensions_required;
};

// source: "" (none), a .gltf/.glb, an .obj (its .mtl is material_library, relative to the .obj, as
// the OBJ reader keeps it) or an .mtl. output_path: the file being written (image URIs are made
// relative to its directory). Status: io/bad_input when the source cannot be read.
Status gltf_material_definitions(const std::vector<std::string>& names, const std::string& source,
                                 const std::string& material_library, const std::string& output_path,
                                 GltfMaterialDefs& out);

}  // namespace qlod
