// SPDX-License-Identifier: MIT
// Block passes over a store too large for the in-core working set, then simplify() in core (see
// block_simplify.h for the references, the method and what the level sink receives).
#include "block_simplify.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>

#include <malloc.h>
#include <sys/mman.h>

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "id_map.h"
#include "indexed_heap.h"
#include "morton_order.h"
#include "quadric.h"
#include "valence_improve.h"
#include "validate.h"

namespace qlod {

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr uint32_t kNew = 1u << 31;  // output vertex reference: a block-local new vertex, not a global id
constexpr uint8_t kKeepFlags = kVFeature | kVCorner | kVLocked;

uint64_t edge_key(uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a; }

// A column of n copies of value, in dir (a scratch file) or in anonymous memory.
template <class T>
Status scratch_column(Column<T>& c, const std::string& dir, const char* name, size_t n, const T& value) {
    if (dir.empty()) {
        c = Column<T>();
        c.assign(n, value);
        return Status::ok();
    }
    if (Status s = c.create_file(dir + "/" + name + ".col", n, name); !s) return s;
    for (size_t i = 0; i < n; ++i) c[i] = value;
    return Status::ok();
}

// No readahead on a mapped column file: a page fault reads that page, not the device's readahead window
// (8 MiB here: under memcap every fault then evicted what the blocks still needed, 25 GB read per pass).
// A sequential sweep (the in-place compaction) takes the readahead back: MADV_SEQUENTIAL.
template <class T>
void advise(const Column<T>& c, int how) {
    if (!c.file_backed() || c.mapped_bytes() <= ColumnBuffer::kHeaderBytes) return;
    madvise(const_cast<T*>(c.data()), c.mapped_bytes() - ColumnBuffer::kHeaderBytes, how);
}

void advise(const QuadStore& s, int how) {
    advise(s.he_vert, how), advise(s.he_twin, how), advise(s.he_flags, how), advise(s.v_pos, how);
    advise(s.v_out, how), advise(s.v_flags, how), advise(s.he_uv, how), advise(s.uv, how);
    advise(s.he_nrm, how), advise(s.nrm, how), advise(s.f_material, how), advise(s.v_quadric, how);
}

template <class C>
void advise_random(const C& c) {
    advise(c, MADV_RANDOM);
}

struct MortonFace {
    uint64_t code;
    uint32_t face;
    bool operator<(const MortonFace& o) const { return code < o.code || (code == o.code && face < o.face); }
};

// What one block gives back: its surviving quads with global or new vertex references.
struct BlockOut {
    std::vector<uint32_t> vref;    // 4 per quad: a global vertex id (locked) or kNew | new index
    std::vector<uint32_t> twin;    // 4 per quad: output half-edge inside the block, or kInvalid
    std::vector<uint8_t> hflags;   // 4 per quad, when the store has edge flags
    std::vector<uint32_t> huv, hnrm;  // 4 per quad, when present: index into uv / nrm below
    std::vector<uint16_t> material;
    std::vector<Vec3f> pos;        // new vertices
    std::vector<uint8_t> vflags;
    std::vector<Quadric> quadric;  // their carried quadrics (BlockSettings::carry_quadrics)
    std::vector<Vec2f> uv;
    std::vector<Vec3f> nrm;
    std::vector<std::pair<uint64_t, uint32_t>> cuts;  // (global edge key, output half-edge) of cut edges
    SimplifyResult sr;
    // (BlockSettings::cost_threshold) the block's keys: (k, r) when the largest key applied so far rose to
    // k, r quads removed before that collapse; last (+inf, all removed). Stopping at key limit T removes
    // the r of the first entry with k > T.
    std::vector<std::pair<double, uint32_t>> trail;
    double error = 0;              // largest E_q, rescaled to the whole model's diagonal
    uint32_t locked = 0;
    size_t bytes = 0;              // sub-store plus simplify() queues
    Status status;
};

// Where the faces of a pass come from: position i of the pass order is face order[i] (identity when
// order is empty), and rank is the inverse.
struct PassOrder {
    const Column<uint32_t>* order = nullptr;
    const Column<uint32_t>* rank = nullptr;
    uint32_t face(uint32_t i) const { return order ? (*order)[i] : i; }
    uint32_t pos(uint32_t f) const { return rank ? (*rank)[f] : f; }
};

// Reads ahead (QuadStore::prefetch) the faces at positions [i0, i1) of the pass order, a window of at
// most kReadAhead positions, when they lie in one stretch of storage (storage order after the first pass;
// not the Morton order of a first pass). The store is advised MADV_RANDOM for the chord walks: without
// this a sweep faulted page by page.
constexpr uint32_t kReadAhead = 8192;

void read_ahead(const QuadStore& s, const PassOrder& po, uint32_t i0, uint32_t i1) {
    if (i0 >= i1) return;
    const uint32_t f0 = po.face(i0), f1 = po.face(i1 - 1);
    if (f1 >= f0 && f1 - f0 < 2 * kReadAhead) s.prefetch(f0, f1 + 1);
}

// Renumbers the vertices of s in order of first use by its quads (simplify()'s reorder_vertices then is
// the identity) and permutes gid and cut along.
void renumber_first_use(QuadStore& s, std::vector<uint32_t>& gid, std::vector<uint8_t>& cut) {
    const uint32_t nv = s.num_vertices(), nh = s.num_halfedges();
    std::vector<uint32_t> map(nv, kInvalid);
    uint32_t next = 0;
    for (uint32_t h = 0; h < nh; ++h)
        if (map[s.he_vert[h]] == kInvalid) map[s.he_vert[h]] = next++;
    bool identity = true;
    for (uint32_t v = 0; v < nv && identity; ++v) identity = map[v] == v;
    if (identity) return;
    Column<Vec3f> pos(nv);
    Column<uint8_t> flags(nv);
    Column<Quadric> quad(s.v_quadric.empty() ? 0 : nv);
    std::vector<uint32_t> g(nv);
    std::vector<uint8_t> c(nv);
    for (uint32_t v = 0; v < nv; ++v) {
        pos[map[v]] = s.v_pos[v];
        flags[map[v]] = s.v_flags[v];
        if (!quad.empty()) quad[map[v]] = s.v_quadric[v];
        g[map[v]] = gid[v];
        c[map[v]] = cut[v];
    }
    std::copy(pos.begin(), pos.end(), s.v_pos.begin());
    std::copy(flags.begin(), flags.end(), s.v_flags.begin());
    std::copy(quad.begin(), quad.end(), s.v_quadric.begin());
    gid.swap(g);
    cut.swap(c);
    for (uint32_t h = 0; h < nh; ++h) s.he_vert[h] = map[s.he_vert[h]];
}

// How one block is simplified: toward `share` quads, or (cost threshold) with the gates of `share`
// down to `floor` quads while the keys stay within key_limit; `trail` records the keys (BlockOut::trail)
// and `trial` leaves the survivors out (the run only measures).
struct BlockJob {
    uint32_t share = 0, floor = 0;
    uint32_t stop_at = 0;  // > 0: down to this many quads at most (the cost threshold's tie block, below)
    double key_limit = std::numeric_limits<double>::infinity();
    bool trail = false, trial = false;
};

// Copies the faces at pass positions [lo, hi) into a sub-store, locks the vertices of cut edges,
// simplifies it as `job` says and collects the survivors.
// base: the settings of the whole run, with the whole model's frame (given_frame) and, when quadrics are
// carried (given_quadrics and g.v_quadric filled), the block's vertices take their quadrics along.
void run_block(const QuadStore& g, const PassOrder& po, uint32_t lo, uint32_t hi, const BlockJob& job,
               const SimplifySettings& base, const BlockSettings& bs, double global_diag, BlockOut& out) {
    const uint32_t share = job.share;
    const uint32_t m = hi - lo;
    const bool carry = base.given_quadrics && g.v_quadric.size() == g.num_vertices();
    QuadStore s;
    s.init();
    s.materials = g.materials;
    const bool flags = !g.he_flags.empty(), uvs = !g.he_uv.empty(), nrms = !g.he_nrm.empty(),
               mats = !g.f_material.empty();
    IdMap vmap, uvmap, nmap;  // global ids to local ones, in first-use order
    vmap.reserve(size_t(m) + m / 4 + 16);
    std::vector<uint32_t> gid;
    std::vector<uint8_t> cut;
    s.he_vert.resize(4 * size_t(m));
    s.he_twin.resize(4 * size_t(m));
    if (flags) s.he_flags.resize(4 * size_t(m));
    if (uvs) s.he_uv.resize(4 * size_t(m));
    if (nrms) s.he_nrm.resize(4 * size_t(m));
    if (mats) s.f_material.resize(m);
    auto local_attr = [](IdMap& map, uint32_t i, auto& dst, const auto& src) {
        if (i == kInvalid) return kInvalid;
        const auto it = map.emplace(i, uint32_t(dst.size()));
        if (it.second) dst.push_back(src[i]);
        return it.first;
    };
    auto add_vertex = [&](uint32_t v) {
        const auto it = vmap.emplace(v, uint32_t(gid.size()));
        if (it.second) {
            gid.push_back(v);
            cut.push_back(0);
            s.v_pos.push_back(g.v_pos[v]);
            s.v_flags.push_back(uint8_t(g.v_flags[v] & kKeepFlags));
            s.v_out.push_back(kInvalid);
            if (carry) s.v_quadric.push_back(g.v_quadric[v]);
        }
        return it.first;
    };
    auto copy_face = [&](uint32_t f, uint32_t k) {
        for (uint32_t c = 0; c < 4; ++c) {
            const uint32_t h = 4 * f + c, lh = 4 * k + c;
            s.he_vert[lh] = add_vertex(g.he_vert[h]);
            if (flags) s.he_flags[lh] = g.he_flags[h];
            if (uvs) s.he_uv[lh] = local_attr(uvmap, g.he_uv[h], s.uv, g.uv);
            if (nrms) s.he_nrm[lh] = local_attr(nmap, g.he_nrm[h], s.nrm, g.nrm);
        }
        if (mats) s.f_material[k] = g.f_material[f];
    };
    auto in_block = [&](uint32_t f) {
        const uint32_t p = po.pos(f);
        return p >= lo && p < hi;
    };
    // The copy reads the block's faces in pass order: read ahead, a window at a time.
    read_ahead(g, po, lo, std::min(hi, lo + kReadAhead));
    for (uint32_t k = 0; k < m; ++k) {
        if (k % kReadAhead == 0 && k + kReadAhead < m)
            read_ahead(g, po, lo + k + kReadAhead, std::min(hi, lo + k + 2 * kReadAhead));
        copy_face(po.face(lo + k), k);
    }
    // Border vertices (ends of an edge whose other quad is outside) and the halo: every outside quad
    // around them, copied with all its vertices locked, so that a border vertex sees its whole fan (its
    // true valence, interior or boundary) while nothing outside the block can change.
    std::vector<uint32_t> halo;
    for (uint32_t k = 0; k < m; ++k) {
        const uint32_t f = po.face(lo + k);
        for (uint32_t c = 0; c < 4; ++c) {
            const uint32_t t = g.he_twin[4 * f + c];
            if (t == kInvalid || in_block(t >> 2)) continue;
            for (uint32_t v : {g.he_vert[4 * f + c], g.he_vert[4 * f + ((c + 1) & 3)]})
                g.for_each_outgoing(v, [&](uint32_t h) {
                    if (!in_block(h >> 2)) halo.push_back(h >> 2);
                });
        }
    }
    std::sort(halo.begin(), halo.end());
    halo.erase(std::unique(halo.begin(), halo.end()), halo.end());
    const uint32_t nh = uint32_t(halo.size()), nall = m + nh;
    s.he_vert.resize(4 * size_t(nall));
    s.he_twin.resize(4 * size_t(nall));
    if (flags) s.he_flags.resize(4 * size_t(nall));
    if (uvs) s.he_uv.resize(4 * size_t(nall));
    if (nrms) s.he_nrm.resize(4 * size_t(nall));
    if (mats) s.f_material.resize(nall);
    const uint32_t nv_block = uint32_t(gid.size());
    for (uint32_t j = 0; j < nh; ++j) copy_face(halo[j], m + j);
    vmap.clear();  // every vertex is copied: the map's slots go before simplify() needs its room
    auto local_face = [&](uint32_t f) {
        if (in_block(f)) return po.pos(f) - lo;
        auto it = std::lower_bound(halo.begin(), halo.end(), f);
        return it != halo.end() && *it == f ? m + uint32_t(it - halo.begin()) : kInvalid;
    };
    for (uint32_t k = 0; k < nall; ++k) {
        const uint32_t f = k < m ? po.face(lo + k) : halo[k - m];
        for (uint32_t c = 0; c < 4; ++c) {
            const uint32_t t = g.he_twin[4 * f + c], lh = 4 * k + c;
            const uint32_t lf = t == kInvalid ? kInvalid : local_face(t >> 2);
            s.he_twin[lh] = lf == kInvalid ? kInvalid : 4 * lf + (t & 3);
            if (k < m && lf != kInvalid && lf >= m) {  // a cut edge: both ends locked
                const uint32_t a = s.he_vert[lh], b = s.he_vert[he_next(lh)];
                cut[a] = cut[b] = 1;
            }
        }
    }
    for (uint32_t v = nv_block; v < gid.size(); ++v) cut[v] = 1;  // halo-only vertices
    for (uint32_t v = 0; v < gid.size(); ++v)
        if (cut[v]) s.v_flags[v] |= kVLocked;
    s.live_faces = nall;
    s.live_vertices = uint32_t(gid.size());
    s.rebuild_vertex_links();

    // A locked vertex whose block quads form several fans: one locked copy per further fan.
    {
        const uint32_t nv = s.num_vertices();
        std::vector<uint32_t> corners(nv, 0), orbit(nv, 0);
        for (uint32_t lh = 0; lh < 4 * nall; ++lh) ++corners[s.he_vert[lh]];
        bool split = false;
        for (uint32_t v = 0; v < nv; ++v) {
            s.for_each_outgoing(v, [&](uint32_t) { ++orbit[v]; });
            split |= orbit[v] != corners[v];
        }
        if (split) {
            std::vector<uint8_t> seen(4 * size_t(nall), 0);
            for (uint32_t v = 0; v < nv; ++v)
                if (orbit[v] != corners[v]) s.for_each_outgoing(v, [&](uint32_t h) { seen[h] = 1; });
            for (uint32_t lh = 0; lh < 4 * nall; ++lh) {
                const uint32_t v = s.he_vert[lh];
                if (v >= nv || orbit[v] == corners[v] || seen[lh]) continue;
                // Walk clockwise to the fan's first outgoing half-edge, then give the fan a new vertex.
                uint32_t h = lh;
                for (uint32_t guard = 0; s.he_twin[h] != kInvalid && guard < 4 * nall; ++guard) h = he_next(s.he_twin[h]);
                const uint32_t nvx = uint32_t(gid.size());
                gid.push_back(gid[v]);
                cut.push_back(cut[v]);
                s.v_pos.push_back(s.v_pos[v]);
                s.v_flags.push_back(s.v_flags[v]);
                s.v_out.push_back(kInvalid);
                if (carry) s.v_quadric.push_back(s.v_quadric[v]);
                ++s.live_vertices;
                uint32_t x = h;
                do {
                    seen[x] = 1;
                    s.he_vert[x] = nvx;
                    x = s.rotate_ccw(x);
                } while (x != kInvalid && x != h);
            }
            renumber_first_use(s, gid, cut);
            s.rebuild_vertex_links();
        }
    }
    out.locked = 0;
    for (uint8_t c : cut) out.locked += c;
    if (bs.check) {
        if (Status st = validate(s); !st) {
            out.status = Status::error(ErrorKind::internal, "block sub-store: " + st.message());
            return;
        }
    }

    // Simplify toward the block's share.
    const double diag = base.given_frame ? base.frame.scale : compute_quadric_frame(s).scale;
    const double rescale = global_diag > 0 ? diag / global_diag : 1;
    const uint32_t stop = job.stop_at ? job.stop_at : std::min(share, job.floor ? job.floor : share);
    if (stop < m) {
        SimplifySettings cfg = base;
        cfg.progress = nullptr;  // blocks run in parallel: BlockSettings::progress reports the pass instead
        cfg.target_quads = {stop + nh};  // the halo's quads stay
        cfg.gate_quads = share + nh;
        cfg.key_limit = job.key_limit;
        cfg.check_levels = bs.check;
        cfg.given_quadrics = carry;
        // Pair moves (valence_improve.h) off in blocks and in the seam sweep: a block's level is not the
        // chain's last, and moved pairs block later collapses (simplify.h, improve_levels); the in-core phase
        // keeps them for its last level. (They first showed a segfault here, which was Column::push_back
        // of an element of its own column in the fan split below: fixed in column.h.)
        cfg.improve.pair_moves = false;
        if (!bs.improve_blocks) cfg.improve_levels = false;
        if (std::isfinite(base.max_error) && rescale > 0) cfg.max_error = base.max_error / rescale;
        const uint32_t live0 = s.live_faces;
        uint32_t last_live = live0;
        double top = -HUGE_VAL;
        if (job.trail)
            cfg.on_op = [&](const QuadStore& q, const SimplifySettings::OpEvent& e) {
                if (e.key > top) {
                    out.trail.push_back({e.key, live0 - last_live});
                    top = e.key;
                }
                last_live = e.live;
                if (base.on_op) base.on_op(q, e);
            };
        if (Status st = simplify(s, cfg, nullptr, out.sr); !st) {
            out.status = st;
            return;
        }
        if (job.trail) out.trail.push_back({HUGE_VAL, live0 - s.live_faces});
        for (const LevelInfo& l : out.sr.levels) out.error = std::max(out.error, l.error * rescale);
    }
    out.bytes = s.bytes() + out.sr.peak_queue_bytes;
    if (job.trial) return;
    // simplify()'s queues went with it; the quadrics go too unless carried, before the survivors take room.
    if (!carry) s.v_quadric = Column<Quadric>();

    // Survivors. Locked vertices never move (checked) and keep their global id.
    const uint32_t nf = s.num_faces(), nv = s.num_vertices();
    std::vector<uint32_t> fmap(nf, kInvalid), vnew(nv, kInvalid);
    uint32_t live = 0;
    for (uint32_t f = 0; f < m; ++f)  // the halo (faces m..) belongs to other blocks
        if (!s.face_dead(f)) fmap[f] = live++;
    out.vref.resize(4 * size_t(live));
    out.twin.resize(4 * size_t(live));
    if (flags) out.hflags.resize(4 * size_t(live));
    if (uvs) out.huv.resize(4 * size_t(live));
    if (nrms) out.hnrm.resize(4 * size_t(live));
    if (mats) out.material.resize(live);
    out.uv.assign(s.uv.begin(), s.uv.end());
    out.nrm.assign(s.nrm.begin(), s.nrm.end());
    for (uint32_t f = 0; f < m; ++f) {
        if (fmap[f] == kInvalid) continue;
        const uint32_t of = fmap[f];
        for (uint32_t c = 0; c < 4; ++c) {
            const uint32_t h = 4 * f + c, oh = 4 * of + c, v = s.he_vert[h];
            if (cut[v]) {
                const Vec3f a = s.v_pos[v], b = g.v_pos[gid[v]];
                if (a.x != b.x || a.y != b.y || a.z != b.z) {
                    out.status = Status::error(ErrorKind::internal, "block: a locked vertex moved");
                    return;
                }
                out.vref[oh] = gid[v];
            } else {
                if (vnew[v] == kInvalid) {
                    vnew[v] = uint32_t(out.pos.size());
                    out.pos.push_back(s.v_pos[v]);
                    out.vflags.push_back(uint8_t(s.v_flags[v] & kKeepFlags));
                    if (carry) out.quadric.push_back(s.v_quadric[v]);
                }
                out.vref[oh] = kNew | vnew[v];
            }
            const uint32_t t = s.he_twin[h];
            if (t == kInvalid || (t >> 2) < m) {
                out.twin[oh] = t == kInvalid ? kInvalid : 4 * fmap[t >> 2] + (t & 3);
            } else {  // across a cut edge into the halo: paired with the other block's side when assembled
                out.twin[oh] = kInvalid;
                const uint32_t w = s.he_vert[he_next(h)];
                out.cuts.push_back({edge_key(gid[v], gid[w]), oh});
            }
            if (flags) out.hflags[oh] = s.he_flags[h];
            if (uvs) out.huv[oh] = s.he_uv[h];
            if (nrms) out.hnrm[oh] = s.he_nrm[h];
        }
        if (mats) out.material[of] = s.f_material[f];
    }
}

// Appends the blocks' survivors to the next store, vertices numbered in order of first use.
struct Assembler {
    const QuadStore& g;
    QuadStore& next;
    Column<uint32_t>& gmap;  // global vertex -> next vertex
    bool carry;              // quadrics carried: next.v_quadric gets one per vertex
    std::vector<std::pair<uint64_t, uint32_t>> cuts;

