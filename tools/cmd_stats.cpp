// SPDX-License-Identifier: MIT
// qlod stats FILE [--json] [--hausdorff OTHER [--hausdorff-samples N]]: the connectivity and quality figures of one mesh
// (metrics.h), and optionally its sampled Hausdorff distance to another (hausdorff.h), as a table or
// as the JSON object `qlod build --report` writes per level (stats_json.h). Stages: read, measure,
// print.
#include <iostream>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

#include "commands.h"
#include "hausdorff.h"
#include "mesh_io.h"
#include "metrics.h"
#include "stats_json.h"

namespace qlod::cli {
namespace {

struct StatsOptions {
    std::string file;
    std::string other;        // --hausdorff: the second mesh
    bool json = false;
    uint64_t samples = HausdorffSettings{}.face_samples;
};

Status run_stats(const StatsOptions& o) {
    // Read.
    PolygonSoup mesh, other;
    if (Status s = read_mesh(o.file, mesh); !s) return s;
    if (!o.other.empty())
        if (Status s = read_mesh(o.other, other); !s) return s;

    // Measure.
    const MeshStats stats = compute_stats(mesh);
    HausdorffResult hd;
    if (!o.other.empty()) {
        HausdorffSettings hs;
        hs.face_samples = o.samples;
        hd = hausdorff(mesh, other, hs);
        spdlog::debug("hausdorff: {} + {} samples", hd.a_samples, hd.b_samples);
    }

    // Print.
    if (o.json) {
        nlohmann::json j = stats_to_json(stats);
        j["file"] = o.file;
        if (!o.other.empty()) {
            j["hausdorff"] = hausdorff_to_json(hd);
            j["hausdorff"]["other"] = o.other;
        }
        std::cout << j.dump(2) << "\n";
    } else {
        std::cout << o.file << "\n" << stats_to_text(stats);
        if (!o.other.empty()) std::cout << "compared with " << o.other << "\n" << hausdorff_to_text(hd);
    }
    std::cout.flush();
    if (!std::cout) return Status::io("stdout: write failed");
    return Status::ok();
}

}  // namespace

void add_stats_command(CLI::App& app, Runner& run) {
    auto opts = std::make_shared<StatsOptions>();
    CLI::App* cmd = app.add_subcommand(
        "stats", "Print vertex/face counts, topology, valences and quad quality of a mesh (OBJ, PLY, OFF, glTF)");
    cmd->add_option("FILE", opts->file, "Mesh to measure")->required();
    cmd->add_flag("--json", opts->json, "Print one JSON object (the per-level schema of `qlod build --report`); on "
                                        "failure {ok: false, exit, error}");
    cmd->add_option("--hausdorff", opts->other,
                    "Also measure the symmetric sampled Hausdorff distance to this mesh "
                    "(relative to FILE's bounding-box diagonal)");
    cmd->add_option("--hausdorff-samples,--samples", opts->samples,
                    "Area-weighted face samples per direction for --hausdorff, on top of every vertex (the name "
                    "`qlod build` uses; --samples is the old one)")
        ->capture_default_str();
    cmd->footer(
        "Examples:\n"
        "  qlod stats spot_quadrangulated.obj\n"
        "  qlod stats spot_quadrangulated.obj --json | jq .ideal_pct\n"
        "  qlod stats spot_quadrangulated.obj --hausdorff lods/lod1.obj --json   # lods/: qlod build ... --obj-dir lods\n"
        "Valence rule: " + std::string(kIdealRule) + ".");
    cmd->callback([opts, &run] {
        run = [opts] {
            Status s = run_stats(*opts);
            if (!s && opts->json) {  // as every command's --json: {ok: false, exit, error} on failure
                const nlohmann::json j = {{"ok", false}, {"exit", int(s.kind())}, {"error", s.message()}};
                std::cout << j.dump(2) << "\n";
                std::cout.flush();
            }
            return s ? 0 : fail(s);
        };
    });
}

}  // namespace qlod::cli
