// SPDX-License-Identifier: MIT
// qlod build INPUT -o OUT [--obj-dir DIR] [--report FILE.json] [--ratio R --levels N | --quads N,N,...]:
// a chain of quad levels of detail from one QMS pass (simplify.h). Stages: read (mesh_io.h), split
// non-quad inputs into quads (catmull_clark.h, Daniels et al. Sec. 4.1), build the store, simplify to
// every target, write OUT: a .glb/.gltf holds the whole chain (gltf_write.h: MSFT_lod, Draco, per level
// extras error_abs = measured Hausdorff distance to the input, error_rel = that / the input's bbox
// diagonal, stats = the level's `qlod stats` JSON), a .obj/.ply the last level's quads; each level to
// DIR/lodK.obj (lod0 is the cleaned input), and the report: per level the `qlod stats` fields plus the
// Hausdorff distance to the input, seconds, operations applied and rejections by reason (this level's counts).
// --no-hausdorff skips the measure (a bake that needs no figures; on dragon_res2_s1 the measure at 1,000
// samples was about a third of the in-core command's time): Hausdorff null in --json and --report, and the
// extras' error is the simplifier's estimate marked by error_source, as on the out-of-core path.
#include <algorithm>
#include <functional>
#include <chrono>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>

#include <spdlog/spdlog.h>
#include <tbb/global_control.h>

#include "atomic_file.h"
#include "build_store.h"
#include "catmull_clark.h"
#include "cmd_build_ooc.h"
#include "feature_options.h"
#include "commands.h"
#include "gltf_write.h"
#include "hausdorff.h"
#include "html_report.h"
#include "lod.h"
#include "mesh_io.h"
#include "metrics.h"
#include "memory_budget.h"
#include "smooth.h"
#include "progress.h"
#include "scratch_dir.h"
#include "stats_json.h"
#include "units.h"

