// SPDX-License-Identifier: MIT
// qlod: one binary, one subcommand per job. Exit codes by class: 0 ok, 2 usage, 3 bad input,
// 4 I/O, 5 memory budget, 6 internal error, 7 a level not reached under --strict.
#include <cstdio>
#include <string>

#include <spdlog/spdlog.h>

#include "column.h"
#include "commands.h"
#include "logging.h"

namespace qlod::cli {

int fail(const Status& s) {
    spdlog::error("{}", s.message());
    return s.is_ok() ? 0 : int(s.kind());
}

int finish(const Status& s, bool json, nlohmann::json& summary) {
    if (json) {
        summary["ok"] = s.is_ok();
        summary["exit"] = int(s.kind());
        if (!s) summary["error"] = s.message();
        std::printf("%s\n", summary.dump(2).c_str());
        std::fflush(stdout);
    }
    return s ? 0 : fail(s);
}

}  // namespace qlod::cli

int main(int argc, char** argv) {
    qlod::cli::configure_logging({});

    CLI::App app{"qlod: level-of-detail chains for quad meshes (QMS, Daniels et al. 2008)"};
    app.require_subcommand(1);
    app.fallthrough();  // -v, --quiet and --log-format also work after the subcommand
    app.set_version_flag("--version", std::string("qlod ") + QLOD_VERSION);
    bool verbose = false, quiet = false;
    app.add_flag("-v,--verbose", verbose, "More log output");
    app.add_flag("-q,--quiet", quiet, "Only errors: no progress, no info or warning lines");
    std::string log_format = "text";
    app.add_option("--log-format", log_format, "Log lines on stderr as text or json (one object per line)")
        ->capture_default_str();
    app.footer("Example:\n"
               "  qlod build spot_quadrangulated.obj -o spot.glb --html spot.html --json > spot_summary.json\n"
               "Exit codes: 0 ok, 2 usage, 3 bad input, 4 I/O (unreadable, unwritable, disk full), 5 memory budget,\n"
               "6 internal error, 7 a level not reached with --strict. `qlod COMMAND --help` shows each command.");

    qlod::cli::Runner run;
    qlod::cli::add_stats_command(app, run);
    qlod::cli::add_demo_command(app, run);
    qlod::cli::add_build_command(app, run);
    qlod::cli::add_remesh_command(app, run);
    qlod::cli::add_view_command(app, run);

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        // A usage error under --log-format json is one JSON line like every other error (CLI11 would print
        // text); --help and --version print as CLI11 does. The option may not be stored yet: look at argv.
        bool json = log_format == "json";
        for (int i = 1; i < argc; ++i)
            json = json || std::string(argv[i]) == "--log-format=json" ||
                   (std::string(argv[i]) == "--log-format" && i + 1 < argc && std::string(argv[i + 1]) == "json");
        if (e.get_exit_code() != 0 && json) {
            qlod::cli::configure_logging({qlod::cli::LogFormat::json, false, false});
            spdlog::error("{}", e.what());
            return int(qlod::ErrorKind::usage);
        }
        int code = app.exit(e);
        return code == 0 ? 0 : int(qlod::ErrorKind::usage);
    }
    qlod::cli::LogSettings ls;
    ls.verbose = verbose;
    ls.quiet = quiet;
    if (qlod::Status s = qlod::cli::parse_log_format(log_format, ls.format); !s) return qlod::cli::fail(s);
    qlod::cli::configure_logging(ls);
    if (!run) return int(qlod::ErrorKind::usage);
    try {
        return run();
    } catch (const qlod::ColumnSpaceError& e) {
        // A column could not grow (disk full under a file-backed column, or memory exhausted). The stack has
        // unwound: scratch directories and unfinished outputs are gone.
        return qlod::cli::fail(qlod::Status::error(e.on_disk() ? qlod::ErrorKind::io : qlod::ErrorKind::budget, e.what()));
    }
}
