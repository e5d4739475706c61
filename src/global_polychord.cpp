// SPDX-License-Identifier: MIT
// Sorted rounds of poly-chord collapses over a whole (mapped) store; see global_polychord.h for the
// references, the method and why it touches the store's pages in sequence.
#include "global_polychord.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <sys/mman.h>
#include <sys/resource.h>

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "doublet_collapse.h"
#include "id_map.h"
#include "merge_deviation.h"
#include "polychord_collapse.h"
#include "polychord_terms.h"
#include "quadric.h"

namespace qlod {

namespace {

using Clock = std::chrono::steady_clock;

// Faces read ahead of a sweep in storage order, a window at a time (128 KiB of he_vert): the store is
// advised MADV_RANDOM, see prefetch() below.
constexpr uint32_t kReadAhead = 8192;

uint64_t major_faults() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return uint64_t(u.ru_majflt);
}

constexpr uint8_t kSeen0 = 1;    // chord through edges 0/2 of the quad traced in this scan (kSeen0 << 1: 1/3)
constexpr uint8_t kTouched = 4;  // changed by a collapse of this round

struct Candidate {
    uint32_t bucket;  // quantised E (E + 4, times buckets_per_unit: never negative)
    uint32_t he;      // representative: 4 f + d of the first quad of the chord in storage order
    uint32_t quads;   // the chord's distinct quads when scanned (what its collapse would remove at most)
    bool operator<(const Candidate& o) const { return bucket < o.bucket || (bucket == o.bucket && he < o.he); }
};

template <class T>
Status make_column(Column<T>& c, const std::string& dir, const char* name, size_t n, const T& value) {
    if (dir.empty()) {
        c.assign(n, value);
        return Status::ok();
    }
    if (Status s = c.create_file(dir + "/" + name + ".col", n, name); !s) return s;
    for (size_t i = 0; i < n; ++i) c[i] = value;
    return Status::ok();
}

// What the quadric sums of one evaluation need of a quad, computed once for all of its corners and edges
// that the chord's groups reach (each quad is around two to four of their vertices): its corners in the
// local frame, the plane quadrics of its four triangles (p_e, p_e+1, centroid), its normal sums, with the
// arithmetic of compute_vertex_quadrics and crease_plane, so the sums are the same to the bit.
struct FaceGeom {
    Vec3d p[4];
    Vec3d face_n;       // the four triangles' cross products summed (boundary planes)
    Vec3d unit;         // face_unit_normal (crease planes)
    QuadricD tri[4];    // the plane quadric of triangle e (empty when degenerate: tri_ok)
    bool tri_ok[4];
};

// One evaluation's scratch: the group positions and the quads' geometry, by face. With keep_faces, the
// geometry stays from one evaluation to the next until it holds more faces than that: a scan reads a
// store nothing writes, and the chords it evaluates one after the other are neighbours in storage order,
// whose side quads are each other's chord quads (a face's geometry is a function of its corners: the
// same bits whichever evaluation computes it). The collapses, which write the store, keep nothing.
struct EvalScratch {
    std::vector<Vec3f> pos;
    IdMap slot;                  // face -> index in geom
    std::vector<FaceGeom> geom;
    uint32_t keep_faces = 0;
    void clear() {
        slot.clear();
        geom.clear();
    }
    void start() {
        if (keep_faces == 0 || geom.size() > keep_faces) clear();
    }
};

// Faces of geometry a scan range keeps across its evaluations (about 470 B each: under 0.5 MiB a range;
// dragon_split2's first block pass at --memory 512M: rounds of 13.5 s with 1,024 faces, 13.8 with 4,096,
// 14.2 with 16,384; 15.1 s before, with no geometry kept and ScratchMap's lookups out of line).
constexpr uint32_t kScanGeomFaces = 1024;

// One range of faces of a scan with what its walks need of their own: the scan runs its ranges in
// parallel. The marks of the range's quads are its own (mark_ bytes no other range writes); the quads
// outside it that its walks reach are in `outside`. A chord is the candidate of the range that holds its
// first quad in storage order, as in a sequential scan, and each range's candidates come in storage order:
// the candidates, and so the collapses, are those of the sequential scan for any thread count.
struct ScanRange {
    uint32_t lo = 0, hi = 0;
    PolyChord pc;
    OpScratch sc;
    EvalScratch es;
    IdMap outside;  // 2 f + d of the quads outside [lo, hi) seen
    std::vector<Candidate> out;
    uint64_t traced = 0, walk_steps = 0, trace_steps = 0;
};

class Pass {
public:
    Pass(QuadStore& s, const SimplifySettings& cfg, const GlobalPolychordSettings& gs, GlobalPolychordResult& r)
        : s_(s), cfg_(cfg), gs_(gs), r_(r) {}
    Status run();

private:
    // The quadric of v on the current surface, as compute_vertex_quadrics sums it (local frame).
    void add_vertex_quadric(uint32_t v, EvalScratch& es, QuadricD& q) const;
    const FaceGeom& geom(uint32_t f, EvalScratch& es) const;
    // E_q and position of one group (evaluate_merge's method, with quadrics summed afresh).
    double merge_group(const uint32_t* verts, uint32_t n, EvalScratch& es, Vec3f& position) const;
    // The freshly traced pc is eligible (tier 0); fills pos, key and eq. Reads the store only (the scan
    // calls it from several threads).
    bool evaluate(const PolyChord& pc, EvalScratch& es, float& key, double& eq) const;
    // The sort key: E to 1 / buckets_per_unit, then E_q to 1 / error_steps of the gate.
    uint32_t bucket(float key, double eq) const {
        const double e = std::floor((std::max(-4.0, double(key)) + 4.0) * double(std::max(1u, gs_.buckets_per_unit)));
        if (gs_.error_steps == 0) return uint32_t(e);
        const uint32_t steps = gs_.error_steps;
        const double r = gate_ > 0 ? std::min(1.0, eq / gate_) : 0.0;
        return uint32_t(e) * (steps + 1) + uint32_t(std::floor(r * steps));
    }
    uint32_t budget() const { return s_.live_faces > gs_.target ? s_.live_faces - gs_.target : 0; }
    uint32_t max_chord() const {
        const uint32_t share = uint32_t(cfg_.polychord_max_share * double(s_.live_faces));
        const uint32_t cap = gs_.max_chord_quads ? gs_.max_chord_quads : kInvalid;
        return std::min({budget(), std::max(share, 1u), cap});
    }
    // Walks the chord through h with the pairwise valence model (each crossed edge merges its two ends)
    // marking it seen; false at the first pair beyond polychord_max_worst, past max_quads, or at a quad
    // already seen (simplify.cpp's pre-filter). Most chords of an irregular mesh stop within a few quads,
    // so the scan stays near the quads it is at instead of following every chord across the file.
    // A chord that reaches a quad before the range's first is left to the range that holds its first quad.
    bool prefilter(ScanRange& r, uint32_t h, uint32_t max_quads);
    // Marks (f, d) seen by range r; whether it was already.
    bool see(ScanRange& r, uint32_t f, uint32_t d);
    // The scan of the faces [r.lo, r.hi): r.out gets their candidates in storage order.
    void scan_range(ScanRange& r);
    void mark_touched(const Touched& t);
    // Collapses cand_[i0, i1) in that order (step 3 of a round), counting into collapsed.
    Status collapse_range(size_t i0, size_t i1, uint64_t& collapsed, uint64_t& since_sync);
    Status sync();
    // Reads ahead the store (QuadStore::prefetch) and the marks of faces [f0, f1): the store is advised
    // MADV_RANDOM (no readahead on a fault, block_simplify.cpp) because the chord walks jump, and under
    // memcap 128M on the 10.5M split the first pass's scans then took 246,283 faults (60 s of 106; 16 s
    // without the cap) and its collapses 135,957; 98,641 and 84,916 with it.
    void prefetch(uint32_t f0, uint32_t f1) const;

