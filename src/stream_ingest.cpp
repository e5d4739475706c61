// SPDX-License-Identifier: MIT
// The out-of-core ingest: input -> file-backed QuadStore in sorted passes. See stream_ingest.h.
#include "stream_ingest.h"

#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include "external_sort.h"
#include "mesh_io.h"
#include "morton_order.h"
#include "ply_stream.h"
#include "progress_log.h"
#include "soup.h"

namespace qlod {

namespace {

constexpr size_t kBlock = size_t(1) << 16;  // elements per parallel block of record making

struct VertexRec {
    uint64_t code;  // Morton code of the position
    uint32_t old;   // input index
    Vec3f pos;
};
struct VertexLess {
    bool operator()(const VertexRec& a, const VertexRec& b) const {
        return a.code < b.code || (a.code == b.code && a.old < b.old);
    }
};

// (input index, Morton rank): sorted by input index, the inverse of the vertex order written in sequence.
struct RankRec {
    uint32_t old, rank;
};
struct RankLess {
    bool operator()(const RankRec& a, const RankRec& b) const { return a.old < b.old; }
};

struct FaceRec {
    uint64_t key;  // (smallest new vertex index << 32) | input face index
    uint32_t v[4];
};
struct FaceLess {
    bool operator()(const FaceRec& a, const FaceRec& b) const { return a.key < b.key; }
};

struct EdgeRec {
    uint64_t key;      // (min vertex << 32) | max vertex
    uint32_t h;        // half-edge
    uint32_t forward;  // 1 when h runs from the min vertex to the max vertex
};
struct EdgeLess {
    bool operator()(const EdgeRec& a, const EdgeRec& b) const { return a.key < b.key || (a.key == b.key && a.h < b.h); }
};

struct Bits {
    std::vector<uint64_t> w;
    explicit Bits(size_t n) : w((n + 63) / 64, 0) {}
    bool get(size_t i) const { return (w[i >> 6] >> (i & 63)) & 1; }
    void set(size_t i) { w[i >> 6] |= uint64_t(1) << (i & 63); }
    void clear() { std::fill(w.begin(), w.end(), 0); }
};

// madvise() over a mapped column file (no-op in anonymous memory). MADV_RANDOM while a column is read by
// input vertex index: a page fault then reads that page, not the readahead window (dragon_split3 under
// memcap 128M read 165 GB back in four minutes of the clean phase without it); MADV_SEQUENTIAL again for the
// in-order scans after.
template <class T>
void advise(const Column<T>& c, int advice) {
    if (!c.file_backed() || c.mapped_bytes() <= ColumnBuffer::kHeaderBytes) return;
    madvise(const_cast<T*>(c.data()), c.mapped_bytes() - ColumnBuffer::kHeaderBytes, advice);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double quad_area2(const Vec3f* p, const uint32_t* q) {
    Vec3d d0 = to_d(p[q[2]]) - to_d(p[q[0]]);
    Vec3d d1 = to_d(p[q[3]]) - to_d(p[q[1]]);
    return norm(cross(d0, d1));
}

// Drops a scratch column and its file.
template <class T>
void drop(Column<T>& c, ScratchDir& dir, const std::string& name) {
    c.release();
    ::unlink(dir.file(name + ".col").c_str());
}

// OBJ and OFF through their readers into a file-backed soup (ReadSettings::scratch): its position and
// corner columns become the streamed columns as they are, the others are dropped. glTF is read in core.
Status read_soup(const std::string& path, ScratchDir& dir, StreamedQuads& out) {
    const std::string ext = mesh_extension(path);
    const bool streamed = ext == ".obj" || ext == ".off";
    if (!streamed) spdlog::warn("{}: read in core (PLY, OBJ and OFF are streamed out of core)", path);
    PolygonSoup soup;
    ReadSettings rs;
    if (streamed) rs.scratch = &dir;
    rs.scratch_prefix = "in";
    struct stat sb {};
    const uint64_t size = ::stat(path.c_str(), &sb) == 0 ? uint64_t(sb.st_size) : 0;
    ProgressLog progress("read " + path + " (bytes)", size);
    rs.progress = [&](uint64_t done, uint64_t) { progress.report(done); };  // once per 4 MiB chunk
    Status st = read_mesh(path, soup, rs);
    if (!st) return st;
    if (soup.num_faces() >= (size_t(1) << 30)) return Status::bad_input(path + ": too many faces for 32-bit half-edges");
    for (size_t f = 0; f < soup.num_faces(); ++f)
        if (soup.face_size(f) != 4)
            return Status::bad_input(path + ": face " + std::to_string(f) + " has " + std::to_string(soup.face_size(f)) +
                                     " vertices; the out-of-core path needs quads (the in-core path splits other faces)");
    if (streamed) {
        out.positions = std::move(soup.positions);
        out.quads = std::move(soup.corner_vert);
        for (const char* name : {"in.face_start", "in.corner_uv", "in.corner_nrm", "in.uv", "in.nrm", "in.material"})
            ::unlink(dir.file(std::string(name) + ".col").c_str());
        soup = PolygonSoup();
    } else {
        st = make_scratch_column(out.positions, dir, "in.pos", soup.num_vertices());
        if (st) st = make_scratch_column(out.quads, dir, "in.quad", soup.num_corners());
        if (!st) return st;
        std::copy(soup.positions.begin(), soup.positions.end(), out.positions.begin());
        std::copy(soup.corner_vert.begin(), soup.corner_vert.end(), out.quads.begin());
    }
    if (!out.positions.empty()) {
        out.lo = out.hi = out.positions[0];
        for (const Vec3f& p : out.positions) {
            out.lo = {std::min(out.lo.x, p.x), std::min(out.lo.y, p.y), std::min(out.lo.z, p.z)};
            out.hi = {std::max(out.hi.x, p.x), std::max(out.hi.y, p.y), std::max(out.hi.z, p.z)};
        }
    }
    out.bytes_read = size;
    return Status::ok();
}

template <class R, class L>
void add_sort_stats(IngestReport& r, const ExternalSorter<R, L>& s) {
    r.sort_runs += s.stats().runs;
    r.merge_passes += s.stats().merge_passes;
    r.peak_run_bytes = std::max(r.peak_run_bytes, s.stats().peak_run_bytes);
    r.bytes_written += s.stats().bytes_written;
}

// The whole ingest; runs inside the caller's task arena.
Status ingest(const std::string& input, ScratchDir& dir, QuadStore& out, IngestReport& rep, size_t sort_budget) {
    using Clock = std::chrono::steady_clock;
    auto t0 = Clock::now();

    // 1. Read.
    StreamedQuads in;
    Status st = mesh_extension(input) == ".ply" ? stream_read_ply_quads(input, dir, in) : read_soup(input, dir, in);
    if (!st) return st;
    const size_t nv_in = in.positions.size(), nf_in = in.quads.size() / 4;
    rep.input_vertices = nv_in;
    rep.input_faces = nf_in;
    rep.bytes_read = in.bytes_read;
    rep.bytes_written += in.positions.mapped_bytes() + in.quads.mapped_bytes();
    rep.seconds_read = seconds_since(t0);
    spdlog::info("ingest: read {} vertices and {} quads in {:.2f} s", nv_in, nf_in, rep.seconds_read);

    // 2. Clean: degenerate quads (marked dead by q[0] = kInvalid), referenced vertices.
    t0 = Clock::now();
    const double diag2 = dot(to_d(in.hi) - to_d(in.lo), to_d(in.hi) - to_d(in.lo));
    const double min_area2 = diag2 * 1e-24;
    uint32_t* quads = in.quads.data();
    const Vec3f* pos = in.positions.data();
    advise(in.positions, MADV_RANDOM);
    rep.degenerate_faces = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, nf_in, kBlock), uint32_t(0),
        [&](const tbb::blocked_range<size_t>& r, uint32_t n) {
            for (size_t f = r.begin(); f < r.end(); ++f) {
                uint32_t* q = quads + 4 * f;
                bool bad = q[0] == q[1] || q[0] == q[2] || q[0] == q[3] || q[1] == q[2] || q[1] == q[3] || q[2] == q[3];
                if (bad || quad_area2(pos, q) <= min_area2) {
                    q[0] = kInvalid;
                    ++n;
                }
            }
            return n;
        },
        [](uint32_t a, uint32_t b) { return a + b; });
    const uint32_t nf = uint32_t(nf_in - rep.degenerate_faces);
    uint32_t nv = 0;
    {
        Bits used(nv_in);
        ProgressLog progress("ingest: clean (quads)", nf_in);
        for (size_t f = 0; f < nf_in; ++f) {
            const uint32_t* q = quads + 4 * f;
            if (q[0] == kInvalid) continue;
            for (int k = 0; k < 4; ++k) used.set(q[k]);
            progress.tick(f);
        }
        advise(in.positions, MADV_SEQUENTIAL);  // read in order from here on
        for (const uint64_t w : used.w) nv += uint32_t(__builtin_popcountll(w));
        rep.unreferenced_vertices = uint32_t(nv_in - nv);
        rep.seconds_clean = seconds_since(t0);

        // 3. Vertex order along the Morton curve.
        t0 = Clock::now();
        st = out.init(StoreBacking{dir.path()});
        if (!st) return st;
        for (const char* c : {"he_vert", "he_twin", "he_flags", "v_pos", "v_out", "v_flags", "v_quadric", "he_uv", "uv",
                              "he_nrm", "nrm", "f_material"})
            dir.file(std::string(c) + ".col");
        st = make_scratch_column(out.v_pos, dir, "v_pos", nv);
        if (!st) return st;
        Column<uint32_t> vmap;
        st = make_scratch_column(vmap, dir, "vmap", nv_in);
        if (!st) return st;
        const MortonFrame frame = morton_frame(in.lo, in.hi);
        // Two sorts at once during the merge below: half the sort budget each.
        ExternalSorter<VertexRec, VertexLess> vsort(dir, "vsort", sort_budget / 2);
        std::vector<VertexRec> block(kBlock);
        ProgressLog progress_v("ingest: vertex order (vertices)", 2 * uint64_t(nv_in));
        for (size_t b = 0; b < nv_in; b += kBlock) {
            const size_t e = std::min(nv_in, b + kBlock);
            tbb::parallel_for(tbb::blocked_range<size_t>(b, e, 4096), [&](const tbb::blocked_range<size_t>& r) {
                for (size_t v = r.begin(); v < r.end(); ++v)
                    block[v - b] = {morton_code(frame, pos[v]), uint32_t(v), pos[v]};
            });
            for (size_t v = b; v < e; ++v)
                if (used.get(v)) vsort.push(block[v - b]);
            progress_v.report(e);
        }
        uint32_t rank = 0;
        Vec3f* vpos = out.v_pos.data();
        uint32_t* vm = vmap.data();
        // The old -> new map is sorted back into input order and written in sequence: scattered writes
        // vm[old] = rank in Morton order thrashed once vmap outgrew the budget (41.8M vertices, 160 MiB of
        // vmap under memcap 128M: 0.5M vertices in 5 minutes).
        ExternalSorter<RankRec, RankLess> rsort(dir, "rsort", sort_budget / 2);
        st = vsort.merge([&](const VertexRec& r) {
            vpos[rank] = r.pos;
            rsort.push({r.old, rank++});
            progress_v.tick(nv_in + rank);
        });
        if (!st) return st;
        add_sort_stats(rep, vsort);
        st = rsort.merge([&](const RankRec& r) { vm[r.old] = r.rank; });
        if (!st) return st;
        add_sort_stats(rep, rsort);
        rep.bytes_written += out.v_pos.mapped_bytes() + vmap.mapped_bytes();
        drop(in.positions, dir, "in.pos");
        rep.seconds_vertex_order = seconds_since(t0);

        // 4. Quad order: by smallest new vertex index, then input order.
        t0 = Clock::now();
        st = make_scratch_column(out.he_vert, dir, "he_vert", size_t(4) * nf);
        if (!st) return st;
        ExternalSorter<FaceRec, FaceLess> fsort(dir, "fsort", sort_budget);
        ProgressLog progress_f("ingest: quad order (quads)", 2 * uint64_t(nf_in));
        advise(vmap, MADV_RANDOM);  // looked up by input vertex index
        for (size_t f = 0; f < nf_in; ++f) {
            const uint32_t* q = quads + 4 * f;
            if (q[0] == kInvalid) continue;
            FaceRec r;
            for (int k = 0; k < 4; ++k) r.v[k] = vm[q[k]];
            const uint32_t lo = std::min(std::min(r.v[0], r.v[1]), std::min(r.v[2], r.v[3]));
            r.key = uint64_t(lo) << 32 | uint32_t(f);
            fsort.push(r);
            progress_f.tick(f);
        }
        uint32_t* hv = out.he_vert.data();
        size_t at = 0;
        st = fsort.merge([&](const FaceRec& r) {
            std::copy(r.v, r.v + 4, hv + at);
            at += 4;
            progress_f.tick(nf_in + at / 4);
        });
        if (!st) return st;
        add_sort_stats(rep, fsort);
        rep.bytes_written += out.he_vert.mapped_bytes();
        drop(in.quads, dir, "in.quad");
        drop(vmap, dir, "vmap");
        rep.seconds_face_order = seconds_since(t0);
    }

