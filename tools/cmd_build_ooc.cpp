// SPDX-License-Identifier: MIT
// The out-of-core branch of `qlod build` (see cmd_build_ooc.h).
#include "cmd_build_ooc.h"

#include <filesystem>

#include <spdlog/spdlog.h>

#include "build_store.h"
#include "scratch_dir.h"

namespace qlod::cli {

namespace {

BlockSettings block_settings(uint64_t budget, const std::string& scratch) {
    BlockSettings bs;
    bs.budget = budget;
    bs.scratch_dir = scratch;
    return bs;
}

}  // namespace

uint64_t out_of_core_minimum(const WorkingSetInput& in) {
    return block_minimum_budget(in, block_settings(0, "scratch"));
}

Status check_out_of_core_budget(uint64_t budget, const WorkingSetInput& in, const std::string& what) {
    const uint64_t need = out_of_core_minimum(in);
    if (budget >= need) return Status::ok();
    const BlockSettings bs = block_settings(budget, "scratch");
    return Status::error(ErrorKind::budget,
                         what + ": --memory " + format_size(budget) + " is below the minimum working set of " +
                             format_size(need) + " for " + std::to_string(in.quads) + " quads (blocks of at least " +
                             std::to_string(bs.min_block_quads) + " quads out of core; in core it needs " +
                             format_size(in_core_working_set(in).total()) + ")");
}

Status build_lod_chain_out_of_core(QuadStore& store, const SimplifySettings& settings, const OutOfCoreOptions& o,
                                   LodChain& out, BlockResult* blocks) {
    out = LodChain{};
    // PARENT/qlod-scratch-XXXXXX (scratch_dir.h): removed when this returns, on error, and on SIGINT/SIGTERM.
    std::string parent = o.scratch_dir;
    if (parent.empty()) {
        parent = std::filesystem::path(o.output).parent_path().string();
        if (parent.empty()) parent = ".";
    }
    ScratchDir scratch;
    if (Status s = scratch.create(parent); !s) return s;

    LodLevel input;
    input.info.index = 0;
    input.info.target = input.info.quads = store.live_faces;
    input.info.reached = true;
    store_to_soup(store, input.mesh);
    out.levels.push_back(std::move(input));

    BlockSettings bs = block_settings(o.budget, scratch.path());
    bs.check = o.check;
    auto sink = [&out](const QuadStore& s, const LevelInfo& info) {
        LodLevel level;
        level.info = info;
        store_to_soup(s, level.mesh);
        out.levels.push_back(std::move(level));
    };
    BlockResult r;
    if (Status s = block_simplify(store, settings, bs, sink, r); !s) return s;
    spdlog::info("out of core: {} block passes, {} levels from blocks, in core from {} quads", r.passes.size(),
                 r.block_levels, r.in_core_from_quads);
    out.result.levels = r.levels;
    out.result.reason = r.reason;
    out.result.input_quads = r.input_quads;
    out.result.final_quads = r.final_quads;
    out.result.peak_queue_bytes = r.peak_block_bytes;
    if (blocks) *blocks = std::move(r);
    return Status::ok();
}

}  // namespace qlod::cli