namespace qlod::cli {
namespace {

struct BuildOptions {
    std::string input, output, obj_dir, report;
    std::string html;  // --html: the visual report (html_report.h)
    uint64_t viewer_max_quads = HtmlReportInput{}.viewer_max_quads;  // --viewer-max-quads (with --html)
    std::string memory;  // --memory: empty = no budget
    std::string scratch; // --scratch: where the out-of-core passes keep their files (default: beside OUT)
    std::shared_ptr<FeatureOptions> features;  // feature_options.h
    std::vector<uint32_t> quads;
    std::string ratio = "0.25";  // --ratio: 0.25 or 25%
    bool json = false;    // --json: a summary object on stdout
    bool strict = false;  // --strict: a level not reached is an error (exit 7), not a warning
    uint32_t levels = 4;
    double max_error = -1;  // < 0: none
    double alpha_q = -1, alpha_d = -1, alpha_v = -1;  // < 0: default
    std::string placement = "quadric";
    std::string valence_rule = "paper";
    bool no_polychords = false, no_quads = false, check = false;
    double pc_max_worst = SimplifySettings{}.polychord_max_worst;
    double pc_max_priority = SimplifySettings{}.polychord_max_priority;
    double tier_base = SimplifySettings{}.error_tier_base;
    double gate = SimplifySettings{}.error_gate;
    uint64_t samples = 200000;
    bool no_hausdorff = false;  // --no-hausdorff: no measure; the error estimate stands in (as out of core)
    GltfWriteSettings gltf;  // .glb / .gltf output: --qp --qn --qt --no-draco --keep-quads --split
    bool no_draco = false;
    bool no_smooth = false;  // skip the a-posteriori smoothing of levels 1.. (smooth.h)
    int threads = 0;         // --threads: TBB threads (0: all cores)
    uint32_t block_quads = 0;  // --block-quads (hidden, for tests): fixed block size, the budget's minimum not enforced
};

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

Status make_settings(const BuildOptions& o, SimplifySettings& s) {
    s.target_quads = o.quads;
    // Levels go finest first, each coarser than the one before (level_targets sorts and drops repeats): say
    // so when the list given is not already in that order.
    for (size_t i = 1; i < o.quads.size(); ++i)
        if (o.quads[i] >= o.quads[i - 1]) {
            std::vector<uint32_t> q = o.quads;
            std::sort(q.begin(), q.end(), std::greater<uint32_t>());
            q.erase(std::unique(q.begin(), q.end()), q.end());
            std::string list;
            for (uint32_t x : q) list += (list.empty() ? "" : ",") + std::to_string(x);
            spdlog::warn("build: --quads taken as {} (finest first, repeats dropped)", list);
            break;
        }
    if (Status st = parse_ratio(o.ratio, "build: --ratio", s.target_ratio); !st) return st;
    s.levels = o.levels;
    if (o.max_error >= 0) s.max_error = o.max_error;
    // Alphas: the ones not given share what the given ones leave, in the default proportions; the
    // three are then scaled to sum to 1.
    const PriorityWeights def;
    double a[3] = {o.alpha_q, o.alpha_d, o.alpha_v};
    const double d[3] = {def.alpha_q, def.alpha_d, def.alpha_v};
    double given = 0, rest = 0;
    for (int i = 0; i < 3; ++i) (a[i] >= 0 ? given : rest) += a[i] >= 0 ? a[i] : d[i];
    if (given > 1 + 1e-9 && rest > 0)
        return Status::error(ErrorKind::usage, "build: the alphas given sum to more than 1");
    for (int i = 0; i < 3; ++i)
        if (a[i] < 0) a[i] = rest > 0 ? (1 - given) * d[i] / rest : 0;
    s.weights.alpha_q = a[0];
    s.weights.alpha_d = a[1];
    s.weights.alpha_v = a[2];
    if (!s.weights.normalize()) return Status::error(ErrorKind::usage, "build: the alphas must not be negative");
    if (o.placement == "quadric") s.placement = Placement::quadric;
    else if (o.placement == "midpoint") s.placement = Placement::midpoint;
    else return Status::error(ErrorKind::usage, "build: --placement must be quadric or midpoint");
    if (o.valence_rule == "paper") s.weights.rule = ValenceRule::paper;
    else if (o.valence_rule == "signed") s.weights.rule = ValenceRule::signed_change;
    else return Status::error(ErrorKind::usage, "build: --valence-rule must be paper or signed");
    s.polychords = !o.no_polychords;
    s.quad_collapses = !o.no_quads;
    s.polychord_max_worst = o.pc_max_worst;
    s.polychord_max_priority = o.pc_max_priority;
    s.error_tier_base = o.tier_base;
    s.error_gate = o.gate;
    s.check_levels = o.check;
    return Status::ok();
}

nlohmann::json rejects_json(const uint64_t* now, const uint64_t* before) {
    nlohmann::json j = nlohmann::json::object();
    for (size_t r = 1; r < size_t(Reject::count); ++r) {
        const uint64_t n = now[r] - (before ? before[r] : 0);
        if (n) j[reject_name(Reject(r))] = n;
    }
    return j;
}

nlohmann::json level_json(const LodLevel& level, const LodLevel* prev, const MeshStats& stats, const HausdorffResult& hd) {
    nlohmann::json j = stats_to_json(stats);
    const LevelInfo& i = level.info;
    j["level"] = i.index;
    j["target"] = i.target;
    j["reached"] = i.reached;
    j["reason"] = stop_reason_name(i.reason);
    j["error"] = i.error;
    j["seconds"] = i.seconds;
    j["total_seconds"] = i.total_seconds;
    const OpCounts zero_ops;
    const RejectCounts zero_rej;
    const OpCounts& po = prev ? prev->info.ops : zero_ops;
    const RejectCounts& pr = prev ? prev->info.rejects : zero_rej;
    j["operations"] = {{"polychord", i.ops.polychord - po.polychord},
                       {"polychord_quads", i.ops.polychord_quads - po.polychord_quads},
                       {"quad", i.ops.quad - po.quad},
                       {"doublet", i.ops.doublet - po.doublet},
                       {"feature_turn", i.ops.feature_turns - po.feature_turns}};  // 2 quads each
    j["rejections"] = {{"polychord", rejects_json(i.rejects.polychord, pr.polychord)},
                       {"quad", rejects_json(i.rejects.quad, pr.quad)},
                       {"doublet", rejects_json(i.rejects.doublet, pr.doublet)},
                       {"feature_turn", rejects_json(i.rejects.feature_turn, pr.feature_turn)},
                       {"over_max_error", i.rejects.over_max_error - pr.over_max_error},
                       {"overshoot", i.rejects.overshoot - pr.overshoot},
                       {"polychord_ineligible", i.rejects.polychord_ineligible - pr.polychord_ineligible}};
    j["hausdorff"] = hausdorff_to_json(hd);
    return j;
}

// Where Hausdorff is not measured (out of core, --no-hausdorff) a level's glTF extras carry the
// simplifier's estimate (relative to the diagonal), marked by error_source; the input level has none.
const char* const kEstimateOutOfCore =
    "estimate: the largest RMS quadric distance of the collapses (Hausdorff not measured out of core)";
const char* const kEstimateNoHausdorff =
    "estimate: the largest RMS quadric distance of the collapses (Hausdorff not measured: --no-hausdorff)";
void set_estimated_error(LodLevelOut& out, size_t index, double estimate, double diagonal, const char* source) {
    out.error_rel = index == 0 ? 0.0 : estimate;
    out.error_abs = out.error_rel * diagonal;
    out.error_source = index == 0 ? nullptr : source;
}

// Atomic (atomic_file.h): a full disk leaves no partial report and keeps an old one.
Status write_text(const std::string& path, const std::string& text) {
    AtomicFile f;
    if (Status s = f.open(path); !s) return s;
    f.write(text);
    return f.commit();
}

// The --json summary: what a bake system needs to know without parsing logs or the report.
struct BuildSummary {
    nlohmann::json j = nlohmann::json::object();
};

// A last level short of its target: an error with --strict (nothing written), a warning otherwise.
Status check_last_level(const BuildOptions& o, const LevelInfo& last) {
    if (last.reached) return Status::ok();
    if (o.strict)
        return Status::error(ErrorKind::unreached,
                             o.input + ": level " + std::to_string(last.index) + ": target " + std::to_string(last.target) +
                                 " not reached, stopped at " + std::to_string(last.quads) + " quads (" +
                                 stop_reason_name(last.reason) + "); nothing written (--strict)");
    spdlog::warn("level {}: target {} not reached, stopped at {} quads ({})", last.index, last.target, last.quads,
                 stop_reason_name(last.reason));
    return Status::ok();
}

// The chain as OUT (.glb/.gltf) with the command's glTF options and a progress display per level.
Status write_chain_gltf(const BuildOptions& o, const std::vector<LodLevelOut>& out, GltfWriteResult& written,
                        uint64_t budget = 0) {
    GltfWriteSettings gs = o.gltf;
    gs.draco = !o.no_draco;
    if (budget > 0) gs.streamed_chunk_quads = chunk_quads_for_budget(budget);
    gs.material_source = o.input;
    Progress progress("write", "levels");
    gs.progress = [&](size_t done, size_t levels) { progress.update(double(done) / double(levels), done); };
    return write_gltf_lods(o.output, out, gs, &written);
}

// --obj-dir DIR, created with its parents when missing.
Status make_obj_dir(const std::string& dir) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) return Status::io(dir + ": cannot create the directory: " + ec.message());
    return Status::ok();
}

