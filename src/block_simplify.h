// SPDX-License-Identifier: MIT
// block_simplify(): QMS simplification (simplify.h) of a store whose in-core working set
// (memory_budget.h) does not fit a memory budget, in spatial blocks with locked borders, then in core.
//
// References: Daniels et al. 2008 (QMS, the operators and their order); out-of-core simplification by
// blocks with frozen borders and shifted seams follows Hoppe 1998 ("Smooth view-dependent level-of-detail
// control and its application to terrain rendering", block-wise simplification then re-partition) and
// Cignoni et al. 2003 ("External memory management and simplification of huge meshes", OEMM: cells
// simplified independently with their border vertices locked, then cells regrouped so the old borders
// become interiors); Isenburg and Lindstrom 2005 (streaming meshes) for the locality order.
//
// Method. While the level's in-core working set exceeds the budget, one *pass*:
//  0. (global_polychords) sorted rounds of poly-chord collapses over the whole store toward the pass
//     target (global_polychord.h: every chord walked once in storage order, the eligible ones collapsed
//     by quantised E with ties in storage order, independent collapses per round), chords up to a block
//     long: the long chords that every block cuts, and must refuse at its locked border, are collapsed
//     first as the in-core run does; the blocks then share what is left of the pass target;
//  1. the live faces in locality order (pass 1: sorted by the Morton code of their centroid on a 21-bit
//     grid per axis of the bounding box, ties by face index, unless the store comes presorted; later
//     passes: storage order, which a pass keeps in that order) are cut into contiguous blocks of `block_quads` faces, sized from the budget so
//     that `concurrency` blocks' working sets fit at once; odd passes start half a block later, so the
//     borders of one pass are block interiors in the next;
//  2. each block is copied into a sub-store in anonymous memory: its quads (twins kept inside the block),
//     its vertices (flags, positions, per-corner UVs and normals, materials), numbered in order of first
//     use so simplify()'s reordering is the identity; every vertex on an edge whose other quad is outside
//     the block (a border vertex) is marked kVLocked, and a halo is added: every outside quad around a
//     border vertex, with all its vertices locked, so that a border vertex has its whole fan (its true
//     valence for the priority, and it is not a false boundary vertex) while no halo quad can change (a
//     locked vertex whose sub-store quads still form several fans, on the halo's rim, is split into one
//     locked copy per fan). The operators refuse any collapse that moves or merges a locked vertex, so a
//     poly-chord that reaches the block border (it crosses a cut edge, whose ends are locked) is refused
//     as a whole, and every quad of a cut edge survives with that edge;
//  3. simplify() runs on the sub-store toward the block's share of the pass target (area_shares: one
//     density of quads per unit area for every block, min(block quads, rho * block area), rho such that
//     the shares add up to the pass target; else the block's share of the live quads), in the whole
//     model's quadric frame (global_frame), with the carried quadrics when carry_quadrics; the pass
//     targets go geometrically from the level's quads to the level target in `passes_per_level` steps,
//     so the last pass of a level is a shifted one;
//  4. the survivors are written in block order into the next store: locked vertices keep one id (they
//     are the same in every block that has them), the others are new; vertices are numbered in order of
//     first use over the output quads; twins inside a block are copied, twins across blocks are found by
//     sorting the cut edges (both ends locked, so their global key is stable). A pass is a pure function
//     of the store and the settings: blocks run in parallel (tbb::parallel_for over `concurrency` blocks
//     at a time, each with its own sub-store and scratch) and are appended in block order, so the result
//     is byte-identical for any thread count. Memory: `concurrency` sub-stores with their simplify()
//     working sets, plus the next store (file-backed when a scratch dir is given) and 4 B per vertex and
//     8 B per face of locality maps (file-backed too).
//  5. (improve_seams) when a pass hands a level over, one valence-improvement sweep over the whole store
//     (improve_valences_all, as simplify() ends every level): the rotations the blocks refused at their
//     locked borders.
// Once the level fits, simplify() goes on in core, in place, to the remaining targets.
//
// Levels. The chain's targets are level_targets(settings, input quads). A target reached by block passes
// (the level still does not fit after it, or fits only just now) is handed to the sink as the store after
// that pass: a compact store (no tombstones) with twins and boundary flags rebuilt, and a LevelInfo whose
// error is the largest block E_q rescaled to the whole model's bounding box, whose ops add up the blocks'
// operations and whose reason says whether the passes reached it. Every later level comes from the
// in-core simplify() exactly as build_lod_chain would get it (index continued, ops and error added to the
// block passes'). If a pass removes less than `min_pass_progress` of the live quads while the level does
// not fit, the chain stops there (reason stuck), as simplify() stops when no collapse is left.
// Quality (measured, bench/ooc_quality.sh: bench_ooc.cpp's blocks, incore and compare, 10^6 samples).
// Session 8 (newest first; the older trail follows). Stand-in: dragon_res2_s1 (607,560 quads) `blocks
// --memory 32M --block-quads 8600 --levels 2`, 3*10^5 samples, level 1/4 % ideal against in core (68.32):
// shares as before -4.91; cost threshold (cost_threshold: every block of a pass stops at one heap key,
// found exactly from trial runs; off) -5.60, so an equal key per block is not what the blocks miss: the
// key limits the trials find (0.9027 for 1/4, ties included) are about in core's costliest key (0.903)
// and the blocks still fall short of the quads: the locked borders, not the split of the target. The
// seams: one improve_valences_all sweep over the block level gains 1.75 points by itself (1,657 rotations
// on 151,868 quads): seams -3.16, seams and 3 passes per level -2.32, 4 passes -1.49 (CPU 6.8 -> 8.6 s),
// cost threshold with seams -3.69; a sweep after every pass instead of at the level only -2.69 (not kept).
// Dragon split at --memory 32M (blocks of 36,954): seams with 2 passes +0.22 / -3.90 / +6.23 / +1.71
// points, Hausdorff 1.00 / 1.38 / 1.06 / 0.75x; seams with 4 passes (the default now) +1.39 / -1.02 /
// +5.83 / +2.00 points, Hausdorff 1.00 / 1.24 / 1.29 / 0.61x (mean distance 1.00 / 1.04 / 0.89 / 0.72x),
// CPU of the blocks run 33.3 s against 27.6 s: % ideal within 2 points at every level, the worst-point
// Hausdorff of 1/16 and 1/64 not within 10 % (1/64 comes from the in-core phase, from 115,519 quads).
// After the merge of main e0cae46, pair moves (valence_improve.h) seemed to crash the blocks (a segfault in
// run_block on the stand-in at 2 passes): the fault was Column::push_back of an element of its own column
// in the fan split (fixed in column.h); pair moves stay off in blocks and the seam sweep (a block's level
// is not the chain's last: simplify.h); the dragon's levels 1 to 3 are as above, 1/256 +2.28, 0.61x (8e28609).
// At 3*10^5 samples (4 passes: Hausdorff 1.00 / 1.14 / 1.29 / 0.59x): with the cost threshold +0.46 /
// -1.11 / +6.77 / +2.14 points, 1.16 / 0.93 / 0.97 / 0.71x for 50 % more CPU; 6 passes per level +2.04 /
// -0.91 / +6.38 / +2.33, 1.00 / 1.42 / 0.80 / 0.78x: the worst points move, neither meets both everywhere.
// Before the global poly-chord rounds, blub (7,104 quads) forced into six blocks lost 16 to 24 points of
// % ideal against in core and had up to 4.95x its Hausdorff: the blocks cut every long chord and the
// levels fell back on quad collapses. With them (commit of global_polychord.h), levels 1/4, 1/16, 1/64:
// 97.52 / 90.58 / 66.37 % ideal against 97.86 / 91.03 / 55.75 in core, Hausdorff 1.42x / 0.64x / 0.92x
// of the in-core one (the 1/4 level's worst point; its mean distance is 0.81x). The dragon split (2.6M
// quads, --memory 32M, blocks of 36,954) has few eligible chords (a Catmull-Clark split of a triangle
// mesh: valences 3 and 6), the rounds remove 0.04 to 0.9 % of a pass's quads, and its 1/16 level stays
// about 4 points of % ideal and 1.3x Hausdorff short of in core (see README, Out of core).
// Why (session 7, dragon_res2_s1: 607,560 quads, blocks of 8,600, 2 levels, 300k samples; the cheap model
// of the dragon split's case). Not the quadrics: carrying the input's quadrics across the passes
// (carry_quadrics) changed 1/4 by +0.1 point and 1/16 by -1.1 points, Hausdorff 1.39x / 1.82x against
// 1.39x / 1.96x without; on blub it made 1/4 worse (1.81x against 1.42x): off, 40 B per vertex of scratch
// and smaller blocks for nothing. The borders: one block holding the whole model gives in core's quality
// (69.5 % ideal at 1/4 against 68.7), and the gap grows as blocks shrink (1/4 level: blocks of 150k 0.0
// points, 35k -2.1, 8.6k -4.7) and as a level's passes take bigger steps (8.6k: 1 pass -8.3, 2 -4.7, 4
// -3.0 points): the quads along a pass's locked borders cannot go, so each block's interior removes more
// than its share and reaches costlier collapses: the largest heap key a block applied was above the
// in-core run's largest (0.903) in 69 of 70 blocks (median 0.933). Block frames weighed E_q up against
// the valence term by the ratio of the diagonals: the whole model's frame moved 1/16 from -13.2 to -10.7
// points (2.38x to 1.96x Hausdorff); area shares then 1/16 at 3 passes from -11.2 to -8.6 (mean distance
// 1.33x to 1.16x): the shifted blocks that hold the previous pass's denser border bands thin them out.
// Dragon split at --memory 32M after the merge of main 8120ce1 (crease planes on), 10^6 samples, levels
// 1/4 .. 1/256, % ideal difference and Hausdorff ratio to in core: -0.38 / -4.87 / +5.35 / +3.48 points,
// 1.35 / 0.98 / 1.06 / 0.74x (1/16 now within 10 % of the Hausdorff, still 4.9 points short of % ideal;
// 1/4's worst point 1.35x, its mean distance 1.00x); passes_per_level 3: 1/4 +0.43 and 1.63x, 1/16 -2.98
// and 1.29x for 20 % more CPU (45.9 s against 38.4 s): not the default. Left: the pressure of the locked
// borders itself (a stopping rule by heap key instead of a quad share, or larger blocks). After main
// c329d8d (move gate shortcut) both chains moved: -0.37 / -5.24 / +6.76 / +2.49 points, 1.00 / 1.28 / 1.51
// / 0.71x (mean distance 1.00 / 1.10 / 0.93 / 0.70x): the worst-point ratios swing by 0.3 between runs of
// code that changes a few collapses; the 1/16 % ideal gap (about 5 points) does not. Session 9: the
// worst point moves as much in core when only the storage order of the input changes (1.1 to 1.5x over
// four orders), so bench/ooc_orders.sh compares medians over the file order and three shuffles; with the
// cost threshold on (made exact in a level's last pass) they are 0.94 / 1.13 / 0.93 / 0.85x, % ideal
// +0.69 / -0.35 / +5.79 / +2.39 points; off, 0.84 / 1.33 / 1.19 / 0.71x. Blocks of 74,000 quads (twice the
// budget's) gave 1/16 in core's mean distance: the block copy's bytes are the lever left.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "global_polychord.h"
#include "memory_budget.h"
#include "simplify.h"
#include "status.h"
#include "store.h"

