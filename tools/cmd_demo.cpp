// SPDX-License-Identifier: MIT
// qlod demo: the main job on an embedded default, so it runs without any input file. Today:
// generate the bumpy torus (demo_model.h), split it to quads (catmull_clark.h), write
// DIR/bumpy_torus.obj and print its statistics (metrics.h; with --json one summary object). Each stage
// is one call in run_demo.
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <system_error>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "catmull_clark.h"
#include "commands.h"
#include "demo_model.h"
#include "mesh_io.h"
#include "metrics.h"
#include "stats_json.h"

namespace qlod::cli {
namespace {

struct DemoOptions {
    std::string dir = "qlod-demo";  // output directory, created when missing
    bool json = false;              // --json: a summary object on stdout instead of the table
};

Status run_demo(const DemoOptions& o, nlohmann::json& summary) {
    std::error_code ec;
    std::filesystem::create_directories(o.dir, ec);
    if (ec) return Status::io(o.dir + ": cannot create the output directory: " + ec.message());

    // The model: a triangulated bumpy torus, made quad-only and irregular by one split.
    PolygonSoup triangles, quads;
    make_bumpy_torus(triangles);
    if (Status s = catmull_clark_split(triangles, quads); !s) return s;
    spdlog::info("bumpy torus: {} triangles split into {} quads", triangles.num_faces(), quads.num_faces());

    // Write it and print its statistics.
    const std::string path = (std::filesystem::path(o.dir) / "bumpy_torus.obj").string();
    if (Status s = write_mesh(path, quads); !s) return s;
    spdlog::info("wrote {}", path);
    const MeshStats stats = compute_stats(quads);
    if (o.json) summary = {{"output", path}, {"triangles", triangles.num_faces()}, {"quads", quads.num_faces()},
                           {"stats", stats_to_json(stats)}};
    else std::cout << path << "\n" << stats_to_text(stats);
    return Status::ok();
}

}  // namespace

void add_demo_command(CLI::App& app, Runner& run) {
    auto opts = std::make_shared<DemoOptions>();
    CLI::App* cmd = app.add_subcommand(
        "demo", "Generate a bumpy torus, split it into quads, write it as OBJ and print its statistics");
    cmd->add_option("-o,--output", opts->dir, "Output directory (created when missing)")->capture_default_str();
    cmd->add_flag("--json", opts->json, "Print a JSON summary on stdout (output, triangles, quads, the `qlod stats "
                                        "--json` object) instead of the table; on failure {ok: false, exit, error}");
    cmd->footer(
        "Examples:\n"
        "  qlod demo -o qlod-demo    # writes qlod-demo/bumpy_torus.obj (86400 quads) and prints its statistics\n"
        "  qlod demo -o qlod-demo --json | jq .stats.ideal_pct\n");
    cmd->callback([opts, &run] {
        run = [opts] {
            nlohmann::json summary = nlohmann::json::object();
            Status s = run_demo(*opts, summary);
            return finish(s, opts->json, summary);
        };
    });
}

}  // namespace qlod::cli
