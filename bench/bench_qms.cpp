// SPDX-License-Identifier: MIT
// The "Must reach" benchmarks of the QMS issue: quality against the paper's Table 1 (Daniels et al.
// 2008), fidelity and speed against meshoptimizer's meshopt_simplify (Garland-Heckbert edge collapses
// on the same model cut into two triangles per quad, same budget: two triangles per quad), and peak
// resident memory. Every run uses the default SimplifySettings with the chain 1/4, 1/16, 1/64 of the
// input quads (target_ratio 0.25, levels 3). One fixed-format line per measurement, then a markdown
// table with the command that reproduces it. Modes:
//   --quality [--models DIR] [--samples N]   the four shared quad models: per level the quads reached,
//        % ideal, critical, worst valence, quads with a negative scaled Jacobian (input / level), sj
//        min and mean, Hausdorff max and mean to the input (relative to its bbox diagonal), seconds;
//        and per level meshopt_simplify from the input to 2 x (quads reached) triangles, Hausdorff side
//        by side and the ratio qlod / meshopt.
//   --speed FILE [--runs N] [--samples N]    the chain on FILE (split first when it is not all quads),
//        N runs (default 3), medians: simplify() seconds (quadrics, queues and every level; the level
//        snapshots store_to_soup makes are timed apart), against the meshopt chain (each level from
//        the previous one) on the same quads triangulated, budget 2 x target. --samples > 0 adds the
//        Hausdorff of each level of the last run for both.
//   --memory FILE / --memory-meshopt FILE    run in a fresh process each: load, keep only what the
//        simplifier takes (the store / index buffer + positions), reset VmHWM (/proc/self/clear_refs),
//        simplify the chain (no snapshots), read VmHWM. Bytes per input quad: input = VmRSS before -
//        VmRSS at start of main, work = VmHWM - VmRSS before, core = input + work.
//   --only NAME                              --quality on the models whose file name contains NAME only.
//   --trace NAME [--samples N]               diagnosis: the chain on that shared model, and after every
//        collapse the two one-sided Hausdorff maxima (level -> input, input -> level; N samples, default
//        20000); one line per collapse that raises either by more than 5 % (op, merged vertex, E_q, key).
//   --set KEY=VALUE (repeatable)             override one SimplifySettings field (tuning runs only; the
//        issue's figures use none; the tables' commands show them).
//   --split IN OUT [--times N]               N Catmull-Clark splits (on-surface points), written by
//        write_mesh (binary PLY for .ply): the large inputs of make_inputs.sh.
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <algorithm>
#include <malloc.h>
#include <string>
#include <vector>

#include <spdlog/spdlog.h>
#include <tbb/info.h>

#include "bench_util.h"
#include "build_store.h"
#include "catmull_clark.h"
#include "hausdorff.h"
#include "mesh_io.h"
#include "metrics.h"
#include "simplify.h"

using namespace qlod;
using namespace qlod::bench;