    void append(const BlockOut& b) {
        const uint32_t fbase = next.num_faces();
        const uint32_t uvbase = uint32_t(next.uv.size()), nbase = uint32_t(next.nrm.size());
        for (const Vec2f& t : b.uv) next.uv.push_back(t);
        for (const Vec3f& n : b.nrm) next.nrm.push_back(n);
        std::vector<uint32_t> nmap(b.pos.size(), kInvalid);
        const size_t nq = b.vref.size() / 4;
        for (size_t oh = 0; oh < b.vref.size(); ++oh) {
            const uint32_t r = b.vref[oh];
            uint32_t v;
            if (r & kNew) {
                uint32_t& m = nmap[r & ~kNew];
                if (m == kInvalid) {
                    m = next.num_vertices();
                    next.v_pos.push_back(b.pos[r & ~kNew]);
                    next.v_flags.push_back(b.vflags[r & ~kNew]);
                    next.v_out.push_back(kInvalid);
                    if (carry) next.v_quadric.push_back(b.quadric[r & ~kNew]);
                }
                v = m;
            } else {
                uint32_t& m = gmap[r];
                if (m == kInvalid) {
                    m = next.num_vertices();
                    next.v_pos.push_back(g.v_pos[r]);
                    next.v_flags.push_back(uint8_t(g.v_flags[r] & kKeepFlags));
                    next.v_out.push_back(kInvalid);
                    if (carry) next.v_quadric.push_back(g.v_quadric[r]);
                }
                v = m;
            }
            next.he_vert.push_back(v);
            next.he_twin.push_back(b.twin[oh] == kInvalid ? kInvalid : 4 * fbase + b.twin[oh]);
            if (!b.hflags.empty()) next.he_flags.push_back(b.hflags[oh]);
            if (!b.huv.empty()) next.he_uv.push_back(b.huv[oh] == kInvalid ? kInvalid : uvbase + b.huv[oh]);
            if (!b.hnrm.empty()) next.he_nrm.push_back(b.hnrm[oh] == kInvalid ? kInvalid : nbase + b.hnrm[oh]);
        }
        for (size_t q = 0; q < nq && !b.material.empty(); ++q) next.f_material.push_back(b.material[q]);
        for (const auto& c : b.cuts) cuts.push_back({c.first, 4 * fbase + c.second});
    }

