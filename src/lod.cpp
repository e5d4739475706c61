// SPDX-License-Identifier: MIT
// build_lod_chain(): simplify() with a sink that turns each level into a soup.
#include "lod.h"

#include "build_store.h"

namespace qlod {

LodLevel snapshot_level(const QuadStore& store, const LevelInfo& info) {
    LodLevel level;
    level.info = info;
    store_to_soup(store, level.mesh);
    return level;
}

LevelInfo input_info(const QuadStore& store) {
    LevelInfo info;
    info.index = 0;
    info.target = info.quads = store.live_faces;
    info.reached = true;
    return info;
}

Status build_lod_chain(QuadStore& store, const SimplifySettings& settings, LodChain& out) {
    out = LodChain{};
    out.levels.push_back(input_level(store));
    auto sink = [&out](const QuadStore& s, const LevelInfo& info) { out.levels.push_back(snapshot_level(s, info)); };
    return simplify(store, settings, sink, out.result);
}

}  // namespace qlod
