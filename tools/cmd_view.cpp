// SPDX-License-Identifier: MIT
// qlod view FILE -o report.html: the visual report of a LOD chain (html_report.h) from the file
// `qlod build` wrote. Stages: read every level (gltf_lods.h: the MSFT_lod nodes; any other mesh
// format is one level), rebuild quads from the triangles of levels written without --keep-quads
// (pair_triangles.h), take each level's error and byte count from the file (extras.qlod, its
// buffer views), write the page.
#include <string>
#include <vector>

#include <spdlog/spdlog.h>

#include "commands.h"
#include "gltf_lods.h"
#include "html_report.h"
#include "mesh_io.h"
#include "pair_triangles.h"

namespace qlod::cli {
namespace {

struct ViewOptions {
    std::string file, output, title;
    bool no_pairing = false;
};

Status run_view(const ViewOptions& o) {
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
    HtmlReportInput in;
    in.title = o.title.empty() ? o.file : o.title;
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
        if (L.extras.is_object()) {
            if (L.extras.contains("error_abs") && L.extras["error_abs"].is_number())
                R.error_abs = L.extras["error_abs"].get<double>();
            if (L.extras.contains("error_rel") && L.extras["error_rel"].is_number())
                R.error_rel = L.extras["error_rel"].get<double>();
        }
        if (L.node >= 0) R.bytes = int64_t(L.bytes);
        in.levels.push_back(R);
    }

    // Write.
    if (!html_viewer_available()) spdlog::warn("this qlod was built without node/esbuild: the report has no viewer");
    if (Status s = write_html_report(in, o.output); !s) return s;
    spdlog::info("wrote {} ({} level{})", o.output, in.levels.size(), in.levels.size() == 1 ? "" : "s");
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
            Status s = run_view(*o);
            return s ? 0 : fail(s);
        };
    });
}

}  // namespace qlod::cli
