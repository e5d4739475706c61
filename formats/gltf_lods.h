// SPDX-License-Identifier: MIT
// read_gltf_lods(): every level of an MSFT_lod chain in a glTF/GLB file (gltf_write.h's layout, or
// any file whose default scene has a node with MSFT_lod), finest first, each as its own soup.
//
// Method: level 0 is what read_gltf() reads (the default scene; gltf.h). The coarser levels are the
// nodes in MSFT_lod.ids of the first scene root that has the extension; each is read by handing
// read_gltf() a small temporary .gltf (in the system temp directory, removed at once) that is the
// same document with only that node in its scene. Its buffers point back at the original data: a
// GLB's BIN chunk becomes the .glb file itself with every buffer view of buffer 0 shifted by the
// chunk's offset, relative buffer URIs get the path from the temp directory to the file's directory,
// data: URIs stay. No buffer bytes are copied. A file without MSFT_lod gives one level.
//
// Per level also: the node's extras.qlod (null when absent) and the bytes of the buffer views its
// primitives use (the Draco blobs, or the plain accessors' views; each view counted once).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "gltf.h"
#include "soup.h"
#include "status.h"

namespace qlod {

struct GltfLod {
    PolygonSoup soup;       // as read_gltf() reads it: quads rebuilt where the file has FB_ngon_encoding
    int node = -1;          // the glTF node (-1: level 0 of a scene with no single root)
    uint64_t bytes = 0;     // bytes of the buffer views of the node's mesh
    nlohmann::json extras;  // node.extras.qlod, or null
};

// Errors as read_gltf (bad_input naming the file; io when it cannot be read or the temporary cannot
// be written); a bad MSFT_lod id is bad_input "PATH: nodes[i]: MSFT_lod.ids[k] ...". On error out is
// empty.
Status read_gltf_lods(const std::string& path, std::vector<GltfLod>& out, const GltfReadSettings& settings);
Status read_gltf_lods(const std::string& path, std::vector<GltfLod>& out);

}  // namespace qlod
