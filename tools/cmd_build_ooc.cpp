// SPDX-License-Identifier: MIT
// The out-of-core branch of `qlod build` (see cmd_build_ooc.h).
#include "cmd_build_ooc.h"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string_view>

#include <spdlog/spdlog.h>

#include "build_store.h"
#include "gltf_store_level.h"
#include "line_reader.h"
#include "ply_header.h"
#include "mesh_io.h"
#include "obj.h"
#include "off.h"
#include "progress.h"
#include "scratch_dir.h"

namespace qlod::cli {

namespace {

using Clock = std::chrono::steady_clock;

// What a level kept as a soup costs at the end, per quad: the soup, compute_stats, the glTF primitives
// (gltf_level_mesh.h) and the Draco encoder with its decode check. An allowance, not measured per part.
constexpr uint64_t kEncodeBytesPerQuad = 1024;

BlockSettings block_settings(uint64_t budget, const std::string& scratch) {
    BlockSettings bs;
    bs.budget = budget;
    bs.scratch_dir = scratch;
    return bs;
}

}  // namespace

uint64_t in_core_command_bytes(const WorkingSetInput& in) {
    return in_core_working_set(in).total() + in.quads * kEncodeBytesPerQuad;
}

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

    out.levels.push_back(input_level(store));

    BlockSettings bs = block_settings(o.budget, scratch.path());
    bs.check = o.check;
    auto sink = [&out](const QuadStore& s, const LevelInfo& info) { out.levels.push_back(snapshot_level(s, info)); };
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

Status read_ply_counts(const std::string& path, uint64_t& vertices, uint64_t& faces, bool& uv) {
    vertices = faces = 0;
    uv = false;
    LineReader in;
    ply::Header h;
    Status s = in.open(path);
    if (s) s = ply::parse_header(in, h);  // the readers' own header parser, so the same messages
    if (!s) return s;
    vertices = h.nv;
    faces = h.nf;
    uv = h.vertex_uvs || h.corner_uvs;
    return Status::ok();
}

namespace {

// Counts the OBJ statements that start a line with "v ", "f " (or "fo ") and "vt ".
Status count_obj(LineReader& in, uint64_t& vertices, uint64_t& faces, bool& uv) {
    const char* b;
    const char* e;
    bool line_start = true;
    while (in.next_block(b, e)) {
        for (const char* p = b; p < e;) {
            if (line_start) {
                while (p < e && (*p == ' ' || *p == '\t')) ++p;
                if (e - p >= 2 && p[0] == 'v' && (p[1] == ' ' || p[1] == '\t')) ++vertices;
                else if (e - p >= 2 && p[0] == 'f' && (p[1] == ' ' || p[1] == '\t' || p[1] == 'o')) ++faces;
                else if (e - p >= 3 && p[0] == 'v' && p[1] == 't' && (p[2] == ' ' || p[2] == '\t')) uv = true;
            }
            const char* nl = static_cast<const char*>(std::memchr(p, '\n', size_t(e - p)));
            if (!nl) break;  // a block ends after a newline, or at the end of the file
            p = nl + 1;
            line_start = true;
        }
    }
    return in.status();
}

// The counts of an OFF header, read by the OFF reader's own header code (off.h).
Status count_off(LineReader& in, uint64_t& vertices, uint64_t& faces, bool& uv) {
    OffHeader h;
    if (Status s = read_off_header(in, h); !s) return s;
    vertices = h.nv;
    faces = h.nf;
    uv = h.st;
    return Status::ok();
}

}  // namespace

Status read_text_counts(const std::string& path, uint64_t& vertices, uint64_t& faces, bool& uv) {
    vertices = faces = 0;
    uv = false;
    LineReader in;
    if (Status s = in.open(path); !s) return s;
    return mesh_extension(path) == ".off" ? count_off(in, vertices, faces, uv) : count_obj(in, vertices, faces, uv);
}

Status build_lod_chain_streamed(const SimplifySettings& settings, const StreamedBuildOptions& o, ScratchDir& scratch,
                                StreamedChain& out) {
    out = StreamedChain{};
    QuadStore store;
    IngestSettings is;
    // Half the data's share of the budget (the process's own kProcessBytes left out): stream_ingest gives half
    // of that to a sort run, whose spill then is as many dirty page-cache bytes again (a memory cgroup cannot
    // drop them until written back); the rest is for the bitmaps and the mapped columns. With the whole share
    // (runs of 56M at --memory 128M) dragon_split3 was OOM-killed under memcap 128M sorting its quads.
    is.memory_budget = size_t(o.budget > 2 * kProcessBytes ? (o.budget - kProcessBytes) / 2 : o.budget / 4);
    is.threads = o.threads;
    if (Status s = stream_ingest(o.input, scratch, store, out.ingest, is); !s) return s;
    {
        float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (uint32_t v = 0; v < store.num_vertices(); ++v) {
            const Vec3f p = store.v_pos[v];
            const float c[3] = {p.x, p.y, p.z};
            for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c[k]), hi[k] = std::max(hi[k], c[k]);
        }
        double d2 = 0;
        for (int k = 0; k < 3; ++k) d2 += store.num_vertices() ? double(hi[k] - lo[k]) * double(hi[k] - lo[k]) : 0.0;
        out.diagonal = std::sqrt(d2);
    }

