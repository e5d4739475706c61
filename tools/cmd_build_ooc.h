// SPDX-License-Identifier: MIT
// The out-of-core branch of `qlod build` (issue 6): when --memory is below the in-core working set, the
// chain is built by block passes (block_simplify.h) in a scratch directory, then finished in core; a
// budget below the block path's own minimum is refused up front, stating it (issue 7).
//
// Method: the caller checks the in-core working set first (memory_budget.h); when it does not fit it calls
// check_out_of_core_budget() before building the store, then build_lod_chain_out_of_core() instead of
// build_lod_chain(). The stores of the block passes live as mapped column files in a scratch directory
// (scratch_dir.h: PARENT/qlod-scratch-XXXXXX, PARENT = --scratch DIR or the output's directory), removed
// when the function returns, on error, and on SIGINT/SIGTERM.
#pragma once

#include <cstdint>
#include <string>

#include "block_simplify.h"
#include "lod.h"
#include "memory_budget.h"
#include "status.h"
#include "store.h"

namespace qlod::cli {

struct OutOfCoreOptions {
    uint64_t budget = 0;      // --memory, bytes
    std::string output;       // the output path (the default scratch directory goes beside it)
    std::string scratch_dir;  // --scratch DIR (the parent of the scratch directory); empty: beside the output
    bool check = false;       // --check: validate() after every block pass
};

// The least --memory the build runs in: the block path's minimum (its fixed allowance plus two blocks of
// the smallest size, with the pass stores in scratch files), or the in-core working set when smaller.
uint64_t out_of_core_minimum(const WorkingSetInput& in);

// ok when budget >= out_of_core_minimum(in); else Status budget "<what>: --memory B is below the minimum
// working set of N for Q quads (blocks of at least K quads out of core; in core it needs I)".
Status check_out_of_core_budget(uint64_t budget, const WorkingSetInput& in, const std::string& what);

// build_lod_chain() within the budget: level 0 is the input (a snapshot, as build_lod_chain), the levels
// that do not fit come from block passes, the rest from simplify() in core; every LevelInfo as
// block_simplify() says. `store` ends as the last level (mapped files of the removed scratch directory).
Status build_lod_chain_out_of_core(QuadStore& store, const SimplifySettings& settings, const OutOfCoreOptions& o,
                                   LodChain& out, BlockResult* blocks = nullptr);

}  // namespace qlod::cli