    QuadStore& s_;
    const SimplifySettings& cfg_;
    const GlobalPolychordSettings& gs_;
    GlobalPolychordResult& r_;
    PriorityWeights w_;
    QuadricFrame frame_;
    bool carried_ = false;  // store.v_quadric holds the quadrics (in frame_): used and updated, not re-summed
    std::vector<QuadricD> group_q_;  // a collapse's summed group quadrics (carried_)
    double gate_ = 0, move_limit_ = 0;
    // The poly-chords' share of the gates (SimplifySettings::polychord_gate_factor; unset: the whole gate).
    double gate_factor() const { return cfg_.polychord_gate_factor > 0 ? cfg_.polychord_gate_factor : 1.0; }
    double doublet_gate_ = 0;  // gate_ times the poly-chord factor when GlobalPolychordSettings::doublet_loss
    uint32_t lead_ = kReadAhead;  // faces a scan reads ahead of its cursor (GlobalPolychordSettings::prefetch_bytes)
    uint32_t step_ = 1024;        // faces the collapses read ahead from each next candidate
    uint32_t stripe_faces_ = kInvalid;  // faces of a stripe of the collapses (GlobalPolychordSettings::sweep_bytes)
    uint64_t sync_units_ = 1u << 16;    // work between write-backs (GlobalPolychordSettings::sync_units)
    Column<uint8_t> mark_;
    Column<Candidate> cand_;
    PolyChord pc_;
    OpScratch sc_;
    Touched touched_, touched2_;
    EvalScratch eval_;  // the collapses' (the scan's are in its ranges)
    std::vector<ScanRange> ranges_ = std::vector<ScanRange>(8);
    uint32_t doublet_rejects_[size_t(Reject::count)] = {};
};

const FaceGeom& Pass::geom(uint32_t f, EvalScratch& es) const {
    const auto [slot, fresh] = es.slot.emplace(f, uint32_t(es.geom.size()));
    if (!fresh) return es.geom[slot];
    FaceGeom& g = es.geom.emplace_back();
    for (uint32_t i = 0; i < 4; ++i) g.p[i] = frame_.to_local(s_.v_pos[s_.he_vert[4 * f + i]]);
    const Vec3d* p = g.p;
    const Vec3d m = (p[0] + p[1] + p[2] + p[3]) * 0.25;
    g.face_n = {0, 0, 0};
    for (uint32_t i = 0; i < 4; ++i) g.face_n += cross(p[(i + 1) & 3] - p[i], m - p[i]);
    for (uint32_t e = 0; e < 4; ++e) {
        const uint32_t e1 = (e + 1) & 3;
        const Vec3d n2 = cross(p[e1] - p[e], m - p[e]);
        const double len = norm(n2);
        g.tri_ok[e] = len > 0;
        if (len > 0) {
            const Vec3d n = n2 * (1.0 / len);
            g.tri[e] = plane_quadric(n, -dot(n, p[e]), 0.5 * len);
        }
    }
    g.unit = face_unit_normal(s_, frame_, f);
    return g;
}

void Pass::add_vertex_quadric(uint32_t v, EvalScratch& es, QuadricD& q) const {
    if (carried_) {  // the caller's quadrics (cfg.given_quadrics: the input's, carried across passes)
        add(q, vertex_quadric(s_, frame_, v));
        return;
    }
    s_.for_each_outgoing(v, [&](uint32_t h) {
        const uint32_t f = he_face(h), k = h & 3;
        const FaceGeom& g = geom(f, es);
        const Vec3d* p = g.p;
        // The two triangles (p_i, p_i+1, m) that have v as a mesh corner: edges k and k - 1.
        for (uint32_t e : {k, (k + 3) & 3}) {
            const uint32_t e1 = (e + 1) & 3;
            if (g.tri_ok[e]) add(q, g.tri[e]);
            if (cfg_.quadric.boundary_weight > 0 && s_.he_twin[4 * f + e] == kInvalid) {
                const Vec3d ed = p[e1] - p[e];
                const Vec3d n = normalized(cross(ed, g.face_n));
                if (dot(n, n) != 0) add(q, plane_quadric(n, -dot(n, p[e]), cfg_.quadric.boundary_weight * dot(ed, ed)));
            }
        }
        // The crease plane of the interior edge h (v to its head), as compute_vertex_quadrics adds it: each
        // interior edge at v has exactly one half-edge leaving v. (crease_plane() with the faces' normals
        // kept: the same steps.)
        if (!crease_edge(s_, cfg_.quadric, h)) return;
        const Vec3d n1 = g.unit, pa = p[k], pb = p[(k + 1) & 3];
        const Vec3d n2 = geom(he_face(s_.he_twin[h]), es).unit;  // (may move es.geom: g, p unused after this)
        QuadricD c;
        if (crease_plane_of(cfg_.quadric, n1, n2, pa, pb, c)) add(q, c);
    });
}

double Pass::merge_group(const uint32_t* verts, uint32_t n, EvalScratch& es, Vec3f& position) const {
    QuadricD q;
    Vec3d c{0, 0, 0};
    for (uint32_t i = 0; i < n; ++i) {
        add_vertex_quadric(verts[i], es, q);
        c += frame_.to_local(s_.v_pos[verts[i]]);
    }
    c = c * (1.0 / double(n ? n : 1));
    double radius2 = 0;
    for (uint32_t i = 0; i < n; ++i) {
        const Vec3d d = frame_.to_local(s_.v_pos[verts[i]]) - c;
        radius2 = std::max(radius2, dot(d, d));
    }
    Vec3d p = c;
    if (cfg_.placement == Placement::quadric && !minimize(q, c, std::sqrt(radius2), cfg_.quadric, p)) {
        double best = qlod::evaluate(q, c);
        p = c;
        for (uint32_t i = 0; i < n; ++i) {
            const Vec3d pi = frame_.to_local(s_.v_pos[verts[i]]);
            const double e = qlod::evaluate(q, pi);
            if (e < best) {
                best = e;
                p = pi;
            }
        }
    }
    position = frame_.to_world(p);
    const double w = weight(q);
    return w > 0 ? std::sqrt(std::max(0.0, qlod::evaluate(q, p)) / w) : 0.0;
}

bool Pass::evaluate(const PolyChord& pc_, EvalScratch& es, float& key, double& eq) const {
    es.start();
    std::vector<Vec3f>& pos_ = es.pos;
    const uint32_t ng = pc_.num_groups();
    PolychordTerms t;
    if (!polychord_terms(
            pc_, w_.rule, cfg_.max_valence, cfg_.polychord_max_worst,
            [&](uint32_t v) { return int(std::min(255u, s_.valence(v))); },
            [&](uint32_t v) { return s_.is_boundary_vertex(v); }, t))
        return false;
    const double ev = t.ev, ed = t.ed * frame_.inv_scale;
    if (combine(w_, {0, ed, ev}) > cfg_.polychord_max_priority) return false;
    pos_.resize(ng);
    eq = 0;
    double move = 0;
    for (uint32_t g = 0; g < ng; ++g) {
        eq = std::max(eq, merge_group(pc_.group(g), pc_.group_size(g), es, pos_[g]));
        if (move_limit_ > 0) {
            // Moves within the gate's share cannot fail it: no coherence walk for them (folded_move).
            const double moot = move_limit_ * std::min(1.0, gate_factor()) * frame_.scale * (1 - 1e-9);
            const Vec3d p = to_d(pos_[g]);
            for (uint32_t i = 0; i < pc_.group_size(g); ++i)
                move = std::max(move, folded_move(s_, pc_.group(g)[i], p, cfg_.move_fold, moot) * frame_.inv_scale);
        }
    }
    if (eq > cfg_.max_error || eq > cfg_.polychord_max_error) return false;
    const double e = combine(w_, {eq, ed, ev});
    if (e > cfg_.polychord_max_priority) return false;
    // Tier 0 only: within both gates (scaled by the poly-chord factor, as in core).
    const double f = gate_factor();
    if (gate_ > 0 && eq / f > gate_) return false;
    if (move_limit_ > 0 && move / f > move_limit_) return false;
    // And within the gate for the merge deviation (merge_deviation.h: simplify.h's `deviation` times the
    // local two-sided distance of a group's merge), which the in-core driver adds at the top of its heap:
    // without it the rounds took chords that in core wait past the gate (blub's 1/4 level through six
    // blocks: Hausdorff 1.42x the in-core one). Only where it can count: a member moving farther than the
    // limit.
    if (cfg_.deviation > 0 && gate_ > 0) {
        const double limit = gate_ * f / (cfg_.deviation * frame_.inv_scale);  // world units
        for (uint32_t g = 0; g < ng; ++g) {
            const Vec3d p = to_d(pos_[g]);
            double reach = 0;
            for (uint32_t i = 0; i < pc_.group_size(g); ++i)
                reach = std::max(reach, norm(to_d(s_.v_pos[pc_.group(g)[i]]) - p));
            if (reach > limit && merge_deviation_exceeds(s_, pc_.group(g), pc_.group_size(g), p, limit)) return false;
        }
    }
    key = float(e);
    return true;
}

bool Pass::see(ScanRange& r, uint32_t f, uint32_t d) {
    if (f >= r.lo && f < r.hi) {
        const bool was = (mark_[f] & (kSeen0 << d)) != 0;
        mark_[f] = uint8_t(mark_[f] | (kSeen0 << d));
        return was;
    }
    return !r.outside.emplace(2 * f + d, 0).second;
}

bool Pass::prefilter(ScanRange& r, uint32_t h, uint32_t max_quads) {
    uint32_t visits = 0;
    auto edge_ok = [&](uint32_t e, int quads_on_edge) {
        const uint32_t a = s_.he_vert[e], b = s_.head(e);
        const int na = int(std::min(255u, s_.valence(a))), nb = int(std::min(255u, s_.valence(b)));
        const bool ba = s_.is_boundary_vertex(a), bb = s_.is_boundary_vertex(b);
        const int dv = valence_deviation(na + nb - 2 - quads_on_edge, ba || bb);
        const double ca = valence_charge(valence_deviation(na, ba), dv, w_.rule);
        const double cb = valence_charge(valence_deviation(nb, bb), dv, w_.rule);
        return std::max(ca, cb) <= cfg_.polychord_max_worst;
    };
    auto walk = [&](uint32_t e) -> int {  // 0: closed, 1: reached a boundary, -1: refused (or not this range's)
        for (;;) {
            const uint32_t f = he_face(e), d = e & 1;
            if (f < r.lo) return -1;
            if (see(r, f, d)) return (f == he_face(h) && d == (h & 1)) ? 0 : -1;
            if (++visits > max_quads) return -1;
            const uint32_t o = he_opp(e), t = s_.he_twin[o];
            if (!edge_ok(o, t == kInvalid ? 1 : 2)) return -1;
            if (t == kInvalid) return 1;
            e = t;
        }
    };
    if (!edge_ok(h, s_.he_twin[h] == kInvalid ? 1 : 2)) {
        see(r, he_face(h), h & 1);
        return false;
    }
    int res = walk(h);
    if (res == 1 && s_.he_twin[h] != kInvalid) res = walk(s_.he_twin[h]);
    r.walk_steps += visits;
    return res >= 0;
}

void Pass::scan_range(ScanRange& r) {
    r.es.keep_faces = kScanGeomFaces;
    r.es.clear();  // the previous round's store
    // Read ahead lead_ faces past the cursor, into the next ranges too: the chords walk from a face to
    // quads up to a chord's length away on the surface, thousands of faces ahead in a Morton order.
    const uint32_t nf = s_.num_faces();
    uint32_t ahead = std::min<uint64_t>(nf, uint64_t(r.lo) + lead_);
    prefetch(r.lo, ahead);
    const uint32_t cap = max_chord();
    for (uint32_t f = r.lo; f < r.hi; ++f) {
        if ((f - r.lo) % kReadAhead == 0 && ahead < nf) {
            const uint32_t to = uint32_t(std::min<uint64_t>(nf, uint64_t(f) + lead_));
            if (to > ahead) prefetch(ahead, to);
            ahead = std::max(ahead, to);
        }
        if (s_.face_dead(f)) continue;
        for (uint32_t d = 0; d < 2; ++d) {
            if (mark_[f] & (kSeen0 << d)) continue;
            if (!prefilter(r, 4 * f + d, cap)) continue;
            r.sc.recycle();
            if (!trace_polychord(s_, 4 * f + d, r.pc, r.sc, cap)) continue;
            ++r.traced;
            r.trace_steps += r.pc.quads.size();
            bool ours = true;
            for (size_t i = 0; i < r.pc.quads.size(); ++i) {
                ours = ours && r.pc.quads[i] >= r.lo;
                see(r, r.pc.quads[i], r.pc.edges[i] & 1);
            }
            if (!ours || r.pc.num_distinct_quads() > cap) continue;
            float key;
            double eq;
            if (!evaluate(r.pc, r.es, key, eq)) continue;
            r.out.push_back({bucket(key, eq), 4 * f + d, r.pc.num_distinct_quads()});
        }
    }
}

void Pass::mark_touched(const Touched& t) {
    for (uint32_t f : t.quads)
        if (f < mark_.size()) mark_[f] |= kTouched;
    for (uint32_t v : t.vertices) {
        if (s_.vertex_dead(v)) continue;
        s_.for_each_outgoing(v, [&](uint32_t h) { mark_[he_face(h)] |= kTouched; });
    }
}

void Pass::prefetch(uint32_t f0, uint32_t f1) const {
    s_.prefetch(f0, f1);
    mark_.willneed(f0, f1);
}

Status Pass::sync() {
    if (!s_.he_vert.file_backed()) return Status::ok();
    ++r_.syncs;
    for (Status st : {s_.he_vert.sync(), s_.he_twin.sync(), s_.v_pos.sync(), s_.v_out.sync(), s_.v_flags.sync()})
        if (!st) return st;
    if (carried_)
        if (Status st = s_.v_quadric.sync(); !st) return st;
    if (!s_.he_flags.empty())
        if (Status st = s_.he_flags.sync(); !st) return st;
    return Status::ok();
}

Status Pass::collapse_range(size_t i0, size_t i1, uint64_t& collapsed, uint64_t& since_sync) {
    // The collapses sweep the store (or a stripe) once per bucket, in storage order within it: the faces
    // around the next kAhead candidates are read ahead, step_ faces from each one not yet covered.
    constexpr size_t kAhead = 16;     // candidates
    size_t ahead = i0;
    uint32_t pf0 = 0, pf1 = 0;        // the faces read ahead last
    for (size_t i = i0; i < i1 && budget() > 0; ++i) {
        for (; ahead < i1 && ahead < i + kAhead; ++ahead) {
            const uint32_t fa = he_face(cand_[ahead].he);
            if (fa >= pf0 && fa + 64 <= pf1) continue;
            pf0 = fa >= 64 ? fa - 64 : 0;
            pf1 = fa + step_;
            if (stripe_faces_ < s_.num_faces())  // not past the stripe, whose buckets come first
                pf1 = uint32_t(std::min<uint64_t>(pf1, (uint64_t(fa / stripe_faces_) + 1) * stripe_faces_ + 64));
            prefetch(pf0, pf1);
        }
        // Dirty mapped pages count against a memory cgroup until written back (block_simplify.cpp).
        if (since_sync >= sync_units_) {
            if (Status st = sync(); !st) return st;
            since_sync = 0;
        }
        const uint32_t h = cand_[i].he, f0 = he_face(h);
        if (s_.face_dead(f0) || (mark_[f0] & kTouched)) {
            ++r_.conflicts;
            continue;
        }
        sc_.recycle();
        if (!trace_polychord(s_, h, pc_, sc_, max_chord()) || pc_.num_distinct_quads() > max_chord()) {
            ++r_.refused;
            continue;
        }
        r_.trace_steps += pc_.quads.size();
        bool clean = true;
        for (uint32_t q : pc_.quads) clean = clean && !(mark_[q] & kTouched);
        if (!clean) {
            ++r_.conflicts;
            continue;
        }
        float key;
        double eq;
        since_sync += 8;  // the trial application of a check writes the chord's pages too
        if (!evaluate(pc_, eval_, key, eq) || check_polychord_collapse(s_, pc_, sc_, eval_.pos.data()) != Reject::none) {
            ++r_.refused;
            continue;
        }
        // The doublets the collapse leaves are deleted by its cascade, and no quadric sees them: the error
        // gate sees their loss (the check's trial measured it), as in core for a quad collapse's doublet.
        if (doublet_gate_ > 0 && cfg_.doublet_loss * sc_.trial.doublet_loss * frame_.inv_scale > doublet_gate_) {
            ++r_.refused;
            ++r_.doublet_loss_refused;
            continue;
        }
        const uint32_t before = s_.live_faces;
        // Merged quadrics go to each group's survivor (its first vertex), as in core: summed about the
        // members' positions before, written about the survivor's after.
        if (carried_) sum_group_quadrics(s_, frame_, pc_, group_q_);
        touched_.clear();
        apply_polychord_collapse(s_, pc_, eval_.pos.data(), touched_, sc_);
        if (carried_)
            for (uint32_t g = 0; g < pc_.num_groups(); ++g) set_vertex_quadric(s_, frame_, pc_.group(g)[0], group_q_[g]);
        ++r_.ops.polychord;
        r_.ops.polychord_quads += before - s_.live_faces;
        r_.longest = std::max(r_.longest, before - s_.live_faces);
        r_.max_eq = std::max(r_.max_eq, eq);
        sc_.recycle();
        touched2_.clear();
        r_.ops.doublet += collapse_doublets(s_, touched_.vertices.data(), uint32_t(touched_.vertices.size()),
                                            touched2_, sc_, doublet_rejects_);
        mark_touched(touched_);
        mark_touched(touched2_);
        ++collapsed;
        since_sync += before - s_.live_faces;
    }
    return Status::ok();
}

Status Pass::run() {
    const Clock::time_point t0 = Clock::now();
    r_ = GlobalPolychordResult{};
    w_ = cfg_.weights;
    if (!w_.normalize()) return Status::error(ErrorKind::usage, "simplify: the alphas must not be negative");
    if (!cfg_.polychords || s_.live_faces <= gs_.target) return Status::ok();
    frame_ = cfg_.given_frame ? cfg_.frame : compute_quadric_frame(s_);
    carried_ = cfg_.given_quadrics && s_.v_quadric.size() == s_.num_vertices();
    r_.diagonal = frame_.scale;
    const uint32_t nf = s_.num_faces();
    const double area = frame_area(s_, frame_);  // the level's mean edge from the store's area
    const uint32_t level_target = std::max(1u, gs_.level_target ? gs_.level_target : gs_.target);
    const double edge = std::sqrt(area / level_target);
    gate_ = cfg_.error_gate > 0 ? cfg_.error_gate * edge : 0;
    move_limit_ = cfg_.move_gate > 0 ? cfg_.move_gate * edge : 0;
    doublet_gate_ = gs_.doublet_loss && cfg_.doublet_loss > 0 ? gate_ * gate_factor() : 0;

    // What a face's pages hold: its half-edges' columns, its share of the vertices', its mark.
    const double v_per_f = double(s_.num_vertices()) / double(std::max(1u, nf));
    const double face_bytes = 4.0 * (4 + 4 + (s_.he_flags.empty() ? 0 : 1)) + 1 +
                              v_per_f * (sizeof(Vec3f) + 4 + 1 + (carried_ ? sizeof(Quadric) : 0));
    if (gs_.sweep_bytes > 0)
        stripe_faces_ = uint32_t(std::clamp(double(gs_.sweep_bytes) / face_bytes, double(std::max(1u, gs_.min_stripe_faces)), double(kInvalid)));
    sync_units_ = gs_.sync_units > 0 ? gs_.sync_units : std::max<uint64_t>(1u << 16, gs_.sweep_bytes / 128);
    if (gs_.prefetch_bytes > 0) {
        const double threads = std::max(1, tbb::this_task_arena::max_concurrency());
        const double faces = double(gs_.prefetch_bytes) / face_bytes / threads;
        lead_ = uint32_t(std::clamp(faces, double(kReadAhead), double(1u << 22)));
        step_ = uint32_t(std::clamp(faces / 16, 1024.0, 262144.0));
    }
    if (Status st = make_column(mark_, gs_.scratch_dir, "chord_marks", nf, uint8_t(0)); !st) return st;
    // The marks are read and written along the chords: one page per fault, not the readahead window (the
    // store's columns are advised so by block_simplify; under memcap 32M on the dragon split the default
    // readahead read 56 GB back in the first scan).
    if (mark_.file_backed()) madvise(mark_.data(), mark_.mapped_bytes() - ColumnBuffer::kHeaderBytes, MADV_RANDOM);
    if (!gs_.scratch_dir.empty()) {
        if (Status st = cand_.create_file(gs_.scratch_dir + "/chord_candidates.col", 0, "chord_candidates"); !st)
            return st;
    }
    uint64_t since_sync = 0;
    for (uint32_t round = 0; round < gs_.max_rounds && budget() > 0; ++round) {
        ++r_.rounds;
        const uint32_t round_before = s_.live_faces;
        // 1. Scan: every chord once, from its first quad in storage order.
        const Clock::time_point ts = Clock::now();
        const uint64_t faults0 = major_faults();
        cand_.clear();
        const uint32_t kRange = std::max(1u, gs_.scan_range_faces);
        // Ranges run together: their candidates (at most 2 a face, 8 B each) are in memory at once.
        constexpr uint32_t kBatch = 8;
        for (uint64_t b0 = 0; b0 < nf; b0 += uint64_t(kRange) * kBatch) {
            const uint32_t nr = uint32_t(std::min<uint64_t>(kBatch, (nf - b0 + kRange - 1) / kRange));
            tbb::parallel_for(0u, nr, [&](uint32_t i) {
                ScanRange& r = ranges_[i];
                r.lo = uint32_t(b0 + uint64_t(i) * kRange);
                r.hi = uint32_t(std::min<uint64_t>(nf, uint64_t(r.lo) + kRange));
                r.outside.clear();
                r.out.clear();
                scan_range(r);
            });
            for (uint32_t i = 0; i < nr; ++i) {
                ScanRange& r = ranges_[i];
                for (const Candidate& c : r.out) cand_.push_back(c);
                r_.chords_traced += r.traced;
                r_.walk_steps += r.walk_steps;
                r_.trace_steps += r.trace_steps;
                r.traced = r.walk_steps = r.trace_steps = 0;
            }
        }
        for (uint32_t f = 0; f < nf; ++f) mark_[f] = 0;
        const uint64_t faults1 = major_faults();
        r_.scan_faults += faults1 - faults0;
        r_.scan_seconds += std::chrono::duration<double>(Clock::now() - ts).count();
        r_.candidates += cand_.size();
        if (cand_.empty()) break;
        // 2. Quantised E, ties in storage order.
        std::sort(cand_.begin(), cand_.end());
        uint64_t round_buckets = 0;
        for (size_t i = 0; i < cand_.size(); ++i) round_buckets += i == 0 || cand_[i].bucket != cand_[i - 1].bucket;
        r_.buckets += round_buckets;
        // 3. Independent collapses in that order, a chunk of whole buckets at a time, each chunk stripe by
        // stripe (stripe_faces_ above).
        uint64_t collapsed = 0;
        double ratio = 1;  // quads the last chunk removed per chord quad of its candidates (the first: all)
        for (size_t i = 0; i < cand_.size() && budget() > 0;) {
            size_t j = cand_.size();
            double quads = 0;
            if (stripe_faces_ < nf) {
                const double room = 0.5 * double(budget()) / ratio;
                for (j = i; j < cand_.size();) {
                    size_t k = j;
                    double add = 0;
                    for (; k < cand_.size() && cand_[k].bucket == cand_[j].bucket; ++k) add += cand_[k].quads;
                    if (j > i && quads + add > room) break;
                    quads += add;
                    j = k;
                }
                const uint32_t sf = stripe_faces_;
                std::sort(cand_.begin() + i, cand_.begin() + j, [sf](const Candidate& a, const Candidate& b) {
                    const uint32_t sa = he_face(a.he) / sf, sb = he_face(b.he) / sf;
                    return sa < sb || (sa == sb && a < b);
                });
            }
            r_.chunks += stripe_faces_ < nf ? 1 : round_buckets;  // (one stripe: a sweep a bucket)
            const uint32_t before = s_.live_faces;
            if (Status st = collapse_range(i, j, collapsed, since_sync); !st) return st;
            if (quads > 0) ratio = std::clamp(double(before - s_.live_faces) / quads, 1.0 / 64, 1.0);
            i = j;
        }
        for (uint32_t f = 0; f < nf; ++f) mark_[f] = 0;
        if (Status st = sync(); !st) return st;
        r_.collapse_faults += major_faults() - faults1;
        if (collapsed == 0) break;
        // A round that removed almost nothing: the next scan would cost as much for less.
        if (double(round_before - s_.live_faces) < gs_.min_round_progress * double(round_before)) break;
    }
    mark_ = Column<uint8_t>();
    cand_ = Column<Candidate>();
    r_.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return Status::ok();
}

}  // namespace

Status global_polychord_pass(QuadStore& store, const SimplifySettings& cfg, const GlobalPolychordSettings& settings,
                             GlobalPolychordResult& result) {
    Pass p(store, cfg, settings, result);
    return p.run();
}

}  // namespace qlod
