// SPDX-License-Identifier: MIT
// qlod remesh IN -o OUT (--quads N | --max-error E) [--variant direct|quarter] [--no-smooth]: quad
// remeshing of any polygon mesh (remesh.h, Daniels et al. 2008 Sec. 4.1). Stages: read, remesh (split,
// QMS, optional second split and projection, smoothing on the input), write, one summary line.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "mesh_io.h"
#include "metrics.h"
#include "progress.h"
#include "remesh.h"
#include "units.h"

namespace qlod::cli {
namespace {

struct RemeshOptions {
    std::string input, output, variant = "direct";
    uint32_t quads = 0;
    double max_error = -1;  // < 0: none
    bool no_smooth = false;
    bool json = false;    // --json: a summary object on stdout
    bool strict = false;  // --strict: more than 5 % from --quads is an error (exit 7), nothing written
    uint32_t iterations = RemeshSettings{}.smoothing.iterations;  // per smoothing (remesh.h)
};

Status run_remesh(const RemeshOptions& o, nlohmann::json& summary) {
    RemeshSettings rs;
    rs.quads = o.quads;
    if (o.max_error >= 0) rs.max_error = o.max_error;
    if (o.quads == 0 && o.max_error < 0)
        return Status::error(ErrorKind::usage, "remesh: give --quads N (N > 0) or --max-error E");
    if (o.variant == "direct") rs.variant = RemeshSettings::Variant::direct;
    else if (o.variant == "quarter") rs.variant = RemeshSettings::Variant::quarter;
    else return Status::error(ErrorKind::usage, "remesh: --variant must be direct or quarter");
    rs.smooth = !o.no_smooth;
    rs.smoothing.iterations = o.iterations;
    const std::string ext = mesh_extension(o.output);
    if (ext != ".obj" && ext != ".ply")
        return Status::error(ErrorKind::usage, o.output + ": OUT must end in .obj or .ply");

    PolygonSoup in, out;
    {
        // Progress over the bytes read, then over the QMS pass's quads and the smoothing iterations.
        Progress progress("read", "MB");
        ReadSettings read;
        read.progress = [&](uint64_t done, uint64_t total) {
            progress.update(total ? double(done) / double(total) : 1.0, done >> 20);
        };
        if (Status s = read_mesh(o.input, in, read); !s) return s;
    }
    RemeshResult r;
    {
        Progress simplify("simplify", "quads"), smooth("smooth", "iterations");
        uint32_t start = 0;
        rs.simplify.progress = [&](uint32_t live, uint32_t target) {
            start = std::max(start, live);
            const uint32_t removed = start - live;
            simplify.update(start > target ? std::min(1.0, double(removed) / double(start - target)) : 1.0, removed);
        };
        rs.smoothing.progress = [&](uint32_t done, uint32_t iterations) {
            smooth.update(iterations ? double(done) / double(iterations) : 1.0, done);
        };
        if (Status s = remesh(in, out, rs, &r); !s) return s;
    }
    const bool off_target = o.quads > 0 && std::abs(double(r.quads) - o.quads) > 0.05 * o.quads;
    if (off_target && o.strict)
        return Status::error(ErrorKind::unreached, o.input + ": " + std::to_string(r.quads) + " quads, more than 5% from the " +
                                                       std::to_string(o.quads) + " requested (QMS: " +
                                                       stop_reason_name(r.reason) + "); nothing written (--strict)");
    if (Status s = write_mesh(o.output, out); !s) return s;
    if (o.json) {
        const MeshStats st = compute_stats(out);
        summary = {{"input", o.input},       {"output", o.output},          {"input_faces", r.input_faces},
                   {"split_quads", r.split_quads}, {"quads", r.quads},      {"requested", o.quads},
                   {"within_5pct", !off_target}, {"reason", stop_reason_name(r.reason)},
                   {"ideal_pct", st.ideal_pct}, {"worst_valence", st.worst_valence},
                   {"sj_min", st.sj_min},     {"sj_mean", st.sj_mean},       {"seconds", r.seconds}};
    }
    spdlog::info("{}: {} faces -> split {} quads -> {} quads ({} variant, QMS {}), {:.3f} s", o.input, r.input_faces,
                 r.split_quads, r.quads, o.variant, stop_reason_name(r.reason), r.seconds);
    if (off_target)
        spdlog::warn("{} quads, more than 5% from the {} requested (QMS: {})", r.quads, o.quads,
                     stop_reason_name(r.reason));
    return Status::ok();
}

}  // namespace

void add_remesh_command(CLI::App& app, Runner& run) {
    auto o = std::make_shared<RemeshOptions>();
    CLI::App* cmd = app.add_subcommand("remesh", "Quad-only remesh of any polygon mesh (split, QMS, smoothing)");
    cmd->add_option("INPUT", o->input, "Mesh to remesh (OBJ, PLY, OFF, glTF): triangles, quads, polygons")->required();
    cmd->add_option("-o,--output", o->output, "The quad mesh, .obj or .ply")->required();
    cmd->add_option("--quads", o->quads, "Quads wanted (within 5 %)");
    cmd->add_option("--max-error", o->max_error,
                    "Stop when every collapse's RMS quadric distance exceeds this fraction of the bbox diagonal "
                    "(0.002 or 0.2%)")
        ->transform(fraction_or_percent());
    cmd->add_option("--variant", o->variant,
                    "direct: simplify to N; quarter: simplify to N/4, split once more, project onto the input")
        ->capture_default_str();
    cmd->add_flag("--no-smooth", o->no_smooth, "Skip the final smoothing on the input surface");
    cmd->add_option("--smooth-iterations", o->iterations, "Smoothing rounds")->capture_default_str();
    cmd->add_flag("--json", o->json, "Print a JSON summary on stdout (quads, % ideal, scaled Jacobian, seconds); on "
                                     "failure {ok: false, exit, error}");
    cmd->add_flag("--strict", o->strict, "More than 5 % from --quads is an error (exit 7, nothing written)");
    cmd->footer(
        "Examples:\n"
        "  qlod remesh rocker-arm.obj -o rocker_quads.obj --quads 5000\n"
        "  qlod remesh amo_ascii.off -o amo_quads.obj --quads 8000 --variant quarter\n"
        "  qlod remesh sword-quad-dominant.obj -o sword_quads.obj --max-error 0.2%");
    cmd->callback([o, &run] {
        run = [o] {
            nlohmann::json summary = nlohmann::json::object();
            Status s = run_remesh(*o, summary);
            return finish(s, o->json, summary);
        };
    });
}

}  // namespace qlod::cli
