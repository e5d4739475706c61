// SPDX-License-Identifier: MIT
// qlod: one binary, one subcommand per job. Exit codes by class: 0 ok, 2 usage, 3 bad input,
// 4 I/O, 5 memory budget, 6 internal error.
#include <cstdio>

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "commands.h"

namespace qlod::cli {

int fail(const Status& s) {
    spdlog::error("{}", s.message());
    return s.is_ok() ? 0 : int(s.kind());
}

}  // namespace qlod::cli

int main(int argc, char** argv) {
    auto logger = spdlog::stderr_color_mt("qlod");
    logger->set_pattern("qlod: %^%l%$: %v");
    spdlog::set_default_logger(logger);

    CLI::App app{"qlod: level-of-detail chains for quad meshes (QMS, Daniels et al. 2008)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string("qlod ") + QLOD_VERSION);
    bool verbose = false, quiet = false;
    app.add_flag("-v,--verbose", verbose, "More log output");
    app.add_flag("-q,--quiet", quiet, "Only errors");

    qlod::cli::Runner run;
    qlod::cli::add_stats_command(app, run);
    qlod::cli::add_demo_command(app, run);
    qlod::cli::add_build_command(app, run);
    qlod::cli::add_remesh_command(app, run);
    qlod::cli::add_view_command(app, run);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int code = app.exit(e);
        return code == 0 ? 0 : int(qlod::ErrorKind::usage);
    }
    if (quiet) spdlog::set_level(spdlog::level::err);
    else if (verbose) spdlog::set_level(spdlog::level::debug);
    return run ? run() : int(qlod::ErrorKind::usage);
}