    // 5. Twins by sorting half-edge keys.
    t0 = Clock::now();
    const size_t nh = size_t(4) * nf;
    st = make_scratch_column(out.he_twin, dir, "he_twin", nh);
    if (!st) return st;
    uint32_t* tw = out.he_twin.data();
    const uint32_t* hv = out.he_vert.data();
    std::fill(tw, tw + nh, kInvalid);
    {
        ExternalSorter<EdgeRec, EdgeLess> esort(dir, "esort", sort_budget);
        std::vector<EdgeRec> block(kBlock);
        ProgressLog progress("ingest: twins (half-edges)", 2 * uint64_t(nh));
        for (size_t b = 0; b < nh; b += kBlock) {
            const size_t e = std::min(nh, b + kBlock);
            tbb::parallel_for(tbb::blocked_range<size_t>(b, e, 4096), [&](const tbb::blocked_range<size_t>& r) {
                for (size_t h = r.begin(); h < r.end(); ++h) {
                    const uint32_t a = hv[h], c = hv[he_next(uint32_t(h))];
                    block[h - b] = {a < c ? uint64_t(a) << 32 | c : uint64_t(c) << 32 | a, uint32_t(h), a < c ? 1u : 0u};
                }
            });
            for (size_t h = b; h < e; ++h) esort.push(block[h - b]);
            progress.report(e);
        }
        EdgeRec run[2];
        uint32_t n = 0;
        uint64_t key = ~uint64_t(0), done = 0;
        auto close_run = [&] {
            if (n == 2) {
                if (run[0].forward != run[1].forward) {
                    tw[run[0].h] = run[1].h;
                    tw[run[1].h] = run[0].h;
                } else {
                    ++rep.same_direction_edges;
                }
            } else if (n > 2) {
                ++rep.nonmanifold_edges;
            }
        };
        st = esort.merge([&](const EdgeRec& r) {
            if (r.key != key) {
                close_run();
                key = r.key;
                n = 0;
            }
            if (n < 2) run[n] = r;
            ++n;
            progress.tick(nh + ++done);
        });
        close_run();
        if (!st) return st;
        add_sort_stats(rep, esort);
    }
    rep.bytes_written += out.he_twin.mapped_bytes();
    rep.seconds_twins = seconds_since(t0);