// Seconds of the block passes (the in-core phase and the level writes excluded).
double block_seconds(const BlockResult& r) {
    double t = 0;
    for (const BlockPassInfo& p : r.passes) t += p.seconds;
    return t;
}

// The file-backed path (cmd_build_ooc.h): a PLY, OBJ or OFF quad input whose in-core working set is above --memory is never
// read into memory. Levels too large for the budget go from scratch files into the glTF output; the others
// are soups. Not on this path: Hausdorff (null in --json and --report: the input is not in memory; the glTF
// extras carry the simplifier's error estimate, marked by error_source), smoothing, --html and feature
// options (--obj-dir levels are written from the store as they come).
Status run_build_streamed(const BuildOptions& o, const SimplifySettings& settings, uint64_t budget, bool gltf_out,
                          const WorkingSet& in_core, BuildSummary& summary, Clock::time_point t0) {
    if (!o.html.empty())
        return Status::error(ErrorKind::usage, o.input + ": --html is not available out of core "
                                                         "(the levels are not all held in memory)");
    if (!o.features->file.empty() || o.features->angle_deg > 0 || o.features->seams || o.features->materials)
        return Status::error(ErrorKind::usage, o.input + ": feature options are not available out of core yet");
    StreamedBuildOptions so;
    so.budget = budget;
    so.input = o.input;
    so.output = o.output;
    so.scratch_dir = o.scratch;
    so.want_streamed = gltf_out;
    so.keep_quads = o.gltf.keep_quads;
    so.check = o.check;
    so.threads = o.threads;
    so.block_quads = o.block_quads;
    so.obj_dir = o.obj_dir;
    if (!o.obj_dir.empty())
        if (Status s = make_obj_dir(o.obj_dir); !s) return s;
    std::string parent = o.scratch.empty() ? ScratchDir::default_parent(o.output) : o.scratch;
    ScratchDir scratch;
    if (Status s = scratch.create(parent); !s) return s;
    StreamedChain chain;
    {
        // The in-core phase's progress, from its first call (the block passes report their own).
        std::unique_ptr<Progress> progress;
        SimplifySettings cfg = settings;
        uint32_t start = 0, final_target = 0;
        cfg.progress = [&](uint32_t live, uint32_t) {
            if (!progress) {
                progress = std::make_unique<Progress>("simplify, in core", "quads");
                start = live;
                // chain.levels[0] (the input) is there before any simplification.
                const std::vector<uint32_t> t = level_targets(settings, chain.levels.at(0).info.quads);
                final_target = t.empty() ? start : std::min(start, t.back());
            }
            const uint32_t removed = start - std::min(live, start);
            progress->update(start > final_target ? std::min(1.0, double(removed) / double(start - final_target)) : 1.0,
                             removed);
        };
        if (Status s = build_lod_chain_streamed(cfg, so, scratch, chain); !s) return s;
    }
    spdlog::info("{}: out of core: Hausdorff distances not measured (the input is not held in memory: null in "
                 "--json and --report; the glTF extras carry the simplifier's error estimate)", o.input);
    if (!o.no_smooth) spdlog::info("{}: out of core: levels not smoothed (smoothing projects onto the whole input)", o.input);
    const StreamedLevel& last_level = chain.levels.back();
    const LevelInfo& last = last_level.info;
    spdlog::info("{}: {} -> {} quads in {} levels, {:.3f} s ({})", o.input, chain.result.input_quads,
                 chain.result.final_quads, chain.levels.size() - 1, since(t0), stop_reason_name(chain.result.reason));
    if (Status s = check_last_level(o, last); !s) return s;

    std::vector<nlohmann::json> stats(chain.levels.size());
    for (size_t i = 0; i < chain.levels.size(); ++i)
        if (chain.levels[i].in_memory && (gltf_out || !o.report.empty()))
            stats[i] = stats_to_json(compute_stats(chain.levels[i].mesh));
    GltfWriteResult written;
    if (gltf_out) {
        std::vector<LodLevelOut> out(chain.levels.size());
        for (size_t i = 0; i < chain.levels.size(); ++i) {
            const StreamedLevel& l = chain.levels[i];
            if (l.in_memory) out[i].soup = &l.mesh;
            else out[i].streamed = &l.file;
            set_estimated_error(out[i], i, l.info.error, chain.diagonal, kEstimateOutOfCore);
            out[i].stats = stats[i];
        }
        if (Status s = write_chain_gltf(o, out, written, budget); !s) return s;
    } else {
        if (!last_level.in_memory)
            return Status::error(ErrorKind::budget, o.input + ": the last level (" + std::to_string(last.quads) +
                                                        " quads) does not fit --memory " + format_size(budget) +
                                                        ": write a .glb or .gltf, or ask for more levels");
        if (Status s = write_mesh(o.output, last_level.mesh); !s) return s;
    }

    nlohmann::json levels = nlohmann::json::array();
    for (size_t i = 0; i < chain.levels.size(); ++i) {
        const LevelInfo& li = chain.levels[i].info;
        nlohmann::json l = {{"level", li.index},      {"target", li.target},
                            {"quads", li.quads},      {"reached", i == 0 || li.reached},
                            {"reason", i == 0 ? "input" : stop_reason_name(li.reason)},
                            {"hausdorff", nullptr},   {"hausdorff_rel", nullptr},
                            {"error_estimate", li.error},
                            {"in_memory", chain.levels[i].in_memory},
                            {"seconds", li.seconds}};
        if (i < written.level_bytes.size()) l["bytes"] = written.level_bytes[i];
        levels.push_back(l);
    }
    const IngestReport& ir = chain.ingest;
    const nlohmann::json ooc = {{"budget", budget},
                                {"in_core_store_bytes", in_core.store},
                                {"in_core_working_set_bytes", in_core.total()},
                                {"block_passes", chain.blocks.passes.size()},
                                {"block_levels", chain.blocks.block_levels},
                                {"in_core_from_quads", chain.blocks.in_core_from_quads},
                                {"scratch_bytes_written", ir.bytes_written},
                                {"ingest_seconds", ir.seconds_read + ir.seconds_clean + ir.seconds_vertex_order +
                                                       ir.seconds_face_order + ir.seconds_twins + ir.seconds_links},
                                {"block_seconds", block_seconds(chain.blocks)},
                                {"hausdorff", "not measured: the input is not held in memory"},
                                {"smoothing", "off"}};
    nlohmann::json& j = summary.j;
    j["input"] = o.input;
    j["output"] = o.output;
    j["input_faces"] = ir.input_faces;
    j["split"] = false;
    j["input_quads"] = chain.result.input_quads;
    j["final_quads"] = chain.result.final_quads;
    j["stop_reason"] = stop_reason_name(chain.result.reason);
    j["all_reached"] = last.reached;
    j["levels"] = levels;
    j["out_of_core"] = ooc;
    if (gltf_out) j["file_bytes"] = written.file_bytes;
    j["seconds"] = since(t0);

    if (!o.report.empty()) {
        nlohmann::json r;
        r["input"] = o.input;
        r["input_faces"] = ir.input_faces;
        r["split"] = false;
        r["cleaning"] = {{"degenerate_faces", ir.degenerate_faces},         {"nonmanifold_edges", ir.nonmanifold_edges},
                         {"same_direction_edges", ir.same_direction_edges}, {"nonmanifold_vertices", ir.nonmanifold_vertices},
                         {"unreferenced_vertices", ir.unreferenced_vertices}};
        r["out_of_core"] = ooc;
        r["stop_reason"] = stop_reason_name(chain.result.reason);
        r["input_quads"] = chain.result.input_quads;
        r["final_quads"] = chain.result.final_quads;
        nlohmann::json rl = nlohmann::json::array();
        for (size_t i = 0; i < chain.levels.size(); ++i) {
            nlohmann::json l = stats[i].is_null() ? nlohmann::json::object() : stats[i];
            const LevelInfo& li = chain.levels[i].info;
            l["level"] = li.index;
            l["target"] = li.target;
            l["quads"] = li.quads;
            l["reached"] = i == 0 || li.reached;
            l["reason"] = i == 0 ? "input" : stop_reason_name(li.reason);
            l["error"] = li.error;
            l["seconds"] = li.seconds;
            l["total_seconds"] = li.total_seconds;
            l["hausdorff"] = nullptr;
            rl.push_back(l);
        }
        r["levels"] = rl;
        if (Status s = write_text(o.report, r.dump(2) + "\n"); !s) return s;
    }
    return Status::ok();
}