    // Every level, the input first, kept as a soup when it fits the budget, else written to a scratch file.
    Status sink_status;
    const double ratio = settings.target_ratio;
    auto keep = [&](const QuadStore& s, const LevelInfo& info) {
        if (!sink_status) return;
        StreamedLevel level;
        level.info = info;
        WorkingSetInput wi;
        wi.quads = s.live_faces;
        wi.vertices = s.live_vertices;
        wi.ratio = ratio;
        // Kept in memory only when the level's soup, its stats and its Draco encoding fit too (the run under
        // memcap 128M was killed writing a 653k-quad level kept as a soup).
        // Both figures include the process itself (memory_budget.h kProcessBytes).
        if (in_core_working_set(wi).total() <= o.budget &&
            uint64_t(s.live_faces) * kEncodeBytesPerQuad + kProcessBytes <= o.budget) {
            store_to_soup(s, level.mesh);
            level.in_memory = true;
        } else if (o.want_streamed) {
            StoreLevelSettings ls;
            ls.keep_quads = o.keep_quads;
            const Clock::time_point t = Clock::now();
            sink_status = write_store_level(s, scratch, "lod" + std::to_string(info.index), ls, level.file);
            level.streamed = sink_status.is_ok();
            spdlog::info("level {}: {} quads written to the scratch directory ({:.1f} MiB, {:.2f} s): it does not fit "
                         "--memory {}", info.index, info.quads, double(level.file.index_offset +
                         level.file.triangles * (level.file.index_type == 5123 ? 6 : 12)) / 1048576.0,
                         std::chrono::duration<double>(Clock::now() - t).count(), format_size(o.budget));
        }
        // --obj-dir: straight from the store's columns (obj.h write_store_obj), whether or not the level fits.
        if (sink_status && !o.obj_dir.empty()) {
            const std::string path = o.obj_dir + "/lod" + std::to_string(info.index) + ".obj";
            const Clock::time_point t = Clock::now();
            sink_status = write_store_obj(path, s, scratch.path());
            if (sink_status)
                spdlog::info("level {}: {} ({:.2f} s)", info.index, path,
                             std::chrono::duration<double>(Clock::now() - t).count());
        }
        out.levels.push_back(std::move(level));
    };
    const LevelInfo input = input_info(store);
    keep(store, input);
    if (!sink_status) return sink_status;

    BlockSettings bs = block_settings(o.budget, scratch.path());
    bs.block_quads = o.block_quads;
    bs.presorted = true;  // stream_ingest orders the quads by their smallest Morton vertex
    bs.check = o.check;
    std::unique_ptr<Progress> progress;
    uint32_t progress_pass = 0;
    if (o.progress)
        bs.progress = [&](uint32_t pass, uint32_t done, uint32_t blocks, uint32_t quads_done) {
            if (pass != progress_pass) {  // one phase per pass: its rate counts the pass's input quads
                progress = std::make_unique<Progress>("blocks, pass " + std::to_string(pass), "quads");
                progress_pass = pass;
            }
            progress->update(blocks ? double(done) / double(blocks) : 1.0, quads_done);
        };
    if (Status s = block_simplify(store, settings, bs, keep, out.blocks); !s) return s;
    progress.reset();
    if (!sink_status) return sink_status;
    const BlockResult& r = out.blocks;
    spdlog::info("out of core: {} block passes, {} levels from blocks, in core from {} quads", r.passes.size(),
                 r.block_levels, r.in_core_from_quads);
    out.result.levels = r.levels;
    out.result.reason = r.reason;
    out.result.input_quads = r.input_quads ? r.input_quads : input.quads;
    out.result.final_quads = r.final_quads;
    out.result.peak_queue_bytes = r.peak_block_bytes;
    return Status::ok();
}

}  // namespace qlod::cli
