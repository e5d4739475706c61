// SPDX-License-Identifier: MIT
// global_polychord_pass(): poly-chord collapses over a whole store that is too large for the in-core
// working set (the mapped store of block_simplify.h), so that the long chords which every block cuts
// (and must refuse at its locked border) are still collapsed, as the in-core run collapses them first.
//
// References: Daniels et al. 2008 (QMS: poly-chords first while eligible, Fig. 5; E(p), Sec. 3.2);
// meshoptimizer's meshopt_simplify (Kapoulkine), whose passes collect every candidate edge collapse,
// sort them by a quantised error and collapse in that order every one that no earlier collapse of the
// pass has touched, then start a new pass: a fixed number of sequential sweeps instead of a heap with
// updates in random order; Isenburg and Lindstrom 2005 for the locality order this relies on.
//
// Why this design, out of core: a heap over the chords with re-keying after every collapse (simplify.h)
// jumps from one end of the mesh to the other at each step, and every step is a page fault once the
// store is larger than the budget. Here one *round* is
//  1. a scan of the faces in storage order (the store is in a locality order: Morton order from
//     stream_ingest, kept by the block passes), walking every chord once (two "seen" bits per quad in a
//     1-byte mark per quad) with the in-core driver's pre-filter (pairwise valence charges, stopping at the
//     first pair beyond the threshold or past the longest chord allowed), then tracing exactly those that
//     pass, and keeping the eligible ones as (quantised E, first half-edge) pairs. Without the pre-filter
//     the scan followed every chord to its end: on the dragon split (chords from a Catmull-Clark split of
//     a triangle mesh, long and nearly all ineligible) under memcap 32M that is a page fault per few
//     quads, system time 6x user time, and the first scan had not ended after 4 minutes (8 s unbounded);
//  2. a sort of those pairs: E quantised to 1/16 (the valence term, which dominates E with the default
//     alphas, takes few values anyway), then E_q quantised to 1/16 of the error gate (with alpha_q 0.05
//     E_q moves E by less than a bucket, and without this step chords of equal valence went in storage
//     order whatever their error: blub's 1/4 level through six blocks had 1.36x the in-core Hausdorff),
//     ties by the representative half-edge, i.e. by storage order, so within a bucket the collapses walk
//     the file from start to end;
//  3. the collapses in that order: each chord is traced again, skipped if any of its quads was touched
//     by an earlier collapse of this round (a "touched" bit per quad: the collapses of a round are
//     independent, as meshoptimizer's are), re-evaluated and checked (check_polychord_collapse, with its
//     trial application: the same legality as in core), applied, and its doublets removed (the cascade
//     of simplify()). Skipped chords come back in the next round's scan.
//     Each bucket is a sweep over the store. With carried float quadrics E_q spread over the error steps
//     (on dragon_split2, pass 1: 74 buckets, 8 with fresh quadrics; the 41.8M split's passes 1 to 3 at 2G
//     180, 181 and 269, and 10, 13 and 13 with the exact quadrics, not carried: session 17), and once the
//     store's pages are more than the page cache can keep (sweep_bytes), every sweep reads the store back.
//     So the collapses go in
//     chunks of whole buckets, each chunk stripe by stripe (ranges of faces in storage order of about
//     sweep_bytes of pages) and in the sorted order within a stripe: a chunk's buckets sweep a stripe
//     while it is in the page cache. Across stripes the order is the stripes': where the chords of two
//     stripes cross, the earlier stripe's candidate wins even from a later bucket. The first chunk holds
//     the buckets whose chords (their quads when scanned) add up to half the pass's budget; each next
//     chunk as many as, at the quads the last chunk removed per chord quad, half the budget left, so
//     that the budget runs out within a small chunk and the last buckets are not taken by the first
//     stripes alone (at least one bucket a chunk: the budget's end falls within a bucket in storage order,
//     as without stripes). Under memcap 512M, dragon_split2 level 1 (`qlod_bench_ooc blocks ... --memory
//     512M --levels 1`): pass 1's collapses 126,057 major faults in 74 sweeps without stripes, 72,471 in 22
//     with; level 1 144.5 s and 240,548 faults, 137.5 s and 182,750 with. At 128M (about 17 stripes), the four
//     levels of its file order: % ideal +0.00 / +0.02 / +0.17 / +1.30 points, q999 0.99 / 0.98 / 0.98 / 0.97x
//     of those without (bench/ooc_orders.sh, ORDERS=1).
// Eligibility is the in-core driver's for the first tier (simplify.h): the valence charge and priority
// thresholds, the valence cap, max_error, and E_q and the folded move within the error and move gates of
// the level's target; with no quad heap to compare against, only tier-0 chords are taken. Quadrics: with
// cfg.given_quadrics and a filled store.v_quadric (block_simplify.h BlockSettings::carry_quadrics) the
// carried ones are used and each group's sum goes to its survivor, as in core; otherwise each member's
// quadric is summed afresh from the quads around it, exactly as compute_vertex_quadrics would give on the
// current surface. cfg.given_frame sets the frame (the whole model's, from block_simplify).
// The scan runs in parallel over ranges of faces (TBB): each range walks the chords from its own faces
// with marks of its own and keeps those whose first quad in storage order it holds, so the candidates
// are the sequential scan's, in its order; the collapses are sequential.
// Memory: the marks (1 B per quad) and the candidates (12 B per eligible chord), in scratch files when
// a scratch dir is given; the operators' scratch is sized to one chord, per scan range, and each range
// keeps the geometry of up to about 1,024 faces (under 0.5 MiB) from one evaluation to the next (the
// store is read-only during a scan: the same bits as computing it afresh). The pass is a
// pure function of the store and the settings (byte-identical output for any thread count and range
// size).
#pragma once

