// SPDX-License-Identifier: MIT
// write_store_level(): one LOD level that does not fit the memory budget, written from a (mapped) store
// straight into a scratch file as plain glTF accessor data (gltf_write.h GltfStreamedLevel), so that
// write_gltf_lods() can copy it into the output in pieces (issue 6: levels too large for the budget are
// not kept in memory); with Draco, the writer encodes it from that file in chunks (streamed_chunk_quads).
//
// Method, three passes over the store: (1) the live quads in storage order, marking the vertices they use
// and adding each quad's area vector (the cross product of its diagonals) to its four vertices' normals,
// in a file-backed column of the scratch directory; (2) the used vertices in order, renumbered densely:
// positions (with their min and max), then the normals made unit; (3) the quads as two triangles each,
// split along the shorter diagonal (with keep_quads: a fan from the first corner, started one corner later
// when that corner is the previous quad's first, as FB_ngon_encoding needs). Normals are smooth everywhere
// (no sharp feature edges or seams, unlike gltf_level_mesh.h); no UVs or materials. The data goes out
// through a 1 MiB buffer and the written pages are flushed and dropped from the page cache every 32 MiB
// (a memory cgroup reclaims clean pages only). A full disk: "DIR: no space left on device ...".
#pragma once

#include <string>

#include "gltf_write.h"
#include "scratch_dir.h"
#include "status.h"
#include "store.h"

namespace qlod {

struct StoreLevelSettings {
    bool keep_quads = false;  // FB_ngon_encoding order (see above)
};

// Writes the live quads of store into scratch.file(name) and describes them in out.
Status write_store_level(const QuadStore& store, ScratchDir& scratch, const std::string& name,
                         const StoreLevelSettings& settings, GltfStreamedLevel& out);

}  // namespace qlod
