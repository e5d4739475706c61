// SPDX-License-Identifier: MIT
// In-core versus block (out-of-core) simplification on the same input (issue 6): time, peak RSS and page
// faults (getrusage) of each run, and then the quality of both chains (% ideal vertices, Hausdorff to the
// input, hausdorff.h) level by level. Four modes, so that the block run can go under
// `/work/shared/tools/memcap LIMIT` alone:
//   qlod_bench_ooc blocks IN.ply OUT --memory M [--scratch PARENT] [--levels L] [--block-quads Q]
//                                               stream_ingest() (M less the process allowance) into a
//                                               scratch directory, then block_simplify() with budget M
//                                               (blocks of Q quads when given: a small model forced into
//                                               blocks); every level written to OUT_lodK.ply from the store;
//                                               --global-polychords 0: without the global poly-chord rounds
//                                               (global_polychord.h) before each block pass; --error-steps N
//                                               (their GlobalPolychordSettings::error_steps, 16); --sync-units N
//                                               (their write-back interval; 65536 before session 16); --stripes 0:
//                                               their collapses bucket by bucket over the whole store
//                                               (BlockSettings::global_polychord_stripes);
//                                               --carry-quadrics 0|1|2: the input's quadrics not carried
//                                               (every pass derives them from the current surface: the
//                                               default), carried through the levels the global rounds
//                                               begin alone, or through every pass (BlockSettings::Carry);
//                                               --global-frame 0 (with it): each
//                                               block in its own frame (block_simplify.h BlockSettings);
//                                               --cost-threshold 0|1, --threshold-floor F, --threshold-sample K,
//                                               --threshold-min-sample M:
//                                               every block of a pass stops at one key (BlockSettings);
//                                               --improve-seams 0|1 (BlockSettings::improve_seams),
//                                               --improve-blocks 0|1 (BlockSettings::improve_blocks)
//   qlod_bench_ooc incore IN OUT [--levels L]   build_store + simplify() in core, levels to OUT_lodK.ply
//                                               (positions and quads only, as stream_ingest reads them);
//                                               --permute SEED: vertices and faces shuffled first
//   qlod_bench_ooc compare IN A B [--levels L] [--samples N] [--quantile Q]
//                                               per level: quads, % ideal, Hausdorff (relative to the
//                                               input's diagonal; and its Q-quantile, default 0.999) of A_lodK.ply and B_lodK.ply
//   qlod_bench_ooc permute IN OUT [--permute S] IN with its vertices and faces shuffled (seed S, default 1):
//                                               the same mesh for the blocks run in another storage order
//   qlod_bench_ooc improve IN OUT               diagnosis: one improve_valences_all sweep over IN
// Diagnosis options (session 7, see block_simplify.h "Why"): blocks: --passes-per-level N, --area-shares 0;
// both run modes: --ratio R, --targets A,B,... (explicit quad counts), --alpha-d W (E_d's weight, priority.h),
// --walk-credit X and --walk-reserve N (simplify.h), --rotation-deviation X (the rotations' geometric check,
// valence_improve.h; default the library's 0.2, applied on levels under SimplifySettings::
// rotation_check_below_edge; 0: off), --count-gate 1 (per level, the collapses taken past the error/move
// gate, and at the end the quantiles of the largest heap key each simplify() run applied: one per block,
// or the in-core run).
// The run modes print one line: mode, seconds (wall, CPU), ru_maxrss, minor and major faults.
#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <mutex>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "block_simplify.h"
#include "build_store.h"
#include "catmull_clark.h"
#include "hausdorff.h"
#include "memory_budget.h"
#include "mesh_io.h"
#include "metrics.h"
#include "scratch_dir.h"
#include "simplify.h"
#include "stream_ingest.h"
#include "valence_improve.h"

#include "permute.h"

using namespace qlod;