Status run_build(const BuildOptions& o, BuildSummary& summary) {
    const Clock::time_point t0 = Clock::now();
    SimplifySettings settings;
    if (Status s = make_settings(o, settings); !s) return s;
    const std::string ext = mesh_extension(o.output);
    const bool gltf_out = ext == ".glb" || ext == ".gltf";
    if (ext != ".obj" && ext != ".ply" && !gltf_out)
        return Status::error(ErrorKind::usage, o.output + ": OUT must end in .glb, .gltf, .obj or .ply");
    for (int q : {o.gltf.qp, o.gltf.qn, o.gltf.qt})
        if (q < 1 || q > 30) return Status::error(ErrorKind::usage, "build: --qp, --qn and --qt must be 1..30");

    // Every file asked for goes into a directory that exists: checked before any work, so that a typo in
    // the last option does not leave the first outputs written.
    for (const std::string* p : {&o.output, &o.report, &o.html}) {
        if (p->empty()) continue;
        const std::filesystem::path parent = std::filesystem::path(*p).parent_path();
        std::error_code ec;
        if (parent.empty() || std::filesystem::is_directory(parent, ec)) continue;
        const bool exists = std::filesystem::exists(parent, ec);
        return Status::io(*p + ": cannot write: " + parent.string() + ": " + std::strerror(exists ? ENOTDIR : ENOENT));
    }

    uint64_t budget = 0;
    if (!o.memory.empty())
        if (Status s = parse_size(o.memory, budget); !s)
            return Status::error(ErrorKind::usage, "build: --memory: " + s.message());

    // A PLY, OBJ or OFF input is sized from its header (PLY, OFF) or a counting pass (OBJ): above the budget it
    // takes the file-backed path, which streams it (faces other than quads are refused there).
    const std::string in_ext = mesh_extension(o.input);
    if (budget > 0 && (in_ext == ".ply" || in_ext == ".obj" || in_ext == ".off")) {
        WorkingSetInput wi;
        bool uv = false;
        if (Status s = in_ext == ".ply" ? read_ply_counts(o.input, wi.vertices, wi.quads, uv)
                                        : read_text_counts(o.input, wi.vertices, wi.quads, uv);
            !s)
            return s;
        wi.ratio = settings.target_ratio;
        const WorkingSet need = in_core_working_set(wi);
        const uint64_t in_core = in_core_command_bytes(wi);
        if (in_core > budget) {
            if (o.block_quads == 0)
                if (Status s = check_out_of_core_budget(budget, wi, o.input); !s) return s;
            spdlog::info("{}: the in-core build needs {} (working set {}, then 1 KiB per quad to measure and write), "
                         "above --memory {}: streaming the input into scratch files, simplifying in blocks while a "
                         "level does not fit", o.input, format_size(in_core), format_size(need.total()),
                         format_size(budget));
            if (uv) spdlog::warn("{}: out of core: texture coordinates are not kept", o.input);
            return run_build_streamed(o, settings, budget, gltf_out, need, summary, t0);
        }
    }

    // Read; split anything that is not a quad into quads.
    PolygonSoup input;
    {
        Progress progress("read", "MB");
        ReadSettings read;
        read.progress = [&](uint64_t done, uint64_t total) {
            progress.update(total ? double(done) / double(total) : 1.0, done >> 20);
        };
        if (Status s = read_mesh(o.input, input, read); !s) return s;
    }
    if (Status s = o.features->read_file(input); !s) return s;
    bool all_quads = true;
    for (size_t f = 0; f < input.num_faces() && all_quads; ++f) all_quads = input.face_size(f) == 4;
    PolygonSoup split;
    if (!all_quads) {
        if (Status s = catmull_clark_split(input, split); !s) return s;
        spdlog::info("{}: not all quads: split into {} quads (Catmull-Clark)", o.input, split.num_faces());
    }

    // Memory budget: an input above it that is not quads, or is glTF, is refused (the file-backed path streams
    // quads from PLY, OBJ and OFF), stating the
    // block path's minimum first when the budget is below even that.
    if (budget > 0) {
        const PolygonSoup& q = all_quads ? input : split;
        WorkingSetInput wi;
        wi.quads = q.num_faces();
        wi.vertices = q.num_vertices();
        wi.uvs = !q.corner_uv.empty();
        wi.normals = !q.corner_nrm.empty();
        wi.ratio = settings.target_ratio;
        const uint64_t in_core = in_core_command_bytes(wi);
        if (in_core > budget) {
            // Too big for the budget in core: block passes (block_simplify.h), or refused below their minimum.
            if (o.block_quads == 0)
                if (Status s = check_out_of_core_budget(budget, wi, o.input); !s) return s;
            return Status::error(ErrorKind::budget, o.input + ": out-of-core input must be quads in PLY, OBJ or OFF (this one "
                                                        "needs a split or is glTF: convert with `qlod build " +
                                                        o.input + " -o FILE.ply --levels 0` without --memory)");
        }
    }

    // Store.
    QuadStore store;
    if (Status s = store.init(); !s) return s;
    BuildReport br;
    if (Status s = build_store(all_quads ? input : split, store, br); !s) return s;
    o.features->annotate(store);
    split = PolygonSoup();
    const double prep_seconds = since(t0);

    // Simplify, with a progress bar (or periodic lines) over the quads removed.
    const uint32_t input_quads = store.live_faces;
    const std::vector<uint32_t> targets = level_targets(settings, input_quads);
    const uint32_t final_target = targets.empty() ? input_quads : targets.back();
    LodChain chain;
    {
        Progress progress("simplify", "quads");
        settings.progress = [&](uint32_t live, uint32_t) {
            const uint32_t removed = input_quads - std::min(live, input_quads);
            progress.update(input_quads > final_target ? double(removed) / double(input_quads - final_target) : 1.0,
                            removed);
        };
        if (Status s = build_lod_chain(store, settings, chain); !s) {
            return s;
        }
    }
    settings.progress = nullptr;
    chain.levels[0].info.seconds = prep_seconds;
    const LevelInfo& last = chain.levels.back().info;
    spdlog::info("{}: {} -> {} quads in {} levels, {:.3f} s ({})", o.input, chain.result.input_quads,
                 chain.result.final_quads, chain.levels.size() - 1, last.total_seconds,
                 stop_reason_name(chain.result.reason));
    if (Status s = check_last_level(o, last); !s) return s;

    // Smooth every level but the input (Daniels et al. Sec. 3.5, Zhang et al. 2007), on the input's surface.
    if (!o.no_smooth && chain.levels.size() > 1) {
        SurfaceProjector surface;
        surface.build(input);
        Progress progress("smooth", "levels");
        const size_t n = chain.levels.size() - 1;
        for (size_t i = 1; i < chain.levels.size(); ++i) {
            SmoothResult sr;
            SmoothSettings smoothing;
            smoothing.progress = [&](uint32_t done, uint32_t iterations) {
                progress.update((double(i - 1) + (iterations ? double(done) / iterations : 1.0)) / double(n), i - 1);
            };
            if (Status s = smooth_quads(chain.levels[i].mesh, &surface, smoothing, &sr); !s) return s;
            spdlog::debug("level {}: smoothing: mean scaled Jacobian {:.4f} -> {:.4f}, {} moves", i, sr.sj_mean_before,
                          sr.sj_mean_after, sr.moves);
        }
    }

    // Write.
    if (!o.obj_dir.empty()) {
        if (Status s = make_obj_dir(o.obj_dir); !s) return s;
        for (const LodLevel& l : chain.levels)
            if (Status s = write_mesh(o.obj_dir + "/lod" + std::to_string(l.info.index) + ".obj", l.mesh); !s) return s;
    }
    // The measured error of every level (the glTF extras and the report).
    if (o.no_hausdorff)
        spdlog::info("{}: Hausdorff distances not measured (--no-hausdorff: null in --json and --report; the glTF "
                     "extras carry the simplifier's error estimate)", o.input);
    std::vector<HausdorffResult> hd(chain.levels.size());
    if (!o.no_hausdorff && (gltf_out || !o.report.empty() || o.json || !o.html.empty())) {
        HausdorffSettings hs;
        hs.face_samples = o.samples;
        Progress progress("measure", "levels");
        const HausdorffReference reference(input);  // the input's BVH, built once for every level
        for (size_t i = 0; i < chain.levels.size(); ++i) {
            hd[i] = reference.measure(chain.levels[i].mesh, hs);
            progress.update(double(i + 1) / double(chain.levels.size()), i + 1);
        }
    }
    // The figures of every level, once: the glTF extras, the report and the HTML page all show them.
    std::vector<MeshStats> stats;
    if (gltf_out || !o.report.empty() || !o.html.empty())
        for (const LodLevel& l : chain.levels) stats.push_back(compute_stats(l.mesh));
    GltfWriteResult written;
    if (gltf_out) {
        std::vector<LodLevelOut> out(chain.levels.size());
        const double diagonal = stats.empty() ? 0.0 : stats[0].bbox_diagonal;  // the input's
        for (size_t i = 0; i < chain.levels.size(); ++i) {
            out[i].soup = &chain.levels[i].mesh;
            out[i].error_abs = hd[i].max;
            out[i].error_rel = hd[i].max_rel;
            if (o.no_hausdorff)  // the simplifier's estimate, marked so (as out of core)
                set_estimated_error(out[i], i, chain.levels[i].info.error, diagonal, kEstimateNoHausdorff);
            out[i].stats = stats_to_json(stats[i]);
        }
        if (Status s = write_chain_gltf(o, out, written); !s) return s;
    } else if (Status s = write_mesh(o.output, chain.levels.back().mesh); !s) {
        return s;
    }

    // The visual report: the same levels, errors and bytes as the glTF file.
    if (!o.html.empty()) {
        HtmlReportInput hr;
        hr.title = std::filesystem::path(o.input).filename().string();
        hr.source = o.input + " -> " + o.output;
        hr.figures_note = "Measured by qlod build on the levels it wrote (Hausdorff: symmetric, sampled, to the input).";
        hr.viewer_max_quads = o.viewer_max_quads;
        for (size_t i = 0; i < chain.levels.size(); ++i) {
            HtmlReportLevel l;
            l.soup = &chain.levels[i].mesh;
            l.stats = &stats[i];
            l.error_abs = hd[i].max;
            l.error_rel = hd[i].max_rel;
            if (i < written.level_bytes.size()) l.bytes = int64_t(written.level_bytes[i]);
            hr.levels.push_back(l);
        }
        if (Status s = write_html_report(hr, o.html); !s) return s;
    }

    // Summary (printed by the caller with --json).
    {
        nlohmann::json& j = summary.j;
        j["input"] = o.input;
        j["output"] = o.output;
        j["input_faces"] = input.num_faces();
        j["split"] = !all_quads;
        j["input_quads"] = chain.result.input_quads;
        j["final_quads"] = chain.result.final_quads;
        j["stop_reason"] = stop_reason_name(chain.result.reason);
        j["all_reached"] = last.reached;
        nlohmann::json levels = nlohmann::json::array();
        for (size_t i = 0; i < chain.levels.size(); ++i) {
            const LevelInfo& li = chain.levels[i].info;
            nlohmann::json l = {{"level", li.index},       {"target", li.target},
                                {"quads", li.quads},       {"reached", i == 0 || li.reached},
                                {"reason", i == 0 ? "input" : stop_reason_name(li.reason)},
                                {"hausdorff", hd[i].max},  {"hausdorff_rel", hd[i].max_rel},
                                {"seconds", li.seconds}};
            if (o.no_hausdorff) {
                l["hausdorff"] = l["hausdorff_rel"] = nullptr;
                l["error_estimate"] = li.error;
            }
            if (i < written.level_bytes.size()) l["bytes"] = written.level_bytes[i];
            levels.push_back(l);
        }
        j["levels"] = levels;
        if (gltf_out) j["file_bytes"] = written.file_bytes;
        j["seconds"] = since(t0);
    }

    // Report.
    if (!o.report.empty()) {
        nlohmann::json r;
        r["input"] = o.input;
        r["input_faces"] = input.num_faces();
        r["split"] = !all_quads;
        r["cleaning"] = {{"degenerate_faces", br.degenerate_faces},         {"duplicate_faces", br.duplicate_faces},
                         {"nonmanifold_edges", br.nonmanifold_edges},       {"nonmanifold_vertices", br.nonmanifold_vertices},
                         {"unreferenced_vertices", br.unreferenced_vertices}, {"flipped_faces", br.flipped_faces},
                         {"orientation_conflicts", br.orientation_conflicts}};
        const PriorityWeights& w = settings.weights;
        r["settings"] = {{"alpha_q", w.alpha_q},
                         {"alpha_d", w.alpha_d},
                         {"alpha_v", w.alpha_v},
                         {"valence_rule", o.valence_rule},
                         {"placement", o.placement},
                         {"targets", level_targets(settings, chain.result.input_quads)},
                         {"polychord_max_worst", settings.polychord_max_worst},
                         {"polychord_max_priority", settings.polychord_max_priority},
                         {"error_rule", "error: largest RMS quadric distance of a collapse / bbox diagonal"}};
        if (std::isfinite(settings.max_error)) r["settings"]["max_error"] = settings.max_error;
        r["stop_reason"] = stop_reason_name(chain.result.reason);
        r["input_quads"] = chain.result.input_quads;
        r["final_quads"] = chain.result.final_quads;
        r["queue_bytes"] = chain.result.peak_queue_bytes;
        nlohmann::json levels = nlohmann::json::array();
        for (size_t i = 0; i < chain.levels.size(); ++i) {
            nlohmann::json l = level_json(chain.levels[i], i > 1 ? &chain.levels[i - 1] : nullptr, stats[i], hd[i]);
            if (o.no_hausdorff) l["hausdorff"] = nullptr;
            levels.push_back(l);
        }
        r["levels"] = levels;
        if (o.no_hausdorff) r["hausdorff"] = "not measured: --no-hausdorff";
        if (Status s = write_text(o.report, r.dump(2) + "\n"); !s) return s;
    }
    return Status::ok();
}

}  // namespace