    Status finish() {
        std::sort(cuts.begin(), cuts.end());
        for (size_t i = 0; i < cuts.size(); i += 2) {
            if (i + 1 >= cuts.size() || cuts[i + 1].first != cuts[i].first ||
                (i + 2 < cuts.size() && cuts[i + 2].first == cuts[i].first))
                return Status::error(ErrorKind::internal, "block pass: a cut edge does not pair up across blocks");
            next.he_twin[cuts[i].second] = cuts[i + 1].second;
            next.he_twin[cuts[i + 1].second] = cuts[i].second;
        }
        next.live_faces = next.num_faces();
        next.live_vertices = next.num_vertices();
        next.materials = g.materials;
        next.material_library = g.material_library;
        next.rebuild_vertex_links();
        return Status::ok();
    }
};

// Block ends for a pass over n faces: pass 1 cuts every `size`; later passes cut at the middle of the
// previous pass's blocks (so the old borders fall inside the new blocks), as far as `size` allows.
std::vector<uint32_t> block_ends(uint32_t n, uint32_t size, const std::vector<uint32_t>& prev_ends) {
    std::vector<uint32_t> mids;
    uint32_t start = 0;
    for (uint32_t e : prev_ends) {
        mids.push_back(start + (e - start) / 2);
        start = e;
    }
    std::vector<uint32_t> ends;
    uint32_t at = 0;
    size_t mi = 0;
    while (at < n) {
        if (n - at <= size) {
            ends.push_back(n);
            break;
        }
        uint32_t cut = 0;
        while (mi < mids.size() && mids[mi] <= at + size) {
            if (mids[mi] > at) cut = mids[mi];
            ++mi;
        }
        if (cut == 0) cut = at + size;
        ends.push_back(cut);
        at = cut;
    }
    return ends;
}

// Block ends (face indices of a store, ascending) moved onto the positions of its live faces, given the
// old-to-new face map (kInvalid for a dead face) and the live count: an end goes to the new index of the
// first live face at or after it (the live count past the last), ends that would leave an empty block
// go, and the last end is the live count.
void move_ends(std::vector<uint32_t>& ends, const Column<uint32_t>& map, uint32_t live) {
    std::vector<uint32_t> moved;
    auto add = [&](uint32_t p) {
        if (p > 0 && (moved.empty() || moved.back() < p)) moved.push_back(p);
    };
    const size_t nf = map.size();
    for (uint32_t e : ends) {
        size_t f = e;
        while (f < nf && map[f] == kInvalid) ++f;
        add(f < nf ? map[f] : live);
    }
    add(live);
    ends.swap(moved);
}

WorkingSetInput level_input(const QuadStore& s, double ratio) {
    WorkingSetInput wi;
    wi.quads = s.live_faces;
    wi.vertices = s.live_vertices;
    wi.uvs = !s.he_uv.empty();
    wi.normals = !s.he_nrm.empty();
    wi.ratio = ratio;
    return wi;
}

void add_ops(OpCounts& a, const OpCounts& b) {
    a.polychord += b.polychord;
    a.quad += b.quad;
    a.doublet += b.doublet;
    a.polychord_quads += b.polychord_quads;
    a.edge_rotations += b.edge_rotations;
    a.vertex_rotations += b.vertex_rotations;
    a.feature_turns += b.feature_turns;
}

void add_rejects(RejectCounts& a, const RejectCounts& b) {
    for (size_t r = 0; r < size_t(Reject::count); ++r) {
        a.polychord[r] += b.polychord[r];
        a.quad[r] += b.quad[r];
        a.doublet[r] += b.doublet[r];
        a.feature_turn[r] += b.feature_turn[r];
        a.rotation[r] += b.rotation[r];
    }
    a.over_max_error += b.over_max_error;
    a.overshoot += b.overshoot;
    a.polychord_ineligible += b.polychord_ineligible;
}

}  // namespace

