// SPDX-License-Identifier: MIT
// qlod: one binary, one subcommand per job. Exit codes by class: 0 ok, 2 usage, 3 bad input,
// 4 I/O, 5 memory budget, 6 internal error, 7 a level not reached under --strict.
#include <cstdio>
#include <exception>
#include <new>
#include <system_error>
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

    // Flags that decide how a failure is reported, read from argv: a usage error or an exception may come
    // before CLI11 has stored them.
    bool json_log = false, json_summary = false;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        json_log = json_log || a == "--log-format=json" || (a == "--log-format" && i + 1 < argc && std::string(argv[i + 1]) == "json");
        json_summary = json_summary || a == "--json";
    }
    // A failure the command could not report itself (a usage error, an exception): one error line on
    // stderr and, with --json, the failure summary on stdout ({"ok": false, "exit": N, "error": ...}).
    auto failure = [&](const qlod::Status& s) {
        nlohmann::json summary = nlohmann::json::object();
        return qlod::cli::finish(s, json_summary, summary);
    };
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version: printed as CLI11 prints them
        // One line through the logger, like every other error ("qlod: error: ..." or a JSON line).
        qlod::cli::configure_logging({json_log ? qlod::cli::LogFormat::json : qlod::cli::LogFormat::text, false, false});
        return failure(qlod::Status::error(qlod::ErrorKind::usage, std::string(e.what()) + " (qlod --help)"));
    }
    qlod::cli::LogSettings ls;
    ls.verbose = verbose;
    ls.quiet = quiet;
    if (qlod::Status s = qlod::cli::parse_log_format(log_format, ls.format); !s) return failure(s);
    qlod::cli::configure_logging(ls);
    if (!run) return failure(qlod::Status::error(qlod::ErrorKind::usage, "no command (qlod --help)"));
    // The stack has unwound when these arrive: scratch directories and unfinished outputs are gone.
    try {
        return run();
    } catch (const qlod::ColumnSpaceError& e) {
        // A column could not grow (disk full under a file-backed column, or memory exhausted).
        return failure(qlod::Status::error(e.on_disk() ? qlod::ErrorKind::io : qlod::ErrorKind::budget, e.what()));
    } catch (const std::bad_alloc&) {
        return failure(qlod::Status::error(qlod::ErrorKind::budget,
                                           "out of memory (qlod build --memory SIZE keeps its working set within SIZE)"));
    } catch (const std::system_error& e) {
        // A thread that could not start for want of memory or of a process limit (TBB's pool) is the budget too.
        const bool resources = e.code() == std::errc::resource_unavailable_try_again || e.code() == std::errc::not_enough_memory;
        return failure(qlod::Status::error(resources ? qlod::ErrorKind::budget : qlod::ErrorKind::internal,
                                           std::string(resources ? "out of resources: " : "internal error: ") + e.what()));
    } catch (const std::exception& e) {
        return failure(qlod::Status::error(qlod::ErrorKind::internal, std::string("internal error: ") + e.what()));
    }
}