namespace {

uint64_t g_rss_start = 0;  // VmRSS at the start of main

[[noreturn]] void die(const Status& s) {
    std::fprintf(stderr, "error: %s\n", s.message().c_str());
    std::exit(1);
}

std::string command_line(int argc, char** argv) {
    std::string c;
    for (int i = 0; i < argc; ++i) {
        if (i) c += ' ';
        c += argv[i];
    }
    return c;
}

// The defaults with the chain of the issue (1/4, 1/16, 1/64), and the --set overrides (for tuning runs
// only; the figures use none).
SimplifySettings g_settings;
std::string g_overrides;  // "default settings", or the --set list
std::string g_only;       // --only: a substring of the model file names to run

SimplifySettings chain_settings() { return g_settings; }

bool set_option(const std::string& kv) {
    const size_t eq = kv.find('=');
    if (eq == std::string::npos) return false;
    const std::string k = kv.substr(0, eq);
    char* end = nullptr;
    const double v = std::strtod(kv.c_str() + eq + 1, &end);
    if (!end || *end) return false;
    SimplifySettings& s = g_settings;
    g_overrides += (g_overrides.empty() ? "settings: " : ", ") + kv;
    if (k == "error_gate") s.error_gate = v;
    else if (k == "error_tier_base") s.error_tier_base = v;
    else if (k == "move_gate") s.move_gate = v;
    else if (k == "move_fold") s.move_fold = v;
    else if (k == "alpha_q") s.weights.alpha_q = v;
    else if (k == "alpha_d") s.weights.alpha_d = v;
    else if (k == "alpha_v") s.weights.alpha_v = v;
    else if (k == "polychord_max_worst") s.polychord_max_worst = v;
    else if (k == "polychord_max_priority") s.polychord_max_priority = v;
    else if (k == "polychord_max_share") s.polychord_max_share = v;
    else if (k == "polychord_gate_factor") s.polychord_gate_factor = v;
    else if (k == "polychord_walk_credit") s.polychord_walk_credit = v;
    else if (k == "polychord_vs_quad") s.polychord_vs_quad = v != 0;
    else if (k == "polychord_margin") s.polychord_margin = v;
    else if (k == "max_valence") s.max_valence = uint32_t(v);
    else if (k == "doublet_loss") s.doublet_loss = v;
    else if (k == "deviation") s.deviation = v;
    else if (k == "crease_weight") s.quadric.crease_weight = v;
    else if (k == "crease_min") s.quadric.crease_min = v;
    else if (k == "boundary_weight") s.quadric.boundary_weight = v;
    else if (k == "levels") s.levels = uint32_t(v);
    else if (k == "polychords") s.polychords = v != 0;
    else if (k == "quad_collapses") s.quad_collapses = v != 0;
    else if (k == "improve_levels") s.improve_levels = v != 0;
    else if (k == "improve_interleaved") s.improve_interleaved = v != 0;
    else if (k == "improve_min_sj") s.improve.min_sj = v;
    else if (k == "improve_keep_irregular") s.improve.keep_irregular = v != 0;
    else if (k == "improve_vertex") s.improve.vertex_rotations = v != 0;
    else if (k == "improve_max_deviation") s.improve.max_deviation = v;  // rotation_deviation.h
    else if (k == "rotation_check_below_edge") s.rotation_check_below_edge = v;  // simplify.h
    else if (k == "valence_rule") s.weights.rule = v != 0 ? ValenceRule::signed_change : ValenceRule::paper;
    else return false;
    return true;
}

bool all_quads(const PolygonSoup& m) {
    for (size_t f = 0; f < m.num_faces(); ++f)
        if (m.face_size(f) != 4) return false;
    return true;
}

// Reads path; splits it once when it is not all quads. Seconds of each step in io_s / split_s.
void load_quads(const std::string& path, PolygonSoup& quads, double* io_s = nullptr, double* split_s = nullptr) {
    Clock c;
    PolygonSoup in;
    if (Status s = read_mesh(path, in); !s) die(s);
    if (io_s) *io_s = c.wall();
    c = Clock();
    if (all_quads(in)) {
        quads = std::move(in);
    } else {
        if (Status s = catmull_clark_split(in, quads); !s) die(s);
    }
    if (split_s) *split_s = c.wall();
}

void make_store(const PolygonSoup& quads, QuadStore& store) {
    store = QuadStore();
    if (Status s = store.init(); !s) die(s);
    BuildReport br;
    if (Status s = build_store(quads, store, br); !s) die(s);
}

// Critical points (interior vertices of valence other than 4) of an all-quad soup that have one of the
// opposite sign (3 against 5 or more) within one edge or across one quad diagonal: the pairs that a single
// collapse or rotation can cancel. The rest are isolated, and only a long move brings two together.
uint64_t paired_critical(const PolygonSoup& m) {
    const size_t nv = m.num_vertices();
    std::vector<std::pair<uint32_t, uint32_t>> edges;
    for (size_t f = 0; f < m.num_faces(); ++f) {
        const uint32_t n = m.face_size(f), *c = &m.corner_vert[m.face_start[f]];
        for (uint32_t k = 0; k < n; ++k) edges.emplace_back(std::min(c[k], c[(k + 1) % n]), std::max(c[k], c[(k + 1) % n]));
    }
    std::sort(edges.begin(), edges.end());
    std::vector<uint32_t> count(nv, 0);  // face sides per edge, to find boundary vertices
    std::vector<int> val(nv, 0);
    std::vector<uint8_t> border(nv, 0);
    for (size_t i = 0; i < edges.size();) {
        size_t j = i;
        while (j < edges.size() && edges[j] == edges[i]) ++j;
        ++val[edges[i].first], ++val[edges[i].second];
        if (j - i == 1) border[edges[i].first] = border[edges[i].second] = 1;
        i = j;
    }
    auto dev = [&](uint32_t v) { return border[v] ? 0 : val[v] - 4; };
    std::vector<uint8_t> paired(nv, 0);
    for (size_t f = 0; f < m.num_faces(); ++f) {
        if (m.face_size(f) != 4) continue;
        const uint32_t* c = &m.corner_vert[m.face_start[f]];
        for (uint32_t a = 0; a < 4; ++a)
            for (uint32_t b = 0; b < 4; ++b)  // the quad's edges and diagonals
                if (a != b && dev(c[a]) * dev(c[b]) < 0) paired[c[a]] = 1;
    }
    uint64_t n = 0;
    for (size_t v = 0; v < nv; ++v) n += paired[v];
    return n;
}

uint64_t negative_sj(const PolygonSoup& m) {
    uint64_t n = 0;
    for (size_t f = 0; f < m.num_faces(); ++f) {
        if (m.face_size(f) != 4) continue;
        const uint32_t* q = m.face(f);
        const Vec3f* p = m.positions.data();
        if (quad_scaled_jacobian(to_d(p[q[0]]), to_d(p[q[1]]), to_d(p[q[2]]), to_d(p[q[3]])) < 0) ++n;
    }
    return n;
}

std::string base_name(const std::string& path) {
    const size_t s = path.find_last_of('/');
    std::string b = s == std::string::npos ? path : path.substr(s + 1);
    const size_t d = b.find_last_of('.');
    return d == std::string::npos ? b : b.substr(0, d);
}

// ---------------------------------------------------------------------------------------------------
// Quality and fidelity.

struct PaperRow {
    const char* file;
    bool structured;
};
const PaperRow kModels[] = {{"quad/blub_quadrangulated.obj", true},
                            {"quad/spot_quadrangulated.obj", true},
                            {"quad/bigguyhalf.off", false},
                            {"quad/horse_quad.obj", false}};
// Issue 3's goals, % ideal vertices at 1/4, 1/16, 1/64, which it gives as the paper's Table 1 figures for its
// structured models "at the same reductions" (Bimba, Ra).
const double kBimba[3] = {94, 92, 89};
const double kRa[3] = {94, 90, 81};
// What Table 1 itself has at those reductions: Bimba 62.8k quads -> 15.5k (1/4.1) 94 %, 3.9k (1/16.1) 89 %,
// 970 (1/64.7) 80 %; Ra 3.9k -> 925 (1/4.2) 94 %, 450 (1/8.7) 90 % and 190 (1/20.5) 81 % around 1/16, and
// 95 quads (1/41) 69 %, its last row, before 1/64. The 92 and 89 for Bimba are its 1/8 and 1/16 rows,
// Ra's 90 and 81 its 1/8.7 and 1/20.5 rows.
const char* const kPaperAtReduction[3] = {"94 / 94", "89 / 81-90", "80 / <69"};

// Upper bounds on % ideal for a closed level of V vertices and Euler characteristic chi (sum over the
// vertices of 4 - valence is 4 chi, and no valence is below 3 or, with the valence cap, above 6): at least
// 4 chi critical points when chi > 0, 2 |chi| when chi < 0. "kept": the level keeps `kept` critical points
// (QMS on a structured input keeps its critical points: Ra's are 52, 52, 44, 36, 28 in Table 1).
double ideal_bound(uint64_t v, int64_t chi, uint64_t kept) {
    const uint64_t topo = chi > 0 ? uint64_t(4 * chi) : uint64_t(-2 * chi);
    const uint64_t c = std::max(topo, kept);
    return v > c ? 100.0 * double(v - c) / double(v) : 0.0;
}

struct QualityRow {
    std::string model;
    uint32_t level = 0, target = 0, quads = 0;
    MeshStats st;
    uint64_t neg = 0;
    double hd_max = 0, hd_mean = 0, seconds = 0;
    size_t mo_tris = 0;
    double mo_max = 0, mo_mean = 0;
};

int run_quality(const std::string& models, uint64_t samples, const std::string& cmd) {
    HausdorffSettings hs;
    hs.face_samples = samples;
    std::vector<QualityRow> rows;
    std::vector<uint64_t> neg_in;
    for (const PaperRow& m : kModels) {
        if (!g_only.empty() && std::string(m.file).find(g_only) == std::string::npos) continue;
        const std::string path = models + "/" + m.file;
        PolygonSoup quads;
        load_quads(path, quads);
        QuadStore store;
        make_store(quads, store);
        PolygonSoup in0;
        store_to_soup(store, in0);  // level 0: the cleaned input, the reference of every distance
        const std::string name = base_name(path);

        QualityRow r0;
        r0.model = name;
        r0.target = r0.quads = store.live_faces;
        r0.st = compute_stats(in0);
        r0.neg = negative_sj(in0);
        rows.push_back(r0);
        std::printf("quality model=%s level=0 target=%u quads=%u ideal_pct=%.2f critical=%" PRIu64
                    " paired_critical=%" PRIu64 " worst_valence=%u neg_sj=%" PRIu64 " sj_min=%.3f sj_mean=%.3f\n",
                    name.c_str(), r0.quads, r0.quads, r0.st.ideal_pct, r0.st.critical, paired_critical(in0),
                    r0.st.worst_valence, r0.neg, r0.st.sj_min, r0.st.sj_mean);

        std::vector<PolygonSoup> levels;
        std::vector<LevelInfo> infos;
        SimplifyResult res;
        const Status s = simplify(store, chain_settings(),
                                  [&](const QuadStore& st, const LevelInfo& info) {
                                      levels.emplace_back();
                                      store_to_soup(st, levels.back());
                                      infos.push_back(info);
                                  },
                                  res);
        if (!s) die(s);

        const std::vector<uint32_t> tris = triangulate(in0);
        double prev_ideal = r0.st.ideal_pct;
        for (size_t k = 0; k < levels.size(); ++k) {
            QualityRow r;
            r.model = name;
            r.level = infos[k].index;
            r.target = infos[k].target;
            r.quads = infos[k].quads;
            r.st = compute_stats(levels[k]);
            r.neg = negative_sj(levels[k]);
            const HausdorffResult h = hausdorff(in0, levels[k], hs);
            r.hd_max = h.max_rel;
            r.hd_mean = h.mean_rel;
            r.seconds = infos[k].seconds;
            std::printf("quality model=%s level=%u target=%u quads=%u reached=%d reason=%s ideal_pct=%.2f critical=%" PRIu64
                        " worst_valence=%u neg_sj_in=%" PRIu64 " neg_sj=%" PRIu64
                        " sj_min=%.3f sj_mean=%.3f hd_max_rel=%.3g hd_mean_rel=%.3g seconds=%.3f",
                        name.c_str(), r.level, r.target, r.quads, int(infos[k].reached), stop_reason_name(infos[k].reason), r.st.ideal_pct, r.st.critical,
                        r.st.worst_valence, r0.neg, r.neg, r.st.sj_min, r.st.sj_mean, r.hd_max, r.hd_mean, r.seconds);
            if (m.structured && k < 3)
                std::printf(" paper_bimba=%.0f paper_ra=%.0f\n", kBimba[k], kRa[k]);
            else
                std::printf(" ideal_rises=%d\n", int(r.st.ideal_pct > prev_ideal));
            prev_ideal = r.st.ideal_pct;

            // meshoptimizer from the input at the same budget: 2 triangles per quad this level has.
            std::vector<std::vector<uint32_t>> mo;
            std::vector<float> mo_err;
            meshopt_chain(in0, tris, {size_t(2) * r.quads}, mo, &mo_err);
            PolygonSoup mo_soup;
            triangles_to_soup(in0, mo[0].data(), mo[0].size(), mo_soup);
            const HausdorffResult hm = hausdorff(in0, mo_soup, hs);
            r.mo_tris = mo[0].size() / 3;
            r.mo_max = hm.max_rel;
            r.mo_mean = hm.mean_rel;
            std::printf("fidelity model=%s level=%u qlod_quads=%u mo_budget=%u mo_tris=%zu qlod_max_rel=%.3g "
                        "mo_max_rel=%.3g ratio_max=%.2f qlod_mean_rel=%.3g mo_mean_rel=%.3g ratio_mean=%.2f\n",
                        name.c_str(), r.level, r.quads, 2 * r.quads, r.mo_tris, r.hd_max, r.mo_max, r.hd_max / r.mo_max,
                        r.hd_mean, r.mo_mean, r.hd_mean / r.mo_mean);
            rows.push_back(r);
        }
        std::fflush(stdout);
    }

    std::printf("\n#### Quality: QMS levels 1/4, 1/16, 1/64 (%s) against the paper's Table 1\n\n",
                g_overrides.empty() ? "default settings" : g_overrides.c_str());
    std::printf("Command: `%s`\n\n", cmd.c_str());
    std::printf("| model | level | quads | %% ideal | issue's goal (Bimba / Ra) | Table 1 at this reduction (Bimba / Ra) "
                "| bound: topology / input's critical points kept | critical | worst valence | sj<0 (input/level) | "
                "sj min / mean | Hausdorff max / mean (%% diag) | seconds |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    uint64_t n0 = 0, c0 = 0;
    for (const QualityRow& r : rows) {
        if (r.level == 0) n0 = r.neg, c0 = r.st.critical;
        const bool structured = r.model.find("blub") != std::string::npos || r.model.find("spot") != std::string::npos;
        char goal[32] = "-", paper[32] = "-", bound[48] = "-";
        if (r.level >= 1 && r.level <= 3 && structured) {
            std::snprintf(goal, sizeof goal, "%.0f / %.0f", kBimba[r.level - 1], kRa[r.level - 1]);
            std::snprintf(paper, sizeof paper, "%s", kPaperAtReduction[r.level - 1]);
        }
        const uint64_t v = r.st.vertices - r.st.unreferenced_vertices;
        if (r.st.boundary_vertices == 0)
            std::snprintf(bound, sizeof bound, "%.1f / %.1f", ideal_bound(v, r.st.euler, 0), ideal_bound(v, r.st.euler, c0));
        if (r.level == 0)
            std::printf("| %s | input | %u | %.1f | - | - | %s | %" PRIu64 " | %u | %" PRIu64 " | %.2f / %.2f | - | - |\n",
                        r.model.c_str(), r.quads, r.st.ideal_pct, bound, r.st.critical, r.st.worst_valence, r.neg,
                        r.st.sj_min, r.st.sj_mean);
        else
            std::printf("| %s | 1/%u | %u | %.1f | %s | %s | %s | %" PRIu64 " | %u | %" PRIu64 " / %" PRIu64
                        " | %.2f / %.2f | %.3f / %.3f | %.3f |\n",
                        r.model.c_str(), 1u << (2 * r.level), r.quads, r.st.ideal_pct, goal, paper, bound, r.st.critical,
                        r.st.worst_valence, n0, r.neg, r.st.sj_min, r.st.sj_mean, 100 * r.hd_max, 100 * r.hd_mean,
                        r.seconds);
    }
    std::printf("\n#### Fidelity: Hausdorff distance to the input, QMS (%s) against meshopt_simplify (same run, 2 "
                "triangles per quad, each level from the input)\n\n",
                g_overrides.empty() ? "default settings" : g_overrides.c_str());
    std::printf("Command: `%s`\n\n", cmd.c_str());
    std::printf("| model | level | qlod quads | meshopt triangles | qlod max / mean (%% diag) | meshopt max / mean "
                "(%% diag) | ratio max | ratio mean |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (const QualityRow& r : rows) {
        if (r.level == 0) continue;
        std::printf("| %s | 1/%u | %u | %zu | %.3f / %.3f | %.3f / %.3f | %.2f | %.2f |\n", r.model.c_str(),
                    1u << (2 * r.level), r.quads, r.mo_tris, 100 * r.hd_max, 100 * r.hd_mean, 100 * r.mo_max,
                    100 * r.mo_mean, r.hd_max / r.mo_max, r.hd_mean / r.mo_mean);
    }
    return 0;
}

// ---------------------------------------------------------------------------------------------------
// Trace: which collapses raise the Hausdorff distance (diagnosis, not a figure).

int run_trace(const std::string& models, const std::string& name, uint64_t samples) {
    std::string path;
    for (const PaperRow& m : kModels)
        if (std::string(m.file).find(name) != std::string::npos) path = models + "/" + m.file;
    if (path.empty()) {
        std::fprintf(stderr, "error: --trace %s: no such shared model\n", name.c_str());
        return 2;
    }
    PolygonSoup quads;
    load_quads(path, quads);
    QuadStore store;
    make_store(quads, store);
    PolygonSoup in0;
    store_to_soup(store, in0);
    HausdorffSettings hs;
    hs.face_samples = samples;
    double a_max = 0, b_max = 0;
    uint64_t n = 0;
    SimplifySettings cfg = chain_settings();
    cfg.on_op = [&](const QuadStore& st, const SimplifySettings::OpEvent& e) {
        ++n;
        PolygonSoup cur;
        store_to_soup(st, cur);
        const HausdorffResult h = hausdorff(in0, cur, hs);
        const double a = h.a_to_b_max / h.diagonal, b = h.b_to_a_max / h.diagonal;
        if (a > 1.05 * a_max || b > 1.05 * b_max) {
            const Vec3f p = st.v_pos[e.vertex];
            std::printf("trace op=%" PRIu64 " kind=%s live=%u v=%u val=%u pos=(%.4g,%.4g,%.4g) eq=%.3g move=%.3g "
                        "key=%.4g gate=%.3g move_limit=%.3g coherence=%.2f doublets=%u in_to_level=%.4f level_to_in=%.4f (%% diag)\n",
                        n, e.polychord ? "polychord" : "quad", e.live, e.vertex, st.valence(e.vertex), p.x, p.y, p.z,
                        e.eq, e.move, e.key, e.gate, e.move_limit, normal_coherence(st, e.vertex), e.doublets, 100 * a, 100 * b);
        }
        a_max = std::max(a_max, a);
        b_max = std::max(b_max, b);
    };
    SimplifyResult res;
    const Status s = simplify(store, cfg,
                              [&](const QuadStore& st, const LevelInfo& info) {
                                  PolygonSoup cur;
                                  store_to_soup(st, cur);
                                  const HausdorffResult h = hausdorff(in0, cur, hs);
                                  std::printf("trace level=%u quads=%u in_to_level=%.4f level_to_in=%.4f\n", info.index,
                                              info.quads, 100 * h.a_to_b_max / h.diagonal,
                                              100 * h.b_to_a_max / h.diagonal);
                                  a_max = b_max = 0;  // report the next level's growth afresh
                              },
                              res);
    if (!s) die(s);
    return 0;
}

// ---------------------------------------------------------------------------------------------------
// Speed.

int run_speed(const std::string& path, int runs, uint64_t samples, const std::string& cmd) {
    double io_s = 0, split_s = 0;
    PolygonSoup quads;
    load_quads(path, quads, &io_s, &split_s);
    const size_t soup_quads = quads.num_faces();
    const int threads = tbb::info::default_concurrency();
    std::printf("speed_input file=%s quads=%zu io_s=%.3f split_s=%.3f tbb_threads=%d\n", path.c_str(), soup_quads,
                io_s, split_s, threads);

    // The same model for both: the cleaned quads of the store, and them cut into two triangles each.
    PolygonSoup in0;
    uint32_t nq = 0;
    {
        QuadStore store;
        make_store(quads, store);
        store_to_soup(store, in0);
        nq = store.live_faces;
    }
    const std::vector<uint32_t> tris = triangulate(in0);
    const std::vector<uint32_t> targets = level_targets(chain_settings(), nq);
    std::vector<size_t> budgets;
    for (uint32_t t : targets) budgets.push_back(size_t(2) * t);

    std::vector<double> store_w, store_c, simp_w, simp_c, simp_p, snap_w, mo_w, mo_c;
    std::vector<PolygonSoup> levels;
    std::vector<std::vector<uint32_t>> mo_levels;
    std::vector<uint32_t> reached;
    for (int run = 1; run <= runs; ++run) {
        QuadStore store;
        Clock c;
        make_store(quads, store);
        store_w.push_back(c.wall());
        store_c.push_back(c.cpu());

        levels.clear();
        reached.clear();
        double snap_wall = 0, snap_cpu = 0, snap_proc = 0;
        SimplifyResult res;
        c = Clock();
        const Status s = simplify(store, chain_settings(),
                                  [&](const QuadStore& st, const LevelInfo& info) {
                                      const Clock cs;
                                      levels.emplace_back();
                                      store_to_soup(st, levels.back());
                                      reached.push_back(info.quads);
                                      snap_wall += cs.wall();
                                      snap_cpu += cs.thread();
                                      snap_proc += cs.cpu();
                                  },
                                  res);
        const double w = c.wall() - snap_wall, cp = c.thread() - snap_cpu, pp = c.cpu() - snap_proc;
        if (!s) die(s);
        simp_w.push_back(w);
        simp_c.push_back(cp);
        simp_p.push_back(pp);
        snap_w.push_back(snap_wall);
        store = QuadStore();

        std::vector<float> mo_err;
        const Seconds mt = meshopt_chain(in0, tris, budgets, mo_levels, &mo_err);
        mo_w.push_back(mt.wall);
        mo_c.push_back(mt.thread);
        std::string lv, mv;
        for (size_t k = 0; k < reached.size(); ++k) lv += (k ? "," : "") + std::to_string(reached[k]);
        for (size_t k = 0; k < mo_levels.size(); ++k) mv += (k ? "," : "") + std::to_string(mo_levels[k].size() / 3);
        std::printf("speed run=%d quads=%u store_s=%.3f store_cpu_s=%.3f simplify_s=%.3f simplify_cpu_s=%.3f "
                    "simplify_proc_cpu_s=%.3f snapshot_s=%.3f meshopt_s=%.3f meshopt_cpu_s=%.3f ratio_wall=%.2f ratio_cpu=%.2f "
                    "levels_quads=%s meshopt_tris=%s reason=%s\n",
                    run, nq, store_w.back(), store_c.back(), w, cp, pp, snap_wall, mt.wall, mt.thread, w / mt.wall, cp / mt.thread,
                    lv.c_str(), mv.c_str(), stop_reason_name(res.reason));
        std::fflush(stdout);
    }
    const double sw = median(simp_w), sc = median(simp_c), mw = median(mo_w), mc = median(mo_c);
    const double stw = median(store_w), stc = median(store_c);
    // simplify() runs on the calling thread alone (no TBB inside; compare simplify_proc_cpu_s), so its
    // thread CPU seconds are core seconds.
    const double rate_core = nq / sc;
    std::printf("speed_median file=%s quads=%u runs=%d tbb_threads=%d io_s=%.3f split_s=%.3f store_s=%.3f "
                "store_cpu_s=%.3f simplify_s=%.3f simplify_cpu_s=%.3f simplify_proc_cpu_s=%.3f snapshot_s=%.3f "
                "meshopt_s=%.3f meshopt_cpu_s=%.3f quads_per_s_core=%.0f quads_per_s_wall=%.0f ratio_wall=%.2f ratio_cpu=%.2f "
                "ratio_cpu_with_store=%.2f\n",
                path.c_str(), nq, runs, threads, io_s, split_s, stw, stc, sw, sc, median(simp_p), median(snap_w), mw, mc, rate_core,
                nq / sw, sw / mw, sc / mc, (sc + stc) / mc);

    std::vector<double> hq, hm;
    if (samples > 0) {
        HausdorffSettings hs;
        hs.face_samples = samples;
        for (size_t k = 0; k < levels.size() && k < mo_levels.size(); ++k) {
            PolygonSoup mo_soup;
            triangles_to_soup(in0, mo_levels[k].data(), mo_levels[k].size(), mo_soup);
            const HausdorffResult a = hausdorff(in0, levels[k], hs), b = hausdorff(in0, mo_soup, hs);
            hq.push_back(a.max_rel);
            hm.push_back(b.max_rel);
            std::printf("speed_fidelity file=%s level=%zu qlod_quads=%u mo_tris=%zu qlod_max_rel=%.3g mo_max_rel=%.3g "
                        "ratio_max=%.2f qlod_mean_rel=%.3g mo_mean_rel=%.3g ratio_mean=%.2f\n",
                        path.c_str(), k + 1, reached[k], mo_levels[k].size() / 3, a.max_rel, b.max_rel,
                        a.max_rel / b.max_rel, a.mean_rel, b.mean_rel, a.mean_rel / b.mean_rel);
        }
    }

    std::printf("\n#### Speed: chain 1/4, 1/16, 1/64 of %s (%u quads, %s), median of %d runs, TBB threads %d\n\n",
                base_name(path).c_str(), nq, g_overrides.empty() ? "default settings" : g_overrides.c_str(), runs,
                threads);
    std::printf("Command: `%s`\n\n", cmd.c_str());
    std::printf("| step | wall s | CPU s | input quads / s / core | ratio to meshopt (CPU) |\n|---|---|---|---|---|\n");
    std::printf("| read | %.2f | - | - | - |\n", io_s);
    std::printf("| Catmull-Clark split | %.2f | - | - | - |\n", split_s);
    std::printf("| build_store | %.2f | %.2f | - | - |\n", stw, stc);
    std::printf("| simplify() chain | %.2f | %.2f | %.0f | %.2f |\n", sw, sc, rate_core, sc / mc);
    std::printf("| build_store + simplify() | %.2f | %.2f | %.0f | %.2f |\n", stw + sw, stc + sc, nq / (stc + sc),
                (sc + stc) / mc);
    std::printf("| meshopt_simplify chain (%zu triangles) | %.2f | %.2f | %.0f | 1 |\n", tris.size() / 3, mw, mc,
                nq / mc);
    std::printf("\nCPU s: build_store on every TBB thread; simplify() and meshopt_simplify on the calling thread (each "
                "single-threaded), snapshots (store_to_soup, %.2f s) left out. Per core: input quads / CPU s.\n",
                median(snap_w));
    if (!hq.empty()) {
        std::printf("\nHausdorff max (%% of the bbox diagonal, %" PRIu64 " samples), qlod / meshopt:", samples);
        for (size_t k = 0; k < hq.size(); ++k)
            std::printf(" 1/%u: %.3f / %.3f (%.2f);", 1u << (2 * (k + 1)), 100 * hq[k], 100 * hm[k], hq[k] / hm[k]);
        std::printf("\n");
    }
    return 0;
}

// ---------------------------------------------------------------------------------------------------
// Memory (run each in a fresh process).

void print_memory(const char* what, const std::string& path, uint32_t nq, uint64_t rss_before, uint64_t hwm,
                  const std::string& extra) {
    const double input = double(rss_before - g_rss_start) / nq, work = double(hwm - rss_before) / nq;
    std::printf("memory what=%s file=%s quads=%u rss_start=%" PRIu64 " rss_before=%" PRIu64 " hwm=%" PRIu64
                " input_B_per_quad=%.1f work_B_per_quad=%.1f core_B_per_quad=%.1f%s\n",
                what, path.c_str(), nq, g_rss_start, rss_before, hwm, input, work, input + work, extra.c_str());
}

int run_memory(const std::string& path) {
    QuadStore store;
    {
        PolygonSoup quads;
        load_quads(path, quads);
        make_store(quads, store);
    }
    const uint32_t nq = store.live_faces;
    malloc_trim(0);  // the freed soup's heap pages go back before the baseline (both simplifiers alike)
    const uint64_t rss_before = rss_bytes();
    if (!reset_hwm()) {
        std::fprintf(stderr, "error: cannot reset VmHWM (/proc/self/clear_refs)\n");
        return 1;
    }
    SimplifyResult res;
    if (Status s = simplify(store, chain_settings(), {}, res); !s) die(s);
    const uint64_t hwm = hwm_bytes();
    char extra[160];
    std::snprintf(extra, sizeof extra, " store_B_per_quad=%.1f queue_B_per_quad=%.1f final_quads=%u",
                  double(store.bytes()) / nq, double(res.peak_queue_bytes) / nq, res.final_quads);
    print_memory("qlod", path, nq, rss_before, hwm, extra);
    return 0;
}

int run_memory_meshopt(const std::string& path) {
    PolygonSoup pos;  // positions only: meshopt_simplify takes nothing else
    std::vector<uint32_t> tris;
    uint32_t nq = 0;
    {
        PolygonSoup quads;
        load_quads(path, quads);
        QuadStore store;
        make_store(quads, store);
        nq = store.live_faces;
        PolygonSoup cleaned;
        store_to_soup(store, cleaned);
        pos.positions.resize(cleaned.positions.size());
        std::copy(cleaned.positions.begin(), cleaned.positions.end(), pos.positions.begin());
        tris = triangulate(cleaned);
        tris.shrink_to_fit();
    }
    const std::vector<uint32_t> targets = level_targets(chain_settings(), nq);
    std::vector<size_t> budgets;
    for (uint32_t t : targets) budgets.push_back(size_t(2) * t);
    malloc_trim(0);
    const uint64_t rss_before = rss_bytes();
    if (!reset_hwm()) {
        std::fprintf(stderr, "error: cannot reset VmHWM (/proc/self/clear_refs)\n");
        return 1;
    }
    std::vector<std::vector<uint32_t>> levels;
    meshopt_chain(pos, tris, budgets, levels);
    const uint64_t hwm = hwm_bytes();
    print_memory("meshopt", path, nq, rss_before, hwm, " (level index buffers included in work)");
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    g_rss_start = rss_bytes();
    g_settings.target_ratio = 0.25;
    g_settings.levels = 3;
    spdlog::set_level(spdlog::level::warn);
    const std::string cmd = command_line(argc, argv);
    std::string mode, file, out, models = "/work/shared/models";
    if (const char* m = std::getenv("QLOD_MODELS")) models = m;
    int runs = 3, times = 1;
    uint64_t samples = 0;
    bool samples_set = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "error: %s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--quality") mode = a;
        else if (a == "--trace") mode = a, file = next();
        else if (a == "--only") g_only = next();
        else if (a == "--speed" || a == "--memory" || a == "--memory-meshopt") mode = a, file = next();
        else if (a == "--split") mode = a, file = next(), out = next();
        else if (a == "--models") models = next();
        else if (a == "--runs") runs = std::atoi(next().c_str());
        else if (a == "--times") times = std::atoi(next().c_str());
        else if (a == "--set") {
            const std::string kv = next();
            if (!set_option(kv)) {
                std::fprintf(stderr, "error: --set %s: unknown setting or bad value\n", kv.c_str());
                return 2;
            }
        } else if (a == "--samples") samples = std::strtoull(next().c_str(), nullptr, 10), samples_set = true;
        else {
            std::fprintf(stderr,
                         "usage: %s --quality [--models DIR] [--samples N] | --speed FILE [--runs N] [--samples N] |\n"
                         "       --memory FILE | --memory-meshopt FILE | --split IN OUT [--times N]\n"
                         "       [--set KEY=VALUE]... (error_gate, error_tier_base, move_gate, alpha_q, alpha_d, alpha_v,\n"
                         "       polychord_max_worst, polychord_max_priority, polychord_max_share, polychords,\n"
                         "       quad_collapses, improve_levels, improve_interleaved, improve_min_sj,\n"
                         "       improve_keep_irregular, improve_vertex, valence_rule (0 paper, 1 signed): tuning runs only)\n",
                         argv[0]);
            return 2;
        }
    }
    if (mode == "--quality") return run_quality(models, samples_set ? samples : 1000000, cmd);
    if (mode == "--trace") return run_trace(models, file, samples_set ? samples : 20000);
    if (mode == "--speed") return run_speed(file, runs < 1 ? 1 : runs, samples, cmd);
    if (mode == "--memory") return run_memory(file);
    if (mode == "--memory-meshopt") return run_memory_meshopt(file);
    if (mode == "--split") {
        PolygonSoup a, b;
        if (Status s = read_mesh(file, a); !s) die(s);
        for (int k = 0; k < times; ++k) {
            if (Status s = catmull_clark_split(a, b); !s) die(s);
            a = std::move(b);
            b = PolygonSoup();
        }
        if (Status s = write_mesh(out, a); !s) die(s);
        std::printf("split file=%s out=%s times=%d quads=%zu vertices=%zu\n", file.c_str(), out.c_str(), times,
                    a.num_faces(), a.num_vertices());
        return 0;
    }
    std::fprintf(stderr, "usage: %s --quality | --speed FILE | --memory FILE | --memory-meshopt FILE | --split IN OUT\n",
                 argv[0]);
    return 2;
}