uint64_t block_bytes_per_quad(bool uvs, bool normals, bool carried_quadrics) {
    // A block of q quads has about q vertices (a quad mesh has V ~ F, plus the border).
    WorkingSetInput wi;
    wi.quads = 1u << 20;
    wi.vertices = wi.quads + wi.quads / 8;
    wi.uvs = uvs;
    wi.normals = normals;
    const WorkingSet w = in_core_working_set(wi);
    // A block's run has two peaks (run_block): simplify() (the sub-store, its quadrics, queues and scratch,
    // each vertex's global id and cut mark; the id map's slots are freed after the copy, before simplify()
    // starts) and the survivors (the sub-store without queues, and without quadrics unless they are carried,
    // beside the BlockOut). A finished block's BlockOut waits for its batch beside the others' runs, and it is
    // smaller than either peak: the blocks of a batch together stay under concurrency times the larger peak.
    // (Before session 12 the three were added up: 193 B a quad against 120 now. Measured, RssAnon polled:
    // two blocks of 489,335 quads on dragon_split1 peaked at 118 MB, 120 B a block quad, with the fixed mmap
    // threshold of block_simplify; a block alone 100 B a quad in simplify(), 94 B with its survivors.)
    const uint64_t per_vertex = 4 + 1;  // global id, cut mark
    const uint64_t copy = w.store + wi.vertices * (per_vertex + 18);  // + the IdMap's 16 B slots, 1.25 a quad
    const uint64_t run = w.store + w.quadrics + w.queues + w.scratch + wi.vertices * per_vertex;
    const uint64_t out = 4 * (4 + 4 + 1) + (uvs ? 16 + 8 : 0) + (normals ? 16 + 12 : 0) + 16 +
                         (carried_quadrics ? sizeof(Quadric) : 0);  // survivors (and a carried quadric each)
    const uint64_t survivors = w.store + (carried_quadrics ? w.quadrics : 0) + wi.vertices * per_vertex +
                               wi.quads * (out + 8);  // + the survivor face and vertex maps
    return std::max({copy, run, survivors}) / wi.quads;
}

uint64_t block_fixed_bytes(const WorkingSetInput& in, bool file_backed) {
    // The process (memory_budget.h kProcessBytes: code, libraries, TBB, the allocator's slack; the cut-edge
    // list of a pass fits in it too).
    if (file_backed) return kProcessBytes;
    // Without scratch files the pass maps (Morton pairs, rank, order, vertex map) and the next store are
    // in anonymous memory too.
    const WorkingSet w = in_core_working_set(in);
    return w.store + in.quads * (16 + 4 + 4) + in.vertices * 4 + kProcessBytes;
}

uint32_t block_quads_for_budget(uint64_t budget, const WorkingSetInput& in, const BlockSettings& settings) {
    const uint64_t fixed = block_fixed_bytes(in, !settings.scratch_dir.empty());
    if (budget <= fixed) return 0;
    const uint64_t per =
        block_bytes_per_quad(in.uvs, in.normals, settings.quadrics_may_reach_blocks()) * std::max(1u, settings.concurrency);
    const uint64_t avail = budget - fixed;
    const uint64_t q = (avail - avail / kPageCacheShare) / per;
    if (q < settings.min_block_quads) return 0;
    return uint32_t(std::min<uint64_t>(q, 1u << 30));
}