#include <cstdint>
#include <string>

#include "simplify.h"
#include "status.h"
#include "store.h"

namespace qlod {

struct GlobalPolychordSettings {
    uint32_t target = 0;        // no collapse takes the live quads below this (the pass target)
    uint32_t level_target = 0;  // the level's target: sets the error and move gates (0: target)
    uint32_t buckets_per_unit = 16;  // E is quantised to 1 / this
    uint32_t error_steps = 16;       // and within, E_q to 1 / this of the error gate (0: E alone)
    uint32_t max_rounds = 4;    // scans (each followed by its sorted collapses) at most
    double min_round_progress = 0.002;  // no further round after one that removed less than this share
                                        // of the live quads (dragon split, 32M: 4 rounds cost 63 of 240 s
                                        // and tripled the major faults for 0.3 % of the quads)
    uint32_t max_chord_quads = 0;  // longer chords are not collapsed (0: no cap); block_simplify gives
                                   // its block size, so that one chord's pages are no more than a block's
    std::string scratch_dir;    // empty: marks and candidates in anonymous memory; else file-backed here
    uint32_t scan_range_faces = 1u << 15;  // the scan's ranges (run in parallel; any size, same result)
    // Page cache the sweeps may read ahead into (MADV_WILLNEED), shared by the threads: a scan keeps that
    // share of the store's pages read ahead of its cursor (at least 8,192 faces, into the next ranges),
    // the collapses read a 16th of it (1,024 to 262,144 faces) from each of the next 16 candidates.
    // 0: 8,192 faces ahead and 1,024 from each of the next 16 candidates. Only which pages are
    // read early depends on it, never the result. block_simplify gives a quarter of its budget above the
    // process: under memcap 128M dragon_split2's level 1 took 302k major faults instead of 570k (its
    // first pass's scans 27k instead of 110k) and 85.3 s instead of 97.6.
    uint64_t prefetch_bytes = 0;
    // Page cache the collapses may keep for their sweeps (0: the whole store). When the store's pages are
    // more than this, the collapses of a round go in chunks of whole buckets, each chunk stripe by stripe
    // (ranges of faces in storage order whose pages are about this many bytes) and, within a stripe, in the
    // sorted order; see the method above.
    uint64_t sweep_bytes = 0;
    // Stripes are never smaller (when the store is, one stripe): the chords crossing from one stripe into
    // the next meet a candidate of a later stripe before its bucket, and on small models that moved the
    // levels (spot through six blocks: 1/16 -4.3 and 1/64 -14.6 points of % ideal with stripes of a few
    // hundred faces, chords up to 164 quads).
    uint32_t min_stripe_faces = 1u << 16;
    // Units of work (quads removed, 8 a check: each writes its chord's pages) between two write-backs of the
    // mapped columns (msync: dirty mapped pages count against a memory cgroup until written back, and each
    // write-back walks the whole mapping and write-protects the pages it cleaned). 0: sweep_bytes / 128,
    // at least 65,536 (the interval of every session before 16), which keeps the ratio of dirtied bytes to
    // the sweep's room that ran under memcap 32M (a sweep of 8 MiB, 65,536 units); without sweep_bytes,
    // 65,536. The result does not depend on it.
    uint64_t sync_units = 0;
    // A chord whose collapse leaves doublets is refused when its doublet cascade loses more than the error
    // gate allows: SimplifySettings::doublet_loss times check_polychord_collapse's trial measure (the
    // farthest that a deleted doublet, or a member of a group whose survivor the cascade deleted, lay from
    // the quads left around it), against the gate times the poly-chord factor. A doublet removal deletes a
    // vertex that no quadric and no merge deviation sees; in core the same loss gates a quad collapse's
    // doublet (doublet_loss.h). The rounds have no quad heap whose order would put such a chord off.
    // Test: make_doublet_chord's ridge. On dragon_split2 in blocks at 128M (file order) it refused no
    // chord: the four levels are the same bytes with it and without (session 21).
    bool doublet_loss = true;
};

struct GlobalPolychordResult {
    uint32_t rounds = 0;
    uint64_t chords_traced = 0;  // over all rounds: exact traces (after the pre-filter walk)
    uint64_t walk_steps = 0;     // quads visited by the pre-filter walks
    uint64_t candidates = 0;     // eligible chords found by the scans
    uint64_t buckets = 0;        // distinct sort buckets among them, over all rounds
    uint64_t chunks = 0;         // chunks of buckets collapsed, over all rounds (sweeps of the store)
    uint64_t syncs = 0;          // write-backs of the mapped columns: every sync_units of work, and after each round
    uint64_t trace_steps = 0;    // quads of the exact traces (scans and collapses)
    uint32_t longest = 0;        // quads of the longest chord collapsed
    uint64_t conflicts = 0;      // candidates skipped because an earlier collapse of the round touched them
    uint64_t refused = 0;        // candidates that no longer were eligible or legal
    uint64_t doublet_loss_refused = 0;  // of which for their doublets' loss (doublet_loss)
    OpCounts ops;                // polychord, polychord_quads, doublet
    double max_eq = 0;           // largest E_q of a collapsed chord (units of the store's bbox diagonal)
    double diagonal = 0;         // that diagonal (world units)
    double seconds = 0;
    double scan_seconds = 0;     // of which the scans (the rest: sorts and collapses)
    uint64_t scan_faults = 0, collapse_faults = 0;  // major page faults of the process in each phase
};

// Collapses eligible poly-chords of `store` in rounds (see above) until the live quads reach
// settings.target, a round collapses nothing, or max_rounds are done. The store keeps its tombstones.
// Status io when a scratch file cannot be made; internal when a collapse breaks the store (never).
Status global_polychord_pass(QuadStore& store, const SimplifySettings& cfg, const GlobalPolychordSettings& settings,
                             GlobalPolychordResult& result);

}  // namespace qlod