void add_build_command(CLI::App& app, Runner& run) {
    auto o = std::make_shared<BuildOptions>();
    CLI::App* cmd = app.add_subcommand("build", "Build a chain of quad levels of detail (QMS simplification)");
    cmd->add_option("INPUT", o->input, "Mesh to simplify (OBJ, PLY, OFF, glTF); non-quad faces are split first")
        ->required();
    cmd->add_option("-o,--output", o->output,
                    "The whole chain as a .glb or .gltf (MSFT_lod, Draco), or the last level as a quad .obj or .ply")
        ->required();
    cmd->add_option("--qp", o->gltf.qp, "glTF: Draco position quantization bits")->capture_default_str();
    cmd->add_option("--qn", o->gltf.qn, "glTF: Draco normal quantization bits")->capture_default_str();
    cmd->add_option("--qt", o->gltf.qt, "glTF: Draco texture coordinate quantization bits")->capture_default_str();
    cmd->add_flag("--no-smooth", o->no_smooth, "Skip the a-posteriori smoothing of the levels (Zhang et al. 2007)");
    cmd->add_flag("--no-draco", o->no_draco, "glTF: plain accessors instead of KHR_draco_mesh_compression");
    cmd->add_flag("--keep-quads", o->gltf.keep_quads,
                  "glTF: triangles as quad pairs (FB_ngon_encoding) and Draco sequential encoding, so a reader "
                  "rebuilds the quads");
    cmd->add_flag("--split", o->gltf.split, "glTF: also write one standalone file per level, <stem>_lod<k>.<ext>");
    cmd->add_option("--obj-dir", o->obj_dir,
                    "Also write every level as DIR/lodK.obj (lod0: the cleaned input; out of core each level as it "
                    "comes, from the store)");
    cmd->add_option("--report", o->report, "Write a JSON report: per level the stats, Hausdorff distance to the "
                                           "input, seconds, operations and rejections");
    auto* ratio = cmd->add_option("--ratio", o->ratio, "Each level keeps this share of the previous level's quads "
                                                       "(0.25 or 25%)")
                      ->capture_default_str();
    auto* levels = cmd->add_option("--levels", o->levels, "Number of levels after the input")->capture_default_str();
    cmd->add_option("--quads", o->quads, "Explicit target quad counts, e.g. 10000,2500,600")
        ->delimiter(',')
        ->excludes(ratio)
        ->excludes(levels);
    cmd->add_option("--max-error", o->max_error,
                    "Refuse collapses whose RMS quadric distance exceeds this fraction of the bbox diagonal "
                    "(0.002 or 0.2%)")
        ->transform(fraction_or_percent());
    // The defaults shown (CLI11's default_str, as capture_default_str shows the others) from
    // PriorityWeights itself, so that the help cannot drift from them; the options hold -1 until given.
    auto shown = [](double v) {
        std::ostringstream s;
        s << v;
        return s.str();
    };
    const PriorityWeights def;
    cmd->add_option("--alpha-q", o->alpha_q, "Weight of the quadric error term")->default_str(shown(def.alpha_q));
    cmd->add_option("--alpha-d", o->alpha_d, "Weight of the collapsed length term")->default_str(shown(def.alpha_d));
    cmd->add_option("--alpha-v", o->alpha_v, "Weight of the valence term")->default_str(shown(def.alpha_v));
    cmd->add_option("--placement", o->placement, "Merged vertex position: quadric or midpoint")->capture_default_str();
    cmd->add_option("--valence-rule", o->valence_rule, "E_v: paper (deteriorations only) or signed")
        ->capture_default_str();
    cmd->add_flag("--no-polychords", o->no_polychords, "Quad and doublet collapses only");
    cmd->add_flag("--no-quad-collapses", o->no_quads, "Poly-chord and doublet collapses only");
    cmd->add_option("--polychord-max-worst", o->pc_max_worst, "Poly-chord eligibility: worst valence charge")
        ->capture_default_str();
    cmd->add_option("--polychord-max-priority", o->pc_max_priority, "Poly-chord eligibility: largest E(p)")
        ->capture_default_str();
    cmd->add_option("--error-tier-base", o->tier_base, "Error tiers above the gate: factor of E_q per tier")
        ->capture_default_str();
    cmd->add_option("--error-gate", o->gate, "Collapses costing more than this share of the level's edge length "
                                             "wait (0.3 or 30%; 0: off, the paper's pure E order)")
        ->capture_default_str()
        ->transform(fraction_or_percent());
    cmd->add_option("--memory", o->memory,
                    "Memory budget, e.g. 2G or 512M: when the in-core working set is larger the mesh is simplified "
                    "in blocks first; a budget below the blocks' minimum is refused up front (exit 5), stating it");
    cmd->add_option("--scratch", o->scratch, "Directory for the out-of-core passes' files (default: beside OUT; "
                                             "removed at the end)");
    cmd->add_option("--threads", o->threads, "Threads (TBB; 0: all cores); the output is the same for any count")
        ->capture_default_str();
    cmd->add_option("--block-quads", o->block_quads, "Tests: out-of-core blocks of this many quads (the budget's "
                                                     "minimum is not enforced)")
        ->group("");
    CLI::Option* samples = cmd->add_option("--hausdorff-samples", o->samples,
                                           "Face samples per direction for the report's Hausdorff")
                               ->capture_default_str();
    CLI::Option* no_hd = cmd->add_flag("--no-hausdorff", o->no_hausdorff,
                                       "Do not measure the levels against the input (a bake that needs no figures: "
                                       "null Hausdorff in --json and --report; the glTF extras carry the "
                                       "simplifier's error estimate, as out of core)");
    no_hd->excludes(samples);
    o->features = add_feature_options(cmd);
    cmd->add_option("--html", o->html, "Also write the visual report (as `qlod view` makes): per level table, "
                                       "Fig. 7 histograms, an interactive viewer of the chain")
        ->excludes(no_hd);
    cmd->add_option("--viewer-max-quads", o->viewer_max_quads,
                    "With --html: leave levels with more quads out of the page's 3D viewer (about 70 bytes of page "
                    "per quad); their table rows and charts stay; 0: no limit")
        ->capture_default_str();
    cmd->add_flag("--json", o->json, "Print a JSON summary on stdout: per level quads, reached, Hausdorff, bytes, "
                                       "seconds; on failure {ok: false, exit, error}");
    cmd->add_flag("--strict", o->strict, "A level whose target cannot be reached is an error (exit 7, nothing "
                                         "written) instead of a warning");
    cmd->add_flag("--check", o->check, "validate() the store at every level (slow on big meshes)");
    cmd->footer(
        "Examples:\n"
        "  qlod build spot_quadrangulated.obj -o spot.glb --report spot.json\n"
        "  qlod build spot_quadrangulated.obj -o spot_lod.obj --obj-dir lods\n"
        "  qlod build blub_quadrangulated.obj -o blub.glb --memory 2G --html blub.html --json > blub.json\n"
        "  qlod build bigguyhalf.off -o bigguy_lod.ply --quads 400,100 --max-error 2%\n"
        "Not reaching a target is not an error: the report says where and why the chain stopped.");
    cmd->callback([o, &run] {
        run = [o] {
            BuildSummary summary;
            std::unique_ptr<tbb::global_control> threads;
            if (o->threads > 0)
                threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                                size_t(o->threads));
            Status s = run_build(*o, summary);
            return finish(s, o->json, summary.j);
        };
    });
}

}  // namespace qlod::cli