namespace qlod {

struct BlockSettings {
    uint64_t budget = 0;              // bytes the working set may use (0: no block passes, all in core)
    uint32_t block_quads = 0;         // quads per block; 0: sized from the budget (block_quads_for_budget)
    uint32_t min_block_quads = 4096;  // below this a block has too little interior: the budget is refused
    uint32_t concurrency = 2;         // blocks simplified at once (sizes the blocks: not the thread count,
                                      // so the output does not depend on the threads)
    uint32_t passes_per_level = 4;    // block passes per level target (the last one shifted; see the trail above)
    uint32_t max_passes = 16;         // per level target, before giving up (reason stuck)
    double min_pass_progress = 0.01;  // a pass removing less than this share of the live quads is stuck
    std::string scratch_dir;          // empty: next stores and maps in anonymous memory; else file-backed here
    bool presorted = false;           // the store's quads already are in a locality order (stream_ingest's:
                                      // by smallest Morton vertex): pass 1 skips the Morton sort
    bool check = false;               // validate() the store after every pass (and the sub-stores)
    // Before every block pass, sorted rounds of poly-chord collapses over the whole store
    // (global_polychord.h): the chords the blocks cut at their locked borders.
    bool global_polychords = true;
    uint32_t global_polychord_rounds = 4;
    // GlobalPolychordSettings::error_steps. With the carried quadrics E_q spreads over the steps (dragon_split2
    // pass 1: 74 sort buckets, 8 with fresh quadrics), and each bucket is a sweep of the collapses over
    // the store: under memcap 512M (`qlod_bench_ooc blocks dragon_split2.ply O --memory 512M --levels 1`)
    // level 1 took 141.6 s and 239,397 major faults with 16 steps, 106.8 s and 200,309 with 4, and 54.5 s
    // and 11,193 without carried quadrics (whose store alone nearly fits there); 16 stays (4 is unmeasured
    // for quality).
    uint32_t global_polychord_error_steps = 16;
    // The rounds' collapses in stripes that fit half the budget above the process
    // (GlobalPolychordSettings::sweep_bytes); false: every bucket a sweep of the whole store.
    bool global_polychord_stripes = true;
    // The rounds' write-back interval (GlobalPolychordSettings::sync_units; 0: scaled from the budget).
    uint64_t global_polychord_sync_units = 0;
    // GlobalPolychordSettings::doublet_loss.
    bool global_polychord_doublet_loss = true;
    // The input's vertex quadrics (quadric.h, in the whole model's frame) are computed once and carried
    // across the passes in store.v_quadric (a scratch file with the store's other columns, 40 B per
    // vertex): blocks copy them with their vertices, merges sum them as in core, the survivors take them to
    // the next store, and the global rounds and the in-core phase go on with them. Where they are not
    // carried, a pass derives the quadrics from the current, already simplified surface, so the error of
    // the earlier passes is forgotten.
    // Where: off (every pass derives them from the current surface), always (every pass, blocks included),
    // or rounds_levels (the default until session 17): through the levels whose first passes the global rounds made alone
    // (their blocks included), and dropped for good at the first pass that runs blocks in any other level,
    // whose blocks, later rounds and in-core phase then derive theirs from the current surface. Why
    // (session 14, bench/ooc_orders.sh, 10^6 samples, README "Block quality"): on dragon_split2 at 128M
    // the rounds make the 1/4 level's first three passes alone, and with fresh quadrics they took chords
    // that cost nothing on the current surface but add up on the input's (7.84M quads by chords against
    // in core's 6.71M, which then spends 1.06M quad collapses on valence): 1/4 13.5 points of % ideal below
    // in core; carried, the rounds stop where in core does and the level's blocks make its quad collapses:
    // -0.68 points (always) / -2.53 (dropped at pass 4's blocks, whose fresh quadrics took chords again).
    // rounds_levels, file order: -0.68 / +0.51 / +6.77 / +2.57 points at 1/4 .. 1/256, q999 1.03 / 0.81 /
    // 0.92 / 0.81x, mean distance 0.97 / 0.90 / 0.85 / 0.78x. Carried in the blocks of a level that blocks
    // begin (dragon_split1 at 32M, eight orders, medians) the 1/16 level lost 4.1 points (always), as in
    // session 10 (-5.07): the locked borders push a block past collapses whose accumulated error sends it
    // to the costlier tiers, where valence does not count; with rounds_levels (there only pass 1's rounds
    // see them) +0.77 / +0.71 / +5.92 / +2.03 points, q999 1.00 / 1.05 / 0.92 / 0.66x, as off (session 12:
    // +0.76 / +0.67 / +5.89 / +2.04, 1.00 / 1.06 / 0.90 / 0.70x). Blocks are sized for the quadrics (205 B a
    // quad instead of 120) until they are dropped, then re-sized; on a store that is not presorted,
    // rounds_levels would drop them in pass 1 before any use, so they are neither computed nor sized for.
    // Session 17: off is the default since the quadrics are stored about their vertex (quadric.h). What the
    // carried quadrics bought was the float quadrics' noise (about 1e-4 of the diagonal, README Limits),
    // which priced the chords that undo a Catmull-Clark split in core and not on a pass's fresh quadrics:
    // with exact quadrics in core takes those chords too (dragon_split2's 1/4 level at 51.7 % ideal, 1/124
    // of the mean distance of the float run), and at 128M, file order, blocks against in core with
    // carry off: % ideal -0.08 / +5.63 / +2.28 / +2.09 points, mean distance 0.82 / 0.81 / 1.00 / 0.95x,
    // q999 0.13 / 0.86 / 0.95 / 0.87x (rounds_levels: -0.08 / +5.67 / +2.26 / +2.48, 0.62 / 0.82 / 1.00 /
    // 0.92x, 0.10 / 0.86 / 0.98 / 0.83x); the 41.8M split at 2G: the rounds of passes 1 to 3 in 235.7 s
    // (10, 13 and 13 sort buckets) instead of 459.0 (180, 181 and 269) with the float quadrics carried.
    enum class Carry : uint8_t { off, rounds_levels, always };
    Carry carry_quadrics = Carry::off;
    bool quadrics_may_reach_blocks() const { return carry_quadrics != Carry::off; }
    // Blocks, rounds and the in-core phase measure in the whole model's frame (implied by carried quadrics);
    // without it a block used its own bounding box.
    bool global_frame = true;
    // Each block's share of the pass target follows its surface area (else its quad count): a block
    // holding the denser band left by the previous pass's locked borders then removes that excess.
    bool area_shares = true;
    // Cost threshold: every block of a pass stops at one heap key (SimplifySettings::key_limit) instead of
    // at its share, so that cheap blocks remove more and costly ones less, as the in-core greedy order
    // does over the whole model; a block keeps at least threshold_floor of its share, and its gates stay
    // those of its share. The key is the least at which trial runs of every threshold_sample-th block (at
    // least threshold_min_sample blocks or all; every block in a level's last pass, so that the level lands
    // on its target),
    // each stopped there, remove what their shares would: those blocks are simplified twice; a sample
    // with nothing to remove leaves the pass on shares. When every block is sampled the block at the tie
    // runs, without the limit, to exactly the quads still needed (its trial's collapses up to there are
    // within the tie key), so block levels land on their targets. On by default since session 9: on
    // dragon_split1 at 32M, over the file order and three shuffled storage orders of the same input
    // (bench/ooc_orders.sh), the median worst-point Hausdorff against the median of in core's four runs
    // went from 0.84 / 1.33 / 1.19 / 0.71x to 0.94 / 1.13 / 0.93 / 0.85x at 1/4 .. 1/256 (in core's own
    // spread over the orders: 1.51 / 1.36 / 1.10 / 1.37x), for 1.6x the blocks' CPU (53 s against 32 s);
    // README "Block quality".
    bool cost_threshold = true;
    double threshold_floor = 0.5;
    uint32_t threshold_sample = 4;
    // Blocks sampled at least (all when the pass has fewer). 3 instead of 8 (bench/ooc_orders.sh,
    // BLOCK_ARGS="--threshold-min-sample 3", session 10): 1/16 and 1/64 worst points 1.14 and 1.17x in core's.
    uint32_t threshold_min_sample = 8;
    // The cost threshold runs only while blocks hold fewer quads than this (its trials simplify the sampled
    // blocks twice: dragon_split1's blocks at 128M took 33.2 s wall with it, 14.9 s without). What it
    // corrects is the pressure of the locked borders, which falls as blocks grow. Measured on dragon_split1
    // (session 12, qlod_bench_ooc compare, 10^6 samples, the 99.9th percentile "q999" against in core's):
    // at 32M (blocks of 61,166) over eight storage orders, medians, 1/16 q999 1.06x with it and 1.11x
    // without (blocks of 69,905, six orders: 1.11 and 1.09x), for 56 s of blocks' CPU against 33 s; in the
    // file order, blocks of 150,000 without it 1/16 1.03x, 1/64 1.01x, and at 128M (304,250) without it
    // 1.01x and 1.03x, with it 1.04x and 1.14x (README, Block quality, session 12).
    uint32_t threshold_below_block_quads = 100000;
    // When a block pass hands a level over, one valence-improvement sweep (valence_improve.h
    // improve_valences_all, with SimplifySettings::improve) over the whole store first: each block improved
    // its own interior, but rotations at its locked borders were refused, and the in-core run improves the
    // whole level.
    bool improve_seams = true;
    // Each block's simplify() run ends with its own valence-improvement sweep (SimplifySettings::
    // improve_levels) in every pass. Off: the blocks only collapse, and the level's rotations are the
    // hand-over sweep's alone (improve_seams), once per level over the whole store, as in core.
    bool improve_blocks = true;
    // Called from the pass loop (never from the parallel blocks) after every group of `concurrency` blocks:
    // the pass number, blocks done and blocks in the pass, and the quads of the input handled so far.
    // SimplifySettings::progress is not called inside blocks (they run in parallel); the in-core phase
    // calls it as simplify() does.
    std::function<void(uint32_t pass, uint32_t blocks_done, uint32_t blocks, uint32_t quads_done)> progress;
};

// One block pass, for the log and the bench.
struct BlockPassInfo {
    uint32_t pass = 0;         // 1, 2, ... over the whole run
    uint32_t target = 0;       // the pass target
    uint32_t blocks = 0;
    uint32_t block_quads = 0;
    uint32_t offset = 0;       // quads in the first (shifted) block
    uint32_t quads_before = 0, quads_after = 0;
    uint32_t locked_vertices = 0;  // vertices locked in at least one block (counted once per block)
    uint32_t global_chords = 0;    // poly-chords collapsed by the global pass before the blocks
    uint32_t global_chord_quads = 0;  // quads they removed
    double global_seconds = 0;
    double key_limit = 0;          // (cost_threshold) the pass's key limit (+inf: the floors bound it)
    uint32_t sampled_blocks = 0;   // (cost_threshold) blocks run twice to find it
    uint32_t seam_rotations = 0;   // (improve_seams) rotations of the sweep after a level's last pass
    double seam_seconds = 0;
    double seconds = 0;
};

struct BlockResult {
    std::vector<BlockPassInfo> passes;
    std::vector<LevelInfo> levels;  // one per sink call, block levels and in-core levels alike
    StopReason reason = StopReason::reached;
    uint32_t input_quads = 0, final_quads = 0;
    uint32_t block_levels = 0;      // levels produced by block passes (the rest: in core)
    uint32_t in_core_from_quads = 0;  // quads when the in-core phase started (0: never)
    size_t peak_block_bytes = 0;    // the largest sub-store plus its simplify() queues
};

// Bytes one block of q quads costs while simplified (sub-store, quadrics, queues, scratch, the copy maps
// and its output), with or without per-corner UVs and normals.
uint64_t block_bytes_per_quad(bool uvs, bool normals, bool carried_quadrics = false);

// What the block path needs besides its blocks for a level of `in` (the maps of a pass; 0 for the
// columns that live in scratch files when file_backed).
uint64_t block_fixed_bytes(const WorkingSetInput& in, bool file_backed);

// The share of the budget left over the fixed bytes that blocks leave to the page cache: 1 / kPageCacheShare
// (the mapped pages a block copy reads and the survivors a batch writes count against a memory cgroup like
// anonymous memory; at 128M two blocks took all of it and the 10.5M split was OOM-killed, session 12).
constexpr uint64_t kPageCacheShare = 8;

// Block size for a budget: (budget - fixed) * (1 - 1 / kPageCacheShare) over concurrency blocks (0 when
// even min_block_quads do not fit).
uint32_t block_quads_for_budget(uint64_t budget, const WorkingSetInput& in, const BlockSettings& settings);

// The least budget the block path runs in for this input: its fixed bytes plus `concurrency` blocks of
// min_block_quads (or the in-core working set when that is smaller).
uint64_t block_minimum_budget(const WorkingSetInput& in, const BlockSettings& settings);

// Simplifies `store` through every target of `settings` (see the method above), calling sink at each
// level. The store is replaced by the result of each pass (compact) and finally simplified in place.
// Status: usage for bad settings, budget when the budget is below block_minimum_budget, io when a scratch
// file cannot be made, internal when a check fails.
Status block_simplify(QuadStore& store, const SimplifySettings& settings, const BlockSettings& blocks,
                      const LevelSink& sink, BlockResult& result);

}  // namespace qlod
