// SPDX-License-Identifier: MIT
// simplify(): the QMS simplification loop (Daniels et al. 2008, Sec. 3.4 and Fig. 5) on a QuadStore,
// producing a chain of levels of detail from one pass.
//
// Method: poly-chord collapses while one is eligible (within the thresholds below), else the best
// quadrilateral collapse, then back to the poly-chords; after every collapse the doublets it created are
// removed (cascades included). Quad candidates live in an indexed heap keyed by the priority E
// (priority.h), one entry per quad holding the better of its two diagonals; the other diagonal is queued
// in its place when the first is refused. Only the quads around the vertices an operation touched are
// re-keyed. Poly-chords live in a lazy heap: a poly-chord is (re)traced when a quad or doublet collapse
// touches it, when the level starts, and when it reaches the top (its key is then recomputed and it goes
// back if it got worse); a cheap pre-filter walk (pairwise valences, early exit at the first vertex worse
// than polychord_max_worst or past the quad budget) runs before the exact trace, so ineligible chords on
// irregular meshes cost a few steps. The loop stops at each target quad count (a snapshot is handed to
// the level sink) or when no collapse is left (none legal, or all beyond max_error): that is a result with
// its reason, not an error.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "ops.h"
#include "priority.h"
#include "quadric.h"
#include "status.h"
#include "store.h"
#include "valence_improve.h"