    // 6. Split non-manifold vertices (one vertex per extra fan), then vertex links.
    t0 = Clock::now();
    {
        Bits visited(nh), owned(nv);
        auto fan_start = [&](uint32_t h0) {  // rotate clockwise to the start of h0's fan (or once round)
            uint32_t s = h0;
            for (;;) {
                const uint32_t t = tw[s];
                if (t == kInvalid) break;
                const uint32_t cw = he_next(t);
                if (cw == h0) break;
                s = cw;
            }
            return s;
        };
        auto walk = [&](uint32_t s, auto&& f) {
            uint32_t h = s;
            do {
                visited.set(h);
                f(h);
                h = tw[he_prev(h)];
            } while (h != kInvalid && h != s);
        };
        uint32_t extra = 0;
        for (uint32_t h0 = 0; h0 < nh; ++h0) {
            if (visited.get(h0)) continue;
            const uint32_t v = hv[h0];
            if (owned.get(v)) ++extra;
            owned.set(v);
            walk(fan_start(h0), [](uint32_t) {});
        }
        rep.nonmanifold_vertices = extra;
        const uint32_t nv_out = nv + extra;
        if (extra) {
            if (!out.v_pos.try_resize(nv_out)) return dir.write_error(ENOSPC, "column v_pos");
            st = dir.reserve_on_disk(dir.file("v_pos.col"), "column v_pos");
            if (!st) return st;
            visited.clear();
            owned.clear();
            uint32_t* hvw = out.he_vert.data();
            Vec3f* vp = out.v_pos.data();
            uint32_t next = nv;
            for (uint32_t h0 = 0; h0 < nh; ++h0) {
                if (visited.get(h0)) continue;
                const uint32_t v = hvw[h0];
                uint32_t target = v;
                if (owned.get(v)) {
                    target = next++;
                    vp[target] = vp[v];
                }
                owned.set(v);
                walk(fan_start(h0), [&](uint32_t h) { hvw[h] = target; });
            }
        }
        st = make_scratch_column(out.v_out, dir, "v_out", nv_out);
        if (st) st = make_scratch_column(out.v_flags, dir, "v_flags", nv_out);
        if (!st) return st;
        out.live_faces = nf;
        out.live_vertices = nv_out;
        out.rebuild_vertex_links();
        rep.bytes_written += out.v_out.mapped_bytes() + out.v_flags.mapped_bytes();
        rep.vertices = nv_out;
        rep.quads = nf;
        for (size_t h = 0; h < nh; ++h) rep.boundary_halfedges += tw[h] == kInvalid;
    }
    rep.seconds_links = seconds_since(t0);
    return Status::ok();
}

}  // namespace

