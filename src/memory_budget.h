// SPDX-License-Identifier: MIT
// The memory budget (`--memory 2G`): human sizes, and the working set a build needs, so that a budget
// below it is refused up front with the minimum stated instead of failing half-way.
//
// Method: the working set is counted from the column layouts, not guessed: the store (store.h: per
// quad he_vert + he_twin + he_flags, per vertex v_pos + v_out + v_flags, per corner the UV and normal
// indices when the input has them), the quadrics (one Quadric per vertex), the queues (simplify.cpp:
// the quad TournamentQueue, 4 B of key per quad and 8 B of tree per 16 quads; a state byte per quad;
// a valence byte per vertex; the poly-chord heap, an 8-byte entry per traced chord, allowed 1 B per
// quad), the operators' scratch (ops.h OpScratch: ScratchMaps in the size of one operation, not of the
// mesh: 0 here, inside the process allowance), the level snapshots the chain keeps (lod.h: every level is a soup; with ratio r the
// levels after the input sum to at most r / (1 - r) of it) and the process itself (code and libraries
// mapped, TBB's threads and arenas, the allocator's slack, the logger: a flat kProcessBytes, measured
// below). Capacity slack of the growable columns is not counted. The budget is the whole process's, so
// that `memcap B` around `--memory B` holds: the out-of-core path (block_simplify.h) compares the same
// total with the budget before it goes in core.
// Measured (the process allowance): `memcap 64M qlod build spot.ply -o s.glb` (2,928 quads, in core) peaks
// at 5.9 MiB of cgroup memory, 13.8 MiB of RSS (shared libraries included); blub.ply (7,104 quads) through
// blocks (--memory 16.1M --block-quads 1000 --scratch DIR) at 6.2 MiB, RSS 11.8 MiB. The rest of the 16 MiB
// covers the kept level soups' slack, the cut-edge lists of the block passes and TBB's arenas.
#pragma once

#include <cstdint>
#include <string>

#include "status.h"

namespace qlod {

// Parses "123", "64K", "512M", "2G", "1.5T" (binary units, 1K = 1024; an optional "B", "iB" or "iB"
// suffix and any case): bytes, rounded down. Status usage with the text when it is not a size or is 0.
Status parse_size(const std::string& text, uint64_t& bytes);

// "1.5G", "512M", "3.0K", "900B": one decimal below 10 units, none above.
std::string format_size(uint64_t bytes);

struct WorkingSet {
    uint64_t store = 0;      // store columns
    uint64_t quadrics = 0;   // v_quadric
    uint64_t queues = 0;     // quad heap + poly-chord heap
    uint64_t scratch = 0;    // operator scratch: 0 (ScratchMaps in the size of one operation, in `process`)
    uint64_t snapshots = 0;  // the level soups the chain keeps (level 0 and the coarser ones)
    uint64_t process = 0;    // code, libraries, threads, allocator slack (kProcessBytes)
    uint64_t total() const { return store + quadrics + queues + scratch + snapshots + process; }
};

struct WorkingSetInput {
    uint64_t quads = 0, vertices = 0;
    bool uvs = false, normals = false;  // per-corner attribute columns present
    double ratio = 0.25;                // the chain's ratio from level to level (for the snapshots)
};

// What the process costs besides its data (WorkingSet::process): 16 MiB.
constexpr uint64_t kProcessBytes = uint64_t(16) << 20;

// The in-core working set of simplifying one mesh (see the method above).
WorkingSet in_core_working_set(const WorkingSetInput& in);

// ok when budget >= need.total(); else Status budget "<what>: --memory B is below the minimum working
// set of N for Q quads (store S, quadrics, queues, scratch, level snapshots, process)".
Status check_memory_budget(uint64_t budget, const WorkingSet& need, uint64_t quads, const std::string& what);

}  // namespace qlod