namespace qlod {

// Every knob of the simplification, filled by the command line and by library users alike.
struct SimplifySettings {
    PriorityWeights weights;                 // alpha_q, alpha_d, alpha_v (sum 1) and the valence rule
    // Targets: explicit quad counts (decreasing) if given, else `levels` levels of target_ratio each.
    std::vector<uint32_t> target_quads;      // e.g. {10000, 2500}; overrides ratio and levels
    double target_ratio = 0.25;              // each level keeps this share of the previous level's target
    uint32_t levels = 4;                     // number of levels after the input
    double max_error = std::numeric_limits<double>::infinity();  // no collapse with E_q (RMS quadric
                                             // distance / bbox diagonal) above this; the chain stops there
    // Poly-chord eligibility (the thresholds of Fig. 5's transition to quad collapses).
    bool polychords = true;                  // use poly-chord collapses at all
    bool quad_collapses = true;              // use quadrilateral collapses at all
    double polychord_max_worst = 1.0;        // the worst per-vertex valence charge of the chord at most this
    double polychord_max_priority = 0.95;    // E(p) at most this
    double polychord_max_error = std::numeric_limits<double>::infinity();  // E_q(p) at most this
    bool polychord_vs_quad = false;          // a poly-chord goes first only if E(p) <= E(best quad) + margin
    double polychord_margin = 0.0;           // (with polychord_vs_quad) in units of E
    double polychord_max_share = 1.0;        // one poly-chord removes at most this share of the live quads
    // Amortisation of the poly-chord walks (issue 3: linear total cost). Every quad removed earns this many
    // walk steps (pre-filter walk or trace of a chord re-configured by a quad or doublet collapse); when
    // the credit is spent, re-configured chords wait in a bounded list until later collapses earn more,
    // and those that overflow it are seen again at the next level's full scan (O(quads) per level, so
    // O(input) over the geometric chain). Without it a chord of length L is re-walked after every quad
    // collapse that touches it: O(n sqrt n) on the irregular torus of bench_scaling. <= 0: unlimited.
    double polychord_walk_credit = 64;       // bumpy 1e5 (loaded machine): 64: 11.3 us/quad, 16: 9.3 us/quad
    uint32_t polychord_walk_reserve = 1u << 16;  // walk steps available at the start of each level
    // Error gate (not in the paper): within a level, collapses whose E_q stays below error_gate times the
    // mean edge length the level's target will have (sqrt(area / target quads), as a fraction of the bbox
    // diagonal) are taken by E alone; costlier ones wait until none below is left (in tiers a factor
    // error_tier_base apart when that is > 1, else all in one), and a poly-chord goes first (Fig. 5) only
    // when its tier is not above the best quad collapse's. With alpha_v = 0.95 the geometric terms only
    // break ties, so without the gate the order happily takes a collapse that costs ten times the shape
    // the resolution allows (measured with the default alphas: Hausdorff ratio against meshopt_simplify
    // 3.2 -> 2.0, geometric mean over blub, spot, horse, bigguyhalf at 1/4, 1/16, 1/64; mean % ideal
    // 76 -> 70: the price). error_gate <= 0: off (the paper's pure E order).
    double error_gate = 0.3;                 // share of the target level's mean edge length
    double error_tier_base = 0;              // > 1: tiers of this factor above the gate; else one tier
    // Move gate (not in the paper), the same tiering for the merge distance: the farthest a merged vertex
    // moves (max over the corners or group members of |p_i - v~|) beyond move_gate times the target
    // level's mean edge length puts a collapse past the gate as if its E_q were (the larger of the two
    // excesses picks the tier). E_q is an area-weighted mean, so it cannot see a vertex sliding in the
    // plane of a thin part (a fin, an ear): both sides give the same plane. Only vertices on a fold count
    // (move_fold): a slide on a flat or gently curved part is what collapses are for. Found on blub at 1/16
    // (issue 3): one poly-chord of 8 groups across a fin, E_q 0.0098 under the gate 0.0111, moved its
    // members by up to 0.12 of the diagonal (3.2 level edges; a member on the fold, coherence 0.52, by 0.071)
    // and the Hausdorff max went from 0.96 to 6.2 %; with the gate that chord waits. Measured with
    // qlod_bench_qms --quality --samples 200000 (12 levels: geometric-mean Hausdorff ratio against meshopt /
    // mean % ideal / worst ratio): off 2.68 / 68.5 / 13.4; gate 1.5 with fold 0.7 (the default) 2.34 / 68.9 /
    // 4.75; fold 0.5 2.71 / 68.8 / 13.4 (blub's rim vertex is between 0.5 and 0.7); every vertex (fold 1)
    // 2.10 / 66.9 / 4.75, gate 1.0 every vertex 2.31 / 62.8: deferring flat slides costs valence quality;
    // fold 0.6: as 0.7; gate 1.25: same ratios, 70.8; gate 2.0 misses blub's chord (its fold member moves
    // 1.9 edges): 2.77 / 68.7 / 13.4; fold 0.8: 2.29 / 67.3 / 6.88.
    double move_gate = 1.5;                  // share of the target level's mean edge length; <= 0: off
    double move_fold = 0.7;                  // only vertices whose normal_coherence is below this count
                                             // (0.7: two quads ~91 degrees apart); >= 1: every vertex
    // Valence cap (issue 3: worst valence at most 6): a collapse that makes a vertex of valence above this
    // (and above the valences it merges, so inputs that have such vertices are not stuck) is put off: a
    // quad collapse goes one error tier up (a last tier made horse stop with valence 12), a poly-chord is
    // not eligible. 0: no cap. 6 is the default since the crease planes (session 7): qlod_bench_qms
    // --quality --samples 200000, twelve levels, geometric-mean Hausdorff ratio against meshopt 1.82 ->
    // 1.70 (worst 2.87 both), horse 1/64 reaches 38 quads for 37 (was 51), bigguyhalf 11 for 11 (was 17),
    // spot 1/64 56 % ideal (was 46); blub 1/64 55 (57). Before the crease planes the cap cost horse's
    // 1/64 level 20 points of % ideal and bigguyhalf stopped at 26 quads instead of 18.
    uint32_t max_valence = 6;
    // Doublet loss (not in the paper; doublet_loss.h): a quad collapse that leaves a doublet deletes that
    // vertex, and no quadric sees it. The error gate sees the larger of E_q and doublet_loss times the
    // doublet vertex's distance to the quad that replaces it (diagonal units); E itself and max_error keep
    // E_q, so collapses below the gate keep their order. Found on blub 1/16 -> 1/64: a collapse with E_q
    // 0.44 of the gate deleted a doublet on the fin's rim, Hausdorff 1.0 -> 5.0 % of the diagonal.
    // Measured with qlod_bench_qms --quality --samples 200000 (12 levels: geometric-mean Hausdorff ratio
    // against meshopt / worst ratio / mean % ideal): 0 (off) 2.34 / 4.75 / 68.9; 0.8 (the default) 2.05 /
    // 3.02 / 67.5 (spot 1/16 4.75 -> 2.12, blub 1/64 4.10 -> 2.83; horse 1/64 stuck at 45 quads for 37,
    // bigguyhalf at 32 for 11); 1: 2.10 / 3.02 / 67.4, but horse 1/64 stops at 71 and spot's fourth level
    // (target 11, qlod build's default chain) makes no collapse at all from 46.
    // Adding the loss to E as well gave 1.86 / 3.02 / 68.8 but reordered rocker-arm's remesh below the
    // gate (direct: 0.90 -> 1.23 % of the diagonal); with the gate alone rocker-arm is unchanged.
    double doublet_loss = 0.8;
    // Merge deviation (not in the paper; merge_deviation.h): the error gate also sees `deviation` times the
    // local two-sided distance between the surface before and after a merge (diagonal units; a poly-chord:
    // its worst group). Like the doublet loss it only moves collapses past the gate (E and max_error keep
    // E_q). It is costly, so heap keys leave it out (they are lower bounds) and it is added when a
    // candidate comes to the top (a quad collapse that it puts past the gate goes back at its true key, or
    // at its other diagonal's; a poly-chord as any that got worse), and only where it can count: the
    // farthest member's move bounds it, a quad collapse's corners near the edges p-b, p-d it leaves and p
    // on the quad settle it (quad_merge_surely_within), and past the gate only "past or not" is decided
    // (early exits) unless error_tier_base makes tiers. Measured with qlod_bench_qms --quality --samples
    // 100000 (12 levels: geometric-mean Hausdorff ratio against meshopt / worst / levels above 3 / mean %
    // ideal): main (deviation 0, no crease planes) 2.00 / 5.05 / 4 / 68.9; deviation 0.6 (the default)
    // 1.86 / 5.36 / 3 / 68.5 (blub 1/64 3.80 -> 2.30; horse 1/64 stops at 70 for 37). With the crease
    // planes (QuadricSettings::crease_weight 1, on by default since session 7: see quadric.h) and the
    // rotations' SJ floor
    // 0.1: deviation 0 1.83 / 4.06 / 1 (blub 1/64) / 70.6 (floor 0.2); 0.5 1.88 / 4.06 / 1 / 68.7; 0.6
    // 1.80 / 2.96 / 0 / 67.6; 0.7 1.66 / 4.46 / 1 / 71.4; 0.75 1.67 / 4.46 / 1 / 71.0; 0.9 2.02 / 7.74 / 1;
    // 1.0 1.96 / 4.67 / 2. Blub 1/64 (111 quads: the error gate, 0.022 of the diagonal, is above meshopt's
    // whole error there, 0.016) swings between 2.3 and 7.7 with it: the level is decided by a few
    // collapses, and any of these settings can be on either side of 3.
    double deviation = 0.6;
    double polychord_gate_factor = 1.0;      // a poly-chord's gate is this times the quads' (its E_q is a worst case)
    // Valence improvement (Tarini et al. 2010; valence_improve.h): edge and vertex rotations that lower
    // the valence energy, over the whole mesh at the end of every level (before the sink: every level and
    // remesh() get it), and with improve_interleaved also around every collapse (the rotations' quads are
    // re-keyed and their poly-chords re-traced like a collapse's). Measured with qlod_bench_qms --quality
    // (blub, spot, horse, bigguyhalf at 1/4, 1/16, 1/64: mean % ideal / geometric mean Hausdorff ratio
    // against meshopt) and qlod_bench_remesh on rocker-arm to 5000 (direct / quarter % ideal): none
    // 65.3 / 2.66, 72.4 / 89.8; levels, SJ floor 0 70.6 / 3.05, 75.9 / 91.9; levels, floor 0.2 68.5 /
    // 2.68, 74.8 / 91.0; interleaved too 72.3 / 2.34 on the quality models, but on the remesh runs its
    // rotations leave thin quads that later collapses refuse (rocker direct 67.9 %, SJ mean 0.82 -> 0.61,
    // Hausdorff 0.76 -> 2.47 % of the diagonal; amo to 2000 stuck at 2207): off. With the crease planes
    // and the merge deviation (session 6, --samples 100000; mean % ideal / geometric-mean ratio / worst):
    // floor 0.2 66.3 / 1.89 / 2.96, 0.15 66.5 / 1.89 / 2.96, 0.1 67.5 / 1.76 / 2.96, 0.05 69.0 / 1.85 /
    // 2.96; interleaved 68.0 / 1.94 / 3.34. The floor stays 0.2: with 0.1 (and deviation 0.6, no crease
    // planes) rocker-arm's last level in tests/test_features.cpp stops at 1689 quads, above its bound 1630.
    // The pair moves of valence_improve.h (improve.pair_moves) run on the chain's last level only: on every
    // level they gained at 1/4 and 1/16 on bigguyhalf (72.5 -> 74.6, 52.8 -> 65.5 % ideal) and horse (61.8 ->
    // 63.2) but the moved pairs then blocked later collapses (bigguyhalf 1/64 stuck at 28 quads for 11,
    // horse at 44 for 37); on the last level they raise spot 1/64 from 56.2 to 60.4 % and change nothing
    // else (qlod_bench_qms --quality --samples 200000, session 8). remesh() runs them on its result.
    bool improve_levels = true;
    bool improve_interleaved = false;
    ValenceImproveSettings improve;
    // The rotations' geometric check (improve.max_deviation, rotation_deviation.h) only on levels whose mean
    // edge, sqrt(area / target quads) in the quadric frame (a share of the diagonal: level_edge), is below
    // this; on coarser levels the rotations run without it. Where quads are large against the curvature
    // nearly every rotation bends the surface by more than 0.2 of an edge, and the check only costs valence
    // quality (with it on every level, session 18: the README library example's torus at 32 quads 87.5 -> 81.2 %
    // ideal at the same Hausdorff, spot through six blocks 1/64 +4.39 -> +0.88 points against in core,
    // horse 1/64 41.0 -> 25.6 %). The shared quad models' levels are 0.018 (blub 1/4) to 0.26 (bigguyhalf
    // 1/64) of the diagonal: all without, and their levels are those of the check off; dragon_split2's
    // are 0.0006 to 0.005 and dragon_split1's 0.00125 to 0.00999: all with (their worst points, README
    // Block quality, session 19). The threshold sits in that gap, 1.3x split1's coarsest level and 0.72x
    // blub's finest, so that neither side is decided by a rounding. block_simplify.h decides each level
    // once, from the input's area and the level's target, for the level's blocks, its seam sweep and the
    // in-core phase (rotation_area), as one in-core run over the whole model does.
    // Infinity: on every level (remesh.h); 0: never.
    double rotation_check_below_edge = 0.013;
    // Feature-turn collapses (feature_turn_collapse.h, not in the paper): when no poly-chord and no quad
    // collapse is left, a curve that turns around one quad at a valence-3 vertex loses that vertex and two
    // edges (the cheapest by E_q first), and the loop goes on. QMS shortens a curve only where a
    // poly-chord crosses it; feature models stalled on it (fandisk at 138 quads for a 1/16 target of 48,
    // rocker-arm at 1634 for 942: tests/test_features.cpp). Only ever used where the pass would stop, so
    // levels that reached their targets before are unchanged. When every turn is refused (nearly always by
    // the no-inversion trial), feature_turn_relax tries them again with the operation's relaxation (its
    // free neighbours slide as far as their quadrics allow). qlod build --feature-angle 40, last level /
    // its Hausdorff % of the diagonal: off 138 / 6.42 (fandisk), 1634 / 6.18 (rocker-arm), gear 632 at
    // 1/16; turns 105 / 8.13, 1293 / 6.18, gear 621 then 529; with the relaxation 100 / 8.13, 1280 / 6.18,
    // 527. A free umbrella step instead (not kept) gave 97, 1252, 527 but leaves the surface.
    bool feature_turns = true;
    bool feature_turn_relax = true;
    // Geometry.
    Placement placement = Placement::quadric;  // where merged vertices go
    QuadricSettings quadric;                 // boundary plane weight, minimiser regularisation, fallback radius
    // The quadric frame (quadric.h) given by the caller instead of the store's bounding box: every measure
    // relative to the diagonal (E_q, the edge term, the gates) is then in that frame's units. block_simplify.h
    // gives the whole model's frame to its blocks and to the in-core phase, so that they rank collapses as
    // one in-core run over the whole model would (a block's own, smaller diagonal weighs the geometric terms
    // of E up against the valence term).
    bool given_frame = false;
    QuadricFrame frame;
    // store.v_quadric is already filled (in `frame`, with given_frame) and is used as it is instead of being
    // summed from the current surface: block_simplify.h carries the input's quadrics across its passes, so a
    // later pass still measures against the input surface, as one in-core run does. Ignored (the quadrics
    // are computed) when v_quadric does not have one entry per vertex.
    bool given_quadrics = false;
    // The surface area (in the frame's units) that the rotation rule's level edges are computed from
    // (level_edge(rotation_area, target)) instead of the store's own (0; the gates always use the store's):
    // block_simplify.h gives the input's to its in-core phase, so that each level is decided as one in-core
    // run over the whole model decides it.
    double rotation_area = 0;
    // A level also ends at the first collapse it would apply (checked legal) whose heap key (error tier
    // times 4 plus E, simplify.cpp make_key) is above this: the collapses applied up to there are exactly
    // those of the same run without the limit, so the quads a limit would remove can be read off that
    // run's keys (block_simplify.h's cost threshold: every block stops at one key of the whole pass).
    double key_limit = std::numeric_limits<double>::infinity();
    // The error and move gates are computed as if every level's target were this many quads (0: the
    // level's own target): a block that may go below its share (key_limit) keeps the gates of its share.
    uint32_t gate_quads = 0;
    // Checks (tests): validate_local() around every operation, validate() at every level.
    bool check_each_op = false;
    bool check_levels = false;
    // Called from the simplifying thread about every 4096 collapse attempts and at the end of each level
    // with the live quad count and the current level's target (a progress display; must be cheap).
    std::function<void(uint32_t live, uint32_t target)> progress;
    // Called after every applied collapse (doublets and checks done) when set: tuning and diagnosis tools
    // (bench_qms --trace). `vertex` is the merged vertex (a poly-chord: its first group's survivor).
    struct OpEvent {
        bool polychord = false;
        uint32_t vertex = 0;
        uint32_t live = 0;     // quads after the operation
        double eq = 0, move = 0, key = 0;  // E_q, farthest move of a merged vertex (diagonal units), heap key
        double gate = 0, move_limit = 0;   // the level's error and move gates (diagonal units)
        uint32_t doublets = 0;             // doublets the operation's cascade removed
    };
    std::function<void(const QuadStore&, const OpEvent&)> on_op;
};

// |sum of the normals of the quads at v (length: twice the area)| / sum of their lengths: 1 where those quads
// are coplanar and alike oriented, cos(theta / 2) for two equal quads whose normals are theta apart, 0 on a
// fold of 180 degrees (a thin sheet's rim) and near 0 at a sharp tip. 1 for a vertex without quads.
double normal_coherence(const QuadStore& s, uint32_t v);
// What the move gate (SimplifySettings::move_gate) counts of moving v to p: |v - p| (world units) when
// normal_coherence(v) < fold (or fold >= 1), else 0. A move of at most `moot` (world units) is returned as
// it is without the coherence walk: callers whose gate cannot be passed by such a move (moot at most
// the gate's limit) get the same decisions, and most candidates' moves are short (issue 3's speed: the
// walk was 15 % of simplify() on the dragon split).
double folded_move(const QuadStore& s, uint32_t v, Vec3d p, double fold, double moot = 0);

// The target quad counts for a mesh of `quads` quads: explicit counts, or quads * ratio^k for k = 1..levels
// (rounded, at least 1, strictly decreasing; duplicates dropped).
std::vector<uint32_t> level_targets(const SimplifySettings& s, uint32_t quads);

// The surface area of the store's live quads (each as half its diagonals' cross product) in `frame`'s units
// (diagonal 1), one sweep in storage order reading a mapped store ahead; and a level's mean edge length
// from it: sqrt(area / quads).
double frame_area(const QuadStore& s, const QuadricFrame& frame);
double level_edge(double area, uint32_t quads);

// `s.improve` for a level of mean edge `edge` (level_edge): its max_deviation only when edge is below
// s.rotation_check_below_edge, 0 (off) otherwise.
ValenceImproveSettings level_improve(const SimplifySettings& s, double edge);

enum class StopReason : uint8_t {
    reached,     // every target was reached
    max_error,   // the remaining collapses all exceed max_error
    stuck,       // no legal collapse is left (all refused: link condition, flips, boundary, ...)
};
const char* stop_reason_name(StopReason r);

// Counters (cumulative since the start of the pass).
struct OpCounts {
    uint64_t polychord = 0;          // poly-chord collapses applied
    uint64_t quad = 0;               // quadrilateral collapses applied
    uint64_t doublet = 0;            // doublet collapses applied
    uint64_t polychord_quads = 0;    // quads removed by poly-chord collapses
    uint64_t edge_rotations = 0;     // valence improvement (valence_improve.h)
    uint64_t vertex_rotations = 0;
    uint64_t feature_turns = 0;      // feature-turn collapses applied (feature_turn_collapse.h)
};

struct RejectCounts {
    uint64_t polychord[size_t(Reject::count)] = {};  // poly-chord checks refused, by reason
    uint64_t quad[size_t(Reject::count)] = {};       // quad checks refused, by reason
    uint64_t doublet[size_t(Reject::count)] = {};    // doublets left in place, by reason
    uint64_t feature_turn[size_t(Reject::count)] = {};  // feature-turn checks refused, by reason
    uint64_t over_max_error = 0;     // candidates left out because their E_q exceeds max_error
    uint64_t overshoot = 0;          // quad collapses deferred because their doublets would pass the target
    uint64_t polychord_ineligible = 0;  // poly-chords traced and found beyond the thresholds
    uint64_t rotation[size_t(Reject::count)] = {};  // rotations with a gain refused, by reason (valence_improve.h)
};

// One level handed to the sink.
struct LevelInfo {
    uint32_t index = 0;         // 1, 2, ... (0 is the input)
    uint32_t target = 0;        // the target quad count of this level
    uint32_t quads = 0;         // the quads it has
    bool reached = false;       // quads <= target
    StopReason reason = StopReason::reached;  // why the level ended (reached, or why not)
    double error = 0;           // largest E_q of the collapses applied so far (RMS quadric distance / diagonal)
    double seconds = 0;         // simplification time since the previous level
    double total_seconds = 0;   // since the start (quadrics and queue included)
    OpCounts ops;
    RejectCounts rejects;
};

struct SimplifyResult {
    std::vector<LevelInfo> levels;  // one per sink call
    StopReason reason = StopReason::reached;
    uint32_t input_quads = 0;
    uint32_t final_quads = 0;
    size_t peak_queue_bytes = 0;    // quad heap + flags + poly-chord heap, at its largest
    uint64_t chord_walk_steps = 0;  // quads visited by poly-chord pre-filter walks and traces (level scans included)
    uint64_t chord_walks_deferred = 0;  // re-configured chords that waited for walk credit
    uint64_t chord_walks_dropped = 0;   // ... and those left to the next level's scan (the waiting list was full)
};

// Called at each level with the store as it is (tombstones included; store_to_soup or compact a copy).
using LevelSink = std::function<void(const QuadStore& store, const LevelInfo& info)>;

// Simplifies `store` in place through every target, calling sink at each. Computes store.v_quadric.
// Status: usage for bad settings (alphas, target ratio); internal when a check of check_each_op or
// check_levels fails. Not reaching a target is not an error: see the last LevelInfo and result.reason.
Status simplify(QuadStore& store, const SimplifySettings& settings, const LevelSink& sink, SimplifyResult& result);

}  // namespace qlod