Status stream_ingest(const std::string& input, ScratchDir& scratch, QuadStore& out, IngestReport& report,
                     const IngestSettings& settings) {
    report = IngestReport{};
    out = QuadStore();
    // Half the budget for one sort's run buffer (or its merge blocks); the rest covers the bitmaps
    // (1 bit per input vertex and per half-edge), the reader's buffer and per-block record arrays.
    const size_t sort_budget = std::max<size_t>(settings.memory_budget / 2, size_t(16) << 10);
    tbb::task_arena arena(settings.threads > 0 ? settings.threads : tbb::task_arena::automatic);
    Status st;
    arena.execute([&] { st = ingest(input, scratch, out, report, sort_budget); });
    if (!st) {
        out = QuadStore();
        return st;
    }
    if (report.degenerate_faces || report.unreferenced_vertices || report.nonmanifold_edges ||
        report.same_direction_edges || report.nonmanifold_vertices)
        spdlog::info(
            "ingest cleaned the input: {} degenerate quads and {} unreferenced vertices dropped, {} non-manifold and {} "
            "same-direction edges cut, {} vertices split",
            report.degenerate_faces, report.unreferenced_vertices, report.nonmanifold_edges,
            report.same_direction_edges, report.nonmanifold_vertices);
    spdlog::info("ingest: {} quads, {} vertices; {} sort runs, peak run {} KiB, {} MiB written to {}", report.quads,
                 report.vertices, report.sort_runs, report.peak_run_bytes >> 10, report.bytes_written >> 20,
                 scratch.path());
    return Status::ok();
}

}  // namespace qlod