namespace {

// Binary little-endian PLY of the live quads, streamed from the store (no soup in memory).
bool write_store_ply(const QuadStore& s, const std::string& path) {
    const uint32_t nv = s.num_vertices(), nf = s.num_faces();
    Column<uint32_t> map(nv, kInvalid);
    for (uint32_t h = 0; h < s.num_halfedges(); ++h)
        if (s.he_vert[h] != kInvalid) map[s.he_vert[h]] = 0;
    uint32_t used = 0;
    for (uint32_t v = 0; v < nv; ++v)
        if (map[v] == 0) map[v] = used++;
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) return false;
    std::fprintf(f,
                 "ply\nformat binary_little_endian 1.0\nelement vertex %u\nproperty float x\nproperty float y\n"
                 "property float z\nelement face %u\nproperty list uchar int vertex_indices\nend_header\n",
                 used, s.live_faces);
    for (uint32_t v = 0; v < nv; ++v)
        if (map[v] != kInvalid) std::fwrite(&s.v_pos[v], sizeof(Vec3f), 1, f);
    for (uint32_t q = 0; q < nf; ++q) {
        if (s.face_dead(q)) continue;
        unsigned char n = 4;
        uint32_t idx[4];
        for (uint32_t k = 0; k < 4; ++k) idx[k] = map[s.he_vert[4 * q + k]];
        std::fwrite(&n, 1, 1, f);
        std::fwrite(idx, sizeof idx, 1, f);
    }
    return std::fclose(f) == 0;
}

void print_usage(const char* mode, double wall, double cpu) {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    std::printf("%s: wall %.2f s, cpu %.2f s, maxrss %.1f MiB, minor faults %ld, major faults %ld\n", mode, wall, cpu,
                double(ru.ru_maxrss) / 1024.0, ru.ru_minflt, ru.ru_majflt);
}

double cpu_seconds() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

std::string arg(int argc, char** argv, const char* name, const std::string& def) {
    for (int i = 1; i + 1 < argc; ++i)
        if (std::strcmp(argv[i], name) == 0) return argv[i + 1];
    return def;
}

bool read_quads(const std::string& path, PolygonSoup& out) {
    PolygonSoup in;
    if (Status s = read_mesh(path, in); !s) {
        std::fprintf(stderr, "%s\n", s.message().c_str());
        return false;
    }
    bool quads = true;
    for (size_t f = 0; f < in.num_faces() && quads; ++f) quads = in.face_size(f) == 4;
    if (quads) {
        out = std::move(in);
        return true;
    }
    return bool(catmull_clark_split(in, out));
}

