// SPDX-License-Identifier: MIT
// build_lod_chain(): simplify() with a sink that turns each level into a soup.
#include "lod.h"

#include "build_store.h"

namespace qlod {

Status build_lod_chain(QuadStore& store, const SimplifySettings& settings, LodChain& out) {
    out = LodChain{};
    LodLevel input;
    input.info.index = 0;
    input.info.target = input.info.quads = store.live_faces;
    input.info.reached = true;
    store_to_soup(store, input.mesh);
    out.levels.push_back(std::move(input));
    auto sink = [&out](const QuadStore& s, const LevelInfo& info) {
        LodLevel level;
        level.info = info;
        store_to_soup(s, level.mesh);
        out.levels.push_back(std::move(level));
    };
    return simplify(store, settings, sink, out.result);
}

}  // namespace qlod
