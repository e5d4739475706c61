// SPDX-License-Identifier: MIT
// build_lod_chain(): one simplification pass (simplify.h) kept as a list of levels, each a compact quad
// soup with its LevelInfo; level 0 is the input as it entered the store (cleaned). This is the form the
// writers take (OBJ/PLY per level now, the glTF LOD writer later).
#pragma once

#include <vector>

#include "simplify.h"
#include "soup.h"
#include "status.h"
#include "store.h"

namespace qlod {

struct LodLevel {
    LevelInfo info;     // level 0: index 0, target = quads = the input's quads, error 0
    PolygonSoup mesh;   // the live quads of the level (store_to_soup: vertices renumbered, attributes kept)
};

struct LodChain {
    std::vector<LodLevel> levels;  // input first, then one per target reached (the last may fall short)
    SimplifyResult result;         // why the pass stopped, input and final quad counts
};

// A level as a level sink sees it: the store's live quads (store_to_soup) with `info`.
LodLevel snapshot_level(const QuadStore& store, const LevelInfo& info);
// Level 0 of a chain: the store as it is, index 0, target = quads = its live quads, reached.
LevelInfo input_info(const QuadStore& store);
inline LodLevel input_level(const QuadStore& store) { return snapshot_level(store, input_info(store)); }

// Snapshots the store (level 0), simplifies it in place and snapshots every level.
Status build_lod_chain(QuadStore& store, const SimplifySettings& settings, LodChain& out);

}  // namespace qlod
