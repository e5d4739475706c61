// SPDX-License-Identifier: MIT
// qlod view FILE -o report.html: the visual report of a LOD chain (html_report.h) from the file
// `qlod build` wrote. Stages: read every level (gltf_lods.h: the MSFT_lod nodes; any other mesh
// format is one level), rebuild quads from the triangles of levels written without --keep-quads
// (pair_triangles.h), take each level's figures, error and byte count from the file (extras.qlod as
// `qlod build` recorded them from the unquantized level, unless --remeasure; its buffer views), write
// the page, and with --json print a summary of it on stdout.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "commands.h"
#include "gltf_lods.h"
#include "html_report.h"
#include "mesh_io.h"
#include "metrics.h"
#include "pair_triangles.h"

namespace qlod::cli {
namespace {

struct ViewOptions {
    std::string file, output, title;
    bool no_pairing = false;
    bool remeasure = false;  // figures from the file's geometry, not extras.qlod.stats
    bool json = false;       // --json: a summary object on stdout
    uint64_t viewer_max_quads = HtmlReportInput{}.viewer_max_quads;
};

bool get_hist(const nlohmann::json& j, Histogram& h) {
    if (!j.is_object() || !j.contains("bins") || !j.contains("counts") || !j["bins"].is_array() ||
        !j["counts"].is_array() || j["bins"].size() != j["counts"].size() + 1)
        return false;
    h.edges = j["bins"].get<std::vector<double>>();
    h.counts = j["counts"].get<std::vector<uint64_t>>();
    return true;
}

double get_number(const nlohmann::json& j, const char* key) {
    return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::numeric_limits<double>::quiet_NaN();
}

// The figures the report shows, from a level's recorded stats JSON (stats_json.h); false when a field
// is missing or malformed.
bool stats_from_json(const nlohmann::json& j, MeshStats& s) {
    try {
        if (!j.is_object()) return false;
        for (const char* k : {"vertices", "unreferenced_vertices", "quads", "triangles", "polygons", "worst_valence"})
            if (!j.contains(k) || !j[k].is_number_unsigned()) return false;
        s.vertices = j["vertices"].get<uint64_t>();
        s.unreferenced_vertices = j["unreferenced_vertices"].get<uint64_t>();
        s.quads = j["quads"].get<uint64_t>();
        s.triangles = j["triangles"].get<uint64_t>();
        s.polygons = j["polygons"].get<uint64_t>();
        s.worst_valence = j["worst_valence"].get<uint32_t>();
        s.ideal_pct = get_number(j, "ideal_pct");
        s.sj_mean = get_number(j, "sj_mean");
        s.sj_min = get_number(j, "sj_min");
        return get_hist(j["angle_hist"], s.angle_hist) && get_hist(j["sj_hist"], s.sj_hist);
    } catch (const nlohmann::json::exception&) {
        return false;
    }
}

Status run_view(const ViewOptions& o, nlohmann::json& summary) {
    // Read.
    const std::string ext = mesh_extension(o.output);
    if (ext != ".html" && ext != ".htm") return Status::error(ErrorKind::usage, o.output + ": -o must end in .html");
    std::vector<GltfLod> levels;
    const std::string in_ext = mesh_extension(o.file);
    if (in_ext == ".glb" || in_ext == ".gltf") {
        if (Status s = read_gltf_lods(o.file, levels); !s) return s;
    } else {
        levels.resize(1);
        if (Status s = read_mesh(o.file, levels[0].soup); !s) return s;
    }

    // Quads back from triangles.
    std::vector<PolygonSoup> paired(levels.size());
    std::vector<MeshStats> recorded(levels.size());
    size_t num_recorded = 0;
    HtmlReportInput in;
    in.title = o.title.empty() ? o.file : o.title;
    in.viewer_max_quads = o.viewer_max_quads;
    in.source = o.file + ": " + std::to_string(levels.size()) + (levels.size() == 1 ? " level" : " levels");
    for (size_t l = 0; l < levels.size(); ++l) {
        GltfLod& L = levels[l];
        const PolygonSoup* soup = &L.soup;
        uint64_t tris = 0;
        for (size_t f = 0; f < L.soup.num_faces(); ++f) tris += L.soup.face_size(f) == 3;
        if (tris > 0 && !o.no_pairing) {
            const PairTrianglesResult r = pair_triangles(L.soup, paired[l]);
            spdlog::debug("level {}: {} triangles paired into {} quads, {} left", l, tris, r.quads, r.triangles_left);
            if (r.quads > 0) soup = &paired[l];
            if (L.extras.is_object() && L.extras.contains("quads") && L.extras["quads"].is_number_unsigned() &&
                L.extras["quads"].get<uint64_t>() != r.quads && r.quads > 0)
                spdlog::warn("level {}: the file records {} quads; {} rebuilt from its triangles ({} left)", l,
                             L.extras["quads"].get<uint64_t>(), r.quads, r.triangles_left);
        }
        HtmlReportLevel R;
        R.soup = soup;
        if (!o.remeasure && L.extras.is_object() && L.extras.contains("stats") &&
            stats_from_json(L.extras["stats"], recorded[l])) {
            R.stats = &recorded[l];
            ++num_recorded;
        }
        if (L.extras.is_object()) {
            if (L.extras.contains("error_abs") && L.extras["error_abs"].is_number())
                R.error_abs = L.extras["error_abs"].get<double>();
            if (L.extras.contains("error_rel") && L.extras["error_rel"].is_number())
                R.error_rel = L.extras["error_rel"].get<double>();
            // qlod build marks an estimate (out of core, --no-hausdorff) by error_source: not a Hausdorff
            // distance, and shown as such.
            R.error_estimated = L.extras.contains("error_source");
        }
        if (L.node >= 0) R.bytes = int64_t(L.bytes);
        in.levels.push_back(R);
    }

    if (num_recorded == levels.size())
        in.figures_note = "Figures as qlod build recorded them (extras.qlod.stats, before quantization); the viewer "
                          "draws the file's geometry.";
    else if (num_recorded == 0)
        in.figures_note = "Figures measured on the file's geometry (quantized positions" +
                          std::string(o.no_pairing ? ")." : "; quads rebuilt from triangle pairs where needed).");
    else
        in.figures_note = "Figures as recorded in the file where it has them (extras.qlod.stats), else measured on "
                          "its geometry.";

    // Write.
    if (!html_viewer_available())
        spdlog::warn("this qlod was built without the viewer bundle (QLOD_VIEWER off, or no esbuild/three in "
                     "node_modules): the report has no viewer");
    if (Status s = write_html_report(in, o.output); !s) return s;
    spdlog::info("wrote {} ({} level{})", o.output, in.levels.size(), in.levels.size() == 1 ? "" : "s");

    // Summary (printed by the caller with --json): what the page shows per level.
    if (!o.json) return Status::ok();
    nlohmann::json rows = nlohmann::json::array();
    for (size_t l = 0; l < in.levels.size(); ++l) {
        const HtmlReportLevel& R = in.levels[l];
        const MeshStats st = R.stats ? *R.stats : compute_stats(*R.soup);
        nlohmann::json row = {{"level", l},
                              {"quads", st.quads},
                              {"ideal_pct", st.ideal_pct},
                              {"worst_valence", st.worst_valence},
                              {"figures", R.stats ? "recorded" : "measured"},
                              {"in_viewer", html_viewer_available() && (o.viewer_max_quads == 0 ||
                                                                        st.quads <= o.viewer_max_quads)}};
        if (R.bytes >= 0) row["bytes"] = R.bytes;
        if (std::isfinite(R.error_rel)) row[R.error_estimated ? "error_estimate_rel" : "hausdorff_rel"] = R.error_rel;
        rows.push_back(row);
    }
    std::error_code ec;
    const uintmax_t page_bytes = std::filesystem::file_size(o.output, ec);
    summary = {{"input", o.file}, {"output", o.output}, {"levels", rows}, {"viewer", html_viewer_available()}};
    if (!ec) summary["page_bytes"] = page_bytes;
    return Status::ok();
}

}  // namespace

void add_view_command(CLI::App& app, Runner& run) {
    auto o = std::make_shared<ViewOptions>();
    CLI::App* cmd = app.add_subcommand(
        "view", "Write one self-contained HTML page about a LOD chain: per-level table, angle and scaled-Jacobian "
                "histograms, an interactive 3D viewer");
    cmd->add_option("FILE", o->file, "The chain `qlod build` wrote (.glb/.gltf, every MSFT_lod level), or any mesh")
        ->required();
    cmd->add_option("-o,--output", o->output, "The page to write (.html); works offline and from file://")->required();
    cmd->add_option("--title", o->title, "Page title (default: FILE)");
    cmd->add_flag("--remeasure", o->remeasure,
                  "Measure the file's geometry (quantized) instead of showing the figures `qlod build` recorded");
    cmd->add_option("--viewer-max-quads", o->viewer_max_quads,
                    "Leave levels with more quads out of the 3D viewer (the page grows by about 70 bytes per quad); "
                    "their table rows and charts stay; 0: no limit")
        ->capture_default_str();
    cmd->add_flag("--json", o->json, "Print a JSON summary on stdout: per level quads, % ideal, worst valence, bytes, "
                                     "Hausdorff, whether the viewer has it; the page's bytes; on failure {ok: false, "
                                     "exit, error}");
    cmd->add_flag("--no-pairing", o->no_pairing,
                  "Show triangle levels as triangles (default: rebuild their quads from the triangle pairs)");
    cmd->footer(
        "Examples:\n"
        "  qlod build spot_quadrangulated.obj -o spot.glb\n"
        "  qlod view spot.glb -o spot.html        # then open spot.html in a browser\n"
        "Levels written without --keep-quads hold triangles: the quads are rebuilt from the triangle pairs "
        "(a warning says when that does not give the quad count the file records).");
    cmd->callback([o, &run] {
        run = [o] {
            nlohmann::json summary = nlohmann::json::object();
            Status s = run_view(*o, summary);
            return finish(s, o->json, summary);
        };
    });
}

}  // namespace qlod::cli