int fail(const Status& s) {
    std::fprintf(stderr, "%s\n", s.message().c_str());
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: see the opening comment of bench/bench_ooc.cpp\n");
        return 2;
    }
    const std::string mode = argv[1];
    SimplifySettings cfg;
    cfg.target_ratio = std::atof(arg(argc, argv, "--ratio", "0.25").c_str());
    cfg.levels = uint32_t(std::atoi(arg(argc, argv, "--levels", "3").c_str()));
    // Explicit targets (comma-separated quad counts) instead of the ratio chain, for diagnosis.
    for (std::string t = arg(argc, argv, "--targets", ""); !t.empty();) {
        const size_t c = t.find(',');
        cfg.target_quads.push_back(uint32_t(std::atoll(t.substr(0, c).c_str())));
        t = c == std::string::npos ? "" : t.substr(c + 1);
    }
    // Poly-chord walk amortisation (simplify.h), for diagnosis.
    // Pair moves of the valence improvement (valence_improve.h), for diagnosis.
    cfg.improve.pair_moves = arg(argc, argv, "--pair-moves", "1") != "0";
    cfg.polychord_walk_credit = std::atof(arg(argc, argv, "--walk-credit", "64").c_str());
    if (const double d = std::atof(arg(argc, argv, "--alpha-d", "-1").c_str()); d >= 0) cfg.weights.alpha_d = d;  // E_d's weight
    cfg.polychord_walk_reserve = uint32_t(std::atoll(arg(argc, argv, "--walk-reserve", "65536").c_str()));
    // The rotations' geometric check (valence_improve.h max_deviation, rotation_deviation.h; 0: off).
    cfg.improve.max_deviation =
        std::atof(arg(argc, argv, "--rotation-deviation", std::to_string(cfg.improve.max_deviation)).c_str());
    // Collapses taken past the error or move gate (heap key in tier 1 or above, simplify.h), per level: with
    // --count-gate 1 the sinks print them (a diagnosis of the block path's forced per-block shares).
    // With it, also the largest heap key each simplify() run (a block, or the in-core run) applied:
    // quantiles printed at the end (does a count share make blocks stop at very different keys?).
    static std::atomic<uint64_t> ops_all{0}, ops_past{0};
    static std::mutex keys_mutex;
    static std::vector<float> run_keys;
    struct RunKey {
        const QuadStore* s = nullptr;
        uint32_t live = 0;
        float max_key = -10;
        ~RunKey() { flush(); }
        void flush() {
            if (!s) return;
            std::lock_guard<std::mutex> l(keys_mutex);
            run_keys.push_back(max_key);
            s = nullptr;
        }
    };
    static thread_local RunKey rk;
    if (arg(argc, argv, "--count-gate", "0") != "0")
        cfg.on_op = [](const QuadStore& s, const SimplifySettings::OpEvent& e) {
            ops_all.fetch_add(1, std::memory_order_relaxed);
            if (e.key > 1.0) ops_past.fetch_add(1, std::memory_order_relaxed);
            if (rk.s != &s || e.live > rk.live) {
                rk.flush();
                rk.s = &s;
                rk.max_key = -10;
            }
            rk.live = e.live;
            rk.max_key = std::max(rk.max_key, float(e.key));
        };
    auto key_quantiles = [] {
        rk.flush();
        std::lock_guard<std::mutex> l(keys_mutex);
        std::sort(run_keys.begin(), run_keys.end());
        if (run_keys.empty()) return;
        const size_t n = run_keys.size();
        std::printf("largest applied key per simplify() run: %zu runs, min %.4f, q10 %.4f, median %.4f, q90 %.4f, max %.4f\n", n,
                    run_keys[0], run_keys[n / 10], run_keys[n / 2], run_keys[n * 9 / 10], run_keys[n - 1]);
        run_keys.clear();
    };
    auto gate_counts = [] {
        const uint64_t a = ops_all.exchange(0), p = ops_past.exchange(0);
        return a ? " (" + std::to_string(p) + " of " + std::to_string(a) + " collapses past the gate)" : std::string();
    };
    const auto t0 = std::chrono::steady_clock::now();
    auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
    // A block or in-core run's level: written as OUT_lodN.ply, and a line of what it took.
    auto level_out = [&](const std::string& out, const QuadStore& q, const LevelInfo& info) {
        const bool ok = write_store_ply(q, out + "_lod" + std::to_string(info.index) + ".ply");
        std::printf("level %u: %u quads (target %u)%s at %.2f s%s; so far %llu poly-chords (%llu quads), %llu quad "
                    "and %llu doublet collapses\n", info.index, info.quads, info.target,
                    info.reached ? "" : " NOT REACHED", wall(), gate_counts().c_str(),
                    (unsigned long long)info.ops.polychord, (unsigned long long)info.ops.polychord_quads,
                    (unsigned long long)info.ops.quad, (unsigned long long)info.ops.doublet);
        std::fflush(stdout);
        return ok;
    };

    if (mode == "blocks") {
        // Streaming ingest (stream_ingest.h) into a scratch directory, then block passes there.
        BlockSettings bs;
        if (Status st = parse_size(arg(argc, argv, "--memory", "64M"), bs.budget); !st) return fail(st);
        ScratchDir scratch;
        if (Status st = scratch.create(arg(argc, argv, "--scratch", "/tmp")); !st) return fail(st);
        QuadStore s;
        IngestReport ir;
        IngestSettings is;
        // As qlod build gives it (cmd_build_ooc.cpp): half the data's share.
        is.memory_budget = size_t(bs.budget > 2 * kProcessBytes ? (bs.budget - kProcessBytes) / 2 : bs.budget / 4);
        bs.block_quads = uint32_t(std::atoi(arg(argc, argv, "--block-quads", "0").c_str()));
        bs.global_polychords = arg(argc, argv, "--global-polychords", "1") != "0";
        bs.global_polychord_doublet_loss = arg(argc, argv, "--rounds-doublet-loss", "1") != "0";
        bs.global_polychord_stripes = arg(argc, argv, "--stripes", "1") != "0";
        bs.global_polychord_sync_units = uint64_t(std::atoll(arg(argc, argv, "--sync-units", "0").c_str()));
        bs.global_polychord_error_steps = uint32_t(std::atoi(arg(argc, argv, "--error-steps", std::to_string(bs.global_polychord_error_steps)).c_str()));
        {  // 0: off, 1: the levels the rounds begin alone (the default), 2: always
            using C = BlockSettings::Carry;
            const std::string c = arg(argc, argv, "--carry-quadrics", std::to_string(int(bs.carry_quadrics)));
            bs.carry_quadrics = c == "0" ? C::off : c == "2" ? C::always : C::rounds_levels;
        }
        bs.area_shares = arg(argc, argv, "--area-shares", "1") != "0";
        bs.passes_per_level = uint32_t(std::atoi(arg(argc, argv, "--passes-per-level", std::to_string(bs.passes_per_level)).c_str()));
        bs.global_frame = arg(argc, argv, "--global-frame", "1") != "0";
        bs.check = arg(argc, argv, "--check", "0") != "0";  // validate() every pass and block (diagnosis)
        bs.improve_seams = arg(argc, argv, "--improve-seams", bs.improve_seams ? "1" : "0") != "0";
        bs.improve_blocks = arg(argc, argv, "--improve-blocks", bs.improve_blocks ? "1" : "0") != "0";
        // --cost-threshold 1 forces it on whatever the block size, 0 off; absent: the default policy.
        const std::string ct = arg(argc, argv, "--cost-threshold", "");
        if (!ct.empty()) {
            bs.cost_threshold = ct != "0";
            if (bs.cost_threshold) bs.threshold_below_block_quads = 0xffffffffu;
        }
        bs.threshold_floor = std::atof(arg(argc, argv, "--threshold-floor", std::to_string(bs.threshold_floor)).c_str());
        bs.threshold_sample = uint32_t(std::atoi(arg(argc, argv, "--threshold-sample", std::to_string(bs.threshold_sample)).c_str()));
        bs.threshold_min_sample =
            uint32_t(std::atoi(arg(argc, argv, "--threshold-min-sample", std::to_string(bs.threshold_min_sample)).c_str()));
        if (Status st = stream_ingest(argv[2], scratch, s, ir, is); !st) return fail(st);
        std::printf("ingest: %u quads, %u vertices, %.2f s\n", s.live_faces, s.live_vertices, wall());
        std::fflush(stdout);
        bs.scratch_dir = scratch.path();
        bs.presorted = true;  // stream_ingest orders the quads by their smallest Morton vertex
        const std::string out = argv[3];
        bool written = true;
        auto sink = [&](const QuadStore& q, const LevelInfo& info) { written &= level_out(out, q, info); };
        BlockResult r;
        if (Status st = block_simplify(s, cfg, bs, sink, r); !st) return fail(st);
        key_quantiles();
        for (const BlockPassInfo& p : r.passes)
            std::printf("pass %u: %u -> %u quads (target %u), %u blocks of up to %u, %.2f s; global poly-chords "
                        "%u (%u quads) in %.2f s; key limit %.4f from %u sampled blocks; %u seam rotations in %.2f s\n",
                        p.pass, p.quads_before, p.quads_after, p.target, p.blocks, p.block_quads, p.seconds,
                        p.global_chords, p.global_chord_quads, p.global_seconds, p.key_limit, p.sampled_blocks, p.seam_rotations, p.seam_seconds);
        std::printf("blocks: %u levels from blocks, in core from %u quads, peak block %.1f MiB\n", r.block_levels,
                    r.in_core_from_quads, double(r.peak_block_bytes) / 1048576.0);
        print_usage("blocks", wall(), cpu_seconds());
        return written ? 0 : 1;
    }
    if (mode == "incore") {
        PolygonSoup soup;
        if (!read_quads(argv[2], soup)) return 1;
        // Like stream_ingest (positions and quads only): no UV seams or normals to keep.
        soup.corner_uv = Column<uint32_t>();
        soup.uvs = Column<Vec2f>();
        soup.corner_nrm = Column<uint32_t>();
        soup.normals = Column<Vec3f>();
        soup.face_material = Column<uint16_t>();
        // --permute SEED (> 0): the same mesh with its vertices and faces stored in a shuffled order (each
        // face keeps its corners): in-core runs of one input that differ only where equal keys are taken
        // in storage order, for the run-to-run spread of the worst point (README "Block quality").
        if (const uint64_t seed = uint64_t(std::atoll(arg(argc, argv, "--permute", "0").c_str())); seed != 0)
            soup = bench::permuted(soup, seed);
        const double read_s = wall();
        QuadStore s;
        BuildReport br;
        if (Status st = build_store(soup, s, br); !st) return fail(st);
        soup = PolygonSoup();
        const std::string out = argv[3];
        bool written = true;
        auto sink = [&](const QuadStore& q, const LevelInfo& info) { written &= level_out(out, q, info); };
        SimplifyResult r;
        if (Status st = simplify(s, cfg, sink, r); !st) return fail(st);
        key_quantiles();
        std::printf("incore: read and split %.2f s\n", read_s);
        print_usage("incore", wall(), cpu_seconds());
        return written ? 0 : 1;
    }
    if (mode == "compare") {
        if (argc < 5) return 2;
        PolygonSoup in;
        if (!read_quads(argv[2], in)) return 1;
        HausdorffSettings hs;
        hs.face_samples = uint64_t(std::atoll(arg(argc, argv, "--samples", "1000000").c_str()));
        hs.quantile = std::atof(arg(argc, argv, "--quantile", "0.999").c_str());
        // --quad-cut shorter: quads split along their shorter diagonal, as the glTF writer ships them.
        if (arg(argc, argv, "--quad-cut", "fan") == "shorter") hs.quad_cut = HausdorffSettings::QuadCut::shorter_diagonal;
        for (uint32_t k = 1; k <= cfg.levels; ++k) {
            for (int which = 3; which <= 4; ++which) {
                PolygonSoup l;
                const std::string p = std::string(argv[which]) + "_lod" + std::to_string(k) + ".ply";
                if (!std::filesystem::exists(p)) continue;
                if (Status st = read_mesh(p, l); !st) return fail(st);
                const MeshStats ms = compute_stats(l);
                const HausdorffResult h = hausdorff(in, l, hs);
                std::printf("level %u %s: %zu quads, %.2f %% ideal, Hausdorff %.6f (rel %.6e), mean %.6e, q %.6e; "
                            "input->level %.6f at (%.5f %.5f %.5f), level->input %.6f at (%.5f %.5f %.5f)\n",
                            k, argv[which], l.num_faces(), ms.ideal_pct, h.max, h.max_rel, h.mean_rel, h.quantile_rel,
                            h.a_to_b_max, h.a_to_b_where.x, h.a_to_b_where.y, h.a_to_b_where.z, h.b_to_a_max,
                            h.b_to_a_where.x, h.b_to_a_where.y, h.b_to_a_where.z);
            }
        }
        return 0;
    }
    if (mode == "permute") {  // IN -> OUT with vertices and faces shuffled (--permute SEED, default 1)
        PolygonSoup in;
        if (!read_quads(argv[2], in)) return 1;
        const uint64_t seed = uint64_t(std::atoll(arg(argc, argv, "--permute", "1").c_str()));
        if (Status st = write_mesh(argv[3], bench::permuted(in, seed)); !st) return fail(st);
        return 0;
    }
    if (mode == "improve") {  // diagnosis: IN -> OUT after one improve_valences_all sweep over the whole mesh
        PolygonSoup in;
        if (!read_quads(argv[2], in)) return 1;
        QuadStore s;
        BuildReport br;
        if (Status st = build_store(in, s, br); !st) return fail(st);
        OpScratch sc;
        Touched t;
        ValenceImproveStats vs;
        const uint64_t n = improve_valences_all(s, cfg.improve, sc, t, &vs);
        std::printf("improve: %llu rotations\n", (unsigned long long)n);
        return write_store_ply(s, argv[3]) ? 0 : 1;
    }
    std::fprintf(stderr, "unknown mode %s\n", mode.c_str());
    return 2;
}