uint64_t block_minimum_budget(const WorkingSetInput& in, const BlockSettings& settings) {
    const uint64_t blocks = uint64_t(std::max(1u, settings.concurrency)) * settings.min_block_quads *
                            block_bytes_per_quad(in.uvs, in.normals, settings.quadrics_may_reach_blocks());
    // The least room r with r - r / kPageCacheShare >= blocks: r = 8k + j (j < 8) leaves 7k + j, so the
    // least k with blocks - 7k <= 7, and j = blocks - 7k (blocks = 7m gives 8m - 1, not 8m).
    const uint64_t s = kPageCacheShare - 1;
    const uint64_t k = blocks > s ? (blocks - 1) / s : 0;
    const uint64_t room = kPageCacheShare * k + (blocks - s * k);
    const uint64_t need = block_fixed_bytes(in, !settings.scratch_dir.empty()) + room;
    return std::min(need, in_core_working_set(in).total());
}

Status block_simplify(QuadStore& store, const SimplifySettings& settings, const BlockSettings& bs,
                      const LevelSink& sink, BlockResult& result) {
    const Clock::time_point t0 = Clock::now();
    result = BlockResult{};
    result.input_quads = store.live_faces;
    if (settings.target_quads.empty() && !(settings.target_ratio > 0 && settings.target_ratio < 1))
        return Status::error(ErrorKind::usage, "simplify: the target ratio must be in (0, 1)");
    const std::vector<uint32_t> targets = level_targets(settings, store.live_faces);
    // What came before (stream_ingest's sort runs, up to half the budget) was freed, but glibc keeps freed
    // heap resident: give it back before the blocks are sized against the budget beside it (the 10.5M
    // split under memcap 128M: 31 MB anonymous from the ingest, then 2 blocks of 304,250 quads, and the
    // cgroup's OOM killer at the first block pass, session 11).
    malloc_trim(0);
    const QuadricFrame frame = compute_quadric_frame(store);
    const double diag = frame.scale;
    // The input's area in that frame, for the levels' mean edges in the rotation rule (simplify.h
    // rotation_check_below_edge), as simplify() takes its input's for all its levels: each level's blocks
    // and seam sweep (level_settings below) and the in-core phase (rotation_area).
    const double area = frame_area(store, frame);
    // The whole model's frame for every simplification of the run (blocks, global rounds, in core), and
    // the input's quadrics carried across the passes (see BlockSettings::carry_quadrics).
    // run_cfg.given_quadrics says whether they are carried still (drop_carried below). Carry::rounds_levels on
    // a store not in a locality order yet drops them in pass 1 before any use: then they are not computed
    // at all, and the blocks are sized without them from the start (`sized`).
    SimplifySettings run_cfg = settings;
    BlockSettings sized = bs;
    if (bs.carry_quadrics == BlockSettings::Carry::rounds_levels && !bs.presorted)
        sized.carry_quadrics = BlockSettings::Carry::off;
    run_cfg.given_frame = bs.global_frame || bs.carry_quadrics != BlockSettings::Carry::off;
    run_cfg.frame = frame;
    run_cfg.given_quadrics = sized.carry_quadrics != BlockSettings::Carry::off;
    if (run_cfg.given_quadrics) compute_vertex_quadrics(store, frame, settings.quadric);
    // The settings a level's blocks and seam sweep run with: the rotations' check decided once for the
    // level, by its mean edge from the input's area and its target (simplify.h rotation_check_below_edge),
    // not by each block's share of each pass's target (a level's first passes have smaller shares, so
    // finer edges).
    auto level_settings = [&](uint32_t target) {
        SimplifySettings c = run_cfg;
        const double edge = level_edge(area, target);
        c.improve = level_improve(run_cfg, edge);
        c.rotation_check_below_edge = std::numeric_limits<double>::infinity();  // decided: improve as it is
        spdlog::debug("block level (target {}): mean edge {:.6f} of the diagonal, rotation check {}", target, edge,
                      c.improve.max_deviation > 0 ? "on" : "off");
        return c;
    };

    // The whole process's footprint (in_core_working_set counts the process itself too) against the budget:
    // the in-core phase runs on the mapped store, so its working set must fit or every page fault evicts a
    // page still needed (the run under memcap 32M at --memory 32M thrashed from 163k quads when the 16 MiB
    // of the process were left out).
    auto fits = [&](const QuadStore& s) {
        return bs.budget == 0 || in_core_working_set(level_input(s, settings.target_ratio)).total() <= bs.budget;
    };
    uint32_t block_size = bs.block_quads;
    if (!fits(store) && block_size == 0) {
        const WorkingSetInput wi = level_input(store, settings.target_ratio);
        block_size = block_quads_for_budget(bs.budget, wi, sized);
        if (block_size == 0)
            return Status::error(ErrorKind::budget, "--memory " + format_size(bs.budget) +
                                                        " is below the minimum working set of the block path, " +
                                                        format_size(block_minimum_budget(wi, sized)) + " for " +
                                                        std::to_string(wi.quads) + " quads");
    }
    // Blocks will run: a fixed mmap threshold, so that their large vectors are mapped and unmapped when
    // freed. With glibc's sliding threshold (raised to the size of every mapped block freed) they came from
    // the heap, whose freed room stays resident: two blocks of 489,335 quads peaked at 150 MB anonymous
    // against 118 MB with the threshold fixed, and the id map's slots, freed after the copy, were not given
    // back at all. (Not on the mapped path, which runs no blocks: there it only costs page faults.)
    if (!fits(store)) mallopt(M_MMAP_THRESHOLD, 256 << 10);
    const uint32_t conc = std::max(1u, bs.concurrency);
    // The cost threshold for small blocks only (BlockSettings::threshold_below_block_quads).
    bool cost_threshold = bs.cost_threshold && block_size < bs.threshold_below_block_quads;

    size_t ti = 0;
    OpCounts ops;
    RejectCounts rejects;
    double error = 0;
    uint32_t pass = 0, level_passes = 0, level_start_quads = store.live_faces;
    bool level_rounds_alone = false;  // a pass of this level ran the global rounds alone (no blocks)
    bool rounds_on = bs.global_polychords;  // the global poly-chord rounds, until they stop paying (below)
    bool ordered = bs.presorted;            // the store is in a locality order (after the first Morton sort)
    std::vector<uint32_t> prev_ends;
    Clock::time_point level_t0 = Clock::now();
    std::string prev_dir;
    auto remove_dir = [](const std::string& d) {
        if (d.empty()) return;
        std::error_code ec;
        std::filesystem::remove_all(d, ec);
    };

    while (ti < targets.size() && !fits(store)) {
        const uint32_t n = store.live_faces, target = targets[ti];
        if (n <= target) {  // already there (explicit targets above the input): a level as it is
            LevelInfo info;
            info.index = uint32_t(result.levels.size() + 1);
            info.target = target;
            info.quads = n;
            info.reached = true;
            info.error = error;
            info.ops = ops;
            info.rejects = rejects;
            info.total_seconds = seconds_since(t0);
            result.levels.push_back(info);
            ++result.block_levels;
            if (sink) sink(store, info);
            ++ti;
            level_passes = 0;
            level_rounds_alone = false;
            level_start_quads = n;
            continue;
        }
        // The pass target: geometric steps from the level's start to its target.
        ++level_passes;
        uint32_t pass_target = target;
        if (level_passes < bs.passes_per_level)
            pass_target = uint32_t(std::max<double>(
                target, std::round(level_start_quads * std::pow(double(target) / level_start_quads,
                                                                double(level_passes) / bs.passes_per_level))));
        ++pass;
        const Clock::time_point pt = Clock::now();

        // Pass order: Morton order of the centroids on the first pass, storage order after.
        std::string dir;
        if (!bs.scratch_dir.empty()) {
            dir = bs.scratch_dir + "/pass" + std::to_string(pass);
            std::error_code ec;
            std::filesystem::create_directories(dir, ec);
            if (ec) return Status::io(dir + ": cannot create the scratch directory: " + ec.message());
        }
        // In a level that no pass of the rounds alone began, the carried quadrics go for good as soon as a
        // pass must run blocks (BlockSettings::Carry::rounds_levels): its blocks, the later rounds and the
        // in-core phase derive theirs, and the blocks grow by the quadrics' bytes. This pass cannot be the
        // rounds' alone when the store is not in a locality order yet or when it is the level's last.
        auto drop_carried = [&] {
            if (!run_cfg.given_quadrics || bs.carry_quadrics != BlockSettings::Carry::rounds_levels ||
                level_rounds_alone)
                return;
            run_cfg.given_quadrics = false;
            store.v_quadric = Column<Quadric>();
            spdlog::info("block pass {}: the carried quadrics dropped (a level that blocks begin): blocks, rounds and "
                         "the in-core phase derive theirs from the current surface", pass);
            if (bs.block_quads != 0) return;
            BlockSettings without = bs;
            without.carry_quadrics = BlockSettings::Carry::off;
            const uint32_t q = block_quads_for_budget(bs.budget, level_input(store, settings.target_ratio), without);
            if (q > block_size) {
                block_size = q;
                cost_threshold = bs.cost_threshold && block_size < bs.threshold_below_block_quads;
            }
        };
        if (!ordered || level_passes >= bs.passes_per_level) drop_carried();
        // The global poly-chord rounds (global_polychord.h) over the whole store, before its blocks.
        BlockPassInfo pi;
        advise_random(store);  // the chord walks fault pages one by one too (no 8 MiB readahead per fault)
        if (rounds_on && settings.polychords) {
            GlobalPolychordSettings gs;
            gs.target = pass_target;
            gs.level_target = target;
            gs.max_rounds = bs.global_polychord_rounds;
            gs.error_steps = bs.global_polychord_error_steps;
            gs.scratch_dir = dir;
            gs.max_chord_quads = block_size;  // 0 (no blocks: the store fits) leaves chords uncapped
            // No block is in memory during the rounds: most of the budget is page cache; a quarter of it
            // (above the process) is read ahead of the sweeps.
            gs.prefetch_bytes = bs.budget > kProcessBytes ? (bs.budget - kProcessBytes) / 4 : 0;
            if (bs.global_polychord_stripes && bs.budget > kProcessBytes) gs.sweep_bytes = (bs.budget - kProcessBytes) / 2;
            gs.sync_units = bs.global_polychord_sync_units;
            gs.doublet_loss = bs.global_polychord_doublet_loss;
            GlobalPolychordResult gr;
            if (Status s = global_polychord_pass(store, run_cfg, gs, gr); !s) return s;
            add_ops(ops, gr.ops);
            if (diag > 0) error = std::max(error, gr.max_eq * gr.diagonal / diag);
            pi.global_chords = uint32_t(gr.ops.polychord);
            pi.global_chord_quads = uint32_t(n - store.live_faces);
            pi.global_seconds = gr.seconds;
            spdlog::info("block pass {}: global poly-chords: {} collapsed ({} quads, {} doublets) in {} rounds, {} "
                         "candidates in {} buckets ({} sweeps, {} write-backs), {} conflicts, {} refused for their doublets' loss, {:.2f} s (scans {:.2f} s; walks {} quads, "
                         "traces {}, longest chord {}; major faults {} in the scans, {} in the collapses)",
                         pass, gr.ops.polychord, n - store.live_faces, gr.ops.doublet, gr.rounds, gr.candidates,
                         gr.buckets, gr.chunks, gr.syncs, gr.conflicts, gr.doublet_loss_refused, gr.seconds, gr.scan_seconds, gr.walk_steps, gr.trace_steps,
                         gr.longest, gr.scan_faults, gr.collapse_faults);
            // Rounds that take under 1 % of the pass's quads (a model whose long chords are not eligible, as
            // the dragon's) cost a scan of the whole store for little: none in the later passes.
            if (uint64_t(n - store.live_faces) * 100 < uint64_t(n)) {
                rounds_on = false;
                spdlog::info("block pass {}: global poly-chords took under 1 % of the quads: off for the later passes", pass);
            }
            if (bs.check) {
                if (Status s = validate(store); !s)
                    return Status::error(ErrorKind::internal,
                                         "global poly-chords before pass " + std::to_string(pass) + ": " + s.message());
            }
        }
        // The rounds met the pass target short of the level's: no blocks in this pass. They would remove
        // nothing and only rewrite the store through their sub-stores (dragon split three times at 128M:
        // 397 of 537 s of blocks); the store is compacted in place instead, one sequential sweep (the next
        // rounds on a store with its tombstones took 2.3x as long on the split twice), the previous block
        // ends moved with it. A level's last pass always runs its blocks.
        // Met: to within 0.1 % of the pass's step. The rounds can end a few quads short, when only chords
        // longer than what is left qualify (the third dragon split's pass 2: 3 quads, and its blocks then read
        // and rewrote the whole store for them); 2 % moved spot's 1/16 in six blocks by -2.7 points.
        const bool met = uint64_t(store.live_faces) <= pass_target + uint64_t(n - pass_target) / 1000;
        if (pi.global_chords > 0 && ordered && met && store.live_faces > target && level_passes < bs.passes_per_level &&
            !fits(store)) {
            {
                Column<uint32_t> fmap;
                advise(store, MADV_SEQUENTIAL);
                if (Status s = store.compact(dir, fmap); !s) return s;
                // (none before the first blocks: the next pass cuts as a first pass does)
                if (!prev_ends.empty()) move_ends(prev_ends, fmap, store.live_faces);
                if (bs.check) {
                    if (Status s = validate(store); !s)
                        return Status::error(ErrorKind::internal, "compaction after pass " + std::to_string(pass) + ": " + s.message());
                }
            }
            pi.pass = pass;
            pi.target = pass_target;
            pi.quads_before = n;
            pi.quads_after = store.live_faces;
            pi.seconds = seconds_since(pt);
            result.passes.push_back(pi);
            level_rounds_alone = true;
            spdlog::info("block pass {}: {} -> {} quads (target {}) by the global poly-chords alone, no blocks (compacted), {:.2f} s",
                         pass, n, store.live_faces, pass_target, pi.seconds);
            remove_dir(dir);
            continue;
        }
        // Blocks run. In a level that no pass of the rounds alone began, the carried quadrics go (above).
        drop_carried();
        const SimplifySettings level_cfg = level_settings(target);  // after drop_carried (run_cfg's quadrics)
        const uint32_t nb_quads = store.live_faces;  // what the blocks share
        Column<uint32_t> order, rank;
        PassOrder po;
        if (!ordered) {
            ordered = true;
            const uint32_t nf = store.num_faces();
            Vec3d lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
            for (uint32_t v = 0; v < store.num_vertices(); ++v) {
                if (store.vertex_dead(v)) continue;
                const Vec3d p = to_d(store.v_pos[v]);
                lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
                hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
            }
            const MortonFrame frame = morton_frame(lo, hi);
            Column<MortonFace> keys;
            if (!dir.empty()) {
                if (Status s = keys.create_file(dir + "/morton.col", 0, "morton"); !s) return s;
            }
            keys.reserve(store.live_faces);
            for (uint32_t f = 0; f < nf; ++f) {
                if (store.face_dead(f)) continue;
                Vec3d c{0, 0, 0};
                for (uint32_t k = 0; k < 4; ++k) c = c + to_d(store.v_pos[store.he_vert[4 * f + k]]);
                keys.push_back({morton_code(frame, c * 0.25), f});
            }
            tbb::parallel_sort(keys.begin(), keys.end());
            if (Status s = scratch_column(order, dir, "order", keys.size(), 0u); !s) return s;
            if (Status s = scratch_column(rank, dir, "rank", nf, kInvalid); !s) return s;
            for (uint32_t i = 0; i < keys.size(); ++i) {
                order[i] = keys[i].face;
                rank[keys[i].face] = i;
            }
            keys = Column<MortonFace>();
            if (!dir.empty()) std::filesystem::remove(dir + "/morton.col");
            po.order = &order;
            po.rank = &rank;
            prev_ends.clear();
        } else if (store.num_faces() != store.live_faces) {
            // The global rounds (of this pass or of passes without blocks) left tombstones: the live faces in
            // storage order (the locality order the passes keep), the previous block ends moved onto the live
            // positions.
            const uint32_t nf = store.num_faces();
            if (Status s = scratch_column(order, dir, "order", nb_quads, 0u); !s) return s;
            if (Status s = scratch_column(rank, dir, "rank", nf, kInvalid); !s) return s;
            uint32_t i = 0;
            for (uint32_t f = 0; f < nf; ++f) {
                if (store.face_dead(f)) continue;
                order[i] = f;
                rank[f] = i;
                ++i;
            }
            move_ends(prev_ends, rank, i);
            po.order = &order;
            po.rank = &rank;
        }

        // Blocks.
        advise_random(store);
        const std::vector<uint32_t> ends = block_ends(nb_quads, block_size, prev_ends);
        const uint32_t nb = uint32_t(ends.size());
        // Each block's share of the pass target: by its surface area (BlockSettings::area_shares), else by its
        // quads. Summed in pass order, block by block (the same sums for any thread count).
        std::vector<double> weight(nb, 0.0);
        double total_weight = 0;
        for (uint32_t b = 0, i = 0; b < nb; ++b) {
            double w = 0;
            for (; i < ends[b]; ++i) {
                if (!bs.area_shares) {
                    w += 1;
                    continue;
                }
                if (i % kReadAhead == 0) read_ahead(store, po, i + kReadAhead, std::min(nb_quads, i + 2 * kReadAhead));
                const uint32_t* q = &store.he_vert[4 * size_t(po.face(i))];
                const Vec3d d1 = to_d(store.v_pos[q[2]]) - to_d(store.v_pos[q[0]]),
                            d2 = to_d(store.v_pos[q[3]]) - to_d(store.v_pos[q[1]]);
                w += 0.5 * norm(cross(d1, d2));
            }
            weight[b] = w;
            total_weight += w;
        }
        if (!(total_weight > 0)) {  // a degenerate surface: by quads
            for (uint32_t b = 0; b < nb; ++b) weight[b] = double(ends[b] - (b ? ends[b - 1] : 0));
            total_weight = nb_quads;
        }
        // One density rho for all blocks, share_b = min(quads_b, rho weight_b), such that the shares add up
        // to the pass target (bisection; no block is asked to grow).
        auto block_quads_of = [&](uint32_t b) { return double(ends[b] - (b ? ends[b - 1] : 0)); };
        auto shares_at = [&](double rho) {
            double sum = 0;
            for (uint32_t b = 0; b < nb; ++b) sum += std::min(block_quads_of(b), rho * weight[b]);
            return sum;
        };
        double rho_lo = 0, rho_hi = double(pass_target) / total_weight;
        while (shares_at(rho_hi) < double(pass_target) && rho_hi < 1e300) rho_hi *= 2;
        for (int it = 0; it < 100; ++it) {
            const double mid = 0.5 * (rho_lo + rho_hi);
            (shares_at(mid) < double(pass_target) ? rho_lo : rho_hi) = mid;
        }
        const double rho = rho_hi;
        QuadStore next;
        if (Status s = next.init(StoreBacking{dir}); !s) return s;
        Column<uint32_t> gmap;
        if (Status s = scratch_column(gmap, dir, "gmap", store.num_vertices(), kInvalid); !s) return s;
        advise_random(gmap);
        Assembler as{store, next, gmap, run_cfg.given_quadrics, {}};
        pi.pass = pass;
        pi.target = pass_target;
        pi.blocks = nb;
        pi.block_quads = block_size;
        pi.offset = ends.empty() ? 0 : ends[0];
        pi.quads_before = n;
        // Rounded down, so that the shares add up to at most the pass target.
        // (rho converges from above: the bisection's last bits do not move a share down by one)
        auto share_of = [&](uint32_t b) {
            return uint32_t(std::max<double>(1, std::min<double>(block_quads_of(b), std::floor(rho * weight[b] + 1e-6))));
        };
        // (off again below when the sampled blocks have nothing to remove)
        bool threshold = cost_threshold;
        auto job_of = [&](uint32_t b, double key_limit) {
            BlockJob job;
            job.share = share_of(b);
            if (threshold) job.floor = std::max(1u, uint32_t(std::floor(job.share * bs.threshold_floor)));
            job.key_limit = key_limit;
            return job;
        };
        // The cost threshold (BlockSettings::cost_threshold): trial runs of every threshold_sample-th block
        // (every block in a level's last pass) record their keys; the pass's key limit is the least key at
        // which the sampled blocks, each stopped there, remove what their shares would.
        double key_limit = HUGE_VAL;
        uint32_t tie_block = kInvalid, tie_stop = 0;
        auto limit_of = [&](uint32_t b) {
            return b <= tie_block ? key_limit : double(std::nextafter(float(key_limit), -HUGE_VALF));
        };
        if (cost_threshold) {
            // (at least threshold_min_sample blocks, or all, so that a pass of few blocks does not take its key
            // from one or two)
            const uint32_t stride = pass_target == target ? 1u : std::max(1u, std::min(bs.threshold_sample, nb / std::max(1u, bs.threshold_min_sample)));
            std::vector<uint32_t> sample;
            double need = 0;  // what the sampled blocks' shares remove
            for (uint32_t b = 0; b < nb; b += stride)
                if (job_of(b, HUGE_VAL).floor < block_quads_of(b)) {  // it simplifies
                    sample.push_back(b);
                    need += block_quads_of(b) - share_of(b);
                }
            // Sampled blocks already at their shares (the global rounds met the pass target, or the sample
            // missed the blocks that are not): no key to learn and no trial to run, the pass runs on shares.
            if (need <= 0) {
                threshold = false;
                sample.clear();
            }
            struct Step {
                double key;
                uint32_t block, quads;  // the block removes `quads` more once its limit reaches key
                bool operator<(const Step& o) const { return key < o.key || (key == o.key && block < o.block); }
            };
            std::vector<Step> steps;
            for (size_t i0 = 0; i0 < sample.size(); i0 += conc) {
                const size_t i1 = std::min(sample.size(), i0 + conc);
                std::vector<BlockOut> outs(i1 - i0);
                tbb::parallel_for(i0, i1, [&](size_t i) {
                    const uint32_t b = sample[i];
                    BlockJob job = job_of(b, HUGE_VAL);
                    job.trail = job.trial = true;
                    run_block(store, po, b == 0 ? 0 : ends[b - 1], ends[b], job, level_cfg, bs, diag, outs[i - i0]);
                });
                for (size_t i = i0; i < i1; ++i) {
                    const BlockOut& o = outs[i - i0];
                    if (!o.status) return o.status;
                    for (size_t k = 0; k + 1 < o.trail.size(); ++k)
                        steps.push_back({o.trail[k].first, sample[i], o.trail[k + 1].second - o.trail[k].second});
                    result.peak_block_bytes = std::max(result.peak_block_bytes, o.bytes);
                }
            }
            // Steps in key order, ties by block: the limit is the key of the step that reaches the need; blocks
            // after that step's block stop just below it (keys are floats: many collapses share one).
            // When every block is sampled (a level's last pass, or a pass of under 2 threshold_min_sample
            // blocks) the tie block
            // can stop inside its step at exactly the quads still needed: the pass lands on its target (a
            // step can hold hundreds of collapses under one float key).
            std::sort(steps.begin(), steps.end());
            double removed = 0;
            std::vector<uint32_t> removed_by(nb, 0);
            for (const Step& st : steps) {
                removed += st.quads;
                removed_by[st.block] += st.quads;
                if (removed >= need) {
                    key_limit = st.key;
                    tie_block = st.block;
                    if (stride == 1)
                        tie_stop = block_quads_of(st.block) - (removed_by[st.block] - uint32_t(removed - need));
                    break;
                }
            }
            pi.key_limit = key_limit;
            pi.sampled_blocks = uint32_t(sample.size());
            spdlog::info("block pass {}: key limit {:.6f} (ties up to block {}) from {} sampled blocks: {} of the {} quads "
                         "their shares remove", pass, key_limit, tie_block, sample.size(), uint64_t(removed), uint64_t(need));
        }
        std::vector<uint32_t> new_ends;
        for (uint32_t b0 = 0; b0 < nb; b0 += conc) {
            const uint32_t b1 = std::min(nb, b0 + conc);
            std::vector<BlockOut> outs(b1 - b0);
            tbb::parallel_for(b0, b1, [&](uint32_t b) {
                const uint32_t lo = b == 0 ? 0 : ends[b - 1], hi = ends[b];
                BlockJob job = job_of(b, limit_of(b));
                // The tie block runs to its stop without the limit: its collapses up to there are those of
                // its trial (all within the tie step's key), and where simplify() refuses a poly-chord that
                // would pass the stop it takes the next collapses instead of ending the run short.
                if (b == tie_block && tie_stop) job.stop_at = tie_stop, job.key_limit = HUGE_VAL;
                run_block(store, po, lo, hi, job, level_cfg, bs, diag, outs[b - b0]);
            });
            for (BlockOut& o : outs) {
                if (!o.status) return o.status;
                as.append(o);
                new_ends.push_back(next.num_faces());
                if (!o.sr.levels.empty()) {
                    add_ops(ops, o.sr.levels.back().ops);
                    add_rejects(rejects, o.sr.levels.back().rejects);
                }
                error = std::max(error, o.error);
                pi.locked_vertices += o.locked;
                result.peak_block_bytes = std::max(result.peak_block_bytes, o.bytes);
                o = BlockOut();
            }
            if (bs.progress) bs.progress(pass, b1, nb, ends[b1 - 1]);
            // Mapped pages written by the pass are dirty until written back, and a memory cgroup (memcap)
            // reclaims only clean ones: flush them after every batch, so that the pages still to be read keep
            // their room (every fourth batch before session 11: at 128M two blocks of 304,250 quads are 123 MB
            // of anonymous memory, and four batches of survivors about 50 MB of dirty pages beside them).
            if (!dir.empty()) {
                for (Status st : {next.he_vert.sync(), next.he_twin.sync(), next.v_pos.sync(), next.v_flags.sync(),
                                  next.v_out.sync(), gmap.sync()})
                    if (!st) return st;
                if (run_cfg.given_quadrics)
                    if (Status st = next.v_quadric.sync(); !st) return st;
            }
        }
        if (Status s = as.finish(); !s) return s;
        gmap = Column<uint32_t>();
        order = Column<uint32_t>();
        rank = Column<uint32_t>();
        if (bs.check) {
            if (Status s = validate(next); !s)
                return Status::error(ErrorKind::internal, "block pass " + std::to_string(pass) + ": " + s.message());
        }
        store = std::move(next);
        remove_dir(prev_dir);
        prev_dir = dir;
        prev_ends = new_ends;
        pi.quads_after = store.live_faces;
        pi.seconds = seconds_since(pt);
        result.passes.push_back(pi);
        spdlog::info("block pass {}: {} -> {} quads (target {}) in {} blocks of up to {} quads, {:.2f} s", pass, n,
                     store.live_faces, pass_target, nb, block_size, pi.seconds);

        const bool stuck = double(n - store.live_faces) < bs.min_pass_progress * n;
        const bool reached = store.live_faces <= target;
        const bool hand_over = reached || ((stuck || level_passes >= bs.max_passes) && !fits(store));
        if (hand_over) {
            // The seams (BlockSettings::improve_seams): the rotations the pass's blocks refused at their
            // locked borders, in one sweep over the whole store, before the level is handed over.
            if (settings.improve_levels && bs.improve_seams) {
                const Clock::time_point st = Clock::now();
                OpScratch sc;
                Touched touched;
                ValenceImproveStats vs;
                // The rotation check as the level's blocks had it (level_settings).
                ValenceImproveSettings is = level_settings(target).improve;
                is.pair_moves = false;  // as in the blocks (run_block)
                const uint64_t rot = improve_valences_all(store, is, sc, touched, &vs);
                ops.edge_rotations += vs.edge_rotations;
                ops.vertex_rotations += vs.vertex_rotations;
                for (size_t r = 0; r < size_t(Reject::count); ++r) rejects.rotation[r] += vs.refused[r];
                result.passes.back().seam_rotations = uint32_t(rot);
                result.passes.back().seam_seconds = seconds_since(st);
                spdlog::info("block pass {}: {} rotations over the seams, {:.2f} s", pass, rot, seconds_since(st));
                if (bs.check) {
                    if (Status s = validate(store); !s)
                        return Status::error(ErrorKind::internal, "seam rotations after pass " + std::to_string(pass) +
                                                                      ": " + s.message());
                }
            }
            LevelInfo info;
            info.index = uint32_t(result.levels.size() + 1);
            info.target = target;
            info.quads = store.live_faces;
            info.reached = reached;
            info.reason = reached ? StopReason::reached : StopReason::stuck;
            info.error = error;
            info.seconds = seconds_since(level_t0);
            info.total_seconds = seconds_since(t0);
            info.ops = ops;
            info.rejects = rejects;
            result.levels.push_back(info);
            ++result.block_levels;
            if (sink) sink(store, info);
            if (!reached) {
                result.reason = StopReason::stuck;
                result.final_quads = store.live_faces;
                remove_dir(prev_dir);
                return Status::ok();
            }
            ++ti;
            level_passes = 0;
            level_rounds_alone = false;
            level_start_quads = store.live_faces;
            level_t0 = Clock::now();
        }
    }

    // In core to the remaining targets.
    result.final_quads = store.live_faces;
    if (ti < targets.size()) {
        result.in_core_from_quads = store.live_faces;
        // The blocks' sub-stores, maps and queues were freed, but glibc keeps freed heap (arenas of the TBB
        // threads included) resident: give it back before the in-core working set is built beside it (at
        // 41.8M quads under memcap 128M the in-core phase from 653k quads was paged, 76 MB anonymous).
        malloc_trim(0);
        SimplifySettings cfg = run_cfg;
        cfg.target_quads.assign(targets.begin() + long(ti), targets.end());
        // Its levels' rotation rule by the input's area, as the block levels' (level_settings); its gates
        // from the store it is given (with the input's they are 1 to 2 % wider: spot's 1/16 through six
        // blocks went from -5.4 to -15.7 points against in core, tests/test_block_simplify.cpp).
        cfg.rotation_area = area;
        const uint32_t base_index = uint32_t(result.levels.size());
        const double before = seconds_since(t0);
        auto wrap = [&](const QuadStore& s, const LevelInfo& li) {
            LevelInfo info = li;
            info.index = base_index + li.index;
            info.error = std::max(error, li.error);
            info.total_seconds = before + li.total_seconds;
            add_ops(info.ops, ops);
            add_rejects(info.rejects, rejects);
            result.levels.push_back(info);
            if (sink) sink(s, info);
        };
        SimplifyResult sr;
        if (Status s = simplify(store, cfg, wrap, sr); !s) return s;
        result.reason = sr.reason;
        result.final_quads = sr.final_quads;
    }
    // The store's columns stay mapped: their files may go (Linux keeps unlinked mapped files until unmapped).
    remove_dir(prev_dir);
    return Status::ok();
}

}  // namespace qlod
