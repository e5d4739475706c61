// SPDX-License-Identifier: MIT
// The QMS state machine (Daniels et al. 2008, Fig. 5) over the operators of ops.h; see simplify.h.
//
// Per quad the driver keeps one byte of state (which diagonal is queued, whether the other one was
// already tried, which chord carries a poly-chord heap entry, and "seen" marks for the chord walks) and
// one indexed-heap entry (12 B). Poly-chords are few and long, so their heap is lazy: an entry is
// (key, representative half-edge) and it is current only while its chord carries the rep bit.
#include "simplify.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <type_traits>

#include <spdlog/spdlog.h>

#include "doublet_collapse.h"
#include "doublet_loss.h"
#include "feature_turn_collapse.h"
#include "merge_deviation.h"
#include "tournament_queue.h"
#include "polychord_collapse.h"
#include "polychord_terms.h"
#include "quad_collapse.h"
#include "validate.h"

namespace qlod {

const char* stop_reason_name(StopReason r) {
    switch (r) {
        case StopReason::reached: return "reached";
        case StopReason::max_error: return "max_error";
        case StopReason::stuck: return "stuck";
    }
    return "?";
}

double frame_area(const QuadStore& s, const QuadricFrame& frame) {
    constexpr uint32_t kReadAhead = 8192;  // faces read ahead at a time on a mapped store (QuadStore::prefetch)
    double area = 0;
    s.prefetch(0, kReadAhead);
    for (uint32_t f = 0; f < s.num_faces(); ++f) {
        if (f % kReadAhead == 0) s.prefetch(f + kReadAhead, f + 2 * kReadAhead);
        if (s.face_dead(f)) continue;
        const uint32_t* q = &s.he_vert[4 * f];
        const Vec3d d1 = to_d(s.v_pos[q[2]]) - to_d(s.v_pos[q[0]]), d2 = to_d(s.v_pos[q[3]]) - to_d(s.v_pos[q[1]]);
        area += 0.5 * norm(cross(d1, d2));
    }
    return area * frame.inv_scale * frame.inv_scale;
}

double level_edge(double area, uint32_t quads) { return std::sqrt(area / std::max(1u, quads)); }

ValenceImproveSettings level_improve(const SimplifySettings& s, double edge) {
    ValenceImproveSettings v = s.improve;
    if (!(edge < s.rotation_check_below_edge)) v.max_deviation = 0;
    return v;
}

std::vector<uint32_t> level_targets(const SimplifySettings& s, uint32_t quads) {
    std::vector<uint32_t> t;
    if (!s.target_quads.empty()) {
        t = s.target_quads;
        std::sort(t.begin(), t.end(), [](uint32_t a, uint32_t b) { return a > b; });
        t.erase(std::unique(t.begin(), t.end()), t.end());
        return t;
    }
    double x = quads;
    for (uint32_t k = 0; k < s.levels; ++k) {
        x *= s.target_ratio;
        uint32_t n = uint32_t(std::max(1.0, std::round(x)));
        if (!t.empty() && n >= t.back()) n = t.back() > 1 ? t.back() - 1 : 1;
        if (!t.empty() && n == t.back()) break;
        t.push_back(n);
    }
    return t;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// Per-quad state bits.
constexpr uint8_t kDiag = 1;        // the queued entry is for diagonal 1 (corners 1-3)
constexpr uint8_t kOtherTried = 2;  // the queued diagonal is the second choice (the first was refused)
constexpr uint8_t kRep0 = 4;        // chord 0 (kRep0 << 1: chord 1) is the representative of a heap entry
constexpr uint8_t kSeen0 = 16;      // chord 0 (kSeen0 << 1: chord 1) walked in the current round
constexpr uint8_t kDeferred = 64;   // taken out of the heap because it would overshoot the target

struct PcEntry {
    float key;
    uint32_t he;  // representative: 4 f + dir, dir 0 or 1
};
struct PcAfter {  // std heap functions build a max-heap: "after" puts the smallest key on top
    bool operator()(const PcEntry& a, const PcEntry& b) const {
        return a.key > b.key || (a.key == b.key && a.he > b.he);
    }
};

struct QuadEval {
    bool ok = false;
    bool over_error = false;
    float key = 0;
    double eq = 0;
    Vec3f target{0, 0, 0};
};

enum class OpKind { polychord, quad, feature_turn };

class Driver {
public:
    Driver(QuadStore& s, const SimplifySettings& cfg, SimplifyResult& res) : s_(s), cfg_(cfg), res_(res) {}
    Status run(const LevelSink& sink);

private:
    // Valence and boundary flag of a vertex.
    int valence(uint32_t v) const { return int(val_[v]); }
    void refresh_valence(uint32_t v) { val_[v] = uint8_t(std::min(255u, s_.valence(v))); }
    bool boundary(uint32_t v) const { return s_.is_boundary_vertex(v); }
    uint32_t live() const { return s_.live_faces; }
    uint32_t budget() const {
        const uint32_t room = live() > target_ ? live() - target_ : 0;
        const uint32_t share = uint32_t(cfg_.polychord_max_share * double(live()));
        return std::min(room, std::max(share, 1u));
    }

    // Heap keys: error tier first, then E (clamped into the tier's span).
    static constexpr float kTierSpan = 4.0f;
    // A collapse is in tier 0 while its E_q is within the error gate and its merged vertices move no
    // farther than the move gate; past either, the larger excess picks the tier.
    uint32_t tier(double eq, double move) const {
        double r = gate_ > 0 ? eq / gate_ : 0;
        if (move_limit_ > 0) r = std::max(r, move / move_limit_);
        if (!(r > 1)) return 0;
        if (!(tier_log_ > 0)) return 1;
        return 1 + std::min(60u, uint32_t(std::log(r) / tier_log_));
    }
    static constexpr uint32_t kLastTier = 62;  // above every error tier (1 + 60 at most)
    float make_key(double eq, double move, double e, bool last_resort = false) const {
        const uint32_t t = tier(eq, move);
        return float(last_resort ? std::min(kLastTier, t + 1) : t) * kTierSpan + float(std::max(-2.9, std::min(e, 0.999)));
    }
    // A merged vertex of valence nv from vertices of valences up to old_max breaks the valence cap.
    bool over_cap(int nv, int old_max) const {
        return cfg_.max_valence > 0 && nv > int(cfg_.max_valence) && nv > old_max;
    }
    static uint32_t key_tier(float key) { return uint32_t(std::max(0.0f, std::floor((key + 3.0f) / kTierSpan))); }
    uint32_t best_quad_tier();
    // What the error gate sees of a merge's deviation (merge_deviation.h): the weighted value in diagonal
    // units, compared with gate_ * scale. Without tiers above the gate only "past it or not" counts: then
    // twice the gate stands for any value past it, and the early-exit test decides which.
    double gated_deviation(const uint32_t* group, uint32_t n, Vec3d p, double scale = 1.0) const {
        const double to_world = 1.0 / (cfg_.deviation * frame_.inv_scale);
        if (tier_log_ > 0) return merge_deviation(s_, group, n, p) / to_world;
        return merge_deviation_exceeds(s_, group, n, p, gate_ * scale * to_world) ? 2 * gate_ * scale : 0.0;
    }
    // The move of vertex v to p (diagonal units) as the move gate sees it (0 when the gate is off). Moves
    // within the gate (for poly-chords: its share polychord_gate_factor, when below 1) cannot change a
    // tier, so they skip the coherence walk.
    double gated_move(uint32_t v, Vec3d p) const {
        return move_limit_ > 0 ? folded_move(s_, v, p, cfg_.move_fold, move_moot_) * frame_.inv_scale : 0.0;
    }

    // Quad candidates.
    // with_deviation: the gate also sees the merge deviation (costly: only for the candidate at the top;
    // heap keys without it are lower bounds, corrected when they come to the top).
    QuadEval eval_quad(uint32_t f, uint32_t diag, const int val[4], const bool bnd[4], bool with_deviation = false) const;
    void corner_valences(uint32_t f, int val[4], bool bnd[4]) const;
    QuadEval best_diagonal(uint32_t f, const int val[4], const bool bnd[4], uint32_t& diag) const;
    void rekey_quad(uint32_t f);
    void build_quad_heap();
    bool try_quad();
    void apply_quad(uint32_t f, uint32_t diag, const QuadEval& e);
    bool try_feature_turn();

    // Poly-chords.
    bool seen(uint32_t f, uint32_t d) const { return (fstate_[f] & (kSeen0 << d)) != 0; }
    void mark_seen(uint32_t f, uint32_t d) {
        if (seen(f, d)) return;
        fstate_[f] |= uint8_t(kSeen0 << d);
        if (!bulk_seen_) visited_.push_back(f);  // a full scan clears every face instead (no list of n)
    }
    void clear_seen() {
        for (uint32_t f : visited_) fstate_[f] &= uint8_t(~(kSeen0 | (kSeen0 << 1)));
        visited_.clear();
    }
    bool has_walk_credit() const { return !(cfg_.polychord_walk_credit > 0) || walk_credit_ > 0; }
    void spend_walk(uint64_t steps) {
        walk_steps_ += steps;
        walk_credit_ -= int64_t(steps);
    }
    bool prefilter(uint32_t h, uint32_t budget);
    bool eval_polychord(float& key, double& eq, bool with_deviation = false);
    void trace_and_push(uint32_t h);
    void process_dirty();
    void rescan_polychords();
    bool try_polychord();
    void compact_pc_heap();

    // After any collapse: doublets, quadric bookkeeping done by the caller, re-keying, dirty chords.
    Status after_op(OpKind kind);
    StopReason run_level();

    QuadStore& s_;
    const SimplifySettings& cfg_;
    SimplifyResult& res_;
    PriorityWeights w_;
    QuadricFrame frame_;
    double tier_log_ = 0;  // log(error_tier_base), 0 when tiers are off
    double gate_ = 0;      // E_q below which a collapse is in tier 0 (this level)
    double move_limit_ = 0;  // merge distance (diagonal units) below which a collapse is in tier 0 (this level)
    ValenceImproveSettings improve_;  // cfg_.improve for this level (the rotation check by its mean edge)
    double move_moot_ = 0;   // world units: moves up to this cannot pass the move gate (gated_move)
    double area_ = 0;      // surface area in the quadric frame (diagonal 1)
    uint32_t target_ = 0;
    bool allow_overshoot_ = false;
    bool over_key_limit_ = false;  // the next collapse's key is above key_limit: the level ends

    TournamentQueue qheap_;  // quad candidates: 4 B + ~2 B per quad (an indexed heap: 12 B), same order
    Column<uint8_t> fstate_;
    Column<uint8_t> val_;  // valence of every vertex (edges, capped at 255), refreshed around each operation
    std::vector<PcEntry> pheap_;
    size_t pheap_compacted_ = 0;
    std::vector<uint32_t> deferred_;

    OpScratch scratch_;
    Touched touched_, touched2_;
    PolyChord pc_;
    std::vector<Vec3f> group_pos_;
    std::vector<QuadricD> group_q_;  // a poly-chord collapse's summed group quadrics
    struct TurnCandidate {
        double eq;
        uint32_t w;
        Vec3f target;
    };
    std::vector<TurnCandidate> turns_;
    std::vector<uint32_t> quads_tmp_, dirty_, rescue_, visited_, pending_;
    bool bulk_seen_ = false;     // in a full scan: seen marks are cleared by a sweep, not through visited_
    int64_t walk_credit_ = 0;    // walk steps still allowed (polychord_walk_credit)
    uint32_t last_live_ = 0;     // live quads after the previous operation
    uint64_t walk_steps_ = 0, walks_deferred_ = 0, walks_dropped_ = 0;
    QuadCorners last_{kInvalid, kInvalid, kInvalid, kInvalid};  // corners of the last quad collapse
    uint32_t doublet_rejects_[size_t(Reject::count)] = {};
    ValenceImproveStats improve_stats_;
    std::vector<uint32_t> improve_seeds_;

    OpCounts ops_;
    RejectCounts rejects_;
    double error_ = 0;
    Status check_;
};

// ---------------------------------------------------------------- quad candidates

}  // namespace

double normal_coherence(const QuadStore& s_, uint32_t v) {
    Vec3d sum{0, 0, 0};
    double total = 0;
    s_.for_each_outgoing(v, [&](uint32_t h) {
        const uint32_t* q = &s_.he_vert[4 * he_face(h)];
        const Vec3d n = cross(to_d(s_.v_pos[q[2]]) - to_d(s_.v_pos[q[0]]), to_d(s_.v_pos[q[3]]) - to_d(s_.v_pos[q[1]]));
        sum = sum + n;
        total += norm(n);
    });
    return total > 0 ? norm(sum) / total : 1.0;
}

double folded_move(const QuadStore& s, uint32_t v, Vec3d p, double fold, double moot) {
    const double d = norm(to_d(s.v_pos[v]) - p);
    if (d <= moot) return d;
    if (fold < 1 && normal_coherence(s, v) >= fold) return 0;
    return d;
}

namespace {

void Driver::corner_valences(uint32_t f, int val[4], bool bnd[4]) const {
    for (uint32_t k = 0; k < 4; ++k) {
        const uint32_t v = s_.he_vert[4 * f + k];
        val[k] = valence(v);
        bnd[k] = boundary(v);
    }
}

QuadEval Driver::eval_quad(uint32_t f, uint32_t diag, const int val[4], const bool bnd[4], bool with_deviation) const {
    QuadEval e;
    const uint32_t ka = diag, kb = (diag + 1) & 3, kc = (diag + 2) & 3, kd = (diag + 3) & 3;
    const double ev = quad_valence_term(val[ka], val[kb], val[kc], val[kd], bnd[ka], bnd[kb], bnd[kc], bnd[kd], w_.rule);
    const uint32_t g[2] = {s_.he_vert[4 * f + ka], s_.he_vert[4 * f + kc]};
    const MergeResult m = evaluate_merge(s_, frame_, g, 2, cfg_.placement, cfg_.quadric);
    e.eq = std::sqrt(m.mean_sq);
    double gated_eq = e.eq;  // what the error gate sees: E_q, or the loss of a doublet the collapse deletes
    if (cfg_.doublet_loss > 0 && gate_ > 0) {
        const Vec3d t = to_d(m.position);
        for (uint32_t k : {kb, kd})
            if (val[k] == 3 && !bnd[k])
                gated_eq = std::max(gated_eq, cfg_.doublet_loss * doublet_loss(s_, f, k, t) * frame_.inv_scale);
    }
    if (with_deviation && cfg_.deviation > 0 && gate_ > 0 && (tier_log_ > 0 || !(gated_eq > gate_))) {
        // The deviation is at most the farther member's move: below the gate then, it changes no tier;
        // past the gate already, only tiers above it (error_tier_base) could tell a larger one.
        const Vec3d t = to_d(m.position);
        const double reach = std::max(norm(to_d(s_.v_pos[g[0]]) - t), norm(to_d(s_.v_pos[g[1]]) - t));
        if (cfg_.deviation * reach * frame_.inv_scale > gate_ &&
            (tier_log_ > 0 || !quad_merge_surely_within(s_, f, diag, t, gate_ / (cfg_.deviation * frame_.inv_scale))))
            gated_eq = std::max(gated_eq, gated_deviation(g, 2, t));
    }
    if (e.eq > cfg_.max_error) {
        e.over_error = true;
        return e;
    }
    const double ed = norm(to_d(s_.v_pos[g[0]]) - to_d(s_.v_pos[g[1]])) * frame_.inv_scale;
    // nu(v~) = nu(a) + nu(c) - 2 (edges; on a boundary the two boundary edges stay apart).
    const bool capped = over_cap(val[ka] + val[kc] - 2, std::max(val[ka], val[kc]));
    // The farther corner's move to the merged position (Sec. 3.2's merge distance, per corner).
    const Vec3d p = to_d(m.position);
    const double move = std::max(gated_move(g[0], p), gated_move(g[1], p));
    e.key = make_key(gated_eq, move, combine(w_, {e.eq, ed, ev}), capped);
    e.target = m.position;
    e.ok = true;
    return e;
}

void Driver::rekey_quad(uint32_t f) {
    if (s_.face_dead(f)) {
        qheap_.remove(f);
        return;
    }
    int val[4];
    bool bnd[4];
    corner_valences(f, val, bnd);
    fstate_[f] &= uint8_t(~(kDiag | kOtherTried | kDeferred));
    uint32_t diag;
    const QuadEval e = best_diagonal(f, val, bnd, diag);
    if (!e.ok) {
        qheap_.remove(f);
        ++rejects_.over_max_error;
        return;
    }
    fstate_[f] |= uint8_t(diag);
    qheap_.push_or_update(f, e.key);
}

// The better diagonal of f. The geometric part of E is what costs (a quadric merge), so the diagonal
// with the smaller lower bound (E with E_q = 0) is evaluated first and the other only if its bound
// could still beat it.
QuadEval Driver::best_diagonal(uint32_t f, const int val[4], const bool bnd[4], uint32_t& diag) const {
    double lb[2];
    for (uint32_t k = 0; k < 2; ++k) {
        const double ev = quad_valence_term(val[k], val[k + 1], val[(k + 2) & 3], val[(k + 3) & 3], bnd[k], bnd[k + 1],
                                            bnd[(k + 2) & 3], bnd[(k + 3) & 3], w_.rule);
        const double ed =
            norm(to_d(s_.v_pos[s_.he_vert[4 * f + k]]) - to_d(s_.v_pos[s_.he_vert[4 * f + k + 2]])) * frame_.inv_scale;
        lb[k] = combine(w_, {0, ed, ev});
    }
    const uint32_t first = lb[1] < lb[0] ? 1 : 0, second = first ^ 1;
    const QuadEval a = eval_quad(f, first, val, bnd);
    if (a.ok && a.key <= make_key(0, 0, lb[second])) {
        diag = first;
        return a;
    }
    const QuadEval b = eval_quad(f, second, val, bnd);
    const bool use_b = !a.ok || (b.ok && (b.key < a.key || (b.key == a.key && second < first)));
    diag = use_b ? second : first;
    return use_b ? b : a;
}

bool Driver::try_quad() {
    for (;;) {
        while (!qheap_.empty()) {
            scratch_.recycle();  // between candidates: no mark is in use
            const uint32_t f = qheap_.top().id;
            if (s_.face_dead(f)) {
                qheap_.pop();
                continue;
            }
            const uint32_t diag = fstate_[f] & kDiag;
            int val[4];
            bool bnd[4];
            corner_valences(f, val, bnd);
            const QuadEval e = eval_quad(f, diag, val, bnd, /*with_deviation=*/true);
            if (!e.ok) {  // keyed before, so only beyond max_error: leave it out
                qheap_.pop();
                ++rejects_.over_max_error;
                continue;
            }
            if (e.key > qheap_.top().key) {  // the merge deviation put it past the gate: back at its true key,
                float key = e.key;             // or at the other diagonal's if that is now the better one
                if (!(fstate_[f] & kOtherTried)) {
                    const QuadEval o = eval_quad(f, diag ^ 1, val, bnd, /*with_deviation=*/true);
                    if (o.ok && o.key < key) {
                        fstate_[f] = uint8_t((fstate_[f] & ~kDiag) | (diag ^ 1));
                        key = o.key;
                    }
                }
                qheap_.push_or_update(f, key);
                continue;
            }
            // Doublets the collapse will create at b and d (interior valence 3 -> 2).
            if (!allow_overshoot_) {
                const uint32_t kb = (diag + 1) & 3, kd = (diag + 3) & 3;
                const uint32_t removes = 1 + uint32_t(!bnd[kb] && val[kb] == 3) + uint32_t(!bnd[kd] && val[kd] == 3);
                if (live() - target_ < removes) {
                    qheap_.pop();
                    fstate_[f] |= kDeferred;
                    deferred_.push_back(f);
                    ++rejects_.overshoot;
                    continue;
                }
            }
            const Reject r = check_quad_collapse(s_, f, diag, e.target, scratch_);
            if (r != Reject::none) {
                ++rejects_.quad[size_t(r)];
                qheap_.pop();
                if (!(fstate_[f] & kOtherTried)) {
                    const QuadEval o = eval_quad(f, diag ^ 1, val, bnd);
                    if (o.ok) {
                        fstate_[f] = uint8_t((fstate_[f] & ~kDiag) | (diag ^ 1) | kOtherTried);
                        qheap_.push_or_update(f, o.key);
                    }
                }
                continue;
            }
            if (e.key > cfg_.key_limit) {  // legal, but past the limit: the level ends here (left queued)
                over_key_limit_ = true;
                return false;
            }
            qheap_.pop();
            apply_quad(f, diag, e);
            return true;
        }
        if (deferred_.empty()) return false;
        // Every remaining candidate passes the target: take the best of them after all.
        allow_overshoot_ = true;
        for (uint32_t f : deferred_) rekey_quad(f);
        deferred_.clear();
    }
}

void Driver::apply_quad(uint32_t f, uint32_t diag, const QuadEval& e) {
    const QuadCorners q = quad_collapse_corners(s_, f, diag);
    last_ = q;
    const double moved = cfg_.on_op ? std::max(norm(to_d(s_.v_pos[q.a]) - to_d(e.target)),
                                               norm(to_d(s_.v_pos[q.c]) - to_d(e.target))) * frame_.inv_scale : 0.0;
    QuadricD sum = vertex_quadric(s_, frame_, q.a);
    add(sum, vertex_quadric(s_, frame_, q.c));
    touched_.clear();
    apply_quad_collapse(s_, f, diag, e.target, touched_, scratch_);
    set_vertex_quadric(s_, frame_, q.a, sum);
    const uint64_t doublets0 = ops_.doublet;
    ++ops_.quad;
    error_ = std::max(error_, e.eq);
    check_ = after_op(OpKind::quad);
    if (cfg_.on_op)
        cfg_.on_op(s_, {false, q.a, live(), e.eq, moved, e.key, gate_, move_limit_, uint32_t(ops_.doublet - doublets0)});
}

// Feature-turn collapses (feature_turn_collapse.h), only when nothing else is left: every vertex where a
// curve turns around one quad, with the merged vertex at the corner, or at u, w or x (three candidates:
// at w the quads on the far side often get a reflex corner, at u or x the curve cuts the turn), costed by
// the summed quadric of u, w and x; tried in order of E_q (ties by vertex, then by insertion: the sort is
// stable), the first legal one applied. O(vertices)
// per call: it runs where the pass would otherwise stop, a few hundred times per model at most.
bool Driver::try_feature_turn() {
    if (s_.he_flags.empty()) return false;
    turns_.clear();
    const uint32_t nv = s_.num_vertices();
    for (uint32_t v = 0; v < nv; ++v) {
        if ((s_.v_flags[v] & (kVDead | kVFeature | kVCorner)) != kVFeature || val_[v] != 3) continue;
        const FeatureTurn t = find_feature_turn(s_, v);
        if (t.b_quad == kInvalid) continue;
        QuadricD q;
        for (uint32_t m : {t.u, t.w, t.x}) add(q, vertex_quadric(s_, frame_, m));
        const double wq = std::max(weight(q), 1e-300);
        const bool corner_u = (s_.v_flags[t.u] & kVCorner) != 0, corner_x = (s_.v_flags[t.x] & kVCorner) != 0;
        for (uint32_t m : {t.u, t.w, t.x}) {
            if ((corner_u && m != t.u) || (corner_x && m != t.x)) continue;
            const double eq = std::sqrt(std::max(0.0, evaluate(q, frame_.to_local(s_.v_pos[m]))) / wq);
            if (eq > cfg_.max_error) {
                ++rejects_.over_max_error;
                continue;
            }
            turns_.push_back({eq, v, s_.v_pos[m]});
        }
    }
    std::stable_sort(turns_.begin(), turns_.end(),
                     [](const TurnCandidate& a, const TurnCandidate& b) { return a.eq < b.eq || (a.eq == b.eq && a.w < b.w); });
    const TurnRelax relax_with{&frame_, &cfg_.quadric};
    for (const TurnRelax* relax : {static_cast<const TurnRelax*>(nullptr), &relax_with})
    for (const TurnCandidate& c : turns_) {
        if (relax && !cfg_.feature_turn_relax) break;
        scratch_.recycle();
        const Reject r = check_feature_turn(s_, c.w, c.target, scratch_, relax);
        if (r != Reject::none) {
            ++rejects_.feature_turn[size_t(r)];
            continue;
        }
        const FeatureTurn t = find_feature_turn(s_, c.w);
        const QuadCorners qc = quad_collapse_corners(s_, t.b_quad, t.diag);  // a survives, c and w go
        QuadricD sum = vertex_quadric(s_, frame_, qc.a);
        add(sum, vertex_quadric(s_, frame_, qc.c));
        add(sum, vertex_quadric(s_, frame_, c.w));
        touched_.clear();
        const uint32_t m = apply_feature_turn(s_, c.w, c.target, touched_, scratch_, relax);
        set_vertex_quadric(s_, frame_, m, sum);
        ++ops_.feature_turns;
        error_ = std::max(error_, c.eq);
        check_ = after_op(OpKind::feature_turn);
        return true;
    }
    return false;
}

// Keys every live quad afresh (the gate changes per level) and heapifies in O(n).
void Driver::build_quad_heap() {
    const uint32_t nf = s_.num_faces();
    qheap_.reset(nf);
    deferred_.clear();
    for (uint32_t f = 0; f < nf; ++f) {
        fstate_[f] &= uint8_t(~(kDiag | kOtherTried | kDeferred));
        if (s_.face_dead(f)) continue;
        int val[4];
        bool bnd[4];
        corner_valences(f, val, bnd);
        uint32_t diag;
        const QuadEval e = best_diagonal(f, val, bnd, diag);
        if (!e.ok) {
            ++rejects_.over_max_error;
            continue;
        }
        fstate_[f] |= uint8_t(diag);
        qheap_.append_unordered(f, e.key);
    }
    qheap_.build();
}

// ---------------------------------------------------------------- poly-chords

// Walks the chord through h with the simple pair model (each crossed edge merges its two endpoints),
// marking the chords it passes as seen. False at the first pair whose charge exceeds the threshold,
// past the budget, or when the chord was already walked in this round.
bool Driver::prefilter(uint32_t h, uint32_t budget) {
    uint32_t visits = 0;
    const double max_worst = cfg_.polychord_max_worst;
    auto edge_ok = [&](uint32_t e, int quads_on_edge) {
        const uint32_t a = s_.he_vert[e], b = s_.head(e);
        const int na = valence(a), nb = valence(b);
        const bool ba = boundary(a), bb = boundary(b);
        const int dv = valence_deviation(na + nb - 2 - quads_on_edge, ba || bb);
        const double ca = valence_charge(valence_deviation(na, ba), dv, w_.rule);
        const double cb = valence_charge(valence_deviation(nb, bb), dv, w_.rule);
        return std::max(ca, cb) <= max_worst;
    };
    // Returns 0: closed or done, 1: reached a boundary, -1: refuse.
    auto walk = [&](uint32_t e) -> int {
        for (;;) {
            const uint32_t f = he_face(e), d = e & 1;
            if (seen(f, d)) return (f == he_face(h) && d == (h & 1)) ? 0 : -1;
            mark_seen(f, d);
            if (++visits > budget) return -1;
            const uint32_t o = he_opp(e), t = s_.he_twin[o];
            if (!edge_ok(o, t == kInvalid ? 1 : 2)) return -1;
            if (t == kInvalid) return 1;
            e = t;
        }
    };
    if (!edge_ok(h, s_.he_twin[h] == kInvalid ? 1 : 2)) return false;
    int r = walk(h);
    if (r == 1 && s_.he_twin[h] != kInvalid) r = walk(s_.he_twin[h]);
    spend_walk(visits);
    return r >= 0;
}

// Exact terms of the freshly traced pc_; fills group_pos_. False when beyond the thresholds.
bool Driver::eval_polychord(float& key, double& eq, bool with_deviation) {
    const uint32_t ng = pc_.num_groups();
    PolychordTerms t;
    if (!polychord_terms(
            pc_, w_.rule, cfg_.max_valence, cfg_.polychord_max_worst, [&](uint32_t v) { return valence(v); },
            [&](uint32_t v) { return boundary(v); }, t))
        return false;
    const double ev = t.ev, ed = t.ed * frame_.inv_scale;
    const double lower = combine(w_, {0, ed, ev});
    if (lower > cfg_.polychord_max_priority) return false;
    group_pos_.resize(ng);
    eq = 0;
    double move = 0;  // the farthest any group member moves to its group's merged position
    double dev = 0;   // the largest merge deviation (merge_deviation.h), weighted, diagonal units
    for (uint32_t g = 0; g < ng; ++g) {
        const MergeResult m = evaluate_merge(s_, frame_, pc_.group(g), pc_.group_size(g), cfg_.placement, cfg_.quadric);
        group_pos_[g] = m.position;
        eq = std::max(eq, std::sqrt(m.mean_sq));
        const Vec3d p = to_d(m.position);
        for (uint32_t i = 0; i < pc_.group_size(g); ++i) move = std::max(move, gated_move(pc_.group(g)[i], p));
        if (with_deviation && cfg_.deviation > 0 && gate_ > 0 &&
            (tier_log_ > 0 || !(dev > gate_ * cfg_.polychord_gate_factor))) {
            double reach = 0;
            for (uint32_t i = 0; i < pc_.group_size(g); ++i)
                reach = std::max(reach, norm(to_d(s_.v_pos[pc_.group(g)[i]]) - p));
            if (cfg_.deviation * reach * frame_.inv_scale > gate_ * cfg_.polychord_gate_factor)
                dev = std::max(dev, gated_deviation(pc_.group(g), pc_.group_size(g), p, cfg_.polychord_gate_factor));
        }
    }
    if (eq > cfg_.max_error) {
        ++rejects_.over_max_error;
        return false;
    }
    if (eq > cfg_.polychord_max_error) return false;
    const double e = combine(w_, {eq, ed, ev});
    if (e > cfg_.polychord_max_priority) return false;
    key = make_key(std::max(eq, dev) / cfg_.polychord_gate_factor, move / cfg_.polychord_gate_factor, e);
    return true;
}

void Driver::trace_and_push(uint32_t h) {
    scratch_.recycle();
    const uint32_t b = budget();
    const bool traced = trace_polychord(s_, h, pc_, scratch_, b);
    spend_walk(pc_.quads.size());
    if (!traced) return;
    // Any older entry of this chord goes stale; mark the whole chord as walked.
    for (size_t i = 0; i < pc_.quads.size(); ++i) {
        const uint32_t f = pc_.quads[i], d = pc_.edges[i] & 1;
        fstate_[f] &= uint8_t(~(kRep0 << d));
        mark_seen(f, d);
    }
    if (pc_.num_distinct_quads() > b) return;
    float key;
    double eq;
    if (!eval_polychord(key, eq)) {
        ++rejects_.polychord_ineligible;
        return;
    }
    fstate_[he_face(h)] |= uint8_t(kRep0 << (h & 1));
    pheap_.push_back({key, h});
    std::push_heap(pheap_.begin(), pheap_.end(), PcAfter{});
}

void Driver::process_dirty() {
    // Credit earned by the quads the last operation removed; walks beyond it wait (see polychord_walk_credit).
    constexpr size_t kPendingCap = 1u << 14;
    walk_credit_ += int64_t(cfg_.polychord_walk_credit * double(last_live_ - live()));
    last_live_ = live();
    const uint32_t b = budget();
    auto visit = [&](uint32_t h) {
        const uint32_t f = he_face(h), d = h & 1;
        if (s_.face_dead(f) || seen(f, d)) return;
        if (prefilter(h, b)) trace_and_push(h);
    };
    for (uint32_t h : dirty_) {
        if (has_walk_credit()) {
            visit(h);
        } else if (pending_.size() < kPendingCap) {
            pending_.push_back(h);
            ++walks_deferred_;
        } else {
            ++walks_dropped_;
        }
    }
    while (!pending_.empty() && has_walk_credit()) {  // the most recent first
        const uint32_t h = pending_.back();
        pending_.pop_back();
        visit(h);
    }
    dirty_.clear();
    clear_seen();
    if (pheap_.size() > 2 * pheap_compacted_ + 4096) compact_pc_heap();
}

void Driver::rescan_polychords() {
    pheap_.clear();
    pending_.clear();  // the scan sees every chord
    const uint32_t nf = s_.num_faces();
    for (uint32_t f = 0; f < nf; ++f) fstate_[f] &= uint8_t(~(kRep0 | (kRep0 << 1)));
    const uint32_t b = budget();
    bulk_seen_ = true;
    for (uint32_t f = 0; f < nf; ++f) {
        if (s_.face_dead(f)) continue;
        for (uint32_t d = 0; d < 2; ++d) {
            if (seen(f, d)) continue;
            if (prefilter(4 * f + d, b)) trace_and_push(4 * f + d);
        }
    }
    bulk_seen_ = false;
    for (uint32_t f = 0; f < nf; ++f) fstate_[f] &= uint8_t(~(kSeen0 | (kSeen0 << 1)));
    walk_credit_ = int64_t(cfg_.polychord_walk_reserve);
    last_live_ = live();
    pheap_compacted_ = pheap_.size();
}

void Driver::compact_pc_heap() {
    size_t n = 0;
    for (const PcEntry& e : pheap_) {
        const uint32_t f = he_face(e.he);
        if (!s_.face_dead(f) && (fstate_[f] & (kRep0 << (e.he & 1)))) pheap_[n++] = e;
    }
    pheap_.resize(n);
    std::sort(pheap_.begin(), pheap_.end(), [](const PcEntry& a, const PcEntry& b) {
        return a.he < b.he || (a.he == b.he && a.key < b.key);
    });
    pheap_.erase(std::unique(pheap_.begin(), pheap_.end(), [](const PcEntry& a, const PcEntry& b) { return a.he == b.he; }),
                 pheap_.end());
    std::make_heap(pheap_.begin(), pheap_.end(), PcAfter{});
    pheap_compacted_ = pheap_.size();
}

uint32_t Driver::best_quad_tier() {
    while (!qheap_.empty() && s_.face_dead(qheap_.top().id)) qheap_.pop();
    return qheap_.empty() || !cfg_.quad_collapses ? ~0u : key_tier(qheap_.top().key);
}

bool Driver::try_polychord() {
    const uint32_t max_tier = best_quad_tier();
    // With polychord_vs_quad a poly-chord must also not cost more than the best quad collapse (+ margin).
    const float quad_key = qheap_.empty() || !cfg_.quad_collapses ? HUGE_VALF : qheap_.top().key;
    const float max_key = cfg_.polychord_vs_quad ? quad_key + float(cfg_.polychord_margin) : HUGE_VALF;
    while (!pheap_.empty()) {
        scratch_.recycle();  // between candidates: no mark is in use
        if (key_tier(pheap_.front().key) > max_tier || pheap_.front().key > max_key) return false;
        std::pop_heap(pheap_.begin(), pheap_.end(), PcAfter{});
        const PcEntry top = pheap_.back();
        pheap_.pop_back();
        const uint32_t f = he_face(top.he), d = top.he & 1;
        if (s_.face_dead(f) || !(fstate_[f] & (kRep0 << d))) continue;  // stale
        const uint32_t b = budget();
        const bool traced = trace_polychord(s_, top.he, pc_, scratch_, b);
        spend_walk(pc_.quads.size());
        if (!traced || pc_.num_distinct_quads() > b) {
            fstate_[f] &= uint8_t(~(kRep0 << d));
            ++rejects_.polychord[size_t(Reject::too_long)];
            continue;
        }
        float key;
        double eq;
        if (!eval_polychord(key, eq, /*with_deviation=*/true)) {
            fstate_[f] &= uint8_t(~(kRep0 << d));
            ++rejects_.polychord_ineligible;
            continue;
        }
        const bool behind = key_tier(key) > max_tier || key > max_key;
        if (behind || (!pheap_.empty() && key > pheap_.front().key)) {  // got worse since it was queued
            pheap_.push_back({key, top.he});
            std::push_heap(pheap_.begin(), pheap_.end(), PcAfter{});
            if (behind) return false;
            continue;
        }
        const Reject r = check_polychord_collapse(s_, pc_, scratch_, group_pos_.data());
        if (r != Reject::none) {
            fstate_[f] &= uint8_t(~(kRep0 << d));
            ++rejects_.polychord[size_t(r)];
            continue;
        }
        if (key > cfg_.key_limit) {  // legal, but past the limit: the level ends here (back in the heap)
            pheap_.push_back({key, top.he});
            std::push_heap(pheap_.begin(), pheap_.end(), PcAfter{});
            over_key_limit_ = true;
            return false;
        }
        // Crossing poly-chords whose representative dies with this chord: re-trace them from a neighbour.
        rescue_.clear();
        for (size_t i = 0; i < pc_.quads.size(); ++i) {
            const uint32_t q = pc_.quads[i], cross = (pc_.edges[i] & 1) ^ 1;
            if (!(fstate_[q] & (kRep0 << cross))) continue;
            for (uint32_t side : {4 * q + cross, 4 * q + cross + 2}) {
                const uint32_t t = s_.he_twin[side];
                if (t != kInvalid) rescue_.push_back((t & ~3u) | (t & 1));
            }
        }
        // Merged quadrics go to each group's survivor (its first vertex): summed about the members'
        // positions before, written about the survivor's after (feature rules may move it off group_pos_).
        sum_group_quadrics(s_, frame_, pc_, group_q_);
        const uint32_t before = live();
        touched_.clear();
        apply_polychord_collapse(s_, pc_, group_pos_.data(), touched_, scratch_);
        for (uint32_t g = 0; g < pc_.num_groups(); ++g) set_vertex_quadric(s_, frame_, pc_.group(g)[0], group_q_[g]);
        ++ops_.polychord;
        ops_.polychord_quads += before - live();
        error_ = std::max(error_, eq);
        const uint32_t survivor = pc_.group(0)[0];  // pc_ is re-used by after_op's traces
        const uint64_t doublets0 = ops_.doublet;
        check_ = after_op(OpKind::polychord);
        if (cfg_.on_op)
            cfg_.on_op(s_, {true, survivor, live(), eq, 0, key, gate_, move_limit_, uint32_t(ops_.doublet - doublets0)});
        return true;
    }
    return false;
}

// ---------------------------------------------------------------- after every collapse

Status Driver::after_op(OpKind kind) {
    // Doublets, cascades included (Sec. 3.4: after every collapse).
    scratch_.recycle();
    touched2_.clear();
    ops_.doublet += collapse_doublets(s_, touched_.vertices.data(), uint32_t(touched_.vertices.size()), touched2_,
                                      scratch_, doublet_rejects_);
    if (cfg_.improve_interleaved) {  // rotations around the collapse; touched2_ gets what they change
        improve_seeds_.assign(touched_.vertices.begin(), touched_.vertices.end());
        improve_seeds_.insert(improve_seeds_.end(), touched2_.vertices.begin(), touched2_.vertices.end());
        improve_valences(s_, improve_seeds_.data(), uint32_t(improve_seeds_.size()), improve_, scratch_, touched2_,
                         &improve_stats_);
        ops_.edge_rotations = improve_stats_.edge_rotations;
        ops_.vertex_rotations = improve_stats_.vertex_rotations;
    }
    for (uint32_t v : touched_.vertices)
        if (!s_.vertex_dead(v)) refresh_valence(v);
    for (uint32_t v : touched2_.vertices)
        if (!s_.vertex_dead(v)) refresh_valence(v);
    // Quads whose key may have changed: every quad around a touched vertex.
    quads_tmp_.clear();
    auto around = [&](const std::vector<uint32_t>& verts) {
        for (uint32_t v : verts) {
            if (s_.vertex_dead(v)) continue;
            s_.for_each_outgoing(v, [&](uint32_t h) { quads_tmp_.push_back(he_face(h)); });
        }
    };
    around(touched_.vertices);
    around(touched2_.vertices);
    for (uint32_t f : touched_.quads) quads_tmp_.push_back(f);
    for (uint32_t f : touched2_.quads) quads_tmp_.push_back(f);
    std::sort(quads_tmp_.begin(), quads_tmp_.end());
    quads_tmp_.erase(std::unique(quads_tmp_.begin(), quads_tmp_.end()), quads_tmp_.end());
    if (cfg_.quad_collapses)
        for (uint32_t f : quads_tmp_) rekey_quad(f);

    // Poly-chords the operation re-wired or re-valenced. After a poly-chord collapse only those changed by
    // its doublets and the crossing chords that lost their representative (the rest stay lazy).
    if (cfg_.polychords) {
        dirty_.clear();
        // The "newly configured" poly-chords (Sec. 3.4): a quad collapse splices the two chords that crossed
        // ab/cb and ad/cd into the chords across the merged edges v~-b and v~-d; a doublet collapse re-wires
        // both chords of the quad it leaves. Chords whose valences changed keep their (stale) heap entries,
        // which are re-evaluated when they come to the top.
        if (kind == OpKind::feature_turn)  // its quad and doublet collapses re-wired the chords around it
            for (uint32_t f : touched_.quads)
                if (!s_.face_dead(f)) {
                    dirty_.push_back(4 * f);
                    dirty_.push_back(4 * f + 1);
                }
        if (kind == OpKind::quad && !s_.vertex_dead(last_.a)) {
            s_.for_each_outgoing(last_.a, [&](uint32_t h) {
                const uint32_t w = s_.head(h);
                if (w == last_.b || w == last_.d) dirty_.push_back((h & ~3u) | (h & 1));
            });
        }
        for (uint32_t f : touched2_.quads)
            if (!s_.face_dead(f)) {
                dirty_.push_back(4 * f);
                dirty_.push_back(4 * f + 1);
            }
        dirty_.insert(dirty_.end(), rescue_.begin(), rescue_.end());
        rescue_.clear();
        process_dirty();
    }

    if (cfg_.check_each_op) {
        quads_tmp_.clear();
        for (uint32_t v : touched_.vertices) quads_tmp_.push_back(v);
        for (uint32_t v : touched2_.vertices) quads_tmp_.push_back(v);
        Status st = validate_local(s_, quads_tmp_.data(), uint32_t(quads_tmp_.size()));
        if (!st) return Status::error(ErrorKind::internal, "after a collapse: " + st.message());
        // The valence cache around the operation (neighbours included) matches the store.
        for (uint32_t v : quads_tmp_) {
            if (s_.vertex_dead(v)) continue;
            bool ok = valence(v) == int(s_.valence(v));
            s_.for_each_outgoing(v, [&](uint32_t h) {
                const uint32_t w = s_.head(h);
                ok = ok && valence(w) == int(s_.valence(w));
            });
            if (!ok) return Status::error(ErrorKind::internal, "valence cache stale near vertex " + std::to_string(v));
        }
    }
    return Status::ok();
}

StopReason Driver::run_level() {
    allow_overshoot_ = false;
    over_key_limit_ = false;
    StopReason why = StopReason::reached;
    uint32_t tick = 0;
    while (live() > target_) {
        if (cfg_.progress && (++tick & 4095) == 0) cfg_.progress(live(), target_);
        if (cfg_.polychords && try_polychord()) {
            if (!check_) break;
            continue;
        }
        if (!over_key_limit_ && cfg_.quad_collapses && try_quad()) {
            if (!check_) break;
            continue;
        }
        if (!over_key_limit_ && cfg_.feature_turns && try_feature_turn()) {
            if (!check_) break;
            continue;
        }
        why = over_key_limit_ || (std::isfinite(cfg_.max_error) && rejects_.over_max_error > 0) ? StopReason::max_error
                                                                                                 : StopReason::stuck;
        break;
    }
    for (uint32_t f : deferred_) rekey_quad(f);
    deferred_.clear();
    if (cfg_.progress) cfg_.progress(live(), target_);
    return why;
}

// Renumbers the vertices in order of first use by the quads, so that the corners of nearby quads sit
// near each other in memory (inputs like a Catmull-Clark split list vertices, edge points and face
// points in three far-apart runs: every corner access would be a cache miss). O(V + F).
void reorder_vertices(QuadStore& s) {
    // Temporaries in Columns (anonymous mappings, unmapped when freed): std::vector blocks this large raise
    // glibc's mmap threshold and stay in the heap after free (measured: +9 B per quad resident for the rest
    // of the pass on the 2.6M-quad dragon).
    const uint32_t nv = s.num_vertices(), nh = s.num_halfedges();
    Column<uint32_t> map(nv, kInvalid);
    uint32_t next = 0;
    for (uint32_t h = 0; h < nh; ++h) {
        const uint32_t v = s.he_vert[h];
        if (v != kInvalid && map[v] == kInvalid) map[v] = next++;
    }
    for (uint32_t v = 0; v < nv; ++v)
        if (map[v] == kInvalid) map[v] = next++;  // dead or unused vertices go last
    auto permute = [&](auto& col) {
        if (col.empty()) return;
        using T = std::decay_t<decltype(col[0])>;
        Column<T> tmp(col.size());
        std::copy(col.begin(), col.end(), tmp.begin());
        for (uint32_t v = 0; v < nv; ++v) col[map[v]] = tmp[v];
    };
    permute(s.v_pos);
    permute(s.v_out);
    permute(s.v_flags);
    permute(s.v_quadric);
    for (uint32_t h = 0; h < nh; ++h)
        if (s.he_vert[h] != kInvalid) s.he_vert[h] = map[s.he_vert[h]];
}

Status Driver::run(const LevelSink& sink) {
    const Clock::time_point t0 = Clock::now();
    w_ = cfg_.weights;
    tier_log_ = cfg_.error_tier_base > 1 ? std::log(cfg_.error_tier_base) : 0;
    if (!w_.normalize()) return Status::error(ErrorKind::usage, "simplify: the alphas must not be negative");
    if (cfg_.target_quads.empty() && !(cfg_.target_ratio > 0 && cfg_.target_ratio < 1))
        return Status::error(ErrorKind::usage, "simplify: the target ratio must be in (0, 1)");

    res_ = SimplifyResult{};
    res_.input_quads = live();
    s_.shrink_to_fit();
    reorder_vertices(s_);
    frame_ = cfg_.given_frame ? cfg_.frame : compute_quadric_frame(s_);
    if (!cfg_.given_quadrics || s_.v_quadric.size() != s_.num_vertices())
        compute_vertex_quadrics(s_, frame_, cfg_.quadric);
    area_ = frame_area(s_, frame_);

    const uint32_t nf = s_.num_faces(), nv = s_.num_vertices();
    fstate_.assign(nf, 0);
    qheap_.reset(nf);
    val_.resize(nv);
    for (uint32_t v = 0; v < nv; ++v)
        if (!s_.vertex_dead(v)) refresh_valence(v);

    const std::vector<uint32_t> targets = level_targets(cfg_, live());
    Clock::time_point level_start = Clock::now();
    check_ = Status::ok();
    for (size_t i = 0; i < targets.size(); ++i) {
        target_ = targets[i];
        // The target level's mean edge length (or gate_quads's).
        const double edge = level_edge(area_, cfg_.gate_quads ? cfg_.gate_quads : target_);
        gate_ = cfg_.error_gate > 0 ? cfg_.error_gate * edge : 0;
        move_limit_ = cfg_.move_gate > 0 ? cfg_.move_gate * edge : 0;
        move_moot_ = move_limit_ * std::min(1.0, cfg_.polychord_gate_factor) * frame_.scale * (1 - 1e-9);
        const double rotation_edge = cfg_.rotation_area > 0 ? level_edge(cfg_.rotation_area, target_) : edge;
        improve_ = level_improve(cfg_, rotation_edge);
        spdlog::debug("level {} (target {}): mean edge {:.6f} of the diagonal, rotation check {} (by {:.6f})", i + 1,
                      target_, edge, improve_.max_deviation > 0 ? "on" : "off", rotation_edge);
        if (cfg_.quad_collapses && live() > target_) build_quad_heap();
        if (cfg_.polychords && live() > target_) rescan_polychords();
        const StopReason why = run_level();
        if (!check_) return check_;
        if (cfg_.improve_levels) {  // the valence-improvement pass (valence_improve.h) over the level
            touched_.clear();
            // Pair moves on the chain's last level only (simplify.h: improve_levels).
            ValenceImproveSettings improve = improve_;
            improve.pair_moves = improve.pair_moves && i + 1 == targets.size();
            improve_valences_all(s_, improve, scratch_, touched_, &improve_stats_);
            for (uint32_t v : touched_.vertices)
                if (!s_.vertex_dead(v)) refresh_valence(v);
            ops_.edge_rotations = improve_stats_.edge_rotations;
            ops_.vertex_rotations = improve_stats_.vertex_rotations;
        }
        res_.peak_queue_bytes = std::max(res_.peak_queue_bytes, qheap_.bytes() + fstate_.mapped_bytes() +
                                                                    pheap_.capacity() * sizeof(PcEntry));
        for (size_t r = 0; r < size_t(Reject::count); ++r) {
            rejects_.doublet[r] = doublet_rejects_[r];
            rejects_.rotation[r] = improve_stats_.refused[r];
        }
        LevelInfo info;
        info.index = uint32_t(i + 1);
        info.target = target_;
        info.quads = live();
        info.reached = live() <= target_;
        info.reason = why;
        info.error = error_;
        info.seconds = seconds_since(level_start);
        info.total_seconds = seconds_since(t0);
        info.ops = ops_;
        info.rejects = rejects_;
        if (cfg_.check_levels) {
            Status st = validate(s_);
            if (!st) return Status::error(ErrorKind::internal, "level " + std::to_string(i + 1) + ": " + st.message());
        }
        spdlog::debug("level {}: {} quads (target {}), {:.3f} s, {} poly-chords ({} quads), {} quad, {} doublet "
                      "collapses so far; quad rejections: link {} flip {} boundary {}; poly-chords ineligible {}",
                      info.index, info.quads, info.target, info.seconds, ops_.polychord, ops_.polychord_quads,
                      ops_.quad, ops_.doublet, rejects_.quad[size_t(Reject::link_condition)],
                      rejects_.quad[size_t(Reject::normal_flip)], rejects_.quad[size_t(Reject::boundary)],
                      rejects_.polychord_ineligible);
        res_.levels.push_back(info);
        if (sink) sink(s_, info);
        level_start = Clock::now();
        if (!info.reached) {
            res_.reason = why;
            break;
        }
    }
    res_.final_quads = live();
    res_.chord_walk_steps = walk_steps_;
    res_.chord_walks_deferred = walks_deferred_;
    res_.chord_walks_dropped = walks_dropped_;
    return Status::ok();
}

}  // namespace

Status simplify(QuadStore& store, const SimplifySettings& settings, const LevelSink& sink, SimplifyResult& result) {
    Driver d(store, settings, result);
    return d.run(sink);
}

}  // namespace qlod
